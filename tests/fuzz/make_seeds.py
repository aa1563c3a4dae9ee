#!/usr/bin/env python3
"""Write the seed corpus of the libFuzzer targets (tests/fuzz/corpus/<target>/seed_*), deterministically.

Frames are built with cantools from the DBC and protected with crccheck's CRC-8 SAE J1850, i.e. independently
of the C code under test. Run: .venv/bin/python tests/fuzz/make_seeds.py
"""
from __future__ import annotations

from pathlib import Path

import cantools
from crccheck.crc import Crc8SaeJ1850

HERE = Path(__file__).resolve().parent
DB = cantools.database.load_file(str(HERE.parents[1] / "firmware/protocol/seat_ecu.dbc"))


def frame(name: str, counter: int, **raw) -> bytes:
    msg = DB.get_message_by_name(name)
    values = {s.name: 0 for s in msg.signals}
    values.update(raw)
    values["AliveCounter"] = counter
    data = bytearray(msg.encode(values, scaling=False, strict=False))
    data_id = msg.dbc.attributes["E2EDataId"].value
    data[0] = Crc8SaeJ1850.calc(bytes([data_id & 0xFF, data_id >> 8]) + bytes(data[1:8]))
    return bytes(data)


def protocol_record(sel: int, data: bytes, fix_crc: bool = False, length: int | None = None) -> bytes:
    flags = (0x40 if fix_crc else 0) | ((0x80 | length) if length is not None else 0)
    return bytes([sel, 0, flags]) + data


def write(target: str, name: str, blob: bytes) -> None:
    d = HERE / "corpus" / target
    d.mkdir(parents=True, exist_ok=True)
    (d / f"seed_{name}").write_bytes(blob)


def main() -> None:
    # --- protocol: valid frames of each message, counter sequences, wrong lengths, corrupted CRC -------
    recs = [protocol_record(0, frame("SEAT_SENSOR", i % 15, Deflection=(i * 997) % 400001 - 200000,
                                     SampleSeq=i)) for i in range(20)]
    write("protocol", "sensor_sequence", b"".join(recs))
    write("protocol", "all_messages", b"".join([
        protocol_record(0, frame("SEAT_SENSOR", 3, Deflection=-12345, SampleSeq=77)),
        protocol_record(1, frame("SEAT_DAMPER_CMD", 4, CSemi=12800, EcuMode=1, AnsweredSeq=77)),
        protocol_record(2, frame("SEAT_ECU_STATUS", 5, EcuMode=2, FaultBits=3, FwVersionMajor=0,
                                 FwVersionMinor=1, SpecHash=0x441C)),
        protocol_record(3, frame("SEAT_ECU_COUNTERS", 6, CrcErrors=1, LengthErrors=2, CounterErrors=3)),
    ]))
    bad = bytearray(frame("SEAT_SENSOR", 1, Deflection=5))
    bad[4] ^= 0x10
    write("protocol", "bad_crc_and_length", protocol_record(0, bytes(bad)) +
          protocol_record(0, frame("SEAT_SENSOR", 2), length=5) + protocol_record(0x80, bytes(8), fix_crc=True))

    # --- ecu: op scripts (see fuzz_ecu.c) -----------------------------------------------------------------
    def sample(defl_um: int) -> bytes:  # op 0x40|0x80: valid sensor frame (unscaled deflection) + 1 tick
        return bytes([0xC0]) + (defl_um & 0xFFFFFF).to_bytes(3, "big")

    startup = b"".join(sample(1000 + 37 * i) for i in range(60))
    write("ecu", "startup_to_normal", b"\x00" + startup)
    timeout = startup + bytes([5, 30]) + b"".join(sample(-2000) for _ in range(60))
    write("ecu", "timeout_and_recovery", b"\x00" + timeout)
    implausible = startup + sample(150000) + b"".join(sample(0) for _ in range(55))
    write("ecu", "implausible", b"\x00" + implausible)
    faults = startup + bytes([6, 4, 3]) + bytes([4]) + bytes([7, 5]) + sample(10) + bytes([8, 0x10, 0x00]) + \
        bytes([3, 0x01, 0x00, 8])  # raw frame: id 0x100, len 8, then its 8 data bytes + frame("SEAT_SENSOR", 0, Deflection=77, SampleSeq=9) + bytes([5, 120])
    write("ecu", "faults", b"\x00" + faults)
    cfg = bytes([1, 5, 7, 2, 0x01, 0x00, 0x00, 0x10, 0x19, 0x00, 10, 10, 50])  # flags=1, then N, K, limits …
    write("ecu", "small_config", cfg + b"".join(sample(300 * i) for i in range(40)) + bytes([5, 20]))


if __name__ == "__main__":
    main()
