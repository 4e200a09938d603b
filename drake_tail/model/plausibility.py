"""Plausibility warnings: valid but unusual designs, reported (never refused).

A design inside the hard bounds may still be a slip (``l: 350`` typed in millimetres, ``I0`` in
g cm^2) or an unusual robot. :func:`plausibility_warnings` returns one sentence per finding; the
command line prints them on stderr and lists them in every JSON's ``warnings``. The thresholds,
with k0 = sqrt(I0 / m0) the body's pitch radius of gyration (the paper's cheetah: 0.22 m):

* the appendage heavier than :data:`MASS_FRACTION_MAX` of the body (the paper's tail is 1.25 %,
  its wheel 5 %);
* a tail's CoM distance l, a wheel's radius rho or the hinge offset r longer than
  :data:`SIZE_PER_K0_MAX` body radii of gyration (the paper's tail: l = 2.2 k0, r = 1.8 k0);
* k0 outside :data:`K0_BAND` (a 50 g robot of 5 cm to a 500 kg machine of 2 m).
"""

import math

from drake_tail.model.params import TemplateParams

__all__ = ["K0_BAND", "MASS_FRACTION_MAX", "SIZE_PER_K0_MAX", "plausibility_warnings"]

#: Largest plausible appendage mass m1 / m0.
MASS_FRACTION_MAX = 0.5
#: Largest plausible appendage size (l, rho) or hinge offset r, in body radii of gyration.
SIZE_PER_K0_MAX = 5.0
#: Plausible body pitch radius of gyration sqrt(I0 / m0) [m].
K0_BAND = (0.01, 1.0)


def plausibility_warnings(params: TemplateParams) -> list:
    """The warnings of a valid planar design (an empty list for a usual one)."""
    warnings = []
    if params.m1 > MASS_FRACTION_MAX * params.m0:
        warnings.append(f"appendage mass m1 = {params.m1:g} kg is over {MASS_FRACTION_MAX:g} of "
                        f"the body's m0 = {params.m0:g} kg (m1 / m0 = "
                        f"{params.m1 / params.m0:.3g}); is that the robot?")
    k0 = math.sqrt(params.I0 / params.m0)
    if not K0_BAND[0] <= k0 <= K0_BAND[1]:
        warnings.append(f"body radius of gyration sqrt(I0 / m0) = {k0:.3g} m is outside the "
                        f"plausible {K0_BAND[0]:g} .. {K0_BAND[1]:g} m (I0 = {params.I0:g} "
                        f"kg m^2, m0 = {params.m0:g} kg); check the units of I0 (kg m^2)")
    sizes = [("tail CoM distance l", params.l)] if params.appendage == "tail" else [
        ("wheel radius rho", params.rho)]
    sizes.append(("hinge offset r", params.r))
    for what, value in sizes:
        if value > SIZE_PER_K0_MAX * k0:
            warnings.append(f"{what} = {value:g} m is over {SIZE_PER_K0_MAX:g} body radii of "
                            f"gyration ({value / k0:.3g} x sqrt(I0 / m0) = {k0:.3g} m); check "
                            "the units (m)")
    return warnings
