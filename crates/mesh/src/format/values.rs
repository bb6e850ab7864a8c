//! Reading numbers out of grid files: whitespace-separated tokens with their line numbers
//! (ASCII formats) and fixed-width binary values (big- or little-endian), behind one
//! [`Values`] interface so that a format with both encodings (UGRID) has one reader. Every
//! count is checked against what is left of the file before anything is allocated for it.

/// What is wrong with a file, and on which line (text formats).
#[derive(Clone, Debug, PartialEq)]
pub struct Bad {
    /// The 1-based line, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl Bad {
    /// A defect without a line.
    pub fn new(message: impl Into<String>) -> Bad {
        Bad { line: None, message: message.into() }
    }
    /// A defect on a line.
    pub fn at(line: usize, message: impl Into<String>) -> Bad {
        Bad { line: Some(line), message: message.into() }
    }
}

/// A source of integers and reals.
pub trait Values {
    /// The next integer; `what` names it in the error.
    fn int(&mut self, what: &str) -> Result<i64, Bad>;
    /// The next real (finite).
    fn real(&mut self, what: &str) -> Result<f64, Bad>;
    /// Refuse a count of `n` items of `ints` integers and `reals` reals each when the rest of
    /// the file cannot hold them.
    fn room(&self, n: u64, ints: u64, reals: u64, what: &str) -> Result<usize, Bad>;
    /// A node index written 1-based, checked against `nodes`, returned 0-based.
    fn node(&mut self, nodes: usize, what: &str) -> Result<u32, Bad> {
        let v = self.int(what)?;
        if v < 1 || v as u64 > nodes as u64 {
            return Err(self.bad(format!("{what}: node {v} is not in 1..={nodes}")));
        }
        Ok((v - 1) as u32)
    }
    /// An error at the current place.
    fn bad(&self, message: String) -> Bad;
}

/// Whitespace-separated tokens of a text, with line numbers.
pub struct Tokens<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    /// Tokens of `text` from its start.
    pub fn new(text: &'a [u8]) -> Tokens<'a> {
        Tokens { text, pos: 0, line: 1 }
    }

    /// Tokens of `text`, a part of a file that starts on line `line`.
    pub fn starting_at(text: &'a [u8], line: usize) -> Tokens<'a> {
        Tokens { text, pos: 0, line }
    }

    /// The line of the last token read (or of the place reached).
    pub fn line(&self) -> usize {
        self.line
    }

    fn skip_space(&mut self) {
        while let Some(&c) = self.text.get(self.pos) {
            match c {
                b'\n' => self.line += 1,
                b' ' | b'\t' | b'\r' => {}
                _ => return,
            }
            self.pos += 1;
        }
    }

    /// The next token, or `None` at the end.
    pub fn next_token(&mut self) -> Option<&'a str> {
        self.skip_space();
        let start = self.pos;
        while self.pos < self.text.len() && !self.text[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        (self.pos > start).then(|| std::str::from_utf8(&self.text[start..self.pos]).unwrap_or("\u{fffd}"))
    }

    /// The bytes after the current position (a binary section body after its header line).
    pub fn rest(&self) -> &'a [u8] {
        &self.text[self.pos..]
    }

    /// Move past `n` bytes read elsewhere (a binary section body); the line count stays.
    pub fn advance(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.text.len());
    }

    /// The next token, which must exist.
    pub fn word(&mut self, what: &str) -> Result<&'a str, Bad> {
        self.next_token().ok_or_else(|| Bad::at(self.line, format!("the file ends where {what} was expected")))
    }

    /// The next token, which must be `word`.
    pub fn expect(&mut self, word: &str) -> Result<(), Bad> {
        let w = self.word(&format!("`{word}`"))?;
        if w == word {
            Ok(())
        } else {
            Err(Bad::at(self.line, format!("expected `{word}`, found `{}`", clip(w))))
        }
    }

    /// The rest of the current line (after the last token), trimmed; moves to the next line.
    pub fn rest_of_line(&mut self) -> &'a str {
        let start = self.pos;
        while self.pos < self.text.len() && self.text[self.pos] != b'\n' {
            self.pos += 1;
        }
        let s = std::str::from_utf8(&self.text[start..self.pos]).unwrap_or("").trim();
        if self.pos < self.text.len() {
            self.pos += 1;
            self.line += 1;
        }
        s
    }

    /// Skip tokens up to and including `word` (e.g. an unread section's end marker).
    pub fn skip_past(&mut self, word: &str) -> Result<(), Bad> {
        loop {
            if self.word(&format!("`{word}`"))? == word {
                return Ok(());
            }
        }
    }
}

/// At most 40 characters of a token, for messages.
pub fn clip(s: &str) -> String {
    if s.chars().count() > 40 {
        s.chars().take(40).collect::<String>() + "…"
    } else {
        s.to_string()
    }
}

impl Values for Tokens<'_> {
    fn int(&mut self, what: &str) -> Result<i64, Bad> {
        let w = self.word(what)?;
        w.parse::<i64>().map_err(|_| Bad::at(self.line, format!("{what}: `{}` is not an integer", clip(w))))
    }
    fn real(&mut self, what: &str) -> Result<f64, Bad> {
        let w = self.word(what)?;
        match w.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(Bad::at(self.line, format!("{what}: `{}` is not a finite number", clip(w)))),
        }
    }
    fn room(&self, n: u64, ints: u64, reals: u64, what: &str) -> Result<usize, Bad> {
        // Every value takes at least two bytes (a digit and a separator).
        let left = (self.text.len() - self.pos) as u64;
        match n.checked_mul((ints + reals).max(1) * 2) {
            Some(need) if need <= left + 1 => Ok(n as usize),
            _ => Err(Bad::at(self.line, format!("{what}: {n} claimed, but the rest of the file cannot hold them"))),
        }
    }
    fn bad(&self, message: String) -> Bad {
        Bad::at(self.line, message)
    }
}

/// Binary values: 4-byte integers and 8-byte reals, big- or little-endian.
pub struct Binary<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl<'a> Binary<'a> {
    /// Values of `bytes` from its start.
    pub fn new(bytes: &'a [u8], big: bool) -> Binary<'a> {
        Binary { bytes, pos: 0, big }
    }

    /// Bytes left.
    pub fn left(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn take<const N: usize>(&mut self, what: &str) -> Result<[u8; N], Bad> {
        let s = self
            .bytes
            .get(self.pos..self.pos + N)
            .ok_or_else(|| Bad::new(format!("the file ends at byte {} where {what} was expected", self.pos)))?;
        self.pos += N;
        Ok(s.try_into().expect("slice of N bytes"))
    }

    /// Bytes read so far.
    pub fn consumed(&self) -> usize {
        self.pos
    }

    /// The next 8-byte unsigned integer (a C `size_t` on 64-bit machines).
    pub fn u64(&mut self, what: &str) -> Result<u64, Bad> {
        let b = self.take::<8>(what)?;
        Ok(if self.big { u64::from_be_bytes(b) } else { u64::from_le_bytes(b) })
    }

    /// The next 4-byte integer.
    pub fn i32(&mut self, what: &str) -> Result<i32, Bad> {
        let b = self.take::<4>(what)?;
        Ok(if self.big { i32::from_be_bytes(b) } else { i32::from_le_bytes(b) })
    }
}

impl Values for Binary<'_> {
    fn int(&mut self, what: &str) -> Result<i64, Bad> {
        self.i32(what).map(i64::from)
    }
    fn real(&mut self, what: &str) -> Result<f64, Bad> {
        let b = self.take::<8>(what)?;
        let x = if self.big { f64::from_be_bytes(b) } else { f64::from_le_bytes(b) };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(Bad::new(format!("{what} at byte {}: not a finite number", self.pos - 8)))
        }
    }
    fn room(&self, n: u64, ints: u64, reals: u64, what: &str) -> Result<usize, Bad> {
        match n.checked_mul((4 * ints + 8 * reals).max(1)) {
            Some(need) if need <= self.left() as u64 => Ok(n as usize),
            _ => Err(Bad::new(format!("{what}: {n} claimed, but the rest of the file cannot hold them"))),
        }
    }
    fn bad(&self, message: String) -> Bad {
        Bad::new(format!("at byte {}: {message}", self.pos))
    }
}

/// A count read from a file: non-negative, and room for it in the rest of the file.
pub fn count(v: &mut dyn Values, ints: u64, reals: u64, what: &str) -> Result<usize, Bad> {
    let n = v.int(what)?;
    if n < 0 {
        return Err(v.bad(format!("{what}: {n} is negative")));
    }
    v.room(n as u64, ints, reals, what)
}
