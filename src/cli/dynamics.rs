//! `musclesim dynamics URDF [MUSCLES]`: the model evaluated at one state, by joint and link
//! name, for checking musclesim against another dynamics library.

use std::path::PathBuf;

use serde_json::{json, Map, Value};

use musclesim::compile::LoadOptions;
use musclesim::dynamics::{self, Data};
use musclesim::model::Model;
use musclesim::spec::Sources;

use super::args::{load_urdf_or_model, parse_joint_list, parse_vector3, CliError};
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
}

fn by_name(names: &[&str], values: &[f64]) -> Value {
    let mut m = Map::new();
    for (n, v) in names.iter().zip(values) {
        m.insert(n.to_string(), json!(v));
    }
    Value::Object(m)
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
        ..Default::default()
    };
    let model: Model =
        load_urdf_or_model(sources, &o.urdf, o.muscles.as_deref(), &opts, gravity_arg)?;
    let names = model.coordinate_names();
    let q = parse_joint_list(o.q.as_deref(), &names, "--q")?;
    let v = parse_joint_list(o.v.as_deref(), &names, "--v")?;
    let a = parse_joint_list(o.a.as_deref(), &names, "--a")?;
    let tau = parse_joint_list(o.tau.as_deref(), &names, "--tau")?;
    let g = model.gravity;
    let tree = &model.tree;
    let mut data = Data::new(tree);
    let fail = |e: dynamics::DynamicsError| CliError::Failed(e.to_string());
    dynamics::forward_kinematics(tree, &mut data, &q).map_err(fail)?;
    let mut links = Map::new();
    for (i, b) in tree.bodies().iter().enumerate() {
        let p = &data.world_pose[i];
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
    let id = dynamics::rnea(tree, &mut data, &q, &v, &a, &g)
        .map_err(fail)?
        .to_vec();
    let grav = dynamics::gravity_forces(tree, &mut data, &q, &g)
        .map_err(fail)?
        .to_vec();
    let mm = dynamics::crba(tree, &mut data, &q).map_err(fail)?.clone();
    let fd = dynamics::aba(tree, &mut data, &q, &v, &tau, &g).map(|x| x.to_vec());
    let matrix: Vec<Vec<f64>> = (0..mm.nrows())
        .map(|i| (0..mm.ncols()).map(|j| mm[(i, j)]).collect())
        .collect();
    let mut out = json!({
        "joints": names,
        "gravity": [g.x, g.y, g.z],
        "q": by_name(&names, &q),
        "v": by_name(&names, &v),
        "a": by_name(&names, &a),
        "tau": by_name(&names, &tau),
        "links": Value::Object(links),
        "inverse_dynamics": by_name(&names, &id),
        "gravity_forces": by_name(&names, &grav),
        "mass_matrix": { "rows": names, "columns": names, "matrix": matrix },
    });
    match &fd {
        Ok(x) => out["forward_dynamics"] = by_name(&names, x),
        Err(e) => {
            out["forward_dynamics"] = Value::Null;
            out["forward_dynamics_error"] = json!(e.to_string());
        }
    }
    if !model.muscles.is_empty() {
        let mut ms = Map::new();
        let mut arms = vec![0.0; names.len()];
        for u in &model.muscles {
            let e = u.path.evaluate(&data, &q, &v, &mut arms);
            ms.insert(
                u.muscle.name.clone(),
                json!({"length": e.length, "lengthening_speed": e.speed, "moment_arms": by_name(&names, &arms)}),
            );
        }
        out["muscles"] = Value::Object(ms);
    }
    if o.json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        println!("joints: {}", names.join(", "));
        println!("links (world position, m):");
        for (i, b) in tree.bodies().iter().enumerate() {
            let p = &data.world_pose[i].translation;
            println!("  {:<24} {:>12.6} {:>12.6} {:>12.6}", b.name, p.x, p.y, p.z);
        }
        println!(
            "{:<24} {:>14} {:>14} {:>14}",
            "joint", "inverse dyn", "gravity", "forward dyn"
        );
        for (k, n) in names.iter().enumerate() {
            let f = fd
                .as_ref()
                .map(|x| format!("{:>14.6}", x[k]))
                .unwrap_or_else(|_| "singular".into());
            println!("  {:<22} {:>14.6} {:>14.6} {f}", n, id[k], grav[k]);
        }
        if let Err(e) = &fd {
            println!("forward dynamics: {e}");
        }
        println!("mass matrix:");
        for row in &matrix {
            let r: Vec<String> = row.iter().map(|x| format!("{x:>12.6}")).collect();
            println!("  {}", r.join(" "));
        }
    }
    Ok(0)
}
