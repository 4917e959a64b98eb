//! The native module of the `burstcoast` Python package: the gait method, the reports and the case
//! runs of the Rust crates, called from Python. Every function returns JSON text (the objects the
//! command line prints or writes) that the Python layer turns into dictionaries and NumPy arrays, and
//! raises the exceptions of `burstcoast.errors` with the command line's one-line messages.

mod errors;
mod monitor;

use std::path::{Path, PathBuf};

use errors::{Kind, report_error, run_error};
use pyo3::prelude::*;
use reports::gait_files::{self, MethodArg};
use reports::options::{LimitArgs, MetabolicArgs};
use serde::Deserialize;

/// A gait database: the `paper` surrogate or a database folder, with where it came from.
#[pyclass(frozen, name = "NativeDatabase", module = "burstcoast._native")]
struct NativeDatabase {
    /// The database.
    db: gait::Database,
    /// `paper` or the folder it was read from, as given.
    source: String,
}

#[pymethods]
impl NativeDatabase {
    /// Reads `source`: `paper` (the built-in surrogate of the paper's fits) or a database folder.
    #[new]
    fn new(source: String) -> PyResult<Self> {
        let db = gait_files::load(&source).map_err(report_error)?;
        Ok(Self { db, source })
    }

    /// The database's name (its manifest's).
    #[getter]
    fn name(&self) -> String {
        self.db.name().to_string()
    }

    /// `paper` or the folder it was read from.
    #[getter]
    fn source(&self) -> String {
        self.source.clone()
    }

    /// The fish, fluid and model of the database as JSON (SI units).
    fn fish_json(&self) -> PyResult<String> {
        serde_json::to_string(self.db.fish()).map_err(|e| Kind::Data.raise(e.to_string()))
    }

    /// The burst table as JSON columns: frequency (Hz), alpha, amplitude (L), terminal velocity
    /// (L/s) and terminal power (W; 2D: W/m).
    fn bursts_json(&self) -> String {
        let length = self.db.fish().length_m;
        let column = |f: &dyn Fn(&gait::database::BurstEntry) -> f64| -> Vec<f64> {
            self.db.bursts.iter().map(f).collect()
        };
        serde_json::json!({
            "frequency": column(&|b| b.frequency),
            "alpha": column(&|b| b.alpha),
            "amplitude": column(&|b| b.amplitude),
            "terminal_velocity": column(&|b| b.terminal_velocity / length),
            "terminal_power": column(&|b| b.terminal_power),
        })
        .to_string()
    }
}

/// The metabolic cost model and the actuator limits, as keyword options (the command line's flags
/// with `_` for `-`).
#[derive(Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Options {
    basal: Option<String>,
    temperature: Option<f64>,
    depth: Option<f64>,
    muscle_efficiency: Option<f64>,
    coast_factor: Option<f64>,
    min_frequency: Option<f64>,
    max_frequency: Option<f64>,
    min_amplitude: Option<f64>,
    max_amplitude: Option<f64>,
    max_power: Option<f64>,
    min_burst: Option<f64>,
    min_coast: Option<f64>,
    max_acceleration: Option<f64>,
}

impl Options {
    /// The options from their JSON object; an unknown name is refused with the allowed ones.
    fn parse(text: &str) -> PyResult<Self> {
        serde_json::from_str(text).map_err(|e| Kind::Invalid.raise(format!("options: {e}")))
    }

    /// The metabolic cost model's options.
    fn metabolic(&self) -> MetabolicArgs {
        MetabolicArgs {
            basal: self.basal.clone(),
            temperature: self.temperature,
            depth: self.depth,
            muscle_efficiency: self.muscle_efficiency,
            coast_factor: self.coast_factor,
        }
    }

    /// Whether any actuator limit is given.
    fn has_limits(&self) -> bool {
        [
            self.min_frequency,
            self.max_frequency,
            self.min_amplitude,
            self.max_amplitude,
            self.max_power,
            self.min_burst,
            self.min_coast,
            self.max_acceleration,
        ]
        .iter()
        .any(Option::is_some)
    }

    /// The actuator limits' options.
    fn limits(&self) -> LimitArgs {
        LimitArgs {
            min_frequency: self.min_frequency,
            max_frequency: self.max_frequency,
            min_amplitude: self.min_amplitude,
            max_amplitude: self.max_amplitude,
            max_power: self.max_power,
            min_burst: self.min_burst,
            min_coast: self.min_coast,
            max_acceleration: self.max_acceleration,
        }
    }
}

/// The optimiser named `method`: `scan` (the paper's grid search) or `fast`.
fn method(name: &str) -> PyResult<gait::Method> {
    match name {
        "scan" => Ok(MethodArg::Scan.method()),
        "fast" => Ok(MethodArg::Fast.method()),
        other => Err(Kind::Invalid.raise(format!(
            "method: `{other}` is not an optimiser; allowed: \"scan\", \"fast\""
        ))),
    }
}

/// The optimal burst-and-coast and continuous gaits and the worst burst-and-coast gait at each of
/// `speeds` (L/s): the JSON `gait optimize --json` prints, and the note on the search box, the cost
/// and the limits.
#[pyfunction]
fn optimize(
    py: Python<'_>,
    db: &NativeDatabase,
    speeds: Vec<f64>,
    method_name: &str,
    options: &str,
) -> PyResult<(String, String)> {
    let options = Options::parse(options)?;
    let method = method(method_name)?;
    let found = py
        .detach(|| {
            let found = gait_files::optimize_database(
                &db.db,
                &speeds,
                method,
                &options.metabolic(),
                &options.limits(),
            )?;
            Ok((found.json(&db.db)?, found.note))
        })
        .map_err(report_error)?;
    Ok(found)
}

/// The optimal continuous gait at each of `speeds` (L/s): the JSON `gait continuous --json` prints.
#[pyfunction]
fn continuous(db: &NativeDatabase, speeds: Vec<f64>) -> PyResult<String> {
    let report = gait_files::continuous_gaits(&db.db, &db.source, &speeds).map_err(report_error)?;
    gait_files::json(&report).map_err(report_error)
}

/// The burst-and-coast gait at `frequency` (Hz) and `amplitude` (L) between `lower` and `upper`
/// (L/s): the summary `gait assemble --json` prints and its time series over three cycles (time s,
/// velocity L/s, distance L, power W or W/m, bursting).
#[pyfunction]
fn assemble(
    db: &NativeDatabase,
    frequency: f64,
    amplitude: f64,
    upper: f64,
    lower: f64,
) -> PyResult<String> {
    let (report, g, burst) = gait_files::assemble_gait(&db.db, frequency, amplitude, upper, lower)
        .map_err(report_error)?;
    let length = db.db.fish().length_m;
    let points = gait::time_series(&g, &burst, db.db.coast(), 3, 100);
    let column =
        |f: &dyn Fn(&gait::SeriesPoint) -> f64| -> Vec<f64> { points.iter().map(f).collect() };
    let series = serde_json::json!({
        "time": column(&|p| p.time),
        "velocity": column(&|p| p.velocity / length),
        "distance": column(&|p| p.distance / length),
        "power": column(&|p| p.power),
        "bursting": points.iter().map(|p| p.bursting).collect::<Vec<bool>>(),
    });
    let summary = serde_json::to_value(&report).map_err(|e| Kind::Data.raise(e.to_string()))?;
    Ok(serde_json::json!({ "summary": summary, "series": series }).to_string())
}

/// The Fig. 5 fits of a database folder with burst time series: the JSON `database fit` prints,
/// without `out` when nothing is written, and its notes. With `out`, also writes its tables and
/// figures there.
#[pyfunction]
#[pyo3(signature = (source, out=None))]
fn fit(py: Python<'_>, source: PathBuf, out: Option<PathBuf>) -> PyResult<(String, String)> {
    let Some(out) = out else {
        let (fig5, note) = py
            .detach(|| reports::fit::fit_folder(&source))
            .map_err(report_error)?;
        let mut summary = reports::fit::summary(&fig5, Path::new(""));
        if let Some(map) = summary.as_object_mut() {
            map.remove("out");
        }
        return Ok((summary.to_string(), note.unwrap_or_default()));
    };
    let args = reports::fit::FitArgs {
        database: source,
        out: Some(out),
    };
    let said = py
        .detach(|| reports::fit::run(&args))
        .map_err(report_error)?;
    Ok((said.stdout.trim_end().to_string(), said.stderr))
}

/// Writes the HTML report of the database `source` to `out` (the `report` command) with the gaits
/// at `speeds` (L/s) and the metabolic curves every `speed_step` (L/s) when `options` give a cost
/// model; returns what the command prints: (standard output, notes).
#[pyfunction]
fn report(
    py: Python<'_>,
    source: String,
    out: PathBuf,
    speeds: Vec<f64>,
    speed_step: f64,
    options: &str,
) -> PyResult<(String, String)> {
    let options = Options::parse(options)?;
    if options.has_limits() {
        return Err(Kind::Invalid.raise(
            "options: the report takes the metabolic options only (basal, temperature, depth, muscle_efficiency, coast_factor)".to_string(),
        ));
    }
    let args = reports::page::ReportArgs {
        database: source,
        out,
        speeds: speeds
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(","),
        speed_step,
        metabolic: options.metabolic(),
    };
    let said = py
        .detach(|| reports::page::run(&args))
        .map_err(report_error)?;
    Ok((said.stdout, said.stderr))
}

/// The mean-speed scan of `gait speed` over `speeds` (L/s; `None`: every `step` L/s up to the fastest
/// terminal speed): the optimal gaits of both kinds at each speed, mechanical and metabolic costs, the
/// optimal speeds, as the JSON `gait speed --json` prints, and the notes. With `out`, also writes its
/// table and figures there.
#[pyfunction]
#[pyo3(signature = (db, speeds, step, method_name, options, out=None))]
fn speed(
    py: Python<'_>,
    db: &NativeDatabase,
    speeds: Option<Vec<f64>>,
    step: f64,
    method_name: &str,
    options: &str,
    out: Option<PathBuf>,
) -> PyResult<(String, String)> {
    let options = Options::parse(options)?;
    let method = method(method_name)?;
    py.detach(|| {
        let (settings, model, scan, note) = reports::speed::scan(
            &db.db,
            &options.metabolic(),
            &options.limits(),
            speeds.as_deref(),
            step,
            method,
        )?;
        let files =
            reports::speed::SpeedFiles::render(&db.db, &scan, &settings, model.as_ref(), &note)?;
        if let Some(out) = &out {
            files.write(out)?;
        }
        let length = db.db.fish().length_m;
        let mut notes = vec![note];
        notes.extend(
            scan.unreachable
                .iter()
                .map(|(u, why)| format!("{:.3} L/s is unreachable: {why}", u / length)),
        );
        let text = serde_json::to_string_pretty(&files.json)
            .map_err(|e| reports::ReportError::Data(e.to_string()))?;
        Ok((text, notes.join("\n")))
    })
    .map_err(report_error)
}

/// A case given as JSON (a flow or swimming case's tables) as TOML text.
#[pyfunction]
fn case_toml(case: &str) -> PyResult<String> {
    let value: serde_json::Value =
        serde_json::from_str(case).map_err(|e| Kind::Case.raise(format!("case: {e}")))?;
    toml::to_string(&value).map_err(|e| Kind::Case.raise(format!("case: {e}")))
}

/// Issues each line as a Python `RuntimeWarning`.
fn warn_all(py: Python<'_>, lines: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
    for line in lines {
        let text = std::ffi::CString::new(line.replace('\0', " "))
            .map_err(|e| Kind::Data.raise(e.to_string()))?;
        PyErr::warn(py, category.as_any(), &text, 2)?;
    }
    Ok(())
}

/// Runs the case file `case` into `out` with the GIL released. It stops after the step in progress
/// when a signal handler raises (`signals`: started from the main thread) or when `cancel.is_set()`;
/// the run is then resumable. Its notes become `RuntimeWarning`s. Returns what the run did as JSON.
#[pyfunction]
#[pyo3(signature = (case, out, resume=false, stop_after=None, signals=true, cancel=None))]
fn run(
    py: Python<'_>,
    case: PathBuf,
    out: PathBuf,
    resume: bool,
    stop_after: Option<u64>,
    signals: bool,
    cancel: Option<Py<PyAny>>,
) -> PyResult<String> {
    let watch = monitor::Watch::new(signals, cancel);
    let options = runs::RunOptions { resume, stop_after };
    let outcome = py.detach(|| runs::run_file(&case, &out, &options, &watch));
    warn_all(py, &watch.notes())?;
    let value = match outcome.map_err(run_error)? {
        runs::Outcome::Flow {
            steps, time, wall, ..
        } => {
            serde_json::json!({ "status": "finished", "steps": steps, "time": time, "wall": wall })
        }
        runs::Outcome::Summary(_) => serde_json::json!({ "status": "finished" }),
        runs::Outcome::Stopped {
            steps,
            time,
            reason,
        } => {
            if reason == runs::StopReason::Interrupted {
                let resume = format!(
                    "{}: stopped at t = {time} s after {steps} steps; run again with resume=True to continue",
                    out.display()
                );
                return Err(match watch.take_stop() {
                    Some(monitor::Stop::Signal(e)) => {
                        warn_all(py, &[resume])?;
                        e
                    }
                    Some(monitor::Stop::Cancelled) => Kind::Cancelled.raise(resume),
                    _ => pyo3::exceptions::PyRuntimeError::new_err(resume),
                });
            }
            serde_json::json!({ "status": "stopped", "steps": steps, "time": time })
        }
    };
    Ok(value.to_string())
}

/// The module: the database class, the gait functions, the reports and the runs.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeDatabase>()?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(continuous, m)?)?;
    m.add_function(wrap_pyfunction!(assemble, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(speed, m)?)?;
    m.add_function(wrap_pyfunction!(case_toml, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
