//! Why a pixel is what it is: its history through the z-test (every fragment that
//! passed the coverage test there, from the GPU's own raster with the probing raster
//! module) and the values of the user's shader there (an instrumented copy of the
//! composed module, shader/values.rs). Both run only when asked: the normal frame's
//! modules hold neither.

use super::bindings::DEBUG;
use super::commands::compute_pipeline;
use super::inspect::PixelInfo;
use super::options::{DrawOptions, Raster, Switch, Visibility, PROBE_CAPACITY};
use super::renderer::Renderer;
use super::resources::probe_bytes;
use crate::gpu::GpuError;
use crate::scene::Frame;
use crate::shader::passes::PASS_FUNCTIONS;
use crate::shader::values::{self, Recorded, Site};
use crate::shader::UserShader;

/// One fragment at the probed pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Contender {
    /// the mesh's triangle id
    pub id: u32,
    /// the depth as stored in the key (after `--depth-bits`); the plane's depth where clipped
    pub depth: f32,
    /// the depth of the triangle's plane there, before any quantisation
    pub plane_depth: f32,
    /// outside 0..1: clipped by the near or far plane, never z-tested
    pub clipped: bool,
    /// the one the pixel shows (the z-test's winner, or the painter's last)
    pub visible: bool,
    /// the place the painter's algorithm paints it in (1 first): back to front by the
    /// view depth of the centroid, ties in id order
    pub order: usize,
    /// the view depth of its centroid, which the painter sorts by
    pub centroid_depth: f32,
    /// another fragment has the same key word (depth, or the painter's centroid depth):
    /// the smaller id wins the z-test, the larger the painter
    pub tie: bool,
}

/// The pixel's history: its fragments, nearest first (the painter's: in paint order).
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    pub visibility: Visibility,
    pub fragments: Vec<Contender>,
    /// fragments past the probe's capacity, not listed
    pub dropped: u32,
    /// None, or why the history is missing or disagrees with the picture
    pub note: Option<String>,
}

/// The recorded values of the user's shader at a pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Values {
    pub sites: Vec<Site>,
    /// fragment() at the pixel
    pub fragment: Vec<Recorded>,
    /// vertex() at the three vertices of the pixel's triangle
    pub vertices: [Vec<Recorded>; 3],
    /// each screen pass's function at the pixel: (its name, its values)
    pub passes: Vec<(&'static str, Vec<Recorded>)>,
    /// what fragment() returned (None: a background pixel)
    pub returned: Option<[f32; 4]>,
    /// the user's own (first) file, listed first
    pub root: String,
}

/// The instrumented pipelines of one shader (built once, used for any pixel).
pub struct DebugShader {
    fragment: wgpu::ComputePipeline,
    vertex: wgpu::ComputePipeline,
    /// each screen pass's debug entry (pass id, pipeline)
    passes: Vec<(usize, wgpu::ComputePipeline)>,
    layout: wgpu::BindGroupLayout,
    pub sites: Vec<Site>,
    root: String,
}

impl Renderer {
    /// Draws `opts` again with the probing raster (hi-z off, so that no fragment is
    /// culled before the z-test: the picture is the same) and returns the pixel and its
    /// history. The screen passes do not advance.
    pub fn history(
        &mut self,
        frame: &Frame,
        opts: &DrawOptions,
        x: u32,
        y: u32,
    ) -> Result<(PixelInfo, History), GpuError> {
        let mut o = *opts;
        o.tuning = o.tuning.with(Switch::Hiz, false);
        let header: [u32; 4] = [x, y, 0, 0];
        self.gpu
            .queue
            .write_buffer(&self.buffers.probe, 0, bytemuck::cast_slice(&header));
        let held = self.passes_held;
        (self.probing, self.passes_held) = (opts.raster == Raster::Compute, true);
        let drawn = self.draw(frame, &o);
        (self.probing, self.passes_held) = (false, held);
        drawn?;
        let info = self.inspect(x, y)?;
        let visibility = if opts.view.counts_fragments() {
            Visibility::ZBuffer
        } else {
            opts.visibility
        };
        if opts.raster == Raster::Hardware {
            let note = "the hardware path's raster is the GPU's own: no history (draw with --raster compute)";
            return Ok((
                info,
                History {
                    visibility,
                    fragments: Vec::new(),
                    dropped: 0,
                    note: Some(note.into()),
                },
            ));
        }
        let bytes = self.gpu.read_copy("inspect.probe", probe_bytes(), |enc, staging| {
            enc.copy_buffer_to_buffer(&self.buffers.probe, 0, staging, 0, probe_bytes());
        })?;
        let words: &[u32] = bytemuck::cast_slice(&bytes);
        let mut history = history_of(words, visibility);
        let shown = info.triangle.as_ref().map(|t| t.id);
        let winner = history.fragments.iter().find(|f| f.visible).map(|f| f.id);
        if !opts.view.counts_fragments() && shown != winner {
            history.note = Some(format!(
                "the picture shows {} and the history's rules give {}: a bug in rastertoy",
                shown.map_or("no triangle".into(), |t| format!("triangle {t}")),
                winner.map_or("none".into(), |t| format!("triangle {t}")),
            ));
        }
        Ok((info, history))
    }

    /// The instrumented pipelines of `user` (which must be the shader in use).
    pub fn debug_shader(&self, user: &UserShader) -> Result<DebugShader, String> {
        let caps = crate::shader::capabilities(self.gpu.device.features());
        let composed = crate::shader::compose(user, caps, &super::wgsl::debug_stages())
            .map_err(|d| crate::shader::Diagnostics(d).to_string())?;
        let inst = values::instrument(&composed.module, &composed.composition, caps, &composed.debug_sites)?;
        let device = &self.gpu.device;
        let l = &self.layouts;
        let built = self.gpu.scoped("building the inspector's debug pipelines", || {
            let layout = DEBUG.layout(device);
            let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("inspect.debug"),
                bind_group_layouts: &[Some(&l.globals), Some(&l.shading), None, Some(&layout)],
                immediate_size: 0,
            });
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("inspect.debug"),
                source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(inst.module)),
            });
            let fragment = compute_pipeline(device, &pl, &module, "inspect.fragment", "rt_debug_fragment");
            let vertex = compute_pipeline(device, &pl, &module, "inspect.vertex", "rt_debug_vertex");
            // the passes bind their inputs at group 2
            let passes = match &l.passes {
                Some(group) if !composed.passes.is_empty() => {
                    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                        label: Some("inspect.debug.passes"),
                        bind_group_layouts: &[Some(&l.globals), Some(&l.shading), Some(group), Some(&layout)],
                        immediate_size: 0,
                    });
                    (0..PASS_FUNCTIONS.len())
                        .filter(|&p| composed.passes.has(p))
                        .map(|p| {
                            let entry = values::pass_entry(p);
                            (p, compute_pipeline(device, &pl, &module, &entry, &entry))
                        })
                        .collect()
                }
                _ => Vec::new(),
            };
            (fragment, vertex, passes, layout)
        });
        let (fragment, vertex, passes, layout) = built.map_err(|e| e.to_string())?;
        Ok(DebugShader {
            fragment,
            vertex,
            passes,
            layout,
            sites: inst.sites,
            root: composed.composition.root_user_file().to_string(),
        })
    }

    /// The values of `debug`'s shader at the pixel `info` inspected (drawn last): its
    /// fragment() there and vertex() at its triangle's vertices (none on a background
    /// pixel, where fragment() does not run), and each screen pass's function there.
    pub fn shader_values(&self, debug: &DebugShader, info: &PixelInfo) -> Result<Values, GpuError> {
        let (Some(mesh), Some(bound)) = (&self.mesh, &self.bound) else {
            return Err(GpuError::NotReady("no frame rendered"));
        };
        let n = values::buffer_words(debug.sites.len());
        let mut words = vec![0u32; n];
        words[values::H_X] = info.x;
        words[values::H_Y] = info.y;
        words[values::H_SLOTS] = debug.sites.len() as u32;
        // the part that holds the pixel's triangle, the triangle and its vertices in it
        let part_index = info
            .triangle
            .as_ref()
            .map(|t| t.part)
            .filter(|&k| k < bound.parts.len());
        if let (Some(t), Some(part)) = (&info.triangle, part_index.and_then(|k| mesh.parts.get(k))) {
            words[values::H_TRIANGLE] = t.id - part.tri_base;
            words[values::H_VERTICES..values::H_VERTICES + 3].copy_from_slice(&t.part_vertices);
        }
        let gpu = &self.gpu;
        let size = (n * 4) as u64;
        let buffer = gpu.scoped("allocating the inspector's debug buffer", || {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("inspect.debug"),
                size,
                usage: super::resources::STORAGE,
                mapped_at_creation: false,
            })
        })?;
        gpu.queue.write_buffer(&buffer, 0, bytemuck::cast_slice(&words));
        let group = gpu.scoped("binding the inspector's debug buffer", || {
            DEBUG.bind(&gpu.device, &debug.layout, &[("rt_debug", buffer.as_entire_binding())])
        })??;
        let passes: Vec<(usize, &wgpu::ComputePipeline, &wgpu::BindGroup)> = match &self.passes {
            Some(state) => debug
                .passes
                .iter()
                .filter_map(|(p, pipeline)| state.debug_group(*p).map(|g| (*p, pipeline, g)))
                .collect(),
            None => Vec::new(),
        };
        let out = gpu.read_copy("inspect.values", size, |enc, staging| {
            {
                let mut c = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("inspect.values"),
                    timestamp_writes: None,
                });
                if let Some(k) = part_index {
                    c.set_bind_group(0, &bound.globals, &[]);
                    c.set_bind_group(1, &bound.parts[k].shading, &[]);
                    c.set_bind_group(3, &group, &[]);
                    c.set_pipeline(&debug.vertex);
                    c.dispatch_workgroups(1, 1, 1);
                    c.set_pipeline(&debug.fragment);
                    c.dispatch_workgroups(1, 1, 1);
                }
                for (_, pipeline, inputs) in &passes {
                    c.set_bind_group(0, &bound.globals, &[]);
                    c.set_bind_group(1, &bound.parts[0].shading, &[]);
                    c.set_bind_group(2, *inputs, &[]);
                    c.set_bind_group(3, &group, &[]);
                    c.set_pipeline(pipeline);
                    c.dispatch_workgroups(1, 1, 1);
                }
            }
            enc.copy_buffer_to_buffer(&buffer, 0, staging, 0, size);
        })?;
        let w: &[u32] = bytemuck::cast_slice(&out);
        let returned = std::array::from_fn(|i| f32::from_bits(w[values::H_RETURNED + i]));
        Ok(Values {
            fragment: values::decode(&debug.sites, w, 0),
            vertices: [1, 2, 3].map(|a| values::decode(&debug.sites, w, a)),
            passes: passes
                .iter()
                .map(|(p, _, _)| {
                    (
                        PASS_FUNCTIONS[*p],
                        values::decode(&debug.sites, w, values::pass_area(*p)),
                    )
                })
                .collect(),
            sites: debug.sites.clone(),
            returned: part_index.map(|_| returned),
            root: debug.root.clone(),
        })
    }
}

/// The history from the probe's words: ranks, the winner and ties by the visibility's rules.
fn history_of(words: &[u32], visibility: Visibility) -> History {
    let count = words.get(2).copied().unwrap_or(0);
    let kept = count.min(PROBE_CAPACITY) as usize;
    let mut fragments: Vec<Contender> = (0..kept)
        .filter_map(|i| words.get(4 + 4 * i..8 + 4 * i))
        .map(|w| Contender {
            id: w[0],
            depth: if w[2] == u32::MAX {
                f32::from_bits(w[1])
            } else {
                f32::from_bits(w[2])
            },
            plane_depth: f32::from_bits(w[1]),
            clipped: w[2] == u32::MAX,
            visible: false,
            order: 0,
            centroid_depth: f32::from_bits(w[3]),
            tie: false,
        })
        .collect();
    // the painter's rank: far centroids first, ties in id order (visibility_painter64.wgsl)
    let rank = |f: &Contender| ((!f.centroid_depth.to_bits() as u64) << 32) | f.id as u64;
    let mut by_rank: Vec<usize> = (0..fragments.len()).filter(|&i| !fragments[i].clipped).collect();
    by_rank.sort_by_key(|&i| rank(&fragments[i]));
    for (place, &i) in by_rank.iter().enumerate() {
        fragments[i].order = place + 1;
    }
    let key = |f: &Contender| ((f.depth.to_bits() as u64) << 32) | f.id as u64;
    let live = || fragments.iter().filter(|f| !f.clipped);
    let winner = match visibility {
        Visibility::ZBuffer => live().min_by_key(|f| key(f)).map(|f| f.id),
        Visibility::Painter => live().max_by_key(|f| rank(f)).map(|f| f.id),
    };
    let word = |f: &Contender| match visibility {
        Visibility::ZBuffer => f.depth.to_bits(),
        Visibility::Painter => f.centroid_depth.to_bits(),
    };
    let words_seen: Vec<u32> = live().map(word).collect();
    for f in fragments.iter_mut() {
        f.visible = !f.clipped && Some(f.id) == winner;
        f.tie = !f.clipped && words_seen.iter().filter(|&&w| w == word(f)).count() > 1;
    }
    match visibility {
        Visibility::ZBuffer => fragments.sort_by(|a, b| (a.clipped, key(a)).cmp(&(b.clipped, key(b)))),
        Visibility::Painter => fragments.sort_by_key(|f| (f.clipped, f.order)),
    }
    History {
        visibility,
        fragments,
        dropped: count.saturating_sub(PROBE_CAPACITY),
        note: None,
    }
}

/// The history as the inspector prints it.
pub fn history_text(h: &History) -> String {
    let n = h.fragments.len();
    let mut s = String::new();
    if let Some(note) = &h.note {
        s.push_str(&format!("note: {note}\n"));
    }
    let live = h.fragments.iter().filter(|f| !f.clipped).count();
    let plural = if n == 1 { "" } else { "s" };
    match (h.visibility, n) {
        (_, 0) => s.push_str("no triangle's coverage test passed at this pixel\n"),
        (Visibility::ZBuffer, _) => s.push_str(&format!(
            "z-buffer: {n} fragment{plural} passed the coverage test here, nearest first\n"
        )),
        (Visibility::Painter, _) => s.push_str(&format!(
            "painter's algorithm: {n} fragment{plural} passed the coverage test here, in the order painted\n"
        )),
    }
    let winner = h.fragments.iter().find(|f| f.visible);
    let nearest = h
        .fragments
        .iter()
        .filter(|f| !f.clipped)
        .min_by_key(|f| ((f.depth.to_bits() as u64) << 32) | f.id as u64);
    let last = h.fragments.iter().filter(|f| !f.clipped).max_by_key(|f| f.order);
    for f in &h.fragments {
        let why = if f.clipped {
            "clipped: its depth is outside 0..1 (near or far plane), never z-tested".to_string()
        } else if f.visible {
            match h.visibility {
                Visibility::ZBuffer if f.tie => "visible: the nearest, tied, and the smaller id wins".into(),
                Visibility::ZBuffer => "visible: the nearest".into(),
                Visibility::Painter => match nearest.filter(|m| m.id != f.id) {
                    Some(m) => format!("visible: painted last, over triangle {}, which is nearer here", m.id),
                    None => "visible: painted last".into(),
                },
            }
        } else {
            match (h.visibility, winner) {
                (Visibility::ZBuffer, Some(w)) if f.tie => {
                    format!("hidden: as near as triangle {}, whose id is smaller", w.id)
                }
                (Visibility::ZBuffer, Some(w)) => format!("hidden: triangle {} is nearer", w.id),
                (Visibility::Painter, Some(w)) => format!("painted over by triangle {}", w.id),
                (_, None) => "hidden".into(),
            }
        };
        let painted = if f.clipped {
            "not painted".to_string()
        } else {
            format!("painted {} of {live}", f.order)
        };
        s.push_str(&format!(
            "  triangle {:<6} depth {:<11} {painted:<15} {why}\n",
            f.id,
            format!("{}", f.depth)
        ));
    }
    // why the painter's algorithm picks another: its sort key, the centroid's depth
    if let (Some(w), Some(l)) = (winner, last) {
        let tie = h
            .fragments
            .iter()
            .filter(|f| !f.clipped && f.centroid_depth == l.centroid_depth)
            .count()
            > 1;
        let sort = if tie {
            format!(
                "their centroids are equally far ({}), so it paints them in id order",
                l.centroid_depth
            )
        } else {
            format!(
                "it sorts whole triangles by the depth of their centroid ({} is triangle {}'s, the nearest), \
                 not each pixel by its depth",
                l.centroid_depth, l.id
            )
        };
        match h.visibility {
            Visibility::ZBuffer if live > 1 && w.id != l.id => s.push_str(&format!(
                "the painter's algorithm would paint triangle {} last, over the nearer {}:\n  {sort}\n",
                l.id, w.id
            )),
            Visibility::Painter if live > 1 => {
                if let Some(m) = nearest.filter(|m| m.id != w.id) {
                    s.push_str(&format!(
                        "the z-buffer would show triangle {}, the nearest here:\n  {sort}\n",
                        m.id
                    ));
                }
            }
            _ => {}
        }
    }
    if h.dropped > 0 {
        s.push_str(&format!("and {} more fragments, not listed\n", h.dropped));
    }
    s
}

/// The shader's values as the inspector prints them: fragment()'s at the pixel, then
/// vertex()'s at each vertex; by file, function and line, the arguments after the rest.
pub fn values_text(v: &Values) -> String {
    let mut s = match v.returned {
        Some(c) => format!(
            "fragment() at this pixel returned ({}, {}, {}, {})\n",
            c[0], c[1], c[2], c[3]
        ),
        None => "no triangle known here (the background, or the hardware path's raster): fragment()'s values are not recorded\n".into(),
    };
    let root = v.root.as_str();
    let list = |s: &mut String, recorded: &[Recorded]| {
        let mut sorted: Vec<&Recorded> = recorded.iter().collect();
        sorted.sort_by_key(|r| {
            let site = &v.sites[r.site];
            let argument = site.role == values::Role::Argument;
            (
                site.file != root,
                site.file.clone(),
                site.function.clone(),
                argument,
                site.line,
                site.column,
                r.site,
            )
        });
        let (mut file, mut function, mut arguments) = ("", "", false);
        for r in sorted {
            let site = &v.sites[r.site];
            if site.file != file {
                (file, function) = (&site.file, "");
                s.push_str(&format!("  {file}\n"));
            }
            if site.function != function {
                (function, arguments) = (&site.function, false);
                s.push_str(&format!("    {function}()\n"));
            }
            if site.role == values::Role::Argument && !arguments {
                arguments = true;
                s.push_str("      its arguments:\n");
            }
            let value = values::text(site.kind, &r.last);
            let runs = match r.count {
                1 => String::new(),
                n => format!("   (ran {n} times; first {})", values::text(site.kind, &r.first)),
            };
            let at = format!("{}:{}", site.line, site.column);
            s.push_str(&format!("      {at:<8} {} = {value}{runs}\n", site.name));
        }
        if recorded.is_empty() {
            s.push_str("  (no named values in your files ran)\n");
        }
    };
    if v.returned.is_some() {
        list(&mut s, &v.fragment);
    }
    for (name, recorded) in &v.passes {
        s.push_str(&format!("{name}() at this pixel\n"));
        list(&mut s, recorded);
    }
    for (k, vertex) in v.vertices.iter().enumerate() {
        if vertex.is_empty() {
            continue;
        }
        s.push_str(&format!("vertex() at the triangle's vertex {k}\n"));
        list(&mut s, vertex);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(frags: &[(u32, f32, f32)]) -> Vec<u32> {
        let mut w = vec![0, 0, frags.len() as u32, 0];
        for &(id, z, centroid) in frags {
            w.extend([id, z.to_bits(), z.to_bits(), centroid.to_bits()]);
        }
        w
    }

    /// The z-test keeps the nearest; the painter the one with the nearest centroid,
    /// painted last; equal depths are ties that the smaller id wins.
    #[test]
    fn history_ranks_by_the_rules() {
        // triangle 1 is nearer at the pixel, triangle 2's centroid is nearer
        let w = words(&[(2, 0.6, 3.0), (1, 0.4, 5.0)]);
        let z = history_of(&w, Visibility::ZBuffer);
        assert_eq!(z.fragments[0].id, 1);
        assert!(z.fragments[0].visible && !z.fragments[1].visible);
        // the painter paints 1 (far centroid) first, then 2 on top
        assert_eq!((z.fragments[0].order, z.fragments[1].order), (1, 2));
        let p = history_of(&w, Visibility::Painter);
        assert_eq!(p.fragments.iter().find(|f| f.visible).map(|f| f.id), Some(2));
        let t = history_of(&words(&[(7, 0.5, 1.0), (3, 0.5, 2.0)]), Visibility::ZBuffer);
        assert!(t.fragments.iter().all(|f| f.tie));
        assert_eq!(t.fragments.iter().find(|f| f.visible).map(|f| f.id), Some(3));
    }
}
