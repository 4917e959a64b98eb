//! A closed-loop burst-and-coast gait: the fish beats its tail until a causal estimate of its speed
//! reaches U_U, straightens and coasts until the estimate falls to U_L, and bursts again, for a number
//! of bouts or until the bouts repeat.
//!
//! The controller reads only the past (each step's speed after the step), so the same sequence of
//! samples always gives the same switches: a resumed run replays its samples to recover the state.
//! A switch changes the undulation's envelope at the instant it is decided: into a coast, the
//! envelope falls over `ramp` seconds (C² smoothstep, the body straightening); into a burst, it
//! rises over `ramp` seconds from the straight body. A burst lasts at least `ramp` (the rise
//! completes) and a coast at least `ramp` (the body is straight before it bends again), which also
//! keeps a speed that hovers at a threshold from switching back and forth.

use crate::error::{SwimmerError, require};
use crate::kinematics::Envelope;
use std::collections::VecDeque;

/// How the controller estimates the fish's speed from the past samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SpeedEstimate {
    /// The mean speed over the last tail-beat period (trapezoid rule over the samples; over the whole
    /// run while it is shorter than a period). It has no within-beat oscillation and lags half a
    /// period.
    PeriodMean,
    /// A first-order causal low-pass of the speed with time constant `tau` seconds
    /// (τ dÛ/dt = U − Û, exact for a piecewise-linear U between samples).
    LowPass {
        /// Time constant, s.
        tau: f64,
    },
}

/// The switching rule of a closed-loop gait.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitRule {
    /// Speed at which a burst ends, m/s.
    pub upper: f64,
    /// Speed at which a coast ends, m/s (below `upper`).
    pub lower: f64,
    /// Tail-beat period 1/f, s.
    pub period: f64,
    /// Duration of the straightening into a coast and of the rise into a burst, s (> 0).
    pub ramp: f64,
    /// How many bouts (a burst from U_L and the coast back to U_L) to swim after the first burst from
    /// rest and its coast.
    pub bouts: usize,
    /// Stop earlier once a bout's mean speed differs from the previous bout's by less than this
    /// fraction (e.g. 0.005); `None`: always swim `bouts`.
    pub repeat_tolerance: Option<f64>,
    /// The speed estimate the switches read.
    pub estimate: SpeedEstimate,
}

impl GaitRule {
    /// Checks the rule: positive finite speeds with `lower < upper`, a positive period and ramp, at
    /// least one bout, a positive tolerance and time constant.
    pub fn validate(&self) -> Result<(), SwimmerError> {
        require(
            self.upper.is_finite() && self.upper > 0.0,
            "gait.upper",
            "a positive finite speed in m/s",
            self.upper,
        )?;
        require(
            self.lower.is_finite() && self.lower > 0.0 && self.lower < self.upper,
            "gait.lower",
            "a positive speed in m/s below gait.upper",
            self.lower,
        )?;
        require(
            self.period.is_finite() && self.period > 0.0,
            "kinematics.frequency",
            "a positive finite tail-beat period in s",
            self.period,
        )?;
        require(
            self.ramp.is_finite() && self.ramp > 0.0,
            "gait.ramp",
            "a positive finite duration in s",
            self.ramp,
        )?;
        require(
            self.bouts >= 1,
            "gait.bouts",
            "at least one bout",
            self.bouts as f64,
        )?;
        if let Some(tol) = self.repeat_tolerance {
            require(
                tol.is_finite() && tol > 0.0,
                "gait.repeat_tolerance",
                "a fraction > 0 (e.g. 0.005)",
                tol,
            )?;
        }
        if let SpeedEstimate::LowPass { tau } = self.estimate {
            require(
                tau.is_finite() && tau > 0.0,
                "gait.time_constant",
                "a positive finite time constant in s",
                tau,
            )?;
        }
        Ok(())
    }
}

/// What the fish is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// Beating its tail since `start` (s).
    Burst {
        /// When the rise began, s.
        start: f64,
    },
    /// Coasting since `start` (s), after the burst that began at `burst_start`.
    Coast {
        /// When the burst before it began, s.
        burst_start: f64,
        /// When the straightening began, s.
        start: f64,
    },
}

/// One completed bout: a burst from U_L, then the coast back to U_L.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bout {
    /// Its number: 1 is the first bout after the burst from rest.
    pub number: usize,
    /// When its burst began, s.
    pub start: f64,
    /// When its coast began, s.
    pub coast_start: f64,
    /// When it ended (the next burst began), s.
    pub end: f64,
    /// Distance swum, m.
    pub distance: f64,
    /// Mechanical energy spent, J (2D: J/m).
    pub energy: f64,
    /// Energy spent while coasting, J (2D: J/m): zero but for the straightening and the
    /// discretisation.
    pub coast_energy: f64,
    /// Highest and lowest speed estimates in the bout, m/s.
    pub estimate_range: [f64; 2],
    /// Highest and lowest instantaneous speeds in the bout, m/s.
    pub speed_range: [f64; 2],
}

impl Bout {
    /// Burst duration t_B, s.
    pub fn burst_time(&self) -> f64 {
        self.coast_start - self.start
    }
    /// Coast duration t_C, s.
    pub fn coast_time(&self) -> f64 {
        self.end - self.coast_start
    }
    /// Mean speed over the bout, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.distance / (self.end - self.start)
    }
}

/// Why a gait ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// It swam the bouts asked for.
    Bouts,
    /// A bout's mean speed was within the repeat tolerance of the previous one's.
    Repeated,
}

/// A sample the controller reads: time (s), speed (m/s), the run's energy so far (J or J/m) and
/// distance so far (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Time, s.
    pub time: f64,
    /// Swimming speed, m/s.
    pub speed: f64,
    /// Mechanical energy spent since the start, J (2D: J/m).
    pub energy: f64,
    /// Distance swum since the start, m.
    pub distance: f64,
}

/// The state of a closed-loop gait.
#[derive(Clone, Debug)]
pub struct GaitController {
    rule: GaitRule,
    phase: Phase,
    /// The samples within the last period (for [`SpeedEstimate::PeriodMean`]).
    window: VecDeque<(f64, f64)>,
    /// The current estimate, m/s.
    estimate: f64,
    /// The previous reading.
    last: Option<Reading>,
    /// The reading when the current bout's burst began (none before the first restart).
    bout_start: Option<Reading>,
    /// The reading when the current coast began.
    coast_start: Option<Reading>,
    /// Ranges of the current bout: [estimate max, estimate min, speed max, speed min].
    ranges: [f64; 4],
    bouts: Vec<Bout>,
    ended: Option<Ended>,
    /// The estimate at the last whole tail beat of the current burst: (time s, estimate m/s).
    beat: Option<(f64, f64)>,
}

/// A burst whose tail-beat mean speed changes by less than this fraction over a beat has reached its
/// terminal speed (the databases' terminal criterion).
const TERMINAL_CHANGE: f64 = 0.005;

impl GaitController {
    /// A controller whose first burst starts from rest at time `start` (s).
    pub fn new(rule: GaitRule, start: f64) -> Result<Self, SwimmerError> {
        rule.validate()?;
        Ok(Self {
            rule,
            phase: Phase::Burst { start },
            window: VecDeque::new(),
            estimate: 0.0,
            last: None,
            bout_start: None,
            coast_start: None,
            ranges: [
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
            ],
            bouts: Vec::new(),
            ended: None,
            beat: None,
        })
    }

    /// The rule.
    pub fn rule(&self) -> &GaitRule {
        &self.rule
    }

    /// What the fish is doing now.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The current speed estimate, m/s.
    pub fn estimate(&self) -> f64 {
        self.estimate
    }

    /// The completed bouts.
    pub fn bouts(&self) -> &[Bout] {
        &self.bouts
    }

    /// Whether the gait has swum its bouts (or they repeat): the run should end.
    pub fn done(&self) -> bool {
        self.ended.is_some()
    }

    /// Why the gait ended, once it has.
    pub fn ended(&self) -> Option<Ended> {
        self.ended
    }

    /// The undulation's envelope for the current phase.
    pub fn envelope(&self) -> Envelope {
        let ramp = self.rule.ramp;
        match self.phase {
            Phase::Burst { start } => Envelope::Burst {
                start,
                stop: f64::INFINITY,
                ramp,
            },
            Phase::Coast { burst_start, start } => Envelope::Burst {
                start: burst_start,
                stop: start,
                ramp,
            },
        }
    }

    /// Reads the sample after a step; returns the new envelope when the phase switches. Readings
    /// must come in time order; one at the start time only primes the estimate. A burst that levels
    /// off below U_U (its tail-beat mean speed changing by less than 0.5 % over a beat, a full beat after
    /// the rise) is an error naming `gait.upper`: the threshold is above the burst's terminal speed.
    pub fn update(&mut self, r: Reading) -> Result<Option<Envelope>, SwimmerError> {
        self.estimate = self.next_estimate(r);
        self.last = Some(r);
        let (e, u) = (self.estimate, r.speed);
        self.ranges = [
            self.ranges[0].max(e),
            self.ranges[1].min(e),
            self.ranges[2].max(u),
            self.ranges[3].min(u),
        ];
        if self.done() {
            return Ok(None);
        }
        let ramp = self.rule.ramp;
        match self.phase {
            Phase::Burst { start } => {
                if r.time - start >= ramp && e >= self.rule.upper {
                    self.phase = Phase::Coast {
                        burst_start: start,
                        start: r.time,
                    };
                    self.coast_start = Some(r);
                    self.beat = None;
                    return Ok(Some(self.envelope()));
                }
                self.check_terminal(r, start, e)?;
            }
            Phase::Coast { start, .. } => {
                if r.time - start >= ramp && e <= self.rule.lower {
                    self.finish_bout(r);
                    self.phase = Phase::Burst { start: r.time };
                    self.bout_start = Some(r);
                    self.ranges = [e, e, u, u];
                    return Ok((!self.done()).then(|| self.envelope()));
                }
            }
        }
        Ok(None)
    }

    /// Refuses a burst (begun at `start`) whose estimate `e` has levelled off below U_U.
    fn check_terminal(&mut self, r: Reading, start: f64, e: f64) -> Result<(), SwimmerError> {
        let period = self.rule.period;
        if r.time - start < self.rule.ramp + period {
            return Ok(());
        }
        match self.beat {
            None => self.beat = Some((r.time, e)),
            Some((t, previous)) if r.time - t >= period => {
                if e > 0.0 && ((e - previous) / e).abs() < TERMINAL_CHANGE {
                    return Err(SwimmerError::invalid(
                        "gait.upper",
                        &format!(
                            "a speed the burst reaches: it levelled off at {e:.6} m/s by t = {:.4} s",
                            r.time
                        ),
                        self.rule.upper,
                    ));
                }
                self.beat = Some((r.time, e));
            }
            Some(_) => {}
        }
        Ok(())
    }

    /// Closes the bout that ends at `r` (none before the first restart) and decides whether the
    /// gait is done.
    fn finish_bout(&mut self, r: Reading) {
        let (Some(b), Some(c)) = (self.bout_start, self.coast_start) else {
            return;
        };
        self.bouts.push(Bout {
            number: self.bouts.len() + 1,
            start: b.time,
            coast_start: c.time,
            end: r.time,
            distance: r.distance - b.distance,
            energy: r.energy - b.energy,
            coast_energy: r.energy - c.energy,
            estimate_range: [self.ranges[0], self.ranges[1]],
            speed_range: [self.ranges[2], self.ranges[3]],
        });
        let repeated = match (self.rule.repeat_tolerance, self.bouts.as_slice()) {
            (Some(tol), [.., a, b]) => {
                let (ua, ub) = (a.mean_speed(), b.mean_speed());
                ((ub - ua) / ub).abs() < tol
            }
            _ => false,
        };
        self.ended = if repeated {
            Some(Ended::Repeated)
        } else if self.bouts.len() >= self.rule.bouts {
            Some(Ended::Bouts)
        } else {
            None
        };
    }

    /// The estimate after reading `r`.
    fn next_estimate(&mut self, r: Reading) -> f64 {
        match self.rule.estimate {
            SpeedEstimate::PeriodMean => {
                self.window.push_back((r.time, r.speed));
                let from = r.time - self.rule.period;
                while self.window.len() > 2 && self.window[1].0 <= from {
                    self.window.pop_front();
                }
                period_mean(&self.window, from)
            }
            SpeedEstimate::LowPass { tau } => match self.last {
                None => r.speed,
                Some(p) => {
                    let dt = r.time - p.time;
                    if dt <= 0.0 {
                        return self.estimate;
                    }
                    // Exact for U linear between the samples.
                    let decay = (-dt / tau).exp();
                    let slope = (r.speed - p.speed) / dt;
                    let particular = r.speed - slope * tau;
                    let previous = p.speed - slope * tau;
                    particular + (self.estimate - previous) * decay
                }
            },
        }
    }
}

/// The mean of the piecewise-linear speed through `window`'s samples over [max(from, first), last].
fn period_mean(window: &VecDeque<(f64, f64)>, from: f64) -> f64 {
    let Some(&(t_end, u_end)) = window.back() else {
        return 0.0;
    };
    let mut integral = 0.0;
    let mut t_start = t_end;
    for pair in window.iter().zip(window.iter().skip(1)) {
        let (&(t0, u0), &(t1, u1)) = pair;
        if t1 <= from {
            continue;
        }
        let a = t0.max(from);
        let ua = if t1 > t0 {
            u0 + (u1 - u0) * (a - t0) / (t1 - t0)
        } else {
            u1
        };
        integral += 0.5 * (ua + u1) * (t1 - a);
        t_start = t_start.min(a);
    }
    if t_end > t_start {
        integral / (t_end - t_start)
    } else {
        u_end
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn rule(estimate: SpeedEstimate) -> GaitRule {
        GaitRule {
            upper: 3.0,
            lower: 2.0,
            period: 0.1,
            ramp: 0.05,
            bouts: 3,
            repeat_tolerance: None,
            estimate,
        }
    }

    #[test]
    fn the_period_mean_of_a_sine_over_whole_periods_is_its_offset() {
        let mut c = GaitController::new(rule(SpeedEstimate::PeriodMean), 0.0).unwrap();
        let dt = 1e-3;
        for k in 0..=1000 {
            let t = k as f64 * dt;
            let u = 1.0 + 0.3 * (TAU * t / 0.1).sin();
            // Only the estimate is looked at here, not the stall check on a level burst.
            let _ = c.update(Reading {
                time: t,
                speed: u,
                energy: 0.0,
                distance: 0.0,
            });
            if t > 0.1 {
                assert!(
                    (c.estimate() - 1.0).abs() < 1e-6,
                    "t = {t}: {}",
                    c.estimate()
                );
            }
        }
    }

    #[test]
    fn the_low_pass_is_exact_for_a_step_and_for_a_ramp() {
        let tau = 0.02;
        let mut c = GaitController::new(rule(SpeedEstimate::LowPass { tau }), 0.0).unwrap();
        let _ = c.update(Reading {
            time: 0.0,
            speed: 0.0,
            energy: 0.0,
            distance: 0.0,
        });
        // A ramp U = t: the exact response is t − τ (1 − e^{−t/τ}).
        for k in 1..=100 {
            let t = k as f64 * 1e-3;
            // Only the estimate is looked at here, not the stall check on a level burst.
            let _ = c.update(Reading {
                time: t,
                speed: t,
                energy: 0.0,
                distance: 0.0,
            });
            let exact = t - tau * (1.0 - (-t / tau).exp());
            assert!((c.estimate() - exact).abs() < 1e-14, "{t}");
        }
    }

    #[test]
    fn rule_checks_name_the_field() {
        let mut r = rule(SpeedEstimate::PeriodMean);
        r.lower = 3.0;
        let e = GaitController::new(r, 0.0).unwrap_err().to_string();
        assert!(e.starts_with("gait.lower"), "{e}");
        let mut r = rule(SpeedEstimate::PeriodMean);
        r.ramp = 0.0;
        let e = GaitController::new(r, 0.0).unwrap_err().to_string();
        assert!(e.starts_with("gait.ramp"), "{e}");
    }
}
