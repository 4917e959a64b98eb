//! The paper's Fig. 5 fits (Sec. II C) on a database's burst time series.
//!
//! Per burst (f, α) of the grid: the terminal state of `bursts.csv` (U_T, P_T and the thrust T_T where
//! measured), the measured peak-to-peak amplitude A, and from `burst_series.csv` the normalised curves
//! U/U_T and P/P_T against several dimensionless times τ ([`TimeScale`]). Over all bursts:
//!
//! - the velocity fit U/U_T = 1 − exp(−a τ) by least squares on the pooled samples, for each time scale
//!   (the paper's t* = t f sqrt(A/L), Eq. 6, and alternatives), with R² = 1 − SS_res/SS_tot and the RMS
//!   residual as the spread: the scale that collapses the bursts best has the smallest spread;
//! - how well the power is constant (Eq. 8): RMS of P/P_T − 1 over t* ≥ [`LATE_T_STAR`] and over the whole
//!   burst, and per burst the energy ratio ∫P dt / (P_T Δt) over the sampled span Δt;
//! - C_P = P_T/(ρ L^d f³ A²) with A in metres (d = 3; d = 2 with P_T in W per metre of depth);
//! - Re_T = U_T L/ν against Sw = f A L/ν (A in metres), fitted as Re_T = c Sw^k in log–log;
//! - for the maps over the Re_wave–A* plane: Re_wave = f L²/ν, A* = A/L, T*_T = T_T/(ρ U_T² L^{d−1}) and
//!   P*_T = P_T/(ρ U_T³ L^{d−1}), the swimming run's `T_star` and `P_star` with U_ref = U_T.

use serde::Serialize;

use crate::database::{BurstEntry, BurstSample, Database, FishModel};
use crate::error::GaitError;
use crate::roots::golden_min;

/// Samples with t* = t f sqrt(A/L) at or above this value are "past the start-up" in the constant-power
/// statistics, dimensionless.
pub const LATE_T_STAR: f64 = 1.0;

/// Points of the log-spaced scan of the rate coefficient that brackets the least-squares minimum.
const RATE_SCAN: usize = 240;

/// A dimensionless time τ of a burst: the abscissa of U/U_T = 1 − exp(−a τ).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeScale {
    /// The paper's t* = t f sqrt(A/L) (Fig. 5, Eq. 6).
    PaperStar,
    /// Tail-beat cycles t f.
    Cycles,
    /// t f A/L: cycles times the amplitude in body lengths.
    CyclesAmplitude,
    /// t U_T/L: body lengths travelled at the terminal velocity.
    TerminalLengths,
}

impl TimeScale {
    /// Every time scale, in the order of [`NormalisedSample::scaled`].
    pub const ALL: [Self; 4] = [
        Self::PaperStar,
        Self::Cycles,
        Self::CyclesAmplitude,
        Self::TerminalLengths,
    ];

    /// Short name used in file names, CSV headers and JSON (`t_star`, `t_f`, `t_f_A`, `t_UT_L`).
    pub fn name(self) -> &'static str {
        match self {
            Self::PaperStar => "t_star",
            Self::Cycles => "t_f",
            Self::CyclesAmplitude => "t_f_A",
            Self::TerminalLengths => "t_UT_L",
        }
    }

    /// The definition, A in body lengths (so A/L is the amplitude column of `bursts.csv`).
    pub fn formula(self) -> &'static str {
        match self {
            Self::PaperStar => "t f sqrt(A/L)",
            Self::Cycles => "t f",
            Self::CyclesAmplitude => "t f A/L",
            Self::TerminalLengths => "t U_T/L",
        }
    }

    /// τ (dimensionless) at `time` s of `burst`, for a fish of length `length_m` m.
    pub fn of(self, time: f64, burst: &BurstEntry, length_m: f64) -> f64 {
        match self {
            Self::PaperStar => time * burst.frequency * burst.amplitude.sqrt(),
            Self::Cycles => time * burst.frequency,
            Self::CyclesAmplitude => time * burst.frequency * burst.amplitude,
            Self::TerminalLengths => time * burst.terminal_velocity / length_m,
        }
    }

    /// Position in [`TimeScale::ALL`].
    fn index(self) -> usize {
        self as usize
    }
}

/// A least-squares fit of y = 1 − exp(−a τ) (a > 0) to pooled (τ, y) samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ExponentialFit {
    /// The rate coefficient a, dimensionless (per unit of τ).
    pub rate: f64,
    /// R² = 1 − SS_res/SS_tot over the pooled samples, dimensionless.
    pub r_squared: f64,
    /// RMS residual sqrt(SS_res/n), in units of y (here U/U_T): the spread about the fit.
    pub rms_residual: f64,
    /// Number of samples n.
    pub samples: usize,
}

/// Fits y = 1 − exp(−a τ) to `points` (τ ≥ 0, y) by least squares on a: a log-spaced scan brackets the
/// minimum of SS_res(a), golden-section search narrows it and Newton steps on dSS_res/da = 0 polish it.
/// Errors when there are fewer than 2 points, a value is not finite or τ < 0, every τ is 0, y does not
/// vary, or the minimum lies at the edge of the scan (a outside [10⁻⁶/τ_max, 10⁶/τ_min>0]).
pub fn fit_exponential_rate(points: &[(f64, f64)]) -> Result<ExponentialFit, GaitError> {
    if points.len() < 2 {
        return Err(GaitError::Fit(format!(
            "the velocity fit needs at least 2 samples, got {}",
            points.len()
        )));
    }
    if points
        .iter()
        .any(|&(x, y)| !(x.is_finite() && y.is_finite()) || x < 0.0)
    {
        return Err(GaitError::Fit(
            "the velocity fit needs finite samples at non-negative times".into(),
        ));
    }
    let (lo_x, hi_x) = points
        .iter()
        .map(|p| p.0)
        .filter(|&x| x > 0.0)
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if hi_x <= 0.0 {
        return Err(GaitError::Fit(
            "the velocity fit needs samples after t = 0".into(),
        ));
    }
    let n = points.len() as f64;
    let mean = points.iter().map(|p| p.1).sum::<f64>() / n;
    let ss_tot: f64 = points.iter().map(|p| (p.1 - mean).powi(2)).sum();
    if ss_tot <= 0.0 {
        return Err(GaitError::Fit(
            "the normalised velocities do not vary: nothing to fit".into(),
        ));
    }
    let ss_res = |a: f64| -> f64 {
        points
            .iter()
            .map(|&(x, y)| (y - 1.0 + (-a * x).exp()).powi(2))
            .sum()
    };
    let (ln_lo, ln_hi) = ((1e-6 / hi_x).ln(), (1e6 / lo_x).ln());
    let grid: Vec<f64> = (0..=RATE_SCAN)
        .map(|i| ln_lo + (ln_hi - ln_lo) * i as f64 / RATE_SCAN as f64)
        .collect();
    let best = grid
        .iter()
        .map(|g| ss_res(g.exp()))
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(0, |(i, _)| i);
    if best == 0 || best == RATE_SCAN {
        return Err(GaitError::Fit(format!(
            "the least-squares rate lies at the edge of the scan [{:.3e}, {:.3e}]: the normalised velocities \
             do not rise like 1 - exp(-a t)",
            ln_lo.exp(),
            ln_hi.exp()
        )));
    }
    let (lo, hi) = (grid[best - 1], grid[best + 1]);
    let (ln_a, golden_ss) = golden_min(|g| ss_res(g.exp()), lo, hi, 1e-10);
    let (lo, hi) = (lo.exp(), hi.exp());
    let mut a = ln_a.exp();
    for _ in 0..30 {
        let (mut g1, mut g2) = (0.0, 0.0);
        for &(x, y) in points {
            let e = (-a * x).exp();
            let r = y - 1.0 + e;
            let dr = -x * e;
            g1 += r * dr;
            g2 += dr * dr + r * x * x * e;
        }
        if !(g2.is_finite() && g2 > 0.0) {
            break;
        }
        let next = a - g1 / g2;
        if !(next > lo && next < hi) {
            break;
        }
        let converged = (next - a).abs() <= 1e-15 * a;
        a = next;
        if converged {
            break;
        }
    }
    let mut ss = ss_res(a);
    if !(ss.is_finite() && ss <= golden_ss) {
        (a, ss) = (ln_a.exp(), golden_ss);
    }
    Ok(ExponentialFit {
        rate: a,
        r_squared: 1.0 - ss / ss_tot,
        rms_residual: (ss / n).sqrt(),
        samples: points.len(),
    })
}

/// A least-squares fit of y = c x^k in log–log: ln y = ln c + k ln x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerLawFit {
    /// The prefactor c, in units of y per unit of x^k (dimensionless for Re_T against Sw).
    pub prefactor: f64,
    /// The exponent k, dimensionless.
    pub exponent: f64,
    /// R² of the fit of ln y (1 when ln y does not vary and the fit is exact), dimensionless.
    pub r_squared: f64,
    /// Number of points.
    pub points: usize,
}

/// Fits y = c x^k to `points` (x, y > 0) by linear least squares of ln y on ln x. Errors when there are
/// fewer than 2 points, a value is not positive and finite, or every x is the same.
pub fn fit_power_law(points: &[(f64, f64)]) -> Result<PowerLawFit, GaitError> {
    if points.len() < 2 {
        return Err(GaitError::Fit(format!(
            "a power-law fit needs at least 2 points, got {}",
            points.len()
        )));
    }
    if points
        .iter()
        .any(|&(x, y)| !(x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0))
    {
        return Err(GaitError::Fit(
            "a power-law fit needs positive finite values".into(),
        ));
    }
    let logs: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let mx = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let my = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    if sxx <= 0.0 {
        return Err(GaitError::Fit(
            "a power-law fit needs at least 2 distinct abscissae".into(),
        ));
    }
    let k = sxy / sxx;
    let intercept = my - k * mx;
    let ss_res: f64 = logs
        .iter()
        .map(|p| (p.1 - intercept - k * p.0).powi(2))
        .sum();
    let ss_tot: f64 = logs.iter().map(|p| (p.1 - my).powi(2)).sum();
    Ok(PowerLawFit {
        prefactor: intercept.exp(),
        exponent: k,
        r_squared: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        points: points.len(),
    })
}

/// Mean, smallest and largest of a set of values (in the values' unit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Arithmetic mean.
    pub mean: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Stats {
    /// The statistics of `values`; `None` when there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let (mut sum, mut n) = (0.0, 0usize);
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            sum += v;
            n += 1;
            min = min.min(v);
            max = max.max(v);
        }
        (n > 0).then(|| Self {
            mean: sum / n as f64,
            min,
            max,
        })
    }
}

/// One sample of a burst normalised by its terminal state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalisedSample {
    /// Time since the start from rest, s.
    pub time: f64,
    /// τ for each [`TimeScale`] in the order of [`TimeScale::ALL`], dimensionless.
    pub scaled: [f64; 4],
    /// U/U_T, dimensionless.
    pub velocity: f64,
    /// P/P_T, dimensionless.
    pub power: f64,
}

impl NormalisedSample {
    /// τ on time scale `scale`, dimensionless.
    pub fn at(&self, scale: TimeScale) -> f64 {
        self.scaled[scale.index()]
    }
}

/// One burst's time series normalised by its terminal state.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalisedBurst {
    /// The burst's grid entry (f Hz, α, A in L, U_T m/s, P_T W or W/m).
    pub entry: BurstEntry,
    /// The samples in time order.
    pub samples: Vec<NormalisedSample>,
}

/// The Fig. 5 quantities of one burst (one row of `fit_cases.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CaseFit {
    /// Tail-beat frequency f, Hz.
    pub frequency: f64,
    /// Amplitude factor α, dimensionless.
    pub alpha: f64,
    /// Measured peak-to-peak tail amplitude A, body lengths (= A* = A/L).
    pub amplitude: f64,
    /// Terminal velocity U_T, m/s.
    pub terminal_velocity: f64,
    /// Terminal power P_T, W (W/m in 2D).
    pub terminal_power: f64,
    /// Terminal thrust T_T, N (N/m in 2D), where the database gives it.
    pub terminal_thrust: Option<f64>,
    /// Number of time-series samples of the burst.
    pub series_samples: usize,
    /// t* = t f sqrt(A/L) at the burst's last sample (dimensionless), where it has a series.
    pub t_star_end: Option<f64>,
    /// C_P = P_T/(ρ L³ f³ A²) (2D: P_T per unit depth over ρ L² f³ A²), A in m, dimensionless.
    pub power_coefficient: f64,
    /// Re_T = U_T L/ν, dimensionless.
    pub reynolds_terminal: f64,
    /// Sw = f A L/ν with A in m, dimensionless.
    pub swimming_number: f64,
    /// Re_wave = f L²/ν, dimensionless.
    pub reynolds_wave: f64,
    /// T*_T = T_T/(ρ U_T² L²) (2D: T_T per unit depth over ρ U_T² L), dimensionless, where T_T is given.
    pub thrust_star: Option<f64>,
    /// P*_T = P_T/(ρ U_T³ L²) (2D: P_T per unit depth over ρ U_T³ L), dimensionless.
    pub power_star: f64,
    /// RMS of P/P_T − 1 over the whole series, dimensionless.
    pub power_rms: Option<f64>,
    /// RMS of P/P_T − 1 over the samples with t* ≥ [`LATE_T_STAR`], dimensionless.
    pub power_rms_late: Option<f64>,
    /// ∫P dt / (P_T Δt) over the sampled span Δt (trapezoidal rule), dimensionless; 1 for constant power.
    pub energy_ratio: Option<f64>,
}

/// How well the burst power is the constant terminal power (paper Eq. 8), pooled over all bursts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConstantPower {
    /// The t* from which samples count as past the start-up ([`LATE_T_STAR`]).
    pub late_from_t_star: f64,
    /// RMS of P/P_T − 1 over the samples with t* ≥ `late_from_t_star`, dimensionless.
    pub rms_late: Option<f64>,
    /// Largest |P/P_T − 1| over those samples, dimensionless.
    pub max_abs_late: Option<f64>,
    /// Number of those samples.
    pub samples_late: usize,
    /// RMS of P/P_T − 1 over every sample, dimensionless.
    pub rms_whole: f64,
    /// Number of samples.
    pub samples_whole: usize,
    /// Statistics of the bursts' energy ratios ∫P dt / (P_T Δt), dimensionless.
    pub energy_ratio: Option<Stats>,
}

/// The velocity fit on one time scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeScaleFit {
    /// The scale's short name ([`TimeScale::name`]).
    pub scale: &'static str,
    /// Its definition ([`TimeScale::formula`]).
    pub formula: &'static str,
    /// The fit of U/U_T = 1 − exp(−a τ) on this scale; its `rms_residual` is the spread of the bursts.
    #[serde(flatten)]
    pub fit: ExponentialFit,
}

/// The definitions used, as text (they depend on the dimension: 2D quantities are per unit depth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Forms {
    /// The paper's dimensionless time.
    pub t_star: &'static str,
    /// The velocity fit and how it is made.
    pub velocity_fit: &'static str,
    /// The power coefficient.
    pub power_coefficient: &'static str,
    /// The terminal Reynolds number.
    pub reynolds_terminal: &'static str,
    /// The swimming number.
    pub swimming_number: &'static str,
    /// The wave Reynolds number.
    pub reynolds_wave: &'static str,
    /// The dimensionless amplitude.
    pub amplitude_star: &'static str,
    /// The dimensionless terminal thrust.
    pub thrust_star: &'static str,
    /// The dimensionless terminal power.
    pub power_star: &'static str,
    /// The energy ratio of the constant-power check.
    pub energy_ratio: &'static str,
}

impl Forms {
    /// The definitions for a `dimension` (2 or 3) database.
    pub fn of(dimension: u8) -> Self {
        let two = dimension == 2;
        Self {
            t_star: "t* = t f sqrt(A/L), A in L",
            velocity_fit: "U/U_T = 1 - exp(-a tau), least squares on a over every sample of every burst; \
                           R^2 = 1 - SS_res/SS_tot; spread = sqrt(SS_res/n)",
            power_coefficient: if two {
                "C_P = P_T'/(rho L^2 f^3 A^2), P_T' in W/m, A in m"
            } else {
                "C_P = P_T/(rho L^3 f^3 A^2), A in m"
            },
            reynolds_terminal: "Re_T = U_T L/nu",
            swimming_number: "Sw = f A L/nu, A in m",
            reynolds_wave: "Re_wave = f L^2/nu",
            amplitude_star: "A* = A/L",
            thrust_star: if two {
                "T*_T = T_T'/(rho U_T^2 L), T_T' in N/m"
            } else {
                "T*_T = T_T/(rho U_T^2 L^2)"
            },
            power_star: if two {
                "P*_T = P_T'/(rho U_T^3 L), P_T' in W/m"
            } else {
                "P*_T = P_T/(rho U_T^3 L^2)"
            },
            energy_ratio: "integral of P dt / (P_T (t_last - t_first)), trapezoidal rule over the samples",
        }
    }
}

/// Everything `burstcoast database fit` reports. Serialises to `fit.json` (the per-burst rows and the
/// normalised curves are skipped there: they go to CSV).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig5 {
    /// The database's name.
    pub database: String,
    /// Its dimension, 2 or 3.
    pub dimension: u8,
    /// Number of bursts in the grid.
    pub bursts: usize,
    /// Number of bursts of the whole (f, α) grid when the fit covers only the bursts a build has
    /// finished so far (set by the caller of [`fit_bursts`]); `None` for a database.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grid_bursts: Option<usize>,
    /// Number of bursts with a time series (the velocity and power fits use only these).
    pub bursts_with_series: usize,
    /// Number of time-series samples pooled.
    pub samples: usize,
    /// The rate coefficient a the manifest states (`burst_fit.rate_coefficient`), for comparison;
    /// `None` for the bursts of a build not assembled yet ([`fit_bursts`]).
    pub manifest_rate_coefficient: Option<f64>,
    /// The velocity fit on the paper's t* (paper: a = 6.49).
    pub velocity: ExponentialFit,
    /// The velocity fit on every time scale, in the order of [`TimeScale::ALL`].
    pub time_scales: Vec<TimeScaleFit>,
    /// The name of the scale with the smallest spread.
    pub best_time_scale: &'static str,
    /// The constant-power check.
    pub constant_power: ConstantPower,
    /// Re_T = c Sw^k over every burst (paper: k between 1.1 and 1.6).
    pub reynolds_swimming: PowerLawFit,
    /// C_P over every burst (paper: ≈ 0.65).
    pub power_coefficient: Stats,
    /// The definitions used.
    pub forms: Forms,
    /// The per-burst quantities, in the database's burst order.
    #[serde(skip)]
    pub cases: Vec<CaseFit>,
    /// The normalised series of the bursts that have one.
    #[serde(skip)]
    pub curves: Vec<NormalisedBurst>,
}

/// RMS of `values`; `None` when empty.
fn rms(values: impl IntoIterator<Item = f64>) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for v in values {
        sum += v * v;
        n += 1;
    }
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// Fits the Fig. 5 laws to `db`. Errors when the database has no burst time series (`tables.burst_series`)
/// or a fit is impossible (see [`fit_exponential_rate`] and [`fit_power_law`]).
pub fn fit_database(db: &Database) -> Result<Fig5, GaitError> {
    if db.series.is_empty() {
        return Err(GaitError::Fit(format!(
            "database `{}` has no burst time series: its manifest names no tables.burst_series table, and the \
             fits of Fig. 5 need every burst's U(t) and P(t)",
            db.name()
        )));
    }
    fit_bursts(
        db.name(),
        db.fish(),
        &db.bursts,
        &db.series,
        Some(db.manifest.burst_fit.rate_coefficient),
    )
}

/// Fits the Fig. 5 laws to the bursts `bursts` of `fish` with their time series `series`, whether
/// or not they make a whole (f, α) grid: a database's (`name`, stating the rate `stated_rate`), or
/// the bursts a build has finished so far. The rows follow the order of `bursts`. Errors when a fit
/// is impossible (see [`fit_exponential_rate`] and [`fit_power_law`]).
pub fn fit_bursts(
    name: &str,
    fish: &FishModel,
    bursts: &[BurstEntry],
    series: &[BurstSample],
    stated_rate: Option<f64>,
) -> Result<Fig5, GaitError> {
    let (l, rho, nu) = (
        fish.length_m,
        fish.density_kg_per_m3,
        fish.kinematic_viscosity_m2_per_s,
    );
    let d = i32::from(fish.dimension);
    let depth = l.powi(d - 1);
    let mut cases = Vec::with_capacity(bursts.len());
    let mut curves = Vec::new();
    for b in bursts {
        let samples: Vec<NormalisedSample> = series
            .iter()
            .filter(|s| s.frequency == b.frequency && s.alpha == b.alpha)
            .map(|s| NormalisedSample {
                time: s.time,
                scaled: TimeScale::ALL.map(|scale| scale.of(s.time, b, l)),
                velocity: s.velocity / b.terminal_velocity,
                power: s.power / b.terminal_power,
            })
            .collect();
        let a_m = b.amplitude * l;
        let residual = |s: &NormalisedSample| s.power - 1.0;
        let late = |s: &&NormalisedSample| s.at(TimeScale::PaperStar) >= LATE_T_STAR;
        let energy_ratio = match (samples.first(), samples.last()) {
            (Some(first), Some(last)) if samples.len() >= 2 => {
                let integral: f64 = samples
                    .windows(2)
                    .map(|w| 0.5 * (w[1].time - w[0].time) * (w[0].power + w[1].power))
                    .sum();
                Some(integral / (last.time - first.time))
            }
            _ => None,
        };
        cases.push(CaseFit {
            frequency: b.frequency,
            alpha: b.alpha,
            amplitude: b.amplitude,
            terminal_velocity: b.terminal_velocity,
            terminal_power: b.terminal_power,
            terminal_thrust: b.terminal_thrust,
            series_samples: samples.len(),
            t_star_end: samples.last().map(|s| s.at(TimeScale::PaperStar)),
            power_coefficient: b.terminal_power
                / (rho * l.powi(d) * b.frequency.powi(3) * a_m * a_m),
            reynolds_terminal: b.terminal_velocity * l / nu,
            swimming_number: b.frequency * a_m * l / nu,
            reynolds_wave: b.frequency * l * l / nu,
            thrust_star: b
                .terminal_thrust
                .map(|t| t / (rho * b.terminal_velocity.powi(2) * depth)),
            power_star: b.terminal_power / (rho * b.terminal_velocity.powi(3) * depth),
            power_rms: rms(samples.iter().map(residual)),
            power_rms_late: rms(samples.iter().filter(late).map(residual)),
            energy_ratio,
        });
        if !samples.is_empty() {
            curves.push(NormalisedBurst { entry: *b, samples });
        }
    }
    let pooled = || curves.iter().flat_map(|c| c.samples.iter());
    let mut time_scales = Vec::with_capacity(TimeScale::ALL.len());
    for scale in TimeScale::ALL {
        let points: Vec<(f64, f64)> = pooled().map(|s| (s.at(scale), s.velocity)).collect();
        let fit = fit_exponential_rate(&points)
            .map_err(|e| GaitError::Fit(format!("velocity against {}: {e}", scale.formula())))?;
        time_scales.push(TimeScaleFit {
            scale: scale.name(),
            formula: scale.formula(),
            fit,
        });
    }
    let velocity = time_scales[TimeScale::PaperStar.index()].fit;
    let best_time_scale = time_scales
        .iter()
        .min_by(|a, b| a.fit.rms_residual.total_cmp(&b.fit.rms_residual))
        .map_or(TimeScale::PaperStar.name(), |t| t.scale);
    let late: Vec<f64> = pooled()
        .filter(|s| s.at(TimeScale::PaperStar) >= LATE_T_STAR)
        .map(|s| s.power - 1.0)
        .collect();
    let samples = pooled().count();
    let constant_power = ConstantPower {
        late_from_t_star: LATE_T_STAR,
        rms_late: rms(late.iter().copied()),
        max_abs_late: late.iter().map(|r| r.abs()).reduce(f64::max),
        samples_late: late.len(),
        rms_whole: rms(pooled().map(|s| s.power - 1.0)).unwrap_or(0.0),
        samples_whole: samples,
        energy_ratio: Stats::of(cases.iter().filter_map(|c| c.energy_ratio)),
    };
    let reynolds_swimming = fit_power_law(
        &cases
            .iter()
            .map(|c| (c.swimming_number, c.reynolds_terminal))
            .collect::<Vec<_>>(),
    )
    .map_err(|e| GaitError::Fit(format!("Re_T against Sw: {e}")))?;
    let power_coefficient = Stats::of(cases.iter().map(|c| c.power_coefficient))
        .ok_or_else(|| GaitError::Fit("the database has no bursts".into()))?;
    Ok(Fig5 {
        database: name.to_string(),
        dimension: fish.dimension,
        bursts: cases.len(),
        grid_bursts: None,
        bursts_with_series: curves.len(),
        samples,
        manifest_rate_coefficient: stated_rate,
        velocity,
        time_scales,
        best_time_scale,
        constant_power,
        reynolds_swimming,
        power_coefficient,
        forms: Forms::of(fish.dimension),
        cases,
        curves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SS_res of the exponential model at rate `a`.
    fn ss(points: &[(f64, f64)], a: f64) -> f64 {
        points
            .iter()
            .map(|&(x, y)| (y - 1.0 + (-a * x).exp()).powi(2))
            .sum()
    }

    #[test]
    fn exact_exponential_samples_give_their_rate_and_unit_r_squared() {
        for a in [0.05_f64, 1.0, 6.49, 250.0] {
            let points: Vec<(f64, f64)> = (0..60)
                .map(|i| {
                    let x = 0.02 * f64::from(i) / a.sqrt();
                    (x, 1.0 - (-a * x).exp())
                })
                .collect();
            let fit = fit_exponential_rate(&points).expect("fits");
            assert!((fit.rate / a - 1.0).abs() < 1e-10, "{a}: {}", fit.rate);
            assert!(fit.r_squared > 1.0 - 1e-14 && fit.rms_residual < 1e-12);
            assert_eq!(fit.samples, 60);
        }
    }

    #[test]
    fn noisy_samples_give_the_least_squares_minimum() {
        let points: Vec<(f64, f64)> = (1..80)
            .map(|i| {
                let x = 0.01 * f64::from(i);
                let wobble = 0.03 * (7.0 * f64::from(i)).sin();
                (x, 1.0 - (-4.0 * x).exp() + wobble)
            })
            .collect();
        let fit = fit_exponential_rate(&points).expect("fits");
        let at = ss(&points, fit.rate);
        for h in [1e-3, 1e-5] {
            assert!(at <= ss(&points, fit.rate * (1.0 + h)));
            assert!(at <= ss(&points, fit.rate * (1.0 - h)));
        }
        let mean = points.iter().map(|p| p.1).sum::<f64>() / points.len() as f64;
        let tot: f64 = points.iter().map(|p| (p.1 - mean).powi(2)).sum();
        assert!((fit.r_squared - (1.0 - at / tot)).abs() < 1e-14);
        assert!((fit.rms_residual - (at / points.len() as f64).sqrt()).abs() < 1e-14);
        assert!((fit.rate - 4.0).abs() < 0.2, "{}", fit.rate);
    }

    #[test]
    fn degenerate_velocity_samples_are_refused() {
        let err = |p: &[(f64, f64)]| fit_exponential_rate(p).expect_err("degenerate").to_string();
        assert!(err(&[(0.5, 0.3)]).contains("at least 2"));
        assert!(err(&[(0.0, 0.0), (0.0, 0.5)]).contains("after t = 0"));
        assert!(err(&[(0.1, 0.5), (0.2, 0.5)]).contains("do not vary"));
        assert!(err(&[(-0.1, 0.5), (0.2, 0.6)]).contains("non-negative"));
        assert!(err(&[(0.1, f64::NAN), (0.2, 0.6)]).contains("finite"));
        // Negative velocities are best fitted by a -> 0: no interior minimum.
        assert!(err(&[(0.1, -0.2), (0.2, -0.1)]).contains("edge of the scan"));
    }

    #[test]
    fn exact_power_laws_give_their_exponent_and_prefactor() {
        let points: Vec<(f64, f64)> = [3.0, 30.0, 700.0, 9000.0]
            .iter()
            .map(|&x: &f64| (x, 0.2 * x.powf(4.0 / 3.0)))
            .collect();
        let fit = fit_power_law(&points).expect("fits");
        assert!((fit.exponent - 4.0 / 3.0).abs() < 1e-12);
        assert!((fit.prefactor / 0.2 - 1.0).abs() < 1e-12);
        assert!(fit.r_squared > 1.0 - 1e-14);
        assert_eq!(fit.points, 4);
        assert!(fit_power_law(&[(1.0, 2.0), (1.0, 3.0)]).is_err());
        assert!(fit_power_law(&[(1.0, 2.0), (2.0, -3.0)]).is_err());
        assert!(fit_power_law(&[(1.0, 2.0)]).is_err());
    }

    #[test]
    fn stats_and_rms_of_known_values() {
        let s = Stats::of([1.0, 2.0, 6.0]).expect("values");
        assert_eq!((s.mean, s.min, s.max), (3.0, 1.0, 6.0));
        assert!(Stats::of([]).is_none());
        assert_eq!(rms([3.0, -3.0]), Some(3.0));
        assert_eq!(rms([]), None);
    }

    #[test]
    fn time_scales_follow_their_formulas() {
        let b = BurstEntry {
            frequency: 10.0,
            alpha: 0.1,
            amplitude: 0.25,
            terminal_velocity: 0.06,
            terminal_power: 1e-4,
            terminal_thrust: None,
        };
        let t = 0.3;
        assert_eq!(TimeScale::PaperStar.of(t, &b, 0.02), 0.3 * 10.0 * 0.5);
        assert_eq!(TimeScale::Cycles.of(t, &b, 0.02), 3.0);
        assert_eq!(
            TimeScale::CyclesAmplitude.of(t, &b, 0.02),
            0.3 * 10.0 * 0.25
        );
        assert!((TimeScale::TerminalLengths.of(t, &b, 0.02) - 0.9).abs() < 1e-15);
        for (i, s) in TimeScale::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
        }
    }
}
