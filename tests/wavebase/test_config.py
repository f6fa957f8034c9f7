"""wavebase.config: strict dataclass loading and TOML round trips."""

import dataclasses
import tomllib

import numpy as np
import pytest

from wavebase.config import choice, dump_toml, from_mapping, positive, within
from wavebase.errors import ConfigError


@dataclasses.dataclass(frozen=True)
class Inner:
    dx: float = 1.0
    name: str = "a"


@dataclasses.dataclass(frozen=True)
class Outer:
    steps: int
    inner: Inner = Inner()
    band: tuple[float, float] = (0.1, 1.0)


def test_unknown_key_is_named_with_the_valid_ones():
    with pytest.raises(ConfigError, match=r"case \[x\]: unknown key\(s\) dxx; valid keys are dx, name"):
        from_mapping(Inner, {"dxx": 2.0}, "case [x]")


def test_types_are_checked_and_ints_accepted_for_floats():
    cfg = from_mapping(Outer, {"steps": 3, "inner": {"dx": 2}, "band": [0, 2]})
    assert cfg.inner.dx == 2.0 and isinstance(cfg.inner.dx, float)
    assert cfg.band == (0.0, 2.0)
    with pytest.raises(ConfigError, match="Outer.steps: expected an integer"):
        from_mapping(Outer, {"steps": 1.5})
    with pytest.raises(ConfigError, match="missing required key 'steps'"):
        from_mapping(Outer, {})


def test_dump_toml_round_trips_including_numpy_scalars():
    data = {"a": np.float64(0.25), "n": np.int64(3), "flag": np.bool_(True), "t": {"x": [1.0, 2.5], "s": 'q"'}}
    back = tomllib.loads(dump_toml(data))
    assert back == {"a": 0.25, "n": 3, "flag": True, "t": {"x": [1.0, 2.5], "s": 'q"'}}


def test_positive_returns_a_float_and_names_parameter_units_and_value():
    assert positive("[tank].length", np.float64(2), "m") == 2.0
    assert isinstance(positive("dt", 1, "s"), float)
    assert positive("[sph].dx", 0.0, "m", allow_zero=True) == 0.0
    with pytest.raises(ConfigError, match=r"^\[tank\].length: expected a positive finite number in m, got 0.0$"):
        positive("[tank].length", 0.0, "m")
    with pytest.raises(ConfigError, match=r"^x_focus: expected a non-negative finite number in m, got -1$"):
        positive("x_focus", -1, "m", allow_zero=True)
    for bad in (float("nan"), float("inf")):
        with pytest.raises(ConfigError, match="cfl: expected a positive finite number in -"):
            positive("cfl", bad)
    with pytest.raises(ConfigError, match=r"^dt: expected a number in s, got 'fast'$"):
        positive("dt", "fast", "s")


def test_choice_lists_the_allowed_values():
    assert choice("[signal].kind", "focused", ("focused", "irregular")) == "focused"
    with pytest.raises(ConfigError, match=r"^\[signal\].kind: expected one of focused, irregular, got 'regular'$"):
        choice("[signal].kind", "regular", ("focused", "irregular"))


def test_setting_override_reads_toml_values_and_names_a_bad_one():
    from wavebase.config import setting_override

    assert setting_override("sph.dx=0.05", "sph.dx=0.05") == ("sph.dx", 0.05)
    assert setting_override(" grid.name = 'x' ", "grid.dx=8000") == ("grid.name", "x")
    assert setting_override("signal.kind=focused", "sph.dx=0.05") == ("signal.kind", "focused")
    with pytest.raises(ConfigError, match="--set sph.dx: expected TABLE.KEY=VALUE, e.g. sph.dx=0.05"):
        setting_override("sph.dx", "sph.dx=0.05")


def test_progress_rate_is_simulated_seconds_per_wall_second_and_logs_are_sparse(monkeypatch, tmp_path):
    """Issue 14 item 10: one rate form everywhere (never tqdm's inverted s/it), and into a file
    the bar redraws at most every LOG_INTERVAL seconds."""
    import io

    from wavebase import progress as pg

    monkeypatch.setenv("WAVECHAIN_PROGRESS", "1")
    log = io.StringIO()
    bar = pg.progress(14.0, "sph", unit="s", file=log)
    assert "rate_noinv_fmt" in bar.bar_format and bar.unit == "sim-s" and bar.mininterval == pg.LOG_INTERVAL
    bar.update(0.5)
    bar.close()
    assert "sim-s/s" in log.getvalue() and "s/sim-s" not in log.getvalue()
    steps = pg.progress(10, "chain", unit="stage", file=log)
    assert steps.unit == "stage" and steps.mininterval == pg.LOG_INTERVAL
    steps.close()


def test_within_names_the_setting_and_its_range():
    assert within("[physics] rho_air", 1.28, 0.5, 2.0, "an air density") == 1.28
    assert within("x", 2.0, 0.5, 2.0, "r") == 2.0 and within("x", 0.5, 0.5, 2.0, "r") == 0.5
    with pytest.raises(ConfigError, match=r"^\[physics\] rho_air: expected an air density, got 1280.0$"):
        within("[physics] rho_air", 1280.0, 0.5, 2.0, "an air density")
    with pytest.raises(ConfigError, match=r"dlat: expected 0 < dlat <= 5, got 0.0"):
        within("dlat", 0.0, 0.0, 5.0, "0 < dlat <= 5", low_open=True)
    with pytest.raises(ConfigError, match="got 'big'"):
        within("x", "big", 0.0, 1.0, "a number")
