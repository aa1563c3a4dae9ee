"""The toolkit writes its output files through one atomic writer, ``seat_toolkit.files`` (temp name + rename,
regular files only, a link followed only where a caller says so). This test fails on a second one: a rename
(``os.replace``, ``os.rename``) or a temporary file made for one (``mkstemp``, ``NamedTemporaryFile``) anywhere
else in the toolkit's sources."""
import re
import subprocess
from pathlib import Path

TOP = Path(__file__).resolve().parents[2]
ONE = "analysis/src/seat_toolkit/files.py"
PRIMITIVES = re.compile(r"\bos\.(replace|rename)\s*\(|\bmkstemp\s*\(|\bNamedTemporaryFile\s*\(")


def toolkit_sources():
    names = subprocess.run(["git", "ls-files", "-z", "analysis/src/seat_toolkit"], cwd=TOP, capture_output=True,
                           check=True).stdout.decode().split("\0")
    for name in names:
        p = TOP / name
        if name.endswith(".py") and p.is_file() and not p.is_symlink():
            yield name, p.read_text(encoding="utf-8")


def test_one_atomic_writer():
    found = [f"{name}:{i}" for name, text in toolkit_sources() if name != ONE
             for i, line in enumerate(text.splitlines(), 1) if PRIMITIVES.search(line)]
    assert not found, f"renames / temp files outside {ONE} (write through seat_toolkit.files): {found}"


def test_the_detector_sees_each_form():
    for line in ["os.replace(tmp, p)", "os.rename(a, b)", "fd, t = tempfile.mkstemp(dir=d)",
                 "tempfile.NamedTemporaryFile(dir=d, delete=False)"]:
        assert PRIMITIVES.search(line), line
    assert not PRIMITIVES.search("text.replace('a', 'b')") and not PRIMITIVES.search("tempfile.mkdtemp()")
    assert any(name == ONE for name, _ in toolkit_sources())
