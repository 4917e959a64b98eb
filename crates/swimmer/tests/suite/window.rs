//! Where the fish starts in its window: the straight body's snout at x = 0, so the window's
//! `ahead` body lengths of water lie upstream of it and `behind` downstream of its tail, in 2D and
//! 3D.

use flow::Body;
use swimmer::{Fish, Fluid, Motion, Numerics, SwimSetup, Swimmer, Window};

const LENGTH: f64 = 0.02;

fn swimmer<const D: usize>() -> Swimmer<D>
where
    Fish: Body<D>,
{
    let shape = super::bout_fish::<D>(128);
    Swimmer::<D>::new(SwimSetup {
        shape,
        fluid: Fluid::water(),
        window: Window {
            cells_per_length: 50,
            ahead: 0.5,
            behind: 1.0,
            half_height: 0.5,
            half_depth: 0.3,
            refinement: None,
        },
        numerics: Numerics::default(),
        motion: Motion::Free,
    })
    .unwrap()
}

fn check<const D: usize>()
where
    Fish: Body<D>,
{
    let s = swimmer::<D>();
    let body = &s.simulation().bodies()[0];
    let grid = s.simulation().grid();
    let on_axis = |x: f64| -> [f64; D] { std::array::from_fn(|d| if d == 0 { x } else { 0.0 }) };
    let distance = |x: f64| body.distance(on_axis(x), 0.0);
    // The snout on the axis at x = 0, to the outline's resolution; body at mid-length, water past
    // the tail (whose tip is off the axis: the start is not straight).
    let delta = 0.05 * LENGTH;
    let tol = 2e-3 * LENGTH;
    assert!(
        (distance(-delta) - delta).abs() < tol,
        "{}",
        distance(-delta)
    );
    assert!(distance(0.5 * delta) < 0.0, "{}", distance(0.5 * delta));
    assert!(distance(0.5 * LENGTH) < 0.0);
    assert!(distance(LENGTH + delta) > 0.0);
    // The window's upstream and downstream sides `ahead` and `behind` body lengths away.
    let upstream = grid.origin[0];
    let downstream = upstream + grid.n[0] as f64 * grid.h;
    assert!((upstream + 0.5 * LENGTH).abs() < 1e-12, "{upstream}");
    assert!((downstream - 2.0 * LENGTH).abs() < 1e-12, "{downstream}");
}

/// A towed body's first step obeys the case's CFL limit on the finest cells (it had taken the
/// solver's default first step, CFL 0.5 at the velocity scale, and diverged on two refined levels).
#[test]
fn a_tow_starts_with_a_step_inside_its_cfl_limit() {
    let mut setup = swimmer::<2>().setup().clone();
    let speed = 0.08;
    setup.motion = Motion::Tow { speed };
    let s = Swimmer::<2>::new(setup.clone()).unwrap();
    let h = LENGTH / setup.window.finest_cells_per_length() as f64;
    let limit = setup.numerics.cfl * h / speed;
    let dt = s.simulation().next_step();
    assert!(dt <= limit * (1.0 + 1e-12), "{dt} against {limit}");
    assert!(dt >= 0.5 * limit, "{dt} against {limit}");
}

/// A window whose half-height and half-depth are not whole numbers of cells keeps the fish's
/// planes y = 0 and z = 0 on cell faces, a whole number of cells on each side.
#[test]
fn a_window_of_fractional_half_extents_stays_symmetric_about_the_fish() {
    let mut setup = swimmer::<3>().setup().clone();
    setup.window.half_height = 0.55;
    setup.window.half_depth = 0.35;
    let s = Swimmer::<3>::new(setup).unwrap();
    let g = s.simulation().grid();
    for d in 1..3 {
        let top = g.origin[d] + g.n[d] as f64 * g.h;
        assert!(
            (g.origin[d] + top).abs() < 1e-12 * LENGTH,
            "direction {d}: {:?}",
            g.origin
        );
        assert_eq!(g.n[d] % 2, 0);
    }
}

#[test]
fn the_2d_fish_starts_with_its_snout_ahead_and_its_tail_behind_water_of_the_windows_lengths() {
    check::<2>();
}

#[test]
fn the_3d_fish_starts_with_its_snout_ahead_and_its_tail_behind_water_of_the_windows_lengths() {
    check::<3>();
}
