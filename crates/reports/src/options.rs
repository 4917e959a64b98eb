//! The options shared by `gait optimize`, `gait speed` and `report`: the metabolic cost model and the
//! actuator limits, turned into the library's [`Settings`], and the library's errors turned into one-line
//! messages that name the flag. Speeds on the command line are in L/s, accelerations in L/s².

use crate::error::{ReportError, Result};
use gait::metabolic::{Basal, RESTING_COAST_FACTOR, RestingRate, WEBB_MUSCLE_EFFICIENCY};
use gait::{Bound, Database, GaitError, Limits, MetabolicModel, Settings};
use serde::Serialize;

/// The metabolic cost model: metabolic power = P_mech / η + P_basal while beating the tail, φ P_basal while
/// coasting. Without any of these options the cost is the paper's mechanical one.
#[derive(Clone, Default)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct MetabolicArgs {
    /// Basal (standard) metabolic rate of the whole fish: a power in W, or `clarke-johnston` for the
    /// teleost resting rate from body mass and temperature (Clarke & Johnston 1999; needs --temperature).
    #[cfg_attr(feature = "cli", arg(long))]
    pub basal: Option<String>,
    /// Water temperature for `--basal clarke-johnston`, °C (the fit's range: 0-30 °C).
    #[cfg_attr(feature = "cli", arg(long))]
    pub temperature: Option<f64>,
    /// 2D databases only: depth of the fish the slab stands for, m; its mass is the database's mass per
    /// depth times the depth, and the basal rate applies per this depth.
    #[cfg_attr(feature = "cli", arg(long))]
    pub depth: Option<f64>,
    /// Muscle efficiency η in (0, 1], mechanical over metabolic power [default: 0.20, Webb 1971].
    #[cfg_attr(feature = "cli", arg(long))]
    pub muscle_efficiency: Option<f64>,
    /// Factor φ on the basal rate while coasting [default: 1, the resting rate goes on].
    #[cfg_attr(feature = "cli", arg(long))]
    pub coast_factor: Option<f64>,
}

/// Actuator limits the optimiser honours, besides the paper's half-tail-beat rule.
#[derive(Clone, Default)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
pub struct LimitArgs {
    /// Lowest tail-beat frequency, Hz (in place of the paper's 2 Hz).
    #[cfg_attr(feature = "cli", arg(long))]
    pub min_frequency: Option<f64>,
    /// Highest tail-beat frequency, Hz (in place of the paper's 18 Hz).
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_frequency: Option<f64>,
    /// Smallest peak-to-peak tail amplitude, L (in place of the paper's 0.02 L).
    #[cfg_attr(feature = "cli", arg(long))]
    pub min_amplitude: Option<f64>,
    /// Largest peak-to-peak tail amplitude, L (in place of the paper's 0.32 L).
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_amplitude: Option<f64>,
    /// Largest mechanical power of a burst or of continuous swimming, W (2D databases: W/m).
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_power: Option<f64>,
    /// Shortest burst, s (bursts also last at least half a tail beat).
    #[cfg_attr(feature = "cli", arg(long))]
    pub min_burst: Option<f64>,
    /// Shortest coast, s (coasts also last at least half a tail beat).
    #[cfg_attr(feature = "cli", arg(long))]
    pub min_coast: Option<f64>,
    /// Largest rate of change of speed |dU/dt| in either phase, L/s².
    #[cfg_attr(feature = "cli", arg(long))]
    pub max_acceleration: Option<f64>,
}

/// The `--flag` of a library parameter or limit name.
pub fn flag(name: &str) -> String {
    format!("--{}", name.replace('_', "-"))
}

/// A limit's value as typed on the command line: accelerations in L/s², everything else as stored.
fn cli_value(bound: Bound, value: f64, length: f64) -> f64 {
    if bound == Bound::MaxAcceleration {
        value / length
    } else {
        value
    }
}

/// A limit's command-line unit for a database of `dimension`.
fn cli_unit(bound: Bound, dimension: u8) -> &'static str {
    match bound {
        Bound::MaxAcceleration => "L/s²",
        Bound::MaxPower if dimension == 2 => "W/m",
        _ => bound.unit(),
    }
}

/// A library error as one line for a database with body length `length` (m) and `dimension`: parameters
/// and limits by their flags, in the command line's units.
pub fn gait_error(e: GaitError, length: f64, dimension: u8) -> ReportError {
    match e {
        GaitError::Parameter { name, message } => {
            ReportError::Refused(format!("{}: {message}", flag(name)))
        }
        GaitError::Infeasible {
            gait,
            target_body_lengths_per_s,
            binding,
        } => {
            let named: Vec<String> = binding
                .iter()
                .map(|&(b, v)| {
                    format!(
                        "{} {} {}",
                        flag(b.name()),
                        cli_value(b, v, length),
                        cli_unit(b, dimension)
                    )
                })
                .collect();
            let why = match named.as_slice() {
                [] => "the limits bind only together (no single one, removed, lets a gait through)"
                    .to_string(),
                [one] => format!("{one} binds (without it a gait exists)"),
                _ => format!(
                    "each of {} binds (removing any one of them lets a gait through)",
                    named.join(", ")
                ),
            };
            ReportError::Refused(format!(
                "no {gait} gait reaches a mean speed of {target_body_lengths_per_s} L/s within the limits: {why}"
            ))
        }
        other => ReportError::Data(format!("{other}")),
    }
}

/// A flag's text with limit names written as command-line flags.
pub fn flag_text(text: &str) -> String {
    Bound::ALL.iter().fold(text.to_string(), |t, b| {
        t.replace(b.name(), &flag(b.name()))
    })
}

/// How the metabolic cost was set up, as reported with every metabolic result.
#[derive(Serialize, Clone)]
pub struct ModelReport {
    /// η, dimensionless.
    pub muscle_efficiency: f64,
    /// Where η comes from.
    pub muscle_efficiency_source: String,
    /// The basal rate of the whole fish, W.
    pub basal_fish_power: f64,
    /// The basal rate in the database's units (`basal_unit`).
    pub basal: f64,
    /// W, or W/m for a 2D database.
    pub basal_unit: &'static str,
    /// Where the basal rate comes from.
    pub basal_source: String,
    /// The fish's mass, kg.
    pub fish_mass: f64,
    /// The depth a 2D database stands for, m.
    pub depth: Option<f64>,
    /// The water temperature of the scaling, °C.
    pub temperature: Option<f64>,
    /// For the scaling: log₁₀ of the fish's mass over the fit's standard 50 g.
    pub mass_decades_from_standard: Option<f64>,
    /// φ, dimensionless.
    pub coast_factor: f64,
    /// Where φ comes from.
    pub coast_factor_source: String,
}

impl ModelReport {
    /// One line for the terminal and the page.
    pub fn line(&self) -> String {
        let depth = self
            .depth
            .map_or(String::new(), |d| format!(", depth {d} m"));
        format!(
            "metabolic cost: eta = {} ({}), P_basal = {:.4e} W for the fish of {:.4e} kg{depth} ({:.4e} {}; {}), \
             coast factor {} ({})",
            self.muscle_efficiency,
            self.muscle_efficiency_source,
            self.basal_fish_power,
            self.fish_mass,
            self.basal,
            self.basal_unit,
            self.basal_source,
            self.coast_factor,
            self.coast_factor_source
        )
    }
}

/// The settings for `db` from the options, with the model's description when the cost is metabolic.
pub fn settings(
    db: &Database,
    metabolic: &MetabolicArgs,
    limits: &LimitArgs,
) -> Result<(Settings, Option<ModelReport>)> {
    let fish = db.fish();
    let limits = limits.limits(fish.length_m, fish.dimension)?;
    let (model, report) = metabolic.model(db)?;
    Ok((Settings { model, limits }, report))
}

impl MetabolicArgs {
    /// The options as they would be typed (flag and value words).
    pub fn options(&self) -> Vec<String> {
        let mut words = Vec::new();
        let mut push = |name: &str, value: Option<String>| {
            if let Some(v) = value {
                words.push(name.to_string());
                words.push(v);
            }
        };
        push("--basal", self.basal.clone());
        push("--temperature", self.temperature.map(|v| v.to_string()));
        push("--depth", self.depth.map(|v| v.to_string()));
        push(
            "--muscle-efficiency",
            self.muscle_efficiency.map(|v| v.to_string()),
        );
        push("--coast-factor", self.coast_factor.map(|v| v.to_string()));
        words
    }

    /// Whether any metabolic option was given.
    pub fn given(&self) -> bool {
        self.basal.is_some() || self.muscle_efficiency.is_some()
    }

    /// The cost model for `db` and its description (`None`: the mechanical cost).
    fn model(&self, db: &Database) -> Result<(MetabolicModel, Option<ModelReport>)> {
        let fish = db.fish();
        let err = |e| gait_error(e, fish.length_m, fish.dimension);
        if !self.given() {
            for (name, set) in [
                ("--temperature", self.temperature.is_some()),
                ("--depth", self.depth.is_some()),
                ("--coast-factor", self.coast_factor.is_some()),
            ] {
                if set {
                    return Err(ReportError::Refused(format!(
                        "{name}: applies to the metabolic cost only; give --basal or --muscle-efficiency"
                    )));
                }
            }
            return Ok((MetabolicModel::mechanical(), None));
        }
        let basal = match self.basal.as_deref() {
            None => Basal::Given(0.0),
            Some("clarke-johnston") => Basal::Scaling {
                temperature_c: self.temperature.ok_or_else(|| {
                    ReportError::Refused("--temperature: needed with --basal clarke-johnston (water temperature, °C)".to_string())
                })?,
                rate: RestingRate::default(),
            },
            Some(text) => Basal::Given(text.trim().parse::<f64>().map_err(|_| {
                ReportError::Refused(format!(
                    "--basal: `{text}` is neither a power in W nor `clarke-johnston`"
                ))
            })?),
        };
        if matches!(basal, Basal::Given(_)) && self.temperature.is_some() {
            return Err(ReportError::Refused(
                "--temperature: applies to --basal clarke-johnston only".into(),
            ));
        }
        let resolved = basal.resolve(fish, self.depth).map_err(err)?;
        let efficiency = self.muscle_efficiency.unwrap_or(WEBB_MUSCLE_EFFICIENCY);
        let coast_factor = self.coast_factor.unwrap_or(RESTING_COAST_FACTOR);
        let model = MetabolicModel::new(efficiency, resolved.power, coast_factor).map_err(err)?;
        let (basal_source, temperature, decades) = match basal {
            Basal::Given(_) if self.basal.is_none() => ("none given".to_string(), None, None),
            Basal::Given(_) => ("given with --basal".to_string(), None, None),
            Basal::Scaling {
                temperature_c,
                rate,
            } => (
                format!(
                    "Clarke & Johnston (1999, J. Anim. Ecol. 68, 893-905) resting rate of teleosts, ln R = \
                     15.7 - 5.02/T (10^3 K) at 50 g, R ~ M^0.80, 13.56 J/mg O2 (Elliott & Davison 1975) at \
                     {temperature_c} °C"
                ),
                Some(temperature_c),
                Some(rate.mass_decades(resolved.fish_mass)),
            ),
        };
        let report = ModelReport {
            muscle_efficiency: efficiency,
            muscle_efficiency_source: if self.muscle_efficiency.is_some() {
                "given with --muscle-efficiency".into()
            } else {
                "default: Webb (1971, J. Exp. Biol. 55, 521-540), muscle system efficiency of cruising \
                 trout 0.17-0.20"
                    .into()
            },
            basal_fish_power: resolved.fish_power,
            basal: resolved.power,
            basal_unit: if fish.dimension == 2 { "W/m" } else { "W" },
            basal_source,
            fish_mass: resolved.fish_mass,
            depth: resolved.depth,
            temperature,
            mass_decades_from_standard: decades,
            coast_factor,
            coast_factor_source: if self.coast_factor.is_some() {
                "given with --coast-factor".into()
            } else {
                "default: the standard metabolic rate is that of a resting fish (Chabot et al. 2016)".into()
            },
        };
        Ok((model, Some(report)))
    }
}

impl LimitArgs {
    /// The limits in the library's units (accelerations from L/s² to m/s²); each must be a positive number.
    fn limits(&self, length: f64, dimension: u8) -> Result<Limits> {
        let limits = Limits {
            min_frequency: self.min_frequency,
            max_frequency: self.max_frequency,
            min_amplitude: self.min_amplitude,
            max_amplitude: self.max_amplitude,
            max_power: self.max_power,
            min_burst: self.min_burst,
            min_coast: self.min_coast,
            max_acceleration: self.max_acceleration.map(|a| a * length),
        };
        for (bound, v) in limits.active() {
            if !(v.is_finite() && v > 0.0) {
                return Err(ReportError::Refused(format!(
                    "{}: {} is not a positive number of {}",
                    flag(bound.name()),
                    cli_value(bound, v, length),
                    cli_unit(bound, dimension)
                )));
            }
        }
        limits
            .check()
            .map_err(|e| gait_error(e, length, dimension))?;
        Ok(limits)
    }
}

/// The limits as reported: each set limit by its flag, in the command line's units.
pub fn limits_report(
    limits: &Limits,
    length: f64,
    dimension: u8,
) -> serde_json::Map<String, serde_json::Value> {
    limits
        .active()
        .into_iter()
        .map(|(b, v)| {
            (
                b.name().to_string(),
                serde_json::json!({
                    "value": cli_value(b, v, length),
                    "unit": cli_unit(b, dimension),
                }),
            )
        })
        .collect()
}
