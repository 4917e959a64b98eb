//! A free, neutrally buoyant ellipsoid released sideways in 3D: it must keep the share of its speed
//! that potential flow gives through Lamb's added-mass coefficients, and its viscous decay must not
//! depend on the time step. The 3D counterpart of the released circle and ellipse (free_body.rs),
//! with the proportions of a fish's body: long in x, thin across (y), taller (z).

use flow::body::mu0;
use flow::{Body, Boundaries, FlowSettings, Grid, Simulation};

/// A tri-axial ellipsoid with semi-axes `r` centred at `centre`, at rest in its own definition (a
/// free body's rigid motion comes from the solver).
struct Ellipsoid {
    r: [f64; 3],
    centre: [f64; 3],
}

impl Body<3> for Ellipsoid {
    fn distance(&self, x: [f64; 3], _t: f64) -> f64 {
        // First-order distance k0 (k0 − 1) / k1: exact zero level set, unit gradient on it.
        let p: [f64; 3] = std::array::from_fn(|d| x[d] - self.centre[d]);
        let k0 = (0..3)
            .map(|d| (p[d] / self.r[d]).powi(2))
            .sum::<f64>()
            .sqrt();
        let k1 = (0..3)
            .map(|d| (p[d] / (self.r[d] * self.r[d])).powi(2))
            .sum::<f64>()
            .sqrt();
        if k1 == 0.0 {
            -self.r.iter().cloned().fold(f64::INFINITY, f64::min)
        } else {
            k0 * (k0 - 1.0) / k1
        }
    }
    fn velocity(&self, _x: [f64; 3], _t: f64) -> [f64; 3] {
        [0.0; 3]
    }
    fn bounds(&self, _t: f64) -> ([f64; 3], [f64; 3]) {
        (
            std::array::from_fn(|d| self.centre[d] - self.r[d]),
            std::array::from_fn(|d| self.centre[d] + self.r[d]),
        )
    }
    fn centre(&self, _t: f64) -> [f64; 3] {
        self.centre
    }
}

/// Lamb's coefficient `α_i = a₁a₂a₃ ∫₀^∞ dλ / ((a_i² + λ) Δ(λ))`, `Δ = Π sqrt(a_j² + λ)`, by
/// Simpson's rule on `λ = a_min² (1/s² − 1)`, which maps `[0, ∞)` onto `s ∈ (0, 1]` smoothly.
fn lamb_alpha(r: [f64; 3], i: usize) -> f64 {
    let m = r.iter().cloned().fold(f64::INFINITY, f64::min);
    let integrand = |s: f64| -> f64 {
        if s == 0.0 {
            return 0.0;
        }
        let lambda = m * m * (1.0 / (s * s) - 1.0);
        let dl_ds = 2.0 * m * m / (s * s * s);
        let delta: f64 = r.iter().map(|a| (a * a + lambda).sqrt()).product();
        dl_ds / ((r[i] * r[i] + lambda) * delta)
    };
    let n = 20_000;
    let ds = 1.0 / n as f64;
    let sum: f64 = (0..=n)
        .map(|k| {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * integrand(k as f64 * ds)
        })
        .sum();
    r[0] * r[1] * r[2] * sum * ds / 3.0
}

/// A periodic box of `cells` cells of side `h` centred on the free ellipsoid, released with speed 1
/// along y (the fluid under its mask moves with it, the rest is at rest), then projected.
fn released(r: [f64; 3], cells: [usize; 3], h: f64, cfl: f64, nu: f64) -> Simulation<3> {
    let origin = std::array::from_fn(|d| -0.5 * cells[d] as f64 * h);
    let grid = Grid::new(cells, h, origin).unwrap();
    let mut s = FlowSettings::new(nu, 1.0, h);
    s.cfl = cfl;
    s.viscous_limit = cfl;
    s.kernel_width = 1.0;
    s.dt_max = cfl * h;
    let eps = s.kernel_width * h;
    let body = Ellipsoid {
        r,
        centre: [0.0; 3],
    };
    let shape = Ellipsoid {
        r,
        centre: [0.0; 3],
    };
    let mut sim =
        Simulation::new(grid, Boundaries::periodic(), s, vec![Box::new(body)], true).unwrap();
    sim.set_free(0).unwrap();
    sim.set_velocity(|a, x| {
        if a == 1 {
            1.0 - mu0(shape.distance(x, 0.0), eps)
        } else {
            0.0
        }
    });
    sim.project_velocity().unwrap();
    sim
}

/// Semi-axes of the test body (length units): 0.5 long, 0.15 across, 0.25 tall.
const AXES: [f64; 3] = [0.5, 0.15, 0.25];
/// Periodic box (length units): 2 × 1.5 × 1.5.
const BOX: [f64; 3] = [2.0, 1.5, 1.5];

fn cells_for(h: f64) -> [usize; 3] {
    BOX.map(|l| (l / h).round() as usize)
}

#[test]
fn lamb_coefficients_of_a_sphere_and_their_sum() {
    // Independent checks of the quadrature: α = 2/3 for a sphere, Σ α_i = 2 for any ellipsoid.
    let sphere = lamb_alpha([1.0; 3], 0);
    assert!((sphere - 2.0 / 3.0).abs() < 1e-9, "sphere α {sphere}");
    let sum: f64 = (0..3).map(|i| lamb_alpha(AXES, i)).sum();
    assert!((sum - 2.0).abs() < 1e-9, "Σ α {sum}");
}

#[test]
fn a_released_ellipsoid_keeps_the_speed_that_its_added_mass_leaves_it() {
    let alpha = lamb_alpha(AXES, 1);
    let k = alpha / (2.0 - alpha);
    let volume = 4.0 / 3.0 * std::f64::consts::PI * AXES.iter().product::<f64>();
    // The periodic box keeps the mean momentum φ V₀ in the water and the body alike (φ the solid
    // fraction); the rest is shared as in unbounded potential flow.
    let phi = volume / BOX.iter().product::<f64>();
    let expected = phi + (1.0 - phi) / (1.0 + k);
    let mut errors = Vec::new();
    for h in [0.05, 0.025] {
        let mut sim = released(AXES, cells_for(h), h, 0.4, 1e-3);
        sim.step().unwrap();
        let r = sim.rigid_velocity(0).unwrap();
        let v = r.linear[1];
        assert!(
            r.linear[0].abs() < 1e-4 * v && r.linear[2].abs() < 1e-4 * v,
            "a symmetric release must not drift beyond the pressure tolerance: {r:?}"
        );
        errors.push((h, v, v / expected - 1.0));
    }
    eprintln!("kept speed (h, v, error): {errors:?}; potential flow {expected:.5}, k = {k:.5}");
    // The smeared band mixes fluid into the body's mean: first order in ε/b (≈ 0.85 for the
    // released circle, free_body.rs). Its first-order extrapolation must land on Lamb's value.
    let order = (errors[0].2 / errors[1].2).log2();
    assert!(
        order > 0.7,
        "kept speed {errors:?}: order {order:.2}, potential flow {expected:.4} (k = {k:.4})"
    );
    let limit = 2.0 * errors[1].1 - errors[0].1;
    assert!(
        (limit / expected - 1.0).abs() < 0.02,
        "kept speed {errors:?} extrapolates to {limit:.4}, potential flow {expected:.4} (k = {k:.4})"
    );
}

#[test]
fn a_free_ellipsoid_decays_monotonically_and_independently_of_the_time_step() {
    let h = 0.05;
    let history = |cfl: f64| -> Vec<(f64, f64)> {
        let mut sim = released(AXES, cells_for(h), h, cfl, 1e-2);
        let mut out = Vec::new();
        while sim.time() < 0.3 {
            sim.step().unwrap();
            let r = sim.rigid_velocity(0).unwrap();
            assert!(
                r.angular
                    .iter()
                    .all(|w| w.abs() * AXES[0] < 1e-4 * r.linear[1].abs()),
                "a symmetric release must not spin beyond the pressure tolerance: {r:?}"
            );
            out.push((sim.time(), r.linear[1]));
        }
        out
    };
    let coarse = history(0.4);
    let fine = history(0.2);
    for w in coarse.windows(2).chain(fine.windows(2)) {
        assert!(
            w[1].1 <= w[0].1 + 1e-12 && w[1].1 > 0.0,
            "sideways speed must decay monotonically: {:?} -> {:?}",
            w[0],
            w[1]
        );
    }
    let at = |hist: &[(f64, f64)], t: f64| -> f64 {
        let k = hist.iter().position(|p| p.0 >= t).unwrap();
        let (a, b) = (hist[k - 1], hist[k]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    };
    let rate = |hist: &[(f64, f64)]| (at(hist, 0.28) / at(hist, 0.05)).ln();
    let (rc, rf) = (rate(&coarse), rate(&fine));
    eprintln!(
        "decay {rc:.5} / {rf:.5}; U(0.28) {:.5} / {:.5}; first {:.5} / {:.5}",
        at(&coarse, 0.28),
        at(&fine, 0.28),
        coarse[0].1,
        fine[0].1
    );
    assert!(
        (rc / rf - 1.0).abs() < 0.01,
        "decay ln U(0.28)/U(0.05): {rc:.5} (cfl 0.4) vs {rf:.5} (cfl 0.2)"
    );
}
