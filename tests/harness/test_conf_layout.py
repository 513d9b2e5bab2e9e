"""conf/experiment/'s folders (each experiment keeps its recorded name, so its results
folder) and `shepherd-run --help` (the groups a user picks from, not the schemas)."""

import subprocess
import sys
from pathlib import Path

import pytest
from hydra import initialize_config_dir
from hydra.core.global_hydra import GlobalHydra
from shepherd.cli.help import GROUPS, get_help, listing, stored_schemas
from shepherd.cli.run import moved_experiment
from shepherd.conf import CONF_DIR, experiment_choice, experiment_choices

from tests.helpers import composed

ROOT = Path(__file__).resolve().parents[2]
SCHEMAS = {"schema", "waterworld_schema", "goal_schema"}
#: the folders of conf/experiment/; quick and single stay at the top
FOLDERS = {"paper", "tuning", "search", "maze", "lifelong", "dims"}


def test_experiments_sit_in_folders_and_keep_distinct_recorded_names():
    choices = experiment_choices()
    top = sorted(c for c in choices if "/" not in c)
    assert top == ["quick", "single"]
    assert {c.split("/")[0] for c in choices if "/" in c} == FOLDERS
    assert len(set(choices.values())) == len(choices)  # no two write to one outputs/<name>
    assert experiment_choice("maze_umaze") == "maze/maze_umaze"
    assert experiment_choice("tuning_lex") == "tuning/tuning_lex_reds"  # renamed file
    cfg = composed("experiment=tuning/tuning_lex_reds")
    assert cfg["experiment"]["name"] == "tuning_lex"  # results still in outputs/tuning_lex


def test_an_old_flat_experiment_name_says_its_new_choice():
    assert moved_experiment(["experiment=maze_umaze", "seeds=2"]) == (
        "experiment=maze_umaze is now experiment=maze/maze_umaze "
        "(its results still go to outputs/maze_umaze)"
    )
    assert moved_experiment(["experiment=maze/maze_umaze"]) is None
    assert moved_experiment(["experiment=quick"]) is None
    assert moved_experiment(["experiment=nonesuch"]) == (
        "experiment=nonesuch: no such experiment; allowed: quick, single or one under dims/, "
        "lifelong/, maze/, paper/, search/, tuning/ (shepherd-run --help lists them)"
    )
    assert moved_experiment(["hydra.searchpath=[file://x]", "experiment=nonesuch"]) is None


def test_a_users_experiment_of_an_old_name_is_theirs(tmp_path):
    (tmp_path / "experiment").mkdir()
    (tmp_path / "experiment" / "maze_umaze.yaml").write_text("# @package _global_\n")
    assert moved_experiment(["--config-dir", str(tmp_path), "experiment=maze_umaze"]) is None
    assert moved_experiment([f"--config-dir={tmp_path}", "experiment=maze_umaze"]) is None
    assert moved_experiment(["-cd", str(tmp_path / "x"), "experiment=maze_umaze"])  # not there


def test_the_help_listing_has_the_groups_and_not_the_schemas():
    assert SCHEMAS <= stored_schemas("env") and "schema" in stored_schemas("agent")
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        text = listing(GlobalHydra.instance().config_loader())
    for group in GROUPS:
        assert f"\n{group}: " in f"\n{text}"
    words = set(text.replace(",", " ").split())
    assert {"quick", "single", "maze_umaze", "tune_shepherd", "multi_3_7_23", "pointmaze"} <= words
    assert not words & SCHEMAS
    assert "multi_150k" not in words  # agent/tuned: stages experiments load themselves
    assert all(len(line) <= 100 for line in text.splitlines())


class _Hydra:
    """What get_help asks of Hydra: each listing counted, the group listing refused."""

    config_loader = None

    def __init__(self):
        self.asked = []

    def format_args_help(self, parser):
        self.asked.append("flags")
        return "--help,-h"

    def format_config_groups(self, predicate, compact=True):
        raise AssertionError("a group listing the template does not show was read")


def test_the_help_page_reads_only_what_its_template_shows():
    from omegaconf import OmegaConf

    page = OmegaConf.create({"template": "$FLAGS_HELP and $FLAGS_HELP; cfg:\n$CONFIG"})
    hydra = _Hydra()
    text = get_help(hydra, page, OmegaConf.create({"seeds": 3}), None, resolve=False)
    assert text == "--help,-h and --help,-h; cfg:\nseeds: 3\n" and hydra.asked == ["flags"]
    with pytest.raises(AssertionError, match="group listing"):
        get_help(hydra, OmegaConf.create({"template": "$APP_CONFIG_GROUPS"}), None, None, False)
    with pytest.raises(KeyError):  # a name no page offers is still an error
        get_help(hydra, OmegaConf.create({"template": "$NOSUCH"}), None, None, False)


@pytest.mark.parametrize("flag", ["--help"])
def test_shepherd_run_help_is_shepherds_page(flag):
    result = subprocess.run(
        [sys.executable, "-m", "shepherd.cli.run", flag],
        env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin", "SDL_VIDEODRIVER": "dummy"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stderr
    assert "powered by Hydra" not in result.stdout
    assert "experiment: " in result.stdout and "  maze/     " in result.stdout
    assert result.stdout.count("shepherd-run ") >= 5  # the examples
    assert not set(result.stdout.replace(",", " ").split()) & SCHEMAS


#: the public names of shepherd.harness.store, sweep and tracking before each was split
#: into modules of one job: each module still offers them
BEFORE_THE_SPLIT = {
    "store": "SCHEMA GOAL_COLUMNS GOAL_SCHEMA EVENTS_SCHEMA PARTITIONS STEPS_FILE RUN_META "
    "EVENTS_FILE OLD_NAMES TEMP_MARK StoreError check_name run_dir write_text write_json "
    "read_json read_experiment steps_table is_goal_task sha256_of events_table write_run "
    "read_sidecar check_steps_file Unfinished verify_run StoredRun Scan parse_run_folder "
    "folder_experiment foreign scan_folder scan dataset_around strays flat config_difference "
    "seed_list config_groups check_one_config read_results stray_note",
    "sweep": "Outcome execute_batch error_log sweep_lock run_sweep written clean_temp "
    "RAY_RETRIES SHARED_MARK",
    "tracking": "SCALARS CUMULATIVE TAGS FLUSH_SECONDS MLFLOW_BATCH MLFLOW_TIMEOUT "
    "MLFLOW_RETRIES PROBE_TIMEOUT RunInfo run_info batch_runs source_tags Windows "
    "TensorBoardSink MlflowSink quiet_store TIMEOUT_KEYS mlflow_limits probe_limits make_sink "
    "LiveBatch stored_columns Tracker log_report tracker",
}


@pytest.mark.parametrize("name", sorted(BEFORE_THE_SPLIT))
def test_a_split_module_keeps_its_names_and_its_parts_are_small(name):
    import importlib

    module = importlib.import_module(f"shepherd.harness.{name}")
    assert [n for n in BEFORE_THE_SPLIT[name].split() if not hasattr(module, n)] == []
    harness = ROOT / "shepherd" / "harness"
    parts = [harness / f"{name}.py", *harness.glob(f"{name}_*.py")]
    assert len(parts) > 1 and all(len(p.read_text().splitlines()) <= 400 for p in parts)


@pytest.mark.parametrize(
    "argv,patched",
    [
        (["experiment=quick", "seeds=2"], True),
        (["-m", "agent.gamma=0.8,0.9"], True),
        (["hydra.mode=MULTIRUN", "seeds=2,3"], False),  # the command line sets it: Hydra's
        (["--config-dir", "mine", "experiment=theirs"], False),  # a user's folder may set it
        (["--config-dir=mine"], False),
        (["+hydra.searchpath=[file://mine]"], False),
    ],
)
def test_the_run_mode_is_left_to_the_flag_unless_a_config_may_set_it(argv, patched, monkeypatch):
    from hydra._internal.hydra import Hydra
    from shepherd.cli.hydra_patches import mode_from_the_command_line

    own = Hydra.get_mode
    monkeypatch.setattr(Hydra, "get_mode", own)  # put back after the test
    mode_from_the_command_line(argv)
    if patched:  # what Hydra's own finds for a config without hydra.mode, uncomposed
        assert Hydra.get_mode.hydras is own and Hydra.get_mode(None, "config", argv) is None
    else:
        assert Hydra.get_mode is own


def test_hydras_own_get_mode_finds_none_for_a_shipped_config():
    """So the patch changes nothing but the time: Hydra takes the mode from -m."""
    from hydra._internal.hydra import Hydra
    from hydra._internal.utils import create_config_search_path

    hydra = Hydra.create_main_hydra2("shepherd-run", create_config_search_path(str(CONF_DIR)))
    try:
        for argv in (["experiment=single"], ["experiment=search/tune_shepherd", "seeds=1,2"]):
            assert Hydra.get_mode(hydra, "config", argv) is None
    finally:
        GlobalHydra.instance().clear()


def test_no_shipped_config_sets_hydra_mode():
    """What lets shepherd-run take the mode from the command line (cli/hydra_patches.py)."""
    import yaml

    for path in sorted(CONF_DIR.rglob("*.yaml")):
        text = path.read_text()
        node = yaml.safe_load(text) or {}
        package = "hydra" if "# @package hydra" in text or "hydra" in path.parts[-3:-1] else None
        hydra_node = node if package == "hydra" else node.get("hydra") or {}
        assert "mode" not in hydra_node, path
