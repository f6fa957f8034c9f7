"""The hindcast case file: schema, strictness, resolved defaults, overrides."""

import tomllib
from pathlib import Path

import pytest

from hindcast.case import apply_overrides, case_from_mapping, dump_case, load_case, parse_duration
from wavebase.config import load_toml
from wavebase.errors import ConfigError

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sicily_storm" / "case.toml"


def sample_data():
    return load_toml(SAMPLE)


def build(data):
    return case_from_mapping(data, SAMPLE.parent, "case.toml")


def test_sample_case_resolves_every_default_and_round_trips():
    case = load_case(SAMPLE)
    assert case.name == "sicily_storm" and case.period.nsteps == 144
    assert Path(case.files.wind).is_absolute() and Path(case.files.wind).is_file()
    text = dump_case(case)
    again = case_from_mapping(tomllib.loads(text), "/", "resolved")
    assert again == case
    # a minimal case gets every default written out
    data = {k: sample_data()[k] for k in ("case", "files", "region", "period")}
    data["period"] = {"start": "2019-11-12T00:00:00", "end": "2019-11-12T06:00:00"}
    data["files"] = {"wind": "era5_wind.nc", "bathymetry": "emodnet_dtm.nc", "boundary": "era5_waves.nc"}
    minimal = build(data)
    resolved = tomllib.loads(dump_case(minimal))
    assert resolved["grid"]["dy"] == resolved["grid"]["dx"] == 1000.0
    assert resolved["period"]["output_interval"] == 3600.0 and resolved["period"]["restart_interval"] == 21600.0
    assert resolved["physics"]["quadruplets"] == "dia" and resolved["numerics"]["max_cfl"] == 20.0
    assert resolved["boundary"]["sides"] == ["north", "south", "east", "west"]
    assert resolved["boundary"]["segments"] == []
    # boundary segments (lists of [lon, lat] points) round-trip too
    segmented = load_case(SAMPLE, {"boundary.sides": [], "boundary.segments": [[[11.5, 36.6], [11.5, 37.2]]]})
    assert case_from_mapping(tomllib.loads(dump_case(segmented)), "/", "resolved") == segmented
    assert segmented.boundary.segments == (((11.5, 36.6), (11.5, 37.2)),)


@pytest.mark.parametrize("table, key", [("grid", "dxx"), ("physics", "whitecaping"), ("period", "stop")])
def test_unknown_keys_are_errors_naming_the_key_and_the_valid_ones(table, key):
    data = sample_data()
    data[table][key] = 1.0
    with pytest.raises(ConfigError, match=rf"unknown key\(s\) {key}; valid keys are .*"):
        build(data)


def test_unknown_table_and_missing_period():
    data = sample_data()
    data["gird"] = {"dx": 1.0}
    with pytest.raises(ConfigError, match="unknown key.*gird"):
        build(data)
    data = sample_data()
    del data["period"]
    with pytest.raises(ConfigError, match=r"missing required table \[period\]"):
        build(data)


@pytest.mark.parametrize("table, key, value, message", [
    ("grid", "node_on", "NOWHERE", "no output point named 'NOWHERE'"),
    ("grid", "dx", -5.0, r"\[grid\] dx: expected a positive finite number in m, got -5.0"),
    ("grid", "depth", "median", "expected 'sample' or 'mean'"),
    ("grid", "kind", "curvy", r"\[grid\] kind: expected one of projected, spherical"),
    ("spectral", "nfreq", 2, "at least 3"),
    ("period", "end", "2019-11-11T00:00:00", "expected a time after start"),
    ("period", "output_interval", 1000.0, "not a multiple of the timestep"),
    ("period", "start", "yesterday", "expected an ISO 8601 UTC time"),
    ("physics", "triads", True, "not implemented"),
    ("physics", "wind", "janssen", "expected one of komen, yan, none"),
    ("physics", "whitecapping", "westhuysen", "whitecapping = 'westhuysen' needs wind = 'yan'"),
    ("physics", "rho_air", 1225.0, r"\[physics\] rho_air: expected an air density in kg/m3 between 0.5 and 2"),
    ("physics", "rho_water", 1.025, r"\[physics\] rho_water: expected a water density in kg/m3"),
    ("numerics", "refraction", "split", "expected one of coupled, fractional"),
    ("boundary", "sides", ["north", "up"], "expected distinct names"),
    ("boundary", "dspr", 90.0, r"in \(0, 81\) deg"),
    ("files", "wind", "missing.nc", "file not found"),
    ("region", "lon_max", 373.4, r"expected -180 <= lon_min < lon_max <= 360 \(deg\), got 11.8, 373.4"),
])
def test_bad_values_are_one_line_errors(table, key, value, message):
    data = sample_data()
    data[table][key] = value
    with pytest.raises(ConfigError, match=message) as info:
        build(data)
    assert "\n" not in str(info.value)


def test_point_outside_region_and_wrong_types():
    data = sample_data()
    data["output"]["points"][0]["lon"] = 15.0
    with pytest.raises(ConfigError, match="MAZARA: lon 15.0, lat 37.518 lies outside the region"):
        build(data)
    data = sample_data()
    data["spectral"]["ndir"] = "36"
    with pytest.raises(ConfigError, match="ndir: expected an integer"):
        build(data)


def test_overrides_and_durations():
    data = apply_overrides(sample_data(), {"grid.dx": 8000.0, "period.end": "2019-11-12T03:00:00"})
    case = build(data)
    assert case.grid.dx == 8000.0 and case.period.nsteps == 18
    with pytest.raises(ConfigError, match="expected TABLE.KEY=VALUE"):
        apply_overrides(sample_data(), {"dx": 1.0})
    assert parse_duration("31d", "--windows") == 31 * 86400.0
    assert parse_duration("6h", "--spinup") == 21600.0 and parse_duration("90m", "x") == 5400.0
    assert parse_duration("600", "x") == 600.0
    with pytest.raises(ConfigError, match="--windows: expected a duration"):
        parse_duration("a week", "--windows")


def test_hot_start_default_is_every_six_hours_in_whole_timesteps():
    """Issue 17, item 4: a hot start is the whole spectral state; not rewritten every output."""
    from hindcast.case import Period

    assert Period("2019-11-12T00:00", "2019-11-13T00:00", timestep=600.0).restart_interval == 21600.0
    assert Period("2019-11-12T00:00", "2019-11-13T00:00", timestep=720.0,
                  output_interval=3600.0).restart_interval == 21600.0
    assert Period("2019-11-12T00:00", "2019-11-12T23:20", timestep=700.0,
                  output_interval=2800.0).restart_interval == 30 * 700.0
    assert Period("2019-11-12T00:00", "2019-11-13T00:00", timestep=600.0, restart_interval=1200.0).restart_interval \
        == 1200.0


def test_a_spherical_grid_needs_its_spacing_in_degrees():
    data = sample_data()
    data["grid"]["kind"] = "spherical"
    with pytest.raises(ConfigError, match=r"\[grid\] dlon: a spherical grid needs its longitude spacing in degrees"):
        build(data)
    data["grid"]["dlon"] = 0.02
    case = build(data)
    assert (case.grid.dlon, case.grid.dlat) == (0.02, 0.02)


def test_a_curvilinear_grid_needs_its_grid_file():
    data = sample_data()
    data["grid"]["kind"] = "curvilinear"
    with pytest.raises(ConfigError, match=r"\[files\] grid: \[grid\] kind = 'curvilinear' needs a grid file") as info:
        build(data)
    assert "\n" not in str(info.value)
    data["files"]["grid"] = "no_such_grid.nc"
    with pytest.raises(ConfigError, match=r"not found: .*no_such_grid\.nc"):
        build(data)
