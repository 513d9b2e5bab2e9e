"""The config checks' small refusals: a checked value or a ConfigError naming the key, what
is allowed and what was given (shepherd.checks' ValueErrors turned into the user's error)."""

from __future__ import annotations

from shepherd.checks import safe_name
from shepherd.harness.schema import ConfigError


def positive(name: str, value) -> int:
    """`value`, an integer >= 1, else ConfigError naming `name`."""
    from shepherd.checks import positive_int

    try:
        return positive_int(name, value)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def one_of(name: str, value, allowed) -> str:
    """`value`, one of `allowed`, else ConfigError listing them."""
    if value not in allowed:
        raise ConfigError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
    return value


def checked(rule, key: str, value):
    """`rule(key, value)` (a shepherd.checks rule), its ValueError as a ConfigError."""
    try:
        return rule(key, value)
    except ValueError as err:
        raise ConfigError(str(err)) from None


def check_name(key: str, value, rule=safe_name) -> None:
    """A name that labels results and names folders (shepherd.checks.safe_name)."""
    checked(rule, key, value)
