"""``LandingTargetSender``: the in-loop estimator's pose sent as MAVLink ``LANDING_TARGET``s
from a simulation (``python -m drake_landing.simulate --mavlink URL``)."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.mavlink.link import MavlinkLink
from drake_landing.mavlink.target import Attitude, Mounting, landing_target

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

UAV_STATE_SIZE = 12


def attitude_from_uav_state(x: np.ndarray) -> Attitude:
    """The simulator's UAV state (world z up, body x forward, y left, z up) as the
    autopilot's ATTITUDE and LOCAL_POSITION_NED (x north along the world's x, FRD body)."""
    return Attitude(roll=float(x[3]), pitch=-float(x[4]), yaw=-float(x[5]),
                    p_N=(float(x[0]), -float(x[1]), -float(x[2])))


class LandingTargetSender(LeafSystem):
    """Sends one LANDING_TARGET a tick: the pad relative to the UAV (the level-stabilised
    camera's estimate, its mounting and the pad's offset from the cue), ``time_usec`` the
    simulated time; ``position_valid`` 1 for a valid estimate, else 0 with nothing else.

    .. pydrake_system::

        name: LandingTargetSender
        input_ports:
        - cue_pose
        - uav_state

    - ``cue_pose`` (10): the estimator's output (layout in ``cue_pose``);
    - ``uav_state`` (12): the UAV's state, for the body frame's roll and pitch (and, with
      ``local_ned``, its heading and position).
    """

    def __init__(self, link: MavlinkLink, mounting: Mounting, period_s: float,
                 frame: str = "body_frd"):
        super().__init__()
        self._link, self._mounting, self._frame = link, mounting, frame
        self._cue_pose = self.DeclareVectorInputPort("cue_pose", CUE_POSE_SIZE)
        self._uav_state = self.DeclareVectorInputPort("uav_state", UAV_STATE_SIZE)
        self.DeclarePeriodicPublishEvent(period_s, 0.0, self._publish)

    def cue_pose_input_port(self):
        return self._cue_pose

    def uav_state_input_port(self):
        return self._uav_state

    def _publish(self, context) -> EventStatus:
        pose = self._cue_pose.Eval(context)
        time_usec = round(context.get_time() * 1e6)
        seen = CuePoseVector(pose)
        if seen.valid < 0.5:
            self._link.send_landing_target(time_usec, None, False)
            return EventStatus.Succeeded()
        target = landing_target(seen.fwd, seen.side, seen.vert, seen.yaw, 0.0, 0.0,
                                self._mounting, self._frame,
                                attitude_from_uav_state(self._uav_state.Eval(context)))
        self._link.send_landing_target(time_usec, target, True)
        return EventStatus.Succeeded()


def add_landing_target_sender(builder, scenario: Scenario, cue_pose_port, uav_state_port,
                              link: MavlinkLink, frame: str = "body_frd") -> LandingTargetSender:
    """A LandingTargetSender in a diagram: the gimballed camera at its mount point, the pad
    where the platform carries it from the cue, one LANDING_TARGET an outer-loop tick."""
    camera, cue = scenario.camera, scenario.cue
    mounting = Mounting(level=True, p_BC_m=(camera.offset_forward_m, 0.0, -camera.offset_up_m),
                        pad_offset_m=(-cue.forward_offset_m, 0.0, cue.height_m))
    sender = builder.AddNamedSystem("landing_target_sender", LandingTargetSender(
        link, mounting, scenario.outer_loop_period_s, frame))
    builder.Connect(cue_pose_port, sender.cue_pose_input_port())
    builder.Connect(uav_state_port, sender.uav_state_input_port())
    return sender
