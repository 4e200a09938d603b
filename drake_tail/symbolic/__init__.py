"""The symbolic layer (pydrake.symbolic): derivations, integrability, mechanical connections."""
