//! The pressure Poisson equation `∇·(c∇x) = s` on the composite grid of a [`Hierarchy`], solved by
//! a multilevel correction cycle over the refined levels with the uniform multigrid of the base
//! level as its coarse solve.
//!
//! **Operator.** Every cell not covered by a finer level is a composite cell. Its equation in
//! integrated form is `Σ_faces F = s V`, `F = c h^(D−2) (x_nb − x)` through a face of its own level.
//! Across a face of a refined box the fine side reads a ghost value from the quadratic coarse–fine
//! interpolation ([`coarse_fine::fill_ghosts`]), and the parent cell outside takes the sum of the
//! fine fluxes through its face instead of its own: each flux is counted once with each sign, so
//! the operator is conservative (its sum over all composite cells is zero for closed or periodic
//! sides, to round-off). A cell with no open face (every face coefficient 0: the inside of a
//! fixed body beyond its kernel) has no equation: it is left out of the source's mean, the
//! residual and the smoothing, as the uniform multigrid leaves it out; held in, its source could
//! only leave through faces of coefficient ±1e-17 and the solve would stall.
//!
//! **Cycle.** From the finest level down, a correction is smoothed (red–black Gauss–Seidel) with a
//! zero parent correction behind its ghosts, its residual summed onto the covered parent cells and
//! its fluxes through the box's faces taken off the residual of the parent cells outside; the base
//! level's correction is one V-cycle of the uniform multigrid ([`Poisson`]); back up, every level
//! adds the linear interpolation of its parent's correction and is smoothed again with the parent
//! correction behind its ghosts. The composite residual is measured after each cycle.

use crate::boundary::{Boundaries, Side};
use crate::grid::GHOST;
use crate::multigrid::{Poisson, SolveStats};
use crate::refine::coarse_fine::{
    RimGhosts, fill_ghosts, parent_faces, parent_fluxes, prolong_add, restrict,
};
use crate::refine::faces::restrict_faces;
use crate::refine::hierarchy::Hierarchy;

/// The composite-grid Poisson solver for one hierarchy and its base level's sides.
pub struct CompositePoisson<const D: usize> {
    hierarchy: Hierarchy<D>,
    /// The base level's sides for its ghost fills: periodic, or closed (zero normal gradient).
    sides: Boundaries<D>,
    base: Poisson<D>,
    /// Face coefficients of levels 1 and up (1 on every face of the box and inside it).
    fine_coef: Vec<[Vec<f64>; D]>,
    /// Correction and working residual of each level (integrated units).
    e: Vec<Vec<f64>>,
    w: Vec<Vec<f64>>,
    b0: Vec<f64>,
    /// The coarse–fine ghosts of levels 1 and up for the smoothing sweeps.
    rims: Vec<RimGhosts<D>>,
    /// Flat indices of each level's interior cells with no open face (face coefficients summing
    /// to 0 or less), which carry no equation.
    closed: Vec<Vec<usize>>,
    /// Red–black Gauss–Seidel sweeps of a refined level before and after its parent's correction.
    pub sweeps: usize,
    /// Upper bound on cycles per solve.
    pub max_cycles: usize,
}

impl<const D: usize> CompositePoisson<D> {
    /// The solver for `hierarchy`, its base level periodic along the directions `periodic` marks
    /// and closed (zero normal gradient) on the other sides.
    pub fn new(hierarchy: Hierarchy<D>, periodic: [bool; D]) -> Self {
        let mut base = Poisson::new(hierarchy.grid(0), periodic);
        // One V-cycle per composite cycle: the composite residual is measured after every cycle,
        // so a closer base solve only moves where the composite iteration stops (docs/METHOD.md).
        base.max_cycles = 1;
        let fine_coef = (1..hierarchy.levels())
            .map(|l| {
                let g = hierarchy.grid(l);
                std::array::from_fn(|_| vec![1.0; g.len()])
            })
            .collect();
        let zeros: Vec<Vec<f64>> = (0..hierarchy.levels())
            .map(|l| hierarchy.grid(l).zeros())
            .collect();
        let rims = (1..hierarchy.levels())
            .map(|l| {
                let (g, gc) = (hierarchy.grid(l), hierarchy.grid(l - 1));
                RimGhosts::new(g, gc, hierarchy.placement(l))
            })
            .collect();
        Self {
            rims,
            closed: vec![Vec::new(); hierarchy.levels()],
            b0: hierarchy.grid(0).zeros(),
            e: zeros.clone(),
            w: zeros,
            hierarchy,
            sides: Boundaries {
                sides: periodic.map(|p| [if p { Side::Periodic } else { Side::Slip }; 2]),
            },
            base,
            fine_coef,
            sweeps: 2,
            max_cycles: 50,
        }
    }

    /// The base level's uniform multigrid.
    pub(crate) fn base(&self) -> &Poisson<D> {
        &self.base
    }

    /// The hierarchy.
    pub fn hierarchy(&self) -> &Hierarchy<D> {
        &self.hierarchy
    }

    /// Sets the face coefficients of the finest level — 1 everywhere, then `value` at each
    /// `(flat index, value)` that `overrides(d)` lists for the faces normal to `d` (the fluid
    /// fraction μ₀ of faces near a prescribed body) — and gives every parent face under a box the
    /// mean of the fine faces it holds, down to the base level, whose multigrid takes them as its
    /// own overrides. Outside the finest box every face keeps coefficient 1, so a body's fluid
    /// fraction must be 1 on the box's faces (its kernel inside the box).
    pub fn set_coefficients<I>(&mut self, mut overrides: impl FnMut(usize) -> I)
    where
        I: IntoIterator<Item = (usize, f64)>,
    {
        let top = self.hierarchy.levels() - 1;
        if top == 0 {
            self.base.set_coefficients(overrides);
            self.find_closed();
            return;
        }
        for d in 0..D {
            let c = &mut self.fine_coef[top - 1][d];
            c.iter_mut().for_each(|v| *v = 1.0);
            for (i, v) in overrides(d) {
                c[i] = v;
            }
        }
        for l in (2..=top).rev() {
            let (parents, rest) = self.fine_coef.split_at_mut(l - 1);
            let h = &self.hierarchy;
            for d in 0..D {
                parents[l - 2][d].iter_mut().for_each(|v| *v = 1.0);
                restrict_faces(
                    h.grid(l),
                    &rest[0][d],
                    d,
                    h.grid(l - 1),
                    &mut parents[l - 2][d],
                    h.placement(l),
                );
            }
        }
        let h = &self.hierarchy;
        let (g1, g0, pl) = (h.grid(1), h.grid(0), h.placement(1));
        let lists: [Vec<(usize, f64)>; D] = std::array::from_fn(|d| {
            let mut under = g0.zeros();
            under.iter_mut().for_each(|v| *v = 1.0);
            restrict_faces(g1, &self.fine_coef[0][d], d, g0, &mut under, pl);
            under
                .iter()
                .enumerate()
                .filter(|(_, v)| **v != 1.0)
                .map(|(i, v)| (i, *v))
                .collect()
        });
        self.base.set_coefficients(|d| lists[d].clone());
        self.find_closed();
    }

    /// Lists every level's interior cells whose face coefficients sum to 0 or less.
    fn find_closed(&mut self) {
        for l in 0..self.hierarchy.levels() {
            let g = self.hierarchy.grid(l);
            let coef: [&[f64]; D] = std::array::from_fn(|d| self.coef(l, d));
            let (lo, hi) = g.interior();
            let mut closed = Vec::new();
            g.for_range(lo, hi, |i, _| {
                let open: f64 = (0..D).map(|d| coef[d][i] + coef[d][i + g.stride[d]]).sum();
                if open <= 0.0 {
                    closed.push(i);
                }
            });
            self.closed[l] = closed;
        }
    }

    /// The face coefficients of level `l` for the faces normal to `d`.
    pub(crate) fn coef(&self, l: usize, d: usize) -> &[f64] {
        if l == 0 {
            self.base.coefficients(d)
        } else {
            &self.fine_coef[l - 1][d]
        }
    }

    /// Fills the ghosts of every level of `x`, coarsest first: the base level's sides (periodic
    /// images, or a copy of the cell inside for closed sides, whose faces carry no flux), then each
    /// refined level's coarse–fine ghosts from its parent.
    pub fn fill_ghosts(&self, x: &mut [Vec<f64>]) {
        self.sides.fill_scalar(self.hierarchy.grid(0), &mut x[0]);
        for l in 1..self.hierarchy.levels() {
            let (parents, rest) = x.split_at_mut(l);
            let h = &self.hierarchy;
            fill_ghosts(
                h.grid(l),
                &mut rest[0],
                h.grid(l - 1),
                Some(&parents[l - 1]),
                h.placement(l),
            );
        }
    }

    /// `out = A x`, the composite operator in integrated units (`Σ_faces F`, see the module
    /// documentation) on every composite cell, 0 on covered cells; fills the ghosts of `x`.
    pub fn apply(&self, x: &mut [Vec<f64>], out: &mut [Vec<f64>]) {
        self.fill_ghosts(x);
        for l in 0..self.hierarchy.levels() {
            self.level_apply(l, &x[l], &mut out[l]);
            if l + 1 < self.hierarchy.levels() {
                self.replace_parent_faces(l, &x[l], &x[l + 1], &mut out[l]);
            }
            self.zero_covered(l, &mut out[l]);
        }
    }

    /// Solves `A x = (s − s̄) V` on the composite grid from the initial guess in `x` until the
    /// largest residual density `|s − s̄ − A x / V|` of a composite cell is at most `tol` (units of
    /// `s`); `s̄` is the volume mean of `s` over the composite cells with an open face (the part of
    /// `s` the closed or periodic problem can hold). Cells with no open face keep their values
    /// (a fixed body's inside). Arrays are per level, of each level's padded length; on return the
    /// covered cells of `x` hold the mean of their children and every ghost is filled.
    pub fn solve(&mut self, x: &mut [Vec<f64>], s: &[Vec<f64>], tol: f64) -> SolveStats {
        let mean = self.composite_mean(s);
        let mut stats = SolveStats {
            cycles: 0,
            residual: self.residual(x, s, mean),
            converged: false,
        };
        while stats.residual > tol && stats.cycles < self.max_cycles {
            self.cycle();
            for l in 0..self.hierarchy.levels() {
                for (v, e) in x[l].iter_mut().zip(&self.e[l]) {
                    *v += e;
                }
            }
            stats.residual = self.residual(x, s, mean);
            stats.cycles += 1;
        }
        stats.converged = stats.residual <= tol;
        for l in (1..self.hierarchy.levels()).rev() {
            let (parents, rest) = x.split_at_mut(l);
            let h = &self.hierarchy;
            restrict(
                h.grid(l),
                &rest[0],
                h.grid(l - 1),
                &mut parents[l - 1],
                h.placement(l),
                true,
            );
        }
        self.fill_ghosts(x);
        stats
    }

    /// The volume mean of `s` over the composite cells with an open face.
    fn composite_mean(&self, s: &[Vec<f64>]) -> f64 {
        let (mut sum, mut volume) = (0.0, 0.0);
        for l in 0..self.hierarchy.levels() {
            let g = self.hierarchy.grid(l);
            let v = g.cell_volume();
            let (lo, hi) = g.interior();
            g.for_range(lo, hi, |i, p| {
                if !self.hierarchy.covered(l, p) {
                    sum += s[l][i] * v;
                    volume += v;
                }
            });
            for &i in &self.closed[l] {
                if !self.hierarchy.covered(l, g.unflat(i)) {
                    sum -= s[l][i] * v;
                    volume -= v;
                }
            }
        }
        sum / volume
    }

    /// Writes the composite residual `(s − mean) V − A x` into the working residual `w` (0 on cells
    /// with no open face) and returns its largest density over the composite cells.
    fn residual(&mut self, x: &mut [Vec<f64>], s: &[Vec<f64>], mean: f64) -> f64 {
        let mut w = std::mem::take(&mut self.w);
        self.apply(x, &mut w);
        let mut worst: f64 = 0.0;
        for l in 0..self.hierarchy.levels() {
            let g = self.hierarchy.grid(l);
            let v = g.cell_volume();
            let (lo, hi) = g.interior();
            let (wl, sl) = (&mut w[l], &s[l]);
            g.for_rows(lo, hi, |start, len| {
                for i in start..start + len {
                    wl[i] = (sl[i] - mean) * v - wl[i];
                }
            });
            self.zero_covered(l, wl);
            for &i in &self.closed[l] {
                wl[i] = 0.0;
            }
            g.for_rows(lo, hi, |start, len| {
                for r in &wl[start..start + len] {
                    worst = worst.max(r.abs() / v);
                }
            });
        }
        self.w = w;
        worst
    }

    /// One correction cycle for the residual in `w`; the correction is left in `e`.
    fn cycle(&mut self) {
        let top = self.hierarchy.levels() - 1;
        for e in &mut self.e {
            e.iter_mut().for_each(|v| *v = 0.0);
        }
        let mut e = std::mem::take(&mut self.e);
        let mut w = std::mem::take(&mut self.w);
        let mut rims = std::mem::take(&mut self.rims);
        let mut rho = Vec::new();
        for l in (1..=top).rev() {
            rims[l - 1].set_parent(self.hierarchy.grid(l - 1), None);
            for _ in 0..self.sweeps {
                self.smooth(l, &mut e[l], &w[l], &rims[l - 1]);
            }
            let h = &self.hierarchy;
            let (g, gc, pl) = (h.grid(l), h.grid(l - 1), h.placement(l));
            rims[l - 1].fill(&mut e[l]);
            rho.resize(g.len(), 0.0);
            self.level_apply(l, &e[l], &mut rho);
            for (r, wl) in rho.iter_mut().zip(&w[l]) {
                *r = wl - *r;
            }
            restrict(g, &rho, gc, &mut w[l - 1], pl, false);
            parent_fluxes(g, &e[l], &self.fine_coef[l - 1], gc, pl, |c, flux| {
                w[l - 1][c] -= flux;
            });
        }
        let g0 = self.hierarchy.grid(0).clone();
        let k0 = g0.h.powi(D as i32 - 2);
        let (lo, hi) = g0.interior();
        let mut largest: f64 = 0.0;
        g0.for_range(lo, hi, |i, _| {
            self.b0[i] = w[0][i] / k0;
            largest = largest.max(self.b0[i].abs());
        });
        if largest > 0.0 {
            self.base.solve(&mut e[0], &mut self.b0, 0.0);
        }
        self.sides.fill_scalar(&g0, &mut e[0]);
        for l in 1..=top {
            let (parents, rest) = e.split_at_mut(l);
            let h = &self.hierarchy;
            prolong_add(
                h.grid(l),
                &mut rest[0],
                h.grid(l - 1),
                &parents[l - 1],
                h.placement(l),
            );
            rims[l - 1].set_parent(h.grid(l - 1), Some(&parents[l - 1]));
            for _ in 0..self.sweeps {
                self.smooth(l, &mut rest[0], &w[l], &rims[l - 1]);
            }
        }
        self.rims = rims;
        self.e = e;
        self.w = w;
    }

    /// One red–black Gauss–Seidel sweep of `A_l e = r` on refined level `l` (its own operator on
    /// every cell of its box with an open face), the ghosts filled by `ghosts` (set to the parent
    /// correction) before each colour.
    fn smooth(&self, l: usize, e: &mut [f64], r: &[f64], ghosts: &RimGhosts<D>) {
        let g = self.hierarchy.grid(l);
        let k = g.h.powi(D as i32 - 2);
        let coef = &self.fine_coef[l - 1];
        let (lo, hi) = g.interior();
        for colour in 0..2 {
            ghosts.fill(e);
            // Row by row, every other cell from the row's first cell of this colour.
            g.for_rows(lo, hi, |start, len| {
                let first = (colour + g.unflat(start).iter().sum::<usize>()) % 2;
                for i in (start + first..start + len).step_by(2) {
                    let (mut diag, mut off) = (0.0, 0.0);
                    for d in 0..D {
                        let s = g.stride[d];
                        let (cl, ch) = (coef[d][i], coef[d][i + s]);
                        diag += cl + ch;
                        off += cl * e[i - s] + ch * e[i + s];
                    }
                    if diag > 0.0 {
                        e[i] = (k * off - r[i]) / (k * diag);
                    }
                }
            });
        }
    }

    /// `out = A_l x` with level `l`'s own faces on every interior cell of its box (ghosts of `x`
    /// filled).
    fn level_apply(&self, l: usize, x: &[f64], out: &mut [f64]) {
        let g = self.hierarchy.grid(l);
        let k = g.h.powi(D as i32 - 2);
        let coef: [&[f64]; D] = std::array::from_fn(|d| self.coef(l, d));
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, _| {
            let mut sum = 0.0;
            for d in 0..D {
                let s = g.stride[d];
                sum += coef[d][i + s] * (x[i + s] - x[i]) + coef[d][i] * (x[i - s] - x[i]);
            }
            out[i] = k * sum;
        });
    }

    /// In `out = A_l x` of level `l`, replaces the flux of every cell outside the box of level
    /// `l + 1` through its face with a covered cell by the fine fluxes through that face (ghosts
    /// of `fine` filled).
    fn replace_parent_faces(&self, l: usize, x: &[f64], fine: &[f64], out: &mut [f64]) {
        let h = &self.hierarchy;
        let (g, gf, pl) = (h.grid(l), h.grid(l + 1), h.placement(l + 1));
        let k = g.h.powi(D as i32 - 2);
        parent_faces(g, pl, |d, c, n, face| {
            out[c] -= k * self.coef(l, d)[face] * (x[n] - x[c]);
        });
        parent_fluxes(gf, fine, &self.fine_coef[l], g, pl, |c, flux| {
            out[c] += flux
        });
    }

    /// Sets the cells of level `l` that level `l + 1` covers to zero.
    fn zero_covered(&self, l: usize, out: &mut [f64]) {
        if l + 1 < self.hierarchy.levels() {
            let g = self.hierarchy.grid(l);
            let pl = self.hierarchy.placement(l + 1);
            let lo = std::array::from_fn(|d| pl.lo[d] + GHOST);
            let hi = std::array::from_fn(|d| pl.lo[d] + pl.size[d] + GHOST);
            g.for_range(lo, hi, |i, _| out[i] = 0.0);
        }
    }
}
