"""The Drake layer: URDF plants, LeafSystems, Diagrams, simulation and trajectory optimization."""
