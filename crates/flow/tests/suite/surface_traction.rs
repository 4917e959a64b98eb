//! The viscous traction of the surface elements against exact solutions for rotating bodies: a
//! cylinder spinning in unbounded fluid (torque 4πμR²Ω per unit length, Rosenhead's Couette limit), a
//! sphere spinning slowly (Stokes: torque 8πμR³Ω), and fluid in rigid rotation with the body, which
//! carries no viscous stress at all.
//!
//! Each test imposes the exact velocity field on the grid and evaluates the surface elements on it,
//! so what is measured is the traction formula and its quadrature, not the flow solver. The elements
//! take the momentum flux through the band's outer edge, a sphere (circle) of radius R + ε + h/2; for these
//! flows the torque through every concentric surface is the wall's (angular momentum is conserved
//! and no fluid crosses them), so the exact torque is the target at the edge too. Their areas are
//! checked against the wall's and the edge's.

use flow::forces::{sum_elements, surface_elements};
use flow::{Body, Boundaries, FlowSettings, Grid, Simulation};
use std::f64::consts::PI;

/// A circle or sphere of radius `radius` about the origin, spinning with angular velocity `omega`
/// (a 3-vector; in 2D only its z entry is used).
struct SpinningBall {
    radius: f64,
    omega: [f64; 3],
}

/// `ω × r` for a 2D or 3D position (2D positions lie in the z = 0 plane).
fn rotation<const D: usize>(omega: [f64; 3], r: [f64; D]) -> [f64; D] {
    let r3 = [r[0], r[1], if D > 2 { r[2] } else { 0.0 }];
    let v = [
        omega[1] * r3[2] - omega[2] * r3[1],
        omega[2] * r3[0] - omega[0] * r3[2],
        omega[0] * r3[1] - omega[1] * r3[0],
    ];
    std::array::from_fn(|a| v[a])
}

fn norm<const D: usize>(x: [f64; D]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

impl<const D: usize> Body<D> for SpinningBall {
    fn distance(&self, x: [f64; D], _t: f64) -> f64 {
        norm(x) - self.radius
    }
    fn velocity(&self, x: [f64; D], _t: f64) -> [f64; D] {
        rotation(self.omega, x)
    }
    fn bounds(&self, _t: f64) -> ([f64; D], [f64; D]) {
        ([-self.radius; D], [self.radius; D])
    }
    fn centre(&self, _t: f64) -> [f64; D] {
        [0.0; D]
    }
    fn normal(&self, x: [f64; D], _t: f64, _h: f64) -> [f64; D] {
        let m = norm(x);
        x.map(|v| v / m)
    }
}

/// A box of half-side `half` around a spinning ball of radius 1 with `cells_per_radius` cells per
/// radius, the velocity `field(x)` imposed on every face, viscosity `nu` and density 1.
fn spinning<const D: usize>(
    cells_per_radius: usize,
    half: f64,
    omega: [f64; 3],
    nu: f64,
    field: impl Fn([f64; D]) -> [f64; D] + Sync,
) -> Simulation<D> {
    let h = 1.0 / cells_per_radius as f64;
    let n = (2.0 * half / h).round() as usize;
    let grid = Grid::new([n; D], h, [-half; D]).unwrap();
    let settings = FlowSettings::new(nu, 1.0, h);
    let ball = SpinningBall { radius: 1.0, omega };
    let mut sim = Simulation::new(
        grid,
        Boundaries::periodic(),
        settings,
        vec![Box::new(ball)],
        false,
    )
    .unwrap();
    sim.set_velocity(|a, x| field(x)[a]);
    sim
}

/// The exact flow outside a spinning ball of radius 1 (2D: u_θ = ΩR²/r; 3D Stokes: u = Ω × r R³/r³),
/// and the body's own rigid rotation inside.
fn spinning_flow<const D: usize>(omega: [f64; 3]) -> impl Fn([f64; D]) -> [f64; D] + Sync {
    move |x| {
        let r = norm(x);
        let decay = if r <= 1.0 { 1.0 } else { r.powi(-(D as i32)) };
        rotation(omega, x).map(|v| v * decay)
    }
}

/// The viscous torque about the rotation axis (the last moment entry in 2D, the z entry in 3D).
fn torque<const D: usize>(sim: &Simulation<D>) -> f64 {
    sum_elements(&surface_elements(sim, 0), [0.0; D]).moment[2]
}

#[test]
fn a_spinning_cylinder_feels_the_unbounded_couette_torque() {
    // Exact: wall shear −2μΩ, torque per unit length −4πμR²Ω (the fluid resists the spin).
    let (omega, nu) = ([0.0, 0.0, 1.0], 0.01);
    let exact = -4.0 * PI * nu * omega[2];
    let mut errors = Vec::new();
    for m in [8, 16, 32] {
        let sim = spinning::<2>(m, 3.0, omega, nu, spinning_flow(omega));
        errors.push((torque(&sim) / exact - 1.0).abs());
    }
    // The edge (radius R + 2.5h) is in the exact outer flow, where the torque through every circle
    // is the wall's: what is left is interpolation and quadrature, measured at 0.089, 0.049 and
    // 0.012 % of the torque at 8, 16 and 32 cells per radius (the wall extrapolation it replaced:
    // 3.4, 1.2 and 0.3 %).
    assert!(
        errors.iter().all(|&e| e < 2e-3),
        "within 0.2 % at 8, 16 and 32 cells per radius: {errors:?}"
    );
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "the error must shrink with h: {errors:?}"
    );
}

#[test]
fn a_slowly_spinning_sphere_feels_the_stokes_torque() {
    // Exact (Stokes): torque −8πμR³Ω.
    let (omega, nu) = ([0.0, 0.0, 1.0], 0.01);
    let exact = -8.0 * PI * nu * omega[2];
    let mut errors = Vec::new();
    for m in [8, 16, 32] {
        let sim = spinning::<3>(m, 1.75, omega, nu, spinning_flow(omega));
        errors.push((torque(&sim) / exact - 1.0).abs());
    }
    // Measured 0.17, 0.029 and 0.0038 % at 8, 16 and 32 cells per radius (the wall extrapolation
    // it replaced: 6.9, 2.5 and 0.77 %).
    assert!(
        errors[0] < 5e-3,
        "within 0.5 % at 8 cells per radius: {errors:?}"
    );
    assert!(
        errors[0] > errors[1] && errors[1] > errors[2],
        "the error must shrink with h: {errors:?}"
    );
}

#[test]
fn fluid_in_rigid_rotation_with_the_body_carries_no_viscous_traction() {
    let nu = 0.01;
    let omega2 = [0.0, 0.0, 1.3];
    let sim = spinning::<2>(16, 3.0, omega2, nu, move |x: [f64; 2]| rotation(omega2, x));
    let scale = nu * 1.3;
    for e in surface_elements(&sim, 0) {
        let t = norm(e.viscous) / e.area;
        assert!(t < 1e-10 * scale, "traction {t} at {:?}", e.position);
    }
    let omega3 = [0.4, -0.7, 1.1];
    let sim = spinning::<3>(8, 1.75, omega3, nu, move |x: [f64; 3]| rotation(omega3, x));
    for e in surface_elements(&sim, 0) {
        let t = norm(e.viscous) / e.area;
        assert!(t < 1e-10 * scale, "traction {t} at {:?}", e.position);
    }
}

#[test]
fn element_areas_add_up_to_the_wall_and_to_the_band_edge() {
    // Radius 1, kernel half-width 2 cells: the edge is the sphere (circle) of radius 1 + 2.5h.
    for m in [8, 16] {
        let h = 1.0 / m as f64;
        let sim = spinning::<2>(m, 1.75, [0.0; 3], 0.01, |_| [0.0; 2]);
        let e = surface_elements(&sim, 0);
        let (wall, edge): (f64, f64) = e
            .iter()
            .fold((0.0, 0.0), |(w, s), e| (w + e.area, s + e.edge_area));
        let (exact_wall, exact_edge) = (2.0 * PI, 2.0 * PI * (1.0 + 2.5 * h));
        assert!(
            (wall / exact_wall - 1.0).abs() < 2e-3,
            "2D wall {wall} at m = {m}"
        );
        assert!(
            (edge / exact_edge - 1.0).abs() < 2e-3,
            "2D edge {edge} at m = {m}"
        );
        let sim = spinning::<3>(m, 1.75, [0.0; 3], 0.01, |_| [0.0; 3]);
        let e = surface_elements(&sim, 0);
        let (wall, edge): (f64, f64) = e
            .iter()
            .fold((0.0, 0.0), |(w, s), e| (w + e.area, s + e.edge_area));
        let (exact_wall, exact_edge) = (4.0 * PI, 4.0 * PI * (1.0 + 2.5 * h).powi(2));
        assert!(
            (wall / exact_wall - 1.0).abs() < 2e-3,
            "3D wall {wall} at m = {m}"
        );
        assert!(
            (edge / exact_edge - 1.0).abs() < 2e-3,
            "3D edge {edge} at m = {m}"
        );
        for e in &e {
            let r = norm(e.wall);
            assert!((r - 1.0).abs() < 1e-12, "wall point at radius {r}");
            assert!((norm(e.position) - 1.0 - 2.5 * h).abs() < 1e-12);
        }
    }
}

/// A spinning ball whose Hessian is its differenced normal, given either by its own six normal
/// searches (`cached` false) or by the caller from the normals of the neighbouring cells.
struct DifferencedBall {
    ball: SpinningBall,
    cached: bool,
}

impl Body<3> for DifferencedBall {
    fn distance(&self, x: [f64; 3], t: f64) -> f64 {
        self.ball.distance(x, t)
    }
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        self.ball.velocity(x, t)
    }
    fn bounds(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        Body::<3>::bounds(&self.ball, t)
    }
    fn normal(&self, x: [f64; 3], t: f64, h: f64) -> [f64; 3] {
        self.ball.normal(x, t, h)
    }
    fn distance_hessian(&self, x: [f64; 3], t: f64, h: f64) -> [[f64; 3]; 3] {
        flow::body::differenced_normals(h, |b, side| {
            let mut p = x;
            p[b] += if side == 0 { -h } else { h };
            self.normal(p, t, h)
        })
    }
    fn hessian_from_normals(&self) -> bool {
        self.cached
    }
}

#[test]
fn elements_from_the_neighbours_normals_are_those_of_six_searches_per_cell() {
    let omega = [0.3, -0.2, 1.0];
    let elements = |cached: bool| {
        let h = 1.0 / 6.0;
        let grid = Grid::new([24; 3], h, [-2.0; 3]).unwrap();
        let ball = SpinningBall { radius: 1.0, omega };
        let body = DifferencedBall { ball, cached };
        let settings = FlowSettings::new(0.01, 1.0, h);
        let periodic = Boundaries::periodic();
        let mut sim =
            Simulation::new(grid, periodic, settings, vec![Box::new(body)], false).unwrap();
        let flow = spinning_flow::<3>(omega);
        sim.set_velocity(|a, x| flow(x)[a]);
        surface_elements(&sim, 0)
    };
    let (reference, fast) = (elements(false), elements(true));
    assert!(reference.len() > 500, "{}", reference.len());
    assert_eq!(reference.len(), fast.len());
    let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-12 * scale;
    for (r, f) in reference.iter().zip(&fast) {
        assert_eq!(r.position, f.position);
        assert!(close(r.area, f.area, r.area), "{} {}", r.area, f.area);
        assert!(close(r.edge_area, f.edge_area, r.edge_area));
        let scale = r
            .pressure
            .iter()
            .chain(&r.viscous)
            .fold(0.0, |m: f64, v| m.max(v.abs()));
        for a in 0..3 {
            assert!(close(r.pressure[a], f.pressure[a], scale));
            assert!(close(r.viscous[a], f.viscous[a], scale));
        }
    }
}
