//! The `[[source]]` tables of a case file: one struct per kind of source holding exactly its keys,
//! the [`Kind`] beside each that says what it takes and accepts, the reading of a table from the
//! case file's spanned TOML (the kind picks the struct; a key of another kind or a missing key is
//! refused naming it, at its line), the checks of the values, and each kind's source for the
//! `sizing` crate. A surface source's faces are resolved against the model in [`crate::field`].

use std::sync::OnceLock;

use geometry::Point3;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use sizing::{ConeSource, LineSource, PointSource, Source, SphereSource, Stretch, SurfaceOptions};
use toml::de::{DeTable, DeValue, ValueDeserializer};
use toml::Spanned;

use super::{in_range, toml_error, Case, FaceSelection, OneOrTwo, Seg, MAX_LENGTH};
use crate::error::InputError;

/// `[[source]]`: one variant per kind, each with exactly the keys of its kind.
#[derive(Clone, Debug, PartialEq)]
pub enum SourceSpec {
    /// `kind = "point"`.
    Point(PointSpec),
    /// `kind = "line"`.
    Line(LineSpec),
    /// `kind = "sphere"`.
    Sphere(SphereSpec),
    /// `kind = "cylinder"`.
    Cylinder(ConeSpec),
    /// `kind = "cone"`.
    Cone(ConeSpec),
    /// `kind = "surface"`.
    Surface(SurfaceSpec),
}

/// What a kind of source takes and accepts, written once per kind beside its struct.
#[derive(Debug)]
pub struct Kind {
    /// Its `kind = "…"`.
    pub name: &'static str,
    /// Its own keys, besides `kind` and the [`COMMON_KEYS`].
    pub keys: &'static [&'static str],
    /// The keys it needs, in the order they are asked for.
    pub required: &'static [&'static str],
    /// Its values may differ per end (`[end1, end2]`).
    pub two_ended: bool,
    /// The stretching modes (`stretch.mode`) it accepts.
    pub modes: &'static [&'static str],
    /// The mode of a stretching given no direction (none: one must be given).
    pub default_mode: Option<&'static str>,
    /// It stretches along a parameter of its surface (`stretch.along`).
    pub along: bool,
    /// Reads a table of this kind, whose keys are checked, with its common keys read already.
    read: fn(Common, &Spanned<DeValue<'_>>) -> Result<SourceSpec, toml::de::Error>,
}

/// The kinds of source, in the order messages list them.
pub const KINDS: [&Kind; 6] =
    [&PointSpec::KIND, &LineSpec::KIND, &SphereSpec::KIND, &ConeSpec::CYLINDER, &ConeSpec::CONE, &SurfaceSpec::KIND];

/// The keys every kind takes (besides `kind`).
pub const COMMON_KEYS: [&str; 4] = ["name", "spacing", "strength", "stretch"];

/// The keys every kind takes.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
pub struct Common {
    /// A label for messages and pictures.
    pub name: Option<String>,
    /// Δs₀ (needed by every kind but a surface source, which may size itself).
    pub spacing: Option<OneOrTwo>,
    /// a: the growth away from the source is Γ/a.
    pub strength: Option<OneOrTwo>,
    /// Stretching.
    pub stretch: Option<StretchSpec>,
}

/// Stretching of a source.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StretchSpec {
    pub ratio: f64,
    pub direction: Option<[f64; 3]>,
    pub mode: Option<String>,
    pub along: Option<String>,
}

/// `kind = "point"`: a spacing about a point.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct PointSpec {
    /// Read apart (see [`Kind`]).
    #[serde(skip)]
    pub common: Common,
    pub center: [f64; 3],
}

/// `kind = "line"`: a spacing along a segment, linear between its ends.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct LineSpec {
    /// Read apart (see [`Kind`]).
    #[serde(skip)]
    pub common: Common,
    pub a: [f64; 3],
    pub b: [f64; 3],
}

/// `kind = "sphere"`: a ball, hollow inside `inner_radius`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct SphereSpec {
    /// Read apart (see [`Kind`]).
    #[serde(skip)]
    pub common: Common,
    pub center: [f64; 3],
    pub radius: OneOrTwo,
    pub inner_radius: Option<OneOrTwo>,
}

/// `kind = "cylinder"` or `kind = "cone"`: a frustum between two end centres, its values linear
/// along the axis (a cone's radius may be 0 at one end).
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct ConeSpec {
    /// Read apart (see [`Kind`]).
    #[serde(skip)]
    pub common: Common,
    pub end1: [f64; 3],
    pub end2: [f64; 3],
    pub radius: OneOrTwo,
    pub inner_radius: Option<OneOrTwo>,
}

/// `kind = "surface"`: model faces or a NURBS surface given here, sized by the options given.
#[derive(Clone, Debug, Deserialize, PartialEq)]
pub struct SurfaceSpec {
    /// Read apart (see [`Kind`]).
    #[serde(skip)]
    pub common: Common,
    pub faces: Option<FaceSelection>,
    /// A NURBS surface given in the case file (a surface source away from the model's faces).
    pub nurbs: Option<NurbsSpec>,
    pub curvature_angle: Option<f64>,
    pub corner_spacing: Option<[f64; 4]>,
    pub cells_across: Option<f64>,
    pub surface_growth: Option<f64>,
}

/// A NURBS surface in a case file: degrees, control-point counts, knot vectors, control points
/// (u fastest) and optional weights.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NurbsSpec {
    pub degree: [usize; 2],
    pub count: [usize; 2],
    pub knots_u: Vec<f64>,
    pub knots_v: Vec<f64>,
    pub points: Vec<[f64; 3]>,
    pub weights: Option<Vec<f64>>,
}

fn p3(a: [f64; 3]) -> Point3 {
    Point3::new(a[0], a[1], a[2])
}

/// `value` read as a `T`, its faults located in the case file's text.
fn de<T: DeserializeOwned>(value: &Spanned<DeValue<'_>>) -> Result<T, toml::de::Error> {
    T::deserialize(ValueDeserializer::from(value.clone()))
}

impl PointSpec {
    pub const KIND: Kind = Kind {
        name: "point",
        keys: &["center"],
        required: &["center", "spacing"],
        two_ended: false,
        modes: &[],
        default_mode: None,
        along: false,
        read: |common, v| Ok(SourceSpec::Point(PointSpec { common, ..de(v)? })),
    };

    fn check(&self, at: &At) -> Result<(), InputError> {
        at.point("center", self.center)
    }

    /// The field's source.
    pub fn source(&self, stretch: Option<Stretch>) -> Source {
        let c = &self.common;
        Source::Point(PointSource {
            center: p3(self.center),
            spacing: c.spacing()[0],
            strength: c.strength()[0],
            stretch,
        })
    }
}

impl LineSpec {
    pub const KIND: Kind = Kind {
        name: "line",
        keys: &["a", "b"],
        required: &["a", "b", "spacing"],
        two_ended: true,
        modes: &["axial"],
        default_mode: Some("axial"),
        along: false,
        read: |common, v| Ok(SourceSpec::Line(LineSpec { common, ..de(v)? })),
    };

    fn check(&self, at: &At) -> Result<(), InputError> {
        at.point("a", self.a)?;
        at.point("b", self.b)?;
        if !(distance(self.a, self.b) > 0.0) {
            return Err(at.key("b", "a line source needs two different end points a and b"));
        }
        Ok(())
    }

    /// The field's source.
    pub fn source(&self, stretch: Option<Stretch>) -> Source {
        let c = &self.common;
        Source::Line(LineSource { a: p3(self.a), b: p3(self.b), spacing: c.spacing(), strength: c.strength(), stretch })
    }
}

impl SphereSpec {
    pub const KIND: Kind = Kind {
        name: "sphere",
        keys: &["center", "radius", "inner_radius"],
        required: &["center", "radius", "spacing"],
        two_ended: false,
        modes: &[],
        default_mode: None,
        along: false,
        read: |common, v| Ok(SourceSpec::Sphere(SphereSpec { common, ..de(v)? })),
    };

    fn check(&self, at: &At) -> Result<(), InputError> {
        at.point("center", self.center)?;
        at.radii(&self.radius, self.inner_radius.as_ref(), false)
    }

    /// The field's source.
    pub fn source(&self, stretch: Option<Stretch>) -> Source {
        let c = &self.common;
        Source::Sphere(SphereSource {
            center: p3(self.center),
            radius: self.radius.ends()[0],
            inner_radius: self.inner_radius.map_or(0.0, |r| r.ends()[0]),
            spacing: c.spacing()[0],
            strength: c.strength()[0],
            stretch,
        })
    }
}

impl ConeSpec {
    pub const CYLINDER: Kind = Kind {
        name: "cylinder",
        keys: &["end1", "end2", "radius", "inner_radius"],
        required: &["end1", "end2", "radius", "spacing"],
        two_ended: true,
        modes: &["axial", "tangential", "circumferential"],
        default_mode: None,
        along: false,
        read: |common, v| Ok(SourceSpec::Cylinder(ConeSpec { common, ..de(v)? })),
    };

    /// A cylinder whose radius may be 0 at one end.
    pub const CONE: Kind =
        Kind { name: "cone", read: |common, v| Ok(SourceSpec::Cone(ConeSpec { common, ..de(v)? })), ..Self::CYLINDER };

    fn check(&self, at: &At) -> Result<(), InputError> {
        at.point("end1", self.end1)?;
        at.point("end2", self.end2)?;
        if !(distance(self.end1, self.end2) > 0.0) {
            return Err(at.key("end2", format!("a {} source has zero length: end1 and end2 coincide", at.kind.name)));
        }
        at.radii(&self.radius, self.inner_radius.as_ref(), at.kind.name == Self::CONE.name)
    }

    /// The field's source.
    pub fn source(&self, stretch: Option<Stretch>) -> Source {
        let inner = self.inner_radius.map_or([0.0, 0.0], |r| r.ends());
        let mut c = ConeSource::new(p3(self.end1), p3(self.end2), self.radius.ends(), inner, self.common.spacing());
        c.strength = self.common.strength();
        c.stretch = stretch;
        Source::Cone(c)
    }
}

impl SurfaceSpec {
    pub const KIND: Kind = Kind {
        name: "surface",
        keys: &["faces", "nurbs", "curvature_angle", "corner_spacing", "cells_across", "surface_growth"],
        required: &[],
        two_ended: false,
        modes: &[],
        default_mode: None,
        along: true,
        read: |common, v| Ok(SourceSpec::Surface(SurfaceSpec { common, ..de(v)? })),
    };

    /// Its surface (one of `faces` or `nurbs`) and its options: curvature angle, corner
    /// spacings, cells across, growth, face ids.
    fn check(&self, at: &At) -> Result<(), InputError> {
        if self.faces.is_some() == self.nurbs.is_some() {
            return Err(at.error(
                &[],
                "a surface source needs either `faces` (model faces) or `nurbs` (a surface given here), not both",
            ));
        }
        if let Some(a) = self.curvature_angle {
            if !(a > 0.0 && a < 180.0) {
                return Err(
                    at.key("curvature_angle", format!("curvature_angle θ must lie in (0, 180) degrees (got {a})"))
                );
            }
        }
        if let Some(c) = self.corner_spacing {
            if let Some(k) = c.iter().position(|x| !(*x > 0.0 && x.is_finite())) {
                return Err(
                    at.key("corner_spacing", format!("corner spacing {} (corner {}) must be positive", c[k], k + 1))
                );
            }
        }
        if let Some(n) = self.cells_across {
            if !(n >= 1.0 && n.is_finite()) {
                return Err(at.key("cells_across", format!("cells_across must be at least 1 (got {n})")));
            }
        }
        if let Some(g) = self.surface_growth {
            if !(g > 0.0 && g.is_finite()) {
                return Err(at.key("surface_growth", format!("surface_growth Γ_s must be positive (got {g})")));
            }
        }
        if let Some(FaceSelection::Ids(ids)) = &self.faces {
            if let Some(k) = ids.iter().position(|&id| id < 1) {
                return Err(at.error(
                    &[Seg::Key("faces"), Seg::Index(k)],
                    "face ids start at 1 (as `sourcegrid inspect` lists them)",
                ));
            }
        }
        Ok(())
    }

    /// The options of the field's sources on each of its faces (Δs₀ the least of those given).
    pub fn options(&self) -> SurfaceOptions {
        SurfaceOptions {
            curvature_angle: self.curvature_angle,
            corner_spacing: self.corner_spacing,
            cells_across: self.cells_across,
            spacing: self.common.spacing.map(|v| v.ends()[0]),
            width_cells: None,
            surface_growth: self.surface_growth.unwrap_or(sizing::source::DEFAULT_SURFACE_GROWTH),
            grid: None,
        }
    }
}

impl Common {
    /// Δs₀ at each end (given for every kind but a surface source, which has its own options).
    pub fn spacing(&self) -> [f64; 2] {
        self.spacing.map_or([1.0, 1.0], |v| v.ends())
    }

    /// The strength at each end (1 unless given).
    pub fn strength(&self) -> [f64; 2] {
        self.strength.map_or([1.0, 1.0], |v| v.ends())
    }

    /// One value unless the kind is two-ended; spacings and strengths positive.
    fn check(&self, at: &At) -> Result<(), InputError> {
        for (k, v) in [("spacing", &self.spacing), ("strength", &self.strength)] {
            at.ends(k, v.as_ref())?;
            for x in v.iter().flat_map(OneOrTwo::ends) {
                if !(x > 0.0 && x.is_finite()) {
                    return Err(at.key(k, format!("{k} must be positive (got {x})")));
                }
                if k == "spacing" && x < 1e-200 {
                    return Err(
                        at.key(k, format!("spacing {x:e} is below the smallest spacing sourcegrid accepts (1e-200)"))
                    );
                }
            }
        }
        self.check_stretch(at)
    }

    /// A positive ratio and one direction: a vector, a mode of the kind, or a surface's parameter.
    fn check_stretch(&self, at: &At) -> Result<(), InputError> {
        use Seg::Key as K;
        let Some(st) = &self.stretch else { return Ok(()) };
        let sk = |k: &'static str| [K("stretch"), K(k)];
        if !(st.ratio > 0.0 && st.ratio.is_finite()) {
            return Err(
                at.error(&sk("ratio"), format!("the stretch ratio ΔS₀/Δs₀ must be positive (got {})", st.ratio))
            );
        }
        let n = [st.direction.is_some(), st.mode.is_some(), st.along.is_some()].iter().filter(|x| **x).count();
        if n > 1 {
            return Err(at.key("stretch", "give one of `direction`, `mode` or `along`"));
        }
        if let Some(d) = st.direction {
            if !(d.iter().map(|x| x * x).sum::<f64>() > 0.0) || !d.iter().all(|c| c.is_finite()) {
                return Err(at.error(&sk("direction"), "the stretching direction must be a finite, non-zero vector"));
            }
        }
        let kind = at.kind;
        if let Some(m) = &st.mode {
            if !kind.modes.contains(&m.as_str()) {
                return Err(at.error(
                    &sk("mode"),
                    if kind.modes.is_empty() {
                        format!("a {} source takes no stretching mode; give `direction`", kind.name)
                    } else {
                        format!(
                            "`{m}` is not a stretching mode of a {} source; accepted: {}",
                            kind.name,
                            kind.modes.join(", ")
                        )
                    },
                ));
            }
        }
        if let Some(a) = &st.along {
            if !kind.along || !["u", "v"].contains(&a.as_str()) {
                return Err(at.error(&sk("along"), "`along` (\"u\" or \"v\") applies to surface sources"));
            }
        }
        if n == 0 && kind.default_mode.is_none() {
            return Err(at.key(
                "stretch",
                "stretching needs a direction: `direction = [x, y, z]`, `mode = …` or `along = \"u\"|\"v\"`",
            ));
        }
        Ok(())
    }
}

impl SourceSpec {
    /// Its kind.
    pub fn kind(&self) -> &'static Kind {
        match self {
            SourceSpec::Point(_) => &PointSpec::KIND,
            SourceSpec::Line(_) => &LineSpec::KIND,
            SourceSpec::Sphere(_) => &SphereSpec::KIND,
            SourceSpec::Cylinder(_) => &ConeSpec::CYLINDER,
            SourceSpec::Cone(_) => &ConeSpec::CONE,
            SourceSpec::Surface(_) => &SurfaceSpec::KIND,
        }
    }

    /// The keys every kind takes.
    pub fn common(&self) -> &Common {
        match self {
            SourceSpec::Point(s) => &s.common,
            SourceSpec::Line(s) => &s.common,
            SourceSpec::Sphere(s) => &s.common,
            SourceSpec::Cylinder(s) | SourceSpec::Cone(s) => &s.common,
            SourceSpec::Surface(s) => &s.common,
        }
    }

    /// Check the values of the `i`-th source of `case`: its kind's, then the common ones.
    pub(super) fn check(&self, case: &Case, i: usize) -> Result<(), InputError> {
        let at = At { case, i, kind: self.kind() };
        match self {
            SourceSpec::Point(s) => s.check(&at),
            SourceSpec::Line(s) => s.check(&at),
            SourceSpec::Sphere(s) => s.check(&at),
            SourceSpec::Cylinder(s) | SourceSpec::Cone(s) => s.check(&at),
            SourceSpec::Surface(s) => s.check(&at),
        }?;
        self.common().check(&at)
    }
}

/// Where the faults of one source are reported: its case, its index and its kind.
struct At<'a> {
    case: &'a Case,
    i: usize,
    kind: &'static Kind,
}

impl At<'_> {
    /// An error at `keys` inside the source's table (none: the table).
    fn error(&self, keys: &[Seg], message: impl Into<String>) -> InputError {
        let path: Vec<Seg> = [Seg::Key("source"), Seg::Index(self.i)].into_iter().chain(keys.iter().cloned()).collect();
        self.case.error_at(&path, message)
    }

    /// An error at the source's key `k`.
    fn key(&self, k: &'static str, message: impl Into<String>) -> InputError {
        self.error(&[Seg::Key(k)], message)
    }

    /// `p` (at key `k`) is a point of finite coordinates in range.
    fn point(&self, k: &'static str, p: [f64; 3]) -> Result<(), InputError> {
        if !p.iter().all(|c| in_range(*c)) {
            return Err(self.key(k, format!("`{k}` must be finite numbers of magnitude at most {MAX_LENGTH:e}")));
        }
        Ok(())
    }

    /// `v` (at key `k`) is one value unless the kind is two-ended.
    fn ends(&self, k: &'static str, v: Option<&OneOrTwo>) -> Result<(), InputError> {
        if let Some(OneOrTwo::Two(_)) = v {
            if !self.kind.two_ended {
                return Err(self.key(k, format!("a {} source takes one `{k}` value, not one per end", self.kind.name)));
            }
        }
        Ok(())
    }

    /// The radii of a sphere or a frustum: finite, as many as the kind takes, the outer one
    /// positive (0 at one end of a cone, when `tapers`), the inner one within it.
    fn radii(&self, radius: &OneOrTwo, inner: Option<&OneOrTwo>, tapers: bool) -> Result<(), InputError> {
        for (k, v) in [("radius", Some(radius)), ("inner_radius", inner)] {
            if v.is_some_and(|v| !v.ends().iter().all(|c| in_range(*c))) {
                return Err(self.key(k, format!("`{k}` must be finite, of magnitude at most {MAX_LENGTH:e}")));
            }
            self.ends(k, v)?;
        }
        let [r1, r2] = radius.ends();
        let ok = if tapers { r1 >= 0.0 && r2 >= 0.0 && r1.max(r2) > 0.0 } else { r1 > 0.0 && r2 > 0.0 };
        if !ok {
            return Err(
                self.key("radius", format!("radius must be positive (got {r1}, {r2}); a cone may have 0 at one end"))
            );
        }
        if let Some(ri) = inner {
            let [i1, i2] = ri.ends();
            if i1 < 0.0 || i2 < 0.0 || i1 >= r1.max(1e-300) && i2 >= r2 || i1 > r1 || i2 > r2 {
                return Err(
                    self.key("inner_radius", format!("inner_radius ({i1}, {i2}) must lie in [0, radius) ({r1}, {r2})"))
                );
            }
        }
        Ok(())
    }
}

fn distance(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Every key a source table may have: `kind`, the common keys, then each kind's in turn.
fn source_keys() -> &'static [&'static str] {
    static KEYS: OnceLock<Vec<&'static str>> = OnceLock::new();
    KEYS.get_or_init(|| {
        let mut keys = vec!["kind"];
        keys.extend(COMMON_KEYS);
        for k in KINDS.iter().flat_map(|kind| kind.keys) {
            if !keys.contains(k) {
                keys.push(k);
            }
        }
        keys
    })
}

/// The first pass over `source` (with the rest of the case file): an array of tables. The tables
/// are read by [`read_all`], which keeps each key's place in the file.
pub(super) fn shape<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<SourceSpec>, D::Error> {
    Vec::<toml::Table>::deserialize(d).map(|_| Vec::new())
}

/// A fault the TOML reader found in `case`'s text, located at its key.
fn toml_fault(case: &Case, e: toml::de::Error) -> InputError {
    toml_error(&case.path, &case.text, e.span().unwrap_or(0..0), e.message())
}

/// The `[[source]]` tables of `case`, read from its text.
pub(super) fn read_all(case: &Case) -> Result<Vec<SourceSpec>, InputError> {
    let toml = |e| toml_fault(case, e);
    let root = DeTable::parse(&case.text).map_err(toml)?;
    let Some((_, list)) = root.get_ref().iter().find(|(k, _)| k.get_ref().as_ref() == "source") else {
        return Ok(Vec::new());
    };
    let DeValue::Array(items) = list.get_ref() else {
        return Err(case.error_at(&[Seg::Key("source")], "`source` is an array of tables ([[source]])"));
    };
    items.iter().enumerate().map(|(i, item)| read(case, i, item)).collect()
}

/// The `i`-th source table: each key one of a source's, the values read, the kind known, its
/// keys only and all it needs, then read as its kind's struct.
fn read(case: &Case, i: usize, item: &Spanned<DeValue<'_>>) -> Result<SourceSpec, InputError> {
    use Seg::{Index as I, Key as K};
    let toml = |e| toml_fault(case, e);
    let DeValue::Table(table) = item.get_ref() else {
        return Err(case.error_at(&[K("source"), I(i)], "a source is a table ([[source]])"));
    };
    let mut keys = Vec::new();
    for (key, _) in table.iter() {
        let name = key.get_ref().as_ref();
        let Some(k) = source_keys().iter().copied().find(|k| *k == name) else {
            let e = <toml::de::Error as serde::de::Error>::unknown_field(name, source_keys());
            return Err(toml_error(&case.path, &case.text, key.span(), e.message()));
        };
        keys.push(k);
    }
    let value = |k: &str| table.iter().find(|(key, _)| key.get_ref().as_ref() == k).map(|(_, v)| v);
    let common: Common = de(item).map_err(toml)?;
    let name: Option<String> = value("kind").map(de).transpose().map_err(toml)?;
    let Some(kind) = KINDS.iter().copied().find(|k| Some(k.name) == name.as_deref()) else {
        // The values are read before the kind is refused, so that a fault in one is named first
        // (as in every table): by each kind whose required keys are given.
        for kind in KINDS.iter().filter(|kind| kind.required.iter().all(|r| keys.contains(r))) {
            (kind.read)(Common::default(), item).map_err(toml)?;
        }
        return Err(match name {
            None => case.error_at(&[K("source"), I(i)], "missing field `kind`"),
            Some(n) => {
                let names: Vec<&str> = KINDS.iter().map(|k| k.name).collect();
                case.error_at(
                    &[K("source"), I(i), K("kind")],
                    format!("`{n}` is not a source kind; accepted: {}", names.join(", ")),
                )
            }
        });
    };
    if let Some(k) = keys.iter().find(|k| **k != "kind" && !COMMON_KEYS.contains(k) && !kind.keys.contains(k)) {
        return Err(case.error_at(
            &[K("source"), I(i), K(k)],
            format!(
                "`{k}` does not apply to a {} source (it takes {}, spacing, strength, stretch)",
                kind.name,
                kind.keys.join(", ")
            ),
        ));
    }
    if let Some(r) = kind.required.iter().find(|r| !keys.contains(r)) {
        let what = if *r == "spacing" { " (Δs₀)" } else { "" };
        return Err(case.error_at(&[K("source"), I(i)], format!("a {} source needs `{r}`{what}", kind.name)));
    }
    (kind.read)(common, item).map_err(toml)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    /// A case of a box far field (no model file) and one `[[source]]` table on line 3.
    fn parse(table: &str) -> Result<Case, InputError> {
        let text = format!(
            "[geometry]\nfarfield = {{ kind = \"box\", min = [-4, -4, -4], max = [4, 4, 4] }}\n[[source]]\n{table}\n"
        );
        Case::parse(Path::new("case.toml"), text)
    }

    fn source(table: &str) -> SourceSpec {
        let mut case = parse(table).unwrap_or_else(|e| panic!("{table}: {e}"));
        assert_eq!(case.file.sources.len(), 1);
        case.file.sources.remove(0)
    }

    /// The refusal of `table`: its key, line and message.
    fn refusal(table: &str) -> (String, usize, String) {
        let e = parse(table).expect_err(table);
        (e.key, e.line, e.message)
    }

    fn common(spacing: OneOrTwo) -> Common {
        Common { spacing: Some(spacing), ..Common::default() }
    }

    #[test]
    fn each_kind_reads_to_its_variant_with_its_values() {
        use OneOrTwo::{One, Two};
        let point = source(
            "kind = \"point\"\nname = \"tip\"\ncenter = [1, 2, 3]\nspacing = 0.1\nstrength = 2\n\
             stretch = { ratio = 4, direction = [0, 0, 1] }",
        );
        let stretch = StretchSpec { ratio: 4.0, direction: Some([0.0, 0.0, 1.0]), mode: None, along: None };
        let want = Common {
            name: Some("tip".into()),
            spacing: Some(One(0.1)),
            strength: Some(One(2.0)),
            stretch: Some(stretch),
        };
        assert_eq!(point, SourceSpec::Point(PointSpec { common: want, center: [1.0, 2.0, 3.0] }));
        assert_eq!(point.kind().name, "point");

        let line = source("kind = \"line\"\na = [0, 0, 0]\nb = [1, 0, 0]\nspacing = [0.1, 0.2]");
        let want = LineSpec { common: common(Two([0.1, 0.2])), a: [0.0; 3], b: [1.0, 0.0, 0.0] };
        assert_eq!(line, SourceSpec::Line(want));

        let sphere = source("kind = \"sphere\"\ncenter = [0, 1, 0]\nradius = 2\ninner_radius = 1.5\nspacing = 0.3");
        let want = SphereSpec {
            common: common(One(0.3)),
            center: [0.0, 1.0, 0.0],
            radius: One(2.0),
            inner_radius: Some(One(1.5)),
        };
        assert_eq!(sphere, SourceSpec::Sphere(want));

        let frustum =
            |radius: &str| format!("end1 = [0, 0, 0]\nend2 = [0, 0, 2]\nradius = {radius}\nspacing = [0.1, 0.4]");
        let want = |radius: OneOrTwo| ConeSpec {
            common: common(Two([0.1, 0.4])),
            end1: [0.0; 3],
            end2: [0.0, 0.0, 2.0],
            radius,
            inner_radius: None,
        };
        let cylinder = source(&format!("kind = \"cylinder\"\n{}", frustum("1")));
        assert_eq!(cylinder, SourceSpec::Cylinder(want(One(1.0))));
        assert_eq!(cylinder.kind().name, "cylinder");
        let cone = source(&format!("kind = \"cone\"\n{}", frustum("[1, 0]")));
        assert_eq!(cone, SourceSpec::Cone(want(Two([1.0, 0.0]))));
        assert_eq!(cone.kind().name, "cone");

        let faces = source("kind = \"surface\"\nfaces = [\"wing\", \"flap\"]\ncurvature_angle = 20\ncells_across = 3");
        let SourceSpec::Surface(s) = &faces else { panic!("{faces:?}") };
        assert_eq!(s.faces, Some(FaceSelection::Names(vec!["wing".into(), "flap".into()])));
        assert_eq!((s.curvature_angle, s.cells_across, s.common.spacing), (Some(20.0), Some(3.0), None));
        assert!(s.nurbs.is_none() && s.corner_spacing.is_none() && s.surface_growth.is_none());

        let nurbs = source(
            "kind = \"surface\"\nspacing = 0.2\nnurbs = { degree = [1, 1], count = [2, 2], knots_u = [0, 0, 1, 1], \
             knots_v = [0, 0, 1, 1], points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]] }",
        );
        let SourceSpec::Surface(s) = &nurbs else { panic!("{nurbs:?}") };
        let n = s.nurbs.as_ref().expect("the surface");
        assert_eq!((n.degree, n.count, n.points.len(), n.weights.as_ref()), ([1, 1], [2, 2], 4, None));
        assert_eq!(s.faces, None);
        assert_eq!(s.options().spacing, Some(0.2));
    }

    #[test]
    fn a_key_of_another_kind_is_refused_naming_the_key_and_the_kind() {
        for (table, key, line, message) in [
            (
                "kind = \"point\"\ncenter = [0, 0, 2]\nradius = 1.0\nspacing = 0.1",
                "source[1].radius",
                6,
                "`radius` does not apply to a point source (it takes center, spacing, strength, stretch)",
            ),
            (
                "kind = \"line\"\na = [0, 0, 0]\nb = [1, 0, 0]\nspacing = 0.1\nend2 = [2, 0, 0]",
                "source[1].end2",
                8,
                "`end2` does not apply to a line source (it takes a, b, spacing, strength, stretch)",
            ),
            (
                "kind = \"surface\"\nfaces = \"all\"\ncenter = [0, 0, 0]",
                "source[1].center",
                6,
                "`center` does not apply to a surface source (it takes faces, nurbs, curvature_angle, \
                 corner_spacing, cells_across, surface_growth, spacing, strength, stretch)",
            ),
            (
                "kind = \"cone\"\nend1 = [0, 0, 0]\nend2 = [1, 0, 0]\nradius = 1\nspacing = 0.1\nfaces = [1]",
                "source[1].faces",
                9,
                "`faces` does not apply to a cone source (it takes end1, end2, radius, inner_radius, spacing, \
                 strength, stretch)",
            ),
        ] {
            assert_eq!(refusal(table), (key.to_string(), line, message.to_string()), "{table}");
        }
    }

    #[test]
    fn a_missing_key_is_refused_naming_it() {
        for (table, message) in [
            ("kind = \"point\"\nspacing = 0.1", "a point source needs `center`"),
            ("kind = \"point\"\ncenter = [0, 0, 0]", "a point source needs `spacing` (Δs₀)"),
            ("kind = \"line\"\na = [0, 0, 0]\nspacing = 0.1", "a line source needs `b`"),
            ("kind = \"sphere\"\ncenter = [0, 0, 0]\nspacing = 0.1", "a sphere source needs `radius`"),
            ("kind = \"cylinder\"\nend2 = [0, 0, 1]\nradius = 1\nspacing = 0.1", "a cylinder source needs `end1`"),
            (
                "kind = \"surface\"\nspacing = 0.1",
                "a surface source needs either `faces` (model faces) or `nurbs` (a surface given here), not both",
            ),
        ] {
            assert_eq!(refusal(table), ("source[1]".to_string(), 3, message.to_string()), "{table}");
        }
    }

    #[test]
    fn the_kind_is_refused_naming_those_accepted() {
        let (key, line, message) = refusal("kind = \"blob\"\nspacing = 0.1");
        assert_eq!((key.as_str(), line), ("source[1].kind", 4));
        assert_eq!(message, "`blob` is not a source kind; accepted: point, line, sphere, cylinder, cone, surface");
        assert_eq!(refusal("spacing = 0.1").2, "missing field `kind`");
        // Without a kind, a fault in a value is named first, as in every table.
        let (key, line, message) = refusal("nurbs = { degree = [1, 1], zz = 1 }");
        assert_eq!((key.as_str(), line), ("nurbs", 4));
        assert!(message.starts_with("unknown field `zz`, expected one of `degree`"), "{message}");
        let (key, _, message) = refusal("kind = \"blob\"\nspacing = \"fine\"");
        assert_eq!(
            (key.as_str(), message.as_str()),
            ("spacing", "expected a number or an array of two numbers [end1, end2]")
        );
    }

    #[test]
    fn an_unknown_key_is_refused_listing_every_source_key() {
        let (key, line, message) = refusal("kind = \"point\"\ncenter = [0, 0, 0]\nspacing = 0.1\nspacin = 2");
        assert_eq!((key.as_str(), line), ("", 7));
        let listed: Vec<&str> = message
            .strip_prefix("unknown field `spacin`, expected one of ")
            .unwrap_or_else(|| panic!("{message}"))
            .split(", ")
            .map(|k| k.trim_matches('`'))
            .collect();
        let mut want: Vec<&str> =
            ["kind"].into_iter().chain(COMMON_KEYS).chain(KINDS.iter().flat_map(|k| k.keys.iter().copied())).collect();
        want.sort_unstable();
        want.dedup();
        let mut sorted = listed.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, want);
        assert_eq!(listed.len(), 18, "{listed:?}");
    }

    #[test]
    fn a_value_of_the_wrong_type_is_located_at_its_key() {
        let (key, line, message) = refusal("kind = \"sphere\"\ncenter = [0, 0, \"x\"]\nradius = 1\nspacing = 0.1");
        assert_eq!(
            (key.as_str(), line, message.as_str()),
            ("center", 5, "invalid type: string \"x\", expected a number")
        );
        let (key, line, message) = refusal("kind = \"surface\"\nfaces = 3.5");
        assert_eq!((key.as_str(), line), ("faces", 5));
        assert!(message.contains("a list of face ids"), "{message}");
    }

    #[test]
    fn each_kind_checks_its_own_values() {
        let at = |table: &str| {
            let (key, _, message) = refusal(table);
            format!("{key}: {message}")
        };
        assert_eq!(
            at("kind = \"sphere\"\ncenter = [0, 0, 0]\nradius = [1, 2]\nspacing = 0.1"),
            "source[1].radius: a sphere source takes one `radius` value, not one per end"
        );
        assert_eq!(
            at("kind = \"cylinder\"\nend1 = [0, 0, 0]\nend2 = [1, 0, 0]\nradius = [1, 0]\nspacing = 0.1"),
            "source[1].radius: radius must be positive (got 1, 0); a cone may have 0 at one end"
        );
        assert!(parse("kind = \"cone\"\nend1 = [0, 0, 0]\nend2 = [1, 0, 0]\nradius = [1, 0]\nspacing = 0.1").is_ok());
        assert_eq!(
            at("kind = \"line\"\na = [0, 0, 0]\nb = [1, 0, 0]\nspacing = 0.1\nstretch = { ratio = 2, mode = \"circumferential\" }"),
            "source[1].stretch.mode: `circumferential` is not a stretching mode of a line source; accepted: axial"
        );
        assert!(parse("kind = \"line\"\na = [0, 0, 0]\nb = [1, 0, 0]\nspacing = 0.1\nstretch = { ratio = 2 }").is_ok());
        assert_eq!(
            at("kind = \"surface\"\nfaces = \"all\"\nstrength = [1, 2]"),
            "source[1].strength: a surface source takes one `strength` value, not one per end"
        );
    }
}
