"""Wave parameters for the open boundaries from ERA5- or Copernicus Marine-layout gridded fields.

Reads ``swh`` (m), ``pp1d`` (peak period, s) or, when absent, ``mwp`` (s) and ``mwd``
(nautical degrees, coming from), or the Copernicus Marine wave products' ``VHM0``, ``VTPK`` /
``VTM10`` and ``VMDR`` (renamed to those), in the single-levels layouts accepted by
:func:`hindcast.forcing.normalise_era5` (int16 packing, descending latitude, ``valid_time``,
0..360 longitudes, ``expver``/``number``), and interpolates them along the boundary nodes
of the computational grid: bilinear in space, linear in time, the direction through its
unit vector. ERA5 wave fields are NaN on land (the wave model's mask); boundary nodes
whose stencil touches a masked point take the nearest valid sea value and are counted in
the log. The parametric spectra themselves (JONSWAP with cos^2s spreading) are built by
the solver's boundary code from these parameters.

ERA5 ``mwp`` is the mean period from the inverse frequency moment, T_m-1,0 = m_-1/m_0
(ECMWF IFS documentation Cy47r1, Part VII, sec. 10.2). When only ``mwp`` is given, Tp is
estimated as T_m-1,0 / (T_m-1,0/Tp) with the ratio of a JONSWAP spectrum of peak
enhancement gamma (default 3.3), computed by :func:`jonswap_period_ratio`; the result
carries ``tp.attrs["derived_from"] = "mwp"``.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import xarray as xr

from hindcast import forcing
from wavebase.errors import WavechainError

log = logging.getLogger(__name__)


def jonswap_period_ratio(gamma: float = 3.3, moment: int = -1) -> float:
    """T_m(moment),0 / Tp of a JONSWAP spectrum (deep water, Hasselmann et al. 1973).

    S(f) ~ f^-5 exp(-5/4 (f/fp)^-4) gamma^exp(-(f - fp)^2 / (2 sigma^2 fp^2)),
    sigma = 0.07 (f <= fp), 0.09 (f > fp). For moment = -1 the ratio is T_m-1,0/Tp =
    fp m_-1/m_0; for moment = 1 it is Tm01/Tp = fp m_0/m_1, for moment = 2, Tm02/Tp =
    fp sqrt(m_0/m_2). Limit checks (tests): gamma = 1 (Pierson-Moskowitz) has the closed
    form m_n ~ (5/4)^((n-4)/4) Gamma((4-n)/4)/4, i.e. T_m-1,0/Tp = 0.8572, Tm01/Tp = 0.7718,
    Tm02/Tp = 0.7104; gamma = 3.3 gives Tm01/Tp = 0.834 and Tm02/Tp = 0.777, as the fits of
    DNV-RP-C205 (2010, sec. 3.5.5.5) do.
    """
    if gamma < 1.0:
        raise WavechainError(f"gamma: expected a JONSWAP peak enhancement >= 1, got {gamma}")
    x_max = 20.0
    x = np.linspace(0.3, x_max, 60000)  # f/fp; below 0.3 fp S < 1e-60 of its peak
    sigma = np.where(x <= 1.0, 0.07, 0.09)
    s = x**-5 * np.exp(-1.25 * x**-4) * gamma ** np.exp(-((x - 1.0) ** 2) / (2 * sigma**2))

    def tail(n):  # beyond x_max, S = x^-5 to 1e-5: integral of x^(n-5) from x_max to inf
        return x_max ** (n - 4) / (4 - n)

    m0 = np.trapezoid(s, x) + tail(0)
    mn = np.trapezoid(s * x**moment, x) + tail(moment)
    if moment == -1:
        return float(mn / m0)
    if moment == 1:
        return float(m0 / mn)
    if moment == 2:
        return float(np.sqrt(m0 / mn))
    raise WavechainError(f"moment: expected -1, 1 or 2, got {moment}")


# Copernicus Marine wave products (e.g. GLOBAL_ANALYSISFORECAST_WAV_001_027,
# MEDSEA_MULTIYEAR_WAV_006_012; Copernicus Marine product user manuals, variables named as in
# the CMEMS wave PUMs): the same parameters as ERA5's under other names. VTM10 is the
# spectral-moments (-1, 0) period, the quantity ERA5 calls mwp.
COPERNICUS_MARINE_WAVES = {"VHM0": "swh", "VTPK": "pp1d", "VTM10": "mwp", "VMDR": "mwd"}


def copernicus_marine_as_era5(raw: xr.Dataset, source: str) -> xr.Dataset:
    """A Copernicus Marine wave-field dataset (``VHM0``, ``VTPK`` or ``VTM10``, ``VMDR`` on
    time/latitude/longitude) renamed to the ERA5 names; any other dataset is returned as it
    is. Where both an ERA5 and a Copernicus name are in one file, the ERA5 one is kept."""
    if "VHM0" not in raw.data_vars or "swh" in raw.data_vars:
        return raw
    rename = {cm: era5 for cm, era5 in COPERNICUS_MARINE_WAVES.items()
              if cm in raw.data_vars and era5 not in raw.data_vars}
    log.info("%s: Copernicus Marine wave fields, read as %s", source,
             ", ".join(f"{cm} -> {era5}" for cm, era5 in rename.items()))
    return raw.rename(rename)


def open_era5_waves(path: str | Path, chunks=None, member: int = 0, gamma: float = 3.3) -> xr.Dataset:
    """Open gridded wave parameters and return ``hs``, ``tp``, ``dir`` on time/lat/lon.

    Two layouts: ERA5's (``swh``, ``pp1d`` or ``mwp``, ``mwd``) and Copernicus Marine's
    (``VHM0``, ``VTPK`` or ``VTM10``, ``VMDR``; :data:`COPERNICUS_MARINE_WAVES`), which are read
    the same way once renamed.

    Raises
    ------
    WavechainError
        A required variable is missing (``swh``, ``mwd`` and one of ``pp1d``/``mwp``, or their
        Copernicus Marine names).
    """
    source = str(path)
    raw = copernicus_marine_as_era5(forcing.open_dataset(path, chunks), source)
    period = "pp1d" if "pp1d" in raw.data_vars else "mwp" if "mwp" in raw.data_vars else None
    if period is None:
        raise WavechainError(f"{source}: no wave period; expected pp1d (peak period) or mwp "
                             f"(mean period), or VTPK / VTM10 (Copernicus Marine), found "
                             f"{', '.join(map(str, raw.data_vars))}")
    ds = forcing.normalise_era5(raw, ("swh", period, "mwd"), (), member, source)
    out = xr.Dataset(attrs=ds.attrs)
    out["hs"] = ds["swh"].assign_attrs(units="m", standard_name="sea_surface_wave_significant_height")
    if period == "pp1d":
        out["tp"] = ds["pp1d"].assign_attrs(units="s")
    else:
        ratio = jonswap_period_ratio(gamma, -1)
        log.info("%s: no pp1d; Tp = mwp / %.4f (JONSWAP gamma %.2f)", source, ratio, gamma)
        out["tp"] = (ds["mwp"] / ratio).assign_attrs(units="s", derived_from="mwp",
                                                     tm10_over_tp=ratio, gamma=gamma)
    out["tp"].attrs["standard_name"] = "sea_surface_wave_period_at_variance_spectral_density_maximum"
    out["dir"] = ds["mwd"].assign_attrs(units="degree", standard_name="sea_surface_wave_from_direction",
                                        convention="nautical: coming from, clockwise from true north")
    return out


def boundary_parameters(waves: xr.Dataset, lon, lat, times) -> xr.Dataset:
    """Wave parameters at boundary points and times.

    Parameters
    ----------
    waves : xarray.Dataset from :func:`open_era5_waves`.
    lon, lat : 1-D arrays (degrees) of the boundary nodes, in order along the boundary.
    times : datetime-like array (UTC) of the boundary update times; the file must cover them.

    Returns
    -------
    xarray.Dataset ``hs`` (m), ``tp`` (s), ``dir`` (nautical deg) on (time, point), with
    ``filled_points`` in the attributes: how many boundary points took a nearest-sea value.

    Notes
    -----
    A source point is *masked* where any of the three parameters is NaN at any of the
    times used. The masked points of each field are filled from the nearest valid sea
    point first (:func:`hindcast.forcing.fill_nearest`), then interpolated, so a boundary
    node by the coast takes the value of the closest sea point rather than a land-diluted
    average.
    """
    source = waves.attrs.get("source", "dataset")
    lon, lat = np.atleast_1d(np.asarray(lon, float)), np.atleast_1d(np.asarray(lat, float))
    times = np.atleast_1d(np.asarray(times, "datetime64[ns]"))
    forcing.check_period(waves, times.min(), times.max(), "swh/tp/mwd")
    forcing.check_region(waves, lon, lat, "swh/tp/mwd")
    block = forcing.subset(waves, lon, lat, times.min(), times.max())
    fields = {n: np.asarray(block[n].values, float) for n in ("hs", "tp", "dir")}
    period = waves["tp"].attrs.get("derived_from", "pp1d")
    for name, raw_name in (("hs", "swh"), ("tp", period), ("dir", "mwd")):
        forcing.check_plausible(fields[name], raw_name, source)
    forcing.check_lower_bound(block, "hs", "swh", source, 0.0)
    forcing.check_lower_bound(block, "tp", period, source, 0.0, inclusive=False)
    masked = np.zeros(fields["hs"].shape[1:], bool)
    for values in fields.values():
        masked |= ~np.isfinite(values).all(axis=0)
    if masked.all():
        raise WavechainError(f"{source}: swh/tp/mwd are masked (land or missing) at every point "
                             f"around the boundary lon {lon.min():.3f}..{lon.max():.3f}, "
                             f"lat {lat.min():.3f}..{lat.max():.3f}")
    i, j, wx, wy = forcing.bilinear_weights(block["lon"].values, block["lat"].values,
                                            (lon + 180.0) % 360.0 - 180.0, lat)
    touched = masked[j, i] | masked[j, i + 1] | masked[j + 1, i] | masked[j + 1, i + 1]
    theta = np.deg2rad(fields["dir"])
    out = {}
    for name, values in (("hs", fields["hs"]), ("tp", fields["tp"]),
                         ("sin", np.sin(theta)), ("cos", np.cos(theta))):
        filled, _ = forcing.fill_nearest(values, valid=~masked)
        out[name] = forcing.bilinear_apply(filled, i, j, wx, wy)
    direction = np.rad2deg(np.arctan2(out["sin"], out["cos"])) % 360.0
    k, w = forcing.time_weights(block["time"].values, times)

    def in_time(a):
        if block.sizes["time"] == 1:
            return a[np.zeros(times.size, int)]
        return (1 - w)[:, None] * a[k] + w[:, None] * a[k + 1]

    hs, tp = in_time(out["hs"]), in_time(out["tp"])
    s, c = in_time(np.sin(np.deg2rad(direction))), in_time(np.cos(np.deg2rad(direction)))
    n_filled = int(touched.sum())
    if n_filled:
        log.warning("%s: %d of %d boundary point(s) touch land-masked/missing wave values; "
                    "filled from the nearest valid sea point", source, n_filled, lon.size)
    dims = ("time", "point")
    return xr.Dataset(
        {"hs": (dims, hs, waves["hs"].attrs), "tp": (dims, tp, waves["tp"].attrs),
         "dir": (dims, np.rad2deg(np.arctan2(s, c)) % 360.0, waves["dir"].attrs)},
        coords={"time": times, "lon": ("point", lon), "lat": ("point", lat)},
        attrs={"source": source, "filled_points": n_filled})
