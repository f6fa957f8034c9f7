"""The sample storm in data/sicily_storm: promised layouts, readable by our readers, and
regenerated identically by data/make_sample_storm.py."""

import tomllib
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import repo_scripts
import xarray as xr

from hindcast import boundary_forcing, buoys, forcing

DATA = Path(__file__).resolve().parents[2] / "data"
CASE = DATA / "sicily_storm"


def load_script():
    return repo_scripts.load_script("data/make_sample_storm.py")


@pytest.fixture(scope="module")
def case():
    with open(CASE / "case.toml", "rb") as fh:
        return tomllib.load(fh)


def test_files_named_by_the_case_exist_and_are_small(case):
    paths = [CASE / name for name in case["files"].values()]
    assert all(p.is_file() for p in paths)
    assert sum(p.stat().st_size for p in CASE.glob("*")) < 3 * 2**20  # a few MB at most


def test_era5_wind_raw_layout():
    with netCDF4.Dataset(CASE / "era5_wind.nc") as nc:
        assert nc["u10"].dimensions == ("valid_time", "latitude", "longitude")
        assert nc["u10"].dtype == np.int16 and nc["v10"].dtype == np.int16
        assert {"scale_factor", "add_offset", "_FillValue"} <= set(nc["u10"].ncattrs())
        lat, lon = nc["latitude"][:], nc["longitude"][:]
        assert np.all(np.diff(lat) < 0)  # descending
        assert np.allclose(np.diff(lon), 0.25) and np.allclose(np.diff(lat), -0.25)
        assert lon.min() >= 0.0  # 0..360 convention
        t = nc["valid_time"][:]
        assert np.allclose(np.diff(t), 3600.0) and t.size == 25
        assert nc["expver"].dimensions == ("valid_time",) and nc["number"].dimensions == ()


def test_wind_covers_case_period_and_region(case):
    wind = forcing.open_era5_wind(CASE / case["files"]["wind"])
    r = case["region"]
    lon, lat = np.meshgrid([r["lon_min"], r["lon_max"]], [r["lat_min"], r["lat_max"]])
    p = case["period"]
    out = forcing.wind_on_grid(wind, lon, lat, p["start"], p["end"], nan_policy="error")
    speed = np.hypot(out["u10"], out["v10"])
    assert 15.0 < float(speed.max()) < 25.0
    assert "msl" in wind  # the optional variable is read when present
    assert all(np.isfinite(wind[n].values).all() for n in ("u10", "v10", "msl"))  # packing never hits the fill


def test_dtm_layout_buoy_depth_and_coast(case):
    with netCDF4.Dataset(CASE / case["files"]["bathymetry"]) as nc:
        assert nc["elevation"].dimensions == ("lat", "lon")
        assert np.allclose(np.diff(nc["lon"][:]), 1 / 16)
    bathy = forcing.open_bathymetry(CASE / case["files"]["bathymetry"])
    assert bathy["depth"].attrs["datum"] == "LAT"
    point = case["output"]["points"][0]
    depth = forcing.depth_on_grid(bathy, np.array([[point["lon"]]]), np.array([[point["lat"]]]), nan_policy="error")
    assert depth[0, 0] == pytest.approx(85.0, abs=3.0)
    corner = forcing.depth_on_grid(bathy, np.array([[13.3, 11.9]]), np.array([[37.7, 36.7]]))
    assert corner[0, 0] < 0.0 < 300.0 < corner[0, 1]  # land in the NE corner, deep water SW


def test_buoy_copernicus_layout_and_qc(case):
    with netCDF4.Dataset(CASE / case["files"]["buoy"]) as nc:
        for name in ("VHM0", "VTPK", "VTM02", "VTM10", "VMDR"):
            assert nc[name].dimensions == ("TIME", "DEPTH") and f"{name}_QC" in nc.variables
        assert "SYNTHETIC" in nc.getncattr("source") and "not computed with wavechain" in nc.getncattr("source")
    rec = buoys.read_buoy(CASE / case["files"]["buoy"])
    assert rec.site == "MAZARA" and rec.depth == 85.0
    assert rec.data["hs"].notna().sum() == 46
    assert rec.dropped[("hs", "QC flag 4")] == 1 and rec.dropped[("hs", "missing")] == 2
    assert rec.data.index[0] == np.datetime64(case["period"]["start"])
    assert 3.5 < rec.data["hs"].max() < 6.0 and 270 < rec.data["dir"].median() < 330


def test_boundary_waves_layout(case):
    with netCDF4.Dataset(CASE / case["files"]["boundary"]) as nc:
        assert nc["swh"].dtype == np.int16 and np.all(np.diff(nc["latitude"][:]) < 0)
    waves = boundary_forcing.open_era5_waves(CASE / case["files"]["boundary"])
    assert np.isnan(waves["hs"].sel(lon=14.0, lat=38.0)).all()  # land-masked, as in ERA5
    r = case["region"]
    edge_lon = np.linspace(r["lon_min"], r["lon_max"], 20)
    out = boundary_forcing.boundary_parameters(waves, edge_lon, np.full(20, r["lat_min"]),
                                               waves["time"].values[::6])
    assert np.isfinite(out["hs"]).all() and float(out["hs"].max()) > 2.0


def test_parametric_growth_against_hand_numbers():
    """The script's CEM growth (through flume.parametric) with a steady 10 m/s wind on a 100 km fetch reaches the
    fetch-limited values: u*^2 = 1e-3 (1.1 + 0.35) 100 = 0.145 m2/s2, gX/u*^2 = 6.766e6,
    Hm0 = 4.13e-2 sqrt(6.766e6) 0.145 / 9.81 = 1.588 m, Tp = 0.651 (6.766e6)^(1/3)
    sqrt(0.145) / 9.81 = 4.78 s."""
    script = load_script()
    u = np.full((200, 1), 10.0)
    hs, tp = script.parametric_growth(u, np.full((200, 1), 270.0), lambda d: np.full(1, 100e3), 3600.0)
    assert hs[-1, 0] == pytest.approx(1.588, rel=1e-3) and tp[-1, 0] == pytest.approx(4.779, rel=1e-3)
    # duration-limited start: after 1 h the equivalent fetch is 5.23e-3 (g t/u*)^1.5 u*^2/g
    hs1, _ = script.parametric_growth(u[:1], np.full((1, 1), 270.0), lambda d: np.full(1, 1e9), 3600.0, history_s=0.0)
    ustar = np.sqrt(0.145)
    x = 5.23e-3 * (9.81 * 3600 / ustar) ** 1.5 * 0.145 / 9.81
    assert hs1[0, 0] == pytest.approx(4.13e-2 * np.sqrt(9.81 * x / 0.145) * 0.145 / 9.81, rel=1e-9)


def test_script_regenerates_identical_data(tmp_path):
    load_script().main(tmp_path)
    for name in ("era5_wind.nc", "emodnet_dtm.nc", "era5_waves.nc", "buoy_mazara.nc"):
        with xr.open_dataset(CASE / name) as a, xr.open_dataset(tmp_path / name) as b:
            xr.testing.assert_identical(a, b)


def test_case_grid_depth_wind_and_buoy_node(case):
    """The data-edge chain on the sample case: a 1 km UTM grid with a node on the buoy,
    depth from the DTM, wind rotated into grid axes, the buoy's node and depth. The case
    file ships coarsened (data/README.md); this checks the seed study's 1 km set-up."""
    g, r, p = case["grid"], case["region"], case["period"]
    point = case["output"]["points"][0]
    grid = buoys.grid_through_point(point["lon"], point["lat"], g["projection"],
                                    (r["lon_min"], r["lon_max"], r["lat_min"], r["lat_max"]), 1000.0, 1000.0)
    assert 120 < grid["lon"].shape[1] < 160 and 120 < grid["lon"].shape[0] < 160
    depth = forcing.depth_on_grid(forcing.open_bathymetry(CASE / case["files"]["bathymetry"]),
                                  grid["lon"], grid["lat"], method=g["depth"])
    assert 0.05 < np.mean(depth <= g["min_depth"]) < 0.3  # Sicily in the NE corner
    node = buoys.nearest_wet_node(grid["lon"], grid["lat"], depth, point["lon"], point["lat"], site=point["name"])
    assert node["distance_m"] < 1e-3 and node["depth"] == pytest.approx(85.0, abs=3.0)
    gamma = forcing.meridian_convergence(g["projection"], grid["lon"], grid["lat"])
    assert -2.5 < gamma.min() < gamma.max() < -0.5  # the box lies west of 15 E
    wind = forcing.wind_on_grid(forcing.open_era5_wind(CASE / case["files"]["wind"]), grid["lon"], grid["lat"],
                                p["start"], p["end"], convergence_deg=gamma)
    np.testing.assert_allclose(np.hypot(wind["ux"], wind["uy"]), np.hypot(wind["u10"], wind["v10"]), rtol=1e-12)
