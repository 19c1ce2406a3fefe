# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The UAV's equations, written once: the inner loop's rotor thrusts from a command (the
Parrot-style autopilot) and the rigid body's state derivative under them, with drag
relative to the air.

State (12): ``[x, y, z, roll, pitch, yaw, vx, vy, vz, wx, wy, wz]``: position p_WB and
velocity v_WB of the centre of mass in the world frame W (z up), Drake's ``RollPitchYaw``
angles of R_WB (R = Rz(yaw) Ry(pitch) Rx(roll)), and the angular velocity w_WB expressed in
the body frame B (x forward, y left, z up). Rotor order: 0 front-left, 1 front-right,
2 rear-right, 3 rear-left ("x" layout); rotors 0 and 2 react a +z torque on the body,
1 and 3 a -z torque.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`). Compiled, it is
the compiled flight's derivative (:mod:`drake_landing.flight.kernel` cimports it) and the
float ``UavPlant`` and ``Autopilot``'s; run by the interpreter (its source), the same
functions take Drake's ``AutoDiffXd`` scalars, which is how ``Linearize`` differentiates
the scalar-converted systems. ``params`` is :func:`pack_params`'s array.
"""

import cython
import numpy as np

if cython.compiled:
    from cython.cimports.libc.math import cos, sin, sqrt, tan
else:  # the interpreter runs this source: numpy's functions take AutoDiffXd too
    from numpy import cos, sin, sqrt, tan

N = cython.declare(cython.int, 12)  # the state's size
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


@cython.cfunc
@cython.exceptval(check=False)
def _thrusts(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
             command: cython.const[cython.double][::1], cr: cython.double, sr: cython.double,
             cp: cython.double, thrusts: cython.double[::1]) -> cython.int:
    """The rotor thrusts (N) into thrusts: setpoints from the command (roll and pitch in %
    of the maximum tilt, yaw in % of the maximum yaw rate, right positive, throttle in % of
    the maximum vertical speed), PD attitude, P yaw rate, a gravity and tilt compensated
    vertical speed loop, the mixer, each rotor saturated to [0, max]. cr, sr, cp: cos and
    sin of the roll, cos of the pitch. Returns how many rotors saturated."""
    roll: cython.double = x[3]
    pitch: cython.double = x[4]
    tilt: cython.double = params[P_MAX_TILT]
    roll_d: cython.double = command[0] * 0.01 * tilt
    pitch_d: cython.double = command[1] * 0.01 * tilt
    yaw_rate_d: cython.double = -command[2] * 0.01 * params[P_MAX_YAW_RATE]
    vz_d: cython.double = command[3] * 0.01 * params[P_MAX_VZ]
    kp: cython.double = params[P_ATTITUDE_KP]
    kd: cython.double = params[P_ATTITUDE_KD]
    mx: cython.double = params[P_IXX] * (kp * (roll_d - roll) - kd * x[9])
    my: cython.double = params[P_IYY] * (kp * (pitch_d - pitch) - kd * x[10])
    yaw_rate: cython.double = (sr * x[10] + cr * x[11]) / cp
    mz: cython.double = params[P_IZZ] * params[P_YAW_RATE_GAIN] * (yaw_rate_d - yaw_rate)
    accel_z: cython.double = params[P_GRAVITY] + params[P_VZ_GAIN] * (vz_d - x[8])
    force: cython.double = params[P_MASS] * accel_z / (cos(roll) * cos(pitch))
    i: cython.int
    f: cython.double
    row: cython.int
    saturated: cython.int = 0
    max_thrust: cython.double = params[P_MAX_THRUST]
    for i in range(4):
        row = P_INVERSE_MIXER + 4 * i
        f = (params[row] * force + params[row + 1] * mx
             + params[row + 2] * my + params[row + 3] * mz)
        if f < 0.0:
            f = 0.0
            saturated += 1
        elif f > max_thrust:
            f = max_thrust
            saturated += 1
        thrusts[i] = f
    return saturated


@cython.cfunc
@cython.exceptval(check=False)
def _wrench(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
            thrusts: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
            wind: cython.const[cython.double][::1], cr: cython.double, sr: cython.double,
            cp: cython.double, sp: cython.double, cy: cython.double, sy: cython.double,
            out: cython.double[::1], at: cython.int) -> cython.void:
    """The rotors', the drag's and the external force on the body at its centre of mass
    into out[at:at + 6]: [force (world frame, N), torque (body frame, N m)], gravity not
    included. Drag acts on the velocity relative to the wind (world, m/s)."""
    r02: cython.double = cy * sp * cr + sy * sr
    r12: cython.double = sy * sp * cr - cy * sr
    r22: cython.double = cp * cr
    total: cython.double = thrusts[0] + thrusts[1] + thrusts[2] + thrusts[3]
    rx: cython.double = x[6] - wind[0]
    ry: cython.double = x[7] - wind[1]
    rz: cython.double = x[8] - wind[2]
    # The tiny floor keeps |v| differentiable at hover, where Linearize evaluates it.
    speed: cython.double = sqrt(rx * rx + ry * ry + rz * rz + 1e-12)
    drag: cython.double = params[P_DRAG_LINEAR] + params[P_DRAG_QUADRATIC] * speed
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
    out[at] = r02 * total - drag * rx + force[0]
    out[at + 1] = r12 * total - drag * ry + force[1]
    out[at + 2] = r22 * total - drag * rz + force[2]
    out[at + 3] = mx
    out[at + 4] = my
    out[at + 5] = mz


@cython.cfunc
@cython.exceptval(check=False)
def _body(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
          thrusts: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
          wind: cython.const[cython.double][::1], cr: cython.double, sr: cython.double,
          cp: cython.double, sp: cython.double, cy: cython.double, sy: cython.double,
          tp: cython.double, out: cython.double[::1]) -> cython.void:
    """xdot of the rigid body under the rotor thrusts (N), an external force (world, N) and
    drag on the velocity relative to the wind (world, m/s): the wrench of :func:`_wrench`
    and Euler's equations for its diagonal inertia. The trigonometric values are those of
    the state's angles."""
    wx: cython.double = x[9]
    wy: cython.double = x[10]
    wz: cython.double = x[11]
    ixx: cython.double = params[P_IXX]
    iyy: cython.double = params[P_IYY]
    izz: cython.double = params[P_IZZ]
    _wrench(params, x, thrusts, force, wind, cr, sr, cp, sp, cy, sy, out, 6)  # out[6:12]
    inv_m: cython.double = 1.0 / params[P_MASS]
    out[0] = x[6]
    out[1] = x[7]
    out[2] = x[8]
    out[3] = wx + (sr * wy + cr * wz) * tp
    out[4] = cr * wy - sr * wz
    out[5] = (sr * wy + cr * wz) / cp
    out[6] = out[6] * inv_m
    out[7] = out[7] * inv_m
    out[8] = out[8] * inv_m - params[P_GRAVITY]
    out[9] = (out[9] - (izz - iyy) * wy * wz) / ixx
    out[10] = (out[10] - (ixx - izz) * wz * wx) / iyy
    out[11] = (out[11] - (iyy - ixx) * wx * wy) / izz


@cython.ccall
@cython.exceptval(check=False)
def derivatives(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
                command: cython.const[cython.double][::1],
                force: cython.const[cython.double][::1], wind: cython.const[cython.double][::1],
                thrusts: cython.double[::1], out: cython.double[::1]) -> cython.void:
    """xdot of the UAV flying the command (%): the autopilot's rotor thrusts (into thrusts,
    4) into the rigid body, at the state x."""
    cr: cython.double = cos(x[3])
    sr: cython.double = sin(x[3])
    cp: cython.double = cos(x[4])
    sp: cython.double = sin(x[4])
    cy: cython.double = cos(x[5])
    sy: cython.double = sin(x[5])
    tp: cython.double = tan(x[4])
    _thrusts(params, x, command, cr, sr, cp, thrusts)
    _body(params, x, thrusts, force, wind, cr, sr, cp, sp, cy, sy, tp, out)


@cython.ccall
@cython.exceptval(check=False)
def rotor_thrusts(params: cython.const[cython.double][::1],
                  x: cython.const[cython.double][::1],
                  command: cython.const[cython.double][::1],
                  out: cython.double[::1]) -> cython.int:
    """The autopilot's rotor thrusts (N) at the state x into out (4); how many saturated."""
    return _thrusts(params, x, command, cos(x[3]), sin(x[3]), cos(x[4]), out)


@cython.ccall
@cython.exceptval(check=False)
def body_derivatives(params: cython.const[cython.double][::1],
                     x: cython.const[cython.double][::1],
                     thrusts: cython.const[cython.double][::1],
                     force: cython.const[cython.double][::1],
                     wind: cython.const[cython.double][::1],
                     out: cython.double[::1]) -> cython.void:
    """xdot of the rigid body under the rotor thrusts (N) at the state x, into out (12)."""
    _body(params, x, thrusts, force, wind, cos(x[3]), sin(x[3]), cos(x[4]), sin(x[4]),
          cos(x[5]), sin(x[5]), tan(x[4]), out)


@cython.ccall
@cython.exceptval(check=False)
def wrench(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
           thrusts: cython.const[cython.double][::1], force: cython.const[cython.double][::1],
           wind: cython.const[cython.double][::1], out: cython.double[::1]) -> cython.void:
    """The force (world, N) and torque (body, N m) on the body at its centre of mass, at the
    state x under the rotor thrusts (N), into out (6): what a multibody model of the UAV
    applies to its body (gravity is the plant's)."""
    _wrench(params, x, thrusts, force, wind, cos(x[3]), sin(x[3]), cos(x[4]), sin(x[4]),
            cos(x[5]), sin(x[5]), out, 0)


def pack_params(mass_kg, inertia_diag_kgm2, rotor_xy_m, yaw_torque_per_thrust_m, drag_linear,
                drag_quadratic, gravity_mps2, max_tilt_rad=0.0, max_yaw_rate_rad_s=0.0,
                max_vertical_speed_mps=0.0, attitude_kp=0.0, attitude_kd=0.0,
                yaw_rate_gain=0.0, vertical_speed_gain=0.0, max_rotor_thrust_n=0.0,
                inverse_mixer=None) -> np.ndarray:
    """The ``params`` array: the rigid body and the inner loop (zero: only the body is
    used), rotor_xy_m four (x, y) hubs, inverse_mixer (4, 4)."""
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
    if inverse_mixer is not None:
        p[P_INVERSE_MIXER:P_INVERSE_MIXER + 16] = np.asarray(inverse_mixer, float).ravel()
    return p
