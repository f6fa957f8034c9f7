"""Buoy readers (Copernicus in-situ, NDBC stdmet, CSV) and co-location on the grid."""

import logging

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from pyproj import Transformer

from hindcast import buoys
from wavebase.errors import WavechainError

TIMES = pd.date_range("2021-03-01T00:00", periods=8, freq="30min")


def copernicus_file(path, hs_qc=None, with_fill=True):
    n = TIMES.size
    hs = np.linspace(1.0, 2.4, n)
    qc = np.ones(n, "int8") if hs_qc is None else np.asarray(hs_qc, "int8")
    if with_fill:
        hs[3] = np.nan  # written as _FillValue, flagged 9 as in real files
        qc[3] = 9
    tp = np.full(n, 7.5)
    vmdr = np.full(n, 280.0)
    tp_qc = np.ones(n, "int8")
    tp_qc[5] = 2  # probably good: kept
    ds = xr.Dataset(
        {"VHM0": (("TIME", "DEPTH"), hs[:, None], {"units": "m"}),
         "VHM0_QC": (("TIME", "DEPTH"), qc[:, None], {"flag_values": np.arange(10, dtype="int8")}),
         "VTPK": (("TIME", "DEPTH"), tp[:, None], {"units": "s"}),
         "VTPK_QC": (("TIME", "DEPTH"), tp_qc[:, None]),
         "VTM02": (("TIME", "DEPTH"), (tp * 0.78)[:, None], {"units": "s"}),
         "VTM02_QC": (("TIME", "DEPTH"), np.ones((n, 1), "int8")),
         "VMDR": (("TIME", "DEPTH"), vmdr[:, None], {"units": "degree"}),
         "VMDR_QC": (("TIME", "DEPTH"), np.ones((n, 1), "int8")),
         "TIME_QC": ("TIME", np.ones(n, "int8")),
         "LATITUDE": ("TIME", np.full(n, 37.52)), "LONGITUDE": ("TIME", np.full(n, 12.53))},
        coords={"TIME": TIMES.values}, attrs={"platform_code": "MAZARA", "bottom_depth": "85"})
    enc = {v: {"_FillValue": np.float32(9.96921e36)} for v in ("VHM0", "VTPK", "VTM02", "VMDR")}
    enc["TIME"] = {"units": "days since 1950-01-01T00:00:00Z", "dtype": "float64"}
    ds.to_netcdf(path, encoding=enc)
    return path


def test_copernicus_qc_kept_dropped_and_counted(tmp_path, caplog):
    qc = [1, 1, 4, 9, 1, 3, 2, 1]  # one bad (4), one correctable-bad (3), one probably good (2)
    path = copernicus_file(tmp_path / "MO_TS_MAZARA.nc", hs_qc=qc)
    with caplog.at_level(logging.INFO, logger="hindcast.buoys"):
        rec = buoys.read_buoy(path)
    assert rec.layout == "Copernicus in-situ" and rec.site == "MAZARA"
    assert (rec.lon, rec.lat, rec.depth) == (pytest.approx(12.53), pytest.approx(37.52), 85.0)
    assert list(rec.data.columns) == ["hs", "tp", "tm02", "dir"]
    assert rec.data["hs"].notna().sum() == 5
    assert rec.dropped[("hs", "missing")] == 1
    assert rec.dropped[("hs", "QC flag 4")] == 1 and rec.dropped[("hs", "QC flag 3")] == 1
    assert rec.data["tp"].notna().sum() == 8  # QC 2 kept by default
    assert rec.data.index.dtype == "datetime64[ns]" and rec.data.index[0] == TIMES[0]
    assert "hs: 5 kept; dropped 1 QC flag 3, 1 QC flag 4, 1 missing" in caplog.text
    strict = buoys.read_copernicus(path, keep_qc=(1,))
    assert strict.data["hs"].notna().sum() == 4 and strict.data["tp"].notna().sum() == 7
    ds = rec.to_xarray()
    assert ds["dir"].attrs["standard_name"] == "sea_surface_wave_from_direction"


def test_copernicus_all_flagged_is_an_error(tmp_path):
    path = copernicus_file(tmp_path / "flagged.nc", hs_qc=[4] * 8)
    with pytest.raises(WavechainError, match=r"flagged\.nc: no valid significant wave height left "
                                             r"\(7 QC flag 4, 1 missing\); expected at least one good value"):
        buoys.read_buoy(path)


def test_copernicus_missing_vhm0(tmp_path):
    path = copernicus_file(tmp_path / "c.nc")
    bad = tmp_path / "novhm0.nc"
    xr.open_dataset(path).drop_vars(["VHM0", "VHM0_QC"]).to_netcdf(bad)
    with pytest.raises(WavechainError, match=r"novhm0\.nc: no wave height; expected VHM0 \(or VAVH\)"):
        buoys.read_buoy(bad)


def test_copernicus_vavh_and_vtza_stand_in_for_vhm0_and_vtm02(tmp_path, caplog):
    # some Copernicus in-situ files carry only the zero-crossing statistics: H1/3 (VAVH) and
    # Tz (VTZA); they are read as hs and tm02, with their QC flags, and the reader says so
    path = copernicus_file(tmp_path / "c.nc", hs_qc=[1, 1, 4, 9, 1, 1, 1, 1])
    with xr.open_dataset(path) as full:
        ds = full.load()
    only = ds.rename({"VHM0": "VAVH", "VHM0_QC": "VAVH_QC", "VTM02": "VTZA", "VTM02_QC": "VTZA_QC"})
    zc = tmp_path / "MO_TS_zero_crossing.nc"
    only.to_netcdf(zc)
    with caplog.at_level(logging.INFO, logger="hindcast.buoys"):
        rec = buoys.read_buoy(zc)
    spectral = buoys.read_buoy(path)
    assert "no VHM0; VAVH read as hs" in caplog.text and "no VTM02; VTZA read as tm02" in caplog.text
    np.testing.assert_array_equal(rec.data["hs"].values, spectral.data["hs"].values)
    np.testing.assert_array_equal(rec.data["tm02"].values, spectral.data["tm02"].values)
    assert rec.dropped[("hs", "QC flag 4")] == 1
    # where VHM0 is there, it wins over VAVH
    both = ds.assign(VAVH=ds["VHM0"] * 0.95)
    both.to_netcdf(tmp_path / "both.nc")
    np.testing.assert_array_equal(buoys.read_buoy(tmp_path / "both.nc").data["hs"].values,
                                  spectral.data["hs"].values)


NDBC_TEXT = """#YY  MM DD hh mm WDIR WSPD GST  WVHT   DPD   APD MWD   PRES  ATMP  WTMP  DEWP  VIS PTDY  TIDE
#yr  mo dy hr mn degT m/s  m/s     m   sec   sec degT   hPa  degC  degC  degC  nmi  hPa    ft
2021 03 01 00 00 270  8.0 10.0  1.20  7.00  5.10 275 1013.0  15.0  16.0  10.0 99.0 -0.5 99.00
2021 03 01 00 30 270  8.5 10.5 99.00 99.00 99.00 999 1013.1  15.0  16.0  10.0 99.0 -0.5 99.00
2021 03 01 01 00 275  9.0 11.0  1.40  7.50 99.00 999 1013.2  15.1  16.0  10.1 99.0 -0.4 99.00
2021 03 01 01 30 280  9.5 11.5  1.55    MM  5.60 285 1013.3  15.1  16.0  10.1 99.0 -0.4 99.00
"""


def test_ndbc_stdmet_missing_99_999(tmp_path):
    path = tmp_path / "42001h2021.txt"
    path.write_text(NDBC_TEXT)
    rec = buoys.read_buoy(path, lon=-89.6, lat=25.9)
    assert rec.layout == "NDBC stdmet"
    # the 00:30 record has no wave value (its wind is kept, with NaN waves)
    waves = rec.data.dropna(subset=["hs", "tp", "tm02", "dir"], how="all")
    np.testing.assert_allclose(waves["hs"].values, [1.2, 1.4, 1.55])
    np.testing.assert_allclose(waves["tp"].values, [7.0, 7.5, np.nan])
    np.testing.assert_allclose(waves["tm02"].values, [5.1, np.nan, 5.6])
    np.testing.assert_allclose(waves["dir"].values, [275, np.nan, 285])
    assert rec.dropped[("hs", "missing (99/999/MM)")] == 1
    assert rec.dropped[("tp", "missing (99/999/MM)")] == 2
    assert rec.dropped[("dir", "missing (99/999/MM)")] == 2
    assert waves.index[2] == pd.Timestamp("2021-03-01T01:30")
    old = tmp_path / "old.txt"  # pre-2005 header: 4-column time, no minutes
    old.write_text("YYYY MM DD hh WD   WSPD GST  WVHT  DPD   APD  MWD  BAR    ATMP  WTMP  DEWP  VIS\n"
                   "1998 01 01 00 270  8.0 10.0  1.20  7.00  5.10 275 1013.0  15.0  16.0  10.0 99.0\n")
    assert buoys.read_ndbc(old).data.index[0] == pd.Timestamp("1998-01-01T00:00")


def test_csv_layout_and_bad_columns(tmp_path):
    path = tmp_path / "buoy.csv"
    path.write_text("time,hs,tp,tm02,dir\n2021-03-01T00:00Z,1.0,7,5.4,350\n"
                    "2021-03-01T01:00+01:00,1.1,,5.5,370\n2021-03-01T01:00Z,-1,7.2,5.6,10\n")
    rec = buoys.read_buoy(path, site="S1", lon=12.5, lat=37.5)
    # the +01:00 time is 00:00 UTC: a duplicate of the first, dropped; 370 deg is out of range
    assert rec.data.index.tolist() == [pd.Timestamp("2021-03-01T00:00"), pd.Timestamp("2021-03-01T01:00")]
    assert np.isnan(rec.data["hs"].iloc[1]) and rec.dropped[("hs", "outside 0..30")] == 1
    assert rec.dropped[("dir", "outside 0..360")] == 1 and rec.dropped[("tp", "missing")] == 1
    bad = tmp_path / "bad.csv"
    bad.write_text("time,Hs\n2021-03-01T00:00Z,1.0\n")
    with pytest.raises(WavechainError, match=r"bad\.csv: column 'hs' missing; expected header time,hs,tp,tm02,dir"):
        buoys.read_buoy(bad)
    allbad = tmp_path / "allbad.csv"
    allbad.write_text("time,hs\n2021-03-01T00:00Z,\n2021-03-01T01:00Z,\n")
    with pytest.raises(WavechainError, match=r"allbad\.csv: no valid significant wave height left \(2 missing\)"):
        buoys.read_buoy(allbad)


# ------------------------------------------------------------------------ co-location
def utm_grid(dx=1000.0, nx=21, ny=16):
    to_ll = Transformer.from_crs("EPSG:32633", "EPSG:4326", always_xy=True)
    x = 250e3 + dx * np.arange(nx)
    y = 4.13e6 + dx * np.arange(ny)
    xx, yy = np.meshgrid(x, y)
    lon, lat = to_ll.transform(xx, yy)
    depth = 20.0 + 5.0 * (yy - y[0]) / dx  # deepening to the north
    depth[:, :4] = -2.0                   # land strip on the west
    return lon, lat, depth, to_ll


def test_nearest_wet_node_distance_and_depth():
    lon, lat, depth, to_ll = utm_grid()
    blon, blat = to_ll.transform(250e3 + 10_300.0, 4.13e6 + 7_400.0)
    node = buoys.nearest_wet_node(lon, lat, depth, blon, blat)
    assert (node["iy"], node["ix"]) == (7, 10)
    assert node["depth"] == pytest.approx(55.0)
    # geodesic distance vs the planar one times the UTM scale factor (~0.9997 here)
    assert node["distance_m"] == pytest.approx(np.hypot(300.0, 400.0), rel=2e-3)


def test_buoy_outside_grid_or_on_land():
    lon, lat, depth, to_ll = utm_grid()
    out_lon, out_lat = to_ll.transform(250e3 - 3000.0, 4.135e6)
    with pytest.raises(WavechainError, match=r"MAZ: buoy at lon .* lies outside the grid"):
        buoys.nearest_wet_node(lon, lat, depth, out_lon, out_lat, site="MAZ")
    land_lon, land_lat = to_ll.transform(250e3 + 1000.0, 4.135e6)
    with pytest.raises(WavechainError, match=r"is on land in the model: the nearest node has depth -2\.00 m"):
        buoys.nearest_wet_node(lon, lat, depth, land_lon, land_lat)
    # a buoy by the coast, nearest node dry but a wet node within one spacing: snapped
    coast_lon, coast_lat = to_ll.transform(250e3 + 3400.0, 4.135e6)
    node = buoys.nearest_wet_node(lon, lat, depth, coast_lon, coast_lat)
    assert node["ix"] == 4 and node["distance_m"] == pytest.approx(600.0, rel=2e-3)


def test_grid_through_point_puts_a_node_on_the_buoy():
    region = (11.8, 13.4, 36.6, 37.8)
    g = buoys.grid_through_point(12.533, 37.518, "EPSG:32633", region, 1000.0)
    assert g["lon"][g["iy"], g["ix"]] == pytest.approx(12.533, abs=1e-9)
    assert g["lat"][g["iy"], g["ix"]] == pytest.approx(37.518, abs=1e-9)
    assert np.allclose(np.diff(g["x"]), 1000.0) and np.allclose(np.diff(g["y"]), 1000.0)
    # spans the region's projected bounding box, within one spacing
    fwd = Transformer.from_crs("EPSG:4326", "EPSG:32633", always_xy=True)
    cx, cy = fwd.transform([11.8, 13.4, 13.4, 11.8], [36.6, 36.6, 37.8, 37.8])
    assert g["x"][0] <= min(cx) + 1000 and g["x"][-1] >= max(cx) - 1000
    assert g["y"][0] <= min(cy) + 1000 and g["y"][-1] >= max(cy) - 1000
    node = buoys.nearest_wet_node(g["lon"], g["lat"], np.full(g["lon"].shape, 85.0), 12.533, 37.518)
    assert node["distance_m"] < 1e-3 and (node["iy"], node["ix"]) == (g["iy"], g["ix"])
    with pytest.raises(WavechainError, match=r"outside the region"):
        buoys.grid_through_point(14.0, 37.0, "EPSG:32633", region, 1000.0)


def test_site_weights_exact_for_linear_field_on_sheared_grid():
    # a rotated, sheared (parallelogram-cell) grid in local degrees around 12.5 E, 37.5 N
    j, i = np.mgrid[0:6, 0:8]
    lon = 12.4 + 0.02 * i + 0.006 * j
    lat = 37.45 + 0.004 * i + 0.015 * j
    field = 3.0 + 2.0 * lon - 5.0 * lat
    w = buoys.site_weights(lon, lat, 12.5, 37.5)
    assert w["weights"].sum() == pytest.approx(1.0) and np.all(w["weights"] >= 0)
    # equirectangular local metres make lon/lat linear in cell coordinates to ~1e-6
    assert np.sum(w["weights"] * field[w["iy"], w["ix"]]) == pytest.approx(3.0 + 25.0 - 187.5, abs=1e-6)
    depth = np.full(lon.shape, 30.0)
    depth[w["iy"][0, 0], w["ix"][0, 0]] = 0.0
    with pytest.raises(WavechainError, match="is dry"):
        buoys.site_weights(lon, lat, 12.5, 37.5, depth=depth)
    with pytest.raises(WavechainError, match="outside the grid"):
        buoys.site_weights(lon, lat, 13.5, 37.5)


def test_copernicus_reads_the_depth_level_that_holds_the_data(tmp_path, caplog):
    # Some in-situ files carry VHM0 on two DEPTH levels with the first one empty (fill and
    # QC 9); the reader must take the level with data, not report every value missing.
    base = xr.open_dataset(copernicus_file(tmp_path / "one.nc", with_fill=False)).load()
    two = {}
    for var in ("VHM0", "VTPK", "VTM02", "VMDR"):
        values = base[var].values
        two[var] = (("TIME", "DEPTH"), np.concatenate([np.full_like(values, np.nan), values], 1))
        qc = base[f"{var}_QC"].values
        two[f"{var}_QC"] = (("TIME", "DEPTH"), np.concatenate([np.full_like(qc, 9), qc], 1))
    ds = base.drop_vars(list(two)).assign(**two)
    ds.to_netcdf(tmp_path / "two.nc",
                 encoding={"TIME": {"units": "days since 1950-01-01T00:00:00Z", "dtype": "float64"}})
    with caplog.at_level(logging.INFO, logger="hindcast.buoys"):
        rec = buoys.read_buoy(tmp_path / "two.nc")
    assert "reading level {'DEPTH': 1}" in caplog.text
    np.testing.assert_allclose(rec.data["hs"].values, np.linspace(1.0, 2.4, TIMES.size), rtol=1e-6)
    assert ("hs", "missing") not in rec.dropped  # nothing missing on the level read


def test_ndbc_realtime2_two_header_lines_and_mm(tmp_path):
    path = tmp_path / "41001.txt"
    path.write_text(
        "#YY  MM DD hh mm WDIR WSPD GST  WVHT   DPD   APD MWD   PRES  ATMP  WTMP  DEWP  VIS PTDY  TIDE\n"
        "#yr  mo dy hr mn degT m/s  m/s     m   sec   sec degT   hPa  degC  degC  degC  nmi  hPa    ft\n"
        "2019 11 12 01 50 280  8.6 10.1    MM    MM    MM  MM 1012.0  18.0  20.0    MM   MM -0.3    MM\n"
        "2019 11 12 00 50 275  8.2  9.9   1.3     8   5.5 270 1012.1  18.1  20.1    MM   MM +0.1    MM\n")
    rec = buoys.read_buoy(path)
    assert rec.layout == "NDBC stdmet" and rec.data.index[0] == pd.Timestamp("2019-11-12T00:50")
    np.testing.assert_allclose(rec.data.iloc[0][["hs", "tp", "tm02", "dir"]].to_numpy(float), [1.3, 8, 5.5, 270])
    assert rec.dropped[("hs", "missing (99/999/MM)")] == 1
    # the wind of the 01:50 record, which has no wave value, is kept; the anemometer height is
    # station metadata, not in the file
    np.testing.assert_allclose(rec.data["wspd"].values, [8.2, 8.6])
    np.testing.assert_allclose(rec.data["wdir"].values, [275, 280])
    assert rec.data["hs"].notna().sum() == 1 and np.isnan(rec.anemometer_height)
