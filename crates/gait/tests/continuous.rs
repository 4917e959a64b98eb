//! The continuous optimum (Eq. 12) against an independent search along the other coordinate: for amplitudes
//! across the range, the frequency with U_T = target is found by bisection and its cost compared.

use gait::continuous::ContinuousSearch;
use gait::{SearchSpace, surrogate};

#[test]
fn no_kinematics_at_the_target_speed_is_cheaper_than_the_continuous_optimum() {
    let db = surrogate::paper().expect("the surrogate builds");
    let space = SearchSpace::paper(&db).expect("overlapping ranges");
    let search = ContinuousSearch::new(&db, &space).expect("slices");
    let l = db.fish().length_m;
    let weight = db.fish().mass * gait::assembly::GRAVITY;
    for speed in [1.0, 2.0, 3.0, 4.0, 5.0] {
        let target = speed * l;
        let best = search.optimize(target).expect("reachable");
        let at = db.burst(best.frequency, best.amplitude).expect("inside");
        assert!(
            (at.terminal_velocity / target - 1.0).abs() < 1e-9,
            "{speed} L/s: U_T off target"
        );
        let mut compared = 0;
        for k in 0..=60 {
            let a = space.amplitude.0 + (space.amplitude.1 - space.amplitude.0) * k as f64 / 60.0;
            let excess = |f: f64| {
                db.burst(f, a)
                    .map(|b| b.terminal_velocity - target)
                    .unwrap_or(f64::NAN)
            };
            let (mut lo, mut hi) = space.frequency;
            if !(excess(lo) < 0.0 && excess(hi) > 0.0) {
                continue;
            }
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if excess(mid) < 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let b = db.burst(hi, a).expect("inside");
            let cot = b.terminal_power / (weight * b.terminal_velocity);
            assert!(
                cot >= best.cot * (1.0 - 1e-9),
                "{speed} L/s: A = {a} costs {cot} < optimum {}",
                best.cot
            );
            compared += 1;
        }
        assert!(
            compared > 5,
            "{speed} L/s: only {compared} amplitudes reach the target"
        );
    }
}
