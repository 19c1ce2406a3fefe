"""The inner-loop autopilot: % commands in, rotor thrusts out (the equations of
:mod:`drake_landing.vehicle.dynamics_kernel`, compiled for float and run as source for
Drake's AutoDiffXd)."""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import BasicVector_, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_landing.common import compiled
from drake_landing.vehicle.dynamics import STATE_SIZE, InnerLoop, check_command, dynamics_kernel


@TemplateSystem.define("Autopilot_", T_list=[float, AutoDiffXd])
def Autopilot_(T):

    class Impl(LeafSystem_[T]):
        """Parrot-style inner loop: roll/pitch in % of the maximum tilt, yaw in % of the
        maximum yaw rate (positive = right), throttle in % of the maximum vertical speed.
        PD attitude loops, a P yaw-rate loop and a gravity/tilt compensated vertical speed loop
        give a body wrench; the mixer turns it into rotor thrusts and saturates each rotor to
        [0, max], so a full pitch command limits the authority left for the other axes.

        Commands outside [-100, 100] % (or NaN) raise :class:`CommandRangeError`: the outer
        loop must saturate its outputs; nothing is clamped silently here.

        .. pydrake_system::

            name: Autopilot
            input_ports:
            - command
            - uav_state
            output_ports:
            - rotor_thrusts
            - saturated_rotors

        - ``command`` (4, %): ``[roll, pitch, yaw, throttle]``.
        - ``uav_state`` (12): the plant's state.
        - ``rotor_thrusts`` (4, N).
        - ``saturated_rotors`` (1): how many rotors are at a limit.
        """

        def _construct(self, inner_loop: InnerLoop, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._loop = inner_loop
            self._params = inner_loop.kernel_params()
            # The source takes AutoDiffXd: how Linearize differentiates the same equations.
            self._equations = dynamics_kernel if T is float else compiled.shared_source(
                "drake_landing.vehicle.dynamics_kernel")
            self._command = self.DeclareVectorInputPort("command", 4)
            self._state = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
            self._thrusts = self.DeclareVectorOutputPort(
                "rotor_thrusts", BasicVector_[T](4), self._calc_thrusts)
            self._saturated = self.DeclareVectorOutputPort(
                "saturated_rotors", BasicVector_[T](1), self._calc_saturated)

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._loop, converter=converter)

        @property
        def inner_loop(self) -> InnerLoop:
            return self._loop

        def command_input_port(self):
            return self._command

        def uav_state_input_port(self):
            return self._state

        def rotor_thrusts_output_port(self):
            return self._thrusts

        def saturated_rotors_output_port(self):
            return self._saturated

        def _solve(self, context):
            cmd = self._command.Eval(context)
            check_command(cmd)
            thrusts = np.empty(4, float if T is float else object)
            saturated = self._equations.rotor_thrusts(self._params, self._state.Eval(context),
                                                      cmd, thrusts)
            if T is not float:  # a saturated rotor's thrust is a constant
                thrusts = np.array([t if isinstance(t, T) else T(t) for t in thrusts])
            return thrusts, saturated

        def _calc_thrusts(self, context, output):
            thrusts, _ = self._solve(context)
            output.SetFromVector(thrusts)

        def _calc_saturated(self, context, output):
            _, saturated = self._solve(context)
            output.SetAtIndex(0, T(saturated))

    return Impl


Autopilot = Autopilot_[None]
