"""The GEN3 ST6 terms (Hwang drag, Donelan et al. 2006 / Rogers et al. 2012 input with its
stress constraint, Rogers et al. 2012 whitecapping, Ardhuin et al. 2010 swell dissipation):
closed forms, limits, and the kernels against the plain loops of tests/naive_sources.py."""

import math

import naive_sources as naive
import numpy as np
import pytest

from hindcast.sources import Ardhuin2010Swell, Donelan2006, Rogers2012, SourceTerms, make_state
from hindcast.sources.wind import hwang_drag, hwang_friction_velocity
from wavebase.errors import ConfigError

FREQ = 0.04 * 1.1 ** np.arange(30)
SIGMA = 2 * np.pi * FREQ
THETA = np.deg2rad(np.arange(0.0, 360.0, 15.0))


def one_node(hs=2.0, tp=8.0, u10=15.0, depth=5000.0, mean_dir=0.0, wind_dir=0.0):
    state = make_state(SIGMA, THETA, [depth], u10, wind_dir, rho_air=1.28)
    energy = np.ascontiguousarray(naive.jonswap(SIGMA, THETA, hs=hs, tp=tp, mean_dir=mean_dir)[None])
    return energy, state


def test_hwang_drag_values_and_cap():
    # Hwang (2011) eq. 10 at 10 and 20 m/s (the tables' README: u* 0.402 and 0.916 m/s)
    assert hwang_drag(10.0) == pytest.approx(1.6128e-3, rel=1e-12)
    assert hwang_friction_velocity(10.0) == pytest.approx(0.4016, abs=1e-4)
    assert hwang_friction_velocity(20.0) == pytest.approx(0.916, abs=1e-3)
    # held at the value where the fit turns over, continuous there
    assert hwang_friction_velocity(60.0) == 2.026
    assert hwang_friction_velocity(50.33) == pytest.approx(2.026, abs=2e-3)


def test_st6_input_matches_the_plain_loops_with_and_without_the_stress_limit():
    for hs, u10 in ((0.2, 15.0), (4.0, 25.0), (1.0, 8.0)):
        energy, state = one_node(hs=hs, tp=6.0, u10=u10, wind_dir=0.3)
        source, diagonal = Donelan2006()(energy, state)
        ref, rate, red, _ = naive.wind_st6(energy[0].tolist(), SIGMA, THETA, state.k[0], state.cg[0], u10, 0.3)
        np.testing.assert_allclose(source[0], ref, rtol=1e-6, atol=1e-30)
        np.testing.assert_allclose(diagonal[0], rate, rtol=1e-6, atol=1e-30)
        assert np.all(diagonal >= 0.0)


def test_st6_input_holds_the_stress_at_rho_air_ustar_squared_when_it_binds():
    # a steep young sea under a strong wind: the unreduced input would carry more than the
    # total stress; reduced, wave-supported + viscous stress = rho_a u*^2
    energy, state = one_node(hs=3.0, tp=5.0, u10=25.0)
    _, _, red, tau = naive.wind_st6(energy[0].tolist(), SIGMA, THETA, state.k[0], state.cg[0], 25.0, 0.0)
    tau_max = 1.28 * hwang_friction_velocity(25.0) ** 2
    assert red > 0.0 and tau(0.0) > tau_max
    assert tau(red) == pytest.approx(tau_max, rel=1e-6)
    source, _ = Donelan2006()(energy, state)
    unreduced = naive.wind_st6(energy[0].tolist(), SIGMA, THETA, state.k[0], state.cg[0], 25.0, 0.0,
                               limit=False)
    assert np.all(source[0] <= np.asarray(unreduced[0]) * (1 + 1e-12))
    assert source[0].sum() < 0.9 * np.sum(unreduced[0])


def test_st6_input_is_zero_for_waves_at_or_faster_than_the_wind_and_against_it():
    energy, state = one_node(hs=1.0, tp=8.0, u10=10.0)
    source, _ = Donelan2006()(energy, state)
    c = SIGMA / state.k[0]
    fast = 32.0 * hwang_friction_velocity(10.0) <= c
    assert fast.any() and np.all(source[0][fast] == 0.0)
    against = np.cos(THETA) <= 0.0
    assert np.all(source[0][:, against] == 0.0)
    calm = make_state(SIGMA, THETA, [5000.0], 0.0, 0.0)
    assert np.all(Donelan2006()(energy, calm)[0] == 0.0)


def test_st6_linear_growth_stays_within_one_percent_of_the_stress():
    energy = np.zeros((1, SIGMA.size, THETA.size))
    state = make_state(SIGMA, THETA, [5000.0], 20.0, 0.0, rho_air=1.28)
    source, diagonal = Donelan2006(linear_growth=True)(energy, state)
    assert np.all(diagonal == 0.0) and source.max() > 0.0
    tau = 1025.0 * 9.81 * np.sum(source[0] * (state.k[0] / SIGMA * state.dsigma)[:, None]
                                 * np.cos(THETA)[None, :]) * state.dtheta
    assert tau <= 0.01 * 1.28 * hwang_friction_velocity(20.0) ** 2 * (1 + 1e-9)


def test_st6_whitecapping_matches_the_plain_loops_and_its_threshold():
    energy, state = one_node(hs=3.0, tp=7.0, depth=15.0)
    source, diagonal = Rogers2012()(energy, state)
    rate = naive.whitecapping_st6(energy[0].tolist(), SIGMA, state.k[0], state.cg[0], state.dtheta)
    np.testing.assert_allclose(-diagonal[0], np.repeat(np.asarray(rate)[:, None], THETA.size, 1), rtol=1e-10)
    np.testing.assert_allclose(source, diagonal * energy, rtol=1e-12)
    # below the saturation threshold nothing is dissipated; T2 never decreases with f
    weak, _ = one_node(hs=0.01, tp=7.0)
    assert np.all(Rogers2012()(weak, state)[0] == 0.0)
    two = Rogers2012(a1=0.0)(energy, state)[1][0, :, 0]
    assert np.all(np.diff(-two) >= -1e-18)


def test_st6_whitecapping_hand_value_one_band():
    # one band with B = 2 B_nt: Delta = 1 there and 0 elsewhere, so the band has T1 = a1 f
    # and (trapezoid in f) T2 = a2 (f_i - f_i-1) / 2; above it T2 = a2 (f_i+1 - f_i-1) / 2
    state = make_state(SIGMA, THETA, [5000.0])
    energy = np.zeros((1, SIGMA.size, THETA.size))
    i = 10
    energy[0, i, :] = 2 * 0.035**2 / (state.k[0, i] ** 3 * state.cg[0, i]) / (THETA.size * state.dtheta)
    _, diagonal = Rogers2012()(energy, state)
    assert np.all(diagonal[0, :i] == 0.0)
    assert -diagonal[0, i, 0] == pytest.approx(2.8e-6 * FREQ[i] + 3.5e-5 * 0.5 * (FREQ[i] - FREQ[i - 1]), rel=1e-9)
    assert -diagonal[0, i + 5, 3] == pytest.approx(3.5e-5 * 0.5 * (FREQ[i + 1] - FREQ[i - 1]), rel=1e-9)


@pytest.mark.parametrize("hs, turbulent", [(0.5, False), (6.0, True)])
def test_ardhuin_swell_dissipation_both_regimes(hs, turbulent):
    energy, state = one_node(hs=hs, tp=12.0, u10=8.0, wind_dir=0.5)
    source, diagonal = Ardhuin2010Swell()(energy, state)
    rate, was_turbulent = naive.swell_ardhuin(energy[0].tolist(), SIGMA, THETA, state.k[0], 8.0, 0.5)
    assert was_turbulent is turbulent
    np.testing.assert_allclose(-diagonal[0], rate, rtol=1e-10)
    np.testing.assert_allclose(source, diagonal * energy, rtol=1e-12)
    if not turbulent:
        # laminar: (rho_a/rho_w) C_dsv 2 k sqrt(2 nu sigma), in deep water ~ sigma^2.5
        r = -diagonal[0, :, 0]
        assert r[20] / r[10] == pytest.approx((SIGMA[20] / SIGMA[10]) ** 2.5, rel=1e-6)


def test_st6_package_and_its_pairing():
    st6 = SourceTerms.swan_gen3_st6()
    assert isinstance(st6.wind, Donelan2006) and isinstance(st6.whitecapping, Rogers2012)
    assert isinstance(st6.swell, Ardhuin2010Swell) and st6.wind.linear_growth is False
    from hindcast.sources import Komen1984, Komen1984Whitecapping

    with pytest.raises(ConfigError, match="ST6 wind input and whitecapping go together"):
        SourceTerms(wind=Donelan2006(), whitecapping=Komen1984Whitecapping())
    with pytest.raises(ConfigError, match="ST6 wind input and whitecapping go together"):
        SourceTerms(wind=Komen1984(), whitecapping=Rogers2012())
    for bad in (dict(windscaling=0.0), dict(linear_share=2.0)):
        with pytest.raises(ConfigError, match="Donelan2006"):
            Donelan2006(**bad)
    with pytest.raises(ConfigError, match="Rogers2012.p1"):
        Rogers2012(p1=0.0)
    with pytest.raises(ConfigError, match="Ardhuin2010Swell.nu_air"):
        Ardhuin2010Swell(nu_air=0.0)


def test_st6_terms_sum_without_nan_on_random_spectra():
    rng = np.random.default_rng(7)
    sigma = 2 * np.pi * 0.05 * 1.12 ** np.arange(14)
    theta = np.arange(12) * 2 * np.pi / 12
    state = make_state(sigma, theta, rng.uniform(3.0, 60.0, 5), rng.uniform(0.0, 60.0, 5),
                       rng.uniform(0, 2 * np.pi, 5))
    energy = np.ascontiguousarray(rng.uniform(0.0, 1.0, (5, 14, 12)) * (sigma[None, :, None] / sigma[0]) ** -4)
    energy[0] = 0.0
    source, diagonal = SourceTerms.swan_gen3_st6(wind=Donelan2006(linear_growth=True))(energy, state)
    assert np.all(np.isfinite(source)) and np.all(np.isfinite(diagonal))
    assert math.isfinite(float(source.sum()))
