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
