"""Writes src/study/joe_kuo.rs: the first 64 dimensions of Joe & Kuo's new-joe-kuo-6.21201
direction numbers, as a Rust const table (s, a, m_1..m_s per dimension, their file's columns).

Source of the numbers: the copy SciPy ships (scipy/stats/_sobol_direction_numbers.npz, the
new-joe-kuo-6.21201 file re-encoded: `poly` is the primitive polynomial with its leading and
constant terms, `vinit` the initial m_i). `pip install scipy`, then run from the repository root:

    python tools/sobol_direction_numbers.py > src/study/joe_kuo.rs
"""

import os

import numpy as np
import scipy.stats

DIMS = 64

z = np.load(os.path.join(os.path.dirname(scipy.stats.__file__), "_sobol_direction_numbers.npz"))
poly, vinit = z["poly"], z["vinit"]

print("""//! Joe & Kuo's direction numbers `new-joe-kuo-6.21201`, dimensions 2 to 64 (dimension 1 is
//! the van der Corput sequence and has no entry). Each entry is one line of their file:
//! `(s, a, [m_1, ..., m_s])`, the degree `s` of the primitive polynomial, its inner coefficients
//! `a` as an `(s-1)`-bit integer (most significant bit = coefficient of x^(s-1)), and the initial
//! direction integers `m_k` (odd, `m_k < 2^k`).
//!
//! Source: S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional
//! projections", SIAM J. Sci. Comput. 30(5):2635-2654, 2008; file new-joe-kuo-6.21201 from
//! their Sobol sequence generator page (UNSW). Copyright (c) 2008, Frances Y. Kuo and Stephen
//! Joe, distributed under their BSD-style licence (redistribution with this notice; no
//! endorsement implied). Extracted from the copy SciPy ships by
//! `tools/sobol_direction_numbers.py`; do not edit by hand.

/// `(s, a, m)` for dimensions 2..=64, in order.""")
print(f"pub(super) const DIRECTIONS: [(u32, u32, &[u32]); {DIMS - 1}] = [")
for d in range(1, DIMS):
    p = int(poly[d])
    s = p.bit_length() - 1
    a = (p >> 1) & ((1 << (s - 1)) - 1)
    m = [int(x) for x in vinit[d][:s]]
    assert all(x % 2 == 1 and x < (1 << (k + 1)) for k, x in enumerate(m)), (d, m)
    print(f"    ({s}, {a}, &{m}),")
print("];")
