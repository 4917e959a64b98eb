//! Vorticity pictures of a run: single snapshots as PNG and the whole run as an animated GIF.
//!
//! A diverging colour map shows the out-of-plane vorticity: blue for negative (clockwise), white
//! at zero, red for positive (anticlockwise), saturating at ±limit; the body is dark grey. The
//! colours follow ColorBrewer's RdBu scheme with pure white in the middle. Row 0 of a picture is
//! the top of the domain (`ymax`), so y points up as in the paper's figures.

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{RenderError, Result};
use image::{ImageEncoder as _, RgbImage};
use plotters::prelude::*;

use crate::files::{temp_path, write_atomic};
use crate::plot::register_font;

/// The largest picture [`render`] and [`GifRecorder`] make, in pixels (about 200 MB as RGB).
pub const MAX_PIXELS: usize = 1 << 26;

/// Colour of solid cells (mask > 0.5).
pub const BODY: [u8; 3] = [64, 64, 64];

/// Colour-map anchors at −1, −½, 0, ½, 1 of the limit (RdBu, white centre).
const ANCHORS: [[u8; 3]; 5] = [
    [5, 48, 97],
    [67, 147, 195],
    [255, 255, 255],
    [214, 96, 77],
    [103, 0, 31],
];

/// Colour-map levels in the GIF palette: an odd number, so that zero is a level of its own.
const LEVELS: usize = 255;
/// Palette index of the body colour (after the colour-map levels).
const BODY_INDEX: u8 = 255;

/// One vorticity snapshot on a uniform cell-centred grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Cells along x.
    pub nx: usize,
    /// Cells along y.
    pub ny: usize,
    /// Out-of-plane vorticity in 1/s, `nx·ny` values, x fastest, row 0 at `ymin`.
    pub vorticity: Vec<f64>,
    /// Solid fraction, 0 in the fluid to 1 inside a body, same layout.
    pub mask: Vec<f64>,
    /// The domain `[xmin, xmax, ymin, ymax]` in metres.
    pub extent: [f64; 4],
    /// Simulated time of the snapshot in s.
    pub time: f64,
    /// Rectangles `[xmin, xmax, ymin, ymax]` (m) outlined in [`BODY`] grey, e.g. the refined
    /// levels' boxes; empty for none.
    pub outlines: Vec<[f64; 4]>,
}

/// Checks that `frame`'s arrays match its size and that the picture at `scale` stays within
/// [`MAX_PIXELS`]; returns its size in pixels.
fn check(frame: &Frame, limit: f64, scale: u32) -> Result<(u32, u32)> {
    if !(limit.is_finite() && limit > 0.0) {
        return Err(RenderError::Picture(format!(
            "vorticity colour limit {limit} 1/s must be finite and > 0"
        )));
    }
    if scale == 0 {
        return Err(RenderError::Picture(
            "picture scale must be at least 1 pixel per cell".into(),
        ));
    }
    let cells = frame.nx.saturating_mul(frame.ny);
    if frame.nx == 0 || frame.ny == 0 {
        return Err(RenderError::Picture(format!(
            "empty vorticity frame ({} × {} cells)",
            frame.nx, frame.ny
        )));
    }
    if frame.vorticity.len() != cells || frame.mask.len() != cells {
        return Err(RenderError::Picture(format!(
            "vorticity frame of {} × {} cells has {} vorticity and {} mask values",
            frame.nx,
            frame.ny,
            frame.vorticity.len(),
            frame.mask.len()
        )));
    }
    let s = scale as usize;
    let (w, h) = (frame.nx.saturating_mul(s), frame.ny.saturating_mul(s));
    if w.saturating_mul(h) > MAX_PIXELS {
        return Err(RenderError::Picture(format!(
            "a {} × {} cell frame at {scale} pixels per cell exceeds {MAX_PIXELS} pixels",
            frame.nx, frame.ny
        )));
    }
    // Both fit in u32 since their product is at most MAX_PIXELS.
    Ok((w as u32, h as u32))
}

/// The colour map at `v` in [−1, 1] (clamped), linear between the anchors.
fn map(v: f64) -> [u8; 3] {
    let u = (v.clamp(-1.0, 1.0) + 1.0) * 2.0; // 0 … 4
    let k = (u.floor() as usize).min(3);
    let f = u - k as f64;
    let (lo, hi) = (ANCHORS[k], ANCHORS[k + 1]);
    std::array::from_fn(|c| (lo[c] as f64 + f * (hi[c] as f64 - lo[c] as f64)).round() as u8)
}

/// The colour of vorticity `value` (1/s) with the map saturating at ±`limit`: blue below zero,
/// white at zero, red above. A NaN shows as white.
pub fn colour(value: f64, limit: f64) -> [u8; 3] {
    let v = value / limit;
    map(if v.is_nan() { 0.0 } else { v })
}

/// The GIF palette index of vorticity `value` with limit `limit`: 0 … 254 along the map, 127 at 0.
fn level(value: f64, limit: f64) -> u8 {
    let v = value / limit;
    let v = if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
    let half = (LEVELS / 2) as f64;
    ((v + 1.0) * half).round() as u8
}

/// The fixed 256-colour GIF palette (`r, g, b` triples): the colour map at 255 evenly spaced
/// levels from −limit to +limit, then the body colour.
fn palette() -> Vec<u8> {
    let half = (LEVELS / 2) as f64;
    let mut p: Vec<u8> = (0..LEVELS)
        .flat_map(|l| map(l as f64 / half - 1.0))
        .collect();
    p.extend_from_slice(&BODY);
    p
}

/// A frame's outlines in picture pixels: first and last column, first and last row (row 0 at the
/// top), each clamped to the picture.
struct Outlines(Vec<[u32; 4]>);

impl Outlines {
    fn of(frame: &Frame, w: u32, h: u32) -> Self {
        let [x0, x1, y0, y1] = frame.extent;
        // The first pixel from `at` pixels in (`far`: the last before it), to a billionth of one.
        let pixel = |at: f64, n: u32, far: bool| -> u32 {
            let p = if far {
                (at - 1e-9).ceil() - 1.0
            } else {
                (at + 1e-9).floor()
            };
            p.clamp(0.0, (n - 1) as f64) as u32
        };
        let col = |x: f64| (x - x0) / (x1 - x0) * w as f64;
        let row = |y: f64| (y1 - y) / (y1 - y0) * h as f64;
        Self(
            frame
                .outlines
                .iter()
                .map(|b| {
                    [
                        pixel(col(b[0]), w, false),
                        pixel(col(b[1]), w, true),
                        pixel(row(b[3]), h, false),
                        pixel(row(b[2]), h, true),
                    ]
                })
                .collect(),
        )
    }

    /// Whether pixel `(col, row)` lies on an outline.
    fn hit(&self, col: u32, row: u32) -> bool {
        self.0.iter().any(|&[c0, c1, r0, r1]| {
            let along_rows = (col == c0 || col == c1) && (r0..=r1).contains(&row);
            let along_cols = (row == r0 || row == r1) && (c0..=c1).contains(&col);
            along_rows || along_cols
        })
    }
}

/// The cell shown at picture row `row` (0 = top), column `col`, at `scale` pixels per cell.
fn cell(frame: &Frame, scale: u32, col: u32, row: u32) -> usize {
    let i = (col / scale) as usize;
    let j = frame.ny - 1 - (row / scale) as usize;
    i + frame.nx * j
}

/// Renders `frame` as an RGB picture of `nx·scale × ny·scale` pixels: the vorticity in the
/// diverging colour map saturating at ±`limit` (1/s), solid cells (mask > 0.5) and the outlines
/// in [`BODY`] grey, y up (row 0 is `ymax`).
///
/// Errors: a limit that is not finite and positive, a zero scale, arrays that do not match the
/// frame size, or a picture above [`MAX_PIXELS`].
pub fn render(frame: &Frame, limit: f64, scale: u32) -> Result<RgbImage> {
    let (w, h) = check(frame, limit, scale)?;
    let outlines = Outlines::of(frame, w, h);
    Ok(RgbImage::from_fn(w, h, |col, row| {
        let c = cell(frame, scale, col, row);
        image::Rgb(if frame.mask[c] > 0.5 || outlines.hit(col, row) {
            BODY
        } else {
            colour(frame.vorticity[c], limit)
        })
    }))
}

/// Writes `frame` rendered by [`render`] as a PNG file at `path` (atomically), with the time
/// `t = … s` in the top-left corner when `label` is set.
pub fn write_png(path: &Path, frame: &Frame, limit: f64, scale: u32, label: bool) -> Result<()> {
    let picture = render(frame, limit, scale)?;
    let text = format!("t = {:.3} s", frame.time);
    write_labelled_png(path, picture, label.then_some(text.as_str()))
}

/// Writes `picture` to `path` as PNG, with `label` in black at its top left if given.
pub(crate) fn write_labelled_png(
    path: &Path,
    mut picture: RgbImage,
    label: Option<&str>,
) -> Result<()> {
    let (w, h) = picture.dimensions();
    if let Some(text) = label {
        register_font();
        let root = BitMapBackend::with_buffer(&mut picture, (w, h)).into_drawing_area();
        let style = ("sans-serif", (h / 16).max(12)).into_font().color(&BLACK);
        root.draw_text(text, &style, (4, 4))
            .map_err(|e| RenderError::Picture(format!("cannot draw the label: {e}")))?;
        root.present()
            .map_err(|e| RenderError::Picture(format!("cannot draw the label: {e}")))?;
    }
    let mut bytes = Vec::new();
    image::codecs::png::PngEncoder::new(&mut bytes)
        .write_image(picture.as_raw(), w, h, image::ColorType::Rgb8)
        .map_err(|e| RenderError::Picture(format!("cannot encode {}: {e}", path.display())))?;
    write_atomic(path, &bytes)
}

/// Writes the frames of a run as an animated GIF that loops forever.
///
/// Every frame uses one fixed global palette built from the colour map (255 levels from −limit
/// to +limit and the body grey), so encoding is a table look-up and LZW, without per-frame colour
/// quantisation. The file is written to a hidden temporary file beside the target and renamed
/// over it by [`finish`](Self::finish); a recorder dropped without `finish` removes the temporary
/// file and leaves no GIF.
pub struct GifRecorder {
    path: PathBuf,
    tmp: PathBuf,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    width_cells: usize,
    height_cells: usize,
    scale: u32,
    delay_cs: u16,
    frames: usize,
    pixels: Vec<u8>,
    done: bool,
}

impl GifRecorder {
    /// Starts a GIF at `path` for frames of `width_cells × height_cells` cells drawn at `scale`
    /// pixels per cell, shown `delay_ms` milliseconds each (rounded to the GIF's unit of 10 ms,
    /// at least 10 ms).
    ///
    /// Errors: a zero size or scale, a picture wider or taller than 65 535 pixels or above
    /// [`MAX_PIXELS`], or a temporary file that cannot be created.
    pub fn new(
        path: &Path,
        width_cells: usize,
        height_cells: usize,
        scale: u32,
        delay_ms: u32,
    ) -> Result<Self> {
        if width_cells == 0 || height_cells == 0 || scale == 0 {
            return Err(RenderError::Picture(format!(
                "GIF of {width_cells} × {height_cells} cells at {scale} pixels per cell: \
                 sizes and scale must be at least 1"
            )));
        }
        let s = scale as usize;
        let (w, h) = (
            width_cells.saturating_mul(s),
            height_cells.saturating_mul(s),
        );
        let too_big = || {
            RenderError::Picture(format!(
                "GIF of {w} × {h} pixels: a side may have at most 65535 pixels and the picture \
                 at most {MAX_PIXELS}"
            ))
        };
        let width = u16::try_from(w).map_err(|_| too_big())?;
        let height = u16::try_from(h).map_err(|_| too_big())?;
        if w * h > MAX_PIXELS {
            return Err(too_big());
        }
        let tmp = temp_path(path)?;
        let file = File::create(&tmp)
            .map_err(|e| RenderError::io(format!("cannot create {}", tmp.display()), e))?;
        let mut recorder = Self {
            path: path.to_path_buf(),
            tmp,
            encoder: None,
            width_cells,
            height_cells,
            scale,
            delay_cs: u16::try_from(delay_ms.saturating_add(5) / 10)
                .unwrap_or(u16::MAX)
                .max(1),
            frames: 0,
            pixels: Vec::with_capacity(w * h),
            done: false,
        };
        // From here on, dropping `recorder` on an error removes the temporary file.
        let mut encoder = gif::Encoder::new(BufWriter::new(file), width, height, &palette())
            .map_err(|e| recorder.error(e))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| recorder.error(e))?;
        recorder.encoder = Some(encoder);
        Ok(recorder)
    }

    /// An error while writing the GIF, naming the target file.
    fn error(&self, e: impl std::fmt::Display) -> RenderError {
        RenderError::Picture(format!("cannot write {}: {e}", self.path.display()))
    }

    /// Appends `frame` with the colour map saturating at ±`limit` (1/s).
    ///
    /// Errors: a frame of another size than the recorder's, a limit that is not finite and
    /// positive, mismatched arrays, or a failed write.
    pub fn push(&mut self, frame: &Frame, limit: f64) -> Result<()> {
        if frame.nx != self.width_cells || frame.ny != self.height_cells {
            return Err(RenderError::Picture(format!(
                "GIF {}: frame of {} × {} cells, but the animation is {} × {}",
                self.path.display(),
                frame.nx,
                frame.ny,
                self.width_cells,
                self.height_cells
            )));
        }
        let (w, h) = check(frame, limit, self.scale)?;
        let outlines = Outlines::of(frame, w, h);
        self.pixels.clear();
        for row in 0..h {
            self.pixels.extend((0..w).map(|col| {
                let c = cell(frame, self.scale, col, row);
                if frame.mask[c] > 0.5 || outlines.hit(col, row) {
                    BODY_INDEX
                } else {
                    level(frame.vorticity[c], limit)
                }
            }));
        }
        let gif_frame = gif::Frame {
            // `new` checked that both sides fit in u16.
            width: w as u16,
            height: h as u16,
            delay: self.delay_cs,
            buffer: Cow::Borrowed(&self.pixels),
            ..gif::Frame::default()
        };
        let result = match self.encoder.as_mut() {
            Some(encoder) => encoder.write_frame(&gif_frame),
            None => {
                return Err(RenderError::Picture(format!(
                    "GIF {}: the recorder has failed",
                    self.path.display()
                )));
            }
        };
        result.map_err(|e| self.error(e))?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the GIF trailer, flushes the file to disk and renames it over the target.
    ///
    /// Errors: no frame was pushed, or a write or the rename failed (the temporary file is removed).
    pub fn finish(mut self) -> Result<()> {
        if self.frames == 0 {
            return Err(RenderError::Picture(format!(
                "GIF {}: no frames were recorded",
                self.path.display()
            )));
        }
        let encoder = self.encoder.take().ok_or_else(|| {
            RenderError::Picture(format!(
                "GIF {}: the recorder has failed",
                self.path.display()
            ))
        })?;
        let buffered = encoder.into_inner().map_err(|e| self.error(e))?;
        let file = buffered.into_inner().map_err(|e| self.error(e.error()))?;
        file.sync_all().map_err(|e| self.error(e))?;
        drop(file);
        std::fs::rename(&self.tmp, &self.path).map_err(|e| self.error(e))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for GifRecorder {
    /// Removes the temporary file unless [`GifRecorder::finish`] renamed it into place.
    fn drop(&mut self) {
        if !self.done {
            // Close the file before removing it; the trailer it may still write does not matter.
            drop(self.encoder.take());
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("burstcoast-vorticity-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A 4 × 3 frame: vorticity −2, −1, 0, 1 along x (times the row number + 1), one solid cell at
    /// (i, j) = (3, 2), the top-right corner.
    fn frame(time: f64) -> Frame {
        let (nx, ny) = (4, 3);
        let mut vorticity = Vec::new();
        let mut mask = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                vorticity.push((i as f64 - 2.0) * (j + 1) as f64);
            }
        }
        mask[3 + nx * 2] = 0.8;
        Frame {
            nx,
            ny,
            vorticity,
            mask,
            extent: [0.0, 0.4, -0.15, 0.15],
            time,
            outlines: Vec::new(),
        }
    }

    #[test]
    fn an_outline_is_drawn_in_grey_on_the_rectangle_and_nowhere_else() {
        let mut f = frame(0.0);
        f.mask = vec![0.0; 12];
        // Cells are 0.1 m; at 10 pixels per cell the rectangle spans columns 10..=29 and, y up,
        // rows 5..=24 of the 40 × 30 picture.
        f.outlines = vec![[0.1, 0.3, -0.1, 0.1]];
        let img = render(&f, 2.0, 10).unwrap();
        let grey = |x: u32, y: u32| img.get_pixel(x, y).0 == BODY;
        for (x, y) in [
            (10, 5),
            (29, 5),
            (10, 24),
            (29, 24),
            (20, 5),
            (10, 15),
            (29, 12),
            (15, 24),
        ] {
            assert!(grey(x, y), "({x}, {y}) is on the outline");
        }
        for (x, y) in [
            (9, 5),
            (30, 5),
            (20, 4),
            (20, 25),
            (20, 15),
            (0, 0),
            (39, 29),
        ] {
            assert!(!grey(x, y), "({x}, {y}) is off the outline");
        }
        let plain = render(&frame(0.0), 2.0, 10).unwrap();
        assert_ne!(img, plain);
    }

    #[test]
    fn colour_map_ends_and_zero() {
        assert_eq!(colour(0.0, 3.0), [255, 255, 255]);
        assert_eq!(colour(-3.0, 3.0), ANCHORS[0]);
        assert_eq!(colour(3.0, 3.0), ANCHORS[4]);
        // Saturation beyond the limit.
        assert_eq!(colour(-30.0, 3.0), colour(-3.0, 3.0));
        assert_eq!(colour(f64::INFINITY, 3.0), colour(3.0, 3.0));
        assert_eq!(colour(f64::NAN, 3.0), [255, 255, 255]);
        let [r, g, b] = colour(-3.0, 3.0);
        assert!(b > r && b > g, "negative is blue");
        let [r, g, b] = colour(3.0, 3.0);
        assert!(r > g && r > b, "positive is red");
        // Half-way down the negative side is lighter than the end and still blue.
        let [r, _, b] = colour(-0.75, 3.0);
        assert!(b > r && r > ANCHORS[0][0]);
        // The palette has zero at its middle level, 256 colours and the body last.
        assert_eq!(level(0.0, 1.0), 127);
        assert_eq!((level(-5.0, 1.0), level(5.0, 1.0)), (0, 254));
        let p = palette();
        assert_eq!(p.len(), 3 * 256);
        assert_eq!(p[3 * 127..3 * 128], [255, 255, 255]);
        assert_eq!(p[0..3], ANCHORS[0]);
        assert_eq!(p[3 * 254..3 * 255], ANCHORS[4]);
        assert_eq!(p[3 * 255..], BODY);
    }

    #[test]
    fn a_rendered_frame_has_its_size_orientation_and_body() {
        let f = frame(0.0);
        let img = render(&f, 2.0, 5).unwrap();
        assert_eq!(img.dimensions(), (20, 15));
        // The solid cell (3, 2) is the top-right corner.
        for (x, y) in [(15, 0), (19, 4), (17, 2)] {
            assert_eq!(img.get_pixel(x, y).0, BODY);
        }
        // Top row (j = 2, ×3): cell 0 has −6 → saturated blue; bottom row (j = 0): −2 → blue end.
        assert_eq!(img.get_pixel(0, 0).0, ANCHORS[0]);
        assert_eq!(img.get_pixel(0, 14).0, ANCHORS[0]);
        // Cell (2, *) is zero → white; cell (3, 0) at the bottom right is +1 → half-way red.
        assert_eq!(img.get_pixel(12, 7).0, [255, 255, 255]);
        assert_eq!(img.get_pixel(19, 14).0, ANCHORS[3]);
        // Bottom row, cell 1: −1 of 2 is the −½ anchor; the same cell one row up is −2.
        assert_eq!(img.get_pixel(7, 14).0, ANCHORS[1]);
        assert_eq!(img.get_pixel(7, 7).0, ANCHORS[0]);

        assert!(render(&f, 0.0, 1).is_err());
        assert!(render(&f, f64::NAN, 1).is_err());
        assert!(render(&f, 1.0, 0).is_err());
        let mut short = f.clone();
        short.mask.pop();
        assert!(render(&short, 1.0, 1).is_err());
    }

    #[test]
    fn png_decodes_back_and_the_label_draws_text() {
        let dir = scratch("png");
        let (plain, labelled) = (dir.join("plain.png"), dir.join("labelled.png"));
        let f = frame(1.25);
        write_png(&plain, &f, 2.0, 40, false).unwrap();
        write_png(&labelled, &f, 2.0, 40, true).unwrap();
        let a = image::open(&plain).unwrap().to_rgb8();
        let b = image::open(&labelled).unwrap().to_rgb8();
        assert_eq!(a, render(&f, 2.0, 40).unwrap());
        assert_eq!(b.dimensions(), (160, 120));
        let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
        assert!(changed > 20, "{changed} pixels changed by the label");
        assert!(!temp_path(&plain).unwrap().exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn three_frames_decode_back() {
        let dir = scratch("gif");
        let path = dir.join("run.gif");
        let mut rec = GifRecorder::new(&path, 4, 3, 3, 80).unwrap();
        for k in 0..3 {
            rec.push(&frame(k as f64 * 0.1), 2.0).unwrap();
        }
        assert!(!path.exists(), "nothing at the target before finish");
        let mut wrong = frame(0.0);
        wrong.nx = 3;
        assert!(rec.push(&wrong, 2.0).is_err());
        rec.finish().unwrap();
        assert!(!temp_path(&path).unwrap().exists());

        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::Indexed);
        let mut decoder = options.read_info(File::open(&path).unwrap()).unwrap();
        assert_eq!((decoder.width(), decoder.height()), (12, 9));
        assert_eq!(decoder.repeat(), gif::Repeat::Infinite);
        assert_eq!(decoder.global_palette().unwrap(), palette().as_slice());
        let mut frames = 0;
        while let Some(fr) = decoder.read_next_frame().unwrap() {
            assert_eq!((fr.width, fr.height), (12, 9));
            assert_eq!(fr.delay, 8);
            // Top-right pixel is the body, bottom-left −2 of 2 is the first level, cell 2 is zero.
            assert_eq!(fr.buffer[11], BODY_INDEX);
            assert_eq!(fr.buffer[12 * 8], 0);
            assert_eq!(fr.buffer[12 * 4 + 7], 127);
            frames += 1;
        }
        assert_eq!(frames, 3);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_dropped_recorder_leaves_no_file() {
        let dir = scratch("drop");
        let path = dir.join("run.gif");
        {
            let mut rec = GifRecorder::new(&path, 4, 3, 2, 50).unwrap();
            rec.push(&frame(0.0), 1.0).unwrap();
            assert!(temp_path(&path).unwrap().exists());
        }
        assert!(!path.exists());
        assert!(!temp_path(&path).unwrap().exists());
        // An empty recording is an error and leaves nothing either.
        let rec = GifRecorder::new(&path, 4, 3, 2, 50).unwrap();
        assert!(rec.finish().is_err());
        assert!(!path.exists() && !temp_path(&path).unwrap().exists());
        assert!(GifRecorder::new(&path, 70_000, 1, 1, 50).is_err());
        assert!(GifRecorder::new(&path, 0, 1, 1, 50).is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
