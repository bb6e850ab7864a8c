//! What the binary's file tests share: the binary, the project root, the independent Python
//! readers of `tests/independent/` (meshio and gmsh, which `.ci/run` installs), and a child run
//! measured by the kernel.
//!
//! The Python cross-checks run when `SOURCEGRID_INDEPENDENT=1` is set (`.ci/run` sets it after
//! `pip install -r .ci/requirements.txt`); then a missing Python or module fails the test. Without
//! the switch each cross-check says on standard error that it is skipped, and the test goes on
//! with its own assertions — so a fresh clone passes `cargo test --workspace` with the Rust
//! toolchain alone.
#![allow(dead_code)] // each test file uses a part

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `sourcegrid` binary under test.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sourcegrid"))
}

/// The project's root folder.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The environment switch that runs the independent Python readers.
pub const INDEPENDENT: &str = "SOURCEGRID_INDEPENDENT";

/// Whether the independent Python readers run (`SOURCEGRID_INDEPENDENT=1`).
pub fn independent_checks() -> bool {
    std::env::var(INDEPENDENT).is_ok_and(|v| v == "1")
}

/// Run `tests/independent/<script>` with arguments (Python with meshio, gmsh and numpy); its
/// standard output, or `None` (said on standard error) when the switch is off.
pub fn python(script: &str, args: &[&std::ffi::OsStr]) -> Option<Vec<u8>> {
    if !independent_checks() {
        eprintln!(
            "skipped: the independent check {script} (set {INDEPENDENT}=1 after pip install -r .ci/requirements.txt)"
        );
        return None;
    }
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/independent").join(script);
    let out = Command::new("python3")
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{INDEPENDENT}=1 but python3 does not run: {e}"));
    assert!(out.status.success(), "{} {args:?} failed: {}", script.display(), String::from_utf8_lossy(&out.stderr));
    Some(out.stdout)
}

/// Run the independent reader `tests/independent/<script>` on a grid file; its JSON, or `None`
/// when the switch is off.
pub fn independent(script: &str, path: &Path) -> Option<serde_json::Value> {
    python(script, &[path.as_os_str()]).map(|out| serde_json::from_slice(&out).unwrap())
}

/// A child process's exit status, standard error, and what it cost by the kernel's account of
/// that child alone (`wait4`'s resource usage).
pub struct Measured {
    /// The exit status (a signal's number negated).
    pub status: i32,
    /// Its standard error.
    pub stderr: String,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// User and system CPU seconds.
    pub cpu_seconds: f64,
    /// Peak resident memory, MB.
    pub max_rss_mb: f64,
}

/// Run `cmd` (standard output discarded) and measure it. The child is reaped by `wait4`, which
/// `Child::wait` would not let us call with its resource usage.
#[allow(clippy::zombie_processes)]
pub fn measured(mut cmd: Command) -> Measured {
    use std::io::Read;
    let start = std::time::Instant::now();
    let mut child =
        cmd.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().expect("the child starts");
    let mut stderr = String::new();
    child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    // SAFETY: the child's pid is ours and not yet reaped; `status` and `usage` are valid outputs.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4: {}", std::io::Error::last_os_error());
    let seconds = start.elapsed().as_secs_f64();
    let time = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    let status = if libc::WIFEXITED(status) { libc::WEXITSTATUS(status) } else { -libc::WTERMSIG(status) };
    Measured {
        status,
        stderr,
        seconds,
        cpu_seconds: time(usage.ru_utime) + time(usage.ru_stime),
        max_rss_mb: usage.ru_maxrss as f64 / 1024.0,
    }
}

/// A grid file read back: by `check` (always) — valid, and the report's counts of cells and
/// boundary triangles — and by the independent reader `check_volume.py` (meshio, when the
/// independent checks run) — the same counts, every cell positive at all its corners, the faces
/// with one cell exactly the boundary triangles and quadrilaterals facing out, the same volume.
/// `check`'s JSON.
pub fn read_back(file: &Path, report: &serde_json::Value) -> serde_json::Value {
    let name = file.display();
    let out = bin().arg("check").arg(file).output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let c: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(c["valid"], true, "{name}: {}", c["defects"]);
    for key in ["nodes", "tetrahedra", "prisms", "pyramids", "triangles", "quadrilaterals"] {
        if !report[key].is_null() {
            assert_eq!(c[key], report[key], "{name} {key}");
        }
    }
    let volume = c["volume"].as_f64().unwrap();
    let Some(m) = independent("check_volume.py", file) else { return c };
    assert_eq!(m["points"], c["nodes"], "{name}: {m}");
    for key in ["tetrahedra", "prisms", "pyramids", "triangles", "quadrilaterals"] {
        if !report[key].is_null() {
            assert_eq!(m[key], report[key], "{name} {key}: {m}");
        }
    }
    assert!(m["min_volume6"].as_f64().unwrap() > 0.0, "{name}: {m}");
    assert_eq!(m["boundary_is_surface"], true, "{name}: {m}");
    assert_eq!(m["faces_used_more_than_twice"], 0, "{name}: {m}");
    let faces = report["triangles"].as_u64().unwrap() + report["quadrilaterals"].as_u64().unwrap_or(0);
    assert_eq!(m["outward_faces"], faces, "{name}: {m}");
    // A prism or pyramid whose quadrilaterals are not planar has a volume that depends on how
    // they are split, and the two readers split them differently: to the bit only for tetrahedra.
    let theirs = m["volume"].as_f64().unwrap();
    let mixed = c["prisms"].as_u64().unwrap_or(0) + c["pyramids"].as_u64().unwrap_or(0) > 0;
    let tolerance = if mixed { 1e-4 } else { 1e-9 };
    assert!((theirs - volume).abs() <= tolerance * volume.abs(), "{name}: volume {theirs} vs check's {volume}");
    c
}

/// The layer columns of a VTU grid with prisms, followed up its prisms (a prism's node k + 3
/// lies above its node k) from the wall nodes (those no prism has above another): their count,
/// the fewest and most segments, and the worst relative error of a segment's length against
/// δ₁·gᵏ⁻¹. The independent reader (`measure_layers.py`, meshio) measures the same when it runs.
pub fn columns(vtu: &Path, first: &str, growth: &str) -> serde_json::Value {
    let grid = mesh::format::read(vtu).unwrap();
    let (h1, g): (f64, f64) = (first.parse().unwrap(), growth.parse().unwrap());
    let mut above = std::collections::BTreeMap::new();
    for p in &grid.prisms {
        for k in 0..3 {
            above.insert(p[k], p[k + 3]);
        }
    }
    let tops: std::collections::BTreeSet<u32> = above.values().copied().collect();
    let (mut walls, mut shortest, mut longest, mut worst) = (0, usize::MAX, 0, 0.0f64);
    for &wall in above.keys().filter(|n| !tops.contains(n)) {
        let (mut n, mut k) = (wall, 0);
        while let Some(&up) = above.get(&n) {
            k += 1;
            let h = (grid.surface.points[up as usize] - grid.surface.points[n as usize]).norm();
            let law = h1 * g.powi(k as i32 - 1);
            worst = worst.max((h - law).abs() / law);
            n = up;
        }
        walls += 1;
        (shortest, longest) = (shortest.min(k), longest.max(k));
    }
    let ours = serde_json::json!({
        "columns": walls, "min_segments": if walls == 0 { 0 } else { shortest },
        "max_segments": longest, "max_relative_error": worst,
    });
    let name = vtu.display();
    if let Some(out) = python("measure_layers.py", &[vtu.as_os_str(), first.as_ref(), growth.as_ref()]) {
        let theirs: serde_json::Value = serde_json::from_slice(&out).unwrap();
        for key in ["columns", "min_segments", "max_segments"] {
            assert_eq!(theirs[key], ours[key], "{name}: {key}: meshio {theirs} vs {ours}");
        }
        let (a, b) = (theirs["max_relative_error"].as_f64().unwrap(), worst);
        assert!((a - b).abs() < 1e-6, "{name}: meshio {a} vs {b}");
    }
    ours
}
