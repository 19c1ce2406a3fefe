"""Sim: the whole landing as one Drake diagram, and one run of it.

``diagram`` (:func:`build_landing_diagram`: every block wired, with its loggers),
``simulator`` (:func:`make_simulator`, and :func:`reset_simulator` to fly another seed's
run on a built diagram), ``run`` (:func:`run_landing`: simulate, then write result.json,
log.csv, the figures, a replay), ``log`` (log.csv's rows and what result.json counts from
them), ``figures`` (the paper's figures from a log) and ``replay`` (the Meshcat view framed
on the landing).

May import: drake_landing.scenario, drake_landing.touchdown, drake_landing.control,
drake_landing.monitor, drake_landing.estimation, drake_landing.cue_pose,
drake_landing.camera, drake_landing.world, drake_landing.cues, drake_landing.vehicle,
drake_landing.common.
"""
