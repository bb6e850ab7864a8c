//! STEP import (ISO 10303-21 files of AP203, AP214 and AP242 B-reps).
//!
//! [`part21`] reads the exchange structure; [`geometry`] turns curves and surfaces into exact
//! NURBS; [`topology`] walks the shells, faces, loops and edges into the faces the B-rep is
//! sewn from. Lengths are in the unit of the model's context — that of the first body's root
//! representation (reported as `units`, e.g. `MM`, `INCH`) — with parts of other units scaled
//! into it ([`assembly`]); the contexts' smallest uncertainty is the sewing tolerance, and the
//! model context's plane-angle unit scales the angles the file gives (a cone's semi-angle).
//!
//! Every fault is a [`StepError`] naming the file, the line and the instance `#id`; an entity
//! sourcegrid does not read (an offset surface, say) is refused naming it and its face, never
//! skipped in silence.

pub mod assembly;
pub mod geometry;
pub mod part21;
pub mod topology;

use std::path::{Path, PathBuf};

use part21::{Exchange, Instance, Record, Value};

use crate::Model;

/// Deepest chain of curve or surface references followed (a cycle stops here).
pub const MAX_DEPTH: usize = 64;

/// Largest STEP file read (bytes).
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// A fault in a STEP file: its line (1-based; 0 for the whole file) and instance.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{}{}: {}{message}", file.as_ref().map(|f| f.display().to_string()).unwrap_or_else(|| "<step>".into()), if *line > 0 { format!(":{line}") } else { String::new() }, id.map(|i| format!("#{i}: ")).unwrap_or_default())]
pub struct StepError {
    /// The file, when known.
    pub file: Option<PathBuf>,
    /// The line.
    pub line: usize,
    /// The instance, when the fault is in one.
    pub id: Option<u64>,
    /// What is wrong.
    pub message: String,
}

impl StepError {
    pub(crate) fn at(line: usize, id: Option<u64>, message: impl Into<String>) -> Self {
        StepError { file: None, line, id, message: message.into() }
    }
}

/// The result of an import.
#[derive(Debug)]
pub struct Import {
    /// The sewn model.
    pub model: Model,
    /// FILE_SCHEMA's names.
    pub schemas: Vec<String>,
}

/// Choices of the reader.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// The sewing tolerance, in the file's length unit, instead of the file's uncertainty.
    pub sew_tolerance: Option<f64>,
}

/// Read and sew a STEP file.
pub fn read_file(path: &Path) -> Result<Import, StepError> {
    read_file_with(path, ReadOptions::default())
}

/// Read and sew a STEP file with options.
pub fn read_file_with(path: &Path, options: ReadOptions) -> Result<Import, StepError> {
    let with_file = |mut e: StepError| {
        e.file = Some(path.to_path_buf());
        e
    };
    let meta = std::fs::metadata(path).map_err(|e| with_file(StepError::at(0, None, format!("cannot read: {e}"))))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(with_file(StepError::at(
            0,
            None,
            format!("the file is {} bytes, more than the limit of {MAX_FILE_BYTES}", meta.len()),
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| with_file(StepError::at(0, None, format!("cannot read: {e}"))))?;
    read_with(&String::from_utf8_lossy(&bytes), options).map_err(with_file)
}

/// Read and sew STEP text.
pub fn read(text: &str) -> Result<Import, StepError> {
    read_with(text, ReadOptions::default())
}

/// Read and sew STEP text with options.
pub fn read_with(text: &str, options: ReadOptions) -> Result<Import, StepError> {
    let ex = part21::parse(text)?;
    let mut reader = Reader { ex: &ex, angle_scale: 1.0 };
    let found = assembly::bodies(&reader)?;
    let mut context = match found.context {
        Some(id) => reader.context_of(id)?,
        None => reader.context()?,
    };
    context.uncertainty = found.uncertainty.or(context.uncertainty);
    reader.angle_scale = context.angle_scale;
    let model = topology::model(&reader, found.bodies, &context, &options)?;
    Ok(Import { model, schemas: ex.schemas() })
}

/// A representation context: units and uncertainty.
#[derive(Clone, Debug)]
pub struct Context {
    /// The length unit's name (`MM`, `M`, `INCH`, …).
    pub units: String,
    /// Metres per length unit, when the file says (an SI unit, or a conversion down to one).
    pub metres: Option<f64>,
    /// Radians per plane-angle unit of the file.
    pub angle_scale: f64,
    /// The distance uncertainty, in the length unit.
    pub uncertainty: Option<f64>,
}

/// Typed access to the instances of an exchange structure, with faults naming the instance.
pub struct Reader<'a> {
    ex: &'a Exchange,
    /// Radians per plane-angle unit.
    angle_scale: f64,
}

impl<'a> Reader<'a> {
    /// The exchange structure.
    pub fn exchange(&self) -> &'a Exchange {
        self.ex
    }

    /// A fault in `inst`.
    pub fn fail(&self, inst: &Instance, message: impl Into<String>) -> StepError {
        StepError::at(inst.line, Some(inst.id), format!("{}: {}", inst.type_name(), message.into()))
    }

    /// The instance `#id` (a reference already checked to exist, or a fault with no line).
    pub fn get(&self, id: u64) -> Result<&'a Instance, StepError> {
        self.ex.get(id).ok_or_else(|| StepError::at(0, Some(id), format!("#{id} is not defined in the file")))
    }

    /// The record `name` of `inst`.
    pub fn record<'b>(&self, inst: &'b Instance, name: &str) -> Result<&'b Record, StepError> {
        inst.record(name).ok_or_else(|| self.fail(inst, format!("expected {name} here")))
    }

    /// Parameter `k` (0-based) of `r`.
    pub fn param<'b>(&self, inst: &Instance, r: &'b Record, k: usize) -> Result<&'b Value, StepError> {
        r.params.get(k).ok_or_else(|| {
            self.fail(inst, format!("{} has {} parameters; at least {} are needed", r.name, r.params.len(), k + 1))
        })
    }

    /// A reference parameter, checked to name an instance of the file.
    pub fn reference(&self, inst: &Instance, v: &Value, what: &str) -> Result<u64, StepError> {
        match v {
            Value::Ref(id) if self.ex.get(*id).is_some() => Ok(*id),
            Value::Ref(id) => Err(self.fail(inst, format!("{what} refers to #{id}, which the file does not define"))),
            other => Err(self.fail(inst, format!("{what} must be a reference (#n), found {}", describe(other)))),
        }
    }

    /// A list of references.
    pub fn references(&self, inst: &Instance, v: &Value, what: &str) -> Result<Vec<u64>, StepError> {
        match v {
            Value::List(items) => items.iter().map(|x| self.reference(inst, x, what)).collect(),
            other => Err(self.fail(inst, format!("{what} must be a list, found {}", describe(other)))),
        }
    }

    /// A number (integer or real, or a typed measure around one).
    pub fn real(&self, inst: &Instance, v: &Value, what: &str) -> Result<f64, StepError> {
        match v {
            Value::Real(x) => Ok(*x),
            Value::Int(i) => Ok(*i as f64),
            Value::Typed(_, inner) => self.real(inst, inner, what),
            other => Err(self.fail(inst, format!("{what} must be a number, found {}", describe(other)))),
        }
    }

    /// A list of numbers.
    pub fn reals(&self, inst: &Instance, v: &Value, what: &str) -> Result<Vec<f64>, StepError> {
        match v {
            Value::List(items) => items.iter().map(|x| self.real(inst, x, what)).collect(),
            other => Err(self.fail(inst, format!("{what} must be a list of numbers, found {}", describe(other)))),
        }
    }

    /// A finite length.
    pub fn length(&self, inst: &Instance, v: &Value, what: &str) -> Result<f64, StepError> {
        let x = self.real(inst, v, what)?;
        if !x.is_finite() {
            return Err(self.fail(inst, format!("{what} is not finite")));
        }
        Ok(x)
    }

    /// A length > 0.
    pub fn positive_length(&self, inst: &Instance, v: &Value, what: &str) -> Result<f64, StepError> {
        let x = self.length(inst, v, what)?;
        if !(x > 0.0) {
            return Err(self.fail(inst, format!("{what} must be positive, found {x}")));
        }
        Ok(x)
    }

    /// An integer in lo..=hi.
    pub fn count(&self, inst: &Instance, v: &Value, what: &str, lo: usize, hi: usize) -> Result<usize, StepError> {
        match v {
            Value::Int(i) if *i >= lo as i64 && *i <= hi as i64 => Ok(*i as usize),
            Value::Int(i) => Err(self.fail(inst, format!("{what} is {i}; accepted values are {lo} to {hi}"))),
            other => Err(self.fail(inst, format!("{what} must be an integer, found {}", describe(other)))),
        }
    }

    /// A boolean `.T.` / `.F.`.
    pub fn boolean(&self, inst: &Instance, v: &Value, what: &str) -> Result<bool, StepError> {
        match v {
            Value::Enum(e) if e == "T" => Ok(true),
            Value::Enum(e) if e == "F" => Ok(false),
            other => Err(self.fail(inst, format!("{what} must be .T. or .F., found {}", describe(other)))),
        }
    }

    /// The file's first context (a GLOBAL_UNIT_ASSIGNED_CONTEXT), where the shapes' own contexts
    /// are not known yet.
    fn context(&self) -> Result<Context, StepError> {
        match self.ex.instances.iter().find(|i| i.record("GLOBAL_UNIT_ASSIGNED_CONTEXT").is_some()) {
            Some(inst) => self.context_of(inst.id),
            None => Ok(Context { units: "unknown".into(), metres: None, angle_scale: 1.0, uncertainty: None }),
        }
    }

    /// A context's length and plane-angle units (GLOBAL_UNIT_ASSIGNED_CONTEXT) and its distance
    /// uncertainty (GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT); a context without units has unknown ones.
    pub fn context_of(&self, id: u64) -> Result<Context, StepError> {
        let mut c = Context { units: "unknown".into(), metres: None, angle_scale: 1.0, uncertainty: None };
        let inst = self.get(id)?;
        let Some(r) = inst.record("GLOBAL_UNIT_ASSIGNED_CONTEXT") else { return Ok(c) };
        for id in self.references(inst, self.param(inst, r, 0)?, "units")? {
            let u = self.get(id)?;
            if u.record("LENGTH_UNIT").is_some() {
                c.units = self.unit_name(u)?;
                c.metres = self.metres_per_unit(u, 0)?;
            } else if u.record("PLANE_ANGLE_UNIT").is_some() {
                c.angle_scale = self.radians_per_unit(u)?;
            }
        }
        if let Some(g) = inst.record("GLOBAL_UNCERTAINTY_ASSIGNED_CONTEXT") {
            for id in self.references(inst, self.param(inst, g, 0)?, "uncertainty")? {
                let m = self.get(id)?;
                if let Some(r) = m.record("UNCERTAINTY_MEASURE_WITH_UNIT") {
                    let v = self.real(m, self.param(m, r, 0)?, "value_component")?;
                    if v > 0.0 && v.is_finite() {
                        c.uncertainty = Some(c.uncertainty.map_or(v, |u: f64| u.min(v)));
                    }
                }
            }
        }
        Ok(c)
    }

    /// A length unit's name: an SI unit with its prefix (`MM`, `CM`, `M`, `UM`) or a conversion
    /// based unit's own name (`INCH`, `FOOT`).
    fn unit_name(&self, u: &Instance) -> Result<String, StepError> {
        if let Some(si) = u.record("SI_UNIT") {
            return Ok(match self.param(u, si, 0)? {
                Value::Enum(p) => match si_prefix(p) {
                    Some((Some(letter), _)) => format!("{letter}M"),
                    _ => format!("{p}METRE"),
                },
                _ => "M".into(),
            });
        }
        if let Some(cb) = u.record("CONVERSION_BASED_UNIT") {
            if let Value::Str(name) = self.param(u, cb, 0)? {
                return Ok(name.to_ascii_uppercase());
            }
        }
        Ok("unknown".into())
    }

    /// Metres per length unit: an SI unit's prefix, or a conversion's factor times its own unit's
    /// metres (an inch is 25.4 millimetres); `None` when the file does not say.
    fn metres_per_unit(&self, u: &Instance, depth: usize) -> Result<Option<f64>, StepError> {
        if depth > MAX_DEPTH {
            return Err(self.fail(u, "units defined in terms of each other (a reference cycle?)"));
        }
        if let Some(si) = u.record("SI_UNIT") {
            return Ok(match self.param(u, si, 0)? {
                Value::Enum(p) => si_prefix(p).map(|(_, factor)| factor),
                _ => Some(1.0),
            });
        }
        let Some(cb) = u.record("CONVERSION_BASED_UNIT") else { return Ok(None) };
        let m = self.get(self.reference(u, self.param(u, cb, 1)?, "conversion_factor")?)?;
        let Some(r) = m.records.iter().find(|r| r.name.ends_with("MEASURE_WITH_UNIT")) else { return Ok(None) };
        let f = self.real(m, self.param(m, r, 0)?, "value_component")?;
        if !(f > 0.0 && f.is_finite()) {
            return Err(self.fail(m, format!("a length unit of {f} of its base unit")));
        }
        let base = self.get(self.reference(m, self.param(m, r, 1)?, "unit_component")?)?;
        Ok(self.metres_per_unit(base, depth + 1)?.map(|b| f * b))
    }

    /// Radians per plane-angle unit: 1 for the SI radian, else the conversion's factor.
    fn radians_per_unit(&self, u: &Instance) -> Result<f64, StepError> {
        if let Some(cb) = u.record("CONVERSION_BASED_UNIT") {
            let m = self.get(self.reference(u, self.param(u, cb, 1)?, "conversion_factor")?)?;
            let r =
                m.records.iter().find(|r| r.name.ends_with("MEASURE_WITH_UNIT")).ok_or_else(|| {
                    self.fail(m, "a unit's conversion factor must be a PLANE_ANGLE_MEASURE_WITH_UNIT")
                })?;
            let f = self.real(m, self.param(m, r, 0)?, "value_component")?;
            if !(f > 0.0 && f.is_finite()) {
                return Err(self.fail(m, format!("a plane-angle unit of {f} radians")));
            }
            return Ok(f);
        }
        Ok(1.0)
    }
}

/// An SI prefix's letter in a unit's name (`MM`, `CM`, …; none for those written out) and its
/// factor.
fn si_prefix(prefix: &str) -> Option<(Option<&'static str>, f64)> {
    Some(match prefix {
        "KILO" => (Some("K"), 1e3),
        "HECTO" => (None, 1e2),
        "DECA" => (None, 1e1),
        "DECI" => (Some("D"), 1e-1),
        "CENTI" => (Some("C"), 1e-2),
        "MILLI" => (Some("M"), 1e-3),
        "MICRO" => (Some("U"), 1e-6),
        "NANO" => (Some("N"), 1e-9),
        _ => return None,
    })
}

/// A value's kind, for messages.
fn describe(v: &Value) -> String {
    match v {
        Value::Int(i) => format!("the integer {i}"),
        Value::Real(x) => format!("the number {x}"),
        Value::Str(s) => format!("the string '{s}'"),
        Value::Enum(e) => format!(".{e}."),
        Value::Ref(r) => format!("#{r}"),
        Value::List(l) => format!("a list of {}", l.len()),
        Value::Typed(n, _) => format!("{n}(…)"),
        Value::Unset => "$".into(),
        Value::Derived => "*".into(),
        Value::Binary(_) => "a binary".into(),
    }
}
