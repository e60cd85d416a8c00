//! Byte-level helpers shared by the text readers (OBJ, OFF, ascii PLY,
//! ascii STL): a line cursor that counts lines, whitespace tokenizing, and
//! fast exact number parsing.
//!
//! Floats: a decimal with at most 19 significant digits whose value fits the
//! Clinger fast path (mantissa below 2^53, power of ten within ±22) is
//! computed as one exact multiplication or division, which is correctly
//! rounded; every other spelling (long mantissas, large exponents, `inf`,
//! `nan`) goes to `str::parse::<f64>`, so the result is always the
//! correctly rounded value of the text.

/// Lines of a byte buffer with their 1-based numbers; `\r\n` and `\n` both
/// end a line (the `\r` is left in the line and treated as whitespace).
pub(crate) struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    /// Number of the line last returned (1-based), 0 before the first.
    pub line: u64,
}

impl<'a> Lines<'a> {
    /// Lines of `data` starting at byte `pos`, the first being line `line + 1`.
    pub fn new(data: &'a [u8], pos: usize, line: u64) -> Self {
        Lines { data, pos, line }
    }

    /// Bytes not yet returned.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// The next line (without its `\n`), or `None` at the end of the data.
    #[inline]
    pub fn next_line(&mut self) -> Option<&'a [u8]> {
        if self.pos >= self.data.len() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let (line, adv) = match memchr::memchr(b'\n', rest) {
            Some(i) => (&rest[..i], i + 1),
            None => (rest, rest.len()),
        };
        self.pos += adv;
        self.line += 1;
        Some(line)
    }
}

/// ASCII whitespace as text mesh formats understand it (space, tab, CR, VT, FF).
#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// Whitespace-separated tokens of one line.
pub(crate) struct Tokens<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Tokens<'a> {
    /// Tokens of `line`.
    #[inline]
    pub fn new(line: &'a [u8]) -> Self {
        Tokens { s: line, i: 0 }
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];
    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let s = self.s;
        let mut i = self.i;
        while i < s.len() && is_space(s[i]) {
            i += 1;
        }
        if i >= s.len() {
            self.i = i;
            return None;
        }
        let start = i;
        while i < s.len() && !is_space(s[i]) {
            i += 1;
        }
        self.i = i;
        Some(&s[start..i])
    }
}

/// Cuts a line at the first `#` (comment).
#[inline]
pub(crate) fn strip_comment(line: &[u8]) -> &[u8] {
    match memchr::memchr(b'#', line) {
        Some(i) => &line[..i],
        None => line,
    }
}

/// True when the line has only whitespace.
#[inline]
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|&b| is_space(b))
}

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Parses a decimal float (also `inf`, `nan`, exponents); `None` when the
/// token is not a number. The result is correctly rounded.
#[inline]
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    let mut i = 0;
    let n = tok.len();
    let neg = match tok.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mant: u64 = 0;
    let mut digits = 0usize;
    let mut exp: i64 = 0;
    let mut ok = true;
    while i < n && tok[i].is_ascii_digit() {
        if mant < 1_000_000_000_000_000_000 {
            mant = mant * 10 + u64::from(tok[i] - b'0');
        } else {
            ok = false;
        }
        digits += 1;
        i += 1;
    }
    if i < n && tok[i] == b'.' {
        i += 1;
        while i < n && tok[i].is_ascii_digit() {
            if mant < 1_000_000_000_000_000_000 {
                mant = mant * 10 + u64::from(tok[i] - b'0');
                exp -= 1;
            } else {
                ok = false;
            }
            digits += 1;
            i += 1;
        }
    }
    if digits == 0 {
        return slow_f64(tok);
    }
    if i < n && (tok[i] == b'e' || tok[i] == b'E') {
        i += 1;
        let eneg = match tok.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i64 = 0;
        while i < n && tok[i].is_ascii_digit() {
            if e < 100_000 {
                e = e * 10 + i64::from(tok[i] - b'0');
            }
            i += 1;
        }
        if i == start {
            return None;
        }
        exp += if eneg { -e } else { e };
    }
    if i != n {
        return None;
    }
    if ok && mant < (1u64 << 53) && (-22..=22).contains(&exp) {
        let m = mant as f64;
        let v = if exp >= 0 {
            m * POW10[exp as usize]
        } else {
            m / POW10[(-exp) as usize]
        };
        return Some(if neg { -v } else { v });
    }
    slow_f64(tok)
}

#[cold]
fn slow_f64(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// Parses a decimal integer with optional sign; `None` when not an integer
/// or beyond ±2^62.
#[inline]
pub(crate) fn parse_i64(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first()? {
        b'-' => (true, &tok[1..]),
        b'+' => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for &b in digits {
        if !b.is_ascii_digit() {
            return None;
        }
        if v > (1i64 << 58) {
            return None;
        }
        v = v * 10 + i64::from(b - b'0');
    }
    Some(if neg { -v } else { v })
}

/// Shows a token in an error message (lossy, at most 40 characters).
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(&tok[..tok.len().min(40)]).into_owned();
    if tok.len() > 40 { format!("{s}...") } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_match_std_exactly() {
        let cases = [
            "0",
            "-0",
            "1",
            "1.5",
            "-2.25e-3",
            "3.14159265358979",
            "1e22",
            "1e23",
            "123456789012345678901234",
            "0.1",
            "0.30000000000000004",
            "2.2250738585072014e-308",
            "4.9e-324",
            "1.7976931348623157e308",
            "+7.",
            ".5",
            "-.5e+2",
            "0.000000000000000000000000000001",
            "9007199254740993",
            "1E5",
        ];
        for c in cases {
            let want: f64 = c.parse().unwrap();
            let got = parse_f64(c.as_bytes()).unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "{c}");
        }
        assert!(parse_f64(b"nan").unwrap().is_nan());
        assert!(parse_f64(b"inf").unwrap().is_infinite());
        for bad in ["", "-", "1e", "1.2.3", "abc", "1x", "e5", "."] {
            assert!(parse_f64(bad.as_bytes()).is_none(), "{bad}");
        }
    }

    #[test]
    fn integers() {
        assert_eq!(parse_i64(b"-12"), Some(-12));
        assert_eq!(parse_i64(b"+7"), Some(7));
        assert_eq!(parse_i64(b"1/2"), None);
        assert_eq!(parse_i64(b"-"), None);
        assert_eq!(parse_i64(b"99999999999999999999999"), None);
    }

    #[test]
    fn lines_and_tokens() {
        let mut l = Lines::new(b"a b\r\n\n c\t d", 0, 0);
        let first: Vec<_> = Tokens::new(l.next_line().unwrap()).collect();
        assert_eq!(first, vec![&b"a"[..], &b"b"[..]]);
        assert_eq!(Tokens::new(l.next_line().unwrap()).count(), 0);
        assert_eq!(Tokens::new(l.next_line().unwrap()).count(), 2);
        assert_eq!(l.line, 3);
        assert!(l.next_line().is_none());
    }
}
