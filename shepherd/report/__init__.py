"""Reports from a results folder: statistics, tables, figures, steps to reach; never retrains."""

from shepherd.report.load import load
from shepherd.report.tables import natural_key
from shepherd.report.write import write_report

__all__ = ["load", "natural_key", "write_report"]
