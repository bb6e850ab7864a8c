//! What the tests and benchmarks share: the public CAD files vendored in the repository's
//! `cad/` folder (with their provenance in `cad/README.md`), their independent reference values
//! (`cad/reference.json`), and scratch folders. A dev-dependency only: nothing ships with it.
#![warn(missing_docs)]

use std::path::PathBuf;

/// The repository's root folder.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The path of the vendored public CAD file `name` in `cad/`. Panics naming the file when it is
/// absent: tests must not pass without the files they check.
pub fn cad(name: &str) -> PathBuf {
    let p = root().join("cad").join(name);
    assert!(p.is_file(), "{} is absent: the tests read the public CAD files vendored in cad/", p.display());
    p
}

/// Open CASCADE's figures for one vendored CAD file (`cad/reference.json`, written by
/// `cad/reference.py` through the gmsh module): the independent values the readers are checked
/// against, kept in the repository so that the tests need no Python.
#[derive(Clone, Debug)]
pub struct Reference {
    /// Face areas in Open CASCADE's face order.
    pub faces: Vec<f64>,
    /// Their sum.
    pub area: f64,
    /// The volume of each solid Open CASCADE finds (none for a bag of faces).
    pub solid_volumes: Vec<f64>,
    /// Each solid's bounding box (min x, y, z, max x, y, z), enlarged by OCC's tolerance.
    pub solid_boxes: Vec<[f64; 6]>,
}

/// The reference values of `cad/<name>`. Panics when the file has none.
pub fn reference(name: &str) -> Reference {
    let path = root().join("cad/reference.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let all: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v = &all["files"][name];
    assert!(v.is_object(), "{} has no entry for {name}: run python3 cad/reference.py", path.display());
    let numbers = |key: &str| -> Vec<f64> {
        v[key].as_array().unwrap_or_else(|| panic!("{name}: no {key}")).iter().map(|x| x.as_f64().unwrap()).collect()
    };
    let boxes = v["solid_boxes"].as_array().unwrap_or_else(|| panic!("{name}: no solid_boxes"));
    let solid_boxes = boxes
        .iter()
        .map(|b| std::array::from_fn(|k| b[k].as_f64().unwrap_or_else(|| panic!("{name}: a solid box"))))
        .collect();
    Reference {
        faces: numbers("faces"),
        area: v["area"].as_f64().unwrap(),
        solid_volumes: numbers("solid_volumes"),
        solid_boxes,
    }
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
