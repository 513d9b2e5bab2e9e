"""`shepherd-run`: run an experiment (Hydra app; any key can be overridden or swept with -m)."""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from shepherd.conf import CONF_DIR

from shepherd.harness.checks import check
from shepherd.harness.schema import ConfigError, register
from shepherd.harness.store import StoreError, read_results
from shepherd.harness.sweep import run_sweep, sweep_lock

register()


def summary(out: Path) -> str:
    """Total reward per run, mean and spread over seeds, per composition."""
    frame = read_results(out, ["reward", "green", "red"])
    totals = frame.groupby(["agent", "seed"], observed=True)[["reward", "green", "red"]].sum()
    totals = totals.astype(float)
    table = totals.groupby("agent", observed=True).agg(
        seeds=("reward", "size"),
        reward=("reward", "mean"),
        sd=("reward", "std"),
        green=("green", "mean"),
        red=("red", "mean"),
    )
    from shepherd.report import natural_key

    table = table.loc[sorted(table.index, key=natural_key)]
    left = [f"left out {path}: {why}" for path, why in frame.attrs.get("left_out", [])]
    return "\n".join([table.round(1).to_string()] + left)


def _out(cfg: dict) -> Path:
    if cfg["out"]:
        return Path(cfg["out"])
    hydra_cfg = HydraConfig.get()
    if hydra_cfg.mode.name == "MULTIRUN":  # one experiment per job, each in its own folder
        return Path(hydra_cfg.runtime.output_dir)
    return Path("outputs") / cfg["experiment"]["name"]


@hydra.main(version_base="1.3", config_path=str(CONF_DIR), config_name="config")
def app(cfg: DictConfig) -> None:
    data = OmegaConf.to_container(cfg, resolve=True)
    try:
        check(data)
        out = _out(data)
        with sweep_lock(data, out):  # the summary and report read what this sweep wrote
            outcome = run_sweep(data, out)
            if outcome.interrupted:  # a second Ctrl-C on the way out exits at once
                signal.signal(signal.SIGINT, _exit_at_once)
                signal.signal(signal.SIGTERM, _exit_at_once)
            done = len(outcome.finished)
            print(
                f"{done} run(s) finished, {len(outcome.skipped)} already done, "
                f"{len(outcome.failed)} failed in {outcome.wall:.1f} s -> {out}"
            )
            if (done or outcome.skipped) and not outcome.interrupted:
                print(summary(out))
                if data["report"]:
                    from shepherd.report import write_report

                    print(f"report written to {write_report(out)}")
    except (ConfigError, StoreError) as err:
        print(f"shepherd-run: error: {err}", file=sys.stderr)
        sys.exit(2)
    except OSError as err:  # the folder's own files (experiment.json) on a full disk
        print(f"shepherd-run: error: {err}", file=sys.stderr)
        sys.exit(2)
    except KeyboardInterrupt:  # outside the sweep's own handling (planning, the report)
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    if outcome.interrupted:
        print(
            "interrupted: finished runs are kept; rerun the same command to resume", file=sys.stderr
        )
        _exit_at_once()  # no interpreter teardown for a second Ctrl-C to land in
    if outcome.failed:
        sys.exit(1)


def _exit_at_once(signum=None, frame=None) -> None:
    """Exit 130 now: the runs are written, the lock goes with the process."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(130)


def main() -> None:
    app()


if __name__ == "__main__":
    main()
