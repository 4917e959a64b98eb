//! `burstcoast gait speed`: optimal burst-and-coast and continuous gaits over a range of mean speeds, the
//! speed of least cost of transport for each gait type, the speeds where burst-and-coast is cheaper and a
//! figure of both gaits' cost curves with the mechanical-only curves beside them. Speeds in L/s.

use std::path::PathBuf;

use crate::error::{ReportError, Result, Said};
use gait::cruise::{
    CheaperRange, CruiseOptimum, OBSERVED_OPTIMAL_ABOVE, SpeedScan, default_speeds,
};
use gait::flags::Side;
use gait::{Database, SearchSpace, Settings};
use serde_json::{Value, json};

use crate::gait_figures::speed_figures;
use crate::gait_files::{MethodArg, json as pretty, load, optimize_report, setup_note};
use crate::gait_tables::{SpeedReport, flag_codes};
use crate::options::{LimitArgs, MetabolicArgs, ModelReport, gait_error, limits_report};
use render::plot::{self, Figure};
use render::staged::Staged;

/// Arguments of `gait speed`.
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct SpeedArgs {
    /// `paper` (built-in surrogate from the paper's fits) or a database folder.
    #[cfg_attr(feature = "cli", arg(long))]
    database: String,
    /// Mean speeds to scan, L/s, comma-separated [default: from --step by --step up to the fastest
    /// terminal velocity in the searched box].
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ','))]
    speeds: Option<Vec<f64>>,
    /// Step of the default speeds, L/s.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = 0.25))]
    step: f64,
    /// `scan`: the paper's exhaustive scan; `fast`: grid plus Nelder–Mead.
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = MethodArg::Scan))]
    method: MethodArg,
    /// Folder for speed.csv, speed.json and the figures speed_cot (and, with a metabolic cost,
    /// speed_cot_mechanical) as PNG and SVG.
    #[cfg_attr(feature = "cli", arg(long))]
    out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[cfg_attr(feature = "cli", arg(long))]
    json: bool,
    #[cfg_attr(feature = "cli", command(flatten))]
    metabolic: MetabolicArgs,
    #[cfg_attr(feature = "cli", command(flatten))]
    limits: LimitArgs,
}

/// The files of `gait speed --out` (and of the report's speed part), rendered in memory.
pub struct SpeedFiles {
    /// speed.json's content.
    pub json: Value,
    /// speed.csv's content.
    csv: String,
    /// The figure: file stem, figure and its SVG text.
    pub figures: Vec<(&'static str, Figure, String)>,
    /// The summary lines: least-cost speeds, cheaper ranges, the comparison with Li et al. (2021).
    pub summary: Vec<String>,
}

/// The speeds to scan, m/s: `speeds` (L/s) if given, else the default grid.
pub fn speeds_to_scan(
    db: &Database,
    settings: &Settings,
    speeds: Option<&[f64]>,
    step: f64,
) -> Result<Vec<f64>> {
    let fish = db.fish();
    let l = fish.length_m;
    let speeds = match speeds {
        Some(s) => {
            crate::gait_files::check_speeds(s)?;
            s.iter().map(|v| v * l).collect()
        }
        None => default_speeds(db, &settings.limits, step)
            .map_err(|e| gait_error(e, l, fish.dimension))?,
    };
    if speeds.is_empty() {
        return Err(ReportError::Refused(format!(
            "--step: {step} L/s leaves no speed below the fastest terminal velocity of the searched box"
        )));
    }
    Ok(speeds)
}

/// A least-cost speed as reported.
fn optimum_json(o: &Option<CruiseOptimum>, db: &Database, metabolic: bool) -> Value {
    let l = db.fish().length_m;
    match o {
        None => Value::Null,
        Some(o) => {
            let report = optimize_report(db, std::slice::from_ref(&o.optimum), metabolic);
            json!({
                "speed": o.speed / l,
                "cost": o.cost,
                "scan_edge": o.scan_edge.map(|s| match s { Side::Low => "lowest", Side::High => "highest" }),
                "gaits": report.speeds.first(),
            })
        }
    }
}

/// The ranges as reported.
fn ranges_json(ranges: &[CheaperRange], l: f64) -> Value {
    json!(
        ranges
            .iter()
            .map(|r| json!({
                "from": r.from / l,
                "to": r.to / l,
                "from_scan_edge": r.from_scan_edge,
                "to_scan_edge": r.to_scan_edge,
            }))
            .collect::<Vec<_>>()
    )
}

/// The ranges as words, L/s.
fn ranges_text(ranges: &[CheaperRange], l: f64) -> String {
    if ranges.is_empty() {
        return "at no scanned speed".into();
    }
    ranges
        .iter()
        .map(|r| {
            format!(
                "from {:.3} L/s{} to {:.3} L/s{}",
                r.from / l,
                if r.from_scan_edge {
                    " (the lowest speed reached)"
                } else {
                    ""
                },
                r.to / l,
                if r.to_scan_edge {
                    " (the fastest speed reached)"
                } else {
                    ""
                }
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// A least-cost speed as words, with the flags of its optimal gait.
fn optimum_text(what: &str, o: &Option<CruiseOptimum>, l: f64, metabolic: bool) -> String {
    let cost = if metabolic { "metabolic" } else { "mechanical" };
    match o {
        None => format!("{what}: no speed reached"),
        Some(o) => format!(
            "{what}: least {cost} cost of transport {:.5} at {:.4} L/s{}{}",
            o.cost,
            o.speed / l,
            {
                let flags = if what == "continuous" {
                    &o.optimum.continuous_flags
                } else {
                    &o.optimum.optimal_flags
                };
                let codes = flag_codes(&crate::gait_tables::flag_reports(flags));
                if codes.is_empty() {
                    String::new()
                } else {
                    format!(" (its gait there is not free: {codes})")
                }
            },
            match o.scan_edge {
                Some(Side::Low) =>
                    " — the lowest speed reached: the minimum may lie below; scan lower speeds",
                Some(Side::High) =>
                    " — the fastest speed reached: the minimum may lie above; extend the database to faster bursts",
                None => "",
            }
        ),
    }
}

/// The comparison with the observation Li et al. (2023) cite from Li et al. (2021).
fn comparison(scan: &SpeedScan, l: f64) -> (String, Value) {
    let above = scan
        .cheaper
        .last()
        .filter(|r| r.to_scan_edge)
        .map(|r| (r.from / l, r.from_scan_edge));
    let text = match above {
        Some((from, true)) => format!(
            "Li et al. (2021, Commun. Biol. 4, 40) found observed burst-and-coast gaits to be the energy-optimal ones \
             above ≈ {OBSERVED_OPTIMAL_ABOVE} L/s; here burst-and-coast is the cheaper gait at every speed from the \
             lowest reached, {from:.3} L/s, up"
        ),
        Some((from, false)) => format!(
            "Li et al. (2021, Commun. Biol. 4, 40) found observed burst-and-coast gaits to be the energy-optimal ones \
             above ≈ {OBSERVED_OPTIMAL_ABOVE} L/s; here burst-and-coast is the cheaper gait from {from:.3} L/s up \
             ({:+.3} L/s from the observation)",
            from - OBSERVED_OPTIMAL_ABOVE
        ),
        None => format!(
            "Li et al. (2021, Commun. Biol. 4, 40) found observed burst-and-coast gaits to be the energy-optimal ones \
             above ≈ {OBSERVED_OPTIMAL_ABOVE} L/s; here burst-and-coast is not the cheaper gait up to the fastest \
             speed reached (cheaper {})",
            ranges_text(&scan.cheaper, l)
        ),
    };
    let value = json!({
        "reference": "Li, Ashraf, François, Kolomenskiy, Lechenault, Godoy-Diana & Thiria (2021), Commun. Biol. 4, 40, as cited in Li et al. (2023) Sec. IV B",
        "observed_optimal_above": OBSERVED_OPTIMAL_ABOVE,
        "burst_coast_cheaper_from": above.map(|a| a.0),
        "text": text,
    });
    (text, value)
}

impl SpeedFiles {
    /// Renders `scan` of `db` under `settings`, whose cost `model` and set-up `note` describe.
    pub fn render(
        db: &Database,
        scan: &SpeedScan,
        settings: &Settings,
        model: Option<&ModelReport>,
        note: &str,
    ) -> Result<Self> {
        let fish = db.fish();
        let l = fish.length_m;
        let metabolic = model.is_some();
        let report = optimize_report(db, &scan.points, metabolic);
        let cost = |s: &SpeedReport| {
            (
                s.burst_coast.metabolic_cot.unwrap_or(s.burst_coast.cot),
                s.continuous.metabolic_cot.unwrap_or(s.continuous.cot),
            )
        };
        let mut csv = String::from(
            "target [L/s],f [Hz],A [L],upper [L/s],lower [L/s],t_burst [s],t_coast [s],delta [%],cot [1],\
             metabolic_cot [1],continuous_f [Hz],continuous_A [L],continuous_cot [1],\
             continuous_metabolic_cot [1],mechanical_optimum_cot [1],mechanical_optimum_continuous_cot [1],\
             cheaper,flags,continuous_flags\n",
        );
        let mut speeds = Vec::with_capacity(report.speeds.len());
        for (s, m) in report.speeds.iter().zip(&scan.mechanical) {
            let (b, c) = (&s.burst_coast, &s.continuous);
            let (bc, cc) = cost(s);
            let cheaper = if bc < cc { "burst_coast" } else { "continuous" };
            let met = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
            csv += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{cheaper},{},{}\n",
                s.target,
                b.f,
                b.a,
                b.upper,
                b.lower,
                b.t_burst,
                b.t_coast,
                b.delta,
                b.cot,
                met(b.metabolic_cot),
                c.f,
                c.a,
                c.cot,
                met(c.metabolic_cot),
                m.burst_coast,
                m.continuous,
                flag_codes(b.flags.as_deref().unwrap_or(&[])),
                flag_codes(&c.flags)
            );
            speeds.push(json!({
                "target": s.target,
                "burst_coast": b,
                "continuous": c,
                "mechanical_optimum": { "burst_coast": m.burst_coast, "continuous": m.continuous },
                "cheaper": cheaper,
            }));
        }
        let (comparison_text, comparison_json) = comparison(scan, l);
        let summary = vec![
            optimum_text("burst-and-coast", &scan.burst_coast, l, metabolic),
            optimum_text("continuous", &scan.continuous, l, metabolic),
            format!(
                "burst-and-coast is cheaper {}{}",
                ranges_text(&scan.cheaper, l),
                if metabolic {
                    format!(
                        " (by the mechanical cost alone: {})",
                        ranges_text(&scan.mechanical_cheaper, l)
                    )
                } else {
                    String::new()
                }
            ),
            comparison_text,
        ];
        let units = json!({
            "target": "L/s", "speed": "L/s", "from": "L/s", "to": "L/s", "f": "Hz", "A": "L",
            "upper": "L/s", "lower": "L/s", "t_burst": "s", "t_coast": "s", "delta": "%", "cot": "1",
            "metabolic_cot": "1", "cost": "1",
        });
        let json = json!({
            "database": db.name(),
            "dimension": fish.dimension,
            "setup": note,
            "cost": model,
            "limits": limits_report(&settings.limits, l, fish.dimension),
            "units": units,
            "speeds": speeds,
            "unreachable": scan.unreachable.iter().map(|(u, why)| json!({ "target": u / l, "reason": why })).collect::<Vec<_>>(),
            "optimal_speed": {
                "burst_coast": optimum_json(&scan.burst_coast, db, metabolic),
                "continuous": optimum_json(&scan.continuous, db, metabolic),
            },
            "burst_coast_cheaper": ranges_json(&scan.cheaper, l),
            "burst_coast_cheaper_mechanical": ranges_json(&scan.mechanical_cheaper, l),
            "mechanical_reused": scan.mechanical_reused,
            "comparison": comparison_json,
            "summary": summary,
        });
        let figures = speed_figures(db, scan, model)?
            .into_iter()
            .map(|(name, figure)| {
                let svg = plot::svg(&figure)?;
                Ok((name, figure, svg))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            json,
            csv,
            figures,
            summary,
        })
    }

    /// Stages the files in `out` and moves them into place together; returns how many were written.
    pub fn write(&self, out: &std::path::Path) -> Result<usize> {
        let mut staged = Staged::new(out)?;
        staged.write("speed.json", (pretty(&self.json)? + "\n").as_bytes())?;
        staged.write("speed.csv", self.csv.as_bytes())?;
        plot::stage_figures(&mut staged, &self.figures)?;
        Ok(staged.commit()?.len())
    }
}

/// The scan of `db` under the options: settings, model description, the scan and the setup note.
pub fn scan(
    db: &Database,
    metabolic: &MetabolicArgs,
    limits: &LimitArgs,
    speeds: Option<&[f64]>,
    step: f64,
    method: gait::Method,
) -> Result<(Settings, Option<ModelReport>, SpeedScan, String)> {
    let fish = db.fish();
    let (settings, model) = crate::options::settings(db, metabolic, limits)?;
    let space = SearchSpace::new(db, &settings.limits)
        .map_err(|e| gait_error(e, fish.length_m, fish.dimension))?;
    let targets = speeds_to_scan(db, &settings, speeds, step)?;
    let scan = gait::cruise::scan_speeds(db, &targets, method, &settings)
        .map_err(|e| gait_error(e, fish.length_m, fish.dimension))?;
    if scan.points.is_empty() {
        return Err(ReportError::Data(format!(
            "--speeds: no scanned speed is reached by both gaits ({} unreachable)",
            scan.unreachable.len()
        )));
    }
    let note = setup_note(&space, &settings, model.as_ref(), db);
    Ok((settings, model, scan, note))
}

/// Runs `gait speed`.
pub fn run(args: SpeedArgs) -> Result<Said> {
    let mut said = Said::default();
    let db = load(&args.database)?;
    let l = db.fish().length_m;
    let (settings, model, scan, note) = scan(
        &db,
        &args.metabolic,
        &args.limits,
        args.speeds.as_deref(),
        args.step,
        args.method.method(),
    )?;
    let files = SpeedFiles::render(&db, &scan, &settings, model.as_ref(), &note)?;
    if let Some(out) = &args.out {
        let written = files.write(out)?;
        said.note(format!("wrote {written} files to {}", out.display()));
    }
    said.note(&note);
    for (u, why) in &scan.unreachable {
        said.note(format!("{:.3} L/s is unreachable: {why}", u / l));
    }
    if args.json {
        said.out(pretty(&files.json)?);
        return Ok(said);
    }
    let report = optimize_report(&db, &scan.points, model.is_some());
    said.out(format!("database {}", db.name()));
    said.out(format!(
        "{:>7} | {:>6} {:>7} {:>8} {:>9} {:<9} | {:>6} {:>7} {:>8} {:>9} {:<9} | cheaper",
        "U L/s",
        "f Hz",
        "A L",
        "CoT",
        "met CoT",
        "flags",
        "cont f",
        "cont A",
        "CoT",
        "met CoT",
        "flags"
    ));
    for s in &report.speeds {
        let (b, c) = (&s.burst_coast, &s.continuous);
        let bc = b.metabolic_cot.unwrap_or(b.cot);
        let cc = c.metabolic_cot.unwrap_or(c.cot);
        let met = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
        said.out(format!(
            "{:>7.3} | {:>6.2} {:>7.4} {:>8.4} {:>9} {:<9} | {:>6.2} {:>7.4} {:>8.4} {:>9} {:<9} | {}",
            s.target,
            b.f,
            b.a,
            b.cot,
            met(b.metabolic_cot),
            flag_codes(b.flags.as_deref().unwrap_or(&[])),
            c.f,
            c.a,
            c.cot,
            met(c.metabolic_cot),
            flag_codes(&c.flags),
            if bc < cc {
                "burst-and-coast"
            } else {
                "continuous"
            }
        ));
    }
    for line in &files.summary {
        said.out(line);
    }
    Ok(said)
}
