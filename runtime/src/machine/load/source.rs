//! Source positions for values read from a states file.
//!
//! RON reports where a *syntax* error is, but a value that parses and is
//! wrong (an unknown state name, a halflife of 0) is only found after
//! deserialising, when the text is gone. [`Spanned`] keeps the byte offset
//! of the token a value came from, so that such errors can still say
//! `FILE:LINE:COLUMN`.
//!
//! How: before deserialising, [`with_scanner`] lexes the source into the
//! string and number tokens it holds (comments skipped). Serde visits a
//! document in order, so each [`Spanned`] value claims the first unclaimed
//! token at or after the previous claim that holds the same value.
//!
//! ```text
//!   states: { "walk": (clip: "walk", speed: 1.0) }
//!             ^tok 0         ^tok 1         ^tok 2
//!   Spanned("walk") -> tok 0, Spanned("walk") -> tok 1, Spanned(1.0) -> tok 2
//! ```
//!
//! A value that no token matches (a default) has no offset.

use serde::{Deserialize, Deserializer};
use std::cell::RefCell;

/// A value read from a source file, with the byte offset of its token.
#[derive(Debug, Clone, PartialEq)]
pub struct Spanned<T> {
    /// The value.
    pub value: T,
    /// The byte offset of the token it was read from, if known.
    pub offset: Option<usize>,
}

impl<T> Spanned<T> {
    /// A value with no source position (a default or a value built in code).
    pub fn bare(value: T) -> Spanned<T> {
        Spanned {
            value,
            offset: None,
        }
    }
}

impl<T: Default> Default for Spanned<T> {
    fn default() -> Self {
        Spanned::bare(T::default())
    }
}

/// A token of the source that a [`Spanned`] value can claim.
#[derive(Debug, Clone, PartialEq)]
pub enum Token {
    /// A string literal's unescaped content.
    Str(String),
    /// A number literal's value.
    Num(f64),
}

/// The tokens of one source and the claim cursor.
struct Scanner {
    tokens: Vec<(Token, usize)>,
    next: usize,
}

thread_local! {
    static SCANNER: RefCell<Option<Scanner>> = const { RefCell::new(None) };
}

/// Runs `f` (a deserialisation of `source`) with span tracking switched on.
pub fn with_scanner<R>(source: &str, f: impl FnOnce() -> R) -> R {
    let scanner = Scanner {
        tokens: lex(source),
        next: 0,
    };
    SCANNER.with(|s| *s.borrow_mut() = Some(scanner));
    let result = f();
    SCANNER.with(|s| *s.borrow_mut() = None);
    result
}

/// Claims the next token that `value` was read from, returning its offset.
fn claim<T: Claim + ?Sized>(value: &T) -> Option<usize> {
    SCANNER.with(|s| {
        let mut guard = s.borrow_mut();
        let scanner = guard.as_mut()?;
        let found = scanner.tokens[scanner.next..]
            .iter()
            .position(|(t, _)| value.matches(t))?;
        let index = scanner.next + found;
        scanner.next = index + 1;
        Some(scanner.tokens[index].1)
    })
}

/// Values that can find their own token in the source.
pub trait Claim {
    /// Whether this value could have been read from `token`.
    fn matches(&self, token: &Token) -> bool;
}

impl Claim for String {
    fn matches(&self, token: &Token) -> bool {
        matches!(token, Token::Str(s) if s == self)
    }
}

/// Numbers match a token whose value, read as their own type, is equal:
/// `-0.3` read as f32 is not the f64 `-0.3`.
macro_rules! claim_number {
    ($($t:ty),*) => {$(
        impl Claim for $t {
            fn matches(&self, token: &Token) -> bool {
                matches!(token, Token::Num(v) if (*v as $t) == *self)
            }
        }
    )*};
}
claim_number!(f32, f64, u32, u64, i32, usize);

impl<'de, T: Deserialize<'de> + Claim> Deserialize<'de> for Spanned<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = T::deserialize(deserializer)?;
        let offset = claim(&value);
        Ok(Spanned { value, offset })
    }
}

/// Line and column (both from 1, columns in characters) of a byte offset.
#[must_use]
pub fn line_column(source: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(source.len());
    let before = &source[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = source[line_start..offset].chars().count() + 1;
    (line, column)
}

/// Splits RON source into string and number tokens with their offsets,
/// skipping comments, identifiers and punctuation.
fn lex(source: &str) -> Vec<(Token, usize)> {
    let bytes = source.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
            i = source[i..].find('\n').map_or(bytes.len(), |n| i + n);
        } else if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
            i = skip_block_comment(bytes, i);
        } else if c == b'"' {
            let (text, end) = lex_string(source, i + 1);
            tokens.push((Token::Str(text), i));
            i = end;
        } else if c == b'r'
            && matches!(bytes.get(i + 1), Some(b'"' | b'#'))
            && !ident_before(bytes, i)
        {
            let (text, end) = lex_raw_string(source, i + 1);
            tokens.push((Token::Str(text), i));
            i = end;
        } else if (c.is_ascii_digit()
            || ((c == b'-' || c == b'+') && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)))
            && !ident_before(bytes, i)
        {
            let end = number_end(bytes, i);
            if let Ok(v) = source[i..end].replace('_', "").parse::<f64>() {
                tokens.push((Token::Num(v), i));
            }
            i = end;
        } else if c.is_ascii_alphabetic() || c == b'_' {
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
        } else {
            i += 1;
        }
    }
    tokens
}

/// Whether the byte before `i` continues an identifier.
fn ident_before(bytes: &[u8], i: usize) -> bool {
    i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_')
}

/// The offset after a (nested) block comment starting at `start`.
fn skip_block_comment(bytes: &[u8], start: usize) -> usize {
    let mut depth = 0;
    let mut i = start;
    while i + 1 < bytes.len() {
        if bytes[i] == b'/' && bytes[i + 1] == b'*' {
            depth += 1;
            i += 2;
        } else if bytes[i] == b'*' && bytes[i + 1] == b'/' {
            depth -= 1;
            i += 2;
            if depth == 0 {
                return i;
            }
        } else {
            i += 1;
        }
    }
    bytes.len()
}

/// The end of a number literal: digits, `.`, `_`, exponent.
fn number_end(bytes: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < bytes.len() {
        let c = bytes[i];
        let exponent_sign = (c == b'-' || c == b'+') && matches!(bytes[i - 1], b'e' | b'E');
        if c.is_ascii_digit() || c == b'.' || c == b'_' || c == b'e' || c == b'E' || exponent_sign {
            i += 1;
        } else {
            break;
        }
    }
    i
}

/// Reads a quoted string's content from just after its opening quote.
fn lex_string(source: &str, start: usize) -> (String, usize) {
    let mut text = String::new();
    let mut chars = source[start..].char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' => return (text, start + i + 1),
            '\\' => match chars.next() {
                Some((_, 'n')) => text.push('\n'),
                Some((_, 't')) => text.push('\t'),
                Some((_, 'r')) => text.push('\r'),
                Some((_, '0')) => text.push('\0'),
                Some((_, 'u')) => {
                    let rest: String = chars
                        .by_ref()
                        .map(|(_, c)| c)
                        .skip_while(|&c| c == '{')
                        .take_while(|&c| c != '}')
                        .collect();
                    if let Some(ch) = u32::from_str_radix(&rest, 16).ok().and_then(char::from_u32) {
                        text.push(ch);
                    }
                }
                Some((_, other)) => text.push(other),
                None => break,
            },
            other => text.push(other),
        }
    }
    (text, source.len())
}

/// Reads a raw string (`r"…"`, `r#"…"#`) from just after the `r`.
fn lex_raw_string(source: &str, start: usize) -> (String, usize) {
    let hashes = source[start..].bytes().take_while(|&b| b == b'#').count();
    let open = start + hashes + 1;
    let close: String = std::iter::once('"')
        .chain("#".repeat(hashes).chars())
        .collect();
    match source.get(open..).and_then(|rest| rest.find(&close)) {
        Some(n) => (source[open..open + n].to_string(), open + n + close.len()),
        None => (String::new(), source.len()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct Doc {
        a: Spanned<String>,
        b: Vec<Spanned<f32>>,
        c: Spanned<String>,
    }

    #[test]
    fn spans_point_at_the_tokens_in_document_order() {
        let src = "(\n  // \"x\" 3\n  a: \"x\",\n  b: [1.5, -2, 3e1],\n  /* \"x\" */ c: \"x\",\n)";
        let doc: Doc = with_scanner(src, || ron::from_str(src)).unwrap();
        assert_eq!(line_column(src, doc.a.offset.unwrap()), (3, 6));
        let cols: Vec<_> = doc
            .b
            .iter()
            .map(|s| line_column(src, s.offset.unwrap()))
            .collect();
        assert_eq!(cols, vec![(4, 7), (4, 12), (4, 16)]);
        assert_eq!(doc.b[1].value, -2.0);
        assert_eq!(line_column(src, doc.c.offset.unwrap()), (5, 16));
    }

    #[test]
    fn without_a_scanner_values_have_no_offset() {
        let doc: Doc = ron::from_str("(a: \"x\", b: [], c: \"y\")").unwrap();
        assert_eq!(doc.a.offset, None);
    }

    #[test]
    fn escapes_and_raw_strings_unescape() {
        let toks = lex(r##"("a\"b", r#"c"d"#, 1_000.5)"##);
        let values: Vec<_> = toks.into_iter().map(|(t, _)| t).collect();
        assert_eq!(
            values,
            vec![
                Token::Str("a\"b".into()),
                Token::Str("c\"d".into()),
                Token::Num(1000.5)
            ]
        );
    }
}
