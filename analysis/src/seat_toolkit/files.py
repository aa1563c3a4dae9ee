"""Writing an output file whole or not at all: the one atomic writer of the toolkit's tools.

Every writer here goes through a temporary name unique to this process in the target's folder, then one
rename: a reader sees the old file or the new one, never a part; a failure (or a signal) removes the temporary
file.  Only a regular file is replaced: a link, folder, FIFO or device at the target is refused, never replaced
(a caller that follows a link on purpose says ``follow_link=True``: the regular file the link names is replaced
and the link kept).

- :func:`write_atomic`: bytes or text.
- :func:`write_with`: a writer that takes a file name (matplotlib's ``savefig``, pyarrow): the temporary name
  keeps the target's suffix, which such writers read as the format.
- :func:`copy_atomic`: a copy of another file, with its permission bits.
- :func:`write_set`: several files as one set: all or none (fuzzygen's tables and exports).
- :func:`refusal`: why a target would be refused (for a check before any work), or None.
- :func:`replace_folder`: a finished folder (written beside it) in place of an output folder.
- :class:`StagedFolder`: an output folder the user owns, changed only when a job is complete: the outputs built
  in a temporary folder beside it, then moved in file by file (the folder's other files kept).
"""
from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
from pathlib import Path

__all__ = ["StagedFolder", "WriteFailed", "copy_atomic", "open_mode", "refusal", "replace_folder", "write_atomic",
           "write_set", "write_target", "write_with"]

_UMASK = os.umask(0o022)
os.umask(_UMASK)


def open_mode() -> int:
    """The permission bits ``open()`` gives a new file under this process's umask (``mkstemp`` would leave 0600)."""
    return 0o666 & ~_UMASK


class WriteFailed(OSError):
    """An output set could not be written; ``str()`` says exactly what is on disk (one line)."""


def write_target(path, follow_link: bool = False) -> Path:
    """The file written for the output `path`: itself, or with `follow_link` the file a symlink there points to
    (a dangling link: the file it names)."""
    path = Path(path)
    return Path(os.path.realpath(path)) if follow_link and path.is_symlink() else path


def refusal(path, follow_link: bool = False) -> str | None:
    """Why `path` would not be replaced, as the end of a sentence that starts with the path ("is a folder, not a
    regular file: not replaced"), or None when it is a regular file or nothing.

    Parameters
    ----------
    path : path-like
        The output file.
    follow_link : bool
        A symlink is followed (its target is judged); otherwise a symlink is refused.
    """
    path = Path(path)
    if not follow_link and path.is_symlink():
        return "is a symbolic link, not a regular file: not replaced"
    t = write_target(path, follow_link)
    if os.path.lexists(t) and not t.is_file():
        kind = "a folder" if t.is_dir() else "a FIFO, device or socket"
        return f"{'links to' if t != path else 'is'} {kind}, not a regular file: not replaced"
    return None


def _checked_target(path, follow_link: bool) -> Path:
    why = refusal(path, follow_link)
    if why:
        raise OSError(f"{path}: {why}")
    return write_target(path, follow_link)


def _missing_dirs(folder: Path) -> list:
    """The folders from the first missing one down to `folder` (the ones a ``mkdir(parents=True)`` makes)."""
    return list(reversed([p for p in [folder, *folder.parents] if not os.path.lexists(p)]))


def _remove(tmps, made: list) -> None:
    """Remove the temp files `tmps` and the folders in `made` (created by this call, if empty), deepest first."""
    for tmp in tmps:
        if os.path.lexists(tmp):
            os.unlink(tmp)
    for d in reversed(made):
        with contextlib.suppress(OSError):
            d.rmdir()


@contextlib.contextmanager
def _replacing(path, follow_link: bool, make_dirs: bool, mode: int | None, suffix: str = ""):
    """Yield a new temporary file name beside the target of `path`; on a clean exit it gets `mode` (None: as
    ``open()`` would) and is renamed onto the target; on any error it is removed, as are the folders this call
    made."""
    target = _checked_target(path, follow_link)
    made = _missing_dirs(target.parent) if make_dirs else []
    tmp = None
    try:
        if make_dirs:
            target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=suffix, dir=target.parent)
        os.close(fd)
        yield Path(tmp)
        os.chmod(tmp, open_mode() if mode is None else mode)
        os.replace(tmp, target)
    except BaseException:
        _remove([tmp] if tmp else [], made)
        raise


def write_atomic(path, data: bytes | str, mode: int | None = 0o644, *, follow_link: bool = False,
                 make_dirs: bool = False) -> None:
    """Write ``data`` to ``path`` through a temporary name in the same folder (flushed to disk), then rename.

    Parameters
    ----------
    path : path-like
        The output file; its folder must exist unless `make_dirs`.
    data : bytes or str
        The whole content (str is written as UTF-8, newlines as they are).
    mode : int or None
        The file's permission bits (``mkstemp`` would leave 0600); None: what ``open()`` would give.
    follow_link : bool
        A symlink at ``path`` is followed: the regular file it names is replaced, the link kept.
    make_dirs : bool
        Create the missing folders (removed again if the write fails).

    Raises
    ------
    OSError
        ``path`` exists and is not a regular file (message: :func:`refusal`), or the write or rename failed.
    """
    with _replacing(path, follow_link, make_dirs, mode) as tmp:
        with open(tmp, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())


def write_with(path, write, mode: int | None = 0o644, *, follow_link: bool = False, make_dirs: bool = False) -> None:
    """Call ``write(tmp)`` on a temporary name beside ``path`` that ends in the same suffix (``savefig`` and
    pyarrow choose the format by it), then rename it onto ``path``; the parameters as :func:`write_atomic`."""
    with _replacing(path, follow_link, make_dirs, mode, suffix=Path(path).suffix) as tmp:
        write(tmp)


def copy_atomic(src, dst, *, follow_link: bool = False) -> None:
    """Copy the file ``src`` onto ``dst`` (its content, permission bits and times: :func:`shutil.copy2`) through
    a temporary name and a rename; ``dst`` as the path of :func:`write_atomic`."""
    target = _checked_target(dst, follow_link)
    tmp = target.with_name(f".{target.name}.tmp{os.getpid()}")
    try:
        shutil.copy2(src, tmp)
        os.replace(tmp, target)
    except BaseException:
        _remove([tmp], [])
        raise


def _restore(done: list, olds: dict) -> list[str]:
    """Put back the targets in `done` (renamed already) from `olds` (old bytes or None: did not exist);
    returns the ones that could not be restored."""
    lost = []
    for target in reversed(done):
        try:
            if olds[target] is None:
                os.unlink(target)
            else:
                write_atomic(target, olds[target])
        except OSError:
            lost.append(str(target))
    return lost


def _stage(files: dict, follow_links: bool) -> tuple:
    """Every file of the set to a temporary file beside its target (folders made as needed); returns
    ``(temps by target, folders made, old bytes by target)``; on any error removes what it made and raises."""
    tmps: dict[Path, str] = {}
    made: list[Path] = []
    try:
        for path, data in files.items():
            target = _checked_target(path, follow_links)
            made += [p for p in _missing_dirs(target.parent) if p not in made]
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
            tmps[target] = tmp
            with os.fdopen(fd, "wb") as fh:
                fh.write(data.encode() if isinstance(data, str) else data)
            os.chmod(tmp, 0o644)
        olds = {t: (t.read_bytes() if t.is_file() else None) for t in tmps}
    except BaseException:
        _remove(tmps.values(), made)
        raise
    return tmps, made, olds


def write_set(files: dict, follow_links: bool = False) -> None:
    """Write every file or none: all go to temporary files beside their targets first (so a full disk or a
    permission problem leaves the old set untouched), then each is renamed into place; if a rename fails,
    the files renamed already get their old content back (a new one is removed) and every temp is removed.

    Parameters
    ----------
    files : dict
        Path -> content (bytes, or str written as UTF-8); missing folders are made (and removed on failure).
    follow_links : bool
        A symlink among the paths is followed (:func:`write_target`): its regular target is replaced.

    Raises
    ------
    OSError
        Before any rename (nothing changed), e.g. a path that :func:`refusal` refuses.
    WriteFailed
        A rename failed; the message names the file and says whether the old set was restored.
    """
    tmps, made, olds = _stage(files, follow_links)
    done: list[Path] = []
    try:
        for target, tmp in tmps.items():
            os.replace(tmp, target)
            done.append(target)
    except BaseException as err:
        renamed = {tmps[d] for d in done}
        _remove([t for t in tmps.values() if t not in renamed], [])
        lost = _restore(done, olds)
        if not lost:
            _remove([], made)
        failed = next(t for t in tmps if t not in done)
        state = (f"not restored: {', '.join(lost)} (new), the rest old" if lost
                 else "nothing changed (the files renamed before it were restored)")
        reason = getattr(err, "strerror", None) or err.__class__.__name__
        raise WriteFailed(f"cannot rename onto {failed}: {reason}; {state}") from None


def replace_folder(stage, out, keep=()) -> None:
    """Make the finished folder ``stage`` (in ``out``'s folder) the folder ``out``: first the subfolders of the
    old ``out`` named in ``keep`` (real folders, not links, that ``stage`` lacks) are moved into ``stage``; then
    the old ``out`` is renamed aside, ``stage`` renamed to ``out`` and the old one removed, so that ``out`` is
    a whole folder, old or new, at every moment but between two renames.

    Parameters
    ----------
    stage : path-like
        The new folder, on the same file system as ``out``.
    out : path-like
        The output folder (absent, or a folder; the callers refuse a link there before any work).
    keep : iterable of str
        Names of ``out``'s subfolders another step wrote that the new folder keeps.
    """
    stage, out = Path(stage), Path(out)
    old = None
    if os.path.lexists(out):
        for name in keep:
            if (out / name).is_dir() and not (out / name).is_symlink() and not os.path.lexists(stage / name):
                os.replace(out / name, stage / name)
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.rename(out, old / "x")
    os.rename(stage, out)
    if old:
        shutil.rmtree(old, ignore_errors=True)


#: the stop signals, held while a :class:`StagedFolder` moves its outputs in (a move is not cut in half)
_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StagedFolder:
    """An output folder ``out`` changed only when a job is complete.

    The job writes into ``tmp``, a new folder beside ``out`` (``.<out name>.<tag>.XXXXXXXX``; the missing parents
    of ``out`` are made first).  :meth:`commit` then renames ``tmp`` to ``out`` when ``out`` does not exist, else
    renames each file of ``tmp`` onto its name in ``out`` (regular files only: ``problem(out)``, checked again
    here, names one in the way); the stop signals are held meanwhile.  :meth:`discard` removes what is left of
    ``tmp`` and, unless committed, the parents this made: after a failure or a stop ``out`` is as it was.

    Parameters
    ----------
    out : path-like
        The output folder.
    tag : str
        Part of the temporary folder's name (the tool's).
    problem : callable, optional
        ``problem(out) -> str | None``: why the outputs cannot be moved into an existing ``out`` (one line).
    """

    def __init__(self, out, tag: str, problem=None):
        self.out = Path(os.path.abspath(out))
        self.problem = problem
        self.made: list = []            # the parents of out this created, outermost first
        for q in reversed([q for q in self.out.parents if not q.exists()]):
            q.mkdir()
            self.made.append(q)
        self.tmp = Path(tempfile.mkdtemp(prefix=f".{self.out.name}.{tag}.", dir=self.out.parent))
        self.committed = False

    def commit(self) -> None:
        """Move the outputs into ``out`` (the stop signals held meanwhile: one then arrives after it).

        Raises
        ------
        OSError
            ``problem(out)`` found an output name in the way (nothing moved).
        """
        old = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
        try:
            if not os.path.lexists(self.out):
                os.chmod(self.tmp, 0o777 & ~_UMASK)       # the mode mkdir gives (mkdtemp's is 0700)
                os.rename(self.tmp, self.out)
            else:
                why = self.problem(self.out) if self.problem else None
                if why:
                    raise OSError(why)
                for src in sorted(p for p in self.tmp.rglob("*") if p.is_file()):
                    dst = self.out / src.relative_to(self.tmp)
                    dst.parent.mkdir(exist_ok=True)
                    os.replace(src, dst)
            self.committed = True
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)

    def discard(self) -> None:
        """Remove the temporary folder (what is left of it) and, unless committed, the parents this made."""
        shutil.rmtree(self.tmp, ignore_errors=True)
        if self.committed:
            return
        for q in reversed(self.made):
            try:
                q.rmdir()
            except OSError:
                break
