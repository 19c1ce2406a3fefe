"""The flight mode selector's transition table, on the Drake system with fixed inputs."""

import dataclasses
import math

import numpy as np
import pytest

from drake_landing.control import flight_modes as fm
from drake_landing.control.flight_mode_selector import FlightModeSelector
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.scenario.loading import load_scenario

SCENARIO = load_scenario(None)
PARAMS = fm.ModeParams.from_scenario(SCENARIO)


def with_controller(**changes) -> fm.ModeParams:
    """PARAMS with some of the controller section's settings changed."""
    return dataclasses.replace(PARAMS, controller=dataclasses.replace(PARAMS.controller,
                                                                      **changes))
FWD_SP = fm.forward_setpoint_m(SCENARIO)
PID_CMD = np.array([12.0, 34.0, -5.0, 7.0])


def pose(valid=True, fwd=3.0, side=0.5, active=True, px=0.0):
    p = CuePoseVector(np.zeros(CUE_POSE_SIZE))
    p.valid, p.fwd, p.side = float(valid), fwd, side
    p.filter_active, p.px_offset_x, p.corner_count = float(active), px, 9
    return np.asarray(p)


def uav(z=SCENARIO.controller.takeoff_altitude_m, vx=0.0, vz=0.0):
    x = np.zeros(12)
    x[2], x[6], x[8] = z, vx, vz
    return x


class Selector:
    def __init__(self, params=PARAMS):
        self.system = FlightModeSelector(params, SCENARIO.outer_loop_period_s)
        self.context = self.system.CreateDefaultContext()
        self.system.pid_command_input_port().FixValue(self.context, PID_CMD)

    def tick(self, t, cue_pose, uav_state):
        self.context.SetTime(t)
        self.system.cue_pose_input_port().FixValue(self.context, cue_pose)
        self.system.uav_state_input_port().FixValue(self.context, uav_state)
        self.context.SetDiscreteState(self.system.EvalUniquePeriodicDiscreteUpdate(self.context))
        mode = int(self.system.mode_output_port().Eval(self.context)[0])
        return fm.MODE_NAMES[mode], self.system.command_output_port().Eval(self.context).copy()

    def airborne(self, cue_pose=None):
        """Past take-off with a valid, filtered cue in view."""
        return self.tick(0.0, pose() if cue_pose is None else cue_pose, uav())


def test_takeoff_climbs_then_hands_over():
    s = Selector()
    mode, cmd = s.tick(0.0, pose(), uav(z=0.03))
    assert mode == "takeoff"
    assert cmd[fm.THROTTLE] == pytest.approx(
        PARAMS.controller.takeoff_gain_pct_per_m * (PARAMS.controller.takeoff_altitude_m - 0.03))
    assert list(cmd[:3]) == [0, 0, 0]
    mode, cmd = s.tick(0.1, pose(), uav(vz=0.5))  # At altitude but still climbing fast.
    assert mode == "takeoff"
    mode, cmd = s.tick(0.2, pose(), uav())
    assert mode == "tracking"
    np.testing.assert_array_equal(cmd, PID_CMD)  # The PIDs fly.


def test_takeoff_without_a_cue_starts_scanning():
    s = Selector()
    mode, cmd = s.tick(0.0, pose(valid=False), uav())
    assert mode == "scanning"
    assert cmd[fm.YAW] == PARAMS.controller.scan_yaw_pct  # At rest: turn at once.


def test_brief_dropout_keeps_tracking_then_scanning_holds_then_turns():
    s = Selector()
    assert s.airborne()[0] == "tracking"
    mode, cmd = s.tick(0.2, pose(valid=False), uav(vx=2.0))  # 0.2 s < 0.3 s timeout
    assert mode == "tracking"
    np.testing.assert_array_equal(cmd, PID_CMD)
    mode, cmd = s.tick(0.4, pose(valid=False), uav(vx=2.0))
    assert mode == "scanning"
    # No platform velocity known here: hold station means stop.
    assert cmd[fm.PITCH] == pytest.approx(-PARAMS.controller.scan_brake_gain_pct_per_mps * 2.0)
    assert cmd[fm.YAW] == 0.0  # Not while moving.
    mode, cmd = s.tick(0.5, pose(valid=False), uav(vx=0.1))
    assert cmd[fm.YAW] == 0.0  # Stopped, but holding for scan_hold_s first.
    t_turn = 0.1 + PARAMS.controller.cue_lost_timeout_s + PARAMS.controller.scan_hold_s + 0.05
    mode, cmd = s.tick(t_turn, pose(valid=False), uav(vx=0.1))
    assert cmd[fm.YAW] == PARAMS.controller.scan_yaw_pct  # Held long enough, stopped: scan.
    mode, cmd = s.tick(t_turn + 0.1, pose(), uav())  # One valid detection ends scanning.
    assert mode == "tracking"


def test_lost_from_close_backs_away_climbs_and_turns_after_the_cue():
    s = Selector()
    s.airborne(pose(fwd=1.0, side=0.5, px=-0.4))  # Last seen near the left edge, close.
    mode, cmd = s.tick(0.5, pose(valid=False), uav())
    assert mode == "scanning"
    k = PARAMS.controller
    assert cmd[fm.PITCH] == k.scan_backoff_pitch_pct  # at rest: the back-off alone
    assert cmd[fm.YAW] == -abs(k.scan_yaw_pct)  # slid off the edge: turn left, after it
    # Lost in the final approach: climb towards lost_climb_altitude_m on its own altimeter.
    z = SCENARIO.controller.takeoff_altitude_m
    assert cmd[fm.THROTTLE] == pytest.approx(min(
        100.0, k.takeoff_gain_pct_per_m * (k.lost_climb_altitude_m - z)))


def test_lost_in_mid_view_holds_before_turning():
    s = Selector()
    s.airborne(pose(fwd=3.0, side=0.1, px=0.05))  # In the middle of the image: a blackout.
    mode, cmd = s.tick(0.5, pose(valid=False), uav())
    assert mode == "scanning" and cmd[fm.YAW] == 0.0
    mode, cmd = s.tick(0.5 + PARAMS.controller.scan_hold_s, pose(valid=False), uav())
    assert cmd[fm.YAW] == PARAMS.controller.scan_yaw_pct  # held long enough: scan


def test_scanning_holds_the_platform_velocity_it_last_knew():
    """Lost while flying with a 2 m/s platform: the brake aims at 2 m/s over the ground (the
    platform's last known velocity), with the tilt that holds that pace, not at rest."""
    s = Selector()
    s.airborne()
    s.system.platform_velocity_input_port().FixValue(s.context, np.array([2.0, 0.0]))
    s.tick(0.2, pose(fwd=4.0), uav(vx=2.0))  # valid: remembers the platform velocity
    mode, cmd = s.tick(0.6, pose(valid=False), uav(vx=2.0))
    assert mode == "scanning"
    hold = fm.hold_tilt_pct(PARAMS, 2.0, 0.0)[1]
    assert cmd[fm.PITCH] == pytest.approx(hold) and hold > 0
    assert cmd[fm.THROTTLE] == 0.0  # last seen 4 m out: not the final approach, no climb


@pytest.mark.parametrize("px,roll", [(0.2, 10.0), (-0.3, -10.0), (0.1, 0.0), (-0.14, 0.0)])
def test_directional_approach_while_the_filter_fills(px, roll):
    s = Selector()
    mode, cmd = s.airborne(pose(active=False, px=px))
    assert mode == "directional"
    assert cmd[fm.ROLL] == roll and cmd[fm.YAW] == 0.0
    assert cmd[fm.PITCH] == PID_CMD[fm.PITCH] and cmd[fm.THROTTLE] == PID_CMD[fm.THROTTLE]


def test_directional_approach_at_range():
    s = Selector()
    mode, cmd = s.airborne(pose(fwd=PARAMS.controller.directional_range_m + 1.0, px=0.25))
    assert mode == "directional" and cmd[fm.ROLL] == 10.0


def test_collision_prevention_past_the_pad_centre():
    s = Selector()
    mode, cmd = s.airborne(pose(fwd=FWD_SP - 0.3, side=0.5))
    assert mode == "collision"
    assert cmd[fm.PITCH] == PARAMS.controller.collision_pitch_pct  # min(34, -10)
    assert cmd[fm.ROLL] == PID_CMD[fm.ROLL]


def test_immediate_landing_inside_the_threshold_is_latched():
    """The paper's trigger (landing_predicted_fraction 0): inside the box, land."""
    s = Selector(with_controller(landing_predicted_fraction=0.0))
    thr = SCENARIO.landing.threshold_m
    mode, _ = s.airborne(pose(fwd=FWD_SP + thr * 1.1, side=0.0))
    assert mode == "tracking"  # Just outside.
    mode, cmd = s.tick(0.1, pose(fwd=FWD_SP + thr * 0.9, side=-thr * 0.9), uav())
    assert mode == "landing"
    assert cmd[fm.THROTTLE] == PARAMS.controller.landing_throttle_pct
    np.testing.assert_array_equal(cmd[:3], PID_CMD[:3])
    mode, cmd = s.tick(0.2, pose(fwd=FWD_SP + 0.5, side=0.4), uav(z=0.98))
    assert mode == "landing" and cmd[fm.THROTTLE] == -100  # Latched.
    timing = s.system.timing_output_port().Eval(s.context)
    assert timing[0] == 0.0 and timing[1] == pytest.approx(0.1)


def test_predictive_landing_waits_for_a_touchdown_inside():
    s = Selector()
    thr = SCENARIO.landing.threshold_m
    s.airborne(pose(fwd=FWD_SP + 0.5, side=0.0))
    # Entering the box at 1 m/s: the predicted touchdown point is past the far edge.
    mode, _ = s.tick(0.1, pose(fwd=FWD_SP + 0.9 * thr, side=0.0), uav())
    assert mode == "tracking"
    timing = s.system.timing_output_port().Eval(s.context)
    assert timing[1] == pytest.approx(0.1)  # The threshold was reached, though.
    mode, _ = s.tick(0.2, pose(fwd=FWD_SP + 0.3 * thr, side=0.0), uav())
    assert mode == "tracking"  # Still closing at 0.9 m/s.
    mode, _ = s.tick(0.3, pose(fwd=FWD_SP + 0.2 * thr, side=0.0), uav())
    assert mode == "landing"  # Slow now: touchdown predicted near the centre.
    # At speed, the aim point leads: the drop falls back by (drag / m) t^2 / 2.
    assert fm.fall_back_m(PARAMS, uav(vx=8.5)) == pytest.approx(0.039, abs=0.002)


def test_landing_needs_the_filter():
    s = Selector()
    mode, _ = s.airborne(pose(fwd=FWD_SP, side=0.0, active=False))
    assert mode == "directional"


def test_hold_tilt_balances_drag_at_the_configured_top_speed():
    """At max_speed_mps the drag equals m g tan(max tilt): the hold pitch is the full
    command times the feedforward fraction; sideways motion needs the same roll."""
    top = SCENARIO.uav.max_speed_mps
    roll, pitch = fm.hold_tilt_pct(PARAMS, top, 0.0)
    assert roll == pytest.approx(0.0) and pitch == pytest.approx(
        100.0 * PARAMS.controller.drag_feedforward_fraction)
    roll, pitch = fm.hold_tilt_pct(PARAMS, 0.0, -top)  # Moving right: roll right.
    assert roll == pytest.approx(100.0 * PARAMS.controller.drag_feedforward_fraction)
    assert fm.hold_tilt_pct(PARAMS, 0.0, 0.0) == (0.0, 0.0)


def test_platform_velocity_from_own_velocity_and_cue_rates():
    x = uav(vx=3.0)
    x[5] = 0.0
    # Closing on the cue at 1 m/s while the cue drifts right at 0.2 m/s: the platform does
    # 2 m/s forward and 0.2 m/s to the right (-0.2 left).
    forward, left = fm.platform_velocity(x, fwd_rate=-1.0, side_rate=0.2)
    assert forward == pytest.approx(2.0) and left == pytest.approx(-0.2)


def test_collision_after_a_gap_uses_no_stale_rate():
    """A rate across a dropout would be a jump, not a velocity: after one, the collision
    pitch is the plain -10 % (it once came out at -237 %)."""
    s = Selector()
    s.airborne(pose(fwd=FWD_SP + 3.0))
    s.tick(0.1, pose(valid=False), uav(vx=1.0))
    mode, cmd = s.tick(0.2, pose(fwd=FWD_SP - 0.5), uav(vx=1.0))
    assert mode == "collision"
    assert cmd[fm.PITCH] == PARAMS.controller.collision_pitch_pct


def test_predicted_fraction_relaxes_to_its_maximum():
    """Half the box when it is first reached, the whole box after landing_predicted_relax_s:
    noise at speed can delay the landing but not hold it off for ever."""
    p = with_controller(landing_predicted_fraction=0.5, landing_predicted_relax_s=10.0,
                        landing_predicted_max_fraction=1.0)
    assert fm.predicted_fraction(p, 0.0) == 0.5
    assert fm.predicted_fraction(p, 5.0) == pytest.approx(0.75)
    assert fm.predicted_fraction(p, 30.0) == 1.0
    capped = with_controller(landing_predicted_fraction=0.5, landing_predicted_relax_s=10.0,
                             landing_predicted_max_fraction=0.8)
    assert fm.predicted_fraction(capped, 5.0) == pytest.approx(0.65)
    assert fm.predicted_fraction(capped, 30.0) == pytest.approx(0.8)
    assert fm.predicted_fraction(p, math.nan) == 0.5  # threshold not reached yet
    never = with_controller(landing_predicted_fraction=0.5, landing_predicted_relax_s=0.0,
                            landing_predicted_max_fraction=1.0)
    assert fm.predicted_fraction(never, 30.0) == 0.5


def test_predicted_side_drift_uses_the_platform_velocity_when_given():
    """Inside the box, two estimates whose difference says the UAV drifts back towards the
    centre, while its own velocity says it moves out at 0.3 m/s: on the estimates alone the
    landing fires; with the tracker's platform velocity (at rest here) the predicted point
    is outside and it waits."""
    box = PARAMS.threshold_m
    side0, side1 = 0.55 * box, 0.45 * box  # estimates: moving in

    def run(platform_velocity):
        system = FlightModeSelector(PARAMS, SCENARIO.outer_loop_period_s)
        context = system.CreateDefaultContext()
        system.pid_command_input_port().FixValue(context, PID_CMD)
        if platform_velocity is not None:
            system.platform_velocity_input_port().FixValue(context, platform_velocity)
        mode = None
        for t, side in ((0.0, side0), (0.1, side1)):
            context.SetTime(t)
            system.cue_pose_input_port().FixValue(context, pose(fwd=FWD_SP, side=side))
            x = uav()
            x[7] = 0.3  # moving left at 0.3 m/s: the cue, to its right, moves further right
            system.uav_state_input_port().FixValue(context, x)
            context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))
            mode = fm.MODE_NAMES[int(system.mode_output_port().Eval(context)[0])]
        return mode

    assert run(None) == "landing"
    assert run(np.zeros(2)) == "tracking"
    assert run(np.full(2, np.nan)) == "landing"  # unknown: back to the estimates


def test_keep_in_view_turns_towards_the_cue():
    """The cue 5 m ahead and 2 m to the right of the camera's heading (relative yaw 0): turn
    right (a positive command) at about the bearing per second; head-on: no turn."""
    right = fm.keep_in_view_yaw_pct(PARAMS, 5.0, 2.0, 0.0)
    assert right == pytest.approx(100 * math.atan2(2.0, 5.0) / PARAMS.max_yaw_rate_rad_s)
    assert fm.keep_in_view_yaw_pct(PARAMS, 5.0, -2.0, 0.0) == pytest.approx(-right)
    # Camera turned right of the cue's normal by the line of sight's angle: looking at it.
    assert fm.keep_in_view_yaw_pct(PARAMS, 5.0, 2.0, math.atan2(2.0, 5.0)) == \
        pytest.approx(0.0, abs=1e-9)


def test_lost_with_a_trusted_prediction_flies_to_the_cue_instead_of_turning():
    """Lost for longer than the timeout: with the relative-state filter's prediction (the
    cue 8 m ahead, 3 m to the right, the platform at rest) the UAV pitches forward and rolls
    right towards the stand-off point and turns right to face the cue; without it, the
    paper's scan brakes (the UAV at rest: level) and turns on the spot."""
    state = fm.initial_state()
    state[0] = fm.TRACKING
    state[1] = 0.0  # last valid at t = 0
    prediction = np.array([1.0, 8.0, 3.0, 0.0, 0.0, 0.0])
    lost = pose(valid=False)
    s = fm.step(PARAMS, state, 1.0, lost, uav(), prediction=prediction)
    roll, pitch, yaw, throttle = s[9:13]
    assert fm.mode_of(s) == fm.SCANNING
    assert pitch > 10 and roll > 5 and yaw > 10 and throttle == 0.0
    untrusted = fm.step(PARAMS, state, 1.0, lost, uav(), prediction=np.r_[0.0, prediction[1:]])
    assert abs(untrusted[9]) < 1e-9 and abs(untrusted[10]) < 1e-9  # brakes at rest


def test_the_predicted_side_must_be_inside_by_its_velocitys_spread():
    """A touchdown predicted 1 cm inside the limit latches on a certain rate, not on one
    whose extrapolation over the lead is uncertain by more than that."""
    uav_state = uav()
    lead = PARAMS.estimate_age_s + PARAMS.fall_time_s
    limit = fm.predicted_fraction(PARAMS, 0.0) * PARAMS.threshold_m
    side = limit - 0.01
    fwd = -fm.fall_back_m(PARAMS, uav_state)  # the fall-back brings it to the centre
    args = (PARAMS, fwd, side, fwd, side, uav_state, 0.0, np.zeros(2))
    assert fm._touchdown_predicted_inside(*args)
    assert fm._touchdown_predicted_inside(*args, (0.0, 0.5 * 0.01 / lead))
    assert not fm._touchdown_predicted_inside(*args, (0.0, 2.0 * 0.01 / lead))
    assert fm._touchdown_predicted_inside(*args, (math.nan, math.nan))  # unknown: as without
    # Forward: the point predicted at the centre has the whole limit for its spread.
    assert fm._touchdown_predicted_inside(*args, (0.9 * limit / lead, 0.0))
    assert not fm._touchdown_predicted_inside(*args, (1.1 * limit / lead, 0.0))
