//! Boundary conditions per side of the box, and the ghost-cell fills that impose them.
//!
//! Velocity on a non-periodic side is imposed through its normal face value (Dirichlet) and mirrored
//! ghosts; the pressure is then homogeneous Neumann there, which the Poisson operator encodes by a
//! zero coefficient on the boundary face.

use crate::error::FlowError;
use crate::grid::{GHOST, Grid};

/// Velocity prescribed on an inflow side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inflow<const D: usize> {
    /// The same velocity vector everywhere on the side (velocity units).
    Uniform {
        /// Velocity vector.
        velocity: [f64; D],
    },
    /// Normal velocity `peak · Π 4 s(1 − s)` over the side, `s` the tangential coordinates scaled to
    /// [0, 1]: the laminar channel profile of Schäfer & Turek.
    Parabolic {
        /// Centre-line normal velocity (velocity units, positive into the box).
        peak: f64,
    },
}

/// What one side of the box is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Side<const D: usize> {
    /// Wraps to the opposite side (both sides must say so).
    Periodic,
    /// Solid wall at rest, zero velocity.
    NoSlip,
    /// Solid wall sliding in its own plane (e.g. a cavity lid); the normal component is ignored.
    MovingWall {
        /// Wall velocity (velocity units).
        velocity: [f64; D],
    },
    /// Impermeable wall without friction: zero normal velocity, zero tangential stress.
    Slip,
    /// Prescribed velocity.
    Inflow(Inflow<D>),
    /// Convective outflow `∂u/∂t + U_c ∂u/∂n = 0`, its flux corrected to balance the inflow.
    Outflow,
}

/// The two sides (low, high) of every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct Boundaries<const D: usize> {
    /// `sides[d][0]` at the low end of direction `d`, `sides[d][1]` at the high end.
    pub sides: [[Side<D>; 2]; D],
}

impl<const D: usize> Boundaries<D> {
    /// Periodic in every direction.
    pub fn periodic() -> Self {
        Self {
            sides: [[Side::Periodic; 2]; D],
        }
    }

    /// Checks that periodic sides come in pairs and that an outflow has an inflow to balance.
    pub fn validate(&self) -> Result<(), FlowError> {
        for d in 0..D {
            let [lo, hi] = self.sides[d];
            if (lo == Side::Periodic) != (hi == Side::Periodic) {
                return Err(FlowError::invalid_text(
                    &format!("boundaries.{}", AXIS[d]),
                    "periodic on both sides or on neither",
                    "periodic on one side only",
                ));
            }
        }
        let outflow = self
            .sides
            .iter()
            .flatten()
            .position(|s| *s == Side::Outflow);
        let inflow = self
            .sides
            .iter()
            .flatten()
            .any(|s| matches!(s, Side::Inflow(_)));
        if let (Some(k), false) = (outflow, inflow) {
            return Err(FlowError::invalid_text(
                &format!("boundaries.{}_{}", AXIS[k / 2], ["low", "high"][k % 2]),
                "an outflow only together with an inflow side (its speed convects the outflow)",
                "outflow without inflow",
            ));
        }
        Ok(())
    }

    /// Whether direction `d` is periodic.
    pub fn is_periodic(&self, d: usize) -> bool {
        self.sides[d][0] == Side::Periodic
    }

    /// A characteristic velocity of the boundary data: the largest inflow speed (0 without inflow).
    pub fn inflow_speed(&self) -> f64 {
        let mut u: f64 = 0.0;
        for d in 0..D {
            for s in self.sides[d] {
                if let Side::Inflow(inflow) = s {
                    u = u.max(match inflow {
                        Inflow::Uniform { velocity } => {
                            velocity.iter().map(|v| v * v).sum::<f64>().sqrt()
                        }
                        Inflow::Parabolic { peak } => peak.abs(),
                    });
                }
            }
        }
        u
    }

    /// Velocity component `a` that the side `(d, s)` imposes at the boundary position `at()`
    /// (evaluated only by the sides whose value depends on it).
    fn value(&self, grid: &Grid<D>, [d, s, a]: [usize; 3], at: impl FnOnce() -> [f64; D]) -> f64 {
        match self.sides[d][s] {
            Side::Inflow(Inflow::Uniform { velocity }) => velocity[a],
            Side::MovingWall { velocity } if a != d => velocity[a],
            Side::Inflow(Inflow::Parabolic { peak }) if a == d => {
                let x = at();
                let sign = if s == 0 { 1.0 } else { -1.0 };
                let mut v = sign * peak;
                for t in (0..D).filter(|&t| t != d) {
                    let r = ((x[t] - grid.origin[t]) / grid.length(t)).clamp(0.0, 1.0);
                    v *= 4.0 * r * (1.0 - r);
                }
                v
            }
            _ => 0.0,
        }
    }

    /// Fills the ghosts of velocity component `a` on every side, and its normal boundary faces on
    /// Dirichlet sides (outflow faces are left to [`Boundaries::outflow`]).
    pub fn fill_velocity(&self, grid: &Grid<D>, a: usize, u: &mut [f64]) {
        for d in 0..D {
            let n = grid.n[d];
            if self.is_periodic(d) {
                wrap(grid, d, u);
                continue;
            }
            for s in 0..2 {
                let side = self.sides[d][s];
                let even = matches!(side, Side::Slip | Side::Outflow);
                let st = grid.stride[d];
                let mut lo = [0; D];
                let mut hi = grid.padded;
                lo[d] = 0;
                hi[d] = 1;
                grid.for_range(lo, hi, |i0, p| {
                    // i0 is the plane at index 0 of direction d; index along d is added below.
                    let mut q = p;
                    if a == d {
                        // Normal component: boundary face at G (low) or n+G (high).
                        let b = if s == 0 { GHOST } else { n + GHOST };
                        q[d] = b;
                        let ib = i0 + b * st;
                        let ub = if side == Side::Outflow {
                            u[ib]
                        } else {
                            let v = self.value(grid, [d, s, a], || grid.face(a, q));
                            u[ib] = v;
                            v
                        };
                        if s == 0 {
                            for k in 1..=GHOST {
                                u[ib - k * st] = 2.0 * ub - u[ib + k * st];
                            }
                        } else {
                            u[ib + st] = 2.0 * ub - u[ib - st];
                        }
                    } else {
                        // Tangential component: wall midway between the last interior cell and the ghost.
                        let (first, step): (usize, isize) = if s == 0 {
                            (GHOST, -1)
                        } else {
                            (n + GHOST - 1, 1)
                        };
                        q[d] = first;
                        let wall = || {
                            let mut x = grid.face(a, q);
                            x[d] += step as f64 * 0.5 * grid.h;
                            x
                        };
                        let ub = if even {
                            0.0
                        } else {
                            self.value(grid, [d, s, a], wall)
                        };
                        for k in 1..=GHOST {
                            let ghost = (first as isize + step * k as isize) as usize;
                            let mirror = (first as isize - step * (k as isize - 1)) as usize;
                            let mv = u[i0 + mirror * st];
                            u[i0 + ghost * st] = if even { mv } else { 2.0 * ub - mv };
                        }
                    }
                });
            }
        }
    }

    /// Fills the pressure ghosts: periodic wrap or zero normal gradient.
    pub fn fill_scalar(&self, grid: &Grid<D>, p: &mut [f64]) {
        for d in 0..D {
            if self.is_periodic(d) {
                wrap(grid, d, p);
                continue;
            }
            let n = grid.n[d];
            let st = grid.stride[d];
            let mut hi = grid.padded;
            hi[d] = 1;
            grid.for_range([0; D], hi, |i0, _| {
                for k in 1..=GHOST {
                    p[i0 + (GHOST - k) * st] = p[i0 + (GHOST + k - 1) * st];
                    p[i0 + (n + GHOST - 1 + k) * st] = p[i0 + (n + GHOST - k) * st];
                }
            });
        }
    }

    /// What the convective outflow needs of the step's starting field `u0` (see
    /// [`OutflowStart`]), kept for a stage that overwrites u⁰.
    pub fn outflow_start(&self, grid: &Grid<D>, u0: &[Vec<f64>; D]) -> OutflowStart {
        let mut faces = Vec::new();
        self.for_outflow_faces(grid, |d, i, j| faces.push([u0[d][i], u0[d][j]]));
        OutflowStart { faces }
    }

    /// `f(d, i, j)` for every outflow face `i` (normal direction `d`) and the face `j` one cell
    /// inside it.
    fn for_outflow_faces(&self, grid: &Grid<D>, mut f: impl FnMut(usize, usize, usize)) {
        for d in 0..D {
            for s in 0..2 {
                if self.sides[d][s] != Side::Outflow {
                    continue;
                }
                let n = grid.n[d];
                let st = grid.stride[d];
                let (b, inner): (usize, isize) = if s == 0 { (GHOST, 1) } else { (n + GHOST, -1) };
                let (lo, hi) = boundary_plane(grid, d, b);
                grid.for_range(lo, hi, |i, _| {
                    f(d, i, (i as isize + inner * st as isize) as usize);
                });
            }
        }
    }

    /// Advances the normal velocity on outflow faces by the convective condition from the step's
    /// starting values `start` (of [`Boundaries::outflow_start`] on the same grid), then shifts it
    /// uniformly so the net flux through the box is zero.
    pub fn outflow(&self, grid: &Grid<D>, u: &mut [Vec<f64>; D], start: &OutflowStart, dt: f64) {
        let conv = self.inflow_speed() * dt / grid.h;
        let mut faces = start.faces.iter();
        self.for_outflow_faces(grid, |d, i, _| {
            if let Some(&[at, inside]) = faces.next() {
                u[d][i] = at - conv * (at - inside);
            }
        });
        let mut outflow_area = 0.0;
        for d in 0..D {
            for s in 0..2 {
                if self.sides[d][s] == Side::Outflow {
                    outflow_area += interior_face_count(grid, d) as f64;
                }
            }
        }
        if outflow_area == 0.0 {
            return;
        }
        let net = net_inflow(self, grid, u);
        let shift = net / outflow_area;
        for d in 0..D {
            for s in 0..2 {
                if self.sides[d][s] != Side::Outflow {
                    continue;
                }
                let b = if s == 0 { GHOST } else { grid.n[d] + GHOST };
                let sign = if s == 0 { -1.0 } else { 1.0 };
                let (lo, hi) = boundary_plane(grid, d, b);
                let ud = &mut u[d];
                grid.for_range(lo, hi, |i, _| ud[i] += sign * shift);
            }
        }
    }
}

/// The step's starting normal velocity on every outflow face and on the face one cell inside it
/// (velocity), in the order the outflow visits them: all the convective condition reads of u⁰.
pub struct OutflowStart {
    faces: Vec<[f64; 2]>,
}

/// Direction names used in field paths of messages.
pub const AXIS: [&str; 3] = ["x", "y", "z"];

/// Interior face range of the boundary plane at index `b` of direction `d`.
fn boundary_plane<const D: usize>(grid: &Grid<D>, d: usize, b: usize) -> ([usize; D], [usize; D]) {
    let (mut lo, mut hi) = grid.interior();
    lo[d] = b;
    hi[d] = b + 1;
    (lo, hi)
}

/// Number of cells in a cross-section normal to `d`.
fn interior_face_count<const D: usize>(grid: &Grid<D>, d: usize) -> usize {
    (0..D).filter(|&t| t != d).map(|t| grid.n[t]).product()
}

/// Net volume flux into the box through its non-periodic sides, in units of face area h^(D−1).
fn net_inflow<const D: usize>(bc: &Boundaries<D>, grid: &Grid<D>, u: &[Vec<f64>; D]) -> f64 {
    let mut q = 0.0;
    for d in 0..D {
        if bc.is_periodic(d) {
            continue;
        }
        for s in 0..2 {
            let b = if s == 0 { GHOST } else { grid.n[d] + GHOST };
            let sign = if s == 0 { 1.0 } else { -1.0 };
            let (lo, hi) = boundary_plane(grid, d, b);
            grid.for_range(lo, hi, |i, _| q += sign * u[d][i]);
        }
    }
    q
}

/// Periodic wrap of all ghosts in direction `d` (a value at index j equals the one at j ± n).
pub(crate) fn wrap<const D: usize>(grid: &Grid<D>, d: usize, f: &mut [f64]) {
    let n = grid.n[d];
    let st = grid.stride[d];
    // A layer of direction d is, for every index of the directions above d, one contiguous run of
    // `st` values (all of the directions below d).
    let span = grid.padded[d] * st;
    let copy = |slab: &mut [f64], from: usize, to: usize| {
        if st == 1 {
            // A single value: a plain move, not a library copy call per value.
            slab[to] = slab[from];
        } else {
            slab.copy_within(from * st..(from + 1) * st, to * st);
        }
    };
    for slab in f.chunks_exact_mut(span) {
        for k in 0..GHOST {
            copy(slab, k + n, k);
            copy(slab, GHOST + k, n + GHOST + k);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_makes_every_ghost_the_value_one_period_away() {
        let grid = Grid::new([5, 4, 3], 0.1, [0.0; 3]).unwrap();
        let mut f: Vec<f64> = (0..grid.zeros().len()).map(|i| i as f64).collect();
        for d in 0..3 {
            wrap(&grid, d, &mut f);
        }
        // After wrapping every direction, a value depends only on its indices modulo n (counted
        // from the first interior cell), wherever it lies in the padded array.
        let canonical = |p: [usize; 3]| -> [usize; 3] {
            std::array::from_fn(|d| (p[d] + grid.n[d] - GHOST % grid.n[d]) % grid.n[d] + GHOST)
        };
        for i in 0..f.len() {
            let p = grid.unflat(i);
            assert_eq!(f[i], f[grid.flat(canonical(p))], "at {p:?}");
        }
    }
}
