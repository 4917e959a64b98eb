//! Circular Couette flow between two immersed walls — a spinning disc inside a fixed ring — against
//! its exact solution, and the step dependence of the steady BDIM state.
//!
//! A steady state of the step satisfies, on every blended face, `u = B(u + Δt R(u)) − Δt μ₀ ∇p`
//! (both stages reduce to it), that is `u − B(u) = Δt [L(R(u)) − μ₀ ∇p]` with `L` the linear part of
//! the blend. The blend is not idempotent, so the band keeps a slip proportional to the step, and
//! with it the effective position of the no-slip wall moves with Δt. For a plane wall this steady
//! state is a small linear system ([`plane_wall_shift`]); the curved walls of the Couette flow must
//! sit where it says.

use flow::bdim::Immersed;
use flow::body::{mu0, mu1};
use flow::momentum::rate_at;
use flow::{Body, Boundaries, FlowSettings, Grid, Simulation};
use std::sync::OnceLock;

/// Inner (spinning) radius, outer (fixed) radius, the ring's thickness in cells, angular velocity
/// and kinematic viscosity (Re = Ω R₁ (R₂ − R₁)/ν = 5).
const R1: f64 = 0.5;
const R2: f64 = 1.0;
const RING_CELLS: f64 = 4.0;
const OMEGA: f64 = 1.0;
const NU: f64 = 0.05;
/// Cells per inner radius, and the BDIM kernel half-width in cells.
const CELLS_PER_R1: f64 = 16.0;
const KERNEL: f64 = 2.0;

/// A disc of radius `radius` about the origin spinning at `omega`.
struct Disc {
    radius: f64,
    omega: f64,
}

impl Body<2> for Disc {
    fn distance(&self, x: [f64; 2], _t: f64) -> f64 {
        x[0].hypot(x[1]) - self.radius
    }
    fn velocity(&self, x: [f64; 2], _t: f64) -> [f64; 2] {
        [-self.omega * x[1], self.omega * x[0]]
    }
    fn bounds(&self, _t: f64) -> ([f64; 2], [f64; 2]) {
        ([-self.radius; 2], [self.radius; 2])
    }
    fn centre(&self, _t: f64) -> [f64; 2] {
        [0.0; 2]
    }
}

/// The annulus `inner < r < outer` about the origin, at rest.
struct Ring {
    inner: f64,
    outer: f64,
}

impl Body<2> for Ring {
    fn distance(&self, x: [f64; 2], _t: f64) -> f64 {
        let r = x[0].hypot(x[1]);
        (self.inner - r).max(r - self.outer)
    }
    fn velocity(&self, _x: [f64; 2], _t: f64) -> [f64; 2] {
        [0.0; 2]
    }
    fn bounds(&self, _t: f64) -> ([f64; 2], [f64; 2]) {
        ([-self.outer; 2], [self.outer; 2])
    }
    fn centre(&self, _t: f64) -> [f64; 2] {
        [0.0; 2]
    }
}

/// The exact flow `u_θ = A r + B/r` between the walls: `(A, B)`.
fn exact() -> (f64, f64) {
    let d = R2 * R2 - R1 * R1;
    (-OMEGA * R1 * R1 / d, OMEGA * R1 * R1 * R2 * R2 / d)
}

/// The Couette flow at `viscous_limit` (a fraction of the explicit limit, which sets the step here),
/// started from the exact solution and run to t = 2: 0.4 diffusion times of the gap, after which the
/// slowest mode keeps e^(−0.4π²) = 2e-2 of the start's departure from the discrete steady state (a
/// few per cent of the flow).
fn couette(viscous_limit: f64) -> Simulation<2> {
    let h = R1 / CELLS_PER_R1;
    let outer = R2 + RING_CELLS * h;
    let half = outer + (2.0 + KERNEL) * h;
    let n = (2.0 * half / h).round() as usize;
    let grid = Grid::new([n, n], h, [-0.5 * n as f64 * h; 2]).unwrap();
    let mut s = FlowSettings::new(NU, OMEGA * R1, h);
    s.viscous_limit = viscous_limit;
    s.kernel_width = KERNEL;
    s.pressure_tolerance = 1e-6;
    let bodies: Vec<Box<dyn Body<2>>> = vec![
        Box::new(Disc {
            radius: R1,
            omega: OMEGA,
        }),
        Box::new(Ring { inner: R2, outer }),
    ];
    let mut sim = Simulation::new(grid, Boundaries::periodic(), s, bodies, false).unwrap();
    let (a, b) = exact();
    sim.set_velocity(|c, x| {
        let r = x[0].hypot(x[1]);
        let ut = if r < R1 {
            OMEGA * r
        } else if r < R2 {
            a * r + b / r
        } else {
            0.0
        };
        let t = if c == 0 { -x[1] } else { x[0] };
        if r > 0.0 { ut * t / r } else { 0.0 }
    });
    while sim.time() < 2.0 {
        sim.step().unwrap();
    }
    sim
}

/// The steady runs at viscous fractions 0.8 and 0.4, made once for all tests.
fn runs() -> &'static [(f64, Simulation<2>); 2] {
    static RUNS: OnceLock<[(f64, Simulation<2>); 2]> = OnceLock::new();
    RUNS.get_or_init(|| [(0.8, couette(0.8)), (0.4, couette(0.4))])
}

/// Least-squares fit of `u_θ = A r + B/r` to the computed flow on 40 circles across the gap, clear of
/// both bands by two cells, 720 points each: `(A, B)`.
fn fit(sim: &Simulation<2>) -> (f64, f64) {
    let g = sim.grid();
    let eps = KERNEL * g.h;
    let (lo, hi) = (R1 + eps + 2.0 * g.h, R2 - eps - 2.0 * g.h);
    let (mut s11, mut s12, mut s22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..40 {
        let r = lo + (hi - lo) * i as f64 / 39.0;
        for k in 0..720 {
            let th = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / 720.0;
            let u = flow::interpolate::velocity(g, sim.velocity(), [r * th.cos(), r * th.sin()]);
            let ut = -u[0] * th.sin() + u[1] * th.cos();
            let (f1, f2) = (r, 1.0 / r);
            s11 += f1 * f1;
            s12 += f1 * f2;
            s22 += f2 * f2;
            b1 += f1 * ut;
            b2 += f2 * ut;
        }
    }
    let det = s11 * s22 - s12 * s12;
    ((b1 * s22 - b2 * s12) / det, (s11 * b2 - s12 * b1) / det)
}

/// Where the fitted flow meets each wall's velocity, in cells from the surface, negative when the
/// effective wall lies inside the body: `(inner, outer)`.
fn wall_shifts(sim: &Simulation<2>) -> (f64, f64) {
    let (a, b) = fit(sim);
    let h = sim.grid().h;
    let inner = (b / (OMEGA - a)).sqrt();
    let outer = (-b / a).sqrt();
    ((inner - R1) / h, (R2 - outer) / h)
}

/// Solves the dense system `m x = b` (`n × n`, row-major) by Gaussian elimination with partial
/// pivoting.
fn solve(mut m: Vec<f64>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i * n + c].abs().total_cmp(&m[j * n + c].abs()))
            .unwrap();
        for k in 0..n {
            m.swap(p * n + k, c * n + k);
        }
        b.swap(p, c);
        for i in c + 1..n {
            let f = m[i * n + c] / m[c * n + c];
            for k in c..n {
                m[i * n + k] -= f * m[c * n + k];
            }
            b[i] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for c in (0..n).rev() {
        let s: f64 = (c + 1..n).map(|k| m[c * n + k] * x[k]).sum();
        x[c] = (b[c] - s) / m[c * n + c];
    }
    x
}

/// The effective no-slip position (cells from the surface, negative inside the body) of the steady
/// BDIM step for plane Couette flow over an immersed wall at rest, for `κ = Δt ν/h²` and a kernel of
/// `kernel` cells, averaged over eight positions of the wall between two faces.
///
/// Cells of size 1, faces at `y = j + ½` (j = 0..40), a no-slip box wall at y = 0, a lid moving at
/// speed 1 at y = 40, the body below `y_w = 10 + offset`. Without pressure or convection the steady
/// step is `u = B(u + κ D₂u)` on the blended faces (`D₂` the second difference with the boundary
/// ghosts) and `D₂u = 0` elsewhere; the fluid profile is then straight, and where it meets zero is
/// the effective wall.
fn plane_wall_shift(kappa: f64, kernel: f64) -> f64 {
    const N: usize = 40;
    // Row `j` of `D₂u + r` as (coefficients, constant).
    let second = |j: usize| -> (Vec<f64>, f64) {
        let mut row = vec![0.0; N];
        row[j] -= 2.0;
        let mut c = 0.0;
        if j > 0 {
            row[j - 1] += 1.0;
        } else {
            row[j] -= 1.0;
        }
        if j + 1 < N {
            row[j + 1] += 1.0;
        } else {
            row[j] -= 1.0;
            c = 2.0;
        }
        (row, c)
    };
    let mut total = 0.0;
    for k in 0..8 {
        let wall = 10.0 + k as f64 / 8.0;
        let mut m = vec![0.0; N * N];
        let mut rhs = vec![0.0; N];
        for j in 0..N {
            let d = j as f64 + 0.5 - wall;
            if d >= kernel {
                let (row, c) = second(j);
                m[j * N..(j + 1) * N].copy_from_slice(&row);
                rhs[j] = -c;
                continue;
            }
            // u_j − [μ₀ u*_j + μ₁ (u*_{j+1} − u*_{j−1})/2] = 0 with u* = u + κ (D₂u + r).
            let weights = [
                (j.wrapping_sub(1), -0.5 * mu1(d, kernel)),
                (j, mu0(d, kernel)),
                (j + 1, 0.5 * mu1(d, kernel)),
            ];
            m[j * N + j] += 1.0;
            for (l, w) in weights {
                if l >= N || w == 0.0 {
                    continue;
                }
                let (row, c) = second(l);
                m[j * N + l] -= w;
                for (q, v) in row.iter().enumerate() {
                    m[j * N + q] -= w * kappa * v;
                }
                rhs[j] += w * kappa * c;
            }
        }
        let u = solve(m, rhs);
        let (j1, j2) = ((wall + kernel + 3.0) as usize, N - 1);
        let (y1, y2) = (j1 as f64 + 0.5, j2 as f64 + 0.5);
        let slope = (u[j2] - u[j1]) / (y2 - y1);
        total += y1 - u[j1] / slope - wall;
    }
    total / 8.0
}

#[test]
fn the_plane_wall_model_puts_the_wall_nearer_the_surface_as_the_step_shrinks() {
    // The model itself: with κ → 0 the band holds the blend's fixed point, which puts the wall
    // within a fraction of a cell of the surface; the slip grows with κ.
    let shifts: Vec<f64> = [0.2, 0.1, 0.05, 0.0]
        .iter()
        .map(|&k| plane_wall_shift(k, KERNEL))
        .collect();
    for w in shifts.windows(2) {
        assert!(
            w[0] < w[1] && w[1] < 0.0,
            "plane wall shifts at κ = 0.2, 0.1, 0.05, 0: {shifts:?}"
        );
    }
    assert!(shifts[0] > -0.5 && shifts[3] > -0.1, "{shifts:?}");
}

#[test]
fn immersed_couette_walls_sit_where_the_steady_blend_puts_them() {
    let mut means = Vec::new();
    for (fraction, sim) in runs() {
        let (inner, outer) = wall_shifts(sim);
        let kappa = sim.last_step().dt * NU / (sim.grid().h * sim.grid().h);
        assert!(
            (kappa - fraction / 4.0).abs() < 1e-9,
            "the step is the viscous limit: κ = {kappa}"
        );
        // Both effective walls inside their bodies, by less than half a cell: the gap is wider and
        // the torque lower than the exact one.
        for s in [inner, outer] {
            assert!(
                (-0.5..0.0).contains(&s),
                "viscous fraction {fraction}: wall shifts {inner:.4}, {outer:.4} cells"
            );
        }
        let torque = fit(sim).1 / exact().1;
        assert!(
            (0.9..1.0).contains(&torque),
            "viscous fraction {fraction}: torque / exact = {torque:.4}"
        );
        // Curvature moves the convex and the concave wall by opposite amounts; their mean is the
        // plane wall's.
        let mean = 0.5 * (inner + outer);
        let plane = plane_wall_shift(kappa, KERNEL);
        assert!(
            (mean - plane).abs() < 0.03,
            "viscous fraction {fraction}: mean wall shift {mean:.4} cells, plane model {plane:.4}"
        );
        means.push(mean);
    }
    // Halving the step moves the walls towards the surface, but by less than half of their shift:
    // the band's outer faces, where 1 − μ₀ is small, stay dominated by the fluid rate.
    let ratio = means[1] / means[0];
    assert!(
        (0.5..1.0).contains(&ratio),
        "wall shift at Δt/2 over that at Δt: {ratio:.3} ({means:?})"
    );
}

#[test]
fn the_steady_band_slip_is_the_step_times_the_blended_rate() {
    let sim = &runs()[0].1;
    let g = sim.grid();
    let dt = sim.last_step().dt;
    let (u, p) = (sim.velocity(), sim.pressure());
    let im = sim.immersed().unwrap();
    let (mut residual, mut slip) = (0.0_f64, 0.0_f64);
    for a in 0..2 {
        for face in &im.faces[a] {
            let i = face.index;
            let predicted = |j: usize| u[a][j] + dt * rate_at(g, NU, u, a, j);
            let gradient = (p[i] - p[i - g.stride[a]]) / g.h;
            let step = Immersed::blend(face, g, predicted) - dt * face.mu0 * gradient;
            residual = residual.max((step - u[a][i]).abs());
            slip = slip.max((u[a][i] - Immersed::blend(face, g, |j| u[a][j])).abs());
        }
    }
    // The band is not at the blend's fixed point: it slips by the step times the blended rate.
    assert!(
        slip > 1e-3 * OMEGA * R1,
        "largest band slip u − B(u): {slip:.3e}"
    );
    // What is left is the run's last transient and the pressure solve's tolerance (4e-4 of the
    // slip when this was written).
    assert!(
        residual < 1e-2 * slip,
        "steady step on the band: residual {residual:.3e} against a slip of {slip:.3e}"
    );
}
