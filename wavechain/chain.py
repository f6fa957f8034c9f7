"""``wavechain run``: the whole chain, wind to deck load, as stages that talk through files.

Stages, in order, each writing into its own folder of the run directory ``DIR`` and reading
only the files of the stages before it (so any stage can be rerun alone):

=============  =================  ==========================================================
stage          folder             writes
=============  =================  ==========================================================
hindcast       ``01_hindcast``    fields.nc, points.nc, spectra.nc, case.toml (:mod:`hindcast.pipeline`)
compare        ``02_compare``     skill.csv, skill.md, figures, timeseries.csv, compare.toml
sea_state      ``03_sea_state``   sea_state.nc: efth(freq, dir) and S(f) at the site and time
                                  chosen (storm peak after spin-up by default), hs_map.nc
signal         ``04_signal``      signal.nc / signal.csv (the piston drive), design.toml (scale
                                  and design wave), irregular.nc (the sea state in the flume)
sph            ``05_sph``         case.toml (deck flume), probes.nc, snapshots/ (.vtu, .pvd)
report         ``report``         report.md, PNG figures and the data file behind each
=============  =================  ==========================================================

The chain file (:func:`load_chain`; schema in :mod:`wavechain.chain_file`) is written resolved
to ``DIR/chain.toml`` before the first stage and again, with the choices they made and their
reasons, after the signal and sph stages. Every stage is deterministic; the only random numbers
are the phases of the irregular realisation, drawn from ``[chain] seed``. The design crest is
:func:`flume.analysis.crest.design_crest`; the Froude scale and flume depth
:func:`flume.scaling.flume_scale`; the deck flume :func:`sph.deck_flume.deck_flume_case`.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
import time as _time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from flume.analysis.crest import crest_distribution, design_crest
from wavebase.config import dump_toml, load_toml
from wavebase.errors import ConfigError, WavechainError
from wavebase.files import write_netcdf, write_text
from wavechain.chain_file import (
    DEFAULT_CHAIN,
    FOLDERS,
    SIGNAL_KINDS,
    SIGNAL_WHY,
    STAGES,
    Chain,
    ChainInfo,
    DeckStage,
    HindcastStage,
    ScaleStage,
    SeaStateStage,
    SignalStage,
    SphStage,
    _plain,
    chain_from_mapping,
    dump_chain,
    load_chain,
)

__all__ = [
    "STAGES", "FOLDERS", "Chain", "load_chain", "chain_from_mapping", "dump_chain", "run_chain",
    "crest_distribution", "design_crest", "StageError",
    "ChainInfo", "HindcastStage", "SeaStateStage", "ScaleStage", "SignalStage", "DeckStage", "SphStage",
    "DEFAULT_CHAIN", "SIGNAL_KINDS", "SIGNAL_WHY",
]



class StageError(WavechainError):
    """An error inside one stage; the message starts ``stage <name>:``."""


# ------------------------------------------------------------------------ helpers
def _need(path: Path, stage: str) -> Path:
    if not path.is_file():
        earlier = STAGES[max(0, STAGES.index(stage) - 1)]
        raise ConfigError(f"{path}: not found; it is written by the stages before {stage} "
                          f"(run them, e.g. wavechain run --from {earlier})")
    return path


def _folder(run_dir: Path, stage: str) -> Path:
    out = Path(run_dir) / FOLDERS[stage]
    out.mkdir(parents=True, exist_ok=True)
    return out


def _hindcast_case(chain: Chain):
    from hindcast.case import load_hindcast_case

    h = chain.hindcast
    overrides = dict(h.set)
    if h.dx > 0:
        overrides["grid.dx"] = overrides["grid.dy"] = float(h.dx)
    if h.hours > 0:
        start = np.datetime64(load_hindcast_case(h.case, overrides).period.t0, "ns")
        overrides["period.end"] = str(start + np.timedelta64(int(round(h.hours * 3600e9)), "ns"))[:19]
    return load_hindcast_case(h.case, overrides)


def _buoy_path(chain: Chain, case) -> str:
    path = chain.hindcast.buoy or case.files.buoy
    if not path:
        raise ConfigError("[hindcast].buoy: no buoy file given and the case has no [files] buoy")
    return path


# ------------------------------------------------------------------------ stages
def stage_hindcast(chain: Chain, run_dir: Path, show_progress: bool = True, resume: bool = False) -> str:
    """Hindcast the storm into ``01_hindcast`` (:func:`hindcast.pipeline.run_case`); with
    ``resume``, from the hot start there if there is one."""
    from hindcast.pipeline import OUTPUT_NAMES, run_case

    case = _hindcast_case(chain)
    out = _folder(run_dir, "hindcast")
    resume = resume and (out / OUTPUT_NAMES["hotstart"]).is_file()
    result = run_case(case, out, resume=resume, show_progress=show_progress)
    with xr.open_dataset(out / "points.nc") as pts:
        hs = pts["hs"].max("time")
        peak = ", ".join(f"{s} {float(v):.2f} m" for s, v in zip(pts["site"].values, hs.values))
    return (f"{result.nsteps} steps of {case.period.timestep:g} s on a {case.grid.dx:g} m grid; "
            f"max Hs {peak}")


def stage_compare(chain: Chain, run_dir: Path, show_progress: bool = True) -> str:
    """Score the hindcast against the buoy into ``02_compare`` (:func:`hindcast.compare.compare_run`)."""
    from hindcast import buoys
    from hindcast.case import load_hindcast_case
    from hindcast.compare import compare_run, model_frame

    hc = Path(run_dir) / FOLDERS["hindcast"]
    case_path = _need(hc / "case.toml", "compare")
    case = load_hindcast_case(case_path)
    buoy = _buoy_path(chain, case)
    out = _folder(run_dir, "compare")
    result = compare_run(hc, buoy, site=chain.sea_state.site or None)
    for f in result.folder.iterdir():
        if f.is_file():
            shutil.copy2(f, out / f.name)
    with xr.open_dataset(hc / "points.nc") as pts:
        model = model_frame(pts.load(), result.site)
    record = buoys.read_buoy(buoy)
    table = model.add_prefix("model_").join(record.data.add_prefix("buoy_"), how="outer")
    text = table.to_csv(float_format="%.6g")
    write_text(f"# model ({hc / 'points.nc'}, site {result.site}) and buoy ({buoy}) series; "
               "hs m, tp s, tm02 s, dir deg (coming from)\n" + text, out / "timeseries.csv")
    write_text(dump_toml(_plain({"compare": {"site": result.site, "buoy": str(buoy), "buoy_site": record.site,
                                      "buoy_lon": float(record.lon), "buoy_lat": float(record.lat),
                                      "peak_time": str(result.peak_time)[:19],
                                      "spinup_s": float(case.period.spinup)}})), out / "compare.toml")
    hs = result.table[result.table["variable"] == "hs"] if "variable" in result.table else result.table
    summary = ""
    if len(hs):
        row = hs.iloc[0]
        summary = f"Hs bias {row['bias']:+.2f} m, RMSE {row['rmse']:.2f} m, r {row['r']:.2f}; "
    return f"{result.site} vs buoy {record.site}: {summary}peak at the site {str(result.peak_time)[:16]} UTC"


def stage_sea_state(chain: Chain, run_dir: Path, show_progress: bool = True) -> str:
    """Pick the sea state (site, time) and write efth and S(f) into ``03_sea_state``."""
    from flume.spectra import sea_state_parameters, spectrum_from_efth

    hc = Path(run_dir) / FOLDERS["hindcast"]
    cmp = load_toml(_need(Path(run_dir) / FOLDERS["compare"] / "compare.toml", "sea_state"))["compare"]
    site = chain.sea_state.site or cmp["site"]
    with xr.open_dataset(_need(hc / "points.nc", "sea_state")) as pts, \
            xr.open_dataset(_need(hc / "spectra.nc", "sea_state")) as spc, \
            xr.open_dataset(_need(hc / "fields.nc", "sea_state")) as fld:
        names = [str(s) for s in pts["site"].values]
        if site not in names:
            raise ConfigError(f"[sea_state].site {site!r}: the hindcast has output points {', '.join(names)}")
        p = pts.sel(site=site).load()
        if chain.sea_state.time:
            when = np.datetime64(chain.sea_state.time, "ns")
            t = p["time"].values
            if not t[0] <= when <= t[-1]:
                raise ConfigError(f"[sea_state].time {chain.sea_state.time}: outside the hindcast "
                                  f"{str(t[0])[:19]} .. {str(t[-1])[:19]}")
            how = f"time given in the chain file ({chain.sea_state.time})"
        else:
            when = np.datetime64(cmp["peak_time"], "ns")
            how = (f"storm peak: max Hs at {site} after the {cmp['spinup_s'] / 3600:g} h spin-up "
                   "(02_compare/compare.toml)")
        k = int(np.argmin(np.abs(p["time"].values - when)))
        when = p["time"].values[k]
        spn = [str(s) for s in spc["name"].values] if "name" in spc.coords else names
        efth = spc["efth"].isel(site=spn.index(site), time=k).load()
        hs_map = fld[["hs", "dir"]].isel(time=k).load()
        depth = float(p["depth"])
        lon, lat = float(p["node_lon"]), float(p["node_lat"])
    efth = efth.drop_vars([c for c in efth.coords if c not in ("freq", "dir")])
    S = spectrum_from_efth(efth)
    params = sea_state_parameters(S["freq"].values, S.values)
    hs = params["hs"]
    ds = xr.Dataset({"efth": efth, "S": S})
    ds["efth"].attrs.update(units="m2 s deg-1", long_name="directional variance density (dir: nautical "
                            "degrees coming from, true north, as 01_hindcast/spectra.nc)")
    ds.attrs = {"site": site, "time": str(when)[:19], "choice": how, "lon": lon, "lat": lat, "depth": depth,
                **params, "hs_points": float(p["hs"].values[k]),
                "source": f"{hc / 'spectra.nc'} (efth), {hc / 'points.nc'} (depth, node)",
                "note": "hs, tm01, tm02 from S(f) by the trapezoid rule, no tail; tp at the spectral peak bin"}
    out = _folder(run_dir, "sea_state")
    write_netcdf(ds, out / "sea_state.nc")
    hs_map.attrs = {"time": str(when)[:19], "site": site, "node_lon": lon, "node_lat": lat,
                    "buoy_lon": cmp["buoy_lon"], "buoy_lat": cmp["buoy_lat"], "source": str(hc / "fields.nc")}
    write_netcdf(hs_map, out / "hs_map.nc")
    return (f"{site} {str(when)[:16]} UTC: Hs {hs:.2f} m, Tp {ds.attrs['tp']:.2f} s, "
            f"Tm02 {ds.attrs['tm02']:.2f} s, depth {depth:.1f} m")


def _finest_dx(chain: Chain, design: dict) -> float:
    """The SPH spacing (m, model) of the stage's finest run: ``_sph_dx``, or at the converged
    quality the design crest of ``design.toml`` over ``[sph] converged_spacings``."""
    if chain.sph.quality == "converged":
        return float(design["design"]["crest_model"]) / chain.sph.converged_spacings
    return _sph_dx(chain)


def _sph_dx(chain: Chain) -> float:
    """The SPH particle spacing (m, model): ``[sph] dx`` or the flume case's ``[particles] dx``."""
    if chain.sph.dx > 0:
        return chain.sph.dx
    if not Path(chain.sph.case).is_file():
        raise ConfigError(f"[sph].case: flume case file {chain.sph.case} not found")
    return float(load_toml(chain.sph.case)["particles"]["dx"])


def stage_signal(chain: Chain, run_dir: Path, show_progress: bool = True) -> str:
    """Froude-scale the sea state, choose the design wave and write the piston signal into ``04_signal``."""
    from flume import io as fio
    from flume.scaling import flume_scale, to_model
    from flume.wavemaker import focus_time, focused, irregular, newwave

    with xr.open_dataset(_need(Path(run_dir) / FOLDERS["sea_state"] / "sea_state.nc", "signal")) as ds:
        ss = ds.load()
    a = ss.attrs
    site_depth = chain.scale.site_depth or float(a["depth"])
    sg = chain.signal
    design = design_crest(a["hs"], a["tm01"], a["tm02"], site_depth, sg.storm_duration, sg.crest,
                          sg.spreading, sg.statistic)
    sc = chain.scale
    scale = flume_scale(site_depth, design["crest"], a["tp"], _sph_dx(chain), lam=sc.lam, flume_depth=sc.flume_depth,
                        crest_spacings=sc.crest_spacings, depth_wavelengths=sc.depth_wavelengths,
                        f_min_factor=sg.f_min_factor)
    lam, h = scale["lam"], scale["flume_depth"]
    freq_m = to_model(ss["freq"].values, "frequency", lam)
    S_m = to_model(ss["S"].values, "spectral_density", lam)
    tp_m = to_model(a["tp"], "time", lam)
    crest_m = to_model(design["crest"], "length", lam)
    ramp = sg.ramp_time or 0.5 * tp_m
    x_f = sg.x_focus or max(2.0 * h, scale["wavelength_model"])
    f_lo, f_hi = sg.f_min_factor / tp_m, sg.f_max_factor / tp_m
    if f_hi > 0.25 / sg.dt:
        raise ConfigError(f"[signal].dt: {sg.dt} s is too coarse for f_max = {f_hi:.3g} Hz (dt <= 1/(4 f_max))")
    # ``group_realised_crest`` in design.toml records how close the linear crest comes
    t_f = focus_time(x_f, h, f_hi, ramp, tp_m)
    duration = t_f + sg.after_focus * tp_m + ramp
    out = _folder(run_dir, "signal")
    notes = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if sg.kind == "focused":
            group = focused(crest_m / sg.n_components, f_lo, f_hi, sg.n_components, h, x_f, t_f, duration,
                            sg.dt, ramp="cosine", ramp_time=ramp)
        else:
            group = newwave((freq_m, S_m), crest_m, h, x_f, t_f, duration, sg.dt, f_min=f_lo, f_max=f_hi,
                            n=sg.n_components, ramp="cosine", ramp_time=ramp)
        n_irr = sg.irregular_duration or 200.0 * tp_m
        sea = irregular((freq_m, S_m), h, n_irr, sg.dt, chain.chain.seed, f_min=float(freq_m[0]),
                        f_max=min(float(freq_m[-1]), 0.45 / sg.dt))
    notes += [f"{w.category.__name__}: {w.message}" for w in caught]
    drive = sea if sg.kind == "irregular" else group
    fio.write_signal_netcdf(drive, out / "signal.nc")
    fio.write_signal_csv(drive, out / "signal.csv")
    fio.write_signal_netcdf(sea, out / "irregular.nc")
    record = {
        "scale": {**scale,
                  "source": "Froude similarity (Hughes 1993, table 2.2): lengths 1/lam, times 1/sqrt(lam), "
                            "pressure 1/lam, force per width 1/lam^2"
                            + ("" if scale["depth_to_scale"] else "; the flume depth is not to scale (truncated)")},
        "sea_state": {"site": a["site"], "time": a["time"], "hs": a["hs"], "tp": a["tp"], "tm01": a["tm01"],
                      "tm02": a["tm02"], "hs_model": to_model(a["hs"], "length", lam), "tp_model": tp_m,
                      "source": str(Path(run_dir) / FOLDERS["sea_state"] / "sea_state.nc")},
        "design": {**design, "crest_model": crest_m, "storm_duration": sg.storm_duration},
        "signal": {"kind": sg.kind, "seed": chain.chain.seed, "x_focus": x_f, "t_focus": t_f,
                   "duration": float(drive["time"].values[-1]), "dt": sg.dt, "ramp_time": ramp,
                   "sph_t_end": min(float(drive["time"].values[-1]), t_f + sg.after_focus * tp_m),
                   "f_min": f_lo, "f_max": f_hi, "n_components": sg.n_components,
                   "stroke": float(drive.attrs["stroke"]) if "stroke" in drive.attrs
                   else float(drive["x"].max() - drive["x"].min()),
                   "max_velocity": float(np.abs(drive["u"]).max()),
                   "group_realised_crest": float(group.attrs["realised_crest"]),
                   "irregular_realised_hm0": float(sea.attrs["realised_hm0"]),
                   "irregular_target_hm0": float(sea.attrs["target_hm0"]),
                   "why": SIGNAL_WHY[sg.kind]},
        "warnings": {"messages": notes or ["none"]},
    }
    write_text("# Scale and design wave chosen by wavechain run (stage signal); lengths m, times s.\n"
               + dump_toml(_plain(record)), out / "design.toml")
    return (f"1:{lam:.4g}, flume depth {h:.3g} m ({'to scale' if scale['depth_to_scale'] else 'truncated'}, "
            f"k_p h {scale['kh_peak_model']:.2f}); design crest {design['crest']:.2f} m "
            f"({design['crest_over_hs']:.2f} Hs, {sg.crest} {sg.statistic}, N = {design['n_waves']:.0f}) "
            f"-> {crest_m * 1000:.1f} mm = {scale['crest_spacings']:.2f} dx; {sg.kind} signal {duration:.2f} s, stroke "
            f"{record['signal']['stroke'] * 1000:.1f} mm")


def _deck_flume(chain: Chain, design: dict, signal: Path, dx: float | None = None, thickness_dx: float | None = None):
    """The deck flume case (:mod:`sph.deck_flume`) for the scale and design wave of
    ``design.toml``: the template's numerics (spacing ``dx`` if given), the chain's deck at
    model scale, at least 4 ``thickness_dx`` thick (default: its own dx; a resolution study
    fixes it at the coarsest spacing so that every level has the same geometry)."""
    from flume.scaling import to_model
    from flume.waves import wavelength
    from sph.case import load_sph_case
    from sph.deck_flume import DeckFlume, deck_flume_case

    if not Path(chain.sph.case).is_file():
        raise ConfigError(f"[sph].case: flume case file {chain.sph.case} not found")
    template, _ = load_sph_case(chain.sph.case, dx=dx or chain.sph.dx or None)
    sc, sg, dk = design["scale"], design["signal"], chain.deck
    lam, h = float(sc["lam"]), float(sc["flume_depth"])
    thickness = to_model(dk.thickness, "length", lam)
    if thickness_dx is not None:
        thickness = max(thickness, 4.0 * thickness_dx)
    flume = DeckFlume(depth=h, crest=float(design["design"]["crest_model"]),
                      period=float(design["sea_state"]["tp_model"]), x_focus=float(sg["x_focus"]),
                      deck_length=to_model(dk.length, "length", lam), deck_thickness=thickness,
                      soffit=to_model(dk.soffit, "length", lam), paddle_speed=float(sg.get("max_velocity", 0.0)))
    case = deck_flume_case(template, flume, str(signal), t_end=chain.sph.t_end or float(sg["sph_t_end"]),
                           probe_rate=chain.sph.probe_rate, snapshot_interval=chain.sph.snapshot_interval)
    dx, deck = case.particles.dx, case.boxes[0]
    soffit = deck.z0 - h
    return dataclasses.replace(case, description=(
        f"wavechain run deck flume: 1:{lam:.4g}, depth {h:.3g} m "
        f"({'to scale' if sc.get('depth_to_scale', True) else 'truncated, not to scale'}), "
        f"deck {deck.length:.3g} m long at x = {deck.x0:.3g} m, soffit {soffit * 1000:.1f} mm = "
        f"{soffit / dx:.2f} dx above still water; design crest {flume.crest * 1000:.1f} mm = "
        f"{flume.crest / dx:.2f} dx; peak wavelength {float(wavelength(1.0 / flume.period, h)):.3g} m"))


def _run_flume(case, signal, out: Path, show_progress: bool, resume: bool = False):
    """Run the flume ``case`` into ``out`` (with ``resume``, from its checkpoint there if any)."""
    from sph.case import case_mapping
    from sph.io import CHECKPOINT
    from sph.simulation import SPHRun

    write_text("# Deck flume case written by wavechain run (stage sph); model scale, SI units.\n"
               + dump_toml(_plain(case_mapping(case))), out / "case.toml")
    sim = SPHRun(case, signal, out)
    if resume and (out / CHECKPOINT).is_file():
        sim.resume()
    t0 = _time.perf_counter()
    probes = sim.run(show_progress=show_progress)
    return sim, probes, _time.perf_counter() - t0


def stage_sph(chain: Chain, run_dir: Path, show_progress: bool = True, resume: bool = False) -> str:
    """Run the SPH deck flume driven by ``04_signal/signal.nc`` into ``05_sph`` (and, with
    ``[sph] convergence = 3`` or ``quality = "converged"``, at two coarser spacings into
    ``05_sph/convergence/dx_<dx>/``, with the GCI table ``05_sph/convergence.csv``; at the
    converged quality the finest spacing is the design crest over ``converged_spacings``).
    With ``resume`` every flume run continues from its checkpoint, if it has one (a finished
    one just reads back its records)."""
    sig_dir = Path(run_dir) / FOLDERS["signal"]
    design = load_toml(_need(sig_dir / "design.toml", "sph"))
    signal_path = _need(sig_dir / "signal.nc", "sph").resolve()
    out = _folder(run_dir, "sph")
    with xr.open_dataset(signal_path) as s:
        signal = s.load()
    study = ""
    (out / "convergence.csv").unlink(missing_ok=True)
    if chain.sph.study:
        from sph.convergence import convergence_table, spacings, write_convergence

        fine = _finest_dx(chain, design)
        dxs = spacings(fine, 3, chain.sph.ratio)
        runs = {}
        for dx in reversed(dxs[1:]):
            level = out / "convergence" / f"dx_{dx:.6g}"
            level.mkdir(parents=True, exist_ok=True)
            _, runs[dx], _ = _run_flume(_deck_flume(chain, design, signal_path, dx, dxs[-1]), signal, level,
                                        show_progress, resume)
        case = _deck_flume(chain, design, signal_path, fine, dxs[-1])
    else:
        case = _deck_flume(chain, design, signal_path)
    sim, probes, wall = _run_flume(case, signal, out, show_progress, resume)
    if chain.sph.study:
        t_from = max(float(design["signal"].get("t_focus", 0.0)) - float(design["sea_state"]["tp_model"]), 0.0)
        t_end = float(probes["time"].values[-1])
        window = (t_from, t_end) if t_from < t_end else None  # a run ending before the group: all of it
        average = chain.sph.peak_average * float(design["sea_state"]["tp_model"])
        table = convergence_table([probes, *(runs[dx] for dx in dxs[1:])], dxs, plateau=window, average=average)
        write_convergence(table, out)
        peaks = table[table["metric"] == "peak"]
        worst = peaks.loc[peaks["gci_percent"].idxmax()] if peaks["gci_percent"].notna().any() else None
        study = ("" if worst is None else f"; GCI of the peaks (of the {average * 1000:.3g} ms mean) up to "
                 f"{worst['gci_percent']:.0f} % ({worst['series']})")
    p = max((float(np.nanmax(probes[v].values)) for v in probes.data_vars
             if v.startswith("p_") and np.isfinite(probes[v].values).any()), default=float("nan"))
    fx, fz = (float(np.nanmax(probes[v].values)) for v in ("fx_deck", "fz_deck"))
    return (f"{sim.solver.particles.n} particles (dx {case.particles.dx:g} m), {sim.solver.step} steps to "
            f"t = {case.time.t_end:.2f} s in {wall:.0f} s; max p {p:.0f} Pa, max Fx {fx:.2f} N/m, "
            f"max Fz {fz:.2f} N/m (model, whole run){study}")


def stage_report(chain: Chain, run_dir: Path, show_progress: bool = True) -> str:
    from wavechain.report import write_report

    path = write_report(run_dir)
    return f"wrote {path}"


def _resolved(chain: Chain, run_dir: Path) -> dict:
    """The choices of the signal and sph stages, with their reasons, for ``DIR/chain.toml``."""
    out = dict(chain.resolved)
    design_path = Path(run_dir) / FOLDERS["signal"] / "design.toml"
    if design_path.is_file():
        d = load_toml(design_path)
        sc, sg = d["scale"], d["signal"]
        out["scale"] = {k: sc[k] for k in ("lam", "how", "flume_depth", "depth_to_scale", "depth_how",
                                           "model_site_depth", "kh_peak_site", "kh_peak_model", "kh_fmin_model",
                                           "wavelength_model", "crest_spacings", "dx") if k in sc}
        out["signal"] = {"x_focus": sg["x_focus"], "t_focus": sg["t_focus"], "sph_t_end": sg["sph_t_end"],
                         "why_x_focus": "[signal] x_focus or max(2 flume depths: evanescent paddle modes below "
                                        "exp(-2 pi); 1 peak wavelength)",
                         "why_t_end": "focus time + [signal] after_focus model peak periods: the impact and the "
                                      "crest crossing the deck; nothing after",
                         "source": str(design_path)}
    case_path = Path(run_dir) / FOLDERS["sph"] / "case.toml"
    if case_path.is_file():
        c = load_toml(case_path)
        out["flume"] = {"description": c.get("description", ""), "tank_length": c["tank"]["length"],
                        "tank_height": c["tank"]["height"], "damping_x_start": c["damping"]["x_start"],
                        "deck_x0": c["boxes"][0]["x0"], "deck_z0": c["boxes"][0]["z0"],
                        "c0": c.get("physics", {}).get("c0", 0.0),
                        "why_layout": "paddle -> focus at the deck front -> deck -> 1/4 peak wavelength -> "
                                      "damping zone of 1/2 peak wavelength (no longer flume than the focusing "
                                      "needs; the group reaches the zone only after the run's end)",
                        "why_c0": "sound_speed_factor x max(sqrt(g h), peak celerity, paddle speed): density "
                                  "change g h / c0^2 <= 1 %, Mach <= 0.1",
                        "source": str(case_path)}
    return out


STAGE_FUNCTIONS = {"hindcast": stage_hindcast, "compare": stage_compare, "sea_state": stage_sea_state,
                   "signal": stage_signal, "sph": stage_sph, "report": stage_report}


# ------------------------------------------------------------------------ estimates
#: Throughputs behind the chain's time estimates, on 2 threads (BENCHMARKS.md, 2026-12-17):
#: hindcast node*bin*step updates per second (2.2-2.3e7 measured) and SPH particle-steps per
#: second (1.3-1.6e6 measured on the shared VM); they scale with the thread count.
HINDCAST_RATE = 2.0e7
SPH_RATE = 1.4e6
#: The short stages (compare, sea state, signal, report): seconds each.
QUICK_STAGE_S = 5.0
#: The SPH stage before the sea state is known: the sample chain's deck flume at the
#: template's 0.025 m took about 3 minutes; the cost goes as dx^-3 (particles dx^-2, steps dx^-1).
SPH_PRIOR_S, SPH_PRIOR_DX = 180.0, 0.025


def _thread_factor() -> float:
    import numba

    return max(numba.get_num_threads(), 1) / 2.0


def estimate_stage(name: str, chain: Chain, run_dir: Path) -> float:
    """Expected wall time (s) of stage ``name``, from its own work measure: the hindcast's
    node*bin*step updates; the SPH flume's particle-steps, from the deck flume of
    ``04_signal`` once it exists (particles from tank and depth, steps from t_end and the
    acoustic step), else a prior scaled by dx^-3; a fixed few seconds for the other stages.
    An estimate only: the bars of the stages show their own rate and ETA."""
    try:
        if name == "hindcast":
            from hindcast.pipeline import grid_nodes

            case = _hindcast_case(chain)
            nodes = grid_nodes(case)["lon"].size
            updates = nodes * case.spectral.nfreq * case.spectral.ndir * case.period.nsteps
            return updates / (HINDCAST_RATE * _thread_factor())
        if name == "sph":
            if not chain.sph.study:
                return _sph_estimate(chain, run_dir)
            r = chain.sph.ratio
            return _sph_estimate(chain, run_dir) * (1.0 + r**-3 + r**-6)
    except (WavechainError, ValueError, OSError, KeyError):
        pass  # the stage itself will say what is wrong; the estimate falls back
    return SPH_PRIOR_S if name == "sph" else QUICK_STAGE_S


def _sph_estimate(chain: Chain, run_dir: Path) -> float:
    """Expected wall time (s) of the stage's finest flume run."""
    dx = _sph_dx(chain)
    sig_dir = Path(run_dir) / FOLDERS["signal"]
    if not (sig_dir / "design.toml").is_file() or not (sig_dir / "signal.nc").is_file():
        crest_factor = (chain.sph.converged_spacings / chain.scale.crest_spacings
                        if chain.sph.quality == "converged" else 1.0)
        return SPH_PRIOR_S * (SPH_PRIOR_DX * crest_factor / dx) ** 3 / _thread_factor()
    from sph.build import sound_speed

    design = load_toml(sig_dir / "design.toml")
    dx = _finest_dx(chain, design)
    case = _deck_flume(chain, design, (sig_dir / "signal.nc").resolve(), dx)
    with xr.open_dataset(sig_dir / "signal.nc") as signal:
        c0 = sound_speed(case, signal.load())
    fluid = case.tank.length * case.water.depth / dx**2
    walls = case.tank.layers * (case.tank.length + 2.0 * case.tank.height) / dx
    steps = case.time.t_end * (c0 * 1.1) / (case.time.cfl * case.particles.h_factor * dx)
    return (fluid + walls) * steps / (SPH_RATE * _thread_factor())


# the chain-file tables each stage reads (the seed of [chain] goes with the signal)
STAGE_TABLES = {"hindcast": ("hindcast",), "compare": (), "sea_state": ("sea_state",),
                "signal": ("scale", "signal", "seed"), "sph": ("deck", "sph"), "report": ()}


#: stages that continue from a hot start or checkpoint under ``wavechain run --resume``
RESUMABLE_STAGES = ("hindcast", "sph")
STAGES_DONE = "stages.toml"


def stages_done(run_dir) -> list[str]:
    """The stages finished in the run folder ``run_dir``, in order (``run_dir/stages.toml``)."""
    path = Path(run_dir) / STAGES_DONE
    if not path.is_file():
        return []
    names = load_toml(path).get("done", [])
    return [name for name in STAGES if name in names]


def _write_stages_done(run_dir: Path, names: list[str]) -> None:
    write_text("# Stages of wavechain run finished in this folder (wavechain run --resume starts after them).\n"
               + dump_toml({"done": list(names)}), Path(run_dir) / STAGES_DONE)


def _check_kept_stages(chain: Chain, run_dir: Path, first: str) -> None:
    """Refuse ``--from first`` if a stage before it was run with other settings than ``chain``'s:
    its files would no longer be what DIR/chain.toml says made them."""
    recorded = run_dir / "chain.toml"
    if not recorded.is_file():
        return
    try:
        old = load_chain(recorded)
    except (WavechainError, ValueError, OSError) as exc:
        raise ConfigError(f"--from {first}: cannot read the run's {recorded} ({exc})") from None
    for stage in STAGES[:STAGES.index(first)]:
        for table in STAGE_TABLES[stage]:
            now = chain.chain.seed if table == "seed" else getattr(chain, table)
            then = old.chain.seed if table == "seed" else getattr(old, table)
            if now != then:
                name = "[chain] seed" if table == "seed" else f"[{table}]"
                raise ConfigError(f"--from {first}: {name} differs from the one in {recorded}, which made the "
                                  f"kept stage {stage}; rerun --from {stage} (or restore {name})")


def _minutes(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.0f} min"


def run_chain(chain: Chain, run_dir, first: str = "hindcast", last: str = "report", show_progress: bool = True,
              echo=print, resume: bool = False) -> dict:
    """Run the stages ``first`` .. ``last`` of ``chain`` into ``run_dir``.

    Writes ``run_dir/chain.toml`` (the resolved chain). With ``first`` later than the first stage
    the stages before it are kept: their tables of ``chain`` must equal those recorded in
    ``run_dir/chain.toml`` (else ConfigError), and their resolved choices are carried over.
    ``run_dir/stages.toml`` lists the stages finished in the folder; with ``resume`` the run
    starts at the first of ``first`` .. ``last`` not finished there, and that stage continues
    from its hot start (hindcast) or checkpoint (sph) if it has one: after Ctrl-C, which
    writes them, nothing is lost. Returns ``{stage: (summary, seconds)}``.

    Raises
    ------
    StageError
        Any WavechainError, ValueError or missing file inside a stage, with the message
        ``stage <name>: ...``.
    """
    for name, value in (("--from", first), ("--until", last)):
        if value not in STAGES:
            raise ConfigError(f"{name}: expected one of {', '.join(STAGES)}, got {value!r}")
    i0, i1 = STAGES.index(first), STAGES.index(last)
    if i1 < i0:
        raise ConfigError(f"--until {last} comes before --from {first}")
    run_dir = Path(run_dir)
    if resume:
        finished = stages_done(run_dir)
        pending = [name for name in STAGES[i0:i1 + 1] if name not in finished]
        if not pending:
            if echo is not None:
                echo(f"wavechain run --resume: stages {first}..{last} are finished in {run_dir}; nothing to do")
            return {}
        first = pending[0]
        i0 = STAGES.index(first)
    if i0 > 0:
        _check_kept_stages(chain, run_dir, first)
        chain = dataclasses.replace(chain, resolved=_resolved(chain, run_dir))  # kept stages' choices
    run_dir.mkdir(parents=True, exist_ok=True)
    write_text(dump_chain(chain), run_dir / "chain.toml")
    finished = list(STAGES[:i0])  # kept (checked above); those from `first` on are redone
    _write_stages_done(run_dir, finished)
    from wavebase.progress import progress

    done = {}
    pending = list(STAGES[i0:i1 + 1])
    estimates = {name: estimate_stage(name, chain, run_dir) for name in pending} if show_progress else {}
    # a bar over estimated seconds: its rate calibrates the estimates on the stages done
    bar = progress(float(sum(estimates.values())), "chain", unit="est-s",
                   bar_format="{desc}{percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]"
                   ) if show_progress else None
    try:
        for name in pending:
            if bar is not None:
                if name == "sph":  # now that the sea state and the signal are known
                    estimates[name] = estimate_stage(name, chain, run_dir)
                    bar.total = bar.n + sum(estimates[n] for n in pending[pending.index(name):])
                left = sum(estimates[n] for n in pending[pending.index(name):])
                bar.set_description(f"chain: {name}")
                bar.set_postfix_str(f"this stage ~{_minutes(estimates[name])}, left ~{_minutes(left)} (est.)")
            t0 = _time.perf_counter()
            try:
                more = {"resume": True} if resume and name == first and name in RESUMABLE_STAGES else {}
                summary = STAGE_FUNCTIONS[name](chain, run_dir, show_progress, **more)
            except StageError:
                raise
            except (WavechainError, ValueError, OSError, KeyError) as exc:
                raise StageError(f"stage {name}: {exc}") from exc
            seconds = _time.perf_counter() - t0
            done[name] = (summary, seconds)
            finished.append(name)
            _write_stages_done(run_dir, finished)
            if name in ("signal", "sph"):
                chain = dataclasses.replace(chain, resolved=_resolved(chain, run_dir))
                write_text(dump_chain(chain), run_dir / "chain.toml")
            if echo is not None:
                line = f"stage {name} ({seconds:.1f} s): {summary}"
                if bar is not None and echo is print and not bar.disable:
                    bar.write(line, file=sys.stdout)  # above the bar, not through it
                else:
                    echo(line)
            if bar is not None:
                bar.update(estimates[name])
    finally:
        if bar is not None:
            bar.close()
    return done
