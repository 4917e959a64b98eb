//! The database the indirect method works on: a fish model, bursts on an (f, α) grid, one coast and a
//! steady-glide drag curve. On disk it is a JSON manifest plus CSV tables whose headers carry SI units
//! (format: docs/DATABASE.md), so that a person can write one by hand.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::burst::ExponentialBurst;
use crate::burst_map::{BurstMap, FrequencySlice};
use crate::coast::TabulatedCoast;
use crate::error::GaitError;

/// The manifest schema version this build reads and writes.
pub const SCHEMA_VERSION: u32 = 2;
/// File name of the manifest inside a database folder.
pub const MANIFEST: &str = "manifest.json";

/// The swimmer the database describes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FishModel {
    /// Body length L, m.
    pub length_m: f64,
    /// Body mass m: kg in 3D, kg per metre of depth in 2D (the cost of transport divides by m g).
    pub mass: f64,
    /// Fluid density ρ, kg/m³.
    pub density_kg_per_m3: f64,
    /// Kinematic viscosity ν, m²/s.
    pub kinematic_viscosity_m2_per_s: f64,
    /// Spatial dimension of the model that produced the data: 2 or 3.
    pub dimension: u8,
    /// How the data were produced (solver and version, experiment, or surrogate fits).
    pub produced_by: String,
}

/// The burst time-series model: U(t) = U_T (1 − exp(−a t f sqrt(A/L))) and P(t) = P_T (paper Eqs. 7–8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BurstFit {
    /// The rate coefficient a of the exponential velocity fit (6.49 in the paper), dimensionless.
    pub rate_coefficient: f64,
}

/// Names of the CSV tables, relative to the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableFiles {
    /// Burst entries.
    pub bursts: String,
    /// Coast time series.
    pub coast: String,
    /// Steady-glide drag curve.
    pub glide_drag: String,
    /// Cycle-averaged time series of every burst (optional; the fits of Fig. 5 need it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub burst_series: Option<String>,
}

/// The manifest, as stored in `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Must equal [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Short name, printed with every result.
    pub name: String,
    /// One paragraph on what the database is.
    pub description: String,
    /// How each quantity was obtained (measurement, fit, derivation).
    pub provenance: String,
    /// The swimmer.
    pub fish: FishModel,
    /// The burst time-series model.
    pub burst_fit: BurstFit,
    /// The tables.
    pub tables: TableFiles,
}

/// One burst simulation or measurement: full burst from rest at fixed kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BurstEntry {
    /// Tail-beat frequency f, Hz.
    pub frequency: f64,
    /// Amplitude factor α of the midline (Eq. 1), dimensionless.
    pub alpha: f64,
    /// Measured peak-to-peak tail amplitude A, body lengths.
    pub amplitude: f64,
    /// Terminal velocity U_T, m/s.
    pub terminal_velocity: f64,
    /// Terminal power P_T, W (W/m in 2D).
    pub terminal_power: f64,
    /// Terminal thrust, N (N/m in 2D), where measured.
    pub terminal_thrust: Option<f64>,
}

/// One sample of a burst's cycle-averaged time series (schema 2, table `burst_series`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BurstSample {
    /// Tail-beat frequency f of the burst, Hz.
    pub frequency: f64,
    /// Amplitude factor α of the burst.
    pub alpha: f64,
    /// Time since the burst started from rest, s.
    pub time: f64,
    /// Cycle-averaged forward velocity, m/s.
    pub velocity: f64,
    /// Cycle-averaged power P = P_hydro + P_body, W (W/m in 2D).
    pub power: f64,
    /// Cycle-averaged thrust, N (N/m in 2D), where measured.
    pub thrust: Option<f64>,
}

/// One sample of the coast: time s, velocity m/s, distance m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoastSample {
    /// Time since the coast started, s.
    pub time: f64,
    /// Velocity, m/s.
    pub velocity: f64,
    /// Distance since the coast started, m.
    pub distance: f64,
}

/// One point of the steady-glide drag curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlideDrag {
    /// Steady glide velocity, m/s.
    pub velocity: f64,
    /// Drag of the straight body at that velocity, N (N/m in 2D).
    pub drag: f64,
}

/// A validated database with its interpolants built.
#[derive(Debug, Clone)]
pub struct Database {
    /// The manifest.
    pub manifest: Manifest,
    /// The burst entries, sorted by frequency then α.
    pub bursts: Vec<BurstEntry>,
    /// The coast samples in time order.
    pub coast_samples: Vec<CoastSample>,
    /// The steady-glide drag curve, by increasing velocity.
    pub glide_drag: Vec<GlideDrag>,
    /// The bursts' cycle-averaged time series (empty when the database has none), by burst then time.
    pub series: Vec<BurstSample>,
    frequencies: Vec<f64>,
    alphas: Vec<f64>,
    map: BurstMap,
    coast: TabulatedCoast,
}

/// A CSV column: its name and its unit, written as `name [unit]` in the header.
struct Column {
    name: &'static str,
    unit: &'static str,
    required: bool,
}

/// Units of power, force and mass: SI in 3D, per metre of depth in 2D.
struct Units {
    power: &'static str,
    force: &'static str,
}

impl Units {
    fn of(dimension: u8) -> Self {
        if dimension == 2 {
            Self {
                power: "W/m",
                force: "N/m",
            }
        } else {
            Self {
                power: "W",
                force: "N",
            }
        }
    }
}

const fn column(name: &'static str, unit: &'static str, required: bool) -> Column {
    Column {
        name,
        unit,
        required,
    }
}

fn burst_columns(u: &Units) -> [Column; 6] {
    [
        column("frequency", "Hz", true),
        column("alpha", "1", true),
        column("amplitude", "L", true),
        column("terminal_velocity", "m/s", true),
        column("terminal_power", u.power, true),
        column("terminal_thrust", u.force, false),
    ]
}

const COAST_COLUMNS: [Column; 3] = [
    column("time", "s", true),
    column("velocity", "m/s", true),
    column("distance", "m", true),
];

fn drag_columns(u: &Units) -> [Column; 2] {
    [
        column("velocity", "m/s", true),
        column("drag", u.force, true),
    ]
}

fn series_columns(u: &Units) -> [Column; 6] {
    [
        column("frequency", "Hz", true),
        column("alpha", "1", true),
        column("time", "s", true),
        column("velocity", "m/s", true),
        column("power", u.power, true),
        column("thrust", u.force, false),
    ]
}

impl Database {
    /// Validates the parts and builds the interpolants. Checks: a complete (f, α) grid with one entry per
    /// point, positive finite values, amplitudes increasing with α, a strictly decelerating coast that starts
    /// above every terminal velocity, and a glide-drag curve by increasing velocity.
    pub fn new(
        manifest: Manifest,
        mut bursts: Vec<BurstEntry>,
        coast_samples: Vec<CoastSample>,
        glide_drag: Vec<GlideDrag>,
    ) -> Result<Self, GaitError> {
        check_manifest(&manifest)?;
        for b in &bursts {
            let values = [
                b.frequency,
                b.alpha,
                b.amplitude,
                b.terminal_velocity,
                b.terminal_power,
            ];
            if values.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(GaitError::Invalid(format!(
                    "burst at f = {} Hz, alpha = {}: frequency, alpha, amplitude, terminal velocity and \
                     terminal power must be positive numbers",
                    b.frequency, b.alpha
                )));
            }
        }
        bursts.sort_by(|a, b| {
            a.frequency
                .total_cmp(&b.frequency)
                .then(a.alpha.total_cmp(&b.alpha))
        });
        let frequencies = distinct(bursts.iter().map(|b| b.frequency));
        let alphas = distinct(bursts.iter().map(|b| b.alpha));
        if frequencies.len() < 2 || alphas.len() < 2 {
            return Err(GaitError::Invalid(format!(
                "bursts must span at least 2 frequencies and 2 alphas (got {} and {})",
                frequencies.len(),
                alphas.len()
            )));
        }
        let mut grid: BTreeMap<(usize, usize), BurstEntry> = BTreeMap::new();
        for b in &bursts {
            let key = (
                index_of(&frequencies, b.frequency),
                index_of(&alphas, b.alpha),
            );
            if grid.insert(key, *b).is_some() {
                return Err(GaitError::Invalid(format!(
                    "two bursts at f = {} Hz, alpha = {}",
                    b.frequency, b.alpha
                )));
            }
        }
        for (i, f) in frequencies.iter().enumerate() {
            for (j, a) in alphas.iter().enumerate() {
                if !grid.contains_key(&(i, j)) {
                    return Err(GaitError::Invalid(format!(
                        "the (frequency, alpha) grid is incomplete: no burst at f = {f} Hz, alpha = {a}"
                    )));
                }
            }
        }
        let column = |j: usize, get: fn(&BurstEntry) -> f64| -> Vec<f64> {
            (0..frequencies.len())
                .map(|i| get(&grid[&(i, j)]))
                .collect()
        };
        let per_alpha = |get: fn(&BurstEntry) -> f64| -> Vec<Vec<f64>> {
            (0..alphas.len()).map(|j| column(j, get)).collect()
        };
        let map = BurstMap::new(
            &frequencies,
            &per_alpha(|b| b.amplitude),
            &per_alpha(|b| b.terminal_velocity),
            &per_alpha(|b| b.terminal_power),
        )?;
        let time: Vec<f64> = coast_samples.iter().map(|c| c.time).collect();
        let velocity: Vec<f64> = coast_samples.iter().map(|c| c.velocity).collect();
        let distance: Vec<f64> = coast_samples.iter().map(|c| c.distance).collect();
        let coast = TabulatedCoast::new(&time, &velocity, &distance)?;
        let fastest = bursts
            .iter()
            .map(|b| b.terminal_velocity)
            .fold(0.0, f64::max);
        if velocity[0] <= fastest {
            return Err(GaitError::Invalid(format!(
                "the coast starts at {} m/s, not above the largest burst terminal velocity {fastest} m/s",
                velocity[0]
            )));
        }
        if glide_drag.len() < 2
            || glide_drag
                .windows(2)
                .any(|w| w[1].velocity <= w[0].velocity)
            || glide_drag
                .iter()
                .any(|g| !(g.velocity > 0.0 && g.drag >= 0.0 && g.drag.is_finite()))
        {
            return Err(GaitError::Invalid(
                "the glide-drag curve needs at least 2 rows of positive, strictly increasing velocity and \
                 non-negative drag"
                    .into(),
            ));
        }
        Ok(Self {
            manifest,
            bursts,
            coast_samples,
            glide_drag,
            series: Vec::new(),
            frequencies,
            alphas,
            map,
            coast,
        })
    }

    /// Adds the bursts' cycle-averaged time series (schema 2). Checks that every sample belongs to a burst of
    /// the grid, that each burst's times strictly increase from t ≥ 0, and that the values are finite; names
    /// the table `burst_series.csv` unless the manifest already names it.
    pub fn with_series(mut self, series: Vec<BurstSample>) -> Result<Self, GaitError> {
        let mut last: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for s in &series {
            let i = index_of(&self.frequencies, s.frequency);
            let j = index_of(&self.alphas, s.alpha);
            if self.frequencies.get(i) != Some(&s.frequency) || self.alphas.get(j) != Some(&s.alpha)
            {
                return Err(GaitError::Invalid(format!(
                    "burst series sample at f = {} Hz, alpha = {}: no such burst in the grid",
                    s.frequency, s.alpha
                )));
            }
            let values = [s.time, s.velocity, s.power, s.thrust.unwrap_or(0.0)];
            if values.iter().any(|v| !v.is_finite()) || s.time < 0.0 {
                return Err(GaitError::Invalid(format!(
                    "burst series at f = {} Hz, alpha = {}, t = {} s: time must be >= 0 and every value finite",
                    s.frequency, s.alpha, s.time
                )));
            }
            if let Some(&t0) = last.get(&(i, j))
                && s.time <= t0
            {
                return Err(GaitError::Invalid(format!(
                    "burst series at f = {} Hz, alpha = {}: time {} s does not follow {t0} s",
                    s.frequency, s.alpha, s.time
                )));
            }
            last.insert((i, j), s.time);
        }
        self.series = series;
        if self.manifest.tables.burst_series.is_none() && !self.series.is_empty() {
            self.manifest.tables.burst_series = Some("burst_series.csv".into());
        }
        Ok(self)
    }

    /// The time series of the burst at grid point (`frequency` Hz, `alpha`), in time order (empty if none).
    pub fn burst_series(&self, frequency: f64, alpha: f64) -> Vec<BurstSample> {
        self.series
            .iter()
            .filter(|s| s.frequency == frequency && s.alpha == alpha)
            .copied()
            .collect()
    }

    /// Reads and validates the database in folder `dir` (a `manifest.json` and its tables).
    pub fn load(dir: &Path) -> Result<Self, GaitError> {
        let manifest_path = dir.join(MANIFEST);
        let text = read(&manifest_path)?;
        let manifest = parse_manifest(&manifest_path, &text)?;
        let rows = |file: &str, columns: &[Column]| read_table(&dir.join(file), columns);
        let units = Units::of(manifest.fish.dimension);
        let bursts = rows(&manifest.tables.bursts, &burst_columns(&units))?
            .into_iter()
            .map(|r| BurstEntry {
                frequency: r[0].unwrap_or(f64::NAN),
                alpha: r[1].unwrap_or(f64::NAN),
                amplitude: r[2].unwrap_or(f64::NAN),
                terminal_velocity: r[3].unwrap_or(f64::NAN),
                terminal_power: r[4].unwrap_or(f64::NAN),
                terminal_thrust: r[5],
            })
            .collect();
        let coast = rows(&manifest.tables.coast, &COAST_COLUMNS)?
            .into_iter()
            .map(|r| CoastSample {
                time: r[0].unwrap_or(f64::NAN),
                velocity: r[1].unwrap_or(f64::NAN),
                distance: r[2].unwrap_or(f64::NAN),
            })
            .collect();
        let drag = rows(&manifest.tables.glide_drag, &drag_columns(&units))?
            .into_iter()
            .map(|r| GlideDrag {
                velocity: r[0].unwrap_or(f64::NAN),
                drag: r[1].unwrap_or(f64::NAN),
            })
            .collect();
        let series = match &manifest.tables.burst_series {
            Some(file) => rows(file, &series_columns(&units))?
                .into_iter()
                .map(|r| BurstSample {
                    frequency: r[0].unwrap_or(f64::NAN),
                    alpha: r[1].unwrap_or(f64::NAN),
                    time: r[2].unwrap_or(f64::NAN),
                    velocity: r[3].unwrap_or(f64::NAN),
                    power: r[4].unwrap_or(f64::NAN),
                    thrust: r[5],
                })
                .collect(),
            None => Vec::new(),
        };
        Self::new(manifest, bursts, coast, drag)?.with_series(series)
    }

    /// The manifest and tables as (file name, contents) pairs, ready to be written into a folder.
    pub fn to_files(&self) -> Result<Vec<(String, String)>, GaitError> {
        let manifest =
            serde_json::to_string_pretty(&self.manifest).map_err(|e| GaitError::Manifest {
                path: PathBuf::from(MANIFEST),
                message: e.to_string(),
            })?;
        let header = |columns: &[Column]| {
            columns
                .iter()
                .map(|c| format!("{} [{}]", c.name, c.unit))
                .collect::<Vec<_>>()
                .join(",")
        };
        let units = Units::of(self.manifest.fish.dimension);
        let mut bursts = header(&burst_columns(&units)) + "\n";
        for b in &self.bursts {
            let thrust = b
                .terminal_thrust
                .map(|t| format!("{t:e}"))
                .unwrap_or_default();
            bursts += &format!(
                "{},{},{:e},{:e},{:e},{thrust}\n",
                b.frequency, b.alpha, b.amplitude, b.terminal_velocity, b.terminal_power
            );
        }
        let mut coast = header(&COAST_COLUMNS) + "\n";
        for c in &self.coast_samples {
            coast += &format!("{:e},{:e},{:e}\n", c.time, c.velocity, c.distance);
        }
        let mut drag = header(&drag_columns(&units)) + "\n";
        for g in &self.glide_drag {
            drag += &format!("{:e},{:e}\n", g.velocity, g.drag);
        }
        let tables = &self.manifest.tables;
        let mut files = vec![
            (MANIFEST.to_string(), manifest + "\n"),
            (tables.bursts.clone(), bursts),
            (tables.coast.clone(), coast),
            (tables.glide_drag.clone(), drag),
        ];
        if let Some(name) = &tables.burst_series {
            let mut text = header(&series_columns(&units)) + "\n";
            for s in &self.series {
                let thrust = s.thrust.map(|t| format!("{t:e}")).unwrap_or_default();
                text += &format!(
                    "{},{},{:e},{:e},{:e},{thrust}\n",
                    s.frequency, s.alpha, s.time, s.velocity, s.power
                );
            }
            files.push((name.clone(), text));
        }
        Ok(files)
    }

    /// The database's name.
    pub fn name(&self) -> &str {
        &self.manifest.name
    }

    /// The fish model.
    pub fn fish(&self) -> &FishModel {
        &self.manifest.fish
    }

    /// The grid frequencies, Hz, increasing.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// The grid amplitude factors α, increasing.
    pub fn alphas(&self) -> &[f64] {
        &self.alphas
    }

    /// The frequency range covered, Hz.
    pub fn frequency_range(&self) -> (f64, f64) {
        self.map.frequency_range()
    }

    /// The amplitude range (L) covered at every frequency.
    pub fn amplitude_range(&self) -> (f64, f64) {
        self.map.common_amplitude_range()
    }

    /// The coast as an interpolated curve.
    pub fn coast(&self) -> &TabulatedCoast {
        &self.coast
    }

    /// Burst interpolants along A at frequency `f` (Hz); an error outside the frequency range.
    pub fn slice(&self, f: f64) -> Result<FrequencySlice, GaitError> {
        self.map.at_frequency(f)
    }

    /// The interpolated full burst at frequency `f` (Hz) and amplitude `a` (L); an error outside the range.
    pub fn burst(&self, f: f64, a: f64) -> Result<ExponentialBurst, GaitError> {
        let slice = self.map.at_frequency(f)?;
        self.burst_on(&slice, a)
    }

    /// The interpolated full burst at amplitude `a` (L) on a precomputed frequency slice.
    pub fn burst_on(&self, slice: &FrequencySlice, a: f64) -> Result<ExponentialBurst, GaitError> {
        let (terminal_velocity, terminal_power) = slice.at_amplitude(a)?;
        Ok(ExponentialBurst {
            frequency: slice.frequency,
            amplitude: a,
            terminal_velocity,
            terminal_power,
            rate: self.manifest.burst_fit.rate_coefficient * slice.frequency * a.sqrt(),
        })
    }
}

/// Checks the manifest's numbers.
fn check_manifest(m: &Manifest) -> Result<(), GaitError> {
    let fish = &m.fish;
    let positive = [
        ("fish.length_m", fish.length_m),
        ("fish.mass", fish.mass),
        ("fish.density_kg_per_m3", fish.density_kg_per_m3),
        (
            "fish.kinematic_viscosity_m2_per_s",
            fish.kinematic_viscosity_m2_per_s,
        ),
        ("burst_fit.rate_coefficient", m.burst_fit.rate_coefficient),
    ];
    for (name, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(GaitError::Invalid(format!(
                "{name} must be a positive number, got {v}"
            )));
        }
    }
    if !matches!(fish.dimension, 2 | 3) {
        return Err(GaitError::Invalid(format!(
            "fish.dimension must be 2 or 3, got {}",
            fish.dimension
        )));
    }
    Ok(())
}

/// Parses the manifest, checking the schema version before the shape so that an old or new file gets a
/// version message rather than a field message.
fn parse_manifest(path: &Path, text: &str) -> Result<Manifest, GaitError> {
    let err = |message: String| GaitError::Manifest {
        path: path.to_path_buf(),
        message,
    };
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| err(format!("not JSON: {e}")))?;
    match value
        .get("schema_version")
        .and_then(serde_json::Value::as_u64)
    {
        Some(v) if v == u64::from(SCHEMA_VERSION) => {}
        Some(v) => {
            return Err(err(format!(
                "schema_version {v} is not supported; this build reads schema_version {SCHEMA_VERSION}"
            )));
        }
        None => {
            return Err(err(format!(
                "missing schema_version (expected {SCHEMA_VERSION})"
            )));
        }
    }
    serde_json::from_value(value).map_err(|e| err(e.to_string()))
}

fn read(path: &Path) -> Result<String, GaitError> {
    std::fs::read_to_string(path).map_err(|source| GaitError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a CSV table whose header names every column as `name [unit]`; returns the rows in `columns` order,
/// `None` for an empty optional cell.
fn read_table(path: &Path, columns: &[Column]) -> Result<Vec<Vec<Option<f64>>>, GaitError> {
    let err = |message: String| GaitError::Table {
        path: path.to_path_buf(),
        message,
    };
    let text = read(path)?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| err(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut index = Vec::with_capacity(columns.len());
    for c in columns {
        let wanted = format!("{} [{}]", c.name, c.unit);
        let found = header.iter().position(|h| *h == wanted);
        if found.is_none() {
            let bare = header.iter().find(|h| h.split(" [").next() == Some(c.name));
            if let Some(h) = bare {
                return Err(err(format!(
                    "column `{h}` must be headed `{wanted}` (name and SI unit)"
                )));
            }
            if c.required {
                return Err(err(format!("missing column `{wanted}`")));
            }
        }
        index.push(found);
    }
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(|e| err(e.to_string()))?;
        let mut row = Vec::with_capacity(columns.len());
        for (c, i) in columns.iter().zip(&index) {
            let cell = i.and_then(|i| record.get(i)).unwrap_or("");
            if cell.is_empty() {
                if c.required {
                    return Err(err(format!("row {}: empty `{}`", line + 2, c.name)));
                }
                row.push(None);
                continue;
            }
            let v: f64 = cell.parse().map_err(|_| {
                err(format!(
                    "row {}: `{}` = `{cell}` is not a number",
                    line + 2,
                    c.name
                ))
            })?;
            if !v.is_finite() {
                return Err(err(format!("row {}: `{}` is not finite", line + 2, c.name)));
            }
            row.push(Some(v));
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(err("no rows".into()));
    }
    Ok(rows)
}

/// Sorted distinct values (exact comparison: grid coordinates are written, not computed).
fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

fn index_of(sorted: &[f64], v: f64) -> usize {
    sorted.partition_point(|&x| x < v)
}
