"""Suite-wide set-up: tests that need the AVR toolchain say in one line what to install.

Mark such a test (or module) ``@pytest.mark.avr_toolchain``. When a tool is missing, the marked
tests are not run and the run says so once, at its end, in one line (:func:`avr_hint`, with the
number of tests left out), and fails (exit status 1), also when nothing else was selected,
instead of a ``FileNotFoundError`` traceback from deep inside a fixture for each test.
"""

from __future__ import annotations

import shutil

import pytest

# What the firmware tests call: the Arduino build, the AVR binutils, and the C compiler and
# pkg-config that build the libsimavr harness.
AVR_TOOLS = ("arduino-builder", "avr-gcc", "avr-size", "cc", "pkg-config")
INSTALL = "sudo apt-get install -y --no-install-recommends $(cat .ci/apt-packages.txt)"


def missing_avr_tools() -> list[str]:
    """The tools of :data:`AVR_TOOLS` that are not on PATH."""
    return [tool for tool in AVR_TOOLS if shutil.which(tool) is None]


def avr_hint(missing: list[str]) -> str:
    """The one line a marked test fails with when ``missing`` tools are not on PATH."""
    return (
        f"AVR toolchain missing ({', '.join(missing)} not on PATH): "
        f"install the Debian packages with `{INSTALL}` (README, Set up)"
    )


NOT_RUN = pytest.StashKey[list]()
"""The marked tests a run left out because the toolchain is missing (and which tools were)."""


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    marked = [item for item in items if item.get_closest_marker("avr_toolchain")]
    missing = missing_avr_tools() if marked else []
    config.stash[NOT_RUN] = [marked, missing] if missing else [[], []]
    if missing:
        items[:] = [item for item in items if not item.get_closest_marker("avr_toolchain")]
        config.hook.pytest_deselected(items=marked)


def pytest_terminal_summary(terminalreporter, config: pytest.Config) -> None:
    marked, missing = config.stash.get(NOT_RUN, [[], []])
    if marked:
        line = f"{avr_hint(missing)}; {len(marked)} tests that need it did not run"
        terminalreporter.write_line(line, red=True, bold=True)


def pytest_sessionfinish(session: pytest.Session, exitstatus: int) -> None:
    marked, _ = session.config.stash.get(NOT_RUN, [[], []])
    if marked and exitstatus in (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED):
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
