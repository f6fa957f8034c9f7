"""DIA quadruplets: conservation, the classic transfer pattern, shallow-water scaling,
Ursell switch, and the numba kernel against the naive scatter-form reference."""

import math

import naive_sources as naive
import numpy as np
import pytest

from hindcast.sources import DIA, dia_geometry, make_state

FREQ = 0.03 * 1.1 ** np.arange(36)
SIGMA = 2 * np.pi * FREQ
THETA = np.deg2rad(np.arange(0.0, 360.0, 10.0))


def weights(state):
    return state.dsigma[None, :, None] * state.dtheta


def test_geometry_matches_swan_fac4ww_numbers():
    geo = dia_geometry(SIGMA, np.deg2rad(10.0), 36)
    isp, isp1, ism, ism1, idp, idp1, idm, idm1 = geo.offsets
    # lambda = 0.25, r = 1.1: 1.25 = r^2.34, 0.75 = r^-3.02; angles 11.48 and 33.56 degrees
    assert (isp, isp1, ism, ism1) == (2, 3, -3, -4)
    assert (idp, idp1, idm, idm1) == (1, 2, 3, 4)
    wisp = (1.25 - 1.1**2) / (1.1**3 - 1.1**2)
    theta3 = math.acos((0.75**4 + 4 - 1.25**4) / (4 * 0.75**2))
    widp = math.degrees(math.asin(math.sin(theta3) * 0.75**2 / 1.25**2)) / 10 - 1
    assert geo.weights[0] == pytest.approx(widp * wisp, rel=1e-12)
    assert geo.weights[:4].sum() == pytest.approx(1.0) and geo.weights[4:].sum() == pytest.approx(1.0)
    assert geo.full_circle
    assert dia_geometry(SIGMA, np.deg2rad(10.0), 36) is geo  # cached per grid


def test_conserves_energy_for_a_spectrum_inside_the_grid():
    state = make_state(SIGMA, THETA, [5000.0], 15.0, 0.0)
    # narrow in log-frequency around mid-grid: no energy reaches the grid edges
    logf = np.log(FREQ / 0.15)
    e = np.exp(-0.5 * (logf / 0.12) ** 2)[:, None] * np.maximum(np.cos(THETA), 0.0)[None, :] ** 2
    energy = np.ascontiguousarray(e[None] * 2.0)
    source, _ = DIA()(energy, state)
    w = weights(state)
    total = (source * w).sum()
    scale = (np.abs(source) * w).sum()
    assert scale > 0
    assert abs(total) < 1e-12 * scale


def test_jonswap_transfer_pattern_and_near_conservation():
    state = make_state(SIGMA, THETA, [5000.0], 15.0, 0.0)
    energy = np.ascontiguousarray(naive.jonswap(SIGMA, THETA, hs=3.0, tp=9.0)[None])
    source, _ = DIA()(energy, state)
    w = weights(state)
    assert abs((source * w).sum()) < 5e-3 * (np.abs(source) * w).sum()  # leaks only past f_max
    s_f = (source[0] * state.dtheta).sum(axis=1)
    fp = 1 / 9.0
    below = FREQ < 0.95 * fp
    just_above = (FREQ > 1.05 * fp) & (FREQ < 1.5 * fp)
    assert (s_f[below] * state.dsigma[below]).sum() > 0  # positive lobe below the peak
    assert (s_f[just_above] * state.dsigma[just_above]).sum() < 0  # negative lobe above it
    assert FREQ[np.argmax(s_f)] < fp < FREQ[np.argmin(s_f)] < 1.5 * fp
    assert s_f[FREQ > 2.5 * fp].min() >= -1e-3 * np.abs(s_f).max()  # positive at high frequencies


def test_kernel_matches_naive_reference_on_random_spectra():
    rng = np.random.default_rng(7)
    nfreq, ndir = 14, 12
    sigma = 2 * np.pi * 0.05 * 1.1 ** np.arange(nfreq)
    theta = np.arange(ndir) * 2 * np.pi / ndir
    depth = np.array([4.0, 15.0, 300.0])
    state = make_state(sigma, theta, depth, 10.0, 0.0)
    energy = np.ascontiguousarray(rng.uniform(0.1, 1.0, (3, nfreq, ndir)) * 0.02)
    source, diag = DIA(ursell_limit=None, implicit="jacobian")(energy, state)
    for n in range(3):
        s_ref, d_ref = naive.dia(energy[n].tolist(), sigma, theta, depth[n], state.k[n])
        scale = np.abs(s_ref).max()
        np.testing.assert_allclose(source[n], s_ref, rtol=1e-9, atol=1e-12 * scale)
        np.testing.assert_allclose(diag[n], d_ref, rtol=1e-9, atol=1e-12 * np.abs(d_ref).max())


def test_kernel_matches_naive_on_a_sector():
    rng = np.random.default_rng(8)
    nfreq = 12
    sigma = 2 * np.pi * 0.06 * 1.1 ** np.arange(nfreq)
    theta = np.deg2rad(np.arange(-85.0, 90.0, 10.0))
    state = make_state(sigma, theta, [50.0], 10.0, 0.0)
    energy = np.ascontiguousarray(rng.uniform(0.1, 1.0, (1, nfreq, theta.size)) * 0.02)
    # no energy outside the sector
    source, diag = DIA(ursell_limit=None, implicit="jacobian", wrap_sector=False)(energy, state)
    s_ref, d_ref = naive.dia(energy[0].tolist(), sigma, theta, 50.0, state.k[0], full_circle=False)
    np.testing.assert_allclose(source[0], s_ref, rtol=1e-9, atol=1e-12 * np.abs(s_ref).max())
    np.testing.assert_allclose(diag[0], d_ref, rtol=1e-9, atol=1e-12 * np.abs(d_ref).max())
    # the default, SWAN's own treatment of a sector: direction index wrapped as on a circle
    wrapped, _ = DIA(ursell_limit=None)(energy, state)
    w_ref, _ = naive.dia(energy[0].tolist(), sigma, theta, 50.0, state.k[0], full_circle=True)
    np.testing.assert_allclose(wrapped[0], w_ref, rtol=1e-9, atol=1e-12 * np.abs(w_ref).max())
    assert np.abs(wrapped[0] - source[0]).max() > 0.1 * np.abs(s_ref).max()


def test_shallow_water_factor_and_deep_water_limit():
    energy = np.ascontiguousarray(np.repeat(naive.jonswap(SIGMA, THETA, hs=1.0, tp=7.0)[None], 2, axis=0))
    state = make_state(SIGMA, THETA, [5000.0, 4.0], 0.0, 0.0)
    source, _ = DIA(ursell_limit=None)(energy, state)
    deep_only, _ = DIA(ursell_limit=None, csh1=0.0)(energy, state)
    np.testing.assert_allclose(source[0], deep_only[0], rtol=1e-12)  # exp(-1.25 x) ~ 0 in deep water
    # shallow node: factor R(x) with x = max(0.75 k~ d, 0.5) from the naive moments
    m0, _, _, e_rk = naive.moments(energy[1].tolist(), SIGMA, state.k[1], state.dtheta)
    x = max(0.75 * 4.0 * (m0 / e_rk) ** 2, 0.5)
    r = 1 + 5.5 / x * (1 - 0.833 * x) * math.exp(-1.25 * x)
    assert r > 1.5
    np.testing.assert_allclose(source[1], r * deep_only[1], rtol=1e-10, atol=1e-14 * np.abs(source[1]).max())


def test_switched_off_above_the_ursell_limit():
    energy = np.ascontiguousarray(naive.jonswap(SIGMA, THETA, hs=1.5, tp=14.0)[None])
    state = make_state(SIGMA, THETA, [1.0], 0.0, 0.0)
    m0, m1, _, _ = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)
    ursell = 9.81 * 4 * math.sqrt(m0) / (2 * math.sqrt(2) * (m1 / m0) ** 2 * 1.0)
    assert ursell > 10
    off, d_off = DIA()(energy, state)
    assert np.all(off == 0.0) and np.all(d_off == 0.0)
    on, _ = DIA(ursell_limit=None)(energy, state)
    assert np.abs(on).max() > 0


def test_diagonal_modes():
    state = make_state(SIGMA, THETA, [5000.0], 0.0, 0.0)
    energy = np.ascontiguousarray(naive.jonswap(SIGMA, THETA)[None])
    s_p, d_p = DIA()(energy, state)  # SWAN iquad = 2: Patankar split
    s_j, d_j = DIA(implicit="jacobian")(energy, state)
    s_e, d_e = DIA(implicit="explicit")(energy, state)
    np.testing.assert_array_equal(s_p, s_j)
    np.testing.assert_array_equal(s_p, s_e)
    assert np.all(d_e == 0.0) and np.abs(d_j).max() > 0
    neg = s_p < 0
    np.testing.assert_allclose(d_p[neg], s_p[neg] / np.maximum(energy[neg], 1e-18), rtol=1e-12)
    assert np.all(d_p[~neg] == 0.0) and np.all(d_p <= 0.0)
    with pytest.raises(ValueError, match="implicit"):
        DIA(implicit="semi")
