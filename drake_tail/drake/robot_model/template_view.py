"""The full robot seen as the planar template: a LeafSystem from the full plant's state to the
template's ``[x, z, theta, q, xdot, zdot, thetadot, qdot]``, so the template's controllers, the
measurement chain and the motor run on the full robot unchanged (as a real robot's controller,
which estimates its pitch and hinge angle and keeps its reduced model).

``theta`` is the pitch of the template's body axis (the base's x axis pitched by the mount angle,
:mod:`~drake_tail.drake.robot_model.full_plant`): ``atan2`` of the axis's world z and x
components, nose-up positive, in (-pi, pi] (the flights here stay far inside it); ``thetadot`` is
the base's angular velocity about the world's -y (the floating joint's world-frame rate);
``q``, ``qdot`` the hinge joint's; ``x, z, xdot, zdot`` the floating root's origin and velocity
(the template's controllers do not use them). Roll and yaw do not enter; they are reported by
the flight, not hidden.
"""

import math

import numpy as np
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

__all__ = ["quaternion_matrix", "template_state", "TemplateView"]


def quaternion_matrix(wxyz) -> np.ndarray:
    """The rotation matrix of the (not necessarily unit) quaternion ``[w, x, y, z]`` (Drake's
    RotationMatrix of the normalized Quaternion)."""
    q = np.asarray(wxyz, dtype=float)
    return RotationMatrix(Quaternion(q / np.linalg.norm(q))).matrix()


def template_state(state, indices: dict, R_RT) -> np.ndarray:
    """The template's 8 coordinates of one full-plant ``state`` (``indices`` from
    :meth:`~drake_tail.drake.robot_model.full_plant.FullRobot.template_indices`; ``R_RT`` the
    template's body frame in the floating root's frame)."""
    x = np.asarray(state)
    i = indices
    axis = quaternion_matrix(x[i["quaternion"]:i["quaternion"] + 4]) @ np.asarray(R_RT)[:, 0]
    p = x[i["position"]:i["position"] + 3]
    v = x[i["velocity"]:i["velocity"] + 3]
    return np.array([p[0], p[2], math.atan2(axis[2], axis[0]), x[i["q"]], v[0], v[2],
                     -x[i["angular_velocity"] + 1], x[i["qdot"]]])


class TemplateView(LeafSystem):
    """Input ``plant_state`` (the full plant's state), output ``template_state`` (8)."""

    def __init__(self, state_size: int, indices: dict, R_RT):
        super().__init__()
        self._indices = dict(indices)
        self._R_RT = np.array(R_RT, dtype=float)
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", state_size)
        self.template_state_output = self.DeclareVectorOutputPort(
            "template_state", 8, self.CalcTemplateState)

    def CalcTemplateState(self, context, output: BasicVector):  # noqa: N802 (Drake style)
        output.SetFromVector(template_state(self.plant_state_input.Eval(context), self._indices,
                                            self._R_RT))
