//! Database files: a round trip of the surrogate, and one-line errors for malformed databases.

use std::path::PathBuf;

use gait::{Database, surrogate};

/// A fresh folder holding the surrogate's files, edited by `edit(name, contents)`.
fn written(tag: &str, edit: impl Fn(&str, String) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gait-db-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    let db = surrogate::paper().expect("the surrogate builds");
    for (name, contents) in db.to_files().expect("encodable") {
        std::fs::write(dir.join(&name), edit(&name, contents)).expect("write");
    }
    dir
}

fn load_error(tag: &str, edit: impl Fn(&str, String) -> String) -> String {
    let dir = written(tag, edit);
    let err = Database::load(&dir).expect_err("malformed").to_string();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(!err.contains('\n'), "not one line: {err}");
    err
}

#[test]
fn the_surrogate_survives_a_round_trip_through_files() {
    let dir = written("roundtrip", |_, c| c);
    let loaded = Database::load(&dir).expect("loads");
    let _ = std::fs::remove_dir_all(&dir);
    let original = surrogate::paper().expect("builds");
    assert_eq!(loaded.manifest, original.manifest);
    assert_eq!(loaded.bursts.len(), 40);
    for (f, a) in [(3.3, 0.12), (10.0, 0.2), (17.9, 0.33)] {
        let (x, y) = (
            loaded.burst(f, a).expect("inside"),
            original.burst(f, a).expect("inside"),
        );
        assert!((x.terminal_velocity / y.terminal_velocity - 1.0).abs() < 1e-12);
        assert!((x.terminal_power / y.terminal_power - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_missing_grid_point_is_named() {
    let err = load_error("missing", |name, c| {
        if name == "bursts.csv" {
            c.lines()
                .filter(|l| !l.starts_with("6,0.1,"))
                .map(|l| format!("{l}\n"))
                .collect()
        } else {
            c
        }
    });
    assert!(
        err.contains("incomplete") && err.contains("f = 6 Hz") && err.contains("alpha = 0.1"),
        "{err}"
    );
}

#[test]
fn a_coast_that_speeds_up_is_refused() {
    let err = load_error("accelerating", |name, c| {
        if name == "coast.csv" {
            let mut lines: Vec<String> = c.lines().map(str::to_string).collect();
            let fields: Vec<String> = lines[10].split(',').map(str::to_string).collect();
            lines[10] = format!("{},{},{}", fields[0], 1.0, fields[2]);
            lines.join("\n") + "\n"
        } else {
            c
        }
    });
    assert!(err.contains("coast velocity must decrease"), "{err}");
}

#[test]
fn a_header_without_its_unit_is_refused() {
    let err = load_error("unit", |name, c| {
        if name == "bursts.csv" {
            c.replacen("terminal_velocity [m/s]", "terminal_velocity", 1)
        } else {
            c
        }
    });
    assert!(err.contains("terminal_velocity [m/s]"), "{err}");
}

#[test]
fn an_unknown_schema_version_is_refused() {
    let err = load_error("schema", |name, c| {
        if name == "manifest.json" {
            c.replacen("\"schema_version\": 2", "\"schema_version\": 3", 1)
        } else {
            c
        }
    });
    assert!(err.contains("schema_version 3 is not supported"), "{err}");
}

#[test]
fn queries_outside_the_grid_are_errors_not_extrapolations() {
    let db = surrogate::paper().expect("builds");
    let (a_lo, a_hi) = db.amplitude_range();
    assert!(db.burst(1.9, 0.2).is_err());
    assert!(db.burst(18.1, 0.2).is_err());
    assert!(db.burst(10.0, a_lo * 0.99).is_err());
    assert!(db.burst(10.0, a_hi * 1.01).is_err());
    assert!(db.burst(2.0, a_lo).is_ok() && db.burst(18.0, a_hi).is_ok());
}

#[test]
fn the_surrogate_is_calibrated_to_the_papers_bout() {
    let db = surrogate::paper().expect("builds");
    let l = db.fish().length_m;
    let a = gait::kinematics::tail_amplitude(0.11, gait::kinematics::WAVELENGTH);
    let sw = 10.0 * a * l * l / surrogate::VISCOSITY;
    let u = surrogate::reynolds_prefactor() * sw.powf(4.0 / 3.0) * surrogate::VISCOSITY / l;
    assert!((u / l - 3.9).abs() < 1e-12, "{}", u / l);
    for b in &db.bursts {
        let cp = b.terminal_power
            / (1000.0 * l.powi(3) * b.frequency.powi(3) * (b.amplitude * l).powi(2));
        assert!((cp - 0.65).abs() < 1e-12);
    }
}

/// The surrogate recast as a 2D database with a burst time series (schema 2).
fn two_dimensional_with_series() -> Database {
    let mut db = surrogate::paper().expect("builds");
    db.manifest.fish.dimension = 2;
    let series = db
        .bursts
        .iter()
        .flat_map(|b| {
            (0..5).map(move |k| gait::database::BurstSample {
                frequency: b.frequency,
                alpha: b.alpha,
                time: 0.1 * f64::from(k),
                velocity: b.terminal_velocity * (1.0 - (-f64::from(k)).exp()),
                power: b.terminal_power,
                thrust: (k > 0).then_some(1e-3),
            })
        })
        .collect();
    db.with_series(series).expect("a valid series")
}

#[test]
fn a_two_dimensional_database_with_series_survives_a_round_trip() {
    let db = two_dimensional_with_series();
    let dir = std::env::temp_dir().join(format!("gait-db-2d-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    for (name, contents) in db.to_files().expect("encodable") {
        if name == "bursts.csv" {
            assert!(contents.starts_with("frequency [Hz],alpha [1],amplitude [L],terminal_velocity [m/s],terminal_power [W/m],terminal_thrust [N/m]"), "{contents}");
        }
        std::fs::write(dir.join(&name), contents).expect("write");
    }
    let loaded = Database::load(&dir).expect("loads");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(loaded.manifest, db.manifest);
    assert_eq!(loaded.series.len(), 200);
    let one = loaded.burst_series(10.0, 0.12);
    assert_eq!(one.len(), 5);
    assert_eq!(one[0].thrust, None);
    assert!((one[4].velocity / db.burst_series(10.0, 0.12)[4].velocity - 1.0).abs() < 1e-12);
}

#[test]
fn a_series_out_of_time_order_or_off_the_grid_is_refused() {
    let db = surrogate::paper().expect("builds");
    let sample = |f: f64, t: f64| gait::database::BurstSample {
        frequency: f,
        alpha: 0.1,
        time: t,
        velocity: 0.01,
        power: 1e-4,
        thrust: None,
    };
    let err = db
        .clone()
        .with_series(vec![sample(6.0, 0.2), sample(6.0, 0.1)])
        .expect_err("time goes back")
        .to_string();
    assert!(err.contains("does not follow"), "{err}");
    let err = db
        .with_series(vec![sample(7.0, 0.1)])
        .expect_err("not a grid point")
        .to_string();
    assert!(err.contains("no such burst"), "{err}");
}

#[test]
fn a_two_dimensional_table_headed_in_three_dimensional_units_is_refused() {
    let db = two_dimensional_with_series();
    let dir = std::env::temp_dir().join(format!("gait-db-2du-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    for (name, contents) in db.to_files().expect("encodable") {
        std::fs::write(dir.join(&name), contents.replace("[W/m]", "[W]")).expect("write");
    }
    let err = Database::load(&dir).expect_err("wrong unit").to_string();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(err.contains("terminal_power [W/m]"), "{err}");
}
