//! The steps a flow on a composite grid takes between the momentum kernels of its levels, each a
//! function of the hierarchy and the per-level fields (`u[l]`: the face velocities of level `l`,
//! padded layout), used by [`crate::Simulation`] once per stage:
//! - the parent faces just outside every box are corrected for the fine fluxes through it
//!   ([`reflux`], [`crate::refine::reflux::tangential`]);
//! - the normal faces on every box advance by the parent's interpolated change over the stage
//!   ([`box_values`], [`advance_box_faces`]);
//! - the parent faces under and on every box take the means of the fine faces and every refined
//!   level's ghost faces are interpolated from its parent ([`restrict_velocity`],
//!   [`fill_ghost_velocity`]).
//!
//! The box faces are state of the fine level: replacing them by the parent's interpolated values
//! every stage would add the parent's discretisation error once per step (first order overall);
//! adding the parent's change adds it once per unit of time (docs/METHOD.md, "Refinement").

use crate::refine::faces::{GhostFaces, Stencils, for_box_faces, restrict_faces};
use crate::refine::hierarchy::Hierarchy;
use crate::refine::reflux;

/// Face velocities of every level, coarsest first.
pub(crate) type LevelVelocity<const D: usize> = Vec<[Vec<f64>; D]>;

/// Adds `dt` times the reflux correction of every box to the parent faces just outside it in `to`,
/// for the rates of the stage formed from `from`.
pub(crate) fn reflux<const D: usize>(
    h: &Hierarchy<D>,
    nu: f64,
    dt: f64,
    from: &[[Vec<f64>; D]],
    to: &mut [[Vec<f64>; D]],
) {
    for l in 1..h.levels() {
        let target = &mut to[l - 1];
        reflux::tangential(
            h.grid(l),
            &from[l],
            h.grid(l - 1),
            &from[l - 1],
            h.placement(l),
            nu,
            |a, i, rate| target[a][i] += dt * rate,
        );
    }
}

/// The parent stencils of every refined level's ghost faces and of the normal faces on its box
/// (index `l − 1` for level `l`), computed once for a placement of the boxes.
pub(crate) struct Transfers<const D: usize> {
    ghosts: Vec<[GhostFaces; D]>,
    boxes: Vec<[Stencils; D]>,
}

impl<const D: usize> Transfers<D> {
    /// The stencils of the levels of `h`.
    pub(crate) fn new(h: &Hierarchy<D>) -> Self {
        let ghosts = (1..h.levels())
            .map(|l| std::array::from_fn(|a| GhostFaces::new(h.grid(l), a, h.grid(l - 1))))
            .collect();
        let boxes = (1..h.levels())
            .map(|l| {
                let g = h.grid(l);
                std::array::from_fn(|a| {
                    let mut at = Vec::new();
                    for_box_faces(g, a, |i| at.push(g.face(a, g.unflat(i))));
                    Stencils::new(h.grid(l - 1), a, at)
                })
            })
            .collect();
        Self { ghosts, boxes }
    }
}

/// The parent field of level `l` interpolated to every normal face on its box, components in
/// turn, faces in the order of [`for_box_faces`].
pub(crate) fn box_values<const D: usize>(
    h: &Hierarchy<D>,
    t: &Transfers<D>,
    l: usize,
    parent: &[Vec<f64>; D],
) -> Vec<f64> {
    let g = h.grid(l);
    let mut out = Vec::new();
    for a in 0..D {
        let stencils = &t.boxes[l - 1][a];
        let mut k = 0;
        for_box_faces(g, a, |_| {
            out.push(stencils.value(k, &parent[a]));
            k += 1;
        });
    }
    out
}

/// [`box_values`] of every refined level (index `l − 1` for level `l`) for the fields `u`.
pub(crate) fn all_box_values<const D: usize>(
    h: &Hierarchy<D>,
    t: &Transfers<D>,
    u: &[[Vec<f64>; D]],
) -> Vec<Vec<f64>> {
    (1..h.levels())
        .map(|l| box_values(h, t, l, &u[l - 1]))
        .collect()
}

/// The box faces of every refined level after a stage (coarsest first): their value at the
/// step's start (`first`, or `u` itself where `None`) plus the parent's change over the stage,
/// interpolated (`start`: [`all_box_values`] at the step's start).
pub(crate) fn advance_box_faces<const D: usize>(
    h: &Hierarchy<D>,
    t: &Transfers<D>,
    start: &[Vec<f64>],
    first: Option<&[[Vec<f64>; D]]>,
    u: &mut [[Vec<f64>; D]],
) {
    for l in 1..h.levels() {
        let now = box_values(h, t, l, &u[l - 1]);
        let mut k = 0;
        let g = h.grid(l);
        for a in 0..D {
            for_box_faces(g, a, |i| {
                let base = first.map_or(u[l][a][i], |f| f[l][a][i]);
                u[l][a][i] = base + now[k] - start[l - 1][k];
                k += 1;
            });
        }
    }
}

/// Sets every parent face under or on a box to the mean of the fine faces it holds, finest first.
pub(crate) fn restrict_velocity<const D: usize>(h: &Hierarchy<D>, u: &mut [[Vec<f64>; D]]) {
    for l in (1..h.levels()).rev() {
        let (parents, rest) = u.split_at_mut(l);
        for a in 0..D {
            restrict_faces(
                h.grid(l),
                &rest[0][a],
                a,
                h.grid(l - 1),
                &mut parents[l - 1][a],
                h.placement(l),
            );
        }
    }
}

/// Fills every refined level's ghost faces from its parent, coarsest first (the base level's
/// sides must be filled already).
pub(crate) fn fill_ghost_velocity<const D: usize>(t: &Transfers<D>, u: &mut [[Vec<f64>; D]]) {
    for (l, ghosts) in t.ghosts.iter().enumerate().map(|(k, g)| (k + 1, g)) {
        let (parents, rest) = u.split_at_mut(l);
        for (a, faces) in ghosts.iter().enumerate() {
            faces.fill(&mut rest[0][a], &parents[l - 1][a]);
        }
    }
}

/// The largest divergence `|∇·u|` (1/time) over the composite cells (those no finer level covers).
pub(crate) fn max_divergence<const D: usize>(h: &Hierarchy<D>, u: &[[Vec<f64>; D]]) -> f64 {
    let mut worst: f64 = 0.0;
    for (l, ul) in u.iter().enumerate() {
        let g = h.grid(l);
        let (lo, hi) = g.interior();
        g.for_range(lo, hi, |i, p| {
            if !h.covered(l, p) {
                let mut div = 0.0;
                for (d, ud) in ul.iter().enumerate() {
                    div += ud[i + g.stride[d]] - ud[i];
                }
                worst = worst.max(div.abs() / g.h);
            }
        });
    }
    worst
}
