//! An incompressible flow on a composite grid of nested refined boxes, advanced with one time step
//! for all levels by the uniform solver's predictor–corrector ([`crate::simulation`]). Each stage
//! advances every level's interior faces with its own momentum kernel (a refined level reading
//! ghost faces interpolated from its parent), corrects the parent faces just outside each box for
//! the fine fluxes through it ([`crate::refine::reflux`]), advances the normal faces on each box by
//! the parent's interpolated change over the stage, carries the fine means back to the parent
//! faces under and on each box, and projects the composite field ([`CompositePoisson`]).
//!
//! The box faces are state of the fine level: replacing them by the parent's interpolated values
//! every stage would add the parent's discretisation error once per step (first order overall);
//! adding the parent's change adds it once per unit of time. One global step (rather than
//! subcycling the finer levels) keeps each projection a single composite solve and needs no
//! refluxing in time; the step is set by the finest cells, where a refined grid needs it anyway
//! (docs/METHOD.md, "Refinement").

use crate::boundary::{Boundaries, OutflowStart, Side};
use crate::error::FlowError;
use crate::momentum::{Output, rhs, update_range};
use crate::multigrid::SolveStats;
use crate::refine::composite_poisson::CompositePoisson;
use crate::refine::faces::{fill_ghost_faces, for_box_faces, interpolate, restrict_faces};
use crate::refine::hierarchy::Hierarchy;
use crate::refine::reflux;
use crate::simulation::{FlowSettings, StepStats, max_speed};

/// The state of a flow on a composite grid (no bodies yet).
pub struct CompositeFlow<const D: usize> {
    poisson: CompositePoisson<D>,
    bc: Boundaries<D>,
    /// The sides a refined level's kernels see: none periodic, so its box faces are not advanced.
    inner: Boundaries<D>,
    settings: FlowSettings,
    u: Vec<[Vec<f64>; D]>,
    u0: Vec<[Vec<f64>; D]>,
    p: Vec<Vec<f64>>,
    source: Vec<Vec<f64>>,
    time: f64,
    dt: f64,
    steps: u64,
}

impl<const D: usize> CompositeFlow<D> {
    /// A flow at rest at t = 0 on `hierarchy`, the base level bounded by `bc`.
    pub fn new(
        hierarchy: Hierarchy<D>,
        bc: Boundaries<D>,
        settings: FlowSettings,
    ) -> Result<Self, FlowError> {
        settings.validate()?;
        bc.validate()?;
        let periodic = std::array::from_fn(|d| bc.is_periodic(d));
        let fields = |h: &Hierarchy<D>| -> Vec<[Vec<f64>; D]> {
            (0..h.levels())
                .map(|l| std::array::from_fn(|_| h.grid(l).zeros()))
                .collect()
        };
        let scalars: Vec<Vec<f64>> = (0..hierarchy.levels())
            .map(|l| hierarchy.grid(l).zeros())
            .collect();
        Ok(Self {
            u: fields(&hierarchy),
            u0: fields(&hierarchy),
            p: scalars.clone(),
            source: scalars,
            poisson: CompositePoisson::new(hierarchy, periodic),
            bc,
            inner: Boundaries {
                sides: [[Side::Slip; 2]; D],
            },
            dt: settings.dt_max,
            settings,
            time: 0.0,
            steps: 0,
        })
    }

    /// The levels.
    pub fn hierarchy(&self) -> &Hierarchy<D> {
        self.poisson.hierarchy()
    }

    /// Velocity components of level `l` on its faces (padded layout).
    pub fn velocity(&self, l: usize) -> &[Vec<f64>; D] {
        &self.u[l]
    }

    /// Kinematic pressure of level `l` at its cell centres from the last projection.
    pub fn pressure(&self, l: usize) -> &[f64] {
        &self.p[l]
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The step the next call to [`CompositeFlow::step`] takes.
    pub fn next_step(&self) -> f64 {
        self.dt
    }

    /// Overrides the next time step (e.g. to land on an output time); it is not checked against
    /// the CFL limit.
    pub fn set_next_step(&mut self, dt: f64) {
        self.dt = dt;
    }

    /// Sets the velocity of every level from `f(component, position)`, brings the levels into
    /// agreement (parent faces under a box from their fine faces) and fills every ghost; the field
    /// is not projected.
    pub fn set_velocity(&mut self, f: impl Fn(usize, [f64; D]) -> f64) {
        let h = self.poisson.hierarchy().clone();
        for l in 0..h.levels() {
            let g = h.grid(l);
            for a in 0..D {
                let (lo, mut hi) = g.interior();
                hi[a] += 1;
                let ua = &mut self.u[l][a];
                g.for_range(lo, hi, |i, p| ua[i] = f(a, g.face(a, p)));
            }
        }
        self.synchronise();
        self.dt = self.next_dt().unwrap_or(self.settings.dt_max);
    }

    /// Projects the current field (e.g. an initial condition that is not divergence-free); fails
    /// like a step on a solve that misses its tolerance.
    pub fn project_velocity(&mut self) -> Result<SolveStats, FlowError> {
        let dt = self.dt;
        let stats = self.project(dt);
        self.check_solve(1, stats, dt)?;
        Ok(stats)
    }

    /// Fails with [`FlowError::Unconverged`] when the solve of `stage` (a projection with time
    /// factor `dt`) stopped above its tolerance and the settings do not allow going on.
    fn check_solve(&self, stage: usize, stats: SolveStats, dt: f64) -> Result<(), FlowError> {
        // The composite residual is a divergence per unit time (see `project`).
        let h = self.poisson.hierarchy();
        let finest = h.grid(h.levels() - 1).h;
        let scale = self.settings.velocity_scale / (finest * dt);
        self.settings
            .check_solve(self.steps + 1, self.time, stage, stats, scale)
    }

    /// Advances one time step; fails if the velocity stops being finite or, unless the settings
    /// allow it, a pressure solve stops above its tolerance.
    pub fn step(&mut self) -> Result<StepStats, FlowError> {
        let dt = self.dt;
        let nu = self.settings.nu;
        std::mem::swap(&mut self.u, &mut self.u0);
        let h = self.poisson.hierarchy().clone();
        let outflow = self.bc.outflow_start(h.grid(0), &self.u0[0]);
        let start: Vec<Vec<f64>> = (1..h.levels())
            .map(|l| box_values(&h, l, &self.u0[l - 1]))
            .collect();
        for l in 0..h.levels() {
            let bc = if l == 0 { &self.bc } else { &self.inner };
            let step = Output::Step {
                base: &self.u0[l],
                dt,
            };
            rhs(h.grid(l), bc, nu, &self.u0[l], step, &mut self.u[l]);
        }
        self.reflux(dt, false);
        self.advance_box_faces(&start, false);
        self.outflow(&outflow, dt);
        self.synchronise();
        let s1 = self.project(dt);
        self.check_solve(1, s1, dt)?;
        for l in 0..h.levels() {
            let bc = if l == 0 { &self.bc } else { &self.inner };
            let average = Output::AverageInPlace { dt };
            rhs(h.grid(l), bc, nu, &self.u[l], average, &mut self.u0[l]);
        }
        self.reflux(0.5 * dt, true);
        std::mem::swap(&mut self.u, &mut self.u0);
        self.advance_box_faces(&start, true);
        self.outflow(&outflow, dt);
        self.synchronise();
        let s2 = self.project(0.5 * dt);
        self.check_solve(2, s2, 0.5 * dt)?;
        self.time += dt;
        self.steps += 1;
        self.dt = self.next_dt()?;
        Ok(StepStats {
            dt,
            pressure: [s1, s2],
        })
    }

    /// Corrects the parent faces just outside every box for the fine fluxes through it
    /// ([`reflux::tangential`]), `dt` times the rate change: the stage's rates came from `u0`
    /// and went into `u` (predictor), or from `u` into `u0` (`corrector`, with its factor ½ in
    /// `dt`).
    fn reflux(&mut self, dt: f64, corrector: bool) {
        let h = self.poisson.hierarchy().clone();
        let nu = self.settings.nu;
        for l in 1..h.levels() {
            let (from, to) = if corrector {
                (&self.u, &mut self.u0)
            } else {
                (&self.u0, &mut self.u)
            };
            let target = &mut to[l - 1];
            reflux::tangential(
                h.grid(l),
                &from[l],
                h.grid(l - 1),
                &from[l - 1],
                h.placement(l),
                nu,
                |a, i, rate| target[a][i] += dt * rate,
            );
        }
    }

    /// The box faces of every refined level after a stage (coarsest first): their value at the
    /// step's start plus the parent's change over the stage, interpolated (`start[l − 1]`: the
    /// parent's start values interpolated to level `l`'s box faces). `corrector`: the start values
    /// are in `u` itself (the corrector averaged over them in place), else in `u0`.
    fn advance_box_faces(&mut self, start: &[Vec<f64>], corrector: bool) {
        let h = self.poisson.hierarchy().clone();
        for l in 1..h.levels() {
            let now = box_values(&h, l, &self.u[l - 1]);
            let mut k = 0;
            let g = h.grid(l);
            for a in 0..D {
                for_box_faces(g, a, |i| {
                    let first = if corrector {
                        self.u[l][a][i]
                    } else {
                        self.u0[l][a][i]
                    };
                    self.u[l][a][i] = first + now[k] - start[l - 1][k];
                    k += 1;
                });
            }
        }
    }

    /// The parent faces under every box from the fine faces (finest first), then the base level's
    /// sides and every refined level's ghost faces (coarsest first).
    fn synchronise(&mut self) {
        let h = self.poisson.hierarchy().clone();
        for l in (1..h.levels()).rev() {
            let (parents, rest) = self.u.split_at_mut(l);
            for a in 0..D {
                restrict_faces(
                    h.grid(l),
                    &rest[0][a],
                    a,
                    h.grid(l - 1),
                    &mut parents[l - 1][a],
                    h.placement(l),
                );
            }
        }
        self.fill_base();
        for l in 1..h.levels() {
            let (parents, rest) = self.u.split_at_mut(l);
            for a in 0..D {
                fill_ghost_faces(
                    h.grid(l),
                    &mut rest[0][a],
                    a,
                    h.grid(l - 1),
                    &parents[l - 1][a],
                );
            }
        }
    }

    /// The convective outflow of the base level's outflow sides over a stage, from the step's
    /// starting values `start` (the uniform solver's boundary code).
    fn outflow(&mut self, start: &OutflowStart, dt: f64) {
        if self.bc.sides.iter().flatten().any(|s| *s == Side::Outflow) {
            let g = self.poisson.hierarchy().grid(0).clone();
            self.fill_base();
            self.bc.outflow(&g, &mut self.u[0], start, dt);
        }
    }

    fn fill_base(&mut self) {
        let g = self.poisson.hierarchy().grid(0).clone();
        for a in 0..D {
            self.bc.fill_velocity(&g, a, &mut self.u[0][a]);
        }
    }

    /// Projects `u` with time factor `dt` on the composite grid: `∇²p = ∇·u/dt`, `u −= dt ∇p` on
    /// every level's interior faces and a refined level's box faces, then the levels are
    /// synchronised.
    fn project(&mut self, dt: f64) -> SolveStats {
        let h = self.poisson.hierarchy().clone();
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
        let finest = h.grid(h.levels() - 1).h;
        let tol = self.settings.pressure_tolerance * self.settings.velocity_scale / (finest * dt);
        let stats = self.poisson.solve(&mut self.p, &self.source, tol);
        for l in 0..h.levels() {
            let g = h.grid(l);
            let k = dt / g.h;
            let p = &self.p[l];
            for a in 0..D {
                let (lo, mut hi) = if l == 0 {
                    update_range(g, &self.bc, a)
                } else {
                    g.interior()
                };
                if l > 0 {
                    hi[a] += 1;
                }
                let (ua, sa) = (&mut self.u[l][a], g.stride[a]);
                g.for_range(lo, hi, |i, _| ua[i] -= k * (p[i] - p[i - sa]));
            }
        }
        self.synchronise();
        stats
    }

    /// The largest divergence `|∇·u|` (1/time) over the composite cells.
    pub fn max_divergence(&self) -> f64 {
        let h = self.poisson.hierarchy();
        let mut worst: f64 = 0.0;
        for l in 0..h.levels() {
            let g = h.grid(l);
            let u = &self.u[l];
            let (lo, hi) = g.interior();
            g.for_range(lo, hi, |i, p| {
                if !h.covered(l, p) {
                    let mut div = 0.0;
                    for (d, ud) in u.iter().enumerate() {
                        div += ud[i + g.stride[d]] - ud[i];
                    }
                    worst = worst.max(div.abs() / g.h);
                }
            });
        }
        worst
    }

    /// The next step from the CFL limit on every level and the viscous limit on the finest; fails
    /// if the velocity is no longer finite.
    fn next_dt(&self) -> Result<f64, FlowError> {
        let h = self.poisson.hierarchy();
        let s = &self.settings;
        let mut dt = s.dt_max;
        for l in 0..h.levels() {
            let g = h.grid(l);
            let umax = max_speed(g, &self.u[l]);
            if !umax.is_finite() || umax > 1e3 * s.velocity_scale {
                return Err(FlowError::Diverged {
                    step: self.steps,
                    time: self.time,
                    what: format!("velocity magnitude {umax:.3e} on level {l}"),
                    position: Vec::new(),
                });
            }
            if umax > 0.0 {
                dt = dt.min(s.cfl * g.h / umax);
            }
        }
        let finest = h.grid(h.levels() - 1).h;
        if s.nu > 0.0 {
            dt = dt.min(s.viscous_limit * finest * finest / (2.0 * D as f64 * s.nu));
        }
        Ok(dt)
    }
}

/// The parent field `parent` interpolated to every normal face on the box of level `l`, components
/// in turn, faces in the order of [`for_box_faces`].
fn box_values<const D: usize>(h: &Hierarchy<D>, l: usize, parent: &[Vec<f64>; D]) -> Vec<f64> {
    let (g, gc) = (h.grid(l), h.grid(l - 1));
    let mut out = Vec::new();
    for a in 0..D {
        for_box_faces(g, a, |i| {
            out.push(interpolate(gc, &parent[a], a, g.face(a, g.unflat(i))))
        });
    }
    out
}
