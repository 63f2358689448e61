//! The inverse models: each plan satisfies its model's own equations of motion
//! and constraints (paper eq. 1–3, 8–10, the spatial force and moment balance) to
//! 1e-9 at every sample; its derivatives agree with finite differences of its
//! positions; and the paper's rectangle reproduces DESIGN.md's check figures.
#![allow(clippy::needless_range_loop)]

use crate::common;
use acroboter::inputs::MovePath;
use acroboter::inputs::Scene;
use acroboter::planning::{plan, PlanOptions};
use acroboter::planning::{solve, Model, ModelParams, Sample};
use common::*;

const G: f64 = 9.81;

/// The SU's acceleration from the plan's own path at the sample time.
fn su_acc(plan: &acroboter::planning::Plan, t: f64) -> [f64; 3] {
    let d = plan.path.eval(t);
    [d[0][2], d[1][2], d[2][2]]
}

#[test]
fn at_rest_the_cu_is_above_the_su_and_the_cable_hangs_straight() {
    let scene = Scene::prototype();
    let p = ModelParams::from_scene(&scene);
    let mut d = [[0.0; 9]; 3];
    d[0][0] = 1.3;
    d[1][0] = 2.1;
    d[2][0] = -0.9;
    for model in [Model::Single, Model::Double, Model::Planar, Model::Spatial] {
        let s = solve(model, &p, 0.0, &d);
        assert!(
            (s.cu_m[0] - 1.3).abs() < 1e-15 && (s.cu_m[1] - 2.1).abs() < 1e-15,
            "{model}"
        );
        let expect_len = match model {
            Model::Single => 0.9,
            Model::Double => 0.9 - 0.5,
            _ => 0.9 - 0.1 - 0.5,
        };
        assert!(
            (s.mc_length_m - expect_len).abs() < 1e-15,
            "{model}: {}",
            s.mc_length_m
        );
        assert_eq!(s.swing_rad(), 0.0);
        assert_eq!(s.mc_swing_rad(), 0.0);
        let weight = match model {
            Model::Single => 2.8 * G,
            _ => 3.1 * G,
        };
        assert!((s.mc_tension_n - weight).abs() < 1e-12, "{model}");
        if model == Model::Spatial {
            let sum: f64 = s.oc_tension_n.iter().sum();
            // three symmetric cables carry the weight between them
            assert!(s
                .oc_tension_n
                .iter()
                .all(|t| (t - s.oc_tension_n[0]).abs() < 1e-9));
            let cos = 0.5 / s.oc_length_m[0];
            assert!((sum * cos - 2.8 * G).abs() < 1e-9);
        }
    }
}

#[test]
fn single_satisfies_eq_1_to_3_at_every_sample() {
    let plan = rectangle_plan(Model::Single, 4, 1000.0);
    let m = 2.8;
    for s in &plan.samples {
        let a = su_acc(&plan, s.t_s);
        let [x, y, z] = s.su_m;
        let lambda = s.mc_tension_n / s.mc_length_m;
        // eq. (2)
        assert!(
            (m * a[0] - lambda * (s.cu_m[0] - x)).abs() < 1e-9,
            "eq 2x at t={}",
            s.t_s
        );
        assert!(
            (m * a[1] - lambda * (s.cu_m[1] - y)).abs() < 1e-9,
            "eq 2y at t={}",
            s.t_s
        );
        assert!(
            (m * a[2] + lambda * z + m * G).abs() < 1e-9,
            "eq 2z at t={}",
            s.t_s
        );
        // eq. (3)
        let c = (s.cu_m[0] - x).powi(2) + (s.cu_m[1] - y).powi(2) + z * z - s.mc_length_m.powi(2);
        assert!(c.abs() < 1e-9, "eq 3 at t={}: {c}", s.t_s);
        // eq. (1): the force on the CU is λ (r − r_CU), opposite to the applied F
        assert!((s.mc_force_on_cu_n[0] + lambda * (s.cu_m[0] - x)).abs() < 1e-9);
        assert!((s.mc_force_on_cu_n[1] + lambda * (s.cu_m[1] - y)).abs() < 1e-9);
    }
}

#[test]
fn double_satisfies_its_equations_at_every_sample() {
    let plan = rectangle_plan(Model::Double, 6, 1000.0);
    let (m_su, m_cc, h) = (2.8, 0.3, 0.5);
    for s in &plan.samples {
        let a = su_acc(&plan, s.t_s);
        let ag = [a[0], a[1], a[2] + G];
        let r = s.su_m;
        let cc = s.cc_m;
        let cu = [s.cu_m[0], s.cu_m[1], 0.0];
        // the CC at elevation h
        assert!((cc[2] - r[2] - h).abs() < 1e-12);
        // the link carries the SU: m_SU (r̈ + g ẑ) along CC − r, with the reported tension
        let link = sub3(cc, r);
        assert!((norm3(link) - s.link_length_m).abs() < 1e-12);
        let cr = cross3(link, ag);
        assert!(norm3(cr) < 1e-9, "link not along the load at t={}", s.t_s);
        assert!(s
            .link_tension_n
            .is_some_and(|l| (l - m_su * norm3(ag)).abs() < 1e-9));
        // CC's own motion: m_CC (r̈_CC + g ẑ) = F_C − m_SU (r̈ + g ẑ)
        let f_c = [
            -s.mc_force_on_cu_n[0],
            -s.mc_force_on_cu_n[1],
            -s.mc_force_on_cu_n[2],
        ];
        for k in 0..3 {
            let lhs = m_cc * (s.cc_acc_mps2[k] + if k == 2 { G } else { 0.0 });
            assert!(
                (lhs - (f_c[k] - m_su * ag[k])).abs() < 1e-9,
                "CC balance axis {k} at t={}",
                s.t_s
            );
        }
        // the MC runs from the CC to the CU along F_C, with the reported length and tension
        let mc = sub3(cu, cc);
        assert!(
            norm3(cross3(mc, f_c)) < 1e-9,
            "MC not along F_C at t={}",
            s.t_s
        );
        assert!((norm3(mc) - s.mc_length_m).abs() < 1e-12);
        assert!((norm3(f_c) - s.mc_tension_n).abs() < 1e-9);
    }
}

/// A path in the rod's vertical plane (y constant), for the planar model.
fn planar_path() -> MovePath {
    MovePath::from_ron_str(
        "MovePath(start: (0.0, 1.0, -0.9), waypoints: [
            (position_m: (0.6, 1.0, -0.7), duration: Seconds(3.0)),
            (position_m: (0.1, 1.0, -1.1), duration: Seconds(3.2), dwell_s: 0.5),
            (position_m: (1.2, 1.0, -0.8), duration: Seconds(3.5)),
        ])",
        "planar.ron",
    )
    .expect("the planar path parses")
}

#[test]
fn planar_satisfies_eq_8_to_10_at_every_sample() {
    let scene = Scene::prototype();
    let mut opts = PlanOptions::new(Model::Planar);
    opts.rate_hz = Some(500.0);
    let plan = plan(&scene, &planar_path(), &opts).unwrap();
    assert!(plan.feasible(), "{:?}", plan.violations);
    let (m, a_m, b_m, c_m, h) = (2.8, 0.2, 0.2, 0.1, 0.5);
    for s in &plan.samples {
        let acc = su_acc(&plan, s.t_s);
        let xi = s.cc_m[0] - (s.su_m[0] - a_m);
        // eq. (10)
        let cos1 = xi / (xi * xi + h * h).sqrt();
        let cos2 = (a_m + b_m - xi) / ((a_m + b_m - xi).powi(2) + h * h).sqrt();
        let (sin1, sin2) = ((1.0 - cos1 * cos1).sqrt(), (1.0 - cos2 * cos2).sqrt());
        let (f1, f2) = (s.oc_tension_n[0], s.oc_tension_n[1]);
        // eq. (8)
        assert!(
            (m * acc[0] - (f1 * cos1 - f2 * cos2)).abs() < 1e-9,
            "eq 8x at t={}",
            s.t_s
        );
        assert!(
            (m * acc[2] - (f1 * sin1 + f2 * sin2 - m * G)).abs() < 1e-9,
            "eq 8z at t={}",
            s.t_s
        );
        // eq. (9)
        let moment = -f1 * (a_m * sin1 + c_m * cos1) + f2 * (b_m * sin2 + c_m * cos2);
        assert!(moment.abs() < 1e-9, "eq 9 at t={}: {moment}", s.t_s);
        // eq. (11), with ẍ for the printed ẋ
        let w = acc[2] + G;
        let xi_11 = ((c_m + h) * acc[0] + a_m * w) / w;
        assert!(
            (xi - xi_11).abs() < 1e-9,
            "eq 11 at t={}: {xi} vs {xi_11}",
            s.t_s
        );
        // cable lengths
        assert!((s.oc_length_m[0] - (xi * xi + h * h).sqrt()).abs() < 1e-12);
        assert!(s.planar_residual_n.is_some_and(|r| r.abs() < 1e-9));
    }
}

#[test]
fn spatial_satisfies_force_and_moment_balance_at_every_sample() {
    let plan = rectangle_plan(Model::Spatial, 6, 1000.0);
    let scene = Scene::prototype();
    let att = scene.attachments_in_su_m();
    let m = 2.8;
    for s in &plan.samples {
        let acc = su_acc(&plan, s.t_s);
        let load = [m * acc[0], m * acc[1], m * (acc[2] + G)];
        let mut force = [0.0; 3];
        let mut moment = [0.0; 3];
        for k in 0..3 {
            let p = [
                s.su_m[0] + att[k][0],
                s.su_m[1] + att[k][1],
                s.su_m[2] + att[k][2],
            ];
            let v = sub3(s.cc_m, p);
            let len = norm3(v);
            assert!((len - s.oc_length_m[k]).abs() < 1e-12);
            let f = [
                v[0] / len * s.oc_tension_n[k],
                v[1] / len * s.oc_tension_n[k],
                v[2] / len * s.oc_tension_n[k],
            ];
            let mk = cross3(att[k], f);
            for a in 0..3 {
                force[a] += f[a];
                moment[a] += mk[a];
            }
        }
        for a in 0..3 {
            assert!(
                (force[a] - load[a]).abs() < 1e-9,
                "force axis {a} at t={}",
                s.t_s
            );
            assert!(
                moment[a].abs() < 1e-9,
                "moment axis {a} at t={}: {}",
                s.t_s,
                moment[a]
            );
        }
        // CC at c + h above the centre of mass, on the load line
        assert!((s.cc_m[2] - s.su_m[2] - 0.6).abs() < 1e-12);
        assert!(norm3(cross3(sub3(s.cc_m, s.su_m), load)) < 1e-9);
        assert!(s.oc_tension_n.iter().all(|&t| t > 1.0));
    }
}

/// Central difference of a sample field over the plan's samples.
/// Samples next to a join (every 2 s here) are skipped: there the rate is continuous
/// but its own derivative is not, which a central difference cannot resolve.
fn check_rates(
    samples: &[Sample],
    dt: f64,
    pos: impl Fn(&Sample) -> f64,
    rate: impl Fn(&Sample) -> f64,
    tol: f64,
    what: &str,
) {
    for i in 1..samples.len() - 1 {
        let phase = samples[i].t_s % 2.0;
        if !(2.5 * dt..=2.0 - 2.5 * dt).contains(&phase) {
            continue;
        }
        let fd = (pos(&samples[i + 1]) - pos(&samples[i - 1])) / (2.0 * dt);
        let exact = rate(&samples[i]);
        assert!(
            (fd - exact).abs() < tol,
            "{what} at t={}: analytic {exact}, finite difference {fd}",
            samples[i].t_s
        );
    }
}

#[test]
fn analytic_rates_agree_with_finite_differences_of_positions() {
    for (model, k) in [(Model::Single, 4), (Model::Double, 6), (Model::Spatial, 6)] {
        let plan = rectangle_plan(model, k, 1000.0);
        let s = &plan.samples;
        let dt = 1e-3;
        type Of = fn(&Sample) -> f64;
        let cases: [(Of, Of, f64, &str); 5] = [
            (|s| s.cu_m[0], |s| s.cu_vel_mps[0], 2e-5, "cu_vx"),
            (|s| s.cu_m[1], |s| s.cu_vel_mps[1], 2e-5, "cu_vy"),
            (|s| s.cu_vel_mps[0], |s| s.cu_acc_mps2[0], 2e-4, "cu_ax"),
            (|s| s.cu_vel_mps[1], |s| s.cu_acc_mps2[1], 2e-4, "cu_ay"),
            (|s| s.mc_length_m, |s| s.mc_rate_mps, 2e-5, "mc_rate"),
        ];
        for (pos, rate, tol, what) in cases {
            check_rates(s, dt, pos, rate, tol, what);
        }
        if model != Model::Single {
            // CC acceleration against a second difference of CC position
            for i in 1..s.len() - 1 {
                let fd = (s[i + 1].cc_m[0] - 2.0 * s[i].cc_m[0] + s[i - 1].cc_m[0]) / (dt * dt);
                assert!(
                    (fd - s[i].cc_acc_mps2[0]).abs() < 1e-3,
                    "cc_ax at t={}",
                    s[i].t_s
                );
            }
        }
    }
}

#[test]
fn rectangle_reproduces_design_figures() {
    let single = rectangle_plan(Model::Single, 4, 1000.0);
    let double = rectangle_plan(Model::Double, 4, 1000.0);
    let st = &single.stats;
    let within = |v: f64, lo: f64, hi: f64, what: &str| {
        assert!(v >= lo && v <= hi, "{what} = {v}, expected {lo} … {hi}")
    };
    within(st.max_cu_lead_m * 1e3, 74.55, 74.65, "CU lead (mm)");
    within(
        st.max_swing_rad.to_degrees(),
        5.625,
        5.635,
        "largest swing (deg)",
    );
    within(st.max_cu_speed_mps, 0.2845, 0.2855, "single CU speed (m/s)");
    within(
        st.max_cu_accel_mps2,
        1.0165,
        1.0175,
        "single CU accel (m/s²)",
    );
    within(st.mc_length_min_m, 0.6895, 0.6905, "single MC min");
    within(st.mc_length_max_m, 0.8215, 0.8225, "single MC max");
    within(st.mc_tension_min_n, 26.65, 26.75, "single tension min");
    within(st.mc_tension_max_n, 28.35, 28.45, "single tension max");
    let dt = &double.stats;
    within(dt.mc_length_min_m, 0.1895, 0.1905, "double MC min");
    within(dt.mc_length_max_m, 0.3205, 0.3215, "double MC max");
    within(
        dt.mc_tension_min_n,
        29.55,
        29.65,
        "double upper tension min",
    );
    within(
        dt.mc_tension_max_n,
        31.45,
        31.55,
        "double upper tension max",
    );
    let link_max = double
        .samples
        .iter()
        .map(|s| s.link_length_m)
        .fold(0.0, f64::max);
    let link_min = double
        .samples
        .iter()
        .map(|s| s.link_length_m)
        .fold(1.0, f64::min);
    within(link_min, 0.4999, 0.5001, "CC–SU min");
    within(link_max, 0.5015, 0.5025, "CC–SU max");
    let diff = single
        .samples
        .iter()
        .zip(&double.samples)
        .map(|(a, b)| (a.cu_m[0] - b.cu_m[0]).hypot(a.cu_m[1] - b.cu_m[1]))
        .fold(0.0, f64::max);
    within(diff * 1e3, 2.155, 2.165, "single vs double CU (mm)");
}

#[test]
fn double_cu_velocity_jumps_at_corners_with_k4_and_not_with_k6() {
    let k4 = rectangle_plan(Model::Double, 4, 1000.0);
    let corners: Vec<_> = k4
        .joins
        .iter()
        .map(|j| j.cu_velocity_jump_mps * 1e3)
        .collect();
    assert_eq!(corners.len(), 5, "start, three corners, end");
    for v in &corners {
        assert!(
            (22.5..=38.1).contains(v),
            "k = 4 corner velocity jumps (mm/s): {corners:?}"
        );
    }
    assert!(!k4.warnings().is_empty());
    let k6 = rectangle_plan(Model::Double, 6, 1000.0);
    for j in &k6.joins {
        assert!(
            j.cu_velocity_jump_mps < 1e-9 && j.cu_accel_jump_mps2 < 1e-9,
            "k = 6: {j:?}"
        );
    }
    assert!(k6.warnings().is_empty(), "{:?}", k6.warnings());
    // single needs only k = 4
    let s4 = rectangle_plan(Model::Single, 4, 1000.0);
    assert!(s4.joins.iter().all(|j| j.cu_accel_jump_mps2 < 1e-9));
}

/// An independent derivation of how far the double CU path is from the single one.
/// With `q = (ẍ, ÿ)/w` and `M = m_SU + m_CC`, eq. (5)–(6) give
/// `r_CC = r + h q`, `F_C = M (ẍ, ÿ, w) + m_CC h (q̈, 0)`, and so
/// `CU_double − CU_single = −(m_CC / M) · h · z_CC · q̈ / w`.
#[test]
fn single_and_double_cu_paths_differ_by_the_derived_amount() {
    let single = rectangle_plan(Model::Single, 6, 1000.0);
    let double = rectangle_plan(Model::Double, 6, 1000.0);
    let (m_cc, big_m, h) = (0.3, 3.1, 0.5);
    let q = |t: f64| {
        let d = single.path.eval(t);
        let w = d[2][2] + G;
        [d[0][2] / w, d[1][2] / w]
    };
    let eps = 1e-3;
    let mut worst = 0.0f64;
    for (a, b) in single.samples.iter().zip(&double.samples).step_by(7) {
        let t = a.t_s;
        let d = single.path.eval(t);
        let w = d[2][2] + G;
        let z_cc = d[2][0] + h;
        let (qm, q0, qp) = (q(t - eps), q(t), q(t + eps));
        for axis in 0..2 {
            let qdd = (qp[axis] - 2.0 * q0[axis] + qm[axis]) / (eps * eps);
            let predicted = -(m_cc / big_m) * h * z_cc * qdd / w;
            let actual = b.cu_m[axis] - a.cu_m[axis];
            worst = worst.max(actual.abs());
            assert!(
                (predicted - actual).abs() < 2e-7,
                "axis {axis} at t={t}: derived {predicted}, plan {actual}"
            );
        }
    }
    assert!(
        worst > 1e-3,
        "the difference should be millimetres, got {worst}"
    );
}

/// The printed eq. (7) adds m_CC ẍ_CC to F_C a second time and flips λ's sign;
/// a plan that followed it would be centimetres off. This test would catch it.
#[test]
fn printed_eq_7_is_not_what_the_plan_does() {
    let double = rectangle_plan(Model::Double, 6, 1000.0);
    let (m_su, m_cc) = (2.8, 0.3);
    let mut worst = 0.0f64;
    for s in &double.samples {
        let a = su_acc(&double, s.t_s);
        let f_cx = m_su * a[0] + m_cc * s.cc_acc_mps2[0];
        let f_cz = m_su * a[2] + m_cc * s.cc_acc_mps2[2] + (m_su + m_cc) * G;
        let lambda = m_cc * (s.cc_acc_mps2[2] + G) / s.cc_m[2] + f_cz / s.cc_m[2];
        let x_printed = s.cc_m[0] + (m_cc * s.cc_acc_mps2[0] + f_cx) / lambda;
        worst = worst.max((x_printed - s.cu_m[0]).abs());
    }
    assert!(worst > 0.05, "printed eq. 7 differs by only {worst} m");
}

#[test]
fn printed_eq_11_with_velocity_is_not_what_the_plan_does() {
    let spatial = rectangle_plan(Model::Spatial, 6, 1000.0);
    let worst = spatial
        .samples
        .iter()
        .map(|s| {
            let d = spatial.path.eval(s.t_s);
            let w = d[2][2] + G;
            let xi_printed = (0.6 * d[0][1] + 0.2 * w) / w;
            let xi = s.cc_m[0] - (s.su_m[0] - 0.2);
            (xi_printed - xi).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst > 0.01, "printed eq. 11 differs by only {worst} m");
}
