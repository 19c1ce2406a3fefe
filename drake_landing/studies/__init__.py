"""Studies: the helpers the analysis/ scripts, the tests and the notebooks share. ``vision``
(the cue rendered from chosen relative poses, the validation, range and fault sweeps),
``landing`` (the paper's Table 2 and landing-points figure from a sweep), ``ship`` (the
ship study's cells and the deck-attitude sensitivity), ``footage`` and ``board_views`` (a
board rendered from any pose through any lens; calibration and offline-estimation checks).

May import: drake_landing.sweeps, drake_landing.loop, and every layer below them.
"""
