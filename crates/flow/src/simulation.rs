//! A flow with its immersed bodies, advanced by a second-order predictor–corrector step.
//!
//! Each step (Heun's method with a projection in both stages, BDIM in both):
//! 1. `u¹ = P[ B(uⁿ + Δt R(uⁿ)) ]`
//! 2. `uⁿ⁺¹ = P[ ½ (u¹ + B(uⁿ + Δt R(u¹))) ]`
//!
//! where `R` is convection + diffusion, `B` the BDIM blend with the bodies measured at `tⁿ⁺¹`, and
//! `P` the projection onto discretely divergence-free fields through `∇·(μ₀∇p) = ∇·u*/Δt`.
//!
//! A free body (see [`Simulation::set_free`]) gets its rigid velocity in each stage from the momentum
//! of the fluid under its mask (see [`crate::rigid`]); the velocity it reports for the step is the
//! one of the final, projected field.

use crate::bdim::{BodyFace, Immersed};
use crate::body::Body;
use crate::boundary::{Boundaries, Inflow, OutflowStart, Side};
use crate::error::FlowError;
use crate::grid::Grid;
use crate::kernels::{at, par_fill, par_max};
use crate::momentum::{Output, rate_at, rhs, update_range};
use crate::multigrid::{Poisson, SolveStats};
use crate::refine::levels::{self, LevelVelocity, Transfers};
use crate::refine::{CompositePoisson, Hierarchy, regrid};
use crate::rigid::{Freedom, MomentumSystem, RigidVelocity, blend_of_rigid};

/// Default BDIM kernel half-width (cells): wide enough for a smooth blend, narrow enough to keep
/// the body sharp.
pub const KERNEL_WIDTH: f64 = 2.0;

/// Physical and numerical settings of a flow.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowSettings {
    /// Kinematic viscosity (length²/time).
    pub nu: f64,
    /// Fluid density (mass/length^D); pressure and forces are reported times this.
    pub density: f64,
    /// Convective Courant number `Δt Σ|u_d|/h`, in (0, 1].
    pub cfl: f64,
    /// Fraction of the explicit viscous limit `h²/(2Dν)`, in (0, 1].
    pub viscous_limit: f64,
    /// Largest time step (time units); also the first step when the fluid starts at rest.
    pub dt_max: f64,
    /// Pressure solve tolerance on the dimensionless divergence `max|∇·u| h / U`.
    pub pressure_tolerance: f64,
    /// BDIM kernel half-width in cells.
    pub kernel_width: f64,
    /// Velocity scale `U` of the problem (velocity units), for tolerances and divergence checks.
    pub velocity_scale: f64,
    /// What a step does when a pressure solve stops at its V-cycle cap above the tolerance.
    pub on_unconverged: Unconverged,
}

/// What a step does with a pressure solve that stopped at its V-cycle cap
/// ([`crate::multigrid::Poisson::max_cycles`]) with the divergence still above the tolerance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Unconverged {
    /// The step fails with [`FlowError::Unconverged`]: no result rests on an unconverged pressure.
    #[default]
    Fail,
    /// The step goes on; [`StepStats::unconverged`] counts such solves so the caller can report
    /// them.
    Warn,
}

impl FlowSettings {
    /// Settings with the usual numerical defaults for viscosity `nu` and velocity scale `u`, on cells of
    /// size `h`: CFL 0.5, viscous limit 0.5, tolerance 1e-4, kernel half-width 2 cells, and a step
    /// that fails on an unconverged pressure solve.
    pub fn new(nu: f64, u: f64, h: f64) -> Self {
        Self {
            nu,
            density: 1.0,
            cfl: 0.5,
            viscous_limit: 0.5,
            dt_max: 0.5 * h / u,
            pressure_tolerance: 1e-4,
            kernel_width: KERNEL_WIDTH,
            velocity_scale: u,
            on_unconverged: Unconverged::Fail,
        }
    }

    /// Fails with [`FlowError::Unconverged`] when a solve (`stats`) of `stage` of `step` stopped
    /// above its tolerance and these settings do not allow going on; `scale` turns its residual
    /// into the dimensionless divergence `max|∇·u| h / U`.
    pub(crate) fn check_solve(
        &self,
        step: u64,
        time: f64,
        stage: usize,
        stats: SolveStats,
        scale: f64,
    ) -> Result<(), FlowError> {
        if stats.converged || self.on_unconverged == Unconverged::Warn {
            return Ok(());
        }
        Err(FlowError::Unconverged {
            step,
            time,
            stage,
            cycles: stats.cycles,
            divergence: stats.residual / scale,
            tolerance: self.pressure_tolerance,
        })
    }

    pub(crate) fn validate(&self) -> Result<(), FlowError> {
        let check = |ok: bool, field: &str, allowed: &str, v: f64| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(FlowError::invalid(field, allowed, v))
            }
        };
        check(
            self.nu >= 0.0,
            "fluid.viscosity",
            "a viscosity ≥ 0",
            self.nu,
        )?;
        check(
            self.density > 0.0,
            "fluid.density",
            "a density > 0",
            self.density,
        )?;
        check(
            self.cfl > 0.0 && self.cfl <= 1.0,
            "numerics.cfl",
            "a Courant number in (0, 1]",
            self.cfl,
        )?;
        check(
            self.viscous_limit > 0.0 && self.viscous_limit <= 1.0,
            "numerics.viscous_limit",
            "a fraction of the viscous limit in (0, 1]",
            self.viscous_limit,
        )?;
        check(
            self.dt_max > 0.0,
            "numerics.dt_max",
            "a time step > 0",
            self.dt_max,
        )?;
        check(
            self.pressure_tolerance > 0.0 && self.pressure_tolerance < 1.0,
            "numerics.pressure_tolerance",
            "a tolerance in (0, 1)",
            self.pressure_tolerance,
        )?;
        check(
            (0.5..=4.0).contains(&self.kernel_width),
            "numerics.kernel_width",
            "a half-width between 0.5 and 4 cells",
            self.kernel_width,
        )?;
        check(
            self.velocity_scale > 0.0,
            "numerics.velocity_scale",
            "a velocity scale > 0",
            self.velocity_scale,
        )
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Time step taken.
    pub dt: f64,
    /// Pressure solves of the two stages.
    pub pressure: [SolveStats; 2],
}

impl StepStats {
    /// How many of the step's two pressure solves stopped above their tolerance (0 unless the
    /// settings allow it, [`Unconverged::Warn`]).
    pub fn unconverged(&self) -> usize {
        self.pressure.iter().filter(|s| !s.converged).count()
    }
}

/// The pressure solver: the uniform multigrid for a single level, the composite-grid solver for
/// refined levels.
enum Pressure<const D: usize> {
    Uniform(Poisson<D>),
    Composite(Box<CompositePoisson<D>>),
}

/// The state of a flow and its bodies, on one uniform grid or a stack of nested refined levels
/// ([`Hierarchy`]) whose finest level holds the bodies.
pub struct Simulation<const D: usize> {
    hierarchy: Hierarchy<D>,
    /// The levels' parent stencils for their ghost and box faces.
    transfers: Transfers<D>,
    /// The finest level's grid, where the bodies, their blend and their forces live.
    grid: Grid<D>,
    bc: Boundaries<D>,
    /// The sides a refined level's kernels see: none periodic, so its box faces are not advanced.
    inner: Boundaries<D>,
    settings: FlowSettings,
    bodies: Vec<Box<dyn Body<D>>>,
    immersed: Option<Immersed<D>>,
    moving: bool,
    free: Vec<Option<Freedom>>,
    rigid: Vec<Option<RigidVelocity<D>>>,
    pressure: Pressure<D>,
    /// Whether the pressure operator's face coefficients hold bodies' fluid fractions (`Some(true)`),
    /// only the plain ones (`Some(false)`), or are not set yet (`None`, a new operator).
    overridden: Option<bool>,
    /// Velocity of every level, coarsest first, and the step's starting copy.
    u: LevelVelocity<D>,
    u0: LevelVelocity<D>,
    p: Vec<Vec<f64>>,
    source: Vec<Vec<f64>>,
    time: f64,
    dt: f64,
    steps: u64,
    last: StepStats,
}

impl<const D: usize> Simulation<D> {
    /// Builds a flow at rest at t = 0 on one uniform grid; bodies must lie inside the box, and the
    /// grid must fit in the memory the machine has available ([`crate::memory`]), which is checked
    /// before anything is allocated.
    pub fn new(
        grid: Grid<D>,
        bc: Boundaries<D>,
        settings: FlowSettings,
        bodies: Vec<Box<dyn Body<D>>>,
        moving: bool,
    ) -> Result<Self, FlowError> {
        Self::refined(Hierarchy::new(grid, &[])?, bc, settings, bodies, moving)
    }

    /// [`Simulation::new`] on the levels of `hierarchy`, the base level bounded by `bc`: the bodies
    /// must lie inside the finest level's box, clear of its sides by the kernel half-width and two
    /// cells, and their forces, blend and free coupling are those of the finest level.
    pub fn refined(
        hierarchy: Hierarchy<D>,
        bc: Boundaries<D>,
        settings: FlowSettings,
        bodies: Vec<Box<dyn Body<D>>>,
        moving: bool,
    ) -> Result<Self, FlowError> {
        settings.validate()?;
        bc.validate()?;
        let base = hierarchy.grid(0);
        if let Some(&m) = base.n.iter().find(|&&m| m < 4) {
            return Err(FlowError::invalid(
                "grid.cells",
                "at least 4 cells per direction",
                m as f64,
            ));
        }
        let levels = hierarchy.levels();
        let needed: f64 = (0..levels)
            .map(|l| crate::memory::simulation_bytes(hierarchy.grid(l)))
            .sum();
        if let Some(available) = crate::memory::available_bytes()
            && needed > available
        {
            const GIB: f64 = (1u64 << 30) as f64;
            return Err(FlowError::OutOfMemory {
                cells: format!("{:?}", base.n),
                needed_gib: needed / GIB,
                available_gib: available / GIB,
            });
        }
        let grid = hierarchy.grid(levels - 1).clone();
        let periodic = std::array::from_fn(|d| bc.is_periodic(d));
        let pressure = if levels == 1 {
            Pressure::Uniform(Poisson::new(base, periodic))
        } else {
            Pressure::Composite(Box::new(CompositePoisson::new(hierarchy.clone(), periodic)))
        };
        let fields: LevelVelocity<D> = (0..levels)
            .map(|l| std::array::from_fn(|_| hierarchy.grid(l).zeros()))
            .collect();
        let scalars: Vec<Vec<f64>> = (0..levels).map(|l| hierarchy.grid(l).zeros()).collect();
        let mut sim = Self {
            u: fields.clone(),
            u0: fields,
            p: scalars.clone(),
            source: scalars,
            dt: settings.dt_max,
            transfers: Transfers::new(&hierarchy),
            hierarchy,
            grid,
            bc,
            inner: Boundaries {
                sides: [[Side::Slip; 2]; D],
            },
            settings,
            free: vec![None; bodies.len()],
            rigid: vec![None; bodies.len()],
            bodies,
            immersed: None,
            moving,
            pressure,
            overridden: None,
            time: 0.0,
            steps: 0,
            last: StepStats::default(),
        };
        sim.check_inside(0.0)?;
        sim.measure(0.0)?;
        sim.synchronise();
        // The first step within the bodies' own speed too (the fluid is what the caller sets next).
        sim.dt = sim.next_dt()?;
        Ok(sim)
    }

    /// Index of the finest level.
    fn top(&self) -> usize {
        self.u.len() - 1
    }

    /// The sides level `l`'s kernels see: the domain's for the base level, closed ones for a
    /// refined level (its box faces advance with [`levels::advance_box_faces`]).
    fn sides(&self, l: usize) -> &Boundaries<D> {
        if l == 0 { &self.bc } else { &self.inner }
    }

    /// Sets the velocity of every level from `f(component, position)` (e.g. an initial condition),
    /// brings the levels into agreement and re-imposes the boundary conditions; the field is not
    /// projected.
    pub fn set_velocity(&mut self, f: impl Fn(usize, [f64; D]) -> f64 + Sync) {
        for l in 0..self.u.len() {
            let g = self.hierarchy.grid(l);
            for a in 0..D {
                let (lo, mut hi) = g.interior();
                hi[a] += 1;
                par_fill(g, &mut self.u[l][a], lo, hi, |i| {
                    f(a, g.face(a, g.unflat(i)))
                });
            }
        }
        self.synchronise();
        self.dt = self.next_dt().unwrap_or(self.settings.dt_max);
    }

    /// Projects the current velocity onto divergence-free fields (e.g. an initial condition that is
    /// not); the pressure of that projection is discarded. A free body keeps the momentum under its
    /// mask, so this is its release from the given velocity (it shares the momentum with its
    /// added mass). Fails like a step on a solve that misses its tolerance.
    pub fn project_velocity(&mut self) -> Result<(), FlowError> {
        let dt = self.dt;
        let stats = self.project(dt);
        self.check_solve(1, stats, dt)?;
        for p in &mut self.p {
            p.iter_mut().for_each(|v| *v = 0.0);
        }
        let u = &self.u[self.top()];
        self.rigid = self.couple_free_bodies(self.time, |a, _, j| u[a][j]);
        self.dt = self.next_dt().unwrap_or(self.settings.dt_max);
        Ok(())
    }

    /// Fails unless every body lies inside the domain (or the finest refined box, clear of its
    /// sides by two more cells) at time `t`.
    fn check_inside(&self, t: f64) -> Result<(), FlowError> {
        let mut clear = self.settings.kernel_width * self.grid.h;
        let region = if self.top() == 0 {
            "domain"
        } else {
            clear += 2.0 * self.grid.h;
            "finest refined box"
        };
        bodies_inside(&self.grid, &self.bodies, t, clear, self.steps, region)
    }

    /// Measures the bodies at time `t` (the BDIM faces and the Poisson coefficients); fails if one
    /// is no longer inside the domain.
    fn measure(&mut self, t: f64) -> Result<(), FlowError> {
        if self.bodies.is_empty() {
            return Ok(());
        }
        self.check_inside(t)?;
        let eps = self.settings.kernel_width * self.grid.h;
        let im = Immersed::measure(&self.grid, &self.bodies, t, eps);
        // A free body is one fluid with its surroundings in the projection: the pressure acts
        // inside it too, so the next stage's momentum under its mask carries the full pressure
        // impulse (Gazzola et al. 2011).
        let free = &self.free;
        let overrides = |d: usize| {
            im.faces[d]
                .iter()
                .filter(|f| free[f.body].is_none())
                .map(|f| (f.index, f.mu0))
        };
        // Only free bodies (a swimming fish): the plain coefficients, once, not a pass over the
        // whole grid every step.
        let any = (0..D).any(|d| overrides(d).next().is_some());
        if any || self.overridden != Some(false) {
            match &mut self.pressure {
                Pressure::Uniform(poisson) => poisson.set_coefficients(overrides),
                Pressure::Composite(poisson) => poisson.set_coefficients(overrides),
            }
            self.overridden = Some(any);
        }
        self.immersed = Some(im);
        Ok(())
    }

    /// Fills the base level's sides from the boundary conditions.
    fn fill_base(&mut self) {
        let g = self.hierarchy.grid(0);
        for a in 0..D {
            self.bc.fill_velocity(g, a, &mut self.u[0][a]);
        }
    }

    /// Brings the levels into agreement: the parent faces under every box from the fine faces
    /// (finest first), then the base level's sides and every refined level's ghost faces
    /// (coarsest first). On a single level, the boundary conditions.
    fn synchronise(&mut self) {
        levels::restrict_velocity(&self.hierarchy, &mut self.u);
        self.fill_base();
        levels::fill_ghost_velocity(&self.transfers, &mut self.u);
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<StepStats, FlowError> {
        let dt = self.dt;
        let t1 = self.time + dt;
        if self.moving {
            self.measure(t1)?;
        }
        // The field the step starts from becomes u⁰ by a swap, not a copy: the predictor rewrites
        // every advanced face of u and the boundary conditions and level transfers the rest.
        std::mem::swap(&mut self.u, &mut self.u0);
        let start = self.bc.outflow_start(self.hierarchy.grid(0), &self.u0[0]);
        let boxes = levels::all_box_values(&self.hierarchy, &self.transfers, &self.u0);
        // Predictor: u = u⁰ + Δt R(u⁰), written as the rate is formed.
        self.advance_levels(dt, false);
        levels::advance_box_faces(
            &self.hierarchy,
            &self.transfers,
            &boxes,
            Some(&self.u0),
            &mut self.u,
        );
        self.blend_predictor(dt, &start);
        let s1 = self.project(dt);
        self.check_solve(1, s1, dt)?;
        // Corrector: u = ½(u¹ + B(u⁰ + Δt R(u¹))), the average written over u⁰ as the rate is
        // formed (nothing reads u⁰ after it: the blend's share, the outflow's starting values and
        // the box faces' starting values are taken first).
        let blend = self.corrector_blend(dt);
        self.advance_levels(dt, true);
        std::mem::swap(&mut self.u, &mut self.u0);
        levels::advance_box_faces(&self.hierarchy, &self.transfers, &boxes, None, &mut self.u);
        if let Some(im) = &self.immersed {
            let top = self.u.len() - 1;
            for (a, increments) in blend.iter().enumerate() {
                for (face, inc) in im.faces[a].iter().zip(increments) {
                    self.u[top][a][face.index] += inc;
                }
            }
        }
        self.finish_stage(dt, &start);
        let s2 = self.project(0.5 * dt);
        self.check_solve(2, s2, 0.5 * dt)?;
        // The velocity each free body leaves the step with is the momentum under its mask after the
        // projection, which is what carries the pressure impulse of the step.
        let u = &self.u[self.top()];
        self.rigid = self.couple_free_bodies(t1, |a, _, j| u[a][j]);
        self.time = t1;
        self.steps += 1;
        self.last = StepStats {
            dt,
            pressure: [s1, s2],
        };
        self.dt = self.next_dt()?;
        Ok(self.last)
    }

    /// One stage's momentum update of every level with the parent faces refluxed: the predictor
    /// `u = u⁰ + Δt R(u⁰)`, or the `corrector`'s average `u⁰ = ½(u + u⁰ + Δt R(u))` written over
    /// u⁰.
    fn advance_levels(&mut self, dt: f64, corrector: bool) {
        let nu = self.settings.nu;
        for l in 0..self.u.len() {
            let (g, bc) = (
                self.hierarchy.grid(l),
                if l == 0 { &self.bc } else { &self.inner },
            );
            if corrector {
                let average = Output::AverageInPlace { dt };
                rhs(g, bc, nu, &self.u[l], average, &mut self.u0[l]);
            } else {
                let step = Output::Step {
                    base: &self.u0[l],
                    dt,
                };
                rhs(g, bc, nu, &self.u0[l], step, &mut self.u[l]);
            }
        }
        if corrector {
            levels::reflux(&self.hierarchy, nu, 0.5 * dt, &self.u, &mut self.u0);
        } else {
            levels::reflux(&self.hierarchy, nu, dt, &self.u0, &mut self.u);
        }
    }

    /// `u ← B(u)` on the finest level for the predicted velocity in `u`, then boundaries and level
    /// transfers (`start`: the outflow's starting values).
    fn blend_predictor(&mut self, dt: f64, start: &OutflowStart) {
        if let Some(im) = &self.immersed {
            let top = self.top();
            let u = &self.u[top];
            let pred = self.predictions(im, |a, j| u[a][j]);
            let g = &self.grid;
            let rigid =
                self.couple_free_bodies(self.time + dt, |a, k, j| pred[a].near(im, g, a, k, j));
            for a in 0..D {
                for (k, face) in im.faces[a].iter().enumerate() {
                    let blended =
                        blended_face(face, a, g, |j| pred[a].near(im, g, a, k, j), &rigid);
                    self.u[top][a][face.index] = blended;
                }
            }
        }
        self.finish_stage(dt, start);
    }

    /// What the blend adds to the corrector's average, face by face in the order of
    /// `immersed.faces` (empty without bodies): `½(B(u*) − u*)` for the second predicted velocity
    /// `u* = u⁰ + Δt R(u¹)`. The average does not keep u*, so it is formed again, face by face, on
    /// the faces the blend reads (the same bits), before the average overwrites u⁰.
    fn corrector_blend(&self, dt: f64) -> [Vec<f64>; D] {
        let Some(im) = &self.immersed else {
            return std::array::from_fn(|_| Vec::new());
        };
        let top = self.top();
        let (g, nu) = (&self.grid, self.settings.nu);
        let (u, u0) = (&self.u[top], &self.u0[top]);
        let pred = self.predictions(im, |a, j| u0[a][j] + dt * rate_at(g, nu, u, a, j));
        let rigid = self.couple_free_bodies(self.time + dt, |a, k, j| pred[a].near(im, g, a, k, j));
        std::array::from_fn(|a| {
            im.faces[a]
                .iter()
                .enumerate()
                .map(|(k, face)| {
                    let at = |j: usize| pred[a].near(im, g, a, k, j);
                    0.5 * (blended_face(face, a, g, at, &rigid) - at(face.index))
                })
                .collect()
        })
    }

    /// A stage's predicted velocity on the finest level at the faces the blend reads:
    /// `advanced(a, j)` on the faces the momentum update advances, and the step's starting value
    /// u⁰ on the others (ghosts and normal boundary faces).
    fn predictions(
        &self,
        im: &Immersed<D>,
        advanced: impl Fn(usize, usize) -> f64,
    ) -> [Prediction; D] {
        let g = &self.grid;
        let top = self.top();
        std::array::from_fn(|a| {
            let (lo, hi) = update_range(g, self.sides(top), a);
            Prediction::at(&im.reads[a], |j| {
                let p = g.unflat(j);
                if (0..D).all(|d| p[d] >= lo[d] && p[d] < hi[d]) {
                    advanced(a, j)
                } else {
                    self.u0[top][a][j]
                }
            })
        })
    }

    /// Boundary conditions and level transfers at the end of a stage, before its projection, with
    /// the convective outflow from the step's starting values `start`.
    fn finish_stage(&mut self, dt: f64, start: &OutflowStart) {
        if self.has_outflow() {
            self.fill_base();
            self.bc
                .outflow(self.hierarchy.grid(0), &mut self.u[0], start, dt);
        }
        // The projection reads only the faces each level owns (and the parent faces on and under
        // the boxes): the refined levels' ghost faces are filled after it.
        levels::restrict_velocity(&self.hierarchy, &mut self.u);
        self.fill_base();
    }

    /// The rigid velocity of every free body at time `t` for the finest level's velocity field
    /// `field(a, k, j)` (component `a` at flat index `j`, read by the blend of face `k`): the one
    /// that leaves the fluid momentum under the body unchanged by the blend.
    fn couple_free_bodies(
        &self,
        t: f64,
        field: impl Fn(usize, usize, usize) -> f64,
    ) -> Vec<Option<RigidVelocity<D>>> {
        let mut out = vec![None; self.bodies.len()];
        let Some(im) = &self.immersed else {
            return out;
        };
        if self.free.iter().all(Option::is_none) {
            return out;
        }
        let g = &self.grid;
        let mut systems: Vec<Option<MomentumSystem<D>>> = (0..self.bodies.len())
            .map(|k| self.free[k].map(|f| MomentumSystem::new(self.bodies[k].centre(t), f)))
            .collect();
        for a in 0..D {
            for (k, face) in im.faces[a].iter().enumerate() {
                if let Some(sys) = &mut systems[face.body] {
                    let pred = |j: usize| field(a, k, j);
                    let increment = Immersed::blend(face, g, pred) - pred(face.index);
                    sys.add(face, a, g.face(a, g.unflat(face.index)), increment);
                }
            }
        }
        for (k, sys) in systems.into_iter().enumerate() {
            out[k] = sys.and_then(MomentumSystem::solve);
        }
        out
    }

    /// Projects `u` with time factor `dt`: solves for the pressure and removes its gradient, then
    /// brings the levels into agreement.
    fn project(&mut self, dt: f64) -> SolveStats {
        let stats = match &mut self.pressure {
            Pressure::Uniform(poisson) => {
                let g = self.hierarchy.grid(0);
                let u = &mut self.u[0];
                let scale = g.h / dt;
                let divergence = |i: usize| {
                    let mut div = 0.0;
                    for (d, ud) in u.iter().enumerate() {
                        div += at(ud, i + g.stride[d]) - at(ud, i);
                    }
                    div * scale
                };
                let tol = self.settings.pressure_tolerance * self.settings.velocity_scale * scale;
                let stats =
                    poisson.solve_source(&mut self.p[0], &mut self.source[0], divergence, tol);
                self.bc.fill_scalar(g, &mut self.p[0]);
                let k = dt / g.h;
                let ranges = std::array::from_fn(|a| update_range(g, &self.bc, a));
                poisson.subtract_gradient(k, &self.p[0], u, ranges);
                stats
            }
            Pressure::Composite(poisson) => {
                let h = &self.hierarchy;
                for l in 0..h.levels() {
                    let g = h.grid(l);
                    let (u, s) = (&self.u[l], &mut self.source[l]);
                    let scale = 1.0 / (g.h * dt);
                    let (lo, hi) = g.interior();
                    g.for_range(lo, hi, |i, _| {
                        let mut div = 0.0;
                        for (d, ud) in u.iter().enumerate() {
                            div += ud[i + g.stride[d]] - ud[i];
                        }
                        s[i] = div * scale;
                    });
                }
                let tol = self.settings.pressure_tolerance * self.settings.velocity_scale
                    / (self.grid.h * dt);
                let stats = poisson.solve(&mut self.p, &self.source, tol);
                for l in 0..h.levels() {
                    let g = h.grid(l);
                    let k = dt / g.h;
                    let p = &self.p[l];
                    for a in 0..D {
                        // A refined level corrects its box faces too; the base level its
                        // advanced faces.
                        let (lo, mut hi) = if l == 0 {
                            update_range(g, &self.bc, a)
                        } else {
                            g.interior()
                        };
                        if l > 0 {
                            hi[a] += 1;
                        }
                        let (ua, sa, c) = (&mut self.u[l][a], g.stride[a], poisson.coef(l, a));
                        g.for_range(lo, hi, |i, _| ua[i] -= k * c[i] * (p[i] - p[i - sa]));
                    }
                }
                stats
            }
        };
        self.synchronise();
        stats
    }

    /// Fails with [`FlowError::Unconverged`] when the solve of `stage` (a projection with time
    /// factor `dt`) stopped above its tolerance and the settings do not allow going on.
    fn check_solve(&self, stage: usize, stats: SolveStats, dt: f64) -> Result<(), FlowError> {
        // The uniform solve's residual is the divergence times h/Δt in integrated units, the
        // composite one a divergence per unit time (see `project`).
        let u = self.settings.velocity_scale;
        let scale = match self.pressure {
            Pressure::Uniform(_) => u * self.grid.h / dt,
            Pressure::Composite(_) => u / (self.grid.h * dt),
        };
        self.settings
            .check_solve(self.steps + 1, self.time, stage, stats, scale)
    }

    /// The next time step from the CFL limit on every level and the viscous limit on the finest;
    /// fails if the velocity is no longer finite.
    fn next_dt(&self) -> Result<f64, FlowError> {
        let s = &self.settings;
        let mut dt = s.dt_max;
        for (l, u) in self.u.iter().enumerate() {
            let g = self.hierarchy.grid(l);
            let umax = max_speed(g, u);
            if !umax.is_finite() || umax > 1e3 * s.velocity_scale {
                let (lo, hi) = g.interior();
                let mut worst = (0, f64::NEG_INFINITY);
                g.for_range(lo, hi, |i, _| {
                    let s = cell_speed(g, u, i);
                    if s > worst.1 {
                        worst = (i, s);
                    }
                });
                let level = if self.top() == 0 {
                    String::new()
                } else {
                    format!(" on level {l}")
                };
                return Err(FlowError::Diverged {
                    step: self.steps,
                    time: self.time,
                    what: format!("velocity magnitude {:.3e}{level}", worst.1),
                    position: g.centre(g.unflat(worst.0)).to_vec(),
                });
            }
            if umax > 0.0 {
                dt = dt.min(s.cfl * g.h / umax);
            }
        }
        let h = self.grid.h;
        // The immersed bodies' own surfaces, which the blend smears: a thin fin can sweep through
        // cells faster than the fluid there is seen to move.
        if let Some(im) = &self.immersed {
            let vmax = body_speed(&self.grid, im, &self.rigid);
            if vmax > 0.0 {
                dt = dt.min(s.cfl * h / vmax);
            }
        }
        if s.nu > 0.0 {
            dt = dt.min(s.viscous_limit * h * h / (2.0 * D as f64 * s.nu));
        }
        Ok(dt)
    }

    /// The finest level's grid (the whole domain without refinement): the bodies' grid.
    pub fn grid(&self) -> &Grid<D> {
        &self.grid
    }
    /// The levels (a single one without refinement).
    pub fn hierarchy(&self) -> &Hierarchy<D> {
        &self.hierarchy
    }
    /// The boundary conditions.
    pub fn boundaries(&self) -> &Boundaries<D> {
        &self.bc
    }
    /// The settings.
    pub fn settings(&self) -> &FlowSettings {
        &self.settings
    }
    /// Velocity components of the finest level on its faces (velocity units, padded layout).
    pub fn velocity(&self) -> &[Vec<f64>; D] {
        &self.u[self.top()]
    }
    /// Kinematic pressure `p/ρ` of the finest level at its cell centres (padded layout).
    pub fn pressure(&self) -> &[f64] {
        &self.p[self.top()]
    }
    /// Velocity components of level `l` on its faces (velocity units, padded layout).
    pub fn level_velocity(&self, l: usize) -> &[Vec<f64>; D] {
        &self.u[l]
    }
    /// Kinematic pressure of level `l` at its cell centres (padded layout).
    pub fn level_pressure(&self, l: usize) -> &[f64] {
        &self.p[l]
    }
    /// The largest divergence `|∇·u|` (1/time) over the cells no finer level covers.
    pub fn max_divergence(&self) -> f64 {
        levels::max_divergence(&self.hierarchy, &self.u)
    }
    /// The bodies.
    pub fn bodies(&self) -> &[Box<dyn Body<D>>] {
        &self.bodies
    }
    /// Makes body `k` free in every rigid mode: see [`Simulation::set_free_with`].
    pub fn set_free(&mut self, k: usize) -> Result<(), FlowError> {
        self.set_free_with(k, Freedom::All)
    }

    /// Makes body `k` free in the modes `freedom` allows: from the next step on its rigid velocity
    /// follows from momentum conservation with the fluid (neutrally buoyant) in those modes, the
    /// others held at zero, and [`Body::velocity`] supplies only its deformation velocity.
    pub fn set_free_with(&mut self, k: usize, freedom: Freedom) -> Result<(), FlowError> {
        if k >= self.bodies.len() {
            return Err(FlowError::invalid(
                "bodies",
                "the index of an existing body",
                k as f64,
            ));
        }
        self.free[k] = Some(freedom);
        self.moving = true;
        self.measure(self.time)
    }

    /// Replaces body `k` (e.g. a free body at its next position); it is measured at the next step.
    pub fn replace_body(&mut self, k: usize, body: Box<dyn Body<D>>) -> Result<(), FlowError> {
        let Some(slot) = self.bodies.get_mut(k) else {
            return Err(FlowError::invalid(
                "bodies",
                "the index of an existing body",
                k as f64,
            ));
        };
        *slot = body;
        Ok(())
    }

    /// The rigid velocity free body `k` has after the last step: the one that carries the momentum
    /// under its mask (`None` for a prescribed body or before the first step).
    pub fn rigid_velocity(&self, k: usize) -> Option<RigidVelocity<D>> {
        self.rigid.get(k).copied().flatten()
    }

    /// Velocity of body `k` at `x` now: its own velocity plus, for a free body, its rigid motion.
    pub fn body_velocity(&self, k: usize, x: [f64; D]) -> [f64; D] {
        let mut v = self.bodies[k].velocity(x, self.time);
        if let Some(r) = self.rigid_velocity(k) {
            let w = r.at(x);
            for d in 0..D {
                v[d] += w[d];
            }
        }
        v
    }

    /// Changes to a frame moving `dv` faster (Galilean shift of the whole flow): every velocity,
    /// the uniform inflows and the free bodies' rigid velocities drop by `dv`. The pressure is
    /// unchanged, so a frame that accelerates this way needs no fictitious force. Fails if a side
    /// cannot follow the shift (a wall normal to a shifted component, or a no-slip or moving wall
    /// along one, or a profiled inflow).
    pub fn shift_frame(&mut self, dv: [f64; D]) -> Result<(), FlowError> {
        for d in 0..D {
            for s in 0..2 {
                let side = self.bc.sides[d][s];
                let ok = (0..D).filter(|&a| dv[a] != 0.0).all(|a| match side {
                    Side::Periodic | Side::Outflow | Side::Inflow(Inflow::Uniform { .. }) => true,
                    Side::Slip => a != d,
                    _ => false,
                });
                if !ok {
                    return Err(FlowError::invalid_text(
                        &format!("boundaries.{}", crate::boundary::AXIS[d]),
                        "periodic, outflow, uniform inflow or (tangentially) slip sides in a moving frame",
                        format!("{side:?}"),
                    ));
                }
            }
        }
        for d in 0..D {
            for s in 0..2 {
                if let Side::Inflow(Inflow::Uniform { velocity }) = &mut self.bc.sides[d][s] {
                    for a in 0..D {
                        velocity[a] -= dv[a];
                    }
                }
            }
        }
        for level in &mut self.u {
            for a in 0..D {
                if dv[a] != 0.0 {
                    let shift = dv[a];
                    level[a].iter_mut().for_each(|v| *v -= shift);
                }
            }
        }
        for r in self.rigid.iter_mut().flatten() {
            for a in 0..D {
                r.linear[a] -= dv[a];
            }
        }
        self.synchronise();
        Ok(())
    }

    /// Moves the refined boxes to those of `hierarchy` (the same base grid and number of levels):
    /// the fields are carried over (`refine::regrid`: what both boxes hold is kept, the rest
    /// prolonged so that the field stays divergence-free and the parent levels keep their values)
    /// and the bodies are measured on the new finest level. Fails, changing nothing, for another
    /// base grid or level count, or if a body would not lie inside the new finest box.
    pub fn regrid(&mut self, hierarchy: Hierarchy<D>) -> Result<(), FlowError> {
        if hierarchy == self.hierarchy {
            return Ok(());
        }
        if hierarchy.grid(0) != self.hierarchy.grid(0)
            || hierarchy.levels() != self.hierarchy.levels()
        {
            return Err(FlowError::invalid_text(
                "refinement",
                "boxes on the same base grid with the same number of levels",
                format!(
                    "{} levels on a base grid of {:?} cells",
                    hierarchy.levels(),
                    hierarchy.grid(0).n
                ),
            ));
        }
        let top = hierarchy.levels() - 1;
        let clear = (self.settings.kernel_width + 2.0) * hierarchy.grid(top).h;
        bodies_inside(
            hierarchy.grid(top),
            &self.bodies,
            self.time,
            clear,
            self.steps,
            "finest refined box",
        )?;
        self.u = regrid::velocity(&self.hierarchy, &hierarchy, &self.u);
        self.p = regrid::cells(&self.hierarchy, &hierarchy, &self.p);
        self.u0 = (0..hierarchy.levels())
            .map(|l| std::array::from_fn(|_| hierarchy.grid(l).zeros()))
            .collect();
        self.source = (0..hierarchy.levels())
            .map(|l| hierarchy.grid(l).zeros())
            .collect();
        let periodic = std::array::from_fn(|d| self.bc.is_periodic(d));
        self.pressure =
            Pressure::Composite(Box::new(CompositePoisson::new(hierarchy.clone(), periodic)));
        self.overridden = None;
        self.grid = hierarchy.grid(top).clone();
        self.transfers = Transfers::new(&hierarchy);
        self.hierarchy = hierarchy;
        self.synchronise();
        self.measure(self.time)
    }

    /// BDIM data of the current time level, if there are bodies.
    pub fn immersed(&self) -> Option<&Immersed<D>> {
        self.immersed.as_ref()
    }
    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The step the next call to [`Simulation::step`] will take.
    pub fn next_step(&self) -> f64 {
        self.dt
    }
    /// Sets the next time step from the current velocity (the CFL limit on every level and the
    /// viscous limit), e.g. after [`Simulation::shift_frame`] set the water moving before the first
    /// step; fails if the velocity is not finite.
    pub fn refresh_step(&mut self) -> Result<(), FlowError> {
        self.dt = self.next_dt()?;
        Ok(())
    }
    /// Overrides the next time step (e.g. to land on an output time); it is not checked against CFL.
    pub fn set_next_step(&mut self, dt: f64) {
        self.dt = dt;
    }
    /// Statistics of the last step.
    pub fn last_step(&self) -> StepStats {
        self.last
    }
    /// Number of multigrid levels of the base level's pressure solver.
    pub fn multigrid_levels(&self) -> usize {
        match &self.pressure {
            Pressure::Uniform(poisson) => poisson.depth(),
            Pressure::Composite(poisson) => poisson.base().depth(),
        }
    }

    /// Whether any side is a convective outflow.
    pub fn has_outflow(&self) -> bool {
        self.bc.sides.iter().flatten().any(|s| *s == Side::Outflow)
    }

    /// The state a checkpoint keeps: every velocity component and the pressure, each the levels'
    /// padded arrays one after the other, coarsest first (a single level's arrays without
    /// refinement).
    pub fn packed_fields(&self) -> ([Vec<f64>; D], Vec<f64>) {
        let u = std::array::from_fn(|a| self.u.iter().flat_map(|l| l[a].iter().copied()).collect());
        (u, self.p.concat())
    }

    /// Restores a saved state (velocity and pressure packed as [`Simulation::packed_fields`] gives
    /// them, time, step count, next Δt), e.g. from a checkpoint.
    pub fn restore(
        &mut self,
        u: [Vec<f64>; D],
        p: Vec<f64>,
        time: f64,
        steps: u64,
        dt: f64,
    ) -> Result<(), FlowError> {
        let len: usize = self.p.iter().map(Vec::len).sum();
        if u.iter().any(|c| c.len() != len) || p.len() != len {
            return Err(FlowError::invalid_text(
                "checkpoint",
                "fields of the case's grid size",
                "a different grid",
            ));
        }
        let mut at = 0;
        for l in 0..self.p.len() {
            let n = self.p[l].len();
            for a in 0..D {
                self.u[l][a].copy_from_slice(&u[a][at..at + n]);
            }
            self.p[l].copy_from_slice(&p[at..at + n]);
            at += n;
        }
        self.time = time;
        self.steps = steps;
        self.dt = dt;
        self.measure(time)
    }
}

/// Fails unless every body's bounds at time `t` are finite and lie inside `grid` (the domain, or
/// the `region` named), clear of every side by `eps`: walls need the kernel half-width for the
/// blend, a body across a periodic side would lose the part beyond it, and a body too near a
/// refined box's side would blend faces its parent sets (`steps`: for the message).
fn bodies_inside<const D: usize>(
    grid: &Grid<D>,
    bodies: &[Box<dyn Body<D>>],
    t: f64,
    eps: f64,
    steps: u64,
    region: &'static str,
) -> Result<(), FlowError> {
    for (k, b) in bodies.iter().enumerate() {
        let (lo, hi) = b.bounds(t);
        for d in 0..D {
            let (low, high) = (grid.origin[d], grid.origin[d] + grid.length(d));
            let inside =
                lo[d].is_finite() && hi[d].is_finite() && lo[d] - eps >= low && hi[d] + eps <= high;
            if !inside {
                return Err(FlowError::BodyOutside {
                    body: k,
                    step: steps,
                    time: t,
                    axis: crate::boundary::AXIS[d].to_string(),
                    extent: format!("[{:.6e}, {:.6e}]", lo[d], hi[d]),
                    low,
                    high,
                    region,
                });
            }
        }
    }
    Ok(())
}

/// `Σ_d |u_d|` at cell `i` (each component the mean of its two faces), infinite where it is not
/// finite.
pub(crate) fn cell_speed<const D: usize>(g: &Grid<D>, u: &[Vec<f64>; D], i: usize) -> f64 {
    let mut s = 0.0;
    for (d, ud) in u.iter().enumerate() {
        s += 0.5 * (at(ud, i).abs() + at(ud, i + g.stride[d]).abs());
    }
    if s.is_finite() { s } else { f64::INFINITY }
}

/// How fast the bodies' surfaces move through the grid `g` of their faces `im`: the sum over the
/// components of the largest |body velocity| (its own motion and a free body's rigid motion
/// `rigid`) at the faces the body covers (μ₀ < 1), the measure of [`cell_speed`], velocity units.
fn body_speed<const D: usize>(
    g: &Grid<D>,
    im: &Immersed<D>,
    rigid: &[Option<RigidVelocity<D>>],
) -> f64 {
    (0..D)
        .map(|a| {
            im.faces[a]
                .iter()
                .filter(|f| f.mu0 < 1.0)
                .map(|f| {
                    let moved = rigid[f.body]
                        .as_ref()
                        .map_or(0.0, |rv| rv.at(g.face(a, g.unflat(f.index)))[a]);
                    (f.v + moved).abs()
                })
                .fold(0.0, f64::max)
        })
        .sum()
}

/// The largest [`cell_speed`] over the interior of `g`.
pub(crate) fn max_speed<const D: usize>(g: &Grid<D>, u: &[Vec<f64>; D]) -> f64 {
    let (lo, hi) = g.interior();
    par_max(g, lo, hi, |i| cell_speed(g, u, i))
}

/// The BDIM blend of component `a` at `face` for the predicted velocity `pred(flat index)`, with
/// the rigid motion of a free body added.
fn blended_face<const D: usize>(
    face: &BodyFace<D>,
    a: usize,
    g: &Grid<D>,
    pred: impl Fn(usize) -> f64,
    rigid: &[Option<RigidVelocity<D>>],
) -> f64 {
    let mut blended = Immersed::blend(face, g, pred);
    if let Some(rv) = &rigid[face.body] {
        blended += blend_of_rigid(face, a, g.face(a, g.unflat(face.index)), rv);
    }
    blended
}

/// One velocity component at the faces a BDIM blend reads ([`Immersed::reads`]), in their order.
struct Prediction {
    value: Vec<f64>,
}

impl Prediction {
    /// `value(j)` at the faces `index`.
    fn at(index: &[usize], value: impl Fn(usize) -> f64) -> Self {
        Self {
            value: index.iter().map(|&j| value(j)).collect(),
        }
    }

    /// The value at flat index `j` read by the blend of face `k` of component `a` of `im`.
    #[inline]
    fn near<const D: usize>(
        &self,
        im: &Immersed<D>,
        g: &Grid<D>,
        a: usize,
        k: usize,
        j: usize,
    ) -> f64 {
        self.value[im.slot(g, a, k, j)]
    }
}
