//! Adaptive integration of `dy/dt = f(t, y)` with dense output and breakpoints.
//!
//! Knows nothing of muscles: musclesim's `simulate` builds the state vector (activations,
//! normalised fiber lengths, joint coordinates and speeds) and implements [`OdeSystem`].
//! This module implements no equation of Thelen (2003); it is the numerical method behind
//! the simulations of the paper's Section 2 (twitch, isometric, isokinetic protocols).
//!
//! # Methods
//! * [`Dopri5`]: Dormand-Prince 5(4), FSAL, Hairer's PI step control and `hinit`, dense
//!   output of order 4 (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4-II.6).
//! * [`Rodas4`]: Hairer & Wanner's RODAS, a stiffly accurate L-stable Rosenbrock method of
//!   order 4(3), finite-difference Jacobian by default ([`OdeSystem::jacobian`]), hand-written
//!   dense LU, dense output of order 3 (*Solving ODEs II*, VI.4).
//! * [`Integrator`] / [`Method`]: choose either by a setting, same interface.
//!
//! Both take a [`Span`] with sorted **breakpoints** (discontinuities of the right-hand side,
//! e.g. excitation pulse edges): the integrator never steps across one, lands on it exactly,
//! evaluates the derivative afresh there (no FSAL reuse across it) and restarts with
//! `min(step proposed before the breakpoint, new hinit estimate)`. Stages of a step that ends
//! on a breakpoint are evaluated at the largest `f64` below it, so a right-hand side that
//! switches with `t >= t_b` is always seen on the correct side.
//!
//! An observer is called once per accepted step with a [`StepView`] (`t_old`, `t_new`, both
//! states, `interpolate`, `interpolate_component`, `interpolate_derivative`); it samples
//! outputs on a grid, or records the whole solution in a [`Trajectory`], whose peak, threshold
//! crossing and integral searches run on the dense output after the run, without forcing
//! steps (one search implementation, used by the protocols' measures).
//!
//! # Symbols
//! | symbol | Rust name | unit |
//! |---|---|---|
//! | `t` | `t`, `t_old`, `t_new` | s (unit of the independent variable) |
//! | `y` | `y`, `y_old`, `y_new` | per component |
//! | `h` | `h` | s |
//! | `rtol` | `Settings::rtol` | 1 |
//! | `atol_i` | `Settings::atol` | unit of component `i` |
//! | `err` | weighted RMS error norm | 1 (step accepted if `<= 1`) |
//!
//! # Departures from the published codes
//! * Norms in `hinit` are RMS (divided by `n`), as for the error norm; Hairer's `HINIT` uses
//!   plain sums in a ratio, so only the fallback thresholds differ.
//! * No stiffness detection in DOPRI5 (the caller chooses the method; see measurements).
//! * A non-finite trial stage is treated as a rejected step (`h / 10`); if the step then
//!   underflows, the error names the non-finite component instead of the step size.
//! * RODAS's `df/dt` is a forward difference with increment
//!   `min(sqrt(eps max(1e-5, |t|)), h / 2)`, kept inside the step so it never crosses a
//!   breakpoint.
//!
//! # Measured (see the tests' output with `--nocapture`)
//! * RODAS shows order reduction on the Prothero-Robinson problem
//!   `y' = -1000 (y - cos t) - sin t` (its estimate scales like `h^2` in the stiff regime):
//!   at rtol 1e-4 it uses 23 step attempts against DOPRI5's 3034, at 1e-6 357 against 3324.
//!   Stiffness from a slow manifold (fiber velocity at low activation) is of this kind:
//!   measure before choosing.
// Stage loops index several equally long arrays in lockstep; iterator chains over six
// zipped slices would hide the tableau.
#![allow(clippy::needless_range_loop)]
pub mod dense;
pub mod dopri5;
mod driver;
pub mod error;
pub mod settings;
pub mod system;

pub use dense::StepView;
pub use dopri5::Dopri5;
pub use error::{IntegrateError, NonFiniteQuantity};
pub use settings::{
    AbsoluteTolerance, ErrorNorm, ObserverAction, Outcome, Settings, Span, Stats, DEFAULT_ATOL,
    DEFAULT_OUTPUT_INTERVAL, DEFAULT_RTOL,
};
pub use system::{finite_difference_jacobian, FiniteDifferenceScratch, OdeSystem};
pub mod trajectory;
pub use trajectory::Trajectory;
mod lu;
pub mod method;
pub mod rosenbrock;
#[cfg(test)]
mod test_problems;
pub use method::{Integrator, Method};
pub use rosenbrock::Rodas4;
