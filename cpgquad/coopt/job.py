"""A run's configuration record (``job.json``) and what a resume may change in it.

The record is built from the plain objects a :class:`~cpgquad.coopt.CoOptimization` is given
(settings, agent, searcher options, env kwargs), so it is the same whether the run started from
the app or from Python. A resume compares its own record with the folder's, key by dotted key:
only the keys of :data:`RESUME_OVERRIDES` may differ; they are applied and recorded.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from cpgquad.errors import ConfigError

RESUME_OVERRIDES = {
    "iterations": "extends the run (never below what it had: finished iterations stay)",
    "evaluation.workers": "how many processes step the candidates; not what they compute",
    "trust": "whether a model.zip with pickled entries may be loaded",
    "training.progress_bar": "display only",
}
"""Keys ``resume=`` accepts a new value for, with why that is safe."""


def flatten(record: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}`` (lists stay values)."""
    flat: dict[str, Any] = {}
    for key, value in record.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping) and value:
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def resume_changes(
    folder: str, recorded: Mapping[str, Any], current: Mapping[str, Any]
) -> dict[str, list]:
    """The ``{key: [recorded, current]}`` a resume applies; a :class:`ConfigError` naming the
    keys if any is outside :data:`RESUME_OVERRIDES` or ``iterations`` would shrink."""
    old, new = flatten(recorded), flatten(current)
    changed = {k: [old.get(k), new.get(k)] for k in sorted(set(old) | set(new))}
    changed = {k: v for k, v in changed.items() if v[0] != v[1]}
    refused = sorted(k for k in changed if k not in RESUME_OVERRIDES)
    if refused:
        shown = ", ".join(f"{k}: {changed[k][0]!r} -> {changed[k][1]!r}" for k in refused[:6])
        raise ConfigError(
            f"resume={folder!r} cannot change {refused} ({shown}): a resume continues the run "
            f"as it started; only {sorted(RESUME_OVERRIDES)} may be given with resume="
        )
    if "iterations" in changed and changed["iterations"][1] < changed["iterations"][0]:
        raise ConfigError(
            f"resume={folder!r}: iterations = {changed['iterations'][1]} is below the run's "
            f"{changed['iterations'][0]}; a resume can only extend a run"
        )
    return changed
