"""Reports from a results folder: statistics, tables, figures, steps to reach; never retrains.

`load`, `natural_key` and `write_report` are importable from here, each loaded on first use
(PEP 562): importing one report module (objective.py, for a run) does not load them all, and
no module of the package imports another through this one, so none forms an import cycle.
"""

#: the names this package offers, by the module that defines each
EXPORTS = {
    "load": "shepherd.report.load",
    "natural_key": "shepherd.report.tables",
    "write_report": "shepherd.report.write",
}
__all__ = sorted(EXPORTS)


def __getattr__(name: str):
    if name not in EXPORTS:
        raise AttributeError(f"module 'shepherd.report' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(EXPORTS[name]), name)
