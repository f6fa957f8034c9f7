"""No spurious pile-up of wave energy along a coast (issue 16 item 1).

On a sloping shelf under an oblique onshore wind, energy that refraction turns toward the
shore used to leave slowly, because the action limiter measured each step's change from the
state after a fractional refraction step: refraction's share of the change was never
limited, the way out was. A band of high waves grew at 12-20 m depth (Hs 1.6 times the
offshore value, 7.6 m against 4.7 m, in this very set-up). Refraction is now solved inside
the implicit sweep, as SWAN does, and the fractional option measures the limited change from
the start of the step.

The bounds: from the shelf edge (40 m) to 5 m depth, linear shoaling of the 10 s swell has
K_s < 1 (its minimum, 0.91, lies near kd = 1.2), refraction toward the normal of a straight
coast spreads the rays, and the wind adds little over the last 10 km; so no node may exceed
the shelf-edge Hs by more than 10 %. Depth-limited: Hs may not exceed the breaker index
gamma d of Battjes & Janssen (1978) by more than 5 % anywhere (issue 16, Done means); the
energy cap of the breaking term now holds it to gamma d at every node, so the band test is
the first bound, well seaward of where the cap binds.
"""

import numpy as np
import pytest

from hindcast.grid import Grid
from hindcast.model import Model, Wind
from hindcast.parameters import integral_parameters
from hindcast.simulation import Simulation
from hindcast.sources import SourceTerms
from hindcast.spectral import SpectralGrid, jonswap

GAMMA = 0.73  # BattjesJanssen1978 default breaker index


def _shelf(nx=41, ny=8, dx=1000.0, slope_km=10.0):
    """Depth 40 m offshore, a 1:250 slope over the last 10 km, land over the last 2 nodes;
    periodic along the coast (y)."""
    x = np.arange(nx) * dx
    depth = np.minimum(40.0, 40.0 * (x[-3] - x) / (slope_km * 1000.0))
    return Grid.regular(nx, ny, dx, depth=np.tile(depth, (ny, 1)), periodic_y=True), depth


def _run(grid, wind_from, hours, dt, coupled=True, spectral=None, swell=(4.0, 10.0, 30.0)):
    sp = spectral or SpectralGrid(0.04, 0.6, 24, 24)
    hs, tp, to_deg = swell
    boundary = {"west": jonswap(sp, hs, tp, np.deg2rad(to_deg))}
    wind = None if wind_from is None else Wind(20.0, wind_from)
    model = Model(grid, sp, physics=SourceTerms.swan_gen3_komen(), wind=wind, boundary=boundary)
    sim = Simulation(model, dt, initial="default" if wind is not None else "zero", coupled=coupled)
    for _ in range(int(round(hours * 3600.0 / dt))):
        sim.step()
    return integral_parameters(sim.energy.reshape(grid.ny, grid.nx, sp.nfreq, sp.ndir), sp)["hs"]


@pytest.mark.parametrize("coupled", [True, False], ids=["coupled", "fractional"])
def test_no_band_of_high_waves_along_a_shelf_coast(coupled):
    grid, depth = _shelf()
    hs = _run(grid, 300.0, hours=12.0, dt=600.0, coupled=coupled)
    edge = int(np.argmax(depth < 40.0)) - 1  # last node of the flat shelf
    slope = (depth > 5.0) & (depth < 40.0)
    wet = depth > 0
    for row in hs:  # each row along the coast (they differ by the periodic sweeps' lag)
        assert np.max(row[slope]) <= 1.10 * row[edge], (row[edge], row[slope])
        assert np.all(row[wet] <= 1.05 * GAMMA * depth[wet]), row[wet] / depth[wet]


def test_a_1_in_50_beach_is_depth_limited_and_decays_to_the_shore():
    # normal incidence, 2 m / 8 s swell, no wind, dx 10 m
    nx, dx = 74, 10.0
    x = np.arange(nx) * dx
    depth = np.minimum(14.0, (x[-3] - x) / 50.0)
    grid = Grid.regular(nx, 4, dx, depth=np.tile(depth, (4, 1)), periodic_y=True)
    hs = _run(grid, None, hours=1.0, dt=60.0, swell=(2.0, 8.0, 0.0),
              spectral=SpectralGrid(0.05, 0.5, 20, 24))[2]
    assert hs[1] > 1.8  # the swell reaches the beach
    surf = depth <= 4.0
    wet = depth > 0
    # from the break point to the waterline the waves only lose height
    assert np.all(np.diff(hs[surf & wet]) < 0)
    # every wet node holds Hs <= gamma d: Battjes & Janssen alone stays within 5 % of it at
    # 1 m and deeper (0.761 d at 1 m) and passes it shallower (0.85 d at 0.6 m: its bore
    # dissipation scales with d^2), where the energy cap (hs_max_ratio = 1) takes over
    assert np.all(hs[wet] <= GAMMA * depth[wet] * (1.0 + 1e-9)), np.round(hs[wet] / depth[wet], 3)
    inner = wet & (depth < 0.9)
    np.testing.assert_allclose(hs[inner], GAMMA * depth[inner], rtol=1e-4)  # Hs of the output within 3e-5 of the cap's
