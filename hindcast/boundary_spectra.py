"""Open-boundary forcing of a case, as the solver's boundary spectra.

The seed study lost wave height at its north and west edges because nothing entered the
box there. Here every wet node on a forced open edge holds, in the bins that enter the
domain through that edge, its own spectrum, changing in time: the builders below turn the
case's boundary files into one :class:`hindcast.model.BoundarySeries` per forced side, with
one spectrum (or one set of parameters) per node along the edge, at the records of the
file; the model interpolates them in time at every step (:meth:`hindcast.model.Model.set_boundary`)
and holds them in the implicit sweep (:class:`hindcast.propagation.Propagator`).

* :func:`parametric_boundary`: the ERA5-layout wave parameters (``swh``, ``pp1d`` or
  ``mwp``, ``mwd``) at the boundary nodes (:func:`hindcast.boundary_forcing.boundary_parameters`:
  bilinear in space, land-masked values from the nearest valid sea point, counted in the
  log), at the file's times; in time the model interpolates hs and tp linearly and the
  direction by its unit vector, and builds

      E(f, theta) = A f^-5 exp(-5/4 (fp/f)^4) gamma^exp(-(f - fp)^2 / (2 s_f^2 fp^2))
                    cos^(2s)((theta - theta_0)/2),

  JONSWAP (Hasselmann et al. 1973; s_f = 0.07 below the peak, 0.09 above) with the
  cos^2s spreading of Longuet-Higgins et al. (1963), A set so that 4 sqrt(m0) = Hs on the
  discrete grid (:func:`hindcast.spectral.jonswap_spectra`). The exponent s comes from the
  directional spread sigma_theta (Kuik et al. 1988, the ``dspr`` of the case): for
  cos^2s(theta/2) the first circular moment is m1 = s/(s + 1), and sigma_theta^2 =
  2 (1 - m1) gives ``s = 2/sigma_theta^2 - 1`` (sigma in rad; 30 deg -> s = 6.30). The
  interpolated Hs is capped at half the depth of the node at every step (a boundary held
  above the breaking limit would feed energy the breaking term removes at once).
* :func:`file_boundary`: point spectra from a file any wavespectra reader opens
  (``efth(time, site, freq, dir)``, e.g. a WAVEWATCH III or SWAN spectral output, or a
  ``spectra.nc`` of a larger wavechain run), put on the model's bins and spread to the
  boundary nodes (two-site inverse distance); the model interpolates them in time.

Which nodes are forced: whole edges (``[boundary] sides``) and parts of edges between given
points (``[boundary] segments``, SWAN's ``BOUNDSPEC SEGMENT XY``; :func:`segment_positions`).
On a side forced only in part the other nodes hold zero spectra, so nothing enters there, as
on a free edge.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from hindcast import boundary_forcing, forcing
from hindcast.model import BoundarySeries
from hindcast.spectral import jonswap_spectra, regrid_efth
from wavebase.errors import ConfigError, WavechainError

log = logging.getLogger(__name__)

__all__ = ["spread_exponent", "parametric_spectra", "edge_nodes", "segment_positions", "OpenBoundary",
           "parametric_boundary",
           "open_point_spectra", "regrid_spectra", "file_boundary"]

#: JONSWAP x cos^2s spectra for many points (the solver's function, under the name used here).
parametric_spectra = jonswap_spectra
#: Point spectra (m2 s deg-1, nautical from, true north) on the model's bins (the solver's function).
regrid_spectra = regrid_efth


def spread_exponent(dspr_deg: float) -> float:
    """Exponent s of cos^2s(theta/2) with directional spread ``dspr_deg`` (Kuik 1988).

    ``s = 2 / sigma^2 - 1`` with sigma in radians (module docstring); 30 deg -> 6.30.

    Raises
    ------
    ConfigError
        Unless 0 < dspr < 81.03 deg (s > 0).
    """
    sigma = np.deg2rad(float(dspr_deg))
    s = 2.0 / sigma**2 - 1.0 if sigma > 0 else -1.0
    if not s > 0:
        raise ConfigError(f"dspr: expected a directional spread in (0, 81) deg for cos^2s spreading, got {dspr_deg}")
    return float(s)


def edge_nodes(grid, side: str) -> np.ndarray:
    """Node index (``p = j nx + i``) of each position along grid edge ``side``: ``j`` for
    west/east, ``i`` for south/north (the order of a per-node :class:`BoundarySeries`)."""
    ny, nx = grid.ny, grid.nx
    if side == "west":
        return np.arange(ny) * nx
    if side == "east":
        return np.arange(ny) * nx + nx - 1
    if side == "south":
        return np.arange(nx)
    if side == "north":
        return (ny - 1) * nx + np.arange(nx)
    raise ConfigError(f"[boundary] sides: unknown side {side!r}; expected west, east, south or north")


@dataclass
class OpenBoundary:
    """The open-boundary forcing of a case.

    Attributes
    ----------
    series : dict side -> BoundarySeries
        Per-node series along each forced edge, for ``Model(boundary=series)``.
    nodes : int64[nb]
        The wet nodes on the forced edges (each once, increasing).
    filled_points : int
        Boundary nodes that took wave parameters from the nearest valid sea point.
    source : str
        The file.
    """

    series: dict
    nodes: np.ndarray
    filled_points: int
    source: str


def _open_sides(grid):
    return [s for s in ("west", "east", "south", "north")
            if not ((grid.periodic_x and s in ("west", "east")) or (grid.periodic_y and s in ("south", "north")))]


def _distance_m(lon1, lat1, lon2, lat2):
    """Great-circle distance (m; haversine on a sphere of radius 6371 km)."""
    p1, p2 = np.deg2rad(lat1), np.deg2rad(lat2)
    a = (np.sin((p2 - p1) / 2) ** 2
         + np.cos(p1) * np.cos(p2) * np.sin(np.deg2rad(np.asarray(lon2) - np.asarray(lon1)) / 2) ** 2)
    return 2.0 * 6371e3 * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def segment_positions(grid, segments) -> dict:
    """Positions along each open grid edge (a boolean mask over :func:`edge_nodes`) that the
    boundary segments cover, as SWAN's ``BOUNDSPEC SEGMENT XY`` does: each segment is a list of
    (lon, lat) points in degrees; every two consecutive points go to their nearest nodes on one
    grid edge and force the nodes between them, both included. A point farther than 1.5 cells
    (the edge's largest node spacing) from the edge, or two consecutive points that are not on
    one edge (a corner needs its own point), is refused.

    Raises
    ------
    ConfigError
        Naming the segment and point.
    """
    masks = {}
    sides = _open_sides(grid)
    lon, lat = grid.lon.ravel(), grid.lat.ravel()
    for k, points in enumerate(segments):
        for m in range(len(points) - 1):
            (lon1, lat1), (lon2, lat2) = points[m], points[m + 1]
            best = None
            for side in sides:
                e = edge_nodes(grid, side)
                d1 = _distance_m(lon[e], lat[e], lon1, lat1)
                d2 = _distance_m(lon[e], lat[e], lon2, lat2)
                i1, i2 = int(np.argmin(d1)), int(np.argmin(d2))
                spacing = float(np.max(_distance_m(lon[e][:-1], lat[e][:-1], lon[e][1:], lat[e][1:])))
                worst = max(d1[i1], d2[i2]) / spacing
                if best is None or worst < best[0]:
                    best = (worst, side, i1, i2, d1[i1], d2[i2], spacing)
            worst, side, i1, i2, r1, r2, spacing = best
            if worst > 1.5:
                far = (m, lon1, lat1, r1) if r1 >= r2 else (m + 1, lon2, lat2, r2)
                raise ConfigError(
                    f"[boundary] segments[{k}]: point {far[0]} (lon {far[1]:.4f}, lat {far[2]:.4f}) is "
                    f"{far[3] / 1e3:.1f} km from the {side} edge ({spacing / 1e3:.1f} km between its nodes), "
                    f"the nearest open edge for points {m} and {m + 1}; a segment runs along one grid edge "
                    "between consecutive points (add the corner as a point of its own)")
            mask = masks.setdefault(side, np.zeros(edge_nodes(grid, side).size, bool))
            mask[min(i1, i2):max(i1, i2) + 1] = True
    return masks


def _forced_nodes(grid, sides, segments=()):
    """The wet forced nodes, and per forced side the mask of its forced positions."""
    if grid.lon is None:
        raise ConfigError("boundary spectra: the grid has no lon/lat (build it with Grid.from_lonlat)")
    for side in sides:
        if (grid.periodic_x and side in ("west", "east")) or (grid.periodic_y and side in ("south", "north")):
            raise ConfigError(f"[boundary] sides: {side} is a periodic edge of the grid, not an open one")
    forced = {side: np.ones(edge_nodes(grid, side).size, bool) for side in sides}
    for side, mask in segment_positions(grid, segments).items():
        forced[side] = forced.get(side, mask) | mask
    wet = grid.wet.ravel()
    parts = [edge_nodes(grid, side)[mask] for side, mask in forced.items()]
    nodes = np.unique(np.concatenate(parts)) if parts else np.zeros(0, int)
    return nodes[wet[nodes]], forced


def _forced_text(forced) -> str:
    return "/".join(side if mask.all() else f"{side} ({int(mask.sum())} of {mask.size} nodes)"
                    for side, mask in forced.items())


def _record_times(times, start, end):
    """The records of ``times`` that bracket [start, end]."""
    t = np.asarray(times, "datetime64[ns]")
    i0 = max(int(np.searchsorted(t, np.datetime64(start, "ns"), side="right")) - 1, 0)
    i1 = min(int(np.searchsorted(t, np.datetime64(end, "ns"), side="left")), t.size - 1)
    return slice(i0, i1 + 1)


def parametric_boundary(grid, spectral, waves, start, end, sides, gamma: float = 3.3,
                        dspr: float = 30.0, segments=()) -> OpenBoundary:
    """Parametric boundary spectra from ERA5-layout wave parameters (module docstring).

    Parameters
    ----------
    grid : hindcast.grid.Grid (with ``lon``/``lat``)
    spectral : hindcast.spectral.SpectralGrid
    waves : xarray.Dataset from :func:`hindcast.boundary_forcing.open_era5_waves`
    start, end : datetime64, the run period (the file must cover it)
    sides : sequence of "north", "south", "east", "west", forced whole
    gamma : float, JONSWAP peak enhancement (>= 1); dspr : float, directional spread (deg).
    segments : sequence of lists of (lon, lat) points, forced in part (:func:`segment_positions`);
        the other nodes of a side forced only in part get no incoming energy, as a free edge.

    Raises
    ------
    WavechainError
        The wave file does not cover the period or region, or is masked all around.
    """
    spread_s = spread_exponent(dspr)
    nodes, forced = _forced_nodes(grid, sides, segments)
    source = waves.attrs.get("source", "waves")
    if nodes.size == 0:
        return OpenBoundary({}, nodes, 0, source)
    forcing.check_period(waves, start, end, "swh/tp/mwd")
    times = np.asarray(waves["time"].values, "datetime64[ns]")[_record_times(waves["time"].values, start, end)]
    params = boundary_forcing.boundary_parameters(waves, grid.lon.ravel()[nodes], grid.lat.ravel()[nodes], times)
    filled = int(params.attrs.get("filled_points", 0))
    depth = grid.depth.ravel()
    nnode = grid.nnode
    hs, tp, dr = np.zeros((times.size, nnode)), np.ones((times.size, nnode)), np.zeros((times.size, nnode))
    hs[:, nodes] = np.asarray(params["hs"].values, float)
    tp[:, nodes] = np.asarray(params["tp"].values, float)
    dr[:, nodes] = np.asarray(params["dir"].values, float)
    conv = np.rad2deg(grid.convergence.ravel())
    series = {}
    for side in forced:  # positions off a segment keep Hs = 0: nothing enters there
        e = edge_nodes(grid, side)
        series[side] = BoundarySeries.jonswap(spectral, times, hs[:, e], tp[:, e], dr[:, e], spread_s, gamma,
                                              grid_rotation_deg=conv[e], hs_max=np.maximum(0.5 * depth[e], 0.0))
    log.info("boundary: %d node(s) on %s forced by %s (%d filled from the nearest sea point)",
             nodes.size, _forced_text(forced), source, filled)
    return OpenBoundary(series, nodes, filled, source)


# ------------------------------------------------------------------ point spectra from a file
def open_point_spectra(path, reader: str = "netcdf"):
    """Open point spectra with a wavespectra reader (``wavespectra.read_<reader>``).

    Returns an in-memory Dataset with ``efth(time, site, freq, dir)`` (m2 s deg-1, ``dir``
    nautical coming from, true north) and ``lon``, ``lat`` per site.

    Raises
    ------
    WavechainError
        Unknown reader, unreadable file, or no ``efth``/``lon``/``lat``/``time``/``site``.
    """
    from pathlib import Path

    try:
        import wavespectra
    except ImportError:  # pragma: no cover - a declared dependency
        raise WavechainError("boundary spectra files need the wavespectra package") from None
    fn = getattr(wavespectra, f"read_{reader}", None)
    if fn is None:
        names = sorted(n[5:] for n in dir(wavespectra) if n.startswith("read_"))
        raise ConfigError(f"[boundary] reader: no wavespectra reader {reader!r}; expected one of {', '.join(names)}")
    if not Path(path).is_file():
        raise WavechainError(f"{path}: file not found")
    try:
        ds = fn(str(path)).load()
    except Exception as exc:  # a reader's own error: report it in one line
        raise WavechainError(f"{path}: wavespectra read_{reader} cannot read it "
                             f"({type(exc).__name__}: {exc})") from None
    missing = [n for n in ("efth", "lon", "lat") if n not in ds.variables]
    missing += [d for d in ("time", "site", "freq", "dir") if d not in ds.dims]
    if missing:
        raise WavechainError(f"{path}: point spectra need efth(time, site, freq, dir) with lon, lat per site; "
                             f"missing {', '.join(missing)}")
    ds = ds.transpose("time", "site", "freq", "dir")
    ds.attrs["source"] = str(path)
    return ds


def _finite_sites(efth, lon, lat, times, source):
    """The sites of ``efth`` (time, site, freq, dir) with finite spectra at every time: a site
    missing at every time (a land or dry point of the source model) is left out, counted and
    warned about; a NaN anywhere else is refused, naming the site, time and count (zeroing it
    would take that energy off the boundary without a word)."""
    bad = ~np.isfinite(efth)
    if not bad.any():
        return efth, lon, lat
    empty = bad.all(axis=(0, 2, 3))
    partial = bad.any(axis=(0, 2, 3)) & ~empty
    if partial.any() or empty.all():
        s = int(np.flatnonzero(partial)[0]) if partial.any() else 0
        t = int(np.flatnonzero(bad[:, s].any(axis=(1, 2)))[0])
        raise WavechainError(f"{source}: efth has {int(bad[:, s].sum())} NaN value(s) at site {s} (lon {lon[s]:.4f}, "
                             f"lat {lat[s]:.4f}), first at {str(times[t])[:16]} UTC"
                             + ("" if partial.any() else "; every site is missing")
                             + ": fill or remove them in the file (a NaN is not taken as zero energy)")
    log.warning("%s: %d of %d site(s) have no spectrum (NaN at every time) and are left out of the boundary",
                source, int(empty.sum()), empty.size)
    return efth[:, ~empty], lon[~empty], lat[~empty]


def file_boundary(grid, spectral, spectra, start, end, sides, segments=()) -> OpenBoundary:
    """Boundary spectra from point spectra in a wavespectra-readable file.

    Each boundary node takes the inverse-distance mean of the two nearest sites of the
    file (the site itself where they coincide), at the file's times (the model
    interpolates linearly in time); the spectra are put on the model bins by
    :func:`hindcast.spectral.regrid_efth`, with the mean meridian convergence of the
    boundary nodes (its spread over a regional grid is a fraction of a degree).

    Parameters
    ----------
    spectra : xarray.Dataset from :func:`open_point_spectra`; other parameters as
        :func:`parametric_boundary`.

    Raises
    ------
    WavechainError
        The file does not cover the run's times.
    """
    nodes, forced = _forced_nodes(grid, sides, segments)
    source = spectra.attrs.get("source", "spectra")
    start, end = np.datetime64(start, "ns"), np.datetime64(end, "ns")
    t_src = np.asarray(spectra["time"].values, "datetime64[ns]")
    if start < t_src[0] or end > t_src[-1]:
        raise WavechainError(f"{source}: efth does not cover the run period {str(start)[:16]} to "
                             f"{str(end)[:16]}; available {str(t_src[0])[:16]} to {str(t_src[-1])[:16]}")
    if nodes.size == 0:
        return OpenBoundary({}, nodes, 0, source)
    keep = _record_times(t_src, start, end)
    rotation = float(np.rad2deg(np.mean(grid.convergence.ravel()[nodes])))
    efth = np.asarray(spectra["efth"].values[keep], float)
    lon_s, lat_s = np.asarray(spectra["lon"].values, float), np.asarray(spectra["lat"].values, float)
    efth, lon_s, lat_s = _finite_sites(efth, lon_s, lat_s, t_src[keep], source)
    site_spectra = regrid_efth(efth, spectra["freq"].values, spectra["dir"].values, spectral, rotation)
    lon_n, lat_n = grid.lon.ravel()[nodes], grid.lat.ravel()[nodes]
    kx = 6371e3 * np.cos(np.deg2rad(np.mean(lat_s)))
    d = np.hypot(np.deg2rad(lon_n[:, None] - lon_s[None, :]) * kx,
                 np.deg2rad(lat_n[:, None] - lat_s[None, :]) * 6371e3)  # [nb, nsite] m
    weights = np.zeros((grid.nnode, lon_s.size))
    nearest = np.argsort(d, axis=1)[:, :min(2, lon_s.size)]
    rows = np.arange(nodes.size)[:, None]
    inv = 1.0 / np.maximum(d[rows, nearest], 1e-6)
    w_nodes = np.zeros_like(d)
    w_nodes[rows, nearest] = inv / inv.sum(axis=1, keepdims=True)
    weights[nodes] = w_nodes  # land edge nodes keep zero weight: zero spectra
    series = {side: BoundarySeries(t_src[keep], np.einsum("bs,tsfd->tbfd", weights[edge_nodes(grid, side)],
                                                          site_spectra))
              for side in forced}
    log.info("boundary: %d node(s) on %s forced by %d point spectra from %s", nodes.size,
             _forced_text(forced), lon_s.size, source)
    return OpenBoundary(series, nodes, 0, source)
