//! Parallel loops over index boxes, split by planes of the outermost direction.
//!
//! Each plane is one task, so the partition (and hence every reduction's summation order) does not
//! depend on the number of threads: results are bit-identical for any thread count.

use crate::grid::Grid;
use rayon::prelude::*;

/// Boxes with fewer cells than this run on the calling thread: below it, the cost of handing planes
/// to the thread pool exceeds the work (coarse multigrid levels).
const PARALLEL_MIN_CELLS: usize = 16_384;

/// Whether the box `lo..hi` is worth splitting across threads.
fn parallel<const D: usize>(lo: &[usize; D], hi: &[usize; D]) -> bool {
    (0..D)
        .map(|d| hi[d].saturating_sub(lo[d]))
        .product::<usize>()
        >= PARALLEL_MIN_CELLS
}

/// Sets `out[i] = f(i, out[i])` for every flat index `i` in the box `lo..hi`, in parallel over planes.
pub fn par_update<const D: usize>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize, f64) -> f64 + Sync,
) {
    par_rows(grid, out, lo, hi, |start, row| {
        for (k, v) in row.iter_mut().enumerate() {
            *v = f(start + k, *v);
        }
    });
}

/// Calls `f(start, row)` for every row of the box along direction 0, `row` being
/// `out[start..start + len]`, in parallel over planes.
pub fn par_rows<const D: usize>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize, &mut [f64]) + Sync,
) {
    fold_rows(grid, out, lo, hi, f, (), |(), ()| ());
}

/// Sets `out[i] = f(i)` for every flat index `i` in the box `lo..hi`.
pub fn par_fill<const D: usize>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize) -> f64 + Sync,
) {
    par_update(grid, out, lo, hi, |i, _| f(i));
}

/// Calls `f(start, row)` on every row of the box (as [`par_rows`]) and returns the largest of the
/// values it returns (order-independent, so exact for any thread count; values must be ≥ 0).
pub fn par_rows_max<const D: usize>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize, &mut [f64]) -> f64 + Sync,
) -> f64 {
    fold_rows(grid, out, lo, hi, f, 0.0, f64::max)
}

/// The core of the row kernels: `f(start, row)` on every row of the box (`row` the slice of `out`),
/// in parallel over planes, the rows' values folded with `combine` from `zero` (which must be its
/// identity; `combine` must be order-independent for thread-count-independent results).
fn fold_rows<const D: usize, R: Copy + Send + Sync>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize, &mut [f64]) -> R + Sync,
    zero: R,
    combine: impl Fn(R, R) -> R + Sync + Send,
) -> R {
    let fold_row = |start: usize, row: &mut [f64], acc: &mut R| *acc = combine(*acc, f(start, row));
    par_rows_fold(grid, out, lo, hi, fold_row, zero, &combine)
}

/// `work(plane_lo, plane_hi, chunk, base)` for every plane of the box (of the outermost direction),
/// in parallel over planes; `chunk` is that plane of `out`, starting at flat index `base`. The
/// results come back in plane order, whatever the thread count.
fn plane_partials<const D: usize, R: Send>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    work: impl Fn([usize; D], [usize; D], &mut [f64], usize) -> R + Sync,
) -> Vec<R> {
    let outer = D - 1;
    let plane = grid.stride[outer];
    let (lo_o, hi_o) = (lo[outer], hi[outer]);
    let one = |(k, chunk): (usize, &mut [f64])| {
        let mut plo = lo;
        let mut phi = hi;
        plo[outer] = k;
        phi[outer] = k + 1;
        work(plo, phi, chunk, k * plane)
    };
    let in_box = |(k, _): &(usize, &mut [f64])| *k >= lo_o && *k < hi_o;
    if parallel(&lo, &hi) {
        out.par_chunks_mut(plane)
            .enumerate()
            .filter(in_box)
            .map(one)
            .collect()
    } else {
        out.chunks_mut(plane)
            .enumerate()
            .filter(in_box)
            .map(one)
            .collect()
    }
}

/// Calls `f(k0, k1, chunks)` for consecutive blocks of `planes` planes `k0..k1` (of the outermost
/// direction) of the interior, in parallel over blocks; `chunks[c]` is the part of `outs[c]`
/// holding those planes, starting at flat index `k0 · plane`. The partition does not depend on the
/// thread count, so neither do the results. `planes` must be at least 1.
pub fn par_plane_blocks<const D: usize, const K: usize>(
    grid: &Grid<D>,
    outs: [&mut [f64]; K],
    planes: usize,
    f: impl Fn(usize, usize, [&mut [f64]; K]) + Sync,
) {
    assert!(planes > 0, "blocks of at least one plane");
    let outer = D - 1;
    let plane = grid.stride[outer];
    let (lo, hi) = grid.interior();
    let (first, last) = (lo[outer] * plane, hi[outer] * plane);
    let mut chunks = outs.map(|o| o[first..last].chunks_mut(planes * plane));
    let mut blocks = Vec::new();
    loop {
        let next = chunks.each_mut().map(Iterator::next);
        if next.iter().any(Option::is_none) {
            break;
        }
        blocks.push(next.map(Option::unwrap_or_default));
    }
    let work = |(c, chunks): (usize, [&mut [f64]; K])| {
        let k0 = lo[outer] + c * planes;
        f(k0, (k0 + planes).min(hi[outer]), chunks);
    };
    if parallel(&lo, &hi) {
        blocks.into_par_iter().enumerate().for_each(work);
    } else {
        blocks.into_iter().enumerate().for_each(work);
    }
}

/// `f(start, row, acc)` on every row of the box (`row` the slice of `out`), in parallel over
/// planes. The rows of a plane share one accumulator, started from `zero` and carried in row
/// order, and the planes' accumulators are combined in plane order from `zero`: the order of
/// [`par_sum`], so sums carried this way equal its sums bit for bit, for any thread count.
pub fn par_rows_fold<const D: usize, R: Copy + Send + Sync>(
    grid: &Grid<D>,
    out: &mut [f64],
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize, &mut [f64], &mut R) + Sync,
    zero: R,
    combine: impl Fn(R, R) -> R,
) -> R {
    let partial = plane_partials(grid, out, lo, hi, |plo, phi, chunk, base| {
        let mut acc = zero;
        grid.for_rows(plo, phi, |start, len| {
            f(
                start,
                &mut chunk[start - base..start - base + len],
                &mut acc,
            );
        });
        acc
    });
    partial.into_iter().fold(zero, combine)
}

/// Sum of `f(i)` over the box, reduced plane by plane in a fixed order (thread-count independent).
pub fn par_sum<const D: usize, const K: usize>(
    grid: &Grid<D>,
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize) -> [f64; K] + Sync,
) -> [f64; K] {
    let outer = D - 1;
    let plane_sum = |k: usize| {
        let mut plo = lo;
        let mut phi = hi;
        plo[outer] = k;
        phi[outer] = k + 1;
        let mut s = [0.0; K];
        grid.for_rows(plo, phi, |start, len| {
            for i in start..start + len {
                let v = f(i);
                for c in 0..K {
                    s[c] += v[c];
                }
            }
        });
        s
    };
    let planes = lo[outer]..hi[outer];
    let partial: Vec<[f64; K]> = if parallel(&lo, &hi) {
        planes.into_par_iter().map(plane_sum).collect()
    } else {
        planes.map(plane_sum).collect()
    };
    let mut s = [0.0; K];
    for p in partial {
        for c in 0..K {
            s[c] += p[c];
        }
    }
    s
}

/// Cells per lane group in the vectorised maxima.
pub const LANES: usize = 8;

/// Folds `values` into `lanes` with `keep(lane, value) → lane`, value `j` of each whole group of
/// [`LANES`] into lane `j` and the remainder into lane 0: an order-independent fold (a maximum, a
/// minimum) in a form that vectorises.
#[inline(always)]
pub fn fold_lanes(values: &[f64], lanes: &mut [f64; LANES], keep: impl Fn(f64, f64) -> f64) {
    let mut chunks = values.chunks_exact(LANES);
    for chunk in chunks.by_ref() {
        for (m, &v) in lanes.iter_mut().zip(chunk) {
            *m = keep(*m, v);
        }
    }
    for &v in chunks.remainder() {
        lanes[0] = keep(lanes[0], v);
    }
}

/// Largest `f(i)` over the box (order-independent, so exact for any thread count); NaN values of
/// `f` are ignored.
pub fn par_max<const D: usize>(
    grid: &Grid<D>,
    lo: [usize; D],
    hi: [usize; D],
    f: impl Fn(usize) -> f64 + Sync,
) -> f64 {
    let outer = D - 1;
    let plane_max = |k: usize| {
        let mut plo = lo;
        let mut phi = hi;
        plo[outer] = k;
        phi[outer] = k + 1;
        // Maxima in lanes of consecutive cells (exact in any order), so the loop vectorises.
        let mut lanes = [f64::NEG_INFINITY; LANES];
        grid.for_rows(plo, phi, |start, len| {
            let whole = start + len / LANES * LANES;
            for i0 in (start..whole).step_by(LANES) {
                for (l, m) in lanes.iter_mut().enumerate() {
                    let v = f(i0 + l);
                    *m = if v > *m { v } else { *m };
                }
            }
            for i in whole..start + len {
                let v = f(i);
                lanes[0] = if v > lanes[0] { v } else { lanes[0] };
            }
        });
        lanes.into_iter().fold(f64::NEG_INFINITY, f64::max)
    };
    let planes = lo[outer]..hi[outer];
    if parallel(&lo, &hi) {
        planes
            .into_par_iter()
            .map(plane_max)
            .reduce(|| f64::NEG_INFINITY, f64::max)
    } else {
        planes.map(plane_max).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// Reads `s[i]` without a bounds check, for stencil kernels whose indices stay inside the padded
/// array by construction (interior boxes plus at most `GHOST` cells of reach).
#[inline(always)]
pub fn at(s: &[f64], i: usize) -> f64 {
    debug_assert!(i < s.len());
    // SAFETY: callers index interior cells and their neighbours within GHOST layers, which the padded
    // layout always contains (checked in debug builds above).
    unsafe { *s.get_unchecked(i) }
}

/// Values of a padded array from flat index `start` on, indexed by flat index: the planes a task
/// of a plane-zebra sweep may read while other tasks write other planes.
#[derive(Clone, Copy)]
pub struct Window<'a> {
    values: &'a [f64],
    start: usize,
}

impl<'a> Window<'a> {
    /// The whole array.
    pub fn whole(values: &'a [f64]) -> Self {
        Self { values, start: 0 }
    }

    /// The `n` values from flat index `i` on; panics outside the window.
    #[inline(always)]
    pub fn slice(&self, i: usize, n: usize) -> &'a [f64] {
        &self.values[i - self.start..i - self.start + n]
    }
}

/// A slice shared between threads for the plane-zebra Gauss–Seidel sweep, where each task writes only
/// its own plane and reads that plane and the neighbouring planes of the other parity.
pub struct SharedSlice<'a> {
    ptr: *mut f64,
    len: usize,
    _life: std::marker::PhantomData<&'a mut [f64]>,
}

// SAFETY: used only by the plane-zebra sweeps (`colour_wave`), whose tasks each
// write one plane and read only that plane and planes no task writes at the same time.
unsafe impl Sync for SharedSlice<'_> {}
unsafe impl Send for SharedSlice<'_> {}

impl<'a> SharedSlice<'a> {
    /// Wraps a mutable slice.
    pub fn new(s: &'a mut [f64]) -> Self {
        Self {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _life: std::marker::PhantomData,
        }
    }

    /// Plane `k` (of `plane` values) as a mutable slice.
    ///
    /// # Safety
    /// While the returned slice lives, no other thread may read or write plane `k`. Panics unless
    /// plane `k` lies inside the slice.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn plane(&self, k: usize, plane: usize) -> &mut [f64] {
        assert!((k + 1) * plane <= self.len, "plane {k} out of range");
        // SAFETY: in bounds (checked above); exclusivity is the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(k * plane), plane) }
    }

    /// Planes `k .. k + count` (of `plane` values each) as a read-only [`Window`].
    ///
    /// # Safety
    /// While the window lives, no other thread may write those planes. Panics unless they lie
    /// inside the slice.
    pub unsafe fn window(&self, k: usize, count: usize, plane: usize) -> Window<'_> {
        assert!(
            (k + count) * plane <= self.len,
            "planes {k}+{count} out of range"
        );
        // SAFETY: in bounds (checked above); the absence of writers is the caller's contract.
        let values = unsafe { std::slice::from_raw_parts(self.ptr.add(k * plane), count * plane) };
        Window {
            values,
            start: k * plane,
        }
    }

    /// Planes `k .. k + count` (of `plane` values each) as one mutable slice, with planes `k − 1`
    /// and `k + count` read-only.
    ///
    /// # Safety
    /// While the returned slices live, no other thread may write planes `k − 1 ..= k + count` or
    /// read planes `k .. k + count`. Panics unless `1 ≤ k` and plane `k + count` lies inside the
    /// slice.
    // The mutable planes are handed out from a shared handle on purpose: tasks share the handle
    // and the caller guarantees the planes they touch are disjoint.
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn planes_with_neighbours(
        &self,
        k: usize,
        count: usize,
        plane: usize,
    ) -> (&mut [f64], &[f64], &[f64]) {
        assert!(
            k >= 1 && (k + count + 1) * plane <= self.len,
            "planes {k}+{count} out of range"
        );
        // SAFETY: in bounds (checked above); exclusivity is the caller's contract.
        unsafe {
            (
                std::slice::from_raw_parts_mut(self.ptr.add(k * plane), count * plane),
                std::slice::from_raw_parts(self.ptr.add((k - 1) * plane), plane),
                std::slice::from_raw_parts(self.ptr.add((k + count) * plane), plane),
            )
        }
    }
}

/// Fewest planes per chunk of a [`colour_wave`] of `stages` stages: each chunk leaves `stages − 1`
/// planes at each of its ends for the second phase, and the regions of two cuts (with the planes
/// their calls read, up to two away) must not meet.
fn wave_chunk(stages: usize) -> usize {
    2 * stages + 2
}

/// Whether [`colour_wave`] can run `stages` stages over the outermost planes of `lo..hi`:
/// always for closed ends, and for periodic ones with an even count of at least one chunk (with an
/// odd count the first and last plane have one parity and read each other's old values).
pub fn wave_fits<const D: usize>(
    lo: [usize; D],
    hi: [usize; D],
    stages: usize,
    periodic: bool,
) -> bool {
    let n = hi[D - 1] - lo[D - 1];
    !periodic || (n.is_multiple_of(2) && n >= wave_chunk(stages))
}

/// Runs `f(s, k)` for every stage `s` and every plane `k` (outermost direction, of `lo..hi`) of
/// parity `parities[s]` (every plane for `None`), in an order that keeps each stage behind the one
/// before: (s, k) runs after (s − 1, j) and before (s + 1, j) for |j − k| ≤ 1. Calls run at once
/// only in different chunks, at planes 1 + s + s′ or more apart for stages s and s′ (so adjacent
/// only for two stage-0 calls beside a cut, which a parity rules out). `periodic` makes the first
/// and last plane neighbours. Requires [`wave_fits`].
///
/// It is a wave: stage s trails stage s − 1 by one plane, so a few planes stay in cache while all
/// stages pass over them. The planes are cut into chunks (one per thread), each swept as a
/// trapezoid that stage by stage leaves one more plane at each cut; a second phase fills those
/// inverted trapezoids around each cut, stage by stage. Which calls run is independent of the
/// thread count, and so are the bits of anything whose calls need only the order above.
pub fn colour_wave<const D: usize>(
    lo: [usize; D],
    hi: [usize; D],
    parities: &[Option<usize>],
    periodic: bool,
    f: impl Fn(usize, usize) + Sync,
) {
    colour_wave_steps(lo, hi, parities, periodic, |calls| {
        for &(s, k) in calls {
            f(s, k);
        }
    });
}

/// [`colour_wave`] handing its calls over a step at a time: `f(calls)` must run the calls
/// `(s, k)` of `calls` (stages ascending, each at the plane below the one before) in their order,
/// or in any order that keeps each stage's cells behind the same cells of the stage before. A step
/// of the first phase holds every call at one wave front, a call of the second phase is a step of
/// its own.
pub fn colour_wave_steps<const D: usize>(
    lo: [usize; D],
    hi: [usize; D],
    parities: &[Option<usize>],
    periodic: bool,
    f: impl Fn(&[(usize, usize)]) + Sync,
) {
    let outer = D - 1;
    let (first, end) = (lo[outer], hi[outer]);
    let n = end - first;
    let stages = parities.len();
    let threads = if parallel(&lo, &hi) {
        rayon::current_num_threads()
    } else {
        1
    };
    let chunks = threads.min(n / wave_chunk(stages)).max(1);
    let cut = |i: usize| first + i * n / chunks;
    let active = |s: usize, k: usize| parities[s].is_none_or(|c| k % 2 == c);
    let run = |s: usize, k: usize| {
        if active(s, k) {
            f(&[(s, k)]);
        }
    };
    // Phase 1: chunk i covers [a + s·l, b − s·r) at stage s, where l (r) is 1 at a cut.
    let trapezoid = |i: usize| {
        let (a, b) = (cut(i), cut(i + 1));
        let l = usize::from(i > 0 || periodic);
        let r = usize::from(i + 1 < chunks || periodic);
        let mut calls = Vec::with_capacity(stages);
        for t in a..b + stages {
            calls.clear();
            for s in 0..stages.min(t + 1) {
                let k = t - s;
                if k >= a + s * l && k + s * r < b && active(s, k) {
                    calls.push((s, k));
                }
            }
            if !calls.is_empty() {
                f(&calls);
            }
        }
    };
    // Phase 2: around the cut at p, stage s covers [p − s, p + s), across the wrap for p = first.
    let around = |p: usize| {
        for s in 1..stages {
            for m in 0..2 * s {
                let k = p + m + n - s;
                run(s, if k >= end { k - n } else { k });
            }
        }
    };
    let cuts: Vec<usize> = (usize::from(!periodic)..chunks).map(cut).collect();
    if chunks > 1 {
        (0..chunks).into_par_iter().for_each(trapezoid);
        cuts.into_par_iter().for_each(around);
    } else {
        trapezoid(0);
        cuts.into_iter().for_each(around);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::GHOST;

    #[test]
    fn lane_maxima_equal_the_sequential_maximum_and_ignore_nan() {
        // Rows of 13 cells: one whole lane group and a remainder; the largest value sits in the
        // remainder of one row and NaN in a lane of another.
        let g = Grid::new([13, 4, 3], 1.0, [0.0; 3]).unwrap();
        let (lo, hi) = g.interior();
        let peak = g.flat([GHOST + 12, GHOST + 1, GHOST + 2]);
        let hole = g.flat([GHOST + 3, GHOST + 3, GHOST]);
        let f = |i: usize| {
            if i == hole {
                f64::NAN
            } else if i == peak {
                9.5
            } else {
                ((i * 37) % 101) as f64 / 50.0 - 1.0
            }
        };
        let mut expected = f64::NEG_INFINITY;
        g.for_range(lo, hi, |i, _| {
            if i != hole {
                expected = expected.max(f(i));
            }
        });
        assert_eq!(expected, 9.5);
        assert_eq!(par_max(&g, lo, hi, f).to_bits(), expected.to_bits());
        // Without the peak the answer comes from the lane groups.
        let g2 = |i: usize| if i == peak { -5.0 } else { f(i) };
        let mut second = f64::NEG_INFINITY;
        g.for_range(lo, hi, |i, _| {
            if i != hole {
                second = second.max(g2(i));
            }
        });
        assert!(second < 9.5);
        assert_eq!(par_max(&g, lo, hi, g2).to_bits(), second.to_bits());
    }
}
