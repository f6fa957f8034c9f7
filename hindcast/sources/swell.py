"""Swell dissipation: the air-sea friction of Ardhuin et al. (2010) as in SWAN 41.51
(``SSWELL ARDHUIN``, the non-breaking dissipation that goes with ``GEN3 ST6``).

Swell loses energy to the air above it through the oscillatory boundary layer, laminar or
turbulent by its Reynolds number ``Re = 4 u_orb a_orb / nu_air`` (Ardhuin et al. 2010,
section 3), with the significant surface orbital velocity and displacement

    u_orb = 2 sqrt(int sigma^2 E dsigma dtheta),     a_orb = 2 sqrt(int E dsigma dtheta):

    laminar (Re <= Re_c):  S = -(rho_a / rho_w) C_dsv 2 k sqrt(2 nu_air sigma) E        (eq. 8)
    turbulent (Re > Re_c): S = -(rho_a / rho_w) 16 f_e sigma^2 u_orb / g E             (eq. 9)
    f_e = s1 [f_e,GM + (|s3| + s2 cos(theta - theta_w)) u* / u_orb]

with SWAN's constants: Re_c = 2e5, nu_air = 1.51e-5 m^2/s, C_dsv = 1.2, s1 = 0.8,
s2 = -0.018, s3 = 0.015 and f_e,GM = 0.003 in place of Grant & Madsen's friction factor
(Ardhuin et al. 2010 p. 1921 give it "of the order of 0.003"). u* is the Hwang (2011)
friction velocity, which SWAN uses whenever ST6 is on. The switch between the regimes is a
step in Re, as in SWAN. Checks: the laminar rate grows as k sigma^(1/2) (sigma^(5/2) in deep
water), the turbulent one as sigma^2; both are linear in E, so the diagonal is exactly S/E.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.sources.state import SourceState, SourceTermBase, check_arrays, numba_state
from hindcast.sources.wind import hwang_friction_velocity

__all__ = ["Ardhuin2010Swell"]


@numba.njit(parallel=True, cache=True)
def _swell_kernel(energy, state, constants, source, diagonal):
    """``state`` a SourceState (read only), ``constants`` (cdsv, Re_c, nu_air, s1, s2, s3, fe_GM)."""
    cdsv, reynolds_critical, nu_air, s1, s2, s3, fe_gm = constants
    sigma, dsigma, dtheta, k, u10, wind_dir, g = (state.sigma, state.dsigma, state.dtheta, state.k, state.u10,
                                                  state.wind_dir, state.g)
    ratio = state.rho_air / state.rho_water
    cos_theta = np.cos(state.theta)
    sin_theta = np.sin(state.theta)
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        m0 = 0.0
        m2 = 0.0
        for i in range(nfreq):
            row = 0.0
            for j in range(ndir):
                row += energy[n, i, j]
            w = row * dsigma[i] * dtheta
            m0 += w
            m2 += w * sigma[i] * sigma[i]
        if m0 <= 0.0:
            continue
        u_orb = 2.0 * math.sqrt(m2)
        a_orb = 2.0 * math.sqrt(m0)
        turbulent = 4.0 * u_orb * a_orb / nu_air > reynolds_critical
        ustar = hwang_friction_velocity(u10[n])
        cos_w = math.cos(wind_dir[n])
        sin_w = math.sin(wind_dir[n])
        for i in range(nfreq):
            s = sigma[i]
            laminar_rate = ratio * cdsv * 2.0 * k[n, i] * math.sqrt(2.0 * nu_air * s)
            for j in range(ndir):
                if turbulent:
                    cosdif = cos_theta[j] * cos_w + sin_theta[j] * sin_w
                    fe = s1 * (fe_gm + (abs(s3) + s2 * cosdif) * ustar / u_orb)
                    rate = ratio * 16.0 * fe * s * s * u_orb / g
                else:
                    rate = laminar_rate
                source[n, i, j] -= rate * energy[n, i, j]
                diagonal[n, i, j] -= rate


@dataclass(frozen=True)
class Ardhuin2010Swell(SourceTermBase):
    """Swell dissipation of Ardhuin et al. (2010), eqs. 8-9, with SWAN 41.51's constants
    (module docstring); it uses ``state.rho_air`` / ``state.rho_water`` (SWAN 1.28 / 1025).

    Parameters
    ----------
    cdsv : float
        C_dsv of the laminar regime (-), default 1.2 (SWAN ``SSWELL ARDHUIN cdsv``). Key ``cdsv``.
    reynolds_critical : float
        Re_c, the laminar-turbulent threshold (-), default 2e5.
    nu_air : float
        Kinematic viscosity of air (m^2/s), default 1.51e-5 (20 deg C).
    s1, s2, s3 : float
        Coefficients of f_e (-), defaults 0.8, -0.018, 0.015 (Ardhuin et al. 2010 table A1
        and p. 1921).
    fe_gm : float
        The Grant & Madsen friction factor stand-in (-), default 0.003.

    Raises
    ------
    ConfigError
        For a negative ``cdsv``, ``s1`` or ``fe_gm``, or a non-positive ``reynolds_critical``
        or ``nu_air``.
    """

    cdsv: float = 1.2
    reynolds_critical: float = 2.0e5
    nu_air: float = 1.51e-5
    s1: float = 0.8
    s2: float = -0.018
    s3: float = 0.015
    fe_gm: float = 0.003

    def __post_init__(self):
        self._require("cdsv", self.cdsv >= 0.0, "a coefficient >= 0")
        self._require("reynolds_critical", self.reynolds_critical > 0.0, "a positive Reynolds number")
        self._require("nu_air", self.nu_air > 0.0, "a positive viscosity (m^2/s)")
        self._require("s1", self.s1 >= 0.0, "a coefficient >= 0")
        self._require("fe_gm", self.fe_gm >= 0.0, "a friction factor >= 0")

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the swell dissipation and its diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        constants = tuple(float(c) for c in (self.cdsv, self.reynolds_critical, self.nu_air, self.s1, self.s2,
                                             self.s3, self.fe_gm))
        _swell_kernel(energy, numba_state(state), constants, source, diagonal)
