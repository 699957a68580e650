//! A scratch folder for one test: a fresh temporary root (named after the test binary and the
//! folder), removed with everything in it when the test ends, passed or failed.

use std::ops::Deref;
use std::path::{Path, PathBuf};

/// The folder `path` inside a temporary root that lives as long as this value.
pub struct Scratch {
    _root: tempfile::TempDir,
    path: PathBuf,
}

impl Scratch {
    /// The folder `name` in a new temporary root: created empty when `create`, otherwise left for
    /// the command under test to create.
    pub fn new(prefix: &str, name: &str, create: bool) -> Scratch {
        let root = tempfile::Builder::new()
            .prefix(&format!("prv-{prefix}-"))
            .tempdir()
            .expect("a temporary folder");
        let path = root.path().join(name);
        if create {
            std::fs::create_dir_all(&path).expect("the scratch folder");
        }
        Scratch { _root: root, path }
    }
}

impl Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}
