"""The harness: config schema and checks, plan, sweep, workers, runner and the results store."""
