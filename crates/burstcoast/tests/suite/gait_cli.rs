//! `burstcoast gait` end to end: the JSON shape, the files written, and one-line errors that write nothing.

use crate::cli;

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

/// Runs `burstcoast ARGS`, asserting success; returns stdout.
fn ok(args: &[&str]) -> String {
    let run = burstcoast(args);
    assert!(
        run.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    String::from_utf8(run.stdout).expect("utf-8")
}

/// Runs `burstcoast ARGS`, asserting a one-line error containing `word`; returns it.
fn fails(args: &[&str], word: &str) -> String {
    let run = burstcoast(args);
    assert_eq!(run.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&run.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(word), "{args:?}: {err}");
    err
}

#[test]
fn speed_writes_the_table_and_the_figure_of_u_shaped_metabolic_costs() {
    let out = scratch("gait-speed");
    let o = out.to_str().expect("utf-8 path");
    let text = ok(&[
        "gait",
        "speed",
        "--database",
        "paper",
        "--basal",
        "6e-5",
        "--muscle-efficiency",
        "0.25",
        "--speeds",
        "0.5,1,1.5,2,2.5,3,3.5,4,5,6",
        "--method",
        "fast",
        "--json",
        "--out",
        o,
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).expect("one JSON object");
    for name in [
        "speed.csv",
        "speed.json",
        "speed_cot.png",
        "speed_cot.svg",
        "speed_cot_mechanical.png",
        "speed_cot_mechanical.svg",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    let svg = std::fs::read_to_string(out.join("speed_cot.svg")).expect("svg");
    assert!(svg.contains("metabolic") && svg.contains("L/s"));
    let svg = std::fs::read_to_string(out.join("speed_cot_mechanical.svg")).expect("svg");
    assert!(svg.contains("mechanical only") && svg.contains("L/s"));
    assert_eq!(v["cost"]["muscle_efficiency"], 0.25);
    assert_eq!(v["cost"]["basal_fish_power"], 6e-5);
    let speeds = v["speeds"].as_array().expect("speeds");
    assert_eq!(speeds.len(), 10);
    // With the resting rate going on while coasting, (CoT_met - CoT/eta) U = P_b/(m g) at every speed, for
    // both gaits.
    let basal_term = |s: &serde_json::Value, gait: &str| {
        let g = &s[gait];
        let met = g["metabolic_cot"].as_f64().expect("metabolic");
        let cot = g["cot"].as_f64().expect("mechanical");
        (met - cot / 0.25) * s["target"].as_f64().expect("target")
    };
    let first = basal_term(&speeds[0], "burst_coast");
    for s in speeds {
        for gait in ["burst_coast", "continuous"] {
            let term = basal_term(s, gait);
            assert!(
                (term / first - 1.0).abs() < 1e-9,
                "{gait}: {term} vs {first}"
            );
        }
    }
    // The least-cost speeds are interior, and each is below its neighbours' costs on the grid.
    for gait in ["burst_coast", "continuous"] {
        let best = &v["optimal_speed"][gait];
        assert!(best["scan_edge"].is_null(), "{gait}: {best}");
        let u = best["speed"].as_f64().expect("speed");
        assert!(u > 0.5 && u < 6.0, "{gait}: {u}");
        let cost = best["cost"].as_f64().expect("cost");
        let key = if gait == "burst_coast" {
            "burst_coast"
        } else {
            "continuous"
        };
        assert!(
            speeds
                .iter()
                .all(|s| s[key]["metabolic_cot"].as_f64().expect("cost") >= cost * (1.0 - 1e-12))
        );
    }
    assert!(
        v["comparison"]["text"]
            .as_str()
            .expect("text")
            .contains("Li et al. (2021")
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_two_dimensional_database_needs_the_depth_of_the_fish_for_a_basal_rate() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/2d-64");
    let out = scratch("gait-speed-2d");
    let o = out.to_str().expect("utf-8 path");
    fails(
        &[
            "gait",
            "speed",
            "--database",
            data,
            "--basal",
            "6e-5",
            "--out",
            o,
        ],
        "--depth",
    );
    assert!(!out.exists(), "nothing may be written on error");
    let text = ok(&[
        "gait",
        "speed",
        "--database",
        data,
        "--basal",
        "6e-5",
        "--depth",
        "0.001",
        "--speeds",
        "2,3,4",
        "--method",
        "fast",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(v["cost"]["basal_unit"], "W/m");
    assert!((v["cost"]["basal"].as_f64().expect("basal") / 0.06 - 1.0).abs() < 1e-12);
    fails(
        &[
            "gait",
            "speed",
            "--database",
            "paper",
            "--basal",
            "6e-5",
            "--depth",
            "0.001",
        ],
        "--depth",
    );
    fails(
        &[
            "gait",
            "optimize",
            "--database",
            "paper",
            "--speeds",
            "1",
            "--muscle-efficiency",
            "1.5",
        ],
        "--muscle-efficiency",
    );
    fails(
        &[
            "gait",
            "speed",
            "--database",
            "paper",
            "--basal",
            "clarke-johnston",
        ],
        "--temperature",
    );
}

#[test]
fn optimize_honours_the_limits_flags_what_binds_and_writes_the_profile() {
    let out = scratch("gait-limits");
    let profile = out.join("profile.csv");
    let text = ok(&[
        "gait",
        "optimize",
        "--database",
        "paper",
        "--speeds",
        "1,2",
        "--max-frequency",
        "8",
        "--min-burst",
        "0.2",
        "--profile",
        profile.to_str().expect("utf-8"),
        "--bouts",
        "4",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(v["limits"]["max_frequency"]["value"], 8.0);
    let mut at_min_burst = 0;
    for s in v["speeds"].as_array().expect("speeds") {
        let b = &s["burst_coast"];
        let t_burst = b["t_burst"].as_f64().expect("t_B");
        assert!(b["f"].as_f64() <= Some(8.0) && t_burst >= 0.2);
        assert!(s["continuous"]["f"].as_f64() <= Some(8.0));
        // A burst of exactly --min-burst is flagged as that limit binding, naming the flag.
        let flags = b["flags"].as_array().expect("flags");
        let flagged = flags.iter().any(|f| {
            f["kind"] == "constraint"
                && f["end"] == "burst_minimum"
                && f["limit"] == "min_burst"
                && f["message"]
                    .as_str()
                    .is_some_and(|m| m.contains("--min-burst"))
        });
        assert_eq!(flagged, (t_burst / 0.2 - 1.0).abs() < 1e-6, "{flags:?}");
        at_min_burst += usize::from(flagged);
    }
    assert!(at_min_burst > 0, "the limit binds at 2 L/s");
    let csv = std::fs::read_to_string(&profile).expect("profile.csv");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("profile.json")).expect("json"))
            .expect("profile JSON");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2 * 4 * 2);
    for (k, p) in doc["profiles"]
        .as_array()
        .expect("profiles")
        .iter()
        .enumerate()
    {
        let mine: Vec<&Vec<&str>> = rows.iter().skip(8 * k).take(8).collect();
        let number = |r: &Vec<&str>, i: usize| r[i].parse::<f64>().expect("number");
        let time: f64 = mine.iter().map(|r| number(r, 4)).sum();
        let distance: f64 = mine.iter().map(|r| number(r, 9)).sum();
        let mean = p["mean_speed"].as_f64().expect("mean");
        assert!((distance / time / mean - 1.0).abs() < 1e-9);
        assert!((mean / p["target"].as_f64().expect("target") - 1.0).abs() < 1e-6);
        for r in mine.iter().filter(|r| r[2] == "burst") {
            assert!(number(r, 5) <= 8.0 && number(r, 4) >= 0.2, "{r:?}");
        }
    }
    fails(
        &[
            "gait",
            "optimize",
            "--database",
            "paper",
            "--speeds",
            "5",
            "--max-frequency",
            "3",
        ],
        "--max-frequency 3 Hz binds",
    );
    fails(
        &[
            "gait",
            "optimize",
            "--database",
            "paper",
            "--speeds",
            "1",
            "--max-acceleration",
            "0",
        ],
        "--max-acceleration",
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn an_optimum_on_the_top_of_the_grid_and_the_half_beat_is_flagged_in_the_table() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/2d-64");
    let text = ok(&["gait", "optimize", "--database", data, "--speeds", "3,5"]);
    assert!(text.contains("f+") && text.contains("tB"), "{text}");
    assert!(
        text.contains("extend the database to higher frequencies"),
        "{text}"
    );
    assert!(text.contains("half a tail beat"), "{text}");
}

#[test]
fn swim_refuses_what_it_cannot_run_with_one_line_and_writes_nothing() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let shipped = root.join("data/2d-64");
    let no_sweep = scratch("gait-swim-no-sweep");
    std::fs::create_dir_all(&no_sweep).unwrap();
    for file in [
        "manifest.json",
        "bursts.csv",
        "coast.csv",
        "glide_drag.csv",
        "burst_series.csv",
    ] {
        std::fs::copy(shipped.join(file), no_sweep.join(file)).unwrap();
    }
    let shipped = shipped.to_str().expect("utf-8 path").to_string();
    let no_sweep = no_sweep.to_str().expect("utf-8 path").to_string();
    for (database, speeds, extra, expected) in [
        (no_sweep.as_str(), "3", None, "holds no sweep.toml"),
        (shipped.as_str(), "50", None, "--speeds:"),
        (
            shipped.as_str(),
            "3",
            Some("--bouts=0"),
            "--bouts: 0 is not allowed",
        ),
        (
            shipped.as_str(),
            "-1",
            None,
            "--speeds: -1 is not a positive speed",
        ),
        (
            shipped.as_str(),
            "3",
            Some("--jobs=0"),
            "--jobs: 0 is not allowed",
        ),
    ] {
        let out = scratch("gait-swim-refused");
        let o = out.to_str().expect("utf-8 path");
        let speeds = format!("--speeds={speeds}");
        let mut args = vec!["gait", "swim", "--database", database, &speeds, "--out", o];
        args.extend(extra);
        let run = burstcoast(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
