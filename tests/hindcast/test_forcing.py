"""ERA5 / EMODnet readers, regridding and boundary wave parameters (hindcast.forcing,
hindcast.boundary_forcing), against small files written here in each real layout."""

import logging
import math

import netCDF4
import numpy as np
import pytest
import xarray as xr
from pyproj import Geod, Proj, Transformer

from hindcast import boundary_forcing, forcing
from wavebase.errors import WavechainError

T0 = np.datetime64("2020-01-01T00:00", "ns")


def linear_field(t_hours, lat, lon, a=2.0, b=0.5, c=-0.3, d=0.1):
    """A field linear in lon (-180..180), lat and time: bilinear/linear interpolation is exact."""
    lon = (np.asarray(lon) + 180.0) % 360.0 - 180.0
    return a + b * lon[None, None, :] + c * lat[None, :, None] + d * t_hours[:, None, None]


def era5_dataset(lon, lat, hours, time_name="valid_time", variables=("u10", "v10")):
    t = T0 + np.asarray(hours) * np.timedelta64(1, "h")
    th = np.asarray(hours, float)
    data = {}
    for k, name in enumerate(variables):
        data[name] = ((time_name, "latitude", "longitude"),
                      linear_field(th, np.asarray(lat), np.asarray(lon), a=1.0 + k, b=0.5 - k),
                      {"units": "m s**-1", "long_name": name})
    return xr.Dataset(data, coords={time_name: t, "latitude": lat, "longitude": lon})


def packed(names, scale=0.001):
    return {n: {"dtype": "int16", "scale_factor": scale, "add_offset": 0.0, "_FillValue": np.int16(-32767)}
            for n in names}


@pytest.fixture
def seam_file(tmp_path):
    """Packed int16, valid_time, descending latitude, 0..360 longitudes straddling 0 E (in
    the order a 0..360 file gives them: 0..2, then 357..359.75), plus new-CDS coordinates."""
    lon = np.concatenate([np.arange(0.0, 2.01, 0.25), np.arange(357.0, 359.9, 0.25)])
    lat = np.arange(45.0, 42.9, -0.25)
    ds = era5_dataset(lon, lat, np.arange(0, 7))
    ds = ds.assign_coords(number=0, expver=("valid_time", np.array(["0001"] * 7)))
    path = tmp_path / "era5_seam.nc"
    ds.to_netcdf(path, encoding=packed(["u10", "v10"]))
    return path


def test_packed_descending_valid_time_seam(seam_file):
    with netCDF4.Dataset(seam_file) as raw:
        assert raw["u10"].dtype == np.int16 and raw["latitude"][0] > raw["latitude"][-1]
        assert raw["longitude"][:].max() > 180
    ds = forcing.open_era5_wind(seam_file)
    assert ds["u10"].dims == ("time", "lat", "lon")
    assert np.all(np.diff(ds["lat"].values) > 0) and np.all(np.diff(ds["lon"].values) > 0)
    assert ds["lon"].values[0] == pytest.approx(-3.0) and ds["lon"].values[-1] == pytest.approx(2.0)
    assert ds["lon"].attrs["source_convention"] == "0..360"
    th = np.arange(7.0)
    expected = linear_field(th, ds["lat"].values, ds["lon"].values, a=1.0, b=0.5)
    np.testing.assert_allclose(ds["u10"].values, expected, atol=6e-4)  # half a packing step
    assert ds["u10"].attrs["units"] == "m s-1"


def test_lazy_with_dask_chunks(seam_file):
    ds = forcing.open_era5_wind(seam_file, chunks={"time": 2})
    assert ds["u10"].chunks is not None
    assert np.isfinite(ds["u10"].values).all()


def test_regrid_exact_for_linear_field_on_curvilinear_grid(seam_file):
    ds = forcing.open_era5_wind(seam_file)
    # a rotated curvilinear patch of nodes straddling Greenwich, given in 0..360 longitudes
    s, r = np.meshgrid(np.linspace(-1, 1, 7), np.linspace(-1, 1, 5))
    lon = (0.3 + 1.2 * s - 0.4 * r) % 360.0
    lat = 44.0 + 0.3 * s + 0.6 * r
    out = forcing.wind_on_grid(ds, lon, lat, T0 + np.timedelta64(1, "h"), T0 + np.timedelta64(4, "h"))
    assert out["u10"].shape == (out.sizes["time"], 5, 7)
    lon180 = (lon + 180) % 360 - 180
    for k, t in enumerate(out["time"].values):
        th = (t - T0) / np.timedelta64(1, "h")
        expected = 1.0 + 0.5 * lon180 - 0.3 * lat + 0.1 * th
        np.testing.assert_allclose(out["u10"].values[k], expected, atol=1e-3)
    # zero convergence: grid axes are east/north
    np.testing.assert_allclose(out["ux"].values, out["u10"].values)
    ux, uy = forcing.wind_at(out, T0 + np.timedelta64(150, "m"), names=("u10", "v10"))
    expected = 1.0 + 0.5 * lon180 - 0.3 * lat + 0.1 * 2.5
    np.testing.assert_allclose(ux, expected, atol=1e-3)


def test_old_layout_time_and_expver_first_non_nan(tmp_path):
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(38.0, 36.9, -0.25)
    ds = era5_dataset(lon, lat, np.arange(6), time_name="time")
    full = ds["u10"].values
    both = {}
    for name in ("u10", "v10"):
        a = np.stack([ds[name].values.copy(), ds[name].values.copy()])
        a[0, 4:] = np.nan  # ERA5 final (0001) ends, preliminary ERA5T (0005) goes on
        a[1, :4] = np.nan
        both[name] = (("expver", "time", "latitude", "longitude"), a)
    ds2 = xr.Dataset(both, coords={"expver": [1, 5], "time": ds["time"].values,
                                   "latitude": lat, "longitude": lon})
    path = tmp_path / "era5_expver.nc"
    ds2.to_netcdf(path, encoding=packed(["u10", "v10"]))
    out = forcing.open_era5_wind(path)
    assert "expver" not in out.dims and out.sizes["time"] == 6
    np.testing.assert_allclose(out["u10"].values, full[:, ::-1, :], atol=6e-4)


def test_number_member_selection(tmp_path):
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(37.0, 38.01, 0.25)
    base = era5_dataset(lon, lat, np.arange(3))
    ens = xr.concat([base + k for k in range(3)], dim=xr.DataArray([0, 1, 2], dims="number", name="number"))
    path = tmp_path / "era5_ens.nc"
    ens.to_netcdf(path)
    m0 = forcing.open_era5_wind(path)
    m2 = forcing.open_era5_wind(path, member=2)
    np.testing.assert_allclose(m2["u10"].values - m0["u10"].values, 2.0, atol=1e-5)
    with pytest.raises(WavechainError, match=r"member 7 not in number"):
        forcing.open_era5_wind(path, member=7)


def test_missing_variable_names_file_and_variable(tmp_path):
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(37.0, 38.01, 0.25)
    path = tmp_path / "only_u.nc"
    era5_dataset(lon, lat, np.arange(3), variables=("u10",)).to_netcdf(path)
    with pytest.raises(WavechainError, match=r"only_u\.nc: required variable\(s\) v10 missing"):
        forcing.open_era5_wind(path)


def test_wind_not_covering_period_or_region(seam_file):
    ds = forcing.open_era5_wind(seam_file)
    lon, lat = np.full((2, 2), 0.5), np.full((2, 2), 44.0)
    with pytest.raises(WavechainError, match=r"era5_seam\.nc: u10/v10 does not cover the requested period "
                                             r"2020-01-01T02:00 to 2020-01-01T09:00; available 2020-01-01T00:00 "
                                             r"to 2020-01-01T06:00"):
        forcing.wind_on_grid(ds, lon, lat, T0 + np.timedelta64(2, "h"), T0 + np.timedelta64(9, "h"))
    with pytest.raises(WavechainError, match=r"does not cover the requested region lon 0\.500\.\.5\.000.*"
                                             r"available lon -3\.000\.\.2\.000"):
        forcing.wind_on_grid(ds, np.array([[0.5, 5.0]]), np.array([[44.0, 44.0]]), T0, T0)


def test_nan_in_wind_nearest_fallback_logged_or_error(tmp_path, caplog):
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(37.0, 38.01, 0.25)
    ds = era5_dataset(lon, lat, np.arange(3))
    ds["u10"][:, 0, 0] = np.nan  # a coastal NaN at (37.0, 10.0)
    path = tmp_path / "nan.nc"
    ds.to_netcdf(path, encoding=packed(["u10", "v10"]))
    wind = forcing.open_era5_wind(path)
    lon_t, lat_t = np.array([[10.1, 10.6]]), np.array([[37.1, 37.6]])
    with caplog.at_level(logging.WARNING, logger="hindcast.forcing"):
        out = forcing.wind_on_grid(wind, lon_t, lat_t, T0, T0 + np.timedelta64(2, "h"))
    assert "u10: 3 NaN/fill value(s) replaced by the nearest valid value" in caplog.text
    assert np.isfinite(out["u10"].values).all()
    with pytest.raises(WavechainError, match=r"nan\.nc: u10 has 3 NaN/fill value\(s\)"):
        forcing.wind_on_grid(wind, lon_t, lat_t, T0, T0 + np.timedelta64(2, "h"), nan_policy="error")


def test_undeclared_fill_value_is_an_error(tmp_path):
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(37.0, 38.01, 0.25)
    ds = era5_dataset(lon, lat, np.arange(3))
    ds["v10"][1, 2, 2] = 9999.0
    path = tmp_path / "fill.nc"
    ds.to_netcdf(path)
    wind = forcing.open_era5_wind(path)
    with pytest.raises(WavechainError, match=r"fill\.nc: v10 has values up to 9999.*undeclared fill"):
        forcing.wind_on_grid(wind, np.array([[10.5]]), np.array([[37.5]]), T0, T0 + np.timedelta64(2, "h"))


def test_meridian_convergence_sign_against_geodesic_step():
    """pyproj's gamma, used in rotate_to_grid, turns a true-north vector into the direction
    a northward geodesic step actually takes on the projected plane."""
    crs = "EPSG:32633"  # UTM 33N, central meridian 15 E
    proj, geod = Proj(crs), Geod(ellps="WGS84")
    for lon0 in (12.0, 15.0, 17.5):
        gamma = forcing.meridian_convergence(crs, np.array([lon0]), np.array([37.0]))[0]
        for azimuth in (0.0, 90.0, 225.0):
            lon1, lat1, _ = geod.fwd(lon0, 37.0, azimuth, 10.0)
            x0, y0 = proj(lon0, 37.0)
            x1, y1 = proj(lon1, lat1)
            u, v = math.sin(math.radians(azimuth)), math.cos(math.radians(azimuth))
            ux, uy = forcing.rotate_to_grid(u, v, gamma)
            step = np.array([x1 - x0, y1 - y0]) / math.hypot(x1 - x0, y1 - y0)
            np.testing.assert_allclose([ux, uy], step, atol=2e-5)
    assert forcing.meridian_convergence(crs, np.array([12.0]), np.array([37.0]))[0] < 0  # west of CM


def test_wind_from_north_on_rotated_grid():
    """A wind from the north (blowing south, v = -10) on a grid whose x axis is turned 90
    degrees counter-clockwise (x points north) blows along -x."""
    ux, uy = forcing.rotate_to_grid(0.0, -10.0, 0.0, grid_angle_deg=90.0)
    assert ux == pytest.approx(-10.0) and uy == pytest.approx(0.0, abs=1e-12)
    # and on a grid turned 30 degrees, the speed is kept and the angle to x is -90 - 30
    ux, uy = forcing.rotate_to_grid(0.0, -10.0, 0.0, grid_angle_deg=30.0)
    assert math.hypot(ux, uy) == pytest.approx(10.0)
    assert math.degrees(math.atan2(uy, ux)) == pytest.approx(-120.0)


def test_wind_on_utm_grid_is_rotated_by_convergence(seam_file, tmp_path):
    lon, lat = np.arange(11.0, 13.01, 0.25), np.arange(38.0, 36.49, -0.25)
    ds = era5_dataset(lon, lat, np.arange(3))
    ds["u10"][:] = 0.0
    ds["v10"][:] = 10.0  # wind blowing due north everywhere
    path = tmp_path / "north.nc"
    ds.to_netcdf(path)
    wind = forcing.open_era5_wind(path)
    to_ll = Transformer.from_crs("EPSG:32633", "EPSG:4326", always_xy=True)
    xx, yy = np.meshgrid(np.arange(250e3, 330e3, 20e3), np.arange(4.07e6, 4.15e6, 20e3))
    glon, glat = to_ll.transform(xx, yy)
    gamma = forcing.meridian_convergence("EPSG:32633", glon, glat)
    out = forcing.wind_on_grid(wind, glon, glat, T0, T0 + np.timedelta64(1, "h"), convergence_deg=gamma)
    angle = np.degrees(np.arctan2(out["ux"].values[0], out["uy"].values[0]))  # grid azimuth
    np.testing.assert_allclose(angle, -gamma, atol=1e-9)
    assert np.all(angle > 0)  # west of the central meridian true north leans east of grid north
    np.testing.assert_allclose(np.hypot(out["ux"], out["uy"]), 10.0, atol=1e-9)


# ---------------------------------------------------------------------------- bathymetry
def dtm(lon, lat):
    return -50.0 - 20.0 * (lon[None, :] - 12.0) + 30.0 * (lat[:, None] - 37.0)


def test_emodnet_elevation_layout(tmp_path, caplog):
    lon, lat = np.arange(11.5, 13.01, 1 / 16), np.arange(36.5, 38.01, 1 / 16)
    ds = xr.Dataset({"elevation": (("lat", "lon"), dtm(lon, lat).astype("float32"),
                                   {"units": "m", "positive": "up"})},
                    coords={"lat": lat, "lon": lon}, attrs={"title": "EMODnet Digital Bathymetry (DTM)"})
    path = tmp_path / "emodnet.nc"
    ds.to_netcdf(path)
    with caplog.at_level(logging.INFO, logger="hindcast.forcing"):
        bathy = forcing.open_bathymetry(path)
    assert "bathymetry layout elevation" in caplog.text and "datum LAT" in caplog.text
    assert bathy["depth"].attrs["datum"] == "LAT" and bathy["depth"].attrs["positive"] == "down"
    np.testing.assert_allclose(bathy["depth"].values, -dtm(lon, lat), rtol=1e-6)
    glon, glat = np.meshgrid(np.linspace(11.8, 12.7, 6), np.linspace(36.7, 37.6, 5))
    sampled = forcing.depth_on_grid(bathy, glon, glat)
    np.testing.assert_allclose(sampled, 50.0 + 20.0 * (glon - 12.0) - 30.0 * (glat - 37.0), rtol=1e-5)


def test_depth_cell_mean_smooths_subgrid_detail(tmp_path, caplog):
    """A DTM 12x finer than the grid holding a +-10 m checkerboard about 50 m: the cell mean
    is 50 m to within the imbalance of the few points a cell holds, while a node sample
    may land anywhere in the +-10 m band. A coarse DTM falls back to sampling, logged."""
    lon, lat = np.arange(11.5, 13.01, 1 / 64), np.arange(36.5, 38.01, 1 / 64)
    ii, jj = np.meshgrid(np.arange(lon.size), np.arange(lat.size))
    z = -50.0 - 10.0 * (-1.0) ** (ii + jj)
    path = tmp_path / "checker.nc"
    xr.Dataset({"elevation": (("lat", "lon"), z)}, coords={"lat": lat, "lon": lon}).to_netcdf(path)
    bathy = forcing.open_bathymetry(path)
    glon, glat = np.meshgrid(np.linspace(11.8, 12.8, 6), np.linspace(36.8, 37.6, 5))
    mean = forcing.depth_on_grid(bathy, glon, glat, method="mean")
    # a cell of ~145 points with alternating signs is off by at most 2 x 10 m / 145 per row imbalance
    np.testing.assert_allclose(mean, 50.0, atol=1.0)
    coarse = forcing.subset(bathy, glon, glat).isel(lat=slice(None, None, 40), lon=slice(None, None, 40))
    coarse.attrs["source"] = "coarse"
    fine_grid = np.meshgrid(np.linspace(11.9, 12.1, 30), np.linspace(37.0, 37.2, 30))
    with caplog.at_level(logging.INFO, logger="hindcast.forcing"):
        forcing.depth_on_grid(coarse, *fine_grid, method="mean")
    assert "hold no DTM point, bilinear sample used" in caplog.text


def test_old_depth_tile_and_gebco_datum(tmp_path, caplog):
    lon, lat = np.arange(11.5, 13.01, 0.125), np.arange(38.0, 36.49, -0.125)  # descending LINES
    old = xr.Dataset({"DEPTH": (("LINES", "COLUMNS"), -dtm(lon, lat))},
                     coords={"LINES": lat, "COLUMNS": lon})
    path = tmp_path / "old_tile.nc"
    old.to_netcdf(path)
    with caplog.at_level(logging.INFO, logger="hindcast.forcing"):
        bathy = forcing.open_bathymetry(path)
    assert "DEPTH (m, positive down; old EMODnet tile)" in caplog.text
    assert np.all(np.diff(bathy["lat"].values) > 0)
    np.testing.assert_allclose(bathy["depth"].values, -dtm(lon, lat[::-1]))
    gebco = xr.Dataset({"elevation": (("lat", "lon"), dtm(lon, lat[::-1]))},
                       coords={"lat": lat[::-1], "lon": lon}, attrs={"title": "The GEBCO_2023 Grid"})
    gpath = tmp_path / "gebco.nc"
    gebco.to_netcdf(gpath)
    assert forcing.open_bathymetry(gpath)["depth"].attrs["datum"] == "MSL"
    bad = tmp_path / "nodepth.nc"
    xr.Dataset({"z": (("lat", "lon"), dtm(lon, lat))}, coords={"lat": lat, "lon": lon}).to_netcdf(bad)
    with pytest.raises(WavechainError, match=r"nodepth\.nc: no bathymetry variable; expected 'elevation'"):
        forcing.open_bathymetry(bad)


def test_depth_nan_and_fill_values(tmp_path, caplog):
    lon, lat = np.arange(11.5, 13.01, 0.125), np.arange(36.5, 38.01, 0.125)
    z = dtm(lon, lat)
    z[5, 5] = np.nan
    path = tmp_path / "holes.nc"
    xr.Dataset({"elevation": (("lat", "lon"), z)}, coords={"lat": lat, "lon": lon}).to_netcdf(path)
    bathy = forcing.open_bathymetry(path)
    glon, glat = np.meshgrid(np.linspace(12.0, 12.4, 3), np.linspace(37.0, 37.4, 3))
    with caplog.at_level(logging.WARNING, logger="hindcast.forcing"):
        depth = forcing.depth_on_grid(bathy, glon, glat)
    assert np.isfinite(depth).all() and "depth: 1 NaN/fill value(s) replaced" in caplog.text
    with pytest.raises(WavechainError, match=r"holes\.nc: depth has 1 NaN/fill value"):
        forcing.depth_on_grid(bathy, glon, glat, nan_policy="error")
    z[5, 5] = -99999.0
    fpath = tmp_path / "fill.nc"
    xr.Dataset({"elevation": (("lat", "lon"), z)}, coords={"lat": lat, "lon": lon}).to_netcdf(fpath)
    with pytest.raises(WavechainError, match=r"fill\.nc: depth has values up to 99999"):
        forcing.depth_on_grid(forcing.open_bathymetry(fpath), glon, glat)


# ------------------------------------------------------------------- boundary wave fields
def era5_waves_file(path, period="pp1d", land=True):
    lon, lat = np.arange(11.0, 14.01, 0.5), np.arange(38.5, 35.99, -0.5)
    t = T0 + np.arange(4) * np.timedelta64(1, "h")
    shape = (t.size, lat.size, lon.size)
    hs = np.broadcast_to(1.0 + 0.2 * (lon[None, None, :] - 11.0) + 0.1 * np.arange(4)[:, None, None], shape).copy()
    per = np.full(shape, 8.0)
    mwd = np.full(shape, 359.0)
    mwd[:, :, 1::2] = 1.0  # alternate 359 / 1 degrees: the mean is 0, not 180
    if land:
        for a in (hs, per, mwd):
            a[:, 0, -2:] = np.nan  # NE corner (38.5 N, 13.5-14 E) is land in the wave model
    ds = xr.Dataset({"swh": (("valid_time", "latitude", "longitude"), hs),
                     period: (("valid_time", "latitude", "longitude"), per),
                     "mwd": (("valid_time", "latitude", "longitude"), mwd)},
                    coords={"valid_time": t, "latitude": lat, "longitude": lon})
    enc = packed(["swh", period], scale=0.0005)
    enc["mwd"] = {"dtype": "int16", "scale_factor": 0.01, "add_offset": 180.0, "_FillValue": np.int16(-32767)}
    ds.to_netcdf(path, encoding=enc)
    return path


def test_boundary_parameters_pp1d_with_land_fill(tmp_path, caplog):
    path = era5_waves_file(tmp_path / "waves.nc")
    waves = boundary_forcing.open_era5_waves(path)
    lon = np.array([11.25, 12.0, 13.6, 13.9])
    lat = np.array([37.0, 37.5, 38.4, 38.3])
    times = T0 + np.array([0, 30, 150], "timedelta64[m]")
    with caplog.at_level(logging.WARNING, logger="hindcast.boundary_forcing"):
        out = boundary_forcing.boundary_parameters(waves, lon, lat, times)
    assert out.attrs["filled_points"] == 2 and "2 of 4 boundary point(s)" in caplog.text
    assert np.isfinite(out["hs"].values).all()
    np.testing.assert_allclose(out["hs"].values[:, :2], 1.0 + 0.2 * (lon[:2] - 11.0)
                               + 0.1 * np.array([0, 0.5, 2.5])[:, None], atol=2e-3)
    np.testing.assert_allclose(out["tp"].values, 8.0, atol=1e-3)
    wrapped = (out["dir"].values + 180.0) % 360.0 - 180.0
    assert np.all(np.abs(wrapped) < 1.01)  # 359/1 averages to ~0, never to 180


@pytest.mark.parametrize("layout", ["era5", "copernicus_marine"])
def test_boundary_mwp_fallback_and_missing_period(tmp_path, layout):
    """No peak period: ERA5's mwp, or Copernicus Marine's VTM10 (the same T_m-1,0), stands in
    through the JONSWAP ratio; with no period at all the error names what was expected."""
    path = era5_waves_file(tmp_path / "waves_mwp.nc", period="mwp", land=False)
    period, message = "mwp", r"no_period\.nc: no wave period; expected pp1d"
    if layout == "copernicus_marine":
        path = copernicus_marine_waves_file(tmp_path / "cm10.nc", path, "VTM10")
        period, message = "VTM10", r"no_period\.nc: no wave period; .*VTPK / VTM10"
    waves = boundary_forcing.open_era5_waves(path)
    assert waves["tp"].attrs["derived_from"] == "mwp"
    np.testing.assert_allclose(waves["tp"].values, 8.0 / boundary_forcing.jonswap_period_ratio(3.3), rtol=1e-4)
    bad = tmp_path / "no_period.nc"
    xr.open_dataset(path).drop_vars(period).to_netcdf(bad)
    with pytest.raises(WavechainError, match=message):
        boundary_forcing.open_era5_waves(bad)


def copernicus_marine_waves_file(path, era5_path, period="VTPK"):
    """The ERA5 test file in a Copernicus Marine wave product's layout: VHM0, VTPK (or VTM10),
    VMDR as float32 with a _FillValue on land, dims time/latitude/longitude, latitude ascending."""
    era5 = xr.open_dataset(era5_path).load()
    source_period = "pp1d" if "pp1d" in era5 else "mwp"
    ds = xr.Dataset({"VHM0": era5["swh"], period: era5[source_period], "VMDR": era5["mwd"]})
    ds = ds.rename({"valid_time": "time"}).sortby("latitude")
    for name, std, units in (("VHM0", "sea_surface_wave_significant_height", "m"),
                             (period, "sea_surface_wave_period_at_variance_spectral_density_maximum", "s"),
                             ("VMDR", "sea_surface_wave_from_direction", "degree")):
        ds[name].attrs = {"standard_name": std, "units": units}
    enc = {n: {"dtype": "float32", "_FillValue": np.float32(-999.0)} for n in ds.data_vars}
    ds.to_netcdf(path, encoding=enc)
    return path


def test_copernicus_marine_wave_fields_read_as_the_era5_ones(tmp_path, caplog):
    era5 = era5_waves_file(tmp_path / "era5.nc")
    cm = copernicus_marine_waves_file(tmp_path / "cmems.nc", era5)
    with caplog.at_level(logging.INFO, logger="hindcast.boundary_forcing"):
        waves = boundary_forcing.open_era5_waves(cm)
    assert "Copernicus Marine wave fields" in caplog.text and "VHM0 -> swh" in caplog.text
    lon = np.array([11.25, 12.0, 13.6, 13.9])
    lat = np.array([37.0, 37.5, 38.4, 38.3])
    times = T0 + np.array([0, 30, 150], "timedelta64[m]")
    ours = boundary_forcing.boundary_parameters(waves, lon, lat, times)
    ref = boundary_forcing.boundary_parameters(boundary_forcing.open_era5_waves(era5), lon, lat, times)
    assert ours.attrs["filled_points"] == ref.attrs["filled_points"] == 2
    for name in ("hs", "tp", "dir"):  # float32 against int16 packing: within the packing step
        np.testing.assert_allclose(ours[name].values, ref[name].values, atol=6e-3)


def test_jonswap_period_ratios_against_closed_form_and_dnv():
    m = lambda n: 0.25 * 1.25 ** ((n - 4) / 4) * math.gamma((4 - n) / 4)  # noqa: E731 (PM moments)
    assert boundary_forcing.jonswap_period_ratio(1.0, -1) == pytest.approx(m(-1) / m(0), rel=1e-6)
    assert boundary_forcing.jonswap_period_ratio(1.0, 1) == pytest.approx(m(0) / m(1), rel=1e-6)
    assert boundary_forcing.jonswap_period_ratio(1.0, 2) == pytest.approx(math.sqrt(m(0) / m(2)), rel=1e-6)
    g = 3.3  # DNV-RP-C205 (2010) eq. 3.5.5.5 fits
    assert boundary_forcing.jonswap_period_ratio(g, 1) == pytest.approx(
        0.7303 + 0.04936 * g - 0.006556 * g**2 + 0.0003610 * g**3, rel=2e-3)
    assert boundary_forcing.jonswap_period_ratio(g, 2) == pytest.approx(
        0.6673 + 0.05037 * g - 0.006230 * g**2 + 0.0003341 * g**3, rel=2e-3)


def test_pure_kernels_by_hand():
    x, y = np.array([0.0, 1.0, 3.0]), np.array([10.0, 12.0])
    f = np.array([[1.0, 2.0, 4.0], [3.0, 6.0, 8.0]])  # f[y, x]
    i, j, wx, wy = forcing.bilinear_weights(x, y, np.array([0.5, 2.0]), np.array([11.0, 10.5]))
    np.testing.assert_array_equal(i, [0, 1])
    np.testing.assert_array_equal(j, [0, 0])
    np.testing.assert_allclose(wx, [0.5, 0.5])
    np.testing.assert_allclose(wy, [0.5, 0.25])
    # (1 + 2 + 3 + 6)/4 = 3; 0.75 (2 + 4)/2 + 0.25 (6 + 8)/2 = 2.25 + 1.75 = 4
    np.testing.assert_allclose(forcing.bilinear_apply(f, i, j, wx, wy), [3.0, 4.0])
    src = T0 + np.array([0, 60, 180], "timedelta64[m]")
    k, w = forcing.time_weights(src, T0 + np.array([15, 60, 120], "timedelta64[m]"))
    np.testing.assert_array_equal(k, [0, 1, 1])
    np.testing.assert_allclose(w, [0.25, 0.0, 0.5])
    filled, n = forcing.fill_nearest(np.array([[1.0, np.nan, np.nan], [4.0, 5.0, 6.0]]))
    assert n == 2 and filled[0, 1] in (1.0, 5.0) and filled[0, 2] == 6.0


def test_missing_or_unreadable_file(tmp_path):
    with pytest.raises(WavechainError, match=r"nowhere\.nc: file not found"):
        forcing.open_era5_wind(tmp_path / "nowhere.nc")
    junk = tmp_path / "junk.nc"
    junk.write_text("not a netCDF file\n")
    with pytest.raises(WavechainError, match=r"junk\.nc: cannot be read as netCDF"):
        forcing.open_bathymetry(junk)


def test_packed_with_different_fill_and_missing_value(seam_file, tmp_path):
    # ERA5 files from some tools declare both _FillValue and a different missing_value:
    # both must read as NaN (then the nearest-value fallback), never as -32.766 m/s.
    path = tmp_path / "two_fills.nc"
    path.write_bytes(seam_file.read_bytes())
    with netCDF4.Dataset(path, "a") as nc:
        for name in ("u10", "v10"):
            var = nc[name]
            var.set_auto_maskandscale(False)
            var.missing_value = np.int16(-32766)
            var[1, 2, 3] = np.int16(-32766)
            var[2, 3, 4] = np.int16(-32767)
    wind = forcing.open_era5_wind(path)
    assert int(np.isnan(wind["u10"].values).sum()) == 2
    assert np.nanmax(np.abs(wind["u10"].values)) < 20.0  # the field itself peaks at 14 m/s
    glon, glat = np.meshgrid(np.linspace(-2.0, 1.5, 5), np.linspace(43.3, 44.6, 4))
    with pytest.raises(WavechainError, match="u10 has 2 NaN/fill"):
        forcing.wind_on_grid(wind, glon, glat, T0, T0 + np.timedelta64(6, "h"), nan_policy="error")


@pytest.mark.parametrize("names", [("lat", "lon"), ("latitude", "longitude")])
def test_emodnet_float32_with_crs_variable_and_fill(tmp_path, names):
    lon, lat = np.arange(11.5, 13.01, 1 / 16), np.arange(36.5, 38.01, 1 / 16)
    elevation = dtm(lon, lat).astype("float32")
    elevation[0, 0] = np.nan  # a no-data cell, stored as _FillValue
    ds = xr.Dataset({"elevation": (names, elevation, {"units": "m", "standard_name": "height"}),
                     "crs": ((), np.int32(0), {"grid_mapping_name": "latitude_longitude",
                                               "epsg_code": "EPSG:4326"})},
                    coords={names[0]: lat, names[1]: lon})
    path = tmp_path / "emodnet.nc"
    ds.to_netcdf(path, encoding={"elevation": {"_FillValue": np.float32(-9999.0)}})
    bathy = forcing.open_bathymetry(path)
    assert list(bathy.data_vars) == ["depth"] and bathy["depth"].dims == ("lat", "lon")
    glon, glat = np.meshgrid(np.linspace(11.8, 12.7, 6), np.linspace(36.7, 37.6, 5))
    np.testing.assert_allclose(forcing.depth_on_grid(bathy, glon, glat),
                               50.0 + 20.0 * (glon - 12.0) - 30.0 * (glat - 37.0), rtol=1e-5)


def test_wind_beyond_80_m_s_is_refused_with_time_and_place(tmp_path):
    """Issue 17 item 1: an hourly 10 m wind of 90 m/s is a unit or packing error, not a storm."""
    lon, lat = np.arange(10.0, 11.01, 0.25), np.arange(37.0, 38.01, 0.25)
    ds = era5_dataset(lon, lat, np.arange(3))
    ds["u10"][1, 2, 3] = 72.0
    ds["v10"][1, 2, 3] = 54.0  # |u| = 90 m/s at 37.5 N, 10.75 E, the second hour
    path = tmp_path / "gale.nc"
    ds.to_netcdf(path)
    wind = forcing.open_era5_wind(path)
    message = (r"gale\.nc: 10 m wind speed 90 m s-1 at 2020-01-01T01:00:00 UTC, lon 10\.7500, lat 37\.5000 "
               r"\(1 value\(s\) in all\); expected at most 80")
    with pytest.raises(WavechainError, match=message):
        forcing.wind_on_grid(wind, np.array([[10.5]]), np.array([[37.5]]), T0, T0 + np.timedelta64(2, "h"))


@pytest.mark.parametrize("file_units, factor", [("knots", 0.514444), ("km/h", 1.0 / 3.6), ("m/s", 1.0),
                                                ("m s-1", 1.0), (None, 1.0)])
def test_wind_units_are_honoured_through_pint(tmp_path, file_units, factor):
    ds = era5_dataset(np.arange(0.0, 2.01, 0.5), np.arange(43.0, 45.01, 0.5), np.arange(0, 3))
    base = ds["u10"].values.copy()
    for name in ("u10", "v10"):
        if file_units is None:
            del ds[name].attrs["units"]
        else:
            ds[name].attrs["units"] = file_units
    path = tmp_path / "wind.nc"
    ds.to_netcdf(path)
    got = forcing.open_era5_wind(path)
    np.testing.assert_allclose(got["u10"].values, base * factor, rtol=1e-5)
    assert got["u10"].attrs["units"] == "m s-1"


@pytest.mark.parametrize("variable, file_units, message", [
    ("u10", "K", r"u10 has units 'K': not a quantity in m s-1"),
    ("u10", "furlongs per fortnight x", "cannot be read as a unit"),
])
def test_wind_in_a_unit_of_another_kind_is_refused(tmp_path, variable, file_units, message):
    ds = era5_dataset(np.arange(0.0, 2.01, 0.5), np.arange(43.0, 45.01, 0.5), np.arange(0, 3))
    ds[variable].attrs["units"] = file_units
    path = tmp_path / "wind.nc"
    ds.to_netcdf(path)
    with pytest.raises(WavechainError, match=message) as info:
        forcing.open_era5_wind(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_wave_heights_in_feet_and_directions_in_radians_are_converted(tmp_path):
    path = tmp_path / "waves.nc"
    era5_waves_file(path)
    with xr.open_dataset(path) as raw:
        ds = raw.load()
    si = boundary_forcing.open_era5_waves(path)
    ds["swh"] = (ds["swh"] / 0.3048).assign_attrs(units="ft")
    ds["mwd"] = np.deg2rad(ds["mwd"]).assign_attrs(units="radian")
    other = tmp_path / "waves_ft.nc"
    ds.to_netcdf(other)
    got = boundary_forcing.open_era5_waves(other)
    np.testing.assert_allclose(got["hs"].values, si["hs"].values, rtol=1e-5, equal_nan=True)
    np.testing.assert_allclose(got["dir"].values, si["dir"].values, rtol=1e-5, equal_nan=True)


@pytest.mark.parametrize("name, positive, sign", [("elevation", "down", 1.0), ("DEPTH", "up", -1.0),
                                                  ("elevation", None, -1.0), ("DEPTH", None, 1.0)])
def test_bathymetry_sign_follows_the_cf_positive_attribute(tmp_path, name, positive, sign):
    lon, lat = np.arange(0.0, 1.01, 0.25), np.arange(40.0, 41.01, 0.25)
    values = np.full((lat.size, lon.size), 30.0)
    attrs = {"units": "m"} if positive is None else {"units": "m", "positive": positive}
    path = tmp_path / "dtm.nc"
    xr.Dataset({name: (("lat", "lon"), values, attrs)}, coords={"lat": lat, "lon": lon}).to_netcdf(path)
    depth = forcing.open_bathymetry(path)["depth"].values
    np.testing.assert_allclose(depth, sign * 30.0)
    # and a depth in feet is read in metres
    xr.Dataset({name: (("lat", "lon"), values / 0.3048, {**attrs, "units": "ft"})},
               coords={"lat": lat, "lon": lon}).to_netcdf(tmp_path / "dtm_ft.nc")
    np.testing.assert_allclose(forcing.open_bathymetry(tmp_path / "dtm_ft.nc")["depth"].values, sign * 30.0)
