"""Life-long learning: events that change the task or the agent at given steps of a run
(docs/lifelong.md)."""
