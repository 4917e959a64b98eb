//! The optimal continuous gait (paper Eq. 12): the least P∞/(m g U∞) with U∞(f, A) = target, where P∞ and
//! U∞ are the terminal power and velocity of the burst with the same kinematics.
//!
//! On every frequency of the scan grid the amplitudes where U_T crosses the target are bracketed (by the
//! amplitude range when U_T rises with A on that slice, else by the amplitude grid) and solved by the
//! Illinois method; the amplitude edges are treated the same way along f; the best interior point is refined
//! by golden-section search in f.

use crate::assembly::GRAVITY;
use crate::burst_map::FrequencySlice;
use crate::database::Database;
use crate::error::GaitError;
use crate::roots::{first_non_negative, golden_min};
use crate::space::SearchSpace;

/// The optimal continuous gait at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousGait {
    /// Tail-beat frequency, Hz.
    pub frequency: f64,
    /// Peak-to-peak tail amplitude, body lengths.
    pub amplitude: f64,
    /// Swimming speed U∞ (the target), m/s.
    pub velocity: f64,
    /// Power P∞, W.
    pub power: f64,
    /// Cost of transport P∞/(m g U∞), dimensionless.
    pub cot: f64,
}

/// The continuous-gait search over one database and search space, with its frequency slices precomputed.
pub struct ContinuousSearch<'a> {
    db: &'a Database,
    space: &'a SearchSpace,
    frequencies: Vec<f64>,
    amplitudes: Vec<f64>,
    slices: Vec<FrequencySlice>,
    weight: f64,
}

impl<'a> ContinuousSearch<'a> {
    /// Prepares the search of `space` on `db`.
    pub fn new(db: &'a Database, space: &'a SearchSpace) -> Result<Self, GaitError> {
        let frequencies = space.frequencies_with_edges();
        let slices = frequencies
            .iter()
            .map(|&f| db.slice(f))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            db,
            space,
            frequencies,
            amplitudes: space.amplitudes_with_edges(),
            slices,
            weight: db.fish().mass * GRAVITY,
        })
    }

    fn gait(&self, slice: &FrequencySlice, a: f64) -> Option<ContinuousGait> {
        let (velocity, power) = slice.at_amplitude(a).ok()?;
        Some(ContinuousGait {
            frequency: slice.frequency,
            amplitude: a,
            velocity,
            power,
            cot: power / (self.weight * velocity),
        })
    }

    /// The cheapest crossing of U_T = target along A on `slice`.
    fn best_on(&self, slice: &FrequencySlice, target: f64) -> Option<ContinuousGait> {
        let excess = |a: f64| slice.at_amplitude(a).map_or(f64::NAN, |(u, _)| u - target);
        let brackets: Vec<f64> = if slice.velocity_increases() {
            vec![self.space.amplitude.0, self.space.amplitude.1]
        } else {
            self.amplitudes.clone()
        };
        let values: Vec<f64> = brackets.iter().map(|&a| excess(a)).collect();
        (0..brackets.len() - 1)
            .filter(|&k| values[k] * values[k + 1] <= 0.0)
            .filter_map(|k| {
                self.gait(
                    slice,
                    crossing(excess, brackets[k], brackets[k + 1], values[k]),
                )
            })
            .min_by(|a, b| a.cot.total_cmp(&b.cot))
    }

    /// The optimal continuous gait at `target` (m/s).
    pub fn optimize(&self, target: f64) -> Result<ContinuousGait, GaitError> {
        let mut candidates: Vec<ContinuousGait> = Vec::new();
        let best = self
            .slices
            .iter()
            .enumerate()
            .filter_map(|(k, s)| self.best_on(s, target).map(|g| (k, g)))
            .min_by(|a, b| a.1.cot.total_cmp(&b.1.cot));
        if let Some((k, g)) = best {
            candidates.push(g);
            let at = |f: f64| self.db.slice(f).ok().and_then(|s| self.best_on(&s, target));
            let lo = self.frequencies[k.saturating_sub(1)];
            let hi = self.frequencies[(k + 1).min(self.frequencies.len() - 1)];
            let (f, _) = golden_min(|f| at(f).map_or(f64::INFINITY, |g| g.cot), lo, hi, 1e-7);
            candidates.extend(at(f));
        }
        for a in [self.space.amplitude.0, self.space.amplitude.1] {
            let values: Vec<f64> = self
                .slices
                .iter()
                .map(|s| self.gait(s, a).map_or(f64::NAN, |g| g.velocity - target))
                .collect();
            let excess = |f: f64| {
                self.db
                    .slice(f)
                    .ok()
                    .and_then(|s| self.gait(&s, a))
                    .map_or(f64::NAN, |g| g.velocity - target)
            };
            for k in 0..self.frequencies.len() - 1 {
                if values[k] * values[k + 1] <= 0.0 {
                    let f = crossing(
                        excess,
                        self.frequencies[k],
                        self.frequencies[k + 1],
                        values[k],
                    );
                    candidates.extend(self.db.slice(f).ok().and_then(|s| self.gait(&s, a)));
                }
            }
        }
        candidates
            .into_iter()
            .min_by(|a, b| a.cot.total_cmp(&b.cot))
            .ok_or_else(|| GaitError::Unreachable {
                gait: "continuous",
                target_body_lengths_per_s: target / self.db.fish().length_m,
                why: "no kinematics in the searched range has this terminal velocity".into(),
            })
    }
}

/// Root of `g` on [a, b] given g(a) = ga and a sign change, by the Illinois method to a relative width of
/// 1e-13.
fn crossing(g: impl Fn(f64) -> f64, a: f64, b: f64, ga: f64) -> f64 {
    if ga == 0.0 {
        return a;
    }
    let sign = if ga < 0.0 { 1.0 } else { -1.0 };
    let h = |x: f64| sign * g(x);
    let gb = h(b);
    if gb == 0.0 {
        return b;
    }
    first_non_negative(h, a, sign * ga, b, gb, 1e-13 * a.abs().max(b.abs()))
}
