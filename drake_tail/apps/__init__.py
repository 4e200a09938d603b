"""Whole jobs built on every layer below (``drake-tail reproduce``)."""
