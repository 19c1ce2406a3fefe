# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The UAV's flight over one outer-loop tick in one compiled call: the autopilot, the rigid
body, the wind and the touchdown, numeric only (no Drake, no Python objects in the loop).

A Cython module in pure-Python mode: ``pip install`` compiles it; the interpreter runs the
same source when it is not compiled (``DRAKE_LANDING_PURE_PYTHON=1``,
:mod:`drake_landing.common.compiled`).

It steps the equations of :mod:`drake_landing.vehicle.dynamics` (the reference, whose
Drake systems ``UavPlant`` and ``Autopilot`` ``Linearize`` differentiates) the way Drake's
fixed-step ``runge_kutta3`` integrator steps those systems: Kutta's third-order rule, the
command and the external force held over the tick, the wind (steady, 1-cosine gusts and
Dryden turbulence, :mod:`drake_landing.world.wind`) sampled at each stage's time. The
touchdown is found the way Drake's witness functions find it
(:mod:`drake_landing.monitor.landing_monitor`): the clearance of the UAV's underside above
the pad, deck or ground (less the contact tolerance) and of its nose to the cue board,
evaluated at each step's end, a sign change isolated by bisection, re-integrating from the
step's start, to the witness isolation length.

Array layouts (filled by :mod:`drake_landing.flight.uav_flight`):

- ``params``: the body and inner loop (:func:`pack_params`);
- ``wind``: steady wind and gusts (:func:`pack_wind`); ``gusts`` (G,): the gusts' start
  times (s), ascending; ``turbulence`` (n, 3): world m/s every ``wind[W_TURBULENCE_STEP]``
  s (n = 0: none);
- ``geometry``: the touchdown surfaces (:func:`pack_geometry`; inactive: no touchdown);
- ``platform`` (m, 12): the platform state (:mod:`drake_landing.world.platform_path`)
  every ``platform_step_s`` from t = 0, interpolated by cubic Hermite with its rates;
- ``knot_t`` (K,), ``knot_x`` (K, 12): out: the times and states the steps reached.

Size: the step, the wind, the platform's table and the witnesses must be C functions of one
module to call each other without Python; the packers beside them own the layouts.
"""

import cython
import numpy as np
from cython.cimports.libc import math

N = cython.declare(cython.int, 12)  # the state's size (dynamics.STATE_SIZE)
PI = cython.declare(cython.double, 3.141592653589793)
# Drake's fixed steps stretch by up to this factor to land on an event.
STRETCH = cython.declare(cython.double, 1.01)

# params
P_MASS = cython.declare(cython.int, 0)
P_IXX = cython.declare(cython.int, 1)
P_IYY = cython.declare(cython.int, 2)
P_IZZ = cython.declare(cython.int, 3)
P_ROTOR_XY = cython.declare(cython.int, 4)  # 8: x0, y0, x1, y1, ... (m)
P_YAW_TORQUE = cython.declare(cython.int, 12)  # rotor drag torque per newton (m)
P_DRAG_LINEAR = cython.declare(cython.int, 13)
P_DRAG_QUADRATIC = cython.declare(cython.int, 14)
P_GRAVITY = cython.declare(cython.int, 15)
P_MAX_TILT = cython.declare(cython.int, 16)  # rad
P_MAX_YAW_RATE = cython.declare(cython.int, 17)  # rad/s
P_MAX_VZ = cython.declare(cython.int, 18)  # m/s
P_ATTITUDE_KP = cython.declare(cython.int, 19)
P_ATTITUDE_KD = cython.declare(cython.int, 20)
P_YAW_RATE_GAIN = cython.declare(cython.int, 21)
P_VZ_GAIN = cython.declare(cython.int, 22)
P_MAX_THRUST = cython.declare(cython.int, 23)  # N per rotor
P_INVERSE_MIXER = cython.declare(cython.int, 24)  # 16, row-major: thrusts = M^-1 wrench
P_SIZE = cython.declare(cython.int, 40)

# wind
W_DIRECTION = cython.declare(cython.int, 0)  # 3: unit vector it blows towards (world)
W_SPEED = cython.declare(cython.int, 3)  # steady speed (m/s)
W_GUST_AMPLITUDE = cython.declare(cython.int, 4)
W_GUST_LENGTH = cython.declare(cython.int, 5)  # s
W_TURBULENCE_STEP = cython.declare(cython.int, 6)  # s
W_SIZE = cython.declare(cython.int, 7)

# touchdown geometry (drake_landing.monitor.landing_monitor.TouchdownGeometry)
T_ACTIVE = cython.declare(cython.int, 0)
T_HALF_HEIGHT = cython.declare(cython.int, 1)
T_DECK_X_MIN = cython.declare(cython.int, 2)
T_DECK_X_MAX = cython.declare(cython.int, 3)
T_DECK_HALF_WIDTH = cython.declare(cython.int, 4)
T_HAS_DECK = cython.declare(cython.int, 5)
T_CUE_PLANE = cython.declare(cython.int, 6)
T_CUE_HALF = cython.declare(cython.int, 7)
T_CUE_CENTRE_UP = cython.declare(cython.int, 8)
T_UAV_HALF_LENGTH = cython.declare(cython.int, 9)
T_CUE_STABILIZED = cython.declare(cython.int, 10)
T_CONTACT_TOLERANCE = cython.declare(cython.int, 11)
T_SIZE = cython.declare(cython.int, 12)


@cython.cfunc
@cython.exceptval(check=False)
def _wind_at(t: cython.double, wind: cython.const[cython.double][::1],
             gusts: cython.const[cython.double][::1],
             turbulence: cython.const[cython.double][:, ::1],
             out: cython.double[::1]) -> cython.void:
    """The air's velocity (world, m/s) at t: world.wind.Wind's output."""
    speed: cython.double = wind[W_SPEED]
    length: cython.double = wind[W_GUST_LENGTH]
    i: cython.Py_ssize_t
    t0: cython.double
    for i in range(gusts.shape[0]):
        t0 = gusts[i]
        if t0 <= t and t < t0 + length:
            speed += 0.5 * wind[W_GUST_AMPLITUDE] * (1 - math.cos(2 * PI * (t - t0) / length))
        elif t0 > t:
            break
    n: cython.Py_ssize_t = turbulence.shape[0]
    x: cython.double
    f: cython.double
    k: cython.Py_ssize_t
    j: cython.Py_ssize_t
    for j in range(3):
        out[j] = speed * wind[W_DIRECTION + j]
    if n > 1:
        x = min(max(t / wind[W_TURBULENCE_STEP], 0.0), n - 1.000001)
        k = cython.cast(cython.Py_ssize_t, x)
        f = x - k
        for j in range(3):
            out[j] = out[j] + (turbulence[k, j] + f * (turbulence[k + 1, j]
                                                        - turbulence[k, j]))


@cython.cfunc
@cython.exceptval(check=False)
def _rotor_thrusts(params: cython.const[cython.double][::1],
                   x: cython.const[cython.double][::1],
                   command: cython.const[cython.double][::1], cr: cython.double,
                   sr: cython.double, cp: cython.double, thrusts: cython.double[4]
                   ) -> cython.void:
    """The Autopilot's rotor thrusts (InnerLoop.thrusts, N) at the state x: setpoints from
    the command, PD attitude, P yaw rate, vertical speed, each rotor saturated. cr, sr, cp:
    cos and sin of the roll, cos of the pitch."""
    roll: cython.double = x[3]
    pitch: cython.double = x[4]
    tilt: cython.double = params[P_MAX_TILT]
    roll_d: cython.double = command[0] * 0.01 * tilt
    pitch_d: cython.double = command[1] * 0.01 * tilt
    yaw_rate_d: cython.double = -command[2] * 0.01 * params[P_MAX_YAW_RATE]
    vz_d: cython.double = command[3] * 0.01 * params[P_MAX_VZ]
    kp: cython.double = params[P_ATTITUDE_KP]
    kd: cython.double = params[P_ATTITUDE_KD]
    wrench = cython.declare(cython.double[4])
    wrench[1] = params[P_IXX] * (kp * (roll_d - roll) - kd * x[9])
    wrench[2] = params[P_IYY] * (kp * (pitch_d - pitch) - kd * x[10])
    yaw_rate: cython.double = (sr * x[10] + cr * x[11]) / cp
    wrench[3] = params[P_IZZ] * params[P_YAW_RATE_GAIN] * (yaw_rate_d - yaw_rate)
    accel_z: cython.double = params[P_GRAVITY] + params[P_VZ_GAIN] * (vz_d - x[8])
    wrench[0] = params[P_MASS] * accel_z / (math.cos(roll) * math.cos(pitch))
    i: cython.int
    f: cython.double
    row: cython.int
    max_thrust: cython.double = params[P_MAX_THRUST]
    for i in range(4):
        row = P_INVERSE_MIXER + 4 * i
        f = (params[row] * wrench[0] + params[row + 1] * wrench[1]
             + params[row + 2] * wrench[2] + params[row + 3] * wrench[3])
        if f < 0.0:
            f = 0.0
        elif f > max_thrust:
            f = max_thrust
        thrusts[i] = f


@cython.cfunc
@cython.exceptval(check=False)
def _derivatives(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
                 command: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
                 wind: cython.const[cython.double][::1], out: cython.double[::1]) -> cython.void:
    """xdot: the Autopilot's rotor thrusts (InnerLoop.thrusts) into the UavPlant's
    equations (dynamics.state_derivatives), at the state x."""
    roll: cython.double = x[3]
    pitch: cython.double = x[4]
    yaw: cython.double = x[5]
    wx: cython.double = x[9]
    wy: cython.double = x[10]
    wz: cython.double = x[11]
    cr: cython.double = math.cos(roll)
    sr: cython.double = math.sin(roll)
    cp: cython.double = math.cos(pitch)
    sp: cython.double = math.sin(pitch)
    cy: cython.double = math.cos(yaw)
    sy: cython.double = math.sin(yaw)
    tp: cython.double = math.tan(pitch)
    ixx: cython.double = params[P_IXX]
    iyy: cython.double = params[P_IYY]
    izz: cython.double = params[P_IZZ]
    thrusts = cython.declare(cython.double[4])
    _rotor_thrusts(params, x, command, cr, sr, cp, thrusts)
    # The rigid body.
    r02: cython.double = cy * sp * cr + sy * sr
    r12: cython.double = sy * sp * cr - cy * sr
    r22: cython.double = cp * cr
    total: cython.double = thrusts[0] + thrusts[1] + thrusts[2] + thrusts[3]
    rx: cython.double = x[6] - wind[0]
    ry: cython.double = x[7] - wind[1]
    rz: cython.double = x[8] - wind[2]
    speed: cython.double = math.sqrt(rx * rx + ry * ry + rz * rz + 1e-12)
    drag: cython.double = params[P_DRAG_LINEAR] + params[P_DRAG_QUADRATIC] * speed
    inv_m: cython.double = 1.0 / params[P_MASS]
    mx: cython.double = 0.0
    my: cython.double = 0.0
    mz: cython.double = 0.0
    spin: cython.double
    i: cython.int
    for i in range(4):
        mx = mx + thrusts[i] * params[P_ROTOR_XY + 2 * i + 1]
        my = my + (-thrusts[i]) * params[P_ROTOR_XY + 2 * i]
        spin = 1.0 if i % 2 == 0 else -1.0
        mz = mz + thrusts[i] * spin * params[P_YAW_TORQUE]
    out[0] = x[6]
    out[1] = x[7]
    out[2] = x[8]
    out[3] = wx + (sr * wy + cr * wz) * tp
    out[4] = cr * wy - sr * wz
    out[5] = (sr * wy + cr * wz) / cp
    out[6] = (r02 * total - drag * rx + force[0]) * inv_m
    out[7] = (r12 * total - drag * ry + force[1]) * inv_m
    out[8] = (r22 * total - drag * rz + force[2]) * inv_m - params[P_GRAVITY]
    out[9] = (mx - (izz - iyy) * wy * wz) / ixx
    out[10] = (my - (ixx - izz) * wz * wx) / iyy
    out[11] = (mz - (iyy - ixx) * wx * wy) / izz


@cython.cfunc
@cython.exceptval(check=False)
def _rk3_step(params: cython.const[cython.double][::1], x0: cython.const[cython.double][::1],
              t0: cython.double, h: cython.double, command: cython.const[cython.double][::1],
              force: cython.const[cython.double][::1], wind: cython.const[cython.double][::1],
              gusts: cython.const[cython.double][::1],
              turbulence: cython.const[cython.double][:, ::1], work: cython.double[:, ::1],
              out: cython.double[::1]) -> cython.void:
    """One step of Drake's RungeKutta3Integrator (Kutta's rule) from x0 at t0 over h.
    work: (5, 12) scratch (three derivatives, a stage state, the wind)."""
    k1: cython.double[::1] = work[0]
    k2: cython.double[::1] = work[1]
    k3: cython.double[::1] = work[2]
    stage: cython.double[::1] = work[3]
    air: cython.double[::1] = work[4]
    i: cython.int
    _wind_at(t0, wind, gusts, turbulence, air)
    _derivatives(params, x0, command, force, air, k1)
    for i in range(N):
        stage[i] = x0[i] + h / 2 * k1[i]
    _wind_at(t0 + h / 2, wind, gusts, turbulence, air)
    _derivatives(params, stage, command, force, air, k2)
    for i in range(N):
        stage[i] = x0[i] + -h * k1[i] + 2 * h * k2[i]
    _wind_at(t0 + h, wind, gusts, turbulence, air)
    _derivatives(params, stage, command, force, air, k3)
    h6: cython.double = h / 6.0
    for i in range(N):
        out[i] = x0[i] + h6 * k1[i] + 4 * h6 * k2[i] + h6 * k3[i]


@cython.cfunc
@cython.exceptval(check=False)
def _hermite(p0: cython.double, m0: cython.double, p1: cython.double, m1: cython.double,
             s: cython.double, h: cython.double) -> cython.double:
    s2: cython.double = s * s
    s3: cython.double = s2 * s
    return ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * m0
            + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * m1)


@cython.cfunc
@cython.exceptval(check=False)
def _platform_at(t: cython.double, platform: cython.const[cython.double][:, ::1],
                 step: cython.double, out: cython.double[::1]) -> cython.void:
    """The platform's pose [x, y, z, yaw, roll, pitch] at t from the table (cubic Hermite
    with the rates beside each: vx, vy, vz, yaw_rate, roll_rate, pitch_rate)."""
    n: cython.Py_ssize_t = platform.shape[0]
    u: cython.double = min(max(t / step, 0.0), n - 1.000001)
    k: cython.Py_ssize_t = cython.cast(cython.Py_ssize_t, u)
    s: cython.double = u - k
    # (value, rate) columns of platform_state: x vx, y vy, z vz, yaw yaw_rate, roll
    # roll_rate, pitch pitch_rate.
    out[0] = _hermite(platform[k, 0], platform[k, 4], platform[k + 1, 0],
                      platform[k + 1, 4], s, step)
    out[1] = _hermite(platform[k, 1], platform[k, 5], platform[k + 1, 1],
                      platform[k + 1, 5], s, step)
    out[2] = _hermite(platform[k, 2], platform[k, 6], platform[k + 1, 2],
                      platform[k + 1, 6], s, step)
    out[3] = _hermite(platform[k, 3], platform[k, 7], platform[k + 1, 3],
                      platform[k + 1, 7], s, step)
    out[4] = _hermite(platform[k, 8], platform[k, 10], platform[k + 1, 8],
                      platform[k + 1, 10], s, step)
    out[5] = _hermite(platform[k, 9], platform[k, 11], platform[k + 1, 9],
                      platform[k + 1, 11], s, step)


@cython.cfunc
@cython.exceptval(check=False)
def _rotation(roll: cython.double, pitch: cython.double, yaw: cython.double,
              R: cython.double[:, ::1]) -> cython.void:
    """R_WP = Rz(yaw) Ry(pitch) Rx(roll) (Drake's RollPitchYaw)."""
    cr: cython.double = math.cos(roll)
    sr: cython.double = math.sin(roll)
    cp: cython.double = math.cos(pitch)
    sp: cython.double = math.sin(pitch)
    cy: cython.double = math.cos(yaw)
    sy: cython.double = math.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


@cython.cfunc
@cython.exceptval(check=False)
def _witnesses(x: cython.const[cython.double][::1], t: cython.double,
               geometry: cython.const[cython.double][::1],
               platform: cython.const[cython.double][:, ::1], platform_step: cython.double,
               work: cython.double[:, ::1], out: cython.double[::1]) -> cython.void:
    """[touchdown, cue strike]: the LandingMonitor's witness values (clearance of the
    underside above the surface below it plus the contact tolerance; the nose's distance
    behind the cue plane where it is level with the panel, else 1 m)."""
    pose: cython.double[::1] = work[0]
    rel: cython.double[::1] = work[1]
    R: cython.double[:, ::1] = work[2:5]
    _platform_at(t, platform, platform_step, pose)
    dx: cython.double = x[0] - pose[0]
    dy: cython.double = x[1] - pose[1]
    dz: cython.double = x[2] - pose[2]
    tilted: cython.bint = pose[4] != 0.0 or pose[5] != 0.0
    c: cython.double
    s: cython.double
    i: cython.int
    if tilted:
        _rotation(pose[4], pose[5], pose[3], R)
        for i in range(3):
            rel[i] = R[0, i] * dx + R[1, i] * dy + R[2, i] * dz
    else:
        c = math.cos(pose[3])
        s = math.sin(pose[3])
        rel[0] = c * dx + s * dy
        rel[1] = -s * dx + c * dy
        rel[2] = dz
    half_height: cython.double = geometry[T_HALF_HEIGHT]
    over_deck: cython.bint = (geometry[T_HAS_DECK] > 0.5 and geometry[T_DECK_X_MIN] <= rel[0]
                              and rel[0] <= geometry[T_DECK_X_MAX]
                              and math.fabs(rel[1]) <= geometry[T_DECK_HALF_WIDTH])
    if over_deck:
        out[0] = rel[2] - half_height + geometry[T_CONTACT_TOLERANCE]
    else:
        out[0] = x[2] - half_height + geometry[T_CONTACT_TOLERANCE]
    plane: cython.double = geometry[T_CUE_PLANE]
    up: cython.double = geometry[T_CUE_CENTRE_UP]
    pw = cython.declare(cython.double[3])
    if geometry[T_CUE_STABILIZED] > 0.5 and tilted:
        # The board stands level about its centre: the UAV in the yaw-only frame there.
        for i in range(3):
            pw[i] = (R[i, 0] * rel[0] + R[i, 1] * rel[1] + R[i, 2] * rel[2]) - (
                R[i, 0] * plane + R[i, 2] * up)
        c = math.cos(pose[3])
        s = math.sin(pose[3])
        rel[0] = (c * pw[0] + s * pw[1]) + plane
        rel[1] = -s * pw[0] + c * pw[1]
        rel[2] = pw[2] + up
    half: cython.double = geometry[T_CUE_HALF]
    if math.fabs(rel[1]) > half or math.fabs(rel[2] - up) > half:
        out[1] = 1.0
    else:
        out[1] = plane - (rel[0] + geometry[T_UAV_HALF_LENGTH])


@cython.cfunc
@cython.exceptval(check=False)
def _triggered(w0: cython.const[cython.double][::1],
               w1: cython.const[cython.double][::1]) -> cython.bint:
    """Whether a witness went from positive to non-positive (kPositiveThenNonPositive)."""
    return (w0[0] > 0 and w1[0] <= 0) or (w0[1] > 0 and w1[1] <= 0)


def state_at(params: cython.const[cython.double][::1], x0: cython.const[cython.double][::1],
             t0: cython.double, h: cython.double, command: cython.const[cython.double][::1],
             force: cython.const[cython.double][::1], wind: cython.const[cython.double][::1],
             gusts: cython.const[cython.double][::1],
             turbulence: cython.const[cython.double][:, ::1], work: cython.double[:, ::1],
             out: cython.double[::1]):
    """The state h after (t0, x0): one integrator step, as Drake's dense re-integration
    gives it between steps. work: (5, 12) scratch."""
    _rk3_step(params, x0, t0, h, command, force, wind, gusts, turbulence, work, out)


def wind_at(t: cython.double, wind: cython.const[cython.double][::1],
            gusts: cython.const[cython.double][::1],
            turbulence: cython.const[cython.double][:, ::1], out: cython.double[::1]):
    """The air's velocity (world, m/s) at t, into out (3)."""
    _wind_at(t, wind, gusts, turbulence, out)


def witnesses(x: cython.const[cython.double][::1], t: cython.double,
              geometry: cython.const[cython.double][::1],
              platform: cython.const[cython.double][:, ::1], platform_step: cython.double,
              work: cython.double[:, ::1], out: cython.double[::1]):
    """[touchdown, cue strike] witness values at (t, x), into out (2). work: (5, 12)."""
    _witnesses(x, t, geometry, platform, platform_step, work, out)


@cython.cfunc
@cython.exceptval(check=False)
def _isolate(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
             t: cython.double, h: cython.double, isolation: cython.double,
             command: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
             wind: cython.const[cython.double][::1], gusts: cython.const[cython.double][::1],
             turbulence: cython.const[cython.double][:, ::1],
             geometry: cython.const[cython.double][::1],
             platform: cython.const[cython.double][:, ::1], platform_step: cython.double,
             scratch: cython.double[:, ::1], w0: cython.const[cython.double][::1],
             wc: cython.double[::1], xc: cython.double[::1]) -> cython.double:
    """Simulator::IsolateWitnessTriggers: halves [t, t + h] while a witness still triggers
    over [t, c]; where none does, the integration goes on from c. Returns c, with its state
    in xc and its witnesses in wc (still triggered against w0: isolated)."""
    a: cython.double = t
    b: cython.double = t + h
    c: cython.double
    while True:
        c = (a + b) / 2
        _rk3_step(params, x, t, c - t, command, force, wind, gusts, turbulence, scratch, xc)
        _witnesses(xc, c, geometry, platform, platform_step, scratch, wc)
        if not _triggered(w0, wc):
            break
        b = c
        if not b - a > isolation:
            break
    return c


@cython.cfunc
@cython.exceptval(check=False)
def _store_knot(knot_t: cython.double[::1], knot_x: cython.double[:, ::1], k: cython.Py_ssize_t,
                t: cython.double, x_new: cython.const[cython.double][::1],
                x: cython.double[::1]) -> cython.void:
    """Knot k is (t, x_new), and the integration goes on from x_new."""
    i: cython.int
    for i in range(N):
        knot_x[k, i] = x_new[i]
        x[i] = x_new[i]
    knot_t[k] = t


def fly(x0: cython.const[cython.double][::1], t_start: cython.double, t_end: cython.double,
        max_step: cython.double, isolation: cython.double,
        command: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
        params: cython.const[cython.double][::1], wind: cython.const[cython.double][::1],
        gusts: cython.const[cython.double][::1], turbulence: cython.const[cython.double][:, ::1],
        geometry: cython.const[cython.double][::1], platform: cython.const[cython.double][:, ::1],
        platform_step: cython.double, work: cython.double[:, ::1], knot_t: cython.double[::1],
        knot_x: cython.double[:, ::1]) -> tuple:
    """Flies from (t_start, x0) to t_end in steps of at most max_step, or to the touchdown.
    Returns (knots written, touchdown time or -1); (-1, -1) if the knots ran out. The knots
    are the states the steps reached, knot 0 = (t_start, x0); at a touchdown the last one
    is its isolated instant (the witness isolation length ``isolation`` s past the crossing
    at most), as the Simulator ends a reference run. work: (11, 12) scratch."""
    n_knots: cython.Py_ssize_t = knot_t.shape[0]
    scratch: cython.double[:, ::1] = work[0:5]
    w0: cython.double[::1] = work[5]
    w1: cython.double[::1] = work[6]
    wc: cython.double[::1] = work[7]
    x: cython.double[::1] = work[8]
    x1: cython.double[::1] = work[9]
    xc: cython.double[::1] = work[10]
    i: cython.int
    active: cython.bint = geometry[T_ACTIVE] > 0.5
    for i in range(N):
        x[i] = x0[i]
        knot_x[0, i] = x0[i]
    knot_t[0] = t_start
    k: cython.Py_ssize_t = 1
    t: cython.double = t_start
    h: cython.double
    c: cython.double
    isolated: cython.bint
    if active:
        _witnesses(x, t, geometry, platform, platform_step, scratch, w0)
    while t < t_end:
        # IntegratorBase::IntegrateNoFurtherThanTime: the maximum step, stretched to the
        # event at t_end when that is at most 1 % further.
        h = max_step if t + max_step * STRETCH < t_end else t_end - t
        _rk3_step(params, x, t, h, command, force, wind, gusts, turbulence, scratch, x1)
        if active:
            _witnesses(x1, t + h, geometry, platform, platform_step, scratch, w1)
        if active and _triggered(w0, w1):
            c = _isolate(params, x, t, h, isolation, command, force, wind, gusts, turbulence,
                         geometry, platform, platform_step, scratch, w0, wc, xc)
            if k >= n_knots:
                return -1, -1.0
            _store_knot(knot_t, knot_x, k, c, xc, x)
            isolated = _triggered(w0, wc)
            w0[0] = wc[0]
            w0[1] = wc[1]
            k += 1
            t = c
            if isolated:
                return k, c
            continue
        if k >= n_knots:
            return -1, -1.0
        _store_knot(knot_t, knot_x, k, t + h, x1, x)
        k += 1
        t = t + h
        if active:
            w0[0] = w1[0]
            w0[1] = w1[1]
    return k, -1.0


def pack_params(mass_kg, inertia_diag_kgm2, rotor_xy_m, yaw_torque_per_thrust_m, drag_linear,
                drag_quadratic, gravity_mps2, max_tilt_rad, max_yaw_rate_rad_s,
                max_vertical_speed_mps, attitude_kp, attitude_kd, yaw_rate_gain,
                vertical_speed_gain, max_rotor_thrust_n, inverse_mixer) -> np.ndarray:
    """The ``params`` array: the rigid body (RigidBodyModel) and the inner loop
    (InnerLoop), rotor_xy_m four (x, y) hubs, inverse_mixer (4, 4)."""
    p = np.zeros(P_SIZE)
    p[P_MASS] = mass_kg
    p[P_IXX:P_IZZ + 1] = inertia_diag_kgm2
    p[P_ROTOR_XY:P_ROTOR_XY + 8] = np.asarray(rotor_xy_m, float).ravel()
    p[P_YAW_TORQUE] = yaw_torque_per_thrust_m
    p[P_DRAG_LINEAR] = drag_linear
    p[P_DRAG_QUADRATIC] = drag_quadratic
    p[P_GRAVITY] = gravity_mps2
    p[P_MAX_TILT] = max_tilt_rad
    p[P_MAX_YAW_RATE] = max_yaw_rate_rad_s
    p[P_MAX_VZ] = max_vertical_speed_mps
    p[P_ATTITUDE_KP] = attitude_kp
    p[P_ATTITUDE_KD] = attitude_kd
    p[P_YAW_RATE_GAIN] = yaw_rate_gain
    p[P_VZ_GAIN] = vertical_speed_gain
    p[P_MAX_THRUST] = max_rotor_thrust_n
    p[P_INVERSE_MIXER:P_INVERSE_MIXER + 16] = np.asarray(inverse_mixer, float).ravel()
    return p


def pack_wind(direction, speed_mps, gust_amplitude_mps, gust_length_s,
              turbulence_step_s) -> np.ndarray:
    """The ``wind`` array: the unit direction it blows towards (3, world), the steady speed,
    the gusts' amplitude and length, the turbulence series' step."""
    w = np.zeros(W_SIZE)
    w[W_DIRECTION:W_DIRECTION + 3] = direction
    w[W_SPEED] = speed_mps
    w[W_GUST_AMPLITUDE] = gust_amplitude_mps
    w[W_GUST_LENGTH] = gust_length_s
    w[W_TURBULENCE_STEP] = turbulence_step_s
    return w


def pack_geometry(active, half_height_m=0.0, deck_x_range_m=(0.0, 0.0), deck_half_width_m=0.0,
                  has_deck=False, cue_plane_m=0.0, cue_half_m=0.0, cue_centre_up_m=0.0,
                  uav_half_length_m=0.0, cue_stabilized=True,
                  contact_tolerance_m=0.0) -> np.ndarray:
    """The ``geometry`` array: TouchdownGeometry's surfaces and the touchdown witness's
    contact tolerance (active False: no touchdown is looked for)."""
    g = np.zeros(T_SIZE)
    g[T_ACTIVE] = float(bool(active))
    g[T_HALF_HEIGHT] = half_height_m
    g[T_DECK_X_MIN], g[T_DECK_X_MAX] = deck_x_range_m
    g[T_DECK_HALF_WIDTH] = deck_half_width_m
    g[T_HAS_DECK] = float(bool(has_deck))
    g[T_CUE_PLANE] = cue_plane_m
    g[T_CUE_HALF] = cue_half_m
    g[T_CUE_CENTRE_UP] = cue_centre_up_m
    g[T_UAV_HALF_LENGTH] = uav_half_length_m
    g[T_CUE_STABILIZED] = float(bool(cue_stabilized))
    g[T_CONTACT_TOLERANCE] = contact_tolerance_m
    return g
