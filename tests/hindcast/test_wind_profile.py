"""hindcast.wind_profile: the anemometer wind reduced to 10 m, against a hand calculation."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from hindcast.wind_profile import friction_velocity, wind_at_10m
from wavebase.errors import WavechainError


def test_log_profile_against_a_hand_solution_of_the_charnock_relation():
    """U(4 m) = 10 m/s: u* solves 10 = (u*/0.41) ln(4 g / (0.011 u*^2)) (root by bisection,
    not by the module's iteration); then U10 = (u*/0.41) ln(10 / z0), z0 = 0.011 u*^2 / g."""
    g, z, u = 9.81, 4.0, 10.0
    ustar = brentq(lambda s: s / 0.41 * math.log(z * g / (0.011 * s * s)) - u, 0.01, 2.0, xtol=1e-14)
    z0 = 0.011 * ustar**2 / g
    expected = ustar / 0.41 * math.log(10.0 / z0)
    assert friction_velocity(u, z) == pytest.approx(ustar, rel=1e-10)
    assert wind_at_10m(u, z) == pytest.approx(expected, rel=1e-10)
    assert 1.08 < expected / u < 1.10  # z0 ~ 1.7e-4 m: the 4 m wind is ~9 % below the 10 m one


def test_limits_and_the_power_law():
    speeds = np.array([0.0, 3.0, 12.0, 25.0, np.nan])
    np.testing.assert_allclose(wind_at_10m(speeds, 10.0), speeds, rtol=1e-12)  # at 10 m: itself
    np.testing.assert_allclose(wind_at_10m(speeds, 4.0, "power"), speeds * 2.5 ** (1 / 7), rtol=1e-12)
    ratio = wind_at_10m(np.array([5.0, 20.0]), 4.0) / np.array([5.0, 20.0])
    assert ratio[1] > ratio[0] > 1.0  # rougher sea at higher speed: a steeper profile


@pytest.mark.parametrize("kwargs, message", [
    ({"height": 0.2}, "anemometer height: expected 0.5-100 m"),
    ({"height": 4.0, "profile": "cubic"}, "wind profile: expected one of log, power"),
    ({"height": 4.0, "charnock": 0.0}, "Charnock constant: expected > 0"),
])
def test_bad_arguments_are_refused(kwargs, message):
    with pytest.raises(WavechainError, match=message):
        wind_at_10m(10.0, **kwargs)
