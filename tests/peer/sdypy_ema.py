#!/usr/bin/env python3
"""Peer identification for covalid's modal-identification kernel: sdypy-EMA's LSCF poles
and LSFD constants on the FRFs in a file, printed as JSON on stdout.

Usage: python3 tests/peer/sdypy_ema.py INPUT

INPUT is plain text written by harness/numerics/tests/identification_peer.rs:
  line 1: lower_hz upper_hz pol_order_high
  line 2: the approximate natural frequencies, Hz, space separated (sdypy-EMA picks the
          stable pole closest to each: it has no automatic selection)
  then one line per frequency line: freq_hz re_0 im_0 re_1 im_1 ... (one pair per FRF)

Output: {"freq_hz": [...], "damping": [...], "frac_min": x, "sdypy_ema": "version"}.
The FRFs are receptances. sdypy-EMA's LSCF is single-reference (a common scalar
denominator), so every FRF of every reference is one row of its FRF matrix.
"""

import json
import sys
import warnings

import numpy as np
from sdypy import EMA


def main(path):
    with open(path) as f:
        lower, upper, order = f.readline().split()
        approx = [float(x) for x in f.readline().split()]
    data = np.loadtxt(path, skiprows=2, ndmin=2)
    freq = data[:, 0]
    frf = data[:, 1::2] + 1j * data[:, 2::2]  # (lines, records)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = EMA.Model(
            frf=frf.T,
            freq=freq,
            lower=float(lower),
            upper=float(upper),
            pol_order_high=int(order),
            frf_form="receptance",
        )
        model.get_poles(method="lscf", show_progress=False)
        model.select_closest_poles(approx)
        h, _ = model.get_constants(
            method="lsfd", whose_poles="own", upper_r=True, lower_r=True
        )
    # FRAC of each record over the band sdypy fitted (its frequency vector may be padded to
    # 0 Hz; compare on the input's lines only).
    band = (model.freq >= float(lower)) & (model.freq <= float(upper))
    fracs = []
    for r in range(frf.shape[1]):
        a = model.frf[r, band]
        b = h[r, band]
        fracs.append(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))
    print(
        json.dumps(
            {
                "freq_hz": [float(x) for x in model.nat_freq],
                "damping": [float(x) for x in model.nat_xi],
                "frac_min": float(min(fracs)),
                "sdypy_ema": EMA.__version__,
            }
        )
    )


if __name__ == "__main__":
    main(sys.argv[1])
