"""tools/sweep's check of its output names goes through the toolkit's one check (``seat_toolkit.files.refusal``):
the same line as every other tool's for each kind of name in the way, and one line (not a traceback) for a name
that cannot be examined."""
from __future__ import annotations

import errno
import os

import pytest

from seat_toolkit import files
from seat_toolkit.experiment import cli_options, sweep


@pytest.mark.parametrize("name", sweep.OUTPUT_NAMES)
@pytest.mark.parametrize("kind,what", [("link", "is a symbolic link"), ("dir", "is a folder"),
                                       ("fifo", "is a FIFO, device or socket")])
def test_each_output_name_refused_with_the_shared_line(tmp_path, name, kind, what):
    (tmp_path / "user.txt").write_text("the user's\n")
    {"link": lambda p: os.symlink(tmp_path / "user.txt", p), "dir": os.mkdir, "fifo": os.mkfifo}[kind](tmp_path / name)
    line = sweep.outputs_problem(tmp_path)
    assert line == f"-o {tmp_path}: {name} {what}, not a regular file: not replaced"
    assert line == f"-o {tmp_path}: {name} {files.refusal(tmp_path / name)}"


def test_regular_or_absent_names_pass(tmp_path):
    assert sweep.outputs_problem(tmp_path) is None
    for name in sweep.OUTPUT_NAMES:
        (tmp_path / name).write_text("")
    assert sweep.outputs_problem(tmp_path) is None


def _deny_under(tmp_path, monkeypatch):
    real_stat, real_lstat = os.stat, os.lstat

    def denied(real):
        def stat(p, *a, **k):
            if os.fspath(p).startswith(str(tmp_path) + os.sep):
                raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), os.fspath(p))
            return real(p, *a, **k)
        return stat

    monkeypatch.setattr(os, "stat", denied(real_stat))
    monkeypatch.setattr(os, "lstat", denied(real_lstat))


def test_a_name_that_cannot_be_examined_is_one_line(tmp_path, monkeypatch):
    """No search permission on DIR (faked: this test may run as root, whom permissions do not stop)."""
    _deny_under(tmp_path, monkeypatch)
    assert sweep.outputs_problem(tmp_path) == f"-o {tmp_path}: runs.jsonl: {os.strerror(errno.EACCES)}"


@pytest.mark.parametrize("names", [("report.md", "best.fcl"), ("bench.csv",), ("surface.csv", "index.html")])
def test_every_tools_output_check_gives_one_line_for_a_name_it_cannot_examine(tmp_path, monkeypatch, names):
    """optimize, calibrate, seat_bench and controller_surface check their names with the same function."""
    _deny_under(tmp_path, monkeypatch)
    assert cli_options.files_problem(names)(tmp_path) == f"-o {tmp_path}: {names[0]}: {os.strerror(errno.EACCES)}"
