//! Choosing the integration method by a setting.

use super::dense::StepView;
use super::dopri5::Dopri5;
use super::error::IntegrateError;
use super::rosenbrock::Rodas4;
use super::settings::{ObserverAction, Outcome, Settings, Span, Stats};
use super::system::OdeSystem;

/// The integration methods available.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Method {
    /// Explicit Dormand-Prince 5(4), 4th-order dense output: for non-stiff systems.
    Dopri5,
    /// Linearly implicit Rosenbrock RODAS 4(3), 3rd-order dense output: for stiff systems.
    Rodas4,
}

/// An integrator of either method with one interface; built once for a dimension.
#[derive(Debug, Clone)]
pub enum Integrator {
    /// Dormand-Prince 5(4).
    Dopri5(Dopri5),
    /// Rosenbrock RODAS.
    Rodas4(Rodas4),
}

impl Integrator {
    /// Workspace of method `method` for systems of dimension `dim`.
    pub fn new(method: Method, dim: usize) -> Self {
        match method {
            Method::Dopri5 => Self::Dopri5(Dopri5::new(dim)),
            Method::Rodas4 => Self::Rodas4(Rodas4::new(dim)),
        }
    }

    /// The method of this integrator.
    pub fn method(&self) -> Method {
        match self {
            Self::Dopri5(_) => Method::Dopri5,
            Self::Rodas4(_) => Method::Rodas4,
        }
    }

    /// Dimension the workspace was built for.
    pub fn dim(&self) -> usize {
        match self {
            Self::Dopri5(d) => d.dim(),
            Self::Rodas4(r) => r.dim(),
        }
    }

    /// Counters of the last run.
    pub fn stats(&self) -> Stats {
        match self {
            Self::Dopri5(d) => d.stats(),
            Self::Rodas4(r) => r.stats(),
        }
    }

    /// Integrate with the chosen method; see [`Dopri5::integrate`].
    pub fn integrate<S, O>(
        &mut self,
        system: &mut S,
        span: &Span<'_>,
        y: &mut [f64],
        settings: &Settings,
        observer: O,
    ) -> Result<Outcome, IntegrateError<S::Error>>
    where
        S: OdeSystem,
        O: FnMut(&StepView<'_>) -> ObserverAction,
    {
        match self {
            Self::Dopri5(d) => d.integrate(system, span, y, settings, observer),
            Self::Rodas4(r) => r.integrate(system, span, y, settings, observer),
        }
    }
}
