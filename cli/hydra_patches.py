"""shepherd-run's two changes to Hydra 1.3's command line (main() makes both): its refusals
of a bad config (an unknown key, a value its schema refuses, an override it cannot parse)
are one line and exit 2, as shepherd's own are; and the run mode comes from the command
line, without a composition of its own."""

from __future__ import annotations

import os
import sys


def hydra_error_line(err: Exception) -> str:
    """One line of a Hydra composition error (a value its schema refuses, an unknown key or
    group option, an override it cannot parse): its message and its OmegaConf cause's
    first line; a list Hydra prints one item a line ("Available options in 'agent':")
    comma-joined."""
    lines = [line.strip() for line in str(err).splitlines() if line.strip()]
    text, listing = (lines or [type(err).__name__])[0], False
    for line in lines[1:]:
        if listing and line.endswith(":"):  # the next section (the config search path)
            break
        if listing:
            text += ", " + line
        elif text.endswith(":"):
            text, listing = f"{text} {line}", True
        else:
            text += (" " if text.endswith(".") else "; ") + line
    cause = err.__cause__
    if cause is not None and str(cause).strip() and not isinstance(err, OSError):
        text += f" ({str(cause).strip().splitlines()[0]})"
    return text


def refuse_config_errors_in_one_line() -> None:
    """Make Hydra's refusals of a bad value (agent.n_step=2.5, agent.tiling_offsets=[1,3],
    an unknown key or group option) one line and exit 2, as shepherd's own are: Hydra
    reports them in several lines and exits 1. Hydra 1.3 has no public hook for it, so its
    reporter (hydra._internal.utils.run_and_report) is wrapped; any other error it reports
    as it did."""
    from hydra._internal import utils as hydra_utils
    from hydra.errors import ConfigCompositionException, OverrideParseException

    report = hydra_utils.run_and_report

    def in_one_line(func):
        try:
            return func()
        except (ConfigCompositionException, OverrideParseException) as err:
            if os.environ.get("HYDRA_FULL_ERROR") == "1":
                raise
            print(f"shepherd-run: error: {hydra_error_line(err)}", file=sys.stderr)
            sys.exit(2)

    hydra_utils.run_and_report = lambda func: report(lambda: in_one_line(func))


def mode_from_the_command_line(argv: list[str]) -> None:
    """Let the command line say whether this is a run or a multirun: Hydra 1.3 composes the
    whole config once only to read `hydra.mode` (Hydra.get_mode), then again to run, and
    with every agent preset in the defaults list each composition takes 1.5 s. For a
    config that does not set hydra.mode (no shipped one does:
    tests/harness/test_conf_layout.py) get_mode finds None, and Hydra then takes the mode
    from the -m flag and sets hydra.mode to it; this makes get_mode say None without the
    composition. Hydra's own still runs when the command line sets hydra.mode or adds a
    config folder, which may set it."""
    from hydra._internal.hydra import Hydra

    theirs = any(a in ("--config-dir", "-cd") or a.startswith("--config-dir=") for a in argv)
    theirs |= any(a.lstrip("+~").startswith(("hydra.mode", "hydra.searchpath")) for a in argv)
    if theirs:
        return
    own = Hydra.get_mode

    def get_mode(self, config_name, overrides):
        return None  # the composition would find None: the flag decides (_run_app)

    get_mode.hydras = own  # what it stands in for
    Hydra.get_mode = get_mode
