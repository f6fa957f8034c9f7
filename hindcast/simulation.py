"""The hindcast's time stepping: :class:`Simulation` owns the state of a run (the spectrum at
every node, the step count, the time) and advances it through one loop,
:meth:`Simulation.advance`, which shows the progress bar and after each step calls its
callbacks, on schedules (:class:`Every`): the recorder of outputs, the checkpoints,
stop-when-steady, a user's stop. ``run``,
``run_stationary``, :func:`hindcast.pipeline.run_case` and the idealised cases of
:mod:`hindcast.idealised` all step through it::

    model = Model(grid, spectral, physics=SourceTerms.swan_gen3_komen(), wind=Wind(10.0, 270.0))
    sim = Simulation(model, dt=600.0, start="2026-01-01", initial="default")
    out = sim.run(duration=86400.0, output_every=3600.0, points=[(x, y)])

One step is :meth:`Simulation.step` (the scheme is in :mod:`hindcast.model` and
:mod:`hindcast.propagation`). A non-finite value stops the run with
:class:`~wavebase.errors.NumericalBlowUp` naming node, frequency, direction and time.
Restart files (npz, written atomically) hold the spectrum, the step count and the time, so
stop + resume repeats an uninterrupted run bit for bit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numba
import numpy as np

from hindcast.model import Model, initial_default
from hindcast.output import (
    Recorder,
    RunOutput,
    fields_dataset,
    nearest_wet_nodes,
    read_restart,
    spectra_dataset,
    write_restart,
)
from hindcast.parameters import integral_parameters
from hindcast.propagation import SweepSystem, Turning, prepare_rhs, step_theta, sweep_coupled, sweep_geographic
from wavebase.errors import ConfigError, NumericalBlowUp
from wavebase.progress import progress

__all__ = ["Simulation", "StationaryResult", "Every", "STOP"]

#: what a callback of :meth:`Simulation.advance` returns to end the run after this step
STOP = "stop"


class Every:
    """A callback on a schedule: ``action(sim)`` after every step whose number is a multiple
    of ``steps`` and, if ``at_end``, after the last step; returns what ``action`` returns
    (:data:`STOP` ends the run)."""

    def __init__(self, steps: int, action, at_end: bool = False):
        if int(steps) < 1:
            raise ValueError(f"steps: expected a schedule of at least one step, got {steps}")
        self.steps, self.action, self.at_end = int(steps), action, bool(at_end)

    def __call__(self, sim, number: int, last: bool):
        if number % self.steps == 0 or (self.at_end and last):
            return self.action(sim)
        return None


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
            model.courant_check(self.dt)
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
        cap = None
        if m.physics is not None:
            state = m.source_state(self.elapsed, self.start)
            breaking = getattr(m.physics, "breaking", None)
            if breaking is not None and hasattr(breaking, "cap_energy"):
                cap = breaking.cap_energy
                cap_depth = m.grid.depth.ravel()
                cap(e, state, cap_depth)  # SWAN SINTGRL: the spectrum itself, before the sources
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
        if cap is not None:
            cap(e, state, cap_depth)  # and the state the step leaves (WWM-III), so that no output exceeds it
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

    def advance(self, first: int, last: int, callbacks=(), step=None, show_progress: bool = False) -> int:
        """The time loop of every hindcast run: steps ``first + 1 .. last`` (numbers as the
        caller counts them: from the start of the run or of this call), then after each step
        every callback in order, as ``callback(sim, number, is_last)``.

        A callback that returns :data:`STOP` ends the loop after that step (the callbacks
        after it still run for that step); an exception from a callback ends it at once.
        ``step`` (default ``self.step``) is what one step does (``run_stationary`` passes a
        pseudo-time iteration). ``show_progress`` shows a bar of simulated seconds with ETA
        (muted by ``WAVECHAIN_PROGRESS=0``). Returns the number of the last step done.
        """
        step = self.step if step is None else step
        bar = progress(last * self.dt, "hindcast", unit="s", initial=first * self.dt) if show_progress else None
        number = first
        try:
            while number < last:
                step()
                number += 1
                if bar is not None:
                    bar.update(self.dt)
                stop = False
                for callback in callbacks:
                    stop = callback(self, number, number == last) is STOP or stop
                if stop:
                    break
        finally:
            if bar is not None:
                bar.close()
        return number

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
        if not (np.isfinite(duration) and duration >= 0):
            raise ConfigError(f"duration: expected simulated seconds >= 0, got {duration}")
        nsteps = int(np.ceil(duration / self.dt - 1e-9))
        every = max(1, nsteps) if output_every is None else max(1, int(round(output_every / self.dt)))
        if output_every is not None and abs(every * self.dt - output_every) > 1e-6 * self.dt:
            raise ConfigError(f"output_every: {output_every} s is not a multiple of dt = {self.dt} s")
        sites = None if points is None else nearest_wet_nodes(self.model.grid, points)
        records = Recorder([] if sites is None else sites)
        if output_every is not None:
            records.add(self)
        callbacks = [Every(every, records.add)]
        if checkpoint_path is not None:
            ckpt = nsteps if checkpoint_every is None else max(1, int(round(checkpoint_every / self.dt)))
            callbacks.append(Every(max(1, ckpt), lambda sim: sim.save_restart(checkpoint_path), at_end=True))
        self.advance(0, nsteps, callbacks, show_progress=show_progress)
        if not records.times:
            records.add(self)
        fields = fields_dataset(self.model.grid, records.times, records.params)
        spectra = None if sites is None else spectra_dataset(self.model, records.times, sites,
                                                             np.stack(records.spectra))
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
        progress_of = {"prev": integral_parameters(self.energy, self.model.spectral), "share": 0.0,
                       "converged": False}

        def steady(sim, iteration, last):
            cur = integral_parameters(sim.energy, sim.model.spectral)
            prev = progress_of["prev"]
            with np.errstate(invalid="ignore", divide="ignore"):
                dh = np.abs(cur["hs"] - prev["hs"])
                ok_h = (dh <= drel * cur["hs"]) | (dh <= dhoval)
                t1, t0 = np.nan_to_num(cur["tm01"]), np.nan_to_num(prev["tm01"])
                dtm = np.abs(t1 - t0)
                ok_t = (dtm <= drel * t1) | (dtm <= dtoval)
            share = 100.0 * np.mean((ok_h & ok_t)[wet]) if np.any(wet) else 100.0
            progress_of.update(prev=cur, share=share)
            if share >= npnts and iteration > 1:
                progress_of["converged"] = True
                return STOP
            return None

        done = self.advance(0, int(max_iterations), [steady], step=lambda: self.step(dt, advance=False, coupled=True))
        return StationaryResult(done, progress_of["converged"], progress_of["share"])

    # ------------------------------------------------------------------ restart
    def save_restart(self, path: str | os.PathLike):
        """Write the state (spectra, step, time, dt, grid and spectral sizes) to an npz file
        atomically (:func:`wavebase.files.atomic_path`)."""
        return write_restart(self, path)

    @classmethod
    def from_restart(cls, model: Model, path: str | os.PathLike, nan_check: bool = True,
                     coupled: bool = True) -> "Simulation":
        """Resume a simulation of ``model`` from a restart file (``coupled`` as in the
        constructor); raises ConfigError when the file does not match the model's grid or
        spectral grid."""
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
