//! Cell-centred samples of a flow for field output (VTK and the like): velocity, pressure, vorticity
//! and the body mask, one value per interior cell of one level in flat order (direction 0 fastest).
//! Level `l` counts from the base grid (0) to the finest refined box; a uniform grid has level 0
//! only.
//!
//! The solver stores velocity on cell faces and the kinematic pressure `p/ρ`; viewers want every
//! quantity at one point per cell, in physical units. These helpers do that conversion once, here,
//! so that writers only format numbers.

use crate::body::mu0;
use crate::forces::velocity_gradient;
use crate::simulation::Simulation;

/// Calls `f(flat)` for every interior cell of level `l`, in flat order, collecting the results.
fn per_cell<const D: usize, T>(
    sim: &Simulation<D>,
    l: usize,
    mut f: impl FnMut(usize, [usize; D]) -> T,
) -> Vec<T> {
    let g = sim.hierarchy().grid(l);
    let (lo, hi) = g.interior();
    let mut out = Vec::with_capacity(g.cells());
    g.for_range(lo, hi, |i, p| out.push(f(i, p)));
    out
}

/// One image of the whole domain at the cell size of level `k` from per-level samples `values`
/// (`values[l]` in the flat order of level `l`'s interior cells): each cell takes the value of the
/// finest level whose cell holds its centre (a coarser level's value repeated, a finer one's
/// sampled at the centre), `fill` where `values` holds no level that does; only the image's
/// layers `slowest` along the last direction (all of them: `0..usize::MAX`). For pictures; returns
/// the image's cells per direction (the last: the layers kept) and its values.
pub fn composite<const D: usize, T: Copy>(
    sim: &Simulation<D>,
    values: &[Vec<T>],
    k: usize,
    fill: T,
    slowest: std::ops::Range<usize>,
) -> ([usize; D], Vec<T>) {
    let h = sim.hierarchy();
    let base = h.grid(0);
    let full = base.n[D - 1] << k;
    let first = slowest.start.min(full);
    let kept = slowest.end.min(full).saturating_sub(first);
    let n: [usize; D] = std::array::from_fn(|d| if d + 1 == D { kept } else { base.n[d] << k });
    let dx = base.h / (1u64 << k) as f64;
    let total: usize = n.iter().product();
    let mut out = Vec::with_capacity(total);
    for flat in 0..total {
        let mut rest = flat;
        let x: [f64; D] = std::array::from_fn(|d| {
            let mut c = rest % n[d];
            rest /= n[d];
            if d + 1 == D {
                c += first;
            }
            base.origin[d] + (c as f64 + 0.5) * dx
        });
        let value = (0..h.levels().min(values.len())).rev().find_map(|l| {
            let g = h.grid(l);
            let mut index = 0;
            for d in (0..D).rev() {
                let q = ((x[d] - g.origin[d]) / g.h).floor();
                if q < 0.0 || q >= g.n[d] as f64 {
                    return None;
                }
                index = index * g.n[d] + q as usize;
            }
            values[l].get(index).copied()
        });
        out.push(value.unwrap_or(fill));
    }
    (n, out)
}

/// 1 on the cells of level `l` a finer level covers (their values are the means of that level's),
/// 0 on the others: where a viewer should show the finer level instead.
pub fn covered<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<f64> {
    let h = sim.hierarchy();
    per_cell(sim, l, |_, p| if h.covered(l, p) { 1.0 } else { 0.0 })
}

/// Velocity at cell centres (velocity units): the mean of each component's low and high face.
pub fn cell_velocity<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<[f64; D]> {
    let g = sim.hierarchy().grid(l);
    let u = sim.level_velocity(l);
    per_cell(sim, l, |i, _| {
        std::array::from_fn(|a| 0.5 * (u[a][i] + u[a][i + g.stride[a]]))
    })
}

/// Pressure at cell centres in pressure units: the solver's kinematic pressure times the density.
pub fn cell_pressure<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<f64> {
    let rho = sim.settings().density;
    let p = sim.level_pressure(l);
    per_cell(sim, l, |i, _| rho * p[i])
}

/// Vorticity `ω = ∇ × u` at cell centres (1/time), as a 3-vector; in 2D only `ω_z` is non-zero.
///
/// Uses the same central velocity gradient as the surface stresses in [`crate::forces`].
pub fn cell_vorticity<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<[f64; 3]> {
    let g = sim.hierarchy().grid(l);
    let u = sim.level_velocity(l);
    per_cell(sim, l, |i, _| {
        let grad = velocity_gradient(g, u, i);
        let curl = |a: usize, b: usize| {
            if a < D && b < D {
                grad[b][a] - grad[a][b]
            } else {
                0.0
            }
        };
        // ω_x = ∂w/∂y − ∂v/∂z, ω_y = ∂u/∂z − ∂w/∂x, ω_z = ∂v/∂x − ∂u/∂y.
        [curl(1, 2), curl(2, 0), curl(0, 1)]
    })
}

/// The Q-criterion `Q = ½(‖Ω‖² − ‖S‖²)` at cell centres (1/time²), Ω and S the antisymmetric and
/// symmetric parts of the velocity gradient: positive where rotation beats strain, the usual marker
/// of vortex cores (Hunt, Wray & Moin 1988). Computed as `−½ Σ ∂u_a/∂x_b ∂u_b/∂x_a`, the same
/// identity, from the central gradient [`cell_vorticity`] uses.
pub fn cell_q_criterion<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<f64> {
    let g = sim.hierarchy().grid(l);
    let u = sim.level_velocity(l);
    per_cell(sim, l, |i, _| {
        let grad = velocity_gradient(g, u, i);
        let mut q = 0.0;
        for (a, row) in grad.iter().enumerate() {
            for (b, dadb) in row.iter().enumerate() {
                q -= 0.5 * dadb * grad[b][a];
            }
        }
        q
    })
}

/// Body mask `1 − μ₀` at cell centres (dimensionless): 1 inside a body, 0 in the fluid, smooth over
/// the BDIM band of half-width `kernel_width · h` (the finest cells), using the nearest body's
/// signed distance.
pub fn body_mask<const D: usize>(sim: &Simulation<D>, l: usize) -> Vec<f64> {
    let g = sim.hierarchy().grid(l);
    let eps = sim.settings().kernel_width * sim.grid().h;
    let t = sim.time();
    let bodies = sim.bodies();
    per_cell(sim, l, |_, p| {
        let x = g.centre(p);
        bodies
            .iter()
            .map(|b| b.distance_within(x, t, eps))
            .min_by(f64::total_cmp)
            .map_or(0.0, |d| 1.0 - mu0(d, eps))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Ball, Boundaries, FlowSettings, Grid, Translation};

    #[test]
    fn samples_a_uniform_rotation_and_a_ball() {
        let grid = Grid::<2>::new([8, 8], 0.25, [-1.0, -1.0]).unwrap();
        let ball = Ball {
            centre: [0.0, 0.0],
            radius: 0.5,
            motion: Translation::Fixed,
        };
        let mut settings = FlowSettings::new(0.01, 1.0, 0.25);
        settings.density = 2.0;
        let bodies: Vec<Box<dyn crate::Body<2>>> = vec![Box::new(ball)];
        let mut sim =
            Simulation::new(grid, Boundaries::periodic(), settings, bodies, false).unwrap();
        // Solid-body rotation u = (−y, x): vorticity 2 everywhere.
        sim.set_velocity(|a, x| if a == 0 { -x[1] } else { x[0] });
        let w = cell_vorticity(&sim, 0);
        let g = sim.grid().clone();
        // An interior cell away from the periodic seam.
        let k = 3 + 8 * 4;
        assert!((w[k][2] - 2.0).abs() < 1e-12);
        let v = cell_velocity(&sim, 0);
        let x = g.centre(g.unflat(g.cell([3, 4])));
        assert!((v[k][0] + x[1]).abs() < 1e-12 && (v[k][1] - x[0]).abs() < 1e-12);
        let m = body_mask(&sim, 0);
        assert_eq!(m.len(), 64);
        assert!(m.iter().all(|&c| (0.0..=1.0).contains(&c)));
        // The cell centres nearest the ball's centre are solid; the corners are fluid.
        assert!(m[3 + 8 * 3] > 0.9 && m[0] < 1e-12);
        assert!(cell_pressure(&sim, 0).iter().all(|&p| p == 0.0));
        // Rotation at rate 1: Q = ½‖Ω‖² = 1 (no strain).
        assert!((cell_q_criterion(&sim, 0)[k] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn q_criterion_is_the_rotation_rate_squared_less_the_strain_rate_squared() {
        let grid = Grid::<3>::new([8, 8, 8], 0.25, [-1.0; 3]).unwrap();
        let settings = FlowSettings::new(0.01, 1.0, 0.25);
        let mut sim =
            Simulation::new(grid, Boundaries::periodic(), settings, Vec::new(), false).unwrap();
        let k = 3 + 8 * (4 + 8 * 4);
        // Pure strain u = (x, −y, 0): ‖S‖² = 2, Q = −1.
        sim.set_velocity(|a, x| match a {
            0 => x[0],
            1 => -x[1],
            _ => 0.0,
        });
        assert!((cell_q_criterion(&sim, 0)[k] + 1.0).abs() < 1e-12);
        // Rotation about z at rate 2 (Q = 4) plus a shear ∂w/∂x = 3, whose rotation and strain
        // cancel in Q.
        sim.set_velocity(|a, x| match a {
            0 => -2.0 * x[1],
            1 => 2.0 * x[0],
            _ => 3.0 * x[0],
        });
        assert!((cell_q_criterion(&sim, 0)[k] - 4.0).abs() < 1e-12);
    }
}
