//! Camera math as plain data: an orbit camera, its presets, and the matrices
//! the renderer and the viewer's picking both use (no GPU types).
//!
//! A preset frames the subject (the robot and its plan, [`DrawScene::subject_bounds_m`]),
//! not the room: the camera looks at the subject's centre from the preset's
//! angles, at the distance where every corner of the subject's box falls
//! inside [`FRAME_FILL`] of the image's half-width and half-height. An
//! orthographic camera has the same eye, target and zoom (its half-height is
//! the perspective view's at the target's distance), so picking, pan and zoom
//! work the same in both.

use super::DrawScene;
use glam::{Mat4, Vec3};

/// An orbit camera about `target`: `yaw` from +x about z, `pitch` above the
/// horizontal, at `distance`; `world_from_view` and `clip_from_world` named as such.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// The point the camera orbits and looks at, world frame, m.
    pub target: Vec3,
    /// From the target to the eye, m.
    pub distance: f32,
    /// The eye's direction from the target, from +x about z, rad.
    pub yaw_rad: f32,
    /// The eye's elevation above the target's horizontal plane, rad.
    pub pitch_rad: f32,
    /// The vertical field of view, rad.
    pub fov_y_rad: f32,
    /// An orthographic projection (parallel lines stay parallel; the image's
    /// half-height is `distance · tan(fov_y / 2)`).
    pub orthographic: bool,
}

/// The share of the image's half-width and half-height a framed subject may
/// fill (the rest is margin).
pub const FRAME_FILL: f32 = 0.86;

crate::inputs::kind_enum!(
    /// Camera presets.
    CameraPreset, "camera", {
        Iso => "iso", "From above a corner, looking down at 30°.";
        Top => "top", "From straight above.";
        Front => "front", "From the front (−y), looking along +y.";
        Side => "side", "From the side (+x), looking along −x.";
    }
);

impl Camera {
    /// The preset's angles (yaw, pitch), rad: axis-aligned when `orthographic`.
    pub fn preset_angles(preset: CameraPreset, orthographic: bool) -> (f32, f32) {
        use std::f32::consts::FRAC_PI_2;
        let level = if orthographic { 0.0 } else { 0.25 };
        match preset {
            CameraPreset::Iso => (-0.9, 0.55),
            CameraPreset::Top => (-FRAC_PI_2, if orthographic { FRAC_PI_2 } else { 1.55 }),
            CameraPreset::Front => (-FRAC_PI_2, level),
            CameraPreset::Side => (0.0, level),
        }
    }

    /// A preset framing the room given by `bounds` around `focus`.
    pub fn preset(preset: CameraPreset, bounds: ([f32; 3], [f32; 3]), focus: [f32; 3]) -> Camera {
        let (lo, hi) = (Vec3::from(bounds.0), Vec3::from(bounds.1));
        let size = (hi - lo).length();
        let (yaw, pitch) = Camera::preset_angles(preset, false);
        let dist = match preset {
            CameraPreset::Iso => 0.55 * size,
            CameraPreset::Top => 0.75 * size,
            CameraPreset::Front | CameraPreset::Side => 0.6 * size,
        };
        Camera {
            target: Vec3::from(focus),
            distance: dist,
            yaw_rad: yaw,
            pitch_rad: pitch,
            fov_y_rad: 50f32.to_radians(),
            orthographic: false,
        }
    }

    /// The camera at `yaw` and `pitch` that frames the box `subject` (min and
    /// max corners, world frame, m) in an image of `aspect` = width / height.
    pub fn fit(
        subject: ([f32; 3], [f32; 3]),
        yaw_rad: f32,
        pitch_rad: f32,
        orthographic: bool,
        aspect: f32,
    ) -> Camera {
        let (lo, hi) = (Vec3::from(subject.0), Vec3::from(subject.1));
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo.cmple(hi).all() {
            (lo, hi)
        } else {
            (Vec3::splat(-1.0), Vec3::splat(1.0))
        };
        let centre = (lo + hi) * 0.5;
        let mut cam = Camera {
            target: centre,
            distance: 1.0,
            yaw_rad,
            pitch_rad,
            fov_y_rad: 50f32.to_radians(),
            orthographic,
        };
        let view = cam.world_from_view();
        let (right, up, back) = (
            view.x_axis.truncate(),
            view.y_axis.truncate(),
            view.z_axis.truncate(),
        );
        let ty = (0.5 * cam.fov_y_rad).tan() * FRAME_FILL;
        let tx = ty * aspect.max(1e-3);
        let mut distance: f32 = 0.1;
        for k in 0..8 {
            let corner = Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let r = corner - centre;
            let (x, y, z) = (r.dot(right).abs(), r.dot(up).abs(), r.dot(back));
            // Perspective: the corner at depth (distance − z) must fall inside
            // the fill; orthographic: only the half-height counts, at the target.
            let need = if orthographic {
                (x / tx).max(y / ty)
            } else {
                z + (x / tx).max(y / ty)
            };
            distance = distance.max(need);
        }
        cam.distance = distance.clamp(0.1, 500.0);
        cam
    }

    /// A preset framing what `scene` shows: the robot and its plan
    /// ([`DrawScene::subject_bounds_m`]) in an image of `aspect`.
    pub fn framing(preset: CameraPreset, scene: &DrawScene, aspect: f32) -> Camera {
        Camera::framing_with(preset, scene, aspect, false)
    }

    /// As [`Camera::framing`], orthographic when `orthographic`.
    pub fn framing_with(
        preset: CameraPreset,
        scene: &DrawScene,
        aspect: f32,
        orthographic: bool,
    ) -> Camera {
        let (yaw, pitch) = Camera::preset_angles(preset, orthographic);
        Camera::fit(scene.subject_bounds_m, yaw, pitch, orthographic, aspect)
    }

    /// Where the camera is, world frame.
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        self.target + Vec3::new(cp * cy, cp * sy, sp) * self.distance
    }

    /// The camera's pose: view space (x right, y up, looking along −z) to world.
    pub fn world_from_view(&self) -> Mat4 {
        let up = if self.pitch_rad.abs() > 1.5 {
            Vec3::Y
        } else {
            Vec3::Z
        };
        glam::camera::rh::view::look_at_mat4(self.eye(), self.target, up).inverse()
    }

    /// World to clip space for an image of `aspect` = width / height (wgpu's 0…1 depth).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let far = self.distance * 10.0 + 10.0;
        let proj = if self.orthographic {
            // The same zoom as the perspective view at the target; the near
            // plane well behind the eye, so zooming in clips nothing.
            let h = self.distance * (0.5 * self.fov_y_rad).tan();
            let w = h * aspect;
            glam::camera::rh::proj::directx::orthographic(-w, w, -h, h, -far, far)
        } else {
            let near = (self.distance * 0.01).max(0.01);
            glam::camera::rh::proj::directx::perspective(self.fov_y_rad, aspect, near, far)
        };
        proj * self.world_from_view().inverse()
    }
}
