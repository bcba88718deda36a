//! `rastertoy info`: the adapter and what it can do.

use rastertoy::Gpu;
use std::process::ExitCode;

pub fn info() -> anyhow::Result<ExitCode> {
    let gpu = Gpu::new()?;
    println!("adapter:  {}", gpu.info.name);
    println!("backend:  {:?}", gpu.info.backend);
    println!("type:     {:?}", gpu.info.device_type);
    println!("driver:   {} {}", gpu.info.driver, gpu.info.driver_info);
    println!(
        "atomics:  {}",
        if gpu.has_atomics64 {
            "64-bit (SHADER_INT64 + SHADER_INT64_ATOMIC_MIN_MAX): one atomicMin of (depth | id)"
        } else {
            "32-bit: a depth pass, then an id pass (no 64-bit atomics on this adapter)"
        }
    );
    println!(
        "hardware: {}",
        if gpu.has_hardware_path {
            "the GPU's rasterizer is available for comparison (--raster hardware)"
        } else {
            "no PRIMITIVE_INDEX: --raster hardware is unavailable here"
        }
    );
    println!(
        "timestamps: {}",
        gpu.device.features().contains(wgpu::Features::TIMESTAMP_QUERY)
    );
    let limits = gpu.device.limits();
    println!(
        "max storage binding: {} MiB",
        limits.max_storage_buffer_binding_size / (1 << 20)
    );
    Ok(ExitCode::SUCCESS)
}
