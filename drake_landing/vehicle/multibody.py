"""The UAV as a Drake multibody model: ``models/anafi.sdf`` parsed into a ``MultibodyPlant``
(a free body with its feet's contact geometry), its mass and inertia set from
:class:`~drake_landing.vehicle.settings.UavParams`, and :class:`UavWrench`, the system that
applies the rotors', the drag's and an external force to it from the same equations as
:class:`~drake_landing.vehicle.plant.UavPlant` (``dynamics_kernel.wrench``)."""

from __future__ import annotations

import functools
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.math import SpatialForce, SpatialVelocity
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.multibody.tree import RotationalInertia, SpatialInertia
from pydrake.systems.framework import LeafSystem

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.common.geometry_util import add_model
from drake_landing.vehicle.dynamics import RigidBodyModel, dynamics_kernel
from drake_landing.vehicle.settings import UavParams
from drake_landing.vehicle.vectors import STATE_SIZE, UavState

UAV_MODEL_FILE = "anafi.sdf"
UAV_BODY = "body"


def add_uav(plant, model_name: str = "uav", friction: float | None = None,
            params: UavParams | None = None):
    """Parses the UAV's model into plant (before Finalize); returns its body. Gravity is
    set to the package's (``GRAVITY_MPS2``, world -z). friction: the feet's Coulomb
    coefficient instead of the model's. params: a UAV whose rotor hubs and body differ
    from the model's (:func:`uav_model_text`)."""
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, -GRAVITY_MPS2])
    edit = None if params is None else functools.partial(uav_model_text, params=params)
    return add_model(plant, UAV_MODEL_FILE, model_name, UAV_BODY, friction, edit)


_CORNERS = {"front_left": (1, 1), "front_right": (1, -1), "rear_right": (-1, -1),
            "rear_left": (-1, 1)}


def uav_model_text(text: str, params: UavParams) -> str:
    """The UAV model's SDFormat with params' geometry: the body box body_size_m, each rotor
    hub at (+-rotor_x_m, +-rotor_y_m) with its arm from the body's centre and its leg and
    foot under it, the foot's lowest point on the body's underside (the touchdown box's)."""
    import xml.etree.ElementTree as ET
    ET.register_namespace("drake", "http://drake.mit.edu")  # Drake reads "drake:" names
    root = ET.fromstring(text)
    length, width, height = params.body_size_m
    half = height / 2
    for element in root.iter():
        name = element.get("name", "")
        if element.tag == "visual" and name == "body":
            element.find("geometry/box/size").text = f"{length!r} {width!r} {height!r}"
        corner = next((c for c in _CORNERS if name.endswith(c)), None)
        if corner is None or element.tag not in ("visual", "collision"):
            continue
        sx, sy = _CORNERS[corner]
        x, y = sx * params.rotor_x_m, sy * params.rotor_y_m
        pose = element.find("pose")
        if name.startswith("arm_"):
            arm = math.hypot(x, y)
            pose.text = f"{x / 2!r} {y / 2!r} 0 0 0 {math.atan2(y, x)!r}"
            box = element.find("geometry/box/size")
            box.text = " ".join([repr(arm)] + box.text.split()[1:])
        elif name.startswith("rotor_"):
            pose.text = f"{x!r} {y!r} {_z(pose)!r} 0 0 0"
        elif name.startswith("leg_"):
            radius = _foot_radius(root)
            leg = half - radius
            pose.text = f"{x!r} {y!r} {-leg / 2!r} 0 0 0"
            element.find("geometry/cylinder/length").text = repr(leg)
        elif name.startswith("foot_"):
            radius = float(element.find("geometry/sphere/radius").text)
            pose.text = f"{x!r} {y!r} {-half + radius!r} 0 0 0"
    return ET.tostring(root, encoding="unicode")


def _z(pose) -> float:
    return float(pose.text.split()[2])


def _foot_radius(root) -> float:
    foot = next(c for c in root.iter("collision") if c.get("name", "").startswith("foot_"))
    return float(foot.find("geometry/sphere/radius").text)


def set_uav_inertia(plant, context, body, params: UavParams) -> None:
    """The scenario's mass and principal moments of inertia (about the centre of mass, the
    body frame's origin) in the plant's context."""
    inertia = RotationalInertia(*params.inertia_diag_kgm2)
    body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(
        params.mass_kg, np.zeros(3), inertia))


def uav_state(plant, context, body) -> np.ndarray:
    """The body's state in the UAV's layout (:data:`~drake_landing.vehicle.vectors.UavState`):
    position, RollPitchYaw, world velocity and body rates."""
    X_WB = plant.EvalBodyPoseInWorld(context, body)
    V_WB = plant.EvalBodySpatialVelocityInWorld(context, body)
    return _state(X_WB, V_WB)


def set_uav_state(plant, context, body, x) -> None:
    """Puts the body at the UAV state x (12, :data:`~drake_landing.vehicle.vectors.UavState`)."""
    s = UavState(np.asarray(x, float))
    X_WB = RigidTransform(RollPitchYaw(s.rpy), s.p_WB)
    plant.SetFreeBodyPose(context, body, X_WB)
    plant.SetFreeBodySpatialVelocity(context, body,
                                     SpatialVelocity(X_WB.rotation() @ s.w_WB_B, s.v_WB))


def _state(X_WB, V_WB) -> np.ndarray:
    x = UavState(np.empty(STATE_SIZE))
    x.p_WB = X_WB.translation()
    x.rpy = RollPitchYaw(X_WB.rotation()).vector()
    x.v_WB = V_WB.translational()
    x.w_WB_B = X_WB.rotation().inverse() @ V_WB.rotational()
    return np.asarray(x)


class UavWrench(LeafSystem):
    """The rotors', the drag's and an external force on the UAV's body, as a multibody plant
    applies them: the same equations as ``UavPlant``'s (``dynamics_kernel.wrench``), gravity
    the plant's.

    .. pydrake_system::

        name: UavWrench
        input_ports:
        - body_poses
        - body_spatial_velocities
        - rotor_thrusts
        - external_force
        - wind_velocity
        output_ports:
        - applied_spatial_force

    - ``body_poses``, ``body_spatial_velocities``: the plant's outputs of those names.
    - ``rotor_thrusts`` (4, N), ``external_force`` (3, N, world; optional),
      ``wind_velocity`` (3, m/s, world; optional): as ``UavPlant``'s.
    - ``applied_spatial_force``: for the plant's input of that name (at the body's centre
      of mass).
    """

    def __init__(self, body, model: RigidBodyModel):
        super().__init__()
        self._index = body.index()
        self._params = model.kernel_params()
        self._poses = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._velocities = self.DeclareAbstractInputPort(
            "body_spatial_velocities", AbstractValue.Make([SpatialVelocity()]))
        self._thrusts = self.DeclareVectorInputPort("rotor_thrusts", 4)
        self._force = self.DeclareVectorInputPort("external_force", 3)
        self._wind = self.DeclareVectorInputPort("wind_velocity", 3)
        self._output = self.DeclareAbstractOutputPort(
            "applied_spatial_force",
            lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def body_poses_input_port(self):
        return self._poses

    def body_spatial_velocities_input_port(self):
        return self._velocities

    def rotor_thrusts_input_port(self):
        return self._thrusts

    def external_force_input_port(self):
        return self._force

    def wind_velocity_input_port(self):
        return self._wind

    def applied_spatial_force_output_port(self):
        return self._output

    def _optional(self, port, context) -> np.ndarray:
        return np.asarray(port.Eval(context), float) if port.HasValue(context) \
            else np.zeros(3)

    def _calc(self, context, output):
        X_WB = self._poses.Eval(context)[self._index]
        x = _state(X_WB, self._velocities.Eval(context)[self._index])
        wrench = np.empty(6)  # [force (world), torque (body)]
        dynamics_kernel.wrench(self._params, x, np.asarray(self._thrusts.Eval(context), float),
                               self._optional(self._force, context),
                               self._optional(self._wind, context), wrench)
        applied = ExternallyAppliedSpatialForce()
        applied.body_index = self._index
        applied.p_BoBq_B = np.zeros(3)
        applied.F_Bq_W = SpatialForce(X_WB.rotation() @ wrench[3:], wrench[:3])
        output.set_value([applied])
