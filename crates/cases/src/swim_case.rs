//! Case files of swimming runs (a `[fish]` table marks one): the fish, its kinematics, the water,
//! the window that follows it, how it moves and when the run stops. SI units throughout.
//! `dimension = 3` selects the 3D fish (elliptic sections of vertical semi-axis `[fish.height]`).

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;
use swimmer::{
    CaudalFin, Envelope, FishShape, Fluid, GaitController, GaitRule, Height, Motion, Numerics,
    Profile, SpeedEstimate, SwimSetup, Undulation, Window, WindowRefinement,
};

use crate::error::{CaseError, Result};
use crate::flow_case::UnconvergedSpec;
use crate::mesh_file::{MeshBodies, file_sha256};
use crate::toml_text::deserialize;

/// A swimming case as written in TOML.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SwimCase {
    /// 2 (the fish as a slab of unit depth, the default) or 3 (the 3D fish).
    #[serde(default = "default_dimension")]
    pub dimension: usize,
    /// The body.
    pub fish: FishSpec,
    /// Midline kinematics (paper Eq. 1) and the burst envelope.
    pub kinematics: KinematicsSpec,
    /// The water (defaults: ρ = 1000 kg/m³, ν = 1.0e-6 m²/s).
    #[serde(default)]
    pub fluid: FluidSpec,
    /// The box that follows the fish and its resolution.
    pub window: WindowSpec,
    /// Numerical settings.
    #[serde(default)]
    pub numerics: NumericsSpec,
    /// Free, towed or released at a speed.
    #[serde(default)]
    pub motion: MotionSpec,
    /// Duration, stopping rule and output intervals.
    pub run: RunSpec,
    /// A closed-loop burst-and-coast gait: the undulation switches on and off with the fish's speed.
    pub gait: Option<GaitSpec>,
    /// Refined levels around the fish.
    pub refinement: Option<SwimRefinementSpec>,
}

/// `[refinement]` of a swimming case: `levels` boxes of cells half the size of the one below, the
/// finest around the region the fish occupies in the window (its straight length, the tail's
/// sway and half-width, its height) widened by `margin` body lengths.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SwimRefinementSpec {
    /// Refined levels above the window's cells, 1 to 6.
    pub levels: usize,
    /// Cells of each level around the next finer one, at least the kernel width plus two (3 with
    /// the default kernel); 8 by default.
    #[serde(default = "default_band")]
    pub band: usize,
    /// Water around the fish's region on the finest level, body lengths; 0.1 by default.
    #[serde(default = "default_margin")]
    pub margin: f64,
}

fn default_band() -> usize {
    8
}

fn default_margin() -> f64 {
    0.1
}

/// `[gait]`: burst at the kinematics' (f, α) until the speed estimate reaches `upper`, straighten and
/// coast until it falls to `lower`, burst again; the run ends after `bouts` bouts, when the bouts
/// repeat, or at `run.duration`. SI units.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GaitSpec {
    /// Speed that ends a burst, U_U, m/s.
    pub upper: f64,
    /// Speed that ends a coast, U_L, m/s.
    pub lower: f64,
    /// Bouts to swim after the first burst from rest and its coast.
    #[serde(default = "default_bouts")]
    pub bouts: usize,
    /// End earlier once a bout's mean speed changes by less than this fraction from the previous
    /// bout's (e.g. 0.005); absent: swim all the bouts.
    pub repeat_tolerance: Option<f64>,
    /// Duration of the straightening into a coast and of the rise into a burst, s (default: half a
    /// tail beat, 0.5/f).
    pub ramp: Option<f64>,
    /// The speed the switches read: `"period-mean"` (the mean over the last tail beat, the default)
    /// or `"low-pass"` (first order, time constant `time_constant`).
    #[serde(default)]
    pub estimate: EstimateSpec,
    /// Time constant of the `"low-pass"` estimate, s (default: one tail beat, 1/f).
    pub time_constant: Option<f64>,
}

fn default_bouts() -> usize {
    3
}

/// `gait.estimate`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EstimateSpec {
    /// The mean speed over the last tail beat.
    #[default]
    PeriodMean,
    /// A first-order causal low-pass.
    LowPass,
}

/// `[fish]`.
#[derive(Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FishSpec {
    /// Body length L, m.
    pub length: f64,
    /// Midline intervals of the outline.
    #[serde(default = "default_segments")]
    pub segments: usize,
    /// `[fish.height]`: the vertical semi-axis of a 3D fish's elliptic sections (default: the
    /// CubismUP "stefan" height); a 2D fish has none.
    pub height: Option<HeightSpec>,
    /// A 3D fish's straight body as a closed surface in an STL or OBJ file, in place of the
    /// profiled body: +x from the snout to the tail, z up, scaled to `length` (docs/OUTPUTS.md,
    /// "A fish of your own"). A relative path is taken from the case file's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<std::path::PathBuf>,
}

/// Written as the derived form, with `mesh` only when there is one: the case hash is formed from it,
/// and cases without a mesh keep the hash they had before meshes existed.
impl std::fmt::Debug for FishSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("FishSpec");
        d.field("length", &self.length)
            .field("segments", &self.segments)
            .field("height", &self.height);
        if let Some(m) = &self.mesh {
            d.field("mesh", m);
        }
        d.finish()
    }
}

fn default_segments() -> usize {
    128
}

/// The dimension of a case that does not name one.
pub(crate) fn default_dimension() -> usize {
    2
}

/// `[fish.height]`: h(s) = max_half_height · sqrt(1 − ((s − centre)/half_span)²), body lengths, and
/// optionally a caudal fin that makes the tail taller (both `fin_start` and `fin_half_height`).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HeightSpec {
    /// Largest vertical semi-axis, body lengths (default 0.08).
    #[serde(default = "default_max_half_height")]
    pub max_half_height: f64,
    /// Where the body is tallest, body lengths from the snout (default 0.51).
    #[serde(default = "default_height_centre")]
    pub centre: f64,
    /// Half the length of the height ellipse, body lengths (default 0.51).
    #[serde(default = "default_height_centre")]
    pub half_span: f64,
    /// Where a caudal fin begins, body lengths from the snout (no fin by default).
    #[serde(default)]
    pub fin_start: Option<f64>,
    /// The caudal fin's vertical semi-axis at the tail, body lengths (no fin by default).
    #[serde(default)]
    pub fin_half_height: Option<f64>,
}

impl HeightSpec {
    /// The height profile this table describes; a fin needs both of its fields.
    fn height(&self) -> Result<Height> {
        let fin = match (self.fin_start, self.fin_half_height) {
            (Some(start), Some(half_height)) => Some(CaudalFin { start, half_height }),
            (None, None) => None,
            (Some(_), None) => {
                return Err(CaseError::invalid(
                    "height.fin_half_height",
                    "a caudal fin needs its height at the tail as well as fin_start",
                ));
            }
            (None, Some(_)) => {
                return Err(CaseError::invalid(
                    "height.fin_start",
                    "a caudal fin needs where it begins as well as fin_half_height",
                ));
            }
        };
        Ok(Height {
            max_half_height: self.max_half_height,
            centre: self.centre,
            half_span: self.half_span,
            fin,
        })
    }
}

fn default_max_half_height() -> f64 {
    Height::carangiform().max_half_height
}

fn default_height_centre() -> f64 {
    Height::carangiform().centre
}

/// Default half-depth of a 3D fish's window, body lengths: the domain study in
/// docs/VALIDATION.md ("3D fish: window") measures what it leaves.
pub const DEFAULT_HALF_DEPTH: f64 = 0.4;

/// `[kinematics]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KinematicsSpec {
    /// Tail-beat frequency f, Hz.
    pub frequency: f64,
    /// Amplitude factor α of Eq. 1.
    pub alpha: f64,
    /// Body-wave length λ, body lengths.
    #[serde(default = "default_wavelength")]
    pub wavelength: f64,
    /// Time the undulation starts, s.
    #[serde(default)]
    pub start: f64,
    /// Time it stops (the body then coasts straight), s; absent: never.
    pub stop: Option<f64>,
    /// Duration of the switch on and off, s (0: abrupt, as in the paper).
    #[serde(default)]
    pub ramp: f64,
}

fn default_wavelength() -> f64 {
    swimmer::kinematics::DEFAULT_WAVELENGTH
}

/// `[fluid]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Density, kg/m³.
    pub density: f64,
    /// Kinematic viscosity, m²/s.
    pub viscosity: f64,
}

impl Default for FluidSpec {
    fn default() -> Self {
        let w = Fluid::water();
        Self {
            density: w.density,
            viscosity: w.viscosity,
        }
    }
}

/// `[window]`, body lengths.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WindowSpec {
    /// Cells per body length.
    pub cells_per_length: usize,
    /// Water ahead of the snout, L.
    pub ahead: f64,
    /// Water behind the tail, L.
    pub behind: f64,
    /// Half the box's lateral extent (across the fish, along y), L.
    pub half_height: f64,
    /// Half the box's vertical extent (along z) of a 3D fish, L (default 0.4); a 2D fish has none.
    pub half_depth: Option<f64>,
}

/// `[numerics]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Courant number.
    #[serde(default = "default_cfl")]
    pub cfl: f64,
    /// BDIM kernel half-width, cells.
    #[serde(default = "default_kernel")]
    pub kernel_width: f64,
    /// Pressure tolerance on max|∇·u| h / U.
    #[serde(default = "default_tolerance")]
    pub pressure_tolerance: f64,
    /// What a step does when a pressure solve stops above the tolerance: `"error"` (stop the run)
    /// or `"warn"` (go on, warn and count such solves in `samples.csv` and `summary.json`).
    #[serde(default = "default_unconverged")]
    pub pressure_unconverged: UnconvergedSpec,
}

/// Swimming runs default to [`Numerics::default`]'s small Courant number, one-cell kernel and
/// tolerance.
fn default_cfl() -> f64 {
    Numerics::default().cfl
}
fn default_kernel() -> f64 {
    Numerics::default().kernel_width
}
fn default_tolerance() -> f64 {
    Numerics::default().pressure_tolerance
}
fn default_unconverged() -> UnconvergedSpec {
    UnconvergedSpec::Error
}

impl Default for NumericsSpec {
    fn default() -> Self {
        Self {
            cfl: default_cfl(),
            kernel_width: default_kernel(),
            pressure_tolerance: default_tolerance(),
            pressure_unconverged: default_unconverged(),
        }
    }
}

/// `[motion]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase", tag = "kind")]
pub enum MotionSpec {
    /// Free swimming from rest.
    #[default]
    Free,
    /// Towed at `speed` (m/s) all along.
    Tow {
        /// m/s.
        speed: f64,
    },
    /// A tow at each of `speeds` (m/s) in turn, each over `travel` body lengths: the steady-glide
    /// drag curve C_D,glide(U) (`glide.csv`) and its power-law fit. `run.duration` is ignored.
    #[serde(rename = "tow-sweep")]
    TowSweep {
        /// Tow speeds, m/s.
        speeds: Vec<f64>,
        /// Distance of each tow, body lengths.
        travel: f64,
    },
    /// Towed at `speed` (m/s) until `release` (s), then free.
    Released {
        /// m/s.
        speed: f64,
        /// s.
        release: f64,
    },
}

/// `[run]`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Longest simulated time, s.
    pub duration: f64,
    /// Stop earlier once the cycle-averaged speed changes by less than this fraction per cycle
    /// (e.g. 0.005); absent: run the whole duration.
    pub terminal_tolerance: Option<f64>,
    /// Simulated time between checkpoints, s.
    #[serde(default = "default_checkpoint")]
    pub checkpoint_interval: f64,
    /// Simulated time between vorticity pictures (and GIF frames), s.
    #[serde(default = "default_picture")]
    pub picture_interval: f64,
    /// Simulated times of VTK field files, s.
    #[serde(default)]
    pub field_times: Vec<f64>,
    /// Colour limit of the vorticity pictures, 1/s (default 20 f).
    pub vorticity_limit: Option<f64>,
    /// The Q-criterion level of a 3D run's vortex-core views (`vortex-cores/t-*.png` at the field
    /// times), 1/s² (default (vorticity_limit / 8)², the Q of solid rotation at a quarter of the
    /// limit's vorticity).
    pub q_level: Option<f64>,
    /// Outline every refined level's box in the vorticity pictures and the GIF (default false).
    #[serde(default)]
    pub picture_levels: bool,
    /// A `glide.csv` written by a tow sweep (relative to the case file): adds the drag
    /// amplification β = C_D / C_D,glide(U) to the outputs.
    pub glide: Option<std::path::PathBuf>,
}

fn default_checkpoint() -> f64 {
    0.25
}
fn default_picture() -> f64 {
    0.02
}

impl SwimCase {
    /// Whether case text is a swimming case (it has a `[fish]` table).
    pub fn is_swimming(text: &str) -> bool {
        text.parse::<toml::Table>()
            .map(|t| t.contains_key("fish"))
            .unwrap_or(false)
    }

    /// Reads and validates a swimming case; errors are one line naming the field.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|error| CaseError::Read {
            path: path.to_path_buf(),
            what: "case",
            error,
        })?;
        Self::parse_in(&text, path.parent()).map_err(|e| e.in_file(path))
    }

    /// Parses and validates case text (a relative `fish.mesh` is taken from the working folder).
    pub fn parse(text: &str) -> Result<Self> {
        Self::parse_in(text, None)
    }

    /// [`SwimCase::parse`] with a relative `fish.mesh` taken from `folder` (the case file's).
    fn parse_in(text: &str, folder: Option<&Path>) -> Result<Self> {
        let mut case: SwimCase = deserialize(text)?;
        if let (Some(folder), Some(mesh)) = (folder, &mut case.fish.mesh)
            && mesh.is_relative()
        {
            *mesh = folder.join(&*mesh);
        }
        case.setup()?;
        case.check_run()?;
        Ok(case)
    }

    fn check_run(&self) -> Result<()> {
        let r = &self.run;
        let positive = |v: f64, field: &str, what: &str| -> Result<()> {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(CaseError::invalid(
                    field,
                    format!("{v} is not allowed; expected {what}"),
                ))
            }
        };
        positive(r.duration, "run.duration", "a duration > 0 in s")?;
        positive(
            r.checkpoint_interval,
            "run.checkpoint_interval",
            "an interval > 0 in s",
        )?;
        positive(
            r.picture_interval,
            "run.picture_interval",
            "an interval > 0 in s",
        )?;
        if let Some(t) = r.terminal_tolerance {
            positive(t, "run.terminal_tolerance", "a fraction > 0 (e.g. 0.005)")?;
        }
        if let MotionSpec::TowSweep { speeds, travel } = &self.motion {
            positive(*travel, "motion.travel", "a distance > 0 in body lengths")?;
            if speeds.is_empty() {
                return Err(CaseError::invalid(
                    "motion.speeds",
                    "an empty list is not allowed; expected tow speeds > 0 in m/s",
                ));
            }
            for (k, &v) in speeds.iter().enumerate() {
                positive(v, &format!("motion.speeds[{k}]"), "a tow speed > 0 in m/s")?;
            }
        }
        if let Some(v) = r.vorticity_limit {
            positive(v, "run.vorticity_limit", "a vorticity > 0 in 1/s")?;
        }
        if let Some(v) = r.q_level {
            positive(v, "run.q_level", "a Q-criterion level > 0 in 1/s²")?;
        }
        for (k, &t) in r.field_times.iter().enumerate() {
            if !(t.is_finite() && t >= 0.0) {
                return Err(CaseError::invalid(
                    format!("run.field_times[{k}]"),
                    format!("{t} is not allowed; expected a time ≥ 0 in s"),
                ));
            }
        }
        if let Some(stop) = self.kinematics.stop
            && !stop.is_finite()
        {
            return Err(CaseError::invalid(
                "kinematics.stop",
                format!(
                    "{stop} is not allowed; expected a finite time in s (leave it out for an undulation that never stops)"
                ),
            ));
        }
        Ok(())
    }

    /// The closed-loop gait's controller, starting from rest at t = 0, when the case has a `[gait]`.
    pub fn controller(&self) -> Result<Option<GaitController>> {
        let Some(g) = &self.gait else {
            return Ok(None);
        };
        let k = &self.kinematics;
        if k.start != 0.0 || k.stop.is_some() || k.ramp != 0.0 {
            return Err(CaseError::invalid(
                "gait",
                "the gait switches the undulation itself; leave kinematics.start, kinematics.stop and kinematics.ramp out",
            ));
        }
        if !matches!(self.motion, MotionSpec::Free) {
            return Err(CaseError::invalid(
                "gait",
                "a closed-loop gait needs a free fish; leave [motion] out or give kind = \"free\"",
            ));
        }
        if g.time_constant.is_some() && g.estimate != EstimateSpec::LowPass {
            return Err(CaseError::invalid(
                "gait.time_constant",
                "is read by estimate = \"low-pass\" only",
            ));
        }
        let period = 1.0 / k.frequency;
        let rule = GaitRule {
            upper: g.upper,
            lower: g.lower,
            period,
            ramp: g.ramp.unwrap_or(0.5 * period),
            bouts: g.bouts,
            repeat_tolerance: g.repeat_tolerance,
            estimate: match g.estimate {
                EstimateSpec::PeriodMean => SpeedEstimate::PeriodMean,
                EstimateSpec::LowPass => SpeedEstimate::LowPass {
                    tau: g.time_constant.unwrap_or(period),
                },
            },
        };
        Ok(Some(GaitController::new(rule, 0.0)?))
    }

    /// The library set-up; its errors name the case field.
    pub fn setup(&self) -> Result<SwimSetup> {
        self.setup_sharing(&mut MeshBodies::default())
    }

    /// [`SwimCase::setup`] taking its mesh body from `bodies` (built there on first use).
    pub fn setup_sharing(&self, bodies: &mut MeshBodies) -> Result<SwimSetup> {
        let k = &self.kinematics;
        let envelope = if let Some(control) = self.controller()? {
            control.envelope()
        } else if k.start == 0.0 && k.stop.is_none() && k.ramp == 0.0 {
            Envelope::Always
        } else {
            Envelope::Burst {
                start: k.start,
                stop: k.stop.unwrap_or(f64::INFINITY),
                ramp: k.ramp,
            }
        };
        let undulation = Undulation::new(k.frequency, k.alpha, k.wavelength, envelope)?;
        let mut shape = FishShape::new(
            Profile::carangiform(),
            undulation,
            self.fish.length,
            self.fish.segments,
        )?;
        let w = &self.window;
        let mut half_depth = 0.0;
        match self.dimension {
            2 => {
                let only_3d = |field: &str| {
                    CaseError::invalid(
                        field,
                        "only a 3D fish has it; set dimension = 3 or remove the field",
                    )
                };
                if self.fish.height.is_some() {
                    return Err(only_3d("fish.height"));
                }
                if self.fish.mesh.is_some() {
                    return Err(only_3d("fish.mesh"));
                }
                if w.half_depth.is_some() {
                    return Err(only_3d("window.half_depth"));
                }
            }
            3 => {
                shape = match (&self.fish.mesh, &self.fish.height) {
                    (Some(_), Some(_)) => {
                        return Err(CaseError::invalid(
                            "fish.height",
                            "a fish with a mesh takes its sections from the mesh; remove [fish.height] or fish.mesh",
                        ));
                    }
                    (Some(file), None) => shape.with_mesh_body(bodies.body(
                        file,
                        self.fish.length,
                        self.fish.segments,
                    )?)?,
                    (None, Some(h)) => shape.with_height(h.height()?)?,
                    (None, None) => shape.with_height(Height::carangiform())?,
                };
                half_depth = w.half_depth.unwrap_or(DEFAULT_HALF_DEPTH);
            }
            d => {
                return Err(CaseError::invalid(
                    "dimension",
                    format!("{d} is not allowed; expected 2 or 3"),
                ));
            }
        }
        let n = &self.numerics;
        let setup = SwimSetup {
            shape,
            fluid: Fluid {
                density: self.fluid.density,
                viscosity: self.fluid.viscosity,
            },
            window: Window {
                cells_per_length: w.cells_per_length,
                ahead: w.ahead,
                behind: w.behind,
                half_height: w.half_height,
                half_depth,
                refinement: self.refinement.as_ref().map(|r| WindowRefinement {
                    levels: r.levels,
                    band: r.band,
                    margin: r.margin,
                }),
            },
            numerics: Numerics {
                cfl: n.cfl,
                kernel_width: n.kernel_width,
                pressure_tolerance: n.pressure_tolerance,
                on_unconverged: n.pressure_unconverged.into(),
            },
            motion: match self.motion {
                MotionSpec::Free => Motion::Free,
                MotionSpec::Tow { speed } => Motion::Tow { speed },
                MotionSpec::TowSweep { ref speeds, .. } => Motion::Tow {
                    speed: speeds.first().copied().unwrap_or(0.0),
                },
                MotionSpec::Released { speed, release } => Motion::Released { speed, release },
            },
        };
        setup.validate()?;
        Ok(setup)
    }

    /// The same case towed at `speed` over `travel` body lengths (one run of a tow sweep).
    pub fn tow_at(&self, speed: f64, travel: f64) -> Self {
        let mut c = self.clone();
        c.motion = MotionSpec::Tow { speed };
        c.run.duration = travel * self.fish.length / speed;
        c
    }

    /// SHA-256 (hex) of everything that determines the flow (not the output intervals), so a
    /// checkpoint is only resumed by the case that wrote it.
    ///
    /// A mesh enters by its file's bytes, not its path, so a case moved with its mesh keeps its hash.
    pub fn hash(&self) -> String {
        let mut fish = self.fish.clone();
        let mesh = fish.mesh.take().map(|path| file_sha256(&path));
        let mut physics = format!(
            "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
            fish, self.kinematics, self.fluid, self.window, self.numerics, self.motion
        );
        if let Some(m) = mesh {
            physics += &format!("|mesh {m}");
        }
        // Only a gait case carries its gait, and only a 3D case its dimension.
        if let Some(g) = &self.gait {
            physics += &format!("|{g:?}");
        }
        if self.dimension != 2 {
            physics += &format!("|dimension {}", self.dimension);
        }
        if let Some(r) = &self.refinement {
            physics += &format!("|{r:?}");
        }
        let d = Sha256::digest(physics.as_bytes());
        d.iter().map(|b| format!("{b:02x}")).collect()
    }
}
