//! `burstcoast report` end to end: every section of the self-contained page, inline figures without
//! external references or clashing ids, reachable and unreachable speeds, the surrogate without series,
//! byte-identical reruns, and one-line errors that write nothing.

use crate::cli;
use crate::synthetic;

use cli::{burstcoast, scratch};
use std::collections::BTreeSet;
use std::path::Path;

use gait::surrogate;
use synthetic::{with_series, write};

fn utf8(path: &Path) -> &str {
    path.to_str().expect("utf-8 path")
}

/// A small SVG panel with an id and a reference to it, as another tool might write one.
fn panel_svg(title: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg width=\"90\" height=\"62\" viewBox=\"0 0 90 62\" \
         xmlns=\"http://www.w3.org/2000/svg\"><defs><clipPath id=\"clip\"><rect width=\"90\" height=\"62\"/>\
         </clipPath></defs><g clip-path=\"url(#clip)\"><text x=\"4\" y=\"20\">{title}</text></g></svg>\n"
    )
}

fn put(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().expect("parent")).expect("folder");
    std::fs::write(path, text).expect("write");
}

/// The text of one `<section id="…">` of the page.
fn section<'a>(html: &'a str, id: &str) -> &'a str {
    let start = html
        .find(&format!("<section id=\"{id}\">"))
        .unwrap_or_else(|| panic!("section {id} missing"));
    let end = html[start..]
        .find("</section>")
        .map_or(html.len(), |k| start + k);
    &html[start..end]
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("written")).expect("JSON")
}

/// Checks the page loads nothing from elsewhere.
fn assert_self_contained(html: &str) {
    for bad in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "href='http",
        "http://",
        "https://",
        "<script",
        "<link",
        "<img",
        "<iframe",
    ] {
        assert!(!html.contains(bad), "the page contains {bad}");
    }
}

#[test]
fn a_build_folder_with_series_gets_every_section_inline_figures_and_the_unreachable_speed() {
    let dir = scratch("report-build");
    let db_dir = dir.join("db");
    write(
        &with_series(surrogate::paper().expect("builds"), 6.49),
        &db_dir,
    );
    // A build folder's extras: the sweep and two burst entries and the coast with their panels.
    put(
        &db_dir.join("sweep.toml"),
        "[database]\nname = \"a<b & c\"\n",
    );
    for entry in ["burst-f10-a0.14", "burst-f14-a0.12"] {
        for panel in ["fig4b_speed", "fig4d_power"] {
            put(
                &db_dir.join(format!("cases/{entry}/plots/{panel}.svg")),
                &panel_svg(&format!("{entry} {panel}")),
            );
        }
    }
    put(
        &db_dir.join("cases/coast/plots/fig4b_speed.svg"),
        &panel_svg("coast speed"),
    );
    let out = dir.join("report");
    let run = burstcoast(&[
        "report",
        utf8(&db_dir),
        "--out",
        utf8(&out),
        "--speeds",
        "1,3,40",
    ]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("40 L/s is unreachable"), "{stderr}");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert_eq!(stdout.trim().lines().count(), 1, "{stdout}");
    let summary: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON line");
    assert_eq!(summary["fit"], "fitted");
    assert_eq!(summary["reachable"], serde_json::json!([1.0, 3.0]));
    assert_eq!(summary["unreachable"], serde_json::json!([40.0]));

    let html = std::fs::read_to_string(out.join("index.html")).expect("page");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert_self_contained(&html);
    for id in ["database", "fig4", "fig5", "gaits", "provenance"] {
        section(&html, id);
    }
    // Section 1: the bursts table with units, one row per burst.
    let database = section(&html, "database");
    for header in [
        "f [Hz]",
        "α [1]",
        "A [L]",
        "U_T [L/s]",
        "P_T [W]",
        "thrust [N]",
    ] {
        assert!(database.contains(&format!("<th>{header}</th>")), "{header}");
    }
    assert_eq!(database.matches("<tr><td>").count(), 40);
    // Section 2: the entry closest to f = 10 Hz, α = 0.11 and the coast's speed panel.
    let fig4 = section(&html, "fig4");
    assert!(fig4.contains("burst-f10-a0.14 (f = 10 Hz"), "{fig4}");
    assert_eq!(fig4.matches("<svg").count(), 3);
    assert!(fig4.contains("burst-f10-a0.14 fig4d_power") && fig4.contains("coast speed"));
    assert!(!fig4.contains("burst-f14-a0.12 fig4b_speed"));
    // Ids of the inlined figures never clash.
    let mut ids = BTreeSet::new();
    for piece in html.split(" id=\"").skip(1) {
        let id = &piece[..piece.find('"').expect("closed")];
        assert!(ids.insert(id.to_string()), "duplicate id {id}");
    }
    assert!(fig4.contains("clip-path=\"url(#fig1-clip)\""), "{fig4}");
    // Section 3: the fit numbers and every panel.
    let fig5 = section(&html, "fig5");
    assert!(fig5.contains("t_star (best)"), "{fig5}");
    assert!(fig5.contains("<td>6.490</td>"), "{fig5}");
    for word in ["R² [1]", "spread", "C_P", "Re_T = c Sw^k", "where t* ≥ 1"] {
        assert!(fig5.contains(word), "{word}");
    }
    assert!(fig5.matches("<svg").count() >= 9);
    // Section 4: a row per reachable speed, the unreachable one listed with its reason.
    let gaits = section(&html, "gaits");
    assert_eq!(gaits.matches("<tr><td>").count(), 2, "{gaits}");
    assert!(gaits.contains("<tr><td>1.000</td>") && gaits.contains("<tr><td>3.000</td>"));
    assert!(
        gaits.contains("40.00 L/s: unreachable: no burst-and-coast gait reaches"),
        "{gaits}"
    );
    assert_eq!(gaits.matches("<svg").count(), 6);
    for header in ["CoT [1]", "U_U [L/s]", "δ [%]", "worst / optimal CoT [1]"] {
        assert!(gaits.contains(header), "{header}");
    }
    // Section 5: version, the escaped sweep and the commands.
    let provenance = section(&html, "provenance");
    assert!(provenance.contains(env!("CARGO_PKG_VERSION")));
    assert!(
        provenance.contains("name = &quot;a&lt;b &amp; c&quot;"),
        "{provenance}"
    );
    assert!(provenance.contains(&format!("burstcoast database fit {}", utf8(&db_dir))));
    assert!(provenance.contains(&format!(
        "burstcoast gait optimize --database {} --speeds 1,3 --out",
        utf8(&db_dir)
    )));

    // The parts' own outputs, and the numbers as JSON.
    for file in [
        "fit/fit.json",
        "fit/fig5a_velocity_t_star.svg",
        "fit/fig5a_velocity_t_star.png",
        "gait/optimal.json",
        "gait/fig7b_velocity.png",
    ] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let report = read_json(&out.join("report.json"));
    let a = report["fit"]["fit"]["velocity"]["rate"]
        .as_f64()
        .expect("a");
    assert!((a / 6.49 - 1.0).abs() < 1e-9, "{a}");
    assert_eq!(report["gait"]["speeds"].as_array().map(Vec::len), Some(2));
    assert_eq!(report["gait"]["unreachable"][0]["target"], 40.0);
    assert_eq!(report["fig4"]["burst_entry"], "burst-f10-a0.14");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_surrogate_has_no_fig5_says_so_and_two_runs_give_the_same_page() {
    let dir = scratch("report-paper");
    let out = dir.join("report");
    let first = burstcoast(&["report", "paper", "--out", utf8(&out)]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let html = std::fs::read(out.join("index.html")).expect("page");
    let second = burstcoast(&["report", "paper", "--out", utf8(&out)]);
    assert!(second.status.success());
    assert_eq!(
        std::fs::read(out.join("index.html")).expect("page"),
        html,
        "the page changed between two runs"
    );
    let html = String::from_utf8(html).expect("utf-8");
    assert_self_contained(&html);
    assert!(section(&html, "fig5").contains("no burst time series"));
    assert!(!section(&html, "fig5").contains("<svg"));
    assert!(section(&html, "fig4").contains("has no cases/ folder"));
    // The default speeds 1-5 L/s are all reachable with the surrogate.
    assert_eq!(section(&html, "gaits").matches("<tr><td>").count(), 5);
    assert!(!out.join("fit").exists());
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).expect("one JSON line");
    assert_eq!(summary["fit"], "no_series");
    assert_eq!(
        read_json(&out.join("report.json"))["fit"]["status"],
        "no_series"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_reachable_speed_still_writes_the_page_and_says_so() {
    let dir = scratch("report-unreachable");
    let out = dir.join("report");
    let run = burstcoast(&["report", "paper", "--out", utf8(&out), "--speeds", "50,60"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("no target speed is reachable"), "{stderr}");
    let html = std::fs::read_to_string(out.join("index.html")).expect("page");
    let gaits = section(&html, "gaits");
    assert_eq!(gaits.matches("<tr><td>").count(), 0);
    assert!(gaits.contains("50.00 L/s: unreachable") && gaits.contains("60.00 L/s: unreachable"));
    assert!(!out.join("gait").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_one_line_exit_2_and_nothing_written() {
    let dir = scratch("report-bad");
    let malformed = dir.join("malformed");
    put(&malformed.join("manifest.json"), "{ not json");
    let missing = dir.join("missing");
    let cases: [(&[&str], &str); 5] = [
        (&[utf8(&missing)], "cannot read"),
        (&[utf8(&malformed)], "manifest"),
        (&["paper", "--speeds", "1,x"], "--speeds"),
        (&["paper", "--speeds", "0"], "--speeds"),
        (&["paper", "--speeds", ""], "--speeds"),
    ];
    for (k, (args, word)) in cases.iter().enumerate() {
        let out = dir.join(format!("out-{k}"));
        let mut all = vec!["report"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", utf8(&out)]);
        let run = burstcoast(&all);
        assert_eq!(run.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(stderr.trim().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(word), "{args:?}: {stderr}");
        assert!(run.stdout.is_empty());
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_metabolic_options_add_the_cost_curves_and_the_optimal_speed() {
    let dir = scratch("report-metabolic");
    let out = dir.join("report");
    let run = burstcoast(&[
        "report",
        "paper",
        "--out",
        utf8(&out),
        "--speeds",
        "1,3",
        "--speed-step",
        "1",
        "--basal",
        "6e-5",
        "--muscle-efficiency",
        "0.25",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let html = std::fs::read_to_string(out.join("index.html")).expect("page");
    assert_self_contained(&html);
    let metabolic = section(&html, "metabolic");
    assert_eq!(metabolic.matches("<svg").count(), 2, "{metabolic}");
    assert!(
        metabolic.contains("least metabolic cost of transport"),
        "{metabolic}"
    );
    assert!(metabolic.contains("eta = 0.25"), "{metabolic}");
    // The optimisation table is the paper's (mechanical) one, with its flags.
    let gaits = section(&html, "gaits");
    assert_eq!(gaits.matches("<tr><td>").count(), 2);
    assert!(
        gaits.contains("A = 0.3200 L is on the largest amplitude searched"),
        "{gaits}"
    );
    let report = read_json(&out.join("report.json"));
    assert_eq!(report["metabolic"]["status"], "computed");
    let best = report["metabolic"]["speed"]["optimal_speed"]["burst_coast"]["speed"]
        .as_f64()
        .expect("speed");
    assert!(best > 1.0 && best < 14.0, "{best}");
    assert!(out.join("speed/speed.json").is_file() && out.join("speed/speed_cot.png").is_file());
    let provenance = section(&html, "provenance");
    assert!(
        provenance.contains(
            "burstcoast gait speed --database paper --step 1 --basal 6e-5 --muscle-efficiency 0.25"
        ),
        "{provenance}"
    );
    // Without the options the section says how to get it.
    let plain = dir.join("plain");
    let run = burstcoast(&["report", "paper", "--out", utf8(&plain), "--speeds", "1"]);
    assert!(run.status.success());
    let html = std::fs::read_to_string(plain.join("index.html")).expect("page");
    assert!(section(&html, "metabolic").contains("Not computed"));
    assert!(!plain.join("speed").exists());
    let bad = dir.join("bad");
    let run = burstcoast(&[
        "report",
        "paper",
        "--out",
        utf8(&bad),
        "--muscle-efficiency",
        "0",
    ]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--muscle-efficiency"));
    assert!(!bad.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
