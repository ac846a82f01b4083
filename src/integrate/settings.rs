//! Tolerances, step limits, the time span with its breakpoints, and run statistics.

/// Absolute tolerance: one value for every component, or one per component.
#[derive(Debug, Clone, PartialEq)]
pub enum AbsoluteTolerance {
    /// The same absolute tolerance (unit of each state component) for all components.
    Scalar(f64),
    /// One absolute tolerance per component; length must equal the system dimension.
    PerComponent(Vec<f64>),
}

/// How the scaled local error estimates of the components are combined.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ErrorNorm {
    /// Root mean square (Hairer's choice).
    #[default]
    Rms,
    /// The largest component: every component meets the tolerance on its own (stricter by up to
    /// sqrt(n)); musclesim's simulator uses it on its normalised states.
    Max,
}

/// musclesim's relative tolerance when neither a file nor the command line gives one (on the
/// simulator's normalised states, each of order 1). The one place the number is written: the
/// protocol file's `<integrator>` ([`crate::spec::protocols::IntegratorSpec`]), the simulator's
/// settings and `musclesim simulate` take it from here. (The integrator's own
/// [`Settings::default`] is a generic starting point of this library module, not musclesim's.)
pub const DEFAULT_RTOL: f64 = 1e-7;
/// musclesim's absolute tolerance when none is given (see [`DEFAULT_RTOL`]).
pub const DEFAULT_ATOL: f64 = 1e-9;
/// musclesim's output sampling interval (s) when none is given (see [`DEFAULT_RTOL`]).
pub const DEFAULT_OUTPUT_INTERVAL: f64 = 1e-3;

/// Settings shared by both integration methods.
///
/// The local error estimate `err_i` of each step must satisfy
/// `sqrt(mean_i (err_i / sc_i)^2) <= 1` with `sc_i = atol_i + rtol * max(|y_i(t)|, |y_i(t+h)|)`
/// (Hairer, Norsett & Wanner, Solving ODEs I, II.4, Eq. 4.11).
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Relative tolerance (dimensionless), finite and `>= 0`; `rtol` and every `atol_i` must
    /// not both be zero.
    pub rtol: f64,
    /// Absolute tolerance per component (unit of the component), each finite and `>= 0`.
    pub atol: AbsoluteTolerance,
    /// Smallest step size allowed (unit of `t`); a proposal below it gives
    /// [`super::IntegrateError::StepSizeUnderflow`]. Steps shortened only to land on a
    /// breakpoint or the end time are exempt. `0` leaves only the floating-point limit
    /// `10 * eps * |t|`.
    pub h_min: f64,
    /// Largest step size allowed (unit of `t`), `> 0`; `f64::INFINITY` for no limit.
    pub h_max: f64,
    /// Largest number of step attempts (accepted + rejected) in one call of `integrate`.
    pub max_steps: usize,
    /// First step size to try (unit of `t`); `None` estimates it (Hairer's `hinit`).
    /// Used only at the initial time; restarts at breakpoints always estimate.
    pub initial_step: Option<f64>,
    /// Norm of the scaled error estimate.
    pub norm: ErrorNorm,
}

impl Default for Settings {
    /// `rtol = 1e-6`, `atol = 1e-8` for every component, no minimum or maximum step,
    /// at most 100 000 step attempts, estimated initial step.
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: AbsoluteTolerance::Scalar(1e-8),
            h_min: 0.0,
            h_max: f64::INFINITY,
            max_steps: 100_000,
            initial_step: None,
            norm: ErrorNorm::Rms,
        }
    }
}

impl Settings {
    /// Default settings with the given relative and (scalar) absolute tolerance.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol: AbsoluteTolerance::Scalar(atol),
            ..Self::default()
        }
    }
}

/// The interval to integrate over and the times at which the right-hand side is
/// discontinuous.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span<'a> {
    /// Initial time (unit of `t`, s in musclesim).
    pub t_start: f64,
    /// Final time, `>= t_start` (integration runs forwards only).
    pub t_end: f64,
    /// Times of discontinuities of the right-hand side, sorted ascending (duplicates allowed).
    /// Those outside the open interval `(t_start, t_end)` are ignored. The integrator lands
    /// exactly on each and restarts there with a fresh derivative evaluation.
    pub breakpoints: &'a [f64],
}

impl<'a> Span<'a> {
    /// A span without breakpoints.
    pub fn new(t_start: f64, t_end: f64) -> Self {
        Self {
            t_start,
            t_end,
            breakpoints: &[],
        }
    }

    /// A span with breakpoints (sorted ascending).
    pub fn with_breakpoints(t_start: f64, t_end: f64, breakpoints: &'a [f64]) -> Self {
        Self {
            t_start,
            t_end,
            breakpoints,
        }
    }
}

/// What the observer asks the integrator to do after an accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObserverAction {
    /// Go on integrating.
    Continue,
    /// Stop now; the state is left at the end of the step just observed.
    Stop,
}

/// Work counters of one call of `integrate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted_steps: usize,
    /// Rejected step attempts (error too large, non-finite trial stage, singular matrix).
    pub rejected_steps: usize,
    /// Evaluations of the right-hand side, including those for finite-difference
    /// Jacobians, time derivatives and initial-step estimates.
    pub rhs_evaluations: usize,
    /// Jacobian evaluations (Rosenbrock only).
    pub jacobian_evaluations: usize,
    /// LU decompositions (Rosenbrock only).
    pub lu_decompositions: usize,
    /// Restarts at breakpoints.
    pub restarts: usize,
}

/// How a call of `integrate` ended without error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Time reached: `t_end`, or the end of the last observed step if the observer stopped.
    pub t: f64,
    /// Whether the observer asked to stop.
    pub stopped_by_observer: bool,
    /// Work counters.
    pub stats: Stats,
}
