//! The renderer's procedural meshes, as triangle lists in their local frames.
//!
//! Each [`Shape`] is built once from rings and quads (32 facets around, the
//! sphere 8 × 16) with flat per-face normals, except the sphere's smooth ones;
//! the renderer uploads them when it starts and draws them instanced.

use acroboter_draw::Shape;
use glam::Vec3;

/// One mesh vertex: position and normal in the shape's local frame.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
}

/// The shapes in the order the renderer keeps their meshes and draws them.
pub(crate) const SHAPES: [Shape; 4] = [Shape::Box, Shape::Cylinder, Shape::Sphere, Shape::Ring];

/// Facets around the cylinder and the fan duct.
const SEG: usize = 32;

fn push_tri(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, c: Vec3, n: Vec3) {
    for p in [a, b, c] {
        out.push(Vertex {
            position: p.into(),
            normal: n.into(),
        });
    }
}

fn push_quad(out: &mut Vec<Vertex>, a: Vec3, b: Vec3, c: Vec3, d: Vec3, n: Vec3) {
    push_tri(out, a, b, c, n);
    push_tri(out, a, c, d, n);
}

/// The point at facet `k` of the ring of radius `r` at height `z`.
fn ring(r: f32, z: f32, k: usize) -> Vec3 {
    let a = k as f32 * std::f32::consts::TAU / SEG as f32;
    Vec3::new(r * a.cos(), r * a.sin(), z)
}

/// Triangles of a procedural mesh.
pub(crate) fn mesh_vertices(shape: Shape) -> Vec<Vertex> {
    let mut v = Vec::new();
    match shape {
        Shape::Box => unit_box(&mut v),
        Shape::Cylinder => cylinder(&mut v),
        Shape::Ring => duct(&mut v),
        Shape::Sphere => sphere(&mut v),
    }
    v
}

/// The unit cube centred on the origin: two faces per axis.
fn unit_box(v: &mut Vec<Vertex>) {
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let mut n = Vec3::ZERO;
            n[axis] = sign;
            let (u, w) = (
                Vec3::from(match axis {
                    0 => [0.0, 1.0, 0.0],
                    1 => [0.0, 0.0, 1.0],
                    _ => [1.0, 0.0, 0.0],
                }),
                Vec3::from(match axis {
                    0 => [0.0, 0.0, 1.0],
                    1 => [1.0, 0.0, 0.0],
                    _ => [0.0, 1.0, 0.0],
                }),
            );
            let c = n * 0.5;
            push_quad(
                v,
                c - u * 0.5 - w * 0.5,
                c + u * 0.5 - w * 0.5,
                c + u * 0.5 + w * 0.5,
                c - u * 0.5 + w * 0.5,
                n,
            );
        }
    }
}

/// Radius 1, height 1 along z, centred: the side and both caps.
fn cylinder(v: &mut Vec<Vertex>) {
    for k in 0..SEG {
        let (a0, a1) = (ring(1.0, -0.5, k), ring(1.0, -0.5, k + 1));
        let (b0, b1) = (ring(1.0, 0.5, k), ring(1.0, 0.5, k + 1));
        let n = (ring(1.0, 0.0, k) + ring(1.0, 0.0, k + 1)).normalize();
        push_quad(v, a0, a1, b1, b0, n);
        push_tri(v, Vec3::new(0.0, 0.0, 0.5), b0, b1, Vec3::Z);
        push_tri(v, Vec3::new(0.0, 0.0, -0.5), a1, a0, -Vec3::Z);
    }
}

/// The fan duct: a tube of outer radius 1, inner 0.8, height 1 along z.
fn duct(v: &mut Vec<Vertex>) {
    for k in 0..SEG {
        let n = (ring(1.0, 0.0, k) + ring(1.0, 0.0, k + 1)).normalize();
        push_quad(
            v,
            ring(1.0, -0.5, k),
            ring(1.0, -0.5, k + 1),
            ring(1.0, 0.5, k + 1),
            ring(1.0, 0.5, k),
            n,
        );
        push_quad(
            v,
            ring(0.8, 0.5, k),
            ring(0.8, 0.5, k + 1),
            ring(0.8, -0.5, k + 1),
            ring(0.8, -0.5, k),
            -n,
        );
        push_quad(
            v,
            ring(0.8, 0.5, k),
            ring(1.0, 0.5, k),
            ring(1.0, 0.5, k + 1),
            ring(0.8, 0.5, k + 1),
            Vec3::Z,
        );
        push_quad(
            v,
            ring(0.8, -0.5, k + 1),
            ring(1.0, -0.5, k + 1),
            ring(1.0, -0.5, k),
            ring(0.8, -0.5, k),
            -Vec3::Z,
        );
    }
}

/// The unit sphere, smooth-shaded.
fn sphere(v: &mut Vec<Vertex>) {
    const LAT: usize = 8;
    // Spheres are small here (anchors, the CC, the target): 8 × 16 facets.
    const LON: usize = 16;
    let p = |i: usize, k: usize| {
        let th = i as f32 * std::f32::consts::PI / LAT as f32;
        let ph = k as f32 * std::f32::consts::TAU / LON as f32;
        Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())
    };
    for i in 0..LAT {
        for k in 0..LON {
            let (a, b, c, d) = (p(i, k), p(i + 1, k), p(i + 1, k + 1), p(i, k + 1));
            for (x, y, z) in [(a, b, c), (a, c, d)] {
                for q in [x, y, z] {
                    v.push(Vertex {
                        position: q.into(),
                        normal: q.into(),
                    });
                }
            }
        }
    }
}
