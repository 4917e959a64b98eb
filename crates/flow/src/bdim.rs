//! The measured immersed-boundary data of one time level: for every velocity face near or inside a
//! body, its fluid fraction μ₀, first moment μ₁·n and the body velocity there and at its neighbours.

use crate::body::{Body, mu0, mu1};
use crate::grid::{GHOST, Grid};
use rayon::prelude::*;

/// BDIM data of one velocity face.
#[derive(Clone, Debug)]
pub struct BodyFace<const D: usize> {
    /// Flat index of the face.
    pub index: usize,
    /// Index of the body the face belongs to (the nearest one).
    pub body: usize,
    /// Fluid fraction (0 in solid, 1 in fluid).
    pub mu0: f64,
    /// First moment times the outward normal, per direction (length units).
    pub mu1n: [f64; D],
    /// Body velocity component at the face.
    pub v: f64,
    /// Body velocity component at the face's low and high neighbours in each direction.
    pub v_nb: [[f64; 2]; D],
}

/// The faces affected by bodies, per velocity component (every other face is pure fluid, μ₀ = 1).
#[derive(Clone, Debug)]
pub struct Immersed<const D: usize> {
    /// Affected faces of each component.
    pub faces: [Vec<BodyFace<D>>; D],
    /// The faces the blend of each component reads (its faces and their neighbours in every
    /// direction), by sorted flat index: formed once per measure, not once per stage.
    pub reads: [Vec<usize>; D],
    /// For face `k` of component `a`, the positions in `reads[a]` of what its blend reads, at
    /// `slots[a][k * (2D + 1)..]`: the face itself, then its low and high neighbour in each direction.
    slots: [Vec<usize>; D],
}

impl<const D: usize> Immersed<D> {
    /// Measures `bodies` at time `t` with kernel half-width `eps` (length units).
    pub fn measure(grid: &Grid<D>, bodies: &[Box<dyn Body<D>>], t: f64, eps: f64) -> Self {
        let mut faces: [Vec<BodyFace<D>>; D] = std::array::from_fn(|_| Vec::new());
        let nearest = |x: [f64; D]| -> Option<(usize, f64, Option<[f64; D]>)> {
            bodies
                .iter()
                .enumerate()
                .map(|(k, b)| {
                    let (d, n) = b.distance_normal_within(x, t, eps, grid.h);
                    (k, d, n)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        for a in 0..D {
            let face_at = |i: usize, p: [usize; D]| -> Option<BodyFace<D>> {
                let x = grid.face(a, p);
                let (k, d, n) = nearest(x)?;
                if d >= eps {
                    return None;
                }
                let m0 = mu0(d, eps);
                let m1 = mu1(d, eps);
                let n = if m1 != 0.0 {
                    n.unwrap_or_else(|| bodies[k].normal(x, t, grid.h))
                } else {
                    [0.0; D]
                };
                // The velocities are set below, once per position for all faces that read it.
                Some(BodyFace {
                    index: i,
                    body: k,
                    mu0: m0,
                    mu1n: n.map(|c| c * m1),
                    v: 0.0,
                    v_nb: [[0.0; 2]; D],
                })
            };
            // Bodies' search boxes may overlap; one body's faces are distinct.
            let mut seen = if bodies.len() > 1 {
                vec![false; grid.len()]
            } else {
                Vec::new()
            };
            for body in bodies {
                let (blo, bhi) = body.bounds(t);
                let (mut lo, mut hi) = grid.interior();
                let margin = eps + 2.0 * grid.h;
                for d in 0..D {
                    let g = GHOST as f64;
                    let l = ((blo[d] - margin - grid.origin[d]) / grid.h).floor() + g;
                    let u = ((bhi[d] + margin - grid.origin[d]) / grid.h).ceil() + g + 1.0;
                    lo[d] = (l.max(lo[d] as f64) as usize).min(hi[d]);
                    hi[d] = (u.max(lo[d] as f64) as usize).min(hi[d]);
                }
                // In flat order whatever the number of threads, so the faces (and everything
                // summed over them) do not depend on it.
                let found = grid.collect_planes(lo, hi, face_at);
                if seen.is_empty() {
                    faces[a].extend(found);
                    continue;
                }
                for face in found {
                    if !seen[face.index] {
                        seen[face.index] = true;
                        faces[a].push(face);
                    }
                }
            }
        }
        for (a, faces) in faces.iter_mut().enumerate() {
            for (k, body) in bodies.iter().enumerate() {
                set_velocities(grid, a, k, body.as_ref(), t, faces);
            }
        }
        let reads = std::array::from_fn(|a| read_positions(grid, faces[a].iter()));
        let slots = std::array::from_fn(|a| {
            let at = |j: usize| reads[a].partition_point(|&r| r < j);
            faces[a]
                .iter()
                .flat_map(|f| {
                    let i = f.index;
                    std::iter::once(at(i)).chain(
                        grid.stride
                            .iter()
                            .flat_map(move |&s| [at(i - s), at(i + s)]),
                    )
                })
                .collect()
        });
        Self {
            faces,
            reads,
            slots,
        }
    }

    /// Where in `reads[a]` the blend of face `k` of component `a` finds flat index `j` (the face
    /// or one of its neighbours, as [`Immersed::blend`] asks for them).
    #[inline]
    pub fn slot(&self, grid: &Grid<D>, a: usize, k: usize, j: usize) -> usize {
        let own = &self.slots[a][k * (2 * D + 1)..(k + 1) * (2 * D + 1)];
        let i = self.faces[a][k].index;
        if j == i {
            return own[0];
        }
        let d = (0..D)
            .find(|&d| j + grid.stride[d] == i || j == i + grid.stride[d])
            .unwrap_or_else(|| unreachable!("face {j} is not next to blended face {i}"));
        own[1 + 2 * d + usize::from(j > i)]
    }

    /// The BDIM velocity at a face from the fluid prediction `pred(j)` (any index) of its component:
    /// `V + μ₀ (u* − V) + μ₁ ∂ₙ(u* − V)`.
    #[inline]
    pub fn blend(face: &BodyFace<D>, grid: &Grid<D>, pred: impl Fn(usize) -> f64) -> f64 {
        let i = face.index;
        let f0 = pred(i) - face.v;
        let mut ddn = 0.0;
        for j in 0..D {
            let s = grid.stride[j];
            let fp = pred(i + s) - face.v_nb[j][1];
            let fm = pred(i - s) - face.v_nb[j][0];
            ddn += face.mu1n[j] * (fp - fm) / (2.0 * grid.h);
        }
        face.v + face.mu0 * f0 + ddn
    }
}

/// Sets `v` and `v_nb` of body `k`'s faces of component `a`: its velocity at each face and at the
/// faces next to it, evaluated once per position (up to 2D + 1 faces read each one), as the blend
/// reads them.
fn set_velocities<const D: usize>(
    grid: &Grid<D>,
    a: usize,
    k: usize,
    body: &dyn Body<D>,
    t: f64,
    faces: &mut [BodyFace<D>],
) {
    let at = read_positions(grid, faces.iter().filter(|f| f.body == k));
    let v: Vec<f64> = at
        .par_iter()
        .map(|&i| body.velocity(grid.face(a, grid.unflat(i)), t)[a])
        .collect();
    let of = |j: usize| v[at.partition_point(|&r| r < j)];
    for f in faces.iter_mut().filter(|f| f.body == k) {
        let i = f.index;
        f.v = of(i);
        f.v_nb = std::array::from_fn(|j| [of(i - grid.stride[j]), of(i + grid.stride[j])]);
    }
}

/// The flat indices the blends of `faces` read (each face and its low and high neighbour in every
/// direction), sorted, each once.
fn read_positions<'a, const D: usize>(
    grid: &Grid<D>,
    faces: impl Iterator<Item = &'a BodyFace<D>>,
) -> Vec<usize> {
    let mut at: Vec<usize> = faces
        .flat_map(|f| {
            let i = f.index;
            std::iter::once(i).chain(grid.stride.iter().flat_map(move |&s| [i - s, i + s]))
        })
        .collect();
    at.sort_unstable();
    at.dedup();
    at
}
