"""ERA5 wind and EMODnet bathymetry: readers and regridding onto the computational grid.

Readers are split, as in wavespectra, into *open the file* (``xarray.open_dataset``, lazy,
``chunks=`` for dask) and *map names and units to the one convention*:

* wind: ``u10``, ``v10`` (m s-1, true east/north components) and optional ``msl`` (Pa),
  ``sst`` (K) on ``time`` (UTC), ``lat`` (ascending), ``lon`` (ascending, -180..180);
* bathymetry: ``depth`` (m, positive down, negative on land) on ``lat``, ``lon``, with the
  vertical datum recorded in ``depth.attrs["datum"]``.

Regridding is done by pure array functions (:func:`bilinear_weights`, :func:`bilinear_apply`,
:func:`time_weights`, :func:`rotate_to_grid`); :func:`wind_on_grid` and
:func:`depth_on_grid` are the thin xarray edge that checks coverage and NaNs and calls them.

Longitudes are normalised to -180..180, which joins a region straddling Greenwich that a
0..360 file splits; a region straddling the antimeridian is not supported (it raises a
coverage error).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import xarray as xr
from scipy import ndimage

from wavebase import units
from wavebase.errors import WavechainError

log = logging.getLogger(__name__)

TIME_NAMES = ("valid_time", "time", "TIME")
LAT_NAMES = ("latitude", "lat", "LAT", "LINES")
LON_NAMES = ("longitude", "lon", "LON", "COLUMNS")

#: Largest plausible |value| of each ERA5 variable; beyond it a value is an undeclared fill.
PLAUSIBLE_MAX = {"u10": 100.0, "v10": 100.0, "msl": 2.0e5, "sst": 350.0,
                 "swh": 40.0, "pp1d": 40.0, "mwp": 40.0, "mwd": 360.0, "depth": 11500.0}
WIND_SPEED_MAX = 80.0  # m/s, hourly 10 m wind (check_wind_speed)
UNITS = {"u10": "m s-1", "v10": "m s-1", "msl": "Pa", "sst": "K",
         "swh": "m", "pp1d": "s", "mwp": "s", "mwd": "degree", "depth": "m"}


# ----------------------------------------------------------------------------------------
# Opening and normalising
# ----------------------------------------------------------------------------------------
def open_dataset(path: str | Path, chunks=None) -> xr.Dataset:
    """Open a netCDF file lazily (CF decoding: packing and fill values become floats/NaN)."""
    path = Path(path)
    if not path.is_file():
        raise WavechainError(f"{path}: file not found")
    try:
        return xr.open_dataset(path, chunks=chunks)
    except (OSError, ValueError) as exc:
        raise WavechainError(f"{path}: cannot be read as netCDF ({exc})") from None


def _find(ds: xr.Dataset, names: tuple[str, ...], what: str, source: str) -> str:
    for name in names:
        if name in ds.variables or name in ds.dims:
            return name
    raise WavechainError(f"{source}: no {what} coordinate; expected one of {', '.join(names)}, "
                         f"found {', '.join(map(str, ds.variables))}")


def normalise_lonlat(ds: xr.Dataset, source: str) -> xr.Dataset:
    """Rename to ``lat``/``lon``, sort latitude ascending and map longitude to -180..180.

    A 0..360 file whose region straddles 0 E becomes one contiguous ascending axis; a point
    duplicated at 0 and 360 is kept once. The original convention is kept in
    ``lon.attrs["source_convention"]``.
    """
    lat, lon = _find(ds, LAT_NAMES, "latitude", source), _find(ds, LON_NAMES, "longitude", source)
    ds = ds.rename({lat: "lat", lon: "lon"}) if (lat, lon) != ("lat", "lon") else ds
    lon_values = np.asarray(ds["lon"].values, dtype=float)
    convention = "0..360" if np.nanmax(lon_values) > 180.0 else "-180..180"
    wrapped = (lon_values + 180.0) % 360.0 - 180.0
    ds = ds.assign_coords(lon=("lon", wrapped)).sortby("lon")
    _, unique = np.unique(ds["lon"].values, return_index=True)
    if unique.size < ds.sizes["lon"]:
        ds = ds.isel(lon=np.sort(unique))
    ds = ds.sortby("lat")
    ds["lon"].attrs.update(units="degrees_east", standard_name="longitude",
                           source_convention=convention)
    ds["lat"].attrs.update(units="degrees_north", standard_name="latitude")
    return ds


def normalise_era5(ds: xr.Dataset, variables, optional=(), member: int = 0,
                   source: str = "dataset") -> xr.Dataset:
    """Map an ERA5 single-levels dataset onto the convention of this module.

    Parameters
    ----------
    ds : xarray.Dataset
        As opened (CF-decoded), in the old (``time``, int16 packed, ``expver`` dimension) or
        new CDS layout (``valid_time``, ``number`` and ``expver`` coordinates).
    variables : sequence of str
        Required variables, e.g. ``("u10", "v10")``; a missing one raises.
    optional : sequence of str
        Variables kept when present (``msl``, ``sst``).
    member : int
        Ensemble member selected along a ``number`` dimension (default 0, the control; for
        the reanalysis ``number`` is a scalar 0 and is simply dropped).
    source : str
        File name used in messages.

    Notes
    -----
    ``expver`` as a dimension (ERA5 final 0001 vs preliminary ERA5T 0005 in one file) is
    combined by taking, at each point, the first non-NaN value along ``expver``. As a
    coordinate along time (new CDS), it is only dropped.

    Raises
    ------
    WavechainError
        Missing variable or coordinate, unknown ensemble member, non-monotonic or
        duplicated times, physically implausible values (an undeclared fill value).
    """
    missing = [v for v in variables if v not in ds.data_vars]
    if missing:
        raise WavechainError(f"{source}: required variable(s) {', '.join(missing)} missing; "
                             f"expected {', '.join(variables)}, found {', '.join(map(str, ds.data_vars))}")
    keep = list(variables) + [v for v in optional if v in ds.data_vars]
    dims = ds[variables[0]].dims
    time = next((n for n in TIME_NAMES if n in dims), None)
    if time is None:
        raise WavechainError(f"{source}: {variables[0]} has no time dimension; expected one of "
                             f"{', '.join(TIME_NAMES)}, found dims {', '.join(map(str, dims))}")
    ds = ds[keep]
    if time != "time":
        ds = ds.drop_vars([n for n in ("time",) if n in ds.variables]).rename({time: "time"})
    if "number" in ds.dims:
        members = ds["number"].values
        if member not in members:
            raise WavechainError(f"{source}: ensemble member {member} not in number={list(members)}")
        log.info("%s: selected ensemble member number=%d of %d", source, member, members.size)
        ds = ds.sel(number=member)
    if "expver" in ds.dims:
        log.info("%s: combining expver %s (first non-NaN value along expver)", source,
                 list(ds["expver"].values))
        combined = ds.isel(expver=0)
        for k in range(1, ds.sizes["expver"]):
            combined = combined.fillna(ds.isel(expver=k))
        ds = combined
    extra_dims = set(ds.dims) - {"time", "latitude", "longitude", "lat", "lon"}
    if extra_dims:
        raise WavechainError(f"{source}: unexpected dimension(s) {', '.join(sorted(extra_dims))}; "
                             "expected time, latitude, longitude (and expver/number)")
    drop = [c for c in ds.coords if c not in ("time", "latitude", "longitude", "lat", "lon")]
    ds = normalise_lonlat(ds.drop_vars(drop), source)
    times = ds["time"].values
    if times.size > 1 and not np.all(np.diff(times) > np.timedelta64(0, "ns")):
        ds = ds.sortby("time")
        if np.any(np.diff(ds["time"].values) == np.timedelta64(0, "ns")):
            raise WavechainError(f"{source}: duplicated times in {time}")
    for name in keep:
        if name in UNITS:
            ds[name] = in_units(ds[name], UNITS[name], source, name)
    ds.attrs.update(source=source, conventions_note="normalised by hindcast.forcing")
    return ds


def in_units(da: xr.DataArray, needed: str, source: str, name: str) -> xr.DataArray:
    """``da`` in the unit ``needed``: its ``units`` attribute is read with pint
    (:mod:`wavebase.units`; none = ``needed``) and the values converted, so a wind in knots
    or a height in feet is used in SI; a unit of another dimension is refused naming the file
    and variable. The attributes are kept, ``units`` set to ``needed``."""
    found = da.attrs.get("units")
    scale, offset = units.conversion(found, needed, source, name)
    attrs = dict(da.attrs)
    if (scale, offset) != (1.0, 0.0):
        log.info("%s: %s converted from %s to %s", source, name, found, needed)
        da = da * scale + offset
        attrs["units_in_file"] = str(found)
    attrs["units"] = needed
    return da.assign_attrs(attrs)


def open_era5_wind(path: str | Path, chunks=None, member: int = 0,
                   optional=("msl", "sst")) -> xr.Dataset:
    """Open ERA5 10 m wind (``u10``, ``v10``, optional ``msl``, ``sst``) lazily, normalised.

    See :func:`normalise_era5` for the layouts accepted. ``chunks`` is passed to xarray
    (e.g. ``{"time": 24}``) to read a big file with dask.
    """
    return normalise_era5(open_dataset(path, chunks), ("u10", "v10"), optional, member, str(path))


def open_bathymetry(path: str | Path, chunks=None, datum: str | None = None) -> xr.Dataset:
    """Open an EMODnet (or GEBCO) DTM and return ``depth``, metres positive down.

    Layouts: ``elevation`` (m, negative below sea, land > 0) on ``lat``/``lon`` (EMODnet
    current tiles, GEBCO), or ``DEPTH`` positive down on ``LINES``/``COLUMNS`` or
    ``lat``/``lon`` (older EMODnet tiles). The layout found is logged and kept in
    ``depth.attrs["source_layout"]``. Land has negative depth (height above the datum);
    missing values stay NaN (handled by :func:`depth_on_grid`).

    Parameters
    ----------
    datum : str, optional
        Vertical datum; by default ``"MSL"`` when the file says GEBCO, else ``"LAT"``
        (EMODnet depths refer to Lowest Astronomical Tide).
    """
    source = str(path)
    ds = open_dataset(path, chunks)
    if "elevation" in ds.data_vars or "DEPTH" in ds.data_vars:
        name = "elevation" if "elevation" in ds.data_vars else "DEPTH"
        # the CF attribute "positive" says which way the file counts; without it, elevation
        # counts up (EMODnet, GEBCO) and DEPTH down (old EMODnet tiles)
        positive = str(ds[name].attrs.get("positive", "up" if name == "elevation" else "down")).lower()
        if positive not in ("up", "down"):
            raise WavechainError(f"{source}: {name} has positive = {positive!r}; expected 'up' or 'down' (CF)")
        value = in_units(ds[name], "m", source, name)
        depth = -value if positive == "up" else value
        layout = (f"{name} (m, positive {positive}"
                  + ("; land > 0)" if positive == "up" else "; old EMODnet tile)" if name == "DEPTH" else ")"))
    else:
        raise WavechainError(f"{source}: no bathymetry variable; expected 'elevation' (EMODnet, "
                             f"GEBCO) or 'DEPTH' (old EMODnet tiles), found {', '.join(map(str, ds.data_vars))}")
    if datum is None:
        text = " ".join(str(ds.attrs.get(k, "")) for k in ("title", "institution", "source", "summary"))
        datum = "MSL" if "GEBCO" in text.upper() else "LAT"
    log.info("%s: bathymetry layout %s, vertical datum %s", source, layout, datum)
    out = normalise_lonlat(xr.Dataset({"depth": depth}), source)
    out["depth"].attrs = {"units": "m", "positive": "down", "long_name": f"sea floor depth below {datum}",
                          "datum": datum, "source_layout": layout}
    if datum == "MSL":  # CF has no standard name for depth below Lowest Astronomical Tide
        out["depth"].attrs["standard_name"] = "sea_floor_depth_below_sea_level"
    out.attrs["source"] = source
    return out


# ----------------------------------------------------------------------------------------
# Pure regridding kernels
# ----------------------------------------------------------------------------------------
def bilinear_weights(src_x, src_y, tgt_x, tgt_y):
    """Cell indices and weights for bilinear interpolation from a regular lon/lat grid.

    For a target (x, y) in the source cell [x_i, x_i+1] x [y_j, y_j+1]
    f = (1-wx)(1-wy) f_ij + wx (1-wy) f_i+1,j + (1-wx) wy f_i,j+1 + wx wy f_i+1,j+1,
    wx = (x - x_i)/(x_i+1 - x_i), wy likewise.

    Parameters
    ----------
    src_x, src_y : 1-D arrays, strictly ascending (degrees).
    tgt_x, tgt_y : arrays of one shape (e.g. the 2-D node lon/lat of a curvilinear grid).

    Returns
    -------
    i, j : int arrays of the lower-left corner; wx, wy : float weights in [0, 1].
    Targets outside the source are clamped; check coverage before (:func:`check_region`).
    """
    src_x, src_y = np.asarray(src_x, float), np.asarray(src_y, float)
    tgt_x, tgt_y = np.asarray(tgt_x, float), np.asarray(tgt_y, float)
    i = np.clip(np.searchsorted(src_x, tgt_x, side="right") - 1, 0, src_x.size - 2)
    j = np.clip(np.searchsorted(src_y, tgt_y, side="right") - 1, 0, src_y.size - 2)
    wx = np.clip((tgt_x - src_x[i]) / (src_x[i + 1] - src_x[i]), 0.0, 1.0)
    wy = np.clip((tgt_y - src_y[j]) / (src_y[j + 1] - src_y[j]), 0.0, 1.0)
    return i, j, wx, wy


def bilinear_apply(field, i, j, wx, wy):
    """Apply :func:`bilinear_weights` to ``field[..., y, x]``; returns ``[..., *i.shape]``."""
    f = np.asarray(field)
    return ((1 - wx) * (1 - wy) * f[..., j, i] + wx * (1 - wy) * f[..., j, i + 1]
            + (1 - wx) * wy * f[..., j + 1, i] + wx * wy * f[..., j + 1, i + 1])


def time_weights(src_times, tgt_times):
    """Index k and weight w so that f(t) = (1-w) f[k] + w f[k+1] (linear in time).

    Times are ``datetime64``; targets must lie within the source (see :func:`check_period`).
    """
    src = np.asarray(src_times, "datetime64[ns]").astype(np.int64).astype(float)
    tgt = np.atleast_1d(np.asarray(tgt_times, "datetime64[ns]")).astype(np.int64).astype(float)
    if src.size == 1:
        return np.zeros(tgt.size, int), np.zeros(tgt.size)
    k = np.clip(np.searchsorted(src, tgt, side="right") - 1, 0, src.size - 2)
    w = np.clip((tgt - src[k]) / (src[k + 1] - src[k]), 0.0, 1.0)
    return k, w


def rotate_to_grid(u, v, convergence_deg, grid_angle_deg=0.0):
    """Rotate true east/north vector components into grid-axis components.

    The grid x axis points along projected easting turned counter-clockwise by
    ``grid_angle_deg``. pyproj's ``meridian_convergence`` gamma is the angle from true
    north to grid (projected) north, positive clockwise (PROJ ``proj_factors``; checked in
    the tests against a geodesic step projected with the same CRS), so a vector of true
    azimuth beta has grid azimuth beta - gamma, i.e. it is turned counter-clockwise by gamma:

        [ux, uy] = R(gamma - alpha) [u, v],   R(a) = [[cos a, -sin a], [sin a, cos a]].

    Parameters
    ----------
    u, v : arrays, true eastward and northward components (m s-1).
    convergence_deg : array, meridian convergence gamma (degrees).
    grid_angle_deg : float or array, grid rotation alpha (degrees, counter-clockwise).
    """
    a = np.deg2rad(np.asarray(convergence_deg, float) - np.asarray(grid_angle_deg, float))
    c, s = np.cos(a), np.sin(a)
    return c * u - s * v, s * u + c * v


def meridian_convergence(crs, lon, lat):
    """Meridian convergence (degrees) of projection ``crs`` at lon/lat, from pyproj.

    ``crs`` is anything :class:`pyproj.Proj` accepts (``"EPSG:32633"``, a PROJ string).
    """
    from pyproj import Proj

    proj = crs if isinstance(crs, Proj) else Proj(crs)
    lon, lat = np.asarray(lon, float), np.asarray(lat, float)
    factors = proj.get_factors(lon.ravel(), lat.ravel())
    return np.asarray(factors.meridian_convergence, float).reshape(lon.shape)


def fill_nearest(field, valid=None):
    """Replace NaN cells of each 2-D slice of ``field[..., y, x]`` by the nearest valid one.

    Returns the filled copy and the number of cells filled. A slice with no valid value
    is left all-NaN (the caller raises).
    """
    f = np.array(field, dtype=float, copy=True)
    flat = f.reshape((-1,) + f.shape[-2:])
    filled = 0
    for k in range(flat.shape[0]):
        bad = ~np.isfinite(flat[k]) if valid is None else ~valid
        if bad.any() and not bad.all():
            idx = ndimage.distance_transform_edt(bad, return_distances=False, return_indices=True)
            flat[k] = flat[k][tuple(idx)]
            filled += int(bad.sum())
    return f, filled


def open_grid_file(path: str | Path) -> dict:
    """Read a curvilinear grid: 2-D node longitudes and latitudes, optionally a mask and depth.

    The coordinates are the variables whose ``standard_name`` is ``longitude`` / ``latitude``
    (CF), else ``lon``/``longitude`` and ``lat``/``latitude``, shaped [ny, nx] (any two
    dimension names). ``mask`` (1 = computed sea node, 0 = land) and ``depth`` (m, positive
    down; or ``elevation``, positive up) are optional. A grid whose first cell is
    left-handed (j running clockwise of i, e.g. latitude falling along j on an eastward i) is
    flipped along j, as the solver needs a right-handed grid; the flip is logged.

    Returns
    -------
    dict with ``lon``, ``lat`` (float64 [ny, nx], degrees) and ``mask`` (bool) and
    ``depth`` (m) or None each, and ``flipped`` (bool).

    Raises
    ------
    WavechainError
        A missing file or coordinate, coordinates that are not 2-D of one shape with at least
        3 x 3 nodes, non-finite node coordinates, or a mask or depth of another shape.
    """
    source = str(path)
    ds = open_dataset(path)

    def find(standard, names):
        for name, var in ds.variables.items():
            if var.attrs.get("standard_name") == standard:
                return name
        for name in names:
            if name in ds.variables:
                return name
        raise WavechainError(f"{source}: no node {standard}; expected a 2-D variable with standard_name "
                             f"'{standard}' or named {' or '.join(names)}")

    lon_name, lat_name = find("longitude", ("lon", "longitude")), find("latitude", ("lat", "latitude"))
    lon, lat = ds[lon_name], ds[lat_name]
    if lon.ndim != 2 or lon.dims != lat.dims:
        raise WavechainError(f"{source}: {lon_name}, {lat_name}: expected 2-D node coordinates on the same two "
                             f"dimensions, got {lon.dims} and {lat.dims}")
    out = {"lon": np.asarray(lon.values, float), "lat": np.asarray(lat.values, float)}
    if min(out["lon"].shape) < 3:
        raise WavechainError(f"{source}: {lon_name}: expected at least 3 x 3 nodes, got {out['lon'].shape}")
    if not (np.isfinite(out["lon"]).all() and np.isfinite(out["lat"]).all()):
        raise WavechainError(f"{source}: {lon_name}, {lat_name}: every node needs finite coordinates (mark land "
                             "nodes with mask = 0, not with missing coordinates)")
    out["lon"] = (out["lon"] + 180.0) % 360.0 - 180.0
    for key, names, sign in (("mask", ("mask",), 1.0), ("depth", ("depth", "elevation"), 1.0)):
        name = next((n for n in names if n in ds.variables), None)
        if name is None:
            out[key] = None
            continue
        var = ds[name]
        if var.dims != lon.dims:
            raise WavechainError(f"{source}: {name}: expected the node dimensions {lon.dims}, got {var.dims}")
        values = np.asarray(var.values, float)
        out[key] = (np.nan_to_num(values, nan=0.0) > 0.5) if key == "mask" else (-values if name == "elevation"
                                                                                 else values)
    # handedness of the first cell, from local east/north components
    c = np.cos(np.deg2rad(out["lat"][0, 0]))
    di = np.array([(out["lon"][0, 1] - out["lon"][0, 0]) * c, out["lat"][0, 1] - out["lat"][0, 0]])
    dj = np.array([(out["lon"][1, 0] - out["lon"][0, 0]) * c, out["lat"][1, 0] - out["lat"][0, 0]])
    out["flipped"] = bool(di[0] * dj[1] - di[1] * dj[0] < 0)
    if out["flipped"]:
        log.info("%s: node j runs clockwise of i; flipped along j for a right-handed grid", source)
        for key in ("lon", "lat", "mask", "depth"):
            if out[key] is not None:
                out[key] = out[key][::-1].copy()
    log.info("%s: curvilinear grid %d x %d nodes%s%s", source, out["lon"].shape[1], out["lon"].shape[0],
             ", mask" if out["mask"] is not None else "", ", depth" if out["depth"] is not None else "")
    return out


# ----------------------------------------------------------------------------------------
# Coverage checks and the xarray edge
# ----------------------------------------------------------------------------------------
def check_period(ds: xr.Dataset, start, end, variable: str) -> None:
    """Raise unless ``ds.time`` covers [start, end] (file, variable and ranges in the message)."""
    start, end = np.datetime64(start, "ns"), np.datetime64(end, "ns")
    t0, t1 = ds["time"].values[0], ds["time"].values[-1]
    if start < t0 or end > t1:
        raise WavechainError(
            f"{ds.attrs.get('source', 'dataset')}: {variable} does not cover the requested period "
            f"{np.datetime_as_string(start, 'm')} to {np.datetime_as_string(end, 'm')}; "
            f"available {np.datetime_as_string(t0, 'm')} to {np.datetime_as_string(t1, 'm')}")


class RegionNotCovered(WavechainError):
    """An input's lon/lat grid does not cover the points asked for (:func:`check_region`)."""


def check_region(ds: xr.Dataset, lon, lat, variable: str) -> None:
    """Raise :class:`RegionNotCovered` unless the lon/lat grid of ``ds`` covers every target point."""
    lon, lat = np.asarray(lon, float), np.asarray(lat, float)
    lon = (lon + 180.0) % 360.0 - 180.0
    x, y = ds["lon"].values, ds["lat"].values
    if x.size < 2 or y.size < 2:
        raise WavechainError(f"{ds.attrs.get('source', 'dataset')}: {variable} needs at least 2x2 "
                             f"points to interpolate, has lat {y.size} x lon {x.size}")
    eps = 1e-9
    if lon.min() < x[0] - eps or lon.max() > x[-1] + eps or lat.min() < y[0] - eps or lat.max() > y[-1] + eps:
        raise RegionNotCovered(
            f"{ds.attrs.get('source', 'dataset')}: {variable} does not cover the requested region "
            f"lon {lon.min():.3f}..{lon.max():.3f}, lat {lat.min():.3f}..{lat.max():.3f}; "
            f"available lon {x[0]:.3f}..{x[-1]:.3f}, lat {y[0]:.3f}..{y[-1]:.3f}")


def check_plausible(values, name: str, source: str) -> None:
    """Raise if a field holds values no real field has (an undeclared fill value)."""
    limit = PLAUSIBLE_MAX.get(name)
    if limit is None:
        return
    finite = np.asarray(values)[np.isfinite(values)]
    if finite.size and np.abs(finite).max() > limit:
        raise WavechainError(f"{source}: {name} has values up to {np.abs(finite).max():.6g}, "
                             f"beyond the plausible {limit:g} {UNITS.get(name, '')}: an undeclared "
                             "fill value? Declare _FillValue/missing_value in the file")


def check_lower_bound(block: xr.Dataset, name: str, raw_name: str, source: str, minimum: float,
                      inclusive: bool = True) -> None:
    """Raise, naming the variable, time, place and value, where the field ``block[name]``
    (time, lat, lon) falls below ``minimum`` (or reaches it, with ``inclusive=False``): a
    negative wave height or a zero period is no sea state, and using it as given would
    silently change the forcing."""
    values = np.asarray(block[name].values, float)
    with np.errstate(invalid="ignore"):
        bad = (values < minimum) if inclusive else (values <= minimum)
    relation = ">=" if inclusive else ">"
    _refuse_where(block, block[name].dims, values, bad, source, f"{raw_name} =", UNITS.get(raw_name, ""),
                  f"expected {relation} {minimum:g}")


def check_wind_speed(block: xr.Dataset, source: str, u=None, v=None, maximum: float = WIND_SPEED_MAX) -> None:
    """Raise, naming time, place and value, where the 10 m wind speed of ``block`` (u10, v10
    on time, lat, lon, m/s; or the arrays ``u``, ``v`` on its grid) exceeds ``maximum``:
    hourly 10 m winds beyond 80 m/s are not met even in the strongest tropical cyclones (their
    peak 1-min sustained winds are about that), so such a value is a unit or packing error
    (knots read as m/s make 1.94 times the wind)."""
    u = np.asarray(block["u10"].values if u is None else u, float)
    v = np.asarray(block["v10"].values if v is None else v, float)
    speed = np.hypot(u, v)
    with np.errstate(invalid="ignore"):
        bad = speed > maximum
    _refuse_where(block, block["u10"].dims, speed, bad, source, "10 m wind speed", "m s-1",
                  f"expected at most {maximum:g} m s-1 (units knots or km/h read as m/s?)")


def _refuse_where(block: xr.Dataset, dims, values, bad, source: str, what: str, units: str, expected: str) -> None:
    """The one error of the range checks: the first bad value with its time and place."""
    if not bad.any():
        return
    k = np.unravel_index(int(np.flatnonzero(bad.ravel())[0]), values.shape)
    where = dict(zip(dims, k))
    time = str(block["time"].values[where["time"]])[:19] if "time" in where else "-"
    lon = float(block["lon"].values[where["lon"]]) if "lon" in where else float("nan")
    lat = float(block["lat"].values[where["lat"]]) if "lat" in where else float("nan")
    raise WavechainError(f"{source}: {what} {values[k]:.6g} {units} at {time} UTC, lon {lon:.4f}, lat {lat:.4f} "
                         f"({int(bad.sum())} value(s) in all); {expected}: mask or correct them in the file")


def subset(ds: xr.Dataset, lon, lat, start=None, end=None) -> xr.Dataset:
    """The smallest block of ``ds`` (one source cell of margin) that brackets the targets
    in space and the period in time, so only that block is read from a big lazy file."""
    lon = (np.asarray(lon, float) + 180.0) % 360.0 - 180.0
    lat = np.asarray(lat, float)
    x, y = ds["lon"].values, ds["lat"].values
    i0 = max(np.searchsorted(x, lon.min(), side="right") - 2, 0)
    i1 = min(np.searchsorted(x, lon.max(), side="left") + 2, x.size)
    j0 = max(np.searchsorted(y, lat.min(), side="right") - 2, 0)
    j1 = min(np.searchsorted(y, lat.max(), side="left") + 2, y.size)
    out = ds.isel(lon=slice(i0, i1), lat=slice(j0, j1))
    if start is not None and "time" in ds.dims:
        t = ds["time"].values
        k0 = max(np.searchsorted(t, np.datetime64(start, "ns"), side="right") - 1, 0)
        k1 = min(np.searchsorted(t, np.datetime64(end, "ns"), side="left") + 1, t.size)
        out = out.isel(time=slice(k0, k1))
    return out


def _nan_checked(values, name: str, source: str, nan_policy: str):
    check_plausible(values, name, source)
    n_bad = int((~np.isfinite(values)).sum())
    if n_bad == 0:
        return values
    if nan_policy == "error":
        raise WavechainError(f"{source}: {name} has {n_bad} NaN/fill value(s) in the region "
                             "needed; expected finite values (or pass nan_policy='nearest')")
    if nan_policy != "nearest":
        raise WavechainError(f"nan_policy: expected 'error' or 'nearest', got {nan_policy!r}")
    filled, count = fill_nearest(values)
    if not np.isfinite(filled).all():
        raise WavechainError(f"{source}: {name} is all NaN/fill in at least one time slice of "
                             "the region needed; nothing valid to fill from")
    log.warning("%s: %s: %d NaN/fill value(s) replaced by the nearest valid value", source, name, count)
    return filled


def wind_on_grid(wind: xr.Dataset, lon, lat, start, end, convergence_deg=0.0,
                 grid_angle_deg=0.0, nan_policy: str = "nearest") -> xr.Dataset:
    """Interpolate ERA5 wind bilinearly onto grid nodes and rotate it into grid axes.

    Parameters
    ----------
    wind : xarray.Dataset
        From :func:`open_era5_wind`.
    lon, lat : 2-D arrays (degrees) of the grid nodes, shape (ny, nx).
    start, end : datetime-like, the run period; the file must cover it.
    convergence_deg : array (ny, nx) or float
        Meridian convergence at the nodes (:func:`meridian_convergence`).
    grid_angle_deg : float or array
        Rotation of the grid x axis from projected easting (degrees, counter-clockwise).
    nan_policy : {"nearest", "error"}
        NaN or masked wind in the stencil: replace by the nearest valid source value (the
        count is logged as a warning) or raise.

    Returns
    -------
    xarray.Dataset
        ``u10``, ``v10`` (true east/north, m s-1) and ``ux``, ``uy`` (grid axes) on
        (time, y, x) at the source times bracketing the period; use :func:`wind_at` for
        linear interpolation in time.
    """
    source = wind.attrs.get("source", "dataset")
    check_period(wind, start, end, "u10/v10")
    check_region(wind, lon, lat, "u10/v10")
    block = subset(wind, lon, lat, start, end)
    i, j, wx, wy = bilinear_weights(block["lon"].values, block["lat"].values,
                                    (np.asarray(lon) + 180.0) % 360.0 - 180.0, lat)
    checked = {name: _nan_checked(np.asarray(block[name].values, float), name, source, nan_policy)
               for name in ("u10", "v10")}
    check_wind_speed(block, source, checked["u10"], checked["v10"])
    out = {name: bilinear_apply(values, i, j, wx, wy) for name, values in checked.items()}
    ux, uy = rotate_to_grid(out["u10"], out["v10"], convergence_deg, grid_angle_deg)
    dims = ("time", "y", "x")
    attrs = {"units": "m s-1"}
    return xr.Dataset(
        {"u10": (dims, out["u10"], {**attrs, "long_name": "10 m wind, eastward component"}),
         "v10": (dims, out["v10"], {**attrs, "long_name": "10 m wind, northward component"}),
         "ux": (dims, ux, {**attrs, "long_name": "10 m wind along grid x axis"}),
         "uy": (dims, uy, {**attrs, "long_name": "10 m wind along grid y axis"})},
        coords={"time": block["time"].values, "lon": (("y", "x"), np.asarray(lon, float)),
                "lat": (("y", "x"), np.asarray(lat, float))},
        attrs={"source": source})


def wind_at(grid_wind: xr.Dataset, time, names=("ux", "uy")):
    """Fields of :func:`wind_on_grid` at one time, linear in time; tuple of arrays."""
    t = np.datetime64(time, "ns")
    check_period(grid_wind, t, t, "/".join(names))
    k, w = time_weights(grid_wind["time"].values, t)
    k, w = int(k[0]), float(w[0])
    result = []
    for name in names:
        a = grid_wind[name].values
        result.append(a[k] if w == 0.0 else (1 - w) * a[k] + w * a[k + 1])
    return tuple(result)


def depth_on_grid(bathy: xr.Dataset, lon, lat, method: str = "sample",
                  nan_policy: str = "nearest") -> np.ndarray:
    """Model depth at grid nodes (m, positive down; negative = land above datum).

    Parameters
    ----------
    bathy : xarray.Dataset from :func:`open_bathymetry`.
    lon, lat : 2-D node coordinates (degrees), shape (ny, nx).
    method : {"sample", "mean"}
        ``"sample"``: bilinear interpolation of the DTM at the node. ``"mean"``: average of
        the DTM points whose nearest node is this one (the node's cell, for a DTM finer
        than the grid); a node that catches no DTM point (DTM coarser than the grid) falls
        back to ``"sample"`` and the count is logged.
    nan_policy : {"nearest", "error"}
        DTM NaN (no data) near the grid: nearest valid DTM value (logged) or raise.
    """
    from scipy.spatial import cKDTree

    source = bathy.attrs.get("source", "dataset")
    check_region(bathy, lon, lat, "depth")
    block = subset(bathy, lon, lat)
    values = _nan_checked(np.asarray(block["depth"].values, float), "depth", source, nan_policy)
    lon = (np.asarray(lon, float) + 180.0) % 360.0 - 180.0
    lat = np.asarray(lat, float)
    sampled = bilinear_apply(values, *bilinear_weights(block["lon"].values, block["lat"].values, lon, lat))
    if method == "sample":
        return sampled
    if method != "mean":
        raise WavechainError(f"depth method: expected 'sample' or 'mean', got {method!r}")
    # Local equirectangular metres about the grid centre: accurate to << a cell for a
    # regional grid, and all we need to assign DTM points to their nearest node.
    lat0 = np.deg2rad(lat.mean())
    scale = np.array([6371e3 * np.cos(lat0) * np.pi / 180, 6371e3 * np.pi / 180])
    nodes = np.column_stack([lon.ravel(), lat.ravel()]) * scale
    glon, glat = np.meshgrid(block["lon"].values, block["lat"].values)
    points = np.column_stack([glon.ravel(), glat.ravel()]) * scale
    dist, owner = cKDTree(nodes).query(points)
    # Keep only DTM points within one local node spacing of their node (not far outside).
    spacing = cKDTree(nodes).query(nodes, k=2)[0][:, 1]
    near = dist <= spacing[owner]
    total = np.bincount(owner[near], weights=values.ravel()[near], minlength=nodes.shape[0])
    count = np.bincount(owner[near], minlength=nodes.shape[0])
    mean = np.where(count > 0, total / np.maximum(count, 1), sampled.ravel())
    n_fallback = int((count == 0).sum())
    if n_fallback:
        log.info("%s: depth cell mean: %d of %d node(s) hold no DTM point, bilinear sample used",
                 source, n_fallback, count.size)
    return mean.reshape(lon.shape)
