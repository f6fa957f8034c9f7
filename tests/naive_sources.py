"""Slow pure-Python references for the source-term kernels (tests only).

Written from the formulas (papers / SWAN documentation), with plain loops and without
the kernels' index tricks, so that a kernel bug does not repeat here. Everything takes
one node's spectrum ``e[nfreq][ndir]`` (m^2 s/rad^2) and plain floats/lists.
"""

from __future__ import annotations

import math

import numpy as np


def jonswap(sigma, theta, hs=2.0, tp=8.0, gamma=3.3, mean_dir=0.0, spread_power=2):
    """JONSWAP E(sigma, theta) (m^2 s/rad^2) scaled to Hs, with a cos^s spreading.

    E(sigma) ~ sigma^-5 exp(-1.25 (sigma_p/sigma)^4) gamma^exp(-(sigma-sigma_p)^2/(2 s^2 sigma_p^2)),
    s = 0.07 below and 0.09 above the peak (Hasselmann et al. 1973); normalised so that the
    discrete m0 = (Hs/4)^2 on the grid (no tail).
    """
    sigma = np.asarray(sigma, float)
    theta = np.asarray(theta, float)
    sp = 2.0 * math.pi / tp
    width = np.where(sigma <= sp, 0.07, 0.09)
    peak = gamma ** np.exp(-((sigma - sp) ** 2) / (2 * width**2 * sp**2))
    shape = sigma**-5 * np.exp(-1.25 * (sp / sigma) ** 4) * peak
    dtheta = theta[1] - theta[0]
    spread = np.maximum(np.cos(theta - mean_dir), 0.0) ** spread_power
    spread /= spread.sum() * dtheta
    e = shape[:, None] * spread[None, :]
    ln_r = math.log(sigma[1] / sigma[0])
    m0 = (e * (sigma * ln_r)[:, None]).sum() * dtheta
    return e * (hs / 4.0) ** 2 / m0


def moments(e, sigma, k, dtheta, p=4.0):
    """(m0, m1, m_1, e_rk) with SWAN's tail: integrand(sigma_M) sigma_M / (P (1 + P (sqrt(r) - 1)))."""
    nf = len(sigma)
    ln_r = math.log(sigma[1] / sigma[0])
    m0 = m1 = m_1 = e_rk = 0.0
    for i in range(nf):
        row = sum(e[i][j] for j in range(len(e[i]))) * dtheta
        ds = sigma[i] * ln_r
        m0 += row * ds
        m1 += row * sigma[i] * ds
        m_1 += row / sigma[i] * ds
        e_rk += row / math.sqrt(k[i]) * ds
    row = sum(e[nf - 1]) * dtheta
    sm = sigma[nf - 1]
    h = math.sqrt(math.exp(ln_r))

    def c(pp):
        return 1.0 / (pp * (1.0 + pp * (h - 1.0)))

    m0 += row * sm * c(p - 1)
    m1 += row * sm * sm * c(p - 2)
    m_1 += row * c(p)
    e_rk += row * sm / math.sqrt(k[nf - 1]) * c(p)
    return m0, m1, m_1, e_rk


def wind(e, sigma, theta, k, u10, wind_dir, rho_ratio, g=9.81, linear=0.0):
    """Komen/Snyder B E + optional Cavaleri-Malanotte-Rizzoli A; returns (S, D) lists."""
    cd = 1.2875e-3 if u10 < 7.5 else (0.8 + 0.065 * u10) * 1e-3
    ustar = math.sqrt(cd) * u10
    s_out, d_out = [], []
    for i, s in enumerate(sigma):
        c = s / k[i]
        srow, drow = [], []
        for j, t in enumerate(theta):
            b = max(0.0, 0.25 * rho_ratio * (28.0 * ustar / c * math.cos(t - wind_dir) - 1.0)) * s
            a = 0.0
            if linear > 0 and ustar > 0:
                spm = g / (28.0 * ustar)
                if s >= 0.7 * spm:
                    a = linear / (2 * math.pi * g**2) * (ustar * max(0.0, math.cos(t - wind_dir))) ** 4
                    a *= math.exp(-min(2.0, spm / s) ** 4)
            srow.append(a + b * e[i][j])
            drow.append(b)
        s_out.append(srow)
        d_out.append(drow)
    return s_out, d_out


def whitecapping(e, sigma, k, dtheta, cds=2.36e-5, stpm=3.02e-3, power=2.0, delta=1.0):
    m0, m1, m_1, e_rk = moments(e, sigma, k, dtheta)
    kt = (m0 / e_rk) ** 2
    st = m0 / m_1
    gam0 = cds * ((kt * math.sqrt(m0)) ** 2 / stpm) ** power
    s_out, d_out = [], []
    for i in range(len(sigma)):
        rate = gam0 * ((1 - delta) + delta * k[i] / kt) * st * k[i] / kt
        s_out.append([-rate * x for x in e[i]])
        d_out.append([-rate for _ in e[i]])
    return s_out, d_out


def wind_yan(e, sigma, theta, k, u10, wind_dir, coef=(0.04, 5.52e-3, 5.2e-5, -3.02e-4)):
    """Yan (1987) / van der Westhuysen (2007) beta E, bin by bin; returns (S, D) lists."""
    cd = 1.2875e-3 if u10 < 7.5 else (0.8 + 0.065 * u10) * 1e-3
    ustar = math.sqrt(cd) * u10
    d, e_, f, h = coef
    s_out, d_out = [], []
    for i, s in enumerate(sigma):
        x = ustar * k[i] / s
        srow, drow = [], []
        for j, t in enumerate(theta):
            b = max(0.0, (d * x * x + e_ * x + f) * math.cos(t - wind_dir) + h) * s
            srow.append(b * e[i][j])
            drow.append(b)
        s_out.append(srow)
        d_out.append(drow)
    return s_out, d_out


def whitecapping_westhuysen(e, sigma, k, cg, dtheta, depth, u10, g=9.81, cds=5.0e-5, br=1.75e-3,
                            cds_komen=3.0e-5, stpm=3.02e-3):
    """van der Westhuysen et al. (2007) as SWAN 41.51 (README of the reference tables)."""
    cd = 1.2875e-3 if u10 < 7.5 else (0.8 + 0.065 * u10) * 1e-3
    ustar = math.sqrt(cd) * u10
    m0, m1, m_1, e_rk = moments(e, sigma, k, dtheta)
    kt = (m0 / e_rk) ** 2
    st = m0 / m_1
    komen = cds_komen * ((kt * math.sqrt(m0)) ** 2 / stpm) ** 2 * st
    s_out, d_out = [], []
    for i in range(len(sigma)):
        b = cg[i] * k[i] ** 3 * sum(e[i]) * dtheta
        p = 3.0 + math.tanh(25.76 * (ustar * k[i] / sigma[i] - 0.1))
        fbr = 0.5 * (1.0 + math.tanh(10.0 * (math.sqrt(b / br) - 1.0)))
        brk = cds * (b / br) ** (p / 2) * math.tanh(k[i] * depth) ** ((2 - p) / 4) * math.sqrt(g * k[i])
        rate = fbr * brk + (1 - fbr) * komen * k[i] / kt
        s_out.append([-rate * v for v in e[i]])
        d_out.append([-rate] * len(e[i]))
    return s_out, d_out


def friction(e, sigma, k, depth, cb=0.038, g=9.81):
    s_out = []
    for i in range(len(sigma)):
        kd = k[i] * depth
        rate = 0.0 if kd >= 10 else cb / g**2 * sigma[i] ** 2 / math.sinh(kd) ** 2
        s_out.append([-rate * x for x in e[i]])
    return s_out


def breaking(e, sigma, k, dtheta, depth, alpha=1.0, gamma=0.73):
    """Battjes-Janssen with Qb from the implicit relation solved by bisection (exact)."""
    m0, m1, _, _ = moments(e, sigma, k, dtheta)
    hmax = gamma * depth
    bb = 8 * m0 / hmax**2
    qb = qb_exact(bb)
    d_tot = alpha / 4.0 * qb * (m1 / m0) / (2 * math.pi) * hmax**2
    return [[-d_tot * x / m0 for x in row] for row in e], qb, d_tot


def qb_exact(bb):
    """Root of (1 - Q) / ln Q = -bb in (0, 1) by bisection; 0 for bb -> 0, 1 for bb >= 1."""
    if bb >= 1.0:
        return 1.0
    if bb <= 0.0:
        return 0.0
    lo, hi = 1e-300, 1.0 - 1e-16
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        f = 1.0 - mid + bb * math.log(mid)
        if f > 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def dia(e, sigma, theta, depth, k, g=9.81, lam=0.25, cnl4=3e7, csh=(5.5, 0.833, -1.25), p=4.0, full_circle=True):
    """DIA in scatter form: each central bin sends -2 delta to itself and +delta to each lobe.

    E+ and E- are interpolated linearly in frequency and direction (floor-based) in the
    unfolded spectrum (0 below the grid, f^-p tail above, directions wrapped or 0).
    Returns (S, D) as nested lists (E(sigma) units).
    """
    nf, nd = len(sigma), len(theta)
    dth = theta[1] - theta[0]
    r = sigma[1] / sigma[0]
    f = [s / (2 * math.pi) for s in sigma]
    m0, m1, m_1, e_rk = moments(e, sigma, k, dth, p)
    kt = (m0 / e_rk) ** 2
    x = max(0.75 * depth * kt, 0.5)
    cons = (1 + csh[0] / x * (1 - csh[1] * x) * math.exp(csh[2] * x)) * cnl4 / g**4
    d3 = math.acos(((1 - lam) ** 4 + 4 - (1 + lam) ** 4) / (4 * (1 - lam) ** 2))
    d4 = math.asin(-math.sin(d3) * (1 - lam) ** 2 / (1 + lam) ** 2)

    def ue(i, j):
        if full_circle:
            j %= nd
        elif j < 0 or j >= nd:
            return 0.0
        if i < 0:
            return 0.0
        if i < nf:
            return 2 * math.pi * e[i][j]
        return 2 * math.pi * e[nf - 1][j] * r ** (-p * (i - nf + 1))

    def nodes(i, j, ratio, angle):
        """Interpolation nodes (i, j, weight) of frequency f_i*ratio, direction theta_j + angle.

        Linear in f between the bracketing bins (SWAN FAC4WW), linear in theta; the
        frequency index is truncated towards zero as in Fortran INT.
        """
        pos = math.log(ratio) / math.log(r)
        i0 = int(pos)  # truncation towards zero
        i1 = i0 + 1 if pos >= 0 else i0 - 1
        # weight of the bin farther from the centre: linear in frequency
        w_far = (ratio - r**i0) / (r**i1 - r**i0)
        cpos = angle / dth
        sgn = 1 if cpos >= 0 else -1
        a = abs(cpos)
        j0 = int(a)
        wj = a - j0
        out = []
        for di, wi in ((i0, 1 - w_far), (i1, w_far)):
            for dj, wjj in ((j0, 1 - wj), (j0 + 1, wj)):
                out.append((i + di, j + sgn * dj, wi * wjj))
        return out

    big = nf + 10
    S = {}
    D = {}

    def add(dct, i, j, v):
        if 0 <= i < nf:
            if full_circle:
                j %= nd
            if 0 <= j < nd:
                dct[(i, j)] = dct.get((i, j), 0.0) + v

    dal1 = 1 / (1 + lam) ** 4
    dal2 = 1 / (1 - lam) ** 4
    for i in range(0, big):
        fi = f[0] * r**i
        for j in range(nd):
            e0 = ue(i, j)
            if e0 <= 0:
                continue
            for mirror in (1, -1):
                plus = nodes(i, j, 1 + lam, mirror * d4)
                minus = nodes(i, j, 1 - lam, mirror * d3)
                ep = sum(w * ue(a, b) for a, b, w in plus)
                em = sum(w * ue(a, b) for a, b, w in minus)
                fac = cons * fi**11
                delta = fac * e0 * (e0 * (ep * dal1 + em * dal2) - 2 * ep * em * dal1 * dal2)
                d_e0 = fac * (2 * e0 * (ep * dal1 + em * dal2) - 2 * ep * em * dal1 * dal2)
                d_ep = fac * e0 * (e0 * dal1 - 2 * em * dal1 * dal2)
                d_em = fac * e0 * (e0 * dal2 - 2 * ep * dal1 * dal2)
                add(S, i, j, -2 * delta)
                add(D, i, j, -2 * d_e0)
                for a, b, w in plus:
                    add(S, a, b, w * delta)
                    add(D, a, b, w * w * d_ep)
                for a, b, w in minus:
                    add(S, a, b, w * delta)
                    add(D, a, b, w * w * d_em)
    s_out = [[S.get((i, j), 0.0) / (2 * math.pi) for j in range(nd)] for i in range(nf)]
    d_out = [[D.get((i, j), 0.0) for j in range(nd)] for i in range(nf)]
    return s_out, d_out


def hwang_ustar(u10):
    """u* of the Hwang (2011) drag, (-0.016 U^2 + 0.967 U + 8.058) 1e-4, held above 50.33 m/s."""
    if u10 > 50.33:
        return 2.026
    return math.sqrt((-0.016 * u10**2 + 0.967 * u10 + 8.058) * 1e-4) * u10


def wind_st6(e, sigma, theta, k, cg, u10, wind_dir, rho_air=1.28, rho_water=1025.0, g=9.81, windscaling=32.0,
             fmax=10.0, limit=True):
    """ST6 input (Rogers et al. 2012 eqs. 4-8) with the stress constraint, by plain loops and a
    bisection on R (no linear term); returns (source, reduced rate, R, the stress function)."""
    nf, nd = len(sigma), len(theta)
    dth = theta[1] - theta[0]
    ln_r = math.log(sigma[1] / sigma[0])
    us = hwang_ustar(u10)
    U = windscaling * us
    beta = [[0.0] * nd for _ in range(nf)]
    for i in range(nf):
        band = [e[i][j] for j in range(nd)]
        peak = max(band)
        spread = sum(b / peak for b in band) * dth if peak > 0 else nd * dth
        bn = sum(band) * dth * k[i] ** 3 * cg[i] / spread
        for j in range(nd):
            w = max(0.0, U * k[i] / sigma[i] * math.cos(theta[j] - wind_dir) - 1.0) ** 2
            gdon = 2.8 - (1.0 + math.tanh(10.0 * math.sqrt(bn) * w - 11.0))
            beta[i][j] = rho_air / rho_water * gdon * math.sqrt(bn) * w * sigma[i]
    # stress of the input, the 10 Hz tail (S ~ sigma^-2, deep water, steps 1 + ln r) and viscous
    tail = []
    s = sigma[-1]
    while s / (2 * math.pi) <= fmax:
        s *= 1.0 + ln_r
        tail.append(s)
    uv = min(u10, 14.6666666667)
    tau_v = min(rho_air * (1.1e-3 - 5e-5 * uv) * uv * uv, 0.9 * rho_air * us * us)

    def tau(red):
        tx = tau_v * math.cos(wind_dir)
        ty = tau_v * math.sin(wind_dir)
        for i in range(nf):
            lf = min(1.0, math.exp((1.0 - U * k[i] / sigma[i]) * red))
            for j in range(nd):
                w = rho_water * g * beta[i][j] * e[i][j] * lf * k[i] / sigma[i] * sigma[i] * ln_r * dth
                tx += w * math.cos(theta[j])
                ty += w * math.sin(theta[j])
        last = [beta[-1][j] * e[-1][j] for j in range(nd)]
        for sm in tail:
            lf = min(1.0, math.exp((1.0 - U * sm / g) * red))
            for j in range(nd):
                w = rho_water * g * last[j] * (sigma[-1] / sm) ** 2 * (sm / g) * sm * ln_r * dth * lf
                tx += w * math.cos(theta[j])
                ty += w * math.sin(theta[j])
        return math.hypot(tx, ty)

    tau_max = rho_air * us * us
    red = 0.0
    if limit and tau(0.0) >= tau_max:
        lo, hi = 0.0, 1.0
        while tau(hi) > tau_max:
            hi *= 2.0
        for _ in range(200):
            red = 0.5 * (lo + hi)
            if tau(red) > tau_max:
                lo = red
            else:
                hi = red
    out = [[0.0] * nd for _ in range(nf)]
    reduced = [[0.0] * nd for _ in range(nf)]
    for i in range(nf):
        lf = min(1.0, math.exp((1.0 - U * k[i] / sigma[i]) * red))
        for j in range(nd):
            reduced[i][j] = lf * beta[i][j]
            out[i][j] = reduced[i][j] * e[i][j]
    return out, reduced, red, tau


def whitecapping_st6(e, sigma, k, cg, dtheta, a1=2.8e-6, a2=3.5e-5, p1=4.0, p2=4.0, bnt=0.035**2):
    """ST6 whitecapping rate per band (Rogers et al. 2012 eqs. 9-12, normalisation UP)."""
    nf = len(sigma)
    f = [s / (2 * math.pi) for s in sigma]
    ef = [2 * math.pi * sum(e[i]) * dtheta for i in range(nf)]  # E(f), m^2/Hz
    et = [2 * math.pi * bnt / (cg[i] * k[i] ** 3) for i in range(nf)]
    delta = [max(0.0, (ef[i] - et[i]) / et[i]) for i in range(nf)]
    rate = []
    for i in range(nf):
        t2 = sum(0.5 * (delta[m - 1] ** p2 + delta[m] ** p2) * (f[m] - f[m - 1]) for m in range(1, i + 1))
        rate.append(a1 * f[i] * delta[i] ** p1 + a2 * t2)
    return rate


def swell_ardhuin(e, sigma, theta, k, u10, wind_dir, rho_air=1.28, rho_water=1025.0, g=9.81, cdsv=1.2):
    """Ardhuin et al. (2010) eqs. 8-9 with SWAN's constants: rate per bin (1/s, positive)."""
    nf, nd = len(sigma), len(theta)
    dth = theta[1] - theta[0]
    ln_r = math.log(sigma[1] / sigma[0])
    m0 = sum(e[i][j] * sigma[i] * ln_r * dth for i in range(nf) for j in range(nd))
    m2 = sum(e[i][j] * sigma[i] ** 3 * ln_r * dth for i in range(nf) for j in range(nd))
    uorb, aorb = 2 * math.sqrt(m2), 2 * math.sqrt(m0)
    nu = 1.51e-5
    turbulent = 4 * uorb * aorb / nu > 2e5
    us = hwang_ustar(u10)
    out = [[0.0] * nd for _ in range(nf)]
    for i in range(nf):
        for j in range(nd):
            if turbulent:
                fe = 0.8 * (0.003 + (0.015 - 0.018 * math.cos(theta[j] - wind_dir)) * us / uorb)
                out[i][j] = rho_air / rho_water * 16 * fe * sigma[i] ** 2 * uorb / g
            else:
                out[i][j] = rho_air / rho_water * cdsv * 2 * k[i] * math.sqrt(2 * nu * sigma[i])
    return out, turbulent
