//! The isometric torque-angle curve (Thelen 2003, Fig. 4): at each angle of the range, the
//! steady state of every muscle (activation at the excitation's final value, fibers in static
//! equilibrium, [`muscle::equilibrium`]) and the net torque, without a simulation.

use crate::model::{fwd_actuation, fwd_position, fwd_velocity, Data, MuscleState};
use crate::muscle;
use crate::simulate::SimError;
use crate::spec::protocols::TorqueAngle;

use super::key::{Quantity, SeriesKey};
use super::measure::{shape, Context};
use super::{Outcome, Series};

/// Peak torque and its angle over the range of `p`, and the curve (deg, N m).
pub fn torque_angle(cx: &Context<'_>, p: &TorqueAngle) -> Result<Outcome, SimError> {
    let (model, dir) = (cx.model, cx.direction);
    let (from, to, step) = (p.range.from, p.range.to, p.step.value);
    let mut q = cx.base_q();
    q[dir.coordinate] = 0.5 * (from + to);
    let roles = super::roles(model, dir, &q)?;
    let n = ((to - from).abs() / step).round() as usize;
    let dirn = (to - from).signum();
    let mut angles = Vec::with_capacity(n + 1);
    let mut torques = Vec::with_capacity(n + 1);
    let mut scratch = Scratch {
        data: Data::new(model),
        states: vec![MuscleState::default(); model.muscles.len()],
        zeros: vec![0.0; model.nq()],
    };
    for i in 0..=n {
        let angle = from + dirn * step * i as f64;
        q[dir.coordinate] = angle;
        angles.push(angle.to_degrees());
        torques.push(dir.sign * steady_torque(cx, &roles, &q, &mut scratch)?);
    }
    let key = SeriesKey::new(&p.common.name.value, &dir.name, None);
    let (imax, peak) =
        torques.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, v)| if *v > b.1 { (i, *v) } else { b },
        );
    let mut out = Outcome::default();
    out.insert(key.measure(Quantity::PeakTorque), peak);
    out.insert(
        key.measure(Quantity::PeakAngleDeg),
        angles.get(imax).copied().unwrap_or(f64::NAN),
    );
    out.stats.steady_state_solves = (n + 1) * model.muscles.len();
    out.series.insert(
        key,
        Series {
            columns: vec![("angle_deg".into(), angles), ("torque_nm".into(), torques)],
        },
    );
    Ok(out)
}

/// Buffers of the sweep, sized once.
struct Scratch {
    data: Data,
    /// Every muscle's steady state at the current posture.
    states: Vec<MuscleState>,
    /// Coordinate speeds: all zero.
    zeros: Vec<f64>,
}

/// `sum_m r_m F_m` about the tested coordinate at the posture `q`, every muscle in its steady
/// state at its role's final excitation (N m, unsigned): the position stage, each muscle's
/// static equilibrium, then the actuation stage.
fn steady_torque(
    cx: &Context<'_>,
    roles: &[i8],
    q: &[f64],
    s: &mut Scratch,
) -> Result<f64, SimError> {
    let (model, p, j) = (cx.model, cx.protocol.common(), cx.direction.coordinate);
    let Scratch {
        data,
        states,
        zeros,
    } = s;
    fwd_position(model, q, data).map_err(|e| super::stage_error(0.0, e))?;
    fwd_velocity(model, zeros, data);
    for (m, unit) in model.muscles.iter().enumerate() {
        let u = match roles[m] {
            1 => shape(&p.agonists).final_value(),
            -1 => shape(&p.antagonists).final_value(),
            _ => 0.0,
        };
        let a = u.max(unit.muscle.settings().minimum_activation);
        let lm = match unit.muscle.settings().tendon_model {
            muscle::TendonModel::Compliant => muscle::equilibrium(&unit.muscle, a, data.length(m))
                .map_err(|err| SimError::Equilibrium {
                    muscle: unit.muscle.name.clone(),
                    t: 0.0,
                    detail: err.to_string(),
                })?,
            muscle::TendonModel::Rigid => 0.0,
        };
        states[m] = MuscleState {
            activation: a,
            fiber_length: lm,
        };
    }
    fwd_actuation(model, states, data).map_err(|e| super::stage_error(0.0, e))?;
    Ok(data.generalized_forces()[j])
}
