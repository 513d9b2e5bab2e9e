"""Argument checks shared by the game, the agents and the configs: a ValueError that names
the argument, the allowed values and what was given."""

from __future__ import annotations

import numbers
import re

import numpy as np

#: Names that label results (compositions, experiments) and become folder names in the
#: store (`agent=<name>`): letters, digits, `_ . + -`, not starting with `.` or `-`, 1-100
#: characters. No `/`, `..` or `=`, so a name cannot leave its folder, hide, read as an
#: option or break the hive-style `key=value` folders.
NAME_PATTERN = r"[A-Za-z0-9_+][A-Za-z0-9_.+-]{0,99}"
NAME_RULE = "letters, digits, _ . + -, not starting with . or -, 1-100 characters"


def positive_int(name: str, value) -> int:
    """`value` as an int if it is an integer >= 1 (bools refused), else ValueError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


def finite_number(name: str, value) -> float:
    """`value` as a float if it is a finite real number (bools refused), else ValueError."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    return float(value)


def probability(name: str, value) -> float:
    """`value` as a float if it is a number in [0, 1], else ValueError."""
    value = finite_number(name, value)
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return value


def share(name: str, value) -> float:
    """`value` as a float if it is a number in (0, 1] (a share that can be reached: not 0),
    else ValueError."""
    value = finite_number(name, value)
    if not 0.0 < value <= 1.0:
        raise ValueError(f"{name} must be in (0, 1], got {value!r}")
    return value


def positive_number(name: str, value) -> float:
    """`value` as a float if it is a finite number > 0, else ValueError."""
    value = finite_number(name, value)
    if not value > 0.0:
        raise ValueError(f"{name} must be a number > 0, got {value!r}")
    return value


def safe_name(name: str, value) -> str:
    """`value` if it is a string matching NAME_PATTERN (a whole match), else ValueError."""
    if not isinstance(value, str) or re.fullmatch(NAME_PATTERN, value) is None:
        raise ValueError(f"{name} must match {NAME_PATTERN} ({NAME_RULE}), got {value!r}")
    return value
