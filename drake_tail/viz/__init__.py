"""Figures (matplotlib, one shared style) and Meshcat replays."""
