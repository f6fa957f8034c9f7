"""Wind input: Snyder et al. (1981) / Komen et al. (1984) as in SWAN 41.51 (GEN3 KOMEN).

    S_in(sigma, theta) = A + B E(sigma, theta)

Exponential growth (Snyder et al. 1981, rescaled to u* by Komen et al. 1984, eq. 6;
SWAN technical documentation eq. 2.29; swancom3 SWIND3):

    B = max(0, 0.25 (rho_a / rho_w) (28 u* / c cos(theta - theta_w) - 1)) sigma,

with c = sigma / k and u* = sqrt(C_d) U10 from the drag of Wu (1982):

    C_d = 1.2875e-3                      U10 < 7.5 m/s
    C_d = (0.8 + 0.065 U10) 1e-3         U10 >= 7.5 m/s.

Linear growth (Cavaleri & Malanotte-Rizzoli 1981, with the filter of Tolman 1992;
SWAN ``AGROW``, swancom3 SWIND0), off in the GEN3 KOMEN reference runs:

    A = a / (2 pi g^2) (u* max(0, cos(theta - theta_w)))^4 exp(-min(2, sigma_PM / sigma)^4),
    sigma_PM = g / (28 u*),

applied only where sigma >= 0.7 sigma_PM (SWAN's cut-off below the PM frequency), a = 1.5e-3.

The diagonal is B (>= 0): the stepper's ``min(D, 0)`` makes the term explicit, as in SWAN.
Note that SWAN's air density is 1.28 kg/m^3 (rho_a / rho_w = 1.28 / 1025); the term uses
``state.rho_air`` and ``state.rho_water``, so set ``rho_air = 1.28`` to reproduce SWAN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.sources.state import SourceState, SourceTermBase, check_arrays

__all__ = ["Komen1984", "wu_drag", "friction_velocity"]


@numba.njit(cache=True)
def wu_drag(u10: float) -> float:
    """Drag coefficient C_d of Wu (1982) as in SWAN: 1.2875e-3 below 7.5 m/s, else (0.8 + 0.065 U10) 1e-3."""
    if u10 < 7.5:
        return 1.2875e-3
    return (0.8 + 0.065 * u10) * 1e-3


@numba.njit(cache=True)
def friction_velocity(u10: float) -> float:
    """u* = sqrt(C_d(U10)) U10 (m/s) with the Wu (1982) drag."""
    return math.sqrt(wu_drag(u10)) * u10


@numba.njit(parallel=True, cache=True)
def _wind_kernel(
    energy, sigma, cos_theta, sin_theta, k, u10, wind_dir, g, density_ratio, coefficient, critical, linear_a,
    source, diagonal
):
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        ustar = friction_velocity(u10[n])
        if ustar <= 0.0:
            continue
        sigma_pm = g / (critical * ustar)
        # cos(theta - theta_wind) as cos cos + sin sin: two products a bin, not a cosine
        cos_w = math.cos(wind_dir[n])
        sin_w = math.sin(wind_dir[n])
        for i in range(nfreq):
            s = sigma[i]
            inv_c = k[n, i] / s
            if linear_a > 0.0 and s >= 0.7 * sigma_pm:
                arg = min(2.0, sigma_pm / s)
                filt = math.exp(-(arg**4))
                a0 = linear_a / (2.0 * math.pi * g * g) * filt
            else:
                a0 = 0.0
            for j in range(ndir):
                cosdif = cos_theta[j] * cos_w + sin_theta[j] * sin_w
                b = coefficient * density_ratio * (critical * ustar * inv_c * cosdif - 1.0) * s
                if b > 0.0:
                    source[n, i, j] += b * energy[n, i, j]
                    diagonal[n, i, j] += b
                if a0 > 0.0 and cosdif > 0.0:
                    source[n, i, j] += a0 * (ustar * cosdif) ** 4


@dataclass(frozen=True)
class Komen1984(SourceTermBase):
    """Snyder/Komen exponential wind input with optional Cavaleri & Malanotte-Rizzoli growth.

    Parameters
    ----------
    coefficient : float
        Growth coefficient of Snyder et al. (1981) (-), default 0.25. Key ``coefficient``.
    critical : float
        Ratio U5/u* ~ 28 at which growth sets in (Komen et al. 1984) (-), default 28.
        Also sets sigma_PM = g / (28 u*). Key ``critical``.
    linear_growth : bool
        Add the linear term A (SWAN ``AGROW``), default False (GEN3 KOMEN reference runs).
    linear_coefficient : float
        a in A (-), default 1.5e-3 (SWAN's AGROW default). Key ``linear_coefficient``.

    Raises
    ------
    ConfigError
        For a negative coefficient or a non-positive ``critical``.
    """

    coefficient: float = 0.25
    critical: float = 28.0
    linear_growth: bool = False
    linear_coefficient: float = 1.5e-3

    def __post_init__(self):
        self._require("coefficient", self.coefficient >= 0.0, "a growth coefficient >= 0")
        self._require("critical", self.critical > 0.0, "a positive U/u* ratio")
        self._require("linear_coefficient", self.linear_coefficient >= 0.0, "a coefficient >= 0")

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the wind source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        if np.any(~(state.u10 >= 0.0)):
            raise ValueError("state.u10: expected wind speeds >= 0 (m/s)")
        _wind_kernel(
            energy, state.sigma, np.cos(state.theta), np.sin(state.theta), state.k, state.u10, state.wind_dir,
            float(state.g),
            float(state.rho_air / state.rho_water), float(self.coefficient), float(self.critical),
            float(self.linear_coefficient) if self.linear_growth else 0.0, source, diagonal,
        )
