//! `burstcoast gait` end to end: the JSON shape, the files written, and one-line errors that write nothing.

mod cli;

use cli::{burstcoast, scratch};

#[test]
fn optimize_prints_the_documented_json_and_writes_tables_and_figures() {
    let out = scratch("gait-optimize");
    let o = out.to_str().expect("utf-8 path");
    let run = burstcoast(&[
        "gait",
        "optimize",
        "--database",
        "paper",
        "--speeds",
        "2,3",
        "--method",
        "fast",
        "--json",
        "--out",
        o,
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object");
    assert_eq!(v["database"], "paper");
    let speeds = v["speeds"].as_array().expect("speeds array");
    assert_eq!(speeds.len(), 2);
    assert_eq!(speeds[1]["target"], 3.0);
    for key in [
        "f", "A", "upper", "lower", "t_burst", "t_coast", "delta", "cot",
    ] {
        assert!(speeds[0]["burst_coast"][key].is_f64(), "burst_coast.{key}");
        assert!(speeds[0]["worst"][key].is_f64(), "worst.{key}");
    }
    for key in ["f", "A", "cot"] {
        assert!(speeds[0]["continuous"][key].is_f64(), "continuous.{key}");
    }
    let b = &speeds[0]["burst_coast"];
    assert!(b["lower"].as_f64() < Some(2.0) && b["upper"].as_f64() > Some(2.0));
    for name in [
        "fig6a_frequency",
        "fig6b_amplitude",
        "fig6c_speed_bounds",
        "fig6d_cot",
        "fig7a_cot_range",
        "fig7b_velocity",
    ] {
        let png = std::fs::read(out.join(format!("{name}.png"))).expect("png written");
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).expect("svg written");
        assert!(
            svg.contains("<svg") && svg.contains("L/s"),
            "{name}.svg lacks its axis unit"
        );
    }
    for name in [
        "optimal.csv",
        "optimal.json",
        "fig7b_series.csv",
        "search.txt",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("folder")
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().starts_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn assemble_writes_the_series_of_a_valid_gait_and_refuses_a_short_one() {
    let out = scratch("gait-assemble");
    let o = out.to_str().expect("utf-8 path");
    let ok = burstcoast(&[
        "gait",
        "assemble",
        "--database",
        "paper",
        "--frequency",
        "10",
        "--amplitude",
        "0.25",
        "--upper",
        "4.3",
        "--lower",
        "1",
        "--out",
        o,
        "--json",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    for name in [
        "gait.json",
        "series.csv",
        "velocity.png",
        "velocity.svg",
        "power.png",
        "power.svg",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let _ = std::fs::remove_dir_all(&out);
    let short = burstcoast(&[
        "gait",
        "assemble",
        "--database",
        "paper",
        "--frequency",
        "10",
        "--amplitude",
        "0.25",
        "--upper",
        "3.01",
        "--lower",
        "3",
        "--out",
        o,
    ]);
    assert!(!short.status.success());
    let err = String::from_utf8_lossy(&short.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("half a tail beat"), "{err}");
    assert!(!out.exists(), "nothing may be written on error");
}

#[test]
fn a_malformed_database_gets_one_line_and_nothing_is_written() {
    let db = scratch("gait-bad-db");
    let exported = burstcoast(&[
        "gait",
        "export",
        "--database",
        "paper",
        "--out",
        db.to_str().expect("utf-8"),
    ]);
    assert!(
        exported.status.success(),
        "{}",
        String::from_utf8_lossy(&exported.stderr)
    );
    let manifest = db.join("manifest.json");
    let text = std::fs::read_to_string(&manifest)
        .expect("manifest")
        .replacen("\"schema_version\": 2", "\"schema_version\": 7", 1);
    std::fs::write(&manifest, text).expect("edit");
    let out = scratch("gait-bad-out");
    let run = burstcoast(&[
        "gait",
        "optimize",
        "--database",
        db.to_str().expect("utf-8"),
        "--speeds",
        "1",
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("schema_version 7"), "{err}");
    assert!(!out.exists(), "nothing may be written on error");
    let _ = std::fs::remove_dir_all(&db);
}

#[test]
fn a_speed_out_of_reach_is_one_line() {
    let run = burstcoast(&[
        "gait",
        "optimize",
        "--database",
        "paper",
        "--speeds",
        "1,60",
        "--method",
        "fast",
    ]);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("60 L/s"), "{err}");
    let bad = burstcoast(&[
        "gait",
        "continuous",
        "--database",
        "paper",
        "--speeds",
        "-1",
    ]);
    assert!(!bad.status.success());
}
