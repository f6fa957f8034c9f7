"""The storm-hindcast case file (TOML): schema, validation, defaults and the resolved copy.

A case names the input files, the region and projection, the grid and spectral resolution,
the period, the open-boundary forcing, the physics and the output points. Each TOML table
maps onto a frozen dataclass through :func:`wavebase.config.from_mapping`, so an unknown
key or a wrong type is an error naming the key and listing the valid ones. Every default
is resolved at load time and :func:`dump_case` writes the case back with all of them
filled in (the ``case.toml`` of a run folder), file paths made absolute.

Units: SI (m, s, Hz); times UTC in ISO 8601; directions nautical degrees (coming from,
clockwise from true north). Example: ``data/sicily_storm/case.toml``.

Tables
------
``[case]`` name, description. ``[files]`` wind (ERA5 u10/v10), bathymetry (EMODnet DTM),
boundary (ERA5 swh/pp1d|mwp/mwd; "" = no boundary forcing), buoy (optional, for
``wavechain compare``), grid (the curvilinear grid file, netCDF: 2-D node ``lon``/``lat``
with CF standard names, optional ``mask`` (1 sea, 0 land) and ``depth`` (m, positive down),
used instead of the DTM where given); paths relative to the case file. ``[region]`` lon_min, lon_max,
lat_min, lat_max (deg). ``[grid]`` kind ("projected": regular in m in ``projection``, dx,
dy (m), over the region's projected box | "spherical": regular in lon/lat, dlon, dlat (deg),
inside the region's box, spherical metrics | "curvilinear": the nodes of ``[files] grid``,
metrics in ``projection``), node_on (an output point to put a node on, "" =
grid anchored at the region centre), depth ("sample"|"mean"), min_depth (m).
``[spectral]`` fmin, fmax (Hz), nfreq, ndir. ``[period]`` start, end, timestep (s), spinup
(s), output_interval (s), restart_interval (s; default 6 h). ``[boundary]`` source ("parametric": JONSWAP
from ERA5 wave parameters | "spectra": point spectra read by wavespectra ``read_<reader>`` |
"none"), reader, gamma, dspr (deg), land_fill ("nearest"), sides (whole edges forced; default all four),
segments (parts of edges forced, as SWAN's ``BOUNDSPEC SEGMENT XY``: a list of segments, each a list
of [lon, lat] points along one grid edge; ``sides = []`` with segments forces only those;
:func:`hindcast.boundary_spectra.segment_positions`). ``[physics]`` the source
terms, one per slot (wind, whitecapping, swell, quadruplets, breaking, friction): a name from
:data:`hindcast.sources.REGISTRY` (or "none"), or a table ``[physics.<slot>]`` with ``kind`` and
any constant the term documents (``[physics.whitecapping] kind = "westhuysen"``, ``cds = 5e-5``;
``DIA.lambda_`` is ``lambda``; "none" stands for an unset optional constant such as the DIA's
``ursell_limit``), checked by the term itself; the resolved case writes every constant out.
``limiter`` is SWAN's action limiter (``[physics.limiter] kind = "swan"``, ``fraction``,
``alpha_pm``, ``qb_threshold``; ``true``/``false`` as in the first case files).
SWAN 41.51's GEN3 KOMEN set is ``wind = "komen"``, ``whitecapping = "komen"``; GEN3 WESTHUYSEN
``wind = "yan"``, ``whitecapping = "westhuysen"``; GEN3 ST6 ``wind = "st6"``,
``whitecapping = "st6"``, ``swell = "ardhuin"`` (SSWELL ARDHUIN). ``linear_growth``,
``breaking_gamma`` and ``friction_cb`` are shorthands for the wind table's ``linear_growth``,
the breaking table's ``gamma`` and the friction table's ``cb`` (both may be given only with
the same value). Two defaults are not SWAN's: linear growth on (SWAN adds the Cavaleri &
Malanotte-Rizzoli term only with ``GEN3 ... AGROW``) and ``rho_air = 1.225`` kg/m3 (the ISA
sea-level value; SWAN uses 1.28); ``rho_water`` 1025 kg/m3 as SWAN. SWAN's exact set is
``linear_growth = false``, ``rho_air = 1.28``. ``[numerics]``
max_cfl, refraction ("coupled": solved inside the implicit sweeps, SWAN's scheme, the default |
"fractional": a separate step before them, exactly conservative each step).
``[[output.points]]`` name, lon, lat.
"""

from __future__ import annotations

import dataclasses
import datetime
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from hindcast.sources import REGISTRY
from wavebase.config import choice, dump_toml, from_mapping, load_toml, positive, within
from wavebase.errors import ConfigError
from wavebase.samples import resolve_input

__all__ = ["HindcastCase", "load_hindcast_case", "case_from_mapping", "dump_case", "apply_overrides", "parse_duration"]

SIDES = ("north", "south", "east", "west")


def _time(value: str, where: str) -> np.datetime64:
    try:
        return np.datetime64(value, "ns")
    except (ValueError, TypeError):
        raise ConfigError(f"{where}: expected an ISO 8601 UTC time like 2019-11-12T00:00:00, got {value!r}") from None


@dataclass(frozen=True)
class CaseInfo:
    name: str
    description: str = ""

    def __post_init__(self):
        if not self.name or any(c in self.name for c in "/\\ "):
            raise ConfigError(f"[case] name: expected a short name without spaces or slashes, got {self.name!r}")


@dataclass(frozen=True)
class Files:
    wind: str
    bathymetry: str
    boundary: str = ""
    buoy: str = ""
    grid: str = ""


@dataclass(frozen=True)
class Region:
    lon_min: float
    lon_max: float
    lat_min: float
    lat_max: float

    def __post_init__(self):
        if not (-180.0 <= self.lon_min < self.lon_max <= 360.0):
            raise ConfigError(f"[region] lon_min, lon_max: expected -180 <= lon_min < lon_max <= 360 (deg), got "
                              f"{self.lon_min}, {self.lon_max}")
        if not (-89.0 <= self.lat_min < self.lat_max <= 89.0):
            raise ConfigError(f"[region] lat_min, lat_max: expected -89 <= lat_min < lat_max <= 89 (deg), got "
                              f"{self.lat_min}, {self.lat_max}")


#: ``[grid] kind``: a regular grid in metres in ``projection`` covering the region's projected
#: box, a regular lon/lat grid in degrees (``dlon``, ``dlat``) inside the region's box, with
#: spherical metrics (SWAN ``CGRID ... SPHERICAL``), or the nodes of ``[files] grid``
#: (SWAN ``CGRID CURVILINEAR``; metrics in ``projection``).
GRID_KINDS = ("projected", "spherical", "curvilinear")


@dataclass(frozen=True)
class GridConfig:
    kind: str = "projected"
    projection: str = "EPSG:3857"
    dx: float = 1000.0
    dy: float = 0.0  # 0 = same as dx (resolved on load)
    dlon: float = 0.0
    dlat: float = 0.0  # 0 = same as dlon (resolved on load)
    node_on: str = ""
    depth: str = "sample"
    min_depth: float = 0.5

    def __post_init__(self):
        choice("[grid] kind", self.kind, GRID_KINDS)
        positive("[grid] dx", self.dx, "m")
        if self.dy == 0.0:
            object.__setattr__(self, "dy", float(self.dx))
        positive("[grid] dy", self.dy, "m")
        if self.kind == "spherical":
            if not (isinstance(self.dlon, (int, float)) and 0.0 < self.dlon <= 5.0):
                raise ConfigError(f"[grid] dlon: a spherical grid needs its longitude spacing in degrees, "
                                  f"0 < dlon <= 5, got {self.dlon!r}")
            if self.dlat == 0.0:
                object.__setattr__(self, "dlat", float(self.dlon))
            within("[grid] dlat", self.dlat, 0.0, 5.0, "the latitude spacing in degrees, 0 < dlat <= 5", low_open=True)
        if self.depth not in ("sample", "mean"):
            raise ConfigError(f"[grid] depth: expected 'sample' or 'mean', got {self.depth!r}")
        if not self.min_depth >= 0:
            raise ConfigError(f"[grid] min_depth: expected >= 0 m, got {self.min_depth}")


@dataclass(frozen=True)
class SpectralConfig:
    fmin: float = 0.04
    fmax: float = 1.0
    nfreq: int = 30
    ndir: int = 36

    def __post_init__(self):
        if not (0 < self.fmin < self.fmax):
            raise ConfigError(f"[spectral] fmin, fmax: expected 0 < fmin < fmax (Hz), got {self.fmin}, {self.fmax}")
        if self.nfreq < 3 or self.ndir < 3:
            raise ConfigError(f"[spectral] nfreq, ndir: expected at least 3 each, got {self.nfreq}, {self.ndir}")


DEFAULT_RESTART_INTERVAL = 6 * 3600.0  # s of model time between hot starts unless [period] says


@dataclass(frozen=True)
class Period:
    start: str
    end: str
    timestep: float = 600.0
    spinup: float = 0.0
    output_interval: float = 3600.0
    restart_interval: float = 0.0  # 0 = every 6 h of model time (whole timesteps; resolved on load)

    def __post_init__(self):
        t0, t1 = _time(self.start, "[period] start"), _time(self.end, "[period] end")
        if t1 <= t0:
            raise ConfigError(f"[period] end: expected a time after start {self.start}, got {self.end}")
        object.__setattr__(self, "start", str(t0)[:19])
        object.__setattr__(self, "end", str(t1)[:19])
        positive("[period] timestep", self.timestep, "s")
        positive("[period] output_interval", self.output_interval, "s")
        if self.restart_interval == 0.0:  # a hot start is the whole spectral state: not every output
            steps = max(int(DEFAULT_RESTART_INTERVAL // self.timestep), 1)
            object.__setattr__(self, "restart_interval", float(steps * self.timestep))
        positive("[period] restart_interval", self.restart_interval, "s")
        if not self.spinup >= 0:
            raise ConfigError(f"[period] spinup: expected >= 0 s, got {self.spinup}")
        for name in ("output_interval", "restart_interval"):
            n = getattr(self, name) / self.timestep
            if abs(n - round(n)) > 1e-9 or round(n) < 1:
                raise ConfigError(f"[period] {name}: {getattr(self, name)} s is not a multiple of the "
                                  f"timestep {self.timestep} s")
        n = self.duration / self.timestep
        if abs(n - round(n)) > 1e-9:
            raise ConfigError(f"[period] end: the period ({self.duration} s) is not a whole number of "
                              f"timesteps of {self.timestep} s")

    @property
    def t0(self) -> np.datetime64:
        return np.datetime64(self.start, "ns")

    @property
    def t1(self) -> np.datetime64:
        return np.datetime64(self.end, "ns")

    @property
    def duration(self) -> float:
        return float((self.t1 - self.t0) / np.timedelta64(1, "s"))

    @property
    def nsteps(self) -> int:
        return int(round(self.duration / self.timestep))


@dataclass(frozen=True)
class BoundaryConfig:
    source: str = "parametric"
    reader: str = "netcdf"
    gamma: float = 3.3
    dspr: float = 30.0
    land_fill: str = "nearest"
    sides: tuple[str, ...] = SIDES
    segments: tuple[tuple[tuple[float, float], ...], ...] = ()

    def __post_init__(self):
        if self.source not in ("parametric", "spectra", "none"):
            raise ConfigError(f"[boundary] source: expected 'parametric' (ERA5 swh/pp1d/mwd), 'spectra' "
                              f"(point spectra, wavespectra reader [boundary] reader) or 'none', got {self.source!r}")
        if not self.gamma >= 1.0:
            raise ConfigError(f"[boundary] gamma: expected a JONSWAP peak enhancement >= 1, got {self.gamma}")
        if not (0.0 < self.dspr < 81.0):
            raise ConfigError(f"[boundary] dspr: expected a directional spread in (0, 81) deg, got {self.dspr}")
        if self.land_fill != "nearest":
            raise ConfigError(f"[boundary] land_fill: only 'nearest' is implemented, got {self.land_fill!r}")
        bad = [s for s in self.sides if s not in SIDES]
        if bad or len(set(self.sides)) != len(self.sides):
            raise ConfigError(f"[boundary] sides: expected distinct names from {', '.join(SIDES)}, "
                              f"got {list(self.sides)}")
        for k, points in enumerate(self.segments):
            if len(points) < 2:
                raise ConfigError(f"[boundary] segments[{k}]: expected at least two [lon, lat] points (degrees), "
                                  f"got {[list(p) for p in points]}")
            for m, (lon, lat) in enumerate(points):
                if not (-180.0 <= lon <= 360.0 and -90.0 <= lat <= 90.0):
                    raise ConfigError(f"[boundary] segments[{k}][{m}]: expected [lon, lat] in degrees "
                                      f"(lon -180..360, lat -90..90), got [{lon}, {lat}]")


def _term_names(slot):
    return tuple(REGISTRY[slot]) + ("none",)


#: The source-term slots of ``[physics]``, in :class:`hindcast.sources.SourceTerms`' order.
TERM_SLOTS = ("wind", "whitecapping", "swell", "quadruplets", "breaking", "friction")

#: ``[physics]`` keys that set one constant of a slot's term (slot, constant): kept from the
#: first case files; a ``[physics.<slot>]`` table may give the same constant, not another value.
SHORTHANDS = {"linear_growth": ("wind", "linear_growth"), "breaking_gamma": ("breaking", "gamma"),
              "friction_cb": ("friction", "cb")}

#: Term constants whose name is a Python keyword get a trailing underscore (``DIA.lambda_``).
_RESERVED = {"lambda_": "lambda"}


def _constant_key(field_name: str) -> str:
    return _RESERVED.get(field_name, field_name)


def _check_constant(where: str, value, default, optional: bool):
    """A TOML value for a term constant whose default is ``default`` (type check only; the
    term checks the range). ``"none"`` stands for Python's None, which TOML cannot write,
    where the constant may be None (``optional``)."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if isinstance(default, str):
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    if value == "none" and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        expected = "a number or 'none'" if optional else "a number"
        raise ConfigError(f"{where}: expected {expected}, got {value!r}")
    return float(value)


def _term_spec(slot: str, value, shorthand: dict) -> dict | str:
    """Resolve a slot's ``[physics]`` entry (a kind name, or a table with ``kind`` and the
    term's constants) into ``{"kind": name, constant: value, ...}`` with every constant of the
    term filled in, validated by the term itself; "none" stays "none"."""
    where = f"[physics.{slot}]"
    if isinstance(value, str):
        table = {"kind": value}
    else:
        table = dict(value)
        if "kind" not in table:
            raise ConfigError(f"{where}: missing key 'kind' (one of {', '.join(_term_names(slot))})")
    kind = choice(f"{where} kind" if not isinstance(value, str) else f"[physics] {slot}", table.pop("kind"),
                  _term_names(slot))
    if kind == "none":
        if table:
            raise ConfigError(f"{where}: kind = 'none' takes no constants, got {', '.join(sorted(table))}")
        return "none"
    cls = REGISTRY[slot][kind]
    fields = {_constant_key(f.name): f for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise ConfigError(f"{where}: unknown constant(s) {', '.join(unknown)} of {cls.__name__} (kind = {kind!r}); "
                          f"valid: {', '.join(sorted(fields))}")
    params = {}
    for key, value in table.items():
        f = fields[key]
        params[f.name] = _check_constant(f"{where} {key}", value, f.default, "None" in str(f.type))
    for key, (name, value) in shorthand.items():
        if name not in fields:
            continue
        if name in table and params[fields[name].name] != value:
            raise ConfigError(f"[physics] {key} = {value!r} and {where} {name} = {table[name]!r} disagree; "
                              f"give the constant in one place")
        params[fields[name].name] = value
    try:
        term = cls(**params)
    except ConfigError as exc:
        raise ConfigError(f"{where} {exc}") from None
    spec = {"kind": kind}
    for f in dataclasses.fields(term):
        v = getattr(term, f.name)
        spec[_constant_key(f.name)] = "none" if v is None else v
    return spec


@dataclass(frozen=True)
class PhysicsConfig:
    wind: str | dict = "komen"
    linear_growth: bool | None = None
    whitecapping: str | dict = "komen"
    swell: str | dict = "none"
    quadruplets: str | dict = "dia"
    breaking: str | dict = "battjes_janssen"
    breaking_gamma: float | None = None
    friction: str | dict = "jonswap"
    friction_cb: float | None = None
    limiter: bool | str | dict = True
    triads: bool = False
    refraction: bool = True
    initial: str = "default"
    rho_air: float = 1.225
    rho_water: float = 1025.0

    def __post_init__(self):
        # linear growth on unless said otherwise: the project's default (SWAN: only with AGROW)
        shorthands = {"linear_growth": True if self.linear_growth is None else self.linear_growth,
                      "breaking_gamma": self.breaking_gamma, "friction_cb": self.friction_cb}
        for key in ("breaking_gamma", "friction_cb"):
            if shorthands[key] is not None:
                positive(f"[physics] {key}", shorthands[key], "m2 s-3" if key == "friction_cb" else "-")
        for slot in TERM_SLOTS:
            given = {key: (SHORTHANDS[key][1], value) for key, value in shorthands.items()
                     if SHORTHANDS[key][0] == slot and value is not None}
            object.__setattr__(self, slot, _term_spec(slot, getattr(self, slot), given))
        if isinstance(self.limiter, bool):  # the first case files' switch: SWAN's limiter or none
            object.__setattr__(self, "limiter", "swan" if self.limiter else "none")
        object.__setattr__(self, "limiter", _term_spec("limiter", self.limiter, {}))
        for key in SHORTHANDS:  # now held by the slot's table: one place
            object.__setattr__(self, key, None)
        if self.triads:
            raise ConfigError("[physics] triads: triad interactions are not implemented; set triads = false")
        wind, whitecapping = self.kind("wind"), self.kind("whitecapping")
        if whitecapping == "westhuysen" and wind not in ("yan", "none"):
            raise ConfigError(f"[physics] whitecapping = 'westhuysen' needs wind = 'yan' (SWAN GEN3 WESTHUYSEN: "
                              f"the saturation-based whitecapping was fitted with that input), "
                              f"got wind = {wind!r}")
        if "none" not in (wind, whitecapping) and (wind == "st6") != (whitecapping == "st6"):
            raise ConfigError(f"[physics] wind = 'st6' and whitecapping = 'st6' go together (SWAN GEN3 ST6: "
                              f"calibrated as a pair), got wind = {wind!r}, whitecapping = {whitecapping!r}")
        if whitecapping == "st6" and self.kind("swell") == "none":
            raise ConfigError("[physics] whitecapping = 'st6' needs a swell dissipation: set swell = 'ardhuin' "
                              "(SWAN: SSWELL ARDHUIN goes with GEN3 ST6)")
        if self.initial not in ("default", "zero"):
            raise ConfigError(f"[physics] initial: expected 'default' (SWAN INITIAL DEFAULT, local-wind "
                              f"JONSWAP) or 'zero', got {self.initial!r}")
        # air 0.5-2 and water 900-1100 kg/m3 cover every sea and climate; outside is a unit slip
        within("[physics] rho_air", self.rho_air, 0.5, 2.0,
               "an air density in kg/m3 between 0.5 and 2 (SWAN 1.28, ISA sea level 1.225)")
        within("[physics] rho_water", self.rho_water, 900.0, 1100.0,
               "a water density in kg/m3 between 900 and 1100 (SWAN 1025)")

    def kind(self, slot: str) -> str:
        """The term name of ``slot`` ("none" when off)."""
        spec = getattr(self, slot)
        return spec if isinstance(spec, str) else spec["kind"]

    def term(self, slot: str):
        """The source term of ``slot`` built from its resolved table (None when off)."""
        spec = getattr(self, slot)
        if spec == "none":
            return None
        cls = REGISTRY[slot][spec["kind"]]
        names = {_constant_key(f.name): f.name for f in dataclasses.fields(cls)}
        return cls(**{names[k]: (None if v == "none" else v) for k, v in spec.items() if k != "kind"})

    def source_terms(self):
        """The :class:`hindcast.sources.SourceTerms` of these switches (None if all off)."""
        from hindcast.sources import SourceTerms

        kw = {slot: self.term(slot) for slot in (*TERM_SLOTS, "limiter")}
        if all(v is None for v in kw.values()):
            return None
        return SourceTerms(**kw)


#: ``[numerics] refraction`` choices (see :class:`hindcast.simulation.Simulation`'s ``coupled``).
REFRACTION_SCHEMES = ("coupled", "fractional")


@dataclass(frozen=True)
class NumericsConfig:
    max_cfl: float = 20.0
    refraction: str = "coupled"

    def __post_init__(self):
        positive("[numerics] max_cfl", self.max_cfl, "-")
        choice("[numerics] refraction", self.refraction, REFRACTION_SCHEMES)


@dataclass(frozen=True)
class OutputPoint:
    name: str
    lon: float
    lat: float


@dataclass(frozen=True)
class OutputConfig:
    points: tuple[OutputPoint, ...] = ()

    def __post_init__(self):
        names = [p.name for p in self.points]
        if len(set(names)) != len(names):
            raise ConfigError(f"[[output.points]] name: expected distinct names, got {names}")


@dataclass(frozen=True)
class HindcastCase:
    """A resolved hindcast case (every default filled in, paths absolute)."""

    case: CaseInfo
    files: Files
    region: Region
    grid: GridConfig = field(default_factory=GridConfig)
    spectral: SpectralConfig = field(default_factory=SpectralConfig)
    period: Period = None  # required; checked in case_from_mapping
    boundary: BoundaryConfig = field(default_factory=BoundaryConfig)
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    numerics: NumericsConfig = field(default_factory=NumericsConfig)
    output: OutputConfig = field(default_factory=OutputConfig)

    @property
    def name(self) -> str:
        return self.case.name

    def point(self, name: str) -> OutputPoint:
        for p in self.output.points:
            if p.name == name:
                return p
        raise ConfigError(f"no output point named {name!r}; the case has "
                          f"{', '.join(p.name for p in self.output.points) or 'none'}")


def case_from_mapping(data: Mapping[str, Any], base_dir: str | Path = ".", source: str = "case") -> HindcastCase:
    """Build a :class:`HindcastCase` from a TOML mapping; relative file paths are taken from ``base_dir``.

    Raises
    ------
    ConfigError
        Unknown tables or keys (named, with the valid ones listed), wrong types, values out
        of range, a missing required table, a ``node_on`` that names no output point, or a
        grid node spacing that does not fit the region.
    """
    if "period" not in data:
        raise ConfigError(f"{source}: missing required table [period]")
    if isinstance(data["period"], Mapping):  # TOML local date-times (unquoted) -> ISO text
        period = dict(data["period"])
        for key in ("start", "end"):
            if isinstance(period.get(key), (datetime.datetime, datetime.date)):
                if getattr(period[key], "tzinfo", None) is not None:
                    period[key] = period[key].astimezone(datetime.timezone.utc).replace(tzinfo=None)
                period[key] = period[key].isoformat()
        data = {**data, "period": period}
    case = from_mapping(HindcastCase, data, source)
    base = Path(base_dir).resolve()
    files = {}
    for f in dataclasses.fields(Files):
        value = getattr(case.files, f.name)
        files[f.name] = "" if value == "" else str((base / value).resolve()) if not Path(value).is_absolute() else value
    case = dataclasses.replace(case, files=Files(**files))
    for name in ("wind", "bathymetry"):
        if not Path(getattr(case.files, name)).is_file():
            raise ConfigError(f"{source} [files] {name}: file not found: {getattr(case.files, name)}")
    if case.grid.kind == "curvilinear" and not Path(case.files.grid or ".").is_file():
        raise ConfigError(f"{source} [files] grid: [grid] kind = 'curvilinear' needs a grid file (netCDF, 2-D "
                          f"node lon/lat), not found: {case.files.grid!r}")
    if case.boundary.source != "none" and case.files.boundary == "":
        raise ConfigError(f"{source} [boundary] source = {case.boundary.source!r} needs [files] boundary "
                          "(ERA5 swh/pp1d/mwd, or point spectra); or set source = 'none'")
    if case.grid.node_on:
        case.point(case.grid.node_on)
    r = case.region
    for p in case.output.points:
        if not (r.lon_min <= p.lon <= r.lon_max and r.lat_min <= p.lat <= r.lat_max):
            raise ConfigError(f"{source} [[output.points]] {p.name}: lon {p.lon}, lat {p.lat} lies outside "
                              f"the region lon {r.lon_min}..{r.lon_max}, lat {r.lat_min}..{r.lat_max}")
    return case


def load_hindcast_case(path: str | Path, overrides: Mapping[str, Any] | None = None) -> HindcastCase:
    """Read and validate a case file; ``overrides`` (``{"grid.dx": 8000.0}``) replace keys first.
    A path that names no file may name a shipped sample (:func:`wavebase.samples.resolve_input`)."""
    path = resolve_input(path, folder=".")
    data = load_toml(path)
    if overrides:
        data = apply_overrides(data, overrides)
    return case_from_mapping(data, path.parent, str(path))


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any]) -> dict:
    """A copy of a case mapping with ``"table.key": value`` entries replaced, or
    ``"physics.<slot>.constant": value`` for one constant of a source term (the slot's name
    becomes ``{kind = name}`` first, so ``physics.whitecapping.cds=3e-5`` works either way)."""
    out = {k: (dict(v) if isinstance(v, Mapping) else v) for k, v in data.items()}
    for key, value in overrides.items():
        parts = key.split(".")
        if len(parts) == 3 and parts[0] == "physics" and parts[1] in (*TERM_SLOTS, "limiter"):
            table, slot, name = parts
            physics = out.setdefault(table, {})
            term = physics.get(slot, PhysicsConfig.__dataclass_fields__[slot].default)
            if isinstance(term, bool):  # the limiter's old switch
                term = "swan" if term else "none"
            physics[slot] = {"kind": term} if isinstance(term, str) else dict(term)
            physics[slot][name] = value
            continue
        if len(parts) != 2:
            raise ConfigError(f"--set {key}: expected TABLE.KEY=VALUE (e.g. grid.dx=8000) or "
                              f"physics.SLOT.CONSTANT=VALUE (e.g. physics.whitecapping.cds=3e-5)")
        table, name = parts
        out.setdefault(table, {})
        if not isinstance(out[table], dict):
            raise ConfigError(f"--set {key}: [{table}] is not a table")
        out[table][name] = value
    return out


def case_to_mapping(case: HindcastCase) -> dict:
    """The case as a plain nested dict (points as a list of tables)."""
    data = dataclasses.asdict(case)
    data["boundary"]["sides"] = list(data["boundary"]["sides"])
    data["boundary"]["segments"] = [[list(p) for p in seg] for seg in data["boundary"]["segments"]]
    return data


def dump_case(case: HindcastCase) -> str:
    """TOML text of the resolved case, every default written out, loadable by :func:`load_hindcast_case`."""
    data = case_to_mapping(case)
    points = data.pop("output")["points"]
    text = "# Resolved wavechain hindcast case: every default filled in, paths absolute.\n"
    text += dump_toml(data)
    for p in points:
        text += "\n[[output.points]]\n" + dump_toml(p)
    return text


def parse_duration(text: str, option: str, bare_unit: str = "s") -> float:
    """'31d', '12h', '90m', '600s' or a plain number in ``bare_unit`` -> seconds.

    ``bare_unit`` is "s" (default) or "h": the command-line options ``--windows`` and
    ``--spinup`` of ``wavechain hindcast`` and ``wavechain compare`` read a plain number
    as hours, so ``--spinup 10``, ``--spinup 10h`` and ``--spinup 36000s`` agree."""
    units = {"d": 86400.0, "h": 3600.0, "m": 60.0, "s": 1.0}
    s = str(text).strip().lower()
    names = {"s": "seconds", "h": "hours"}
    try:
        value = float(s[:-1]) * units[s[-1]] if s and s[-1] in units else float(s) * units[bare_unit]
    except ValueError:
        raise ConfigError(f"{option}: expected a duration like 2d, 12h, 30m, 600s or a plain number of "
                          f"{names.get(bare_unit, bare_unit)}, got {text!r}") from None
    if not (np.isfinite(value) and value >= 0):
        raise ConfigError(f"{option}: expected a duration >= 0, got {text!r}")
    return value
