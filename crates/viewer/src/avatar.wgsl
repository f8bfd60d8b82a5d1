// The viewer's GPU shading: the same lights, ambient term and Schlick highlights as the
// CPU renderer (crates/render/src/shade.rs), so both paths look alike.

struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: direction towards the light (world space); w: intensity.
    light_dir: array<vec4<f32>, 3>,
    // xyz: half vector towards the viewer.
    light_half: array<vec4<f32>, 3>,
    // xyz: towards the viewer; w: ambient.
    toward_viewer: vec4<f32>,
    // Background gradient (linear), top and bottom.
    bg_top: vec4<f32>,
    bg_bottom: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
    // x: specular factor (0.04 + specular), y: highlight exponent.
    @location(3) material: vec2<f32>,
    // Texture coordinates (t = 1 is the image's first row), and the texture's rectangle
    // in the atlas (texels; width 0: untextured).
    @location(4) uv: vec2<f32>,
    @location(5) rect: vec4<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) colour: vec3<f32>,
    @location(2) material: vec2<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) @interpolate(flat) rect: vec4<f32>,
};

@group(0) @binding(2) var atlas: texture_2d<f32>;

// The texture's colour (linear) at `uv`, bilinear, repeating, as the CPU renderer samples.
fn texel(rect: vec4<f32>, uv: vec2<f32>) -> vec3<f32> {
    let st = vec2<f32>(fract(uv.x), fract(1.0 - uv.y)) * rect.zw - 0.5;
    let f = floor(st);
    let a = st - f;
    let lo = vec2<i32>(rect.xy);
    let hi = lo + vec2<i32>(rect.zw) - 1;
    let p0 = clamp(vec2<i32>(f) + lo, lo, hi);
    let p1 = clamp(vec2<i32>(f) + lo + 1, lo, hi);
    let c00 = textureLoad(atlas, p0, 0).rgb;
    let c10 = textureLoad(atlas, vec2<i32>(p1.x, p0.y), 0).rgb;
    let c01 = textureLoad(atlas, vec2<i32>(p0.x, p1.y), 0).rgb;
    let c11 = textureLoad(atlas, p1, 0).rgb;
    return mix(mix(c00, c10, a.x), mix(c01, c11, a.x), a.y);
}

@vertex
fn vs_avatar(v: VertexIn) -> VertexOut {
    var o: VertexOut;
    o.clip = frame.view_proj * vec4<f32>(v.position, 1.0);
    o.normal = v.normal;
    o.colour = v.colour;
    o.material = v.material;
    o.uv = v.uv;
    o.rect = v.rect;
    return o;
}

@fragment
fn fs_avatar(v: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let len2 = dot(v.normal, v.normal);
    var n = vec3<f32>(0.0);
    if len2 > 0.0 {
        n = v.normal * inverseSqrt(len2);
    }
    // Two-sided lighting for triangles seen from behind only (as the CPU renderer): a
    // front face's normal that turns away at a grazing angle is lit as it is.
    if !front && dot(n, frame.toward_viewer.xyz) < 0.0 {
        n = -n;
    }
    var diffuse = frame.toward_viewer.w;
    var spec = 0.0;
    let e = v.material.y;
    for (var i = 0; i < 3; i++) {
        let d = dot(n, frame.light_dir[i].xyz);
        if d > 0.0 {
            diffuse += d * frame.light_dir[i].w;
            let x = max(dot(n, frame.light_half[i].xyz), 0.0);
            // Highlights fade in over the first fifth of n·l (render::shade::SPECULAR_FADE).
            spec += x / (e - e * x + x) * frame.light_dir[i].w * min(d * 5.0, 1.0);
        }
    }
    let s = spec * v.material.x;
    var base = v.colour;
    if v.rect.z > 0.0 {
        base = base * texel(v.rect, v.uv);
    }
    return vec4<f32>(min(base * diffuse + vec3<f32>(s), vec3<f32>(1.0)), 1.0);
}

// The background: one triangle over the whole screen, a vertical gradient.
struct BgOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) t: f32,
};

@vertex
fn vs_background(@builtin(vertex_index) i: u32) -> BgOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var o: BgOut;
    o.clip = vec4<f32>(uv * 2.0 - 1.0, 1.0, 1.0);
    o.t = 1.0 - uv.y;
    return o;
}

@fragment
fn fs_background(v: BgOut) -> @location(0) vec4<f32> {
    return vec4<f32>(mix(frame.bg_top.xyz, frame.bg_bottom.xyz, clamp(v.t, 0.0, 1.0)), 1.0);
}

// The overlay (error and warning panels): a texture over the whole screen, blended by
// its alpha.
@group(0) @binding(1) var overlay_tex: texture_2d<f32>;

struct OverlayOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_overlay(@builtin(vertex_index) i: u32) -> OverlayOut {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var o: OverlayOut;
    o.clip = vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
    o.uv = vec2<f32>(uv.x, 1.0 - uv.y);
    return o;
}

@fragment
fn fs_overlay(v: OverlayOut) -> @location(0) vec4<f32> {
    let size = vec2<f32>(textureDimensions(overlay_tex));
    let p = vec2<i32>(clamp(v.uv * size, vec2<f32>(0.0), size - 1.0));
    return textureLoad(overlay_tex, p, 0);
}
