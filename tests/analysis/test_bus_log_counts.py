"""seat_toolkit.logs.bus_log_channel_counts (the SIL's bus-log check) against independent counts.

LCM: an eventlog written here with lcm.EventLog holds known channels and counts (and a torn last event).
candump: the checked-in SIL excerpt, counted line by line with the identifiers mapped to names by cantools
reading the DBC files directly.
"""
from collections import Counter
from pathlib import Path

import cantools
import lcm

from seat_toolkit import logs

ROOT = Path(__file__).resolve().parents[2]
CANDUMP = ROOT / "tests" / "protocol" / "data" / "sil_vcan.candump.log"


def test_lcm_counts_by_channel_and_stop_at_a_torn_event(tmp_path):
    p = tmp_path / "bus.lcmlog"
    log = lcm.EventLog(str(p), "w", overwrite=True)
    want = {"SEAT_SENSOR": 7, "SEAT_DAMPER_CMD": 5, "SIL_HELLO_ECU": 1}
    t = 0
    for ch, n in want.items():
        for _ in range(n):
            t += 1000
            log.write_event(t, ch, b"\x00" * 12)
    log.close()
    assert logs.bus_log_channel_counts(p) == want
    with open(p, "ab") as f:              # a recorder killed mid-write leaves a partial event
        f.write(b"\xed\xa1\xda\x01\x00\x00")
    assert logs.bus_log_channel_counts(p) == want


def test_candump_counts_by_dbc_message_name():
    proto = ROOT / "firmware" / "protocol"
    db = cantools.database.load_file(str(proto / "seat_ecu.dbc"))
    db.add_dbc_file(str(proto / "sil_harness.dbc"))
    want = Counter()
    for line in CANDUMP.read_text().splitlines():
        if line.startswith("("):
            fid = int(line.split()[2].split("#")[0], 16)
            want[db.get_message_by_frame_id(fid).name] += 1
    got = logs.bus_log_channel_counts(CANDUMP)
    assert got == dict(want) and sum(got.values()) > 100


def test_missing_file_counts_nothing(tmp_path):
    assert logs.bus_log_channel_counts(tmp_path / "none.lcmlog") == {}


def test_the_framing_reads_every_event_liblcm_wrote_and_liblcm_reads(tmp_path):
    """iter_frames against liblcm on both sides: a log liblcm wrote (random channels, payload lengths 0..300,
    64-bit timestamps) gives liblcm's own reading event for event; so do the checked-in SIL logs."""
    import random

    from seat_toolkit.logs import lcm_eventlog

    rng = random.Random(5)
    p = tmp_path / "r.lcmlog"
    log = lcm.EventLog(str(p), "w", overwrite=True)
    for k in range(2000):
        ch = "CH_" + "".join(rng.choice("ABCXYZ_0123") for _ in range(rng.randint(1, 40)))
        log.write_event(1_700_000_000_000_000 + k * 997 + rng.randint(0, 999), ch,
                        bytes(rng.randrange(256) for _ in range(rng.randint(0, 300))))
    log.close()
    for path in (p, ROOT / "tests" / "analysis" / "data" / "sil_lcm_excerpt.lcmlog",
                 ROOT / "tests" / "protocol" / "data" / "sil_lcm.lcmlog"):
        ref = [(e.eventnum, e.timestamp, e.channel, bytes(e.data)) for e in lcm.EventLog(str(path), "r")]
        got = [tuple(e) for e in lcm_eventlog.iter_frames(path)]
        assert got == ref and len(got) > 10


def test_counting_does_not_touch_the_process_stderr(tmp_path, capfd):
    """Another thread's stderr output while a log is counted reaches stderr, and the count is whole (the old
    reader redirected file descriptor 2 around every event: the SIL's check then stopped at the first line
    another thread wrote, and that line was lost)."""
    import os
    import threading

    p = tmp_path / "bus.lcmlog"
    log = lcm.EventLog(str(p), "w", overwrite=True)
    for k in range(20000):
        log.write_event(k, "SEAT_SENSOR", b"\x00" * 16)
    log.close()
    stop = threading.Event()

    def chatter():
        while not stop.is_set():
            os.write(2, b"x")
    t = threading.Thread(target=chatter)
    t.start()
    try:
        counts = [logs.bus_log_channel_counts(p) for _ in range(5)]
    finally:
        stop.set()
        t.join()
    assert counts == [{"SEAT_SENSOR": 20000}] * 5
    assert "x" in capfd.readouterr().err
