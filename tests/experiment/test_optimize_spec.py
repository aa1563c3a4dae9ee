"""tools/optimize's spec: the new keys (objectives, held-out seeds, damper range, input ranges, convergence)
and the soil-compactor floor, each bad value named by file:line and key."""
from __future__ import annotations

import pytest

from seat_toolkit.experiment import optimize_spec as os_
from seat_toolkit.experiment import optimize_vars as ov
from seat_toolkit.experiment.optimize_spec import SpecError, load_opt_spec

HEAD = "[optimize]\nseeds = [101, 102]\n"
SCEN = "[[scenario]]\ndriver_mass = 55\n"


def _spec(tmp_path, text):
    f = tmp_path / "o.toml"
    f.write_text(text)
    return f


def test_new_keys_and_holdout(tmp_path):
    cfg = load_opt_spec(_spec(tmp_path, HEAD + 'objectives = ["a_w", "vdv"]\nholdout_seeds = [1, 2, 3]\n'
                              'damper_min_Nspm = 150\ndamper_max_Nspm = 1400\ntune_input_ranges = true\n'
                              + SCEN + '[[scenario]]\ndriver_mass = 98\nfloor = "soil_compactor"\n'))
    assert cfg["objectives"] == ["a_w", "vdv"]
    assert [s["params"]["seed"] for s in cfg["scenarios"]] == [101, 102, 101, 102]
    assert [s["params"]["seed"] for s in cfg["holdout_scenarios"]] == [1, 2, 3, 1, 2, 3]
    assert cfg["scenarios"][2]["params"]["floor"] == os_.soil_compactor_floor() == "iso7096:EM6"
    enc = ov.encoding(cfg)
    assert enc.base_out[0] == 150 and enc.base_out[4] == 1400 and enc.pass_out and enc.n_var == 27
    assert ov.baseline(enc)["out"] == [150.0, 400.0, 800.0, 1200.0, 1400.0]
    assert load_opt_spec(_spec(tmp_path, HEAD + SCEN))["holdout_scenarios"] == []


@pytest.mark.parametrize("bad, where", [
    ('objectives = ["a_w", "mtvv"]', r"o.toml:3: \[optimize\] objectives.*a_w, vdv"),
    ('objectives = []', r"o.toml:3: \[optimize\] objectives: must be"),
    ('holdout_seeds = [1, 101]', r"o.toml:3: \[optimize\] holdout_seeds: must be disjoint"),
    ('damper_min_Nspm = 800\ndamper_max_Nspm = 850', r"o.toml:4: \[optimize\] damper_max_Nspm"),
    ('damper_max_Nspm = -5.0', r"o.toml:3: \[optimize\] damper_max_Nspm: -5.0 out of range"),
    ('convergence_window = 0', r"o.toml:3: \[optimize\] convergence_window"),
    ('tune_input_ranges = 1', r"o.toml:3: \[optimize\] tune_input_ranges: must be bool"),
])
def test_bad_keys_named(tmp_path, bad, where):
    with pytest.raises(SpecError, match=where):
        load_opt_spec(_spec(tmp_path, HEAD + bad + "\n" + SCEN))


def test_floor_takes_no_speed(tmp_path):
    with pytest.raises(SpecError, match="scenario 1: floor .* takes no speed"):
        load_opt_spec(_spec(tmp_path, HEAD + '[[scenario]]\nfloor = "soil_compactor"\nspeed = 3.0\n'))
    with pytest.raises(SpecError, match=r"\[scenario 1\] floor"):
        load_opt_spec(_spec(tmp_path, HEAD + '[[scenario]]\nfloor = "iso7096:EM12"\n'))


def test_test_person_names_are_the_bench_masses(tmp_path):
    # the reference: the seat bench's limit table, read here with tomllib (not through the code under test)
    import tomllib

    from seat_toolkit.seat_bench import limits

    masses = tomllib.loads(limits.TABLE_PATH.read_text())["masses"]
    cfg = load_opt_spec(_spec(tmp_path, HEAD + '[[scenario]]\ndriver_mass = "light"\n'
                              '[[scenario]]\ndriver_mass = "heavy"\nfloor = "soil_compactor"\n'))
    got = [s["params"]["driver_mass"] for s in cfg["scenarios"]]
    assert got == [masses["light"]["value_kg"]] * 2 + [masses["heavy"]["value_kg"]] * 2
    with pytest.raises(SpecError, match=r"o.toml:4: \[scenario 1\] driver_mass: 'medium' is not a test person "
                                        r"\(allowed: a mass in kg, or one of 'light', 'heavy'\)"):
        load_opt_spec(_spec(tmp_path, HEAD + '[[scenario]]\ndriver_mass = "medium"\n'))


def test_checked_in_tuning_specs_use_the_bench_masses():
    # the tuned tables and the baselines are tuned on the bench's test persons, named, not copied as numbers
    from seat_toolkit.experiment import paths

    for name in ("optimize_calibrated_sas", "optimize_calibrated_sas_qzss", "baseline_constant", "baseline_end_stop"):
        text = (paths.ROOT / "analysis/src/seat_toolkit/experiment/specs" / f"{name}.toml").read_text()
        masses = [ln.split("=", 1)[1].strip() for ln in text.splitlines() if ln.startswith("driver_mass")]
        assert masses and set(masses) == {'"light"', '"heavy"'}, name
