"""``wavechain compare RUN_DIR BUOY_FILE``: a hindcast run scored against a buoy record.

Reads the run's ``points.nc`` (and ``fields.nc``, ``spectra.nc`` for the figures) and a
buoy file in any layout of :func:`hindcast.buoys.read_buoy`; reduces the buoy to means over
windows centred on the model output times (the output interval by default,
``--buoy-window``; 0 keeps the raw samples) and co-locates them in time with
:func:`hindcast.skill.colocate` (model linearly interpolated to the buoy times, directions
through sin/cos), skipping the spin-up (default: ``[period] spinup`` of the run's resolved
``case.toml``), and scores Hs, Tp, Tm02 and the mean direction (bias, RMSE, scatter index,
Pearson r and Willmott's d; circular statistics for direction, :mod:`hindcast.skill`).
Writes in ``RUN_DIR/compare/<buoy>/`` (one folder per buoy, :func:`buoy_folder_name`):
``skill.csv`` (site, variable, n, bias, rmse, si, r, willmott), ``skill.md`` and the figures
``timeseries.png``, ``scatter_qq.png``,
``hs_map_peak.png`` (Hs over the grid at the peak at the buoy, buoy marked) and
``spectrum_polar.png`` (the 2-D spectrum at the buoy at that time, directions nautical
"coming from", true north up).

With ``--wind`` (:func:`compare_wind`) the run's forcing wind (its case's ``[files] wind``,
the 10 m wind, bilinear at the buoy's position) is scored against the buoy's anemometer,
reduced to 10 m by the neutral log profile with Charnock roughness or the 1/7 power law
(:mod:`hindcast.wind_profile`) from the anemometer height the file states (Copernicus
``DEPH``) or the one given: speed (bias, RMSE, SI, r) and direction (bias, circular RMSE),
in ``RUN_DIR/compare/<buoy>/wind/`` (``skill.csv``, ``skill.md``, ``timeseries.png``,
``scatter.png``).
"""

from __future__ import annotations

import dataclasses
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from hindcast import buoys, skill
from hindcast.pipeline import OUTPUT_NAMES, case_digest
from wavebase.config import load_toml
from wavebase.errors import WavechainError
from wavebase.files import atomic_path

log = logging.getLogger(__name__)

__all__ = ["CompareResult", "compare_run", "compare_wind", "model_frame", "model_wind"]

VARIABLES = ("hs", "tp", "tm02", "dir")
LABELS = {"hs": "Hs (m)", "tp": "Tp (s)", "tm02": "Tm02 (s)", "dir": "Dir (deg, from)"}


@dataclass
class CompareResult:
    folder: Path
    table: pd.DataFrame
    markdown: str
    site: str
    peak_time: np.datetime64
    figures: list = field(default_factory=list)


def _open(path: Path) -> xr.Dataset:
    if not path.is_file():
        raise WavechainError(f"{path}: not found; expected a run folder written by wavechain hindcast")
    return xr.load_dataset(path)


def model_frame(points: xr.Dataset, site: str) -> pd.DataFrame:
    """The parameters of one output site as a DataFrame indexed by time."""
    sel = points.sel(site=site)
    return pd.DataFrame({v: sel[v].values for v in VARIABLES}, index=pd.DatetimeIndex(sel["time"].values, name="time"))


def _choose_site(points, record, site):
    names = [str(s) for s in points["site"].values]
    if site is not None:
        if site not in names:
            raise WavechainError(f"--site {site}: the run has output points {', '.join(names)}")
        return site
    return record.site if record.site in names else names[0]


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path


#: Farthest a buoy may lie from the model node it is scored against, in grid cells (the larger
#: of the case's dx and dy; MAX_DISTANCE_DEFAULT m where the case gives none): beyond two
#: cells the node samples another part of the sea, and the score would not be the buoy's.
MAX_DISTANCE_CELLS = 2.0
MAX_DISTANCE_DEFAULT = 5000.0


def max_buoy_distance(case: dict) -> float:
    """The default largest buoy-node distance (m) for a run's resolved case (a dict)."""
    grid = case.get("grid", {})
    cell = max(float(grid.get("dx", 0.0) or 0.0), float(grid.get("dy", 0.0) or 0.0))
    return MAX_DISTANCE_CELLS * cell if cell > 0 else MAX_DISTANCE_DEFAULT


def buoy_folder_name(site: str, path) -> str:
    """The folder of one buoy's scores under ``RUN_DIR/compare/``: the buoy's site name (or its
    file's stem), letters, digits, ``-`` and ``_`` kept, so a second buoy never overwrites the
    first one's scores."""
    name = re.sub(r"[^A-Za-z0-9_-]+", "_", str(site or "").strip()).strip("_")
    return name or re.sub(r"[^A-Za-z0-9_-]+", "_", Path(path).stem) or "buoy"


def _check_same_case(results: xr.Dataset, case_path: Path) -> None:
    """Refuse results stamped with another case than the run folder's ``case.toml``."""
    stamp = results.attrs.get("case_sha1")
    if stamp is None:  # written before the stamp existed: nothing to check against
        return
    if case_digest(case_path.read_text()) != stamp:
        raise WavechainError(f"{case_path.parent}: the results there were made by another case than {case_path.name} "
                             "(a later run into the folder did not finish?); rerun the hindcast into it")


def _open_run(run_dir, buoy_path, spinup_s):
    """A run folder's resolved case (dict), start time, spin-up (s; the case's unless given)
    and points.nc (checked to be the case's own results), and the buoy record."""
    run_dir = Path(run_dir)
    case_path = run_dir / OUTPUT_NAMES["case"]
    case = load_toml(case_path)
    start = np.datetime64(case["period"]["start"], "ns")
    spinup = float(case["period"].get("spinup", 0.0)) if spinup_s is None else float(spinup_s)
    points = _open(run_dir / OUTPUT_NAMES["points"])
    _check_same_case(points, case_path)
    return run_dir, case, start, spinup, points, buoys.read_buoy(buoy_path)


def compare_run(run_dir, buoy_path, spinup_s: float | None = None, site: str | None = None,
                figures: bool = True, max_distance: float | None = None,
                buoy_window_s: float | None = None) -> CompareResult:
    """Score a run against a buoy; see the module docstring. ``max_distance`` (m): the
    farthest the buoy may lie from the model node (default :func:`max_buoy_distance`, two grid
    cells; ``inf`` to score any). ``buoy_window_s`` (s): the buoy samples are averaged over
    windows this long centred on the model output times (:func:`hindcast.skill.centred_means`;
    default the run's output interval; 0 scores the raw samples).

    Raises
    ------
    WavechainError
        Run files missing, a buoy file unreadable or all flagged, no observation after the
        spin-up within the run, an unknown site, a buoy farther than ``max_distance`` from the node.
    """
    run_dir, case, start, spinup, points, record = _open_run(run_dir, buoy_path, spinup_s)
    interval = float(case["period"].get("output_interval", 1800.0))
    site = _choose_site(points, record, site)
    sel = points.sel(site=site)
    if np.isfinite(record.lon) and np.isfinite(record.lat):
        from pyproj import Geod

        _, _, dist = Geod(ellps="WGS84").inv(record.lon, record.lat, float(sel["node_lon"]), float(sel["node_lat"]))
        log.info("%s: buoy %s at %.0f m from the model node (model depth %.1f m, buoy depth %s m)",
                 site, record.site, dist, float(sel["depth"]), record.depth)
        limit = max_buoy_distance(case) if max_distance is None else float(max_distance)
        if dist > limit:
            raise WavechainError(
                f"{buoy_path}: buoy {record.site} ({record.lon:.4f}E, {record.lat:.4f}N) lies {dist / 1e3:.1f} km from "
                f"the model node of site {site} ({float(sel['node_lon']):.4f}E, {float(sel['node_lat']):.4f}N), more "
                f"than {limit / 1e3:.1f} km ({MAX_DISTANCE_CELLS:g} grid cells): check the buoy file and the "
                "[[output.points]], or pass --max-distance (m) to score it anyway")
    model = model_frame(points, site)
    tolerance = pd.Timedelta(seconds=max(interval, 1800.0))
    window = interval if buoy_window_s is None else float(buoy_window_s)
    if not window >= 0.0:
        raise WavechainError(f"--buoy-window: expected a window >= 0 s, got {buoy_window_s}")
    if window > 0.0:
        record = dataclasses.replace(record, data=skill.centred_means(record.data, model.index,
                                                                      pd.Timedelta(seconds=window)))
        log.info("%s: buoy samples averaged over %g min windows centred on the model times", site, window / 60)
    table = skill.compare_records(model, record.data, site, VARIABLES, spinup=pd.Timedelta(seconds=spinup),
                                  start=start, tolerance=tolerance)
    table.attrs["buoy_window_s"] = window
    folder = run_dir / "compare" / buoy_folder_name(record.site, buoy_path)
    note = (f"Buoy samples averaged over {window / 60:g} min windows centred on the model output times."
            if window > 0 else "Raw buoy samples (no averaging), model interpolated to their times.")
    skill.write_skill(table, folder, note)
    markdown = skill.to_markdown(table) + f"\n{note}\n"
    t_skill = start + np.timedelta64(int(round(spinup * 1e9)), "ns")
    after = model.index >= pd.Timestamp(t_skill)
    hs_after = model["hs"].where(after)
    peak = np.datetime64(hs_after.idxmax() if hs_after.notna().any() else model["hs"].idxmax(), "ns")
    result = CompareResult(folder, table, markdown, site, peak)
    if figures:
        import matplotlib

        matplotlib.use("Agg", force=False)
        result.figures = [
            _timeseries(model, record, site, t_skill, folder / "timeseries.png"),
            _scatter_qq(model, record, site, spinup, start, tolerance, folder / "scatter_qq.png"),
            _hs_map(_open(run_dir / OUTPUT_NAMES["fields"]), peak, sel, record, folder / "hs_map_peak.png"),
            _polar(_open(run_dir / OUTPUT_NAMES["spectra"]), site, peak, folder / "spectrum_polar.png"),
        ]
    return result


def _timeseries(model, record, site, t_skill, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(VARIABLES), 1, figsize=(8, 9), sharex=True)
    for ax, v in zip(axes, VARIABLES):
        ax.axvspan(model.index[0], pd.Timestamp(t_skill), color="0.9", label="spin-up")
        ax.plot(model.index, model[v], "-", color="C0", label="model")
        if v in record.data:
            ax.plot(record.data.index, record.data[v], "o", ms=3, color="C3", label=f"buoy {record.site}")
        ax.set_ylabel(LABELS[v])
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[0].set_title(f"{site}: model vs buoy")
    fig.autofmt_xdate()
    return _save(fig, path)


def _scatter_qq(model, record, site, spinup, start, tolerance, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4.3))
    m, o = skill.colocate(model[["hs"]], record.data[["hs"]], spinup=pd.Timedelta(seconds=spinup),
                          start=start, tolerance=tolerance)
    mv, ov = m["hs"].to_numpy(), o["hs"].to_numpy()
    ok = np.isfinite(mv) & np.isfinite(ov)
    mv, ov = mv[ok], ov[ok]
    top = 1.05 * max(mv.max(initial=0.1), ov.max(initial=0.1))
    axes[0].plot(ov, mv, "o", ms=4)
    axes[0].set_title(f"{site} Hs scatter (n = {mv.size})")
    q = np.linspace(0, 100, 21)
    axes[1].plot(np.percentile(ov, q), np.percentile(mv, q), "s-", ms=4)
    axes[1].set_title("Hs quantile-quantile (5 % steps)")
    for ax in axes:
        ax.plot([0, top], [0, top], "k--", lw=0.8)
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_xlabel("buoy Hs (m)")
        ax.set_ylabel("model Hs (m)")
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def _hs_map(fields, peak, sel, record, path):
    import matplotlib.pyplot as plt

    hs = fields["hs"].sel(time=peak, method="nearest")
    fig, ax = plt.subplots(figsize=(7, 5.5))
    mesh = ax.pcolormesh(fields["lon"], fields["lat"], hs, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="Hs (m)")
    d = fields["dir"].sel(time=peak, method="nearest").values
    step = max(1, max(d.shape) // 15)
    rad = np.deg2rad(d[::step, ::step])
    ax.quiver(fields["lon"].values[::step, ::step], fields["lat"].values[::step, ::step],
              -np.sin(rad), -np.cos(rad), color="w", scale=25, width=0.003)
    ax.plot(float(sel["node_lon"]), float(sel["node_lat"]), "r*", ms=14, mec="k",
            label=f"model node {sel['site'].item()}")
    if np.isfinite(record.lon):
        ax.plot(record.lon, record.lat, "wo", mfc="none", ms=10, mew=1.5, label=f"buoy {record.site}")
    ax.legend(loc="lower left", fontsize=8)
    ax.set_xlabel("longitude (deg E)")
    ax.set_ylabel("latitude (deg N)")
    ax.set_title(f"Hs at the peak at the buoy, {str(peak)[:16]} UTC\n(arrows: mean direction of travel)", fontsize=10)
    ax.set_aspect(1.0 / np.cos(np.deg2rad(float(fields["lat"].mean()))))
    return _save(fig, path)


def polar_spectrum_figure(freq, dirs, efth, title: str):
    """A polar plot of a point spectrum ``efth[freq, dir]`` (m2 s deg-1) with ``dirs`` in
    nautical degrees (coming from, true north up, clockwise) and radius ``freq`` (Hz).
    Returns the matplotlib figure (the caller saves it)."""
    import matplotlib.pyplot as plt

    dirs = np.mod(np.asarray(dirs, float), 360.0)
    order = np.argsort(dirs)
    dirs, efth = dirs[order], np.asarray(efth)[:, order]
    theta = np.deg2rad(np.concatenate([dirs, dirs[:1] + 360.0]))
    efth = np.concatenate([efth, efth[:, :1]], axis=1)
    fig, ax = plt.subplots(figsize=(6, 6), subplot_kw={"projection": "polar"})
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    mesh = ax.pcolormesh(theta, freq, efth, shading="gouraud", cmap="magma_r")
    fig.colorbar(mesh, ax=ax, pad=0.1, label="E(f, dir) (m2 s deg-1)")
    ax.set_rmax(min(0.5, float(np.max(freq))))
    ax.set_title(title + "\ndirection coming from (true north up), radius f (Hz)", fontsize=9, pad=18)
    return fig


def _polar(spectra, site, peak, path):
    names = [str(n) for n in spectra["name"].values] if "name" in spectra.coords else []
    k = names.index(site) if site in names else 0
    sp = spectra.isel(site=k).sel(time=peak, method="nearest")
    # spectra.nc dir is true nautical (hindcast.output)
    ddir = 360.0 / sp["dir"].size
    hs = 4.0 * np.sqrt(np.trapezoid(sp["efth"].values.sum(axis=1) * ddir, sp["freq"].values))
    fig = polar_spectrum_figure(sp["freq"].values, sp["dir"].values, sp["efth"].values,
                                f"{site} {str(peak)[:16]} UTC, Hs = {hs:.2f} m")
    return _save(fig, path)


# ---------------------------------------------------------------------------------- wind
WIND_VARIABLES = ("wspd", "wdir")


def model_wind(case: dict, lon: float, lat: float) -> pd.DataFrame:
    """The forcing wind of a run at one point: ``wspd`` (10 m speed, m/s) and ``wdir``
    (nautical, coming from) at the wind file's times within the run period, from the run's
    resolved case (a dict) and its ``[files] wind`` (bilinear in space,
    :func:`hindcast.forcing.wind_on_grid`)."""
    from hindcast import forcing

    path = Path(case["files"]["wind"])
    if not path.is_file():
        raise WavechainError(f"{path}: the run's wind file ([files] wind of its case.toml) is not there")
    start, end = np.datetime64(case["period"]["start"], "ns"), np.datetime64(case["period"]["end"], "ns")
    grid_wind = forcing.wind_on_grid(forcing.open_era5_wind(path), np.array([[lon]]), np.array([[lat]]), start, end)
    u, v = grid_wind["u10"].values[:, 0, 0], grid_wind["v10"].values[:, 0, 0]
    frame = pd.DataFrame({"wspd": np.hypot(u, v), "wdir": np.rad2deg(np.arctan2(-u, -v)) % 360.0},
                         index=pd.DatetimeIndex(grid_wind["time"].values, name="time"))
    return frame[(frame.index >= pd.Timestamp(start)) & (frame.index <= pd.Timestamp(end))]


def compare_wind(run_dir, buoy_path, height: float | None = None, profile: str = "log",
                 spinup_s: float | None = None, site: str | None = None, figures: bool = True,
                 buoy_window_s: float | None = None) -> CompareResult:
    """Score the run's forcing wind against the buoy's anemometer (module docstring).

    ``height`` (m): the anemometer height above the sea, overriding the file's (needed where
    the file states none, as NDBC's); ``profile``: ``"log"`` or ``"power"``
    (:func:`hindcast.wind_profile.wind_at_10m`); the other arguments as :func:`compare_run`'s.

    Raises
    ------
    WavechainError
        No wind in the buoy file, no anemometer height, a height out of range, no wind record
        after the spin-up, or the run's wind file missing.
    """
    from hindcast.wind_profile import wind_at_10m

    run_dir, case, start, spinup, points, record = _open_run(run_dir, buoy_path, spinup_s)
    if "wspd" not in record.data or record.data["wspd"].notna().sum() == 0:
        raise WavechainError(f"{buoy_path}: no anemometer wind (WSPD / wspd) in the buoy file; --wind needs it")
    z = record.anemometer_height if height is None else float(height)
    if not np.isfinite(z):
        raise WavechainError(f"{buoy_path}: the file states no anemometer height; give it with "
                             "--anemometer-height M (m above the sea)")
    site = _choose_site(points, record, site)
    sel = points.sel(site=site)
    lon = record.lon if np.isfinite(record.lon) else float(sel["node_lon"])
    lat = record.lat if np.isfinite(record.lat) else float(sel["node_lat"])
    model = model_wind(case, lon, lat)
    obs = record.data[[c for c in WIND_VARIABLES if c in record.data]].copy()
    obs["wspd"] = wind_at_10m(obs["wspd"].to_numpy(float), z, profile)
    interval = (model.index[1] - model.index[0]).total_seconds() if len(model) > 1 else 3600.0
    window = interval if buoy_window_s is None else float(buoy_window_s)
    if not window >= 0.0:
        raise WavechainError(f"--buoy-window: expected a window >= 0 s, got {buoy_window_s}")
    if window > 0.0:
        obs = skill.centred_means(obs, model.index, pd.Timedelta(seconds=window))
    tolerance = pd.Timedelta(seconds=max(interval, 1800.0))
    table = skill.compare_records(model, obs, site, WIND_VARIABLES, spinup=pd.Timedelta(seconds=spinup),
                                  start=start, tolerance=tolerance)
    folder = run_dir / "compare" / buoy_folder_name(record.site, buoy_path) / "wind"
    method = ("neutral log profile, Charnock 0.011" if profile == "log" else "power law, exponent 1/7")
    source = "given" if height is not None else "from the file"
    note = (f"Model: the run's forcing wind at 10 m ({Path(case['files']['wind']).name}) at lon {lon:.4f}, "
            f"lat {lat:.4f}. Buoy: anemometer at {z:g} m ({source}), reduced to 10 m by the {method}"
            + (f", averaged over {window / 60:g} min windows centred on the model times." if window > 0
               else ", raw samples."))
    skill.write_skill(table, folder, note)
    markdown = skill.to_markdown(table) + f"\n{note}\n"
    peak = np.datetime64(model["wspd"].idxmax(), "ns")
    result = CompareResult(folder, table, markdown, site, peak)
    if figures:
        import matplotlib

        matplotlib.use("Agg", force=False)
        t_skill = start + np.timedelta64(int(round(spinup * 1e9)), "ns")
        result.figures = [_wind_timeseries(model, obs, site, t_skill, z, folder / "timeseries.png"),
                          _wind_scatter(model, obs, site, spinup, start, tolerance, folder / "scatter.png")]
    return result


def _wind_timeseries(model, obs, site, t_skill, height, path):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for ax, v, label in zip(axes, WIND_VARIABLES, ("U10 (m/s)", "Wind dir (deg, from)")):
        ax.plot(model.index, model[v], "-", color="tab:blue", label="model forcing (10 m)")
        ax.plot(obs.index, obs[v], ".", color="k", ms=4,
                label=f"buoy, {height:g} m reduced to 10 m" if v == "wspd" else "buoy")
        ax.axvline(t_skill, color="0.6", ls="--", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[0].set_title(f"{site}: forcing wind against the anemometer (dashed: end of spin-up)")
    fig.autofmt_xdate()
    fig.tight_layout()
    return _save(fig, path)


def _wind_scatter(model, obs, site, spinup, start, tolerance, path):
    import matplotlib.pyplot as plt

    m, o = skill.colocate(model[["wspd"]], obs[["wspd"]], spinup=pd.Timedelta(seconds=spinup),
                          start=start, tolerance=tolerance)
    fig, ax = plt.subplots(figsize=(4.8, 4.5))
    ax.plot(o["wspd"], m["wspd"], "o", ms=4, alpha=0.7)
    top = float(np.nanmax([o["wspd"].max(), m["wspd"].max(), 1.0])) * 1.05
    ax.plot([0, top], [0, top], "k-", lw=0.8)
    ax.set_xlim(0, top)
    ax.set_ylim(0, top)
    ax.set_xlabel("buoy U10 (m/s)")
    ax.set_ylabel("model forcing U10 (m/s)")
    ax.set_title(f"{site}: 10 m wind speed")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)
