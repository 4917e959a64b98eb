//! A straight 3D body given as a closed triangle surface (a user's own fish, read from an STL or OBJ
//! file by the case reader), bent by the same midline kinematics as the elliptic body.
//!
//! The mesh is put in the straight body's frame: its +x axis runs from the snout (its smallest x) to
//! the tail, z is up, it is scaled uniformly so that its extent along x is the body length L, and
//! it is centred in y and z on its bounding box. A point's straight-body coordinates (s, n, z) are
//! then its arc length, lateral offset and height, as for [`crate::section::StraightBody`].
//!
//! The signed distance is exact: the nearest triangle by a bounding-volume tree and the closest
//! point on it, signed by the angle-weighted pseudo-normal of the nearest feature (face, edge or
//! vertex; Bærentzen & Aanæs 2005, exact for a closed, consistently oriented surface). The midline
//! nodes carry the sections the mass properties need: each section's half-width and half-height (the
//! extremes of the mesh's cut by the plane s = s_k) and the vertical chords of the body at
//! [`CHORDS`] lateral stations across it, n = −w cos((j + ½)π/M): Gauss–Chebyshev's rule for
//! ∫ c(n) dn = w ∫ c(wx) sqrt(1 − x²) / sqrt(1 − x²) dx, exact for an elliptic section (where
//! c sqrt(1 − x²) is a quadratic) and spectrally accurate for smooth ones, whose chords fall to zero
//! like a square root at the sides. They give the mass, centroid, momentum and inertia of the fish
//! (the role of the elliptic body's Gauss–Chebyshev rule of the second kind).

use crate::error::SwimmerError;
use crate::section::{Foot, StraightBody};

/// A triangle surface as read from a file, in the file's units: vertices and, per triangle, the
/// indices of its three corners (counter-clockwise seen from outside, or all clockwise).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions (x along the body from the snout, z up), any length unit.
    pub vertices: Vec<[f64; 3]>,
    /// Corner indices into `vertices`.
    pub triangles: Vec<[usize; 3]>,
}

impl TriangleMesh {
    /// A closed, outward-oriented triangulation of the elliptic-section body `body` (m): `rings`
    /// sections at s = L u², u = i/`rings` (graded towards the round snout), of `around` points each
    /// (rounded up to a multiple of 4), closed by an apex at the snout and, at the tail, by the
    /// vertical trailing edge where the width ends (the tail's section is a segment of height 2h(L)).
    /// Its quads are split so that it is its own mirror image in the horizontal plane (z → −z), as the
    /// body is: no heave force, roll or pitch moment from the triangulation. The built-in fish as a
    /// mesh, to check a meshed body against the profiled one or to start a fish of one's own from.
    pub fn of_sections(body: &StraightBody, rings: usize, around: usize) -> Self {
        let rings = rings.max(2);
        let around = around.max(4).div_ceil(4) * 4;
        // (cos θ, sin θ) of point k, θ = 2πk/around, taken from the upper half (and exact at θ = π)
        // so that points k and around − k are mirror images to the bit.
        let unit = |k: usize| {
            let k = k % around;
            let (m, sign) = if k > around / 2 {
                (around - k, -1.0)
            } else {
                (k, 1.0)
            };
            if 2 * m == around {
                return (-1.0, 0.0);
            }
            let (sin, cos) = (2.0 * std::f64::consts::PI * m as f64 / around as f64).sin_cos();
            (cos, sign * sin)
        };
        let mut vertices = vec![[0.0, 0.0, 0.0]];
        for i in 1..rings {
            let u = i as f64 / rings as f64;
            let s = body.length * u * u;
            let (w, h) = (body.half_width(s), body.half_height(s));
            for k in 0..around {
                let (cos, sin) = unit(k);
                vertices.push([s, w * cos, h * sin]);
            }
        }
        // The trailing edge: one vertex per height h(L) sin θ, shared by θ and π − θ.
        let edge = vertices.len();
        let quarter = around / 4;
        let tail_height = body.half_height(body.length);
        for j in 0..=2 * quarter {
            vertices.push([body.length, 0.0, tail_height * unit(3 * quarter + j).1]);
        }
        let ring = |i: usize, k: usize| 1 + (i - 1) * around + k % around;
        // The edge vertex of ring point k: θ from −π/2 up to π/2 on the right (n > 0), back down on the left.
        let on_edge = |k: usize| {
            let j = (k % around + quarter) % around;
            edge + if j <= 2 * quarter { j } else { 4 * quarter - j }
        };
        let last = rings - 1;
        // The quad a b d c (a, b on one ring, c, d on the next) split along a–d above the horizontal
        // plane (θ in [0, π)) and along b–c below it, so the surface is its own mirror image in z.
        let quad = |triangles: &mut Vec<[usize; 3]>, k: usize, [a, b, c, d]: [usize; 4]| {
            if k < around / 2 {
                triangles.extend([[a, b, d], [a, d, c]]);
            } else {
                triangles.extend([[a, b, c], [b, d, c]]);
            }
        };
        let mut triangles = Vec::new();
        for k in 0..around {
            triangles.push([0, ring(1, k + 1), ring(1, k)]);
            let corners = [ring(last, k), ring(last, k + 1), on_edge(k), on_edge(k + 1)];
            quad(&mut triangles, k, corners);
        }
        for i in 1..last {
            for k in 0..around {
                let corners = [
                    ring(i, k),
                    ring(i, k + 1),
                    ring(i + 1, k),
                    ring(i + 1, k + 1),
                ];
                quad(&mut triangles, k, corners);
            }
        }
        Self {
            vertices,
            triangles,
        }
    }
}

/// Lateral stations of each section's chord rule (Gauss–Chebyshev points across the width).
pub const CHORDS: usize = 24;

/// One midline node's section of the straight mesh body (m, m²).
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Largest |n| of the section and of the vertices between it and its neighbouring nodes, m: the
    /// outline through the nodes holds the surface.
    pub half_width: f64,
    /// Largest |z| of the section and of those vertices, m.
    pub half_height: f64,
    /// (n, chord × weight): the lateral station (m) and the body's vertical chord there times the
    /// station's quadrature weight (m²); their sum is the section's area.
    pub chords: Vec<(f64, f64)>,
}

/// The straight body of a closed triangle mesh with its search tree and sections (SI, metres).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshBody {
    length: f64,
    vertices: Vec<[f64; 3]>,
    triangles: Vec<[usize; 3]>,
    face_normals: Vec<[f64; 3]>,
    /// Per triangle, the pseudo-normal of its edge k (corners k and k + 1).
    edge_normals: Vec<[[f64; 3]; 3]>,
    vertex_normals: Vec<[f64; 3]>,
    tree: Vec<Node>,
    volume: f64,
    wetted_area: f64,
    /// Largest |n| and |z| over the vertices, m.
    reach: [f64; 2],
    sections: Vec<Section>,
}

/// A node of the bounding-volume tree: its box and either two children or a run of triangles.
#[derive(Clone, Debug, PartialEq)]
struct Node {
    lo: [f64; 3],
    hi: [f64; 3],
    /// Children (`left`, `right`) of an inner node, or the triangle range [`left`, `right`) of a leaf.
    left: usize,
    right: usize,
    leaf: bool,
}

/// Triangles per leaf of the tree.
const LEAF: usize = 4;

/// Which feature of a triangle holds the closest point.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Feature {
    Vertex(usize),
    /// Edge k: corners k and k + 1.
    Edge(usize),
    Face,
}

impl MeshBody {
    /// The body of `mesh` scaled to length `length` (m), with sections at the `segments` + 1
    /// midline nodes s_k = k L / segments. Refused: fewer than 4 triangles, a corner index out of
    /// range, a non-finite vertex, a triangle of (nearly) zero area, a surface that is not closed
    /// and consistently oriented (every edge shared by exactly two triangles, once in each
    /// direction), more than one shell, or no extent along x.
    pub fn new(mesh: &TriangleMesh, length: f64, segments: usize) -> Result<Self, SwimmerError> {
        let bad =
            |allowed: &str, value: f64| Err(SwimmerError::invalid("fish.mesh", allowed, value));
        if mesh.triangles.len() < 4 {
            return bad(
                "a closed surface of at least 4 triangles (the value: triangles)",
                mesh.triangles.len() as f64,
            );
        }
        if let Some(v) = mesh.vertices.iter().flatten().find(|v| !v.is_finite()) {
            return bad("finite vertex coordinates", *v);
        }
        let nv = mesh.vertices.len();
        if let Some(t) = mesh
            .triangles
            .iter()
            .position(|t| t.iter().any(|&i| i >= nv))
        {
            return bad(
                "corner indices below the number of vertices (the value: the triangle)",
                t as f64,
            );
        }
        let open = open_edges(&mesh.triangles);
        if open > 0 {
            return bad(
                "a closed, consistently oriented surface: every edge shared by exactly two triangles, once \
                 in each direction (the value: edges that are not)",
                open as f64,
            );
        }
        let shells = shells(&mesh.triangles, nv);
        if shells > 1 {
            return bad(
                "a single closed surface (the value: separate closed shells; join fins to the body)",
                shells as f64,
            );
        }
        let (lo, hi) = bounding_box(&mesh.vertices);
        let extent = hi[0] - lo[0];
        if extent <= 0.0 {
            return bad("a surface with an extent along x (its body axis)", extent);
        }
        let scale = length / extent;
        let centre = [0.0, 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])];
        let vertices: Vec<[f64; 3]> = mesh
            .vertices
            .iter()
            .map(|v| {
                [
                    (v[0] - lo[0]) * scale,
                    (v[1] - centre[1]) * scale,
                    (v[2] - centre[2]) * scale,
                ]
            })
            .collect();
        let mut triangles = mesh.triangles.clone();
        let signed: f64 = triangles
            .iter()
            .map(|t| dot(vertices[t[0]], cross(vertices[t[1]], vertices[t[2]])) / 6.0)
            .sum();
        if signed < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let mut face_normals = Vec::with_capacity(triangles.len());
        let mut wetted_area = 0.0;
        for (k, t) in triangles.iter().enumerate() {
            let [a, b, c] = t.map(|i| vertices[i]);
            let n = cross(sub(b, a), sub(c, a));
            let twice = norm(n);
            let longest = norm2(sub(b, a)).max(norm2(sub(c, b))).max(norm2(sub(a, c)));
            if twice <= 1e-12 * longest {
                return bad(
                    "triangles of non-zero area, none thinner than 1e-12 of its longest edge (the value: \
                     the first that is)",
                    k as f64,
                );
            }
            wetted_area += 0.5 * twice;
            face_normals.push(n.map(|v| v / twice));
        }
        let (edge_normals, vertex_normals) = pseudo_normals(&vertices, &triangles, &face_normals);
        let reach = [1, 2].map(|d| vertices.iter().map(|v| v[d].abs()).fold(0.0, f64::max));
        let mut body = Self {
            length,
            vertices,
            triangles,
            face_normals,
            edge_normals,
            vertex_normals,
            tree: Vec::new(),
            volume: signed.abs(),
            wetted_area,
            reach,
            sections: Vec::new(),
        };
        body.build_tree();
        let segments = segments.max(1);
        let ds = length / segments as f64;
        body.sections = (0..=segments)
            .map(|k| body.section(ds * k as f64))
            .collect::<Result<_, _>>()?;
        // The outline through the nodes must hold the surface between them: each node's extremes
        // also cover the vertices of the intervals on either side.
        for v in &body.vertices {
            let k = ((v[0] / ds).floor() as usize).min(segments - 1);
            for node in [k, k + 1] {
                let sec = &mut body.sections[node];
                sec.half_width = sec.half_width.max(v[1].abs());
                sec.half_height = sec.half_height.max(v[2].abs());
            }
        }
        Ok(body)
    }

    /// Body length L, m.
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Enclosed volume (divergence theorem over the triangles), m³.
    pub fn volume(&self) -> f64 {
        self.volume
    }

    /// Surface area of the straight body (the triangles' areas), m².
    pub fn wetted_area(&self) -> f64 {
        self.wetted_area
    }

    /// The sections at the midline nodes, snout to tail.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// Largest half-width of the body (its vertices' largest |n|), m.
    pub fn max_half_width(&self) -> f64 {
        self.reach[0]
    }

    /// Largest half-height of the body (its vertices' largest |z|), m.
    pub fn max_half_height(&self) -> f64 {
        self.reach[1]
    }

    /// Signed distance (m, negative inside) of the straight-body point (s, n, z) (m), exact.
    pub fn distance(&self, s: f64, n: f64, z: f64) -> f64 {
        self.nearest(s, n, z).0.distance
    }

    /// The nearest surface point of (s, n, z) (m) with its signed distance, and the surface's
    /// outward pseudo-normal there (the face's normal, or the edge's or vertex's pseudo-normal).
    pub fn nearest(&self, s: f64, n: f64, z: f64) -> (Foot, [f64; 3]) {
        let p = [s, n, z];
        match self.search(p, f64::INFINITY) {
            Some(hit) => self.foot(p, hit),
            // A tree always holds a triangle at a finite distance.
            None => (
                Foot {
                    distance: f64::INFINITY,
                    s,
                    n,
                    z,
                },
                [1.0, 0.0, 0.0],
            ),
        }
    }

    /// [`MeshBody::nearest`] where the surface is nearer than `r` (m); elsewhere `None` and a signed
    /// distance of magnitude `r`, its sign from the crossings of a vertical ray ([`MeshBody::inside`]).
    /// The search prunes every part of the tree farther than `r`, so points away from the surface
    /// (deep inside, or off the immersed boundary's band) cost a few boxes and one ray.
    pub fn distance_within(
        &self,
        s: f64,
        n: f64,
        z: f64,
        r: f64,
    ) -> (f64, Option<(Foot, [f64; 3])>) {
        let p = [s, n, z];
        match self.search(p, r * r) {
            Some(hit) => {
                let found = self.foot(p, hit);
                (found.0.distance, Some(found))
            }
            None => (if self.inside(p) { -r } else { r }, None),
        }
    }

    /// Whether `p` (m) is inside the body: an odd number of the surface's crossings above it on the
    /// vertical line through it (moved by 1e-9 L off the mesh's own stations, as in
    /// [`MeshBody::chord`]). Meant for points away from the surface, where that move cannot change
    /// the answer.
    pub fn inside(&self, p: [f64; 3]) -> bool {
        let (s, n) = self.off_stations(p[0], p[1], 1.0);
        let mut crossings = 0usize;
        self.visit(
            |lo, hi| s >= lo[0] && s <= hi[0] && n >= lo[1] && n <= hi[1] && hi[2] >= p[2],
            |t| crossings += usize::from(self.crossing(t, s, n).is_some_and(|zc| zc > p[2])),
        );
        crossings % 2 == 1
    }

    /// Calls `each` on every triangle in the leaves of the tree reached through boxes (lo, hi) that
    /// `keep` accepts: the triangles a query bounded by those boxes needs, in the tree's order.
    fn visit(&self, keep: impl Fn([f64; 3], [f64; 3]) -> bool, mut each: impl FnMut(usize)) {
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = &self.tree[i];
            if !keep(node.lo, node.hi) {
                continue;
            }
            if node.leaf {
                (node.left..node.right).for_each(&mut each);
            } else {
                stack.push(node.left);
                stack.push(node.right);
            }
        }
    }

    /// The nearest triangle of `p` closer than sqrt(`limit2`) (m): squared distance, triangle, its
    /// closest point and the feature that holds it.
    fn search(&self, p: [f64; 3], limit2: f64) -> Option<(f64, usize, [f64; 3], Feature)> {
        let mut best: Option<(f64, usize, [f64; 3], Feature)> = None;
        let mut bound = limit2;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = &self.tree[i];
            if box_distance2(p, node.lo, node.hi) >= bound {
                continue;
            }
            if node.leaf {
                for t in node.left..node.right {
                    let [a, b, c] = self.triangles[t].map(|v| self.vertices[v]);
                    let (q, feature) = closest_on_triangle(p, a, b, c);
                    let d2 = norm2(sub(p, q));
                    if d2 < bound {
                        bound = d2;
                        best = Some((d2, t, q, feature));
                    }
                }
            } else {
                let (l, r) = (&self.tree[node.left], &self.tree[node.right]);
                let (dl, dr) = (box_distance2(p, l.lo, l.hi), box_distance2(p, r.lo, r.hi));
                // Visit the nearer child first: pushed last.
                if dl < dr {
                    stack.push(node.right);
                    stack.push(node.left);
                } else {
                    stack.push(node.left);
                    stack.push(node.right);
                }
            }
        }
        best
    }

    /// The foot and pseudo-normal of a search's hit for `p`, its distance signed by the normal.
    fn foot(&self, p: [f64; 3], hit: (f64, usize, [f64; 3], Feature)) -> (Foot, [f64; 3]) {
        let (d2, t, q, feature) = hit;
        let normal = match feature {
            Feature::Face => self.face_normals[t],
            Feature::Edge(k) => self.edge_normals[t][k],
            Feature::Vertex(k) => self.vertex_normals[self.triangles[t][k]],
        };
        let side = dot(sub(p, q), normal);
        let d = d2.sqrt();
        (
            Foot {
                distance: if side < 0.0 { -d } else { d },
                s: q[0],
                n: q[1],
                z: q[2],
            },
            normal,
        )
    }

    /// (s, n) (m) moved by `k` · 1e-9 L (by √2 and √3 of it) off the mesh's own stations, in s
    /// towards the body's middle (so a blunt snout or tail keeps its end section).
    fn off_stations(&self, s: f64, n: f64, k: f64) -> (f64, f64) {
        let e = k * 1e-9 * self.length;
        let inward = if s < 0.5 * self.length { 1.0 } else { -1.0 };
        (
            s + inward * std::f64::consts::SQRT_2 * e,
            n + 3f64.sqrt() * e,
        )
    }

    /// The height (m) where triangle `t` crosses the vertical line through (s, n) (m), if it does.
    fn crossing(&self, t: usize, s: f64, n: f64) -> Option<f64> {
        let [a, b, c] = self.triangles[t].map(|i| self.vertices[i]);
        let e = |p: [f64; 3], q: [f64; 3]| (q[0] - p[0]) * (n - p[1]) - (q[1] - p[1]) * (s - p[0]);
        let (ea, eb, ec) = (e(b, c), e(c, a), e(a, b));
        let inside = (ea >= 0.0 && eb >= 0.0 && ec >= 0.0) || (ea <= 0.0 && eb <= 0.0 && ec <= 0.0);
        let total = ea + eb + ec;
        (inside && total != 0.0).then(|| (ea * a[2] + eb * b[2] + ec * c[2]) / total)
    }

    /// The section at arc length `s` (m): the cut's extremes and the chord rule across it.
    fn section(&self, s: f64) -> Result<Section, SwimmerError> {
        let (mut w, mut h) = (0.0f64, 0.0f64);
        self.visit(
            |lo, hi| s >= lo[0] && s <= hi[0],
            |t| {
                let c = self.triangles[t].map(|i| self.vertices[i]);
                for k in 0..3 {
                    let (a, b) = (c[k], c[(k + 1) % 3]);
                    if a[0] == s {
                        w = w.max(a[1].abs());
                        h = h.max(a[2].abs());
                    }
                    if (a[0] - s) * (b[0] - s) < 0.0 {
                        let u = (s - a[0]) / (b[0] - a[0]);
                        w = w.max((a[1] + u * (b[1] - a[1])).abs());
                        h = h.max((a[2] + u * (b[2] - a[2])).abs());
                    }
                }
            },
        );
        let chords = if w > 0.0 {
            (0..CHORDS)
                .map(|j| {
                    let (sin, cos) =
                        (std::f64::consts::PI * (j as f64 + 0.5) / CHORDS as f64).sin_cos();
                    let n = -w * cos;
                    let weight = std::f64::consts::PI / CHORDS as f64 * w * sin;
                    Ok((n, self.chord(s, n)? * weight))
                })
                .collect::<Result<_, SwimmerError>>()?
        } else {
            Vec::new()
        };
        Ok(Section {
            half_width: w,
            half_height: h,
            chords,
        })
    }

    /// The body's total vertical chord (m) on the vertical line through (s, n) (m): the crossings of
    /// the triangles, sorted, paired in and out. The line is moved by 1e-9 L in s and n off the
    /// mesh's own stations, so that it passes through no edge or vertex of a mesh built on them.
    ///
    /// A line that still meets an edge or vertex can count a crossing twice (an odd count): it is
    /// moved farther, up to twice, and an odd count after that is refused.
    fn chord(&self, s0: f64, n0: f64) -> Result<f64, SwimmerError> {
        for k in [1.0, 7.3, 31.7] {
            let (s, n) = self.off_stations(s0, n0, k);
            let mut z = Vec::new();
            self.visit(
                |lo, hi| s >= lo[0] && s <= hi[0] && n >= lo[1] && n <= hi[1],
                |t| z.extend(self.crossing(t, s, n)),
            );
            if z.len().is_multiple_of(2) {
                z.sort_by(f64::total_cmp);
                return Ok(z.chunks_exact(2).map(|p| p[1] - p[0]).sum());
            }
        }
        Err(SwimmerError::invalid(
            "fish.mesh",
            "a surface every vertical line crosses an even number of times (the value: the arc \
             length of a section where one does not, body lengths)",
            s0 / self.length,
        ))
    }

    /// Builds the bounding-volume tree, reordering the triangles (and their normals) by it.
    fn build_tree(&mut self) {
        let n = self.triangles.len();
        let centres: Vec<[f64; 3]> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i]);
                [0, 1, 2].map(|d| (a[d] + b[d] + c[d]) / 3.0)
            })
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        let mut tree = Vec::with_capacity(2 * n / LEAF + 1);
        self.split(&mut order, 0, n, &centres, &mut tree);
        self.triangles = order.iter().map(|&k| self.triangles[k]).collect();
        self.face_normals = order.iter().map(|&k| self.face_normals[k]).collect();
        self.edge_normals = order.iter().map(|&k| self.edge_normals[k]).collect();
        self.tree = tree;
    }

    /// Adds the node of triangles `order[first..last]` (and its subtree) to `tree`; returns its index.
    fn split(
        &self,
        order: &mut [usize],
        first: usize,
        last: usize,
        centres: &[[f64; 3]],
        tree: &mut Vec<Node>,
    ) -> usize {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &k in &order[first..last] {
            for &v in &self.triangles[k] {
                for d in 0..3 {
                    lo[d] = lo[d].min(self.vertices[v][d]);
                    hi[d] = hi[d].max(self.vertices[v][d]);
                }
            }
        }
        let index = tree.len();
        tree.push(Node {
            lo,
            hi,
            left: first,
            right: last,
            leaf: true,
        });
        if last - first > LEAF {
            let axis = (0..3)
                .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
                .unwrap_or(0);
            let mid = first + (last - first) / 2;
            order[first..last].select_nth_unstable_by(mid - first, |&a, &b| {
                centres[a][axis].total_cmp(&centres[b][axis])
            });
            let left = self.split(order, first, mid, centres, tree);
            let right = self.split(order, mid, last, centres, tree);
            tree[index] = Node {
                lo,
                hi,
                left,
                right,
                leaf: false,
            };
        }
        index
    }
}

/// The number of separate shells of `triangles` over `vertices` vertices: triangles joined through
/// shared vertices (a union–find).
fn shells(triangles: &[[usize; 3]], vertices: usize) -> usize {
    let mut parent: Vec<usize> = (0..vertices).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for t in triangles {
        for k in 1..3 {
            let (a, b) = (root(&mut parent, t[0]), root(&mut parent, t[k]));
            parent[a] = b;
        }
    }
    let mut used = vec![false; vertices];
    for t in triangles {
        for &v in t {
            used[v] = true;
        }
    }
    (0..vertices)
        .filter(|&v| used[v] && root(&mut parent, v) == v)
        .count()
}

/// Edges not shared by exactly two triangles once in each direction.
fn open_edges(triangles: &[[usize; 3]]) -> usize {
    let mut edges: std::collections::HashMap<(usize, usize), (u32, u32)> =
        std::collections::HashMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = edges.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    edges.values().filter(|&&c| c != (1, 1)).count()
}

/// The angle-weighted pseudo-normals: per triangle the normal of each edge (the sum of its two
/// faces' normals, normalised) and per vertex the sum of its faces' normals weighted by their
/// angles there, normalised.
fn pseudo_normals(
    vertices: &[[f64; 3]],
    triangles: &[[usize; 3]],
    faces: &[[f64; 3]],
) -> (Vec<[[f64; 3]; 3]>, Vec<[f64; 3]>) {
    let mut by_edge: std::collections::HashMap<(usize, usize), [f64; 3]> =
        std::collections::HashMap::new();
    let mut at_vertex = vec![[0.0; 3]; vertices.len()];
    for (t, f) in triangles.iter().zip(faces) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let e = by_edge.entry((a.min(b), a.max(b))).or_insert([0.0; 3]);
            *e = add(*e, *f);
            let (p, q, r) = (
                vertices[t[k]],
                vertices[t[(k + 1) % 3]],
                vertices[t[(k + 2) % 3]],
            );
            let (u, v) = (sub(q, p), sub(r, p));
            let angle = norm(cross(u, v)).atan2(dot(u, v));
            at_vertex[t[k]] = add(at_vertex[t[k]], f.map(|c| c * angle));
        }
    }
    let edges = triangles
        .iter()
        .map(|t| {
            [0, 1, 2].map(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                unit(by_edge[&(a.min(b), a.max(b))])
            })
        })
        .collect();
    (edges, at_vertex.into_iter().map(unit).collect())
}

/// The closest point to `p` on triangle (a, b, c) and the feature it lies on (Ericson,
/// Real-Time Collision Detection, Sec. 5.1.5: Voronoi regions of the corners, edges and face).
fn closest_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> ([f64; 3], Feature) {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (axpy(a, v, ab), Feature::Edge(0));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (axpy(a, w, ac), Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (axpy(b, w, sub(c, b)), Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (axpy(axpy(a, v, ab), w, ac), Feature::Face)
}

/// The bounding box (low, high corners) of `points`.
fn bounding_box(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    points.iter().fold(
        ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
        |(lo, hi), p| {
            (
                [0, 1, 2].map(|d| lo[d].min(p[d])),
                [0, 1, 2].map(|d| hi[d].max(p[d])),
            )
        },
    )
}

/// Squared distance from `p` to the box [lo, hi] (0 inside).
fn box_distance2(p: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> f64 {
    (0..3)
        .map(|d| {
            let e = (lo[d] - p[d]).max(p[d] - hi[d]).max(0.0);
            e * e
        })
        .sum()
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn axpy(a: [f64; 3], s: f64, b: [f64; 3]) -> [f64; 3] {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm2(a: [f64; 3]) -> f64 {
    dot(a, a)
}

fn norm(a: [f64; 3]) -> f64 {
    norm2(a).sqrt()
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let m = norm(a);
    if m > 0.0 { a.map(|v| v / m) } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The area of the elliptic body's surface r(s, θ) = (s, w cos θ, h sin θ): ∫∫ |r_s × r_θ| dθ ds,
    /// the midpoint rule in u with s = u² (graded towards the snout) and in θ, w' and h' by
    /// central differences.
    fn surface_area(e: &StraightBody) -> f64 {
        let (nu, nt) = (20_000, 64);
        let mut area = 0.0;
        for i in 0..nu {
            let u = (i as f64 + 0.5) / nu as f64;
            let s = u * u;
            let d = 1e-7 * u;
            let (w, h) = (e.half_width(s), e.half_height(s));
            let dw = (e.half_width(s + d) - e.half_width(s - d)) / (2.0 * d);
            let dh = (e.half_height(s + d) - e.half_height(s - d)) / (2.0 * d);
            for k in 0..nt {
                let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / nt as f64;
                let (c, sn) = (th.cos(), th.sin());
                let x = dw * h * c * c + dh * w * sn * sn;
                area += (x * x + (h * c).powi(2) + (w * sn).powi(2)).sqrt()
                    * (2.0 * std::f64::consts::PI / nt as f64)
                    * (2.0 * u / nu as f64);
            }
        }
        area
    }

    fn elliptic() -> StraightBody {
        StraightBody::carangiform(1.0)
    }

    /// The 12 triangles of the box [0, 1] × [−0.1, 0.1] × [−0.2, 0.2], outward.
    fn box_mesh() -> TriangleMesh {
        let (x, y, z) = ([0.0, 1.0], [-0.1, 0.1], [-0.2, 0.2]);
        let vertices = (0..8)
            .map(|i| [x[i & 1], y[(i >> 1) & 1], z[(i >> 2) & 1]])
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        TriangleMesh {
            vertices,
            triangles,
        }
    }

    /// The exact signed distance to that box.
    fn box_distance(p: [f64; 3]) -> f64 {
        let q = [(p[0] - 0.5).abs() - 0.5, p[1].abs() - 0.1, p[2].abs() - 0.2];
        let outside = q.map(|v| v.max(0.0));
        norm(outside) + q[0].max(q[1]).max(q[2]).min(0.0)
    }

    #[test]
    fn the_distance_to_a_box_is_exact_at_its_faces_edges_and_corners_inside_and_out() {
        let b = MeshBody::new(&box_mesh(), 1.0, 16).unwrap();
        assert!((b.volume() - 0.08).abs() < 1e-15);
        assert!((b.wetted_area() - 2.0 * (0.2 + 0.4 + 0.08)).abs() < 1e-14);
        for i in 0..=12 {
            for j in 0..=8 {
                for k in 0..=8 {
                    let p = [
                        -0.3 + 1.6 * i as f64 / 12.0,
                        -0.3 + 0.6 * j as f64 / 8.0,
                        -0.35 + 0.7 * k as f64 / 8.0,
                    ];
                    let got = b.distance(p[0], p[1], p[2]);
                    let want = box_distance(p);
                    assert!((got - want).abs() < 1e-14, "{p:?}: {got} vs {want}");
                }
            }
        }
        // Its sections: 0.4 tall and 0.2 wide everywhere along it. The Chebyshev rule integrates a
        // constant chord with the factor (π/2M)/sin(π/2M) (its weights sum to that times 2w).
        let s = &b.sections()[5];
        let area: f64 = s.chords.iter().map(|c| c.1).sum();
        let x = std::f64::consts::PI / (2.0 * CHORDS as f64);
        assert!((s.half_width - 0.1).abs() < 1e-15 && (s.half_height - 0.2).abs() < 1e-15);
        assert!((area - 0.08 * x / x.sin()).abs() < 1e-14, "{area}");
        // The blunt ends keep their sections: the chord lines there are moved inwards.
        for end in [0, 16] {
            let a: f64 = b.sections()[end].chords.iter().map(|c| c.1).sum();
            assert!((a - area).abs() < 1e-14, "node {end}: {a} vs {area}");
        }
    }

    #[test]
    fn the_triangulated_body_is_its_own_mirror_image_in_the_horizontal_plane() {
        let mesh = TriangleMesh::of_sections(&elliptic(), 12, 16);
        // Each triangle as its corners' positions, rotated to start at the smallest (orientation kept).
        let key = |t: [[f64; 3]; 3]| {
            let bits = t.map(|v| v.map(|x| (x + 0.0).to_bits()));
            let first = (0..3).min_by_key(|&k| bits[k]).unwrap_or(0);
            [0, 1, 2].map(|k| bits[(first + k) % 3])
        };
        let faces: std::collections::HashSet<_> = mesh
            .triangles
            .iter()
            .map(|t| key(t.map(|i| mesh.vertices[i])))
            .collect();
        for t in &mesh.triangles {
            // Mirrored in z, a triangle turns inside out: reverse its corners to keep it outward.
            let [a, b, c] = t.map(|i| {
                let v = mesh.vertices[i];
                [v[0], v[1], -v[2]]
            });
            assert!(faces.contains(&key([a, c, b])), "{t:?} has no mirror image");
        }
    }

    #[test]
    fn a_triangulated_elliptic_body_has_the_elliptic_bodys_distance_volume_and_sections() {
        let e = elliptic();
        let mesh = TriangleMesh::of_sections(&e, 400, 96);
        let b = MeshBody::new(&mesh, 1.0, 64).unwrap();
        // The polyhedron is inscribed: smaller by about the sag of its facets, (π/96)²/2 ≈ 5e-4.
        // Its area is the surface's, slope along s included, which the elliptic body's slender-body
        // wetted area (∫ perimeter ds) leaves out.
        let (v, a) = (b.volume() / e.volume(), b.wetted_area() / surface_area(&e));
        assert!(v < 1.0 && v > 0.998, "volume ratio {v}");
        assert!(a < 1.0 && a > 0.998, "area ratio {a}");
        for &(s, n, z) in &[
            (0.5, 0.03, 0.01),
            (0.5, 0.0, 0.09),
            (0.3, 0.02, 0.05),
            (0.02, 0.01, 0.0),
            (-0.01, 0.0, 0.005),
            (0.97, 0.0, 0.01),
            (0.7, -0.05, -0.02),
            (0.5, 0.0, 0.0),
            (0.4, 0.01, -0.03),
        ] {
            let (got, want) = (b.distance(s, n, z), e.distance(s, n, z, f64::INFINITY));
            assert!(
                (got - want).abs() < 2e-4,
                "({s}, {n}, {z}): {got} vs {want}"
            );
        }
        // The chord rule is exact for an ellipse; the polygon of 96 sides inscribed in it is smaller by
        // its sag, 7e-4, and its piecewise linear chords make the rule err by about as much.
        for (k, sec) in b.sections().iter().enumerate().skip(4).take(56) {
            let s = k as f64 / 64.0;
            let area: f64 = sec.chords.iter().map(|c| c.1).sum();
            let exact = std::f64::consts::PI * e.half_width(s) * e.half_height(s);
            assert!(
                (area / exact - 1.0).abs() < 2e-3,
                "s = {s}: {area} vs {exact}"
            );
            // The extremes cover the surface from the node before to the node after.
            let most = |f: &dyn Fn(f64) -> f64| {
                (0..=100)
                    .map(|i| f(s + (i as f64 / 50.0 - 1.0) / 64.0))
                    .fold(0.0, f64::max)
            };
            let (w, h) = (most(&|x| e.half_width(x)), most(&|x| e.half_height(x)));
            assert!(
                sec.half_width >= 0.998 * e.half_width(s) && sec.half_width <= w * (1.0 + 1e-9)
            );
            assert!(
                sec.half_height >= 0.998 * e.half_height(s) && sec.half_height <= h * (1.0 + 1e-9)
            );
        }
    }

    #[test]
    fn a_mesh_turned_inside_out_is_turned_back_and_any_scale_is_put_to_the_body_length() {
        let mut mesh = box_mesh();
        for t in &mut mesh.triangles {
            t.swap(1, 2);
        }
        for v in &mut mesh.vertices {
            *v = [3.0 * v[0] + 7.0, 3.0 * v[1] - 2.0, 3.0 * v[2] + 0.5];
        }
        let b = MeshBody::new(&mesh, 1.0, 16).unwrap();
        assert!((b.volume() - 0.08).abs() < 1e-14);
        assert!((b.distance(0.5, 0.0, 0.0) + 0.1).abs() < 1e-14);
        assert!((b.distance(1.5, 0.0, 0.0) - 0.5).abs() < 1e-14);
    }

    #[test]
    fn open_inconsistent_or_degenerate_meshes_are_refused_naming_the_field() {
        let mut open = box_mesh();
        open.triangles.pop();
        let mut flipped = box_mesh();
        flipped.triangles[3].swap(1, 2);
        let mut out_of_range = box_mesh();
        out_of_range.triangles[0][1] = 8;
        let mut flat = box_mesh();
        for v in &mut flat.vertices {
            v[0] = 0.0;
        }
        let mut two = box_mesh();
        let far = box_mesh();
        two.vertices
            .extend(far.vertices.iter().map(|v| [v[0] + 2.0, v[1], v[2]]));
        two.triangles
            .extend(far.triangles.iter().map(|t| t.map(|i| i + 8)));
        for (mesh, says) in [
            (two, "single closed surface"),
            (open, "closed"),
            (flipped, "closed"),
            (out_of_range, "corner indices"),
            (flat, "extent along x"),
        ] {
            let e = MeshBody::new(&mesh, 1.0, 16).unwrap_err().to_string();
            assert!(e.starts_with("fish.mesh:") && e.contains(says), "{e}");
        }
    }
}
