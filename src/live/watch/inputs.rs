//! The worker's mesh and texture reloads, and how it reads a watched file: through the
//! guarded reader, telling a file not written yet from one that failed.

use super::*;

impl Worker {
    /// Reads a file, telling "not there yet" (empty or missing, within SETTLE of the
    /// last event on it) from a real failure.
    pub(super) fn read_settled(path: &Path, p: &Pending) -> Result<Option<Vec<u8>>, String> {
        let settling = p.last.elapsed() < SETTLE;
        match read_input(path, p.kind) {
            Ok(b) if b.is_empty() && settling => Ok(None),
            Ok(b) if b.is_empty() => Err(format!("{} is empty", path.display())),
            Ok(b) => Ok(Some(b)),
            Err(_) if settling => Ok(None),
            Err(e) => Err(e),
        }
    }

    pub(super) fn changed(&mut self, path: &Path, bytes: &[u8]) -> bool {
        let h = hash(bytes);
        self.hashes.insert(key(path), h) != Some(h)
    }

    /// Reloads one input from the bytes read once: `load` makes the message from them
    /// (a refusal says "keeping the previous `what`"). True to be called again shortly
    /// (the file is mid-save). A mesh has changed when any file it reads has.
    fn reload_input(
        &mut self,
        path: &Path,
        p: &Pending,
        what: &str,
        load: impl FnOnce(&mut Self, Vec<u8>) -> Result<Reload, String>,
    ) -> bool {
        let message = match Self::read_settled(path, p) {
            Ok(None) => return true,
            Ok(Some(b)) if !self.changed(path, &self.state(path, p.kind, &b)) => return false,
            Ok(Some(b)) => match load(self, b) {
                Ok(reload) => {
                    let _ = self.out.send(reload);
                    return false;
                }
                Err(m) => m,
            },
            Err(m) => m,
        };
        let _ = self.out.send(Reload::InputFailed {
            message: format!("{message}; keeping the previous {what}"),
        });
        false
    }

    /// What a change of `path` is judged by: its bytes, and for a mesh those of the
    /// files it reads besides (a glTF's buffers and images).
    pub(super) fn state(&self, path: &Path, kind: Kind, bytes: &[u8]) -> Vec<u8> {
        let mut state = bytes.to_vec();
        if kind == Kind::Mesh {
            for s in self.inputs.mesh_sources.iter().filter(|s| key(s) != key(path)) {
                state.extend(read_input(s, Kind::Mesh).unwrap_or_default());
            }
        }
        state
    }

    pub(super) fn reload_mesh(&mut self, p: &Pending) -> bool {
        let Some(path) = self.inputs.mesh.clone() else {
            return false;
        };
        let normals = self.inputs.normals;
        self.reload_input(&path, p, "mesh", |w, bytes| {
            let gpu = w.builder.gpu().clone();
            let name = path.display();
            let mesh = if crate::scene::is_gltf(&path) {
                // read again with its buffers and images
                crate::scene::Mesh::load_with_normals(&path.to_string_lossy(), normals).map_err(|e| e.to_string())?
            } else {
                // refused before it is built: a mesh past the limits would take the memory
                // of several copies of it to load
                let triangles = crate::scene::obj::count_triangles(&bytes);
                crate::raster::mesh_fits(&gpu, 0, triangles as usize).map_err(|e| format!("{name}: {e}"))?;
                crate::scene::obj::load_obj_bytes(&name.to_string(), &bytes)
                    .map_err(|e| e.to_string())?
                    .with_normals(normals)
            };
            crate::raster::mesh_fits(&gpu, mesh.positions.len(), mesh.indices.len())
                .map_err(|e| format!("{name}: {e}"))?;
            // the files it reads now are the ones watched
            w.inputs.mesh_sources = mesh.sources.clone();
            for s in &mesh.sources {
                w.track(s, Kind::Mesh);
            }
            Ok(Reload::Mesh { mesh: Box::new(mesh) })
        })
    }

    pub(super) fn reload_texture(&mut self, slot: usize, p: &Pending) -> bool {
        let Some(path) = self.inputs.textures[slot].clone() else {
            return false;
        };
        self.reload_input(&path, p, &format!("tex{slot}"), |w, bytes| {
            let max = w.builder.gpu().device.limits().max_texture_dimension_2d;
            let data = TextureData::decode(&path.to_string_lossy(), bytes).map_err(|e| e.to_string())?;
            if data.width > max || data.height > max {
                return Err(format!(
                    "{} is {}×{}, over this adapter's {max} a side",
                    path.display(),
                    data.width,
                    data.height
                ));
            }
            Ok(Reload::Texture {
                slot,
                data: Box::new(data),
            })
        })
    }
}

/// A watched file's bytes, through the guarded reader with its kind's cap (a mesh's
/// own is checked again when it is loaded).
pub(super) fn read_input(path: &Path, kind: Kind) -> Result<Vec<u8>, String> {
    let (what, cap) = match kind {
        Kind::Shader => ("shader", crate::input::MAX_SHADER_BYTES),
        Kind::Mesh => ("mesh", crate::input::MAX_MESH_BYTES),
        Kind::Texture(_) => ("texture", crate::input::MAX_IMAGE_BYTES),
    };
    crate::input::read_capped(path, what, cap).map_err(|e| e.to_string())
}
