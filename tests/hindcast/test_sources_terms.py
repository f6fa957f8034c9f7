"""Wind, whitecapping, friction, breaking, integrals and limiter: each alone against hand
values for a JONSWAP spectrum on one node, and the numba kernels against tests/naive_sources.py."""

import math

import naive_sources as naive
import numpy as np
import pytest

from hindcast.sources import (
    ActionLimiter,
    BattjesJanssen1978,
    JonswapFriction,
    Komen1984,
    Komen1984Whitecapping,
    SourceTerms,
    Westhuysen2007,
    Yan1987,
    fraction_of_breaking,
    limit_change,
    make_state,
    moments,
)
from wavebase.errors import ConfigError

G = 9.81
FREQ = 0.04 * 1.1 ** np.arange(30)
SIGMA = 2 * np.pi * FREQ
THETA = np.deg2rad(np.arange(0.0, 360.0, 10.0))


def one_node(depth=5000.0, u10=15.0, wind_dir=0.0, hs=2.0, tp=8.0, **kw):
    state = make_state(SIGMA, THETA, [depth], u10, wind_dir, **kw)
    energy = np.ascontiguousarray(naive.jonswap(SIGMA, THETA, hs=hs, tp=tp)[None])
    return energy, state


def random_nodes(rng, nnode=4, nfreq=14, ndir=12):
    sigma = 2 * np.pi * 0.05 * 1.12 ** np.arange(nfreq)
    theta = np.arange(ndir) * 2 * np.pi / ndir
    depth = rng.uniform(3.0, 60.0, nnode)
    state = make_state(sigma, theta, depth, rng.uniform(2.0, 25.0, nnode), rng.uniform(0, 2 * np.pi, nnode))
    energy = rng.uniform(0.0, 1.0, (nnode, nfreq, ndir)) * (sigma[None, :, None] / sigma[0]) ** -4 * 0.05
    return np.ascontiguousarray(energy), state


# --- integrals -------------------------------------------------------------------------


def test_moments_match_naive_and_tail_closed_form():
    energy, state = one_node()
    m = moments(energy, state)[0]
    ref = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)
    np.testing.assert_allclose(m, ref, rtol=1e-12)
    # tail of m0 alone: for E = E_M (sigma/sigma_M)^-4 beyond the last bin edge the exact
    # integral is E_M sigma_M / 3 (sqrt r)^-3; SWAN's first-order form must be within 1 %.
    flat = np.zeros_like(energy)
    flat[0, -1, :] = 1.0
    row = state.dtheta * THETA.size
    tail = moments(flat, state)[0, 0] - row * state.dsigma[-1]
    exact = row * SIGMA[-1] / 3.0 * 1.1**-1.5
    assert tail == pytest.approx(exact, rel=0.01)


# --- wind ------------------------------------------------------------------------------


def test_wind_hand_value_one_bin():
    energy, state = one_node(u10=15.0, wind_dir=0.0, rho_air=1.28)
    source, diag = Komen1984()(energy, state)
    i, j = 12, 2  # f = 0.04*1.1^12 Hz, 20 degrees off the wind
    cd = (0.8 + 0.065 * 15.0) * 1e-3
    ustar = math.sqrt(cd) * 15.0
    c = SIGMA[i] / state.k[0, i]
    beta = 0.25 * (1.28 / 1025.0) * (28.0 * ustar / c * math.cos(math.radians(20.0)) - 1.0) * SIGMA[i]
    assert beta > 0
    assert diag[0, i, j] == pytest.approx(beta, rel=1e-12)
    assert source[0, i, j] == pytest.approx(beta * energy[0, i, j], rel=1e-12)


def test_wind_zero_against_wind_and_for_fast_waves():
    energy, state = one_node(u10=10.0, wind_dir=0.0)
    energy[:] = 1.0  # energy everywhere, so zeros come from B alone
    source, diag = Komen1984()(energy, state)
    against = np.cos(THETA) <= 0.0
    assert np.all(source[0][:, against] == 0.0)
    ustar = math.sqrt(1.2875e-3 * 0 + (0.8 + 0.065 * 10.0) * 1e-3) * 10.0
    fast = SIGMA / state.k[0] > 28.0 * ustar
    assert fast.any() and np.all(source[0][fast] == 0.0)
    slow = ~fast
    assert np.all(source[0][slow][:, THETA == 0.0] > 0.0)


def test_wu_drag_below_and_above_7p5():
    energy, state = one_node(u10=5.0)
    energy[:] = 1.0
    _, diag = Komen1984()(energy, state)
    i = 25
    ustar = math.sqrt(1.2875e-3) * 5.0
    c = SIGMA[i] / state.k[0, i]
    expected = 0.25 * (state.rho_air / state.rho_water) * (28 * ustar / c - 1) * SIGMA[i]
    assert diag[0, i, 0] == pytest.approx(expected, rel=1e-12)


def test_linear_growth_switch_and_pm_cutoff():
    energy, state = one_node(u10=10.0)
    energy[:] = 0.0
    off, _ = Komen1984()(energy, state)
    on, _ = Komen1984(linear_growth=True)(energy, state)
    assert np.all(off == 0.0)
    ustar = math.sqrt((0.8 + 0.065 * 10) * 1e-3) * 10
    spm = G / (28 * ustar)
    below = SIGMA < 0.7 * spm
    assert below.any() and np.all(on[0][below] == 0.0)
    i = int(np.argmax(SIGMA >= 1.5 * spm))
    expected = 1.5e-3 / (2 * math.pi * G**2) * ustar**4 * math.exp(-((spm / SIGMA[i]) ** 4))
    assert on[0, i, 0] == pytest.approx(expected, rel=1e-12)
    assert np.all(on[0][:, np.cos(THETA) <= 0] == 0.0)


def test_wind_kernel_matches_naive_random():
    rng = np.random.default_rng(1)
    energy, state = random_nodes(rng)
    term = Komen1984(linear_growth=True)
    source, diag = term(energy, state)
    for n in range(energy.shape[0]):
        s_ref, d_ref = naive.wind(
            energy[n].tolist(), state.sigma, state.theta, state.k[n], state.u10[n], state.wind_dir[n],
            state.rho_air / state.rho_water, linear=1.5e-3,
        )
        np.testing.assert_allclose(source[n], s_ref, rtol=1e-11, atol=1e-300)
        np.testing.assert_allclose(diag[n], d_ref, rtol=1e-11, atol=1e-300)


def test_yan_wind_input_matches_naive_and_its_limits():
    rng = np.random.default_rng(2)
    energy, state = random_nodes(rng)
    source, diag = Yan1987()(energy, state)
    for n in range(energy.shape[0]):
        s_ref, d_ref = naive.wind_yan(energy[n].tolist(), state.sigma, state.theta, state.k[n], state.u10[n],
                                      state.wind_dir[n])
        np.testing.assert_allclose(source[n], s_ref, rtol=1e-11, atol=1e-300)
        np.testing.assert_allclose(diag[n], d_ref, rtol=1e-11, atol=1e-300)
    # a light air (0.5 m/s, x < 0.013 on this grid): (D x^2 + E x + F) cos + H < 0 for every
    # direction, so no growth; the density ratio does not enter
    assert not Yan1987()(*one_node(u10=0.5))[0].any()
    energy, state = one_node(u10=15.0)
    heavy = make_state(SIGMA, THETA, [5000.0], 15.0, 0.0, rho_air=1.28)
    np.testing.assert_array_equal(Yan1987()(energy, state)[1], Yan1987()(energy, heavy)[1])
    # strongly forced (x = u*/c large): the rate grows as D x^2 sigma, Plant's (1982) form
    i = SIGMA.size - 1
    ustar = math.sqrt((0.8 + 0.065 * 15.0) * 1e-3) * 15.0
    x = ustar * state.k[0, i] / SIGMA[i]
    rate = Yan1987()(energy, state)[1][0, i, 0] / SIGMA[i]
    assert rate == pytest.approx(0.04 * x * x + 5.52e-3 * x + 5.2e-5 - 3.02e-4, rel=1e-12)


def test_westhuysen_whitecapping_matches_naive_and_its_two_parts():
    rng = np.random.default_rng(4)
    energy, state = random_nodes(rng)
    source, diag = Westhuysen2007()(energy, state)
    for n in range(energy.shape[0]):
        s_ref, d_ref = naive.whitecapping_westhuysen(energy[n].tolist(), state.sigma, state.k[n], state.cg[n],
                                                     state.dtheta, state.depth[n], state.u10[n])
        np.testing.assert_allclose(source[n], s_ref, rtol=1e-10, atol=1e-300)
        np.testing.assert_allclose(diag[n], d_ref, rtol=1e-10, atol=1e-300)
    # far below saturation only the Komen part is left (C_ds 3.0e-5, delta 0, power 4)
    weak, state = one_node(hs=0.05, tp=10.0, u10=2.0)
    _, d_weak = Westhuysen2007()(weak, state)
    _, d_komen = Komen1984Whitecapping(cds=3.0e-5, delta=0.0)(weak, state)
    peak = int(np.argmax(weak[0].sum(axis=1)))
    assert d_weak[0, peak, 0] == pytest.approx(d_komen[0, peak, 0], rel=1e-6)
    # the saturation-based part scales with (B/B_r)^(p/2): doubling E at a saturated,
    # strongly forced high frequency (p -> 4) multiplies the breaking rate by about 2^2
    strong, state = one_node(hs=3.0, tp=6.0, u10=25.0)
    i = SIGMA.size - 1
    r1 = Westhuysen2007(cds_komen=0.0)(strong, state)[1][0, i, 0]
    r2 = Westhuysen2007(cds_komen=0.0)(np.ascontiguousarray(2.0 * strong), state)[1][0, i, 0]
    assert r2 / r1 == pytest.approx(4.0, rel=0.02)


def test_westhuysen_whitecapping_needs_the_yan_input():

    with pytest.raises(ConfigError, match=r"Westhuysen2007\.br: expected a positive saturation threshold"):
        Westhuysen2007(br=0.0)
    with pytest.raises(ConfigError, match=r"Yan1987\.d: expected a coefficient >= 0"):
        Yan1987(d=-0.04)

    with pytest.raises(ConfigError, match="Westhuysen2007 needs the Yan1987 wind input"):
        SourceTerms(wind=Komen1984(), whitecapping=Westhuysen2007())
    terms = SourceTerms.swan_gen3_westhuysen()
    assert isinstance(terms.wind, Yan1987) and isinstance(terms.whitecapping, Westhuysen2007)


# --- whitecapping ----------------------------------------------------------------------


def test_whitecapping_hand_value_and_naive():
    energy, state = one_node()
    source, diag = Komen1984Whitecapping()(energy, state)
    m0, m1, m_1, e_rk = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)
    kt = (m0 / e_rk) ** 2
    st = m0 / m_1
    i = 15
    ratio = state.k[0, i] / kt
    expected_rate = 2.36e-5 * (kt**2 * m0 / 3.02e-3) ** 2 * st * ratio * ratio  # delta = 1
    assert -diag[0, i, 0] == pytest.approx(expected_rate, rel=1e-12)
    s_ref, _ = naive.whitecapping(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)
    np.testing.assert_allclose(source[0], s_ref, rtol=1e-12)


@pytest.mark.parametrize("c", [0.5, 2.0, 3.0])
def test_whitecapping_scales_with_fourth_power_of_steepness(c):
    """S ~ (s/s_PM)^4 E with s ~ sqrt(E): E -> cE gives S -> c^3 S (k~, sigma~ unchanged)."""
    energy, state = one_node()
    s1, d1 = Komen1984Whitecapping()(energy, state)
    s2, d2 = Komen1984Whitecapping()(np.ascontiguousarray(c * energy), state)
    np.testing.assert_allclose(s2, c**3 * s1, rtol=1e-12)
    np.testing.assert_allclose(d2, c**2 * d1, rtol=1e-12)


def test_whitecapping_kernel_matches_naive_random():
    rng = np.random.default_rng(2)
    energy, state = random_nodes(rng)
    term = Komen1984Whitecapping(delta=0.4, power=1.5)
    source, _ = term(energy, state)
    for n in range(energy.shape[0]):
        ref, _ = naive.whitecapping(energy[n].tolist(), state.sigma, state.k[n], state.dtheta, delta=0.4, power=1.5)
        np.testing.assert_allclose(source[n], ref, rtol=1e-11)


# --- friction --------------------------------------------------------------------------


def test_friction_closed_form_and_deep_water_zero():
    energy, state = one_node(depth=10.0)
    source, diag = JonswapFriction()(energy, state)
    kd = state.k[0] * 10.0
    rate = np.where(kd < 10.0, 0.038 / G**2 * SIGMA**2 / np.sinh(kd) ** 2, 0.0)  # SWAN skips kd >= 10
    assert (kd < 10.0).sum() > 20
    np.testing.assert_allclose(source[0], -rate[:, None] * energy[0], rtol=1e-12)
    np.testing.assert_allclose(diag[0], -np.broadcast_to(rate[:, None], energy[0].shape), rtol=1e-12)
    deep_e, deep_state = one_node(depth=5000.0)
    s_deep, _ = JonswapFriction()(deep_e, deep_state)
    assert np.all(s_deep == 0.0)


def test_friction_kernel_matches_naive_random():
    rng = np.random.default_rng(3)
    energy, state = random_nodes(rng)
    source, _ = JonswapFriction(cb=0.067)(energy, state)
    for n in range(energy.shape[0]):
        ref = naive.friction(energy[n].tolist(), state.sigma, state.k[n], state.depth[n], cb=0.067)
        np.testing.assert_allclose(source[n], ref, rtol=1e-12)


# --- breaking --------------------------------------------------------------------------


def test_breaking_zero_for_small_waves():
    energy, state = one_node(depth=20.0, hs=0.5)  # Hrms/Hmax ~ 0.35/14.6 << 0.2
    source, diag = BattjesJanssen1978()(energy, state)
    assert np.all(source == 0.0) and np.all(diag == 0.0)


def _breaking_node(hrms_over_hmax, depth=3.0):
    """One node of a 8 s sea at ``depth`` (m) with H_rms / (0.73 d) as given: (energy, state,
    source, diagonal, m0, m1, H_max, BB, Q_b) of the default Battjes-Janssen term."""
    hmax = 0.73 * depth
    energy, state = one_node(depth=depth, hs=hrms_over_hmax * hmax * math.sqrt(2.0), tp=8.0)
    source, diag = BattjesJanssen1978()(energy, state)
    m0, m1, _, _ = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)
    bb = 8 * m0 / hmax**2
    return energy, state, source, diag, m0, m1, hmax, bb, fraction_of_breaking(bb)


def test_breaking_dissipates_near_gamma_d():
    energy, state, source, diag, m0, m1, hmax, bb, qb = _breaking_node(0.85)
    assert 0.3 < qb < 1.0
    assert qb == pytest.approx(naive.qb_exact(bb), rel=0.05)  # SWAN's one Newton step
    d_tot = 0.25 * qb * (m1 / m0) / (2 * math.pi) * hmax**2
    w = state.dsigma[None, :, None] * state.dtheta
    m0_grid = (energy * w).sum()
    assert (source * w).sum() == pytest.approx(-d_tot * m0_grid / m0, rel=1e-12)
    assert np.all(source <= 0.0) and np.all(diag <= 0.0)


def test_fraction_of_breaking_branches():
    assert fraction_of_breaking(0.2**2) == 0.0
    assert fraction_of_breaking(1.0) == 1.0
    assert fraction_of_breaking(2.0) == 1.0
    for b in (0.3, 0.5, 0.7, 0.9, 0.99):
        q = fraction_of_breaking(b * b)
        assert 0.0 < q < 1.0
        assert q == pytest.approx(naive.qb_exact(b * b), rel=0.3, abs=2e-3)


def test_breaking_kernel_matches_naive_random():
    rng = np.random.default_rng(4)
    energy, state = random_nodes(rng)
    energy *= 40.0  # reach breaking in the shallow nodes
    source, _ = BattjesJanssen1978()(energy, state)
    for n in range(energy.shape[0]):
        m0, m1, _, _ = naive.moments(energy[n].tolist(), state.sigma, state.k[n], state.dtheta)
        bb = 8 * m0 / (0.73 * state.depth[n]) ** 2
        qb = fraction_of_breaking(bb)
        d_tot = 0.25 * qb * (m1 / m0) / (2 * math.pi) * (0.73 * state.depth[n]) ** 2
        if bb >= 1.0:  # SWAN's rate above H_max: alpha sigma_01 / pi
            d_tot = (m1 / m0) / math.pi * m0
        np.testing.assert_allclose(source[n], -d_tot * energy[n] / m0, rtol=1e-11, atol=1e-300)


def test_breaking_diagonal_is_swans_newton_derivative():
    """The diagonal is -W + dS/dE with dS/dE = -W (1 - Q_b) / (BB - Q_b) (SWAN technical
    documentation eqs. 3.140-3.149): checked against a central difference of the total
    dissipation D_tot(E_tot) of the exact Battjes-Janssen relation, scaling the spectrum."""
    for hrms_over_hmax in (0.6, 0.8, 0.95):
        energy, state, source, diag, m0, m1, hmax, bb, qb = _breaking_node(hrms_over_hmax)
        w_rate = (m1 / m0) * qb / (math.pi * bb)
        np.testing.assert_allclose(source[0], -w_rate * energy[0], rtol=1e-12)
        slope = -w_rate * (1 - qb) / (bb - qb)
        np.testing.assert_allclose(diag[0], -w_rate + slope, rtol=1e-12)

        def d_tot(scale):  # of the exact relation, the spectrum scaled: dD/dE_tot = dS_i/dE_i
            q = naive.qb_exact(scale * bb)
            return 0.25 * q * (m1 / m0) / (2 * math.pi) * hmax**2

        h = 1e-6
        derivative = -(d_tot(1 + h) - d_tot(1 - h)) / (2 * h * m0)
        exact_q = naive.qb_exact(bb)  # the formula with the exact Q_b against the difference
        assert -(m1 / m0) / math.pi * exact_q * (1 - exact_q) / (bb * (bb - exact_q)) == \
            pytest.approx(derivative, rel=1e-5)
        assert slope == pytest.approx(derivative, rel=0.01)  # SWAN's one-step Q_b: within 0.7 % of the exact one
    energy, state = one_node(depth=1.0, hs=3.0)  # saturated: Q_b = 1, no Newton term
    source, diag = BattjesJanssen1978()(energy, state)
    on = energy[0] > 0
    assert BattjesJanssen1978().fraction(energy, state)[0] == 1.0
    np.testing.assert_allclose(diag[0][on], source[0][on] / energy[0][on], rtol=1e-12)


def test_breaking_above_h_max_takes_swans_rate():
    """Where H_rms >= H_max (BB >= 1) SWAN 41.51's SSURF takes W = alpha sigma_01 / pi, the
    rate at BB = 1, so that D_tot grows with E (the bore formula alone would freeze D_tot at
    its Q_b = 1 value and let W fall as 1 / BB). Continuous at BB = 1."""
    for hrms_over_hmax in (1.0, 1.3, 2.0, 4.0):
        energy, state, source, diag, m0, m1, hmax, bb, qb = _breaking_node(hrms_over_hmax)
        assert bb >= 1.0 - 1e-9 and qb == 1.0
        w_rate = (m1 / m0) / math.pi
        np.testing.assert_allclose(source[0], -w_rate * energy[0], rtol=1e-9)
        np.testing.assert_allclose(diag[0], -w_rate, rtol=1e-9)  # SWAN's SbrD = 0
        # D_tot = W E_tot: proportional to the energy, BB times the bore formula's at Q_b = 1
        assert w_rate * m0 == pytest.approx(bb * 0.25 * (m1 / m0) / (2 * math.pi) * hmax**2, rel=1e-9)
    below = _breaking_node(0.99999)
    above = _breaking_node(1.00001)
    rate_below = below[2][0, 10, 0] / below[0][0, 10, 0]
    rate_above = above[2][0, 10, 0] / above[0][0, 10, 0]
    assert rate_below == pytest.approx(rate_above, rel=1e-3)


def test_breaking_nodes_do_not_alternate_from_step_to_step():
    """A 1:500 beach under a 2 m, 8 s sea, breaking and the limiter on, 10-minute steps (the
    sample storm's): with the Picard diagonal (Q_b held fixed, before 2026-12-18) Hs at the
    breaking nodes alternated between two states from step to step (second difference in time
    0.16 m at 1.2 m depth, measured); with SWAN's Newton diagonal it settles."""
    from hindcast.grid import Grid
    from hindcast.model import Model
    from hindcast.simulation import Simulation
    from hindcast.sources import SourceTerms
    from hindcast.sources.limiter import ActionLimiter
    from hindcast.spectral import SpectralGrid, jonswap

    sp = SpectralGrid(0.05, 0.6, 20, 24)
    dx = 200.0
    x = np.arange(0.0, 6000.0 + 0.5 * dx, dx)
    depth = 10.0 - x / 500.0
    grid = Grid.regular(x.size, 1, dx, dx, depth=depth[None, :], periodic_y=True)
    model = Model(grid, sp, physics=SourceTerms(breaking=BattjesJanssen1978(), limiter=ActionLimiter()),
                  boundary={"west": jonswap(sp, 2.0, 8.0, 0.0, spread_s=20.0)})
    sim = Simulation(model, 600.0, initial="zero")
    hs = []
    for _ in range(60):
        sim.step()
        hs.append(4.0 * np.sqrt(np.einsum("pfd,f->p", sim.energy, sp.dsigma) * sp.dtheta))
    late = np.array(hs[-10:])
    second = np.abs(late[2:] - 2.0 * late[1:-1] + late[:-2]).max()
    assert second < 1e-4  # 3.8e-6 measured
    wet = depth > 0
    assert np.all(late[-1][wet] <= 0.73 * depth[wet] * 1.05)


# --- limiter ---------------------------------------------------------------------------


def test_limiter_caps_at_a_tenth_of_phillips():
    energy, state = one_node(depth=30.0)
    cap = 0.1 * 8.1e-3 / (2 * state.k**3 * state.cg)
    delta = np.ascontiguousarray(np.zeros_like(energy))
    delta[0, :, 0] = 3.0 * cap[0]
    delta[0, :, 1] = -3.0 * cap[0]
    delta[0, :, 2] = 0.5 * cap[0]
    counts = limit_change(delta, state)
    np.testing.assert_allclose(delta[0, :, 0], cap[0], rtol=1e-12)
    np.testing.assert_allclose(delta[0, :, 1], -cap[0], rtol=1e-12)
    np.testing.assert_allclose(delta[0, :, 2], 0.5 * cap[0], rtol=1e-12)
    assert counts[0] == 2 * SIGMA.size
    np.testing.assert_allclose(ActionLimiter().maximum_change(state), cap, rtol=1e-12)


def test_limiter_on_the_new_spectrum_equals_the_limited_change():
    energy, state = one_node(depth=30.0)
    cap = 0.1 * 8.1e-3 / (2 * state.k**3 * state.cg)
    rng = np.random.default_rng(3)
    delta = np.ascontiguousarray(rng.uniform(-3.0, 3.0, energy.shape) * cap[:, :, None])
    start = np.ascontiguousarray(energy + 3.0 * cap[:, :, None])  # so start + delta >= 0
    new = start + delta
    counts = ActionLimiter().apply_to_step(new, start, state)
    limited = delta.copy()
    assert np.array_equal(limit_change(limited, state), counts)
    np.testing.assert_allclose(new, start + limited, rtol=1e-14, atol=0.0)
    assert 0 < counts[0] < delta.size
    with pytest.raises(ValueError, match="reference"):
        ActionLimiter().apply_to_step(new, start[:, :-1], state)


def test_limiter_lets_decreases_pass_where_breaking():
    energy, state = one_node(depth=30.0)
    cap = 0.1 * 8.1e-3 / (2 * state.k**3 * state.cg)
    delta = np.ascontiguousarray(np.broadcast_to(-3.0 * cap[:, :, None], energy.shape).copy())
    limit_change(delta, state, qb=np.array([1.0]), qb_threshold=0.5)
    np.testing.assert_allclose(delta[0, :, 0], -3.0 * cap[0], rtol=1e-12)


def test_breaking_fraction_and_swan_energy_cap():
    depth = 2.0
    energy, state = one_node(depth=depth, hs=3.5)  # E_tot ~ (3.5/4)^2 = 0.77 m^2 > (0.73 d)^2 / 4 = 0.53 m^2
    term = BattjesJanssen1978(hs_max_ratio=2.0)  # SWAN 41.51's SINTGRL
    m0 = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)[0]
    emax = 0.25 * (0.73 * depth) ** 2
    assert m0 > emax
    assert term.fraction(energy, state)[0] == 1.0
    capped = term.cap_energy(energy, state)
    assert capped[0]
    assert naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)[0] == pytest.approx(emax, rel=1e-12)
    small, small_state = one_node(depth=20.0, hs=0.5)
    before = small.copy()
    assert not term.cap_energy(small, small_state)[0]
    np.testing.assert_array_equal(small, before)
    assert term.fraction(small, small_state)[0] == 0.0


def test_default_energy_cap_holds_hs_to_gamma_d():
    # the default cap (WWM-III's): H_s = 4 sqrt(E_tot) <= gamma d, the spectrum's shape kept
    energy, state = one_node(depth=2.0, hs=1.8)  # above 0.73 x 2 = 1.46 m, below SWAN's 2.92 m
    shape = energy[0] / energy[0].sum()
    swan = energy.copy()
    assert not BattjesJanssen1978(hs_max_ratio=2.0).cap_energy(swan, state)[0]
    assert BattjesJanssen1978().cap_energy(energy, state)[0]
    m0 = naive.moments(energy[0].tolist(), SIGMA, state.k[0], state.dtheta)[0]
    assert 4.0 * math.sqrt(m0) == pytest.approx(0.73 * 2.0, rel=1e-12)
    np.testing.assert_allclose(energy[0] / energy[0].sum(), shape, rtol=1e-12)
    # a depth given apart from the state (the grid's, below SWAN's DEPMIN floor; 0 off the wet
    # nodes) is the one the cap takes
    shallow, shallow_state = one_node(depth=0.05, hs=0.05)
    BattjesJanssen1978().cap_energy(shallow, shallow_state, np.array([0.02]))
    m0 = naive.moments(shallow[0].tolist(), SIGMA, shallow_state.k[0], shallow_state.dtheta)[0]
    assert 4.0 * math.sqrt(m0) == pytest.approx(0.73 * 0.02, rel=1e-12)
    dry, dry_state = one_node(depth=1.0, hs=0.5)
    BattjesJanssen1978().cap_energy(dry, dry_state, np.array([0.0]))
    assert not dry.any()
    with pytest.raises(ValueError, match="depth has shape"):
        BattjesJanssen1978().cap_energy(dry, dry_state, np.array([1.0, 1.0]))
    with pytest.raises(ConfigError, match="hs_max_ratio"):
        BattjesJanssen1978(hs_max_ratio=0.0)
