//! Actuator limits: every reported gait honours them, each flag says something true about its optimum, the
//! optima that sit on an edge or a binding constraint are flagged, and infeasible limits are named.

use std::path::Path;

use gait::flags::{Flag, Quantity, Side};
use gait::space::EdgeSource;
use gait::speed_curve::End;
use gait::{
    Bound, Coast, Database, GaitError, Limits, Method, Settings, SpeedOptimum, optimize,
    optimize_with, surrogate,
};

fn limited(limits: Limits) -> Settings {
    Settings {
        limits,
        ..Settings::default()
    }
}

/// Asserts that every gait of `r` honours `limits` on `db`.
fn honours(db: &Database, limits: &Limits, r: &SpeedOptimum) {
    let coast = db.coast();
    for g in [&r.optimal, &r.worst] {
        let burst = db.burst(g.frequency, g.amplitude).expect("inside");
        let half = 0.5 / g.frequency;
        assert!(g.frequency <= limits.max_frequency.unwrap_or(f64::INFINITY));
        assert!(g.frequency >= limits.min_frequency.unwrap_or(0.0));
        assert!(g.amplitude <= limits.max_amplitude.unwrap_or(f64::INFINITY));
        assert!(
            g.t_burst >= limits.min_burst.unwrap_or(0.0).max(half),
            "t_B = {}",
            g.t_burst
        );
        assert!(
            g.t_coast >= limits.min_coast.unwrap_or(0.0).max(half),
            "t_C = {}",
            g.t_coast
        );
        assert!(burst.terminal_power <= limits.max_power.unwrap_or(f64::INFINITY));
        if let Some(a) = limits.max_acceleration {
            let accelerating = burst.rate * (burst.terminal_velocity - g.lower);
            let decelerating = -1.0 / coast.time_slope(g.upper);
            assert!(
                accelerating <= a * (1.0 + 1e-9),
                "burst dU/dt {accelerating} > {a}"
            );
            assert!(
                decelerating <= a * (1.0 + 1e-9),
                "coast -dU/dt {decelerating} > {a}"
            );
        }
    }
    let c = &r.continuous;
    assert!(c.frequency <= limits.max_frequency.unwrap_or(f64::INFINITY));
    assert!(c.amplitude <= limits.max_amplitude.unwrap_or(f64::INFINITY));
    assert!(c.power <= limits.max_power.unwrap_or(f64::INFINITY));
}

/// Asserts that every flag of the optimal gait of `r` is true of it.
fn flags_are_true(r: &SpeedOptimum, limits: &Limits, length: f64) {
    let g = &r.optimal;
    for flag in &r.optimal_flags {
        match flag {
            Flag::Edge {
                quantity,
                value,
                edge,
                ..
            } => {
                let (v, step) = match quantity {
                    Quantity::Frequency => (g.frequency, 0.1),
                    Quantity::Amplitude => (g.amplitude, 0.0015),
                };
                assert_eq!(*value, v);
                assert!((v - edge).abs() <= step * (1.0 + 1e-9), "{flag}");
            }
            Flag::Constraint { end, value, limit } => {
                let (want, close) = match end {
                    End::BurstMinimum => (limits.phase_minima(g.frequency).0, g.t_burst),
                    End::CoastMinimum => (limits.phase_minima(g.frequency).1, g.t_coast),
                    _ => (*value, *value),
                };
                assert!(
                    (close / want - 1.0).abs() < 1e-6,
                    "{flag}: {close} vs {want}"
                );
                if matches!(end, End::BurstMinimum) {
                    assert_eq!(
                        limit.is_some(),
                        limits.min_burst.is_some_and(|m| m > 0.5 / g.frequency)
                    );
                }
                if matches!(end, End::CoastTableEnd | End::BurstAcceleration) {
                    assert_eq!(*value, g.lower / length);
                }
            }
            Flag::Neighbour {
                bound,
                limit,
                neighbour_cost,
                cost,
            } => {
                assert_eq!(Some(*limit), limits.get(*bound));
                assert!(neighbour_cost < cost);
                assert_eq!(*cost, r.optimal_cost);
            }
        }
    }
}

#[test]
fn every_reported_gait_honours_the_limits_and_its_flags_are_true() {
    let db = surrogate::paper().expect("surrogate");
    let l = db.fish().length_m;
    let limits = Limits {
        max_frequency: Some(8.0),
        min_burst: Some(0.2),
        max_amplitude: Some(0.3),
        max_power: Some(5e-5),
        max_acceleration: Some(0.4),
        ..Limits::default()
    };
    let targets: Vec<f64> = [1.0, 2.0, 2.5].iter().map(|s| s * l).collect();
    for method in [Method::Scan, Method::Fast] {
        let results = optimize_with(&db, &targets, method, &limited(limits)).expect("feasible");
        for r in &results {
            honours(&db, &limits, r);
            flags_are_true(r, &limits, l);
        }
        // These limits bind: each optimum bursts for exactly min_burst, and the acceleration limit holds
        // back a cheaper neighbour somewhere.
        let flags: Vec<&Flag> = results.iter().flat_map(|r| &r.optimal_flags).collect();
        assert!(
            results
                .iter()
                .all(|r| r.optimal_flags.iter().any(|f| matches!(
                    f,
                    Flag::Constraint {
                        end: End::BurstMinimum,
                        limit: Some(Bound::MinBurst),
                        ..
                    }
                )))
        );
        assert!(flags.iter().any(|f| matches!(
            f,
            Flag::Neighbour {
                bound: Bound::MaxAcceleration,
                ..
            }
        )));
    }
    // The limits change the optimum: without them the paper's optima use A = 0.32 L.
    let free = optimize(&db, &targets, Method::Scan).expect("feasible");
    assert!(free.iter().all(|r| r.optimal.amplitude > 0.3));
}

#[test]
fn the_two_dimensional_optimum_at_the_top_of_the_grid_is_flagged_with_the_half_beat() {
    let db = Database::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/2d-64"))
        .expect("loads");
    let l = db.fish().length_m;
    // On this database the optima from 4 L/s up sit on the grid's top frequency.
    let results = optimize(&db, &[4.0 * l, 5.0 * l], Method::Scan).expect("feasible");
    for r in &results {
        assert_eq!(r.optimal.frequency, 18.0);
        let edge = r.optimal_flags.iter().find_map(|f| match f {
            Flag::Edge {
                quantity: Quantity::Frequency,
                side: Side::High,
                set_by,
                ..
            } => Some(set_by.clone()),
            _ => None,
        });
        assert_eq!(
            edge,
            Some(vec![EdgeSource::PaperScan, EdgeSource::Database]),
            "{:?}",
            r.optimal_flags
        );
        assert!(r.optimal_flags.iter().any(|f| matches!(
            f,
            Flag::Constraint {
                end: End::BurstMinimum,
                limit: None,
                ..
            }
        )));
        let text: Vec<String> = r.optimal_flags.iter().map(ToString::to_string).collect();
        assert!(
            text.iter().any(|t| t.contains("extend the database")),
            "{text:?}"
        );
        flags_are_true(r, &Limits::default(), l);
    }
}

#[test]
fn limits_that_leave_no_gait_are_named() {
    let db = surrogate::paper().expect("surrogate");
    let l = db.fish().length_m;
    let cases = [
        (
            Limits {
                max_frequency: Some(3.0),
                ..Limits::default()
            },
            5.0,
            Bound::MaxFrequency,
        ),
        (
            Limits {
                min_burst: Some(100.0),
                min_amplitude: Some(0.1),
                ..Limits::default()
            },
            2.0,
            Bound::MinBurst,
        ),
    ];
    for (limits, speed, bound) in cases {
        let err = optimize_with(&db, &[speed * l], Method::Scan, &limited(limits))
            .expect_err("infeasible");
        match &err {
            GaitError::Infeasible { binding, .. } => {
                assert_eq!(binding.len(), 1, "{err}");
                assert_eq!(binding[0].0, bound, "{err}");
            }
            other => panic!("expected an infeasible-limits error, got {other}"),
        }
        let text = err.to_string();
        assert_eq!(text.lines().count(), 1);
        assert!(text.contains(bound.name()), "{text}");
    }
    let outside = Limits {
        max_frequency: Some(1.0),
        ..Limits::default()
    };
    let err = optimize_with(&db, &[l], Method::Scan, &limited(outside)).expect_err("no overlap");
    assert!(err.to_string().starts_with("max_frequency:"), "{err}");
}
