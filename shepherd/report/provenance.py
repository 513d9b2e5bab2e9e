"""The report's Provenance section: the command and overrides that made a results folder,
the code and packages, the machine, the kernels and wall times, and each composition's
config as its difference to the preset it starts from."""

from __future__ import annotations

import html
import json
import shlex
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

import shepherd.report.compute as compute
from shepherd.harness.store import StoreError, read_experiment
from shepherd.report.tables import frame_markdown, groups_of, natural_key

NOT_RECORDED = "not recorded"
CAPTION = (
    "Config vs preset: the keys whose value differs from the preset the composition starts "
    "from (preset's value -> the run's), the preset as the sweep's config loaded it "
    "(command-line overrides of presets.<name> included: see the overrides). Wall time: "
    "per batch of seeds stepped together (each _run.json records its batch's), summed over "
    "the composition's batches, and the longest batch."
)


@dataclass
class Part:
    """One results folder of a report: its path, its label (empty in a one-folder report)
    and its reduced runs (a shepherd.report.load.Loaded)."""

    folder: Path
    label: str
    loaded: object


def experiment_of(folder: Path) -> dict:
    """experiment.json of `folder`, {} when absent or damaged (the report still reads)."""
    try:
        return read_experiment(folder) or {}
    except StoreError:
        return {}


def starts_of(cfg: dict, choices: dict) -> dict[str, tuple[str, dict]]:
    """composition name -> (the preset it starts from, that preset's full agent config),
    from a sweep's resolved config; {} when the config cannot be composed (a folder written
    by hand). A composition keeping `agent`'s kind starts from `agent`: its preset is the
    agent group picked (Hydra's choice, e.g. agent=shepherd) when that preset is loaded."""
    from shepherd.harness.compose import compositions, preset
    from shepherd.harness.kinds import KINDS
    from shepherd.harness.schema import AgentConfig, ConfigError

    found = {}
    try:
        items = cfg["experiment"]["compositions"] or [{}]
        for item, spec in zip(items, compositions(cfg)):
            kind = item.get("kind", cfg["agent"]["kind"])
            if "preset" in item:
                name = item["preset"]
            elif kind != cfg["agent"]["kind"]:
                name = KINDS[kind].preset
            elif choices.get("agent") in (cfg.get("presets") or {}):
                name = choices["agent"]
            else:  # the agent group's preset is not loaded: agent as resolved
                name = f"agent ({choices.get('agent', 'as resolved')})"
                found[spec["name"]] = (name, {**asdict(AgentConfig()), **cfg["agent"]})
                continue
            found[spec["name"]] = (name, preset(cfg, name))
    except (ConfigError, KeyError, TypeError, AttributeError, ValueError):
        return {}
    return found


def config_differences(spec: dict, base: dict) -> dict:
    """{key: (preset's value, run's value)} over the keys of a run's spec (its kind's keys;
    a key the spec leaves out is at its unset value, `kinds.UNSET`)."""
    from shepherd.harness.kinds import KINDS, UNSET

    keys = KINDS[spec["kind"]].keys if spec.get("kind") in KINDS else tuple(spec)
    return {
        k: (base.get(k, UNSET.get(k)), spec.get(k, UNSET.get(k)))
        for k in keys
        if k != "name" and spec.get(k, UNSET.get(k)) != base.get(k, UNSET.get(k))
    }


def _value(v) -> str:
    return json.dumps(v) if not isinstance(v, str) else v


def _distinct(values: list) -> list:
    out = []
    for v in values:
        if v not in out:
            out.append(v)
    return out


def _versions_line(versions: dict) -> str:
    packages = {k: v for k, v in versions.items() if not k.startswith("git_") and v is not None}
    return ", ".join(f"{k} {v}" for k, v in packages.items())


def _code_line(versions: dict) -> str:
    commit, dirty = versions.get("git_commit"), versions.get("git_dirty")
    if commit is None:
        return "not a git checkout (an installed package) or not recorded"
    state = {True: "dirty: uncommitted changes", False: "clean", None: "dirty flag not recorded"}
    return f"git commit {commit} ({state[dirty]})"


def _compositions(part: Part, starts: dict) -> pd.DataFrame:
    """Per composition: seeds, kernels, batch wall times, preset and config differences."""
    by_name: dict[str, list] = {}
    for run in part.loaded.runs:
        by_name.setdefault(run.meta.get("agent", run.agent), []).append(run)
    rows = []
    for name in sorted(by_name, key=natural_key):
        runs = by_name[name]
        batches = {}  # seeds stepped together share one wall time
        for r in runs:
            batches[tuple(r.meta.get("batch_seeds") or [r.seed])] = r.wall
        walls = np.array([w for w in batches.values() if np.isfinite(w)])
        kernels = _distinct([r.meta.get("kernels") for r in runs])
        preset, base = starts.get(name, (NOT_RECORDED, None))
        spec = runs[0].config.get("agent", {})
        changed = config_differences(spec, base) if base is not None else None
        rows.append(
            {
                "composition": runs[0].agent,
                "seeds": len(runs),
                "seed_ids": seed_ranges(r.seed for r in runs),
                "kernels": ", ".join(str(k) if k else "none" for k in kernels),
                "wall_s_sum": walls.sum() if len(walls) else np.nan,
                "wall_s_max": walls.max() if len(walls) else np.nan,
                "preset": preset,
                "config_vs_preset": NOT_RECORDED
                if changed is None
                else "; ".join(f"{k}: {_value(a)} -> {_value(b)}" for k, (a, b) in changed.items())
                or "(the preset as it is)",
            }
        )
    return pd.DataFrame(rows)


def seed_ranges(seeds) -> str:
    """[0, 1, 2, 5, 7, 8] -> "0-2, 5, 7-8": the seeds a composition holds, compactly."""
    spans: list[list[int]] = []
    for seed in sorted(set(int(s) for s in seeds)):
        if spans and seed == spans[-1][1] + 1:
            spans[-1][1] = seed
        else:
            spans.append([seed, seed])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans)


def _run_lines(cfg: dict) -> list[tuple[str, str]]:
    """What every run was asked for, from the sweep's config: steps and seeds, and the env's
    settings (the game and each of its keys; events counted, their steps are in the
    config). Nothing when the folder has no config (written by hand)."""
    lines = []
    steps, seeds, first = cfg.get("steps"), cfg.get("seeds"), cfg.get("first_seed", 0)
    if all(isinstance(v, int) for v in (steps, seeds, first)):
        lines.append(
            (
                "Runs",
                f"{steps:,} steps each; seed{'s' if seeds > 1 else ''} "
                f"{seed_ranges(range(first, first + seeds))} per composition (the table: "
                "the seeds each holds)",
            )
        )
    env = cfg.get("env")
    if isinstance(env, dict):
        settings = [
            f"{k}={len(v) if k == 'events' and isinstance(v, list) else _value(v)}"
            for k, v in sorted(env.items())
            if k != "name"
        ]
        lines.append(("Env", f"{env.get('name')}: {', '.join(settings)}"))
    return lines


def _facts(part: Part) -> tuple[list[tuple[str, str]], pd.DataFrame]:
    """(label, text) lines and the compositions' table of one results folder."""
    record = experiment_of(part.folder)
    invocation = record.get("invocation") if isinstance(record.get("invocation"), dict) else None
    lines = []
    if invocation is None:
        lines.append(("Command line and overrides", f"{NOT_RECORDED} (written before they were)"))
        choices = {}
    else:
        choices = invocation.get("choices") or {}
        overrides = invocation.get("overrides")
        lines.append(("Command", shlex.join(str(a) for a in invocation.get("argv") or [])))
        lines.append(
            (
                "Overrides",
                "not run through Hydra (a Python call)"
                if overrides is None
                else " ".join(overrides) or "none",
            )
        )
        if choices:
            lines.append(("Groups", ", ".join(f"{k}={v}" for k, v in choices.items())))
        if invocation.get("job"):
            job = invocation["job"]
            lines.append(("Multirun job", f"{job.get('num')} of {job.get('sweep_dir')}"))
        lines.append(
            (
                "Machine",
                f"{invocation.get('host')}, {invocation.get('cores')} cores"
                + (
                    f" ({invocation['usable_cores']} usable)"
                    if invocation.get("usable_cores") not in (None, invocation.get("cores"))
                    else ""
                ),
            )
        )
        wall = invocation.get("wall_seconds")
        lines.append(
            (
                "Started",
                f"{invocation.get('started')} in {invocation.get('cwd')}"
                + (f"; the sweep took {wall:,.1f} s" if wall is not None else ""),
            )
        )
    lines += _run_lines(record.get("config") or {})
    versions = _distinct([r.meta.get("versions") or {} for r in part.loaded.runs])
    for i, v in enumerate(versions):
        which = f" ({i + 1} of {len(versions)})" if len(versions) > 1 else ""
        lines.append((f"Packages{which}", _versions_line(v) or NOT_RECORDED))
        lines.append((f"Code{which}", _code_line(v)))
    spent = compute.usable(groups_of(part.loaded.runs))
    if spent.runs:  # the runs' own record of the CPU that timed them (_run.json's compute)
        lines.append(("Compute measured on", f"{compute.machines_line(spent)}. {compute.VARIES}"))
    return lines, _compositions(part, starts_of(record.get("config") or {}, choices))


def sections(parts: list[Part]) -> tuple[list[str], str]:
    """The Provenance section as markdown lines and as HTML."""
    md, page = ["## Provenance", ""], ["<h2>Provenance</h2>"]
    for part in parts:
        lines, table = _facts(part)
        if part.label:
            md += [f"### {part.label}: `{part.folder}`", ""]
            page.append(
                f"<h3>{html.escape(part.label)}: <code>{html.escape(str(part.folder))}</code></h3>"
            )
        md += [
            f"- {k}: `{v}`" if k in ("Command", "Overrides") else f"- {k}: {v}" for k, v in lines
        ]
        md += ["", frame_markdown(table), ""]
        page.append(
            "<ul>"
            + "".join(
                f"<li>{html.escape(k)}: "
                + (
                    f"<code>{html.escape(v)}</code>"
                    if k in ("Command", "Overrides")
                    else html.escape(v)
                )
                + "</li>"
                for k, v in lines
            )
            + "</ul>"
            + table.round(2).to_html(index=False)
        )
    md += [CAPTION, ""]
    page.append(f"<p>{html.escape(CAPTION)}</p>")
    return md, "".join(page)


#: Overrides that say where a sweep wrote, not what it computed: never a label.
UNLABELLED = ("out",)


def overrides_of(folder: Path) -> list[str] | None:
    """A results folder's Hydra overrides: experiment.json's invocation, else the job's
    .hydra/overrides.yaml (Hydra's own record in a multirun job), else None."""
    invocation = experiment_of(folder).get("invocation")
    if isinstance(invocation, dict) and isinstance(invocation.get("overrides"), list):
        return [str(o) for o in invocation["overrides"]]
    path = Path(folder) / ".hydra" / "overrides.yaml"
    if path.is_file():
        from omegaconf import OmegaConf

        try:
            found = OmegaConf.to_container(OmegaConf.load(path))
        except Exception:  # a damaged file labels nothing
            return None
        return [str(o) for o in found] if isinstance(found, list) else None
    return None


def _parsed(overrides: list[str]) -> dict[str, str]:
    """["agent.alpha=0.3", "+x=1", "~y"] -> {"agent.alpha": "0.3", "x": "1", "y": "~"}."""
    out = {}
    for item in overrides:
        key, _, value = item.partition("=")
        if key.startswith("~"):
            key, value = key[1:], "~"
        out[key.lstrip("+")] = value
    return out


def labels_of(folders: list[Path]) -> list[str]:
    """Each folder's label: its overrides that differ between the folders (`key=value`,
    space-separated, `out` aside), else its folder name, else its path as given."""
    parsed = [_parsed(o) if o is not None else None for o in map(overrides_of, folders)]
    known = [p for p in parsed if p is not None]
    keys = sorted({k for p in known for k in p if k not in UNLABELLED})
    differing = [k for k in keys if len({p.get(k) for p in known}) > 1]
    labels = [
        " ".join(f"{k}={p[k]}" for k in differing if k in p) if p is not None else ""
        for p in parsed
    ]
    labels = [label or Path(f).name for label, f in zip(labels, folders)]
    if len(set(labels)) < len(labels):  # two folders alike: their paths tell them apart
        names = [Path(f).name for f in folders]
        labels = names if len(set(names)) == len(names) else [str(f) for f in folders]
    return labels
