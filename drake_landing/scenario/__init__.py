"""Scenario: every block's settings composed into one reproducible run.

``schema`` (:class:`Scenario`: the sections, the run's seed, duration, start, sweep draws,
command script and integrator), ``loading`` (:func:`load_scenario`: a YAML file plus
``--set`` overrides through Drake's ``yaml_load_typed``, the platform kind's defaults,
validation), ``validation`` (the checks that relate blocks) and ``reference`` (the scenario
reference, docs/scenario_reference.md, generated from the dataclasses).

May import: drake_landing.control, drake_landing.monitor, drake_landing.estimation,
drake_landing.cue_pose, drake_landing.camera, drake_landing.world, drake_landing.cues,
drake_landing.vehicle, drake_landing.common.
"""
