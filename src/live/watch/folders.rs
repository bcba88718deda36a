//! The worker's watch over the user's folders: each input's folder watched (again when
//! it is deleted and made again), symlinked inputs followed to their targets, what a
//! change touches, and the state of the shader's files.

use super::{identity, key, read_input, state_hash, Kind, Pending, Stamp, Worker, DEBOUNCE};
use notify::Watcher;
use std::path::{Path, PathBuf};
use std::time::Instant;

impl Worker {
    /// Watches `dir` (again, when it was made anew).
    pub(super) fn watch_dir(&mut self, dir: &Path) {
        let id = identity(dir);
        if id.is_some() {
            let _ = self.watcher.unwatch(dir);
            if let Err(e) = self.watcher.watch(dir, notify::RecursiveMode::NonRecursive) {
                log::warn!("cannot watch {}: {e}", dir.display());
            }
        }
        self.dirs.insert(dir.to_path_buf(), id);
    }

    pub(super) fn track(&mut self, file: &Path, kind: Kind) {
        let k = key(file);
        if let Some(dir) = k.parent() {
            if !self.dirs.contains_key(dir) {
                self.watch_dir(&dir.to_path_buf());
            }
        }
        self.files.insert(k.clone(), kind);
        self.follow_link(&k);
    }

    /// When `k` is a symlink, watches its target's folder too. Returns whether the
    /// target changed.
    pub(super) fn follow_link(&mut self, k: &Path) -> bool {
        let target = std::fs::symlink_metadata(k)
            .ok()
            .filter(|m| m.file_type().is_symlink())
            .and_then(|_| std::fs::canonicalize(k).ok());
        let before = self
            .aliases
            .iter()
            .find(|(_, v)| v.as_path() == k)
            .map(|(t, _)| t.clone());
        if before == target {
            return false;
        }
        if let Some(b) = &before {
            self.aliases.remove(b);
        }
        if let Some(t) = &target {
            if let Some(dir) = t.parent() {
                if !self.dirs.contains_key(dir) {
                    self.watch_dir(&dir.to_path_buf());
                }
            }
            self.aliases.insert(t.clone(), k.to_path_buf());
            self.say(format!("{} is a symlink: watching {} too", k.display(), t.display()));
        }
        true
    }

    /// The shader's state now on disk, with `root_bytes` as the root's content.
    pub(super) fn current_state(&self, root: &Path, root_bytes: &[u8]) -> u64 {
        let root_key = key(root);
        let includes: Vec<(PathBuf, Vec<u8>)> = self
            .shader_files
            .iter()
            .filter(|f| **f != root_key)
            .map(|f| (f.clone(), read_input(f, Kind::Shader).unwrap_or_default()))
            .collect();
        let mut files: Vec<(PathBuf, &[u8])> = vec![(root_key, root_bytes)];
        files.extend(includes.iter().map(|(k, b)| (k.clone(), b.as_slice())));
        state_hash(files)
    }

    /// Schedules a reload of `kind`: its files changed now. A `completed` save (the file
    /// closed after a write, or renamed into place) reloads at once, unless it follows
    /// another completed save within a DEBOUNCE (a burst, which waits for the last).
    pub(super) fn touch(&mut self, kind: Kind, completed: bool) {
        let now = Instant::now();
        let stamp = self.stamp(kind);
        let burst = |p: &Pending| p.completed.is_some_and(|t| now - t < DEBOUNCE);
        match self.pending.iter_mut().find(|p| p.kind == kind) {
            Some(p) => {
                p.last = now;
                p.due = if completed && !burst(p) { now } else { now + DEBOUNCE };
                p.stamp = stamp;
                if completed {
                    p.completed = Some(now);
                }
            }
            None => self.pending.push(Pending {
                kind,
                seen: now,
                last: now,
                due: if completed { now } else { now + DEBOUNCE },
                stamp,
                completed: completed.then_some(now),
            }),
        }
    }

    /// The size and time of `kind`'s files (a shader's with its includes).
    pub(super) fn stamp(&self, kind: Kind) -> Vec<Stamp> {
        let paths: Vec<PathBuf> = match kind {
            Kind::Shader => {
                let mut v: Vec<PathBuf> = self.shader_files.iter().cloned().collect();
                v.sort();
                v
            }
            Kind::Mesh => self.inputs.mesh.iter().cloned().collect(),
            Kind::Texture(i) => self.inputs.textures[i].iter().cloned().collect(),
        };
        paths
            .iter()
            .map(|p| {
                std::fs::metadata(p)
                    .ok()
                    .and_then(|m| Some((m.len(), m.modified().ok()?)))
            })
            .collect()
    }

    /// Watched folders deleted and made again, and symlinks that changed target.
    pub(super) fn recheck(&mut self) {
        let dirs: Vec<(PathBuf, Option<(u64, u64)>)> = self.dirs.iter().map(|(d, i)| (d.clone(), *i)).collect();
        for (dir, was) in dirs {
            let now = identity(&dir);
            if now == was {
                continue;
            }
            self.watch_dir(&dir);
            if now.is_none() {
                continue;
            }
            if was.is_some() {
                self.say(format!(
                    "{} was deleted and made again: watching it again",
                    dir.display()
                ));
            } else {
                self.say(format!("{} is back: watching it again", dir.display()));
            }
            let kinds: Vec<Kind> = self
                .files
                .iter()
                .filter(|(f, _)| f.parent() == Some(dir.as_path()))
                .map(|(_, k)| *k)
                .chain(
                    self.aliases
                        .iter()
                        .filter(|(t, _)| t.parent() == Some(dir.as_path()))
                        .filter_map(|(_, f)| self.files.get(f).copied()),
                )
                .collect();
            for k in kinds {
                self.touch(k, false);
            }
        }
        let files: Vec<(PathBuf, Kind)> = self.files.iter().map(|(f, k)| (f.clone(), *k)).collect();
        for (f, kind) in files {
            if self.follow_link(&f) {
                self.touch(kind, false);
            }
        }
    }
}
