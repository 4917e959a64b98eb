//! `burstcoast database`: a coarse sweep builds and feeds the optimiser and the fits; a build killed
//! twice at random moments ends byte-identical to an unbroken one; a corrupted entry is detected and
//! rebuilt; a build kept without its runs (as in git) resumes and assembles the same database; a build
//! not assembled yet fits its finished bursts as its database would; a meshed fish's sweep carries its
//! mesh; SLURM scripts and merging of partial builds; bad sweeps are refused in one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// A fresh, empty scratch folder for test `name` under Cargo's target temporary directory.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Copies folder `from` to `to` recursively.
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

fn sweep() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/sweep-ci.toml")
}

fn burstcoast(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_burstcoast"));
    c.args(args);
    c
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn build(dir: &Path, extra: &[&str]) -> Output {
    let s = sweep();
    let mut args = vec![
        "database",
        "build",
        s.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    burstcoast(&args).output().unwrap()
}

/// The files that make the database and the record of every entry (its case, summary and series),
/// with the entries' `samples.csv` when `runs`, by relative path.
fn files(dir: &Path, runs: bool) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for name in [
        "manifest.json",
        "bursts.csv",
        "burst_series.csv",
        "coast.csv",
        "glide_drag.csv",
    ] {
        out.push((name.to_string(), std::fs::read(dir.join(name)).unwrap()));
    }
    let mut entries: Vec<_> = std::fs::read_dir(dir.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    entries.sort();
    for e in entries {
        let mut names = vec!["summary.json", "case.toml"];
        // Tows keep no series.
        if !e.starts_with("tow-") {
            names.push("series.csv");
        }
        if runs {
            names.push("samples.csv");
        }
        for f in names {
            let p = dir.join("cases").join(&e).join(f);
            out.push((format!("{e}/{f}"), std::fs::read(&p).unwrap()));
        }
    }
    out
}

/// [`files`] with the runs' samples.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    files(dir, true)
}

/// One unbroken build shared by the tests, with its wall time.
fn reference() -> &'static (PathBuf, Duration) {
    static REF: OnceLock<(PathBuf, Duration)> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = scratch("database-reference").join("db");
        let start = Instant::now();
        ok(build(&dir, &["--jobs", "2"]));
        (dir, start.elapsed())
    })
}

fn assert_same(a: &Path, b: &Path) {
    let (x, y) = (contents(a), contents(b));
    assert_eq!(x.len(), y.len());
    for ((n1, c1), (n2, c2)) in x.iter().zip(&y) {
        assert_eq!(n1, n2);
        assert!(
            c1 == c2,
            "{n1} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn a_coarse_sweep_builds_and_feeds_the_fits_and_the_optimiser() {
    let (dir, _) = reference();
    let status: serde_json::Value = serde_json::from_str(&ok(burstcoast(&[
        "database",
        "status",
        dir.to_str().unwrap(),
        "--json",
    ])
    .output()
    .unwrap()))
    .unwrap();
    assert_eq!(status["counts"]["done"], 7, "{status}");
    assert_eq!(status["assembled"], true);
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["schema_version"], 2);
    assert_eq!(manifest["fish"]["dimension"], 2);
    let a = manifest["burst_fit"]["rate_coefficient"].as_f64().unwrap();
    assert!(a > 0.0 && a.is_finite(), "{a}");
    let bursts = std::fs::read_to_string(dir.join("bursts.csv")).unwrap();
    assert!(bursts.starts_with(
        "frequency [Hz],alpha [1],amplitude [L],terminal_velocity [m/s],terminal_power [W/m]"
    ));
    assert_eq!(bursts.lines().count(), 5);
    let coast = std::fs::read_to_string(dir.join("coast.csv")).unwrap();
    let fastest = bursts
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    let start: f64 = coast
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        start > fastest,
        "coast starts at {start}, fastest burst {fastest}"
    );
    let fit_out = dir.parent().unwrap().join("fit");
    let fit = fit(dir, &fit_out);
    assert!(fit.is_object(), "{fit}");
    let slowest: f64 = coast
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let speed = format!("{:.3}", 0.5 * (slowest + fastest) / 0.02);
    let opt: serde_json::Value = serde_json::from_str(&ok(burstcoast(&[
        "gait",
        "optimize",
        "--database",
        dir.to_str().unwrap(),
        "--speeds",
        &speed,
        "--json",
    ])
    .output()
    .unwrap()))
    .unwrap();
    assert!(
        opt["speeds"][0]["burst_coast"]["cot"].as_f64().unwrap() > 0.0,
        "{opt}"
    );
}

#[test]
fn a_build_killed_twice_at_random_moments_ends_identical_to_an_unbroken_one() {
    let (reference, wall) = reference();
    let dir = scratch("database-killed").join("db");
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .subsec_nanos();
    for k in 0..2u32 {
        let fraction = 0.15 + 0.6 * f64::from((nanos >> (8 * k)) % 256) / 255.0;
        let s = sweep();
        let mut child = burstcoast(&[
            "database",
            "build",
            s.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
            "--jobs",
            "2",
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
        std::thread::sleep(wall.mul_f64(fraction * 0.5));
        child.kill().unwrap();
        child.wait().unwrap();
    }
    ok(build(&dir, &["--jobs", "2"]));
    assert_same(reference, &dir);
}

#[test]
fn a_corrupted_entry_is_detected_and_rebuilt() {
    let (reference, _) = reference();
    let root = scratch("database-corrupt");
    let dir = root.join("db");
    copy_dir(reference, &dir);
    let summary = dir.join("cases/burst-f8-a0.08/summary.json");
    let text = std::fs::read_to_string(&summary).unwrap();
    std::fs::write(&summary, text.replace("\"alpha\": 0.08", "\"alpha\": 0.09")).unwrap();
    std::fs::write(dir.join("cases/tow-01/samples.csv"), "half a fi").unwrap();
    let status = ok(burstcoast(&["database", "status", dir.to_str().unwrap()])
        .output()
        .unwrap());
    assert!(
        status.contains("burst-f8-a0.08") && status.contains("corrupt"),
        "{status}"
    );
    assert!(status.contains("2 corrupt"), "{status}");
    ok(build(&dir, &[]));
    assert_same(reference, &dir);
}

/// Copies the sweep of build folder `from` and the record files (those of `case.toml`, `done.json`,
/// `summary.json` and `series.csv` it has) of each entry whose name `keep` accepts into `to`; returns
/// the names of the entries copied, sorted.
fn copy_records(from: &Path, to: &Path, keep: impl Fn(&str) -> bool) -> Vec<String> {
    std::fs::create_dir_all(to.join("cases")).unwrap();
    std::fs::copy(from.join("sweep.toml"), to.join("sweep.toml")).unwrap();
    let mut names = Vec::new();
    for e in std::fs::read_dir(from.join("cases")).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().to_string_lossy().into_owned();
        if !keep(&name) {
            continue;
        }
        let entry = to.join("cases").join(&name);
        std::fs::create_dir_all(&entry).unwrap();
        for f in ["case.toml", "done.json", "summary.json", "series.csv"] {
            if e.path().join(f).exists() {
                std::fs::copy(e.path().join(f), entry.join(f)).unwrap();
            }
        }
        names.push(name);
    }
    names.sort();
    names
}

#[test]
fn a_build_kept_without_its_runs_resumes_and_assembles_the_same_database() {
    let (reference, _) = reference();
    let root = scratch("database-records");
    // What git keeps of a build (.gitignore): the sweep and each entry's four record files.
    let kept = root.join("kept");
    assert_eq!(copy_records(reference, &kept, |_| true).len(), 7);
    let status = ok(burstcoast(&["database", "status", kept.to_str().unwrap()])
        .output()
        .unwrap());
    assert!(status.contains("7 entries: 7 done"), "{status}");
    let log = build(&kept, &[]);
    assert!(
        !String::from_utf8_lossy(&log.stderr).contains("done in"),
        "no entry is run again"
    );
    ok(log);
    assert!(files(reference, false) == files(&kept, false));

    // A record from before entries kept their series: the build derives it from samples.csv.
    let old = root.join("old");
    copy_dir(reference, &old);
    for e in ["burst-f8-a0.08", "coast"] {
        let entry = old.join("cases").join(e);
        std::fs::remove_file(entry.join("series.csv")).unwrap();
        let done: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(entry.join("done.json")).unwrap())
                .unwrap();
        let mut done = done.as_object().unwrap().clone();
        assert!(done.remove("series_sha256").is_some());
        std::fs::write(
            entry.join("done.json"),
            serde_json::to_string(&done).unwrap(),
        )
        .unwrap();
    }
    ok(build(&old, &[]));
    assert_same(reference, &old);
}

/// `database fit DIR --out OUT`.
fn fit_output(dir: &Path, out: &Path) -> Output {
    burstcoast(&[
        "database",
        "fit",
        dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output()
    .unwrap()
}

/// `database fit` of `dir` into `out`: its stdout as JSON.
fn fit(dir: &Path, out: &Path) -> serde_json::Value {
    serde_json::from_str(ok(fit_output(dir, out)).trim()).unwrap()
}

#[test]
fn a_build_not_assembled_yet_fits_its_finished_bursts_as_its_database_would() {
    let (reference, _) = reference();
    let root = scratch("database-partial-fit");
    // The bursts' records only: no coast, no tows, no tables, as in a build still running.
    let part = root.join("part");
    let bursts = copy_records(reference, &part, |name| name.starts_with("burst-"));
    assert_eq!(bursts.len(), 4);
    let full = fit(reference, &root.join("fit-full"));
    let all = fit(&part, &root.join("fit-part"));
    assert_eq!(all["grid_bursts"], 4, "{all}");
    for key in ["a", "k", "c", "power_coefficient_mean", "bursts"] {
        assert_eq!(all[key], full[key], "{key}");
    }
    let rows = |dir: &str, file: &str| -> Vec<String> {
        let text = std::fs::read_to_string(root.join(dir).join(file)).unwrap();
        text.lines().map(str::to_string).collect()
    };
    for file in ["fit_cases.csv", "fit_series.csv"] {
        assert_eq!(rows("fit-full", file), rows("fit-part", file), "{file}");
    }
    // A burst that has not finished is left out; the others keep their rows.
    std::fs::remove_file(part.join("cases").join(&bursts[0]).join("done.json")).unwrap();
    let three = fit(&part, &root.join("fit-three"));
    assert_eq!(three["bursts"], 3, "{three}");
    let (cases, full_cases) = (
        rows("fit-three", "fit_cases.csv"),
        rows("fit-full", "fit_cases.csv"),
    );
    assert_eq!(cases.len(), 4);
    assert!(cases.iter().all(|r| full_cases.contains(r)));
    // None finished: refused in one line, nothing written.
    for b in &bursts[1..] {
        std::fs::remove_file(part.join("cases").join(b).join("done.json")).unwrap();
    }
    let none = root.join("fit-none");
    let out = fit_output(&part, &none);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.lines().count() == 1, "{err}");
    assert!(err.contains("none of its 4 bursts has finished"), "{err}");
    assert!(!none.exists());
}

/// A 3D sweep of a fish read from `fish.stl` beside it, small enough to start every entry in seconds.
const MESH_SWEEP: &str = r#"dimension = 3
[database]
name = "mesh-test"
description = "A meshed 3D fish, 2 x 2 bursts, two tows and a coast."
[grid]
frequencies = [6.0, 12.0]
alphas = [0.12, 0.22]
[burst]
max_cycles = 4
[coast]
hold = 0.05
duration = 0.3
[tows]
speeds = [0.02, 0.06]
travel = 1.0
[fish]
length = 0.02
mesh = "fish.stl"
[window]
cells_per_length = 60
ahead = 0.5
behind = 0.5
half_height = 0.5
half_depth = 0.2
"#;

/// `database build SWEEP --out DIR --stop-after STEPS`: every entry stops after `steps` steps.
fn start(sweep: &Path, dir: &Path, steps: &str) -> Output {
    burstcoast(&[
        "database",
        "build",
        sweep.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--stop-after",
        steps,
    ])
    .output()
    .unwrap()
}

/// The entry counts of `database status DIR --json`.
fn counts(dir: &Path) -> serde_json::Value {
    let text = ok(
        burstcoast(&["database", "status", dir.to_str().unwrap(), "--json"])
            .output()
            .unwrap(),
    );
    serde_json::from_str::<serde_json::Value>(&text).unwrap()["counts"].clone()
}

#[test]
fn a_meshed_fish_sweep_keeps_its_mesh_in_the_database_folder_which_moves_with_it() {
    let root = scratch("database-mesh");
    let sub = root.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let mesh = sub.join("fish.stl");
    let write_mesh = |rings: &str| {
        ok(burstcoast(&[
            "fish-mesh",
            "--out",
            mesh.to_str().unwrap(),
            "--rings",
            rings,
            "--around",
            "16",
        ])
        .output()
        .unwrap())
    };
    write_mesh("40");
    let sweep = sub.join("sweep.toml");
    std::fs::write(&sweep, MESH_SWEEP).unwrap();
    let db = root.join("db");
    ok(start(&sweep, &db, "2"));
    assert_eq!(
        std::fs::read(db.join("mesh.stl")).unwrap(),
        std::fs::read(&mesh).unwrap()
    );
    let c = counts(&db);
    assert_eq!(
        (c["interrupted"].as_u64(), c["corrupt"].as_u64()),
        (Some(6), Some(0)),
        "{c}"
    );
    // Moved, and without the original mesh: the folder reads and resumes with its own copy.
    let moved = root.join("moved");
    std::fs::rename(&db, &moved).unwrap();
    let kept = sub.join("fish.kept");
    std::fs::rename(&mesh, &kept).unwrap();
    assert_eq!(counts(&moved)["interrupted"], 6);
    ok(start(&moved.join("sweep.toml"), &moved, "4"));
    assert_eq!(counts(&moved)["corrupt"], 0);
    // The original sweep continues it once its mesh is back; another mesh makes another sweep.
    std::fs::rename(&kept, &mesh).unwrap();
    ok(start(&sweep, &moved, "6"));
    write_mesh("41");
    let out = start(&sweep, &moved, "6");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("different sweep"),
        "{err}"
    );
}

#[test]
fn partial_builds_on_two_machines_merge_into_the_full_database() {
    let (reference, _) = reference();
    let root = scratch("database-merge");
    let (one, two, merged) = (root.join("one"), root.join("two"), root.join("merged"));
    for e in ["burst-f12-a0.14", "burst-f12-a0.08", "tow-00"] {
        ok(build(&one, &["--case", e]));
    }
    for e in ["burst-f8-a0.14", "burst-f8-a0.08", "tow-01"] {
        ok(build(&two, &["--case", e]));
    }
    let out = burstcoast(&[
        "database",
        "merge",
        one.to_str().unwrap(),
        two.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ])
    .output()
    .unwrap();
    ok(out.clone());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("coast"),
        "the coast is still missing"
    );
    ok(build(&merged, &["--case", "coast"]));
    assert_same(reference, &merged);
}

#[test]
fn slurm_scripts_run_one_entry_per_array_task() {
    let root = scratch("database-slurm");
    let dir = root.join("db");
    let s = sweep();
    let out = ok(burstcoast(&[
        "database",
        "jobs",
        s.to_str().unwrap(),
        "--slurm",
        "--out",
        dir.to_str().unwrap(),
    ])
    .output()
    .unwrap());
    assert!(out.contains("6 array tasks"), "{out}");
    let array = std::fs::read_to_string(dir.join("slurm/entries.sbatch")).unwrap();
    assert!(array.contains("#SBATCH --array=0-5"), "{array}");
    assert!(array.contains("--case \"$entry\""), "{array}");
    let list = std::fs::read_to_string(dir.join("slurm/entries.txt")).unwrap();
    assert_eq!(list.lines().count(), 6);
    assert!(!list.contains("coast"));
    let finish = std::fs::read_to_string(dir.join("slurm/finish.sbatch")).unwrap();
    assert!(finish.contains("database build"), "{finish}");
    let submit = std::fs::read_to_string(dir.join("slurm/submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterany"), "{submit}");
    let status = ok(burstcoast(&["database", "status", dir.to_str().unwrap()])
        .output()
        .unwrap());
    assert!(status.contains("7 missing"), "{status}");
}

#[test]
fn bad_sweeps_are_refused_in_one_line_and_nothing_is_written() {
    let root = scratch("database-bad");
    let text = std::fs::read_to_string(sweep()).unwrap();
    for (from, to, field) in [
        (
            "frequencies = [8.0, 12.0]",
            "frequencies = [8.0, -12.0]",
            "grid.frequencies[1]",
        ),
        (
            "alphas = [0.08, 0.14]",
            "alphas = [0.14, 0.08]",
            "grid.alphas",
        ),
        ("max_cycles = 2", "max_cycles = 0", "burst.max_cycles"),
        ("travel = 1.0", "travel = 1.0\nspeed = 3", "tows.speed"),
        (
            "cells_per_length = 52",
            "cells_per_length = 20",
            "window.cells_per_length",
        ),
        (
            "[coast]",
            "[coast]\nspeed_factor = 0.9",
            "coast.speed_factor",
        ),
        (
            "[coast]",
            "[coast.window]\nahead = -1.0\n[coast]",
            "window.ahead",
        ),
    ] {
        let bad = root.join("bad.toml");
        std::fs::write(&bad, text.replacen(from, to, 1)).unwrap();
        let out_dir = root.join("out");
        let out = burstcoast(&[
            "database",
            "build",
            bad.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(field), "expected {field} in: {err}");
        assert!(!out_dir.exists(), "{field}: something was written");
    }
}

/// `burstcoast report DB --out OUT`'s one-line JSON summary.
fn report_summary(db: &Path, out: &Path) -> serde_json::Value {
    let said = ok(burstcoast(&[
        "report",
        db.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
    .output()
    .unwrap());
    serde_json::from_str(said.trim()).unwrap()
}

#[test]
fn the_shipped_database_covers_the_paper_grid_and_reports_every_speed() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/2d-64");
    let bursts = std::fs::read_to_string(data.join("bursts.csv")).unwrap();
    assert_eq!(bursts.lines().count(), 41, "40 bursts and a header");
    let out = scratch("database-shipped").join("report");
    let summary = report_summary(&data, &out);
    assert_eq!(summary["fit"], "fitted", "{summary}");
    assert_eq!(
        summary["reachable"],
        serde_json::json!([1.0, 2.0, 3.0, 4.0, 5.0]),
        "{summary}"
    );
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit/fit.json")).unwrap()).unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data.join("manifest.json")).unwrap())
            .unwrap();
    let (fitted, stored) = (
        fit["velocity"]["rate"].as_f64().unwrap(),
        manifest["burst_fit"]["rate_coefficient"].as_f64().unwrap(),
    );
    assert!((fitted / stored - 1.0).abs() < 1e-6, "{fitted} vs {stored}");
}

#[test]
fn the_shipped_3d_database_is_its_builds_records_assembled_and_reports_its_speeds() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let shipped = root.join("data/3d-50-a006");
    let out = scratch("database-shipped-3d");
    let merged = out.join("db");
    ok(burstcoast(&[
        "database",
        "merge",
        root.join("data/3d-50").to_str().unwrap(),
        "--sweep",
        root.join("examples/sweep-paper-3d-a006.toml")
            .to_str()
            .unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ])
    .output()
    .unwrap());
    for table in [
        "manifest.json",
        "bursts.csv",
        "burst_series.csv",
        "coast.csv",
        "glide_drag.csv",
    ] {
        assert!(
            std::fs::read(merged.join(table)).unwrap()
                == std::fs::read(shipped.join(table)).unwrap(),
            "{table} differs from the records' assembly"
        );
    }
    let report = out.join("report");
    let summary = report_summary(&shipped, &report);
    assert_eq!(summary["fit"], "fitted", "{summary}");
    assert_eq!(
        summary["reachable"],
        serde_json::json!([1.0, 2.0, 3.0]),
        "{summary}"
    );
    let fit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("fit/fit.json")).unwrap())
            .unwrap();
    assert_eq!(
        (fit["dimension"].as_u64(), fit["bursts"].as_u64()),
        (Some(3), Some(35))
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_merge_into_another_sweep_takes_only_the_entries_that_sweep_asks_for() {
    let (reference, _) = reference();
    let root = scratch("database-merge-sweep");
    let wider = root.join("wider.toml");
    let text = std::fs::read_to_string(sweep()).unwrap();
    std::fs::write(
        &wider,
        text.replacen("speeds = [0.02, 0.05]", "speeds = [0.02, 0.05, 0.08]", 1),
    )
    .unwrap();
    let out_dir = root.join("db");
    let out = burstcoast(&[
        "database",
        "merge",
        reference.to_str().unwrap(),
        "--sweep",
        wider.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ])
    .output()
    .unwrap();
    ok(out.clone());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("7 entries copied") && err.contains("tow-02"),
        "{err}"
    );
    ok(burstcoast(&[
        "database",
        "build",
        wider.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--case",
        "tow-02",
    ])
    .output()
    .unwrap());
    let bursts = |d: &Path| std::fs::read(d.join("bursts.csv")).unwrap();
    assert_eq!(bursts(reference), bursts(&out_dir));
    let glide = std::fs::read_to_string(out_dir.join("glide_drag.csv")).unwrap();
    assert_eq!(glide.lines().count(), 4, "three tows: {glide}");
}
