"""hindcast with sources: regression against SWAN 41.51 growth tables (a coarse subset by
default, every table under ``-m slow``), Kahma & Calkoen (1992), duration-limited growth
and Battjes-Janssen saturation on a beach."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from repo_scripts import load_script

from hindcast.idealised import duration_limited, fetch_limited, shoaling
from hindcast.sources import BattjesJanssen1978

REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "swan41.51"
needs_tables = pytest.mark.skipif(not REFERENCE.is_dir(), reason="SWAN reference tables not found")


def _table(name, max_fetch=None):
    t = pd.read_csv(REFERENCE / f"{name}.csv")
    return t if max_fetch is None else t[t.fetch_km <= max_fetch]


def _check(ds, table, tol=0.10):
    hs_err = ds.hs.values / table.Hm0_m.values - 1.0
    # ours is the parabola-refined peak: compare with SWAN's smoothed peak period (TPS)
    tp_err = ds.tp.values / table.Tp_smooth_tps_s.values - 1.0
    assert np.all(np.abs(hs_err) <= tol), f"Hs errors {np.round(hs_err, 3)}"
    assert np.all(np.abs(tp_err) <= tol), f"Tp errors {np.round(tp_err, 3)}"


#: The default suite's subset of the SWAN 41.51 tables (GEN3 KOMEN, and GEN3 WESTHUYSEN for
#: the ``westh_`` ones): short fetches, 24 h at SWAN's 30 min. With the default physics our
#: largest differences from SWAN there are 4.6 % in Hs (a_U10_sector, 1 km) and 1.0 % in Tp;
#: the bound is 6 %. These runs are sensitive to round-off through the DIA's default
#: (Patankar) diagonal: a 1e-15 relative change of U10 moves Hs by up to 0.4 % and Tp by up
#: to 0.5 % after 24 h, 1e-12 by 0.8 % and 1.5 % (the perturbation grows about twofold a step
#: until the limiter bounds it), as much as a 10 % change of Cnl4 does. With the DIA's
#: Jacobian diagonal the same runs settle (1e-12 stays 3e-12) within 4.3 % of SWAN, so the
#: drift guard below runs them that way: each Hs and Tp within GUARD of ``hs``, ``tp``, the
#: values this code gives (2026-12-18, on SWAN's direction bins, ``reference_spectral_grid``;
#: the three half-plane rows re-recorded the same day for the DIA's sector wrap, SWAN's).
#: `test_a_ten_percent_change_of_a_source_constant_is_caught` shows that a 10 % change of
#: Cds, lambda or Cnl4 either way moves some value by more than 1 %.
#: A change meant to move these numbers records the new values and says why in its commit.
SUBSET = {
    "a_U20_sector": dict(u10=20.0, depth=5000.0, sector=(-90, 90), friction=False, max_km=10,
                         hs=[0.6953, 0.9546, 1.4743, 2.0104], tp=[2.7522, 3.2211, 3.976, 4.7958]),
    "a_U10_sector": dict(u10=10.0, depth=5000.0, sector=(-90, 90), friction=False, max_km=10,
                         hs=[0.2908, 0.3862, 0.5654, 0.7423], tp=[1.968, 2.2281, 2.7124, 3.25]),
    "c_U20_d5_fric": dict(u10=20.0, depth=5.0, sector=None, friction=True, max_km=20,
                          hs=[0.6791, 0.8978, 1.2534, 1.5416, 1.6752], tp=[2.6793, 3.044, 3.6413, 4.3561, 4.93]),
    "westh_a_U20_sector": dict(u10=20.0, depth=5000.0, sector=(-90, 90), friction=False, max_km=10,
                               hs=[0.8813, 1.0838, 1.4297, 1.8087], tp=[3.1694, 3.5502, 4.1837, 4.7751]),
    "westh_c_U20_d20_fric": dict(u10=20.0, depth=20.0, sector=None, friction=True, max_km=20,
                                 hs=[0.8905, 1.0933, 1.4196, 1.801, 2.3166],
                                 tp=[3.1765, 3.524, 4.1884, 4.7516, 5.5408]),
}
GUARD = 0.005  # relative; the recorded values carry 4 decimals (<= 0.02 % rounding)


def _package(name):
    """The slots a GEN3 WESTHUYSEN table replaces."""
    if not name.startswith("westh_"):
        return {}
    from hindcast.sources import Westhuysen2007, Yan1987

    return {"wind": Yan1987(), "whitecapping": Westhuysen2007()}


def _subset_run(name, **physics):
    c = SUBSET[name]
    table = _table(name, c["max_km"])
    ds = fetch_limited(c["u10"], c["depth"], table.fetch_km.values, sector=c["sector"], friction=c["friction"],
                       max_hours=24, **{**_package(name), **physics})
    return ds, table


def _settled(**physics):
    """The drift guard's physics: the DIA with its Jacobian diagonal unless given."""
    from hindcast.sources import DIA

    return {"quadruplets": DIA(implicit="jacobian"), **physics}


def _drift(ds, name):
    c = SUBSET[name]
    return max(np.max(np.abs(ds.hs.values / c["hs"] - 1.0)), np.max(np.abs(ds.tp.values / c["tp"] - 1.0)))


@needs_tables
@pytest.mark.parametrize("name", list(SUBSET))
def test_swan_subset_within_6_percent(name):
    ds, table = _subset_run(name)
    _check(ds, table, tol=0.06)
    if name == "c_U20_d5_fric":
        # depth-limited: Hs/d about 0.34 at 5 m
        assert ds.hs.values[-1] / 5.0 == pytest.approx(0.34, abs=0.03)


@needs_tables
@pytest.mark.parametrize("name", list(SUBSET))
def test_swan_subset_stays_on_its_recorded_values(name):
    ds, table = _subset_run(name, **_settled())
    _check(ds, table, tol=0.06)
    assert _drift(ds, name) <= GUARD, (np.round(ds.hs.values, 4), np.round(ds.tp.values, 4))


@needs_tables
@pytest.mark.parametrize("change", ["cds*1.1", "cds*0.9", "lambda_*1.1", "lambda_*0.9", "cnl4*1.1", "cnl4*0.9"])
def test_a_ten_percent_change_of_a_source_constant_is_caught(change):
    from hindcast.sources import DIA, Komen1984Whitecapping, Westhuysen2007

    key, factor = change.split("*")
    drifts = []
    for name in SUBSET:
        if key == "cds":
            term = Westhuysen2007 if name.startswith("westh_") else Komen1984Whitecapping
            physics = _settled(whitecapping=term(cds=term().cds * float(factor)))
        else:
            physics = _settled(quadruplets=DIA(implicit="jacobian", **{key: getattr(DIA(), key) * float(factor)}))
        drifts.append(_drift(_subset_run(name, **physics)[0], name))
    assert max(drifts) > 2 * GUARD, drifts


def test_duration_limited_growth_is_monotone_and_bounded():
    ds = duration_limited(20.0, 5000.0, [1.0, 3.0, 6.0, 12.0])
    hs = ds.hs.values
    assert np.all(np.diff(hs) > 0) and np.all(np.diff(ds.tp.values) > 0)
    # never above the fully developed Pierson-Moskowitz sea, g Hs / U^2 = 0.21 (8.6 m)
    assert hs[-1] < 0.21 * 20.0**2 / 9.81
    with pytest.raises(ValueError, match="hours"):
        duration_limited(20.0, 5000.0, [-1.0])


def test_battjes_janssen_saturates_on_a_beach():
    # Battjes & Janssen alone, under SWAN's loose cap (H_s <= 2 gamma d)
    ds = shoaling(4.0, 1.0 / 50.0, 8.0, 2.0, breaking=BattjesJanssen1978(hs_max_ratio=2.0))
    depth, hs = ds.depth.values, ds.hs.values
    wet = depth > 0.3  # the last cells before the shoreline are a few cm of water
    hrms = hs[wet] / np.sqrt(2.0)
    # Battjes & Janssen: H_rms never exceeds H_max = gamma d (gamma = 0.73) ...
    assert np.all(hrms <= 0.73 * depth[wet] * 1.01)
    # ... and in the inner surf zone it rides close to it (saturation), while Hs falls
    inner = depth[wet] < 0.6
    assert np.all(hrms[inner] / (0.73 * depth[wet][inner]) > 0.8)
    assert hs[wet][-1] < 0.2 * hs[0]
    # next to the shoreline H_rms passes H_max (BB > 1), where SWAN's rate alpha sigma_01 / pi
    # keeps dissipating in proportion to E: from 0.2 m to 0.05 m depth Hs falls by 43 % (by
    # 16 % with the bore formula's W ~ 1 / BB there, which left Hs/d at 1.9 at 0.1 m)
    at = [int(np.argmin(np.abs(depth - d))) for d in (0.2, 0.05)]
    assert hs[at[1]] < 0.7 * hs[at[0]]
    # but no finite rate holds E = F / c_g down as c_g -> 0: Hs/d passes 0.73 from 1.4 m
    # depth in, and SWAN's cap is what stops it next to the shoreline
    ratio = hs[depth > 0] / depth[depth > 0]
    assert ratio.max() == pytest.approx(1.46, rel=1e-6)
    assert 0.75 < ratio[np.argmin(np.abs(depth[depth > 0] - 1.0))] < 0.8
    unbroken = shoaling(4.0, 1.0 / 50.0, 8.0, 2.0)
    assert np.all(unbroken.hs.values[wet] >= hs[wet] - 1e-9)
    assert unbroken.hs.values[wet][-1] > hs[0]
    # the default cap holds every wet node to H_s <= gamma d, down to the last centimetre
    # (below SWAN's DEPMIN floor too: the cap takes the grid's depth); seaward of where
    # Battjes & Janssen alone passes it (1.4 m), nothing changes
    capped = shoaling(4.0, 1.0 / 50.0, 8.0, 2.0, breaking=BattjesJanssen1978())
    hs_c = capped.hs.values
    assert np.all(hs_c[depth > 0] <= 0.73 * depth[depth > 0] * (1.0 + 1e-9))
    inner = (depth > 0) & (depth < 0.9)
    np.testing.assert_allclose(hs_c[inner], 0.73 * depth[inner], rtol=1e-6)
    offshore = depth > 1.5
    np.testing.assert_allclose(hs_c[offshore], hs[offshore], rtol=1e-4)


def _growth_module():
    return load_script("benchmarks/hindcast_growth_curves.py")


def test_an_unsettled_swan_row_is_compared_with_our_range():
    """The benchmark's rule for a row where SWAN had not settled and ours swings: SWAN's value
    against the range of ours (0 inside it, else the relative distance to the nearer end)."""
    off = _growth_module()._off_envelope(np.array([1.0, 2.0, 3.0]), np.array([1.1, 1.5, 2.0]),
                                         np.array([1.2, 2.5, 2.5]))
    np.testing.assert_allclose(off, [0.1, 0.0, 2.5 / 3.0 - 1.0])


@pytest.mark.slow
@needs_tables
@pytest.mark.parametrize("name", [
    "a_U10_deep_96h", "a_U20_deep_96h", "a_U10_sector", "a_U20_sector", "b_U10_full", "b_U20_full",
    "c_U20_d20_fric", "c_U20_d20_nofric", "c_U20_d5_fric", "c_U20_d5_nofric",
    "westh_a_U10_sector", "westh_a_U20_sector", "westh_a_U10_deep_96h", "westh_a_U20_deep_96h",
    "westh_c_U20_d20_fric",
    "st6_a_U10_sector", "st6_a_U20_sector", "st6_a_U10_deep_96h", "st6_a_U20_deep_96h", "st6_c_U20_d20_fric",
])
def test_full_swan_tables(name):
    mod = _growth_module()
    result, _, _ = mod.run_case(name)
    checked = result[result.checked]
    assert np.all(np.abs(checked.hs_err) <= 0.10), checked.to_string()
    # where SWAN's row has not settled, against the range of ours over the last 48 h (the
    # benchmark's run_case)
    assert np.all(np.abs(checked.tp_err) <= 0.10), checked.to_string()
    if name == "a_U10_deep_96h":
        sel = (result.fetch_km >= 10) & (result.fetch_km <= 100)
        kc = mod.kahma_calkoen_hs(10.0, result.fetch_km[sel])
        assert np.all(np.abs(result.hs[sel] / kc - 1.0) <= 0.25)


def test_idealised_api_names_units_and_unknown_physics_keys():
    # The names outside checkers call (issue 3): coordinates, variables, units; a physics
    # key that is not a source-term slot is a ConfigError naming it and the valid ones.
    from wavebase.errors import ConfigError

    with pytest.raises(ConfigError, match=r"unknown slot\(s\) \['cds2'\].*'wind'"):
        fetch_limited(10.0, 5000.0, [1.0], cds2=2.36e-5)
    with pytest.raises(ConfigError, match=r"unknown slot\(s\) \['foo'\]"):
        duration_limited(20.0, 5000.0, [1.0], foo=1)
    with pytest.raises(ConfigError, match=r"shoaling: unknown source-term slot\(s\) \['baz'\].*'breaking'"):
        shoaling(20.0, 1 / 50, 8.0, 1.0, baz=3)
    with pytest.raises(ValueError, match="domain_km: expected at least the longest fetch"):
        fetch_limited(10.0, 5000.0, [1.0, 5.0], domain_km=2.0)
    with pytest.raises(ValueError, match="envelope_hours: expected a duration >= 0 h"):
        fetch_limited(10.0, 5000.0, [1.0], envelope_hours=-1.0)
    # the range over the last hours of a growing sea: the last value is its top
    growing = fetch_limited(10.0, 5000.0, [1.0, 2.0], dx_km=1.0, max_hours=3.0, envelope_hours=1.0)
    assert np.all(growing.hs_min.values < growing.hs_max.values)
    np.testing.assert_array_equal(growing.hs_max.values, growing.hs.values)
    assert not growing.hs_swing.values.any()  # a drift, not a swing
    assert growing.tp_min.attrs == {"units": "s", "hours": 1.0}
    # a strip longer than the fetches asked for: output still only at those fetches
    long_strip = fetch_limited(10.0, 5000.0, 3.0, dx_km=1.0, domain_km=8.0, max_hours=6.0)
    assert list(long_strip.fetch_km.values) == [1.0, 2.0, 3.0] and long_strip.fetch_km.attrs["units"] == "km"
    assert {long_strip[k].attrs["units"] for k in ("hs", "tp", "tm01")} == {"m", "s"}
    ds = shoaling(20.0, 1 / 50, 8.0, 1.0)
    assert ds.hs.dims == ("x",) and ds.x.attrs["units"] == "m"
    assert {k: ds[k].attrs["units"] for k in ("depth", "hs", "tp", "tm01")} == \
        {"depth": "m", "hs": "m", "tp": "s", "tm01": "s"}
    assert ds.hs.values[0] == pytest.approx(1.0, rel=0.01) and abs(ds.tp.values[0] - 8.0) < 0.3
