"""Reports from a results folder: statistics, tables, figures, steps to reach; never retrains.

`load`, `natural_key` and `write_report` are importable from here. `load` is bound at once,
as its name is also its module's (shepherd.report.load: importing that module would bind
the module to the name); the other two on first use (PEP 562), so importing one report
module (objective.py, for a run) does not load write.py's figures. No module of the
package imports another through this one, so none forms an import cycle.
"""

from shepherd.report.load import load

#: the names loaded on first use, by the module that defines each
LAZY = {"natural_key": "shepherd.report.tables", "write_report": "shepherd.report.write"}
__all__ = ["load", "natural_key", "write_report"]


def __getattr__(name: str):
    if name not in LAZY:
        raise AttributeError(f"module 'shepherd.report' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(LAZY[name]), name)
