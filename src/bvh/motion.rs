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
/// Calls `row(values)` for each non-blank line, with exactly
/// `channels` finite values, and checks that there are exactly `frames` rows.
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
    let mut frame = 0;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |k| pos + k);
        let line_bytes = &bytes[pos..end];
        if line_bytes.iter().any(|b| !b.is_ascii_whitespace()) {
            if frame == frames {
                let col = first_non_space(line_bytes);
                return Err((
                    column_pos(text, pos, pos + col, line),
                    format!(
                        "expected end of file after {frames} frames (Frames: {frames}), found another motion row"
                    ),
                ));
            }
            scan_row(text, pos, line_bytes, line, &mut values)?;
            row(&values);
            frame += 1;
        }
        pos = end + 1;
        line += 1;
    }
    if frame < frames {
        let last_line = line.saturating_sub(1).max(1);
        return Err((
            TextPos {
                line: last_line,
                column: 1,
            },
            format!(
                "expected {frames} frames (Frames: {frames}), found end of file after {frame}: the file is truncated or the count is wrong"
            ),
        ));
    }
    Ok(())
}

fn first_non_space(line: &[u8]) -> usize {
    line.iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0)
}

/// The text position of byte `at`, on a line that starts at byte `line_start`.
fn column_pos(text: &str, line_start: usize, at: usize, line: usize) -> TextPos {
    let column = text
        .get(line_start..at)
        .map_or(at - line_start, |s| s.chars().count())
        + 1;
    TextPos { line, column }
}

/// Parses one row of `values.len()` numbers.
fn scan_row(
    text: &str,
    line_start: usize,
    line_bytes: &[u8],
    line: usize,
    values: &mut [f64],
) -> Result<(), RowError> {
    let expected = values.len();
    let mut i = 0;
    let mut count = 0;
    loop {
        while i < line_bytes.len() && line_bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == line_bytes.len() {
            break;
        }
        let token_start = i;
        while i < line_bytes.len() && !line_bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        let at = |k: usize| column_pos(text, line_start, line_start + k, line);
        if count == expected {
            return Err((
                at(token_start),
                format!("expected {expected} values in this motion row, found more"),
            ));
        }
        let token = &line_bytes[token_start..i];
        match parse_number(token) {
            Some(v) if v.is_finite() => values[count] = v,
            Some(_) => {
                return Err((
                    at(token_start),
                    format!("expected a finite number, found `{}`", lossy(token)),
                ));
            }
            None => {
                return Err((
                    at(token_start),
                    format!("expected a number, found `{}`", lossy(token)),
                ));
            }
        }
        count += 1;
    }
    if count < expected {
        let end = line_bytes
            .iter()
            .rposition(|b| !b.is_ascii_whitespace())
            .map_or(0, |k| k + 1);
        return Err((
            column_pos(text, line_start, line_start + end, line),
            format!("expected {expected} values in this motion row, found {count}"),
        ));
    }
    Ok(())
}

fn lossy(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// Parses a decimal number such as `-12.5`, `.0083333` or `1.5e-05`.
/// Returns `None` for anything that is not a decimal number (including
/// `nan` and `inf`, which the standard parser would accept); may return an
/// infinite value for an overflowing exponent, which the caller rejects.
pub(super) fn parse_number(token: &[u8]) -> Option<f64> {
    let mut i = 0;
    let negative = match token.first() {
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
    let mut mantissa: u64 = 0;
    let mut digits = 0usize;
    let mut exponent: i64 = 0;
    let mut any_digit = false;
    while i < token.len() && token[i].is_ascii_digit() {
        any_digit = true;
        push_digit(&mut mantissa, &mut digits, &mut exponent, token[i], false);
        i += 1;
    }
    if i < token.len() && token[i] == b'.' {
        i += 1;
        while i < token.len() && token[i].is_ascii_digit() {
            any_digit = true;
            push_digit(&mut mantissa, &mut digits, &mut exponent, token[i], true);
            i += 1;
        }
    }
    if !any_digit {
        return None;
    }
    if i < token.len() && (token[i] == b'e' || token[i] == b'E') {
        i += 1;
        let exp_negative = match token.get(i) {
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
        let exp_start = i;
        let mut e: i64 = 0;
        while i < token.len() && token[i].is_ascii_digit() {
            e = (e * 10 + i64::from(token[i] - b'0')).min(100_000);
            i += 1;
        }
        if i == exp_start {
            return None;
        }
        exponent += if exp_negative { -e } else { e };
    }
    if i != token.len() {
        return None;
    }
    let value = if digits <= 19 && mantissa < (1 << 53) && exponent.abs() <= 22 {
        let m = mantissa as f64;
        if exponent >= 0 {
            m * POW10[exponent as usize]
        } else {
            m / POW10[(-exponent) as usize]
        }
    } else {
        std::str::from_utf8(&token[usize::from(negative || token[0] == b'+')..])
            .ok()?
            .parse::<f64>()
            .ok()?
    };
    Some(if negative { -value } else { value })
}

/// Accumulates one digit, counting only significant ones; digits beyond 19
/// are dropped into the exponent so the fallback is taken.
fn push_digit(mantissa: &mut u64, digits: &mut usize, exponent: &mut i64, d: u8, fraction: bool) {
    if *digits == 0 && d == b'0' {
        if fraction {
            *exponent -= 1;
        }
        return;
    }
    if *digits < 19 {
        *mantissa = *mantissa * 10 + u64::from(d - b'0');
        if fraction {
            *exponent -= 1;
        }
    } else if !fraction {
        *exponent += 1;
    }
    *digits += 1;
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
