//! Flows on a composite grid of nested refined boxes: a uniform stream stays uniform, the field
//! leaves every step discretely divergence-free across the interfaces, and exact decaying
//! solutions (the 2D Taylor–Green vortex, the 3D Arnold–Beltrami–Childress flow, whose nonlinear
//! term is a gradient) converge at second order.

use flow::refine::Hierarchy;
use flow::{Boundaries, FlowSettings, Simulation};
use std::f64::consts::PI;

/// [`super::nested`] on `[0, 2π]^D`.
fn nested<const D: usize>(n: usize, levels: usize) -> Hierarchy<D> {
    super::nested(n, levels, 2.0 * PI)
}

pub(super) fn flow<const D: usize>(h: Hierarchy<D>, nu: f64) -> Simulation<D> {
    let finest = h.grid(h.levels() - 1).h;
    let mut settings = FlowSettings::new(nu, 1.0, finest);
    settings.pressure_tolerance = 1e-10;
    Simulation::refined(h, Boundaries::periodic(), settings, Vec::new(), false).unwrap()
}

fn run_to<const D: usize>(f: &mut Simulation<D>, t_end: f64) {
    while f.time() < t_end - 1e-12 {
        let left = t_end - f.time();
        if f.next_step() > left {
            f.set_next_step(left);
        }
        f.step().unwrap();
    }
}

/// Relative L2 error of every level's faces of its composite cells (low faces of the cells no
/// finer level covers) against `exact(component, position)`.
pub(super) fn composite_error<const D: usize>(
    f: &Simulation<D>,
    exact: impl Fn(usize, [f64; D]) -> f64,
) -> f64 {
    let h = f.hierarchy();
    let (mut e, mut m) = (0.0, 0.0);
    for l in 0..h.levels() {
        let g = h.grid(l);
        let v = g.cell_volume();
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, p| {
            if h.covered(l, p) {
                return;
            }
            for a in 0..D {
                let ex = exact(a, g.face(a, p));
                e += v * (f.level_velocity(l)[a][i] - ex).powi(2);
                m += v * ex * ex;
            }
        });
    }
    (e / m).sqrt()
}

#[test]
fn a_uniform_stream_through_refined_boxes_stays_uniform_to_round_off() {
    fn check<const D: usize>() {
        let stream = |a: usize| 1.0 / (a + 1) as f64;
        let mut f = flow(nested::<D>(16, 3), 0.05);
        f.set_velocity(|a, _| stream(a));
        for _ in 0..10 {
            f.step().unwrap();
        }
        let worst = (0..3)
            .map(|l| {
                (0..D)
                    .map(|a| {
                        f.level_velocity(l)[a]
                            .iter()
                            .map(|v| (v - stream(a)).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{D}D: {worst:e}");
    }
    check::<2>();
    check::<3>();
}

#[test]
fn a_uniform_stream_from_an_inflow_to_an_outflow_through_refined_boxes_stays_uniform() {
    use flow::{Inflow, Side};
    fn check<const D: usize>() {
        let mut velocity = [0.0; D];
        velocity[0] = 1.0;
        let mut bc = Boundaries::<D> {
            sides: [[Side::Slip; 2]; D],
        };
        bc.sides[0] = [Side::Inflow(Inflow::Uniform { velocity }), Side::Outflow];
        let h = nested::<D>(16, 3);
        let finest = h.grid(2).h;
        let settings = FlowSettings::new(0.05, 1.0, finest);
        let mut f = Simulation::refined(h, bc, settings, Vec::new(), false).unwrap();
        f.set_velocity(|a, _| velocity[a]);
        for _ in 0..10 {
            f.step().unwrap();
        }
        let worst = (0..3)
            .flat_map(|l| {
                let g = f.hierarchy().grid(l).clone();
                let (lo, hi) = g.interior();
                let mut w: f64 = 0.0;
                for (ua, va) in f.level_velocity(l).iter().zip(velocity) {
                    g.for_range(lo, hi, |i, _| w = w.max((ua[i] - va).abs()));
                }
                [w]
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "{D}D: {worst:e}");
    }
    check::<2>();
    check::<3>();
}

#[test]
fn a_composite_pressure_solve_that_misses_its_tolerance_stops_the_step_unless_allowed() {
    use flow::{FlowError, Unconverged};
    let run = |warn: bool| {
        let h = nested::<2>(16, 3);
        let finest = h.grid(2).h;
        let mut settings = FlowSettings::new(0.05, 1.0, finest);
        // A tolerance below round-off can never be met within the cycle cap.
        settings.pressure_tolerance = 1e-17;
        if warn {
            settings.on_unconverged = Unconverged::Warn;
        }
        let mut f =
            Simulation::refined(h, Boundaries::periodic(), settings, Vec::new(), false).unwrap();
        f.set_velocity(taylor_green(0.05, 0.0));
        f.step()
    };
    let e = run(false).unwrap_err();
    assert!(matches!(e, FlowError::Unconverged { stage: 1, .. }), "{e}");
    assert!(
        e.to_string().starts_with("numerics.pressure_tolerance:"),
        "{e}"
    );
    assert_eq!(run(true).unwrap().unconverged(), 2);
}

pub(super) fn taylor_green(nu: f64, t: f64) -> impl Fn(usize, [f64; 2]) -> f64 {
    move |a, x| {
        let decay = (-2.0 * nu * t).exp();
        if a == 0 {
            x[0].cos() * x[1].sin() * decay
        } else {
            -x[0].sin() * x[1].cos() * decay
        }
    }
}

/// The relative L2 error at t = 0.25 of the Taylor–Green vortex at ν = 0.1 on `n` base cells with
/// `levels` levels, and the largest divergence left.
fn taylor_green_error(n: usize, levels: usize) -> (f64, f64) {
    let (nu, t) = (0.1, 0.25);
    let mut f = flow(nested::<2>(n, levels), nu);
    f.set_velocity(taylor_green(nu, 0.0));
    run_to(&mut f, t);
    (composite_error(&f, taylor_green(nu, t)), f.max_divergence())
}

/// Observed orders of successive errors.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| f64::log2(w[0] / w[1])).collect()
}

#[test]
fn the_taylor_green_vortex_on_a_refined_box_converges_at_second_order() {
    let mut errors = Vec::new();
    for n in [32, 64, 128] {
        let (refined, div) = taylor_green_error(n, 2);
        let (base, _) = taylor_green_error(n, 1);
        println!(
            "n {n}: refined {refined:.3e} (divergence {div:.1e} per unit time), base only {base:.3e}"
        );
        // The projection's tolerance, 1e-10 on max|∇·u| h_f / U.
        assert!(div * PI / n as f64 <= 1.1e-10, "n {n}: divergence {div:e}");
        errors.push(refined);
    }
    let orders = orders(&errors);
    println!("orders {orders:.3?}");
    assert!(orders.iter().all(|&o| o >= 1.9), "{orders:?}");
}

fn abc(nu: f64, t: f64) -> impl Fn(usize, [f64; 3]) -> f64 {
    move |a, x| {
        let decay = (-nu * t).exp();
        decay
            * match a {
                0 => x[2].sin() + x[1].cos(),
                1 => x[0].sin() + x[2].cos(),
                _ => x[1].sin() + x[0].cos(),
            }
    }
}

#[test]
fn the_arnold_beltrami_childress_flow_on_a_refined_box_converges_at_second_order() {
    let (nu, t) = (0.1, 0.25);
    let mut errors = Vec::new();
    for n in [16, 32] {
        let mut f = flow(nested::<3>(n, 2), nu);
        f.set_velocity(abc(nu, 0.0));
        run_to(&mut f, t);
        let refined = composite_error(&f, abc(nu, t));
        let div = f.max_divergence();
        println!("n {n}: refined {refined:.3e} (divergence {div:.1e} per unit time)");
        assert!(div * PI / n as f64 <= 1.1e-10, "n {n}: divergence {div:e}");
        errors.push(refined);
    }
    let orders = orders(&errors);
    println!("order {orders:.3?}");
    assert!(orders[0] >= 1.9, "{orders:?}");
}
