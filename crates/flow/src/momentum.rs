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

/// Rows (direction 1) per strip of a block in 3D: a block is swept strip by strip, each strip
/// through all its planes, so the planes every component reads stay in the core's cache. The
/// first row of a strip computes its low faces' fluxes again.
const ROWS_PER_STRIP: usize = 32;

/// The flux of [`flux_row`] through one face from its transporting velocities `vel_lo` and
/// `vel_hi` and the four cells of component `a` across it, `far_lo, lo | hi, far_hi`.
///
/// Both upwind face values are formed and the one the face velocity picks is kept: a select of
/// computed values, so the loops vectorise.
#[inline(always)]
fn flux_of(vel_lo: f64, vel_hi: f64, far_lo: f64, lo: f64, hi: f64, far_hi: f64, nu_h: f64) -> f64 {
    let vel = 0.5 * (vel_lo + vel_hi);
    let forward = bounded_quick(far_lo, lo, hi);
    let backward = bounded_quick(far_hi, hi, lo);
    let face = if vel > 0.0 { forward } else { backward };
    vel * face - nu_h * (hi - lo)
}

/// The rows of `ua` and `ub` that the fluxes through faces `j0..j0 + n` read (see [`flux_row`]).
#[inline(always)]
fn flux_inputs<'a>(
    ua: &'a [f64],
    ub: &'a [f64],
    j0: usize,
    sa: usize,
    sb: usize,
    n: usize,
) -> [&'a [f64]; 6] {
    [
        &ub[j0 - sa..j0 - sa + n],
        &ub[j0..j0 + n],
        &ua[j0 - 2 * sb..j0 - 2 * sb + n],
        &ua[j0 - sb..j0 - sb + n],
        &ua[j0..j0 + n],
        &ua[j0 + sb..j0 + sb + n],
    ]
}

/// Convective-plus-viscous fluxes of component `a` through the low faces (in direction `b`) of the
/// control volumes of faces `j0..j0 + out.len()` (consecutive along direction 0):
/// `u_b φ − ν ∂u_a/∂x_b`, times `h` (so differences need no `1/h`).
#[inline(always)]
fn flux_row(ua: &[f64], ub: &[f64], j0: usize, sa: usize, sb: usize, nu_h: f64, out: &mut [f64]) {
    flux_row_from(&flux_inputs(ua, ub, j0, sa, sb, out.len()), nu_h, out);
}

/// [`flux_row`] from its [`flux_inputs`].
#[inline(always)]
fn flux_row_from(inputs: &[&[f64]; 6], nu_h: f64, out: &mut [f64]) {
    let [v0, v1, f0, l, h, f1] = *inputs;
    for k in 0..out.len() {
        out[k] = flux_of(v0[k], v1[k], f0[k], l[k], h[k], f1[k], nu_h);
    }
}

/// The fluxes of [`flux_row`] through the high faces of a row, folded into its sum as they are
/// formed: `row += low − high`, then `low = high` for the next row (the carried low faces).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn carry_flux_row(
    ua: &[f64],
    ub: &[f64],
    j0: usize,
    sa: usize,
    sb: usize,
    nu_h: f64,
    low: &mut [f64],
    row: &mut [f64],
) {
    let n = row.len();
    carry_flux_row_from(
        &flux_inputs(ua, ub, j0, sa, sb, n),
        nu_h,
        &mut low[..n],
        row,
    );
}

/// [`carry_flux_row`] from its [`flux_inputs`] (`low` of the row's length).
#[inline(always)]
fn carry_flux_row_from(inputs: &[&[f64]; 6], nu_h: f64, low: &mut [f64], row: &mut [f64]) {
    let [v0, v1, f0, l, h, f1] = *inputs;
    for k in 0..row.len() {
        let high = flux_of(v0[k], v1[k], f0[k], l[k], h[k], f1[k], nu_h);
        row[k] += low[k] - high;
        low[k] = high;
    }
}

/// [`flux_row`], or [`avx512::flux_row`] where `AVX512` (only inside an AVX-512 function).
#[inline(always)]
fn fluxes<const AVX512: bool>(
    ua: &[f64],
    ub: &[f64],
    j0: usize,
    sa: usize,
    sb: usize,
    nu_h: f64,
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if AVX512 {
        // SAFETY: `AVX512` is set only in `Block::run_avx512`, which runs where AVX-512 was detected.
        unsafe { avx512::flux_row(ua, ub, j0, sa, sb, nu_h, out) };
        return;
    }
    flux_row(ua, ub, j0, sa, sb, nu_h, out);
}

/// [`carry_flux_row`], or [`avx512::carry_flux_row`] where `AVX512` (only inside an AVX-512
/// function).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn carried_fluxes<const AVX512: bool>(
    ua: &[f64],
    ub: &[f64],
    j0: usize,
    sa: usize,
    sb: usize,
    nu_h: f64,
    low: &mut [f64],
    row: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if AVX512 {
        // SAFETY: as in `fluxes`.
        unsafe { avx512::carry_flux_row(ua, ub, j0, sa, sb, nu_h, low, row) };
        return;
    }
    carry_flux_row(ua, ub, j0, sa, sb, nu_h, low, row);
}

/// The row fluxes in AVX-512 instructions, eight faces at a time: the face velocity picks the
/// upwind cells first and one bounded QUICK value is formed from them, where the portable loops
/// form both and pick one (the compiler would turn picked loads into gathers). Each operation is
/// the portable form's (the minimum and maximum instructions return their second operand unless
/// the first compares smaller or larger, as the portable comparisons do), so the bits are the same.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::flux_inputs;
    use std::arch::x86_64::{
        __m512d, _CMP_GT_OQ, _mm512_add_pd, _mm512_cmp_pd_mask, _mm512_loadu_pd,
        _mm512_mask_blend_pd, _mm512_max_pd, _mm512_min_pd, _mm512_mul_pd, _mm512_set1_pd,
        _mm512_setzero_pd, _mm512_storeu_pd, _mm512_sub_pd,
    };

    /// Faces per vector.
    const W: usize = 8;

    /// [`super::median`] lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn median(a: __m512d, b: __m512d, c: __m512d) -> __m512d {
        let lo = _mm512_min_pd(a, b);
        let hi = _mm512_max_pd(b, a);
        _mm512_max_pd(lo, _mm512_min_pd(hi, c))
    }

    /// [`super::bounded_quick`] lane by lane.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn bounded_quick(u: __m512d, c: __m512d, d: __m512d) -> __m512d {
        let sum = _mm512_add_pd(
            _mm512_mul_pd(_mm512_set1_pd(6.0), c),
            _mm512_mul_pd(_mm512_set1_pd(3.0), d),
        );
        let quick = _mm512_mul_pd(_mm512_set1_pd(0.125), _mm512_sub_pd(sum, u));
        let bound = _mm512_sub_pd(
            _mm512_mul_pd(_mm512_set1_pd(3.0), c),
            _mm512_mul_pd(_mm512_set1_pd(2.0), u),
        );
        median(c, quick, median(c, d, bound))
    }

    /// [`super::flux_of`] for the eight faces starting at offset `k` of the inputs.
    #[inline]
    #[target_feature(enable = "avx512f")]
    fn flux(inputs: &[&[f64]; 6], k: usize, nu_h: f64) -> __m512d {
        let load = |s: &[f64]| {
            let s = &s[k..k + W];
            // SAFETY: `s` holds the eight values read.
            unsafe { _mm512_loadu_pd(s.as_ptr()) }
        };
        let [v0, v1, far_lo, lo, hi, far_hi] = inputs.map(load);
        let vel = _mm512_mul_pd(_mm512_set1_pd(0.5), _mm512_add_pd(v0, v1));
        let forward = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(vel, _mm512_setzero_pd());
        let far = _mm512_mask_blend_pd(forward, far_hi, far_lo);
        let up = _mm512_mask_blend_pd(forward, hi, lo);
        let down = _mm512_mask_blend_pd(forward, lo, hi);
        let face = bounded_quick(far, up, down);
        let diffusion = _mm512_mul_pd(_mm512_set1_pd(nu_h), _mm512_sub_pd(hi, lo));
        _mm512_sub_pd(_mm512_mul_pd(vel, face), diffusion)
    }

    /// [`super::flux_row`].
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub(super) fn flux_row(
        ua: &[f64],
        ub: &[f64],
        j0: usize,
        sa: usize,
        sb: usize,
        nu_h: f64,
        out: &mut [f64],
    ) {
        let n = out.len();
        let inputs = flux_inputs(ua, ub, j0, sa, sb, n);
        let whole = n - n % W;
        for k in (0..whole).step_by(W) {
            let f = flux(&inputs, k, nu_h);
            let o = &mut out[k..k + W];
            // SAFETY: `o` holds the eight values written.
            unsafe { _mm512_storeu_pd(o.as_mut_ptr(), f) };
        }
        let tail = flux_inputs(ua, ub, j0 + whole, sa, sb, n - whole);
        super::flux_row_from(&tail, nu_h, &mut out[whole..]);
    }

    /// [`super::carry_flux_row`].
    #[inline]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn carry_flux_row(
        ua: &[f64],
        ub: &[f64],
        j0: usize,
        sa: usize,
        sb: usize,
        nu_h: f64,
        low: &mut [f64],
        row: &mut [f64],
    ) {
        let n = row.len();
        let inputs = flux_inputs(ua, ub, j0, sa, sb, n);
        let whole = n - n % W;
        for k in (0..whole).step_by(W) {
            let high = flux(&inputs, k, nu_h);
            let (l, r) = (&mut low[k..k + W], &mut row[k..k + W]);
            // SAFETY: `l` and `r` hold the eight values read and written.
            unsafe {
                let sum = _mm512_add_pd(
                    _mm512_loadu_pd(r.as_ptr()),
                    _mm512_sub_pd(_mm512_loadu_pd(l.as_ptr()), high),
                );
                _mm512_storeu_pd(r.as_mut_ptr(), sum);
                _mm512_storeu_pd(l.as_mut_ptr(), high);
            }
        }
        let tail = flux_inputs(ua, ub, j0 + whole, sa, sb, n - whole);
        super::carry_flux_row_from(&tail, nu_h, &mut low[whole..n], &mut row[whole..]);
    }
}

/// The flux of [`flux_row`] through one face, the upwind cells chosen by a branch: the plain
/// form, for single faces.
pub(crate) fn face_flux(ua: &[f64], ub: &[f64], j: usize, sa: usize, sb: usize, nu_h: f64) -> f64 {
    let vel = 0.5 * (ub[j - sa] + ub[j]);
    let (lo, hi) = (ua[j - sb], ua[j]);
    let (far, up, down) = if vel > 0.0 {
        (ua[j - 2 * sb], lo, hi)
    } else {
        (ua[j + sb], hi, lo)
    };
    vel * bounded_quick(far, up, down) - nu_h * (hi - lo)
}

/// The rate `r_a` of [`rhs`] at the single face `i` of component `a`, every flux evaluated there:
/// the definition the blocked kernel reproduces to the bit, for the few faces needed one by one.
pub fn rate_at<const D: usize>(
    grid: &Grid<D>,
    nu: f64,
    u: &[Vec<f64>; D],
    a: usize,
    i: usize,
) -> f64 {
    let inv_h = 1.0 / grid.h;
    let nu_h = nu * inv_h;
    let flux =
        |b: usize, j: usize| face_flux(&u[a], &u[b], j, grid.stride[a], grid.stride[b], nu_h);
    let mut s = flux(0, i) - flux(0, i + 1);
    for b in 1..D {
        s += flux(b, i) - flux(b, i + grid.stride[b]);
    }
    s * inv_h
}

/// What [`rhs`] writes at each face it advances.
#[derive(Clone, Copy)]
pub enum Output<'a, const D: usize> {
    /// The rate `r_a` itself (velocity per time).
    Rate,
    /// `base_a + dt r_a`: the velocity after an explicit step of `dt` (time) from `base`, formed as
    /// the rate is written, so a step needs no pass of its own (same bits as forming it afterwards).
    Step {
        /// The field the step starts from.
        base: &'a [Vec<f64>; D],
        /// The step (time).
        dt: f64,
    },
    /// `½(u_a + out_a + dt r_a)`, with `u` the field the rate is formed from and `out` holding
    /// the field the step starts from: Heun's corrector, written over its starting field in the
    /// same pass. Each face of `out` is read only by its own update, so working in place is safe,
    /// and the corrector needs no array of its own.
    AverageInPlace {
        /// The step (time).
        dt: f64,
    },
}

/// `r_a = −∇·(u u_a) + ν ∇² u_a` (kinematic, per unit mass), or the explicit step `output` asks for,
/// on the update range of every component; `out` is left alone elsewhere.
///
/// Every face flux is evaluated once per block of planes (in 3D, per strip of rows of a block) and
/// carried along the row (direction 0), to the next row (the directions in between) and to the
/// next plane (the outermost direction). Within a block the components take turns plane by plane,
/// so the planes of `u` that every component reads come from the cache for all but the first.
pub fn rhs<const D: usize>(
    grid: &Grid<D>,
    bc: &Boundaries<D>,
    nu: f64,
    u: &[Vec<f64>; D],
    output: Output<'_, D>,
    out: &mut [Vec<f64>; D],
) {
    let inv_h = 1.0 / grid.h;
    let nu_h = nu * inv_h;
    let vectors = Vectors::detect();
    let outer = D - 1;
    let plane = grid.stride[outer];
    let outs = out.each_mut().map(|o| &mut o[..]);
    let (first_row, last_row) = (grid.interior().0[1], grid.interior().1[1]);
    let strip = if D > 2 {
        ROWS_PER_STRIP
    } else {
        last_row - first_row
    };
    par_plane_blocks(grid, outs, PLANES_PER_BLOCK, |k0, k1, mut chunks| {
        for r0 in (first_row..last_row).step_by(strip) {
            // Each component's part of the block: its update range, cut to the block's planes and,
            // in 3D, to the strip's rows.
            let mut blocks: [Option<(Block<'_, D>, Carry<D>)>; D] = std::array::from_fn(|a| {
                let (mut lo, mut hi) = update_range(grid, bc, a);
                lo[outer] = lo[outer].max(k0);
                hi[outer] = hi[outer].min(k1);
                if D > 2 {
                    lo[1] = lo[1].max(r0);
                    hi[1] = hi[1].min(r0 + strip);
                }
                if (0..D).any(|d| lo[d] >= hi[d]) {
                    return None;
                }
                let block = Block {
                    g: grid,
                    u,
                    a,
                    lo,
                    hi,
                    nu_h,
                    inv_h,
                    output,
                };
                let carry = Carry::new(&block);
                Some((block, carry))
            });
            for k in k0..k1 {
                for (part, chunk) in blocks.iter_mut().zip(chunks.iter_mut()) {
                    let Some((block, carry)) = part else {
                        continue;
                    };
                    if k < block.lo[outer] || k >= block.hi[outer] {
                        continue;
                    }
                    let base = k0 * plane;
                    match vectors {
                        #[cfg(target_arch = "x86_64")]
                        // SAFETY: detected on this processor.
                        Vectors::Avx512 => unsafe { block.run_avx512(carry, chunk, base, k) },
                        #[cfg(target_arch = "x86_64")]
                        // SAFETY: detected on this processor.
                        Vectors::Avx2 => unsafe { block.run_avx2(carry, chunk, base, k) },
                        Vectors::Baseline => block.run::<false>(carry, chunk, base, k),
                    }
                }
            }
        }
    });
}

/// The widest vector instructions this processor runs, for the kernels compiled more than once.
/// The arithmetic is the same operation by operation in every version (no fused multiply–add), so
/// results are identical whichever runs.
#[derive(Clone, Copy, Debug)]
enum Vectors {
    /// AVX-512 (x86-64).
    #[cfg(target_arch = "x86_64")]
    Avx512,
    /// AVX2 (x86-64).
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// What the build targets.
    Baseline,
}

impl Vectors {
    fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Self::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Self::Avx2;
            }
        }
        Self::Baseline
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
    output: Output<'a, D>,
}

/// The fluxes a [`Block`] carries from one row and plane to the next: `low[b]` holds, for every
/// row position in the directions between 1 and `b`, the flux through the low `b`-face of the
/// current row (the high face of the row before it); `along` and `sum` are row scratch.
struct Carry<const D: usize> {
    low: [Vec<f64>; D],
    along: Vec<f64>,
    sum: Vec<f64>,
}

impl<const D: usize> Carry<D> {
    fn new(block: &Block<'_, D>) -> Self {
        let (lo, hi) = (block.lo, block.hi);
        let len = hi[0] - lo[0];
        let mut rows_below = 1;
        let low = std::array::from_fn(|b| {
            if b == 0 {
                return Vec::new();
            }
            let size = rows_below * len;
            rows_below *= hi[b] - lo[b];
            vec![0.0; size]
        });
        Self {
            low,
            along: vec![0.0; len + 1],
            sum: vec![0.0; len],
        }
    }
}

impl<const D: usize> Block<'_, D> {
    /// [`Block::run`] compiled for AVX-512.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_avx512(&self, carry: &mut Carry<D>, chunk: &mut [f64], base: usize, k: usize) {
        self.run::<true>(carry, chunk, base, k);
    }

    /// [`Block::run`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2(&self, carry: &mut Carry<D>, chunk: &mut [f64], base: usize, k: usize) {
        self.run::<false>(carry, chunk, base, k);
    }

    /// Writes the block's output (the rate or the step) over plane `k` (outermost direction) of
    /// its box into `chunk`, which starts at flat index `base`. The planes of a block go in order,
    /// with the same `carry`. `AVX512` takes the fluxes from [`avx512`]; it is set only inside
    /// [`Block::run_avx512`].
    #[inline(always)]
    fn run<const AVX512: bool>(
        &self,
        carry: &mut Carry<D>,
        chunk: &mut [f64],
        base: usize,
        k: usize,
    ) {
        let (g, u, lo, hi) = (self.g, self.u, self.lo, self.hi);
        let outer = D - 1;
        let len = hi[0] - lo[0];
        let (ua, sa) = (&u[self.a][..], g.stride[self.a]);
        let Carry { low, along, sum } = carry;
        let mut p = lo;
        p[outer] = k;
        loop {
            let start = g.flat(p);
            // The fluxes are summed in `row`, then the output is written to `out`.
            let (row, out) = (&mut sum[..], &mut chunk[start - base..start - base + len]);
            fluxes::<AVX512>(ua, &u[0], start, sa, 1, self.nu_h, along);
            for (m, v) in row.iter_mut().enumerate() {
                *v = along[m] - along[m + 1];
            }
            let (mut slot, mut slots) = (0, 1);
            for b in 1..D {
                let sb = g.stride[b];
                let low = &mut low[b][slot * len..(slot + 1) * len];
                if p[b] == lo[b] {
                    fluxes::<AVX512>(ua, &u[b], start, sa, sb, self.nu_h, low);
                }
                carried_fluxes::<AVX512>(ua, &u[b], start + sb, sa, sb, self.nu_h, low, row);
                slot += (p[b] - lo[b]) * slots;
                slots *= hi[b] - lo[b];
            }
            let inv_h = self.inv_h;
            match self.output {
                Output::Rate => {
                    for (o, v) in out.iter_mut().zip(row.iter()) {
                        *o = v * inv_h;
                    }
                }
                Output::Step { base, dt } => {
                    let base = &base[self.a][start..start + len];
                    for ((o, v), b) in out.iter_mut().zip(row.iter()).zip(base) {
                        *o = b + dt * (v * inv_h);
                    }
                }
                Output::AverageInPlace { dt } => {
                    let now = &ua[start..start + len];
                    for ((o, v), n) in out.iter_mut().zip(row.iter()).zip(now) {
                        *o = 0.5 * (n + (*o + dt * (v * inv_h)));
                    }
                }
            }
            // Next row of the plane: the odometer over directions 1..D − 1.
            let mut d = 1;
            loop {
                if d >= outer {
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
    use crate::boundary::Side;

    /// A deterministic field with both signs of velocity and no pattern the limiter could
    /// exploit.
    fn scrambled<const D: usize>(g: &Grid<D>) -> [Vec<f64>; D] {
        std::array::from_fn(|a| {
            (0..g.len())
                .map(|i| ((i * 7919 + a * 104_729) % 1000) as f64 / 500.0 - 1.0)
                .collect()
        })
    }

    /// The right-hand side face by face through [`rate_at`]: the definition the blocked, carried
    /// and vectorised [`rhs`] must reproduce to the bit.
    fn rhs_by_faces<const D: usize>(
        g: &Grid<D>,
        bc: &Boundaries<D>,
        nu: f64,
        u: &[Vec<f64>; D],
    ) -> [Vec<f64>; D] {
        std::array::from_fn(|a| {
            let mut r = g.zeros();
            let (lo, hi) = update_range(g, bc, a);
            g.for_range(lo, hi, |i, _| r[i] = rate_at(g, nu, u, a, i));
            r
        })
    }

    fn check_against_faces<const D: usize>(n: [usize; D], bc: Boundaries<D>) {
        let g = Grid::new(n, 0.1, [0.0; D]).unwrap();
        let u = scrambled(&g);
        let mut r: [Vec<f64>; D] = std::array::from_fn(|_| g.zeros());
        rhs(&g, &bc, 0.01, &u, Output::Rate, &mut r);
        let expected = rhs_by_faces(&g, &bc, 0.01, &u);
        for a in 0..D {
            let differ = r[a]
                .iter()
                .zip(&expected[a])
                .filter(|(x, y)| x.to_bits() != y.to_bits())
                .count();
            assert_eq!(differ, 0, "component {a}: {differ} values differ");
        }
    }

    #[test]
    fn blocked_rhs_equals_the_face_by_face_definition_in_2d_and_3d() {
        // Sizes that leave a partial last block and rows of odd length.
        check_against_faces([13, 19], Boundaries::periodic());
        check_against_faces([9, 7, 21], Boundaries::periodic());
        let mut walls = Boundaries::<3>::periodic();
        walls.sides[0] = [Side::NoSlip, Side::Slip];
        check_against_faces([11, 6, 10], walls);
        // Walls in the outermost direction move where the blocks start.
        let mut floor = Boundaries::<3>::periodic();
        floor.sides[2] = [Side::NoSlip, Side::NoSlip];
        check_against_faces([8, 5, 19], floor);
        // More rows than a strip, with walls across them (component 1 starts a row later).
        let mut sides = Boundaries::<3>::periodic();
        sides.sides[1] = [Side::NoSlip, Side::Slip];
        check_against_faces([7, 2 * ROWS_PER_STRIP + 5, 9], sides);
        let mut channel = Boundaries::<2>::periodic();
        channel.sides[1] = [Side::Slip, Side::NoSlip];
        check_against_faces([10, 17], channel);
    }

    #[test]
    fn steps_written_with_the_rate_equal_the_steps_formed_from_the_stored_rate() {
        let g = Grid::new([9, 7, 11], 0.1, [0.0; 3]).unwrap();
        let mut bc = Boundaries::<3>::periodic();
        bc.sides[1] = [Side::NoSlip, Side::Slip];
        let u = scrambled(&g);
        let base: [Vec<f64>; 3] = std::array::from_fn(|a| u[(a + 1) % 3].clone());
        let dt = 0.037;
        let mut rate: [Vec<f64>; 3] = std::array::from_fn(|_| g.zeros());
        rhs(&g, &bc, 0.01, &u, Output::Rate, &mut rate);
        let untouched = -7.0;
        // (output, whether it averages, what `out` holds before).
        let cases = [
            (Output::Step { base: &base, dt }, false, None),
            (Output::AverageInPlace { dt }, true, Some(&base)),
        ];
        for (output, average, start) in cases {
            let mut stepped: [Vec<f64>; 3] = match start {
                Some(start) => start.clone(),
                None => std::array::from_fn(|_| vec![untouched; g.len()]),
            };
            rhs(&g, &bc, 0.01, &u, output, &mut stepped);
            for a in 0..3 {
                let (lo, hi) = update_range(&g, &bc, a);
                let mut advanced = vec![false; g.len()];
                g.for_range(lo, hi, |i, _| advanced[i] = true);
                for i in 0..g.len() {
                    let pred = base[a][i] + dt * rate[a][i];
                    let expected = match (advanced[i], average) {
                        (false, _) => start.map_or(untouched, |s| s[a][i]),
                        (true, false) => pred,
                        (true, true) => 0.5 * (u[a][i] + pred),
                    };
                    let (got, want) = (stepped[a][i].to_bits(), expected.to_bits());
                    let in_place = start.is_some();
                    assert_eq!(
                        got, want,
                        "average {average} (in place {in_place}), component {a}, face {i}"
                    );
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vector_versions_give_the_same_bits_as_the_baseline() {
        let g = Grid::new([17, 9, 12], 0.1, [0.0; 3]).unwrap();
        let bc = Boundaries::<3>::periodic();
        let u = scrambled(&g);
        let (lo, hi) = update_range(&g, &bc, 1);
        let block = Block {
            g: &g,
            u: &u,
            a: 1,
            lo,
            hi,
            nu_h: 0.1,
            inv_h: 10.0,
            output: Output::Rate,
        };
        let planes = lo[2]..hi[2];
        let mut baseline = g.zeros();
        let mut carry = Carry::new(&block);
        for k in planes.clone() {
            block.run::<false>(&mut carry, &mut baseline, 0, k);
        }
        let mut versions = Vec::new();
        if std::arch::is_x86_feature_detected!("avx2") {
            let (mut out, mut carry) = (g.zeros(), Carry::new(&block));
            for k in planes.clone() {
                // SAFETY: detected above.
                unsafe { block.run_avx2(&mut carry, &mut out, 0, k) };
            }
            versions.push(("avx2", out));
        }
        if std::arch::is_x86_feature_detected!("avx512f") {
            let (mut out, mut carry) = (g.zeros(), Carry::new(&block));
            for k in planes.clone() {
                // SAFETY: detected above.
                unsafe { block.run_avx512(&mut carry, &mut out, 0, k) };
            }
            versions.push(("avx512", out));
        }
        for (name, out) in versions {
            assert!(
                out.iter()
                    .zip(&baseline)
                    .all(|(x, y)| x.to_bits() == y.to_bits()),
                "{name} differs from the baseline"
            );
        }
    }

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
