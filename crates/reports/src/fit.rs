//! `burstcoast database fit`: the paper's Fig. 5 fits on a database's burst time series.
//!
//! Computes everything first ([`gait::fit::fit_database`]; for a build folder not assembled yet, over
//! the bursts it has finished: [`gait::fit::fit_bursts`]), then stages `fit.json`, `fit_cases.csv`,
//! `fit_series.csv` and the Fig. 5 plots (PNG + SVG) and moves them into place together, then prints a
//! one-line JSON summary. A database without burst time series is refused before anything is written.

use crate::error::{ReportError, Result, Said};
use database::assemble::finished_bursts;
use database::layout::{SWEEP_FILE, folder_sweep};
use gait::Database;
use gait::database::MANIFEST;
use gait::fit::{Fig5, TimeScale, fit_bursts, fit_database};
use serde_json::json;
use std::path::{Path, PathBuf};

use crate::fit_figures::fit_figures;
use render::plot::{self, Figure};
use render::staged::Staged;

/// Arguments of `database fit`.
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct FitArgs {
    /// Database folder (manifest.json with a burst_series table), or a build folder not assembled
    /// yet (its finished bursts are fitted).
    pub database: PathBuf,
    /// Output folder (default: DATABASE/fit).
    #[cfg_attr(feature = "cli", arg(long))]
    pub out: Option<PathBuf>,
}

/// A number in shortest round-trip form, in exponent notation when very small or large.
fn number(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// A CSV cell: [`number`], empty when absent.
fn cell(v: Option<f64>) -> String {
    v.map(number).unwrap_or_default()
}

/// `fit_cases.csv`: one row per burst of the grid.
fn cases_csv(fit: &Fig5) -> String {
    let (power, force) = if fit.dimension == 2 {
        ("W/m", "N/m")
    } else {
        ("W", "N")
    };
    let mut text = format!(
        "frequency [Hz],alpha [1],amplitude [L],terminal_velocity [m/s],terminal_power [{power}],\
         terminal_thrust [{force}],series_samples [1],t_star_end [1],power_coefficient [1],\
         reynolds_terminal [1],swimming_number [1],reynolds_wave [1],thrust_star [1],power_star [1],\
         power_rms [1],power_rms_late [1],energy_ratio [1]\n"
    );
    for c in &fit.cases {
        let row = [
            Some(c.frequency),
            Some(c.alpha),
            Some(c.amplitude),
            Some(c.terminal_velocity),
            Some(c.terminal_power),
            c.terminal_thrust,
            Some(c.series_samples as f64),
            c.t_star_end,
            Some(c.power_coefficient),
            Some(c.reynolds_terminal),
            Some(c.swimming_number),
            Some(c.reynolds_wave),
            c.thrust_star,
            Some(c.power_star),
            c.power_rms,
            c.power_rms_late,
            c.energy_ratio,
        ];
        text += &row.map(cell).join(",");
        text.push('\n');
    }
    text
}

/// `fit_series.csv`: every normalised sample on every time scale.
fn series_csv(fit: &Fig5) -> String {
    let scales: Vec<String> = TimeScale::ALL
        .iter()
        .map(|s| format!("{} [1]", s.name()))
        .collect();
    let mut text = format!(
        "frequency [Hz],alpha [1],time [s],{},U_over_U_T [1],P_over_P_T [1]\n",
        scales.join(",")
    );
    for c in &fit.curves {
        for s in &c.samples {
            let scaled: Vec<String> = s.scaled.iter().map(|&v| number(v)).collect();
            text += &format!(
                "{},{},{},{},{},{}\n",
                c.entry.frequency,
                c.entry.alpha,
                number(s.time),
                scaled.join(","),
                number(s.velocity),
                number(s.power)
            );
        }
    }
    text
}

/// The files `database fit` writes for one fit, rendered in memory; the PNGs are drawn when written.
pub struct FitFiles {
    json: String,
    cases: String,
    series: String,
    /// The Fig. 5 panels: file stem, figure and its SVG text.
    pub figures: Vec<(String, Figure, String)>,
}

impl FitFiles {
    /// Renders `fit.json`, the two tables and every panel of `fit`.
    pub fn render(fit: &Fig5) -> Result<Self> {
        let json = serde_json::to_string_pretty(fit)
            .map_err(|e| ReportError::Data(format!("cannot encode JSON: {e}")))?;
        let figures = fit_figures(fit)
            .into_iter()
            .map(|(name, figure)| {
                let svg = plot::svg(&figure)?;
                Ok((name, figure, svg))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            json: json + "\n",
            cases: cases_csv(fit),
            series: series_csv(fit),
            figures,
        })
    }

    /// Stages every file in `out` and moves them into place together; returns how many were written.
    pub fn write(&self, out: &Path) -> Result<usize> {
        let mut staged = Staged::new(out)?;
        staged.write("fit.json", self.json.as_bytes())?;
        staged.write("fit_cases.csv", self.cases.as_bytes())?;
        staged.write("fit_series.csv", self.series.as_bytes())?;
        plot::stage_figures(&mut staged, &self.figures)?;
        Ok(staged.commit()?.len())
    }
}

/// The one-line JSON summary of a fit written to `out`.
pub fn summary(fit: &Fig5, out: &Path) -> serde_json::Value {
    let spreads: serde_json::Map<String, serde_json::Value> = fit
        .time_scales
        .iter()
        .map(|t| (t.scale.to_string(), json!(t.fit.rms_residual)))
        .collect();
    json!({
        "database": fit.database,
        "dimension": fit.dimension,
        "bursts": fit.bursts,
        "grid_bursts": fit.grid_bursts,
        "bursts_with_series": fit.bursts_with_series,
        "a": fit.velocity.rate,
        "r_squared": fit.velocity.r_squared,
        "best_time_scale": fit.best_time_scale,
        "spread": spreads,
        "power_rms_late": fit.constant_power.rms_late,
        "k": fit.reynolds_swimming.exponent,
        "c": fit.reynolds_swimming.prefactor,
        "re_sw_r_squared": fit.reynolds_swimming.r_squared,
        "power_coefficient_mean": fit.power_coefficient.mean,
        "out": out.display().to_string(),
    })
}

/// The Fig. 5 fit of folder `dir`: an assembled database's or, in a build folder without a manifest
/// yet, that of the bursts it has finished so far (its `grid_bursts` set, with a note saying how
/// many of how many it fitted).
pub fn fit_folder(dir: &Path) -> Result<(Fig5, Option<String>)> {
    let in_dir = |e: gait::GaitError| ReportError::Data(format!("database {}: {e}", dir.display()));
    if dir.join(MANIFEST).exists() || !dir.join(SWEEP_FILE).exists() {
        let db = Database::load(dir).map_err(in_dir)?;
        return Ok((fit_database(&db).map_err(in_dir)?, None));
    }
    let sweep = folder_sweep(dir)?;
    let of = sweep.grid.frequencies.len() * sweep.grid.alphas.len();
    let Some(finished) = finished_bursts(&sweep, dir)? else {
        return Err(ReportError::Refused(format!(
            "database {}: not assembled yet and none of its {of} bursts has finished; \
             `database status` shows where the build stands",
            dir.display()
        )));
    };
    let mut fit = fit_bursts(
        &sweep.database.name,
        &finished.fish,
        &finished.bursts,
        &finished.series,
        None,
    )
    .map_err(in_dir)?;
    fit.grid_bursts = Some(of);
    let note = format!(
        "database {}: not assembled yet; fitting the {} of its {of} bursts that have finished",
        dir.display(),
        finished.bursts.len()
    );
    Ok((fit, Some(note)))
}

/// Fits and writes the Fig. 5 analogues of folder `dir` ([`fit_folder`]).
pub fn run(args: &FitArgs) -> Result<Said> {
    let mut said = Said::default();
    let dir = &args.database;
    let (fit, note) = fit_folder(dir)?;
    if let Some(note) = note {
        said.note(note);
    }
    let out = args.out.clone().unwrap_or_else(|| dir.join("fit"));
    let files = FitFiles::render(&fit)?;
    let written = files.write(&out)?;
    said.note(format!("wrote {written} files to {}", out.display()));
    if fit.cases.iter().all(|c| c.thrust_star.is_none()) {
        said.note("no terminal thrust in the bursts table: the T*_T map (fig5f) is not drawn");
    }
    said.out(summary(&fit, &out).to_string());
    Ok(said)
}
