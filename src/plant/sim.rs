//! The simulated response: reference plants driven by the plan, a fan stabiliser,
//! disturbances and faults, and the metrics of a run.
//!
//! The plan is a feedforward; what the SU does depends on the dynamics. The
//! reference plants integrate the exact equations of motion in minimal
//! coordinates (no constraint drift), in f64:
//! - [`PlantKind::Single`]: the SU a point mass on a cable of prescribed length
//!   `l(t)` from the moving CU point `S(t)`. The cable's direction is
//!   `u(α, β) = (sin β, −sin α cos β, −cos α cos β)` (singular only when the
//!   cable is horizontal); `r = S + l u`. Projecting Newton's law on `∂u/∂α` and
//!   `∂u/∂β` (both ⟂ u) removes the tension (Kane's method):
//!   `l cos²β α̈ = (g + F/m − S̈ − l̈u − 2l̇u̇ − l h)·u_α`,
//!   `l β̈ = (…)·u_β`, with `h` the velocity-product terms of `ü`.
//! - [`PlantKind::Double`]: CU → MC of length `l₁(t)` → CC point mass →
//!   link of length `l₂(t)` → SU point mass, four angles, a 4×4 mass matrix
//!   from the same projection.
//!
//! Cable tensions follow from the motion; a negative tension means the real
//! cable would be slack there: the reference plant keeps it taut and the run
//! reports when. Integration is fixed-step RK4 or adaptive Dormand–Prince 5(4).
//!
//! The stabiliser is a PD law on the SU's horizontal error from the plan,
//! allocated to the fans (tangential thrusts at radius R) by the least-norm
//! pseudo-inverse, each fan clipped at its limit; a failed fan is left out of
//! the allocation.

use crate::inputs::{Integrator, PlantKind, Scene};
use crate::planning::Plan;
use crate::planning::{solve, ModelParams};
use serde::Serialize;

/// Errors in a simulation request.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SimError {
    #[error("--disturb \"{text}\": {message} (expected e.g. \"t=1.0,dur=0.1,fx=5,fy=0\")")]
    Disturbance { text: String, message: String },
    #[error("--fail-fan {index}: the scene has fans 1 … {count}")]
    Fan { index: usize, count: usize },
    #[error("{field} = {value}: {rule}")]
    Option {
        field: &'static str,
        value: f64,
        rule: &'static str,
    },
}

/// A force on the SU over a time interval (world frame).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Disturbance {
    pub t_s: f64,
    pub duration_s: f64,
    pub force_n: [f64; 3],
}

impl Disturbance {
    /// Parse `"t=1.0,dur=0.1,fx=5,fy=0,fz=0"` (missing force components are 0).
    pub fn parse(text: &str) -> Result<Disturbance, SimError> {
        let err = |message: String| SimError::Disturbance {
            text: text.to_string(),
            message,
        };
        let mut d = Disturbance {
            t_s: f64::NAN,
            duration_s: f64::NAN,
            force_n: [0.0; 3],
        };
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| err(format!("`{part}` is not key=value")))?;
            let v: f64 = v
                .trim()
                .parse()
                .map_err(|_| err(format!("`{}` of {k} is not a number", v.trim())))?;
            if !v.is_finite() {
                return Err(err(format!("{k} = {v} must be finite")));
            }
            match k.trim() {
                "t" => d.t_s = v,
                "dur" => d.duration_s = v,
                "fx" => d.force_n[0] = v,
                "fy" => d.force_n[1] = v,
                "fz" => d.force_n[2] = v,
                other => return Err(err(format!("unknown key `{other}` (t, dur, fx, fy, fz)"))),
            }
        }
        if d.t_s.is_nan() || d.t_s < 0.0 {
            return Err(err("t (start, s) must be given and ≥ 0".into()));
        }
        if d.duration_s.is_nan() || d.duration_s <= 0.0 {
            return Err(err("dur (s) must be given and > 0".into()));
        }
        Ok(d)
    }

    pub(crate) fn force_at(&self, t: f64) -> [f64; 3] {
        if t >= self.t_s && t < self.t_s + self.duration_s {
            self.force_n
        } else {
            [0.0; 3]
        }
    }
}

/// What the run changes from the plan's world.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimOptions {
    pub plant: PlantKind,
    pub integrator: Integrator,
    /// Plant step, s (the scene's `sim.step_s` by default).
    pub step_s: f64,
    /// Simulated time after the plan ends, to see the residual swing, s.
    pub settle_window_s: f64,
    pub stabilise: bool,
    pub disturbances: Vec<Disturbance>,
    /// Fans that produce no thrust (0-based).
    pub failed_fans: Vec<usize>,
    /// The plant's SU mass, when it differs from the planner's, kg.
    pub plant_su_mass_kg: Option<f64>,
    /// Added to every cable length the winches realise, m.
    pub cable_length_bias_m: f64,
    /// Keep a sample every this many steps (default: every 10 ms of the scene's step).
    pub output_every: usize,
}

impl SimOptions {
    pub fn new(scene: &Scene, plant: PlantKind) -> SimOptions {
        SimOptions {
            plant,
            integrator: Integrator::Rk4,
            step_s: scene.sim.step_s,
            settle_window_s: scene.sim.settle_window_s,
            stabilise: false,
            disturbances: Vec::new(),
            failed_fans: Vec::new(),
            plant_su_mass_kg: None,
            cable_length_bias_m: 0.0,
            output_every: ((0.01 / scene.sim.step_s).round() as usize).max(1),
        }
    }
}

/// A plain snapshot of the simulated platform at one instant (no solver types).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SimSample {
    pub t_s: f64,
    pub su_m: [f64; 3],
    pub su_vel_mps: [f64; 3],
    pub su_des_m: [f64; 3],
    /// Distance between the SU and where the plan wants it, m.
    pub err_m: f64,
    /// Cable connector (`double`), NaN otherwise.
    pub cc_m: [f64; 3],
    pub cu_m: [f64; 2],
    pub mc_length_m: f64,
    pub mc_tension_n: f64,
    /// CC–SU link tension (`double`), NaN otherwise.
    pub link_tension_n: f64,
    pub fan_thrust_n: [f64; 6],
    pub fans_saturated: bool,
    /// The SU's attitude as a unit quaternion (x, y, z, w), world from SU
    /// (the point-mass plants: level, at the scene's yaw).
    pub su_attitude_xyzw: [f64; 4],
}

/// A stretch of time during which something held (a slack cable, saturated fans).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    pub t0_s: f64,
    pub t1_s: f64,
}

/// Figures of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimMetrics {
    pub max_err_m: f64,
    pub rms_err_m: f64,
    /// Largest horizontal distance from the final target after the plan ends, m.
    pub residual_swing_m: f64,
    /// The same as an angle of the cable from the vertical, degrees.
    pub residual_swing_deg: f64,
    /// Time after the plan's end until the error stays under `settle_tol_m`, s
    /// (the whole window when it never does).
    pub settle_s: f64,
    pub settle_tol_m: f64,
    pub peak_mc_tension_n: f64,
    pub peak_link_tension_n: Option<f64>,
    pub fan_saturation_s: f64,
    pub real_time_factor: f64,
    pub wall_s: f64,
    pub simulated_s: f64,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct SimRun {
    pub samples: Vec<SimSample>,
    pub metrics: SimMetrics,
    pub slack: Vec<Interval>,
    pub saturation: Vec<Interval>,
}

/// The fan array on the SU plate: tangential unit thrust directions (SU frame
/// = world at the plan's yaw), the lever arm, the limit, and the allocation.
#[derive(Clone, Debug)]
pub struct FanArray {
    dirs: Vec<[f64; 2]>,
    radius_m: f64,
    thrust_max_n: f64,
    active: Vec<bool>,
    /// Pseudo-inverse rows: thrust_i = pinv[i] · (Fx, Fy, Mz).
    pinv: Vec<[f64; 3]>,
}

impl FanArray {
    pub fn from_scene(scene: &Scene, failed: &[usize]) -> FanArray {
        let f = &scene.fans;
        let n = f.count as usize;
        let yaw = scene.su.yaw_rad;
        let dirs: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = f.first_angle_rad + yaw + i as f64 * 2.0 * std::f64::consts::PI / n as f64;
                [-a.sin(), a.cos()]
            })
            .collect();
        let active: Vec<bool> = (0..n).map(|i| !failed.contains(&i)).collect();
        // A = [t_x; t_y; R] (3 × n) over active fans; pinv = Aᵀ (A Aᵀ)⁻¹.
        let mut aat = nalgebra::Matrix3::<f64>::zeros();
        let col = |i: usize| nalgebra::Vector3::new(dirs[i][0], dirs[i][1], f.radius_m);
        for i in (0..n).filter(|&i| active[i]) {
            aat += col(i) * col(i).transpose();
        }
        // With fewer than three independent fans left, A Aᵀ is singular: the
        // least-squares pseudo-inverse then gives what the remaining fans can.
        let inv = aat.try_inverse().unwrap_or_else(|| {
            aat.svd(true, true)
                .pseudo_inverse(1e-12)
                .unwrap_or_else(|_| nalgebra::Matrix3::zeros())
        });
        let pinv = (0..n)
            .map(|i| {
                if active[i] {
                    let r = inv * col(i);
                    [r[0], r[1], r[2]]
                } else {
                    [0.0; 3]
                }
            })
            .collect();
        FanArray {
            dirs,
            radius_m: f.radius_m,
            thrust_max_n: f.thrust_max_n,
            active,
            pinv,
        }
    }

    /// Thrusts for the wanted horizontal force and yaw moment, clipped; whether any clipped.
    pub fn allocate(&self, force_n: [f64; 2], moment_nm: f64) -> ([f64; 6], bool) {
        let mut out = [0.0; 6];
        let mut saturated = false;
        for (i, row) in self.pinv.iter().enumerate().take(6) {
            let f = row[0] * force_n[0] + row[1] * force_n[1] + row[2] * moment_nm;
            let c = f.clamp(-self.thrust_max_n, self.thrust_max_n);
            saturated |= (c - f).abs() > 1e-12;
            out[i] = if self.active[i] { c } else { 0.0 };
        }
        (out, saturated)
    }

    /// Net horizontal force and yaw moment of the thrusts.
    pub fn wrench(&self, thrust: &[f64; 6]) -> ([f64; 2], f64) {
        let mut f = [0.0; 2];
        let mut m = 0.0;
        for (i, d) in self.dirs.iter().enumerate().take(6) {
            f[0] += thrust[i] * d[0];
            f[1] += thrust[i] * d[1];
            m += thrust[i] * self.radius_m;
        }
        (f, m)
    }
}

/// What the plant is told to do at time `t`: the plan solved there.
pub struct PlanCommands<'p> {
    plan: &'p Plan,
    params: ModelParams,
    end_s: f64,
    bias_m: f64,
    /// For a plan without a CC (`single`) driving the double plant: the link is
    /// held at `h` and the MC pays out the rest.
    split_h_m: Option<f64>,
    /// For a plan with a CC driving the single plant: one cable from the CU to the SU.
    join_cables: bool,
    /// The last two commands computed (a plant step asks for its end, and the
    /// next step for the same instant as its start).
    memo: std::cell::RefCell<[Option<ActuatorCommand>; 2]>,
}

impl<'p> PlanCommands<'p> {
    /// Commands that carry out `plan` on the plant of `opts`.
    pub fn new(scene: &Scene, plan: &'p Plan, opts: &SimOptions) -> PlanCommands<'p> {
        PlanCommands {
            plan,
            params: ModelParams::from_scene(scene),
            end_s: plan.path.duration_s(),
            bias_m: opts.cable_length_bias_m,
            split_h_m: (opts.plant == PlantKind::Double && !plan.model.has_cc())
                .then_some(scene.cc.elevation_m),
            join_cables: opts.plant == PlantKind::Single && plan.model.has_cc(),
            memo: std::cell::RefCell::new([None, None]),
        }
    }
}

impl CommandSource for PlanCommands<'_> {
    fn at(&self, t_s: f64) -> ActuatorCommand {
        let mut memo = self.memo.borrow_mut();
        if let Some(c) = memo.iter().flatten().find(|c| c.t_s == t_s) {
            return *c;
        }
        let c = self.compute(t_s);
        memo[1] = memo[0];
        memo[0] = Some(c);
        c
    }
}

/// What the actuators are told at one instant, from the plan: where the winch
/// point is and how it moves (the crawler's joints put it there: see
/// [`crate::planning::Gait`]), the cable lengths with their rates and
/// accelerations, and, for the record, where the plan wants the SU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorCommand {
    pub t_s: f64,
    /// Winch point (z = 0), its velocity and acceleration, world frame.
    pub s: [f64; 3],
    pub s_vel: [f64; 3],
    pub s_acc: [f64; 3],
    /// Main cable: length m, rate m/s, acceleration m/s².
    pub l1: [f64; 3],
    /// CC to SU link: length, rate, acceleration (the `double` plant).
    pub l2: [f64; 3],
    /// Orienting cables: lengths and rates (the `rapier` plant).
    pub oc_length_m: [f64; 3],
    pub oc_rate_mps: [f64; 3],
    /// The plan's SU position and horizontal velocity.
    pub su_des: [f64; 3],
    pub su_des_vel: [f64; 2],
}

/// Where a plant's actuator commands come from.
pub trait CommandSource {
    fn at(&self, t_s: f64) -> ActuatorCommand;
}

impl PlanCommands<'_> {
    fn compute(&self, t_query: f64) -> ActuatorCommand {
        let t = t_query.clamp(0.0, self.end_s);
        let mut d = self
            .plan
            .path
            .eval_upto(t, self.plan.model.required_smoothness());
        if t >= self.end_s {
            for axis in d.iter_mut() {
                for v in axis.iter_mut().skip(1) {
                    *v = 0.0;
                }
            }
        }
        let s = solve(self.plan.model, &self.params, t, &d);
        let (l1, l2) = match self.split_h_m {
            _ if self.join_cables => {
                // The distance CU–SU and its derivatives, from the two paths.
                let w = [s.cu_m[0] - d[0][0], s.cu_m[1] - d[1][0], -d[2][0]];
                let wd = [
                    s.cu_vel_mps[0] - d[0][1],
                    s.cu_vel_mps[1] - d[1][1],
                    -d[2][1],
                ];
                let wdd = [
                    s.cu_acc_mps2[0] - d[0][2],
                    s.cu_acc_mps2[1] - d[1][2],
                    -d[2][2],
                ];
                let l = dot(w, w).sqrt();
                let lr = dot(w, wd) / l;
                let la = (dot(wd, wd) + dot(w, wdd) - lr * lr) / l;
                ([l + self.bias_m, lr, la], [f64::NAN; 3])
            }
            Some(h) => (
                [
                    s.mc_length_m - h + self.bias_m,
                    s.mc_rate_mps,
                    s.mc_acc_mps2,
                ],
                [h, 0.0, 0.0],
            ),
            None => (
                [s.mc_length_m + self.bias_m, s.mc_rate_mps, s.mc_acc_mps2],
                [s.link_length_m, s.link_rate_mps, s.link_acc_mps2],
            ),
        };
        let after = |v: f64| if t_query >= self.end_s { 0.0 } else { v };
        ActuatorCommand {
            t_s: t_query,
            s: [s.cu_m[0], s.cu_m[1], 0.0],
            s_vel: [s.cu_vel_mps[0], s.cu_vel_mps[1], 0.0],
            s_acc: [s.cu_acc_mps2[0], s.cu_acc_mps2[1], 0.0],
            l1,
            l2,
            oc_length_m: s.oc_length_m.map(|l| l + self.bias_m),
            oc_rate_mps: s.oc_rate_mps.map(after),
            su_des: s.su_m,
            su_des_vel: [d[0][1], d[1][1]],
        }
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Direction `u(α, β)` and its partial derivatives up to second order.
struct Dir {
    u: [f64; 3],
    ua: [f64; 3],
    ub: [f64; 3],
    uaa: [f64; 3],
    uab: [f64; 3],
    ubb: [f64; 3],
}

fn dir(a: f64, b: f64) -> Dir {
    let (sa, ca) = a.sin_cos();
    let (sb, cb) = b.sin_cos();
    Dir {
        u: [sb, -sa * cb, -ca * cb],
        ua: [0.0, -ca * cb, sa * cb],
        ub: [cb, sa * sb, ca * sb],
        uaa: [0.0, sa * cb, ca * cb],
        uab: [0.0, ca * sb, -sa * sb],
        ubb: [-sb, sa * cb, ca * cb],
    }
}

/// Angles of a unit direction `u` (inverse of [`dir`]).
fn angles_of(u: [f64; 3]) -> (f64, f64) {
    let b = u[0].clamp(-1.0, 1.0).asin();
    let a = (-u[1]).atan2(-u[2]);
    (a, b)
}

impl Dir {
    /// `u̇` and the velocity-product part of `ü` for angle rates `(ad, bd)`.
    fn rates(&self, ad: f64, bd: f64) -> ([f64; 3], [f64; 3]) {
        let mut ud = [0.0; 3];
        let mut h = [0.0; 3];
        for k in 0..3 {
            ud[k] = self.ua[k] * ad + self.ub[k] * bd;
            h[k] = self.uaa[k] * ad * ad + 2.0 * self.uab[k] * ad * bd + self.ubb[k] * bd * bd;
        }
        (ud, h)
    }
}

/// The reference plants' state: angles then rates. Single uses the first 2 + 2.
type State = [f64; 8];

/// The two reference plants.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reference {
    Single,
    Double,
}

struct Dyn {
    kind: Reference,
    m_su: f64,
    m_cc: f64,
    g: [f64; 3],
}

struct Out {
    su: [f64; 3],
    su_vel: [f64; 3],
    cc: [f64; 3],
    mc_tension: f64,
    link_tension: f64,
}

impl Dyn {
    /// State derivative for commands `c` and external force on the SU `f_su`.
    fn deriv(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3]) -> State {
        let mut dx = [0.0; 8];
        match self.kind {
            Reference::Single => {
                let (a, b, ad, bd) = (x[0], x[1], x[2], x[3]);
                let d = dir(a, b);
                let (ud, h) = d.rates(ad, bd);
                let [l, lr, la] = c.l1;
                let mut rhs = [0.0; 3];
                for k in 0..3 {
                    rhs[k] = self.g[k] + f_su[k] / self.m_su
                        - c.s_acc[k]
                        - la * d.u[k]
                        - 2.0 * lr * ud[k]
                        - l * h[k];
                }
                let cb2 = d.ub[0] * d.ub[0]; // cos²β
                dx[0] = ad;
                dx[1] = bd;
                dx[2] = dot(rhs, d.ua) / (l * cb2);
                dx[3] = dot(rhs, d.ub) / l;
            }
            Reference::Double => {
                let d1 = dir(x[0], x[1]);
                let d2 = dir(x[2], x[3]);
                let (q1d, q2d) = ([x[4], x[5]], [x[6], x[7]]);
                let (u1d, h1) = d1.rates(q1d[0], q1d[1]);
                let (u2d, h2) = d2.rates(q2d[0], q2d[1]);
                let [l1, l1r, l1a] = c.l1;
                let [l2, l2r, l2a] = c.l2;
                let mt = self.m_su + self.m_cc;
                let mut a_cc0 = [0.0; 3];
                let mut a2 = [0.0; 3];
                for k in 0..3 {
                    a_cc0[k] = c.s_acc[k] + l1a * d1.u[k] + 2.0 * l1r * u1d[k] + l1 * h1[k];
                    a2[k] = l2a * d2.u[k] + 2.0 * l2r * u2d[k] + l2 * h2[k];
                }
                let j1 = [d1.ua, d1.ub];
                let j2 = [d2.ua, d2.ub];
                let mut r1 = [0.0; 3];
                let mut r2 = [0.0; 3];
                for k in 0..3 {
                    r1[k] = mt * self.g[k] + f_su[k] - mt * a_cc0[k] - self.m_su * a2[k];
                    r2[k] = self.m_su * self.g[k] + f_su[k] - self.m_su * (a_cc0[k] + a2[k]);
                }
                // [A B; C D] [q̈₁; q̈₂] = [b₁; b₂] with 2×2 blocks. The columns of each
                // J are orthogonal (|u_α|² = cos²β, |u_β|² = 1), so A and D are
                // diagonal: eliminate q̈₁, solve the 2×2 Schur complement for q̈₂.
                let a = [mt * l1 * dot(j1[0], j1[0]), mt * l1 * dot(j1[1], j1[1])];
                let d = [
                    self.m_su * l2 * dot(j2[0], j2[0]),
                    self.m_su * l2 * dot(j2[1], j2[1]),
                ];
                let bm = [
                    [
                        self.m_su * l2 * dot(j1[0], j2[0]),
                        self.m_su * l2 * dot(j1[0], j2[1]),
                    ],
                    [
                        self.m_su * l2 * dot(j1[1], j2[0]),
                        self.m_su * l2 * dot(j1[1], j2[1]),
                    ],
                ];
                let cm = [
                    [
                        self.m_su * l1 * dot(j2[0], j1[0]),
                        self.m_su * l1 * dot(j2[0], j1[1]),
                    ],
                    [
                        self.m_su * l1 * dot(j2[1], j1[0]),
                        self.m_su * l1 * dot(j2[1], j1[1]),
                    ],
                ];
                let b1 = [dot(j1[0], r1), dot(j1[1], r1)];
                let b2 = [dot(j2[0], r2), dot(j2[1], r2)];
                // S = D − C A⁻¹ B, t = b₂ − C A⁻¹ b₁
                let mut sm = [[0.0; 2]; 2];
                let mut t = [0.0; 2];
                for i in 0..2 {
                    for j in 0..2 {
                        sm[i][j] = if i == j { d[i] } else { 0.0 }
                            - (cm[i][0] * bm[0][j] / a[0] + cm[i][1] * bm[1][j] / a[1]);
                    }
                    t[i] = b2[i] - (cm[i][0] * b1[0] / a[0] + cm[i][1] * b1[1] / a[1]);
                }
                let det = sm[0][0] * sm[1][1] - sm[0][1] * sm[1][0];
                let q2dd = [
                    (t[0] * sm[1][1] - sm[0][1] * t[1]) / det,
                    (sm[0][0] * t[1] - sm[1][0] * t[0]) / det,
                ];
                let q1dd = [
                    (b1[0] - bm[0][0] * q2dd[0] - bm[0][1] * q2dd[1]) / a[0],
                    (b1[1] - bm[1][0] * q2dd[0] - bm[1][1] * q2dd[1]) / a[1],
                ];
                let qdd = [q1dd[0], q1dd[1], q2dd[0], q2dd[1]];
                dx[0] = q1d[0];
                dx[1] = q1d[1];
                dx[2] = q2d[0];
                dx[3] = q2d[1];
                dx[4..8].copy_from_slice(&qdd);
            }
        }
        dx
    }

    /// Positions, velocities and cable tensions of state `x` under commands `c`.
    fn output(&self, c: &ActuatorCommand, x: &State, f_su: [f64; 3]) -> Out {
        let dx = self.deriv(c, x, f_su);
        match self.kind {
            Reference::Single => {
                let d = dir(x[0], x[1]);
                let (ud, h) = d.rates(x[2], x[3]);
                let [l, lr, la] = c.l1;
                let mut su = [0.0; 3];
                let mut v = [0.0; 3];
                let mut acc = [0.0; 3];
                for k in 0..3 {
                    su[k] = c.s[k] + l * d.u[k];
                    v[k] = c.s_vel[k] + lr * d.u[k] + l * ud[k];
                    acc[k] = c.s_acc[k]
                        + la * d.u[k]
                        + 2.0 * lr * ud[k]
                        + l * (h[k] + d.ua[k] * dx[2] + d.ub[k] * dx[3]);
                }
                // The cable pulls the SU along −u with tension T: m r̈ = m g + F − T u.
                let t = dot(
                    [
                        self.m_su * (self.g[0] - acc[0]) + f_su[0],
                        self.m_su * (self.g[1] - acc[1]) + f_su[1],
                        self.m_su * (self.g[2] - acc[2]) + f_su[2],
                    ],
                    d.u,
                );
                Out {
                    su,
                    su_vel: v,
                    cc: [f64::NAN; 3],
                    mc_tension: t,
                    link_tension: f64::NAN,
                }
            }
            Reference::Double => {
                let d1 = dir(x[0], x[1]);
                let d2 = dir(x[2], x[3]);
                let (u1d, h1) = d1.rates(x[4], x[5]);
                let (u2d, h2) = d2.rates(x[6], x[7]);
                let [l1, l1r, l1a] = c.l1;
                let [l2, l2r, l2a] = c.l2;
                let mut cc = [0.0; 3];
                let mut su = [0.0; 3];
                let mut v = [0.0; 3];
                let mut a_cc = [0.0; 3];
                let mut a_su = [0.0; 3];
                for k in 0..3 {
                    cc[k] = c.s[k] + l1 * d1.u[k];
                    su[k] = cc[k] + l2 * d2.u[k];
                    let v_cc = c.s_vel[k] + l1r * d1.u[k] + l1 * u1d[k];
                    v[k] = v_cc + l2r * d2.u[k] + l2 * u2d[k];
                    a_cc[k] = c.s_acc[k]
                        + l1a * d1.u[k]
                        + 2.0 * l1r * u1d[k]
                        + l1 * (h1[k] + d1.ua[k] * dx[4] + d1.ub[k] * dx[5]);
                    a_su[k] = a_cc[k]
                        + l2a * d2.u[k]
                        + 2.0 * l2r * u2d[k]
                        + l2 * (h2[k] + d2.ua[k] * dx[6] + d2.ub[k] * dx[7]);
                }
                let f_link: [f64; 3] =
                    std::array::from_fn(|k| self.m_su * (self.g[k] - a_su[k]) + f_su[k]);
                let link_t = dot(f_link, d2.u);
                // The MC carries the CC and what the link pulls on it.
                let f_mc: [f64; 3] =
                    std::array::from_fn(|k| self.m_cc * (self.g[k] - a_cc[k]) + f_link[k]);
                Out {
                    su,
                    su_vel: v,
                    cc,
                    mc_tension: dot(f_mc, d1.u),
                    link_tension: link_t,
                }
            }
        }
    }
}

fn rk4(f: &impl Fn(f64, &State) -> State, t: f64, x: &State, h: f64) -> State {
    let add = |x: &State, k: &State, s: f64| -> State { std::array::from_fn(|i| x[i] + s * k[i]) };
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &add(x, &k1, 0.5 * h));
    let k3 = f(t + 0.5 * h, &add(x, &k2, 0.5 * h));
    let k4 = f(t + h, &add(x, &k3, h));
    std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Dormand–Prince 5(4) from `t` to `t + span`, adapting its own steps to `tol`
/// (mixed absolute/relative); `h` carries the step size between calls.
fn dopri5(
    f: &impl Fn(f64, &State) -> State,
    t: f64,
    x: &State,
    span: f64,
    h: &mut f64,
    tol: f64,
) -> State {
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B5: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let mut x = *x;
    let mut tc = t;
    let t_end = t + span;
    let mut guard = 0;
    while tc < t_end - 1e-15 && guard < 10_000 {
        guard += 1;
        let step = h.min(t_end - tc);
        let mut k = [[0.0; 8]; 7];
        for s in 0..7 {
            let xs: State = std::array::from_fn(|i| {
                x[i] + step * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>()
            });
            k[s] = f(tc + C[s] * step, &xs);
        }
        let x5: State =
            std::array::from_fn(|i| x[i] + step * (0..7).map(|s| B5[s] * k[s][i]).sum::<f64>());
        let x4: State =
            std::array::from_fn(|i| x[i] + step * (0..7).map(|s| B4[s] * k[s][i]).sum::<f64>());
        let err = (0..8)
            .map(|i| ((x5[i] - x4[i]) / (tol * (1.0 + x[i].abs().max(x5[i].abs())))).powi(2))
            .sum::<f64>()
            .sqrt()
            / (8f64).sqrt();
        if err <= 1.0 {
            tc += step;
            x = x5;
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        *h = (step * factor).max(1e-9);
    }
    x
}

/// Check the options that every plant shares.
fn check_options(scene: &Scene, opts: &SimOptions) -> Result<(), SimError> {
    if !(opts.step_s.is_finite() && opts.step_s > 0.0 && opts.step_s <= 0.1) {
        return Err(SimError::Option {
            field: "step_s",
            value: opts.step_s,
            rule: "must be a number of seconds in (0, 0.1]",
        });
    }
    if !(opts.settle_window_s.is_finite() && opts.settle_window_s >= 0.0) {
        return Err(SimError::Option {
            field: "settle_window_s",
            value: opts.settle_window_s,
            rule: "must be a number of seconds ≥ 0",
        });
    }
    let n_fans = scene.fans.count as usize;
    for &i in &opts.failed_fans {
        if i >= n_fans {
            return Err(SimError::Fan {
                index: i + 1,
                count: n_fans,
            });
        }
    }
    Ok(())
}

/// The sum of the disturbances acting at `t`, N.
pub(crate) fn disturbance_at(opts: &SimOptions, t: f64) -> [f64; 3] {
    opts.disturbances.iter().fold([0.0; 3], |a, d| {
        let f = d.force_at(t);
        [a[0] + f[0], a[1] + f[1], a[2] + f[2]]
    })
}

/// The stabiliser's wanted horizontal force for the SU at `su` moving at `su_vel`
/// when the plan wants `su_des` moving at `v_des`.
pub(crate) fn stabiliser_force(
    scene: &Scene,
    su: [f64; 3],
    su_vel: [f64; 3],
    su_des: [f64; 3],
    v_des: [f64; 2],
) -> [f64; 2] {
    let g = &scene.sim;
    [
        -g.kp_n_per_m * (su[0] - su_des[0]) - g.kd_ns_per_m * (su_vel[0] - v_des[0]),
        -g.kp_n_per_m * (su[1] - su_des[1]) - g.kd_ns_per_m * (su_vel[1] - v_des[1]),
    ]
}

/// The fans' thrusts (and whether any saturated) that hold the SU in state `st`
/// on the plan's motion in `c`: the PD force on the position, the damping (and
/// any P gain) on the yaw, allocated over the working fans.
pub(crate) fn stabiliser_thrust(
    scene: &Scene,
    fans: &FanArray,
    st: &PlantState,
    c: &ActuatorCommand,
) -> ([f64; 6], bool) {
    let want = stabiliser_force(scene, st.su_m, st.su_vel_mps, c.su_des, c.su_des_vel);
    let yaw_err = crate::planning::wrap_angle(st.su_yaw_rad - scene.su.yaw_rad);
    let moment = -scene.sim.kp_yaw_nm_per_rad * yaw_err
        - scene.sim.kd_yaw_nms_per_rad * st.su_yaw_rate_radps;
    fans.allocate(want, moment)
}

/// Collects the samples and the metrics of a run, plant by plant alike.
pub(crate) struct Recorder {
    opts: SimOptions,
    end_s: f64,
    target: [f64; 3],
    samples: Vec<SimSample>,
    sum2: f64,
    n: usize,
    max_err: f64,
    peak_t: f64,
    peak_link: Option<f64>,
    slack: Vec<Interval>,
    saturation: Vec<Interval>,
    sat_time: f64,
    residual: f64,
    last_over: Option<f64>,
    settle_tol: f64,
    started: std::time::Instant,
    step: usize,
}

impl Recorder {
    pub(crate) fn new(scene: &Scene, plan: &Plan, opts: &SimOptions) -> Recorder {
        let end_s = plan.path.duration_s();
        let d = plan.path.eval(end_s);
        Recorder {
            opts: opts.clone(),
            end_s,
            target: [d[0][0], d[1][0], d[2][0]],
            samples: Vec::new(),
            sum2: 0.0,
            n: 0,
            max_err: 0.0,
            peak_t: 0.0,
            peak_link: None,
            slack: Vec::new(),
            saturation: Vec::new(),
            sat_time: 0.0,
            residual: 0.0,
            last_over: None,
            settle_tol: scene.sim.settle_tol_m,
            started: std::time::Instant::now(),
            step: 0,
        }
    }

    /// Steps of the whole run (the plan and the settle window).
    pub(crate) fn steps(&self) -> usize {
        ((self.end_s + self.opts.settle_window_s) / self.opts.step_s).ceil() as usize
    }

    /// Record one step's state; `slack` says whether a cable is slack now.
    pub(crate) fn record(&mut self, mut s: SimSample, slack: bool, last: bool) {
        let dt = self.opts.step_s;
        let t = s.t_s;
        let e = [
            s.su_m[0] - s.su_des_m[0],
            s.su_m[1] - s.su_des_m[1],
            s.su_m[2] - s.su_des_m[2],
        ];
        s.err_m = dot(e, e).sqrt();
        self.max_err = self.max_err.max(s.err_m);
        self.sum2 += s.err_m * s.err_m;
        self.n += 1;
        self.peak_t = self.peak_t.max(s.mc_tension_n);
        if s.link_tension_n.is_finite() {
            self.peak_link = Some(self.peak_link.unwrap_or(0.0).max(s.link_tension_n));
        }
        track_interval(&mut self.slack, slack, t, dt);
        track_interval(&mut self.saturation, s.fans_saturated, t, dt);
        if s.fans_saturated {
            self.sat_time += dt;
        }
        if t >= self.end_s {
            let r = ((s.su_m[0] - self.target[0]).powi(2) + (s.su_m[1] - self.target[1]).powi(2))
                .sqrt();
            self.residual = self.residual.max(r);
        }
        if s.err_m > self.settle_tol {
            self.last_over = Some(t);
        }
        if self.step.is_multiple_of(self.opts.output_every.max(1)) || last {
            self.samples.push(s);
        }
        self.step += 1;
    }

    /// The run, with `hang_m` the final cable length (for the swing angle).
    pub(crate) fn finish(self, hang_m: f64) -> SimRun {
        let wall_s = self.started.elapsed().as_secs_f64();
        let total = self.end_s + self.opts.settle_window_s;
        let settle_s = match self.last_over {
            None => 0.0,
            Some(t) if t < self.end_s => 0.0,
            Some(t) => (t + self.opts.step_s - self.end_s).min(self.opts.settle_window_s),
        };
        SimRun {
            samples: self.samples,
            metrics: SimMetrics {
                max_err_m: self.max_err,
                rms_err_m: (self.sum2 / self.n.max(1) as f64).sqrt(),
                residual_swing_m: self.residual,
                residual_swing_deg: (self.residual / hang_m.max(1e-9)).atan().to_degrees(),
                settle_s,
                settle_tol_m: self.settle_tol,
                peak_mc_tension_n: self.peak_t,
                peak_link_tension_n: self.peak_link,
                fan_saturation_s: self.sat_time,
                real_time_factor: total / wall_s.max(1e-12),
                wall_s,
                simulated_s: total,
            },
            slack: self.slack,
            saturation: self.saturation,
        }
    }
}

/// A contact of the SU with the room or an obstacle.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ContactEvent {
    pub with: String,
    pub interval: Interval,
}

/// A plant's state at one instant, as plain data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState {
    pub su_m: [f64; 3],
    pub su_vel_mps: [f64; 3],
    /// SU yaw and its rate (0 for the point-mass plants).
    pub su_yaw_rad: f64,
    pub su_yaw_rate_radps: f64,
    /// The SU's attitude, unit quaternion (x, y, z, w), world from SU.
    pub su_attitude_xyzw: [f64; 4],
    /// The CC (NaN for `single`).
    pub cc_m: [f64; 3],
    pub mc_tension_n: f64,
    /// The CC–SU link's tension (`double`; NaN otherwise).
    pub link_tension_n: f64,
    /// Whether a cable is (or, for a reference plant, would be) slack.
    pub slack: bool,
}

/// A simulated platform: told the actuators' commands, it advances the physics.
pub trait Plant {
    /// The state now; `cmd` holds the commands at this instant, `thrust` the
    /// fans' thrusts and `push_n` the external force on the SU acting now.
    fn state(&self, cmd: &ActuatorCommand, thrust: &[f64; 6], push_n: [f64; 3]) -> PlantState;
    /// Advance from `t` by `dt`: the winch point and the winches follow `cmds`
    /// over the step, the fans give `thrust` and `push_n` pushes the SU.
    fn step(
        &mut self,
        cmds: &dyn CommandSource,
        t: f64,
        dt: f64,
        thrust: &[f64; 6],
        push_n: [f64; 3],
    );
    /// The SU's contacts with the room and obstacles so far.
    fn contacts(&self) -> Vec<ContactEvent> {
        Vec::new()
    }
    /// How many contacts [`Plant::contacts`] would list (without copying them).
    fn contact_count(&self) -> usize {
        self.contacts().len()
    }
    /// Follow `gait` from now on; its time 0 is `t0_s` on the commands' clock
    /// (a session switches plans mid-run). Plants without a crawler (the
    /// reference pendulums, driven at the winch point) ignore it.
    fn set_gait(&mut self, _gait: &crate::planning::Gait, _t0_s: f64) {}
}

/// The reference plants (`single`, `double`) as a [`Plant`].
pub struct ReferencePlant {
    dynamics: Dyn,
    /// The scene's SU yaw (the point masses do not turn), rad.
    yaw_rad: f64,
    fans: FanArray,
    x: State,
    integrator: Integrator,
    h_adapt: f64,
}

impl ReferencePlant {
    /// At rest where `cmd0` starts, the cables hanging straight.
    pub fn new(scene: &Scene, opts: &SimOptions, cmd0: &ActuatorCommand) -> ReferencePlant {
        let kind = if opts.plant == PlantKind::Single {
            Reference::Single
        } else {
            Reference::Double
        };
        let mut x: State = [0.0; 8];
        if kind == Reference::Single {
            let v = [
                cmd0.su_des[0] - cmd0.s[0],
                cmd0.su_des[1] - cmd0.s[1],
                cmd0.su_des[2] - cmd0.s[2],
            ];
            let n = dot(v, v).sqrt();
            let (a, b) = angles_of([v[0] / n, v[1] / n, v[2] / n]);
            x[0] = a;
            x[1] = b;
        }
        ReferencePlant {
            yaw_rad: scene.su.yaw_rad,
            dynamics: Dyn {
                kind,
                m_su: opts.plant_su_mass_kg.unwrap_or(scene.su.mass_kg),
                m_cc: scene.cc.mass_kg,
                g: [0.0, 0.0, -scene.gravity_mps2],
            },
            fans: FanArray::from_scene(scene, &opts.failed_fans),
            x,
            integrator: opts.integrator,
            h_adapt: opts.step_s,
        }
    }

    fn force(&self, thrust: &[f64; 6], push_n: [f64; 3]) -> [f64; 3] {
        let (f, _) = self.fans.wrench(thrust);
        [push_n[0] + f[0], push_n[1] + f[1], push_n[2]]
    }
}

impl Plant for ReferencePlant {
    fn state(&self, cmd: &ActuatorCommand, thrust: &[f64; 6], push_n: [f64; 3]) -> PlantState {
        let out = self
            .dynamics
            .output(cmd, &self.x, self.force(thrust, push_n));
        PlantState {
            su_m: out.su,
            su_vel_mps: out.su_vel,
            su_yaw_rad: self.yaw_rad,
            su_yaw_rate_radps: 0.0,
            su_attitude_xyzw: [
                0.0,
                0.0,
                (0.5 * self.yaw_rad).sin(),
                (0.5 * self.yaw_rad).cos(),
            ],
            cc_m: out.cc,
            mc_tension_n: out.mc_tension,
            link_tension_n: out.link_tension,
            slack: out.mc_tension < 0.0 || out.link_tension < 0.0,
        }
    }

    fn step(
        &mut self,
        cmds: &dyn CommandSource,
        t: f64,
        dt: f64,
        thrust: &[f64; 6],
        push_n: [f64; 3],
    ) {
        let f_su = self.force(thrust, push_n);
        let dynamics = &self.dynamics;
        self.x = match self.integrator {
            Integrator::Rk4 => {
                let (c0, c_mid, c_end) = (cmds.at(t), cmds.at(t + 0.5 * dt), cmds.at(t + dt));
                let f = |tt: f64, xx: &State| {
                    let c = if tt <= t {
                        &c0
                    } else if tt < t + dt {
                        &c_mid
                    } else {
                        &c_end
                    };
                    dynamics.deriv(c, xx, f_su)
                };
                rk4(&f, t, &self.x, dt)
            }
            Integrator::Dopri5 => {
                let f = |tt: f64, xx: &State| dynamics.deriv(&cmds.at(tt), xx, f_su);
                dopri5(&f, t, &self.x, dt, &mut self.h_adapt, 1e-10)
            }
        };
    }
}

/// Simulate the plan on the chosen plant.
pub fn simulate(scene: &Scene, plan: &Plan, opts: &SimOptions) -> Result<SimRun, SimError> {
    Ok(simulate_with_contacts(scene, plan, opts)?.0)
}

/// [`simulate`], also returning the SU's contacts (the `rapier` plant reports them).
pub fn simulate_with_contacts(
    scene: &Scene,
    plan: &Plan,
    opts: &SimOptions,
) -> Result<(SimRun, Vec<ContactEvent>), SimError> {
    check_options(scene, opts)?;
    // Every cable the winches realise must stay longer than zero.
    let shortest = plan
        .samples
        .iter()
        .flat_map(|s| {
            [s.mc_length_m]
                .into_iter()
                .chain(s.oc_length_m.into_iter().filter(|l| l.is_finite()))
        })
        .fold(f64::INFINITY, f64::min);
    if shortest + opts.cable_length_bias_m <= 0.0 {
        return Err(SimError::Option {
            field: "cable_length_bias_m",
            value: opts.cable_length_bias_m,
            rule: "must leave every cable longer than 0 (the plan's shortest cable plus the bias)",
        });
    }
    let cmds = PlanCommands::new(scene, plan, opts);
    let c0 = cmds.at(0.0);
    let mut plant: Box<dyn Plant> = match opts.plant {
        PlantKind::Single | PlantKind::Double => Box::new(ReferencePlant::new(scene, opts, &c0)),
        PlantKind::Rapier => Box::new(crate::plant::RapierPlant::new(scene, plan, opts, &c0)?),
    };
    let fans = FanArray::from_scene(scene, &opts.failed_fans);
    let mut rec = Recorder::new(scene, plan, opts);
    let steps = rec.steps();
    let dt = opts.step_s;
    let mut thrust = [0.0; 6];
    let mut saturated = false;
    for i in 0..=steps {
        let t = i as f64 * dt;
        let c = cmds.at(t);
        let push = disturbance_at(opts, t);
        let st = plant.state(&c, &thrust, push);
        if opts.stabilise {
            (thrust, saturated) = stabiliser_thrust(scene, &fans, &st, &c);
        }
        rec.record(
            SimSample {
                t_s: t,
                su_m: st.su_m,
                su_vel_mps: st.su_vel_mps,
                su_des_m: c.su_des,
                err_m: 0.0,
                cc_m: st.cc_m,
                cu_m: [c.s[0], c.s[1]],
                mc_length_m: c.l1[0],
                mc_tension_n: st.mc_tension_n,
                link_tension_n: st.link_tension_n,
                fan_thrust_n: thrust,
                fans_saturated: saturated,
                su_attitude_xyzw: st.su_attitude_xyzw,
            },
            st.slack,
            i == steps,
        );
        if i == steps {
            break;
        }
        plant.step(&cmds, t, dt, &thrust, push);
    }
    let c_end = cmds.at(plan.path.duration_s());
    let hang = match opts.plant {
        PlantKind::Single => c_end.l1[0],
        PlantKind::Double => c_end.l1[0] + c_end.l2[0],
        PlantKind::Rapier => c_end.l1[0] + plan.samples.last().map_or(0.0, |s| s.link_length_m),
    };
    Ok((rec.finish(hang), plant.contacts()))
}

fn track_interval(list: &mut Vec<Interval>, on: bool, t: f64, dt: f64) {
    if !on {
        return;
    }
    match list.last_mut() {
        Some(iv) if (t - iv.t1_s) <= 1.5 * dt => iv.t1_s = t,
        _ => list.push(Interval { t0_s: t, t1_s: t }),
    }
}

/// Total energy of a point mass at `r` with velocity `v`, J (for drift checks).
pub fn point_mass_energy_j(m: f64, g: f64, r: [f64; 3], v: [f64; 3]) -> f64 {
    0.5 * m * dot(v, v) + m * g * r[2]
}

/// Write a run's samples as CSV (SI units, shortest exact floats).
pub fn write_csv(run: &SimRun, plant: PlantKind, w: impl std::io::Write) -> std::io::Result<()> {
    write_samples_csv(&run.samples, plant, w)
}

/// Write samples as CSV, with the columns of [`write_csv`] (a session's history, say).
pub fn write_samples_csv<'s>(
    samples: impl IntoIterator<Item = &'s SimSample>,
    plant: PlantKind,
    w: impl std::io::Write,
) -> std::io::Result<()> {
    use std::io::Write;
    let mut w = std::io::BufWriter::new(w);
    let mut header = vec![
        "t",
        "su_x",
        "su_y",
        "su_z",
        "su_des_x",
        "su_des_y",
        "su_des_z",
        "err",
        "cu_x",
        "cu_y",
        "mc_length",
        "mc_tension",
        "fan1",
        "fan2",
        "fan3",
        "fan4",
        "fan5",
        "fan6",
        "fans_saturated",
    ];
    if plant != PlantKind::Single {
        header.extend(["cc_x", "cc_y", "cc_z"]);
    }
    if plant == PlantKind::Double {
        header.push("link_tension");
    }
    writeln!(w, "{}", header.join(","))?;
    for s in samples {
        let mut v = vec![
            s.t_s,
            s.su_m[0],
            s.su_m[1],
            s.su_m[2],
            s.su_des_m[0],
            s.su_des_m[1],
            s.su_des_m[2],
            s.err_m,
            s.cu_m[0],
            s.cu_m[1],
            s.mc_length_m,
            s.mc_tension_n,
        ];
        v.extend_from_slice(&s.fan_thrust_n);
        v.push(if s.fans_saturated { 1.0 } else { 0.0 });
        if plant != PlantKind::Single {
            v.extend_from_slice(&s.cc_m);
        }
        if plant == PlantKind::Double {
            v.push(s.link_tension_n);
        }
        let line: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
        writeln!(w, "{}", line.join(","))?;
    }
    w.flush()
}
