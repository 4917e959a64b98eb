//! Sweep files of `burstcoast database build`: the (f, α) grid of bursts from rest, the tow speeds of
//! the glide-drag curve and the coast, over one fish, water, window and numerics. Each entry becomes an
//! ordinary swimming case ([`SwimCase`]) written beside its results, so any entry can be rerun alone
//! with `burstcoast run`. SI units throughout.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

use crate::error::{CaseError, Result};
use crate::mesh_file::{MeshBodies, file_sha256};
use crate::swim_case::{
    FishSpec, FluidSpec, GaitSpec, KinematicsSpec, MotionSpec, NumericsSpec, RunSpec, SwimCase,
    SwimRefinementSpec, WindowSpec,
};
use crate::toml_text::deserialize;

/// A database sweep as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// 2 (the default) or 3: the dimension of every entry's fish.
    #[serde(default = "crate::swim_case::default_dimension")]
    pub dimension: usize,
    /// Name and description written into the manifest.
    pub database: DatabaseSpec,
    /// The (f, α) grid of bursts.
    pub grid: GridSpec,
    /// How each burst runs.
    #[serde(default)]
    pub burst: BurstSpec,
    /// The coast.
    #[serde(default)]
    pub coast: CoastSpec,
    /// The tows of the steady-glide drag curve.
    pub tows: TowSpec,
    /// The body.
    pub fish: FishSpec,
    /// The water.
    #[serde(default)]
    pub fluid: FluidSpec,
    /// The box that follows the fish.
    pub window: WindowSpec,
    /// Numerical settings.
    #[serde(default)]
    pub numerics: NumericsSpec,
    /// Refined levels around the fish in every entry.
    pub refinement: Option<SwimRefinementSpec>,
}

/// `[database]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DatabaseSpec {
    /// Short name, printed with every result.
    pub name: String,
    /// One paragraph on what the database is.
    pub description: String,
}

/// `[grid]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Tail-beat frequencies f, Hz.
    pub frequencies: Vec<f64>,
    /// Amplitude factors α of Eq. 1.
    pub alphas: Vec<f64>,
}

/// `[burst]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BurstSpec {
    /// Most tail-beat cycles of a burst (its duration is `max_cycles / f`).
    #[serde(default = "default_max_cycles")]
    pub max_cycles: f64,
    /// A burst ends earlier once its cycle-averaged speed changes by less than this fraction per cycle.
    #[serde(default = "default_terminal_tolerance")]
    pub terminal_tolerance: f64,
}

fn default_max_cycles() -> f64 {
    30.0
}
fn default_terminal_tolerance() -> f64 {
    0.005
}

impl Default for BurstSpec {
    fn default() -> Self {
        Self {
            max_cycles: default_max_cycles(),
            terminal_tolerance: default_terminal_tolerance(),
        }
    }
}

/// `[coast]`: a straight body towed at `speed_factor` × the largest burst terminal speed for `hold`
/// seconds, then released to coast for `duration` seconds.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CoastSpec {
    /// Start speed over the largest burst terminal speed (> 1).
    #[serde(default = "default_speed_factor")]
    pub speed_factor: f64,
    /// Tow time before the release, s.
    #[serde(default = "default_hold")]
    pub hold: f64,
    /// Coasting time after the release, s.
    #[serde(default = "default_coast_duration")]
    pub duration: f64,
    /// The coast's own window, where it needs more water than the bursts: a decelerating body
    /// sets far more water moving than it leaves behind (docs/DATABASE.md, "The coast's end").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window: Option<CoastWindowSpec>,
}

/// `[coast.window]`: the sides of the coast's window that differ from the sweep's `[window]`, L
/// (the resolution stays the sweep's).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CoastWindowSpec {
    /// Water ahead of the snout, L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ahead: Option<f64>,
    /// Water behind the tail, L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub behind: Option<f64>,
    /// Half the box's lateral extent, L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_height: Option<f64>,
    /// Half the box's vertical extent of a 3D fish, L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_depth: Option<f64>,
}

impl CoastWindowSpec {
    /// `window` with these sides in place of its own.
    fn over(&self, window: &WindowSpec) -> WindowSpec {
        WindowSpec {
            cells_per_length: window.cells_per_length,
            ahead: self.ahead.unwrap_or(window.ahead),
            behind: self.behind.unwrap_or(window.behind),
            half_height: self.half_height.unwrap_or(window.half_height),
            half_depth: self.half_depth.or(window.half_depth),
        }
    }
}

fn default_speed_factor() -> f64 {
    1.1
}
fn default_hold() -> f64 {
    0.2
}
fn default_coast_duration() -> f64 {
    3.0
}

impl Default for CoastSpec {
    fn default() -> Self {
        Self {
            speed_factor: default_speed_factor(),
            hold: default_hold(),
            duration: default_coast_duration(),
            window: None,
        }
    }
}

/// `[tows]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TowSpec {
    /// Tow speeds, m/s, increasing.
    pub speeds: Vec<f64>,
    /// Distance of each tow, body lengths.
    pub travel: f64,
}

/// One simulation of the database.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Entry {
    /// A burst from rest at (frequency Hz, α).
    Burst {
        /// Hz.
        frequency: f64,
        /// Amplitude factor.
        alpha: f64,
    },
    /// Tow number `index` of `[tows]`.
    Tow {
        /// Position in `tows.speeds`.
        index: usize,
        /// m/s.
        speed: f64,
    },
    /// The coast (its speed depends on the bursts' results).
    Coast,
}

impl Entry {
    /// The entry's folder name inside `cases/`, e.g. `burst-f10-a0.11`, `tow-03`, `coast`.
    pub fn name(&self) -> String {
        match self {
            Self::Burst { frequency, alpha } => format!("burst-f{frequency}-a{alpha}"),
            Self::Tow { index, .. } => format!("tow-{index:02}"),
            Self::Coast => "coast".into(),
        }
    }
}

impl Sweep {
    /// Reads and validates a sweep file; errors are one line naming the field.
    pub fn load(path: &Path) -> Result<Self> {
        Ok(Self::read(path)?.0)
    }

    /// [`Sweep::load`], also returning the file's text (a database folder keeps it as it was written).
    pub fn read(path: &Path) -> Result<(Self, String)> {
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Read {
            path: path.to_path_buf(),
            what: "sweep",
            error,
        })?;
        let sweep = Self::parse_in(&text, path.parent()).map_err(|e| e.in_file(path))?;
        Ok((sweep, text))
    }

    /// Parses and validates sweep text: every entry's case must be a valid swimming case. A relative
    /// `fish.mesh` is taken from the working folder.
    pub fn parse(text: &str) -> Result<Self> {
        Self::parse_in(text, None)
    }

    /// [`Sweep::parse`] with a relative `fish.mesh` taken from `folder` (the sweep file's), made
    /// absolute so that the entries' and gaits' cases written elsewhere still find it.
    fn parse_in(text: &str, folder: Option<&Path>) -> Result<Self> {
        let mut sweep: Sweep = deserialize(text)?;
        if let Some(mesh) = &mut sweep.fish.mesh {
            let joined = folder.map_or_else(|| mesh.clone(), |f| f.join(&*mesh));
            *mesh = std::path::absolute(&joined).map_err(|e| {
                CaseError::invalid(
                    "fish.mesh",
                    format!("{}: cannot resolve the path: {e}", joined.display()),
                )
            })?;
        }
        sweep.check()?;
        Ok(sweep)
    }

    fn check(&self) -> Result<()> {
        let positive_list = |values: &[f64], field: &str, what: &str| -> Result<()> {
            if values.is_empty() {
                return Err(CaseError::invalid(
                    field,
                    format!("an empty list is not allowed; expected {what}"),
                ));
            }
            for (k, &v) in values.iter().enumerate() {
                if !(v.is_finite() && v > 0.0) {
                    return Err(CaseError::invalid(
                        format!("{field}[{k}]"),
                        format!("{v} is not allowed; expected {what}"),
                    ));
                }
            }
            if values.windows(2).any(|w| w[1] <= w[0]) {
                return Err(CaseError::invalid(field, "values must strictly increase"));
            }
            Ok(())
        };
        positive_list(
            &self.grid.frequencies,
            "grid.frequencies",
            "frequencies > 0 in Hz",
        )?;
        positive_list(&self.grid.alphas, "grid.alphas", "amplitude factors > 0")?;
        if self.grid.frequencies.len() < 2 || self.grid.alphas.len() < 2 {
            return Err(CaseError::invalid(
                "grid",
                "at least 2 frequencies and 2 alphas are needed to interpolate bursts",
            ));
        }
        positive_list(&self.tows.speeds, "tows.speeds", "tow speeds > 0 in m/s")?;
        if self.tows.speeds.len() < 2 {
            return Err(CaseError::invalid(
                "tows.speeds",
                "at least 2 speeds are needed for a glide-drag curve",
            ));
        }
        let positive = |v: f64, field: &str, what: &str| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(CaseError::invalid(
                    field,
                    format!("{v} is not allowed; expected {what}"),
                ))
            }
        };
        positive(self.tows.travel, "tows.travel", "a distance > 0 in L")?;
        positive(
            self.burst.max_cycles,
            "burst.max_cycles",
            "a number of cycles > 0",
        )?;
        positive(
            self.burst.terminal_tolerance,
            "burst.terminal_tolerance",
            "a fraction > 0 (e.g. 0.005)",
        )?;
        if !(self.coast.speed_factor.is_finite() && self.coast.speed_factor > 1.0) {
            return Err(CaseError::invalid(
                "coast.speed_factor",
                format!(
                    "{} is not allowed; expected a factor > 1 (the coast must start above every \
                     burst's terminal speed)",
                    self.coast.speed_factor
                ),
            ));
        }
        positive(self.coast.hold, "coast.hold", "a time > 0 in s")?;
        positive(self.coast.duration, "coast.duration", "a time > 0 in s")?;
        let mut bodies = MeshBodies::default();
        for e in self.entries() {
            let case = match e {
                Entry::Coast => self.coast_case(self.tows.speeds[0]),
                _ => self.case(e),
            };
            case.setup_sharing(&mut bodies).map_err(|err| {
                CaseError::invalid(format!("entry {}", e.name()), err.to_string())
            })?;
        }
        Ok(())
    }

    /// Every entry: the bursts (largest amplitude first, the longest runs), the tows, then the coast.
    pub fn entries(&self) -> Vec<Entry> {
        let mut out = Vec::new();
        for &alpha in self.grid.alphas.iter().rev() {
            for &frequency in self.grid.frequencies.iter().rev() {
                out.push(Entry::Burst { frequency, alpha });
            }
        }
        for (index, &speed) in self.tows.speeds.iter().enumerate() {
            out.push(Entry::Tow { index, speed });
        }
        out.push(Entry::Coast);
        out
    }

    /// The entry called `name`.
    pub fn entry(&self, name: &str) -> Result<Entry> {
        self.entries()
            .into_iter()
            .find(|e| e.name() == name)
            .ok_or_else(|| {
                CaseError::invalid(
                    format!("--case {name}"),
                    "no such entry (entries are burst-f<f>-a<alpha>, tow-<NN>, coast)",
                )
            })
    }

    fn base(&self, kinematics: KinematicsSpec, motion: MotionSpec, run: RunSpec) -> SwimCase {
        SwimCase {
            dimension: self.dimension,
            fish: self.fish.clone(),
            kinematics,
            fluid: self.fluid.clone(),
            window: self.window.clone(),
            numerics: self.numerics.clone(),
            motion,
            run,
            gait: None,
            refinement: self.refinement.clone(),
        }
    }

    fn run_spec(duration: f64, terminal_tolerance: Option<f64>, picture_interval: f64) -> RunSpec {
        RunSpec {
            duration,
            terminal_tolerance,
            checkpoint_interval: (duration / 10.0).max(0.05),
            picture_interval,
            field_times: Vec::new(),
            vorticity_limit: None,
            q_level: None,
            picture_levels: false,
            glide: None,
        }
    }

    fn straight(&self) -> KinematicsSpec {
        KinematicsSpec {
            frequency: self.grid.frequencies[self.grid.frequencies.len() / 2],
            alpha: 0.0,
            wavelength: swimmer::kinematics::DEFAULT_WAVELENGTH,
            start: 0.0,
            stop: None,
            ramp: 0.0,
        }
    }

    /// The swimming case of a burst or tow entry (the coast needs its speed: [`Sweep::coast_case`]).
    pub fn case(&self, entry: Entry) -> SwimCase {
        match entry {
            Entry::Burst { frequency, alpha } => {
                let duration = self.burst.max_cycles / frequency;
                self.base(
                    KinematicsSpec {
                        frequency,
                        alpha,
                        wavelength: swimmer::kinematics::DEFAULT_WAVELENGTH,
                        start: 0.0,
                        stop: None,
                        ramp: 0.0,
                    },
                    MotionSpec::Free,
                    Self::run_spec(
                        duration,
                        Some(self.burst.terminal_tolerance),
                        1.0 / frequency,
                    ),
                )
            }
            Entry::Tow { speed, .. } => {
                let duration = self.tows.travel * self.fish.length / speed;
                self.base(
                    self.straight(),
                    MotionSpec::Tow { speed },
                    Self::run_spec(duration, None, duration / 20.0),
                )
            }
            Entry::Coast => self.coast_case(f64::NAN),
        }
    }

    /// The coast: towed at `speed` (m/s) for `coast.hold`, then released for `coast.duration`, in
    /// the sweep's window with the sides `[coast.window]` gives.
    pub fn coast_case(&self, speed: f64) -> SwimCase {
        let duration = self.coast.hold + self.coast.duration;
        let mut case = self.base(
            self.straight(),
            MotionSpec::Released {
                speed,
                release: self.coast.hold,
            },
            Self::run_spec(duration, None, duration / 40.0),
        );
        if let Some(w) = &self.coast.window {
            case.window = w.over(&self.window);
        }
        case
    }

    /// A closed-loop gait with this sweep's fish, fluid, window and numerics: bursts at (`frequency` Hz,
    /// `alpha`) switched by `gait`, for at most `duration` seconds, pictures every tail beat.
    pub fn gait_case(&self, frequency: f64, alpha: f64, gait: GaitSpec, duration: f64) -> SwimCase {
        let mut case = self.base(
            KinematicsSpec {
                frequency,
                alpha,
                wavelength: swimmer::kinematics::DEFAULT_WAVELENGTH,
                start: 0.0,
                stop: None,
                ramp: 0.0,
            },
            MotionSpec::Free,
            Self::run_spec(duration, None, 1.0 / frequency),
        );
        case.gait = Some(gait);
        case
    }

    /// SHA-256 (hex) of the sweep's content (not its formatting or comments; a mesh by its file's bytes,
    /// not its path): a database folder is only continued, or merged, by the sweep that started it.
    pub fn hash(&self) -> Result<String> {
        let mut plain = self.clone();
        let mesh = plain.fish.mesh.take().map(|path| file_sha256(&path));
        let mut canonical =
            toml::to_string(&plain).map_err(|e| CaseError::invalid("sweep", e.to_string()))?;
        if let Some(m) = mesh {
            canonical += &format!("|mesh {m}");
        }
        let d = Sha256::digest(canonical.as_bytes());
        Ok(d.iter().map(|b| format!("{b:02x}")).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CI: &str = include_str!("../../../examples/sweep-ci.toml");

    #[test]
    fn the_coast_takes_its_own_window_sides_and_the_other_entries_keep_the_sweeps() {
        let plain = Sweep::parse(CI).unwrap();
        let text = format!("{CI}\n[coast.window]\nahead = 2.0\nhalf_height = 1.5\n");
        let sweep = Sweep::parse(&text).unwrap();
        let coast = sweep.coast_case(0.1).window;
        let own = &plain.window;
        assert_eq!(
            (coast.ahead, coast.behind, coast.half_height),
            (2.0, own.behind, 1.5)
        );
        assert_eq!(coast.cells_per_length, own.cells_per_length);
        for e in sweep.entries().into_iter().filter(|e| *e != Entry::Coast) {
            let w = sweep.case(e).window;
            assert_eq!((w.ahead, w.half_height), (own.ahead, own.half_height));
        }
        assert_ne!(sweep.hash().unwrap(), plain.hash().unwrap());
        let coast = plain.coast_case(0.1).window;
        assert_eq!(
            (coast.ahead, coast.half_height),
            (own.ahead, own.half_height)
        );
    }
}
