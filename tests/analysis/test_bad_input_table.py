"""Table-driven bad input for `seat-analysis` (run as a separate process, so C-level stderr and numpy/scipy
warnings count too): exit 2, exactly one line on stderr naming the file/line/option, nothing on stdout,
nothing created or changed in the working folder (the cwd is the test folder)."""
import os
import re
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from seat_toolkit.logs import PLANT_COLUMNS

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "analysis" / "data"
HEADER = ",".join(PLANT_COLUMNS)


def _plant_rows(n, fs=1000.0, seat=None):
    t = np.arange(n) / fs
    a = np.sin(2 * np.pi * 3.0 * t) if seat is None else seat
    z = np.zeros(n)
    return "".join(",".join(f"{v:.9g}" for v in row) + "\n"
                   for row in np.column_stack([t, a, a, z, z, z + 400, z + 1e5, z, z]))


def _plant(d, name="p.csv", n=3000, fs=1000.0, edit=None):
    text = HEADER + "\n" + _plant_rows(n, fs)
    if edit:
        text = edit(text)
    (d / name).write_text(text)
    return name


def _field(d, name="f.csv", n=3000, fs=512.0, edit=None):
    t = np.arange(n) / fs
    text = "time,accZ,note\n" + "".join(f"{a:.9g},{b:.9g},x\n" for a, b in zip(t, np.sin(2 * np.pi * 3 * t)))
    if edit:
        text = edit(text)
    (d / name).write_text(text)
    return name


def _mdf(d, name="f.mf4"):
    import asammdf

    t = np.arange(3000) / 1000.0
    with asammdf.MDF(version="4.10") as mdf:
        mdf.append([asammdf.Signal(np.sin(t), t, name="accZ")])
        mdf.save(d / name, overwrite=True)
    return name


def _bytes(d, name, data):
    (d / name).write_bytes(data)
    return name


def _lcm_zeroed(d, which):
    b = bytearray((DATA / "sil_lcm_excerpt.lcmlog").read_bytes())
    i = 0 if which == 0 else b.index(b"\xed\xa1\xda\x01", 10)
    b[i:i + 4] = bytes(4)
    return _bytes(d, "z.lcmlog", bytes(b))


def _line(i, new):
    def edit(text):
        lines = text.splitlines(keepends=True)
        lines[i] = new(lines[i])
        return "".join(lines)
    return edit


def _with_meta(d, name, meta):
    (d / (name + ".meta.json")).write_text(meta)
    return name


# (id, setup(d) -> argv, stderr regex)
CASES = [
    ("huge-sample", lambda d: ["summary", _plant(d, edit=_line(5, lambda l: l.replace(l.split(",")[1], "1e308", 1)))],
     r"p\.csv:6: column seat_acc_mps2 is 1e\+308 m/s\^2 \(allowed: \|a\| <= 100000 m/s\^2\)"),
    ("lcm-zeroed-first-sync", lambda d: ["summary", _lcm_zeroed(d, 0)], r"z\.lcmlog: binary data that is neither"),
    ("lcm-zeroed-sync", lambda d: ["summary", _lcm_zeroed(d, 1)], r"z\.lcmlog: corrupt LCM eventlog: no sync word 0xEDA1DA01 at byte \d+ \(after 1 whole events\)"),
    ("two-rows-check", lambda d: ["check", _plant(d, n=2), "--max-aw", "1"], r"p\.csv: record is 0\.002 s long \(2 samples at 1000 Hz\); at least 1 s"),
    ("meta-rate-mismatch", lambda d: ["summary", _with_meta(d, _plant(d, fs=500.0), '{"sample_rate_hz": 1000}')],
     r"p\.csv: sample rate 500 Hz from the time column, but the meta file says sample_rate_hz = 1000"),
    ("report-empty-out", lambda d: ["report", _plant(d, n=12000), "-o", ""], r"argument -o/--out: '' is not a folder"),
    ("report-index-is-fifo", lambda d: ["report", _plant(d, n=12000), "-o", _out_with_index(d, os.mkfifo)],
     r"r/index\.html: is a FIFO, device or socket, not a regular file: not replaced"),
    ("report-index-is-folder", lambda d: ["report", _plant(d, n=12000), "-o", _out_with_index(d, os.mkdir)],
     r"r/index\.html: is a folder, not a regular file: not replaced"),
    ("report-index-links-to-device", lambda d: ["report", _plant(d, n=12000), "-o",
                                                _out_with_index(d, lambda p: os.symlink(os.devnull, p))],
     r"r/index\.html: links to a FIFO, device or socket, not a regular file: not replaced"),
    ("report-index-links-to-fifo", lambda d: ["report", _plant(d, n=12000), "-o", _out_with_index(
        d, lambda p: (os.mkfifo(d / "f"), os.symlink("../f", p)))], r"r/index\.html: links to a FIFO"),
    ("report-index-links-to-folder", lambda d: ["report", _plant(d, n=12000), "-o", _out_with_index(
        d, lambda p: os.symlink("..", p))], r"r/index\.html: links to a folder"),
    ("report-out-is-file", lambda d: ["report", _plant(d, n=12000), "-o", _bytes(d, "f", b"x")],
     r"f: output exists and is not a directory"),
    ("field-no-acc-col", lambda d: ["summary", _field(d), "--time-col", "time"], r"needs both --time-col and --acc-col"),
    ("field-unknown-col", lambda d: ["summary", _field(d), "--time-col", "time", "--acc-col", "accX"],
     r"f\.csv:1: no column\(s\) accX in the header \(columns: time, accZ, note\)"),
    ("field-same-cols", lambda d: ["summary", _field(d), "--time-col", "accZ", "--acc-col", "accZ"],
     r"must name different columns"),
    ("field-too-slow", lambda d: ["summary", _field(d, fs=150.0), "--time-col", "time", "--acc-col", "accZ"],
     r"sample rate 150 Hz too low \(allowed >= 160 Hz"),
    ("field-nonuniform", lambda d: ["summary", _field(d, edit=_line(100, lambda l: "0.5" + l[l.index(","):])),
                                    "--time-col", "time", "--acc-col", "accZ"], r"f\.csv:102: time time=0\.1953125 does not increase \(previous 0\.5\)"),
    ("field-nan", lambda d: ["summary", _field(d, edit=_line(7, lambda l: l.split(",")[0] + ",nan,x\n")),
                             "--time-col", "time", "--acc-col", "accZ"], r"f\.csv:8: column accZ is nan"),
    ("field-text-value", lambda d: ["summary", _field(d, edit=_line(9, lambda l: l.split(",")[0] + ",abc,x\n")),
                                    "--time-col", "time", "--acc-col", "accZ"], r"f\.csv:10: column accZ: 'abc' is not a number"),
    ("field-text-col-as-acc", lambda d: ["summary", _field(d), "--time-col", "time", "--acc-col", "note"],
     r"f\.csv:2: column note: 'x' is not a number"),
    ("field-empty-col-name", lambda d: ["summary", _field(d), "--time-col", "", "--acc-col", "accZ"],
     r"argument --time-col: '' is not a column"),
    ("plant-cols-missing", lambda d: ["summary", _field(d)], r"f\.csv:1: missing column\(s\) t_s.*--time-col/--acc-col"),
    ("mdf-unknown-channel", lambda d: ["summary", _mdf(d), "--acc-col", "accX"], r"f\.mf4: no channel 'accX'"),
    ("mdf-no-default-channel", lambda d: ["summary", _mdf(d)], r"f\.mf4: no channel seat_acc_mps2; name .* --acc-col"),
    ("mdf-time-col-field-csv", lambda d: ["summary", _mdf(d), _field(d), "--time-col", "t", "--acc-col", "accZ"],
     r"f\.csv:1: no column\(s\) t in the header"),
    ("mdf-corrupt", lambda d: ["summary", _bytes(d, "c.mf4", b"MDF     4.10    " + bytes(64))],
     r"c\.mf4: cannot read as ASAM MDF"),
    ("lcm-with-acc-col", lambda d: ["summary", str(DATA / "sil_lcm_excerpt.lcmlog"), "--acc-col", "x"],
     r"apply to CSV and MDF logs"),
    ("candump-summary", lambda d: ["summary", str(REPO / "tests" / "protocol" / "data" / "sil_vcan.candump.log")],
     r"candump log carries no seat acceleration"),
    ("no-such-file", lambda d: ["summary", "nope.csv"], r"nope\.csv: no such file"),
    ("directory", lambda d: ["summary", "."], r"\.: is a directory"),
    ("empty-file", lambda d: ["summary", _bytes(d, "e.csv", b"")], r"e\.csv: empty file"),
    ("binary-junk", lambda d: ["summary", _bytes(d, "j.bin", b"\x00\x01\x02junk")], r"j\.bin: binary data"),
    ("bad-resolution", lambda d: ["summary", _plant(d), "--resolution", "nan"], r"--resolution: 'nan' must be"),
]



def _out_with_index(d, make):
    """A report folder ``r`` whose ``index.html`` is made by ``make(path)`` (a FIFO, folder, link...)."""
    (d / "r").mkdir()
    make(d / "r" / "index.html")
    return "r"


@pytest.mark.parametrize("setup,pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input(tmp_path, setup, pattern, snapshot):
    argv = setup(tmp_path)
    before = snapshot(tmp_path)
    env = dict(os.environ, PYTHONWARNINGS="default")      # numpy/scipy warnings would show
    r = subprocess.run([sys.executable, "-m", "seat_toolkit", *argv], cwd=tmp_path, capture_output=True,
                       text=True, env=env, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert len(lines) == 1 and lines[0].startswith("seat-analysis: error: "), r.stderr
    assert re.search(pattern, lines[0]), lines[0]
    assert r.stdout == ""
    assert snapshot(tmp_path) == before


def test_candump_classic_frame_longer_than_8_bytes(tmp_path):
    from seat_toolkit import logs

    p = tmp_path / "x.log"
    p.write_text("(1.000000) vcan0 100#0102030405060708\n(1.001000) vcan0 100#010203040506070809\n")
    with pytest.raises(logs.LogError, match=r"x\.log:2: frame 0x100: 9 data bytes in a classic CAN frame"):
        logs.read_candump(p)


def test_one_sign_convention(tmp_path, capsys):
    """compare and report print the same signed number: 100 (base - x) / base, negative for a worse log."""
    from seat_toolkit import cli

    t = np.arange(12000) / 1000.0
    a = np.sin(2 * np.pi * 3.0 * t)
    for name, k in (("base.csv", 1.0), ("worse.csv", 2.0)):
        (tmp_path / name).write_text(HEADER + "\n" + _plant_rows(t.size, seat=k * a))
    assert cli.main(["compare", str(tmp_path / "worse.csv"), "--baseline", str(tmp_path / "base.csv")]) == 0
    out = capsys.readouterr().out
    assert "positive = lower than the baseline" in out and re.search(r"worse .* -100\.0 ", out)
    assert cli.main(["report", str(tmp_path / "base.csv"), str(tmp_path / "worse.csv"), "-o", str(tmp_path / "r")]) == 0
    text = (tmp_path / "r" / "index.html").read_text()
    assert "(red. -100.0 %)" in text and "positive = lower than the baseline" in text and "negative = reduction" not in text


def _run(tmp_path, *argv):
    return subprocess.run([sys.executable, "-m", "seat_toolkit", *argv], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize("cmd", ["summary", "check", "report"])
@pytest.mark.parametrize("edit", [
    pytest.param(lambda t: t.replace(",", ", "), id="blanks-after-commas"),
    pytest.param(lambda t: t.replace("\n", ",,\n"), id="two-unnamed-trailing-columns"),
    pytest.param(lambda t: t.replace("time,accZ,note", '"time", "accZ", "note"', 1), id="quoted-names-after-blanks"),
])
def test_field_csv_export_quirks_accepted(tmp_path, cmd, edit):
    """Logger/spreadsheet exports: "time, accZ" (blanks after the commas) and a trailing comma on every line
    read like the plain file (before: an ArrowKeyError traceback; "duplicate column(s)  in the header")."""
    name = _field(tmp_path, n=12000, fs=1000.0, edit=edit)
    extra = {"summary": ["--json"], "check": ["--max-aw", "100"], "report": ["-o", "r"]}[cmd]
    r = _run(tmp_path, cmd, name, "--time-col", "time", "--acc-col", "accZ", *extra)
    assert r.returncode == 0 and r.stderr == "", r.stderr
    plain = _run(tmp_path, "summary", _field(tmp_path, "plain.csv", n=12000, fs=1000.0), "--time-col", "time",
                 "--acc-col", "accZ", "--json")
    if cmd == "summary":
        import json

        got, want = json.loads(r.stdout)[0], json.loads(plain.stdout)[0]
        assert got["a_w_mps2"] == want["a_w_mps2"] and got["n_samples"] == want["n_samples"] == 12000


def test_epoch_time_stamps_at_1khz_not_resampled(tmp_path):
    """t = 1.7e9 + k * 0.001 s (epoch stamps, 3 decimals): the rate is 1 kHz within float64 rounding, so the
    log is not resampled x 2 (before: "resampled 1000 Hz x 2 = 2000 Hz")."""
    import json

    k = np.arange(3000)
    a = np.sin(2 * np.pi * 3.0 * k / 1000.0)
    (tmp_path / "e.csv").write_text("time,accZ\n" + "".join(f"{1.7e9 + i * 0.001:.3f},{v:.9g}\n"
                                                            for i, v in zip(k, a)))
    r = _run(tmp_path, "summary", "e.csv", "--time-col", "time", "--acc-col", "accZ", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)[0]
    assert abs(s["fs_hz"] - 1000.0) < 1e-3 and s["n_samples"] == 3000
    assert not any("resampled" in n for n in s["notes"]), s["notes"]


@pytest.mark.parametrize("cmd", [["summary"], ["summary", "--json"], ["compare", "--baseline", "p.csv"],
                                 ["check", "--max-aw", "100"]])
def test_stdout_write_error_is_exit_1(tmp_path, cmd):
    """``> /dev/full``: one line naming stdout, exit 1 (a write error is not bad input; before: "error: : No
    space left on device", exit 2)."""
    _plant(tmp_path)
    argv = [cmd[0], "p.csv", *cmd[1:]]
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "seat_toolkit", *argv], cwd=tmp_path, stdout=full,
                           stderr=subprocess.PIPE, text=True, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 1, r.stderr
    assert lines == ["seat-analysis: error: stdout: cannot write the output: No space left on device"], r.stderr


def test_report_index_symlink_followed(tmp_path):
    """``DIR/index.html`` a link to a regular file: the target is replaced (temp beside it, renamed onto it)
    and the link stays (before: the link was replaced by a file)."""
    _plant(tmp_path, n=12000)
    (tmp_path / "r").mkdir()
    (tmp_path / "keep").mkdir()
    (tmp_path / "keep" / "report.html").write_text("old")
    os.symlink("../keep/report.html", tmp_path / "r" / "index.html")
    r = _run(tmp_path, "report", "p.csv", "-o", "r")
    assert r.returncode == 0, r.stderr
    assert os.readlink(tmp_path / "r" / "index.html") == "../keep/report.html"
    assert (tmp_path / "keep" / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert sorted(os.listdir(tmp_path / "keep")) == ["report.html"] and os.listdir(tmp_path / "r") == ["index.html"]


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=lambda s: s.name)
def test_report_interrupted(tmp_path, sig, snapshot):
    """A signal while ``report`` reads its log (a FIFO the test holds open with no more data, so the process
    waits in the read, whatever the machine's speed): one line, exit 128 + signal, nothing created (before,
    Ctrl-C: a 48-line traceback).  A signal that lands between the open and the read() call is handled only
    at the next one: the signal is sent again until the process ends."""
    os.mkfifo(tmp_path / "log.csv")
    before = snapshot(tmp_path)
    proc = subprocess.Popen([sys.executable, "-m", "seat_toolkit", "report", "log.csv", "-o", "r"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        with open(tmp_path / "log.csv", "w") as fifo:     # returns once the process has opened the log
            fifo.write(HEADER + "\n")
            fifo.flush()
            for _ in range(240):
                proc.send_signal(sig)
                try:
                    out, err = proc.communicate(timeout=0.5)
                    break
                except subprocess.TimeoutExpired:
                    continue
    finally:
        proc.kill()
    assert proc.returncode == 128 + sig, err
    assert err.splitlines() == [f"seat-analysis: interrupted by {sig.name}; nothing written"], err
    assert out == "" and snapshot(tmp_path) == before


def test_report_write_error_is_exit_1(tmp_path):
    """A folder that cannot be made (under /proc): one line naming it, exit 1 (before: exit 2, as bad input)."""
    _plant(tmp_path, n=12000)
    r = _run(tmp_path, "report", "p.csv", "-o", "/proc/seat-analysis-report")
    assert r.returncode == 1 and r.stdout == "", r.stderr
    assert r.stderr.splitlines() == ["seat-analysis: error: /proc/seat-analysis-report: cannot write the report: "
                                     "No such file or directory"], r.stderr


def test_report_failed_write_leaves_no_folder(tmp_path, monkeypatch, snapshot):
    """The write fails after ``-o a/b`` was created (disk full at the temp file): the folders made by this
    run are removed again, no temp is left, exit 1 (before: the empty folders a/b stayed)."""
    from seat_toolkit import cli, files

    _plant(tmp_path, n=12000)

    def full(*a, **kw):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(files.tempfile, "mkstemp", full)
    monkeypatch.chdir(tmp_path)
    before = snapshot(tmp_path)
    assert cli.main(["report", "p.csv", "-o", "a/b"]) == 1
    assert snapshot(tmp_path) == before


def test_csv_log_through_a_pipe(tmp_path):
    """A CSV log on a pipe (``/dev/stdin``) is read (spooled to an anonymous temp file: nothing left behind);
    an LCM eventlog on a pipe is refused by name, exit 2 (before: "error: : File or stream is not seekable.")."""
    name = _plant(tmp_path)
    text = (tmp_path / name).read_bytes()
    r = subprocess.run([sys.executable, "-m", "seat_toolkit", "summary", "/dev/stdin", "--json"], input=text,
                       cwd=tmp_path, capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr
    import json

    assert json.loads(r.stdout)[0]["n_samples"] == 3000
    bad = subprocess.run([sys.executable, "-m", "seat_toolkit", "summary", "/dev/stdin"], cwd=tmp_path,
                         input=(DATA / "sil_lcm_excerpt.lcmlog").read_bytes(), capture_output=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stderr.decode().splitlines() == ["seat-analysis: error: /dev/stdin: is a pipe, FIFO or device: an LCM "
                                                "eventlog must be a regular file (CSV logs can be piped)"]
