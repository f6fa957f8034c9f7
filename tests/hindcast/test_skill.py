"""Skill statistics (hindcast.skill) against numbers computed by hand."""

import math

import numpy as np
import pandas as pd
import pytest

from hindcast import skill
from wavebase.errors import WavechainError

OBS = np.array([1.0, 2.0, 3.0, 4.0])
MOD = np.array([1.5, 2.0, 2.5, 5.0])  # errors +0.5, 0, -0.5, +1


def test_linear_statistics_by_hand():
    # bias = (0.5 + 0 - 0.5 + 1)/4 = 0.25; mse = (0.25 + 0 + 0.25 + 1)/4 = 0.375
    assert skill.bias(MOD, OBS) == pytest.approx(0.25)
    assert skill.rmse(MOD, OBS) == pytest.approx(math.sqrt(0.375))
    assert skill.scatter_index(MOD, OBS) == pytest.approx(math.sqrt(0.375) / 2.5)
    # Pearson: m - mean(m) = (-1.25, -0.75, -0.25, 2.25), o - mean(o) = (-1.5, -0.5, 0.5, 1.5)
    # cov sum = 1.875 + 0.375 - 0.125 + 3.375 = 5.5; sum dm^2 = 7.25, sum do^2 = 5
    assert skill.pearson_r(MOD, OBS) == pytest.approx(5.5 / math.sqrt(7.25 * 5.0))
    # Willmott: |m - 2.5| = (1, .5, 0, 2.5), |o - 2.5| = (1.5, .5, .5, 1.5)
    # denominator = 2.5^2 + 1^2 + 0.5^2 + 4^2 = 23.5; numerator = 1.5
    assert skill.willmott(MOD, OBS) == pytest.approx(1.0 - 1.5 / 23.5)


def test_perfect_model_and_nan_pairs_skipped():
    obs = np.array([0.8, 1.7, np.nan, 2.9, 2.2])
    mod = np.array([0.8, 1.7, 3.0, 2.9, np.nan])
    stats = skill.linear_stats(mod, obs)
    assert stats["n"] == 3
    assert stats["bias"] == 0.0 and stats["rmse"] == 0.0 and stats["si"] == 0.0
    assert stats["r"] == pytest.approx(1.0) and stats["willmott"] == 1.0
    with pytest.raises(WavechainError, match="differ in shape"):
        skill.bias(np.ones(3), np.ones(4))


def test_direction_wraps_359_vs_1():
    assert skill.wrap180(359.0 - 1.0) == pytest.approx(-2.0)
    assert skill.wrap180(180.0) == -180.0  # [-180, 180)
    stats = skill.direction_stats([359.0], [1.0])
    assert stats["bias"] == pytest.approx(-2.0) and stats["rmse"] == pytest.approx(2.0)
    stats = skill.direction_stats([1.0, 358.0], [359.0, 2.0])  # errors +2, -4
    assert stats["rmse"] == pytest.approx(math.sqrt((4 + 16) / 2))
    assert stats["bias"] == pytest.approx(-1.0, abs=1e-3)  # circular mean of +2 and -4
    assert math.isnan(stats["si"])


def test_circular_mean_and_correlation():
    assert skill.wrap180(skill.circular_mean([350.0, 10.0])) == pytest.approx(0.0, abs=1e-9)
    assert skill.circular_mean([90.0, 180.0]) == pytest.approx(135.0)
    obs = np.array([340.0, 355.0, 10.0, 30.0, 20.0])
    assert skill.circular_correlation(obs + 40.0, obs) == pytest.approx(1.0)  # rotation-invariant
    assert skill.circular_correlation(-obs, obs) == pytest.approx(-1.0)
    stats = skill.direction_stats(obs, obs)
    assert stats["bias"] == 0.0 and stats["rmse"] == 0.0 and stats["willmott"] == 1.0


def test_colocate_interp_nearest_and_spinup():
    mt = pd.date_range("2021-03-01T00:00", periods=25, freq="1h")
    model = pd.DataFrame({"hs": np.arange(25.0), "dir": np.where(np.arange(25) % 2, 350.0, 10.0)}, index=mt)
    ot = pd.to_datetime(["2021-02-28T23:30", "2021-03-01T05:30", "2021-03-01T12:15",
                         "2021-03-01T12:30", "2021-03-02T01:00"])
    obs = pd.DataFrame({"hs": [0.0, 5.5, 12.25, 12.5, 25.0], "dir": [0, 0, 0, 0, 0]}, index=ot)
    m, o = skill.colocate(model, obs, spinup="10h")
    assert list(o.index) == list(ot[2:4])  # before spin-up end and after the model end dropped
    np.testing.assert_allclose(m["hs"], [12.25, 12.5])
    # between 10 (12:00) and 350 (13:00) through the unit vector, never through 180:
    # at 12:15 atan2(0.75 sin 10 + 0.25 sin(-10), cos 10), at 12:30 exactly 0
    expected = [math.degrees(math.atan2(0.5 * math.sin(math.radians(10)), math.cos(math.radians(10)))), 0.0]
    np.testing.assert_allclose(skill.wrap180(m["dir"].to_numpy()), expected, atol=1e-9)
    m, o = skill.colocate(model["hs"], obs["hs"], method="nearest", tolerance="20min")
    assert list(o.index) == [ot[2]]  # 05:30 and 12:30 are 30 min from a model time
    np.testing.assert_allclose(m.loc[ot[2]], 12.0)
    with pytest.raises(WavechainError, match="no observation between"):
        skill.colocate(model, obs.iloc[:1], spinup="10h")


def test_nearest_tolerance_drops_far_observations():
    mt = pd.date_range("2021-03-01T00:00", periods=3, freq="1h")
    model = pd.Series([1.0, 2.0, 3.0], index=mt, name="hs")
    ot = pd.to_datetime(["2021-03-01T00:10", "2021-03-01T00:30", "2021-03-01T01:50"])
    obs = pd.Series([1.1, 1.5, 3.1], index=ot, name="hs")
    m, o = skill.colocate(model, obs, method="nearest", tolerance="15min")
    assert list(o.index) == [ot[0], ot[2]]
    np.testing.assert_allclose(m.to_numpy(), [1.0, 3.0])


def test_skill_table_csv_and_markdown(tmp_path):
    idx = pd.date_range("2021-03-01", periods=4, freq="1h")
    model = pd.DataFrame({"hs": MOD, "tp": [7.0, 8, 9, 10], "dir": [359.0, 1, 2, 3]}, index=idx)
    obs = pd.DataFrame({"hs": OBS, "tp": [7.0, 8, 9, 10], "dir": [1.0, 1, 2, 3], "tm02": 5.0}, index=idx)
    table = skill.compare_records(model, obs, site="MAZARA")
    assert list(table.columns) == ["site", "variable", "n", "bias", "rmse", "si", "r", "willmott"]
    assert list(table["variable"]) == ["hs", "tp", "dir"]
    hs = table.set_index("variable").loc["hs"]
    assert hs["n"] == 4 and hs["bias"] == pytest.approx(0.25) and hs["rmse"] == pytest.approx(math.sqrt(0.375))
    d = table.set_index("variable").loc["dir"]
    assert d["rmse"] == pytest.approx(1.0) and d["bias"] == pytest.approx(-0.5, abs=1e-3)  # errors -2, 0, 0, 0
    csv, md = skill.write_skill(table, tmp_path / "compare")
    back = pd.read_csv(csv)
    assert back.shape == (3, 8) and back.loc[0, "bias"] == pytest.approx(0.25)
    text = md.read_text()
    assert text.splitlines()[0] == "| site | variable | n | bias | rmse | si | r | willmott |"
    assert "| MAZARA | hs | 4 | 0.250 | 0.612 | 0.245 |" in text


def test_centred_means_by_hand():
    """Issue 17 item 5: buoy samples every 10 min reduced to hourly means centred on the hours."""
    t = pd.date_range("2019-11-12T00:00", "2019-11-12T02:50", freq="10min")
    hs = np.arange(t.size, dtype=float)  # 0, 1, ..., 17
    direction = np.where(np.arange(t.size) % 2 == 0, 350.0, 10.0)  # mean direction 0 (north)
    obs = pd.DataFrame({"hs": hs, "dir": direction}, index=t)
    obs.iloc[7, 0] = np.nan  # 01:10 missing: left out of its window
    hours = pd.date_range("2019-11-12T01:00", "2019-11-12T04:00", freq="1h")
    means = skill.centred_means(obs, hours, "1h")
    # 01:00 takes 00:30 .. 01:20 (samples 3..8 less 7), 02:00 takes 01:30 .. 02:20 (9..14),
    # 03:00 takes 02:30 .. 02:50 (15..17); 04:00 has no sample and is dropped
    assert list(means.index) == list(hours[:3])
    np.testing.assert_allclose(means["hs"], [np.mean([3, 4, 5, 6, 8]), np.mean(range(9, 15)), 16.0])
    # directions as the mean unit vector: 350/10 pairs give north; 10, 350, 10 give atan(sin 10 / (3 cos 10))
    third = np.rad2deg(np.arctan2(np.sin(np.deg2rad(10.0)), 3.0 * np.cos(np.deg2rad(10.0))))
    np.testing.assert_allclose((means["dir"] + 180.0) % 360.0 - 180.0, [0.0, 0.0, third], atol=1e-9)
    with pytest.raises(WavechainError, match="positive window"):
        skill.centred_means(obs, hours, "0s")
