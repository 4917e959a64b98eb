//! A fish whose straight body is a triangle mesh: the triangulated stefan body swims as the
//! profiled one does (its mass properties, its bent distance and normals), and the deformation
//! carries no momentum.

use flow::Body;
use swimmer::mesh_body::TriangleMesh;
use swimmer::{Fish, FishShape, Height, Pose, Profile, Undulation};

const LENGTH: f64 = 0.02;

/// The profiled 3D fish, and the same fish with its straight body triangulated (`rings` sections of
/// `around` points).
fn pair(alpha: f64, rings: usize, around: usize) -> (FishShape, FishShape) {
    let u = Undulation::continuous(10.0, alpha).unwrap();
    let plain = FishShape::new(Profile::carangiform(), u, LENGTH, 128).unwrap();
    let profiled = plain.clone().with_height(Height::carangiform()).unwrap();
    let body = profiled.straight_body().unwrap();
    let meshed = plain
        .with_mesh(&TriangleMesh::of_sections(&body, rings, around))
        .unwrap();
    (profiled, meshed)
}

#[test]
fn the_meshed_stefan_body_has_the_profiled_ones_mass_centroid_and_inertia() {
    let (profiled, meshed) = pair(0.2, 400, 96);
    assert_eq!(meshed.dimension(), 3);
    for t in [0.0, 0.013, 0.047] {
        let (a, b) = (profiled.at(t), meshed.at(t));
        // The mesh is inscribed in the ellipses (its facets' sag ≈ 5e-4 of the section) and the
        // chord rule is a midpoint rule across the width: both well below 1e-2.
        assert!((b.measure() / a.measure() - 1.0).abs() < 2e-3, "t = {t}");
        // The chord quadrature against the surface's own volume (divergence theorem).
        let own = meshed.mesh.as_ref().unwrap().volume();
        assert!(
            (b.measure() / own - 1.0).abs() < 2e-3,
            "t = {t}: {} vs {own}",
            b.measure()
        );
        assert!(
            (b.polar_moment() / a.polar_moment() - 1.0).abs() < 5e-3,
            "t = {t}"
        );
        let (ca, cb) = (a.centroid_from_snout(), b.centroid_from_snout());
        assert!(
            (ca[0] - cb[0]).hypot(ca[1] - cb[1]) < 1e-3 * LENGTH,
            "t = {t}: {ca:?} vs {cb:?}"
        );
        // The sections' masses do not change in time, so the deformation carries no momentum.
        let pts = b.material_points(2);
        let (net, scale) = crate::deformation_momentum(&pts);
        assert!(net[0].hypot(net[1]) <= 1e-13 * scale.max(1e-300), "{net:?}");
        assert!(
            (pts.iter().map(|m| m.rest_measure).sum::<f64>() - b.measure()).abs()
                < 1e-15 * b.measure()
        );
    }
}

#[test]
fn the_bent_meshed_body_has_the_profiled_ones_distance_and_normals() {
    let (profiled, meshed) = pair(0.11, 400, 96);
    let pose = Pose {
        centre: [0.003, -0.001],
        heading: 0.4,
    };
    let t = 0.02;
    let (a, b) = (Fish::new(&profiled, pose, t), Fish::new(&meshed, pose, t));
    let (lo, hi) = Body::<3>::bounds(&a, t);
    let (lo_b, hi_b) = Body::<3>::bounds(&b, t);
    let r = LENGTH / 64.0;
    let mut near = 0;
    for i in 0..60 {
        for j in 0..14 {
            for k in 0..10 {
                let x = [
                    lo[0] - r + (hi[0] - lo[0] + 2.0 * r) * (i as f64 + 0.37) / 60.0,
                    lo[1] - r + (hi[1] - lo[1] + 2.0 * r) * (j as f64 + 0.61) / 14.0,
                    lo[2] - r + (hi[2] - lo[2] + 2.0 * r) * (k as f64 + 0.53) / 10.0,
                ];
                let (da, db) = (Body::<3>::distance(&a, x, t), Body::<3>::distance(&b, x, t));
                // The box holds the body.
                if db < 0.0 {
                    assert!((0..3).all(|d| x[d] >= lo_b[d] && x[d] <= hi_b[d]), "{x:?}");
                }
                // The limited search is the exact one below `r` and keeps its sign beyond.
                let limited = Body::<3>::distance_within(&b, x, t, r);
                if db.abs() < r {
                    assert_eq!(limited, db);
                } else {
                    assert!(limited.signum() == db.signum() && limited.abs() >= r);
                }
                if da.abs() < r {
                    near += 1;
                    // The facets' sag: below 2e-4 L here, as on the straight body.
                    assert!((db - da).abs() < 2e-4 * LENGTH, "{x:?}: {db} vs {da}");
                    let (na, nb) = (
                        Body::<3>::normal(&a, x, t, r),
                        Body::<3>::normal(&b, x, t, r),
                    );
                    let cos = na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2];
                    // Off the surface by more than the sag, the normals point the same way.
                    if da.abs() > 0.05 * r {
                        assert!(cos > 0.99, "{x:?}: normals {na:?} vs {nb:?}");
                    }
                }
            }
        }
    }
    assert!(near > 200, "only {near} points near the surface");
}

#[test]
fn a_mesh_and_a_height_together_are_refused_by_name() {
    let (profiled, meshed) = pair(0.1, 50, 16);
    let both = FishShape {
        height: profiled.height,
        ..meshed
    };
    let e = both.validate().unwrap_err().to_string();
    assert!(e.starts_with("fish.height:"), "{e}");
}

#[test]
fn a_shared_mesh_body_must_be_built_for_the_fishs_length_and_segments() {
    let u = Undulation::continuous(10.0, 0.1).unwrap();
    let plain = FishShape::new(Profile::carangiform(), u, LENGTH, 128).unwrap();
    let body = plain
        .clone()
        .with_height(Height::carangiform())
        .unwrap()
        .straight_body()
        .unwrap();
    let mesh = TriangleMesh::of_sections(&body, 60, 24);
    let built = |length, segments| {
        std::sync::Arc::new(swimmer::mesh_body::MeshBody::new(&mesh, length, segments).unwrap())
    };
    let fits = plain.clone().with_mesh_body(built(LENGTH, 128)).unwrap();
    assert_eq!(fits.dimension(), 3);
    for (length, segments) in [(1.5 * LENGTH, 128), (LENGTH, 64)] {
        let e = plain
            .clone()
            .with_mesh_body(built(length, segments))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("fish.mesh:"), "{e}");
    }
}
