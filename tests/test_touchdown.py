"""The touchdown phase: the UAV's feet on the moving deck in Drake's contact solver decide
whether a landing holds (drake_landing.touchdown), its outcomes against Coulomb's law and
the deck lock, and how a run reports them."""

import dataclasses
import json
import math

import numpy as np
import pytest

from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.schema import Scenario
from drake_landing.studies.touchdown import braking_vehicle, synthetic_start
from drake_landing.touchdown import outcome as oc
from drake_landing.touchdown.phase import simulate_touchdown
from drake_landing.world.settings import DECK_FRONT_BEYOND_PAD_M

T_CONTACT_S = 10.0


def _start(scenario: Scenario, descent_mps: float = 0.5, forward_m: float = 0.0):
    return synthetic_start(scenario, T_CONTACT_S, descent_mps, forward_m)


def _braking(accel_mps2: float, lock: bool = False) -> Scenario:
    """A vehicle at 5 m/s braking to a stop at accel_mps2 0.15 s after contact."""
    return braking_vehicle(accel_mps2, T_CONTACT_S + 0.15, lock)


def test_on_a_steady_vehicle_it_settles_where_it_lands():
    s = Scenario()
    s.platform.speed_mps = 5.0
    record = simulate_touchdown(_start(s), s.landing)
    assert record.outcome == "settled"
    assert record.slide_m < 0.01
    assert record.impact_speed_mps == pytest.approx(0.5, abs=0.02)
    # At rest its four feet share the weight.
    np.testing.assert_allclose(record.foot_loads_n[-1], s.uav.mass_kg * 9.81 / 4, rtol=0.1)
    assert 0 < record.time_to_rest_s < 1.0


def test_braking_beyond_mu_g_slides_it_along_the_deck_unless_the_deck_lock_holds_it():
    """Braking at 8 m/s^2 > mu g = 5.9 m/s^2 (plus the headwind's drag, which holds it
    back at up to 1.4 m/s^2): Coulomb lets the UAV decelerate at mu g only, so it slides
    forward while the vehicle stops (measured: 0.37 m, at rest 1 s after contact). The
    lock's 10 N pull raises the friction it can bear to mu (m g + 10 N) = 7.9 N > m a =
    2.6 N: it stays. At 5 m/s^2 < mu g it stays without one."""
    free = simulate_touchdown(_start(_braking(8.0)), _braking(8.0).landing)
    assert free.outcome == "settled" and free.slide_m > 0.3
    assert free.p_DB_m[-1, 0] > 0.3  # forward, as the vehicle brakes under it
    locked = simulate_touchdown(_start(_braking(8.0, lock=True)),
                                _braking(8.0, lock=True).landing)
    assert locked.locked and locked.outcome == "settled" and locked.slide_m < 0.02
    gentle = simulate_touchdown(_start(_braking(5.0)), _braking(5.0).landing)
    assert not gentle.locked and gentle.outcome == "settled" and gentle.slide_m < 0.02


def test_touchdowns_in_threads_at_once_are_the_serial_ones():
    """A Dask worker flies a run a thread: each thread's touchdowns have their own model
    and context, and give the serial results to the bit."""
    from concurrent.futures import ThreadPoolExecutor
    cases = [(_braking(a), d) for a in (8.0, 5.0) for d in (0.5, 0.9)] * 2

    def fly(case):
        s, descent = case
        r = simulate_touchdown(_start(s, descent), s.landing)
        return r.outcome, r.slide_m, r.peak_foot_load_n, r.p_DB_m[-1].tolist()
    serial = [fly(c) for c in cases]
    with ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(fly, cases))
    assert threaded == serial


def test_it_slides_off_the_front_edge_it_lands_near():
    """Landed 0.3 m ahead of the pad's centre, the same slide takes it past the deck's
    front edge, 0.56 m ahead: the phase ends there."""
    s = _braking(8.0)
    record = simulate_touchdown(_start(s, forward_m=0.3), s.landing)
    assert record.outcome == "slid_off"
    edge = s.platform.pad_size_m / 2 + DECK_FRONT_BEYOND_PAD_M
    assert record.p_DB_m[-1, 0] > edge
    assert record.time_to_rest_s is None


def test_the_outcome_tests_on_the_state_relative_to_the_deck():
    assert math.degrees(oc.tip_angle_rad(0.07, 0.095, 0.0325)) == pytest.approx(65.1, abs=0.1)
    extent = oc.DeckExtent(-2.0, 0.5, 0.8)
    rel = oc.Relative(p_DB=np.array([0.0, 0.0, 0.03]), v_DB=np.zeros(3), w_rel=np.zeros(3),
                      tilt_rad=0.0, clearance_m=0.0, n_D=np.array([0, 0, 1.0]))
    assert oc.failure(rel, extent, 1.0) is None and oc.at_rest(rel, 0.0, 3.0)
    assert not oc.at_rest(rel, 0.5, 3.0)  # motors still pushing
    assert oc.failure(dataclasses.replace(rel, tilt_rad=1.2), extent, 1.0) == "tipped"
    assert oc.failure(dataclasses.replace(rel, p_DB=np.array([0.6, 0, 0.03])), extent,
                      1.0) == "slid_off"
    assert oc.failure(dataclasses.replace(rel, clearance_m=0.06), extent, 1.0) \
        == "bounced_off"


def test_a_run_reports_the_touchdown_under_both_judges(tmp_path):
    from drake_landing.sim.run import run_landing
    s = load_scenario("scenarios/straight_2mps.yaml", ["camera.kind: keypoints"])
    result = run_landing(s, tmp_path / "physics", figures=False)
    assert result["touchdown"]["outcome"] == "settled"
    assert result["safe_touchdown"] and result["safe_touchdown_geometric"]
    saved = json.loads((tmp_path / "physics" / "result.json").read_text())
    assert saved["touchdown"] == result["touchdown"]
    rows = (tmp_path / "physics" / "touchdown.csv").read_text().splitlines()
    assert rows[0].startswith("t_s,foot_load_front_left_n") and len(rows) > 20
    s.landing.judge = "geometric"
    result = run_landing(s, tmp_path / "geometric", figures=False)
    assert result["touchdown"] is None and result["safe_touchdown_geometric"]
    assert not (tmp_path / "geometric" / "touchdown.csv").exists()


@pytest.mark.parametrize("override", ["landing.judge: magic", "landing.spin_down_s: 0",
                                      "landing.contact_time_step_s: 0.05",
                                      "landing.deck_lock_force_n: -1"])
def test_bad_touchdown_settings_are_one_line_errors(override):
    with pytest.raises(ConfigError, match=r"^landing\.\w+: "):
        load_scenario(None, [override])
