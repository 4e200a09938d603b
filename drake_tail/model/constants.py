"""Named choices and constants the command line shows in its help, in a module that imports
nothing: ``drake-tail --help`` builds its parser from them without loading numpy or pydrake. The
modules that use them (:mod:`drake_tail.drake.diagrams`, :mod:`drake_tail.drake.flight_scenario`,
:mod:`drake_tail.analysis.monte_carlo`, :mod:`drake_tail.model.spatial_params`) import and
re-export them."""

__all__ = ["CONTROLLERS", "ENGINES", "DEFAULT_CHUNK_SIZE", "DEFAULT_RATE_TOLERANCE",
           "ROLL_TO_PITCH", "YAW_TO_PITCH"]

#: The maneuver controllers: body-angle and tail-angle feedback linearization (eqs. 17, 19) and
#: the open-loop bang-bang torque (eq. 12).
CONTROLLERS = ("body-angle", "tail-angle", "bang-bang")

#: The Monte Carlo engines: the vectorized batch integrator or one Drake simulation per flight.
ENGINES = ("batch", "drake")

#: Flights per batch task (a chunk is one task on the pool or the cluster).
DEFAULT_CHUNK_SIZE = 2500

#: Success tolerance on |body rate| at touchdown [rad/s]: 1 rad/s turns the body by under 3 deg
#: during a 50 ms stance.
DEFAULT_RATE_TOLERANCE = 1.0

#: Ix / Iy and Iz / Iy of the default body (0.5 / 2.0, 2.2 / 2.0): the shape a planar design's
#: body (pitch inertia I0 only) is given in 3D unless Ix, Iz are set.
ROLL_TO_PITCH = 0.25
YAW_TO_PITCH = 1.1
