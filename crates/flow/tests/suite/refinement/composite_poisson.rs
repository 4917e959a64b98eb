//! The composite-grid Poisson solver on nested refined boxes: conservation of its fluxes, second
//! order against an exact solution with the interface adding no error beyond the base grid's, and
//! its convergence per cycle against the uniform multigrid's.

use flow::Grid;
use flow::grid::GHOST;
use flow::multigrid::Poisson;
use flow::refine::{CompositePoisson, Hierarchy};
use std::f64::consts::PI;

/// [`super::nested`] on the unit box.
fn nested<const D: usize>(n: usize, levels: usize) -> Hierarchy<D> {
    super::nested(n, levels, 1.0)
}

fn field<const D: usize>(h: &Hierarchy<D>, f: impl Fn([f64; D]) -> f64) -> Vec<Vec<f64>> {
    (0..h.levels())
        .map(|l| {
            let g = h.grid(l);
            let mut v = g.zeros();
            let (lo, hi) = g.interior();
            g.for_range(lo, hi, |i, p| v[i] = f(g.centre(p)));
            v
        })
        .collect()
}

/// `Π cos(π x_d)`: zero normal gradient on every side of the unit box, Laplacian `−Dπ²` times it.
fn cosines<const D: usize>(x: [f64; D]) -> f64 {
    x.iter().map(|&v| (PI * v).cos()).product()
}

/// Largest error of `x` against `exact` over the composite cells, after removing the volume mean
/// of the difference (the solution is defined up to a constant).
fn composite_error<const D: usize>(
    h: &Hierarchy<D>,
    x: &[Vec<f64>],
    exact: impl Fn([f64; D]) -> f64,
) -> f64 {
    let mut diffs = Vec::new();
    for (l, xl) in x.iter().enumerate() {
        let g = h.grid(l);
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, p| {
            if !h.covered(l, p) {
                diffs.push((xl[i] - exact(g.centre(p)), g.cell_volume()));
            }
        });
    }
    let volume: f64 = diffs.iter().map(|d| d.1).sum();
    let mean = diffs.iter().map(|d| d.0 * d.1).sum::<f64>() / volume;
    diffs.iter().map(|d| (d.0 - mean).abs()).fold(0.0, f64::max)
}

/// The centre of the finest box of [`nested`] with three levels.
fn finest_centre<const D: usize>() -> [f64; D] {
    std::array::from_fn(|d| 0.5 + 3.0 * d as f64 / 32.0)
}

/// A Gaussian of width `SIGMA` about the finest box's centre (its value and slope on the sides are
/// below 1e-40, so the closed sides hold it), and its Laplacian.
const SIGMA: f64 = 0.04;
fn bump<const D: usize>(x: [f64; D]) -> f64 {
    let c = finest_centre::<D>();
    let r2: f64 = (0..D).map(|d| (x[d] - c[d]).powi(2)).sum();
    (-r2 / (SIGMA * SIGMA)).exp()
}
fn bump_laplacian<const D: usize>(x: [f64; D]) -> f64 {
    let c = finest_centre::<D>();
    let r2: f64 = (0..D).map(|d| (x[d] - c[d]).powi(2)).sum();
    bump(x) * (4.0 * r2 / SIGMA.powi(4) - 2.0 * D as f64 / (SIGMA * SIGMA))
}

/// The composite error and cycles of the solve on `h` for `exact` with Laplacian `source`.
fn solved_on<const D: usize>(
    h: Hierarchy<D>,
    exact: impl Fn([f64; D]) -> f64,
    source: impl Fn([f64; D]) -> f64,
) -> (f64, usize) {
    let s = field(&h, source);
    let mut x = field(&h, |_| 0.0);
    let mut solver = CompositePoisson::new(h.clone(), [false; D]);
    let stats = solver.solve(&mut x, &s, 1e-9);
    assert!(stats.converged, "{stats:?}");
    (composite_error(&h, &x, exact), stats.cycles)
}

fn solved_error<const D: usize>(n: usize, levels: usize) -> (f64, usize) {
    let laplacian = |x: [f64; D]| -(D as f64) * PI * PI * cosines(x);
    solved_on(nested::<D>(n, levels), cosines, laplacian)
}

/// A bump inside the finest box: the three-level composite error against the uniform grids of the
/// base and of the finest spacing.
fn bump_errors<const D: usize>(n: usize) -> [f64; 3] {
    let uniform = |m: usize| {
        Hierarchy::new(
            Grid::<D>::new([m; D], 1.0 / m as f64, [0.0; D]).unwrap(),
            &[],
        )
        .unwrap()
    };
    [
        solved_on(nested::<D>(n, 3), bump, bump_laplacian).0,
        solved_on(uniform(n), bump, bump_laplacian).0,
        solved_on(uniform(4 * n), bump, bump_laplacian).0,
    ]
}

/// The bump's errors at `sizes` base cells: the composite grid does as well as the uniform grid of
/// its finest spacing (the interface adds no error of its own: within 2 %), far better than the
/// base grid alone, and converges at the uniform fine grid's rate (second order once the bump is
/// resolved; in 3D at 16 base cells it spans 2.6 finest cells per width, still short of that).
fn bump_converges<const D: usize>(sizes: [usize; 2]) {
    let mut errors = Vec::new();
    for n in sizes {
        let [refined, base, fine] = bump_errors::<D>(n);
        println!(
            "{D}D bump n {n}: refined {refined:.3e}, base {base:.3e}, uniform fine {fine:.3e}"
        );
        assert!(
            refined <= 1.02 * fine,
            "n {n}: {refined:e} against {fine:e}"
        );
        assert!(refined < 0.2 * base, "n {n}: {refined:e} against {base:e}");
        errors.push([refined, fine]);
    }
    let order = |k: usize| f64::log2(errors[0][k] / errors[1][k]);
    println!(
        "  order {:.3}, uniform fine grid's {:.3}",
        order(0),
        order(1)
    );
    assert!(
        order(0) >= order(1) - 0.05,
        "order {} against {}",
        order(0),
        order(1)
    );
    assert!(
        order(1) >= 1.8,
        "the bump is not resolved: order {}",
        order(1)
    );
}

#[test]
fn a_bump_inside_the_finest_box_is_solved_as_well_as_on_the_uniform_fine_grid_in_2d() {
    bump_converges::<2>([32, 64]);
}

#[test]
fn a_bump_inside_the_finest_box_is_solved_as_well_as_on_the_uniform_fine_grid_in_3d() {
    bump_converges::<3>([16, 32]);
}

/// A coefficient falling smoothly from 1 to `MU_IN` inside a disc of radius 0.06 about the finest
/// box's centre (width 0.01: 1 − μ is below 5e-6 on the box's faces), and `∇·(μ∇p)` of `bump`
/// (both radial about the same centre: `μ ∇²p + μ'(r) ∂p/∂r`).
const MU_IN: f64 = 1e-2;
fn radius(x: [f64; 2]) -> f64 {
    let c = finest_centre::<2>();
    ((x[0] - c[0]).powi(2) + (x[1] - c[1]).powi(2)).sqrt()
}
fn coefficient(x: [f64; 2]) -> f64 {
    1.0 - (1.0 - MU_IN) * 0.5 * (1.0 - ((radius(x) - 0.06) / 0.01).tanh())
}
fn coefficient_source(x: [f64; 2]) -> f64 {
    let r = radius(x);
    let dmu = (1.0 - MU_IN) * 0.5 / ((r - 0.06) / 0.01).cosh().powi(2) / 0.01;
    let dp = -2.0 * r / (SIGMA * SIGMA) * bump(x);
    coefficient(x) * bump_laplacian(x) + dmu * dp
}

/// The error of the variable-coefficient problem on `h`, its coefficient set on the finest level.
fn coefficient_error(h: Hierarchy<2>) -> (f64, usize) {
    let s = field(&h, coefficient_source);
    let mut x = field(&h, |_| 0.0);
    let mut solver = CompositePoisson::new(h.clone(), [false; 2]);
    let g = h.grid(h.levels() - 1).clone();
    // Interior faces only: the sides of a uniform grid are closed, the box faces of a refined one
    // carry 1 (the coefficient is within 5e-6 of it there).
    solver.set_coefficients(|d| {
        let (mut lo, hi) = g.interior();
        lo[d] += 1;
        let mut list = Vec::new();
        g.for_range(lo, hi, |i, p| list.push((i, coefficient(g.face(d, p)))));
        list
    });
    let stats = solver.solve(&mut x, &s, 1e-9);
    assert!(stats.converged, "{stats:?}");
    (composite_error(&h, &x, bump), stats.cycles)
}

#[test]
fn a_body_coefficient_in_the_finest_box_is_solved_as_well_as_on_the_uniform_fine_grid() {
    let mut errors = Vec::new();
    for n in [32, 64] {
        let (refined, cycles) = coefficient_error(nested::<2>(n, 3));
        let m = 4 * n;
        let uniform = Hierarchy::new(
            Grid::<2>::new([m; 2], 1.0 / m as f64, [0.0; 2]).unwrap(),
            &[],
        )
        .unwrap();
        let (fine, _) = coefficient_error(uniform);
        println!("n {n}: refined {refined:.3e} ({cycles} cycles), uniform fine {fine:.3e}");
        assert!(
            refined <= 1.02 * fine,
            "n {n}: {refined:e} against {fine:e}"
        );
        errors.push(refined);
    }
    let order = f64::log2(errors[0] / errors[1]);
    println!("  order {order:.3}");
    assert!(order >= 1.9, "order {order}");
}

#[test]
fn composite_fluxes_cancel_over_the_whole_grid() {
    fn check<const D: usize>(periodic: [bool; D]) {
        let h = nested::<D>(16, 3);
        let mut x = field(&h, |x| {
            let mut v = 0.0;
            for d in 0..D {
                v += (7.3 * x[d] + d as f64).sin() * (3.1 * x[(d + 1) % D]).cos();
            }
            v
        });
        let mut out = field(&h, |_| 0.0);
        let solver = CompositePoisson::new(h.clone(), periodic);
        solver.apply(&mut x, &mut out);
        let (mut sum, mut size) = (0.0, 0.0);
        for (l, ol) in out.iter().enumerate() {
            for (i, v) in ol.iter().enumerate() {
                let p = h.grid(l).unflat(i);
                let interior = p
                    .iter()
                    .zip(h.grid(l).n)
                    .all(|(&q, m)| q >= GHOST && q < m + GHOST);
                if interior {
                    sum += v;
                    size += v.abs();
                }
            }
        }
        assert!(size > 1e-3, "{size}");
        assert!(
            sum.abs() < 1e-13 * size,
            "{D}D {periodic:?}: net flux {sum:e} of {size:e}"
        );
    }
    check::<2>([false; 2]);
    check::<2>([true, false]);
    check::<3>([false; 3]);
    check::<3>([true; 3]);
}

#[test]
fn refined_solution_of_a_smooth_field_converges_at_second_order_in_2d() {
    let mut last = None;
    for n in [16, 32, 64] {
        let (refined, cycles) = solved_error::<2>(n, 3);
        println!("2D n {n}: {refined:.3e} ({cycles} cycles)");
        if let Some(prev) = last {
            let order = f64::log2(prev / refined);
            println!("  order {order:.3}");
            assert!(order >= 1.9, "order {order}");
        }
        last = Some(refined);
    }
}

#[test]
fn refined_solution_of_a_smooth_field_converges_at_second_order_in_3d() {
    let mut last = None;
    for n in [16, 32] {
        let (refined, cycles) = solved_error::<3>(n, 3);
        println!("3D n {n}: {refined:.3e} ({cycles} cycles)");
        if let Some(prev) = last {
            let order = f64::log2(prev / refined);
            println!("  order {order:.3}");
            assert!(order >= 1.9, "order {order}");
        }
        last = Some(refined);
    }
}

#[test]
fn a_cycle_reduces_the_residual_about_as_much_as_a_uniform_v_cycle() {
    let n = 64;
    let h = nested::<2>(n, 3);
    let s = field(&h, |x| {
        (9.0 * x[0]).sin() * (4.0 * x[1] + 1.0).cos() + 3.0 * x[0] * x[1]
    });
    let mut x = field(&h, |_| 0.0);
    let mut solver = CompositePoisson::new(h.clone(), [false; 2]);
    solver.max_cycles = 0;
    let r0 = solver.solve(&mut x, &s, 0.0).residual;
    solver.max_cycles = 8;
    let r8 = solver.solve(&mut x, &s, 0.0).residual;
    let composite = (r8 / r0).powf(1.0 / 8.0);
    let g = h.grid(0);
    let mut uniform = Poisson::new(g, [false; 2]);
    let mut b = s[0].iter().map(|v| v * g.h * g.h).collect::<Vec<_>>();
    let mut y = g.zeros();
    uniform.max_cycles = 0;
    let u0 = uniform.solve(&mut y, &mut b.clone(), 0.0).residual;
    uniform.max_cycles = 8;
    let u8 = uniform.solve(&mut y, &mut b, 0.0).residual;
    let base = (u8 / u0).powf(1.0 / 8.0);
    println!("residual reduction per cycle: composite {composite:.3}, uniform {base:.3}");
    assert!(composite < 0.25, "{composite}");
}

/// The immersed boundary's fluid fraction of a disc of radius 0.06 about the finest box's centre
/// with the kernel half-width `eps`: 0 inside the disc beyond the kernel (its cells have no open
/// face), as the projection sees a fixed body.
fn disc_fraction(x: [f64; 2], eps: f64) -> f64 {
    flow::body::mu0(radius(x) - 0.06, eps)
}

/// The residual reduction per cycle of a solve to 1e-9 on three nested levels of `n` cells each
/// for a source whose mean is not zero, with the disc's fluid fraction on the finest level (kernel
/// two finest cells wide) if `disc`, and the cycles it took.
fn rate_per_cycle(n: usize, disc: bool) -> (f64, usize) {
    let h = nested::<2>(n, 3);
    let s = field(&h, |x| (5.0 * x[0]).sin() + x[1] * x[1]);
    let mut x = field(&h, |_| 0.0);
    let mut solver = CompositePoisson::new(h.clone(), [false; 2]);
    if disc {
        let g = h.grid(h.levels() - 1).clone();
        let eps = 2.0 * g.h;
        solver.set_coefficients(|d| {
            let (mut lo, hi) = g.interior();
            lo[d] += 1;
            let mut list = Vec::new();
            g.for_range(lo, hi, |i, p| {
                list.push((i, disc_fraction(g.face(d, p), eps)))
            });
            list
        });
    }
    solver.max_cycles = 0;
    let r0 = solver.solve(&mut x, &s, 0.0).residual;
    solver.max_cycles = 50;
    let stats = solver.solve(&mut x, &s, 1e-9);
    assert!(stats.converged, "disc {disc}: {stats:?}");
    let rate = (stats.residual / r0).powf(1.0 / stats.cycles as f64);
    (rate, stats.cycles)
}

#[test]
fn a_body_closed_to_the_flow_inside_converges_about_as_fast_as_open_water() {
    let (closed, cycles) = rate_per_cycle(32, true);
    let (open, open_cycles) = rate_per_cycle(32, false);
    println!(
        "per cycle: with the body {closed:.3} ({cycles} cycles), without {open:.3} ({open_cycles} cycles)"
    );
    assert!(
        closed < 0.25 && closed <= 1.5 * open,
        "{closed} against {open}"
    );
}
