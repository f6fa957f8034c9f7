"""Resolution convergence of flume loads: three runs at particle spacings in a constant ratio,
the observed order of each result and Roache's grid convergence index (GCI).

For a result f computed at spacings dx1 < dx2 < dx3 with dx2 / dx1 = dx3 / dx2 = r
(Roache 1998, *Verification and Validation in Computational Science and Engineering*, ch. 5;
the procedure of Celik et al. 2008, J. Fluids Eng. 130, 078001, eqs. 1-5, for constant r):

    eps21 = f2 - f1,   eps32 = f3 - f2
    p     = |ln |eps32 / eps21|| / ln r                  observed order
    f_ext = (r^p f1 - f2) / (r^p - 1)                     Richardson extrapolation
    GCI   = Fs |(f1 - f2) / f1| / (r^p - 1),  Fs = 1.25   relative error band of f1

``eps32 / eps21 < 0`` is oscillatory convergence (Celik et al.: p from |.|, flagged), and a
``p`` below ``MIN_ORDER`` or above ``MAX_ORDER`` is outside any asymptotic range an SPH run
can claim; the GCI is then computed with p clipped to that range and flagged, so the band is
never made small by an implausibly high order. Check: for f = f_exact + C dx^2 sampled
exactly, p = 2 and f_ext = f_exact (tests/sph/test_sph_convergence.py).

Results per series (:func:`load_metrics`): ``peak`` (largest value of the record averaged over
``average`` s), ``plateau`` (mean over the plateau window) and ``impulse`` (time integral over
the whole record, dry samples as 0).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import xarray as xr

from flume.analysis.impact import moving_average, window_mean
from wavebase.config import positive
from wavebase.errors import ConfigError

__all__ = ["SAFETY_FACTOR", "MIN_ORDER", "MAX_ORDER", "grid_convergence", "load_metrics", "convergence_table",
           "spacings"]

SAFETY_FACTOR = 1.25  # Roache's Fs for a three-grid study (-)
MIN_ORDER = 0.5  # observed orders outside [MIN_ORDER, MAX_ORDER] are clipped and flagged (-)
MAX_ORDER = 4.0
LOAD_KINDS = ("p", "fx", "fz")


def spacings(dx: float, levels: int, ratio: float) -> list[float]:
    """Particle spacings (m), finest first: ``dx, dx r, dx r^2, ...`` for ``levels`` runs."""
    positive("dx", dx, "m")
    if not (isinstance(levels, int) and levels >= 3):
        raise ConfigError(f"--convergence: expected at least 3 resolutions, got {levels!r}")
    if not (math.isfinite(ratio) and 1.2 <= ratio <= 4.0):
        raise ConfigError(f"--refinement: expected a spacing ratio between 1.2 and 4, got {ratio!r}")
    return [dx * ratio**k for k in range(levels)]


def grid_convergence(f1: float, f2: float, f3: float, ratio: float) -> dict:
    """Observed order, extrapolated value and GCI of one result (module docstring); ``f1`` on the
    finest spacing. Returns ``order``, ``extrapolated``, ``gci`` (fraction of f1), ``flag``
    (``""``, ``"oscillatory"``, ``"order clipped"``, ``"converged"`` when f1 = f2 = f3, or
    ``"undefined"`` for a non-finite value or f1 = 0)."""
    values = (f1, f2, f3)
    if not all(math.isfinite(v) for v in values) or f1 == 0.0:
        return {"order": math.nan, "extrapolated": math.nan, "gci": math.nan, "flag": "undefined"}
    e21, e32 = f2 - f1, f3 - f2
    if e21 == 0.0 and e32 == 0.0:
        return {"order": math.nan, "extrapolated": f1, "gci": 0.0, "flag": "converged"}
    flags = []
    if e21 == 0.0 or e32 == 0.0:
        order = MAX_ORDER if e21 == 0.0 else MIN_ORDER
        flags.append("order clipped")
    else:
        if e32 / e21 < 0.0:
            flags.append("oscillatory")
        order = abs(math.log(abs(e32 / e21))) / math.log(ratio)
        if not MIN_ORDER <= order <= MAX_ORDER:
            flags.append("order clipped")
    used = min(max(order, MIN_ORDER), MAX_ORDER)
    rp = ratio**used
    return {"order": order, "extrapolated": (rp * f1 - f2) / (rp - 1.0),
            "gci": SAFETY_FACTOR * abs(e21 / f1) / (rp - 1.0), "flag": ", ".join(flags)}


def load_metrics(probes: xr.Dataset, plateau: tuple[float, float] | None = None, average: float = 0.0) -> dict:
    """``{(series, metric): value}`` for every pressure and force series of a run: peak (of the
    ``average``-s running mean; 0 = raw samples), plateau (mean over ``plateau`` = (t0, t1) s;
    default the second half of the run) and impulse (integral over the run, NaN as 0)."""
    t = probes["time"].values
    t0, t1 = plateau if plateau is not None else (0.5 * t[-1], t[-1])
    out = {}
    for name in probes.data_vars:
        if name.split("_", 1)[0] not in LOAD_KINDS:
            continue
        v = probes[name].values
        q = moving_average(t, v, average) if average > 0 else v
        out[(name, "peak")] = float(np.nanmax(q)) if np.isfinite(q).any() else math.nan
        out[(name, "plateau")] = window_mean(t, v, t0, t1)
        w = np.nan_to_num(v, nan=0.0)
        out[(name, "impulse")] = float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t)))
    return out


def convergence_table(runs: list[xr.Dataset], dxs: list[float], plateau=None, average: float = 0.0) -> pd.DataFrame:
    """One row per series and metric: the values on the three finest spacings, the observed
    order, the extrapolated value, the GCI (% of the finest value), the flag and, for the
    peaks, the running mean they are taken of (``average_s``, s; 0 = raw samples)."""
    if len(runs) != len(dxs) or len(runs) < 3:
        raise ConfigError("convergence: expected one probe set per spacing, at least three")
    ratio = dxs[1] / dxs[0]
    metrics = [load_metrics(r, plateau, average) for r in runs[:3]]
    rows = []
    for key in metrics[0]:
        f1, f2, f3 = (m.get(key, math.nan) for m in metrics)
        g = grid_convergence(f1, f2, f3, ratio)
        units = runs[0][key[0]].attrs.get("units", "")
        units = f"{units} s" if key[1] == "impulse" else units
        rows.append({"series": key[0], "metric": key[1], "units": units, "dx_fine": dxs[0], "dx_medium": dxs[1],
                     "dx_coarse": dxs[2], "fine": f1, "medium": f2, "coarse": f3, "order": g["order"],
                     "extrapolated": g["extrapolated"], "gci_percent": 100.0 * g["gci"], "flag": g["flag"],
                     "average_s": average if key[1] == "peak" else 0.0})
    return pd.DataFrame(rows)


def write_convergence(table: pd.DataFrame, folder) -> tuple:
    """``folder/convergence.csv`` (with a header line saying what the columns are) and
    ``folder/convergence.png`` (each series' metrics against dx, extrapolated value dashed)."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    from wavebase.files import atomic_path, write_text

    folder = Path(folder)
    csv = write_text("# resolution convergence (sph.convergence): fine/medium/coarse values at dx_fine/medium/coarse "
                     "(m); order = observed order; extrapolated = Richardson value; gci_percent = Roache's GCI of the "
                     "fine value (Fs = 1.25), in % of it\n" + table.to_csv(index=False, float_format="%.6g"),
                     folder / "convergence.csv")
    metrics = ["peak", "plateau", "impulse"]
    series = list(dict.fromkeys(table["series"]))
    fig, axes = plt.subplots(len(series), 3, figsize=(10, 2.2 * len(series) + 0.6), squeeze=False)
    for i, name in enumerate(series):
        for j, metric in enumerate(metrics):
            ax = axes[i, j]
            row = table[(table["series"] == name) & (table["metric"] == metric)].iloc[0]
            dxs = [row["dx_fine"], row["dx_medium"], row["dx_coarse"]]
            ax.plot(dxs, [row["fine"], row["medium"], row["coarse"]], "o-")
            if np.isfinite(row["extrapolated"]):
                ax.axhline(row["extrapolated"], color="k", ls="--", lw=0.8)
            ax.set_xlim(0, 1.1 * dxs[-1])
            ax.set_title(f"{name} {metric}: GCI {row['gci_percent']:.1f} %", fontsize=8)
            ax.set_ylabel(row["units"], fontsize=8)
            ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("dx (m)", fontsize=8)
    fig.tight_layout()
    png = folder / "convergence.png"
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png", dpi=90)
    plt.close(fig)
    return csv, png
