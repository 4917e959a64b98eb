//! Solver-level tests: exact properties (divergence, mass balance, determinism) and reduced
//! versions of the validation cases.

use flow::validation::{added_mass, cavity, dfg, taylor_green};
use flow::{Ball, Body, Boundaries, FlowSettings, Grid, Inflow, Side, Simulation, Translation};

fn channel_with_cylinder(m: usize) -> Simulation<2> {
    dfg::simulation(m, 1.5, 0.5).unwrap()
}

fn max_divergence<const D: usize>(sim: &Simulation<D>) -> f64 {
    let g = sim.grid();
    let u = sim.velocity();
    let (lo, hi) = g.interior();
    let mut m: f64 = 0.0;
    g.for_range(lo, hi, |i, _| {
        let div: f64 = (0..D).map(|d| u[d][i + g.stride[d]] - u[d][i]).sum::<f64>() / g.h;
        m = m.max(div.abs());
    });
    m
}

#[test]
fn projection_leaves_the_field_divergence_free_to_the_stated_tolerance() {
    let mut sim = channel_with_cylinder(1);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let s = sim.settings();
    let bound = s.pressure_tolerance * s.velocity_scale / sim.grid().h;
    let div = max_divergence(&sim);
    assert!(
        div <= bound * 1.0001,
        "max |div u| = {div:e} above {bound:e}"
    );
}

#[test]
fn outflow_balances_the_inflow_exactly() {
    let mut sim = channel_with_cylinder(1);
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let g = sim.grid();
    let u = &sim.velocity()[0];
    let (mut q_in, mut q_out) = (0.0, 0.0);
    for j in 0..g.n[1] {
        q_in += u[g.cell([0, j])];
        q_out += u[g.cell([g.n[0], j])];
    }
    assert!(
        (q_in - q_out).abs() < 1e-12 * q_in.abs(),
        "in {q_in} out {q_out}"
    );
}

#[test]
fn uniform_stream_in_an_empty_periodic_box_stays_uniform() {
    let g = Grid::new([16, 8, 8], 0.125, [0.0; 3]).unwrap();
    let mut sim = Simulation::new(
        g,
        Boundaries::periodic(),
        FlowSettings::new(1e-3, 1.0, 0.125),
        Vec::new(),
        false,
    )
    .unwrap();
    sim.set_velocity(|a, _| [0.7, -0.2, 0.1][a]);
    for _ in 0..10 {
        sim.step().unwrap();
    }
    for (a, ua) in sim.velocity().iter().enumerate() {
        let (lo, hi) = sim.grid().interior();
        sim.grid().for_range(lo, hi, |i, _| {
            assert!((ua[i] - [0.7, -0.2, 0.1][a]).abs() < 1e-12);
        });
    }
}

#[test]
fn one_and_two_threads_give_identical_fields() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = channel_with_cylinder(1);
            for _ in 0..20 {
                sim.step().unwrap();
            }
            (sim.velocity().clone(), sim.pressure().to_vec())
        })
    };
    let (u1, p1) = run(1);
    let (u2, p2) = run(2);
    assert_eq!(u1, u2);
    assert_eq!(p1, p2);
}

#[test]
fn a_body_outside_the_domain_is_rejected_naming_it() {
    let g = Grid::new([32, 16], 0.1, [0.0; 2]).unwrap();
    let bc = Boundaries {
        sides: [[Side::NoSlip; 2], [Side::NoSlip; 2]],
    };
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [3.1, 0.8],
        radius: 0.2,
        motion: Translation::Fixed,
    });
    let err = match Simulation::new(g, bc, FlowSettings::new(1e-3, 1.0, 0.1), vec![body], false) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("accepted a body crossing the wall"),
    };
    assert!(err.starts_with("bodies[0]"), "{err}");
}

#[test]
fn invalid_settings_name_their_field() {
    let g = Grid::new([8, 8], 0.1, [0.0; 2]).unwrap();
    let mut s = FlowSettings::new(-1.0, 1.0, 0.1);
    let err = Simulation::new(
        g.clone(),
        Boundaries::periodic(),
        s.clone(),
        Vec::new(),
        false,
    )
    .err()
    .map(|e| e.to_string())
    .unwrap_or_default();
    assert!(err.starts_with("fluid.viscosity"), "{err}");
    s.nu = 1e-3;
    s.cfl = 1.5;
    let err = Simulation::new(g, Boundaries::periodic(), s, Vec::new(), false)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.starts_with("numerics.cfl"), "{err}");
}

#[test]
fn a_one_sided_periodic_pair_is_rejected() {
    let g = Grid::new([8, 8], 0.1, [0.0; 2]).unwrap();
    let bc = Boundaries {
        sides: [
            [Side::Periodic, Side::Outflow],
            [
                Side::Inflow(Inflow::Uniform {
                    velocity: [1.0, 0.0],
                }),
                Side::NoSlip,
            ],
        ],
    };
    let err = Simulation::new(g, bc, FlowSettings::new(1e-3, 1.0, 0.1), Vec::new(), false)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.starts_with("boundaries.x"), "{err}");
}

#[test]
fn taylor_green_2d_converges_at_second_order() {
    let report = taylor_green::report_2d(64).unwrap();
    assert!(report.pass(), "{report:?}");
}

#[test]
fn taylor_green_3d_decays_at_the_stokes_rate() {
    let report = taylor_green::report_3d(32).unwrap();
    assert!(report.pass(), "{report:?}");
}

/// The smeared interface widens the circle by about a cell, so the force exceeds the potential-flow
/// added-mass force at first order in h: on refined levels around the circle the excess's decrements
/// halve per halving of the finest cells, the refined grid gives the uniform grid of its finest cells,
/// and at 128 cells per D the force is inside the 5 % band.
#[test]
fn accelerated_circle_feels_its_added_mass() {
    let ratio = |n| added_mass::refined_force_ratio(n, 0.1).unwrap().ratio;
    let [r32, r64] = [ratio(32), ratio(64)];
    let report = added_mass::report_refined(128).unwrap();
    let r128 = report.checks[0].value;
    let uniform = added_mass::force_ratio(32, 0.1).unwrap().ratio;
    println!("refined {r32:.4} {r64:.4} {r128:.4}, uniform at 32 per D {uniform:.4}");
    assert!(
        (r32 - uniform).abs() < 1e-3 * uniform,
        "{r32} against {uniform}"
    );
    assert!(r64 < r32 && r128 < r64, "{r32} {r64} {r128}");
    assert!(r64 - r128 < 0.6 * (r32 - r64), "{r32} {r64} {r128}");
    assert!(report.pass(), "{report:?}");
}

#[test]
fn cavity_profiles_approach_ghia_with_refinement() {
    let (u16, v16) = cavity::profile_errors(16, 10.0).unwrap();
    let (u32, v32) = cavity::profile_errors(32, 10.0).unwrap();
    assert!(u32 < u16 && v32 < v16, "16: {u16} {v16}; 32: {u32} {v32}");
    assert!(u32 < 0.05 && v32 < 0.05, "32: {u32} {v32}");
}

#[test]
fn cavity_extrema_converge_at_second_order_to_the_grid_converged_values() {
    let errors = |n| {
        let lines = cavity::Centrelines::solve(n, 20.0).unwrap();
        cavity::CONVERGED_EXTREMA
            .iter()
            .zip(lines.extrema())
            .map(|(&(_, reference), (_, value))| (value / reference - 1.0).abs())
            .collect::<Vec<f64>>()
    };
    let (e32, e64) = (errors(32), errors(64));
    for (coarse, fine) in e32.iter().zip(&e64) {
        assert!(coarse / fine > 3.0, "32: {e32:?}; 64: {e64:?}");
        assert!(*fine < 0.006, "64: {e64:?}");
    }
}

#[test]
fn an_outflow_without_inflow_is_rejected() {
    let g = Grid::new([8, 8], 0.1, [0.0; 2]).unwrap();
    let bc = Boundaries {
        sides: [[Side::NoSlip, Side::Outflow], [Side::Slip, Side::Slip]],
    };
    let err = Simulation::new(g, bc, FlowSettings::new(1e-3, 1.0, 0.1), Vec::new(), false)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(err.starts_with("boundaries.x_high"), "{err}");
}

#[test]
fn periodic_grids_that_coarsen_to_odd_sizes_project_correctly() {
    // 52 × 26 coarsens through 13 and 7 cells: a leftover single cell sits next to the periodic wrap.
    for n in [[52, 26], [26, 26], [13, 13]] {
        let h = 1.0 / n[1] as f64;
        let g = Grid::new(n, h, [0.0; 2]).unwrap();
        let s = FlowSettings::new(1e-3, 1.0, h);
        let mut sim = Simulation::new(g, Boundaries::periodic(), s, vec![], false).unwrap();
        sim.set_velocity(|a, x| {
            if a == 0 {
                (std::f64::consts::TAU * x[1]).sin() + 0.3 * (12.0 * x[0]).cos()
            } else {
                0.2 * (9.0 * x[1]).cos()
            }
        });
        for _ in 0..3 {
            let st = sim.step().unwrap_or_else(|e| panic!("{n:?}: {e}"));
            assert!(st.pressure.iter().all(|p| p.cycles < 20), "{n:?}: {st:?}");
        }
        let bound = sim.settings().pressure_tolerance * sim.settings().velocity_scale / h;
        let div = max_divergence(&sim);
        assert!(div <= bound * 1.0001, "{n:?}: max |div u| = {div:e}");
    }
}

#[test]
fn a_body_thinner_than_the_blend_limits_the_step_by_its_own_speed() {
    // A ball of a quarter cell's radius moving at speed 1 through still water: the blend covers
    // no face fully, so the fluid there moves more slowly than the ball, and only the ball's own
    // speed keeps it from crossing more than `cfl` cells a step.
    let n = 32;
    let h = 1.0 / n as f64;
    let grid = Grid::new([n, n], h, [-0.5; 2]).unwrap();
    let mut s = FlowSettings::new(1e-3, 1.0, h);
    s.cfl = 0.25;
    s.dt_max = 0.5 * h; // the first step's; the limits set the others
    let ball = Ball {
        centre: [0.01, 0.02],
        radius: 0.25 * h,
        motion: Translation::Uniform {
            velocity: [0.0, 1.0],
        },
    };
    let mut sim =
        Simulation::new(grid, Boundaries::periodic(), s, vec![Box::new(ball)], true).unwrap();
    sim.step().unwrap();
    for _ in 0..3 {
        sim.step().unwrap();
        let fluid = sim
            .velocity()
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(fluid < 0.9, "the fluid at {fluid} keeps up with the ball");
        let dt = sim.last_step().dt;
        assert!(
            dt <= 0.25 * h * (1.0 + 1e-12),
            "dt {dt} > cfl h / V {}",
            0.25 * h
        );
    }
}
