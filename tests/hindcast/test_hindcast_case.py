"""The hindcast case file: schema, strictness, resolved defaults, overrides."""

import tomllib
from pathlib import Path

import pytest

from hindcast.case import apply_overrides, case_from_mapping, dump_case, load_hindcast_case, parse_duration
from wavebase.config import load_toml
from wavebase.errors import ConfigError

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sicily_storm" / "case.toml"


def sample_data():
    return load_toml(SAMPLE)


def build(data):
    return case_from_mapping(data, SAMPLE.parent, "case.toml")


def test_sample_case_resolves_every_default_and_round_trips():
    case = load_hindcast_case(SAMPLE)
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
    assert resolved["physics"]["quadruplets"]["kind"] == "dia" and resolved["numerics"]["max_cfl"] == 20.0
    assert resolved["boundary"]["sides"] == ["north", "south", "east", "west"]
    assert resolved["boundary"]["segments"] == []
    # boundary segments (lists of [lon, lat] points) round-trip too
    segmented = load_hindcast_case(SAMPLE, {"boundary.sides": [], "boundary.segments": [[[11.5, 36.6], [11.5, 37.2]]]})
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
    ("physics", "wind", "janssen", "expected one of komen, yan, st6, none"),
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


def test_physics_term_tables_set_each_constant_of_the_term():
    from hindcast.sources import Ardhuin2010Swell, Donelan2006, Rogers2012, Westhuysen2007

    data = sample_data()
    data["physics"].update(wind="yan", whitecapping={"kind": "westhuysen", "cds": 4.5e-5, "br": 1.9e-3},
                           quadruplets={"kind": "dia", "lambda": 0.24, "ursell_limit": "none"})
    case = build(data)
    terms = case.physics.source_terms()
    assert terms.whitecapping == Westhuysen2007(cds=4.5e-5, br=1.9e-3)
    assert terms.quadruplets.lambda_ == 0.24 and terms.quadruplets.ursell_limit is None
    # the shorthands of the first case files land in the slot's table, and nowhere else
    assert terms.wind.linear_growth is True and terms.breaking.gamma == 0.73 and terms.friction.cb == 0.038
    resolved = tomllib.loads(dump_case(case))["physics"]
    assert resolved["whitecapping"] == {"kind": "westhuysen", "cds": 4.5e-5, "br": 1.9e-3, "cds_komen": 3.0e-5,
                                        "stpm": 3.02e-3, "tail_power": 4.0}
    assert "breaking_gamma" not in resolved and resolved["breaking"]["gamma"] == 0.73
    assert case_from_mapping(tomllib.loads(dump_case(case)), "/", "resolved") == case
    # GEN3 ST6 with its swell dissipation; SWAN's AGROW is the wind table's linear_growth
    data = sample_data()
    data["physics"].update(wind={"kind": "st6", "windscaling": 28.0}, whitecapping="st6", swell="ardhuin",
                           linear_growth=False)
    terms = build(data).physics.source_terms()
    assert terms.wind == Donelan2006(windscaling=28.0) and terms.whitecapping == Rogers2012()
    assert terms.swell == Ardhuin2010Swell()
    # SWAN's limiter: a table of its own too, and the old switch still reads
    data = sample_data()
    data["physics"]["limiter"] = {"kind": "swan", "fraction": 0.2}
    assert build(data).physics.source_terms().limiter.fraction == 0.2
    data["physics"]["limiter"] = False
    assert build(data).physics.source_terms().limiter is None
    with pytest.raises(ConfigError, match=r"\[physics.limiter\] ActionLimiter.fraction: expected a positive"):
        data["physics"]["limiter"] = {"kind": "swan", "fraction": 0.0}
        build(data)


@pytest.mark.parametrize("physics, message", [
    ({"whitecapping": {"cds": 1e-5}}, r"\[physics.whitecapping\]: missing key 'kind'"),
    ({"whitecapping": {"kind": "komen", "cds2": 1e-5}},
     r"\[physics.whitecapping\]: unknown constant\(s\) cds2 of Komen1984Whitecapping .*valid: cds, delta"),
    ({"whitecapping": {"kind": "komen", "cds": -1.0}},
     r"\[physics.whitecapping\] Komen1984Whitecapping.cds: expected a coefficient >= 0, got -1.0"),
    ({"whitecapping": {"kind": "komen", "cds": "big"}}, r"\[physics.whitecapping\] cds: expected a number"),
    ({"whitecapping": {"kind": "komen", "cds": "none"}},
     r"\[physics.whitecapping\] cds: expected a number, got 'none'"),
    ({"quadruplets": {"kind": "dia", "ursell_limit": "off"}},
     r"\[physics.quadruplets\] ursell_limit: expected a number or 'none', got 'off'"),
    ({"breaking": {"kind": "battjes_janssen", "gamma": 0.6}, "breaking_gamma": 0.73},
     r"\[physics\] breaking_gamma = 0.73 and \[physics.breaking\] gamma = 0.6 disagree"),
    ({"friction": {"kind": "none", "cb": 0.067}}, r"kind = 'none' takes no constants"),
    ({"breaking": {"kind": "battjes_janssen", "hs_max_ratio": -2.0}},
     r"\[physics.breaking\] BattjesJanssen1978.hs_max_ratio: expected a positive ratio"),
    ({"wind": "st6", "whitecapping": "komen"}, "wind = 'st6' and whitecapping = 'st6' go together"),
    ({"wind": "st6", "whitecapping": "st6"}, "needs a swell dissipation: set swell = 'ardhuin'"),
    ({"swell": {"kind": "ardhuin", "cdsv": -1.0}}, r"\[physics.swell\] Ardhuin2010Swell.cdsv"),
    ({"quadruplets": {"kind": "dia", "implicit": 2}}, r"\[physics.quadruplets\] implicit: expected a string"),
])
def test_bad_physics_tables_are_one_line_errors(physics, message):
    data = sample_data()
    data["physics"].update(physics)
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
    with pytest.raises(ConfigError, match=r"or physics.SLOT.CONSTANT=VALUE"):
        apply_overrides(sample_data(), {"grid.dx.x": 1.0})
    # one constant of a term, whether the slot was a name or a table
    terms = build(apply_overrides(sample_data(), {"physics.whitecapping.cds": 3e-5, "physics.limiter.fraction": 0.2,
                                                  "physics.quadruplets.lambda": 0.24})).physics.source_terms()
    assert terms.whitecapping.cds == 3e-5 and terms.limiter.fraction == 0.2 and terms.quadruplets.lambda_ == 0.24
    # SWAN's own energy cap (H_s <= 2 gamma d) instead of the default gamma d
    swan_cap = build(apply_overrides(sample_data(), {"physics.breaking.hs_max_ratio": 2.0})).physics.source_terms()
    assert swan_cap.breaking.hs_max_ratio == 2.0 and terms.breaking.hs_max_ratio == 1.0
    with pytest.raises(ConfigError, match=r"\[physics.whitecapping\]: unknown constant\(s\) cdz"):
        build(apply_overrides(sample_data(), {"physics.whitecapping.cdz": 3e-5}))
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
