// What a pixel's fragment is: shared by the resolve pass and the hardware reference path.

// The id word of a pixel that no triangle covers.
const RT_EMPTY: u32 = 0xffffffffu;

// A target pixel's centre in the whole image: the same unless a poster renders in tiles.
fn rt_image_pixel(target_pixel: vec2<f32>) -> vec2<f32> {
    return target_pixel + vec2<f32>(f32(rt_params.crop_x), f32(rt_params.crop_y));
}

// Perspective-correct barycentrics from clip space (homogeneous rasterization):
// the point Σ bᵢ·Cᵢ projects to ndc when b ⟂ (x − ndc.x·w) and b ⟂ (y − ndc.y·w),
// so b ∝ (x − ndc.x·w) × (y − ndc.y·w), normalised to Σ bᵢ = 1. This holds for
// clipped triangles too, whose vertices may lie behind the camera.
fn rt_fragment(tri: u32, target_pixel: vec2<f32>) -> Fragment {
    let a = rt_vertex_out[rt_indices[3u * tri + 0u]];
    let b = rt_vertex_out[rt_indices[3u * tri + 1u]];
    let c = rt_vertex_out[rt_indices[3u * tri + 2u]];
    // the pixel of the whole image (a tile of a poster starts at its origin)
    let pixel = rt_image_pixel(target_pixel);
    let size = vec2<f32>(rt_full_size(rt_params));
    let ndc = vec2<f32>(pixel.x / size.x * 2.0 - 1.0, 1.0 - pixel.y / size.y * 2.0);
    let xs = vec3<f32>(a.clip.x, b.clip.x, c.clip.x);
    let ys = vec3<f32>(a.clip.y, b.clip.y, c.clip.y);
    let zs = vec3<f32>(a.clip.z, b.clip.z, c.clip.z);
    let ws = vec3<f32>(a.clip.w, b.clip.w, c.clip.w);
    let u = xs - ndc.x * ws;
    let v = ys - ndc.y * ws;
    let k = cross(u, v);
    let s = k.x + k.y + k.z;
    let bary = k / s;
    // d/d(ndc) of k/s, then per pixel: d ndc.x = 2/W, d ndc.y = −2/H
    let kx = cross(-ws, v);
    let ky = cross(u, -ws);
    let db_dx = (kx * s - k * (kx.x + kx.y + kx.z)) / (s * s) * (2.0 / size.x);
    let db_dy = (ky * s - k * (ky.x + ky.y + ky.z)) / (s * s) * (-2.0 / size.y);

    var f: Fragment;
    f.pixel = pixel;
    // the mesh's id (a part's local id plus its base)
    f.triangle_id = tri + rt_params.tri_base;
    f.barycentric = bary;
    let wsum = dot(bary, ws);
    f.depth = dot(bary, zs) / wsum;
    f.linear_depth = wsum;
    f.barycentric_screen = bary * ws / wsum;
    f.world_position = bary.x * a.world_u.xyz + bary.y * b.world_u.xyz + bary.z * c.world_u.xyz;
    let n = bary.x * a.normal_v.xyz + bary.y * b.normal_v.xyz + bary.z * c.normal_v.xyz;
    let face = cross(b.world_u.xyz - a.world_u.xyz, c.world_u.xyz - a.world_u.xyz);
    f.face_normal = select(vec3<f32>(0.0, 0.0, 1.0), normalize(face), dot(face, face) > 0.0);
    f.normal = select(f.face_normal, normalize(n), dot(n, n) > 0.0);
    f.uv = bary.x * rt_uv(a) + bary.y * rt_uv(b) + bary.z * rt_uv(c);
    let s_bary = f.barycentric_screen;
    f.uv_screen = s_bary.x * rt_uv(a) + s_bary.y * rt_uv(b) + s_bary.z * rt_uv(c);
    f.duv_dx = db_dx.x * rt_uv(a) + db_dx.y * rt_uv(b) + db_dx.z * rt_uv(c);
    f.duv_dy = db_dy.x * rt_uv(a) + db_dy.y * rt_uv(b) + db_dy.z * rt_uv(c);
    f.dbary_dx = db_dx;
    f.dbary_dy = db_dy;
    f.color = bary.x * a.color + bary.y * b.color + bary.z * c.color;
    // det[(x, y, w)ᵢ] > 0: counter-clockwise in NDC, a front face
    f.front_facing = dot(vec3<f32>(a.clip.x, a.clip.y, a.clip.w),
        cross(vec3<f32>(b.clip.x, b.clip.y, b.clip.w), vec3<f32>(c.clip.x, c.clip.y, c.clip.w))) > 0.0;
    return f;
}
