"""SPH throughput: 2-D dam break at about 20k and 80k particles and the sample chain's deck
flume (issues 5 and 12, docs/validation.md).

Prints particle-steps per second (one neighbour list and one momentum evaluation per step),
simulated seconds per wall second, neighbour builds per step (the cell searches of the Verlet
list, ``sph.neighbours``) and the split of wall time between neighbour search (cell search,
filter of the wide list, pair factors), forces (wall condition, correction matrix, momentum,
continuity) and integration (kicks, drift, EOS, checks). The dam break is the Zhou et al.
(1999) geometry (column 1.2 m x 0.6 m, tank 3.22 m x 1.8 m), with dx chosen for the particle
count; the deck flume is ``RUN/05_sph/case.toml`` of a finished ``wavechain run`` (its
signal included), given with ``--deck RUN``.

Each size is first run to ``--t-start`` (dam break: 0.2 s, the surge running along the bed;
deck flume: the focus time of ``RUN/04_signal/design.toml``, the impact), so the timed steps
are of a moving flow and not of a column at rest (where a Verlet list is never rebuilt and the
figure would flatter it). Every repeat then times the same ``--steps`` steps from a copy of
that state. The machines are shared: the load from *other* processes during each timed run is
measured from /proc/stat minus this process's own CPU time (/proc/self/stat), and runs where
it exceeds 0.1 core are flagged DISCARD.

Reference on this machine class (2 cores, 2 threads, 2-D dam break of 21-25k particles, one
force evaluation per step): DualSPHysics 5.4 CPU 2.15e6 particle-steps/s, PySPH 1.0b2 1.91e6.

Per simulated second the step size matters too. The script prints our mean dt and, for the same
dp, the acoustic step DualSPHysics takes with the defaults of its example cases
(``coefsound = 20``, so c0 = 20 sqrt(g H) with H the highest water level; ``coefh = 1.2``,
h = 1.2 sqrt(2) dp in 2-D; ``cflnumber = 0.2``; dt = 0.2 h / c0 at rest), and from the two
the simulated seconds per wall second each code would reach at its particle-steps figure. This
is an estimate from DualSPHysics' documented defaults, not a run of DualSPHysics, and equal
dp is not shown to be equal accuracy (its larger h has ~1.7x our neighbours per particle).

usage: python benchmarks/sph_throughput.py [--threads 2] [--steps 200] [--repeats 7]
           [--sizes 20000 80000] [--deck RUN]
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import os
import time
from pathlib import Path

import numba
import numpy as np
import xarray as xr

from sph.case import load_sph_case
from sph.simulation import SPHRun
from wavebase.config import load_toml

CASE = os.path.join(os.path.dirname(__file__), "..", "data", "cases", "dam_break_zhou.toml")
HZ = os.sysconf("SC_CLK_TCK")
DSPH_RATE = 2.15e6  # DualSPHysics 5.4 CPU, 2 threads, 2-D dam break 21-25k particles (issue 5)


def busy_jiffies() -> int:
    with open("/proc/stat") as fh:
        fields = [int(v) for v in fh.readline().split()[1:]]
    idle = fields[3] + fields[4]
    return sum(fields[:8]) - idle


def own_jiffies() -> int:
    with open("/proc/self/stat") as fh:
        parts = fh.read().rsplit(")", 1)[1].split()
    return int(parts[11]) + int(parts[12])  # utime + stime


def dx_for(n_particles: int) -> float:
    # fluid 1.2 x 0.6 m^2 plus ~3 layers around a 3.22 m x 1.8 m tank
    a, b = 0.72, 3 * (3.22 + 2 * 1.8)
    return (b + np.sqrt(b * b + 4 * a * n_particles)) / (2 * n_particles)


def prepared_dam_break(n_target: int, t_start: float) -> SPHRun:
    case, _ = load_sph_case(CASE, dx=dx_for(n_target), t_end=10.0)
    # the default scheme, as every earlier row of BENCHMARKS.md and DualSPHysics' defaults:
    # the Zhou case itself runs delta-plus-SPH (shifting and the tensile control) since 2026-12-18
    case = dataclasses.replace(case, physics=dataclasses.replace(case.physics, shifting="none",
                                                                 tensile_control="none"))
    return advanced(SPHRun(case), t_start)


def prepared_deck_flume(run_dir: Path, t_start: float | None) -> SPHRun:
    case, _ = load_sph_case(run_dir / "05_sph" / "case.toml")
    with xr.open_dataset(case.piston.signal) as ds:
        signal = ds.load()
    if t_start is None:
        design = load_toml(run_dir / "04_signal" / "design.toml")
        t_start = float(design["signal"]["t_focus"])
    return advanced(SPHRun(case, signal), t_start)


def advanced(sim: SPHRun, t_start: float) -> SPHRun:
    sim.solver.initialise()
    sim.solver.run_until(t_start)
    return sim


def measure(prepared: SPHRun, steps: int) -> dict:
    """Time ``steps`` steps of a copy of the prepared run."""
    solver = copy.deepcopy(prepared.solver)
    for k in solver.timings:
        solver.timings[k] = 0.0
    verlet = getattr(solver, "verlet", None)  # None: a commit before the Verlet list (A/B runs)
    builds0 = verlet.builds if verlet is not None else 0
    busy0, own0, t0 = busy_jiffies(), own_jiffies(), time.perf_counter()
    t_sim0 = solver.time
    for _ in range(steps):
        solver.advance(solver.time_step())
    wall = time.perf_counter() - t0
    other = max(busy_jiffies() - busy0 - (own_jiffies() - own0), 0) / HZ / wall
    n = solver.particles.n
    split = {k: v / wall for k, v in solver.timings.items()}
    case = prepared.case
    g = case.physics.g
    h_water = case.water.column_height or case.water.depth
    dt_dsph = 0.2 * 1.2 * np.sqrt(2.0) * case.particles.dx / (20.0 * np.sqrt(g * h_water))
    return {"n": n, "dx": case.particles.dx, "steps": steps, "wall": wall, "t0": t_sim0,
            "rate": n * steps / wall, "other_load": other, "split": split,
            "sim_per_wall": (solver.time - t_sim0) / wall,
            "builds": (verlet.builds - builds0) / steps if verlet is not None else 1.0,
            "dt_mean": (solver.time - t_sim0) / steps, "dt_dsph": dt_dsph}


def report(label: str, runs: list[dict], dam_break: bool) -> None:
    for r in runs:
        flag = "DISCARD" if r["other_load"] > 0.1 else "ok"
        s = r["split"]
        print(f"{label} N={r['n']:7d} dx={r['dx']:.5f} m t={r['t0']:.3f} s  {r['rate']:.3e} particle-steps/s  "
              f"{r['sim_per_wall']:.3e} sim s/wall s  builds/step {r['builds']:.3f}  "
              f"neighbours {s['neighbours']:.0%} forces {s['forces']:.0%} integration {s['integration']:.0%}"
              f"  other load {r['other_load']:.2f} cores  [{flag}]")
    good = [r for r in runs if r["other_load"] <= 0.1]
    basis = good or runs
    med = float(np.median([r["rate"] for r in basis]))
    med_sim = float(np.median([r["sim_per_wall"] for r in basis]))
    print(f"{label} N={runs[0]['n']}: median {med:.3e} particle-steps/s, {med_sim:.3e} simulated s per wall s "
          f"({len(good)}/{len(runs)} clean{'' if good else '; all flagged DISCARD, median of all'})")
    if dam_break:
        r0 = runs[0]
        dsph = DSPH_RATE / r0["n"] * r0["dt_dsph"]
        print(f"{label} N={r0['n']}: mean dt {r0['dt_mean']:.3e} s (DualSPHysics defaults at this dp: "
              f"{r0['dt_dsph']:.3e} s); simulated s per wall s {med_sim:.3e} vs DualSPHysics at "
              f"{DSPH_RATE:.2e} particle-steps/s {dsph:.3e} (estimate): ratio {med_sim / dsph:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=2, help="numba threads (count)")
    parser.add_argument("--steps", type=int, default=200, help="timed steps per repeat (count)")
    parser.add_argument("--sizes", type=int, nargs="*", default=[20000, 80000],
                        help="target particle counts of the dam break (none: skip it)")
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per case (count); the median is reported")
    parser.add_argument("--t-start", type=float, default=0.2, help="dam break: simulated time of the timed stretch (s)")
    parser.add_argument("--deck", type=Path, help="finished `wavechain run` folder: time its deck flume too")
    parser.add_argument("--deck-t-start", type=float,
                        help="deck flume: simulated time of the timed stretch (s; default the focus time)")
    args = parser.parse_args()
    numba.set_num_threads(args.threads)
    print(f"threads {numba.get_num_threads()}")
    for n in args.sizes:
        prepared = prepared_dam_break(n, args.t_start)
        report("dam break", [measure(prepared, args.steps) for _ in range(args.repeats)], dam_break=True)
    if args.deck is not None:
        prepared = prepared_deck_flume(args.deck, args.deck_t_start)
        report("deck flume", [measure(prepared, args.steps) for _ in range(args.repeats)], dam_break=False)
    print("threading layer:", numba.threading_layer())


if __name__ == "__main__":
    main()
