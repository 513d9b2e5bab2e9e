"""Compositions over presets and kinds (shepherd/harness/compose.py, kinds.py): every shipped
experiment composes and passes the checks, each kind's spec holds only its keys, and a
composition of another kind starts from that kind's preset."""

import importlib.util
import sys

import pytest
import shepherd.cli.run  # noqa: F401  (registers the schemas)
import yaml
from shepherd.conf import CONF_DIR, experiment_choices

from shepherd.agents.deep import DEEP_KINDS
from shepherd.harness.checks import check
from shepherd.harness.compose import compositions
from shepherd.harness.identity import run_hash
from shepherd.harness.kinds import KINDS
from shepherd.harness.schema import AgentConfig, ConfigError
from tests.helpers import EVERY_CONFIG, composed, shipped_experiments

EXPERIMENTS = shipped_experiments()
#: one experiment of each sort for the quick loop (WaterWorld, deep kinds, events, a goal
#: task, a search, another dimension); the full suite composes every one (a second each)
QUICK = {"quick", "single", "paper_vs_deep", "lifelong_quick", "maze_quick", "tune_shepherd"}
QUICK |= {"dims3"}
SWEPT = [e if e in QUICK else pytest.param(e, marks=pytest.mark.slow) for e in EXPERIMENTS]
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None
HAVE_ROBOTICS = importlib.util.find_spec("gymnasium_robotics") is not None
STAGES = sorted(p.stem for p in (CONF_DIR / "agent" / "tuned").glob("*.yaml"))


def missing_extra(cfg: dict) -> str | None:
    """What the check of `cfg` must say for lack of an extra installed here (the env's is
    checked first), None if nothing is missing."""
    if cfg["env"]["name"] == "pointmaze" and not HAVE_ROBOTICS:
        return r"pip install 'shepherd-rl\[maze\]'"
    if not HAVE_SB3 and any(s["kind"] in DEEP_KINDS for s in compositions(cfg)):
        return r"needs the deep extra \(torch and stable-baselines3\): pip install torch==2.13.0"
    return None


@EVERY_CONFIG
@pytest.mark.parametrize("experiment", SWEPT)
def test_every_experiment_composes_and_passes_the_checks(experiment):
    cfg = composed(f"experiment={experiment}")
    missing = missing_extra(cfg)
    if missing:  # without the extra it needs, refused up front with the install command
        with pytest.raises(ConfigError, match=missing):
            check(cfg)
        return
    cfg = check(cfg)
    specs = compositions(cfg)
    assert cfg["experiment"]["name"] == experiment_choices()[experiment] and specs
    for spec in specs:
        assert set(spec) <= set(KINDS[spec["kind"]].keys)


@pytest.mark.parametrize("stage", STAGES)
def test_every_tuning_stage_runs_alone(stage):
    (spec,) = compositions(check(composed("experiment=single", f"agent=tuned/{stage}")))
    assert spec["kind"] in ("shepherd", "multi")


def test_config_yaml_loads_every_preset_and_each_kind_has_its_own():
    presets = composed()["presets"]
    assert set(presets) == {p.stem for p in (CONF_DIR / "agent").glob("*.yaml")}
    assert all(kind.preset in presets for kind in KINDS.values())


@pytest.mark.slow
def test_random_and_greedy_hash_no_key_they_do_not_read():
    for kind in ("random", "greedy"):
        hashes = set()
        for extra in ([], ["agent.alpha=0.3"], ["agent.gamma=0.5", "agent.resolutions=[3]"]):
            (spec,) = compositions(check(composed("experiment=single", f"agent={kind}", *extra)))
            hashes.add(run_hash(composed()["env"], spec, 50, 0))
        assert len(hashes) == 1
        # over another kind's agent, the agent's values do not reach them either
        for agent in ("shepherd", "plain", "multi_3_7_23"):
            cfg = composed("experiment=single", f"agent={agent}", "agent.alpha=0.3")
            cfg["experiment"]["compositions"] = [{"kind": kind}]
            (spec,) = compositions(check(cfg))
            assert run_hash(cfg["env"], spec, 50, 0) in hashes


def test_a_composition_of_another_kind_starts_from_that_kinds_preset():
    (alone,) = compositions(check(composed("experiment=single", "agent=monolithic")))
    cfg = composed("experiment=single")  # agent=shepherd: gamma 0.8
    cfg["experiment"]["compositions"] = [{"kind": "monolithic"}]
    (over,) = compositions(check(cfg))
    assert over == alone and over["gamma"] == 0.9
    # one that keeps agent's kind takes agent's values, and a preset its own
    cfg["experiment"]["compositions"] = [
        {"resolutions": [3]},
        {"preset": "plain", "name": "p"},
        {"preset": "plain", "kind": "multi", "resolutions": [3, 7]},
    ]
    tuned, plain, multi = compositions(check(cfg))
    assert tuned["gamma"] == 0.8 and tuned["resolutions"] == [3]
    assert plain["gamma"] == 0.9 and plain["red_weight"] == -1.0
    assert multi["kind"] == "multi" and multi["shared"] is False


def test_a_preset_keeps_its_values_as_written():
    # the experiments wrote the tuned Multi-Shepherd inline as red_weights: [0, 0, -1]; the
    # preset gives the same spec, so the same run hashes, not [0.0, 0.0, -1.0]
    cfg = composed("experiment=single")
    cfg["experiment"]["compositions"] = [{"preset": "multi_3_7_23"}]
    (spec,) = compositions(check(cfg))
    raw = yaml.safe_load((CONF_DIR / "agent" / "multi_3_7_23.yaml").read_text())
    assert spec == {**{k: v for k, v in vars(AgentConfig()).items() if k in spec}, **raw, **spec}
    assert [type(v) for v in spec["red_weights"]] == [int, int, int]


def test_a_tiled_or_n_step_composition_is_not_named_as_its_plain_twin():
    # the tiled preset beside the preset it grew from: derived names must differ
    cfg = composed("experiment=single")
    cfg["experiment"]["compositions"] = [
        {"preset": "multi_tiled"},
        {"preset": "multi_3_7_23"},
        {"preset": "multi_3_7_23", "tilings": [4, 4, 1], "n_step": 3},
        {"kind": "shepherd", "resolutions": [7], "n_step": 5, "n_step_max": True},
        {"kind": "shepherd", "resolutions": [7], "tilings": 1, "n_step": 1},
    ]
    names = [spec["name"] for spec in compositions(check(cfg))]
    assert names == ["multi_3_7_23_t4_m5", "multi_3_7_23", "multi_3_7_23_t4_4_1_n3", "N7_m5", "N7"]


def test_each_item_is_typed_on_its_own_values_and_place():
    # check() remembers each item's typed merge (tests and searches check the same presets
    # thousands of times): a repeat is refused again under its own name, and values equal
    # to an accepted one but of another type (1 for True, '0.3' for 0.3) are refused still
    from shepherd.harness.check_types import _check_types

    _check_types("a", {"kind": "shepherd", "shared": True, "alpha": 0.3})
    for where in ("a", "b"):
        with pytest.raises(ConfigError, match=rf"^{where}: shared must be of type bool"):
            _check_types(where, {"kind": "shepherd", "shared": 1, "alpha": 0.3})
        with pytest.raises(ConfigError, match=rf"^{where}: alpha must be of type float"):
            _check_types(where, {"kind": "shepherd", "shared": True, "alpha": "0.3"})
    with pytest.raises(ConfigError, match=r"^c: resolutions must be of type list\[int\]"):
        _check_types("c", {"kind": "shepherd", "resolutions": 7})
    _check_types("c", {"kind": "shepherd", "resolutions": [7]})  # once refused, this passes
    _check_types("c", {"kind": "shepherd", "alpha": 1})  # an int for a float: 1 == 1.0


def test_a_bad_preset_is_refused_naming_it():
    cfg = composed("experiment=single")
    cfg["presets"]["bad"] = {"kind": "shepherd", "alpha": "fast"}
    with pytest.raises(ConfigError, match=r"^presets\.bad: alpha must be of type float"):
        check(cfg)
    cfg["presets"]["bad"] = {"kind": "sarsa"}
    with pytest.raises(ConfigError, match=r"^presets\.bad\.kind must be one of shepherd, multi"):
        check(cfg)
    del cfg["presets"]["monolithic"]
    cfg["presets"]["bad"] = {"kind": "random"}
    cfg["experiment"]["compositions"] = [{"kind": "monolithic"}]
    with pytest.raises(ConfigError, match=r"kind monolithic starts from its preset, but 'mono"):
        check(cfg)


def test_a_users_config_dir_brings_its_own_presets(tmp_path):
    # shepherd-run --config-dir (Hydra's hydra.searchpath): the user's agent/ and
    # experiment/ beside the shipped ones (tests/test_packaging.py runs one from a shell)
    (tmp_path / "agent").mkdir()
    (tmp_path / "agent" / "mine.yaml").write_text("kind: multi\nresolutions: [3, 5]\n")
    (tmp_path / "experiment").mkdir()
    (tmp_path / "experiment" / "mine.yaml").write_text(
        "# @package _global_\n"
        "defaults:\n  - /agent@presets.mine: mine\n"
        "experiment:\n  name: mine\n  compositions:\n    - {preset: mine}\n    - {kind: random}\n"
    )
    cfg = check(composed(f"hydra.searchpath=[file://{tmp_path}]", "experiment=mine"))
    assert [spec["name"] for spec in compositions(cfg)] == ["multi_3_5", "random"]


def test_a_deep_composition_without_the_deep_extra_is_named(monkeypatch):
    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # as where it is not installed
    cfg = composed("experiment=paper/paper_vs_deep")
    with pytest.raises(ConfigError) as err:
        check(cfg)
    assert str(err.value).startswith("agent.kind dqn (composition dqn) needs the deep extra")
    assert "pip install torch==2.13.0" in str(err.value)
