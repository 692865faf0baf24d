import math

import numpy as np
import pytest

from cpgquad import CPGParams, Morphology
from cpgquad.gaits import CLASSICAL_GAITS, GaitRecord, classical_gait


def cycle_offset(phases, a, b):
    """Phase of leg b after leg a, in fractions of a cycle, in [0, 1)."""
    return ((phases[a] - phases[b]) / (2 * math.pi)) % 1.0


def test_classical_gaits_have_the_phase_relations_they_name():
    fl, fr, hl, hr = range(4)
    trot, pace, walk = CLASSICAL_GAITS["trot"], CLASSICAL_GAITS["pace"], CLASSICAL_GAITS["walk"]
    assert cycle_offset(trot, fl, hr) == 0 and cycle_offset(trot, fr, hl) == 0
    assert cycle_offset(trot, fl, fr) == pytest.approx(0.5)
    assert cycle_offset(pace, fl, hl) == 0 and cycle_offset(pace, fr, hr) == 0
    assert cycle_offset(pace, fl, fr) == pytest.approx(0.5)
    sequence = [fl, hr, fr, hl]  # each foot a quarter cycle after the one before
    for first, second in zip(sequence, sequence[1:] + sequence[:1], strict=True):
        assert cycle_offset(walk, first, second) == pytest.approx(0.25)
    assert all(np.all(np.abs(p) <= math.pi) for p in CLASSICAL_GAITS.values())


def test_unknown_gait_names_the_allowed_ones():
    with pytest.raises(ValueError, match=r"unknown gait 'gallop'; allowed: pace, trot, walk"):
        classical_gait("gallop")
    assert classical_gait("trot") is not CLASSICAL_GAITS["trot"]  # a copy, safe to modify


def test_gait_record_round_trip(tmp_path):
    morphology = Morphology(1.0, 1.1, 0.9, 1.0, 1.2, 1.0)
    record = GaitRecord.create(morphology, CLASSICAL_GAITS["walk"], name="walk", metrics={"d": 1.5})
    assert len(record.joint_targets) == CPGParams().steps_per_cycle
    targets = np.array(record.joint_targets)
    assert targets.max() == pytest.approx(0.44, abs=1e-6)  # X + R after the transient
    assert targets.min() == pytest.approx(-0.36, abs=1e-2)  # X - R, sampled 24 times a cycle
    loaded = GaitRecord.load(record.save(tmp_path / "run" / "gait.json"))
    assert loaded == record


def test_gait_record_errors(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        GaitRecord.load(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="is not a valid cpgquad-gait/1 file"):
        GaitRecord.load(bad)
    with pytest.raises(ValueError, match="gait phases must be 4 finite numbers"):
        GaitRecord.create(Morphology(), [0.0, math.nan, 0.0, 0.0])
