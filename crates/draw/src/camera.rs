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

acroboter_inputs::kind_enum!(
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

/// Where a headless frame is seen from: a preset that frames the subject,
/// or a fixed shot (the same eye, target and field of view across runs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraShot {
    /// A preset, framing the robot and its move.
    Preset(CameraPreset),
    /// A fixed camera.
    Fixed {
        /// The eye, world frame, m.
        eye_m: [f32; 3],
        /// What it looks at, world frame, m.
        target_m: [f32; 3],
        /// The vertical field of view, degrees.
        fov_deg: f32,
    },
}

/// The default field of view of a fixed shot, degrees (the presets').
pub const DEFAULT_FOV_DEG: f32 = 50.0;

impl std::fmt::Display for CameraShot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CameraShot::Preset(p) => write!(f, "{p}"),
            CameraShot::Fixed {
                eye_m: e,
                target_m: t,
                fov_deg,
            } => write!(
                f,
                "eye={},{},{};target={},{},{};fov={fov_deg}",
                e[0], e[1], e[2], t[0], t[1], t[2]
            ),
        }
    }
}

impl std::str::FromStr for CameraShot {
    type Err = String;

    /// `iso`, `top`, `front`, `side`, or `eye=X,Y,Z;target=X,Y,Z[;fov=DEG]`
    /// (m and degrees; the fov 1 … 170°, the eye apart from the target).
    fn from_str(text: &str) -> Result<CameraShot, String> {
        let text = text.trim();
        if !text.contains('=') {
            return text
                .parse::<CameraPreset>()
                .map(CameraShot::Preset)
                .map_err(|_| {
                    format!(
                        "`{text}`: expected a preset (iso, top, front, side) or eye=X,Y,Z;target=X,Y,Z[;fov=DEG]"
                    )
                });
        }
        let (mut eye, mut target, mut fov) = (None, None, DEFAULT_FOV_DEG);
        for part in text.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("`{part}`: expected KEY=VALUE (eye, target, fov)"))?;
            let point = |v: &str| -> Result<[f32; 3], String> {
                let xs: Vec<f32> = v
                    .split(',')
                    .map(|x| x.trim().parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("`{key}` = `{v}`: expected three numbers X,Y,Z in m"))?;
                match xs[..] {
                    [x, y, z] if xs.iter().all(|a| a.is_finite() && a.abs() <= 1e4) => {
                        Ok([x, y, z])
                    }
                    _ => Err(format!(
                        "`{key}` = `{v}`: expected three finite numbers X,Y,Z in m (each within ±10 km)"
                    )),
                }
            };
            match key.trim() {
                "eye" => eye = Some(point(value)?),
                "target" => target = Some(point(value)?),
                "fov" => {
                    fov = value
                        .trim()
                        .parse::<f32>()
                        .ok()
                        .filter(|f| (1.0..=170.0).contains(f))
                        .ok_or_else(|| {
                            format!("`fov` = `{value}`: expected degrees from 1 to 170")
                        })?
                }
                other => return Err(format!("`{other}`: unknown; expected eye, target or fov")),
            }
        }
        let (Some(eye_m), Some(target_m)) = (eye, target) else {
            return Err(format!(
                "`{text}`: a fixed shot needs both eye= and target="
            ));
        };
        if (Vec3::from(eye_m) - Vec3::from(target_m)).length() < 1e-3 {
            return Err(format!(
                "`{text}`: the eye must be apart from the target (by 1 mm at least)"
            ));
        }
        Ok(CameraShot::Fixed {
            eye_m,
            target_m,
            fov_deg: fov,
        })
    }
}

impl Camera {
    /// A camera at `eye_m` looking at `target_m` with a vertical field of view
    /// of `fov_deg` (perspective).
    pub fn look_from(eye_m: [f32; 3], target_m: [f32; 3], fov_deg: f32) -> Camera {
        let (eye, target) = (Vec3::from(eye_m), Vec3::from(target_m));
        let d = eye - target;
        let distance = d.length().max(1e-3);
        Camera {
            target,
            distance,
            yaw_rad: d.y.atan2(d.x),
            pitch_rad: (d.z / distance).clamp(-1.0, 1.0).asin(),
            fov_y_rad: fov_deg.to_radians(),
            orthographic: false,
        }
    }

    /// The camera of `shot` for a run whose subject (over all its frames) is
    /// `subject` in images of `aspect`: a preset frames it, a fixed shot
    /// ignores it (orthographic only for presets).
    pub fn for_shot(
        shot: CameraShot,
        subject: ([f32; 3], [f32; 3]),
        aspect: f32,
        orthographic: bool,
    ) -> Camera {
        match shot {
            CameraShot::Preset(p) => {
                let (yaw, pitch) = Camera::preset_angles(p, orthographic);
                Camera::fit(subject, yaw, pitch, orthographic, aspect)
            }
            CameraShot::Fixed {
                eye_m,
                target_m,
                fov_deg,
            } => Camera::look_from(eye_m, target_m, fov_deg),
        }
    }
}

/// The smallest box holding both `a` and `b` (min and max corners).
pub fn union_bounds(a: ([f32; 3], [f32; 3]), b: ([f32; 3], [f32; 3])) -> ([f32; 3], [f32; 3]) {
    (
        Vec3::from(a.0).min(Vec3::from(b.0)).into(),
        Vec3::from(a.1).max(Vec3::from(b.1)).into(),
    )
}
