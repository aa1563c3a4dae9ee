"""tools/sweep bad input (table-driven): exit 2, exactly one line on stderr naming file:line/field or the option,
nothing on stdout, nothing created or changed under the test folder; and a sweep in which every run fails
exits 1 (a stand-in plant that always fails, so this does not need a build)."""
from __future__ import annotations

import math
import os
import re
import subprocess
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[2]
SWEEP = TOP / "tools" / "sweep"
GOOD = '[fixed]\nduration = 2\n[vary]\nseat = ["ps", "sas"]\n'


def _spec(d: Path, text, name="s.toml") -> Path:
    p = d / name
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    return p


def _file(d: Path, name="afile") -> Path:
    (d / name).write_text("user's file\n")
    return d / name


def _fifo(d: Path, name="fifo") -> Path:
    os.mkfifo(d / name)
    return d / name


def _out_with(d: Path, name: str, kind: str) -> Path:
    """An output folder ``d/out`` in which ``name`` is a folder, a FIFO or a link to a user's file."""
    out = d / "out"
    out.mkdir()
    if kind == "dir":
        (out / name).mkdir()
    elif kind == "fifo":
        os.mkfifo(out / name)
    else:
        (out / name).symlink_to(_file(d))
    return out


def _with(body: str) -> str:
    return '[fixed]\nduration = 2\nseat = "ps"\n' + body


# (id, setup(d) -> argv after the tool, stderr regex)
CASES = [
    ("step-nan", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3, step = nan }\n"))],
     r"s\.toml:5: \[vary\] speed: range 'step' must be a finite number, got nan"),
    ("start-inf", lambda d: [_spec(d, _with("[vary]\nspeed = { start = inf, stop = 3, step = 1 }\n"))],
     r"s\.toml:5: \[vary\] speed: range 'start' must be a finite number, got inf"),
    ("num-string", lambda d: [_spec(d, _with('[vary]\nspeed = { start = 1, stop = 3, num = "abc" }\n'))],
     r"s\.toml:5: \[vary\] speed: num must be an integer 1\.\.100000, got 'abc'"),
    ("num-fraction", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3, num = 2.5 }\n"))],
     r"s\.toml:5: \[vary\] speed: num must be an integer 1\.\.100000, got 2\.5"),
    ("num-zero", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3, num = 0 }\n"))],
     r"num must be an integer"),
    ("step-tiny", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3, step = 1e-9 }\n"))],
     r"\[vary\] speed: the range has \d+ values \(allowed <= 100000\)"),
    ("step-negative", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3, step = -1 }\n"))],
     r"need step > 0 and stop >= start"),
    ("range-keys", lambda d: [_spec(d, _with("[vary]\nspeed = { start = 1, stop = 3 }\n"))],
     r"a range is \{start, stop, step\} or \{start, stop, num\}"),
    ("speed-out-of-range", lambda d: [_spec(d, _with("[vary]\nspeed = [20, 25]\n"))],
     r"s\.toml:5: \[vary\] speed: 'speed' = 20 out of range \(0\.1 <= speed <= 10 m/s\)"),
    ("mass-out-of-range", lambda d: [_spec(d, _with("[vary]\ndriver_mass = { start = 20, stop = 60, step = 20 }\n"))],
     r"'driver_mass' = 20\.0 out of range \(30 <= driver_mass <= 200 kg\)"),
    ("set-nan", lambda d: [_spec(d, _with('[fixed.set]\n"seat.mass_kg" = nan\n'))],
     r"s\.toml:5: \[fixed\.set\] seat\.mass_kg: --set value of 'seat\.mass_kg' must be finite, got nan"),
    ("set-bad-key", lambda d: [_spec(d, _with('[fixed.set]\n"seat mass" = 1\n'))], r"bad --set key 'seat mass'"),
    ("set-string-comma", lambda d: [_spec(d, _with('[fixed.set]\n"road.class" = "A,B"\n'))],
     r"--set value of 'road\.class' 'A,B'"),
    ("fixed-not-table", lambda d: [_spec(d, 'fixed = 3\n')], r"s\.toml:1: 'fixed' must be a table"),
    ("set-not-table", lambda d: [_spec(d, '[fixed]\nseat = "ps"\nset = 3\n')], r"'fixed\.set' must be a table"),
    ("unknown-table", lambda d: [_spec(d, GOOD + "[extra]\na = 1\n")], r"unknown table\(s\) \['extra'\]"),
    ("unknown-param", lambda d: [_spec(d, _with("[vary]\nspeeed = [1, 2]\n"))], r"unknown parameter 'speeed'"),
    ("no-seat", lambda d: [_spec(d, "[fixed]\nduration = 2\n")], r"no 'seat' given"),
    ("toml-syntax", lambda d: [_spec(d, "[fixed\nduration = 2\n")], r"s\.toml: .*line 1"),
    ("binary-spec", lambda d: [_spec(d, b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")], r"s\.toml: not a UTF-8 text file"),
    ("nul-in-spec", lambda d: [_spec(d, b'[fixed]\nseat = "ps"\x00\n')], r"s\.toml:2: NUL byte"),
    ("spec-is-folder", lambda d: [d], r": is a folder, expected a TOML sweep spec"),
    ("spec-missing", lambda d: [d / "nope.toml"], r"nope\.toml: cannot read \(No such file or directory\)"),
    ("out-is-file", lambda d: [_spec(d, GOOD), "-o", _file(d)], r"^tools/sweep: -o .*afile: is not a folder$"),
    ("out-below-file", lambda d: [_spec(d, GOOD), "-o", _file(d) / "sub"], r"-o .*afile/sub: .*afile is not a folder"),
    ("out-empty", lambda d: [_spec(d, GOOD), "-o", ""], r"-o '': not a folder name"),
    ("out-device", lambda d: [_spec(d, GOOD), "-o", "/dev/null"], r"-o /dev/null: is not a folder"),
    ("workers-zero", lambda d: [_spec(d, GOOD), "--workers", "0"], r"--workers must be >= 1"),
    ("workers-text", lambda d: [_spec(d, GOOD), "--workers", "two"], r"argument --workers: invalid int value"),
    ("missing-out", lambda d: [_spec(d, GOOD)], r"the following arguments are required: -o/--out"),
    # the plant's limits, from its parameter table (plant_sim/src/params.h): refused in the spec, not in every run
    ("seed-over-plant-max", lambda d: [_spec(d, _with("seed = 9000000000000001\n"))],
     r"s\.toml:4: \[fixed\] seed: 'seed' = 9000000000000001 out of range \(integer 0 <= seed <= 9e\+15"),
    ("seed-2e63", lambda d: [_spec(d, _with("[vary]\nseed = [1, 9223372036854775807]\n"))],
     r"s\.toml:5: \[vary\] seed: 'seed' = 9223372036854775807 out of range"),
    ("vary-set-out-of-range", lambda d: [_spec(d, _with('[vary.set]\n"seat.k_s_Npm" = [5000, 1]\n'))],
     r"s\.toml:5: \[vary\.set\] seat\.k_s_Npm: --set value of 'seat\.k_s_Npm' = 1 out of range "
     r"\(the plant's \[100, 1e\+06\]\)"),
    ("vary-set-range-table",
     lambda d: [_spec(d, _with('[vary.set]\n"actuator.tau_s" = { start = 0, stop = 2, num = 3 }\n'))],
     r"\[vary\.set\] actuator\.tau_s: --set value of 'actuator\.tau_s' = 2\.0 out of range \(the plant's \[0, 1\]\)"),
    ("set-int-fraction", lambda d: [_spec(d, _with('[fixed.set]\n"sim.seed" = 1.5\n'))],
     r"--set value of 'sim\.seed' must be an integer in \[0, 9e\+15\], got 1\.5"),
    ("set-number-as-text", lambda d: [_spec(d, _with('[fixed.set]\n"seat.c_s_Nspm" = "fast"\n'))],
     r"--set value of 'seat\.c_s_Nspm' must be a number in \[0, 100000\], got 'fast'"),
    ("set-bool-as-int", lambda d: [_spec(d, _with('[fixed.set]\n"seat.weight_adjust" = 1\n'))],
     r"--set value of 'seat\.weight_adjust' must be true or false, got 1"),
    # a run's config is read by every run: a regular file only
    ("config-dev-stdin", lambda d: [_spec(d, _with('config = "/dev/stdin"\n'))],
     r"s\.toml:4: \[fixed\] config: 'config' = '/dev/stdin' out of range \(a regular TOML file"),
    ("config-fifo", lambda d: [_spec(d, _with(f'config = "{_fifo(d)}"\n'))],
     r"\[fixed\] config: .*a regular TOML file"),
    ("config-folder", lambda d: [_spec(d, _with(f'config = "{d}"\n'))],
     r"\[fixed\] config: .*not a device, FIFO or folder"),
    # -o: name lengths, and output names that are not regular files (refused: never replaced or followed)
    ("out-component-256", lambda d: [_spec(d, GOOD), "-o", d / ("a" * 256)],
     r"^tools/sweep: -o a{24}\.\.\.: a name component of 256 bytes \(allowed <= 255\)$"),
    ("out-path-4096", lambda d: [_spec(d, GOOD), "-o", d / "/".join(["b" * 200] * 21)],
     r"-o: the path has \d+ bytes \(allowed <= 4095\)$"),
    ("out-journal-folder", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "runs.jsonl", "dir")],
     r"-o .*out: runs\.jsonl is a folder, not a regular file: not replaced$"),
    ("out-journal-fifo", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "runs.jsonl", "fifo")],
     r"-o .*out: runs\.jsonl is a FIFO, device or socket, not a regular file: not replaced$"),
    ("out-journal-symlink", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "runs.jsonl", "link")],
     r"-o .*out: runs\.jsonl is a symbolic link, not a regular file: not replaced$"),
    ("out-csv-folder", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "results.csv", "dir")],
     r"-o .*out: results\.csv is a folder, not a regular file: not replaced$"),
    ("out-parquet-symlink", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "results.parquet", "link")],
     r"-o .*out: results\.parquet is a symbolic link, not a regular file: not replaced$"),
    ("out-lock-fifo", lambda d: [_spec(d, GOOD), "-o", _out_with(d, "sweep.lock", "fifo")],
     r"-o .*out: sweep\.lock is a FIFO, device or socket, not a regular file: not replaced$"),
]



@pytest.mark.parametrize("setup,pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(tmp_path, setup, pattern, snapshot):
    argv = [str(a) for a in setup(tmp_path)]
    if "-o" not in argv and not any(c[0] == "missing-out" and c[1] is setup for c in CASES):
        argv += ["-o", str(tmp_path / "out")]
    before = snapshot(tmp_path)
    p = subprocess.run([str(SWEEP), *argv, "--no-progress"], capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert re.search(pattern, lines[0]), lines[0]
    assert p.stdout == ""
    assert snapshot(tmp_path) == before


def test_every_run_failed_exits_1(tmp_path):
    plant = tmp_path / "failing_plant"
    plant.write_text("#!/bin/sh\necho 'roller_plant: error: --set nosuch.key: unknown key' >&2\nexit 2\n")
    os.chmod(plant, 0o755)
    spec = _spec(tmp_path, '[fixed]\nduration = 2\n[fixed.set]\n"nosuch.key" = 1\n[vary]\nseat = ["ps", "sas"]\n')
    p = subprocess.run([str(SWEEP), str(spec), "-o", str(tmp_path / "out"), "--workers", "1", "--plant", str(plant),
                        "--no-progress"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 1, (p.returncode, p.stdout, p.stderr)
    assert p.stdout.splitlines() == [f"tools/sweep: 0/2 runs ok -> {tmp_path / 'out' / 'results.csv'}"]
    assert "every run failed" in p.stderr and "unknown key" in p.stderr
    for seat in ("ps", "sas"):                              # each failure once, on stderr
        assert p.stderr.count(f"seat={seat} ") == 1, p.stderr
    assert (tmp_path / "out" / "results.csv").is_file()     # the failures are still recorded


# tools/optimize and plant_sim/calibrate share the sweep's command-line checks (cli_options.parse_checked):
# the same output-folder edges give the same one line and exit 2, nothing created (optimize used to end in a
# FileExistsError traceback for an -o that is a file)
SPEC_TOOLS = {
    "optimize": (TOP / "tools" / "optimize", TOP / "analysis" / "src" / "seat_toolkit" / "experiment"
                 / "specs" / "optimize_example.toml"),
    "calibrate": (TOP / "plant_sim" / "calibrate", TOP / "plant_sim" / "calibration" / "calibrate.toml"),
}
OUT_CASES = [
    ("out-is-file", lambda d: _file(d), r"-o .*afile: is not a folder$"),
    ("out-below-file", lambda d: _file(d) / "sub", r"-o .*afile/sub: .*afile is not a folder$"),
    ("out-empty", lambda d: "", r"-o '': not a folder name$"),
    ("out-device", lambda d: "/dev/null", r"-o /dev/null: is not a folder$"),
]


@pytest.mark.parametrize("tool", sorted(SPEC_TOOLS))
@pytest.mark.parametrize("out,pattern", [c[1:] for c in OUT_CASES], ids=[c[0] for c in OUT_CASES])
def test_spec_tools_bad_out(tmp_path, tool, out, pattern, snapshot):
    exe, spec = SPEC_TOOLS[tool]
    o = out(tmp_path)
    before = snapshot(tmp_path)
    p = subprocess.run([str(exe), str(spec), "-o", str(o), "--no-progress"], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert re.search(pattern, lines[0]) and lines[0].startswith(f"{exe.relative_to(TOP)}: "), lines[0]
    assert p.stdout == ""
    assert snapshot(tmp_path) == before


#: an output file of each spec tool in its -o folder
SPEC_TOOL_OUTPUT = {"optimize": "best.fcl", "calibrate": "calibration.md"}


@pytest.mark.parametrize("tool", sorted(SPEC_TOOLS))
@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder"])
def test_spec_tools_output_file_in_the_way(tmp_path, tool, kind, snapshot):
    """An output file that is a link, FIFO or folder: one line naming it, exit 2 before any run, nothing
    replaced (before: a link was replaced by the file after the whole search, a folder ended in a traceback)."""
    exe, spec = SPEC_TOOLS[tool]
    out = tmp_path / "out"
    out.mkdir()
    name = SPEC_TOOL_OUTPUT[tool]
    {"symlink": lambda: os.symlink(_file(tmp_path), out / name), "fifo": lambda: os.mkfifo(out / name),
     "folder": lambda: (out / name).mkdir()}[kind]()
    before = snapshot(tmp_path)
    p = subprocess.run([str(exe), str(spec), "-o", str(out), "--no-progress"], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and p.stdout == "", (p.returncode, p.stdout, p.stderr)
    assert lines[0].startswith(f"{exe.relative_to(TOP)}: -o {out}: {name} is ") and lines[0].endswith(
        "not a regular file: not replaced"), lines[0]
    assert snapshot(tmp_path) == before


# ./tools/experiment (the main job) checks its options before it builds, runs or writes anything
EXPERIMENT_CASES = [
    ("unknown-option", lambda d: ["--bogus"], r"unrecognized arguments: --bogus"),
    ("out-is-file", lambda d: ["-o", _file(d)], r"-o .*afile: is not a folder$"),
    ("out-below-file", lambda d: ["-o", _file(d) / "sub"], r"afile is not a folder$"),
    ("duration-negative", lambda d: ["--duration", "-1"], r"--duration must be in 1\.\.36000 s, got -1$"),
    ("duration-nan", lambda d: ["--duration", "nan"], r"--duration must be in 1\.\.36000 s, got nan$"),
    ("seed-negative", lambda d: ["--seed", "-3"], r"--seed must be an integer in 0\.\.9000000000000000 .*, got -3$"),
    ("workers-zero", lambda d: ["--workers", "0"], r"--workers must be >= 1$"),
    ("bus-unknown", lambda d: ["--bus", "can"], r"argument --bus: invalid choice: 'can'"),
    ("floor-missing", lambda d: ["--floor", d / "nope.csv"], r"nope\.csv: no such file$"),
    ("floor-no-column", lambda d: ["--floor", _floor(d, "t,a", 1000, 20)], r"no floor column; name it with --floor-col"),
    ("floor-too-slow", lambda d: ["--floor", _floor(d, "t,acc", 100, 20), "--floor-col", "acc", "--time-col", "t"], r"160 Hz"),
    ("floor-too-short", lambda d: ["--floor", _floor(d, "t,acc", 1000, 2), "--floor-col", "acc", "--time-col", "t"], r"10 s"),
    ("floor-col-unknown", lambda d: ["--floor", _floor(d, "t,acc", 1000, 20), "--floor-col", "zz"], r"zz"),
    ("time-col-without-floor", lambda d: ["--time-col", "t"], r"--time-col/--floor-col go with --floor$"),
    ("floor-with-no-bench", lambda d: ["--floor", _floor(d, "t,acc", 1000, 20), "--no-bench"],
     r"--floor needs the bench"),
]


def _floor(d: Path, header: str, fs_hz: float, duration_s: float) -> Path:
    """A floor log ``floor.csv`` in ``d``: a 2 Hz sine of 1 m/s^2 at ``fs_hz`` for ``duration_s``."""
    n = int(fs_hz * duration_s)
    rows = [f"{k / fs_hz!r},{math.sin(2 * math.pi * 2.0 * k / fs_hz)!r}" for k in range(n)]
    (d / "floor.csv").write_text(header + "\n" + "\n".join(rows) + "\n")
    return d / "floor.csv"


@pytest.mark.parametrize("setup,pattern", [c[1:] for c in EXPERIMENT_CASES], ids=[c[0] for c in EXPERIMENT_CASES])
def test_experiment_bad_options(tmp_path, setup, pattern, snapshot):
    argv = [str(a) for a in setup(tmp_path)]
    if "-o" not in argv:
        argv += ["-o", str(tmp_path / "out")]
    before = snapshot(tmp_path)
    p = subprocess.run([str(TOP / "tools" / "experiment"), *argv], capture_output=True, text=True, timeout=120,
                       cwd=tmp_path)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, (p.returncode, p.stdout[-500:], p.stderr[-500:])
    assert len(lines) == 1 and lines[0].startswith("tools/experiment: ") and re.search(pattern, lines[0]), p.stderr
    assert snapshot(tmp_path) == before


def test_spec_from_a_pipe(tmp_path):
    """A spec is read without seeking: through a pipe it is checked like a file, named by its path."""
    p = subprocess.run([str(SWEEP), "/dev/stdin", "-o", str(tmp_path / "out"), "--no-progress"],
                       input=_with("seed = 9007199254740993\n"), capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert p.stderr.splitlines() == [p.stderr.strip()] and re.search(r"^tools/sweep: /dev/stdin:4: \[fixed\] seed: "
                                                                    r".*out of range", p.stderr), p.stderr
    assert not (tmp_path / "out").exists()
