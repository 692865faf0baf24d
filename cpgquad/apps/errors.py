"""Turn bad user input into a one-paragraph error and a non-zero exit, not a traceback."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import TypeVar

from omegaconf.errors import OmegaConfBaseException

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
