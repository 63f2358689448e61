// Thick lines: each instance is a segment (a, b) drawn as a screen-space quad
// `width_px` wide, flat coloured. Positions in world metres.

// The renderer's frame block (the mesh shader's layout); the shadow pass
// binds the light's block instead, whose viewport is the shadow map's and whose
// width scale widens the cables' shadows.
struct Frame {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>,
    light_dir: vec4<f32>,
    sky: vec4<f32>,
    ground: vec4<f32>,
    shadow: vec4<f32>,
    viewport: vec4<f32>,    // width, height (px), line width scale
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct SegmentIn {
    @location(0) a: vec4<f32>,      // xyz, w: width in pixels
    @location(1) b: vec4<f32>,
    @location(2) color: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

fn vertex(vi: u32, s: SegmentIn) -> VertexOut {
    // Two triangles: corners (end, side) = (0,-1) (1,-1) (1,1) (0,-1) (1,1) (0,1).
    var ends = array<f32, 6>(0.0, 1.0, 1.0, 0.0, 1.0, 0.0);
    var sides = array<f32, 6>(-1.0, -1.0, 1.0, -1.0, 1.0, 1.0);
    let ca = frame.clip_from_world * vec4<f32>(s.a.xyz, 1.0);
    let cb = frame.clip_from_world * vec4<f32>(s.b.xyz, 1.0);
    let wa = max(ca.w, 1e-4);
    let wb = max(cb.w, 1e-4);
    let px = frame.viewport.xy;
    let sa = ca.xy / wa * px * 0.5;
    let sb = cb.xy / wb * px * 0.5;
    var d = sb - sa;
    if (dot(d, d) < 1e-8) {
        d = vec2<f32>(1.0, 0.0);
    }
    let n = normalize(vec2<f32>(-d.y, d.x));
    let e = ends[vi];
    let c = mix(ca, cb, e);
    let w = max(c.w, 1e-4);
    let offset_px = n * sides[vi] * 0.5 * s.a.w * frame.viewport.z;
    var out: VertexOut;
    out.clip = vec4<f32>(c.xy + offset_px / (px * 0.5) * w, c.z, c.w);
    out.color = s.color;
    return out;
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, s: SegmentIn) -> VertexOut {
    return vertex(vi, s);
}

// Drawn in front of everything else (the viewer's gizmo): the depth squeezed
// into the nearest 0.2 % of the range, so overlays still hide one another
// in their own order of depth.
@vertex
fn vs_on_top(@builtin(vertex_index) vi: u32, s: SegmentIn) -> VertexOut {
    var out = vertex(vi, s);
    out.clip.z = out.clip.z * 0.002;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color;
}
