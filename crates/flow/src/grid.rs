//! Uniform Cartesian grid with cubic cells and a ghost layer, indexed by flat offsets.
//!
//! Storage is one flat `Vec<f64>` per scalar field, dimension 0 contiguous. Every field (pressure at
//! cell centres, each velocity component on its faces) uses the same padded shape, so one flat index
//! addresses "the same cell" in every array: velocity component `a` at index `I` lives on the low face
//! of cell `I` in direction `a`.

use crate::error::FlowError;
use rayon::prelude::*;

/// Number of ghost layers on every side (the limited QUICK stencil reaches two cells upwind).
pub const GHOST: usize = 2;

/// A uniform grid of `n[d]` cubic cells of side `h` starting at `origin`.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid<const D: usize> {
    /// Interior cells per direction.
    pub n: [usize; D],
    /// Cell side length (length units of the case).
    pub h: f64,
    /// Position of the low corner of the interior (length units).
    pub origin: [f64; D],
    /// Padded extent per direction, `n[d] + 2 GHOST`.
    pub padded: [usize; D],
    /// Flat-index stride per direction.
    pub stride: [usize; D],
}

impl<const D: usize> Grid<D> {
    /// Most values one field may hold: a `Vec<f64>` of this length fits in the address space
    /// (`isize::MAX` bytes), so sizes and flat indices are computed without overflow.
    pub const MAX_VALUES: usize = isize::MAX as usize / std::mem::size_of::<f64>();

    /// Builds a grid; every direction needs at least one cell, the origin must be finite and the
    /// padded field (ghosts included) must be addressable: at most [`Grid::MAX_VALUES`] values, so
    /// that no size or flat index can wrap.
    pub fn new(n: [usize; D], h: f64, origin: [f64; D]) -> Result<Self, FlowError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(FlowError::invalid("grid.h", "a positive cell size", h));
        }
        if let Some(&m) = n.iter().find(|&&m| m < 1) {
            return Err(FlowError::invalid(
                "grid.cells",
                "at least 1 cell per direction",
                m as f64,
            ));
        }
        if let Some(&o) = origin.iter().find(|o| !o.is_finite()) {
            return Err(FlowError::invalid("grid.origin", "a finite position", o));
        }
        let too_many = || {
            FlowError::invalid_text(
                "grid.cells",
                &format!(
                    "at most {} values per field, ghost layers included",
                    Self::MAX_VALUES
                ),
                format!("{n:?}"),
            )
        };
        let mut padded = [0; D];
        let mut stride = [1; D];
        let mut total: usize = 1;
        for d in 0..D {
            padded[d] = n[d].checked_add(2 * GHOST).ok_or_else(too_many)?;
            stride[d] = total;
            total = total
                .checked_mul(padded[d])
                .filter(|&t| t <= Self::MAX_VALUES)
                .ok_or_else(too_many)?;
        }
        Ok(Self {
            n,
            h,
            origin,
            padded,
            stride,
        })
    }

    /// Total number of stored values per field, ghosts included.
    pub fn len(&self) -> usize {
        self.padded.iter().product()
    }

    /// Whether the grid stores no values (never true for a valid grid).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of interior cells.
    pub fn cells(&self) -> usize {
        self.n.iter().product()
    }

    /// A zero-filled field of this grid's padded shape.
    pub fn zeros(&self) -> Vec<f64> {
        vec![0.0; self.len()]
    }

    /// Flat index of padded multi-index `p` (ghosts at 0..GHOST).
    #[inline]
    pub fn flat(&self, p: [usize; D]) -> usize {
        let mut i = 0;
        for d in 0..D {
            i += p[d] * self.stride[d];
        }
        i
    }

    /// Padded multi-index of flat index `i`.
    #[inline]
    pub fn unflat(&self, mut i: usize) -> [usize; D] {
        let mut p = [0; D];
        for d in (0..D).rev() {
            p[d] = i / self.stride[d];
            i -= p[d] * self.stride[d];
        }
        p
    }

    /// Flat index of interior cell `c` (0-based, without ghosts).
    #[inline]
    pub fn cell(&self, c: [usize; D]) -> usize {
        self.flat(c.map(|x| x + GHOST))
    }

    /// Position of the centre of the cell at padded index `p`.
    #[inline]
    pub fn centre(&self, p: [usize; D]) -> [f64; D] {
        let mut x = [0.0; D];
        for d in 0..D {
            x[d] = self.origin[d] + (p[d] as f64 - GHOST as f64 + 0.5) * self.h;
        }
        x
    }

    /// Position of velocity component `a` stored at padded index `p` (the cell's low face in `a`).
    #[inline]
    pub fn face(&self, a: usize, p: [usize; D]) -> [f64; D] {
        let mut x = self.centre(p);
        x[a] -= 0.5 * self.h;
        x
    }

    /// Extent of the interior in direction `d` (length units).
    pub fn length(&self, d: usize) -> f64 {
        self.n[d] as f64 * self.h
    }

    /// Cell volume (area in 2D).
    pub fn cell_volume(&self) -> f64 {
        self.h.powi(D as i32)
    }

    /// Calls `f(flat, index)` for every padded index whose entries lie in `lo[d]..hi[d]`, in flat order.
    ///
    /// The closure receives the padded multi-index too, for kernels that need positions.
    pub fn for_range(&self, lo: [usize; D], hi: [usize; D], mut f: impl FnMut(usize, [usize; D])) {
        self.for_rows(lo, hi, |start, len| {
            let mut p = self.unflat(start);
            for i in start..start + len {
                f(i, p);
                p[0] += 1;
            }
        });
    }

    /// The values `f(flat index, cell index)` gives for the box `lo..hi` (`None` skipped), with the
    /// planes of the outermost direction evaluated in parallel and collected in flat order, so that
    /// the result (and every sum over it) does not depend on the number of threads.
    pub fn collect_planes<T: Send>(
        &self,
        lo: [usize; D],
        hi: [usize; D],
        f: impl Fn(usize, [usize; D]) -> Option<T> + Sync,
    ) -> Vec<T> {
        let top = D - 1;
        let planes: Vec<Vec<T>> = (lo[top]..hi[top])
            .into_par_iter()
            .map(|k| {
                let (mut plo, mut phi) = (lo, hi);
                (plo[top], phi[top]) = (k, k + 1);
                let mut out = Vec::new();
                self.for_range(plo, phi, |i, p| out.extend(f(i, p)));
                out
            })
            .collect();
        planes.into_iter().flatten().collect()
    }

    /// Calls `f(start, len)` for every row of the box `lo..hi` along the contiguous direction 0: the
    /// flat indices `start..start + len`, rows in flat order.
    pub fn for_rows(&self, lo: [usize; D], hi: [usize; D], mut f: impl FnMut(usize, usize)) {
        if (0..D).any(|d| lo[d] >= hi[d]) {
            return;
        }
        let len = hi[0] - lo[0];
        let mut p = lo;
        loop {
            f(self.flat(p), len);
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

    /// Padded index range of the interior cells: `GHOST..n+GHOST` per direction.
    pub fn interior(&self) -> ([usize; D], [usize; D]) {
        ([GHOST; D], self.n.map(|m| m + GHOST))
    }

    /// Unit offset in direction `d` as a flat stride.
    #[inline]
    pub fn delta(&self, d: usize) -> usize {
        self.stride[d]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_and_unflat_are_inverse() {
        let g = Grid::<3>::new([5, 6, 7], 0.1, [0.0; 3]).unwrap();
        for i in [0, 17, 333, g.len() - 1] {
            assert_eq!(g.flat(g.unflat(i)), i);
        }
    }

    #[test]
    fn for_range_visits_each_index_once_in_order() {
        let g = Grid::<3>::new([4, 5, 6], 1.0, [0.0; 3]).unwrap();
        let (lo, hi) = g.interior();
        let mut seen = Vec::new();
        g.for_range(lo, hi, |i, p| {
            assert_eq!(g.flat(p), i);
            seen.push(i);
        });
        assert_eq!(seen.len(), g.cells());
        assert!(seen.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn rejects_tiny_grids_and_bad_spacing() {
        assert!(Grid::<2>::new([0, 8], 1.0, [0.0; 2]).is_err());
        assert!(Grid::<2>::new([8, 8], -1.0, [0.0; 2]).is_err());
        assert!(Grid::<2>::new([8, 8], 1.0, [f64::NAN, 0.0]).is_err());
    }

    #[test]
    fn refuses_grids_whose_size_would_wrap() {
        // 2^32 × 2^32 padded values wrap a 64-bit size to a small number if multiplied unchecked.
        let big = (1usize << 32) - 2 * GHOST;
        let e = Grid::<2>::new([big, big], 1.0, [0.0; 2]).unwrap_err();
        assert!(e.to_string().starts_with("grid.cells:"), "{e}");
        assert!(Grid::<3>::new([usize::MAX, 4, 4], 1.0, [0.0; 3]).is_err());
        let fits = Grid::<3>::new([1 << 20, 1 << 20, 1], 1.0, [0.0; 3]).unwrap();
        assert!(fits.len() > 1 << 40);
    }
}
