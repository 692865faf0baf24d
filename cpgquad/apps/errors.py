"""Turn bad user input into a one-paragraph error and a non-zero exit, not a traceback."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import TypeVar

from omegaconf.errors import OmegaConfBaseException

F = TypeVar("F", bound=Callable)

EXIT_BAD_INPUT = 2


def report_bad_input(app: str) -> Callable[[F], F]:
    """Decorate a Hydra task function: ``ValueError``/config errors end the program cleanly.

    The message goes to stderr as ``<app>: error: <what is wrong and what is allowed>``; the
    exit status is 2. Other exceptions (bugs) keep their traceback.
    """

    def decorate(task: F) -> F:
        @functools.wraps(task)
        def wrapper(*args, **kwargs):
            try:
                return task(*args, **kwargs)
            except (ValueError, OmegaConfBaseException) as err:
                message = " ".join(str(err).split())
                print(f"{app}: error: {message}", file=sys.stderr)
                sys.exit(EXIT_BAD_INPUT)

        return wrapper  # type: ignore[return-value]

    return decorate
