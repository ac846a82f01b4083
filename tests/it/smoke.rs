use musclesim::compile::*;
use musclesim::protocol::*;
use musclesim::subject::SubjectRequest;
use std::path::Path;

/// Work per protocol (a development aid: `cargo test --release --test it smoke -- --ignored --nocapture`).
#[test]
#[ignore]
fn work_per_protocol() {
    let opts = LoadOptions {
        subject: SubjectRequest::new("young", "male"),
        ..Default::default()
    };
    let (m, _) = load_files(Path::new("models/thelen2003/muscles.xml"), None, &opts).unwrap();
    let text = std::fs::read_to_string("models/thelen2003/protocols.xml").unwrap();
    let (pf, _) = musclesim::spec::protocols::parse("protocols.xml", &text).unwrap();
    let (study, _) = prepare(&m, &pf).unwrap();
    for p in &pf.protocols {
        let t0 = std::time::Instant::now();
        let out = run_study(
            &m,
            &study,
            &RunOptions {
                protocol: Some(p.name.value.clone()),
                skip_series: true,
                ..Default::default()
            },
        )
        .unwrap();
        println!(
            "{:<24} {:>8.2?} {:?}",
            p.name.value,
            t0.elapsed(),
            out.stats
        );
    }
}
