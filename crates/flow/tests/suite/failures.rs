//! What must fail loudly rather than go on with a wrong answer: a pressure solve that misses its
//! tolerance, a body across a periodic side or outside the box (at set-up and as it moves), a body
//! whose bounds are not finite, and a grid too large for the machine's memory.

use flow::{
    Ball, Body, Boundaries, FlowError, FlowSettings, Grid, Simulation, Translation, Unconverged,
};

/// A periodic 2D box of side 1 with `n` cells a side holding `bodies`, in a uniform stream.
fn periodic_box(
    n: usize,
    bodies: Vec<Box<dyn Body<2>>>,
    tweak: impl FnOnce(&mut FlowSettings),
) -> Result<Simulation<2>, FlowError> {
    let h = 1.0 / n as f64;
    let grid = Grid::new([n, n], h, [0.0; 2])?;
    let mut s = FlowSettings::new(1e-2, 1.0, h);
    tweak(&mut s);
    let moving = !bodies.is_empty();
    Simulation::new(grid, Boundaries::periodic(), s, bodies, moving)
}

fn ball(centre: [f64; 2], motion: Translation<2>) -> Box<dyn Body<2>> {
    Box::new(Ball {
        centre,
        radius: 0.1,
        motion,
    })
}

#[test]
fn a_pressure_solve_that_misses_its_tolerance_stops_the_step() {
    // A tolerance below round-off can never be met within the V-cycle cap.
    let bodies = vec![ball([0.5, 0.5], Translation::Fixed)];
    let mut sim = periodic_box(32, bodies, |s| s.pressure_tolerance = 1e-17).unwrap();
    sim.set_velocity(|a, x| if a == 0 { 1.0 + 0.1 * x[1] } else { 0.0 });
    let e = sim.step().unwrap_err();
    assert!(matches!(e, FlowError::Unconverged { stage: 1, .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.starts_with("numerics.pressure_tolerance:") && !text.contains('\n'),
        "{text}"
    );
}

#[test]
fn when_allowed_an_unconverged_solve_is_counted_and_the_step_goes_on() {
    let bodies = vec![ball([0.5, 0.5], Translation::Fixed)];
    let mut sim = periodic_box(32, bodies, |s| {
        s.pressure_tolerance = 1e-17;
        s.on_unconverged = Unconverged::Warn;
    })
    .unwrap();
    sim.set_velocity(|a, x| if a == 0 { 1.0 + 0.1 * x[1] } else { 0.0 });
    let stats = sim.step().unwrap();
    assert_eq!(stats.unconverged(), 2);
    assert!(stats.pressure.iter().all(|p| !p.converged));
    // The default tolerance is met, and counted as such.
    let mut fine = periodic_box(32, vec![ball([0.5, 0.5], Translation::Fixed)], |_| {}).unwrap();
    fine.set_velocity(|a, x| if a == 0 { 1.0 + 0.1 * x[1] } else { 0.0 });
    assert_eq!(fine.step().unwrap().unconverged(), 0);
}

#[test]
fn a_body_across_a_periodic_side_is_refused() {
    let e = periodic_box(32, vec![ball([0.05, 0.5], Translation::Fixed)], |_| {}).err();
    let e = e.expect("a circle across x = 0 must be refused");
    assert!(matches!(e, FlowError::BodyOutside { body: 0, .. }), "{e}");
    assert!(e.to_string().starts_with("bodies[0]:"), "{e}");
}

#[test]
fn a_body_moving_across_a_periodic_side_stops_the_run() {
    let motion = Translation::Uniform {
        velocity: [2.0, 0.0],
    };
    let mut sim = periodic_box(32, vec![ball([0.7, 0.5], motion)], |s| s.dt_max = 0.01).unwrap();
    let mut failure = None;
    for _ in 0..40 {
        if let Err(e) = sim.step() {
            failure = Some(e);
            break;
        }
    }
    let e = failure.expect("the circle reaches x = 1 within 0.2 s");
    match e {
        FlowError::BodyOutside { body, time, .. } => {
            assert_eq!(body, 0);
            // Its right edge 0.8 + 2t comes within the kernel width (2 cells) of x = 1 after
            // t = 0.06875 s; the first step to end later is refused.
            let first = (1.0 - 2.0 / 32.0 - 0.8) / 2.0;
            assert!(time > first && time <= first + 0.01, "found at t = {time}");
        }
        other => panic!("{other}"),
    }
}

/// A body whose bounds are not finite.
struct Lost;

impl Body<2> for Lost {
    fn distance(&self, _x: [f64; 2], _t: f64) -> f64 {
        1.0
    }
    fn velocity(&self, _x: [f64; 2], _t: f64) -> [f64; 2] {
        [0.0; 2]
    }
    fn bounds(&self, _t: f64) -> ([f64; 2], [f64; 2]) {
        ([f64::NAN, 0.4], [0.6, 0.6])
    }
}

#[test]
fn a_body_with_bounds_that_are_not_finite_is_refused() {
    let e = periodic_box(32, vec![Box::new(Lost)], |_| {}).err();
    let e = e.expect("NaN bounds must be refused");
    assert!(matches!(e, FlowError::BodyOutside { .. }), "{e}");
    assert!(e.to_string().contains("NaN"), "{e}");
}

#[test]
fn a_grid_larger_than_the_memory_is_refused_before_allocating() {
    if flow::memory::available_bytes().is_none() {
        return;
    }
    // 6400 × 3200 × 3200 cells: 65 G cells, several TB.
    let grid = Grid::new([6400, 3200, 3200], 1e-3, [0.0; 3]).unwrap();
    let s = FlowSettings::new(1e-6, 1.0, 1e-3);
    let e = Simulation::new(grid, Boundaries::periodic(), s, Vec::new(), false)
        .err()
        .expect("the grid cannot fit");
    assert!(matches!(e, FlowError::OutOfMemory { .. }), "{e}");
    let text = e.to_string();
    assert!(
        text.starts_with("grid.cells: [6400, 3200, 3200] needs about"),
        "{text}"
    );
}
