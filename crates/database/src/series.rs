//! Each finished entry's `series.csv`: the part of its run the assembly reads besides `summary.json`,
//! derived once from the run's `samples.csv` when the entry finishes.
//!
//! A burst keeps its zero-phase low-pass curves of speed, power and thrust every 1/(20 f) s; the coast
//! its samples after the release, thinned to a strictly decelerating table. Both are a few tens of kB
//! where `samples.csv` holds every step (MB in 3D), so a folder of finished entries can be kept in git
//! without its runs and resumed on a fresh clone (docs/DATABASE.md, "Resuming"). Numbers are written in
//! the shortest form that reads back to the same bits, so a database assembled from these files is
//! byte-identical to one assembled from the runs. A tow needs no series (its drag is in its summary).

use crate::error::{DatabaseError, IoContext as _, Result};
use crate::layout::{check_done, sha256_file, write_done};
use std::path::Path;

use cases::sweep::{Entry, Sweep};
use gait::database::{BurstSample, CoastSample};
use render::write_atomic;
use runs::swim_outputs::per_dimension;
use swimmer::filter::lowpass_periodic_end;

/// File name of an entry's series inside its folder.
pub const SERIES_FILE: &str = "series.csv";
/// Samples per tail-beat cycle of the stored burst series.
pub const SERIES_PER_CYCLE: f64 = 20.0;
/// Relative velocity drop between stored coast samples.
const COAST_STEP: f64 = 1e-3;

/// A CSV file of named columns (`samples.csv`, `series.csv`): its header and rows; lines starting
/// with `#` are comments.
pub(crate) struct Samples {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Samples {
    pub(crate) fn read(path: &Path) -> Result<Self> {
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

    fn column(&self, name: &str, path: &Path) -> Result<Vec<f64>> {
        let i =
            self.header.iter().position(|h| h == name).ok_or_else(|| {
                DatabaseError::Data(format!("{}: no column {name}", path.display()))
            })?;
        Ok(self.rows.iter().map(|r| r[i]).collect())
    }

    /// The columns `names` of the file read from `path`, row by row.
    pub(crate) fn columns<const N: usize>(
        &self,
        names: [&str; N],
        path: &Path,
    ) -> Result<Vec<[f64; N]>> {
        let mut index = [0; N];
        for (i, name) in index.iter_mut().zip(names) {
            *i = self.header.iter().position(|h| h == name).ok_or_else(|| {
                DatabaseError::Data(format!("{}: no column {name}", path.display()))
            })?;
        }
        Ok(self.rows.iter().map(|r| index.map(|i| r[i])).collect())
    }
}

/// The last time of a run's samples `t` from `path`, which must hold at least two (to interpolate).
fn two_samples(t: &[f64], path: &Path) -> Result<f64> {
    match t {
        [_, .., last] => Ok(*last),
        _ => Err(DatabaseError::Data(format!(
            "{}: {} samples; at least 2 are needed",
            path.display(),
            t.len()
        ))),
    }
}

/// Linear interpolation of (t, y) at `x` (t increasing, x inside; at least two points).
fn interpolate(t: &[f64], y: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&v| v < x).clamp(1, t.len() - 1);
    let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
    y[k - 1] + w * (y[k] - y[k - 1])
}

/// The power and thrust column names of a `dim`-dimensional run (W and N in 3D, W/m and N/m in 2D).
fn power_thrust(dim: usize) -> (String, String) {
    (
        per_dimension("power_W_m", dim),
        per_dimension("thrust_N_m", dim),
    )
}

/// The burst's zero-phase low-pass (cutoff f) curves of speed, power and thrust, resampled every
/// 1/(20 f) s from t = 0 up to the run's end, from the run's `samples.csv` in `dir`.
///
/// The curves are filtered here from the run's raw speed, power and thrust, not read from its
/// `*_filtered_*` columns: a burst entry stops while the fish still undulates, so its series ends
/// periodic with the tail-beat period 1/f, and the run's own filter, which reflects the end oddly
/// (right for a run ending at rest or in a coast), bends the last period towards a false level (the
/// power from ≈ 1.1 P_T to below zero). [`lowpass_periodic_end`] continues the end with its own last
/// period instead, so the stored series follows the low-pass of a longer run up to its last sample.
pub(crate) fn burst_series(
    dir: &Path,
    frequency: f64,
    alpha: f64,
    dim: usize,
) -> Result<Vec<BurstSample>> {
    let path = dir.join("samples.csv");
    let s = Samples::read(&path)?;
    let t = s.column("time_s", &path)?;
    let end = two_samples(&t, &path)?;
    let lowpass = |name: &str| -> Result<Vec<f64>> {
        lowpass_periodic_end(&t, &s.column(name, &path)?, frequency, 1.0 / frequency).map_err(|e| {
            DatabaseError::Data(format!("{}: cannot low-pass {name}: {e}", path.display()))
        })
    };
    let (power, thrust) = power_thrust(dim);
    let (u, p, th) = (lowpass("speed_m_s")?, lowpass(&power)?, lowpass(&thrust)?);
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

/// The coast after the release at `release` (s), from the run's `samples.csv` in `dir`: time and
/// distance since the release, kept where the velocity has dropped by at least 0.1 % since the last
/// kept sample (so the table decelerates strictly), up to the body's stop: a run that goes on after
/// the speed reaches zero is no longer a coast (docs/DATABASE.md, "The coast's end").
pub(crate) fn coast_table(dir: &Path, release: f64) -> Result<Vec<CoastSample>> {
    let path = dir.join("samples.csv");
    let s = Samples::read(&path)?;
    let t = s.column("time_s", &path)?;
    let u = s.column("speed_m_s", &path)?;
    let x = s.column("distance_m", &path)?;
    two_samples(&t, &path)?;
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

/// Whether entries of this kind keep a `series.csv` (bursts and the coast; tows do not).
pub fn has_series(entry: Entry) -> bool {
    !matches!(entry, Entry::Tow { .. })
}

/// Derives the series of the finished `entry` in `dir` from its `samples.csv` and writes it to
/// `series.csv` (atomically); returns the file's SHA-256, or `None` for a tow ([`has_series`]).
pub fn write_series(dir: &Path, entry: Entry, sweep: &Sweep) -> Result<Option<String>> {
    let text = match entry {
        Entry::Tow { .. } => return Ok(None),
        Entry::Burst { frequency, alpha } => {
            let dim = sweep.dimension;
            let (power, thrust) = power_thrust(dim);
            let mut text = format!(
                "# burst f = {frequency} Hz, alpha = {alpha}: zero-phase low-pass (cutoff f) of speed, \
                 power and thrust every 1/(20 f) s (docs/DATABASE.md)\ntime_s,speed_m_s,{power},{thrust}\n"
            );
            for s in burst_series(dir, frequency, alpha, dim)? {
                let th = s.thrust.unwrap_or(f64::NAN);
                text += &format!("{:e},{:e},{:e},{th:e}\n", s.time, s.velocity, s.power);
            }
            text
        }
        Entry::Coast => {
            let mut text = String::from(
                "# coast after its release: samples at least 0.1 % slower than the previous one, up to \
                 the body's stop (docs/DATABASE.md)\ntime_s,speed_m_s,distance_m\n",
            );
            for c in coast_table(dir, sweep.coast.hold)? {
                text += &format!("{:e},{:e},{:e}\n", c.time, c.velocity, c.distance);
            }
            text
        }
    };
    let path = dir.join(SERIES_FILE);
    write_atomic(&path, text.as_bytes())?;
    Ok(Some(sha256_file(&path)?))
}

/// Gives the finished `entry` in `dir` the `series.csv` its record lacks (records written before
/// entries kept one): derived from its `samples.csv`, then recorded in `done.json`. `Ok(false)` when
/// it cannot be (its `samples.csv` is gone too): the entry must be run again. Failures to read or
/// write are errors, never a reason to throw the entry away.
pub fn complete(dir: &Path, entry: Entry, sweep: &Sweep) -> Result<bool> {
    let mut done =
        check_done(dir).map_err(|why| DatabaseError::Data(format!("{}: {why}", dir.display())))?;
    if !has_series(entry) || done.series_sha256.is_some() {
        return Ok(true);
    }
    if !dir.join("samples.csv").exists() {
        return Ok(false);
    }
    done.series_sha256 = write_series(dir, entry, sweep)?;
    write_done(dir, &done)?;
    Ok(true)
}

/// Reads the `series.csv` of `dir`, naming what to do when it is missing.
fn read_series(dir: &Path) -> Result<(Samples, std::path::PathBuf)> {
    let path = dir.join(SERIES_FILE);
    if !path.exists() {
        return Err(DatabaseError::Refused(format!(
            "{}: missing; `database build` on this folder derives it from the entry's samples.csv",
            path.display()
        )));
    }
    Ok((Samples::read(&path)?, path))
}

/// The stored series of the burst entry in `dir` at (`frequency` Hz, `alpha`), `dim`-dimensional.
pub fn read_burst(dir: &Path, frequency: f64, alpha: f64, dim: usize) -> Result<Vec<BurstSample>> {
    let (s, path) = read_series(dir)?;
    let (power, thrust) = power_thrust(dim);
    let t = s.column("time_s", &path)?;
    let u = s.column("speed_m_s", &path)?;
    let p = s.column(&power, &path)?;
    let th = s.column(&thrust, &path)?;
    Ok((0..t.len())
        .map(|k| BurstSample {
            frequency,
            alpha,
            time: t[k],
            velocity: u[k],
            power: p[k],
            thrust: Some(th[k]),
        })
        .collect())
}

/// The stored coast table of the coast entry in `dir`.
pub fn read_coast(dir: &Path) -> Result<Vec<CoastSample>> {
    let (s, path) = read_series(dir)?;
    let t = s.column("time_s", &path)?;
    let u = s.column("speed_m_s", &path)?;
    let x = s.column("distance_m", &path)?;
    Ok((0..t.len())
        .map(|k| CoastSample {
            time: t[k],
            velocity: u[k],
            distance: x[k],
        })
        .collect())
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
    fn a_written_series_reads_back_to_the_same_bits() {
        let sweep = Sweep::parse(include_str!("../../../examples/sweep-ci.toml")).unwrap();
        let dir = std::env::temp_dir().join(format!("burstcoast-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut csv = String::from("time_s,speed_m_s,power_W_m,thrust_N_m,distance_m\n");
        for k in 0..=900 {
            let t = 1e-3 * f64::from(k) + 1e-4 / 3.0;
            let wave = (2.0 * PI * 8.0 * t).sin();
            csv += &format!(
                "{t:e},{:e},{:e},{:e},{:e}\n",
                0.1 / (1.0 + t) + 1e-3 * wave,
                1e-3 * (1.0 + wave) / 7.0,
                (2e-2 * wave).exp(),
                0.1 * (1.0 + t).ln()
            );
        }
        std::fs::write(dir.join("samples.csv"), csv).unwrap();
        let burst = Entry::Burst {
            frequency: 8.0,
            alpha: 0.08,
        };
        write_series(&dir, burst, &sweep).unwrap().unwrap();
        let stored = read_burst(&dir, 8.0, 0.08, 2).unwrap();
        let direct = burst_series(&dir, 8.0, 0.08, 2).unwrap();
        write_series(&dir, Entry::Coast, &sweep).unwrap().unwrap();
        let coast = (
            read_coast(&dir).unwrap(),
            coast_table(&dir, sweep.coast.hold).unwrap(),
        );
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(stored == direct && stored.len() > 100);
        assert!(coast.0 == coast.1 && coast.0.len() > 10);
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
