"""Depth-induced breaking: Battjes & Janssen (1978) as in SWAN 41.51 (``BREAKING CONSTANT``).

Bore model (Battjes & Janssen 1978, eq. 15; SWAN technical documentation eq. 2.50):

    D_tot = -(alpha / 4) Q_b (sigma_01 / 2 pi) H_max^2,      H_max = gamma d,

distributed over the spectrum in proportion to the energy,

    S_br(sigma, theta) = D_tot E(sigma, theta) / E_tot = -W E,
    W = alpha sigma_01 Q_b / (pi BB),      BB = 8 E_tot / H_max^2 = (H_rms / H_max)^2.

Where the waves are higher than the bore model allows (BB >= 1, so Q_b = 1), SWAN 41.51
(swancom2 SSURF; the limit H_rms -> H_max, Q_b -> 1 in the notes of its SWCAP) holds the
rate at its value at BB = 1, ``W = alpha sigma_01 / pi``, instead of letting it fall as 1 / BB
with D_tot frozen at its Q_b = 1 value: the dissipation then grows with the energy. The two
agree at BB = 1. The difference matters next to a shoreline, where the flux arrives
faster than D_tot ~ H_max^2 ~ d^2 can take it: on a 1:50 beach with 1/BB, H_s reached
1.9 d at 0.1 m depth (BENCHMARKS.md).

``E_tot`` (with the diagnostic tail) and ``sigma_01 = m1 / m0`` (SWAN SMEBRK) come from
:mod:`hindcast.sources._integrals`. The fraction of breaking waves solves the implicit
relation ``(1 - Q_b) / ln Q_b = -BB``; SWAN (swancom3 FRABRE) does not iterate but takes
one Newton step from ``Q_0``:

    B = sqrt(BB);   Q_0 = 0 (B <= 0.5),  (2B - 1)^2 (0.5 < B <= 1);
    Q_b = 0 (B <= 0.2),  Q_0 - B^2 (Q_0 - z) / (B^2 - z) with z = exp((Q_0 - 1)/B^2)
    (0.2 < B < 1),  1 (B >= 1).

The implicit step takes SWAN's linearisation (SWAN technical documentation, 41.51, eqs.
3.140-3.149): the Newton form ``S^{n+1} = S^n + (dS/dE)^n (E^{n+1} - E^n)`` with ``S^n``
written at the new level, ``S^{n+1} = -W E^{n+1} + (dS/dE)^n (E^{n+1} - E^n)``, which keeps E
positive because

    dS/dE = -W + (d(-W)/dBB) BB = -(alpha sigma_01 / pi) dQ_b/dBB = -W (1 - Q_b) / (BB - Q_b)

with ``dQ_b/dBB = Q_b (1 - Q_b) / (BB (BB - Q_b))`` from differentiating the implicit relation
and using it again (BB is SWAN's script B; the tests check it against a central difference of
D_tot). It tends to -2 W as BB -> 1 from below; from BB = 1 on it is 0 (SWAN's SbrD).
So the source is ``-W E^n`` and the diagonal ``-W + dS/dE``. The Picard form (diagonal ``-W``,
Q_b held fixed; used here before 2026-12-18) has the same fixed point, but at a 10-minute step
it alternated between two states from step to step at the breaking nodes of the sample storm
(Hs 0.38 and 0.52 m at 0.83 m depth), because the dissipation rate W falls as E grows past
saturation.

The energy cap. No dissipation rate that stays finite can hold the waves to the depth right
at a shoreline: with E_tot = F / c_g and c_g -> 0, any finite rate W leaves a finite flux F
there, so E_tot grows as d -> 0 (on the 1:50 beach above, H_s passed 0.73 d from 1.4 m
depth in). Spectral models therefore cap the energy itself, by rescaling the spectrum at a
node to ``E_tot = (c H_max / 4)^2``, that is ``H_s <= c H_max``:

- SWAN 41.51 (swancom1 SINTGRL): ``EMAX = 0.25 (gamma d)^2``, c = 2, applied before the
  sources;
- WWM-III (A. Roland's Wind Wave Model, SWAN's breaking on unstructured grids; its routine
  BREAK_LIMIT): ``EMAX = H_max^2 / 16``, c = 1, on the state after the step;
- WAVEWATCH III's Miche-type limiter (switch MLIM): ``H_s <= 1.6 tanh(k d) / k``.

``hs_max_ratio`` is c. The default is 1, H_s <= gamma d = 0.73 d: the breaker index read
as a bound on H_s, the depth-limited sea that coastal design takes; c = 2 is SWAN's, whose
cap lets H_s reach 1.46 d. The cap is applied before the sources, as SWAN does, and again
to the state at the end of each step, as WWM-III does, so that no output exceeds it. It
changes the state, so it is a separate call for the time stepper,
:meth:`BattjesJanssen1978.cap_energy`. :meth:`BattjesJanssen1978.fraction` gives Q_b.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.sources._integrals import node_moments
from hindcast.sources.state import SourceState, SourceTermBase, check_arrays
from hindcast.sources.tail import TAIL_POWER

__all__ = ["BattjesJanssen1978", "fraction_of_breaking"]


@numba.njit(cache=True)
def fraction_of_breaking(bb: float) -> float:
    """Q_b from BB = (H_rms / H_max)^2 by SWAN's one-step Newton approximation (FRABRE)."""
    if bb <= 0.0:
        return 0.0
    b = math.sqrt(bb)
    if b <= 0.2:
        return 0.0
    if b >= 1.0:
        return 1.0
    q0 = 0.0 if b <= 0.5 else (2.0 * b - 1.0) ** 2
    z = math.exp((q0 - 1.0) / bb)
    return q0 - bb * (q0 - z) / (bb - z)


@numba.njit(parallel=True, cache=True)
def _breaking_kernel(energy, sigma, dsigma, dtheta, k, depth, alpha, gamma, tail_power, source, diagonal):
    nnode, nfreq, ndir = energy.shape
    for n in numba.prange(nnode):
        m0, m1, m_1, e_rk = node_moments(energy[n], sigma, dsigma, dtheta, k[n], tail_power)
        if m0 <= 0.0:
            continue
        hmax = gamma * depth[n]
        bb = 8.0 * m0 / (hmax * hmax)
        qb = fraction_of_breaking(bb)
        if qb <= 0.0:
            continue
        if bb >= 1.0:
            # H_rms >= H_max: SWAN's W = alpha sigma_01 / pi, no 1 / BB (module docstring)
            rate = alpha * (m1 / m0) / math.pi
            slope = 0.0
        else:
            rate = alpha * (m1 / m0) * qb / (math.pi * bb)
            # dS/dE = D~ + (dD~/dB) B = D~ (1 - Q_b) / (B - Q_b) (module docstring)
            slope = rate * (1.0 - qb) / (bb - qb) if bb > qb else 0.0
        for i in range(nfreq):
            for j in range(ndir):
                source[n, i, j] -= rate * energy[n, i, j]
                diagonal[n, i, j] -= rate + slope


@numba.njit(parallel=True, cache=True)
def _qb_kernel(energy, sigma, dsigma, dtheta, k, depth, gamma, hs_max_ratio, tail_power, cap, qb, capped):
    nnode = energy.shape[0]
    for n in numba.prange(nnode):
        m0, m1, m_1, e_rk = node_moments(energy[n], sigma, dsigma, dtheta, k[n], tail_power)
        hmax = gamma * depth[n]
        emax = (0.25 * hs_max_ratio * hmax) ** 2  # H_s = 4 sqrt(E_tot) <= hs_max_ratio H_max
        capped[n] = False
        if cap and m0 > emax:
            factor = emax / m0
            for i in range(energy.shape[1]):
                for j in range(energy.shape[2]):
                    energy[n, i, j] = max(0.0, factor * energy[n, i, j])
            m0 = emax
            capped[n] = True
        qb[n] = fraction_of_breaking(8.0 * m0 / (hmax * hmax)) if m0 > 0.0 else 0.0


@dataclass(frozen=True)
class BattjesJanssen1978(SourceTermBase):
    """Battjes & Janssen (1978) depth-induced breaking (SWAN ``BREAKING CONSTANT``).

    Parameters
    ----------
    alpha : float
        Dissipation rate coefficient alpha_BJ (-), default 1.0. Config key ``alpha``.
    gamma : float
        Breaker index gamma = H_max / d (-), default 0.73 (Battjes & Stive 1985 mean).
        Config key ``gamma``.
    hs_max_ratio : float
        The energy cap (module docstring): the largest H_s a node may hold, as a multiple of
        H_max (-). Default 1.0, H_s <= gamma d (WWM-III); 2.0 is SWAN 41.51's
        E_tot <= H_max^2 / 4. Config key ``hs_max_ratio``.
    tail_power : float
        Power p of the diagnostic E ~ sigma^-p tail in the integrals, default 4.

    Raises
    ------
    ConfigError
        For a negative ``alpha``, a non-positive ``gamma`` or ``hs_max_ratio``, or
        ``tail_power <= 2``.
    """

    alpha: float = 1.0
    gamma: float = 0.73
    hs_max_ratio: float = 1.0
    tail_power: float = TAIL_POWER

    def __post_init__(self):
        self._require("alpha", self.alpha >= 0.0, "a dissipation coefficient >= 0")
        self._require("gamma", self.gamma > 0.0, "a positive breaker index H_max/d")
        self._require("hs_max_ratio", self.hs_max_ratio > 0.0, "a positive ratio H_s,max / H_max (SWAN's is 2)")
        self._require("tail_power", self.tail_power > 2.0, "a tail power > 2")

    def fraction(self, energy: np.ndarray, state: SourceState) -> np.ndarray:
        """Fraction of breaking waves Q_b per node, float64[nnode] (e.g. for the limiter's ``qb``)."""
        return self._qb(energy, state, False)[0]

    def _qb(self, energy, state, cap: bool):
        """(Q_b, capped) per node from the kernel; ``cap`` scales E_tot down in place."""
        check_arrays(energy, state)
        qb = np.empty(energy.shape[0])
        capped = np.empty(energy.shape[0], dtype=np.bool_)
        _qb_kernel(
            energy, state.sigma, state.dsigma, float(state.dtheta), state.k, state.depth, float(self.gamma),
            float(self.hs_max_ratio), float(self.tail_power), cap, qb, capped,
        )
        return qb, capped

    def cap_energy(self, energy: np.ndarray, state: SourceState, depth: np.ndarray | None = None) -> np.ndarray:
        """The energy cap: scale a node's spectrum down to H_s = hs_max_ratio H_max where larger.

        ``depth`` (m, float64[nnode]) is the depth H_max = gamma d is taken from, default
        ``state.depth`` (floored at SWAN's DEPMIN, 0.05 m); the time stepper passes the depth
        of the grid, so that the cap holds against the depth written with the output also
        where it is below DEPMIN (0 at a node that is not wet). Modifies ``energy`` in place;
        returns a bool[nnode] mask of the nodes capped. The time stepper applies it before
        the sources (SWAN) and after the step (WWM-III).
        """
        if depth is None:
            return self._qb(energy, state, True)[1]
        depth = np.ascontiguousarray(depth, dtype=np.float64)
        if depth.shape != state.depth.shape:
            raise ValueError(f"cap_energy: depth has shape {depth.shape}, expected {state.depth.shape}")
        return self._qb(energy, state._replace(depth=np.maximum(depth, 0.0)), True)[1]

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the breaking source and diagonal into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        _breaking_kernel(
            energy, state.sigma, state.dsigma, float(state.dtheta), state.k, state.depth,
            float(self.alpha), float(self.gamma), float(self.tail_power), source, diagonal,
        )
