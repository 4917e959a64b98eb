//! `burstcoast database fit` end to end on synthetic databases: the files and plots written, the fitted
//! rate, and the one-line error that writes nothing when the database has no burst time series.

use crate::cli;
use crate::synthetic;

use cli::{burstcoast, scratch};
use std::path::Path;

use gait::database::BurstEntry;
use gait::{Database, surrogate};
use synthetic::{with_series, write};

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("written")).expect("JSON")
}

const PANELS: [&str; 9] = [
    "fig5a_velocity_t_star",
    "fig5a_velocity_t_f",
    "fig5a_velocity_t_f_A",
    "fig5a_velocity_t_UT_L",
    "fig5b_power_t_star",
    "fig5c_reynolds_swimming",
    "fig5d_power_coefficient",
    "fig5d_inset_power_coefficient_reynolds",
    "fig5e_reynolds_map",
];

#[test]
fn fit_writes_the_tables_the_json_and_every_panel_into_database_fit() {
    let dir = scratch("fit-3d");
    write(&with_series(surrogate::paper().expect("builds"), 4.2), &dir);
    let run = burstcoast(&["database", "fit", dir.to_str().expect("utf-8")]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(stdout.trim().lines().count(), 1, "{stdout}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON line");
    let a = summary["a"].as_f64().expect("a");
    assert!((a / 4.2 - 1.0).abs() < 1e-9, "{a}");
    assert_eq!(summary["best_time_scale"], "t_star");
    let out = dir.join("fit");
    let fit = read_json(&out.join("fit.json"));
    assert_eq!(fit["database"], "paper");
    assert!((fit["velocity"]["rate"].as_f64().expect("rate") / 4.2 - 1.0).abs() < 1e-9);
    assert!(fit["velocity"]["r_squared"].as_f64() > Some(1.0 - 1e-12));
    let k = fit["reynolds_swimming"]["exponent"].as_f64().expect("k");
    assert!((k - 4.0 / 3.0).abs() < 1e-10, "{k}");
    assert!((fit["power_coefficient"]["mean"].as_f64().expect("C_P") - 0.65).abs() < 1e-12);
    assert_eq!(fit["time_scales"].as_array().map(Vec::len), Some(4));
    assert!(fit["constant_power"]["rms_late"].as_f64() < Some(1e-12));
    assert!(
        fit["forms"]["power_coefficient"]
            .as_str()
            .is_some_and(|s| s.contains("L^3"))
    );
    let cases = std::fs::read_to_string(out.join("fit_cases.csv")).expect("cases");
    assert_eq!(cases.lines().count(), 41);
    assert!(cases.starts_with(
        "frequency [Hz],alpha [1],amplitude [L],terminal_velocity [m/s],terminal_power [W],terminal_thrust [N],"
    ));
    for name in [
        "t_star_end [1]",
        "power_coefficient [1]",
        "reynolds_terminal [1]",
        "swimming_number [1]",
        "reynolds_wave [1]",
        "thrust_star [1]",
        "power_star [1]",
    ] {
        assert!(
            cases.lines().next().is_some_and(|h| h.contains(name)),
            "{name}"
        );
    }
    let series = std::fs::read_to_string(out.join("fit_series.csv")).expect("series");
    assert!(series.starts_with("frequency [Hz],alpha [1],time [s],t_star [1]"));
    for panel in PANELS {
        for ext in ["png", "svg"] {
            let path = out.join(format!("{panel}.{ext}"));
            assert!(
                path.metadata().is_ok_and(|m| m.len() > 1000),
                "{}",
                path.display()
            );
        }
    }
    // No terminal thrust in the surrogate: no T*_T map.
    assert!(!out.join("fig5f_thrust_map.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_two_dimensional_database_with_thrust_gets_per_depth_units_and_the_thrust_map() {
    let base = surrogate::paper().expect("builds");
    let mut manifest = base.manifest.clone();
    manifest.fish.dimension = 2;
    let bursts: Vec<BurstEntry> = base
        .bursts
        .iter()
        .map(|b| BurstEntry {
            terminal_thrust: Some(1e-4 * b.frequency),
            ..*b
        })
        .collect();
    let db = Database::new(
        manifest,
        bursts,
        base.coast_samples.clone(),
        base.glide_drag.clone(),
    )
    .expect("valid");
    let dir = scratch("fit-2d");
    write(&with_series(db, 7.5), &dir.join("db"));
    let out = dir.join("elsewhere");
    let run = burstcoast(&[
        "database",
        "fit",
        dir.join("db").to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let fit = read_json(&out.join("fit.json"));
    assert_eq!(fit["dimension"], 2);
    assert!((fit["velocity"]["rate"].as_f64().expect("rate") / 7.5 - 1.0).abs() < 1e-9);
    assert!(
        fit["forms"]["power_coefficient"]
            .as_str()
            .is_some_and(|s| s.contains("W/m") && s.contains("L^2"))
    );
    let cases = std::fs::read_to_string(out.join("fit_cases.csv")).expect("cases");
    assert!(cases.contains("terminal_power [W/m],terminal_thrust [N/m]"));
    for ext in ["png", "svg"] {
        assert!(out.join(format!("fig5f_thrust_map.{ext}")).exists());
    }
    assert!(!dir.join("db").join("fit").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_database_without_series_is_refused_in_one_line_and_nothing_is_written() {
    let dir = scratch("fit-noseries");
    write(&surrogate::paper().expect("builds"), &dir);
    let run = burstcoast(&["database", "fit", dir.to_str().expect("utf-8")]);
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("tables.burst_series"), "{stderr}");
    assert!(run.stdout.is_empty());
    assert!(!dir.join("fit").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
