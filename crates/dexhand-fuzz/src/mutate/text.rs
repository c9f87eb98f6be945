//! Edits of any text: its numbers, its lines, its bytes.

use std::ops::Range;

/// Replacement numbers (and near-numbers): zeros, the ends of the f64 range, values that
/// overflow or underflow when parsed, NaN and infinities in several spellings, integers
/// beyond 64 bits, and texts that almost parse.
pub const EXTREMES: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "-1e309",
    "1e-320",
    "5e-324",
    "-5e-324",
    "1e-400",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "Infinity",
    "1e300",
    "-1e300",
    "1e15",
    "-1e-15",
    "123456789012345678901234567890",
    "18446744073709551615",
    "18446744073709551616",
    "-9223372036854775809",
    "4294967296",
    "",
    " ",
    "-",
    "1e",
    "0x10",
    "1,5",
    "1_000",
    "+1",
    ".5",
    "5.",
    "1..2",
    "1e-7",
    "3.4028235e38",
    "1e6",
    "-1e6",
    "0.0000000000000000000000000000000000000001",
];

/// Byte snippets inserted anywhere: bytes that are not UTF-8, NUL, a byte-order mark,
/// markup that parsers treat specially, and control characters.
pub const SNIPPETS: &[&[u8]] = &[
    b"\xff",
    b"\xc3\x28",
    b"\xed\xa0\x80",
    b"\x00",
    b"\xef\xbb\xbf",
    b"\r\n",
    b"\r",
    b"\t",
    b"<!--",
    b"-->",
    b"<![CDATA[",
    b"&amp;",
    b"&#0;",
    b"&#x110000;",
    b"&undefined;",
    b"<!DOCTYPE r [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\"><!ENTITY c \"&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;\">]>",
    b"&c;",
    b"<",
    b">",
    b"\"",
    b"'",
    b"{",
    b"}",
    b"[",
    b"]",
    b",",
    b"=",
    b"#",
    b"\\",
    b"\\u0000",
    b"\\ud800",
    b"\xe2\x80\xae",
];

/// The ranges of the number tokens of `text`: a digit run with its sign, point and exponent,
/// not preceded by a letter, digit or `_` (so `FFJ3` holds no number).
pub fn number_ranges(text: &[u8]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    let is_word = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    while i < text.len() {
        let b = text[i];
        let starts = b.is_ascii_digit()
            || ((b == b'-' || b == b'+' || b == b'.')
                && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        if !starts || (i > 0 && (is_word(text[i - 1]) || text[i - 1] == b'.')) {
            i += 1;
            continue;
        }
        let start = i;
        i += 1;
        while i < text.len() {
            let c = text[i];
            let exp_sign = (c == b'-' || c == b'+') && matches!(text[i - 1], b'e' | b'E');
            if c.is_ascii_digit() || c == b'.' || c == b'e' || c == b'E' || exp_sign {
                i += 1;
            } else {
                break;
            }
        }
        if i < text.len() && is_word(text[i]) {
            continue;
        }
        out.push(start..i);
    }
    out
}

/// `text` with `range` replaced by `with`.
pub fn splice(text: &[u8], range: Range<usize>, with: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len() + with.len());
    out.extend_from_slice(&text[..range.start]);
    out.extend_from_slice(with);
    out.extend_from_slice(&text[range.end..]);
    out
}

/// Replaces the `pick`-th number (modulo their count) by `value`.
pub fn replace_number(text: &[u8], pick: u32, value: &str) -> Vec<u8> {
    let nums = number_ranges(text);
    if nums.is_empty() {
        return text.to_vec();
    }
    let r = nums[pick as usize % nums.len()].clone();
    splice(text, r, value.as_bytes())
}

/// Replaces every `every`-th number, from the `offset`-th, by `value`.
pub fn replace_numbers(text: &[u8], every: u32, offset: u32, value: &str) -> Vec<u8> {
    let every = every.max(1) as usize;
    let nums = number_ranges(text);
    let picked = nums
        .into_iter()
        .enumerate()
        .filter(|(k, _)| k % every == offset as usize % every)
        .map(|(_, r)| (r, value.as_bytes()));
    splice_each(text, picked)
}

/// Multiplies every number by `10^exp` by appending an exponent (a token that already has one
/// gets it summed).
pub fn scale_numbers(text: &[u8], exp: i32) -> Vec<u8> {
    let scaled = number_ranges(text).into_iter().filter_map(|r| {
        let tok = String::from_utf8_lossy(&text[r.clone()]).into_owned();
        let scaled = match tok.split_once(['e', 'E']) {
            Some((m, e)) => format!("{m}e{}", e.parse::<i32>().ok()?.saturating_add(exp)),
            None => format!("{tok}e{exp}"),
        };
        Some((r, scaled.into_bytes()))
    });
    splice_each(text, scaled)
}

/// `text` with each range of `edits` (increasing, not overlapping) replaced by its bytes, in
/// one pass (a [`splice`] per edit would copy the whole text once per edit).
fn splice_each<B: AsRef<[u8]>>(
    text: &[u8],
    edits: impl IntoIterator<Item = (Range<usize>, B)>,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(text.len());
    let mut at = 0;
    for (r, with) in edits {
        out.extend_from_slice(&text[at..r.start]);
        out.extend_from_slice(with.as_ref());
        at = r.end;
    }
    out.extend_from_slice(&text[at..]);
    out
}

/// The byte ranges of the lines of `text` (without their `\n`).
pub fn line_ranges(text: &[u8]) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for (i, &b) in text.iter().enumerate() {
        if b == b'\n' {
            out.push(start..i);
            start = i + 1;
        }
    }
    if start < text.len() {
        out.push(start..text.len());
    }
    out
}

/// Deletes line `pick` (modulo the count).
pub fn delete_line(text: &[u8], pick: u32) -> Vec<u8> {
    let lines = line_ranges(text);
    if lines.is_empty() {
        return text.to_vec();
    }
    let r = lines[pick as usize % lines.len()].clone();
    let end = (r.end + 1).min(text.len());
    splice(text, r.start..end, b"")
}

/// Repeats line `pick` `times` more times.
pub fn duplicate_line(text: &[u8], pick: u32, times: u32) -> Vec<u8> {
    let lines = line_ranges(text);
    if lines.is_empty() {
        return text.to_vec();
    }
    let r = lines[pick as usize % lines.len()].clone();
    let mut line = text[r.clone()].to_vec();
    line.push(b'\n');
    let copies: Vec<u8> = line.repeat(times as usize);
    splice(text, r.start..r.start, &copies)
}

/// Swaps lines `a` and `b`.
pub fn swap_lines(text: &[u8], a: u32, b: u32) -> Vec<u8> {
    let lines = line_ranges(text);
    if lines.len() < 2 {
        return text.to_vec();
    }
    let (mut i, mut j) = (a as usize % lines.len(), b as usize % lines.len());
    if i == j {
        return text.to_vec();
    }
    if i > j {
        std::mem::swap(&mut i, &mut j);
    }
    let (ri, rj) = (lines[i].clone(), lines[j].clone());
    let mut out = Vec::with_capacity(text.len());
    out.extend_from_slice(&text[..ri.start]);
    out.extend_from_slice(&text[rj.clone()]);
    out.extend_from_slice(&text[ri.end..rj.start]);
    out.extend_from_slice(&text[ri]);
    out.extend_from_slice(&text[rj.end..]);
    out
}

/// The position `pick` maps to in a text of `len` bytes (`0..=len`).
pub fn position(pick: u32, len: usize) -> usize {
    (pick as usize) % (len + 1)
}

/// Cuts `text` at `pick`.
pub fn truncate(text: &[u8], pick: u32) -> Vec<u8> {
    text[..position(pick, text.len())].to_vec()
}

/// Inserts `bytes` at `pick`.
pub fn insert(text: &[u8], pick: u32, bytes: &[u8]) -> Vec<u8> {
    let at = position(pick, text.len());
    splice(text, at..at, bytes)
}

/// Flips bit `bit` of byte `pick`.
pub fn flip_bit(text: &[u8], pick: u32, bit: u8) -> Vec<u8> {
    let mut out = text.to_vec();
    if !out.is_empty() {
        let i = pick as usize % out.len();
        out[i] ^= 1 << (bit % 8);
    }
    out
}

/// Deletes `len` bytes from `pick`.
pub fn delete_range(text: &[u8], pick: u32, len: u32) -> Vec<u8> {
    let at = position(pick, text.len());
    let end = (at + len as usize).min(text.len());
    splice(text, at..end, b"")
}

/// Repeats the `len` bytes from `pick` `times` more times.
pub fn repeat_range(text: &[u8], pick: u32, len: u32, times: u32) -> Vec<u8> {
    let at = position(pick, text.len());
    let end = (at + len as usize).min(text.len());
    let chunk = text[at..end].repeat(times as usize);
    splice(text, end..end, &chunk)
}
