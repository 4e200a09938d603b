"""The landing's LeafSystems: the legs' PD targets and the supervisor that reads Drake's contact
results, latches the first contact and hands the hinge from the flight controller to the stance
policy.

:class:`LegTargets` turns the nominal leg trajectory (Drake's ``TrajectorySource`` of the
flight pose -> landing pose ``PiecewisePolynomial``, ``[q, qdot]``) into the desired state of the
legs' implicit PD (the plant's desired-state input of the legs' model instance). With the leg
policy ``"body"`` the pose is held in the body frame; with ``"world"`` the hips are turned by the
body's measured pitch (``hip - theta``, rate ``- thetadot``), so the legs keep the pose relative
to the vertical: the feet are placed by the body's pitch (legs that aim, without an appendage).

:class:`LandingSupervisor` reads the plant's ``ContactResults`` every step (point pairs and
hydroelastic surfaces; every robot geometry's role, foot/body/appendage, from its GeometryId) and
outputs a contact summary (:data:`CONTACT_COLUMNS`) for the logs. Its discrete state latches the
first robot-ground contact (time and hinge angle). Until then its ``hinge_torque`` output passes
the flight controller's torque through; from then on it is the stance policy: ``"hold"``, a PD
holding the hinge at its angle at first contact, ``kp (q_hold - q) - kd qdot`` with the loop's
natural frequency :data:`HOLD_FREQUENCY` on the appendage's inertia about the hinge, or
``"stabilize"``, the flight controller's torque passed on (the body-angle controller keeps
driving the body pitch to the touchdown target, its plan held there). The motor's envelope after
the supervisor limits the torque either way.

:class:`GroundClearance` is the continuous flight's contact witness: the height above the ground
plane ``z = 0`` of the robot's lowest collision point, from the plant's body poses and each
collision geometry's shape and pose on its body (SceneGraph's model inspector; spheres and
boxes: a box's lowest point is its centre's height minus ``sum_i |R_zi| h_i`` over its half
sizes ``h_i``), with a Drake witness function that ends the simulation where it reaches zero.
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Sphere
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import (
    BasicVector,
    EventStatus,
    LeafSystem,
    UnrestrictedUpdateEvent,
    WitnessFunctionDirection,
)

from drake_tail.model.constants import LEG_POLICIES, STANCE_POLICIES

__all__ = ["LEG_POLICIES", "STANCE_POLICIES", "CONTACT_COLUMNS", "ROLES", "HOLD_FREQUENCY",
           "LegTargets", "LandingSupervisor", "GroundClearance", "contact_columns", "hold_gains"]


#: Roles of the robot's collision geometries.
ROLES = ("front_foot", "hind_foot", "body", "appendage")

#: The supervisor's contact summary, one row per step: per role the number of contacts, the
#: normal force on the robot [N] (along the ground's +z), the tangential force [N] (+x); per foot
#: the contact point's x and z [m] (the last contact's) and the deepest penetration [m] over all.
CONTACT_COLUMNS = ("front_foot_contacts", "front_foot_normal", "front_foot_tangential",
                   "hind_foot_contacts", "hind_foot_normal", "hind_foot_tangential",
                   "body_contacts", "body_normal", "body_tangential",
                   "appendage_contacts", "appendage_normal", "appendage_tangential",
                   "front_foot_x", "front_foot_z", "hind_foot_x", "hind_foot_z", "max_depth")



def contact_columns(role_names=ROLES, feet=("front_foot", "hind_foot"), axes="xz") -> tuple:
    """The contact summary's columns for the roles ``role_names`` (feet first), the feet's
    contact point coordinates ``axes``: :data:`CONTACT_COLUMNS` by default (the planar robot);
    the full 3D robot has its own feet and ``axes="xyz"``."""
    columns = [f"{role}_{what}" for role in role_names
               for what in ("contacts", "normal", "tangential")]
    columns += [f"{foot}_{axis}" for foot in feet for axis in axes]
    return tuple(columns + ["max_depth"])


#: Natural frequency [rad/s] of the stance policy's hinge hold (critically damped).
HOLD_FREQUENCY = 40.0


def hold_gains(params) -> tuple:
    """``(kp, kd)`` of the stance policy's hinge hold: critically damped at
    :data:`HOLD_FREQUENCY` on the appendage's inertia about the hinge, ``I1 + m1 l^2 + Jr``
    (with the motor's reflected inertia; ``params`` a
    :class:`~drake_tail.model.params.TemplateParams`)."""
    inertia = params.I1 + params.m1 * params.l ** 2 + params.Jr
    w = HOLD_FREQUENCY
    return (w * w * inertia, 2.0 * w * inertia)


class LegTargets(LeafSystem):
    """Desired leg state ``[q_d (4), v_d (4)]`` from the nominal trajectory and the leg policy.

    Input ports: ``nominal`` (8), ``plant_state``. Output port: ``desired_state`` (8).
    """

    def __init__(self, *, state_size: int, pitch_index: int, pitch_rate_index: int,
                 policy: str = "body"):
        super().__init__()
        if policy not in LEG_POLICIES:
            raise ValueError(f"leg_policy: {policy!r}; accepted: {', '.join(LEG_POLICIES)}")
        self.nominal_input = self.DeclareVectorInputPort("nominal", 8)
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.desired_output = self.DeclareVectorOutputPort("desired_state", 8,
                                                           self.CalcDesiredState)
        self._world = policy == "world"
        self._indices = (int(pitch_index), int(pitch_rate_index))

    def CalcDesiredState(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        desired = np.array(self.nominal_input.Eval(context), dtype=float)
        if self._world:
            x = self.plant_state_input.Eval(context)
            desired[[0, 2]] -= x[self._indices[0]]
            desired[[4, 6]] -= x[self._indices[1]]
        output.SetFromVector(desired)


class LandingSupervisor(LeafSystem):
    """Contact summary, first-contact latch and the hinge's hand-over (module docstring).

    Input ports: ``contact_results`` (abstract ContactResults), ``plant_state`` and, with an
    actuated appendage, ``flight_torque`` (1). Output ports: ``contact_summary``
    (:data:`CONTACT_COLUMNS`; :func:`contact_columns` of ``role_names``, ``feet`` and ``axes``
    for another robot's roles), ``hinge_torque`` (1, with an appendage). Discrete state
    ``[touched (0/1), first contact time [s], hinge angle at first contact [rad]]``, updated
    every ``period`` [s] (the plant's time step).
    """

    def __init__(self, *, roles: dict, state_size: int, period: float,
                 hinge_indices: "tuple | None" = None, hold_gains=(0.0, 0.0),
                 stance_policy: str = "hold", role_names: tuple = ROLES,
                 feet: tuple = ("front_foot", "hind_foot"), axes: str = "xz"):
        super().__init__()
        if stance_policy not in STANCE_POLICIES:
            raise ValueError(f"stance_policy: {stance_policy!r}; accepted: "
                             f"{', '.join(STANCE_POLICIES)}")
        self._stabilize = stance_policy == "stabilize"
        role_names = tuple(role_names)
        self._roles = {gid: role_names.index(role) for gid, role in roles.items()}  # by id
        self._columns = contact_columns(role_names, feet, axes)
        self._points = {role_names.index(foot): 3 * len(role_names) + len(axes) * k
                        for k, foot in enumerate(feet)}  # foot -> its first point column
        self._axes = tuple("xyz".index(a) for a in axes)
        self._empty = np.zeros(len(self._columns))
        self.contact_input = self.DeclareAbstractInputPort(
            "contact_results", AbstractValue.Make(ContactResults()))
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.summary_output = self.DeclareVectorOutputPort(
            "contact_summary", len(self._columns), self.CalcSummary)
        self._state = self.DeclareDiscreteState(3)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self.Latch)
        self._hinge = hinge_indices
        self._gains = tuple(float(g) for g in hold_gains)
        self.flight_torque_input = self.hinge_output = None
        if hinge_indices is not None:
            self.flight_torque_input = self.DeclareVectorInputPort("flight_torque", 1)
            self.hinge_output = self.DeclareVectorOutputPort("hinge_torque", 1,
                                                             self.CalcHingeTorque)

    # ------------------------------------------------------------------ contact
    def _summary(self, context) -> np.ndarray:
        results = self.contact_input.Eval(context)
        points = results.num_point_pair_contacts()
        surfaces = results.num_hydroelastic_contacts()
        if points == 0 and surfaces == 0:
            return self._empty  # in flight: nothing to add up
        out = [0.0] * len(self._columns)
        roles = self._roles
        depth = 0.0
        entries = []  # (role, sign of the force on the robot, force, point)
        for i in range(points):
            info = results.point_pair_contact_info(i)
            pair = info.point_pair()
            a, b = roles.get(pair.id_A), roles.get(pair.id_B)
            if (a is None) != (b is None):  # a robot geometry on the ground; force is on B
                role, sign = (a, -1.0) if b is None else (b, 1.0)
                entries.append((role, sign, info.contact_force(),
                                info.contact_point() if role in self._points else None))
            depth = max(depth, pair.depth)
        for i in range(surfaces):
            info = results.hydroelastic_contact_info(i)
            surface = info.contact_surface()
            m, n = roles.get(surface.id_M()), roles.get(surface.id_N())
            if (m is None) != (n is None):  # force is on M's body
                force = info.F_Ac_W().translational()
                entries.append((n, -1.0, force, surface.centroid()) if m is None
                               else (m, 1.0, force, surface.centroid()))
        for role, sign, force, point in entries:
            k = 3 * role
            out[k] += 1.0
            out[k + 1] += sign * force[2]
            out[k + 2] += sign * force[0]
            if role in self._points:
                start = self._points[role]
                for j, axis in enumerate(self._axes):
                    out[start + j] = point[axis]
        out[-1] = depth
        return np.array(out)

    def CalcSummary(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        output.SetFromVector(self._summary(context))

    def Latch(self, context, discrete_state):  # noqa: N802 (Drake style)
        # Drake hands the update the current state: after the first contact there is nothing
        # to change, and before it a contact is any reported pair (all are robot-ground).
        if context.get_discrete_state_vector().GetAtIndex(0) != 0.0:
            return
        results = self.contact_input.Eval(context)
        if results.num_point_pair_contacts() == 0 and results.num_hydroelastic_contacts() == 0:
            return
        hinge = 0.0
        if self._hinge is not None:
            hinge = float(self.plant_state_input.Eval(context)[self._hinge[0]])
        discrete_state.get_mutable_vector().SetFromVector([1.0, context.get_time(), hinge])

    # ------------------------------------------------------------------ hinge
    def CalcHingeTorque(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        state = context.get_discrete_state_vector()
        if self._stabilize or state.GetAtIndex(0) == 0.0:
            output.SetAtIndex(0, self.flight_torque_input.Eval(context)[0])
            return
        x = self.plant_state_input.Eval(context)
        kp, kd = self._gains
        output.SetAtIndex(0, kp * (state.GetAtIndex(2) - x[self._hinge[0]])
                          - kd * x[self._hinge[1]])

    def first_contact(self, context) -> "float | None":
        """The first contact's time [s] (``None`` before it), from this system's context."""
        touched, time, _ = context.get_discrete_state_vector().CopyToVector()
        return float(time) if touched else None


class GroundClearance(LeafSystem):
    """The robot's lowest collision point's height above the ground plane ``z = 0`` [m] and the
    witness that ends a flight where it reaches zero (module docstring).

    Input port: ``body_poses`` (the plant's body poses in the world). The witness function
    (``kPositiveThenNonPositive``) is armed by the numeric parameter ``armed`` (:meth:`arm`), so
    that an unarmed flight pays nothing for it; its event records the time in the discrete state
    (NaN before) and ends the simulation.

    Args:
        plant: the finalized plant that holds the geometries (their frames' bodies).
        inspector: its SceneGraph's model inspector (each geometry's shape and pose on its
            body).
        geometries: the robot's collision GeometryIds (spheres and boxes).
        poses_plant: the plant whose body poses the input carries (default ``plant``): another
            plant of the same model, e.g. the landing's continuous flight plant built without
            collision geometry, its bodies matched by name and model instance name.
    """

    def __init__(self, *, plant, inspector, geometries, poses_plant=None):
        super().__init__()
        self.set_name("ground_clearance")
        poses_plant = plant if poses_plant is None else poses_plant
        self._spheres, self._boxes = [], []
        for gid in geometries:
            shape = inspector.GetShape(gid)
            owner = plant.GetBodyFromFrameId(inspector.GetFrameId(gid))
            instance = poses_plant.GetModelInstanceByName(
                plant.GetModelInstanceName(owner.model_instance()))
            body = int(poses_plant.GetBodyByName(owner.name(), instance).index())
            X_BG = inspector.GetPoseInFrame(gid)
            if isinstance(shape, Sphere):
                self._spheres.append((body, X_BG, float(shape.radius())))
            elif isinstance(shape, Box):
                self._boxes.append((body, X_BG, 0.5 * np.array(shape.size())))
            else:
                raise ValueError(f"ground clearance: a {type(shape).__name__} collision shape "
                                 "(spheres and boxes only)")
        self.body_poses_input = self.DeclareAbstractInputPort(
            "body_poses", poses_plant.get_body_poses_output_port().Allocate())
        self._armed_index = self.DeclareNumericParameter(BasicVector([0.0]))
        self._time_index = self.DeclareDiscreteState([math.nan])
        self._witness = self.MakeWitnessFunction(
            "ground_contact", WitnessFunctionDirection.kPositiveThenNonPositive,
            self.clearance, UnrestrictedUpdateEvent(self._on_contact))

    def clearance(self, context) -> float:
        """The lowest collision point's height [m] (this system's context)."""
        poses = self.body_poses_input.Eval(context)
        low = math.inf
        for body, X_BG, radius in self._spheres:
            low = min(low, (poses[body] @ X_BG).translation()[2] - radius)
        for body, X_BG, half in self._boxes:
            X_WG = poses[body] @ X_BG
            low = min(low, X_WG.translation()[2]
                      - float(np.abs(X_WG.rotation().matrix()[2]) @ half))
        return float(low)

    def arm(self, context, armed: bool = True) -> None:
        """Arm (or disarm) the witness in ``context`` (this system's context)."""
        context.get_mutable_numeric_parameter(self._armed_index).SetAtIndex(
            0, 1.0 if armed else 0.0)

    def contact_time(self, context) -> "float | None":
        """The witnessed contact time [s] (``None`` before it)."""
        t = context.get_discrete_state_vector().GetAtIndex(0)
        return None if math.isnan(t) else float(t)

    def _on_contact(self, context, event, state):
        state.get_mutable_discrete_state().get_mutable_vector().SetAtIndex(0, context.get_time())
        return EventStatus.ReachedTermination(self, "ground contact")

    def DoGetWitnessFunctions(self, context):  # noqa: N802 (Drake style)
        armed = context.get_numeric_parameter(self._armed_index).GetAtIndex(0) != 0.0
        return [self._witness] if armed else []
