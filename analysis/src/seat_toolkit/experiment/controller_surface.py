"""``tools/controller_surface``: the fuzzy controller's C_semi surface and its accuracy vs the double reference.

Usage
-----
    tools/controller_surface [--grid N] [--random N] [--seed S] [-o DIR] [--eval PATH]

Uses ``seat_fuzzy_eval`` (default ``<build>/bin/seat_fuzzy_eval`` of :func:`paths.build_dir`, built with the
release preset if missing) to evaluate the firmware and the double-precision exact reference over an N x N
grid of the universe (default 401) and N seeded random points drawn from the universe of the checked-in FCL
(its ``RANGE`` of ``e`` and ``ec``, read by :mod:`seat_toolkit.fcl`), and writes
into DIR (default ``out/controller``):

* ``surface.csv``   e_m, ec_mps, c_semi_Nspm (firmware), c_semi_ref_Nspm, abs_err_Nspm
* ``surface.png``   3-D surface, contour map, and the firmware - reference error map
* ``accuracy.json`` / ``accuracy.md``  max / mean / RMS |firmware - reference| in N*s/m

Every file is written to a temporary name and renamed, so a failed run never leaves a partial output.
"""
from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from seat_toolkit import fcl as fcl_lib
from seat_toolkit import files
from seat_toolkit.experiment import cli_options, paths

if TYPE_CHECKING:
    import numpy as np  # annotations only; imported where used

TOP = paths.ROOT
#: the files written into the output folder (each through a temporary name and a rename)
OUTPUTS = ("surface.csv", "surface.png", "accuracy.json", "accuracy.md")


def universe(fcl_path: Path | None = None) -> dict:
    """``{"e": (lo, hi) m, "ec": (lo, hi) m/s}``: the inputs' RANGE in the FCL (default the checked-in spec)."""
    f = fcl_lib.parse(Path(fcl_path or paths.default_fcl()).read_text(encoding="utf-8"))
    return {v: f.fuzzify[v].range for v in fcl_lib.INPUTS}


def find_eval(explicit: Path | None) -> Path:
    """Path of seat_fuzzy_eval; builds it in the release preset (or $SEAT_BUILD_DIR) when missing."""
    if explicit:
        return explicit
    bdir = paths.build_dir()
    exe = bdir / "bin" / "seat_fuzzy_eval"
    if not exe.exists():
        if not (bdir / "CMakeCache.txt").exists():
            subprocess.run(["cmake", "--preset", "release", "-B", str(bdir)], cwd=TOP, check=True,
                           stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", str(bdir), "-j", "2", "--target", "seat_fuzzy_eval"], cwd=TOP,
                       check=True, stdout=subprocess.DEVNULL)
    return exe


def run_grid(exe: Path, n: int, reference: bool) -> np.ndarray:
    """The tool's --grid N CSV as an (N*N, 3) array [e_m, ec_mps, c_semi_Nspm]."""
    import numpy as np

    args = [str(exe), "--grid", str(n)] + (["--reference"] if reference else [])
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return np.loadtxt(io.StringIO(out), delimiter=",", skiprows=1)


def run_points(exe: Path, pts: np.ndarray, reference: bool) -> np.ndarray:
    """C_semi (N*s/m) for rows [e_m, ec_mps] via the tool's stdin interface."""
    import numpy as np

    text = "\n".join(f"{e:.9g} {ec:.9g}" for e, ec in pts) + "\n"
    args = [str(exe)] + (["--reference"] if reference else [])
    out = subprocess.run(args, input=text, check=True, capture_output=True, text=True).stdout
    return np.array(out.split(), dtype=float)


def stats(err: np.ndarray) -> dict:
    """max / mean / RMS of |err| (N*s/m)."""
    import numpy as np

    a = np.abs(err)
    return {"n": int(a.size), "max_abs_Nspm": float(a.max()), "mean_abs_Nspm": float(a.mean()),
            "rms_Nspm": float(np.sqrt(np.mean(a ** 2)))}


def plot(path: Path, grid: np.ndarray, ref: np.ndarray, n: int) -> None:
    """Surface, contour and error map of the firmware surface."""
    import numpy as np

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    e = grid[:, 0].reshape(n, n) * 1e3        # mm
    ec = grid[:, 1].reshape(n, n)             # m/s
    c = grid[:, 2].reshape(n, n)
    err = (grid[:, 2] - ref[:, 2]).reshape(n, n)
    fig = plt.figure(figsize=(16, 5))
    ax = fig.add_subplot(1, 3, 1, projection="3d")
    ax.plot_surface(e, ec, c, cmap="viridis", linewidth=0, antialiased=True, rcount=80, ccount=80)
    ax.set_xlabel("e [mm]")
    ax.set_ylabel("ec [m/s]")
    ax.set_zlabel("C_semi [N s/m]")
    ax.set_title("firmware C_semi(e, ec)")
    ax2 = fig.add_subplot(1, 3, 2)
    cs = ax2.contourf(e, ec, c, levels=28, cmap="viridis")
    ax2.contour(e, ec, c, levels=14, colors="k", linewidths=0.4)
    fig.colorbar(cs, ax=ax2, label="C_semi [N s/m]")
    ax2.set_xlabel("e [mm]")
    ax2.set_ylabel("ec [m/s]")
    ax2.set_title("contour")
    ax3 = fig.add_subplot(1, 3, 3)
    lim = float(np.abs(err).max()) or 1.0
    im = ax3.pcolormesh(e, ec, err, cmap="coolwarm", vmin=-lim, vmax=lim, shading="auto")
    fig.colorbar(im, ax=ax3, label="firmware - reference [N s/m]")
    ax3.set_xlabel("e [mm]")
    ax3.set_ylabel("ec [m/s]")
    ax3.set_title(f"fixed-point error (max |.| = {lim:.3f} N s/m)")
    fig.tight_layout()
    fig.savefig(path, dpi=110, format="png")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = cli_options.Parser(prog="tools/controller_surface", description=__doc__.split("\n\n")[0])
    ap.add_argument("--grid", type=int, default=401, help="grid points per axis, 2..2001 (default %(default)s)")
    ap.add_argument("--random", type=int, default=100_000,
                    help="seeded random points, 0..10000000 (default %(default)s)")
    ap.add_argument("--seed", type=int, default=20261214, help="seed of the random points (default %(default)s)")
    cli_options.add_shared(ap, out_help="output folder (surface.csv, surface.png, accuracy.json, accuracy.md)",
                           out_default=str(TOP / "out" / "controller"), out_aliases=("--out-dir",),
                           workers=False, scheduler=False, plant=False, progress=False)
    ap.add_argument("--eval", type=Path, default=None,
                    help="seat_fuzzy_eval binary to use (default: the build's; built when missing)")
    a = ap.parse_args(argv)
    import numpy as np   # not for --help or bad arguments

    if not 2 <= a.grid <= 2001:
        return ap.fail(f"--grid must be in 2..2001, got {a.grid}")
    if not 0 <= a.random <= 10_000_000:
        return ap.fail(f"--random must be in 0..10000000, got {a.random}")
    problem = cli_options.out_problem(a.out) or cli_options.files_problem(OUTPUTS)(a.out)
    if problem:
        return ap.fail(problem)
    if a.eval is not None and not (a.eval.is_file() and os.access(a.eval, os.X_OK)):
        return ap.fail(f"--eval {a.eval}: not an executable file")
    a.out = Path(a.out)
    exe = find_eval(a.eval)
    fw = run_grid(exe, a.grid, False)
    ref = run_grid(exe, a.grid, True)
    if not np.array_equal(fw[:, :2], ref[:, :2]):
        raise RuntimeError("firmware and reference grids differ in their inputs")
    err_grid = fw[:, 2] - ref[:, 2]
    summary = {
        "tool": str(exe.relative_to(TOP)) if exe.is_relative_to(TOP) else str(exe),
        "grid": {"points_per_axis": a.grid, **stats(err_grid),
                 "c_semi_min_Nspm": float(fw[:, 2].min()), "c_semi_max_Nspm": float(fw[:, 2].max())},
        "note": "firmware = fuzzy_c_semi_q4 on inputs quantised to 1 um / 10 um/s, output LSB 1/16 N*s/m; "
                "reference = fuzzy_ref_c_semi_Nspm (double, exact centroid); the grid points are exact input "
                "codes",
    }
    if a.random:
        rng = np.random.default_rng(a.seed)
        u = universe()
        pts = np.column_stack([rng.uniform(*u["e"], a.random), rng.uniform(*u["ec"], a.random)])
        fw_r = run_points(exe, pts, False)
        # core only: the reference at the same quantised input codes the firmware sees (1 um, 10 um/s)
        q = np.column_stack([np.round(pts[:, 0] * 1e6) / 1e6, np.round(pts[:, 1] * 1e5) / 1e5])
        summary["random"] = {"seed": a.seed, **stats(fw_r - run_points(exe, q, True))}
        summary["random_with_input_quantisation"] = {"seed": a.seed, **stats(fw_r - run_points(exe, pts, True))}
    out = a.out

    def w_csv(p: Path) -> None:
        with open(p, "w") as fh:
            fh.write("e_m,ec_mps,c_semi_Nspm,c_semi_ref_Nspm,abs_err_Nspm\n")
            for (e, ec, c), r in zip(fw, ref[:, 2]):
                fh.write(f"{e:.9g},{ec:.9g},{c:.4f},{r:.6f},{abs(c - r):.6f}\n")

    def w_md(p: Path) -> None:
        g = summary["grid"]
        lines = ["# Fuzzy controller accuracy: firmware (fixed point) vs double exact reference", "",
                 "| set | points | max abs err [N s/m] | mean abs err [N s/m] | RMS [N s/m] |", "|---|---|---|---|---|",
                 f"| {a.grid}x{a.grid} grid | {g['n']} | {g['max_abs_Nspm']:.4f} | {g['mean_abs_Nspm']:.4f} | "
                 f"{g['rms_Nspm']:.4f} |"]
        for key, label in (("random", "random, core (reference at the input codes)"),
                           ("random_with_input_quantisation", "random, incl. sensor quantisation")):
            if key in summary:
                r = summary[key]
                lines.append(f"| {label} (seed {r['seed']}) | {r['n']} | {r['max_abs_Nspm']:.4f} | "
                             f"{r['mean_abs_Nspm']:.4f} | {r['rms_Nspm']:.4f} |")
        lines += ["", f"Surface range {g['c_semi_min_Nspm']:.2f} .. {g['c_semi_max_Nspm']:.2f} N s/m.",
                  summary["note"] + ".", ""]
        p.write_text("\n".join(lines))

    files.write_with(out / "surface.csv", w_csv, make_dirs=True)
    files.write_with(out / "surface.png", lambda p: plot(p, fw, ref, a.grid), make_dirs=True)
    files.write_with(out / "accuracy.json", lambda p: p.write_text(json.dumps(summary, indent=2) + "\n"),
                     make_dirs=True)
    files.write_with(out / "accuracy.md", w_md, make_dirs=True)
    print((out / "accuracy.md").read_text().strip())
    print(f"wrote {out}/surface.csv, surface.png, accuracy.json, accuracy.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
