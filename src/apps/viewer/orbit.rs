//! Camera control and picking for the 3D view, in plain math (no egui, no GPU).
//!
//! Screen positions are in points relative to the view's top-left corner and the
//! view's size in points; the image is drawn at `size × pixels_per_point`, so the
//! same numbers hold on any screen scale. Orbit turns the camera about its target
//! (yaw about world z, pitch clamped short of the poles), pan moves the target in
//! the view plane by exactly what is under the cursor, zoom scales the distance
//! and moves the target towards the point under the cursor, so that point stays put.

use crate::draw::Camera;
use glam::{Vec2, Vec3, Vec4Swizzles};

/// Radians of orbit per point dragged.
pub(crate) const ORBIT_RAD_PER_PT: f32 = 0.008;
const PITCH_LIMIT_RAD: f32 = 1.54;

/// A ray in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Ray {
    /// Where the ray starts (on the near plane), world frame, m.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// Where the ray meets the horizontal plane `z = z0` (None when parallel or behind).
    pub fn hit_horizontal(&self, z0: f32) -> Option<Vec3> {
        if self.dir.z.abs() < 1e-6 {
            return None;
        }
        let s = (z0 - self.origin.z) / self.dir.z;
        (s > 0.0).then(|| self.origin + self.dir * s)
    }

    /// The height on the vertical line through `at` closest to the ray.
    pub fn closest_z_on_vertical(&self, at: Vec3) -> f32 {
        // Closest points of two lines: p(s) = o + s d, q(u) = at + u ẑ.
        let w = self.origin - at;
        let (a, b, c) = (self.dir.dot(self.dir), self.dir.z, 1.0);
        let (d, e) = (self.dir.dot(w), w.z);
        let den = a * c - b * b;
        if den.abs() < 1e-9 {
            return at.z;
        }
        let u = (a * e - b * d) / den;
        at.z + u
    }

    /// Where the ray meets the plane through `p` facing `normal`.
    pub fn hit_plane(&self, p: Vec3, normal: Vec3) -> Option<Vec3> {
        let den = self.dir.dot(normal);
        if den.abs() < 1e-9 {
            return None;
        }
        let s = (p - self.origin).dot(normal) / den;
        (s > 0.0).then(|| self.origin + self.dir * s)
    }
}

/// The camera's projection for a view of `size_pt` points.
pub(crate) fn project(camera: &Camera, size_pt: Vec2, world: Vec3) -> Option<Vec2> {
    let m = camera.clip_from_world(size_pt.x / size_pt.y.max(1.0));
    let c = m * world.extend(1.0);
    if c.w <= 1e-6 {
        return None;
    }
    let ndc = c.xy() / c.w;
    Some(Vec2::new(
        (ndc.x * 0.5 + 0.5) * size_pt.x,
        (0.5 - ndc.y * 0.5) * size_pt.y,
    ))
}

/// The ray through the view position `at_pt`.
pub(crate) fn ray(camera: &Camera, size_pt: Vec2, at_pt: Vec2) -> Ray {
    let inv = camera
        .clip_from_world(size_pt.x / size_pt.y.max(1.0))
        .inverse();
    let ndc = Vec2::new(
        at_pt.x / size_pt.x.max(1.0) * 2.0 - 1.0,
        1.0 - at_pt.y / size_pt.y.max(1.0) * 2.0,
    );
    let near = inv * ndc.extend(0.0).extend(1.0);
    let far = inv * ndc.extend(1.0).extend(1.0);
    let (near, far) = (near.xyz() / near.w, far.xyz() / far.w);
    Ray {
        origin: near,
        dir: (far - near).normalize_or(Vec3::NEG_Z),
    }
}

/// Orbit by a drag of `delta_pt` points.
pub(crate) fn orbit(camera: &mut Camera, delta_pt: Vec2) {
    camera.yaw_rad -= delta_pt.x * ORBIT_RAD_PER_PT;
    camera.pitch_rad =
        (camera.pitch_rad + delta_pt.y * ORBIT_RAD_PER_PT).clamp(-PITCH_LIMIT_RAD, PITCH_LIMIT_RAD);
}

/// World metres per point at the target's distance.
fn metres_per_pt(camera: &Camera, size_pt: Vec2) -> f32 {
    2.0 * camera.distance * (0.5 * camera.fov_y_rad).tan() / size_pt.y.max(1.0)
}

/// Pan so that what was under the cursor follows a drag of `delta_pt`.
pub(crate) fn pan(camera: &mut Camera, size_pt: Vec2, delta_pt: Vec2) {
    let k = metres_per_pt(camera, size_pt);
    let view = camera.world_from_view();
    let right = view.x_axis.xyz();
    let up = view.y_axis.xyz();
    camera.target += (-right * delta_pt.x + up * delta_pt.y) * k;
}

/// Zoom by `steps` (positive: closer; one wheel notch is about 1) towards the
/// view position `at_pt`.
pub(crate) fn zoom(camera: &mut Camera, size_pt: Vec2, at_pt: Vec2, steps: f32) {
    let factor = (-steps * 0.15).exp().clamp(0.2, 5.0);
    let new_distance = (camera.distance * factor).clamp(0.05, 500.0);
    let factor = new_distance / camera.distance;
    // The point under the cursor on the plane through the target facing the camera.
    let r = ray(camera, size_pt, at_pt);
    let normal = (camera.eye() - camera.target).normalize_or(Vec3::Z);
    if let Some(p) = r.hit_plane(camera.target, normal) {
        camera.target = p + (camera.target - p) * factor;
    }
    camera.distance = new_distance;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draw::CameraPreset;

    fn cam() -> Camera {
        Camera::preset(
            CameraPreset::Iso,
            ([-2.0, -2.0, -2.0], [2.0, 2.0, 0.5]),
            [0.0; 3],
        )
    }

    #[test]
    fn a_ray_through_a_projected_point_passes_through_it() {
        let c = cam();
        let size = Vec2::new(800.0, 500.0);
        let p = Vec3::new(0.4, -0.3, -0.8);
        let s = project(&c, size, p).unwrap();
        let r = ray(&c, size, s);
        let q = r.origin + r.dir * (p - r.origin).dot(r.dir);
        assert!(
            (q - p).length() < 1e-4,
            "ray misses {p} by {}",
            (q - p).length()
        );
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor() {
        let mut c = cam();
        let size = Vec2::new(800.0, 500.0);
        let at = Vec2::new(600.0, 150.0);
        let normal = (c.eye() - c.target).normalize();
        let p = ray(&c, size, at).hit_plane(c.target, normal).unwrap();
        zoom(&mut c, size, at, 3.0);
        let s = project(&c, size, p).unwrap();
        assert!((s - at).length() < 0.05, "the point moved from {at} to {s}");
    }

    #[test]
    fn pan_moves_the_target_with_the_cursor() {
        let mut c = cam();
        let size = Vec2::new(800.0, 500.0);
        let before = project(&c, size, Vec3::ZERO).unwrap();
        pan(&mut c, size, Vec2::new(30.0, -12.0));
        let after = project(&c, size, Vec3::ZERO).unwrap();
        let moved = after - before;
        assert!(
            (moved - Vec2::new(30.0, -12.0)).length() < 0.5,
            "the origin moved by {moved} points for a 30, -12 drag"
        );
    }

    #[test]
    fn vertical_drag_height_is_where_the_ray_passes_the_line() {
        let c = cam();
        let size = Vec2::new(800.0, 500.0);
        let at = Vec3::new(0.2, 0.1, -0.5);
        let s = project(&c, size, at).unwrap();
        let z = ray(&c, size, s).closest_z_on_vertical(Vec3::new(0.2, 0.1, 0.0));
        assert!((z + 0.5).abs() < 1e-3, "z = {z}");
    }
}
