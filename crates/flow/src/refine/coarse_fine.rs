//! Transfers between a refined level and its parent for cell-centred scalars: the quadratic
//! coarse–fine ghost values, the fluxes a parent cell receives through the box's faces, linear
//! prolongation, and restriction by sums and means.
//!
//! The ghost value beside a box face comes from a quadratic through the two fine cells inside
//! (at h/2 and 3h/2 from the face) and the parent value outside (at h_c/2 = h from the face),
//! taken at the ghost's tangential position by a quadratic across the parent cells along the face
//! (with the mixed term in 3D): exact for quadratics, so the fluxes through the face are
//! second-order accurate and the composite operator first-order on the interface, which keeps
//! the solution second order (the interface is a set of codimension one).

use crate::grid::{GHOST, Grid};
use crate::refine::hierarchy::Placement;

/// Weights of the ghost value on the parent value, the fine cell next to the face and the one
/// behind it: the quadratic through (h, −h/2, −3h/2) from the face, taken at h/2 outside.
const WEIGHTS: [f64; 3] = [8.0 / 15.0, 2.0 / 3.0, -1.0 / 5.0];

/// A fine cell next to a face of its level's box: flat indices of the cell, its ghost neighbour
/// across the face, the cell behind it along the inward normal and the face's coefficient, with
/// its 0-based interior index.
#[derive(Clone, Copy)]
pub struct Rim<const D: usize> {
    /// The fine cell inside, next to the face.
    pub cell: usize,
    /// The ghost cell across the face.
    pub ghost: usize,
    /// The fine cell behind `cell`, away from the face.
    pub inner: usize,
    /// Flat index of the face in the level's face arrays (the low face of the higher cell).
    pub face: usize,
    /// Interior index of `cell`.
    pub index: [usize; D],
}

/// Calls `f` for every fine cell next to the face of the box normal to `d` on `side` (0 low, 1
/// high), in flat order.
pub fn for_rim<const D: usize>(g: &Grid<D>, d: usize, side: usize, mut f: impl FnMut(Rim<D>)) {
    let (mut lo, mut hi) = g.interior();
    let s = g.stride[d];
    let layer = if side == 0 { GHOST } else { GHOST + g.n[d] - 1 };
    lo[d] = layer;
    hi[d] = layer + 1;
    g.for_range(lo, hi, |cell, p| {
        let (ghost, inner, face) = if side == 0 {
            (cell - s, cell + s, cell)
        } else {
            (cell + s, cell - s, cell + s)
        };
        f(Rim {
            cell,
            ghost,
            inner,
            face,
            index: p.map(|x| x - GHOST),
        })
    });
}

/// The parent cell (0-based) outside the face of rim cell `index` normal to `d` on `side`, and the
/// rim cell's offset from the parent's centre along the face in parent cells (±1/4; 0 along `d`).
fn parent_outside<const D: usize>(
    pl: &Placement<D>,
    index: [usize; D],
    d: usize,
    side: usize,
) -> ([usize; D], [f64; D]) {
    let mut c = pl.parent(index);
    c[d] = if side == 0 {
        pl.lo[d] - 1
    } else {
        pl.lo[d] + pl.size[d]
    };
    let delta = std::array::from_fn(|t| {
        if t == d {
            0.0
        } else if index[t] % 2 == 1 {
            0.25
        } else {
            -0.25
        }
    });
    (c, delta)
}

/// The parent field `xc` at offset `delta` (parent cells, 0 along `d`) from the centre of the
/// parent cell at flat index `i`, by a quadratic along the face's directions (and their mixed
/// term in 3D).
fn along_face<const D: usize>(
    gc: &Grid<D>,
    xc: &[f64],
    i: usize,
    d: usize,
    delta: [f64; D],
) -> f64 {
    let x0 = xc[i];
    let mut v = x0;
    for t in (0..D).filter(|&t| t != d) {
        let s = gc.stride[t];
        let (m, p) = (xc[i - s], xc[i + s]);
        let e = delta[t];
        v += 0.5 * e * (p - m) + 0.5 * e * e * (p - 2.0 * x0 + m);
    }
    if D == 3 {
        let (t1, t2) = ((d + 1) % 3, (d + 2) % 3);
        let (t1, t2) = (t1.min(t2), t1.max(t2));
        let (s1, s2) = (gc.stride[t1], gc.stride[t2]);
        let mixed = xc[i + s1 + s2] - xc[i + s1 - s2] - xc[i - s1 + s2] + xc[i - s1 - s2];
        v += 0.25 * delta[t1] * delta[t2] * mixed;
    }
    v
}

/// Fills the ghost cells beside every face of the fine level's box (one layer, face neighbours
/// only) from the fine values inside and the parent level's `coarse` values; `None` stands for a
/// parent field of zeros (a correction whose parent part is not known yet).
pub fn fill_ghosts<const D: usize>(
    gf: &Grid<D>,
    xf: &mut [f64],
    gc: &Grid<D>,
    coarse: Option<&[f64]>,
    pl: &Placement<D>,
) {
    for d in 0..D {
        for side in 0..2 {
            for_rim(gf, d, side, |r| {
                let outside = coarse.map_or(0.0, |xc| {
                    let (c, delta) = parent_outside(pl, r.index, d, side);
                    along_face(gc, xc, gc.cell(c), d, delta)
                });
                xf[r.ghost] =
                    WEIGHTS[0] * outside + WEIGHTS[1] * xf[r.cell] + WEIGHTS[2] * xf[r.inner];
            });
        }
    }
}

/// [`fill_ghosts`] for repeated fills of one level from one parent field, the same values to the
/// bit: the rim's cells are listed once, and the parent's part of every ghost (the quadratic along
/// the face) is taken once per parent field ([`RimGhosts::set_parent`]), so a fill before each
/// colour of a smoothing sweep only combines it with the two fine cells inside.
pub struct RimGhosts<const D: usize> {
    /// Ghost, cell next to the face and the cell behind it, per rim cell in [`fill_ghosts`]' order.
    cells: Vec<[usize; 3]>,
    /// The parent cell outside (flat index of the parent level), its face's normal and the rim
    /// cell's offset from the parent's centre, per rim cell.
    parents: Vec<(usize, usize, [f64; D])>,
    /// The parent's value beside every rim cell's ghost for the current parent field.
    outside: Vec<f64>,
}

impl<const D: usize> RimGhosts<D> {
    /// The rim of the fine level `gf` on its parent `gc` (placement `pl`), parent values zero.
    pub fn new(gf: &Grid<D>, gc: &Grid<D>, pl: &Placement<D>) -> Self {
        let (mut cells, mut parents) = (Vec::new(), Vec::new());
        for d in 0..D {
            for side in 0..2 {
                for_rim(gf, d, side, |r| {
                    cells.push([r.ghost, r.cell, r.inner]);
                    let (c, delta) = parent_outside(pl, r.index, d, side);
                    parents.push((gc.cell(c), d, delta));
                });
            }
        }
        Self {
            outside: vec![0.0; cells.len()],
            cells,
            parents,
        }
    }

    /// Takes the parent's part of every ghost from `coarse` on the parent grid `gc` (`None`: a
    /// parent field of zeros).
    pub fn set_parent(&mut self, gc: &Grid<D>, coarse: Option<&[f64]>) {
        match coarse {
            None => self.outside.iter_mut().for_each(|v| *v = 0.0),
            Some(xc) => {
                for (v, &(i, d, delta)) in self.outside.iter_mut().zip(&self.parents) {
                    *v = along_face(gc, xc, i, d, delta);
                }
            }
        }
    }

    /// Fills the ghosts of `xf` from the parent's part and the fine cells inside.
    pub fn fill(&self, xf: &mut [f64]) {
        for (&[ghost, cell, inner], outside) in self.cells.iter().zip(&self.outside) {
            xf[ghost] = WEIGHTS[0] * outside + WEIGHTS[1] * xf[cell] + WEIGHTS[2] * xf[inner];
        }
    }
}

/// Calls `f(parent flat index, flux)` for every fine face on the box's boundary: the flux
/// `k c (x_inside − x_ghost)` that the parent cell outside receives through it (ghosts of `xf`
/// filled, `coef` the fine face coefficients, `k = h_f^(D−2)`), the part of the parent's
/// composite operator that replaces its own flux through the covered neighbour's face.
pub fn parent_fluxes<const D: usize>(
    gf: &Grid<D>,
    xf: &[f64],
    coef: &[Vec<f64>; D],
    gc: &Grid<D>,
    pl: &Placement<D>,
    mut f: impl FnMut(usize, f64),
) {
    let k = gf.h.powi(D as i32 - 2);
    for d in 0..D {
        for side in 0..2 {
            for_rim(gf, d, side, |r| {
                let (c, _) = parent_outside(pl, r.index, d, side);
                f(gc.cell(c), k * coef[d][r.face] * (xf[r.cell] - xf[r.ghost]));
            });
        }
    }
}

/// Calls `f(d, parent, neighbour, face)` (flat indices of the parent level) for every parent cell
/// outside the box that shares a face normal to `d` with a covered cell (the neighbour): the parent
/// faces the composite operator replaces by the fine fluxes.
pub fn parent_faces<const D: usize>(
    gc: &Grid<D>,
    pl: &Placement<D>,
    mut f: impl FnMut(usize, usize, usize, usize),
) {
    for d in 0..D {
        for side in 0..2 {
            let mut lo: [usize; D] = std::array::from_fn(|t| pl.lo[t] + GHOST);
            let mut hi: [usize; D] = std::array::from_fn(|t| pl.lo[t] + pl.size[t] + GHOST);
            let layer = if side == 0 {
                pl.lo[d] - 1 + GHOST
            } else {
                pl.lo[d] + pl.size[d] + GHOST
            };
            lo[d] = layer;
            hi[d] = layer + 1;
            let s = gc.stride[d];
            gc.for_range(lo, hi, |i, _| {
                if side == 0 {
                    f(d, i, i + s, i + s);
                } else {
                    f(d, i, i - s, i);
                }
            });
        }
    }
}

/// `xf += P xc`: the parent field linearly interpolated to every interior fine cell (weights 3/4
/// and 1/4 per direction towards the nearer parent neighbour).
pub fn prolong_add<const D: usize>(
    gf: &Grid<D>,
    xf: &mut [f64],
    gc: &Grid<D>,
    xc: &[f64],
    pl: &Placement<D>,
) {
    let (lo, hi) = gf.interior();
    gf.for_range(lo, hi, |i, p| {
        let f = p.map(|x| x - GHOST);
        let c = gc.cell(pl.parent(f));
        let mut v = 0.0;
        for corner in 0..1usize << D {
            let mut w = 1.0;
            let mut j = c;
            for d in 0..D {
                let toward = if f[d] % 2 == 1 { 1 } else { -1 };
                if corner >> d & 1 == 1 {
                    w *= 0.25;
                    j = j.wrapping_add_signed(toward * gc.stride[d] as isize);
                } else {
                    w *= 0.75;
                }
            }
            v += w * xc[j];
        }
        xf[i] += v;
    });
}

/// `xc = Σ children` (`mean = false`: integrated quantities such as residuals) or their mean
/// (`mean = true`: values) on every parent cell the box covers.
pub fn restrict<const D: usize>(
    gf: &Grid<D>,
    xf: &[f64],
    gc: &Grid<D>,
    xc: &mut [f64],
    pl: &Placement<D>,
    mean: bool,
) {
    let lo: [usize; D] = std::array::from_fn(|d| pl.lo[d] + GHOST);
    let hi: [usize; D] = std::array::from_fn(|d| pl.lo[d] + pl.size[d] + GHOST);
    let scale = if mean {
        1.0 / (1usize << D) as f64
    } else {
        1.0
    };
    gc.for_range(lo, hi, |i, p| {
        let first: [usize; D] = std::array::from_fn(|d| 2 * (p[d] - GHOST - pl.lo[d]));
        let mut sum = 0.0;
        for corner in 0..1usize << D {
            let child = std::array::from_fn(|d| first[d] + (corner >> d & 1));
            sum += xf[gf.cell(child)];
        }
        xc[i] = scale * sum;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::refine::hierarchy::Hierarchy;

    fn quadratic<const D: usize>(x: [f64; D]) -> f64 {
        let mut v = 0.3;
        for d in 0..D {
            v += (0.7 + d as f64) * x[d] + (0.4 - 0.3 * d as f64) * x[d] * x[d];
        }
        v + if D == 3 {
            0.9 * x[0] * x[1] - 0.5 * x[1] * x[2] + 0.2 * x[0] * x[2]
        } else {
            1.1 * x[0] * x[1]
        }
    }

    fn sampled<const D: usize>(g: &Grid<D>, f: impl Fn([f64; D]) -> f64) -> Vec<f64> {
        let mut v = g.zeros();
        let (lo, hi) = g.interior();
        let (lo, hi) = (lo.map(|x| x - 1), hi.map(|x| x + 1));
        g.for_range(lo, hi, |i, p| v[i] = f(g.centre(p)));
        v
    }

    fn ghosts_are_exact_for_quadratics<const D: usize>(boxes: &[([usize; D], [usize; D])]) {
        let base = Grid::<D>::new([12; D], 0.125, [0.1; D]).unwrap();
        let h = Hierarchy::new(base, boxes).unwrap();
        let (gc, gf) = (h.grid(0), h.grid(1));
        let xc = sampled(gc, quadratic);
        let mut xf = sampled(gf, |_| f64::NAN);
        let (lo, hi) = gf.interior();
        gf.for_range(lo, hi, |i, p| xf[i] = quadratic(gf.centre(p)));
        fill_ghosts(gf, &mut xf, gc, Some(&xc), h.placement(1));
        let mut worst: f64 = 0.0;
        for d in 0..D {
            for side in 0..2 {
                for_rim(gf, d, side, |r| {
                    let exact = quadratic(gf.centre(gf.unflat(r.ghost)));
                    worst = worst.max((xf[r.ghost] - exact).abs());
                });
            }
        }
        assert!(worst < 1e-13, "{worst}");
    }

    #[test]
    fn ghost_values_are_exact_for_quadratics_in_2d_and_3d() {
        ghosts_are_exact_for_quadratics::<2>(&[([3, 4], [8, 9])]);
        ghosts_are_exact_for_quadratics::<3>(&[([3, 4, 2], [8, 9, 7])]);
    }

    fn rim_table_matches_the_reference<const D: usize>(boxes: &[([usize; D], [usize; D])]) {
        let base = Grid::<D>::new([12; D], 0.125, [0.1; D]).unwrap();
        let h = Hierarchy::new(base, boxes).unwrap();
        let (gc, gf, pl) = (h.grid(0), h.grid(1), h.placement(1));
        let xc = sampled(gc, |x| {
            (3.0 * x[0]).sin() + (x.iter().sum::<f64>() * 1.7).cos()
        });
        let xf = sampled(gf, |x| (2.0 * x[D - 1]).cos() * (1.0 + x[0]));
        let mut table = RimGhosts::new(gf, gc, pl);
        for coarse in [Some(&xc[..]), None] {
            let (mut reference, mut fast) = (xf.clone(), xf.clone());
            fill_ghosts(gf, &mut reference, gc, coarse, pl);
            table.set_parent(gc, coarse);
            table.fill(&mut fast);
            let same = reference
                .iter()
                .zip(&fast)
                .all(|(r, f)| r.to_bits() == f.to_bits());
            assert!(same, "parent given: {}", coarse.is_some());
        }
    }

    #[test]
    fn the_rim_table_fills_the_reference_ghosts_to_the_bit() {
        rim_table_matches_the_reference::<2>(&[([3, 4], [8, 9])]);
        rim_table_matches_the_reference::<3>(&[([3, 4, 2], [8, 9, 7])]);
    }

    #[test]
    fn prolongation_is_exact_for_linear_fields_and_restriction_means_them_back() {
        let base = Grid::<3>::new([10; 3], 0.2, [0.0; 3]).unwrap();
        let h = Hierarchy::new(base, &[([2, 3, 4], [7, 8, 6])]).unwrap();
        let (gc, gf, pl) = (h.grid(0), h.grid(1), h.placement(1));
        let linear = |x: [f64; 3]| 1.0 + 2.0 * x[0] - 0.5 * x[1] + 0.25 * x[2];
        let xc = sampled(gc, linear);
        let mut xf = gf.zeros();
        prolong_add(gf, &mut xf, gc, &xc, pl);
        let (lo, hi) = gf.interior();
        gf.for_range(lo, hi, |i, p| {
            assert!((xf[i] - linear(gf.centre(p))).abs() < 1e-13)
        });
        let mut back = gc.zeros();
        restrict(gf, &xf, gc, &mut back, pl, true);
        let covered = gc.cell([4, 5, 4]);
        assert!((back[covered] - xc[covered]).abs() < 1e-13);
        restrict(gf, &xf, gc, &mut back, pl, false);
        assert!((back[covered] - 8.0 * xc[covered]).abs() < 1e-12);
    }
}
