"""Output and input: atomic files, CSV tables, YAML scenarios and robot files."""
