// The viewer's three pipelines: ground grid, shaded capsules (bones and
// joints, instanced), and ground decals (contact shadows and the root trail).

struct Globals {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit vector towards the light.
    light_dir: vec4<f32>,
    // xy: world origin modulo 10 m on the ground (x, z); z: ground half size;
    // w: fog distance.
    grid: vec4<f32>,
    // xyz: the ground's centre in scene coordinates.
    ground_centre: vec4<f32>,
    sky: vec4<f32>,
};

@group(0) @binding(0) var<uniform> g: Globals;

fn fog(color: vec3<f32>, world: vec3<f32>) -> vec3<f32> {
    let d = length(world - g.eye.xyz);
    let f = clamp(d / g.grid.w, 0.0, 1.0);
    return mix(color, g.sky.rgb, f * f);
}

// ---------------------------------------------------------------- ground

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(
        vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
        vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0),
    );
    let c = corners[i] * g.grid.z;
    let world = vec3(g.ground_centre.x + c.x, 0.0, g.ground_centre.z + c.y);
    var out: GroundOut;
    out.clip = g.view_proj * vec4(world, 1.0);
    out.world = world;
    return out;
}

// Anti-aliased grid lines: 1 where a line of the given spacing passes.
fn grid_line(coord: vec2<f32>, spacing: f32, width: f32) -> f32 {
    let p = coord / spacing;
    let w = fwidth(p);
    let d = abs(fract(p - 0.5) - 0.5) / max(w, vec2(1e-4));
    let line = 1.0 - min(min(d.x, d.y) / width, 1.0);
    // Fade lines out where they would alias (far away).
    let fade = 1.0 - smoothstep(0.15, 0.5, max(w.x, w.y));
    return line * fade;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let coord = in.world.xz + g.grid.xy;
    let minor = grid_line(coord, 0.5, 1.0);
    let major = grid_line(coord, 5.0, 1.5);
    var color = vec3(0.66, 0.66, 0.63);
    color = mix(color, vec3(0.52, 0.53, 0.51), minor * 0.5);
    color = mix(color, vec3(0.36, 0.37, 0.36), major * 0.8);
    return vec4(fog(color, in.world), 1.0);
}

// ---------------------------------------------------------------- capsules

struct CapsuleIn {
    // Unit-sphere direction in the bone's frame (u, v, axis).
    @location(0) local: vec3<f32>,
    // 0 at the bone's start, 1 at its end.
    @location(1) end: f32,
    @location(2) a: vec3<f32>,
    @location(3) radius_a: f32,
    @location(4) b: vec3<f32>,
    @location(5) radius_b: f32,
    @location(6) color: vec4<f32>,
};

struct CapsuleOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) world: vec3<f32>,
    @location(2) color: vec3<f32>,
};

@vertex
fn vs_capsule(v: CapsuleIn) -> CapsuleOut {
    let d = v.b - v.a;
    let len = length(d);
    var w = vec3(0.0, 1.0, 0.0);
    if (len > 1e-5) {
        w = d / len;
    }
    var helper = vec3(1.0, 0.0, 0.0);
    if (abs(w.x) > 0.9) {
        helper = vec3(0.0, 0.0, 1.0);
    }
    let u = normalize(cross(w, helper));
    let t = cross(w, u);
    let n = v.local.x * u + v.local.y * t + v.local.z * w;
    let r = mix(v.radius_a, v.radius_b, v.end);
    let world = mix(v.a, v.b, v.end) + n * r;
    var out: CapsuleOut;
    out.clip = g.view_proj * vec4(world, 1.0);
    out.normal = n;
    out.world = world;
    out.color = v.color.rgb;
    return out;
}

@fragment
fn fs_capsule(in: CapsuleOut) -> @location(0) vec4<f32> {
    let n = normalize(in.normal);
    let l = g.light_dir.xyz;
    let view = normalize(g.eye.xyz - in.world);
    let diffuse = max(dot(n, l), 0.0);
    let hemi = mix(vec3(0.30, 0.27, 0.25), vec3(0.62, 0.68, 0.78), n.y * 0.5 + 0.5);
    let h = normalize(l + view);
    let spec = pow(max(dot(n, h), 0.0), 40.0) * 0.35;
    let rim = pow(1.0 - max(dot(n, view), 0.0), 3.0) * 0.25;
    let lit = in.color * (hemi * 0.55 + diffuse * vec3(1.0, 0.95, 0.86) * 0.8)
        + vec3(spec) + rim * vec3(0.8, 0.85, 1.0);
    return vec4(fog(lit, in.world), 1.0);
}

// ---------------------------------------------------------------- decals

struct DecalIn {
    @location(0) position: vec3<f32>,
    // Distance from the decal's centre line, in units of its half width.
    @location(1) uv: vec2<f32>,
    @location(2) color: vec4<f32>,
};

struct DecalOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_decal(v: DecalIn) -> DecalOut {
    var out: DecalOut;
    out.clip = g.view_proj * vec4(v.position, 1.0);
    out.uv = v.uv;
    out.color = v.color;
    return out;
}

@fragment
fn fs_decal(in: DecalOut) -> @location(0) vec4<f32> {
    let r2 = dot(in.uv, in.uv);
    let falloff = exp(-3.0 * r2) * (1.0 - smoothstep(0.7, 1.0, r2));
    return vec4(in.color.rgb, in.color.a * falloff);
}
