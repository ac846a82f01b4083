//! Dense LU factorisation with partial pivoting, in place, for the small matrices of the
//! Rosenbrock method (dimension < ~100). Allocates only when created.

/// The matrix was singular to working precision (a zero pivot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Singular {
    /// Column of the zero pivot.
    pub column: usize,
}

/// Row-major `n x n` matrix and its LU factors (`P A = L U`, unit lower `L`).
#[derive(Debug, Clone)]
pub(crate) struct DenseLu {
    n: usize,
    /// The matrix before `factor`, its factors after.
    pub a: Vec<f64>,
    pivots: Vec<usize>,
}

impl DenseLu {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            pivots: vec![0; n],
        }
    }

    /// Factor `a` in place (Doolittle, row pivoting on the largest magnitude).
    pub fn factor(&mut self) -> Result<(), Singular> {
        let n = self.n;
        let a = &mut self.a;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            self.pivots[k] = p;
            if best == 0.0 || !best.is_finite() {
                return Err(Singular { column: k });
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = 1.0 / a[k * n + k];
            for i in k + 1..n {
                let l = a[i * n + k] * inv;
                a[i * n + k] = l;
                if l != 0.0 {
                    for j in k + 1..n {
                        a[i * n + j] -= l * a[k * n + j];
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place (`b` becomes `x`), after a successful `factor`.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.pivots[k]);
        }
        for i in 0..n {
            let mut s = b[i];
            for j in 0..i {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for j in i + 1..n {
                s -= a[i * n + j] * b[j];
            }
            b[i] = s / a[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn solves_a_system_needing_a_pivot() {
        let mut lu = DenseLu::new(3);
        lu.a.copy_from_slice(&[0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0]);
        lu.factor().unwrap();
        // A x = b with x = (1, 2, 3): b = (7, 6, 13).
        let mut b = [7.0, 6.0, 13.0];
        lu.solve(&mut b);
        for (x, e) in b.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - e).abs() < 1e-14, "{x}");
        }
    }

    #[test]
    fn singular_matrix_is_reported() {
        let mut lu = DenseLu::new(2);
        lu.a.copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert_eq!(lu.factor(), Err(Singular { column: 1 }));
    }

    proptest! {
        #[test]
        fn residual_is_small_for_diagonally_dominant(
            entries in proptest::collection::vec(-1.0f64..1.0, 36),
            x in proptest::collection::vec(-10.0f64..10.0, 6),
        ) {
            let n = 6;
            let mut m = entries.clone();
            for i in 0..n { m[i * n + i] += 7.0; }
            let b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| m[i * n + j] * x[j]).sum()).collect();
            let mut lu = DenseLu::new(n);
            lu.a.copy_from_slice(&m);
            lu.factor().unwrap();
            let mut sol = b.clone();
            lu.solve(&mut sol);
            for (s, e) in sol.iter().zip(&x) {
                prop_assert!((s - e).abs() < 1e-12 * (1.0 + e.abs()));
            }
        }
    }
}
