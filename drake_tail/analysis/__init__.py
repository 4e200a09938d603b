"""Studies built on the model and Drake layers: sizing, screening, comparisons, sweeps,
Monte Carlo, the batch engine."""
