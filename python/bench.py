"""Speed of the Python package (a benchmark, not a test; figures in the README's Python section).

    target/py-test/bin/python python/bench.py

- the calling overhead of a trivial method (`Model.nq`, a property read through pyo3),
- `Model.simulate` of 1 s of the shipped ankle model, every muscle excited at 1, ankle at 5 deg
  and knee at -20 deg locked, rtol 1e-6 and atol 1e-8: the workload of the Rust benchmark
  `cargo bench --bench simulate -- "rtol 1e-6" --noplot` (whose figure is printed next to it when
  given as `--rust-ms`), with outputs at the end only and at the default 1 ms,
- a 100-angle sweep of lengths and moment arms (`Model.lengths_and_moment_arms`).

Each figure is the median over repeats of the mean of a timed loop.
"""

import argparse
import math
import pathlib
import statistics
import time

import sys

import numpy as np

# This file sits next to the package's sources (python/musclesim, without the compiled part):
# import the installed package, not those.
if sys.path and pathlib.Path(sys.path[0]).resolve() == pathlib.Path(__file__).resolve().parent:
    sys.path.pop(0)

import musclesim  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
MODEL = REPO / "models" / "thelen2003"


def per_call(f, n, repeats=7):
    """Median over `repeats` of the mean time of one call over `n` calls, s."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - t0) / n)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rust-ms", type=float, help="the Rust benchmark's time for the same run, ms")
    args = ap.parse_args()
    m = musclesim.load(MODEL / "ankle.urdf", MODEL / "muscles.xml")
    lock = {"knee_r": math.radians(-20), "ankle_r": math.radians(5)}

    trivial = per_call(lambda: m.nq, 200_000)
    print(f"trivial call (Model.nq):                   {trivial * 1e6:8.3f} us")

    angles = np.radians(np.linspace(-30, 20, 100))
    sweep = per_call(lambda: m.lengths_and_moment_arms("ankle_r", angles), 2_000)
    print(f"100-angle sweep (lengths_and_moment_arms): {sweep * 1e6:8.3f} us")

    def one_second(dt):
        return m.simulate(1.0, lock=lock, excitation=1.0, rtol=1e-6, atol=1e-8, output_interval=dt)

    sim_end = per_call(lambda: one_second(1.0), 20)
    sim_ms = per_call(lambda: one_second(1e-3), 20)
    line = f"simulate 1 s (outputs at t = 0 and 1 s):   {sim_end * 1e3:8.3f} ms"
    if args.rust_ms:
        line += f"  ({100 * (sim_end * 1e3 / args.rust_ms - 1):+.1f} % against Rust {args.rust_ms} ms)"
    print(line)
    print(f"simulate 1 s (outputs every 1 ms):         {sim_ms * 1e3:8.3f} ms")


if __name__ == "__main__":
    main()
