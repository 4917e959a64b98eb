//! `burstcoast run` on swimming cases: the outputs a bout writes, resuming a killed run, and bad
//! input refused before anything is written.

use crate::common;

use common::{assert_refused, assert_same_files, run_err, run_ok, scratch, write_case};

/// A tiny bout: 52 cells per body length (the fewest the body thickness allows), a short box,
/// one tail-beat cycle at 10 Hz, a ramped stop, then a short coast.
const BOUT: &str = r#"
[fish]
length = 0.02
segments = 64
[kinematics]
frequency = 10.0
alpha = 0.11
stop = 0.1
ramp = 0.02
[window]
cells_per_length = 52
ahead = 0.5
behind = 1.0
half_height = 0.75
[run]
duration = 0.16
checkpoint_interval = 0.04
picture_interval = 0.01
field_times = [0.05]
"#;

#[test]
fn a_bout_writes_series_summary_plots_pictures_and_a_gif() {
    let dir = scratch("swim-bout");
    let case = write_case(&dir, BOUT);
    let out = dir.join("out");
    run_ok(&case, &out, &[]);
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let header = csv.lines().nth(1).unwrap();
    for col in [
        "speed_m_s",
        "thrust_N_m",
        "drag_N_m",
        "hydro_power_W_m",
        "body_power_W_m",
        "cost_of_transport",
        "U_star",
        "P_star",
        "speed_filtered_m_s",
        "inertial_force_filtered_N_m",
        "split_residual_filtered_N_m",
    ] {
        assert!(header.split(',').any(|c| c == col), "missing column {col}");
    }
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 50);
    let width = header.split(',').count();
    assert!(
        rows.iter().all(|r| r.len() == width),
        "every row has the header's {width} columns"
    );
    let speed = header.split(',').position(|c| c == "speed_m_s").unwrap();
    assert!(
        rows.iter().any(|r| r[speed] > 0.0),
        "the fish must move forward during the burst"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["tail_amplitude_L"].as_f64().unwrap() > 0.2);
    // The summary's burst split is the last beat before the stop, against that beat's thrust
    // (its last-cycle one is the coast's, where the thrust is near zero).
    let (_, residual, beat_thrust) = speed_and_split(&out, 0.0, 0.1);
    let reported = summary["last_burst_cycle_split_residual_N_m"]
        .as_f64()
        .unwrap();
    let fraction = summary["last_burst_cycle_split_residual_of_thrust"]
        .as_f64()
        .unwrap();
    assert!(
        (reported - residual).abs() < 1e-9 * beat_thrust.abs(),
        "{reported} against {residual}"
    );
    assert!(
        (fraction - residual / beat_thrust).abs() < 1e-9,
        "{fraction}"
    );
    let col = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (t, uf, inertial) = (
        col("time_s"),
        col("speed_filtered_m_s"),
        col("inertial_force_filtered_N_m"),
    );
    let mass = summary["mass_kg_m"].as_f64().unwrap();
    let impulse: f64 = rows
        .windows(2)
        .map(|w| 0.5 * (w[0][inertial] + w[1][inertial]) * (w[1][t] - w[0][t]))
        .sum();
    let gained = rows[rows.len() - 1][uf] - rows[0][uf];
    let top = rows.iter().map(|r| r[uf].abs()).fold(0.0, f64::max);
    assert!(
        (impulse / mass - gained).abs() < 0.02 * top,
        "the integral of M dU/dt ({}) must give the speed change ({gained})",
        impulse / mass
    );
    // Energy bookkeeping: E = ∫(P_hydro + P_body) dt and E = ∫P_hydro dt + ΔKE differ only by
    // the integration error of P_body, through the burst and the ramped stop alike (the start-up,
    // an impulse the rigid rates cannot follow, is left out).
    let (energy, balance, body) = (
        col("energy_J_m"),
        col("energy_balance_J_m"),
        col("body_power_W_m"),
    );
    let later: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] >= 0.02).collect();
    let (a, b) = (later[0], later[later.len() - 1]);
    let mismatch = (b[energy] - a[energy]) - (b[balance] - a[balance]);
    let exchanged: f64 = later
        .windows(2)
        .map(|w| 0.5 * (w[0][body].abs() + w[1][body].abs()) * (w[1][t] - w[0][t]))
        .sum();
    assert!(
        mismatch.abs() < 1e-3 * exchanged,
        "∫P_body dt − ΔKE = {mismatch:e} J/m against ∫|P_body| dt = {exchanged:e} J/m"
    );
    for f in [
        "vorticity.gif",
        "plots/fig4a_body_axis.png",
        "plots/fig4b_speed.png",
        "plots/fig4i_drag_coefficient.svg",
        "fields/t-000.0500.vti",
        "vorticity/t-000.0000.png",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    assert!(
        !out.join("frames").exists(),
        "GIF frames are removed once the GIF is written"
    );
    let gif = std::fs::read(out.join("vorticity.gif")).unwrap();
    assert_eq!(&gif[..3], b"GIF");
}

/// Mean speed (m/s), split residual (mean thrust − drag − M ΔU/Δt, N/m) and mean thrust (N/m) over
/// `[a, b]` of a finished run, from its raw samples.
fn speed_and_split(out: &std::path::Path, a: f64, b: f64) -> (f64, f64, f64) {
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let header: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap();
    let (t, u, th, dr) = (
        col("time_s"),
        col("speed_m_s"),
        col("thrust_N_m"),
        col("drag_N_m"),
    );
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .filter(|r: &Vec<f64>| r[t] >= a && r[t] <= b)
        .collect();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mass = summary["mass_kg_m"].as_f64().unwrap();
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let span = last[t] - first[t];
    let mean = |k: usize| -> f64 {
        rows.windows(2)
            .map(|w| 0.5 * (w[0][k] + w[1][k]) * (w[1][t] - w[0][t]))
            .sum::<f64>()
            / span
    };
    let net = mean(th) - mean(dr);
    (mean(u), net - mass * (last[u] - first[u]) / span, mean(th))
}

#[test]
fn refining_the_grid_speeds_the_fish_up_and_its_thrust_drag_split_balances() {
    // Three tail beats from rest at 52, 64 and 80 cells per body length; the third beat compared.
    // The split must balance the body's momentum: thrust − drag − M dU/dt, measured at 4.9, 7.2 and
    // 10.9 % of the thrust (9.0 and 9.8 % at 104 and 128 cells/L); the wall-extrapolated surface
    // elements left 49, 42 and 38 %. The full-length study is in docs/VALIDATION.md.
    let dir = scratch("swim-refine");
    let burst = BOUT
        .replace("stop = 0.1\nramp = 0.02\n", "")
        .replace("duration = 0.16", "duration = 0.3")
        .replace("field_times = [0.05]", "field_times = []")
        .replace("picture_interval = 0.01", "picture_interval = 0.1");
    let mut results = Vec::new();
    for n in [52, 64, 80] {
        let sub = dir.join(format!("n{n}"));
        std::fs::create_dir_all(&sub).unwrap();
        let text = burst.replace("cells_per_length = 52", &format!("cells_per_length = {n}"));
        let case = write_case(&sub, &text);
        let out = sub.join("out");
        run_ok(&case, &out, &[]);
        results.push((n as f64, speed_and_split(&out, 0.2, 0.3)));
    }
    let u: Vec<f64> = results.iter().map(|r| r.1.0).collect();
    assert!(
        u[0] < u[1] && u[1] < u[2],
        "speed must rise with resolution: {results:?}"
    );
    for &(n, (_, residual, thrust)) in &results {
        assert!(
            residual.abs() < 0.15 * thrust,
            "the split residual must stay within 15 % of the thrust at {n} cells/L: {results:?}"
        );
    }
}

#[test]
fn a_killed_swimming_run_resumes_to_the_same_series() {
    let dir = scratch("swim-resume");
    let case = write_case(&dir, BOUT);
    let whole = dir.join("whole");
    run_ok(&case, &whole, &[]);
    let broken = dir.join("broken");
    run_ok(&case, &broken, &["--stop-after", "40"]);
    run_ok(&case, &broken, &["--resume", "--stop-after", "30"]);
    run_ok(&case, &broken, &["--resume"]);
    let a = std::fs::read_to_string(whole.join("samples.csv")).unwrap();
    let b = std::fs::read_to_string(broken.join("samples.csv")).unwrap();
    assert_eq!(a, b, "a resumed run must give the unbroken run's series");
}

#[test]
fn a_refined_swimming_run_whose_boxes_follow_the_fish_resumes_bit_for_bit_and_ignores_the_thread_count()
 {
    // 26 cells per length is too coarse for the body alone; one refined level around the fish
    // gives it 52.
    let dir = scratch("swim-refined");
    let text = BOUT
        .replace("cells_per_length = 52", "cells_per_length = 26")
        .replace("duration = 0.16", "duration = 0.12")
        .replace("ahead = 0.5", "ahead = 1.0")
        .replace(
            "field_times = [0.05]",
            "field_times = [0.05]\npicture_levels = true",
        )
        + "[refinement]\nlevels = 1\nmargin = 0.02\n";
    let case = write_case(&dir, &text);
    let run_on = |threads: &str, out: &std::path::Path, extra: &[&str]| {
        common::run_ok_on(threads, &case, out, extra)
    };
    let (one, two, broken) = (dir.join("one"), dir.join("two"), dir.join("broken"));
    run_on("1", &one, &[]);
    run_on("2", &two, &[]);
    // The boxes follow the fish's recoil within this small margin: the run resumes from its
    // checkpoint at 0.04 s, after some of their moves and before others.
    run_on("2", &broken, &["--stop-after", "100"]);
    run_on("1", &broken, &["--resume"]);
    assert_same_files(&one, &two, &["samples.csv", "vorticity.gif"]);
    assert_same_files(&one, &broken, &["samples.csv", "vorticity.gif"]);
    for level in ["", "level-1/"] {
        let file = format!("fields/{level}t-000.0500.vti");
        assert_same_files(&one, &broken, &[file.as_str()]);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(one.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["refinement"]["finest_cells_per_length"], 52);
    let regrids = summary["refinement"]["regrids"].as_u64().unwrap();
    assert!(regrids >= 3, "the boxes moved {regrids} times");
    // The refined level holds the fish's region only: fewer cells than a window of its cells.
    let cells = &summary["refinement"]["cells_per_level_at_end"];
    let (base, fine) = (cells[0].as_u64().unwrap(), cells[1].as_u64().unwrap());
    assert!(fine > 0 && fine < 4 * base / 2, "{cells}");
    let coarse = write_case(
        &dir,
        &text.replace("[refinement]\nlevels = 1\nmargin = 0.02\n", ""),
    );
    let err = run_err(&coarse, &dir.join("coarse"), &[]);
    assert!(err.contains("window.cells_per_length"), "{err}");
}

#[test]
fn a_run_stopped_just_after_a_checkpoint_that_crossed_a_picture_time_resumes_with_every_frame() {
    // The checkpoint interval is a multiple of the picture interval, so the step that crosses the
    // first checkpoint time also crosses a picture time; that picture is written at the top of the
    // next step, after the checkpoint, so stopping in between leaves it for the resume to write.
    let dir = scratch("swim-resume-frame");
    let case = write_case(&dir, BOUT);
    let whole = dir.join("whole");
    run_ok(&case, &whole, &[]);
    let csv = std::fs::read_to_string(whole.join("samples.csv")).unwrap();
    let steps = csv
        .lines()
        .skip(2)
        .position(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() >= 0.04 - 1e-12)
        .unwrap();
    let broken = dir.join("broken");
    run_ok(&case, &broken, &["--stop-after", &steps.to_string()]);
    assert!(
        broken
            .join("checkpoints")
            .read_dir()
            .unwrap()
            .next()
            .is_some()
    );
    run_ok(&case, &broken, &["--resume"]);
    assert_same_files(&whole, &broken, &["samples.csv", "vorticity.gif"]);
}

#[test]
fn bad_swimming_input_names_the_field_and_writes_nothing() {
    let dir = scratch("swim-errors");
    let edits = [
        ("alpha = 0.11", "alpha = -0.1", "kinematics.alpha"),
        (
            "frequency = 10.0",
            "frequency = 0.0",
            "kinematics.frequency",
        ),
        (
            "cells_per_length = 52",
            "cells_per_length = 20",
            "window.cells_per_length",
        ),
        (
            "half_height = 0.75",
            "half_height = 0.2",
            "window.half_height",
        ),
        ("duration = 0.16", "duration = 0.16\nspeed = 3", "run.speed"),
        ("behind = 1.0", "behind = inf", "window.behind"),
        ("ahead = 0.5", "ahead = nan", "window.ahead"),
        (
            "half_height = 0.75",
            "half_height = inf",
            "window.half_height",
        ),
        ("stop = 0.1", "stop = inf", "kinematics.stop"),
        (
            "field_times = [0.05]",
            "field_times = [nan]",
            "run.field_times[0]",
        ),
        (
            "field_times = [0.05]",
            "field_times = [0.05]\n[refinement]\nlevels = 0",
            "refinement.levels",
        ),
        (
            "field_times = [0.05]",
            "field_times = [0.05]\n[refinement]\nlevels = 1\nband = 2",
            "refinement.band",
        ),
        (
            "field_times = [0.05]",
            "field_times = [0.05]\n[refinement]\nlevels = 1\nmargin = -0.1",
            "refinement.margin",
        ),
        (
            "field_times = [0.05]",
            "field_times = [0.05]\n[refinement]\nlevels = 1\nmargin = 1.0",
            "refinement.levels[",
        ),
    ];
    assert_refused(&dir, BOUT, &edits);
}

#[test]
fn an_unconverged_pressure_stops_a_swimming_run_unless_it_may_go_on() {
    let dir = scratch("swim-unconverged");
    let strict = BOUT.replace("duration = 0.16", "duration = 0.03")
        + "[numerics]\npressure_tolerance = 1e-17\n";
    let case = write_case(&dir, &strict);
    let msg = run_err(&case, &dir.join("strict"), &[]);
    assert!(
        msg.contains("numerics.pressure_tolerance:") && msg.contains("V-cycles"),
        "{msg}"
    );
    let lenient = strict + "pressure_unconverged = \"warn\"\n";
    let case = write_case(&dir, &lenient);
    let out = dir.join("lenient");
    run_ok(&case, &out, &[]);
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    let header: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|c| *c == "unconverged_solves")
        .unwrap();
    let per_step: Vec<f64> = csv
        .lines()
        .skip(3)
        .map(|l| l.split(',').nth(k).unwrap().parse::<f64>().unwrap())
        .collect();
    assert!(per_step.iter().all(|&n| n == 0.0 || n == 1.0 || n == 2.0));
    let counted: f64 = per_step.iter().sum();
    assert!(
        counted > per_step.len() as f64,
        "most solves miss a tolerance below round-off: {counted} of {}",
        2 * per_step.len()
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary["pressure_unconverged_solves"].as_f64(),
        Some(counted)
    );
}

/// Three short tows of the straight body at 52 cells per body length.
const SWEEP: &str = r#"
[fish]
length = 0.02
segments = 64
[kinematics]
frequency = 10.0
alpha = 0.0
[motion]
kind = "tow-sweep"
speeds = [0.02, 0.04, 0.08]
travel = 1.0
[window]
cells_per_length = 52
ahead = 0.5
behind = 1.0
half_height = 0.75
[run]
duration = 1.0
picture_interval = 0.1
"#;

#[test]
fn a_tow_sweep_writes_the_glide_curve_and_a_bout_uses_it_for_beta() {
    let dir = scratch("swim-sweep");
    let case = write_case(&dir, SWEEP);
    let out = dir.join("sweep");
    run_ok(&case, &out, &[]);
    let glide = std::fs::read_to_string(out.join("glide.csv")).unwrap();
    let rows: Vec<Vec<f64>> = glide
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    for w in rows.windows(2) {
        assert!(
            w[1][2] > w[0][2] && w[1][3] < w[0][3],
            "drag must rise and C_D fall with speed: {rows:?}"
        );
    }
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("glide_fit.json")).unwrap())
            .unwrap();
    let k = fit["exponent"].as_f64().unwrap();
    assert!(k > 0.0 && k < 1.0, "C_D ~ Re^-k with k = {k}");
    assert!(out.join("plots/glide.png").is_file());
    // Resuming a finished sweep redoes no tow.
    let stamp = std::fs::metadata(out.join("tow-00/summary.json"))
        .unwrap()
        .modified()
        .unwrap();
    run_ok(&case, &out, &["--resume"]);
    let again = std::fs::metadata(out.join("tow-00/summary.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(stamp, again, "a finished tow must not be rerun");

    let bout = BOUT.replace(
        "[run]\n",
        &format!(
            "[run]\nglide = {:?}\n",
            out.join("glide.csv").display().to_string()
        ),
    );
    let bcase = dir.join("bout.toml");
    std::fs::write(&bcase, bout).unwrap();
    let bout_out = dir.join("bout");
    run_ok(&bcase, &bout_out, &[]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(bout_out.join("summary.json")).unwrap())
            .unwrap();
    let b0 = summary["beta_first_cycle"].as_f64().unwrap();
    assert!(
        b0 > 1.0,
        "a burst from rest amplifies the drag: beta = {b0}"
    );
}
