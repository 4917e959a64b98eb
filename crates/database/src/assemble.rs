//! Turns the finished entries of a database folder into the database the optimiser reads
//! (docs/DATABASE.md, schema 2): `bursts.csv` from each burst's last whole cycle, `burst_series.csv`
//! from its cycle-averaged curves, `coast.csv` from the released coast, `glide_drag.csv` from the tows,
//! and `manifest.json` (written last, so a folder with a manifest always holds whole tables).

use crate::error::{DatabaseError, Result};
use std::path::Path;

use gait::Database;
use gait::database::{
    BurstEntry, BurstFit, BurstSample, FishModel, GlideDrag, Manifest, SCHEMA_VERSION, TableFiles,
};
use gait::fit::{TimeScale, fit_exponential_rate};

use crate::layout::{State, entry_dir, folder_mesh, state};
use crate::series::{read_burst, read_coast};
use cases::sweep::{Entry, Sweep};
use render::write_atomic;
use runs::swim_outputs::per_dimension;

fn summary(dir: &Path) -> Result<serde_json::Value> {
    let path = dir.join("summary.json");
    crate::layout::read_summary(&path)
}

fn number(v: &serde_json::Value, key: &str, dir: &Path) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| DatabaseError::Data(format!("{}/summary.json: no {key}", dir.display())))
}

/// Least-squares rate coefficient a of U/U_T = 1 − exp(−a t f sqrt(A/L)) over every series sample.
fn rate_coefficient(bursts: &[BurstEntry], series: &[BurstSample], length: f64) -> Result<f64> {
    let points: Vec<(f64, f64)> = series
        .iter()
        .filter_map(|s| {
            let b = bursts
                .iter()
                .find(|b| b.frequency == s.frequency && b.alpha == s.alpha)?;
            Some((
                TimeScale::PaperStar.of(s.time, b, length),
                s.velocity / b.terminal_velocity,
            ))
        })
        .collect();
    let fit = fit_exponential_rate(&points)
        .map_err(|e| DatabaseError::Data(format!("burst_fit.rate_coefficient: {e}")))?;
    Ok(fit.rate)
}

/// The burst entry (f, α) of a sweep of dimension `dim` from its finished folder `d`, with the
/// fish's mass (kg, 2D: kg/m) and its stored series. Refused when its terminal velocity is not
/// positive: the optimiser and the normalised fits need every burst to swim forward.
fn burst(
    d: &Path,
    entry: Entry,
    frequency: f64,
    alpha: f64,
    dim: usize,
) -> Result<(BurstEntry, f64, Vec<BurstSample>)> {
    let key = |name: &str| per_dimension(name, dim);
    let s = summary(d)?;
    let mass = number(&s, &key("mass_kg_m"), d)?;
    let terminal_velocity = number(&s, "last_cycle_mean_speed_m_s", d)?;
    if !(terminal_velocity.is_finite() && terminal_velocity > 0.0) {
        return Err(DatabaseError::Refused(format!(
            "entry {}: its terminal velocity is {terminal_velocity:e} m/s, so it makes no database \
             (the optimiser needs every burst to swim forward); raise window.cells_per_length or leave alpha = \
             {alpha} out with a sweep without it (`database merge --sweep` reuses the other entries)",
            entry.name()
        )));
    }
    let entry = BurstEntry {
        frequency,
        alpha,
        amplitude: number(&s, "tail_amplitude_L", d)?,
        terminal_velocity,
        terminal_power: number(&s, &key("last_cycle_mean_power_W_m"), d)?,
        terminal_thrust: Some(number(&s, &key("last_cycle_mean_thrust_N_m"), d)?),
    };
    Ok((entry, mass, read_burst(d, frequency, alpha, dim)?))
}

/// The fish of `sweep`'s database, of mass `mass` (kg, 2D: kg/m).
fn fish_model(sweep: &Sweep, mass: f64) -> FishModel {
    let dim = sweep.dimension;
    FishModel {
        length_m: sweep.fish.length,
        mass,
        density_kg_per_m3: sweep.fluid.density,
        kinematic_viscosity_m2_per_s: sweep.fluid.viscosity,
        dimension: dim as u8,
        produced_by: format!(
            "burstcoast {} direct simulation, {dim}D, {} cells/L",
            env!("CARGO_PKG_VERSION"),
            sweep.window.cells_per_length
        ),
    }
}

/// The bursts a build has finished, with their series and the fish that swam them.
pub struct FinishedBursts {
    /// The sweep's fish, its mass from the bursts' summaries.
    pub fish: FishModel,
    /// The finished bursts, ordered by frequency, then α (as in an assembled database).
    pub bursts: Vec<BurstEntry>,
    /// Their stored series, burst after burst.
    pub series: Vec<BurstSample>,
}

/// The bursts of `sweep` finished so far in the build folder `dir`: what the Fig. 5 fits read of a
/// build that is not assembled yet. `None` when no burst has finished.
pub fn finished_bursts(sweep: &Sweep, dir: &Path) -> Result<Option<FinishedBursts>> {
    let mut found = Vec::new();
    for e in sweep.entries() {
        if let Entry::Burst { frequency, alpha } = e {
            let d = entry_dir(dir, e);
            if matches!(state(&d, Some(&sweep.case(e).hash())), State::Done(_)) {
                found.push(burst(&d, e, frequency, alpha, sweep.dimension)?);
            }
        }
    }
    found.sort_by(|a, b| {
        (a.0.frequency.total_cmp(&b.0.frequency)).then(a.0.alpha.total_cmp(&b.0.alpha))
    });
    let Some(mass) = found.first().map(|b| b.1) else {
        return Ok(None);
    };
    let mut finished = FinishedBursts {
        fish: fish_model(sweep, mass),
        bursts: Vec::with_capacity(found.len()),
        series: Vec::new(),
    };
    for (b, _, s) in found {
        finished.bursts.push(b);
        finished.series.extend(s);
    }
    Ok(Some(finished))
}

/// Assembles the database of `sweep` in `dir` from its finished entries; returns a summary.
pub fn assemble(sweep: &Sweep, dir: &Path) -> Result<serde_json::Value> {
    let mut bursts = Vec::new();
    let mut series = Vec::new();
    let mut mass = f64::NAN;
    let dim = sweep.dimension;
    let key = |name: &str| per_dimension(name, dim);
    for e in sweep.entries() {
        if let Entry::Burst { frequency, alpha } = e {
            let (b, m, s) = burst(&entry_dir(dir, e), e, frequency, alpha, dim)?;
            bursts.push(b);
            mass = m;
            series.extend(s);
        }
    }
    let mut glide = Vec::new();
    for e in sweep.entries() {
        if let Entry::Tow { speed, .. } = e {
            let d = entry_dir(dir, e);
            glide.push(GlideDrag {
                velocity: speed,
                drag: number(&summary(&d)?, &key("late_drag_N_m"), &d)?,
            });
        }
    }
    let coast = read_coast(&entry_dir(dir, Entry::Coast))?;
    let a = rate_coefficient(&bursts, &series, sweep.fish.length)?;
    let w = &sweep.window;
    let manifest = Manifest {
        schema_version: SCHEMA_VERSION,
        name: sweep.database.name.clone(),
        description: sweep.database.description.clone(),
        provenance: format!(
            "Direct simulations with burstcoast {} ({}D, BDIM, free swimming with momentum-conserving \
             coupling{}), {} cells per body length, window {} L ahead, {} L behind, {} L half-height{}, CFL {}. \
             Bursts from rest until the cycle-averaged speed changes by less than {} per cycle (or {} \
             cycles): U_T, P_T and thrust are the means over the last whole tail-beat cycle, A the measured \
             peak-to-peak tail excursion of the kinematics; burst_series holds the zero-phase low-pass \
             (cutoff f, the end continued by its own last tail-beat period) of the raw speed, power and \
             thrust every 1/(20 f) s. Coast: the straight body towed at {} x the largest U_T for \
             {} s, then released; coast.csv keeps samples at least 0.1 % slower than the previous one, up to the body's stop. \
             Glide drag: the mean filtered drag over the last fifth of each tow of {} L. \
             rate_coefficient: least-squares fit of U/U_T = 1 - exp(-a t f sqrt(A/L)) over every \
             burst_series sample. {}",
            env!("CARGO_PKG_VERSION"),
            dim,
            match (dim, &sweep.fish.mesh) {
                (3, Some(mesh)) => format!(
                    " in surge, sway and yaw; the body of the closed surface {} (SHA-256 {})",
                    folder_mesh(sweep).unwrap_or_default().display(),
                    cases::mesh_file::file_sha256(mesh)
                ),
                (3, None) =>
                    " in surge, sway and yaw; elliptic sections of the stefan height".into(),
                _ => String::new(),
            },
            w.cells_per_length,
            w.ahead,
            w.behind,
            w.half_height,
            w.half_depth
                .map_or(String::new(), |d| format!(", {d} L half-depth")),
            sweep.numerics.cfl,
            sweep.burst.terminal_tolerance,
            sweep.burst.max_cycles,
            sweep.coast.speed_factor,
            sweep.coast.hold,
            sweep.tows.travel,
            if dim == 3 {
                "SI (N, W, J, kg)."
            } else {
                "Per unit depth (2D)."
            },
        ),
        fish: fish_model(sweep, mass),
        burst_fit: BurstFit {
            rate_coefficient: a,
        },
        tables: TableFiles {
            bursts: "bursts.csv".into(),
            coast: "coast.csv".into(),
            glide_drag: "glide_drag.csv".into(),
            burst_series: Some("burst_series.csv".into()),
        },
    };
    let db = Database::new(manifest, bursts, coast, glide)
        .and_then(|db| db.with_series(series))
        .map_err(|e| {
            DatabaseError::Data(format!(
                "{}: the simulations do not make a valid database: {e}",
                dir.display()
            ))
        })?;
    let files = db
        .to_files()
        .map_err(|e| DatabaseError::Data(format!("{e}")))?;
    let (manifest, tables): (Vec<_>, Vec<_>) = files
        .into_iter()
        .partition(|(name, _)| name == gait::database::MANIFEST);
    for (name, text) in tables.iter().chain(&manifest) {
        write_atomic(&dir.join(name), text.as_bytes())?;
    }
    let fastest = db
        .bursts
        .iter()
        .map(|b| b.terminal_velocity)
        .fold(0.0, f64::max);
    Ok(serde_json::json!({
        "database": db.name(),
        "folder": dir.display().to_string(),
        "bursts": db.bursts.len(),
        "rate_coefficient": a,
        "largest_terminal_speed_L_s": fastest / sweep.fish.length,
        "coast_samples": db.coast_samples.len(),
        "coast_speed_range_L_s": [
            db.coast_samples.last().map(|c| c.velocity / sweep.fish.length),
            db.coast_samples.first().map(|c| c.velocity / sweep.fish.length),
        ],
        "glide_points": db.glide_drag.len(),
    }))
}
