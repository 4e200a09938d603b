"""Named choices and constants the command line shows in its help, in a module that imports
nothing: ``drake-tail --help`` builds its parser from them without loading numpy or pydrake. The
modules that use them (:mod:`drake_tail.drake.diagrams`, :mod:`drake_tail.drake.flight_scenario`,
:mod:`drake_tail.analysis.monte_carlo`, :mod:`drake_tail.model.spatial_params`, the landing's
:mod:`drake_tail.drake.legged` modules and :mod:`drake_tail.analysis.landing_study`) import and
re-export them."""

__all__ = ["CONTROLLERS", "ENGINES", "ESTIMATOR_TYPES", "DEFAULT_CHUNK_SIZE",
           "DEFAULT_GEAR_MARGIN", "DEFAULT_RATE_TOLERANCE", "ROLL_TO_PITCH", "YAW_TO_PITCH",
           "APPENDAGE_MODES", "LEG_POLICIES", "STANCE_POLICIES", "CONTACT_MODELS",
           "DEFAULT_TIME_STEP", "DEFAULT_MU", "DEFAULT_RATE_ERRORS", "FORWARD_AXES"]

#: The maneuver controllers: body-angle and tail-angle feedback linearization (eqs. 17, 19) and
#: the open-loop bang-bang torque (eq. 12).
CONTROLLERS = ("body-angle", "tail-angle", "bang-bang")

#: The Monte Carlo engines: the vectorized batch integrator or one Drake simulation per flight.
ENGINES = ("batch", "drake")

#: The state estimators between the sensors and the controller (the robot file's
#: ``estimator.type``): none, Drake's first-order low-pass filter, a steady-state Kalman filter.
ESTIMATOR_TYPES = ("none", "lowpass", "kalman")

#: Flights per batch task (a chunk is one task on the pool or the cluster).
DEFAULT_CHUNK_SIZE = 2500

#: Success tolerance on |body rate| at touchdown [rad/s]: 1 rad/s turns the body by under 3 deg
#: during a 50 ms stance.
DEFAULT_RATE_TOLERANCE = 1.0

#: Ix / Iy and Iz / Iy of the default body (0.5 / 2.0, 2.2 / 2.0): the shape a planar design's
#: body (pitch inertia I0 only) is given in 3D unless Ix, Iz are set.
ROLL_TO_PITCH = 0.25
YAW_TO_PITCH = 1.1

#: Time margin of the gear study's lowest sufficient ratio: its maneuver time is at most
#: (1 - margin) x the required time (10 % of the requirement left for what the plan ignores).
DEFAULT_GEAR_MARGIN = 0.1

#: The landing's appendage modes: ``tail`` / ``wheel`` (the robot's, under its controller) or
#: ``none`` (its mass a rigid lump on the hinge).
APPENDAGE_MODES = ("tail", "wheel", "none")

#: The landing's leg policies: the pose held in the body frame, or the hips turned by the
#: measured pitch.
LEG_POLICIES = ("body", "world")

#: The landing's stance policies: the hinge held at its first-contact angle (``hold``), or the
#: flight's pitch controller kept on, stabilizing the body pitch at the touchdown target
#: (``stabilize``).
STANCE_POLICIES = ("hold", "stabilize")

#: The landing's contact models (Drake's names): point contact, or hydroelastic with point
#: contact where a geometry has no hydroelastic representation.
CONTACT_MODELS = ("point", "hydroelastic_with_fallback")

#: The landing plant's default time step [s]: SAP's usual 1 ms.
DEFAULT_TIME_STEP = 1e-3

#: The ground's default Coulomb friction coefficient (static = dynamic).
DEFAULT_MU = 0.8

#: The landing study's default sweep of lift-off pitch-rate errors [rad/s].
DEFAULT_RATE_ERRORS = (-3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0)

#: A robot model's forward axis in its base link's frame (``model.forward`` of a robot file,
#: ``import-robot --forward``); its z axis is up.
FORWARD_AXES = ("+x", "-x", "+y", "-y")
