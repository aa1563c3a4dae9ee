"""analysis/src/seat_toolkit/experiment/recommend_report.py: candidates.csv, the Pareto front, the page section.

Synthetic rows with round numbers; the expected front and columns are worked out by hand (the columns are the
ones the recommendation's issue text lists).
"""
import csv
import re
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from test_recommend import CANDS, EXPOSURE, _rows, _row  # noqa: E402

from seat_toolkit.experiment import recommend_report as rr  # noqa: E402

#: the columns of out/experiment/calibrated/candidates.csv as the issue lists them
ISSUE_COLUMNS = ("seat, controller, spec, spec_hash, a_w_mps2, vdv_mps175, crest_factor, mtvv_mps2, vdv_duration_s, "
                 "governing_metric, iso2631_5_dz_mps2, hours_to_action_a8_h, hours_to_limit_a8_h, "
                 "hours_to_action_vdv_h, hours_to_limit_vdv_h, end_stop_impacts, max_travel_m").split(", ")
#: beyond the issue's: ISO 2631-5 Annex C's risk factor R (the issue asks for it, without naming a column)
EXTRA = ("iso2631_5_risk_R_male", "iso2631_5_risk_R_female")
#: the columns that are means over the seeds (each followed by its _sd)
MEANS = set(ISSUE_COLUMNS + list(EXTRA)) - {"seat", "controller", "spec", "spec_hash", "vdv_duration_s",
                                            "governing_metric"}


def test_csv_columns_are_the_issues():
    cols = rr.csv_columns()
    assert [c for c in cols if not c.endswith("_sd") and c not in EXTRA + ("note",)] == ISSUE_COLUMNS
    assert cols.index("iso2631_5_risk_R_male") == cols.index("iso2631_5_dz_mps2_sd") + 1
    assert {c[:-3] for c in cols if c.endswith("_sd")} == MEANS
    for m in MEANS:
        assert cols.index(f"{m}_sd") == cols.index(m) + 1


def test_pareto_front_by_hand():
    pts = [(1.0, 5.0), (2.0, 2.0), (3.0, 1.0), (2.5, 2.5), (1.0, 6.0), (4.0, 1.0)]
    # (2.5, 2.5) is dominated by (2, 2); (1, 6) by (1, 5); (4, 1) by (3, 1)
    assert rr.pareto_front(pts) == [0, 1, 2]


def _summary(tmp_path):
    rows, index = _rows({
        "ps": {s: [_row(1.0, vdv=2.0), _row(1.0, vdv=2.0)] for s in (1, 2)},
        "ps_qzss": {s: [_row(0.9, vdv=1.9), _row(0.9, vdv=1.9)] for s in (1, 2)},
        "sas/tuned": {1: [_row(0.5, vdv=1.0), _row(0.5, vdv=1.0)], 2: [_row(0.7, vdv=1.2), _row(0.7, vdv=1.2)]},
    })
    for r, (_key, (mass, speed), seed) in zip(rows, index):
        r.update({"psd_peak_m2ps3": 0.1, "psd_peak_hz": 2.0})
    return rr.summarise(rows, index, CANDS, quick=True, duration_s=10.0, exposure=EXPOSURE)


def test_candidates_csv_by_hand(tmp_path):
    s = _summary(tmp_path)
    rr.write_csv(s["table"], tmp_path / "candidates.csv")
    with open(tmp_path / "candidates.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["seat"] for r in rows] == ["ps", "ps_qzss", "sas"] and [r["controller"] for r in rows] == \
        ["passive", "passive", "firmware"]
    sas = rows[2]
    assert sas["spec"] == "t.fcl" and sas["spec_hash"] == "0xBEEF" and sas["governing_metric"] == "a_w"
    assert float(sas["a_w_mps2"]) == pytest.approx(0.6) and float(sas["a_w_mps2_sd"]) == pytest.approx(0.02 ** 0.5)
    # worst a_w 0.7 on seed 2, 0.5 on seed 1: 8 h (0.5/0.5)^2 = 8 h and 8 h (0.5/0.7)^2 = 4.0816 h
    assert float(sas["hours_to_action_a8_h"]) == pytest.approx((8.0 + 8.0 * (0.5 / 0.7) ** 2) / 2, rel=1e-5)
    assert float(sas["vdv_duration_s"]) == 3600.0 and rows[0]["spec_hash"] == "" and rows[0]["spec"] == "-"
    assert not list(tmp_path.glob("*.tmp"))


def test_section_leads_with_the_figure(tmp_path):
    s = _summary(tmp_path)
    assert s["recommendation"]["winner"] == "sas/tuned" and s["figure_png"]
    page = rr.section_html(s)
    assert s["sentence"].startswith("A_w governs") and page.index("<strong>") < page.index("<figure>") \
        < page.index("<table>") < page.index("Exposure")
    assert re.search(r'src="data:image/png;base64,[A-Za-z0-9+/=]{1000,}"', page)
    md = s["markdown"]
    assert s["sentence"] in md and "| to A(8) action 0.5 m/s² (h) |" in md
    assert "sas: no fuzzy table" not in md and "sas: best fuzzy table t.fcl; no verdict against the baselines" in md
    assert rr.section_html(None) == ""
