"""Every SWAN 41.51 reference table (GEN3 KOMEN, WESTHUYSEN and ST6), in the default suite.

Each table is rerun on a coarser set-up than SWAN's so that all twenty take about a minute
and a half on two cores (``SETUPS``): the half-plane tables on their first 20 km at SWAN's
0.5 km and 30 min, the full-circle tables on the whole 500 km (5000 km for ``b_``) strip at
2.5 km (25 km) and 1-3 h. A steady state of the implicit scheme does not depend on the time
step, and the coarse strips give Hs within 4 % of the fine ones (a_U10_deep, 20-500 km).
The comparison rule is the one of the full runs (``benchmarks/hindcast_growth_curves.py``):
the full-circle deep tables from 20 km on, where the half-plane ones stand in; the
depth-limited ``c_`` tables from two nodes (5 km) on. The DIA runs with its Jacobian
diagonal, with which these runs settle (the default Patankar diagonal lets round-off grow
to a few tenths of a per cent at short fetch; ``test_hindcast_growth`` explains).

Two bounds per table:

* against SWAN: 10 % in Hs and Tp (ours the parabola-refined peak against SWAN's smoothed
  TPS), except where ``SWAN_BOUNDS`` says otherwise and why;
* against the values this code gave when they were recorded (``RECORDED``, 2026-12-18):
  0.5 % (``GUARD``). A 10 % change of a whitecapping constant, of lambda or of Cnl4 moves
  some value of every package by more (``test_a_ten_percent_change_is_caught_in_every_package``),
  so this fails on such a change, where the 10 % bound against SWAN does not.

A change meant to move these numbers reruns ``python tests/hindcast/test_swan_tables.py``,
records the new values and says why in its commit.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from repo_scripts import load_script

REFERENCE = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "swan41.51"
needs_tables = pytest.mark.skipif(not REFERENCE.is_dir(), reason="SWAN reference tables not found")

GUARD = 0.005


GROWTH = load_script("benchmarks/hindcast_growth_curves.py")

#: table -> (dx_km, dt_s, fetches compared: (min_km, max_km)); the duration is the table's
SETUPS = {}
for _name, _case in GROWTH.CASES.items():
    _base = _name.removeprefix("westh_").removeprefix("st6_")
    if _base.endswith("sector"):
        SETUPS[_name] = (0.5, 1800.0, (0.0, 20.0))
    elif _base.startswith("b_"):
        SETUPS[_name] = (10.0, 3 * 3600.0, (100.0, 5000.0))
    elif _base.startswith("c_"):
        SETUPS[_name] = (0.5 if _name.startswith("st6_") else 1.0, 3600.0, (5.0, 500.0))
    else:
        SETUPS[_name] = (0.5 if _name.startswith("st6_") else 1.0, 3600.0, (20.0, 500.0))

#: Where the bound against SWAN is not 10 %, and why (largest |error| found, fine set-up).
SWAN_BOUNDS = {
    # SWAN's half-plane ST6 runs grow a crosswind hump at the +-90 deg edges of the sector
    # (directional spread 46-59 deg against ours 30-49; README of the tables), which adds
    # to Hs and wins the peak at some fetches (TPS 5.1 s at 10 km for U10, 7.6 s for U20);
    # ours has none and lies 10-26 % below. The README compares ST6 on the circle files
    # from 5 km on instead, and so does this suite from 20 km (5 km for c_).
    "st6_a_U10_sector": (0.20, 0.35, "crosswind hump of SWAN's half plane"),
    "st6_a_U20_sector": (0.27, 0.33, "crosswind hump of SWAN's half plane"),
    # at 20 km our spectrum peaks on the swell that travels up-wind from the long fetches
    # (Tp 5.7 s against SWAN's wind-sea peak 3.9 s; Hs +10 %); from 50 km on within 3.2 %
    "st6_a_U10_deep_96h": (0.11, 0.46, "up-wind swell peak at 20 km"),
}


def run_table(name: str, **physics) -> tuple[pd.DataFrame, object]:
    """The coarse run of ``name``: (table rows compared, dataset), Jacobian DIA unless given."""
    from hindcast.idealised import fetch_limited
    from hindcast.sources import DIA

    dx_km, dt, (lo, hi) = SETUPS[name]
    case = {**GROWTH.CASES[name], "dx_km": dx_km, "dt": dt}
    table = GROWTH.reference(name)
    full = float(table.fetch_km.max())
    rows = table[(table.fetch_km >= lo) & (table.fetch_km <= hi)]
    args = {**GROWTH.physics_of(name), "quadruplets": DIA(implicit="jacobian"), **physics}
    # ST6 runs the table's whole 240 h: its short fetches creep on after the 6-hourly change
    # falls below 1e-3 (README of the tables)
    steady_tol = 1e-5 if name.startswith("st6_") else 1e-3
    ds = fetch_limited(fetch_km=rows.fetch_km.values, domain_km=hi if case["sector"] else full,
                       steady_tol=steady_tol, **case, **args)
    return rows, ds


RECORDED = {
    'a_U10_deep_96h': ([0.9894, 1.3007, 1.5384, 1.752, 1.8592, 1.9769],
        [3.9334, 4.7856, 5.3531, 6.0001, 6.5453, 7.1034]),
    'a_U20_deep_96h': ([2.8818, 4.0467, 5.2012, 6.5788, 7.4366, 8.4969],
        [5.8909, 7.2332, 8.6782, 10.4299, 11.4509, 12.7113]),
    'a_U10_sector': ([0.2918, 0.3865, 0.5613, 0.7369, 0.953],
        [1.9702, 2.2302, 2.7112, 3.2493, 3.8322]),
    'a_U20_sector': ([0.6953, 0.9468, 1.4252, 1.936, 2.6258],
        [2.7571, 3.2201, 3.9585, 4.761, 5.6929]),
    'b_U10_full': ([1.6458, 1.8765, 2.0308, 2.1644, 2.2519, 2.3192, 2.4227, 2.5017, 2.5699],
        [5.3588, 6.3718, 7.1951, 7.7534, 8.0086, 8.3647, 8.6574, 9.0756, 9.401]),
    'b_U20_full': ([5.58, 6.8877, 8.6856, 9.9327, 10.5824, 10.9887, 11.5262, 11.8729, 12.1147],
        [9.3968, 10.5478, 12.7703, 14.2234, 15.5859, 15.9143, 17.1869, 17.6472, 18.1443]),
    'c_U20_d20_fric': ([1.5139, 2.0138, 2.6258, 3.5937, 4.4014, 5.1127, 5.4273, 5.6446],
        [4.1748, 4.8205, 5.6778, 7.0028, 7.9969, 9.5198, 10.419, 11.3678]),
    'c_U20_d20_nofric': ([1.5496, 2.0528, 2.6769, 3.7601, 4.8809, 6.1764, 6.456, 6.5723],
        [4.2214, 4.8328, 5.7414, 7.0905, 8.6035, 10.5554, 11.672, 12.8815]),
    'c_U20_d5_fric': ([1.2974, 1.5693, 1.6757, 1.7207, 1.7304, 1.657, 1.6775, 1.6707],
        [3.9037, 4.422, 5.11, 5.6533, 5.7319, 5.7237, 5.7202, 5.7301]),
    'c_U20_d5_nofric': ([1.3917, 1.6825, 1.7833, 1.8392, 1.8433, 1.8694, 1.8361, 1.8541],
        [3.9884, 4.7501, 5.3215, 5.8927, 6.1501, 6.2599, 6.3393, 6.6032]),
    'westh_a_U10_sector': ([0.3112, 0.3989, 0.5535, 0.7157, 0.91],
        [2.0615, 2.3393, 2.7568, 3.2207, 3.7473]),
    'westh_a_U20_sector': ([0.8855, 1.0897, 1.4403, 1.8119, 2.4155],
        [3.1526, 3.554, 4.1787, 4.7525, 5.6196]),
    'westh_a_U10_deep_96h': ([0.9345, 1.1999, 1.3856, 1.5395, 1.6085, 1.6874],
        [3.852, 4.6237, 5.2204, 5.7797, 6.0225, 6.3861]),
    'westh_a_U20_deep_96h': ([2.5395, 3.7265, 4.8822, 6.155, 6.8903, 7.7467],
        [5.7486, 7.1445, 8.5573, 10.0783, 10.9371, 12.1083]),
    'westh_c_U20_d20_fric': ([1.5565, 1.9339, 2.4456, 3.2994, 3.9753, 4.5935, 4.8833, 5.1762],
        [4.398, 5.0323, 5.6735, 6.8255, 7.9178, 9.1013, 9.8325, 10.5461]),
    'st6_a_U10_sector': ([0.3834, 0.4613, 0.6014, 0.748, 0.9392],
        [2.2528, 2.5133, 2.926, 3.3172, 3.878]),
    'st6_a_U20_sector': ([0.7903, 1.0686, 1.4129, 2.0157, 2.5533],
        [3.1675, 3.8161, 4.2984, 5.1544, 5.9901]),
    'st6_a_U10_deep_96h': ([1.1416, 1.3383, 1.597, 1.8611, 2.0226, 2.2022],
        [5.6588, 4.8159, 5.3977, 6.0407, 6.5176, 7.1069]),
    'st6_a_U20_deep_96h': ([2.8417, 3.9925, 4.9733, 6.2637, 7.0737, 8.1282],
        [6.0269, 7.3111, 8.6334, 10.0079, 10.8651, 12.1336]),
    'st6_c_U20_d20_fric': ([1.4381, 2.0601, 2.411, 3.0591, 3.5976, 4.1912, 4.4218, 4.7709],
        [4.3633, 5.11, 6.0072, 6.9304, 7.8032, 8.7393, 9.3665, 10.2137]),
}


def _errors(rows, ds):
    return ds.hs.values / rows.Hm0_m.values - 1.0, ds.tp.values / rows.Tp_smooth_tps_s.values - 1.0


def _drift(name, ds):
    hs, tp = RECORDED[name]
    return max(np.max(np.abs(ds.hs.values / hs - 1.0)), np.max(np.abs(ds.tp.values / tp - 1.0)))


@needs_tables
@pytest.mark.parametrize("name", list(SETUPS))
def test_swan_table(name):
    rows, ds = run_table(name)
    hs_err, tp_err = _errors(rows, ds)
    bound_hs, bound_tp = SWAN_BOUNDS.get(name, (0.10, 0.10, ""))[:2]
    assert np.all(np.abs(hs_err) <= bound_hs), f"Hs errors against SWAN {np.round(hs_err, 3)}"
    assert np.all(np.abs(tp_err) <= bound_tp), f"Tp errors against SWAN {np.round(tp_err, 3)}"
    assert _drift(name, ds) <= GUARD, (np.round(ds.hs.values, 4).tolist(), np.round(ds.tp.values, 4).tolist())


#: The cheapest table of each package for the sensitivity check.
SENSITIVE = {"komen": "a_U10_sector", "westhuysen": "westh_a_U10_sector", "st6": "st6_a_U10_sector"}


@needs_tables
@pytest.mark.parametrize("change", ["whitecapping*1.1", "whitecapping*0.9", "lambda_*1.1", "lambda_*0.9",
                                    "cnl4*1.1", "cnl4*0.9"])
@pytest.mark.parametrize("package", list(SENSITIVE))
def test_a_ten_percent_change_is_caught_in_every_package(package, change):
    from dataclasses import fields, replace

    from hindcast.sources import DIA

    name = SENSITIVE[package]
    key, factor = change.split("*")
    factor = float(factor)
    if key == "whitecapping":
        # the package's dissipation coefficients: Komen's and Westhuysen's C_ds, ST6's a1 and a2
        term = GROWTH.physics_of(name).get("whitecapping")
        if term is None:
            from hindcast.sources import Komen1984Whitecapping

            term = Komen1984Whitecapping()
        names = [f.name for f in fields(term) if f.name in ("cds", "a1", "a2")]
        physics = {"whitecapping": replace(term, **{n: getattr(term, n) * factor for n in names})}
    else:
        physics = {"quadruplets": DIA(implicit="jacobian", **{key: getattr(DIA(), key) * factor})}
    _, ds = run_table(name, **physics)
    assert _drift(name, ds) > 2 * GUARD


if __name__ == "__main__":  # record: print the values of every table
    import time

    names = sys.argv[1:] or list(SETUPS)
    for name in names:
        t0 = time.perf_counter()
        rows, ds = run_table(name)
        hs_err, tp_err = _errors(rows, ds)
        print(f"# {name}: {time.perf_counter() - t0:.1f} s, {ds.attrs['hours']:.0f} h, steady {ds.attrs['steady']}, "
              f"SWAN |Hs err| <= {np.max(np.abs(hs_err)):.3f}, |Tp err| <= {np.max(np.abs(tp_err)):.3f}")
        print(f"    {name!r}: ({np.round(ds.hs.values, 4).tolist()},\n        {np.round(ds.tp.values, 4).tolist()}),")
