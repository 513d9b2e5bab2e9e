"""shepherd/config.py: bad values are refused up front, by name; valid configs keep their
run hashes."""

import importlib.util
import json
import sys
from pathlib import Path

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

import cli.run  # noqa: F401  (registers the schemas)
from shepherd.config import DEEP_KINDS, check, compositions
from shepherd.sweep import run_hash

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
HASHES = Path(__file__).parent / "data" / "run-hashes.json"
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def composed(*overrides) -> dict:
    """The resolved config of `shepherd-run <overrides>`, not yet checked."""
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(config_name="config", overrides=list(overrides))
    return OmegaConf.to_container(cfg, resolve=True)


def run_hashes() -> dict:
    """{experiment: {"agent=<name>/seed=<s>": run hash}} for every conf/experiment/*.yaml,
    and for every conf/agent/*.yaml as experiment=single ("agent=<group>").

    Configs are checked first (so a check that altered cfg would show here), except those
    with a deep kind when the deep extra is missing: their specs need no sb3 to build."""
    runs = [[f"experiment={p.stem}"] for p in sorted((CONF / "experiment").glob("*.yaml"))]
    runs += [["experiment=single", f"agent={p.stem}"]
             for p in sorted((CONF / "agent").glob("*.yaml"))]
    hashes = {}
    for overrides in runs:
        cfg = composed(*overrides)
        deep = any(s["kind"] in DEEP_KINDS for s in compositions(cfg))
        if HAVE_SB3 or not deep:
            cfg = check(cfg)
        seeds = range(cfg["first_seed"], cfg["first_seed"] + cfg["seeds"])
        hashes[" ".join(overrides)] = {
            f"agent={spec['name']}/seed={seed}": run_hash(cfg["env"], spec, cfg["steps"], seed)
            for spec in compositions(cfg) for seed in seeds}
    return hashes


def test_every_shipped_config_keeps_its_run_hashes():
    # a run's hash is the fingerprint of its spec: a check that retyped or rewrote any value
    # of a valid config would make every stored run of it look like another config
    assert run_hashes() == json.loads(HASHES.read_text())


if __name__ == "__main__":  # python tests/test_config.py --write: re-record the hashes
    if sys.argv[1:] == ["--write"]:
        HASHES.write_text(json.dumps(run_hashes(), indent=0, sort_keys=True) + "\n")
