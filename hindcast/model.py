"""The hindcast model and its time stepper.

``Model`` binds a :class:`~hindcast.grid.Grid`, a :class:`~hindcast.spectral.SpectralGrid`,
the physics (a ``SourceTerms`` from :mod:`hindcast.sources`, or ``None`` for propagation
only), the wind forcing and the boundary spectra; ``Simulation`` owns the state (the
spectrum at every node, the time) and advances it::

    model = Model(grid, spectral, physics=SourceTerms.swan_gen3_komen(), wind=Wind(10.0, 270.0))
    sim = Simulation(model, dt=600.0, start="2026-01-01", initial="default")
    out = sim.run(duration=86400.0, output_every=3600.0, points=[(x, y)])

One step of ``dt`` (see :mod:`hindcast.propagation` for the scheme): (with breaking on)
SWAN's cap of E_tot, the sources ``S, D`` at the current spectrum, then the implicit x-y
sweeps with the sources (``D-`` implicit, SWAN's linearisation) and refraction solved inside
each sweep (SWAN's scheme, :func:`~hindcast.propagation.sweep_coupled`), then the action
limiter of the physics on the step's change. The sources sit inside the implicit
x-y solve rather than in a fractional step after it: split, the steady state would satisfy
``div(cg E) = S / (1 - dt D-)`` instead of ``div(cg E) = S`` -- a large bias at dt = 30 min
where whitecapping makes ``dt D-`` of order -10 -- while coupled, the fixed point is SWAN's.
Refraction as a separate fractional step before the sweeps (``coupled=False``, exactly
conservative each step) is kept as an option; the limiter then still measures the change
from the start of the step. Measured against the state after that fractional step instead,
as before 2026-12-17, the limiter let refraction turn energy shoreward unlimited while it
limited its way out: Hs rose to 1.6 times the offshore value in a band at 12-20 m depth of a
1:250 beach under an oblique wind (``tests/hindcast/test_coastal_pileup.py``).
A non-finite value stops the run with :class:`~wavebase.errors.NumericalBlowUp` naming node,
frequency, direction and time. Restart files (npz, written atomically) hold the spectrum, the
step count and the time, so stop + resume repeats an uninterrupted run bit for bit.

``INITIAL DEFAULT`` (SWAN manual, INITIAL command; SWAN routine SWINCO): a JONSWAP sea from
the local wind, with the deep-water growth curves of Kahma & Calkoen (1992) at a fetch X
equal to the mean grid spacing, ``g Hs/U^2 = 0.00288 (gX/U^2)^0.45`` (i.e.
``g^2 m0/U^4 = 5.2e-7 (gX/U^2)^0.9``) and ``g Tp/U = 0.46 (gX/U^2)^0.27``, capped at
Pierson-Moskowitz (``g Hs/U^2 = 0.21``, ``g Tp/U = 1/0.13``), ``Tp = 2 s`` where
``Hs < 0.05 m``, gamma 3.3 and ``cos^2`` spreading about the wind direction; we also cap Hs
at half the depth.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.grid import Grid
from hindcast.parameters import integral_parameters
from hindcast.propagation import (
    Propagator,
    SweepSystem,
    Turning,
    prepare_rhs,
    step_theta,
    sweep_coupled,
    sweep_geographic,
    turning_faces,
)
from hindcast.spectral import DEPTH_MIN, SpectralGrid, jonswap_spectra, kinematics, nautical_to_cartesian
from wavebase.errors import ConfigError, LimitExceeded, NumericalBlowUp
from wavebase.progress import progress

__all__ = ["Wind", "BoundarySeries", "Model", "Simulation", "StationaryResult", "initial_default"]


def _seconds(times, start) -> np.ndarray:
    """Float seconds from ``start`` of float seconds or datetime64 ``times``."""
    tt = np.atleast_1d(np.asarray(times))
    if np.issubdtype(tt.dtype, np.datetime64):
        tt = (tt - np.datetime64(start)) / np.timedelta64(1, "s")
    return tt.astype(float)


def _time_weight(tt, t) -> tuple[int, float]:
    """Record i and weight w with f(t) = (1 - w) f[i] + w f[i + 1] (held outside the records)."""
    if tt.size == 1 or t <= tt[0]:
        return 0, 0.0
    if t >= tt[-1]:
        return tt.size - 2, 1.0
    i = int(np.searchsorted(tt, t) - 1)
    return i, float((t - tt[i]) / (tt[i + 1] - tt[i]))


class Wind:
    """Wind at 10 m per node, constant or a time series (linear in time, by components).

    Parameters
    ----------
    u10 : float or array_like [nnode] / [ny, nx] or [ntime, ...]
        Wind speed (m/s), >= 0.
    from_deg : float or array_like, like ``u10``
        Nautical direction the wind comes from (deg, clockwise from north).
    times : array_like [ntime] or None
        Seconds since the start of the run (float) or datetime64; ``None`` = constant.

    Raises
    ------
    ValueError
        On negative or non-finite speeds or times not increasing.
    """

    def __init__(self, u10, from_deg, times=None):
        u = np.asarray(u10, float)
        d = np.asarray(from_deg, float)
        if np.any(~np.isfinite(u)) or np.any(u < 0):
            raise ValueError("u10: expected finite wind speeds >= 0 (m/s)")
        if np.any(~np.isfinite(d)):
            raise ValueError("from_deg: expected finite nautical directions (deg)")
        u, d = np.broadcast_arrays(u, d)
        self.times = None if times is None else np.asarray(times)
        if self.times is not None:
            if self.times.ndim != 1 or u.shape[0] != self.times.size:
                raise ValueError(f"times: expected one time per leading entry of u10 ({u.shape[0] if u.ndim else 0}), "
                                 f"got {self.times.shape}")
            if self.times.size > 1 and np.any(np.diff(self.times.astype("float64")) <= 0):
                raise ValueError("times: expected strictly increasing wind times")
        th = nautical_to_cartesian(d)
        self._ux, self._uy = u * np.cos(th), u * np.sin(th)

    def at(self, t, start=None, nnode=None):
        """(u10 [nnode], Cartesian travel-to direction [nnode]) at time ``t`` (s from start)."""
        if self.times is None:
            ux, uy = self._ux, self._uy
        else:
            i, w = _time_weight(_seconds(self.times, start), t)
            j = min(i + 1, self.times.size - 1)
            ux = (1 - w) * self._ux[i] + w * self._ux[j]
            uy = (1 - w) * self._uy[i] + w * self._uy[j]
        ux = np.broadcast_to(np.asarray(ux, float).ravel() if np.ndim(ux) else ux, (nnode,))
        uy = np.broadcast_to(np.asarray(uy, float).ravel() if np.ndim(uy) else uy, (nnode,))
        return np.ascontiguousarray(np.hypot(ux, uy)), np.ascontiguousarray(np.arctan2(uy, ux))


class BoundarySeries:
    """Spectra imposed on an open edge, uniform or per edge node, linear in time.

    The records are either spectra (``BoundarySeries(times, energy)``) or JONSWAP
    parameters (:meth:`jonswap`; the parameters are interpolated in time and the spectrum
    built at each step). A record holds one spectrum for the whole edge or one per node
    along it: ``nedge`` = ``grid.ny`` for ``"west"``/``"east"`` (node ``j`` at position
    ``j``), ``grid.nx`` for ``"south"``/``"north"`` (node ``i`` at position ``i``); the
    entering bins of each edge node are held at its spectrum (land nodes stay dry).

    Parameters
    ----------
    times : array_like [ntime]
        Seconds since the start of the run (float) or datetime64 (UTC), increasing.
    energy : array_like [ntime, nfreq, ndir] or [ntime, nedge, nfreq, ndir]
        E(sigma, theta) (m^2/(rad/s)/rad) on the model's spectral grid.

    Raises
    ------
    ValueError
        On shapes that do not match, negative or non-finite values, times not increasing.
    """

    def __init__(self, times, energy):
        self.times = np.atleast_1d(np.asarray(times))
        self._energy = np.ascontiguousarray(np.asarray(energy, float))
        self._params = None
        if self._energy.ndim not in (3, 4) or self._energy.shape[0] != self.times.size:
            raise ValueError(f"energy: expected [ntime={self.times.size}, (nedge,) nfreq, ndir], "
                             f"got {self._energy.shape}")
        if np.any(~np.isfinite(self._energy)) or np.any(self._energy < 0):
            raise ValueError("energy: boundary spectra must be finite and >= 0")
        self._check_times()

    def _check_times(self):
        if self.times.size > 1 and np.any(np.diff(self.times.astype("float64")) <= 0):
            raise ValueError("times: expected strictly increasing boundary times")

    @classmethod
    def jonswap(cls, spectral, times, hs, tp, dir_from_deg, spread_s=2.0, gamma=3.3,
                grid_rotation_deg=0.0, hs_max=None) -> "BoundarySeries":
        """Parametric JONSWAP x cos^2s boundary (:func:`hindcast.spectral.jonswap_spectra`).

        Parameters
        ----------
        spectral : SpectralGrid
        times : array_like [ntime]
            As for the class.
        hs, tp, dir_from_deg : array_like [ntime] or [ntime, nedge] (scalars broadcast)
            Significant wave height (m, >= 0), peak period (s, > 0), mean direction
            (nautical deg, coming from, clockwise from north).
        spread_s : float
            cos^(2s) spreading exponent (> 0). gamma : float, peak enhancement (>= 1).
        grid_rotation_deg : float or array_like [nedge]
            Meridian convergence at the nodes (deg): directions from true north are turned
            into grid axes, ``theta = rad(270 - dir) + convergence``; 0 for grid north.
        hs_max : float or array_like [nedge] or None
            Cap (m) on the interpolated Hs at each step (e.g. half the depth of the node:
            a boundary above the breaking limit feeds energy breaking removes at once).

        In time, hs and tp are linear and the direction follows its unit vector, between
        records; the spectrum is built from the interpolated parameters.
        """
        times = np.atleast_1d(np.asarray(times))
        hs, tp, dr = (np.asarray(v, float) for v in (hs, tp, dir_from_deg))
        shape = np.broadcast_shapes(hs.shape, tp.shape, dr.shape)
        if len(shape) < 1 or shape[0] != times.size:
            shape = np.broadcast_shapes((times.size,) + (1,) * max(len(shape) - 1, 0), shape)
        hs, tp, dr = (np.ascontiguousarray(np.broadcast_to(v, shape)) for v in (hs, tp, dr))
        if len(shape) > 2 or shape[0] != times.size:
            raise ValueError(f"hs, tp, dir_from_deg: expected [ntime={times.size}] or [ntime, nedge], got {shape}")
        if np.any(~np.isfinite(hs)) or np.any(hs < 0) or np.any(~(tp > 0)) or np.any(~np.isfinite(dr)):
            raise ValueError("hs, tp, dir_from_deg: expected finite hs >= 0 m, tp > 0 s and directions")
        theta = nautical_to_cartesian(dr) + np.deg2rad(np.asarray(grid_rotation_deg, float))
        self = cls.__new__(cls)
        self.times = times
        self._check_times()
        self._energy = None
        self.hs, self.tp, self.dir_from_deg = hs, tp, dr
        self._params = (spectral, np.cos(theta), np.sin(theta), float(spread_s), float(gamma))
        self.hs_max = None if hs_max is None else np.asarray(hs_max, float)
        return self

    @classmethod
    def from_efth(cls, efth, spectral, grid_rotation_deg: float = 0.0) -> "BoundarySeries":
        """From a wavespectra-style DataArray ``efth(time, freq, dir)`` or
        ``efth(time, site, freq, dir)`` with one site per edge node (m^2/Hz/deg, dir nautical
        coming from), put on the model's bins by :func:`hindcast.spectral.regrid_efth`
        (linear in frequency, zero outside the given range; periodic linear in direction,
        turned into grid axes by ``grid_rotation_deg``)."""
        from hindcast.spectral import regrid_efth

        for dim in ("time", "freq", "dir"):
            if dim not in efth.dims:
                raise ValueError(f"efth: expected dimensions (time, [site,] freq, dir), got {efth.dims}")
        dims = ("time", "site", "freq", "dir") if "site" in efth.dims else ("time", "freq", "dir")
        arr = efth.transpose(*dims).values.astype(float)
        return cls(efth.time.values, regrid_efth(arr, efth.freq.values, efth.dir.values, spectral, grid_rotation_deg))

    @property
    def per_node(self) -> bool:
        """True when each record holds one spectrum per edge node."""
        return self._energy.ndim == 4 if self._energy is not None else self.hs.ndim == 2

    @property
    def nedge(self) -> int | None:
        """Nodes along the edge (per-node series) or None (uniform)."""
        if not self.per_node:
            return None
        return self._energy.shape[1] if self._energy is not None else self.hs.shape[1]

    def record(self, i: int) -> np.ndarray:
        """The spectra of record ``i``: E[(nedge,) nfreq, ndir]."""
        if self._energy is not None:
            return self._energy[i]
        return self._build(self.hs[i], self.tp[i], self._params[1][i], self._params[2][i])

    @property
    def energy(self) -> np.ndarray:
        """All records: E[ntime, (nedge,) nfreq, ndir]."""
        if self._energy is not None:
            return self._energy
        return np.stack([self.record(i) for i in range(self.times.size)])

    def _build(self, hs, tp, c, s):
        spectral, _, _, spread, gamma = self._params
        if self.hs_max is not None:
            hs = np.minimum(hs, self.hs_max)
        e = jonswap_spectra(spectral, hs, tp, np.arctan2(s, c), spread, gamma)
        return e if np.ndim(hs) else e[0]

    def at(self, t: float, start=None) -> np.ndarray:
        """E[(nedge,) nfreq, ndir] at ``t`` seconds from the start (held outside the records)."""
        i, w = _time_weight(_seconds(self.times, start), t)
        j = min(i + 1, self.times.size - 1)
        if self._energy is not None:
            if w == 0.0:
                return self._energy[i]
            if w == 1.0:
                return self._energy[j]
            return (1.0 - w) * self._energy[i] + w * self._energy[j]
        _, c, s, _, _ = self._params

        def lerp(a):
            return (1.0 - w) * a[i] + w * a[j]

        return self._build(lerp(self.hs), lerp(self.tp), lerp(c), lerp(s))


def initial_default(spectral, u10, wind_dir, depth, fetch, g=9.81):
    """SWAN ``INITIAL DEFAULT`` spectra: E[nnode, nfreq, ndir] from the local wind.

    Kahma & Calkoen (1992) at fetch ``fetch`` (m), capped at Pierson-Moskowitz, as SWAN's
    SWINCO (see the module docstring); JONSWAP gamma 3.3 with cos^2 spreading around
    ``wind_dir`` (Cartesian, rad); zero where ``u10 = 0`` or on land; Hs capped at 0.5 depth.
    """
    u10, depth = np.asarray(u10, float), np.asarray(depth, float)
    e = np.zeros((depth.size, spectral.nfreq, spectral.ndir))
    sea = np.flatnonzero((depth > 0) & (u10 > 0))
    if sea.size == 0:
        return e
    u = u10[sea]
    chi = g * fetch / u**2
    hs = np.minimum(0.00288 * chi**0.45, 0.21) * u**2 / g
    tp = np.minimum(0.46 * chi**0.27, 1.0 / 0.13) * u / g
    tp = np.where(hs < 0.05, 2.0, tp)  # SWAN SWINCO (41.51): a small initial sea gets Tp = 2 s
    e[sea] = jonswap_spectra(spectral, np.minimum(hs, 0.5 * depth[sea]), tp, np.asarray(wind_dir, float)[sea], ms=2.0)
    return e


class Model:
    """Grid, spectral grid, physics, forcing and boundaries of one hindcast.

    Parameters
    ----------
    grid : Grid
    spectral : SpectralGrid
    physics : object or None
        ``SourceTerms`` with ``accumulate(energy, state, source, diagonal)`` (and optionally a
        ``limit_step(energy_new, energy_start, state)`` action limiter); ``None``: no sources.
    wind : Wind or None
        Needed when the physics has wind input; ``None`` = calm.
    boundary : dict or None
        Boundary spectra by side (``"west"``, ``"east"``, ``"south"``, ``"north"``): an array
        E[nfreq, ndir] (m^2/(rad/s)/rad, e.g. from :func:`hindcast.spectral.jonswap`) for the
        whole edge, an array E[nedge, nfreq, ndir] with one spectrum per edge node, or a
        :class:`BoundarySeries` (either form, varying in time); sides not named are free
        (nothing enters). See :class:`~hindcast.propagation.Propagator`.
    refraction : bool
        Depth refraction on (default) or off.
    max_cfl : float or None
        Refuse time steps whose largest geographic Courant number exceeds this (the scheme is
        unconditionally stable; this guards accuracy). ``None`` = no limit.
    g, rho_air, rho_water : float
        Gravity (m/s^2, 9.81), air (1.225) and water (1025) density (kg/m^3).

    Raises
    ------
    ConfigError
        On objects of the wrong type.
    """

    def __init__(self, grid: Grid, spectral: SpectralGrid, physics=None, wind: Wind | None = None,
                 boundary=None, refraction: bool = True, max_cfl: float | None = None,
                 g: float = 9.81, rho_air: float = 1.225, rho_water: float = 1025.0):
        if not isinstance(grid, Grid):
            raise ConfigError(f"grid: expected a hindcast.grid.Grid, got {type(grid).__name__}")
        if not isinstance(spectral, SpectralGrid):
            raise ConfigError(f"spectral: expected a hindcast.spectral.SpectralGrid, got {type(spectral).__name__}")
        if physics is not None and not hasattr(physics, "accumulate"):
            raise ConfigError("physics: expected a SourceTerms (with accumulate(...)) or None")
        if wind is not None and not isinstance(wind, Wind):
            raise ConfigError(f"wind: expected a hindcast.model.Wind, got {type(wind).__name__}")
        self.grid, self.spectral, self.physics, self.wind = grid, spectral, physics, wind
        self.refraction, self.max_cfl = bool(refraction), max_cfl
        self.g, self.rho_air, self.rho_water = float(g), float(rho_air), float(rho_water)
        self.boundary = {} if boundary is None else dict(boundary)
        self.boundary_series = {side: v for side, v in self.boundary.items() if isinstance(v, BoundarySeries)}
        # series start from their first record; each step sets the value for its end time
        static = {side: (v.record(0) if isinstance(v, BoundarySeries) else v) for side, v in self.boundary.items()}
        self.propagator = Propagator(grid, spectral, static)
        self.update_depth(grid.depth)

    def boundary_at(self, t: float, start=None) -> dict:
        """Spectra the open edges hold at ``t`` seconds from ``start``: side ->
        E[(nedge,) nfreq, ndir] (m^2/(rad/s)/rad), for every side named in ``boundary``."""
        return {side: (v.at(t, start) if isinstance(v, BoundarySeries) else np.asarray(v, float))
                for side, v in self.boundary.items()}

    def set_boundary(self, t: float, start=None) -> None:
        """Hold the time-varying boundary spectra at their values for ``t`` seconds from
        ``start`` (each step calls it with the time at the end of the step: implicit in time)."""
        pr = self.propagator
        for side, series in self.boundary_series.items():
            pr.held_value[pr.boundary_rows[side]] = series.at(t, start)

    def update_depth(self, depth):
        """Set a new depth field (m) [ny, nx]: recompute mask and kinematics. Nodes that fall
        dry (depth <= 0) lose their energy at the next step; nodes that become wet start at 0."""
        self.grid.depth = depth
        d = self.grid.depth.ravel()
        self.wet = self.grid.wet.ravel().copy()
        # kinematics at max(depth, DEPTH_MIN) everywhere (sources see finite k, cg on land);
        # propagation uses cg = 0 on land
        self.depth_eff = np.maximum(d, DEPTH_MIN)
        self.k, self.cg_all, self.dsdd = kinematics(self.spectral.sigma, self.depth_eff, self.g)
        self.cg = np.ascontiguousarray(np.where(self.wet[:, None], self.cg_all, 0.0))
        self.dsdd[~self.wet] = 0.0
        self.propagator.area = np.where(self.grid.wet.ravel(), self.grid.area.ravel(), 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            self.turn_rate = np.where(self.k > 0, self.dsdd / np.where(self.k > 0, self.k, 1.0), 0.0)
        self.ddx = np.ascontiguousarray(self.grid.ddepth_dx.ravel())
        self.ddy = np.ascontiguousarray(self.grid.ddepth_dy.ravel())
        self.refraction_active = (self.wet & ((self.ddx != 0) | (self.ddy != 0))
                                  & np.any(self.turn_rate > 0, axis=1))
        self.current_gradients = np.zeros((d.size, 4))
        self.turn_faces, self.turn_largest = turning_faces(self.propagator.theta_face, self.ddx, self.ddy,
                                                           self.current_gradients)

    def source_state(self, t, start=None):
        """The :class:`hindcast.sources.state.SourceState` at ``t`` seconds from the start."""
        from hindcast.sources.state import SourceState

        n = self.grid.nnode
        if self.wind is None:
            u10, wdir = np.zeros(n), np.zeros(n)
        else:
            u10, wdir = self.wind.at(t, start, n)
            # true-east-based Cartesian -> grid Cartesian: rotate by the meridian convergence
            wdir = wdir + self.grid.convergence.ravel()
        return SourceState(self.spectral.sigma, self.spectral.dsigma, self.spectral.theta,
                           float(self.spectral.dtheta), self.depth_eff,
                           self.k, self.cg_all, np.ascontiguousarray(u10), np.ascontiguousarray(wdir),
                           self.g, self.rho_air, self.rho_water)


@dataclass
class StationaryResult:
    """Outcome of :meth:`Simulation.run_stationary`: iterations done, whether SWAN's
    criterion held, and the final share (%) of wet nodes that met it."""

    iterations: int
    converged: bool
    accepted_percent: float


class Simulation:
    """The state of a run (spectra, time) and its time stepping.

    Parameters
    ----------
    model : Model
    dt : float
        Global time step (s), > 0.
    start : str or numpy.datetime64
        Start time (UTC).
    initial : "default", "zero" or array [nnode, nfreq, ndir]
        ``"default"``: SWAN INITIAL DEFAULT from the wind at the start (zero without wind);
        ``"zero"``: a flat sea.
    nan_check : bool
        Check every step for non-finite values (default on).
    coupled : bool
        Refraction solved inside the x-y sweeps (default; SWAN's way: the limiter sees the
        whole change of a step and the steady state is exact) rather than as a fractional
        step before them (``False``: exact conservation each step); stationary iterations
        always couple.

    Raises
    ------
    ConfigError
        On a non-positive dt or a bad initial spectrum.
    LimitExceeded
        If ``model.max_cfl`` is set and the Courant number at ``dt`` exceeds it.
    """

    def __init__(self, model: Model, dt: float, start="2000-01-01T00:00", initial="default",
                 nan_check: bool = True, coupled: bool = True):
        if not (np.isfinite(dt) and dt > 0):
            raise ConfigError(f"dt: expected a positive time step (s), got {dt}")
        self.model, self.dt = model, float(dt)
        self.start = np.datetime64(start, "ns")
        self.nan_check = nan_check
        self.coupled = bool(coupled)
        self.step_count = 0
        if model.max_cfl is not None:
            cfl = model.propagator.courant_max(model.cg, self.dt)
            if cfl > model.max_cfl:
                raise LimitExceeded(f"dt: Courant number {cfl:.3g} at dt = {dt} s exceeds max_cfl = "
                                    f"{model.max_cfl}; use dt <= {dt * model.max_cfl / cfl:.4g} s")
        shape = (model.grid.nnode, model.spectral.nfreq, model.spectral.ndir)
        if isinstance(initial, str):
            if initial == "zero":
                e = np.zeros(shape)
            elif initial == "default":
                st = model.source_state(0.0, self.start)
                e = initial_default(model.spectral, st.u10, st.wind_dir, model.grid.depth.ravel(),
                                    model.grid.mean_spacing, model.g)
            else:
                raise ConfigError(f"initial: expected 'default', 'zero' or an array, got {initial!r}")
        else:
            e = np.array(initial, dtype=float)
            if e.shape != shape:
                raise ConfigError(f"initial: expected an array of shape {shape}, got {e.shape}")
            if np.any(~np.isfinite(e)) or np.any(e < 0):
                raise ConfigError("initial: spectrum must be finite and >= 0")
        e[~model.wet] = 0.0
        self.energy = np.ascontiguousarray(e)
        self._old = np.empty_like(self.energy)
        self._start = None  # the start of a step, for the limiter after a fractional refraction step
        self._source = np.zeros_like(self.energy)
        self._diag = np.zeros_like(self.energy)

    # ------------------------------------------------------------------ time
    @property
    def elapsed(self) -> float:
        return self.step_count * self.dt

    @property
    def time(self) -> np.datetime64:
        return self.start + np.timedelta64(int(round(self.elapsed * 1e9)), "ns")

    # ------------------------------------------------------------------ stepping
    def step(self, dt: float | None = None, advance: bool = True, coupled: bool | None = None):
        """Advance one step of ``dt`` (default the simulation's); ``advance=False`` is a
        pseudo-time iteration (stationary mode) that leaves the clock unchanged.

        ``coupled`` (default ``self.coupled``): refraction inside the geographic sweeps
        (SWAN's way; exact steady state, conservative only once converged) instead of a
        separate fractional step (exactly conservative every step)."""
        m = self.model
        dt = self.dt if dt is None else dt
        inv_dt = 1.0 / dt
        e = self.energy
        e[~m.wet] = 0.0
        coupled = self.coupled if coupled is None else coupled
        refract = m.refraction and bool(np.any(m.refraction_active))
        limit = m.physics is not None and hasattr(m.physics, "limit_step")
        state = None
        if m.physics is not None:
            state = m.source_state(self.elapsed, self.start)
            breaking = getattr(m.physics, "breaking", None)
            if breaking is not None and hasattr(breaking, "cap_energy"):
                breaking.cap_energy(e, state)  # SWAN SINTGRL: the spectrum itself, before the sources
        reference = self._old
        if refract and not coupled:
            if limit:
                # SWAN's limiter bounds the change over the whole step, refraction included
                if self._start is None:
                    self._start = np.empty_like(e)
                np.copyto(self._start, e)
                reference = self._start
            step_theta(e, m.turn_rate, m.turn_faces, m.turn_largest, inv_dt, m.spectral.dtheta,
                       m.spectral.full_circle, m.refraction_active)
        np.copyto(self._old, e)
        self._source.fill(0.0)
        self._diag.fill(0.0)
        if m.physics is not None:
            m.physics.accumulate(self._old, state, self._source, self._diag)
        pr = m.propagator
        # implicit in time: the boundary value at the end of the step
        m.set_boundary(self.elapsed + (dt if advance else 0.0), self.start)
        prepare_rhs(self._old, self._source, self._diag, pr.area, inv_dt)
        system = SweepSystem(self._source, self._diag, m.cg)
        if refract and coupled:
            turning = Turning(m.turn_rate, m.turn_faces, m.turn_largest, float(inv_dt), float(m.spectral.dtheta),
                              bool(m.spectral.full_circle))
            sweep_coupled(e, system, pr.sweep_geometry(), turning, numba.get_num_threads())
        else:
            sweep_geographic(e, system, pr.sweep_geometry(), numba.get_num_threads())
        if limit:
            # SWAN's limiter acts on the change over the step; no clipping at 0 needed after
            # it: the limited change lies between 0 - E_old and dE
            m.physics.limit_step(e, reference, state)
        if self.nan_check:
            self._check_finite(dt if advance else 0.0)
        if advance:
            self.step_count += 1

    def _check_finite(self, dt_ahead):
        e = self.energy
        # a NaN or inf anywhere makes the sum non-finite: one cheap pass in the usual case
        if np.isfinite(np.sum(e)):
            return
        bad = np.argwhere(~np.isfinite(e))
        if bad.size == 0:
            return  # the sum overflowed, every value is finite
        p, i, d = bad[0]
        g, s = self.model.grid, self.model.spectral
        j, ii = divmod(int(p), g.nx)
        when = self.time + np.timedelta64(int(round(dt_ahead * 1e9)), "ns")
        raise NumericalBlowUp(
            f"hindcast: non-finite energy ({e[p, i, d]}) at node (j={j}, i={ii}) "
            f"x={g.x[j, ii]:.1f} m y={g.y[j, ii]:.1f} m, freq={s.freq[i]:.4f} Hz, "
            f"dir={s.dir_nautical[d]:.1f} deg nautical (from), time {str(when)[:19]} (step {self.step_count + 1})")

    def run(self, duration: float, output_every: float | None = None, points=None,
            show_progress: bool = True, checkpoint_path=None, checkpoint_every: float | None = None):
        """Advance by ``duration`` seconds (a whole number of steps, rounded up).

        Parameters
        ----------
        duration : float
            Simulated seconds, >= 0.
        output_every : float or None
            Interval (s, a multiple of dt) of gridded parameters and point spectra; ``None``
            = only the final state.
        points : sequence of (x, y) or None
            Output sites (m, grid CRS); each takes the nearest wet node.
        show_progress : bool
            tqdm bar with ETA (also muted by ``WAVECHAIN_PROGRESS=0``).
        checkpoint_path : path or None
            Restart file (npz) rewritten atomically every ``checkpoint_every`` simulated
            seconds (default: only at the end of the run).

        Returns
        -------
        hindcast.output.RunOutput
            ``fields``: Dataset hs, tp, tm01, tm02, dir, dspr (time, y, x);
            ``spectra``: Dataset efth (time, site, freq, dir) or None.
        """
        from hindcast.output import RunOutput, fields_dataset, nearest_wet_nodes, spectra_dataset

        if not (np.isfinite(duration) and duration >= 0):
            raise ConfigError(f"duration: expected simulated seconds >= 0, got {duration}")
        nsteps = int(np.ceil(duration / self.dt - 1e-9))
        every = nsteps if output_every is None else max(1, int(round(output_every / self.dt)))
        if output_every is not None and abs(every * self.dt - output_every) > 1e-6 * self.dt:
            raise ConfigError(f"output_every: {output_every} s is not a multiple of dt = {self.dt} s")
        sites = None if points is None else nearest_wet_nodes(self.model.grid, points)
        times, params, specs = [], [], []

        def record():
            times.append(self.time)
            params.append(integral_parameters(self.energy, self.model.spectral))
            if sites is not None:
                specs.append(self.energy[sites].copy())

        if output_every is not None:
            record()
        ckpt = None
        if checkpoint_path is not None:
            ckpt = nsteps if checkpoint_every is None else max(1, int(round(checkpoint_every / self.dt)))
        bar = progress(nsteps * self.dt, "hindcast", unit="s") if show_progress else None
        try:
            for n in range(nsteps):
                self.step()
                if bar is not None:
                    bar.update(self.dt)
                if (n + 1) % every == 0 and (output_every is not None or n + 1 == nsteps):
                    record()
                if ckpt is not None and ((n + 1) % ckpt == 0 or n + 1 == nsteps):
                    self.save_restart(checkpoint_path)
        finally:
            if bar is not None:
                bar.close()
        if not times:
            record()
        fields = fields_dataset(self.model.grid, times, params)
        spectra = None if sites is None else spectra_dataset(self.model, times, sites, np.stack(specs))
        return RunOutput(fields, spectra)

    def run_stationary(self, dt_pseudo: float | None = None, max_iterations: int = 50,
                       drel: float = 0.02, dhoval: float = 0.02, dtoval: float = 0.02,
                       npnts: float = 98.0) -> StationaryResult:
        """Iterate to a steady state with the wind and boundaries of the current time.

        Each iteration is one implicit step in pseudo time ``dt_pseudo`` (default the
        simulation's dt; the fixed point does not depend on it). SWAN's ACCURACY criterion
        (SWAN manual, NUMERIC STOPC off): stop when, in at least ``npnts`` % of the wet
        nodes, the change of hs is below ``drel`` relative or ``dhoval`` m, and the change of
        tm01 below ``drel`` relative or ``dtoval`` s. The clock does not advance.
        """
        dt = self.dt if dt_pseudo is None else float(dt_pseudo)
        wet = self.model.wet
        prev = integral_parameters(self.energy, self.model.spectral)
        share = 0.0
        for it in range(1, int(max_iterations) + 1):
            self.step(dt, advance=False, coupled=True)
            cur = integral_parameters(self.energy, self.model.spectral)
            with np.errstate(invalid="ignore", divide="ignore"):
                dh = np.abs(cur["hs"] - prev["hs"])
                ok_h = (dh <= drel * cur["hs"]) | (dh <= dhoval)
                t1, t0 = np.nan_to_num(cur["tm01"]), np.nan_to_num(prev["tm01"])
                dtm = np.abs(t1 - t0)
                ok_t = (dtm <= drel * t1) | (dtm <= dtoval)
            share = 100.0 * np.mean((ok_h & ok_t)[wet]) if np.any(wet) else 100.0
            prev = cur
            if share >= npnts and it > 1:
                return StationaryResult(it, True, share)
        return StationaryResult(int(max_iterations), False, share)

    # ------------------------------------------------------------------ restart
    def save_restart(self, path: str | os.PathLike):
        """Write the state (spectra, step, time, dt, grid and spectral sizes) to an npz file
        atomically (:func:`wavebase.files.atomic_path`)."""
        from hindcast.output import write_restart

        return write_restart(self, path)

    @classmethod
    def from_restart(cls, model: Model, path: str | os.PathLike, nan_check: bool = True,
                     coupled: bool = True) -> "Simulation":
        """Resume a simulation of ``model`` from a restart file (``coupled`` as in the
        constructor); raises ConfigError when the file does not match the model's grid or
        spectral grid."""
        from hindcast.output import read_restart

        data = read_restart(path)
        shape = (model.grid.nnode, model.spectral.nfreq, model.spectral.ndir)
        if data["energy"].shape != shape:
            raise ConfigError(f"{path}: restart spectra have shape {data['energy'].shape}, the model needs {shape}")
        if not np.allclose(data["freq"], model.spectral.freq) or not np.allclose(data["theta"], model.spectral.theta):
            raise ConfigError(f"{path}: restart spectral grid differs from the model's")
        energy = np.asarray(data["energy"], dtype=float)
        if not np.isfinite(energy).all():
            raise ConfigError(f"{path}: restart spectra hold non-finite values")
        # The state is taken as saved, bit for bit: the solver's round-off can leave
        # values of order -1e-19 that the >= 0 check of a user-given initial sea refuses.
        sim = cls(model, float(data["dt"]), start=data["start"], initial="zero", nan_check=nan_check,
                  coupled=coupled)
        sim.energy[...] = energy
        sim.step_count = int(data["step"])
        return sim
