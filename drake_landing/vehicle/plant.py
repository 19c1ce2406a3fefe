"""The quadrotor rigid body with rotor thrust inputs and aerodynamic drag: the equations of
:mod:`drake_landing.vehicle.dynamics_kernel`, compiled for float and run as source for
Drake's AutoDiffXd."""

from __future__ import annotations

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.systems.framework import ContinuousStateIndex, LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_landing.common import compiled
from drake_landing.vehicle.dynamics import STATE_SIZE, RigidBodyModel, dynamics_kernel


@TemplateSystem.define("UavPlant_", T_list=[float, AutoDiffXd])
def UavPlant_(T):

    class Impl(LeafSystem_[T]):
        """Quadrotor rigid body (Parrot Anafi class) with drag, scalar-convertible so that
        ``Linearize`` works on it.

        .. pydrake_system::

            name: UavPlant
            input_ports:
            - rotor_thrusts
            - external_force
            - wind_velocity
            output_ports:
            - state

        - ``rotor_thrusts`` (4, N): thrust of each rotor, order front-left, front-right,
          rear-right, rear-left. Used as given: the autopilot's mixer enforces the limits.
        - ``external_force`` (3, N, world frame): optional; zero if unconnected.
        - ``wind_velocity`` (3, m/s, world frame): the air's velocity, which the drag acts
          relative to; optional, still air if unconnected.
        - ``state`` (12): ``[p_WB (m), rpy (rad), v_WB (m/s), w_WB_B (rad/s)]``, see
          :mod:`drake_landing.vehicle.dynamics`.
        """

        def _construct(self, model: RigidBodyModel, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._model = model
            self._params = model.kernel_params()
            # The source takes AutoDiffXd: how Linearize differentiates the same equations.
            self._equations = dynamics_kernel if T is float else compiled.shared_source(
                "drake_landing.vehicle.dynamics_kernel")
            self._dtype = float if T is float else object
            self._thrusts = self.DeclareVectorInputPort("rotor_thrusts", 4)
            self._force = self.DeclareVectorInputPort("external_force", 3)
            self._wind = self.DeclareVectorInputPort("wind_velocity", 3)
            self.DeclareContinuousState(STATE_SIZE)
            # Copied by Drake in C++: a Python copy here ran at every derivative evaluation.
            self._state = self.DeclareStateOutputPort("state", ContinuousStateIndex(0))

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._model, converter=converter)

        @property
        def model(self) -> RigidBodyModel:
            return self._model

        def rotor_thrusts_input_port(self):
            return self._thrusts

        def external_force_input_port(self):
            return self._force

        def wind_velocity_input_port(self):
            return self._wind

        def state_output_port(self):
            return self._state

        def DoCalcTimeDerivatives(self, context, derivatives):
            x = context.get_continuous_state_vector().CopyToVector()
            u = self._thrusts.Eval(context)
            still = np.zeros(3, self._dtype)
            force = self._force.Eval(context) if self._force.HasValue(context) else still
            wind = self._wind.Eval(context) if self._wind.HasValue(context) else still
            xdot = np.empty(STATE_SIZE, self._dtype)
            self._equations.body_derivatives(self._params, x, u, force, wind, xdot)
            derivatives.get_mutable_vector().SetFromVector(xdot)

    return Impl


UavPlant = UavPlant_[None]
