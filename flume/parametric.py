"""Parametric (empirical) wind-wave hindcast: Hs and Tp from wind speed, fetch, duration and depth.

A quick estimate for a site where running ``hindcast`` is not warranted, with two methods:

``method="spm"`` (default) -- Shore Protection Manual (USACE 1984, 4th ed., vol. I, ch. 3,
sec. V), the JONSWAP-based forms written with the adjusted wind speed ("wind-stress factor")

    U_A = 0.71 U^1.23                                       (SPM 1984, eq. 3-28a; U, U_A in m/s)

where U is the 10-m wind speed (m/s) already corrected for level, duration and stability.
With X = g F / U_A^2 and D = g d / U_A^2:

* deep water, fetch-limited (eqs. 3-33, 3-34, 3-35):
  g Hm0 / U_A^2 = 1.6e-3 X^(1/2),  g Tp / U_A = 2.857e-1 X^(1/3),
  and the fetch-limited state needs a duration g t / U_A = 6.88e1 X^(2/3);
* fully developed (eqs. 3-36, 3-37): g Hm0 / U_A^2 = 2.433e-1, g Tp / U_A = 8.134
  (reached at X ~ 2.3e4);
* duration-limited: a duration shorter than eq. 3-35's is turned into the equivalent fetch
  X = (g t / U_A / 6.88e1)^(3/2) (SPM 1984, sec. V-2);
* finite depth (eqs. 3-39, 3-40, 3-41):
  g Hm0 / U_A^2 = 0.283 tanh(0.530 D^(3/4)) tanh[0.00565 X^(1/2) / tanh(0.530 D^(3/4))],
  g Tp / U_A   = 7.54 tanh(0.833 D^(3/8)) tanh[0.0379 X^(1/3) / tanh(0.833 D^(3/8))],
  g t / U_A = 5.37e2 (g Tp / U_A)^(7/3) (the duration the fetch-limited state needs).
  Their small-X limit is the deep-water law (0.283 x 0.00565 = 1.6e-3, 7.54 x 0.0379 =
  0.286) but their large-X, deep limit (0.283, 7.54) is not the deep fully developed state
  (0.2433, 8.134): we take the smaller of the finite-depth and deep-water values, so
  finite depth can only lower Hm0 and Tp.

``method="cem"`` -- Coastal Engineering Manual (USACE 2002, EM 1110-2-1100, Part II-2,
sec. II-2-2.b), scaled by the friction velocity:

    u*^2 = C_D U10^2,  C_D = 0.001 (1.1 + 0.035 U10)       (CEM eq. II-2-36)
    g Hm0 / u*^2 = 4.13e-2 (g X / u*^2)^(1/2),  g Tp / u* = 0.651 (g X / u*^2)^(1/3)   (II-2-36)
    fully developed: g Hm0 / u*^2 = 2.115e2,  g Tp / u* = 2.398e2                    (II-2-37)
    duration -> equivalent fetch: g X / u*^2 = 5.23e-3 (g t / u*)^(3/2)               (II-2-38)
    finite depth: Tp <= 9.78 (d / g)^(1/2)                                            (II-2-39)

(U10 the 10-m wind, m/s, averaged over the duration.) The eq. II-2-37/38 constants were
checked against the CEM page itself (Change 1, 31 July 2003). The period coefficient 0.651
of eq. II-2-36 was not (that page could not be read) and stays *uncertain*; the evidence
found (review of Dec 2026): 0.651 is what independent implementations citing CEM II-2 use
(the CRAN package ``waver``, ``wave_energy``, citing Resio, Bratos & Thompson 2003;
ScientiMate's ``parametricwavedeep``; a Chinese design-calculation script quoting
"Eq. (II-2-36)"), and one other project reports the u* chain giving a Tp about 20 % below
CEM eq. II-2-35's; one implementation uses 0.751 instead. Two checks do not settle it:
rewriting JONSWAP's g Tp/U10 = 0.286 X^(1/3) in u* gives 0.286 C_D^(-1/6) = 0.82-0.85
(U10 = 10-20 m/s), nearer 0.751, while the height coefficient 4.13e-2 is exactly JONSWAP's
1.6e-3 C_D^(-1/2); and the fully developed caps (II-2-37) are reached at g X/u*^2 = 2.6e7
(height) but 5.0e7 (period) with 0.651, 3.3e7 with 0.751. A 0.751 would raise the CEM
fetch-limited Tp by 15 %. The CEM's shallow-water
guidance (Jensen 1993) is that growth follows the deep-water laws up to a depth-limited
asymptote; it gives that asymptote explicitly only for the period (II-2-39), so with
``method="cem"`` depth limits Tp only: use ``method="spm"`` for depth-limited heights.

The governing condition reported is ``"fetch"``, ``"duration"``, ``"fully developed"`` (the
fully developed cap on Hm0 is reached) or ``"depth"`` (finite depth lowers Hm0 by more than
5 % below the same formula at infinite depth, or, for "cem", the period limit is active).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flume.waves import G
from wavebase.errors import ConfigError

__all__ = [
    "adjusted_wind_speed",
    "friction_velocity",
    "spm_deep",
    "spm_shallow",
    "cem_deep",
    "ParametricHindcast",
    "parametric_hindcast",
]

# SPM 1984, ch. 3 (dimensionless with U_A)
SPM_H_FETCH = 1.6e-3  # eq. 3-33
SPM_T_FETCH = 2.857e-1  # eq. 3-34
SPM_T_DURATION = 6.88e1  # eq. 3-35
SPM_H_FULL = 2.433e-1  # eq. 3-36
SPM_T_FULL = 8.134  # eq. 3-37
SPM_SHALLOW_DURATION = 5.37e2  # eq. 3-41
# CEM 2002 Part II-2 (dimensionless with u*)
CEM_H_FETCH = 4.13e-2  # eq. II-2-36
CEM_T_FETCH = 0.651  # eq. II-2-36 (uncertain: 0.751 in one implementation; see module notes)
CEM_H_FULL = 2.115e2  # eq. II-2-37
CEM_T_FULL = 2.398e2  # eq. II-2-37
CEM_DURATION = 5.23e-3  # eq. II-2-38
CEM_T_DEPTH = 9.78  # eq. II-2-39
DEPTH_GOVERNS = 0.95  # depth "governs" when it lowers Hm0 below 95 % of its infinite-depth value


def _positive(value, name: str, unit: str, allow_none: bool = False):
    if value is None:
        if allow_none:
            return None
        raise ConfigError(f"{name}: expected a positive value ({unit}), got None")
    arr = np.asarray(value, dtype=float)
    if np.any(~np.isfinite(arr)) or np.any(arr <= 0):
        raise ConfigError(f"{name}: expected positive, finite values ({unit}), got {value!r}")
    return arr


def adjusted_wind_speed(u10):
    """Adjusted wind speed (wind-stress factor) U_A = 0.71 U^1.23 (m/s), SPM 1984 eq. 3-28a.

    ``u10`` is the 10-m wind speed (m/s), corrected for level, duration and stability; the
    constants hold for speeds in m/s only. ``U_A = U`` at U = 4.3 m/s, and 1.25 U at 20 m/s.
    """
    u10 = _positive(u10, "u10", "m/s")
    out = 0.71 * u10**1.23
    return out if out.ndim else float(out)


def friction_velocity(u10):
    """Friction velocity u* = sqrt(C_D) U10 (m/s) with C_D = 0.001 (1.1 + 0.035 U10),
    CEM (USACE 2002) eq. II-2-36; e.g. u* = 0.381 m/s at U10 = 10 m/s."""
    u10 = _positive(u10, "u10", "m/s")
    out = np.sqrt(1e-3 * (1.1 + 0.035 * u10)) * u10
    return out if out.ndim else float(out)


def spm_deep(u_a, fetch, g: float = G):
    """Deep-water fetch-limited Hm0 and Tp of SPM 1984 (eqs. 3-33, 3-34, capped by the fully
    developed eqs. 3-36, 3-37), and the duration needed to reach them (eq. 3-35).

    Parameters
    ----------
    u_a : array_like
        Adjusted wind speed U_A (m/s), see :func:`adjusted_wind_speed`.
    fetch : array_like
        Fetch (m).

    Returns
    -------
    hm0 (m), tp (s), t_min (s) : numpy.ndarray
        ``t_min`` is the duration for the fetch-limited state, at most the fully developed
        g t / U_A = 7.15e4 of eq. 3-38.
    """
    u_a = _positive(u_a, "u_a", "m/s")
    fetch = _positive(fetch, "fetch", "m")
    x = g * fetch / u_a**2
    h = np.minimum(SPM_H_FETCH * np.sqrt(x), SPM_H_FULL)
    t = np.minimum(SPM_T_FETCH * np.cbrt(x), SPM_T_FULL)
    t_min = np.minimum(SPM_T_DURATION * x ** (2.0 / 3.0), 7.15e4)
    return h * u_a**2 / g, t * u_a / g, t_min * u_a / g


def spm_shallow(u_a, fetch, depth, g: float = G):
    """Finite-depth Hm0 and Tp of SPM 1984 (eqs. 3-39, 3-40) and the duration they need
    (eq. 3-41), uncapped (see the module notes on the large-fetch limit).

    Parameters
    ----------
    u_a : array_like
        Adjusted wind speed U_A (m/s).
    fetch : array_like
        Fetch (m).
    depth : array_like
        Water depth (m), constant along the fetch; ``np.inf`` gives the formulas' deep limit.

    Returns
    -------
    hm0 (m), tp (s), t_min (s) : numpy.ndarray
    """
    u_a = _positive(u_a, "u_a", "m/s")
    fetch = _positive(fetch, "fetch", "m")
    depth = np.asarray(depth, dtype=float)
    if np.any(~(depth > 0)):
        raise ConfigError(f"depth: expected positive water depths (m), got {depth!r}")
    x = g * fetch / u_a**2
    d = g * depth / u_a**2
    th = np.tanh(0.530 * d**0.75)
    tt = np.tanh(0.833 * d**0.375)
    h = 0.283 * th * np.tanh(SPM_H_FETCH / 0.283 * np.sqrt(x) / th)
    t = 7.54 * tt * np.tanh(0.0379 * np.cbrt(x) / tt)
    t_min = SPM_SHALLOW_DURATION * t ** (7.0 / 3.0)
    return h * u_a**2 / g, t * u_a / g, t_min * u_a / g


def cem_deep(u_star, fetch, g: float = G):
    """Deep-water fetch-limited Hm0 and Tp of the CEM (eq. II-2-36, capped by the fully
    developed eq. II-2-37) and the duration needed to reach them (inverse of eq. II-2-38),
    both of them: up to the fetch where the later of the two caps, Tp's, is reached.

    Parameters
    ----------
    u_star : array_like
        Friction velocity u* (m/s), see :func:`friction_velocity`.
    fetch : array_like
        Fetch (m).

    Returns
    -------
    hm0 (m), tp (s), t_min (s) : numpy.ndarray
    """
    u_star = _positive(u_star, "u_star", "m/s")
    fetch = _positive(fetch, "fetch", "m")
    x = g * fetch / u_star**2
    h = np.minimum(CEM_H_FETCH * np.sqrt(x), CEM_H_FULL)
    t = np.minimum(CEM_T_FETCH * np.cbrt(x), CEM_T_FULL)
    # growth stops where both caps hold: Hm0's at X = 2.6e7, Tp's only at 5.0e7; timing it
    # by Hm0's alone made Tp jump down as a duration fell below it (more wind, lower Tp)
    x_full = max((CEM_H_FULL / CEM_H_FETCH) ** 2, (CEM_T_FULL / CEM_T_FETCH) ** 3)
    t_min = (np.minimum(x, x_full) / CEM_DURATION) ** (2.0 / 3.0)
    return h * u_star**2 / g, t * u_star / g, t_min * u_star / g


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class ParametricHindcast:
    """Result of :func:`parametric_hindcast` (arrays where the inputs were arrays).

    Attributes
    ----------
    hs : float or numpy.ndarray
        Significant wave height Hm0 (m).
    tp : float or numpy.ndarray
        Peak period (s).
    governing : str or numpy.ndarray of str
        "fetch", "duration", "fully developed" or "depth".
    method : str
        "spm" or "cem".
    wind_scale : float or numpy.ndarray
        The wind speed the method scales with: U_A (spm) or u* (cem), m/s.
    fetch_effective : float or numpy.ndarray
        The fetch used (m): the given fetch, or the shorter equivalent fetch of the duration.
    duration_min : float or numpy.ndarray
        Wind duration (s) needed for the fetch-limited state at the given fetch.
    """

    hs: object
    tp: object
    governing: object
    method: str
    wind_scale: object
    fetch_effective: object
    duration_min: object


def _scalar(a):
    a = np.asarray(a)
    return a.item() if a.ndim == 0 else a


def _spm_deep_chain(u_a, fetch, t_wind, g):
    """SPM deep-water procedure: duration check with eq. 3-35, equivalent fetch, growth laws."""
    _, _, t_min = spm_deep(u_a, fetch, g)
    limited = t_wind < t_min
    x_t = (g * np.where(limited, t_wind, 1.0) / u_a / SPM_T_DURATION) ** 1.5  # inverse of eq. 3-35
    fetch_eff = np.where(limited, x_t * u_a**2 / g, fetch)
    hs, tp, _ = spm_deep(u_a, fetch_eff, g)
    return hs, tp, fetch_eff, t_min, limited


def _spm_shallow_chain(u_a, fetch, t_wind, depth, g):
    """SPM finite-depth procedure: the duration needed from eq. 3-41; if the wind blew for less,
    Tp from eq. 3-41 and the fetch that gives that Tp from eq. 3-40, then eqs. 3-39, 3-40."""
    _, _, t_min = spm_shallow(u_a, fetch, depth, g)
    limited = t_wind < t_min
    tt = np.tanh(0.833 * (g * depth / u_a**2) ** 0.375)
    t_star = (g * np.where(limited, t_wind, 1.0) / u_a / SPM_SHALLOW_DURATION) ** (3.0 / 7.0)
    arg = np.clip(t_star / (7.54 * tt), 0.0, 1.0 - 1e-15)
    x_t = (np.arctanh(arg) * tt / 0.0379) ** 3
    fetch_eff = np.where(limited, np.minimum(x_t * u_a**2 / g, fetch), fetch)
    hs, tp, _ = spm_shallow(u_a, fetch_eff, depth, g)
    return hs, tp, fetch_eff, t_min, limited


def parametric_hindcast(u10, fetch, duration=None, depth=None, method: str = "spm", g: float = G):
    """Quick parametric estimate of Hs and Tp from wind speed, fetch, duration and depth.

    The equations and their sources are in the module docstring: SPM 1984 with the adjusted
    wind U_A = 0.71 U10^1.23 (default) or CEM 2002 with u* = sqrt(C_D) U10. The procedure
    (SPM 1984 sec. V-2; CEM II-2-2.b):

    1. the duration t_min needed for fetch-limited growth at ``fetch`` is computed; if
       ``duration`` is shorter, the growth is duration-limited and the equivalent fetch of
       the duration replaces the fetch;
    2. Hm0 and Tp follow from the deep-water growth laws at that fetch, capped at the fully
       developed values;
    3. with a ``depth``, "spm" runs steps 1-2 also with the finite-depth forms (eqs. 3-39 to
       3-41; the duration-limited Tp from eq. 3-41 and the fetch that gives it from eq. 3-40)
       and takes the smaller Hm0 and Tp of the two; "cem" limits Tp to 9.78 sqrt(d/g)
       (eq. II-2-39).

    Parameters
    ----------
    u10 : float or array_like
        Wind speed at 10 m (m/s), > 0; for "spm" already corrected for duration and
        stability (SPM 1984 sec. IV), for "cem" averaged over the duration.
    fetch : float or array_like
        Straight-line fetch (m), > 0.
    duration : float or array_like, optional
        Wind duration (s), > 0; None means unlimited (fetch-limited or fully developed).
    depth : float or array_like, optional
        Water depth along the fetch (m), > 0; None means deep water.
    method : {"spm", "cem"}
        Growth laws; "spm" by default.
    g : float
        Gravitational acceleration (m/s^2), default 9.81.

    Returns
    -------
    ParametricHindcast
        ``hs`` (m), ``tp`` (s), ``governing``, the wind scale, the effective fetch and the
        duration needed for fetch-limited growth.

    Raises
    ------
    wavebase.errors.ConfigError
        If ``u10``, ``fetch``, ``duration`` or ``depth`` is not positive and finite, or
        ``method`` is unknown.
    """
    if method not in ("spm", "cem"):
        raise ConfigError(f"method: expected 'spm' (SPM 1984, default) or 'cem' (CEM 2002), got {method!r}")
    u10 = _positive(u10, "u10", "m/s")
    fetch = _positive(fetch, "fetch", "m")
    duration = _positive(duration, "duration", "s", allow_none=True)
    depth = _positive(depth, "depth", "m", allow_none=True)
    shape = np.broadcast_shapes(
        u10.shape, fetch.shape, () if duration is None else duration.shape, () if depth is None else depth.shape
    )
    u10, fetch = np.broadcast_to(u10, shape), np.broadcast_to(fetch, shape)
    t_wind = np.full(shape, np.inf) if duration is None else np.broadcast_to(duration, shape)
    d = np.full(shape, np.inf) if depth is None else np.broadcast_to(depth, shape)

    if method == "spm":
        scale = 0.71 * u10**1.23
        hs, tp, fetch_eff, t_min, limited = _spm_deep_chain(scale, fetch, t_wind, g)
        full = hs >= SPM_H_FULL * scale**2 / g * (1 - 1e-12)
        depth_gov = np.zeros(shape, dtype=bool)
        if depth is not None:
            hs_s, tp_s, fetch_s, t_min_s, limited_s = _spm_shallow_chain(scale, fetch, t_wind, d, g)
            hs_inf, _, _ = spm_shallow(scale, fetch_s, np.inf, g)
            depth_gov = hs_s < DEPTH_GOVERNS * hs_inf
            shallow_wins = hs_s < hs
            hs = np.minimum(hs, hs_s)
            tp = np.minimum(tp, tp_s)
            fetch_eff = np.where(shallow_wins, fetch_s, fetch_eff)
            t_min = np.where(shallow_wins, t_min_s, t_min)
            limited = np.where(shallow_wins, limited_s, limited)
            full = full & ~shallow_wins
    else:
        scale = np.sqrt(1e-3 * (1.1 + 0.035 * u10)) * u10
        _, _, t_min = cem_deep(scale, fetch, g)
        limited = t_wind < t_min
        x_t = CEM_DURATION * (g * np.where(limited, t_wind, 1.0) / scale) ** 1.5
        fetch_eff = np.where(limited, x_t * scale**2 / g, fetch)
        hs, tp, _ = cem_deep(scale, fetch_eff, g)
        full = hs >= CEM_H_FULL * scale**2 / g * (1 - 1e-12)
        t_depth = CEM_T_DEPTH * np.sqrt(d / g)
        depth_gov = tp > t_depth
        tp = np.minimum(tp, t_depth)

    governing = np.select(
        [depth_gov, full, limited], ["depth", "fully developed", "duration"], default="fetch"
    )
    return ParametricHindcast(
        hs=_scalar(hs),
        tp=_scalar(tp),
        governing=_scalar(governing),
        method=method,
        wind_scale=_scalar(scale),
        fetch_effective=_scalar(fetch_eff),
        duration_min=_scalar(t_min),
    )
