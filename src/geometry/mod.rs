//! Pure geometry for musculotendon paths: functions of a coordinate (moving path points and
//! couplings), wrapping surfaces, and OpenSim's path-level wrapping algorithm.
//!
//! Everything here is a small function of plain numbers and nalgebra vectors, with its
//! derivatives, so that the path stage can compute moment arms analytically (-dL/dq by the
//! chain rule through the points and surface poses). The module depends on nothing else of
//! musclesim (no spec, model or compile types): inputs are given in the frame each function
//! documents (a surface's own frame for a single wrap, one common frame for a whole path).
//!
//! - [`function`]: Constant, Linear, PiecewiseLinear, SimmSpline, NaturalCubicSpline,
//!   Polynomial, Multiplier, as OpenSim 4.6 evaluates them.

pub mod function;
