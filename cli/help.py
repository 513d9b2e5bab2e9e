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


#: the listing per config search path: OmegaConf evaluates the help template's resolver
#: whenever Hydra merges its config, several times in every compose, not only for --help,
#: and a listing reads every group on the path (half of a compose's time, uncached)
_LISTINGS: dict[tuple[str, ...], str] = {}


def help_groups() -> str:
    """The listing for the running app (an OmegaConf resolver the help template calls),
    read once per search path in a process."""
    from hydra.core.global_hydra import GlobalHydra

    loader = GlobalHydra.instance().config_loader()
    path = tuple(f"{source.scheme()}://{source.path}" for source in loader.get_sources())
    if path not in _LISTINGS:
        _LISTINGS[path] = listing(loader)
    return _LISTINGS[path]


def register() -> None:
    from omegaconf import OmegaConf

    OmegaConf.register_new_resolver("shepherd_help_groups", help_groups, replace=True)
