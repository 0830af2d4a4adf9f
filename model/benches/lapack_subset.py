#!/usr/bin/env python3
"""LAPACK's subset solver alone, for the comparison of issue 5's speed targets.

Times dsygvx (scipy.linalg.eigh with driver="gvx", subset_by_index=[0, K-1]) on the global K
and M of the default scenario at one pose, exported by `covalid modes --export DIR`. The
matrices of every map pose have the same size and structure (18 n + 24 = 204 DOFs at n = 10),
so the per-call median times the number of poses is the subset solver's cost for a map.

    cargo run --release -p covalid -- modes --pose 30,40,775 --no-rrd --export /tmp/k
    OPENBLAS_NUM_THREADS=1 python3 model/benches/lapack_subset.py /tmp/k --poses 1257

Needs numpy and scipy (pip); not part of the project's build or tests.
"""

import argparse
import statistics
import time

import numpy as np
import scipy
import scipy.linalg


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", help="folder with K.npy and M.npy")
    ap.add_argument("--modes", type=int, default=2)
    ap.add_argument("--poses", type=int, default=1257, help="poses of the map")
    ap.add_argument("--repeats", type=int, default=7, help="timed batches")
    args = ap.parse_args()
    k = np.load(f"{args.dir}/K.npy")
    m = np.load(f"{args.dir}/M.npy")
    sub = [0, args.modes - 1]
    w = scipy.linalg.eigh(k, m, subset_by_index=sub, driver="gvx", eigvals_only=True)
    print(f"scipy {scipy.__version__}, n = {k.shape[0]}, lowest f = "
          + ", ".join(f"{np.sqrt(x) / (2 * np.pi):.6f}" for x in w) + " Hz")
    batch = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        for _ in range(args.poses):
            scipy.linalg.eigh(k, m, subset_by_index=sub, driver="gvx",
                              check_finite=False)
        batch.append(time.perf_counter() - t)
    med = statistics.median(batch)
    print(f"dsygvx, {args.modes} modes with vectors: {args.poses} calls in {med:.3f} s "
          f"(median of {args.repeats}), {1e3 * med / args.poses:.3f} ms a call")


if __name__ == "__main__":
    main()
