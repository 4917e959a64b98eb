//! Transfers of staggered velocity components between a refined level and its parent: ghost faces
//! from the parent by quadratic interpolation, and parent faces under the box (its faces included)
//! as the mean of the fine faces they hold.
//!
//! A refined level owns its interior faces and the normal faces on its box: it advances them and
//! the projection corrects them by the composite gradient; the parent's faces on the box are then
//! their means, so both levels carry the same flux through the box and the composite field leaves
//! each projection discretely divergence-free on both sides of the interface.

use crate::grid::{GHOST, Grid};
use crate::refine::hierarchy::Placement;

/// Component `a` of the parent field `uc` (on its faces) at position `x`, by the tensor-product
/// quadratic through the 3^D parent faces nearest to it: exact for quadratic fields.
pub fn interpolate<const D: usize>(gc: &Grid<D>, uc: &[f64], a: usize, x: [f64; D]) -> f64 {
    let mut base = 0usize;
    let mut weights = [[0.0; 3]; D];
    for d in 0..D {
        // Continuous padded index of x among the positions of component a along d.
        let shift = if d == a { 0.0 } else { 0.5 };
        let xi = (x[d] - gc.origin[d]) / gc.h - shift + GHOST as f64;
        let m = (xi + 0.5).floor();
        let t = xi - m;
        weights[d] = [0.5 * t * (t - 1.0), 1.0 - t * t, 0.5 * t * (t + 1.0)];
        base += (m as usize - 1) * gc.stride[d];
    }
    let mut v = 0.0;
    let points = 3usize.pow(D as u32);
    for k in 0..points {
        let (mut w, mut j, mut rest) = (1.0, base, k);
        for d in 0..D {
            let o = rest % 3;
            rest /= 3;
            w *= weights[d][o];
            j += o * gc.stride[d];
        }
        v += w * uc[j];
    }
    v
}

/// The padded range of the faces of component `a` the refined level owns along `d`: inside its
/// box or on it (normal faces at both ends along `a`).
#[inline]
fn owned_range<const D: usize>(g: &Grid<D>, a: usize, d: usize) -> (usize, usize) {
    (GHOST, g.n[d] + GHOST + usize::from(d == a))
}

/// Fills every ghost face of component `a` of the refined level (the whole padded shell outside
/// its box) from the parent's `uc`; the first layer of a component along the box faces it is
/// parallel to takes the quadratic through the two fine faces inside and the parent's value
/// outside (at h_c/2 from the face), as the pressure's ghosts do.
pub fn fill_ghost_faces<const D: usize>(
    gf: &Grid<D>,
    uf: &mut [f64],
    a: usize,
    gc: &Grid<D>,
    uc: &[f64],
) {
    // The shell as slabs: direction d's two slabs span the owned range along the directions
    // before d and the whole padded extent along those after it, so every ghost face is visited
    // once.
    for d in 0..D {
        let (first, top) = owned_range(gf, a, d);
        for (from, to) in [(0, first), (top, gf.padded[d])] {
            let mut lo = [0; D];
            let mut hi = gf.padded;
            for t in 0..d {
                (lo[t], hi[t]) = owned_range(gf, a, t);
            }
            (lo[d], hi[d]) = (from, to);
            gf.for_range(lo, hi, |i, p| uf[i] = interpolate(gc, uc, a, gf.face(a, p)));
        }
    }
    for d in (0..D).filter(|&d| d != a) {
        let s = gf.stride[d];
        for side in 0..2 {
            let (mut lo, mut hi) = gf.interior();
            hi[a] += 1;
            let layer = if side == 0 {
                GHOST - 1
            } else {
                gf.n[d] + GHOST
            };
            lo[d] = layer;
            hi[d] = layer + 1;
            gf.for_range(lo, hi, |i, p| {
                let (near, far) = if side == 0 {
                    (i + s, i + 2 * s)
                } else {
                    (i - s, i - 2 * s)
                };
                let mut x = gf.face(a, p);
                x[d] += if side == 0 { -0.5 } else { 0.5 } * gf.h;
                let outside = interpolate(gc, uc, a, x);
                uf[i] = 8.0 / 15.0 * outside + 2.0 / 3.0 * uf[near] - 0.2 * uf[far];
            });
        }
    }
}

/// Calls `f(flat index)` for every normal face of component `a` on the refined level's box (both
/// ends along `a`).
pub fn for_box_faces<const D: usize>(gf: &Grid<D>, a: usize, mut f: impl FnMut(usize)) {
    for layer in [GHOST, gf.n[a] + GHOST] {
        let (mut lo, mut hi) = gf.interior();
        lo[a] = layer;
        hi[a] = layer + 1;
        gf.for_range(lo, hi, |i, _| f(i));
    }
}

/// `uc = mean of the fine faces` on every parent face of component `a` the box covers or bounds:
/// each parent face holds 2^(D−1) fine faces of the same plane.
pub fn restrict_faces<const D: usize>(
    gf: &Grid<D>,
    uf: &[f64],
    a: usize,
    gc: &Grid<D>,
    uc: &mut [f64],
    pl: &Placement<D>,
) {
    let lo: [usize; D] = std::array::from_fn(|d| pl.lo[d] + GHOST);
    let hi: [usize; D] =
        std::array::from_fn(|d| pl.lo[d] + pl.size[d] + GHOST + usize::from(d == a));
    let scale = 1.0 / (1usize << (D - 1)) as f64;
    gc.for_range(lo, hi, |i, p| {
        let first: [usize; D] = std::array::from_fn(|d| 2 * (p[d] - GHOST - pl.lo[d]) + GHOST);
        let mut sum = 0.0;
        for corner in 0..1usize << D {
            if corner >> a & 1 == 1 {
                continue;
            }
            let q: [usize; D] = std::array::from_fn(|d| first[d] + (corner >> d & 1));
            sum += uf[gf.flat(q)];
        }
        uc[i] = scale * sum;
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::refine::hierarchy::Hierarchy;

    fn quadratic(a: usize, x: [f64; 3]) -> f64 {
        1.0 + a as f64 + 0.3 * x[0] - 0.7 * x[1] + 0.2 * x[2] + 0.5 * x[0] * x[1]
            - 0.4 * x[2] * x[2]
            + 0.1 * x[1] * x[2]
    }

    #[test]
    fn ghost_faces_and_interpolated_box_faces_are_exact_for_quadratics_and_restriction_keeps_linear_fields()
     {
        let base = Grid::<3>::new([12, 10, 11], 0.1, [0.3, -0.2, 0.1]).unwrap();
        let h = Hierarchy::new(base, &[([3, 2, 4], [8, 7, 9])]).unwrap();
        let (gc, gf, pl) = (h.grid(0), h.grid(1), h.placement(1));
        for a in 0..3 {
            let mut uc = gc.zeros();
            gc.for_range([0; 3], gc.padded, |i, p| {
                uc[i] = quadratic(a, gc.face(a, p))
            });
            let mut uf = vec![f64::NAN; gf.len()];
            fill_ghost_faces(gf, &mut uf, a, gc, &uc);
            for_box_faces(gf, a, |i| {
                uf[i] = interpolate(gc, &uc, a, gf.face(a, gf.unflat(i)));
            });
            let mut worst: f64 = 0.0;
            gf.for_range([0; 3], gf.padded, |i, p| {
                let inside = (0..3).all(|d| p[d] > GHOST && p[d] < gf.n[d] + GHOST)
                    || (0..3).all(|d| p[d] >= GHOST && p[d] < gf.n[d] + GHOST) && p[a] > GHOST;
                if !inside {
                    worst = worst.max((uf[i] - quadratic(a, gf.face(a, p))).abs());
                }
            });
            assert!(worst < 1e-12, "component {a}: {worst}");
            let linear = |x: [f64; 3]| 0.5 - x[0] + 2.0 * x[1] + 0.7 * x[2];
            gf.for_range([0; 3], gf.padded, |i, p| uf[i] = linear(gf.face(a, p)));
            let mut back = gc.zeros();
            restrict_faces(gf, &uf, a, gc, &mut back, pl);
            let mut top = [pl.lo[0], pl.lo[1], pl.lo[2]].map(|c| c + GHOST);
            top[a] += pl.size[a];
            let j = gc.flat(top);
            assert!((back[j] - linear(gc.face(a, top))).abs() < 1e-13);
        }
    }
}
