"""Kinds shepherd and multi: a Shepherd of Ids at one resolution, or a Multi-Shepherd of one
per resolution. Their builders, value checks and derived names, for the registry
(`shepherd.harness.kinds.KINDS`)."""

from __future__ import annotations

import math

from shepherd.harness.check_common import one_of, positive
from shepherd.harness.schema import ConfigError

#: The tabular Q-learners' arguments (the Shepherds' and kind monolithic's)
LEARNER_KEYS = ("alpha", "gamma", "epsilon", "q_init")


def learner_args(spec: dict) -> dict:
    """The tabular Q-learners' arguments."""
    return {k: spec[k] for k in LEARNER_KEYS}


def shepherd_args(spec: dict) -> dict:
    """A Shepherd's arguments from a composition's spec."""
    return dict(
        learner_args(spec),
        target=spec["target"],
        green_weight=spec["green_weight"],
        red_weight=spec["red_weight"],
        red_scale=spec.get("red_scale", "fixed"),
        velocity_bins=spec["velocity_bins"],
        velocity_scale=spec["velocity_scale"],
        velocity_edges=spec.get("velocity_edges"),
        shared=spec["shared"],
        n_step=spec.get("n_step", 1),
        n_step_max=spec.get("n_step_max", False),
    )


def build_shepherd(spec: dict, rules, e: int, rngs: list):
    """One Shepherd at `resolutions[0]` for E runs (T offset tilings of it when tilings > 1)."""
    from shepherd.agents.shepherd import Shepherd

    tilings = spec.get("tilings", 1)
    if tilings != 1:
        from shepherd.agents.tiles import TiledShepherd

        offsets = spec.get("tiling_offsets", "diagonal")
        return TiledShepherd(
            spec["resolutions"][0], rules, e, rngs, tilings, offsets=offsets, **shepherd_args(spec)
        )
    return Shepherd(spec["resolutions"][0], rules, e, rngs, **shepherd_args(spec))


def build_multi(spec: dict, rules, e: int, rngs: list):
    """A Multi-Shepherd of one Shepherd per resolution for E runs; it draws for them all."""
    from shepherd.agents.multi import MultiShepherd

    shepherd = shepherd_args(spec)
    shepherd.pop("epsilon")
    return MultiShepherd.of(
        spec["resolutions"],
        rules,
        e,
        rngs,
        spec["priorities"],
        spec["mode"],
        spec["tolerance"],
        spec["epsilon"],
        red_weights=spec.get("red_weights"),
        tilings=spec.get("tilings", 1),
        tiling_offsets=spec.get("tiling_offsets", "diagonal"),
        **shepherd,
    )


def _needs_resolution(spec: dict) -> None:
    if not spec["resolutions"]:
        raise ConfigError(
            f"agent.resolutions must list at least one resolution for kind "
            f"{spec['kind']}, got {spec['resolutions']!r}"
        )


def shepherd_name(spec: dict) -> str:
    """N<resolution> and the learning suffix: N7, N7_t4_m5."""
    _needs_resolution(spec)
    return f"N{spec['resolutions'][0]}" + _learning_suffix(spec)


def multi_name(spec: dict) -> str:
    """multi_<resolutions> and the learning suffix: multi_3_7_23, multi_3_7_23_t4."""
    _needs_resolution(spec)
    return "multi_" + "_".join(str(n) for n in spec["resolutions"]) + _learning_suffix(spec)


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


def check_learner(spec: dict, where: str) -> None:
    """A tabular learner's grid and rates: resolutions (at least one), offset_resolution,
    alpha, gamma and epsilon in [0, 1]."""
    if not spec["resolutions"]:
        raise ConfigError(f"agent.resolutions {where} must list at least one resolution")
    for n in spec["resolutions"]:
        positive(f"agent.resolutions {where}", n)
    positive(f"agent.offset_resolution {where}", spec["offset_resolution"])
    for key in ("alpha", "gamma", "epsilon"):
        if not 0.0 <= spec[key] <= 1.0:
            raise ConfigError(f"agent.{key} {where} must be in [0, 1], got {spec[key]!r}")


def check_shepherds(spec: dict, where: str) -> None:
    """A Shepherd's or Multi-Shepherd's values, without building it (N90 is 1.3 GB)."""
    from shepherd.agents.ids import TARGETS
    from shepherd.agents.multi import COMBINATION_MODES
    from shepherd.agents.shepherd import RED_SCALES

    check_learner(spec, where)
    positive(f"agent.velocity_bins {where}", spec["velocity_bins"])
    if spec["velocity_scale"] is not None and not spec["velocity_scale"] > 0:
        raise ConfigError(
            f"agent.velocity_scale {where} must be a positive number of px/s "
            f"or null, got {spec['velocity_scale']!r}"
        )
    _check_velocity_edges(spec, where)
    one_of(f"agent.target {where}", spec["target"], TARGETS)
    one_of(f"agent.mode {where}", spec["mode"], COMBINATION_MODES)
    one_of(f"agent.red_scale {where}", spec.get("red_scale", "fixed"), RED_SCALES)
    _check_n_step(spec, where)
    if spec["kind"] == "shepherd" and len(spec["resolutions"]) != 1:
        raise ConfigError(
            f"agent.resolutions {where}: a shepherd has one resolution, got "
            f"{spec['resolutions']} (use kind=multi for several)"
        )
    _check_per_resolution(spec, where)
    _check_tilings(spec, where)
    _check_replay(spec, where)
    _check_hold_until(spec, where)


HOLD_UNTIL = ("steps", "cell")


def _check_hold_until(spec: dict, where: str) -> None:
    """hold_until: steps or cell; cell with one-step targets and no replay; hold_unit an
    integer >= 1 (or null) with cell only."""
    until, unit = spec.get("hold_until", "steps"), spec.get("hold_unit")
    one_of(f"agent.hold_until {where}", until, HOLD_UNTIL)
    if unit is not None:
        if until != "cell":
            raise ConfigError(
                f"agent.hold_unit {where} is the steps gamma discounts when decisions end on "
                f"a cell change: it needs agent.hold_until=cell; got hold_until {until}"
            )
        positive(f"agent.hold_unit {where}", unit)
    if until == "cell" and (spec.get("n_step", 1) != 1 or spec.get("replay", 0)):
        raise ConfigError(
            f"agent.hold_until=cell {where} learns each decision once, with its own "
            "discount: it takes neither agent.n_step > 1 nor agent.replay; got n_step "
            f"{spec.get('n_step', 1)}, replay {spec.get('replay', 0)}"
        )


#: the most transitions replayed per transition: each costs a learn step
MAX_REPLAY = 1000


def _check_replay(spec: dict, where: str) -> None:
    """replay: an integer >= 0, one-step targets only (a replayed transition has no ring of
    the steps after it)."""
    value = spec.get("replay", 0)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_REPLAY:
        raise ConfigError(
            f"agent.replay {where} must be an integer in [0, {MAX_REPLAY}] (past transitions "
            f"learned again after each one; 0: none), got {value!r}"
        )
    if value and spec.get("n_step", 1) != 1:
        raise ConfigError(
            f"agent.replay {where} needs one-step targets (agent.n_step 1): a replayed "
            f"transition has no steps after it to bootstrap from; got n_step {spec['n_step']}"
        )


#: the most offset tilings of a resolution: each is a whole Shepherd (T tilings cost T times
#: one's memory and time, and numba compiles the stack's step anew for each count)
MAX_TILINGS = 32


def _check_tilings(spec: dict, where: str) -> None:
    """tilings: a positive integer up to MAX_TILINGS, or (multi) a list of one per
    resolution; tiling_offsets other than diagonal with more than one tiling only."""
    value, resolutions = spec.get("tilings", 1), spec["resolutions"]
    many = isinstance(value, (list, tuple)) and spec["kind"] == "multi"
    values = list(value) if many else [value]
    if (many and len(values) != len(resolutions)) or not _counts(values):
        per = f", or a list of one per resolution {resolutions}" if spec["kind"] == "multi" else ""
        raise ConfigError(
            f"agent.tilings {where} must be a positive integer (offset tilings){per}; got {value!r}"
        )
    if max(values) > MAX_TILINGS:
        raise ConfigError(
            f"agent.tilings {where} must be at most {MAX_TILINGS} per resolution (each tiling "
            f"is a whole Shepherd: T tilings cost T times its memory and time; the shipped "
            f"experiments use up to 8); got {value!r}"
        )
    if values != [1] * len(values) and spec.get("events"):
        raise ConfigError(
            f"agent.tilings {where} cannot be combined with agent.events (a tiled Shepherd "
            f"takes no attention weights); got tilings {value!r}"
        )
    from shepherd.agents.tiles import TILING_OFFSETS

    offsets = spec.get("tiling_offsets", "diagonal")
    one_of(f"agent.tiling_offsets {where}", offsets, TILING_OFFSETS)
    if offsets != "diagonal" and values == [1] * len(values):
        raise ConfigError(
            f"agent.tiling_offsets {where} {offsets} needs agent.tilings > 1 (one tiling "
            "has no offsets)"
        )


def _check_per_resolution(spec: dict, where: str) -> None:
    """priorities and red_weights: one number per resolution, and red_weights multi's only."""
    for key in ("priorities", "red_weights"):
        values = spec.get(key)
        if spec["kind"] != "multi" or values is None:
            continue
        if len(values) != len(spec["resolutions"]) or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values
        ):
            raise ConfigError(
                f"agent.{key} {where} must give one finite number per "
                f"resolution {spec['resolutions']}, or null; got {list(values)!r}"
            )
    if spec.get("red_weights") is not None and spec["kind"] != "multi":
        raise ConfigError(
            f"agent.red_weights {where} is for kind=multi (one per resolution); "
            f"a {spec['kind']} takes agent.red_weight"
        )


def _check_n_step(spec: dict, where: str) -> None:
    """n_step an integer >= 1, not with target combined; n_step_max a bool, with n_step > 1."""
    n = spec.get("n_step", 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"agent.n_step {where} must be an integer >= 1 (1: one-step), got {n!r}")
    if n > 1 and spec["target"] == "combined":
        raise ConfigError(
            f"agent.n_step {where} > 1 needs agent.target max or mean, got target combined"
        )
    best = spec.get("n_step_max", False)
    if not isinstance(best, bool):
        raise ConfigError(f"agent.n_step_max {where} must be true or false, got {best!r}")
    if best and n == 1:
        raise ConfigError(f"agent.n_step_max {where} needs agent.n_step > 1 (got 1)")


def _check_velocity_edges(spec: dict, where: str) -> None:
    """velocity_edges: strictly increasing numbers making velocity_bins bins, or null."""
    edges = spec.get("velocity_edges")
    if edges is None:
        return
    from shepherd.agents.grid import EdgeGrid

    try:  # EdgeGrid's own check, on numbers only (numpy would take True as 1.0)
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in edges):
            raise ValueError
        EdgeGrid(edges, dims=1)
    except ValueError:
        raise ConfigError(
            f"agent.velocity_edges {where} must be strictly increasing numbers "
            f"(px/s), at least one, or null; got {list(edges)!r}"
        ) from None
    if spec["velocity_bins"] != len(edges) + 1:
        raise ConfigError(
            f"agent.velocity_edges {where} make {len(edges) + 1} bins per axis: "
            f"set agent.velocity_bins={len(edges) + 1} (got "
            f"{spec['velocity_bins']})"
        )


def q_bytes(spec: dict, dims: int = 2, first_only: bool = False) -> int:
    """The float32 Q-values one run of a Shepherd composition holds at most: each
    resolution's tilings (a shifted tiling has N + 1 bins per axis; `first_only`: a
    Shepherd's first resolution alone) and every Shepherd its agent events add (a removed
    one counted as held: its tables go when the garbage collector next runs)."""
    from shepherd.harness.events import agent_events

    resolutions = spec["resolutions"][:1] if first_only else spec["resolutions"]
    tilings = spec.get("tilings", 1)
    per = list(tilings) if isinstance(tilings, (list, tuple)) else [tilings] * len(resolutions)
    held = sum(
        table_bytes(spec, n, dims) + (t - 1) * table_bytes(spec, n + 1, dims)
        for n, t in zip(resolutions, per)
    )
    added = [e.change.resolution for e in agent_events(spec) if e.what == "add"]
    return held + sum(table_bytes(spec, n, dims) for n in added)


def table_bytes(spec: dict, n: int, dims: int) -> int:
    """One Shepherd's float32 Q-values on an n^D grid."""
    # D axes, A = 2D + 1 actions (+1: the brake), V^D velocity cells
    d, a = dims, 2 * dims + 1 + bool(spec.get("brake"))
    v = spec.get("velocity_bins", 1) ** d
    if spec.get("shared"):  # (3^D V^D, A, (2N-1)^D) per run
        return 3**d * v * a * (2 * n - 1) ** d * 4
    return n**d * v * a * n**d * 4  # (N^D V^D, A, N^D)
