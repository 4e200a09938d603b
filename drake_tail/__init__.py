"""drake-tail: the planar body + tail / reaction-wheel template of

    "On Quadruped Attitude Dynamics and Control Using Reaction Wheels and Tails"

as a Drake systems-framework model.

This top-level package is the facade: the main entry points, importable as ``drake_tail.X``.
Everything else lives in the layer packages (``model``, ``symbolic``, ``drake``, ``io``,
``analysis``, ``viz``, ``apps``, ``cli``; see the README's module map), which never import this
facade. Importing it loads pydrake (for :func:`simulate` and :func:`simulate_flight`).

* :func:`simulate` - one closed-loop maneuver on the URDF MultibodyPlant (paper V-VI).
* :func:`simulate_flight` - one flight phase with gravity and touchdown (Table I).
* :class:`TemplateParams`, :func:`paper_tail`, :func:`paper_wheel`, :func:`paper_preset` - the
  template's parameters and the paper's designs.
* :class:`DrakeTailError` - every library error about an input (``field`` names it);
  :class:`ParameterError` - a template parameter out of range.
"""

from importlib.metadata import version as _version

from drake_tail.drake.flight import simulate_flight
from drake_tail.drake.maneuver import simulate
from drake_tail.model.errors import DrakeTailError
from drake_tail.model.params import (
    ParameterError,
    TemplateParams,
    paper_preset,
    paper_tail,
    paper_wheel,
)

__version__ = _version("drake-tail")

__all__ = ["DrakeTailError", "ParameterError", "TemplateParams", "__version__", "paper_preset",
           "paper_tail", "paper_wheel", "simulate", "simulate_flight"]
