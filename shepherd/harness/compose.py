"""An experiment's compositions resolved to specs: each one's starting agent (a preset,
`agent`, or its kind's preset), its own keys over it, its kind's keys only, its name."""

from __future__ import annotations

from dataclasses import asdict

from shepherd.harness.kinds import AGENT_KINDS, KINDS, spec_of
from shepherd.harness.schema import AgentConfig, ConfigError
from shepherd.lifelong.events import EVENTFUL_KINDS

AGENT_KEYS = tuple(AgentConfig.__dataclass_fields__)
#: The keys a composition may hold: AgentConfig's and `preset`.
COMPOSITION_KEYS = AGENT_KEYS + ("preset",)


#: The keys a composition's derived name reads (`composition_name`)
NAME_KEYS = ("name", "kind", "resolutions", "tilings", "tiling_offsets", "n_step", "n_step_max")


def composition_name(spec: dict) -> str:
    """The composition's `name`, or one derived from its kind and resolutions (N7,
    multi_3_7_23, random). Raises ConfigError if a Shepherd's name would need a resolution
    and there is none."""
    if spec.get("name"):
        return str(spec["name"])
    if spec["kind"] in ("shepherd", "multi") and not spec["resolutions"]:
        raise ConfigError(
            f"agent.resolutions must list at least one resolution for kind "
            f"{spec['kind']}, got {spec['resolutions']!r}"
        )
    if spec["kind"] == "shepherd":
        return f"N{spec['resolutions'][0]}" + _learning_suffix(spec)
    if spec["kind"] == "multi":
        return "multi_" + "_".join(str(n) for n in spec["resolutions"]) + _learning_suffix(spec)
    return spec["kind"]


def _learning_suffix(spec: dict) -> str:
    """ "" for one tiling and one-step targets; else _t<T> (per resolution: _t4_4_1) and
    _n<n> (_m<n>: the max over horizons 1..n), so that a tiled or n-step composition is not
    named as its plain twin: N7_t4_m5, multi_3_7_23_t4."""
    suffix = ""
    tilings = spec.get("tilings", 1)
    per = tilings if isinstance(tilings, list | tuple) else [tilings]
    if _counts(per) and any(t > 1 for t in per):
        suffix += "_t" + "_".join(str(t) for t in per)
        if spec.get("tiling_offsets", "diagonal") == "uneven":
            suffix += "u"
    n_step = spec.get("n_step", 1)
    if _counts([n_step]) and n_step > 1:
        suffix += f"_{'m' if spec.get('n_step_max') else 'n'}{n_step}"
    return suffix


def _counts(values) -> bool:
    """Whether all are integers >= 1 (a bad value names no suffix: its check says why)."""
    return all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in values)


def preset(cfg: dict, name, why: str = "preset") -> dict:
    """The loaded preset `name` (a `presets` entry) over AgentConfig's defaults, else
    ConfigError naming those loaded, or the preset's keys AgentConfig has not."""
    presets = cfg.get("presets") or {}
    if not isinstance(name, str) or name not in presets:
        raise ConfigError(
            f"{why} {name!r} is not a loaded preset; loaded: {', '.join(sorted(presets))} "
            f"(an experiment loads conf/agent/<name>.yaml with `- /agent@presets.<name>: "
            f"<name>` in its defaults list; on the command line +agent@presets.<name>=<name>)"
        )
    unknown = set(presets[name]) - set(AGENT_KEYS)
    if unknown:
        raise ConfigError(
            f"unknown key(s) {sorted(unknown)} in presets.{name}; allowed: {sorted(AGENT_KEYS)}"
        )
    # a preset holds its keys as written (Config.presets is untyped, as compositions are):
    # the spec and so the run hash keep [0, 0, -1] as the experiments wrote it inline
    return {**asdict(AgentConfig()), **presets[name]}


def _start(cfg: dict, item: dict) -> dict:
    """The agent a composition starts from: its preset, else `agent` if the composition
    keeps agent's kind, else its kind's own preset (so a {kind: monolithic} composition
    over a tuned Shepherd takes conf/agent/monolithic.yaml's gamma, not the Shepherd's)."""
    if "preset" in item:
        return preset(cfg, item["preset"], "preset")
    kind = item.get("kind", cfg["agent"]["kind"])
    if kind == cfg["agent"]["kind"]:
        return cfg["agent"]
    if kind not in KINDS:
        raise ConfigError(f"agent.kind must be one of {', '.join(AGENT_KINDS)}; got {kind!r}")
    return preset(cfg, KINDS[kind].preset, f"kind {kind} starts from its preset, but")


def compositions(cfg: dict) -> list[dict]:
    """The experiment's agents as specs, in the experiment's order."""
    specs = []
    items = cfg["experiment"]["compositions"]
    for index, item in enumerate(items or [{}]):
        where = f"experiment.compositions[{index}]: " if items else ""
        unknown = set(item) - set(COMPOSITION_KEYS)
        if unknown:
            raise ConfigError(
                f"unknown key(s) {sorted(unknown)} in a composition of experiment "
                f"{cfg['experiment']['name']}; allowed: {sorted(COMPOSITION_KEYS)}"
            )
        try:
            values = {**_start(cfg, item), **{k: v for k, v in item.items() if k != "preset"}}
            if values["kind"] not in KINDS:
                raise ConfigError(
                    f"agent.kind must be one of {', '.join(AGENT_KINDS)}; got {values['kind']!r}"
                )
            if values.get("events") and values["kind"] not in EVENTFUL_KINDS:
                # checked before spec_of, which keeps a kind's own keys only
                raise ConfigError(
                    f"agent.events: kind {values['kind']} takes no agent events; kinds "
                    f"{', '.join(EVENTFUL_KINDS)} do (task events go in env.events)"
                )
            if values.get("weights", "given") != "given" and values["kind"] not in EVENTFUL_KINDS:
                raise ConfigError(  # spec_of would drop it: the agent would read no weights
                    f"agent.weights {values['weights']}: kind {values['kind']} reads no goal "
                    f"kind weights; kinds {', '.join(EVENTFUL_KINDS)} do"
                )
            spec = spec_of(values)
            spec["name"] = composition_name(spec)
        except ConfigError as err:
            raise ConfigError(f"{where}{err}") from None
        specs.append(spec)
    names = [s["name"] for s in specs]
    if len(set(names)) != len(names):
        raise ConfigError(f"composition names must differ, got {names}")
    return specs
