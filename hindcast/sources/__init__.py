"""Source terms of ``hindcast``: SWAN 41.51 GEN3 KOMEN physics as numba kernels.

For the time stepper
--------------------
The contract is in :mod:`hindcast.sources.state`: energy ``E[nnode, nfreq, ndir]`` is the
variance density E(sigma, theta) (m^2 s/rad^2, C-contiguous float64) at wet nodes, and a
:class:`SourceState` carries the grid (``sigma``, ``dsigma = sigma ln r``, ``theta``,
``dtheta``), node data (``depth``, ``k``, ``cg``, ``u10``, ``wind_dir``) and constants.
``make_state(sigma, theta, depth, u10, wind_dir)`` builds one (k from the dispersion
relation) for tests and idealised cases.

Per step::

    physics = SourceTerms.swan_gen3_komen()          # or SourceTerms(wind=..., ...)
    source.fill(0.0); diagonal.fill(0.0)            # preallocated, same shape as E
    physics.accumulate(E, state, source, diagonal)   # adds dE/dt (m^2 s/rad^2 per s) and dS/dE (1/s)
    dE = dt * source / (1.0 - dt * np.minimum(diagonal, 0.0))
    physics.limit(dE, state)                         # SWAN limiter, in place (None = off)
    E += dE;  np.maximum(E, 0.0, out=E)

``accumulate`` only adds, so terms can be summed in any order; nothing is allocated per
node (the DIA uses per-thread scratch allocated once per call). Wind input returns its
growth rate B >= 0 as diagonal (explicit under ``min(D, 0)``), the dissipation terms their
rate ``S / E <= 0``, the DIA by default SWAN's Patankar split (``S / E`` where S < 0, else
0; ``DIA(implicit="jacobian")`` gives the Jacobian diagonal of either sign). Terms set to
None are off.

SWAN specifics the stepper should know: SWAN uses rho_air = 1.28 kg/m^3 (set
``state.rho_air``); with breaking on, SWAN rescales a spectrum whose E_tot exceeds
(gamma d)^2 / 4 down to that value before computing sources (SINTGRL); the limiter acts on
the change per step (not per second).

Terms (each a frozen dataclass, callable ``term(E, state) -> (source, diagonal)``):

==============  ==========================  ================================================
slot            class                       reference
==============  ==========================  ================================================
wind            :class:`Komen1984`          Snyder et al. 1981; Komen et al. 1984; Wu 1982
                                            drag; Cavaleri & Malanotte-Rizzoli 1981 (opt.)
whitecapping    :class:`Komen1984Whitecapping`  Komen et al. 1984, SWAN delta = 1
wind            :class:`Yan1987`            Yan 1987 as refitted by van der Westhuysen (2007)
whitecapping    :class:`Westhuysen2007`     van der Westhuysen, Zijlema & Battjes 2007
wind            :class:`Donelan2006`        ST6: Donelan et al. 2006 as Rogers et al. 2012,
                                            Tsagareli et al. 2010 stress limit, Hwang 2011 drag
whitecapping    :class:`Rogers2012`         ST6: Babanin et al. 2010 as Rogers et al. 2012
swell           :class:`Ardhuin2010Swell`   Ardhuin et al. 2010, SWAN SSWELL ARDHUIN
quadruplets     :class:`DIA`                Hasselmann et al. 1985, SWAN shallow scaling
breaking        :class:`BattjesJanssen1978` Battjes & Janssen 1978, SWAN FRABRE
friction        :class:`JonswapFriction`    Hasselmann et al. 1973, C_b = 0.038
limiter         :class:`ActionLimiter`      Ris 1997 / SWAN, 0.1 of Phillips per step
==============  ==========================  ================================================

``REGISTRY[slot][name]`` maps TOML names (e.g. ``[physics.wind] kind = "komen"``) to the
classes, for the config layer.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from hindcast.sources._integrals import moments
from hindcast.sources.breaking import BattjesJanssen1978, fraction_of_breaking
from hindcast.sources.friction import JonswapFriction
from hindcast.sources.limiter import ActionLimiter, limit_change, maximum_change
from hindcast.sources.quadruplets import DIA, dia_geometry
from hindcast.sources.state import SourceState, check_arrays, make_state
from hindcast.sources.swell import Ardhuin2010Swell
from hindcast.sources.tail import TAIL_POWER
from hindcast.sources.whitecapping import Komen1984Whitecapping, Rogers2012, Westhuysen2007
from hindcast.sources.wind import Donelan2006, Komen1984, Yan1987, friction_velocity, hwang_drag, wu_drag
from wavebase.errors import ConfigError

__all__ = [
    "SourceState",
    "SourceTerms",
    "REGISTRY",
    "Komen1984",
    "Yan1987",
    "Westhuysen2007",
    "Komen1984Whitecapping",
    "Donelan2006",
    "Rogers2012",
    "Ardhuin2010Swell",
    "hwang_drag",
    "DIA",
    "BattjesJanssen1978",
    "JonswapFriction",
    "ActionLimiter",
    "limit_change",
    "maximum_change",
    "make_state",
    "check_arrays",
    "moments",
    "dia_geometry",
    "fraction_of_breaking",
    "friction_velocity",
    "wu_drag",
    "TAIL_POWER",
]

#: TOML names of the terms per slot, used by the config layer.
REGISTRY: dict[str, dict[str, type]] = {
    "wind": {"komen": Komen1984, "yan": Yan1987, "st6": Donelan2006},
    "whitecapping": {"komen": Komen1984Whitecapping, "westhuysen": Westhuysen2007, "st6": Rogers2012},
    "swell": {"ardhuin": Ardhuin2010Swell},
    "quadruplets": {"dia": DIA},
    "breaking": {"battjes_janssen": BattjesJanssen1978},
    "friction": {"jonswap": JonswapFriction},
    "limiter": {"swan": ActionLimiter},
}

_SLOTS = ("wind", "whitecapping", "swell", "quadruplets", "breaking", "friction")


@dataclass(frozen=True)
class SourceTerms:
    """The active source terms; None switches a term off.

    Parameters
    ----------
    wind, whitecapping, swell, quadruplets, breaking, friction : term or None
        Instances of the classes in :data:`REGISTRY` for that slot.
    limiter : ActionLimiter or None
        SWAN's action limiter applied by :meth:`limit` (None = no limiter).

    Raises
    ------
    ConfigError
        If a slot holds an object of the wrong class.
    """

    wind: Komen1984 | Yan1987 | Donelan2006 | None = None
    whitecapping: Komen1984Whitecapping | Westhuysen2007 | Rogers2012 | None = None
    swell: Ardhuin2010Swell | None = None
    quadruplets: DIA | None = None
    breaking: BattjesJanssen1978 | None = None
    friction: JonswapFriction | None = None
    limiter: ActionLimiter | None = None

    def __post_init__(self):
        for slot in (*_SLOTS, "limiter"):
            value = getattr(self, slot)
            allowed = tuple(REGISTRY[slot].values())
            if value is not None and not isinstance(value, allowed):
                names = ", ".join(c.__name__ for c in allowed)
                raise ConfigError(f"SourceTerms.{slot}: expected None or one of {names}, got {type(value).__name__}")
        if isinstance(self.whitecapping, Westhuysen2007) and not isinstance(self.wind, (Yan1987, type(None))):
            # as SWAN (swanmain: "Activate wind option Yan (1987)"): the saturation-based
            # whitecapping was calibrated with that input only
            raise ConfigError(f"SourceTerms.whitecapping: Westhuysen2007 needs the Yan1987 wind input "
                              f"([physics] wind = 'yan'), got {type(self.wind).__name__}")
        if isinstance(self.whitecapping, Rogers2012) != isinstance(self.wind, Donelan2006) \
                and self.wind is not None and self.whitecapping is not None:
            # the ST6 pair is calibrated together (SWAN GEN3 ST6 sets both): either alone
            # with another package's term has no calibration behind it
            raise ConfigError(f"SourceTerms: the ST6 wind input and whitecapping go together "
                              f"([physics] wind = 'st6', whitecapping = 'st6'), got "
                              f"{type(self.wind).__name__} with {type(self.whitecapping).__name__}")

    @classmethod
    def _check_slots(cls, who: str, overrides: dict) -> None:
        names = {f.name for f in fields(cls)}
        unknown = set(overrides) - names
        if unknown:
            raise ConfigError(f"SourceTerms.{who}: unknown slot(s) {sorted(unknown)}; valid: {sorted(names)}")

    @classmethod
    def swan_gen3_komen(cls, **overrides) -> SourceTerms:
        """SWAN 41.51 ``GEN3 KOMEN`` + ``QUADRUPL`` + ``BREAKING`` + ``FRICTION JONSWAP`` + limiter.

        The seed-study / reference-table physics: Komen wind input without linear growth,
        Komen whitecapping, DIA, Battjes-Janssen breaking, JONSWAP friction, SWAN's
        limiter. ``overrides`` replace slots, e.g. ``friction=None`` or
        ``wind=Komen1984(linear_growth=True)``.

        Raises
        ------
        ConfigError
            For an unknown slot name.
        """
        cls._check_slots("swan_gen3_komen", overrides)
        base = cls(
            wind=Komen1984(),
            whitecapping=Komen1984Whitecapping(),
            quadruplets=DIA(),
            breaking=BattjesJanssen1978(),
            friction=JonswapFriction(),
            limiter=ActionLimiter(),
        )
        return replace(base, **overrides)

    @classmethod
    def swan_gen3_westhuysen(cls, **overrides) -> SourceTerms:
        """SWAN 41.51 ``GEN3 WESTHUYSEN`` (Yan wind input refitted by van der Westhuysen, the
        saturation-based whitecapping of van der Westhuysen et al. 2007) with the rest of
        :meth:`swan_gen3_komen`: DIA, Battjes-Janssen, JONSWAP friction, the limiter.
        ``overrides`` replace slots.

        Raises
        ------
        ConfigError
            For an unknown slot name.
        """
        cls._check_slots("swan_gen3_westhuysen", overrides)
        return cls.swan_gen3_komen(**{"wind": Yan1987(), "whitecapping": Westhuysen2007(), **overrides})

    @classmethod
    def swan_gen3_st6(cls, **overrides) -> SourceTerms:
        """SWAN 41.51 ``GEN3 ST6`` with its built-in defaults (a1 2.8e-6, a2 3.5e-5, p1 = p2 = 4,
        normalisation UP, Hwang drag, VECTAU, U10PROXY 32 u*) and ``SSWELL ARDHUIN`` (cdsv 1.2),
        with the rest of :meth:`swan_gen3_komen`: DIA, Battjes-Janssen, JONSWAP friction, the
        limiter. No linear growth, as SWAN without ``AGROW``; the SWAN reference runs add it
        (``wind=Donelan2006(linear_growth=True)``). ``overrides`` replace slots.

        Raises
        ------
        ConfigError
            For an unknown slot name.
        """
        cls._check_slots("swan_gen3_st6", overrides)
        return cls.swan_gen3_komen(**{"wind": Donelan2006(), "whitecapping": Rogers2012(),
                                      "swell": Ardhuin2010Swell(), **overrides})

    @property
    def active(self) -> tuple:
        """The terms that are switched on, in summation order."""
        return tuple(getattr(self, slot) for slot in _SLOTS if getattr(self, slot) is not None)

    def accumulate(self, energy: np.ndarray, state: SourceState, source: np.ndarray, diagonal: np.ndarray) -> None:
        """Add every active term's source and diagonal into ``source`` and ``diagonal``."""
        check_arrays(energy, state, source, diagonal)
        for term in self.active:
            term.accumulate(energy, state, source, diagonal)

    def __call__(self, energy: np.ndarray, state: SourceState) -> tuple[np.ndarray, np.ndarray]:
        """Return the summed ``(source, diagonal)`` of the active terms (new arrays)."""
        source = np.zeros_like(energy, dtype=np.float64)
        diagonal = np.zeros_like(energy, dtype=np.float64)
        self.accumulate(energy, state, source, diagonal)
        return source, diagonal

    def limit(self, delta_energy: np.ndarray, state: SourceState, qb: np.ndarray | None = None):
        """Apply the limiter to a step's change of E in place (no-op when ``limiter`` is None).

        Returns the clipped-bin count per node (int64[nnode]) or None.
        """
        if self.limiter is None:
            return None
        return self.limiter.apply(delta_energy, state, qb)

    def limit_step(self, energy: np.ndarray, reference: np.ndarray, state: SourceState, qb: np.ndarray | None = None):
        """Apply the limiter to the change of ``energy`` from ``reference`` (the start of the
        step), in place and in one pass (no-op when ``limiter`` is None); returns as :meth:`limit`."""
        if self.limiter is None:
            return None
        return self.limiter.apply_to_step(energy, reference, state, qb)
