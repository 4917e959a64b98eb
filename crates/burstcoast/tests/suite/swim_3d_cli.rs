//! `burstcoast run` on 3D swimming cases (`dimension = 3`): the start of a bout (the fish moves
//! forward, held level by forces that stay small against its thrust), its outputs in 3D units, a
//! killed run resumed to the same series, a tow sweep's glide curve in newtons, 3D-only input
//! refused by name, and a fish read from an STL surface.

use crate::common;

use common::{assert_refused, assert_same_files, run_ok, scratch, write_case};

/// The start of a 3D bout: 50 cells per body length (the fewest the body's width allows), a short
/// box, the first 0.02 s at 10 Hz.
const BOUT_3D: &str = r#"
dimension = 3
[fish]
length = 0.02
segments = 64
[kinematics]
frequency = 10.0
alpha = 0.11
[window]
cells_per_length = 50
ahead = 0.5
behind = 0.5
half_height = 0.4
half_depth = 0.2
[numerics]
kernel_width = 1.0
[run]
duration = 0.02
checkpoint_interval = 0.005
picture_interval = 0.01
field_times = [0.01]
"#;

fn column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = head
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"));
    lines
        .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_3d_bout_starts_forward_held_level_and_writes_3d_units() {
    let dir = scratch("swim-3d");
    let case = write_case(&dir, BOUT_3D);
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let text = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    assert!(text.starts_with("# burstcoast swimming run; SI (3D: N, W, J, kg)"));
    let thrust = column(&text, "thrust_N");
    let speed = column(&text, "speed_m_s");
    let x = column(&text, "x_m");
    assert!(
        x.last().unwrap() < &x[0] && speed.last().unwrap() > &0.0,
        "the fish must move forward (towards −x)"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["dimension"], 3);
    assert_eq!(summary["units"], "SI (3D: N, W, J, kg)");
    // The volume against the straight body's ∫ π w h ds, computed here independently by the
    // midpoint rule on s = L u² (64 midline intervals: the trapezoid rule's snout error).
    let l: f64 = 0.02;
    let (mut v, n) = (0.0, 200_000);
    for k in 0..n {
        let u = (k as f64 + 0.5) / n as f64;
        let s = u * u;
        let w = if s < 0.04 {
            (0.08 * s - s * s).max(0.0).sqrt()
        } else if s < 0.95 {
            0.04 - 0.03 * ((s - 0.04) / 0.91).powi(2)
        } else {
            0.01 * (1.0 - s) / 0.05
        };
        let h = 0.08 * (1.0 - ((s - 0.51) / 0.51f64).powi(2)).max(0.0).sqrt();
        v += std::f64::consts::PI * w * h * l.powi(3) * 2.0 * u / n as f64;
    }
    let volume = summary["body"]["volume_m3"].as_f64().unwrap();
    assert!((volume - v).abs() < 3e-3 * v, "{volume} vs {v}");
    assert!((summary["mass_kg"].as_f64().unwrap() - 1000.0 * volume).abs() < 1e-12);
    // A body symmetric about its horizontal plane needs (almost) no holding.
    let held = &summary["held"];
    let peak = held["max_thrust_N"].as_f64().unwrap();
    let csv_peak = thrust.iter().fold(0.0, |a: f64, b| a.max(b.abs()));
    assert!(peak > 0.0 && (peak - csv_peak).abs() < 1e-6 * peak);
    let heave = held["max_heave_force_N"].as_f64().unwrap();
    assert!(
        heave < 1e-3 * peak,
        "heave {heave} against the thrust {peak}"
    );
    for key in ["max_roll_moment_Nm", "max_pitch_moment_Nm"] {
        let m = held[key].as_f64().unwrap();
        assert!(
            m < 1e-3 * peak * l,
            "{key} {m} against thrust × L {}",
            peak * l
        );
    }
    for f in [
        "fields/t-000.0100.vti",
        "vortex-cores/t-000.0100.png",
        "vorticity/t-000.0000.png",
        "vorticity.gif",
        "plots/fig4b_speed.png",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
}

#[test]
fn a_3d_fish_on_a_refined_level_swims_as_the_uniform_grid_of_its_finest_cells() {
    // 26 cells per length with one refined level round the fish (52 on it) against 52 everywhere,
    // in a deeper box (the refined box keeps two base cells clear of the top and bottom) and with
    // more water ahead (the box holds the straight body and 0.05 L round it); pressure solves to
    // 1e-6, since the peak thrust is the impulsive start's first step. The speeds are compared at
    // the uniform run's last sample (the two runs' last steps need not end at the same time).
    // Measured: peak thrust 1.80373e-4 against 1.80213e-4 N, speed at 0.02 s 3.31805e-3 against
    // 3.31895e-3 m/s.
    let dir = scratch("swim-3d-refined");
    let uniform = BOUT_3D
        .replace("cells_per_length = 50", "cells_per_length = 52")
        .replace("ahead = 0.5", "ahead = 1.0")
        .replace("half_depth = 0.2", "half_depth = 0.3")
        .replace(
            "kernel_width = 1.0",
            "kernel_width = 1.0\npressure_tolerance = 1e-6",
        );
    let refined = uniform.replace("cells_per_length = 52", "cells_per_length = 26")
        + "[refinement]\nlevels = 1\nband = 4\nmargin = 0.05\n";
    let mut results = Vec::new();
    for (name, text) in [("uniform", &uniform), ("refined", &refined)] {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).unwrap();
        let out = sub.join("out");
        run_ok(&write_case(&sub, text), &out, &[]);
        let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
        let thrust = column(&csv, "thrust_N")
            .iter()
            .fold(0.0, |a: f64, &b| a.max(b));
        results.push((thrust, column(&csv, "time_s"), column(&csv, "speed_m_s")));
    }
    let (tu, tr) = (results[0].0, results[1].0);
    let (time, uu) = (*results[0].1.last().unwrap(), *results[0].2.last().unwrap());
    // The refined run's speed at that time, linearly between its samples.
    let (times, speeds) = (&results[1].1, &results[1].2);
    let k = times
        .partition_point(|&t| t < time)
        .clamp(1, times.len() - 1);
    let w = (time - times[k - 1]) / (times[k] - times[k - 1]);
    let ur = speeds[k - 1] + w * (speeds[k] - speeds[k - 1]);
    assert!((tr - tu).abs() < 1e-3 * tu, "peak thrust {tr} against {tu}");
    assert!((ur - uu).abs() < 1e-3 * uu, "final speed {ur} against {uu}");
    for f in ["fields/t-000.0100.vti", "fields/level-1/t-000.0100.vti"] {
        assert!(dir.join("refined/out").join(f).is_file(), "missing {f}");
    }
}

#[test]
fn a_killed_3d_run_resumes_to_the_same_series() {
    let dir = scratch("swim-3d-resume");
    let case = write_case(&dir, BOUT_3D);
    let whole = dir.join("whole");
    run_ok(&case, &whole, &[]);
    let broken = dir.join("broken");
    run_ok(&case, &broken, &["--stop-after", "9"]);
    run_ok(&case, &broken, &["--resume"]);
    assert_same_files(&whole, &broken, &["samples.csv", "vorticity.gif"]);
}

#[test]
fn bad_3d_input_names_the_field_and_writes_nothing() {
    let dir = scratch("swim-3d-errors");
    let edits = [
        ("half_depth = 0.2", "half_depth = 0.1", "window.half_depth"),
        ("dimension = 3", "dimension = 4", "dimension"),
        ("dimension = 3", "dimension = 2", "window.half_depth"),
        (
            "cells_per_length = 50",
            "cells_per_length = 40",
            "window.cells_per_length",
        ),
        (
            "segments = 64",
            "segments = 64\n[fish.height]\nmax_half_height = -0.01",
            "height.max_half_height",
        ),
        (
            "segments = 64",
            "segments = 64\n[fish.height]\nfin_start = 0.8",
            "height.fin_half_height",
        ),
        (
            "segments = 64",
            "segments = 64\n[fish.height]\nfin_start = 0.3\nfin_half_height = 0.1",
            "height.fin_start",
        ),
    ];
    assert_refused(&dir, BOUT_3D, &edits);
}

#[test]
fn a_3d_tow_sweep_writes_its_glide_curve_in_newtons() {
    let dir = scratch("swim-3d-tow-sweep");
    let sweep = BOUT_3D
        .replace(
            "alpha = 0.11",
            "alpha = 0.0\n[motion]\nkind = \"tow-sweep\"\nspeeds = [0.02, 0.04]\ntravel = 0.1",
        )
        .replace("half_height = 0.4", "half_height = 0.3");
    let case = write_case(&dir, &sweep);
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let text = std::fs::read_to_string(out.join("glide.csv")).unwrap();
    assert!(text.contains("; 3D\n"), "{text}");
    let drag = column(&text, "drag_N");
    let cd = column(&text, "drag_coefficient");
    assert_eq!(drag.len(), 2);
    assert!(
        drag[0] > 0.0 && drag[1] > drag[0] && cd[1] < cd[0],
        "drag must rise and C_D fall with speed: {drag:?} {cd:?}"
    );
    assert!(out.join("glide_fit.json").is_file());
}

/// Writes the built-in fish as an STL surface of `rings` × `around` points into `dir/name`.
fn fish_mesh(dir: &std::path::Path, name: &str, rings: &str, around: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_burstcoast"))
        .args([
            "fish-mesh",
            "--out",
            path.to_str().unwrap(),
            "--rings",
            rings,
            "--around",
            around,
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    path
}

#[test]
fn a_fish_read_from_an_stl_surface_swims_as_the_profiled_fish_it_was_made_from() {
    let dir = scratch("swim-3d-mesh");
    fish_mesh(&dir, "fish.stl", "100", "32");
    // 52 cells per length: the inscribed mesh is a little thinner than 4 cells at 50.
    let base = BOUT_3D.replace("cells_per_length = 50", "cells_per_length = 52");
    let meshed = base.replace("segments = 64", "segments = 64\nmesh = \"fish.stl\"");
    let (plain_out, mesh_out) = (dir.join("plain"), dir.join("meshed"));
    run_ok(&write_case(&dir, &base), &plain_out, &[]);
    run_ok(&write_case(&dir, &meshed), &mesh_out, &[]);
    let summary = |out: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    };
    let (a, b) = (summary(&plain_out), summary(&mesh_out));
    let mass = b["mass_kg"].as_f64().unwrap() / a["mass_kg"].as_f64().unwrap();
    // The mesh's sections are inscribed polygons of 32 sides: (π/32)²/2 ≈ 0.5 % thinner.
    assert!(mass < 1.0 && mass > 0.99, "mass ratio {mass}");
    let speed = |out: &std::path::Path| {
        let text = std::fs::read_to_string(out.join("samples.csv")).unwrap();
        *column(&text, "speed_m_s").last().unwrap()
    };
    let (ua, ub) = (speed(&plain_out), speed(&mesh_out));
    // A body 0.5 % thinner and lighter swims within a few per cent of the same speed.
    assert!(
        ua > 0.0 && ((ub - ua) / ua).abs() < 0.03,
        "{ub} vs {ua} m/s"
    );
}

#[test]
fn bad_meshes_and_a_mesh_beside_a_height_or_in_2d_are_refused_by_name() {
    let dir = scratch("swim-3d-mesh-errors");
    let stl = fish_mesh(&dir, "fish.stl", "40", "16");
    // The same surface with its last facet dropped: open.
    let mut bytes = std::fs::read(&stl).unwrap();
    let count = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) - 1;
    bytes[80..84].copy_from_slice(&count.to_le_bytes());
    bytes.truncate(84 + 50 * count as usize);
    std::fs::write(dir.join("open.stl"), bytes).unwrap();
    let base = BOUT_3D.replace("cells_per_length = 50", "cells_per_length = 80");
    let edits = [
        (
            "segments = 64",
            "segments = 64\nmesh = \"open.stl\"",
            "fish.mesh",
        ),
        (
            "segments = 64",
            "segments = 64\nmesh = \"none.stl\"",
            "fish.mesh",
        ),
        (
            "segments = 64",
            "segments = 64\nmesh = \"fish.ply\"",
            "fish.mesh",
        ),
        (
            "segments = 64",
            "segments = 64\nmesh = \"fish.stl\"\n[fish.height]\nmax_half_height = 0.05",
            "fish.height",
        ),
    ];
    assert_refused(&dir, &base, &edits);
    let two_d = base
        .replace("dimension = 3\n", "")
        .replace("half_depth = 0.2\n", "")
        .replace("segments = 64", "segments = 64\nmesh = \"fish.stl\"");
    let case = write_case(&dir, &two_d);
    let msg = common::run_err(&case, &dir.join("out"), &[]);
    assert!(msg.contains("fish.mesh"), "{msg}");
}
