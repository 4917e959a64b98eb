//! The optimiser's gaits swum in the solver: for each target speed, the optimal burst-and-coast gait of
//! a database run closed loop ([`cases::swim_case::GaitSpec`]) with the database's own fish, fluid,
//! window and numerics (the sweep stored in its folder), and the assembly error: the assembled and
//! the simulated mean speed, cost of transport, t_B, t_C and δ side by side. Each speed is an entry
//! (`OUT/speed-<U>/`) that resumes from its checkpoints and is skipped once done.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{DatabaseError, IoContext as _, Result};
use crate::layout::{SWEEP_FILE, sha256_file};
use crate::series::Samples;
use cases::sweep::Sweep;
use cases::swim_case::{EstimateSpec, GaitSpec, SwimCase};
use gait::{Database, Gait, Method};
use render::plot::{Figure, PALETTE, Series, Style};
use render::staged::Staged;
use runs::Outcome;
use runs::swim_outputs::per_dimension;
use runs::swim_run::{SwimRun, run_case};
use serde_json::{Value, json};
use swimmer::{Envelope, Undulation};

/// What to swim, and how.
#[derive(Clone, Copy, Debug)]
pub struct SwimOptions<'a> {
    /// The database folder (with the `sweep.toml` that built it).
    pub database: &'a Path,
    /// Target mean speeds, L/s.
    pub speeds: &'a [f64],
    /// Output folder: one entry per speed and the comparison.
    pub out: &'a Path,
    /// Speeds run at once (default: the number of cores); each gets cores / jobs threads.
    pub jobs: Option<usize>,
    /// Bouts swum after the first burst from rest and its coast.
    pub bouts: usize,
    /// The optimiser.
    pub method: Method,
    /// Stop every run after this many steps, as a killed one would (for testing resumption).
    pub stop_after: Option<u64>,
}

/// One target speed: the optimal gait as assembled and as swum.
#[derive(Clone, Debug)]
pub struct Swum {
    /// Target mean speed, L/s.
    pub target: f64,
    /// The amplitude factor α of Eq. 1 that gives the gait's amplitude.
    pub alpha: f64,
    /// The assembled gait (SI).
    pub assembled: Gait,
    /// The bouts swum, as `bouts.csv` holds them (SI).
    pub bouts: Vec<BoutRow>,
    /// The entry's folder.
    pub dir: PathBuf,
}

/// One row of an entry's `bouts.csv` (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoutRow {
    /// When the bout's burst began, s.
    pub start: f64,
    /// When it ended, s.
    pub end: f64,
    /// Burst duration, s.
    pub t_burst: f64,
    /// Coast duration, s.
    pub t_coast: f64,
    /// Mean speed, m/s.
    pub mean_speed: f64,
    /// Cost of transport E/(m g d).
    pub cot: f64,
    /// Highest and lowest speed estimate (the mean over the last tail beat) in the bout, m/s.
    pub estimate_range: [f64; 2],
    /// Distance swum, m.
    pub distance: f64,
    /// Mechanical energy spent, J (2D: J/m).
    pub energy: f64,
}

/// The bouts compared with the assembled gait: every bout after the first (the first still carries
/// the start from rest), or the only one.
fn compared(bouts: &[BoutRow]) -> &[BoutRow] {
    if bouts.len() > 1 { &bouts[1..] } else { bouts }
}

/// The mean of `f` over `bouts`.
fn mean(bouts: &[BoutRow], f: impl Fn(&BoutRow) -> f64) -> f64 {
    bouts.iter().map(f).sum::<f64>() / bouts.len() as f64
}

/// The entry name of a target speed (L/s).
fn entry_name(speed: f64) -> String {
    format!("speed-{speed}")
}

/// The amplitude factor α whose tail amplitude at full envelope is `amplitude` (L), by bisection on
/// the corrected kinematics the database's bursts were measured with.
fn alpha_for(amplitude: f64, frequency: f64) -> Result<f64> {
    let tail = |alpha: f64| -> Result<f64> {
        let u = Undulation::new(
            frequency,
            alpha,
            swimmer::kinematics::DEFAULT_WAVELENGTH,
            Envelope::Always,
        )
        .map_err(|e| DatabaseError::Data(format!("kinematics: {e}")))?;
        Ok(u.tail_amplitude())
    };
    let (mut lo, mut hi) = (0.0, 0.5);
    if tail(hi)? < amplitude {
        return Err(DatabaseError::Refused(format!(
            "amplitude {amplitude} L: no α up to {hi} reaches it"
        )));
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if tail(mid)? < amplitude {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The closed-loop case of an optimal gait, capped at a duration that leaves it room for its bouts.
fn gait_case(sweep: &Sweep, db: &Database, g: &Gait, alpha: f64, bouts: usize) -> Result<SwimCase> {
    let burst = db.burst(g.frequency, g.amplitude)?;
    let rise = burst.time_at(g.upper);
    // Room for the first burst and coast and every bout at three times their assembled length,
    // plus the estimate's lag and the ramps.
    let duration = 3.0 * (rise + (bouts as f64 + 1.0) * g.period()) + 4.0 / g.frequency;
    let spec = GaitSpec {
        upper: g.upper,
        lower: g.lower,
        bouts,
        repeat_tolerance: None,
        ramp: None,
        estimate: EstimateSpec::PeriodMean,
        time_constant: None,
    };
    let mut case = sweep.gait_case(g.frequency, alpha, spec, duration);
    case.run.checkpoint_interval = (duration / 20.0).min(0.25);
    Ok(case)
}

/// The columns `names` of the CSV file at `path` (comment lines start with `#`), row by row.
fn read_columns<const N: usize>(path: &Path, names: [&str; N]) -> Result<Vec<[f64; N]>> {
    Samples::read(path)?.columns(names, path)
}

/// Reads an entry's `bouts.csv`, written by a run of `dimension`.
fn read_bouts(path: &Path, dimension: usize) -> Result<Vec<BoutRow>> {
    let energy = per_dimension("energy_J_m", dimension);
    let rows = read_columns(
        path,
        [
            "start_s",
            "end_s",
            "t_burst_s",
            "t_coast_s",
            "mean_speed_m_s",
            "cost_of_transport",
            "estimate_max_m_s",
            "estimate_min_m_s",
            "distance_m",
            &energy,
        ],
    )?;
    Ok(rows
        .into_iter()
        .map(
            |[
                start,
                end,
                t_burst,
                t_coast,
                mean_speed,
                cot,
                e_max,
                e_min,
                distance,
                energy,
            ]| {
                BoutRow {
                    start,
                    end,
                    t_burst,
                    t_coast,
                    mean_speed,
                    cot,
                    estimate_range: [e_max, e_min],
                    distance,
                    energy,
                }
            },
        )
        .collect())
}

/// Runs one speed's entry (or finds it done); returns whether it finished.
fn run_entry(
    dir: &Path,
    case: &SwimCase,
    stop_after: Option<u64>,
    monitor: &dyn runs::Monitor,
    label: &str,
) -> Result<bool> {
    let done = dir.join("done.json");
    let hash = case.hash();
    if let Ok(text) = std::fs::read_to_string(&done)
        && serde_json::from_str::<Value>(&text)
            .ok()
            .is_some_and(|v| v["case_hash"] == hash.as_str())
    {
        return Ok(true);
    }
    std::fs::create_dir_all(dir).context(|| format!("cannot create {}", dir.display()))?;
    let case_file = dir.join("case.toml");
    let text = toml::to_string(case).map_err(|e| DatabaseError::Data(format!("{label}: {e}")))?;
    if case_file.exists() && std::fs::read_to_string(&case_file).ok().as_deref() != Some(&text) {
        std::fs::remove_dir_all(dir).context(|| format!("cannot remove {}", dir.display()))?;
        std::fs::create_dir_all(dir).context(|| format!("cannot create {}", dir.display()))?;
    }
    render::write_atomic(&case_file, text.as_bytes())?;
    let run = SwimRun {
        case,
        case_path: Path::new("case.toml"),
        out: dir,
        resume: true,
        stop_after,
        glide: None,
        monitor,
        label,
    };
    match run_case(&run)? {
        Outcome::Summary(_) => {
            let record = json!({
                "case_hash": hash,
                "summary_sha256": sha256_file(&dir.join("summary.json"))?,
                "bouts_sha256": sha256_file(&dir.join("bouts.csv"))?,
            });
            render::write_atomic(&done, format!("{record:#}\n").as_bytes())?;
            Ok(true)
        }
        _ => Ok(false),
    }
}

/// Swims the optimal gait of each speed; `Some` with the comparison once every speed is done,
/// `None` when runs were stopped before their end.
pub fn swim(opts: &SwimOptions, monitor: &dyn runs::Monitor) -> Result<Option<Value>> {
    if opts.speeds.is_empty() {
        return Err(DatabaseError::Refused(
            "--speeds: no speed given; expected at least one speed in L/s".into(),
        ));
    }
    if let Some(bad) = opts.speeds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(DatabaseError::Refused(format!(
            "--speeds: {bad} is not a positive speed in L/s"
        )));
    }
    if opts.bouts == 0 {
        return Err(DatabaseError::Refused(
            "--bouts: 0 is not allowed; expected at least one bout".into(),
        ));
    }
    if opts.jobs == Some(0) {
        return Err(DatabaseError::Refused(
            "--jobs: 0 is not allowed; expected at least 1 speed at a time".into(),
        ));
    }
    let dir = opts.database;
    let db = Database::load(dir)
        .map_err(|e| DatabaseError::Data(format!("--database {}: {e}", dir.display())))?;
    let sweep_file = dir.join(SWEEP_FILE);
    if !sweep_file.is_file() {
        return Err(DatabaseError::Refused(format!(
            "--database {}: holds no {SWEEP_FILE}; the gaits are swum with the sweep that built the database (its fish, fluid, window and numerics)",
            dir.display()
        )));
    }
    let sweep = Sweep::load(&sweep_file)?;
    let length = db.fish().length_m;
    if (sweep.fish.length - length).abs() > 1e-12 * length {
        return Err(DatabaseError::Refused(format!(
            "--database {}: its sweep's fish is {} m long, the database's {length} m",
            dir.display(),
            sweep.fish.length
        )));
    }
    let targets: Vec<f64> = opts.speeds.iter().map(|s| s * length).collect();
    let optima = gait::optimize(&db, &targets, opts.method)
        .map_err(|e| DatabaseError::Refused(format!("--speeds: {e}")))?;
    let mut planned = Vec::with_capacity(optima.len());
    for (&speed, o) in opts.speeds.iter().zip(&optima) {
        let g = o.optimal;
        let alpha = alpha_for(g.amplitude, g.frequency)?;
        let case = gait_case(&sweep, &db, &g, alpha, opts.bouts)?;
        planned.push((speed, alpha, g, case, opts.out.join(entry_name(speed))));
    }
    std::fs::create_dir_all(opts.out)
        .context(|| format!("cannot create {}", opts.out.display()))?;
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = opts.jobs.unwrap_or(cores).min(planned.len()).max(1);
    let threads = (cores / jobs).max(1);
    let queue = Mutex::new((0..planned.len()).rev().collect::<Vec<_>>());
    let finished = Mutex::new(vec![false; planned.len()]);
    let poisoned = || DatabaseError::Data("a run thread panicked".into());
    let worker = || -> Result<()> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| DatabaseError::Data(format!("cannot start a thread pool: {e}")))?;
        loop {
            let Some(k) = queue.lock().map_err(|_| poisoned())?.pop() else {
                return Ok(());
            };
            let (speed, _, _, case, entry) = &planned[k];
            let label = format!("{:<12}", entry_name(*speed));
            let done = pool.install(|| run_entry(entry, case, opts.stop_after, monitor, &label))?;
            finished.lock().map_err(|_| poisoned())?[k] = done;
            if done {
                monitor.note(&format!("gait swim: {} done", entry_name(*speed)));
            }
        }
    };
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..jobs).map(|_| s.spawn(worker)).collect();
        for h in handles {
            h.join().map_err(|_| poisoned())??;
        }
        Ok::<(), DatabaseError>(())
    })?;
    if finished.lock().map_err(|_| poisoned())?.iter().any(|d| !d) {
        return Ok(None);
    }
    let mut swum = Vec::with_capacity(planned.len());
    for (speed, alpha, g, _, entry) in planned {
        let bouts = read_bouts(&entry.join("bouts.csv"), sweep.dimension)?;
        if bouts.is_empty() {
            return Err(DatabaseError::Data(format!(
                "{}: no bout was completed before run.duration; the gait's thresholds are not reached",
                entry.display()
            )));
        }
        swum.push(Swum {
            target: speed,
            alpha,
            assembled: g,
            bouts,
            dir: entry,
        });
    }
    let comparison = comparison(&db, &swum);
    write_files(&db, &swum, &comparison, opts.out)?;
    Ok(Some(comparison))
}

/// The relative difference (simulated − assembled)/assembled.
fn relative(simulated: f64, assembled: f64) -> f64 {
    (simulated - assembled) / assembled
}

/// The side-by-side table: for each speed the assembled gait and its last swum bout (speeds in L/s).
fn comparison(db: &Database, swum: &[Swum]) -> Value {
    let length = db.fish().length_m;
    let rows: Vec<Value> = swum
        .iter()
        .filter(|s| !s.bouts.is_empty())
        .map(|s| {
            let g = &s.assembled;
            let b = compared(&s.bouts);
            let duration: f64 = b.iter().map(|b| b.end - b.start).sum();
            let distance: f64 = b.iter().map(|b| b.distance).sum();
            let energy: f64 = b.iter().map(|b| b.energy).sum();
            let speed = distance / duration;
            // The cost of the bouts together, E/(m g d) with the run's own weight m g.
            let weight = b[0].energy / (b[0].cot * b[0].distance);
            let cot = energy / (weight * distance);
            let t_burst = mean(b, |b| b.t_burst);
            let t_coast = mean(b, |b| b.t_coast);
            // The assembled gait's speed runs from U_L to U_U; the swum one's tail-beat mean speed (the
            // estimate) overshoots both, so its δ is taken from the range it actually covered.
            let e_max = mean(b, |b| b.estimate_range[0]);
            let e_min = mean(b, |b| b.estimate_range[1]);
            let delta = 100.0 * (e_max - e_min) / speed;
            let cots: Vec<f64> = b.iter().map(|b| b.cot).collect();
            let spread = [
                cots.iter().copied().fold(f64::INFINITY, f64::min),
                cots.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ];
            json!({
                "target": s.target,
                "f": g.frequency,
                "A": g.amplitude,
                "alpha": s.alpha,
                "upper": g.upper / length,
                "lower": g.lower / length,
                "bouts": s.bouts.len(),
                "bouts_compared": b.len(),
                "assembled": {
                    "mean_speed": g.mean_speed / length,
                    "cot": g.cot,
                    "t_burst": g.t_burst,
                    "t_coast": g.t_coast,
                    "delta": g.delta_percent,
                },
                "simulated": {
                    "mean_speed": speed / length,
                    "cot": cot,
                    "cot_range": spread,
                    "t_burst": t_burst,
                    "t_coast": t_coast,
                    "delta": delta,
                    "estimate_max": e_max / length,
                    "estimate_min": e_min / length,
                },
                "relative_difference": {
                    "mean_speed": relative(speed, g.mean_speed),
                    "cot": relative(cot, g.cot),
                    "t_burst": relative(t_burst, g.t_burst),
                    "t_coast": relative(t_coast, g.t_coast),
                    "delta": relative(delta, g.delta_percent),
                },
                "entry": s.dir.display().to_string(),
            })
        })
        .collect();
    json!({
        "database": db.name(),
        "simulated_bouts": "every bout after the first (or the only one): speed and cost of transport from their total distance, time and energy, durations and the estimate's range averaged; delta from that range",
        "speeds": rows,
    })
}

/// comparison.json, comparison.csv and one velocity figure per speed (assembled and simulated).
fn write_files(db: &Database, swum: &[Swum], comparison: &Value, out: &Path) -> Result<()> {
    let mut staged = Staged::new(out)?;
    staged.write("comparison.json", format!("{comparison:#}\n").as_bytes())?;
    let mut csv = String::from(
        "target [L/s],f [Hz],A [L],alpha,quantity,assembled,simulated,relative difference\n",
    );
    for row in comparison["speeds"].as_array().into_iter().flatten() {
        for q in ["mean_speed", "cot", "t_burst", "t_coast", "delta"] {
            csv += &format!(
                "{},{},{},{},{q},{},{},{}\n",
                row["target"],
                row["f"],
                row["A"],
                row["alpha"],
                row["assembled"][q],
                row["simulated"][q],
                row["relative_difference"][q]
            );
        }
    }
    staged.write("comparison.csv", csv.as_bytes())?;
    let mut figures = Vec::new();
    for s in swum {
        let figure = velocity_figure(db, s)?;
        let svg = render::plot::svg(&figure)?;
        figures.push((format!("velocity-{}", entry_name(s.target)), figure, svg));
    }
    render::plot::stage_figures(&mut staged, &figures)?;
    staged.commit()?;
    Ok(())
}

/// The Fig. 7b analogue with the simulation: the swum speed (raw and low-passed) from the first
/// bout on, and the assembled gait's velocity over as many cycles from the same start.
fn velocity_figure(db: &Database, s: &Swum) -> Result<Figure> {
    let length = db.fish().length_m;
    let g = &s.assembled;
    let (from, to) = match (s.bouts.first(), s.bouts.last()) {
        (Some(a), Some(b)) => (a.start, b.end),
        _ => (0.0, 0.0),
    };
    let samples = read_columns(
        &s.dir.join("samples.csv"),
        ["time_s", "speed_m_s", "speed_filtered_m_s"],
    )?;
    let window = samples.iter().filter(|[t, ..]| *t >= from && *t <= to);
    let raw = window
        .clone()
        .map(|[t, u, _]| (t - from, u / length))
        .collect();
    let filtered = window.map(|[t, _, uf]| (t - from, uf / length)).collect();
    let burst = db.burst(g.frequency, g.amplitude)?;
    let assembled = gait::time_series(g, &burst, db.coast(), s.bouts.len(), 100)
        .iter()
        .map(|p| (p.time, p.velocity / length))
        .collect();
    Ok(Figure {
        title: format!(
            "{:.2} L/s: f = {:.2} Hz, A = {:.3} L, U_U = {:.3}, U_L = {:.3} L/s",
            s.target,
            g.frequency,
            g.amplitude,
            g.upper / length,
            g.lower / length
        ),
        x_label: "time from the first bout t [s]".into(),
        y_label: "swimming speed U [L/s]".into(),
        series: vec![
            Series {
                label: "simulated".into(),
                points: raw,
                style: Style::Line,
                color: PALETTE[3],
            },
            Series {
                label: "simulated, low-passed".into(),
                points: filtered,
                style: Style::Line,
                color: PALETTE[0],
            },
            Series {
                label: "assembled".into(),
                points: assembled,
                style: Style::Line,
                color: PALETTE[1],
            },
        ],
    })
}
