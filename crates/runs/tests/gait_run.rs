//! A closed-loop burst-and-coast run at reduced resolution: two bouts whose thresholds are crossed
//! in order, power only while the tail beats, a run killed part-way that resumes to the same bytes,
//! and bad gaits refused with one line naming the field.

use std::path::{Path, PathBuf};

use runs::{Outcome, Quiet, RunOptions};

const GAIT: &str = r#"
[fish]
length = 0.02

[kinematics]
frequency = 10.0
alpha = 0.11

[window]
cells_per_length = 50
ahead = 0.5
behind = 1.5
half_height = 0.75

[run]
duration = 4.0
checkpoint_interval = 0.1
picture_interval = 0.05

[gait]
upper = 0.016
lower = 0.012
bouts = 2
"#;

const UPPER: f64 = 0.016;
const LOWER: f64 = 0.012;
const RAMP: f64 = 0.05;

fn scratch(name: &str, text: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("burstcoast-gait-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let case = dir.join("case.toml");
    std::fs::write(&case, text).unwrap();
    (dir, case)
}

/// The rows of a CSV file (after its `#` lines) as numbers, with the header.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

#[test]
fn two_bouts_cross_their_thresholds_in_order_and_resume_to_the_same_bytes() {
    let (dir, case) = scratch("loop", GAIT);
    let (whole, broken) = (dir.join("whole"), dir.join("broken"));
    let done = runs::run_file(&case, &whole, &RunOptions::default(), &Quiet).unwrap();
    let Outcome::Summary(summary) = done else {
        panic!("{done:?}")
    };
    let gait = &summary["gait"];
    assert_eq!(gait["bouts_swum"], 2);
    assert_eq!(gait["ended"], "bouts");

    let (h, bouts) = table(&whole.join("bouts.csv"));
    assert_eq!(bouts.len(), 2);
    let [start, coast, end] = ["start_s", "coast_start_s", "end_s"].map(|n| column(&h, n));
    let [e_max, e_min] = ["estimate_max_m_s", "estimate_min_m_s"].map(|n| column(&h, n));
    for (k, b) in bouts.iter().enumerate() {
        assert!(b[start] < b[coast] && b[coast] < b[end], "{b:?}");
        assert!(
            b[coast] - b[start] >= RAMP && b[end] - b[coast] >= RAMP,
            "{b:?}"
        );
        assert!(b[e_max] >= UPPER && b[e_min] <= LOWER, "{b:?}");
        if k > 0 {
            assert_eq!(bouts[k - 1][end], b[start]);
        }
    }

    // Power: while the body is straight in a coast (after the straightening), P vanishes but for
    // the discretisation, next to the power of the bursts.
    let (sh, samples) = table(&whole.join("samples.csv"));
    let [t, p] = ["time_s", "power_W_m"].map(|n| column(&sh, n));
    let mean = |from: f64, to: f64| {
        let v: Vec<f64> = samples
            .iter()
            .filter(|s| s[t] >= from && s[t] < to)
            .map(|s| s[p])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    for b in &bouts {
        let burst = mean(b[start], b[coast]);
        let straight = mean(b[coast] + RAMP, b[end]);
        assert!(burst > 0.0);
        assert!(straight.abs() < 0.01 * burst, "{straight} vs {burst}");
    }

    let kill = RunOptions {
        resume: false,
        stop_after: Some(900),
    };
    let stopped = runs::run_file(&case, &broken, &kill, &Quiet).unwrap();
    assert!(matches!(stopped, Outcome::Stopped { .. }), "{stopped:?}");
    let resume = RunOptions {
        resume: true,
        stop_after: None,
    };
    runs::run_file(&case, &broken, &resume, &Quiet).unwrap();
    for name in ["samples.csv", "bouts.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(whole.join(name)).unwrap(),
            std::fs::read(broken.join(name)).unwrap(),
            "{name}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_gaits_are_refused_naming_the_field_and_write_nothing() {
    for (from, to, field) in [
        ("lower = 0.012", "lower = 0.016", "gait.lower"),
        ("bouts = 2", "bouts = 0", "gait.bouts"),
        ("bouts = 2", "bouts = 2\nramp = -0.1", "gait.ramp"),
        ("alpha = 0.11", "alpha = 0.11\nstop = 0.5", "gait:"),
        (
            "bouts = 2",
            "bouts = 2\ntime_constant = 0.1",
            "gait.time_constant",
        ),
        (
            "[run]",
            "[motion]\nkind = \"tow\"\nspeed = 0.02\n[run]",
            "gait:",
        ),
    ] {
        assert!(GAIT.contains(from), "{from}");
        let (dir, case) = scratch("bad", &GAIT.replace(from, to));
        let out = dir.join("out");
        let err = runs::run_file(&case, &out, &RunOptions::default(), &Quiet).unwrap_err();
        let message = err.to_string();
        assert!(message.contains(field), "{to}: {message}");
        assert!(!message.contains('\n'), "{message}");
        assert!(!out.exists(), "{to}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
