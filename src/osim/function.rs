//! OpenSim's functions of one coordinate (`Constant`, `LinearFunction`, `SimmSpline`,
//! `NaturalCubicSpline`, `PiecewiseLinearFunction`, `PolynomialFunction`,
//! `MultiplierFunction`), read as written ([`FunctionSpec`], the knots the importer writes back)
//! and built into [`crate::geometry::function::Function`] (checked: lengths, knot order,
//! finiteness). `NaturalCubicSpline` is read as a SimmSpline, as OpenSim 4 reads it. `GCVSpline`, `StepFunction`, `Sine` and `PiecewiseConstantFunction` are refused
//! by name (`unsupported-function`): no musclesim function reproduces them.

use super::text::{numbers, required, value_span};
use crate::diagnostics::{Diagnostic, Diagnostics, Span};
use crate::geometry::function::Function;
use crate::spec::xml::Element;

/// A function as the file writes it.
#[derive(Clone, Debug, PartialEq)]
pub enum FunctionSpec {
    Constant(f64),
    Linear {
        slope: f64,
        intercept: f64,
    },
    PiecewiseLinear {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    /// OpenSim's `SimmSpline`, and its `NaturalCubicSpline` (which OpenSim 4 reads as one).
    SimmSpline {
        x: Vec<f64>,
        y: Vec<f64>,
    },
    /// Highest power first, as OpenSim.
    Polynomial(Vec<f64>),
    Multiplier {
        scale: f64,
        inner: Box<FunctionSpec>,
    },
}

/// A function read from the file: as written, built, and where.
#[derive(Clone, Debug, PartialEq)]
pub struct OsimFunction {
    pub spec: FunctionSpec,
    pub function: Function,
    pub span: Span,
}

/// The element names of the supported kinds.
pub const SUPPORTED: &[&str] = &[
    "Constant",
    "LinearFunction",
    "SimmSpline",
    "NaturalCubicSpline",
    "PiecewiseLinearFunction",
    "PolynomialFunction",
    "MultiplierFunction",
];

/// Kinds OpenSim has that musclesim refuses by name.
pub const REFUSED: &[&str] = &[
    "GCVSpline",
    "StepFunction",
    "Sine",
    "PiecewiseConstantFunction",
    "MultivariatePolynomialFunction",
];

impl FunctionSpec {
    /// Whether it is f(x) = x exactly (a coordinate's own axis).
    pub fn is_identity(&self) -> bool {
        match self {
            FunctionSpec::Linear { slope, intercept } => *slope == 1.0 && *intercept == 0.0,
            FunctionSpec::Multiplier { scale, inner } => *scale == 1.0 && inner.is_identity(),
            _ => false,
        }
    }

    /// The value when it does not depend on x.
    pub fn constant(&self) -> Option<f64> {
        match self {
            FunctionSpec::Constant(v) => Some(*v),
            FunctionSpec::Linear { slope, intercept } if *slope == 0.0 => Some(*intercept),
            FunctionSpec::Multiplier { scale, inner } => inner.constant().map(|v| scale * v),
            _ => None,
        }
    }
}

/// The one function element inside `holder` (a `TransformAxis`, an `x_location`, a
/// `coupled_coordinates_function`, a `MultiplierFunction`'s `function`).
pub fn read_in(holder: &Element, d: &mut Diagnostics) -> Option<OsimFunction> {
    let Some(el) = holder.children.first() else {
        d.push(
            Diagnostic::error(
                "missing-element",
                Some(holder.span.clone()),
                format!("`<{}>` holds no function", holder.name),
            )
            .with_expected(format!("one of {}", SUPPORTED.join(", "))),
        );
        return None;
    };
    read(el, d)
}

/// One function element.
pub fn read(el: &Element, d: &mut Diagnostics) -> Option<OsimFunction> {
    let spec = read_spec(el, d)?;
    match build(&spec) {
        Ok(function) => Some(OsimFunction {
            spec,
            function,
            span: el.span.clone(),
        }),
        Err(e) => {
            d.push(
                Diagnostic::error("bad-function", Some(el.span.clone()), e)
                    .with_hint("x values must increase, with as many y values, all finite"),
            );
            None
        }
    }
}

fn knots(el: &Element, d: &mut Diagnostics) -> Option<(Vec<f64>, Vec<f64>)> {
    let x = numbers(required(el, "x", d)?, 0, d)?;
    let y = numbers(required(el, "y", d)?, 0, d)?;
    Some((x, y))
}

fn read_spec(el: &Element, d: &mut Diagnostics) -> Option<FunctionSpec> {
    Some(match el.name.as_str() {
        "Constant" => FunctionSpec::Constant(numbers(required(el, "value", d)?, 1, d)?[0]),
        "LinearFunction" => {
            let c = numbers(required(el, "coefficients", d)?, 2, d)?;
            FunctionSpec::Linear {
                slope: c[0],
                intercept: c[1],
            }
        }
        "PolynomialFunction" => {
            FunctionSpec::Polynomial(numbers(required(el, "coefficients", d)?, 0, d)?)
        }
        "SimmSpline" | "NaturalCubicSpline" | "PiecewiseLinearFunction" => {
            let (x, y) = knots(el, d)?;
            match el.name.as_str() {
                // OpenSim 4 reads `NaturalCubicSpline` as a SimmSpline (renameType in
                // RegisterTypes_osimCommon.cpp; see crate::geometry::function): so does this.
                "SimmSpline" | "NaturalCubicSpline" => FunctionSpec::SimmSpline { x, y },
                _ => FunctionSpec::PiecewiseLinear { x, y },
            }
        }
        "MultiplierFunction" => {
            let scale = match el.child("scale") {
                Some(s) => numbers(s, 1, d)?[0],
                None => 1.0,
            };
            let inner = read_in(required(el, "function", d)?, d)?;
            FunctionSpec::Multiplier {
                scale,
                inner: Box::new(inner.spec),
            }
        }
        other => {
            d.push(unsupported(el, other));
            return None;
        }
    })
}

fn unsupported(el: &Element, kind: &str) -> Diagnostic {
    let msg = if REFUSED.contains(&kind) {
        format!("function `{kind}` is not supported by musclesim")
    } else {
        format!("`<{kind}>` is not a function OpenSim 4 writes here")
    };
    Diagnostic::error("unsupported-function", Some(value_span(el)), msg)
        .with_expected(format!("one of {}", SUPPORTED.join(", ")))
        .with_hint("refit it as a SimmSpline in OpenSim, then import")
}

/// The checked function of a spec.
pub fn build(spec: &FunctionSpec) -> Result<Function, String> {
    let f = match spec {
        FunctionSpec::Constant(v) => Function::constant(*v),
        FunctionSpec::Linear { slope, intercept } => Function::linear(*slope, *intercept),
        FunctionSpec::PiecewiseLinear { x, y } => Function::piecewise_linear(x, y),
        FunctionSpec::SimmSpline { x, y } => Function::simm_spline(x, y),
        FunctionSpec::Polynomial(c) => Function::polynomial(c),
        FunctionSpec::Multiplier { scale, inner } => Function::multiplier(*scale, build(inner)?),
    };
    f.map_err(|e| e.to_string())
}
