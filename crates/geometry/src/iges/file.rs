//! The IGES file layout: fixed 80-column records in Start, Global, Directory, Parameter and
//! Terminate sections; the global section's delimiters, units and tolerance; directory entries;
//! and the free-format parameter lists (integers, reals with E or D exponents, Hollerith strings,
//! defaulted values). Every error names the file line.

use super::IgesError;

/// One parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum Param {
    /// Omitted (two delimiters in a row): the default.
    Empty,
    /// An integer.
    Int(i64),
    /// A real.
    Real(f64),
    /// A Hollerith string.
    Text(String),
}

/// A parameter with the file line it was read from.
#[derive(Clone, Debug)]
pub struct Located {
    pub value: Param,
    pub line: usize,
}

/// A directory entry (two records).
#[derive(Clone, Debug)]
pub struct Directory {
    /// Entity type number.
    pub kind: i64,
    /// First parameter record (sequence number).
    pub pd_start: usize,
    /// Number of parameter records.
    pub pd_count: usize,
    /// Pointer to a transformation matrix entity (0: none).
    pub transform: i64,
    /// Form number.
    #[allow(dead_code)]
    pub form: i64,
    /// Sequence number of the first record (the "DE pointer" other entities use).
    pub de: usize,
    /// File line of the first record.
    pub line: usize,
}

/// The global section values sourcegrid uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Global {
    /// Model space scale (parameter 13).
    pub scale: f64,
    /// Units flag (parameter 14): 1 inch, 2 mm, 6 m, …
    pub units_flag: i64,
    /// Units name (parameter 15).
    pub units: String,
    /// Minimum user-intended resolution (parameter 19).
    pub resolution: Option<f64>,
    /// Approximate maximum coordinate (parameter 20).
    pub max_coordinate: Option<f64>,
}

/// A parsed file: global values, directory, and the parameter section lines.
pub struct IgesFile {
    pub global: Global,
    pub directory: Vec<Directory>,
    /// Parameter records: (file line, the 64 data columns).
    pub params: Vec<(usize, String)>,
    pub delimiter: char,
    pub terminator: char,
}

/// Largest number of records accepted (a bound on memory before anything else is allocated).
pub const MAX_RECORDS: usize = 20_000_000;

fn section_of(line: &str) -> Option<char> {
    line.chars().nth(72)
}

impl IgesFile {
    /// Split `text` into sections and parse the global section and the directory.
    pub fn parse(text: &str) -> Result<IgesFile, IgesError> {
        let mut global_text = String::new();
        let mut global_line = 0;
        let mut d_lines: Vec<(usize, String)> = Vec::new();
        let mut params = Vec::new();
        let mut seen_t = false;
        for (k, raw) in text.lines().enumerate() {
            let n = k + 1;
            if n > MAX_RECORDS {
                return Err(IgesError::at(n, format!("more than {MAX_RECORDS} records; refusing the file")));
            }
            let line = raw.trim_end_matches(['\r', '\n']);
            if line.trim().is_empty() {
                continue;
            }
            if !line.is_ascii() {
                return Err(IgesError::at(n, "non-ASCII characters; IGES records are 80 ASCII columns"));
            }
            if line.len() < 73 {
                return Err(IgesError::at(
                    n,
                    format!("record is {} columns long; an IGES record has the section letter in column 73 (is this an IGES file, or a compressed/free-format one?)", line.len()),
                ));
            }
            match section_of(line) {
                Some('S') => {}
                Some('G') => {
                    if global_text.is_empty() {
                        global_line = n;
                    }
                    global_text.push_str(&line[..72]);
                }
                Some('D') => d_lines.push((n, line[..72].to_string())),
                Some('P') => params.push((n, line[..64.min(line.len())].to_string())),
                Some('T') => seen_t = true,
                Some('C') | Some('B') => {
                    return Err(IgesError::at(
                        n,
                        "compressed or binary IGES is not supported; export fixed-format ASCII IGES",
                    ));
                }
                other => {
                    return Err(IgesError::at(
                        n,
                        format!(
                            "column 73 holds {:?}; expected a section letter S, G, D, P or T",
                            other.unwrap_or(' ')
                        ),
                    ));
                }
            }
        }
        if global_text.is_empty() {
            return Err(IgesError::at(0, "no global (G) section: not an IGES file"));
        }
        if !seen_t {
            let last = text.lines().count();
            return Err(IgesError::at(last, "no terminate (T) record: the file is truncated"));
        }
        let (global, delimiter, terminator) = parse_global(&global_text, global_line)?;
        if !d_lines.len().is_multiple_of(2) {
            return Err(IgesError::at(
                d_lines.last().map_or(0, |l| l.0),
                "odd number of directory records: the last entry is cut off",
            ));
        }
        let mut directory = Vec::with_capacity(d_lines.len() / 2);
        for pair in d_lines.chunks(2) {
            let mut d = parse_directory(&pair[0], &pair[1])?;
            d.de = 2 * directory.len() + 1;
            directory.push(d);
        }
        Ok(IgesFile { global, directory, params, delimiter, terminator })
    }

    /// The directory entry with DE pointer `de`.
    pub fn entry(&self, de: i64) -> Option<&Directory> {
        if de <= 0 || de % 2 == 0 {
            return None;
        }
        self.directory.get((de as usize - 1) / 2)
    }

    /// The parameters of `d`, without the leading entity type.
    pub fn parameters(&self, d: &Directory) -> Result<Vec<Located>, IgesError> {
        // Parameter records are numbered from 1 in order.
        let start = d.pd_start;
        if start == 0 || start > self.params.len() {
            return Err(IgesError::at(
                d.line,
                format!(
                    "entity {} at DE {}: parameter pointer {} is outside the parameter section ({} records)",
                    d.kind,
                    d.de,
                    start,
                    self.params.len()
                ),
            ));
        }
        let count = d.pd_count.max(1);
        let end = (start - 1 + count).min(self.params.len());
        let mut tokens = tokenize(&self.params[start - 1..end], self.delimiter, self.terminator)?;
        let first = tokens.first().map(|t| t.value.clone());
        match first {
            Some(Param::Int(k)) if k == d.kind => {
                tokens.remove(0);
                Ok(tokens)
            }
            _ => Err(IgesError::at(
                self.params[start - 1].0,
                format!("entity {} at DE {}: its parameter record does not start with its type number", d.kind, d.de),
            )),
        }
    }
}

fn parse_global(text: &str, line: usize) -> Result<(Global, char, char), IgesError> {
    // Delimiters: parameters 1 and 2 are "1H," and "1H;" or defaulted.
    let chars: Vec<char> = text.chars().collect();
    let mut pos = 0;
    let read_delim = |default: char, pos: &mut usize, delim: char| -> Result<char, IgesError> {
        if chars.get(*pos) == Some(&'1') && chars.get(*pos + 1) == Some(&'H') {
            let c =
                *chars.get(*pos + 2).ok_or_else(|| IgesError::at(line, "global section ends inside a delimiter"))?;
            *pos += 3;
            if chars.get(*pos) == Some(&delim) || (delim == ',' && chars.get(*pos) == Some(&c)) {
                *pos += 1;
            }
            Ok(c)
        } else {
            if chars.get(*pos) == Some(&delim) {
                *pos += 1;
            }
            Ok(default)
        }
    };
    let delimiter = read_delim(',', &mut pos, ',')?;
    let terminator = read_delim(';', &mut pos, delimiter)?;
    let rest: String = chars[pos..].iter().collect();
    let toks = tokenize(&[(line, rest)], delimiter, terminator)?;
    // toks[0] is parameter 3.
    let get = |p: usize| toks.get(p - 3).map(|t| &t.value);
    let real = |p: usize| match get(p) {
        Some(Param::Real(v)) => Some(*v),
        Some(Param::Int(v)) => Some(*v as f64),
        _ => None,
    };
    let units_flag = match get(14) {
        Some(Param::Int(v)) => *v,
        _ => 1,
    };
    let units = match get(15) {
        Some(Param::Text(s)) => s.clone(),
        _ => match units_flag {
            1 => "INCH",
            2 => "MM",
            4 => "FT",
            5 => "MI",
            6 => "M",
            7 => "KM",
            8 => "MIL",
            9 => "UM",
            10 => "CM",
            11 => "UIN",
            _ => "unknown",
        }
        .to_string(),
    };
    let scale = real(13).unwrap_or(1.0);
    if !(scale.is_finite() && scale > 0.0) {
        return Err(IgesError::at(
            line,
            format!("global parameter 13 (model space scale) is {scale}; it must be positive"),
        ));
    }
    let resolution = real(19).filter(|r| r.is_finite() && *r > 0.0);
    let max_coordinate = real(20).filter(|r| r.is_finite() && *r > 0.0);
    Ok((Global { scale, units_flag, units, resolution, max_coordinate }, delimiter, terminator))
}

fn field(s: &str, k: usize) -> &str {
    let a = (8 * k).min(s.len());
    let b = (8 * k + 8).min(s.len());
    s[a..b].trim()
}

fn int_field(s: &str, k: usize, line: usize, what: &str) -> Result<i64, IgesError> {
    let f = field(s, k);
    if f.is_empty() {
        return Ok(0);
    }
    f.parse::<i64>()
        .map_err(|_| IgesError::at(line, format!("directory field {} ({what}) is `{f}`, not an integer", k + 1)))
}

fn parse_directory(a: &(usize, String), b: &(usize, String)) -> Result<Directory, IgesError> {
    let kind = int_field(&a.1, 0, a.0, "entity type")?;
    let pd = int_field(&a.1, 1, a.0, "parameter data pointer")?;
    let transform = int_field(&a.1, 6, a.0, "transformation matrix")?;
    let kind2 = int_field(&b.1, 0, b.0, "entity type")?;
    let count = int_field(&b.1, 3, b.0, "parameter line count")?;
    let form = int_field(&b.1, 4, b.0, "form number")?;
    if kind != kind2 {
        return Err(IgesError::at(
            b.0,
            format!("directory entry's two records disagree on the entity type ({kind} and {kind2})"),
        ));
    }
    if pd < 0 || count < 0 {
        return Err(IgesError::at(a.0, "negative parameter pointer or line count"));
    }
    // The sequence number of the first record, from columns 74–80 (fall back to the position).
    Ok(Directory { kind, pd_start: pd as usize, pd_count: count as usize, transform, form, de: 0, line: a.0 })
}

/// Split parameter records into values. Hollerith strings `nH…` may span records.
pub fn tokenize(records: &[(usize, String)], delim: char, term: char) -> Result<Vec<Located>, IgesError> {
    let mut chars: Vec<(char, usize)> = Vec::new();
    for (line, text) in records {
        chars.extend(text.chars().map(|c| (c, *line)));
    }
    let mut out = Vec::new();
    let mut i = 0;
    let n = chars.len();
    let mut done = false;
    while i < n && !done {
        // Skip leading blanks.
        while i < n && chars[i].0 == ' ' {
            i += 1;
        }
        if i >= n {
            break;
        }
        let line = chars[i].1;
        let start = i;
        // Hollerith?
        let mut j = i;
        while j < n && chars[j].0.is_ascii_digit() {
            j += 1;
        }
        if j > i && j < n && chars[j].0 == 'H' {
            let count: usize = chars[i..j]
                .iter()
                .map(|c| c.0)
                .collect::<String>()
                .parse()
                .map_err(|_| IgesError::at(line, "bad Hollerith count"))?;
            let s0 = j + 1;
            if count > n.saturating_sub(s0) {
                return Err(IgesError::at(
                    line,
                    format!("Hollerith string of {count} characters runs past the end of the entity's parameters"),
                ));
            }
            let s: String = chars[s0..s0 + count].iter().map(|c| c.0).collect();
            out.push(Located { value: Param::Text(s.clone()), line });
            i = s0 + count;
            while i < n && chars[i].0 == ' ' {
                i += 1;
            }
            match chars.get(i).map(|c| c.0) {
                Some(c) if c == term => done = true,
                Some(c) if c == delim => {}
                None => {}
                Some(c) => {
                    return Err(IgesError::at(
                        chars[i].1,
                        format!(
                            "Hollerith string {count}H{s} is followed by `{c}`, not a delimiter: its length is wrong"
                        ),
                    ))
                }
            }
            i += 1;
            continue;
        }
        while i < n && chars[i].0 != delim && chars[i].0 != term {
            i += 1;
        }
        let tok: String = chars[start..i].iter().map(|c| c.0).filter(|c| *c != ' ').collect();
        if i < n && chars[i].0 == term {
            done = true;
        }
        i += 1;
        out.push(Located { value: parse_number(&tok, line)?, line });
    }
    if !done {
        let line = records.last().map_or(0, |r| r.0);
        return Err(IgesError::at(line, format!("parameter list not terminated by `{term}`: the entity is cut off")));
    }
    Ok(out)
}

fn parse_number(tok: &str, line: usize) -> Result<Param, IgesError> {
    if tok.is_empty() {
        return Ok(Param::Empty);
    }
    if let Ok(v) = tok.parse::<i64>() {
        return Ok(Param::Int(v));
    }
    let t = tok.replace(['D', 'd'], "E");
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Param::Real(v)),
        Ok(_) => Err(IgesError::at(line, format!("`{tok}` is not a finite number"))),
        Err(_) => Err(IgesError::at(line, format!("`{tok}` is not a number"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_of_every_kind() {
        let recs = vec![(5, "126,1,-2.5D-1,.5,,3HA,B,1.E2;".to_string())];
        let t = tokenize(&recs, ',', ';').unwrap();
        let v: Vec<Param> = t.into_iter().map(|l| l.value).collect();
        assert_eq!(
            v,
            vec![
                Param::Int(126),
                Param::Int(1),
                Param::Real(-0.25),
                Param::Real(0.5),
                Param::Empty,
                Param::Text("A,B".into()),
                Param::Real(100.0)
            ]
        );
    }

    #[test]
    fn errors_name_the_line() {
        let recs = vec![(5, "126,1,".to_string()), (6, "2.x;".to_string())];
        let e = tokenize(&recs, ',', ';').unwrap_err();
        assert_eq!(e.line, 6);
        let e = tokenize(&[(9, "126,1,2".to_string())], ',', ';').unwrap_err();
        assert!(e.message.contains("not terminated"), "{}", e.message);
        let e = tokenize(&[(3, "1,40Habc;".to_string())], ',', ';').unwrap_err();
        assert!(e.message.contains("Hollerith"));
    }
}
