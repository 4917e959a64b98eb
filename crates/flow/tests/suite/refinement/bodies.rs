//! Bodies on a composite grid: the immersed boundary, its forces and the free coupling run on the
//! finest level, so a body inside refined boxes feels what it feels on a uniform grid of the
//! finest cells.

use flow::forces::{ControlVolume, sum_elements, surface_elements};
use flow::refine::Hierarchy;
use flow::{Ball, Body, Boundaries, FlowSettings, Grid, Inflow, Side, Simulation, Translation};

/// A unit cylinder at Re 20 in `[−4, 8] × [−4, 4]` (uniform inflow, outflow, slip sides) on base
/// cells of `1/n`, with `levels` refined levels around it; the surface and control-volume drag
/// coefficients at t = 1.5.
fn cylinder_drag(n: usize, levels: usize) -> (f64, f64, usize) {
    let base = Grid::<2>::new([12 * n, 8 * n], 1.0 / n as f64, [-4.0, -4.0]).unwrap();
    let h = Hierarchy::around(base, levels, [-0.5, -0.5], [1.0, 0.5], 4).unwrap();
    let finest = h.grid(levels).h;
    let bc = Boundaries {
        sides: [
            [
                Side::Inflow(Inflow::Uniform {
                    velocity: [1.0, 0.0],
                }),
                Side::Outflow,
            ],
            [Side::Slip, Side::Slip],
        ],
    };
    let body: Box<dyn Body<2>> = Box::new(Ball {
        centre: [0.0, 0.0],
        radius: 0.5,
        motion: Translation::Fixed,
    });
    let cells = h.cells();
    let mut s = FlowSettings::new(0.05, 1.0, finest);
    s.pressure_tolerance = 1e-6;
    let mut sim = Simulation::refined(h, bc, s, vec![body], false).unwrap();
    sim.set_velocity(|a, _| if a == 0 { 1.0 } else { 0.0 });
    let cv = ControlVolume::around(sim.grid(), [-0.75, -0.75], [0.75, 0.75]);
    let mut prev = cv.balance(&sim);
    let mut volume = 0.0;
    let t_end = 1.5;
    while sim.time() < t_end - 1e-12 {
        let left = t_end - sim.time();
        if sim.next_step() > left {
            sim.set_next_step(left);
        }
        let dt = sim.step().unwrap().dt;
        let now = cv.balance(&sim);
        volume = 2.0 * prev.force_until(&now, dt)[0];
        prev = now;
    }
    let surface = 2.0 * sum_elements(&surface_elements(&sim, 0), [0.0; 2]).total()[0];
    (surface, volume, cells)
}

#[test]
fn a_cylinder_inside_refined_boxes_feels_the_drag_of_the_uniform_grid_of_its_finest_cells() {
    let (fine_s, fine_v, fine_cells) = cylinder_drag(16, 0);
    let (coarse_s, coarse_v, _) = cylinder_drag(4, 0);
    let (refined_s, refined_v, refined_cells) = cylinder_drag(4, 2);
    println!(
        "c_D surface / control volume: uniform 1/16 {fine_s:.4} / {fine_v:.4} ({fine_cells} cells), \
         uniform 1/4 {coarse_s:.4} / {coarse_v:.4}, refined 1/4 → 1/16 {refined_s:.4} / {refined_v:.4} \
         ({refined_cells} cells)"
    );
    for (what, fine, coarse, refined) in [
        ("surface", fine_s, coarse_s, refined_s),
        ("control volume", fine_v, coarse_v, refined_v),
    ] {
        assert!(
            (refined - fine).abs() <= 0.1 * (coarse - fine).abs(),
            "{what}: refined {refined} against the fine grid's {fine} (coarse {coarse})"
        );
    }
}
