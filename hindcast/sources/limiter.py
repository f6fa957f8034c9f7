"""SWAN's action limiter (Ris 1997; SWAN technical documentation section 3.5.2, swancom1 PHILIM).

After each step (each iteration in stationary mode) the change of action density per bin
is limited to a fraction gamma of a Phillips equilibrium level:

    |Delta N| <= gamma alpha_PM / (2 sigma k^3 c_g),     gamma = 0.1, alpha_PM = 8.1e-3,

i.e. for the variance density E = sigma N used here

    |Delta E| <= gamma alpha_PM / (2 k^3 c_g)              (m^2 s / rad^2 per step).

The limit is per step, independent of dt. SWAN's ``LIMITER [ursell] [qb]`` command also
lets decreases pass unlimited where the fraction of breaking waves exceeds ``qb``
(default 1, so never); pass ``qb`` to :func:`limit_change` for that.

Use from the time stepper, after the semi-implicit update ``dE`` is known::

    limit_change(dE, state)            # clips dE in place
    energy += dE

or, on the new spectrum and the one at the start of the step, in one pass:
``ActionLimiter().apply_to_step(energy, energy_start, state)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from hindcast.sources.state import SourceState
from wavebase.errors import ConfigError

__all__ = ["ActionLimiter", "limit_change", "maximum_change"]


@numba.njit(parallel=True, cache=True)
def _limit_kernel(values, reference, relative, k, cg, factor, qb, qb_threshold, use_qb, n_limited):
    """Clip a step's change in place: ``values`` is the change itself (``relative`` False) or
    the new spectrum, whose change from ``reference`` is clipped (``relative`` True: one
    pass instead of a subtraction, a clip and an addition)."""
    nnode, nfreq, ndir = values.shape
    for n in numba.prange(nnode):
        allow_decrease = use_qb and qb[n] > qb_threshold
        count = 0
        for i in range(nfreq):
            kk = k[n, i]
            dmax = factor / (kk * kk * kk * cg[n, i])
            for j in range(ndir):
                base = reference[n, i, j] if relative else 0.0
                d = values[n, i, j] - base
                if d > dmax:
                    values[n, i, j] = base + dmax
                    count += 1
                elif d < -dmax and not allow_decrease:
                    values[n, i, j] = base - dmax
                    count += 1
        n_limited[n] = count


@dataclass(frozen=True)
class ActionLimiter:
    """SWAN's action limiter, ``|Delta E| <= fraction * alpha_pm / (2 k^3 c_g)`` per step.

    Parameters
    ----------
    fraction : float
        gamma, the fraction of the Phillips level (-), default 0.1 (SWAN ``NUM ... limiter``).
    alpha_pm : float
        Phillips constant alpha_PM (-), default 8.1e-3.
    qb_threshold : float
        Decreases are not limited where Q_b exceeds this (SWAN ``LIMITER qb``), default 1.

    Raises
    ------
    ConfigError
        For a non-positive ``fraction`` or ``alpha_pm``.
    """

    fraction: float = 0.1
    alpha_pm: float = 8.1e-3
    qb_threshold: float = 1.0

    def __post_init__(self):
        if not self.fraction > 0.0:
            raise ConfigError(f"ActionLimiter.fraction: expected a positive fraction, got {self.fraction!r}")
        if not self.alpha_pm > 0.0:
            raise ConfigError(f"ActionLimiter.alpha_pm: expected a positive Phillips constant, got {self.alpha_pm!r}")

    def maximum_change(self, state: SourceState) -> np.ndarray:
        """Largest allowed |Delta E| per node and frequency, float64[nnode, nfreq] (m^2 s/rad^2)."""
        return self.fraction * self.alpha_pm / (2.0 * state.k**3 * state.cg)

    def apply(self, delta_energy: np.ndarray, state: SourceState, qb: np.ndarray | None = None) -> np.ndarray:
        """Clip ``delta_energy`` [nnode, nfreq, ndir] in place; return the number of clipped bins per node.

        Parameters
        ----------
        delta_energy : float64[nnode, nfreq, ndir]
            Change of E over one step (m^2 s / rad^2), modified in place.
        state : SourceState
            Supplies ``k`` and ``cg``.
        qb : float64[nnode], optional
            Fraction of breaking waves; where above ``qb_threshold`` decreases pass.

        Raises
        ------
        ValueError
            For arrays of the wrong shape or layout.
        """
        return self._clip(delta_energy, None, state, qb)

    def apply_to_step(self, energy: np.ndarray, reference: np.ndarray, state: SourceState,
                      qb: np.ndarray | None = None) -> np.ndarray:
        """Clip the change of ``energy`` from ``reference`` (the spectrum at the start of the
        step) in place, in one pass: ``energy = reference + clip(energy - reference)``; the
        counts and errors are :meth:`apply`'s."""
        if not isinstance(reference, np.ndarray) or reference.shape != np.shape(energy) or \
                reference.dtype != np.float64 or not reference.flags.c_contiguous:
            raise ValueError("reference: expected a C-contiguous float64 array shaped like energy")
        return self._clip(energy, reference, state, qb)

    def _clip(self, values, reference, state, qb):
        if not isinstance(values, np.ndarray) or values.ndim != 3:
            raise ValueError("delta_energy: expected a float64 array [nnode, nfreq, ndir]")
        if values.dtype != np.float64 or not values.flags.c_contiguous:
            raise ValueError("delta_energy: expected a C-contiguous float64 array")
        nnode, nfreq, _ = values.shape
        for name in ("k", "cg"):
            value = getattr(state, name)
            if not isinstance(value, np.ndarray) or value.shape != (nnode, nfreq) or value.dtype != np.float64:
                raise ValueError(f"state.{name}: expected float64 shape {(nnode, nfreq)}")
        if qb is None:
            qb_arr = np.zeros(1)
        else:
            qb_arr = np.ascontiguousarray(qb, dtype=np.float64)
            if qb_arr.shape != (nnode,):
                raise ValueError(f"qb: expected shape {(nnode,)}, got {qb_arr.shape}")
        counts = np.zeros(nnode, dtype=np.int64)
        _limit_kernel(
            values, values if reference is None else reference, reference is not None,
            np.ascontiguousarray(state.k), np.ascontiguousarray(state.cg),
            0.5 * self.fraction * self.alpha_pm, qb_arr, float(self.qb_threshold), qb is not None, counts,
        )
        return counts


def maximum_change(state: SourceState, fraction: float = 0.1, alpha_pm: float = 8.1e-3) -> np.ndarray:
    """``fraction * alpha_pm / (2 k^3 c_g)`` per node and frequency (see :class:`ActionLimiter`)."""
    return ActionLimiter(fraction=fraction, alpha_pm=alpha_pm).maximum_change(state)


def limit_change(
    delta_energy: np.ndarray,
    state: SourceState,
    *,
    fraction: float = 0.1,
    alpha_pm: float = 8.1e-3,
    qb: np.ndarray | None = None,
    qb_threshold: float = 1.0,
) -> np.ndarray:
    """Clip the per-step change of E in place to SWAN's limit; return clipped-bin counts per node.

    Parameters
    ----------
    delta_energy : float64[nnode, nfreq, ndir]
        E_new - E_old over one time step (m^2 s / rad^2); modified in place.
    state : SourceState
        Supplies ``k`` (rad/m) and ``cg`` (m/s).
    fraction, alpha_pm : float
        gamma (default 0.1) and alpha_PM (default 8.1e-3).
    qb, qb_threshold : optional
        Fraction of breaking waves per node; decreases pass where ``qb > qb_threshold``.

    Returns
    -------
    int64[nnode]
        Number of bins limited at each node (SWAN reports this as the limiter's use).
    """
    return ActionLimiter(fraction=fraction, alpha_pm=alpha_pm, qb_threshold=qb_threshold).apply(
        delta_energy, state, qb
    )
