"""seat_toolkit.files, the toolkit's one atomic writer, against the file system itself (os.stat, the bytes read
back): whole file or nothing, never a link, folder or FIFO replaced, a link followed only on purpose, the
permission bits asked for, no temporary file or folder left behind on failure."""
from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from seat_toolkit import files
from seat_toolkit.seat_bench import floor_log


def _blocker(tmp_path, kind):
    """An output name ``out`` that is a link to a user's file, a FIFO or a folder; returns (path, user's file)."""
    keep = tmp_path / "keep.txt"
    keep.write_text("user's file\n")
    p = tmp_path / "out"
    {"symlink": lambda: os.symlink(keep, p), "fifo": lambda: os.mkfifo(p), "folder": p.mkdir}[kind]()
    return p, keep


def _listing(d):
    return sorted((str(q.relative_to(d)), q.is_symlink(), q.is_dir()) for q in d.rglob("*"))


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
@pytest.mark.parametrize("writer", ["write_atomic", "write_with", "copy_atomic", "write_set"])
def test_never_replaces_a_link_fifo_or_folder(tmp_path, kind, writer):
    p, keep = _blocker(tmp_path, kind)
    src = tmp_path / "src.bin"
    src.write_bytes(b"new")
    before = _listing(tmp_path)
    call = {"write_atomic": lambda: files.write_atomic(p, b"new"),
            "write_with": lambda: files.write_with(p, lambda t: t.write_bytes(b"new")),
            "copy_atomic": lambda: files.copy_atomic(src, p),
            "write_set": lambda: files.write_set({tmp_path / "first": b"1", p: b"new"})}[writer]
    with pytest.raises(OSError, match="not a regular file: not replaced"):
        call()
    assert _listing(tmp_path) == before and keep.read_text() == "user's file\n"


def test_follow_link_replaces_the_target_and_keeps_the_link(tmp_path):
    p, keep = _blocker(tmp_path, "symlink")
    files.write_atomic(p, "new ²\n", follow_link=True)
    assert p.is_symlink() and os.readlink(p) == str(keep)
    assert keep.read_bytes() == "new ²\n".encode("utf-8")
    assert sorted(q.name for q in tmp_path.iterdir()) == ["keep.txt", "out"]


def test_follow_link_to_a_folder_is_refused(tmp_path):
    (tmp_path / "d").mkdir()
    os.symlink(tmp_path / "d", tmp_path / "out")
    assert files.refusal(tmp_path / "out", follow_link=True) == "links to a folder, not a regular file: not replaced"
    with pytest.raises(OSError, match="links to a folder"):
        files.write_atomic(tmp_path / "out", b"x", follow_link=True)


@pytest.mark.parametrize("mode", [0o644, 0o600, 0o755, None])
def test_mode(tmp_path, mode):
    files.write_atomic(tmp_path / "f", b"x", mode=mode)
    want = files.open_mode() if mode is None else mode
    assert stat.S_IMODE((tmp_path / "f").stat().st_mode) == want
    umask = os.umask(0o022)
    os.umask(umask)
    assert files.open_mode() == 0o666 & ~umask


def test_write_with_keeps_the_suffix_and_copy_keeps_the_mode(tmp_path):
    seen = []
    files.write_with(tmp_path / "fig.png", lambda t: (seen.append(t.suffix), t.write_bytes(b"png")))
    assert seen == [".png"] and (tmp_path / "fig.png").read_bytes() == b"png"
    src = tmp_path / "tool"
    src.write_bytes(b"#!/bin/sh\n")
    src.chmod(0o750)
    files.copy_atomic(src, tmp_path / "copy")
    assert stat.S_IMODE((tmp_path / "copy").stat().st_mode) == 0o750
    assert (tmp_path / "copy").read_bytes() == b"#!/bin/sh\n"


def test_failed_write_leaves_the_old_file_and_no_temp_or_folder(tmp_path):
    (tmp_path / "f").write_text("old\n")

    def fail(t):
        t.write_text("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        files.write_with(tmp_path / "f", fail)
    with pytest.raises(OSError, match="No space"):
        files.write_with(tmp_path / "a" / "b" / "g", fail, make_dirs=True)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["f"] and (tmp_path / "f").read_text() == "old\n"


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_floor_file_in_the_way_is_refused(tmp_path, kind):
    """The bench's floor file (a caller that had no test of it): a link, FIFO or folder at the name: its one
    line names the file, nothing replaced."""
    p, keep = _blocker(tmp_path, kind)
    before = _listing(tmp_path)
    with pytest.raises(floor_log.BenchError, match=r"out: .*not a regular file: not replaced"):
        floor_log.write_floor_file(p, np.zeros(10))
    assert _listing(tmp_path) == before and keep.read_text() == "user's file\n"


def test_replace_folder_whole_and_keeps_what_it_is_told(tmp_path):
    """The new folder in place of the old one, the named subfolders of the old one carried over (a link of that
    name is not), nothing else of the old one left, no side folder left."""
    out, stage = tmp_path / "rep", tmp_path / ".rep.partial"
    (out / "controller").mkdir(parents=True)
    (out / "controller" / "f.txt").write_text("old controller\n")
    (out / "stale.txt").write_text("old\n")
    os.symlink(out / "controller", out / "sensitivity")
    stage.mkdir()
    (stage / "index.html").write_text("new\n")
    files.replace_folder(stage, out, keep=("controller", "sensitivity"))
    assert sorted(q.name for q in tmp_path.iterdir()) == ["rep"]
    assert _listing(out) == [("controller", False, True), ("controller/f.txt", False, False),
                             ("index.html", False, False)]
    stage.mkdir()
    (stage / "index.html").write_text("newer\n")
    files.replace_folder(stage, out)                     # no keep: the old folder goes as a whole
    assert _listing(out) == [("index.html", False, False)] and (out / "index.html").read_text() == "newer\n"
    assert sorted(q.name for q in tmp_path.iterdir()) == ["rep"]
    fresh = tmp_path / "new"
    (tmp_path / ".new.partial").mkdir()
    files.replace_folder(tmp_path / ".new.partial", fresh)
    assert fresh.is_dir() and sorted(q.name for q in tmp_path.iterdir()) == ["new", "rep"]
