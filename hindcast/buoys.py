"""Wave-buoy records: readers for three layouts, one convention, and co-location on the grid.

Every reader returns a :class:`BuoyRecord`: a pandas DataFrame indexed by UTC time with
columns ``hs`` (m), ``tp`` (s), ``tm02`` (s), ``dir`` (nautical degrees, coming from,
clockwise from true north) and, when the file has them, ``tm10`` (s) and the anemometer's
``wspd`` (m/s, at the anemometer's height) and ``wdir`` (nautical degrees, coming from), plus
the site name and position, the anemometer height when the file states it, and a count of
every value dropped and why. Missing and flagged values are dropped (NaN in the frame) and
counted, never used.

Layouts (docs/conventions.md):

* Copernicus Marine in-situ netCDF: ``TIME``, ``VHM0``, ``VTPK``, ``VTM02``, ``VTM10``,
  ``VMDR`` (``VAVH`` for the height and ``VTZA`` for Tm02 where the spectral ones are
  absent), QC flags ``<VAR>_QC`` (OceanSITES/Copernicus scale: 0 no QC, 1 good, 2
  probably good, 3 bad but correctable, 4 bad, 5 changed, 7 nominal, 8 interpolated,
  9 missing). Flags 1 and 2 are kept by default. The anemometer's ``WSPD``, ``WDIR`` are read
  from the ``DEPTH`` level that holds them, whose ``DEPH`` (positive down, so negative above
  the sea) gives the anemometer height.
* NDBC standard meteorological text: ``#YY MM DD hh mm ... WVHT DPD APD MWD ...``, with
  99.00 / 999 (or ``MM``) for missing. APD is the average (zero-crossing, m0/m2) period,
  hence ``tm02``; MWD is the direction at the dominant period; WSPD, WDIR the wind (the
  anemometer height is station metadata, not in the file).
* Plain CSV with a header ``time,hs,tp,tm02,dir`` (times UTC; ISO 8601), optionally ``tm10``,
  ``wspd``, ``wdir``.
"""

from __future__ import annotations

import dataclasses
import logging
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from wavebase.errors import WavechainError

log = logging.getLogger(__name__)

COLUMNS = ("hs", "tp", "tm02", "dir")
COPERNICUS = {"VHM0": "hs", "VTPK": "tp", "VTM02": "tm02", "VTM10": "tm10", "VMDR": "dir"}
#: Zero-crossing variants read where the spectral variable is absent (logged): VAVH, the mean
#: height of the highest third of the waves (H1/3, a few per cent below Hm0 in deep water,
#: Forristall 1978), for hs; VTZA, the mean zero-crossing period (Tz ~ Tm02), for tm02.
COPERNICUS_FALLBACK = {"VAVH": ("VHM0", "hs"), "VTZA": ("VTM02", "tm02")}
COPERNICUS_WIND = {"WSPD": "wspd", "WDIR": "wdir"}
NDBC = {"WVHT": "hs", "DPD": "tp", "APD": "tm02", "MWD": "dir", "WSPD": "wspd", "WDIR": "wdir"}
NDBC_MISSING = {"WVHT": 99.0, "DPD": 99.0, "APD": 99.0, "MWD": 999.0, "WSPD": 99.0, "WDIR": 999.0}
WIND_COLUMNS = ("wspd", "wdir")
#: Physical range of each variable; values outside are dropped as "out of range".
VALID_RANGE = {"hs": (0.0, 30.0), "tp": (0.5, 40.0), "tm02": (0.5, 40.0), "tm10": (0.5, 40.0),
               "dir": (0.0, 360.0), "wspd": (0.0, 80.0), "wdir": (0.0, 360.0)}
ATTRS = {"hs": {"units": "m", "standard_name": "sea_surface_wave_significant_height"},
         "tp": {"units": "s", "standard_name": "sea_surface_wave_period_at_variance_spectral_density_maximum"},
         "tm02": {"units": "s",
                  "standard_name": "sea_surface_wave_mean_period_from_variance_spectral_density_"
                                   "second_frequency_moment"},
         "tm10": {"units": "s",
                  "standard_name": "sea_surface_wave_mean_period_from_variance_spectral_density_"
                                   "inverse_frequency_moment"},
         "dir": {"units": "degree", "standard_name": "sea_surface_wave_from_direction",
                 "convention": "nautical: coming from, clockwise from true north"},
         "wspd": {"units": "m s-1", "standard_name": "wind_speed", "comment": "at the anemometer height"},
         "wdir": {"units": "degree", "standard_name": "wind_from_direction",
                  "convention": "nautical: coming from, clockwise from true north"}}


@dataclasses.dataclass
class BuoyRecord:
    """A buoy series in the project convention.

    Attributes
    ----------
    data : pandas.DataFrame, index ``time`` (UTC, tz-naive datetime64[ns]); columns as above.
    site : str; lon, lat : float (degrees; NaN if the file has no position);
    depth : float, water depth at the site (m) if the file states it, else NaN.
    source : str, file read; layout : str, which reader.
    dropped : Counter mapping (variable, reason) to the number of values dropped.
    anemometer_height : float, height of the wind sensor above the sea (m) if the file states
        it, else NaN.
    """

    data: pd.DataFrame
    site: str
    lon: float
    lat: float
    depth: float
    source: str
    layout: str
    dropped: Counter
    anemometer_height: float = np.nan

    def report(self) -> str:
        """One line per variable: values kept and values dropped, by reason."""
        lines = [f"{self.source} ({self.layout}), site {self.site}:"]
        for name in self.data.columns:
            reasons = ", ".join(f"{n} {r}" for (v, r), n in sorted(self.dropped.items()) if v == name)
            lines.append(f"  {name}: {int(self.data[name].notna().sum())} kept"
                         + (f"; dropped {reasons}" if reasons else ""))
        return "\n".join(lines)

    def to_xarray(self):
        """The record as an xarray Dataset on ``time`` with CF attributes."""
        ds = self.data.to_xarray()
        for name in ds.data_vars:
            ds[name].attrs.update(ATTRS.get(name, {}))
        ds.attrs.update(site=self.site, lon=self.lon, lat=self.lat, depth=self.depth,
                        source=self.source, layout=self.layout, anemometer_height=self.anemometer_height)
        return ds


def _range_filter(frame: pd.DataFrame, dropped: Counter) -> pd.DataFrame:
    for name in frame.columns:
        lo, hi = VALID_RANGE.get(name, (-np.inf, np.inf))
        values = frame[name]
        bad = values.notna() & ((values < lo) | (values > hi))
        if bad.any():
            dropped[(name, f"outside {lo:g}..{hi:g}")] += int(bad.sum())
            frame.loc[bad, name] = np.nan
    for name in ("dir", "wdir"):
        if name in frame:
            frame[name] = frame[name] % 360.0
    return frame


def _finish(frame, site, lon, lat, depth, source, layout, dropped, anemometer_height=np.nan) -> BuoyRecord:
    frame = _range_filter(frame, dropped)
    frame.index = pd.DatetimeIndex(frame.index).as_unit("ns")
    frame = frame.dropna(how="all").sort_index()
    frame = frame[~frame.index.duplicated(keep="first")]
    frame.index.name = "time"
    if "hs" not in frame or frame["hs"].notna().sum() == 0:
        why = ", ".join(f"{n} {r}" for (v, r), n in sorted(dropped.items()) if v == "hs") or "no records"
        raise WavechainError(f"{source}: no valid significant wave height left ({why}); "
                             "expected at least one good value")
    record = BuoyRecord(frame, site, float(lon), float(lat), float(depth), source, layout, dropped,
                        float(anemometer_height))
    log.info("%s", record.report())
    return record


def _copernicus_level(da, source: str) -> dict:
    """Index along each non-TIME dimension of the height (``DEPTH``, ...): the level holding the
    most finite values (the first on a tie), so a file whose first ``DEPTH`` row is empty
    (several sensors, or a placeholder level) is read from the level that has the data."""
    values = np.asarray(da.values, float)
    others = [d for d in da.dims if d != "TIME"]
    if not others or values.size == 0 or all(da.sizes[d] == 1 for d in others):
        return {}
    counts = np.isfinite(values).sum(axis=da.dims.index("TIME"))
    best = np.unravel_index(int(np.argmax(counts)), counts.shape)
    level = {d: int(k) for d, k in zip(others, best)}
    log.info("%s: %s has %s; reading level %s (%d finite values)", source, da.name,
             ", ".join(f"{d}={da.sizes[d]}" for d in others), level, int(counts[best]))
    return level


def _copernicus_values(ds, var, column, level, keep_qc, row_ok, dropped, source) -> np.ndarray:
    """One variable at its ``DEPTH`` level, with its QC and TIME_QC flags applied (dropped
    values counted under ``column``)."""
    da = ds[var]
    values = np.asarray(da.isel({d: level.get(d, 0) for d in da.dims if d != "TIME"}).values, float)
    missing = ~np.isfinite(values)
    if missing.any():
        dropped[(column, "missing")] += int(missing.sum())
    if f"{var}_QC" in ds:
        qc_da = ds[f"{var}_QC"]
        qc = np.asarray(qc_da.isel({d: level.get(d, 0) for d in qc_da.dims if d != "TIME"}).values)
        qc = np.where(np.isfinite(qc.astype(float)), qc.astype(float), 9).astype(int)
        for flag in np.unique(qc[~missing & ~np.isin(qc, keep_qc)]):
            dropped[(column, f"QC flag {flag}")] += int((qc[~missing] == flag).sum())
        values = np.where(np.isin(qc, keep_qc), values, np.nan)
    else:
        log.info("%s: %s has no %s_QC; values used unflagged", source, var, var)
    n_time_bad = int((~row_ok & np.isfinite(values)).sum())
    if n_time_bad:
        dropped[(column, "TIME_QC")] += n_time_bad
    return np.where(row_ok, values, np.nan)


def read_copernicus(path, keep_qc=(1, 2), site=None) -> BuoyRecord:
    """Read a Copernicus Marine in-situ wave file (see module notes for the layout).

    Parameters
    ----------
    keep_qc : tuple of int
        QC flags kept (default 1 good, 2 probably good); others are dropped and counted.
        A variable without a ``_QC`` companion is kept as is (and logged).
    site : str, optional; default the ``platform_code`` attribute or the file stem.
    """
    import xarray as xr

    source = str(path)
    if not Path(path).is_file():
        raise WavechainError(f"{source}: file not found")
    with xr.open_dataset(path) as ds:
        if "TIME" not in ds.variables:
            raise WavechainError(f"{source}: no TIME variable; expected the Copernicus in-situ layout")
        names = dict(COPERNICUS)
        for var, (primary, column) in COPERNICUS_FALLBACK.items():
            if primary not in ds.data_vars and var in ds.data_vars:
                log.info("%s: no %s; %s read as %s (%s)", source, primary, var, column,
                         "H1/3, zero-crossing" if column == "hs" else "Tz, zero-crossing")
                names[var] = column
        present = [v for v in names if v in ds.data_vars]
        height = next((v for v in present if names[v] == "hs"), None)
        if height is None:
            raise WavechainError(f"{source}: no wave height; expected VHM0 (or VAVH), with some of "
                                 f"{', '.join(COPERNICUS)}, found {', '.join(map(str, ds.data_vars))}")
        time = pd.DatetimeIndex(ds["TIME"].values)
        dropped: Counter = Counter()
        row_ok = np.ones(time.size, bool)
        if "TIME_QC" in ds:
            tqc = np.asarray(ds["TIME_QC"].values).ravel()
            row_ok = np.isin(tqc, keep_qc)
        columns = {}
        level = _copernicus_level(ds[height], source)
        for var in present:
            columns[names[var]] = _copernicus_values(ds, var, names[var], level, keep_qc, row_ok, dropped, source)
        anemometer_height = np.nan
        if "WSPD" in ds.data_vars:  # the anemometer sits on its own DEPTH level, above the sea
            wind_level = _copernicus_level(ds["WSPD"], source)
            for var, column in COPERNICUS_WIND.items():
                if var in ds.data_vars:
                    columns[column] = _copernicus_values(ds, var, column, wind_level, keep_qc, row_ok, dropped,
                                                         source)
            if "DEPH" in ds.variables:
                deph = ds["DEPH"]
                z = np.asarray(deph.isel({d: wind_level.get(d, 0) for d in deph.dims if d != "TIME"}).values, float)
                if np.isfinite(z).any() and np.nanmedian(z) < 0.0:
                    anemometer_height = -float(np.nanmedian(z))
                    log.info("%s: anemometer %.2f m above the sea (DEPH)", source, anemometer_height)
        lon = float(np.nanmedian(ds["LONGITUDE"].values)) if "LONGITUDE" in ds else np.nan
        lat = float(np.nanmedian(ds["LATITUDE"].values)) if "LATITUDE" in ds else np.nan
        depth = float(ds.attrs.get("bottom_depth", np.nan) or np.nan)
        site = site or str(ds.attrs.get("platform_code", Path(path).stem))
    frame = pd.DataFrame(columns, index=time)
    return _finish(frame, site, lon, lat, depth, source, "Copernicus in-situ", dropped, anemometer_height)


def read_ndbc(path, site=None, lon=np.nan, lat=np.nan, depth=np.nan) -> BuoyRecord:
    """Read an NDBC standard meteorological text file (historical or realtime2 layout).

    The header ``#YY MM DD hh mm`` (or ``YYYY MM DD hh`` in old files, 2-digit years meaning
    19YY) gives the time in UTC. WVHT = 99.00, DPD/APD = 99.00, MWD = 999 and ``MM`` are
    missing values, counted as such.
    """
    source = str(path)
    if not Path(path).is_file():
        raise WavechainError(f"{source}: file not found")
    with open(path) as fh:
        lines = [fh.readline() for _ in range(3)]
    header = lines[0].lstrip("#").split()
    n_header = next((k for k, line in enumerate(lines) if line.split() and line.split()[0].isdigit()), len(lines))
    if not header or header[0] not in ("YY", "YYYY"):
        raise WavechainError(f"{source}: not an NDBC stdmet file; expected a first line "
                             "starting '#YY MM DD hh mm', got " + " ".join(header[:5]))
    missing_cols = [c for c in ("WVHT",) if c not in header]
    if missing_cols:
        raise WavechainError(f"{source}: column WVHT missing; expected NDBC columns "
                             f"{', '.join(NDBC)}, found {', '.join(header)}")
    table = pd.read_csv(path, sep=r"\s+", skiprows=n_header, header=None, names=header,
                        na_values=["MM"], dtype=float)
    year = table[header[0]].astype(int)
    year = np.where(year < 100, year + 1900, year)
    stamp = pd.to_datetime(dict(year=year, month=table["MM"].astype(int), day=table["DD"].astype(int),
                                hour=table["hh"].astype(int),
                                minute=table["mm"].astype(int) if "mm" in table else 0))
    dropped: Counter = Counter()
    columns = {}
    if "WDIR" not in table and "WD" in table:  # files before 2005 call the wind direction WD
        table = table.rename(columns={"WD": "WDIR"})
    for col, name in NDBC.items():
        if col not in table:
            continue
        values = table[col].to_numpy(float)
        missing = ~np.isfinite(values) | (values >= NDBC_MISSING[col])
        dropped[(name, "missing (99/999/MM)")] += int(missing.sum())
        columns[name] = np.where(missing, np.nan, values)
    frame = pd.DataFrame(columns, index=pd.DatetimeIndex(stamp))
    return _finish(frame, site or Path(path).stem, lon, lat, depth, source, "NDBC stdmet", dropped)


def read_csv(path, site=None, lon=np.nan, lat=np.nan, depth=np.nan) -> BuoyRecord:
    """Read a plain CSV ``time,hs,tp,tm02,dir`` (time ISO 8601; naive times are UTC,
    offsets are converted to UTC; empty cells are missing)."""
    source = str(path)
    if not Path(path).is_file():
        raise WavechainError(f"{source}: file not found")
    table = pd.read_csv(path)
    for col in ("time", "hs"):
        if col not in table.columns:
            raise WavechainError(f"{source}: column {col!r} missing; expected header "
                                 f"time,hs,tp,tm02,dir, found {','.join(table.columns)}")
    unknown = set(table.columns) - {"time", *COLUMNS, "tm10", *WIND_COLUMNS}
    if unknown:
        raise WavechainError(f"{source}: unknown column(s) {', '.join(sorted(unknown))}; "
                             "expected time,hs,tp,tm02,dir (tm10, wspd, wdir optional)")
    time = pd.to_datetime(table["time"], utc=True).dt.tz_convert(None)
    dropped: Counter = Counter()
    columns = {}
    for name in [c for c in (*COLUMNS, "tm10", *WIND_COLUMNS) if c in table]:
        values = pd.to_numeric(table[name], errors="coerce").to_numpy(float)
        dropped[(name, "missing")] += int((~np.isfinite(values)).sum())
        columns[name] = values
    frame = pd.DataFrame(columns, index=pd.DatetimeIndex(time))
    return _finish(frame, site or Path(path).stem, lon, lat, depth, source, "CSV", dropped)


def read_buoy(path, layout: str | None = None, **kwargs) -> BuoyRecord:
    """Read a buoy file of any supported layout (detected from the content if not given).

    ``layout``: ``"copernicus"``, ``"ndbc"`` or ``"csv"``; keyword arguments go to the reader.
    """
    path = Path(path)
    if not path.is_file():
        raise WavechainError(f"{path}: file not found")
    if layout is None:
        with open(path, "rb") as fh:
            head = fh.read(8)
        if head[:3] == b"CDF" or head[1:4] == b"HDF":
            layout = "copernicus"
        elif head.lstrip(b"#")[:2] == b"YY":
            layout = "ndbc"
        else:
            layout = "csv"
    readers = {"copernicus": read_copernicus, "ndbc": read_ndbc, "csv": read_csv}
    if layout not in readers:
        raise WavechainError(f"buoy layout: expected one of {', '.join(readers)}, got {layout!r}")
    return readers[layout](path, **kwargs)


# ----------------------------------------------------------------------------------------
# Co-location on the computational grid
# ----------------------------------------------------------------------------------------
def _local_metres(lon, lat, lon0, lat0):
    """Equirectangular metres about (lon0, lat0): fine for point-in-grid tests and search."""
    r = 6371e3
    return (np.deg2rad(np.asarray(lon) - lon0) * r * np.cos(np.deg2rad(lat0)),
            np.deg2rad(np.asarray(lat) - lat0) * r)


def nearest_wet_node(lon, lat, depth, site_lon, site_lat, min_depth=0.1,
                     max_distance=None, site="buoy") -> dict:
    """The grid node nearest to a buoy among the wet nodes.

    Parameters
    ----------
    lon, lat, depth : 2-D arrays (ny, nx): node coordinates (degrees) and model depth (m,
        positive down).
    site_lon, site_lat : float, buoy position (degrees).
    min_depth : float, a node is wet when depth > min_depth (m; default 0.1).
    max_distance : float, optional (m); the largest snap distance accepted, default the
        local node spacing (distance from the nearest node to its nearest neighbour).

    Returns
    -------
    dict with ``iy``, ``ix``, ``lon``, ``lat`` of the node, ``distance_m`` (geodesic,
    WGS84) and ``depth`` (model depth at the node, m).

    Raises
    ------
    WavechainError
        The buoy lies outside the grid outline, or no wet node is within ``max_distance``
        (the buoy is on land in the model).
    """
    from matplotlib.path import Path as Outline
    from pyproj import Geod

    lon, lat, depth = (np.asarray(a, float) for a in (lon, lat, depth))
    if lon.ndim != 2 or lon.shape != lat.shape or lon.shape != depth.shape:
        raise WavechainError(f"grid lon/lat/depth: expected three 2-D arrays of one shape, got "
                             f"{lon.shape}, {lat.shape}, {depth.shape}")
    x, y = _local_metres(lon, lat, site_lon, site_lat)
    ring = np.concatenate([np.column_stack([x[0, :], y[0, :]]), np.column_stack([x[:, -1], y[:, -1]]),
                           np.column_stack([x[-1, ::-1], y[-1, ::-1]]), np.column_stack([x[::-1, 0], y[::-1, 0]])])
    if (not Outline(ring).contains_point((0.0, 0.0), radius=1e-6)
            and not Outline(ring).contains_point((0.0, 0.0), radius=-1e-6)):
        raise WavechainError(f"{site}: buoy at lon {site_lon:.4f}, lat {site_lat:.4f} lies outside the "
                             f"grid (lon {lon.min():.3f}..{lon.max():.3f}, lat {lat.min():.3f}..{lat.max():.3f})")
    d2 = x**2 + y**2
    nearest = np.unravel_index(np.argmin(d2), d2.shape)
    if max_distance is None:
        iy, ix = nearest
        neighbours = [(iy + a, ix + b) for a, b in ((1, 0), (-1, 0), (0, 1), (0, -1))
                      if 0 <= iy + a < lon.shape[0] and 0 <= ix + b < lon.shape[1]]
        max_distance = min(np.hypot(x[n] - x[nearest], y[n] - y[nearest]) for n in neighbours)
    wet = np.isfinite(depth) & (depth > min_depth)
    if not wet.any():
        raise WavechainError(f"{site}: the grid has no wet node (depth > {min_depth} m)")
    d2_wet = np.where(wet, d2, np.inf)
    iy, ix = np.unravel_index(np.argmin(d2_wet), d2.shape)
    _, _, dist = Geod(ellps="WGS84").inv(site_lon, site_lat, lon[iy, ix], lat[iy, ix])
    if dist > max_distance * 1.000001:
        hint = ""
        if depth[nearest] < -FLIPPED_DTM_HEIGHT and wet.mean() < 0.5:
            # a mooring on a hill, on a grid mostly of land: the DTM's sign is the likelier fault
            hint = (f"; the node is {-depth[nearest]:.0f} m above the datum and {100 * (1 - wet.mean()):.0f} % "
                    "of the grid is land: is the bathymetry's sign flipped? (its variable's CF attribute "
                    "positive = \"down\" for depths, \"up\" for elevations)")
        raise WavechainError(
            f"{site}: buoy at lon {site_lon:.4f}, lat {site_lat:.4f} is on land in the model: the nearest "
            f"node has depth {depth[nearest]:.2f} m (<= min_depth {min_depth} m) and the nearest wet "
            f"node is {dist:.0f} m away (more than {max_distance:.0f} m)" + hint)
    result = {"iy": int(iy), "ix": int(ix), "lon": float(lon[iy, ix]), "lat": float(lat[iy, ix]),
              "distance_m": float(dist), "depth": float(depth[iy, ix])}
    log.info("%s: nearest wet node (iy=%d, ix=%d) at %.0f m, model depth %.1f m", site, iy, ix,
             dist, depth[iy, ix])
    return result


#: Height above the datum (m) of the node nearest a buoy beyond which, with most of the grid land,
#: the "buoy on land" error asks whether the bathymetry's sign is flipped.
FLIPPED_DTM_HEIGHT = 20.0


def _anchor_in_region(site_lon, site_lat, region, step_x, step_y, names, unit):
    """The region's bounds, after checking the spacings and that the anchor lies inside."""
    if not (step_x > 0 and step_y > 0):
        raise WavechainError(f"grid spacing: expected {names} > 0 {unit}, got {step_x}, {step_y}")
    lon_min, lon_max, lat_min, lat_max = region
    if not (lon_min <= site_lon <= lon_max and lat_min <= site_lat <= lat_max):
        raise WavechainError(f"site at lon {site_lon}, lat {site_lat} lies outside the region "
                             f"lon {lon_min}..{lon_max}, lat {lat_min}..{lat_max}")
    return lon_min, lon_max, lat_min, lat_max


def grid_through_point(site_lon, site_lat, crs, region, dx, dy=None) -> dict:
    """A regular projected grid covering ``region`` with one node exactly on a site.

    Nodes are x_i = x_b + (i - i_b) dx, y_j = y_b + (j - j_b) dy, where (x_b, y_b) is the
    site projected with ``crs``; i_b, j_b are chosen so that the nodes span the projected
    bounding box of the region (its edges sampled every 0.01 degree) and no more.

    Parameters
    ----------
    site_lon, site_lat : float (degrees). crs : str or pyproj CRS (a projected CRS).
    region : (lon_min, lon_max, lat_min, lat_max) in degrees.
    dx, dy : float, node spacing (m); dy defaults to dx.

    Returns
    -------
    dict with ``x``, ``y`` (1-D, m), ``lon``, ``lat`` (2-D, ny x nx, degrees), ``iy``,
    ``ix`` (the site's node) and ``crs``.
    """
    from pyproj import Transformer

    dy = dx if dy is None else dy
    lon_min, lon_max, lat_min, lat_max = _anchor_in_region(site_lon, site_lat, region, dx, dy, "dx, dy", "m")
    fwd = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
    inv = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
    edge_lon = np.concatenate([np.linspace(lon_min, lon_max, 200), np.full(200, lon_max),
                               np.linspace(lon_max, lon_min, 200), np.full(200, lon_min)])
    edge_lat = np.concatenate([np.full(200, lat_min), np.linspace(lat_min, lat_max, 200),
                               np.full(200, lat_max), np.linspace(lat_max, lat_min, 200)])
    ex, ey = fwd.transform(edge_lon, edge_lat)
    xb, yb = fwd.transform(site_lon, site_lat)
    ix = int(np.floor((xb - np.min(ex)) / dx + 1e-9))
    iy = int(np.floor((yb - np.min(ey)) / dy + 1e-9))
    nx = ix + int(np.floor((np.max(ex) - xb) / dx + 1e-9)) + 1
    ny = iy + int(np.floor((np.max(ey) - yb) / dy + 1e-9)) + 1
    x = xb + (np.arange(nx) - ix) * dx
    y = yb + (np.arange(ny) - iy) * dy
    xx, yy = np.meshgrid(x, y)
    glon, glat = inv.transform(xx, yy)
    return {"x": x, "y": y, "lon": np.asarray(glon), "lat": np.asarray(glat), "iy": iy, "ix": ix,
            "crs": str(crs)}


def lonlat_through_point(site_lon, site_lat, region, dlon, dlat=None) -> dict:
    """A regular lon/lat grid inside ``region`` with one node exactly on a site.

    Nodes are lon_i = lon_b + (i - i_b) dlon, lat_j = lat_b + (j - j_b) dlat with (lon_b,
    lat_b) the site; i_b, j_b are chosen so that the nodes fill the region's box and never
    pass its edges (a box whose edges lie a whole number of spacings from the site is met
    exactly).

    Parameters
    ----------
    site_lon, site_lat : float (degrees). region : (lon_min, lon_max, lat_min, lat_max) in
    degrees. dlon, dlat : float, node spacing (degrees); dlat defaults to dlon.

    Returns
    -------
    dict with ``lon``, ``lat`` (2-D, ny x nx, degrees), ``iy``, ``ix`` (the site's node).
    """
    dlat = dlon if dlat is None else dlat
    lon_min, lon_max, lat_min, lat_max = _anchor_in_region(site_lon, site_lat, region, dlon, dlat, "dlon, dlat",
                                                           "deg")
    ix = int(np.floor((site_lon - lon_min) / dlon + 1e-9))
    iy = int(np.floor((site_lat - lat_min) / dlat + 1e-9))
    nx = ix + int(np.floor((lon_max - site_lon) / dlon + 1e-9)) + 1
    ny = iy + int(np.floor((lat_max - site_lat) / dlat + 1e-9)) + 1
    lon = site_lon + (np.arange(nx) - ix) * dlon
    lat = site_lat + (np.arange(ny) - iy) * dlat
    glon, glat = np.meshgrid(lon, lat)
    return {"lon": glon, "lat": glat, "iy": iy, "ix": ix}


def site_weights(lon, lat, site_lon, site_lat, depth=None, min_depth=0.1, site="buoy") -> dict:
    """Bilinear weights of the four nodes of the grid cell that holds a site.

    The cell (iy..iy+1, ix..ix+1) containing the site is found among the cells around the
    nearest node; the site's local cell coordinates (s, t) in [0, 1]^2 solve
    x(s, t) = (1-s)(1-t) x00 + s(1-t) x01 + (1-s) t x10 + s t x11 (likewise y) by Newton
    iteration in local metres, exact for a parallelogram cell in two steps.

    Returns
    -------
    dict with ``iy``, ``ix`` (2x2 int arrays of the corners) and ``weights`` (2x2, sum 1):
    a model field f interpolates to ``sum(weights * f[iy, ix])``.

    Raises
    ------
    WavechainError
        The site is outside the grid, or (``depth`` given) a corner of its cell is dry.
    """
    lon, lat = np.asarray(lon, float), np.asarray(lat, float)
    x, y = _local_metres(lon, lat, site_lon, site_lat)
    ny, nx = lon.shape
    iy0, ix0 = np.unravel_index(np.argmin(x**2 + y**2), x.shape)
    for cy in (iy0 - 1, iy0):
        for cx in (ix0 - 1, ix0):
            if not (0 <= cy < ny - 1 and 0 <= cx < nx - 1):
                continue
            X = x[cy:cy + 2, cx:cx + 2]
            Y = y[cy:cy + 2, cx:cx + 2]
            s = t = 0.5
            for _ in range(20):
                fx = (1 - s) * (1 - t) * X[0, 0] + s * (1 - t) * X[0, 1] + (1 - s) * t * X[1, 0] + s * t * X[1, 1]
                fy = (1 - s) * (1 - t) * Y[0, 0] + s * (1 - t) * Y[0, 1] + (1 - s) * t * Y[1, 0] + s * t * Y[1, 1]
                jac = np.array([[(1 - t) * (X[0, 1] - X[0, 0]) + t * (X[1, 1] - X[1, 0]),
                                 (1 - s) * (X[1, 0] - X[0, 0]) + s * (X[1, 1] - X[0, 1])],
                                [(1 - t) * (Y[0, 1] - Y[0, 0]) + t * (Y[1, 1] - Y[1, 0]),
                                 (1 - s) * (Y[1, 0] - Y[0, 0]) + s * (Y[1, 1] - Y[0, 1])]])
                ds, dt = np.linalg.solve(jac, [-fx, -fy])
                s, t = s + ds, t + dt
                if abs(ds) + abs(dt) < 1e-12:
                    break
            if -1e-9 <= s <= 1 + 1e-9 and -1e-9 <= t <= 1 + 1e-9:
                s, t = min(max(s, 0.0), 1.0), min(max(t, 0.0), 1.0)
                iy = np.array([[cy, cy], [cy + 1, cy + 1]])
                ix = np.array([[cx, cx + 1], [cx, cx + 1]])
                if depth is not None and not np.all(np.asarray(depth)[iy, ix] > min_depth):
                    raise WavechainError(f"{site}: a corner of the grid cell holding the buoy is dry "
                                         f"(depth <= {min_depth} m); use nearest_wet_node instead")
                weights = np.array([[(1 - s) * (1 - t), s * (1 - t)], [(1 - s) * t, s * t]])
                return {"iy": iy, "ix": ix, "weights": weights}
    raise WavechainError(f"{site}: buoy at lon {site_lon:.4f}, lat {site_lat:.4f} lies outside the grid")
