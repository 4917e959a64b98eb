//! `burstcoast gait`: burst-and-coast and continuous gait optimisation, single-gait assembly and database
//! export. Speeds on the command line and in outputs are in body lengths per second (L/s), amplitudes in
//! body lengths (L), frequencies in Hz, times in s; δ is in percent and the cost of transport is
//! dimensionless.

use std::path::{Path, PathBuf};

use crate::error::{ReportError, Result, Said};
use gait::space::EdgeSource;
use gait::{Coast, Database, Method, SearchSpace, Settings, SpeedOptimum};
use serde::Serialize;

use crate::gait_figures::{optimize_figures, velocity_figure_data};
use crate::gait_tables::{
    ContinuousOutput, ContinuousReport, ContinuousSpeed, GaitReport, OptimizeReport, SpeedReport,
    flag_codes, gait_report, optimize_csv, optimum_report, print_table,
};
use crate::options::{LimitArgs, MetabolicArgs, ModelReport, gait_error, limits_report};
use render::plot::{self, Figure, PALETTE, Series, Style};
use render::staged::Staged;

#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct OptimizeArgs {
    /// `paper` (built-in surrogate from the paper's fits) or a database folder.
    #[cfg_attr(feature = "cli", arg(long))]
    database: String,
    /// Target mean speeds, L/s, comma-separated.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ',', required = true))]
    speeds: Vec<f64>,
    /// Folder for tables (CSV, JSON) and figures (PNG, SVG).
    #[cfg_attr(feature = "cli", arg(long))]
    out: Option<PathBuf>,
    /// `scan`: the paper's exhaustive scan; `fast`: grid plus Nelder–Mead.
    #[cfg_attr(feature = "cli", arg(long, value_enum, default_value_t = MethodArg::Scan))]
    method: MethodArg,
    /// Print the result as one JSON object.
    #[cfg_attr(feature = "cli", arg(long))]
    json: bool,
    /// Write each optimal burst-and-coast gait as a controller's time table: FILE with the extensions
    /// `.csv` and `.json`.
    #[cfg_attr(feature = "cli", arg(long, value_name = "FILE"))]
    profile: Option<PathBuf>,
    /// Bouts in the profile.
    #[cfg_attr(feature = "cli", arg(long, default_value_t = 10))]
    bouts: usize,
    #[cfg_attr(feature = "cli", command(flatten))]
    metabolic: MetabolicArgs,
    #[cfg_attr(feature = "cli", command(flatten))]
    limits: LimitArgs,
}

#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct AssembleArgs {
    /// `paper` or a database folder.
    #[cfg_attr(feature = "cli", arg(long))]
    database: String,
    /// Burst tail-beat frequency f, Hz.
    #[cfg_attr(feature = "cli", arg(long))]
    frequency: f64,
    /// Burst peak-to-peak tail amplitude A, L.
    #[cfg_attr(feature = "cli", arg(long))]
    amplitude: f64,
    /// Upper speed U_U where the burst ends, L/s.
    #[cfg_attr(feature = "cli", arg(long))]
    upper: f64,
    /// Lower speed U_L where the coast ends, L/s.
    #[cfg_attr(feature = "cli", arg(long))]
    lower: f64,
    /// Folder for the time series and figures.
    #[cfg_attr(feature = "cli", arg(long))]
    out: Option<PathBuf>,
    /// Print the gait as one JSON object.
    #[cfg_attr(feature = "cli", arg(long))]
    json: bool,
}

#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ContinuousArgs {
    /// `paper` or a database folder.
    #[cfg_attr(feature = "cli", arg(long))]
    database: String,
    /// Target speeds, L/s, comma-separated.
    #[cfg_attr(feature = "cli", arg(long, value_delimiter = ',', required = true))]
    speeds: Vec<f64>,
    /// Folder for the table (CSV, JSON).
    #[cfg_attr(feature = "cli", arg(long))]
    out: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[cfg_attr(feature = "cli", arg(long))]
    json: bool,
}

#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ExportArgs {
    /// `paper` or a database folder.
    #[cfg_attr(feature = "cli", arg(long))]
    database: String,
    /// Folder to write the manifest and tables into.
    #[cfg_attr(feature = "cli", arg(long))]
    out: PathBuf,
}

/// The optimiser on the command line.
#[derive(Clone, Copy, Debug)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum MethodArg {
    /// The paper's exhaustive scan.
    Scan,
    /// Grid plus Nelder–Mead.
    Fast,
}

impl MethodArg {
    /// The library's method.
    pub fn method(self) -> Method {
        match self {
            MethodArg::Scan => Method::Scan,
            MethodArg::Fast => Method::Fast,
        }
    }
}

/// Loads `paper` or a database folder; errors name the database.
pub fn load(name: &str) -> Result<Database> {
    let db = if name == "paper" {
        gait::surrogate::paper()
    } else {
        Database::load(Path::new(name))
    };
    db.map_err(|e| ReportError::Data(format!("database `{name}`: {e}")))
}

/// Refuses an empty list and non-positive or non-finite target speeds.
pub fn check_speeds(speeds: &[f64]) -> Result<()> {
    if speeds.is_empty() {
        return Err(ReportError::Refused(
            "--speeds: no speed given; expected at least one speed in L/s".to_string(),
        ));
    }
    if let Some(bad) = speeds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(ReportError::Refused(format!(
            "--speeds: {bad} is not a positive speed in L/s"
        )));
    }
    Ok(())
}

/// Pretty JSON of a report.
pub fn json(value: &impl Serialize) -> Result<String> {
    serde_json::to_string_pretty(value)
        .map_err(|e| ReportError::Data(format!("cannot encode JSON: {e}")))
}

/// The printed form of optimisation results on `db`: speeds in L/s; the metabolic costs when `metabolic`.
pub fn optimize_report(db: &Database, results: &[SpeedOptimum], metabolic: bool) -> OptimizeReport {
    let length = db.fish().length_m;
    let met = |v: f64| metabolic.then_some(v);
    OptimizeReport {
        database: db.name().to_string(),
        speeds: results
            .iter()
            .map(|r| SpeedReport {
                target: r.target / length,
                burst_coast: optimum_report(
                    &r.optimal,
                    length,
                    met(r.optimal_cost),
                    &r.optimal_flags,
                ),
                worst: GaitReport {
                    metabolic_cot: met(r.worst_cost),
                    ..gait_report(&r.worst, length)
                },
                continuous: ContinuousReport::new(
                    &r.continuous,
                    met(r.continuous_cost),
                    &r.continuous_flags,
                ),
            })
            .collect(),
    }
}

/// What sets the edges of one range, as words.
fn sources(edges: &[Vec<EdgeSource>; 2], names: [&str; 2]) -> String {
    let words = |by: &[EdgeSource], name: &str| {
        by.iter()
            .map(|s| match s {
                EdgeSource::PaperScan => "the paper's scan".to_string(),
                EdgeSource::Database => "the database".to_string(),
                EdgeSource::Limit => format!("--{name}"),
            })
            .collect::<Vec<_>>()
            .join(" and ")
    };
    format!(
        "low edge: {}, high edge: {}",
        words(&edges[0], names[0]),
        words(&edges[1], names[1])
    )
}

/// The line saying which (f, A) box was searched and what sets each edge.
pub fn search_note(space: &SearchSpace) -> String {
    format!(
        "searched f in [{:.1}, {:.1}] Hz by 0.1 Hz ({}) and A in [{:.4}, {:.4}] L by 0.0015 L ({})",
        space.frequency.0,
        space.frequency.1,
        sources(&space.frequency_edges, ["min-frequency", "max-frequency"]),
        space.amplitude.0,
        space.amplitude.1,
        sources(&space.amplitude_edges, ["min-amplitude", "max-amplitude"]),
    )
}

/// The files `gait optimize --out` writes, rendered in memory; the PNGs are drawn when written.
pub struct OptimizeFiles {
    json: String,
    csv: String,
    search: String,
    series: String,
    /// The Fig. 6–7 panels: file stem, figure and its SVG text.
    pub figures: Vec<(&'static str, Figure, String)>,
}

impl OptimizeFiles {
    /// Renders the tables and figures of `report`, computed from `results` (not empty) on `db` by
    /// `method` in the box and under the cost and limits described by `note`.
    pub fn render(
        db: &Database,
        report: &OptimizeReport,
        results: &[SpeedOptimum],
        method: Method,
        note: &str,
    ) -> Result<Self> {
        let length = db.fish().length_m;
        let at = nearest(results, 3.0 * length).ok_or_else(|| {
            ReportError::Data("no optimised speed to draw the gait figures from".into())
        })?;
        let series = velocity_figure_data(db, at)?;
        let figures = optimize_figures(report, series.figure)
            .into_iter()
            .map(|(name, figure)| {
                let svg = plot::svg(&figure)?;
                Ok((name, figure, svg))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            json: json(report)? + "\n",
            csv: optimize_csv(report),
            search: format!("database {}\nmethod {method:?}\n{note}\n", db.name()),
            series: series.csv,
            figures,
        })
    }

    /// Stages every file in `out` and moves them into place together; returns how many were written.
    pub fn write(&self, out: &Path) -> Result<usize> {
        let mut staged = Staged::new(out)?;
        staged.write("optimal.json", self.json.as_bytes())?;
        staged.write("optimal.csv", self.csv.as_bytes())?;
        staged.write("search.txt", self.search.as_bytes())?;
        staged.write("fig7b_series.csv", self.series.as_bytes())?;
        plot::stage_figures(&mut staged, &self.figures)?;
        Ok(staged.commit()?.len())
    }
}

/// The notes on the search box, the cost and the limits, one per line.
pub fn setup_note(
    space: &SearchSpace,
    settings: &Settings,
    model: Option<&ModelReport>,
    db: &Database,
) -> String {
    let mut lines = vec![search_note(space)];
    lines.push(match model {
        Some(m) => m.line(),
        None => "cost: the paper's mechanical cost of transport E/(m g S)".into(),
    });
    let limits = limits_report(&settings.limits, db.fish().length_m, db.fish().dimension);
    if !limits.is_empty() {
        let text: Vec<String> = limits
            .iter()
            .map(|(name, v)| {
                format!(
                    "--{} {} {}",
                    name.replace('_', "-"),
                    v["value"],
                    v["unit"].as_str().unwrap_or("")
                )
            })
            .collect();
        lines.push(format!(
            "limits: {} (and both phases at least 0.5/f)",
            text.join(", ")
        ));
    }
    lines.join("\n")
}

/// The optimal gaits of a database at a set of speeds, with what the search was.
pub struct Optimized {
    /// The results, speeds in L/s, as `gait optimize` prints them.
    pub report: OptimizeReport,
    /// The optimiser's results (SI).
    pub results: Vec<SpeedOptimum>,
    /// The (f, A) box searched.
    pub space: SearchSpace,
    /// The cost and the limits.
    pub settings: Settings,
    /// The metabolic cost model, when one was asked for.
    pub model: Option<ModelReport>,
    /// The lines on the box, the cost and the limits.
    pub note: String,
}

impl Optimized {
    /// The object `gait optimize --json` prints: the report with the search box, the cost model and
    /// the limits.
    pub fn json(&self, db: &Database) -> Result<String> {
        #[derive(Serialize)]
        struct Output<'a> {
            #[serde(flatten)]
            report: &'a OptimizeReport,
            search: String,
            cost: Option<&'a ModelReport>,
            limits: serde_json::Map<String, serde_json::Value>,
        }
        let fish = db.fish();
        json(&Output {
            report: &self.report,
            search: search_note(&self.space),
            cost: self.model.as_ref(),
            limits: limits_report(&self.settings.limits, fish.length_m, fish.dimension),
        })
    }
}

/// The optimal burst-and-coast and continuous gaits and the worst burst-and-coast gait of `db` at
/// each of `speeds` (L/s), by `method`, under the cost and limits the options give.
pub fn optimize_database(
    db: &Database,
    speeds: &[f64],
    method: Method,
    metabolic: &MetabolicArgs,
    limits: &LimitArgs,
) -> Result<Optimized> {
    check_speeds(speeds)?;
    let fish = db.fish();
    let (length, dimension) = (fish.length_m, fish.dimension);
    let (settings, model) = crate::options::settings(db, metabolic, limits)?;
    let space =
        SearchSpace::new(db, &settings.limits).map_err(|e| gait_error(e, length, dimension))?;
    let targets: Vec<f64> = speeds.iter().map(|s| s * length).collect();
    let results = gait::optimize_with(db, &targets, method, &settings)
        .map_err(|e| gait_error(e, length, dimension))?;
    let report = optimize_report(db, &results, model.is_some());
    let note = setup_note(&space, &settings, model.as_ref(), db);
    Ok(Optimized {
        report,
        results,
        space,
        settings,
        model,
        note,
    })
}

/// `gait optimize`: computes everything, then writes the staged outputs, then says what it found.
pub fn optimize(args: OptimizeArgs) -> Result<Said> {
    let mut said = Said::default();
    check_speeds(&args.speeds)?;
    let db = load(&args.database)?;
    let method = args.method.method();
    let found = optimize_database(&db, &args.speeds, method, &args.metabolic, &args.limits)?;
    if let Some(out) = &args.out {
        let files = OptimizeFiles::render(&db, &found.report, &found.results, method, &found.note)?;
        let written = files.write(out)?;
        said.note(format!("wrote {written} files to {}", out.display()));
    }
    if let Some(file) = &args.profile {
        let (csv, json) = crate::profile::write(&db, &found.results, args.bouts, file)?;
        said.note(format!(
            "wrote the profile to {} and {}",
            csv.display(),
            json.display()
        ));
    }
    said.note(&found.note);
    if args.json {
        said.out(found.json(&db)?);
    } else {
        print_table(&found.report, &mut said);
    }
    Ok(said)
}

/// The result whose target is closest to `speed` (m/s); `None` when there are none.
fn nearest(results: &[SpeedOptimum], speed: f64) -> Option<&SpeedOptimum> {
    results.iter().min_by(|a, b| {
        (a.target - speed)
            .abs()
            .total_cmp(&(b.target - speed).abs())
    })
}

/// One assembled burst-and-coast gait, as `gait assemble` reports it (speeds in L/s).
#[derive(Serialize)]
pub struct AssembleReport {
    /// The database's name.
    pub database: String,
    /// The gait.
    #[serde(flatten)]
    pub gait: GaitReport,
    /// Mean speed over a cycle, L/s.
    pub mean_speed: f64,
    /// Distance per cycle, L.
    pub distance_per_cycle: f64,
    /// Mechanical energy per cycle, J (2D: J/m).
    pub energy_per_cycle: f64,
}

/// The gait of `db` that bursts at `frequency` (Hz) and `amplitude` (L) from `lower` to `upper` (L/s)
/// and coasts back: its report, the gait and its burst (SI).
pub fn assemble_gait(
    db: &Database,
    frequency: f64,
    amplitude: f64,
    upper: f64,
    lower: f64,
) -> Result<(AssembleReport, gait::Gait, gait::ExponentialBurst)> {
    for (name, v) in [
        ("--frequency", frequency),
        ("--amplitude", amplitude),
        ("--upper", upper),
        ("--lower", lower),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ReportError::Refused(format!(
                "{name}: {v} must be a positive number"
            )));
        }
    }
    let length = db.fish().length_m;
    let burst = db
        .burst(frequency, amplitude)
        .map_err(|e| ReportError::Data(format!("{e}")))?;
    let terminal = burst.terminal_velocity / length;
    if upper >= terminal {
        return Err(ReportError::Refused(format!(
            "--upper: {upper} L/s is not below the terminal velocity {terminal:.4} L/s of the burst at f = {frequency} Hz, A = {amplitude} L"
        )));
    }
    let coast_min = db.coast().velocity_range().0 / length;
    if lower < coast_min || lower >= upper {
        return Err(ReportError::Refused(format!(
            "--lower: {lower} L/s must lie in [{coast_min}, --upper) L/s (from the coast's lowest speed up to U_U)"
        )));
    }
    let g = gait::assemble(
        &burst,
        db.coast(),
        upper * length,
        lower * length,
        db.fish().mass,
    )
    .map_err(|e| ReportError::Data(format!("{e}")))?;
    let report = AssembleReport {
        database: db.name().to_string(),
        // The thresholds as given, not through the round trip to m/s.
        gait: GaitReport {
            upper,
            lower,
            ..gait_report(&g, length)
        },
        mean_speed: g.mean_speed / length,
        distance_per_cycle: (g.burst_distance + g.coast_distance) / length,
        energy_per_cycle: g.energy,
    };
    Ok((report, g, burst))
}

/// `gait assemble`: one gait, its summary, time series and figures.
pub fn assemble(args: AssembleArgs) -> Result<Said> {
    let mut said = Said::default();
    let db = load(&args.database)?;
    let length = db.fish().length_m;
    let (report, g, burst) =
        assemble_gait(&db, args.frequency, args.amplitude, args.upper, args.lower)?;
    let text = json(&report)?;
    if let Some(out) = &args.out {
        let points = gait::time_series(&g, &burst, db.coast(), 3, 100);
        let mut csv = String::from("time [s],velocity [L/s],distance [L],power [W],phase\n");
        for p in &points {
            csv += &format!(
                "{},{},{},{},{}\n",
                p.time,
                p.velocity / length,
                p.distance / length,
                p.power,
                if p.bursting { "burst" } else { "coast" }
            );
        }
        let label = format!(
            "f = {:.2} Hz, A = {:.3} L, U_U = {:.3} L/s, U_L = {:.3} L/s",
            g.frequency, g.amplitude, args.upper, args.lower
        );
        let velocity = Figure {
            title: format!(
                "Assembled gait: mean speed {:.3} L/s, CoT {:.4}",
                g.mean_speed / length,
                g.cot
            ),
            x_label: "time t [s]".into(),
            y_label: "swimming speed U [L/s]".into(),
            series: vec![
                Series {
                    label: label.clone(),
                    points: points
                        .iter()
                        .map(|p| (p.time, p.velocity / length))
                        .collect(),
                    style: Style::Line,
                    color: PALETTE[0],
                },
                Series {
                    label: "mean speed".into(),
                    points: vec![
                        (0.0, g.mean_speed / length),
                        (3.0 * g.period(), g.mean_speed / length),
                    ],
                    style: Style::Line,
                    color: PALETTE[3],
                },
            ],
        };
        let power = Figure {
            title: "Assembled gait: mechanical power".into(),
            x_label: "time t [s]".into(),
            y_label: "power P [mW]".into(),
            series: vec![Series {
                label,
                points: points.iter().map(|p| (p.time, 1e3 * p.power)).collect(),
                style: Style::Line,
                color: PALETTE[1],
            }],
        };
        let mut staged = Staged::new(out)?;
        staged.write("gait.json", (text.clone() + "\n").as_bytes())?;
        staged.write("series.csv", csv.as_bytes())?;
        let (velocity_svg, power_svg) = (plot::svg(&velocity)?, plot::svg(&power)?);
        plot::stage_figures(
            &mut staged,
            &[
                ("velocity", velocity, velocity_svg),
                ("power", power, power_svg),
            ],
        )?;
        let written = staged.commit()?;
        said.note(format!(
            "wrote {} files to {}",
            written.len(),
            out.display()
        ));
    }
    if args.json {
        said.out(&text);
    } else {
        let r = &report.gait;
        said.out(format!(
            "mean speed {:.4} L/s, t_burst {:.4} s, t_coast {:.4} s, delta {:.2} %, CoT {:.5}",
            report.mean_speed, r.t_burst, r.t_coast, r.delta, r.cot
        ));
    }
    Ok(said)
}

/// The optimal continuous gait (paper Eq. 12) of `db`, named `source`, at each of `speeds` (L/s),
/// in the paper's search box.
pub fn continuous_gaits(db: &Database, source: &str, targets: &[f64]) -> Result<ContinuousOutput> {
    check_speeds(targets)?;
    let length = db.fish().length_m;
    let space = SearchSpace::paper(db)
        .map_err(|e| ReportError::Data(format!("database `{source}`: {e}")))?;
    let search = gait::continuous::ContinuousSearch::new(db, &space)
        .map_err(|e| ReportError::Data(format!("{e}")))?;
    let mut speeds = Vec::with_capacity(targets.len());
    for &s in targets {
        let c = search
            .optimize(s * length)
            .map_err(|e| ReportError::Data(format!("{e}")))?;
        let flags = gait::flags::edge_flags(&space, c.frequency, c.amplitude);
        speeds.push(ContinuousSpeed {
            target: s,
            continuous: ContinuousReport::new(&c, None, &flags),
        });
    }
    Ok(ContinuousOutput {
        database: db.name().to_string(),
        speeds,
    })
}

/// `gait continuous`: the optimal continuous gait at each speed.
pub fn continuous(args: ContinuousArgs) -> Result<Said> {
    let mut said = Said::default();
    check_speeds(&args.speeds)?;
    let db = load(&args.database)?;
    let report = continuous_gaits(&db, &args.database, &args.speeds)?;
    let text = json(&report)?;
    if let Some(out) = &args.out {
        let mut csv = String::from("target [L/s],f [Hz],A [L],cot [1],flags\n");
        for s in &report.speeds {
            csv += &format!(
                "{},{},{},{},{}\n",
                s.target,
                s.continuous.f,
                s.continuous.a,
                s.continuous.cot,
                flag_codes(&s.continuous.flags)
            );
        }
        let mut staged = Staged::new(out)?;
        staged.write("continuous.json", (text.clone() + "\n").as_bytes())?;
        staged.write("continuous.csv", csv.as_bytes())?;
        staged.commit()?;
    }
    if args.json {
        said.out(&text);
    } else {
        for s in &report.speeds {
            said.out(format!(
                "{:>7.3} L/s: f {:.3} Hz, A {:.4} L, CoT {:.5} {}",
                s.target,
                s.continuous.f,
                s.continuous.a,
                s.continuous.cot,
                flag_codes(&s.continuous.flags)
            ));
            for f in &s.continuous.flags {
                said.out(format!("        not free: {}", f.message));
            }
        }
    }
    Ok(said)
}

/// `gait export`: a database as manifest and CSV tables.
pub fn export(args: ExportArgs) -> Result<Said> {
    let mut said = Said::default();
    let db = load(&args.database)?;
    let files = db
        .to_files()
        .map_err(|e| ReportError::Data(format!("{e}")))?;
    let mut staged = Staged::new(&args.out)?;
    for (name, contents) in &files {
        staged.write(name, contents.as_bytes())?;
    }
    staged.commit()?;
    said.note(format!(
        "wrote database `{}` to {}",
        db.name(),
        args.out.display()
    ));
    Ok(said)
}
