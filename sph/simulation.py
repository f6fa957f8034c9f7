"""A flume run: solver + probes + output schedule + checkpoints (the edge between the
numerics and the files).

Probes are sampled at exactly ``k / probe_rate`` seconds: the time step is shortened so that
a step ends on each sampling time. Snapshots and checkpoints follow the same rule with
``snapshot_interval`` and ``checkpoint_interval``. A NaN/inf raises
:class:`~wavebase.errors.NumericalBlowUp` from the solver; the last checkpoint on disk is
kept, and the probe series up to the failure are written before the error propagates.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sph import io
from sph.build import build_solver
from sph.case import Case
from sph.probes import ProbeSet
from wavebase.errors import ConfigError, NumericalBlowUp
from wavebase.progress import progress

MIN_DT_FRACTION = 1e-6  # a step below this fraction of the first one means the run collapsed


class Simulation:
    """Run ``case`` with ``signal`` (piston Dataset or None), writing into ``out_dir``.

    Parameters
    ----------
    case : Case
    signal : xarray.Dataset or None
    out_dir : path or None
        Output folder; None keeps everything in memory (tests).
    """

    def __init__(self, case: Case, signal=None, out_dir=None):
        self.case = case
        self.solver, self.bodies = build_solver(case, signal)
        self.probes = ProbeSet(case, self.bodies)
        self.out_dir = None if out_dir is None else Path(out_dir)
        self.times: list[float] = []
        self.values: list[np.ndarray] = []
        self.sample_index = 0
        self.snapshot_index = 0
        self.checkpoint_index = 1  # the first checkpoint is at 1 x checkpoint_interval
        self.started = False

    # ----------------------------------------------------------------- schedule
    def _next(self, interval: float, index: int) -> float:
        return np.inf if interval <= 0 else index * interval

    def _sample(self) -> None:
        self.times.append(self.solver.time)
        self.values.append(self.probes.sample(self.solver))
        self.sample_index += 1

    def resume(self) -> None:
        """Restore state and records from ``out_dir/checkpoint``."""
        particles, time, step, extra = io.read_checkpoint(self.out_dir)
        if particles.n != self.solver.particles.n:
            raise ConfigError(f"--resume: the checkpoint in {self.out_dir} has {particles.n} particles, "
                              f"the case builds {self.solver.particles.n} (different dx or geometry?)")
        self.solver.particles = particles
        self.solver.time, self.solver.step = time, step
        self.times = list(extra["probe_times"])
        self.values = list(extra["probe_values"].reshape(len(self.times), -1))
        self.sample_index, self.snapshot_index, self.checkpoint_index = (int(v) for v in extra["indices"])
        reference = extra.get("neighbour_reference")
        self.solver.initialise(accelerations=(particles.ax.copy(), particles.az.copy()),
                               neighbour_reference=None if reference is None else (reference[0], reference[1]))
        self.started = True

    def checkpoint(self) -> None:
        if self.out_dir is None:
            return
        extra = {
            "probe_times": np.array(self.times, dtype=np.float64),
            "probe_values": np.array(self.values, dtype=np.float64).reshape(len(self.times), -1),
            "indices": np.array([self.sample_index, self.snapshot_index, self.checkpoint_index]),
        }
        if self.solver.verlet.reference is not None:  # the positions the neighbour list was built from
            extra["neighbour_reference"] = np.stack(self.solver.verlet.reference)
        io.write_checkpoint(self.out_dir, self.solver.particles, self.solver.time, self.solver.step, extra)

    def dataset(self):
        return io.probes_dataset(self.times, self.values, self.probes.names, self.probes.units,
                                 self.case.attributes() | {"c0": self.solver.scheme.c0},
                                 self.probes.variable_attributes)

    # ---------------------------------------------------------------------- run
    def run(self, show_progress: bool = True):
        """Run to ``case.time.t_end``; returns the probe Dataset (also written to probes.nc)."""
        solver = self.solver
        ts = self.case.time
        t_end = ts.t_end
        if not self.started:
            solver.initialise()
            self.started = True
        eps = 1e-9
        dt_first = solver.time_step()
        bar = progress(t_end, desc=f"sph {self.case.name}", unit="s") if show_progress else None
        if bar is not None:
            bar.update(solver.time)
        try:
            while True:
                t = solver.time
                if self.sample_index / ts.probe_rate <= t + eps:
                    self._sample()
                snap = self._next(ts.snapshot_interval, self.snapshot_index)
                if snap <= t + eps:
                    self._snapshot()
                chk = self._next(ts.checkpoint_interval, self.checkpoint_index)
                if chk <= t + eps:
                    self.checkpoint_index += 1
                    self.checkpoint()
                    self._write_probes()  # the series so far, readable while the run goes on
                if t >= t_end - eps:
                    break
                target = min(t_end, self.sample_index / ts.probe_rate,
                             self._next(ts.snapshot_interval, self.snapshot_index),
                             self._next(ts.checkpoint_interval, self.checkpoint_index))
                dt = solver.time_step()
                if dt < MIN_DT_FRACTION * dt_first:
                    raise NumericalBlowUp(f"time step collapsed to {dt:.3g} s at step {solver.step}, "
                                          f"t = {t:.6g} s (accelerations diverging)")
                if target - t < dt * (1 + 1e-6):
                    dt = target - t
                elif target - t < 2 * dt:
                    dt = 0.5 * (target - t)  # two even steps rather than a sliver
                solver.advance(dt)
                if bar is not None:
                    bar.update(solver.time - t)
        except NumericalBlowUp:
            self._write_probes()
            raise
        finally:
            if bar is not None:
                bar.close()
        self.checkpoint()
        return self._write_probes()

    def _snapshot(self) -> None:
        if self.out_dir is not None:
            io.write_snapshot(self.solver.particles,
                              self.out_dir / "snapshots" / f"{self.case.name}_{self.snapshot_index:05d}.vtu",
                              self.solver.time)
        self.snapshot_index += 1

    def _write_probes(self):
        ds = self.dataset()
        if self.out_dir is not None:
            io.write_probes(ds, self.out_dir / "probes.nc")
        return ds
