import math

import numpy as np
import pytest

from cpgquad import MORPHOLOGY_FIELDS, Morphology, MorphologyBounds, RobotSpec


def test_paper_order_round_trip():
    values = [0.81, 0.92, 1.03, 1.14, 1.2, 0.8]
    morphology = Morphology.from_array(values)
    assert MORPHOLOGY_FIELDS == (
        "body_width",
        "body_length",
        "front_leg_length",
        "front_leg_radius",
        "hind_leg_length",
        "hind_leg_radius",
    )
    assert morphology.front_leg_length == 1.03 and morphology.hind_leg_radius == 0.8
    np.testing.assert_array_equal(morphology.to_array(), values)
    assert Morphology.from_dict(morphology.to_dict()) == morphology
    assert Morphology.nominal().to_array().tolist() == [1.0] * 6


@pytest.mark.parametrize(
    ("values", "fragment"),
    [
        (
            [1.0, 1.0, math.nan, 1.0, 1.0, 1.0],
            "Morphology: front_leg_length = nan must be a finite number",
        ),
        (
            [1.0, 1.0, 1.0, 1.0, math.inf, 1.0],
            "Morphology: hind_leg_length = inf must be a finite number",
        ),
        ([1.0] * 5, "expected 6 scale factors"),
        ([1.0] * 7, "got 7"),
        ([1.0, 1.3, 1.0, 1.0, 1.0, 1.0], "body_length = 1.3 is outside its bounds [0.8, 1.2]"),
        ([1.0, 1.0, 1.0, 0.5, 1.0, 1.0], "front_leg_radius = 0.5 is outside its bounds [0.8, 1.2]"),
        (["a", 1, 1, 1, 1, 1], "expected 6 numbers"),
    ],
)
def test_bad_morphology_names_field_value_and_range(values, fragment):
    with pytest.raises(ValueError) as err:
        Morphology.from_array(values)
    assert fragment in str(err.value)


def test_bounds_are_configurable_and_checked():
    wide = MorphologyBounds(low=(0.5,) * 6, high=(1.5,) * 6)
    assert Morphology.from_array([1.4] * 6, bounds=wide).body_width == 1.4
    with pytest.raises(ValueError, match=r"body_width bounds are inverted: low 1.2 > high 0.8"):
        MorphologyBounds.from_mapping(
            {n: ([1.2, 0.8] if n == "body_width" else [0.8, 1.2]) for n in MORPHOLOGY_FIELDS}
        )
    with pytest.raises(ValueError, match=r"lower bound 0\.0 must be > 0"):
        MorphologyBounds(low=(0.0,) * 6, high=(1.0,) * 6)
    with pytest.raises(ValueError, match=r"unknown fields \['tail'\]"):
        MorphologyBounds.from_mapping({"tail": [1, 2]})
    sample = wide.sample(np.random.default_rng(0))
    assert all(0.5 <= v <= 1.5 for v in sample.to_array())


def test_dict_with_wrong_keys_is_refused():
    with pytest.raises(
        ValueError, match=r"unknown fields \['leg'\] / missing fields \['body_width'\]"
    ):
        Morphology.from_dict({"leg": 1.0, **{n: 1.0 for n in MORPHOLOGY_FIELDS[1:]}})


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"body_length": 0.0}, "body_length = 0.0 must be > 0"),
        ({"leg_radius": -0.005}, "leg_radius = -0.005 must be > 0"),
        ({"leg_density": math.nan}, "RobotSpec: leg_density = nan must be a finite number"),
        ({"joint_lower": 1.0, "joint_upper": -1.0}, "joint limits are inverted"),
        (
            {"edge_offset": 0.05},
            "edge_offset = 0.05 must be smaller than half the smaller body side",
        ),
    ],
)
def test_bad_robot_spec(kwargs, fragment):
    with pytest.raises(ValueError) as err:
        RobotSpec(**kwargs)
    assert fragment in str(err.value)


def test_nominal_robot_weighs_about_130_grams():
    spec = RobotSpec()
    body = spec.body_density * spec.body_length * spec.body_width * spec.body_height
    legs = 4 * spec.leg_density * math.pi * spec.leg_radius**2 * spec.leg_length
    assert 0.105 < body < 0.115
    assert 0.125 < body + legs < 0.135
