//! Immersed bodies as signed-distance functions with a velocity field, and the BDIM kernels that
//! blend them into the flow (Weymouth & Yue 2011; Maertens & Weymouth 2015).
//!
//! A body never changes the solver: it only answers "how far is x from my surface" (negative inside)
//! and "how fast does the body move at x". Moving and deforming bodies are the same interface.

use std::f64::consts::PI;

/// A body immersed in the flow.
pub trait Body<const D: usize>: Send + Sync {
    /// Signed distance from `x` to the surface at time `t`: negative inside (length units).
    fn distance(&self, x: [f64; D], t: f64) -> f64;
    /// Equals [`Body::distance`] wherever its magnitude is below `r`; elsewhere any value of the
    /// same sign with magnitude ≥ `r` (the BDIM kernels are flat there). Lets a shape skip the exact
    /// search away from its surface; the default is the exact distance.
    fn distance_within(&self, x: [f64; D], t: f64, _r: f64) -> f64 {
        self.distance(x, t)
    }
    /// [`Body::distance_within`] and, where its magnitude is below `r`, [`Body::normal`] at `x`
    /// (for the immersed boundary's band, which needs both): a shape whose distance search finds
    /// the nearest surface point gives the normal from it, exact to the search's tolerance.
    fn distance_normal_within(
        &self,
        x: [f64; D],
        t: f64,
        r: f64,
        h: f64,
    ) -> (f64, Option<[f64; D]>) {
        let d = self.distance_within(x, t, r);
        (d, (d.abs() < r).then(|| self.normal(x, t, h)))
    }
    /// Body velocity at `x` and time `t` (velocity units); only read inside and near the body.
    fn velocity(&self, x: [f64; D], t: f64) -> [f64; D];
    /// An axis-aligned box `(low, high)` containing the whole body at time `t`.
    fn bounds(&self, t: f64) -> ([f64; D], [f64; D]);
    /// Reference point of the body at time `t` (length units): the centre of rotation of a free
    /// body and the point moments are taken about; the middle of [`Body::bounds`] unless the shape
    /// knows better (a swimmer gives its centre of mass).
    fn centre(&self, t: f64) -> [f64; D] {
        let (lo, hi) = self.bounds(t);
        std::array::from_fn(|d| 0.5 * (lo[d] + hi[d]))
    }
    /// Outward unit normal at `x` (from the distance gradient unless the shape knows better).
    fn normal(&self, x: [f64; D], t: f64, h: f64) -> [f64; D] {
        let mut n = [0.0; D];
        let e = 0.5 * h;
        for d in 0..D {
            let (mut a, mut b) = (x, x);
            a[d] += e;
            b[d] -= e;
            n[d] = (self.distance(a, t) - self.distance(b, t)) / (2.0 * e);
        }
        let m = n.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.0 { n.map(|v| v / m) } else { n }
    }
    /// Hessian `∂²d/∂x_a∂x_b` of the signed distance at `x` (1/length), by central differences of
    /// step `h` unless the shape knows better. For an exact distance its eigenvalues across the
    /// normal are the principal curvatures of the level set through `x`, positive where the body is
    /// convex; the surface elements take the area of offset surfaces from it
    /// ([`crate::forces::surface_elements`]). The step `h` (the cell size) smooths the kinks a
    /// polygonal or meshed surface leaves in its distance.
    fn distance_hessian(&self, x: [f64; D], t: f64, h: f64) -> [[f64; D]; D] {
        let at = |shift: &[(usize, f64)]| {
            let mut y = x;
            for &(d, s) in shift {
                y[d] += s * h;
            }
            self.distance(y, t)
        };
        let centre = self.distance(x, t);
        let mut hess = [[0.0; D]; D];
        for a in 0..D {
            hess[a][a] = (at(&[(a, 1.0)]) - 2.0 * centre + at(&[(a, -1.0)])) / (h * h);
            for b in 0..a {
                let v = (at(&[(a, 1.0), (b, 1.0)])
                    - at(&[(a, 1.0), (b, -1.0)])
                    - at(&[(a, -1.0), (b, 1.0)])
                    + at(&[(a, -1.0), (b, -1.0)]))
                    / (4.0 * h * h);
                hess[a][b] = v;
                hess[b][a] = v;
            }
        }
        hess
    }
    /// Whether this shape's [`Body::distance_hessian`] is [`differenced_normals`] of
    /// [`Body::normal`] at `x ± h e_b`: then a caller that has the normals of a grid's cells (step
    /// `h` apart) forms it from those instead of six more normal searches per cell.
    fn hessian_from_normals(&self) -> bool {
        false
    }
}

/// The symmetrised central difference of step `h` of the unit normal, `½(∂n_a/∂x_b + ∂n_b/∂x_a)`
/// (1/length), from `normal(b, side)`: the normal at `x − h e_b` (side 0) and `x + h e_b` (side 1).
/// The Hessian of an exact signed distance, for shapes whose normal is cheaper than two more
/// distance searches per direction.
pub fn differenced_normals<const D: usize>(
    h: f64,
    normal: impl Fn(usize, usize) -> [f64; D],
) -> [[f64; D]; D] {
    let dn: [[f64; D]; D] = std::array::from_fn(|b| {
        let (nm, np) = (normal(b, 0), normal(b, 1));
        std::array::from_fn(|a| (np[a] - nm[a]) / (2.0 * h))
    });
    std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (dn[b][a] + dn[a][b])))
}

/// Prescribed rigid translation of a body's reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Translation<const D: usize> {
    /// Never moves.
    Fixed,
    /// Constant velocity (velocity units).
    Uniform {
        /// Velocity vector.
        velocity: [f64; D],
    },
    /// From rest at t = 0 with constant acceleration (length/time²).
    Accelerating {
        /// Acceleration vector.
        acceleration: [f64; D],
    },
    /// Harmonic oscillation `x = amplitude · sin(2π f t)`.
    Oscillating {
        /// Amplitude vector (length units).
        amplitude: [f64; D],
        /// Frequency (1/time).
        frequency: f64,
    },
}

impl<const D: usize> Translation<D> {
    /// Displacement from the initial position at time `t`.
    pub fn displacement(&self, t: f64) -> [f64; D] {
        match *self {
            Self::Fixed => [0.0; D],
            Self::Uniform { velocity } => velocity.map(|v| v * t),
            Self::Accelerating { acceleration } => acceleration.map(|a| 0.5 * a * t * t),
            Self::Oscillating {
                amplitude,
                frequency,
            } => amplitude.map(|a| a * (2.0 * PI * frequency * t).sin()),
        }
    }

    /// Velocity at time `t`.
    pub fn velocity(&self, t: f64) -> [f64; D] {
        match *self {
            Self::Fixed => [0.0; D],
            Self::Uniform { velocity } => velocity,
            Self::Accelerating { acceleration } => acceleration.map(|a| a * t),
            Self::Oscillating {
                amplitude,
                frequency,
            } => {
                let w = 2.0 * PI * frequency;
                amplitude.map(|a| a * w * (w * t).cos())
            }
        }
    }

    /// Whether the body moves at all.
    pub fn is_moving(&self) -> bool {
        !matches!(self, Self::Fixed)
    }
}

/// A circle (2D) or sphere (3D) in rigid translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball<const D: usize> {
    /// Centre at t = 0 (length units).
    pub centre: [f64; D],
    /// Radius (length units).
    pub radius: f64,
    /// How the centre moves.
    pub motion: Translation<D>,
}

impl<const D: usize> Ball<D> {
    /// Centre at time `t`.
    pub fn centre_at(&self, t: f64) -> [f64; D] {
        let s = self.motion.displacement(t);
        std::array::from_fn(|d| self.centre[d] + s[d])
    }
}

impl<const D: usize> Body<D> for Ball<D> {
    fn distance(&self, x: [f64; D], t: f64) -> f64 {
        let c = self.centre_at(t);
        (0..D).map(|d| (x[d] - c[d]).powi(2)).sum::<f64>().sqrt() - self.radius
    }

    fn velocity(&self, _x: [f64; D], t: f64) -> [f64; D] {
        self.motion.velocity(t)
    }

    fn bounds(&self, t: f64) -> ([f64; D], [f64; D]) {
        let c = self.centre_at(t);
        (c.map(|v| v - self.radius), c.map(|v| v + self.radius))
    }

    fn centre(&self, t: f64) -> [f64; D] {
        self.centre_at(t)
    }

    fn normal(&self, x: [f64; D], t: f64, _h: f64) -> [f64; D] {
        let c = self.centre_at(t);
        let r: [f64; D] = std::array::from_fn(|d| x[d] - c[d]);
        let m = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.0 { r.map(|v| v / m) } else { r }
    }

    /// Exact: `(I − r̂ r̂ᵀ)/r` at distance `r` from the centre (zero at the centre itself).
    fn distance_hessian(&self, x: [f64; D], t: f64, _h: f64) -> [[f64; D]; D] {
        let c = self.centre_at(t);
        let r: [f64; D] = std::array::from_fn(|d| x[d] - c[d]);
        let m = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m == 0.0 {
            return [[0.0; D]; D];
        }
        std::array::from_fn(|a| {
            std::array::from_fn(|b| (if a == b { 1.0 } else { 0.0 } - r[a] * r[b] / (m * m)) / m)
        })
    }
}

/// Zeroth BDIM moment: the fluid fraction of a face at signed distance `d` for kernel half-width `eps`.
#[inline]
pub fn mu0(d: f64, eps: f64) -> f64 {
    let s = (d / eps).clamp(-1.0, 1.0);
    0.5 + 0.5 * s + (PI * s).sin() / (2.0 * PI)
}

/// First BDIM moment (length units): weight of the normal-derivative correction.
#[inline]
pub fn mu1(d: f64, eps: f64) -> f64 {
    let s = (d / eps).clamp(-1.0, 1.0);
    eps * (0.25 * (1.0 - s * s) - (s * (PI * s).sin() + (1.0 + (PI * s).cos()) / PI) / (2.0 * PI))
}

/// Smoothed surface delta `dμ₀/dd` (1/length): the surface weight of a point at distance `d`.
#[inline]
pub fn surface_delta(d: f64, eps: f64) -> f64 {
    if d.abs() >= eps {
        0.0
    } else {
        (1.0 + (PI * d / eps).cos()) / (2.0 * eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_moments_are_continuous_and_bounded() {
        let eps = 2.0;
        assert!((mu0(-eps, eps)).abs() < 1e-15);
        assert!((mu0(eps, eps) - 1.0).abs() < 1e-15);
        assert!((mu0(0.0, eps) - 0.5).abs() < 1e-15);
        assert!(mu1(eps, eps).abs() < 1e-15 && mu1(-eps, eps).abs() < 1e-15);
        // The delta integrates to one over the band.
        let n = 10_000;
        let s: f64 = (0..n)
            .map(|k| surface_delta(-eps + (k as f64 + 0.5) * 2.0 * eps / n as f64, eps))
            .sum::<f64>()
            * 2.0
            * eps
            / n as f64;
        assert!((s - 1.0).abs() < 1e-6);
    }

    /// A ball that answers only the required methods, so the trait's defaults are used.
    struct Plain(Ball<3>);

    impl Body<3> for Plain {
        fn distance(&self, x: [f64; 3], t: f64) -> f64 {
            self.0.distance(x, t)
        }
        fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
            self.0.velocity(x, t)
        }
        fn bounds(&self, t: f64) -> ([f64; 3], [f64; 3]) {
            self.0.bounds(t)
        }
    }

    #[test]
    fn the_difference_hessian_of_a_sphere_is_its_exact_one() {
        let ball = Ball::<3> {
            centre: [0.1, -0.2, 0.3],
            radius: 0.5,
            motion: Translation::Fixed,
        };
        let h = 0.05;
        for x in [[0.7, -0.2, 0.3], [0.5, 0.2, 0.6], [-0.2, -0.5, -0.1]] {
            let exact = ball.distance_hessian(x, 0.0, h);
            let differences = Plain(ball).distance_hessian(x, 0.0, h);
            let r = ball.distance(x, 0.0) + ball.radius;
            // Curvature of the level set through x in both directions across the normal.
            let trace: f64 = (0..3).map(|a| exact[a][a]).sum();
            assert!((trace - 2.0 / r).abs() < 1e-12, "trace {trace} at r = {r}");
            for a in 0..3 {
                for b in 0..3 {
                    let e = (differences[a][b] - exact[a][b]).abs();
                    assert!(
                        e < 5e-3 / r,
                        "{a}{b}: {} vs {}",
                        differences[a][b],
                        exact[a][b]
                    );
                }
            }
        }
    }

    #[test]
    fn ball_distance_and_motion() {
        let b = Ball::<2> {
            centre: [1.0, 2.0],
            radius: 0.5,
            motion: Translation::Accelerating {
                acceleration: [2.0, 0.0],
            },
        };
        assert!((b.distance([1.0, 2.0], 0.0) + 0.5).abs() < 1e-15);
        assert!((b.distance([2.0, 2.0], 1.0) + 0.5).abs() < 1e-15);
        assert_eq!(b.velocity([0.0, 0.0], 0.5), [1.0, 0.0]);
    }
}
