"""`tools/protogen --check` (``python -m seat_toolkit.codegen.protogen --root COPY``) fails when any generated
file is stale, on a copy of the generator's inputs and outputs (the checked-in tree is never touched): each
generated file of the plant's output record and of the frame code edited by hand, and the record's source or
a DBC range edited without regenerating, are reported by name with exit 1; a bad record source and an unknown
option are one line with exit 2; regenerating the copy makes it pass again."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RECORD_OUTPUTS = ["firmware/protocol/seat_plant.lcm", "plant_sim/src/plant_record.h",
                  "analysis/src/seat_toolkit/logs/plant_record.py"]
COPY = ["firmware/protocol", "firmware/port/host/sil_step.lcm", "plant_sim/plant_record.toml", *RECORD_OUTPUTS[1:]]


@pytest.fixture
def tree(tmp_path):
    for rel in COPY:
        src, dst = ROOT / rel, tmp_path / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst, symlinks=True, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dst)
    return tmp_path


def protogen(tree, *args):
    # the generator of this checkout (the project venv: cantools, lcm-gen), pointed at the copy
    return subprocess.run([sys.executable, "-m", "seat_toolkit.codegen.protogen", "--root", str(tree), *args],
                          capture_output=True, text=True, timeout=300)


def test_check_fails_on_stale_generated_files(tree):
    r = protogen(tree, "--check")
    assert r.returncode == 0, r.stdout + r.stderr
    originals = {rel: (tree / rel).read_text() for rel in RECORD_OUTPUTS}
    # 1. each generated file of the record edited by hand
    for rel in RECORD_OUTPUTS:
        p = tree / rel
        p.write_text(p.read_text().replace("seat_rate_mps", "seat_rate_mm_ps", 1))
    r = protogen(tree, "--check")
    assert r.returncode == 1
    for rel in RECORD_OUTPUTS:
        assert f"stale: {rel}" in r.stdout, r.stdout
    for rel, text in originals.items():
        (tree / rel).write_text(text)
    # 2. the source changed (a column renamed), the generated files not
    src = tree / "plant_sim/plant_record.toml"
    src.write_text(src.read_text().replace('name = "road_right_m"', 'name = "road_right_track_m"'))
    r = protogen(tree, "--check")
    assert r.returncode == 1
    for rel in RECORD_OUTPUTS + ["firmware/protocol/generated/lcm/python/seat_lcm/plant_state.py"]:
        assert f"stale: {rel}" in r.stdout, r.stdout
    # regenerated: the new name is everywhere and --check passes again
    assert protogen(tree).returncode == 0
    assert "road_right_track_m" in (tree / "plant_sim/src/plant_record.h").read_text()
    assert protogen(tree, "--check").returncode == 0


@pytest.mark.parametrize("edit,word", [
    (('name = "seat_defl_m"', 'name = "seat_acc_mps2"'), "appears twice"),
    (('name = "seat_defl_m"', 'name = "seat defl"'), "not an identifier"),
    (('name = "t_s"\ntime = true', 'name = "t_s"'), "exactly the first column is the time"),
    (('[[column]]', '[[column]'), "cannot read"),
])
def test_bad_record_source_is_one_line_exit_2(tree, edit, word):
    src = tree / "plant_sim/plant_record.toml"
    text = src.read_text()
    assert edit[0] in text
    src.write_text(text.replace(edit[0], edit[1], 1))
    before = {rel: (tree / rel).read_text() for rel in RECORD_OUTPUTS}
    r = protogen(tree)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "plant_sim/plant_record.toml" in r.stderr and word in r.stderr, r.stderr
    assert {rel: (tree / rel).read_text() for rel in RECORD_OUTPUTS} == before


def test_unknown_option_is_one_line(tree):
    r = protogen(tree, "--chek")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert lines[0] == "protogen: error: unrecognized arguments: --chek (see protogen --help)"


FRAME_OUTPUTS = ["firmware/protocol/generated/seat_frames.h", "firmware/protocol/generated/seat_frames.c",
                 "firmware/protocol/generated/seat_lcm_map.c"]


def test_check_fails_on_stale_frame_code_and_follows_the_dbc_ranges(tree):
    """The generated frame builders/decoders and the LCM table: a hand edit is stale, and a declared range
    changed in the DBC (EcuMode 0..2 -> 0..3) is stale until regenerated, then appears as the clamp."""
    for rel in FRAME_OUTPUTS:
        p = tree / rel
        original = p.read_text()
        p.write_text(original + "/* edited by hand */\n")
        r = protogen(tree, "--check")
        assert r.returncode == 1 and f"stale: {rel}" in r.stdout, r.stdout
        p.write_text(original)
    dbc = tree / "firmware/protocol/seat_ecu.dbc"
    dbc.write_text(dbc.read_text().replace('SG_ EcuMode : 12|4@1+ (1,0) [0|2] "" DAMPER_DRIVER,DIAG',
                                           'SG_ EcuMode : 12|4@1+ (1,0) [0|3] "" DAMPER_DRIVER,DIAG'))
    r = protogen(tree, "--check")
    assert r.returncode == 1 and "stale: firmware/protocol/generated/seat_frames.h" in r.stdout, r.stdout
    assert protogen(tree).returncode == 0
    assert "#define SEAT_DAMPER_CMD_ECU_MODE_MAX 3U" in (tree / FRAME_OUTPUTS[0]).read_text()
    assert "#define SEAT_ECU_STATUS_ECU_MODE_MAX 2U" in (tree / FRAME_OUTPUTS[0]).read_text()


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_generated_file_not_a_regular_file_is_refused(tree, kind):
    """A link, FIFO or folder where a generated file goes: one line naming it, exit 2, no file of the tree
    written or replaced (before: a link was replaced by a file, a folder raised a traceback mid-write)."""
    import os

    rel = RECORD_OUTPUTS[1]
    p = tree / rel
    (tree / "keep.h").write_text("user's file\n")
    p.unlink()
    {"symlink": lambda: os.symlink(tree / "keep.h", p), "fifo": lambda: os.mkfifo(p), "folder": p.mkdir}[kind]()
    before = {q: (q.lstat().st_mtime_ns, q.read_bytes() if q.is_file() and not q.is_symlink() else None)
              for q in tree.rglob("*") if not q.is_fifo()}
    r = protogen(tree)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and rel in lines[0] and "not replaced" in lines[0], r.stderr
    assert {q: (q.lstat().st_mtime_ns, q.read_bytes() if q.is_file() and not q.is_symlink() else None)
            for q in tree.rglob("*") if not q.is_fifo()} == before
    assert (tree / "keep.h").read_text() == "user's file\n"
