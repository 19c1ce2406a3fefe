"""drake_landing: GPS-free, vision-based landing of a VTOL quadrotor on a moving platform,
simulated with Drake's systems framework."""

__version__ = "0.1.0"
