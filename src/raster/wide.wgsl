// Exact 64-bit signed integers as vec2<u32>(lo, hi), two's complement.
// Coverage must be decided exactly (DESIGN.md, sub-pixel precision), and edge
// functions of large triangles in 1/256-pixel units need up to 56 bits. WGSL has
// no i64 on every adapter (GL has none): this is the path without SHADER_INT64, and
// wide_native.wgsl the same functions on i64 where the adapter has it.

alias Wide = vec2<u32>;

fn wide_from_i32(a: i32) -> Wide {
    return vec2<u32>(bitcast<u32>(a), select(0u, 0xffffffffu, a < 0));
}

fn wide_add(a: Wide, b: Wide) -> Wide {
    let lo = a.x + b.x;
    let carry = select(0u, 1u, lo < a.x);
    return vec2<u32>(lo, a.y + b.y + carry);
}

fn wide_neg(a: Wide) -> Wide {
    return wide_add(~a, vec2<u32>(1u, 0u));
}

fn wide_sub(a: Wide, b: Wide) -> Wide {
    return wide_add(a, wide_neg(b));
}

// Unsigned 32×32 → 64 through 16-bit limbs.
fn wide_mul_u32(a: u32, b: u32) -> vec2<u32> {
    let a0 = a & 0xffffu;
    let a1 = a >> 16u;
    let b0 = b & 0xffffu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 16u) + (p01 & 0xffffu) + (p10 & 0xffffu);
    let lo = (p00 & 0xffffu) | (mid << 16u);
    let hi = p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u);
    return vec2<u32>(lo, hi);
}

// Signed 32×32 → 64. Operands stay far from i32::MIN (|a| < 2^30 here).
fn wide_mul(a: i32, b: i32) -> Wide {
    let m = wide_mul_u32(u32(abs(a)), u32(abs(b)));
    return select(m, wide_neg(m), (a < 0) != (b < 0));
}

fn wide_is_neg(a: Wide) -> bool {
    return (a.y >> 31u) == 1u;
}

fn wide_is_zero(a: Wide) -> bool {
    return (a.x | a.y) == 0u;
}

// hi·2^32 + lo in f32. The CPU reference (cpu.rs, wide_to_f32) rounds the same way.
fn wide_to_f32(a: Wide) -> f32 {
    return f32(bitcast<i32>(a.y)) * 4294967296.0 + f32(a.x);
}
