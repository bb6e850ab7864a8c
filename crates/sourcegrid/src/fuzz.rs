//! An in-tree mutation fuzzer for every reader of user input (issue #8), on stable Rust: the
//! IGES reader, the case file (parse, model, sizing field), the points CSV rows, and every grid
//! reader behind `check`. Seeds are the project's own files; each iteration applies one to
//! four mutations (bit flips, cut or repeated ranges, swapped lines, numbers replaced by
//! hostile ones, truncation) and feeds the result to the target. A panic is a finding: the
//! input is saved under `target/fuzz-findings/` and the run fails naming it.
//!
//! CI runs each target for a couple of seconds; long runs:
//! `SOURCEGRID_FUZZ_SECONDS=900 cargo test --release -p sourcegrid --bin sourcegrid fuzz -- --nocapture`
//! (seconds per target; the seed of each iteration is printed with any finding; set
//! `SOURCEGRID_FUZZ_SEED` (hex) to a new start so that a run does not repeat an earlier one;
//! `SOURCEGRID_FUZZ_READERS=su2,stl` fuzzes only those grid readers).

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// SplitMix64: a small deterministic generator (the same seeds give the same inputs).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers that break naive readers.
const HOSTILE: [&str; 14] = [
    "0",
    "-1",
    "-2147483648",
    "2147483647",
    "4294967296",
    "999999999999999",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "1e-320",
    "",
    "00000000000000000000001",
    "1.0e+",
];

/// One mutation of `b`.
fn mutate(b: &mut Vec<u8>, rng: &mut Rng) {
    let n = b.len();
    match rng.below(7) {
        0 if n > 0 => {
            let i = rng.below(n);
            b[i] ^= 1 << rng.below(8);
        }
        1 if n > 0 => {
            let i = rng.below(n);
            let len = rng.below((n - i).min(64) + 1);
            b.drain(i..i + len);
        }
        2 if n > 0 => {
            let i = rng.below(n);
            let len = rng.below((n - i).min(256) + 1);
            let chunk: Vec<u8> = b[i..i + len].to_vec();
            let at = rng.below(n + 1);
            b.splice(at..at, chunk);
        }
        3 => {
            // Replace a number (a run of digits, signs, dots, exponents) by a hostile one.
            let starts: Vec<usize> =
                (0..n).filter(|&i| b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_digit())).collect();
            if !starts.is_empty() {
                let i = starts[rng.below(starts.len())];
                let mut j = i;
                while j < n && (b[j].is_ascii_digit() || b"+-.eE".contains(&b[j])) {
                    j += 1;
                }
                b.splice(i..j, HOSTILE[rng.below(HOSTILE.len())].bytes());
            }
        }
        4 if n > 0 => b.truncate(rng.below(n)),
        5 => {
            // Swap two lines.
            let lines: Vec<usize> = (0..n).filter(|&i| b[i] == b'\n').collect();
            if lines.len() > 2 {
                let (x, y) = (rng.below(lines.len() - 1), rng.below(lines.len() - 1));
                let (x, y) = (x.min(y), x.max(y));
                if x < y {
                    let a = b[lines[x] + 1..=lines[x + 1]].to_vec();
                    let c = b[lines[y] + 1..=lines[y + 1]].to_vec();
                    let mut out = b[..=lines[x]].to_vec();
                    out.extend(&c);
                    out.extend(&b[lines[x + 1] + 1..=lines[y]]);
                    out.extend(&a);
                    out.extend(&b[lines[y + 1] + 1..]);
                    *b = out;
                }
            }
        }
        _ => {
            let at = rng.below(n + 1);
            let junk: Vec<u8> = (0..rng.below(8) + 1).map(|_| rng.next() as u8).collect();
            b.splice(at..at, junk);
        }
    }
}

/// The first input's seed: `SOURCEGRID_FUZZ_SEED` (so that a later run explores new inputs
/// instead of repeating an earlier one's), else 0x5eed_0000.
fn first_seed() -> u64 {
    std::env::var("SOURCEGRID_FUZZ_SEED")
        .ok()
        .and_then(|s| u64::from_str_radix(s.trim_start_matches("0x"), 16).ok())
        .unwrap_or(0x5eed_0000)
}

/// Seconds per target: `SOURCEGRID_FUZZ_SECONDS`, else 2.
fn budget() -> Duration {
    let s = std::env::var("SOURCEGRID_FUZZ_SECONDS").ok().and_then(|s| s.parse::<f64>().ok()).unwrap_or(2.0);
    Duration::from_secs_f64(s)
}

/// Whether the grid reader `name` is fuzzed in this run: `SOURCEGRID_FUZZ_READERS` (a comma-separated
/// list of format names, e.g. `su2,stl`, so that two runs can share the readers between them), else all.
fn chosen_reader(name: &str) -> bool {
    match std::env::var("SOURCEGRID_FUZZ_READERS") {
        Ok(list) => list.split(',').any(|n| n.trim() == name),
        Err(_) => true,
    }
}

/// Where findings are saved.
fn findings() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/fuzz-findings")
}

/// The input being run: since when (wall clock, and the fuzzing thread's CPU time), its seed,
/// its bytes, and whether the run is over.
type Current = (Instant, Option<Duration>, u64, Vec<u8>, bool);

/// Longest CPU time one input may take before it counts as a hang. CPU time, not wall clock: a
/// fuzzer run under `nice` beside other work gets a small share of a core, so a garbled IGES face
/// whose integral spends its whole budget (3–5 s of CPU) took over a minute of wall clock.
const HANG: Duration = Duration::from_secs(20);

/// Longest wall-clock time, where the CPU time cannot be read (not Linux) or the input waits
/// without running.
const HANG_WALL: Duration = Duration::from_secs(600);

/// The `schedstat` file of the calling thread (Linux): its first field is the thread's time on
/// a CPU, in nanoseconds.
fn thread_schedstat() -> Option<PathBuf> {
    let task = std::fs::read_link("/proc/thread-self").ok()?;
    Some(Path::new("/proc").join(task).join("schedstat"))
}

/// CPU time from a `schedstat` file.
fn cpu_time(schedstat: &Path) -> Option<Duration> {
    let text = std::fs::read_to_string(schedstat).ok()?;
    Some(Duration::from_nanos(text.split_whitespace().next()?.parse().ok()?))
}

/// Fuzz `target` from `seeds` for the budget; panics (the test fails) on a finding. A watchdog
/// thread saves an input that runs longer than [`HANG`] and ends the process (a hang cannot be
/// unwound).
fn fuzz(name: &str, seeds: &[Vec<u8>], target: &dyn Fn(&[u8])) -> usize {
    use std::sync::{Arc, Mutex};
    assert!(!seeds.is_empty(), "{name}: no seeds");
    let until = Instant::now() + budget();
    let current: Arc<Mutex<Current>> = Arc::new(Mutex::new((Instant::now(), None, 0, Vec::new(), false)));
    let watch = Arc::clone(&current);
    let label = name.to_string();
    let schedstat = thread_schedstat();
    let clock = schedstat.clone();
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(500));
        let c = watch.lock().unwrap_or_else(|e| e.into_inner());
        if c.4 {
            return;
        }
        let cpu = match (c.1, clock.as_deref().and_then(cpu_time)) {
            (Some(start), Some(now)) => now.saturating_sub(start),
            _ => Duration::ZERO,
        };
        if cpu > HANG || c.0.elapsed() > HANG_WALL {
            let _ = std::fs::create_dir_all(findings());
            let file = findings().join(format!("{label}-{:x}-hang.bin", c.2));
            let _ = std::fs::write(&file, &c.3);
            eprintln!(
                "{label}: an input ran {cpu:?} of CPU, {:?} of wall clock; saved as {} (seed {:#x})",
                c.0.elapsed(),
                file.display(),
                c.2
            );
            std::process::exit(101);
        }
    });
    let mut iterations = 0;
    let first = first_seed();
    while Instant::now() < until {
        let seed = first + iterations as u64;
        let mut rng = Rng(seed);
        let mut input = seeds[rng.below(seeds.len())].clone();
        for _ in 0..rng.below(4) + 1 {
            mutate(&mut input, &mut rng);
        }
        {
            let mut c = current.lock().unwrap_or_else(|e| e.into_inner());
            *c = (Instant::now(), schedstat.as_deref().and_then(cpu_time), seed, input.clone(), false);
        }
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| target(&input)));
        if result.is_err() {
            let _ = std::fs::create_dir_all(findings());
            let file = findings().join(format!("{name}-{seed:x}.bin"));
            let _ = std::fs::write(&file, &input);
            panic!("{name}: a panic on the input saved as {} (seed {seed:#x})", file.display());
        }
        iterations += 1;
    }
    current.lock().unwrap_or_else(|e| e.into_inner()).4 = true;
    eprintln!("fuzz {name}: {iterations} inputs, no finding");
    iterations
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.extension().is_some_and(|e| e == ext)).collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The watchdog's clock is the fuzzing thread's CPU time: it advances while the thread works
/// (on Linux, where it can be read), whatever else the machine runs.
#[test]
fn the_watchdog_clock_is_cpu_time() {
    let Some(file) = thread_schedstat() else { return };
    let start = cpu_time(&file).expect("schedstat reads");
    let wall = Instant::now();
    let mut x = 0u64;
    while cpu_time(&file).unwrap() < start + Duration::from_millis(20) && wall.elapsed() < Duration::from_secs(30) {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
    }
    std::hint::black_box(x);
    let spent = cpu_time(&file).unwrap() - start;
    assert!(spent >= Duration::from_millis(20), "{spent:?} of CPU in {:?}", wall.elapsed());
    // It is this thread's time: no more than the wall clock that passed.
    assert!(spent <= wall.elapsed() + Duration::from_millis(10), "{spent:?} in {:?}", wall.elapsed());
}

#[test]
fn fuzz_iges_reader() {
    let mut seeds: Vec<Vec<u8>> =
        files(&root().join("crates/geometry/tests/data"), "igs").iter().map(|p| std::fs::read(p).unwrap()).collect();
    // The small public files (the M6 is slow to re-read in a debug build).
    for name in ["sphere-rational.igs", "cube-bounded-surfaces.igs"] {
        seeds.push(std::fs::read(root().join("cad").join(name)).unwrap());
    }
    fuzz("iges", &seeds, &|b| {
        let _ = geometry::iges::read(&String::from_utf8_lossy(b));
    });
}

#[test]
fn fuzz_step_reader() {
    // The small files (the M6 and the block are slow to re-read in a debug build): public ones,
    // an assembly and a seam face; in a release build the M6 too, for its B-spline faces'
    // PCURVEs.
    let mut names = vec!["hemisph-cyl.stp", "cube_filet.stp", "nested-assembly.stp", "seam-cylinder-in-box.stp"];
    if !cfg!(debug_assertions) {
        names.push("onera-m6-sharp-te.stp");
    }
    let seeds: Vec<Vec<u8>> = names.iter().map(|n| std::fs::read(root().join("cad").join(n)).unwrap()).collect();
    fuzz("step", &seeds, &|b| {
        let _ = geometry::step::read(&String::from_utf8_lossy(b));
    });
}

#[test]
fn fuzz_case_files() {
    // Cases of primitives only (an IGES case re-reads its file on every input).
    let cases: Vec<PathBuf> = files(&root().join("examples"), "toml")
        .into_iter()
        .chain(files(&root().join("docs/cases"), "toml"))
        .filter(|p| std::fs::read_to_string(p).is_ok_and(|t| !t.contains("file =")))
        .collect();
    let seeds: Vec<Vec<u8>> = cases.iter().map(|p| std::fs::read(p).unwrap()).collect();
    let path = root().join("examples/fuzzed.toml");
    fuzz("case", &seeds, &|b| {
        let Ok(case) = crate::case::Case::parse(&path, String::from_utf8_lossy(b).into_owned()) else { return };
        let Ok(model) = crate::model::build(&case) else { return };
        let _ = crate::field::build(&case, &model, None);
    });
}

#[test]
fn fuzz_points_rows() {
    let seeds = vec![b"x,y,z\n0,0,0\n1.5,-2,3e-3\n# comment\n\n4,5,6\n".to_vec()];
    let path = Path::new("points.csv");
    fuzz("points", &seeds, &|b| {
        for (k, line) in String::from_utf8_lossy(b).lines().enumerate() {
            let _ = crate::points::parse_row(line, k + 1, path);
        }
    });
}

#[test]
fn fuzz_grid_readers() {
    use mesh::format::{self, Format, NAMES};
    // Seeds: a cube of six tetrahedra around its diagonal, in every format.
    let c = |k: u32| mesh::Point3::new((k & 1) as f64, (k >> 1 & 1) as f64, (k >> 2 & 1) as f64);
    let tets: Vec<[u32; 4]> = [[1, 3], [3, 2], [2, 6], [6, 4], [4, 5], [5, 1]]
        .iter()
        .map(|&[a, b]| {
            let t = [0, a, b, 7];
            let [p, q, r, s] = t.map(c);
            if (q - p).cross(&(r - p)).dot(&(s - p)) > 0.0 {
                t
            } else {
                [0, b, a, 7]
            }
        })
        .collect();
    let mut grid = format::parse(
        Format::Ugrid(mesh::format::ugrid::Encoding::Ascii),
        b"8 0 0 0 0 0 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n",
    )
    .unwrap();
    grid.tets = tets;
    let dir = std::env::temp_dir().join(format!("sourcegrid-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The boundary from the tetrahedra (a .cogsg without .bc).
    let files = format::write(&grid, Format::Cogsg, &dir, "cube").unwrap();
    let _ = std::fs::remove_file(dir.join("cube.bc"));
    let grid = format::read(&files[0]).unwrap();
    // A mixed grid: two prisms on the unit square, a pyramid on their top.
    let mixed = format::parse(
        Format::Ugrid(mesh::format::ugrid::Encoding::Ascii),
        b"9 6 4 0 1 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n0.5 0.5 1.5\n\
          1 4 2\n1 3 4\n5 6 9\n6 8 9\n8 7 9\n7 5 9\n1 2 6 5\n2 4 8 6\n4 3 7 8\n3 1 5 7\n\
          1\n1\n2\n2\n2\n2\n3\n3\n3\n3\n6 5 9 7 8\n1 2 4 5 6 8\n1 4 3 5 8 7\n",
    )
    .unwrap();
    // CGNS is read through its library from a file, not parsed from bytes here.
    for name in NAMES.iter().filter(|n| chosen_reader(n) && **n != "cgns") {
        let f = Format::from_name(name).unwrap();
        let mut seeds = Vec::new();
        for (g, stem) in [(&grid, "cube"), (&mixed, "mixed")] {
            if let Ok(written) = format::write(g, f, &dir, stem) {
                seeds.push(std::fs::read(&written[0]).unwrap());
            }
        }
        if *name == "msh" {
            seeds.push(msh_binary(&grid, false));
            seeds.push(msh_binary(&grid, true));
        }
        if *name == "vtu" {
            let ascii = seeds.clone();
            for s in &ascii {
                seeds.push(vtu_binary(s, false));
                seeds.push(vtu_binary(s, true));
            }
        }
        for (k, s) in seeds.iter().enumerate() {
            if let Err(e) = format::parse(f, s) {
                panic!("grid-{name}: seed {k} does not read: {e:?}");
            }
        }
        fuzz(&format!("grid-{name}"), &seeds, &|b| {
            let _ = format::parse(f, b);
        });
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `vtu` (ASCII, as the project writes it) with every DataArray in base64 binary, as VTK writes
/// it: a UInt32 byte count then the values, or with `zlib` one compressed block under a
/// `[1, n, n, compressed]` header.
fn vtu_binary(vtu: &[u8], zlib: bool) -> Vec<u8> {
    use base64::Engine;
    use std::io::Write;
    let text = String::from_utf8_lossy(vtu);
    let b64 = |b: &[u8]| base64::engine::general_purpose::STANDARD.encode(b);
    let mut out = String::new();
    let mut rest: &str = &text;
    while let Some(i) = rest.find("<DataArray") {
        let close = i + rest[i..].find('>').unwrap() + 1;
        let end = close + rest[close..].find("</DataArray>").unwrap();
        let tag = &rest[i..close];
        let ty = tag.split("type=\"").nth(1).and_then(|t| t.split('"').next()).unwrap_or("");
        let mut raw: Vec<u8> = Vec::new();
        for w in rest[close..end].split_whitespace() {
            match ty {
                "Float64" => raw.extend(w.parse::<f64>().unwrap_or(0.0).to_le_bytes()),
                "Int64" => raw.extend(w.parse::<i64>().unwrap_or(0).to_le_bytes()),
                "Int32" => raw.extend(w.parse::<i32>().unwrap_or(0).to_le_bytes()),
                _ => raw.push(w.parse::<u8>().unwrap_or(0)),
            }
        }
        let body = if zlib {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(&raw).unwrap();
            let packed = z.finish().unwrap();
            let n = raw.len() as u32;
            let header: Vec<u8> = [1, n, n, packed.len() as u32].iter().flat_map(|x| x.to_le_bytes()).collect();
            b64(&header) + &b64(&packed)
        } else {
            let mut framed = (raw.len() as u32).to_le_bytes().to_vec();
            framed.extend(&raw);
            b64(&framed)
        };
        out.push_str(&rest[..i]);
        out.push_str(&tag.replace("format=\"ascii\"", "format=\"binary\""));
        out.push_str(&body);
        rest = &rest[end..];
    }
    out.push_str(rest);
    if zlib {
        out = out.replacen("<VTKFile ", "<VTKFile compressor=\"vtkZLibDataCompressor\" ", 1);
    }
    out.into_bytes()
}

/// `grid` (triangles and tetrahedra) as binary Gmsh 4.1, in either byte order: one node block,
/// a triangle block on surface 1 and a tetrahedron block on volume 1 (no $Entities: faces then
/// take their entity as tag).
fn msh_binary(grid: &mesh::VolumeMesh, big: bool) -> Vec<u8> {
    let int = |x: i32| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let size = |x: u64| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let real = |x: f64| if big { x.to_be_bytes() } else { x.to_le_bytes() };
    let mut b: Vec<u8> = b"$MeshFormat\n4.1 1 8\n".to_vec();
    b.extend(int(1));
    b.extend(b"\n$EndMeshFormat\n$Nodes\n");
    let n = grid.surface.points.len() as u64;
    for x in [1, n, 1, n] {
        b.extend(size(x));
    }
    for x in [3, 1, 0] {
        b.extend(int(x));
    }
    b.extend(size(n));
    for k in 1..=n {
        b.extend(size(k));
    }
    for p in &grid.surface.points {
        for c in [p.x, p.y, p.z] {
            b.extend(real(c));
        }
    }
    b.extend(b"\n$EndNodes\n$Elements\n");
    let (nt, nc) = (grid.surface.triangles.len() as u64, grid.tets.len() as u64);
    for x in [2, nt + nc, 1, nt + nc] {
        b.extend(size(x));
    }
    let mut tag = 0u64;
    let blocks: [(i32, i32, Vec<Vec<u32>>); 2] = [
        (2, 2, grid.surface.triangles.iter().map(|t| t.to_vec()).collect()),
        (3, 4, grid.tets.iter().map(|t| t.to_vec()).collect()),
    ];
    for (dim, ty, cells) in blocks {
        for x in [dim, 1, ty] {
            b.extend(int(x));
        }
        b.extend(size(cells.len() as u64));
        for c in cells {
            tag += 1;
            b.extend(size(tag));
            for v in c {
                b.extend(size(v as u64 + 1));
            }
        }
    }
    b.extend(b"\n$EndElements\n");
    b
}
