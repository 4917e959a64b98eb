//! The Fig. 5 fits on synthetic burst series built from the surrogate: known rate, exponent, C_P and
//! constant-power statistics are recovered exactly.

use gait::database::{BurstEntry, BurstSample};
use gait::fit::{Fig5, LATE_T_STAR, TimeScale, fit_database};
use gait::{Database, surrogate};

/// Samples per tail-beat cycle, as `database build` writes them.
const PER_CYCLE: u32 = 20;

/// Exact synthetic series for `db`'s bursts: U = U_T (1 − exp(−a t*)), P = `power(t*)` P_T, from t = 0
/// over whole cycles until t* ≥ 1.5.
fn synthetic(db: &Database, a: f64, power: impl Fn(f64) -> f64) -> Vec<BurstSample> {
    let mut out = Vec::new();
    for b in &db.bursts {
        let root = b.amplitude.sqrt();
        let cycles = (1.5 / root).ceil() as u32 + 1;
        for k in 0..=cycles * PER_CYCLE {
            let time = f64::from(k) / (f64::from(PER_CYCLE) * b.frequency);
            let t_star = time * b.frequency * root;
            out.push(BurstSample {
                frequency: b.frequency,
                alpha: b.alpha,
                time,
                velocity: b.terminal_velocity * (1.0 - (-a * t_star).exp()),
                power: b.terminal_power * power(t_star),
                thrust: None,
            });
        }
    }
    out
}

fn fitted(db: Database, a: f64, power: impl Fn(f64) -> f64) -> Fig5 {
    let series = synthetic(&db, a, power);
    let db = db.with_series(series).expect("valid series");
    fit_database(&db).expect("fits")
}

#[test]
fn a_known_rate_exponent_and_power_coefficient_are_recovered() {
    // A rate unlike the manifest's 6.49, so that a fit that echoed the manifest would fail.
    let fit = fitted(surrogate::paper().expect("builds"), 4.2, |_| 1.0);
    assert_eq!((fit.bursts, fit.bursts_with_series), (40, 40));
    assert_eq!(fit.manifest_rate_coefficient, Some(6.49));
    assert!(
        (fit.velocity.rate / 4.2 - 1.0).abs() < 1e-9,
        "{}",
        fit.velocity.rate
    );
    assert!(fit.velocity.r_squared > 1.0 - 1e-12);
    assert_eq!(fit.best_time_scale, "t_star");
    assert_eq!(fit.time_scales.len(), TimeScale::ALL.len());
    for t in &fit.time_scales {
        if t.scale == "t_star" {
            assert!(t.fit.rms_residual < 1e-9, "{t:?}");
        } else {
            assert!(
                t.fit.rms_residual > 1e-2 && t.fit.r_squared < 0.999,
                "{t:?}"
            );
        }
    }
    let k = fit.reynolds_swimming;
    assert!((k.exponent - 4.0 / 3.0).abs() < 1e-10, "{k:?}");
    assert!((k.prefactor / surrogate::reynolds_prefactor() - 1.0).abs() < 1e-9);
    assert!(k.r_squared > 1.0 - 1e-12 && k.points == 40);
    let cp = fit.power_coefficient;
    assert!((cp.min - 0.65).abs() < 1e-12 && (cp.max - 0.65).abs() < 1e-12);
    let p = fit.constant_power;
    assert!(p.rms_whole < 1e-15 && p.rms_late.is_some_and(|r| r < 1e-15));
    assert!(p.samples_late > 0 && p.samples_whole == fit.samples);
    let e = p.energy_ratio.expect("every burst has a series");
    assert!((e.min - 1.0).abs() < 1e-12 && (e.max - 1.0).abs() < 1e-12);
    for c in &fit.cases {
        assert!(c.t_star_end.is_some_and(|t| t >= 1.5));
        assert_eq!(c.thrust_star, None);
    }
    assert!(fit.forms.power_coefficient.contains("L^3"));
}

#[test]
fn start_up_power_counts_in_the_whole_burst_but_not_after_t_star_one() {
    let fit = fitted(surrogate::paper().expect("builds"), 6.49, |t| {
        if t < LATE_T_STAR { 1.5 } else { 1.0 }
    });
    let p = fit.constant_power;
    assert_eq!(p.rms_late, Some(0.0));
    assert_eq!(p.max_abs_late, Some(0.0));
    let early = p.samples_whole - p.samples_late;
    let expected = 0.5 * (early as f64 / p.samples_whole as f64).sqrt();
    assert!((p.rms_whole / expected - 1.0).abs() < 1e-12, "{p:?}");
    let e = p.energy_ratio.expect("ratios");
    assert!(e.min > 1.0 && e.max < 1.5, "{e:?}");
    assert!((fit.velocity.rate / 6.49 - 1.0).abs() < 1e-9);
}

#[test]
fn two_dimensional_quantities_are_per_unit_depth() {
    let base = surrogate::paper().expect("builds");
    let mut manifest = base.manifest.clone();
    manifest.fish.dimension = 2;
    let bursts: Vec<BurstEntry> = base
        .bursts
        .iter()
        .map(|b| BurstEntry {
            terminal_thrust: Some(2e-4),
            ..*b
        })
        .collect();
    let db = Database::new(
        manifest,
        bursts,
        base.coast_samples.clone(),
        base.glide_drag.clone(),
    )
    .expect("valid 2D database");
    let fit = fitted(db, 5.0, |_| 1.0);
    assert_eq!(fit.dimension, 2);
    assert!(fit.forms.power_coefficient.contains("W/m"));
    let l = surrogate::LENGTH;
    let rho = surrogate::DENSITY;
    // The surrogate's P_T = 0.65 ρ L³ f³ A² read per unit depth: C_P' = P_T/(ρ L² f³ A²) = 0.65 L.
    assert!((fit.power_coefficient.mean / (0.65 * l) - 1.0).abs() < 1e-12);
    for c in &fit.cases {
        let u = c.terminal_velocity;
        let t = c.thrust_star.expect("thrust given");
        assert!((t / (2e-4 / (rho * u * u * l)) - 1.0).abs() < 1e-12);
        assert!((c.power_star / (c.terminal_power / (rho * u * u * u * l)) - 1.0).abs() < 1e-12);
        assert!(
            (c.reynolds_wave / (c.frequency * l * l / surrogate::VISCOSITY) - 1.0).abs() < 1e-12
        );
    }
    assert!((fit.velocity.rate / 5.0 - 1.0).abs() < 1e-9);
}

#[test]
fn bursts_without_a_series_keep_their_terminal_quantities() {
    let db = surrogate::paper().expect("builds");
    let series: Vec<BurstSample> = synthetic(&db, 3.0, |_| 1.0)
        .into_iter()
        .filter(|s| s.frequency != 2.0)
        .collect();
    let db = db.with_series(series).expect("valid");
    let fit = fit_database(&db).expect("fits");
    assert_eq!((fit.bursts, fit.bursts_with_series), (40, 32));
    assert_eq!(fit.curves.len(), 32);
    let slow = fit.cases.iter().filter(|c| c.frequency == 2.0);
    assert!(
        slow.clone()
            .all(|c| c.t_star_end.is_none() && c.series_samples == 0)
    );
    assert_eq!(slow.count(), 8);
    assert!((fit.velocity.rate / 3.0 - 1.0).abs() < 1e-9);
    assert_eq!(fit.reynolds_swimming.points, 40);
}

#[test]
fn a_database_without_series_is_refused_naming_the_table() {
    let db = surrogate::paper().expect("builds");
    let err = fit_database(&db).expect_err("no series").to_string();
    assert!(
        err.contains("tables.burst_series") && !err.contains('\n'),
        "{err}"
    );
}
