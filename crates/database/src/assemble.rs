//! Turns the finished entries of a database folder into the database the optimiser reads
//! (docs/DATABASE.md, schema 2): `bursts.csv` from each burst's last whole cycle, `burst_series.csv`
//! from its cycle-averaged curves, `coast.csv` from the released coast, `glide_drag.csv` from the tows,
//! and `manifest.json` (written last, so a folder with a manifest always holds whole tables).

use crate::error::{DatabaseError, IoContext as _, Result};
use std::path::Path;

use gait::Database;
use gait::database::{
    BurstEntry, BurstFit, BurstSample, CoastSample, FishModel, GlideDrag, Manifest, SCHEMA_VERSION,
    TableFiles,
};
use gait::fit::{TimeScale, fit_exponential_rate};
use swimmer::filter::lowpass_periodic_end;

use crate::layout::entry_dir;
use cases::sweep::{Entry, Sweep};
use render::write_atomic;
use runs::swim_outputs::per_dimension;

/// Samples per tail-beat cycle of the stored burst series.
pub const SERIES_PER_CYCLE: f64 = 20.0;
/// Relative velocity drop between stored coast samples.
const COAST_STEP: f64 = 1e-3;

/// A run's `samples.csv`: its header and rows.
struct Samples {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Samples {
    fn read(path: &Path) -> Result<Self> {
        let text =
            std::fs::read_to_string(path).context(|| format!("{}: cannot read", path.display()))?;
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| DatabaseError::Data(format!("{}: empty", path.display())))?
            .split(',')
            .map(str::to_string)
            .collect();
        let rows = lines
            .enumerate()
            .map(|(k, l)| {
                let row = l
                    .split(',')
                    .map(|c| c.parse::<f64>())
                    .collect::<Result<Vec<f64>, _>>()
                    .map_err(|e| {
                        DatabaseError::Data(format!("{}: row {}: {e}", path.display(), k + 1))
                    })?;
                if row.len() != header.len() {
                    return Err(DatabaseError::Data(format!(
                        "{}: row {} has {} cells, the header {}",
                        path.display(),
                        k + 1,
                        row.len(),
                        header.len()
                    )));
                }
                Ok(row)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Result<Vec<f64>> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| DatabaseError::Data(format!("samples.csv has no column {name}")))?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }
}

fn summary(dir: &Path) -> Result<serde_json::Value> {
    let path = dir.join("summary.json");
    crate::layout::read_summary(&path)
}

fn number(v: &serde_json::Value, key: &str, dir: &Path) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| DatabaseError::Data(format!("{}/summary.json: no {key}", dir.display())))
}

/// Linear interpolation of (t, y) at `x` (t increasing, x inside).
fn interpolate(t: &[f64], y: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&v| v < x).clamp(1, t.len() - 1);
    let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
    y[k - 1] + w * (y[k] - y[k - 1])
}

/// The burst's zero-phase low-pass (cutoff f) curves of speed, power and thrust, resampled every
/// 1/(20 f) s from t = 0 up to the run's end.
///
/// The curves are filtered here from the run's raw `speed_m_s`, `power_W_m` and `thrust_N_m`, not read
/// from its `*_filtered_*` columns: a burst entry stops while the fish still undulates, so its series
/// ends periodic with the tail-beat period 1/f, and the run's own filter, which reflects the end oddly
/// (right for a run ending at rest or in a coast), bends the last period towards a false level (the
/// power from ≈ 1.1 P_T to below zero). [`lowpass_periodic_end`] continues the end with its own last
/// period instead, so the stored series follows the low-pass of a longer run up to its last sample.
fn burst_series(dir: &Path, frequency: f64, alpha: f64, dim: usize) -> Result<Vec<BurstSample>> {
    let s = Samples::read(&dir.join("samples.csv"))?;
    let t = s.column("time_s")?;
    let end = *t
        .last()
        .ok_or_else(|| DatabaseError::Data(format!("{}: no samples", dir.display())))?;
    let lowpass = |name: &str| -> Result<Vec<f64>> {
        lowpass_periodic_end(&t, &s.column(name)?, frequency, 1.0 / frequency).map_err(|e| {
            DatabaseError::Data(format!(
                "{}/samples.csv: cannot low-pass {name}: {e}",
                dir.display()
            ))
        })
    };
    let (u, p, th) = (
        lowpass("speed_m_s")?,
        lowpass(&per_dimension("power_W_m", dim))?,
        lowpass(&per_dimension("thrust_N_m", dim))?,
    );
    let dt = 1.0 / (SERIES_PER_CYCLE * frequency);
    let n = (end / dt + 1e-9).floor() as usize;
    Ok((0..=n)
        .map(|k| {
            let x = (k as f64 * dt).min(end);
            BurstSample {
                frequency,
                alpha,
                time: x,
                velocity: interpolate(&t, &u, x),
                power: interpolate(&t, &p, x),
                thrust: Some(interpolate(&t, &th, x)),
            }
        })
        .collect())
}

/// The coast after the release: time and distance since the release, kept where the velocity has
/// dropped by at least 0.1 % since the last kept sample (so the table decelerates strictly), up to
/// the body's stop: a run that goes on after the speed reaches zero is no longer a coast
/// (docs/DATABASE.md, "The coast's end").
fn coast_table(dir: &Path, release: f64) -> Result<Vec<CoastSample>> {
    let s = Samples::read(&dir.join("samples.csv"))?;
    let t = s.column("time_s")?;
    let u = s.column("speed_m_s")?;
    let x = s.column("distance_m")?;
    let k0 = t.partition_point(|&v| v < release);
    if k0 >= t.len() {
        return Err(DatabaseError::Refused(format!(
            "{}: the coast has no samples after its release",
            dir.display()
        )));
    }
    let x0 = interpolate(&t, &x, release);
    let mut out: Vec<CoastSample> = Vec::new();
    for k in k0..t.len() {
        let c = CoastSample {
            time: t[k] - release,
            velocity: u[k],
            distance: x[k] - x0,
        };
        if c.velocity <= 0.0 {
            break;
        }
        let keep = match out.last() {
            None => true,
            Some(l) => {
                c.velocity < l.velocity * (1.0 - COAST_STEP)
                    && c.time > l.time
                    && c.distance > l.distance
            }
        };
        if keep {
            out.push(c);
        }
    }
    if let Some(first) = out.first_mut() {
        first.time = first.time.max(0.0);
    }
    Ok(out)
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

/// Assembles the database of `sweep` in `dir` from its finished entries; returns a summary.
pub fn assemble(sweep: &Sweep, dir: &Path) -> Result<serde_json::Value> {
    let mut bursts = Vec::new();
    let mut series = Vec::new();
    let mut mass = f64::NAN;
    let dim = sweep.dimension;
    let key = |name: &str| per_dimension(name, dim);
    for e in sweep.entries() {
        if let Entry::Burst { frequency, alpha } = e {
            let d = entry_dir(dir, e);
            let s = summary(&d)?;
            mass = number(&s, &key("mass_kg_m"), &d)?;
            let terminal_velocity = number(&s, "last_cycle_mean_speed_m_s", &d)?;
            if !(terminal_velocity.is_finite() && terminal_velocity > 0.0) {
                return Err(DatabaseError::Refused(format!(
                    "entry {}: its terminal velocity is {terminal_velocity:e} m/s, so it makes no database \
                     (the optimiser needs every burst to swim forward); raise window.cells_per_length or leave alpha = \
                     {alpha} out with a sweep without it (`database merge --sweep` reuses the other entries)",
                    e.name()
                )));
            }
            bursts.push(BurstEntry {
                frequency,
                alpha,
                amplitude: number(&s, "tail_amplitude_L", &d)?,
                terminal_velocity,
                terminal_power: number(&s, &key("last_cycle_mean_power_W_m"), &d)?,
                terminal_thrust: Some(number(&s, &key("last_cycle_mean_thrust_N_m"), &d)?),
            });
            series.extend(burst_series(&d, frequency, alpha, dim)?);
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
    let coast = coast_table(&entry_dir(dir, Entry::Coast), sweep.coast.hold)?;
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
            if dim == 3 {
                " in surge, sway and yaw; elliptic sections of the stefan height"
            } else {
                ""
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
        fish: FishModel {
            length_m: sweep.fish.length,
            mass,
            density_kg_per_m3: sweep.fluid.density,
            kinematic_viscosity_m2_per_s: sweep.fluid.viscosity,
            dimension: dim as u8,
            produced_by: format!(
                "burstcoast {} direct simulation, {dim}D, {} cells/L",
                env!("CARGO_PKG_VERSION"),
                w.cells_per_length
            ),
        },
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;
    use swimmer::filter::lowpass_uniform;

    /// Low-pass gain |H|² of the forward-backward order-4 Butterworth at `f` for cutoff `fc`.
    fn gain(f: f64, fc: f64) -> f64 {
        1.0 / (1.0 + (f / fc).powi(8))
    }

    #[test]
    fn the_coast_table_ends_where_the_body_stops() {
        // Towed at 0.1 m/s until 0.2 s, then U = 0.1 (1 − (t − 0.2)/3), through zero at 3.2 s and on.
        let dir = std::env::temp_dir().join(format!("burstcoast-coast-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut csv = String::from("time_s,speed_m_s,distance_m\n");
        for k in 0..=340 {
            let t = 0.01 * f64::from(k);
            let c = (t - 0.2).max(0.0);
            let (u, x) = (0.1 * (1.0 - c / 3.0), 0.1 * t - 0.1 * c * c / 6.0);
            csv += &format!("{t:.9e},{u:.9e},{x:.9e}\n");
        }
        std::fs::write(dir.join("samples.csv"), csv).unwrap();
        let table = coast_table(&dir, 0.2);
        std::fs::remove_dir_all(&dir).unwrap();
        let table = table.unwrap();
        let last = table.last().unwrap();
        assert!(table.iter().all(|c| c.velocity > 0.0));
        // The last positive sample is 2.99 s after the release (the one at 3.0 s is zero).
        assert!((last.time - 2.99).abs() < 1e-9, "{last:?}");
        assert!((table[0].velocity - 0.1).abs() < 1e-12 && table[0].time == 0.0);
    }

    #[test]
    fn a_samples_row_with_missing_cells_is_an_error_naming_it() {
        let dir = std::env::temp_dir().join(format!("burstcoast-short-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("samples.csv"),
            "time_s,speed_m_s,power_W_m,thrust_N_m\n0,0,0,0\n0.1,0.2\n",
        )
        .unwrap();
        let result = burst_series(&dir, 10.0, 0.1, 2);
        std::fs::remove_dir_all(&dir).unwrap();
        let message = result.unwrap_err().to_string();
        assert!(
            message.contains("row 2 has 2 cells, the header 4"),
            "{message}"
        );
    }

    #[test]
    fn stored_burst_series_follow_the_known_low_pass_up_to_the_run_end() {
        // A burst of 10 tail beats at f = 10 Hz: speed, power and thrust rise to their terminal values
        // (time constant half a period) and oscillate at 2f, the run ending at a crest of the power.
        let (f, u_t, p_t, th_t) = (10.0, 0.04, 2e-3, 5e-2);
        let end = 10.0 / f;
        let rise = |t: f64| 1.0 - (-2.0 * f * t).exp();
        let wave = |t: f64, phase: f64| (4.0 * PI * f * (t - end) + phase).cos();
        let speed = |t: f64| u_t * (rise(t) + 0.05 * wave(t, 0.4));
        let power = |t: f64| p_t * rise(t) * (1.0 + 0.9 * wave(t, 0.0));
        let thrust = |t: f64| th_t * (rise(t) + 0.6 * wave(t, 2.0));
        let times: Vec<f64> = (0..=4000).map(|k| end * f64::from(k) / 4000.0).collect();
        let raw_power: Vec<f64> = times.iter().map(|&t| power(t)).collect();
        let old_filtered = lowpass_uniform(&times, &raw_power, f).unwrap();
        let mut csv = String::from(
            "# synthetic burst\ntime_s,speed_m_s,power_W_m,thrust_N_m,power_filtered_W_m\n",
        );
        for (k, &t) in times.iter().enumerate() {
            csv += &format!(
                "{t:.9e},{:.9e},{:.9e},{:.9e},{:.9e}\n",
                speed(t),
                power(t),
                thrust(t),
                old_filtered[k]
            );
        }
        let dir = std::env::temp_dir().join(format!("burstcoast-series-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("samples.csv"), csv).unwrap();
        let series = burst_series(&dir, f, 0.1, 2);
        std::fs::remove_dir_all(&dir).unwrap();
        let series = series.unwrap();
        assert_eq!(series.len(), 201);
        assert!((series[200].time - end).abs() < 1e-12);
        // Past three periods the rise is within e^-6 of its plateau at most where it is compared
        // (t ≥ 7 periods: e^-14), so the low-pass is the terminal value plus each 2f wave times 1/257.
        let g = gain(2.0 * f, f);
        let mut worst = [0.0f64; 3];
        for s in series.iter().filter(|s| s.time >= end - 3.0 / f) {
            let t = s.time;
            let known = [
                u_t * (1.0 + 0.05 * g * wave(t, 0.4)),
                p_t * (1.0 + 0.9 * g * wave(t, 0.0)),
                th_t * (1.0 + 0.6 * g * wave(t, 2.0)),
            ];
            let got = [s.velocity, s.power, s.thrust.unwrap()];
            for i in 0..3 {
                worst[i] = worst[i].max((got[i] / known[i] - 1.0).abs());
            }
        }
        assert!(
            worst.iter().all(|&w| w < 1e-3),
            "relative errors of speed, power, thrust over the last 3 periods: {worst:?}"
        );
        // The run's own filtered power (odd reflection at the end) misses by over 40 % at the end.
        let last = old_filtered[old_filtered.len() - 1] / (p_t * (1.0 + 0.9 * g));
        assert!(
            (last - 1.0).abs() > 0.4,
            "odd reflection ends at {last} P_T"
        );
    }
}
