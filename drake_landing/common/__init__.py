"""Common: what every block shares and that knows no block.

The settings machinery (``settings``: the one-line :class:`ConfigError`, the checks, the
structural check of raw YAML against a dataclass schema), frame conventions (``frames``),
SceneGraph helpers (``geometry_util``), physical constants (``constants``) and where the
shipped models and scenarios live (``paths``), and the run's seed as a context parameter
for the systems that draw from it (``seeded``: a mixin, not a system). No Drake systems.

May import: nothing of drake_landing.
"""
