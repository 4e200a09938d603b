"""The command line's one lazy-import point: what a command runs is loaded when it runs.

``drake-tail --help`` and ``drake-tail SUB --help`` only build the argparse parser, which needs
the standard library, numpy and the light ``drake_tail.model`` modules. The library functions a
command calls (in :mod:`drake_tail.apps` and :mod:`drake_tail.analysis`, which load pydrake,
matplotlib, scipy or dask) are named here instead of imported::

    run_maneuver = lazy("drake_tail.apps.maneuver", "run_maneuver")   # from M import name
    jobs = lazy("drake_tail.apps.spatial")                            # import M as jobs

and imported on first use (a call, an attribute, an item). An exception class to catch is read
off a module stand-in at the ``except`` clause (``except planner.PlanningError``), which Python
evaluates only when an exception arrives. ``tests/test_layers.py`` reads every ``lazy(...)`` as an
import of its module (so the layer rules hold for them) and allows this lazy form only in
:mod:`drake_tail.cli`.
"""

import importlib

__all__ = ["lazy"]


class _Lazy:
    """A stand-in for ``module`` (``name`` None) or ``module.name``, imported on first use."""

    __slots__ = ("_module", "_name", "_target")

    def __init__(self, module: str, name: "str | None"):
        object.__setattr__(self, "_module", module)
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_target", None)

    def _resolve(self):
        target = object.__getattribute__(self, "_target")
        if target is None:
            target = importlib.import_module(object.__getattribute__(self, "_module"))
            name = object.__getattribute__(self, "_name")
            if name is not None:
                target = getattr(target, name)
            object.__setattr__(self, "_target", target)
        return target

    def __call__(self, *args, **kwargs):
        return self._resolve()(*args, **kwargs)

    def __getattr__(self, attr):
        return getattr(self._resolve(), attr)

    def __getitem__(self, key):
        return self._resolve()[key]

    def __iter__(self):
        return iter(self._resolve())

    def __len__(self):
        return len(self._resolve())

    def __contains__(self, item):
        return item in self._resolve()

    def __repr__(self):
        name = object.__getattribute__(self, "_name")
        where = object.__getattribute__(self, "_module") + ("" if name is None else f".{name}")
        return f"lazy({where})"


def lazy(module: str, name: "str | None" = None):
    """A stand-in for ``from module import name`` (or ``import module`` without ``name``) that
    imports on first use.

    Parameters:
        module: the dotted module name, a string literal (the layer test reads it).
        name: the attribute of the module; None for the module itself.

    Returns:
        An object that forwards calls, attribute reads, items, iteration, ``len`` and ``in``
        to the imported object. It is not the object: use it where those suffice (not in an
        ``except`` clause, ``isinstance`` or a dataclass field list).
    """
    return _Lazy(module, name)
