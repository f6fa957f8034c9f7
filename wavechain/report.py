"""The report of a ``wavechain run``: ``DIR/report/report.md``, PNG figures, and the data file
behind each figure (netCDF or CSV), all read from the stage folders (never from memory).

Figures and their data (in ``DIR/report/``):

=========================  ==============================  =====================================
figure                     data                            from
=========================  ==============================  =====================================
hs_map_peak.png            hs_map_peak.nc                  03_sea_state/hs_map.nc
timeseries.png             timeseries.csv                  02_compare/timeseries.csv
spectrum_2d.png            spectrum_2d.nc                  03_sea_state/sea_state.nc
flume_spectrum.png         flume_spectrum.nc               04_signal/irregular.nc, sea_state.nc
paddle.png                 paddle.csv                      04_signal/signal.nc
sph_snapshot.png           sph_snapshot.csv                05_sph/snapshots/*.vtu
loads.png                  loads.csv                       05_sph/probes.nc
=========================  ==============================  =====================================

Loads are converted to the prototype by Froude similarity (:mod:`flume.scaling`): pressure
x lambda, force per unit width x lambda^2, time x sqrt(lambda) (same fluid density).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from flume.analysis.impact import moving_average
from flume.scaling import to_model, to_prototype
from wavebase.config import load_toml
from wavebase.errors import ConfigError
from wavebase.files import atomic_path, write_netcdf, write_text
from wavechain.chain_file import SphStage

__all__ = ["write_report", "peak_loads", "markdown_table"]

#: the Froude quantity (:data:`flume.scaling.EXPONENTS`) of each kind of probe series
_QUANTITY = {"p": "pressure", "fx": "force_per_width", "fz": "force_per_width"}


def _save(fig, path: Path) -> str:
    import matplotlib.pyplot as plt

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=100)
    plt.close(fig)
    return path.name


def _open(path: Path) -> xr.Dataset:
    if not path.is_file():
        raise ConfigError(f"{path}: not found; run the earlier stages first")
    with xr.open_dataset(path) as ds:
        return ds.load()


def peak_loads(probes: xr.Dataset, lam: float, t_from: float = 0.0, average: float = 0.0) -> pd.DataFrame:
    """Peaks of each pressure and force series after ``t_from`` (s, model), at model and
    prototype scale; with ``average`` (s, model) also the largest running mean over that window
    (``mean_max_model``, ``mean_max_prototype``), the peak a resolution study converges on
    (``[sph] peak_average``, docs/sph_loads.md).

    Rows: one per probe series ``p_*`` (Pa) and ``fx_*``, ``fz_*`` (N/m per metre width).
    Columns: ``series``, ``units``, ``wet_fraction`` (share of the samples after ``t_from`` at
    which the sensor was wet; a sensor dry throughout has NaN values, :mod:`sph.probes`),
    ``max_model`` and ``t_max_model`` (largest value: the impact
    pressure, the largest horizontal force, the largest uplift), ``min_model`` and
    ``t_min_model``, ``rest_model`` (median before ``t_from / 2``, with the flume still at
    rest: the level the series reads without waves, e.g. a probe within a kernel radius of
    the free surface), then ``max_prototype``, ``min_prototype``, ``rest_prototype`` (x lambda
    for pressure, x lambda^2 for force per width) and ``t_max_prototype`` (x sqrt(lambda)).
    """
    rows = []
    t = probes["time"].values
    after = t >= t_from
    rest = t < 0.5 * t_from
    for name in probes.data_vars:
        kind = name.split("_", 1)[0]
        if kind not in ("p", "fx", "fz"):
            continue
        v = np.where(after, probes[name].values, np.nan)
        wet = float(np.isfinite(v[after]).mean()) if after.any() else 0.0
        if not np.isfinite(v).any():  # a sensor dry the whole time: said so, not left out
            rows.append({"series": name, "units": "Pa" if kind == "p" else "N/m", "wet_fraction": 0.0,
                         **{k: float("nan") for k in ("max_model", "t_max_model", "min_model", "t_min_model",
                                                      "rest_model", "max_prototype", "min_prototype",
                                                      "rest_prototype", "t_max_prototype")},
                         **({"mean_max_model": float("nan"), "mean_max_prototype": float("nan")} if average > 0
                            else {})})
            continue
        i, j = int(np.nanargmax(v)), int(np.nanargmin(v))
        at_rest = probes[name].values[rest]
        r = float(np.nanmedian(at_rest)) if np.isfinite(at_rest).any() else float("nan")
        q = _QUANTITY[kind]
        rows.append({"series": name, "units": "Pa" if kind == "p" else "N/m", "wet_fraction": wet,
                     "max_model": float(v[i]), "t_max_model": float(t[i]),
                     "min_model": float(v[j]), "t_min_model": float(t[j]), "rest_model": r,
                     "max_prototype": to_prototype(v[i], q, lam), "min_prototype": to_prototype(v[j], q, lam),
                     "rest_prototype": to_prototype(r, q, lam), "t_max_prototype": to_prototype(t[i], "time", lam)})
        if average > 0:
            m = np.where(after, moving_average(t, probes[name].values, average), np.nan)
            top = float(np.nanmax(m)) if np.isfinite(m).any() else float("nan")
            rows[-1].update(mean_max_model=top, mean_max_prototype=to_prototype(top, q, lam))
    return pd.DataFrame(rows)


def markdown_table(df: pd.DataFrame, floatfmt: str = "{:.4g}") -> str:
    """A DataFrame as a Markdown pipe table (no index), floats with ``floatfmt``."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [floatfmt.format(v) if isinstance(v, (float, np.floating)) else str(v) for v in row.values]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ------------------------------------------------------------------------ figures
def _fig_hs_map(run: Path, out: Path) -> tuple[str, str]:
    import matplotlib.pyplot as plt

    src = run / "03_sea_state" / "hs_map.nc"
    ds = _open(src)
    write_netcdf(ds, out / "hs_map_peak.nc")
    fig, ax = plt.subplots(figsize=(7, 5.5))
    mesh = ax.pcolormesh(ds["lon"], ds["lat"], ds["hs"], shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="Hs (m)")
    ax.plot(ds.attrs["node_lon"], ds.attrs["node_lat"], "r*", ms=14, mec="k", label=f"model node {ds.attrs['site']}")
    if np.isfinite(ds.attrs.get("buoy_lon", np.nan)):
        ax.plot(ds.attrs["buoy_lon"], ds.attrs["buoy_lat"], "wo", mfc="none", ms=10, mew=1.5, label="buoy")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_xlabel("longitude (deg E)")
    ax.set_ylabel("latitude (deg N)")
    ax.set_title(f"Hs at the chosen time {ds.attrs['time'][:16]} UTC", fontsize=10)
    ax.set_aspect(1.0 / np.cos(np.deg2rad(float(ds["lat"].mean()))))
    return _save(fig, out / "hs_map_peak.png"), "hs_map_peak.nc"


def _fig_timeseries(run: Path, out: Path, when: str) -> tuple[str, str]:
    import matplotlib.pyplot as plt

    src = run / "02_compare" / "timeseries.csv"
    if not src.is_file():
        raise ConfigError(f"{src}: not found; run the compare stage first")
    shutil.copy2(src, out / "timeseries.csv")
    df = pd.read_csv(src, comment="#", index_col=0, parse_dates=True)
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for ax, v, label in ((axes[0], "hs", "Hs (m)"), (axes[1], "tp", "Tp (s)")):
        if f"model_{v}" in df:
            ax.plot(df.index, df[f"model_{v}"], "-", label="model")
        if f"buoy_{v}" in df:
            ax.plot(df.index, df[f"buoy_{v}"], "o", ms=3, color="C3", label="buoy")
        ax.axvline(pd.Timestamp(when), color="k", ls="--", lw=0.8, label="sea state taken")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("model vs buoy")
    fig.autofmt_xdate()
    return _save(fig, out / "timeseries.png"), "timeseries.csv"


def _fig_spectrum_2d(run: Path, out: Path) -> tuple[str, str]:
    from hindcast.compare import polar_spectrum_figure

    ds = _open(run / "03_sea_state" / "sea_state.nc")
    write_netcdf(ds, out / "spectrum_2d.nc")
    # spectra.nc (and so sea_state.nc) dir is true nautical (hindcast.output)
    fig = polar_spectrum_figure(ds["freq"].values, ds["dir"].values, ds["efth"].values,
                                f"{ds.attrs['site']} {ds.attrs['time'][:16]} UTC, Hs = {ds.attrs['hs']:.2f} m")
    return _save(fig, out / "spectrum_2d.png"), "spectrum_2d.nc"


def _fig_flume_spectrum(run: Path, out: Path, design: dict) -> tuple[str, str]:
    import matplotlib.pyplot as plt

    from flume.analysis.spectral import spectral_parameters
    from flume.wavemaker import propagate_linear

    lam = float(design["scale"]["lam"])
    h = float(design["scale"]["flume_depth"])
    ss = _open(run / "03_sea_state" / "sea_state.nc")
    sea = _open(run / "04_signal" / "irregular.nc")
    f_t = to_model(ss["freq"].values, "frequency", lam)
    s_t = to_model(ss["S"].values, "spectral_density", lam)
    eta = propagate_linear(sea, h, 0.0).values
    dt = float(sea["time"].values[1] - sea["time"].values[0])
    welch = spectral_parameters(eta, dt)
    ds = xr.Dataset(
        {"target_S": ("freq_target", s_t,
                      {"units": "m2 s", "long_name": "target S(f), hindcast spectrum Froude-scaled"}),
         "line_S": ("freq_line", sea["realised_spectrum"].values,
                    {"units": "m2 s", "long_name": "realised line spectrum A^2/(2 df)"}),
         "welch_S": ("freq_welch", welch.S,
                     {"units": "m2 s", "long_name": "Welch spectrum of the linear elevation at the paddle"})},
        coords={"freq_target": ("freq_target", f_t, {"units": "Hz"}),
                "freq_line": ("freq_line", sea["component_frequency"].values, {"units": "Hz"}),
                "freq_welch": ("freq_welch", welch.freq, {"units": "Hz"})},
        attrs={"target_hm0": float(sea.attrs["target_hm0"]), "realised_hm0": float(sea.attrs["realised_hm0"]),
               "welch_hm0": float(welch.hm0), "seed": int(sea.attrs["seed"]), "lam": lam, "flume_depth": h,
               "source": f"{run / '04_signal' / 'irregular.nc'}, {run / '03_sea_state' / 'sea_state.nc'}"})
    write_netcdf(ds, out / "flume_spectrum.nc")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(f_t, s_t, "k-", lw=2, label=f"target (Hm0 {sea.attrs['target_hm0'] * 1000:.1f} mm)")
    ax.plot(ds["freq_line"], ds["line_S"], "-", color="C0", lw=0.4, alpha=0.6, label="realised line spectrum")
    ax.plot(welch.freq, welch.S, "-", color="C3",
            label=f"Welch of linear eta at paddle (Hm0 {welch.hm0 * 1000:.1f} mm)")
    ax.set_xlim(0, min(4.0 / design["sea_state"]["tp_model"], float(f_t.max())))
    ax.set_xlabel("frequency (Hz, model)")
    ax.set_ylabel("S(f) (m2/Hz, model)")
    ax.set_title(f"flume sea state at 1:{lam:.1f}: target vs realised (seed {int(sea.attrs['seed'])})", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, out / "flume_spectrum.png"), "flume_spectrum.nc"


def _fig_paddle(run: Path, out: Path, design: dict) -> tuple[str, str]:
    import matplotlib.pyplot as plt

    from flume.wavemaker import propagate_linear

    sig = _open(run / "04_signal" / "signal.nc")
    h = float(design["scale"]["flume_depth"])
    x_f = float(design["signal"]["x_focus"])
    eta = propagate_linear(sig, h, x_f).values
    table = pd.DataFrame({"time": sig["time"].values, "x": sig["x"].values, "u": sig["u"].values,
                          "a": sig["a"].values, "eta_linear_at_focus": eta})
    write_text(f"# paddle signal from {run / '04_signal' / 'signal.nc'} (model): time s, x m, u m/s, a m/s2; "
               f"eta_linear_at_focus m (linear propagation to x = {x_f:.4g} m)\n"
               + table.to_csv(index=False, float_format="%.8g"), out / "paddle.csv")
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    axes[0].plot(table["time"], table["x"] * 1000)
    axes[0].set_ylabel("x (mm)")
    axes[1].plot(table["time"], table["u"] * 1000, color="C1")
    axes[1].set_ylabel("u (mm/s)")
    axes[2].plot(table["time"], eta * 1000, color="C2")
    axes[2].axhline(float(design["design"]["crest_model"]) * 1000, color="k", ls="--", lw=0.8, label="design crest")
    axes[2].set_ylabel(f"eta at x = {x_f:.2f} m (mm)")
    axes[2].legend(fontsize=8)
    axes[2].set_xlabel("time (s, model)")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(f"paddle motion ({design['signal']['kind']}) and its linear elevation at the deck front",
                      fontsize=10)
    return _save(fig, out / "paddle.png"), "paddle.csv"


def _fig_snapshot(run: Path, out: Path, t_impact: float, interval: float) -> tuple[str, str] | None:
    import matplotlib.pyplot as plt
    import meshio

    snaps = sorted((run / "05_sph" / "snapshots").glob("*.vtu"))
    if not snaps or not interval > 0:
        return None
    # sph.simulation writes snapshot k (file suffix _kkkkk) at exactly t = k * snapshot_interval
    times = [int(s.stem.rsplit("_", 1)[1]) * interval for s in snaps]
    k = int(np.argmin(np.abs(np.array(times) - t_impact)))
    m = meshio.read(snaps[k])
    x, z = m.points[:, 0], m.points[:, 2]
    p, kind = m.point_data["p"], m.point_data["kind"]
    write_text(f"# particles of {snaps[k]} at t = {times[k]:.4f} s (model): x m, z m, p Pa, kind (sph.particles)\n"
               + pd.DataFrame({"x": x, "z": z, "p": p, "kind": kind}).to_csv(index=False, float_format="%.6g"),
               out / "sph_snapshot.csv")
    fluid = kind == 0
    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.scatter(x[~fluid], z[~fluid], s=2, c="0.6")
    sc = ax.scatter(x[fluid], z[fluid], s=3, c=p[fluid], cmap="coolwarm")
    fig.colorbar(sc, ax=ax, label="p (Pa, model)")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"SPH flume at t = {times[k]:.3f} s (snapshot nearest the peak load at {t_impact:.3f} s)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "sph_snapshot.png"), "sph_snapshot.csv"


def _fig_loads(probes: xr.Dataset, peaks: pd.DataFrame, lam: float, out: Path, src: Path) -> tuple[str, str]:
    import matplotlib.pyplot as plt

    t = probes["time"].values
    cols = {"time_model": t, "time_prototype": to_prototype(t, "time", lam)}
    for name in probes.data_vars:
        kind = name.split("_", 1)[0]
        if kind in ("p", "fx", "fz"):
            cols[f"{name}_model"] = probes[name].values
            cols[f"{name}_prototype"] = to_prototype(probes[name].values, _QUANTITY[kind], lam)
    table = pd.DataFrame(cols)
    write_text(f"# from {src}: times s, p_* Pa, fx_*/fz_* N/m (per metre width); prototype = Froude "
               f"(p x {to_prototype(1.0, 'pressure', lam):.4g}, F x {to_prototype(1.0, 'force_per_width', lam):.4g}, "
               f"t x {to_prototype(1.0, 'time', lam):.4g})\n"
               + table.to_csv(index=False, float_format="%.6g"), out / "loads.csv")
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name in probes.data_vars:
        kind = name.split("_", 1)[0]
        ax = axes[0] if kind == "p" else axes[1] if kind in ("fx", "fz") else None
        if ax is None:
            continue
        ax.plot(t, probes[name].values, lw=0.8, label=name)
        row = peaks[peaks["series"] == name]
        if len(row):
            ax.plot(row["t_max_model"], row["max_model"], "kv", ms=6)
    axes[0].set_ylabel("p (Pa, model)")
    axes[1].set_ylabel("force per width (N/m, model)")
    axes[1].set_xlabel("time (s, model)")
    for ax, q in ((axes[0], "pressure"), (axes[1], "force_per_width")):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3)
        sec = ax.secondary_yaxis("right", functions=((lambda v, q=q: to_prototype(v, q, lam)),
                                                     (lambda v, q=q: to_model(v, q, lam))))
        sec.set_ylabel("prototype (Pa)" if q == "pressure" else "prototype (N/m)")
    axes[0].set_title("deck loads (triangles: peaks)", fontsize=10)
    fig.tight_layout()
    return _save(fig, out / "loads.png"), "loads.csv"


def _load_bands(run: Path, lam: float, dx: float) -> list[str]:
    """The report's lines on the loads' resolution uncertainty: each peak with its GCI band
    (``05_sph/convergence.csv``, :mod:`sph.convergence`), or a note that no study was run."""
    path = run / "05_sph" / "convergence.csv"
    if not path.is_file():
        return ["**Uncertainty.** No resolution study in this run, so the loads above carry no error band: "
                "`[sph] convergence = 3` (e.g. `wavechain run --set sph.convergence=3`) runs the flume at two "
                "coarser spacings too and gives each load with Roache's grid convergence index; "
                f"`[sph] quality = \"converged\"` does so with {SphStage.converged_spacings:g} particle spacings "
                "in the design crest at the finest.", ""]
    table = pd.read_csv(path, comment="#")
    rows = []
    for _, r in table[table["metric"] == "peak"].iterrows():
        q = _QUANTITY.get(str(r["series"]).split("_", 1)[0])
        if q is None:
            continue
        band = r["gci_percent"] / 100.0 * abs(r["fine"]) if np.isfinite(r["gci_percent"]) else float("nan")
        rows.append({"series": r["series"], "units": r["units"], "peak_model": r["fine"],
                     "peak_prototype": to_prototype(r["fine"], q, lam),
                     "band_prototype": f"+- {to_prototype(band, q, lam):.4g}" if np.isfinite(band) else "undefined",
                     "gci_percent": r["gci_percent"], "order": r["order"],
                     "flag": r["flag"] if isinstance(r["flag"], str) else ""})
    write_text(f"# peak loads with their resolution band, from {path} (prototype = Froude, lambda = {lam:.6g})\n"
               + pd.DataFrame(rows).to_csv(index=False, float_format="%.6g"), run / "report" / "load_bands.csv")
    peaks = table[table["metric"] == "peak"]
    average = float(peaks["average_s"].iloc[0]) if "average_s" in peaks and len(peaks) else 0.0
    of = (f"the largest {average * 1000:.3g} ms (model) running mean over the whole run, not the raw largest sample"
          if average > 0 else "the largest raw sample over the whole run")
    return [f"**Uncertainty** (source: `05_sph/convergence.csv`; table `report/load_bands.csv`). Each peak is the "
            f"value at the finest spacing, dx = {dx:g} m, with Roache's grid convergence index from the spacings "
            f"{table['dx_fine'].iloc[0]:g}, {table['dx_medium'].iloc[0]:g} and {table['dx_coarse'].iloc[0]:g} m "
            f"(same scale and geometry). A peak here is {of} (`[sph] peak_average`): the band is +- GCI x peak.", "",
            markdown_table(pd.DataFrame(rows)), ""]


# ------------------------------------------------------------------------ report
def write_report(run_dir) -> Path:
    """Write ``run_dir/report/`` from the stage folders; returns the path of ``report.md``.

    Raises
    ------
    ConfigError
        A stage file is missing (names it).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    run = Path(run_dir)
    out = run / "report"
    out.mkdir(parents=True, exist_ok=True)
    design_path = run / "04_signal" / "design.toml"
    if not design_path.is_file():
        raise ConfigError(f"{design_path}: not found; run the signal stage first")
    design = load_toml(design_path)
    chain = load_toml(run / "chain.toml") if (run / "chain.toml").is_file() else {}
    ss = _open(run / "03_sea_state" / "sea_state.nc").attrs
    lam = float(design["scale"]["lam"])
    md = [f"# wavechain run report: {chain.get('chain', {}).get('name', run.name)}", "",
          f"wavechain {chain.get('software', {}).get('wavechain', '?')}; every parameter of this run is in "
          "`chain.toml` (resolved chain file). Paths below are relative to the run folder.", ""]

    skill_path = run / "02_compare" / "skill.csv"
    md += ["## 1. Hindcast vs buoy", "", "Skill after the spin-up (source: `02_compare/skill.csv`):", ""]
    if skill_path.is_file():
        md += [markdown_table(pd.read_csv(skill_path)), ""]
    when = ss["time"]
    figs = [_fig_timeseries(run, out, when), _fig_hs_map(run, out)]
    md += [f"![buoy vs model]({figs[0][0]})  (data: `report/{figs[0][1]}`)", "",
           f"![Hs map]({figs[1][0]})  (data: `report/{figs[1][1]}`)", ""]

    f2 = _fig_spectrum_2d(run, out)
    md += ["## 2. Sea state taken to the flume", "",
           f"Chosen: {ss['choice']}. Source: `03_sea_state/sea_state.nc` (attributes; from "
           "01_hindcast/spectra.nc).", "",
           "| site | time (UTC) | Hs (m) | Tp (s) | Tm01 (s) | Tm02 (s) | depth (m) |", "|---|---|---|---|---|---|---|",
           f"| {ss['site']} | {when} | {ss['hs']:.3f} | {ss['tp']:.3f} | {ss['tm01']:.3f} | {ss['tm02']:.3f} | "
           f"{ss['depth']:.1f} |", "",
           f"![2-D spectrum]({f2[0]})  (data: `report/{f2[1]}`)", ""]

    d, sg, sc = design["design"], design["signal"], design["scale"]
    md += ["## 3. Scale and design wave", "",
           f"Source: `04_signal/design.toml`. Froude scale 1:{lam:.4g} ({sc['how']}); flume depth "
           f"{sc['flume_depth']:.4g} m: {sc.get('depth_how', '').rstrip('.')}. {sc['source']}.", "",
           *([f"**The flume depth is not to scale**: {sc['flume_depth']:.4g} m in the flume is "
              f"{to_prototype(sc['flume_depth'], 'length', lam):.1f} m at prototype scale, the site is "
              f"{sc['site_depth']:.1f} m deep. "
              f"The peak wave has k_p h = {sc['kh_peak_model']:.2f} in the flume (tanh = "
              f"{sc['tanh_kh_peak_model']:.4f}; {sc['kh_peak_site']:.2f} at the site), so its dispersion and "
              "kinematics are those of deep water as at the site; the longest group components "
              f"({to_prototype(design['signal']['f_min'], 'frequency', lam):.3g} Hz prototype, "
              f"{design['signal']['f_min']:.3g} Hz model) have k h = {sc['kh_fmin_model']:.2f} "
              "in the flume and feel the truncated bed slightly. Lengths, pressures (x lambda) and forces per "
              "width (x lambda^2) above the truncated bed are Froude-scaled as usual.", ""]
             if not sc.get("depth_to_scale", True) else []),
           f"Design crest: {d['statistic'].replace('_', ' ')} maximum of N = {d['n_waves']:.0f} waves "
           f"(storm {d['storm_duration'] / 3600:g} h / Tm02) with the {d['source']}: alpha = {d['alpha']:.4f}, "
           f"beta = {d['beta']:.4f} (S1 = {d['s1']:.4f}, Ur = {d['ursell']:.4f}), "
           f"crest = {d['crest']:.3f} m = {d['crest_over_hs']:.3f} Hs prototype, "
           f"{d['crest_model'] * 1000:.2f} mm model.", "",
           f"Signal: {sg['why']}. {sg['n_components']} components {sg['f_min']:.3f}-{sg['f_max']:.3f} Hz, "
           f"focus at x = {sg['x_focus']:.3f} m, t = {sg['t_focus']:.3f} s; linear crest realised "
           f"{sg['group_realised_crest'] * 1000:.2f} mm; stroke {sg['stroke'] * 1000:.2f} mm, max paddle speed "
           f"{sg['max_velocity'] * 1000:.1f} mm/s. Irregular realisation (seed {sg['seed']}): Hm0 "
           f"{sg['irregular_realised_hm0'] * 1000:.2f} mm vs target {sg['irregular_target_hm0'] * 1000:.2f} mm.", "",
           "Warnings from the signal generators: "
           + "; ".join(design.get("warnings", {}).get("messages", ["none"])), ""]
    f3, f4 = _fig_flume_spectrum(run, out, design), _fig_paddle(run, out, design)
    md += [f"![flume spectrum]({f3[0]})  (data: `report/{f3[1]}`)", "",
           f"![paddle]({f4[0]})  (data: `report/{f4[1]}`)", ""]

    probes_path = run / "05_sph" / "probes.nc"
    md += ["## 4. SPH deck flume and impact loads", ""]
    if probes_path.is_file():
        probes = _open(probes_path)
        sph_case = load_toml(run / "05_sph" / "case.toml")
        t_from = max(float(design["signal"].get("t_focus", 0.0)) - float(design["sea_state"]["tp_model"]), 0.0)
        if t_from >= float(probes["time"].values[-1]):
            md += [f"The run ends at t = {float(probes['time'].values[-1]):.3f} s, before the group arrives "
                   f"(focus at t = {float(design['signal']['t_focus']):.3f} s): peaks over the whole run.", ""]
            t_from = 0.0
        tp_model = float(design["sea_state"]["tp_model"])
        peak_average = float(chain.get("sph", {}).get("peak_average", SphStage.peak_average)) * tp_model
        peaks = peak_loads(probes, lam, t_from, peak_average)
        write_text(f"# peak loads from {probes_path}; model and prototype (Froude, lambda = {lam:.6g})\n"
                   + peaks.to_csv(index=False, float_format="%.6g"), out / "peaks.csv")
        if "fx_deck" in probes and "fz_deck" in probes:  # largest |F| after t_from: the impact
            t = probes["time"].values
            mag = np.where(t >= t_from, np.hypot(probes["fx_deck"].values, probes["fz_deck"].values), np.nan)
            t_imp = float(t[int(np.nanargmax(mag))]) if np.isfinite(mag).any() else float(t[-1])
        else:
            t_imp = float(probes["time"].values[-1])
        md += [f"Impact (largest |F| of the deck, from `05_sph/probes.nc`): t = {t_imp:.3f} s model, "
               f"{to_prototype(t_imp, 'time', lam):.2f} s prototype.", ""]
        md += [f"Case: `05_sph/case.toml` ({sph_case.get('description', '')}); particle spacing "
               f"{sph_case['particles']['dx']} m; run to t = {sph_case['time']['t_end']:.3f} s; "
               f"c0 = {float(probes.attrs.get('c0', float('nan'))):.2f} m/s.", "",
               f"Peaks from t = {t_from:.3f} s (model; one peak period before the focus); source: "
               "`05_sph/probes.nc`; table `report/peaks.csv`). Prototype: pressure x lambda, force per metre "
               f"width x lambda^2, time x sqrt(lambda) (lambda = {lam:.4g}). `max` is the largest raw sample, "
               + (f"`mean_max` the largest {peak_average * 1000:.3g} ms (model) running mean (`[sph] peak_average`): "
                  "a raw maximum carries the flume's acoustic noise, the mean is what a resolution study converges "
                  "on (docs/sph_loads.md)" if peak_average > 0 else "`[sph] peak_average` = 0: raw samples only")
               + ":", "", markdown_table(peaks), ""]
        snap = _fig_snapshot(run, out, t_imp, float(sph_case["time"].get("snapshot_interval", 0.0)))
        if snap is not None:
            md += [f"![snapshot]({snap[0]})  (data: `report/{snap[1]}`)", ""]
        fl = _fig_loads(probes, peaks, lam, out, probes_path)
        md += [f"![loads]({fl[0]})  (data: `report/{fl[1]}`)", ""]
        md += _load_bands(run, lam, float(sph_case["particles"]["dx"]))
        dx = float(sph_case["particles"]["dx"])
        n_crest = d['crest_model'] / dx
        n_soffit = (sph_case['boxes'][0]['z0'] - sc['flume_depth']) / dx
        coarse = n_crest < 6.0 or n_soffit < 2.0
        md += [f"**Resolution.** The design crest is {n_crest:.2f} particle spacings high and the deck "
               f"soffit {1000 * (sph_case['boxes'][0]['z0'] - sc['flume_depth']):.1f} mm "
               f"({n_soffit:.2f} spacings) above still water"
               + (" (the scale was chosen for this: `[scale] crest_spacings`)" if "crest_spacings x dx" in sc['how']
                  else "") + ". "
               + ("That is coarse (fewer than 6 spacings in the crest or 2 under the soffit): read the loads as an "
                  "order of magnitude and compare each peak with its `rest_model` level (the reading with no "
                  "waves). " if coarse else "")
               + "For converged loads at this scale, `[sph] quality = \"converged\"` runs three spacings with "
               f"`[sph] converged_spacings` ({SphStage.converged_spacings:g}) in the crest at the finest and gives "
               "each load its GCI band "
               "(about 11 times this run's cost; BENCHMARKS.md). Raising `[scale] crest_spacings` (e.g. "
               "`wavechain run --set scale.crest_spacings=6`) resolves the wave better in one run: the scale "
               "follows the resolution, and the run cost grows as crest_spacings^3 (refining `[sph] dx` alone, "
               "with lambda chosen from it, changes nothing).", ""]
    else:
        md += ["No SPH run in this folder (`05_sph/probes.nc` missing).", ""]
    path = write_text("\n".join(md) + "\n", out / "report.md")
    return path
