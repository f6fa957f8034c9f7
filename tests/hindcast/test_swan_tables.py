"""Every SWAN 41.51 reference table (GEN3 KOMEN, WESTHUYSEN and ST6), in the default suite.

Each table is rerun on SWAN's spectral grid (``hindcast.idealised.reference_spectral_grid``:
its directions, half a bin off the wind on the circle and on the edges of the half plane)
and a coarser set-up than SWAN's so that all twenty take about a minute and a half on two
cores (``SETUPS``): the half-plane tables on their first 20 km at SWAN's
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
  so this fails on such a change, where the 10 % bound against SWAN does not. A 1e-12
  change of U10 moves these values by 5.3e-6 at most (ST6, 20 m), 1e-11 in most tables
  (the ST6 half planes moved by 4.7e-4 until the DIA wrapped a sector as SWAN does, now by
  8e-8).

A change meant to move these numbers reruns ``PYTHONPATH=tests python tests/hindcast/test_swan_tables.py``,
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
#: None since 2026-12-18: the ST6 half planes' Tp was 45 % and 15 % off, on the other hump of
#: a bimodal spectrum, until the DIA wrapped a sector's directions as SWAN does.
SWAN_BOUNDS: dict = {}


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
    # the six half-plane rows re-recorded 2026-12-18 for the DIA's sector wrap (SWAN's, now the
    # default): ST6 Tp 45 % / 15 % -> 0.8 % / 1.0 % from SWAN, KOMEN U20 Hs 2.4 % -> 1.2 %
    'a_U10_deep_96h': ([0.9938, 1.3035, 1.5393, 1.7536, 1.861, 1.9756],
        [3.9376, 4.7869, 5.3529, 6.0005, 6.5484, 7.1059]),
    'a_U20_deep_96h': ([2.9004, 4.0588, 5.215, 6.5925, 7.4515, 8.4975],
        [5.9112, 7.2596, 8.6793, 10.4407, 11.4665, 12.7168]),
    'a_U10_sector': ([0.2908, 0.3862, 0.5651, 0.7417, 0.9574],
        [1.9681, 2.228, 2.7124, 3.2499, 3.834]),
    'a_U20_sector': ([0.6952, 0.9534, 1.4722, 2.0097, 2.7143],
        [2.7521, 3.221, 3.9787, 4.7974, 5.7519]),
    'b_U10_full': ([1.6494, 1.8735, 2.0315, 2.1658, 2.2543, 2.3214, 2.425, 2.5042, 2.5699],
        [5.3593, 6.3756, 7.1929, 7.7552, 8.0135, 8.3679, 8.6601, 9.0842, 9.4036]),
    'b_U20_full': ([5.6044, 6.9084, 8.6928, 9.9385, 10.5918, 10.9977, 11.5325, 11.8828, 12.1142],
        [9.4047, 10.5505, 12.7663, 14.2185, 15.5975, 15.9247, 17.1929, 17.6494, 18.1527]),
    # the four c_U20 rows re-recorded 2026-12-18 for breaking's Newton diagonal (SWAN's): the
    # 5 m ones had not settled before (Hs alternating by up to 4 % along the fetch)
    'c_U20_d20_fric': ([1.5166, 2.013, 2.627, 3.595, 4.403, 5.1139, 5.427, 5.6436],
        [4.1792, 4.8206, 5.682, 7.0048, 8.0081, 9.5183, 10.4198, 11.3671]),
    'c_U20_d20_nofric': ([1.5694, 2.0594, 2.6829, 3.7651, 4.8898, 6.1808, 6.4557, 6.5741],
        [4.2382, 4.8336, 5.7478, 7.0896, 8.6093, 10.5591, 11.6691, 12.7921]),
    'c_U20_d5_fric': ([1.2973, 1.5694, 1.6756, 1.6974, 1.6994, 1.6996, 1.6997, 1.6995],
        [3.9036, 4.4209, 5.1048, 5.6082, 5.6958, 5.7064, 5.7081, 5.7086]),
    'c_U20_d5_nofric': ([1.3913, 1.6825, 1.7583, 1.7805, 1.7828, 1.784, 1.7841, 1.7841],
        [3.9885, 4.7503, 5.3108, 5.7903, 5.8581, 5.9224, 5.9326, 5.934]),
    'westh_a_U10_sector': ([0.3121, 0.4001, 0.5531, 0.7153, 0.9094],
        [2.0588, 2.3302, 2.7562, 3.2197, 3.7449]),
    'westh_a_U20_sector': ([0.8895, 1.0947, 1.4174, 1.8218, 2.3923],
        [3.1783, 3.5209, 4.2116, 4.7544, 5.6464]),
    'westh_a_U10_deep_96h': ([0.9345, 1.2, 1.386, 1.5398, 1.6088, 1.6879],
        [3.8514, 4.6231, 5.2213, 5.7789, 6.0262, 6.3859]),
    'westh_a_U20_deep_96h': ([2.5484, 3.7309, 4.8855, 6.1557, 6.892, 7.7454],
        [5.7432, 7.1352, 8.5596, 10.0817, 10.9319, 12.1189]),
    'westh_c_U20_d20_fric': ([1.5654, 1.9102, 2.4339, 3.2845, 3.9715, 4.5923, 4.8821, 5.1735],
        [4.3984, 5.0377, 5.6724, 6.8504, 7.9154, 9.1039, 9.8478, 10.5544]),
    'st6_a_U10_sector': ([0.4373, 0.5603, 0.699, 0.9063, 1.1265],
        [2.2347, 2.8871, 2.982, 5.0912, 4.1231]),
    'st6_a_U20_sector': ([1.0601, 1.2406, 1.567, 2.4961, 2.8343],
        [4.2095, 4.0384, 4.5826, 7.6332, 6.2117]),
    'st6_a_U10_deep_96h': ([1.0268, 1.3363, 1.5741, 1.8494, 2.0134, 2.1906],
        [3.9115, 4.7841, 5.3572, 6.0085, 6.5005, 7.0976]),
    'st6_a_U20_deep_96h': ([2.7004, 3.787, 4.8084, 6.088, 6.9269, 7.9876],
        [5.9027, 7.2459, 8.5413, 9.8692, 10.7859, 11.9855]),
    'st6_c_U20_d20_fric': ([1.3802, 1.9536, 2.3689, 3.0888, 3.5966, 4.1666, 4.4182, 4.7679],
        [4.2729, 4.9858, 5.8271, 6.8421, 7.763, 8.7616, 9.365, 10.2107]),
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
