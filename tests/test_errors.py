"""The error path: bad input is a ConfigError (one line, exit 2); a bug keeps its traceback."""

import math

import pytest
from omegaconf import OmegaConf

import cpgquad
from cpgquad.apps.errors import EXIT_BAD_INPUT, report_bad_input
from cpgquad.envs import SimParams
from cpgquad.errors import ConfigError
from cpgquad.export import ExportError


@pytest.mark.parametrize(
    ("make", "fragment"),
    [
        (lambda: cpgquad.Morphology(body_width=2.0), "body_width = 2.0 is outside"),
        (lambda: cpgquad.MorphologyBounds(low=(0.8,) * 5), "low has 5 values, expected 6"),
        (lambda: cpgquad.RobotSpec(leg_radius=-1.0), "leg_radius = -1.0 must be > 0"),
        (lambda: SimParams(max_tilt=math.nan), "SimParams: max_tilt = nan must be a finite number"),
        (lambda: cpgquad.CPGParams(f=7.0), "is not a whole number of mini-steps"),
    ],
)
def test_input_checks_raise_config_errors_which_are_value_errors(make, fragment):
    with pytest.raises(ConfigError, match=fragment) as err:
        make()
    assert isinstance(err.value, ValueError)


def test_export_errors_are_config_errors():
    assert issubclass(ExportError, ConfigError)


def fails_with(error: Exception):
    @report_bad_input("cpgquad-test")
    def task():
        raise error

    return task


@pytest.mark.parametrize(
    "error",
    [
        ConfigError("iterations = -2 must be a whole number >= 1"),
        ExportError("mode = 'x' is not allowed"),
    ],
)
def test_bad_input_ends_with_one_line_and_status_2(error, capsys):
    with pytest.raises(SystemExit) as end:
        fails_with(error)()
    assert end.value.code == EXIT_BAD_INPUT
    assert capsys.readouterr().err == f"cpgquad-test: error: {error}\n"


def test_omegaconf_errors_are_bad_input_too(capsys):
    @report_bad_input("cpgquad-test")
    def task():
        OmegaConf.create({"a": 1}, flags={"struct": True}).b  # noqa: B018

    with pytest.raises(SystemExit) as end:
        task()
    assert end.value.code == EXIT_BAD_INPUT
    assert "Key 'b' is not in struct" in capsys.readouterr().err


@pytest.mark.parametrize("error", [ValueError("zip() argument 2 is shorter"), KeyError("x")])
def test_any_other_error_is_a_bug_and_keeps_its_traceback(error):
    with pytest.raises(type(error)):
        fails_with(error)()
