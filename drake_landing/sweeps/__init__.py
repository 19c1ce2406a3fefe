"""Sweeps: many landings. ``monte_carlo`` (:func:`run_sweep`: per-run draws seeded from
(seed, index), a local process pool or a Dask cluster, runs.csv, summary.json) and
``worker_pool`` (local workers replaced after N runs or when they die).

May import: drake_landing.sim, drake_landing.scenario, and the blocks below them.
"""
