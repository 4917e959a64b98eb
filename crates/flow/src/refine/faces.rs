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
use std::collections::HashMap;

/// Component `a` of the parent field `uc` (on its faces) at position `x`, by the tensor-product
/// quadratic through the 3^D parent faces nearest to it: exact for quadratic fields.
pub fn interpolate<const D: usize>(gc: &Grid<D>, uc: &[f64], a: usize, x: [f64; D]) -> f64 {
    let (base, weights) = stencil(gc, a, x);
    let mut v = 0.0;
    for k in 0..3usize.pow(D as u32) {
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

/// [`interpolate`]'s stencil at `x`: the flat index of the lowest of the 3^D parent faces and the
/// quadratic's weights along each direction.
fn stencil<const D: usize>(gc: &Grid<D>, a: usize, x: [f64; D]) -> (usize, [[f64; 3]; D]) {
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
    (base, weights)
}

/// [`interpolate`] at fixed positions with its weights computed once: each position keeps its
/// lowest parent face and the index of its 3^D combined weights, which the positions at the same
/// offset from the parent faces share (a handful under a refinement ratio of 2). The values are
/// [`interpolate`]'s to the bit.
pub struct Stencils {
    base: Vec<usize>,
    class: Vec<u32>,
    /// 3^D combined weights per class, in [`interpolate`]'s order.
    weights: Vec<f64>,
    /// Flat offsets of the 3^D parent faces from the lowest.
    offsets: Vec<usize>,
}

impl Stencils {
    /// The stencils of component `a` of the parent `gc` at `positions`.
    pub fn new<const D: usize>(
        gc: &Grid<D>,
        a: usize,
        positions: impl IntoIterator<Item = [f64; D]>,
    ) -> Self {
        let points = 3usize.pow(D as u32);
        let digits = |k: usize| -> [usize; D] {
            let mut rest = k;
            std::array::from_fn(|_| {
                let o = rest % 3;
                rest /= 3;
                o
            })
        };
        let offsets = (0..points)
            .map(|k| (0..D).map(|d| digits(k)[d] * gc.stride[d]).sum())
            .collect();
        let mut classes: HashMap<[[u64; 3]; D], u32> = HashMap::new();
        let (mut base, mut class, mut weights) = (Vec::new(), Vec::new(), Vec::new());
        for x in positions {
            let (b, w) = stencil(gc, a, x);
            let c = *classes
                .entry(w.map(|t| t.map(f64::to_bits)))
                .or_insert_with(|| {
                    let c = (weights.len() / points) as u32;
                    for k in 0..points {
                        let o = digits(k);
                        let mut wk = 1.0;
                        for d in 0..D {
                            wk *= w[d][o[d]];
                        }
                        weights.push(wk);
                    }
                    c
                });
            base.push(b);
            class.push(c);
        }
        Self {
            base,
            class,
            weights,
            offsets,
        }
    }

    /// The interpolated value of the parent field `uc` at position `k`.
    #[inline]
    pub fn value(&self, k: usize, uc: &[f64]) -> f64 {
        let n = self.offsets.len();
        let w = &self.weights[self.class[k] as usize * n..][..n];
        let b = self.base[k];
        let mut v = 0.0;
        for (wk, o) in w.iter().zip(&self.offsets) {
            v += wk * uc[b + o];
        }
        v
    }
}

/// The padded range of the faces of component `a` the refined level owns along `d`: inside its
/// box or on it (normal faces at both ends along `a`).
#[inline]
fn owned_range<const D: usize>(g: &Grid<D>, a: usize, d: usize) -> (usize, usize) {
    (GHOST, g.n[d] + GHOST + usize::from(d == a))
}

/// Calls `f(flat index, padded index)` once for every ghost face of component `a` of the refined
/// level (the whole padded shell outside its box): direction d's two slabs span the owned range
/// along the directions before d and the whole padded extent along those after it.
fn for_shell_faces<const D: usize>(gf: &Grid<D>, a: usize, mut f: impl FnMut(usize, [usize; D])) {
    for d in 0..D {
        let (first, top) = owned_range(gf, a, d);
        for (from, to) in [(0, first), (top, gf.padded[d])] {
            let mut lo = [0; D];
            let mut hi = gf.padded;
            for t in 0..d {
                (lo[t], hi[t]) = owned_range(gf, a, t);
            }
            (lo[d], hi[d]) = (from, to);
            gf.for_range(lo, hi, &mut f);
        }
    }
}

/// Calls `f(flat index, the fine face inside next to it, the one after, the parent position)`
/// for every face of component `a` in the first ghost layer along the box faces it is parallel
/// to: it takes the quadratic through the two fine faces inside and the parent's value at the
/// position (h_c/2 outside the box face).
fn for_first_layer<const D: usize>(
    gf: &Grid<D>,
    a: usize,
    mut f: impl FnMut(usize, usize, usize, [f64; D]),
) {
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
                f(i, near, far, x);
            });
        }
    }
}

/// The first ghost layer's quadratic through the parent's value `outside` (h_c/2 beyond the box
/// face) and the two fine faces inside, `near` and `far` (at h_f/2 and 3h_f/2 inside).
#[inline]
fn first_layer(outside: f64, near: f64, far: f64) -> f64 {
    8.0 / 15.0 * outside + 2.0 / 3.0 * near - 0.2 * far
}

/// Fills every ghost face of component `a` of the refined level (the whole padded shell outside
/// its box) from the parent's `uc`; the first layer of a component along the box faces it is
/// parallel to takes the quadratic through the two fine faces inside and the parent's value
/// outside (at h_c/2 from the face), as the pressure's ghosts do. The reference for
/// [`GhostFaces::fill`].
pub fn fill_ghost_faces<const D: usize>(
    gf: &Grid<D>,
    uf: &mut [f64],
    a: usize,
    gc: &Grid<D>,
    uc: &[f64],
) {
    for_shell_faces(gf, a, |i, p| uf[i] = interpolate(gc, uc, a, gf.face(a, p)));
    for_first_layer(gf, a, |i, near, far, x| {
        uf[i] = first_layer(interpolate(gc, uc, a, x), uf[near], uf[far]);
    });
}

/// [`fill_ghost_faces`] for one refined level's component with the parent stencils of its
/// placement computed once, the same values to the bit: a stage only gathers.
pub struct GhostFaces {
    shell: Vec<usize>,
    shell_stencils: Stencils,
    layer: Vec<[usize; 3]>,
    layer_stencils: Stencils,
}

impl GhostFaces {
    /// The ghost faces of component `a` of the refined level `gf` in its parent `gc`.
    pub fn new<const D: usize>(gf: &Grid<D>, a: usize, gc: &Grid<D>) -> Self {
        let mut shell = Vec::new();
        let mut at = Vec::new();
        for_shell_faces(gf, a, |i, p| {
            shell.push(i);
            at.push(gf.face(a, p));
        });
        let shell_stencils = Stencils::new(gc, a, at.drain(..));
        let mut layer = Vec::new();
        for_first_layer(gf, a, |i, near, far, x| {
            layer.push([i, near, far]);
            at.push(x);
        });
        Self {
            shell,
            shell_stencils,
            layer,
            layer_stencils: Stencils::new(gc, a, at),
        }
    }

    /// Fills the ghost faces of the fine component `uf` from the parent's `uc`.
    pub fn fill(&self, uf: &mut [f64], uc: &[f64]) {
        for (k, &i) in self.shell.iter().enumerate() {
            uf[i] = self.shell_stencils.value(k, uc);
        }
        for (k, &[i, near, far]) in self.layer.iter().enumerate() {
            uf[i] = first_layer(self.layer_stencils.value(k, uc), uf[near], uf[far]);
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

    fn ghost_tables_match_the_reference<const D: usize>(
        base: Grid<D>,
        boxes: &[([usize; D], [usize; D])],
    ) {
        let h = Hierarchy::new(base, boxes).unwrap();
        for l in 1..h.levels() {
            let (gc, gf) = (h.grid(l - 1), h.grid(l));
            for a in 0..D {
                let mut uc = gc.zeros();
                gc.for_range([0; D], gc.padded, |i, p| {
                    let x = gc.face(a, p);
                    uc[i] = (3.0 * x[0]).sin() + (x.iter().sum::<f64>() * 1.7).cos() + a as f64;
                });
                let mut reference = vec![0.0; gf.len()];
                gf.for_range([0; D], gf.padded, |i, _| reference[i] = (i as f64).sqrt());
                let mut fast = reference.clone();
                fill_ghost_faces(gf, &mut reference, a, gc, &uc);
                GhostFaces::new(gf, a, gc).fill(&mut fast, &uc);
                let same = reference
                    .iter()
                    .zip(&fast)
                    .all(|(r, f)| r.to_bits() == f.to_bits());
                assert!(same, "level {l}, component {a}");
                let box_faces: Vec<[f64; D]> = {
                    let mut v = Vec::new();
                    for_box_faces(gf, a, |i| v.push(gf.face(a, gf.unflat(i))));
                    v
                };
                let table = Stencils::new(gc, a, box_faces.iter().copied());
                for (k, x) in box_faces.iter().enumerate() {
                    assert_eq!(
                        table.value(k, &uc).to_bits(),
                        interpolate(gc, &uc, a, *x).to_bits()
                    );
                }
            }
        }
    }

    #[test]
    fn the_precomputed_ghost_and_box_stencils_give_the_reference_interpolation_to_the_bit() {
        let base = Grid::<2>::new([20, 16], 0.1, [-0.3, 0.2]).unwrap();
        ghost_tables_match_the_reference(base, &[([4, 3], [15, 12]), ([3, 3], [18, 14])]);
        let base = Grid::<3>::new([12, 10, 11], 0.1, [0.3, -0.2, 0.1]).unwrap();
        ghost_tables_match_the_reference(base, &[([3, 2, 4], [8, 7, 9])]);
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
