"""The URDF MultibodyPlant's mass matrix, symbolic, against the hand derivation (paper III.A).

:func:`urdf_mass_matrix` converts the plant of :func:`drake_tail.drake.plant.make_plant` to
``MultibodyPlant_[Expression]`` (``ToSymbolic``), evaluates ``CalcMassMatrix`` with symbolic
positions (optionally symbolic masses, inertias and hinge geometry written into the symbolic
context's parameters) and eliminates the CoM translation with a Schur complement;
:func:`compare_urdf_mass_matrix` (seeded samples) and :func:`urdf_mass_matrix_residual` (all
angles, via the sin^2 + cos^2 = 1 normal form) check it against the mass matrix of
:func:`drake_tail.symbolic.derivation.derive`.
"""

import math

import numpy as np
import pydrake.symbolic as sym
from pydrake.math import RigidTransform_
from pydrake.multibody.tree import RotationalInertia_, SpatialInertia_

from drake_tail.drake import plant as models
from drake_tail.model.params import TemplateParams
from drake_tail.model.sampling import random_params
from drake_tail.symbolic.derivation import (
    derive,
    expression_matmul,
    numeric_environment,
    pythagorean_normal_form,
)

__all__ = ["urdf_mass_matrix", "compare_urdf_mass_matrix", "urdf_mass_matrix_residual"]


def urdf_mass_matrix(params: "TemplateParams | None" = None):
    """The CoM-frame 2x2 mass matrix in (theta, q) of the URDF MultibodyPlant, symbolic.

    The plant of :func:`drake_tail.drake.plant.make_plant` (no gravity) is converted with
    ``plant.ToSymbolic()``; ``CalcMassMatrix`` is evaluated on a symbolic context whose positions
    ``[x, z, theta, q]`` are Variables. The CoM translation is eliminated by the Schur complement
    over the translational block: ``M_rr - M_rt M_tt^-1 M_tr`` (the reduced kinetic energy when the
    translational momentum is zero, i.e. in the CoM frame).

    Args:
        params: a design, whose numbers stay in the model (symbolic theta and q only). ``None``:
            the tail URDF with *symbolic* m0, m1, I0, I1, r, l written into the symbolic context's
            parameters (``SetSpatialInertiaInBodyFrame`` of both bodies and
            ``SetPoseInParentFrame`` of the hinge's parent frame). The result is then a rational
            expression in the masses.

    Returns:
        ``(M, variables)``: a 2x2 object array of Expressions [kg m^2] and a dict name -> Variable
        (``theta``, ``q``, ``x``, ``z``, and ``m0 m1 I0 I1 r l`` when symbolic).
    """
    Expr = sym.Expression
    base = params if params is not None else TemplateParams.tail()
    plant, model, _ = models.make_plant(base, gravity=False)
    splant = plant.ToSymbolic()
    context = splant.CreateDefaultContext()
    variables = {name: sym.Variable(name) for name in ("x", "z", "theta", "q")}
    if params is None:
        for name in ("m0", "m1", "I0", "I1", "r", "l"):
            variables[name] = sym.Variable(name)
        vs = {k: Expr(v) for k, v in variables.items()}
        zero = Expr(0.0)

        def inertia(mass, com_x, moment):
            return SpatialInertia_[Expr].MakeFromCentralInertia(
                mass, np.array([com_x, zero, zero], dtype=object),
                RotationalInertia_[Expr](moment, moment, moment))

        splant.get_body(model.body.index()).SetSpatialInertiaInBodyFrame(
            context, inertia(vs["m0"], zero, vs["I0"]))
        splant.get_body(model.appendage_body.index()).SetSpatialInertiaInBodyFrame(
            context, inertia(vs["m1"], -vs["l"], vs["I1"]))
        frame = splant.get_joint(model.hinge_joint.index()).frame_on_parent()
        X = frame.GetPoseInParentFrame(context)
        frame.SetPoseInParentFrame(context, RigidTransform_[Expr](
            X.rotation(), np.array([-vs["r"], zero, zero], dtype=object)))
    idx = model.state_indices()[:4]
    positions = np.array([Expr(0.0)] * splant.num_positions(), dtype=object)
    for i, name in zip(idx, ("x", "z", "theta", "q")):
        positions[i] = Expr(variables[name])
    splant.SetPositions(context, positions)
    M = splant.CalcMassMatrix(context)
    iv = np.array([model.base_joint.velocity_start(), model.base_joint.velocity_start() + 1])
    ir = np.array([model.base_joint.velocity_start() + 2, model.hinge_joint.velocity_start()])
    Mtt, Mtr, Mrr = M[np.ix_(iv, iv)], M[np.ix_(iv, ir)], M[np.ix_(ir, ir)]
    det = Mtt[0, 0] * Mtt[1, 1] - Mtt[0, 1] * Mtt[1, 0]
    Mtt_inv = np.array([[Mtt[1, 1] / det, -Mtt[0, 1] / det],
                        [-Mtt[1, 0] / det, Mtt[0, 0] / det]], dtype=object)
    correction = expression_matmul(expression_matmul(Mtr.T, Mtt_inv), Mtr)
    reduced = np.array([[Mrr[i, j] - correction[i, j] for j in range(2)] for i in range(2)],
                       dtype=object)
    return reduced, variables


def compare_urdf_mass_matrix(params: "TemplateParams | None" = None, *, samples: int = 20,
                             seed: int = 0) -> float:
    """Max relative difference between :func:`urdf_mass_matrix` and the Lagrangian's mass matrix
    (eq. 1, ``mass_matrix`` of :class:`~drake_tail.symbolic.derivation.Derivation`), evaluated
    with ``pydrake.symbolic.Evaluate`` at
    ``samples`` seeded random points.

    Drake's simplifier cannot prove the trigonometric identities involved (and the plant's
    joint-axis rotation carries 6e-17 float residues of cos(pi/2)), so this is a sampled check:
    theta, q uniform in [-2 pi, 2 pi] and, for ``params=None``, random parameters (m0 in [1, 100],
    m1 in [0.1, 10], I0 in [0.1, 5], I1 in [0, 1], r and l in [0, 1]). Returns
    ``max |M_urdf - M_eq1| / max |M_eq1|`` over the samples (about 1e-16 when they agree).
    """
    M_urdf, var = urdf_mass_matrix(params)
    dv = derive()
    s = dv.symbols
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        th, q = rng.uniform(-2 * math.pi, 2 * math.pi, 2)
        if params is None:
            p = random_params(rng, appendage="tail", ranges={
                "m0": (1, 100), "m1": (0.1, 10), "I0": (0.1, 5), "I1": (0, 1), "r": (0, 1),
                "l": (0, 1)})
            env_u = {var[k]: getattr(p, k) for k in ("m0", "m1", "I0", "I1", "r", "l")}
        else:
            p, env_u = params, {}
        env_u.update({var["theta"]: th, var["q"]: q, var["x"]: 0.3, var["z"]: -0.2})
        Mu = sym.Evaluate(M_urdf, env_u)
        env_l = numeric_environment(p, None)
        env_l[s.q] = q
        Ml = sym.Evaluate(dv.mass_matrix, env_l)
        worst = max(worst, float(np.max(np.abs(Mu - Ml)) / np.max(np.abs(Ml))))
    return worst


def urdf_mass_matrix_residual(params: TemplateParams) -> float:
    """A check of :func:`urdf_mass_matrix` for *all* (theta, q), not only samples: sin/cos of theta
    and q are replaced by variables (``Substitute`` with ``SinCos``), both matrices are brought to
    the normal form modulo s^2 + c^2 = 1 and the largest coefficient of the difference is returned
    (relative to max |M|). Exact arithmetic would give 0; the plant's float residues (the 6e-17 of
    cos(pi/2) in the planar joint's axis rotation) leave ~1e-16."""
    M_urdf, var = urdf_mass_matrix(params)
    dv = derive()
    s = dv.symbols
    env = numeric_environment(params, None)
    sth, cth, sq, cq = (sym.Variable(n) for n in ("s_theta", "c_theta", "s_q", "c_q"))
    worst, scale = 0.0, 0.0
    for i in range(2):
        for j in range(2):
            a = sym.Substitute(M_urdf[i, j], {var["theta"]: sym.SinCos(sth, cth),
                                               var["q"]: sym.SinCos(sq, cq)})
            b = sym.Substitute(dv.mass_matrix[i, j].Substitute(env), {s.q: sym.SinCos(sq, cq)})
            diff = pythagorean_normal_form(a - b, [(sth, cth), (sq, cq)])
            poly = sym.Polynomial(diff, sym.Variables([sth, cth, sq, cq]))
            for coefficient in poly.monomial_to_coefficient_map().values():
                worst = max(worst, abs(coefficient.Evaluate()))
            scale = max(scale, abs(b.Substitute({sq: 0.0, cq: 1.0}).Evaluate()))
    return worst / scale
