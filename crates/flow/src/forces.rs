//! Forces on immersed bodies: surface-element forces element by element, and an independent
//! control-volume momentum balance.
//!
//! Surface elements are the cells whose centre lies within the BDIM band `|d| < ε`; each stands for
//! a patch of the wall, and its force is the momentum flux through the matching patch of the band's
//! outer edge, the offset surface `d = ε + h/2` (see [`surface_elements`]). Summing the elements
//! gives the force; splitting them by the sign of a component gives thrust and drag.

use crate::body::{differenced_normals, surface_delta};
use crate::grid::{GHOST, Grid};
use crate::interpolate;
use crate::simulation::Simulation;
use rayon::prelude::*;
use std::collections::HashMap;

/// One surface element of a body (all in the solver's units; stresses include the density).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceElement<const D: usize> {
    /// The wall point the element stands for (the cell centre projected onto the surface), length
    /// units.
    pub wall: [f64; D],
    /// Where the element's force is taken: the wall point moved out along the normal to the band's
    /// outer edge, `wall + (ε + h/2) n` (length units; see [`surface_elements`]). Moments are taken
    /// with this point as the lever.
    pub position: [f64; D],
    /// Outward unit normal.
    pub normal: [f64; D],
    /// The element's share of the wall's area (length^(D−1); per unit depth in 2D).
    pub area: f64,
    /// Its share of the area of the band's outer edge, through which its force passes: `area`
    /// times the offset surface's Jacobian, `(1 + eκ)` in 2D, `(1 + eκ₁)(1 + eκ₂)` in 3D, for the
    /// edge's distance `e = ε + h/2` from the wall.
    pub edge_area: f64,
    /// Pressure part of the force (force units): `−p n` and the normal part of the convective
    /// momentum flux through the edge patch (see [`EdgeFlux::forces`]).
    pub pressure: [f64; D],
    /// Viscous part of the force (force units): `μ(∇u + ∇uᵀ)·n` and the tangential part of the
    /// convective momentum flux through the edge patch.
    pub viscous: [f64; D],
    /// Body velocity at [`SurfaceElement::position`] (its rigid motion plus its deformation, as the
    /// body continues it off the wall): for a rigid body `Σ f·V = F·U + M·Ω` exactly.
    pub velocity: [f64; D],
}

/// Total force on a body from its surface elements, split into pressure and viscous parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceForce<const D: usize> {
    /// Pressure force (force units, per unit depth in 2D).
    pub pressure: [f64; D],
    /// Viscous force.
    pub viscous: [f64; D],
    /// Moment about the reference point: z-component in 2D, (x, y, z) in 3D (last entries used).
    pub moment: [f64; 3],
}

impl<const D: usize> Default for SurfaceForce<D> {
    fn default() -> Self {
        Self {
            pressure: [0.0; D],
            viscous: [0.0; D],
            moment: [0.0; 3],
        }
    }
}

impl<const D: usize> SurfaceForce<D> {
    /// Pressure plus viscous force.
    pub fn total(&self) -> [f64; D] {
        std::array::from_fn(|d| self.pressure[d] + self.viscous[d])
    }
}

/// Velocity gradient `g[a][b] = ∂u_a/∂x_b` at the centre of the cell at flat index `i`.
pub fn velocity_gradient<const D: usize>(
    grid: &Grid<D>,
    u: &[Vec<f64>; D],
    i: usize,
) -> [[f64; D]; D] {
    let mut g = [[0.0; D]; D];
    let h = grid.h;
    for a in 0..D {
        let sa = grid.stride[a];
        for b in 0..D {
            let sb = grid.stride[b];
            g[a][b] = if a == b {
                (u[a][i + sa] - u[a][i]) / h
            } else {
                let up = u[a][i + sb] + u[a][i + sb + sa];
                let dn = u[a][i - sb] + u[a][i - sb + sa];
                0.25 * (up - dn) / h
            };
        }
    }
    g
}

/// The surface elements of body `k` in the current flow of `sim`.
///
/// Each cell centre `x` in the band `|d| < ε` stands for the patch of wall around its projection
/// `x_s = x − d n`. The solver applies the body's force to the fluid throughout the band, so the
/// stress at the wall misses the part applied between the wall and the band's edge; what crosses
/// the band's outer edge is all of it. The element's force is therefore the full momentum flux
/// through the matching patch of that edge, at `x_e = x_s + e n`:
///
/// `f = (−p n + τ·n − ρ w (w·n)) A_e`, `τ = μ(∇u + ∇uᵀ)`, `w = u − V(x_e)`,
///
/// with `p`, `u` and `∇u` interpolated at `x_e`, `V` the body's velocity field there and `A_e`
/// (`edge_area`) the area of the edge patch. The edge lies at `e = ε + h/2`, the band's edge as the
/// cell-centred fields see it: the blend changes the faces with `d < ε`, and a pressure or a
/// cell-centred velocity gradient at a centre nearer than `ε + h/2` is formed from such faces.
/// (At `e = ε` with ε = h a sphere's drag comes out 3–4 % below the control volume's, against
/// ±0.4 % at `ε + h/2` from D = 12 cells on; docs/VALIDATION.md.)
///
/// For the fluid between the wall `S` and the edge `S_e`, moving with the body, momentum
/// conservation gives the force on the body exactly as
/// `F = ∮_{S_e} (σ·n − ρ u (u − v_e)·n) dS − d/dt ∫ ρ u dV`, where `v_e` is the velocity of the
/// edge surface; its normal part is the wall's, `v_e·n = V(x_s)·n` (`d` keeps its value along a
/// normal), which is `V(x_e)·n` for any rigid motion. The elements use the momentum relative to
/// the body, `ρ w`, for `ρ u`: the same total for a body in rigid translation (`∮ w·n = 0` when the
/// shell keeps its volume) and, per element, independent of the frame. What is left out is the
/// fluid momentum in the shell between wall and edge: its rate of change (zero in steady flow, and
/// zero for the potential dipole around an accelerating circle or sphere, whose momentum in any
/// concentric shell vanishes), and, for a rotating body, the Coriolis force `ρ Ω × ∫ w dV` on the
/// shell's relative momentum. When viscous layers much thicker than `e` carry the shell along with
/// an accelerating body, the omitted part tends to the shell's mass times the acceleration.
///
/// The element is the cell's patch of the level set `d(x)`, area `δ_ε(d) hᴰ`, carried along the
/// normals to the wall and to the edge: areas scale by `det(I + s S)` over a normal distance `s`,
/// with `S` the Hessian of the distance across the normal (the level set's shape operator, from
/// [`crate::body::Body::distance_hessian`], or the neighbouring cells' normals differenced where
/// [`crate::body::Body::hessian_from_normals`]), `s = −d` to the wall and `s = e − d` to the edge. For
/// a sphere of radius R the edge patches add up to `(1 + e/R)²` times the wall area, `(1 + e/R)` in
/// 2D.
///
/// The split into pressure and viscous parts follows the wall's ([`EdgeFlux::forces`]): the
/// pressure part is `−p n` and the normal part of `−ρ w (w·n)`, the viscous part `τ·n` and the
/// tangential part of `−ρ w (w·n)`, the momentum a boundary layer carries across the edge. Both are
/// taken on the edge patch, so in steady flow the pressure part exceeds the wall's by the share
/// that the tangential pressure gradient puts on the shell and the wall takes up as shear (of order
/// `e/R`); moving that share to the viscous part was tried and dropped: on an undulating body the
/// tangential pressure gradient mostly accelerates the shell's fluid with the body, and the move
/// quadrupled the 2D fish's shear thrust (docs/METHOD.md).
pub fn surface_elements<const D: usize>(sim: &Simulation<D>, k: usize) -> Vec<SurfaceElement<D>> {
    let body = sim.bodies()[k].as_ref();
    let g = sim.grid();
    let s = sim.settings();
    let eps = s.kernel_width * g.h;
    let offset = eps + 0.5 * g.h;
    let t = sim.time();
    let (blo, bhi) = body.bounds(t);
    let (mut lo, mut hi) = g.interior();
    for d in 0..D {
        let l = ((blo[d] - eps - g.origin[d]) / g.h).floor() + GHOST as f64 - 1.0;
        let u = ((bhi[d] + eps - g.origin[d]) / g.h).ceil() + GHOST as f64 + 1.0;
        lo[d] = (l.max(lo[d] as f64) as usize).min(hi[d]);
        hi[d] = (u.max(lo[d] as f64) as usize).min(hi[d]);
    }
    let u = sim.velocity();
    let p = sim.pressure();
    let (rho, mu) = (s.density, s.nu * s.density);
    let dv = g.cell_volume();
    // The band's cells with their distance, surface weight and normal, in flat order whatever
    // the number of threads, so every sum over the elements is too.
    let band = g.collect_planes(lo, hi, |i, idx| {
        let x = g.centre(idx);
        let (d, n) = body.distance_normal_within(x, t, eps, g.h);
        let weight = surface_delta(d, eps);
        (weight != 0.0).then(|| {
            (
                i,
                idx,
                d,
                weight,
                n.unwrap_or_else(|| body.normal(x, t, g.h)),
            )
        })
    });
    // A shape whose Hessian is its differenced normal takes it from the normals of the
    // neighbouring cells, each searched once (the band's own, then the missing ones).
    let from_normals = body.hessian_from_normals();
    let normals: HashMap<usize, [f64; D]> = if from_normals {
        let mut known: HashMap<usize, [f64; D]> = band.iter().map(|e| (e.0, e.4)).collect();
        let mut missing: Vec<usize> = band
            .iter()
            .flat_map(|e| (0..D).flat_map(move |b| [e.0 - g.stride[b], e.0 + g.stride[b]]))
            .filter(|i| !known.contains_key(i))
            .collect();
        missing.sort_unstable();
        missing.dedup();
        let found: Vec<(usize, [f64; D])> = missing
            .into_par_iter()
            .map(|i| (i, body.normal(g.centre(g.unflat(i)), t, g.h)))
            .collect();
        known.extend(found);
        known
    } else {
        HashMap::new()
    };
    band.into_par_iter()
        .map(|(i, idx, d, weight, n)| {
            let x = g.centre(idx);
            let hessian = if from_normals {
                differenced_normals(g.h, |b, side| {
                    let j = if side == 0 {
                        i - g.stride[b]
                    } else {
                        i + g.stride[b]
                    };
                    normals[&j]
                })
            } else {
                body.distance_hessian(x, t, g.h)
            };
            let shape = across_normal(hessian, n);
            let level_area = weight * dv;
            let along = |s: f64| -> [f64; D] { std::array::from_fn(|c| x[c] + s * n[c]) };
            let edge = along(offset - d);
            let velocity = sim.body_velocity(k, edge);
            let uf = interpolate::velocity(g, u, edge);
            let flux = EdgeFlux {
                normal: n,
                pressure: rho * interpolate::scalar(g, p, edge),
                gradient: interpolate::velocity_gradient(g, u, edge),
                relative: std::array::from_fn(|a| uf[a] - velocity[a]),
            };
            let area = level_area * offset_jacobian(shape, -d);
            let edge_area = level_area * offset_jacobian(shape, offset - d);
            let (pressure, viscous) = flux.forces(rho, mu, edge_area);
            SurfaceElement {
                wall: along(-d),
                position: edge,
                normal: n,
                area,
                edge_area,
                pressure,
                viscous,
                velocity,
            }
        })
        .collect()
}

/// The flow at a point of the band's outer edge, in the solver's units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeFlux<const D: usize> {
    /// Outward unit normal of the surface.
    pub normal: [f64; D],
    /// Pressure (force per area, the density included).
    pub pressure: f64,
    /// Velocity gradient `∂u_a/∂x_b` (1/time).
    pub gradient: [[f64; D]; D],
    /// Fluid velocity relative to the body's velocity field at the point (velocity units).
    pub relative: [f64; D],
}

impl<const D: usize> EdgeFlux<D> {
    /// The momentum flux `(−p n + τ·n − ρ w (w·n)) A` through a patch of area `area` (the force
    /// of the outside on what the patch encloses; `τ = μ(∇u + ∇uᵀ)`), for density `rho` and dynamic
    /// viscosity `mu`, split into a pressure part, `−p n` and the normal part of the convective flux,
    /// and a viscous part, `τ·n` and the tangential part of the convective flux.
    ///
    /// The split is the wall's carried across the thin shell between wall and edge. Across it the
    /// normal momentum balance links the wall pressure to the edge's pressure and normal convective
    /// flux; the tangential balance links the wall shear to the edge's viscous stress and the
    /// tangential momentum the boundary layer carries across the edge, `−ρ w_t (w·n)` (its growing
    /// momentum deficit: von Kármán's momentum integral).
    pub fn forces(&self, rho: f64, mu: f64, area: f64) -> ([f64; D], [f64; D]) {
        let (n, g, w) = (self.normal, self.gradient, self.relative);
        let wn: f64 = (0..D).map(|a| w[a] * n[a]).sum();
        let convective: [f64; D] = w.map(|c| -rho * c * wn);
        let normal_convective: f64 = (0..D).map(|a| convective[a] * n[a]).sum();
        let pressure = std::array::from_fn(|a| (normal_convective - self.pressure) * n[a] * area);
        let viscous = std::array::from_fn(|a| {
            let strain: f64 = (0..D).map(|b| (g[a][b] + g[b][a]) * n[b]).sum();
            (mu * strain + convective[a] - normal_convective * n[a]) * area
        });
        (pressure, viscous)
    }
}

/// The Hessian `hess` of a distance restricted to the plane across the unit normal `n`,
/// `(I − n nᵀ) hess (I − n nᵀ)`: the shape operator of the level set. An exact distance has no
/// curvature along its normal; a kink where two sides of a thin body meet (the medial axis) shows
/// up there in a difference Hessian, and is dropped.
fn across_normal<const D: usize>(hess: [[f64; D]; D], n: [f64; D]) -> [[f64; D]; D] {
    let proj: [[f64; D]; D] = std::array::from_fn(|a| {
        std::array::from_fn(|b| if a == b { 1.0 } else { 0.0 } - n[a] * n[b])
    });
    let ph: [[f64; D]; D] = std::array::from_fn(|a| {
        std::array::from_fn(|b| (0..D).map(|c| proj[a][c] * hess[c][b]).sum())
    });
    std::array::from_fn(|a| std::array::from_fn(|b| (0..D).map(|c| ph[a][c] * proj[c][b]).sum()))
}

/// The factor by which a patch of a level set changes its area when carried a distance `s` along
/// its normals: `det(I + s S)` for the (symmetric) shape operator `S`, the product of `1 + s κᵢ`
/// over the principal curvatures. Zero where a factor is not positive, i.e. where the carried patch
/// would fold over (a concave curvature radius below `s`), which no resolved surface has: the
/// determinant is taken by a Cholesky factorisation, which exists exactly when every factor is
/// positive.
pub fn offset_jacobian<const D: usize>(shape: [[f64; D]; D], s: f64) -> f64 {
    let mut l = [[0.0; D]; D];
    let mut det = 1.0;
    for j in 0..D {
        let diagonal = 1.0 + s * shape[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if diagonal <= 0.0 {
            return 0.0;
        }
        l[j][j] = diagonal.sqrt();
        det *= diagonal;
        for i in j + 1..D {
            let off = s * shape[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            l[i][j] = off / l[j][j];
        }
    }
    det
}

/// Sums surface elements into a force, with the moment taken about `centre`.
pub fn sum_elements<const D: usize>(
    elements: &[SurfaceElement<D>],
    centre: [f64; D],
) -> SurfaceForce<D> {
    let mut f = SurfaceForce::<D>::default();
    for e in elements {
        let tot: [f64; D] = std::array::from_fn(|d| e.pressure[d] + e.viscous[d]);
        for d in 0..D {
            f.pressure[d] += e.pressure[d];
            f.viscous[d] += e.viscous[d];
        }
        let r: [f64; D] = std::array::from_fn(|d| e.position[d] - centre[d]);
        let m = cross(&r, &tot);
        for k in 0..3 {
            f.moment[k] += m[k];
        }
    }
    f
}

/// `r × f` as a 3-vector (2D vectors lie in the z = 0 plane).
fn cross<const D: usize>(r: &[f64; D], f: &[f64; D]) -> [f64; 3] {
    let r3 = [r[0], r[1], if D > 2 { r[2] } else { 0.0 }];
    let f3 = [f[0], f[1], if D > 2 { f[2] } else { 0.0 }];
    [
        r3[1] * f3[2] - r3[2] * f3[1],
        r3[2] * f3[0] - r3[0] * f3[2],
        r3[0] * f3[1] - r3[1] * f3[0],
    ]
}

/// A box of whole cells `[lo, hi)` (interior cell indices) for the momentum balance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlVolume<const D: usize> {
    /// First cell in each direction (0-based interior index).
    pub lo: [usize; D],
    /// One past the last cell.
    pub hi: [usize; D],
}

/// The momentum terms of a control volume at one instant: `M = ρ∫u dV` and the outward momentum
/// flux `Φ = ∮ (ρ u u·n + p n − τ n) dS`; the force of the fluid on what is inside is
/// `F = −dM/dt − Φ` (plus the rate of change of the body's own momentum for a moving body).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MomentumBalance<const D: usize> {
    /// Momentum inside the box (force × time units).
    pub momentum: [f64; D],
    /// Net outward momentum flux through the box faces (force units).
    pub flux: [f64; D],
}

impl<const D: usize> MomentumBalance<D> {
    /// Force of the fluid on what the box holds over a step of length `dt` from `self` to `next`:
    /// `−(M₁ − M₀)/Δt − (Φ₀ + Φ₁)/2` (a fixed body; add the body's momentum rate for a moving one).
    pub fn force_until(&self, next: &Self, dt: f64) -> [f64; D] {
        std::array::from_fn(|d| {
            -(next.momentum[d] - self.momentum[d]) / dt - 0.5 * (next.flux[d] + self.flux[d])
        })
    }
}

impl<const D: usize> ControlVolume<D> {
    /// The box of cells containing `[xlo, xhi]`, clipped to the grid's interior.
    pub fn around(grid: &Grid<D>, xlo: [f64; D], xhi: [f64; D]) -> Self {
        let lo = std::array::from_fn(|d| {
            (((xlo[d] - grid.origin[d]) / grid.h).floor().max(1.0)) as usize
        });
        let hi = std::array::from_fn(|d| {
            (((xhi[d] - grid.origin[d]) / grid.h).ceil() as usize).min(grid.n[d] - 1)
        });
        Self { lo, hi }
    }

    /// Momentum and momentum flux of the box in the current flow.
    pub fn balance(&self, sim: &Simulation<D>) -> MomentumBalance<D> {
        let g = sim.grid();
        let s = sim.settings();
        let (rho, mu) = (s.density, s.nu * s.density);
        let u = sim.velocity();
        let p = sim.pressure();
        let lo = self.lo.map(|c| c + GHOST);
        let hi = self.hi.map(|c| c + GHOST);
        let dv = g.cell_volume();
        let da = dv / g.h;
        let mut momentum = [0.0; D];
        g.for_range(lo, hi, |i, _| {
            for a in 0..D {
                momentum[a] += rho * 0.5 * (u[a][i] + u[a][i + g.stride[a]]) * dv;
            }
        });
        let mut flux = [0.0; D];
        for d in 0..D {
            let sd = g.stride[d];
            for (side, sign) in [(lo[d], -1.0), (hi[d], 1.0)] {
                let mut flo = lo;
                let mut fhi = hi;
                flo[d] = side;
                fhi[d] = side + 1;
                // Faces normal to d at padded index `side` (low face of that cell).
                g.for_range(flo, fhi, |i, _| {
                    let un = u[d][i];
                    let pf = 0.5 * (p[i] + p[i - sd]);
                    let ga = velocity_gradient(g, u, i);
                    let gb = velocity_gradient(g, u, i - sd);
                    for a in 0..D {
                        let ua = if a == d {
                            un
                        } else {
                            0.25 * (u[a][i]
                                + u[a][i + g.stride[a]]
                                + u[a][i - sd]
                                + u[a][i - sd + g.stride[a]])
                        };
                        let tau = mu * 0.5 * (ga[a][d] + ga[d][a] + gb[a][d] + gb[d][a]);
                        let pn = if a == d { rho * pf } else { 0.0 };
                        flux[a] += sign * (rho * ua * un + pn - tau) * da;
                    }
                });
            }
        }
        MomentumBalance { momentum, flux }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edge_flux_is_pressure_stress_and_momentum_transport() {
        let n = [0.6, 0.8];
        let (rho, mu, area) = (2.0, 0.1, 0.3);
        let flux = EdgeFlux {
            normal: n,
            pressure: 3.0,
            gradient: [[0.5, 1.5], [-0.25, -0.5]],
            relative: [1.0, -2.0],
        };
        let (p, v) = flux.forces(rho, mu, area);
        // Full flux: (−p n + μ(∇u + ∇uᵀ)·n − ρ w (w·n)) A, with w·n = −1.
        let wn = -1.0;
        let full = [
            (-3.0 * 0.6 + mu * (1.0 * 0.6 + 1.25 * 0.8) - rho * 1.0 * wn) * area,
            (-3.0 * 0.8 + mu * (1.25 * 0.6 - 1.0 * 0.8) - rho * -2.0 * wn) * area,
        ];
        for a in 0..2 {
            assert!(
                (p[a] + v[a] - full[a]).abs() < 1e-14,
                "{a}: {p:?} + {v:?} vs {full:?}"
            );
        }
        // The pressure part is normal; normal to the surface the viscous part holds the normal
        // viscous stress and nothing else.
        assert!((p[0] * n[1] - p[1] * n[0]).abs() < 1e-14);
        let viscous_normal = v[0] * n[0] + v[1] * n[1];
        let strain_normal = mu * (1.0 * 0.6 * 0.6 + 2.0 * 1.25 * 0.6 * 0.8 - 1.0 * 0.8 * 0.8);
        assert!((viscous_normal - strain_normal * area).abs() < 1e-14);
        // A uniform pressure adds only to the pressure part, along the normal.
        let shifted = EdgeFlux {
            pressure: 10.0,
            ..flux
        };
        let (p2, v2) = shifted.forces(rho, mu, area);
        assert_eq!(v2, v);
        for a in 0..2 {
            assert!((p2[a] - p[a] + 7.0 * n[a] * area).abs() < 1e-14);
        }
    }

    #[test]
    fn offset_areas_of_a_sphere_scale_with_the_radius_squared() {
        // Shape operator of the level set of radius r = 0.7 about the origin, at (0.3, −0.2, 0.6).
        let r = 0.7;
        let n = [0.3, -0.2, 0.6].map(|v: f64| v / r);
        let shape: [[f64; 3]; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|b| (if a == b { 1.0 } else { 0.0 } - n[a] * n[b]) / r)
        });
        for s in [-0.3, 0.0, 0.1, 0.45] {
            let exact = ((r + s) / r).powi(2);
            assert!((offset_jacobian(shape, s) - exact).abs() < 1e-14, "s = {s}");
        }
        // The curvature along the normal is dropped: a difference Hessian's kink there is no area.
        let kinked: [[f64; 3]; 3] =
            std::array::from_fn(|a| std::array::from_fn(|b| shape[a][b] + 5.0 * n[a] * n[b]));
        let cleaned = across_normal(kinked, n);
        assert!((offset_jacobian(cleaned, 0.2) - ((r + 0.2) / r).powi(2)).abs() < 1e-12);
        // A concave patch carried past its centre of curvature folds: no area, also where both
        // factors are negative and their product is not.
        let concave = shape.map(|row| row.map(|v| -v));
        assert!((offset_jacobian(concave, 0.5 * r) - 0.25).abs() < 1e-14);
        assert_eq!(offset_jacobian(concave, 1.5 * r), 0.0);
    }
}
