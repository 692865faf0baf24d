"""Bad user input: the one error family the apps report as a one-line message.

Every check of a value a user gives (a config key, a constructor argument, a file named on the
command line) raises :class:`ConfigError` or a subclass, with a message that names the key, the
value and what is allowed. The apps turn exactly these (and OmegaConf's own errors) into
``<app>: error: <message>`` and exit status 2; any other exception is a bug and keeps its
traceback. ``ConfigError`` is a ``ValueError``, so ``except ValueError`` still catches it.
"""

from __future__ import annotations

import math
import numbers


class ConfigError(ValueError):
    """A value the user gave is not allowed; the message says which, and what is."""


def require_whole(name: str, value: object, minimum: int = 1, *, allow_none: bool = False) -> None:
    """Raise :class:`ConfigError` unless ``value`` is an int (not a bool) ``>= minimum``.

    The message names the key and what is allowed, e.g.
    ``iterations = -2 must be a whole number >= 1``; with ``allow_none`` None is accepted too.
    """
    if allow_none and value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        alternative = " or null" if allow_none else ""
        raise ConfigError(f"{name} = {value!r} must be a whole number >= {minimum}{alternative}")


def require_finite(name: str, value: object) -> float:
    """``value`` as a float; :class:`ConfigError` unless it is a finite real number (an int,
    a float or a NumPy scalar; no bool), e.g. ``speed = 'fast' must be a finite number``."""
    if (
        isinstance(value, bool)
        or not isinstance(value, numbers.Real)
        or not math.isfinite(float(value))
    ):
        raise ConfigError(f"{name} = {value!r} must be a finite number")
    return float(value)
