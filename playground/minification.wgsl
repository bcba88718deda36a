// Minification, beyond the notes: far away, one pixel covers many texels, and sampling
// just one of them aliases (moiré, sparkle). Mipmaps store the texture pre-filtered at
// 1/2, 1/4, … resolution; the level comes from the uv derivatives,
// λ = log2(max(‖∂uv/∂x·size‖, ‖∂uv/∂y·size‖)), here computed analytically from the
// barycentric gradients (compute shaders have no dpdx), with trilinear filtering between
// levels. Left: bilinear at full resolution only. Right: trilinear mipmapping.
//
// Try:  --panel trilinear (one alone); show_level = 1 colours the mip level λ
//
// rastertoy: --mesh builtin:plane:1 --tex0 builtin:checker:8 --eye 0,0.12,1.0 --target 0,0,-0.3 --fov 50

// @panels bilinear | trilinear

// @param repeat: f32 = 24.0 range(1, 64)
// @param show_level: u32 = 0 range(0, 1)

fn fragment(in: Fragment) -> vec4<f32> {
    let uv = in.uv * params.repeat;
    let duv_dx = in.duv_dx * params.repeat;
    let duv_dy = in.duv_dy * params.repeat;
    if params.show_level == 1u {
        let lambda = mip_level(tex0, duv_dx, duv_dy);
        return vec4<f32>(saturate(lambda / 4.0), saturate(lambda / 4.0 - 1.0), 0.2, 1.0);
    }
    var c: vec4<f32>;
    if globals.panel == 0u {
        c = sample_bilinear(tex0, uv);
    } else {
        c = sample_trilinear(tex0, uv, duv_dx, duv_dy);
    }
    return vec4<f32>(c.rgb, 1.0);
}
