//! Distributions of a cohort's variables, each sampled by inversion from one standard normal
//! deviate `z` (so that a Gaussian copula can correlate them, [`super::sampling`]), and the
//! standard normal functions they need.
//!
//! | distribution | parameters (SI of the variable) | draw from `z` (u = Phi(z)) |
//! |---|---|---|
//! | `Normal` | `mean`, `sd` > 0 | `mean + sd z` |
//! | `LogNormal` | `mu`, `sigma` > 0: mean and SD of **ln X** (X = exp(N(mu, sigma^2)); E X = exp(mu + sigma^2/2)) | `exp(mu + sigma z)` |
//! | `Uniform` | `low` < `high` | `low + (high - low) u` |
//!
//! Each may be **truncated** to `[low, high]` (either bound optional): the draw is then the
//! inverse of the truncated CDF, `F^-1(F(a) + u (F(b) - F(a)))`, exact and without rejection.
//! For the normal and log-normal this is done on the standard normal scale with
//! `alpha = (a - mean)/sd` (or `(ln a - mu)/sigma`); when `alpha >= 0` it uses the upper tail
//! `Q(t) = Phi(-t)` instead of `Phi`, so that a truncation far in the upper tail keeps its
//! precision (Robert 1995, "Simulation of truncated normal variables", Stat. Comput. 5:121-125,
//! discusses the same loss of precision; inversion on the tail it avoids). A truncated uniform
//! is the uniform on the intersection.
//!
//! Standard normal functions:
//! - [`normal_quantile`] `Phi^-1(p)`: M. J. Wichura, "Algorithm AS 241: The percentage points
//!   of the normal distribution", Appl. Statist. 37(3):477-484, 1988, PPND16: three rational
//!   approximations, relative accuracy about 1e-16 (the published coefficients, as in CPython's
//!   `statistics.NormalDist.inv_cdf`).
//! - [`normal_cdf`] `Phi(x) = erfc(-x / sqrt 2) / 2` with `erfc` from the `libm` crate (the
//!   musl/FreeBSD msun implementation, error below 1 ulp), exact in both tails.

/// Why a distribution's parameters are refused (the study file's reader adds the position).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DistributionError {
    /// A parameter is NaN or infinite.
    #[error("{parameter} = {value} is not a finite number")]
    NotFinite { parameter: &'static str, value: f64 },
    /// A scale (`sd`, `sigma`) is not positive.
    #[error("{parameter} = {value} must be > 0")]
    NonPositiveScale { parameter: &'static str, value: f64 },
    /// `low >= high` for a uniform, a truncation, or a validity range.
    #[error("the range [{low}, {high}] is empty: low must be below high")]
    EmptyRange { low: f64, high: f64 },
    /// The truncation leaves (numerically) no probability.
    #[error("the truncation [{low}, {high}] has probability {probability:e} under the distribution: nothing can be drawn")]
    EmptyTruncation {
        low: f64,
        high: f64,
        probability: f64,
    },
    /// Proportions of a discrete group: negative, none, or not summing to 1.
    #[error("group proportions must be >= 0 and sum to 1 (within 1e-9): {reason}")]
    Proportions { reason: String },
}

/// One continuous distribution before truncation (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// N(mean, sd^2).
    Normal { mean: f64, sd: f64 },
    /// exp(N(mu, sigma^2)): `mu` and `sigma` are the mean and SD of ln X.
    LogNormal { mu: f64, sigma: f64 },
    /// U[low, high).
    Uniform { low: f64, high: f64 },
}

/// Optional bounds of a truncation, in the variable's units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bounds {
    /// Lower bound, if any.
    pub low: Option<f64>,
    /// Upper bound, if any.
    pub high: Option<f64>,
}

/// A checked continuous distribution: a [`Shape`], possibly truncated. Built only by
/// [`Continuous::new`], so its parameters are valid and its truncation non-empty.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Continuous {
    shape: Shape,
    /// For the normal shapes: the truncation on the standard normal scale and the upper-tail
    /// flag; for the uniform: the (intersected) range.
    kernel: Kernel,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kernel {
    /// Untruncated normal or log-normal.
    Plain,
    /// Standard normal truncated to [alpha, beta]: `t = Phi^-1(pa + u (pb - pa))`, or with
    /// `upper` the same on `Q = 1 - Phi` with `t = -Q^-1(...)`.
    Truncated { pa: f64, pb: f64, upper: bool },
    /// Uniform on [low, high).
    Uniform { low: f64, high: f64 },
}

impl Continuous {
    /// Checks `shape` and `bounds` (finite parameters, positive scales, non-empty ranges).
    pub fn new(shape: Shape, bounds: Bounds) -> Result<Continuous, DistributionError> {
        let finite = |parameter: &'static str, value: f64| {
            if value.is_finite() {
                Ok(value)
            } else {
                Err(DistributionError::NotFinite { parameter, value })
            }
        };
        let positive = |parameter: &'static str, value: f64| {
            finite(parameter, value)?;
            if value > 0.0 {
                Ok(value)
            } else {
                Err(DistributionError::NonPositiveScale { parameter, value })
            }
        };
        let low = bounds.low.map(|v| finite("low bound", v)).transpose()?;
        let high = bounds.high.map(|v| finite("high bound", v)).transpose()?;
        if let (Some(l), Some(h)) = (low, high) {
            if !(l < h) {
                return Err(DistributionError::EmptyRange { low: l, high: h });
            }
        }
        let standard = |location: f64, scale: f64, transform: fn(f64) -> f64| {
            // Bounds on the standard normal scale; a log-normal bound <= 0 is no bound.
            let to_z = |b: f64| (transform(b) - location) / scale;
            let alpha = low.map_or(f64::NEG_INFINITY, to_z);
            let beta = high.map_or(f64::INFINITY, to_z);
            truncated_kernel(alpha, beta, low, high)
        };
        let kernel = match shape {
            Shape::Normal { mean, sd } => {
                finite("mean", mean)?;
                positive("sd", sd)?;
                standard(mean, sd, |b| b)?
            }
            Shape::LogNormal { mu, sigma } => {
                finite("mu", mu)?;
                positive("sigma", sigma)?;
                standard(
                    mu,
                    sigma,
                    |b| if b > 0.0 { b.ln() } else { f64::NEG_INFINITY },
                )?
            }
            Shape::Uniform { low: a, high: b } => {
                finite("low", a)?;
                finite("high", b)?;
                if !(a < b) {
                    return Err(DistributionError::EmptyRange { low: a, high: b });
                }
                let (l, h) = (low.map_or(a, |l| l.max(a)), high.map_or(b, |h| h.min(b)));
                if !(l < h) {
                    return Err(DistributionError::EmptyTruncation {
                        low: l,
                        high: h,
                        probability: 0.0,
                    });
                }
                Kernel::Uniform { low: l, high: h }
            }
        };
        Ok(Continuous { shape, kernel })
    }

    /// The untruncated shape.
    pub fn shape(&self) -> Shape {
        self.shape
    }

    /// The value for standard normal deviate `z` (module docs): `z` is the copula's output, or
    /// an independent deviate. Monotone non-decreasing in `z`.
    pub fn from_normal(&self, z: f64) -> f64 {
        match (self.shape, self.kernel) {
            (_, Kernel::Uniform { low, high }) => low + (high - low) * normal_cdf(z),
            (Shape::Normal { mean, sd }, k) => mean + sd * standard_value(k, z),
            (Shape::LogNormal { mu, sigma }, k) => (mu + sigma * standard_value(k, z)).exp(),
            (Shape::Uniform { low, high }, _) => low + (high - low) * normal_cdf(z),
        }
    }
}

fn truncated_kernel(
    alpha: f64,
    beta: f64,
    low: Option<f64>,
    high: Option<f64>,
) -> Result<Kernel, DistributionError> {
    if alpha == f64::NEG_INFINITY && beta == f64::INFINITY {
        return Ok(Kernel::Plain);
    }
    let upper = alpha >= 0.0;
    let (pa, pb) = if upper {
        (normal_cdf(-alpha), normal_cdf(-beta))
    } else {
        (normal_cdf(alpha), normal_cdf(beta))
    };
    let probability = (pb - pa).abs();
    // Below this the inversion has too few distinct values to be a distribution.
    if !(probability > 1e-300) || probability < pa.abs().max(pb.abs()) * 1e-12 {
        return Err(DistributionError::EmptyTruncation {
            low: low.unwrap_or(f64::NEG_INFINITY),
            high: high.unwrap_or(f64::INFINITY),
            probability,
        });
    }
    Ok(Kernel::Truncated { pa, pb, upper })
}

/// The standard normal value of a normal-type kernel for deviate `z`.
fn standard_value(kernel: Kernel, z: f64) -> f64 {
    match kernel {
        Kernel::Plain | Kernel::Uniform { .. } => z,
        Kernel::Truncated { pa, pb, upper } => {
            let u = normal_cdf(z);
            let p = pa + u * (pb - pa);
            // p stays inside [min, max] of (pa, pb) up to rounding; the quantile of an endpoint
            // is the bound itself.
            let t = normal_quantile(p.clamp(pa.min(pb), pa.max(pb)));
            if upper {
                -t
            } else {
                t
            }
        }
    }
}

/// A discrete group variable (age group, sex): category `k` with proportion `p_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    /// Cumulative proportions, the last exactly 1.
    cumulative: Vec<f64>,
}

impl Discrete {
    /// Proportions in category order: each finite and >= 0, at least one > 0, summing to 1
    /// within 1e-9 (then renormalised exactly).
    pub fn new(proportions: &[f64]) -> Result<Discrete, DistributionError> {
        let bad = |reason: String| Err(DistributionError::Proportions { reason });
        if proportions.is_empty() {
            return bad("no categories".into());
        }
        if let Some((k, p)) = proportions
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.is_finite() && **p >= 0.0))
        {
            return bad(format!("category {k} has proportion {p}"));
        }
        let sum: f64 = proportions.iter().sum();
        if !((sum - 1.0).abs() <= 1e-9) {
            return bad(format!("they sum to {sum}"));
        }
        let mut acc = 0.0;
        let mut cumulative: Vec<f64> = proportions
            .iter()
            .map(|p| {
                acc += p / sum;
                acc
            })
            .collect();
        if let Some(last) = cumulative.last_mut() {
            *last = 1.0;
        }
        Ok(Discrete { cumulative })
    }

    /// The number of categories.
    pub fn len(&self) -> usize {
        self.cumulative.len()
    }

    /// Whether there are no categories (never true for a checked group).
    pub fn is_empty(&self) -> bool {
        self.cumulative.is_empty()
    }

    /// The category of uniform `u` in [0, 1): the first `k` with `u < P(X <= k)`; a category of
    /// proportion 0 is never drawn.
    pub fn category(&self, u: f64) -> usize {
        self.cumulative
            .iter()
            .position(|&c| u < c)
            .unwrap_or(self.cumulative.len() - 1)
    }
}

/// Standard normal CDF `Phi(x) = erfc(-x / sqrt 2) / 2` (module docs); 0 and 1 at the infinities.
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Standard normal quantile `Phi^-1(p)`, Wichura (1988) AS 241 PPND16, for `p` in (0, 1);
/// `-inf` at 0, `+inf` at 1, NaN outside [0, 1] or for NaN. The coefficients are printed as
/// published (20 significant digits, hash sums 55.8831928806149014439,
/// 49.33206503301610289036, 47.52583317549289671629), not rounded to f64 by hand.
pub fn normal_quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        return f64::NAN;
    }
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    if p == 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        // Central region, |q| <= 0.425.
        let r = 0.180625 - q * q;
        return horner(&CENTRAL_NUM, r) * q / horner(&CENTRAL_DEN, r);
    }
    let tail = if q <= 0.0 { p } else { 1.0 - p };
    let r = (-tail.ln()).sqrt();
    let x = if r <= 5.0 {
        // Intermediate region.
        let r = r - 1.6;
        horner(&MIDDLE_NUM, r) / horner(&MIDDLE_DEN, r)
    } else {
        // Far tail, p or 1 - p below exp(-25).
        let r = r - 5.0;
        horner(&TAIL_NUM, r) / horner(&TAIL_DEN, r)
    };
    if q < 0.0 {
        -x
    } else {
        x
    }
}

/// sum c_i r^(n-1-i) by Horner's rule, highest power first: ((c0 r + c1) r + c2) ..., the
/// same operations in the same order as the nested form AS241 prints.
fn horner(c: &[f64; 8], r: f64) -> f64 {
    c[1..].iter().fold(c[0], |acc, &ci| acc * r + ci)
}

/// AS241 coefficients, central region, numerator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const CENTRAL_NUM: [f64; 8] = [
    2.5090809287301226727e+3,
    3.3430575583588128105e+4,
    6.7265770927008700853e+4,
    4.5921953931549871457e+4,
    1.3731693765509461125e+4,
    1.9715909503065514427e+3,
    1.3314166789178437745e+2,
    3.3871328727963666080e+0,
];
/// AS241 coefficients, central region, denominator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const CENTRAL_DEN: [f64; 8] = [
    5.2264952788528545610e+3,
    2.8729085735721942674e+4,
    3.9307895800092710610e+4,
    2.1213794301586595867e+4,
    5.3941960214247511077e+3,
    6.8718700749205790830e+2,
    4.2313330701600911252e+1,
    1.0,
];
/// AS241 coefficients, intermediate region, numerator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const MIDDLE_NUM: [f64; 8] = [
    7.74545014278341407640e-4,
    2.27238449892691845833e-2,
    2.41780725177450611770e-1,
    1.27045825245236838258e+0,
    3.64784832476320460504e+0,
    5.76949722146069140550e+0,
    4.63033784615654529590e+0,
    1.42343711074968357734e+0,
];
/// AS241 coefficients, intermediate region, denominator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const MIDDLE_DEN: [f64; 8] = [
    1.05075007164441684324e-9,
    5.47593808499534494600e-4,
    1.51986665636164571966e-2,
    1.48103976427480074590e-1,
    6.89767334985100004550e-1,
    1.67638483018380384940e+0,
    2.05319162663775882187e+0,
    1.0,
];
/// AS241 coefficients, far tail, numerator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const TAIL_NUM: [f64; 8] = [
    2.01033439929228813265e-7,
    2.71155556874348757815e-5,
    1.24266094738807843860e-3,
    2.65321895265761230930e-2,
    2.96560571828504891230e-1,
    1.78482653991729133580e+0,
    5.46378491116411436990e+0,
    6.65790464350110377720e+0,
];
/// AS241 coefficients, far tail, denominator, highest power first.
#[allow(clippy::excessive_precision)] // AS241 prints 20 digits; kept as published
const TAIL_DEN: [f64; 8] = [
    2.04426310338993978564e-15,
    1.42151175831644588870e-7,
    1.84631831751005468180e-5,
    7.86869131145613259100e-4,
    1.48753612908506148525e-2,
    1.36929880922735805310e-1,
    5.99832206555887937690e-1,
    1.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantile_inverts_the_cdf_to_1e_15_and_hits_known_values() {
        // Known quantiles (Abramowitz & Stegun 26.2, Table 26.5 to the digits printed there).
        assert_eq!(normal_quantile(0.5), 0.0);
        assert!((normal_quantile(0.975) - 1.959_963_984_540_054).abs() < 1e-15);
        assert!((normal_quantile(0.841_344_746_068_542_9) - 1.0).abs() < 1e-14);
        assert!((normal_quantile(1e-10) + 6.361_340_902_404_056).abs() < 1e-13);
        for i in 1..2000 {
            let p = i as f64 / 2000.0;
            let x = normal_quantile(p);
            assert!(
                ((normal_cdf(x) - p) / p).abs() < 4e-15,
                "p={p}: {}",
                (normal_cdf(x) - p) / p
            );
        }
        // Deep tails, through all three regions.
        for p in [1e-300, 1e-100, 1e-20, 1e-12, 1e-6, 0.01, 0.07] {
            // The error in x implied by the CDF's residual: dx = (Phi(x) - p) / phi(x).
            let x = normal_quantile(p);
            let density = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
            let dx = (normal_cdf(x) - p) / density;
            assert!((dx / x).abs() < 1e-15, "p={p}: x={x} dx={dx}");
        }
        // Symmetry, exact where 1 - p is exact.
        for p in [0.25, 0.125, 0.0625, 2f64.powi(-20), 2f64.powi(-40)] {
            assert_eq!(normal_quantile(1.0 - p), -normal_quantile(p), "{p}");
        }
        assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
        assert_eq!(normal_quantile(1.0), f64::INFINITY);
        assert!(normal_quantile(-0.1).is_nan() && normal_quantile(f64::NAN).is_nan());
    }

    #[test]
    fn draws_by_inversion_are_the_closed_forms() {
        let n = Continuous::new(Shape::Normal { mean: 3.0, sd: 2.0 }, Bounds::default()).unwrap();
        assert_eq!(n.from_normal(1.5), 6.0);
        let l = Continuous::new(
            Shape::LogNormal {
                mu: 0.1,
                sigma: 0.2,
            },
            Bounds::default(),
        )
        .unwrap();
        assert_eq!(l.from_normal(-1.0), (0.1f64 - 0.2).exp());
        let u = Continuous::new(
            Shape::Uniform {
                low: 2.0,
                high: 4.0,
            },
            Bounds::default(),
        )
        .unwrap();
        assert_eq!(u.from_normal(0.0), 3.0);
        // Truncating a uniform intersects the ranges.
        let ut = Continuous::new(
            Shape::Uniform {
                low: 2.0,
                high: 4.0,
            },
            Bounds {
                low: Some(3.0),
                high: None,
            },
        )
        .unwrap();
        assert_eq!(ut.from_normal(0.0), 3.5);
        // A truncated normal's median is the median of the truncated CDF: for [0, inf) it is
        // Phi^-1(3/4); far in the upper tail the draw stays inside the bounds.
        let half = Continuous::new(
            Shape::Normal { mean: 0.0, sd: 1.0 },
            Bounds {
                low: Some(0.0),
                high: None,
            },
        )
        .unwrap();
        assert!((half.from_normal(0.0) - normal_quantile(0.75)).abs() < 1e-15);
        let tail = Continuous::new(
            Shape::Normal { mean: 0.0, sd: 1.0 },
            Bounds {
                low: Some(9.0),
                high: Some(9.5),
            },
        )
        .unwrap();
        for z in [-40.0, -3.0, 0.0, 3.0, 40.0] {
            let x = tail.from_normal(z);
            assert!((9.0..=9.5).contains(&x), "{z}: {x}");
        }
        assert!(tail.from_normal(0.0) > 9.0 && tail.from_normal(0.0) < 9.1);
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let none = Bounds::default();
        assert_eq!(
            Continuous::new(Shape::Normal { mean: 0.0, sd: 0.0 }, none),
            Err(DistributionError::NonPositiveScale {
                parameter: "sd",
                value: 0.0
            })
        );
        assert!(matches!(
            Continuous::new(
                Shape::LogNormal {
                    mu: f64::NAN,
                    sigma: 1.0
                },
                none
            ),
            Err(DistributionError::NotFinite {
                parameter: "mu",
                ..
            })
        ));
        assert_eq!(
            Continuous::new(
                Shape::Uniform {
                    low: 1.0,
                    high: 1.0
                },
                none
            ),
            Err(DistributionError::EmptyRange {
                low: 1.0,
                high: 1.0
            })
        );
        assert!(matches!(
            Continuous::new(
                Shape::Normal { mean: 0.0, sd: 1.0 },
                Bounds {
                    low: Some(2.0),
                    high: Some(1.0)
                }
            ),
            Err(DistributionError::EmptyRange { .. })
        ));
        assert!(matches!(
            Continuous::new(
                Shape::Normal { mean: 0.0, sd: 1.0 },
                Bounds {
                    low: Some(40.0),
                    high: Some(41.0)
                }
            ),
            Err(DistributionError::EmptyTruncation { .. })
        ));
        assert!(matches!(
            Continuous::new(
                Shape::LogNormal {
                    mu: 0.0,
                    sigma: 1.0
                },
                Bounds {
                    low: None,
                    high: Some(-1.0)
                }
            ),
            Err(DistributionError::EmptyTruncation { .. })
        ));
        for bad in [
            &[][..],
            &[0.5, 0.4],
            &[1.2, -0.2],
            &[f64::NAN, 1.0],
            &[0.0, 0.0],
        ] {
            assert!(
                matches!(
                    Discrete::new(bad),
                    Err(DistributionError::Proportions { .. })
                ),
                "{bad:?}"
            );
        }
    }

    #[test]
    fn discrete_categories_follow_the_cumulative_proportions() {
        let g = Discrete::new(&[0.25, 0.0, 0.75]).unwrap();
        assert_eq!(g.len(), 3);
        assert_eq!(g.category(0.0), 0);
        assert_eq!(g.category(0.2499), 0);
        assert_eq!(g.category(0.25), 2);
        assert_eq!(g.category(0.999_999), 2);
    }
}
