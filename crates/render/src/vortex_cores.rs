//! A 3D view of vortex cores: the iso-surface Q = level of the Q-criterion and the body's surface
//! (mask = ½), seen obliquely from above in an orthographic projection, to PNG.
//!
//! The surfaces are drawn cell face by cell face: wherever a field crosses its level between two
//! neighbouring cells, a face-sized square is placed at the linearly interpolated crossing and shaded
//! by the field's interpolated gradient (diffuse light from the eye), so the blocky geometry reads as
//! a smooth surface on a fine grid. A depth buffer keeps the nearest square per pixel. Vortex cores
//! take the vorticity pictures' colours by the sign of ω_z (red anticlockwise seen from above, blue
//! clockwise, darker where |ω_z| is larger); the body is grey; the window's box is outlined.

use crate::error::{RenderError, Result};
use crate::vorticity::{BODY, colour, write_labelled_png};
use image::{Rgb, RgbImage};
use std::path::Path;

/// Cell-centred fields of one 3D snapshot on a uniform grid, x fastest then y then z.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    /// Cells along x, y and z.
    pub n: [usize; 3],
    /// Cell size, m.
    pub h: f64,
    /// The grid's low corner, m.
    pub origin: [f64; 3],
    /// The Q-criterion, 1/s².
    pub q: Vec<f64>,
    /// The body mask, 0 in the fluid to 1 inside a body.
    pub mask: Vec<f64>,
    /// The vertical vorticity ω_z, 1/s, which colours the cores.
    pub vorticity_z: Vec<f64>,
    /// Simulated time, s.
    pub time: f64,
}

/// Where the view is seen from and how large it is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Direction of the eye about the vertical axis, degrees from +x towards +y.
    pub azimuth_deg: f64,
    /// Height of the eye above the horizontal plane, degrees.
    pub elevation_deg: f64,
    /// Picture width, pixels.
    pub width: u32,
}

impl Default for View {
    /// From the fish's left flank (−y), a little behind it (+x, the wake's side) and 35° above.
    fn default() -> Self {
        Self {
            azimuth_deg: -65.0,
            elevation_deg: 35.0,
            width: 960,
        }
    }
}

/// Background of the picture.
const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of the window's outline.
const OUTLINE: [u8; 3] = [160, 160, 160];
/// Light that reaches a surface turned away from the eye (fraction of full brightness).
const AMBIENT: f64 = 0.3;
/// Empty pixels around the projected window, pixels.
const MARGIN: f64 = 12.0;

/// The eye direction `e` and the screen's right and up vectors for `view`.
fn basis(view: &View) -> [[f64; 3]; 3] {
    let (az, el) = (
        view.azimuth_deg.to_radians(),
        view.elevation_deg.to_radians(),
    );
    let e = [el.cos() * az.cos(), el.cos() * az.sin(), el.sin()];
    let r = [-az.sin(), az.cos(), 0.0];
    // up = e × r.
    let u = [
        e[1] * r[2] - e[2] * r[1],
        e[2] * r[0] - e[0] * r[2],
        e[0] * r[1] - e[1] * r[0],
    ];
    [e, r, u]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The picture being drawn: colours, depths and the projection from metres to pixels.
struct Canvas {
    image: RgbImage,
    depth: Vec<f64>,
    basis: [[f64; 3]; 3],
    /// Pixels per metre.
    scale: f64,
    /// Screen coordinates (m) of the picture's left and top edges.
    left: f64,
    top: f64,
}

impl Canvas {
    /// A blank picture that holds the box `lo`–`hi` (m) seen along `view`.
    fn new(lo: [f64; 3], hi: [f64; 3], view: &View) -> Result<Self> {
        let basis = basis(view);
        let mut bounds = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for k in 0..8 {
            let p = std::array::from_fn(|a| if k >> a & 1 == 0 { lo[a] } else { hi[a] });
            let (x, y) = (dot(p, basis[1]), dot(p, basis[2]));
            bounds = [
                bounds[0].min(x),
                bounds[1].max(x),
                bounds[2].min(y),
                bounds[3].max(y),
            ];
        }
        let scale = (f64::from(view.width) - 2.0 * MARGIN) / (bounds[1] - bounds[0]);
        let height = ((bounds[3] - bounds[2]) * scale + 2.0 * MARGIN).ceil();
        if !(scale.is_finite() && scale > 0.0) || height > f64::from(u16::MAX) {
            return Err(RenderError::Picture(format!(
                "vortex-core view: cannot fit a {} pixel wide picture to the window",
                view.width
            )));
        }
        let height = height as u32;
        Ok(Self {
            image: RgbImage::from_pixel(view.width, height, Rgb(BACKGROUND)),
            depth: vec![f64::NEG_INFINITY; view.width as usize * height as usize],
            basis,
            scale,
            left: bounds[0] - MARGIN / scale,
            top: bounds[3] + MARGIN / scale,
        })
    }

    /// Pixel coordinates (column, row) and depth (m, larger is nearer the eye) of point `p` (m).
    fn project(&self, p: [f64; 3]) -> [f64; 3] {
        [
            (dot(p, self.basis[1]) - self.left) * self.scale,
            (self.top - dot(p, self.basis[2])) * self.scale,
            dot(p, self.basis[0]),
        ]
    }

    /// Writes `rgb` at pixel (col, row) if `depth` is nearer than what is there.
    fn plot(&mut self, col: i64, row: i64, depth: f64, rgb: [u8; 3]) {
        let (w, h) = self.image.dimensions();
        if col < 0 || row < 0 || col >= i64::from(w) || row >= i64::from(h) {
            return;
        }
        let k = row as usize * w as usize + col as usize;
        if depth > self.depth[k] {
            self.depth[k] = depth;
            self.image.put_pixel(col as u32, row as u32, Rgb(rgb));
        }
    }

    /// Fills the triangle of projected corners `t` (pixel centres inside it, either orientation) in
    /// `rgb`.
    fn triangle(&mut self, t: [[f64; 3]; 3], rgb: [u8; 3]) {
        let area =
            (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]);
        if area.abs() < 1e-12 {
            return;
        }
        let lo = |a: usize| t.iter().map(|p| p[a]).fold(f64::INFINITY, f64::min).floor() as i64;
        let hi = |a: usize| {
            t.iter()
                .map(|p| p[a])
                .fold(f64::NEG_INFINITY, f64::max)
                .ceil() as i64
        };
        for row in lo(1)..=hi(1) {
            for col in lo(0)..=hi(0) {
                let (x, y) = (col as f64 + 0.5, row as f64 + 0.5);
                let edge = |a: [f64; 3], b: [f64; 3]| {
                    ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / area
                };
                let w = [edge(t[1], t[2]), edge(t[2], t[0]), edge(t[0], t[1])];
                if w.iter().all(|&w| w >= 0.0) {
                    let depth = w[0] * t[0][2] + w[1] * t[1][2] + w[2] * t[2][2];
                    self.plot(col, row, depth, rgb);
                }
            }
        }
    }

    /// A line from `a` to `b` (m), one pixel wide, hidden behind nearer surfaces.
    fn line(&mut self, a: [f64; 3], b: [f64; 3], rgb: [u8; 3]) {
        let (pa, pb) = (self.project(a), self.project(b));
        let steps = (pb[0] - pa[0])
            .abs()
            .max((pb[1] - pa[1]).abs())
            .ceil()
            .max(1.0) as usize;
        for k in 0..=steps {
            let s = k as f64 / steps as f64;
            let p: [f64; 3] = std::array::from_fn(|i| pa[i] + s * (pb[i] - pa[i]));
            self.plot(p[0].floor() as i64, p[1].floor() as i64, p[2], rgb);
        }
    }
}

/// Checks the volume's arrays against its size.
fn check(v: &Volume) -> Result<()> {
    let cells = v.n.iter().product::<usize>();
    if v.n.contains(&0) || !(v.h.is_finite() && v.h > 0.0) {
        return Err(RenderError::Picture(format!(
            "vortex-core view: a grid of {:?} cells of size {} m holds nothing to draw",
            v.n, v.h
        )));
    }
    for (name, len) in [
        ("q", v.q.len()),
        ("mask", v.mask.len()),
        ("vorticity_z", v.vorticity_z.len()),
    ] {
        if len != cells {
            return Err(RenderError::Picture(format!(
                "vortex-core view: {name} has {len} values for {cells} cells"
            )));
        }
    }
    Ok(())
}

/// The flat index of cell `p` in a volume of `n` cells (x fastest).
fn flat(n: [usize; 3], p: [usize; 3]) -> usize {
    p[0] + n[0] * (p[1] + n[1] * p[2])
}

/// The gradient of `f` at cell `c` (per cell, central differences, one-sided at the grid's edge).
fn gradient(f: &[f64], n: [usize; 3], c: [usize; 3]) -> [f64; 3] {
    let at = |p: [usize; 3]| f[flat(n, p)];
    std::array::from_fn(|a| {
        let (mut lo, mut hi) = (c, c);
        lo[a] = c[a].saturating_sub(1);
        hi[a] = (c[a] + 1).min(n[a] - 1);
        let span = (hi[a] - lo[a]).max(1) as f64;
        (at(hi) - at(lo)) / span
    })
}

/// Draws the iso-surface `f = level` of `f` where `keep(cell, t, a)` accepts the crossing between
/// `cell` and its neighbour along axis `a` at fraction `t`, coloured by `paint(cell, t, a)`.
fn draw_surface(
    canvas: &mut Canvas,
    v: &Volume,
    f: &[f64],
    level: f64,
    keep: &dyn Fn([usize; 3], f64, usize) -> bool,
    paint: &dyn Fn([usize; 3], f64, usize) -> [u8; 3],
) {
    let n = v.n;
    let e = canvas.basis[0];
    for z in 0..n[2] {
        for y in 0..n[1] {
            for x in 0..n[0] {
                let c = [x, y, z];
                for a in 0..3 {
                    if c[a] + 1 >= n[a] {
                        continue;
                    }
                    let mut d = c;
                    d[a] += 1;
                    let (f0, f1) = (f[flat(n, c)], f[flat(n, d)]);
                    if (f0 >= level) == (f1 >= level) {
                        continue;
                    }
                    let t = (level - f0) / (f1 - f0);
                    if !keep(c, t, a) {
                        continue;
                    }
                    let (g0, g1) = (gradient(f, n, c), gradient(f, n, d));
                    let g: [f64; 3] = std::array::from_fn(|i| g0[i] + t * (g1[i] - g0[i]));
                    let norm = dot(g, g).sqrt();
                    let light = if norm > 0.0 {
                        AMBIENT + (1.0 - AMBIENT) * (dot(g, e) / norm).abs()
                    } else {
                        AMBIENT
                    };
                    let rgb = paint(c, t, a).map(|k| (f64::from(k) * light).round() as u8);
                    // The crossing's square: the face between the two cells, moved to the crossing.
                    let centre: [f64; 3] = std::array::from_fn(|i| {
                        let shift = if i == a { t } else { 0.0 };
                        v.origin[i] + (c[i] as f64 + 0.5 + shift) * v.h
                    });
                    let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
                    let corner = |s1: f64, s2: f64| {
                        let mut p = centre;
                        p[b1] += 0.5 * s1 * v.h;
                        p[b2] += 0.5 * s2 * v.h;
                        canvas.project(p)
                    };
                    let q = [
                        corner(-1.0, -1.0),
                        corner(1.0, -1.0),
                        corner(1.0, 1.0),
                        corner(-1.0, 1.0),
                    ];
                    canvas.triangle([q[0], q[1], q[2]], rgb);
                    canvas.triangle([q[0], q[2], q[3]], rgb);
                }
            }
        }
    }
}

/// The view of `volume`: the surface Q = `q_level` (1/s², positive) outside the body, coloured by
/// ω_z against `limit` (1/s), the body's surface and the window's outline.
pub fn render(volume: &Volume, q_level: f64, limit: f64, view: &View) -> Result<RgbImage> {
    check(volume)?;
    if !(q_level.is_finite() && q_level > 0.0 && limit.is_finite() && limit > 0.0) {
        return Err(RenderError::Picture(format!(
            "vortex-core view: the Q level ({q_level}) and the vorticity limit ({limit}) must be positive"
        )));
    }
    let v = volume;
    let hi: [f64; 3] = std::array::from_fn(|a| v.origin[a] + v.n[a] as f64 * v.h);
    let mut canvas = Canvas::new(v.origin, hi, view)?;
    let n = v.n;
    let lerp = |f: &[f64], c: [usize; 3], t: f64, a: usize| {
        let mut d = c;
        d[a] += 1;
        f[flat(n, c)] + t * (f[flat(n, d)] - f[flat(n, c)])
    };
    let outside = |c: [usize; 3], t: f64, a: usize| lerp(&v.mask, c, t, a) < 0.5;
    let core = |c: [usize; 3], t: f64, a: usize| {
        let w = lerp(&v.vorticity_z, c, t, a);
        // Never lighter than half-way along the colour map, so that a core stands out from white.
        let strength = 0.5 + 0.5 * (w.abs() / limit).min(1.0);
        colour(strength.copysign(w) * limit, limit)
    };
    draw_surface(&mut canvas, v, &v.q, q_level, &outside, &core);
    let grey = [BODY[0] * 3, BODY[1] * 3, BODY[2] * 3];
    draw_surface(&mut canvas, v, &v.mask, 0.5, &|_, _, _| true, &|_, _, _| {
        grey
    });
    for a in 0..3 {
        for k in 0..4 {
            let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
            let mut p = v.origin;
            if k & 1 == 1 {
                p[b1] = hi[b1];
            }
            if k & 2 == 2 {
                p[b2] = hi[b2];
            }
            let mut q = p;
            q[a] = hi[a];
            canvas.line(p, q, OUTLINE);
        }
    }
    Ok(canvas.image)
}

/// Writes [`render`]'s view of `volume` to `path` as PNG, labelled with its time and Q level.
pub fn write_png(
    path: &Path,
    volume: &Volume,
    q_level: f64,
    limit: f64,
    view: &View,
) -> Result<()> {
    let picture = render(volume, q_level, limit, view)?;
    let label = format!("t = {:.3} s, Q = {q_level:.3e} 1/s²", volume.time);
    write_labelled_png(path, picture, Some(&label))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball of radius `r` (m) centred in a cube of `n` cells of size `h`: Q = r − |x − c| (so Q
    /// is positive inside), with ω_z = `w` everywhere and no body.
    fn ball(n: usize, h: f64, r: f64, w: f64) -> Volume {
        let c = 0.5 * n as f64 * h;
        let mut q = Vec::new();
        for z in 0..n {
            for y in 0..n {
                for x in 0..n {
                    let p = [x, y, z].map(|i| (i as f64 + 0.5) * h - c);
                    q.push(r - dot(p, p).sqrt());
                }
            }
        }
        Volume {
            n: [n; 3],
            h,
            origin: [0.0; 3],
            mask: vec![0.0; q.len()],
            vorticity_z: vec![w; q.len()],
            q,
            time: 0.5,
        }
    }

    fn coloured(image: &RgbImage) -> usize {
        image
            .pixels()
            .filter(|p| p.0 != BACKGROUND && p.0 != OUTLINE)
            .count()
    }

    #[test]
    fn a_ball_is_drawn_as_a_shaded_disc_of_its_projected_radius() {
        let (n, h, r) = (48, 0.01, 0.15);
        let v = ball(n, h, r, 1.0);
        let view = View {
            width: 400,
            ..View::default()
        };
        let image = render(&v, 1e-9, 1.0, &view).unwrap();
        let canvas = Canvas::new([0.0; 3], [n as f64 * h; 3], &view).unwrap();
        // Any view of a ball is a disc of radius r.
        let disc = std::f64::consts::PI * (r * canvas.scale).powi(2);
        let drawn = coloured(&image) as f64;
        assert!(
            (drawn / disc - 1.0).abs() < 0.05,
            "{drawn} pixels against {disc}"
        );
        // Red (ω_z > 0), brightest where the surface faces the eye: the disc's centre.
        let centre = canvas.project([0.5 * n as f64 * h; 3]);
        let at = |col: f64, row: f64| image.get_pixel(col as u32, row as u32).0;
        let middle = at(centre[0], centre[1]);
        let rim = at(centre[0] + 0.95 * r * canvas.scale, centre[1]);
        assert!(
            middle[0] > middle[2] && rim[0] > rim[2],
            "{middle:?} {rim:?}"
        );
        assert!(
            middle[0] > rim[0],
            "lit centre {middle:?} against the rim {rim:?}"
        );
        // Negative vorticity is blue.
        let blue = render(&ball(n, h, r, -1.0), 1e-9, 1.0, &view).unwrap();
        let p = blue.get_pixel(centre[0] as u32, centre[1] as u32).0;
        assert!(p[2] > p[0], "{p:?}");
    }

    #[test]
    fn cores_inside_the_body_and_a_level_above_every_value_draw_nothing() {
        let mut v = ball(24, 0.01, 0.08, 1.0);
        let view = View {
            width: 200,
            ..View::default()
        };
        assert_eq!(coloured(&render(&v, 1.0, 1.0, &view).unwrap()), 0);
        // The ball's cores inside a solid block: only the block's grey shows.
        v.mask = vec![1.0; v.q.len()];
        let image = render(&v, 1e-9, 1.0, &view).unwrap();
        assert_eq!(
            coloured(&image),
            0,
            "a body filling the box has no surface inside it"
        );
    }

    #[test]
    fn mismatched_arrays_and_bad_levels_are_refused() {
        let mut v = ball(8, 0.01, 0.02, 1.0);
        assert!(render(&v, 0.0, 1.0, &View::default()).is_err());
        assert!(render(&v, 1.0, f64::NAN, &View::default()).is_err());
        v.mask.pop();
        let e = render(&v, 1.0, 1.0, &View::default()).unwrap_err();
        assert!(
            e.to_string().contains("mask has 511 values for 512 cells"),
            "{e}"
        );
    }
}
