"""Peak normal stress in a hinge for a bending moment, a shear force and an axial force at its neck centre.

``sigma = K_t 6 |M| / (b t^2) + |N| / (b t)`` at the thinnest section (the bending part from
:func:`flexdyn.hinges.max_stress`, its default stress-concentration model; the axial part nominal), and, with a
shear force V, the largest beam stress ``|N| / (b h) + 6 |M + V x| / (b h^2)`` along the hinge
(:func:`flexdyn.hinges.strength.peak_stress`): the root of a leaf, where the moment is largest.
:func:`flexdyn.prb.static` passes both hinge models' internal forces: the compliance elements' end forces, and
for the pin model K theta with the joint's force from the bodies' equilibrium.

Examples
--------
>>> from flexdyn.hinges import make_profile
>>> p = make_profile("circular", R=4.7e-3, t=0.6e-3)
>>> round(hinge_stress(p, moment=0.1, axial=0.0, b=10e-3) / 1e6, 1)   # MPa
172.6
"""

from __future__ import annotations

from ..hinges.strength import peak_stress

__all__ = ["hinge_stress"]


def hinge_stress(profile, moment: float, axial: float, b: float, shear: float = 0.0) -> float:
    """Peak normal stress in ``profile`` under a bending moment, an axial and a shear force at its neck centre.

    Parameters
    ----------
    profile : flexdyn.hinges profile
        The notch (``flexdyn.hinges.make_profile``); its neck thickness ``t`` is used, m.
    moment : float
        Bending moment at the neck, N m.
    axial : float
        Axial force, N.
    b : float
        Out-of-plane width (plate thickness), m.
    shear : float
        Shear force at the neck, V = dM/dx, N (0: the moment is uniform along the hinge).

    Returns
    -------
    float
        The larger of ``K_t 6 |M| / (b t^2) + |N| / (b t)`` and the beam stress along the hinge, Pa.
    """
    return float(peak_stress(profile, b=b, moment=moment, shear=shear, axial=axial))
