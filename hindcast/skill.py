"""Skill of a model series against observations: linear and circular statistics, co-location.

With model values m_i and observations o_i, i = 1..n (pairs where both are finite):

* bias = mean(m - o)
* RMSE = sqrt(mean((m - o)^2))
* scatter index SI = RMSE / mean(o)  (the definition used by e.g. Komen et al. 1994 and
  WAVEWATCH III validation; some authors use the bias-corrected standard deviation of the
  error instead: that is not this one)
* Pearson r = cov(m, o) / (std(m) std(o))
* Willmott (1981) index of agreement, his eq. (3):
  d = 1 - sum((m - o)^2) / sum((|m - mean(o)| + |o - mean(o)|)^2), 0 <= d <= 1.

Directions (nautical degrees) use circular statistics: differences wrapped to [-180, 180)
so 359 vs 1 is an error of 2 degrees (bias = circular mean of the wrapped differences, RMSE
of the wrapped differences, SI = RMSE / 360 is not meaningful and is left NaN), circular
correlation of Fisher & Lee (1983) (Jammalamadaka & SenGupta 2001, eq. 8.2.2) and Willmott's
d with wrapped differences from the circular mean of the observations.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from wavebase.errors import WavechainError
from wavebase.files import write_text

TABLE_COLUMNS = ("site", "variable", "n", "bias", "rmse", "si", "r", "willmott")
CIRCULAR_VARIABLES = ("dir", "wdir")  # wave and wind directions, nautical degrees


def _pairs(model, obs):
    m, o = np.asarray(model, float), np.asarray(obs, float)
    if m.shape != o.shape:
        raise WavechainError(f"skill: model and observation series differ in shape {m.shape} vs {o.shape}")
    ok = np.isfinite(m) & np.isfinite(o)
    return m[ok], o[ok]


def wrap180(angle_deg):
    """Angles wrapped to [-180, 180) degrees."""
    return (np.asarray(angle_deg, float) + 180.0) % 360.0 - 180.0


def bias(model, obs) -> float:
    """Mean error mean(m - o)."""
    m, o = _pairs(model, obs)
    return float(np.mean(m - o)) if m.size else np.nan


def rmse(model, obs) -> float:
    """Root-mean-square error sqrt(mean((m - o)^2))."""
    m, o = _pairs(model, obs)
    return float(np.sqrt(np.mean((m - o) ** 2))) if m.size else np.nan


def scatter_index(model, obs) -> float:
    """Scatter index RMSE / mean(o) (dimensionless)."""
    m, o = _pairs(model, obs)
    return float(np.sqrt(np.mean((m - o) ** 2)) / np.mean(o)) if m.size else np.nan


def pearson_r(model, obs) -> float:
    """Pearson correlation coefficient; NaN with fewer than 2 pairs or zero variance."""
    m, o = _pairs(model, obs)
    if m.size < 2 or np.std(m) == 0 or np.std(o) == 0:
        return np.nan
    return float(np.corrcoef(m, o)[0, 1])


def willmott(model, obs) -> float:
    """Willmott (1981, eq. 3) index of agreement d in [0, 1]; 1 for a perfect model."""
    m, o = _pairs(model, obs)
    if not m.size:
        return np.nan
    obar = o.mean()
    denom = np.sum((np.abs(m - obar) + np.abs(o - obar)) ** 2)
    return float(1.0 - np.sum((m - o) ** 2) / denom) if denom > 0 else (1.0 if np.allclose(m, o) else 0.0)


def circular_mean(angle_deg) -> float:
    """Circular mean atan2(mean sin, mean cos) in [0, 360) degrees; NaN if undefined."""
    a = np.deg2rad(np.asarray(angle_deg, float))
    a = a[np.isfinite(a)]
    if not a.size:
        return np.nan
    s, c = np.sin(a).mean(), np.cos(a).mean()
    if np.hypot(s, c) < 1e-12:
        return np.nan
    mean = float(np.rad2deg(np.arctan2(s, c)) % 360.0)
    return 0.0 if mean >= 360.0 - 1e-9 else mean


def circular_correlation(model_deg, obs_deg) -> float:
    """Circular correlation (Fisher & Lee 1983; Jammalamadaka & SenGupta 2001, eq. 8.2.2):

    r = sum sin(a_i - abar) sin(b_i - bbar) / sqrt(sum sin^2(a_i - abar) sum sin^2(b_i - bbar)),

    with abar, bbar the circular means. Invariant to rotating either series."""
    m, o = _pairs(model_deg, obs_deg)
    if m.size < 2:
        return np.nan
    sm = np.sin(np.deg2rad(m - circular_mean(m)))
    so = np.sin(np.deg2rad(o - circular_mean(o)))
    denom = np.sqrt(np.sum(sm**2) * np.sum(so**2))
    return float(np.sum(sm * so) / denom) if denom > 0 else np.nan


def direction_stats(model_deg, obs_deg) -> dict:
    """bias, rmse, r, willmott for directions (degrees) with wrapped differences."""
    m, o = _pairs(model_deg, obs_deg)
    if not m.size:
        return {"n": 0, "bias": np.nan, "rmse": np.nan, "si": np.nan, "r": np.nan, "willmott": np.nan}
    diff = wrap180(m - o)
    mean_diff = circular_mean(diff)
    obar = circular_mean(o)
    dm, do = np.abs(wrap180(m - obar)), np.abs(wrap180(o - obar))
    denom = np.sum((dm + do) ** 2)
    d = 1.0 - np.sum(diff**2) / denom if denom > 0 else (1.0 if np.allclose(diff, 0) else 0.0)
    return {"n": int(m.size), "bias": float(wrap180(mean_diff)) if np.isfinite(mean_diff) else np.nan,
            "rmse": float(np.sqrt(np.mean(diff**2))), "si": np.nan,
            "r": circular_correlation(m, o), "willmott": float(d)}


def linear_stats(model, obs) -> dict:
    """n, bias, rmse, si, r, willmott of a scalar variable."""
    m, o = _pairs(model, obs)
    return {"n": int(m.size), "bias": bias(m, o), "rmse": rmse(m, o), "si": scatter_index(m, o),
            "r": pearson_r(m, o), "willmott": willmott(m, o)}


def colocate(model: pd.Series | pd.DataFrame, obs: pd.Series | pd.DataFrame, method="interp",
             tolerance="30min", spinup=None, start=None):
    """Model values at the observation times.

    Parameters
    ----------
    model, obs : pandas objects indexed by time (UTC).
    method : {"interp", "nearest"}
        ``"interp"``: model linearly interpolated in time to each observation time inside
        the model period (directions, :data:`CIRCULAR_VARIABLES`, through sin/cos). ``"nearest"``: the
        nearest model time within ``tolerance``.
    tolerance : str or Timedelta, for ``"nearest"``; also the largest gap ``"interp"``
        bridges (observations farther than this from any model time are dropped).
    spinup : str or Timedelta, optional; observations before ``start + spinup`` are
        dropped, where ``start`` defaults to the first model time.

    Returns
    -------
    (model_at_obs, obs) : two frames/series on the same index.
    """
    tol = pd.Timedelta(tolerance)
    mframe = model.to_frame() if isinstance(model, pd.Series) else model
    oframe = obs.to_frame() if isinstance(obs, pd.Series) else obs
    mframe, oframe = mframe.sort_index(), oframe.sort_index()
    if mframe.empty or oframe.empty:
        raise WavechainError("colocate: empty model or observation series")
    t0 = pd.Timestamp(start) if start is not None else mframe.index[0]
    if spinup is not None:
        t0 = t0 + pd.Timedelta(spinup)
    oframe = oframe[(oframe.index >= t0) & (oframe.index >= mframe.index[0]) & (oframe.index <= mframe.index[-1])]
    if oframe.empty:
        raise WavechainError(f"colocate: no observation between {t0} (after spin-up) and the model end "
                             f"{mframe.index[-1]}")
    mt = pd.DatetimeIndex(mframe.index).as_unit("ns").asi8.astype(float)
    ot = pd.DatetimeIndex(oframe.index).as_unit("ns").asi8.astype(float)
    pos = np.clip(np.searchsorted(mt, ot), 1, max(mt.size - 1, 1))
    gap = np.minimum(np.abs(ot - mt[pos - 1]), np.abs(mt[np.minimum(pos, mt.size - 1)] - ot))
    keep = gap <= tol.value
    oframe, ot = oframe[keep], ot[keep]
    out = {}
    for col in mframe.columns:
        values = mframe[col].to_numpy(float)
        if method == "nearest":
            idx = np.clip(np.searchsorted(mt, ot), 1, max(mt.size - 1, 1))
            idx = np.where(np.abs(mt[idx - 1] - ot) <= np.abs(mt[np.minimum(idx, mt.size - 1)] - ot), idx - 1, idx)
            out[col] = values[np.minimum(idx, mt.size - 1)]
        elif method == "interp":
            if col in CIRCULAR_VARIABLES:
                r = np.deg2rad(values)
                s, c = np.interp(ot, mt, np.sin(r)), np.interp(ot, mt, np.cos(r))
                out[col] = np.rad2deg(np.arctan2(s, c)) % 360.0
            else:
                out[col] = np.interp(ot, mt, values)
        else:
            raise WavechainError(f"colocate method: expected 'interp' or 'nearest', got {method!r}")
    mout = pd.DataFrame(out, index=oframe.index)
    if isinstance(model, pd.Series):
        return mout.iloc[:, 0].rename(model.name), oframe.iloc[:, 0]
    return mout, oframe


def centred_means(obs: pd.DataFrame, times, window) -> pd.DataFrame:
    """Buoy samples averaged over windows of length ``window`` centred on ``times``.

    For each time t the mean of the samples in [t - window/2, t + window/2) (directions,
    :data:`CIRCULAR_VARIABLES`, as the direction of the mean unit vector), NaN samples left out; a time
    with no sample in its window is dropped. This is the usual reduction of a buoy's
    10-30 min records to a model's hourly output before scoring: the model value is a
    spectral mean, and a raw sample carries the sampling variability of a 20-30 min record
    (about 5-10 % in Hs) that no model can follow.
    """
    w = pd.Timedelta(window)
    if not w > pd.Timedelta(0):
        raise WavechainError(f"centred means: expected a positive window, got {window}")
    times = pd.DatetimeIndex(times).sort_values()
    frame = obs.sort_index()
    ot = pd.DatetimeIndex(frame.index).as_unit("ns").asi8
    lo = np.searchsorted(ot, (times - w / 2).as_unit("ns").asi8, side="left")
    hi = np.searchsorted(ot, (times + w / 2).as_unit("ns").asi8, side="left")
    out = {}
    for col in frame.columns:
        values = frame[col].to_numpy(float)
        if col in CIRCULAR_VARIABLES:
            r = np.deg2rad(values)
            s_, c_ = _window_sums(np.sin(r), lo, hi), _window_sums(np.cos(r), lo, hi)
            mean = np.rad2deg(np.arctan2(s_[0], c_[0])) % 360.0
            count = s_[1]
        else:
            total, count = _window_sums(values, lo, hi)
            mean = total / np.maximum(count, 1)
        out[col] = np.where(count > 0, mean, np.nan)
    means = pd.DataFrame(out, index=times)
    return means.dropna(how="all")


def _window_sums(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sum and count of the finite ``values[lo[k]:hi[k]]`` for every window k."""
    finite = np.isfinite(values)
    csum = np.concatenate([[0.0], np.cumsum(np.where(finite, values, 0.0))])
    ccount = np.concatenate([[0], np.cumsum(finite)])
    return csum[hi] - csum[lo], ccount[hi] - ccount[lo]


def skill_table(pairs) -> pd.DataFrame:
    """Skill table: one row per (site, variable) with columns site, variable, n, bias, rmse,
    si, r, willmott.

    ``pairs`` is an iterable of ``(site, variable, model_values, obs_values)``; the
    directions (:data:`CIRCULAR_VARIABLES`: ``dir``, ``wdir``) are scored with circular statistics.
    """
    rows = []
    for site, variable, m, o in pairs:
        stats = direction_stats(m, o) if variable in CIRCULAR_VARIABLES else linear_stats(m, o)
        rows.append({"site": site, "variable": variable, **stats})
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def compare_records(model: pd.DataFrame, obs: pd.DataFrame, site: str,
                    variables=("hs", "tp", "tm02", "dir"), **colocate_kwargs) -> pd.DataFrame:
    """Co-locate a model frame and a buoy frame (see :func:`colocate`) and score each
    variable present in both."""
    common = [v for v in variables if v in model.columns and v in obs.columns]
    if not common:
        raise WavechainError(f"{site}: no variable in common between model ({', '.join(model.columns)}) "
                             f"and buoy ({', '.join(obs.columns)})")
    m, o = colocate(model[common], obs[common], **colocate_kwargs)
    return skill_table((site, v, m[v].to_numpy(), o[v].to_numpy()) for v in common)


def to_markdown(table: pd.DataFrame, digits: int = 3) -> str:
    """The skill table as a GitHub-flavoured Markdown table (no extra dependency)."""
    head = "| " + " | ".join(table.columns) + " |"
    rule = "|" + "|".join("---" if c in ("site", "variable") else "---:" for c in table.columns) + "|"
    lines = [head, rule]
    for _, row in table.iterrows():
        cells = []
        for col in table.columns:
            v = row[col]
            if isinstance(v, (float, np.floating)):
                cells.append("" if not np.isfinite(v) else f"{v:.{digits}f}")
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_skill(table: pd.DataFrame, folder, note: str = "") -> tuple[Path, Path]:
    """Write ``skill.csv`` and ``skill.md`` (the table, then ``note``) in ``folder``
    atomically; returns both paths."""
    folder = Path(folder)
    csv = write_text(table.to_csv(index=False, float_format="%.6g"), folder / "skill.csv")
    md = write_text(to_markdown(table) + (f"\n{note}\n" if note else ""), folder / "skill.md")
    return csv, md
