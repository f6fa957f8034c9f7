"""Growth curves of hindcast against SWAN 41.51 and Kahma & Calkoen (1992).

Runs :func:`hindcast.idealised.fetch_limited` with the set-up of every table in
``shared/reference/swan41.51`` (same spectral grid, dx, dt, duration, physics switches),
prints Hs and Tp against SWAN at each tabulated fetch with the issue-3 criterion (+-10 %,
every row: on SWAN's direction bins the full-circle tables agree at short fetch too; Tp
compared with SWAN's smoothed peak period TPS since ours is the parabola-refined peak;
where SWAN's row has not settled and ours swings, against the range of ours over the
last 48 h),
checks U10 = 10 m/s against Kahma & Calkoen (1992)
``g^2 m0 / U^4 = 5.2e-7 (g X / U^2)^0.9`` within +-25 % at 10-100 km, and draws the figures
``benchmarks/figures/hindcast_growth_*.png`` (ours, SWAN, Kahma & Calkoen against fetch).

Usage::

    NUMBA_NUM_THREADS=2 python benchmarks/hindcast_growth_curves.py            # all tables
    python benchmarks/hindcast_growth_curves.py --only a_U10_sector c_U20_d5_fric
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "swan41.51"
FIGURES = Path(__file__).resolve().parent / "figures"

#: table -> fetch_limited arguments (the SWAN set-up of each table, README of the folder)
CASES = {
    "a_U10_deep_96h": dict(u10=10.0, depth=5000.0, dx_km=0.5, dt=1800.0, max_hours=96.0, sector=None, friction=False),
    "a_U20_deep_96h": dict(u10=20.0, depth=5000.0, dx_km=0.5, dt=1800.0, max_hours=96.0, sector=None, friction=False),
    "a_U10_sector": dict(u10=10.0, depth=5000.0, dx_km=0.5, dt=1800.0, max_hours=96.0, sector=(-90, 90),
                         friction=False),
    "a_U20_sector": dict(u10=20.0, depth=5000.0, dx_km=0.5, dt=1800.0, max_hours=96.0, sector=(-90, 90),
                         friction=False),
    "b_U10_full": dict(u10=10.0, depth=5000.0, dx_km=5.0, dt=3600.0, max_hours=240.0, sector=None, friction=False),
    "b_U20_full": dict(u10=20.0, depth=5000.0, dx_km=5.0, dt=3600.0, max_hours=240.0, sector=None, friction=False),
    "c_U20_d20_fric": dict(u10=20.0, depth=20.0, dx_km=0.5, dt=1800.0, max_hours=72.0, sector=None, friction=True),
    "c_U20_d20_nofric": dict(u10=20.0, depth=20.0, dx_km=0.5, dt=1800.0, max_hours=72.0, sector=None, friction=False),
    "c_U20_d5_fric": dict(u10=20.0, depth=5.0, dx_km=0.5, dt=1800.0, max_hours=72.0, sector=None, friction=True),
    "c_U20_d5_nofric": dict(u10=20.0, depth=5.0, dx_km=0.5, dt=1800.0, max_hours=72.0, sector=None, friction=False),
}
#: the GEN3 WESTHUYSEN tables: the same set-ups as their KOMEN namesakes, another physics package
CASES.update({f"westh_{name}": dict(CASES[name]) for name in
              ("a_U10_sector", "a_U20_sector", "a_U10_deep_96h", "a_U20_deep_96h", "c_U20_d20_fric")})
#: the GEN3 ST6 tables: the same set-ups run for 240 h (the SWAN runs' length, README)
CASES.update({f"st6_{name}": {**CASES[name], "max_hours": 240.0} for name in
              ("a_U10_sector", "a_U20_sector", "a_U10_deep_96h", "a_U20_deep_96h", "c_U20_d20_fric")})


def physics_of(name: str) -> dict:
    """The source-term slots a table's package replaces (none for the KOMEN tables)."""
    if name.startswith("westh_"):
        from hindcast.sources import Westhuysen2007, Yan1987

        return {"wind": Yan1987(), "whitecapping": Westhuysen2007()}
    if name.startswith("st6_"):
        from hindcast.sources import Ardhuin2010Swell, Donelan2006, Rogers2012

        # the SWAN ST6 runs have AGROW (README of the tables)
        return {"wind": Donelan2006(linear_growth=True), "whitecapping": Rogers2012(), "swell": Ardhuin2010Swell()}
    return {}


def reference(name: str) -> pd.DataFrame:
    return pd.read_csv(REFERENCE / f"{name}.csv")


def compared_rows(name: str, table: pd.DataFrame) -> np.ndarray:
    """Rows the criterion applies to: every row. (Until 2026-12-18 the full-circle deep tables
    were checked from 20 km on only, with the half-plane ones standing in below: on a grid of
    bins at j 10 deg, the bins at exactly +-90 deg held crosswind energy SWAN's bins at
    (j + 1/2) 10 deg do not, and the short fetches were 6-22 % off.)"""
    return np.ones(len(table), bool)


def kahma_calkoen_hs(u10, fetch_km, g=9.81):
    """Kahma & Calkoen (1992) composite: Hm0 from g^2 m0/U^4 = 5.2e-7 (g X/U^2)^0.9."""
    chi = g * np.asarray(fetch_km) * 1000.0 / u10**2
    return 4.0 * np.sqrt(5.2e-7 * chi**0.9) * u10**2 / g


#: SWAN's row is not steady where its Hs changed by more than this over the last 6 h (the
#: tables' ``dHs_rel_last6h``; ours is held to the same 1e-3)
UNSTEADY = 1e-3
#: hours over which such a row is compared with the range of our values
ENVELOPE_HOURS = 48.0


def _off_envelope(swan, lo, hi):
    """Relative distance of SWAN's value from our range [lo, hi] (0 inside it), signed."""
    return np.where(swan < lo, lo / swan - 1.0, np.where(swan > hi, hi / swan - 1.0, 0.0))


def run_case(name: str, **overrides):
    """One table: our values at SWAN's fetches and their errors. Where SWAN's row has not
    settled (``|dHs_rel_last6h| > UNSTEADY``) and ours swings too (``hs_swing``: Hs rose and
    fell over the last ``ENVELOPE_HOURS``, as at the ST6 tables' shortest fetches, whose Hs
    the README reports swinging by 2.5 % at 240 h, the peak between two humps), SWAN's value
    is one phase of the swing and the error is its distance from the range of ours over
    those hours (0 if inside); ``hs``/``tp`` stay our last values. A sea still growing keeps
    the comparison of the two snapshots."""
    from hindcast.idealised import fetch_limited

    args = {**CASES[name], **physics_of(name), "envelope_hours": ENVELOPE_HOURS}
    args.update(overrides)
    table = reference(name)
    t0 = time.perf_counter()
    ds = fetch_limited(fetch_km=table.fetch_km.values, **args)
    wall = time.perf_counter() - t0
    out = pd.DataFrame({
        "fetch_km": table.fetch_km.values,
        "hs": ds.hs.values, "hs_swan": table.Hm0_m.values,
        "tp": ds.tp.values, "tp_swan": table.Tp_smooth_tps_s.values, "tp_swan_rtp": table.Tp_rtp_s.values,
    })
    out["hs_err"] = out.hs / out.hs_swan - 1.0
    out["tp_err"] = out.tp / out.tp_swan - 1.0
    unsteady = np.abs(table.dHs_rel_last6h.values) > UNSTEADY
    if "hs_min" in ds:
        # a drift (a sea still growing at the table's last hour) keeps the snapshot comparison
        unsteady &= ds.hs_swing.values.astype(bool)
        out["swinging"] = unsteady
        for k in ("hs_min", "hs_max", "tp_min", "tp_max"):
            out[k] = ds[k].values
        out.loc[unsteady, "hs_err"] = _off_envelope(out.hs_swan.values, ds.hs_min.values, ds.hs_max.values)[unsteady]
        out.loc[unsteady, "tp_err"] = _off_envelope(out.tp_swan.values, ds.tp_min.values, ds.tp_max.values)[unsteady]
    out["checked"] = compared_rows(name, table)
    return out, ds, wall


def draw(results: dict):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIGURES.mkdir(parents=True, exist_ok=True)
    groups = {
        "deep": ["a_U10_deep_96h", "a_U20_deep_96h", "a_U10_sector", "a_U20_sector", "b_U10_full", "b_U20_full"],
        "depth_limited": ["c_U20_d20_fric", "c_U20_d20_nofric", "c_U20_d5_fric", "c_U20_d5_nofric"],
        "westhuysen": [n for n in CASES if n.startswith("westh_")],
        "st6": [n for n in CASES if n.startswith("st6_")],
    }
    written = []
    for group, names in groups.items():
        names = [n for n in names if n in results]
        if not names:
            continue
        fig, (ax_h, ax_t) = plt.subplots(1, 2, figsize=(11, 4.2))
        for i, name in enumerate(names):
            r = results[name]
            colour = f"C{i}"
            ax_h.plot(r.fetch_km, r.hs, "-", color=colour, label=f"{name} hindcast")
            ax_h.plot(r.fetch_km, r.hs_swan, "o", color=colour, mfc="none", label=f"{name} SWAN 41.51")
            ax_t.plot(r.fetch_km, r.tp, "-", color=colour)
            ax_t.plot(r.fetch_km, r.tp_swan, "o", color=colour, mfc="none")
        if group == "deep":
            for u in (10.0, 20.0):
                # the fit holds to g X / U^2 ~ 1e4
                x = np.geomspace(1, 1e4 * u**2 / 9.81 / 1000.0, 60)
                ax_h.plot(x, kahma_calkoen_hs(u, x), "k--", lw=0.8,
                          label="Kahma & Calkoen 1992 (to gX/U^2 = 1e4)" if u == 10.0 else None)
            ax_h.set_yscale("log")
        for ax, lab in ((ax_h, "Hm0 (m)"), (ax_t, "Tp (s): ours parabolic, SWAN TPS")):
            ax.set_xscale("log")
            ax.set_xlabel("fetch (km)")
            ax.set_ylabel(lab)
            ax.grid(True, which="both", alpha=0.3)
        ax_h.legend(fontsize=6, ncol=2)
        fig.suptitle(f"fetch-limited growth, {group.replace('_', ' ')}: lines hindcast, circles SWAN 41.51")
        fig.tight_layout()
        path = FIGURES / f"hindcast_growth_{group}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="*", default=None, help="table names to run (default: all)")
    parser.add_argument("--no-figures", action="store_true", help="skip drawing the figures")
    args = parser.parse_args(argv)
    names = args.only or list(CASES)
    results = {}
    worst = 0.0
    for name in names:
        r, ds, wall = run_case(name)
        results[name] = r
        chk = r[r.checked]
        e_h, e_t = np.max(np.abs(chk.hs_err)), np.max(np.abs(chk.tp_err))
        worst = max(worst, e_h, e_t)
        flag = "PASS" if max(e_h, e_t) <= 0.10 else "FAIL"
        print(f"\n{name}: {wall:.1f} s, {ds.attrs['hours']:.0f} h simulated, steady={bool(ds.attrs['steady'])}; "
              f"max |Hs err| {100 * e_h:.1f} %, max |Tp err| {100 * e_t:.1f} % on checked rows -> {flag}")
        print(r.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if "a_U10_deep_96h" in results:
        r = results["a_U10_deep_96h"]
        sel = (r.fetch_km >= 10) & (r.fetch_km <= 100)
        kc = kahma_calkoen_hs(10.0, r.fetch_km[sel])
        err = np.max(np.abs(r.hs[sel] / kc - 1.0))
        print(f"\nKahma & Calkoen (1992), U10 = 10 m/s, 10-100 km: max |Hs/Hs_KC - 1| = {100 * err:.1f} % "
              f"-> {'PASS' if err <= 0.25 else 'FAIL'} (+-25 %)")
    if not args.no_figures:
        for path in draw(results):
            print(f"figure: {path}")
    print(f"\nworst relative error on checked rows: {100 * worst:.1f} %")


if __name__ == "__main__":
    main()
