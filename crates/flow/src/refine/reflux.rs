//! Refluxing of tangential momentum: the parent's control volumes just outside a refined box take
//! the fine fluxes through the part of their face that lies on the box instead of their own, so
//! each flux through the interface is counted once with each sign.
//!
//! Without it the two levels disagree on the viscous flux through the interface by O(h) (the parent
//! reads the covered faces' means as point values), a mismatch that acts as a source on the
//! interface and leaves a first-order error in the velocity along it.
//!
//! The parent control volume of a face of component `a` outside the box face normal to `d ≠ a`
//! spans one parent cell across `d` and along the other directions, and runs from cell centre to
//! cell centre along `a`. Its face on the box holds, along `a`, the whole fine control-volume face
//! of the fine face it coincides with and half of each neighbour's (quarters of h_f/2 each: the
//! fine faces −1, 0, 0, +1), and along the other directions two fine faces. Quarters that lie
//! beyond the box's ends along `a` keep the parent's own flux.

use crate::grid::{GHOST, Grid};
use crate::momentum::face_flux;
use crate::refine::hierarchy::Placement;

/// Calls `f(a, parent flat index, rate)` for every parent face of component `a` outside a face of
/// the box (normal to another direction) with the change of its momentum rate (velocity per
/// time) that replacing its flux through the box by the fine fluxes makes, for the fields `uc`
/// (parent) and `uf` (fine, ghost faces filled) and viscosity `nu`.
pub fn tangential<const D: usize>(
    gf: &Grid<D>,
    uf: &[Vec<f64>; D],
    gc: &Grid<D>,
    uc: &[Vec<f64>; D],
    pl: &Placement<D>,
    nu: f64,
    mut f: impl FnMut(usize, usize, f64),
) {
    let (nu_f, nu_c) = (nu / gf.h, nu / gc.h);
    for d in 0..D {
        for a in (0..D).filter(|&a| a != d) {
            for side in 0..2 {
                let mut lo: [usize; D] = std::array::from_fn(|t| pl.lo[t] + GHOST);
                let mut hi: [usize; D] =
                    std::array::from_fn(|t| pl.lo[t] + pl.size[t] + GHOST + usize::from(t == a));
                let layer = if side == 0 {
                    pl.lo[d] - 1 + GHOST
                } else {
                    pl.lo[d] + pl.size[d] + GHOST
                };
                (lo[d], hi[d]) = (layer, layer + 1);
                let (sc, sf) = (gc.stride[d], gf.stride[d]);
                gc.for_range(lo, hi, |i, p| {
                    // The parent's flux through its face on the box: its high face on the low
                    // side, its low face on the high side.
                    let j = if side == 0 { i + sc } else { i };
                    let own = face_flux(&uc[a], &uc[d], j, gc.stride[a], sc, nu_c);
                    // The fine faces on the box plane: the first layer's low faces, or the last
                    // layer's high faces.
                    let mut q: [usize; D] =
                        std::array::from_fn(|t| 2 * (p[t] - GHOST - pl.lo[t]) + GHOST);
                    q[d] = if side == 0 { GHOST } else { gf.n[d] + GHOST };
                    let fine = |k: isize| {
                        let mut sum = 0.0;
                        let mut count = 0.0;
                        for corner in 0..1usize << D {
                            if (0..D).any(|t| (t == a || t == d) && corner >> t & 1 == 1) {
                                continue;
                            }
                            let r: [usize; D] = std::array::from_fn(|t| q[t] + (corner >> t & 1));
                            let jf = gf.flat(r).wrapping_add_signed(k * gf.stride[a] as isize);
                            sum += face_flux(&uf[a], &uf[d], jf, gf.stride[a], sf, nu_f);
                            count += 1.0;
                        }
                        sum / count
                    };
                    let first = p[a] == pl.lo[a] + GHOST;
                    let last = p[a] == pl.lo[a] + pl.size[a] + GHOST;
                    let mut change = 0.0;
                    for (quarter, k) in [(0, -1), (1, 0), (2, 0), (3, 1)] {
                        let outside = (first && quarter < 2) || (last && quarter >= 2);
                        if !outside {
                            change += 0.25 * (fine(k) - own);
                        }
                    }
                    // A low-face flux enters the control volume, a high-face flux leaves it.
                    let sign = if side == 0 { -1.0 } else { 1.0 };
                    f(a, i, sign * change / gc.h);
                });
            }
        }
    }
}
