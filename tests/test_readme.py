"""The README works as written: its set-up on a fresh copy of the repo, its quick start.

The set-up test runs the Python part of the README's set-up block (venv + pip) in a copy of the
repo with the AVR toolchain hidden from PATH, as on a machine before the Debian packages, then
the test discovery and the firmware tests there. To stay fast it installs nothing again: pip
finds every requirement (torch too) already satisfied in this interpreter's site-packages,
given on PYTHONPATH, with no package index, so only the copy's own editable install happens.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
from conftest import AVR_TOOLS, avr_hint

REPO = Path(__file__).resolve().parents[1]
APT_STEPS = (
    "$(command -v sudo) apt-get update",
    "$(command -v sudo) apt-get install -y --no-install-recommends $(cat .ci/apt-packages.txt)",
)
HIDDEN = (*AVR_TOOLS, *(f"avr-{tool}" for tool in ("ld", "objcopy", "as", "g++", "nm")))
HIDDEN = tuple(t for t in HIDDEN if t != "cc")  # the machine has a C compiler, not the AVR parts


def readme_block(name: str) -> str:
    """The text between ``<!-- name -->`` and ``<!-- /name -->`` in a fenced block."""
    text = (REPO / "README.md").read_text()
    match = re.search(rf"<!-- {name} -->\n```\w*\n(.*?)```\n<!-- /{name} -->", text, re.S)
    assert match, f"README.md has no <!-- {name} --> block"
    return match[1]


def test_setup_installs_the_debian_packages_before_the_venv():
    steps = [step.strip() for step in readme_block("setup").strip().split("&&")]
    assert list(steps[: len(APT_STEPS)]) == list(APT_STEPS)
    assert steps[len(APT_STEPS)] == "python3 -m venv .venv"
    ci = (REPO / ".ci" / "run").read_text().splitlines()
    commands = [line for line in ci if not line.lstrip().startswith("#")]
    assert not any("apt-get" in line for line in commands), "CI must use the README's apt step"


def _path_without(tools: tuple[str, ...], directory: Path) -> str:
    """A PATH with every program of the current PATH but ``tools`` (and this venv's bin)."""
    directory.mkdir()
    skip = {Path(sys.prefix, "bin").resolve()}
    for entry in os.environ["PATH"].split(os.pathsep):
        folder = Path(entry)
        if not folder.is_dir() or folder.resolve() in skip:
            continue
        for program in folder.iterdir():
            link = directory / program.name
            if program.name not in tools and not link.exists() and os.access(program, os.X_OK):
                link.symlink_to(program)
    return str(directory)


def _site_packages_without_cpgquad(directory: Path) -> str:
    """This interpreter's site-packages as links, less its own cpgquad install (whose editable
    finder module would shadow the copy's: both have the same name)."""
    directory.mkdir()
    site = Path(sysconfig.get_paths()["purelib"])
    for entry in site.iterdir():
        name = entry.name.lower()
        if not name.startswith(("__editable__", "cpgquad")):
            (directory / entry.name).symlink_to(entry)
    return str(directory)


@pytest.fixture(scope="module")
def fresh_copy(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """A copy of the repo set up with the README's Python steps, and the environment to use it."""
    root = tmp_path_factory.mktemp("newcomer")
    copy = root / "clone"
    ignore = shutil.ignore_patterns(
        ".venv", ".git", "outputs", "multirun", "*.egg-info", "__pycache__", ".*_cache", "build"
    )
    shutil.copytree(REPO, copy, symlinks=True, ignore=ignore)
    environment = {
        "HOME": str(root),
        "PATH": _path_without(HIDDEN, root / "bin"),
        "PYTHONPATH": _site_packages_without_cpgquad(root / "site-packages"),
        "PIP_NO_INDEX": "1",  # everything is already there; nothing may be downloaded
        "PIP_NO_BUILD_ISOLATION": "0",  # build the editable install with the setuptools at hand
        "PIP_FIND_LINKS": "",
        "LANG": "C.UTF-8",
    }
    steps = [s.strip() for s in readme_block("setup").strip().split("&&")]
    python_part = " && ".join(s for s in steps if s not in APT_STEPS)
    setup = subprocess.run(
        ["bash", "-euo", "pipefail", "-c", python_part],
        cwd=copy,
        env=environment,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert setup.returncode == 0, setup.stdout[-2000:] + setup.stderr[-2000:]
    assert "Successfully installed cpgquad" in setup.stdout
    return copy, environment


def test_fresh_setup_finds_the_copy_and_its_suite_and_the_missing_avr_tools_are_one_line(
    fresh_copy,
):
    copy, environment = fresh_copy
    located = subprocess.run(
        [str(copy / ".venv" / "bin" / "python"), "-c", "import cpgquad; print(cpgquad.__file__)"],
        cwd=copy.parent,
        env=environment,
        capture_output=True,
        text=True,
    )
    assert located.stdout.strip() == str(copy / "cpgquad" / "__init__.py"), located.stderr
    # The README's test command, restricted to the AVR tests: it still discovers the whole suite.
    command = ". .venv/bin/activate && python -m pytest -p no:cacheprovider -q -m avr_toolchain"
    run = subprocess.run(
        ["bash", "-c", command], cwd=copy, env=environment, capture_output=True, text=True
    )
    assert run.returncode == 1, run.stdout[-3000:]
    hint = avr_hint([t for t in AVR_TOOLS if t in HIDDEN])
    assert "pkg-config" in hint and "apt-get install" in hint and ".ci/apt-packages.txt" in hint
    lines = run.stdout.splitlines()
    (line,) = [line for line in lines if "AVR toolchain missing" in line]  # once per run
    said = re.fullmatch(re.escape(hint) + r"; (\d+) tests that need it did not run", line)
    assert said, line
    deselected = int(re.search(r"(\d+) deselected", lines[-1])[1])
    assert int(said[1]) > 10 and deselected > 100 + int(said[1]), lines[-1]
    assert "Traceback" not in run.stdout and "FileNotFoundError" not in run.stdout


def test_quick_start_prints_what_the_readme_says(tmp_path):
    run = subprocess.run(
        [sys.executable, "-c", readme_block("quickstart")],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    (expected,) = readme_block("quickstart-output").splitlines()
    (printed,) = run.stdout.splitlines()
    # the same line; its distance within 10 %: a chaotic rollout's last digits vary by CPU
    pattern = re.compile(r"\(46,\) trot, 10 s: ([-+]\d+\.\d{3}) m")
    assert pattern.fullmatch(printed), printed
    assert float(pattern.fullmatch(printed)[1]) == pytest.approx(
        float(pattern.fullmatch(expected)[1]), rel=0.10
    ), (printed, expected)
    assert "pybullet build time" not in run.stdout + run.stderr  # cpgquad imports it quietly
