"""The experiment's seat-bench step: the ranking rule on hand-built rows (no plant), the headline and the
agreement sentence."""
from seat_toolkit.experiment import bench_step


def _row(seat, spec, controller, a_w, vdv, impacts, mtvv=None, label="iso7096:EM6", mass=53.5):
    return {"seat": seat, "spec": spec, "controller": controller, "spec_hash": "" if spec == "passive" else 17436,
            "test_mass_kg": mass, "input": label, "seed": 1, "floor_a_w_mps2": 1.0, "seat_a_w_mps2": a_w,
            "end_stop_impacts": impacts, "max_travel_m": 0.01,
            "seat_metrics": {"a_w_mps2": a_w, "vdv_mps175": vdv, "crest_factor": 4.0,
                             "mtvv_mps2": a_w * 1.2 if mtvv is None else mtvv, "vdv_duration_s": 60.0}}


def _rows():
    base = [_row("ps", "passive", "passive", 0.50, 1.2, 3), _row("ps_qzss", "passive", "passive", 0.30, 0.9, 9),
            _row("sas", "seat_fuzzy.fcl", "firmware", 0.40, 0.8, 0)]
    return base


def test_a_w_ranks_when_no_run_says_vdv_and_impacts_are_a_constraint():
    r = bench_step.rank(_rows(), "iso7096:EM6")
    # ps_qzss has the lowest a_w but more end-stop impacts than ps (9 > 3): not eligible, ranked last
    assert [e["key"] for e in r] == ["sas/seat_fuzzy", "ps", "ps_qzss"]
    assert [e["eligible"] for e in r] == [True, True, False]
    assert r[0]["metric"] == "a_w_mps2" and r[0]["governing_metric"] == "a_w"
    assert abs(r[1]["seat_factor"] - 0.5) < 1e-12


def test_vdv_ranks_all_when_it_governs_one_eligible_candidate():
    rows = _rows()
    rows[0] = _row("ps", "passive", "passive", 0.35, 1.5, 3, mtvv=0.35 * 1.6)   # MTVV/a_w 1.6 > 1.5: VDV governs
    r = bench_step.rank(rows, "iso7096:EM6")
    assert r[0]["metric"] == "vdv_mps175"
    assert [e["key"] for e in r][:2] == ["sas/seat_fuzzy", "ps"]          # VDV 0.8 < 1.5, though a_w 0.40 > 0.35
    assert r[1]["governing_metric"] == "vdv"


def test_a_candidate_missing_a_run_is_not_eligible():
    rows = _rows() + [_row("ps", "passive", "passive", 0.5, 1.2, 3, mass=100.5),
                      _row("sas", "seat_fuzzy.fcl", "firmware", 0.4, 0.8, 0, mass=100.5),
                      _row("ps_qzss", "passive", "passive", 0.3, 0.9, 0, mass=100.5)]
    rows = [r for r in rows if not (r["seat"] == "sas" and r["test_mass_kg"] == 53.5)]   # its light run failed
    r = {e["key"]: e for e in bench_step.rank(rows, "iso7096:EM6")}
    assert not r["sas/seat_fuzzy"]["eligible"] and r["ps"]["eligible"]


def test_other_inputs_are_left_out_and_the_sentences_name_the_input():
    rows = _rows() + [_row("ps", "passive", "passive", 9.0, 9.0, 0, label="sine:1.5:2")]
    bench = {"input": "iso7096:EM6", "class": "EM6", "log": None, "ranking": bench_step.rank(rows, "iso7096:EM6")}
    assert bench["ranking"][1]["a_w_mps2"] == 0.5
    assert bench_step.sentence(bench).startswith("On the seat bench (ISO 7096 class EM6")
    assert "agree" in bench_step.disagreement({"winner": "sas/seat_fuzzy"}, bench)
    d = bench_step.disagreement({"winner": "ps"}, bench)
    assert d.startswith("They disagree") and "ranks it 2 of 2" in d
    bench["log"] = {"source": "/x/floor.mf4", "duration_s": 61.5, "floor_a_w_mps2": 1.234}
    assert bench_step.sentence(bench).startswith("On the measured floor floor.mf4 (61.5 s, floor a_w 1.234 m/s²")


def test_the_ranking_reads_the_same_in_markdown_and_html():
    """One row formatter: the Markdown table of recommendation.md and the HTML table of index.html carry the
    same cells (worked out by hand for the winner), in the ranking's order."""
    import html
    import re

    from seat_toolkit.experiment import recommend_report as rr

    bench = {"input": "iso7096:EM6", "class": "EM6", "log": None, "ranking": bench_step.rank(_rows(), "iso7096:EM6")}
    md = [ln for ln in bench_step.markdown(bench, None).splitlines() if ln.startswith("| ")]
    md_cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in md]
    rec = {"bench": {"sentence": "s", "disagreement": "d", "ranking": bench["ranking"], "input": bench["input"]}}
    page = rr.bench_section_html(rec)
    html_cells = [[html.unescape(c) for c in re.findall(r"<t[hd]>(.*?)</t[hd]>", tr)]
                  for tr in re.findall(r"<tr>(.*?)</tr>", page)]
    assert md_cells == html_cells and md_cells[0] == bench_step.RANKING_HEADER
    assert md_cells[1] == ["1", "sas with seat_fuzzy.fcl", "firmware", "0x441C", "0.400", "0.800", "0.400", "a_w",
                           "0", "10.0", "yes"]
    assert [r[1] for r in md_cells[1:]] == ["sas with seat_fuzzy.fcl", "ps", "ps_qzss"]
