//! Robustness: numerical faults give a result or a clear error (never a NaN, never a hang),
//! interrupted and failing writes leave previous results intact, hostile input is refused,
//! and results are bit-identical on any number of threads.

use std::path::{Path, PathBuf};
use std::process::Command;

use musclesim::compile::{compile, read_text, LoadOptions, TextSource};
use musclesim::integrate::ObserverAction;
use musclesim::reproduce::ModelFiles;
use musclesim::simulate::{ExcitationFn, Motion, RunConfig, SimError, Simulator};

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_musclesim"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("musclesim-faults-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped model with one muscle's attribute replaced.
fn edited(muscle: &str, attr: &str, value: &str) -> Result<musclesim::model::Model, String> {
    let f = ModelFiles::embedded();
    let mut text = f.muscles.text.clone();
    let start = text.find(&format!("<muscle name=\"{muscle}\"")).unwrap();
    let end = start + text[start..].find('>').unwrap();
    let tag = text[start..end].to_string();
    let new_tag = match tag.find(&format!(" {attr}=\"")) {
        Some(i) => {
            let j = i + attr.len() + 3;
            let k = j + tag[j..].find('"').unwrap();
            format!("{}{}{}", &tag[..j], value, &tag[k..])
        }
        None => format!("{tag} {attr}=\"{value}\""),
    };
    text.replace_range(start..end, &new_tag);
    let m = TextSource {
        name: "edited.xml".into(),
        text,
    };
    compile(
        &f.urdf,
        &m,
        &LoadOptions {
            variant: Some("none".into()),
            ..Default::default()
        },
    )
    .map(|(m, _)| m)
    .map_err(|d| d.to_string())
}

/// Run a 0.3 s isokinetic-like sweep with every muscle excited; Ok(final state) or the error.
fn sweep(model: &musclesim::model::Model, speed_deg_s: f64, u: f64) -> Result<Vec<f64>, SimError> {
    let mut cfg = RunConfig::new(model, 0.3);
    cfg.motions = vec![
        Motion::Locked((-20f64).to_radians()),
        Motion::Ramp {
            from: (15f64).to_radians(),
            to: (-45f64).to_radians(),
            speed: speed_deg_s.to_radians(),
        },
    ];
    cfg.excitations = vec![ExcitationFn::constant(u); model.muscles.len()];
    cfg.max_steps = 200_000;
    let mut sim = Simulator::new(model, cfg)?;
    let mut y = sim.initial_state()?;
    let mut finite = true;
    sim.run(&mut y, |v| {
        finite &= v.y_new().iter().all(|x| x.is_finite());
        ObserverAction::Continue
    })?;
    assert!(finite, "a NaN reached an accepted state");
    Ok(y)
}

#[test]
fn extreme_but_valid_parameters_give_a_result_or_a_clear_error() {
    let cases = [
        ("soleus", "l0", "0.001"),
        ("soleus", "f0", "1e6"),
        ("soleus", "pennation_deg", "89"),
        ("soleus", "tendon_slack_ratio", "50"),
        ("dorsiflexors", "l0", "0.001"),
        ("gastrocnemius", "pennation_deg", "89"),
    ];
    for (m, attr, v) in cases {
        let model = match edited(m, attr, v) {
            Ok(model) => model,
            // A parameter the model cannot take (89 deg exceeds the maximum pennation of the
            // constant-thickness model) is a load error naming the muscle and the parameter,
            // in the file's degrees, at the attribute.
            Err(e) => {
                assert!(
                    e.contains(m)
                        && e.contains("`pennation_deg` = 89 is above the maximum pennation")
                        && e.contains("out-of-range"),
                    "{m}.{attr}={v}: {e}"
                );
                continue;
            }
        };
        for (speed, u) in [(120.0, 1.0), (2000.0, 1.0), (120.0, 0.0)] {
            match sweep(&model, speed, u) {
                Ok(y) => assert!(y.iter().all(|x| x.is_finite()), "{m}.{attr}={v}"),
                Err(e) => {
                    let s = e.to_string();
                    assert!(
                        s.contains("t = ") && (s.contains(m) || s.contains("state")),
                        "{m}.{attr}={v}: unclear error: {s}"
                    );
                }
            }
        }
    }
}

#[test]
fn excitation_exactly_zero_and_one_and_fast_ramps_work() {
    let f = ModelFiles::embedded();
    let (model, _) = compile(&f.urdf, &f.muscles, &LoadOptions::default()).unwrap();
    for (speed, u) in [(2000.0, 0.0), (2000.0, 1.0), (30.0, 1.0)] {
        let y = sweep(&model, speed, u).unwrap_or_else(|e| panic!("{speed} deg/s, u = {u}: {e}"));
        assert!(y.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn the_step_limit_is_an_error_that_says_so() {
    let f = ModelFiles::embedded();
    let (model, _) = compile(&f.urdf, &f.muscles, &LoadOptions::default()).unwrap();
    let mut cfg = RunConfig::new(&model, 1.0);
    cfg.motions = vec![Motion::Locked(-0.35), Motion::Locked(0.0)];
    cfg.excitations = vec![ExcitationFn::constant(1.0); model.muscles.len()];
    cfg.max_steps = 5;
    let mut sim = Simulator::new(&model, cfg).unwrap();
    let mut y = sim.initial_state().unwrap();
    let e = sim
        .run(&mut y, |_| ObserverAction::Continue)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("step limit") && e.contains("t = ") && e.contains("soleus.activation"),
        "{e}"
    );
}

/// Start `reproduce` into `out` with every file write slowed, and return once its own staging
/// folder (in `dir`) holds a file: the process is then mid-write.
fn slowed_reproduce_mid_write(dir: &Path, out: &Path) -> std::process::Child {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(bin());
    // The child must start with the default action for the signals the test sends, whatever
    // the test itself inherited: a shell starts background jobs with SIGINT ignored and `nohup`
    // ignores SIGHUP, and musclesim (rightly) leaves an inherited "ignore" alone.
    // SAFETY: between fork and exec only async-signal-safe `signal` calls are made.
    unsafe {
        cmd.pre_exec(|| {
            for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                libc::signal(sig, libc::SIG_DFL);
            }
            Ok(())
        });
    }
    let child = cmd
        .args([
            "reproduce",
            "--quiet",
            "--no-choices",
            "--variant",
            "best-fit",
            "--out",
        ])
        .arg(out)
        .env("MUSCLESIM_SLOW_WRITE_MS", "200")
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    // Its own staging folder: the name carries its PID (`.<name>.new.<host>.<pid>.<start>`).
    let ours = format!(".{}.", child.id());
    while !std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .any(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            name.contains(".new.")
                && name.contains(&ours)
                && std::fs::read_dir(e.path())
                    .map(|r| r.count() > 0)
                    .unwrap_or(false)
        })
    {
        assert!(
            start.elapsed().as_secs() < 60,
            "the slowed run never started writing"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

#[test]
fn a_killed_reproduce_leaves_the_previous_results_intact() {
    let d = tmp("kill");
    let out = d.join("results");
    let ok = Command::new(bin())
        .args([
            "reproduce",
            "--quiet",
            "--no-choices",
            "--variant",
            "literal",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let before = std::fs::read(out.join("report.md")).unwrap();
    let mut child = slowed_reproduce_mid_write(&d, &out);
    child.kill().unwrap(); // SIGKILL
    let _ = child.wait();
    assert_eq!(std::fs::read(out.join("report.md")).unwrap(), before);
    // SIGKILL cannot be caught: its staging folder stays, until a later run on this host sees
    // that its process is gone and removes it.
    let stale = staging_folders(&d);
    assert_eq!(stale.len(), 1, "{stale:?}");
    // A staging folder of another host (a shared file system) is never removed.
    let foreign = d.join(".results.new.some-other-host.1.1");
    std::fs::create_dir(&foreign).unwrap();
    // SIGINT, SIGTERM, SIGHUP: the previous results stay and the staging folder is removed.
    for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
        let child = slowed_reproduce_mid_write(&d, &out);
        let pid = child.id() as i32;
        // SAFETY: sending a signal to our own child process.
        unsafe {
            libc::kill(pid, sig);
        }
        let status = child.wait_with_output().unwrap().status;
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(status.signal(), Some(sig), "dies of the signal {sig}");
        assert_eq!(std::fs::read(out.join("report.md")).unwrap(), before);
        assert_eq!(
            staging_folders(&d),
            vec![foreign.clone()],
            "after signal {sig}: the stale one is gone, ours removed, the other host's kept"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The hidden staging folders in `dir`, sorted.
fn staging_folders(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains(".new."))
        .map(|e| e.path())
        .collect();
    v.sort();
    v
}

#[test]
fn an_unwritable_folder_is_a_clear_error_and_nothing_partial() {
    let d = tmp("ro");
    let file_in_the_way = d.join("not-a-dir");
    std::fs::write(&file_in_the_way, "x").unwrap();
    let o = Command::new(bin())
        .args([
            "reproduce",
            "--quiet",
            "--no-choices",
            "--variant",
            "literal",
            "--out",
        ])
        .arg(file_in_the_way.join("results"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("cannot write") && err.contains("not-a-dir"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn hostile_xml_is_refused() {
    let f = ModelFiles::embedded();
    let laughs = "<?xml version=\"1.0\"?>\n<!DOCTYPE lolz [<!ENTITY lol \"lol\"><!ENTITY lol2 \"&lol;&lol;&lol;\">]>\n<robot name=\"&lol2;\"/>";
    let e = compile(
        &TextSource {
            name: "a.urdf".into(),
            text: laughs.into(),
        },
        &f.muscles,
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("doctype-refused"), "{e}");
    let xxe = "<?xml version=\"1.0\"?>\n<!DOCTYPE r [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>\n<robot name=\"&x;\"/>";
    let e = compile(
        &TextSource {
            name: "a.urdf".into(),
            text: xxe.into(),
        },
        &f.muscles,
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("doctype-refused"), "{e}");
    let deep = format!(
        "<robot name=\"r\">{}{}</robot>",
        "<a>".repeat(10_000),
        "</a>".repeat(10_000)
    );
    let e = compile(
        &TextSource {
            name: "a.urdf".into(),
            text: deep,
        },
        &f.muscles,
        &LoadOptions::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("nesting-too-deep"), "{e}");
}

#[test]
fn files_over_the_size_cap_are_refused_before_reading() {
    let d = tmp("big");
    let p = d.join("big.urdf");
    let f = std::fs::File::create(&p).unwrap();
    f.set_len(65 * 1024 * 1024).unwrap(); // sparse
    let e = read_text(Path::new(&p)).unwrap_err().to_string();
    assert!(e.contains("file-too-large"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn results_are_bit_identical_on_any_number_of_threads() {
    let mut outputs = Vec::new();
    for jobs in ["1", "2", "3"] {
        let o = Command::new(bin())
            .args(["reproduce", "--json", "--jobs", jobs])
            .output()
            .unwrap();
        assert!(o.status.success());
        let mut v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["run"]["wall_seconds"] = serde_json::Value::Null;
        outputs.push(v.to_string());
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[0], outputs[2]);
    // And the files of two runs are byte-identical.
    let d = tmp("det");
    for name in ["a", "b"] {
        let o = Command::new(bin())
            .args([
                "reproduce",
                "--quiet",
                "--no-choices",
                "--variant",
                "literal",
                "--out",
            ])
            .arg(d.join(name))
            .output()
            .unwrap();
        assert!(o.status.success());
    }
    for f in [
        "report.md",
        "table3.csv",
        "results.json",
        "fig3_twitch.svg",
        "fig3_twitch.png",
    ] {
        assert_eq!(
            std::fs::read(d.join("a").join(f)).unwrap(),
            std::fs::read(d.join("b").join(f)).unwrap(),
            "{f}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}
