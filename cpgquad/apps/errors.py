"""Turn bad user input into a one-paragraph error and a non-zero exit, not a traceback."""

from __future__ import annotations

import functools
import os
import sys
from collections.abc import Callable
from typing import TypeVar

from hydra.errors import HydraException, MissingConfigException, OverrideParseException
from omegaconf import DictConfig
from omegaconf.errors import (
    ConfigAttributeError,
    ConfigKeyError,
    OmegaConfBaseException,
    ValidationError,
)

from cpgquad.errors import ConfigError

F = TypeVar("F", bound=Callable)

EXIT_BAD_INPUT = 2
EXIT_STOPPED = 130  # the shell's code for a process ended by Ctrl-C


def report_bad_input(app: str) -> Callable[[F], F]:
    """Decorate a Hydra task function: bad input ends the program cleanly.

    Bad input is a :class:`~cpgquad.errors.ConfigError` (every check of a user's value raises
    one) or an OmegaConf error (a key or type the schema does not allow). The message goes to
    stderr as ``<app>: error: <what is wrong and what is allowed>``; the exit status is 2. Any
    other exception is a bug and keeps its traceback. Ctrl-C (or a SIGTERM a run turns into
    one) ends with one line too, ``<app>: <how it stopped>``, and exit status 130.
    """

    def decorate(task: F) -> F:
        @functools.wraps(task)
        def wrapper(*args, **kwargs):
            try:
                return task(*args, **kwargs)
            except (ConfigError, OmegaConfBaseException) as err:
                message = " ".join(str(err).split())
                print(f"{app}: error: {message}", file=sys.stderr)
                sys.exit(EXIT_BAD_INPUT)
            except KeyboardInterrupt as err:
                print(f"{app}: {' '.join(str(err).split()) or 'interrupted'}", file=sys.stderr)
                sys.exit(EXIT_STOPPED)

        return wrapper  # type: ignore[return-value]

    return decorate


def composition_message(err: HydraException | OmegaConfBaseException) -> str:
    """One line for an error Hydra met while composing: the value and what is allowed.

    An override of the wrong type names the key, the value and the type wanted; a missing
    option lists the group's options (not the ``*_schema`` entries behind them); bad override
    syntax names the override; an unknown key names the key and the keys allowed beside it.
    """
    cause = err.__cause__
    if isinstance(cause, ValidationError) and cause.full_key and cause.value is not None:
        return f"{cause.full_key} = {cause.value!r} is not allowed: {cause.msg.splitlines()[0]}"
    if isinstance(cause, ConfigAttributeError | ConfigKeyError) and cause.full_key:
        parent = cause.parent_node
        keys = [str(k) for k in parent if k != "hydra"] if isinstance(parent, DictConfig) else []
        return f"{cause.full_key} is not a config key; allowed here: {', '.join(keys)}"
    if isinstance(err, MissingConfigException) and err.options:
        options = sorted(o for o in err.options if not o.endswith("_schema"))
        return f"{str(err).splitlines()[0]}; choose one of: {', '.join(options)}"
    if isinstance(err, OverrideParseException):
        return f"{err.override}: {'; '.join(str(err).splitlines())}"
    first = " ".join(str(err).split("\n\n")[0].split())
    if isinstance(cause, OmegaConfBaseException):
        return f"{first}: {cause.msg.splitlines()[0]}"
    return first


def report_bad_overrides(app: str) -> Callable[[F], F]:
    """Decorate a ``@hydra.main`` function (above it): what goes wrong while Hydra composes the
    config (``iterations=abc``, ``optimizer=annealing``, ``nokey=1``, ``agent=[``) ends with
    ``<app>: error: <message>`` (:func:`composition_message`) and exit status 2, as
    :func:`report_bad_input` does for the values the library checks.

    Hydra prints such errors over several lines itself; ``HYDRA_FULL_ERROR=1`` (set for the call)
    makes it raise them instead. Anything else keeps its (then complete) traceback.
    """

    def decorate(main: F) -> F:
        @functools.wraps(main)
        def wrapper(*args, **kwargs):
            previous = os.environ.get("HYDRA_FULL_ERROR")
            os.environ["HYDRA_FULL_ERROR"] = "1"
            try:
                return main(*args, **kwargs)
            except (HydraException, OmegaConfBaseException) as err:
                print(f"{app}: error: {composition_message(err)}", file=sys.stderr)
                sys.exit(EXIT_BAD_INPUT)
            finally:
                if previous is None:
                    os.environ.pop("HYDRA_FULL_ERROR", None)
                else:
                    os.environ["HYDRA_FULL_ERROR"] = previous

        return wrapper  # type: ignore[return-value]

    return decorate
