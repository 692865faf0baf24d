"""The paper's gait claims (cpgquad.gaits.claims) on a leg-length grid whose answers are known."""

import itertools

import pandas as pd
import pytest

from cpgquad.gaits.claims import claims, leg_block, supports

LEGS = (0.8, 1.0, 1.2)


def _grid(two_seeds: bool = False) -> pd.DataFrame:
    """walk = d, trot = 2 d + 0.1, pace = 0.05 with d = xi3 - xi5; with two seeds, two rows
    0.3 below and above each value (their mean is the value)."""
    rows = []
    for xi3, xi5 in itertools.product(LEGS, LEGS):
        d = xi3 - xi5
        for gait, distance in (("walk", d), ("trot", 2 * d + 0.1), ("pace", 0.05)):
            spread = [-0.3, 0.3] if two_seeds else [0.0]
            for k in spread:
                rows.append({"xi3": xi3, "xi5": xi5, "gait": gait, "distance": distance + k})
    return pd.DataFrame(rows)


def test_claims_on_a_grid_computed_by_hand():
    # Block means: walk -0.267 / +0.267 / 0, trot -0.433 / +0.633 / 0.1, pace 0.05 in each of
    # longer hind, longer front, equal legs. Trot beats walk where d > -0.1: the 6 bodies
    # without longer hind legs. The 3 bodies with xi5 - xi3 >= 0.2 all have walk ahead.
    # Slowest gait per block: trot, pace, walk. Nominal: trot 0.1 > pace 0.05 > walk 0.
    assert claims(_grid()) == {
        "longer hind legs faster (Table II), gaits": "0/3 []",
        "longer front legs faster (ours), gaits": "2/3 ['walk', 'trot']",
        "trot > walk on most bodies (Table II)": "67% of bodies",
        "walk > trot when xi5 - xi3 >= 0.2 (Table II)": "100% of 3",
        "pace slowest in every block (Table II)": "1/3 blocks",
        "trot > walk > pace, nominal body (Table III)": "False (trot > pace > walk)",
        "xi3<xi5 > xi3>xi5 > xi3=xi5 (Table IV, Fig. 9), gaits": "0/3 []",
    }


def test_several_seeds_count_with_their_mean():
    assert claims(_grid(two_seeds=True)) == claims(_grid())


def test_supports_reads_counts_shares_and_truth():
    verdicts = [supports(text) for text in claims(_grid()).values()]
    assert verdicts == [False, False, True, True, False, False, False]
    assert supports("3/3 ['walk', 'trot', 'pace']") and not supports("n/a")
    assert not supports("50% of bodies") and supports("True (trot > walk > pace)")


def test_leg_blocks_treat_decimal_sums_as_equal():
    assert leg_block(0.1 * 3, 0.3) == "xi3 = xi5"
    assert leg_block(0.8, 1.0) == "xi3 < xi5" and leg_block(1.2, 1.0) == "xi3 > xi5"


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        (_grid().drop(columns="distance"), r"lack the columns \['distance'\]"),
        (_grid().query("gait != 'pace'"), r"absent gaits: \['pace'\]"),
        (_grid().query("not (gait == 'walk' and xi3 == 0.8 and xi5 == 0.8)"), "absent gaits: "),
        (_grid().query("xi3 >= xi5"), r"cover the blocks \['xi3 = xi5', 'xi3 > xi5'\]"),
    ],
)
def test_incomplete_input_is_refused_with_what_is_missing(rows, message):
    with pytest.raises(ValueError, match=message):
        claims(rows)
