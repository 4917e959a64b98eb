//! The steady-glide drag curve of the straight body, C_D,glide(Re) = c Re^(−k), fitted to tows, and
//! the drag amplification β = C_D / C_D,glide it defines (paper Fig. 4 i).

use crate::error::SwimmerError;

/// A power law C_D = c Re^(−k) fitted by least squares in log–log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GlideCurve {
    /// Prefactor c.
    pub prefactor: f64,
    /// Exponent k (laminar boundary layers: 1/2).
    pub exponent: f64,
    /// Coefficient of determination of the log–log fit.
    pub r_squared: f64,
    /// Reynolds numbers the fit spans (lowest, highest).
    pub range: (f64, f64),
}

impl GlideCurve {
    /// Fits `(Re, C_D)` pairs; needs at least two distinct positive Reynolds numbers and positive
    /// drag coefficients.
    pub fn fit(points: &[(f64, f64)]) -> Result<Self, SwimmerError> {
        if let Some(&(re, cd)) = points.iter().find(|p| !(p.0 > 0.0 && p.1 > 0.0)) {
            let bad = if re > 0.0 { cd } else { re };
            return Err(SwimmerError::invalid(
                "glide",
                "tows with positive Reynolds numbers and drag coefficients",
                bad,
            ));
        }
        let n = points.len() as f64;
        let xs: Vec<f64> = points.iter().map(|p| p.0.ln()).collect();
        let ys: Vec<f64> = points.iter().map(|p| p.1.ln()).collect();
        let mx = xs.iter().sum::<f64>() / n;
        let my = ys.iter().sum::<f64>() / n;
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        if points.len() < 2 || sxx <= 0.0 {
            return Err(SwimmerError::invalid(
                "glide",
                "tows at two or more different speeds",
                n,
            ));
        }
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        let slope = sxy / sxx;
        let intercept = my - slope * mx;
        let ss_tot: f64 = ys.iter().map(|y| (y - my).powi(2)).sum();
        let ss_res: f64 = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (y - intercept - slope * x).powi(2))
            .sum();
        let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let hi = points.iter().map(|p| p.0).fold(0.0, f64::max);
        Ok(Self {
            prefactor: intercept.exp(),
            exponent: -slope,
            r_squared: if ss_tot > 0.0 {
                1.0 - ss_res / ss_tot
            } else {
                1.0
            },
            range: (lo, hi),
        })
    }

    /// C_D,glide at Reynolds number `re` (the power law, also outside the fitted range).
    pub fn coefficient(&self, re: f64) -> f64 {
        self.prefactor * re.powf(-self.exponent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_power_law() {
        let pts: Vec<(f64, f64)> = [200.0, 500.0, 1000.0, 3000.0]
            .iter()
            .map(|&re: &f64| (re, 1.33 * re.powf(-0.5)))
            .collect();
        let g = GlideCurve::fit(&pts).unwrap();
        assert!((g.exponent - 0.5).abs() < 1e-12 && (g.prefactor - 1.33).abs() < 1e-10);
        assert!((g.r_squared - 1.0).abs() < 1e-12);
        assert!((g.coefficient(800.0) - 1.33 / 800f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn refuses_too_few_or_bad_points() {
        assert!(GlideCurve::fit(&[(100.0, 0.1)]).is_err());
        assert!(GlideCurve::fit(&[(100.0, 0.1), (100.0, 0.2)]).is_err());
        assert!(GlideCurve::fit(&[(100.0, 0.1), (200.0, -0.2)]).is_err());
    }
}
