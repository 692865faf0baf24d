"""Where an outer iteration's wall time goes: the ``time_*`` columns of ``iterations.csv``."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

TIME_PARTS = (
    "training",  # start_morphology + DualSAC.learn on the body (Alg. 1 lines 3-18)
    "gait_probes",  # the learned gait's probes during training and the kept gait's scoring
    "evaluation",  # the pi_pop rollout of the body (eq 30)
    "search_rollouts",  # the candidates' pi_pop rollouts (the evaluator)
    "search_proposals",  # the searcher's own work: GP fits and suggestions, samplers, surrogate
    "checkpoint",  # model.zip, the new replay-buffer rows, gait.json
    "tracking",  # the previous row to the tables, checkpoint pointer, trackers, progress line
)
TIME_COLUMNS = [*(f"time_{part}" for part in TIME_PARTS), "time_iteration"]


class Stopwatch:
    """Adds up the wall time of named parts between two :meth:`lap` calls.

    The row of an iteration is frozen before it is written to the tables and the trackers, so
    that writing is timed into the next lap (``tracking``); a lap's parts then add up to its
    ``time_iteration`` up to the few untimed statements between them.
    """

    def __init__(self) -> None:
        self._start = time.perf_counter()
        self._parts = dict.fromkeys(TIME_PARTS, 0.0)

    @contextmanager
    def part(self, name: str) -> Iterator[None]:
        """Time the ``with`` block as (more of) part ``name``."""
        self._known(name)
        start = time.perf_counter()
        try:
            yield
        finally:
            self._parts[name] += time.perf_counter() - start

    def move(self, seconds: float, source: str, target: str) -> None:
        """Count ``seconds`` timed as part ``source`` as part ``target`` instead (work done
        inside the other part's block, e.g. the gait probes SB3 calls during training)."""
        self._known(source)
        self._known(target)
        self._parts[source] -= seconds
        self._parts[target] += seconds

    def _known(self, name: str) -> None:
        if name not in self._parts:
            raise KeyError(f"unknown time part {name!r}; known: {', '.join(TIME_PARTS)}")

    def lap(self) -> dict[str, float]:
        """The ``time_*`` columns (s) since the last lap (or construction); starts a new lap."""
        now = time.perf_counter()
        row = {f"time_{name}": seconds for name, seconds in self._parts.items()}
        row["time_iteration"] = now - self._start
        self._start, self._parts = now, dict.fromkeys(TIME_PARTS, 0.0)
        return row
