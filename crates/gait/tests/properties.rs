//! Properties of assembled gaits on the `paper` surrogate, over random kinematics and bounds.

use gait::{Coast, Database, assemble_trimmed, surrogate};
use proptest::prelude::*;
use std::sync::OnceLock;

fn db() -> &'static Database {
    static DB: OnceLock<Database> = OnceLock::new();
    DB.get_or_init(|| surrogate::paper().expect("the surrogate builds"))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn mean_speed_lies_between_the_bounds_and_rises_with_the_lower_bound(
        f in 2.0f64..18.0,
        a in 0.04f64..0.38,
        top in 0.05f64..0.999,
        bottom in 0.01f64..0.98,
        lift in 0.01f64..0.99,
    ) {
        let db = db();
        let burst = db.burst(f, a).expect("inside the grid");
        let coast_min = db.coast().velocity_range().0;
        let upper = top * burst.terminal_velocity;
        let lower = coast_min + bottom * (upper - coast_min);
        prop_assume!(lower > coast_min && lower < upper);
        let m = db.fish().mass;
        let g = assemble_trimmed(&burst, db.coast(), upper, lower, m).expect("bounds on both curves");
        prop_assert!(g.mean_speed >= lower && g.mean_speed <= upper, "{} not in [{lower}, {upper}]", g.mean_speed);
        prop_assert!(g.cot > 0.0 && g.cot.is_finite());
        let raised = lower + lift * (upper - lower);
        prop_assume!(raised > lower * (1.0 + 1e-9));
        let h = assemble_trimmed(&burst, db.coast(), upper, raised, m).expect("bounds on both curves");
        prop_assert!(h.mean_speed > g.mean_speed, "{} !> {}", h.mean_speed, g.mean_speed);
    }
}
