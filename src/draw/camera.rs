//! Camera math as plain data: an orbit camera, its presets, and the matrices
//! the renderer and the viewer's picking both use (no GPU types).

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
}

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
    /// A preset framing the room given by `bounds` around `focus`.
    pub fn preset(preset: CameraPreset, bounds: ([f32; 3], [f32; 3]), focus: [f32; 3]) -> Camera {
        let (lo, hi) = (Vec3::from(bounds.0), Vec3::from(bounds.1));
        let size = (hi - lo).length();
        let focus = Vec3::from(focus);
        let (yaw, pitch, dist) = match preset {
            CameraPreset::Iso => (-0.9, 0.55, 0.55 * size),
            CameraPreset::Top => (-std::f32::consts::FRAC_PI_2, 1.55, 0.75 * size),
            CameraPreset::Front => (-std::f32::consts::FRAC_PI_2, 0.25, 0.6 * size),
            CameraPreset::Side => (0.0, 0.25, 0.6 * size),
        };
        Camera {
            target: focus,
            distance: dist,
            yaw_rad: yaw,
            pitch_rad: pitch,
            fov_y_rad: 50f32.to_radians(),
        }
    }

    /// A preset looking at a point between the SU and the room's centre, so both
    /// the robot and the room stay in the picture.
    pub fn framing(preset: CameraPreset, scene: &DrawScene) -> Camera {
        let (lo, hi) = (Vec3::from(scene.bounds_m.0), Vec3::from(scene.bounds_m.1));
        let centre = (lo + hi) * 0.5;
        let su = Vec3::from(scene.su_centre_m);
        let focus = su * 0.6 + centre * 0.4;
        Camera::preset(preset, scene.bounds_m, focus.into())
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
        let near = (self.distance * 0.01).max(0.01);
        let far = self.distance * 10.0 + 10.0;
        glam::camera::rh::proj::directx::perspective(self.fov_y_rad, aspect, near, far)
            * self.world_from_view().inverse()
    }
}
