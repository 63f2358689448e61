//! The robot: the crawler on its anchors, the winch, the main and orienting
//! cables (coloured by the plan's tension), the SU's plate and posts, the
//! fans (numbered; a failed fan dark and crossed) with their thrusts as
//! arrows, and under the SU a drop line and a shadow on the floor so its
//! height reads from any angle.

use super::{f3, DrawScene, FanMark, Layer, Shape, SuPose};
use crate::palette;
use acroboter_inputs::Scene;
use acroboter_planning::{JointState, Sample};
use acroboter_plant::SimSample;
use glam::{Mat4, Quat, Vec3};

/// Metres of arrow per newton of a fan's thrust.
pub const THRUST_M_PER_N: f32 = 0.06;

impl DrawScene {
    /// The crawler at its joints `j` (bar, grippers, telescopic arm) and the
    /// winch hanging to the CU's plane; returns where the main cable leaves the
    /// winch.
    pub(super) fn add_crawler(&mut self, scene: &Scene, j: &JointState, planned: &Sample) -> Vec3 {
        let d = scene.grid.spacing_m as f32;
        let a = f3(scene.anchor_m(j.anchor.0, j.anchor.1));
        let (s1, c1) = (j.q[0] as f32).sin_cos();
        let free = a + Vec3::new(c1, s1, 0.0) * d;
        let mid = a + Vec3::new(c1, s1, 0.0) * (0.5 * d);
        let arm_dir = Vec3::new(
            ((j.q[0] + j.q[1]) as f32).cos(),
            ((j.q[0] + j.q[1]) as f32).sin(),
            0.0,
        );
        let tip = mid + arm_dir * j.q[2] as f32;
        self.layer = Layer::Always;
        self.bar(a, free, 0.06, 0.04, palette::CRAWLER);
        self.frame_point(a);
        self.frame_point(free);
        for g in [a, free] {
            self.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.04, 0.04, 0.08),
                    Quat::IDENTITY,
                    g - Vec3::Z * 0.02,
                ),
                palette::CRAWLER,
            );
        }
        self.bar(
            mid - Vec3::Z * 0.04,
            tip - Vec3::Z * 0.04,
            0.04,
            0.03,
            palette::ARM,
        );
        let ceiling = scene.room.ceiling_offset_m as f32;
        let winch = Vec3::new(planned.cu_m[0] as f32, planned.cu_m[1] as f32, 0.0);
        self.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(
                Vec3::new(0.05, 0.05, ceiling),
                Quat::IDENTITY,
                winch + Vec3::Z * (0.5 * ceiling - 0.02),
            ),
            palette::WINCH,
        );
        self.frame_point(winch);
        self.layer = Layer::Labels;
        self.label(winch, "CU", palette::LABEL);
        self.layer = Layer::Always;
        winch
    }

    /// The main cable from the winch to the CC, the CC, and the orienting
    /// cables coloured by the plan's tension against the scene's minimum.
    pub(super) fn add_cables(&mut self, scene: &Scene, planned: &Sample, winch: Vec3, su: &SuPose) {
        self.layer = Layer::Cables;
        self.line(winch, su.cc, palette::CABLE, 2.5);
        self.layer = Layer::Always;
        if su.cc == su.centre {
            return;
        }
        self.frame_point(su.cc);
        self.mesh(
            Shape::Sphere,
            Mat4::from_scale_rotation_translation(Vec3::splat(0.03), Quat::IDENTITY, su.cc),
            palette::CC,
        );
        self.layer = Layer::Labels;
        self.label(su.cc, "CC", palette::LABEL);
        self.layer = Layer::Cables;
        let t_min = scene.limits.cable_tension_min_n;
        for (k, p) in su.attach.iter().enumerate() {
            let tension = planned.oc_tension_n[k];
            let color = if !tension.is_finite() {
                palette::CABLE
            } else if tension < t_min {
                palette::CABLE_SLACK
            } else if tension < 2.0 * t_min {
                palette::CABLE_NEAR_LIMIT
            } else {
                palette::CABLE_NOMINAL
            };
            self.line(su.cc, su.centre + *p, color, 2.0);
        }
        self.layer = Layer::Always;
    }

    /// The SU's plate, the posts up to the cables' attachments, the fans (with
    /// their thrusts where `state` has them) and a blob shadow on the floor at
    /// `floor_z`.
    pub(super) fn add_su(
        &mut self,
        scene: &Scene,
        su: &SuPose,
        state: Option<&SimSample>,
        floor_z: f32,
    ) {
        let (r, th) = (
            scene.su.plate_radius_m as f32,
            scene.su.plate_thickness_m as f32,
        );
        let (centre, attitude) = (su.centre, su.attitude);
        self.mesh(
            Shape::Cylinder,
            Mat4::from_scale_rotation_translation(Vec3::new(r, r, th), attitude, centre),
            palette::SU,
        );
        // Posts from the plate up to the orienting cables' attachment points
        // (c above the centre of mass).
        let c = scene.su.attachment_height_m as f32;
        let post = (c - 0.5 * th).max(1e-3);
        for p in &su.attach {
            let top = centre + *p;
            let base = top - attitude * Vec3::Z * post;
            self.mesh(
                Shape::Cylinder,
                Mat4::from_scale_rotation_translation(
                    Vec3::new(0.01, 0.01, post),
                    attitude,
                    (top + base) * 0.5,
                ),
                palette::FAN,
            );
        }
        self.add_fans(scene, su, state);
        for k in 0..8 {
            let a = k as f32 * std::f32::consts::FRAC_PI_4;
            self.frame_point(centre + Vec3::new(a.cos(), a.sin(), 0.0) * r);
        }
        self.layer = Layer::Labels;
        self.label(
            centre + Vec3::new(0.0, 0.0, -0.5 * th - 0.02),
            "SU",
            palette::LABEL,
        );
        // A drop line (dashed, 5 cm on, 5 cm off) and a footprint ring on the
        // floor under the SU: its height reads from any angle. Neither casts a
        // shadow (the key light's shadow falls aside, along the light).
        self.layer = Layer::DepthCues;
        let casting = std::mem::replace(&mut self.casting, false);
        let bottom = centre.z - 0.5 * th;
        let mut z = bottom;
        while z - 0.05 > floor_z {
            self.line(
                Vec3::new(centre.x, centre.y, z),
                Vec3::new(centre.x, centre.y, (z - 0.05).max(floor_z)),
                palette::DROP_LINE,
                1.5,
            );
            z -= 0.1;
        }
        self.mesh(
            Shape::Ring,
            Mat4::from_scale_rotation_translation(
                Vec3::new(r * 1.1, r * 1.1, 0.004),
                Quat::IDENTITY,
                Vec3::new(centre.x, centre.y, floor_z + 0.003),
            ),
            palette::FOOTPRINT,
        );
        self.casting = casting;
        self.layer = Layer::Always;
    }

    /// The fan ducts round the plate, each along its thrust (the tangent),
    /// numbered from 1, and the thrust as an arrow ([`THRUST_M_PER_N`]) where
    /// `state` has one.
    pub(super) fn add_fans(&mut self, scene: &Scene, su: &SuPose, state: Option<&SimSample>) {
        let th = scene.su.plate_thickness_m as f32;
        let n = scene.fans.count as usize;
        for i in 0..n {
            let ang =
                scene.fans.first_angle_rad as f32 + i as f32 * std::f32::consts::TAU / n as f32;
            let local = Vec3::new(ang.cos(), ang.sin(), 0.0) * scene.fans.radius_m as f32
                + Vec3::Z * (0.5 * th + 0.02);
            let c = su.centre + su.attitude * local;
            let tangent = su.attitude * Vec3::new(-ang.sin(), ang.cos(), 0.0);
            let rot = Quat::from_rotation_arc(Vec3::Z, tangent);
            self.layer = Layer::Always;
            self.fans.push(FanMark {
                centre_m: c.into(),
                axis: tangent.into(),
                mesh: self.meshes.len(),
            });
            self.mesh(
                Shape::Ring,
                Mat4::from_scale_rotation_translation(Vec3::new(0.035, 0.035, 0.04), rot, c),
                palette::FAN,
            );
            self.layer = Layer::Labels;
            let outward = su.attitude * Vec3::new(ang.cos(), ang.sin(), 0.0);
            self.label(c + outward * 0.07, format!("{}", i + 1), palette::LABEL);
            self.layer = Layer::Forces;
            if let Some(s) = state {
                let f = s.fan_thrust_n.get(i).copied().unwrap_or(0.0) as f32;
                if f.abs() > 1e-3 {
                    self.arrow(c, tangent * f * THRUST_M_PER_N, palette::THRUST, 3.0);
                }
            }
        }
        self.layer = Layer::Always;
    }

    /// Draw the fans in `failed` (0-based) dark, with a cross over each.
    pub fn mark_failed_fans(&mut self, failed: &[usize]) {
        for &i in failed {
            let Some(f) = self.fans.get(i).copied() else {
                continue;
            };
            if let Some(m) = self.meshes.get_mut(f.mesh) {
                m.color = palette::FAN_FAILED;
            }
            let (c, axis) = (Vec3::from(f.centre_m), Vec3::from(f.axis));
            let (u, v) = axis.any_orthonormal_pair();
            let r = 0.06;
            self.layer = Layer::Always;
            self.on_top = true;
            self.line(c - (u + v) * r, c + (u + v) * r, palette::FAILED_CROSS, 3.0);
            self.line(c - (u - v) * r, c + (u - v) * r, palette::FAILED_CROSS, 3.0);
            self.on_top = false;
        }
    }
}
