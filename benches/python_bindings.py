#!/usr/bin/env python3
"""Python overhead of climb's bindings, against the Rust figures of `cargo bench`.

    python benches/python_bindings.py     (with the package installed, from the repository root)

Prints the best of five runs of a full `check` of the Lemur wall stance (statics only, as the
Rust bench "lemur wall: full check (default, statics)") and of one `CfcController.step` on the
same state every tick with W = 0 (as "lemur: one CFC tick, the same state every tick (W = 0)").
"""

import time

import numpy as np

import climb


def best(f, n, reps=5):
    f()
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - t0) / n)
    return min(times)


def main():
    m = climb.Model.from_urdf("robots/lemur.urdf")
    wall = climb.HoldSet.from_yaml("holds/lemur_wall.yaml")
    check = best(lambda: climb.check(m, wall, stance="feasible", collision=False), 200)
    c = climb.CfcController(m, wall, stance="feasible", centering=0.0)
    base, q, v, out = c.start_base, c.start_q, np.zeros(m.nv), np.empty(m.nq)
    step = best(lambda: c.step(0.0, base, q, v, out=out), 20000)
    print(f"check (Lemur wall, statics):   {check * 1e3:.3f} ms")
    print(f"CfcController.step (W = 0):    {step * 1e6:.2f} us")


if __name__ == "__main__":
    main()
