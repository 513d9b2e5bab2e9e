"""The agents: grid coding, Id tables, Shepherds and Multi-Shepherds, baselines."""
