"""Propagation of the wave spectrum in geographic and spectral space (numba kernels).

Scheme
------
Implicit, first-order upwind in space and time (SWAN's BSBT, Rogers et al. 2002), written
in finite-volume form on the dual cells of :class:`hindcast.grid.Grid`::

    for each bin  A (E_P - E_P^n)/dt + sum_faces F_f + (theta fluxes) = A (S - D- E^n) + A D- E_P,
    F_f = (L n_f . e_theta) (cg E)_upwind,    D- = min(D, 0),

solved by four Gauss-Seidel sweeps (i up/down x j up/down, Booij et al. 1999 sec. 3). By
default (:func:`sweep_coupled`, SWAN's scheme) refraction is solved inside each sweep: at a
node, the bins of the sweep (an arc of directions) are solved together with the first-order
upwind theta fluxes between them (a tridiagonal system), so the steady state is the exact
solution of the discrete steady equation and the action limiter sees the whole change of a
step. As an option (:func:`step_theta` then :func:`sweep_geographic`) refraction is a
fractional step before the sweeps: implicit upwind per node (explicit where its Courant
number is at most 1/2), exactly conservative every step, with an O(dt) bias of the steady
state. (:func:`step_sigma`, the frequency shift of currents and changing depths, is such a
step too; the time stepper does not call it: the hindcast has no currents.)

A bin of a node is solved in the one sweep whose ordering visits its upwind neighbours
first (the sign of ``n . e_theta`` on the node's i and j faces), so on a grid whose face
normals vary smoothly each sweep is an exact, direct solve of the implicit upwind system:
fluxes are shared by the two cells of a face and total action changes only by the flux
through open boundaries, to round-off (tested to 1e-6 relative with closed boundaries).
Where a warped grid or periodic wrap makes the ordering inconsistent, the neighbour's
previous value is used (Gauss-Seidel); so are theta neighbours that belong to another sweep.

Order and stability: first order in x, y, theta, sigma and t. The scheme is unconditionally
stable and monotone (its matrix is an M-matrix: positive diagonal, non-positive
off-diagonals, diagonally dominant), so no CFL condition limits the time step and no
sub-steps are needed; the global step ``dt`` (SWAN's default 10 min for hindcasts, the
reference tables use 30 min) is chosen for accuracy: numerical diffusion grows with the
Courant numbers ``cg dt / dx``; ``Model(max_cfl=...)`` can refuse steps beyond a limit. The
source terms are evaluated once per step at ``E^n`` and their negative diagonal ``D-`` is
treated implicitly in the same sweep, so the steady state is the exact fixed point
``div(cg E) = S(E)``, as in SWAN (independent of ``dt``).

Boundaries: land nodes hold zero and absorb what reaches them; at a node on an open
(non-periodic) grid edge, bins entering the domain through the edge face are held at the
boundary spectrum (zero = free boundary, SWAN's convention: the boundary spectrum lives on
the boundary nodes); other bins leave freely. Sector edges in theta absorb outgoing energy;
the lowest and highest frequencies let action leave through the sigma ends.
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import prange

__all__ = ["Propagator", "SweepGeometry", "SweepSystem", "Turning", "sweep_geographic", "sweep_coupled",
           "turning_faces", "step_theta", "step_sigma"]

EDGE = -1  # no neighbour: open grid edge
SKIP_TURN = 1e-6  # refraction skipped where c_theta dt / dtheta is below this (deep water)
SELF = -2  # periodic one-node-wide direction: the face pair cancels


class SweepGeometry(NamedTuple):
    """The grid arrays the sweeps read (never write; numba loses writes through a NamedTuple's
    arrays inside ``prange``, numba issues #7135, #10338). Built per step by
    :meth:`Propagator.sweep_geometry`, so it always holds the propagator's current arrays.

    Attributes
    ----------
    area : float64[nnode]
        Cell areas (m^2), 0 on land.
    proj : float64[nnode, 4, ndir]
        ``L n_f . e_theta`` for the faces east, north, west, south (m), outward.
    nbr : int64[nnode, 4]
        Neighbour across each face, ``EDGE`` or ``SELF``.
    sweep : int8[nnode, ndir]
        Sweep (0..3) in which each bin is solved.
    held : int64[nnode, ndir]
        -1: solve; otherwise the row of ``held_value`` holding the bin fixed.
    held_value : float64[nheld, nfreq, ndir]
        Boundary spectra.
    order_i, order_j : int64[2, n]
        Ascending and descending index orders.
    nx, ny : int
        Grid size (nodes).
    """

    area: np.ndarray
    proj: np.ndarray
    nbr: np.ndarray
    sweep: np.ndarray
    held: np.ndarray
    held_value: np.ndarray
    order_i: np.ndarray
    order_j: np.ndarray
    nx: int
    ny: int


class SweepSystem(NamedTuple):
    """The step's implicit system, read by the sweeps: ``rhs`` and ``lhs`` from
    :func:`prepare_rhs` (float64[nnode, nfreq, ndir]) and the group celerity ``cg``
    (float64[nnode, nfreq], m/s, 0 on land)."""

    rhs: np.ndarray
    lhs: np.ndarray
    cg: np.ndarray


class Turning(NamedTuple):
    """Refraction inside the sweeps: ``rate`` = (dsigma/dd) / k [nnode, nfreq], ``faces`` and
    ``largest`` from :func:`turning_faces`, ``inv_dt`` (1/s), ``dtheta`` (rad) and whether the
    directions close the circle."""

    rate: np.ndarray
    faces: np.ndarray
    largest: np.ndarray
    inv_dt: float
    dtheta: float
    circle: bool


@numba.njit(cache=True, parallel=True)
def prepare_rhs(energy_old, source, diagonal, area, inv_dt):
    """Overwrite ``source`` with the right-hand side ``A (E^n/dt + S - D- E^n)`` and
    ``diagonal`` with the local diagonal ``A (1/dt - D-)`` of the implicit equation, in one
    pass (the sweeps then read two arrays instead of three)."""
    nnode, nf, nd = source.shape
    for p in prange(nnode):
        a = area[p]
        for f in range(nf):
            for d in range(nd):
                dm = diagonal[p, f, d]
                if dm > 0.0:
                    dm = 0.0
                eo = energy_old[p, f, d]
                source[p, f, d] = a * (inv_dt * eo + source[p, f, d] - dm * eo)
                diagonal[p, f, d] = a * (inv_dt - dm)


@numba.njit(cache=True, parallel=True)
def sweep_geographic(energy, system, geometry, nchunk):
    """Four-sweep implicit upwind solve of the x-y propagation with sources (in place).

    Parameters
    ----------
    energy : float64[nnode, nfreq, ndir]
        Output (and held bins' values): E at the new time level.
    system : SweepSystem
        ``rhs = A (E^n/dt + S - D- E^n)`` and ``lhs = A (1/dt - D-)`` from :func:`prepare_rhs`,
        with S (m^2/rad) and D = dS/dE (1/s) of the sources at the old level (zeros: none),
        and ``cg``.
    geometry : SweepGeometry
        Areas, face projections, neighbours, sweeps, held bins and sweep orders.
    nchunk : int
        Number of frequency chunks shared out to threads (the thread count).

    Notes
    -----
    Frequencies are independent here, so the threads share them out in contiguous chunks;
    each thread walks the nodes in sweep order once per sweep and does all its
    frequencies at a node together, so the face projections are read once per node.
    """
    nnode, nf, nd = energy.shape
    nchunk = min(nf, max(1, nchunk))
    for s in range(4):
        for chunk in prange(nchunk):
            f0 = (chunk * nf) // nchunk
            f1 = ((chunk + 1) * nf) // nchunk
            _sweep_chunk(energy, system, geometry, s, f0, f1)


@numba.njit(cache=True)
def _sweep_chunk(energy, system, geometry, s, f0, f1):
    cg = system.cg
    area, sweep, order_i, order_j = geometry.area, geometry.sweep, geometry.order_i, geometry.order_j
    nx, ny = geometry.nx, geometry.ny
    nd = energy.shape[2]
    si = s % 2
    sj = s // 2
    dirs = np.empty(nd, dtype=np.int64)
    for jj in range(ny):
        j = order_j[sj, jj]
        for ii in range(nx):
            i = order_i[si, ii]
            p = j * nx + i
            a = area[p]
            if a <= 0.0:
                continue
            n = 0
            for d in range(nd):
                if sweep[p, d] == s:
                    dirs[n] = d
                    n += 1
            if n == 0:
                continue
            for f in range(f0, f1):
                cgp = cg[p, f]
                if cgp > 0.0:
                    _upwind_bins(energy, system, geometry, p, f, cgp, dirs, n)


def turning_faces(theta_face, ddx, ddy, cur):
    """Per-node factors of the turning rate on the theta faces, and their largest magnitudes.

    ``c_theta(p, f, q) = rate[p, f] * faces[p, 0, q] + faces[p, 1, q]`` with
    ``faces[p, 0, q] = sin t_q dd/dx - cos t_q dd/dy`` (depth refraction) and
    ``faces[p, 1, q] = sin t_q cos t_q dUx/dx - cos^2 t_q dUx/dy + sin^2 t_q dUy/dx
    - sin t_q cos t_q dUy/dy`` (current refraction), for :func:`step_theta` and
    :func:`sweep_coupled` (SWAN technical documentation eq. 2.17, Cartesian form).

    Returns
    -------
    faces : float64[nnode, 2, ndir + 1]
    largest : float64[nnode, 2]
        ``max_q |faces[p, 0, q]|`` and ``max_q |faces[p, 1, q]|``: with ``rate[p, f]`` they
        bound the turning of a node and frequency, to skip the refraction where it is nil.
    """
    sn = np.sin(theta_face)[None, :]
    cs = np.cos(theta_face)[None, :]
    ddx = np.asarray(ddx, float)[:, None]
    ddy = np.asarray(ddy, float)[:, None]
    cur = np.asarray(cur, float)
    faces = np.empty((ddx.shape[0], 2, theta_face.size))
    faces[:, 0] = sn * ddx - cs * ddy
    faces[:, 1] = (sn * cs * cur[:, 0:1] - cs * cs * cur[:, 1:2] + sn * sn * cur[:, 2:3]
                   - sn * cs * cur[:, 3:4])
    return np.ascontiguousarray(faces), np.ascontiguousarray(np.abs(faces).max(axis=2))


@numba.njit(cache=True, parallel=True)
def sweep_coupled(energy, system, geometry, turning, nchunk):
    """Four-sweep solve with refraction implicit inside each sweep (SWAN's scheme).

    As :func:`sweep_geographic` (same ``system`` from :func:`prepare_rhs`, same
    frequency chunks per thread), but at each node the bins of the sweep (an arc of
    directions) are solved together with the theta fluxes between them (first-order upwind,
    tridiagonal, cyclic on a full circle whose bins all fall in one sweep); theta fluxes to
    bins of other sweeps use their latest values (Gauss-Seidel). At a fixed point the theta
    fluxes agree on both sides, so the steady state is the exact solution of the discrete
    steady equation, refraction included, and in time stepping the action limiter sees the
    whole change of the step, refraction included, as in SWAN (Booij et al. 1999, sec. 3;
    SWAN technical documentation sec. 3.5). ``turning`` (:class:`Turning`) holds the turning
    rates and the step. A node and frequency
    turning by less than ``SKIP_TURN`` of a bin per step takes the plain upwind update.
    """
    nnode, nf, nd = energy.shape
    nchunk = min(nf, max(1, nchunk))
    for s in range(4):
        for chunk in prange(nchunk):
            f0 = (chunk * nf) // nchunk
            f1 = ((chunk + 1) * nf) // nchunk
            _coupled_chunk(energy, system, geometry, turning, s, f0, f1)


@numba.njit(cache=True, inline="always")
def _upwind_terms(energy, cg, proj, nbr, p, f, d, cgp):
    """(inflow, outflow coefficient) of bin (p, f, d) across its four faces: the upwind
    balance is ``rhs + inflow = (lhs + outflow) E``."""
    inflow = 0.0
    outflow = 0.0
    for face in range(4):
        nb = nbr[p, face]
        if nb == SELF:
            continue
        q = proj[p, face, d]
        if q > 0.0:
            outflow += q * cgp
        elif nb >= 0:
            inflow -= q * cg[nb, f] * energy[nb, f, d]
    return inflow, outflow


@numba.njit(cache=True, inline="always")
def _upwind_bins(energy, system, geometry, p, f, cgp, dirs, n):
    """The plain implicit upwind update of bins ``dirs[:n]`` of node p, frequency f (held
    bins take their boundary value)."""
    rhs, lhs, cg = system.rhs, system.lhs, system.cg
    proj, nbr, held, held_value = geometry.proj, geometry.nbr, geometry.held, geometry.held_value
    for m in range(n):
        d = dirs[m]
        h = held[p, d]
        if h >= 0:
            energy[p, f, d] = held_value[h, f, d]
            continue
        inflow, outflow = _upwind_terms(energy, cg, proj, nbr, p, f, d, cgp)
        den = lhs[p, f, d] + outflow
        energy[p, f, d] = (rhs[p, f, d] + inflow) / den if den > 0.0 else 0.0


@numba.njit(cache=True)
def _coupled_chunk(energy, system, geometry, turning, s, f0, f1):
    """Sweep ``s`` of :func:`sweep_coupled` over the frequencies ``f0 <= f < f1``."""
    cg = system.cg
    area, sweep, order_i, order_j = geometry.area, geometry.sweep, geometry.order_i, geometry.order_j
    nx, ny = geometry.nx, geometry.ny
    rate, faces, largest = turning.rate, turning.faces, turning.largest
    inv_dt, dtheta, circle = turning.inv_dt, turning.dtheta, turning.circle
    nd = energy.shape[2]
    si = s % 2
    sj = s // 2
    work = np.empty((8, nd))  # the Thomas and cyclic solvers' rows: a, b, c, r, x, gam, u, z
    cth = np.empty(nd + 1)
    idx = np.empty(nd, dtype=np.int64)
    ends = np.empty(nd, dtype=np.int64)
    skip = SKIP_TURN * dtheta * inv_dt
    for jj in range(ny):
        j = order_j[sj, jj]
        for ii in range(nx):
            i = order_i[si, ii]
            p = j * nx + i
            ar = area[p]
            if ar <= 0.0:
                continue
            # the bins of this sweep in scan order, cut into arcs (contiguous in theta),
            # scanning from a bin whose predecessor is not in the sweep
            start = -1
            count = 0
            for d in range(nd):
                if sweep[p, d] == s:
                    count += 1
                    dm1 = d - 1 if d > 0 else nd - 1
                    if start < 0 and (sweep[p, dm1] != s or (not circle and d == 0)):
                        start = d
            if count == 0:
                continue
            if start < 0:
                start = 0
            full = count == nd and circle
            n = 0
            narc = 0
            for m in range(nd):
                d = (start + m) % nd if circle else m
                if sweep[p, d] == s:
                    idx[n] = d
                    n += 1
                elif n > 0 and (narc == 0 or ends[narc - 1] < n):
                    ends[narc] = n
                    narc += 1
            if narc == 0 or ends[narc - 1] < n:
                ends[narc] = n
                narc += 1
            w = ar / dtheta
            g0 = largest[p, 0]
            g1 = largest[p, 1]
            for f in range(f0, f1):
                cgp = cg[p, f]
                if cgp <= 0.0:
                    continue
                rt = rate[p, f]
                if rt * g0 + g1 < skip:
                    _upwind_bins(energy, system, geometry, p, f, cgp, idx, n)
                    continue
                if full:
                    for q in range(nd + 1):
                        cth[q] = w * (rt * faces[p, 0, q] + faces[p, 1, q])
                    _solve_circle(energy, system, geometry, p, f, cgp, cth, idx, work)
                    continue
                _solve_arcs(energy, system, geometry, turning, p, f, cgp, idx, ends, narc, work[2], work[4])


@numba.njit(cache=True, inline="always")
def _solve_arcs(energy, system, geometry, turning, p, f, cgp, idx, ends, narc, c, x):
    """The arcs ``idx[ends[k-1]:ends[k]]`` of node p, frequency f, each by the Thomas algorithm,
    eliminating as the rows are made: row m is ``-cp_lo E_{m-1} + b E_m + cm_hi E_{m+1} = r``
    with the theta neighbours outside the arc (other sweeps) at their latest values on the
    right-hand side. The face turning rates times A / dtheta are ``w_rate faces[p, 0] +
    w faces[p, 1]`` (``w = A / dtheta``, ``w_rate = w rate[p, f]``), made for the faces of the
    arc only."""
    rhs, lhs, cg = system.rhs, system.lhs, system.cg
    proj, nbr, held, held_value = geometry.proj, geometry.nbr, geometry.held, geometry.held_value
    faces, circle = turning.faces, turning.circle
    w = geometry.area[p] / turning.dtheta
    w_rate = w * turning.rate[p, f]
    nd = energy.shape[2]
    lo = 0
    for k in range(narc):
        hi = ends[k]
        xprev = 0.0
        cprev = 0.0
        for m in range(lo, hi):
            d = idx[m]
            h = held[p, d]
            if h >= 0:
                # a held boundary bin: the row is E = held value
                xprev = held_value[h, f, d]
                x[m] = xprev
                cprev = 0.0
                c[m] = 0.0
                continue
            inflow, outflow = _upwind_terms(energy, cg, proj, nbr, p, f, d, cgp)
            num = rhs[p, f, d] + inflow
            clo = w_rate * faces[p, 0, d] + w * faces[p, 1, d]
            chi = w_rate * faces[p, 0, d + 1] + w * faces[p, 1, d + 1]
            if not circle:
                if d == 0:
                    clo = min(clo, 0.0)  # nothing enters through the sector edges
                if d == nd - 1:
                    chi = max(chi, 0.0)
            bm = lhs[p, f, d] + outflow + (chi if chi > 0.0 else 0.0) - (clo if clo < 0.0 else 0.0)
            cm_hi = chi if chi < 0.0 else 0.0
            am = -clo if clo > 0.0 else 0.0
            if m == lo and am != 0.0:
                dlo = d - 1
                if circle:
                    dlo = dlo % nd
                if dlo >= 0:
                    num -= am * energy[p, f, dlo]
                am = 0.0
            cm = cm_hi
            if m == hi - 1 and cm_hi != 0.0:
                dhi = d + 1
                if circle:
                    dhi = dhi % nd
                if dhi < nd:
                    num -= cm_hi * energy[p, f, dhi]
                cm = 0.0
            inv = 1.0 / (bm - am * cprev)
            xprev = (num - am * xprev) * inv
            x[m] = xprev
            cprev = cm * inv
            c[m] = cprev
        for m in range(hi - 2, lo - 1, -1):
            x[m] -= c[m] * x[m + 1]
        for m in range(lo, hi):
            v = x[m]
            energy[p, f, idx[m]] = v if v > 0.0 else 0.0
        lo = hi


@numba.njit(cache=True)
def _solve_circle(energy, system, geometry, p, f, cgp, cth, idx, work):
    """Cyclic tridiagonal solve of a node's whole circle of bins, all in one sweep (a
    one-node-wide grid or a uniform sea; ``cth`` already carries the factor A / dtheta;
    ``work`` float64[8, ndir] scratch)."""
    rhs, lhs, cg = system.rhs, system.lhs, system.cg
    proj, nbr, held, held_value = geometry.proj, geometry.nbr, geometry.held, geometry.held_value
    a, b, c, r, x, gam, u, z = work[0], work[1], work[2], work[3], work[4], work[5], work[6], work[7]
    nd = energy.shape[2]
    for m in range(nd):
        d = idx[m]
        h = held[p, d]
        if h >= 0:
            a[m] = 0.0
            b[m] = 1.0
            c[m] = 0.0
            r[m] = held_value[h, f, d]
            continue
        inflow, outflow = _upwind_terms(energy, cg, proj, nbr, p, f, d, cgp)
        chi = cth[d + 1]
        clo = cth[d]
        b[m] = lhs[p, f, d] + outflow + (chi if chi > 0.0 else 0.0) - (clo if clo < 0.0 else 0.0)
        c[m] = chi if chi < 0.0 else 0.0
        a[m] = -clo if clo > 0.0 else 0.0
        r[m] = rhs[p, f, d] + inflow
    _cyclic_solve(a, b, c, r, x, gam, u, z)
    for m in range(nd):
        v = x[m]
        energy[p, f, idx[m]] = v if v > 0.0 else 0.0


@numba.njit(cache=True)
def _cyclic_solve(a, b, c, r, x, gam, u, z):
    """Solve the cyclic tridiagonal system a_j x_{j-1} + b_j x_j + c_j x_{j+1} = r_j
    (indices mod n) by the Sherman-Morrison correction of the Thomas algorithm
    (Press et al. 2007, sec. 2.7.2). ``gam``, ``u``, ``z`` are scratch of length n."""
    n = b.size
    alpha = c[n - 1]
    beta = a[0]
    gamma = -b[0]
    bb0 = b[0] - gamma
    bbn = b[n - 1] - alpha * beta / gamma
    # Thomas for the modified matrix, right-hand side r -> x and (gamma,0..,alpha) -> z
    for pass_ in range(2):
        if pass_ == 0:
            for j in range(n):
                u[j] = r[j]
        else:
            for j in range(n):
                u[j] = 0.0
            u[0] = gamma
            u[n - 1] = alpha
        bet = bb0
        out = x if pass_ == 0 else z
        out[0] = u[0] / bet
        for j in range(1, n):
            gam[j] = c[j - 1] / bet
            bj = bbn if j == n - 1 else b[j]
            bet = bj - a[j] * gam[j]
            out[j] = (u[j] - a[j] * out[j - 1]) / bet
        for j in range(n - 2, -1, -1):
            out[j] -= gam[j + 1] * out[j + 1]
    fact = (x[0] + beta * x[n - 1] / gamma) / (1.0 + z[0] + beta * z[n - 1] / gamma)
    for j in range(n):
        x[j] -= fact * z[j]


@numba.njit(cache=True)
def _tridiag_solve(a, b, c, r, x, gam):
    n = b.size
    bet = b[0]
    x[0] = r[0] / bet
    for j in range(1, n):
        gam[j] = c[j - 1] / bet
        bet = b[j] - a[j] * gam[j]
        x[j] = (r[j] - a[j] * x[j - 1]) / bet
    for j in range(n - 2, -1, -1):
        x[j] -= gam[j + 1] * x[j + 1]


@numba.njit(cache=True, parallel=True)
def step_theta(energy, rate, faces, largest, inv_dt, dtheta, circle, active):
    """Implicit upwind refraction step in theta, in place (flux form, first order).

    ``dtheta (E_j - E_j^n)/dt + F_{j+1/2} - F_{j-1/2} = 0`` with
    ``F = c+ E_j + c- E_{j+1}`` and the face turning rate
    ``c_theta(theta_f) = rate (sin t_f dd/dx - cos t_f dd/dy) + current terms``.

    Parameters
    ----------
    energy : float64[nnode, nfreq, ndir]
    rate : float64[nnode, nfreq]
        ``(dsigma/dd) / k`` (m/s... rad m/s per m depth gradient).
    faces, largest : float64[nnode, 2, ndir + 1], float64[nnode, 2]
        The depth and current factors of the face turning rates and their largest
        magnitudes, from :func:`turning_faces` (face j is between bins j-1 and j).
    inv_dt : float
    dtheta : float
    circle : bool
        Full circle (cyclic) or sector (absorbing edges).
    active : bool[nnode]
        Nodes where refraction is non-zero.

    Where the largest Courant number ``|c_theta| dt / dtheta`` of a node and frequency is at
    most 1/2 the explicit upwind update is used instead (positive, conservative, equal to the
    implicit one to second order in the Courant number). Frequencies whose largest turning
    per step ``|c_theta| dt / dtheta`` is below
    ``SKIP_TURN = 1e-6`` (deep water, kd > ~7) are left unchanged: exact conservation holds,
    the direction error is below 1e-6 of a bin per step.
    """
    nnode, nf, nd = energy.shape
    for p in prange(nnode):
        if not active[p]:
            continue
        a = np.empty(nd)
        b = np.empty(nd)
        c = np.empty(nd)
        r = np.empty(nd)
        x = np.empty(nd)
        gam = np.empty(nd)
        u = np.empty(nd)
        z = np.empty(nd)
        cf = faces[p, 0]
        cu = faces[p, 1]
        cmax = largest[p, 0]
        umax = largest[p, 1]
        for f in range(nf):
            rt = rate[p, f]
            # skip bins turning by less than SKIP_TURN of a bin per step (deep water)
            if (rt * cmax + umax) < SKIP_TURN * dtheta * inv_dt:
                continue
            diag0 = dtheta * inv_dt
            if (rt * cmax + umax) <= 0.5 * diag0:
                # Courant number <= 1/2: the explicit upwind update is positive and
                # conservative and agrees with the implicit one to O(Courant^2); 4x cheaper
                for j in range(nd):
                    x[j] = energy[p, f, j]
                for j in range(nd + 1):
                    cface = rt * cf[j] + cu[j]
                    if j == 0:
                        lo = nd - 1 if circle else -1
                        hi = 0
                    elif j == nd:
                        if circle:
                            continue  # face nd is face 0
                        lo = nd - 1
                        hi = -1
                    else:
                        lo = j - 1
                        hi = j
                    if cface > 0.0:
                        if lo < 0:
                            continue  # nothing enters a sector from outside
                        flux = cface * x[lo] / diag0
                    else:
                        if hi < 0:
                            continue
                        flux = cface * x[hi] / diag0
                    if lo >= 0:
                        energy[p, f, lo] -= flux
                    if hi >= 0:
                        energy[p, f, hi] += flux
                continue
            for j in range(nd):
                clo = rt * cf[j] + cu[j]        # face j - 1/2
                chi = rt * cf[j + 1] + cu[j + 1]  # face j + 1/2
                cp_hi = chi if chi > 0.0 else 0.0
                cm_hi = chi if chi < 0.0 else 0.0
                cp_lo = clo if clo > 0.0 else 0.0
                cm_lo = clo if clo < 0.0 else 0.0
                b[j] = diag0 + cp_hi - cm_lo
                c[j] = cm_hi
                a[j] = -cp_lo
                r[j] = diag0 * energy[p, f, j]
            if circle:
                _cyclic_solve(a, b, c, r, x, gam, u, z)
            else:
                # sector: no inflow through the outer faces, outflow leaves
                a[0] = 0.0
                c[nd - 1] = 0.0
                _tridiag_solve(a, b, c, r, x, gam)
            for j in range(nd):
                energy[p, f, j] = x[j] if x[j] > 0.0 else 0.0


@numba.njit(cache=True, parallel=True)
def step_sigma(action, c_sigma_face, dsigma, inv_dt, active):
    """Implicit upwind frequency-shift step on action N, in place.

    ``dsigma_i (N_i - N_i^n)/dt + F_{i+1/2} - F_{i-1/2} = 0``, ``F = c+ N_i + c- N_{i+1}``;
    no inflow through the ends of the frequency range, outflow leaves.

    Parameters
    ----------
    action : float64[nnode, nfreq, ndir]
    c_sigma_face : float64[nnode, nfreq + 1, ndir]
        c_sigma (rad/s^2) at the frequency faces (face i between bins i-1 and i).
    dsigma : float64[nfreq]
        Bin widths (rad/s).
    active : bool[nnode]
    """
    nnode, nf, nd = action.shape
    for p in prange(nnode):
        if not active[p]:
            continue
        a = np.empty(nf)
        b = np.empty(nf)
        c = np.empty(nf)
        r = np.empty(nf)
        x = np.empty(nf)
        gam = np.empty(nf)
        for d in range(nd):
            for i in range(nf):
                clo = c_sigma_face[p, i, d]
                chi = c_sigma_face[p, i + 1, d]
                b[i] = dsigma[i] * inv_dt + (chi if chi > 0.0 else 0.0) - (clo if clo < 0.0 else 0.0)
                c[i] = chi if chi < 0.0 else 0.0
                a[i] = -clo if clo > 0.0 else 0.0
                r[i] = dsigma[i] * inv_dt * action[p, i, d]
            a[0] = 0.0
            c[nf - 1] = 0.0
            _tridiag_solve(a, b, c, r, x, gam)
            for i in range(nf):
                action[p, i, d] = x[i] if x[i] > 0.0 else 0.0


class Propagator:
    """Precomputed face projections, sweep orders and held bins for one grid and spectral grid.

    Parameters
    ----------
    grid : hindcast.grid.Grid
    spectral : hindcast.spectral.SpectralGrid
    boundary : dict or None
        ``{"west"|"east"|"south"|"north": float64[nfreq, ndir] or float64[nedge, nfreq, ndir]}``
        E (m^2/(rad/s)/rad) held in the entering bins of that edge's nodes, one spectrum for
        the edge or one per node along it (``nedge = ny`` west/east, position ``j``;
        ``nx`` south/north, position ``i``); a side not named is free (zero entering).

    Attributes
    ----------
    held : int64[nnode, ndir]
        Row of ``held_value`` that holds each entering boundary bin (0: zero, free), -1: solved.
    held_value : float64[nrow, nfreq, ndir]
    boundary_rows : dict side -> int or slice
        The row(s) of ``held_value`` of each named side, for spectra that change in time.
    """

    def __init__(self, grid, spectral, boundary=None):
        self.grid, self.spectral = grid, spectral
        ny, nx = grid.ny, grid.nx
        nnode, nd = grid.nnode, spectral.ndir
        theta = spectral.theta
        et = np.stack([np.cos(theta), np.sin(theta)])  # [2, ndir]
        jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
        nbr = np.full((nnode, 4), EDGE, dtype=np.int64)
        faces = np.zeros((nnode, 4, 2))
        east = grid.east.reshape(nnode, 2)
        north = grid.north.reshape(nnode, 2)
        faces[:, 0] = east
        faces[:, 1] = north
        # west face of (j, i>0) is minus the east face of (j, i-1)
        west = np.empty((ny, nx, 2))
        west[:, 1:] = -grid.east[:, :-1]
        west[:, 0] = -grid.east[:, -1] if grid.periodic_x else grid.west
        south = np.empty((ny, nx, 2))
        south[1:] = -grid.north[:-1]
        south[0] = -grid.north[-1] if grid.periodic_y else grid.south
        faces[:, 2] = west.reshape(nnode, 2)
        faces[:, 3] = south.reshape(nnode, 2)
        i, j = ii.ravel(), jj.ravel()
        for face, (di, dj, per, n_axis) in enumerate(
            [(1, 0, grid.periodic_x, nx), (0, 1, grid.periodic_y, ny),
             (-1, 0, grid.periodic_x, nx), (0, -1, grid.periodic_y, ny)]
        ):
            i2, j2 = i + di, j + dj
            if per:
                if n_axis == 1:
                    nbr[:, face] = SELF
                    continue
                i2, j2 = i2 % nx, j2 % ny
            inside = (i2 >= 0) & (i2 < nx) & (j2 >= 0) & (j2 < ny)
            nbr[inside, face] = (j2 * nx + i2)[inside]
        self.nbr = nbr
        self.proj = np.ascontiguousarray(np.einsum("pfc,cd->pfd", faces, et))
        # sweep: +i if the east face is outflow-ish (flow towards +i), etc. A bin parallel to
        # the i (or j) faces has a projection at round-off level there, whose sign would
        # follow the last bits of the node coordinates and put neighbouring nodes' bins in
        # different sweeps: the upwind neighbour then lags a step (Gauss-Seidel), and moving
        # the grid by 0.1 mm changed Hs by 3 cm. Below 1e-9 of the face length it counts as 0.
        length = np.linalg.norm(faces, axis=2)  # [nnode, 4]
        ui = self.proj[:, 0, :] - self.proj[:, 2, :]
        uj = self.proj[:, 1, :] - self.proj[:, 3, :]
        ui[np.abs(ui) <= 1e-9 * (length[:, 0] + length[:, 2])[:, None]] = 0.0
        uj[np.abs(uj) <= 1e-9 * (length[:, 1] + length[:, 3])[:, None]] = 0.0
        self.sweep = ((ui < 0).astype(np.int8) + 2 * (uj < 0).astype(np.int8)).astype(np.int8)
        # held bins: entering through an open edge face
        self.held = np.full((nnode, nd), -1, dtype=np.int64)
        sides = {"east": 0, "north": 1, "west": 2, "south": 3}
        boundary = {} if boundary is None else dict(boundary)
        for key in boundary:
            if key not in sides:
                raise ValueError(f"boundary: unknown side {key!r}; expected one of {sorted(sides)}")
        values = [np.zeros((1, spectral.nfreq, nd))]
        nrow = 1
        self.boundary_rows = {}
        along = {"east": jj.ravel(), "west": jj.ravel(), "north": ii.ravel(), "south": ii.ravel()}
        nedge = {"east": ny, "west": ny, "north": nx, "south": nx}
        for side, face in sides.items():
            edge = nbr[:, face] == EDGE
            # bins parallel to the edge (|n.e| at round-off level) do not enter
            entering = edge[:, None] & (self.proj[:, face, :] < -1e-9 * length[:, face, None])
            row = np.zeros(nnode, dtype=np.int64)
            if side in boundary:
                v = np.asarray(boundary[side], float)
                shapes = [(spectral.nfreq, nd), (nedge[side], spectral.nfreq, nd)]
                if v.shape not in shapes:
                    raise ValueError(f"boundary[{side!r}]: expected E of shape {shapes[0]} (whole edge) or "
                                     f"{shapes[1]} (one per edge node), got {v.shape}")
                if np.any(~np.isfinite(v)) or np.any(v < 0):
                    raise ValueError(f"boundary[{side!r}]: spectrum must be finite and >= 0")
                per_node = v.ndim == 3
                v = v.reshape((-1, spectral.nfreq, nd))
                values.append(v)
                # rows nrow .. nrow + len(v) - 1: one per edge node (position along the edge)
                row[:] = nrow + (along[side] if per_node else 0)
                self.boundary_rows[side] = slice(nrow, nrow + v.shape[0]) if per_node else nrow
                nrow += v.shape[0]
            # a bin entering through two edges (a corner) takes the named side, else zero
            upd = entering & ((self.held < 0) | (row[:, None] > 0))
            self.held[upd] = np.broadcast_to(row[:, None], upd.shape)[upd]
        self.held_value = np.ascontiguousarray(np.concatenate(values))
        self.order_i = np.stack([np.arange(nx), np.arange(nx)[::-1]]).astype(np.int64)
        self.order_j = np.stack([np.arange(ny), np.arange(ny)[::-1]]).astype(np.int64)
        self.area = np.where(grid.wet.ravel(), grid.area.ravel(), 0.0)
        dth = spectral.dtheta
        self.theta_face = np.concatenate([spectral.theta - 0.5 * dth, [spectral.theta[-1] + 0.5 * dth]])

    def sweep_geometry(self) -> SweepGeometry:
        """The arrays the sweeps read, as they stand now (the areas follow depth changes)."""
        return SweepGeometry(self.area, self.proj, self.nbr, self.sweep, self.held, self.held_value, self.order_i,
                             self.order_j, self.grid.nx, self.grid.ny)

    def courant_max(self, cg: np.ndarray, dt: float) -> float:
        """Largest geographic Courant number ``dt sum_out(L n.e cg) / A`` over wet bins."""
        out = np.clip(self.proj, 0.0, None).sum(axis=1).max(axis=1)  # [nnode]
        wet = self.area > 0
        if not np.any(wet):
            return 0.0
        return float(np.max(dt * out[wet] * cg[wet].max(axis=1) / self.area[wet]))
