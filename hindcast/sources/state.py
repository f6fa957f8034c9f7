"""The contract between the time stepper (``hindcast.model``) and the source terms.

Every source term is a frozen dataclass of its constants (SWAN 41.51 defaults) that is
called as ``term(energy, state) -> (source, diagonal)`` and also offers
``term.accumulate(energy, state, source, diagonal)`` which *adds* into preallocated arrays
(the model uses that form so nothing is allocated per step).

Arrays
------
energy : float64[nnode, nfreq, ndir], C-contiguous
    Variance density E(sigma, theta) in m^2 / (rad/s) / rad at each wet node; the model's
    action density is N = E / sigma.
source : float64[nnode, nfreq, ndir]
    dE/dt from the term, m^2 / rad (i.e. (m^2 s / rad^2) per second).
diagonal : float64[nnode, nfreq, ndir]
    dS/dE (1/s), the diagonal of the term's Jacobian, used for the semi-implicit update
    ``dE = dt S / (1 - dt min(D, 0))``.

Grid conventions
----------------
``sigma`` is logarithmic, ``sigma[i] = sigma[0] * r**i``; integrals over sigma use the
weights ``dsigma[i] = sigma[i] * ln(r)`` (SWAN's FRINTF convention). ``theta`` is Cartesian
(radians, direction waves travel *to*, counter-clockwise from +x); ``dtheta`` is the bin
width. Wind direction is Cartesian too (direction the wind blows *to*).

Helpers (added; the NamedTuple fields above are the fixed contract): :func:`make_state`
builds a state from a spectral grid and node data (k from the dispersion relation),
:func:`check_arrays` validates shapes and layouts, :func:`log_ratio` returns ln r of a
logarithmic grid, :class:`SourceTermBase` gives every term its ``__call__``, :func:`numba_state`
readies a state to be passed whole to a kernel.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SourceState(NamedTuple):
    """Everything a source term may need besides the spectrum (all SI).

    Attributes
    ----------
    sigma : float64[nfreq]
        Relative radian frequency (rad/s), logarithmic.
    dsigma : float64[nfreq]
        Integration weights in sigma (rad/s), ``sigma * ln(r)``.
    theta : float64[ndir]
        Cartesian wave directions (rad), direction of travel.
    dtheta : float
        Direction bin width (rad).
    depth : float64[nnode]
        Water depth (m), > 0 at wet nodes.
    k : float64[nnode, nfreq]
        Wavenumber (rad/m).
    cg : float64[nnode, nfreq]
        Group celerity (m/s).
    u10 : float64[nnode]
        Wind speed at 10 m (m/s).
    wind_dir : float64[nnode]
        Cartesian direction the wind blows to (rad).
    g, rho_air, rho_water : float
        Gravity (m/s^2), air and water density (kg/m^3).
    """

    sigma: np.ndarray
    dsigma: np.ndarray
    theta: np.ndarray
    dtheta: float
    depth: np.ndarray
    k: np.ndarray
    cg: np.ndarray
    u10: np.ndarray
    wind_dir: np.ndarray
    g: float = 9.81
    rho_air: float = 1.225
    rho_water: float = 1025.0


def check_arrays(energy: np.ndarray, state: SourceState, *outputs: np.ndarray) -> tuple[int, int, int]:
    """Validate a spectrum, its state and the output arrays against the contract above.

    Parameters
    ----------
    energy : float64[nnode, nfreq, ndir]
        Variance density (m^2 s / rad^2), C-contiguous.
    state : SourceState
        Grid and forcing; shapes must agree with ``energy``.
    *outputs : float64[nnode, nfreq, ndir]
        ``source`` / ``diagonal`` arrays that will be written to (C-contiguous, float64).

    Returns
    -------
    (nnode, nfreq, ndir) : tuple of int

    Raises
    ------
    ValueError
        Naming the array whose shape, dtype or layout is wrong.
    """
    if not isinstance(energy, np.ndarray) or energy.ndim != 3:
        got = getattr(energy, "shape", type(energy))
        raise ValueError(f"energy: expected a float64 array [nnode, nfreq, ndir], got {got}")
    nnode, nfreq, ndir = energy.shape
    if energy.dtype != np.float64 or not energy.flags.c_contiguous:
        raise ValueError("energy: expected a C-contiguous float64 array")
    expected = {
        "sigma": (nfreq,),
        "dsigma": (nfreq,),
        "theta": (ndir,),
        "depth": (nnode,),
        "k": (nnode, nfreq),
        "cg": (nnode, nfreq),
        "u10": (nnode,),
        "wind_dir": (nnode,),
    }
    for name, shape in expected.items():
        value = getattr(state, name)
        if not isinstance(value, np.ndarray) or value.shape != shape:
            raise ValueError(
                f"state.{name}: expected shape {shape} to match energy {energy.shape}, "
                f"got {getattr(value, 'shape', type(value))}"
            )
        if value.dtype != np.float64 or not value.flags.c_contiguous:
            raise ValueError(f"state.{name}: expected a C-contiguous float64 array")
    if not (state.dtheta > 0.0):
        raise ValueError(f"state.dtheta: expected a positive direction bin width (rad), got {state.dtheta}")
    for name in ("g", "rho_air", "rho_water"):
        if not (getattr(state, name) > 0.0):
            raise ValueError(f"state.{name}: expected a positive value, got {getattr(state, name)}")
    for i, out in enumerate(outputs):
        label = ("source", "diagonal")[i] if i < 2 else f"output {i}"
        if not isinstance(out, np.ndarray) or out.shape != energy.shape:
            raise ValueError(f"{label}: expected shape {energy.shape}, got {getattr(out, 'shape', type(out))}")
        if out.dtype != np.float64 or not out.flags.c_contiguous:
            raise ValueError(f"{label}: expected a C-contiguous float64 array")
    return nnode, nfreq, ndir


def numba_state(state: SourceState) -> SourceState:
    """``state`` with its scalars as floats, for kernels that take the whole state (read only:
    numba loses writes through a NamedTuple's arrays inside ``prange``, numba issues #7135,
    #10338), so that one compiled signature serves every caller."""
    return state._replace(dtheta=float(state.dtheta), g=float(state.g), rho_air=float(state.rho_air),
                          rho_water=float(state.rho_water))


def log_ratio(sigma: np.ndarray) -> float:
    """ln r of a logarithmic frequency grid ``sigma[i] = sigma[0] r**i``.

    Raises
    ------
    ValueError
        If ``sigma`` has fewer than 4 bins, is not increasing or not logarithmic (1e-6).
    """
    sigma = np.asarray(sigma, dtype=float)
    if sigma.ndim != 1 or sigma.size < 4:
        raise ValueError(f"state.sigma: expected at least 4 frequencies, got shape {sigma.shape}")
    ratios = sigma[1:] / sigma[:-1]
    if not np.all(ratios > 1.0) or np.ptp(np.log(ratios)) > 1e-6 * np.log(ratios[0]):
        raise ValueError("state.sigma: expected increasing, logarithmically spaced frequencies")
    return float(np.log(ratios).mean())


def make_state(
    sigma,
    theta,
    depth,
    u10=0.0,
    wind_dir=0.0,
    *,
    g: float = 9.81,
    rho_air: float = 1.225,
    rho_water: float = 1025.0,
) -> SourceState:
    """Build a :class:`SourceState` from a spectral grid and node data (tests, idealised runs).

    Parameters
    ----------
    sigma : array_like, float[nfreq]
        Radian frequencies (rad/s), logarithmically spaced.
    theta : array_like, float[ndir]
        Cartesian directions of travel (rad), uniformly spaced.
    depth : array_like, float[nnode]
        Water depth (m), > 0.
    u10, wind_dir : array_like or float
        Wind speed at 10 m (m/s) and Cartesian direction the wind blows to (rad), broadcast
        to ``nnode``.
    g, rho_air, rho_water : float
        Gravity (m/s^2) and densities (kg/m^3).

    Returns
    -------
    SourceState
        With ``k`` from the linear dispersion relation (``flume.waves.wavenumber``) and
        ``cg = n sigma / k``.

    Raises
    ------
    ValueError
        For a non-logarithmic ``sigma``, non-uniform ``theta`` or non-positive depth.
    """
    from flume.waves import group_velocity_factor, wavenumber

    sigma = np.ascontiguousarray(sigma, dtype=np.float64)
    theta = np.ascontiguousarray(theta, dtype=np.float64)
    depth = np.ascontiguousarray(np.atleast_1d(depth), dtype=np.float64)
    ln_r = log_ratio(sigma)
    if theta.ndim != 1 or theta.size < 2:
        raise ValueError(f"theta: expected at least 2 directions, got shape {theta.shape}")
    steps = np.diff(theta)
    if not np.all(steps > 0) or np.ptp(steps) > 1e-9:
        raise ValueError("theta: expected uniformly spaced, increasing directions (rad)")
    if np.any(~(depth > 0)):
        raise ValueError("depth: expected positive water depths (m)")
    k = np.ascontiguousarray(wavenumber(sigma[None, :] / (2.0 * np.pi), depth[:, None], g))
    cg = np.ascontiguousarray(group_velocity_factor(k * depth[:, None]) * sigma[None, :] / k)
    nnode = depth.size
    return SourceState(
        sigma=sigma,
        dsigma=sigma * ln_r,
        theta=theta,
        dtheta=float(steps.mean()),
        depth=depth,
        k=k,
        cg=cg,
        u10=np.ascontiguousarray(np.broadcast_to(np.asarray(u10, dtype=np.float64), (nnode,))),
        wind_dir=np.ascontiguousarray(np.broadcast_to(np.asarray(wind_dir, dtype=np.float64), (nnode,))),
        g=float(g),
        rho_air=float(rho_air),
        rho_water=float(rho_water),
    )


class SourceTermBase:
    """Shared behaviour of the source-term dataclasses (mixin, no fields).

    A subclass defines ``accumulate(energy, state, source, diagonal)``; calling the term
    allocates zeroed arrays and accumulates into them.
    """

    def __call__(self, energy: np.ndarray, state: SourceState) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(source, diagonal)``, float64[nnode, nfreq, ndir] each (see module doc)."""
        source = np.zeros_like(energy, dtype=np.float64)
        diagonal = np.zeros_like(energy, dtype=np.float64)
        self.accumulate(energy, state, source, diagonal)
        return source, diagonal

    def _require(self, name: str, ok: bool, expected: str) -> None:
        if not ok:
            from wavebase.errors import ConfigError

            raise ConfigError(f"{type(self).__name__}.{name}: expected {expected}, got {getattr(self, name)!r}")
