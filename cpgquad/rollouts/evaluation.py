"""The outcome of one rollout, and the one way it becomes a table row (and back)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

_ALIASES = {"return": "episode_return"}
"""Column names the gait tables use for a field."""
_PARSE: dict[str, Callable[[str], Any]] = {
    "float": float,
    "int": int,
    "bool": lambda v: v == "True",
}
"""How a field of each (annotated) type is read back from CSV text."""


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

    @classmethod
    def from_row(cls, row: Mapping[str, Any]) -> Evaluation:
        """The evaluation a :meth:`to_row` row of every field holds, its values as written or
        as CSV text (``fell`` as ``True``/``False``); a field may go by its table alias."""
        columns = {field: column for column, field in _ALIASES.items()}
        values = {}
        for f in dataclasses.fields(cls):
            value = row[columns[f.name]] if columns.get(f.name) in row else row[f.name]
            values[f.name] = _PARSE[f.type](value) if isinstance(value, str) else value
        return cls(**values)


TABLE_COLUMNS = tuple(
    next((c for c, name in _ALIASES.items() if name == f.name), f.name)
    for f in dataclasses.fields(Evaluation)
)
"""Every field of :class:`Evaluation` by the gait tables' column names."""
