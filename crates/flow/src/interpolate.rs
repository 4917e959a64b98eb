//! Multilinear interpolation of staggered and cell-centred fields at arbitrary points.

use crate::grid::{GHOST, Grid};

/// Calls `f(flat index, weight)` for the `2^D` stored points around `x` of a field stored with a
/// per-direction offset (`shift[d] = 0.5` for cell centres along `d`, 0 for faces normal to `d`),
/// with multilinear weights; the lower corner is clamped to padded indices `[margin,
/// padded − 2 − margin]` so that a stencil reaching `margin` points further stays in the array.
fn corners<const D: usize>(
    grid: &Grid<D>,
    shift: [f64; D],
    margin: usize,
    x: [f64; D],
    mut f: impl FnMut(usize, f64),
) {
    let mut base = [0usize; D];
    let mut t = [0.0; D];
    for d in 0..D {
        let s = (x[d] - grid.origin[d]) / grid.h - shift[d] + GHOST as f64;
        let s = s.clamp(margin as f64, (grid.padded[d] - 2 - margin) as f64);
        let b = s.floor();
        base[d] = b as usize;
        t[d] = s - b;
    }
    let i0 = grid.flat(base);
    for corner in 0..(1usize << D) {
        let mut w = 1.0;
        let mut i = i0;
        for d in 0..D {
            if (corner >> d) & 1 == 1 {
                w *= t[d];
                i += grid.stride[d];
            } else {
                w *= 1.0 - t[d];
            }
        }
        f(i, w);
    }
}

/// Interpolates a field stored with a per-direction offset (see [`corners`]) at point `x`, clamped
/// to the stored range.
fn multilinear<const D: usize>(grid: &Grid<D>, f: &[f64], shift: [f64; D], x: [f64; D]) -> f64 {
    let mut v = 0.0;
    corners(grid, shift, 0, x, |i, w| v += w * f[i]);
    v
}

/// Cell-centred scalar (e.g. pressure) at `x`.
pub fn scalar<const D: usize>(grid: &Grid<D>, f: &[f64], x: [f64; D]) -> f64 {
    multilinear(grid, f, [0.5; D], x)
}

/// Staggered velocity vector at `x`.
pub fn velocity<const D: usize>(grid: &Grid<D>, u: &[Vec<f64>; D], x: [f64; D]) -> [f64; D] {
    std::array::from_fn(|a| {
        let shift = std::array::from_fn(|d| if d == a { 0.0 } else { 0.5 });
        multilinear(grid, &u[a], shift, x)
    })
}

/// Velocity gradient `g[a][b] = ∂u_a/∂x_b` (1/time) at `x`: the cell-centred gradients of
/// [`crate::forces::velocity_gradient`] interpolated multilinearly (second order for smooth flow,
/// exact for velocity fields linear in `x`).
pub fn velocity_gradient<const D: usize>(
    grid: &Grid<D>,
    u: &[Vec<f64>; D],
    x: [f64; D],
) -> [[f64; D]; D] {
    let mut g = [[0.0; D]; D];
    corners(grid, [0.5; D], 1, x, |i, w| {
        let c = crate::forces::velocity_gradient(grid, u, i);
        for a in 0..D {
            for b in 0..D {
                g[a][b] += w * c[a][b];
            }
        }
    });
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_linear_fields_exactly() {
        let g = Grid::<3>::new([6, 7, 8], 0.5, [1.0, -1.0, 0.0]).unwrap();
        let lin = |x: [f64; 3]| 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2];
        let mut p = g.zeros();
        let mut u: [Vec<f64>; 3] = std::array::from_fn(|_| g.zeros());
        for i in 0..g.len() {
            let q = g.unflat(i);
            p[i] = lin(g.centre(q));
            for (a, ua) in u.iter_mut().enumerate() {
                ua[i] = lin(g.face(a, q)) * (a as f64 + 1.0);
            }
        }
        let x = [2.3, 0.7, 1.9];
        assert!((scalar(&g, &p, x) - lin(x)).abs() < 1e-12);
        let v = velocity(&g, &u, x);
        for (a, va) in v.iter().enumerate() {
            assert!((va - lin(x) * (a as f64 + 1.0)).abs() < 1e-12);
        }
        // ∂u_a/∂x_b = (a + 1) ∂lin/∂x_b.
        let slope = [2.0, -3.0, 0.5];
        let grad = velocity_gradient(&g, &u, x);
        for a in 0..3 {
            for b in 0..3 {
                let e = grad[a][b] - slope[b] * (a as f64 + 1.0);
                assert!(e.abs() < 1e-12, "∂u_{a}/∂x_{b} off by {e}");
            }
        }
    }
}
