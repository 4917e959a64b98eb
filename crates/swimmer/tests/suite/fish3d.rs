//! The 3D fish: elliptic sections along the bending midline, checked against the straight body's
//! closed-form volume, its surface points and the properties the 2D fish already guarantees.

use flow::Body;
use swimmer::{Fish, FishShape, Height, Pose, Profile, Undulation};

const LENGTH: f64 = 0.02;

fn shape(alpha: f64, segments: usize) -> FishShape {
    let u = Undulation::continuous(10.0, alpha).unwrap();
    FishShape::new(Profile::carangiform(), u, LENGTH, segments)
        .unwrap()
        .with_height(Height::carangiform())
        .unwrap()
}

fn placed(alpha: f64, t: f64) -> (Fish, Pose) {
    let pose = Pose {
        centre: [0.003, -0.001],
        heading: 0.4,
    };
    (Fish::new(&shape(alpha, 256), pose, t), pose)
}

/// The lab point at angle `th` round the elliptic section (semi-axes `w` across, `h` up) of the
/// midline point `p` of a fish placed at `pose`.
fn surface_point(pose: &Pose, p: &swimmer::MidlinePoint, w: f64, h: f64, th: f64) -> [f64; 3] {
    let lateral = w * th.cos();
    let q = pose.to_lab([
        p.position[0] + lateral * p.normal()[0],
        p.position[1] + lateral * p.normal()[1],
    ]);
    [q[0], q[1], h * th.sin()]
}

#[test]
fn the_volume_is_the_straight_bodys_and_does_not_change_as_it_bends() {
    let sh = shape(0.2, 400);
    let exact = sh.straight_body().unwrap().volume();
    let v0 = sh.at(0.0).measure();
    // Trapezoid rule on 400 nodes against the graded 20,000-point rule: the round snout's sqrt
    // profile makes the trapezoid rule converge at order 1.5.
    assert!((v0 - exact).abs() < 2e-4 * exact, "{v0} vs {exact}");
    for t in [0.013, 0.047] {
        let d = sh.at(t);
        assert!((d.measure() - v0).abs() <= 1e-14 * v0);
        let pts = d.material_points(3);
        let mass: f64 = pts.iter().map(|m| m.rest_measure).sum();
        assert!((mass - v0).abs() <= 1e-13 * v0);
        let (net, scale) = crate::deformation_momentum(&pts);
        assert!(
            net[0].hypot(net[1]) <= 1e-13 * scale,
            "net momentum {net:?}"
        );
    }
}

#[test]
fn the_bent_surface_is_at_distance_zero_and_its_normal_leads_away() {
    let (fish, pose) = placed(0.2, 0.031);
    let t = fish.time();
    let d = fish.deformation();
    let (ml, w, h) = (d.midline(), d.half_widths(), d.half_heights());
    for k in (8..ml.len() - 8).step_by(23) {
        let p = &ml[k];
        for th in [0.3, 1.1, 2.5, 4.0] {
            let x = surface_point(&pose, p, w[k], h[k], th);
            let dist = Body::<3>::distance(&fish, x, t);
            // The polyline midline is within O(κ ds²) of the smooth one: κ ≤ 1.5/L and
            // ds = L/256 give 2.3e-5 L.
            assert!(dist.abs() < 2.5e-5 * LENGTH, "s {}, θ {th}: {dist}", p.s);
            let n = Body::<3>::normal(&fish, x, t, 1e-4 * LENGTH);
            assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-12);
            let off = 0.2 * w[k].min(h[k]);
            let out = [x[0] + off * n[0], x[1] + off * n[1], x[2] + off * n[2]];
            let d_out = Body::<3>::distance(&fish, out, t);
            // Bending changes the distance by O(κ d²): κ ≤ 1.5/L for α = 0.2 here.
            assert!(
                (d_out - off).abs() < 0.02 * off,
                "s {}, θ {th}: {d_out} vs {off}",
                p.s
            );
        }
    }
}

/// A 40 × 12 × 8 lattice over the fish's bounding box widened by `2r` on every side.
fn lattice(fish: &Fish, r: f64) -> Vec<[f64; 3]> {
    let (lo, hi) = Body::<3>::bounds(fish, fish.time());
    let mut out = Vec::new();
    for i in 0..40 {
        for j in 0..12 {
            for k in 0..8 {
                out.push([
                    lo[0] - 2.0 * r + (hi[0] - lo[0] + 4.0 * r) * (i as f64 + 0.37) / 40.0,
                    lo[1] - 2.0 * r + (hi[1] - lo[1] + 4.0 * r) * (j as f64 + 0.61) / 12.0,
                    lo[2] - 2.0 * r + (hi[2] - lo[2] + 4.0 * r) * (k as f64 + 0.53) / 8.0,
                ]);
            }
        }
    }
    out
}

#[test]
fn a_limited_distance_is_exact_near_the_surface_and_keeps_its_sign_away_from_it() {
    let (fish, _) = placed(0.11, 0.02);
    let t = fish.time();
    let r = LENGTH / 64.0;
    let mut near = 0;
    for x in lattice(&fish, r) {
        let exact = Body::<3>::distance(&fish, x, t);
        let limited = Body::<3>::distance_within(&fish, x, t, r);
        if exact.abs() < r {
            near += 1;
            // Both searches end on the same minimum, to their tolerance of about 1e-6 L.
            assert!(
                (limited - exact).abs() < 1e-6 * LENGTH,
                "{x:?}: {limited} vs {exact}"
            );
        } else {
            assert!(limited.abs() >= r && limited.signum() == exact.signum());
        }
    }
    assert!(near > 50, "only {near} points near the surface");
}

#[test]
fn the_velocity_is_the_2d_fishs_at_every_height() {
    let (fish, pose) = placed(0.2, 0.017);
    let t = fish.time();
    let d = fish.deformation();
    for m in d.material_points(3).iter().step_by(17) {
        let q = pose.to_lab(m.position);
        let v2 = Body::<2>::velocity(&fish, q, t);
        for z in [-0.001, 0.0, 0.0007] {
            let v3 = Body::<3>::velocity(&fish, [q[0], q[1], z], t);
            assert_eq!([v3[0], v3[1], v3[2]], [v2[0], v2[1], 0.0]);
        }
    }
}

#[test]
fn a_height_that_vanishes_before_the_tail_is_refused_by_name() {
    let u = Undulation::continuous(10.0, 0.1).unwrap();
    let mut h = Height::carangiform();
    h.half_span = 0.45;
    let err = FishShape::new(Profile::carangiform(), u, LENGTH, 64)
        .unwrap()
        .with_height(h)
        .unwrap_err();
    assert!(err.to_string().starts_with("height.half_span"), "{err}");
}

/// The fish's distance alone, so that the trait's reference Hessian (differences of the distance)
/// applies to it.
struct DistanceOnly<'a>(&'a Fish);

impl Body<3> for DistanceOnly<'_> {
    fn distance(&self, x: [f64; 3], t: f64) -> f64 {
        Body::<3>::distance(self.0, x, t)
    }
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        Body::<3>::velocity(self.0, x, t)
    }
    fn bounds(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        Body::<3>::bounds(self.0, t)
    }
}

#[test]
fn the_hessian_from_normals_matches_the_reference_differences_of_the_distance() {
    // The straight body, whose distance is the Euclidean one (a bent body's is the straight body's
    // in midline coordinates, whose polyline has kinks that second differences pick up).
    let (fish, pose) = placed(0.0, 0.031);
    let t = fish.time();
    let d = fish.deformation();
    let (ml, w, h) = (d.midline(), d.half_widths(), d.half_heights());
    let step = LENGTH / 400.0;
    let mut worst: f64 = 0.0;
    for k in (16..ml.len() - 32).step_by(29) {
        let p = &ml[k];
        for th in [0.3, 1.4, 2.5, 4.0] {
            let x = surface_point(&pose, p, w[k], h[k], th);
            let n = Body::<3>::normal(&fish, x, t, step);
            let off = 0.3 * w[k].min(h[k]);
            let y = [x[0] + off * n[0], x[1] + off * n[1], x[2] + off * n[2]];
            let fast = Body::<3>::distance_hessian(&fish, y, t, step);
            let reference = Body::<3>::distance_hessian(&DistanceOnly(&fish), y, t, step);
            let norm = |m: [[f64; 3]; 3]| m.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
            let diff: [[f64; 3]; 3] =
                std::array::from_fn(|a| std::array::from_fn(|b| fast[a][b] - reference[a][b]));
            let rel = norm(diff) / norm(reference);
            worst = worst.max(rel);
            // Both are second differences of step h: their truncation errors differ by O((κh)²),
            // with κ ≈ |H| the level set's largest curvature, and the searches' tolerance of about
            // 1e-6 L in the distance enters as 1e-6 L / (h² |H|).
            let kh = norm(reference) * step;
            let noise = 1e-6 * LENGTH / (step * step * norm(reference));
            assert!(
                rel < 0.5 * kh * kh + noise,
                "s {}, θ {th}: {fast:?} vs {reference:?} ({rel:.4}, κh {kh:.3})",
                p.s
            );
        }
    }
    eprintln!("largest relative difference of the Hessians: {worst:.2e}");
}

#[test]
fn one_search_gives_the_limited_distance_and_near_the_surface_the_normal() {
    let (fish, _) = placed(0.11, 0.02);
    let t = fish.time();
    let r = LENGTH / 64.0;
    let (mut near, mut apart) = (0, 0.0f64);
    for x in lattice(&fish, r) {
        let (d, n) = Body::<3>::distance_normal_within(&fish, x, t, r, r);
        let limited = Body::<3>::distance_within(&fish, x, t, r);
        assert_eq!(d.to_bits(), limited.to_bits(), "{x:?}");
        assert_eq!(n.is_some(), d.abs() < r, "{x:?}: {d}");
        let Some(n) = n else { continue };
        near += 1;
        let own = Body::<3>::normal(&fish, x, t, r);
        let gap = (0..3).map(|a| (n[a] - own[a]).powi(2)).sum::<f64>().sqrt();
        apart = apart.max(gap);
    }
    // The limited and the unlimited search end on the same nearest point to their tolerance: the
    // normals differ by at most 2.6e-3 here (measured; the distances by about 1e-6 L).
    assert!(apart < 5e-3, "{apart}");
    assert!(near > 50, "only {near} points near the surface");
}
