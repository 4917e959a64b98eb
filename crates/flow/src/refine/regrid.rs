//! Moving the refined boxes: the fields of one hierarchy carried onto another on the same base
//! level (regridding), level by level, coarsest first.
//!
//! A cell or face the old box of its level held keeps its value; a pressure cell it did not hold
//! takes its parent cell's value (the pressure is only the next solve's first guess). The
//! velocity of a parent cell the old box did not cover is prolonged so that the parent's mass and
//! momentum stay where they were and no divergence appears:
//! - a fine face on a parent face takes the tensor-product quadratic through the parent faces
//!   around it (`faces::interpolate`), less the mean of that interpolation over the parent face's
//!   fine faces plus the parent face's value, so the fine faces' mean is the parent's own (a face
//!   on the old box's side keeps its fine value, whose mean the parent already holds);
//! - the fine faces inside the parent cell start from the same quadratic and are then corrected by
//!   the least change that gives each of its 2^D fine cells an equal share of the parent cell's
//!   net outflow: a discrete projection within the cell, whose Laplacian (that of the 2×…×2 cube
//!   of cells) Walsh functions diagonalise.
//!
//! Restriction then hands every parent level back its own field (to round-off), so the base
//! level's mass and momentum are unchanged by a regrid, and a divergence-free field stays
//! divergence-free. Where a box leaves, its parent keeps the means of the fine faces it had (the
//! levels are synchronised after every step).

use crate::grid::{GHOST, Grid};
use crate::refine::faces::interpolate;
use crate::refine::hierarchy::Hierarchy;
use crate::refine::levels::LevelVelocity;

/// The padded index in a level whose first interior cell is at `offset` (its own cells from the
/// domain's origin) of the global index `k`, if it lies in `0..n + extra` (`extra[d]`: 1 along a
/// face component's normal, where the level owns both end faces).
fn local<const D: usize>(
    g: &Grid<D>,
    offset: [usize; D],
    k: [usize; D],
    extra: [usize; D],
) -> Option<[usize; D]> {
    let mut p = [0; D];
    for d in 0..D {
        let q = k[d].checked_sub(offset[d])?;
        if q >= g.n[d] + extra[d] {
            return None;
        }
        p[d] = q + GHOST;
    }
    Some(p)
}

/// Velocity `u` of `old` carried onto `new` (same base grid, same number of levels); ghost faces
/// are left at zero for the caller to synchronise.
pub(crate) fn velocity<const D: usize>(
    old: &Hierarchy<D>,
    new: &Hierarchy<D>,
    u: &LevelVelocity<D>,
) -> LevelVelocity<D> {
    let mut out: LevelVelocity<D> = vec![u[0].clone()];
    for l in 1..new.levels() {
        let level = prolong_level(old, new, l, &u[l], &out[l - 1]);
        out.push(level);
    }
    out
}

/// Level `l` of `new`: the old level's faces `ul` where its box held them, the rest prolonged from
/// the new parent level's `uc` (see the module's notes).
fn prolong_level<const D: usize>(
    old: &Hierarchy<D>,
    new: &Hierarchy<D>,
    l: usize,
    ul: &[Vec<f64>; D],
    uc: &[Vec<f64>; D],
) -> [Vec<f64>; D] {
    let (g, was, gc) = (new.grid(l), old.grid(l), new.grid(l - 1));
    let (at, before, parent_at) = (new.offset(l), old.offset(l), new.offset(l - 1));
    let global = |p: [usize; D]| -> [usize; D] { std::array::from_fn(|d| at[d] + p[d] - GHOST) };
    let mut v: [Vec<f64>; D] = std::array::from_fn(|_| g.zeros());
    // Faces the old box held, and the new faces on parent faces.
    for a in 0..D {
        let normal: [usize; D] = std::array::from_fn(|d| usize::from(d == a));
        let (lo, mut hi) = g.interior();
        hi[a] += 1;
        g.for_range(lo, hi, |i, p| {
            let k = global(p);
            if let Some(q) = local(was, before, k, normal) {
                v[a][i] = ul[a][was.flat(q)];
            } else if k[a] % 2 == 0 {
                let c: [usize; D] = std::array::from_fn(|d| k[d] / 2 - parent_at[d] + GHOST);
                let face = |p: [usize; D]| interpolate(gc, &uc[a], a, g.face(a, p));
                // The fine faces on the same parent face: p's transverse indices rounded down to
                // even, then each transverse offset 0 or 1.
                let first: [usize; D] =
                    std::array::from_fn(|d| if d == a { p[d] } else { p[d] - (k[d] % 2) });
                let siblings = 1usize << (D - 1);
                let mut mean = 0.0;
                for corner in 0..1usize << D {
                    if corner >> a & 1 == 0 {
                        mean += face(std::array::from_fn(|d| first[d] + (corner >> d & 1)));
                    }
                }
                mean /= siblings as f64;
                v[a][i] = face(p) - mean + uc[a][gc.flat(c)];
            }
        });
    }
    // Every parent cell under the new box that the old box did not cover: its inner faces.
    let pl = new.placement(l);
    let (lo, hi): ([usize; D], [usize; D]) = (
        std::array::from_fn(|d| pl.lo[d] + GHOST),
        std::array::from_fn(|d| pl.lo[d] + pl.size[d] + GHOST),
    );
    gc.for_range(lo, hi, |_, pc| {
        // The parent cell's first fine cell, padded in the new level.
        let first: [usize; D] = std::array::from_fn(|d| 2 * (pc[d] - GHOST - pl.lo[d]) + GHOST);
        if local(was, before, global(first), [0; D]).is_some() {
            return;
        }
        project_inner_faces(g, gc, uc, first, &mut v);
    });
    v
}

/// Sets the inner faces of the parent cell whose first fine cell is `first` (padded): the
/// quadratic from `uc`, then the least change that leaves each of its 2^D fine cells 1/2^D of the
/// cell's net outflow through the fine faces on its sides (already set in `v`).
fn project_inner_faces<const D: usize>(
    g: &Grid<D>,
    gc: &Grid<D>,
    uc: &[Vec<f64>; D],
    first: [usize; D],
    v: &mut [Vec<f64>; D],
) {
    let cells = 1usize << D;
    let cell = |c: usize| -> [usize; D] { std::array::from_fn(|d| first[d] + (c >> d & 1)) };
    // Inner faces: component a between the cells with bit a clear and set.
    for a in 0..D {
        for c in (0..cells).filter(|c| c >> a & 1 == 1) {
            let p = cell(c);
            v[a][g.flat(p)] = interpolate(gc, &uc[a], a, g.face(a, p));
        }
    }
    let outflow = |c: usize, v: &[Vec<f64>; D]| -> f64 {
        let i = g.flat(cell(c));
        (0..D).map(|a| v[a][i + g.stride[a]] - v[a][i]).sum()
    };
    let net: f64 = (0..cells).map(|c| outflow(c, v)).sum::<f64>() / cells as f64;
    let b: Vec<f64> = (0..cells).map(|c| outflow(c, v) - net).collect();
    // ψ = −L⁺ b: L χ_S = 2|S| χ_S for the Walsh function χ_S(c) = (−1)^|S ∧ c|.
    let mut psi = vec![0.0; cells];
    for set in 1..cells {
        let chi = |c: usize| {
            if (set & c).count_ones().is_multiple_of(2) {
                1.0
            } else {
                -1.0
            }
        };
        let weight: f64 = (0..cells).map(|c| chi(c) * b[c]).sum::<f64>()
            / (cells as f64 * 2.0 * set.count_ones() as f64);
        for (c, value) in psi.iter_mut().enumerate() {
            *value -= weight * chi(c);
        }
    }
    // The face between cells c (low) and c + 2^a (high) changes by ψ(low) − ψ(high).
    for a in 0..D {
        for c in (0..cells).filter(|c| c >> a & 1 == 1) {
            let low = c - (1 << a);
            v[a][g.flat(cell(c))] += psi[low] - psi[c];
        }
    }
}

/// Pressure (or any cell-centred field) `p` of `old` carried onto `new`; ghost cells are left at
/// zero.
pub(crate) fn cells<const D: usize>(
    old: &Hierarchy<D>,
    new: &Hierarchy<D>,
    p: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    let mut out = vec![p[0].clone()];
    for l in 1..new.levels() {
        let (g, was) = (new.grid(l), old.grid(l));
        let (at, before, parent_at) = (new.offset(l), old.offset(l), new.offset(l - 1));
        let gc = new.grid(l - 1);
        let mut v = g.zeros();
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, q| {
            let k: [usize; D] = std::array::from_fn(|d| at[d] + q[d] - GHOST);
            v[i] = match local(was, before, k, [0; D]) {
                Some(r) => p[l][was.flat(r)],
                None => {
                    out[l - 1][gc.flat(std::array::from_fn(|d| k[d] / 2 - parent_at[d] + GHOST))]
                }
            };
        });
        out.push(v);
    }
    out
}
