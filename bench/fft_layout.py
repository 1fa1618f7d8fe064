"""Benchmark: the fast solver's transforms with the wall axis first (the fields' layout) or last
(prints figures; not a test).

    python bench/fft_layout.py [--reps 60] [--n 72 32 144]

One Dirichlet-centre solve's transforms on case A's production grid (DST-II along the wall axis, rfft over
the two periodic axes, and back), in three ways: the present layout (x, y, z), the same with a copy into
(y, z, x) and back, and fields stored as (y, z, x). Prints the median time of each and whether the three
give bitwise the same result: pocketfft does the same arithmetic on a line whatever its stride, so a
layout with the wall axis last would change speed only.
"""
import argparse
import time

import numpy as np
import scipy.fft as sfft


def present(f):
    g = sfft.dst(f, type=2, axis=0, norm="ortho")
    g = sfft.rfftn(g, axes=(1, 2), overwrite_x=True)
    g = sfft.irfftn(g, s=f.shape[1:], axes=(1, 2), overwrite_x=True)
    return sfft.idst(g, type=2, axis=0, norm="ortho", overwrite_x=True)


def wall_last(f):                      # f stored as (y, z, x)
    g = sfft.dst(f, type=2, axis=-1, norm="ortho")
    g = sfft.rfftn(g, axes=(0, 1), overwrite_x=True)
    g = sfft.irfftn(g, s=f.shape[:2], axes=(0, 1), overwrite_x=True)
    return sfft.idst(g, type=2, axis=-1, norm="ortho", overwrite_x=True)


def copied(f):
    return np.ascontiguousarray(np.moveaxis(wall_last(np.ascontiguousarray(np.moveaxis(f, 0, -1))), -1, 0))


def median_ms(fn, arg, reps):
    for _ in range(3):
        fn(arg)
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn(arg)
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=60)
    ap.add_argument("--n", type=int, nargs=3, default=[72, 32, 144], help="cells along x (walls), y, z")
    a = ap.parse_args()
    f = np.random.default_rng(0).standard_normal(a.n)
    f_last = np.ascontiguousarray(np.moveaxis(f, 0, -1))
    ref = present(f)
    same = (np.array_equal(ref, copied(f)), np.array_equal(ref, np.moveaxis(wall_last(f_last), -1, 0)))
    print(f"grid {tuple(a.n)}, median of {a.reps}; bitwise equal to the present layout: copied {same[0]}, "
          f"stored wall-axis-last {same[1]}")
    for name, fn, arg in (("present (x, y, z)", present, f), ("copy to (y, z, x) and back", copied, f),
                          ("stored (y, z, x)", wall_last, f_last)):
        print(f"  {name:28s} {median_ms(fn, arg, a.reps):7.2f} ms")


if __name__ == "__main__":
    main()
