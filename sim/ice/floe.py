"""Exact volume, mass and inertia of a dilated disk (Hopkins 2004; Ji et al. 2013, sec. 1).

A dilated disk is the set of points within distance ``r`` of a flat core disk of radius ``R``:
a cylinder of radius R and height 2r plus a half-round rim (half a torus of tube radius r).
Body frame: origin at the centre, z' along the disk normal.

Formulas (the solid of revolution of the profile rho <= R, |z'| <= r, plus the half-disk
(rho - R)^2 + z'^2 <= r^2, rho >= R; rim moments by Pappus and the integrals
m_k = int_0^r u^k 2 sqrt(r^2 - u^2) du, n_k = int_0^r u^k (2/3)(r^2 - u^2)^(3/2) du):

    V       = 2 pi R^2 r + pi^2 R r^2 + 4/3 pi r^3
    I_zz    = rho_i [ pi r R^4 + 2 pi (R^3 m0 + 3 R^2 m1 + 3 R m2 + m3) ]
    I_xx    = I_zz / 2 + rho_i [ 2/3 pi R^2 r^3 + 2 pi (R n0 + n1) ]

with m0 = pi r^2/2, m1 = 2 r^3/3, m2 = pi r^4/8, m3 = 4 r^5/15, n0 = pi r^4/8, n1 = 2 r^5/15.
"""

from __future__ import annotations

import math


def floe_volume(R: float, r: float) -> float:
    """Volume of a dilated disk [m^3].

    Args:
        R: core radius [m].
        r: dilation radius [m].
    """
    return 2.0 * math.pi * R * R * r + math.pi**2 * R * r * r + 4.0 / 3.0 * math.pi * r**3


def floe_mass(R: float, r: float, density: float) -> float:
    """Mass of a dilated disk [kg]: density * volume."""
    return density * floe_volume(R, r)


def _profile_moments(R: float, r: float) -> tuple[float, float]:
    """Return (int rho^2 dV, int z'^2 dV) over the dilated disk [m^5]."""
    m0 = math.pi * r**2 / 2.0
    m1 = 2.0 * r**3 / 3.0
    m2 = math.pi * r**4 / 8.0
    m3 = 4.0 * r**5 / 15.0
    n0 = math.pi * r**4 / 8.0
    n1 = 2.0 * r**5 / 15.0
    rho2 = math.pi * r * R**4 + 2.0 * math.pi * (R**3 * m0 + 3.0 * R**2 * m1 + 3.0 * R * m2 + m3)
    z2 = 2.0 / 3.0 * math.pi * R**2 * r**3 + 2.0 * math.pi * (R * n0 + n1)
    return rho2, z2


def floe_inertia(R: float, r: float, density: float) -> tuple[float, float]:
    """Principal moments of inertia about the centre [kg m^2].

    Args:
        R: core radius [m].
        r: dilation radius [m].
        density: ice density [kg/m^3].

    Returns:
        (I_xx = I_yy, I_zz): in-plane axis and symmetry (normal) axis.
    """
    rho2, z2 = _profile_moments(R, r)
    i_zz = density * rho2
    i_xx = density * (0.5 * rho2 + z2)
    return i_xx, i_zz


def floe_wetted_area_level(R: float, r: float, draft: float) -> float:
    """Wetted area of a level floe whose bottom is ``draft`` below the water [m^2].

    Bottom face plus the immersed part of the rim (and the top face once submerged): a check
    value for the hydrodynamic tables. Only valid for 0 <= draft <= 2 r.
    """
    # rim: torus surface (R + r cos psi) r dpsi dphi for psi in [-pi/2, psi_w]
    s = min(max((draft - r) / r, -1.0), 1.0)
    psi_w = math.asin(s)
    rim = 2.0 * math.pi * r * (R * (psi_w + math.pi / 2.0) + r * (math.sin(psi_w) + 1.0))
    top = math.pi * R * R if draft >= 2.0 * r else 0.0
    return math.pi * R * R + rim + top
