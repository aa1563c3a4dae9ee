"""Every component that is in the repository is built and tested unconditionally.

No CMake guard skips a folder or a target because it "does not exist yet" (`if(EXISTS ...)`, "not defined
yet; skipped"), and no `PLANT_HAVE_*` macro compiles a code path in or out of the plant: such paths are
code nobody tests. This test fails on any new one in a tracked source or CMake file.
"""
import re
import subprocess
from pathlib import Path

TOP = Path(__file__).resolve().parents[2]
# The patterns are assembled so that this file does not match itself.
SCAFFOLDING = [
    re.compile("PLANT_" + r"HAVE_\w+"),
    re.compile(r"if\s*\(\s*" + "EXISTS\\b"),
    re.compile("not defined " + "yet"),
    re.compile("SEAT_EMU_" + r"HAVE_\w+"),
]
SOURCE = re.compile(r"(CMakeLists\.txt|\.cmake|\.[ch]|\.[ch]pp)$")


def tracked_sources():
    names = subprocess.run(["git", "ls-files", "-z"], cwd=TOP, capture_output=True, check=True).stdout
    for name in names.decode().split("\0"):
        p = TOP / name
        if name and SOURCE.search(name) and p.is_file():
            yield name, p.read_text(encoding="utf-8", errors="replace")


def test_no_build_out_scaffolding():
    hits = []
    for name, text in tracked_sources():
        for lineno, line in enumerate(text.splitlines(), 1):
            if any(p.search(line) for p in SCAFFOLDING):
                hits.append(f"{name}:{lineno}: {line.strip()[:160]}")
    assert not hits, "build-out scaffolding (build and test the component unconditionally):\n" + "\n".join(hits)


def test_the_patterns_catch_what_they_are_for():
    samples = ["#ifdef PLANT_" + "HAVE_FIRMWARE", "  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/x)",
               'message(STATUS "x not defined ' + 'yet; skipped")', "#ifdef SEAT_EMU_" + "HAVE_APP"]
    for s in samples:
        assert any(p.search(s) for p in SCAFFOLDING), s
    for s in ["if(TARGET_EXISTS)", "#ifdef STM32_REGS_FAKE", "file(EXISTS_LIST x)"]:
        assert not any(p.search(s) for p in SCAFFOLDING), s
