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

    pub(super) fn reload_mesh(&mut self, p: &Pending) -> bool {
        let Some(path) = self.inputs.mesh.clone() else {
            return false;
        };
        match Self::read_settled(&path, p) {
            Ok(None) => true,
            Ok(Some(b)) => {
                if self.changed(&path, &b) {
                    let gpu = self.builder.gpu().clone();
                    // refused before it is built: a mesh past the limits would take the
                    // memory of several copies of it to load
                    let triangles = crate::scene::obj::count_triangles(&b);
                    drop(b);
                    if let Err(e) = crate::raster::mesh_fits(&gpu, 0, triangles as usize) {
                        let _ = self.out.send(Reload::InputFailed {
                            message: format!("{}: {e}; keeping the previous mesh", path.display()),
                        });
                        return false;
                    }
                    let msg = match Mesh::load_with_normals(&path.to_string_lossy(), self.inputs.normals) {
                        Ok(mesh) => match crate::raster::mesh_fits(&gpu, mesh.positions.len(), mesh.indices.len()) {
                            Ok(()) => Reload::Mesh { mesh: Box::new(mesh) },
                            Err(e) => Reload::InputFailed {
                                message: format!("{}: {e}; keeping the previous mesh", path.display()),
                            },
                        },
                        Err(e) => Reload::InputFailed {
                            message: format!("{e}; keeping the previous mesh"),
                        },
                    };
                    let _ = self.out.send(msg);
                }
                false
            }
            Err(m) => {
                let _ = self.out.send(Reload::InputFailed {
                    message: format!("{m}; keeping the previous mesh"),
                });
                false
            }
        }
    }

    pub(super) fn reload_texture(&mut self, slot: usize, p: &Pending) -> bool {
        let Some(path) = self.inputs.textures[slot].clone() else {
            return false;
        };
        match Self::read_settled(&path, p) {
            Ok(None) => true,
            Ok(Some(b)) => {
                if self.changed(&path, &b) {
                    let max = self.builder.gpu().device.limits().max_texture_dimension_2d;
                    let msg = match TextureData::load(&path.to_string_lossy()) {
                        Ok(data) if data.width > max || data.height > max => Reload::InputFailed {
                            message: format!(
                                "{} is {}×{}, over this adapter's {max} a side; keeping the previous tex{slot}",
                                path.display(),
                                data.width,
                                data.height
                            ),
                        },
                        Ok(data) => Reload::Texture {
                            slot,
                            data: Box::new(data),
                        },
                        Err(e) => Reload::InputFailed {
                            message: format!("{e}; keeping the previous tex{slot}"),
                        },
                    };
                    let _ = self.out.send(msg);
                }
                false
            }
            Err(m) => {
                let _ = self.out.send(Reload::InputFailed {
                    message: format!("{m}; keeping the previous tex{slot}"),
                });
                false
            }
        }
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
    crate::input::read_capped(path, what, cap)
}
