"""The numpy-only model layer: parameters, the robot and its motor, reduced dynamics, closed forms,
section IV formulas, plans."""
