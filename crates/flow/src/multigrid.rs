//! Geometric multigrid for the variable-coefficient pressure Poisson equation `∇·(μ₀∇p) = s`.
//!
//! Cell-centred unknowns; face coefficients μ₀ (1 in fluid, 0 in solid, smooth in between) make the
//! immersed body impermeable to the projection. Coarse levels agglomerate 2 cells per direction
//! (a leftover odd cell becomes its own coarse cell), with coarse face coefficients half the sum of the
//! fine ones (the consistent scaling for piecewise-constant prolongation). Smoother: plane-zebra
//! Gauss–Seidel (planes of alternating parity in parallel, lexicographic within a plane), with the
//! half-sweeps before or after a coarse correction run as one wave over the planes; coarsest level:
//! Jacobi-preconditioned conjugate gradients. All equations are in integrated form with unit
//! spacing, `Σ_faces c (x_nb − x) = b`.

use crate::grid::{GHOST, Grid};
use crate::kernels::{
    LANES, SharedSlice, Window, at, colour_wave, colour_wave_steps, fold_lanes, par_fill,
    par_plane_blocks, par_rows_fold, par_rows_max, par_sum, wave_fits,
};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Cells per block of the run residual kernels ([`Level::residual_blocks`]: a stack buffer of this
/// many values).
const BLOCK: usize = 64;

thread_local! {
    /// The fine residual rows of one coarse row during [`Level::restrict_residual`].
    static FINE_ROWS: std::cell::RefCell<[Vec<f64>; 4]> =
        const { std::cell::RefCell::new([const { Vec::new() }; 4]) };
}

/// One level of the hierarchy.
#[cfg_attr(test, derive(Clone))]
struct Level<const D: usize> {
    grid: Grid<D>,
    periodic: [bool; D],
    coef: [Vec<f64>; D],
    /// `1/Σ coef` of each cell, 0 for inactive cells (all faces closed).
    inv_diag: Vec<f64>,
    /// The coefficient of a face in open fluid on this level: 1 on the finest, and each coarser
    /// level sums 2^(D−1) fine faces and halves the sum.
    unit: f64,
    /// The interior of each row along direction 0 cut into runs of cells: [`Run::uniform`] where
    /// every face of every cell has the coefficient `unit`, so the smoother and the residual can
    /// skip the coefficient arrays there (same arithmetic, fewer memory streams).
    runs: RowRuns,
    x: Vec<f64>,
    b: Vec<f64>,
    /// The mean still to be subtracted from `b` on the active cells of the planes of each parity:
    /// the first smoothing sweep does it plane by plane as it reaches them, so it needs no pass of
    /// its own. Everything else that reads `b` settles it first ([`Level::settle_mean`]).
    pending_mean: [Option<f64>; 2],
    /// Residual `b − A x` (stored on the coarsest level only; finer ones form it as they restrict it).
    r: Vec<f64>,
}

/// What a solve did: V-cycles used, the final residual (integrated units) and whether it met the
/// tolerance before the V-cycle cap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    /// V-cycles performed.
    pub cycles: usize,
    /// Largest absolute residual at the end.
    pub residual: f64,
    /// Whether the residual is at or below the tolerance (false when the solve stopped at
    /// [`Poisson::max_cycles`] above it).
    pub converged: bool,
}

/// What the first pass of a solve measures: the sum and count of the right-hand side over active
/// cells (for its mean) and the extremes of the residual before the mean is removed.
#[derive(Clone, Copy)]
struct FirstResidual {
    sum: f64,
    count: f64,
    max: f64,
    min: f64,
}

impl FirstResidual {
    /// Two planes' measurements as one (sums in the order given).
    fn combine(self, other: Self) -> Self {
        Self {
            sum: self.sum + other.sum,
            count: self.count + other.count,
            max: self.max.max(other.max),
            min: self.min.min(other.min),
        }
    }
}

/// The multigrid hierarchy for one grid and its boundary types.
pub struct Poisson<const D: usize> {
    levels: Vec<Level<D>>,
    /// Smoothing sweeps before and after each coarse correction.
    pub sweeps: usize,
    /// Upper bound on V-cycles per solve.
    pub max_cycles: usize,
}

impl<const D: usize> Poisson<D> {
    /// Builds the hierarchy for `grid`; `periodic[d]` marks periodic directions (others are Neumann).
    pub fn new(grid: &Grid<D>, periodic: [bool; D]) -> Self {
        let mut finest = Level::new(grid.clone(), periodic, 1.0);
        finest.x = Vec::new();
        finest.b = Vec::new();
        let mut levels = vec![finest];
        loop {
            let last = &levels[levels.len() - 1].grid;
            if last.cells() <= 64 || last.n.iter().all(|&m| m <= 2) {
                break;
            }
            let n = last.n.map(|m| m.div_ceil(2));
            let Ok(g) = Grid::new(n, last.h * 2.0, last.origin) else {
                break;
            };
            let unit = 0.5 * ((1usize << (D - 1)) as f64 * levels[levels.len() - 1].unit);
            levels.push(Level::new(g, periodic, unit));
        }
        // Only the coarsest level's solver stores a residual.
        let coarsest = levels.len() - 1;
        for level in &mut levels[..coarsest] {
            level.r = Vec::new();
        }
        let mut p = Self {
            levels,
            sweeps: 2,
            max_cycles: 50,
        };
        p.set_coefficients(|_| std::iter::empty());
        p
    }

    /// Face coefficients of the finest level for direction `d` (0 on non-periodic boundary faces).
    pub fn coefficients(&self, d: usize) -> &[f64] {
        &self.levels[0].coef[d]
    }

    /// `u_a ← u_a − k c_a (p_i − p_{i−1})` for every component `a` on its faces `ranges[a]` (a box
    /// of faces `lo..hi` within the interior), with `c_a` the finest face coefficients: the
    /// projection's velocity correction for `k = Δt/h`. The components are corrected row by row
    /// together, so `p` is read once. Runs of uniform cells (coefficient 1 on the finest level) skip
    /// the coefficient array (multiplying by 1 is exact: same bits).
    pub fn subtract_gradient(
        &self,
        k: f64,
        p: &[f64],
        u: &mut [Vec<f64>; D],
        ranges: [([usize; D], [usize; D]); D],
    ) {
        let l0 = &self.levels[0];
        let g = &l0.grid;
        let outer = D - 1;
        let plane = g.stride[outer];
        let (ilo, ihi) = g.interior();
        let outs = u.each_mut().map(|c| &mut c[..]);
        par_plane_blocks(g, outs, 1, |k0, _, mut chunks| {
            let base = k0 * plane;
            let (mut plo, mut phi) = (ilo, ihi);
            plo[outer] = k0;
            phi[outer] = k0 + 1;
            g.for_rows(plo, phi, |first, _| {
                let row = g.unflat(first);
                for (a, chunk) in chunks.iter_mut().enumerate() {
                    let (lo, hi) = ranges[a];
                    if (1..D).any(|d| row[d] < lo[d] || row[d] >= hi[d]) {
                        continue;
                    }
                    let (coef, sa) = (&l0.coef[a][..], g.stride[a]);
                    let (start, stop) = (first + lo[0] - ilo[0], first + hi[0] - ilo[0]);
                    for run in l0.runs.of_row(g, first) {
                        let begin = (first + run.first).max(start);
                        let end = (first + run.last).min(stop);
                        if begin >= end {
                            continue;
                        }
                        let cells = &mut chunk[begin - base..end - base];
                        if run.uniform {
                            for (i, v) in (begin..end).zip(cells) {
                                *v -= k * (at(p, i) - at(p, i - sa));
                            }
                        } else {
                            for (i, v) in (begin..end).zip(cells) {
                                *v -= k * at(coef, i) * (at(p, i) - at(p, i - sa));
                            }
                        }
                    }
                }
            });
        });
    }

    /// Number of levels.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Sets the finest face coefficients — 1 on every interior face, 0 on non-periodic boundary faces,
    /// then `value` at each `(flat index, value)` that `overrides(d)` lists for direction `d` (the
    /// fluid fraction μ₀ of faces near bodies) — and rebuilds the coarse operators.
    pub fn set_coefficients<I>(&mut self, mut overrides: impl FnMut(usize) -> I)
    where
        I: IntoIterator<Item = (usize, f64)>,
    {
        {
            let l = &mut self.levels[0];
            let g = l.grid.clone();
            for d in 0..D {
                let (mut lo, mut hi) = g.interior();
                hi[d] += 1;
                lo[d] = GHOST;
                let n = g.n[d];
                let st = g.stride[d];
                let periodic = l.periodic[d];
                let c = &mut l.coef[d];
                par_fill(&g, c, lo, hi, |i| {
                    let k = (i / st) % g.padded[d];
                    if (k == GHOST || k == n + GHOST) && !periodic {
                        0.0
                    } else {
                        1.0
                    }
                });
                for (i, v) in overrides(d) {
                    c[i] = v;
                }
                if periodic {
                    // The high boundary face is the image of the low one.
                    let (mut plo, mut phi) = g.interior();
                    plo[d] = GHOST;
                    phi[d] = GHOST + 1;
                    g.for_range(plo, phi, |i, _| c[i + n * st] = c[i]);
                }
            }
            l.update_diag();
        }
        for k in 1..self.levels.len() {
            let (fine, coarse) = self.levels.split_at_mut(k);
            coarse[0].restrict_coefficients(&fine[k - 1]);
            coarse[0].update_diag();
        }
    }

    /// Solves `A x = b` on the finest level to `max|b − A x| ≤ tol`, from the initial guess in `x`.
    ///
    /// Both must have the finest grid's padded length. The solve is for `b` less its mean over the
    /// active cells (the part compatible with the singular Neumann/periodic operator); `b` itself
    /// loses the mean only if V-cycles are needed, and is 0 on inactive cells afterwards.
    pub fn solve(&mut self, x: &mut Vec<f64>, b: &mut Vec<f64>, tol: f64) -> SolveStats {
        self.solve_with(x, b, |_, v| v, tol)
    }

    /// [`Poisson::solve`] for the right-hand side `source(i)` of every interior cell, written into
    /// `b` in the pass that also sums it for the mean and measures the first residual.
    pub fn solve_source(
        &mut self,
        x: &mut Vec<f64>,
        b: &mut Vec<f64>,
        source: impl Fn(usize) -> f64 + Sync,
        tol: f64,
    ) -> SolveStats {
        self.solve_with(x, b, |i, _| source(i), tol)
    }

    /// The solve for the right-hand side `source(i, b_i)` (from the value in `b`). One pass writes
    /// it, sums it and measures the first residual; `b` loses its mean only if V-cycles follow.
    fn solve_with(
        &mut self,
        x: &mut Vec<f64>,
        b: &mut Vec<f64>,
        source: impl Fn(usize, f64) -> f64 + Sync,
        tol: f64,
    ) -> SolveStats {
        let l0 = &mut self.levels[0];
        // The finest level works on the caller's arrays (swapped in, not copied).
        std::mem::swap(&mut l0.x, x);
        std::mem::swap(&mut l0.b, b);
        let mut stats = SolveStats {
            cycles: 0,
            residual: 0.0,
            converged: false,
        };
        let first = l0.fill_and_measure(source);
        if first.count > 0.0 {
            let mean = first.sum / first.count;
            // max |t − mean| over the residuals t = b − A x of the uncentred right-hand side.
            stats.residual = (first.max - mean).max(mean - first.min);
            if stats.residual > tol && self.max_cycles > 0 {
                // The first sweep of the first V-cycle subtracts it as it reaches each plane.
                l0.pending_mean = [Some(mean); 2];
            }
        }
        while stats.residual > tol && stats.cycles < self.max_cycles {
            stats.residual = self.vcycle(0, true);
            stats.cycles += 1;
        }
        stats.converged = stats.residual <= tol;
        std::mem::swap(&mut self.levels[0].x, x);
        std::mem::swap(&mut self.levels[0].b, b);
        stats
    }

    /// One V-cycle from level `k` down; returns level `k`'s largest residual after it if `measure`
    /// (measured in the last smoothing wave), else 0.
    fn vcycle(&mut self, k: usize, measure: bool) -> f64 {
        if k + 1 == self.levels.len() {
            self.levels[k].settle_mean();
            self.levels[k].conjugate_gradients(200, 1e-6);
            return 0.0;
        }
        let smooth = |first: usize| [Stage::Smooth(first), Stage::Smooth(1 - first)];
        let mut down = smooth(0).repeat(self.sweeps);
        down.extend([Stage::Wait, Stage::Restrict]);
        let mut up = vec![Stage::Prolong];
        up.extend(smooth(1).repeat(self.sweeps));
        if measure {
            up.push(Stage::Measure);
        }
        {
            let (fine, coarse) = self.levels.split_at_mut(k + 1);
            fine[k].smooth_wave(&down, &mut coarse[0]);
        }
        self.vcycle(k + 1, false);
        let (fine, coarse) = self.levels.split_at_mut(k + 1);
        fine[k].smooth_wave(&up, &mut coarse[0])
    }
}

/// What one stage of a smoothing wave ([`Level::smooth_wave`]) does to each plane it reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Stage {
    /// Adds the coarse correction to the plane ([`Level::prolong_add`]).
    Prolong,
    /// A Gauss–Seidel half-sweep: smooths the plane if it has this parity.
    Smooth(usize),
    /// Nothing: the stage after it reads two planes below its own, so it trails by one more.
    Wait,
    /// At the last child plane of a coarse plane: that plane's restricted residual
    /// ([`Level::restrict_residual`]).
    Restrict,
    /// The plane's largest residual ([`Level::largest_residual`]).
    Measure,
}

impl Stage {
    /// The parity of the planes the stage acts on (`None`: all).
    fn parity(self) -> Option<usize> {
        match self {
            Stage::Smooth(c) => Some(c),
            _ => None,
        }
    }
}

impl<const D: usize> Level<D> {
    fn new(grid: Grid<D>, periodic: [bool; D], unit: f64) -> Self {
        let z = grid.zeros();
        Self {
            unit,
            coef: std::array::from_fn(|_| z.clone()),
            inv_diag: z.clone(),
            runs: RowRuns::default(),
            x: z.clone(),
            b: z.clone(),
            pending_mean: [None; 2],
            r: z,
            grid,
            periodic,
        }
    }

    /// Fills the periodic images of `x`.
    fn wrap_x(&mut self) {
        let mut x = std::mem::take(&mut self.x);
        self.wrap(&mut x);
        self.x = x;
    }

    fn wrap(&self, f: &mut [f64]) {
        for d in 0..D {
            if self.periodic[d] {
                crate::boundary::wrap(&self.grid, d, f);
            }
        }
    }

    fn update_diag(&mut self) {
        let g = &self.grid;
        let (lo, hi) = g.interior();
        let coef = &self.coef;
        par_fill(g, &mut self.inv_diag, lo, hi, |i| {
            let mut s = 0.0;
            for d in 0..D {
                s += coef[d][i] + coef[d][i + g.stride[d]];
            }
            if s > 0.0 { 1.0 / s } else { 0.0 }
        });
        let unit = self.unit;
        self.runs = RowRuns::new(g, |i| {
            (0..D).all(|d| coef[d][i] == unit && coef[d][i + g.stride[d]] == unit)
        });
    }

    /// `(A x)_i` in integrated form.
    #[inline(always)]
    fn apply(&self, x: &[f64], i: usize) -> f64 {
        let mut s = 0.0;
        let xi = at(x, i);
        for d in 0..D {
            let st = self.grid.stride[d];
            let c = &self.coef[d];
            s += at(c, i + st) * (at(x, i + st) - xi) + at(c, i) * (at(x, i - st) - xi);
        }
        s
    }

    /// `out[k] = v[k] − (A x)_{first + k}` for the cells of a uniform run (`out` and `v` of the
    /// run's length), from slices of `x` shifted by each neighbour's stride so the loop vectorises;
    /// the arithmetic of [`Level::apply`] with every coefficient `unit` (same bits).
    #[inline(always)]
    fn uniform_residuals(&self, x: Window<'_>, first: usize, v: &[f64], out: &mut [f64]) {
        let n = out.len();
        let (v, c) = (&v[..n], self.unit);
        let centre = x.slice(first, n);
        let neighbours: [[&[f64]; 2]; D] = std::array::from_fn(|d| {
            let st = self.grid.stride[d];
            [x.slice(first + st, n), x.slice(first - st, n)]
        });
        for k in 0..n {
            let xi = centre[k];
            let mut s = 0.0;
            for [high, low] in &neighbours {
                s += c * (high[k] - xi) + c * (low[k] - xi);
            }
            out[k] = v[k] - s;
        }
    }

    /// `out[k] = v[k] − (A x)_{first + k}` on the active cells of a run with face coefficients, 0
    /// on its inactive ones: [`Level::uniform_residuals`] with the coefficient arrays read as shifted
    /// slices too (the arithmetic of [`Level::apply`], same bits).
    #[inline(always)]
    fn coefficient_residuals(&self, x: Window<'_>, first: usize, v: &[f64], out: &mut [f64]) {
        let n = out.len();
        let v = &v[..n];
        let inv = &self.inv_diag[first..first + n];
        let centre = x.slice(first, n);
        let terms: [[&[f64]; 4]; D] = std::array::from_fn(|d| {
            let (st, c) = (self.grid.stride[d], &self.coef[d]);
            [
                &c[first + st..first + st + n],
                x.slice(first + st, n),
                &c[first..first + n],
                x.slice(first - st, n),
            ]
        });
        for k in 0..n {
            let xi = centre[k];
            let mut s = 0.0;
            for [c_high, high, c_low, low] in &terms {
                s += c_high[k] * (high[k] - xi) + c_low[k] * (low[k] - xi);
            }
            out[k] = if inv[k] > 0.0 { v[k] - s } else { 0.0 };
        }
    }

    /// The residuals of the run `v` starting at flat index `first` ([`Level::uniform_residuals`]
    /// or [`Level::coefficient_residuals`]), in blocks of [`BLOCK`] cells handed to `each` (a stack
    /// buffer, no allocation).
    #[inline(always)]
    fn residual_blocks(
        &self,
        x: Window<'_>,
        first: usize,
        v: &[f64],
        uniform: bool,
        mut each: impl FnMut(&[f64]),
    ) {
        let mut buffer = [0.0; BLOCK];
        for (m, part) in v.chunks(BLOCK).enumerate() {
            let out = &mut buffer[..part.len()];
            self.run_residuals(x, first + m * BLOCK, part, uniform, out);
            each(out);
        }
    }

    /// [`Level::uniform_residuals`] or [`Level::coefficient_residuals`], as the run is uniform or not.
    #[inline(always)]
    fn run_residuals(
        &self,
        x: Window<'_>,
        first: usize,
        v: &[f64],
        uniform: bool,
        out: &mut [f64],
    ) {
        if uniform {
            self.uniform_residuals(x, first, v, out);
        } else {
            self.coefficient_residuals(x, first, v, out);
        }
    }

    /// `1/Σ coef` of a cell all of whose faces have the coefficient `unit`, summed as
    /// [`Level::update_diag`] sums (same bits).
    fn inv_diag_uniform(&self) -> f64 {
        let mut s = 0.0;
        for _ in 0..D {
            s += self.unit + self.unit;
        }
        1.0 / s
    }

    /// Computes `r = b − A x` and returns its largest magnitude over active cells.
    fn residual(&mut self) -> f64 {
        self.settle_mean();
        let mut x = std::mem::take(&mut self.x);
        self.wrap(&mut x);
        let (lo, hi) = self.grid.interior();
        let mut r = std::mem::take(&mut self.r);
        let g = &self.grid;
        let m = par_rows_max(g, &mut r, lo, hi, |start, row| {
            self.residual_row(Window::whole(&x), Window::whole(&self.b), start, row);
            row.iter()
                .fold(0.0, |m: f64, v| if v.abs() > m { v.abs() } else { m })
        });
        self.r = r;
        self.x = x;
        m
    }

    /// `b − A x` on the interior row starting at flat index `start` into `row` (0 on inactive
    /// cells); `x` must have its periodic images filled.
    #[inline(always)]
    fn residual_row(&self, x: Window<'_>, b: Window<'_>, start: usize, row: &mut [f64]) {
        for run in self.runs.of_row(&self.grid, start) {
            let cells = &mut row[run.first..run.last];
            let first = start + run.first;
            let b = b.slice(first, cells.len());
            self.run_residuals(x, first, b, run.uniform, cells);
        }
    }

    /// The largest `|b − A x|` over the active cells of the interior row starting at flat index
    /// `start`, whose right-hand side is `row`.
    #[inline(always)]
    fn row_largest_residual(&self, x: Window<'_>, start: usize, row: &[f64]) -> f64 {
        // Maxima in lanes of consecutive cells (exact in any order), so the uniform runs
        // vectorise.
        let mut lanes = [0.0; LANES];
        for run in self.runs.of_row(&self.grid, start) {
            let first = start + run.first;
            let cells = &row[run.first..run.last];
            // Inactive cells give 0, which leaves the maxima (all ≥ 0) as they are.
            self.residual_blocks(x, first, cells, run.uniform, |t| {
                fold_lanes(t, &mut lanes, |m, t| if t.abs() > m { t.abs() } else { m });
            });
        }
        lanes
            .iter()
            .fold(0.0, |m: f64, &a| if a > m { a } else { m })
    }

    /// Sets `b_i = source(i, b_i)` on active cells and 0 on inactive ones, and measures in the same
    /// pass the sum and count of the active values and the extremes of `b − A x` over them; `x`
    /// gets its periodic images filled first.
    fn fill_and_measure(&mut self, source: impl Fn(usize, f64) -> f64 + Sync) -> FirstResidual {
        let mut x = std::mem::take(&mut self.x);
        self.wrap(&mut x);
        let (lo, hi) = self.grid.interior();
        let mut b = std::mem::take(&mut self.b);
        let g = &self.grid;
        let zero = FirstResidual {
            sum: 0.0,
            count: 0.0,
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
        };
        let first = par_rows_fold(
            g,
            &mut b,
            lo,
            hi,
            |start, row, acc: &mut FirstResidual| {
                for run in self.runs.of_row(g, start) {
                    let first = start + run.first;
                    let cells = &mut row[run.first..run.last];
                    if run.uniform {
                        self.measure_uniform_run(&x, first, cells, &source, acc);
                        continue;
                    }
                    for (k, bi) in cells.iter_mut().enumerate() {
                        let i = first + k;
                        if at(&self.inv_diag, i) <= 0.0 {
                            *bi = 0.0;
                            continue;
                        }
                        let v = source(i, *bi);
                        *bi = v;
                        acc.sum += v;
                        acc.count += 1.0;
                        let t = v - self.apply(&x, i);
                        acc.max = if t > acc.max { t } else { acc.max };
                        acc.min = if t < acc.min { t } else { acc.min };
                    }
                }
            },
            zero,
            FirstResidual::combine,
        );
        self.b = b;
        self.x = x;
        first
    }

    /// [`Level::fill_and_measure`] on a uniform run of `cells` starting at flat index `first`, in
    /// loops that each vectorise but the sum, which keeps the cell order (and so the bits of the
    /// one-loop form): values, their sum, and the residual's extremes in lanes.
    #[inline(always)]
    fn measure_uniform_run(
        &self,
        x: &[f64],
        first: usize,
        cells: &mut [f64],
        source: &impl Fn(usize, f64) -> f64,
        acc: &mut FirstResidual,
    ) {
        for (k, bi) in cells.iter_mut().enumerate() {
            *bi = source(first + k, *bi);
        }
        for v in cells.iter() {
            acc.sum += v;
        }
        acc.count += cells.len() as f64;
        let (mut max, mut min) = ([acc.max; LANES], [acc.min; LANES]);
        self.residual_blocks(Window::whole(x), first, cells, true, |t| {
            fold_lanes(t, &mut max, |m, t| if t > m { t } else { m });
            fold_lanes(t, &mut min, |m, t| if t < m { t } else { m });
        });
        acc.max = max.into_iter().fold(acc.max, f64::max);
        acc.min = min.into_iter().fold(acc.min, f64::min);
    }

    /// Subtracts any [`Level::pending_mean`] from `b` (active cells of the planes still owing it).
    fn settle_mean(&mut self) {
        if self.pending_mean == [None; 2] {
            return;
        }
        let (lo, hi) = self.grid.interior();
        let outer = D - 1;
        let plane = self.grid.stride[outer];
        let mut b = std::mem::take(&mut self.b);
        for k in lo[outer]..hi[outer] {
            if let Some(mean) = self.pending_mean[k % 2] {
                self.centre_plane(&mut b[k * plane..(k + 1) * plane], k, mean);
            }
        }
        self.b = b;
        self.pending_mean = [None; 2];
    }

    /// `b ← b − mean` on the active interior cells of plane `k` (outermost direction), given as
    /// `bk`, the plane's slice of `b`.
    fn centre_plane(&self, bk: &mut [f64], k: usize, mean: f64) {
        let g = &self.grid;
        let (mut plo, mut phi) = g.interior();
        let outer = D - 1;
        let base = k * g.stride[outer];
        plo[outer] = k;
        phi[outer] = k + 1;
        let inv = &self.inv_diag;
        g.for_rows(plo, phi, |start, len| {
            let cells = &mut bk[start - base..start - base + len];
            for (v, &d) in cells.iter_mut().zip(&inv[start..start + len]) {
                if d > 0.0 {
                    *v -= mean;
                }
            }
        });
    }

    /// The largest `|b − A x|` over active cells, without storing the residual.
    fn largest_residual(&mut self) -> f64 {
        self.settle_mean();
        let mut x = std::mem::take(&mut self.x);
        self.wrap(&mut x);
        let (lo, hi) = self.grid.interior();
        let mut b = std::mem::take(&mut self.b);
        let g = &self.grid;
        let m = par_rows_max(g, &mut b, lo, hi, |start, row| {
            self.row_largest_residual(Window::whole(&x), start, row)
        });
        self.b = b;
        self.x = x;
        m
    }

    fn remove_mean(&self, b: &mut [f64]) {
        let (lo, hi) = self.grid.interior();
        let [s, c] = par_sum(&self.grid, lo, hi, |i| {
            if self.inv_diag[i] > 0.0 {
                [b[i], 1.0]
            } else {
                [0.0, 0.0]
            }
        });
        if c > 0.0 {
            let mean = s / c;
            let inv = &self.inv_diag;
            crate::kernels::par_update(&self.grid, b, lo, hi, |i, v| {
                if inv[i] > 0.0 { v - mean } else { 0.0 }
            });
        }
    }

    /// One half-sweep of plane-zebra Gauss–Seidel over the planes of parity `colour`.
    fn gauss_seidel(&mut self, colour: usize) {
        let mut x = std::mem::take(&mut self.x);
        self.wrap(&mut x);
        let mut b = std::mem::take(&mut self.b);
        {
            let (lo, hi) = self.grid.interior();
            let (shared, shared_b) = (SharedSlice::new(&mut x), SharedSlice::new(&mut b));
            let pending = self.pending_mean[colour];
            // A wave of one stage: the planes of one parity, in parallel. Its planes beside the
            // periodic wrap read the images filled above, not each other, so the wave need not
            // treat the ends as neighbours (and an odd periodic count is fine).
            colour_wave(lo, hi, &[Some(colour)], false, |_, k| {
                // SAFETY: during this half-sweep plane k is written by this task only, and planes
                // k ± 1 (the other parity) are written by no task; of `b`, each task touches its
                // own plane.
                unsafe { self.smooth_plane(&shared, &shared_b, k, pending) }
            });
        }
        self.x = x;
        self.b = b;
        self.pending_mean[colour] = None;
    }

    /// The `stages` one after another in effect, in one pass over the planes ([`colour_wave`]):
    /// each plane is worked on with the same neighbours as in [`Level::stages_in_turn`], so the
    /// bits are the same, while `x` and `b` stream through memory once. `coarse` is the next
    /// coarser level (for [`Stage::Prolong`] and [`Stage::Restrict`]). Returns the largest residual
    /// if a stage measures it, else 0.
    ///
    /// The wave keeps the periodic images current plane by plane (a full wrap per half-sweep would
    /// see planes of later stages). Where the planes are too few for it, or an odd periodic count
    /// makes the first and last plane one parity, the stages run in turn.
    fn smooth_wave(&mut self, stages: &[Stage], coarse: &mut Level<D>) -> f64 {
        let g = &self.grid;
        let (lo, hi) = g.interior();
        let outer = D - 1;
        let plane = g.stride[outer];
        let periodic = self.periodic[outer];
        if !wave_fits(lo, hi, stages.len(), periodic) {
            return self.stages_in_turn(stages, coarse);
        }
        // A pending mean is subtracted by the first half-sweep of its parity; without one, first.
        if (0..2).any(|c| self.pending_mean[c].is_some() && !stages.contains(&Stage::Smooth(c))) {
            self.settle_mean();
        }
        let mut x = std::mem::take(&mut self.x);
        if stages.first() != Some(&Stage::Prolong) {
            // (A first prolongation refreshes every image as it goes.)
            self.wrap(&mut x);
        }
        let mut b = std::mem::take(&mut self.b);
        let restricting = stages.contains(&Stage::Restrict);
        let mut coarse_b = if restricting {
            std::mem::take(&mut coarse.b)
        } else {
            Vec::new()
        };
        let largest = AtomicU64::new(0.0f64.to_bits());
        {
            let shared = SharedSlice::new(&mut x);
            let shared_b = SharedSlice::new(&mut b);
            let shared_coarse_b = SharedSlice::new(&mut coarse_b);
            let pending: Vec<Option<f64>> = (0..stages.len())
                .map(|s| match stages[s] {
                    Stage::Smooth(c) if !stages[..s].contains(&stages[s]) => self.pending_mean[c],
                    _ => None,
                })
                .collect();
            let parities: Vec<Option<usize>> = stages.iter().map(|s| s.parity()).collect();
            let (level, coarse) = (&*self, &*coarse);
            let single = |s: usize, k: usize| {
                // SAFETY: `colour_wave` runs (s, k) after every earlier stage is done with planes
                // k − 1 ..= k + 1, and calls that run at once lie 1 + s + s′ planes apart or more. A
                // call writes plane k (and its periodic image beside plane hi or lo − 1, which only
                // stage-0 calls at lo or hi − 1 read) and reads planes k − 1 ..= k + 1, the
                // restriction (stage 5 or later) k − 2 too. So a write and a read of one plane at
                // once would need two stage-0 calls side by side, of different parities when they
                // smooth, or plane-local when they prolong.
                unsafe {
                    match stages[s] {
                        Stage::Smooth(_) => {
                            level.smooth_plane(&shared, &shared_b, k, pending[s]);
                            level.refresh_images(&shared, k);
                        }
                        Stage::Prolong => {
                            level.prolong_plane(coarse, k, shared.plane(k, plane));
                            level.refresh_images(&shared, k);
                        }
                        Stage::Wait => {}
                        Stage::Restrict => {
                            let last_child = (k - lo[outer]) % 2 == 1 || k + 1 == hi[outer];
                            if last_child {
                                let x = shared.window(k - 2, 4, plane);
                                let b = shared_b.window(k - 1, 2, plane);
                                let kc = (k - GHOST) / 2 + GHOST;
                                let cplane = coarse.grid.stride[outer];
                                let cb = shared_coarse_b.plane(kc, cplane);
                                coarse.restrict_plane(level, x, b, kc, cb);
                            }
                        }
                        Stage::Measure => {
                            let x = shared.window(k - 1, 3, plane);
                            let b = shared_b.window(k, 1, plane);
                            let m = level.plane_largest_residual(x, b, k);
                            largest.fetch_max(m.to_bits(), Ordering::Relaxed);
                        }
                    }
                }
            };
            colour_wave_steps(lo, hi, &parities, periodic, |calls| {
                let mut i = 0;
                while i < calls.len() {
                    // In 2D, ROWS smoothing stages side by side at one wave front are ROWS
                    // consecutive rows, each behind the one above it: swept together if they can be.
                    let group = calls.get(i..i + ROWS).filter(|group| {
                        group
                            .iter()
                            .all(|&(s, _)| matches!(stages[s], Stage::Smooth(_)))
                    });
                    // SAFETY: the calls of the group are the calls of `single` at one wave front:
                    // they write their rows, read the rows beside them, and run in an order that
                    // keeps each stage's cells behind the stage before (see `smooth_rows_stacked`).
                    if let Some(group) = group
                        && unsafe { level.smooth_rows_stacked(&shared, &shared_b, group, &pending) }
                    {
                        i += ROWS;
                        continue;
                    }
                    single(calls[i].0, calls[i].1);
                    i += 1;
                }
            });
        }
        self.x = x;
        self.b = b;
        if restricting {
            coarse.b = coarse_b;
            coarse.x.iter_mut().for_each(|v| *v = 0.0);
        }
        for stage in stages {
            if let Stage::Smooth(c) = *stage {
                self.pending_mean[c] = None;
            }
        }
        f64::from_bits(largest.into_inner())
    }

    /// The `stages` of a [`Level::smooth_wave`] one after another, each over all planes.
    fn stages_in_turn(&mut self, stages: &[Stage], coarse: &mut Level<D>) -> f64 {
        let mut largest = 0.0;
        for stage in stages {
            match *stage {
                Stage::Prolong => self.prolong_add(coarse),
                Stage::Smooth(c) => self.gauss_seidel(c),
                Stage::Wait => {}
                Stage::Restrict => {
                    self.wrap_x();
                    self.settle_mean();
                    coarse.restrict_residual(self);
                }
                Stage::Measure => largest = self.largest_residual(),
            }
        }
        largest
    }

    /// After plane `k` of `x` changed in a wave: its periodic images within the plane, and across
    /// the outermost direction if it is one of the planes the ghost planes mirror.
    ///
    /// # Safety
    /// While it runs, no other thread may touch plane `k` or its image across the outermost
    /// direction.
    unsafe fn refresh_images(&self, x: &SharedSlice<'_>, k: usize) {
        let g = &self.grid;
        let (lo, hi) = g.interior();
        let outer = D - 1;
        let (plane, n) = (g.stride[outer], g.n[outer]);
        // SAFETY: the caller's contract.
        let xk = unsafe { x.plane(k, plane) };
        for d in 0..outer {
            if self.periodic[d] {
                crate::boundary::wrap(g, d, xk);
            }
        }
        if self.periodic[outer] {
            let image = if k < lo[outer] + GHOST {
                Some(k + n)
            } else if k + GHOST >= hi[outer] {
                Some(k - n)
            } else {
                None
            };
            if let Some(image) = image {
                // SAFETY: the caller's contract.
                unsafe { x.plane(image, plane) }.copy_from_slice(xk);
            }
        }
    }

    /// Smooths a 2D wave front of [`ROWS`] smoothing calls `calls` (stage s at row k, each at the
    /// row below the one before) together: each row's pending mean, then the coefficient runs at
    /// the rows' starts from the top row down, the uniform middles side by side
    /// ([`smooth_stacked_middles`]), the runs at the ends from the top down, and the rows'
    /// periodic images. Every cell comes after its neighbours' updates of earlier stages and
    /// before those of later ones, so the bits are those of the calls in turn. Returns `false`,
    /// touching nothing, where the rows are not consecutive or their runs differ in shape or
    /// leave too short a middle.
    ///
    /// # Safety
    /// While it runs, no other thread may write the rows `k − 1 ..= k + 1` of any call, read
    /// their rows `k` of `x`, or touch those rows of `b`.
    unsafe fn smooth_rows_stacked(
        &self,
        x: &SharedSlice<'_>,
        b: &SharedSlice<'_>,
        calls: &[(usize, usize)],
        pending: &[Option<f64>],
    ) -> bool {
        let g = &self.grid;
        let top = calls[0].1;
        if D != 2 || calls.len() != ROWS || calls.iter().enumerate().any(|(i, c)| c.1 + i != top) {
            return false;
        }
        let bottom = top + 1 - ROWS;
        let (lo, hi) = g.interior();
        let len = hi[0] - lo[0];
        let plane = g.stride[D - 1];
        let ends_of = |k: usize| {
            let mut p = lo;
            p[D - 1] = k;
            row_ends(self.runs.of_row(g, g.flat(p)), len)
        };
        let Some((p, s)) = ends_of(top) else {
            return false;
        };
        if (bottom..top).any(|k| ends_of(k) != Some((p, s))) {
            return false;
        }
        for &(stage, k) in calls {
            if let Some(mean) = pending[stage] {
                // SAFETY: the caller's contract (row k of `b` is this call's).
                self.centre_plane(unsafe { b.plane(k, plane) }, k, mean);
            }
        }
        let (c, inv_c) = (self.unit, self.inv_diag_uniform());
        let (coef, inv) = (&self.coef, &self.inv_diag[..]);
        {
            // SAFETY: the caller's contract.
            let (rows, below, above) = unsafe { x.planes_with_neighbours(bottom, ROWS, plane) };
            // SAFETY: the caller's contract.
            let bw = unsafe { b.window(bottom, ROWS, plane) };
            let brows = bw.slice(bottom * plane, ROWS * plane);
            // The coefficient runs of one end of every row, from the top row down.
            let ends = |rows: &mut [f64], first: usize, count: usize| {
                for j in (0..ROWS).rev() {
                    let (lower, rest) = rows.split_at_mut(j * plane);
                    let (xk, upper) = rest.split_at_mut(plane);
                    let mut sweep = SweepPlane {
                        g,
                        xk,
                        below: if j > 0 {
                            &lower[(j - 1) * plane..]
                        } else {
                            below
                        },
                        above: if j + 1 < ROWS { &upper[..plane] } else { above },
                        b: &brows[j * plane..(j + 1) * plane],
                        base: (bottom + j) * plane,
                    };
                    sweep.smooth_run(first, count, false, (c, inv_c), coef, inv);
                }
            };
            let first = lo[0];
            ends(rows, first, p);
            let middle = len - p - s;
            let m0 = first + p;
            if c == 1.0 {
                smooth_stacked_middles(rows, below, above, brows, plane, m0, middle, |v| v, inv_c);
            } else {
                let scale = |v| c * v;
                smooth_stacked_middles(rows, below, above, brows, plane, m0, middle, scale, inv_c);
            }
            ends(rows, m0 + middle, s);
        }
        for &(_, k) in calls {
            // SAFETY: the caller's contract.
            unsafe { self.refresh_images(x, k) };
        }
        true
    }

    /// The largest `|b − A x|` over the active cells of plane `k` (outermost direction), from
    /// windows holding planes `k − 1 ..= k + 1` of `x` and plane `k` of `b`.
    fn plane_largest_residual(&self, x: Window<'_>, b: Window<'_>, k: usize) -> f64 {
        let g = &self.grid;
        let (mut plo, mut phi) = g.interior();
        plo[D - 1] = k;
        phi[D - 1] = k + 1;
        let mut largest = 0.0;
        g.for_rows(plo, phi, |start, len| {
            largest = f64::max(
                largest,
                self.row_largest_residual(x, start, b.slice(start, len)),
            );
        });
        largest
    }

    /// Smooths plane `k` of `x` (lexicographic within the plane) against `b`, first subtracting
    /// `pending` from the plane's active right-hand side values if given.
    ///
    /// # Safety
    /// While it runs, no other thread may write planes `k − 1`, `k`, `k + 1` of `x`, read plane `k`
    /// of `x`, or touch plane `k` of `b`.
    unsafe fn smooth_plane(
        &self,
        x: &SharedSlice<'_>,
        b: &SharedSlice<'_>,
        k: usize,
        pending: Option<f64>,
    ) {
        let g = &self.grid;
        let (lo, hi) = g.interior();
        let outer = D - 1;
        let plane = g.stride[outer];
        let (coef, inv) = (&self.coef, &self.inv_diag[..]);
        let runs = &self.runs;
        let (c, inv_c) = (self.unit, self.inv_diag_uniform());
        // SAFETY: the caller's contract.
        let (xk, below, above) = unsafe { x.planes_with_neighbours(k, 1, plane) };
        let bk = unsafe { b.plane(k, plane) };
        if let Some(mean) = pending {
            self.centre_plane(bk, k, mean);
        }
        let base = k * plane;
        let mut sweep = SweepPlane {
            g,
            xk,
            below,
            above,
            b: bk,
            base,
        };
        let mut plo = lo;
        let mut phi = hi;
        plo[outer] = k;
        phi[outer] = k + 1;
        // Consecutive rows of one shape (a uniform middle between coefficient ends of the same
        // lengths) wait here and are swept together, in groups of `ROWS`.
        let mut group = RowGroup {
            first: 0,
            count: 0,
            ends: (0, 0),
        };
        let len = hi[0] - lo[0];
        let sweep_group = |sweep: &mut SweepPlane<'_, D>, group: &RowGroup| {
            sweep.smooth_group(group, len, (c, inv_c), coef, inv);
        };
        g.for_rows(plo, phi, |start, len| {
            let row = runs.of_row(g, start);
            let fits = row_ends(row, len).filter(|_| D >= 3);
            if group.count > 0 && (fits != Some(group.ends) || group.count == ROWS) {
                sweep_group(&mut sweep, &group);
                group.count = 0;
            }
            if let Some(ends) = fits {
                if group.count == 0 {
                    group = RowGroup {
                        first: start - base,
                        count: 0,
                        ends,
                    };
                }
                group.count += 1;
                return;
            }
            for run in row {
                let (l0, len) = (start - base + run.first, run.last - run.first);
                sweep.smooth_run(l0, len, run.uniform, (c, inv_c), coef, inv);
            }
        });
        if group.count > 0 {
            sweep_group(&mut sweep, &group);
        }
    }

    /// A full sweep as two half-sweeps one after another (the reference the wave must match).
    #[cfg(test)]
    fn smooth(&mut self) {
        self.gauss_seidel(0);
        self.gauss_seidel(1);
    }

    /// [`Level::smooth`] in the reverse parity order.
    #[cfg(test)]
    fn smooth_reverse(&mut self) {
        self.gauss_seidel(1);
        self.gauss_seidel(0);
    }

    fn restrict_coefficients(&mut self, fine: &Level<D>) {
        let g = self.grid.clone();
        let fg = &fine.grid;
        for d in 0..D {
            let (lo, mut hi) = g.interior();
            hi[d] += 1;
            let coef = &fine.coef[d];
            par_fill(&g, &mut self.coef[d], lo, hi, |i| {
                let j = g.unflat(i);
                let mut s = 0.0;
                let mut jj = j;
                // Coarse low face of cell j in d: fine faces at fine index 2(j−G)+G in d.
                let kd = j[d] - GHOST;
                jj[d] = GHOST;
                for m in 0..(1usize << D) {
                    if (m >> d) & 1 == 1 {
                        continue;
                    }
                    let mut p = [0; D];
                    let mut ok = true;
                    for t in 0..D {
                        let c = if t == d {
                            2 * kd
                        } else {
                            2 * (jj[t] - GHOST) + ((m >> t) & 1)
                        };
                        if (t != d && c >= fg.n[t]) || (t == d && c > fg.n[t]) {
                            ok = false;
                        }
                        p[t] = c + GHOST;
                    }
                    if ok {
                        s += coef[fg.flat(p)];
                    }
                }
                0.5 * s
            });
            if self.periodic[d] {
                // The high boundary face is the image of the low one. With an odd fine count the
                // last coarse cell is a single fine cell, and the formula above finds no fine face
                // at 2·n_c; without this copy the operator would lose its symmetry across the wrap.
                let (n, st) = (g.n[d], g.stride[d]);
                let c = &mut self.coef[d];
                let (mut plo, mut phi) = g.interior();
                plo[d] = GHOST;
                phi[d] = GHOST + 1;
                g.for_range(plo, phi, |i, _| c[i + n * st] = c[i]);
            }
        }
    }

    /// Sets this level's right-hand side to the sum of the fine residual `b − A x` over each cell's
    /// children, and its `x` to 0. The fine residual is formed row by row as it is summed, never
    /// stored; the fine `x` must have its periodic images filled.
    fn restrict_residual(&mut self, fine: &Level<D>) {
        let (lo, hi) = self.grid.interior();
        let (x, b) = (Window::whole(&fine.x), Window::whole(&fine.b));
        let mut cb = std::mem::take(&mut self.b);
        crate::kernels::par_rows(&self.grid, &mut cb, lo, hi, |start, row| {
            self.restrict_row(fine, x, b, start, row);
        });
        self.b = cb;
        self.x.iter_mut().for_each(|v| *v = 0.0);
    }

    /// The row of this (coarse) level starting at flat index `start`: each cell's value is the sum
    /// of the fine residual `b − A x` over its children, from the fine level's `x` and `b`.
    #[inline(always)]
    fn restrict_row(
        &self,
        fine: &Level<D>,
        x: Window<'_>,
        b: Window<'_>,
        start: usize,
        row: &mut [f64],
    ) {
        let fg = &fine.grid;
        let j = self.grid.unflat(start);
        let child0 = fg.flat(j.map(|c| 2 * (c - GHOST) + GHOST));
        // The fine rows of this row's children (across directions ≥ 1) that exist, and their
        // residuals (in a buffer each thread keeps).
        FINE_ROWS.with_borrow_mut(|residuals| {
            let mut count = 0;
            for m in 0..(1usize << (D - 1)) {
                let mut off = 0;
                let mut ok = true;
                for d in 1..D {
                    if (m >> (d - 1)) & 1 == 1 {
                        ok &= 2 * (j[d] - GHOST) + 1 < fg.n[d];
                        off += fg.stride[d];
                    }
                }
                if ok {
                    let buffer: &mut Vec<f64> = &mut residuals[count];
                    buffer.resize(fg.n[0], 0.0);
                    fine.residual_row(x, b, child0 + off, buffer);
                    count += 1;
                }
            }
            for (k, v) in row.iter_mut().enumerate() {
                let pair = 2 * (j[0] - GHOST + k) + 1 < fg.n[0];
                let mut s = 0.0;
                for r in &residuals[..count] {
                    s += r[2 * k];
                    if pair {
                        s += r[2 * k + 1];
                    }
                }
                *v = s;
            }
        });
    }

    /// [`Level::restrict_residual`] into plane `kc` (outermost direction) of this level's `b`,
    /// given as `bk`, from windows of the fine `x` and `b` holding the planes it reads.
    fn restrict_plane(
        &self,
        fine: &Level<D>,
        x: Window<'_>,
        b: Window<'_>,
        kc: usize,
        bk: &mut [f64],
    ) {
        let g = &self.grid;
        let (mut plo, mut phi) = g.interior();
        plo[D - 1] = kc;
        phi[D - 1] = kc + 1;
        let base = kc * g.stride[D - 1];
        g.for_rows(plo, phi, |start, len| {
            self.restrict_row(fine, x, b, start, &mut bk[start - base..start - base + len]);
        });
    }

    /// Adds the coarse correction, constant over each coarse cell's children, to `x`.
    fn prolong_add(&mut self, coarse: &Level<D>) {
        let (lo, hi) = self.grid.interior();
        let outer = D - 1;
        let plane = self.grid.stride[outer];
        let mut x = std::mem::take(&mut self.x);
        x.par_chunks_mut(plane)
            .enumerate()
            .filter(|(k, _)| *k >= lo[outer] && *k < hi[outer])
            .for_each(|(k, xk)| self.prolong_plane(coarse, k, xk));
        self.x = x;
    }

    /// [`Level::prolong_add`] on plane `k` (outermost direction), given as `xk`.
    fn prolong_plane(&self, coarse: &Level<D>, k: usize, xk: &mut [f64]) {
        let g = &self.grid;
        let (mut plo, mut phi) = g.interior();
        let outer = D - 1;
        let base = k * g.stride[outer];
        plo[outer] = k;
        phi[outer] = k + 1;
        let (cg, cx) = (&coarse.grid, &coarse.x);
        g.for_rows(plo, phi, |start, len| {
            let p = g.unflat(start);
            let j = cg.flat(p.map(|c| (c - GHOST) / 2 + GHOST));
            let row = &mut xk[start - base..start - base + len];
            for (m, v) in row.iter_mut().enumerate() {
                *v += cx[j + m / 2];
            }
        });
    }

    /// Jacobi-preconditioned CG on this level, to a relative residual `rel` or `iters` iterations.
    fn conjugate_gradients(&mut self, iters: usize, rel: f64) {
        let g = self.grid.clone();
        let (lo, hi) = g.interior();
        let mut b = std::mem::take(&mut self.b);
        self.remove_mean(&mut b);
        self.b = b;
        self.residual();
        let dot = |a: &[f64], c: &[f64]| par_sum(&g, lo, hi, |i| [a[i] * c[i]])[0];
        let precond = |r: &[f64], z: &mut [f64], inv: &[f64]| {
            par_fill(&g, z, lo, hi, |i| r[i] * inv[i]);
        };
        let mut z = g.zeros();
        precond(&self.r, &mut z, &self.inv_diag);
        let mut dir = z.clone();
        let mut rz = dot(&self.r, &z);
        let r0 = dot(&self.r, &self.r).sqrt();
        if r0 == 0.0 {
            return;
        }
        let mut q = g.zeros();
        for _ in 0..iters {
            self.wrap(&mut dir);
            // q = −A dir (A is negative semi-definite; −A is the SPD operator).
            par_fill(&g, &mut q, lo, hi, |i| {
                if self.inv_diag[i] > 0.0 {
                    -self.apply(&dir, i)
                } else {
                    0.0
                }
            });
            let dq = dot(&dir, &q);
            if dq <= 0.0 {
                break;
            }
            let alpha = rz / dq;
            // x −= alpha dir  (we solve −A x = −b, residual r = b − A x)
            let (x, r) = (&mut self.x, &mut self.r);
            crate::kernels::par_update(&g, x, lo, hi, |i, v| v - alpha * dir[i]);
            crate::kernels::par_update(&g, r, lo, hi, |i, v| v - alpha * q[i]);
            let rn = dot(&self.r, &self.r).sqrt();
            if rn <= rel * r0 {
                break;
            }
            precond(&self.r, &mut z, &self.inv_diag);
            let rz_new = dot(&self.r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            crate::kernels::par_update(&g, &mut dir, lo, hi, |i, v| z[i] + beta * v);
        }
    }
}

/// A run of cells `first..last` (offsets from the row's first interior cell) of one row.
#[derive(Clone, Copy, Debug)]
struct Run {
    first: usize,
    last: usize,
    /// Every face of every cell of the run has coefficient 1.
    uniform: bool,
}

/// The interior of every row along direction 0 cut into maximal runs of cells that are uniform or
/// not (compressed-row layout: the runs of row `r` are `runs[start[r]..start[r + 1]]`).
#[derive(Clone, Debug, Default)]
struct RowRuns {
    start: Vec<usize>,
    runs: Vec<Run>,
}

impl RowRuns {
    /// Cuts the interior rows of `g` by `uniform(flat index)`.
    fn new<const D: usize>(g: &Grid<D>, uniform: impl Fn(usize) -> bool) -> Self {
        let rows = g.len() / g.padded[0];
        let mut start = vec![0; rows + 1];
        let mut runs = Vec::new();
        let (lo, hi) = g.interior();
        let mut row = 0;
        g.for_rows(lo, hi, |first, len| {
            let r = first / g.padded[0];
            while row < r {
                row += 1;
                start[row] = runs.len();
            }
            let mut k = 0;
            while k < len {
                let flag = uniform(first + k);
                let begin = k;
                while k < len && uniform(first + k) == flag {
                    k += 1;
                }
                runs.push(Run {
                    first: begin,
                    last: k,
                    uniform: flag,
                });
            }
        });
        while row < rows {
            row += 1;
            start[row] = runs.len();
        }
        Self { start, runs }
    }

    /// The runs of the row whose first interior cell is at flat index `first`, with offsets
    /// relative to it.
    fn of_row<const D: usize>(&self, g: &Grid<D>, first: usize) -> &[Run] {
        let r = first / g.padded[0];
        &self.runs[self.start[r]..self.start[r + 1]]
    }
}

/// Rows a Gauss–Seidel plane sweep interleaves ([`SweepPlane::smooth_rows_uniform`]).
const ROWS: usize = 4;

/// The lengths `(p, s)` of the coefficient runs before and after the uniform middle of a row of
/// `len` cells with runs `row`, if it has that shape and its middle holds at least [`ROWS`]
/// cells: the rows that can be swept side by side.
fn row_ends(row: &[Run], len: usize) -> Option<(usize, usize)> {
    let ends = match *row {
        [m] if m.uniform => Some((0, 0)),
        [e, m] if m.uniform => Some((e.last, 0)),
        [m, e] if m.uniform => Some((0, len - e.first)),
        [e, m, f] if m.uniform => Some((e.last, len - f.first)),
        _ => None,
    };
    ends.filter(|(p, s)| len >= p + s + ROWS)
}

/// Gauss–Seidel on the middles (`len ≥ ROWS` cells from local offset `l0`, uniform coefficient
/// as `scale`, `inv = 1/Σ c`) of `ROWS` consecutive rows of a 2D level held in `rows` (ascending,
/// `plane` values each), the top row's stage first: row `ROWS − 1 − i` is the `i`-th stage of a
/// wave front, so it reads the new values of the row above (one stage earlier) and the old ones
/// of the row below (one stage later). `below` and `above` are the rows beside the stack, `b` its
/// right-hand side rows. Each row runs one cell behind the row above it, so every cell still
/// comes after its neighbour above and before its neighbour below, as when the stages run in
/// turn: the same bits, with the rows' serial chains side by side. The arithmetic is
/// [`SweepPlane::smooth_rows_uniform`]'s in 2D.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn smooth_stacked_middles(
    rows: &mut [f64],
    below: &[f64],
    above: &[f64],
    b: &[f64],
    plane: usize,
    l0: usize,
    len: usize,
    scale: impl Fn(f64) -> f64,
    inv: f64,
) {
    let mut left: [f64; ROWS] = std::array::from_fn(|i| rows[(ROWS - 1 - i) * plane + l0 - 1]);
    let mut cell = |i: usize, l: usize| {
        let j = ROWS - 1 - i;
        let row = j * plane;
        let up = if j + 1 < ROWS {
            at(rows, row + plane + l)
        } else {
            at(above, l)
        };
        let down = if j > 0 {
            at(rows, row - plane + l)
        } else {
            at(below, l)
        };
        let mut s = scale(at(rows, row + l + 1)) - at(b, row + l);
        s += scale(up) + scale(down);
        let v = (s + scale(left[i])) * inv;
        rows[row + l] = v;
        left[i] = v;
    };
    staggered::<ROWS>(len, |i, m| cell(i, l0 + m));
}

/// The order of `R` rows of `len ≥ R` cells swept side by side, each one cell behind the row
/// before it: `cell(r, m)` for cell `m` of row `r`, step `t` visiting cell `t − r` of every row
/// that has one.
#[inline(always)]
fn staggered<const R: usize>(len: usize, mut cell: impl FnMut(usize, usize)) {
    for t in 0..R - 1 {
        for r in 0..=t {
            cell(r, t - r);
        }
    }
    for t in R - 1..len {
        for r in 0..R {
            cell(r, t - r);
        }
    }
    for t in len..len + R - 1 {
        for r in t + 1 - len..R {
            cell(r, t - r);
        }
    }
}

/// Consecutive rows (direction 1) of one plane waiting to be swept together: `count` rows from
/// local offset `first`, each a uniform run between coefficient runs of `ends = (p, s)` cells.
struct RowGroup {
    first: usize,
    count: usize,
    ends: (usize, usize),
}

/// One plane of a Gauss–Seidel half-sweep: its values `xk` (written), the read-only neighbouring
/// planes `below` and `above` of the outermost direction, the plane's right-hand side `b` and its flat
/// offset `base` into the full-size arrays. Taking the planes as separate slices lets
/// the compiler keep every pointer in registers across the stores.
struct SweepPlane<'a, const D: usize> {
    g: &'a Grid<D>,
    xk: &'a mut [f64],
    below: &'a [f64],
    above: &'a [f64],
    b: &'a [f64],
    base: usize,
}

impl<const D: usize> SweepPlane<'_, D> {
    /// Gauss–Seidel along the row at local offsets `l0..l0 + len` with the face coefficients
    /// `coef` and the inverse diagonal `inv` (full size).
    #[inline(always)]
    fn smooth_row(&mut self, l0: usize, len: usize, coef: &[Vec<f64>; D], inv: &[f64]) {
        let Self {
            g,
            xk,
            below,
            above,
            b,
            base,
        } = self;
        let outer = D - 1;
        let so = g.stride[outer];
        let c0 = &coef[0][..];
        let co = &coef[outer][..];
        let mut left = xk[l0 - 1];
        for l in l0..l0 + len {
            let i = *base + l;
            let mut s = at(c0, i + 1) * at(xk, l + 1) - at(b, l);
            for d in 1..outer {
                let st = g.stride[d];
                let c = &coef[d];
                s += at(c, i + st) * at(xk, l + st) + at(c, i) * at(xk, l - st);
            }
            if outer > 0 {
                s += at(co, i + so) * at(above, l) + at(co, i) * at(below, l);
            }
            // The just-updated left neighbour enters last, keeping the serial chain short.
            let v = (s + at(c0, i) * left) * at(inv, i);
            xk[l] = v;
            left = v;
        }
    }

    /// Gauss–Seidel on one run of `len` cells from local offset `l0`: uniform (every face
    /// coefficient `c`, `inv_c = 1/Σ c`) or with the face coefficients `coef` and inverse diagonal
    /// `inv` (full size).
    #[inline(always)]
    fn smooth_run(
        &mut self,
        l0: usize,
        len: usize,
        uniform: bool,
        (c, inv_c): (f64, f64),
        coef: &[Vec<f64>; D],
        inv: &[f64],
    ) {
        if uniform {
            self.smooth_rows_with::<1>(l0, len, (c, inv_c));
        } else {
            self.smooth_row(l0, len, coef, inv);
        }
    }

    /// [`SweepPlane::smooth_rows_uniform`] with the coefficient `c` as a product, or left out on
    /// the finest level (`c = 1`, exact), which keeps a multiplication out of the serial chain.
    #[inline(always)]
    fn smooth_rows_with<const R: usize>(&mut self, l0: usize, len: usize, (c, inv_c): (f64, f64)) {
        if c == 1.0 {
            self.smooth_rows_uniform::<R>(l0, len, |v| v, inv_c);
        } else {
            self.smooth_rows_uniform::<R>(l0, len, |v| c * v, inv_c);
        }
    }

    /// Sweeps a [`RowGroup`] of rows of `len` cells. A full group goes end pieces first, row by
    /// row, then the uniform middles interleaved ([`SweepPlane::smooth_rows_uniform`]), then the
    /// far ends row by row: every cell still comes after its neighbours before it in the row and
    /// in the row before, and before those after it, so the bits are those of the row-by-row
    /// sweep. A shorter group goes row by row.
    #[inline(always)]
    fn smooth_group(
        &mut self,
        group: &RowGroup,
        len: usize,
        (c, inv_c): (f64, f64),
        coef: &[Vec<f64>; D],
        inv: &[f64],
    ) {
        let st = self.g.stride[1];
        let (p, s) = group.ends;
        let middle = len - p - s;
        let rows = (0..group.count).map(|r| group.first + r * st);
        if group.count < ROWS {
            for l0 in rows {
                self.smooth_run(l0, p, false, (c, inv_c), coef, inv);
                self.smooth_run(l0 + p, middle, true, (c, inv_c), coef, inv);
                self.smooth_run(l0 + p + middle, s, false, (c, inv_c), coef, inv);
            }
            return;
        }
        for l0 in rows.clone() {
            self.smooth_run(l0, p, false, (c, inv_c), coef, inv);
        }
        self.smooth_rows_with::<ROWS>(group.first + p, middle, (c, inv_c));
        for l0 in rows {
            self.smooth_run(l0 + p + middle, s, false, (c, inv_c), coef, inv);
        }
    }

    /// Gauss–Seidel on `R` consecutive rows (direction 1) of `len ≥ R` cells from local offset `l0`
    /// whose face coefficients all equal `c`, given as the products `scale(value) = c · value`, with
    /// `inv = 1/Σ c`: the arithmetic of [`SweepPlane::smooth_row`] with the coefficients as
    /// constants, so the same bits. The rows are interleaved so that each runs one cell behind the
    /// row before it: a cell reads the new value of its neighbour in the row before (updated one
    /// step earlier) and the old value of its neighbour in the row after (not yet reached), as in
    /// the row-by-row order, so the bits are the same, and the rows' serial chains run side by side.
    #[inline(always)]
    fn smooth_rows_uniform<const R: usize>(
        &mut self,
        l0: usize,
        len: usize,
        scale: impl Fn(f64) -> f64,
        inv: f64,
    ) {
        let Self {
            g,
            xk,
            below,
            above,
            b,
            base: _,
        } = self;
        // Locals, so that the stores into `xk` cannot make the compiler reload them.
        let (stride, b): ([usize; D], &[f64]) = (g.stride, b);
        let (xk, above, below): (&mut [f64], &[f64], &[f64]) = (xk, above, below);
        let st = stride[1];
        let mut left: [f64; R] = std::array::from_fn(|r| xk[l0 + r * st - 1]);
        let mut cell = |r: usize, l: usize| {
            let mut s = scale(at(xk, l + 1)) - at(b, l);
            for &sd in &stride[1..D - 1] {
                s += scale(at(xk, l + sd)) + scale(at(xk, l - sd));
            }
            if D > 1 {
                s += scale(at(above, l)) + scale(at(below, l));
            }
            let v = (s + scale(left[r])) * inv;
            xk[l] = v;
            left[r] = v;
        };
        staggered::<R>(len, |r, m| cell(r, l0 + r * st + m));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hierarchy for `g` with the listed faces (per direction: cell index, coefficient) set to
    /// fractional coefficients, as a small body would leave them.
    fn with_body_faces<const D: usize>(
        g: &Grid<D>,
        periodic: [bool; D],
        faces: [Vec<([usize; D], f64)>; D],
    ) -> Poisson<D> {
        let mut poisson = Poisson::new(g, periodic);
        poisson.set_coefficients(|d| {
            let listed: Vec<(usize, f64)> = faces[d].iter().map(|&(j, c)| (g.cell(j), c)).collect();
            listed
        });
        poisson
    }

    #[test]
    fn the_gradient_correction_equals_its_definition_on_uniform_and_body_rows() {
        let g = Grid::new([12, 7, 5], 0.1, [0.0; 3]).unwrap();
        let faces = [
            vec![([5, 3, 2], 0.5), ([6, 3, 2], 0.25)],
            vec![([2, 4, 1], 0.75)],
            vec![],
        ];
        let poisson = with_body_faces(&g, [false, true, true], faces);
        let p: Vec<f64> = (0..g.len())
            .map(|i| ((i * 7919) % 113) as f64 * 0.01)
            .collect();
        let k = 0.3;
        // The normal boundary faces of the closed x sides are not advanced.
        let ranges = std::array::from_fn(|a| {
            let (mut lo, hi) = g.interior();
            if a == 0 {
                lo[0] += 1;
            }
            (lo, hi)
        });
        let u0: [Vec<f64>; 3] =
            std::array::from_fn(|a| (0..g.len()).map(|i| ((i + 5 * a) % 17) as f64).collect());
        let mut u = u0.clone();
        poisson.subtract_gradient(k, &p, &mut u, ranges);
        for a in 0..3 {
            let (lo, hi) = ranges[a];
            let (coef, sa) = (poisson.coefficients(a), g.stride[a]);
            let mut expected = u0[a].clone();
            g.for_range(lo, hi, |i, _| {
                expected[i] = u0[a][i] - k * coef[i] * (p[i] - p[i - sa]);
            });
            for i in 0..g.len() {
                let (got, want) = (u[a][i].to_bits(), expected[i].to_bits());
                assert_eq!(got, want, "component {a}, face {i}");
            }
        }
    }

    #[test]
    fn restriction_sums_the_stored_fine_residual_over_each_cells_children() {
        // Odd sizes leave coarse cells with one child across some directions.
        let g = Grid::new([13, 10, 7], 1.0, [0.0; 3]).unwrap();
        let faces = [
            vec![([5, 3, 2], 0.5), ([6, 3, 2], 0.0)],
            vec![],
            vec![([9, 1, 4], 0.25)],
        ];
        let mut poisson = with_body_faces(&g, [false, true, false], faces);
        let (fine, coarse) = poisson.levels.split_at_mut(1);
        let (fine, coarse) = (&mut fine[0], &mut coarse[0]);
        fine.x = (0..g.len())
            .map(|i| ((i * 7919) % 101) as f64 / 50.0)
            .collect();
        fine.b = (0..g.len())
            .map(|i| ((i * 104_729) % 89) as f64 / 40.0)
            .collect();
        fine.r = g.zeros();
        fine.residual();
        fine.wrap_x();
        coarse.restrict_residual(fine);
        let cg = &coarse.grid;
        let (lo, hi) = cg.interior();
        cg.for_range(lo, hi, |i, j| {
            let mut expected = 0.0;
            // Children in the order the restriction adds them: across directions ≥ 1, then along 0.
            for m in 0..4usize {
                let child = |c: usize| -> Option<[usize; 3]> {
                    let mut f = [0; 3];
                    for d in 0..3 {
                        let bit = match d {
                            0 => c,
                            _ => (m >> (d - 1)) & 1,
                        };
                        let k = 2 * (j[d] - GHOST) + bit;
                        if k >= g.n[d] {
                            return None;
                        }
                        f[d] = k + GHOST;
                    }
                    Some(f)
                };
                for c in 0..2 {
                    if let Some(f) = child(c) {
                        expected += fine.r[g.flat(f)];
                    }
                }
            }
            assert_eq!(
                coarse.b[i].to_bits(),
                expected.to_bits(),
                "coarse cell {j:?}"
            );
        });
    }

    #[test]
    fn coarse_levels_take_the_uniform_path_with_the_same_bits_as_the_coefficient_path() {
        let g = Grid::new([16, 12, 20], 1.0, [0.0; 3]).unwrap();
        let mut poisson = Poisson::new(&g, [true; 3]);
        let filled = |len: usize, seed: usize| -> Vec<f64> {
            (0..len)
                .map(|i| ((i * 7919 + seed) % 101) as f64 / 50.0 - 1.0)
                .collect()
        };
        for level in &mut poisson.levels[1..] {
            // Fully periodic: every cell of every level is open fluid.
            let cells: usize = level
                .runs
                .runs
                .iter()
                .filter(|r| r.uniform)
                .map(|r| r.last - r.first)
                .sum();
            assert_eq!(cells, level.grid.cells(), "level of {:?}", level.grid.n);
            level.x = filled(level.grid.len(), 3);
            level.b = filled(level.grid.len(), 11);
        }
        let level = &mut poisson.levels[1];
        assert_eq!(
            level.unit, 2.0,
            "3D coarse faces sum four fine faces and halve the sum"
        );
        let mut plain = Level::new(level.grid.clone(), level.periodic, level.unit);
        plain.coef = level.coef.clone();
        plain.inv_diag = level.inv_diag.clone();
        plain.runs = RowRuns::new(&plain.grid, |_| false);
        plain.x = level.x.clone();
        plain.b = level.b.clone();
        level.r = level.grid.zeros();
        plain.r = level.grid.zeros();
        for l in [&mut *level, &mut plain] {
            l.smooth();
            l.smooth_reverse();
            l.residual();
        }
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same(&level.x, &plain.x), "smoothed values differ");
        assert!(same(&level.r, &plain.r), "residuals differ");
    }

    #[test]
    fn interleaved_rows_sweep_with_the_same_bits_as_one_row_at_a_time() {
        // Rows of 9 cells, 7 per plane: full groups of four rows and a remainder; in the mixed
        // version scattered cells break rows, so groups end early and are flushed.
        let g = Grid::new([9, 7, 6], 1.0, [0.0; 3]).unwrap();
        let mut grouped = Level::new(g.clone(), [true; 3], 1.0);
        grouped.coef = std::array::from_fn(|_| vec![1.0; g.len()]);
        grouped.update_diag();
        assert!(grouped.runs.runs.iter().all(|r| r.uniform));
        grouped.x = (0..g.len())
            .map(|i| ((i * 7919) % 97) as f64 / 48.0 - 1.0)
            .collect();
        grouped.b = (0..g.len())
            .map(|i| ((i * 104_729) % 89) as f64 / 44.0 - 1.0)
            .collect();
        let variant = |uniform: fn(usize) -> bool| {
            let mut l = Level::new(g.clone(), [true; 3], 1.0);
            l.coef = grouped.coef.clone();
            l.inv_diag = grouped.inv_diag.clone();
            l.runs = RowRuns::new(&g, uniform);
            l.x = grouped.x.clone();
            l.b = grouped.b.clone();
            l
        };
        let mut plain = variant(|_| false);
        let mut mixed = variant(|i| i % 37 != 0);
        // Rows whose first cell (even planes) or whose first and last two cells (odd planes) take
        // the coefficient path, as next to walls: a full group and a short one per plane.
        let mut ends = variant(|i| {
            // Padded rows of 13 cells, planes of 13 × 11; interior x from 2 to 10.
            let (x, z) = (i % 13, i / (13 * 11));
            x != 2 && (z % 2 == 0 || x < 9)
        });
        for l in [&mut grouped, &mut plain, &mut mixed, &mut ends] {
            l.smooth();
            l.smooth_reverse();
        }
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same(&grouped.x, &plain.x), "grouped rows differ");
        assert!(same(&mixed.x, &plain.x), "mixed rows differ");
        assert!(same(&ends.x, &plain.x), "rows with coefficient ends differ");
    }

    #[test]
    fn the_smoothing_waves_give_the_bits_of_their_stages_in_turn() {
        // A V-cycle's two waves on the finest level (smoothing down to the restriction; the
        // prolongation, smoothing and residual measure up), with periodic outer planes (even
        // count) and closed ones (odd count: a coarse plane with one child), a small body's faces,
        // a pending mean, and 1, 2 and 3 threads: the same bits as the stages one after another.
        // In 2D the wave's smoothing rows are swept four at a time where the rows allow it.
        let faces = [
            vec![([5, 3, 2], 0.5), ([6, 3, 39], 0.25)],
            vec![([2, 4, 20], 0.75)],
            vec![([7, 7, 0], 0.4), ([9, 2, 21], 0.0)],
        ];
        waves_match_stages_in_turn([26, 24, 40], [true; 3], faces.clone());
        waves_match_stages_in_turn([26, 24, 41], [false, true, false], faces);
        let faces = [
            vec![([5, 30], 0.5), ([6, 7], 0.25)],
            vec![([2, 20], 0.75), ([9, 21], 0.0)],
        ];
        waves_match_stages_in_turn([27, 64], [true; 2], faces.clone());
        waves_match_stages_in_turn([26, 61], [false, false], faces);
    }

    fn waves_match_stages_in_turn<const D: usize>(
        n: [usize; D],
        periodic: [bool; D],
        faces: [Vec<([usize; D], f64)>; D],
    ) {
        let down = [Stage::Smooth(0), Stage::Smooth(1)].repeat(2);
        let down = [&down[..], &[Stage::Wait, Stage::Restrict]].concat();
        let up = [Stage::Smooth(1), Stage::Smooth(0)].repeat(2);
        let up = [&[Stage::Prolong], &up[..], &[Stage::Measure]].concat();
        let g = Grid::new(n, 1.0, [0.0; D]).unwrap();
        let mut levels = with_body_faces(&g, periodic, faces).levels;
        let (fine, coarse) = levels.split_at_mut(1);
        let (fine, coarse) = (&mut fine[0], &mut coarse[0]);
        fine.x = (0..g.len())
            .map(|i| ((i * 7919) % 97) as f64 / 48.0 - 1.0)
            .collect();
        fine.b = (0..g.len())
            .map(|i| ((i * 104_729) % 89) as f64 / 44.0 - 1.0)
            .collect();
        fine.pending_mean = [Some(0.0625); 2];
        let correction: Vec<f64> = (0..coarse.grid.len())
            .map(|i| ((i * 31) % 23) as f64 / 11.0 - 1.0)
            .collect();
        let run = |fine: &mut Level<D>, coarse: &mut Level<D>, wave: bool| {
            let pass = |fine: &mut Level<D>, coarse: &mut Level<D>, stages: &[Stage]| {
                if wave {
                    fine.smooth_wave(stages, coarse)
                } else {
                    fine.stages_in_turn(stages, coarse)
                }
            };
            pass(fine, coarse, &down);
            let restricted = coarse.b.clone();
            coarse.x.clone_from(&correction);
            let largest = pass(fine, coarse, &up);
            fine.wrap_x();
            (restricted, largest)
        };
        let (mut ref_fine, mut ref_coarse) = (fine.clone(), coarse.clone());
        let (ref_restricted, ref_largest) = run(&mut ref_fine, &mut ref_coarse, false);
        assert!(ref_largest > 0.0);
        for threads in 1..=3 {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (mut f, mut c) = (fine.clone(), coarse.clone());
            let (restricted, largest) = pool.install(|| run(&mut f, &mut c, true));
            let same =
                |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
            let case = format!("periodic {periodic:?}, {threads} threads");
            assert_eq!(f.pending_mean, [None; 2], "{case}");
            assert!(same(&f.b, &ref_fine.b), "right-hand sides differ: {case}");
            assert!(
                same(&restricted, &ref_restricted),
                "restrictions differ: {case}"
            );
            assert!(same(&f.x, &ref_fine.x), "smoothed values differ: {case}");
            assert_eq!(
                largest.to_bits(),
                ref_largest.to_bits(),
                "residuals differ: {case}"
            );
        }
    }

    #[test]
    fn the_mean_subtracted_in_the_first_sweep_equals_subtracting_it_first() {
        // A closed cell (all six faces 0) is inactive and keeps its value; a partly open one is
        // centred like open fluid.
        let g = Grid::new([8, 6, 7], 1.0, [0.0; 3]).unwrap();
        let closed = [3, 2, 4];
        let faces = std::array::from_fn(|d| {
            let mut high = closed;
            high[d] += 1;
            vec![(closed, 0.0), (high, 0.0), ([1, 1, 1], 0.3)]
        });
        let poisson = with_body_faces(&g, [true, false, true], faces);
        let mut deferred = poisson.levels.into_iter().next().unwrap();
        assert_eq!(deferred.inv_diag[g.cell(closed)], 0.0);
        deferred.x = (0..g.len())
            .map(|i| ((i * 7919) % 97) as f64 / 48.0 - 1.0)
            .collect();
        deferred.b = (0..g.len())
            .map(|i| ((i * 104_729) % 89) as f64 / 44.0 - 1.0)
            .collect();
        let mut first = Level::new(g.clone(), deferred.periodic, 1.0);
        first.coef = deferred.coef.clone();
        first.inv_diag = deferred.inv_diag.clone();
        first.runs = deferred.runs.clone();
        first.x = deferred.x.clone();
        first.b = deferred.b.clone();
        let mean = 0.123;
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, _| {
            if first.inv_diag[i] > 0.0 {
                first.b[i] -= mean;
            }
        });
        deferred.pending_mean = [Some(mean); 2];
        for l in [&mut deferred, &mut first] {
            l.smooth();
            l.smooth_reverse();
        }
        assert_eq!(deferred.pending_mean, [None; 2]);
        let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same(&deferred.b, &first.b), "right-hand sides differ");
        assert!(same(&deferred.x, &first.x), "smoothed values differ");
    }

    #[test]
    fn row_runs_cover_every_interior_cell_once_with_the_right_flag() {
        let g = Grid::new([12, 7, 5], 1.0, [0.0; 3]).unwrap();
        let mut p = Poisson::new(&g, [false, true, true]);
        // A small "body": three faces with fractional coefficients.
        p.set_coefficients(|d| {
            let faces: Vec<(usize, f64)> = match d {
                0 => vec![(g.cell([5, 3, 2]), 0.5), (g.cell([6, 3, 2]), 0.25)],
                2 => vec![(g.cell([9, 1, 4]), 0.0)],
                _ => vec![],
            };
            faces
        });
        let l = &p.levels[0];
        let (lo, hi) = g.interior();
        let mut covered = vec![0; g.len()];
        g.for_rows(lo, hi, |start, len| {
            let mut next = 0;
            for run in l.runs.of_row(&g, start) {
                assert_eq!(run.first, next, "runs of a row are consecutive");
                for k in run.first..run.last {
                    let i = start + k;
                    covered[i] += 1;
                    let unit =
                        (0..3).all(|d| l.coef[d][i] == 1.0 && l.coef[d][i + g.stride[d]] == 1.0);
                    assert_eq!(run.uniform, unit, "cell {:?}", g.unflat(i));
                }
                next = run.last;
            }
            assert_eq!(next, len, "runs end at the row's end");
        });
        g.for_range(lo, hi, |i, _| assert_eq!(covered[i], 1));
        // The closed x boundaries make the end cells of every row non-uniform, the body's rows
        // have a non-uniform middle run, and most cells take the fast path.
        let uniform: usize = l
            .runs
            .runs
            .iter()
            .filter(|r| r.uniform)
            .map(|r| r.last - r.first)
            .sum();
        assert!(
            uniform >= g.cells() - 2 * 7 * 5 - 8,
            "{uniform} of {} cells uniform",
            g.cells()
        );
    }

    #[test]
    fn the_first_and_later_residual_measures_equal_their_definitions() {
        // Closed faces (0) make inactive cells; partly open ones make coefficient rows.
        let g = Grid::new([9, 6, 7], 1.0, [0.0; 3]).unwrap();
        let closed = |j: [usize; 3]| [(j, 0.0), ([j[0] + 1, j[1], j[2]], 0.0)];
        let mut faces: [Vec<([usize; 3], f64)>; 3] = [vec![([5, 4, 3], 0.4)], vec![], vec![]];
        faces[0].extend(closed([3, 3, 3]));
        faces[1].extend([([3, 3, 3], 0.0), ([3, 4, 3], 0.0)]);
        faces[2].extend([([3, 3, 3], 0.0), ([3, 3, 4], 0.0)]);
        let mut poisson = with_body_faces(&g, [true, false, true], faces);
        poisson.max_cycles = 0;
        let source = |i: usize| ((i * 37) % 101) as f64 / 50.0 - 0.7;
        let mut x: Vec<f64> = (0..g.zeros().len())
            .map(|i| ((i * 53) % 89) as f64 / 40.0)
            .collect();
        let mut b = g.zeros();
        let stats = poisson.solve_source(&mut x, &mut b, source, 0.0);
        // The residual measure of the V-cycles, on the uncentred right-hand side left in place.
        std::mem::swap(&mut poisson.levels[0].x, &mut x);
        std::mem::swap(&mut poisson.levels[0].b, &mut b);
        let raw = poisson.levels[0].largest_residual();
        std::mem::swap(&mut poisson.levels[0].x, &mut x);
        std::mem::swap(&mut poisson.levels[0].b, &mut b);
        // The definition: remove the mean over active cells, then the largest |b − A x| there.
        let l0 = &mut poisson.levels[0];
        let mut xw = x.clone();
        l0.wrap(&mut xw);
        let (lo, hi) = g.interior();
        let active = |i: usize| l0.inv_diag[i] > 0.0;
        let (mut sum, mut count) = (0.0, 0.0);
        g.for_range(lo, hi, |i, _| {
            if active(i) {
                sum += source(i);
                count += 1.0;
            }
        });
        assert!(count < g.cells() as f64, "the case needs an inactive cell");
        let mean = sum / count;
        let (mut expected, mut expected_raw): (f64, f64) = (0.0, 0.0);
        g.for_range(lo, hi, |i, _| {
            if active(i) {
                expected = expected.max((source(i) - mean - l0.apply(&xw, i)).abs());
                expected_raw = expected_raw.max((source(i) - l0.apply(&xw, i)).abs());
                assert_eq!(
                    b[i],
                    source(i),
                    "b keeps the uncentred source without V-cycles"
                );
            } else {
                assert_eq!(b[i], 0.0);
            }
        });
        assert_eq!(stats.cycles, 0);
        assert!(
            (stats.residual - expected).abs() <= 1e-12 * expected,
            "{stats:?} vs {expected}"
        );
        assert_eq!(raw, expected_raw);
    }

    #[test]
    fn solving_for_a_source_equals_filling_the_right_hand_side_first() {
        let g = Grid::new([24, 17], 1.0, [0.0; 2]).unwrap();
        let mut p = Poisson::new(&g, [false, true]);
        p.set_coefficients(|d| {
            if d == 0 {
                vec![(g.cell([7, 5]), 0.3)]
            } else {
                vec![]
            }
        });
        let source = |i: usize| ((i * 37) % 101) as f64 / 50.0 - 1.0;
        let (lo, hi) = g.interior();
        let mut b1 = g.zeros();
        g.for_range(lo, hi, |i, _| b1[i] = source(i));
        let mut x1 = g.zeros();
        let s1 = p.solve(&mut x1, &mut b1, 1e-8);
        let (mut x2, mut b2) = (g.zeros(), g.zeros());
        let s2 = p.solve_source(&mut x2, &mut b2, source, 1e-8);
        assert!(s1.cycles > 2 && s1.residual <= 1e-8);
        assert_eq!(s1, s2);
        assert!(x1.iter().zip(&x2).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert!(b1.iter().zip(&b2).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}
