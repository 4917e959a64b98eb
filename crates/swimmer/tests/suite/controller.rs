//! The closed-loop gait controller on synthetic speed signals: it switches at the right crossings,
//! reads only the past, does not chatter when the speed oscillates within a beat around a threshold,
//! and counts bouts, energy and distance as the signal gives them.

use std::f64::consts::TAU;
use swimmer::{Envelope, GaitController, GaitRule, Phase, Reading, SpeedEstimate};

const PERIOD: f64 = 0.1;

fn rule(estimate: SpeedEstimate) -> GaitRule {
    GaitRule {
        upper: 3.0,
        lower: 2.0,
        period: PERIOD,
        ramp: 0.05,
        bouts: 3,
        repeat_tolerance: None,
        estimate,
    }
}

/// A first-order plant: dU/dt = (a(t) U_T − U)/τ with U_T = 4, τ = 0.2 s, plus a within-beat
/// oscillation of the speed 0.2 a(t) sin(2π t/T) (as a fish's speed wobbles each beat). Power is
/// a(t) (1 W while beating). Integrated at 1 ms with the controller in the loop.
struct Plant {
    mean: f64,
    time: f64,
    energy: f64,
    distance: f64,
}

/// A switch: its time, the phase it starts, and the estimate before and at it (m/s).
type Switch = (f64, Phase, [f64; 2]);

fn closed_loop(rule: GaitRule, end: f64) -> (GaitController, Vec<Switch>, Vec<Reading>) {
    let mut c = GaitController::new(rule, 0.0).unwrap();
    let mut envelope = c.envelope();
    let mut p = Plant {
        mean: 0.0,
        time: 0.0,
        energy: 0.0,
        distance: 0.0,
    };
    let dt = 1e-3;
    let mut switches = Vec::new();
    let mut readings = Vec::new();
    let speed = |p: &Plant, a: f64| p.mean + 0.2 * a * (TAU * p.time / PERIOD).sin();
    let first = Reading {
        time: 0.0,
        speed: 0.0,
        energy: 0.0,
        distance: 0.0,
    };
    c.update(first).unwrap();
    readings.push(first);
    while p.time < end && !c.done() {
        let a0 = envelope.value(p.time);
        let u0 = speed(&p, a0);
        p.mean += dt * (a0 * 4.0 - p.mean) / 0.2;
        p.time += dt;
        let a1 = envelope.value(p.time);
        let u1 = speed(&p, a1);
        p.energy += 0.5 * dt * (a0 + a1);
        p.distance += 0.5 * dt * (u0 + u1);
        let r = Reading {
            time: p.time,
            speed: u1,
            energy: p.energy,
            distance: p.distance,
        };
        readings.push(r);
        let before = c.estimate();
        if let Some(e) = c.update(r).unwrap() {
            envelope = e;
            switches.push((p.time, c.phase(), [before, c.estimate()]));
        }
    }
    (c, switches, readings)
}

#[test]
fn switches_happen_where_the_estimate_crosses_the_thresholds_and_alternate() {
    let (c, switches, _) = closed_loop(rule(SpeedEstimate::PeriodMean), 10.0);
    assert!(c.done());
    // First burst → coast, then (coast → burst, burst → coast) per bout; the restart that ends the
    // last bout ends the gait and switches nothing.
    assert_eq!(switches.len(), 1 + 2 * 3, "{switches:?}");
    for pair in switches.windows(2) {
        let kinds = [&pair[0], &pair[1]].map(|(_, p, _)| matches!(p, Phase::Burst { .. }));
        assert_ne!(kinds[0], kinds[1], "{switches:?}");
        assert!(pair[1].0 > pair[0].0);
    }
    // Each switch is on the first reading whose estimate is past its threshold.
    for (t, phase, [before, at]) in &switches {
        match phase {
            Phase::Coast { .. } => assert!(*before < 3.0 && *at >= 3.0, "{t}: {before} → {at}"),
            Phase::Burst { .. } => assert!(*before > 2.0 && *at <= 2.0, "{t}: {before} → {at}"),
        }
    }
    for b in c.bouts() {
        // The estimate goes on past the thresholds while the envelope ramps and the estimate lags.
        assert!(
            b.estimate_range[0] > 3.0 && b.estimate_range[1] < 2.0,
            "{b:?}"
        );
        assert!(b.burst_time() >= 0.05 && b.coast_time() >= 0.05);
        // The instantaneous speed wobbles beyond the estimate.
        assert!(b.speed_range[0] > b.estimate_range[0]);
        // Energy is spent while the envelope is up: in the coast only during the straightening,
        // ∫ (1 − P) over the ramp = ramp / 2.
        assert!((b.coast_energy - 0.025).abs() < 1e-6, "{}", b.coast_energy);
        // Over the burst: its length less the half ramps of the rise and the fall; with the
        // straightening's half ramp, the bout's energy is the burst's length.
        let expected = b.burst_time();
        assert!(
            (b.energy - expected).abs() < 1e-6,
            "{} vs {expected}",
            b.energy
        );
        assert!(
            b.mean_speed() > 2.0 && b.mean_speed() < 3.2,
            "{}",
            b.mean_speed()
        );
    }
}

#[test]
fn the_switches_are_causal_a_different_future_does_not_move_them() {
    let (_, switches, readings) = closed_loop(rule(SpeedEstimate::PeriodMean), 10.0);
    let (t_switch, _, _) = switches[0];
    // Replay the same past, then a different future: the first switch lands on the same reading.
    let mut c = GaitController::new(rule(SpeedEstimate::PeriodMean), 0.0).unwrap();
    let mut first = None;
    for r in &readings {
        let mut r = *r;
        if r.time > t_switch + 1e-9 {
            r.speed = 100.0;
        }
        if c.update(r).unwrap().is_some() && first.is_none() {
            first = Some(r.time);
        }
    }
    assert_eq!(first, Some(t_switch));
}

#[test]
fn no_chatter_when_the_speed_wobbles_around_a_threshold() {
    // A speed that settles just above U_U with a ±0.3 m/s wobble each beat: the raw speed crosses
    // U_U twice per beat; the period mean crosses once.
    let mut c = GaitController::new(rule(SpeedEstimate::PeriodMean), 0.0).unwrap();
    let mut switches = 0;
    for k in 0..=3000 {
        let t = k as f64 * 1e-3;
        let u = 3.1 * (1.0 - (-t / 0.1).exp()) + 0.3 * (TAU * t / PERIOD).sin();
        let r = Reading {
            time: t,
            speed: u,
            energy: 0.0,
            distance: 0.0,
        };
        if c.update(r).unwrap().is_some() {
            switches += 1;
        }
    }
    // One switch into the coast; the estimate stays above U_L, so no restart follows.
    assert_eq!(switches, 1);
    assert!(matches!(c.phase(), Phase::Coast { .. }));
}

#[test]
fn bouts_stop_when_they_repeat() {
    let mut r = rule(SpeedEstimate::PeriodMean);
    r.bouts = 50;
    r.repeat_tolerance = Some(0.005);
    let (c, _, _) = closed_loop(r, 60.0);
    assert!(c.done());
    let n = c.bouts().len();
    assert!((2..50).contains(&n), "{n}");
    let [.., a, b] = c.bouts() else {
        unreachable!()
    };
    assert!(((b.mean_speed() - a.mean_speed()) / b.mean_speed()).abs() < 0.005);
}

#[test]
fn the_low_pass_estimate_also_closes_the_loop() {
    let (c, _, _) = closed_loop(rule(SpeedEstimate::LowPass { tau: PERIOD }), 10.0);
    assert!(c.done());
    assert_eq!(c.bouts().len(), 3);
}

#[test]
fn the_envelope_follows_the_phase_and_stays_continuous() {
    let (_, switches, _) = closed_loop(rule(SpeedEstimate::PeriodMean), 10.0);
    let (t_coast, phase, _) = switches[0];
    let Phase::Coast { burst_start, start } = phase else {
        panic!("{phase:?}")
    };
    assert_eq!((burst_start, start), (0.0, t_coast));
    let e = Envelope::Burst {
        start: 0.0,
        stop: t_coast,
        ramp: 0.05,
    };
    let before = Envelope::Burst {
        start: 0.0,
        stop: f64::INFINITY,
        ramp: 0.05,
    };
    // At the switch the body's shape and rates are unchanged.
    assert_eq!(e.value(t_coast), before.value(t_coast));
    assert_eq!(e.rate(t_coast), before.rate(t_coast));
    assert_eq!(e.value(t_coast + 0.05), 0.0);
}

#[test]
fn a_threshold_above_the_terminal_speed_is_an_error_naming_it() {
    // The plant levels off at U_T = 4 m/s; U_U = 4.5 is never reached.
    let mut r = rule(SpeedEstimate::PeriodMean);
    r.upper = 4.5;
    let mut c = GaitController::new(r, 0.0).unwrap();
    let mut u = 0.0;
    let mut error = None;
    for k in 0..=20_000 {
        let t = k as f64 * 1e-3;
        u += 1e-3 * (4.0 - u) / 0.2;
        let reading = Reading {
            time: t,
            speed: u,
            energy: 0.0,
            distance: 0.0,
        };
        if let Err(e) = c.update(reading) {
            error = Some((t, e.to_string()));
            break;
        }
    }
    let (t, message) = error.expect("the stalled burst is refused");
    assert!(message.starts_with("gait.upper: 4.5"), "{message}");
    // Levelled off: within 0.5 % per beat of U_T = 4, i.e. after several time constants, not before.
    assert!(t > 0.5 && t < 3.0, "{t}");
}
