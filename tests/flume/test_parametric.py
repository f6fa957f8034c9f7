"""flume.parametric: SPM 1984 / CEM 2002 parametric growth laws against worked values, their
limits (short-fetch exponents, fully developed caps, depth-limited asymptote), Kahma &
Calkoen (1992) and SWAN 41.51, and monotonicity."""

import csv
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from flume import parametric as pm

G = 9.81
SWAN = Path("/work/shared/reference/swan41.51")
if not SWAN.is_dir():
    SWAN = Path(__file__).resolve().parents[2] / ".." / "shared" / "reference" / "swan41.51"


def test_adjusted_wind_and_friction_velocity():
    assert pm.adjusted_wind_speed(10.0) == pytest.approx(0.71 * 10**1.23, rel=1e-14)
    assert pm.adjusted_wind_speed(20.0) == pytest.approx(28.283, rel=1e-4)
    fixed = 0.71 ** (-1 / 0.23)  # U_A = U at 4.43 m/s
    assert pm.adjusted_wind_speed(fixed) == pytest.approx(fixed, rel=1e-12)
    # CEM: C_D = 0.00145 at 10 m/s -> u* = 0.3808 m/s
    assert pm.friction_velocity(10.0) == pytest.approx(np.sqrt(1.45e-3) * 10, rel=1e-14)
    np.testing.assert_allclose(pm.adjusted_wind_speed([5.0, 10.0]), 0.71 * np.array([5.0, 10.0]) ** 1.23)


def test_spm_deep_worked_example():
    # A textbook application of SPM 1984 eqs. 3-33 to 3-38 (U_A = 15 m/s): fetch-limited at
    # F = 200 km, Hm0 = 3.42 m and Tp = 9.0 s; fully developed Hm0 = 5.58 m, Tp = 12.4 s,
    # reached at F = 529 km after 30.4 h.
    hm0, tp, _ = pm.spm_deep(15.0, 200e3)
    assert hm0 == pytest.approx(3.42, abs=0.01)
    assert tp == pytest.approx(9.0, abs=0.05)
    hm0, tp, t_full = pm.spm_deep(15.0, 1e8)
    assert hm0 == pytest.approx(0.2433 * 15**2 / G, rel=1e-12) == pytest.approx(5.58, abs=0.01)
    assert tp == pytest.approx(8.134 * 15 / G, rel=1e-12)
    assert t_full / 3600 == pytest.approx(30.4, abs=0.05)
    f_full = (0.2433 / 1.6e-3) ** 2 * 15**2 / G
    assert f_full / 1e3 == pytest.approx(529, abs=2)  # the worked value rounds 0.2433 to 0.243
    assert pm.spm_deep(15.0, 0.999 * f_full)[0] < 5.58 < pm.spm_deep(15.0, 1.001 * f_full)[0] + 1e-9
    # SPM's constants are consistent: Hm0 and Tp reach their caps at the same g F / U_A^2.
    x_h = (0.2433 / 1.6e-3) ** 2
    x_t = (8.134 / 0.2857) ** 3
    assert x_t == pytest.approx(x_h, rel=0.005)


@pytest.mark.parametrize("law", ["spm_deep", "cem_deep", "spm_shallow"])
def test_short_fetch_growth_exponents(law):
    fetch = np.array([100.0, 200.0])
    if law == "spm_deep":
        hm0, tp, t = pm.spm_deep(20.0, fetch)
    elif law == "cem_deep":
        hm0, tp, t = pm.cem_deep(0.8, fetch)
    else:  # the finite-depth forms in deep water at short fetch
        hm0, tp, t = pm.spm_shallow(20.0, fetch, 1e4)
    slope = lambda y: np.log(y[1] / y[0]) / np.log(2.0)  # noqa: E731
    assert slope(hm0) == pytest.approx(0.5, abs=1e-3)
    assert slope(tp) == pytest.approx(1.0 / 3.0, abs=1e-3)
    # and the needed duration grows as F^(2/3) (SPM eq. 3-35, CEM II-2-38); eq. 3-41 gives 7/9
    assert slope(t) == pytest.approx(7.0 / 9.0 if law == "spm_shallow" else 2.0 / 3.0, abs=3e-3)


def test_shallow_forms_tend_to_deep_forms_and_to_the_depth_limit():
    u_a = 20.0
    # small fetch, great depth: eqs. 3-39/3-40 reduce to eqs. 3-33/3-34
    h_sh, t_sh, _ = pm.spm_shallow(u_a, 50.0, 1e5)
    h_dp, t_dp, _ = pm.spm_deep(u_a, 50.0)
    assert h_sh == pytest.approx(h_dp, rel=1e-3)
    assert t_sh == pytest.approx(t_dp, rel=3e-3)  # 7.54 * 0.0379 = 0.2858 vs 0.2857
    # infinite fetch: the depth-limited asymptote 0.283 tanh(0.530 (g d / U_A^2)^(3/4))
    d = 5.0
    dd = G * d / u_a**2
    h_lim, t_lim, _ = pm.spm_shallow(u_a, 1e9, d)
    assert h_lim == pytest.approx(0.283 * np.tanh(0.530 * dd**0.75) * u_a**2 / G, rel=1e-12)
    assert t_lim == pytest.approx(7.54 * np.tanh(0.833 * dd**0.375) * u_a / G, rel=1e-12)


def test_fully_developed_caps_and_governing_condition():
    for method, h_cap, t_cap, scale in (
        ("spm", 0.2433, 8.134, pm.adjusted_wind_speed(15.0)),
        ("cem", 211.5, 239.8, pm.friction_velocity(15.0)),
    ):
        r = pm.parametric_hindcast(15.0, 1e8, method=method)
        assert r.governing == "fully developed"
        assert r.hs == pytest.approx(h_cap * scale**2 / G, rel=1e-12)
        assert r.tp == pytest.approx(t_cap * scale / G, rel=1e-12)
        assert r.wind_scale == pytest.approx(scale, rel=1e-14)
        short = pm.parametric_hindcast(15.0, 5e3, method=method)
        assert short.governing == "fetch" and short.fetch_effective == 5e3


@pytest.mark.parametrize("method", ["spm", "cem"])
def test_duration_limited_uses_the_equivalent_fetch(method):
    u10, fetch = 20.0, 300e3
    free = pm.parametric_hindcast(u10, fetch, method=method)
    t_min = free.duration_min
    # Just long enough: fetch-limited; a little shorter: duration-limited and continuous.
    long_enough = pm.parametric_hindcast(u10, fetch, duration=t_min * (1 + 1e-9), method=method)
    just_short = pm.parametric_hindcast(u10, fetch, duration=t_min * (1 - 1e-9), method=method)
    assert long_enough.governing == "fetch" and just_short.governing == "duration"
    assert just_short.hs == pytest.approx(free.hs, rel=1e-6)
    # Half the duration: the result is the fetch-limited one at the equivalent fetch, which
    # by SPM eq. 3-35 / CEM eq. II-2-38 needs exactly that duration.
    half = pm.parametric_hindcast(u10, fetch, duration=0.5 * t_min, method=method)
    assert half.governing == "duration" and half.fetch_effective < fetch
    again = pm.parametric_hindcast(u10, half.fetch_effective, method=method)
    assert again.hs == pytest.approx(half.hs, rel=1e-12)
    assert again.duration_min == pytest.approx(0.5 * t_min, rel=1e-9)
    if method == "spm":  # F_eq ~ t^(3/2)
        assert half.fetch_effective == pytest.approx(fetch * 0.5**1.5, rel=1e-9)


def test_depth_limits_spm_heights_and_cem_periods():
    deep = pm.parametric_hindcast(20.0, 200e3)
    shallow = pm.parametric_hindcast(20.0, 200e3, depth=5.0)
    assert shallow.governing == "depth"
    assert shallow.hs < 0.4 * deep.hs and shallow.tp < deep.tp
    u_a = pm.adjusted_wind_speed(20.0)
    h_lim = 0.283 * np.tanh(0.530 * (G * 5.0 / u_a**2) ** 0.75) * u_a**2 / G
    assert shallow.hs == pytest.approx(h_lim, rel=0.01)  # on the depth-limited asymptote
    cem = pm.parametric_hindcast(20.0, 200e3, depth=5.0, method="cem")
    assert cem.governing == "depth"
    assert cem.tp == pytest.approx(9.78 * np.sqrt(5.0 / G), rel=1e-12)
    assert cem.hs == pytest.approx(pm.parametric_hindcast(20.0, 200e3, method="cem").hs)


def kahma_calkoen_hm0(u10, fetch):
    """Kahma & Calkoen (1992): g^2 m0 / U10^4 = 5.2e-7 (g X / U10^2)^0.9."""
    m0 = 5.2e-7 * (G * fetch / u10**2) ** 0.9 * u10**4 / G**2
    return 4 * np.sqrt(m0)


def test_against_kahma_calkoen_1992():
    fetch = np.array([10e3, 20e3, 50e3, 100e3])
    kc = kahma_calkoen_hm0(10.0, fetch)
    spm = pm.parametric_hindcast(10.0, fetch).hs
    cem = pm.parametric_hindcast(10.0, fetch, method="cem").hs
    np.testing.assert_allclose(spm, kc, rtol=0.10)
    np.testing.assert_allclose(cem, kc, rtol=0.25)


def read_swan(name):
    with open(SWAN / name) as fh:
        rows = list(csv.DictReader(fh))
    return np.array([float(r["fetch_km"]) for r in rows]) * 1e3, np.array([float(r["Hm0_m"]) for r in rows])


@pytest.mark.skipif(not SWAN.is_dir(), reason="SWAN 41.51 reference tables not available")
def test_depth_limited_height_near_swan():
    # SWAN 41.51 (Komen physics, JONSWAP friction), U10 = 20 m/s over 5 m: Hs -> 1.70 m.
    fetch, hs = read_swan("c_U20_d5_fric.csv")
    long = fetch >= 50e3
    ours = pm.parametric_hindcast(20.0, fetch[long], depth=5.0).hs
    np.testing.assert_allclose(ours, hs[long], rtol=0.15)


@settings(max_examples=60, deadline=None)
@given(
    u10=st.floats(2.0, 40.0),
    fetch=st.floats(100.0, 5e6),
    duration=st.one_of(st.none(), st.floats(600.0, 3e5)),
    depth=st.one_of(st.none(), st.floats(0.5, 500.0)),
    method=st.sampled_from(["spm", "cem"]),
    factor=st.floats(1.01, 3.0),
)
# found by hypothesis: a duration just above the time to Hm0's cap, where Tp still grows
@example(u10=6.0, fetch=181468.0, duration=64854.0, depth=None, method="cem", factor=1.25)
def test_more_wind_fetch_time_or_depth_never_gives_smaller_waves(u10, fetch, duration, depth, method, factor):
    base = pm.parametric_hindcast(u10, fetch, duration, depth, method)
    assert base.hs > 0 and base.tp > 0
    assert base.governing in ("fetch", "duration", "fully developed", "depth")
    bigger = [
        pm.parametric_hindcast(u10 * factor, fetch, duration, depth, method),
        pm.parametric_hindcast(u10, fetch * factor, duration, depth, method),
    ]
    if duration is not None:
        bigger.append(pm.parametric_hindcast(u10, fetch, duration * factor, depth, method))
    if depth is not None:
        bigger.append(pm.parametric_hindcast(u10, fetch, duration, depth * factor, method))
    for r in bigger:
        assert r.hs >= base.hs * (1 - 1e-12)
        assert r.tp >= base.tp * (1 - 1e-12)


def test_arrays_broadcast():
    r = pm.parametric_hindcast(np.array([10.0, 20.0])[:, None], np.array([1e3, 1e4, 1e8]), depth=30.0)
    assert r.hs.shape == r.tp.shape == r.governing.shape == (2, 3)
    assert r.hs[1, 0] == pytest.approx(pm.parametric_hindcast(20.0, 1e3, depth=30.0).hs, rel=1e-14)
    assert r.governing[0, 0] == "fetch"


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="u10"):
        pm.parametric_hindcast(0.0, 1e4)
    with pytest.raises(ValueError, match="fetch"):
        pm.parametric_hindcast(10.0, -5.0)
    with pytest.raises(ValueError, match="duration"):
        pm.parametric_hindcast(10.0, 1e4, duration=0.0)
    with pytest.raises(ValueError, match="depth"):
        pm.parametric_hindcast(10.0, 1e4, depth=float("nan"))
    with pytest.raises(ValueError, match="method"):
        pm.parametric_hindcast(10.0, 1e4, method="smb")
    with pytest.raises(ValueError, match="u10"):
        pm.adjusted_wind_speed(-1.0)
