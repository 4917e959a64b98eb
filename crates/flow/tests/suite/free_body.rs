//! Free, neutrally buoyant bodies: the rigid velocity follows from the momentum of the fluid under
//! the mask. Released bodies must share their momentum with the fluid as potential flow says (added
//! mass), conserve the total momentum exactly in a periodic box, and decay smoothly and the same way
//! whatever the time step — the failure of force-driven coupling at density ratio 1.

use flow::body::mu0;
use flow::{Ball, Body, Boundaries, FlowSettings, Grid, Simulation, Translation};

/// An ellipse with semi-axes `a` (along x) and `b` (along y) centred at the origin, at rest in its
/// own definition (a free body's rigid motion comes from the solver).
struct Ellipse {
    a: f64,
    b: f64,
    centre: [f64; 2],
}

impl Body<2> for Ellipse {
    fn distance(&self, x: [f64; 2], _t: f64) -> f64 {
        let (px, py) = (x[0] - self.centre[0], x[1] - self.centre[1]);
        let k0 = ((px / self.a).powi(2) + (py / self.b).powi(2)).sqrt();
        let k1 = ((px / (self.a * self.a)).powi(2) + (py / (self.b * self.b)).powi(2)).sqrt();
        if k1 == 0.0 {
            -self.b
        } else {
            k0 * (k0 - 1.0) / k1
        }
    }
    fn velocity(&self, _x: [f64; 2], _t: f64) -> [f64; 2] {
        [0.0; 2]
    }
    fn bounds(&self, _t: f64) -> ([f64; 2], [f64; 2]) {
        let c = self.centre;
        (
            [c[0] - self.a, c[1] - self.b],
            [c[0] + self.a, c[1] + self.b],
        )
    }
    fn centre(&self, _t: f64) -> [f64; 2] {
        self.centre
    }
}

/// A periodic box of side `side` with `n` cells a side and the free body `make()` released with
/// velocity `v0` (the fluid under its mask moves with it, the rest is at rest).
fn released(
    make: impl Fn() -> Box<dyn Body<2>>,
    side: f64,
    n: usize,
    v0: [f64; 2],
    cfl: f64,
    nu: f64,
    kernel_width: f64,
) -> Simulation<2> {
    let h = side / n as f64;
    let grid = Grid::new([n, n], h, [-0.5 * side; 2]).unwrap();
    let mut s = FlowSettings::new(nu, 1.0, h);
    s.cfl = cfl;
    s.viscous_limit = cfl;
    s.kernel_width = kernel_width;
    s.dt_max = cfl * h;
    let eps = s.kernel_width * h;
    let mut sim = Simulation::new(grid, Boundaries::periodic(), s, vec![make()], true).unwrap();
    sim.set_free(0).unwrap();
    let shape = make();
    sim.set_velocity(|a, x| (1.0 - mu0(shape.distance(x, 0.0), eps)) * v0[a]);
    sim.project_velocity().unwrap();
    sim
}

fn total_momentum(sim: &Simulation<2>) -> [f64; 2] {
    let g = sim.grid();
    let (lo, hi) = g.interior();
    let mut p = [0.0; 2];
    g.for_range(lo, hi, |i, _| {
        for (pa, ua) in p.iter_mut().zip(sim.velocity()) {
            *pa += ua[i];
        }
    });
    p.map(|v| v * g.cell_volume())
}

#[test]
fn a_released_circle_shares_its_momentum_with_its_added_mass() {
    let radius = 0.25;
    let side = 2.0;
    // Projecting the field V₀χ in a periodic box leaves the body with ½(1 + φ) V₀: a sharp disk's own
    // field is uniform inside (V₀/2) and the box adds back the mean φV₀ (φ the solid fraction).
    let phi = std::f64::consts::PI * radius * radius / (side * side);
    let expected = 0.5 * (1.0 + phi);
    let mut errors = Vec::new();
    for n in [64, 128, 256] {
        let ball = Ball {
            centre: [0.0; 2],
            radius,
            motion: Translation::Fixed,
        };
        let mut sim = released(|| Box::new(ball), side, n, [1.0, 0.0], 0.4, 1e-3, 2.0);
        let p0 = total_momentum(&sim);
        for _ in 0..3 {
            sim.step().unwrap();
        }
        let p1 = total_momentum(&sim);
        assert!(
            (p1[0] - p0[0]).abs() < 1e-10 * p0[0] && p1[1].abs() < 1e-10 * p0[0],
            "momentum {p0:?} -> {p1:?}"
        );
        let u = sim.rigid_velocity(0).unwrap().linear[0];
        errors.push((n, (u / expected - 1.0).abs()));
    }
    for w in errors.windows(2) {
        let order = (w[0].1 / w[1].1).log2();
        assert!(
            order > 0.7,
            "released speed error {errors:?}: order {order:.2}"
        );
    }
    let finest = errors[errors.len() - 1].1;
    assert!(finest < 0.04, "released speed error {errors:?}");
}

#[test]
fn a_thin_free_ellipse_decays_smoothly_and_independently_of_the_time_step() {
    let history = |cfl: f64| -> Vec<(f64, f64)> {
        let ellipse = || -> Box<dyn Body<2>> {
            Box::new(Ellipse {
                a: 0.5,
                b: 0.05,
                centre: [0.0; 2],
            })
        };
        let mut sim = released(ellipse, 4.0, 256, [0.0, 1.0], cfl, 1e-2, 1.0);
        let mut out = Vec::new();
        while sim.time() < 0.5 {
            sim.step().unwrap();
            let r = sim.rigid_velocity(0).unwrap();
            assert!(
                r.angular[2].abs() * 0.5 < 1e-3 * r.linear[1].abs(),
                "a symmetric release must not spin: {r:?}"
            );
            out.push((sim.time(), r.linear[1]));
        }
        out
    };
    let coarse = history(0.4);
    let fine = history(0.2);
    // Potential flow broadside: added mass ρπa² against the body's ρπab, so the ellipse keeps
    // b/(a + b) = 1/11 of its speed (more blockage in the periodic box lowers it a little).
    let first = coarse[0].1;
    assert!(
        (0.08..0.095).contains(&first),
        "speed after release {first:.4}, potential flow 0.0909"
    );
    for w in coarse.windows(2).chain(fine.windows(2)) {
        assert!(
            w[1].1 <= w[0].1 + 1e-12 && w[1].1 > 0.0,
            "lateral speed must decay monotonically: {:?} -> {:?}",
            w[0],
            w[1]
        );
    }
    let at = |h: &[(f64, f64)], t: f64| -> f64 {
        let k = h.iter().position(|p| p.0 >= t).unwrap();
        let (a, b) = (h[k - 1], h[k]);
        a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
    };
    // The release is impulsive: the smeared no-slip layer forms over the first steps, so the
    // speeds differ by a fixed offset (≈ 1 % at a kernel half-width of one cell, proportional to
    // it); the decay that follows must not depend on the step.
    let rate = |h: &[(f64, f64)]| (at(h, 0.45) / at(h, 0.1)).ln();
    let (rc, rf) = (rate(&coarse), rate(&fine));
    assert!(
        (rc / rf - 1.0).abs() < 0.01,
        "decay ln U(0.45)/U(0.1): {rc:.5} (cfl 0.4) vs {rf:.5} (cfl 0.2)"
    );
    let (c, f) = (at(&coarse, 0.45), at(&fine, 0.45));
    assert!(
        (c / f - 1.0).abs() < 0.015,
        "U(0.45) = {c:.5} (cfl 0.4) vs {f:.5} (cfl 0.2)"
    );
}
