"""The sweep's results table: results.parquet holds the rows' own values and types (the reference: the Python
rows written), read back from results.csv by pyarrow's CSV reader, and writing it does not import pandas."""
import math
import subprocess
import sys

import pyarrow as pa
import pyarrow.parquet as pq

from seat_toolkit.experiment import sweep

FLOATS = [0.1 + 0.2, 5e-324, -1.7976931348623157e308, math.nan, math.inf, -math.inf, 2.0 ** -1074 * 3, 1e22, -0.0]
ROWS = [{"id": f"r{i}", "status": "ok", "seed": 2 ** 53 + i, "a_w_mps2": x, "driver_mass": 60 + i,
         "label": 'mass=60, "odd"\nsecond line' if i == 1 else "plain", "controller": None,
         "set.seat.k_Npm": 1500 if i % 2 else 1500.5, "flag": bool(i % 2), "error": "" if i else "bad, run"}
        for i, x in enumerate(FLOATS)]


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    return a == b and type(a) is type(b)


def test_parquet_holds_the_rows_bit_for_bit(tmp_path):
    sweep.write_table(ROWS, tmp_path)
    t = pq.read_table(tmp_path / "results.parquet")
    assert t.column_names == sweep.columns_of(ROWS)
    types = dict(zip(t.column_names, t.schema.types))
    assert types["seed"] == pa.int64() and types["driver_mass"] == pa.int64()
    assert types["a_w_mps2"] == pa.float64() and types["set.seat.k_Npm"] == pa.float64()
    assert types["controller"] == pa.null() and types["label"] == pa.string() and types["flag"] == pa.string()
    got = t.to_pylist()
    for row, back in zip(ROWS, got):
        for c, v in row.items():
            want = (None if v is None or v == "" else float(v) if c == "set.seat.k_Npm"
                    else str(v) if isinstance(v, bool) else v)
            assert _same(back[c], want), (c, v, back[c])


def test_writing_the_table_does_not_import_pandas(tmp_path):
    code = ("import sys, pathlib; from seat_toolkit.experiment import sweep; "
            f"sweep.write_table([{{'id': 'a', 'a_w_mps2': 0.5, 'seed': 1}}], pathlib.Path({str(tmp_path)!r})); "
            "print('pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
