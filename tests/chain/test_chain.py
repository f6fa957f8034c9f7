"""``wavechain run``: the chain end to end at reduced resolution, stage reruns from files,
seed reproducibility, chain-file errors, and the design-crest statistics."""

from __future__ import annotations

import math
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from notebook_runner import execute_notebook, image_count, output_text

from wavebase.config import load_toml
from wavebase.errors import ConfigError
from wavechain.chain import (
    FOLDERS,
    STAGES,
    ScaleStage,
    crest_distribution,
    design_crest,
    dump_chain,
    load_chain,
    run_chain,
)
from wavechain.cli import main

DATA = Path(__file__).resolve().parents[2] / "data"

# 8 km grid, 3 h of the storm with a 1 h spin-up; 5 cm particles, 2 in the design crest, for 0.3 s of flume.
TINY = f"""
[chain]
name = "tiny"
seed = 3

[hindcast]
case = "{DATA / 'sicily_storm' / 'case.toml'}"
dx = 8000.0
hours = 3.0

[hindcast.set]
"period.spinup" = 3600.0

[scale]
crest_spacings = 2.0

[signal]
irregular_duration = 30.0

[sph]
case = "{DATA / 'cases' / 'chain_deck.toml'}"
dx = 0.05
t_end = 0.3
snapshot_interval = 0.1
"""


def _chain_file(folder: Path, text: str = TINY) -> Path:
    path = folder / "chain.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("chain")
    chain = _chain_file(folder)
    out = folder / "run"
    assert main(["run", str(chain), "--out", str(out)]) == 0
    return chain, out


def test_end_to_end_writes_every_stage_and_the_report(tiny_run, capsys):
    chain, out = tiny_run
    for stage in STAGES:
        assert (out / FOLDERS[stage]).is_dir(), stage
    for name in ("fields.nc", "points.nc", "spectra.nc", "case.toml"):
        assert (out / "01_hindcast" / name).is_file()
    assert (out / "02_compare" / "skill.csv").is_file()
    report = out / "report"
    text = (report / "report.md").read_text()
    # every figure of the issue, each with the data file behind it
    for fig, data in (("hs_map_peak.png", "hs_map_peak.nc"), ("timeseries.png", "timeseries.csv"),
                      ("spectrum_2d.png", "spectrum_2d.nc"), ("flume_spectrum.png", "flume_spectrum.nc"),
                      ("paddle.png", "paddle.csv"), ("sph_snapshot.png", "sph_snapshot.csv"),
                      ("loads.png", "loads.csv")):
        assert (report / fig).stat().st_size > 1000, fig
        assert (report / data).is_file(), data
        assert f"({fig})" in text and f"report/{data}" in text
    assert "02_compare/skill.csv" in text and "05_sph/probes.nc" in text and "04_signal/design.toml" in text
    # the loads at prototype scale follow Froude from the model series
    design = load_toml(out / "04_signal" / "design.toml")
    lam = design["scale"]["lam"]
    import pandas as pd

    peaks = pd.read_csv(report / "peaks.csv", comment="#")
    assert len(peaks) >= 3
    probes = xr.open_dataset(out / "05_sph" / "probes.nc")
    for _, row in peaks.iterrows():
        if row["wet_fraction"] == 0.0:  # a sensor dry the whole run reads NaN, never a false 0 Pa
            assert np.isnan(probes[row["series"]].values).all() and np.isnan(row["max_model"])
            continue
        f = lam if row["series"].startswith("p_") else lam**2
        assert row["max_prototype"] == pytest.approx(row["max_model"] * f, rel=1e-5)
        assert row["max_model"] == pytest.approx(float(probes[row["series"]].max()), rel=1e-5)
        # the largest [sph] peak_average running mean: below the raw maximum, at the same scale
        assert row["mean_max_model"] <= row["max_model"] + 1e-9
        assert row["mean_max_prototype"] == pytest.approx(row["mean_max_model"] * f, rel=1e-5)
    probes.close()
    assert "`mean_max` the largest" in text


def test_resolved_chain_file_records_everything_and_reloads(tiny_run):
    chain, out = tiny_run
    resolved = load_toml(out / "chain.toml")
    import wavechain

    assert resolved["software"]["wavechain"] == wavechain.__version__
    assert resolved["hindcast"]["dx"] == 8000.0 and resolved["signal"]["kind"] == "newwave"
    assert Path(resolved["sph"]["case"]).is_absolute()
    again = load_chain(out / "chain.toml")
    assert dump_chain(again) == (out / "chain.toml").read_text()


def test_resolved_flume_resolves_the_design_wave_and_records_why(tiny_run):
    chain, out = tiny_run
    resolved = load_toml(out / "chain.toml")["resolved"]
    design = load_toml(out / "04_signal" / "design.toml")
    case = load_toml(out / "05_sph" / "case.toml")
    dx = case["particles"]["dx"]
    sc = design["scale"]
    # lambda from the crest and dx: at least crest_spacings = 2 spacings, rounded down to 2 digits
    assert 2.0 <= design["design"]["crest_model"] / dx < 2.0 * 1.1
    # the NewWave design group reaches the design crest at the focus (linear propagation)
    assert design["signal"]["group_realised_crest"] == pytest.approx(design["design"]["crest_model"], rel=0.01)
    assert design["signal"]["why"].startswith("newwave") and design["warnings"]["messages"] == ["none"]
    assert case["boxes"][0]["z0"] - sc["flume_depth"] >= 1.0 * dx - 1e-12  # soffit = half the crest
    assert resolved["scale"]["lam"] == sc["lam"] and "crest_spacings x dx" in resolved["scale"]["how"]
    assert resolved["flume"]["tank_length"] == case["tank"]["length"] and resolved["flume"]["why_layout"]
    text = (out / "report" / "report.md").read_text()
    if not sc["depth_to_scale"]:
        assert "not to scale" in text and sc["kh_peak_model"] >= math.pi - 1e-6


def test_scale_table_checks_its_values():
    with pytest.raises(ConfigError, match="crest_spacings"):
        ScaleStage(crest_spacings=0.0)
    with pytest.raises(ConfigError, match="depth_wavelengths"):
        ScaleStage(depth_wavelengths=0.1)


def test_stage_rerun_from_files_reproduces_it(tiny_run, tmp_path):
    chain, out = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    before = xr.load_dataset(copy / "04_signal" / "signal.nc")
    probes_before = xr.load_dataset(copy / "05_sph" / "probes.nc")
    shutil.rmtree(copy / "04_signal")
    shutil.rmtree(copy / "05_sph")
    hindcast_mtime = (copy / "01_hindcast" / "fields.nc").stat().st_mtime_ns
    report_mtime = (copy / "report" / "peaks.csv").stat().st_mtime_ns
    assert main(["run", str(chain), "--out", str(copy), "--from", "signal", "--until", "sph"]) == 0
    xr.testing.assert_identical(before, xr.load_dataset(copy / "04_signal" / "signal.nc"))
    # the SPH stage is deterministic too: the same probe series bit for bit
    xr.testing.assert_identical(probes_before, xr.load_dataset(copy / "05_sph" / "probes.nc"))
    assert (copy / "01_hindcast" / "fields.nc").stat().st_mtime_ns == hindcast_mtime
    assert (copy / "report" / "peaks.csv").stat().st_mtime_ns == report_mtime  # --until sph: no report


def test_ctrl_c_in_the_sph_stage_and_run_resume_continue_bit_for_bit(tiny_run, tmp_path):
    """A real SIGINT to a real `wavechain run` in its SPH stage: it writes the flume's checkpoint
    and prints the command that continues; `wavechain run --resume` keeps the finished stages and
    gives the uninterrupted run's probe series bit for bit (the interrupted run was asked for a
    later end, which --resume may change, so that the interrupt surely lands inside the stage)."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from wavechain.chain import stages_done

    chain, out = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "05_sph")  # so that its snapshots appear only as the new run makes them
    env = dict(os.environ, WAVECHAIN_PROGRESS="0", NUMBA_NUM_THREADS="1")
    proc = subprocess.Popen([sys.executable, "-c", "import sys; from wavechain.cli import main; sys.exit(main())",
                             "run", str(chain), "--out", str(copy), "--from", "sph", "--set", "sph.t_end=3.0"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    snapshot = copy / "05_sph" / "snapshots" / "chain_deck_00001.vtu"  # t = 0.1 s: stepping
    deadline = time.monotonic() + 300
    while not snapshot.exists():
        assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read() if proc.poll() else "timeout"
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "continue with: wavechain run" in err and "--resume" in err and "sph.t_end=3.0" in err
    assert stages_done(copy) == ["hindcast", "compare", "sea_state", "signal"]
    assert (copy / "05_sph" / "checkpoint" / "state.npz").is_file()
    assert main(["run", str(chain), "--out", str(copy), "--resume"]) == 0
    xr.testing.assert_identical(xr.load_dataset(out / "05_sph" / "probes.nc"),
                                xr.load_dataset(copy / "05_sph" / "probes.nc"))
    assert stages_done(copy) == list(STAGES)
    assert main(["run", str(chain), "--out", str(copy), "--resume"]) == 0  # all finished: nothing to do


def test_same_seed_same_numbers_other_seed_other_phases(tiny_run, tmp_path):
    chain_path, out = tiny_run
    chain = load_chain(chain_path)
    realised = {}
    for label, seed in (("a", 11), ("b", 11), ("c", 12)):
        run = tmp_path / label
        for stage in ("compare", "sea_state"):
            shutil.copytree(out / FOLDERS[stage], run / FOLDERS[stage])
        import dataclasses

        c = dataclasses.replace(chain, chain=dataclasses.replace(chain.chain, seed=seed))
        run_chain(c, run, first="signal", last="signal", show_progress=False, echo=None)
        realised[label] = xr.load_dataset(run / "04_signal" / "irregular.nc")
    xr.testing.assert_identical(realised["a"], realised["b"])
    assert not np.array_equal(realised["a"]["x"].values, realised["c"]["x"].values)
    # a different realisation of the same target spectrum: Hm0 within 10 %
    assert realised["c"].attrs["realised_hm0"] == pytest.approx(realised["a"].attrs["realised_hm0"], rel=0.1)


def test_unknown_key_is_a_one_line_error_naming_it(tmp_path, capsys):
    bad = _chain_file(tmp_path, TINY.replace("[signal]\n", "[signal]\ncrest_modle = \"rayleigh\"\n"))
    assert main(["run", str(bad), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "crest_modle" in err and "valid keys" in err and "signal" in err


def test_bad_value_and_missing_stage_files_name_the_stage(tmp_path, capsys):
    with pytest.raises(ConfigError, match="signal].kind"):
        load_chain(_chain_file(tmp_path, TINY.replace("[signal]\n", "[signal]\nkind = \"solitary\"\n")))
    chain = _chain_file(tmp_path)
    assert main(["run", str(chain), "--out", str(tmp_path / "empty"), "--from", "signal"]) == 2
    err = capsys.readouterr().err
    assert "stage signal:" in err and "sea_state.nc" in err


def test_help_explains_every_option_with_units(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for option in ("--out", "--seed", "--fast", "--from", "--until", "--set"):
        assert option in text
    assert "8000 m" in text and "0.05 m" in text and "crest_spacings" in text


# --------------------------------------------------------------------- design crest
def test_rayleigh_crest_statistics_are_the_classical_ones():
    hs, n = 4.0, 1000.0
    mp = design_crest(hs, 8.0, 7.5, 1000.0, n * 7.5, model="rayleigh", statistic="most_probable")
    assert mp["crest"] == pytest.approx(hs / 2 * math.sqrt(math.log(n) / 2), rel=1e-12)
    ex = design_crest(hs, 8.0, 7.5, 1000.0, n * 7.5, model="rayleigh", statistic="expected")
    sigma = hs / 4  # Cartwright & Longuet-Higgins (1956): E[max]/sigma = sqrt(2 ln N) + gamma/sqrt(2 ln N)
    two_ln = 2 * math.log(n)
    assert ex["crest"] == pytest.approx(sigma * (math.sqrt(two_ln) + 0.5772156649 / math.sqrt(two_ln)), rel=1e-9)


def test_expected_maximum_matches_monte_carlo_of_the_weibull():
    d = design_crest(5.0, 8.0, 7.0, 85.0, 3 * 3600.0, model="forristall", statistic="expected")
    rng = np.random.default_rng(0)
    n = int(round(d["n_waves"]))
    u = rng.uniform(size=(2000, n))
    crests = d["alpha"] * 5.0 * (-np.log(u)) ** (1.0 / d["beta"])
    assert d["crest"] == pytest.approx(crests.max(axis=1).mean(), rel=0.01)


def test_forristall_tends_to_rayleigh_and_raises_steep_crests():
    gentle = crest_distribution(0.01, 20.0, 5000.0, "forristall")
    assert gentle["alpha"] == pytest.approx(1 / math.sqrt(8), rel=1e-3) and gentle["beta"] == pytest.approx(2, rel=1e-3)
    for spreading in ("short_crested", "long_crested"):
        steep = design_crest(8.0, 9.0, 8.5, 30.0, 10800.0, "forristall", spreading)
        ray = design_crest(8.0, 9.0, 8.5, 30.0, 10800.0, "rayleigh")
        assert steep["crest"] > ray["crest"]
    with pytest.raises(ConfigError, match="hs"):
        crest_distribution(-1.0, 8.0, 50.0)


# --------------------------------------------------------------------- notebook
def test_sph_impact_notebook_executes():
    """notebooks/sph_impact.ipynb runs top to bottom (it asserts its own numbers)."""
    outputs = execute_notebook("sph_impact.ipynb", timeout=300)
    text = output_text(outputs)
    assert "sea state MAZARA" in text and "uplift: max Fz" in text
    assert image_count(outputs) >= 1


def test_rerun_refuses_settings_that_differ_for_kept_stages_and_keeps_their_choices(tiny_run, tmp_path, capsys):
    chain, out = tiny_run
    copy = tmp_path / "run"
    shutil.copytree(out, copy)
    before = load_toml(copy / "chain.toml")["resolved"]
    # a changed [signal] with --from sph: the kept signal stage was made with the old one
    rc = main(["run", str(chain), "--out", str(copy), "--from", "sph", "--set", "signal.kind=focused"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "[signal] differs" in err and "--from signal" in err and err.count("\n") == 1
    # the report alone again: the resolved choices of the kept stages stay in chain.toml
    assert main(["run", str(chain), "--out", str(copy), "--from", "report"]) == 0
    after = load_toml(copy / "chain.toml")["resolved"]
    for table in ("scale", "signal", "flume"):  # the same choices, read from this run's own files
        assert {k: v for k, v in after[table].items() if k != "source"} == \
            {k: v for k, v in before[table].items() if k != "source"}
        assert after[table].get("source", str(copy)).startswith(str(copy))


def test_a_run_never_replaces_the_users_chain_file(tmp_path, capsys):
    """Issue 14 item 1: ``wavechain run DIR/chain.toml --out DIR`` is refused; the file is kept."""
    mine = tmp_path / "chain.toml"
    text = "# my own chain file, with comments\n" + TINY
    mine.write_text(text)
    assert main(["run", str(mine), "--out", str(tmp_path), "--until", "hindcast"]) == 2
    assert "input file itself" in capsys.readouterr().err
    assert mine.read_text() == text


def test_chain_resolution_study_gives_each_load_its_band(tiny_run, tmp_path):
    """Issue 11 item 5: [sph] convergence = 3 runs the deck flume at dx, r dx and r^2 dx with the
    same scale and geometry and the report gives each peak with its GCI band (the stages before
    sph are the tiny run's)."""
    chain = tmp_path / "chain.toml"
    chain.write_text(TINY.replace("t_end = 0.3", "t_end = 0.3\nconvergence = 3\nrefinement = 1.5"))
    out = tmp_path / "run"
    shutil.copytree(tiny_run[1], out)
    assert main(["run", str(chain), "--out", str(out), "--from", "sph"]) == 0
    import pandas as pd

    table = pd.read_csv(out / "05_sph" / "convergence.csv", comment="#")
    assert table["dx_fine"].iloc[0] == pytest.approx(0.05) and table["dx_coarse"].iloc[0] == pytest.approx(0.1125)
    assert {"fx_deck", "fz_deck"} <= set(table["series"])
    # the peaks are of the running mean over [sph] peak_average (0.02) model peak periods
    tp_model = load_toml(out / "04_signal" / "design.toml")["sea_state"]["tp_model"]
    peaks = table[table["metric"] == "peak"]
    assert np.allclose(peaks["average_s"], 0.02 * tp_model)
    assert (table[table["metric"] != "peak"]["average_s"] == 0).all()
    boxes = [load_toml(p)["boxes"][0] for p in [out / "05_sph" / "case.toml",
                                                *sorted((out / "05_sph" / "convergence").glob("*/case.toml"))]]
    assert len(boxes) == 3 and all(b == boxes[0] for b in boxes)  # one geometry at every spacing
    text = (out / "report" / "report.md").read_text()
    assert "**Uncertainty** (source: `05_sph/convergence.csv`" in text and "dx = 0.05 m" in text
    assert f"the largest {0.02 * tp_model * 1000:.3g} ms (model) running mean" in text
    bands = pd.read_csv(out / "report" / "load_bands.csv", comment="#")
    assert set(bands["series"]) >= {"fx_deck", "fz_deck"} and "gci_percent" in bands
    with pytest.raises(ConfigError, match="convergence"):
        load_chain(chain, {"sph.convergence": 2})


def test_converged_quality_refines_at_the_screening_scale(tiny_run):
    """Issue 11 item 6: ``[sph] quality = "converged"`` runs the resolution study with
    ``converged_spacings`` particle spacings in the design crest at the finest level (ratio 1.5
    unless given), at the scale that the screening spacing chose in the signal stage."""
    from wavechain.chain import _finest_dx, estimate_stage

    chain_path, run = tiny_run
    design = load_toml(run / "04_signal" / "design.toml")
    crest = float(design["design"]["crest_model"])
    screening = load_chain(chain_path)
    converged = load_chain(chain_path, {"sph.quality": "converged"})
    assert not screening.sph.study and screening.sph.ratio == 2.0
    assert converged.sph.study and converged.sph.ratio == 1.5
    assert load_chain(chain_path, {"sph.quality": "converged", "sph.refinement": 2.0}).sph.ratio == 2.0
    assert _finest_dx(screening, design) == pytest.approx(0.05)
    assert _finest_dx(converged, design) == pytest.approx(crest / 8.0)
    # the estimate: the finest run's particle-steps, about dx^-3, times 1 + r^-3 + r^-6 runs
    ratio = estimate_stage("sph", converged, run) / estimate_stage("sph", screening, run)
    assert ratio == pytest.approx((0.05 / (crest / 8.0)) ** 3 * (1 + 1.5**-3 + 1.5**-6), rel=0.25)
    for bad, match in (({"sph.quality": "fine"}, r"\[sph\].quality: expected one of \['screening', 'converged'\]"),
                       ({"sph.converged_spacings": 2.0}, r"\[sph\].converged_spacings: expected 4 to 64"),
                       ({"sph.refinement": 1.1}, r"\[sph\].refinement: expected 0 \(chosen\)"),
                       ({"sph.peak_average": -0.1}, r"\[sph\].peak_average: expected 0 \(raw samples\) to 0.2"),
                       ({"sph.probe_rate": 0.0}, r"\[sph\].probe_rate"),
                       ({"sph.t_end": -1.0}, r"\[sph\].t_end")):
        with pytest.raises(ConfigError, match=match):
            load_chain(chain_path, bad)


def test_stage_estimates_come_from_each_stages_work(tiny_run, tmp_path):
    # the chain's ETA adds these: the hindcast's node*bin*step updates, the flume's
    # particle-steps once the signal exists (a dx^-3 prior before), a few seconds otherwise
    from hindcast.pipeline import grid_nodes
    from wavechain.chain import (
        HINDCAST_RATE,
        QUICK_STAGE_S,
        SPH_PRIOR_DX,
        SPH_PRIOR_S,
        _hindcast_case,
        _thread_factor,
        estimate_stage,
    )

    chain_path, run = tiny_run
    chain = load_chain(chain_path)
    case = _hindcast_case(chain)
    updates = grid_nodes(case)["lon"].size * case.spectral.nfreq * case.spectral.ndir * case.period.nsteps
    assert estimate_stage("hindcast", chain, run) == pytest.approx(updates / (HINDCAST_RATE * _thread_factor()))
    assert estimate_stage("compare", chain, run) == QUICK_STAGE_S
    empty = tmp_path / "empty"
    empty.mkdir()
    prior = estimate_stage("sph", chain, empty)
    assert prior == pytest.approx(SPH_PRIOR_S * (SPH_PRIOR_DX / 0.05) ** 3 / _thread_factor())
    informed = estimate_stage("sph", chain, run)
    assert informed > 0 and informed != prior
    # within a factor of 5 of the flume's own time on this machine (a rerun of the stage)
    again = tmp_path / "again"
    shutil.copytree(run, again)
    t0 = time.perf_counter()
    run_chain(chain, again, first="sph", last="sph", show_progress=False, echo=None)
    wall = time.perf_counter() - t0
    print(f"sph stage: estimated {informed:.2f} s, took {wall:.2f} s")
    assert 0.2 * wall < informed < 5.0 * wall
