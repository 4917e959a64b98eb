//! Explicit momentum right-hand side: conservative convection with a bounded QUICK face value, and
//! viscous diffusion, on the staggered grid (one formula for every component and direction).

use crate::boundary::Boundaries;
use crate::grid::{GHOST, Grid};
use crate::kernels::par_plane_blocks;

/// Median of three numbers.
#[inline(always)]
fn median(a: f64, b: f64, c: f64) -> f64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let m = if hi < c { hi } else { c };
    if lo > m { lo } else { m }
}

/// Face value from the upwind cell `c`, downwind cell `d` and far-upwind cell `u`: QUICK
/// `(6c + 3d − u)/8`, bounded in the normalised-variable sense to `[c, min(d, 3c − 2u)]` (SMART-like),
/// and first-order upwind where `c` is a local extremum.
#[inline(always)]
pub fn bounded_quick(u: f64, c: f64, d: f64) -> f64 {
    let quick = 0.125 * (6.0 * c + 3.0 * d - u);
    median(c, quick, median(c, d, 3.0 * c - 2.0 * u))
}

/// Faces of component `a` whose velocity the momentum equation advances: interior faces, without
/// the normal boundary faces of non-periodic sides (those carry boundary data).
pub fn update_range<const D: usize>(
    grid: &Grid<D>,
    bc: &Boundaries<D>,
    a: usize,
) -> ([usize; D], [usize; D]) {
    let (mut lo, hi) = grid.interior();
    if !bc.is_periodic(a) {
        lo[a] = GHOST + 1;
    }
    (lo, hi)
}

/// Planes of the outermost direction per task of [`rhs`]: within a block, each face flux is computed
/// once and carried to the neighbouring cell; the block boundaries compute it twice.
const PLANES_PER_BLOCK: usize = 8;

/// Convective-plus-viscous fluxes of component `a` through the low faces (in direction `b`) of the
/// control volumes of faces `j0..j0 + out.len()` (consecutive along direction 0):
/// `u_b φ − ν ∂u_a/∂x_b`, times `h` (so differences need no `1/h`).
///
/// Both upwind face values are formed and the one the face velocity picks is kept: a select of
/// computed values, so the loop vectorises.
#[inline(always)]
fn flux_row(ua: &[f64], ub: &[f64], j0: usize, sa: usize, sb: usize, nu_h: f64, out: &mut [f64]) {
    let n = out.len();
    let vel_lo = &ub[j0 - sa..j0 - sa + n];
    let vel_hi = &ub[j0..j0 + n];
    let far_lo = &ua[j0 - 2 * sb..j0 - 2 * sb + n];
    let lo = &ua[j0 - sb..j0 - sb + n];
    let hi = &ua[j0..j0 + n];
    let far_hi = &ua[j0 + sb..j0 + sb + n];
    for k in 0..n {
        let vel = 0.5 * (vel_lo[k] + vel_hi[k]);
        let (l, h) = (lo[k], hi[k]);
        let forward = bounded_quick(far_lo[k], l, h);
        let backward = bounded_quick(far_hi[k], h, l);
        let face = if vel > 0.0 { forward } else { backward };
        out[k] = vel * face - nu_h * (h - l);
    }
}

/// `r_a = −∇·(u u_a) + ν ∇² u_a` on the update range of every component (kinematic, per unit mass).
///
/// Every face flux is evaluated once per block of planes and carried along the row (direction 0),
/// to the next row (the directions in between) and to the next plane (the outermost direction).
pub fn rhs<const D: usize>(
    grid: &Grid<D>,
    bc: &Boundaries<D>,
    nu: f64,
    u: &[Vec<f64>; D],
    r: &mut [Vec<f64>; D],
) {
    let inv_h = 1.0 / grid.h;
    let nu_h = nu * inv_h;
    let wide = wide_vectors();
    for (a, ra) in r.iter_mut().enumerate() {
        let (lo, hi) = update_range(grid, bc, a);
        par_plane_blocks(grid, ra, lo, hi, PLANES_PER_BLOCK, |blo, bhi, chunk, base| {
            let block = Block { g: grid, u, a, lo: blo, hi: bhi, nu_h, inv_h };
            #[cfg(target_arch = "x86_64")]
            if wide {
                // SAFETY: `wide` says this processor has AVX2.
                unsafe { block.run_avx2(chunk, base) };
                return;
            }
            let _ = wide;
            block.run(chunk, base);
        });
    }
}

/// Whether the processor runs the wide-vector versions of the kernels (AVX2 on x86-64). The
/// arithmetic is the same operation by operation (no fused multiply–add), so results are identical
/// either way.
fn wide_vectors() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// One block of planes of one component of [`rhs`].
struct Block<'a, const D: usize> {
    g: &'a Grid<D>,
    u: &'a [Vec<f64>; D],
    a: usize,
    lo: [usize; D],
    hi: [usize; D],
    nu_h: f64,
    inv_h: f64,
}

impl<const D: usize> Block<'_, D> {
    /// [`Block::run`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, chunk: &mut [f64], base: usize) {
        self.run(chunk, base);
    }

    /// Writes the right-hand side of the block's box into `chunk` (which starts at flat index
    /// `base`). `cache[b]` holds, for every row position in the directions between 1 and `b`, the
    /// flux through the low `b`-face of the current row: the high face of the row before it.
    #[inline(always)]
    fn run(&self, chunk: &mut [f64], base: usize) {
        let (g, u, lo, hi) = (self.g, self.u, self.lo, self.hi);
        let len = hi[0] - lo[0];
        let (ua, sa) = (&u[self.a][..], g.stride[self.a]);
        let mut rows_below = 1;
        let mut cache: [Vec<f64>; D] = std::array::from_fn(|b| {
            if b == 0 {
                return Vec::new();
            }
            let size = rows_below * len;
            rows_below *= hi[b] - lo[b];
            vec![0.0; size]
        });
        let mut along = vec![0.0; len + 1];
        let mut high = vec![0.0; len];
        let mut p = lo;
        loop {
            let start = g.flat(p);
            let row = &mut chunk[start - base..start - base + len];
            flux_row(ua, &u[0], start, sa, 1, self.nu_h, &mut along);
            for (k, v) in row.iter_mut().enumerate() {
                *v = along[k] - along[k + 1];
            }
            let (mut slot, mut slots) = (0, 1);
            for b in 1..D {
                let sb = g.stride[b];
                let low = &mut cache[b][slot * len..(slot + 1) * len];
                if p[b] == lo[b] {
                    flux_row(ua, &u[b], start, sa, sb, self.nu_h, low);
                }
                flux_row(ua, &u[b], start + sb, sa, sb, self.nu_h, &mut high);
                for (k, v) in row.iter_mut().enumerate() {
                    *v += low[k] - high[k];
                }
                low.copy_from_slice(&high);
                slot += (p[b] - lo[b]) * slots;
                slots *= hi[b] - lo[b];
            }
            for v in row.iter_mut() {
                *v *= self.inv_h;
            }
            // Next row: the odometer over directions 1..D.
            let mut d = 1;
            loop {
                if d == D {
                    return;
                }
                p[d] += 1;
                if p[d] < hi[d] {
                    break;
                }
                p[d] = lo[d];
                d += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounded_quick_is_quick_on_smooth_monotone_data_and_upwind_at_extrema() {
        // Linear data: QUICK is exact (the face value is the midpoint).
        assert!((bounded_quick(0.0, 1.0, 2.0) - 1.5).abs() < 1e-15);
        // Extremum at c: first-order upwind.
        assert_eq!(bounded_quick(0.0, 1.0, 0.5), 1.0);
        // Never outside the range of c and d on monotone data.
        let v = bounded_quick(0.0, 0.01, 1.0);
        assert!((0.01..=1.0).contains(&v));
    }
}
