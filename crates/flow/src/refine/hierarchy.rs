//! Nested refined boxes: level 0 is the whole domain, each finer level one box of cells half the
//! size of its parent level's, aligned with the parent's cells and properly nested inside it.

use crate::error::FlowError;
use crate::grid::{GHOST, Grid};

/// Parent cells a finer box keeps clear of its parent level's boundary (and level 1 of the
/// domain's): the quadratic coarse–fine interpolation reads the parent layer just outside the box
/// and one cell beyond it tangentially, and those must be ordinary interior cells of the parent.
pub const MARGIN: usize = 2;

/// Where one refined level sits in its parent level.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement<const D: usize> {
    /// The first parent cell the box covers (0-based interior index of the parent level).
    pub lo: [usize; D],
    /// Parent cells covered per direction; the level has twice as many cells.
    pub size: [usize; D],
}

impl<const D: usize> Placement<D> {
    /// Whether the parent level's interior cell `c` (0-based) lies under the box.
    #[inline]
    pub fn covers(&self, c: [usize; D]) -> bool {
        (0..D).all(|d| c[d] >= self.lo[d] && c[d] < self.lo[d] + self.size[d])
    }

    /// The parent cell (0-based interior index) holding the level's interior cell `f`.
    #[inline]
    pub fn parent(&self, f: [usize; D]) -> [usize; D] {
        std::array::from_fn(|d| self.lo[d] + f[d] / 2)
    }
}

/// A stack of levels with refinement ratio 2: `grids[0]` is the base grid, `grids[l]` has cells of
/// side `h₀/2^l` on the box `placements[l − 1]` of level `l − 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Hierarchy<const D: usize> {
    grids: Vec<Grid<D>>,
    placements: Vec<Placement<D>>,
}

impl<const D: usize> Hierarchy<D> {
    /// Builds the levels above `base` from their boxes, each given in its parent level's cells:
    /// `boxes[l] = (lo, hi)` covers the parent cells `lo..hi` (hi exclusive) of level `l`. Every box
    /// needs at least two parent cells per direction and must stay [`MARGIN`] cells clear of its
    /// parent level's boundary.
    pub fn new(base: Grid<D>, boxes: &[([usize; D], [usize; D])]) -> Result<Self, FlowError> {
        let mut hierarchy = Self {
            grids: vec![base],
            placements: Vec::with_capacity(boxes.len()),
        };
        for &(lo, hi) in boxes {
            hierarchy.push(lo, hi)?;
        }
        Ok(hierarchy)
    }

    /// Adds a level on the box covering the cells `lo..hi` of the finest level so far.
    fn push(&mut self, lo: [usize; D], hi: [usize; D]) -> Result<(), FlowError> {
        let l = self.placements.len();
        let parent = &self.grids[l];
        let field = format!("refinement.levels[{}]", l + 1);
        for d in 0..D {
            let ok = hi[d] >= lo[d] + 2
                && lo[d] >= MARGIN
                && hi[d] <= parent.n[d].saturating_sub(MARGIN);
            if !ok {
                return Err(FlowError::invalid_text(
                    &field,
                    &format!(
                        "a box of at least 2 parent cells per direction, {MARGIN} parent cells clear of the parent level's {} cells",
                        parent.n[d]
                    ),
                    format!(
                        "cells {}..{} along {}",
                        lo[d],
                        hi[d],
                        crate::boundary::AXIS[d]
                    ),
                ));
            }
        }
        let size: [usize; D] = std::array::from_fn(|d| hi[d] - lo[d]);
        let origin = std::array::from_fn(|d| parent.origin[d] + lo[d] as f64 * parent.h);
        let grid = Grid::new(size.map(|m| 2 * m), 0.5 * parent.h, origin)?;
        self.grids.push(grid);
        self.placements.push(Placement { lo, size });
        Ok(())
    }

    /// `refined` levels above `base` around the region `[lo, hi]` (positions): the finest box holds
    /// the region with `band` of its own cells on every side, and every coarser box holds the next
    /// finer one with `band` of its own cells, its [`MARGIN`] and one cell of rounding to spare.
    /// Boxes are rounded outwards to their parent's cells; one that does not fit in its parent is
    /// refused like a box of [`Hierarchy::new`].
    pub fn around(
        base: Grid<D>,
        refined: usize,
        lo: [f64; D],
        hi: [f64; D],
        band: usize,
    ) -> Result<Self, FlowError> {
        // Regions from the finest level down, in positions.
        let mut regions = vec![(lo, hi); refined];
        let mut h = base.h / (1u64 << refined) as f64;
        let mut pad = band as f64 * h;
        for l in (0..refined).rev() {
            let (a, b) = if l + 1 < refined {
                regions[l + 1]
            } else {
                (lo, hi)
            };
            regions[l] = (a.map(|v| v - pad), b.map(|v| v + pad));
            h *= 2.0;
            pad = (band + MARGIN + 1) as f64 * h;
        }
        let mut hierarchy = Self::new(base, &[])?;
        for (l, (a, b)) in regions.into_iter().enumerate() {
            let parent = &hierarchy.grids[l];
            // Parent cells, rounded outwards; a box reaching below the parent's first cell is
            // clamped to cell 0, which `push` refuses by its margin.
            let cell = |x: f64, d: usize| (x - parent.origin[d]) / parent.h;
            let first = std::array::from_fn(|d| cell(a[d], d).floor().max(0.0) as usize);
            let last = std::array::from_fn(|d| cell(b[d], d).ceil().max(0.0) as usize);
            hierarchy.push(first, last)?;
        }
        Ok(hierarchy)
    }

    /// Number of levels, the base included.
    pub fn levels(&self) -> usize {
        self.grids.len()
    }

    /// The grid of level `l`.
    pub fn grid(&self, l: usize) -> &Grid<D> {
        &self.grids[l]
    }

    /// Where level `l ≥ 1` sits in level `l − 1`.
    pub fn placement(&self, l: usize) -> &Placement<D> {
        &self.placements[l - 1]
    }

    /// Whether the interior cell at padded index `p` of level `l` is covered by level `l + 1`.
    #[inline]
    pub fn covered(&self, l: usize, p: [usize; D]) -> bool {
        self.placements
            .get(l)
            .is_some_and(|pl| pl.covers(p.map(|x| x - GHOST)))
    }

    /// The first cell of level `l` counted in level `l`'s cells from the domain's origin (0 for
    /// the base level): the index every level of a hierarchy on the same base agrees on.
    pub fn offset(&self, l: usize) -> [usize; D] {
        let mut at = [0; D];
        for pl in &self.placements[..l] {
            at = std::array::from_fn(|d| 2 * (at[d] + pl.lo[d]));
        }
        at
    }

    /// Interior cells of all levels together (covered ones included).
    pub fn cells(&self) -> usize {
        self.grids.iter().map(Grid::cells).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_sits_on_its_parent_cells_at_half_the_size() {
        let base = Grid::<2>::new([16, 12], 0.1, [1.0, -2.0]).unwrap();
        let h = Hierarchy::new(base, &[([4, 3], [10, 9]), ([2, 2], [10, 8])]).unwrap();
        assert_eq!(h.levels(), 3);
        let g1 = h.grid(1);
        assert_eq!(g1.n, [12, 12]);
        assert!((g1.h - 0.05).abs() < 1e-15);
        assert!((g1.origin[0] - 1.4).abs() < 1e-12 && (g1.origin[1] + 1.7).abs() < 1e-12);
        assert_eq!(h.grid(2).n, [16, 12]);
        assert!(h.covered(0, [4 + GHOST, 3 + GHOST]));
        assert!(!h.covered(0, [3 + GHOST, 3 + GHOST]));
        assert!(!h.covered(2, [GHOST, GHOST]));
        assert_eq!(h.placement(1).parent([5, 0]), [6, 3]);
        assert_eq!(h.offset(0), [0, 0]);
        assert_eq!(h.offset(1), [8, 6]);
        assert_eq!(h.offset(2), [20, 16]);
    }

    #[test]
    fn boxes_around_a_region_hold_it_with_their_band_and_nest() {
        let base = Grid::<2>::new([40, 20], 0.1, [-1.0, -1.0]).unwrap();
        let (lo, hi) = ([0.0, -0.25], [0.5, 0.25]);
        let h = Hierarchy::around(base.clone(), 2, lo, hi, 4).unwrap();
        assert_eq!(h.levels(), 3);
        let top = h.grid(2);
        for d in 0..2 {
            let (a, b) = (top.origin[d], top.origin[d] + top.length(d));
            assert!(a <= lo[d] - 4.0 * top.h + 1e-12 && b >= hi[d] + 4.0 * top.h - 1e-12);
            // The finest box is no larger than the band and one parent cell of rounding each way.
            assert!(a > lo[d] - 4.0 * top.h - 2.0 * h.grid(1).h, "{a}");
        }
        let far = Hierarchy::around(base.clone(), 2, [-0.9, 0.0], [0.0, 0.1], 2).unwrap_err();
        assert!(
            far.to_string().starts_with("refinement.levels[1]:"),
            "{far}"
        );
        let nan = Hierarchy::around(base.clone(), 1, [f64::NAN; 2], hi, 2).unwrap_err();
        assert!(
            nan.to_string().starts_with("refinement.levels[1]:"),
            "{nan}"
        );
        let infinite = Hierarchy::around(base, 1, lo, [f64::INFINITY; 2], 2).unwrap_err();
        assert!(
            infinite.to_string().starts_with("refinement.levels[1]:"),
            "{infinite}"
        );
    }

    #[test]
    fn boxes_too_close_to_their_parent_boundary_or_too_small_are_named() {
        let base = Grid::<3>::new([16; 3], 1.0, [0.0; 3]).unwrap();
        for boxes in [
            [([1, 4, 4], [8, 8, 8])],
            [([4, 4, 4], [15, 8, 8])],
            [([4, 4, 4], [5, 8, 8])],
        ] {
            let e = Hierarchy::new(base.clone(), &boxes).unwrap_err();
            assert!(e.to_string().starts_with("refinement.levels[1]:"), "{e}");
        }
        let nested = Hierarchy::new(base, &[([4; 3], [12; 3]), ([1; 3], [8; 3])]).unwrap_err();
        assert!(
            nested.to_string().starts_with("refinement.levels[2]:"),
            "{nested}"
        );
    }
}
