"""delta-SPH weakly-compressible scheme: equation of state, correction matrix, rates.

Notation: ``x_ij = x_i - x_j``, ``r = |x_ij|``, ``V_j = m_j / rho_j`` (m^2 per metre width),
``grad_i W_ij = F(r) x_ij`` (see ``sph.kernels``), ``h`` smoothing length, ``c0`` numerical
sound speed, ``g = (0, -9.81)`` m/s^2.

Equation of state (Tait, Monaghan 1994 eq. 3.4; Batchelor 1967)
    p = B ((rho / rho0)^gamma - 1),   B = rho0 c0^2 / gamma,   gamma = 7 (``[physics] gamma``)
or linear, ``p = c0^2 (rho - rho0)`` (``[physics] eos = "linear"``).

Continuity with the delta-SPH diffusive term (Antuono et al. 2010 eq. 4; 2012 eq. 10)
    D rho_i / Dt = rho_i sum_j V_j (u_i - u_j) . grad_i W_ij
                 + delta h c0 sum_{j fluid} V_j psi_ij . grad_i W_ij
    psi_ij = 2 (rho_j - rho_i) (x_j - x_i) / r^2 - (<grad rho>^L_i + <grad rho>^L_j)
with the renormalised density gradient (Randles & Libersky 1996; Antuono et al. 2012 eq. 11)
    <grad rho>^L_i = L_i sum_j V_j (rho_j - rho_i) grad_i W_ij,
    L_i = M_i^-1,  M_i = sum_j V_j grad_i W_ij (x) (x_j - x_i),
applied where det M_i >= 0.1 (``RENORMALISATION_MIN_DET``; isolated spray particles keep
the plain gradient). ``delta = 0.1`` (``[physics] delta``). The diffusive term acts between
fluid particles only; fluid-wall pairs enter the divergence with the wall's own velocity.
``[physics] density_diffusion = "molteni_colagrossi"`` drops the gradient terms,
psi_ij = 2 (rho_j - rho_i) (x_j - x_i) / r^2 (Molteni & Colagrossi 2009; DualSPHysics'
``DensityDT`` 1): zero for a linear density field in the bulk, but not where the support is
cut by the free surface, so it diffuses a hydrostatic column's density there (Antuono et al.
2010); the default ``"antuono"`` vanishes pair by pair for any linear density field wherever
<grad rho>^L is exact (tests/sph/test_sph_scheme.py).

Momentum, symmetric pressure form with Monaghan (1992, eq. 4.1) artificial viscosity
    Du_i/Dt = - sum_j m_j (p_i + p_j) / (rho_i rho_j) G_i grad_i W_ij
              - sum_j m_j Pi_ij grad_i W_ij + g,
    Pi_ij = - alpha c0 h (u_ij . x_ij) / (rho_bar_ij (r^2 + 0.01 h^2))  if u_ij . x_ij < 0, else 0,
``alpha = 0.02`` (``[physics] alpha``); for a wall neighbour u_j is the no-slip mirrored
velocity of Adami et al. (2012, eq. 23); pairs with a *dry* dummy (extrapolated wall
pressure set to 0, see ``sph.boundaries``) are left out, so a wall or body that no water
presses on exerts and receives no force. ``G_i`` is the kernel gradient correction of the
pressure term (``[physics] kernel_correction``):

``"none"``       G_i = I
``"threshold"``  G_i = L_i where det M_i >= lambda, else I (Randles & Libersky 1996; the seed
                 thesis used lambda = 0.4-0.7; default ``[physics] correction_lambda = 0.5``)
``"smooth"``     G_i = w L_i + (1 - w) I with w = det M_i / (det M_i + max(lambda - det M_i, 0))
                 for det M_i > 0 (else w = 0): the weighted kernel gradient correction (WKGC)
                 of Ren et al. (2023; the form coded in SPHinXsys, ``KernelCorrectionMatrix``),
                 full correction where det M_i >= lambda, fading continuously to none as the
                 support empties (w = 1/2 at det M_i = lambda/2).

Particle shifting (``[physics] shifting = "fickian"``; off by default). After each drift every
fluid particle moves by

    delta r_i = -A h |u_i| dt grad C_i,     grad C_i = sum_j V_j grad_i W_ij

(the Fickian shifting of Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231, with the
diffusion coefficient D = A h |u| dt of Skillen, Lind, Stansby & Rogers 2013, CMAME 265;
A = 2, ``shifting_coefficient``), down the gradient of the particle concentration, so particles
move from crowded to sparse regions and the disorder that makes the pressure noisy is evened
out. The sum runs over fluid and wall particles, so a wall is full, not a free surface. At the
free surface, detected by the divergence of position div r_i = -sum_j V_j r_ij . grad_i W_ij
(1.95 in the bulk of a 2-D lattice at h = 1.3 dx, 1.25 at a flat surface) below
``shifting_surface_threshold`` (1.5, Lind et al. 2012), and in its vicinity, a particle with
such a surface particle in its support (the vicinity of Sun et al. 2017, delta-plus-SPH), the
component along the normal n = -grad C / |grad C| is removed (Lind et al.'s free-surface
correction): particles at and next to the surface slide along it; they are neither pushed out
of it nor crowded into it from below. The positions only are shifted (no Taylor correction of
u and rho), as DualSPHysics does; |delta r| <= A h |u| dt |grad C| is a small fraction of dx
per step (|u| dt <= C_cfl h Ma).

Tensile-instability control (``[physics] tensile_control = "sun2018"``; off by default). Under
tension the symmetric pressure term attracts particles to each other, they pair up and the
water opens voids (Swegle, Hicks & Attaway 1995). Where p_i < 0 and particle i is neither at
nor next to the free surface, the pressure term of particle i uses p_j - p_i instead of
p_j + p_i (the TIC of Sun, Colagrossi, Marrone, Antuono & Zhang 2018, CMAME 328, delta-plus-SPH),
i.e. |p_i| + p_j: the difference form of the gradient, which gives no force for a uniform
tension and so no attraction, where the sum form would pull neighbours together. At and next to
the free surface (detected as for the shifting, from the previous step's configuration) the
sum form stays, as it must for the surface condition p = 0 with a truncated kernel. The pair
force is then not antisymmetric; a body's force is taken as the exact opposite of what its
fluid neighbours receive with their own form, so forces on structures still balance the fluid's
momentum change pair by pair.

Kinds of particles: see ``sph.particles``. Rates are computed for FLUID particles; for BODY
particles ``ax, az`` receive the fluid force on that particle divided by its mass, taken as
the exact opposite of the pair force the fluid particle receives (so body forces balance the
fluid's momentum change pair by pair).
"""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np
from numba import prange

from sph.kernels import kernel_gradient_factor
from sph.particles import BODY, FLUID

TAIT = 0
LINEAR = 1
EOS_IDS = {"tait": TAIT, "linear": LINEAR}
CORRECTION_NONE = 0
CORRECTION_THRESHOLD = 1
CORRECTION_SMOOTH = 2
CORRECTION_IDS = {"none": CORRECTION_NONE, "threshold": CORRECTION_THRESHOLD, "smooth": CORRECTION_SMOOTH}
DIFFUSION_ANTUONO = 0
DIFFUSION_MOLTENI_COLAGROSSI = 1
DIFFUSION_IDS = {"antuono": DIFFUSION_ANTUONO, "molteni_colagrossi": DIFFUSION_MOLTENI_COLAGROSSI}
SHIFTING_NONE = 0
SHIFTING_FICKIAN = 1
SHIFTING_IDS = {"none": SHIFTING_NONE, "fickian": SHIFTING_FICKIAN}
TENSILE_NONE = 0
TENSILE_SUN2018 = 1
TENSILE_CONTROL_IDS = {"none": TENSILE_NONE, "sun2018": TENSILE_SUN2018}
WALL_NO_SLIP = 0
WALL_FREE_SLIP = 1
WALL_SLIP_IDS = {"no_slip": WALL_NO_SLIP, "free_slip": WALL_FREE_SLIP}
RENORMALISATION_MIN_DET = 0.1
VISCOSITY_EPS = 0.01  # eta^2 = 0.01 h^2 in the Monaghan viscosity, avoids r = 0
# Floating-point licence for the pair loops: reassociation, FMA contraction and reciprocal
# arithmetic, but *not* the no-NaN/no-inf assumptions, so a blow-up still shows as NaN.
# Results stay deterministic (one binary, fixed summation order per particle).
PAIR_FASTMATH = {"reassoc", "contract", "arcp"}


class SchemeParameters(NamedTuple):
    """Numbers the numba kernels need, in SI units (built by ``sph.case``)."""

    h: float  # smoothing length (m)
    c0: float  # numerical sound speed (m/s)
    rho0: float  # reference density (kg/m^3)
    gamma: float  # Tait exponent (-)
    eos: int  # TAIT or LINEAR
    alpha: float  # Monaghan artificial viscosity (-)
    delta: float  # delta-SPH coefficient (-)
    gx: float  # gravity x (m/s^2)
    gz: float  # gravity z (m/s^2)
    correction: int  # CORRECTION_NONE / _THRESHOLD / _SMOOTH
    correction_lambda: float  # det(M) threshold (-)
    kernel: int  # kernel id (sph.kernels)
    diffusion: int = DIFFUSION_ANTUONO  # delta-SPH form: DIFFUSION_ANTUONO / _MOLTENI_COLAGROSSI
    wall_slip: int = 0  # WALL_NO_SLIP / WALL_FREE_SLIP (sph.boundaries)
    shifting: int = 0  # SHIFTING_NONE / SHIFTING_FICKIAN
    shifting_coefficient: float = 2.0  # A of the Fickian shifting (-)
    shifting_surface_threshold: float = 1.5  # div r below which a particle is at the free surface (-)
    tensile_control: int = 0  # TENSILE_NONE / TENSILE_SUN2018


@numba.njit(cache=True, inline="always")
def pressure_from_density(rho, prm):
    if prm.eos == TAIT:
        b = prm.rho0 * prm.c0 * prm.c0 / prm.gamma
        r = rho / prm.rho0
        if prm.gamma == 7.0:  # the usual exponent: six multiplications instead of pow()
            r2 = r * r
            return b * (r2 * r2 * r2 * r - 1.0)
        return b * (r ** prm.gamma - 1.0)
    return prm.c0 * prm.c0 * (rho - prm.rho0)


@numba.njit(cache=True, inline="always")
def density_from_pressure(p, prm):
    if prm.eos == TAIT:
        b = prm.rho0 * prm.c0 * prm.c0 / prm.gamma
        # below p = -0.99 B the Tait law has no real inverse; such tension is unphysical
        return prm.rho0 * max(1.0 + p / b, 0.01) ** (1.0 / prm.gamma)
    return max(prm.rho0 + p / (prm.c0 * prm.c0), 0.01 * prm.rho0)


@numba.njit(cache=True, parallel=True)
def equation_of_state(rho, kind, prm, p):
    """p = EOS(rho) for FLUID particles (Pa), in place."""
    for i in prange(rho.size):
        if kind[i] == FLUID:
            p[i] = pressure_from_density(rho[i], prm)


@numba.njit(cache=True, parallel=True)
def pair_factors(start, end, distance, prm, factor):
    """Kernel gradient factor F(r_ij) (1/m^4, ``sph.kernels``) of every pair of the rows
    ``start[i] .. end[i]`` of a pair list (``sph.neighbours.PairList``) from its ``distance``
    (m), into ``factor`` (laid out like the list), once per step for all the gradient passes.

    No fastmath here, so a pair gives the same bits in any build of the loop."""
    for i in prange(end.size):
        for k in range(start[i], end[i]):
            factor[k] = kernel_gradient_factor(distance[k], prm.h, prm.kernel)


@numba.njit(cache=True)
def correction_weight(det, correction, correction_lambda):
    """Weight w of the corrected kernel gradient, G = w L + (1 - w) I (module docstring).

    ``det`` is det M_i (-), ``correction`` a CORRECTION_* id, ``correction_lambda`` the
    threshold lambda (-). Threshold (Randles & Libersky 1996): w = 1 if det >= lambda else 0.
    Smooth (Ren et al. 2023, WKGC): w = det / (det + max(lambda - det, 0)), 0 for det <= 0.
    """
    if correction == CORRECTION_THRESHOLD:
        return 1.0 if det >= correction_lambda else 0.0
    if correction == CORRECTION_SMOOTH:
        if det <= 0.0:
            return 0.0
        return det / (det + max(correction_lambda - det, 0.0))
    return 0.0


@numba.njit(cache=True, inline="always", fastmath=PAIR_FASTMATH)
def _correct_at(i, start, end, index, factor, x, z, rho, mass, prm, gcorr, grad_rho):
    """M_i, its correction G_i and <grad rho>^L_i of FLUID particle i, into column i."""
    mxx = 0.0
    mxz = 0.0
    mzz = 0.0
    gx = 0.0
    gz = 0.0
    for k in range(start[i], end[i]):
        j = index[k]
        dx = x[i] - x[j]
        dz = z[i] - z[j]
        f = factor[k]
        v = mass[j] / rho[j]
        mxx -= v * f * dx * dx
        mxz -= v * f * dx * dz
        mzz -= v * f * dz * dz
        d = v * (rho[j] - rho[i]) * f
        gx += d * dx
        gz += d * dz
    det = mxx * mzz - mxz * mxz
    ixx = 1.0
    ixz = 0.0
    izz = 1.0
    if det > 1e-12:
        ixx = mzz / det
        ixz = -mxz / det
        izz = mxx / det
    if det >= RENORMALISATION_MIN_DET:  # L_i = M_i^-1 renormalises the density gradient
        grad_rho[0, i] = ixx * gx + ixz * gz
        grad_rho[1, i] = ixz * gx + izz * gz
    else:
        grad_rho[0, i] = gx
        grad_rho[1, i] = gz
    s = correction_weight(det, prm.correction, prm.correction_lambda)
    gcorr[0, i] = s * ixx + (1.0 - s)
    gcorr[1, i] = s * ixz
    gcorr[2, i] = s * izz + (1.0 - s)


@numba.njit(cache=True, inline="always")
def _no_correction_at(i, gcorr, grad_rho):
    gcorr[0, i] = 1.0
    gcorr[1, i] = 0.0
    gcorr[2, i] = 1.0
    grad_rho[0, i] = 0.0
    grad_rho[1, i] = 0.0


@numba.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def correction_matrix(start, end, index, factor, x, z, rho, mass, kind, prm, gcorr, grad_rho):
    """Per fluid particle: the pressure-gradient correction G_i (``gcorr``, rows xx, xz, zz)
    and the renormalised density gradient <grad rho>^L_i (``grad_rho``, 2 rows; module
    docstring). Non-fluid columns get the identity / zero.
    """
    for i in prange(x.size):
        if kind[i] == FLUID:
            _correct_at(i, start, end, index, factor, x, z, rho, mass, prm, gcorr, grad_rho)
        else:
            _no_correction_at(i, gcorr, grad_rho)


@numba.njit(cache=True, inline="always", fastmath=PAIR_FASTMATH)
def _pair_gradient(i, j, k, x, z, factor):
    """x_ij, z_ij (m), r_ij^2 (m^2) and grad_i W_ij = F(r_ij) x_ij (1/m^3, both components) of
    the pair (i, j) at entry k of the pair list: the geometry every gradient pass starts from."""
    dx = x[i] - x[j]
    dz = z[i] - z[j]
    f = factor[k]
    return dx, dz, dx * dx + dz * dz, f * dx, f * dz


@numba.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def continuity(start, end, index, factor, x, z, u, w, rho, mass, kind, grad_rho, prm, drho, concentration):
    """D rho / Dt (kg/m^3/s) of FLUID particles with the delta-SPH term (module docstring);
    other rows are zeroed. Wall neighbours enter with their own velocity ``u, w``.

    With shifting or the tensile-instability control on (``prm.shifting``,
    ``prm.tensile_control``) the same pass also writes, per fluid particle, the moments of the
    particle concentration that they need (module docstring, "Particle
    shifting") into ``concentration`` (3, n): row 0 the position divergence
    div r_i = -sum_j V_j r_ij . grad_i W_ij (-; about 2 in the bulk in 2-D, 1.95 on a lattice
    at h = 1.3 dx, 1.25 on a flat free surface), rows 1-2 grad C_i = sum_j V_j grad_i W_ij
    (1/m). Without either ``concentration`` is not touched (a (3, 0) array will do)."""
    h = prm.h
    diff = prm.delta * h * prm.c0
    # Antuono et al. (2010): subtract the renormalised gradients; Molteni & Colagrossi: do not
    renorm = 1.0 if prm.diffusion == DIFFUSION_ANTUONO else 0.0
    moments = prm.shifting != SHIFTING_NONE or prm.tensile_control != TENSILE_NONE
    for i in prange(x.size):
        dri = 0.0
        div_r = 0.0
        gcx = 0.0
        gcz = 0.0
        if kind[i] == FLUID:
            for k in range(start[i], end[i]):
                j = index[k]
                dx, dz, r2, wx, wz = _pair_gradient(i, j, k, x, z, factor)
                vj = mass[j] / rho[j]
                dri += rho[i] * vj * ((u[i] - u[j]) * wx + (w[i] - w[j]) * wz)
                if kind[j] == FLUID:
                    c = 2.0 * (rho[j] - rho[i]) / r2
                    psx = -c * dx - renorm * (grad_rho[0, i] + grad_rho[0, j])
                    psz = -c * dz - renorm * (grad_rho[1, i] + grad_rho[1, j])
                    dri += diff * vj * (psx * wx + psz * wz)
                if moments:
                    div_r -= vj * factor[k] * r2
                    gcx += vj * wx
                    gcz += vj * wz
        drho[i] = dri
        if moments:
            concentration[0, i] = div_r
            concentration[1, i] = gcx
            concentration[2, i] = gcz


@numba.njit(cache=True, inline="always")
def _own_pressure(i, p, surface, prm):
    """p_i as it enters particle i's pressure term: |p_i| where the tensile-instability control
    acts (module docstring), p_i otherwise."""
    if prm.tensile_control == TENSILE_SUN2018 and p[i] < 0.0 and surface[i] == 0:
        return -p[i]
    return p[i]


@numba.njit(cache=True, inline="always", fastmath=PAIR_FASTMATH)
def _fluid_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p, mass, kind, gcorr, prm,
                        surface):
    """Du/Dt (m/s^2) of FLUID particle i (module docstring), gravity included."""
    p_own = _own_pressure(i, p, surface, prm)
    h = prm.h
    eta2 = VISCOSITY_EPS * h * h
    visc0 = prm.alpha * prm.c0 * h
    axi = 0.0
    azi = 0.0
    gxx = gcorr[0, i]
    gxz = gcorr[1, i]
    gzz = gcorr[2, i]
    for k in range(start[i], end[i]):
        j = index[k]
        if kind[j] != FLUID and p[j] == 0.0:
            continue  # a dry dummy (sph.boundaries): no water presses on it
        dx, dz, r2, wx, wz = _pair_gradient(i, j, k, x, z, factor)
        # symmetric pressure term (p_i + p_j) / (rho_i rho_j) with the G_i correction
        pij = mass[j] * (p_own + p[j]) / (rho[i] * rho[j])
        axi -= pij * (gxx * wx + gxz * wz)
        azi -= pij * (gxz * wx + gzz * wz)
        if kind[j] == FLUID:
            uj = u[j]
            wj = w[j]
        else:
            uj = u_visc[j]
            wj = w_visc[j]
        vr = (u[i] - uj) * dx + (w[i] - wj) * dz
        if vr < 0.0:
            visc = mass[j] * visc0 * vr / (0.5 * (rho[i] + rho[j]) * (r2 + eta2))
            axi += visc * wx
            azi += visc * wz
    return axi + prm.gx, azi + prm.gz


@numba.njit(cache=True, inline="always", fastmath=PAIR_FASTMATH)
def _body_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p, mass, kind, gcorr, prm,
                       surface):
    """Fluid force per unit mass (m/s^2) on BODY particle i: the exact opposite of the pair
    forces its fluid neighbours receive (each with its own G_j); 0 for a dry one."""
    axi = 0.0
    azi = 0.0
    if p[i] == 0.0:  # a dry body particle carries no force
        return axi, azi
    tic = prm.tensile_control == TENSILE_SUN2018
    h = prm.h
    eta2 = VISCOSITY_EPS * h * h
    visc0 = prm.alpha * prm.c0 * h
    for k in range(start[i], end[i]):
        j = index[k]
        if kind[j] != FLUID:
            continue
        dx, dz, r2, wx, wz = _pair_gradient(i, j, k, x, z, factor)
        # grad_j W_ji = -grad_i W_ij; the fluid's pressure term uses its own G_j
        wx = -wx
        wz = -wz
        pj = p[j]
        if tic:
            pj = _own_pressure(j, p, surface, prm)
        pij = mass[j] * (p[i] + pj) / (rho[i] * rho[j])
        axi += pij * (gcorr[0, j] * wx + gcorr[1, j] * wz)
        azi += pij * (gcorr[1, j] * wx + gcorr[2, j] * wz)
        vr = (u_visc[i] - u[j]) * dx + (w_visc[i] - w[j]) * dz
        if vr < 0.0:
            visc = mass[j] * visc0 * vr / (0.5 * (rho[i] + rho[j]) * (r2 + eta2))
            axi -= visc * wx
            azi -= visc * wz
    return axi, azi


@numba.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def momentum(start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p, mass, kind, gcorr, prm, surface, ax, az):
    """Du/Dt (m/s^2) of FLUID particles (module docstring), and the fluid force per unit
    mass on BODY particles; rows of other kinds are zeroed. ``surface`` (int8 per particle,
    1 at and next to the free surface, :func:`shifting_displacement`) is read only with the
    tensile-instability control on."""
    for i in prange(x.size):
        axi = 0.0
        azi = 0.0
        if kind[i] == FLUID:
            axi, azi = _fluid_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p,
                                           mass, kind, gcorr, prm, surface)
        elif kind[i] == BODY:
            axi, azi = _body_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p,
                                          mass, kind, gcorr, prm, surface)
        ax[i] = axi
        az[i] = azi


@numba.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def corrected_momentum(start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p, mass, kind, prm,
                       surface, gcorr, grad_rho, ax, az):
    """:func:`correction_matrix` then :func:`momentum` in one pass over the fluid: each fluid
    particle's row is read for M_i and at once again, from cache, for its acceleration (its
    own G_i is all it needs). Bodies need their fluid neighbours' G_j, so they follow in a
    second loop. Same results, bit for bit, as the two passes."""
    for i in prange(x.size):
        axi = 0.0
        azi = 0.0
        if kind[i] == FLUID:
            _correct_at(i, start, end, index, factor, x, z, rho, mass, prm, gcorr, grad_rho)
            axi, azi = _fluid_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p,
                                           mass, kind, gcorr, prm, surface)
        else:
            _no_correction_at(i, gcorr, grad_rho)
        ax[i] = axi
        az[i] = azi
    for i in prange(x.size):
        if kind[i] == BODY:
            ax[i], az[i] = _body_acceleration(i, start, end, index, factor, x, z, u, w, u_visc, w_visc, rho, p,
                                              mass, kind, gcorr, prm, surface)


@numba.njit(cache=True, parallel=True, fastmath=PAIR_FASTMATH)
def shifting_displacement(start, end, index, u, w, kind, concentration, prm, dt, shift, surface):
    """Particle shifting displacement (m) of every FLUID particle for a step ``dt`` (s), into
    ``shift`` (rows x, z; zero for other kinds), from the concentration moments of every
    particle that :func:`continuity` wrote (``concentration``: div r, grad C): the Fickian
    shifting of Lind et al. (2012) with the velocity-scaled coefficient of Skillen et al.
    (2013), tangential only at and near the free surface (module docstring, "Particle
    shifting"). Reads only the kinds and div r of the neighbours. Also writes ``surface`` (int8):
    1 for a fluid particle at or next to the free surface (div r below the threshold, its own
    or a fluid neighbour's), 0 elsewhere and for other kinds; the tensile-instability control
    reads it. With ``prm.shifting`` off the shift is zero and only ``surface`` is written."""
    a_coef = prm.shifting_coefficient
    threshold = prm.shifting_surface_threshold
    dshift_x = shift[0]
    dshift_z = shift[1]
    div_r = concentration[0]
    shifting = prm.shifting != SHIFTING_NONE
    for i in prange(u.size):
        dshift_x[i] = 0.0
        dshift_z[i] = 0.0
        surface[i] = 0
        if kind[i] != FLUID:
            continue
        gcx = concentration[1, i]
        gcz = concentration[2, i]
        near_surface = div_r[i] < threshold
        for k in range(start[i], end[i]):
            j = index[k]
            if kind[j] == FLUID and div_r[j] < threshold:
                near_surface = True
                break
        surface[i] = 1 if near_surface else 0
        if not shifting:
            continue
        speed = np.sqrt(u[i] * u[i] + w[i] * w[i])
        sx = -a_coef * prm.h * speed * dt * gcx
        sz = -a_coef * prm.h * speed * dt * gcz
        gnorm = np.sqrt(gcx * gcx + gcz * gcz)
        if near_surface and gnorm > 0.0:
            nx = -gcx / gnorm  # outward normal: the concentration falls across the surface
            nz = -gcz / gnorm
            sn = sx * nx + sz * nz
            sx -= sn * nx
            sz -= sn * nz
        dshift_x[i] = sx
        dshift_z[i] = sz
