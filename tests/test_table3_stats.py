"""The p-values of the Table III sample script, against Welch's formula written out by hand.

``samples/table3/table3.py table`` prints REPRODUCTION.md's p-values; a wrong test there would
change a verdict, so its helper is checked here on the numbers of that table.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest
from scipy.stats import t

SCRIPT = Path(__file__).resolve().parents[1] / "samples" / "table3" / "table3.py"


@pytest.fixture(scope="module")
def p_value():
    spec = importlib.util.spec_from_file_location("table3_script", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module._p_value


def test_two_samples_give_welchs_p(p_value) -> None:
    learned, pso = (5.084, 1.113, 5), (5.579, 2.561, 3)
    a, b = learned[1] ** 2 / learned[2], pso[1] ** 2 / pso[2]
    statistic = (learned[0] - pso[0]) / math.sqrt(a + b)
    dof = (a + b) ** 2 / (a**2 / (learned[2] - 1) + b**2 / (pso[2] - 1))
    assert p_value(learned, pso) == pytest.approx(2 * t.sf(abs(statistic), dof), rel=1e-9)
    assert p_value(learned, pso) == pytest.approx(0.776, abs=5e-4)  # REPRODUCTION.md's value


def test_a_single_value_gives_the_one_sample_p_of_the_reference(p_value) -> None:
    learned, one_search = (3.615, 1.535, 5), (5.824, 0.18, 1)
    statistic = (learned[0] - one_search[0]) / (learned[1] / math.sqrt(learned[2]))
    expected = 2 * t.sf(abs(statistic), learned[2] - 1)
    assert p_value(learned, one_search) == pytest.approx(expected, rel=1e-9)
    assert p_value(learned, one_search) == pytest.approx(0.0323, abs=5e-5)
    assert p_value(learned, (5.824, 99.0, 1)) == p_value(learned, one_search)  # its sd is unused


def test_a_reference_of_one_value_has_no_p(p_value) -> None:
    assert math.isnan(p_value((3.6, 0.0, 1), (0.77, 0.07, 5)))
