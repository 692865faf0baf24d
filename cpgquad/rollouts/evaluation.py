"""The outcome of one rollout, and the one way it becomes a table row."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

_ALIASES = {"return": "episode_return"}
"""Column names the gait tables use for a field."""


@dataclass(frozen=True)
class Evaluation:
    """The outcome of one deterministic rollout (a candidate body or a gait).

    Attributes:
        fitness: F(pi_pop, xi) of eq 30: the (discounted) return of the rollout.
        episode_return: the undiscounted sum of rewards.
        distance: forward distance covered, m.
        energy: the paper's energy |theta|^2 summed over all mini-steps.
        steps: RL steps run (fewer than the horizon if the robot fell).
        fell: whether the rollout ended with a fall.
        mechanical_energy: the motors' work sum |tau qd| dt over every physics step, J.
        cost_of_transport: mechanical_energy / (m g |distance|); inf if the robot did not move.
            Unlike ``energy`` (the same for every gait of one CPG, so it only counts the steps
            before a fall), these two tell an efficient gait from a wasteful one.
    """

    fitness: float
    episode_return: float
    distance: float
    energy: float
    steps: int
    fell: bool
    mechanical_energy: float = math.nan
    cost_of_transport: float = math.nan

    def to_row(self, columns: Iterable[str] | None = None) -> dict[str, float | int | bool]:
        """The measures as ``{column: value}``: every field, or ``columns`` in that order.

        A column is a field name, or ``return`` (the gait tables' name of ``episode_return``).
        """
        names = [f.name for f in dataclasses.fields(self)] if columns is None else columns
        return {name: getattr(self, _ALIASES.get(name, name)) for name in names}
