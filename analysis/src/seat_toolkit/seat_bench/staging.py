"""The bench's output folder DIR, changed only when a bench is complete: the outputs are built in a temporary
folder beside DIR (``.<DIR name>.seat_bench.XXXXXXXX``) and then moved in, the whole folder renamed to DIR when DIR
did not exist, else each file renamed onto its name in DIR (regular files only: a link, folder, FIFO or device in
the place of an output is refused before anything runs). Not complete (bad input, a failure, a stop signal): the
temporary folder is removed, and so are the parents of DIR the bench created; DIR is as it was.
"""
from __future__ import annotations

import os
import shutil
import signal
import stat
import tempfile
from pathlib import Path

from seat_toolkit.seat_bench.floor_log import BenchError

__all__ = ["OUTPUT_NAMES", "Staging", "outputs_problem"]

#: the names a bench writes in DIR (``floors/`` a folder of floor files)
OUTPUT_NAMES = ("bench.csv", "bench.md", "index.html", "transmissibility.png", "seat_factor.png",
                "floors/broadband_0.5-20Hz.csv", "floors/field_floor.csv")
#: the stop signals, held while the outputs are moved in (a move is not cut in half)
_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _kind(mode: int) -> str:
    return ("a symbolic link" if stat.S_ISLNK(mode) else "a folder" if stat.S_ISDIR(mode)
            else "a FIFO" if stat.S_ISFIFO(mode) else "a device or socket")


def outputs_problem(out_dir) -> str | None:
    """One line naming an output of :data:`OUTPUT_NAMES` in ``out_dir`` that is not a regular file (or ``floors``
    that is not a folder), or None."""
    out = Path(out_dir)
    try:
        mode = os.lstat(out / "floors").st_mode
        if not stat.S_ISDIR(mode):
            return f"-o {out}: floors is {_kind(mode)}, not a folder (the bench neither replaces nor follows it)"
    except FileNotFoundError:
        pass
    for name in OUTPUT_NAMES:
        try:
            mode = os.lstat(out / name).st_mode
        except (FileNotFoundError, NotADirectoryError):
            continue
        if not stat.S_ISREG(mode):
            return (f"-o {out}: {name} is {_kind(mode)}, not a regular file (the bench neither replaces nor "
                    f"follows it: move it away)")
    return None


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


class Staging:
    """The temporary folder ``tmp`` beside the output folder `out` (created, with any missing parent of `out`).

    Parameters
    ----------
    out : Path
        The output folder DIR.
    """

    def __init__(self, out: Path):
        self.out = Path(os.path.abspath(out))
        self.made: list = []            # the parents of DIR this bench created, outermost first
        missing = [q for q in self.out.parents if not q.exists()]
        for q in reversed(missing):
            q.mkdir()
            self.made.append(q)
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.seat_bench.", dir=self.out.parent))
        self.committed = False

    def commit(self) -> None:
        """Move the outputs into DIR (the stop signals held meanwhile: a signal then arrives after it)."""
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        try:
            if not (self.out.exists() or self.out.is_symlink()):
                os.chmod(self.tmp, 0o777 & ~_umask())       # the mode mkdir gives (mkdtemp's is 0700)
                os.rename(self.tmp, self.out)
            else:
                problem = outputs_problem(self.out)
                if problem:
                    raise BenchError(problem)
                for src in sorted(p for p in self.tmp.rglob("*") if p.is_file()):
                    dst = self.out / src.relative_to(self.tmp)
                    dst.parent.mkdir(exist_ok=True)
                    os.replace(src, dst)
            self.committed = True
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def discard(self) -> None:
        """Remove the temporary folder (what is left of it) and, unless committed, the parents this bench made."""
        shutil.rmtree(self.tmp, ignore_errors=True)
        if self.committed:
            return
        for q in reversed(self.made):
            try:
                q.rmdir()
            except OSError:
                break
