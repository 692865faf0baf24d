"""The paper's claims about the classical gaits on the leg-length grid (Tables II-IV), tested.

Input is the rows of ``gaits.csv`` of ``cpgquad-gaits mode=classical`` runs over front (xi3) and
hind (xi5) leg lengths, one row per body and gait, as the Table II and sensitivity notebooks
read them. Bodies fall into three blocks as in Table II: longer hind legs (xi3 < xi5), longer
front legs (xi3 > xi5) and equal legs. Each claim comes back as a short text that starts with
its count or truth value, which :func:`supports` reads.
"""

from __future__ import annotations

import math

import pandas as pd

GAITS = ("walk", "trot", "pace")
BLOCKS = ("xi3 < xi5", "xi3 > xi5", "xi3 = xi5")
_SAME = 1e-9  # scale factors are written as decimals: 0.8 + 0.2 need not be 1.0 exactly


def leg_block(xi3: float, xi5: float) -> str:
    """The Table II block of a body with front leg scale ``xi3`` and hind leg scale ``xi5``."""
    if math.isclose(xi3, xi5, abs_tol=_SAME):
        return "xi3 = xi5"
    return "xi3 < xi5" if xi3 < xi5 else "xi3 > xi5"


def claims(rollouts: pd.DataFrame) -> dict[str, str]:
    """Each claim about the classical gaits, evaluated on one setting's rows of ``gaits.csv``.

    ``rollouts`` needs the columns ``xi3``, ``xi5``, ``gait`` and ``distance`` and each of walk,
    trot and pace on each body; a body with several rows (seeds) counts with their mean.
    """
    missing = {"xi3", "xi5", "gait", "distance"} - set(rollouts.columns)
    if missing:
        raise ValueError(f"rollouts lack the columns {sorted(missing)}")
    table = rollouts.pivot_table(index=["xi3", "xi5"], columns="gait", values="distance")
    absent = [g for g in GAITS if g not in table.columns]
    if absent or table[list(GAITS)].isna().any().any():
        raise ValueError(f"every body needs walk, trot and pace; absent gaits: {absent}")
    table = table[list(GAITS)]
    xi3 = table.index.get_level_values("xi3").to_numpy()
    xi5 = table.index.get_level_values("xi5").to_numpy()
    blocks = [leg_block(a, b) for a, b in zip(xi3, xi5, strict=True)]
    if set(blocks) != set(BLOCKS):
        raise ValueError(f"the bodies cover the blocks {sorted(set(blocks))}; need {BLOCKS}")
    m = table.groupby(blocks).mean()

    def fastest_in(block: str) -> list[str]:
        others = [b for b in BLOCKS if b != block]
        return [g for g in GAITS if m.loc[block, g] > max(m.loc[b, g] for b in others)]

    hind, front = fastest_in("xi3 < xi5"), fastest_in("xi3 > xi5")
    ordered = [
        g for g in GAITS if m.loc["xi3 < xi5", g] > m.loc["xi3 > xi5", g] > m.loc["xi3 = xi5", g]
    ]
    trot_wins = table["trot"] > table["walk"]
    far = (xi5 - xi3) >= 0.2 - _SAME
    pace_last = [b for b in BLOCKS if m.loc[b].idxmin() == "pace"]
    nominal = table.loc[(1.0, 1.0)] if (1.0, 1.0) in table.index else None
    if nominal is None:
        nominal_order = "n/a"
    else:
        order = " > ".join(nominal.sort_values(ascending=False).index)
        nominal_order = f"{nominal['trot'] > nominal['walk'] > nominal['pace']} ({order})"
    return {
        "longer hind legs faster (Table II), gaits": f"{len(hind)}/3 {hind}",
        "longer front legs faster (ours), gaits": f"{len(front)}/3 {front}",
        "trot > walk on most bodies (Table II)": f"{trot_wins.mean():.0%} of bodies",
        "walk > trot when xi5 - xi3 >= 0.2 (Table II)": (
            f"{(~trot_wins[far]).mean():.0%} of {far.sum()}" if far.any() else "n/a"
        ),
        "pace slowest in every block (Table II)": f"{len(pace_last)}/3 blocks",
        "trot > walk > pace, nominal body (Table III)": nominal_order,
        "xi3<xi5 > xi3>xi5 > xi3=xi5 (Table IV, Fig. 9), gaits": f"{len(ordered)}/3 {ordered}",
    }


def supports(cell: str) -> bool:
    """Whether one text of :func:`claims` supports its claim: all of a count ("3/3 ..."), more
    than half of a share ("60% of ..."), or "True"; "n/a" supports nothing."""
    head = cell.split()[0]
    if head == "n/a":
        return False
    if "/" in head:
        done, of = head.split("/")
        return int(done) == int(of)
    if head.endswith("%"):
        return float(head[:-1]) > 50
    return head == "True"
