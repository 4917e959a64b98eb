//! Refined boxes that move (`Simulation::regrid`): a uniform stream stays uniform, a regrid keeps
//! the field divergence-free and leaves the parent levels as they were, and the Taylor–Green
//! vortex on a box that travels across the flow converges at second order, its regrids adding
//! less than half the error of the box held still.

use super::composite_flow::{composite_error, flow, taylor_green};
use flow::Grid;
use flow::refine::Hierarchy;
use std::f64::consts::PI;

/// Three levels on `n` base cells of `[0, 2π]^D`, each box a quarter of the base's cells per
/// direction: level 1 `shift[0]` base cells beyond cell `n/8` along every direction, level 2
/// `shift[1]` of level 1's cells beyond its second.
fn shifted<const D: usize>(n: usize, shift: [[usize; D]; 2]) -> Hierarchy<D> {
    let base = Grid::<D>::new([n; D], 2.0 * PI / n as f64, [0.0; D]).unwrap();
    let size = n / 4;
    let one = std::array::from_fn(|d| n / 8 + shift[0][d]);
    let two = std::array::from_fn(|d| 2 + shift[1][d]);
    let boxes = [one, two].map(|lo: [usize; D]| (lo, lo.map(|c| c + size)));
    Hierarchy::new(base, &boxes).unwrap()
}

fn largest(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(0.0, f64::max)
}

#[test]
fn a_uniform_stream_through_moving_boxes_stays_uniform_to_round_off() {
    fn check<const D: usize>() {
        let stream = |a: usize| 1.0 / (a + 1) as f64;
        let mut f = flow(shifted::<D>(24, [[0; D]; 2]), 0.05);
        f.set_velocity(|a, _| stream(a));
        for k in 0..8 {
            f.step().unwrap();
            let s = |d: usize| (k + d) % 3;
            f.regrid(shifted::<D>(
                24,
                [std::array::from_fn(|d| 4 * s(d)), std::array::from_fn(s)],
            ))
            .unwrap();
        }
        let worst = largest((0..3).flat_map(|l| {
            let u = f.level_velocity(l);
            (0..D).map(move |a| largest(u[a].iter().map(|v| (v - stream(a)).abs())))
        }));
        assert!(worst < 1e-12, "{D}D: {worst:e}");
    }
    check::<2>();
    check::<3>();
}

fn abc(a: usize, x: [f64; 3]) -> f64 {
    match a {
        0 => x[2].sin() + x[1].cos(),
        1 => x[0].sin() + x[2].cos(),
        _ => x[1].sin() + x[0].cos(),
    }
}

#[test]
fn a_regrid_keeps_the_field_divergence_free_and_the_parent_levels_unchanged() {
    fn check<const D: usize>(n: usize, field: impl Fn(usize, [f64; D]) -> f64 + Sync) {
        let mut f = flow(shifted::<D>(n, [[0; D]; 2]), 0.1);
        f.set_velocity(field);
        f.project_velocity().unwrap();
        f.step().unwrap();
        let before = f.max_divergence();
        let base = f.level_velocity(0).clone();
        // Overlapping moves, then one that leaves the old boxes behind entirely.
        for (one, two) in [
            ([1, 0, 2], [0, 1, 2]),
            ([3, 2, 1], [2, 2, 0]),
            ([12, 9, 10], [1, 0, 2]),
        ] {
            let pick = |s: [usize; 3]| std::array::from_fn(|d| s[d]);
            f.regrid(shifted::<D>(n, [pick(one), pick(two)])).unwrap();
            let div = f.max_divergence();
            assert!(
                div <= 2.0 * before,
                "{D}D, {one:?}: divergence {div:e} (before {before:e})"
            );
            // The base level keeps its field (to round-off under the boxes, where it is the
            // restriction of the fine faces).
            for (a, (now, was)) in f.level_velocity(0).iter().zip(&base).enumerate() {
                let worst = largest(now.iter().zip(was).map(|(x, y)| (x - y).abs()));
                assert!(worst < 1e-14, "{D}D, {one:?}, component {a}: {worst:e}");
            }
        }
    }
    check::<2>(32, taylor_green(0.1, 0.0));
    check::<3>(24, abc);
}

/// One box of half the base's cells per direction, `shift` base cells beyond cell `n/8`.
fn travelling(n: usize, shift: [usize; 2]) -> Hierarchy<2> {
    let base = Grid::<2>::new([n; 2], 2.0 * PI / n as f64, [0.0; 2]).unwrap();
    let lo = shift.map(|s| n / 8 + s);
    Hierarchy::new(base, &[(lo, lo.map(|c| c + n / 2))]).unwrap()
}

/// Where the Taylor–Green vortex of `taylor_green_error` is solved.
#[derive(Clone, Copy, PartialEq)]
enum Boxes {
    /// A box that travels `n/8` base cells along x and `n/16` along y at a steady pace (a regrid
    /// whenever it has moved one base cell).
    Travelling,
    /// The same box, held where it starts.
    Fixed,
    /// The base grid alone.
    None,
}

/// The relative L2 error of the composite faces at t = 0.25 of the Taylor–Green vortex at ν = 0.1
/// on `n` base cells with `boxes`, and the number of regrids.
fn taylor_green_error(n: usize, boxes: Boxes) -> (f64, usize) {
    let (nu, t_end) = (0.1, 0.25);
    let h = if boxes == Boxes::None {
        Hierarchy::new(
            Grid::<2>::new([n; 2], 2.0 * PI / n as f64, [0.0; 2]).unwrap(),
            &[],
        )
        .unwrap()
    } else {
        travelling(n, [0, 0])
    };
    let mut f = flow(h, nu);
    f.set_velocity(taylor_green(nu, 0.0));
    let mut regrids = 0;
    while f.time() < t_end - 1e-12 {
        let left = t_end - f.time();
        if f.next_step() > left {
            f.set_next_step(left);
        }
        f.step().unwrap();
        if boxes == Boxes::Travelling {
            let along = (f.time() / t_end * (n / 8) as f64 + 1e-9).floor() as usize;
            let next = travelling(n, [along, along / 2]);
            if &next != f.hierarchy() {
                f.regrid(next).unwrap();
                regrids += 1;
            }
        }
    }
    (composite_error(&f, taylor_green(nu, t_end)), regrids)
}

#[test]
fn the_taylor_green_vortex_on_a_travelling_box_converges_at_second_order() {
    let mut errors = Vec::new();
    for n in [32, 64, 128] {
        let (travelling, regrids) = taylor_green_error(n, Boxes::Travelling);
        let (fixed, _) = taylor_green_error(n, Boxes::Fixed);
        let (base, _) = taylor_green_error(n, Boxes::None);
        println!(
            "n {n}: travelling box {travelling:.3e} ({regrids} regrids), fixed box {fixed:.3e}, base only {base:.3e}"
        );
        assert!(regrids >= n / 8, "n {n}: {regrids} regrids");
        // The regrids' prolongation adds error of the fixed interface's order, less than half.
        assert!(
            travelling <= 1.5 * fixed,
            "n {n}: {travelling:e} against {fixed:e}"
        );
        errors.push(travelling);
    }
    let orders: Vec<f64> = errors.windows(2).map(|w| f64::log2(w[0] / w[1])).collect();
    println!("orders {orders:.3?}");
    assert!(orders.iter().all(|&o| o >= 1.9), "{orders:?}");
}

#[test]
fn a_regrid_onto_another_base_or_level_count_is_refused_and_changes_nothing() {
    let mut f = flow(shifted::<2>(32, [[0; 2]; 2]), 0.1);
    f.set_velocity(taylor_green(0.1, 0.0));
    let before = f.hierarchy().clone();
    let base = before.grid(0).clone();
    let fewer = Hierarchy::new(base.clone(), &[([8, 8], [16, 16])]).unwrap();
    let other = Grid::<2>::new([32, 32], 0.1, [0.0; 2]).unwrap();
    for h in [
        fewer,
        Hierarchy::new(other, &[([4, 4], [12, 12]); 2]).unwrap(),
    ] {
        let e = f.regrid(h).unwrap_err();
        assert!(e.to_string().starts_with("refinement:"), "{e}");
        assert_eq!(f.hierarchy(), &before);
    }
}
