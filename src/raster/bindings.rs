//! Every bind group of the rasterizer, declared once: the layouts and the bind groups
//! are derived from these lists, and a test checks each against the WGSL that uses it
//! (name, group, binding and kind, from naga's reflection).

use super::renderer::Renderer;
use super::resources::GpuTexture;
use crate::gpu::GpuError;

/// What a binding holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Uniform,
    Storage {
        read_only: bool,
    },
    /// an RGBA8 storage texture, written
    StorageTexture,
    /// a sampled 2-D float texture
    Texture {
        filterable: bool,
    },
    Sampler,
}

/// One binding: its WGSL name and kind. Its index is its place in the group.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    pub name: &'static str,
    pub kind: Kind,
}

/// A bind group as the WGSL declares it.
#[derive(Clone, Copy, Debug)]
pub struct Group {
    pub label: &'static str,
    pub stages: wgpu::ShaderStages,
    pub entries: &'static [Entry],
}

const fn e(name: &'static str, kind: Kind) -> Entry {
    Entry { name, kind }
}

const U: Kind = Kind::Uniform;
const RO: Kind = Kind::Storage { read_only: true };
const RW: Kind = Kind::Storage { read_only: false };
const COMPUTE: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE;
const ALL: wgpu::ShaderStages = wgpu::ShaderStages::COMPUTE
    .union(wgpu::ShaderStages::VERTEX)
    .union(wgpu::ShaderStages::FRAGMENT);
const DRAW: wgpu::ShaderStages = wgpu::ShaderStages::VERTEX.union(wgpu::ShaderStages::FRAGMENT);

/// The raster module (raster_bindings.wgsl and the visibility snippets), group 0.
pub const RASTER: Group = Group {
    label: "raster.bindings",
    stages: COMPUTE,
    entries: &[
        e("params", U),
        e("vertices", RO),
        e("indices", RO),
        e("visibility", RW),
        e("records", RW),
        e("items", RW),
        e("counts", RW),
        e("hiz", RW),
        e("live_items", RW),
        e("deferred", RW),
        e("touched", RW),
        e("probe", RW),
    ],
};

/// The util module (util_bindings.wgsl), group 0.
pub const UTIL: Group = Group {
    label: "raster.util.bindings",
    stages: COMPUTE,
    entries: &[
        e("params", U),
        e("counts", RO),
        e("dispatch_args", RW),
        e("visibility", RW),
        e("output", Kind::StorageTexture),
        e("resolve_count", RO),
        e("resolve_dispatch", RW),
    ],
};

/// What the user's code sees (the prelude, and `params` from the `// @param` lines),
/// group 0 of the shading and the hardware modules.
pub const GLOBALS: Group = Group {
    label: "shading.globals",
    stages: ALL,
    entries: &[
        e("globals", U),
        e("params", U),
        e("tex0", Kind::Texture { filterable: true }),
        e("tex1", Kind::Texture { filterable: true }),
        e("tex2", Kind::Texture { filterable: true }),
        e("tex3", Kind::Texture { filterable: true }),
        e("trilinear_sampler", Kind::Sampler),
    ],
};

/// The vertex and resolve passes (shading_bindings.wgsl), group 1.
pub const SHADING: Group = Group {
    label: "shading.bindings",
    stages: COMPUTE,
    entries: &[
        e("rt_params", U),
        e("rt_vertex_in", RO),
        e("rt_vertex_out", RW),
        e("rt_indices", RO),
        e("rt_visibility", RO),
        e("rt_output", RW),
        e("rt_blocks", RW),
        e("rt_block_count", RW),
    ],
};

/// The screen passes' inputs and output (passes.wgsl), group 2 of the passes' pipelines.
pub const PASSES: Group = Group {
    label: "passes.bindings",
    stages: COMPUTE,
    entries: &[
        e("rt_pass_a", RO),
        e("rt_pass_b", RO),
        e("rt_pass_c", RO),
        e("rt_pass_d", RO),
        e("rt_pass_out", RW),
        e("rt_pass_scene", Kind::Texture { filterable: false }),
    ],
};

/// The inspector's debug render (debug.wgsl): the recorded values, group 3 of its pipelines.
pub const DEBUG: Group = Group {
    label: "inspect.debug",
    stages: COMPUTE,
    entries: &[e("rt_debug", RW)],
};

/// The hardware reference path (hardware_bindings.wgsl), group 1.
pub const HARDWARE: Group = Group {
    label: "hardware.bindings",
    stages: DRAW,
    entries: &[e("rt_params", U), e("rt_vertex_out", RO), e("rt_indices", RO)],
};

/// The window's present pass (live/present.wgsl), group 0.
pub const PRESENT: Group = Group {
    label: "present.bindings",
    stages: wgpu::ShaderStages::FRAGMENT,
    entries: &[e("frame", Kind::Texture { filterable: false })],
};

impl Group {
    pub fn layout(&self, device: &wgpu::Device) -> wgpu::BindGroupLayout {
        let entries: Vec<wgpu::BindGroupLayoutEntry> = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: self.stages,
                ty: match e.kind {
                    Kind::Uniform => wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    Kind::Storage { read_only } => wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Storage { read_only },
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    Kind::StorageTexture => wgpu::BindingType::StorageTexture {
                        access: wgpu::StorageTextureAccess::WriteOnly,
                        format: wgpu::TextureFormat::Rgba8Unorm,
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    Kind::Texture { filterable } => wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    Kind::Sampler => wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                },
                count: None,
            })
            .collect();
        device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(self.label),
            entries: &entries,
        })
    }

    /// A bind group from resources given by name: each declared binding must be given
    /// exactly once, so that no resource lands in the wrong slot.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        resources: &[(&str, wgpu::BindingResource<'_>)],
    ) -> Result<wgpu::BindGroup, GpuError> {
        let mismatch = |what: String| GpuError::Internal(format!("{}: {what}", self.label));
        if let Some((name, _)) = resources
            .iter()
            .find(|(n, _)| !self.entries.iter().any(|e| e.name == *n))
        {
            return Err(mismatch(format!("no binding named {name}")));
        }
        let entries = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let mut given = resources.iter().filter(|(n, _)| *n == e.name);
                match (given.next(), given.next()) {
                    (Some((_, r)), None) => Ok(wgpu::BindGroupEntry {
                        binding: i as u32,
                        resource: r.clone(),
                    }),
                    _ => Err(mismatch(format!("{} must be given exactly once", e.name))),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.label),
            layout,
            entries: &entries,
        }))
    }
}

/// The bind group layouts of every module, and the pipeline layouts made of them.
pub(super) struct Layouts {
    pub raster: wgpu::BindGroupLayout,
    pub util: wgpu::BindGroupLayout,
    pub globals: wgpu::BindGroupLayout,
    pub shading: wgpu::BindGroupLayout,
    pub hardware: wgpu::BindGroupLayout,
    /// None where the adapter allows fewer storage buffers a stage than the passes need
    pub passes: Option<wgpu::BindGroupLayout>,
    pub raster_pipeline: wgpu::PipelineLayout,
    pub util_pipeline: wgpu::PipelineLayout,
    pub shading_pipeline: wgpu::PipelineLayout,
    pub hardware_pipeline: wgpu::PipelineLayout,
    pub passes_pipeline: Option<wgpu::PipelineLayout>,
}

impl Layouts {
    pub fn new(device: &wgpu::Device) -> Layouts {
        let (raster, util, globals) = (RASTER.layout(device), UTIL.layout(device), GLOBALS.layout(device));
        let (shading, hardware) = (SHADING.layout(device), HARDWARE.layout(device));
        let passes = (device.limits().max_storage_buffers_per_shader_stage >= super::passes::STORAGE_BUFFERS)
            .then(|| PASSES.layout(device));
        Layouts {
            raster_pipeline: pipeline_layout(device, "raster.layout", &[&raster]),
            util_pipeline: pipeline_layout(device, "raster.util.layout", &[&util]),
            shading_pipeline: pipeline_layout(device, "shading.layout", &[&globals, &shading]),
            hardware_pipeline: pipeline_layout(device, "hardware.layout", &[&globals, &hardware]),
            passes_pipeline: passes
                .as_ref()
                .map(|p| pipeline_layout(device, "passes.layout", &[&globals, &shading, p])),
            raster,
            util,
            globals,
            shading,
            hardware,
            passes,
        }
    }
}

/// The bind groups of one part of the mesh (its buffers and its `RtParams`).
pub(super) struct PartBound {
    pub raster: wgpu::BindGroup,
    pub util: wgpu::BindGroup,
    pub shading: wgpu::BindGroup,
}

/// The bind groups of the current mesh, target and textures.
pub(super) struct Bound {
    pub globals: wgpu::BindGroup,
    /// one a part of the mesh, in order
    pub parts: Vec<PartBound>,
    /// the hardware path's (a mesh of one part only)
    pub hardware: Option<wgpu::BindGroup>,
}

impl Renderer {
    /// The bind groups of the current mesh, target and textures, made when missing.
    pub(super) fn bind(&mut self) -> Result<(), GpuError> {
        if self.bound.is_some() {
            return Ok(());
        }
        let mesh = self.mesh.as_ref().ok_or(GpuError::NotReady("no mesh set"))?;
        let target = self.target.as_ref().ok_or(GpuError::NotReady("no target size set"))?;
        let (device, l, b) = (&self.gpu.device, &self.layouts, &self.buffers);
        fn buf(b: &wgpu::Buffer) -> wgpu::BindingResource<'_> {
            b.as_entire_binding()
        }
        fn tex(t: &GpuTexture) -> wgpu::BindingResource<'_> {
            wgpu::BindingResource::TextureView(&t.view)
        }
        let output = wgpu::BindingResource::TextureView(&target.output_view);
        let mut parts = Vec::with_capacity(mesh.parts.len());
        for part in &mesh.parts {
            parts.push(PartBound {
                raster: RASTER.bind(
                    device,
                    &l.raster,
                    &[
                        ("params", buf(&part.params)),
                        ("vertices", buf(&part.vertex_out)),
                        ("indices", buf(&part.indices)),
                        ("visibility", buf(&target.visibility)),
                        ("records", buf(&b.records)),
                        ("items", buf(&b.items)),
                        ("counts", buf(&b.counts)),
                        ("hiz", buf(&target.hiz)),
                        ("live_items", buf(&b.live_items)),
                        ("deferred", buf(&part.deferred)),
                        ("touched", target.touched_binding()),
                        ("probe", buf(&b.probe)),
                    ],
                )?,
                util: UTIL.bind(
                    device,
                    &l.util,
                    &[
                        ("params", buf(&part.params)),
                        ("counts", buf(&b.counts)),
                        ("dispatch_args", buf(&b.dispatch_args)),
                        ("visibility", buf(&target.visibility)),
                        ("output", output.clone()),
                        ("resolve_count", buf(&target.resolve_count)),
                        ("resolve_dispatch", buf(&target.resolve_dispatch)),
                    ],
                )?,
                shading: SHADING.bind(
                    device,
                    &l.shading,
                    &[
                        ("rt_params", buf(&part.params)),
                        ("rt_vertex_in", buf(&part.vertex_in)),
                        ("rt_vertex_out", buf(&part.vertex_out)),
                        ("rt_indices", buf(&part.indices)),
                        ("rt_visibility", buf(&target.visibility)),
                        ("rt_output", buf(&target.output_words)),
                        ("rt_blocks", buf(&target.resolve_blocks)),
                        ("rt_block_count", buf(&target.resolve_count)),
                    ],
                )?,
            });
        }
        let hardware = match mesh.parts.as_slice() {
            [one] => Some(HARDWARE.bind(
                device,
                &l.hardware,
                &[
                    ("rt_params", buf(&one.params)),
                    ("rt_vertex_out", buf(&one.vertex_out)),
                    ("rt_indices", buf(&one.indices)),
                ],
            )?),
            _ => None,
        };
        self.bound = Some(Bound {
            globals: GLOBALS.bind(
                device,
                &l.globals,
                &[
                    ("globals", buf(&b.globals)),
                    ("params", buf(&b.user_params)),
                    ("tex0", tex(&self.textures[0])),
                    ("tex1", tex(&self.textures[1])),
                    ("tex2", tex(&self.textures[2])),
                    ("tex3", tex(&self.textures[3])),
                    ("trilinear_sampler", wgpu::BindingResource::Sampler(&self.sampler)),
                ],
            )?,
            parts,
            hardware,
        });
        Ok(())
    }
}

/// The groups of a pipeline layout, in order.
pub fn pipeline_layout(device: &wgpu::Device, label: &str, groups: &[&wgpu::BindGroupLayout]) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().map(|g| Some(*g)).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// Checks a module's bound globals against the declared groups (`groups[i]` is group
/// i): every declared binding is there, with its name and kind, and nothing else is.
#[cfg(test)]
fn check_module(module: &naga::Module, groups: &[&Group]) -> Result<(), String> {
    let mut seen = vec![vec![false; 0]; groups.len()];
    for (g, group) in groups.iter().enumerate() {
        seen[g] = vec![false; group.entries.len()];
    }
    for (_, var) in module.global_variables.iter() {
        let Some(b) = &var.binding else { continue };
        let name = var.name.clone().unwrap_or_default();
        let entry = groups
            .get(b.group as usize)
            .and_then(|g| g.entries.get(b.binding as usize))
            .ok_or_else(|| format!("{name} at group {} binding {} is not declared", b.group, b.binding))?;
        if entry.name != name {
            return Err(format!(
                "group {} binding {}: declared {}, the WGSL has {name}",
                b.group, b.binding, entry.name
            ));
        }
        let kind = match (var.space, &module.types[var.ty].inner) {
            (naga::AddressSpace::Uniform, _) => Kind::Uniform,
            (naga::AddressSpace::Storage { access }, _) => Kind::Storage {
                read_only: !access.contains(naga::StorageAccess::STORE),
            },
            (_, naga::TypeInner::Image { class, .. }) => match class {
                naga::ImageClass::Storage { .. } => Kind::StorageTexture,
                _ => Kind::Texture {
                    filterable: entry.kind == Kind::Texture { filterable: true },
                },
            },
            (_, naga::TypeInner::Sampler { .. }) => Kind::Sampler,
            (space, _) => return Err(format!("{name}: unexpected address space {space:?}")),
        };
        if kind != entry.kind {
            return Err(format!("{name}: declared {:?}, the WGSL has {kind:?}", entry.kind));
        }
        seen[b.group as usize][b.binding as usize] = true;
    }
    for (g, group) in groups.iter().enumerate() {
        for (i, e) in group.entries.iter().enumerate() {
            if !seen[g][i] {
                return Err(format!("{} ({} binding {i}) is not in the WGSL", e.name, group.label));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::options::Raster;
    use crate::raster::visibility::KeyMode;
    use crate::raster::wgsl;
    use crate::shader::compose::validate_internal;
    use naga::valid::Capabilities as C;

    /// Every module's bindings are the declared ones.
    #[test]
    fn declared_bindings_match_the_wgsl() {
        let int64 = C::SHADER_INT64 | C::SHADER_INT64_ATOMIC_MIN_MAX;
        for mode in KeyMode::ALL {
            for native in [false, true] {
                let m = validate_internal(mode.name(), &wgsl::raster_module(mode, native, false), int64)
                    .unwrap_or_else(|e| panic!("{e}"));
                check_module(&m, &[&RASTER]).unwrap_or_else(|e| panic!("raster {}: {e}", mode.name()));
            }
        }
        let m = validate_internal("util", &wgsl::util_module(), C::empty()).unwrap_or_else(|e| panic!("{e}"));
        check_module(&m, &[&UTIL]).unwrap_or_else(|e| panic!("util: {e}"));
        let user = crate::shader::UserShader::default_shader();
        for (raster, group) in [(Raster::Compute, &SHADING), (Raster::Hardware, &HARDWARE)] {
            let m = crate::shader::compose(&user, C::PRIMITIVE_INDEX, &wgsl::stages(raster))
                .unwrap_or_else(|d| panic!("{}", crate::shader::Diagnostics(d)));
            check_module(&m.module, &[&GLOBALS, group, &PASSES]).unwrap_or_else(|e| panic!("{raster:?}: {e}"));
        }
        let m = crate::shader::compose(&user, C::empty(), &wgsl::debug_stages())
            .unwrap_or_else(|d| panic!("{}", crate::shader::Diagnostics(d)));
        check_module(&m.module, &[&GLOBALS, &SHADING, &PASSES, &DEBUG]).unwrap_or_else(|e| panic!("debug: {e}"));
        let present = naga::front::wgsl::parse_str(include_str!("../live/present.wgsl")).expect("present");
        check_module(&present, &[&PRESENT]).unwrap_or_else(|e| panic!("present: {e}"));
    }

    /// The check catches a swapped or missing binding.
    #[test]
    fn the_check_can_fail() {
        let swapped = "@group(0) @binding(0) var<storage, read> a: array<u32>;\n\
                       @group(0) @binding(1) var<uniform> b: vec4<f32>;";
        let module = naga::front::wgsl::parse_str(swapped).expect("parse");
        const G: Group = Group {
            label: "test",
            stages: COMPUTE,
            entries: &[e("a", U), e("b", RO)],
        };
        assert!(check_module(&module, &[&G]).is_err());
        const H: Group = Group {
            label: "test",
            stages: COMPUTE,
            entries: &[e("a", RO), e("b", U), e("c", RW)],
        };
        assert!(check_module(&module, &[&H]).unwrap_err().contains("c "));
    }
}
