"""The type checks of presets and compositions: plain mappings in the config, checked
against AgentConfig's types as Hydra checks `agent`."""

from __future__ import annotations

import math
import re
from dataclasses import fields

from shepherd.harness.compose import preset
from shepherd.harness.schema import AgentConfig, ConfigError


def check_composition_types(cfg: dict) -> None:
    """Check each preset's and composition's keys against AgentConfig's types, as Hydra
    checks `agent`.

    Presets and compositions are plain mappings (Config.presets and
    ExperimentConfig.compositions hold dict[str, Any]), so Hydra lets `alpha: abc` or
    `resolutions: 7` through. Each is merged onto the typed AgentConfig to see if OmegaConf
    would take it, and refused if it would not or if the merge would have to convert the
    value (a str '0.3' for a float, 1 for a bool): the spec keeps the value as written,
    since run hashes are a fingerprint of it, so only values the merge leaves as they are
    (an int for a float: 1 == 1.0) may pass."""
    for name, values in (cfg.get("presets") or {}).items():
        preset(cfg, name)  # its keys
        _check_types(f"presets.{name}", values)
    for index, item in enumerate(cfg["experiment"]["compositions"] or []):
        where = f"experiment.compositions[{index}]"
        if isinstance(item.get("name"), str):
            where += f" ({item['name']})"
        _check_types(where, item)


def _check_types(where: str, item: dict) -> None:
    from omegaconf import OmegaConf
    from omegaconf.errors import ValidationError

    types = {f.name: f.type for f in fields(AgentConfig)}
    known = {k: v for k, v in item.items() if k in types}  # unknown: compositions()
    # a typed merge costs ~15 ms and a check merges every preset (~20): one merge per
    # distinct item and process (repr tells 1 from 1.0 and True, and '0.3' from 0.3)
    memo = repr(sorted(known.items()))
    if memo not in _TYPED:
        if None not in _TYPED or len(_TYPED) > 4096:  # the first, or a long search's 4096th
            _TYPED.clear()
            _TYPED[None] = OmegaConf.structured(AgentConfig)
        try:
            _TYPED[memo] = OmegaConf.to_container(OmegaConf.merge(_TYPED[None], known))
        except ValidationError as err:
            _TYPED[memo] = err
    typed = _TYPED[memo]
    if isinstance(typed, ValidationError):
        err = typed
        key = re.split(r"[.\[]", err.full_key or "", maxsplit=1)[0]
        if key not in known:
            raise ConfigError(f"{where}: {str(err).splitlines()[0]}") from None
        typed = {key: _NOT_TAKEN}
    for key, value in known.items():
        if not _unchanged(value, typed.get(key, value)):
            raise ConfigError(
                f"{where}: {key} must be of type {types[key]} (as agent.{key}), got {value!r}"
            )


_NOT_TAKEN = object()  # the typed merge refused the value
_TYPED: dict = {}  # _check_types' merges: item repr -> typed item or its error; None -> schema


def _unchanged(raw, typed) -> bool:
    """Whether the typed merge kept `raw` as it is: equal, and a bool, str, list or mapping
    where it was one (so 1 for True or '0.3' for 0.3 count as changed, 0 for 0.0 not)."""
    if isinstance(raw, (list, tuple)) or isinstance(typed, (list, tuple)):
        return (
            isinstance(raw, (list, tuple))
            and isinstance(typed, (list, tuple))
            and len(raw) == len(typed)
            and all(map(_unchanged, raw, typed))
        )
    if isinstance(raw, dict) or isinstance(typed, dict):
        return (
            isinstance(raw, dict)
            and isinstance(typed, dict)
            and raw.keys() == typed.keys()
            and all(_unchanged(raw[k], typed[k]) for k in raw)
        )
    for kind in (bool, str):
        if isinstance(raw, kind) != isinstance(typed, kind):
            return False
    if isinstance(raw, float) and isinstance(typed, float) and math.isnan(raw):
        return math.isnan(typed)  # NaN is kept; the finiteness check names it
    return raw == typed
