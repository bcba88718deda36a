// The functions of wide.wgsl on native i64 (adapters with SHADER_INT64): the same
// values, bit for bit, in fewer instructions.

alias Wide = i64;

fn wide_from_i32(a: i32) -> Wide {
    return i64(a);
}

fn wide_add(a: Wide, b: Wide) -> Wide {
    return a + b;
}

fn wide_neg(a: Wide) -> Wide {
    return -a;
}

fn wide_sub(a: Wide, b: Wide) -> Wide {
    return a - b;
}

fn wide_mul(a: i32, b: i32) -> Wide {
    return i64(a) * i64(b);
}

fn wide_is_neg(a: Wide) -> bool {
    return a < 0li;
}

fn wide_is_zero(a: Wide) -> bool {
    return a == 0li;
}

// hi·2^32 + lo in f32, rounded as wide.wgsl and the CPU reference round it.
fn wide_to_f32(a: Wide) -> f32 {
    return f32(i32(a >> 32u)) * 4294967296.0 + f32(u32(a & 0xffffffffli));
}
