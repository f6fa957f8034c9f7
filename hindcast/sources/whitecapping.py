"""Whitecapping: Komen et al. (1984) as in SWAN 41.51 (``WCAPPING KOMEN``, GEN3 KOMEN).

    S_wc(sigma, theta) = -Gamma sigma~ (k / k~) E(sigma, theta),
    Gamma = C_ds ((1 - delta) + delta k / k~) (s~^2 / s_PM^2)^m,

(Komen, Hasselmann & Hasselmann 1984, eq. 8; WAMDI 1988; Gunther et al. 1992 for delta;
SWAN technical documentation eq. 2.32-2.34, swancom2 SWCAP1) with

* the overall steepness ``s~ = k~ sqrt(E_tot)`` (E_tot with the diagnostic tail),
* the WAM mean wavenumber ``k~ = (int E / sqrt(k) / E_tot)^-2`` (p = 1/2, SWAN KMESPC),
* the mean frequency from the inverse first moment ``sigma~ = E_tot / int E / sigma``.

SWAN's defaults: C_ds = 2.36e-5, s_PM^2 = 3.02e-3, m = 2 (so Gamma ~ (s~/s_PM)^4),
delta = 1. Since S ~ s~^4 E, scaling the spectrum by c scales S by c^3.
The diagonal is ``-Gamma sigma~ k / k~`` (SWAN treats it implicitly with Gamma frozen).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.sources._integrals import node_moments
from hindcast.sources.state import SourceState, SourceTermBase, check_arrays, numba_state
from hindcast.sources.tail import TAIL_POWER
from hindcast.sources.wind import friction_velocity

__all__ = ["Komen1984Whitecapping", "Westhuysen2007", "Rogers2012"]


@numba.njit(cache=True)
def _wam_means(e, sigma, dsigma, dtheta, k, tail_power):
    """(k~, sigma~, s~^2) of one node's spectrum, the WAM means of the module docstring (tail
    included); all zero for an empty spectrum."""
    m0, m1, m_1, e_rk = node_moments(e, sigma, dsigma, dtheta, k, tail_power)
    if m0 <= 0.0 or m_1 <= 0.0 or e_rk <= 0.0:
        return 0.0, 0.0, 0.0
    kmean = (m0 / e_rk) ** 2
    return kmean, m0 / m_1, kmean * kmean * m0


@numba.njit(parallel=True, cache=True)
def _whitecapping_kernel(energy, sigma, dsigma, dtheta, k, cds, stpm, power, delta, tail_power, source, diagonal):
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        kmean, smean, steepness2 = _wam_means(energy[n], sigma, dsigma, dtheta, k[n], tail_power)
        if kmean <= 0.0:
            continue
        gamma = cds * (steepness2 / stpm) ** power * smean
        for i in range(nfreq):
            ratio = k[n, i] / kmean
            rate = gamma * ratio * ((1.0 - delta) + delta * ratio)
            for j in range(ndir):
                source[n, i, j] -= rate * energy[n, i, j]
                diagonal[n, i, j] -= rate


@dataclass(frozen=True)
class Komen1984Whitecapping(SourceTermBase):
    """Komen et al. (1984) whitecapping with SWAN 41.51 defaults.

    Parameters
    ----------
    cds : float
        C_ds (-), default 2.36e-5 (Komen et al. 1984, tuned to the PM limit). Key ``cds``.
    stpm : float
        s_PM^2, the squared Pierson-Moskowitz steepness (-), default 3.02e-3. Key ``stpm``.
    power : float
        Power m on the squared steepness ratio (SWAN ``powst``), default 2, i.e. (s/s_PM)^4.
    delta : float
        Weight of the (k/k~)^2 part (SWAN ``delta``), default 1 (SWAN >= 40.91A).
    tail_power : float
        Power p of the diagnostic E ~ sigma^-p tail in the integrals, default 4.

    Raises
    ------
    ConfigError
        For negative ``cds``, non-positive ``stpm``/``power``, ``delta`` outside [0, 1] or
        ``tail_power <= 2``.
    """

    cds: float = 2.36e-5
    stpm: float = 3.02e-3
    power: float = 2.0
    delta: float = 1.0
    tail_power: float = TAIL_POWER

    def __post_init__(self):
        self._require("cds", self.cds >= 0.0, "a coefficient >= 0")
        self._require("stpm", self.stpm > 0.0, "a positive squared PM steepness")
        self._require("power", self.power > 0.0, "a positive power")
        self._require("delta", 0.0 <= self.delta <= 1.0, "a weight in [0, 1]")
        self._require("tail_power", self.tail_power > 2.0, "a tail power > 2")

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the whitecapping source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        _whitecapping_kernel(
            energy, state.sigma, state.dsigma, float(state.dtheta), state.k, float(self.cds), float(self.stpm),
            float(self.power), float(self.delta), float(self.tail_power), source, diagonal,
        )


@numba.njit(parallel=True, cache=True)
def _westhuysen_kernel(energy, state, constants, source, diagonal):
    """``state`` a SourceState (read only), ``constants`` (C'_ds, B_r, C_ds, s_PM^2, tail power)."""
    cds_break, br, cds_komen, stpm, tail_power = constants
    sigma, dsigma, dtheta, k, cg = state.sigma, state.dsigma, state.dtheta, state.k, state.cg
    depth, u10, g = state.depth, state.u10, state.g
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        kmean, smean, steepness2 = _wam_means(energy[n], sigma, dsigma, dtheta, k[n], tail_power)
        if kmean <= 0.0:
            continue
        # the non-breaking (swell) part: Komen, power 4 on the steepness ratio, delta 0
        komen = cds_komen * (steepness2 / stpm) ** 2 * smean
        ustar = friction_velocity(u10[n])
        for i in range(nfreq):
            kk = k[n, i]
            row = 0.0
            for j in range(ndir):
                row += energy[n, i, j]
            saturation = cg[n, i] * kk * kk * kk * row * dtheta / br  # B(k) / B_r
            if saturation <= 0.0:
                continue
            power = 3.0 + math.tanh(25.76 * (ustar * kk / sigma[i] - 0.1))
            weight = 0.5 * (1.0 + math.tanh(10.0 * (math.sqrt(saturation) - 1.0)))
            kd = min(kk * depth[n], 20.0)
            breaking = (cds_break * saturation ** (0.5 * power) * math.tanh(kd) ** ((2.0 - power) / 4.0)
                        * math.sqrt(g * kk))
            rate = weight * breaking + (1.0 - weight) * komen * kk / kmean
            for j in range(ndir):
                source[n, i, j] -= rate * energy[n, i, j]
                diagonal[n, i, j] -= rate


@dataclass(frozen=True)
class Westhuysen2007(SourceTermBase):
    """Saturation-based whitecapping of van der Westhuysen, Zijlema & Battjes (2007) as in
    SWAN 41.51 (``GEN3 WESTHUYSEN``, ``WCAPPING AB``; swancom2 SWCAP, option 7).

    A weighted sum of a breaking part, active where the saturation ``B(k) = c_g k^3 E(sigma)``
    (direction-integrated, ``E(sigma) = int E dtheta``) exceeds its threshold B_r, and a
    Komen-type non-breaking part for the swell (van der Westhuysen et al. 2007, eqs. 6-10):

        S_wc = -[f_br C'_ds (B/B_r)^(p/2) (tanh kd)^((2-p)/4) sqrt(g k)
                 + (1 - f_br) C_ds (s~/s_PM)^4 sigma~ k/k~] E,
        p = 3 + tanh(25.76 (u*/c - 0.1)),   f_br = (1 + tanh(10 (sqrt(B/B_r) - 1))) / 2,

    with s~, k~, sigma~ the WAM means of :class:`Komen1984Whitecapping` (tail included).
    Checks: for strongly forced waves p -> 4 and in deep water the breaking rate is
    C'_ds (B/B_r)^2 sqrt(g k), for swell (u*/c -> 0) p -> 2 and the depth factor -> 1; below
    saturation (B << B_r) only the Komen part is left, with delta = 0 and C_ds = 3.0e-5.
    The diagonal is the rate itself (frozen B, SWAN's linearisation). Pair it with
    :class:`~hindcast.sources.wind.Yan1987` (SWAN refuses it with another wind input, and so
    does :class:`~hindcast.sources.SourceTerms`).

    Parameters
    ----------
    cds : float
        C'_ds of the breaking part (-), default 5.0e-5 (SWAN ``cds2``). Key ``cds``.
    br : float
        Saturation threshold B_r (-), default 1.75e-3 (SWAN ``br``). Key ``br``.
    cds_komen : float
        C_ds of the non-breaking part (-), default 3.0e-5 (hard-wired in SWAN 41.51).
    stpm : float
        s_PM^2 of the non-breaking part (-), default 3.02e-3.
    tail_power : float
        Power of the diagnostic tail in the mean quantities, default 4.

    Raises
    ------
    ConfigError
        For a negative coefficient or a non-positive threshold.
    """

    cds: float = 5.0e-5
    br: float = 1.75e-3
    cds_komen: float = 3.0e-5
    stpm: float = 3.02e-3
    tail_power: float = TAIL_POWER

    def __post_init__(self):
        self._require("cds", self.cds >= 0.0, "a coefficient >= 0")
        self._require("br", self.br > 0.0, "a positive saturation threshold")
        self._require("cds_komen", self.cds_komen >= 0.0, "a coefficient >= 0")
        self._require("stpm", self.stpm > 0.0, "a positive squared PM steepness")
        self._require("tail_power", self.tail_power > 2.0, "a tail power > 2")

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the whitecapping source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        constants = (float(self.cds), float(self.br), float(self.cds_komen), float(self.stpm), float(self.tail_power))
        _westhuysen_kernel(energy, numba_state(state), constants, source, diagonal)


@numba.njit(parallel=True, cache=True)
def _rogers_kernel(energy, sigma, dtheta, k, cg, a1, a2, p1, p2, saturation_threshold, source, diagonal):
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        cumulative = 0.0  # a2 int_0^f Delta^p2 df, trapezoidal in f (Hz) as SWAN's INTEGRATE
        previous = 0.0
        for i in range(nfreq):
            row = 0.0
            for j in range(ndir):
                row += energy[n, i, j]
            kk = k[n, i]
            # Delta = (E - E_T) / E_T with E_T = B_nt / (k^3 c_g) (the direction-integrated
            # threshold; the 2 pi of E(f) cancels)
            excess = max(0.0, row * dtheta * kk * kk * kk * cg[n, i] / saturation_threshold - 1.0)
            f_hz = sigma[i] / (2.0 * math.pi)
            term = excess**p2
            if i > 0:
                cumulative += 0.5 * (previous + term) * (f_hz - sigma[i - 1] / (2.0 * math.pi))
            previous = term
            rate = a1 * f_hz * excess**p1 + a2 * cumulative
            if rate <= 0.0:
                continue
            for j in range(ndir):
                source[n, i, j] -= rate * energy[n, i, j]
                diagonal[n, i, j] -= rate


@dataclass(frozen=True)
class Rogers2012(SourceTermBase):
    """ST6 whitecapping: the two-phase breaking dissipation of Babanin, Tsagareli, Young &
    Walker (2010) in the form of Rogers, Babanin & Wang (2012), as in SWAN 41.51 (``GEN3 ST6``
    with normalisation UP; SdsBabanin CALC_SDS):

        S_ds(f, theta) = -(T1 + T2) E(f, theta),
        T1 = a1 A f Delta(f)^p1,        T2 = a2 int_{f_min}^{f} A Delta(f')^p2 df',
        Delta = max(0, (E(f) - E_T(f)) / E_T(f)),   E_T(f) = 2 pi B_nt / (c_g k^3)

    (Rogers et al. 2012, eqs. 9-12; the threshold is the saturation B_nt = 0.035^2 of Babanin
    et al. 2007 written with the finite-depth k^3 c_g), E(f) the direction-integrated
    spectrum, the narrowness A fixed at 1 as in SWAN, T1 the inherent breaking of the band
    and T2 the breaking induced by longer waves. Checks: below the threshold (E <= E_T) both
    terms vanish; T1 is local, T2 never decreases with f; the same rate applies to every
    direction of a band, so the directional shape is kept. Since Delta = B / B_nt - 1 with
    B = k^3 c_g E(sigma), the term depends on the spectrum through its saturation alone.
    The diagonal is the rate (Delta frozen, SWAN's linearisation).

    Parameters
    ----------
    a1, a2 : float
        Coefficients on T1 and T2 (-), defaults 2.8e-6 and 3.5e-5 (SWAN 41.51's defaults and
        the user manual's recommendation). Keys ``a1``, ``a2``.
    p1, p2 : float
        Powers on Delta in T1 and T2, default 4 each. Keys ``p1``, ``p2``.
    saturation_threshold : float
        B_nt (-), default 0.035^2 (Babanin et al. 2007).

    Raises
    ------
    ConfigError
        For a negative coefficient, a non-positive power or threshold.
    """

    a1: float = 2.8e-6
    a2: float = 3.5e-5
    p1: float = 4.0
    p2: float = 4.0
    saturation_threshold: float = 0.035**2

    def __post_init__(self):
        self._require("a1", self.a1 >= 0.0, "a coefficient >= 0")
        self._require("a2", self.a2 >= 0.0, "a coefficient >= 0")
        self._require("p1", self.p1 > 0.0, "a positive power")
        self._require("p2", self.p2 > 0.0, "a positive power")
        self._require("saturation_threshold", self.saturation_threshold > 0.0, "a positive saturation")

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the whitecapping source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        _rogers_kernel(energy, state.sigma, float(state.dtheta), state.k, state.cg, float(self.a1), float(self.a2),
                       float(self.p1), float(self.p2), float(self.saturation_threshold), source, diagonal)
