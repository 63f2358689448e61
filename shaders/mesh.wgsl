// Instanced meshes (boxes, cylinders, spheres, rings) lit by one directional
// light with an ambient term. Positions in world metres, z up.

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_dir: vec4<f32>,   // towards the light, world frame (w unused)
    ambient: vec4<f32>,     // x: ambient strength
    viewport: vec4<f32>,    // width, height (px)
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};

fn vertex(v: VertexIn) -> VertexOut {
    let world_from_local = mat4x4<f32>(v.m0, v.m1, v.m2, v.m3);
    let world = world_from_local * vec4<f32>(v.position, 1.0);
    // Normals: the instances scale non-uniformly, so use the inverse transpose of
    // the linear part (its columns divided by their squared lengths).
    let c0 = world_from_local[0].xyz;
    let c1 = world_from_local[1].xyz;
    let c2 = world_from_local[2].xyz;
    let n = c0 * (v.normal.x / max(dot(c0, c0), 1e-12))
          + c1 * (v.normal.y / max(dot(c1, c1), 1e-12))
          + c2 * (v.normal.z / max(dot(c2, c2), 1e-12));
    var out: VertexOut;
    out.clip = frame.clip_from_world * world;
    out.normal = normalize(n);
    out.color = v.color;
    return out;
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return vertex(v);
}

// Drawn in front of everything else (the viewer's gizmo): the depth squeezed
// into the nearest 0.2 % of the range, so overlays still hide one another
// in their own order of depth.
@vertex
fn vs_on_top(v: VertexIn) -> VertexOut {
    var out = vertex(v);
    out.clip.z = out.clip.z * 0.002;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let l = normalize(frame.light_dir.xyz);
    let diffuse = abs(dot(normalize(in.normal), l));
    let shade = frame.ambient.x + (1.0 - frame.ambient.x) * diffuse;
    return vec4<f32>(in.color.rgb * shade, in.color.a);
}
