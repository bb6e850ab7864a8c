//! The ISO 10303-21 exchange structure (the "Part 21" text of a STEP file): the header and data
//! sections, simple instances `#12=CIRCLE('',#5,2.0);` and complex ones
//! `#13=(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.));`, parameters of every kind (integers,
//! reals, strings with their escapes, enumerations, references, lists, typed parameters, `$` and
//! `*`, binaries) and comments. References may point forward; they are resolved by the B-rep
//! mapping, which reports the ones that dangle.
//!
//! Every fault is a [`StepError`] naming the line and, inside the data section, the instance.
//! Nesting is bounded by [`MAX_NESTING`]; nothing is allocated from a count the file states.

use std::collections::HashMap;

use super::StepError;

/// Deepest nesting of parameter lists accepted.
pub const MAX_NESTING: usize = 64;

/// One parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// An integer.
    Int(i64),
    /// A real.
    Real(f64),
    /// A string, escapes decoded.
    Str(String),
    /// An enumeration or boolean/logical (`.T.`, `.F.`, `.U.`), without the dots.
    Enum(String),
    /// A reference to instance `#n`.
    Ref(u64),
    /// A list (aggregate).
    List(Vec<Value>),
    /// A typed parameter such as `LENGTH_MEASURE(0.01)`.
    Typed(String, Box<Value>),
    /// `$`: not given.
    Unset,
    /// `*`: derived (a supertype's attribute redefined by a subtype).
    Derived,
    /// A binary, as its hexadecimal text.
    Binary(String),
}

/// One entity record: a type name and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    /// The entity type, upper case.
    pub name: String,
    /// Its parameters in order.
    pub params: Vec<Value>,
}

/// An instance of the data section: simple (one record) or complex (several, by type name).
#[derive(Clone, Debug, PartialEq)]
pub struct Instance {
    /// Its `#id`.
    pub id: u64,
    /// The line it begins on (1-based).
    pub line: usize,
    /// Its records (one for a simple instance).
    pub records: Vec<Record>,
}

impl Instance {
    /// The record named `name` (a simple instance's own, or a part of a complex one).
    pub fn record(&self, name: &str) -> Option<&Record> {
        self.records.iter().find(|r| r.name == name)
    }

    /// The type name: a simple instance's, or the parts of a complex one joined by `+`.
    pub fn type_name(&self) -> String {
        self.records.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join("+")
    }
}

/// A parsed exchange structure.
#[derive(Clone, Debug, Default)]
pub struct Exchange {
    /// The header section's records (FILE_DESCRIPTION, FILE_NAME, FILE_SCHEMA, …).
    pub header: Vec<Record>,
    /// The data section's instances, in file order.
    pub instances: Vec<Instance>,
    /// Position of each `#id` in `instances`.
    pub index: HashMap<u64, usize>,
}

impl Exchange {
    /// The instance `#id`, if the file has it.
    pub fn get(&self, id: u64) -> Option<&Instance> {
        self.index.get(&id).map(|&k| &self.instances[k])
    }

    /// The schema names of FILE_SCHEMA (e.g. `AUTOMOTIVE_DESIGN`, `CONFIG_CONTROL_DESIGN`).
    pub fn schemas(&self) -> Vec<String> {
        let Some(r) = self.header.iter().find(|r| r.name == "FILE_SCHEMA") else { return Vec::new() };
        let mut out = Vec::new();
        if let Some(Value::List(l)) = r.params.first() {
            for v in l {
                if let Value::Str(s) = v {
                    out.push(s.clone());
                }
            }
        }
        out
    }
}

/// Parse Part 21 text.
pub fn parse(text: &str) -> Result<Exchange, StepError> {
    let mut p = Parser { s: text.as_bytes(), at: 0, line: 1, id: None };
    p.skip();
    p.keyword_exact("ISO-10303-21")?;
    p.punct(b';')?;
    p.skip();
    p.keyword_exact("HEADER")?;
    p.punct(b';')?;
    let mut ex = Exchange::default();
    loop {
        p.skip();
        if p.peek_keyword("ENDSEC") {
            p.keyword_exact("ENDSEC")?;
            p.punct(b';')?;
            break;
        }
        let r = p.record()?;
        p.punct(b';')?;
        ex.header.push(r);
    }
    p.skip();
    // One data section, or several (rare), read into the same table.
    loop {
        p.data_section(&mut ex)?;
        p.skip();
        if !p.peek_keyword("DATA") {
            break;
        }
    }
    p.keyword_exact("END-ISO-10303-21")?;
    p.punct(b';')?;
    Ok(ex)
}

struct Parser<'a> {
    s: &'a [u8],
    at: usize,
    line: usize,
    /// The instance being read, for messages.
    id: Option<u64>,
}

impl Parser<'_> {
    /// `DATA [(name, schemas)]; instances ENDSEC;` into `ex`.
    fn data_section(&mut self, ex: &mut Exchange) -> Result<(), StepError> {
        self.keyword_exact("DATA")?;
        self.skip();
        if self.peek() == Some(b'(') {
            // DATA('name', ('schema')); of a file with several data sections.
            self.params(0)?;
        }
        self.punct(b';')?;
        loop {
            self.skip();
            if self.peek_keyword("ENDSEC") {
                self.keyword_exact("ENDSEC")?;
                self.punct(b';')?;
                self.id = None;
                return Ok(());
            }
            let inst = self.instance()?;
            if ex.index.insert(inst.id, ex.instances.len()).is_some() {
                return Err(StepError::at(inst.line, Some(inst.id), format!("#{} is defined twice", inst.id)));
            }
            ex.instances.push(inst);
        }
    }

    fn fail(&self, message: impl Into<String>) -> StepError {
        StepError::at(self.line, self.id, message)
    }

    fn peek(&self) -> Option<u8> {
        self.s.get(self.at).copied()
    }

    fn bump(&mut self) -> Option<u8> {
        let c = self.peek()?;
        self.at += 1;
        if c == b'\n' {
            self.line += 1;
        }
        Some(c)
    }

    /// Skip white space and comments.
    fn skip(&mut self) {
        loop {
            match self.peek() {
                Some(c) if c.is_ascii_whitespace() => {
                    self.bump();
                }
                Some(b'/') if self.s.get(self.at + 1) == Some(&b'*') => {
                    self.at += 2;
                    while self.peek().is_some()
                        && !(self.peek() == Some(b'*') && self.s.get(self.at + 1) == Some(&b'/'))
                    {
                        self.bump();
                    }
                    self.at = (self.at + 2).min(self.s.len());
                }
                _ => return,
            }
        }
    }

    fn punct(&mut self, c: u8) -> Result<(), StepError> {
        self.skip();
        match self.peek() {
            Some(x) if x == c => {
                self.bump();
                Ok(())
            }
            Some(x) => Err(self.fail(format!("expected `{}`, found `{}`", c as char, x as char))),
            None => Err(self.fail(format!("the file ends where `{}` is expected", c as char))),
        }
    }

    /// A keyword: letters, digits, `_` and `-` (for the section names), optionally after `!`.
    fn word(&mut self) -> String {
        let start = self.at;
        if self.peek() == Some(b'!') {
            self.at += 1;
        }
        while let Some(c) = self.peek() {
            if c.is_ascii_alphanumeric() || c == b'_' || c == b'-' {
                self.at += 1;
            } else {
                break;
            }
        }
        String::from_utf8_lossy(&self.s[start..self.at]).to_ascii_uppercase()
    }

    fn peek_keyword(&self, k: &str) -> bool {
        let end = self.at + k.len();
        end <= self.s.len()
            && self.s[self.at..end].eq_ignore_ascii_case(k.as_bytes())
            && !self.s.get(end).is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_' || *c == b'-')
    }

    fn keyword_exact(&mut self, k: &str) -> Result<(), StepError> {
        self.skip();
        if self.peek().is_none() {
            return Err(self.fail(format!("the file ends where `{k}` is expected")));
        }
        let w = self.word();
        if w == k {
            Ok(())
        } else if w.is_empty() {
            Err(self.fail(format!("expected `{k}`, found `{}`", self.peek().map(|c| c as char).unwrap_or(' '))))
        } else {
            Err(self.fail(format!("expected `{k}`, found `{w}`")))
        }
    }

    /// `#id = record;` or `#id = (record record …);`.
    fn instance(&mut self) -> Result<Instance, StepError> {
        let line = self.line;
        self.id = None;
        match self.peek() {
            Some(b'#') => {
                self.bump();
            }
            Some(c) => return Err(self.fail(format!("expected an instance `#id = …;`, found `{}`", c as char))),
            None => return Err(self.fail("the file ends inside the data section (no ENDSEC)")),
        }
        let id = self.unsigned()?;
        self.id = Some(id);
        self.punct(b'=')?;
        self.skip();
        let records = if self.peek() == Some(b'(') {
            self.bump();
            let mut parts = Vec::new();
            loop {
                self.skip();
                if self.peek() == Some(b')') {
                    self.bump();
                    break;
                }
                parts.push(self.record()?);
            }
            if parts.is_empty() {
                return Err(self.fail("a complex instance with no record"));
            }
            parts
        } else {
            vec![self.record()?]
        };
        self.punct(b';')?;
        Ok(Instance { id, line, records })
    }

    fn unsigned(&mut self) -> Result<u64, StepError> {
        let start = self.at;
        while self.peek().is_some_and(|c| c.is_ascii_digit()) {
            self.at += 1;
        }
        std::str::from_utf8(&self.s[start..self.at])
            .ok()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| self.fail("an instance name `#` must be followed by a number"))
    }

    /// `NAME(params)`.
    fn record(&mut self) -> Result<Record, StepError> {
        self.skip();
        let name = self.word();
        if name.is_empty() || !name.trim_start_matches('!').starts_with(|c: char| c.is_ascii_alphabetic()) {
            let found = self.peek().map(|c| format!("`{}`", c as char)).unwrap_or_else(|| "the end of the file".into());
            return Err(self.fail(format!("expected an entity name, found {found}")));
        }
        self.skip();
        let params = self.params(0)?;
        Ok(Record { name, params })
    }

    /// `( value, value, … )`.
    fn params(&mut self, depth: usize) -> Result<Vec<Value>, StepError> {
        if depth >= MAX_NESTING {
            return Err(self.fail(format!("parameter lists nested deeper than {MAX_NESTING}")));
        }
        self.punct(b'(')?;
        let mut out = Vec::new();
        self.skip();
        if self.peek() == Some(b')') {
            self.bump();
            return Ok(out);
        }
        loop {
            out.push(self.value(depth)?);
            self.skip();
            match self.bump() {
                Some(b',') => continue,
                Some(b')') => return Ok(out),
                Some(c) => {
                    return Err(self.fail(format!("expected `,` or `)` in a parameter list, found `{}`", c as char)))
                }
                None => return Err(self.fail("the file ends inside a parameter list")),
            }
        }
    }

    fn value(&mut self, depth: usize) -> Result<Value, StepError> {
        self.skip();
        let Some(c) = self.peek() else { return Err(self.fail("the file ends where a parameter is expected")) };
        match c {
            b'$' => {
                self.bump();
                Ok(Value::Unset)
            }
            b'*' => {
                self.bump();
                Ok(Value::Derived)
            }
            b'#' => {
                self.bump();
                Ok(Value::Ref(self.unsigned()?))
            }
            b'\'' => Ok(Value::Str(self.string()?)),
            b'"' => {
                self.bump();
                let start = self.at;
                while self.peek().is_some_and(|c| c != b'"') {
                    self.bump();
                }
                let hex = String::from_utf8_lossy(&self.s[start..self.at]).into_owned();
                self.punct(b'"')?;
                Ok(Value::Binary(hex))
            }
            b'.' => {
                self.bump();
                let w = self.word();
                if self.bump() != Some(b'.') || w.is_empty() {
                    return Err(self.fail("an enumeration must be a name between dots, as `.T.`"));
                }
                Ok(Value::Enum(w))
            }
            b'(' => Ok(Value::List(self.params(depth + 1)?)),
            b'+' | b'-' | b'0'..=b'9' => self.number(),
            c if c.is_ascii_alphabetic() || c == b'!' => {
                let name = self.word();
                self.skip();
                let inner = self.params(depth + 1)?;
                let [v]: [Value; 1] = inner
                    .try_into()
                    .map_err(|_| self.fail(format!("the typed parameter {name}(…) must hold exactly one value")))?;
                Ok(Value::Typed(name, Box::new(v)))
            }
            c => Err(self.fail(format!("`{}` cannot begin a parameter", c as char))),
        }
    }

    fn number(&mut self) -> Result<Value, StepError> {
        let start = self.at;
        if matches!(self.peek(), Some(b'+' | b'-')) {
            self.at += 1;
        }
        let mut real = false;
        while let Some(c) = self.peek() {
            match c {
                b'0'..=b'9' => {}
                b'.' => real = true,
                b'E' | b'e' => {
                    real = true;
                    if matches!(self.s.get(self.at + 1), Some(b'+' | b'-')) {
                        self.at += 1;
                    }
                }
                _ => break,
            }
            self.at += 1;
        }
        let t = std::str::from_utf8(&self.s[start..self.at]).unwrap_or("");
        let bad = || self.fail(format!("`{t}` is not a number"));
        if real {
            // Part 21 allows `1.` and `1.E3`.
            let v: f64 =
                t.parse().or_else(|_| t.replace(".E", ".0E").replace(".e", ".0e").parse()).map_err(|_| bad())?;
            if !v.is_finite() {
                return Err(self.fail(format!("`{t}` overflows a double")));
            }
            Ok(Value::Real(v))
        } else {
            t.parse().map(Value::Int).map_err(|_| bad())
        }
    }

    /// `'…'` with `''` for an apostrophe and the escapes `\\`, `\S\c`, `\X\hh`, `\X2\…\X0\`,
    /// `\X4\…\X0\` decoded; `\P…\` (code page) ignored.
    fn string(&mut self) -> Result<String, StepError> {
        let line = self.line;
        self.bump();
        let mut raw = Vec::new();
        loop {
            match self.bump() {
                Some(b'\'') if self.peek() == Some(b'\'') => {
                    self.bump();
                    raw.push(b'\'');
                }
                Some(b'\'') => break,
                Some(b'\n' | b'\r') => {}
                Some(c) => raw.push(c),
                None => return Err(StepError::at(line, self.id, "a string is not closed (no final `'`)")),
            }
        }
        decode_escapes(&raw).ok_or_else(|| StepError::at(line, self.id, "a string has a malformed `\\` escape"))
    }
}

/// Decode the Part 21 string escapes of `raw`.
fn decode_escapes(raw: &[u8]) -> Option<String> {
    let hex = |b: &[u8]| u32::from_str_radix(std::str::from_utf8(b).ok()?, 16).ok();
    let mut out = String::new();
    let mut k = 0;
    while k < raw.len() {
        if raw[k] != b'\\' {
            out.push(raw[k] as char);
            k += 1;
            continue;
        }
        let rest = &raw[k..];
        if rest.starts_with(b"\\\\") {
            out.push('\\');
            k += 2;
        } else if rest.starts_with(b"\\S\\") && rest.len() > 3 {
            out.push(char::from_u32(rest[3] as u32 + 128)?);
            k += 4;
        } else if rest.starts_with(b"\\X\\") && rest.len() >= 5 {
            out.push(char::from_u32(hex(&rest[3..5])?)?);
            k += 5;
        } else if rest.starts_with(b"\\X2\\") || rest.starts_with(b"\\X4\\") {
            let width = if rest[2] == b'2' { 4 } else { 8 };
            let end = rest.windows(4).position(|w| w == b"\\X0\\")?;
            let body = &rest[4..end];
            if !body.len().is_multiple_of(width) {
                return None;
            }
            for ch in body.chunks(width) {
                out.push(char::from_u32(hex(ch)?)?);
            }
            k += end + 4;
        } else if rest.starts_with(b"\\P") && rest.len() >= 4 && rest[3] == b'\\' {
            k += 4;
        } else {
            return None;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(data: &str) -> String {
        format!("ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\n{data}\nENDSEC;\nEND-ISO-10303-21;\n")
    }

    #[test]
    fn simple_and_complex_instances_with_every_kind_of_parameter() {
        let ex = parse(&file(
            "/* a comment */ #1=CARTESIAN_POINT('it''s',(0.,1.5E0,-2));\n#2=(LENGTH_UNIT()NAMED_UNIT(*)SI_UNIT(.MILLI.,.METRE.));\n#3=UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-05),#2,'d',$);\n#4=X(\"0FF\",#99,());",
        ))
        .unwrap();
        assert_eq!(ex.schemas(), ["AUTOMOTIVE_DESIGN"]);
        let p = ex.get(1).unwrap();
        assert_eq!(p.line, 6);
        assert_eq!(
            p.records[0].params,
            [Value::Str("it's".into()), Value::List(vec![Value::Real(0.0), Value::Real(1.5), Value::Int(-2)])]
        );
        let u = ex.get(2).unwrap();
        assert_eq!(u.type_name(), "LENGTH_UNIT+NAMED_UNIT+SI_UNIT");
        assert_eq!(u.record("NAMED_UNIT").unwrap().params, [Value::Derived]);
        assert_eq!(u.record("SI_UNIT").unwrap().params, [Value::Enum("MILLI".into()), Value::Enum("METRE".into())]);
        let m = &ex.get(3).unwrap().records[0].params;
        assert_eq!(m[0], Value::Typed("LENGTH_MEASURE".into(), Box::new(Value::Real(1e-5))));
        assert_eq!(m[3], Value::Unset);
        // A forward or dangling reference is the mapping's business, not the parser's.
        assert_eq!(
            ex.get(4).unwrap().records[0].params,
            [Value::Binary("0FF".into()), Value::Ref(99), Value::List(vec![])]
        );
    }

    #[test]
    fn string_escapes() {
        assert_eq!(decode_escapes(br"a\X\E9b").unwrap(), "a\u{e9}b");
        assert_eq!(decode_escapes(br"\X2\03B103B2\X0\").unwrap(), "\u{3b1}\u{3b2}");
        assert_eq!(decode_escapes(br"\S\A").unwrap(), "\u{c1}");
        assert_eq!(decode_escapes(br"x\\y").unwrap(), "x\\y");
        assert!(decode_escapes(br"\Q").is_none());
    }

    #[test]
    fn faults_name_the_line_and_the_instance() {
        let e = parse(&file("#1=LINE('',#2,#3);\n#2=CARTESIAN_POINT('',(0.,0.,0.)\n#3=X();")).unwrap_err();
        // Found where #3 begins, inside #2.
        assert_eq!((e.line, e.id), (8, Some(2)), "{e}");
        let e = parse(&file("#1=A(1);\n#1=B(2);")).unwrap_err();
        assert!(e.message.contains("twice") && e.line == 7, "{e}");
        let e = parse(&file("#1=A(1.0.0);")).unwrap_err();
        assert!(e.message.contains("not a number"), "{e}");
        let deep = format!("#1=A({}1{});", "(".repeat(100), ")".repeat(100));
        assert!(parse(&file(&deep)).unwrap_err().message.contains("nested deeper"));
        let e = parse("ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('X'));\nENDSEC;\nDATA;\n#1=A('open);\n").unwrap_err();
        assert!(e.message.contains("not closed"), "{e}");
        let e = parse("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=A(1);\n").unwrap_err();
        assert!(e.message.contains("no ENDSEC"), "{e}");
        assert!(parse("solid x\nfacet").unwrap_err().message.contains("ISO-10303-21"));
    }
}
