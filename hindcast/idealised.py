"""Idealised cases with the set-up of the SWAN 41.51 reference tables (``shared/reference/swan41.51``).

* :func:`fetch_limited`: uniform wind blowing to +x over a uniform-depth sea, nothing entering
  at x = 0, a one-row strip periodic across the wind (SWAN ``ONEDIMENSIONAL``), run
  non-stationary from SWAN's ``INITIAL DEFAULT`` sea to a steady state (the fixed point of
  the implicit scheme, as the tables were made), SWAN's spectral grid of the tables
  (:func:`reference_spectral_grid`: 0.03-1 Hz x 37, 36 directions at 5, 15, ... deg, or the
  half plane ``sector=(-90, 90)`` with SWAN's 19 directions -90..90 deg), dt 30 min, GEN3 KOMEN
  physics with SWAN's rho_air = 1.28 kg/m^3;
* :func:`duration_limited`: one node, periodic both ways (a uniform sea), wind from t = 0;
* :func:`shoaling`: a narrow-band spectrum entering a 1-D strip with a plane slope,
  stationary solve; no sources unless given.

``**physics`` are slot overrides of :meth:`hindcast.sources.SourceTerms.swan_gen3_komen`
(e.g. ``quadruplets=None`` or ``wind=Komen1984(linear_growth=True)``); for
:func:`shoaling` they name the only terms switched on.
"""

from __future__ import annotations

from collections import deque

import numpy as np
import xarray as xr

from hindcast.grid import Grid
from hindcast.model import Model, Wind
from hindcast.parameters import integral_parameters
from hindcast.simulation import STOP, Every, Simulation
from hindcast.spectral import SpectralGrid, jonswap
from wavebase.config import positive

__all__ = ["fetch_limited", "duration_limited", "shoaling", "reference_spectral_grid", "SWAN_RHO_AIR"]

#: Air density SWAN 41.51 uses (kg/m^3); the project default (hindcast.case) is 1.225.
SWAN_RHO_AIR = 1.28


def reference_spectral_grid(sector=None) -> SpectralGrid:
    """SWAN's spectral grid of the reference tables: 0.03-1.0 Hz, 37 frequencies, and its
    directions. ``CIRCLE 36`` puts them at (j + 1/2) 10 deg (SWAN 41.51 swanpre1: the first
    direction is half a mesh from the grid's x axis), so no bin runs exactly along or across
    the wind; ``SECTOR lo hi mdc`` with 10 deg meshes puts mdc + 1 directions on the mesh
    edges, lo and hi included (19 for ``SECTOR -90 90 18``), so the sector here is widened by
    half a bin at each end to centre bins there.

    This matters: a bin at exactly +-90 deg does not move along a 1-D strip, and keeps the
    energy the quadruplets turn crosswind. On the circle, SWAN has no such bin and we do, if
    we take bins at j 10 deg (the model's default grid): then Hs at 10-20 km of the U10 ST6
    circle table is 7-12 % above SWAN, on a peak of that crosswind energy. On SWAN's half
    plane the +-90 deg bins are SWAN's own: without them the ST6 half-plane tables are
    10-19 % low (BENCHMARKS.md)."""
    if sector is None:
        return SpectralGrid(0.03, 1.0, 37, 36, sector=(0.0, 360.0))
    lo, hi = map(float, sector)
    meshes = max(2, int(round((hi - lo) / 10.0)))
    half = 0.5 * (hi - lo) / meshes
    return SpectralGrid(0.03, 1.0, 37, meshes + 1, sector=(lo - half, hi + half))


#: The grid of the other idealised cases: 0.03-1.0 Hz, 37 frequencies, 36 directions at j 10 deg
#: (a bin along the x axis, for normal incidence).
IDEALISED_GRID = SpectralGrid(0.03, 1.0, 37, 36)


def _physics(friction: bool = True, **overrides):
    from hindcast.sources import SourceTerms

    if not friction:
        overrides.setdefault("friction", None)
    return SourceTerms.swan_gen3_komen(**overrides)


#: relative rise and fall of Hs that make a swing (``fetch_limited``'s ``hs_swing``): the ST6
#: tables' shortest fetches swing by 2.5 % (their README) where the default DIA's
#: step-to-step jitter of a growing sea is a few 1e-3 (BENCHMARKS.md)
SWING = 1e-2


def fetch_limited(u10: float, depth: float, fetch_km, dx_km: float = 0.5, sector=None,
                  friction: bool = True, dt: float = 1800.0, max_hours: float = 96.0,
                  steady_tol: float = 1e-3, spectral: SpectralGrid | None = None,
                  domain_km: float | None = None, envelope_hours: float = 0.0,
                  **physics) -> xr.Dataset:
    """Steady fetch-limited growth under a uniform wind.

    Parameters
    ----------
    u10 : float
        Wind speed at 10 m (m/s), blowing to +x.
    depth : float
        Uniform depth (m).
    fetch_km : float or array_like
        Longest fetch (km) -- output at every node -- or the fetches to report (km, each
        rounded to the nearest node).
    dx_km : float
        Node spacing (km); the tables use 0.5 (5 for the 5000 km runs).
    sector : (float, float) or None
        Directional sector in Cartesian degrees; ``(-90, 90)`` = down-wind half plane.
    friction : bool
        JONSWAP bottom friction on/off.
    dt : float
        Time step (s), 1800 as in the tables (3600 for the 5000 km runs).
    max_hours : float
        Longest simulated time (h); the run stops earlier once steady.
    steady_tol : float
        Steady when the largest relative Hs change over 6 h is below this (the tables'
        ``dHs_rel_last6h`` column is of order 1e-3 and below).
    spectral : SpectralGrid or None
        Default :func:`reference_spectral_grid`.
    domain_km : float or None
        Length of the strip (km), default the longest fetch asked for. With the full
        circle of directions, low-frequency energy made down-wind travels up-wind, so Hs at
        short fetch depends on the strip length: the reference tables used 500 km (5000 km
        for the b tables); e.g. U10 = 10 m/s at 1 km gives Hs 0.34 m on a 100 km strip
        against SWAN's 0.37 m on 500 km. The half plane (``sector=(-90, 90)``) has no
        up-wind travel and no such dependence.
    envelope_hours : float
        If positive, also report the smallest and largest Hs and Tp at each fetch over the
        last ``envelope_hours`` (h) of the run, every step: where a state does not settle
        but keeps swinging between two spectra (the ST6 tables' shortest fetches, whose
        README reports SWAN's own Hs going up and down by 2.5 %), one snapshot is one phase.

    Returns
    -------
    xarray.Dataset
        ``hs`` (m), ``tp``, ``tm01``, ``tm02`` (s), ``dspr`` (deg) on coordinate ``fetch_km``;
        with ``envelope_hours``, also ``hs_min``, ``hs_max`` (m), ``tp_min``, ``tp_max`` (s) and
        ``hs_swing`` (1 where Hs both rose and fell by more than ``SWING`` of itself: a swing, where
        a growing or decaying sea only drifts one way);
        attributes ``hours`` (simulated) and ``steady`` (bool as int).

    Raises
    ------
    ValueError
        On non-positive wind, depth, fetch or spacing.
    """
    positive("u10", u10, "m/s")
    positive("depth", depth, "m")
    positive("dx_km", dx_km, "km")
    if not (np.isfinite(envelope_hours) and envelope_hours >= 0.0):
        raise ValueError(f"envelope_hours: expected a duration >= 0 h, got {envelope_hours}")
    fetches = np.atleast_1d(np.asarray(fetch_km, float))
    if np.any(~(fetches > 0)):
        raise ValueError(f"fetch_km: expected positive fetches (km), got {fetch_km}")
    length_km = fetches.max() if domain_km is None else float(domain_km)
    if not (np.isfinite(length_km) and length_km >= fetches.max()):
        raise ValueError(f"domain_km: expected at least the longest fetch {fetches.max()} km, got {domain_km}")
    dx = dx_km * 1000.0
    nx = int(np.ceil(length_km / dx_km - 1e-9)) + 1
    grid = Grid.regular(nx, 1, dx, dx, depth=depth, periodic_y=True)
    sp = reference_spectral_grid(sector) if spectral is None else spectral
    model = Model(grid, sp, physics=_physics(friction, **physics), wind=Wind(u10, 270.0),
                  rho_air=SWAN_RHO_AIR)
    sim = Simulation(model, dt, initial="default")
    per_window = max(1, int(round(6 * 3600.0 / dt)))
    nsteps_max = int(np.ceil(max_hours * 3600.0 / dt))
    window = {"hs": integral_parameters(sim.energy, sp)["hs"], "steady": False}

    def steady_over_the_window(sim):
        hs = integral_parameters(sim.energy, sp)["hs"]
        change = np.max(np.abs(hs[1:] - window["hs"][1:]) / np.maximum(hs[1:], 1e-12))
        window["hs"] = hs
        if change < steady_tol:
            window["steady"] = True
            return STOP
        return None

    if np.ndim(fetch_km) == 0:
        idx = np.arange(1, min(int(np.ceil(fetches.max() / dx_km - 1e-9)), nx - 1) + 1)
    else:
        idx = np.clip(np.rint(fetches / dx_km).astype(int), 0, nx - 1)
    callbacks = [Every(per_window, steady_over_the_window)]
    nkeep = int(np.ceil(envelope_hours * 3600.0 / dt)) if envelope_hours > 0 else 0
    recent = deque(maxlen=max(nkeep, 1))
    if nkeep:
        def record(sim):
            p = integral_parameters(sim.energy, sp)
            recent.append((p["hs"].ravel()[idx], p["tp"].ravel()[idx]))

        callbacks.insert(0, Every(1, record))
    sim.advance(0, nsteps_max, callbacks)
    steady = window["steady"]
    par = integral_parameters(sim.energy, sp)
    x_km = grid.x[0] / 1000.0
    coords = {"fetch_km": ("fetch_km", x_km[idx], dict(long_name="fetch", units="km"))}
    names = {"hs": "m", "tp": "s", "tm01": "s", "tm02": "s", "dspr": "degree"}
    ds = xr.Dataset({k: ("fetch_km", par[k].ravel()[idx], dict(units=u)) for k, u in names.items()},
                    coords=coords)
    if nkeep:
        hs_t = np.array([r[0] for r in recent])
        tp_t = np.array([r[1] for r in recent])
        hours = float(len(recent) * dt / 3600.0)
        for name, values, unit in (("hs_min", hs_t.min(0), "m"), ("hs_max", hs_t.max(0), "m"),
                                   ("tp_min", tp_t.min(0), "s"), ("tp_max", tp_t.max(0), "s")):
            ds[name] = ("fetch_km", values, dict(units=unit, hours=hours))
        # a swing, not a drift: Hs both fell from a high and rose from a low by more than SWING
        fell = np.max(np.maximum.accumulate(hs_t, axis=0) - hs_t, axis=0)
        rose = np.max(hs_t - np.minimum.accumulate(hs_t, axis=0), axis=0)
        scale = SWING * np.maximum(hs_t.mean(0), 1e-12)
        ds["hs_swing"] = ("fetch_km", ((fell > scale) & (rose > scale)).astype(np.int8),
                          dict(units="1", hours=hours, long_name=f"Hs rose and fell by more than {SWING:g} of itself"))
    ds.attrs.update(u10=u10, depth=depth, dx_km=dx_km, dt=dt, hours=sim.elapsed / 3600.0,
                    steady=int(steady), sector=str(sector))
    return ds


def duration_limited(u10: float, depth: float, hours, dt: float = 600.0, initial_fetch_m: float = 1000.0,
                     friction: bool = True, spectral: SpectralGrid | None = None, **physics) -> xr.Dataset:
    """Growth with duration over a uniform sea (one node, periodic in x and y).

    Parameters
    ----------
    u10 : float
        Wind speed (m/s).
    depth : float
        Depth (m).
    hours : float or array_like
        Duration (h): output every hour up to it, or at the listed hours (multiples of dt).
    dt : float
        Time step (s), default 600.
    initial_fetch_m : float
        Fetch (m) of the INITIAL DEFAULT sea at t = 0 (Komen input has no linear growth).
    friction : bool
        JONSWAP bottom friction on/off.

    Returns
    -------
    xarray.Dataset
        ``hs``, ``tp``, ``tm01``, ``tm02``, ``dspr`` over ``time`` (hours since the start).
    """
    positive("u10", u10, "m/s")
    positive("depth", depth, "m")
    times_h = np.atleast_1d(np.asarray(hours, float))
    if np.any(~(times_h > 0)):
        raise ValueError(f"hours: expected positive durations (h), got {hours}")
    if np.ndim(hours) == 0:
        times_h = np.arange(1.0, float(hours) + 1e-9, 1.0)
    grid = Grid.regular(1, 1, initial_fetch_m, depth=depth, periodic_x=True, periodic_y=True)
    sp = IDEALISED_GRID if spectral is None else spectral
    model = Model(grid, sp, physics=_physics(friction, **physics), wind=Wind(u10, 270.0),
                  rho_air=SWAN_RHO_AIR)
    sim = Simulation(model, dt, initial="default")
    targets = [int(round(t * 3600.0 / dt)) for t in np.sort(times_h)]
    rows = [integral_parameters(sim.energy, sp) for n in targets if n <= 0]

    def at_the_listed_hours(sim, number, last):
        rows.extend(integral_parameters(sim.energy, sp) for n in targets if n == number)

    sim.advance(0, max(targets), [at_the_listed_hours])
    names = {"hs": "m", "tp": "s", "tm01": "s", "tm02": "s", "dspr": "degree"}
    data = {k: ("time", np.array([r[k][0] for r in rows]), dict(units=u)) for k, u in names.items()}
    return xr.Dataset(data, coords={"time": ("time", np.sort(times_h), dict(units="hours"))},
                      attrs=dict(u10=u10, depth=depth, dt=dt))


def shoaling(h0: float, slope: float, period: float, hs0: float, dx: float | None = None,
             gamma: float = 20.0, spread_s: float = 200.0, theta0_deg: float = 0.0,
             spectral: SpectralGrid | None = None, **physics) -> xr.Dataset:
    """Stationary shoaling of a narrow-band sea over a plane slope (1-D strip).

    The depth falls from ``h0`` at x = 0 with ``slope`` (m/m) to 0 (land beyond). A JONSWAP
    spectrum (``hs0``, ``tp = period``, peak enhancement ``gamma``, cos^2s spreading about
    ``theta0_deg`` Cartesian) is held at the deep end. Only the terms named in ``physics``
    are on (e.g. ``breaking=BattjesJanssen1978()``); none by default.

    Returns
    -------
    xarray.Dataset
        ``depth`` (m), ``hs`` (m), ``tp``, ``tm01`` (s), ``dir`` (nautical deg) along ``x`` (m).

    Raises
    ------
    ValueError
        On a non-positive depth, slope, period, height or spacing.
    ConfigError
        On a ``physics`` key that is not a source-term slot.
    """
    positive("h0", h0, "m")
    positive("slope", slope, "m/m")
    positive("period", period, "s")
    positive("hs0", hs0, "m")
    length = h0 / slope
    dx = length / 400.0 if dx is None else dx
    positive("dx", dx, "m")
    x = np.arange(0.0, length + 0.5 * dx, dx)
    depth = h0 - slope * x
    grid = Grid.regular(x.size, 1, dx, dx, depth=depth[None, :], periodic_y=True)
    sp = IDEALISED_GRID if spectral is None else spectral
    phys = None
    if physics:
        from dataclasses import fields

        from hindcast.sources import SourceTerms
        from wavebase.errors import ConfigError

        valid = sorted(f.name for f in fields(SourceTerms))
        unknown = sorted(set(physics) - set(valid))
        if unknown:
            raise ConfigError(f"shoaling: unknown source-term slot(s) {unknown}; valid: {valid}")
        phys = SourceTerms(**physics)
    e0 = jonswap(sp, hs0, period, np.deg2rad(theta0_deg), spread_s=spread_s, gamma=gamma)
    model = Model(grid, sp, physics=phys, boundary={"west": e0})
    sim = Simulation(model, 1e6 if phys is None else 600.0, initial="zero")
    sim.run_stationary(max_iterations=3 if phys is None else 100, drel=1e-4, dhoval=1e-4, dtoval=1e-4)
    par = integral_parameters(sim.energy, sp)
    return xr.Dataset({"depth": ("x", depth, dict(units="m")), "hs": ("x", par["hs"].ravel(), dict(units="m")),
                       "tp": ("x", par["tp"].ravel(), dict(units="s")),
                       "tm01": ("x", par["tm01"].ravel(), dict(units="s")),
                       "dir": ("x", par["dir"].ravel(), dict(units="degree"))},
                      coords={"x": ("x", x, dict(units="m"))},
                      attrs=dict(h0=h0, slope=slope, period=period, hs0=hs0))
