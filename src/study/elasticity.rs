//! Local elasticities `e = d ln(y) / d ln(p)` by central differences in log space, with the step
//! halved until two successive estimates agree.
//!
//! For parameter `p > 0` and output `y(p) > 0`, with a relative step `h` (a step of `h` in
//! `ln p`):
//!
//! ```text
//! E(h) = [ln y(p e^h) - ln y(p e^-h)] / (2 h)
//! ```
//!
//! the central difference of `ln y` against `ln p`, whose error is `O(h^2)` (e.g. J. Nocedal and
//! S. J. Wright, *Numerical Optimization*, 2nd ed., 2006, Eq. (8.7)). A power law `y = c p^k`
//! gives `E(h) = k` for every `h`; `y = exp(p)` gives `E(h) = p sinh(h)/h -> p`.
//!
//! Convergence (Richardson's idea of comparing successive step sizes; L. F. Richardson, Phil.
//! Trans. R. Soc. A 210:307-357, 1911): starting from `initial_step`, the step is halved until
//! `|E(h/2) - E(h)| <= tolerance max(1, |E(h/2)|)`; the result is `E(h/2)` with that step, the
//! difference reported beside it. When `max_halvings` halvings do not get there the result is
//! [`ElasticityError::NotConverged`] naming the parameter, with the last two estimates: with a
//! simulation inside, this is the sign that the step has met the integrator's tolerance.
//!
//! The model is a closure over the whole parameter vector, so several parameters share it; it
//! may fail with its own error type `E`, which is passed through with the parameter's name.

/// Step control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steps {
    /// First relative step `h` (a step in ln p), > 0: 0.05 is a 5 % change.
    pub initial_step: f64,
    /// Agreement asked of two successive estimates, relative to `max(1, |E|)`.
    pub tolerance: f64,
    /// Halvings tried before giving up (each costs two model evaluations).
    pub max_halvings: u32,
}

impl Default for Steps {
    fn default() -> Steps {
        Steps {
            initial_step: 0.05,
            tolerance: 1e-4,
            max_halvings: 12,
        }
    }
}

/// One converged elasticity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elasticity {
    /// `d ln y / d ln p` (dimensionless).
    pub value: f64,
    /// The relative step `h` of the accepted estimate.
    pub step: f64,
    /// `|E(h) - E(2h)|`, the agreement reached.
    pub difference: f64,
    /// Model evaluations spent on this parameter.
    pub evaluations: u32,
}

/// Why an elasticity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ElasticityError<E> {
    /// The step settings are out of range.
    #[error("elasticity steps: {reason}")]
    Steps { reason: String },
    /// The names and values differ in length.
    #[error("{names} parameter names for {values} values")]
    Length { names: usize, values: usize },
    /// A log-derivative needs a positive parameter.
    #[error("parameter {parameter} = {value}: an elasticity needs a positive, finite parameter")]
    NonPositiveParameter { parameter: String, value: f64 },
    /// A log-derivative needs a positive output.
    #[error("with {parameter} = {at}, the output is {value}: an elasticity needs a positive, finite output")]
    NonPositiveOutput {
        parameter: String,
        at: f64,
        value: f64,
    },
    /// The model failed.
    #[error("with {parameter} = {at}: {source}")]
    Model {
        parameter: String,
        at: f64,
        source: E,
    },
    /// The estimates did not settle within the halvings allowed.
    #[error("the elasticity to {parameter} did not converge: {previous} at step {}, {last} at step {step}, after {halvings} halvings (tolerance {tolerance})", step * 2.0)]
    NotConverged {
        parameter: String,
        previous: f64,
        last: f64,
        step: f64,
        halvings: u32,
        tolerance: f64,
    },
}

/// The elasticity of `model` to each parameter `k` at `values`, one at a time (module docs).
pub fn elasticities<E, F>(
    names: &[&str],
    values: &[f64],
    steps: &Steps,
    mut model: F,
) -> Result<Vec<Elasticity>, ElasticityError<E>>
where
    F: FnMut(&[f64]) -> Result<f64, E>,
{
    check_inputs(names, values, steps)?;
    let mut x = values.to_vec();
    let mut out = Vec::with_capacity(values.len());
    for (k, &name) in names.iter().enumerate() {
        let probe = Probe {
            name,
            k,
            p: values[k],
        };
        let e = one_parameter(&probe, steps, &mut x, &mut model);
        x[k] = values[k];
        out.push(e?);
    }
    Ok(out)
}

/// The step settings and the lengths, before any model run.
fn check_inputs<E>(
    names: &[&str],
    values: &[f64],
    steps: &Steps,
) -> Result<(), ElasticityError<E>> {
    if !(steps.initial_step > 0.0 && steps.initial_step.is_finite()) {
        return Err(ElasticityError::Steps {
            reason: format!("initial step {} must be > 0", steps.initial_step),
        });
    }
    if !(steps.tolerance > 0.0 && steps.tolerance.is_finite()) {
        return Err(ElasticityError::Steps {
            reason: format!("tolerance {} must be > 0", steps.tolerance),
        });
    }
    if names.len() != values.len() {
        return Err(ElasticityError::Length {
            names: names.len(),
            values: values.len(),
        });
    }
    Ok(())
}

/// Parameter `k`, named `name`, at its value `p`.
struct Probe<'a> {
    name: &'a str,
    k: usize,
    p: f64,
}

/// One parameter's elasticity: `E(h)` for the initial step, then halvings until two
/// successive estimates agree (module docs). `x` holds every parameter; `x[k]` is moved.
fn one_parameter<E, F>(
    probe: &Probe,
    steps: &Steps,
    x: &mut [f64],
    model: &mut F,
) -> Result<Elasticity, ElasticityError<E>>
where
    F: FnMut(&[f64]) -> Result<f64, E>,
{
    let Probe { name, k, p } = *probe;
    if !(p > 0.0 && p.is_finite()) {
        return Err(ElasticityError::NonPositiveParameter {
            parameter: name.to_string(),
            value: p,
        });
    }
    let evaluations = std::cell::Cell::new(0u32);
    let mut estimate = |h: f64, x: &mut [f64]| -> Result<f64, ElasticityError<E>> {
        let mut ln_y = |at: f64| -> Result<f64, ElasticityError<E>> {
            x[k] = at;
            evaluations.set(evaluations.get() + 1);
            let y = model(x).map_err(|source| ElasticityError::Model {
                parameter: name.to_string(),
                at,
                source,
            })?;
            if !(y > 0.0 && y.is_finite()) {
                return Err(ElasticityError::NonPositiveOutput {
                    parameter: name.to_string(),
                    at,
                    value: y,
                });
            }
            Ok(y.ln())
        };
        let up = ln_y(p * h.exp())?;
        let down = ln_y(p * (-h).exp())?;
        Ok((up - down) / (2.0 * h))
    };
    let mut h = steps.initial_step;
    let mut previous = estimate(h, x)?;
    for halving in 1..=steps.max_halvings {
        h /= 2.0;
        let e = estimate(h, x)?;
        let difference = (e - previous).abs();
        if difference <= steps.tolerance * e.abs().max(1.0) {
            return Ok(Elasticity {
                value: e,
                step: h,
                difference,
                evaluations: evaluations.get(),
            });
        }
        if halving == steps.max_halvings {
            return Err(ElasticityError::NotConverged {
                parameter: name.to_string(),
                previous,
                last: e,
                step: h,
                halvings: halving,
                tolerance: steps.tolerance,
            });
        }
        previous = e;
    }
    // No halving allowed: nothing to compare the first estimate with.
    Err(ElasticityError::NotConverged {
        parameter: name.to_string(),
        previous,
        last: previous,
        step: h,
        halvings: 0,
        tolerance: steps.tolerance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    fn ok(f: impl Fn(&[f64]) -> f64) -> impl FnMut(&[f64]) -> Result<f64, Infallible> {
        move |x| Ok(f(x))
    }

    #[test]
    fn power_laws_give_their_exponents_exactly() {
        // y = 3 p0^2 p1^-0.5 p2^1.7 at an arbitrary point.
        let e = elasticities(
            &["a", "b", "c"],
            &[0.7, 4.0, 12.5],
            &Steps::default(),
            ok(|x| 3.0 * x[0].powi(2) * x[1].powf(-0.5) * x[2].powf(1.7)),
        )
        .unwrap();
        for (got, want) in e.iter().zip([2.0, -0.5, 1.7]) {
            assert!((got.value - want).abs() < 1e-12, "{got:?} vs {want}");
            // Exact at the first step: one halving confirms it.
            assert_eq!(got.evaluations, 4);
        }
    }

    #[test]
    fn exp_gives_p_and_the_step_converges() {
        let steps = Steps {
            initial_step: 0.2,
            tolerance: 1e-8,
            max_halvings: 20,
        };
        for p in [0.5, 2.0, 10.0] {
            let e = elasticities(&["p"], &[p], &steps, ok(|x| x[0].exp())).unwrap()[0];
            // E(h) = p sinh(h)/h = p (1 + h^2/6 + ...): the accepted error is ~ p h^2 / 6.
            assert!(
                (e.value - p).abs() <= p * e.step * e.step / 6.0 * 1.01,
                "{p}: {e:?}"
            );
            assert!((e.value - p).abs() < 1e-7 * p.max(1.0) * 4.0, "{p}: {e:?}");
            assert!(e.step < 0.2 && e.difference <= 1e-8 * e.value.abs().max(1.0));
        }
        // A model independent of p has elasticity 0.
        let e = elasticities(&["p", "q"], &[1.0, 2.0], &Steps::default(), ok(|x| x[1])).unwrap();
        assert_eq!(e[0].value, 0.0);
        assert!((e[1].value - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_noisy_model_does_not_converge_and_the_error_names_the_parameter() {
        // Noise of relative size 1e-4 swamps the difference, more as h shrinks.
        let mut calls = 0u64;
        let noisy = move |x: &[f64]| -> Result<f64, Infallible> {
            calls += 1;
            let jitter = if calls % 2 == 0 { 1e-4 } else { -1e-4 };
            Ok(x[0] * x[1] * (1.0 + jitter))
        };
        let err = elasticities(
            &["vmax", "tau_deact"],
            &[10.0, 0.05],
            &Steps::default(),
            noisy,
        )
        .unwrap_err();
        match &err {
            ElasticityError::NotConverged {
                parameter,
                halvings,
                ..
            } => {
                assert_eq!((parameter.as_str(), *halvings), ("vmax", 12));
            }
            other => panic!("{other:?}"),
        }
        assert!(err.to_string().contains("vmax"), "{err}");
    }

    #[test]
    fn bad_points_and_failing_models_are_typed_errors() {
        let steps = Steps::default();
        assert!(matches!(
            elasticities(&["a"], &[0.0], &steps, ok(|x| x[0])),
            Err(ElasticityError::NonPositiveParameter { .. })
        ));
        assert!(matches!(
            elasticities(&["a"], &[1.0], &steps, ok(|x| x[0] - 1.0)),
            Err(ElasticityError::NonPositiveOutput { .. })
        ));
        assert!(matches!(
            elasticities(&["a", "b"], &[1.0], &steps, ok(|x| x[0])),
            Err(ElasticityError::Length {
                names: 2,
                values: 1
            })
        ));
        for bad in [
            Steps {
                initial_step: 0.0,
                ..steps
            },
            Steps {
                tolerance: f64::NAN,
                ..steps
            },
        ] {
            assert!(matches!(
                elasticities(&["a"], &[1.0], &bad, ok(|x| x[0])),
                Err(ElasticityError::Steps { .. })
            ));
        }
        let failing = |x: &[f64]| {
            if x[1] > 2.0 {
                Err("diverged")
            } else {
                Ok(x[0] + x[1])
            }
        };
        match elasticities(&["a", "b"], &[1.0, 2.0], &steps, failing) {
            Err(ElasticityError::Model {
                parameter,
                source,
                at,
            }) => {
                assert_eq!((parameter.as_str(), source), ("b", "diverged"));
                assert!(at > 2.0);
            }
            other => panic!("{other:?}"),
        }
    }
}
