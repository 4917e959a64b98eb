//! A fish undulating freely in a periodic box: the fluid and the fish together carry no momentum
//! at the start and none may appear — the deformation pushes water back exactly as much as the
//! fish moves forward (the coupling conserves the momentum of the whole flow to round-off). In 3D
//! the fish is free in the horizontal plane only, so the horizontal momentum is the conserved one.

use flow::{Body, Boundaries, FlowSettings, Freedom, Grid, Simulation};
use swimmer::{Fish, Pose};

#[test]
fn a_free_fish_in_a_periodic_box_creates_no_net_momentum() {
    free_fish_in_a_periodic_box::<2>([128, 64]);
}

#[test]
fn a_free_3d_fish_in_a_periodic_box_creates_no_net_horizontal_momentum() {
    free_fish_in_a_periodic_box::<3>([128, 64, 32]);
}

fn free_fish_in_a_periodic_box<const D: usize>(cells_per_side: [usize; D])
where
    Fish: Body<D>,
{
    let length = 0.02;
    let cells = 64.0;
    let h = length / cells;
    let shape = super::bout_fish::<D>(64);
    let c0 = shape.at(0.0).centroid_from_snout();
    let mut pose = Pose {
        centre: [c0[0] - 0.5 * length, c0[1]],
        heading: 0.0,
    };
    let low = [-length, -0.5 * length, -0.25 * length];
    let grid = Grid::new(cells_per_side, h, std::array::from_fn(|d| low[d])).unwrap();
    let mut s = FlowSettings::new(1e-6, 0.1, h);
    s.density = 1000.0;
    s.cfl = 0.25;
    s.kernel_width = 1.0;
    let fish = Fish::new(&shape, pose, 0.0);
    let mut sim =
        Simulation::new(grid, Boundaries::periodic(), s, vec![Box::new(fish)], true).unwrap();
    sim.set_free_with(0, Freedom::Planar).unwrap();
    let momentum = |sim: &Simulation<D>| -> [f64; D] {
        let g = sim.grid();
        let (lo, hi) = g.interior();
        let mut p = [0.0; D];
        g.for_range(lo, hi, |i, _| {
            for (pa, ua) in p.iter_mut().zip(sim.velocity()) {
                *pa += ua[i];
            }
        });
        p.map(|v| v * g.cell_volume())
    };
    let mut largest: f64 = 0.0;
    let mut moved = 0.0;
    let steps = if D == 2 { 60 } else { 20 };
    for _ in 0..steps {
        let dt = sim.next_step();
        let centre: [f64; D] = std::array::from_fn(|d| if d < 2 { pose.centre[d] } else { 0.0 });
        let v = sim.rigid_velocity(0).map_or([0.0; D], |r| r.at(centre));
        let w = sim.rigid_velocity(0).map_or(0.0, |r| r.angular[2]);
        pose.centre = [pose.centre[0] + dt * v[0], pose.centre[1] + dt * v[1]];
        pose.heading += dt * w;
        moved += dt * v[0];
        let t1 = sim.time() + dt;
        sim.replace_body(0, Box::new(Fish::new(&shape, pose, t1)))
            .unwrap();
        sim.step().unwrap();
        let p = momentum(&sim);
        largest = largest.max(p[0].abs()).max(p[1].abs());
        assert!(sim.bodies()[0].centre(t1)[..2] == pose.centre[..]);
        if D == 3 {
            let r = sim.rigid_velocity(0).expect("a free body");
            assert!(r.linear[2] == 0.0 && r.angular[0] == 0.0 && r.angular[1] == 0.0);
        }
    }
    // Scale: the momentum of the body's own lateral tail motion, measure × tail speed.
    let area = shape.at(0.0).measure();
    let tail_speed = std::f64::consts::PI * 10.0 * 0.21 * length;
    assert!(
        largest < 1e-9 * area * tail_speed,
        "net momentum {largest:e} against the body's {:e}",
        area * tail_speed
    );
    assert!(moved.abs() > 0.0, "the fish must move");
}
