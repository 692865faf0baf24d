"""Input checks shared by the config-facing classes: one wording for one kind of mistake."""

from __future__ import annotations


def require_whole(name: str, value: object, minimum: int = 1) -> None:
    """Raise ``ValueError`` unless ``value`` is an int (not a bool) ``>= minimum``.

    The message names the key and what is allowed, e.g.
    ``iterations = -2 must be a whole number >= 1``.
    """
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} = {value!r} must be a whole number >= {minimum}")
