//! `musclesim dynamics URDF [MUSCLES]`: the model evaluated at one state, by joint and link
//! name, for checking musclesim against another dynamics library.

use std::path::PathBuf;

use serde_json::{json, Map, Value};

use musclesim::compile::{LoadOptions, MimicPolicy};
use musclesim::dynamics::DynamicsError;
use musclesim::model::dynamics as model_dynamics;
use musclesim::model::{fwd_position, fwd_velocity, Data, Model};
use musclesim::spec::Sources;

use super::args::{load_urdf_or_model, not_named, parse_joint_list, parse_vector3, CliError};
use super::SubjectArgs;

pub struct Options {
    pub urdf: PathBuf,
    pub muscles: Option<PathBuf>,
    pub q: Option<String>,
    pub v: Option<String>,
    pub a: Option<String>,
    pub tau: Option<String>,
    pub gravity: Option<String>,
    pub json: bool,
    pub subject: SubjectArgs,
    pub balance_inertia: bool,
    pub mimic: MimicPolicy,
}

fn by_name(names: &[&str], values: &[f64]) -> Value {
    let mut m = Map::new();
    for (n, v) in names.iter().zip(values) {
        m.insert(n.to_string(), json!(v));
    }
    Value::Object(m)
}

/// The state the command evaluates the model at, in coordinate order.
struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: Vec<f64>,
}

/// What the dynamics algorithms give at that state.
struct Results {
    inverse: Vec<f64>,
    gravity: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    forward: Result<Vec<f64>, DynamicsError>,
}

fn fail(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(e.to_string())
}

/// Inverse dynamics, gravity forces, the mass matrix and forward dynamics in the model's
/// coordinates (projected through the couplings when there are any).
fn algorithms(model: &Model, data: &mut Data, s: &State) -> Result<Results, CliError> {
    let inverse = model_dynamics::inverse_dynamics(model, data, &s.q, &s.v, &s.a)
        .map_err(fail)?
        .to_vec();
    let gravity = model_dynamics::gravity_forces(model, data, &s.q)
        .map_err(fail)?
        .to_vec();
    let mm = model_dynamics::mass_matrix(model, data, &s.q)
        .map_err(fail)?
        .clone();
    let forward =
        model_dynamics::forward_dynamics(model, data, &s.q, &s.v, &s.tau).map(|x| x.to_vec());
    let mass_matrix = (0..mm.nrows())
        .map(|i| (0..mm.ncols()).map(|j| mm[(i, j)]).collect())
        .collect();
    Ok(Results {
        inverse,
        gravity,
        mass_matrix,
        forward,
    })
}

/// Every link's world position and rotation, by name.
fn links_json(model: &Model, data: &Data) -> Value {
    let mut links = Map::new();
    for (i, b) in model.tree.bodies().iter().enumerate() {
        let p = &data.kinematics().world_pose[i];
        let r = p.rotation.to_rotation_matrix();
        let m = r.matrix();
        links.insert(
            b.name.clone(),
            json!({
                "position": [p.translation.x, p.translation.y, p.translation.z],
                "rotation": [[m[(0,0)], m[(0,1)], m[(0,2)]], [m[(1,0)], m[(1,1)], m[(1,2)]], [m[(2,0)], m[(2,1)], m[(2,2)]]],
            }),
        );
    }
    Value::Object(links)
}

/// Every muscle's length, lengthening speed and moment arms (position and velocity stages).
fn muscles_json(model: &Model, data: &Data, names: &[&str]) -> Value {
    let mut ms = Map::new();
    for (m, u) in model.muscles.iter().enumerate() {
        ms.insert(
            u.muscle.name.clone(),
            json!({"length": data.length(m), "lengthening_speed": data.speed(m), "moment_arms": by_name(names, data.arms(m))}),
        );
    }
    Value::Object(ms)
}

fn to_json(model: &Model, data: &Data, s: &State, r: &Results) -> Value {
    let names = model.coordinate_names();
    let g = model.gravity;
    let mut out = json!({
        "joints": names,
        "couplings": model.coupling_note,
        "gravity": [g.x, g.y, g.z],
        "q": by_name(&names, &s.q),
        "v": by_name(&names, &s.v),
        "a": by_name(&names, &s.a),
        "tau": by_name(&names, &s.tau),
        "links": links_json(model, data),
        "inverse_dynamics": by_name(&names, &r.inverse),
        "gravity_forces": by_name(&names, &r.gravity),
        "mass_matrix": { "rows": names, "columns": names, "matrix": r.mass_matrix },
    });
    match &r.forward {
        Ok(x) => out["forward_dynamics"] = by_name(&names, x),
        Err(e) => {
            out["forward_dynamics"] = Value::Null;
            out["forward_dynamics_error"] = json!(e.to_string());
        }
    }
    if !model.muscles.is_empty() {
        out["muscles"] = muscles_json(model, data, &names);
    }
    out
}

fn print_text(model: &Model, data: &Data, r: &Results, at_default: &[usize]) {
    let names = model.coordinate_names();
    println!("joints: {}", names.join(", "));
    println!("{}", model.coupling_note);
    println!("{}", model.gravity_text());
    println!("{}", model.defaults_text(at_default, "not given by --q"));
    println!("links (world position, m):");
    for (i, b) in model.tree.bodies().iter().enumerate() {
        let p = &data.kinematics().world_pose[i].translation;
        println!("  {:<24} {:>12.6} {:>12.6} {:>12.6}", b.name, p.x, p.y, p.z);
    }
    println!(
        "{:<24} {:>14} {:>14} {:>14}",
        "joint", "inverse dyn", "gravity", "forward dyn"
    );
    for (k, n) in names.iter().enumerate() {
        let f = r
            .forward
            .as_ref()
            .map(|x| format!("{:>14.6}", x[k]))
            .unwrap_or_else(|_| "singular".into());
        println!(
            "  {:<22} {:>14.6} {:>14.6} {f}",
            n, r.inverse[k], r.gravity[k]
        );
    }
    if let Err(e) = &r.forward {
        println!("forward dynamics: {e}");
    }
    println!("mass matrix:");
    for row in &r.mass_matrix {
        let r: Vec<String> = row.iter().map(|x| format!("{x:>12.6}")).collect();
        println!("  {}", r.join(" "));
    }
}

/// A `joint=value` list naming a dependent (coupled) joint is a usage error saying which
/// coordinate the joint follows.
pub(crate) fn refuse_dependent(
    model: &Model,
    text: Option<&str>,
    flag: &str,
) -> Result<(), CliError> {
    for item in text.unwrap_or("").split(',') {
        let name = item.split_once('=').map_or(item, |(n, _)| n).trim();
        if let Some(c) = model.coupling(name) {
            return Err(CliError::Usage(format!(
                "{flag}: joint `{name}` is not a coordinate: it follows `{}` through a coupling; \
                 give `{}` instead (or load with `--mimic independent` for a URDF mimic joint)",
                model.coordinates[c.coordinate].name, model.coordinates[c.coordinate].name
            )));
        }
    }
    Ok(())
}

pub fn run(sources: &Sources, o: Options) -> Result<i32, CliError> {
    let gravity_arg = o
        .gravity
        .as_deref()
        .map(|g| parse_vector3(g, "--gravity"))
        .transpose()?;
    let opts = LoadOptions {
        subject: o.subject.request()?,
        balance_inertia: o.balance_inertia,
        mimic: o.mimic,
        ..Default::default()
    };
    let model: Model =
        load_urdf_or_model(sources, &o.urdf, o.muscles.as_deref(), &opts, gravity_arg)?;
    let names = model.coordinate_names();
    let list = |text: Option<&str>, flag: &str| -> Result<Vec<f64>, CliError> {
        refuse_dependent(&model, text, flag)?;
        parse_joint_list(text, &names, flag)
    };
    let mut q = list(o.q.as_deref(), "--q")?;
    let default = model.default_q();
    for i in not_named(&model, o.q.as_deref()) {
        q[i] = default[i];
    }
    let s = State {
        q,
        v: list(o.v.as_deref(), "--v")?,
        a: list(o.a.as_deref(), "--a")?,
        tau: list(o.tau.as_deref(), "--tau")?,
    };
    let mut data = Data::new(&model);
    fwd_position(&model, &s.q, &mut data).map_err(fail)?;
    fwd_velocity(&model, &s.v, &mut data);
    let r = algorithms(&model, &mut data, &s)?;
    if o.json {
        let out = to_json(&model, &data, &s, &r);
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        print_text(&model, &data, &r, &not_named(&model, o.q.as_deref()));
    }
    Ok(0)
}
