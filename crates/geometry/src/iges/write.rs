//! A small IGES writer: fixed-column records for any entity given as a parameter list, and the
//! export of a model's faces as rational B-spline surfaces (128) trimmed by curves on surfaces
//! (142, 144). The tests use it to make IGES files with known answers.

use crate::brep::Model;
use crate::nurbs::{Curve, Surface};

/// A parameter to write.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// An integer (also pointers).
    Int(i64),
    /// A real, written in E notation with 17 significant digits.
    Real(f64),
    /// A Hollerith string.
    Text(String),
    /// A defaulted parameter.
    Empty,
}

impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::Int(v)
    }
}
impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Real(v)
    }
}

struct Entry {
    kind: i64,
    form: i64,
    transform: i64,
    params: Vec<Value>,
}

/// Collects entities and formats the file.
#[derive(Default)]
pub struct IgesWriter {
    entries: Vec<Entry>,
    /// Units name for the global section.
    pub units: String,
    /// Resolution for the global section.
    pub resolution: f64,
}

fn fmt_value(v: &Value) -> String {
    match v {
        Value::Int(i) => i.to_string(),
        Value::Real(r) => format!("{r:.16E}"),
        Value::Text(s) => format!("{}H{s}", s.len()),
        Value::Empty => String::new(),
    }
}

fn record(text: &str, section: char, seq: usize) -> String {
    format!("{text:<72}{section}{seq:>7}\n")
}

impl IgesWriter {
    /// A writer for a file in `units` with `resolution`.
    pub fn new(units: &str, resolution: f64) -> Self {
        IgesWriter { entries: Vec::new(), units: units.into(), resolution }
    }

    /// Add an entity; returns its DE pointer. `transform` is the DE pointer of a 124 (0: none).
    pub fn add(&mut self, kind: i64, form: i64, transform: i64, params: Vec<Value>) -> i64 {
        self.entries.push(Entry { kind, form, transform, params });
        2 * self.entries.len() as i64 - 1
    }

    /// A rational B-spline curve (126) in model space, or in parameter space (z = 0).
    pub fn curve(&mut self, c: &Curve) -> i64 {
        let n = c.nurbs();
        let cps = n.dehomogenized_control_points();
        let w = n.weights();
        let knots = n.knots().as_slice();
        let p = n.degree();
        let k = cps.len() as i64 - 1;
        let mut v: Vec<Value> = vec![k.into(), (p as i64).into(), 0.into(), 0.into(), 0.into(), 0.into()];
        v.extend(knots.iter().map(|&x| Value::Real(x)));
        v.extend(w.iter().map(|&x| Value::Real(x)));
        for q in &cps {
            v.extend([Value::Real(q.x), Value::Real(q.y), Value::Real(q.z)]);
        }
        let (t0, t1) = c.range();
        v.extend([Value::Real(t0), Value::Real(t1), 0.0.into(), 0.0.into(), 1.0.into()]);
        self.add(126, 0, 0, v)
    }

    /// A rational B-spline surface (128) over its domain.
    pub fn surface(&mut self, s: &Surface) -> i64 {
        let n = s.nurbs();
        let (du, dv) = s.degree();
        let (nu, nv) = s.control_point_count();
        let cps = n.control_points();
        let mut v: Vec<Value> =
            vec![(nu as i64 - 1).into(), (nv as i64 - 1).into(), (du as i64).into(), (dv as i64).into()];
        v.extend([0, 0, 0, 0, 0].map(|x: i64| Value::Int(x)));
        v.extend(n.u_knots().as_slice().iter().map(|&x| Value::Real(x)));
        v.extend(n.v_knots().as_slice().iter().map(|&x| Value::Real(x)));
        for j in 0..nv {
            for row in cps.iter().take(nu) {
                v.push(Value::Real(row[j].w));
            }
        }
        for j in 0..nv {
            for row in cps.iter().take(nu) {
                let q = row[j];
                v.extend([Value::Real(q.x / q.w), Value::Real(q.y / q.w), Value::Real(q.z / q.w)]);
            }
        }
        let ((u0, u1), (v0, v1)) = s.domain();
        v.extend([u0, u1, v0, v1].map(Value::Real));
        self.add(128, 0, 0, v)
    }

    /// The whole file as text.
    pub fn finish(&self) -> String {
        let mut out = record("sourcegrid IGES writer", 'S', 1);
        let global = format!(
            "1H,,1H;,10Hsourcegrid,9Hmodel.igs,10Hsourcegrid,5H0.1.0,32,308,15,308,15,,1.0,{},{}H{},1,0.0,15H20261212.000000,{:E},1.0,,,11,0,15H20261212.000000;",
            units_flag(&self.units),
            self.units.len(),
            self.units,
            self.resolution
        );
        let mut g = String::new();
        for (k, chunk) in global.as_bytes().chunks(72).enumerate() {
            g.push_str(&record(std::str::from_utf8(chunk).unwrap_or(""), 'G', k + 1));
        }
        let mut d = String::new();
        let mut p = String::new();
        let mut pseq = 1;
        let mut g_lines = 0;
        for (i, e) in self.entries.iter().enumerate() {
            let de = 2 * i + 1;
            // Parameter records: 64 columns of data, the DE pointer in 65–72.
            let mut items: Vec<String> = vec![e.kind.to_string()];
            items.extend(e.params.iter().map(fmt_value));
            let mut lines: Vec<String> = Vec::new();
            let mut cur = String::new();
            let last = items.len() - 1;
            for (k, it) in items.iter().enumerate() {
                let piece = format!("{it}{}", if k == last { ';' } else { ',' });
                if !cur.is_empty() && cur.len() + piece.len() > 64 {
                    lines.push(std::mem::take(&mut cur));
                }
                cur.push_str(&piece);
            }
            lines.push(cur);
            let start = pseq;
            for l in &lines {
                p.push_str(&format!("{l:<64}{de:>8}P{pseq:>7}\n"));
                pseq += 1;
            }
            d.push_str(&record(
                &format!(
                    "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}",
                    e.kind, start, 0, 0, 0, 0, e.transform, 0, "00000000"
                ),
                'D',
                de,
            ));
            d.push_str(&record(
                &format!(
                    "{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}{:>8}",
                    e.kind,
                    0,
                    0,
                    lines.len(),
                    e.form,
                    "",
                    "",
                    "",
                    0
                ),
                'D',
                de + 1,
            ));
            g_lines = g.lines().count();
        }
        let t =
            format!("S{:>7}G{:>7}D{:>7}P{:>7}", 1, g_lines.max(g.lines().count()), 2 * self.entries.len(), pseq - 1);
        format!("{out}{g}{d}{p}{}", record(&t, 'T', 1), out = std::mem::take(&mut out))
    }
}

fn units_flag(units: &str) -> i64 {
    match units.to_ascii_uppercase().as_str() {
        "INCH" | "IN" => 1,
        "MM" => 2,
        "FT" => 4,
        "M" => 6,
        "KM" => 7,
        "CM" => 10,
        _ => 3,
    }
}

/// How [`write_model_with`] writes the trimming curves (test files of exporters' habits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WriteOptions {
    /// Each 142's preferred representation (PREF): 0 unspecified, 1 the parameter-space curve,
    /// 2 the model-space curve, 3 either.
    pub pref: i64,
    /// A translation of every model-space trimming curve (zero: the curves lie on their faces),
    /// to write a file whose two representations disagree.
    pub model_offset: [f64; 3],
    /// A translation (du, dv) of every parameter-space trimming curve, the model-space curves
    /// staying on the faces: a file whose parameter curves an exporter recomputed badly.
    pub pcurve_offset: [f64; 2],
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions { pref: 1, model_offset: [0.0; 3], pcurve_offset: [0.0; 2] }
    }
}

/// Export the faces of `model` as trimmed B-spline surfaces: each face a 128 with a 144 whose
/// loops are 142s with parameter-space (126, z = 0) and model-space (126) curves. Model-space
/// curves are the edges' curves when the model has them, else interpolated through the images
/// of the parameter curves.
pub fn write_model(model: &Model) -> String {
    write_model_with(model, &WriteOptions::default())
}

/// [`write_model`] with the trimming curves written as `opts` says.
pub fn write_model_with(model: &Model, opts: &WriteOptions) -> String {
    let [dx, dy, dz] = opts.model_offset;
    let shift = nalgebra::Matrix4::new(1.0, 0.0, 0.0, dx, 0.0, 1.0, 0.0, dy, 0.0, 0.0, 1.0, dz, 0.0, 0.0, 0.0, 1.0);
    let [du, dv] = opts.pcurve_offset;
    let shift_uv = nalgebra::Matrix4::new(1.0, 0.0, 0.0, du, 0.0, 1.0, 0.0, dv, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    let mut w = IgesWriter::new(&model.units, model.tolerances.sew);
    for f in &model.faces {
        let s = w.surface(&f.surface);
        let mut loops = Vec::new();
        for l in &f.loops {
            let mut pcs = Vec::new();
            let mut mcs = Vec::new();
            for ce in &l.coedges {
                pcs.push(w.curve(&ce.pcurve.transformed(&shift_uv)));
                let pts: Vec<crate::Point3> =
                    ce.pcurve.sample(32).into_iter().map(|(_, q)| f.surface.point(q.x, q.y)).collect();
                match Curve::interpolate(&pts) {
                    Ok(mc) => mcs.push(w.curve(&mc.transformed(&shift))),
                    // A collapsed side (pole): a zero-length line.
                    Err(_) => {
                        let p = pts[0];
                        mcs.push(w.add(110, 0, 0, [p.x, p.y, p.z, p.x, p.y, p.z].map(Value::Real).to_vec()));
                    }
                }
            }
            let pv: Vec<Value> =
                std::iter::once(Value::Int(pcs.len() as i64)).chain(pcs.into_iter().map(Value::Int)).collect();
            let mv: Vec<Value> =
                std::iter::once(Value::Int(mcs.len() as i64)).chain(mcs.into_iter().map(Value::Int)).collect();
            let pc = w.add(102, 0, 0, pv);
            let mc = w.add(102, 0, 0, mv);
            loops.push(w.add(142, 0, 0, vec![0.into(), s.into(), pc.into(), mc.into(), opts.pref.into()]));
        }
        let mut v: Vec<Value> = vec![s.into(), 1.into(), ((loops.len() as i64) - 1).into()];
        v.extend(loops.into_iter().map(Value::Int));
        w.add(144, 0, 0, v);
    }
    w.finish()
}
