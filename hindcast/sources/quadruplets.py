"""Quadruplet wave-wave interactions: the Discrete Interaction Approximation (DIA).

Hasselmann, Hasselmann, Allender & Barnett (1985) as implemented in SWAN 41.51
(swancom4 FAC4WW / SWSNL1, ``QUADRUPL``; SWAN technical documentation section 2.3.3).

Two mirror quadruplets per bin: sigma_1 = sigma_2 = sigma, sigma_3 = (1 + lambda) sigma,
sigma_4 = (1 - lambda) sigma, at angles theta_3 = theta + dtheta_4*, theta_4 =
theta - dtheta_3* (and the mirror with the signs swapped), where (deep-water resonance)

    dtheta_3* = acos(((1-l)^4 + 4 - (1+l)^4) / (4 (1-l)^2)),
    dtheta_4* = asin(-sin(dtheta_3*) (1-l)^2 / (1+l)^2)          (l = lambda).

In E(f, theta) = 2 pi E(sigma, theta) and per central bin (SWAN eq. 2.36-2.38):

    delta = C_sh C_nl4 f^11 / g^4 E0 [E0 (E+ / (1+l)^4 + E- / (1-l)^4)
                                      - 2 E+ E- / ((1+l)^4 (1-l)^4)],
    S(sigma, theta) += -2 delta,  S(sigma_3, theta_3) += delta,  S(sigma_4, theta_4) += delta,

with E+ and E- bilinearly interpolated in (f, theta) between the four surrounding bins,
and the source spread back onto those bins with the same weights (gathered form as SWAN).
On a logarithmic grid the weights make the transfer conserve sum(S dsigma dtheta) exactly
whenever all bins involved lie on the grid. Outside the grid (SWAN's "unfolded" spectrum):
below the lowest frequency E = 0; above the highest frequency the diagnostic tail
``E[M + n] = E[M] r^(-p n)``, p = 4; with a full circle directions wrap. On a sector they
wrap too by default, as in SWAN's SWSNL1/2, which fill the unfolded spectrum with the
direction index taken modulo the sector's number of directions, as if the sector were a
circle. That is what SWAN's sector runs compute: on the ST6 half-plane reference tables
it is the difference between Tp within 1 % of SWAN's and 45 % off (BENCHMARKS.md).
``wrap_sector=False`` puts E = 0 outside the sector instead, so that energy the
interactions move past an edge is lost.

Shallow-water scaling (Hasselmann & Hasselmann 1981 fit by Komen et al. 1994; SWAN
PQUAD(3..5)) with SWAN's lower limit on k_p d:

    C_sh = 1 + C_sh1 / x (1 - C_sh2 x) exp(C_sh3 x),   x = max(0.75 k~ d, 0.5),

k~ the WAM mean wavenumber (SWAN KMESPC, see :mod:`hindcast.sources._integrals`).

The diagonal, by ``implicit``:

* ``"patankar"`` (default; SWAN's default iquad = 2, swancom4 SWSNL2): negative sources
  are treated implicitly, ``D = S / E`` where ``S < 0`` (E floored at 1e-18), 0 elsewhere,
  which keeps E positive under ``dE = dt S / (1 - dt min(D, 0))``;
* ``"jacobian"`` (SWAN iquad = 1, SWSNL1's DSNL): the derivative of each bin's source with
  respect to its own energy through its central term and through the lobes in which it is
  an interpolation node (weights squared); either sign. SWAN adds DSNL / (2 pi)^3 to its
  matrix, which is not the derivative in action units; here D is dS/dE itself;
* ``"explicit"``: the diagonal is left untouched.

Off where the Ursell number ``U = g H_s / (2 sqrt(2) sigma_01^2 d^2)`` (SWAN SINTGRL)
exceeds ``ursell_limit`` (default 10). SWAN does this only after a ``LIMITER`` command
and only computes U when triads are on, so in SWAN's GEN3 KOMEN runs without triads the
quadruplets are never switched off; use ``ursell_limit=None`` for that. SWAN also switches
a node off permanently; here the test is made on every call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np

from hindcast.sources._integrals import node_moments
from hindcast.sources.state import SourceState, SourceTermBase, check_arrays, log_ratio, numba_state
from hindcast.sources.tail import TAIL_POWER

__all__ = ["DIA", "DiaGeometry", "dia_geometry"]


class DiaGeometry(NamedTuple):
    """Interpolation indices and weights of the DIA on one spectral grid (SWAN FAC4WW).

    ``offsets`` = (isp, isp1, ism, ism1, idp, idp1, idm, idm1): frequency offsets of the
    (1 + lambda) and (1 - lambda) lobes (Fortran INT truncation, ism < 0) and direction
    offsets of the lobes. ``weights`` = AWG1..AWG8 (float64[8]); ``af11`` = f^11 from the
    first bin to the last interacting tail bin (float64[nfreq - ism1]).
    """

    offsets: np.ndarray
    weights: np.ndarray
    af11: np.ndarray
    full_circle: bool


_GEOMETRY_CACHE: dict = {}
_MODES = {"explicit": 0, "patankar": 1, "jacobian": 2}


def dia_geometry(sigma: np.ndarray, dtheta: float, ndir: int, lambda_: float = 0.25) -> DiaGeometry:
    """DIA indices and weights for a logarithmic frequency grid (cached per grid).

    Parameters
    ----------
    sigma : float64[nfreq]
        Radian frequencies (rad/s), logarithmic.
    dtheta : float
        Direction bin width (rad).
    ndir : int
        Number of directions; a full circle when ``ndir * dtheta`` is 2 pi.
    lambda_ : float
        Quadruplet shape parameter lambda.

    Raises
    ------
    ValueError
        If the grid is not logarithmic or too coarse for the interaction (lobes farther
        than the grid reaches).
    """
    key = (np.asarray(sigma, dtype=np.float64).tobytes(), float(dtheta), int(ndir), float(lambda_))
    cached = _GEOMETRY_CACHE.get(key)
    if cached is not None:
        return cached
    ln_r = log_ratio(sigma)
    r = math.exp(ln_r)
    lamm2 = (1.0 - lambda_) ** 2
    lamp2 = (1.0 + lambda_) ** 2
    delth3 = math.acos((lamm2**2 + 4.0 - lamp2**2) / (4.0 * lamm2))
    delth4 = math.asin(-math.sin(delth3) * lamm2 / lamp2)
    cidp = abs(delth4 / dtheta)
    idp = int(cidp)
    idp1 = idp + 1
    widp = cidp - idp
    cidm = abs(delth3 / dtheta)
    idm = int(cidm)
    idm1 = idm + 1
    widm = cidm - idm
    isp = int(math.log(1.0 + lambda_) / ln_r)
    isp1 = isp + 1
    wisp = (1.0 + lambda_ - r**isp) / (r**isp1 - r**isp)
    ism = int(math.log(1.0 - lambda_) / ln_r)
    ism1 = ism - 1
    wism = (r**ism - (1.0 - lambda_)) / (r**ism - r**ism1)
    full_circle = abs(ndir * dtheta - 2.0 * math.pi) < 1e-6 * 2.0 * math.pi
    if max(idm1, idp1) >= ndir:
        raise ValueError(f"state.dtheta: direction bins too fine/few for the DIA ({ndir} bins of {dtheta} rad)")
    weights = np.array(
        [
            widp * wisp, (1 - widp) * wisp, widp * (1 - wisp), (1 - widp) * (1 - wisp),
            widm * wism, (1 - widm) * wism, widm * (1 - wism), (1 - widm) * (1 - wism),
        ]
    )
    nfreq = len(sigma)
    ncentre = nfreq - ism1
    f = np.empty(ncentre)
    f[:nfreq] = np.asarray(sigma) / (2.0 * np.pi)
    for i in range(nfreq, ncentre):
        f[i] = f[i - 1] * r
    geometry = DiaGeometry(
        offsets=np.array([isp, isp1, ism, ism1, idp, idp1, idm, idm1], dtype=np.int64),
        weights=weights,
        af11=f**11,
        full_circle=bool(full_circle),
    )
    _GEOMETRY_CACHE[key] = geometry
    return geometry


@numba.njit(cache=True)
def _dia_node(e, out_s, out_d, ue, sa1, sa2, da, geo, cons, factors, mode):
    """DIA for one node; ``ue``, ``sa1``, ``sa2``, ``da`` are scratch arrays (see driver),
    ``geo`` the :class:`DiaGeometry`, ``factors`` (fachfr, dal1, dal2, dal3)."""
    offsets, w, af11, full_circle = geo.offsets, geo.weights, geo.af11, geo.full_circle
    fachfr, dal1, dal2, dal3 = factors
    nfreq, ndir = e.shape
    isp = offsets[0]
    isp1 = offsets[1]
    ism = offsets[2]
    ism1 = offsets[3]
    idp = offsets[4]
    idp1 = offsets[5]
    idm = offsets[6]
    idm1 = offsets[7]
    dd = max(idm1, idp1)
    oe = -ism1  # ue row of frequency index 0
    osa = isp1  # sa row of centre index 0
    ncentre = nfreq - ism1
    twopi = 2.0 * math.pi
    with_diagonal = mode == 2
    # --- unfolded spectrum E(f, theta): zero below, tail above, wrapped or zero outside
    for i in range(nfreq):
        row = ue[i + oe]
        for j in range(ndir):
            row[j + dd] = twopi * e[i, j]
        if full_circle:
            for j in range(dd):
                row[j] = row[ndir + j]
                row[ndir + dd + j] = row[dd + j]
    for i in range(nfreq, nfreq - ism1 + isp1):
        prev = ue[i - 1 + oe]
        row = ue[i + oe]
        for j in range(ndir + 2 * dd):
            row[j] = prev[j] * fachfr
    a1 = w[0]
    a2 = w[1]
    a3 = w[2]
    a4 = w[3]
    a5 = w[4]
    a6 = w[5]
    a7 = w[6]
    a8 = w[7]
    # --- interactions per central bin
    for c in range(ncentre):
        u0 = ue[c + oe]
        up1 = ue[c + isp1 + oe]
        up = ue[c + isp + oe]
        um1 = ue[c + ism1 + oe]
        um = ue[c + ism + oe]
        fac = cons * af11[c]
        s1 = sa1[c + osa]
        s2 = sa2[c + osa]
        for j in range(ndir):
            jj = j + dd
            e00 = u0[jj]
            if e00 <= 0.0:
                s1[jj] = 0.0
                s2[jj] = 0.0
                if with_diagonal:
                    for q in range(6):
                        da[q, c + osa, jj] = 0.0
                continue
            ep1 = a1 * up1[jj + idp1] + a2 * up1[jj + idp] + a3 * up[jj + idp1] + a4 * up[jj + idp]
            em1 = a5 * um1[jj - idm1] + a6 * um1[jj - idm] + a7 * um[jj - idm1] + a8 * um[jj - idm]
            ep2 = a1 * up1[jj - idp1] + a2 * up1[jj - idp] + a3 * up[jj - idp1] + a4 * up[jj - idp]
            em2 = a5 * um1[jj + idm1] + a6 * um1[jj + idm] + a7 * um[jj + idm1] + a8 * um[jj + idm]
            factor = fac * e00
            sa1a = e00 * (ep1 * dal1 + em1 * dal2)
            sa1b = sa1a - ep1 * em1 * dal3
            sa2a = e00 * (ep2 * dal1 + em2 * dal2)
            sa2b = sa2a - ep2 * em2 * dal3
            s1[jj] = factor * sa1b
            s2[jj] = factor * sa2b
            if with_diagonal:
                da[0, c + osa, jj] = fac * (sa1a + sa1b)
                da[1, c + osa, jj] = factor * (dal1 * e00 - dal3 * em1)
                da[2, c + osa, jj] = factor * (dal2 * e00 - dal3 * ep1)
                da[3, c + osa, jj] = fac * (sa2a + sa2b)
                da[4, c + osa, jj] = factor * (dal1 * e00 - dal3 * em2)
                da[5, c + osa, jj] = factor * (dal2 * e00 - dal3 * ep2)
        if full_circle:
            for j in range(dd):
                s1[j] = s1[ndir + j]
                s1[ndir + dd + j] = s1[dd + j]
                s2[j] = s2[ndir + j]
                s2[ndir + dd + j] = s2[dd + j]
                if with_diagonal:
                    for q in range(6):
                        da[q, c + osa, j] = da[q, c + osa, ndir + j]
                        da[q, c + osa, ndir + dd + j] = da[q, c + osa, dd + j]
    # --- gather the source on the grid bins, E(f) -> E(sigma): divide by 2 pi
    scale = 1.0 / twopi
    for i in range(nfreq):
        r0a = sa1[i + osa]
        r0b = sa2[i + osa]
        rp1a = sa1[i - isp1 + osa]
        rp1b = sa2[i - isp1 + osa]
        rpa = sa1[i - isp + osa]
        rpb = sa2[i - isp + osa]
        rm1a = sa1[i - ism1 + osa]
        rm1b = sa2[i - ism1 + osa]
        rma = sa1[i - ism + osa]
        rmb = sa2[i - ism + osa]
        for j in range(ndir):
            jj = j + dd
            s = (
                -2.0 * (r0a[jj] + r0b[jj])
                + a1 * (rp1a[jj - idp1] + rp1b[jj + idp1])
                + a2 * (rp1a[jj - idp] + rp1b[jj + idp])
                + a3 * (rpa[jj - idp1] + rpb[jj + idp1])
                + a4 * (rpa[jj - idp] + rpb[jj + idp])
                + a5 * (rm1a[jj + idm1] + rm1b[jj - idm1])
                + a6 * (rm1a[jj + idm] + rm1b[jj - idm])
                + a7 * (rma[jj + idm1] + rmb[jj - idm1])
                + a8 * (rma[jj + idm] + rmb[jj - idm])
            )
            out_s[i, j] += s * scale
            if mode == 1 and s < 0.0:
                out_d[i, j] += s * scale / max(e[i, j], 1.0e-18)
        if with_diagonal:
            ip1 = i - isp1 + osa
            ip = i - isp + osa
            im1 = i - ism1 + osa
            im = i - ism + osa
            i0 = i + osa
            for j in range(ndir):
                jj = j + dd
                d = (
                    -2.0 * (da[0, i0, jj] + da[3, i0, jj])
                    + a1 * a1 * (da[1, ip1, jj - idp1] + da[4, ip1, jj + idp1])
                    + a2 * a2 * (da[1, ip1, jj - idp] + da[4, ip1, jj + idp])
                    + a3 * a3 * (da[1, ip, jj - idp1] + da[4, ip, jj + idp1])
                    + a4 * a4 * (da[1, ip, jj - idp] + da[4, ip, jj + idp])
                    + a5 * a5 * (da[2, im1, jj + idm1] + da[5, im1, jj - idm1])
                    + a6 * a6 * (da[2, im1, jj + idm] + da[5, im1, jj - idm])
                    + a7 * a7 * (da[2, im, jj + idm1] + da[5, im, jj - idm1])
                    + a8 * a8 * (da[2, im, jj + idm] + da[5, im, jj - idm])
                )
                out_d[i, j] += d


@numba.njit(parallel=True, cache=True)
def _dia_kernel(energy, state, geo, constants, mode, nchunk, source, diagonal):
    """``state`` a SourceState (read only), ``constants`` (lambda, Cnl4, Csh1..3, kp factor,
    kpd_min, Ursell limit (0: none), tail power)."""
    lambda_, cnl4, csh1, csh2, csh3, kp_factor, kpd_min, ursell_limit, tail_power = constants
    sigma, dsigma, dtheta, k, depth, g = state.sigma, state.dsigma, state.dtheta, state.k, state.depth, state.g
    offsets = geo.offsets
    nnode, nfreq, ndir = energy.shape
    isp1 = offsets[1]
    ism1 = offsets[3]
    dd = max(offsets[5], offsets[7])
    fachfr = math.exp(-tail_power * dsigma[nfreq - 1] / sigma[nfreq - 1])
    dal1 = 1.0 / (1.0 + lambda_) ** 4
    dal2 = 1.0 / (1.0 - lambda_) ** 4
    dal3 = 2.0 * dal1 * dal2
    chunk = (nnode + nchunk - 1) // nchunk
    for ic in numba.prange(nchunk):
        start = ic * chunk
        stop = min(nnode, start + chunk)
        if start >= stop:
            continue
        # per-chunk scratch (zeroed once; the node routine rewrites what it reads)
        ue = np.zeros((nfreq - 2 * ism1 + isp1, ndir + 2 * dd))
        sa1 = np.zeros((nfreq + isp1 - ism1, ndir + 2 * dd))
        sa2 = np.zeros((nfreq + isp1 - ism1, ndir + 2 * dd))
        if mode == 2:
            da = np.zeros((6, nfreq + isp1 - ism1, ndir + 2 * dd))
        else:
            da = np.zeros((6, 1, 1))
        for n in range(start, stop):
            m0, m1, m_1, e_rk = node_moments(energy[n], sigma, dsigma, dtheta, k[n], tail_power)
            if m0 <= 0.0 or e_rk <= 0.0:
                continue
            d = depth[n]
            if ursell_limit > 0.0 and m1 > 0.0:
                sigma01 = m1 / m0
                ursell = g * 4.0 * math.sqrt(m0) / (2.0 * math.sqrt(2.0) * sigma01 * sigma01 * d * d)
                if ursell > ursell_limit:
                    continue
            kmean = (m0 / e_rk) ** 2
            x = max(kp_factor * d * kmean, kpd_min)
            x2 = max(-1.0e15, csh3 * x)
            cons = cnl4 / g**4 * (1.0 + csh1 / x * (1.0 - csh2 * x) * math.exp(x2))
            _dia_node(energy[n], source[n], diagonal[n], ue, sa1, sa2, da, geo, cons, (fachfr, dal1, dal2, dal3), mode)


@dataclass(frozen=True)
class DIA(SourceTermBase):
    """Discrete Interaction Approximation of the quadruplets (SWAN ``QUADRUPL``).

    Parameters
    ----------
    lambda_ : float
        Shape parameter lambda of the quadruplet (-), default 0.25 (Hasselmann et al. 1985).
        Config key ``lambda``.
    cnl4 : float
        Proportionality constant C_nl4 (-), default 3e7 (SWAN 41.51). Key ``cnl4``.
    csh1, csh2, csh3 : float
        Shallow-water scaling coefficients (-), defaults 5.5, 0.833, -1.25 (SWAN PQUAD(3..5)).
    kp_factor : float
        k_p = kp_factor * k~ in the scaling, default 0.75 (SWAN).
    kpd_min : float
        Lower limit of k_p d in the scaling, default 0.5 (SWAN).
    ursell_limit : float or None
        Switch the DIA off at nodes with a larger Ursell number; default 10 (the project default and
        SWAN's ``LIMITER`` default); None disables the test (what SWAN's GEN3 KOMEN runs
        without triads do).
    tail_power : float
        Power p of the diagnostic tail used above the grid and in the integrals, default 4.
    implicit : {"patankar", "jacobian", "explicit"}
        What goes into the diagonal (see the module docstring); default "patankar" (SWAN's
        default iquad = 2).
    wrap_sector : bool
        On a directional sector, wrap the direction index as SWAN does (default True);
        False: no energy outside the sector.

    Raises
    ------
    ConfigError
        For lambda outside (0, 0.5), negative ``cnl4``, non-positive ``kp_factor`` or
        ``kpd_min``, a non-positive ``ursell_limit`` or ``tail_power <= 2``.
    """

    lambda_: float = 0.25
    cnl4: float = 3.0e7
    csh1: float = 5.5
    csh2: float = 0.833
    csh3: float = -1.25
    kp_factor: float = 0.75
    kpd_min: float = 0.5
    ursell_limit: float | None = 10.0
    tail_power: float = TAIL_POWER
    implicit: str = "patankar"
    wrap_sector: bool = True

    def __post_init__(self):
        self._require("lambda_", 0.0 < self.lambda_ < 0.5, "a quadruplet parameter lambda in (0, 0.5)")
        self._require("cnl4", self.cnl4 >= 0.0, "a proportionality constant >= 0")
        self._require("kp_factor", self.kp_factor > 0.0, "a positive factor")
        self._require("kpd_min", self.kpd_min > 0.0, "a positive lower limit of k_p d")
        self._require(
            "ursell_limit", self.ursell_limit is None or self.ursell_limit > 0.0, "None or a positive Ursell number"
        )
        self._require("tail_power", self.tail_power > 2.0, "a tail power > 2")
        self._require("implicit", self.implicit in _MODES, f"one of {sorted(_MODES)}")

    def geometry(self, state: SourceState) -> DiaGeometry:
        """The (cached) interpolation geometry of ``state``'s spectral grid."""
        return dia_geometry(state.sigma, float(state.dtheta), state.theta.size, self.lambda_)

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add the quadruplet source (and diagonal) into ``source`` and ``diagonal`` in place."""
        check_arrays(energy, state, source, diagonal)
        geo = self.geometry(state)
        nchunk = max(1, min(energy.shape[0], 4 * numba.get_num_threads()))
        constants = (float(self.lambda_), float(self.cnl4), float(self.csh1), float(self.csh2), float(self.csh3),
                     float(self.kp_factor), float(self.kpd_min),
                     0.0 if self.ursell_limit is None else float(self.ursell_limit), float(self.tail_power))
        geo = geo._replace(full_circle=bool(geo.full_circle or self.wrap_sector))
        _dia_kernel(energy, numba_state(state), geo, constants, _MODES[self.implicit], nchunk, source, diagonal)
