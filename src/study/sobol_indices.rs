//! Variance-based sensitivity: Sobol first- and total-order indices by Saltelli sampling, with
//! bootstrap confidence intervals.
//!
//! Sources:
//! - I. M. Sobol', "Sensitivity estimates for nonlinear mathematical models", Math. Model.
//!   Comput. Exp. 1:407-414, 1993: the indices `S_i = V[E(Y|X_i)] / V(Y)` and
//!   `S_Ti = E[V(Y|X_~i)] / V(Y)`.
//! - A. Saltelli, P. Annoni, I. Azzini, F. Campolongo, M. Ratto, S. Tarantola, "Variance based
//!   sensitivity analysis of model output. Design and estimator for the total sensitivity index",
//!   Comput. Phys. Commun. 181:259-270, 2010: the design (matrices A, B and `A_B^(i)`, section
//!   3) and the estimators, Table 2:
//!   - first order, Table 2 (b): `V_i = 1/N sum_j f(B)_j (f(A_B^(i))_j - f(A)_j)`, with the
//!     outputs centred first: `f(B)_j` is replaced by `f(B)_j - f0`, `f0` the mean of the 2N
//!     outputs `f(A)`, `f(B)` (Sobol' 1993's `f0` subtraction). Uncentred, an output mean `c`
//!     adds the term `c (f(A_B^(i)) - f(A))`, of expectation 0 but of variance `c^2` times that
//!     of the difference: on the ankle's twitch times (mean about 20 times their spread) it
//!     widened the first-order intervals at N = 1024 to about -0.9 .. 2.6. Centring makes the
//!     indices invariant to a shift of the output; it moves the estimator's expectation by
//!     O(1/N), as `f0` is estimated from the same rows;
//!   - total order, Table 2 (f) (Jansen 1999): `V_Ti = 1/(2N) sum_j (f(A)_j - f(A_B^(i))_j)^2`;
//!   - `S_i = V_i / V`, `S_Ti = V_Ti / V`, with `V` the variance of the 2N outputs `f(A)`,
//!     `f(B)` (denominator 2N, as SALib computes it).
//! - B. Efron and R. J. Tibshirani, *An Introduction to the Bootstrap*, 1993, chapter 13: the
//!   percentile interval. The N base rows `j` are resampled with replacement (each resample from
//!   its own [`Stream`] `(seed, resample index)`), every index is recomputed on each resample,
//!   and the interval is the `(1 - c)/2` and `(1 + c)/2` quantiles of the resampled values
//!   (linear interpolation between order statistics, Hyndman & Fan 1996 type 7).
//!
//! Design. A and B are the first and last `d` columns of one scrambled `2d`-dimensional Sobol
//! sequence ([`super::sobol_seq`], Saltelli 2010 section 3, point `j` = base row `j`, from 0); in
//! `A_B^(i)` column `i` of A is replaced by column `i` of B. The sample matrix has `N (d + 2)`
//! rows of `d` unit-cube coordinates in (0, 1), grouped by base row:
//!
//! ```text
//! row j (d + 2) + 0       A_j
//! row j (d + 2) + 1 + i   A_B^(i)_j     (i = 0 .. d-1)
//! row j (d + 2) + d + 1   B_j
//! ```
//!
//! The caller maps each coordinate to its parameter (a range or an inverse CDF), evaluates the
//! model on any subset of rows in any order (shards, threads) and hands back one output per row
//! in row order. Powers of two for N keep the sequence balanced (Owen 2020, "On dropping the
//! first Sobol' point"); other N are allowed.

use super::sampling::Stream;
use super::sobol_seq::{Scramble, SobolError, SobolSequence, MAX_DIMENSIONS};
use std::ops::Range;

/// Parameters a design can hold: `2d` columns of the Sobol table.
pub const MAX_PARAMETERS: usize = MAX_DIMENSIONS / 2;

/// Why a design or an estimate could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IndicesError {
    /// N is below 2 or past the sequence.
    #[error("{n} base samples: a Saltelli design needs 2 to 2^32 (a power of two keeps the Sobol sequence balanced)")]
    BaseSamples { n: u64 },
    /// No parameters or more than the table allows.
    #[error("{d} parameters: a Saltelli design on this Sobol table takes 1 to {MAX_PARAMETERS}")]
    Parameters { d: usize },
    /// A row index past the design.
    #[error("row {row} is past the design's {rows} rows")]
    Row { row: u64, rows: u64 },
    /// The output vector does not have one value per row.
    #[error("{got} outputs for a design of {expected} rows")]
    OutputLength { expected: u64, got: usize },
    /// An output is NaN or infinite.
    #[error("the output of row {row} is {value}: every model output must be finite")]
    NonFinite { row: u64, value: f64 },
    /// All outputs of A and B are equal: the indices are undefined.
    #[error("the output does not vary over the design (variance {variance:e}): Sobol indices are undefined")]
    ZeroVariance { variance: f64 },
    /// Bootstrap settings out of range.
    #[error("bootstrap: {reason}")]
    Bootstrap { reason: String },
    /// From the sequence.
    #[error(transparent)]
    Sequence(#[from] SobolError),
}

/// A Saltelli design: N base rows over `d` parameters (module docs).
#[derive(Debug, Clone)]
pub struct SaltelliDesign {
    base: u64,
    parameters: usize,
    sequence: SobolSequence,
}

impl SaltelliDesign {
    /// N base rows over `parameters` parameters, on the Sobol sequence scrambled with `seed`.
    pub fn new(base: u64, parameters: usize, seed: u64) -> Result<SaltelliDesign, IndicesError> {
        if !(2..=1u64 << 32).contains(&base) {
            return Err(IndicesError::BaseSamples { n: base });
        }
        if parameters == 0 || parameters > MAX_PARAMETERS {
            return Err(IndicesError::Parameters { d: parameters });
        }
        let sequence = SobolSequence::new(2 * parameters, Scramble::LinearMatrixShift { seed })?;
        Ok(SaltelliDesign {
            base,
            parameters,
            sequence,
        })
    }

    /// N, the number of base rows.
    pub fn base(&self) -> u64 {
        self.base
    }

    /// d, the number of parameters.
    pub fn parameters(&self) -> usize {
        self.parameters
    }

    /// The number of rows to evaluate, `N (d + 2)`.
    pub fn rows(&self) -> u64 {
        self.base * (self.parameters as u64 + 2)
    }

    /// Row `row`'s `d` unit-cube coordinates, in (0, 1).
    pub fn row(&self, row: u64, out: &mut [f64]) -> Result<(), IndicesError> {
        let d = self.parameters;
        if row >= self.rows() {
            return Err(IndicesError::Row {
                row,
                rows: self.rows(),
            });
        }
        if out.len() != d {
            return Err(SobolError::Length {
                dimensions: d,
                len: out.len(),
            }
            .into());
        }
        let group = d as u64 + 2;
        let (j, k) = (row / group, (row % group) as usize);
        let mut point = [0.0; MAX_DIMENSIONS];
        let point = &mut point[..2 * d];
        self.sequence.point_open(j, point)?;
        let (a, b) = point.split_at(d);
        match k {
            0 => out.copy_from_slice(a),
            k if k == d + 1 => out.copy_from_slice(b),
            k => {
                out.copy_from_slice(a);
                out[k - 1] = b[k - 1];
            }
        }
        Ok(())
    }

    /// Rows `range`, row-major (`range.len() x d` values): a shard's or a batch's share.
    pub fn matrix(&self, range: Range<u64>) -> Result<Vec<f64>, IndicesError> {
        let d = self.parameters;
        if range.end > self.rows() {
            return Err(IndicesError::Row {
                row: range.end.saturating_sub(1),
                rows: self.rows(),
            });
        }
        let mut m = vec![0.0; (range.end.saturating_sub(range.start)) as usize * d];
        for (r, chunk) in range.zip(m.chunks_exact_mut(d)) {
            self.row(r, chunk)?;
        }
        Ok(m)
    }
}

/// Bootstrap settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Number of resamples (>= 2; 1000 is usual).
    pub resamples: u32,
    /// Seed of the resampling streams.
    pub seed: u64,
    /// Coverage of the interval, in (0, 1): 0.95 for 95 %.
    pub confidence: f64,
}

impl Default for Bootstrap {
    fn default() -> Bootstrap {
        Bootstrap {
            resamples: 1000,
            seed: 0,
            confidence: 0.95,
        }
    }
}

/// One index with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Index {
    /// The estimate on all N base rows.
    pub estimate: f64,
    /// Lower end of the percentile interval.
    pub low: f64,
    /// Upper end of the percentile interval.
    pub high: f64,
}

/// First- and total-order indices of every parameter, in parameter order.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// `S_i`.
    pub first: Vec<Index>,
    /// `S_Ti`.
    pub total: Vec<Index>,
    /// `V`, the output variance the indices are divided by (output unit squared).
    pub variance: f64,
}

/// The indices from the outputs of every row of `design`, in row order (module docs).
pub fn estimate(
    design: &SaltelliDesign,
    outputs: &[f64],
    bootstrap: &Bootstrap,
) -> Result<SobolIndices, IndicesError> {
    if outputs.len() as u64 != design.rows() {
        return Err(IndicesError::OutputLength {
            expected: design.rows(),
            got: outputs.len(),
        });
    }
    if let Some((row, &value)) = outputs.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(IndicesError::NonFinite {
            row: row as u64,
            value,
        });
    }
    if bootstrap.resamples < 2 {
        return Err(IndicesError::Bootstrap {
            reason: format!("{} resamples: at least 2 are needed", bootstrap.resamples),
        });
    }
    if !(bootstrap.confidence > 0.0 && bootstrap.confidence < 1.0) {
        return Err(IndicesError::Bootstrap {
            reason: format!("confidence {} is not in (0, 1)", bootstrap.confidence),
        });
    }
    let d = design.parameters;
    let n = design.base as usize;
    let all: Vec<usize> = (0..n).collect();
    let point = sums(outputs, d, &all);
    if !(point.variance > 0.0) {
        return Err(IndicesError::ZeroVariance {
            variance: point.variance,
        });
    }
    let resamples = bootstrap.resamples as usize;
    let mut first = vec![Vec::with_capacity(resamples); d];
    let mut total = vec![Vec::with_capacity(resamples); d];
    let mut pick = vec![0usize; n];
    for b in 0..bootstrap.resamples {
        let mut stream = Stream::new(bootstrap.seed, u64::from(b));
        for p in pick.iter_mut() {
            *p = stream.below(n as u64) as usize;
        }
        let r = sums(outputs, d, &pick);
        for i in 0..d {
            // A resample of constant outputs has no variance: its indices count as 0 / 0 = NaN
            // and are left out of the quantiles.
            if r.variance > 0.0 {
                first[i].push(r.first[i]);
                total[i].push(r.total[i]);
            }
        }
    }
    let (lo, hi) = (
        (1.0 - bootstrap.confidence) / 2.0,
        (1.0 + bootstrap.confidence) / 2.0,
    );
    let interval = |estimate: f64, values: &mut Vec<f64>| {
        values.sort_by(f64::total_cmp);
        Index {
            estimate,
            low: quantile(values, lo),
            high: quantile(values, hi),
        }
    };
    Ok(SobolIndices {
        first: (0..d)
            .map(|i| interval(point.first[i], &mut first[i]))
            .collect(),
        total: (0..d)
            .map(|i| interval(point.total[i], &mut total[i]))
            .collect(),
        variance: point.variance,
    })
}

struct Estimates {
    first: Vec<f64>,
    total: Vec<f64>,
    variance: f64,
}

/// Saltelli 2010 Table 2 (b) and (f) over the base rows `rows` (a multiset when resampled).
fn sums(outputs: &[f64], d: usize, rows: &[usize]) -> Estimates {
    let group = d + 2;
    let n = rows.len() as f64;
    // V over the 2N values f(A), f(B): mean first, then the centred sum of squares.
    let mean = rows
        .iter()
        .map(|&j| outputs[j * group] + outputs[j * group + d + 1])
        .sum::<f64>()
        / (2.0 * n);
    let variance = rows
        .iter()
        .map(|&j| (outputs[j * group] - mean).powi(2) + (outputs[j * group + d + 1] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    let mut first = vec![0.0; d];
    let mut total = vec![0.0; d];
    for &j in rows {
        let row = &outputs[j * group..(j + 1) * group];
        let (fa, fb) = (row[0], row[d + 1]);
        for i in 0..d {
            let fab = row[1 + i];
            first[i] += (fb - mean) * (fab - fa);
            total[i] += (fa - fab) * (fa - fab);
        }
    }
    for i in 0..d {
        first[i] /= n * variance;
        total[i] /= 2.0 * n * variance;
    }
    Estimates {
        first,
        total,
        variance,
    }
}

/// The `p` quantile of sorted `x` (Hyndman & Fan type 7); NaN when `x` is empty.
pub fn quantile(x: &[f64], p: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let h = (x.len() - 1) as f64 * p;
    let (k, frac) = (h.floor() as usize, h - h.floor());
    match x.get(k + 1) {
        Some(next) => x[k] + frac * (next - x[k]),
        None => x[k],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn evaluate(design: &SaltelliDesign, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
        let d = design.parameters();
        design
            .matrix(0..design.rows())
            .unwrap()
            .chunks_exact(d)
            .map(f)
            .collect()
    }

    /// Ishigami & Homma (1990) with a = 7, b = 0.1 on U[-pi, pi]^3; analytic variances from
    /// Saltelli et al. (2008), *Global Sensitivity Analysis: The Primer*, section 4.8 (and Sobol'
    /// & Levitan 1999): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2,
    /// V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0, VT3 = 8 b^2 pi^8 / 225,
    /// VT1 = V1 + VT3, VT2 = V2.
    #[test]
    fn ishigami_indices_are_within_0_01_of_the_analytic_values_and_inside_their_intervals() {
        let (a, b) = (7.0, 0.1);
        let pi4 = PI.powi(4);
        let v = a * a / 8.0 + b * pi4 / 5.0 + b * b * pi4 * pi4 / 18.0 + 0.5;
        let v1 = (1.0 + b * pi4 / 5.0).powi(2) / 2.0;
        let v2 = a * a / 8.0;
        let vt3 = 8.0 * b * b * pi4 * pi4 / 225.0;
        let first = [v1 / v, v2 / v, 0.0];
        let total = [(v1 + vt3) / v, v2 / v, vt3 / v];
        // The rounded values the literature prints.
        assert!((first[0] - 0.3139).abs() < 1e-4 && (total[2] - 0.2437).abs() < 1e-4);

        let design = SaltelliDesign::new(1 << 14, 3, 2026).unwrap();
        let y = evaluate(&design, |x| {
            let x: Vec<f64> = x.iter().map(|u| -PI + 2.0 * PI * u).collect();
            x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
        });
        let s = estimate(&design, &y, &Bootstrap::default()).unwrap();
        assert!((s.variance - v).abs() / v < 0.01, "V {} vs {v}", s.variance);
        for (kind, got, want) in [("S", &s.first, first), ("ST", &s.total, total)] {
            for (i, (g, w)) in got.iter().zip(want).enumerate() {
                assert!(
                    (g.estimate - w).abs() < 0.01,
                    "{kind}{} = {g:?} vs {w}",
                    i + 1
                );
                assert!(
                    g.low <= w && w <= g.high,
                    "{kind}{}: {w} outside {g:?}",
                    i + 1
                );
                assert!(
                    g.low <= g.estimate && g.estimate <= g.high,
                    "{kind}{}: {g:?}",
                    i + 1
                );
            }
        }
    }

    /// y = sum c_i x_i with x_i ~ U(0, 1): V_i = c_i^2 / 12, no interactions, so
    /// S_i = S_Ti = c_i^2 / sum c^2; a parameter with c = 0 gets exactly 0.
    #[test]
    fn the_indices_do_not_move_when_the_output_is_shifted() {
        // A large output mean must not change the first-order estimates or widen their
        // intervals (it did before the outputs were centred: regression).
        let design = SaltelliDesign::new(256, 3, 11).unwrap();
        let plain = evaluate(&design, |x| {
            let x: Vec<f64> = x.iter().map(|u| -PI + 2.0 * PI * u).collect();
            x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
        });
        let shifted: Vec<f64> = plain.iter().map(|y| y + 1.0e3).collect();
        let boot = Bootstrap {
            resamples: 200,
            ..Bootstrap::default()
        };
        let a = estimate(&design, &plain, &boot).unwrap();
        let b = estimate(&design, &shifted, &boot).unwrap();
        for i in 0..3 {
            let (x, y) = (&a.first[i], &b.first[i]);
            assert!(
                (x.estimate - y.estimate).abs() < 1e-9,
                "{i}: {x:?} vs {y:?}"
            );
            assert!((x.low - y.low).abs() < 1e-9 && (x.high - y.high).abs() < 1e-9);
            assert!((a.total[i].estimate - b.total[i].estimate).abs() < 1e-9);
        }
    }

    #[test]
    fn a_linear_model_has_its_analytic_indices() {
        let c = [1.0, 2.0, 3.0, 0.0];
        let sum2: f64 = c.iter().map(|c| c * c).sum();
        let design = SaltelliDesign::new(1 << 12, 4, 7).unwrap();
        let y = evaluate(&design, |x| x.iter().zip(c).map(|(x, c)| x * c).sum());
        let s = estimate(
            &design,
            &y,
            &Bootstrap {
                resamples: 200,
                seed: 1,
                confidence: 0.9,
            },
        )
        .unwrap();
        for (i, ci) in c.iter().enumerate() {
            let want = ci * ci / sum2;
            assert!(
                (s.first[i].estimate - want).abs() < 0.01,
                "S{i} {:?} vs {want}",
                s.first[i]
            );
            assert!(
                (s.total[i].estimate - want).abs() < 0.01,
                "ST{i} {:?} vs {want}",
                s.total[i]
            );
        }
        assert_eq!(s.first[3].estimate, 0.0);
        assert_eq!(
            s.total[3],
            Index {
                estimate: 0.0,
                low: 0.0,
                high: 0.0
            }
        );
        assert!((s.variance - sum2 / 12.0).abs() / (sum2 / 12.0) < 0.01);
    }

    #[test]
    fn the_design_is_a_b_and_a_with_one_column_of_b() {
        let design = SaltelliDesign::new(8, 3, 5).unwrap();
        assert_eq!(design.rows(), 40);
        let m = design.matrix(0..design.rows()).unwrap();
        let row = |r: usize| &m[r * 3..r * 3 + 3];
        for j in 0..8 {
            let (a, b) = (row(j * 5), row(j * 5 + 4));
            for i in 0..3 {
                let ab = row(j * 5 + 1 + i);
                for k in 0..3 {
                    assert_eq!(ab[k], if k == i { b[k] } else { a[k] });
                }
            }
            assert!(a.iter().chain(b).all(|&x| x > 0.0 && x < 1.0));
        }
        // A shard's rows are the same rows.
        assert_eq!(design.matrix(13..17).unwrap(), m[13 * 3..17 * 3].to_vec());
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        assert_eq!(
            SaltelliDesign::new(1, 3, 0).unwrap_err(),
            IndicesError::BaseSamples { n: 1 }
        );
        assert_eq!(
            SaltelliDesign::new(8, 0, 0).unwrap_err(),
            IndicesError::Parameters { d: 0 }
        );
        assert_eq!(
            SaltelliDesign::new(8, 33, 0).unwrap_err(),
            IndicesError::Parameters { d: 33 }
        );
        assert!(SaltelliDesign::new(8, 32, 0).is_ok());
        let design = SaltelliDesign::new(4, 2, 0).unwrap();
        assert_eq!(
            design.matrix(0..17).unwrap_err(),
            IndicesError::Row { row: 16, rows: 16 }
        );
        let boot = Bootstrap::default();
        assert_eq!(
            estimate(&design, &[1.0; 15], &boot).unwrap_err(),
            IndicesError::OutputLength {
                expected: 16,
                got: 15
            }
        );
        let mut y: Vec<f64> = (0..16).map(f64::from).collect();
        y[5] = f64::NAN;
        assert!(matches!(
            estimate(&design, &y, &boot),
            Err(IndicesError::NonFinite { row: 5, .. })
        ));
        assert!(matches!(
            estimate(&design, &[2.0; 16], &boot),
            Err(IndicesError::ZeroVariance { .. })
        ));
        let y: Vec<f64> = (0..16).map(f64::from).collect();
        for bad in [
            Bootstrap {
                resamples: 1,
                ..boot
            },
            Bootstrap {
                confidence: 1.0,
                ..boot
            },
            Bootstrap {
                confidence: f64::NAN,
                ..boot
            },
        ] {
            assert!(matches!(
                estimate(&design, &y, &bad),
                Err(IndicesError::Bootstrap { .. })
            ));
        }
    }

    #[test]
    fn percentile_quantiles_interpolate_between_order_statistics() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert_eq!(quantile(&x, 0.625), 3.5);
        assert!(quantile(&[], 0.5).is_nan());
    }
}
