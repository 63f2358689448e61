//! Where each field's value stands in a RON text, so that every error can name
//! a line and a column.
//!
//! How it works: one pass over the text skips comments, strings (raw ones too)
//! and char literals, and keeps a stack of open brackets. A bracket opens a
//! frame; a comma moves a sequence's frame to its next index; `name:` names the
//! field of a struct's frame and records where its value starts. The frames
//! spell a path such as `moves[1].dwell_s` (struct fields joined by `.`,
//! sequence and tuple entries as `[i]`; the outermost bracket is the file's top
//! value and adds nothing). Lines and columns count from 1, columns in bytes, as
//! RON's own errors do.

/// Where each field's value starts in a RON text, by its path (`moves[1].dwell_s`).
pub(crate) struct Locator {
    /// `(path, line, col)` of every `name:` value, in text order.
    spots: Vec<(String, usize, usize)>,
}

impl Locator {
    /// Scan `text`.
    pub(crate) fn new(text: &str) -> Locator {
        let mut scanner = Scanner::new(text);
        scanner.run(None);
        Locator {
            spots: scanner.spots,
        }
    }

    /// Where the value of `path` starts; else where its nearest recorded parent
    /// starts; else the top (1, 1).
    pub(crate) fn find(&self, path: &str) -> (usize, usize) {
        let mut p = path;
        loop {
            if let Some(s) = self.spots.iter().find(|s| s.0 == p) {
                return (s.1, s.2);
            }
            match p.rfind(['.', '[']) {
                Some(k) => p = &p[..k],
                None => return (1, 1),
            }
        }
    }

    /// The path being read at `line`, `col` of `text` (where RON stopped); empty
    /// at the top level.
    pub(crate) fn path_at(text: &str, line: usize, col: usize) -> String {
        Scanner::new(text)
            .run(Some((line, col)))
            .unwrap_or_default()
    }
}

/// One open bracket: the entry of a sequence or tuple, or the field of a struct.
struct Frame {
    /// Entries passed (commas seen) in this bracket.
    index: usize,
    /// The field whose value is being read, once `name:` was seen.
    field: Option<String>,
    /// Whether a `name:` was seen in this bracket (a struct, not a sequence).
    is_struct: bool,
}

/// The path the open frames spell.
fn path_of(frames: &[Frame]) -> String {
    let mut p = String::new();
    for (k, f) in frames.iter().enumerate() {
        match &f.field {
            Some(name) => {
                if !p.is_empty() {
                    p.push('.');
                }
                p.push_str(name);
            }
            None if !f.is_struct && k > 0 => p.push_str(&format!("[{}]", f.index)),
            None => {}
        }
    }
    p
}

/// The scanner's state: a byte position with its line and column, the open
/// frames and the spots recorded so far.
struct Scanner<'t> {
    text: &'t str,
    b: &'t [u8],
    i: usize,
    line: usize,
    col: usize,
    frames: Vec<Frame>,
    spots: Vec<(String, usize, usize)>,
}

impl<'t> Scanner<'t> {
    fn new(text: &'t str) -> Scanner<'t> {
        Scanner {
            text,
            b: text.as_bytes(),
            i: 0,
            line: 1,
            col: 1,
            frames: Vec::new(),
            spots: Vec::new(),
        }
    }

    /// The byte `k` places ahead, if any.
    fn peek(&self, k: usize) -> Option<u8> {
        self.b.get(self.i + k).copied()
    }

    fn more(&self) -> bool {
        self.i < self.b.len()
    }

    /// Advance one byte, keeping line and column (only while [`Scanner::more`]).
    fn step(&mut self) {
        if self.b[self.i] == b'\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        self.i += 1;
    }

    /// Scan to the end, recording `(path, line, col)` of every `name:` value;
    /// with `stop`, return the path at that position instead.
    fn run(&mut self, stop: Option<(usize, usize)>) -> Option<String> {
        while self.more() {
            if let Some(s) = stop {
                if (self.line, self.col) >= s {
                    // At a closing bracket the field is done: name its container.
                    if matches!(self.b[self.i], b')' | b']' | b'}') {
                        if let Some(f) = self.frames.last_mut() {
                            f.field = None;
                        }
                    }
                    return Some(path_of(&self.frames));
                }
            }
            let c = self.b[self.i];
            match c {
                b'/' if self.peek(1) == Some(b'/') => self.line_comment(),
                b'/' if self.peek(1) == Some(b'*') => self.block_comment(),
                b'"' | b'\'' => self.quoted(c),
                b'(' | b'[' | b'{' => {
                    self.frames.push(Frame {
                        index: 0,
                        field: None,
                        is_struct: false,
                    });
                    self.step();
                }
                b')' | b']' | b'}' => {
                    self.frames.pop();
                    self.step();
                }
                b',' => {
                    if let Some(f) = self.frames.last_mut() {
                        f.index += 1;
                        f.field = None;
                    }
                    self.step();
                }
                c if c.is_ascii_alphabetic() || c == b'_' => self.word(),
                _ => self.step(),
            }
        }
        stop.map(|_| path_of(&self.frames))
    }

    /// `// …` to the end of the line.
    fn line_comment(&mut self) {
        while self.more() && self.b[self.i] != b'\n' {
            self.step();
        }
    }

    /// `/* … */`, nested ones included.
    fn block_comment(&mut self) {
        let mut depth = 0usize;
        while self.more() {
            if self.b[self.i] == b'/' && self.peek(1) == Some(b'*') {
                depth += 1;
                self.step();
            } else if self.b[self.i] == b'*' && self.peek(1) == Some(b'/') {
                depth -= 1;
                self.step();
                if depth == 0 {
                    self.step();
                    break;
                }
            }
            self.step();
        }
    }

    /// A string or char literal closed by `quote`, escapes skipped.
    fn quoted(&mut self, quote: u8) {
        self.step();
        while self.more() && self.b[self.i] != quote {
            if self.b[self.i] == b'\\' {
                self.step();
                if !self.more() {
                    break;
                }
            }
            self.step();
        }
        if self.more() {
            self.step();
        }
    }

    /// A word: a raw string `r"…"` / `r#"…"#`, or an identifier, which names a
    /// field when a `:` follows it (after spaces).
    fn word(&mut self) {
        let start = self.i;
        if self.b[self.i] == b'r'
            && matches!(self.peek(1), Some(b'"') | Some(b'#'))
            && self.raw_string()
        {
            return;
        }
        while self.more() && (self.b[self.i].is_ascii_alphanumeric() || self.b[self.i] == b'_') {
            self.step();
        }
        let ident = &self.text[start..self.i];
        let mut j = self.i;
        while j < self.b.len() && (self.b[j] == b' ' || self.b[j] == b'\t') {
            j += 1;
        }
        if j < self.b.len() && self.b[j] == b':' {
            while self.i <= j {
                self.step();
            }
            while self.more() && self.b[self.i].is_ascii_whitespace() {
                self.step();
            }
            if let Some(f) = self.frames.last_mut() {
                f.field = Some(ident.to_string());
                f.is_struct = true;
            }
            self.spots
                .push((path_of(&self.frames), self.line, self.col));
        }
    }

    /// At `r` followed by `"` or `#`: skip `r`, the hashes and, when a quote
    /// follows, the raw string to its closing quote and hashes (true). Without the
    /// quote (a raw identifier `r#name`), false: the caller reads on from here.
    fn raw_string(&mut self) -> bool {
        let mut hashes = 0;
        self.step();
        while self.more() && self.b[self.i] == b'#' {
            hashes += 1;
            self.step();
        }
        if !(self.more() && self.b[self.i] == b'"') {
            return false;
        }
        self.step();
        while self.more() {
            let closes = self.b[self.i] == b'"'
                && self.b[self.i + 1..]
                    .iter()
                    .take(hashes)
                    .filter(|&&h| h == b'#')
                    .count()
                    == hashes;
            if closes {
                for _ in 0..=hashes {
                    if self.more() {
                        self.step();
                    }
                }
                break;
            }
            self.step();
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "P(\n  a: 1, // c: 2\n  b: [(x: \"s: t\"), (x: r#\"q: \"#, y: 3)],\n)";

    #[test]
    fn finds_fields_and_their_parents() {
        let loc = Locator::new(TEXT);
        assert_eq!(loc.find("a"), (2, 6));
        assert_eq!(loc.find("b"), (3, 6));
        assert_eq!(loc.find("b[1].x"), (3, 24));
        assert_eq!(loc.find("b[1].y"), (3, 37));
        assert_eq!(loc.find("b[1].z"), (3, 6));
        assert_eq!(loc.find("c"), (1, 1));
    }

    #[test]
    fn names_the_path_at_a_position() {
        assert_eq!(Locator::path_at(TEXT, 3, 37), "b[1].y");
        assert_eq!(Locator::path_at(TEXT, 3, 11), "b[0].x");
        // inside a string: seen at the closing bracket after it, the entry itself
        assert_eq!(Locator::path_at(TEXT, 3, 12), "b[0]");
        assert_eq!(Locator::path_at(TEXT, 2, 6), "a");
        assert_eq!(Locator::path_at(TEXT, 1, 1), "");
    }
}
