"""Flight: the UAV's autopilot, rigid body, wind and touchdown stepped together over each
outer-loop tick by one compiled call (``inner_loop: compiled``, the default).

- ``kernel``: the compiled kernel (Cython in pure-Python mode: the same source runs
  uncompiled with ``DRAKE_LANDING_PURE_PYTHON=1``): the UAV's equations
  (:mod:`drake_landing.vehicle.dynamics_kernel`) integrated as Drake's fixed-step
  ``runge_kutta3`` integrates them, in the wind of :mod:`drake_landing.world.wind_kernel`,
  the touchdown's witnesses (:mod:`drake_landing.monitor.touchdown_kernel`) isolated as
  Drake's Simulator isolates them. Each of those equations is the one module the Drake
  reference systems evaluate too.
- ``UavFlight`` (``uav_flight``): input ports ``command`` (4, %) and ``external_force``
  (3, N); outputs ``state`` (12, as ``UavPlant``'s) and ``wind_velocity`` (3, m/s); ends
  the simulation at the touchdown.

The continuous ``UavPlant``, ``Autopilot``, ``Wind`` and ``LandingMonitor`` (the same
equations under Drake's integrator and witness functions) stay the reference
(``inner_loop: continuous``) and what ``Linearize`` differentiates.

May import: drake_landing.monitor, drake_landing.world, drake_landing.cues,
drake_landing.vehicle, drake_landing.common.
"""
