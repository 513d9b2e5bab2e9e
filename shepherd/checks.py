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
#: Words that dataset readers turn into values when they read a hive partition (`agent=<name>`):
#: polars reads true/false as booleans and NaN as a float, DuckDB reads infinity and epoch as
#: dates (any case). With digits first (7, 007, 1.5, 0x10, 2024-01-01) pyarrow, pandas,
#: polars or DuckDB read numbers, dates or times, and pool 7 with 007. Measured on each reader
#: docs/store.md shows (tests/harness/test_dataset.py).
CODED_WORDS = ("true", "false", "nan", "inf", "infinity", "epoch")
COMPOSITION_RULE = (
    "a composition name must start with a letter and not be one of "
    + ", ".join(CODED_WORDS)
    + " (any case): dataset readers parse the partition agent=<name> of other names as "
    "numbers, dates or booleans, and pool names such as 7 and 007"
)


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


def reads_back(name: str) -> bool:
    """Whether composition `name` (a safe name) reads back as itself, a string, from the
    partition agent=<name> by every dataset reader (`CODED_WORDS`)."""
    return name[:1].isascii() and name[:1].isalpha() and name.lower() not in CODED_WORDS


def composition_name(name: str, value) -> str:
    """`value` if it is a safe name (`safe_name`) that reads back from the store's dataset
    as itself (`reads_back`), else ValueError naming the rule."""
    safe_name(name, value)
    if not reads_back(value):
        raise ValueError(f"{name}: {COMPOSITION_RULE}; got {value!r}")
    return value
