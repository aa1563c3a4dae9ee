"""The sweep spec's ``floor`` run key (``seat_toolkit.experiment.spec``): passed as ``roller_plant --floor``,
checked like the plant checks it, refused with the keys the seat bench has no use for, and passed through to
``tools/sil`` runs."""
import pytest

from seat_toolkit.experiment.runner import plant_command, sil_args
from seat_toolkit.experiment.spec import SpecError, build_runs


def _runs(fixed, vary=None):
    return build_runs({"fixed": fixed, **({"vary": vary} if vary else {})}).runs


def test_floor_key_becomes_the_plant_option(tmp_path):
    runs = _runs({"seat": "sas", "controller": "firmware", "duration": 5},
                 {"floor": ["iso7096:EM3", "sine:1.5:2", str(tmp_path / "f.csv")]})
    cmds = [plant_command(r, "roller_plant", "o.npy") for r in runs]
    assert [c[c.index("--floor") + 1] for c in cmds] == ["iso7096:EM3", "sine:1.5:2", str(tmp_path / "f.csv")]


@pytest.mark.parametrize("bad", ["iso7096:EM0", "iso7096:", "sine:0:1", "sine:500:1", "sine:2:-1", "sine:2:nan",
                                 "sine:2", "sine:a:1", ""])
def test_bad_floor_refused(bad):
    with pytest.raises(SpecError, match="floor"):
        _runs({"seat": "ps", "floor": bad})


def test_floor_folder_refused(tmp_path):
    with pytest.raises(SpecError, match="floor"):
        _runs({"seat": "ps", "floor": str(tmp_path)})


@pytest.mark.parametrize("key, value", [("road", "B"), ("speed", 2.0), ("drum_freq", 30.0)])
def test_floor_without_road_speed_drum(key, value):
    with pytest.raises(SpecError, match=f"takes no {key}"):
        _runs({"seat": "ps", "floor": "sine:2:1", key: value})


def test_floor_passed_to_the_sil_transport():
    (r,) = _runs({"seat": "sas_qzss", "transport": "sil-lcm", "floor": "iso7096:EM5", "duration": 2})
    args = sil_args(r, "out", "build/dev/bin/roller_plant", 60)
    assert args[args.index("--floor") + 1] == "iso7096:EM5"


def test_driver_mass_and_set_table_reach_the_sil_plant():
    """A SIL run's driver mass and `set` table (the seat bench's SIL runs, made by make_run; a sweep spec takes
    both with a SIL transport too) reach the plant as its --set keys: tools/sil has no --driver-mass."""
    from seat_toolkit.experiment.spec import make_run

    r = make_run({"seat": "sas", "transport": "sil-lcm", "driver_mass": 72.5, "duration": 2},
                 {"seat.c_s_Nspm": 900.0})
    args = sil_args(r, "out", "build/dev/bin/roller_plant", 60)
    sets = [args[i + 1] for i, a in enumerate(args) if a == "--set"]
    assert "seat.mass_kg=72.5" in sets
    assert any(s.startswith("seat.c_s_Nspm=900") for s in sets)
