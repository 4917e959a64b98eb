//! Midline kinematics of the paper's Eq. 1 with the constant-length correction.
//!
//! The lateral excursion curve y = H(x, t) = a(t)·α·x²·sin(2πx/λ − 2πft) (x, y in body lengths from the
//! snout, t in seconds) is kept, and every material point of the midline, labelled by its arc length
//! s ∈ [0, 1], sits on that curve where the arc length from the snout reaches s:
//! S(x, t) = ∫₀ˣ sqrt(1 + H_x²) dx' = s. The body therefore never stretches, and the tail's lateral
//! excursion is smaller than the uncorrected 2α.
//!
//! Velocities and accelerations at fixed s are analytic: with g = S_x = sqrt(1 + H_x²),
//! S_t = ∫₀ˣ H_x H_xt / g dx' and S_tt = ∫₀ˣ (H_xt²/g³ + H_x H_xtt/g) dx',
//! x_t = −S_t/g, x_tt = −(S_tt + 2 x_t H_x H_xt/g + x_t² H_x H_xx/g)/g,
//! y_t = H_t + H_x x_t, y_tt = H_tt + 2 H_xt x_t + H_xx x_t² + H_x x_tt.

use crate::error::{SwimmerError, require};
use crate::quadrature::gauss_legendre;
use std::f64::consts::TAU;

/// Body-wave length λ of the paper's carangiform swimmer, body lengths.
pub const DEFAULT_WAVELENGTH: f64 = 1.1;

/// Gauss–Legendre points per panel of the arc-length integrals (degree 19).
const PANEL_POINTS: usize = 10;
/// Widest panel of the arc-length integrals, body lengths: with ten points per panel the integrals of
/// the analytic integrands are exact to round-off for the amplitudes a fish uses.
const PANEL_WIDTH: f64 = 0.05;
/// Accepted residual of the arc-length equation S(x, t) = s, body lengths.
const ARC_TOLERANCE: f64 = 1e-14;

/// How the undulation is switched on and off: the envelope a(t) ∈ [0, 1] multiplying H.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Envelope {
    /// Undulating at full amplitude at all times, a = 1.
    Always,
    /// One burst: a rises at `start`, stays 1, and falls at `stop` (seconds). With `ramp = 0` a jumps
    /// (its derivatives are zero); otherwise each switch is the C² smoothstep 10τ³ − 15τ⁴ + 6τ⁵ over
    /// `ramp` seconds, rising over [start, start + ramp] and falling over [stop, stop + ramp].
    /// Outside the burst the body is straight.
    Burst {
        /// Time the undulation starts to rise, seconds.
        start: f64,
        /// Time it starts to fall, seconds (`stop ≥ start + ramp`; may be +∞).
        stop: f64,
        /// Duration of each switch, seconds (≥ 0).
        ramp: f64,
    },
}

impl Envelope {
    /// Checks the burst times (finite start, non-negative finite ramp, stop no earlier than the end
    /// of the rise).
    pub fn validate(&self) -> Result<(), SwimmerError> {
        match *self {
            Self::Always => Ok(()),
            Self::Burst { start, stop, ramp } => {
                require(
                    start.is_finite(),
                    "kinematics.envelope.start",
                    "a finite time in seconds",
                    start,
                )?;
                require(
                    ramp.is_finite() && ramp >= 0.0,
                    "kinematics.envelope.ramp",
                    "a non-negative finite duration in seconds",
                    ramp,
                )?;
                require(
                    stop >= start + ramp,
                    "kinematics.envelope.stop",
                    "a time no earlier than start + ramp (seconds)",
                    stop,
                )
            }
        }
    }

    /// The envelope a(t), dimensionless, at time `t` (seconds).
    pub fn value(&self, t: f64) -> f64 {
        self.eval(t)[0]
    }

    /// Its rate ȧ(t), 1/s.
    pub fn rate(&self, t: f64) -> f64 {
        self.eval(t)[1]
    }

    /// Its second derivative ä(t), 1/s².
    pub fn acceleration(&self, t: f64) -> f64 {
        self.eval(t)[2]
    }

    /// [a, ȧ, ä] at time `t`.
    fn eval(&self, t: f64) -> [f64; 3] {
        match *self {
            Self::Always => [1.0, 0.0, 0.0],
            Self::Burst { start, stop, ramp } => {
                if t < start || t >= stop + ramp {
                    [0.0, 0.0, 0.0]
                } else if ramp == 0.0 || (t >= start + ramp && t < stop) {
                    [1.0, 0.0, 0.0]
                } else if t < start + ramp {
                    smoothstep((t - start) / ramp, ramp)
                } else {
                    let [p, dp, ddp] = smoothstep((t - stop) / ramp, ramp);
                    [1.0 - p, -dp, -ddp]
                }
            }
        }
    }
}

/// The smoothstep P(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its time derivatives for a switch lasting `ramp` seconds.
fn smoothstep(tau: f64, ramp: f64) -> [f64; 3] {
    let p = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    let dp = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
    let ddp = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau);
    [p.clamp(0.0, 1.0), dp / ramp, ddp / (ramp * ramp)]
}

/// The undulation of the midline: frequency, amplitude factor, body-wave length and envelope.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Undulation {
    /// Tail-beat frequency f, Hz (> 0).
    pub frequency: f64,
    /// Amplitude factor α of Eq. 1 (≥ 0; 0 is a straight body), body lengths⁻¹ times body lengths² — the
    /// lateral excursion at x is α x².
    pub alpha: f64,
    /// Body-wave length λ, body lengths (> 0).
    pub wavelength: f64,
    /// When the undulation is on.
    pub envelope: Envelope,
}

/// One material point of a midline. Units are those of the container: body lengths and seconds in a
/// [`Midline`], metres and seconds in a [`crate::fish::Deformation`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MidlinePoint {
    /// Arc length from the snout, body lengths (the material label, the same in every unit system).
    pub s: f64,
    /// Position [x, y].
    pub position: [f64; 2],
    /// Velocity at fixed s.
    pub velocity: [f64; 2],
    /// Acceleration at fixed s.
    pub acceleration: [f64; 2],
    /// Unit tangent T, pointing from snout to tail.
    pub tangent: [f64; 2],
    /// Curvature dθ/ds (1/length; positive when the midline turns towards its left normal N).
    pub curvature: f64,
    /// Rate of the tangent angle θ̇ at fixed s, rad/s.
    pub angular_velocity: f64,
    /// Its rate θ̈, rad/s².
    pub angular_acceleration: f64,
}

impl MidlinePoint {
    /// The left unit normal N = (−T_y, T_x); Ṅ = −θ̇ T.
    pub fn normal(&self) -> [f64; 2] {
        [-self.tangent[1], self.tangent[0]]
    }
}

/// The midline at one instant: n + 1 material points at s_k = k/n, in the kinematic frame (snout at the
/// origin, body axis along +x), body lengths and seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Midline {
    /// Time, seconds.
    pub time: f64,
    /// Points from snout (s = 0) to tail (s = 1).
    pub points: Vec<MidlinePoint>,
}

/// H and its partial derivatives at one (x, t).
struct Wave {
    h: f64,
    hx: f64,
    hxx: f64,
    hxxx: f64,
    ht: f64,
    hxt: f64,
    hxxt: f64,
    htt: f64,
    hxtt: f64,
}

impl Undulation {
    /// A validated undulation; `frequency` (Hz) and `wavelength` (body lengths) must be positive and
    /// finite, `alpha` non-negative and finite, and the envelope well ordered.
    pub fn new(
        frequency: f64,
        alpha: f64,
        wavelength: f64,
        envelope: Envelope,
    ) -> Result<Self, SwimmerError> {
        let u = Self {
            frequency,
            alpha,
            wavelength,
            envelope,
        };
        u.validate()?;
        Ok(u)
    }

    /// Continuous undulation (a = 1) with the paper's wavelength λ = 1.1 body lengths.
    pub fn continuous(frequency: f64, alpha: f64) -> Result<Self, SwimmerError> {
        Self::new(frequency, alpha, DEFAULT_WAVELENGTH, Envelope::Always)
    }

    /// Checks the fields (see [`Undulation::new`]).
    pub fn validate(&self) -> Result<(), SwimmerError> {
        require(
            self.frequency.is_finite() && self.frequency > 0.0,
            "kinematics.frequency",
            "a positive finite frequency in Hz",
            self.frequency,
        )?;
        require(
            self.alpha.is_finite() && self.alpha >= 0.0,
            "kinematics.alpha",
            "a non-negative finite amplitude factor",
            self.alpha,
        )?;
        require(
            self.wavelength.is_finite() && self.wavelength > 0.0,
            "kinematics.wavelength",
            "a positive finite length in body lengths",
            self.wavelength,
        )?;
        self.envelope.validate()
    }

    /// The corrected midline at time `t` (seconds) with `n` intervals (n + 1 points at s_k = k/n;
    /// `n = 0` is taken as 1), in the kinematic frame, body lengths and seconds.
    pub fn midline(&self, t: f64, n: usize) -> Midline {
        Midline {
            time: t,
            points: self.solve(t, n.max(1), self.envelope.eval(t)),
        }
    }

    /// Peak-to-peak lateral excursion of the tail A over one cycle at full envelope (a = 1), body
    /// lengths, from the corrected kinematics: the tail position is sampled at 180 phases and both
    /// extremes are refined by golden-section search.
    pub fn tail_amplitude(&self) -> f64 {
        let period = 1.0 / self.frequency;
        let tail = |t: f64| self.solve(t, 1, [1.0, 0.0, 0.0])[1].position[1];
        let samples = 180;
        let step = period / samples as f64;
        let ys: Vec<f64> = (0..samples).map(|i| tail(i as f64 * step)).collect();
        let extreme = |sign: f64| {
            let k = (0..samples)
                .max_by(|&a, &b| (sign * ys[a]).total_cmp(&(sign * ys[b])))
                .unwrap_or(0);
            let centre = k as f64 * step;
            golden_max(
                |t| sign * tail(t),
                centre - step,
                centre + step,
                1e-10 * period,
            )
        };
        extreme(1.0) + extreme(-1.0)
    }

    /// H and its derivatives at (x, t) for envelope values `env` = [a, ȧ, ä].
    fn wave(&self, x: f64, t: f64, env: [f64; 3]) -> Wave {
        let [a, da, dda] = env;
        let (al, k, w) = (self.alpha, TAU / self.wavelength, TAU * self.frequency);
        let (sn, cs) = (k * x - w * t).sin_cos();
        let x2 = x * x;
        // E = α x² sin φ, φ = kx − ωt; a time derivative at fixed x is −ω ∂/∂φ.
        let e = al * x2 * sn;
        let ex = al * (2.0 * x * sn + k * x2 * cs);
        let exx = al * (2.0 * sn + 4.0 * k * x * cs - k * k * x2 * sn);
        let exxx = al * (6.0 * k * cs - 6.0 * k * k * x * sn - k * k * k * x2 * cs);
        let et = -w * al * x2 * cs;
        let ext = -w * al * (2.0 * x * cs - k * x2 * sn);
        let exxt = -w * al * (2.0 * cs - 4.0 * k * x * sn - k * k * x2 * cs);
        let ett = -w * w * e;
        let extt = -w * w * ex;
        Wave {
            h: a * e,
            hx: a * ex,
            hxx: a * exx,
            hxxx: a * exxx,
            ht: da * e + a * et,
            hxt: da * ex + a * ext,
            hxxt: da * exx + a * exxt,
            htt: dda * e + 2.0 * da * et + a * ett,
            hxtt: dda * ex + 2.0 * da * ext + a * extt,
        }
    }

    /// ∫ from x0 to x1 of [g, H_x H_xt/g, H_xt²/g³ + H_x H_xtt/g] (g = sqrt(1 + H_x²)) by composite
    /// Gauss–Legendre; `full = false` integrates only the first (the arc length).
    fn integrals(
        &self,
        rule: &[(f64, f64)],
        x0: f64,
        x1: f64,
        t: f64,
        env: [f64; 3],
        full: bool,
    ) -> [f64; 3] {
        let panels = ((x1 - x0).abs() / PANEL_WIDTH).ceil().max(1.0) as usize;
        let h = (x1 - x0) / panels as f64;
        let mut sum = [0.0; 3];
        for p in 0..panels {
            let mid = x0 + (p as f64 + 0.5) * h;
            for &(xi, wi) in rule {
                let v = self.wave(mid + 0.5 * h * xi, t, env);
                let g = (1.0 + v.hx * v.hx).sqrt();
                let wt = wi * 0.5 * h;
                sum[0] += wt * g;
                if full {
                    sum[1] += wt * v.hx * v.hxt / g;
                    sum[2] += wt * (v.hxt * v.hxt / (g * g * g) + v.hx * v.hxtt / g);
                }
            }
        }
        sum
    }

    /// The midline points at s_k = k/n for envelope values `env`.
    fn solve(&self, t: f64, n: usize, env: [f64; 3]) -> Vec<MidlinePoint> {
        let rule = gauss_legendre(PANEL_POINTS);
        let mut points = Vec::with_capacity(n + 1);
        // Anchor: the last solved point and the integrals S, S_t, S_tt up to it.
        let (mut xa, mut acc) = (0.0, [0.0; 3]);
        for k in 0..=n {
            let s = k as f64 / n as f64;
            let x = if k == 0 {
                0.0
            } else {
                // Safeguarded Newton on S(x) = s in [xa, xa + (s − S(xa))]: S_x = g ≥ 1.
                let gap = s - acc[0];
                let (mut lo, mut hi) = (xa, xa + gap.max(0.0));
                let ga = (1.0 + self.wave(xa, t, env).hx.powi(2)).sqrt();
                let mut x = xa + gap / ga;
                for _ in 0..100 {
                    let f = acc[0] + self.integrals(&rule, xa, x, t, env, false)[0] - s;
                    if f.abs() <= ARC_TOLERANCE {
                        break;
                    }
                    if f > 0.0 {
                        hi = x;
                    } else {
                        lo = x;
                    }
                    let g = (1.0 + self.wave(x, t, env).hx.powi(2)).sqrt();
                    let next = x - f / g;
                    x = if next > lo && next < hi {
                        next
                    } else {
                        0.5 * (lo + hi)
                    };
                }
                let inc = self.integrals(&rule, xa, x, t, env, true);
                for (a, i) in acc.iter_mut().zip(inc) {
                    *a += i;
                }
                xa = x;
                x
            };
            points.push(self.point(s, x, t, env, acc));
        }
        points
    }

    /// The material point at arc length `s` sitting at `x`, from the integrals `acc` = [S, S_t, S_tt].
    fn point(&self, s: f64, x: f64, t: f64, env: [f64; 3], acc: [f64; 3]) -> MidlinePoint {
        let v = self.wave(x, t, env);
        let q = v.hx;
        let g2 = 1.0 + q * q;
        let g = g2.sqrt();
        let xt = -acc[1] / g;
        let xtt = -(acc[2] + 2.0 * xt * q * v.hxt / g + xt * xt * q * v.hxx / g) / g;
        let yt = v.ht + q * xt;
        let ytt = v.htt + 2.0 * v.hxt * xt + v.hxx * xt * xt + q * xtt;
        // Material rates of the slope q = H_x(x(s, t), t).
        let dq = v.hxt + v.hxx * xt;
        let ddq = v.hxtt + 2.0 * v.hxxt * xt + v.hxxx * xt * xt + v.hxx * xtt;
        MidlinePoint {
            s,
            position: [x, v.h],
            velocity: [xt, yt],
            acceleration: [xtt, ytt],
            tangent: [1.0 / g, q / g],
            curvature: v.hxx / (g2 * g),
            angular_velocity: dq / g2,
            angular_acceleration: ddq / g2 - 2.0 * q * dq * dq / (g2 * g2),
        }
    }
}

/// Maximiser's value of a unimodal `f` on [a, b] by golden-section search to bracket width `tol`.
fn golden_max(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    fc.max(fd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Arc length of y = α a x² sin(kx − ωt) from 0 to `x`, written out independently of `Undulation`,
    /// with 16-point Gauss–Legendre on 64 panels.
    fn reference_arc(u: &Undulation, t: f64, x: f64) -> f64 {
        let a = u.envelope.value(t);
        let (k, w) = (TAU / u.wavelength, TAU * u.frequency);
        let slope = |x: f64| {
            let p = k * x - w * t;
            a * u.alpha * (2.0 * x * p.sin() + k * x * x * p.cos())
        };
        let rule = gauss_legendre(16);
        let h = x / 64.0;
        (0..64)
            .map(|i| {
                let mid = (i as f64 + 0.5) * h;
                rule.iter()
                    .map(|(xi, wi)| wi * 0.5 * h * (1.0 + slope(mid + 0.5 * h * xi).powi(2)).sqrt())
                    .sum::<f64>()
            })
            .sum()
    }

    fn polygon_length(m: &Midline) -> f64 {
        m.points
            .windows(2)
            .map(|p| {
                let d = [
                    p[1].position[0] - p[0].position[0],
                    p[1].position[1] - p[0].position[1],
                ];
                d[0].hypot(d[1])
            })
            .sum()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]
        #[test]
        fn the_midline_keeps_its_length(alpha in 0.0..0.3f64, f in 1.0..20.0f64, t in 0.0..1.0f64) {
            let u = Undulation::continuous(f, alpha).unwrap();
            for p in &u.midline(t, 200).points {
                let arc = reference_arc(&u, t, p.position[0]);
                prop_assert!((arc - p.s).abs() <= 1e-12, "s {} arc {}", p.s, arc);
            }
            // The chord polygon is short by O(1/n²); Richardson extrapolation removes that term.
            let (l1, l2) = (polygon_length(&u.midline(t, 1000)), polygon_length(&u.midline(t, 2000)));
            let extrapolated = (4.0 * l2 - l1) / 3.0;
            prop_assert!((extrapolated - 1.0).abs() <= 1e-10, "length {extrapolated} ({l1}, {l2})");
        }
    }

    /// Fourth-order central difference of `f` at `t` with step `h`.
    fn rate<const N: usize>(f: impl Fn(f64) -> [f64; N], t: f64, h: f64) -> [f64; N] {
        let (a, b, c, d) = (f(t - 2.0 * h), f(t - h), f(t + h), f(t + 2.0 * h));
        std::array::from_fn(|i| (a[i] - 8.0 * b[i] + 8.0 * c[i] - d[i]) / (12.0 * h))
    }

    fn assert_close<const N: usize>(what: &str, exact: [f64; N], fd: [f64; N], tol: f64) {
        for i in 0..N {
            assert!(
                (exact[i] - fd[i]).abs() <= tol * (1.0 + exact[i].abs()),
                "{what}[{i}]: analytic {} vs difference {}",
                exact[i],
                fd[i]
            );
        }
    }

    #[test]
    fn analytic_rates_match_differences_in_time() {
        let burst = Envelope::Burst {
            start: 0.02,
            stop: 0.2,
            ramp: 0.1,
        };
        for (f, alpha, env, t) in [
            (10.0, 0.11, Envelope::Always, 0.0137),
            (3.0, 0.3, Envelope::Always, 0.4),
            (10.0, 0.2, burst, 0.061),
            (10.0, 0.2, burst, 0.243),
        ] {
            let u = Undulation::new(f, alpha, DEFAULT_WAVELENGTH, env).unwrap();
            let n = 16;
            let h = 1e-3 / f;
            let at = |t: f64| u.midline(t, n).points;
            let now = at(t);
            for (k, p) in now.iter().enumerate() {
                let pos = |t: f64| at(t)[k].position;
                let vel = |t: f64| at(t)[k].velocity;
                let angle = |t: f64| [at(t)[k].tangent[1].atan2(at(t)[k].tangent[0])];
                let omega = |t: f64| [at(t)[k].angular_velocity];
                assert_close("velocity", p.velocity, rate(pos, t, h), 1e-8);
                assert_close("acceleration", p.acceleration, rate(vel, t, h), 1e-7);
                assert_close(
                    "angular velocity",
                    [p.angular_velocity],
                    rate(angle, t, h),
                    1e-8,
                );
                assert_close(
                    "angular acceleration",
                    [p.angular_acceleration],
                    rate(omega, t, h),
                    1e-7,
                );
            }
        }
    }

    #[test]
    fn inextensible_midline_rotates_its_velocity_along_s() {
        // d(velocity)/ds = θ̇ N and dT/ds = κ N for a midline of constant length.
        let u = Undulation::continuous(7.0, 0.2).unwrap();
        let n = 2000;
        let m = u.midline(0.031, n);
        let ds = 1.0 / n as f64;
        for k in (1..n).step_by(97) {
            let (a, p, b) = (&m.points[k - 1], &m.points[k], &m.points[k + 1]);
            for (i, nrm) in p.normal().into_iter().enumerate() {
                let dv = (b.velocity[i] - a.velocity[i]) / (2.0 * ds);
                assert!((dv - p.angular_velocity * nrm).abs() < 1e-4 * (1.0 + dv.abs()));
                let dt = (b.tangent[i] - a.tangent[i]) / (2.0 * ds);
                assert!((dt - p.curvature * nrm).abs() < 1e-4 * (1.0 + dt.abs()));
            }
        }
    }

    #[test]
    fn small_amplitudes_approach_the_uncorrected_two_alpha() {
        let a = Undulation::continuous(1.0, 1e-4).unwrap().tail_amplitude();
        assert!((a / 2e-4 - 1.0).abs() < 1e-6, "A = {a}");
    }

    #[test]
    fn refined_amplitude_matches_a_fine_phase_sweep() {
        let u = Undulation::continuous(10.0, 0.11).unwrap();
        let n = 20_000;
        let tail: Vec<f64> = (0..n)
            .map(|i| u.midline(i as f64 / (n as f64 * u.frequency), 1).points[1].position[1])
            .collect();
        let sweep = tail.iter().copied().fold(f64::MIN, f64::max)
            - tail.iter().copied().fold(f64::MAX, f64::min);
        let a = u.tail_amplitude();
        assert!((a - sweep).abs() < 1e-6, "refined {a} vs sweep {sweep}");
        assert!(a >= sweep - 1e-12, "refinement found less than the sweep");
    }

    #[test]
    fn the_length_correction_shortens_the_excursion() {
        let mut last = 0.0;
        for alpha in [0.02, 0.06, 0.11, 0.22] {
            let a = Undulation::continuous(5.0, alpha).unwrap().tail_amplitude();
            assert!(a < 2.0 * alpha && a > last, "alpha {alpha}: A = {a}");
            last = a;
        }
    }

    #[test]
    fn envelope_is_smooth_and_switches_off_to_a_straight_body() {
        let env = Envelope::Burst {
            start: 0.1,
            stop: 0.5,
            ramp: 0.2,
        };
        let h = 1e-5;
        for i in 0..=1000 {
            let t = i as f64 * 1e-3;
            let da = (env.value(t + h) - env.value(t - h)) / (2.0 * h);
            let dda = (env.rate(t + h) - env.rate(t - h)) / (2.0 * h);
            assert!((da - env.rate(t)).abs() < 1e-6, "t {t}");
            // ä is continuous too (C²): the difference quotient of ȧ agrees everywhere, to O(h) where
            // the third derivative jumps (60/ramp³ at the ends of each switch), ä itself being O(1/ramp²).
            assert!((dda - env.acceleration(t)).abs() < 0.05, "t {t}");
            assert!((0.0..=1.0).contains(&env.value(t)));
        }
        assert_eq!(env.value(0.05), 0.0);
        assert_eq!(env.value(0.35), 1.0);
        assert!((env.value(0.2) - 0.5).abs() < 1e-15);
        let abrupt = Envelope::Burst {
            start: 0.1,
            stop: 0.5,
            ramp: 0.0,
        };
        assert_eq!(
            [abrupt.value(0.0999), abrupt.value(0.1), abrupt.value(0.5)],
            [0.0, 1.0, 0.0]
        );
        assert_eq!(abrupt.rate(0.1), 0.0);
        let u = Undulation::new(10.0, 0.2, DEFAULT_WAVELENGTH, abrupt).unwrap();
        for p in &u.midline(0.7, 8).points {
            assert!(p.position[1] == 0.0 && (p.position[0] - p.s).abs() < 1e-14);
            assert_eq!(p.velocity, [0.0, 0.0]);
        }
    }

    #[test]
    fn invalid_parameters_name_their_field() {
        let field = |r: Result<Undulation, SwimmerError>| match r {
            Err(SwimmerError::Invalid { field, .. }) => field,
            Err(e) => format!("another error: {e}"),
            Ok(_) => String::from("accepted"),
        };
        assert_eq!(
            field(Undulation::continuous(0.0, 0.1)),
            "kinematics.frequency"
        );
        assert_eq!(field(Undulation::continuous(1.0, -0.1)), "kinematics.alpha");
        assert_eq!(
            field(Undulation::new(1.0, 0.1, f64::NAN, Envelope::Always)),
            "kinematics.wavelength"
        );
        let bad = Envelope::Burst {
            start: 1.0,
            stop: 1.1,
            ramp: 0.2,
        };
        assert_eq!(
            field(Undulation::new(1.0, 0.1, 1.1, bad)),
            "kinematics.envelope.stop"
        );
    }
}
