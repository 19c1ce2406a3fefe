"""The run's seed as a context parameter, so that one built diagram flies any seed's run.

A system whose random draws derive from the scenario's seed mixes in :class:`SeededSystem`:
the seed, and whatever the system draws from it once (a platform path, a turbulence
series), live in an abstract parameter of its context. ``set_seed(context, seed)`` gives a
context another seed's run without rebuilding the diagram (pydrake keeps every built
diagram that holds Python systems); the constructor's seed is the default context's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import AbstractParameterIndex


@dataclass(frozen=True)
class SeedDraw:
    """A seed and what a system drew from it (None for systems that draw per frame)."""
    seed: int
    drawn: Any = None


class SeededSystem:
    """Mixin for a LeafSystem: call :meth:`_declare_seed` in the constructor, read
    :meth:`seed` / :meth:`drawn` in its calculations, and list :meth:`seed_ticket` among the
    prerequisites of any output declared with explicit ones."""

    def _declare_seed(self, seed: int, draw: Callable[[int], Any] | None = None) -> None:
        self._draw_for_seed = draw
        self._default_seed_draw = self._seed_draw(int(seed))
        self._seed_parameter = self.DeclareAbstractParameter(
            AbstractValue.Make(self._default_seed_draw))

    def _seed_draw(self, seed: int) -> SeedDraw:
        if seed < 0:
            raise ValueError(f"a run's seed must be >= 0 (got {seed})")
        return SeedDraw(seed, None if self._draw_for_seed is None else self._draw_for_seed(seed))

    def _seed_value(self, context) -> SeedDraw:
        return context.get_abstract_parameter(self._seed_parameter).get_value()

    def seed(self, context) -> int:
        """The run's seed in this (the system's own) context."""
        return self._seed_value(context).seed

    def drawn(self, context):
        """What the system drew from the context's seed."""
        return self._seed_value(context).drawn

    def default_drawn(self):
        """What the system drew from the constructor's seed."""
        return self._default_seed_draw.drawn

    def set_seed(self, context, seed: int) -> None:
        """Gives the system's own context the run of another seed (draws it now)."""
        if self.seed(context) != int(seed):
            context.get_mutable_abstract_parameter(self._seed_parameter).set_value(
                self._seed_draw(int(seed)))

    def seed_ticket(self):
        """The dependency ticket of the seed parameter."""
        return self.abstract_parameter_ticket(AbstractParameterIndex(self._seed_parameter))
