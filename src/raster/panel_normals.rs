//! `// @panel-normals`: each panel draws the mesh with its own vertex normals. The
//! normals of every panel are uploaded once, beside the mesh, and copied into the mesh's
//! vertex buffer on the GPU before a panel whose normals are not there is drawn.

use super::renderer::Renderer;
use super::resources::{buffer, vertex_records, STORAGE};
use crate::gpu::GpuError;
use crate::scene::{Mesh, Normals};

impl Renderer {
    /// Gives panel k the normals `normals[k]` of `mesh` (the mesh set last, with the
    /// normals it was loaded with: `Normals::File` keeps those). Empty: every panel draws
    /// the mesh's own, as set.
    pub fn set_panel_normals(&mut self, mesh: &Mesh, normals: &[Normals]) -> Result<(), GpuError> {
        if normals.is_empty() {
            if self.inputs_shown.take().is_some() {
                // the mesh's buffer holds a panel's normals: put its own back
                self.set_mesh(mesh)?;
            }
            self.panel_inputs.clear();
            return Ok(());
        }
        let parts = self.mesh_parts();
        if parts != 1 {
            return Err(GpuError::Unsupported(format!(
                "`// @panel-normals` draws a mesh that fits one storage binding, and this one takes {parts} parts"
            )));
        }
        let all: Vec<u32> = (0..mesh.positions.len() as u32).collect();
        let mut inputs = Vec::with_capacity(normals.len());
        for &n in normals {
            let records = vertex_records(&mesh.clone().with_normals(n), &all);
            let bytes: &[u8] = bytemuck::cast_slice(&records);
            let b = self.gpu.scoped("uploading the panels' normals", || {
                buffer(&self.gpu.device, "mesh.panel_vertices", bytes.len() as u64, STORAGE)
            })?;
            self.gpu.queue.write_buffer(&b, 0, bytes);
            inputs.push(b);
        }
        self.panel_inputs = inputs;
        self.inputs_shown = None;
        Ok(())
    }

    /// Puts panel `panel`'s normals into the mesh's vertex buffer, if it has its own and
    /// they are not there already (before the vertex pass of its frame).
    pub(super) fn show_panel_normals(&mut self, panel: u32) -> Result<(), GpuError> {
        let k = (panel as usize).min(self.panel_inputs.len().saturating_sub(1));
        let (Some(from), Some(mesh)) = (self.panel_inputs.get(k), &self.mesh) else {
            return Ok(());
        };
        if self.inputs_shown == Some(k) {
            return Ok(());
        }
        let to = &mesh.parts[0].vertex_in;
        self.gpu.scoped("copying a panel's normals", || {
            let mut enc = self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("panel normals"),
            });
            enc.copy_buffer_to_buffer(from, 0, to, 0, from.size().min(to.size()));
            self.gpu.queue.submit([enc.finish()]);
        })?;
        self.inputs_shown = Some(k);
        Ok(())
    }
}
