"""Thin command-line entry points; the work happens in `shepherd`."""
