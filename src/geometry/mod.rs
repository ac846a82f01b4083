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
//! - [`wrap`]: cylinder and sphere wraps (OpenSim's `WrapCylinder`, `WrapSphere`) with their
//!   active quadrants, as geodesics with the length's gradient; ellipsoid wraps by OpenSim's
//!   `WrapEllipsoid` plane construction with the gradient of that length; the torus is
//!   representable and returns [`wrap::WrapError::Unimplemented`].
//! - [`path`]: the path points with every path wrap applied in OpenSim's order, the length, and
//!   its gradient with respect to every point and surface pose.

pub mod function;
pub mod path;
pub mod wrap;
