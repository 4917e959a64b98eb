//! A fish swimming freely (3 degrees of freedom in the horizontal plane: surge, sway and yaw) in a
//! window that follows it, in 2D or 3D ([`Swimmer<2>`] or [`Swimmer<3>`]). In 3D the fish is held
//! in heave, pitch and roll; the forces and moments that hold it are reported.
//!
//! The flow is solved in a frame translating along x with velocity `V_f(t)`: before every step the
//! whole flow is shifted by the change of `V_f` (an exact Galilean change of frame, see
//! [`flow::Simulation::shift_frame`]), so the window keeps the fish near its starting place while the
//! wake leaves through the convective outflow behind it. Nothing fictitious is left: pressures and
//! stresses are frame-independent and velocities are reported in the lab (`frame + V_f`).
//!
//! The rigid motion of a free fish comes from momentum conservation with the fluid under its mask
//! (see `flow::rigid`); its pose advances by second-order Adams–Bashforth from the lab velocities of
//! the last two steps, and the body is rebuilt at the new pose and time before each step.

use flow::forces::surface_elements;
use flow::refine::Hierarchy;
use flow::{Boundaries, FlowSettings, Freedom, Grid, Inflow, Side, Simulation};

use crate::error::{SwimmerError, require};
use crate::fish::{Deformation, Fish, FishShape, MaterialPoint, Pose};
use crate::kinematics::Envelope;

/// Fluid properties (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Kinematic viscosity ν, m²/s.
    pub viscosity: f64,
}

impl Fluid {
    /// Water at about 20 °C: ρ = 1000 kg/m³, ν = 1.0e-6 m²/s.
    pub fn water() -> Self {
        Self {
            density: 1000.0,
            viscosity: 1.0e-6,
        }
    }
}

/// The box that follows the fish, in body lengths from the snout, and its resolution. The straight
/// starting body lies along +x from its snout at x = 0 and swims towards −x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Cells per body length (L/h).
    pub cells_per_length: usize,
    /// Clear water in front of the snout, body lengths.
    pub ahead: f64,
    /// Clear water behind the tail, body lengths (the wake leaves through this end).
    pub behind: f64,
    /// Half the lateral extent of the box (along y, across the fish), body lengths (the fish lies
    /// on its centre line).
    pub half_height: f64,
    /// Half the vertical extent of the box (along z) in 3D, body lengths (the fish swims in its
    /// middle plane); not used in 2D.
    pub half_depth: f64,
    /// Refined levels around the fish, if any (the cells above are the base level's).
    pub refinement: Option<WindowRefinement>,
}

/// Refined levels that hold the swimming fish: each of cells half the size of the one below, the
/// finest around the region the fish occupies in the window (the straight body's length and the
/// sway of its tail, widened by `margin`), every level `band` of its own cells wider than the one
/// it holds. The boxes follow the fish: they are placed again around its pose whenever its region
/// with half the margin leaves the region they were placed around.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowRefinement {
    /// Levels above the window's cells, 1 to 6; the finest has `2^levels` times the cells per length.
    pub levels: usize,
    /// Cells of each level around the next finer one (the finest: around the region).
    pub band: usize,
    /// Water around the fish's region held by the finest level, body lengths.
    pub margin: f64,
}

impl Window {
    /// Cells per body length on the finest level (on the fish).
    pub fn finest_cells_per_length(&self) -> usize {
        self.cells_per_length << self.refinement.map_or(0, |r| r.levels)
    }
}

/// Numerical settings of the flow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Numerics {
    /// Convective Courant number, in (0, 1].
    pub cfl: f64,
    /// BDIM kernel half-width, cells.
    pub kernel_width: f64,
    /// Pressure tolerance on max|∇·u| h / U.
    pub pressure_tolerance: f64,
    /// What a step does when a pressure solve stops above the tolerance (fail, or go on and
    /// count it in [`Sample::unconverged`]).
    pub on_unconverged: flow::Unconverged,
}

/// The swimming cases' numerics: a small Courant number, since the fish's speed converges slowly in
/// Δt (docs/VALIDATION.md: 4 % below the Δt → 0 value at 0.125, 19 % at 0.25, 44 % at 0.5), a BDIM
/// half-width of one cell (the thin body keeps a solid core), tolerance 1e-4, and a step that fails
/// on an unconverged pressure solve.
impl Default for Numerics {
    fn default() -> Self {
        Self {
            cfl: 0.125,
            kernel_width: 1.0,
            pressure_tolerance: 1e-4,
            on_unconverged: flow::Unconverged::Fail,
        }
    }
}

/// How the body moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Free swimming, starting at rest.
    Free,
    /// Held at a constant forward speed (m/s) for the whole run: the steady-glide drag of a straight body.
    Tow {
        /// Forward speed, m/s.
        speed: f64,
    },
    /// Held at `speed` (m/s) until `release` (s), then free: a coast released at a given speed.
    Released {
        /// Forward speed while held, m/s.
        speed: f64,
        /// Release time, s.
        release: f64,
    },
}

/// Everything a swimming run needs.
#[derive(Clone, Debug, PartialEq)]
pub struct SwimSetup {
    /// The fish: profile, undulation (with its burst envelope), length, outline resolution.
    pub shape: FishShape,
    /// The water.
    pub fluid: Fluid,
    /// The box and its resolution.
    pub window: Window,
    /// Numerical settings.
    pub numerics: Numerics,
    /// Free, towed or released.
    pub motion: Motion,
}

/// Fewest cells across the body's thickest section the solver accepts: the BDIM band (two kernel
/// half-widths) must leave a solid core.
const MIN_CELLS_ACROSS: f64 = 4.0;

/// Least clear water above and below a 3D fish's tallest section, body lengths.
const MIN_CLEARANCE_3D: f64 = 0.1;

/// How fast the window recentres on the fish when it drifts from its starting place, seconds.
const RECENTRE_TIME: f64 = 0.1;

impl SwimSetup {
    /// Checks the set-up: positive sizes, a box that holds the swimming fish, a grid fine enough to
    /// resolve the body's thickness.
    pub fn validate(&self) -> Result<(), SwimmerError> {
        self.shape.validate()?;
        let f = &self.fluid;
        require(
            f.density > 0.0 && f.density.is_finite(),
            "fluid.density",
            "a density > 0 in kg/m³",
            f.density,
        )?;
        require(
            f.viscosity > 0.0 && f.viscosity.is_finite(),
            "fluid.viscosity",
            "a kinematic viscosity > 0 in m²/s",
            f.viscosity,
        )?;
        let w = &self.window;
        require(
            w.ahead.is_finite() && w.ahead >= 0.5,
            "window.ahead",
            "a finite length of at least 0.5 body lengths of water ahead of the snout",
            w.ahead,
        )?;
        require(
            w.behind.is_finite() && w.behind >= 0.5,
            "window.behind",
            "a finite length of at least 0.5 body lengths of water behind the tail",
            w.behind,
        )?;
        let sway = self.sway();
        require(
            w.half_height.is_finite() && w.half_height >= sway + 0.25,
            "window.half_height",
            &format!(
                "a finite half-height of at least {:.3} body lengths (half the tail amplitude, the body's half-width and 0.25 L of water)",
                sway + 0.25
            ),
            w.half_height,
        )?;
        let thickness = match (self.shape.height, &self.shape.mesh) {
            (Some(h), _) => 2.0 * self.shape.profile.max_half_width().min(h.max_half_height),
            (None, Some(_)) => {
                2.0 * self
                    .shape
                    .max_half_width()
                    .min(self.shape.max_half_height())
            }
            (None, None) => 2.0 * self.shape.profile.max_half_width(),
        };
        if let Some(r) = w.refinement {
            require(
                (1..=6).contains(&r.levels),
                "refinement.levels",
                "1 to 6 refined levels",
                r.levels as f64,
            )?;
            let least = self.numerics.kernel_width.ceil() + 2.0;
            require(
                r.band as f64 >= least,
                "refinement.band",
                &format!("at least {least} cells (the blending kernel's width and two cells)"),
                r.band as f64,
            )?;
            require(
                r.margin.is_finite() && r.margin >= 0.0,
                "refinement.margin",
                "a finite margin ≥ 0 body lengths",
                r.margin,
            )?;
        }
        let across = thickness * w.finest_cells_per_length() as f64;
        let refine = 1usize << w.refinement.map_or(0, |r| r.levels);
        let needed = (MIN_CELLS_ACROSS / thickness / refine as f64).ceil();
        require(
            across >= MIN_CELLS_ACROSS,
            "window.cells_per_length",
            &format!(
                "at least {needed} cells per body length (the thickest section's smaller axis must span {MIN_CELLS_ACROSS} cells of the finest level)"
            ),
            w.cells_per_length as f64,
        )?;
        if self.shape.dimension() == 3 {
            let least = self.shape.max_half_height() + MIN_CLEARANCE_3D;
            require(
                w.half_depth.is_finite() && w.half_depth >= least,
                "window.half_depth",
                &format!(
                    "a finite half-depth of at least {least:.3} body lengths (the tallest section's semi-axis and {MIN_CLEARANCE_3D} L of water)"
                ),
                w.half_depth,
            )?;
        }
        match self.motion {
            Motion::Free => Ok(()),
            Motion::Tow { speed } => require(
                speed > 0.0 && speed.is_finite(),
                "motion.speed",
                "a tow speed > 0 in m/s",
                speed,
            ),
            Motion::Released { speed, release } => {
                require(
                    speed > 0.0 && speed.is_finite(),
                    "motion.speed",
                    "a release speed > 0 in m/s",
                    speed,
                )?;
                require(
                    release >= 0.0 && release.is_finite(),
                    "motion.release",
                    "a release time ≥ 0 in s",
                    release,
                )
            }
        }
    }

    /// A velocity scale for the solver's tolerances and first step: the fastest of the tail's
    /// lateral speed, the tow speed and one body length per second (m/s).
    pub fn velocity_scale(&self) -> f64 {
        let u = &self.shape.undulation;
        let tail = std::f64::consts::PI * u.frequency * u.tail_amplitude() * self.shape.length;
        let tow = match self.motion {
            Motion::Free => 0.0,
            Motion::Tow { speed } | Motion::Released { speed, .. } => speed,
        };
        tail.max(tow).max(self.shape.length)
    }

    /// How far the swimming body reaches across its axis, body lengths: half the tail's
    /// peak-to-peak excursion and the largest half-width (the tail amplitude is solved for, so
    /// a run keeps this).
    fn sway(&self) -> f64 {
        0.5 * self.shape.undulation.tail_amplitude() + self.shape.max_half_width()
    }

    /// The levels on `base`: the refined boxes around the fish at `pose` (its centroid `centroid` m
    /// behind the snout, its [`SwimSetup::sway`] `sway`) with the window's margin, or `base` alone
    /// without refinement; boxes the window cannot hold are [`SwimmerError::BoxesOutsideWindow`]
    /// at time `time` (s).
    fn boxes_around<const D: usize>(
        &self,
        base: Grid<D>,
        pose: Pose,
        centroid: f64,
        sway: f64,
        time: f64,
    ) -> Result<Hierarchy<D>, SwimmerError> {
        Ok(match self.window.refinement {
            None => Hierarchy::new(base, &[])?,
            Some(r) => {
                let (lo, hi) = self.refined_region::<D>(pose, centroid, sway, r.margin);
                let l = self.shape.length;
                Hierarchy::around(base, r.levels, lo, hi, r.band).map_err(|e| {
                    SwimmerError::BoxesOutsideWindow {
                        time,
                        x: pose.centre[0] / l,
                        y: pose.centre[1] / l,
                        heading: pose.heading,
                        reason: e.to_string(),
                    }
                })?
            }
        })
    }

    /// The window region the finest refined level holds (m, frame coordinates) for the fish at
    /// `pose` whose centroid lies `centroid` (m) behind its snout: the straight body's axis from
    /// snout to tail, widened across it by `sway` (body lengths, [`SwimSetup::sway`]), and all
    /// round by `margin` body lengths; vertically the tallest section's semi-axis and the margin.
    fn refined_region<const D: usize>(
        &self,
        pose: Pose,
        centroid: f64,
        sway: f64,
        margin: f64,
    ) -> ([f64; D], [f64; D]) {
        let l = self.shape.length;
        let (sin, cos) = pose.heading.sin_cos();
        let forward = [-cos, -sin];
        let snout = [0, 1].map(|d| pose.centre[d] + centroid * forward[d]);
        let tail = [0, 1].map(|d| snout[d] - l * forward[d]);
        let across = [sin.abs(), cos.abs()];
        let z = (self.shape.max_half_height() + margin) * l;
        let half = [0, 1].map(|d| (margin + sway * across[d]) * l);
        let lo = [
            snout[0].min(tail[0]) - half[0],
            snout[1].min(tail[1]) - half[1],
            -z,
        ];
        let hi = [
            snout[0].max(tail[0]) + half[0],
            snout[1].max(tail[1]) + half[1],
            z,
        ];
        (
            std::array::from_fn(|d| lo[d]),
            std::array::from_fn(|d| hi[d]),
        )
    }
}

/// What the fish and the flow did in one step (SI, lab frame). Forces are in N per metre of depth
/// in 2D and in N in 3D; likewise powers (W/m, W), energies (J/m, J) and the wetted size (the
/// perimeter in m, the area in m²). The units written below are the 2D ones.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub time: f64,
    /// Lab position of the centroid, m.
    pub position: [f64; 2],
    /// Heading of the snout-to-tail axis from +x, rad.
    pub heading: f64,
    /// Forward speed (along the snout direction), m/s.
    pub speed: f64,
    /// Lab velocity of the centroid, m/s.
    pub velocity: [f64; 2],
    /// Angular velocity, rad/s.
    pub angular_velocity: f64,
    /// Pressure thrust and drag (sums of the forward and backward element forces), N/m.
    pub pressure_thrust: f64,
    /// Pressure drag, N/m (positive).
    pub pressure_drag: f64,
    /// Shear (viscous) thrust, N/m.
    pub shear_thrust: f64,
    /// Shear drag, N/m (positive).
    pub shear_drag: f64,
    /// Total hydrodynamic force on the body, N/m (lab axes).
    pub force: [f64; 2],
    /// Power the body delivers to the fluid, P_hydro = −∮ t·u dS, W/m.
    pub hydro_power: f64,
    /// Rate of change of the body's kinetic energy, P_body = ∫ ρ a·u dV, W/m.
    pub body_power: f64,
    /// Kinetic energy of the body, J/m.
    pub body_energy: f64,
    /// Energy spent so far, E = ∫ (P_hydro + P_body) dt (trapezoid rule on the actual steps), J/m.
    pub energy: f64,
    /// The same energy from the balance E = ∫ P_hydro dt + ΔKE (the body's kinetic energy change
    /// since the start, exact for the quadrature): it differs from [`Sample::energy`] by the
    /// integration error of P_body alone, J/m.
    pub energy_balance: f64,
    /// Distance travelled by the centroid so far, m.
    pub distance: f64,
    /// Wetted size of the body: its perimeter (2D, m) or its surface area (3D, m²).
    pub wetted: f64,
    /// Vertical force holding a 3D fish in its plane (heave), N; 0 in 2D.
    pub held_force: f64,
    /// Moments about the centre of mass holding a 3D fish level, about x (roll) and y (pitch), N·m;
    /// 0 in 2D.
    pub held_moment: [f64; 2],
    /// Pressure-solver V-cycles of the two stages.
    pub cycles: [usize; 2],
    /// How many of the step's two pressure solves stopped above the tolerance (only non-zero when
    /// [`Numerics::on_unconverged`] lets the run go on).
    pub unconverged: usize,
}

impl Sample {
    /// Total thrust, N/m.
    pub fn thrust(&self) -> f64 {
        self.pressure_thrust + self.shear_thrust
    }
    /// Total drag, N/m (positive).
    pub fn drag(&self) -> f64 {
        self.pressure_drag + self.shear_drag
    }
    /// Power the fish spends, P = P_hydro + P_body, W/m.
    pub fn power(&self) -> f64 {
        self.hydro_power + self.body_power
    }
}

/// The state of a swimming run in `D` dimensions: the flow, the fish and the moving frame.
pub struct Swimmer<const D: usize = 2> {
    setup: SwimSetup,
    sim: Simulation<D>,
    /// The wetted size (perimeter or area) of the straight body, used in 3D.
    wetted: f64,
    /// Pose in frame coordinates.
    pose: Pose,
    /// Where the window keeps the centroid (frame x), m.
    home: f64,
    /// How far the centroid lies behind the snout along the straight body, m.
    centroid: f64,
    /// How far the body reaches across its axis ([`SwimSetup::sway`]), body lengths.
    sway: f64,
    /// The pose the refined boxes were last placed around (frame coordinates).
    anchor: Pose,
    /// Times the refined boxes moved.
    regrids: u64,
    /// Lab x of the frame origin, m.
    frame_position: f64,
    /// Lab x-velocity of the frame, m/s.
    frame_velocity: f64,
    /// Lab velocity and angular velocity now, one and two steps before.
    velocity: [[f64; 2]; 3],
    angular: [f64; 3],
    /// The last step and the one before it, s (0 where there was none).
    steps: [f64; 2],
    free: bool,
    last: Sample,
}

/// The part of a swimming run's state outside the flow fields, for checkpoints.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwimState {
    /// Pose in frame coordinates (centre m, heading rad).
    pub pose: Pose,
    /// The pose the refined boxes were last placed around (the initial pose without refinement).
    pub anchor: Pose,
    /// Times the refined boxes moved.
    pub regrids: u64,
    /// Lab x of the frame origin, m.
    pub frame_position: f64,
    /// Lab x-velocity of the frame, m/s.
    pub frame_velocity: f64,
    /// Lab velocity now, one and two steps before, m/s.
    pub velocity: [[f64; 2]; 3],
    /// Angular velocity now, one and two steps before, rad/s.
    pub angular: [f64; 3],
    /// The last step and the one before it, s (0 where there was none).
    pub steps: [f64; 2],
    /// Whether the body is free.
    pub free: bool,
    /// The last sample (its energy and distance carry on).
    pub last: Sample,
}

/// The `D`-vector whose first two entries are `v` (the horizontal plane) and the rest zero.
fn lift<const D: usize>(v: [f64; 2]) -> [f64; D] {
    std::array::from_fn(|d| if d < 2 { v[d] } else { 0.0 })
}

impl<const D: usize> Swimmer<D>
where
    Fish: flow::Body<D>,
{
    /// Builds the flow at rest (or, for a tow, in a frame moving with the body) with the fish in it.
    /// The shape's dimension must be `D` (a height for 3D, none for 2D).
    pub fn new(setup: SwimSetup) -> Result<Self, SwimmerError> {
        setup.validate()?;
        require(
            setup.shape.dimension() == D,
            "dimension",
            "the dimension of the fish's shape (3 with a height profile, 2 without)",
            D as f64,
        )?;
        let l = setup.shape.length;
        let w = &setup.window;
        let h = l / w.cells_per_length as f64;
        let cells = |lengths: f64| (lengths * w.cells_per_length as f64).round() as usize;
        // Across the fish and up, a whole number of cells on each side of its plane: a face lies
        // on y = 0 and z = 0, so the straight body is discretised symmetrically whatever the
        // half-height and half-depth.
        let n = [
            cells(w.ahead + 1.0 + w.behind),
            2 * cells(w.half_height),
            2 * cells(w.half_depth),
        ];
        let low = [
            -w.ahead * l,
            -((n[1] / 2) as f64) * h,
            -((n[2] / 2) as f64) * h,
        ];
        let grid = Grid::new(
            std::array::from_fn(|d| n[d]),
            h,
            std::array::from_fn(|d| low[d]),
        )?;
        let bc = Boundaries {
            sides: std::array::from_fn(|d| {
                if d == 0 {
                    [
                        Side::Inflow(Inflow::Uniform { velocity: [0.0; D] }),
                        Side::Outflow,
                    ]
                } else {
                    [Side::Slip, Side::Slip]
                }
            }),
        };
        let scale = setup.velocity_scale();
        let finest = l / w.finest_cells_per_length() as f64;
        let mut settings = FlowSettings::new(setup.fluid.viscosity, scale, finest);
        settings.density = setup.fluid.density;
        settings.cfl = setup.numerics.cfl;
        settings.kernel_width = setup.numerics.kernel_width;
        settings.pressure_tolerance = setup.numerics.pressure_tolerance;
        settings.on_unconverged = setup.numerics.on_unconverged;
        // The snout at the frame's origin: the window's `ahead` lies upstream of it.
        let c0 = setup.shape.at(0.0).centroid_from_snout();
        let pose = Pose {
            centre: c0,
            heading: 0.0,
        };
        let sway = setup.sway();
        let hierarchy = setup.boxes_around(grid, pose, c0[0], sway, 0.0)?;
        let fish = Fish::new(&setup.shape, pose, 0.0);
        let deformation = fish.deformation().clone();
        let wetted = setup
            .shape
            .wetted_area()
            .unwrap_or_else(|| perimeter(deformation.outline()));
        let mut sim = Simulation::refined(hierarchy, bc, settings, vec![Box::new(fish)], true)?;
        let free = matches!(setup.motion, Motion::Free);
        let mut frame_velocity = 0.0;
        match setup.motion {
            Motion::Free => sim.set_free_with(0, Freedom::Planar)?,
            Motion::Tow { speed } | Motion::Released { speed, .. } => {
                frame_velocity = -speed;
                sim.shift_frame(lift([frame_velocity, 0.0]))?;
                // The water now streams past at the tow speed: the first step obeys its CFL limit.
                sim.refresh_step()?;
            }
        }
        let v0 = [frame_velocity, 0.0];
        let mut me = Self {
            setup,
            sim,
            wetted,
            pose,
            home: pose.centre[0],
            centroid: c0[0],
            sway,
            anchor: pose,
            regrids: 0,
            frame_position: 0.0,
            frame_velocity,
            velocity: [v0; 3],
            angular: [0.0; 3],
            steps: [0.0; 2],
            free,
            last: Sample::default(),
        };
        me.last = me.measure(0.0, 0.0, [0, 0], &deformation);
        Ok(me)
    }

    /// Advances one time step and returns what happened in it.
    pub fn step(&mut self) -> Result<Sample, SwimmerError> {
        let dt = self.sim.next_step();
        let t0 = self.sim.time();
        if let Motion::Released { release, .. } = self.setup.motion
            && !self.free
            && t0 >= release
        {
            self.sim.set_free_with(0, Freedom::Planar)?;
            self.free = true;
        }
        if self.free {
            let target = self.velocity[0][0] + (self.pose.centre[0] - self.home) / RECENTRE_TIME;
            self.sim
                .shift_frame(lift([target - self.frame_velocity, 0.0]))?;
            self.frame_velocity = target;
            let [now, before, _] = self.velocity;
            let (a, b) = adams_bashforth(dt, self.steps[0]);
            for d in 0..2 {
                let lab = a * now[d] + b * before[d];
                let frame = if d == 0 {
                    lab - self.frame_velocity
                } else {
                    lab
                };
                self.pose.centre[d] += dt * frame;
            }
            self.pose.heading += dt * (a * self.angular[0] + b * self.angular[1]);
        }
        self.frame_position += dt * self.frame_velocity;
        let t1 = t0 + dt;
        let fish = Fish::new(&self.setup.shape, self.pose, t1);
        let deformation = fish.deformation().clone();
        self.sim.replace_body(0, Box::new(fish))?;
        self.follow_with_boxes()?;
        let stats = self.sim.step()?;
        let (v, w) = match self.sim.rigid_velocity(0) {
            Some(r) if self.free => (
                [r.linear[0] + self.frame_velocity, r.linear[1]],
                r.angular[2],
            ),
            _ => ([self.frame_velocity, 0.0], 0.0),
        };
        self.velocity = [v, self.velocity[0], self.velocity[1]];
        self.angular = [w, self.angular[0], self.angular[1]];
        self.steps = [dt, self.steps[0]];
        let cycles = [stats.pressure[0].cycles, stats.pressure[1].cycles];
        let mut sample = self.measure(dt, t1, cycles, &deformation);
        sample.unconverged = stats.unconverged();
        self.last = sample;
        Ok(sample)
    }

    /// Moves the refined boxes onto the fish once it has left the middle of the region they were
    /// placed around: when the region at its pose with half the margin no longer lies inside the
    /// region at the anchor pose with the whole margin, the boxes are placed around the pose now.
    fn follow_with_boxes(&mut self) -> Result<(), SwimmerError> {
        let Some(r) = self.setup.window.refinement else {
            return Ok(());
        };
        let (c, sway) = (self.centroid, self.sway);
        let (lo, hi) = self
            .setup
            .refined_region::<D>(self.pose, c, sway, 0.5 * r.margin);
        let (held_lo, held_hi) = self
            .setup
            .refined_region::<D>(self.anchor, c, sway, r.margin);
        if (0..D).all(|d| lo[d] >= held_lo[d] && hi[d] <= held_hi[d]) {
            return Ok(());
        }
        self.anchor = self.pose;
        self.regrids += 1;
        let base = self.sim.hierarchy().grid(0).clone();
        let boxes =
            self.setup
                .boxes_around(base, self.pose, self.centroid, self.sway, self.sim.time())?;
        Ok(self.sim.regrid(boxes)?)
    }

    /// Measures forces, powers and energies at the current time `t` (`dt` is the step just taken,
    /// 0 at the start), with the body's deformation at `t` as the fish was built with it.
    fn measure(&self, dt: f64, t: f64, cycles: [usize; 2], deformation: &Deformation) -> Sample {
        let rho = self.setup.fluid.density;
        let pose = self.pose;
        let (sin, cos) = pose.heading.sin_cos();
        let forward = [-cos, -sin];
        let frame: [f64; D] = lift([self.frame_velocity, 0.0]);
        let mut s = Sample {
            time: t,
            position: [pose.centre[0] + self.frame_position, pose.centre[1]],
            heading: pose.heading,
            velocity: self.velocity[0],
            speed: dot(self.velocity[0], forward),
            angular_velocity: self.angular[0],
            cycles,
            ..Sample::default()
        };
        for e in surface_elements(&self.sim, 0) {
            let split = |f: [f64; D]| {
                let c = dot([f[0], f[1]], forward);
                (c.max(0.0), (-c).max(0.0))
            };
            let (tp, dp) = split(e.pressure);
            let (tv, dv) = split(e.viscous);
            s.pressure_thrust += tp;
            s.pressure_drag += dp;
            s.shear_thrust += tv;
            s.shear_drag += dv;
            let f: [f64; D] = std::array::from_fn(|d| e.pressure[d] + e.viscous[d]);
            s.force[0] += f[0];
            s.force[1] += f[1];
            let u: [f64; D] = std::array::from_fn(|d| e.velocity[d] + frame[d]);
            s.hydro_power -= (0..D).map(|d| f[d] * u[d]).sum::<f64>();
            if D == 3 {
                let r = [
                    e.position[0] - pose.centre[0],
                    e.position[1] - pose.centre[1],
                    e.position[2],
                ];
                s.held_force += f[2];
                s.held_moment[0] += r[1] * f[2] - r[2] * f[1];
                s.held_moment[1] += r[2] * f[0] - r[0] * f[2];
            }
        }
        s.wetted = if D == 3 {
            self.wetted
        } else {
            perimeter(deformation.outline())
        };
        let points = deformation.material_points(3);
        let [v0, v1, v2] = self.velocity;
        let acc = [0, 1].map(|d| rate([v0[d], v1[d], v2[d]], self.steps));
        let spin_rate = rate(self.angular, self.steps);
        let (ke, power) = body_energetics(
            &points,
            pose,
            self.velocity[0],
            self.angular[0],
            acc,
            spin_rate,
        );
        s.body_energy = rho * ke;
        s.body_power = rho * power;
        let prev = &self.last;
        s.energy = prev.energy + 0.5 * dt * (prev.power() + s.power());
        s.energy_balance = if dt > 0.0 {
            prev.energy_balance
                + 0.5 * dt * (prev.hydro_power + s.hydro_power)
                + (s.body_energy - prev.body_energy)
        } else {
            0.0
        };
        let step = [
            s.position[0] - prev.position[0],
            s.position[1] - prev.position[1],
        ];
        s.distance = prev.distance
            + if dt > 0.0 {
                step[0].hypot(step[1])
            } else {
                0.0
            };
        s
    }

    /// Replaces the undulation's envelope from now on (a closed-loop gait's switch). The body's shape
    /// and its rates at the current time must not change, so the fish already in the flow stays
    /// valid: switch off at or after the end of the rise, on when the body is straight.
    pub fn set_envelope(&mut self, envelope: Envelope) -> Result<(), SwimmerError> {
        envelope.validate()?;
        self.setup.shape.undulation.envelope = envelope;
        Ok(())
    }

    /// Times the refined boxes moved with the fish so far.
    pub fn regrids(&self) -> u64 {
        self.regrids
    }
    /// The last sample.
    pub fn last(&self) -> Sample {
        self.last
    }
    /// The set-up.
    pub fn setup(&self) -> &SwimSetup {
        &self.setup
    }
    /// The flow.
    pub fn simulation(&self) -> &Simulation<D> {
        &self.sim
    }
    /// Lab x of the window's origin, m (add it to frame positions to get lab positions).
    pub fn frame_position(&self) -> f64 {
        self.frame_position
    }
    /// Body mass (neutrally buoyant: ρ times the body's measure): kg per metre of depth in 2D, kg
    /// in 3D.
    pub fn mass(&self) -> f64 {
        self.setup.fluid.density * self.setup.shape.at(0.0).measure()
    }

    /// The state outside the flow fields.
    pub fn state(&self) -> SwimState {
        SwimState {
            pose: self.pose,
            anchor: self.anchor,
            regrids: self.regrids,
            frame_position: self.frame_position,
            frame_velocity: self.frame_velocity,
            velocity: self.velocity,
            angular: self.angular,
            steps: self.steps,
            free: self.free,
            last: self.last,
        }
    }

    /// Restores a saved run: the state outside the flow and the flow fields (velocity in the
    /// frame, kinematic pressure, time, steps, next step); the fish is rebuilt at its pose.
    pub fn restore(&mut self, state: SwimState, fields: FlowFields<D>) -> Result<(), SwimmerError> {
        self.sim
            .shift_frame(lift([state.frame_velocity - self.frame_velocity, 0.0]))?;
        if state.free && !self.free {
            self.sim.set_free_with(0, Freedom::Planar)?;
        }
        self.pose = state.pose;
        self.frame_position = state.frame_position;
        self.frame_velocity = state.frame_velocity;
        self.velocity = state.velocity;
        self.angular = state.angular;
        self.steps = state.steps;
        self.free = state.free;
        self.last = state.last;
        self.anchor = state.anchor;
        self.regrids = state.regrids;
        let fish = Fish::new(&self.setup.shape, self.pose, fields.time);
        self.sim.replace_body(0, Box::new(fish))?;
        let base = self.sim.hierarchy().grid(0).clone();
        let boxes =
            self.setup
                .boxes_around(base, self.anchor, self.centroid, self.sway, fields.time)?;
        self.sim.regrid(boxes)?;
        self.sim.restore(
            fields.velocity,
            fields.pressure,
            fields.time,
            fields.steps,
            fields.dt,
        )?;
        Ok(())
    }
}

/// The flow fields of a checkpoint in `D` dimensions.
pub struct FlowFields<const D: usize = 2> {
    /// Velocity components in the window's frame (every level's padded arrays, packed as
    /// [`flow::Simulation::packed_fields`] gives them), m/s.
    pub velocity: [Vec<f64>; D],
    /// Kinematic pressure (packed the same way), m²/s².
    pub pressure: Vec<f64>,
    /// Time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Next time step, s.
    pub dt: f64,
}

/// The weights `(a, b)` of second-order Adams–Bashforth on steps of varying size: over a step `dt`
/// after a step `previous`, `∫ v dt ≈ dt (a vₙ + b vₙ₋₁)` from the line through the last two values
/// (`a = 1 + r/2`, `b = −r/2`, `r = dt/previous`); forward Euler when there is no previous step.
fn adams_bashforth(dt: f64, previous: f64) -> (f64, f64) {
    if previous > 0.0 {
        let r = dt / previous;
        (1.0 + 0.5 * r, -0.5 * r)
    } else {
        (1.0, 0.0)
    }
}

/// The rate of change now of a quantity with values `[now, one step before, two steps before]`
/// over the steps `[last, the one before]`: the slope at the newest point of the parabola through
/// the three (second order on steps of varying size), the backward difference when only two values
/// exist yet, 0 at the start.
fn rate(values: [f64; 3], steps: [f64; 2]) -> f64 {
    let [f0, f1, f2] = values;
    let [h1, h2] = steps;
    if h1 > 0.0 && h2 > 0.0 {
        let s = h1 + h2;
        f0 * (2.0 * h1 + h2) / (h1 * s) - f1 * s / (h1 * h2) + f2 * h1 / (h2 * s)
    } else if h1 > 0.0 {
        (f0 - f1) / h1
    } else {
        0.0
    }
}

/// Kinetic energy ∫ ½|u|² dm₀ and power ∫ a·u dm₀ of the body per unit density, from its material
/// points (relative to the centroid, kinematic frame) with their rest measures m₀ as masses (so the
/// power is the exact rate of the energy), under the rigid motion: lab velocity
/// u = U + Ω × r + R v and acceleration a = dU/dt + dΩ/dt × r − Ω² r + 2 Ω × R v + R a_def.
fn body_energetics(
    points: &[MaterialPoint],
    pose: Pose,
    velocity: [f64; 2],
    spin: f64,
    acceleration: [f64; 2],
    spin_rate: f64,
) -> (f64, f64) {
    let (mut ke, mut power) = (0.0, 0.0);
    let perp = |v: [f64; 2]| [-v[1], v[0]];
    for p in points {
        let r = pose.rotate(p.position);
        let v = pose.rotate(p.velocity);
        let a_def = pose.rotate(p.acceleration);
        let (pr, pv) = (perp(r), perp(v));
        let u = [
            velocity[0] + spin * pr[0] + v[0],
            velocity[1] + spin * pr[1] + v[1],
        ];
        let a: [f64; 2] = std::array::from_fn(|d| {
            acceleration[d] + spin_rate * pr[d] - spin * spin * r[d] + 2.0 * spin * pv[d] + a_def[d]
        });
        ke += 0.5 * p.rest_measure * dot(u, u);
        power += p.rest_measure * dot(a, u);
    }
    (ke, power)
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Length of a closed polygon, m.
fn perimeter(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Profile, Undulation};
    use std::f64::consts::PI;

    /// A free 2 cm fish in a window of ±`half_height` L at 26 cells/L with one refined level and
    /// a margin of 0.05 L.
    fn refined_swimmer(half_height: f64) -> Swimmer<2> {
        try_refined_swimmer(half_height).unwrap()
    }

    fn try_refined_swimmer(half_height: f64) -> Result<Swimmer<2>, SwimmerError> {
        let shape = FishShape::new(
            Profile::carangiform(),
            Undulation::continuous(10.0, 0.11).unwrap(),
            0.02,
            64,
        )
        .unwrap();
        Swimmer::<2>::new(SwimSetup {
            shape,
            fluid: Fluid::water(),
            window: Window {
                cells_per_length: 26,
                ahead: 1.0,
                behind: 1.0,
                half_height,
                half_depth: 0.0,
                refinement: Some(WindowRefinement {
                    levels: 1,
                    band: 8,
                    margin: 0.05,
                }),
            },
            numerics: Numerics::default(),
            motion: Motion::Free,
        })
    }

    #[test]
    fn a_window_too_narrow_for_the_starting_fishs_boxes_is_named() {
        // Wide enough for the fish (half its sway and 0.25 L of water) but not for the refined
        // box, its band and the base cells that must stay clear of the sides.
        let e = try_refined_swimmer(0.4).err().unwrap();
        assert!(matches!(e, SwimmerError::BoxesOutsideWindow { .. }), "{e}");
        assert!(e.to_string().starts_with("window: at t = 0.0000 s"), "{e}");
    }

    #[test]
    fn the_boxes_move_with_a_fish_that_drifts_and_a_drift_the_window_cannot_follow_is_named() {
        let l = 0.02;
        let mut s = refined_swimmer(0.75);
        let first = s.sim.hierarchy().grid(1).clone();
        // Within half the margin: the boxes stay.
        s.pose.centre[1] += 0.02 * l;
        s.follow_with_boxes().unwrap();
        assert_eq!(s.regrids(), 0);
        // Beyond it: the boxes are placed around the fish again, the finest box shifted with it.
        s.pose.centre[1] += 0.1 * l;
        s.follow_with_boxes().unwrap();
        assert_eq!(s.regrids(), 1);
        let moved = s.sim.hierarchy().grid(1);
        let shift = moved.origin[1] - first.origin[1];
        assert!(
            (shift - 0.12 * l).abs() <= 2.0 * s.sim.hierarchy().grid(0).h,
            "{shift} m"
        );
        assert_eq!(moved.n, first.n);
        // A turn widens the region across the window.
        s.pose.heading = 0.3;
        s.follow_with_boxes().unwrap();
        assert_eq!(s.regrids(), 2);
        assert!(s.sim.hierarchy().grid(1).n[1] > first.n[1]);
        // Out towards the window's side: refused, naming the window.
        s.pose.centre[1] = 0.5 * l;
        let e = s.follow_with_boxes().unwrap_err();
        assert!(matches!(e, SwimmerError::BoxesOutsideWindow { .. }), "{e}");
        assert!(e.to_string().starts_with("window: at t = 0.0000 s"), "{e}");
    }

    /// ∫ P_body dt and the body's ΔKE over one tail beat of an undulating fish whose rigid motion is
    /// prescribed (a surge from rest, a sway and a yaw oscillation), sampled on steps that vary
    /// around `dt` as a swimming run's do: the heading advanced by [`adams_bashforth`] and the rigid
    /// accelerations from [`rate`] on the sampled velocities, as [`Swimmer`] does.
    fn power_integral_and_energy_change(dt: f64) -> (f64, f64) {
        let f = 10.0;
        let shape = FishShape::new(
            Profile::carangiform(),
            Undulation::continuous(f, 0.11).unwrap(),
            0.02,
            64,
        )
        .unwrap();
        let w = 2.0 * PI * f;
        let velocity = |t: f64| [-0.06 * (1.0 - (-t / 0.03).exp()), 0.004 * (w * t).sin()];
        let spin = |t: f64| 1.5 * (w * t).cos();
        let (mut t, mut k) = (0.0, 0);
        let mut pose = Pose {
            centre: [0.0; 2],
            heading: 0.1,
        };
        let mut v = [velocity(0.0); 3];
        let mut om = [spin(0.0); 3];
        let mut steps = [0.0; 2];
        let energetics = |t: f64, pose: Pose, v: &[[f64; 2]; 3], om: [f64; 3], steps| {
            let acc = [0, 1].map(|d| rate([v[0][d], v[1][d], v[2][d]], steps));
            let points = shape.at(t).material_points(3);
            body_energetics(&points, pose, v[0], om[0], acc, rate(om, steps))
        };
        let (ke0, mut p_prev) = energetics(t, pose, &v, om, steps);
        let (mut ke, mut integral) = (ke0, 0.0);
        let end = 1.0 / f;
        while t < end {
            let h = (dt * (1.0 + 0.3 * (k as f64 * 0.7).sin())).min(end - t);
            let (a, b) = adams_bashforth(h, steps[0]);
            pose.heading += h * (a * om[0] + b * om[1]);
            t += h;
            k += 1;
            v = [velocity(t), v[0], v[1]];
            om = [spin(t), om[0], om[1]];
            steps = [h, steps[0]];
            let (e, p) = energetics(t, pose, &v, om, steps);
            integral += 0.5 * h * (p_prev + p);
            (ke, p_prev) = (e, p);
        }
        (integral, ke - ke0)
    }

    #[test]
    fn the_body_power_integrates_to_the_kinetic_energy_change_at_second_order() {
        let errors: Vec<f64> = [4e-4, 2e-4, 1e-4]
            .iter()
            .map(|&dt| {
                let (work, gain) = power_integral_and_energy_change(dt);
                (work - gain).abs() / gain.abs()
            })
            .collect();
        for pair in errors.windows(2) {
            assert!(
                pair[1] < pair[0] / 3.0,
                "halving the step must cut the mismatch about fourfold: {errors:?}"
            );
        }
        assert!(errors[2] < 1e-4, "relative mismatch {errors:?}");
    }

    #[test]
    fn adams_bashforth_weights_integrate_a_line_exactly_on_uneven_steps() {
        // v(t) = 2 + 3t sampled at t = −0.3 and 0; ∫₀^0.5 v dt = 1 + 0.375.
        let (a, b) = adams_bashforth(0.5, 0.3);
        let integral = 0.5 * (a * 2.0 + b * (2.0 - 0.9));
        assert!((integral - 1.375).abs() < 1e-15);
        assert_eq!(adams_bashforth(0.5, 0.0), (1.0, 0.0));
    }

    #[test]
    fn the_rate_is_exact_for_a_parabola_on_uneven_steps() {
        // f(t) = 1 + 2t − 5t² at t = 0, −0.2, −0.5: f'(0) = 2.
        let f = |t: f64| 1.0 + 2.0 * t - 5.0 * t * t;
        let r = rate([f(0.0), f(-0.2), f(-0.5)], [0.2, 0.3]);
        assert!((r - 2.0).abs() < 1e-12, "{r}");
        assert_eq!(rate([1.0, 0.5, 0.0], [0.5, 0.0]), 1.0);
        assert_eq!(rate([1.0, 0.5, 0.0], [0.0, 0.0]), 0.0);
    }
}
