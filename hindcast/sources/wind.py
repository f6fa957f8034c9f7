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

__all__ = ["Komen1984", "Yan1987", "wu_drag", "friction_velocity"]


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


#: The growth-rate forms of :func:`_wind_kernel`.
SNYDER_KOMEN, YAN = 0, 1


@numba.njit(parallel=True, cache=True)
def _wind_kernel(
    energy, sigma, cos_theta, sin_theta, k, u10, wind_dir, g, form, coef, critical, linear_a, source, diagonal
):
    """Exponential growth ``beta E`` (+ the linear term) for every bin, in place.

    ``form`` SNYDER_KOMEN: ``beta = coef[0] (critical x cos - 1) sigma`` (coef[0] = C rho_a/rho_w);
    YAN: ``beta = ((coef[0] x^2 + coef[1] x + coef[2]) cos + coef[3]) sigma``; ``x = u*/c``,
    ``cos = cos(theta - theta_wind)``; only ``beta > 0`` counts.
    """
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
            x = ustar * k[n, i] / s
            if linear_a > 0.0 and s >= 0.7 * sigma_pm:
                arg = min(2.0, sigma_pm / s)
                filt = math.exp(-(arg**4))
                a0 = linear_a / (2.0 * math.pi * g * g) * filt
            else:
                a0 = 0.0
            slope = coef[0] * x * x + coef[1] * x + coef[2] if form == YAN else 0.0
            for j in range(ndir):
                cosdif = cos_theta[j] * cos_w + sin_theta[j] * sin_w
                if form == YAN:
                    b = (slope * cosdif + coef[3]) * s
                else:
                    b = coef[0] * (critical * x * cosdif - 1.0) * s
                if b > 0.0:
                    source[n, i, j] += b * energy[n, i, j]
                    diagonal[n, i, j] += b
                if a0 > 0.0 and cosdif > 0.0:
                    source[n, i, j] += a0 * (ustar * cosdif) ** 4


def _check_linear(term) -> None:
    """The settings every exponential input shares: ``critical`` and the linear term's."""
    term._require("critical", term.critical > 0.0, "a positive U/u* ratio")
    term._require("linear_coefficient", term.linear_coefficient >= 0.0, "a coefficient >= 0")


def _exponential_input(term, energy, state, source, diagonal, form, coef) -> None:
    """Add ``term``'s growth (of ``form``, coefficients ``coef``) and its linear term, in place."""
    check_arrays(energy, state, source, diagonal)
    if np.any(~(state.u10 >= 0.0)):
        raise ValueError("state.u10: expected wind speeds >= 0 (m/s)")
    _wind_kernel(
        energy, state.sigma, np.cos(state.theta), np.sin(state.theta), state.k, state.u10, state.wind_dir,
        float(state.g), form, np.asarray(coef, dtype=np.float64), float(term.critical),
        float(term.linear_coefficient) if term.linear_growth else 0.0, source, diagonal,
    )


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
        _check_linear(self)

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the wind source and diagonal into ``source`` and ``diagonal`` in place."""
        _exponential_input(self, energy, state, source, diagonal, SNYDER_KOMEN,
                           [self.coefficient * state.rho_air / state.rho_water, 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class Yan1987(SourceTermBase):
    """Yan (1987) exponential wind input as refitted by van der Westhuysen et al. (2007) for
    their saturation-based whitecapping (SWAN 41.51 ``GEN3 WESTHUYSEN``, swancom3 SWIND5):

        beta / sigma = max(0, (D x^2 + E x + F) cos(theta - theta_w) + H),   x = u* / c,

    (van der Westhuysen, Zijlema & Battjes 2007, eq. 11), the source ``beta E`` and the
    diagonal ``beta``. The coefficients carry the air/water density ratio already, so
    ``state.rho_air`` does not enter. Wu (1982) drag as for :class:`Komen1984`. Checks: for
    x -> 0 the rate is ``(F cos + H) sigma``, negative for every direction (no growth under a
    calm wind); in the Snyder range it grows about linearly in x, and as x^2 (Plant 1982)
    for strongly forced waves.

    Parameters
    ----------
    d, e, f, h : float
        D, E, F, H (-), defaults 0.04, 5.52e-3, 5.2e-5, -3.02e-4 (van der Westhuysen's
        refit, SWAN 41.51; Yan's own fit is 0.04, 5.44e-3, 5.5e-5, -3.1e-4). Keys ``d``,
        ``e``, ``f``, ``h``.
    critical : float
        U/u* ratio that sets sigma_PM = g / (28 u*) for the linear term's filter, default 28.
    linear_growth, linear_coefficient
        As :class:`Komen1984` (off by default; the SWAN WESTH reference runs have no AGROW).

    Raises
    ------
    ConfigError
        For ``d < 0`` or a non-positive ``critical``.
    """

    d: float = 0.04
    e: float = 5.52e-3
    f: float = 5.2e-5
    h: float = -3.02e-4
    critical: float = 28.0
    linear_growth: bool = False
    linear_coefficient: float = 1.5e-3

    def __post_init__(self):
        self._require("d", self.d >= 0.0, "a coefficient >= 0")
        _check_linear(self)

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the wind source and diagonal into ``source`` and ``diagonal`` in place."""
        _exponential_input(self, energy, state, source, diagonal, YAN, [self.d, self.e, self.f, self.h])
