"""flume.wavemaker: Biésel transfer, regular and focused signals, linear propagation."""

import numpy as np
import pytest

from flume import spectra, wavemaker
from flume.waves import wavenumber
from wavebase.errors import ConfigError

LAB = dict(a=0.0061, f_min=0.32, f_max=0.96, n=32, h=0.7, x_f=11.104)  # docs/validation.md: the focused-impact flume


def naive_piston(kh):
    return 4 * np.sinh(kh) ** 2 / (np.sinh(2 * kh) + 2 * kh)


def naive_flap(kh):
    return 4 * np.sinh(kh) * (kh * np.sinh(kh) - np.cosh(kh) + 1) / (kh * (np.sinh(2 * kh) + 2 * kh))


def test_biesel_matches_textbook_forms_where_they_are_safe():
    kh = np.linspace(0.05, 20.0, 400)
    np.testing.assert_allclose(wavemaker.biesel_piston(kh), naive_piston(kh), rtol=1e-13)
    np.testing.assert_allclose(wavemaker.biesel_flap(kh), naive_flap(kh), rtol=1e-12)


@pytest.mark.parametrize("kh", [0.05, 0.3, 1.0, 2.0, 4.0])
def test_biesel_from_the_progressive_mode_projection_by_quadrature(kh):
    """Independent derivation: the paddle velocity profile f(z) (piston 1, flap 1 + z/h)
    projected on the progressive mode cosh k(z+h), with omega^2 = g k tanh kh, gives
    H/S = sinh kh * int f cosh k(z+h) dz / int cosh^2 k(z+h) dz (Dean & Dalrymple 1991,
    sec. 6.3); evaluated here by numerical quadrature, not by the closed forms."""
    from scipy.integrate import quad

    h = 1.0
    k = kh / h

    def projection(profile):
        num = quad(lambda z: profile(z) * np.cosh(k * (z + h)), -h, 0.0, epsabs=0, epsrel=1e-13)[0]
        den = quad(lambda z: np.cosh(k * (z + h)) ** 2, -h, 0.0, epsabs=0, epsrel=1e-13)[0]
        return np.sinh(kh) * num / den

    assert wavemaker.biesel_piston(kh) == pytest.approx(projection(lambda z: 1.0), rel=1e-11)
    assert wavemaker.biesel_flap(kh) == pytest.approx(projection(lambda z: 1.0 + z / h), rel=1e-10)


def test_biesel_shallow_limits():
    kh = np.array([1e-9, 1e-6, 1e-4])
    np.testing.assert_allclose(wavemaker.biesel_piston(kh), kh, rtol=1e-4)
    np.testing.assert_allclose(wavemaker.biesel_flap(kh), kh / 2, rtol=1e-4)
    assert wavemaker.biesel_piston(0.0) == 0.0 and wavemaker.biesel_flap(0.0) == 0.0


def test_biesel_deep_limits_without_overflow():
    kh = np.array([50.0, 800.0, 1e6, np.inf])
    with np.errstate(all="raise"):
        piston = wavemaker.biesel_piston(kh)
        flap = wavemaker.biesel_flap(kh)
    np.testing.assert_allclose(piston, 2.0, rtol=1e-15)
    # flap: H/S = 2 (kh - 1)/kh + O(e^-2kh)
    np.testing.assert_allclose(flap[:3], 2 * (kh[:3] - 1) / kh[:3], rtol=1e-14)
    assert flap[3] == 2.0


def test_biesel_is_monotonic_and_flap_below_piston():
    kh = np.linspace(1e-3, 10, 1000)
    p, f = wavemaker.biesel_piston(kh), wavemaker.biesel_flap(kh)
    assert np.all(np.diff(p) > 0) and np.all(np.diff(f) > 0)
    assert np.all(f < p)


def test_biesel_rejects_negative_kh():
    with pytest.raises(ValueError, match="kh"):
        wavemaker.biesel_piston(-1.0)


@pytest.mark.parametrize("ramp", ["exponential", "cosine", None])
def test_regular_realised_h_over_s_equals_biesel(ramp):
    H, T, h = 0.08, 1.6, 0.7
    ds = wavemaker.regular(H, T, h, duration=90.0, dt=0.01, ramp=ramp)
    kh = wavenumber(1 / T, h) * h
    assert ds.attrs["kh"] == pytest.approx(kh, rel=1e-12)
    assert ds.attrs["stroke"] == pytest.approx(H / naive_piston(kh), rel=1e-12)
    assert abs(ds.attrs["realised_H_over_S"] - naive_piston(kh)) < 1e-6
    assert ds.attrs["realised_H"] == pytest.approx(H, rel=1e-6)


def test_short_regular_records_still_report_what_they_realise():
    # 30 s of 2 s waves: the exponential ramp (T_r = T) is never within 1e-7 of 1 four
    # periods from the ramp-down, so the measurement falls back to a looser window
    ds = wavemaker.regular(0.1, 2.0, 1.0, duration=30.0, dt=0.01)
    assert 1e-5 < ds.attrs["realised_envelope_tolerance"] < 1e-3
    lo, hi = ds.attrs["realised_window_start"], ds.attrs["realised_window_end"]
    assert hi - lo >= 2.0 - 0.011
    assert ds.attrs["realised_H_over_S"] == pytest.approx(ds.attrs["H_over_S"], rel=1e-4)
    assert ds.attrs["realised_H"] == pytest.approx(0.1, rel=1e-3)
    too_short = wavemaker.regular(0.1, 2.0, 1.0, duration=15.0, dt=0.01)
    assert np.isnan(too_short.attrs["realised_H_over_S"])


def test_regular_exponential_ramp_is_the_design_closed_form():
    H, T, h = 0.1, 2.0, 1.0
    ds = wavemaker.regular(H, T, h, duration=30.0, dt=0.01, ramp="exponential", ramp_down=False)
    t, w, s = ds.time.values, 2 * np.pi / T, ds.attrs["stroke"]
    e = np.exp(-t / T)
    np.testing.assert_allclose(ds.x, s / 2 * np.sin(w * t) * (1 - e), atol=1e-15)
    u = s / 2 * w * np.cos(w * t) * (1 - e) + s / 2 * np.sin(w * t) * e / T
    np.testing.assert_allclose(ds.u, u, atol=1e-14)
    assert ds.x[0] == 0.0 and ds.u[0] == 0.0


@pytest.mark.parametrize("ramp", ["exponential", "cosine"])
def test_velocity_and_acceleration_are_derivatives_of_x(ramp):
    dt, T = 0.001, 1.5
    ds = wavemaker.regular(0.1, T, 0.7, duration=40.0, dt=dt, ramp=ramp)
    t, x, u, a = ds.time.values, ds.x.values, ds.u.values, ds.a.values
    # Central differences of the analytic series are off by (w dt)^2/6 = 3e-6 of the
    # amplitude, so 2e-5 is tight. The half-cosine tapers make a jump in acceleration where
    # they end (r'' jumps), so a is compared away from those instants.
    tr = ds.attrs["ramp_time"]
    edges = [0.0, tr, t[-1] - (3 * tr if ramp == "exponential" else tr), t[-1]]
    if ramp == "exponential":
        edges[1] = 0.0
    away = np.all([np.abs(t - e) > 2.5 * dt for e in edges], axis=0)[1:-1]
    du = (x[2:] - x[:-2]) / (2 * dt)
    da = (u[2:] - u[:-2]) / (2 * dt)
    assert np.max(np.abs(du - u[1:-1])) < 2e-5 * np.abs(u).max()
    assert np.max(np.abs(da - a[1:-1])[away]) < 2e-5 * np.abs(a).max()
    # the paddle ends at rest
    assert abs(x[-1]) < 1e-15 and abs(u[-1]) < 1e-15


def test_regular_attributes_record_inputs():
    ds = wavemaker.regular(0.05, 1.2, 0.5, duration=20.0, dt=0.02, ramp="cosine", ramp_time=4.0)
    for key, value in dict(H=0.05, T=1.2, h=0.5, dt=0.02, ramp="cosine", ramp_time=4.0).items():
        assert ds.attrs[key] == value
    assert ds.x.attrs["units"] == "m" and ds.u.attrs["units"] == "m s-1" and ds.a.attrs["units"] == "m s-2"
    assert ds.time.attrs["units"] == "s"


@pytest.mark.parametrize("bad", [dict(H=-0.1), dict(T=0.0), dict(h=float("nan")), dict(ramp="linear"),
                                 dict(dt=1.0), dict(duration=0.01)])
def test_regular_rejects_bad_input_naming_the_parameter(bad):
    kwargs = dict(H=0.1, T=2.0, h=1.0, duration=30.0, dt=0.01) | bad
    name = next(iter(bad))
    with pytest.raises(ConfigError, match=name):
        wavemaker.regular(**kwargs)


def test_propagation_of_a_regular_wave_gives_the_dispersion_phase():
    H, T, h, dist = 0.1, 2.0, 1.0, 7.3
    ds = wavemaker.regular(H, T, h, duration=200.0, dt=0.01, ramp="cosine", ramp_time=6.0)
    eta = wavemaker.propagate_linear(ds, h, np.array([0.0, dist]))
    t = ds.time.values
    k, w = wavenumber(1 / T, h), 2 * np.pi / T
    sel = (t > 100) & (t < 140)
    # eta = (H/2) cos(w t - k x), in phase with the paddle velocity at x = 0
    for i, xx in enumerate([0.0, dist]):
        np.testing.assert_allclose(eta.values[i, sel], H / 2 * np.cos(w * t[sel] - k * xx), atol=1e-6 * H)


def test_propagation_from_velocity_equals_that_from_displacement_for_a_signal_at_rest_at_both_ends():
    ds = wavemaker.focused(**LAB, t_f=25.0, duration=35.0, dt=0.01)
    from_u = wavemaker.propagate_linear(ds, LAB["h"], np.array([0.0, LAB["x_f"]]))
    from_x = wavemaker.propagate_linear(ds.drop_vars("u"), LAB["h"], np.array([0.0, LAB["x_f"]]))
    np.testing.assert_allclose(from_u.values, from_x.values, atol=1e-5 * LAB["n"] * LAB["a"])


def test_small_solitary_wave_propagates_as_one_crest_without_spurious_waves():
    """The paddle ends a stroke away from where it starts: propagating x (a step) would make
    spurious waves; propagating u does not. Linear long waves: eta = h u / c at the paddle."""
    H, h = 0.01, 0.7
    ds = wavemaker.solitary(H, h)
    t = ds.time.values
    eta = wavemaker.propagate_linear(ds, h, np.array([0.0, 3.0, 10.0])).values
    for row in eta:
        assert row.max() == pytest.approx(H, rel=0.02)
        assert row.min() > -1e-3 * H
    # the crest travels at about the long-wave speed sqrt(g (h + H)) (linear dispersion slows it a little)
    t_peak = t[np.argmax(eta, axis=1)]
    speed = (10.0 - 3.0) / (t_peak[2] - t_peak[1])
    assert speed == pytest.approx(np.sqrt(9.81 * (h + H)), rel=0.05)
    before = t < t_peak[2] - ds.attrs["duration_of_motion"]  # ahead of the whole hump
    assert np.abs(eta[2, before]).max() < 1e-3 * H


def test_lab_focused_case_gives_crest_n_a_at_focus():
    """The lab focused case (docs/validation.md): crest N a_i = 0.1952 m at x_f = 11.104 m, t_f, within 0.2 %.

    The 0.2 % covers what the paddle really does and a pure sum would not: the 1 s cosine
    tapers at the ends, which trim the earliest, slowest components' far tails."""
    t_f = 25.0
    ds = wavemaker.focused(**LAB, t_f=t_f, duration=35.0, dt=0.01)
    eta = wavemaker.propagate_linear(ds, LAB["h"], LAB["x_f"])
    crest = LAB["n"] * LAB["a"]
    i = int(np.argmax(eta.values))
    assert eta.time.values[i] == pytest.approx(t_f, abs=0.011)
    assert eta.values[i] == pytest.approx(crest, rel=2e-3)
    # the group is focused: 2 s either side the elevation is well below the crest
    far = np.abs(eta.time.values - t_f) > 2.0
    assert np.abs(eta.values[far]).max() < 0.5 * crest
    # and the paddle starts from rest
    assert ds.x.values[0] == 0.0 and ds.u.values[0] == 0.0
    # the signal records what it realises
    assert ds.attrs["realised_crest"] == pytest.approx(eta.values[i], rel=1e-12)
    assert ds.attrs["realised_crest_time"] == pytest.approx(eta.time.values[i])


def test_focus_too_early_for_the_slowest_component_warns():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the lab case focuses within 1 %: no warning
        wavemaker.focused(**LAB, t_f=25.0, duration=35.0, dt=0.01)
    # cg(0.96 Hz, 0.7 m) = 0.85 m/s: 13 s to reach x_f, so t_f = 8 s cannot focus
    with pytest.warns(wavemaker.FocusWarning, match=r"-4\d\.\d % from n a = 0.1952 m.*t_f >= 14.1 s"):
        ds = wavemaker.focused(**LAB, t_f=8.0, duration=40.0, dt=0.01)
    assert ds.attrs["realised_crest"] < 0.6 * ds.attrs["target_crest"]


def test_focused_components_and_stroke():
    ds = wavemaker.focused(**LAB, t_f=25.0, duration=35.0, dt=0.01)
    f = ds.component_frequency.values
    np.testing.assert_allclose(f, np.linspace(0.32, 0.96, 32))
    kh = wavenumber(f, 0.7) * 0.7
    np.testing.assert_allclose(ds.component_paddle_amplitude, 0.0061 / naive_piston(kh), rtol=1e-12)
    assert ds.attrs["target_crest"] == pytest.approx(32 * 0.0061)
    assert ds.attrs["stroke"] == pytest.approx(ds.x.max() - ds.x.min())


def test_ramp_none_string_is_no_ramp_and_duration_is_rounded_to_whole_steps():
    a = wavemaker.regular(0.05, 1.5, 0.7, 30.0, 0.01, ramp="none")
    b = wavemaker.regular(0.05, 1.5, 0.7, 30.0, 0.01, ramp=None)
    np.testing.assert_array_equal(a.x.values, b.x.values)
    # no ramp: the paddle starts at full amplitude, x = (S/2) sin(w t)
    np.testing.assert_allclose(a.x.values, a.attrs["stroke"] / 2 * np.sin(2 * np.pi / 1.5 * a.time.values),
                               atol=1e-15)
    c = wavemaker.regular(0.05, 1.5, 0.7, 30.004, 0.01, ramp="Cosine")
    assert c.sizes["time"] == 3001 and c.attrs["duration"] == pytest.approx(30.0) and c.attrs["ramp"] == "cosine"


@pytest.mark.parametrize("bad,name", [(dict(f_min=1.0), "f_min"), (dict(n=1), "n"), (dict(t_f=100.0), "t_f"),
                                      (dict(a=0.0), "a"), (dict(n="many"), "n"), (dict(n=32.5), "n"),
                                      (dict(a=float("nan")), "a")])
def test_focused_rejects_bad_input(bad, name):
    kwargs = dict(LAB, t_f=25.0, duration=35.0, dt=0.01) | bad
    with pytest.raises(ConfigError, match=name):
        wavemaker.focused(**kwargs)


def _ursell_module():
    from repo_scripts import load_script

    return load_script("benchmarks/ursell_table.py")


def test_ursell_style_regular_waves_realise_biesel():
    """Regular piston waves at h = 1 m over the kh range of Ursell, Dean & Yu (1960).

    NOTE: the paper's eight measured (kh, H/S) pairs are NOT used here: the design notes do not
    list them and they could not be found in the sources searched, so rather than invent
    them this test runs benchmarks/ursell_table.py's derivation (L, T, S, H from kh at
    h = 1 m) on its illustrative kh grid and checks what the issue asks of every one: the
    realised H/S of the signal equals Biésel to 1e-6. With the real pairs, pass them to
    ``python benchmarks/ursell_table.py --cases FILE``.
    """
    ursell = _ursell_module()
    for kh in ursell.ILLUSTRATIVE_KH:
        row = ursell.derive_case(kh)
        assert row["kh_signal"] == pytest.approx(kh, rel=1e-12)  # T from dispersion gives back kh
        assert row["L"] == pytest.approx(2 * np.pi / kh)
        assert row["H"] / row["L"] == pytest.approx(ursell.STEEPNESS)
        assert abs(row["H_over_S_realised"] - naive_piston(kh)) < 1e-6


def test_newwave_crest_and_shape_follow_the_spectrum():
    """NewWave (Tromans et al. 1991): the linear crest at the focus is A, the component
    amplitudes are A S(f_i) / sum S, and the focused elevation is the spectrum's
    autocorrelation: symmetric in time about t_f, with the first trough depth of
    the normalised autocorrelation of a JONSWAP spectrum."""
    h, x_f, t_f, A = 0.7, 5.0, 20.0, 0.08
    ds = wavemaker.newwave("jonswap", A, h, x_f, t_f, duration=40.0, dt=0.01, hm0=0.1, tp=1.5, n=96,
                           f_min=0.3, f_max=2.0)
    assert ds.attrs["signal"] == "newwave"
    assert ds.attrs["realised_crest"] == pytest.approx(A, rel=5e-3)
    assert ds.attrs["realised_crest_time"] == pytest.approx(t_f, abs=0.02)
    a_i = ds["component_wave_amplitude"].values
    f = ds["component_frequency"].values
    S = spectra.jonswap(f, 0.1, 1.5)
    np.testing.assert_allclose(a_i, A * S / S.sum(), rtol=1e-12)
    eta = wavemaker.propagate_linear(ds, h, x_f).values
    t = ds["time"].values
    i0 = int(np.argmin(np.abs(t - t_f)))
    # symmetric about the focus (linear NewWave is even in t - t_f)
    np.testing.assert_allclose(eta[i0 - 150:i0 + 150], eta[i0 + 150:i0 - 150:-1], atol=2e-3 * A)
    # autocorrelation of S: rho(tau) = sum S cos(w tau) / sum S; its first minimum
    tau = np.linspace(0.0, 1.5, 1501)
    rho = (S[None, :] * np.cos(2 * np.pi * f[None, :] * tau[:, None])).sum(axis=1) / S.sum()
    trough = A * rho.min()
    assert eta[i0:i0 + 150].min() == pytest.approx(trough, abs=0.01 * A)


def test_newwave_bad_input():
    with pytest.raises(ConfigError, match="crest"):
        wavemaker.newwave("jonswap", -0.1, 0.7, 5.0, 20.0, 40.0, 0.01, hm0=0.1, tp=1.5)
    with pytest.raises(ConfigError, match="no energy"):
        wavemaker.newwave((np.array([0.1, 0.2, 0.3]), np.array([0.0, 1.0, 0.0])), 0.1, 0.7, 5.0, 20.0, 40.0,
                          0.01, f_min=1.0, f_max=2.0)


def test_focus_time_in_deep_water_is_the_slowest_components_travel_time_with_margins():
    # deep water: cg = g / (4 pi f), so t_f = ramp + 1.2 x_f 4 pi f_max / g + tp / 2
    g = 9.81
    t_f = wavemaker.focus_time(10.0, 50.0, 1.5, 0.4, 1.0, g)
    assert t_f == pytest.approx(0.4 + 1.2 * 10.0 * 4 * np.pi * 1.5 / g + 0.5, rel=1e-9)
    with pytest.raises(ConfigError, match="x_f"):
        wavemaker.focus_time(-1.0, 50.0, 1.5, 0.4, 1.0)
