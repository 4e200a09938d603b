"""The planar quadruped on the ground: legs, SAP contact, the landing and its verdict.

:mod:`~drake_tail.drake.legged.plant` (URDFs from parameters, the discrete plant, the ground),
:mod:`~drake_tail.drake.legged.systems` (leg targets, the contact supervisor),
:mod:`~drake_tail.drake.legged.scenario` (the typed settings),
:mod:`~drake_tail.drake.legged.landing` (``simulate_landing``) and
:mod:`~drake_tail.drake.legged.result` (``LandingResult`` and its ``failure_causes``).
"""

__all__ = []
