"""analysis/src/seat_toolkit/experiment/recommend.py and the optimiser's constraints on synthetic result rows.

The rows are made up here with round numbers, so every expected mean, spread and reduction is worked out by
hand in the comments (no call into the code under test to make an expectation). The exposure rules of
``seat_toolkit.analysis.exposure`` are replaced by the stand-in :data:`EXPOSURE` (the agreed API, with the
2002/44/EC arithmetic written out here), so these tests do not depend on that module.
"""
import shutil
import types
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

from seat_toolkit.analysis import exposure  # noqa: E402
from seat_toolkit.experiment import optimize, recommend  # noqa: E402

TAB2 = [4, 4, 3, 0, 0, 3, 2, 1, 0, 1, 3, 1, 0, 1, 2, 1, 0, 1, 2, 4, 0, 1, 1, 2, 4]  # paper Tab. 2, rows ec


def _governing(a_w_mps2, vdv_mps175, crest_factor, mtvv_mps2, duration_s):
    """Stand-in: VDV governs above a crest factor of 9 (ISO 2631-1 §6.3.3's first criterion)."""
    return ("vdv", "crest factor above 9") if crest_factor > 9 else ("a_w", "crest factor at most 9")


def _exposure_hours(a_w_mps2, vdv_mps175, duration_s):
    """Stand-in: 2002/44/EC A(8) = a_w sqrt(T / 8 h), VDV(T) = VDV(t) (T / t)^(1/4), solved for T in h."""
    t_h = duration_s / 3600.0
    return {"hours_to_action_a8_h": 8.0 * (0.5 / a_w_mps2) ** 2, "hours_to_limit_a8_h": 8.0 * (1.15 / a_w_mps2) ** 2,
            "hours_to_action_vdv_h": t_h * (9.1 / vdv_mps175) ** 4, "hours_to_limit_vdv_h": t_h * (21.0 / vdv_mps175) ** 4}


EXPOSURE = types.SimpleNamespace(governing=_governing, exposure_hours=_exposure_hours, EU_ACTION_A8_MPS2=0.5,
                                 EU_ACTION_VDV_MPS175=9.1,  # 2002/44/EC Art. 3(2) action values
                                 # ISO 2631-5 Annex C: the module's (hand-checked in tests/analysis/test_exposure.py)
                                 daily_dose=exposure.daily_dose, compressive_stress_MPa=exposure.compressive_stress_MPa,
                                 risk_factor_R=exposure.risk_factor_R)


def test_grid_points_are_the_fig10_grids():
    full = recommend.grid_points(False)
    assert [p for p in full if p[1] == 1.67] == [(60.0 + 5 * k, 1.67) for k in range(9)]
    assert [p[1] for p in full if p[0] == 85.0 and p[1] != 1.67] == [1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0]
    assert len(full) == 18
    assert recommend.grid_points(True) == [(60.0, 1.67), (85.0, 1.67), (100.0, 1.67), (85.0, 1.0), (85.0, 3.0),
                                           (85.0, 5.0)]


def _config(tmp_path):
    d = tmp_path / "config"
    d.mkdir()
    for name in ("seat_fuzzy.fcl", "baseline_constant.fcl", "my_table.fcl"):
        shutil.copy(ROOT / "firmware/config/seat_fuzzy.fcl", d / name)
    (d / "seat_fuzzy.fis").write_text("not a candidate")
    return d


def test_every_fcl_is_a_candidate_on_its_firmware_build(tmp_path):
    built = []

    def builder(fcl):
        built.append(fcl.name)
        if fcl.name == "my_table.fcl":
            raise RuntimeError("fuzzygen refused it")
        return types.SimpleNamespace(plant=tmp_path / f"{fcl.stem}/roller_plant", spec_hash=0x1234)

    cands = recommend.candidates(_config(tmp_path), builder=builder)
    assert sorted(built) == ["baseline_constant.fcl", "my_table.fcl", "seat_fuzzy.fcl"]  # one build per FCL
    assert [c["key"] for c in cands] == ["ps", "ps_qzss", "sas/baseline_constant", "sas/my_table", "sas/seat_fuzzy",
                                         "sas_qzss/baseline_constant", "sas_qzss/my_table", "sas_qzss/seat_fuzzy"]
    by = {c["key"]: c for c in cands}
    assert by["ps"]["controller"] == "passive" and by["ps"]["role"] == "passive"
    assert by["sas/baseline_constant"]["role"] == "baseline" and by["sas/seat_fuzzy"]["role"] == "fuzzy"
    assert by["sas_qzss/seat_fuzzy"]["plant"] == str(tmp_path / "seat_fuzzy/roller_plant")
    assert by["sas_qzss/seat_fuzzy"]["spec_hash"] == 0x1234 and by["sas/seat_fuzzy"]["controller"] == "firmware"
    # a build that fails: the float controller, flagged, with the FCL's own SpecHash (0x441C: the checked-in
    # header's FUZZY_SPEC_HASH16 of seat_fuzzy.fcl, which my_table.fcl copies)
    assert by["sas/my_table"]["controller"] == "float" and "did not build" in by["sas/my_table"]["note"]
    assert by["sas/my_table"]["spec_hash"] == 0x441C and by["sas/my_table"]["plant"] is None


def test_without_firmware_builds_the_default_build_runs_the_paper_table(monkeypatch):
    monkeypatch.setitem(__import__("sys").modules, "seat_toolkit.firmware.candidate", None)  # import fails
    cands = {c["key"]: c for c in recommend.candidates()}
    assert cands["sas/seat_fuzzy"]["controller"] == "firmware" and cands["sas/seat_fuzzy"]["plant"] is None
    assert cands["sas/seat_fuzzy"]["spec_hash"] == 0x441C
    tuned = cands["sas/seat_fuzzy_tuned_sas"]
    assert tuned["controller"] == "float" and "missing" in tuned["note"]


def test_plan_one_sweep_per_plant(tmp_path):
    def builder(fcl):
        return types.SimpleNamespace(plant=tmp_path / fcl.stem, spec_hash=1)

    cands = recommend.candidates(_config(tmp_path), builder=builder)
    cands[-1] = {**cands[-1], "controller": "float", "plant": None}  # sas_qzss/seat_fuzzy: no build
    plan = recommend.build_plan(cands, quick=True, duration_s=10.0)
    assert [g["plant"] for g in plan] == [None, str(tmp_path / "baseline_constant"), str(tmp_path / "my_table"),
                                          str(tmp_path / "seat_fuzzy")]
    assert [g["name"] for g in plan] == ["default", "baseline_constant", "my_table", "seat_fuzzy"]
    assert sum(len(g["spec"].runs) for g in plan) == len(cands) * 6 * 3
    for g in plan:
        assert len(g["spec"].runs) == len(g["index"]) and len({g["name"] for g in plan}) == len(plan)
        for run, (key, (mass, speed), seed) in zip(g["spec"].runs, g["index"]):
            p, s = run.p, run.s
            assert p["profile"] == "calibrated" and p["driver_mass"] == mass and p["speed"] == speed
            assert p["seed"] == seed and p["duration"] == 10.0
            if key in ("ps", "ps_qzss"):
                assert "controller" not in p and not s and g["plant"] is None
            elif key == "sas_qzss/seat_fuzzy":
                assert p["controller"] == "float" and list(s["fuzzy.rules"]) == TAB2 and g["plant"] is None
                assert list(s["fuzzy.out_centres"]) == [100.0, 400.0, 800.0, 1200.0, 1500.0]
                assert list(s["fuzzy.e_centres"]) == [-0.02, -0.01, 0.0, 0.01, 0.02]
            else:
                assert p["controller"] == "firmware" and not s  # the build's own tables


def _row(aw, vdv=1.0, cf=4.0, mtvv=1.0, travel=0.02, impacts=0, dz=0.1, status="ok"):
    return {"status": status, "a_w_mps2": aw, "vdv_mps175": vdv, "crest_factor": cf, "mtvv_mps2": mtvv,
            "defl_max_abs_m": travel, "end_stop_impacts": impacts, "end_stop_peak_force_N": 100.0 * impacts,
            "iso2631_5_dz_mps2": dz, "vdv_duration_s": 3600.0, "duration": 3610.0}


def _cand(key, role="fuzzy", spec="t.fcl"):
    seat = key.split("/")[0]
    return {"key": key, "seat": seat, "controller": "passive" if role == "passive" else "firmware",
            "spec": "-" if role == "passive" else spec, "fcl": None if role == "passive" else Path(spec),
            "role": role, "spec_hash": None if role == "passive" else 0xBEEF, "plant": None, "note": ""}


CANDS = [_cand("ps", "passive"), _cand("ps_qzss", "passive"), _cand("sas/tuned")]


def _rows(values):
    """values: key -> seed -> list of two grid-point rows."""
    rows, index = [], []
    for key, by_seed in values.items():
        for seed, rs in by_seed.items():
            for k, r in enumerate(rs):
                rows.append(r)
                index.append((key, (60.0 + k, 1.67), seed))
    return rows, index


def test_aggregate_by_hand():
    rows, index = _rows({
        # ps: seed 1 grid mean a_w (1.0 + 3.0)/2 = 2.0, seed 2 (2.0 + 2.0)/2 = 2.0, seed 3 (1.0 + 2.0)/2 = 1.5
        "ps": {1: [_row(1.0, travel=0.03, dz=0.4), _row(3.0, impacts=2)], 2: [_row(2.0), _row(2.0, impacts=1)],
               3: [_row(1.0), _row(2.0)]},
        "ps_qzss": {s: [_row(1.8), _row(1.8)] for s in (1, 2, 3)},
        # VDV 9.1 and 4.55 m/s^1.75 over 1 h: hours to the VDV action value 1 h and 16 h; the least is 1 h
        "sas/tuned": {s: [_row(0.5, vdv=9.1, cf=10.0), _row(1.0, vdv=4.55)] for s in (1, 2, 3)},
    })
    table = recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE)
    ps, sas = table[0], table[2]
    assert ps["by_seed"]["a_w_mps2"] == {1: 2.0, 2: 2.0, 3: 1.5}
    assert ps["a_w_mps2"]["mean"] == pytest.approx(5.5 / 3)
    # sample std of (2, 2, 1.5): mean 11/6, deviations 1/6, 1/6, -1/3 -> var (1/36+1/36+1/9)/2 = 1/12
    assert ps["a_w_mps2"]["spread"] == pytest.approx((1 / 12) ** 0.5)
    assert ps["max_travel_m"]["mean"] == pytest.approx((0.03 + 0.02 + 0.02) / 3)
    assert ps["iso2631_5_dz_mps2"]["mean"] == pytest.approx((0.4 + 0.1 + 0.1) / 3)  # grid max per seed
    assert ps["end_stop_impacts"]["mean"] == pytest.approx(1.0)  # sums 2, 1, 0
    # a_w 3.0 at the worst point of seed 1: 8 h (0.5/3)^2 = 2/9 h; seeds 2, 3: a_w 2.0 -> 8 h / 16 = 0.5 h
    assert ps["hours_to_action_a8_h"]["mean"] == pytest.approx((2 / 9 + 0.5 + 0.5) / 3)
    assert ps["governing"] == "a_w" and ps["vdv_duration_s"] == 3600.0
    assert sas["hours_to_action_vdv_h"]["mean"] == pytest.approx(1.0) and sas["hours_to_action_vdv_h"]["spread"] == 0
    assert sas["hours_to_limit_a8_h"]["mean"] == pytest.approx(8.0 * 1.15 ** 2)  # a_w 1.0 at the worst point
    assert sas["crest_factor"]["mean"] == pytest.approx(7.0)  # (10 + 4) / 2
    # an 8 h day at the worst point: A(8) = the worst a_w 1.0 (an 8 h day is A(8)'s own); VDV 9.1 over 1 h
    # -> 9.1 * 8^(1/4) = 15.30 m/s^1.75 over 8 h
    assert sas["a8_day_mps2"]["mean"] == pytest.approx(1.0) and ps["a8_day_mps2"]["mean"] == pytest.approx(
        (3.0 + 2.0 + 2.0) / 3)
    assert sas["vdv_day_mps175"]["mean"] == pytest.approx(9.1 * 8 ** 0.25)
    assert sas["governing"] == "vdv" and sas["governing_reason"].startswith("VDV governs 3 of 6 runs")
    # ISO 2631-5 Annex C at the worst point: D_z over 1 h as every 8 h day's dose (x 8^(1/6)), S_d = m_z D_zd,
    # R = S_d 240^(1/6) [sum over ages 20-59 of (6.75 - S_age age - m_z 9.81)^-6]^(1/6); seed 1's worst D_z is 0.4
    for sex, mz, slope in (("male", 0.029, 0.052), ("female", 0.025, 0.039)):
        per_dz = mz * 8 ** (1 / 6) * 240 ** (1 / 6) * sum(
            (6.75 - slope * a - mz * 9.81) ** -6 for a in range(20, 60)) ** (1 / 6)
        r = ps[f"iso2631_5_risk_R_{sex}"]
        assert r["mean"] == pytest.approx((0.4 + 0.1 + 0.1) / 3 * per_dz, rel=1e-9)
        assert ps["by_seed"][f"iso2631_5_risk_R_{sex}"][1] == pytest.approx(0.4 * per_dz, rel=1e-9)


def test_vdv_governs_the_ranking():
    rows, index = _rows({
        "ps": {s: [_row(1.0, vdv=10.0), _row(1.0, vdv=10.0)] for s in (1, 2)},
        # the lowest a_w (-50 %) but a VDV only 10 % lower
        "ps_qzss": {s: [_row(0.5, vdv=9.0), _row(0.5, vdv=9.0)] for s in (1, 2)},
        # a_w -20 %, VDV -40 % / -20 % (seed 1 / 2): mean -30, sd 14.1; a shocky run: VDV governs
        "sas/tuned": {1: [_row(0.8, vdv=6.0, cf=12.0), _row(0.8, vdv=6.0)], 2: [_row(0.8, vdv=8.0), _row(0.8, vdv=8.0)]},
    })
    rec = recommend.recommend(recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE))
    assert rec["winner"] == "sas/tuned" and rec["metric"] == "vdv_mps175" and rec["governing"] == "vdv"
    assert rec["reduction_pct"] == pytest.approx(30.0) and rec["reduction_spread_pct"] == pytest.approx(200 ** 0.5)
    assert rec["sentence"].startswith("VDV governs (ISO 2631-1 §6.3.3) for 1 of 3 eligible candidates")
    assert rec["sentence"].endswith("flash t.fcl (SpecHash 0xBEEF) on seat sas: VDV −30.0 % against the passive "
                                    "seat ps (±14.1).")
    # the same rows without the shock: a_w governs everywhere and ps_qzss wins on a_w
    rows[2 * 4]["crest_factor"] = 4.0
    rec = recommend.recommend(recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE))
    assert rec["winner"] == "ps_qzss" and rec["metric"] == "a_w_mps2" and rec["passive_wins"]
    assert rec["sentence"] == ("A_w governs (ISO 2631-1 §6.3.3) for every eligible candidate, so all are ranked by "
                               "a_w: fit the passive seat ps_qzss (no controller to flash): a_w −50.0 % against the "
                               "passive seat ps (±0.0); no rule table beats it.")


def test_end_stops_failures_and_no_exposure_rules():
    rows, index = _rows({
        "ps": {s: [_row(1.0), _row(1.0)] for s in (1, 2)},
        "ps_qzss": {s: [_row(0.8), _row(0.8)] for s in (1, 2)},
        "sas/tuned": {s: [_row(0.5, impacts=3), _row(0.5)] for s in (1, 2)},  # lowest a_w, hits the stops
    })
    rec = recommend.recommend(recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE))
    assert rec["winner"] == "ps_qzss" and rec["excluded_for_end_stops_or_failures"] == ["sas/tuned"]
    assert "Excluded (a failed run, or more end-stop impacts than ps): sas/tuned." in rec["sentence"]
    rows, index = _rows({"ps": {1: [_row(1.0), _row(1.0)]}, "ps_qzss": {1: [_row(1.2), _row(1.2)]},
                         "sas/tuned": {1: [_row(0.1), _row(0.0, status="failed")]}})
    table = recommend.aggregate(rows, index, CANDS, exposure=None)
    assert table[2]["failed"] == 1 and table[2]["a_w_mps2"]["mean"] is None
    assert table[0]["governing"] is None and table[0]["hours_to_action_a8_h"]["mean"] is None
    rec = recommend.recommend(table)
    assert rec["winner"] == "ps" and rec["governing"] is None
    assert rec["sentence"].startswith("A_w ranks the candidates, but which metric governs is unknown: the ISO "
                                      "2631-1 §6.3.3 rules")


def test_a_winner_on_its_end_stops_names_the_best_without():
    rows, index = _rows({
        "ps": {s: [_row(1.0, impacts=4), _row(1.0)] for s in (1, 2)},
        "ps_qzss": {s: [_row(0.5, impacts=2), _row(0.5)] for s in (1, 2)},  # -50 %, 2 impacts (200 N)
        "sas/tuned": {1: [_row(0.7), _row(0.7)], 2: [_row(0.8), _row(0.8)]},  # -30 %, -20 %: mean -25, sd 7.07
    })
    rec = recommend.recommend(recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE))
    assert rec["winner"] == "ps_qzss"
    assert rec["sentence"].endswith("no rule table beats it; it hits its end stops (2.0 impacts per seed over the "
                                    "grid, up to 200 N); without any end-stop impact the best is: flash t.fcl on "
                                    "seat sas: a_w −25.0 % against the passive seat ps (±7.1).")


def test_the_spec_hash_the_firmware_reported():
    rows, index = _rows({"ps": {1: [_row(1.0), _row(1.0)]}, "ps_qzss": {1: [_row(1.0), _row(1.0)]},
                         "sas/tuned": {1: [{**_row(0.5), "spec_hash16": 0xBEEF}, {**_row(0.5), "spec_hash16": 0xBEEF}]}})
    assert recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE)[2]["spec_hash"] == 0xBEEF
    rows[-1]["spec_hash16"] = rows[-2]["spec_hash16"] = 0x441C  # not the FCL that was meant: said, and shown
    e = recommend.aggregate(rows, index, CANDS, exposure=EXPOSURE)[2]
    assert e["spec_hash"] == 0x441C and e["note"] == "the runs' firmware reported SpecHash 0x441C, not the FCL's 0xBEEF"


def test_best_fuzzy_table_against_both_baselines():
    cands = CANDS + [_cand("sas/constant", "baseline", "baseline_constant.fcl"),
                     _cand("sas/end_stop", "baseline", "baseline_end_stop.fcl")]
    vals = {"ps": {s: [_row(1.0), _row(1.0)] for s in (1, 2)}, "ps_qzss": {s: [_row(1.0), _row(1.0)] for s in (1, 2)},
            "sas/tuned": {1: [_row(0.5), _row(0.5)], 2: [_row(0.6), _row(0.6)]},
            "sas/constant": {s: [_row(1.0), _row(1.0)] for s in (1, 2)},  # tuned: -50 %, -40 %: mean -45, sd 7.1
            "sas/end_stop": {1: [_row(0.4), _row(0.4)], 2: [_row(0.8), _row(0.8)]}}  # +25 %, -25 %: 0 ± 35.4
    rows, index = _rows(vals)
    rec = recommend.recommend(recommend.aggregate(rows, index, cands, exposure=EXPOSURE))
    sas = rec["baselines"][0]
    assert sas["seat"] == "sas" and sas["best"] == "sas/tuned" and sas["beats_both"] is False
    assert sas["sentence"] == ("sas: the best fuzzy table t.fcl does not beat both baselines: a_w −45.0 % (±7.1) "
                               "against the constant baseline and +0.0 % (±35.4, within the seed spread) against "
                               "the end-stop baseline.")  # a lower mean (0.55 < 0.6) within the spread: not beaten
    assert rec["baselines"][1]["seat"] == "sas_qzss" and rec["baselines"][1]["beats_both"] is None
    vals["sas/end_stop"] = {s: [_row(0.9), _row(0.9)] for s in (1, 2)}
    rows, index = _rows(vals)
    rec = recommend.recommend(recommend.aggregate(rows, index, cands, exposure=EXPOSURE))
    assert rec["baselines"][0]["beats_both"] is True and "beats both baselines" in rec["baselines"][0]["sentence"]
    rows, index = _rows({k: v for k, v in vals.items() if k != "sas/end_stop"})
    rec = recommend.recommend(recommend.aggregate(rows, index, cands, exposure=EXPOSURE))
    assert rec["baselines"][0]["beats_both"] is None and "baseline_end_stop.fcl not checked in" in \
        rec["baselines"][0]["sentence"]


def test_optimizer_score_constraints():
    rows = [_row(1.0, vdv=2.0, travel=0.05, impacts=1), _row(3.0, vdv=4.0, travel=0.03, impacts=2)]
    f, g = optimize.score(rows, 0.06)
    assert f == pytest.approx(2.0) and g == pytest.approx([-0.01])
    f, g = optimize.score(rows, 0.04, max_impacts=0, vdv_limit=5.0)
    assert g == pytest.approx([0.01, 3.0, -1.0])  # travel 0.05 - 0.04, impacts 3 - 0, VDV 4 - 5
    f, g = optimize.score(rows + [_row(1.0, status="failed")], 0.04, max_impacts=0)
    assert f == optimize.PENALTY and g == [optimize.PENALTY] * 2
    no_count = [{k: v for k, v in rows[0].items() if k != "end_stop_impacts"}]
    assert optimize.score(no_count, 0.06, max_impacts=0)[1][1] == optimize.PENALTY


def test_optimizer_spec_seeds_and_fixed(tmp_path):
    f = tmp_path / "o.toml"
    f.write_text('[optimize]\nseeds = [101, 102]\nmax_end_stop_impacts = 0\n[fixed]\nprofile = "calibrated"\n'
                 '[[scenario]]\ndriver_mass = 60\n[[scenario]]\nspeed = 3.0\n')
    cfg = optimize.load_opt_spec(f)
    assert [(s["params"].get("driver_mass"), s["params"].get("speed"), s["params"]["seed"]) for s in cfg["scenarios"]] \
        == [(60.0, None, 101), (60.0, None, 102), (None, 3.0, 101), (None, 3.0, 102)]
    assert all(s["params"]["profile"] == "calibrated" for s in cfg["scenarios"])
    assert optimize.n_constraints(cfg) == 2
    for bad, where in (('seeds = [1, 1]', "seeds"), ('seeds = []', "seeds"), ('max_end_stop_impacts = -1', "max_end"),
                       ('vdv_limit_mps175 = 0.0', "vdv_limit")):
        f.write_text(f"[optimize]\n{bad}\n[[scenario]]\ndriver_mass = 60\n")
        with pytest.raises(optimize.SpecError, match=where):
            optimize.load_opt_spec(f)
    f.write_text('[optimize]\n[fixed]\nseed = 3\n[[scenario]]\ndriver_mass = 60\n')
    with pytest.raises(optimize.SpecError, match=r"o.toml:3: \[fixed\] seed"):
        optimize.load_opt_spec(f)


def test_checked_in_optimizer_specs_cover_the_envelope():
    import tomllib

    from seat_toolkit.seat_bench import limits

    ranges = {k: v["range_kg"] for k, v in tomllib.loads(limits.TABLE_PATH.read_text())["masses"].items()
              if k in ("light", "heavy")}
    for seat in ("sas", "sas_qzss"):
        cfg = optimize.load_opt_spec(ROOT / f"analysis/src/seat_toolkit/experiment/specs/optimize_calibrated_{seat}.toml")
        road = [s["params"] for s in cfg["scenarios"] if "floor" not in s["params"]]
        pts = {(p["driver_mass"], p["speed"]) for p in road}
        # the ISO 7096 / 10326-1 light and heavy test persons (within the ranges of the bench's table) at 1-5 m/s
        masses = {m for m, _ in pts}
        assert len(masses) == 2 and ranges["light"][0] <= min(masses) <= ranges["light"][1]
        assert ranges["heavy"][0] <= max(masses) <= ranges["heavy"][1] and len({v for _, v in pts}) >= 3
        assert all(1 <= v <= 5 for _, v in pts) and cfg["seat"] == seat and len(cfg["seeds"]) >= 2
        assert not set(cfg["holdout_seeds"] or []) & set(cfg["seeds"])
        assert not set(cfg["seeds"]) & {1, 2, 3}  # the experiment's evaluation seeds stay out of sample
        assert all(s["params"]["profile"] == "calibrated" for s in cfg["scenarios"])


def test_runner_reads_the_firmware_spec_hash(tmp_path):
    from seat_toolkit.experiment import runner

    meta = tmp_path / "plant.meta.json"
    meta.write_text('{"version": "1", "controller_meta": {"spec_hash16": 17436, "ticks": 5}}')
    assert runner.meta_fields(meta)["spec_hash16"] == 0x441C
    meta.write_text('{"version": "1", "controller_meta": {}}')  # passive or float: no SpecHash
    assert "spec_hash16" not in runner.meta_fields(meta)


def test_a_checked_in_fcl_that_does_not_parse_is_one_line(tmp_path):
    d = _config(tmp_path)
    (d / "broken.fcl").write_text("FUNCTION_BLOCK seat\n(* never closed\n")
    with pytest.raises(ValueError, match=r"^\S*broken\.fcl:2: unterminated comment") as e:
        recommend.candidates(d, builder=lambda fcl: pytest.fail("built before every FCL was checked"))
    assert "\n" not in str(e.value)
