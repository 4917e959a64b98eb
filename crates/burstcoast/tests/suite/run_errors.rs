//! Bad input and failing runs: one-line messages naming the field, nothing written, and a
//! divergence that stops the run while keeping its last good checkpoint.

use crate::common;
use common::{CHANNEL, run_err, run_ok, scratch, write_case};

#[test]
fn a_bad_case_names_its_field_and_writes_nothing() {
    let dir = scratch("bad_case");
    let out = dir.join("out");
    for (from, to, field) in [
        (
            "viscosity = 1e-4",
            "viscosity = -1",
            "fluid.viscosity: -1 is not allowed",
        ),
        (
            "viscosity = 1e-4",
            "viscosity = 1e-4\nsalinity = 35",
            "fluid.salinity: unknown key",
        ),
        ("radius = 0.03", "radius = 0.2", "bodies[0]:"),
        (
            "checkpoint_interval = 10",
            "checkpoint_interval = 10\n[numerics]\ncfl = 2.0",
            "numerics.cfl:",
        ),
        ("[grid]\ncells = [32, 16]", "[grid]", "grid.cells: missing"),
        (
            "cells = [32, 16]",
            "cells = [4294967292, 4294967292]",
            "grid.cells: [4294967292, 4294967292] is not allowed",
        ),
        (
            "cells = [32, 16]",
            "cells = [3000000, 1000000]",
            "grid.cells: [3000000, 1000000] needs about",
        ),
        (
            "y_low = { type = \"slip\" }\ny_high = { type = \"slip\" }\n[[bodies]]\nshape = \"circle\"\ncentre = [0.1, 0.081]",
            "y_low = { type = \"periodic\" }\ny_high = { type = \"periodic\" }\n[[bodies]]\nshape = \"circle\"\ncentre = [0.1, 0.01]",
            "bodies[0]: at step 0, t = 0.000000e0, its extent",
        ),
        (
            "[reference]",
            "[refinement]\nlevels = 9\n[reference]",
            "refinement.levels: 9 is not allowed",
        ),
        (
            "[reference]",
            "[refinement]\nlevels = 1\nband = 3\n[reference]",
            "refinement.band: 3 is not allowed; expected at least 4 cells",
        ),
        (
            "[reference]",
            "[refinement]\nlevels = 1\nregion_low = [0.05, 0.05]\n[reference]",
            "refinement.region_high: missing",
        ),
        (
            "[reference]",
            "[refinement]\nlevels = 2\nband = 40\n[reference]",
            "refinement.levels[1]:",
        ),
    ] {
        assert!(CHANNEL.contains(from), "{from}");
        let case = write_case(&dir, &CHANNEL.replace(from, to));
        let err = run_err(&case, &out, &[]);
        assert!(err.contains(field), "{to:?}: {err:?}");
        assert!(!out.exists(), "{to:?} created the output directory");
    }
}

#[test]
fn a_body_that_moves_out_of_the_box_stops_the_run() {
    let dir = scratch("body_leaves");
    let out = dir.join("out");
    let case = CHANNEL.replace(
        "radius = 0.03",
        "radius = 0.03\nmotion = { type = \"uniform\", velocity = [0.0, 0.05] }",
    );
    let err = run_err(&write_case(&dir, &case), &out, &[]);
    assert!(err.contains("bodies[0]: at step"), "{err}");
    assert!(err.contains("last good checkpoint"), "{err}");
    assert!(!out.join("summary.json").exists());
}

#[test]
fn an_unconverged_pressure_stops_the_run_unless_it_may_go_on() {
    let dir = scratch("unconverged");
    let strict = CHANNEL.replace(
        "checkpoint_interval = 10",
        "checkpoint_interval = 10\n[numerics]\npressure_tolerance = 1e-17",
    );
    let err = run_err(&write_case(&dir, &strict), &dir.join("strict"), &[]);
    assert!(
        err.contains("numerics.pressure_tolerance:") && err.contains("V-cycles"),
        "{err}"
    );
    let lenient = strict.replace(
        "pressure_tolerance = 1e-17",
        "pressure_tolerance = 1e-17\npressure_unconverged = \"warn\"",
    );
    let out = dir.join("lenient");
    run_ok(&write_case(&dir, &lenient), &out, &[]);
    let forces = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let header: Vec<&str> = forces.lines().next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|c| *c == "unconverged_solves")
        .unwrap();
    let rows: Vec<f64> = forces
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect();
    assert!(rows.iter().all(|&n| n == 2.0), "both solves of every step");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["pressure_unconverged_solves"].as_f64(),
        Some(rows.iter().sum())
    );
}

#[test]
fn an_existing_run_is_never_overwritten_and_other_cases_are_refused() {
    let dir = scratch("existing_run");
    let out = dir.join("out");
    let case = write_case(&dir, &CHANNEL.replace("end_time = 2.0", "end_time = 0.5"));
    run_ok(&case, &out, &[]);
    let before = std::fs::read(out.join("forces.csv")).unwrap();
    let err = run_err(&case, &out, &[]);
    assert!(err.contains("already holds a run"), "{err}");
    let other = write_case(&dir, &CHANNEL.replace("radius = 0.03", "radius = 0.025"));
    let err = run_err(&other, &out, &["--resume"]);
    assert!(err.contains("different case"), "{err}");
    assert_eq!(std::fs::read(out.join("forces.csv")).unwrap(), before);
}

#[test]
fn divergence_stops_the_run_and_keeps_the_last_checkpoint() {
    let dir = scratch("divergence");
    let out = dir.join("out");
    // A body accelerating at 1 m/s² against a velocity scale of 1e-4 m/s: the solver's
    // divergence bound (10³ times the scale) is crossed once the body passes 0.1 m/s at t = 0.1 s.
    let case = CHANNEL
        .replace(
            "radius = 0.03",
            "radius = 0.03\nmotion = { type = \"accelerating\", acceleration = [1.0, 0.0] }",
        )
        .replace(
            "checkpoint_interval = 10",
            "checkpoint_interval = 5\n[numerics]\nvelocity_scale = 1e-4\ndt_max = 0.005",
        )
        .replace("velocity = [0.1, 0.0] }", "velocity = [0.0, 0.0] }")
        .replace(
            "type = \"uniform\"\nvelocity = [0.1, 0.0]",
            "type = \"rest\"",
        );
    let case = write_case(&dir, &case);
    let err = run_err(&case, &out, &[]);
    assert!(err.contains("diverged at step"), "{err}");
    assert!(err.contains("last good checkpoint"), "{err}");
    let kept: Vec<_> = std::fs::read_dir(out.join("checkpoints"))
        .unwrap()
        .collect();
    assert!(!kept.is_empty());
    assert!(!out.join("summary.json").exists());
}
