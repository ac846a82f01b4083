//! The one error type of the integrators.

use std::fmt;

/// What was found non-finite (NaN or infinite) during integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFiniteQuantity {
    /// A component of the state vector `y`.
    State,
    /// A component of the derivative `dy/dt` returned by [`super::OdeSystem::rhs`].
    Derivative,
}

impl fmt::Display for NonFiniteQuantity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::State => f.write_str("state"),
            Self::Derivative => f.write_str("derivative"),
        }
    }
}

/// Why an integration stopped without reaching its end time.
///
/// `E` is the error type of the system being integrated ([`super::OdeSystem::Error`]).
/// Every variant carries the time (s, or the unit of the independent variable) at which the
/// failure was detected.
#[derive(Debug, Clone, PartialEq)]
pub enum IntegrateError<E> {
    /// The right-hand side (or its Jacobian) returned an error at time `t`.
    System {
        /// Time of the failing evaluation.
        t: f64,
        /// The system's own error.
        source: E,
    },
    /// The step size needed to meet the tolerances fell below the minimum step (or below the
    /// resolution of `t` in floating point).
    StepSizeUnderflow {
        /// Time at the start of the step that could not be taken.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The maximum number of step attempts (accepted + rejected) was used up.
    TooManySteps {
        /// Time reached.
        t: f64,
        /// Number of step attempts made.
        count: usize,
    },
    /// A state or derivative component was NaN or infinite. For a derivative at a trial stage
    /// the integrator first retries with smaller steps; this error is returned when that fails
    /// or when the derivative at an accepted state is non-finite.
    NonFinite {
        /// Time of the evaluation that gave the non-finite value.
        t: f64,
        /// Index of the first non-finite component.
        component: usize,
        /// Whether the state or the derivative was non-finite.
        quantity: NonFiniteQuantity,
    },
    /// A vector had the wrong length for the integrator's dimension.
    DimensionMismatch {
        /// Which vector (e.g. "initial state", "absolute tolerance").
        what: &'static str,
        /// Length the integrator was built for.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A setting or the time span was invalid (non-finite, negative, unsorted breakpoints...).
    InvalidSettings {
        /// What is wrong, in words.
        reason: &'static str,
    },
}

impl<E: fmt::Display> fmt::Display for IntegrateError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::System { t, source } => {
                write!(f, "right-hand side failed at t = {t}: {source}")
            }
            Self::StepSizeUnderflow { t, h } => write!(
                f,
                "step size underflow at t = {t}: the tolerances need a step of {h:e}, below the minimum"
            ),
            Self::TooManySteps { t, count } => write!(
                f,
                "too many steps: {count} step attempts used up at t = {t} before the end time"
            ),
            Self::NonFinite {
                t,
                component,
                quantity,
            } => write!(
                f,
                "non-finite {quantity} at t = {t}: component {component} is NaN or infinite"
            ),
            Self::DimensionMismatch {
                what,
                expected,
                found,
            } => write!(
                f,
                "dimension mismatch: {what} has length {found}, the integrator was built for {expected}"
            ),
            Self::InvalidSettings { reason } => write!(f, "invalid integrator settings: {reason}"),
        }
    }
}

impl<E: std::error::Error + 'static> std::error::Error for IntegrateError<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::System { source, .. } => Some(source),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_time_and_component() {
        let e: IntegrateError<String> = IntegrateError::NonFinite {
            t: 0.25,
            component: 3,
            quantity: NonFiniteQuantity::Derivative,
        };
        assert_eq!(
            e.to_string(),
            "non-finite derivative at t = 0.25: component 3 is NaN or infinite"
        );
        let e: IntegrateError<String> = IntegrateError::System {
            t: 1.5,
            source: "bad muscle".to_string(),
        };
        assert_eq!(
            e.to_string(),
            "right-hand side failed at t = 1.5: bad muscle"
        );
        let e: IntegrateError<String> = IntegrateError::TooManySteps { t: 0.5, count: 10 };
        assert!(e.to_string().contains("10 step attempts"));
        assert!(e.to_string().contains("t = 0.5"));
        let e: IntegrateError<String> = IntegrateError::StepSizeUnderflow { t: 0.1, h: 1e-17 };
        assert!(e.to_string().contains("t = 0.1"));
        assert!(e.to_string().contains("1e-17"));
    }
}
