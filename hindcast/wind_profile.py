"""Wind speed at 10 m from an anemometer at another height over the sea.

Two reductions, as used to compare a forcing wind (ERA5's 10 m wind) with a buoy or mast:

* ``"log"``: the neutral logarithmic profile over a sea surface whose roughness follows
  Charnock (1955),

      U(z) = (u* / kappa) ln(z / z0),     z0 = alpha u*^2 / g,

  kappa = 0.41 (von Karman), alpha = 0.011 (Smith 1988, open-ocean value; coastal and
  young seas run higher, 0.014-0.018). For an anemometer reading U(z) at height z, u* is the
  root of U(z) = (u*/kappa) ln(z g / (alpha u*^2)), found by fixed-point iteration from
  u* = U(z)/25, and U10 = (u*/kappa) ln(10/z0). Limit checks (tests): z = 10 m returns U(z)
  itself; U10/U(4 m) is 1.08-1.11 for 5-20 m/s, rising with the speed as z0 grows.
* ``"power"``: U10 = U(z) (10/z)^p with p = 1/7, the power law the seed study used (Hsu,
  Meindl & Gilhousen 1994 give p = 0.11 over the open sea; ``exponent`` sets it).

Stability is not corrected: both are the neutral reduction. Speeds are in m/s, heights in m.
"""

from __future__ import annotations

import numpy as np

from wavebase.errors import WavechainError

KAPPA = 0.41
CHARNOCK = 0.011
POWER_EXPONENT = 1.0 / 7.0
PROFILES = ("log", "power")


def friction_velocity(speed, height: float, charnock: float = CHARNOCK, g: float = 9.81) -> np.ndarray:
    """u* (m/s) of the neutral Charnock profile that has ``speed`` (m/s) at ``height`` (m)
    (module docstring). 0 where the speed is 0; NaN stays NaN."""
    u = np.asarray(speed, float)
    ustar = np.where(u > 0.0, u / 25.0, 0.0)
    for _ in range(60):  # contracts fast: ln varies slowly with u*
        safe = np.maximum(ustar, 1e-6)
        ustar = np.where(u > 0.0, KAPPA * u / np.log(height * g / (charnock * safe * safe)), 0.0)
    return ustar


def wind_at_10m(speed, height: float, profile: str = "log", charnock: float = CHARNOCK,
                exponent: float = POWER_EXPONENT, g: float = 9.81) -> np.ndarray:
    """The 10 m wind speed (m/s) from ``speed`` (m/s) measured at ``height`` (m) above the sea,
    by the neutral log profile with Charnock roughness or the power law (module docstring).

    Raises
    ------
    WavechainError
        A height outside 0.5-100 m, an unknown profile, or a non-positive Charnock constant.
    """
    if not 0.5 <= height <= 100.0:
        raise WavechainError(f"anemometer height: expected 0.5-100 m above the sea, got {height} m")
    u = np.asarray(speed, float)
    if profile == "power":
        return u * (10.0 / height) ** exponent
    if profile != "log":
        raise WavechainError(f"wind profile: expected one of {', '.join(PROFILES)}, got {profile!r}")
    if not charnock > 0.0:
        raise WavechainError(f"Charnock constant: expected > 0, got {charnock}")
    ustar = friction_velocity(u, height, charnock, g)
    z0 = charnock * ustar * ustar / g
    safe = np.maximum(z0, 1e-12)
    return np.where(u > 0.0, u * np.log(10.0 / safe) / np.log(height / safe), u)
