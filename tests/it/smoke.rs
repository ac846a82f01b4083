use musclesim::compile::*;
use musclesim::protocol::*;
use musclesim::subject::SubjectRequest;
use std::path::Path;

#[test]
fn smoke_study() {
    for variant in ["literal", "best-fit"] {
        let opts = LoadOptions {
            subject: SubjectRequest::new("young", "male"),
            variant: Some(variant.into()),
            ..Default::default()
        };
        let (m, _) = load_files(Path::new("models/thelen2003/muscles.xml"), None, &opts).unwrap();
        let text = std::fs::read_to_string("models/thelen2003/protocols.xml").unwrap();
        let (pf, _) = musclesim::spec::protocols::parse("protocols.xml", &text).unwrap();
        let (study, _) = prepare(&m, &pf).unwrap();
        let t = std::time::Instant::now();
        let out = run_study(
            &m,
            &study,
            &RunOptions {
                rtol: std::env::var("RTOL").ok().map(|s| s.parse().unwrap()),
                atol: std::env::var("ATOL").ok().map(|s| s.parse().unwrap()),
                ..Default::default()
            },
        )
        .unwrap();
        println!("{variant}: {:?} {:?}", t.elapsed(), out.stats);
        for (k, v) in &out.values {
            if !k.contains("angle") && !k.contains("time\"") {
                println!("  {k} = {v:.5}");
            }
        }
    }
}
