//! Draws the four Thelen (2003) muscle curves at the Table 1 young and old parameters into
//! `docs/` (SVG and PNG): active force-length (Eq. 4), passive force-length (Eq. 3), tendon
//! force-strain (Eq. 5) and force-velocity (Eqs. 6-7, at full activation).
//!
//! Run from the repository root: `cargo run --release --example muscle_curves`.

use musclesim::muscle::{
    active_force_length, force_velocity, passive_force_length, tendon_force_strain, Muscle,
    MuscleParams, MuscleSettings,
};
use musclesim::plot::{palette, render_png, render_svg, Chart, Figure, Series};
use musclesim::report::output::write_file_atomic;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Table 2 soleus; Table 1 young and old.
    let young = MuscleParams::young_adult(3150.0, 0.03, 0.264, 25f64.to_radians());
    let old = MuscleParams::old_adult(3150.0, 0.03, 0.264, 25f64.to_radians());
    let settings = MuscleSettings {
        passive_force_below_optimal: musclesim::muscle::PassiveForceBelowOptimal::AsPrinted,
        ..MuscleSettings::default()
    };
    let my = Muscle::new("young", young.clone(), settings.clone())?;
    let mo = Muscle::new("old", old.clone(), settings)?;
    let grid = |a: f64, b: f64, n: usize| (0..=n).map(move |i| a + (b - a) * i as f64 / n as f64);

    let mut fl = Chart::new(
        "Eq. 4: active force-length",
        "fiber length / L0",
        "force / F0",
    );
    fl.series.push(Series::line(
        "young and old (gamma = 0.45)",
        grid(0.3, 1.7, 280)
            .map(|l| (l, active_force_length(l, young.gamma)))
            .collect(),
        palette(0),
    ));
    let mut fpe = Chart::new(
        "Eq. 3: passive force-length",
        "fiber length / L0",
        "force / F0",
    );
    for (k, (label, p)) in [("young (eps0M = 0.6)", &young), ("old (eps0M = 0.5)", &old)]
        .into_iter()
        .enumerate()
    {
        fpe.series.push(Series::line(
            label,
            grid(0.8, 1.7, 180)
                .map(|l| (l, passive_force_length(l, p.eps0_muscle, p.k_pe)))
                .collect(),
            palette(k),
        ));
    }
    let mut ft = Chart::new(
        "Eq. 5: tendon force-strain",
        "tendon strain (%)",
        "force / F0",
    );
    ft.series.push(Series::line(
        "young and old (eps0T = 0.04)",
        grid(-0.005, 0.05, 220)
            .map(|e| (100.0 * e, tendon_force_strain(&my, e)))
            .collect(),
        palette(0),
    ));
    ft.vlines
        .push((100.0 * my.toe_strain(), "end of toe region".into()));
    let mut fv = Chart::new(
        "Eqs. 6-7: force-velocity, full activation",
        "fiber velocity (L0/s, + = lengthening)",
        "force / (a f_l F0)",
    );
    for (k, (label, m)) in [
        ("young (Vmax 10 L0/s, Flen 1.4)", &my),
        ("old (Vmax 8 L0/s, Flen 1.8)", &mo),
    ]
    .into_iter()
    .enumerate()
    {
        let vmax = m.params().vmax;
        let shape = m.force_velocity_shape();
        fv.series.push(Series::line(
            label,
            grid(-10.0, 6.0, 320)
                .map(|v| (v, force_velocity(v / vmax, 1.0, &shape)))
                .filter(|(_, f)| *f >= 0.0)
                .collect(),
            palette(k),
        ));
    }
    let fig = Figure {
        panels: vec![fl, fpe, ft, fv],
        columns: 2,
        width: 1500,
        height: 1000,
    };
    std::fs::create_dir_all("docs")?;
    write_file_atomic(
        "docs/muscle_curves.svg".as_ref(),
        render_svg(&fig)?.as_bytes(),
    )?;
    write_file_atomic("docs/muscle_curves.png".as_ref(), &render_png(&fig)?)?;
    println!("wrote docs/muscle_curves.svg and docs/muscle_curves.png");
    Ok(())
}
