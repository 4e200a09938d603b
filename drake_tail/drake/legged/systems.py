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
the flight controller's torque through; from then on it is the stance policy ``"hold"``: a PD
holding the hinge at its angle at first contact, ``kp (q_hold - q) - kd qdot`` with the loop's
natural frequency :data:`HOLD_FREQUENCY` on the appendage's inertia about the hinge (the motor's
envelope after it still limits the torque).
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_tail.model.constants import LEG_POLICIES, STANCE_POLICIES

__all__ = ["LEG_POLICIES", "STANCE_POLICIES", "CONTACT_COLUMNS", "ROLES", "HOLD_FREQUENCY",
           "LegTargets", "LandingSupervisor", "contact_columns"]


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
                 role_names: tuple = ROLES, feet: tuple = ("front_foot", "hind_foot"),
                 axes: str = "xz"):
        super().__init__()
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
                entries.append((a, -1.0, info.contact_force(), info.contact_point())
                               if b is None else (b, 1.0, info.contact_force(),
                                                  info.contact_point()))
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
                for j, axis in enumerate(self._axes):
                    out[self._points[role] + j] = point[axis]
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
        if state.GetAtIndex(0) == 0.0:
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
