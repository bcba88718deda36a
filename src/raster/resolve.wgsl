// Resolve pass: for each pixel, the visible triangle's attributes, then fragment().
//
// lavapipe runs every branch of a shader for each SIMD batch of lanes, masked, even
// when no lane takes it, so a dispatch over the whole screen pays for fragment() at
// every background pixel. The resolve therefore runs in two steps: rt_resolve_classify
// writes the background of the blocks (RT_BLOCK×RT_BLOCK pixels) that hold no covered
// pixel and lists the others, and rt_resolve_main shades only the listed blocks.

fn rt_is_empty(key: vec2<u32>) -> bool {
    return select(key.x == RT_EMPTY, key.y == 0u, rt_params.visibility == RT_VISIBILITY_PAINTER);
}

// One thread per block, in workgroups of RT_BLOCK×RT_BLOCK threads.
@compute @workgroup_size(RT_BLOCK, RT_BLOCK)
fn rt_resolve_classify(@builtin(global_invocation_id) gid: vec3<u32>) {
    let origin = gid.xy * RT_BLOCK;
    if origin.x >= rt_params.width || origin.y >= rt_params.height {
        return;
    }
    let size = min(vec2<u32>(RT_BLOCK), vec2<u32>(rt_params.width, rt_params.height) - origin);
    // the overdraw view colours every pixel from its count: all blocks go to the resolve
    // (as they all do with the skip switched off)
    var covered = rt_params.view == RT_VIEW_OVERDRAW || !rt_tuned(RT_TUNE_RESOLVE_SKIP);
    // a 16×16 tile that no triangle drew into holds no key: its keys go unread
    let tile = origin / RT_TILE;
    let marks = rt_params.touched_base + tile.y * rt_tile_columns(rt_params.width) + tile.x;
    let touched = !rt_tuned(RT_TUNE_TOUCHED_TILES) || rt_blocks[marks] != 0u;
    // a step a pixel, a mask and a shift, not a division by the block's width (lavapipe
    // divides lane by lane)
    for (var i = 0u; i < RT_BLOCK_PIXELS && touched; i++) {
        let q = vec2<u32>(i & (RT_BLOCK - 1u), i >> RT_BLOCK_BITS);
        let p = origin + q;
        covered = covered || (all(q < size) && !rt_is_empty(rt_visibility[p.y * rt_params.width + p.x]));
    }
    if covered {
        let slot = atomicAdd(&rt_block_count[0], 1u);
        rt_blocks[slot] = gid.x | (gid.y << 16u);
    } else {
        for (var i = 0u; i < RT_BLOCK_PIXELS; i++) {
            let q = vec2<u32>(i & (RT_BLOCK - 1u), i >> RT_BLOCK_BITS);
            let p = origin + q;
            if all(q < size) {
                let pixel = vec2<f32>(p) + vec2<f32>(0.5);
                rt_store(p, rt_written(rt_background_color(rt_image_pixel(pixel))));
            }
        }
    }
}

// Whether this dispatch resolves the pixel with `key`: a mesh in several parts is
// resolved once per part, each for its own triangles (and the first for the background
// of covered tiles). The triangle's id within the part is `local`.
fn rt_in_part(key: vec2<u32>) -> bool {
    if rt_is_empty(key) {
        return rt_params.tri_base == 0u;
    }
    return key.x >= rt_params.tri_base && key.x - rt_params.tri_base < rt_params.triangle_count;
}

// The pixel of a listed block that this invocation resolves (`ok` false: none).
struct RtResolvePixel {
    ok: bool,
    gid: vec2<u32>,
    key: vec2<u32>,
    pixel: vec2<f32>,
}

fn rt_resolve_pixel(wg: vec3<u32>, groups: vec3<u32>, lid: vec3<u32>) -> RtResolvePixel {
    var r: RtResolvePixel;
    let index = rt_params.resolve_base + wg.y * groups.x + wg.x;
    let block = rt_blocks[min(index, arrayLength(&rt_blocks) - 1u)];
    r.gid = vec2<u32>(block & 0xffffu, block >> 16u) * RT_BLOCK + lid.xy;
    r.ok = index < atomicLoad(&rt_block_count[0]) && r.gid.x < rt_params.width && r.gid.y < rt_params.height;
    if r.ok {
        r.key = rt_visibility[r.gid.y * rt_params.width + r.gid.x];
    }
    r.pixel = vec2<f32>(r.gid) + vec2<f32>(0.5);
    return r;
}

// The views that call fragment() (shaded, wireframe, nan).
@compute @workgroup_size(RT_BLOCK, RT_BLOCK)
fn rt_resolve_main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
                   @builtin(local_invocation_id) lid: vec3<u32>) {
    let r = rt_resolve_pixel(wg, groups, lid);
    if !r.ok || !rt_in_part(r.key) {
        return;
    }
    var color: vec4<f32>;
    if rt_is_empty(r.key) {
        color = rt_background_color(rt_image_pixel(r.pixel));
    } else {
        color = rt_view_color_shaded(rt_fragment(r.key.x - rt_params.tri_base, r.pixel));
    }
    rt_store(r.gid, rt_written(color));
}

// The debug views, which never call fragment() (a pipeline of their own: see
// wgsl_view_switch in options.rs).
@compute @workgroup_size(RT_BLOCK, RT_BLOCK)
fn rt_resolve_debug(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
                    @builtin(local_invocation_id) lid: vec3<u32>) {
    let r = rt_resolve_pixel(wg, groups, lid);
    if !r.ok {
        return;
    }
    // the overdraw view's id word is a count: the first part writes it
    let overdraw = rt_params.view == RT_VIEW_OVERDRAW;
    if (overdraw && rt_params.tri_base != 0u) || (!overdraw && !rt_in_part(r.key)) {
        return;
    }
    var color: vec4<f32>;
    if overdraw {
        color = rt_heat(r.key.x);
    } else if rt_is_empty(r.key) {
        color = rt_background_color(rt_image_pixel(r.pixel));
    } else {
        color = rt_view_color_debug(rt_fragment(r.key.x - rt_params.tri_base, r.pixel));
    }
    rt_store(r.gid, rt_written(color));
}
