"""Suite-wide set-up: tests that need the AVR toolchain say in one line what to install.

Mark such a test (or module) ``@pytest.mark.avr_toolchain``. When a tool is missing, each marked
test fails before its fixtures run, with :data:`AVR_HINT` as its whole report, instead of a
``FileNotFoundError`` traceback from deep inside a fixture.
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


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> None:
    if item.get_closest_marker("avr_toolchain") and (missing := missing_avr_tools()):
        pytest.fail(avr_hint(missing), pytrace=False)
