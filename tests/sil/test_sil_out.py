"""tools/sil's output folder: a result.json that is a link, FIFO or folder is refused with one line naming it
and exit 2 before anything starts (seat_toolkit.sil.cli.main, no build needed: the check comes first)."""
import os

import pytest

from seat_toolkit.sil import cli


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_result_json_in_the_way(tmp_path, kind, capsys, snapshot):
    out = tmp_path / "run"
    out.mkdir()
    (tmp_path / "keep.json").write_text("{}\n")
    p = out / "result.json"
    {"symlink": lambda: os.symlink(tmp_path / "keep.json", p), "fifo": lambda: os.mkfifo(p),
     "folder": p.mkdir}[kind]()
    before = snapshot(tmp_path)
    assert cli.main(["--bus", "lcm", "--seat", "sas", "--out", str(out), "--duration", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"sil: error: --out {out}: result.json is ") and \
        "not a regular file: not replaced" in err[0], err
    assert snapshot(tmp_path) == before
