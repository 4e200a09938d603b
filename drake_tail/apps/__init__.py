"""Whole jobs built on every layer below: one function per ``drake-tail`` command that computes
and writes a result set, returning a JSON-ready summary."""
