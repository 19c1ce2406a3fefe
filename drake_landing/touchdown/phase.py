"""One touchdown as contact physics: from the flight's state at first contact to rest on the
deck (or off it) in the touchdown model (:mod:`.model`), with its record."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drake_landing.common import compiled
from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.monitor.settings import LandingConfig
from drake_landing.touchdown import outcome as oc
from drake_landing.touchdown.model import ModelKey, TouchdownModel, touchdown_model
from drake_landing.vehicle.dynamics import dynamics_kernel
from drake_landing.vehicle.multibody import set_uav_inertia, set_uav_state
from drake_landing.vehicle.settings import UavParams
from drake_landing.world.platform_model import platform_model_text

_kernel = oc.contact_kernel
_linalg = compiled.load("drake_landing.common.linalg_kernel")

START_CLEARANCE_M = 0.0005  # the lowest foot this far above the deck when physics takes over
MAX_BACKUP_S = 0.05  # how far back along its path the UAV is moved to get there
LOCK_SPEED_MPS = 0.05  # the deck lock engages below this speed on the deck, feet all down


@dataclass
class TouchdownRecord:
    """What the touchdown phase found, and its histories (time from first contact)."""
    outcome: str  # one of outcome.OUTCOMES
    impact_speed_mps: float  # closing on the deck along its normal at first contact
    peak_foot_load_n: float  # the largest normal force on one foot
    slide_m: float  # how far the UAV moved on the deck, first contact to the end
    time_to_rest_s: float | None  # first contact to the start of the rest (None: never)
    duration_s: float  # the phase's simulated time
    locked: bool = False  # the deck lock engaged
    times_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    foot_loads_n: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    p_DB_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))  # UAV on the deck
    deck_states: np.ndarray = field(default_factory=lambda: np.zeros((0, 12)))
    thrust_n: np.ndarray = field(default_factory=lambda: np.zeros(0))
    uav_states: np.ndarray = field(default_factory=lambda: np.zeros((0, 12)))  # world
    t_first_contact_s: float = 0.0  # the scenario's time at the first foot's contact

    def summary(self) -> dict:
        """result.json's ``touchdown``."""
        return {"outcome": self.outcome, "impact_speed_mps": self.impact_speed_mps,
                "peak_foot_load_n": self.peak_foot_load_n, "slide_m": self.slide_m,
                "time_to_rest_s": self.time_to_rest_s, "duration_s": self.duration_s,
                "deck_locked": self.locked}


def _relative(model: TouchdownModel, x, platform_state) -> oc.Relative:
    x = np.ascontiguousarray(x, float)  # UavState's layout
    R_WB = np.empty((3, 3))
    _linalg.rotation_rpy(x[3], x[4], x[5], R_WB)
    return oc.relative_state(platform_state, x, R_WB, model.foot_points_B,
                             model.foot_radius_m)


def start_state(model: TouchdownModel, path, t_contact: float, x_contact):
    """(t0, x0): the UAV moved back along its velocity (at most MAX_BACKUP_S) and, if
    still needed, up along the deck's normal, so its lowest foot is START_CLEARANCE_M
    above the deck at t0: the flight finds first contact a few millimetres deep."""
    x0 = np.array(x_contact, float)
    rel = _relative(model, x0, path.state(t_contact))
    closing = -rel.v_DB[2]
    backup = 0.0
    if closing > 0:
        backup = min((START_CLEARANCE_M - rel.clearance_m) / closing, MAX_BACKUP_S)
        backup = max(backup, 0.0)
    t0 = t_contact - backup
    x0[:3] -= backup * x0[6:9]
    deck = path.state(t0)
    rel = _relative(model, x0, deck)
    if rel.clearance_m < START_CLEARANCE_M:
        x0[:3] += (START_CLEARANCE_M - rel.clearance_m) * rel.n_D
    return t0, x0


def deck_table(path, times) -> tuple[np.ndarray, np.ndarray]:
    """The deck at each time: its free body's [q (quaternion w x y z, position), v (angular,
    translational; world)] (n, 13), and the platform states (n, 12)."""
    states = np.ascontiguousarray(np.atleast_2d(path.states(times)))
    q_v = np.empty((len(states), 13))
    _kernel.deck_coordinates(states, q_v)
    return q_v, states


class _DeckTrack:
    """The deck's prescribed motion, tabulated a chunk of steps at a time: at step k's
    start its pose and, at the step's middle, its velocity (the pose the step ends on is
    then the trajectory's to second order); the platform state at step k's end. All in
    the inertial frame moving at the deck's velocity at t0, v0 (Galilean: the same
    physics, and the deck's momentum no longer dominates the contact solver's
    convergence test)."""

    CHUNK = 32

    def __init__(self, path, t0: float, h: float):
        self._path, self._t0, self._h = path, t0, h
        self.t0 = t0  # the phase's start (the moving frame's origin time)
        self._first = None
        self.v0 = np.asarray(path.state(t0)[4:7], float)

    def _shifted(self, times):
        q_v, states = deck_table(self._path, times)
        shift = np.outer(times - self._t0, self.v0)
        q_v[:, 4:7] -= shift
        q_v[:, 10:13] -= self.v0
        states[:, 0:3] -= shift
        states[:, 4:7] -= self.v0
        return q_v, states

    def _load(self, k: int) -> None:
        first = k - k % self.CHUNK
        times = self._t0 + self._h * np.arange(first, first + self.CHUNK + 1)
        q, self._states = self._shifted(times)
        v, _ = self._shifted(times + self._h / 2)
        self._qv = np.column_stack([q[:, :7], v[:, 7:]])
        self._first = first

    def unshifted(self, states: np.ndarray, times, velocity_at: int = 4) -> np.ndarray:
        """States of the moving frame back in the world: positions in columns 0:3, the
        velocity at velocity_at:velocity_at + 3 (4: the platform's layout, 6: UavState's)."""
        out = np.array(states, float)
        out[:, 0:3] += np.outer(np.asarray(times) - self._t0, self.v0)
        out[:, velocity_at:velocity_at + 3] += self.v0
        return out

    def qv(self, k: int) -> np.ndarray:
        """The deck's free-body [q, v] for step k (from step k's start)."""
        if self._first is None or not self._first <= k < self._first + self.CHUNK:
            self._load(k)
        return self._qv[k - self._first]

    def state(self, k: int) -> np.ndarray:
        """The platform state at the end of step k - 1 (the start of step k)."""
        if self._first is None or not self._first <= k <= self._first + self.CHUNK:
            self._load(k)
        return self._states[k - self._first]


def _foot_loads(model: TouchdownModel, context, port=None) -> np.ndarray:
    """The normal force on each foot (N): the contact force's size (the friction part is
    within mu of it; the figure and the peak load want the normal one)."""
    port = port or model.plant.get_contact_results_output_port()
    results = port.Eval(context)
    loads = np.zeros(4)
    foot_of = model.feet.get
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        pair = info.point_pair()
        foot = foot_of(pair.id_A)
        if foot is None:
            foot = foot_of(pair.id_B)
        if foot is not None:
            loads[foot] += abs(info.contact_force() @ pair.nhat_BA_W)
    return loads


def model_key(scenario, geometry) -> ModelKey:
    """The touchdown model of a scenario (its deck), from its TouchdownGeometry."""
    rear, front = geometry.deck_x_range_m
    uav = scenario.uav
    text = platform_model_text(scenario.platform, scenario.cue,
                               2 * geometry.cue_half_m)
    return ModelKey(extent=oc.DeckExtent(rear, front, geometry.deck_half_width_m),
                    time_step_s=scenario.landing.contact_time_step_s, platform_sdf=text,
                    uav_geometry_m=(uav.rotor_x_m, uav.rotor_y_m, *map(float, uav.body_size_m)))


def _reset(model: TouchdownModel, uav: UavParams, x0) -> object:
    simulator = model.simulator
    root = simulator.get_mutable_context()
    root.SetTimeStateAndParametersFrom(model.default_context)
    context = model.plant.GetMyMutableContextFromRoot(root)
    set_uav_inertia(model.plant, context, model.uav, uav)
    set_uav_state(model.plant, context, model.uav, x0)
    simulator.Initialize()
    return context


@dataclass(frozen=True)
class TouchdownStart:
    """Where a touchdown starts: the flight's state at first contact and what flies on."""
    key: ModelKey
    inner_loop: object  # the UAV's InnerLoop: the rotors' and drag's equations
    uav: UavParams
    path: object  # the platform's PlatformPath
    t_contact: float
    x_contact: np.ndarray  # the UAV's state (12) then
    thrusts_n: np.ndarray  # its rotors' (4) then
    air_velocity_mps: np.ndarray  # the air's (world), held through the touchdown


def simulate_touchdown(start: TouchdownStart, landing: LandingConfig) -> TouchdownRecord:
    """Flies the touchdown from the UAV's state at first contact, its rotors spinning down
    with ``landing.spin_down_s``, until it rests on the deck (``settled``), has tipped,
    slid off or bounced off, or ``landing.max_touchdown_s`` has passed."""
    key, uav = start.key, start.uav
    model = touchdown_model(key)
    h = key.time_step_s
    t0, x0 = start_state(model, start.path, start.t_contact, start.x_contact)
    steps = int(math.ceil(landing.max_touchdown_s / h))
    deck = _DeckTrack(start.path, t0, h)
    x0[6:9] -= deck.v0
    context = _reset(model, uav, x0)
    stepper = _Stepper(model, context, start.inner_loop,
                       np.asarray(start.air_velocity_mps, float) - deck.v0)
    thrust0 = np.asarray(start.thrusts_n, float)
    thrust_sum = float(thrust0.sum())
    weight = uav.mass_kg * GRAVITY_MPS2
    feet = model.foot_points_B
    limits = oc.limits(key.extent, oc.tip_angle_rad(
        float(np.min(np.abs(feet[:, 0]))), float(np.min(np.abs(feet[:, 1]))),
        float(-feet[0, 2] + model.foot_radius_m)))
    rel0 = _relative(model, x0, deck.state(0))
    rel, R_WD = np.zeros(_kernel.REL_SIZE), np.zeros((3, 3))
    history = _History(steps)
    rest_since, result, lock, locked = None, None, np.zeros(3), False
    for k in range(1, steps + 1):
        decay = math.exp(-(k - 0.5) * h / landing.spin_down_s)
        thrusts, thrust = thrust0 * decay, thrust_sum * decay
        x, R_WB, loads = stepper.step(k * h, deck.qv(k - 1), thrusts, lock)
        deck_state = deck.state(k)
        _kernel.relative(deck_state, x, R_WB, feet, model.foot_radius_m, R_WD, rel)
        history.add(k * h, loads, rel[0:3], thrust, x, deck_state)
        verdict = _kernel.verdict(rel, limits, thrust, weight)
        result = oc.failure_of(verdict)
        if result is not None:
            break
        if landing.deck_lock and (locked or (np.all(loads > 0)
                                             and rel[3:6] @ rel[3:6] < LOCK_SPEED_MPS**2)):
            locked, lock = True, -landing.deck_lock_force_n * rel[11:14]  # along the normal
        if verdict == _kernel.AT_REST:
            rest_since = k * h if rest_since is None else rest_since
            if k * h - rest_since >= oc.REST_HOLD_S - 1e-9:
                result = "settled"
                break
        else:
            rest_since = None
    if result is None:
        result = "sliding" if rel[10] <= oc.CONTACT_CLEARANCE_M else "airborne"
    return history.record(result, rel0, oc.Relative.from_array(rel), h, locked,
                          rest_since, deck)


class _Stepper:
    """Steps the touchdown model by one time step: the deck put on its trajectory, the
    rotors', drag's and lock's force on the UAV applied, the UAV's state and foot loads
    read back."""

    def __init__(self, model: TouchdownModel, context, inner_loop, air_velocity):
        self.model, self.context = model, context
        self._params = inner_loop.kernel_params()
        self._air = air_velocity
        self._deck = model.deck.model_instance()
        self._uav = model.uav.model_instance()
        root = model.simulator.get_mutable_context()
        self._diagram = model.simulator.get_system()
        self._root = root
        self._wrench = np.empty(6)
        # The rotors', drag's and lock's wrench as the UAV's generalized forces (its free
        # joint's [torque, force] at its centre of mass, world frame), written in place.
        self._generalized = np.zeros(model.plant.num_velocities())
        start = model.uav.floating_velocities_start_in_v()
        self._torque, self._force = slice(start, start + 3), slice(start + 3, start + 6)
        self._fixed = self._diagram.GetInputPort("applied_generalized_force").FixValue(
            root, self._generalized)
        self._contact_results = model.plant.get_contact_results_output_port()
        self._x, self._R_WB = np.empty(12), np.empty((3, 3))
        _uav_state(model, context, self._x, self._R_WB)

    def step(self, t: float, deck_qv, thrusts, lock_force):
        """Advances to t; returns the UAV's state and R_WB then, and its feet's loads."""
        plant, context = self.model.plant, self.context
        plant.SetPositionsAndVelocities(context, self._deck, deck_qv)
        dynamics_kernel.wrench(self._params, self._x, thrusts, lock_force, self._air,
                               self._wrench)
        generalized = self._generalized
        generalized[self._torque] = self._R_WB @ self._wrench[3:]
        generalized[self._force] = self._wrench[:3]
        self._fixed.GetMutableData().get_mutable_value().SetFromVector(generalized)
        # The plant's step is its forced update: what AdvanceTo would run, to the bit, with
        # none of the Simulator's event bookkeeping (a third of a step's cost).
        self._diagram.ExecuteForcedEvents(self._root)
        self._root.SetTime(t)
        _uav_state(self.model, context, self._x, self._R_WB)
        return self._x, self._R_WB, _foot_loads(self.model, context, self._contact_results)


def _uav_state(model: TouchdownModel, context, x, R_WB) -> None:
    """The UAV's state (UavState's layout) into x and R_WB from its free body's q, v."""
    qv = model.plant.GetPositionsAndVelocities(context, model.uav.model_instance())
    _kernel.uav_state(qv, x, R_WB)


class _History:
    """The phase's per-step histories, preallocated."""

    def __init__(self, steps: int):
        self.count = 0
        self.times = np.zeros(steps)
        self.loads = np.zeros((steps, 4))
        self.p_DB = np.zeros((steps, 3))
        self.thrust = np.zeros(steps)
        self.x = np.zeros((steps, 12))  # the UAV's state in the moving frame
        self.deck_states = []  # the deck's, in the moving frame

    def add(self, t: float, loads, p_DB, thrust: float, x, deck_state) -> None:
        i = self.count
        self.times[i], self.loads[i], self.p_DB[i], self.thrust[i] = t, loads, p_DB, thrust
        self.x[i] = x
        self.deck_states.append(deck_state)
        self.count += 1

    def record(self, outcome: str, rel0: oc.Relative, rel: oc.Relative, h: float,
               locked: bool, rest_since: float | None, deck: _DeckTrack) -> TouchdownRecord:
        """The record, its times from the first foot's contact (the phase starts a few
        milliseconds before it)."""
        n = self.count
        touching = np.flatnonzero(self.loads[:n].sum(axis=1) > 0)
        first = float(self.times[touching[0]] - h) if len(touching) else 0.0
        return TouchdownRecord(
            outcome=outcome, impact_speed_mps=float(-rel0.v_DB[2]),
            peak_foot_load_n=float(self.loads[:n].max(initial=0.0)),
            slide_m=float(np.hypot(*(rel.p_DB[:2] - rel0.p_DB[:2]))),
            time_to_rest_s=rest_since - first if outcome == "settled" else None,
            duration_s=n * h - first, locked=locked, times_s=self.times[:n] - first,
            foot_loads_n=self.loads[:n], p_DB_m=self.p_DB[:n],
            deck_states=deck.unshifted(np.array(self.deck_states), deck.t0 + self.times[:n]),
            thrust_n=self.thrust[:n],
            uav_states=deck.unshifted(self.x[:n], deck.t0 + self.times[:n], velocity_at=6),
            t_first_contact_s=deck.t0 + first)


TOUCHDOWN_COLUMNS = ("t_s", "foot_load_front_left_n", "foot_load_front_right_n",
                     "foot_load_rear_left_n", "foot_load_rear_right_n", "forward_on_deck_m",
                     "side_on_deck_m", "up_on_deck_m", "thrust_n", "deck_z_m",
                     "deck_roll_deg", "deck_pitch_deg")


def touchdown_rows(record: TouchdownRecord) -> list[list[float]]:
    """touchdown.csv's rows (TOUCHDOWN_COLUMNS): one a contact step."""
    d = record.deck_states
    return [[float(t), *map(float, loads), *map(float, p), float(thrust), float(s[2]),
             math.degrees(s[8]), math.degrees(s[9])]
            for t, loads, p, thrust, s in zip(record.times_s, record.foot_loads_n,
                                               record.p_DB_m, record.thrust_n, d)]
