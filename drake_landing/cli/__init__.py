"""CLI: the four commands' argument parsing and printing. ``python -m
drake_landing.simulate``, ``.monte_carlo``, ``.calibrate`` and ``.estimate`` run these
(``main`` in each module).

May import: drake_landing.sweeps, drake_landing.loop, and every layer below them.
"""
