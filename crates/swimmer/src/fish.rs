//! The deformed body at one instant, and a [`flow::Body<2>`] and [`flow::Body<3>`] for it.
//!
//! In 2D the body is the region swept by the half-width w(s) on either side of the corrected
//! midline: a material point at arc length s and offset n ∈ (−w, w) along the left normal N(s) sits
//! at p(s) + n N(s) and moves with ṗ(s) + n Ṅ(s), Ṅ = −θ̇ T. In 3D (a shape with a [`Height`]) every
//! cross-section normal to the midline is an ellipse of semi-axes w(s) across and h(s) up, and a
//! point at height z sits at p(s) + n N(s) + z e_z with the same horizontal velocity: the midline
//! bends in the horizontal plane and the sections stay upright. Everything is in SI (metres,
//! seconds; areas per unit depth in 2D, volumes in 3D). Each material element keeps the mass of its
//! measure in the straight body. The deformation is expressed relative to the body's centre of mass
//! (its "centroid" here), so it carries no net linear momentum; the rigid motion of the fish (its
//! [`Pose`] and whatever the solver adds) is separate.

use crate::error::{SwimmerError, require};
use crate::kinematics::{MidlinePoint, Undulation};
use crate::mesh_body::{MeshBody, TriangleMesh};
use crate::profile::{Height, Profile};
use crate::quadrature::{gauss_chebyshev_second, gauss_legendre};
use crate::section::{Foot, StraightBody};

/// A fish: its width profile, its undulation and its size, with the midline resolution of its outline.
#[derive(Clone, Debug, PartialEq)]
pub struct FishShape {
    /// Half-width profile, body lengths.
    pub profile: Profile,
    /// Midline kinematics, body lengths and seconds.
    pub undulation: Undulation,
    /// Body length L, metres (> 0).
    pub length: f64,
    /// Midline intervals, uniform in arc length (≥ 16); the outline polygon has about twice as many sides.
    pub segments: usize,
    /// Vertical semi-axis of the elliptic cross-sections, body lengths: `Some` for a 3D fish,
    /// `None` for the 2D fish (a slab of unit depth).
    pub height: Option<Height>,
    /// A 3D fish's straight body as a closed triangle surface, in place of `profile` and `height`
    /// ([`FishShape::with_mesh`]); `None` for the profiled bodies.
    pub mesh: Option<std::sync::Arc<MeshBody>>,
}

/// Fewest midline intervals a fish accepts.
const MIN_SEGMENTS: usize = 16;

impl FishShape {
    /// A validated 2D shape: the profile and undulation are checked, `length` (m) must be positive
    /// and finite and `segments` at least 16.
    pub fn new(
        profile: Profile,
        undulation: Undulation,
        length: f64,
        segments: usize,
    ) -> Result<Self, SwimmerError> {
        let shape = Self {
            profile,
            undulation,
            length,
            segments,
            height: None,
            mesh: None,
        };
        shape.validate()?;
        Ok(shape)
    }

    /// The 3D shape of this one: elliptic cross-sections of vertical semi-axis `height`.
    pub fn with_height(self, height: Height) -> Result<Self, SwimmerError> {
        let shape = Self {
            height: Some(height),
            ..self
        };
        shape.validate()?;
        Ok(shape)
    }

    /// The 3D shape of this one whose straight body is the closed surface `mesh` (any units: it is
    /// scaled to the body length; see [`crate::mesh_body`]), bent by the same midline kinematics.
    pub fn with_mesh(self, mesh: &TriangleMesh) -> Result<Self, SwimmerError> {
        let body = MeshBody::new(mesh, self.length, self.segments)?;
        self.with_mesh_body(std::sync::Arc::new(body))
    }

    /// [`FishShape::with_mesh`] with the body already built (shared by the cases of one sweep); refused
    /// when `body` was built for another length or number of segments than this shape's.
    pub fn with_mesh_body(self, body: std::sync::Arc<MeshBody>) -> Result<Self, SwimmerError> {
        if body.length() != self.length || body.sections().len() != self.segments + 1 {
            return Err(SwimmerError::invalid(
                "fish.mesh",
                "a body built for this fish's length and segments (the value: the length, m)",
                self.length,
            ));
        }
        let shape = Self {
            height: None,
            mesh: Some(body),
            ..self
        };
        shape.validate()?;
        Ok(shape)
    }

    /// 2 for the slab, 3 for a shape with a height or a mesh.
    pub fn dimension(&self) -> usize {
        if self.height.is_some() || self.mesh.is_some() {
            3
        } else {
            2
        }
    }

    /// Largest half-width of the body, body lengths: the profile's, or the mesh's.
    pub fn max_half_width(&self) -> f64 {
        match &self.mesh {
            Some(m) => m.max_half_width() / self.length,
            None => self.profile.max_half_width(),
        }
    }

    /// Surface area of the straight 3D body, m² (the slender-body ∫ perimeter ds of the elliptic
    /// sections, the triangles' area of a mesh); `None` in 2D.
    pub fn wetted_area(&self) -> Option<f64> {
        match &self.mesh {
            Some(m) => Some(m.wetted_area()),
            None => self.straight_body().map(|b| b.wetted_area()),
        }
    }

    /// The straight 3D body of this shape, `None` in 2D.
    pub fn straight_body(&self) -> Option<StraightBody> {
        self.height.map(|height| StraightBody {
            profile: self.profile,
            height,
            length: self.length,
        })
    }

    /// Largest vertical semi-axis over the body, fin included, body lengths (0 in 2D).
    pub fn max_half_height(&self) -> f64 {
        match &self.mesh {
            Some(m) => m.max_half_height() / self.length,
            None => self.height.map_or(0.0, |h| h.tallest()),
        }
    }

    /// Checks every field (see [`FishShape::new`]).
    pub fn validate(&self) -> Result<(), SwimmerError> {
        self.profile.validate()?;
        self.undulation.validate()?;
        require(
            self.length.is_finite() && self.length > 0.0,
            "fish.length",
            "a positive finite length in metres",
            self.length,
        )?;
        require(
            self.segments >= MIN_SEGMENTS,
            "fish.segments",
            "at least 16 midline intervals",
            self.segments as f64,
        )?;
        if let Some(m) = &self.mesh {
            require(
                self.height.is_none(),
                "fish.height",
                "no height for a meshed fish (its sections are the mesh's)",
                f64::NAN,
            )?;
            require(
                m.length() == self.length && m.sections().len() == self.segments + 1,
                "fish.mesh",
                "a mesh body built for this fish's length and segments",
                m.length(),
            )?;
        }
        match &self.height {
            Some(h) => h.validate(),
            None => Ok(()),
        }
    }

    /// The deformed body at time `t` (seconds).
    pub fn at(&self, t: f64) -> Deformation {
        Deformation::new(self, t)
    }
}

/// One quadrature point of the body (its area in 2D, its volume in 3D), relative to the centre of
/// mass, in the kinematic frame (m, s). In 3D the point stands for the whole vertical chord of the
/// section at (s, n): the horizontal motion is the same all along it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPoint {
    /// Arc length label along the midline, body lengths.
    pub s: f64,
    /// Offset along the midline's left normal, metres (|n| < w(s)).
    pub n: f64,
    /// Position relative to the centroid, metres.
    pub position: [f64; 2],
    /// Velocity relative to the centroid velocity, m/s.
    pub velocity: [f64; 2],
    /// Acceleration relative to the centroid acceleration, m/s².
    pub acceleration: [f64; 2],
    /// Measure it represents now: the exact element (1 − nκ) ds dn times the chord height (1 in
    /// 2D, 2h sqrt(1 − (n/w)²) in 3D); m² per unit depth in 2D, m³ in 3D.
    pub measure: f64,
    /// Measure it represents in the straight body (without the factor 1 − nκ): the mass of the
    /// material element per unit density. Bending does not change it (the current
    /// [`MaterialPoint::measure`] changes by the factor 1 − nκ), so the body's kinetic energy
    /// Σ ½ρ m₀|u|² has the exact rate Σ ρ m₀ a·u (paper Eq. 4).
    pub rest_measure: f64,
}

/// The deformed body at one instant in the kinematic frame (body axis along +x), relative to its
/// centre of mass, in SI.
///
/// The body is a material body of uniform density in its straight state: each material element
/// (s, n) keeps the mass of its rest measure as it bends (its current measure changes by 1 − nκ).
/// The centre of mass, its velocity and acceleration and the polar moment are integrals over the
/// rest measures: the trapezoid rule along the midline nodes and, across the width, Gauss–Legendre
/// (2D) or Gauss–Chebyshev of the second kind with the ellipse's chord as weight (3D), exact in n
/// for these integrands. Because the masses do not change in time, the velocity and acceleration
/// relative to the centre of mass are exactly the rates of the relative position, and the
/// deformation carries no linear momentum. The measure (the trapezoid rule of ∫ 2w ds, or of
/// ∫ π w h ds in 3D) equals the current measure integral too and does not change in time; the
/// outline polygon's own (shoelace) area is [`Deformation::outline_area`].
#[derive(Clone, Debug, PartialEq)]
pub struct Deformation {
    time: f64,
    length: f64,
    midline: Vec<MidlinePoint>,
    half_widths: Vec<f64>,
    half_heights: Vec<f64>,
    /// The meshed body whose sections' chord rules replace the elliptic quadrature across the width.
    mesh: Option<std::sync::Arc<MeshBody>>,
    outline: Vec<[f64; 2]>,
    measure: f64,
    centroid_from_snout: [f64; 2],
    centroid_velocity: [f64; 2],
    centroid_acceleration: [f64; 2],
    polar_moment: f64,
}

/// Gauss–Legendre points across the width for the integral properties: exact for the cubic-in-n
/// integrands of area, first and second moments and momentum.
const ACROSS_EXACT: usize = 2;

impl Deformation {
    fn new(shape: &FishShape, t: f64) -> Self {
        let l = shape.length;
        let raw = shape.undulation.midline(t, shape.segments).points;
        let midline: Vec<MidlinePoint> = raw
            .iter()
            .map(|p| MidlinePoint {
                position: p.position.map(|v| v * l),
                velocity: p.velocity.map(|v| v * l),
                acceleration: p.acceleration.map(|v| v * l),
                curvature: p.curvature / l,
                ..*p
            })
            .collect();
        let (half_widths, half_heights): (Vec<f64>, Vec<f64>) = match &shape.mesh {
            Some(m) => m
                .sections()
                .iter()
                .map(|s| (s.half_width, s.half_height))
                .unzip(),
            None => (
                midline
                    .iter()
                    .map(|p| l * shape.profile.half_width(p.s))
                    .collect(),
                match shape.height {
                    Some(h) => midline.iter().map(|p| l * h.half_height(p.s)).collect(),
                    None => Vec::new(),
                },
            ),
        };
        let chords = shape.mesh.clone();
        let mut d = Self {
            time: t,
            length: l,
            midline,
            half_widths,
            half_heights,
            mesh: chords,
            outline: Vec::new(),
            measure: 0.0,
            centroid_from_snout: [0.0; 2],
            centroid_velocity: [0.0; 2],
            centroid_acceleration: [0.0; 2],
            polar_moment: 0.0,
        };
        // Moments in the snout frame, then shift everything to the centroid.
        let points = d.material_points(ACROSS_EXACT);
        let measure: f64 = points.iter().map(|m| m.rest_measure).sum();
        let mean = |f: fn(&MaterialPoint) -> [f64; 2]| -> [f64; 2] {
            let sum = points.iter().fold([0.0; 2], |acc, m| {
                let v = f(m);
                [
                    acc[0] + m.rest_measure * v[0],
                    acc[1] + m.rest_measure * v[1],
                ]
            });
            sum.map(|v| if measure > 0.0 { v / measure } else { 0.0 })
        };
        let c = mean(|m| m.position);
        let vc = mean(|m| m.velocity);
        let ac = mean(|m| m.acceleration);
        for p in &mut d.midline {
            p.position = sub(p.position, c);
            p.velocity = sub(p.velocity, vc);
            p.acceleration = sub(p.acceleration, ac);
        }
        d.measure = measure;
        d.centroid_from_snout = c;
        d.centroid_velocity = vc;
        d.centroid_acceleration = ac;
        d.polar_moment = d
            .material_points(ACROSS_EXACT)
            .iter()
            .map(|m| m.rest_measure * dot(m.position, m.position))
            .sum();
        d.outline = outline(&d.midline, &d.half_widths, 1e-12 * l);
        d
    }

    /// Time of this deformation, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Body length, metres.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Midline points (metres, m/s, m/s², 1/m) relative to the centroid and its motion.
    pub fn midline(&self) -> &[MidlinePoint] {
        &self.midline
    }

    /// Half-width at each midline point, metres.
    pub fn half_widths(&self) -> &[f64] {
        &self.half_widths
    }

    /// Vertical semi-axis at each midline point, metres (empty in 2D).
    pub fn half_heights(&self) -> &[f64] {
        &self.half_heights
    }

    /// Outline polygon relative to the centroid, metres: the left side p + wN from snout to tail, then
    /// the right side p − wN back to the snout (closed implicitly, coincident points merged).
    pub fn outline(&self) -> &[[f64; 2]] {
        &self.outline
    }

    /// Body measure (trapezoid rule on the midline nodes): the area ∫ 2w ds in 2D, m² per unit
    /// depth; the volume ∫ π w h ds in 3D, m³. The body's mass is the density times it.
    pub fn measure(&self) -> f64 {
        self.measure
    }

    /// Area of the outline polygon (shoelace), m² per unit depth: what the signed distance encloses.
    pub fn outline_area(&self) -> f64 {
        let o = &self.outline;
        let twice: f64 = (0..o.len())
            .map(|i| cross(o[i], o[(i + 1) % o.len()]))
            .sum();
        0.5 * twice.abs()
    }

    /// The centroid's position seen from the snout in the kinematic frame, metres (the snout sits at
    /// minus this relative to the centroid).
    pub fn centroid_from_snout(&self) -> [f64; 2] {
        self.centroid_from_snout
    }

    /// The centroid's velocity in the kinematic frame (snout fixed), m/s: subtracted from every velocity here.
    pub fn centroid_velocity(&self) -> [f64; 2] {
        self.centroid_velocity
    }

    /// The centroid's acceleration in the kinematic frame, m/s²: subtracted from every acceleration here.
    pub fn centroid_acceleration(&self) -> [f64; 2] {
        self.centroid_acceleration
    }

    /// Polar second moment about the centre of mass J = ∫ |q|² dm₀ over the rest measures (the
    /// moment of inertia about the vertical axis per unit density; q the horizontal offset), m⁴
    /// per unit depth in 2D, m⁵ in 3D.
    pub fn polar_moment(&self) -> f64 {
        self.polar_moment
    }

    /// A quadrature of the body relative to the centroid: at every midline node with non-zero
    /// width, `across` points over n ∈ (−w, w) (`across = 0` is taken as 1), each weighted by
    /// trapezoid ds × quadrature weight × (1 − nκ) ([`MaterialPoint::measure`]; without the factor,
    /// the rest measure [`MaterialPoint::rest_measure`]). In 2D the points are Gauss–Legendre's; in
    /// 3D Gauss–Chebyshev's of the second kind times the chord height 2h sqrt(1 − (n/w)²). Both sets
    /// of weights sum to [`Deformation::measure`] exactly; with `across ≥ 2` the integrals of mass,
    /// momentum, first and second moments and kinetic energy are exact in n.
    ///
    /// A meshed body ([`FishShape::with_mesh`]) uses its sections' chord rules instead, whatever
    /// `across`: at each node [`crate::mesh_body::CHORDS`] Gauss–Chebyshev stations across the width,
    /// each weighted by the body's vertical chord there (constant in time like the elliptic rule's,
    /// and exact for elliptic sections).
    pub fn material_points(&self, across: usize) -> Vec<MaterialPoint> {
        if let Some(mesh) = &self.mesh {
            return self.points_at(|k| {
                mesh.sections().get(k).map_or_else(Vec::new, |sec| {
                    sec.chords
                        .iter()
                        .filter(|c| c.1 > 0.0)
                        .map(|&(off, area)| (off, [area, 1.0, 1.0]))
                        .collect()
                })
            });
        }
        let solid = !self.half_heights.is_empty();
        let rule = if solid {
            gauss_chebyshev_second(across.max(1))
        } else {
            gauss_legendre(across.max(1))
        };
        self.points_at(|k| {
            let w = self.half_widths[k];
            if w <= 0.0 {
                return Vec::new();
            }
            let chord = if solid {
                2.0 * self.half_heights[k]
            } else {
                1.0
            };
            rule.iter()
                .map(|&(xi, wi)| (w * xi, [w, wi, chord]))
                .collect()
        })
    }

    /// The material points of the stations `across(k)` of every midline node k: each an offset n (m)
    /// and three factors whose product is its rest measure per unit arc length (m in 2D, m² in 3D),
    /// weighted by the trapezoid rule along the midline.
    fn points_at(&self, across: impl Fn(usize) -> Vec<(f64, [f64; 3])>) -> Vec<MaterialPoint> {
        let n = self.midline.len().saturating_sub(1).max(1);
        let ds = self.length / n as f64;
        let mut points = Vec::new();
        for (k, p) in self.midline.iter().enumerate() {
            let trap = if k == 0 || k == n { 0.5 * ds } else { ds };
            let (tn, nn) = (p.tangent, p.normal());
            let (om, al) = (p.angular_velocity, p.angular_acceleration);
            // Ṅ = −θ̇ T, N̈ = −θ̈ T − θ̇² N.
            let nd = tn.map(|v| -om * v);
            let ndd = [-al * tn[0] - om * om * nn[0], -al * tn[1] - om * om * nn[1]];
            for (off, [a, b, c]) in across(k) {
                points.push(MaterialPoint {
                    s: p.s,
                    n: off,
                    position: axpy(p.position, off, nn),
                    velocity: axpy(p.velocity, off, nd),
                    acceleration: axpy(p.acceleration, off, ndd),
                    measure: trap * a * b * c * (1.0 - off * p.curvature),
                    rest_measure: trap * a * b * c,
                });
            }
        }
        points
    }
}

/// The outline polygon of midline `m` with half-widths `w`, consecutive points closer than `merge` merged.
fn outline(m: &[MidlinePoint], w: &[f64], merge: f64) -> Vec<[f64; 2]> {
    let left = m
        .iter()
        .zip(w)
        .map(|(p, &w)| axpy(p.position, w, p.normal()));
    let right = m
        .iter()
        .zip(w)
        .rev()
        .map(|(p, &w)| axpy(p.position, -w, p.normal()));
    let mut poly: Vec<[f64; 2]> = Vec::with_capacity(2 * m.len());
    for q in left.chain(right) {
        if poly.last().is_none_or(|&l| norm(sub(q, l)) > merge) {
            poly.push(q);
        }
    }
    while poly.len() > 1
        && poly
            .first()
            .zip(poly.last())
            .is_some_and(|(&a, &b)| norm(sub(a, b)) <= merge)
    {
        poly.pop();
    }
    poly
}

/// Where a fish is in the lab: the position of its centroid and the direction of its body axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Lab position of the area centroid, metres.
    pub centre: [f64; 2],
    /// Angle of the snout-to-tail axis from +x, radians: 0 means the fish faces −x and swims towards −x.
    pub heading: f64,
}

impl Pose {
    /// Rotates a kinematic-frame vector into the lab: R(heading)·v.
    pub fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.heading.sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }

    /// Lab position of a kinematic-frame point `q` given relative to the centroid: centre + R·q (metres).
    pub fn to_lab(&self, q: [f64; 2]) -> [f64; 2] {
        let r = self.rotate(q);
        [self.centre[0] + r[0], self.centre[1] + r[1]]
    }
}

/// A fish placed in the lab at one instant: the [`flow::Body<2>`] or [`flow::Body<3>`] the solver sees.
///
/// The signed distance and the deformation velocity are evaluated on the outline and midline built
/// for the time given to [`Fish::new`]; asking for another time rebuilds the body for that time (correct,
/// but slow). The velocity is the deformation only: the solver adds the rigid motion. In 3D the
/// distance is the straight body's ([`StraightBody`]) at the point's midline coordinates: its arc
/// length s and lateral offset n from the nearest midline point in the horizontal plane (beyond the
/// snout and the tail, along the end tangents) and its height z. A shape without a height is, in
/// 3D, the 2D outline extruded without end along z.
#[derive(Clone, Debug)]
pub struct Fish {
    shape: FishShape,
    pose: Pose,
    time: f64,
    deformation: Deformation,
    outline: Segments,
    outward: Vec<[f64; 2]>,
    vertex_normals: Vec<[f64; 2]>,
    midline: Segments,
    midline_lab: Vec<LabPoint>,
    bounds: ([f64; 2], [f64; 2]),
    /// Twice the largest half-width (m): no point inside the body is farther than this from
    /// the outline, so a search for the nearest outline point may stop at it.
    reach: f64,
    /// The straight 3D body (`None` in 2D).
    straight: Option<Straight>,
}

/// The straight 3D body a fish bends: elliptic sections, or a closed triangle surface.
#[derive(Clone, Debug)]
enum Straight {
    Sections(StraightBody),
    Mesh(std::sync::Arc<MeshBody>),
}

impl Straight {
    /// The straight body of `shape`, `None` in 2D.
    fn of(shape: &FishShape) -> Option<Self> {
        match &shape.mesh {
            Some(m) => Some(Self::Mesh(m.clone())),
            None => shape.straight_body().map(Self::Sections),
        }
    }

    /// Signed distance (m) of (s, n, z) (m), exact below `r` ([`StraightBody::distance`],
    /// [`MeshBody::distance_within`]).
    fn distance(&self, s: f64, n: f64, z: f64, r: f64) -> f64 {
        match self {
            Self::Sections(b) => b.distance(s, n, z, r),
            Self::Mesh(m) => m.distance_within(s, n, z, r).0,
        }
    }

    /// The distance and, where a search found it, the nearest surface point
    /// ([`StraightBody::distance_and_foot`], [`MeshBody::distance_within`]).
    fn distance_and_foot(&self, s: f64, n: f64, z: f64, r: f64) -> (f64, Option<Foot>) {
        match self {
            Self::Sections(b) => b.distance_and_foot(s, n, z, r),
            Self::Mesh(m) => {
                let (d, hit) = m.distance_within(s, n, z, r);
                (d, hit.map(|h| h.0))
            }
        }
    }

    /// The nearest surface point of (s, n, z) (m), searched without a limit.
    fn nearest(&self, s: f64, n: f64, z: f64) -> Foot {
        match self {
            Self::Sections(b) => b.nearest(s, n, z, f64::INFINITY),
            Self::Mesh(m) => m.nearest(s, n, z).0,
        }
    }

    /// The outward unit normal (s, n, z components) of the surface at its point `foot`.
    fn surface_normal(&self, foot: &Foot) -> [f64; 3] {
        match self {
            Self::Sections(b) => b.surface_normal(foot.s, foot.n, foot.z),
            Self::Mesh(m) => m.nearest(foot.s, foot.n, foot.z).1,
        }
    }
}

/// Where a horizontal point lies relative to the lab midline (m), with the frame there.
#[derive(Clone, Copy, Debug)]
struct MidlineCoordinates {
    s: f64,
    n: f64,
    tangent: [f64; 2],
    normal: [f64; 2],
}

/// A midline point's deformation data rotated into the lab.
#[derive(Clone, Copy, Debug)]
struct LabPoint {
    velocity: [f64; 2],
    tangent: [f64; 2],
    normal: [f64; 2],
    angular_velocity: f64,
}

impl Fish {
    /// The fish of `shape` deformed at time `t` (seconds) and placed at `pose`.
    pub fn new(shape: &FishShape, pose: Pose, t: f64) -> Self {
        let deformation = shape.at(t);
        let poly: Vec<[f64; 2]> = deformation
            .outline
            .iter()
            .map(|&q| pose.to_lab(q))
            .collect();
        let m = poly.len();
        let signed: f64 = (0..m).map(|i| cross(poly[i], poly[(i + 1) % m])).sum();
        let outward: Vec<[f64; 2]> = (0..m)
            .map(|i| {
                let d = sub(poly[(i + 1) % m], poly[i]);
                let r = norm(d);
                let o = if signed > 0.0 {
                    [d[1], -d[0]]
                } else {
                    [-d[1], d[0]]
                };
                if r > 0.0 { o.map(|v| v / r) } else { o }
            })
            .collect();
        let vertex_normals = (0..m)
            .map(|i| unit(add(outward[(i + m - 1) % m], outward[i])))
            .collect();
        let outline = Segments::new(&poly, true);
        let centre_line: Vec<[f64; 2]> = deformation
            .midline
            .iter()
            .map(|p| pose.to_lab(p.position))
            .collect();
        let midline = Segments::new(&centre_line, false);
        let midline_lab = deformation
            .midline
            .iter()
            .map(|p| LabPoint {
                velocity: pose.rotate(p.velocity),
                tangent: pose.rotate(p.tangent),
                normal: pose.rotate(p.normal()),
                angular_velocity: p.angular_velocity,
            })
            .collect();
        let reach = 2.0 * shape.length * shape.max_half_width();
        let straight = Straight::of(shape);
        let bounds = poly.iter().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), q| {
                (
                    [lo[0].min(q[0]), lo[1].min(q[1])],
                    [hi[0].max(q[0]), hi[1].max(q[1])],
                )
            },
        );
        Self {
            shape: shape.clone(),
            pose,
            time: t,
            deformation,
            outline,
            outward,
            vertex_normals,
            midline,
            midline_lab,
            bounds,
            reach,
            straight,
        }
    }

    /// The deformation this fish was built with.
    pub fn deformation(&self) -> &Deformation {
        &self.deformation
    }

    /// Where the fish is.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// The shape it was built from.
    pub fn shape(&self) -> &FishShape {
        &self.shape
    }

    /// Time it was built for, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Runs `f` on this fish, or on one rebuilt for `t` if that is not the time it was built for.
    fn at_time<R>(&self, t: f64, f: impl FnOnce(&Fish) -> R) -> R {
        if t == self.time {
            f(self)
        } else {
            f(&Fish::new(&self.shape, self.pose, t))
        }
    }

    /// The midline coordinates of the horizontal point `x` whose nearest midline point is `near`:
    /// its arc length from the snout and its offset along the midline's left normal (m), with the
    /// unit tangent and normal there; beyond the snout or the tail both are measured along the
    /// end's tangent and normal.
    fn midline_coordinates(&self, x: [f64; 2], near: Nearest) -> MidlineCoordinates {
        let (k, u) = (near.index, near.u);
        let labels = &self.deformation.midline;
        let l = self.shape.length;
        let last = labels.len().saturating_sub(2);
        let end = if k == 0 && u <= 0.0 {
            Some(0)
        } else if k == last && u >= 1.0 {
            Some(k + 1)
        } else {
            None
        };
        match end {
            Some(e) => {
                let p = &self.midline_lab[e];
                let r = sub(x, self.midline.foot(near));
                MidlineCoordinates {
                    s: l * labels[e].s + dot(r, p.tangent),
                    n: dot(r, p.normal),
                    tangent: p.tangent,
                    normal: p.normal,
                }
            }
            None => {
                let (a, b) = (&self.midline_lab[k], &self.midline_lab[k + 1]);
                let normal = unit(axpy(a.normal, u, sub(b.normal, a.normal)));
                let tangent = unit(axpy(a.tangent, u, sub(b.tangent, a.tangent)));
                MidlineCoordinates {
                    s: l * (labels[k].s + u * (labels[k + 1].s - labels[k].s)),
                    n: dot(sub(x, self.midline.foot(near)), normal),
                    tangent,
                    normal,
                }
            }
        }
    }

    /// The midline coordinates of the horizontal point `xy` for a search of the surface within `r`
    /// of it, or `Err(reach)` where the midline is farther than `reach` = `r` plus twice the largest
    /// semi-axis, so the surface is at least `reach` away.
    fn within_reach(&self, xy: [f64; 2], r: f64) -> Result<MidlineCoordinates, f64> {
        let reach = r + 2.0
            * self.shape.length
            * self
                .shape
                .max_half_height()
                .max(self.shape.max_half_width());
        let near = self.midline.nearest_within(xy, reach * reach);
        if near.dist2 >= reach * reach {
            return Err(reach);
        }
        Ok(self.midline_coordinates(xy, near))
    }

    /// The 3D signed distance of `x` (m), exact below `r` (see [`StraightBody::distance`]); for a
    /// shape without a height, the 2D distance of its horizontal position.
    fn solid_distance(&self, x: [f64; 3], r: f64) -> f64 {
        let xy = [x[0], x[1]];
        let Some(body) = &self.straight else {
            return flow::Body::<2>::distance_within(self, xy, self.time, r);
        };
        match self.within_reach(xy, r) {
            Ok(c) => body.distance(c.s, c.n, x[2], r),
            Err(reach) => reach,
        }
    }

    /// The 3D outward normal at `x`: the direction from the nearest surface point of the straight
    /// body (its surface normal on the surface itself), mapped by the midline's tangent and normal.
    fn solid_normal(&self, x: [f64; 3], h: f64) -> [f64; 3] {
        let xy = [x[0], x[1]];
        let Some(body) = &self.straight else {
            let n = flow::Body::<2>::normal(self, xy, self.time, h);
            return [n[0], n[1], 0.0];
        };
        let c = self.midline_coordinates(xy, self.midline.nearest(xy));
        let foot = body.nearest(c.s, c.n, x[2]);
        self.normal_from_foot(body, &c, x[2], foot)
    }

    /// The outward normal at the point of midline coordinates `c` and height `z` whose nearest
    /// surface point of the straight body is `foot`.
    fn normal_from_foot(
        &self,
        body: &Straight,
        c: &MidlineCoordinates,
        z: f64,
        foot: Foot,
    ) -> [f64; 3] {
        let local = if foot.distance.abs() > 1e-9 * self.shape.length {
            [c.s - foot.s, c.n - foot.n, z - foot.z].map(|v| v / foot.distance)
        } else {
            body.surface_normal(&foot)
        };
        let horizontal = axpy(c.tangent.map(|v| v * local[0]), local[1], c.normal);
        let m = (dot(horizontal, horizontal) + local[2] * local[2]).sqrt();
        [horizontal[0] / m, horizontal[1] / m, local[2] / m]
    }

    /// [`Fish::solid_distance`] and, where its magnitude is below `r`, the outward normal from the
    /// same nearest point (one search for both; [`Fish::solid_normal`] searches without a limit).
    fn solid_distance_normal(&self, x: [f64; 3], r: f64, h: f64) -> (f64, Option<[f64; 3]>) {
        let xy = [x[0], x[1]];
        let Some(body) = &self.straight else {
            let d = self.solid_distance(x, r);
            return (d, (d.abs() < r).then(|| self.solid_normal(x, h)));
        };
        let c = match self.within_reach(xy, r) {
            Ok(c) => c,
            Err(reach) => return (reach, None),
        };
        match body.distance_and_foot(c.s, c.n, x[2], r) {
            (d, Some(foot)) if d.abs() < r => {
                (d, Some(self.normal_from_foot(body, &c, x[2], foot)))
            }
            (d, _) => (d, None),
        }
    }

    /// Deformation velocity (m/s) at the horizontal point `x`: the nearest midline point's velocity
    /// plus the rotation of the section, −n θ̇ T.
    fn planar_velocity(&self, x: [f64; 2]) -> [f64; 2] {
        let near = self.midline.nearest(x);
        let (a, b) = (
            &self.midline_lab[near.index],
            &self.midline_lab[near.index + 1],
        );
        let u = near.u;
        let lerp = |p: [f64; 2], q: [f64; 2]| [p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])];
        let normal = unit(lerp(a.normal, b.normal));
        let tangent = unit(lerp(a.tangent, b.tangent));
        let n = dot(sub(x, self.midline.foot(near)), normal);
        let omega = a.angular_velocity + u * (b.angular_velocity - a.angular_velocity);
        axpy(lerp(a.velocity, b.velocity), -n * omega, tangent)
    }

    /// Signed distance (m) and the nearest outline feature of `x`.
    fn signed(&self, x: [f64; 2]) -> (f64, Nearest) {
        let near = self.outline.nearest(x);
        (self.signed_from(x, near), near)
    }

    /// The signed distance of `x` (m) given its nearest outline feature.
    fn signed_from(&self, x: [f64; 2], near: Nearest) -> f64 {
        let m = self.outward.len();
        let foot = self.outline.foot(near);
        let normal = if near.u > 0.0 && near.u < 1.0 {
            self.outward[near.index]
        } else if near.u <= 0.0 {
            self.vertex_normals[near.index]
        } else {
            self.vertex_normals[(near.index + 1) % m]
        };
        let side = dot(sub(x, foot), normal);
        let d = near.dist2.sqrt();
        if side < 0.0 { -d } else { d }
    }
}

impl flow::Body<2> for Fish {
    /// Lab position of the area centroid, metres (the reference point of the rigid motion).
    fn centre(&self, _t: f64) -> [f64; 2] {
        self.pose.centre
    }

    fn distance(&self, x: [f64; 2], t: f64) -> f64 {
        self.at_time(t, |f| f.signed(x).0)
    }

    /// Searches only the outline within `max(r, reach)` of `x`: a point with nothing that near is
    /// outside (interior points are within `reach`), and `max(r, reach)` is returned for it.
    fn distance_within(&self, x: [f64; 2], t: f64, r: f64) -> f64 {
        self.at_time(t, |f| {
            let reach = r.max(f.reach);
            let near = f.outline.nearest_within(x, reach * reach);
            if near.dist2 >= reach * reach {
                reach
            } else {
                f.signed_from(x, near)
            }
        })
    }

    fn velocity(&self, x: [f64; 2], t: f64) -> [f64; 2] {
        self.at_time(t, |f| f.planar_velocity(x))
    }

    fn bounds(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        self.at_time(t, |f| f.bounds)
    }

    fn normal(&self, x: [f64; 2], t: f64, _h: f64) -> [f64; 2] {
        self.at_time(t, |f| {
            let (d, near) = f.signed(x);
            let m = f.outward.len();
            if near.u > 0.0 && near.u < 1.0 {
                return f.outward[near.index];
            }
            let vertex = if near.u <= 0.0 {
                near.index
            } else {
                (near.index + 1) % m
            };
            // At a vertex the distance gradient is the direction from the vertex, outward.
            let r = sub(x, f.outline.point(vertex));
            let len = norm(r);
            if len > 1e-9 * f.shape.length {
                let sign = if d < 0.0 { -1.0 } else { 1.0 };
                r.map(|v| sign * v / len)
            } else {
                f.vertex_normals[vertex]
            }
        })
    }
}

impl flow::Body<3> for Fish {
    /// Lab position of the centre of mass, metres, in the horizontal plane z = 0 the fish swims in.
    fn centre(&self, _t: f64) -> [f64; 3] {
        [self.pose.centre[0], self.pose.centre[1], 0.0]
    }

    fn distance(&self, x: [f64; 3], t: f64) -> f64 {
        self.at_time(t, |f| f.solid_distance(x, f64::INFINITY))
    }

    /// Searches only the sections within `r` of `x`'s own (and none when its horizontal position
    /// is farther than `r` plus the body's reach from the midline).
    fn distance_within(&self, x: [f64; 3], t: f64, r: f64) -> f64 {
        self.at_time(t, |f| f.solid_distance(x, r))
    }

    /// The outward unit normal (see the struct's documentation).
    fn normal(&self, x: [f64; 3], t: f64, h: f64) -> [f64; 3] {
        self.at_time(t, |f| f.solid_normal(x, h))
    }

    fn distance_normal_within(
        &self,
        x: [f64; 3],
        t: f64,
        r: f64,
        h: f64,
    ) -> (f64, Option<[f64; 3]>) {
        self.at_time(t, |f| f.solid_distance_normal(x, r, h))
    }

    /// Central differences of step `h` of the nearest-point normal, symmetrised: six searches
    /// where differencing the distance takes nineteen (the surface elements ask for it at every
    /// band cell, every step).
    fn distance_hessian(&self, x: [f64; 3], t: f64, h: f64) -> [[f64; 3]; 3] {
        self.at_time(t, |f| {
            flow::body::differenced_normals(h, |b, side| {
                let mut p = x;
                p[b] += if side == 0 { -h } else { h };
                f.solid_normal(p, h)
            })
        })
    }

    fn hessian_from_normals(&self) -> bool {
        true
    }

    /// The horizontal deformation velocity of the section through `x`; no vertical motion.
    fn velocity(&self, x: [f64; 3], t: f64) -> [f64; 3] {
        self.at_time(t, |f| {
            let v = f.planar_velocity([x[0], x[1]]);
            [v[0], v[1], 0.0]
        })
    }

    /// The horizontal box of the outline, and ± the largest vertical semi-axis (unbounded in z
    /// for a shape without a height).
    fn bounds(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        self.at_time(t, |f| {
            let ((lo, hi), z) = (
                f.bounds,
                match f.straight {
                    Some(_) => f.shape.length * f.shape.max_half_height(),
                    None => f64::INFINITY,
                },
            );
            ([lo[0], lo[1], -z], [hi[0], hi[1], z])
        })
    }
}

/// The nearest point of a polyline: segment index, parameter along it and squared distance.
#[derive(Clone, Copy, Debug)]
struct Nearest {
    index: usize,
    u: f64,
    dist2: f64,
}

/// Most segments in a leaf of the bounding-box tree.
const LEAF: usize = 8;

/// The segments of a polyline with a bounding-box tree over runs of consecutive segments (a chain's
/// runs have tight boxes), for exact nearest-point queries in O(log n) away from the curve.
#[derive(Clone, Debug)]
struct Segments {
    start: Vec<[f64; 2]>,
    dir: Vec<[f64; 2]>,
    inv_len2: Vec<f64>,
    nodes: Vec<Node>,
}

/// A run of segments `first..last` with its bounding box and, unless a leaf, its two halves.
#[derive(Clone, Copy, Debug)]
struct Node {
    lo: [f64; 2],
    hi: [f64; 2],
    first: usize,
    last: usize,
    children: Option<(usize, usize)>,
}

impl Segments {
    /// Segments joining consecutive `points`, and the last to the first when `closed`.
    fn new(points: &[[f64; 2]], closed: bool) -> Self {
        let m = points.len();
        let count = if closed { m } else { m.saturating_sub(1) };
        let start: Vec<[f64; 2]> = points[..count].to_vec();
        let dir: Vec<[f64; 2]> = (0..count)
            .map(|i| sub(points[(i + 1) % m], points[i]))
            .collect();
        let inv_len2 = dir
            .iter()
            .map(|d| {
                let l2 = dot(*d, *d);
                if l2 > 0.0 { 1.0 / l2 } else { 0.0 }
            })
            .collect();
        let mut segments = Self {
            start,
            dir,
            inv_len2,
            nodes: Vec::new(),
        };
        if count > 0 {
            segments.build(0, count);
        }
        segments
    }

    /// Adds the node of segments `first..last` (and its subtree); returns its index.
    fn build(&mut self, first: usize, last: usize) -> usize {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for i in first..last {
            for q in [self.start[i], add(self.start[i], self.dir[i])] {
                lo = [lo[0].min(q[0]), lo[1].min(q[1])];
                hi = [hi[0].max(q[0]), hi[1].max(q[1])];
            }
        }
        let index = self.nodes.len();
        self.nodes.push(Node {
            lo,
            hi,
            first,
            last,
            children: None,
        });
        if last - first > LEAF {
            let mid = first + (last - first) / 2;
            let left = self.build(first, mid);
            let right = self.build(mid, last);
            self.nodes[index].children = Some((left, right));
        }
        index
    }

    /// The `i`-th vertex.
    fn point(&self, i: usize) -> [f64; 2] {
        self.start[i]
    }

    /// The nearest point itself.
    fn foot(&self, near: Nearest) -> [f64; 2] {
        axpy(self.start[near.index], near.u, self.dir[near.index])
    }

    /// Nearest point to `x` on any segment: depth-first through the tree, nearer half first, skipping
    /// every box farther than the best point so far.
    fn nearest(&self, x: [f64; 2]) -> Nearest {
        self.nearest_within(x, f64::INFINITY)
    }

    /// [`Segments::nearest`] among the points closer than `sqrt(r2)`; a result with `dist2 = r2`
    /// says there are none.
    fn nearest_within(&self, x: [f64; 2], r2: f64) -> Nearest {
        let mut best = Nearest {
            index: 0,
            u: 0.0,
            dist2: r2,
        };
        if self.nodes.is_empty() {
            return best;
        }
        // Depth ≤ log2(n / LEAF) + 1, at most one pending sibling per level.
        let mut stack = [0usize; 128];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top]];
            if box_dist2(x, node) >= best.dist2 {
                continue;
            }
            match node.children {
                None => (node.first..node.last).for_each(|s| self.test(s, x, &mut best)),
                Some((a, b)) => {
                    let (da, db) = (box_dist2(x, &self.nodes[a]), box_dist2(x, &self.nodes[b]));
                    let (near, far) = if da <= db { (a, b) } else { (b, a) };
                    if top + 2 <= stack.len() {
                        stack[top] = far;
                        stack[top + 1] = near;
                        top += 2;
                    } else {
                        // Unreachable for any polyline that fits in memory; stay exact regardless.
                        (node.first..node.last).for_each(|s| self.test(s, x, &mut best));
                    }
                }
            }
        }
        best
    }

    /// Updates `best` with segment `s`.
    fn test(&self, s: usize, x: [f64; 2], best: &mut Nearest) {
        let w = sub(x, self.start[s]);
        let d = self.dir[s];
        let u = (dot(w, d) * self.inv_len2[s]).clamp(0.0, 1.0);
        let e = [w[0] - u * d[0], w[1] - u * d[1]];
        let d2 = dot(e, e);
        if d2 < best.dist2 {
            *best = Nearest {
                index: s,
                u,
                dist2: d2,
            };
        }
    }
}

/// Squared distance from `x` to the box of `node` (0 inside).
fn box_dist2(x: [f64; 2], node: &Node) -> f64 {
    let dx = (node.lo[0] - x[0]).max(x[0] - node.hi[0]).max(0.0);
    let dy = (node.lo[1] - x[1]).max(x[1] - node.hi[1]).max(0.0);
    dx * dx + dy * dy
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// a + s·b.
fn axpy(a: [f64; 2], s: f64, b: [f64; 2]) -> [f64; 2] {
    [a[0] + s * b[0], a[1] + s * b[1]]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: [f64; 2]) -> f64 {
    a[0].hypot(a[1])
}

/// `a` scaled to unit length (unchanged if zero).
fn unit(a: [f64; 2]) -> [f64; 2] {
    let r = norm(a);
    if r > 0.0 { a.map(|v| v / r) } else { a }
}
