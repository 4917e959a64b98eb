//! A finished swimming run's time series: raw, low-pass filtered (zero phase, cutoff f) and the scales of
//! the paper's dimensionless forms, with the cycle means and the consistency measure of the thrust/drag
//! split.
//!
//! Definitions (3D as the paper; in 2D forces are per unit depth, so L² becomes L and areas become
//! lengths): U* = U/U_ref, P* = P/(ρ U_ref³ L²), T* = T/(ρ U_ref² L²), D* = D/(ρ U_ref² L²), with
//! U_ref the mean speed of the last whole tail-beat cycle before the undulation stops (or the run
//! ends); C_D = 2D/(ρ U² S_wet) with S_wet the wetted area (perimeter in 2D); Re = U L/ν;
//! Re_wave = f L²/ν; Sw = f A L/ν (A the measured peak-to-peak tail amplitude); η = T U / P;
//! accumulated cost of transport Ω* = E/(m g S) with E = ∫ P dt (net), m the body mass (per unit
//! depth in 2D), S the distance travelled.

use crate::filter::{FilterError, lowpass_uniform};
use crate::glide::GlideCurve;
use crate::kinematics::Envelope;
use crate::{FishShape, Sample, SwimSetup};

/// Standard gravity for the cost of transport, m/s².
pub const GRAVITY: f64 = 9.81;

/// Mean of `value` over each whole period `[k T, (k+1) T)` covered by the samples (time-weighted).
pub fn cycle_means(samples: &[Sample], period: f64, value: impl Fn(&Sample) -> f64) -> Vec<f64> {
    let mut out = Vec::new();
    let (mut sum, mut span, mut k) = (0.0, 0.0, 0usize);
    for w in samples.windows(2) {
        let dt = w[1].time - w[0].time;
        let c = ((w[1].time - 1e-12) / period).floor() as usize;
        if c > k {
            if span > 0.0 {
                out.push(sum / span);
            }
            (sum, span, k) = (0.0, 0.0, c);
        }
        sum += 0.5 * dt * (value(&w[0]) + value(&w[1]));
        span += dt;
    }
    out
}

/// Mean of thrust − drag − M dU/dt over the samples in `[a, b]`, N/m (`mass` in kg/m), from the raw
/// samples: the mean of M dU/dt over the interval is exactly M ΔU/Δt, so no filter (and none of its
/// end transients) enters. Zero for an element split consistent with the body's motion.
pub fn split_residual(samples: &[Sample], mass: f64, a: f64, b: f64) -> f64 {
    let inside: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.time >= a && s.time <= b)
        .collect();
    let (Some(first), Some(last)) = (inside.first(), inside.last()) else {
        return f64::NAN;
    };
    let span = last.time - first.time;
    if span <= 0.0 {
        return f64::NAN;
    }
    let net = |s: &Sample| s.thrust() - s.drag();
    let impulse: f64 = inside
        .windows(2)
        .map(|w| 0.5 * (w[1].time - w[0].time) * (net(w[0]) + net(w[1])))
        .sum();
    impulse / span - mass * (last.speed - first.speed) / span
}

/// A finished swimming run's samples with their zero-phase low-pass (Butterworth order 4 forward–backward,
/// cutoff f) curves of speed, thrust, drag and power, and the scales that make them dimensionless.
pub struct Series {
    samples: Vec<Sample>,
    speed_f: Vec<f64>,
    thrust_f: Vec<f64>,
    drag_f: Vec<f64>,
    power_f: Vec<f64>,
    u_ref: f64,
    length: f64,
    density: f64,
    viscosity: f64,
    frequency: f64,
    amplitude: f64,
    mass: f64,
    glide: Option<GlideCurve>,
    stop: f64,
    shape: FishShape,
}

impl Series {
    /// Filters and scales the samples of a finished run of `setup` whose body has mass `mass` (kg/m), with
    /// the steady-glide drag curve `glide` for β when there is one. The filter needs more than 15
    /// samples.
    pub fn new(
        samples: &[Sample],
        setup: &SwimSetup,
        mass: f64,
        glide: Option<GlideCurve>,
    ) -> Result<Self, FilterError> {
        let f = setup.shape.undulation.frequency;
        let t: Vec<f64> = samples.iter().map(|s| s.time).collect();
        let lp = |g: fn(&Sample) -> f64| -> Result<Vec<f64>, FilterError> {
            let x: Vec<f64> = samples.iter().map(g).collect();
            lowpass_uniform(&t, &x, f)
        };
        let speed_f = lp(|s| s.speed)?;
        let stop = match setup.shape.undulation.envelope {
            Envelope::Always => f64::INFINITY,
            Envelope::Burst { stop, .. } => stop,
        };
        let burst: Vec<Sample> = samples.iter().filter(|s| s.time <= stop).copied().collect();
        let u_ref = cycle_means(&burst, 1.0 / f, |s| s.speed)
            .last()
            .copied()
            .unwrap_or(speed_f[speed_f.len() - 1])
            .abs()
            .max(f64::MIN_POSITIVE);
        Ok(Self {
            thrust_f: lp(Sample::thrust)?,
            drag_f: lp(Sample::drag)?,
            power_f: lp(Sample::power)?,
            speed_f,
            u_ref,
            samples: samples.to_vec(),
            length: setup.shape.length,
            density: setup.fluid.density,
            viscosity: setup.fluid.viscosity,
            frequency: f,
            amplitude: setup.shape.undulation.tail_amplitude(),
            mass,
            glide,
            stop,
            shape: setup.shape.clone(),
        })
    }

    /// The samples, SI.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }
    /// Filtered forward speed at every sample, m/s.
    pub fn speed_filtered(&self) -> &[f64] {
        &self.speed_f
    }
    /// Filtered thrust, N/m.
    pub fn thrust_filtered(&self) -> &[f64] {
        &self.thrust_f
    }
    /// Filtered drag, N/m.
    pub fn drag_filtered(&self) -> &[f64] {
        &self.drag_f
    }
    /// Filtered power P = P_hydro + P_body, W/m.
    pub fn power_filtered(&self) -> &[f64] {
        &self.power_f
    }
    /// U_ref, the mean speed of the last whole tail-beat cycle before the undulation stops, m/s.
    pub fn reference_speed(&self) -> f64 {
        self.u_ref
    }
    /// Body length L, m.
    pub fn length(&self) -> f64 {
        self.length
    }
    /// Fluid density ρ, kg/m³.
    pub fn density(&self) -> f64 {
        self.density
    }
    /// Kinematic viscosity ν, m²/s.
    pub fn viscosity(&self) -> f64 {
        self.viscosity
    }
    /// Tail-beat frequency f, Hz.
    pub fn frequency(&self) -> f64 {
        self.frequency
    }
    /// Measured peak-to-peak tail amplitude A, body lengths.
    pub fn amplitude(&self) -> f64 {
        self.amplitude
    }
    /// Body mass, kg (kg per metre of depth in 2D).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Spatial dimension of the run, 2 or 3.
    pub fn dimension(&self) -> usize {
        self.shape.dimension()
    }

    /// The reference area of the dimensionless forces and powers: L² in 3D, L in 2D (per unit
    /// depth), m² or m.
    pub fn reference_area(&self) -> f64 {
        self.length.powi(self.dimension() as i32 - 1)
    }
    /// Time the undulation stops, s (+∞ when it never does).
    pub fn stop(&self) -> f64 {
        self.stop
    }
    /// The fish's shape and kinematics.
    pub fn shape(&self) -> &FishShape {
        &self.shape
    }
    /// The steady-glide drag curve β is measured against, if any.
    pub fn glide(&self) -> Option<&GlideCurve> {
        self.glide.as_ref()
    }

    /// Accumulated cost of transport Ω* = E/(m g S) at sample `s` (NaN before the body has moved).
    pub fn cot(&self, s: &Sample) -> f64 {
        if s.distance > 0.0 {
            s.energy / (self.mass * GRAVITY * s.distance)
        } else {
            f64::NAN
        }
    }

    /// C_D = 2D/(ρ U² S_wet) for drag `drag` (N, or N/m in 2D), speed `speed` (m/s) and wetted
    /// size `wetted` (area m², or perimeter m in 2D).
    pub fn drag_coefficient(&self, drag: f64, speed: f64, wetted: f64) -> f64 {
        2.0 * drag / (self.density * speed * speed * wetted)
    }

    /// Drag amplification β = C_D / C_D,glide(Re) of step `k` from the filtered drag and speed
    /// (NaN without a glide curve).
    pub fn beta(&self, k: usize) -> f64 {
        let Some(g) = &self.glide else {
            return f64::NAN;
        };
        let (d, u) = (self.drag_f[k], self.speed_f[k]);
        let cd = self.drag_coefficient(d, u, self.samples[k].wetted);
        cd / g.coefficient(u.abs() * self.length / self.viscosity)
    }

    /// Time-weighted mean of `value` over `[a, b)` (NaN if no step falls there).
    pub fn mean_over(&self, a: f64, b: f64, value: impl Fn(usize) -> f64) -> f64 {
        let (mut sum, mut span) = (0.0, 0.0);
        for k in 1..self.samples.len() {
            let (t0, t1) = (self.samples[k - 1].time, self.samples[k].time);
            if t0 >= a && t1 <= b {
                let v = 0.5 * (value(k - 1) + value(k));
                if v.is_finite() {
                    sum += v * (t1 - t0);
                    span += t1 - t0;
                }
            }
        }
        if span > 0.0 { sum / span } else { f64::NAN }
    }

    /// M dU/dt of the filtered forward speed at every step, N/m: the net forward force the body actually
    /// felt while free (central differences; one-sided at the ends). Thrust − drag of the element split
    /// should equal it; their difference measures the split's inconsistency (docs/VALIDATION.md).
    pub fn inertial_force(&self) -> Vec<f64> {
        let n = self.samples.len();
        (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                let dt = self.samples[b].time - self.samples[a].time;
                if dt > 0.0 {
                    self.mass * (self.speed_f[b] - self.speed_f[a]) / dt
                } else {
                    0.0
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Samples of a body accelerating at `accel` m/s² whose split reports `excess` N/m more net
    /// thrust than that takes, at uneven steps.
    fn accelerating(mass: f64, accel: f64, excess: f64) -> Vec<Sample> {
        let mut t = 0.0;
        (0..200)
            .map(|k| {
                let s = Sample {
                    time: t,
                    speed: 0.01 + accel * t,
                    pressure_thrust: mass * accel + excess + 0.004 * (k as f64).sin(),
                    pressure_drag: 0.004 * (k as f64).sin(),
                    ..Sample::default()
                };
                t += 1e-3 * (1.0 + 0.5 * ((k % 3) as f64));
                s
            })
            .collect()
    }

    #[test]
    fn split_residual_is_the_excess_of_net_thrust_over_mass_times_acceleration() {
        let mass = 0.023;
        let samples = accelerating(mass, 0.4, 0.003);
        let r = split_residual(&samples, mass, 0.05, 0.25);
        assert!((r - 0.003).abs() < 1e-12, "{r}");
        let consistent = accelerating(mass, 0.4, 0.0);
        assert!(split_residual(&consistent, mass, 0.05, 0.25).abs() < 1e-12);
        assert!(split_residual(&samples, mass, 5.0, 6.0).is_nan());
    }
}
