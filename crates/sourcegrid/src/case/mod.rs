//! The case file (SPEC §4): its schema, parsing with serde, and the checks of values that parse
//! but cannot be meshed. Every fault becomes an [`InputError`] naming the file, line and key, and
//! what is accepted. The `[[source]]` tables, one struct per kind, are in the `source` module.

mod locate;
mod source;

use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use locate::Seg;
use locate::{display, span_of};
pub use source::{
    Common, ConeSpec, Kind, LineSpec, NurbsSpec, PointSpec, SourceSpec, SphereSpec, StretchSpec, SurfaceSpec,
    COMMON_KEYS, KINDS,
};

use crate::error::InputError;

/// One number, or one per end of a line/cylinder/cone source.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum OneOrTwo {
    /// The same value at both ends.
    One(f64),
    /// `[end1, end2]`.
    Two([f64; 2]),
}

impl OneOrTwo {
    /// The two end values.
    pub fn ends(&self) -> [f64; 2] {
        match *self {
            OneOrTwo::One(v) => [v, v],
            OneOrTwo::Two(v) => v,
        }
    }
}

/// Face selection: `"all"`, a tag name, a list of tag names, or a list of face ids (1-based, as
/// `inspect` prints them).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum FaceSelection {
    /// `"all"` or a tag name.
    Named(String),
    /// Face ids.
    Ids(Vec<i64>),
    /// Tag names.
    Names(Vec<String>),
}

/// `[geometry] file`: one CAD file or several.
#[derive(Clone, Debug)]
pub enum Files {
    /// One file.
    One(CadFile),
    /// Several, each a body of the domain.
    Many(Vec<CadFile>),
}

/// A CAD file: its path, or `{ path = "…", faces = [..] }` to keep only those of its faces.
#[derive(Clone, Debug)]
pub enum CadFile {
    /// The whole file.
    Path(String),
    /// Some of its faces.
    Part(CadPart),
}

/// `{ path = "…", faces = [..] }`.
#[derive(Clone, Debug)]
pub struct CadPart {
    pub path: String,
    /// Face ids as `sourcegrid inspect FILE` lists them.
    pub faces: Option<Vec<i64>>,
}

/// The keys of a file table.
const CAD_PART_KEYS: &[&str] = &["path", "faces"];

impl<'de> Deserialize<'de> for Files {
    /// Read by hand rather than as untagged enums, whose refusal ("did not match any variant")
    /// would hide which key of which file table is wrong.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            toml::Value::Array(list) => {
                list.into_iter().map(CadFile::from_value).collect::<Result<_, _>>().map(Files::Many)
            }
            v => CadFile::from_value(v).map(Files::One),
        }
    }
}

impl CadFile {
    fn from_value<E: serde::de::Error>(v: toml::Value) -> Result<CadFile, E> {
        let table = match v {
            toml::Value::String(path) => return Ok(CadFile::Path(path)),
            toml::Value::Table(t) => t,
            _ => {
                return Err(E::custom(
                    "expected a file path, a table { path = \"…\", faces = [..] }, or an array of them",
                ))
            }
        };
        if let Some(k) = table.keys().find(|k| !CAD_PART_KEYS.contains(&k.as_str())) {
            return Err(E::unknown_field(k, CAD_PART_KEYS));
        }
        let path = match table.get("path") {
            Some(toml::Value::String(p)) => p.clone(),
            Some(_) => return Err(E::custom("a file table's `path` is a string")),
            None => return Err(E::missing_field("path")),
        };
        let faces = match table.get("faces") {
            None => None,
            Some(toml::Value::Array(ids)) => Some(
                ids.iter()
                    .map(|id| {
                        id.as_integer().ok_or_else(|| E::custom("a file table's `faces` lists face ids (integers)"))
                    })
                    .collect::<Result<Vec<i64>, E>>()?,
            ),
            Some(_) => return Err(E::custom("a file table's `faces` is an array of face ids")),
        };
        Ok(CadFile::Part(CadPart { path, faces }))
    }
}

/// One CAD file of a case, with where it is written (for errors).
#[derive(Clone, Debug)]
pub struct CadEntry<'a> {
    /// The key of the entry (`geometry.file`, `geometry.file[2]`).
    pub at: Vec<Seg>,
    /// Its path, relative to the case file.
    pub path: &'a str,
    /// The faces kept, when not all.
    pub faces: Option<&'a [i64]>,
    /// Written as a table (`{ path = … }`).
    pub table: bool,
}

impl CadEntry<'_> {
    /// The key of the path itself.
    pub fn path_at(&self) -> Vec<Seg> {
        let mut at = self.at.clone();
        if self.table {
            at.push(Seg::Key("path"));
        }
        at
    }
}

/// `[geometry]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeometrySection {
    /// CAD files (IGES or STEP), relative to the case file.
    pub file: Option<Files>,
    /// The symmetry plane of a half model (`"y=0"`).
    pub symmetry: Option<String>,
    /// Built-in bodies.
    #[serde(default)]
    pub primitive: Vec<PrimitiveSpec>,
    /// The outer boundary.
    pub farfield: Option<PrimitiveSpec>,
    /// Tags given to faces by id.
    #[serde(default)]
    pub tag: Vec<TagSpec>,
    /// Recompute trimming curves by projection (see `geometry::iges::ReadOptions`).
    #[serde(default)]
    pub reproject_trims: bool,
    /// The sewing tolerance in model units, instead of the file's.
    pub sew_tolerance: Option<f64>,
}

/// A primitive (`[[geometry.primitive]]` or `farfield`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrimitiveSpec {
    pub kind: String,
    pub center: Option<[f64; 3]>,
    pub radius: Option<OneOrTwo>,
    pub axis: Option<[f64; 3]>,
    pub major_radius: Option<f64>,
    pub minor_radius: Option<f64>,
    pub min: Option<[f64; 3]>,
    pub max: Option<[f64; 3]>,
    pub end1: Option<[f64; 3]>,
    pub end2: Option<[f64; 3]>,
    pub naca: Option<String>,
    pub root_chord: Option<f64>,
    pub tip_chord: Option<f64>,
    pub span: Option<f64>,
    pub sweep_deg: Option<f64>,
    pub origin: Option<[f64; 3]>,
    /// Far field only: placed round the bodies, its radius (sphere) or half-width (box) this
    /// many times their largest extent.
    pub size: Option<f64>,
    /// Box far field only: tag names of its sides (`{ xmin = "inlet", xmax = "outlet" }`); the
    /// others are `<tag>_xmin` ….
    pub tags: Option<std::collections::BTreeMap<String, String>>,
    pub tag: Option<String>,
    pub bc: Option<i32>,
}

impl GeometrySection {
    /// The CAD files in order.
    pub fn files(&self) -> Vec<CadEntry<'_>> {
        use Seg::{Index as I, Key as K};
        fn entry(at: Vec<Seg>, f: &CadFile) -> CadEntry<'_> {
            match f {
                CadFile::Path(p) => CadEntry { at, path: p, faces: None, table: false },
                CadFile::Part(p) => CadEntry { at, path: &p.path, faces: p.faces.as_deref(), table: true },
            }
        }
        match &self.file {
            None => Vec::new(),
            Some(Files::One(f)) => vec![entry(vec![K("geometry"), K("file")], f)],
            Some(Files::Many(list)) => {
                list.iter().enumerate().map(|(i, f)| entry(vec![K("geometry"), K("file"), I(i)], f)).collect()
            }
        }
    }

    /// The symmetry plane, when one is given (checked when the case is loaded).
    pub fn symmetry_plane(&self) -> Option<geometry::brep::Plane> {
        self.symmetry.as_deref().and_then(|s| geometry::brep::Plane::parse(s).ok())
    }
}

/// The six sides of a box far field, in the order of their faces, as `tags = { … }` names them.
pub const BOX_SIDES: [&str; 6] = ["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"];

impl PrimitiveSpec {
    /// Each dimension key of a primitive, and whether it is given.
    fn given(&self) -> [(&'static str, bool); 15] {
        [
            ("center", self.center.is_some()),
            ("radius", self.radius.is_some()),
            ("axis", self.axis.is_some()),
            ("major_radius", self.major_radius.is_some()),
            ("minor_radius", self.minor_radius.is_some()),
            ("min", self.min.is_some()),
            ("max", self.max.is_some()),
            ("end1", self.end1.is_some()),
            ("end2", self.end2.is_some()),
            ("naca", self.naca.is_some()),
            ("root_chord", self.root_chord.is_some()),
            ("tip_chord", self.tip_chord.is_some()),
            ("span", self.span.is_some()),
            ("sweep_deg", self.sweep_deg.is_some()),
            ("origin", self.origin.is_some()),
        ]
    }
}

/// `[[geometry.tag]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TagSpec {
    pub faces: Vec<i64>,
    pub name: String,
    pub bc: Option<i32>,
}

/// `[sizing]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizingSection {
    /// Γ
    #[serde(default = "default_growth")]
    pub growth: f64,
    /// Ω
    #[serde(default)]
    pub exp_growth: f64,
    /// Δs_min
    pub min_spacing: Option<f64>,
    /// Δs_max
    pub max_spacing: Option<f64>,
    /// Δs̄
    pub mean_spacing: Option<f64>,
    /// "paper" | "footpoint" | "direct"
    pub bbox: Option<String>,
    /// m of the m × m bounding-box face grids.
    pub bbox_grid: Option<i64>,
    /// "smooth" | "paper": eq. (6)'s weights.
    pub stretch_weights: Option<String>,
    /// Thin faces sized by their width (SPEC §2); on unless false.
    #[serde(default = "default_on")]
    pub proximity: bool,
    /// Faces no surface source names sized by their curvature (eq. 7); on unless false.
    #[serde(default = "default_on")]
    pub curvature: bool,
    /// θ of eq. (7) for those faces, degrees.
    #[serde(default = "default_curvature_angle")]
    pub curvature_angle: f64,
}

fn default_on() -> bool {
    true
}

fn default_curvature_angle() -> f64 {
    sizing::source::DEFAULT_CURVATURE_ANGLE
}

fn default_growth() -> f64 {
    0.1
}

impl Default for SizingSection {
    fn default() -> Self {
        SizingSection {
            growth: 0.1,
            exp_growth: 0.0,
            min_spacing: None,
            max_spacing: None,
            mean_spacing: None,
            bbox: None,
            bbox_grid: None,
            stretch_weights: None,
            proximity: true,
            curvature: true,
            curvature_angle: sizing::source::DEFAULT_CURVATURE_ANGLE,
        }
    }
}

/// `[layers]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayersSection {
    pub faces: FaceSelection,
    pub first_height: f64,
    #[serde(default = "default_layer_growth")]
    pub growth_rate: f64,
    #[serde(default = "default_layers")]
    pub max_layers: i64,
    #[serde(default = "default_elements")]
    pub elements: String,
}

fn default_layer_growth() -> f64 {
    1.2
}
fn default_layers() -> i64 {
    30
}
fn default_elements() -> String {
    "prism".into()
}

/// `[volume]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VolumeSection {
    /// The bound on the least dihedral angle of the inviscid tetrahedra, degrees (in the
    /// field's metric when it stretches): those below it are worked on after the improvement.
    pub min_dihedral: Option<f64>,
}

/// `[output]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    #[serde(default = "default_formats")]
    pub formats: Vec<String>,
}

fn default_formats() -> Vec<String> {
    vec!["ugrid".into(), "vtu".into()]
}

impl Default for OutputSection {
    fn default() -> Self {
        OutputSection { formats: default_formats() }
    }
}

/// The whole case file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    pub geometry: GeometrySection,
    #[serde(default)]
    pub sizing: SizingSection,
    /// The `[[source]]` tables: this pass checks that they are an array of tables, and
    /// [`Case::parse`] reads them after it, keeping each key's place in the file.
    #[serde(default, rename = "source", deserialize_with = "source::shape")]
    pub sources: Vec<SourceSpec>,
    pub layers: Option<LayersSection>,
    #[serde(default)]
    pub volume: VolumeSection,
    #[serde(default)]
    pub output: OutputSection,
}

/// A loaded, checked case.
#[derive(Clone, Debug)]
pub struct Case {
    /// The case file.
    pub path: PathBuf,
    /// Its text (for locating keys in later errors).
    pub text: String,
    /// The parsed contents.
    pub file: CaseFile,
}

/// The largest `[volume] min_dihedral` accepted, degrees: near the regular tetrahedron's 70.5°
/// no grid that follows a field can have every tetrahedron above it.
pub const MAX_DIHEDRAL_BOUND: f64 = 60.0;

/// Largest case file read (bytes): a case is a page of settings, not data.
pub const MAX_CASE_BYTES: u64 = 16 << 20;

/// Largest magnitude of a coordinate or length in a case file (model units): beyond it squares
/// and products of lengths lose meaning (10¹² mm is a million kilometres).
pub const MAX_LENGTH: f64 = 1e12;

/// Smallest ratio of a primitive's lengths (a radius to a length, one box side to another).
pub const MIN_PROPORTION: f64 = 1e-9;

/// A fault the TOML reader found at `span` of `text` (the contents of `path`), its message in the
/// case file's words, located at the key that stands before `=` on the line of the value.
fn toml_error(path: &Path, text: &str, span: std::ops::Range<usize>, message: &str) -> InputError {
    let mut message = message.trim().to_string();
    for (from, to) in [
        (
            "data did not match any variant of untagged enum OneOrTwo",
            "expected a number or an array of two numbers [end1, end2]",
        ),
        (
            "data did not match any variant of untagged enum FaceSelection",
            "expected \"all\", a tag name, a list of tag names, or a list of face ids",
        ),
        ("expected f64", "expected a number"),
        ("expected i64", "expected an integer"),
        ("expected i32", "expected an integer"),
        ("expected a sequence", "expected an array"),
        ("expected a map", "expected a table"),
    ] {
        message = message.replace(from, to);
    }
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let key = text[line_start..start]
        .split('=')
        .next()
        .filter(|_| text[line_start..start].contains('='))
        .map(|k| k.trim().to_string())
        .unwrap_or_default();
    InputError::at_span(path, text, span, &key, message)
}

/// A finite number of magnitude at most [`MAX_LENGTH`].
fn in_range(x: f64) -> bool {
    x.is_finite() && x.abs() <= MAX_LENGTH
}

/// Output formats the case file may ask for (SPEC §7).
pub const FORMATS: [&str; 10] = mesh::format::NAMES;

const PRIMITIVE_KEYS: [(&str, &[&str]); 6] = [
    ("sphere", &["center", "radius"]),
    ("torus", &["center", "axis", "major_radius", "minor_radius"]),
    ("box", &["min", "max"]),
    ("cylinder", &["end1", "end2", "radius"]),
    ("cone", &["end1", "end2", "radius"]),
    ("wing", &["naca", "root_chord", "tip_chord", "span", "sweep_deg", "origin"]),
];

impl Case {
    /// Read, parse and check a case file.
    pub fn load(path: &Path) -> Result<Case, InputError> {
        let meta =
            std::fs::metadata(path).map_err(|e| InputError::file(path, format!("cannot read the case file: {e}")))?;
        if meta.len() > MAX_CASE_BYTES {
            return Err(InputError::file(
                path,
                format!("{} bytes is too large for a case file (limit {MAX_CASE_BYTES})", meta.len()),
            ));
        }
        let bytes =
            std::fs::read(path).map_err(|e| InputError::file(path, format!("cannot read the case file: {e}")))?;
        let text = String::from_utf8(bytes)
            .map_err(|e| InputError::file(path, format!("the case file is not UTF-8 text ({e})")))?;
        Self::parse(path, text)
    }

    /// Parse and check case text (as if read from `path`).
    pub fn parse(path: &Path, text: String) -> Result<Case, InputError> {
        let file: CaseFile =
            toml::from_str(&text).map_err(|e| toml_error(path, &text, e.span().unwrap_or(0..0), e.message()))?;
        let mut case = Case { path: path.to_path_buf(), text, file };
        case.file.sources = source::read_all(&case)?;
        case.check()?;
        Ok(case)
    }

    /// An error located at `key` of this case file.
    pub fn error_at(&self, key: &[Seg], message: impl Into<String>) -> InputError {
        let span = span_of(&self.text, key).unwrap_or(0..0);
        InputError::at_span(&self.path, &self.text, span, &display(key), message)
    }

    /// The line (0-based) of the case file where the value at `key` is written, if it is.
    pub fn line_of(&self, key: &[Seg]) -> Option<usize> {
        let span = span_of(&self.text, key)?;
        Some(self.text[..span.start.min(self.text.len())].matches('\n').count())
    }

    /// The folder relative paths in the case are taken from.
    pub fn folder(&self) -> PathBuf {
        self.path.parent().map(Path::to_path_buf).unwrap_or_default()
    }

    fn check(&self) -> Result<(), InputError> {
        self.check_geometry()?;
        self.check_sizing()?;
        for (i, src) in self.file.sources.iter().enumerate() {
            src.check(self, i)?;
        }
        self.check_volume()?;
        self.check_output()
    }

    /// `key` (`what` in the message) holds a positive finite number.
    fn positive(&self, key: &[Seg], what: &str, v: f64) -> Result<(), InputError> {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err(self.error_at(key, format!("{what} must be a positive number (got {v})")))
        }
    }

    /// [geometry]: the files, the symmetry plane, the primitives, the far field and the tags.
    fn check_geometry(&self) -> Result<(), InputError> {
        use Seg::{Index as I, Key as K};
        let positive = |key: &[Seg], what: &str, v: f64| self.positive(key, what, v);
        let g = &self.file.geometry;
        if g.file.is_none() && g.primitive.is_empty() && g.farfield.is_none() {
            return Err(self.error_at(
                &[K("geometry")],
                "no geometry: give `file = \"model.igs\"`, `[[geometry.primitive]]` bodies, or a `farfield`",
            ));
        }
        for entry in g.files() {
            let p = self.folder().join(entry.path);
            if !p.is_file() {
                return Err(self.error_at(
                    &entry.path_at(),
                    format!("the geometry file {} does not exist (paths are relative to the case file)", p.display()),
                ));
            }
            if let Some(faces) = entry.faces {
                let at = |k: Option<usize>| -> Vec<Seg> {
                    entry.at.iter().cloned().chain([K("faces")]).chain(k.map(I)).collect()
                };
                if faces.is_empty() {
                    return Err(self.error_at(&at(None), "`faces` keeps the faces listed, and lists none"));
                }
                if let Some(k) = faces.iter().position(|&id| id < 1) {
                    return Err(
                        self.error_at(&at(Some(k)), "face ids start at 1 (as `sourcegrid inspect FILE` lists them)")
                    );
                }
            }
        }
        if matches!(&g.file, Some(Files::Many(l)) if l.is_empty()) {
            return Err(self.error_at(
                &[K("geometry"), K("file")],
                "`file = []` names no file: give one or more, or leave `file` out",
            ));
        }
        if let Some(s) = &g.symmetry {
            let at = [K("geometry"), K("symmetry")];
            geometry::brep::Plane::parse(s).map_err(|e| self.error_at(&at, e))?;
            match &g.farfield {
                Some(p) if matches!(p.kind.as_str(), "sphere" | "box") => {}
                Some(p) => {
                    return Err(self.error_at(
                        &[K("geometry"), K("farfield"), K("kind")],
                        format!("a symmetry plane cuts a \"sphere\" or a \"box\" far field (got `{}`)", p.kind),
                    ))
                }
                None => {
                    return Err(self.error_at(
                        &at,
                        "a symmetry plane cuts the far field in half, and there is none: add `farfield = { kind = \"sphere\", size = 20 }`",
                    ))
                }
            }
        }
        if let Some(t) = g.sew_tolerance {
            positive(&[K("geometry"), K("sew_tolerance")], "sew_tolerance", t)?;
            if g.file.is_none() {
                return Err(self.error_at(
                    &[K("geometry"), K("sew_tolerance")],
                    "sew_tolerance applies to a CAD file's faces (`file = …`); primitives are made closed",
                ));
            }
        }
        for (i, p) in g.primitive.iter().enumerate() {
            self.check_primitive(&[K("geometry"), K("primitive"), I(i)], p)?;
        }
        for (i, p) in g.primitive.iter().enumerate() {
            if p.size.is_some() {
                return Err(self.error_at(
                    &[K("geometry"), K("primitive"), I(i), K("size")],
                    "`size` places a far field round the bodies; a primitive body takes its own dimensions",
                ));
            }
        }
        for (i, p) in g.primitive.iter().enumerate() {
            if p.tags.is_some() {
                return Err(self.error_at(
                    &[K("geometry"), K("primitive"), I(i), K("tags")],
                    "`tags` names a box far field's sides; a primitive body takes one `tag`",
                ));
            }
        }
        self.check_farfield()?;
        for (i, t) in g.tag.iter().enumerate() {
            if t.name.trim().is_empty() {
                return Err(self.error_at(&[K("geometry"), K("tag"), I(i), K("name")], "a tag needs a non-empty name"));
            }
            if let Some(k) = t.faces.iter().position(|&id| id < 1) {
                return Err(self.error_at(
                    &[K("geometry"), K("tag"), I(i), K("faces"), I(k)],
                    "face ids start at 1 (as `sourcegrid inspect` lists them)",
                ));
            }
        }
        Ok(())
    }

    /// [geometry] farfield: its tags and dimensions.
    fn check_farfield(&self) -> Result<(), InputError> {
        use Seg::Key as K;
        let g = &self.file.geometry;
        if let Some(p) = &g.farfield {
            let at = [K("geometry"), K("farfield")];
            if let Some(tags) = &p.tags {
                let key = [K("geometry"), K("farfield"), K("tags")];
                if p.kind != "box" {
                    return Err(self.error_at(
                        &key,
                        format!("`tags` names a box far field's six sides; a {} far field takes one `tag`", p.kind),
                    ));
                }
                for (side, name) in tags {
                    if !BOX_SIDES.contains(&side.as_str()) {
                        return Err(self.error_at(
                            &key,
                            format!("`{side}` is not a side of the box: sides are {}", BOX_SIDES.join(", ")),
                        ));
                    }
                    if name.trim().is_empty() {
                        return Err(self.error_at(&key, format!("the side `{side}` needs a non-empty tag name")));
                    }
                }
            }
            match p.size {
                Some(size) => self.check_sized_farfield(&at, p, size)?,
                None => self.check_primitive(&at, p)?,
            }
        }
        Ok(())
    }

    /// [sizing]: the growth, the spacings and the bounding boxes.
    fn check_sizing(&self) -> Result<(), InputError> {
        use Seg::Key as K;
        let positive = |key: &[Seg], what: &str, v: f64| self.positive(key, what, v);
        let s = &self.file.sizing;
        positive(&[K("sizing"), K("growth")], "the growth rate Γ", s.growth)?;
        if !(0.0..=0.2).contains(&s.exp_growth) {
            return Err(self.error_at(
                &[K("sizing"), K("exp_growth")],
                format!("the exponential growth Ω must lie in [0, 0.2] (got {})", s.exp_growth),
            ));
        }
        for (key, v) in
            [("min_spacing", s.min_spacing), ("max_spacing", s.max_spacing), ("mean_spacing", s.mean_spacing)]
        {
            if let Some(v) = v {
                positive(&[K("sizing"), K(key)], key, v)?;
                if v < 1e-200 {
                    return Err(self.error_at(
                        &[K("sizing"), K(key)],
                        format!("{key} = {v:e} is below the smallest spacing sourcegrid accepts (1e-200)"),
                    ));
                }
            }
        }
        if let (Some(lo), Some(hi)) = (s.min_spacing, s.max_spacing) {
            if lo > hi {
                return Err(self.error_at(
                    &[K("sizing"), K("min_spacing")],
                    format!("min_spacing {lo} is larger than max_spacing {hi}"),
                ));
            }
        }
        if let Some(b) = &s.bbox {
            if !["paper", "footpoint", "direct"].contains(&b.as_str()) {
                return Err(self.error_at(
                    &[K("sizing"), K("bbox")],
                    format!("`{b}` is not a bounding-box variant; accepted: \"paper\", \"footpoint\", \"direct\""),
                ));
            }
        }
        if let Some(m) = s.bbox_grid {
            if !(2..=1000).contains(&m) {
                return Err(
                    self.error_at(&[K("sizing"), K("bbox_grid")], format!("bbox_grid {m} must lie in 2..=1000"))
                );
            }
        }
        let theta = s.curvature_angle;
        if !(theta > 0.0 && theta < 180.0) {
            return Err(self.error_at(
                &[K("sizing"), K("curvature_angle")],
                format!("curvature_angle θ must lie in (0, 180) degrees (got {theta})"),
            ));
        }
        Ok(())
    }

    /// [volume] and [layers].
    fn check_volume(&self) -> Result<(), InputError> {
        use Seg::{Index as I, Key as K};
        let f = &self.file;
        let positive = |key: &[Seg], what: &str, v: f64| self.positive(key, what, v);
        // [volume]
        if let Some(b) = f.volume.min_dihedral {
            if !(b > 0.0 && b <= MAX_DIHEDRAL_BOUND) {
                return Err(self.error_at(
                    &[K("volume"), K("min_dihedral")],
                    format!(
                        "min_dihedral is a bound in degrees in (0, {MAX_DIHEDRAL_BOUND}] (the regular tetrahedron's is 70.5°; got {b})"
                    ),
                ));
            }
        }
        // [layers]
        if let Some(l) = &f.layers {
            if let FaceSelection::Ids(ids) = &l.faces {
                if let Some(k) = ids.iter().position(|&id| id < 1) {
                    return Err(self.error_at(
                        &[K("layers"), K("faces"), I(k)],
                        "face ids start at 1 (as `sourcegrid inspect` lists them)",
                    ));
                }
            }
            positive(&[K("layers"), K("first_height")], "first_height", l.first_height)?;
            if !(l.growth_rate >= 1.0 && l.growth_rate.is_finite()) {
                return Err(self.error_at(
                    &[K("layers"), K("growth_rate")],
                    format!("growth_rate must be at least 1 (got {})", l.growth_rate),
                ));
            }
            if !(1..=1000).contains(&l.max_layers) {
                return Err(self.error_at(
                    &[K("layers"), K("max_layers")],
                    format!("max_layers must lie in 1..=1000 (got {})", l.max_layers),
                ));
            }
            if !["prism", "tet"].contains(&l.elements.as_str()) {
                return Err(self.error_at(
                    &[K("layers"), K("elements")],
                    format!("`{}` is not a layer element type; accepted: \"prism\", \"tet\"", l.elements),
                ));
            }
        }
        Ok(())
    }

    /// [output]: the formats, and that they hold the layers' prisms.
    fn check_output(&self) -> Result<(), InputError> {
        use Seg::{Index as I, Key as K};
        let f = &self.file;
        // [output]
        for (i, fmt) in f.output.formats.iter().enumerate() {
            if !FORMATS.contains(&fmt.as_str()) {
                return Err(self.error_at(
                    &[K("output"), K("formats"), I(i)],
                    format!("`{fmt}` is not an output format; accepted: {}", FORMATS.join(", ")),
                ));
            }
            if let Some(why) = mesh::format::Format::from_name(fmt).and_then(|f| f.unavailable()) {
                return Err(self.error_at(&[K("output"), K("formats"), I(i)], format!("`{fmt}`: {why}")));
            }
            let prisms = f.layers.as_ref().is_some_and(|l| l.elements == "prism");
            if prisms && mesh::format::Format::from_name(fmt).is_some_and(|f| !f.holds_mixed()) {
                let mixed: Vec<&str> = FORMATS
                    .iter()
                    .copied()
                    .filter(|n| {
                        mesh::format::Format::from_name(n)
                            .is_some_and(|f| f.holds_mixed() && !matches!(f, mesh::format::Format::Stl))
                    })
                    .collect();
                return Err(self.error_at(
                    &[K("output"), K("formats"), I(i)],
                    format!(
                        "`{fmt}` cannot hold the prism layers of [layers] elements = \"prism\"; \
                         formats that hold prisms: {}; or set elements = \"tet\"",
                        mixed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A far field given by `size`: a sphere or a box, with no dimensions of its own.
    fn check_sized_farfield(&self, at: &[Seg], p: &PrimitiveSpec, size: f64) -> Result<(), InputError> {
        use Seg::Key as K;
        let key = |k: &'static str| -> Vec<Seg> { at.iter().cloned().chain([K(k)]).collect() };
        if !matches!(p.kind.as_str(), "sphere" | "box") {
            return Err(self.error_at(
                &key("kind"),
                format!("a far field placed by `size` is a \"sphere\" or a \"box\" (got `{}`)", p.kind),
            ));
        }
        if !(size > 0.0 && size.is_finite() && size <= 1e6) {
            return Err(self.error_at(&key("size"), format!("size must be a positive number up to 1e6 (got {size})")));
        }
        for (k, given) in p.given() {
            if given && matches!(k, "center" | "radius" | "min" | "max") {
                return Err(self.error_at(
                    &key(k),
                    format!("give either `size` (the far field placed round the bodies) or `{k}`, not both"),
                ));
            }
            if given {
                return Err(self.error_at(
                    &key(k),
                    format!("`{k}` does not apply to a {} far field placed by `size` (it takes kind, size, tag, bc, and tags for a box)", p.kind),
                ));
            }
        }
        if self.file.geometry.file.is_none() && self.file.geometry.primitive.is_empty() {
            return Err(self.error_at(&key("size"), "`size` places the far field round the bodies, and there are none"));
        }
        Ok(())
    }

    fn check_primitive(&self, at: &[Seg], p: &PrimitiveSpec) -> Result<(), InputError> {
        use Seg::Key as K;
        let key = |k: &'static str| -> Vec<Seg> { at.iter().cloned().chain([K(k)]).collect() };
        let Some((_, keys)) = PRIMITIVE_KEYS.iter().find(|(k, _)| *k == p.kind) else {
            let kinds: Vec<&str> = PRIMITIVE_KEYS.iter().map(|k| k.0).collect();
            return Err(
                self.error_at(&key("kind"), format!("`{}` is not a primitive; accepted: {}", p.kind, kinds.join(", ")))
            );
        };
        let given = p.given();
        for (k, present) in given {
            if present && !keys.contains(&k) {
                return Err(self.error_at(
                    &key(k),
                    format!("`{k}` does not apply to a {} (it takes {})", p.kind, keys.join(", ")),
                ));
            }
        }
        let points = [
            ("center", p.center),
            ("axis", p.axis),
            ("min", p.min),
            ("max", p.max),
            ("end1", p.end1),
            ("end2", p.end2),
            ("origin", p.origin),
        ];
        for (k, v) in points {
            if v.is_some_and(|v| !v.iter().all(|c| in_range(*c))) {
                return Err(
                    self.error_at(&key(k), format!("`{k}` must be finite numbers of magnitude at most {MAX_LENGTH:e}"))
                );
            }
        }
        let scalars = [
            ("major_radius", p.major_radius),
            ("minor_radius", p.minor_radius),
            ("root_chord", p.root_chord),
            ("tip_chord", p.tip_chord),
            ("span", p.span),
            ("sweep_deg", p.sweep_deg),
        ];
        for (k, v) in scalars
            .into_iter()
            .chain([("radius", p.radius.map(|r| r.ends()[0])), ("radius", p.radius.map(|r| r.ends()[1]))])
        {
            if v.is_some_and(|v| !in_range(v)) {
                return Err(self
                    .error_at(&key(k), format!("`{k}` must be a finite number of magnitude at most {MAX_LENGTH:e}")));
            }
        }
        if p.axis.is_some_and(|a| a.iter().all(|c| *c == 0.0)) {
            return Err(self.error_at(&key("axis"), "the axis is the zero vector"));
        }
        // Proportions: a length far below the primitive's largest makes a degenerate shape
        // (a cone of radius 1e-320 once took minutes to build).
        let extent = |a: Option<[f64; 3]>, b: Option<[f64; 3]>| {
            a.zip(b).map(|(a, b)| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt())
        };
        let box_sides = p.min.zip(p.max).map(|(a, b)| [0, 1, 2].map(|k| (b[k] - a[k]).abs()));
        let lengths: Vec<(&'static str, f64)> = [
            ("radius", p.radius.map(|r| r.ends()[0])),
            ("radius", p.radius.map(|r| r.ends()[1])),
            ("major_radius", p.major_radius),
            ("minor_radius", p.minor_radius),
            ("root_chord", p.root_chord),
            ("tip_chord", p.tip_chord),
            ("span", p.span),
            ("end2", extent(p.end1, p.end2)),
        ]
        .into_iter()
        .chain(box_sides.into_iter().flat_map(|s| s.map(|x| ("max", Some(x)))))
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect();
        let largest = lengths.iter().map(|l| l.1).fold(0.0, f64::max);
        if let Some((k, v)) = lengths.iter().find(|(_, v)| *v > 0.0 && *v < MIN_PROPORTION * largest) {
            return Err(self.error_at(
                &key(k),
                format!("a length of {v:e} beside the {}'s largest, {largest:e}: below {MIN_PROPORTION:e} of it the shape is degenerate", p.kind),
            ));
        }
        let required: &[&str] = match p.kind.as_str() {
            "wing" => &["naca", "root_chord", "span"],
            "torus" => &["center", "major_radius", "minor_radius"],
            k => PRIMITIVE_KEYS.iter().find(|x| x.0 == k).map(|x| x.1).unwrap_or(&[]),
        };
        for r in required {
            if !given.iter().any(|(k, present)| k == r && *present) {
                return Err(self.error_at(at, format!("a {} needs `{r}` (it takes {})", p.kind, keys.join(", "))));
            }
        }
        Ok(())
    }
}
