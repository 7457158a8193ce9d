"""The ranking keeps the designer's MIC: where a linkage keeps every given MIC, the best does (results.rank_key).

Problems from random Grashof four-bars (:mod:`mic_checks`: 0.4-0.95 of a turn,
every second crank clockwise, a pose at position 1 or not), each MIC taken from
the source mechanism. Which linkages keep a MIC is checked against the four-bar
itself (:func:`mic_checks.check_claims`: the crank's length and direction at
position 1 by simulating it there, the fixed pivot, the coupler's r and δ - α), so
the rule is tested on the truth, not on ``Linkage.mic``. The rule: defect-free
linkages first, then those keeping every given MIC; the one exception allowed is
a defect-free best where every linkage keeping the MIC has a defect, and the
result's note then says which MIC is lost and why.
"""

import json
import os
import sys
from dataclasses import replace

import numpy as np
import pytest

from linkage_lab.input_link import given_mic
from linkage_lab.report import format_report
from linkage_lab.results import has_defect, keeps_mic
from linkage_lab.synthesis import synthesize

sys.path.insert(0, os.path.dirname(__file__))
from mic_checks import check_claims, problems, source_mic  # noqa: E402

# (m, n), MIC kinds: one MIC on (2, 4), (3, 5) and (0, 6) (pure path), two on (1, 5) (Table 1)
CELLS = [((2, 4), ("crank",)), ((3, 5), ("crank",)), ((2, 4), ("fixed_pivot",)), ((3, 5), ("fixed_pivot",)),
         ((1, 5), ("fixed_pivot", "crank")), ((1, 5), ("crank", "coupler")), ((0, 6), ("crank",)),
         ((0, 6), ("fixed_pivot",))]
LOST = "the best linkage does not keep the "


def solved(cells, seeds, count, refine=False):
    """Every problem of the cells, seeds and both first positions (pose or point; no pose without poses), solved:
    (result, mic)."""
    rng = np.random.default_rng(0)
    for (m, n), kinds in cells:
        for first_pose in (False, True) if m else (False,):
            for seed in seeds:
                for fb, p, direction in problems(m, n, count, seed, first_pose):
                    mic = source_mic(fb, direction, kinds, rng)
                    result = synthesize(replace(p, mixed_constraints=mic), refine=refine)
                    check_claims(result, fb, direction, mic)  # what each linkage says it keeps, it keeps
                    yield result, mic


def judge(result, mic):
    """'kept' (the best keeps every given MIC), 'defects' (it does not, every linkage that does has a defect,
    the best has none) or 'none' (no linkage keeps it); fails on a best that misses it for any other reason."""
    given = given_mic(mic)
    links = result.linkages
    assert links
    keeping = [l for l in links if keeps_mic(l, given)]
    lost = [n for n in result.notes if n.startswith(LOST)]
    if keeps_mic(result.best, given):
        assert not lost
        return "kept"
    assert len(lost) == 1
    missed = [k.replace("_", " ") for k in given if k not in result.best.mic]
    assert lost[0].startswith(LOST + " and ".join(missed) + " MIC: ")
    if not keeping:
        assert "no returned linkage keeps every given MIC" in lost[0]
        return "none"
    assert not has_defect(result.best.defects) and all(has_defect(l.defects) for l in keeping)
    assert "have defects" in lost[0] or "has defects" in lost[0]
    assert f"ranks {links.index(keeping[0]) + 1};" in lost[0]
    return "defects"


def test_the_best_keeps_every_given_mic_where_a_linkage_of_its_kind_does():
    """448 problems: (2, 4), (3, 5) and (0, 6) with the crank or the fixed-pivot MIC, (1, 5) with the fixed pivot
    and crank or the crank and coupler; four seeds, eight problems each, a pose at position 1 or not (not in
    (0, 6)). Measured: the best keeps every MIC in all 448; before the MIC tier in 441 (the 7 lost where a
    linkage as free of defects as the best kept the MIC: 2 (2, 4), 1 (3, 5), 4 (0, 6) crank problems)."""
    counts = {"kept": 0, "defects": 0, "none": 0}
    for result, mic in solved(CELLS, (1, 2, 3, 4), 8):
        counts[judge(result, mic)] += 1
    assert sum(counts.values()) == 448
    assert counts["kept"] >= 440 and counts["none"] == 0


@pytest.mark.parametrize("cell", [CELLS[0], CELLS[1], CELLS[4]], ids=["2-4-crank", "3-5-crank", "1-5-pivot-crank"])
def test_refined_the_best_keeps_every_given_mic_where_a_linkage_of_its_kind_does(cell):
    """refine=True on (2, 4) and (3, 5) with the crank MIC, (1, 5) with the fixed pivot and crank: three seeds,
    three problems each, a pose at position 1 or not (54 problems). Measured: the best keeps every MIC in all
    54 (before the MIC tier as well, on main 99b4344; on c55b727, before the two-MIC cells' new input dyads,
    in 53)."""
    kept = 0
    for result, mic in solved([cell], (5, 6, 7), 3, refine=True):
        kept += judge(result, mic) == "kept"
    assert kept == 18


def test_the_note_says_which_mic_the_best_loses_and_why():
    """A (3, 5) problem (seed 8, measured: the one of 128) whose defect-free best misses the crank MIC that only
    linkages with defects keep: the note names the crank MIC and the rank of the best that keeps it, in the
    result, the JSON and the text report; the report's best linkage says it carries none of the given MIC."""
    result, mic = next((r, m) for r, m in solved([((3, 5), ("crank",))], (8,), 8) if judge(r, m) == "defects")
    note = next(n for n in result.notes if n.startswith(LOST))
    assert note.startswith(LOST + "crank MIC: ")
    data = json.loads(json.dumps(result.to_dict()))
    assert note in data["notes"]
    text = format_report(result)
    assert "Note: " + note in text
    assert "(defect-free first, then keeping every given MIC, then by" in text
    assert "(after defect-free first, then keeping every given MIC)." in " ".join(text.split())
    assert "it carries none of the given MIC: not the crank MIC (see the note)" in text
    assert data["linkages"][0]["mic"] == []


def test_a_dyad_is_a_mic_dyad_in_the_json_only_where_every_linkage_it_drives_keeps_every_mic():
    """The JSON's dyad role "mic" is true of every linkage the dyad drives (the crank MIC of a circuit that never
    points the crank at its direction is not carried there); refined linkages' own dyads say what their linkage
    keeps. (2, 4) crank-MIC problems, plain and refined: measured, 77 of the 192 dyads fitted to carry the MIC in
    the 16 plain solves (16 of 48 in the 4 refined) drive a linkage that misses the crank MIC, and are "input" in
    the JSON."""
    turned = 0
    for refine, count in ((False, 8), (True, 2)):
        for result, mic in solved([CELLS[0]], (1,), count, refine=refine):
            given = given_mic(mic)
            roles = [d["role"] for d in result.to_dict()["dyads"]]
            for i, role in enumerate(roles):
                driven = [l for l in result.linkages if l.dyads[0] == i]
                if role == "mic":
                    assert all(keeps_mic(l, given) for l in driven)
                elif result.dyad_roles[i] == "mic":
                    assert any(not keeps_mic(l, given) for l in driven)
                    turned += 1
            for l in result.linkages:
                if l.refined:
                    assert (roles[l.dyads[0]] == "mic") == keeps_mic(l, given)
    assert turned >= 5
