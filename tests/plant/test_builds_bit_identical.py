"""The plant gives the same doubles whatever its build's code generation.

The release build compiles the plant with AVX2 vectors (when the build host runs AVX2) and link-time
optimisation; the dev build keeps the x86-64 baseline (SSE2) without LTO (plant_sim/CMakeLists.txt; each
binary names its own in the meta file's ``codegen``). Neither contracts a multiply and an add into an FMA, so
every operation rounds as the source says and the records must agree bit for bit: compared here as raw
bytes of the ``.npy`` record, over the configurations that exercise each code path (every seat and
controller, the ETD3RK default, ETDRK4 and RK4, the paper and the calibrated profile, a hop-heavy class D
road, the exciter's angle addition past its 1000-instant re-anchoring).

``tools/test`` builds both trees before its pytest stage; with either missing the test is skipped with the
reason (run ``cmake --build --preset dev`` and ``--preset release``).
"""
import json
import subprocess
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[2]
DEV = TOP / "build" / "dev" / "bin" / "roller_plant"
RELEASE = TOP / "build" / "release" / "bin" / "roller_plant"

CASES = {
    "sas_qzss firmware": ["--seat", "sas_qzss", "--controller", "firmware", "--duration", "20"],
    "sas float road D": ["--seat", "sas", "--controller", "float", "--road", "D", "--duration", "20"],
    "ps calibrated": ["--seat", "ps", "--profile", "calibrated", "--duration", "20"],
    "sas_qzss firmware calibrated seed 7": ["--seat", "sas_qzss", "--controller", "firmware", "--profile",
                                            "calibrated", "--seed", "7", "--duration", "20"],
    "ps_qzss etdrk4": ["--seat", "ps_qzss", "--set", "sim.integrator=etdrk4", "--duration", "20"],
    "sas_qzss rk4": ["--seat", "sas_qzss", "--controller", "firmware", "--set", "sim.integrator=rk4",
                     "--duration", "5"],
}


def _record(binary, args, out):
    p = subprocess.run([str(binary), *args, "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{binary} {' '.join(args)}: {p.stderr}"
    meta = json.loads(Path(str(out) + ".meta.json").read_text())
    return out.read_bytes(), meta


@pytest.mark.skipif(not (DEV.exists() and RELEASE.exists()),
                    reason="needs build/dev and build/release (cmake --build --preset dev / release)")
@pytest.mark.parametrize("case", sorted(CASES))
def test_dev_and_release_records_are_identical(tmp_path, case):
    dev, dev_meta = _record(DEV, CASES[case], tmp_path / "dev.npy")
    rel, rel_meta = _record(RELEASE, CASES[case], tmp_path / "release.npy")
    # the dev tree is the portable baseline without LTO; the release tree has LTO (and AVX2 where it runs)
    assert dev_meta["codegen"] == "sse2", dev_meta["codegen"]
    assert rel_meta["codegen"].endswith("+lto"), rel_meta["codegen"]
    assert dev_meta["rows"] == rel_meta["rows"] and dev_meta["rows"] > 1000
    assert len(dev) == len(rel)
    if dev != rel:
        first = next(i for i, (a, b) in enumerate(zip(dev, rel)) if a != b)
        pytest.fail(f"{case}: the records differ from byte {first} of {len(dev)} "
                    f"(dev {dev_meta['codegen']}, release {rel_meta['codegen']})")
