//! Burst-and-coast optimisation at target mean speeds: the paper's scan (reference) and a fast
//! derivative-free search that must find the same optimum.
//!
//! Both minimise (and, for the worst gait, maximise) over (f, A) the extreme cost along the family of gaits
//! of that burst at the target speed ([`SpeedCurve`]); U_U and U_L are resolved to 1e-7 L/s. The scan visits
//! every (f, A) of the paper's grid (f by 0.1 Hz, A by 0.0015 L) in the database's range. The fast method
//! evaluates a 7 × 7 grid over the same box and refines the best cell by Nelder–Mead in continuous (f, A).

use rayon::prelude::*;

use crate::assembly::Gait;
use crate::burst::ExponentialBurst;
use crate::continuous::{ContinuousGait, ContinuousSearch};
use crate::database::Database;
use crate::error::GaitError;
use crate::neldermead;
use crate::space::{SearchSpace, VELOCITY_RESOLUTION};
use crate::speed_curve::{Sense, SpeedCurve};

/// Which burst-and-coast optimiser to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's exhaustive scan of the (f, A) grid.
    Scan,
    /// Coarse grid plus Nelder–Mead refinement.
    Fast,
}

/// The result at one target speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedOptimum {
    /// Target mean speed, m/s.
    pub target: f64,
    /// The cheapest burst-and-coast gait.
    pub optimal: Gait,
    /// The most expensive feasible burst-and-coast gait.
    pub worst: Gait,
    /// The optimal continuous gait at the same speed.
    pub continuous: ContinuousGait,
}

/// Optimises burst-and-coast and continuous gaits at each of `targets` (m/s) with `method`.
pub fn optimize(
    db: &Database,
    targets: &[f64],
    method: Method,
) -> Result<Vec<SpeedOptimum>, GaitError> {
    let space = SearchSpace::paper(db)?;
    let searcher = Searcher::new(db, &space, method == Method::Scan)?;
    let continuous = ContinuousSearch::new(db, &space)?;
    targets
        .par_iter()
        .map(|&target| {
            let unreachable = |why: &str| GaitError::Unreachable {
                gait: "burst-and-coast",
                target_body_lengths_per_s: target / db.fish().length_m,
                why: why.into(),
            };
            let (optimal, worst) = match method {
                Method::Scan => searcher.scan(target),
                Method::Fast => rayon::join(
                    || searcher.fast(target, Sense::Cheapest),
                    || searcher.fast(target, Sense::Dearest),
                ),
            };
            let why = "every burst is too slow or its phases are shorter than half a tail beat";
            Ok(SpeedOptimum {
                target,
                optimal: optimal.ok_or_else(|| unreachable(why))?,
                worst: worst.ok_or_else(|| unreachable(why))?,
                continuous: continuous.optimize(target)?,
            })
        })
        .collect()
}

/// Shared state of both optimisers.
struct Searcher<'a> {
    db: &'a Database,
    space: &'a SearchSpace,
    mass: f64,
    tol: f64,
    grid: Vec<ExponentialBurst>,
}

impl<'a> Searcher<'a> {
    /// The shared state; the scan grid of bursts is built only when `with_grid`.
    fn new(db: &'a Database, space: &'a SearchSpace, with_grid: bool) -> Result<Self, GaitError> {
        let mut grid = Vec::with_capacity(space.frequency_grid.len() * space.amplitude_grid.len());
        for &f in space.frequency_grid.iter().filter(|_| with_grid) {
            let slice = db.slice(f)?;
            for &a in &space.amplitude_grid {
                grid.push(db.burst_on(&slice, a)?);
            }
        }
        Ok(Self {
            db,
            space,
            mass: db.fish().mass,
            tol: VELOCITY_RESOLUTION * db.fish().length_m,
            grid,
        })
    }

    /// The extreme gait of one burst at `target`.
    fn extreme(&self, burst: &ExponentialBurst, target: f64, sense: Sense) -> Option<Gait> {
        let curve = SpeedCurve::new(burst, self.db.coast(), target, self.mass, self.tol);
        curve.extreme(&curve.feasible_upper()?, sense)
    }

    /// The exhaustive scan: (cheapest, dearest) over the grid, ties broken by grid order.
    fn scan(&self, target: f64) -> (Option<Gait>, Option<Gait>) {
        let results: Vec<(usize, Gait, Gait)> = self
            .grid
            .par_iter()
            .enumerate()
            .filter_map(|(k, burst)| {
                let curve = SpeedCurve::new(burst, self.db.coast(), target, self.mass, self.tol);
                let interval = curve.feasible_upper()?;
                let (cheapest, dearest) = curve.extremes(&interval)?;
                Some((k, cheapest, dearest))
            })
            .collect();
        let best = results
            .iter()
            .min_by(|a, b| a.1.cot.total_cmp(&b.1.cot).then(a.0.cmp(&b.0)));
        let worst = results
            .iter()
            .max_by(|a, b| a.2.cot.total_cmp(&b.2.cot).then(b.0.cmp(&a.0)));
        (best.map(|r| r.1), worst.map(|r| r.2))
    }

    /// The fast search: a 7 × 7 grid over the box, then Nelder–Mead from the best grid point.
    fn fast(&self, target: f64, sense: Sense) -> Option<Gait> {
        let (f_lo, f_hi) = self.space.frequency;
        let (a_lo, a_hi) = self.space.amplitude;
        let sign = if sense == Sense::Cheapest { 1.0 } else { -1.0 };
        let evaluate = |p: [f64; 2]| -> Option<Gait> {
            let burst = self.db.burst(p[0], p[1]).ok()?;
            self.extreme(&burst, target, sense)
        };
        let score = |p: [f64; 2]| evaluate(p).map_or(f64::INFINITY, |g| sign * g.cot);
        let n = 7;
        let step = [
            (f_hi - f_lo) / (n - 1) as f64,
            (a_hi - a_lo) / (n - 1) as f64,
        ];
        let start = (0..n * n)
            .map(|k| {
                [
                    f_lo + step[0] * (k / n) as f64,
                    a_lo + step[1] * (k % n) as f64,
                ]
            })
            .map(|p| (p, score(p)))
            .filter(|(_, s)| s.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        let half = [0.5 * step[0], 0.5 * step[1]];
        let (p, _) =
            neldermead::minimize(score, start.0, half, [f_lo, a_lo], [f_hi, a_hi], 1e-3, 400);
        evaluate(p)
    }
}
