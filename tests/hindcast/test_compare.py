"""wavechain compare: co-location after spin-up, skill table, figures, bad input."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from hindcast import buoys
from hindcast.compare import compare_run
from wavebase.errors import WavechainError
from wavechain.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "sicily_storm"
REDUCED = ["--dx", "8000", "--hours", "4", "--set", "spectral.nfreq=20", "--set", "spectral.ndir=18"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "run"
    assert main(["hindcast", str(DATA / "case.toml"), "--out", str(out), *REDUCED]) == 0
    return out


def test_compare_cli_writes_table_markdown_and_figures(run_dir, capsys):
    assert main(["compare", str(run_dir), str(DATA / "buoy_mazara.nc"), "--spinup", "1"]) == 0
    out = capsys.readouterr().out
    assert "| MAZARA | hs |" in out
    folder = run_dir / "compare" / "MAZARA"
    table = pd.read_csv(folder / "skill.csv")
    assert list(table.columns) == ["site", "variable", "n", "bias", "rmse", "si", "r", "willmott"]
    assert list(table["variable"]) == ["hs", "tp", "tm02", "dir"] and set(table["site"]) == {"MAZARA"}
    # buoy every 30 min, hours 1..4 after spin-up: 7 records less those flagged (one VMDR jump)
    obs = buoys.read_buoy(DATA / "buoy_mazara.nc").data.loc["2019-11-12T01:00":"2019-11-12T04:00"]
    assert list(table["n"]) == [int(obs[v].notna().sum()) for v in ("hs", "tp", "tm02", "dir")]
    assert table["n"].min() >= 6
    assert (folder / "skill.md").read_text().startswith("| site | variable | n |")
    for name in ("timeseries", "scatter_qq", "hs_map_peak", "spectrum_polar"):
        png = folder / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


def test_skill_numbers_follow_from_the_files(run_dir):
    """bias and RMSE of Hs recomputed by hand from points.nc and the buoy record."""
    result = compare_run(run_dir, DATA / "buoy_mazara.nc", spinup_s=3600.0, figures=False)
    points = xr.open_dataset(run_dir / "points.nc").sel(site="MAZARA")
    obs = buoys.read_buoy(DATA / "buoy_mazara.nc").data["hs"].dropna()
    t_model = points["time"].values.astype("int64")
    obs = obs[(obs.index >= pd.Timestamp("2019-11-12T01:00")) & (obs.index <= pd.Timestamp(points["time"].values[-1]))]
    model = np.interp(obs.index.values.astype("int64"), t_model, points["hs"].values)
    row = result.table.set_index("variable").loc["hs"]
    assert row["n"] == obs.size
    assert row["bias"] == pytest.approx(np.mean(model - obs.values), rel=1e-9)
    assert row["rmse"] == pytest.approx(np.sqrt(np.mean((model - obs.values) ** 2)), rel=1e-9)
    # the peak for the figures lies after the spin-up
    assert result.peak_time >= np.datetime64("2019-11-12T01:00")


def test_default_spinup_comes_from_the_case(run_dir, capsys):
    """The sample case's 10 h spin-up is longer than this 4 h run: nothing to score."""
    rc = main(["compare", str(run_dir), str(DATA / "buoy_mazara.nc")])
    err = capsys.readouterr().err
    assert rc == 2 and "no observation between 2019-11-12 10:00:00 (after spin-up)" in err


def test_bad_buoy_and_run_folder(run_dir, tmp_path, capsys):
    flagged = tmp_path / "flagged.nc"
    with xr.open_dataset(DATA / "buoy_mazara.nc", mask_and_scale=False) as ds:
        ds = ds.load()
    for name in ("VHM0", "VTPK", "VTM02", "VTM10", "VMDR"):
        ds[f"{name}_QC"][:] = 4
    ds.to_netcdf(flagged)
    rc = main(["compare", str(run_dir), str(flagged), "--spinup", "1"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("wavechain compare: error:") and "\n" not in err
    with pytest.raises(WavechainError, match="case file not found"):
        compare_run(tmp_path, DATA / "buoy_mazara.nc")
    with pytest.raises(WavechainError, match="--site NOWHERE"):
        compare_run(run_dir, DATA / "buoy_mazara.nc", spinup_s=3600.0, site="NOWHERE", figures=False)


def test_spinup_takes_the_same_durations_as_hindcast(run_dir, capsys):
    """compare --spinup reads 1, 1h, 60m and 3600s alike (hindcast --spinup parses the same way)."""
    from hindcast.case import parse_duration

    tables = []
    for text in ("1", "1h", "60m", "3600s"):
        assert parse_duration(text, "--spinup", "h") == 3600.0
        assert main(["compare", str(run_dir), str(DATA / "buoy_mazara.nc"), "--spinup", text]) == 0
        tables.append(pd.read_csv(run_dir / "compare" / "MAZARA" / "skill.csv"))
    for t in tables[1:]:
        pd.testing.assert_frame_equal(t, tables[0])
    assert parse_duration("2d", "--spinup", "h") == 2 * 86400.0
    assert main(["compare", str(run_dir), str(DATA / "buoy_mazara.nc"), "--spinup", "ten hours"]) == 2
    assert "--spinup: expected a duration like 2d, 12h, 30m, 600s or a plain number of hours" in capsys.readouterr().err


def test_a_buoy_far_from_the_model_node_is_refused_unless_asked(run_dir, tmp_path, capsys):
    """Issue 14 item 6: a buoy 0.3 deg (~27 km) east of the node is more than two 8 km cells
    away: refused with the distance; --max-distance scores it anyway."""
    moved = tmp_path / "moved.nc"
    with xr.open_dataset(DATA / "buoy_mazara.nc", mask_and_scale=False) as ds:
        ds = ds.load()
    ds["LONGITUDE"].values[:] = ds["LONGITUDE"].values + 0.3
    ds.to_netcdf(moved)
    rc = main(["compare", str(run_dir), str(moved), "--spinup", "1"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "\n" not in err and "km from the model node of site MAZARA" in err
    assert "more than 16.0 km (2 grid cells)" in err and "--max-distance" in err
    assert main(["compare", str(run_dir), str(moved), "--spinup", "1", "--max-distance", "inf"]) == 0
    assert main(["compare", str(run_dir), str(moved), "--max-distance", "-5"]) == 2


def test_two_buoys_leave_two_result_folders(run_dir, tmp_path):
    """Issue 17 item 5: scoring a second buoy keeps the first one's scores."""
    other = tmp_path / "other.nc"
    with xr.open_dataset(DATA / "buoy_mazara.nc", mask_and_scale=False) as ds:
        ds = ds.load()
    ds.attrs["platform_code"] = "TWIN"
    ds.attrs["site"] = "TWIN"
    ds.to_netcdf(other)
    from hindcast.buoys import read_buoy

    twin = read_buoy(other).site
    compare_run(run_dir, DATA / "buoy_mazara.nc", spinup_s=3600.0, figures=False)
    compare_run(run_dir, other, spinup_s=3600.0, site="MAZARA", figures=False)
    assert twin != "MAZARA", "the copy must carry another buoy name"
    assert (run_dir / "compare" / "MAZARA" / "skill.csv").is_file()
    assert (run_dir / "compare" / twin / "skill.csv").is_file()


def test_compare_refuses_results_of_another_case(run_dir, tmp_path, capsys):
    """Issue 14, item 2: results stamped (attribute case_sha1) with another case than the
    folder's case.toml are not scored."""
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    assert xr.open_dataset(copy / "points.nc").attrs["case_sha1"]
    case = copy / "case.toml"
    case.write_text(case.read_text().replace("gamma = 3.3", "gamma = 2.0"))
    assert main(["compare", str(copy), str(DATA / "buoy_mazara.nc")]) == 2
    assert "made by another case than case.toml" in capsys.readouterr().err


def test_buoy_is_scored_as_centred_means_with_the_window_stated(run_dir, tmp_path):
    """Issue 17 item 5: the buoy reduced to means over windows centred on the model output
    times (default the output interval), or raw samples with --buoy-window 0."""
    import shutil

    copy = tmp_path / "run"
    shutil.copytree(run_dir, copy)
    wide = compare_run(copy, DATA / "buoy_mazara.nc", spinup_s=3600.0, figures=False, buoy_window_s=3600.0)
    raw = compare_run(copy, DATA / "buoy_mazara.nc", spinup_s=3600.0, figures=False, buoy_window_s=0.0)
    hs_wide = wide.table.set_index("variable").loc["hs"]
    hs_raw = raw.table.set_index("variable").loc["hs"]
    model_times = xr.open_dataset(copy / "points.nc")["time"].values
    after = model_times[model_times >= np.datetime64("2019-11-12T01:00")]
    assert hs_wide["n"] == after.size  # one mean per model time
    assert hs_wide["bias"] != hs_raw["bias"]  # 60 min windows average two 30 min samples
    assert "60 min windows centred" in wide.markdown and "Raw buoy samples" in raw.markdown
    assert "Raw buoy samples" in (raw.folder / "skill.md").read_text()
    with pytest.raises(WavechainError, match="--buoy-window: expected a window >= 0 s"):
        compare_run(copy, DATA / "buoy_mazara.nc", spinup_s=3600.0, figures=False, buoy_window_s=-60.0)


def test_compare_wind_scores_the_forcing_against_the_anemometer(run_dir, capsys):
    """Issue 17 item 5, --wind: the sample buoy's anemometer (4 m, DEPH -4) reduced to 10 m
    against the run's ERA5 forcing wind; table, note and figures in compare/MAZARA/wind/. The
    synthetic anemometer is the storm's 10 m wind taken down by a 0.11 power law with 6 %
    noise, so the log-profile reduction brings it back within a few per cent (bias well under
    1 m/s of a 6-18 m/s wind) and the speeds correlate."""
    assert main(["compare", str(run_dir), str(DATA / "buoy_mazara.nc"), "--spinup", "1", "--wind"]) == 0
    out = capsys.readouterr().out
    assert "| MAZARA | wspd |" in out and "| MAZARA | wdir |" in out
    folder = run_dir / "compare" / "MAZARA" / "wind"
    table = pd.read_csv(folder / "skill.csv").set_index("variable")
    assert list(table.index) == ["wspd", "wdir"] and table["n"].min() >= 3
    assert abs(table.loc["wspd", "bias"]) < 1.0 and table.loc["wspd", "rmse"] < 2.0
    assert abs(table.loc["wdir", "bias"]) < 15.0 and np.isnan(table.loc["wdir", "si"])
    note = (folder / "skill.md").read_text()
    assert "anemometer at 4 m (from the file)" in note and "neutral log profile, Charnock 0.011" in note
    for name in ("timeseries", "scatter"):
        assert (folder / f"{name}.png").stat().st_size > 10_000
    # the wave scores are still where they were
    assert (run_dir / "compare" / "MAZARA" / "skill.csv").is_file()


def test_compare_wind_needs_an_anemometer_and_its_height(run_dir, tmp_path, capsys):
    from hindcast.compare import compare_wind

    rec = buoys.read_buoy(DATA / "buoy_mazara.nc")
    csv = tmp_path / "MAZARA.csv"  # CSV states no height
    rec.data.reset_index().to_csv(csv, index=False, date_format="%Y-%m-%dT%H:%M:%SZ")
    with pytest.raises(WavechainError, match="states no anemometer height; give it with --anemometer-height"):
        compare_wind(run_dir, csv, spinup_s=3600.0, figures=False)
    given = compare_wind(run_dir, csv, height=4.0, profile="power", spinup_s=3600.0, figures=False)
    assert "anemometer at 4 m (given)" in given.markdown and "power law" in given.markdown
    assert main(["compare", str(run_dir), str(csv), "--spinup", "1", "--wind", "--anemometer-height", "0.1"]) == 2
    assert "anemometer height: expected 0.5-100 m" in capsys.readouterr().err
    waves_only = tmp_path / "waves.csv"
    rec.data.drop(columns=["wspd", "wdir"]).reset_index().to_csv(waves_only, index=False,
                                                                 date_format="%Y-%m-%dT%H:%M:%SZ")
    with pytest.raises(WavechainError, match="no anemometer wind"):
        compare_wind(run_dir, waves_only, height=4.0, figures=False)
