"""The chain file of ``wavechain run``: its schema, how it is read, and the resolved copy.

A chain file (TOML; default ``data/chain.toml``, the sample storm) has one table per stage,
every key optional with the default given in the table's class, an unknown table or key an
error naming the valid ones: ``[chain]`` (:class:`ChainInfo`), ``[hindcast]``
(:class:`HindcastStage`), ``[sea_state]`` (:class:`SeaStateStage`), ``[scale]``
(:class:`ScaleStage`), ``[signal]`` (:class:`SignalStage`), ``[deck]`` (:class:`DeckStage`),
``[sph]`` (:class:`SphStage`). Relative paths are resolved from the chain file's folder;
``--set TABLE.KEY=VALUE`` overrides one key (:func:`load_chain`).

The resolved chain file (every parameter, absolute paths, the software version;
:func:`dump_chain`) is written to ``DIR/chain.toml``; after the signal and sph stages its
``[resolved]`` tables add the choices they made (Froude scale, flume depth, focus, run time,
flume layout, c0) with the reason for each. The stages that read a :class:`Chain` are in
:mod:`wavechain.chain`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

import wavechain
from wavebase.config import choice, dump_toml, from_mapping, load_toml, positive, within
from wavebase.errors import ConfigError
from wavebase.samples import resolve_input, sample_path

__all__ = [
    "ChainInfo", "HindcastStage", "SeaStateStage", "ScaleStage", "SignalStage", "DeckStage", "SphStage",
    "Chain", "chain_from_mapping", "load_chain", "dump_chain", "DEFAULT_CHAIN", "SIGNAL_KINDS", "SIGNAL_WHY",
    "STAGES", "FOLDERS",
]

DEFAULT_CHAIN = sample_path("chain.toml")  # shipped with the package (wavebase.samples)
# the stages in order (``wavechain run --from/--until``) and the run folder each writes
STAGES = ("hindcast", "compare", "sea_state", "signal", "sph", "report")
FOLDERS = {"hindcast": "01_hindcast", "compare": "02_compare", "sea_state": "03_sea_state",
           "signal": "04_signal", "sph": "05_sph", "report": "report"}


@dataclass(frozen=True)
class ChainInfo:
    """``[chain]``: ``name`` (run folder ``runs/<name>`` by default), ``seed`` (irregular phases)."""

    name: str = "chain"
    description: str = ""
    seed: int = 1

    def __post_init__(self):
        if self.seed < 0:
            raise ConfigError(f"[chain].seed: expected an integer >= 0, got {self.seed}")


@dataclass(frozen=True)
class HindcastStage:
    """``[hindcast]``: ``case`` (hindcast case TOML, relative to the chain file), ``dx`` (m,
    grid spacing for dx and dy; 0 = the case's), ``hours`` (h of the period run from its start;
    0 = all), ``buoy`` (buoy file; "" = the case's ``[files] buoy``), ``set`` (table of case
    overrides ``"table.key" = value``, e.g. ``"period.spinup" = 3600.0``)."""

    case: str = "sicily_storm/case.toml"
    dx: float = 0.0
    hours: float = 0.0
    buoy: str = ""
    set: dict = field(default_factory=dict)

    def __post_init__(self):
        positive("[hindcast].dx", self.dx, "m", allow_zero=True)
        positive("[hindcast].hours", self.hours, "h", allow_zero=True)


@dataclass(frozen=True)
class SeaStateStage:
    """``[sea_state]``: ``site`` (output point; "" = the site compared with the buoy),
    ``time`` (ISO 8601 UTC; "" = the storm peak, max Hs at the site after the spin-up)."""

    site: str = ""
    time: str = ""

    def __post_init__(self):
        if self.time:
            try:
                np.datetime64(self.time, "ns")
            except ValueError:
                raise ConfigError(f"[sea_state].time: expected an ISO 8601 time, got {self.time!r}") from None


@dataclass(frozen=True)
class ScaleStage:
    """``[scale]``: the Froude scale and the flume depth.

    ``lam`` (Froude scale prototype/model; 0 = chosen), ``flume_depth`` (m, still water in
    the SPH flume; 0 = chosen), ``crest_spacings`` (design crest height in SPH particle
    spacings that sets lambda when both ``lam`` and ``flume_depth`` are 0), ``depth_wavelengths``
    (flume depth in model peak wavelengths when ``flume_depth`` is 0; the true depth ratio is
    kept where it is shallower), ``site_depth`` (m; 0 = the model depth at the hindcast node).

    Rules (see :func:`flume.scaling.flume_scale`): ``lam`` given -> it; else ``flume_depth`` given -> lambda
    = site depth / flume depth (depth to scale); else lambda = design crest / (crest_spacings
    dx), the coarsest scale at which the SPH flume resolves the design crest.
    """

    flume_depth: float = 0.0
    lam: float = 0.0
    site_depth: float = 0.0
    crest_spacings: float = 4.0
    depth_wavelengths: float = 0.5

    def __post_init__(self):
        positive("[scale].lam", self.lam, "-", allow_zero=True)
        positive("[scale].site_depth", self.site_depth, "m", allow_zero=True)
        positive("[scale].flume_depth", self.flume_depth, "m", allow_zero=True)
        positive("[scale].crest_spacings", self.crest_spacings, "particle spacings")
        if not self.depth_wavelengths >= 0.25:
            raise ConfigError(f"[scale].depth_wavelengths: expected >= 0.25 peak wavelengths (kh >= pi/2), "
                              f"got {self.depth_wavelengths}")


SIGNAL_KINDS = ("newwave", "focused", "irregular")
SIGNAL_WHY = {
    "newwave": "newwave: the most probable shape of the sea around its largest crest (Tromans, Anaturk & "
               "Hagemeijer 1991), n components with amplitudes in proportion to the model spectrum, whose linear "
               "crest at x_focus equals the design crest (the largest crest expected in the storm)",
    "focused": "focused: a Rapp & Melville (1990) group of n equal components whose linear crest at x_focus "
               "equals the design crest (the largest crest expected in the storm)",
    "irregular": "irregular: a seeded random-phase realisation of S(f)",
}


@dataclass(frozen=True)
class SignalStage:
    """``[signal]``: the piston drive (model scale unless said otherwise).

    ``kind`` ("newwave": the design wave as a NewWave group shaped by the sea state's
    spectrum, Tromans et al. 1991; "focused": the design crest from n equal components;
    "irregular": the sea state), ``crest``
    ("rayleigh" | "forristall"), ``statistic`` ("expected" | "most_probable"), ``spreading``
    (Forristall's "short_crested" 3-D or "long_crested" 2-D fit), ``storm_duration`` (s,
    prototype, for the number of waves), ``n_components`` (focused group), ``f_min_factor``,
    ``f_max_factor`` (band as multiples of the model peak frequency), ``x_focus`` (m from
    the paddle; 0 = the larger of 2 flume depths, where the evanescent modes of the paddle
    have decayed to exp(-2 pi) at most, and one model peak wavelength), ``after_focus``
    (model peak periods run after the focus), ``ramp_time`` (s; 0 = half a model peak period),
    ``dt`` (s), ``irregular_duration`` (s; 0 = 200 model peak periods)."""

    kind: str = "newwave"
    crest: str = "forristall"
    statistic: str = "expected"
    spreading: str = "short_crested"
    storm_duration: float = 10800.0
    n_components: int = 32
    f_min_factor: float = 0.7
    f_max_factor: float = 1.5
    x_focus: float = 0.0
    after_focus: float = 0.5
    ramp_time: float = 0.0
    dt: float = 0.005
    irregular_duration: float = 0.0

    def __post_init__(self):
        # imported here, not at the top: flume.analysis loads scipy.stats and numba (~0.8 s),
        # which every ``wavechain`` command would pay through wavechain.chain
        from flume.analysis.crest import CREST_MODELS, SPREADINGS, STATISTICS

        choice("[signal].kind", self.kind, SIGNAL_KINDS)
        choice("[signal].crest", self.crest, CREST_MODELS)
        choice("[signal].statistic", self.statistic, STATISTICS)
        choice("[signal].spreading", self.spreading, SPREADINGS)
        positive("[signal].x_focus", self.x_focus, "m", allow_zero=True)
        positive("[signal].after_focus", self.after_focus, "peak periods", allow_zero=True)
        for name in ("ramp_time", "irregular_duration"):
            positive(f"[signal].{name}", getattr(self, name), "s", allow_zero=True)
        for name in ("storm_duration", "dt"):
            positive(f"[signal].{name}", getattr(self, name), "s")
        if self.n_components < 2:
            raise ConfigError(f"[signal].n_components: expected >= 2, got {self.n_components}")
        if not 0 < self.f_min_factor < self.f_max_factor:
            raise ConfigError("[signal]: expected 0 < f_min_factor < f_max_factor")


@dataclass(frozen=True)
class DeckStage:
    """``[deck]``: the structure, prototype metres: ``length`` (along the flume), ``thickness``
    (the box is at least 4 particles thick in the model), ``soffit`` (underside above still
    water; 0 = half the design crest, so the crest inundates it)."""

    length: float = 30.0
    thickness: float = 2.0
    soffit: float = 0.0

    def __post_init__(self):
        positive("[deck].soffit", self.soffit, "m, prototype", allow_zero=True)
        for name in ("length", "thickness"):
            positive(f"[deck].{name}", getattr(self, name), "m, prototype")


SPH_QUALITIES = ("screening", "converged")


@dataclass(frozen=True)
class SphStage:
    """``[sph]``: ``case`` (flume case TOML giving particles/physics/time numerics; its
    geometry is replaced by the chain's), ``dx`` (m; 0 = the case's), ``t_end`` (s; 0 =
    ``[signal] after_focus`` model peak periods after the focus), ``snapshot_interval`` (s), ``probe_rate`` (Hz),
    ``convergence`` (0 = one run; 3 = also run the flume at ``refinement`` and ``refinement``^2
    times the spacing, same scale and geometry, and give each load with its GCI band:
    ``05_sph/convergence.csv``, the report's load table; costs about 1 + 1/r^3 + 1/r^6 runs),
    ``refinement`` (spacing ratio r; 0 = chosen: 2, or 1.5 at the converged quality),
    ``quality``:

    - ``"screening"`` (default): the flume at ``dx``, which with ``[scale] crest_spacings`` = 4
      puts 4 particle spacings in the design crest: minutes on two cores, a load whose peak
      is an order of magnitude (a 3e-4 change of the signal moved it by -14..+34 %, BENCHMARKS.md);
    - ``"converged"``: at the same scale and geometry, the resolution study (as ``convergence``
      = 3) with ``converged_spacings`` particle spacings in the design crest at the finest
      level (default 8; levels 8, 5.3 and 3.6 at the chosen r = 1.5), the report's loads from
      that level with their GCI band. It costs about (converged_spacings / crest spacings)^3
      (1 + 1/r^3 + 1/r^6) screening runs: 11x at the defaults (BENCHMARKS.md, chain).

    ``peak_average`` (model peak periods; 0 = raw samples): the study's and the report's peaks
    are those of the running mean over this window, 0.02 Tp by default. A weakly compressible
    flume's force record carries acoustic noise from sample to sample (the sample chain's deck
    uplift reads 548, 535, 147, 88 and 0 N/m in five successive 5 ms samples at its peak); a
    window of 0.02 Tp (26 ms at the sample chain's 1:44) is about half the slam itself (45-55
    ms above half its peak), so it removes the noise and keeps the slam. The raw maxima stay
    in the stage's summary line.
    """

    case: str = "cases/chain_deck.toml"
    dx: float = 0.0
    t_end: float = 0.0
    snapshot_interval: float = 0.05
    probe_rate: float = 200.0
    convergence: int = 0
    refinement: float = 0.0
    quality: str = "screening"
    converged_spacings: float = 8.0
    peak_average: float = 0.02

    def __post_init__(self):
        positive("[sph].dx", self.dx, "m", allow_zero=True)
        if self.convergence not in (0, 3):
            raise ConfigError("[sph].convergence: expected 0 (one run) or 3 (three resolutions), "
                              f"got {self.convergence!r}")
        if not (self.refinement == 0.0 or 1.2 <= self.refinement <= 4.0):
            raise ConfigError(f"[sph].refinement: expected 0 (chosen) or a spacing ratio between 1.2 and 4, "
                              f"got {self.refinement!r}")
        if self.quality not in SPH_QUALITIES:
            raise ConfigError(f"[sph].quality: expected one of {list(SPH_QUALITIES)}, got {self.quality!r}")
        within("[sph].peak_average", self.peak_average, 0.0, 0.2, "0 (raw samples) to 0.2 model peak periods")
        within("[sph].converged_spacings", self.converged_spacings, 4.0, 64.0,
               "4 to 64 particle spacings in the design crest")
        for name in ("t_end", "snapshot_interval"):
            positive(f"[sph].{name}", getattr(self, name), "s", allow_zero=True)
        positive("[sph].probe_rate", self.probe_rate, "Hz")

    @property
    def study(self) -> bool:
        """Whether the stage runs the three-resolution study (``convergence`` or the converged quality)."""
        return self.convergence == 3 or self.quality == "converged"

    @property
    def ratio(self) -> float:
        """The study's spacing ratio: ``refinement``, or the chosen 1.5 (converged) / 2 (screening)."""
        return self.refinement or (1.5 if self.quality == "converged" else 2.0)


@dataclass(frozen=True)
class Chain:
    chain: ChainInfo = field(default_factory=ChainInfo)
    hindcast: HindcastStage = field(default_factory=HindcastStage)
    sea_state: SeaStateStage = field(default_factory=SeaStateStage)
    scale: ScaleStage = field(default_factory=ScaleStage)
    signal: SignalStage = field(default_factory=SignalStage)
    deck: DeckStage = field(default_factory=DeckStage)
    sph: SphStage = field(default_factory=SphStage)
    software: dict = field(default_factory=dict)  # written by dump_chain; ignored on input
    # choices the stages made (scale, flume depth, flume layout) with their reasons, written
    # into DIR/chain.toml by run_chain after the signal and sph stages; ignored on input
    resolved: dict = field(default_factory=dict)


def _resolve(base: Path, value: str) -> str:
    return value if not value or Path(value).is_absolute() else str((base / value).resolve())


def chain_from_mapping(data: Mapping[str, Any], base_dir=".", source: str = "chain") -> Chain:
    """A :class:`Chain` from a TOML mapping; relative paths are resolved from ``base_dir``.

    Raises
    ------
    ConfigError
        Unknown tables or keys (named, with the valid ones), bad types or values.
    """
    chain = from_mapping(Chain, data, source)
    base = Path(base_dir).resolve()
    return dataclasses.replace(
        chain,
        hindcast=dataclasses.replace(chain.hindcast, case=_resolve(base, chain.hindcast.case),
                                     buoy=_resolve(base, chain.hindcast.buoy)),
        sph=dataclasses.replace(chain.sph, case=_resolve(base, chain.sph.case)),
        software={"wavechain": wavechain.__version__},
    )


def load_chain(path=None, overrides: Mapping[str, Any] | None = None) -> Chain:
    """Read a chain file (default ``data/chain.toml``); ``overrides`` ``{"table.key": value}``."""
    path = resolve_input(path, folder=".") if path is not None else DEFAULT_CHAIN
    data = load_toml(path)
    for key, value in (overrides or {}).items():
        if key.count(".") != 1:
            raise ConfigError(f"--set {key}: expected TABLE.KEY=VALUE, e.g. sph.dx=0.05")
        table, name = key.split(".")
        data[table] = dict(data.get(table, {}))
        data[table][name] = value
    return chain_from_mapping(data, path.parent, str(path))


def dump_chain(chain: Chain) -> str:
    """TOML text of the resolved chain: every default written out, paths absolute, version."""
    data = dataclasses.asdict(chain)
    data["software"] = {"wavechain": wavechain.__version__}
    overrides = data["hindcast"].pop("set")
    resolved = data.pop("resolved")
    text = dump_toml(_plain(data))
    if resolved:
        text += "\n" + dump_toml(_plain({"resolved": resolved}))
    # "table.key" override names must stay quoted (a bare dotted key would nest them)
    text += "\n[hindcast.set]\n" + "".join(
        f'"{k}" = {dump_toml(_plain({"v": v})).split(" = ", 1)[1]}' for k, v in overrides.items())
    return "# Resolved wavechain chain: every parameter, paths absolute (wavechain run CHAIN.toml reruns it).\n" + text


def _plain(obj):
    """Numpy scalars -> Python scalars, recursively (``dump_toml`` writes ``repr``)."""
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj
