//! The pressure solver against manufactured solutions: `∇·(μ∇p) = f` on the unit box with
//! homogeneous Neumann sides, for `p = Π cos(π x_d)`, with a constant coefficient and with a
//! BDIM-like one that falls smoothly to almost zero inside a disc or ball (the fluid fraction μ₀ of a
//! body, here on a width independent of h). The discrete solution must converge at second order, and
//! each V-cycle must cut the residual by a factor that does not grow as the grid is refined.

use flow::Grid;
use flow::grid::GHOST;
use flow::multigrid::Poisson;
use std::f64::consts::PI;

/// The coefficient: 1, or `μ_min + (1 − μ_min) ½ (1 + tanh((r − R)/δ))` about the box centre.
#[derive(Clone, Copy)]
enum Coefficient {
    Constant,
    Body,
}

const MU_MIN: f64 = 1e-3;
const RADIUS: f64 = 0.2;
const WIDTH: f64 = 0.04;

impl Coefficient {
    /// μ and its gradient at `x`.
    fn at<const D: usize>(self, x: [f64; D]) -> (f64, [f64; D]) {
        match self {
            Self::Constant => (1.0, [0.0; D]),
            Self::Body => {
                let d: [f64; D] = x.map(|v| v - 0.5);
                let r = d.iter().map(|v| v * v).sum::<f64>().sqrt();
                let s = ((r - RADIUS) / WIDTH).tanh();
                let mu = MU_MIN + (1.0 - MU_MIN) * 0.5 * (1.0 + s);
                let dmu = (1.0 - MU_MIN) * 0.5 * (1.0 - s * s) / WIDTH;
                (mu, d.map(|v| if r > 0.0 { dmu * v / r } else { 0.0 }))
            }
        }
    }
}

/// `p = Π cos(π x_d)` (zero normal derivative on every side) and its gradient.
fn exact<const D: usize>(x: [f64; D]) -> (f64, [f64; D]) {
    let c = x.map(|v| (PI * v).cos());
    let p: f64 = c.iter().product();
    let g = std::array::from_fn(|d| {
        -PI * (PI * x[d]).sin() * (0..D).filter(|&e| e != d).map(|e| c[e]).product::<f64>()
    });
    (p, g)
}

/// `f = ∇·(μ∇p) = μ ∇²p + ∇μ·∇p` for the manufactured `p`.
fn source<const D: usize>(mu: Coefficient, x: [f64; D]) -> f64 {
    let (p, g) = exact(x);
    let (m, dm) = mu.at(x);
    m * (-(D as f64) * PI * PI * p) + (0..D).map(|d| dm[d] * g[d]).sum::<f64>()
}

/// The unit box with `n` cells a side, its solver with `mu` sampled on every interior face, and the
/// integrated right-hand side `h² f` at the cell centres.
fn problem<const D: usize>(n: usize, mu: Coefficient) -> (Grid<D>, Poisson<D>, Vec<f64>) {
    let h = 1.0 / n as f64;
    let g = Grid::new([n; D], h, [0.0; D]).unwrap();
    let mut poisson = Poisson::new(&g, [false; D]);
    poisson.set_coefficients(|d| {
        let (mut lo, hi) = g.interior();
        lo[d] = GHOST + 1;
        let mut faces = Vec::new();
        g.for_range(lo, hi, |i, q| faces.push((i, mu.at(g.face(d, q)).0)));
        faces
    });
    let mut b = g.zeros();
    let (lo, hi) = g.interior();
    g.for_range(lo, hi, |i, q| b[i] = h * h * source(mu, g.centre(q)));
    (g, poisson, b)
}

/// Largest deviation from the exact solution over the cells, both with their means removed.
fn max_error<const D: usize>(g: &Grid<D>, x: &[f64]) -> f64 {
    let (lo, hi) = g.interior();
    let (mut sx, mut sp) = (0.0, 0.0);
    g.for_range(lo, hi, |i, q| {
        sx += x[i];
        sp += exact(g.centre(q)).0;
    });
    let (mx, mp) = (sx / g.cells() as f64, sp / g.cells() as f64);
    let mut e: f64 = 0.0;
    g.for_range(lo, hi, |i, q| {
        e = e.max(((x[i] - mx) - (exact(g.centre(q)).0 - mp)).abs());
    });
    e
}

/// Discretisation error of the converged solve, and the mean residual reduction per V-cycle over
/// cycles 2–6 from a zero guess.
fn measure<const D: usize>(n: usize, mu: Coefficient) -> (f64, f64) {
    let (g, mut poisson, b) = problem::<D>(n, mu);
    let mut x = g.zeros();
    poisson.max_cycles = 2;
    let r2 = poisson.solve(&mut x, &mut b.clone(), 0.0).residual;
    poisson.max_cycles = 4;
    let r6 = poisson.solve(&mut x, &mut b.clone(), 0.0).residual;
    poisson.max_cycles = 100;
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let done = poisson.solve(&mut x, &mut b.clone(), 1e-10 * scale);
    assert!(
        done.converged,
        "the solve must reach its tolerance: {done:?}"
    );
    (max_error(&g, &x), (r6 / r2).powf(0.25))
}

fn check<const D: usize>(sizes: &[usize], mu: Coefficient, largest_factor: f64) {
    let results: Vec<(f64, f64)> = sizes.iter().map(|&n| measure::<D>(n, mu)).collect();
    for pair in results.windows(2) {
        let order = (pair[0].0 / pair[1].0).log2();
        assert!(order > 1.8, "second order expected: {results:?}");
    }
    for &(_, factor) in &results {
        assert!(
            factor < largest_factor,
            "each V-cycle must cut the residual by at least {largest_factor}: {results:?}"
        );
    }
    let (first, last) = (results[0].1, results[results.len() - 1].1);
    assert!(
        last < first.max(0.05) * 1.5,
        "the cycle's factor must not grow with refinement: {results:?}"
    );
}

#[test]
fn constant_coefficient_2d_converges_at_second_order_with_a_fixed_cycle_factor() {
    check::<2>(&[32, 64, 128], Coefficient::Constant, 0.2);
}

#[test]
fn body_like_coefficient_2d_converges_at_second_order_with_a_fixed_cycle_factor() {
    check::<2>(&[32, 64, 128], Coefficient::Body, 0.2);
}

#[test]
fn constant_coefficient_3d_converges_at_second_order_with_a_fixed_cycle_factor() {
    check::<3>(&[16, 32, 64], Coefficient::Constant, 0.2);
}

#[test]
fn body_like_coefficient_3d_converges_at_second_order_with_a_fixed_cycle_factor() {
    check::<3>(&[16, 32, 64], Coefficient::Body, 0.2);
}
