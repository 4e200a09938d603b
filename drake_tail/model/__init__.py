"""The numpy-only model layer: parameters, reduced dynamics, closed forms, section IV formulas, plans."""
