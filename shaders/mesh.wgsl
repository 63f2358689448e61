// Instanced meshes (boxes, cylinders, spheres, rings) lit by a directional
// key light with a shadow map (percentage-closer filtered) and a hemisphere
// light (sky above, ground below). Positions in world metres, z up.

struct Frame {
    clip_from_world: mat4x4<f32>,
    light_clip_from_world: mat4x4<f32>, // the shadow map's clip space
    light_dir: vec4<f32>,   // towards the key light, world frame; w: its strength
    sky: vec4<f32>,         // hemisphere colour from above (rgb)
    ground: vec4<f32>,      // hemisphere colour from below (rgb)
    shadow: vec4<f32>,      // filter reach u, v; depth bias; on (1) / off (0)
    viewport: vec4<f32>,    // width, height (px), line width scale
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var shadow_map: texture_depth_2d;
@group(1) @binding(1) var shadow_sampler: sampler_comparison;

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
    // Where the point lands in the shadow map: u, v and depth (the light's
    // projection is orthographic, so this is linear in the world position and
    // interpolates exactly; worked out per vertex, not per fragment).
    @location(2) light: vec3<f32>,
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
    // Offset along the normal, towards the light (the ducts are open tubes,
    // lit from both sides), against self-shadowing.
    let towards = select(-out.normal, out.normal, dot(out.normal, frame.light_dir.xyz) >= 0.0);
    let p = frame.light_clip_from_world * vec4<f32>(world.xyz + towards * 0.002, 1.0);
    out.light = vec3<f32>(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5, p.z - frame.shadow.z);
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

// The share of the key light reaching a point at `light` in the shadow map
// (u, v, biased depth; 1 lit, 0 in shadow): one filtered comparison of 2×2
// texels, so edges are soft. Outside the map's box the point is lit.
fn key_light_visibility(light: vec3<f32>) -> f32 {
    if (any(light.xy < vec2<f32>(0.0)) || any(light.xy > vec2<f32>(1.0)) || light.z > 1.0) {
        return 1.0;
    }
    return textureSampleCompareLevel(shadow_map, shadow_sampler, light.xy, light.z);
}

fn lit_colour(color: vec4<f32>, n: vec3<f32>, facing: f32, visible: f32) -> vec4<f32> {
    let hemisphere = mix(frame.ground.rgb, frame.sky.rgb, 0.5 + 0.5 * n.z);
    let key = frame.light_dir.w * abs(facing) * visible;
    return vec4<f32>(color.rgb * (hemisphere + vec3<f32>(key)), color.a);
}

// Without shadows (and the overlays, which are never shadowed).
@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let facing = dot(n, normalize(frame.light_dir.xyz));
    return lit_colour(in.color, n, facing, 1.0);
}

// With the key light's shadow map.
@fragment
fn fs_shadowed(in: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let facing = dot(n, normalize(frame.light_dir.xyz));
    return lit_colour(in.color, n, facing, key_light_visibility(in.light));
}
