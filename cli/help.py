"""`shepherd-run --help`'s listing of the config groups a user picks from (the template is
conf/hydra/help/shepherd.yaml): each group's options on the config search path, without
the structured schemas that shepherd.harness.schema.register puts in the ConfigStore
(`schema`, `waterworld_schema`, `goal_schema`), which configs extend and no user picks."""

from __future__ import annotations

import textwrap

#: the groups listed, in order, and what each picks
GROUPS = {
    "experiment": "what runs: compositions, seeds, steps (subfolders: experiment=<folder>/<name>)",
    "agent": "the `agent` compositions start from (experiment=single runs just it)",
    "env": "the task: WaterWorld, PLE's, a point mass, PointMaze",
    "tracking": "where runs are also logged: TensorBoard or MLflow",
}
#: subgroups that experiments load themselves (frozen tuning stages), not listed
UNLISTED = ("agent/tuned",)
WIDTH = 100


def stored_schemas(group: str) -> set[str]:
    """The names the ConfigStore holds in `group` (the schemas, not the YAML presets)."""
    from hydra.core.config_store import ConfigStore

    node = ConfigStore.instance().repo
    for part in group.split("/"):
        node = node.get(part, {}) if isinstance(node, dict) else {}
    return {name.removesuffix(".yaml") for name, value in node.items() if "." in name}


def options(loader, group: str) -> list[str]:
    """`group`'s options on the search path, the ConfigStore's schemas left out."""
    hidden = stored_schemas(group)
    return [o for o in loader.get_group_options(group) if o not in hidden]


def listing(loader) -> str:
    """Each group with its purpose and options, wrapped to WIDTH; an experiment subfolder
    one line a folder (experiment=<folder>/<option>)."""
    lines = []
    for group, purpose in GROUPS.items():
        lines.append(f"{group}: {purpose}")
        rows = [("", options(loader, group))]
        for sub in sorted(loader.list_groups(group)):
            if f"{group}/{sub}" not in UNLISTED:
                rows.append((f"{sub}/", options(loader, f"{group}/{sub}")))
        for label, names in rows:
            if names:
                head = f"  {label:<10}"
                lines += textwrap.wrap(
                    ", ".join(names), WIDTH, initial_indent=head, subsequent_indent=" " * 12
                )
    return "\n".join(lines)


class _OnDemand(dict):
    """The template's $NAMEs, each computed when the template names it."""

    def __init__(self, makers: dict):
        super().__init__()
        self.makers = makers

    def __missing__(self, name: str) -> str:
        return self.setdefault(name, self.makers[name]())


def _is_hydras(group: str) -> bool:
    return group == "hydra" or group.startswith("hydra/")


def get_help(hydra, help_cfg, cfg, args_parser, resolve: bool) -> str:
    """Hydra's page for --help and --hydra-help from its template, with $SHEPHERD_GROUPS
    (this module's listing) beside Hydra's own $NAMEs. Hydra's own get_help builds every
    $NAME first, used or not: its two group listings read each group on the search path
    (about 8 s, 130 reads) that shepherd's template never shows."""
    import string

    from omegaconf import OmegaConf

    values = _OnDemand(
        {
            "FLAGS_HELP": lambda: hydra.format_args_help(args_parser),
            "HYDRA_CONFIG_GROUPS": lambda: hydra.format_config_groups(_is_hydras),
            "APP_CONFIG_GROUPS": lambda: hydra.format_config_groups(lambda g: not _is_hydras(g)),
            "CONFIG": lambda: OmegaConf.to_yaml(cfg, resolve=resolve),
            "SHEPHERD_GROUPS": lambda: listing(hydra.config_loader),
        }
    )
    return string.Template(help_cfg.template).substitute(values)


def install() -> None:
    """Serve shepherd-run's help pages through `get_help` (Hydra 1.3 has no hook for the
    page's fields, so its Hydra.get_help is replaced, as cli/run.py wraps its reporter)."""
    from hydra._internal.hydra import Hydra

    Hydra.get_help = get_help
