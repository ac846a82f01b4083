//! Functions of one coordinate, with their first and second derivatives: what OpenSim's
//! `MovingPathPoint`s and `CustomJoint`/`CoordinateCouplerConstraint` couplings evaluate.
//!
//! Every kind is evaluated as OpenSim 4.6 evaluates it (values and `calcDerivative` of order 1
//! and 2 agree to 1e-12 on grids inside and outside the knots: `tests/it/geometry.rs` against
//! `tests/data/opensim/opensim_functions.csv`, written by `tools/opensim_function_fixtures.py`).
//! The methods were learnt by reading OpenSim's sources (opensim-core `OpenSim/Common/`); the
//! code here is written from those descriptions, not copied.
//!
//! | kind | OpenSim class | value outside the knots | source |
//! |---|---|---|---|
//! | [`Function::Constant`] | `Constant` | - | `Common/Constant.cpp` |
//! | [`Function::Linear`] | `LinearFunction` (slope, intercept) | - | `Common/LinearFunction.cpp` |
//! | [`Function::PiecewiseLinear`] | `PiecewiseLinearFunction` | linear, end segment's slope | `Common/PiecewiseLinearFunction.cpp` |
//! | [`Function::SimmSpline`] | `SimmSpline` | linear, end knot's slope | `Common/SimmSpline.cpp` |
//! | [`Function::NaturalCubicSpline`] | none in OpenSim 4 (see below) | linear, end knot's slope | Burden & Faires, *Numerical Analysis*, Alg. 3.4 |
//! | [`Function::Polynomial`] | `PolynomialFunction` (highest power first) | - | `Common/PolynomialFunction.h`, SimTK `Function::Polynomial` |
//! | [`Function::Multiplier`] | `MultiplierFunction` (scale x inner) | inner's | `Common/MultiplierFunction.cpp` |
//!
//! **SimmSpline** is the interpolating cubic spline of Forsythe, Malcolm & Moler (*Computer
//! Methods for Mathematical Computations*, 1977, `spline`/`seval`), which SIMM used: with four
//! or more knots its end conditions match the third derivative at each end to that of the cubic
//! through the four end knots (divided differences); with three knots the end rows of the
//! tridiagonal system carry no end condition (second differences zero); with two knots it is the
//! line through them. Outside the knots it extrapolates linearly with the end knot's first
//! derivative (and second derivative 0). Knot spacings below 1e-7 are raised to 1e-7 and an
//! abscissa within 2e-13 of an end knot returns that knot's value, as SIMM's macros
//! (`TINY_NUMBER`, `EQUAL_WITHIN_ERROR`, `Common/SimmMacros.h`) do.
//!
//! **NaturalCubicSpline.** OpenSim 4 reads an element named `NaturalCubicSpline` as a
//! `SimmSpline` (`Object::renameType("NaturalCubicSpline", "SimmSpline")`,
//! `Common/RegisterTypes_osimCommon.cpp`; `Common/Test/testNCSpline.cpp` notes that the old
//! class was never a natural spline): an importer of `.osim` files must map that element to
//! [`Function::SimmSpline`]. [`Function::NaturalCubicSpline`] here is the genuine natural
//! spline (second derivative zero at both end knots), for files that mean one.
//!
//! Departures: none in values. Construction validates what OpenSim leaves to fail at run time
//! (unsorted or repeated knots, lengths, non-finite numbers) and returns a [`FunctionError`].

/// Knot spacings below this are raised to it (SIMM's `TINY_NUMBER`, `Common/SimmMacros.h`).
const TINY_SPACING: f64 = 1e-7;
/// An abscissa this close to an end knot evaluates at the knot (SIMM's `ROUNDOFF_ERROR`).
const END_KNOT_TOLERANCE: f64 = 2e-13;

/// A function's value and its first and second derivatives at one abscissa.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FunctionValue {
    /// f(x), in the unit of the output (m for a translation, rad for a rotation).
    pub value: f64,
    /// df/dx, output unit per unit of x.
    pub d1: f64,
    /// d2f/dx2, output unit per unit of x squared.
    pub d2: f64,
}

/// Why a function could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// x and y differ in length.
    #[error("{kind}: {x} x values but {y} y values (expected as many of each)")]
    LengthMismatch {
        /// The function kind, as OpenSim names it.
        kind: &'static str,
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// Fewer knots (or coefficients) than the kind needs.
    #[error("{kind}: {found} points given, at least {needed} needed")]
    TooFew {
        /// The function kind.
        kind: &'static str,
        /// Number given.
        found: usize,
        /// Minimum.
        needed: usize,
    },
    /// A number is NaN or infinite.
    #[error("{kind}: {what} {index} is not finite")]
    NotFinite {
        /// The function kind.
        kind: &'static str,
        /// Which list (`x`, `y`, `coefficient`, `scale`, ...).
        what: &'static str,
        /// 0-based index in that list.
        index: usize,
    },
    /// Knot `index` is not greater than knot `index - 1`.
    #[error("{kind}: x value {index} is not greater than the one before (x values must increase)")]
    NotIncreasing {
        /// The function kind.
        kind: &'static str,
        /// 0-based index of the offending knot.
        index: usize,
    },
}

/// A function of one coordinate. Build with the constructors, which validate; evaluate with
/// [`Function::eval`].
#[derive(Clone, Debug, PartialEq)]
pub enum Function {
    /// f(x) = value.
    Constant(f64),
    /// f(x) = slope x + intercept.
    Linear {
        /// Slope.
        slope: f64,
        /// Value at x = 0.
        intercept: f64,
    },
    /// Straight segments between knots.
    PiecewiseLinear(PiecewiseLinear),
    /// OpenSim's `SimmSpline` (module docs).
    SimmSpline(CubicSpline),
    /// A natural cubic spline (zero second derivative at both end knots).
    NaturalCubicSpline(CubicSpline),
    /// Polynomial with coefficients from the highest power down (OpenSim's order).
    Polynomial {
        /// c\[0\] x^(n-1) + ... + c\[n-1\].
        coefficients: Vec<f64>,
    },
    /// scale x inner(x).
    Multiplier {
        /// The factor.
        scale: f64,
        /// The wrapped function.
        inner: Box<Function>,
    },
}

/// Knots and slopes of a piecewise linear function.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseLinear {
    x: Vec<f64>,
    y: Vec<f64>,
    /// slope\[i\] on \[x_i, x_{i+1}\]; the last repeats the one before.
    slope: Vec<f64>,
}

impl PiecewiseLinear {
    /// The knots (x, y) as given to [`Function::piecewise_linear`] (a writer prints them back).
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.x, &self.y)
    }
}

/// Knots and per-knot cubic coefficients: on \[x_k, x_{k+1}\], with dx = x - x_k,
/// f = y_k + dx (b_k + dx (c_k + dx d_k)).
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl CubicSpline {
    /// The knots (x, y) the spline was built from (a writer prints them back).
    pub fn knots(&self) -> (&[f64], &[f64]) {
        (&self.x, &self.y)
    }
}

fn check_finite(kind: &'static str, what: &'static str, v: &[f64]) -> Result<(), FunctionError> {
    match v.iter().position(|a| !a.is_finite()) {
        Some(index) => Err(FunctionError::NotFinite { kind, what, index }),
        None => Ok(()),
    }
}

fn check_knots(
    kind: &'static str,
    x: &[f64],
    y: &[f64],
    needed: usize,
) -> Result<(), FunctionError> {
    if x.len() != y.len() {
        return Err(FunctionError::LengthMismatch {
            kind,
            x: x.len(),
            y: y.len(),
        });
    }
    if x.len() < needed {
        return Err(FunctionError::TooFew {
            kind,
            found: x.len(),
            needed,
        });
    }
    check_finite(kind, "x", x)?;
    check_finite(kind, "y", y)?;
    match (1..x.len()).find(|&i| !(x[i] > x[i - 1])) {
        Some(index) => Err(FunctionError::NotIncreasing { kind, index }),
        None => Ok(()),
    }
}

/// The interval k with x_k <= a <= x_{k+1}, for x_0 < a < x_{n-1}, found by the same bisection
/// SIMM uses (so that at an interior knot the same side is chosen as OpenSim's).
fn interval(x: &[f64], a: f64) -> usize {
    let n = x.len();
    if n < 3 {
        return 0;
    }
    let (mut lo, mut hi) = (0, n);
    loop {
        let k = (lo + hi) / 2;
        if a < x[k] {
            hi = k;
        } else if a > x[k + 1] {
            lo = k;
        } else {
            return k;
        }
    }
}

impl Function {
    /// A constant; errors if not finite.
    pub fn constant(value: f64) -> Result<Self, FunctionError> {
        check_finite("Constant", "value", &[value])?;
        Ok(Function::Constant(value))
    }

    /// slope x + intercept; errors if either is not finite.
    pub fn linear(slope: f64, intercept: f64) -> Result<Self, FunctionError> {
        check_finite("LinearFunction", "coefficient", &[slope, intercept])?;
        Ok(Function::Linear { slope, intercept })
    }

    /// Straight segments through (x_i, y_i); at least one knot, x increasing.
    pub fn piecewise_linear(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_knots("PiecewiseLinearFunction", x, y, 1)?;
        let n = x.len();
        let mut slope = vec![0.0; n];
        for i in 0..n.saturating_sub(1) {
            slope[i] = (y[i + 1] - y[i]) / (x[i + 1] - x[i]).max(TINY_SPACING);
        }
        if n > 1 {
            slope[n - 1] = slope[n - 2];
        }
        Ok(Function::PiecewiseLinear(PiecewiseLinear {
            x: x.to_vec(),
            y: y.to_vec(),
            slope,
        }))
    }

    /// OpenSim's `SimmSpline` through (x_i, y_i); at least two knots, x increasing.
    pub fn simm_spline(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_knots("SimmSpline", x, y, 2)?;
        Ok(Function::SimmSpline(fmm_spline(x, y)))
    }

    /// Natural cubic spline through (x_i, y_i); at least two knots, x increasing.
    pub fn natural_cubic_spline(x: &[f64], y: &[f64]) -> Result<Self, FunctionError> {
        check_knots("NaturalCubicSpline", x, y, 2)?;
        Ok(Function::NaturalCubicSpline(natural_spline(x, y)))
    }

    /// Polynomial, coefficients from the highest power down; at least one.
    pub fn polynomial(coefficients: &[f64]) -> Result<Self, FunctionError> {
        let kind = "PolynomialFunction";
        if coefficients.is_empty() {
            return Err(FunctionError::TooFew {
                kind,
                found: 0,
                needed: 1,
            });
        }
        check_finite(kind, "coefficient", coefficients)?;
        Ok(Function::Polynomial {
            coefficients: coefficients.to_vec(),
        })
    }

    /// scale x inner.
    pub fn multiplier(scale: f64, inner: Function) -> Result<Self, FunctionError> {
        check_finite("MultiplierFunction", "scale", &[scale])?;
        Ok(Function::Multiplier {
            scale,
            inner: Box::new(inner),
        })
    }

    /// Value and first and second derivatives at `x` (any finite x; outside the knots as the
    /// table in the module docs says).
    pub fn eval(&self, x: f64) -> FunctionValue {
        match self {
            Function::Constant(value) => FunctionValue {
                value: *value,
                d1: 0.0,
                d2: 0.0,
            },
            Function::Linear { slope, intercept } => FunctionValue {
                value: slope * x + intercept,
                d1: *slope,
                d2: 0.0,
            },
            Function::PiecewiseLinear(p) => p.eval(x),
            Function::SimmSpline(s) | Function::NaturalCubicSpline(s) => s.eval(x),
            Function::Polynomial { coefficients } => {
                // Horner's scheme for p, p' and p'' together (SimTK Function::Polynomial).
                let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
                for &c in coefficients {
                    ddp = ddp * x + 2.0 * dp;
                    dp = dp * x + p;
                    p = p * x + c;
                }
                FunctionValue {
                    value: p,
                    d1: dp,
                    d2: ddp,
                }
            }
            Function::Multiplier { scale, inner } => {
                let v = inner.eval(x);
                FunctionValue {
                    value: v.value * scale,
                    d1: v.d1 * scale,
                    d2: v.d2 * scale,
                }
            }
        }
    }
}

impl PiecewiseLinear {
    fn eval(&self, a: f64) -> FunctionValue {
        let (x, y, b) = (&self.x, &self.y, &self.slope);
        let n = x.len();
        let line = |k: usize, x0: f64| FunctionValue {
            value: y[k] + (a - x0) * b[k],
            d1: b[k],
            d2: 0.0,
        };
        if a < x[0] {
            return line(0, x[0]);
        }
        if a > x[n - 1] {
            return line(n - 1, x[n - 1]);
        }
        if (a - x[0]).abs() <= END_KNOT_TOLERANCE {
            return FunctionValue {
                value: y[0],
                d1: b[0],
                d2: 0.0,
            };
        }
        if (a - x[n - 1]).abs() <= END_KNOT_TOLERANCE {
            return FunctionValue {
                value: y[n - 1],
                d1: b[n - 1],
                d2: 0.0,
            };
        }
        let k = interval(x, a);
        line(k, x[k])
    }
}

impl CubicSpline {
    fn eval(&self, a: f64) -> FunctionValue {
        let (x, y, b, c, d) = (&self.x, &self.y, &self.b, &self.c, &self.d);
        let n = x.len();
        // Linear extrapolation with the end knot's slope.
        if a < x[0] {
            return FunctionValue {
                value: y[0] + (a - x[0]) * b[0],
                d1: b[0],
                d2: 0.0,
            };
        }
        if a > x[n - 1] {
            let l = n - 1;
            return FunctionValue {
                value: y[l] + (a - x[l]) * b[l],
                d1: b[l],
                d2: 0.0,
            };
        }
        for end in [0, n - 1] {
            if (a - x[end]).abs() <= END_KNOT_TOLERANCE {
                return FunctionValue {
                    value: y[end],
                    d1: b[end],
                    d2: 2.0 * c[end],
                };
            }
        }
        let k = interval(x, a);
        let dx = a - x[k];
        FunctionValue {
            value: y[k] + dx * (b[k] + dx * (c[k] + dx * d[k])),
            d1: b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k]),
            d2: 2.0 * c[k] + 6.0 * dx * d[k],
        }
    }
}

/// Forsythe, Malcolm & Moler's `spline` (1977, Sec. 4.4), as SIMM and OpenSim's `SimmSpline`
/// compute it: a tridiagonal system in sigma_i = s''(x_i)/6, with end rows -h sigma_0 + h
/// sigma_1 = h^3 Delta^(3)_0 (third divided differences of the four end knots) when n >= 4,
/// solved by elimination without pivoting; then b, c, d of each cubic piece. The operation order
/// follows SIMM's so that values agree with OpenSim's to rounding.
fn fmm_spline(x: &[f64], y: &[f64]) -> CubicSpline {
    let n = x.len();
    let h = |i: usize| (x[i + 1] - x[i]).max(TINY_SPACING);
    if n == 2 {
        let slope = (y[1] - y[0]) / h(0);
        return CubicSpline {
            x: x.to_vec(),
            y: y.to_vec(),
            b: vec![slope; 2],
            c: vec![0.0; 2],
            d: vec![0.0; 2],
        };
    }
    let (l, m) = (n - 1, n - 2);
    // diag: the diagonal; off: the off-diagonal (the spacings h_i); rhs: the right-hand side
    // (first differences of the slopes).
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let mut off = vec![0.0; n];
    off[0] = h(0);
    rhs[1] = (y[1] - y[0]) / off[0];
    for i in 1..l {
        off[i] = h(i);
        diag[i] = 2.0 * (off[i - 1] + off[i]);
        rhs[i + 1] = (y[i + 1] - y[i]) / off[i];
        rhs[i] = rhs[i + 1] - rhs[i];
    }
    diag[0] = -off[0];
    diag[l] = -off[m];
    rhs[0] = 0.0;
    rhs[l] = 0.0;
    if n > 3 {
        let span = |i: usize, j: usize| (x[j] - x[i]).max(TINY_SPACING);
        let start = rhs[2] / span(1, 3) - rhs[1] / span(0, 2);
        let end = rhs[m] / span(n - 3, l) - rhs[n - 3] / span(n - 4, m);
        rhs[0] = start * off[0] * off[0] / span(0, 3);
        rhs[l] = -end * off[m] * off[m] / span(n - 4, l);
    }
    for i in 1..n {
        let t = off[i - 1] / diag[i - 1];
        diag[i] -= t * off[i - 1];
        rhs[i] -= t * rhs[i - 1];
    }
    // Back substitution: rhs becomes sigma.
    rhs[l] /= diag[l];
    for i in (0..l).rev() {
        rhs[i] = (rhs[i] - off[i] * rhs[i + 1]) / diag[i];
    }
    let sigma = rhs;
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    b[l] = (y[l] - y[m]) / off[m] + off[m] * (sigma[m] + 2.0 * sigma[l]);
    for i in 0..l {
        b[i] = (y[i + 1] - y[i]) / off[i] - off[i] * (sigma[i + 1] + 2.0 * sigma[i]);
        d[i] = (sigma[i + 1] - sigma[i]) / off[i];
        c[i] = 3.0 * sigma[i];
    }
    c[l] = 3.0 * sigma[l];
    d[l] = d[m];
    CubicSpline {
        x: x.to_vec(),
        y: y.to_vec(),
        b,
        c,
        d,
    }
}

/// The natural cubic spline (Burden & Faires, *Numerical Analysis*, 9th ed., Alg. 3.4): second
/// derivatives M_i with M_0 = M_{n-1} = 0 from the tridiagonal system
/// h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (delta_i - delta_{i-1}), solved by
/// the Thomas algorithm (diagonally dominant, no pivoting needed).
fn natural_spline(x: &[f64], y: &[f64]) -> CubicSpline {
    let n = x.len();
    let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
    let delta: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    let mut m2 = vec![0.0; n];
    if n > 2 {
        // Unknowns M_1..M_{n-2}; forward sweep.
        let k = n - 2;
        let mut cp = vec![0.0; k];
        let mut dp = vec![0.0; k];
        for j in 0..k {
            let i = j + 1;
            let diag = 2.0 * (h[i - 1] + h[i]);
            let r = 6.0 * (delta[i] - delta[i - 1]);
            let (lower, prev_c, prev_d) = if j == 0 {
                (0.0, 0.0, 0.0)
            } else {
                (h[i - 1], cp[j - 1], dp[j - 1])
            };
            let den = diag - lower * prev_c;
            cp[j] = h[i] / den;
            dp[j] = (r - lower * prev_d) / den;
        }
        for j in (0..k).rev() {
            // m2[n-1] = 0 closes the last row.
            m2[j + 1] = dp[j] - cp[j] * m2[j + 2];
        }
    }
    let mut b = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 0..n - 1 {
        b[i] = delta[i] - h[i] * (2.0 * m2[i] + m2[i + 1]) / 6.0;
        c[i] = m2[i] / 2.0;
        d[i] = (m2[i + 1] - m2[i]) / (6.0 * h[i]);
    }
    let l = n - 1;
    // Slope at the last knot from the last piece; curvature zero there.
    b[l] = delta[l - 1] + h[l - 1] * (m2[l - 1] + 2.0 * m2[l]) / 6.0;
    c[l] = 0.0;
    d[l] = 0.0;
    CubicSpline {
        x: x.to_vec(),
        y: y.to_vec(),
        b,
        c,
        d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn construction_errors_are_typed() {
        assert_eq!(
            Function::simm_spline(&[0.0, 1.0], &[0.0]),
            Err(FunctionError::LengthMismatch {
                kind: "SimmSpline",
                x: 2,
                y: 1
            })
        );
        assert_eq!(
            Function::simm_spline(&[0.0], &[0.0]),
            Err(FunctionError::TooFew {
                kind: "SimmSpline",
                found: 1,
                needed: 2
            })
        );
        assert_eq!(
            Function::natural_cubic_spline(&[0.0, 1.0, 1.0], &[0.0, 1.0, 2.0]),
            Err(FunctionError::NotIncreasing {
                kind: "NaturalCubicSpline",
                index: 2
            })
        );
        assert_eq!(
            Function::piecewise_linear(&[0.0, f64::NAN], &[0.0, 1.0]),
            Err(FunctionError::NotFinite {
                kind: "PiecewiseLinearFunction",
                what: "x",
                index: 1
            })
        );
        assert_eq!(
            Function::polynomial(&[]),
            Err(FunctionError::TooFew {
                kind: "PolynomialFunction",
                found: 0,
                needed: 1
            })
        );
        assert!(Function::multiplier(f64::INFINITY, Function::Constant(1.0)).is_err());
        assert!(Function::linear(1.0, f64::NAN).is_err());
    }

    #[test]
    fn simm_spline_reproduces_a_cubic_exactly() {
        // The FMM end conditions match the end cubics' third derivatives, so a cubic is
        // reproduced exactly (a natural spline would not reproduce it).
        let f = |x: f64| 0.5 * x * x * x - x * x + 0.25 * x - 3.0;
        let x = [-1.0, -0.4, 0.3, 0.9, 1.7, 2.0];
        let y: Vec<f64> = x.iter().map(|&a| f(a)).collect();
        let s = Function::simm_spline(&x, &y).unwrap();
        for a in [-0.9, -0.1, 0.31, 1.0, 1.99] {
            let v = s.eval(a);
            assert!(close(v.value, f(a), 1e-12), "{a}: {} vs {}", v.value, f(a));
            assert!(close(v.d1, 1.5 * a * a - 2.0 * a + 0.25, 1e-11));
            assert!(close(v.d2, 3.0 * a - 2.0, 1e-10));
        }
        // Linear outside, with the end slope.
        let end = s.eval(2.0);
        let out = s.eval(2.5);
        assert!(close(out.value, end.value + 0.5 * end.d1, 1e-14));
        assert_eq!(out.d2, 0.0);
    }

    #[test]
    fn two_knot_simm_spline_is_the_line() {
        let s = Function::simm_spline(&[1.0, 3.0], &[2.0, 6.0]).unwrap();
        for a in [-1.0, 1.0, 2.2, 3.0, 5.0] {
            let v = s.eval(a);
            assert!(close(v.value, 2.0 * a, 1e-15));
            assert_eq!((v.d1, v.d2), (2.0, 0.0));
        }
    }

    #[test]
    fn natural_spline_has_zero_end_curvature_and_interpolates() {
        let x = [0.0, 0.5, 1.2, 2.0, 3.1];
        let y = [1.0, -0.3, 0.4, 2.0, 1.5];
        let s = Function::natural_cubic_spline(&x, &y).unwrap();
        assert!(s.eval(0.0).d2.abs() < 1e-12);
        assert!(s.eval(3.1 - 1e-12).d2.abs() < 1e-9);
        for (a, b) in x.iter().zip(y) {
            assert!(close(s.eval(*a).value, b, 1e-13));
        }
        // C2 across an interior knot.
        let (lo, hi) = (s.eval(1.2 - 1e-9), s.eval(1.2 + 1e-9));
        assert!((lo.d1 - hi.d1).abs() < 1e-7 && (lo.d2 - hi.d2).abs() < 1e-6);
        // Three knots, symmetric data: the middle slope is zero.
        let t = Function::natural_cubic_spline(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.0]).unwrap();
        assert!(t.eval(1.0).d1.abs() < 1e-15);
        // M_1 = 6 (delta_1 - delta_0) / (2 (h0 + h1)) = 6 (-2) / 4 = -3.
        assert!(close(t.eval(1.0).d2, -3.0, 1e-14));
    }

    #[test]
    fn polynomial_and_multiplier_derivatives() {
        // 2x^3 - x + 4
        let p = Function::polynomial(&[2.0, 0.0, -1.0, 4.0]).unwrap();
        let v = p.eval(1.5);
        assert_eq!(v.value, 2.0 * 3.375 - 1.5 + 4.0);
        assert_eq!(v.d1, 6.0 * 2.25 - 1.0);
        assert_eq!(v.d2, 12.0 * 1.5);
        let m = Function::multiplier(-2.0, p).unwrap().eval(1.5);
        assert_eq!(
            (m.value, m.d1, m.d2),
            (-2.0 * v.value, -2.0 * v.d1, -2.0 * v.d2)
        );
    }

    #[test]
    fn piecewise_linear_extrapolates_with_end_slopes() {
        let f = Function::piecewise_linear(&[0.0, 1.0, 3.0], &[0.0, 2.0, 1.0]).unwrap();
        assert_eq!(
            f.eval(-1.0),
            FunctionValue {
                value: -2.0,
                d1: 2.0,
                d2: 0.0
            }
        );
        assert_eq!(
            f.eval(2.0),
            FunctionValue {
                value: 1.5,
                d1: -0.5,
                d2: 0.0
            }
        );
        assert_eq!(
            f.eval(5.0),
            FunctionValue {
                value: 0.0,
                d1: -0.5,
                d2: 0.0
            }
        );
        let one = Function::piecewise_linear(&[1.0], &[4.0]).unwrap();
        assert_eq!(one.eval(-3.0).value, 4.0);
    }
}
