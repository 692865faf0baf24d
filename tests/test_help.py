"""Each app's --help: its own one-paragraph description and only the config groups it uses."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_module

from cpgquad.config import register_all

APPS = ("coopt", "train", "gaits", "export", "urdf", "calibrate")
# Options of a group an app cannot take, so its --help leaves them out: coopt needs DualSAC's two
# networks, and co-optimisation, gait evaluation and calibration all act through the CPG's phases.
NOT_OFFERED = {
    ("coopt", "agent"): {"sac", "sac_paper"},
    ("coopt", "env"): {"vanilla"},
    ("gaits", "env"): {"vanilla"},
    ("calibrate", "env"): {"vanilla"},
}
CONF = Path(__file__).resolve().parents[1] / "cpgquad" / "conf"


def _help(app: str) -> str:
    run = subprocess.run(
        [sys.executable, "-m", f"cpgquad.apps.{app}", "--help"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout[run.stdout.index(f"cpgquad-{app}:") :]  # the help text on


@pytest.fixture(scope="module")
def helps() -> dict[str, str]:
    return {app: _help(app) for app in APPS}


@pytest.mark.parametrize("app", APPS)
def test_help_describes_the_app_and_lists_exactly_its_groups(helps, app):
    text = helps[app]
    description = text.split("\n\n")[0]
    others = [helps[a].split("\n\n")[0] for a in APPS if a != app]
    assert len(description) > 100 and description not in others
    assert "_schema" not in text and "== Configuration groups ==" not in text
    groups_paragraph = " ".join(
        text.split("Config groups (group=option):")[1].split("\n\n")[0].split()
    )
    listed = dict(re.findall(r"([\w/]+) \(([^)]*)\)", groups_paragraph))
    register_all()
    with initialize_config_module("cpgquad.conf", version_base="1.3"):
        choices = compose(app, return_hydra_config=True).hydra.runtime.choices
    used = {k for k in choices if not k.startswith("hydra/") and "@" not in k}
    assert set(listed) - {"hydra/launcher"} == used
    for group, options in listed.items():
        if not group.startswith("hydra/"):
            shipped = {f.stem for f in (CONF / group).glob("*.yaml")}  # "()": the user brings one
            offered = shipped - NOT_OFFERED.get((app, group), set())
            assert set(filter(None, options.split(", "))) == offered, (group, options)
