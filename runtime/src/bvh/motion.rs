//! The MOTION section: rows of numbers, scanned byte by byte.
//!
//! This is the part of a BVH file that is large, so it avoids per-value
//! allocation and string splitting. Numbers take a fast exact path (Clinger's:
//! a mantissa of at most 19 digits scaled by an exactly representable power of
//! ten gives the correctly rounded result) and fall back to the standard
//! library's parser otherwise.

use super::TextPos;

/// Powers of ten that are exact in f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A problem found in the motion rows, with its position.
pub(super) type RowError = (TextPos, String);

/// Scans the motion rows that start at byte `start` (on line `line`).
///
/// Calls `row(values)` for each non-blank line, with exactly `channels`
/// finite values, and checks that there are exactly `frames` rows. One pass
/// over the bytes: lines are split while tokens are scanned.
pub(super) fn scan_rows(
    text: &str,
    start: usize,
    mut line: usize,
    channels: usize,
    frames: usize,
    mut row: impl FnMut(&[f64]),
) -> Result<(), RowError> {
    let bytes = text.as_bytes();
    let mut values = vec![0.0f64; channels];
    let mut pos = start;
    let mut line_start = start;
    let mut frame = 0;
    loop {
        pos = skip_blanks(bytes, pos);
        if pos == bytes.len() {
            break;
        }
        if bytes[pos] == b'\n' {
            pos += 1;
            line += 1;
            line_start = pos;
            continue;
        }
        if frame == frames {
            return Err((
                column_pos(text, line_start, pos, line),
                format!(
                    "expected end of file after {frames} frames (Frames: {frames}), found another motion row"
                ),
            ));
        }
        pos = scan_row(text, line_start, pos, line, &mut values)?;
        row(&values);
        frame += 1;
    }
    if frame < frames {
        return Err((
            column_pos(text, line_start, pos, line),
            format!(
                "expected {frames} frames (Frames: {frames}), found end of file after {frame}: the file is truncated or the count is wrong"
            ),
        ));
    }
    Ok(())
}

/// The largest magnitude a number in a BVH file may have. Joint offsets and
/// translations are stored in f32: summed down the deepest chain the reader
/// allows (256 joints) and squared for distances, values up to 10⁹ stay
/// finite, where values near f32's limit (3.4e38) become infinite.
pub const MAX_MAGNITUDE: f64 = 1e9;

/// Whether a value is finite and within [`MAX_MAGNITUDE`].
pub(super) fn in_range(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_MAGNITUDE
}

/// Skips spaces, tabs and carriage returns, but not newlines.
fn skip_blanks(bytes: &[u8], mut pos: usize) -> usize {
    while pos < bytes.len() && matches!(bytes[pos], b' ' | b'\t' | b'\r' | b'\x0b' | b'\x0c') {
        pos += 1;
    }
    pos
}

/// The text position of byte `at`, on a line that starts at byte `line_start`.
fn column_pos(text: &str, line_start: usize, at: usize, line: usize) -> TextPos {
    let column = text
        .get(line_start..at)
        .map_or(at - line_start, |s| s.chars().count())
        + 1;
    TextPos { line, column }
}

/// Parses one row of `values.len()` numbers starting at byte `pos`, up to
/// the end of its line; returns where it stopped (at the newline or the end).
fn scan_row(
    text: &str,
    line_start: usize,
    mut pos: usize,
    line: usize,
    values: &mut [f64],
) -> Result<usize, RowError> {
    let bytes = text.as_bytes();
    let expected = values.len();
    let mut count = 0;
    let mut last_end = pos;
    loop {
        pos = skip_blanks(bytes, pos);
        if pos == bytes.len() || bytes[pos] == b'\n' {
            break;
        }
        let token_start = pos;
        let at = || column_pos(text, line_start, token_start, line);
        if count == expected {
            return Err((
                at(),
                format!("expected {expected} values in this motion row, found more"),
            ));
        }
        let (value, end) = parse_number_at(bytes, pos);
        pos = end;
        let whole = pos == bytes.len() || bytes[pos].is_ascii_whitespace();
        match value {
            Some(v) if whole && in_range(v) => values[count] = v,
            _ => {
                while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
                    pos += 1;
                }
                let token = &bytes[token_start..pos];
                let expected_what = if whole && value.is_some() {
                    "a finite number within ±1e9"
                } else {
                    "a number"
                };
                return Err((
                    at(),
                    format!("expected {expected_what}, found `{}`", lossy(token)),
                ));
            }
        }
        count += 1;
        last_end = pos;
    }
    if count < expected {
        return Err((
            column_pos(text, line_start, last_end, line),
            format!("expected {expected} values in this motion row, found {count}"),
        ));
    }
    Ok(pos)
}

fn lossy(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// Parses a decimal number such as `-12.5`, `.0083333` or `1.5e-05` that
/// makes up the whole token. Returns `None` for anything that is not a
/// decimal number (including `nan` and `inf`, which the standard parser
/// would accept); may return an infinite value for an overflowing exponent,
/// which the caller rejects.
pub(super) fn parse_number(token: &[u8]) -> Option<f64> {
    match parse_number_at(token, 0) {
        (Some(v), end) if end == token.len() => Some(v),
        _ => None,
    }
}

/// Parses the longest decimal number starting at `bytes[start]` and returns
/// it with the index just past it. The caller checks what follows, so that a
/// motion row is scanned in one pass.
fn parse_number_at(bytes: &[u8], start: usize) -> (Option<f64>, usize) {
    let mut i = start;
    let negative = sign(bytes, &mut i);
    let body_start = i;
    let mut mantissa: u64 = 0;
    while let Some(d) = digit(bytes, i) {
        mantissa = mantissa.wrapping_mul(10).wrapping_add(d);
        i += 1;
    }
    let integer_digits = i - body_start;
    let mut fraction_digits = 0;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let fraction_start = i;
        while let Some(d) = digit(bytes, i) {
            mantissa = mantissa.wrapping_mul(10).wrapping_add(d);
            i += 1;
        }
        fraction_digits = i - fraction_start;
    }
    if integer_digits + fraction_digits == 0 {
        return (None, i);
    }
    let mut exponent: i64 = 0;
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        i += 1;
        let exp_negative = sign(bytes, &mut i);
        let exp_start = i;
        while let Some(d) = digit(bytes, i) {
            exponent = (exponent * 10 + d as i64).min(100_000);
            i += 1;
        }
        if i == exp_start {
            return (None, i);
        }
        if exp_negative {
            exponent = -exponent;
        }
    }
    let exponent = exponent - fraction_digits as i64;
    let exact = integer_digits + fraction_digits <= 19 && mantissa < (1 << 53);
    let value = if exact && exponent.abs() <= 22 {
        let m = mantissa as f64;
        if exponent >= 0 {
            m * POW10[exponent as usize]
        } else {
            m / POW10[(-exponent) as usize]
        }
    } else {
        // Long mantissas and large exponents: the standard library's parser,
        // which is correctly rounded; the syntax was checked above.
        match std::str::from_utf8(&bytes[body_start..i]).map(str::parse::<f64>) {
            Ok(Ok(v)) => v,
            _ => return (None, i),
        }
    };
    (Some(if negative { -value } else { value }), i)
}

/// Consumes an optional `+` or `-` at `bytes[*i]`; returns whether it was `-`.
fn sign(bytes: &[u8], i: &mut usize) -> bool {
    match bytes.get(*i) {
        Some(b'-') => {
            *i += 1;
            true
        }
        Some(b'+') => {
            *i += 1;
            false
        }
        _ => false,
    }
}

/// The value of the ASCII digit at `bytes[i]`, if there is one.
fn digit(bytes: &[u8], i: usize) -> Option<u64> {
    let d = bytes.get(i)?.wrapping_sub(b'0');
    (d < 10).then_some(u64::from(d))
}

#[cfg(test)]
mod tests {
    use super::parse_number;

    #[test]
    fn numbers_parse_like_the_standard_library() {
        for s in [
            "0",
            "-0",
            "1",
            "-12.5",
            ".0083333",
            "0.016667",
            "1e-05",
            "-1.5E+3",
            "123456.789",
            "0.000000",
            "-0.000001",
            "179.195000",
            "+3",
            "12345678901234567890123",
            "1e300",
            "0.1234567890123456789012",
        ] {
            let ours = parse_number(s.as_bytes()).unwrap();
            let std: f64 = s.parse().unwrap();
            assert_eq!(ours.to_bits(), std.to_bits(), "{s}");
        }
    }

    #[test]
    fn non_numbers_are_rejected() {
        for s in [
            "", "-", ".", "nan", "inf", "1.2.3", "1e", "abc", "1,5", "0x10", "--1",
        ] {
            assert_eq!(parse_number(s.as_bytes()), None, "{s}");
        }
        assert!(parse_number(b"1e999").unwrap().is_infinite());
    }
}
