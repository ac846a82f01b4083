use musclesim::compile::*;
use musclesim::protocol::*;
use musclesim::subject::SubjectRequest;
use std::path::Path;

#[test]
#[ignore]
fn smoke_study() {
    let rt: Vec<f64> = std::env::var("RTOLS")
        .unwrap_or("1e-7".into())
        .split(',')
        .map(|s| s.parse().unwrap())
        .collect();
    for age in ["young", "old"] {
        for r in &rt {
            let opts = LoadOptions {
                subject: SubjectRequest::new(age, "male"),
                variant: Some("best-fit".into()),
                ..Default::default()
            };
            let (m, _) =
                load_files(Path::new("models/thelen2003/muscles.xml"), None, &opts).unwrap();
            let text = std::fs::read_to_string("models/thelen2003/protocols.xml").unwrap();
            let (pf, _) = musclesim::spec::protocols::parse("protocols.xml", &text).unwrap();
            let (mut study, _) = prepare(&m, &pf).unwrap();
            if std::env::var("ROS").is_ok() {
                study.integrator.method = musclesim::spec::protocols::IntegratorMethod::Rosenbrock;
            }
            if let Ok(h) = std::env::var("HMAX") {
                study.integrator.max_step = h.parse().unwrap();
            }
            let t0 = std::time::Instant::now();
            let out = run_study(
                &m,
                &study,
                &RunOptions {
                    protocol: Some("twitch".into()),
                    rtol: Some(*r),
                    atol: Some(r * 1e-2),
                    ..Default::default()
                },
            )
            .unwrap();
            println!(
                "{age} rtol {r:e} {:?}: steps {} DF CT {:.4} HRT {:.4} PF CT {:.4} HRT {:.4}",
                t0.elapsed(),
                out.stats.steps,
                out.values["twitch.df.contraction_time"] * 1e3,
                out.values["twitch.df.half_relaxation_time"] * 1e3,
                out.values["twitch.pf.contraction_time"] * 1e3,
                out.values["twitch.pf.half_relaxation_time"] * 1e3
            );
        }
    }
}
