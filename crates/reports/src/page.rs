//! `burstcoast report DIR --out OUT`: one self-contained HTML page of a database: its contents, the Fig. 4
//! analogues of a build folder, the Fig. 5 fits, the Figs. 6–7 gait optimisation (with the flags of every
//! optimum that is not free) and, when the metabolic options are given, the metabolic cost curves and the
//! optimal speed, with provenance.
//!
//! Everything is computed and rendered first; then the fits go to `OUT/fit` (as `database fit` writes
//! them), the optimisation to `OUT/gait` (as `gait optimize --out` writes it), the speed scan to
//! `OUT/speed` (as `gait speed --out` writes it), and `index.html` and `report.json` to OUT. Bad input (a
//! missing or malformed database, bad speeds or options) stops before anything is written. A target speed
//! the database cannot reach is reported as such, never fatal.

use std::path::{Path, PathBuf};

use crate::error::{IoContext as _, ReportError, Result, Said};
use gait::fit::{Fig5, fit_database};
use gait::{Database, Method, SearchSpace};
use serde_json::{Value, json};

use crate::fit::FitFiles;
use crate::gait_files::OptimizeFiles;
use crate::gait_tables::{OptimizeReport, SpeedReport, flag_codes};
use crate::options::{LimitArgs, MetabolicArgs, ModelReport};
use crate::speed::SpeedFiles;
use cases::sweep::Entry;
use database::layout::{CASES, SWEEP_FILE};
use render::html::{STYLE, escape, inline_svg, key_values, shell_quote, sig, sig4, table};
use render::staged::Staged;

/// Arguments of `report`.
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct ReportArgs {
    /// Database folder (shipped, or a `database build` folder with sweep.toml and cases/), or `paper`.
    pub database: String,
    /// Output folder: index.html, report.json, fit/ and gait/.
    #[cfg_attr(feature = "cli", arg(long))]
    pub out: PathBuf,
    /// Target mean speeds, L/s, comma-separated.
    #[cfg_attr(feature = "cli", arg(long, default_value = "1,2,3,4,5"))]
    pub speeds: String,
    /// Step of the mean speeds of the metabolic cost curves, L/s (from the step up to the fastest terminal
    /// velocity).
    #[cfg_attr(feature = "cli", arg(long, default_value_t = 0.25))]
    pub speed_step: f64,
    /// The metabolic cost: with --basal and/or --muscle-efficiency the page adds its curves and optimal speed.
    #[cfg_attr(feature = "cli", command(flatten))]
    pub metabolic: MetabolicArgs,
}

/// The burst kinematics whose Fig. 4 panels the page shows (the paper's Fig. 4 case).
const FIG4_BURST: (f64, f64) = (10.0, 0.11);
/// The optimiser the page runs (the `gait optimize` default).
const METHOD: Method = Method::Scan;

/// The Fig. 5 part of the report.
enum FitPart {
    /// The database has no burst time series.
    NoSeries,
    /// The fits failed, with the reason.
    Failed(String),
    /// The fits and their files.
    Fitted(Box<(Fig5, FitFiles)>),
}

/// The Figs. 6–7 part of the report.
struct GaitPart {
    /// The searched box, when the database gives one.
    search: Option<String>,
    /// The reachable speeds (in the order asked), as `gait optimize` reports them.
    report: OptimizeReport,
    /// The asked speeds (L/s) that were reachable, as given.
    reachable: Vec<f64>,
    /// The speeds (L/s) no gait reaches, with the reason.
    unreachable: Vec<(f64, String)>,
    /// The files of `gait optimize --out`, when a speed was reachable.
    files: Option<OptimizeFiles>,
}

/// One Fig. 4 panel read from a build folder: its path relative to DIR and its SVG text or read error.
struct Panel {
    path: String,
    svg: Result<String, String>,
}

/// The Fig. 4 part: panels of a build folder's cases, or why there are none.
struct Fig4Part {
    /// Whether DIR has a `cases/` folder.
    cases: bool,
    /// The burst entry shown, its f (Hz) and α.
    entry: Option<(String, f64, f64)>,
    /// The burst's panels, then the coast's speed panel.
    panels: Vec<Panel>,
    /// What is missing.
    notes: Vec<String>,
}

/// Parses `--speeds` (L/s, comma-separated); one-line errors.
fn parse_speeds(text: &str) -> Result<Vec<f64>> {
    let speeds = text
        .split(',')
        .map(|s| {
            s.trim().parse::<f64>().map_err(|_| {
                ReportError::Data(format!(
                    "--speeds: `{}` is not a number; expected speeds in L/s, e.g. 1,2,3",
                    s.trim()
                ))
            })
        })
        .collect::<Result<Vec<_>>>()?;
    crate::gait_files::check_speeds(&speeds)?;
    Ok(speeds)
}

/// The Fig. 5 fits, when the database has series.
fn fit_part(db: &Database) -> Result<FitPart> {
    if db.series.is_empty() {
        return Ok(FitPart::NoSeries);
    }
    Ok(match fit_database(db) {
        Ok(fit) => {
            let files = FitFiles::render(&fit)?;
            FitPart::Fitted(Box::new((fit, files)))
        }
        Err(e) => FitPart::Failed(e.to_string()),
    })
}

/// The optimisation, speed by speed, so that an unreachable speed does not stop the others.
fn gait_part(db: &Database, speeds: &[f64]) -> Result<GaitPart> {
    let length = db.fish().length_m;
    let search = SearchSpace::paper(db)
        .ok()
        .map(|s| crate::gait_files::search_note(&s));
    let (mut results, mut reachable, mut unreachable) = (Vec::new(), Vec::new(), Vec::new());
    for &speed in speeds {
        match gait::optimize(db, &[speed * length], METHOD) {
            Ok(r) => {
                results.extend(r);
                reachable.push(speed);
            }
            Err(e) => unreachable.push((speed, e.to_string())),
        }
    }
    let report = crate::gait_files::optimize_report(db, &results, false);
    let files = match (&search, results.is_empty()) {
        (Some(note), false) => Some(OptimizeFiles::render(db, &report, &results, METHOD, note)?),
        _ => None,
    };
    Ok(GaitPart {
        search,
        report,
        reachable,
        unreachable,
        files,
    })
}

/// Reads one panel of a build folder.
fn panel(dir: &Path, relative: &str) -> Panel {
    Panel {
        path: relative.to_string(),
        svg: std::fs::read_to_string(dir.join(relative)).map_err(|e| format!("cannot read: {e}")),
    }
}

/// The Fig. 4 panels of the burst entry closest to f = 10 Hz, α = 0.11 and the coast's speed panel.
fn fig4_part(db: &Database, dir: Option<&Path>) -> Fig4Part {
    let Some(dir) = dir.filter(|d| d.join(CASES).is_dir()) else {
        return Fig4Part {
            cases: false,
            entry: None,
            panels: Vec::new(),
            notes: Vec::new(),
        };
    };
    let (f0, a0) = FIG4_BURST;
    let distance = |f: f64, a: f64| ((f - f0) / f0).powi(2) + ((a - a0) / a0).powi(2);
    let mut bursts: Vec<(f64, f64)> = db.bursts.iter().map(|b| (b.frequency, b.alpha)).collect();
    bursts.sort_by(|p, q| distance(p.0, p.1).total_cmp(&distance(q.0, q.1)));
    let mut part = Fig4Part {
        cases: true,
        entry: None,
        panels: Vec::new(),
        notes: Vec::new(),
    };
    let chosen = bursts.into_iter().find_map(|(frequency, alpha)| {
        let name = Entry::Burst { frequency, alpha }.name();
        dir.join(CASES)
            .join(&name)
            .join("plots")
            .is_dir()
            .then_some((name, frequency, alpha))
    });
    match &chosen {
        Some((name, ..)) => {
            let plots = format!("{CASES}/{name}/plots");
            let mut names: Vec<String> = match std::fs::read_dir(dir.join(&plots)) {
                Ok(entries) => entries
                    .filter_map(|e| e.ok()?.file_name().into_string().ok())
                    .filter(|n| n.starts_with("fig4") && n.ends_with(".svg"))
                    .collect(),
                Err(e) => {
                    part.notes.push(format!("cannot list {plots}/: {e}"));
                    Vec::new()
                }
            };
            names.sort();
            if names.is_empty() && part.notes.is_empty() {
                part.notes
                    .push(format!("{plots}/ holds no fig4*.svg panel"));
            }
            part.panels
                .extend(names.iter().map(|n| panel(dir, &format!("{plots}/{n}"))));
        }
        None => part.notes.push(format!(
            "no burst entry of the grid under {CASES}/ has a plots/ folder"
        )),
    }
    let coast = format!("{CASES}/{}/plots/fig4b_speed.svg", Entry::Coast.name());
    if dir.join(&coast).is_file() {
        part.panels.push(panel(dir, &coast));
    } else {
        part.notes.push(format!("{coast} is missing"));
    }
    part.entry = chosen;
    part
}

/// Page sections in order: anchor and heading.
const SECTIONS: [(&str, &str); 7] = [
    ("database", "1. Database"),
    ("fig4", "2. Fig. 4 analogues: one burst and the coast"),
    ("fig5", "3. Fig. 5: fits of the bursts"),
    ("gaits", "4. Figs. 6–7: optimal gaits"),
    ("metabolic", "5. Metabolic cost and the optimal speed"),
    (
        "swum",
        "6. The optimal gaits swum in the solver: the assembly error",
    ),
    ("provenance", "7. Provenance"),
];

/// Where `gait swim` leaves its comparison for the report, inside the database folder.
pub const GAIT_SWIM_DIR: &str = "gait-swim";

/// The optimal gaits swum in the solver (`gait swim --out DATABASE/gait-swim`), when present.
struct SwimPart {
    /// comparison.json.
    comparison: Value,
    /// The velocity figures: file name and SVG text.
    figures: Vec<(String, String)>,
}

/// Reads `dir`/gait-swim/comparison.json and its velocity figures, when the folder holds them.
fn swim_part(dir: Option<&Path>) -> Result<Option<SwimPart>> {
    let Some(folder) = dir.map(|d| d.join(GAIT_SWIM_DIR)) else {
        return Ok(None);
    };
    let file = folder.join("comparison.json");
    if !file.is_file() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(&file).context(|| format!("cannot read {}", file.display()))?;
    let comparison: Value = serde_json::from_str(&text)
        .map_err(|e| ReportError::Data(format!("{}: {e}", file.display())))?;
    let mut figures = Vec::new();
    for row in comparison["speeds"].as_array().into_iter().flatten() {
        let name = format!("velocity-speed-{}.svg", row["target"]);
        let path = folder.join(&name);
        if let Ok(svg) = std::fs::read_to_string(&path) {
            figures.push((name, svg));
        }
    }
    Ok(Some(SwimPart {
        comparison,
        figures,
    }))
}

/// The metabolic part: the speed scan and its files, when the options were given.
struct SpeedPart {
    model: ModelReport,
    files: SpeedFiles,
    /// The options as typed, for the command that reproduces the part.
    options: Vec<String>,
}

/// The speed scan under the metabolic options, when any is given.
fn speed_part(db: &Database, args: &ReportArgs) -> Result<Option<SpeedPart>> {
    if !args.metabolic.given() {
        return Ok(None);
    }
    let (settings, model, scan, note) = crate::speed::scan(
        db,
        &args.metabolic,
        &LimitArgs::default(),
        None,
        args.speed_step,
        METHOD,
    )?;
    let model = model
        .ok_or_else(|| ReportError::Data("the metabolic options gave no metabolic cost".into()))?;
    let files = SpeedFiles::render(db, &scan, &settings, Some(&model), &note)?;
    Ok(Some(SpeedPart {
        model,
        files,
        options: args.metabolic.options(),
    }))
}

/// The HTML page being written, with a counter that keeps the ids of inlined figures apart.
struct Page {
    html: String,
    figures: usize,
}

impl Page {
    /// Starts a section.
    fn section(&mut self, k: usize) {
        let (id, title) = SECTIONS[k];
        if k > 0 {
            self.html += "</section>\n";
        }
        self.html += &format!("<section id=\"{id}\">\n<h2>{}</h2>\n", escape(title));
    }

    /// A paragraph of plain text.
    fn text(&mut self, text: &str) {
        self.html += &format!("<p>{}</p>\n", escape(text));
    }

    /// A highlighted note.
    fn note(&mut self, text: &str) {
        self.html += &format!("<p class=\"note\">{}</p>\n", escape(text));
    }

    /// Preformatted text.
    fn pre(&mut self, text: &str) {
        self.html += &format!("<pre>{}</pre>\n", escape(text));
    }

    /// A figure inlined from SVG text, or a note saying why it is not.
    fn figure(&mut self, caption: &str, svg: &str) -> bool {
        self.figures += 1;
        match inline_svg(svg, &format!("fig{}-", self.figures)) {
            Ok(svg) => {
                self.html += &format!(
                    "<figure>\n{svg}\n<figcaption>{}</figcaption>\n</figure>\n",
                    escape(caption)
                );
                true
            }
            Err(why) => {
                self.note(&format!("{caption}: not inlined: {why}"));
                false
            }
        }
    }
}

/// Everything the page and report.json are made from.
struct Report<'a> {
    source: &'a str,
    out: &'a Path,
    speeds: &'a [f64],
    db: &'a Database,
    sweep: Option<String>,
    fit: FitPart,
    gait: GaitPart,
    fig4: Fig4Part,
    speed: Option<SpeedPart>,
    speed_step: f64,
    swum: Option<SwimPart>,
}

/// Units of power, force and mass for the database's dimension.
fn units(db: &Database) -> (&'static str, &'static str, &'static str) {
    if db.fish().dimension == 2 {
        ("W/m", "N/m", "kg/m")
    } else {
        ("W", "N", "kg")
    }
}

/// Comma-separated speeds as typed on a command line.
fn speed_list(speeds: &[f64]) -> String {
    speeds
        .iter()
        .map(f64::to_string)
        .collect::<Vec<_>>()
        .join(",")
}

impl Report<'_> {
    /// `OUT/NAME` as a display string.
    fn out_path(&self, name: &str) -> String {
        self.out.join(name).display().to_string()
    }

    /// The command lines that reproduce each part: (what, command).
    fn commands(&self) -> Vec<(&'static str, String)> {
        let dir = shell_quote(self.source);
        let options = self
            .speed
            .as_ref()
            .map(|p| {
                p.options
                    .iter()
                    .map(|o| shell_quote(o))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .unwrap_or_default();
        let mut commands = vec![(
            "this page",
            format!(
                "burstcoast report {dir} --out {} --speeds {}{}",
                shell_quote(&self.out.display().to_string()),
                speed_list(self.speeds),
                if options.is_empty() {
                    String::new()
                } else {
                    format!(" --speed-step {} {options}", self.speed_step)
                }
            ),
        )];
        if matches!(self.fit, FitPart::Fitted(_)) {
            commands.push((
                "Fig. 5 fits",
                format!(
                    "burstcoast database fit {dir} --out {}",
                    shell_quote(&self.out_path("fit"))
                ),
            ));
        }
        if self.gait.files.is_some() {
            commands.push((
                "Figs. 6–7 optimisation (the reachable speeds)",
                format!(
                    "burstcoast gait optimize --database {dir} --speeds {} --out {}",
                    speed_list(&self.gait.reachable),
                    shell_quote(&self.out_path("gait"))
                ),
            ));
        }
        if self.speed.is_some() {
            commands.push((
                "metabolic cost curves and optimal speed",
                format!(
                    "burstcoast gait speed --database {dir} --step {} {options} --out {}",
                    self.speed_step,
                    shell_quote(&self.out_path("speed"))
                ),
            ));
        }
        commands
    }

    /// Section 1: the database and its bursts.
    fn database_section(&self, page: &mut Page) {
        let db = self.db;
        let m = &db.manifest;
        let fish = db.fish();
        let (power, force, mass) = units(db);
        let l = fish.length_m;
        page.section(0);
        let dimension = if fish.dimension == 2 {
            "2D: forces, powers and the mass are per metre of depth (N/m, W/m, kg/m)"
        } else {
            "3D: forces in N, powers in W, mass in kg"
        };
        let coast = (db.coast_samples.first(), db.coast_samples.last());
        let coast_range = match coast {
            (Some(a), Some(b)) => format!(
                "{} samples, from {} down to {} L/s over {} s",
                db.coast_samples.len(),
                sig(a.velocity / l, 4),
                sig(b.velocity / l, 4),
                sig(b.time - a.time, 4)
            ),
            _ => "no samples".into(),
        };
        let list = |values: &[f64]| {
            values
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mass_key = format!("mass m [{mass}]");
        let rows: Vec<(&str, String)> = vec![
            ("name", m.name.clone()),
            ("source", self.source.to_string()),
            ("description", m.description.clone()),
            ("dimension and units", dimension.to_string()),
            ("body length L [m]", sig(l, 4)),
            (&mass_key, sig(fish.mass, 4)),
            ("fluid density ρ [kg/m³]", sig(fish.density_kg_per_m3, 4)),
            (
                "kinematic viscosity ν [m²/s]",
                sig(fish.kinematic_viscosity_m2_per_s, 4),
            ),
            ("produced by", fish.produced_by.clone()),
            ("grid: tail-beat frequencies f [Hz]", list(db.frequencies())),
            ("grid: amplitude factors α [1]", list(db.alphas())),
            (
                "bursts (with a time series)",
                format!(
                    "{} ({})",
                    db.bursts.len(),
                    db.bursts
                        .iter()
                        .filter(|b| !db.burst_series(b.frequency, b.alpha).is_empty())
                        .count()
                ),
            ),
            ("coast", coast_range),
            (
                "glide-drag curve",
                format!("{} points", db.glide_drag.len()),
            ),
            (
                "burst rate coefficient a (manifest) [1]",
                sig(m.burst_fit.rate_coefficient, 4),
            ),
        ];
        page.html += &key_values(&rows);
        page.html += "<h3>Bursts</h3>\n";
        let header = [
            "f [Hz]".to_string(),
            "α [1]".into(),
            "A [L]".into(),
            "U_T [L/s]".into(),
            format!("P_T [{power}]"),
            format!("thrust [{force}]"),
        ];
        let rows: Vec<Vec<String>> = db
            .bursts
            .iter()
            .map(|b| {
                vec![
                    b.frequency.to_string(),
                    b.alpha.to_string(),
                    sig(b.amplitude, 4),
                    sig(b.terminal_velocity / l, 4),
                    sig(b.terminal_power, 4),
                    sig4(b.terminal_thrust),
                ]
            })
            .collect();
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        page.html += &table(&header, &rows);
    }

    /// Section 2: Fig. 4 panels of a build folder.
    fn fig4_section(&self, page: &mut Page) {
        page.section(1);
        let part = &self.fig4;
        if !part.cases {
            page.text(
                "The Fig. 4 analogues (body-axis sequence, U*, Ω*, P* and η, T*, D*, C_D of one burst, and \
                 the coast's speed) are per-run outputs of `burstcoast database build`: they are in the \
                 build folder's cases/<entry>/plots/. This database has no cases/ folder.",
            );
            return;
        }
        if let Some((name, f, alpha)) = &part.entry {
            page.text(&format!(
                "Burst entry {name} (f = {f} Hz, α = {alpha}): the grid point closest to the paper's Fig. 4 \
                 case f = {} Hz, α = {}; then the coast entry's speed panel.",
                FIG4_BURST.0, FIG4_BURST.1
            ));
        }
        for note in &part.notes {
            page.note(note);
        }
        page.html += "<div class=\"panels\">\n";
        for p in &part.panels {
            match &p.svg {
                Ok(svg) => {
                    page.figure(&p.path, svg);
                }
                Err(why) => page.note(&format!("{}: {why}", p.path)),
            }
        }
        page.html += "</div>\n";
    }

    /// Section 3: the Fig. 5 fits.
    fn fit_section(&self, page: &mut Page) {
        page.section(2);
        let (fit, files) = match &self.fit {
            FitPart::NoSeries => {
                page.note(
                    "The database has no burst time series (its manifest names no tables.burst_series): \
                     the Fig. 5 fits need every burst's U(t) and P(t), so this section is skipped.",
                );
                return;
            }
            FitPart::Failed(why) => {
                page.note(&format!("The Fig. 5 fits failed: {why}"));
                return;
            }
            FitPart::Fitted(boxed) => (&boxed.0, &boxed.1),
        };
        page.text(&format!(
            "{} of {} bursts have a time series ({} samples pooled). Velocity fit U/U_T = 1 − exp(−a τ) on \
             each time scale τ; the spread is the RMS residual of the scale's own best fit. Files: {}.",
            fit.bursts_with_series,
            fit.bursts,
            fit.samples,
            self.out_path("fit")
        ));
        let rows: Vec<Vec<String>> = fit
            .time_scales
            .iter()
            .map(|t| {
                vec![
                    format!(
                        "{}{}",
                        escape(t.scale),
                        if t.scale == fit.best_time_scale {
                            " (best)"
                        } else {
                            ""
                        }
                    ),
                    escape(t.formula),
                    sig(t.fit.rate, 4),
                    sig(t.fit.r_squared, 6),
                    sig(t.fit.rms_residual, 3),
                    t.fit.samples.to_string(),
                ]
            })
            .collect();
        page.html += &table(
            &[
                "time scale",
                "τ [1]",
                "a [1]",
                "R² [1]",
                "spread (RMS of U/U_T) [1]",
                "samples [1]",
            ],
            &rows,
        );
        let cp = &fit.constant_power;
        let rs = &fit.reynolds_swimming;
        let pc = &fit.power_coefficient;
        let energy = cp.energy_ratio;
        let rows: Vec<(&str, String)> = vec![
            (
                "a on t* (paper: 6.49) [1]",
                format!(
                    "{} (manifest: {})",
                    sig(fit.velocity.rate, 4),
                    fit.manifest_rate_coefficient
                        .map_or_else(|| "none".into(), |a| sig(a, 4))
                ),
            ),
            ("best time scale", fit.best_time_scale.to_string()),
            (
                "RMS of P/P_T − 1 where t* ≥ 1 [1]",
                format!("{} ({} samples)", sig4(cp.rms_late), cp.samples_late),
            ),
            (
                "largest |P/P_T − 1| where t* ≥ 1 [1]",
                sig4(cp.max_abs_late),
            ),
            (
                "RMS of P/P_T − 1, all samples [1]",
                format!("{} ({} samples)", sig(cp.rms_whole, 4), cp.samples_whole),
            ),
            (
                "energy ratio ∫P dt / (P_T Δt): mean, min, max [1]",
                energy.map_or_else(
                    || "–".into(),
                    |s| format!("{}, {}, {}", sig(s.mean, 4), sig(s.min, 4), sig(s.max, 4)),
                ),
            ),
            (
                "C_P: mean, min, max [1]",
                format!(
                    "{}, {}, {}",
                    sig(pc.mean, 4),
                    sig(pc.min, 4),
                    sig(pc.max, 4)
                ),
            ),
            ("C_P definition", fit.forms.power_coefficient.to_string()),
            (
                "Re_T = c Sw^k: c, k, R² (log) [1]",
                format!(
                    "{}, {}, {} ({} bursts)",
                    sig(rs.prefactor, 4),
                    sig(rs.exponent, 4),
                    sig(rs.r_squared, 6),
                    rs.points
                ),
            ),
        ];
        page.html += &key_values(&rows);
        page.html += "<div class=\"panels\">\n";
        for (name, _, svg) in &files.figures {
            page.figure(&format!("{name} (fit/{name}.svg, .png)"), svg);
        }
        page.html += "</div>\n";
    }

    /// Section 4: the optimisation per speed.
    fn gait_section(&self, page: &mut Page) {
        page.section(3);
        let g = &self.gait;
        if let Some(note) = &g.search {
            page.text(&format!(
                "The paper's exhaustive scan: {note}. Files: {}.",
                self.out_path("gait")
            ));
        }
        if !g.report.speeds.is_empty() {
            let rows: Vec<Vec<String>> = g.report.speeds.iter().map(speed_row).collect();
            page.html += &table(
                &[
                    "target U [L/s]",
                    "burst-and-coast f [Hz]",
                    "A [L]",
                    "U_U [L/s]",
                    "U_L [L/s]",
                    "δ [%]",
                    "CoT [1]",
                    "worst CoT [1]",
                    "continuous f [Hz]",
                    "continuous A [L]",
                    "continuous CoT [1]",
                    "continuous / burst-and-coast CoT [1]",
                    "worst / optimal CoT [1]",
                    "flags",
                    "continuous flags",
                ],
                &rows,
            );
            let notes: Vec<String> = g
                .report
                .speeds
                .iter()
                .flat_map(|s| {
                    let bc = s.burst_coast.flags.iter().flatten().map(move |f| {
                        format!("{} L/s, burst-and-coast: {}", sig(s.target, 4), f.message)
                    });
                    let cont = s.continuous.flags.iter().map(move |f| {
                        format!("{} L/s, continuous: {}", sig(s.target, 4), f.message)
                    });
                    bc.chain(cont)
                })
                .collect();
            if !notes.is_empty() {
                page.html += "<h3>Optima that are not free</h3>\n";
                page.text(
                    "Flags: f+ / f- / A+ / A- an edge of the searched box, tB / tC a phase at its minimum \
                     duration, UL / UU / UT a velocity end of the gait family, acc / P an actuator limit.",
                );
                page.html += "<ul>\n";
                for n in notes {
                    page.html += &format!("<li class=\"note\">{}</li>\n", escape(&n));
                }
                page.html += "</ul>\n";
            }
        }
        if !g.unreachable.is_empty() {
            page.html += "<h3>Unreachable speeds</h3>\n<ul>\n";
            for (speed, why) in &g.unreachable {
                page.html += &format!(
                    "<li class=\"note\">{} L/s: unreachable: {}</li>\n",
                    sig(*speed, 4),
                    escape(why)
                );
            }
            page.html += "</ul>\n";
        }
        match &g.files {
            Some(files) => {
                page.html += "<div class=\"panels\">\n";
                for (name, _, svg) in &files.figures {
                    page.figure(&format!("{name} (gait/{name}.svg, .png)"), svg);
                }
                page.html += "</div>\n";
            }
            None => page.note("No target speed is reachable: no gait figures."),
        }
    }

    /// Section 5: the metabolic cost curves and the optimal speed, when the options were given.
    fn metabolic_section(&self, page: &mut Page) {
        page.section(4);
        let Some(part) = &self.speed else {
            page.note(
                "Not computed: the paper's cost is mechanical and rises with speed. Give --basal (a power in \
                 W, or clarke-johnston with --temperature; 2D databases also --depth) and/or \
                 --muscle-efficiency for the metabolic cost curves and the optimal speed.",
            );
            return;
        };
        page.text(&part.model.line());
        page.html += "<ul>\n";
        for line in &part.files.summary {
            page.html += &format!("<li>{}</li>\n", escape(line));
        }
        page.html += "</ul>\n";
        page.text(&format!(
            "Optimal gaits at every scanned speed, the table and the figure's data: {}.",
            self.out_path("speed")
        ));
        page.html += "<div class=\"panels\">\n";
        for (name, _, svg) in &part.files.figures {
            page.figure(&format!("{name} (speed/{name}.svg, .png)"), svg);
        }
        page.html += "</div>\n";
    }

    /// Section 6: the optimal gaits swum closed loop beside the assembled ones, when `gait swim` left
    /// its comparison in the database folder.
    fn swum_section(&self, page: &mut Page) {
        page.section(5);
        let Some(part) = &self.swum else {
            page.note(&format!(
                "Not present: run `burstcoast gait swim --database {0} --speeds 1,2,3,4,5 --out {0}/{GAIT_SWIM_DIR}` \
                 to swim the optimal gaits in the solver and measure the assembly error.",
                self.source
            ));
            return;
        };
        page.text(
            "Each speed's optimal burst-and-coast gait swum in the solver, closed loop (burst until the mean \
             speed over the last tail beat reaches U_U, straighten over half a beat and coast until it falls to \
             U_L), with the database's own fish and numerics; the last bout swum beside the assembled gait. \
             Relative differences are (simulated − assembled)/assembled.",
        );
        let quantities = [
            ("mean_speed", "Ū L/s"),
            ("cot", "CoT"),
            ("t_burst", "t_B s"),
            ("t_coast", "t_C s"),
            ("delta", "δ %"),
        ];
        let mut header = vec![
            "U target L/s".to_string(),
            "f Hz".into(),
            "A L".into(),
            "bouts".into(),
        ];
        for (_, label) in quantities {
            header.push(format!("{label}: assembled / swum (diff)"));
        }
        let rows: Vec<Vec<String>> = part.comparison["speeds"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|r| {
                let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
                let mut row = vec![
                    sig(num(&r["target"]), 3),
                    sig(num(&r["f"]), 3),
                    sig(num(&r["A"]), 3),
                    r["bouts"].to_string(),
                ];
                for (q, _) in quantities {
                    row.push(format!(
                        "{} / {} ({:+.1} %)",
                        sig4(r["assembled"][q].as_f64()),
                        sig4(r["simulated"][q].as_f64()),
                        100.0 * num(&r["relative_difference"][q])
                    ));
                }
                row
            })
            .collect();
        let header: Vec<&str> = header.iter().map(String::as_str).collect();
        page.html += &table(&header, &rows);
        page.html += "<div class=\"panels\">\n";
        for (name, svg) in &part.figures {
            page.figure(&format!("{name} ({GAIT_SWIM_DIR}/{name}, .png)"), svg);
        }
        page.html += "</div>\n";
    }

    /// Section 7: provenance and the commands that reproduce the page.
    fn provenance_section(&self, page: &mut Page) {
        page.section(6);
        let m = &self.db.manifest;
        page.text(&format!(
            "Program: burstcoast {}. Database schema version {}. Produced by: {}.",
            env!("CARGO_PKG_VERSION"),
            m.schema_version,
            m.fish.produced_by
        ));
        page.html += "<h3>Manifest provenance</h3>\n";
        page.pre(&m.provenance);
        if let Some(sweep) = &self.sweep {
            page.html += &format!("<h3>{SWEEP_FILE}</h3>\n");
            page.pre(sweep);
        }
        page.html += "<h3>Commands</h3>\n";
        for (what, command) in self.commands() {
            page.text(&format!("{what}:"));
            page.pre(&command);
        }
    }

    /// The whole page.
    fn html(&self) -> String {
        let name = &self.db.manifest.name;
        let mut page = Page {
            html: format!(
                "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
                 <title>burstcoast report: {0}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
                 <h1>burstcoast report: {0}</h1>\n<nav>",
                escape(name)
            ),
            figures: 0,
        };
        let nav: Vec<String> = SECTIONS
            .iter()
            .map(|(id, title)| format!("<a href=\"#{id}\">{}</a>", escape(title)))
            .collect();
        page.html += &nav.join(" · ");
        page.html += "</nav>\n";
        self.database_section(&mut page);
        self.fig4_section(&mut page);
        self.fit_section(&mut page);
        self.gait_section(&mut page);
        self.metabolic_section(&mut page);
        self.swum_section(&mut page);
        self.provenance_section(&mut page);
        page.html += "</section>\n</body>\n</html>\n";
        page.html
    }

    /// report.json: the numbers of the page.
    fn json(&self) -> Value {
        let db = self.db;
        let l = db.fish().length_m;
        let (power, force, _) = units(db);
        let bursts: Vec<Value> = db
            .bursts
            .iter()
            .map(|b| {
                json!({
                    "f": b.frequency,
                    "alpha": b.alpha,
                    "A": b.amplitude,
                    "U_T": b.terminal_velocity / l,
                    "P_T": b.terminal_power,
                    "thrust": b.terminal_thrust,
                })
            })
            .collect();
        let fit = match &self.fit {
            FitPart::NoSeries => json!({ "status": "no_series" }),
            FitPart::Failed(why) => json!({ "status": "failed", "reason": why }),
            FitPart::Fitted(boxed) => json!({
                "status": "fitted",
                "summary": crate::fit::summary(&boxed.0, &self.out.join("fit")),
                "fit": boxed.0,
            }),
        };
        let speeds: Vec<Value> = self
            .gait
            .report
            .speeds
            .iter()
            .map(|s| {
                json!({
                    "target": s.target,
                    "burst_coast": s.burst_coast,
                    "worst": s.worst,
                    "continuous": s.continuous,
                    "continuous_over_burst_coast": s.continuous.cot / s.burst_coast.cot,
                    "worst_over_optimal": s.worst.cot / s.burst_coast.cot,
                })
            })
            .collect();
        let unreachable: Vec<Value> = self
            .gait
            .unreachable
            .iter()
            .map(|(target, reason)| json!({ "target": target, "reason": reason }))
            .collect();
        let commands: serde_json::Map<String, Value> = self
            .commands()
            .into_iter()
            .map(|(what, command)| (what.to_string(), json!(command)))
            .collect();
        json!({
            "program": { "name": "burstcoast", "version": env!("CARGO_PKG_VERSION") },
            "database": {
                "source": self.source,
                "name": db.manifest.name,
                "description": db.manifest.description,
                "dimension": db.fish().dimension,
                "units": {
                    "f": "Hz", "alpha": "1", "A": "L", "U_T": "L/s", "P_T": power, "thrust": force,
                },
                "fish": db.fish(),
                "grid": { "frequencies": db.frequencies(), "alphas": db.alphas() },
                "rate_coefficient": db.manifest.burst_fit.rate_coefficient,
                "bursts": bursts,
                "provenance": db.manifest.provenance,
                "sweep": self.sweep,
            },
            "fig4": {
                "cases": self.fig4.cases,
                "burst_entry": self.fig4.entry.as_ref().map(|e| &e.0),
                "panels": self.fig4.panels.iter().map(|p| &p.path).collect::<Vec<_>>(),
                "notes": self.fig4.notes,
            },
            "fit": fit,
            "gait": {
                "method": format!("{METHOD:?}").to_lowercase(),
                "search": self.gait.search,
                "units": {
                    "target": "L/s", "f": "Hz", "A": "L", "upper": "L/s", "lower": "L/s",
                    "t_burst": "s", "t_coast": "s", "delta": "%", "cot": "1",
                },
                "speeds": speeds,
                "unreachable": unreachable,
            },
            "metabolic": match &self.speed {
                Some(part) => json!({ "status": "computed", "speed": part.files.json }),
                None => json!({ "status": "not_requested" }),
            },
            "gait_swim": self.swum.as_ref().map(|p| &p.comparison),
            "commands": commands,
        })
    }
}

/// One row of the optimisation table.
fn speed_row(s: &SpeedReport) -> Vec<String> {
    let (b, w, c) = (&s.burst_coast, &s.worst, &s.continuous);
    vec![
        sig(s.target, 4),
        sig(b.f, 3),
        sig(b.a, 4),
        sig(b.upper, 4),
        sig(b.lower, 4),
        sig(b.delta, 3),
        sig(b.cot, 4),
        sig(w.cot, 4),
        sig(c.f, 3),
        sig(c.a, 4),
        sig(c.cot, 4),
        sig(c.cot / b.cot, 3),
        sig(w.cot / b.cot, 3),
        escape(&flag_codes(b.flags.as_deref().unwrap_or(&[]))),
        escape(&flag_codes(&c.flags)),
    ]
}

/// Runs `burstcoast report`.
pub fn run(args: &ReportArgs) -> Result<Said> {
    let mut said = Said::default();
    let speeds = parse_speeds(&args.speeds)?;
    let db = crate::gait_files::load(&args.database)?;
    let dir = (args.database != "paper").then(|| Path::new(&args.database));
    let sweep = match dir.map(|d| d.join(SWEEP_FILE)).filter(|p| p.is_file()) {
        Some(path) => Some(
            std::fs::read_to_string(&path).context(|| format!("cannot read {}", path.display()))?,
        ),
        None => None,
    };
    let report = Report {
        source: &args.database,
        out: &args.out,
        speeds: &speeds,
        db: &db,
        sweep,
        fit: fit_part(&db)?,
        gait: gait_part(&db, &speeds)?,
        fig4: fig4_part(&db, dir),
        speed: speed_part(&db, args)?,
        speed_step: args.speed_step,
        swum: swim_part(dir)?,
    };
    let html = report.html();
    let figures = html.matches("<figure>").count();
    let json_text = serde_json::to_string_pretty(&report.json())
        .map_err(|e| ReportError::Data(format!("cannot encode JSON: {e}")))?;
    if let FitPart::Fitted(boxed) = &report.fit {
        let written = boxed.1.write(&args.out.join("fit"))?;
        said.note(format!(
            "wrote {written} files to {}",
            report.out_path("fit")
        ));
    }
    if let Some(files) = &report.gait.files {
        let written = files.write(&args.out.join("gait"))?;
        said.note(format!(
            "wrote {written} files to {}",
            report.out_path("gait")
        ));
    }
    if let Some(part) = &report.speed {
        let written = part.files.write(&args.out.join("speed"))?;
        said.note(format!(
            "wrote {written} files to {}",
            report.out_path("speed")
        ));
    }
    let mut staged = Staged::new(&args.out)?;
    staged.write("index.html", html.as_bytes())?;
    staged.write("report.json", (json_text + "\n").as_bytes())?;
    staged.commit()?;
    match &report.fit {
        FitPart::NoSeries => said.note("no burst time series in the database: Fig. 5 is skipped"),
        FitPart::Failed(why) => said.note(format!("the Fig. 5 fits failed: {why}")),
        FitPart::Fitted(_) => {}
    }
    for (speed, why) in &report.gait.unreachable {
        said.note(format!("{speed} L/s is unreachable: {why}"));
    }
    if report.gait.reachable.is_empty() {
        said.note(
            "no target speed is reachable with this database: the page has no optimisation table",
        );
    }
    said.note(format!("wrote {}", report.out_path("index.html")));
    let fit_status = match &report.fit {
        FitPart::NoSeries => "no_series",
        FitPart::Failed(_) => "failed",
        FitPart::Fitted(_) => "fitted",
    };
    let summary = json!({
        "database": db.name(),
        "index": report.out_path("index.html"),
        "fit": fit_status,
        "reachable": report.gait.reachable,
        "unreachable": report.gait.unreachable.iter().map(|u| u.0).collect::<Vec<_>>(),
        "figures": figures,
        "metabolic": report.speed.is_some(),
        "out": args.out.display().to_string(),
    });
    said.out(summary.to_string());
    Ok(said)
}
