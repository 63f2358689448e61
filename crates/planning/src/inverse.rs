//! Closed-form inverse dynamics: from the SU's desired motion to the CU, winch and cables.
//!
//! Four models (DESIGN.md, "Models"), all with the winch exit at `z = 0`:
//! - [`Model::Single`] (paper eq. 1–4): the SU a point mass on the MC. With
//!   `w = z̈ + g`, `λ = −m_SU w / z`, `x_CU = x − ẍ z / w`, `y_CU = y − ÿ z / w`,
//!   `l² = (x_CU − x)² + (y_CU − y)² + z²`, MC tension `λ l`.
//! - [`Model::Double`] (eq. 5–7, as corrected in DESIGN.md): CC point mass at
//!   `r_CC = r + h (ẍ, ÿ, w)/w`; the MC pulls the CC with
//!   `F_C = m_SU (r̈ + g ẑ) + m_CC (r̈_CC + g ẑ)`; the CU lies where the line through
//!   the CC along `F_C` meets `z = 0`: `x_CU = x_CC − F_Cx z_CC / F_Cz`.
//! - [`Model::Planar`] (eq. 8–11): the SU a horizontal rod with ends at `−a` and
//!   `+b` along its axis, `c` above the centre of mass; the CC is eq. (5) again at
//!   elevation `c + h` above the centre of mass (eq. 11 with `ẍ` for the misprinted
//!   `ẋ`); two orienting cable tensions from the in-plane force balance.
//! - [`Model::Spatial`]: the SU a horizontal plate at constant yaw, three orienting
//!   cables to attachment points at height `c`; the CC as in `planar`; three
//!   tensions from `Σ Tᵢ uᵢ = m_SU (r̈ + g ẑ)`. Because every cable line passes
//!   through the CC, which lies on the load line through the centre of mass, the
//!   moment balance holds by construction.
//!
//! The CU's velocity and acceleration and the MC's rate are exact derivatives of
//! these formulas, evaluated on [`Jet`]s: `single` needs the SU path to order 4,
//! the others to order 6 (DESIGN.md, "Smoothness").

use crate::Derivs;
use crate::Jet;
use acroboter_inputs::Model;
use acroboter_inputs::Scene;

/// What the inverse models need from the scene, precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelParams {
    /// Mass of the SU, kg.
    pub m_su_kg: f64,
    /// Mass of the CC, kg.
    pub m_cc_kg: f64,
    /// Gravitational acceleration along −z, m/s².
    pub g_mps2: f64,
    /// CC elevation `h` above the SU (double) or above the attachment plane, m.
    pub h_m: f64,
    /// Attachment plane above the centre of mass, `c`, m.
    pub c_m: f64,
    /// Attachment points relative to the centre of mass, world axes (yaw applied), m.
    pub attach_from_com_m: [[f64; 3]; 3],
    /// Planar rod ends relative to the centre of mass, world axes, m.
    pub rod_ends_from_com_m: [[f64; 3]; 2],
    /// Planar rod direction (horizontal unit vector).
    pub rod_axis: [f64; 3],
}

impl ModelParams {
    /// The masses, gravity and geometry of `scene`, the SU at its yaw.
    pub fn from_scene(scene: &Scene) -> ModelParams {
        let su = &scene.su;
        let (sy, cy) = su.yaw_rad.sin_cos();
        let rot = |p: [f64; 3]| [cy * p[0] - sy * p[1], sy * p[0] + cy * p[1], p[2]];
        let att = scene.attachments_in_su_m();
        ModelParams {
            m_su_kg: su.mass_kg,
            m_cc_kg: scene.cc.mass_kg,
            g_mps2: scene.gravity_mps2,
            h_m: scene.cc.elevation_m,
            c_m: su.attachment_height_m,
            attach_from_com_m: [rot(att[0]), rot(att[1]), rot(att[2])],
            rod_ends_from_com_m: [
                rot([-su.planar_a_m, 0.0, su.attachment_height_m]),
                rot([su.planar_b_m, 0.0, su.attachment_height_m]),
            ],
            rod_axis: [cy, sy, 0.0],
        }
    }

    /// Elevation of the CC above the SU's centre of mass for `model`, m.
    pub fn cc_above_com_m(&self, model: Model) -> f64 {
        match model {
            Model::Single | Model::Double => self.h_m,
            Model::Planar | Model::Spatial => self.c_m + self.h_m,
        }
    }
}

/// Everything the plan says at one instant. World frame, SI units.
/// Fields a model does not have are `NaN` (the CC and the CC–SU distance in
/// `single`, orienting cables in `single` and `double`, their rates outside
/// `spatial`), or `None` (the link's tension outside `double`, the planar
/// residual outside `planar`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// SU centre of mass, m.
    pub su_m: [f64; 3],
    /// CU (winch exit) position in the plane z = 0, m.
    pub cu_m: [f64; 2],
    /// CU velocity, m/s.
    pub cu_vel_mps: [f64; 2],
    /// CU acceleration, m/s².
    pub cu_acc_mps2: [f64; 2],
    /// Main cable length, CU to SU (single) or CU to CC, m.
    pub mc_length_m: f64,
    /// Winch rate `dl/dt`, m/s (positive pays out).
    pub mc_rate_mps: f64,
    /// Winch acceleration `d²l/dt²`, m/s².
    pub mc_acc_mps2: f64,
    /// Main cable tension, N.
    pub mc_tension_n: f64,
    /// Force the MC exerts on the CU, N (pulls towards the load; z < 0).
    pub mc_force_on_cu_n: [f64; 3],
    /// Cable connector position, m.
    pub cc_m: [f64; 3],
    /// Cable connector acceleration, m/s².
    pub cc_acc_mps2: [f64; 3],
    /// SU acceleration (from the path), m/s².
    pub su_acc_mps2: [f64; 3],
    /// `z̈ + g` of the SU, m/s²: the MC is taut while it is positive.
    pub tension_margin_mps2: f64,
    /// CC to SU centre of mass distance, m (the rigid link in `double`; NaN in `single`).
    pub link_length_m: f64,
    /// Its rate, m/s.
    pub link_rate_mps: f64,
    /// Its acceleration, m/s².
    pub link_acc_mps2: f64,
    /// The link's tension, N (`double` only: `None` for the other models, whose
    /// CC–SU distance is no tension-carrying link).
    pub link_tension_n: Option<f64>,
    /// Orienting cables (planar: 2, spatial: 3), CC to attachment point.
    pub oc_length_m: [f64; 3],
    /// Orienting cable rates `d/dt` of their lengths, m/s (`spatial`).
    pub oc_rate_mps: [f64; 3],
    /// Orienting cable tensions, N.
    pub oc_tension_n: [f64; 3],
    /// `planar`: out-of-plane force the rod's two cables cannot supply, N
    /// (`None` for the other models, whose cables carry every direction).
    pub planar_residual_n: Option<f64>,
}

const NAN3: [f64; 3] = [f64::NAN; 3];

impl Sample {
    /// Angle of the SU's load line (`r̈ + g ẑ`) from the vertical, rad: the angle the
    /// SU hangs at (the cable's in `single`, the CC-to-SU line's otherwise).
    #[inline]
    pub fn swing_rad(&self) -> f64 {
        norm2(self.su_acc_mps2[0], self.su_acc_mps2[1]).atan2(self.tension_margin_mps2)
    }

    /// Angle of the main cable from the vertical, rad.
    #[inline]
    pub fn mc_swing_rad(&self) -> f64 {
        let f = self.mc_force_on_cu_n;
        norm2(f[0], f[1]).atan2(-f[2])
    }
}

#[inline]
fn jet<const N: usize>(d: &[f64], from: usize) -> Jet<N> {
    Jet::from_derivatives(&d[from..from + N])
}

/// Solve the inverse model at one instant from the SU's derivatives `d` (orders 0..=8).
pub fn solve(model: Model, p: &ModelParams, t_s: f64, d: &Derivs) -> Sample {
    match model {
        Model::Single => solve_single(p, t_s, d),
        _ => solve_with_cc(model, p, t_s, d),
    }
}

/// The CU's position, velocity and acceleration (world x and y: m, m/s,
/// m/s²) from the SU's derivatives `d`: what [`solve`] says of the CU, the
/// same values, without the cables.
#[inline]
pub fn solve_cu(model: Model, p: &ModelParams, d: &Derivs) -> [[f64; 2]; 3] {
    let (cu_x, cu_y) = match model {
        Model::Single => {
            let c = single_cu(p, d);
            (c.cu_x, c.cu_y)
        }
        _ => {
            let c = cc_cu(model, p, d);
            (c.cu_x, c.cu_y)
        }
    };
    [
        [cu_x.value(), cu_y.value()],
        [cu_x.derivative(1), cu_y.derivative(1)],
        [cu_x.derivative(2), cu_y.derivative(2)],
    ]
}

/// `single` up to the CU (eq. 4), as jets of order 2.
struct SingleCu {
    z: Jet<3>,
    w: Jet<3>,
    ox: Jet<3>,
    oy: Jet<3>,
    cu_x: Jet<3>,
    cu_y: Jet<3>,
}

#[inline(always)]
fn single_cu(p: &ModelParams, d: &Derivs) -> SingleCu {
    let g = p.g_mps2;
    let [dx, dy, dz] = d;
    let z: Jet<3> = jet(dz, 0);
    let w: Jet<3> = jet::<3>(dz, 2).offset(g);
    let ax: Jet<3> = jet(dx, 2);
    let ay: Jet<3> = jet(dy, 2);
    let z_over_w = z.div(&w);
    // CU minus SU, horizontal (eq. 4).
    let ox = -(ax * z_over_w);
    let oy = -(ay * z_over_w);
    let cu_x = jet::<3>(dx, 0) + ox;
    let cu_y = jet::<3>(dy, 0) + oy;
    SingleCu {
        z,
        w,
        ox,
        oy,
        cu_x,
        cu_y,
    }
}

fn solve_single(p: &ModelParams, t_s: f64, d: &Derivs) -> Sample {
    let [dx, dy, dz] = d;
    let SingleCu {
        z,
        w,
        ox,
        oy,
        cu_x,
        cu_y,
    } = single_cu(p, d);
    let l = (ox * ox + oy * oy + z * z).sqrt();
    let lambda = -p.m_su_kg * w.value() / z.value();
    Sample {
        t_s,
        su_m: [dx[0], dy[0], dz[0]],
        cu_m: [cu_x.value(), cu_y.value()],
        cu_vel_mps: [cu_x.derivative(1), cu_y.derivative(1)],
        cu_acc_mps2: [cu_x.derivative(2), cu_y.derivative(2)],
        mc_length_m: l.value(),
        mc_rate_mps: l.derivative(1),
        mc_acc_mps2: l.derivative(2),
        mc_tension_n: lambda * l.value(),
        mc_force_on_cu_n: [
            -lambda * ox.value(),
            -lambda * oy.value(),
            lambda * z.value(),
        ],
        cc_m: NAN3,
        cc_acc_mps2: NAN3,
        su_acc_mps2: [dx[2], dy[2], dz[2]],
        tension_margin_mps2: w.value(),
        link_length_m: f64::NAN,
        link_rate_mps: f64::NAN,
        link_acc_mps2: f64::NAN,
        link_tension_n: None,
        oc_length_m: NAN3,
        oc_rate_mps: NAN3,
        oc_tension_n: NAN3,
        planar_residual_n: None,
    }
}

/// The models with a CC, up to the CU, as jets.
struct CcCu {
    he: f64,
    qx: Jet<5>,
    qy: Jet<5>,
    cc_x: Jet<5>,
    acc_x: Jet<3>,
    acc_y: Jet<3>,
    w3: Jet<3>,
    fx: Jet<3>,
    fy: Jet<3>,
    fz: Jet<3>,
    z_cc: Jet<3>,
    ox: Jet<3>,
    oy: Jet<3>,
    cu_x: Jet<3>,
    cu_y: Jet<3>,
    cc_y: Jet<5>,
}

#[inline(always)]
fn cc_cu(model: Model, p: &ModelParams, d: &Derivs) -> CcCu {
    let g = p.g_mps2;
    let he = p.cc_above_com_m(model);
    let [dx, dy, dz] = d;
    // CC (eq. 5) as jets of order 4, from the SU path to order 6.
    let inv_w: Jet<5> = jet::<5>(dz, 2).offset(g).recip();
    let qx = jet::<5>(dx, 2) * inv_w;
    let qy = jet::<5>(dy, 2) * inv_w;
    let cc_x = jet::<5>(dx, 0) + qx.scale(he);
    let cc_y = jet::<5>(dy, 0) + qy.scale(he);
    // CC accelerations, order 2.
    let acc_x: Jet<3> = cc_x.second_derivative();
    let acc_y: Jet<3> = cc_y.second_derivative();
    let w3: Jet<3> = jet::<3>(dz, 2).offset(g);
    // Force of the MC on the CC (eq. 6, corrected): z_CC − z = const, so z̈_CC = z̈.
    let fx = jet::<3>(dx, 2).scale(p.m_su_kg) + acc_x.scale(p.m_cc_kg);
    let fy = jet::<3>(dy, 2).scale(p.m_su_kg) + acc_y.scale(p.m_cc_kg);
    let fz = w3.scale(p.m_su_kg + p.m_cc_kg);
    let z_cc: Jet<3> = jet::<3>(dz, 0).offset(he);
    let s = z_cc.div(&fz);
    // CU minus CC, horizontal; CU at z = 0.
    let ox = -(fx * s);
    let oy = -(fy * s);
    let cc_x3: Jet<3> = cc_x.truncate();
    let cc_y3: Jet<3> = cc_y.truncate();
    let cu_x = cc_x3 + ox;
    let cu_y = cc_y3 + oy;
    CcCu {
        he,
        qx,
        qy,
        cc_x,
        acc_x,
        acc_y,
        w3,
        fx,
        fy,
        fz,
        z_cc,
        ox,
        oy,
        cu_x,
        cu_y,
        cc_y,
    }
}

fn solve_with_cc(model: Model, p: &ModelParams, t_s: f64, d: &Derivs) -> Sample {
    let g = p.g_mps2;
    let [dx, dy, dz] = d;
    let c = cc_cu(model, p, d);
    let l = (c.ox * c.ox + c.oy * c.oy + c.z_cc * c.z_cc).sqrt();
    let (fxv, fyv, fzv) = (c.fx.value(), c.fy.value(), c.fz.value());
    let f_mag = (fxv * fxv + fyv * fyv + fzv * fzv).sqrt();
    let (ax, ay, w) = (dx[2], dy[2], dz[2] + g);
    let ag_mag = (ax * ax + ay * ay + w * w).sqrt();
    let su = [dx[0], dy[0], dz[0]];
    let cc = [c.cc_x.value(), c.cc_y.value(), c.z_cc.value()];

    let mut out = Sample {
        t_s,
        su_m: su,
        cu_m: [c.cu_x.value(), c.cu_y.value()],
        cu_vel_mps: [c.cu_x.derivative(1), c.cu_y.derivative(1)],
        cu_acc_mps2: [c.cu_x.derivative(2), c.cu_y.derivative(2)],
        mc_length_m: l.value(),
        mc_rate_mps: l.derivative(1),
        mc_acc_mps2: l.derivative(2),
        mc_tension_n: f_mag,
        mc_force_on_cu_n: [-fxv, -fyv, -fzv],
        cc_m: cc,
        cc_acc_mps2: [c.acc_x.value(), c.acc_y.value(), dz[2]],
        su_acc_mps2: [ax, ay, dz[2]],
        tension_margin_mps2: w,
        link_length_m: f64::NAN,
        link_rate_mps: f64::NAN,
        link_acc_mps2: f64::NAN,
        link_tension_n: None,
        oc_length_m: NAN3,
        oc_rate_mps: NAN3,
        oc_tension_n: NAN3,
        planar_residual_n: None,
    };
    // CC to SU distance (the rigid link in `double`), with its rate and acceleration.
    let ax3: Jet<3> = jet(dx, 2);
    let ay3: Jet<3> = jet(dy, 2);
    let link = (ax3 * ax3 + ay3 * ay3 + c.w3 * c.w3)
        .sqrt()
        .div(&c.w3)
        .scale(c.he);
    out.link_length_m = link.value();
    out.link_rate_mps = link.derivative(1);
    out.link_acc_mps2 = link.derivative(2);
    let load = [p.m_su_kg * ax, p.m_su_kg * ay, p.m_su_kg * w];
    match model {
        Model::Double => {
            out.link_tension_n = Some(p.m_su_kg * ag_mag);
        }
        Model::Planar => planar_cables(&mut out, p, cc, su, load),
        Model::Spatial => spatial_cables(&mut out, p, (cc, su, load), (c.qx, c.qy), c.he),
        Model::Single => unreachable!("single has no CC"),
    }
    out
}

/// The cable from the point `a` of the SU (relative to its centre of mass
/// `su`, world axes, m) to the CC at `cc`: its length, m, and unit vector.
fn cable_to_cc(cc: [f64; 3], su: [f64; 3], a: [f64; 3]) -> (f64, [f64; 3]) {
    let v = [
        cc[0] - su[0] - a[0],
        cc[1] - su[1] - a[1],
        cc[2] - su[2] - a[2],
    ];
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (len, [v[0] / len, v[1] / len, v[2] / len])
}

/// `planar`: the rod's two cables (unit vectors from its ends to the CC), their
/// tensions carrying the load in the vertical plane of the rod, and the
/// out-of-plane residual they cannot carry.
fn planar_cables(out: &mut Sample, p: &ModelParams, cc: [f64; 3], su: [f64; 3], load: [f64; 3]) {
    let mut u = [[0.0; 3]; 2];
    for k in 0..2 {
        (out.oc_length_m[k], u[k]) = cable_to_cc(cc, su, p.rod_ends_from_com_m[k]);
    }
    let e = p.rod_axis;
    let n = [-e[1], e[0], 0.0];
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // [u1·e u2·e; u1z u2z] T = [load·e; load_z]
    let (a11, a12, a21, a22) = (dot(&u[0], &e), dot(&u[1], &e), u[0][2], u[1][2]);
    let (b1, b2) = (dot(&load, &e), load[2]);
    let det = a11 * a22 - a12 * a21;
    let t1 = (b1 * a22 - a12 * b2) / det;
    let t2 = (a11 * b2 - a21 * b1) / det;
    out.oc_tension_n[0] = t1;
    out.oc_tension_n[1] = t2;
    out.planar_residual_n = Some(dot(&load, &n) - t1 * dot(&u[0], &n) - t2 * dot(&u[1], &n));
}

/// `spatial`: the three orienting cables' lengths, rates (from the CC's motion
/// relative to the centre of mass, `he·q`) and the tensions that carry the load.
fn spatial_cables(
    out: &mut Sample,
    p: &ModelParams,
    (cc, su, load): ([f64; 3], [f64; 3], [f64; 3]),
    (qx, qy): (Jet<5>, Jet<5>),
    he: f64,
) {
    let mut u = [[0.0; 3]; 3];
    // CC minus centre of mass: (he·q, he), its rate (he·q̇, 0). A cable
    // from the attachment point `a` along `v = he·q − a` has the rate
    // `v·v̇ / |v|`, `v̇ = (he·q̇, 0)` (the derivative of `|v|`).
    let (q, q_dot) = (
        [qx.value(), qy.value()],
        [qx.derivative(1), qy.derivative(1)],
    );
    for k in 0..3 {
        let a = p.attach_from_com_m[k];
        (out.oc_length_m[k], u[k]) = cable_to_cc(cc, su, a);
        let v = [he * q[0] - a[0], he * q[1] - a[1], he - a[2]];
        let v_len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        out.oc_rate_mps[k] = he * (v[0] * q_dot[0] + v[1] * q_dot[1]) / v_len;
    }
    out.oc_tension_n = solve3_columns(&u, &load);
}

/// `√(x² + y²)` without `hypot`'s overflow care (5× faster; the plan's values are
/// far from overflow).
#[inline]
pub fn norm2(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Solve `Σ_k x_k · cols[k] = b` (3×3, Cramer's rule).
#[inline]
pub fn solve3_columns(cols: &[[f64; 3]; 3], b: &[f64; 3]) -> [f64; 3] {
    let cross = |a: &[f64; 3], b: &[f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let c12 = cross(&cols[1], &cols[2]);
    let c20 = cross(&cols[2], &cols[0]);
    let c01 = cross(&cols[0], &cols[1]);
    let inv_det = 1.0 / dot(&cols[0], &c12);
    [
        dot(b, &c12) * inv_det,
        dot(b, &c20) * inv_det,
        dot(b, &c01) * inv_det,
    ]
}
