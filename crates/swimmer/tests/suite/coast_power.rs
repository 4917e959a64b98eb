//! A straight body coasting freely spends no power: the power the water takes from it (P_hydro, from
//! the surface elements) is the kinetic energy it loses (P_body = M U dU/dt, from its motion), so
//! P = P_hydro + P_body vanishes but for the discretisation error of the two estimates, which must
//! shrink as the grid is refined.

use swimmer::{
    Envelope, FishShape, Fluid, Motion, Numerics, Profile, SwimSetup, Swimmer, Undulation, Window,
};

/// Mean P / mean P_hydro over t ∈ [0.12, 0.3] s of a straight 2 cm body towed at 4 L/s and released
/// at 0.1 s, at `cells` per body length.
fn coast_power_ratio(cells: usize) -> f64 {
    let shape = FishShape::new(
        Profile::carangiform(),
        Undulation::new(10.0, 0.0, 1.1, Envelope::Always).unwrap(),
        0.02,
        64,
    )
    .unwrap();
    let setup = SwimSetup {
        shape,
        fluid: Fluid::water(),
        window: Window {
            cells_per_length: cells,
            ahead: 0.5,
            behind: 1.0,
            half_height: 0.75,
            half_depth: 0.0,
            refinement: None,
        },
        numerics: Numerics::default(),
        motion: Motion::Released {
            speed: 0.08,
            release: 0.1,
        },
    };
    let mut fish = Swimmer::<2>::new(setup).unwrap();
    let (mut power, mut hydro) = (0.0, 0.0);
    let mut last = fish.last();
    while last.time < 0.3 {
        let s = fish.step().unwrap();
        if last.time >= 0.12 {
            let dt = s.time - last.time;
            power += 0.5 * dt * (s.power() + last.power());
            hydro += 0.5 * dt * (s.hydro_power + last.hydro_power);
        }
        last = s;
    }
    assert!(
        hydro > 0.0,
        "the coasting body must give energy to the water"
    );
    power / hydro
}

#[test]
fn a_coasting_body_spends_less_and_less_power_as_the_grid_is_refined() {
    let (coarse, fine) = (coast_power_ratio(52), coast_power_ratio(80));
    assert!(
        fine.abs() < coarse.abs(),
        "P/P_hydro must shrink with h: {coarse} at 52 cells/L, {fine} at 80"
    );
}
