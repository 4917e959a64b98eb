//! The deformed body and its signed distance, checked against independent computations.

use flow::Body;
use std::f64::consts::PI;
use swimmer::kinematics::DEFAULT_WAVELENGTH;
use swimmer::{Envelope, Fish, FishShape, Pose, Profile, SwimmerError, Undulation};

const LENGTH: f64 = 0.02;

fn shape(alpha: f64, segments: usize) -> FishShape {
    let u = Undulation::continuous(10.0, alpha).unwrap();
    FishShape::new(Profile::carangiform(), u, LENGTH, segments).unwrap()
}

fn sum2(it: impl Iterator<Item = [f64; 2]>) -> [f64; 2] {
    it.fold([0.0; 2], |a, v| [a[0] + v[0], a[1] + v[1]])
}

#[test]
fn invalid_shapes_name_their_field() {
    let u = Undulation::continuous(10.0, 0.1).unwrap();
    let field = |r: Result<FishShape, SwimmerError>| match r {
        Err(SwimmerError::Invalid { field, .. }) => field,
        Err(e) => format!("another error: {e}"),
        Ok(_) => String::from("accepted"),
    };
    assert_eq!(
        field(FishShape::new(Profile::carangiform(), u, 0.0, 64)),
        "fish.length"
    );
    assert_eq!(
        field(FishShape::new(Profile::carangiform(), u, 0.02, 8)),
        "fish.segments"
    );
    let mut bad = u;
    bad.frequency = -1.0;
    assert_eq!(
        field(FishShape::new(Profile::carangiform(), bad, 0.02, 64)),
        "kinematics.frequency"
    );
}

#[test]
fn deformation_is_centred_and_carries_no_momentum() {
    let sh = shape(0.2, 200);
    for t in [0.0, 0.013, 0.071] {
        let d = sh.at(t);
        for across in [2, 3, 6] {
            let pts = d.material_points(across);
            let area: f64 = pts.iter().map(|m| m.measure).sum();
            let mass: f64 = pts.iter().map(|m| m.rest_measure).sum();
            // The weights are the same trapezoid-times-Gauss rule as the area itself.
            assert!((area - d.measure()).abs() <= 1e-14 * d.measure());
            assert!((mass - d.measure()).abs() <= 1e-14 * d.measure());
            // Position, velocity and acceleration are at most linear in n, so Gauss–Legendre with
            // ≥ 2 points across integrates their mass-weighted sums exactly and the sums vanish to
            // round-off relative to the sums of their magnitudes.
            for (what, f) in [
                (
                    "position",
                    (|m: &swimmer::MaterialPoint| m.position) as fn(&_) -> [f64; 2],
                ),
                ("velocity", |m| m.velocity),
                ("acceleration", |m| m.acceleration),
            ] {
                let net = sum2(pts.iter().map(|m| f(m).map(|v| v * m.rest_measure)));
                let scale: f64 = pts
                    .iter()
                    .map(|m| m.rest_measure * f(m)[0].hypot(f(m)[1]))
                    .sum();
                assert!(
                    net[0].hypot(net[1]) <= 1e-13 * scale,
                    "t {t}, across {across}: net {what} {net:?} vs {scale}"
                );
            }
        }
    }
}

#[test]
fn material_rates_match_differences_in_time() {
    // In the snout frame (relative + centroid) material points at fixed (s, n) move with the reported
    // velocity and acceleration: checks Ṅ = −θ̇T and N̈ = −θ̈T − θ̇²N across the width.
    let sh = shape(0.15, 64);
    let (t, h) = (0.0237, 1e-5);
    let raw = |t: f64,
               f: fn(&swimmer::MaterialPoint) -> [f64; 2],
               c: fn(&swimmer::Deformation) -> [f64; 2]| {
        let d = sh.at(t);
        let shift = c(&d);
        d.material_points(3)
            .iter()
            .map(|m| [f(m)[0] + shift[0], f(m)[1] + shift[1]])
            .collect::<Vec<_>>()
    };
    let pos = |t| raw(t, |m| m.position, |d| d.centroid_from_snout());
    let vel = |t| raw(t, |m| m.velocity, |d| d.centroid_velocity());
    let acc = |t| raw(t, |m| m.acceleration, |d| d.centroid_acceleration());
    let d4 = |f: &dyn Fn(f64) -> Vec<[f64; 2]>| {
        let (a, b, c, e) = (f(t - 2.0 * h), f(t - h), f(t + h), f(t + 2.0 * h));
        (0..a.len())
            .map(|k| {
                std::array::from_fn(|i| {
                    (a[k][i] - 8.0 * b[k][i] + 8.0 * c[k][i] - e[k][i]) / (12.0 * h)
                })
            })
            .collect::<Vec<[f64; 2]>>()
    };
    for (exact, fd, scale) in [(vel(t), d4(&pos), 1.0), (acc(t), d4(&vel), 100.0)] {
        for (e, f) in exact.iter().zip(&fd) {
            for i in 0..2 {
                assert!((e[i] - f[i]).abs() < 1e-7 * scale, "{e:?} vs {f:?}");
            }
        }
    }
}

#[test]
fn motion_relative_to_the_centre_of_mass_is_the_rate_of_the_relative_position() {
    // The reported relative velocity and acceleration are the time derivatives of the relative
    // position and velocity: the centre of mass moves with the mean velocity of the material.
    let sh = shape(0.2, 64);
    let (t, h) = (0.0311, 1e-5);
    let at = |t: f64, f: fn(&swimmer::MaterialPoint) -> [f64; 2]| {
        sh.at(t)
            .material_points(3)
            .iter()
            .map(f)
            .collect::<Vec<_>>()
    };
    let d4 = |f: fn(&swimmer::MaterialPoint) -> [f64; 2]| {
        let (a, b, c, e) = (
            at(t - 2.0 * h, f),
            at(t - h, f),
            at(t + h, f),
            at(t + 2.0 * h, f),
        );
        (0..a.len())
            .map(|k| {
                std::array::from_fn(|i| {
                    (a[k][i] - 8.0 * b[k][i] + 8.0 * c[k][i] - e[k][i]) / (12.0 * h)
                })
            })
            .collect::<Vec<[f64; 2]>>()
    };
    let vel = at(t, |m| m.velocity);
    let acc = at(t, |m| m.acceleration);
    let vel_scale = vel.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    let acc_scale = acc.iter().map(|v| v[0].hypot(v[1])).fold(0.0, f64::max);
    for (exact, fd, scale) in [
        (&vel, d4(|m| m.position), vel_scale),
        (&acc, d4(|m| m.velocity), acc_scale),
    ] {
        for (e, f) in exact.iter().zip(&fd) {
            for i in 0..2 {
                assert!((e[i] - f[i]).abs() < 1e-8 * scale, "{e:?} vs {f:?}");
            }
        }
    }
}

#[test]
fn areas_and_moments_match_the_profile() {
    let p = Profile::carangiform();
    let exact = p.area() * LENGTH * LENGTH;
    let err = |n: usize| {
        let d = shape(0.0, n).at(0.0);
        // A straight body's outline polygon is the trapezoid rule itself.
        assert!((d.outline_area() - d.measure()).abs() <= 1e-14 * exact);
        (d.measure() - exact).abs() / exact
    };
    let (e1, e2) = (err(200), err(400));
    // The trapezoid rule converges at least like n^-1.5 (the square-root snout), here from below 1e-3.
    assert!(e1 < 1e-3 && e2 < e1 / 2.0f64.powf(1.4), "{e1} {e2}");

    // Polar moment of the straight body: J = ∫ 2w (s − s_c)² + (2/3) w³ ds, computed on a graded grid.
    let d = shape(0.0, 400).at(0.0);
    let n = 400_000;
    let (mut a, mut m1, mut m2, mut w3) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..n {
        let u = (k as f64 + 0.5) / n as f64;
        let (s, ds) = (u * u, 2.0 * u / n as f64);
        let w = p.half_width(s);
        a += 2.0 * w * ds;
        m1 += 2.0 * w * s * ds;
        m2 += 2.0 * w * s * s * ds;
        w3 += 2.0 / 3.0 * w * w * w * ds;
    }
    let sc = m1 / a;
    let j = (m2 - a * sc * sc + w3) * LENGTH.powi(4);
    assert!(
        (d.polar_moment() - j).abs() < 1e-3 * j,
        "J {} vs {j}",
        d.polar_moment()
    );
    assert!((d.centroid_from_snout()[0] - sc * LENGTH).abs() < 1e-3 * LENGTH);
    assert!(d.centroid_from_snout()[1].abs() < 1e-15);
}

#[test]
fn outline_area_stays_close_to_the_constant_body_area() {
    // The body area ∫2w ds is the same at every instant; the chord polygon of the curved outline differs
    // from it by O(κ w Δs²) per segment.
    let sh = shape(0.22, 400);
    let a0 = sh.at(0.0).measure();
    for k in 0..20 {
        let d = sh.at(k as f64 * 0.0051);
        assert!((d.measure() - a0).abs() < 1e-14 * a0);
        assert!(
            (d.outline_area() / a0 - 1.0).abs() < 1e-4,
            "{}",
            d.outline_area() / a0
        );
    }
}

/// Distance to the polygon by brute force, sign by the crossing number.
fn brute_distance(poly: &[[f64; 2]], x: [f64; 2]) -> f64 {
    let m = poly.len();
    let mut best = f64::INFINITY;
    let mut inside = false;
    for i in 0..m {
        let (a, b) = (poly[i], poly[(i + 1) % m]);
        let d = [b[0] - a[0], b[1] - a[1]];
        let w = [x[0] - a[0], x[1] - a[1]];
        let l2 = d[0] * d[0] + d[1] * d[1];
        let u = if l2 > 0.0 {
            ((w[0] * d[0] + w[1] * d[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((w[0] - u * d[0]).hypot(w[1] - u * d[1]));
        if (a[1] > x[1]) != (b[1] > x[1]) && x[0] < a[0] + (x[1] - a[1]) / (b[1] - a[1]) * d[0] {
            inside = !inside;
        }
    }
    if inside { -best } else { best }
}

fn placed(alpha: f64, t: f64) -> (Fish, Pose) {
    let pose = Pose {
        centre: [0.31, -0.07],
        heading: 0.6,
    };
    (Fish::new(&shape(alpha, 200), pose, t), pose)
}

#[test]
fn distance_is_exact_against_brute_force() {
    let (fish, pose) = placed(0.2, 0.017);
    let poly: Vec<[f64; 2]> = fish
        .deformation()
        .outline()
        .iter()
        .map(|&q| pose.to_lab(q))
        .collect();
    let (lo, hi) = Body::<2>::bounds(&fish, fish.time());
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut inside = 0;
    for _ in 0..20_000 {
        let pad = 0.3 * LENGTH;
        let x = [
            lo[0] - pad + rnd() * (hi[0] - lo[0] + 2.0 * pad),
            lo[1] - pad + rnd() * (hi[1] - lo[1] + 2.0 * pad),
        ];
        let d = Body::<2>::distance(&fish, x, fish.time());
        let b = brute_distance(&poly, x);
        assert!((d - b).abs() <= 1e-15, "at {x:?}: {d} vs {b}");
        inside += usize::from(d < 0.0);
        // The bounded search: the same bits below the bound (every interior point included), at
        // least the bound beyond it; bounds from a fraction of a cell to a tenth of the body.
        for r in [1e-5 * LENGTH, 0.01 * LENGTH, 0.1 * LENGTH] {
            let w = Body::<2>::distance_within(&fish, x, fish.time(), r);
            if d < r {
                assert_eq!(w.to_bits(), d.to_bits(), "at {x:?}, r = {r}: {w} vs {d}");
            } else {
                assert!(
                    w >= r,
                    "at {x:?}, r = {r}: {w} below the bound (distance {d})"
                );
            }
        }
    }
    assert!(inside > 100, "only {inside} samples inside");
    // Far away the distance is the distance to the nearest vertex, give or take a segment.
    let far = [
        pose.centre[0] + 10.0 * LENGTH,
        pose.centre[1] - 7.0 * LENGTH,
    ];
    assert!(
        (Body::<2>::distance(&fish, far, fish.time()) - brute_distance(&poly, far)).abs() <= 1e-15
    );
    assert!(Body::<2>::distance(&fish, far, fish.time()) > 9.0 * LENGTH);
}

#[test]
fn midline_lies_a_half_width_inside() {
    let (fish, pose) = placed(0.2, 0.04);
    let d = fish.deformation();
    for (p, &w) in d
        .midline()
        .iter()
        .zip(d.half_widths())
        .filter(|(p, _)| p.s > 0.05 && p.s < 0.95)
    {
        let dist = Body::<2>::distance(&fish, pose.to_lab(p.position), fish.time());
        // The offset curve is nearest at a neighbouring s where w varies: −w(1 − O(w'²)), w' ≤ 0.07.
        assert!(
            dist < 0.0 && (dist + w).abs() < 5e-3 * w,
            "s {}: {dist} vs −{w}",
            p.s
        );
    }
}

#[test]
fn distance_gradient_is_unit_and_normal_points_out() {
    let (fish, pose) = placed(0.2, 0.04);
    let t = fish.time();
    let d = fish.deformation();
    let e = 1e-4 * LENGTH;
    let (ml, hw) = (d.midline(), d.half_widths());
    // Probe half-way between midline nodes, off the polygon's vertices (where the distance has kinks
    // along the bisectors inside).
    for k in (0..ml.len() - 1).step_by(7) {
        let mid = |f: fn(&swimmer::MidlinePoint) -> [f64; 2]| {
            let (a, b) = (f(&ml[k]), f(&ml[k + 1]));
            [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
        };
        let (q, nk) = (pose.to_lab(mid(|p| p.position)), mid(|p| p.normal()));
        let nrm = pose.rotate(nk.map(|v| v / nk[0].hypot(nk[1])));
        let w = 0.5 * (hw[k] + hw[k + 1]);
        let p = &ml[k];
        for (side, off) in [(1.0, 0.9), (1.0, 1.1), (-1.0, 0.9), (-1.0, 1.1)] {
            let x = [
                q[0] + side * off * w * nrm[0],
                q[1] + side * off * w * nrm[1],
            ];
            let g = [
                (Body::<2>::distance(&fish, [x[0] + e, x[1]], t)
                    - Body::<2>::distance(&fish, [x[0] - e, x[1]], t))
                    / (2.0 * e),
                (Body::<2>::distance(&fish, [x[0], x[1] + e], t)
                    - Body::<2>::distance(&fish, [x[0], x[1] - e], t))
                    / (2.0 * e),
            ];
            let n = Body::<2>::normal(&fish, x, t, e);
            assert!(
                (g[0].hypot(g[1]) - 1.0).abs() < 1e-6,
                "|∇d| at s {}: {g:?}",
                p.s
            );
            assert!(
                (n[0] - g[0]).abs() < 1e-6 && (n[1] - g[1]).abs() < 1e-6,
                "{n:?} vs {g:?}"
            );
            // Between the round snout and the tail taper the outline is nearly parallel to the midline.
            if p.s > 0.05 && p.s < 0.95 {
                assert!(
                    n[0] * side * nrm[0] + n[1] * side * nrm[1] > 0.99,
                    "s {}: {n:?}",
                    p.s
                );
            }
        }
    }
    // Ahead of the snout and behind the tail the normal points away from the body along its axis.
    let axis = pose.rotate([1.0, 0.0]);
    let ml = d.midline();
    let (snout, tail) = (
        pose.to_lab(ml[0].position),
        pose.to_lab(ml[ml.len() - 1].position),
    );
    let tt = pose.rotate(ml[ml.len() - 1].tangent);
    let ahead = Body::<2>::normal(
        &fish,
        [
            snout[0] - 0.01 * LENGTH * axis[0],
            snout[1] - 0.01 * LENGTH * axis[1],
        ],
        t,
        e,
    );
    let behind = Body::<2>::normal(
        &fish,
        [
            tail[0] + 0.01 * LENGTH * tt[0],
            tail[1] + 0.01 * LENGTH * tt[1],
        ],
        t,
        e,
    );
    assert!(ahead[0] * axis[0] + ahead[1] * axis[1] < -0.99, "{ahead:?}");
    assert!(behind[0] * tt[0] + behind[1] * tt[1] > 0.99, "{behind:?}");
    for n in [
        ahead,
        behind,
        Body::<2>::normal(&fish, snout, t, e),
        Body::<2>::normal(&fish, tail, t, e),
    ] {
        assert!((n[0].hypot(n[1]) - 1.0).abs() < 1e-12);
    }
}

#[test]
fn bounds_contain_the_body() {
    let (fish, pose) = placed(0.3, 0.09);
    let (lo, hi) = Body::<2>::bounds(&fish, fish.time());
    let d = fish.deformation();
    let inside = |q: [f64; 2]| q[0] >= lo[0] && q[0] <= hi[0] && q[1] >= lo[1] && q[1] <= hi[1];
    assert!(d.outline().iter().all(|&q| inside(pose.to_lab(q))));
    assert!(
        d.material_points(4)
            .iter()
            .all(|m| inside(pose.to_lab(m.position)))
    );
    // And they are tight: every side touches the outline.
    let poly: Vec<[f64; 2]> = d.outline().iter().map(|&q| pose.to_lab(q)).collect();
    for (k, v) in [(0, lo[0]), (0, hi[0]), (1, lo[1]), (1, hi[1])] {
        assert!(poly.iter().any(|q| q[k] == v));
    }
}

#[test]
fn velocity_is_the_rotated_deformation_velocity() {
    let (fish, pose) = placed(0.2, 0.031);
    let t = fish.time();
    let d = fish.deformation();
    for p in d.midline().iter().skip(3).step_by(11) {
        let v = Body::<2>::velocity(&fish, pose.to_lab(p.position), t);
        let r = pose.rotate(p.velocity);
        assert!((v[0] - r[0]).abs() < 1e-12 && (v[1] - r[1]).abs() < 1e-12);
    }
    // Across the width it is the material velocity ṗ + nṄ (interpolated along s: 1e-3 of the scale).
    let scale = d
        .material_points(2)
        .iter()
        .map(|m| m.velocity[0].hypot(m.velocity[1]))
        .fold(0.0, f64::max);
    for m in d.material_points(3) {
        let v = Body::<2>::velocity(&fish, pose.to_lab(m.position), t);
        let r = pose.rotate(m.velocity);
        assert!(
            (v[0] - r[0]).hypot(v[1] - r[1]) < 1e-3 * scale,
            "s {} n {}: {v:?} vs {r:?}",
            m.s,
            m.n
        );
    }
    // No rigid motion: moving or turning the pose moves and turns the field with it.
    let moved = Pose {
        centre: [pose.centre[0] + 1.0, pose.centre[1] - 2.0],
        heading: pose.heading + 0.5 * PI,
    };
    let other = Fish::new(fish.shape(), moved, t);
    for p in d.midline().iter().step_by(13) {
        let v = Body::<2>::velocity(&fish, pose.to_lab(p.position), t);
        let w = other.velocity(moved.to_lab(p.position), t);
        assert!((w[0] + v[1]).abs() < 1e-12 && (w[1] - v[0]).abs() < 1e-12);
    }
}

#[test]
fn another_time_rebuilds_the_body() {
    let (fish, pose) = placed(0.2, 0.0);
    let later = Fish::new(fish.shape(), pose, 0.013);
    let x = pose.to_lab([0.1 * LENGTH, 0.01 * LENGTH]);
    assert_eq!(
        Body::<2>::distance(&fish, x, 0.013),
        Body::<2>::distance(&later, x, 0.013)
    );
    assert_eq!(
        Body::<2>::velocity(&fish, x, 0.013),
        Body::<2>::velocity(&later, x, 0.013)
    );
    assert_ne!(
        Body::<2>::distance(&fish, x, 0.0),
        Body::<2>::distance(&later, x, 0.013)
    );
    assert_eq!(flow::Body::centre(&fish, 0.0), pose.centre);
}

#[test]
fn a_straight_burst_gap_is_a_rigid_straight_body() {
    let env = Envelope::Burst {
        start: 0.0,
        stop: 0.1,
        ramp: 0.02,
    };
    let u = Undulation::new(10.0, 0.2, DEFAULT_WAVELENGTH, env).unwrap();
    let sh = FishShape::new(Profile::carangiform(), u, LENGTH, 64).unwrap();
    let d = sh.at(0.5);
    assert!(
        d.midline()
            .iter()
            .all(|p| p.position[1] == 0.0 && p.velocity == [0.0, 0.0])
    );
    assert!(d.centroid_velocity() == [0.0, 0.0]);
}
