//! With the feature `cgns`: link the CGNS library, and take its cgsize_t width from its
//! `cgnstypes.h` (in `CGNS_INCLUDE_DIR`, else /usr/include): `CG_BUILD_64BIT 1` gives cfg
//! `cgsize64`.

fn main() {
    println!("cargo::rustc-check-cfg=cfg(cgsize64)");
    println!("cargo::rerun-if-env-changed=CGNS_INCLUDE_DIR");
    if std::env::var_os("CARGO_FEATURE_CGNS").is_none() {
        return;
    }
    let dir = std::env::var("CGNS_INCLUDE_DIR").unwrap_or_else(|_| "/usr/include".into());
    let header = std::path::Path::new(&dir).join("cgnstypes.h");
    println!("cargo::rerun-if-changed={}", header.display());
    let text = std::fs::read_to_string(&header).unwrap_or_else(|e| {
        panic!("the feature `cgns` needs the CGNS library's headers ({}: {e}); on Debian: apt install libcgns-dev, or set CGNS_INCLUDE_DIR", header.display())
    });
    let wide = text.lines().any(|l| {
        let w: Vec<&str> = l.split_whitespace().collect();
        w.len() >= 3 && w[0] == "#define" && w[1] == "CG_BUILD_64BIT" && w[2] == "1"
    });
    if wide {
        println!("cargo::rustc-cfg=cgsize64");
    }
}
