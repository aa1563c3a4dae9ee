"""A sweep spec over the SIL (transport ``sil-lcm`` / ``sil-vcan``): it takes what the runner passes to tools/sil
(``seat_toolkit.experiment.runner.sil_args``: seat, duration, seed, profile, floor, driver_mass as the plant's
``--set seat.mass_kg``, every ``set`` key) and refuses the rest in one line naming the key and what is allowed.
No build needed (the refusals end before any run; the accepted runs are only turned into tools/sil arguments)."""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from seat_toolkit.experiment.runner import sil_args
from seat_toolkit.experiment.spec import PARAMS, SIL_KEYS, SpecError, build_runs

TOP = Path(__file__).resolve().parents[2]
SWEEP = TOP / "tools" / "sweep"


def _sets(args: list) -> list:
    return [args[i + 1] for i, a in enumerate(args) if a == "--set"]


@pytest.mark.parametrize("transport", ["sil-lcm", "sil-vcan"])
def test_driver_mass_and_set_reach_the_sil_plant(transport):
    spec = build_runs({"fixed": {"seat": "sas", "transport": transport, "duration": 2, "controller": "firmware",
                                 "set": {"seat.k_s_Npm": 6000.0}},
                       "vary": {"driver_mass": [60, 100], "set": {"actuator.tau_s": [0.0, 0.01]}}})
    assert len(spec.runs) == 4
    seen = set()
    for r in spec.runs:
        args = sil_args(r, "out", "build/dev/bin/roller_plant", 60)
        assert args[args.index("--bus") + 1] == transport.split("-", 1)[1]
        sets = _sets(args)
        mass, tau = r.p["driver_mass"], r.s["actuator.tau_s"]
        assert f"seat.mass_kg={mass:g}" in sets and "seat.k_s_Npm=6000" in sets, sets
        assert f"actuator.tau_s={tau:g}" in sets, sets
        seen.add((mass, tau))
    assert seen == {(60.0, 0.0), (60.0, 0.01), (100.0, 0.0), (100.0, 0.01)}


def test_every_sil_key_is_passed_on():
    """No key the spec accepts with a SIL transport is dropped on the way to tools/sil (controller is only
    accepted as the firmware, which is what the SIL runs)."""
    run = build_runs({"fixed": {"seat": "sas_qzss", "transport": "sil-lcm", "duration": 2.5, "seed": 4,
                                "profile": "calibrated", "floor": "iso7096:EM5", "driver_mass": 72.5,
                                "controller": "firmware"}}).runs[0]
    args = sil_args(run, "out", "build/dev/bin/roller_plant", 60)
    passed = {"seat": args[args.index("--seat") + 1], "duration": args[args.index("--duration") + 1],
              "seed": args[args.index("--seed") + 1], "profile": args[args.index("--profile") + 1],
              "floor": args[args.index("--floor") + 1]}
    assert passed == {"seat": "sas_qzss", "duration": "2.5", "seed": "4", "profile": "calibrated",
                      "floor": "iso7096:EM5"}
    assert _sets(args) == ["seat.mass_kg=72.5"]
    assert set(run.p) == set(SIL_KEYS)


REFUSED = sorted(set(PARAMS) - set(SIL_KEYS))   # speed, road, drum_freq, config
VALUES = {"speed": 2.0, "road": "B", "drum_freq": 30.0, "config": "plant_sim/config/paper_roller.toml"}


@pytest.mark.parametrize("key", REFUSED)
def test_keys_the_sil_drops_are_refused(key):
    assert REFUSED == ["config", "drum_freq", "road", "speed"]
    with pytest.raises(SpecError, match=rf"\[fixed\] {key}: transport sil-lcm \(tools/sil\) takes only seat, "
                                        rf"duration, .*driver_mass.*\[\*\.set\] keys, not {key}$"):
        build_runs({"fixed": {"seat": "sas", "transport": "sil-lcm", key: VALUES[key]}})


def test_float_controller_refused_over_the_sil():
    with pytest.raises(SpecError, match=r"\[vary\] controller: transport sil-vcan \(tools/sil\) runs the firmware: "
                                        r"controller must be \"firmware\" or absent, got 'float'"):
        build_runs({"fixed": {"seat": "sas", "transport": "sil-vcan"}, "vary": {"controller": ["firmware", "float"]}})


def test_refusal_through_tools_sweep(tmp_path):
    """The command line: exit 2, one line naming the file, line, table and key, nothing written."""
    (tmp_path / "s.toml").write_text('[fixed]\nseat = "sas"\ntransport = "sil-lcm"\n[vary]\ndriver_mass = [60, 100]\n'
                                     'speed = [1.0, 2.0]\n')
    p = subprocess.run([str(SWEEP), str(tmp_path / "s.toml"), "-o", str(tmp_path / "out"), "--no-progress"],
                       capture_output=True, text=True, timeout=120)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and p.stdout == "" and len(lines) == 1, (p.returncode, p.stdout, p.stderr)
    assert re.fullmatch(r"tools/sweep: .*s\.toml:6: \[vary\] speed: transport sil-lcm \(tools/sil\) takes only "
                        r".*, not speed", lines[0]), lines[0]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["s.toml"]
