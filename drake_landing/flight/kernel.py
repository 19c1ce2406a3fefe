# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The UAV's flight over one outer-loop tick in one compiled call: the autopilot, the rigid
body, the wind and the touchdown, numeric only (no Drake, no Python objects in the loop).

A Cython module in pure-Python mode: ``pip install`` compiles it; the interpreter runs the
same source when it is not compiled (``DRAKE_LANDING_PURE_PYTHON=1``,
:mod:`drake_landing.common.compiled`).

It steps the UAV's equations (:mod:`drake_landing.vehicle.dynamics_kernel`, which the
reference Drake systems ``UavPlant`` and ``Autopilot`` evaluate too) the way Drake's
fixed-step ``runge_kutta3`` integrator steps those systems: Kutta's third-order rule, the
command and the external force held over the tick, the wind (steady, 1-cosine gusts and
Dryden turbulence, :mod:`drake_landing.world.wind_kernel`) sampled at each stage's time.
The touchdown is found the way Drake's witness functions find it: the clearances of
:mod:`drake_landing.monitor.touchdown_kernel` (the UAV's underside above the pad, deck or
ground, less the contact tolerance, and its nose to the cue board) evaluated at each
step's end, a sign change isolated by bisection, re-integrating from the
step's start, to the witness isolation length.

Array layouts (filled by :mod:`drake_landing.flight.uav_flight`):

- ``params``: the body and inner loop
  (:func:`drake_landing.vehicle.dynamics_kernel.pack_params`);
- ``wind``, ``gusts``, ``turbulence``: the wind (:mod:`drake_landing.world.wind_kernel`);
- ``geometry``: the touchdown surfaces (:mod:`drake_landing.monitor.touchdown_kernel`;
  inactive: no touchdown);
- ``platform`` (m, 12): the platform state (:mod:`drake_landing.world.platform_path`)
  every ``platform_step_s`` from t = 0, interpolated by cubic Hermite with its rates;
- ``knot_t`` (K,), ``knot_x`` (K, 12): out: the times and states the steps reached.

The equations it steps are cimported from their modules (C calls, no Python); the
platform's table and the witness isolation are this module's.
"""

import cython

if cython.compiled:
    from cython.cimports.drake_landing.monitor.touchdown_kernel import clearances
    from cython.cimports.drake_landing.vehicle.dynamics_kernel import derivatives
    from cython.cimports.drake_landing.world.wind_kernel import wind_at
else:  # the interpreter runs this source: the UAV's equations' source too
    from drake_landing.common.compiled import shared_source
    derivatives = shared_source("drake_landing.vehicle.dynamics_kernel").derivatives
    wind_at = shared_source("drake_landing.world.wind_kernel").wind_at
    clearances = shared_source("drake_landing.monitor.touchdown_kernel").clearances

N = cython.declare(cython.int, 12)  # the state's size (dynamics.STATE_SIZE)
# Drake's fixed steps stretch by up to this factor to land on an event.
STRETCH = cython.declare(cython.double, 1.01)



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
    # out holds the rotor thrusts until the step's end writes the state there.
    wind_at(t0, wind, gusts, turbulence, air)
    derivatives(params, x0, command, force, air, out, k1)
    for i in range(N):
        stage[i] = x0[i] + h / 2 * k1[i]
    wind_at(t0 + h / 2, wind, gusts, turbulence, air)
    derivatives(params, stage, command, force, air, out, k2)
    for i in range(N):
        stage[i] = x0[i] + -h * k1[i] + 2 * h * k2[i]
    wind_at(t0 + h, wind, gusts, turbulence, air)
    derivatives(params, stage, command, force, air, out, k3)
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
def _witnesses(x: cython.const[cython.double][::1], t: cython.double,
               geometry: cython.const[cython.double][::1],
               platform: cython.const[cython.double][:, ::1], platform_step: cython.double,
               work: cython.double[:, ::1], out: cython.double[::1]) -> cython.void:
    """[touchdown, cue strike]: the LandingMonitor's witness values at t, the platform's
    pose from its table. work: (5, 12) scratch."""
    pose: cython.double[::1] = work[0]
    _platform_at(t, platform, platform_step, pose)
    clearances(x, pose, geometry, work[1:5], out)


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
    active: cython.bint = geometry[0] > 0.5  # touchdown_kernel.T_ACTIVE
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
