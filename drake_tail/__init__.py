"""drake-tail: the planar body + tail / reaction-wheel template of

    "On Quadruped Attitude Dynamics and Control Using Reaction Wheels and Tails"

as a Drake systems-framework model.

This top-level package is the facade: the main entry points, importable as ``drake_tail.X``.
Everything else lives in the layer packages (``model``, ``symbolic``, ``drake``, ``io``,
``analysis``, ``viz``, ``apps``, ``cli``; see the README's module map), which never import this
facade. Its names load on first use: importing the package loads nothing heavy; asking for
:func:`simulate` or :func:`simulate_flight` loads pydrake.

* :func:`simulate` - one closed-loop maneuver on the URDF MultibodyPlant (paper V-VI).
* :func:`simulate_flight` - one flight phase with gravity and touchdown (Table I).
* :func:`simulate_landing` - the planar quadruped's flight and first stance on Drake's SAP
  contact, with its landing verdict (docs/landing.md).
* :class:`TemplateParams`, :func:`paper_tail`, :func:`paper_wheel`, :func:`paper_preset` - the
  template's parameters and the paper's designs.
* :class:`DrakeTailError` - every library error about an input (``field`` names it);
  :class:`ParameterError` - a template parameter out of range.
"""

from importlib import import_module as _import_module

#: Where each entry point is defined. The names are loaded on first use (PEP 562), so that
#: importing a layer (``drake_tail.cli`` for ``drake-tail --help``) does not load pydrake.
_ENTRY_POINTS = {
    "simulate_flight": "drake_tail.drake.flight", "simulate": "drake_tail.drake.maneuver",
    "simulate_landing": "drake_tail.drake.legged.landing",
    "DrakeTailError": "drake_tail.model.errors", "ParameterError": "drake_tail.model.params",
    "TemplateParams": "drake_tail.model.params", "paper_preset": "drake_tail.model.params",
    "paper_tail": "drake_tail.model.params", "paper_wheel": "drake_tail.model.params",
}

__all__ = ["DrakeTailError", "ParameterError", "TemplateParams", "__version__", "paper_preset",
           "paper_tail", "paper_wheel", "simulate", "simulate_flight", "simulate_landing"]


def __getattr__(name: str):
    """Load an entry point of :data:`_ENTRY_POINTS` (or ``__version__``, read by
    importlib.metadata, itself slow to import) when it is first asked for."""
    if name == "__version__":
        value = _import_module("importlib.metadata").version("drake-tail")
        globals()[name] = value
        return value
    module = _ENTRY_POINTS.get(name)
    if module is None:
        raise AttributeError(f"module 'drake_tail' has no attribute {name!r}")
    value = getattr(_import_module(module), name)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_ENTRY_POINTS) | {"__version__"})
