//! The surface-element force (the momentum flux through the BDIM band's edge) against the
//! control-volume momentum balance, two independent estimates of the force on the same flow: a
//! sphere at Re 100 (3D) and the Schäfer–Turek 2D-1 cylinder (2D), on small grids.
//!
//! Measured (docs/VALIDATION.md): the sphere's estimates differ by +2.5 / +0.4 / −0.3 % at D = 8 / 12
//! / 16 cells once steady (kernel half-width one cell), the interpolation error of the flux on a
//! sphere falling with h, and by +2.1 % over the window this test averages; 2D-1's drags by −0.0001 %
//! (half-width 2 cells) and −0.16 % (1 cell) at 20 cells per D and t = 2 s. The wall extrapolation
//! the elements replaced missed the sphere's control-volume drag by 12 % at D = 8 with a half-width
//! of one cell (48 % with two), 2D-1's by +2.6 % at 20 cells per D. The tolerances, 4 % and 0.5 %,
//! sit above the measured gaps and well below those misses.

use flow::validation::{dfg, sphere};

#[test]
fn a_sphere_drag_from_its_surface_elements_matches_the_control_volume() {
    // D = 8 cells, 96 × 48 × 48, to t = 6 D/U: the wake has formed, the drag changes by about
    // 1 % per D/U, and both estimates see the same flow at every step.
    let sim = sphere::simulation(8, 100.0, 1.0, 0.0).unwrap();
    let out = sphere::run(sim, 6.0, 4.0).unwrap();
    let surface = sphere::mean_over(&out.samples, 5.0, 6.0, |s| s.surface[0]);
    let volume = sphere::mean_over(&out.samples, 5.0, 6.0, |s| s.volume[0]);
    let gap = surface / volume - 1.0;
    assert!(
        gap.abs() < 0.04,
        "surface {surface:.4} against control volume {volume:.4}: {:+.2} %",
        100.0 * gap
    );
    // The lateral forces of the axisymmetric flow vanish in both.
    for c in 1..3 {
        let lift = sphere::mean_over(&out.samples, 5.0, 6.0, |s| s.surface[c]);
        assert!(lift.abs() < 1e-3 * surface, "lateral coefficient {lift}");
    }
}

#[test]
fn a_cylinder_drag_from_its_surface_elements_matches_the_control_volume() {
    // 2D-1 at 20 cells per D to t = 2 s (4 D/U after the start), kernel half-widths 2 and 1 cells.
    for kernel in [2.0, 1.0] {
        let um = 0.3;
        let mut s = dfg::settings(2, um, 0.5);
        s.kernel_width = kernel;
        let mut sim = dfg::simulation_with(2, um, s).unwrap();
        let samples = dfg::run(&mut sim, um, 2.0, 1.9, |_| {}).unwrap();
        let last = samples.last().copied().unwrap();
        let gap = last.cd / last.cd_cv - 1.0;
        assert!(
            gap.abs() < 0.005,
            "half-width {kernel}: surface {:.4} against control volume {:.4}",
            last.cd,
            last.cd_cv
        );
    }
}
