//! `musclesim inspect URDF MUSCLES`: the model as a person wants to see it (the body tree, each
//! muscle's resolved parameters, and per muscle over a joint's range: musculotendon length,
//! moment arm, fiber length at rest and at full activation, maximum isometric moment), as a
//! table, CSV and SVG; `--compare` checks the moment arms and lengths against a reference table
//! (`--tolerance` makes it a test: exit 1 beyond it);
//! `--path-svg` draws the paths at one posture (points, tangent points, surfaces).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::Args;

use musclesim::check::{self, MuscleSample};
use musclesim::dynamics::JointKind;
use musclesim::limits::{grid_points, MAX_SWEEP_POINTS};
use musclesim::model::{fwd_position, Data, Model};
use musclesim::plot::{palette, render_svg, Chart, Figure, Series};
use musclesim::report::csv as rcsv;
use musclesim::report::output::write_file;
use musclesim::spec::Sources;

use super::args::{load_model, load_options, not_named, parse_joint_list, CliError};
use super::{ModelArgs, SubjectArgs};

#[derive(Args, Debug)]
pub struct InspectArgs {
    pub urdf: PathBuf,
    pub muscles: PathBuf,
    #[command(flatten)]
    pub subject: SubjectArgs,
    #[command(flatten)]
    pub model: ModelArgs,
    /// The revolute joint to sweep (default: the first revolute joint a muscle crosses).
    #[arg(long)]
    pub joint: Option<String>,
    /// Start of the sweep, deg (default: the joint's lower limit, -180 when unlimited).
    #[arg(long, allow_hyphen_values = true)]
    pub from_deg: Option<f64>,
    /// End of the sweep, deg (default: the joint's upper limit, 180 when unlimited).
    #[arg(long, allow_hyphen_values = true)]
    pub to_deg: Option<f64>,
    /// Step of the printed table and the CSV, deg (the SVG uses 1 deg).
    #[arg(long, default_value_t = 5.0)]
    pub step_deg: f64,
    /// The other joints, `joint=value,...` (rad or m; a `deg` suffix converts; default 0).
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub posture: Option<String>,
    /// Write the sweep as CSV (one row per angle and muscle).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write an SVG plot of the moment arms and maximum isometric moments versus angle.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// A reference moment-arm CSV (`muscle`, `moment_arm_m`, an angle column `..._deg` or
    /// `..._rad`, optionally a length column `length_m` or `mt_length_m`): print the largest
    /// differences of moment arm and length per muscle.
    #[arg(long, value_name = "FILE")]
    pub compare: Option<PathBuf>,
    /// With --compare: exit 1 when any moment arm or length differs from the reference by more
    /// than this many metres (0 within it).
    #[arg(long, value_name = "METRES", requires = "compare")]
    pub tolerance: Option<f64>,
    /// Reference names of our muscles, `ours=theirs,...` (default: the same name).
    #[arg(long, value_name = "LIST")]
    pub map: Option<String>,
    /// Write an SVG of the muscles' paths at `--posture` in two projections of the world frame
    /// (x-y and z-y): path points, tangent points, on-surface curves and wrapping surfaces.
    #[arg(long, value_name = "FILE")]
    pub path_svg: Option<PathBuf>,
    /// The muscles `--path-svg` draws, `a,b,...` (default: every muscle).
    #[arg(long, value_name = "LIST")]
    pub path_muscles: Option<String>,
}

fn deg(v: f64) -> String {
    format!("{:.1}", v.to_degrees())
}

fn body_tree(model: &Model, out: &mut String) {
    let bodies = model.tree.bodies();
    let mut depth = vec![0usize; bodies.len()];
    let _ = writeln!(
        out,
        "Body tree ({} links, {} moving joints):",
        bodies.len(),
        model.nq()
    );
    for (i, b) in bodies.iter().enumerate() {
        if let Some(p) = b.parent {
            depth[i] = depth[p] + 1;
        }
        let indent = "  ".repeat(depth[i] + 1);
        let joint = match (&b.joint, b.parent) {
            (_, None) => "(root)".to_string(),
            (JointKind::Fixed, _) => format!("fixed joint `{}`", b.joint_name),
            (JointKind::Revolute { axis }, _) | (JointKind::Prismatic { axis }, _) => {
                let kind = if matches!(b.joint, JointKind::Revolute { .. }) {
                    "revolute"
                } else {
                    "prismatic"
                };
                let limits = match (b.limits, kind) {
                    (Some((lo, hi)), "revolute") => {
                        format!("limits [{}, {}] deg", deg(lo), deg(hi))
                    }
                    (Some((lo, hi)), _) => format!("limits [{lo:.4}, {hi:.4}] m"),
                    (None, _) => "unlimited".to_string(),
                };
                format!(
                    "{kind} joint `{}`, axis ({:.4}, {:.4}, {:.4}), {limits}",
                    b.joint_name, axis[0], axis[1], axis[2]
                )
            }
        };
        let _ = writeln!(out, "{indent}{}  {joint}", b.name);
    }
}

fn muscles(model: &Model, out: &mut String) {
    let s = &model.subject;
    let _ = writeln!(
        out,
        "\nMuscles ({}), for the subject: age {}, sex {}, {}{}, length scale {:.4}{}:",
        model.muscles.len(),
        s.age.as_deref().unwrap_or("-"),
        s.sex.as_deref().unwrap_or("-"),
        s.height
            .map(|h| format!("height {h:.3} m"))
            .unwrap_or_else(|| "height: not given".into()),
        s.mass
            .map(|m| format!(", mass {m:.2} kg"))
            .unwrap_or_default(),
        s.length_scale,
        model
            .variant
            .as_deref()
            .map(|v| format!(", variant `{v}`"))
            .unwrap_or_default(),
    );
    let bodies = model.tree.bodies();
    for u in &model.muscles {
        let p = &u.muscle.params();
        let _ = writeln!(
            out,
            "  {}: F0 {:.1} N, L0 {:.4} m, Ls {:.4} m ({:.3} L0), pennation {:.2} deg, vmax {} L0/s",
            u.muscle.name,
            p.f0,
            p.l0,
            p.tendon_slack,
            p.tendon_slack / p.l0,
            p.pennation.to_degrees(),
            p.vmax
        );
        let _ = writeln!(
            out,
            "    tau_act {} s, tau_deact {} s, eps0_muscle {}, flen {}, k_pe {}, gamma {}, a_f {}, eps0_tendon {}, f_toe {}, k_toe {}",
            p.tau_act, p.tau_deact, p.eps0_muscle, p.flen, p.k_pe, p.gamma, p.a_f, p.eps0_tendon,
            p.f_toe, p.k_toe
        );
        let crosses: Vec<&str> = u
            .coordinates
            .iter()
            .map(|c| model.coordinates[*c].name.as_str())
            .collect();
        let points: Vec<String> = u
            .path
            .points
            .iter()
            .map(|pt| {
                let link = bodies.get(pt.body).map(|b| b.name.as_str()).unwrap_or("?");
                let cond = pt
                    .condition
                    .map(|c| {
                        format!(
                            " while {} in [{}, {}] deg",
                            model.tree.coordinate_names()[c.coordinate],
                            deg(c.min),
                            deg(c.max)
                        )
                    })
                    .unwrap_or_default();
                format!(
                    "{link} ({:.4}, {:.4}, {:.4}){cond}",
                    pt.local[0], pt.local[1], pt.local[2]
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "    crosses {}; path: {}",
            crosses.join(", "),
            points.join(" -> ")
        );
        if !u.acknowledged.is_empty() {
            let _ = writeln!(out, "    acknowledges: {}", u.acknowledged.join(", "));
        }
    }
}

/// The sweep angles (deg) from `from` to `to` in `step` steps, both ends included.
fn angles(from: f64, to: f64, step: f64) -> Vec<f64> {
    let n = (((to - from).abs() / step) - 1e-9).ceil().max(0.0) as usize;
    if n == 0 {
        return vec![from];
    }
    let h = (to - from) / n as f64;
    (0..=n).map(|i| from + h * i as f64).collect()
}

type Sweep = Vec<(f64, Vec<MuscleSample>)>;

fn sweep(model: &Model, joint: usize, posture: &[f64], degs: &[f64]) -> Result<Sweep, CliError> {
    let mut data = Data::new(model);
    let mut q = posture.to_vec();
    degs.iter()
        .map(|d| {
            q[joint] = d.to_radians();
            check::sample_muscles(model, &mut data, &q)
                .map(|s| (*d, s))
                .map_err(|e| CliError::Failed(e.to_string()))
        })
        .collect()
}

fn fiber(s: &Result<check::StaticState, musclesim::muscle::MuscleError>) -> f64 {
    s.as_ref().map(|s| s.fiber_length).unwrap_or(f64::NAN)
}

fn parse_map(text: Option<&str>) -> Result<BTreeMap<String, String>, CliError> {
    let mut map = BTreeMap::new();
    for item in text
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
    {
        let (ours, theirs) = item
            .split_once('=')
            .ok_or_else(|| CliError::Usage(format!("--map: `{item}` is not `ours=theirs`")))?;
        map.insert(ours.trim().to_string(), theirs.trim().to_string());
    }
    Ok(map)
}

/// Write one output file by the single-file rule, never over one of `inputs`.
fn write(path: &Path, bytes: &[u8], inputs: &[PathBuf]) -> Result<(), CliError> {
    write_file(path, bytes, inputs).map_err(|e| CliError::Io(e.to_string()))
}

pub fn run(sources: &Sources, a: InspectArgs) -> Result<i32, CliError> {
    if !(a.step_deg.is_finite() && a.step_deg > 0.0) {
        return Err(CliError::Usage(format!(
            "--step-deg must be a positive number, found {}",
            a.step_deg
        )));
    }
    if let Some(t) = a.tolerance.filter(|t| !(t.is_finite() && *t >= 0.0)) {
        return Err(CliError::Usage(format!(
            "--tolerance must be a non-negative number of metres, found {t}"
        )));
    }
    let opts = load_options(&a.subject, &a.model)?;
    let model = load_model(sources, &a.muscles, Some(&a.urdf), &opts)?;
    let mut inputs = vec![a.urdf.clone(), a.muscles.clone()];
    inputs.extend(a.compare.clone());
    inputs.extend(model.sources.iter().map(|s| PathBuf::from(&s.path)));
    let names = model.coordinate_names();
    let mut posture = parse_joint_list(a.posture.as_deref(), &names, "--posture")?;
    let at_default = not_named(&model, a.posture.as_deref());
    let default = model.default_q();
    for &i in &at_default {
        posture[i] = default[i];
    }
    let map = parse_map(a.map.as_deref())?;
    for ours in map.keys() {
        if model.muscle(ours).is_none() {
            return Err(CliError::Usage(format!(
                "--map: the model has no muscle `{ours}`; its muscles are {}",
                model.muscle_names().join(", ")
            )));
        }
    }
    if let Some(path) = &a.path_svg {
        let svg = path_svg(&model, &posture, a.path_muscles.as_deref())?;
        write(path, svg.as_bytes(), &inputs)?;
        eprintln!("wrote {}", path.display());
    }
    let joint = swept_joint(&model, a.joint.as_deref(), &names)?;

    let mut out = String::new();
    let _ = writeln!(out, "Model `{}`", model.name);
    let _ = writeln!(
        out,
        "{} (the sweeps are kinematic: it acts on none of them)",
        model.gravity_text()
    );
    let others: Vec<usize> = at_default
        .iter()
        .copied()
        .filter(|c| Some(*c) != joint)
        .collect();
    let _ = writeln!(
        out,
        "{}",
        model.defaults_text(&others, "not swept, not given by --posture")
    );
    body_tree(&model, &mut out);
    muscles(&model, &mut out);

    let Some(joint) = joint else {
        print!("{out}");
        if a.csv.is_some() || a.svg.is_some() || a.compare.is_some() {
            return Err(CliError::Usage(
                "no muscle crosses a revolute joint: nothing to sweep".into(),
            ));
        }
        return Ok(0);
    };
    let plan = Plan::new(&model, joint, posture, &a)?;
    let table = sweep(
        &model,
        joint,
        &plan.posture,
        &angles(plan.from, plan.to, a.step_deg),
    )?;
    plan.write_table(&mut out, &table);
    let (reference, verdict) = match &a.compare {
        Some(path) => {
            let (rows, cmp) = plan.compare(&mut out, sources, path, &map)?;
            let verdict = a.tolerance.map(|t| tolerance_verdict(&cmp, t, &mut out));
            (Some(rows), verdict)
        }
        None => (None, None),
    };
    print!("{out}");

    if let Some(path) = &a.csv {
        write(path, plan.csv(&table).as_bytes(), &inputs)?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &a.svg {
        let svg = plan.svg(reference.as_deref(), &map, path)?;
        write(path, svg.as_bytes(), &inputs)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(if verdict == Some(false) { 1 } else { 0 })
}

/// `--tolerance`: one line saying whether every compared moment arm and length lies within
/// `tolerance` m of the reference, naming the worst muscle; `false` beyond it, and when no
/// muscle was compared (nothing was shown to agree).
fn tolerance_verdict(cmp: &[check::MomentArmComparison], tolerance: f64, out: &mut String) -> bool {
    let worst = cmp.iter().max_by(|a, b| a.worst().total_cmp(&b.worst()));
    let Some(w) = worst else {
        let _ = writeln!(
            out,
            "beyond the tolerance of {tolerance:e} m: no muscle of the model is in the reference"
        );
        return false;
    };
    let within = w.worst() <= tolerance;
    let _ = writeln!(
        out,
        "{} the tolerance of {tolerance:e} m: largest difference {:.3e} m ({})",
        if within { "within" } else { "beyond" },
        w.worst(),
        w.muscle
    );
    within
}

/// The revolute joint to sweep: `--joint`, else the first revolute joint a muscle crosses
/// (`None` when no muscle crosses one).
fn swept_joint(
    model: &Model,
    joint: Option<&str>,
    names: &[&str],
) -> Result<Option<usize>, CliError> {
    let Some(j) = joint else {
        return Ok(model
            .muscles
            .iter()
            .flat_map(|u| u.coordinates.iter().copied())
            .find(|c| model.coordinates[*c].revolute));
    };
    let c = model.coordinate(j).ok_or_else(|| {
        CliError::Usage(format!(
            "--joint: no moving joint `{j}`; the joints are {}",
            names.join(", ")
        ))
    })?;
    if !model.coordinates[c.0].revolute {
        return Err(CliError::Usage(format!(
            "--joint: `{j}` is prismatic; inspect sweeps revolute joints"
        )));
    }
    Ok(Some(c.0))
}

/// One sweep: the joint, its range in degrees and the posture of the other joints.
struct Plan<'m> {
    model: &'m Model,
    joint: usize,
    jname: String,
    /// Every coordinate, rad or m (the swept one is overwritten at each angle).
    posture: Vec<f64>,
    from: f64,
    to: f64,
    /// The other joints' positions as shown (`knee_r = -20 deg`).
    posture_text: Vec<String>,
}

impl<'m> Plan<'m> {
    fn new(
        model: &'m Model,
        joint: usize,
        posture: Vec<f64>,
        a: &InspectArgs,
    ) -> Result<Plan<'m>, CliError> {
        let jname = model.coordinates[joint].name.clone();
        let (lo, hi) = model.coordinates[joint]
            .limits
            .unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
        // Limits in the file are radians: show and sweep them as the degrees they were meant
        // to be (rounded to 1e-6 deg, so -1.57079633 rad is -90 deg).
        let round = |x: f64| (x * 1e6).round() / 1e6;
        let from = a.from_deg.unwrap_or(round(lo.to_degrees()));
        let to = a.to_deg.unwrap_or(round(hi.to_degrees()));
        if !(from.is_finite() && to.is_finite()) {
            return Err(CliError::Usage(
                "--from-deg and --to-deg must be finite".into(),
            ));
        }
        if grid_points((to - from).abs(), a.step_deg, MAX_SWEEP_POINTS).is_none() {
            return Err(CliError::Usage(format!(
                "--step-deg {} over {from} to {to} deg gives {:.3e} angles, more than the limit of {MAX_SWEEP_POINTS}: use a --step-deg of at least {:.2e}",
                a.step_deg,
                (to - from).abs() / a.step_deg,
                musclesim::limits::round_up_3((to - from).abs() / (MAX_SWEEP_POINTS - 1) as f64)
            )));
        }
        let names = model.coordinate_names();
        let posture_text: Vec<String> = names
            .iter()
            .zip(&posture)
            .filter(|(n, _)| **n != jname)
            .map(|(n, v)| {
                if model.coordinates[model.coordinate(n).map(|c| c.0).unwrap_or(0)].revolute {
                    format!("{n} = {} deg", deg(*v))
                } else {
                    format!("{n} = {v:.4} m")
                }
            })
            .collect();
        Ok(Plan {
            model,
            joint,
            jname,
            posture,
            from,
            to,
            posture_text,
        })
    }

    /// The sweep table, one block per muscle.
    fn write_table(&self, out: &mut String, table: &Sweep) {
        let (jname, joint) = (&self.jname, self.joint);
        let _ = writeln!(
            out,
            "\nOver {jname} from {} to {} deg (other joints: {}):",
            self.from,
            self.to,
            if self.posture_text.is_empty() {
                "none".to_string()
            } else {
                self.posture_text.join(", ")
            }
        );
        let _ = writeln!(
            out,
            "  L^MT = musculotendon length; r = moment arm (> 0 moves {jname} positive); L^M rest / active = normalised fiber length in static equilibrium at the minimum activation / at a = 1; M_max = maximum isometric moment r F^T(a = 1)"
        );
        for (m, u) in self.model.muscles.iter().enumerate() {
            let _ = writeln!(
                out,
                "\n  {}\n  {:>9} {:>10} {:>10} {:>12} {:>14} {:>12}",
                u.muscle.name,
                "angle deg",
                "L^MT m",
                "r m",
                "L^M rest L0",
                "L^M active L0",
                "M_max N m"
            );
            for (d, s) in table {
                let s = &s[m];
                let _ = writeln!(
                    out,
                    "  {:>9.1} {:>10.5} {:>10.5} {:>12.4} {:>14.4} {:>12.3}",
                    d,
                    s.lmt,
                    s.arms[joint],
                    fiber(&s.rest),
                    fiber(&s.active),
                    s.max_isometric_moment(joint)
                );
            }
        }
    }

    /// `--compare`: the largest difference from the reference moment arms per muscle; the
    /// reference rows.
    fn compare(
        &self,
        out: &mut String,
        sources: &Sources,
        path: &Path,
        map: &BTreeMap<String, String>,
    ) -> Result<(Vec<check::ReferenceRow>, Vec<check::MomentArmComparison>), CliError> {
        let model = self.model;
        let text = sources.read(path).map_err(CliError::from_read)?.text;
        let rows = check::parse_moment_arm_reference(&text)
            .map_err(|e| CliError::Usage(format!("{}: {e}", path.display())))?;
        let cmp = check::compare_moment_arms(model, self.joint, &self.posture, &rows, map)
            .map_err(|e| CliError::Failed(e.to_string()))?;
        let lengths = rows.iter().any(|r| r.length.is_some());
        let _ = writeln!(
            out,
            "\nMoment arms{} about {} against {} (largest |ours - reference|):",
            if lengths { " and lengths" } else { "" },
            self.jname,
            path.display()
        );
        let _ = write!(
            out,
            "  {:<24} {:<24} {:>6} {:>14} {:>10} {:>12}",
            "muscle", "reference", "points", "max diff m", "at deg", "max |ref| m"
        );
        if lengths {
            let _ = write!(out, " {:>14} {:>10}", "length diff m", "at deg");
        }
        out.push('\n');
        for c in &cmp {
            let _ = write!(
                out,
                "  {:<24} {:<24} {:>6} {:>14.3e} {:>10.1} {:>12.5}",
                c.muscle,
                c.reference,
                c.points,
                c.max_difference,
                c.at.to_degrees(),
                c.max_reference
            );
            if let Some((d, at)) = c.length {
                let _ = write!(out, " {:>14.3e} {:>10.1}", d, at.to_degrees());
            }
            out.push('\n');
        }
        let missing: Vec<&str> = model
            .muscles
            .iter()
            .map(|u| u.muscle.name.as_str())
            .filter(|n| !cmp.iter().any(|c| c.muscle == *n))
            .collect();
        if !missing.is_empty() {
            let _ = writeln!(
                out,
                "  not in the reference (use --map ours=theirs): {}",
                missing.join(", ")
            );
        }
        Ok((rows, cmp))
    }

    /// `--csv`: the sweep table, one row per angle and muscle.
    fn csv(&self, table: &Sweep) -> String {
        let joint = self.joint;
        let mut csv = format!(
            "# {}\nangle_deg,muscle,mt_length_m,moment_arm_m,fiber_length_rest_norm,fiber_length_active_norm,max_isometric_moment_Nm\n",
            rcsv::comment(&format!(
                "musclesim inspect: model {}, joint {}, posture {}",
                self.model.name,
                self.jname,
                self.posture_text.join("; ")
            ))
        );
        for (d, s) in table {
            for (m, u) in self.model.muscles.iter().enumerate() {
                let s = &s[m];
                let _ = writeln!(
                    csv,
                    "{d},{},{},{},{},{},{}",
                    rcsv::field(&u.muscle.name),
                    s.lmt,
                    s.arms[joint],
                    fiber(&s.rest),
                    fiber(&s.active),
                    s.max_isometric_moment(joint)
                );
            }
        }
        csv
    }

    /// `--svg`: moment arms (with the reference's, dashed) and maximum isometric moments over
    /// the range at 1 deg.
    fn svg(
        &self,
        reference: Option<&[check::ReferenceRow]>,
        map: &BTreeMap<String, String>,
        path: &Path,
    ) -> Result<String, CliError> {
        let (jname, joint) = (&self.jname, self.joint);
        let fine = sweep(
            self.model,
            joint,
            &self.posture,
            &angles(self.from, self.to, 1.0),
        )?;
        let x_label = format!("{jname} (deg)");
        let mut arms = Chart::new(
            format!("Moment arms about {jname}"),
            x_label.clone(),
            "moment arm (m)",
        );
        let mut moments = Chart::new(
            format!("Maximum isometric moment about {jname}"),
            x_label,
            "moment (N·m)",
        );
        for (m, u) in self.model.muscles.iter().enumerate() {
            let name = &u.muscle.name;
            arms.series.push(Series::line(
                name.clone(),
                fine.iter().map(|(d, s)| (*d, s[m].arms[joint])).collect(),
                palette(m),
            ));
            moments.series.push(Series::line(
                name.clone(),
                fine.iter()
                    .map(|(d, s)| (*d, s[m].max_isometric_moment(joint)))
                    .collect(),
                palette(m),
            ));
            let Some(rows) = reference else {
                continue;
            };
            let theirs = map.get(name).unwrap_or(name);
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.muscle == theirs)
                .map(|r| (r.angle.to_degrees(), r.moment_arm))
                .collect();
            if !pts.is_empty() {
                arms.series.push(Series::dashed(
                    format!("{theirs} (reference)"),
                    pts,
                    palette(m),
                ));
            }
        }
        arms.hlines.push((0.0, String::new()));
        render_svg(&Figure::row(vec![arms, moments], 900, 600))
            .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))
    }
}

/// `--path-svg`: the paths of the chosen muscles at the posture, drawn in two projections of
/// the world frame (x-y and z-y): path points as dots, tangent points as rings, the on-surface
/// curves, and every surface the drawn muscles wrap over as a grey outline. Equal axes, so a
/// circle looks round.
fn path_svg(model: &Model, q: &[f64], which: Option<&str>) -> Result<String, CliError> {
    let chosen = chosen_muscles(model, which)?;
    let mut data = Data::new(model);
    fwd_position(model, q, &mut data).map_err(|e| CliError::Failed(e.to_string()))?;
    let views = [("front", 0, 1, "x (m)"), ("side", 2, 1, "z (m)")];
    let mut charts = Vec::new();
    for (title, h, v, x_label) in views {
        let mut chart = Chart::new(format!("{title} (world frame)"), x_label, "y (m)");
        surface_outlines(model, &data, &chosen, (h, v), &mut chart);
        for (i, &m) in chosen.iter().enumerate() {
            muscle_series(model, &data, q, m, (h, v), palette(i), &mut chart)?;
        }
        equal_axes(&mut chart);
        charts.push(chart);
    }
    render_svg(&Figure::row(charts, 560, 560)).map_err(|e| CliError::Failed(e.to_string()))
}

/// `--path-muscles a,b` resolved (default: every muscle).
fn chosen_muscles(model: &Model, which: Option<&str>) -> Result<Vec<usize>, CliError> {
    let Some(list) = which else {
        return Ok((0..model.muscles.len()).collect());
    };
    list.split(',')
        .map(|n| {
            model.muscle(n.trim()).map(|m| m.0).ok_or_else(|| {
                CliError::Usage(format!(
                    "--path-muscles: the model has no muscle `{}`; its muscles are {}",
                    n.trim(),
                    model.muscle_names().join(", ")
                ))
            })
        })
        .collect()
}

/// One muscle's path (with its on-surface curves) as a line, its points and tangent points as
/// markers.
fn muscle_series(
    model: &Model,
    data: &Data,
    q: &[f64],
    m: usize,
    (h, v): (usize, usize),
    color: musclesim::plot::Color,
    chart: &mut Chart,
) -> Result<(), CliError> {
    let unit = &model.muscles[m];
    let drawn = unit
        .path
        .drawn(data.kinematics(), data.joint_positions(q), 24)
        .ok_or_else(|| {
            CliError::Failed(format!(
                "the path of `{}` cannot be evaluated",
                unit.muscle.name
            ))
        })?;
    let (pts, wrap_of) = (&drawn.path.points, &drawn.path.wrap_of);
    let mut line = Vec::new();
    for k in 0..pts.len() {
        line.push((pts[k][h], pts[k][v]));
        let arc = match (wrap_of[k], wrap_of.get(k + 1)) {
            (Some(a), Some(Some(b))) if a == *b => drawn.arcs.iter().find(|(w, _)| *w == a),
            _ => None,
        };
        if let Some((_, curve)) = arc {
            line.extend(curve.iter().map(|p| (p[h], p[v])));
        }
    }
    let name = &unit.muscle.name;
    let points = |tangent: bool| {
        pts.iter()
            .zip(wrap_of)
            .filter(|(_, w)| w.is_some() == tangent)
            .map(|(p, _)| (p[h], p[v]))
            .collect::<Vec<_>>()
    };
    chart.series.push(Series::line(name.clone(), line, color));
    chart
        .series
        .push(Series::markers("", points(false), color, None));
    let tangents = points(true);
    if !tangents.is_empty() {
        chart.series.push(Series::markers(
            format!("{name} tangent points"),
            tangents,
            musclesim::plot::Color(0, 0, 0),
            None,
        ));
    }
    Ok(())
}

/// Grey outlines of the surfaces the chosen muscles wrap over (each once): a cylinder's two end
/// circles and four generators, a sphere's three great circles.
fn surface_outlines(
    model: &Model,
    data: &Data,
    chosen: &[usize],
    (h, v): (usize, usize),
    chart: &mut Chart,
) {
    use musclesim::geometry::wrap::Surface;
    use nalgebra::{Point3, Vector3};
    let mut seen: Vec<&str> = Vec::new();
    let mut outline = Vec::new();
    for w in chosen.iter().flat_map(|&m| &model.muscles[m].path.wraps) {
        if seen.contains(&w.name.as_str()) {
            continue;
        }
        seen.push(&w.name);
        let f = &data.kinematics().world[w.body];
        let to_world = |p: Vector3<f64>| f.point(&(w.pose * Point3::from(p)).coords);
        let circle = |r: f64, z: f64, axes: (usize, usize)| {
            (0..=48).map(move |k| {
                let a = std::f64::consts::TAU * k as f64 / 48.0;
                let mut p = Vector3::new(0.0, 0.0, z);
                p[axes.0] = r * a.cos();
                p[axes.1] = r * a.sin();
                p
            })
        };
        let mut curves: Vec<Vec<Vector3<f64>>> = Vec::new();
        match w.surface {
            Surface::Cylinder(c) => {
                let z = c.length / 2.0;
                curves.push(circle(c.radius, -z, (0, 1)).collect());
                curves.push(circle(c.radius, z, (0, 1)).collect());
                for k in 0..4 {
                    let a = std::f64::consts::FRAC_PI_2 * k as f64;
                    let (x, y) = (c.radius * a.cos(), c.radius * a.sin());
                    curves.push(vec![Vector3::new(x, y, -z), Vector3::new(x, y, z)]);
                }
            }
            Surface::Sphere(s) => {
                curves.push(circle(s.radius, 0.0, (0, 1)).collect());
                curves.push(circle(s.radius, 0.0, (1, 2)).collect());
                curves.push(circle(s.radius, 0.0, (0, 2)).collect());
            }
            Surface::Ellipsoid(e) => {
                // The three principal sections.
                for (i, j) in [(0, 1), (1, 2), (0, 2)] {
                    curves.push(
                        (0..=48)
                            .map(|k| {
                                let a = std::f64::consts::TAU * k as f64 / 48.0;
                                let mut p = Vector3::zeros();
                                p[i] = e.radii[i] * a.cos();
                                p[j] = e.radii[j] * a.sin();
                                p
                            })
                            .collect(),
                    );
                }
            }
            Surface::Torus { .. } => {}
        }
        for c in curves {
            outline.extend(c.into_iter().map(|p| {
                let p = to_world(p);
                (p[h], p[v])
            }));
            outline.push((f64::NAN, f64::NAN));
        }
    }
    if !outline.is_empty() {
        chart.series.push(Series::line(
            format!("surfaces ({})", seen.join(", ")),
            outline,
            musclesim::plot::Color(150, 150, 150),
        ));
    }
}

/// The same span on both axes, centred on the drawn points, with a margin.
fn equal_axes(chart: &mut Chart) {
    let pts = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for p in pts {
        lo = (lo.0.min(p.0), lo.1.min(p.1));
        hi = (hi.0.max(p.0), hi.1.max(p.1));
    }
    if !(lo.0.is_finite() && hi.0.is_finite()) {
        return;
    }
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-3) * 1.1;
    let (cx, cy) = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
    chart.x_range = Some((cx - span / 2.0, cx + span / 2.0));
    chart.y_range = Some((cy - span / 2.0, cy + span / 2.0));
}
