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

from hindcast.sources.state import SourceState, SourceTermBase, check_arrays, numba_state

__all__ = ["Komen1984", "Yan1987", "Donelan2006", "wu_drag", "friction_velocity", "hwang_drag",
           "hwang_friction_velocity"]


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


@numba.njit(cache=True)
def hwang_drag(u10: float) -> float:
    """Drag coefficient C_d of Hwang (2011, eq. 10) as in SWAN 41.51 (``WINDP1`` with ST6):
    ``(-0.016 U10^2 + 0.967 U10 + 8.058) 1e-4``; 1.61e-3 at 10 m/s (Wu: 1.45e-3)."""
    return (-0.016 * u10 * u10 + 0.967 * u10 + 8.058) * 1e-4


@numba.njit(cache=True)
def hwang_friction_velocity(u10: float) -> float:
    """u* = sqrt(C_d) U10 (m/s) with the Hwang (2011) drag, held at its value at 50.33 m/s
    (2.026 m/s) above that speed, where the quadratic fit turns over (SWAN 41.51)."""
    if u10 > 50.33:
        return 2.026
    return math.sqrt(hwang_drag(u10)) * u10


@numba.njit(cache=True, inline="always")
def _linear_coefficient(s, sigma_pm, linear_a, g):
    """a / (2 pi g^2) exp(-min(2, sigma_PM / sigma)^4) of the linear term at sigma >= 0.7
    sigma_PM, 0 below that and when ``linear_a`` is 0 (module docstring): A = this times
    (u* max(0, cos))^4."""
    if linear_a > 0.0 and s >= 0.7 * sigma_pm:
        arg = min(2.0, sigma_pm / s)
        return linear_a / (2.0 * math.pi * g * g) * math.exp(-(arg**4))
    return 0.0


#: The growth-rate forms of :func:`_wind_kernel`.
SNYDER_KOMEN, YAN = 0, 1


@numba.njit(parallel=True, cache=True)
def _wind_kernel(energy, state, cos_theta, sin_theta, form, coef, critical, linear_a, source, diagonal):
    """Exponential growth ``beta E`` (+ the linear term) for every bin, in place; ``state`` a
    SourceState (read only).

    ``form`` SNYDER_KOMEN: ``beta = coef[0] (critical x cos - 1) sigma`` (coef[0] = C rho_a/rho_w);
    YAN: ``beta = ((coef[0] x^2 + coef[1] x + coef[2]) cos + coef[3]) sigma``; ``x = u*/c``,
    ``cos = cos(theta - theta_wind)``; only ``beta > 0`` counts.
    """
    sigma, k, u10, wind_dir, g = state.sigma, state.k, state.u10, state.wind_dir, state.g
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
            a0 = _linear_coefficient(s, sigma_pm, linear_a, g)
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
        energy, numba_state(state), np.cos(state.theta), np.sin(state.theta), form, np.asarray(coef, dtype=np.float64),
        float(term.critical), float(term.linear_coefficient) if term.linear_growth else 0.0, source, diagonal,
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


#: Highest frequency (Hz) of the diagnostic tail over which the ST6 stress is integrated.
ST6_STRESS_FMAX = 10.0


@numba.njit(cache=True)
def _reduced_stress(reduction, x, tx, ty, nfreq, tail_x, tail_weight, base_x, base_y, want_slope):
    """|tau| (Pa) of the input scaled by L(f) = min(1, exp((1 - U/c) R)) at ``R = reduction``,
    and, if ``want_slope``, d|tau|/dR; ``tx, ty`` the per-frequency stress of the unreduced
    input, ``tail_weight`` (x, y pair) that of each diagnostic tail bin, ``base`` the viscous
    plus linear-input stress."""
    vx = base_x
    vy = base_y
    dx = 0.0
    dy = 0.0
    for i in range(nfreq):
        a = (1.0 - x[i]) * reduction
        if a < 0.0:
            f = math.exp(a)
            vx += f * tx[i]
            vy += f * ty[i]
            if want_slope:
                dx += (1.0 - x[i]) * f * tx[i]
                dy += (1.0 - x[i]) * f * ty[i]
        else:
            vx += tx[i]
            vy += ty[i]
    for m in range(tail_x.size):
        a = (1.0 - tail_x[m]) * reduction
        f = math.exp(a) if a < 0.0 else 1.0
        vx += f * tail_weight[0]
        vy += f * tail_weight[1]
        if want_slope and a < 0.0:
            dx += (1.0 - tail_x[m]) * f * tail_weight[0]
            dy += (1.0 - tail_x[m]) * f * tail_weight[1]
    tau = math.sqrt(vx * vx + vy * vy)
    slope = (vx * dx + vy * dy) / tau if (want_slope and tau > 0.0) else 0.0
    return tau, slope


@numba.njit(cache=True)
def _stress_reduction(x, tx, ty, nfreq, tail_x, tail_weight, base_x, base_y, tau_max):
    """R >= 0 with |tau(R)| = tau_max (0 when the unreduced stress is below it), by Newton
    steps kept inside a bracket that bisection narrows: |tau| falls monotonically with R to
    at most the viscous plus linear stress (< 0.91 tau_max), so a root exists."""
    tau, _ = _reduced_stress(0.0, x, tx, ty, nfreq, tail_x, tail_weight, base_x, base_y, False)
    if tau < tau_max or tau < 1e-10:
        return 0.0
    lo = 0.0
    hi = 0.05
    for _ in range(200):
        tau, _ = _reduced_stress(hi, x, tx, ty, nfreq, tail_x, tail_weight, base_x, base_y, False)
        if tau <= tau_max:
            break
        lo = hi
        hi *= 2.0
    r = 0.5 * (lo + hi)
    for _ in range(100):
        tau, slope = _reduced_stress(r, x, tx, ty, nfreq, tail_x, tail_weight, base_x, base_y, True)
        err = tau - tau_max
        if abs(err) <= 1e-7 * tau_max:
            break
        if err > 0.0:
            lo = r
        else:
            hi = r
        step = r - err / slope if slope < 0.0 else -1.0
        r = step if lo < step < hi else 0.5 * (lo + hi)
        if hi - lo <= 1e-12 * hi:
            break
    return r


@numba.njit(parallel=True, cache=True)
def _donelan_kernel(energy, state, constants, tail_sigma, nchunk, source, diagonal):
    """``state`` a SourceState (read only), ``constants`` (windscaling, critical, linear_a,
    linear_share) with linear_a = 0 for no linear term."""
    windscaling, critical, linear_a, linear_share = constants
    sigma, dsigma, dtheta, k, cg = state.sigma, state.dsigma, state.dtheta, state.k, state.cg
    u10, wind_dir, g, rho_air, rho_water = state.u10, state.wind_dir, state.g, state.rho_air, state.rho_water
    cos_theta = np.cos(state.theta)
    sin_theta = np.sin(state.theta)
    nnode, nfreq, ndir = energy.shape
    ratio = rho_air / rho_water
    chunk = (nnode + nchunk - 1) // nchunk
    for ic in numba.prange(nchunk):
        beta = np.empty((nfreq, ndir))
        linear = np.zeros((nfreq, ndir))
        x = np.empty(nfreq)
        tx = np.empty(nfreq)
        ty = np.empty(nfreq)
        tail_x = np.empty(tail_sigma.size)
        tail_weight = np.empty(2)
        for n in range(ic * chunk, min(nnode, (ic + 1) * chunk)):
            ustar = hwang_friction_velocity(u10[n])
            if ustar <= 0.0:
                continue
            proxy = windscaling * ustar
            cos_w = math.cos(wind_dir[n])
            sin_w = math.sin(wind_dir[n])
            # exponential input, Rogers et al. (2012) eqs. 4-8
            for i in range(nfreq):
                s = sigma[i]
                kk = k[n, i]
                row = 0.0
                peak = 0.0
                for j in range(ndir):
                    e = energy[n, i, j]
                    row += e
                    if e > peak:
                        peak = e
                if peak > 0.0:
                    spread = 0.0
                    for j in range(ndir):
                        spread += energy[n, i, j] / peak
                    spread *= dtheta
                else:
                    spread = ndir * dtheta  # an empty band: K(theta) = 1 (SWAN)
                saturation = row * dtheta * kk * kk * kk * cg[n, i] / spread  # B_n = A E(sigma) k^3 c_g
                root_bn = math.sqrt(saturation)
                x[i] = proxy * kk / s
                sx = 0.0
                sy = 0.0
                for j in range(ndir):
                    cosdif = cos_theta[j] * cos_w + sin_theta[j] * sin_w
                    w = x[i] * cosdif - 1.0
                    if w > 0.0:
                        w = w * w
                        rate = (2.8 - (1.0 + math.tanh(10.0 * root_bn * w - 11.0))) * root_bn * w * s * ratio
                    else:
                        rate = 0.0
                    beta[i, j] = rate
                    sin_e = rate * energy[n, i, j]
                    sx += sin_e * cos_theta[j]
                    sy += sin_e * sin_theta[j]
                # tau = rho_w g int S_in (k / sigma) (cos, sin) dsigma dtheta
                weight = rho_water * g * kk / s * dsigma[i] * dtheta
                tx[i] = sx * weight
                ty[i] = sy * weight
            # the diagnostic tail to 10 Hz: S_in ~ sigma^-2 from the last bin, deep water;
            # each tail bin then carries the same stress (S c^-1 dsigma ~ sigma^0)
            last = nfreq - 1
            tail_factor = sigma[last] * sigma[last] / (g * k[n, last])  # 1 in deep water
            tail_weight[0] = tx[last] * tail_factor
            tail_weight[1] = ty[last] * tail_factor
            for m in range(tail_sigma.size):
                tail_x[m] = proxy * tail_sigma[m] / g
            # linear input (Cavaleri & Malanotte-Rizzoli 1981) as SWAN's SWIND0_NRL: damped as
            # f^-3 above 1 Hz and scaled so that its stress stays within linear_share of rho_a u*^2
            lin_x = 0.0
            lin_y = 0.0
            tau_max = rho_air * ustar * ustar
            if linear_a > 0.0:
                sigma_pm = g / (critical * ustar)
                for i in range(nfreq):
                    s = sigma[i]
                    for j in range(ndir):
                        linear[i, j] = 0.0
                    a0 = _linear_coefficient(s, sigma_pm, linear_a, g)
                    if a0 == 0.0:
                        continue
                    f_hz = s / (2.0 * math.pi)
                    if f_hz > 1.0:
                        a0 *= f_hz**-3
                    weight = rho_water * g * k[n, i] / s * dsigma[i] * dtheta
                    for j in range(ndir):
                        cosdif = cos_theta[j] * cos_w + sin_theta[j] * sin_w
                        if cosdif > 0.0:
                            a = a0 * (ustar * cosdif) ** 4
                            linear[i, j] = a
                            lin_x += a * cos_theta[j] * weight
                            lin_y += a * sin_theta[j] * weight
                size = math.sqrt(lin_x * lin_x + lin_y * lin_y)
                if size > linear_share * tau_max:
                    shrink = linear_share * tau_max / size
                    lin_x *= shrink
                    lin_y *= shrink
                    for i in range(nfreq):
                        for j in range(ndir):
                            linear[i, j] *= shrink
            # viscous stress, Tsagareli et al. (2010, eq. 3.7) with U10 held at 14.67 m/s
            # (where it peaks) and capped at 0.9 rho_a u*^2, along the wind (SWAN 41.51)
            u_v = min(u10[n], 14.6666666667)
            tau_v = min(rho_air * (1.1e-3 - 5.0e-5 * u_v) * u_v * u_v, 0.9 * tau_max)
            reduction = _stress_reduction(x, tx, ty, nfreq, tail_x, tail_weight, tau_v * cos_w + lin_x,
                                          tau_v * sin_w + lin_y, tau_max)
            for i in range(nfreq):
                a = (1.0 - x[i]) * reduction
                factor = math.exp(a) if a < 0.0 else 1.0
                for j in range(ndir):
                    b = factor * beta[i, j]
                    source[n, i, j] += b * energy[n, i, j]
                    diagonal[n, i, j] += b
                    if linear_a > 0.0:
                        source[n, i, j] += linear[i, j]


def st6_tail_sigma(sigma: np.ndarray, fmax: float = ST6_STRESS_FMAX) -> np.ndarray:
    """The radian frequencies of the diagnostic tail the ST6 stress is summed over: from the
    last bin on by factors ``1 + ln r`` (SWAN's ``FRINTF + 1``) up to the first above ``fmax``
    Hz (SWAN 41.51 ``CALC_LFACTOR``)."""
    ln_r = float(np.log(sigma[1] / sigma[0]))
    out = []
    s = float(sigma[-1])
    while s / (2.0 * np.pi) <= fmax and len(out) < 1000:
        s *= 1.0 + ln_r
        out.append(s)
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class Donelan2006(SourceTermBase):
    """ST6 wind input: Donelan et al. (2006) as set out by Rogers, Babanin & Wang (2012) with
    the stress constraint of Tsagareli, Babanin, Walker & Young (2010), as in SWAN 41.51
    (``GEN3 ST6``, SdsBabanin SWIND_DBYB and CALC_LFACTOR).

        beta = (rho_a / rho_w) G sqrt(B_n) W sigma,          W = max(0, (U / c) cos(theta - theta_w) - 1)^2,
        G = 2.8 - [1 + tanh(10 sqrt(B_n) W - 11)],          B_n = A E(sigma) k^3 c_g

    (Rogers et al. 2012, eqs. 4-8; Donelan et al. 2006, eq. 7), with U = ``windscaling`` u*
    (SWAN's U10PROXY; Rogers et al. take 28, SWAN 41.51 32), u* from the Hwang (2011) drag,
    E(sigma) = int E dtheta and A = 1 / int K(theta) dtheta the narrowness, K the spectrum of
    the band divided by its largest value. Physical constraint (Rogers et al. 2012, section
    2c): the wave-supported stress rho_w g int S_in k/sigma dsigma dtheta (a vector, SWAN's
    VECTAU; the input extended as sigma^-2 to 10 Hz), plus the viscous stress
    rho_a (1.1e-3 - 5e-5 U10) U10^2 along the wind (Tsagareli et al. 2010 eq. 3.7; U10 held
    at 14.67 m/s and at most 0.9 rho_a u*^2) and the linear input's, may not exceed
    rho_a u*^2; where it would, the input is scaled by L(f) = min(1, exp((1 - U/c) R)) with
    R solved for. Checks: W = 0 for waves at or faster than U (no input to swell, none
    against the wind); the rate grows as (U/c)^2 for young waves; in a band with B_n -> 0 it
    vanishes as sqrt(B_n). The diagonal is beta L (>= 0: explicit, as SWAN).

    Parameters
    ----------
    windscaling : float
        U / u* of the wind speed in the formula, default 32 (SWAN 41.51 ``WNDSCL``; the user
        manual's parameter list says 28, its text and the code 32). Key ``windscaling``.
    linear_growth : bool
        Add the Cavaleri & Malanotte-Rizzoli (1981) term (SWAN ``AGROW``), default False
        (SWAN's default; the SWAN ST6 reference runs have AGROW).
    linear_coefficient : float
        Its a (-), default 1.5e-3.
    critical : float
        U/u* that sets sigma_PM = g / (28 u*) in the linear term's filter, default 28.
    linear_share : float
        Largest share of rho_a u*^2 the linear input's stress may take, default 0.01
        (SWAN SWIND0_NRL).

    Raises
    ------
    ConfigError
        For a non-positive ``windscaling`` or ``critical``, a negative linear coefficient or
        a ``linear_share`` outside [0, 1].
    """

    windscaling: float = 32.0
    linear_growth: bool = False
    linear_coefficient: float = 1.5e-3
    critical: float = 28.0
    linear_share: float = 0.01

    def __post_init__(self):
        self._require("windscaling", self.windscaling > 0.0, "a positive U/u* ratio")
        self._require("linear_share", 0.0 <= self.linear_share <= 1.0, "a share in [0, 1]")
        _check_linear(self)

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the wind source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        if np.any(~(state.u10 >= 0.0)):
            raise ValueError("state.u10: expected wind speeds >= 0 (m/s)")
        nchunk = max(1, min(energy.shape[0], 4 * numba.get_num_threads()))
        constants = (float(self.windscaling), float(self.critical),
                     float(self.linear_coefficient) if self.linear_growth else 0.0, float(self.linear_share))
        _donelan_kernel(energy, numba_state(state), constants, st6_tail_sigma(state.sigma), nchunk, source, diagonal)
