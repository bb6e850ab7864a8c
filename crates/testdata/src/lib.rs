//! Where the tests and benchmarks find the shared public IGES files (`../shared/geometry` beside
//! the project, or `$SOURCEGRID_SHARED/geometry`). A dev-dependency only: nothing ships with it.
#![warn(missing_docs)]

use std::path::PathBuf;

/// The path of `name` in the shared geometry folder. Panics with a message saying the file is
/// absent (and how to point at another copy): tests must not pass without the files they check.
pub fn shared_geometry(name: &str) -> PathBuf {
    let root = std::env::var_os("SOURCEGRID_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let p = root.join("geometry").join(name);
    assert!(
        p.is_file(),
        "{} is absent: the tests and benchmarks read the public IGES files in ../shared/geometry beside the project (set SOURCEGRID_SHARED to their parent folder)",
        p.display()
    );
    p
}

/// A test's scratch folder, `sourcegrid-{label}-{process id}` in the system's temporary folder:
/// made empty when created, removed when dropped — unless the test is failing (panicking), when
/// it is kept and its path printed, for inspection.
pub struct Scratch(PathBuf);

impl Scratch {
    /// A new, empty scratch folder (a leftover of the same name is removed first).
    pub fn new(label: &str) -> Scratch {
        let p = std::env::temp_dir().join(format!("sourcegrid-{label}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap_or_else(|e| panic!("cannot make {}: {e}", p.display()));
        Scratch(p)
    }
}

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept {} for inspection", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scratch_is_empty_when_made_and_gone_when_dropped() {
        let p = {
            let s = Scratch::new("scratch-test");
            assert!(s.is_dir() && std::fs::read_dir(&*s).unwrap().next().is_none());
            std::fs::write(s.join("a.txt"), "x").unwrap();
            s.to_path_buf()
        };
        assert!(!p.exists(), "{} left behind", p.display());
        // Kept when the test fails.
        let kept = std::panic::catch_unwind(|| {
            let s = Scratch::new("scratch-kept");
            std::fs::write(s.join("a.txt"), "x").unwrap();
            panic!("{}", s.display());
        });
        let p = std::env::temp_dir().join(format!("sourcegrid-scratch-kept-{}", std::process::id()));
        assert!(kept.is_err() && p.join("a.txt").is_file());
        std::fs::remove_dir_all(&p).unwrap();
    }
}
