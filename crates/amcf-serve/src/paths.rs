//! The root folder and the paths clients may name in it.
//!
//! A client sends a path relative to the root (`OTB/Dog1`). It is refused when it names a parent
//! folder (`..`), a drive or an absolute path, and after resolving symbolic links it must still
//! be under the root: a link pointing out of the root cannot be followed.

use std::path::{Component, Path, PathBuf};

use crate::ServeError;

/// The canonical root folder.
#[derive(Debug, Clone)]
pub struct Root {
    dir: PathBuf,
}

impl Root {
    /// Opens a root folder (it must exist).
    pub fn new(dir: &Path) -> Result<Self, ServeError> {
        let dir = dir
            .canonicalize()
            .map_err(|e| ServeError::NotFound(format!("root {}: {e}", dir.display())))?;
        if !dir.is_dir() {
            return Err(ServeError::NotFound(format!(
                "root {} is not a folder",
                dir.display()
            )));
        }
        Ok(Root { dir })
    }

    /// The canonical root.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The existing file or folder `rel` names under the root, canonicalised.
    pub fn resolve(&self, rel: &str) -> Result<PathBuf, ServeError> {
        let forbidden = || ServeError::Forbidden(format!("{rel:?} is not a path under the root"));
        if rel.contains('\0') {
            return Err(forbidden());
        }
        let rel_path = Path::new(rel.trim_start_matches('/'));
        let mut joined = self.dir.clone();
        for c in rel_path.components() {
            match c {
                Component::Normal(part) => joined.push(part),
                Component::CurDir => {}
                Component::ParentDir | Component::RootDir | Component::Prefix(_) => {
                    return Err(forbidden())
                }
            }
        }
        let canon = joined
            .canonicalize()
            .map_err(|_| ServeError::NotFound(format!("{rel:?} does not exist under the root")))?;
        if !canon.starts_with(&self.dir) {
            return Err(forbidden());
        }
        Ok(canon)
    }

    /// `path` (under the root) relative to it, with `/` separators.
    pub fn relative(&self, path: &Path) -> String {
        path.strip_prefix(&self.dir)
            .map(|p| {
                p.components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/")
            })
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parent_folders_absolute_paths_and_links_out_are_refused() {
        let t = tempfile::tempdir().unwrap();
        let root = t.path().join("root");
        std::fs::create_dir_all(root.join("a/b")).unwrap();
        std::fs::write(t.path().join("secret.txt"), "x").unwrap();
        let r = Root::new(&root).unwrap();
        assert_eq!(
            r.resolve("a/b").unwrap(),
            root.canonicalize().unwrap().join("a/b")
        );
        assert_eq!(
            r.resolve("/a").unwrap(),
            root.canonicalize().unwrap().join("a")
        );
        assert_eq!(r.resolve("").unwrap(), root.canonicalize().unwrap());
        for bad in ["..", "../secret.txt", "a/../../secret.txt", "a/\0"] {
            assert!(
                matches!(r.resolve(bad), Err(ServeError::Forbidden(_))),
                "{bad}"
            );
        }
        assert!(matches!(r.resolve("nope"), Err(ServeError::NotFound(_))));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(t.path().join("secret.txt"), root.join("link")).unwrap();
            assert!(matches!(r.resolve("link"), Err(ServeError::Forbidden(_))));
        }
        assert_eq!(r.relative(&r.resolve("a/b").unwrap()), "a/b");
    }
}
