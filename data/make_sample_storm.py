"""Generate the synthetic sample storm of ``data/sicily_storm/`` (deterministic, seeded).

Run ``python data/make_sample_storm.py [OUT_DIR]`` (default: ``data/sicily_storm`` beside
this script). Everything written is **synthetic**: no file holds measured or reanalysis
data; the files only copy the *layouts* of the real products so that the readers meet
what they will meet in practice. See ``data/README.md``.

What is made
------------
* ``era5_wind.nc``: 10 m wind ``u10``, ``v10`` and ``msl`` in the ERA5 single-levels layout
  (new CDS ``valid_time``, scalar ``number``, ``expver`` along time, latitude descending,
  longitude on the 0..360 convention, int16 packed with scale_factor/add_offset computed as
  the CDS does), 0.25 deg, hourly, 24 h. The storm: a WNW wind (from 290 deg) rising from
  7 to 20 m/s by hour 13 and easing to ~12 m/s, veering to 315 deg, 30 % weaker over land.
* ``emodnet_dtm.nc``: ``elevation`` (m, negative below sea, land > 0) on ``lat``/``lon`` at
  1/16 deg, EMODnet layout: a polygon for the south-west coast of Sicily (Marsala - Mazara
  del Vallo - Sciacca - Agrigento) in the NE corner, a tanh-shaped shelf to ~120 m tuned
  so the buoy site has 85 m, and a slope to ~700 m towards the Sicily Channel.
* ``era5_waves.nc``: ``swh``, ``pp1d``, ``mwp``, ``mwd`` in the ERA5 wave layout (0.5 deg,
  land NaN as _FillValue, int16 packed), for the open boundaries.
* ``buoy_mazara.nc``: a buoy record in the Copernicus Marine in-situ layout (``TIME``,
  ``VHM0``, ``VTPK``, ``VTM02``, ``VTM10``, ``VMDR`` and ``*_QC``), half-hourly, at the
  position of the RON Mazara del Vallo buoy (37.518 N, 12.533 E, ~85 m), and its
  anemometer's ``WSPD``, ``WDIR`` on a second ``DEPTH`` level, ``DEPH = -4`` m (4 m above the
  sea, the Copernicus convention for sensors above the surface): the storm's 10 m wind at the
  buoy taken down to 4 m by the power law with exponent 0.11 (Hsu, Meindl & Gilhousen 1994),
  with 6 % log-normal noise on the speed and 10 deg on the direction, and one spike flagged 4.

Independence of the buoy from the model
---------------------------------------
The buoy and boundary wave parameters are **not** computed with ``hindcast``: they come
from the parametric fetch/duration growth curves of the Coastal Engineering Manual
(USACE 2002, EM 1110-2-1100 Part II-2, eqs. II-2-36 to II-2-38: JONSWAP-based
fetch-limited growth, fully developed limit, duration converted to an equivalent fetch), as implemented by
``flume.parametric.parametric_hindcast(..., method="cem")``, stepped through the
time-varying wind with the equivalent-duration method, along the wind direction at each
point. Noise (log-normal 7 % on Hs, 5 % on Tp, 3 % on Tm02, 8 deg on
direction) and a few QC-flagged values (bad spikes flagged 4, gaps flagged 9, a few
"probably good" flagged 2) are added. Comparing ``hindcast`` with this buoy therefore
compares a spectral model with an independent empirical method, not the model with itself.

Constants (all in this file): drag Cd = 1e-3 (1.1 + 0.035 U10) (CEM eq. II-2-36),
open-sea fetch upwind of the buoy D_OPEN = 300 km (approximate distance to the Tunisian
and Sardinian coasts for W-NW winds), a sea grown by the initial 7 m/s wind over the
12 h before the record starts (PRE_STORM_S), seed 20191112.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.path import Path as Polygon

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from flume.parametric import friction_velocity, parametric_hindcast  # noqa: E402
from hindcast.boundary_forcing import jonswap_period_ratio  # noqa: E402
from wavebase.files import write_netcdf  # noqa: E402

SEED = 20191112
G = 9.81
R_EARTH = 6371e3
START = np.datetime64("2019-11-12T00:00", "ns")
HOURS = 24
REGION = (11.8, 13.4, 36.6, 37.8)  # lon_min, lon_max, lat_min, lat_max of the model area
BUOY = {"name": "MAZARA", "lon": 12.533, "lat": 37.518, "depth": 85.0}
D_OPEN = 300e3  # open-sea fetch upwind of the buoy (m)
GAMMA = 3.3
PRE_STORM_S = 12 * 3600.0  # the first wind is taken to have blown this long before START

# South-west Sicily: land polygon (lon, lat), coast from Marsala to Licata, then closed
# to the NE. Approximate, hand-placed from a map at ~5 km accuracy: a plausible
# coastline, not a survey.
LAND = np.array([(12.47, 38.15), (12.43, 37.80), (12.59, 37.65), (12.85, 37.58), (13.08, 37.50),
                 (13.35, 37.38), (13.58, 37.26), (13.93, 37.10), (14.50, 37.00), (14.50, 38.60),
                 (12.50, 38.60)])
COAST = LAND[:8]


# ---------------------------------------------------------------------------- geometry
def local_xy(lon, lat, lon0=12.5, lat0=37.2):
    """Equirectangular metres about (lon0, lat0); ample for a 200 km synthetic case."""
    return (np.deg2rad(np.asarray(lon) - lon0) * R_EARTH * np.cos(np.deg2rad(lat0)),
            np.deg2rad(np.asarray(lat) - lat0) * R_EARTH)


def is_land(lon, lat):
    lon, lat = np.broadcast_arrays(np.asarray(lon, float), np.asarray(lat, float))
    inside = Polygon(LAND).contains_points(np.column_stack([lon.ravel(), lat.ravel()]))
    return inside.reshape(lon.shape)


def coast_distance(lon, lat):
    """Distance (m) from each point to the coastline polyline."""
    px, py = local_xy(lon, lat)
    cx, cy = local_xy(COAST[:, 0], COAST[:, 1])
    best = np.full(np.shape(px), np.inf)
    for k in range(len(cx) - 1):
        ax, ay, bx, by = cx[k], cy[k], cx[k + 1], cy[k + 1]
        t = np.clip(((px - ax) * (bx - ax) + (py - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2), 0, 1)
        best = np.minimum(best, np.hypot(px - ax - t * (bx - ax), py - ay - t * (by - ay)))
    return best


def shelf_depth(d, length):
    """Water depth (m) at distance d (m) from the coast: a shelf to ~120 m, then a slope
    to ~700 m beyond 45 km."""
    return 2.0 + 118.0 * np.tanh(d / length) + 600.0 * (1.0 - np.exp(-np.maximum(d - 45e3, 0.0) / 30e3))


def shelf_length():
    """Shelf length scale making the buoy site exactly BUOY['depth'] deep."""
    d = float(coast_distance(BUOY["lon"], BUOY["lat"]))
    return d / np.arctanh((BUOY["depth"] - 2.0) / 118.0)


def elevation(lon, lat):
    lon2, lat2 = np.meshgrid(lon, lat)
    d = coast_distance(lon2, lat2)
    sea = -shelf_depth(d, shelf_length())
    land = 3.0 + 8e-3 * d  # gentle hills, 8 m per km inland
    return np.where(is_land(lon2, lat2), land, sea)


# -------------------------------------------------------------------------------- wind
def wind_speed_dir(t_hours, lon, lat):
    """The synthetic storm: speed (m/s) and direction (nautical, from) at time/lon/lat."""
    t = np.asarray(t_hours, float)[:, None, None]
    lon2, lat2 = np.meshgrid(lon, lat)
    # 7 m/s rising to 20 m/s at hour 13, easing to ~12 m/s by hour 24 (continuous at the peak)
    speed = np.where(t <= 13.0, 7.0 + 13.0 * np.exp(-0.5 * ((t - 13.0) / 4.5) ** 2),
                     11.0 + 9.0 * np.exp(-0.5 * ((t - 13.0) / 5.0) ** 2))
    speed = speed * (1.0 + 0.04 * (lat2 - 37.2) - 0.03 * (lon2 - 12.5))
    speed = np.where(is_land(lon2, lat2), 0.7 * speed, speed)
    direction = np.broadcast_to(290.0 + 25.0 * np.clip(t / 24.0, 0, 1), speed.shape)
    return speed, direction


def uv_from(speed, direction_from):
    theta = np.deg2rad(direction_from)
    return -speed * np.sin(theta), -speed * np.cos(theta)


# ------------------------------------------------------------- parametric wave growth
def parametric_growth(u10, direction_from, fetch_fn, dt_s, history_s=PRE_STORM_S, depth=None):
    """Hs, Tp (m, s) stepped through a wind series at one set of points.

    Each step calls :func:`flume.parametric.parametric_hindcast` with ``method="cem"``:
    CEM (USACE 2002) Part II-2, u*^2 = Cd U10^2, Cd = 1e-3 (1.1 + 0.035 U10);
    fetch-limited g Hm0/u*^2 = 4.13e-2 (g X/u*^2)^(1/2), g Tp/u* = 0.651 (g X/u*^2)^(1/3)
    (eq. II-2-36); fully developed g Hm0/u*^2 = 211.5, g Tp/u* = 239.8 (II-2-37);
    duration t as equivalent fetch g X/u*^2 = 5.23e-3 (g t/u*)^(3/2) (II-2-38); depth
    caps Tp at 9.78 (d/g)^(1/2) (II-2-39).
    Equivalent-duration method (SPM 1984 / CEM practice for varying winds): at each step
    the current Hs is converted, with the new wind, into the duration t_eq that would have
    grown it (inverting II-2-36 and II-2-38), and the sea grows for t_eq + dt under the new
    wind, limited by the geometric fetch along the current wind direction.

    ``u10``, ``direction_from``: arrays (nt, npoint); ``fetch_fn(direction)`` gives the
    geometric fetch (m) of every point for one direction array (npoint,); ``depth``
    (npoint,) in m or None for deep water. The sea at the first time is the one grown by
    the first wind blowing steadily for ``history_s`` (the hours before the storm, so the
    record does not start from a flat sea; 0 starts from a flat sea).
    """
    nt = u10.shape[0]
    hs, tp = np.zeros_like(u10), np.zeros_like(u10)
    h = None
    for k in range(nt):
        u = np.maximum(u10[k], 0.5)
        if h is None:
            duration = np.full(u.shape, history_s + dt_s)
        else:
            ustar = friction_velocity(u)
            x_eq = (G * h / ustar**2 / 4.13e-2) ** 2 * ustar**2 / G
            duration = (G * x_eq / ustar**2 / 5.23e-3) ** (2.0 / 3.0) * ustar / G + dt_s
        grown = parametric_hindcast(u, fetch_fn(direction_from[k]), duration, depth, method="cem")
        h = np.asarray(grown.hs, float)
        hs[k], tp[k] = h, grown.tp
    return hs, tp


def make_fetch(lon, lat):
    """fetch(direction) for fixed points: the upwind distance to the synthetic Sicily
    coast if the upwind ray meets it within 150 km, else the open-sea fetch
    D_OPEN + (distance of the point downwind of the buoy)."""
    lon, lat = np.asarray(lon, float), np.asarray(lat, float)
    px, py = local_xy(lon, lat)
    bx, by = local_xy(BUOY["lon"], BUOY["lat"])
    steps = np.arange(1e3, 150e3, 1e3)

    def fetch(direction_from):
        theta = np.deg2rad(direction_from)
        ux, uy = np.sin(theta), np.cos(theta)  # unit vector pointing upwind
        open_sea = D_OPEN - ((px - bx) * ux + (py - by) * uy)
        rx = px[:, None] + steps[None, :] * ux[:, None]
        ry = py[:, None] + steps[None, :] * uy[:, None]
        rlon = 12.5 + np.rad2deg(rx / (R_EARTH * np.cos(np.deg2rad(37.2))))
        rlat = 37.2 + np.rad2deg(ry / R_EARTH)
        hit = is_land(rlon, rlat)
        first = np.where(hit.any(axis=1), steps[np.argmax(hit, axis=1)], np.inf)
        return np.minimum(first, open_sea)

    return fetch


def point_wind(t_hours, lon, lat):
    """Wind speed and direction at scattered points (bilinear in the synthetic field is
    not needed: the field is analytic)."""
    speed, direction = [], []
    for x, y in zip(np.atleast_1d(lon), np.atleast_1d(lat)):
        s, d = wind_speed_dir(t_hours, np.array([x]), np.array([y]))
        speed.append(s[:, 0, 0])
        direction.append(d[:, 0, 0])
    return np.array(speed).T, np.array(direction).T


# ----------------------------------------------------------------------- file writers
def pack(values, fill=-32767):
    """int16 packing as in CDS netCDF: offset = (max + min)/2 and scale = (max - min)/(2^16 - 4),
    so data map onto -32766..32766 and never onto the fill value -32767."""
    finite = values[np.isfinite(values)]
    lo, hi = float(finite.min()), float(finite.max())
    scale = (hi - lo) / (2**16 - 4) if hi > lo else 1.0
    return {"dtype": "int16", "scale_factor": scale, "add_offset": (hi + lo) / 2.0,
            "_FillValue": np.int16(fill), "missing_value": np.int16(fill)}


def era5_coords(times, lat, lon):
    return {"valid_time": ("valid_time", times, {"standard_name": "time", "long_name": "time"}),
            "latitude": ("latitude", lat, {"units": "degrees_north", "standard_name": "latitude"}),
            "longitude": ("longitude", lon % 360.0, {"units": "degrees_east", "standard_name": "longitude"}),
            "number": ((), np.int64(0), {"long_name": "ensemble member numerical id"}),
            "expver": ("valid_time", np.array(["0001"] * times.size), {"long_name": "experiment version"})}


ERA5_ATTRS = {"GRIB_centre": "ecmf", "Conventions": "CF-1.7", "institution": "synthetic sample in the ERA5 layout",
              "history": "written by wavechain data/make_sample_storm.py; NOT ERA5 data"}
TIME_ENC = {"units": "seconds since 1970-01-01", "calendar": "proleptic_gregorian", "dtype": "int64"}


def write_wind(out: Path):
    lon = np.arange(11.5, 13.76, 0.25)
    lat = np.arange(38.0, 36.24, -0.25)  # descending, as ERA5
    t = np.arange(HOURS + 1.0)
    times = START + (t * 3600).astype("timedelta64[s]")
    speed, direction = wind_speed_dir(t, lon, lat)
    u, v = uv_from(speed, direction)
    lon2, lat2 = np.meshgrid(lon, lat)
    depression = 101300.0 - 1800.0 * np.exp(-0.5 * ((t[:, None, None] - 13.0) / 6.0) ** 2) \
        * np.exp(-((lon2 - 13.5) ** 2 + (lat2 - 38.5) ** 2) / 4.0)
    dims = ("valid_time", "latitude", "longitude")
    ds = xr.Dataset(
        {"u10": (dims, u.astype("float32"), {"units": "m s**-1", "long_name": "10 metre U wind component",
                                              "GRIB_paramId": 165}),
         "v10": (dims, v.astype("float32"), {"units": "m s**-1", "long_name": "10 metre V wind component",
                                              "GRIB_paramId": 166}),
         "msl": (dims, depression.astype("float32"), {"units": "Pa", "long_name": "Mean sea level pressure",
                                                      "standard_name": "air_pressure_at_mean_sea_level"})},
        coords=era5_coords(times, lat, lon), attrs=ERA5_ATTRS)
    enc = {n: pack(ds[n].values) for n in ("u10", "v10", "msl")}
    enc["valid_time"] = TIME_ENC
    write_netcdf(ds, out / "era5_wind.nc", encoding=enc)
    return ds


def write_dtm(out: Path):
    lon = np.arange(11.5, 13.751, 1 / 16)
    lat = np.arange(36.375, 38.001, 1 / 16)
    z = elevation(lon, lat).astype("float32")
    ds = xr.Dataset(
        {"elevation": (("lat", "lon"), z, {"units": "m", "long_name": "Average water depth (negative) / land height",
                                           "standard_name": "height_above_mean_sea_level", "positive": "up",
                                           "grid_mapping": "crs"}),
         "crs": ((), np.int32(0), {"grid_mapping_name": "latitude_longitude", "epsg_code": "EPSG:4326"})},
        coords={"lat": ("lat", lat, {"units": "degrees_north", "standard_name": "latitude"}),
                "lon": ("lon", lon, {"units": "degrees_east", "standard_name": "longitude"})},
        attrs={"title": "Synthetic DTM in the EMODnet Bathymetry layout (NOT EMODnet data)",
               "institution": "wavechain data/make_sample_storm.py", "Conventions": "CF-1.6",
               "vertical_datum": "LAT (as EMODnet; synthetic)"})
    write_netcdf(ds, out / "emodnet_dtm.nc", encoding={"elevation": {"_FillValue": np.float32(-99999.0)}})
    return ds


def write_waves(out: Path):
    lon = np.arange(11.0, 14.01, 0.5)
    lat = np.arange(38.5, 35.99, -0.5)
    t = np.arange(HOURS + 1.0)
    times = START + (t * 3600).astype("timedelta64[s]")
    lon2, lat2 = np.meshgrid(lon, lat)
    plon, plat = lon2.ravel(), lat2.ravel()
    dt = 600.0
    fine = np.arange(0.0, HOURS + 1e-9, dt / 3600.0)
    speed, direction = point_wind(fine, plon, plat)
    land = is_land(plon, plat)
    sea_depth = np.where(land, 1.0, shelf_depth(coast_distance(plon, plat), shelf_length()))
    hs, tp = parametric_growth(speed, direction, make_fetch(plon, plat), dt, depth=sea_depth)
    every = int(round(3600.0 / dt))
    hs, tp, direction = hs[::every], tp[::every], direction[::every]
    shape = (t.size,) + lon2.shape
    hs, tp, mwd = (np.where(land, np.nan, a).reshape(shape) for a in (hs, tp, direction % 360.0))
    mwp = tp * jonswap_period_ratio(GAMMA, -1)
    dims = ("valid_time", "latitude", "longitude")
    ds = xr.Dataset(
        {"swh": (dims, hs.astype("float32"), {"units": "m",
                                               "long_name": "Significant height of combined wind waves and swell"}),
         "pp1d": (dims, tp.astype("float32"), {"units": "s", "long_name": "Peak wave period"}),
         "mwp": (dims, mwp.astype("float32"), {"units": "s", "long_name": "Mean wave period"}),
         "mwd": (dims, mwd.astype("float32"), {"units": "degree true", "long_name": "Mean wave direction"})},
        coords=era5_coords(times, lat, lon), attrs=ERA5_ATTRS)
    enc = {n: pack(ds[n].values) for n in ("swh", "pp1d", "mwp", "mwd")}
    enc["valid_time"] = TIME_ENC
    write_netcdf(ds, out / "era5_waves.nc", encoding=enc)
    return ds


FLAG_MEANINGS = ("no_qc_performed good_data probably_good_data bad_data_that_are_potentially_correctable "
                 "bad_data value_changed value_below_detection nominal_value interpolated_value missing_value")


def buoy_series(rng):
    """Half-hourly Hs, Tp, Tm02, Tm-1,0, dir at the buoy with noise; returns (times, dict)."""
    dt = 600.0
    fine = np.arange(0.0, HOURS + 1e-9, dt / 3600.0)
    speed, direction = point_wind(fine, [BUOY["lon"]], [BUOY["lat"]])
    hs, tp = parametric_growth(speed, direction, make_fetch([BUOY["lon"]], [BUOY["lat"]]), dt,
                               depth=np.array([BUOY["depth"]]))
    every = int(round(1800.0 / dt))
    hs, tp, direction = hs[::every, 0], tp[::every, 0], direction[::every, 0]
    times = START + (fine[::every] * 3600).astype("timedelta64[s]")
    n = times.size
    series = {
        "VHM0": np.round(hs * np.exp(rng.normal(0.0, 0.07, n)), 2),
        "VTPK": np.round(tp * np.exp(rng.normal(0.0, 0.05, n)), 1),
        "VTM02": np.round(tp * jonswap_period_ratio(GAMMA, 2) * np.exp(rng.normal(0.0, 0.03, n)), 2),
        "VTM10": np.round(tp * jonswap_period_ratio(GAMMA, -1) * np.exp(rng.normal(0.0, 0.03, n)), 2),
        "VMDR": np.round((direction + rng.normal(0.0, 8.0, n)) % 360.0, 0),
    }
    return times, series, hs, tp


ANEMOMETER_HEIGHT = 4.0  # m above the sea
WIND_POWER_EXPONENT = 0.11  # Hsu, Meindl & Gilhousen (1994), open sea


def anemometer_series(rng, times):
    """WSPD (m/s at ANEMOMETER_HEIGHT) and WDIR (deg, from) at the buoy at ``times``."""
    hours = (times - START) / np.timedelta64(1, "h")
    speed, direction = point_wind(hours, [BUOY["lon"]], [BUOY["lat"]])
    n = times.size
    at_height = speed[:, 0] * (ANEMOMETER_HEIGHT / 10.0) ** WIND_POWER_EXPONENT
    return {"WSPD": np.round(at_height * np.exp(rng.normal(0.0, 0.06, n)), 1),
            "WDIR": np.round((direction[:, 0] + rng.normal(0.0, 10.0, n)) % 360.0, 0)}


def write_buoy(out: Path):
    rng = np.random.default_rng(SEED)
    times, series, hs_clean, tp_clean = buoy_series(rng)
    n = times.size
    wind = anemometer_series(rng, times)  # drawn after the waves: their values do not move
    qc = {name: np.ones(n, "int8") for name in series}
    # a few realistic defects: spikes flagged bad (4), gaps flagged missing (9), a couple of
    # values flagged probably good (2, kept by the reader)
    series["VHM0"][17] *= 2.6
    qc["VHM0"][17] = 4
    series["VTPK"][30] = 24.9
    qc["VTPK"][30] = 4
    series["VMDR"][8] = (series["VMDR"][8] + 150.0) % 360.0
    qc["VMDR"][8] = 4
    for name in series:
        series[name][[40, 41]] = np.nan
        qc[name][[40, 41]] = 9
    qc["VHM0"][[22, 23]] = 2
    qc["VTPK"][[22, 23]] = 2
    names = {"VHM0": ("Spectral significant wave height (Hm0)", "m", "sea_surface_wave_significant_height"),
             "VTPK": ("Wave period at spectral peak / peak period (Tp)", "s",
                      "sea_surface_wave_period_at_variance_spectral_density_maximum"),
             "VTM02": ("Spectral moments (0,2) wave period (Tm02)", "s",
                       "sea_surface_wave_mean_period_from_variance_spectral_density_second_frequency_moment"),
             "VTM10": ("Spectral moments (-1,0) wave period (Tm-10)", "s",
                       "sea_surface_wave_mean_period_from_variance_spectral_density_inverse_frequency_moment"),
             "VMDR": ("Mean wave direction from (Mdir)", "degree", "sea_surface_wave_from_direction")}
    names.update({"WSPD": ("Horizontal wind speed", "m s-1", "wind_speed"),
                  "WDIR": ("Wind from direction relative true north", "degree", "wind_from_direction")})
    wind_qc = {name: np.ones(n, "int8") for name in wind}
    wind["WSPD"][12] *= 3.0
    wind_qc["WSPD"][12] = 4
    data = {}
    # level 0: the wave sensor at the surface; level 1: the anemometer, DEPH < 0 (above the sea)
    for name, values in {**series, **wind}.items():
        long_name, units, standard = names[name]
        level = 1 if name in wind else 0
        column = np.full((n, 2), np.nan, "float32")
        column[:, level] = values
        flags = np.full((n, 2), 9, "int8")
        flags[:, level] = (wind_qc if name in wind else qc)[name]
        data[name] = (("TIME", "DEPTH"), column,
                      {"long_name": long_name, "units": units, "standard_name": standard,
                       "ancillary_variables": f"{name}_QC"})
        data[f"{name}_QC"] = (("TIME", "DEPTH"), flags,
                              {"long_name": "quality flag",
                               "conventions": "Copernicus Marine In Situ reference table 2",
                               "flag_values": np.arange(10, dtype="int8"), "flag_meanings": FLAG_MEANINGS})
    deph = np.zeros((n, 2), "float32")
    deph[:, 1] = -ANEMOMETER_HEIGHT
    data["DEPH"] = (("TIME", "DEPTH"), deph, {"long_name": "Depth", "units": "m", "positive": "down"})
    data["TIME_QC"] = ("TIME", np.ones(n, "int8"), {"long_name": "quality flag",
                                                    "flag_values": np.arange(10, dtype="int8"),
                                                    "flag_meanings": FLAG_MEANINGS})
    data["LATITUDE"] = ("TIME", np.full(n, BUOY["lat"], "float32"),
                        {"units": "degree_north", "standard_name": "latitude"})
    data["LONGITUDE"] = ("TIME", np.full(n, BUOY["lon"], "float32"),
                         {"units": "degree_east", "standard_name": "longitude"})
    data["POSITION_QC"] = ("TIME", np.ones(n, "int8"), {"long_name": "quality flag"})
    ds = xr.Dataset(data, coords={"TIME": ("TIME", times, {"standard_name": "time", "axis": "T"})},
                    attrs={"data_type": "OceanSITES time-series data", "format_version": "1.4",
                           "platform_code": BUOY["name"], "platform_name": "Mazara del Vallo (synthetic)",
                           "bottom_depth": f"{BUOY['depth']:g}", "institution": "wavechain data/make_sample_storm.py",
                           "Conventions": "CF-1.6 Copernicus-InSituTAC-FormatManual-1.4",
                           "source": "SYNTHETIC: CEM parametric fetch/duration growth (USACE 2002 eqs. II-2-36..38) "
                                     "along the synthetic storm wind, with noise and QC flags; not a measurement "
                                     "and not computed with wavechain's hindcast",
                           "random_seed": SEED})
    enc = {name: {"_FillValue": np.float32(9.96921e36)} for name in {**series, **wind}}
    enc.update({f"{name}_QC": {"_FillValue": np.int8(-127)} for name in {**series, **wind}})
    enc["TIME"] = {"units": "days since 1950-01-01T00:00:00Z", "dtype": "float64", "calendar": "standard"}
    write_netcdf(ds, out / "buoy_mazara.nc", encoding=enc)
    return ds, hs_clean, tp_clean


def main(out_dir=None) -> dict:
    out = Path(out_dir) if out_dir is not None else HERE / "sicily_storm"
    out.mkdir(parents=True, exist_ok=True)
    write_wind(out)
    write_dtm(out)
    write_waves(out)
    _, hs, tp = write_buoy(out)
    summary = {"peak_hs_m": float(hs.max()), "peak_time_h": float(np.argmax(hs) * 0.5),
               "tp_at_peak_s": float(tp[np.argmax(hs)]), "buoy_depth_m": float(shelf_depth(
                   coast_distance(BUOY["lon"], BUOY["lat"]), shelf_length())),
               "sizes_kB": {p.name: round(p.stat().st_size / 1024, 1) for p in sorted(out.glob("*.nc"))}}
    return summary


if __name__ == "__main__":
    print(main(sys.argv[1] if len(sys.argv) > 1 else None))
