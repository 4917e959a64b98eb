//! The straight 3D body: elliptic cross-sections of semi-axes w(s) (across) and h(s) (up) along a
//! straight midline, and its exact signed distance.
//!
//! The bent fish's distance is this one composed with the midline map (see [`crate::fish`]): a point
//! is given by its arc length s along the midline, its offset n along the midline's normal in the
//! horizontal plane and its height z, and the straight body is asked how far (s, n, z) is from its
//! surface. The composition is exact on the straight body and off by O(κ d²) in the bent one (κ the
//! midline's curvature, d the distance), so it stays second-order exact near the surface.

use crate::profile::{Height, Profile};

/// The straight body of length `length` (m) with half-width `profile` and height `height`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StraightBody {
    /// Lateral semi-axis w(s), body lengths.
    pub profile: Profile,
    /// Vertical semi-axis h(s), body lengths.
    pub height: Height,
    /// Body length L, m.
    pub length: f64,
}

/// Intervals the search window is sampled in before the parabolic refinement.
const WINDOW_INTERVALS: usize = 6;

/// The nearest surface point of a query point, in straight-body coordinates (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foot {
    /// Signed distance from the query point, m (negative inside).
    pub distance: f64,
    /// Arc length of the nearest section, m.
    pub s: f64,
    /// Lateral coordinate of the nearest point, m.
    pub n: f64,
    /// Vertical coordinate of the nearest point, m.
    pub z: f64,
}

impl StraightBody {
    /// The built-in body of length `length` (m): the carangiform width and the stefan height.
    pub fn carangiform(length: f64) -> Self {
        Self {
            profile: Profile::carangiform(),
            height: Height::carangiform(),
            length,
        }
    }

    /// Lateral semi-axis w(s), m, at arc length `s` (m).
    pub fn half_width(&self, s: f64) -> f64 {
        self.length * self.profile.half_width(s / self.length)
    }

    /// Vertical semi-axis h(s), m, at arc length `s` (m).
    pub fn half_height(&self, s: f64) -> f64 {
        self.length * self.height.half_height(s / self.length)
    }

    /// ∫₀ᴸ g(s) ds by the midpoint rule in u with s = L u² (graded towards the round snout,
    /// where w grows like sqrt(s)): 20,000 points.
    fn integrate(&self, g: impl Fn(f64) -> f64) -> f64 {
        let n = 20_000;
        let l = self.length;
        (0..n)
            .map(|k| {
                let u = (k as f64 + 0.5) / n as f64;
                g(l * u * u) * 2.0 * l * u / n as f64
            })
            .sum()
    }

    /// Volume ∫ π w h ds, m³.
    pub fn volume(&self) -> f64 {
        self.integrate(|s| std::f64::consts::PI * self.half_width(s) * self.half_height(s))
    }

    /// Wetted surface area ∫ (perimeter of the section) ds, m², the perimeter of each ellipse from
    /// Ramanujan's second approximation (relative error below 4e-5 at any eccentricity).
    pub fn wetted_area(&self) -> f64 {
        self.integrate(|s| {
            let (a, b) = (self.half_width(s), self.half_height(s));
            if a + b == 0.0 {
                return 0.0;
            }
            let l = ((a - b) / (a + b)).powi(2);
            std::f64::consts::PI * (a + b) * (1.0 + 3.0 * l / (10.0 + (4.0 - 3.0 * l).sqrt()))
        })
    }

    /// Whether (s, n, z) (m) lies inside the body.
    pub fn contains(&self, s: f64, n: f64, z: f64) -> bool {
        let (w, h) = (self.half_width(s), self.half_height(s));
        s > 0.0 && s < self.length && w > 0.0 && h > 0.0 && (n / w).powi(2) + (z / h).powi(2) < 1.0
    }

    /// The nearest point of the section at arc length `sigma` (m) to (n, z) (m): its (n, z) and
    /// the distance, unsigned.
    fn section_foot(&self, sigma: f64, n: f64, z: f64) -> (f64, f64, f64) {
        let (x, y, d) = ellipse_foot(
            n.abs(),
            z.abs(),
            self.half_width(sigma),
            self.half_height(sigma),
        );
        (x.copysign(n), y.copysign(z), d)
    }

    /// Signed distance (m, negative inside) of the point at arc length `s`, lateral offset `n` and
    /// height `z` (m) from the surface: see [`StraightBody::nearest`].
    pub fn distance(&self, s: f64, n: f64, z: f64, r: f64) -> f64 {
        self.far_distance(s, n, z, r)
            .unwrap_or_else(|| self.nearest(s, n, z, r).distance)
    }

    /// [`StraightBody::distance`] and the nearest surface point it searched for: none where a bound
    /// alone shows the point to be at least `r` (m) from the surface.
    pub fn distance_and_foot(&self, s: f64, n: f64, z: f64, r: f64) -> (f64, Option<Foot>) {
        match self.far_distance(s, n, z, r) {
            Some(d) => (d, None),
            None => {
                let foot = self.nearest(s, n, z, r);
                (foot.distance, Some(foot))
            }
        }
    }

    /// A signed distance of magnitude at least `r` (m) where a bound alone shows the point at arc
    /// length `s` (inside the body's length), offset `n` and height `z` to be that far from the
    /// surface, else `None`: with ρ² = (n/w)² + (z/h)² at the own section, the ellipse ρE widened by
    /// (|ρ − 1|) min(w, h) stays inside E (ρ < 1) or holds E (ρ > 1) (compare support functions), so
    /// the in-plane distance is at least that; the sections within `r` along the body differ from the
    /// own by at most [`StraightBody::change`], and those farther are `r` away along it. Most points
    /// the immersed boundary asks about (deep inside, or off the band) need no foot point then.
    fn far_distance(&self, s: f64, n: f64, z: f64, r: f64) -> Option<f64> {
        if !r.is_finite() || s <= 0.0 || s >= self.length {
            return None;
        }
        let (w, h) = (self.half_width(s), self.half_height(s));
        if w <= 0.0 || h <= 0.0 {
            return None;
        }
        let rho = ((n / w).powi(2) + (z / h).powi(2)).sqrt();
        let bound = (rho - 1.0).abs() * w.min(h);
        let (lo, hi) = ((s - r).max(0.0), (s + r).min(self.length));
        (bound - self.change(s, lo, hi) >= r).then_some(if rho < 1.0 { -bound } else { bound })
    }

    /// The nearest surface point of (s, n, z) (m) and its signed distance. Exact (to the search's
    /// tolerance) wherever the distance's magnitude is below `r` (m); elsewhere a distance of the
    /// right sign and magnitude at least `r`, with the nearest point of the own section (pass
    /// `f64::INFINITY` for the exact result everywhere).
    ///
    /// The distance is the least over the sections σ of g(σ) = sqrt((s − σ)² + e(σ)²), e(σ) the
    /// in-plane distance to the section's ellipse; the section at s (or the nearest end) bounds it
    /// from above, so only sections within that bound (or `r`) of s are searched: g² sampled on the
    /// window, then two parabolic steps around the least sample.
    pub fn nearest(&self, s: f64, n: f64, z: f64, r: f64) -> Foot {
        let l = self.length;
        let own = s.clamp(0.0, l);
        let foot = |sigma: f64| {
            let (fn_, fz, e) = self.section_foot(sigma, n, z);
            ((s - sigma).powi(2) + e * e, fn_, fz)
        };
        let first = foot(own);
        let bound = first.0.sqrt();
        let reach = bound.min(r);
        let (lo, hi) = ((s - reach).max(0.0), (s + reach).min(l));
        let sign = if self.contains(s, n, z) { -1.0 } else { 1.0 };
        let mut best = (first.0, own, first.1, first.2);
        // Sections of the window differ from the own one by at most `change` in either semi-axis,
        // and the distance to an ellipse moves by at most that much: the whole window is then at
        // least `bound − change` away, and a point that far beyond `r` needs no search.
        let far = reach == r && s == own && bound - self.change(s, lo, hi) >= r;
        if !far && hi > lo {
            let step = (hi - lo) / WINDOW_INTERVALS as f64;
            let mut samples = [(0.0, 0.0); WINDOW_INTERVALS + 1];
            for (k, slot) in samples.iter_mut().enumerate() {
                let sigma = lo + k as f64 * step;
                let (g, fn_, fz) = foot(sigma);
                *slot = (sigma, g);
                if g < best.0 {
                    best = (g, sigma, fn_, fz);
                }
            }
            let k = samples
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
                .map_or(0, |(k, _)| k)
                .clamp(1, WINDOW_INTERVALS - 1);
            let mut three = [samples[k - 1], samples[k], samples[k + 1]];
            for _ in 0..2 {
                let Some(v) = parabola_vertex(three) else {
                    break;
                };
                let (g, fn_, fz) = foot(v);
                if g < best.0 {
                    best = (g, v, fn_, fz);
                }
                // Keep the new point and its neighbours among the three.
                three = if v < three[1].0 {
                    [three[0], (v, g), three[1]]
                } else {
                    [three[1], (v, g), three[2]]
                };
                if three[1].1 > three[0].1.min(three[2].1) {
                    break;
                }
            }
        }
        Foot {
            distance: sign * best.0.sqrt(),
            s: best.1,
            n: best.2,
            z: best.3,
        }
    }

    /// The outward unit normal (s, n, z components) of the surface at its point (s, n, z) (m): the
    /// gradient of (n/w)² + (z/h)² − 1, the slopes of w and h by central differences.
    pub fn surface_normal(&self, s: f64, n: f64, z: f64) -> [f64; 3] {
        let e = 1e-6 * self.length;
        let (w, h) = (self.half_width(s), self.half_height(s));
        if w <= 0.0 || h <= 0.0 {
            let tip = if s < 0.5 * self.length { -1.0 } else { 1.0 };
            return [tip, 0.0, 0.0];
        }
        let slope = |f: &dyn Fn(f64) -> f64| (f(s + e) - f(s - e)) / (2.0 * e);
        let (dw, dh) = (
            slope(&|x| self.half_width(x)),
            slope(&|x| self.half_height(x)),
        );
        let g = [
            -2.0 * n * n * dw / w.powi(3) - 2.0 * z * z * dh / h.powi(3),
            2.0 * n / (w * w),
            2.0 * z / (h * h),
        ];
        let m = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        g.map(|v| v / m)
    }

    /// The largest change of either semi-axis (m) from the section at `s` to any section in
    /// `[lo, hi]` (m): both profiles rise to one peak and fall, so it is reached at an end of the
    /// window or at a peak inside it.
    fn change(&self, s: f64, lo: f64, hi: f64) -> f64 {
        let l = self.length;
        let p = &self.profile;
        // The snout circle peaks at its radius or where it ends, whichever comes first; the width
        // falls after the snout.
        let widest = [l * p.head_end.min(p.head_half_width), l * p.head_end];
        // The height peaks at its ellipse's centre and, with a fin, has a waist where the fin takes over.
        let centre = l * self.height.centre;
        let tallest = [centre, self.height.fin_waist().map_or(centre, |w| l * w)];
        let one = |f: &dyn Fn(f64) -> f64, peaks: [f64; 2]| {
            let at = f(s);
            let mut c = (f(lo) - at).abs().max((f(hi) - at).abs());
            for peak in peaks.into_iter().filter(|x| (lo..=hi).contains(x)) {
                c = c.max((f(peak) - at).abs());
            }
            c
        };
        one(&|x| self.half_width(x), widest).max(one(&|x| self.half_height(x), tallest))
    }
}

/// The vertex of the parabola through three points `(x, y)` with distinct increasing x, if it
/// opens upwards and lies between the outer two.
fn parabola_vertex(p: [(f64, f64); 3]) -> Option<f64> {
    let [(x0, y0), (x1, y1), (x2, y2)] = p;
    let (a, b) = ((x1 - x0) * (y1 - y2), (x1 - x2) * (y1 - y0));
    let den = a - b;
    if den == 0.0 || den.is_nan() {
        return None;
    }
    let v = x1 - 0.5 * ((x1 - x0) * a - (x1 - x2) * b) / den;
    (den < 0.0 && v > x0 && v < x2 && v != x1).then_some(v)
}

/// Distance from an axis, as a fraction of the semi-axis along it, below which [`ellipse_foot`]
/// treats a point as on the axis (the error it makes is of order this squared).
const AXIS: f64 = 1e-12;

/// The nearest point (x, y) to (p, q), p, q ≥ 0, on the ellipse x²/a² + y²/b² = 1 (a, b ≥ 0; a
/// zero semi-axis makes the ellipse a segment, both a point), and its distance.
///
/// The nearest point is (a² p/(t + a²), b² q/(t + b²)) for the root t of
/// F(t) = (a p/(t + a²))² + (b q/(t + b²))² − 1, which decreases and is convex for t > −min(a², b²):
/// Newton's method from a start where F ≥ 0 climbs to it monotonically. Points on an axis, where the
/// root can sit on the pole, are solved in closed form.
pub fn ellipse_foot(p: f64, q: f64, a: f64, b: f64) -> (f64, f64, f64) {
    if a < b {
        let (y, x, d) = ellipse_foot(q, p, b, a);
        return (x, y, d);
    }
    if b <= 1e-12 * a || a == 0.0 {
        let x = p.min(a);
        return (x, 0.0, (p - x).hypot(q));
    }
    if a - b <= 1e-12 * a {
        let r = p.hypot(q);
        return if r > 0.0 {
            (a * p / r, a * q / r, (r - a).abs())
        } else {
            (0.0, a, a)
        };
    }
    // Within round-off of an axis the point is on it: Newton's root would sit on the pole, where
    // t + b² (or t + a²) cancels to zero and the foot turns 0/0.
    if p <= AXIS * a {
        return (0.0, b, (q - b).abs());
    }
    let (a2, b2) = (a * a, b * b);
    if q <= AXIS * b {
        let x = a2 * p / (a2 - b2);
        return if x < a {
            let y = b * (1.0 - (x / a).powi(2)).sqrt();
            (x, y, (p - x).hypot(y))
        } else {
            (a, 0.0, (p - a).abs())
        };
    }
    let mut t = (a * p - a2).max(b * q - b2);
    for _ in 0..100 {
        let (ga, gb) = (a * p / (t + a2), b * q / (t + b2));
        let f = ga * ga + gb * gb - 1.0;
        let slope = -2.0 * (ga * ga / (t + a2) + gb * gb / (t + b2));
        let dt = -f / slope;
        if dt.is_nan() || dt <= 1e-15 * (t.abs() + b2) {
            break;
        }
        t += dt;
    }
    let (x, y) = (a2 * p / (t + a2), b2 * q / (t + b2));
    (x, y, ((p - x).powi(2) + (q - y).powi(2)).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance to the ellipse by brute force over 200,000 points of its boundary.
    fn brute_ellipse(p: f64, q: f64, a: f64, b: f64) -> f64 {
        let n = 200_000;
        (0..n)
            .map(|k| {
                let th = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
                (p - a * th.cos()).hypot(q - b * th.sin())
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn ellipse_distance_matches_brute_force_inside_outside_and_on_the_axes() {
        let cases = [
            (0.3, 0.2, 1.0, 0.5),
            (1.5, 0.7, 1.0, 0.5),
            (0.1, 0.01, 1.0, 0.3),
            (0.2, 0.0, 1.0, 0.3),
            (0.95, 0.0, 1.0, 0.3),
            (0.0, 0.1, 1.0, 0.3),
            (0.4, 2.0, 0.3, 1.0),
            (0.01, 0.02, 0.04, 0.08),
            (0.7, 0.7, 0.5, 0.5),
        ];
        for (p, q, a, b) in cases {
            let (x, y, d) = ellipse_foot(p, q, a, b);
            assert!(((x / a).powi(2) + (y / b).powi(2) - 1.0).abs() < 1e-12);
            let e = brute_ellipse(p, q, a, b);
            // The brute force is within a·(π/200,000)²/2 of the exact distance from above.
            assert!(
                (d - e).abs() < 1e-9 && d <= e + 1e-12,
                "({p}, {q}) on ({a}, {b}): {d} vs {e}"
            );
        }
        assert_eq!(ellipse_foot(0.5, 0.2, 1.0, 0.0), (0.5, 0.0, 0.2));
        assert!((ellipse_foot(1.3, 0.4, 1.0, 0.0).2 - 0.5).abs() < 1e-15);
    }

    #[test]
    fn points_within_round_off_of_an_axis_have_the_axis_foot() {
        // Inside, near the major axis (the foot off the axis, the root at the pole) and near the
        // minor one, in both orders of the semi-axes: a few ulps off the axis as a refined grid's
        // faces put them, as well as on it.
        for (a, b) in [(1.0, 0.5), (0.5, 1.0)] {
            for off in [0.0, 6.8e-20, 1e-16] {
                for (p, q) in [(0.2, off), (off, 0.3), (0.05, off)] {
                    let (x, y, d) = ellipse_foot(p, q, a, b);
                    assert!(
                        x.is_finite() && y.is_finite() && d.is_finite(),
                        "({p}, {q})"
                    );
                    let e = brute_ellipse(p, q, a, b);
                    assert!((d - e).abs() < 1e-9, "({p}, {q}) on ({a}, {b}): {d} vs {e}");
                }
            }
        }
    }

    fn body() -> StraightBody {
        StraightBody::carangiform(1.0)
    }

    /// The stefan body with a caudal fin from 0.8 L, 0.2 L tall at the tail.
    fn finned_body() -> StraightBody {
        StraightBody {
            height: Height {
                fin: Some(crate::profile::CaudalFin {
                    start: 0.8,
                    half_height: 0.1,
                }),
                ..Height::carangiform()
            },
            ..body()
        }
    }

    /// The distance to the body by brute force over a dense net of surface points (s graded
    /// towards the round snout), signed by [`StraightBody::contains`].
    fn brute_body(b: &StraightBody, s: f64, n: f64, z: f64) -> f64 {
        let (ns, nt) = (3000, 720);
        let mut best = f64::INFINITY;
        for i in 0..=ns {
            let u = i as f64 / ns as f64;
            let sigma = if u < 0.5 {
                0.16 * (2.0 * u).powi(2)
            } else {
                0.16 + 0.84 * (2.0 * u - 1.0)
            };
            let (w, h) = (b.half_width(sigma), b.half_height(sigma));
            for k in 0..nt {
                let th = 2.0 * std::f64::consts::PI * k as f64 / nt as f64;
                let d2 =
                    (s - sigma).powi(2) + (n - w * th.cos()).powi(2) + (z - h * th.sin()).powi(2);
                best = best.min(d2);
            }
        }
        let d = best.sqrt();
        if b.contains(s, n, z) { -d } else { d }
    }

    #[test]
    fn straight_body_distance_matches_brute_force_near_the_surface() {
        let b = body();
        let points = [
            (0.5, 0.03, 0.01),
            (0.5, 0.0, 0.09),
            (0.3, 0.02, 0.05),
            (0.02, 0.01, 0.0),
            (-0.01, 0.0, 0.005),
            (0.003, 0.0, 0.0),
            (0.97, 0.0, 0.01),
            (1.01, 0.001, 0.01),
            (0.9, 0.01, 0.03),
            (0.7, -0.05, -0.02),
        ];
        assert_matches_brute_force(&b, &points);
    }

    /// The distance of each point against [`brute_body`]: the net's spacing (≤ 0.001 in s, 0.5°
    /// round) bounds the brute force's error; the search itself is exact to about 1e-6 L even at the
    /// round snout.
    fn assert_matches_brute_force(b: &StraightBody, points: &[(f64, f64, f64)]) {
        for &(s, n, z) in points {
            let d = b.distance(s, n, z, f64::INFINITY);
            let e = brute_body(b, s, n, z);
            assert!(
                (d - e).abs() < 2e-4 && d.abs() <= e.abs() + 1e-6,
                "({s}, {n}, {z}): {d} vs {e}"
            );
        }
    }

    #[test]
    fn finned_body_distance_matches_brute_force_near_the_fin() {
        let b = finned_body();
        let points = [
            (0.95, 0.002, 0.08),
            (0.99, 0.0, 0.105),
            (1.004, 0.001, 0.09),
            (0.83, 0.01, 0.07),
            (0.81, 0.02, 0.0),
            (0.9, -0.004, -0.06),
            (0.7, 0.0, 0.075),
        ];
        assert_matches_brute_force(&b, &points);
    }

    #[test]
    fn a_limited_search_on_the_finned_body_is_exact_below_its_radius() {
        let b = finned_body();
        let r = 0.01;
        // A lattice over the tail, where the fin makes the height grow towards the tail.
        for i in 0..=40 {
            for j in 0..=8 {
                for k in 0..=24 {
                    let (s, n, z) = (
                        0.7 + 0.32 * i as f64 / 40.0,
                        0.04 * j as f64 / 8.0,
                        0.13 * k as f64 / 24.0,
                    );
                    let exact = b.distance(s, n, z, f64::INFINITY);
                    let limited = b.distance(s, n, z, r);
                    if exact.abs() < r {
                        assert!(
                            (limited - exact).abs() < 1e-9,
                            "({s}, {n}, {z}): {limited} vs {exact}"
                        );
                    } else {
                        assert!(
                            limited.abs() >= r && limited.signum() == exact.signum(),
                            "({s}, {n}, {z}): {limited} vs {exact}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn points_on_the_surface_normal_are_their_offset_away() {
        let b = body();
        for (s, th) in [
            (0.3, 0.4),
            (0.5, 1.2),
            (0.75, 2.0),
            (0.9, 0.1),
            (0.97, 1.4),
            (0.06, 0.7),
        ] {
            let (w, h) = (b.half_width(s), b.half_height(s));
            let (n, z) = (w * f64::cos(th), h * f64::sin(th));
            let normal = b.surface_normal(s, n, z);
            // Inward, stay well inside the section's smallest radius of curvature, min²/max.
            let inward = 0.5 * w.min(h).powi(2) / w.max(h);
            for delta in [-inward, -0.3 * inward, 0.0005, 0.002, 0.006] {
                let q = [
                    s + delta * normal[0],
                    n + delta * normal[1],
                    z + delta * normal[2],
                ];
                let foot = b.nearest(q[0], q[1], q[2], f64::INFINITY);
                assert!(
                    (foot.distance - delta).abs() < 1e-8,
                    "s {s}, θ {th}, offset {delta}: {}",
                    foot.distance
                );
                assert!(
                    (foot.s - s).abs() < 1e-5
                        && (foot.n - n).abs() < 1e-5
                        && (foot.z - z).abs() < 1e-5
                );
            }
        }
    }

    #[test]
    fn a_limited_search_is_exact_below_its_radius_and_keeps_the_sign_beyond() {
        let b = body();
        for (s, n, z) in [
            (0.5, 0.0, 0.0),
            (0.5, 0.3, 0.0),
            (0.5, 0.041, 0.0),
            (1.2, 0.0, 0.0),
        ] {
            let exact = b.distance(s, n, z, f64::INFINITY);
            let r = 0.01;
            let limited = b.distance(s, n, z, r);
            if exact.abs() < r {
                assert_eq!(limited, exact);
            } else {
                assert!(
                    limited.abs() >= r && limited.signum() == exact.signum(),
                    "{limited} {exact}"
                );
            }
        }
    }
}
