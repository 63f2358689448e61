//! The planner's partial evaluations say what the full ones say, bit for bit:
//! `solve_cu` is `solve`'s CU (position, velocity, acceleration) in every
//! model, and `Segment::eval_axis_upto` is one axis of `Segment::eval_upto`
//! for every kind of segment, every order asked and every time (the ends and
//! outside the segment too). The planner uses them where only that part is
//! read, so plans are bit-identical to full evaluations.
#![allow(clippy::unwrap_used)]

use acroboter::inputs::Scene;
use acroboter::planning::{solve, solve_cu, Derivs, Model, ModelParams, Segment, NDERIV};
use proptest::prelude::*;

const MODELS: [Model; 4] = [Model::Single, Model::Double, Model::Planar, Model::Spatial];

fn bits2(v: [f64; 2]) -> [u64; 2] {
    v.map(f64::to_bits)
}

/// SU derivatives from the strategy's values: a position in the room, then
/// derivatives scaled down by order (orders up to 8).
fn derivs(pos: [f64; 3], rest: &[f64]) -> Derivs {
    let mut d = [[0.0; NDERIV]; 3];
    for axis in 0..3 {
        d[axis][0] = pos[axis];
        for n in 1..NDERIV {
            d[axis][n] = rest[axis * (NDERIV - 1) + n - 1] * 3f64.powi(-(n as i32) + 1);
        }
    }
    d
}

proptest! {
    // Seeded, so CI runs the same cases every time.
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(256),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// In every model, `solve_cu` is `solve`'s CU, bit for bit (NaN where it is NaN).
    #[test]
    fn solve_cu_is_the_cu_that_solve_gives(
        pos in (0.2f64..3.4, 0.2f64..4.0, -1.6f64..-0.5),
        rest in prop::collection::vec(-4.0f64..4.0, 3 * (NDERIV - 1)),
        t in 0.0f64..20.0,
    ) {
        let p = ModelParams::from_scene(&Scene::prototype());
        let d = derivs([pos.0, pos.1, pos.2], &rest);
        for model in MODELS {
            let full = solve(model, &p, t, &d);
            let [cu, vel, acc] = solve_cu(model, &p, &d);
            prop_assert_eq!(bits2(cu), bits2(full.cu_m), "{:?} position", model);
            prop_assert_eq!(bits2(vel), bits2(full.cu_vel_mps), "{:?} velocity", model);
            prop_assert_eq!(bits2(acc), bits2(full.cu_acc_mps2), "{:?} acceleration", model);
        }
    }

    /// Every kind of segment: one axis of `eval_upto` is `eval_axis_upto`, for
    /// every order asked, at times inside, at the ends and outside.
    #[test]
    fn eval_axis_upto_is_one_axis_of_eval_upto(
        a in (0.2f64..3.4, 0.2f64..4.0, -1.6f64..-0.5),
        b in (0.2f64..3.4, 0.2f64..4.0, -1.6f64..-0.5),
        t0 in 0.0f64..5.0,
        duration in 0.05f64..30.0,
        k in 1usize..=7,
        state in prop::collection::vec(-2.0f64..2.0, 3 * (NDERIV - 1)),
        u in -0.2f64..1.2,
    ) {
        let (a, b) = ([a.0, a.1, a.2], [b.0, b.1, b.2]);
        let from = derivs(a, &state);
        let segments = [
            Segment::rest_to_rest(t0, duration, a, b, k).unwrap(),
            Segment::paper_fit(t0, duration, a, b),
            Segment::from_state(t0, duration, &from, b, k).unwrap(),
            Segment::dwell(t0, duration, a),
        ];
        for seg in &segments {
            for t in [t0 + u * duration, t0, t0 + duration] {
                for max_order in 0..NDERIV + 2 {
                    let all = seg.eval_upto(t, max_order);
                    for axis in 0..3 {
                        let one = seg.eval_axis_upto(t, axis, max_order);
                        prop_assert_eq!(
                            one.map(f64::to_bits),
                            all[axis].map(f64::to_bits),
                            "{:?} axis {} order {} at t = {}", seg.kind, axis, max_order, t
                        );
                    }
                }
            }
        }
    }
}
