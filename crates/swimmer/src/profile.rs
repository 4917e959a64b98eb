//! The half-width profile of a carangiform body in the plane of undulation, and the height profile
//! that makes its cross-sections ellipses in 3D.

use crate::error::{SwimmerError, require};

/// Half-width w(s) of a fish, s ∈ [0, 1] arc length from the snout in body lengths, w in body lengths.
///
/// A round snout (a circle of radius `head_half_width` centred one radius behind the snout) up to
/// `head_end`, a parabolic taper from `head_half_width` to `tail_half_width` up to `tail_start`, and a
/// straight taper to a point at the tail. The parameters are fields so that a height profile for 3D can
/// be written in the same form.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    /// End of the round snout s_b (body lengths); the snout circle needs `head_end ≤ 2·head_half_width`.
    pub head_end: f64,
    /// Start of the straight tail taper s_t (body lengths), `head_end < tail_start < 1`.
    pub tail_start: f64,
    /// Half-width at the end of the snout w_h (body lengths): the widest point of the body.
    pub head_half_width: f64,
    /// Half-width at the start of the tail taper w_t (body lengths), `0 ≤ w_t ≤ w_h`.
    pub tail_half_width: f64,
}

impl Profile {
    /// The widely used carangiform profile ("stefan" in CubismUP): s_b = 0.04, s_t = 0.95,
    /// w_h = 0.04, w_t = 0.01 (body lengths).
    pub fn carangiform() -> Self {
        Self {
            head_end: 0.04,
            tail_start: 0.95,
            head_half_width: 0.04,
            tail_half_width: 0.01,
        }
    }

    /// Checks that the pieces are ordered and the widths make sense (see the field docs).
    pub fn validate(&self) -> Result<(), SwimmerError> {
        let Self {
            head_end,
            tail_start,
            head_half_width,
            tail_half_width,
        } = *self;
        require(
            head_half_width.is_finite() && head_half_width > 0.0,
            "profile.head_half_width",
            "a positive number of body lengths",
            head_half_width,
        )?;
        require(
            head_end > 0.0 && head_end <= 2.0 * head_half_width,
            "profile.head_end",
            "0 < head_end ≤ 2·head_half_width",
            head_end,
        )?;
        require(
            tail_start > head_end && tail_start < 1.0,
            "profile.tail_start",
            "head_end < tail_start < 1",
            tail_start,
        )?;
        require(
            (0.0..=head_half_width).contains(&tail_half_width),
            "profile.tail_half_width",
            "0 ≤ tail_half_width ≤ head_half_width",
            tail_half_width,
        )
    }

    /// Half-width w(s) in body lengths at arc length `s` from the snout (body lengths); 0 outside [0, 1].
    pub fn half_width(&self, s: f64) -> f64 {
        let (sb, st, wh, wt) = (
            self.head_end,
            self.tail_start,
            self.head_half_width,
            self.tail_half_width,
        );
        if !(0.0..=1.0).contains(&s) {
            0.0
        } else if s < sb {
            (2.0 * wh * s - s * s).max(0.0).sqrt()
        } else if s < st {
            let tau = (s - sb) / (st - sb);
            wh - (wh - wt) * tau * tau
        } else {
            wt * (1.0 - s) / (1.0 - st)
        }
    }

    /// Largest half-width (body lengths): w_h, since the snout circle never exceeds its radius and the
    /// body tapers behind it.
    pub fn max_half_width(&self) -> f64 {
        self.head_half_width.max(self.tail_half_width)
    }

    /// Area of the straight body ∫₀¹ 2 w(s) ds in body lengths², in closed form; a deformed midline of
    /// unchanged length encloses the same area (the offset curves p ± wN keep it as long as they do not fold).
    pub fn area(&self) -> f64 {
        let (sb, st, wh, wt) = (
            self.head_end,
            self.tail_start,
            self.head_half_width,
            self.tail_half_width,
        );
        // Snout: ∫ sqrt(R² − u²) du for u = s − R from −R to s_b − R.
        let disc =
            |u: f64| 0.5 * (u * (wh * wh - u * u).max(0.0).sqrt() + wh * wh * (u / wh).asin());
        let head = disc(sb - wh) - disc(-wh);
        let middle = (st - sb) * (wh - (wh - wt) / 3.0);
        let tail = 0.5 * wt * (1.0 - st);
        2.0 * (head + middle + tail)
    }
}

/// Vertical semi-axis h(s) of a 3D fish's elliptic cross-sections, s ∈ [0, 1] arc length from the
/// snout in body lengths, h in body lengths: an ellipse in s,
/// e(s) = h_max sqrt(1 − ((s − s_c)/a)²), zero outside [0, 1], and optionally a caudal fin.
///
/// Together with [`Profile`] (the lateral semi-axis w(s)) it gives the body's surface: at every s an
/// ellipse of semi-axes w(s) across and h(s) up. The default is CubismUP's "stefan" pair, whose body is
/// 0.16 L tall at mid-length and 0.044 L tall at the tail, without a fin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Height {
    /// Largest vertical semi-axis of the body's ellipse h_max (body lengths).
    pub max_half_height: f64,
    /// Where the body's ellipse is tallest, s_c (body lengths), in (0, 1).
    pub centre: f64,
    /// Half the length of the height ellipse a (body lengths), at least max(s_c, 1 − s_c) so that the
    /// height is positive over the whole body behind the snout.
    pub half_span: f64,
    /// A caudal fin that makes the tail taller, or `None` for the body's ellipse alone.
    pub fin: Option<CaudalFin>,
}

/// A caudal fin: behind `start` the height is h(s) = sqrt(e(s)² + f(s)²) with f rising linearly from 0
/// at `start` to `half_height` at the tail, f(s) = half_height (s − start)/(1 − start).
///
/// The fin is as thin as the body's lateral profile makes the tail (the stefan tail tapers to a
/// point), so it is a triangular plate that widens upwards and downwards towards the tail. The
/// blend keeps h smooth where the fin meets the body (h² has a continuous slope), and h² is a
/// quadratic in s behind `start`, so the narrowest point of the caudal peduncle is known in closed
/// form ([`Height::fin_waist`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaudalFin {
    /// Where the fin begins, body lengths from the snout, in [s_c, 1) (behind the tallest section).
    pub start: f64,
    /// The fin's vertical semi-axis at the tail (body lengths), positive.
    pub half_height: f64,
}

impl Height {
    /// CubismUP's "stefan" height: h(s) = 0.08 sqrt(1 − ((s − 0.51)/0.51)²) body lengths, no fin.
    pub fn carangiform() -> Self {
        Self {
            max_half_height: 0.08,
            centre: 0.51,
            half_span: 0.51,
            fin: None,
        }
    }

    /// Checks that the height is positive and finite over (0, 1] (see the field docs).
    pub fn validate(&self) -> Result<(), SwimmerError> {
        require(
            self.max_half_height.is_finite() && self.max_half_height > 0.0,
            "height.max_half_height",
            "a positive number of body lengths",
            self.max_half_height,
        )?;
        require(
            self.centre > 0.0 && self.centre < 1.0,
            "height.centre",
            "0 < centre < 1 (body lengths from the snout)",
            self.centre,
        )?;
        let needed = self.centre.max(1.0 - self.centre);
        require(
            self.half_span.is_finite() && self.half_span >= needed,
            "height.half_span",
            &format!(
                "at least max(centre, 1 − centre) = {needed} body lengths, so that the height stays positive to the tail"
            ),
            self.half_span,
        )?;
        let Some(fin) = self.fin else {
            return Ok(());
        };
        require(
            fin.start >= self.centre && fin.start < 1.0,
            "height.fin_start",
            &format!(
                "centre ≤ fin_start < 1, behind the tallest section at {} body lengths",
                self.centre
            ),
            fin.start,
        )?;
        require(
            fin.half_height.is_finite() && fin.half_height > 0.0,
            "height.fin_half_height",
            "a positive number of body lengths",
            fin.half_height,
        )
    }

    /// Vertical semi-axis h(s) in body lengths at arc length `s` (body lengths); 0 outside [0, 1].
    pub fn half_height(&self, s: f64) -> f64 {
        if !(0.0..=1.0).contains(&s) {
            return 0.0;
        }
        let body = self.ellipse_squared(s);
        match self.fin {
            Some(fin) if s > fin.start => {
                let f = fin.half_height * (s - fin.start) / (1.0 - fin.start);
                (body + f * f).sqrt()
            }
            _ => body.sqrt(),
        }
    }

    /// e(s)², the body's ellipse squared (body lengths²), clipped at zero.
    fn ellipse_squared(&self, s: f64) -> f64 {
        let u = (s - self.centre) / self.half_span;
        (self.max_half_height * self.max_half_height * (1.0 - u * u)).max(0.0)
    }

    /// The largest vertical semi-axis over the body (body lengths): h_max, or the fin's height at the
    /// tail where that is larger (h² is a quadratic behind the fin's start, largest at an end there).
    pub fn tallest(&self) -> f64 {
        self.max_half_height.max(self.half_height(1.0))
    }

    /// Where h has its least value behind the fin's start (the caudal peduncle's waist, body lengths),
    /// if it has one inside (start, 1): the vertex of the quadratic h²(s) = e(s)² + f(s)² when it
    /// opens upwards. `None` without a fin.
    pub fn fin_waist(&self) -> Option<f64> {
        let fin = self.fin?;
        let k = fin.half_height / (1.0 - fin.start);
        let b = self.max_half_height / self.half_span;
        // d(h²)/ds = −2 b² (s − s_c) + 2 k² (s − start) = 0.
        let curvature = k * k - b * b;
        let vertex = (k * k * fin.start - b * b * self.centre) / curvature;
        (curvature > 0.0 && vertex > fin.start && vertex < 1.0).then_some(vertex)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn carangiform_height_is_tallest_at_its_centre_and_positive_to_the_tail() {
        let h = Height::carangiform();
        h.validate().unwrap();
        assert_eq!(h.half_height(0.0), 0.0);
        assert!((h.half_height(0.51) - 0.08).abs() < 1e-15);
        // At the tail: 0.08 sqrt(1 − (0.49/0.51)²).
        let tail = 0.08 * (1.0f64 - (0.49f64 / 0.51).powi(2)).sqrt();
        assert!((h.half_height(1.0) - tail).abs() < 1e-15 && tail > 0.02);
        let mut bad = h;
        bad.half_span = 0.4;
        match bad.validate() {
            Err(SwimmerError::Invalid { field, .. }) => assert_eq!(field, "height.half_span"),
            other => panic!("{other:?}"),
        }
        bad = h;
        bad.max_half_height = 0.0;
        assert!(bad.validate().is_err());
    }

    #[test]
    fn a_caudal_fin_raises_the_tail_smoothly_and_its_waist_and_top_are_the_extremes() {
        let fin = CaudalFin {
            start: 0.8,
            half_height: 0.1,
        };
        let h = Height {
            fin: Some(fin),
            ..Height::carangiform()
        };
        h.validate().unwrap();
        let plain = Height::carangiform();
        // In front of the fin the height is the body's; at the tail sqrt(e² + F²).
        for s in [0.1, 0.51, 0.79, 0.8] {
            assert_eq!(h.half_height(s), plain.half_height(s));
        }
        let tail = (plain.half_height(1.0).powi(2) + 0.01).sqrt();
        assert!((h.half_height(1.0) - tail).abs() < 1e-15);
        // Continuous with a continuous slope where the fin begins.
        let e = 1e-6;
        let slope = |g: &Height, s: f64| (g.half_height(s + e) - g.half_height(s - e)) / (2.0 * e);
        assert!((slope(&h, 0.8 + 2.0 * e) - slope(&plain, 0.8 + 2.0 * e)).abs() < 1e-3);
        // The waist and the tallest section against a dense scan behind the fin's start.
        let scan: Vec<(f64, f64)> = (0..=200_000)
            .map(|k| {
                let s = 0.8 + 0.2 * k as f64 / 200_000.0;
                (s, h.half_height(s))
            })
            .collect();
        let least = scan
            .iter()
            .copied()
            .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let waist = h.fin_waist().unwrap();
        assert!((waist - least.0).abs() < 1e-5, "{waist} vs {}", least.0);
        let top = (0..=100_000)
            .map(|k| h.half_height(k as f64 / 100_000.0))
            .fold(0.0, f64::max);
        assert!((h.tallest() - top).abs() < 1e-12 && h.tallest() > 0.1);
        assert_eq!(plain.fin_waist(), None);
        assert_eq!(plain.tallest(), 0.08);
        // A fin in front of the tallest section, or without height, names its field.
        for (bad, field) in [
            (CaudalFin { start: 0.4, ..fin }, "height.fin_start"),
            (
                CaudalFin {
                    half_height: 0.0,
                    ..fin
                },
                "height.fin_half_height",
            ),
        ] {
            match (Height {
                fin: Some(bad),
                ..h
            })
            .validate()
            {
                Err(SwimmerError::Invalid { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn carangiform_profile_is_continuous_and_closed() {
        let p = Profile::carangiform();
        p.validate().unwrap();
        let e = 1e-12;
        for s in [p.head_end, p.tail_start] {
            assert!(
                (p.half_width(s - e) - p.half_width(s + e)).abs() < 1e-9,
                "jump at {s}"
            );
        }
        assert_eq!(p.half_width(0.0), 0.0);
        assert!(p.half_width(1.0).abs() < 1e-15);
        let widest = (0..=10_000)
            .map(|k| p.half_width(k as f64 / 10_000.0))
            .fold(0.0, f64::max);
        assert!(widest <= p.max_half_width() + 1e-15);
        assert!(widest >= p.max_half_width() - 1e-6);
    }

    #[test]
    fn closed_form_area_matches_quadrature() {
        let p = Profile::carangiform();
        // Midpoint rule on a grid graded towards the square-root snout: s = u².
        let n = 200_000;
        let q: f64 = (0..n)
            .map(|k| {
                let u = (k as f64 + 0.5) / n as f64;
                2.0 * p.half_width(u * u) * 2.0 * u / n as f64
            })
            .sum();
        assert!((q - p.area()).abs() < 1e-9, "{q} vs {}", p.area());
    }

    #[test]
    fn invalid_profiles_name_their_field() {
        let mut p = Profile::carangiform();
        p.tail_start = 1.2;
        match p.validate() {
            Err(SwimmerError::Invalid { field, .. }) => assert_eq!(field, "profile.tail_start"),
            other => panic!("{other:?}"),
        }
        let mut p = Profile::carangiform();
        p.head_end = 0.2;
        assert!(p.validate().is_err());
    }
}
