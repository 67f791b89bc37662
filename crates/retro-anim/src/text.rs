//! Spellings the findings' messages share with the JSON forms, here so that they exist with or
//! without the `json` feature.

use core::fmt::Write;

/// A JSON string literal: ASCII, with `\uXXXX` escapes for control and non-ASCII characters.
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    push_string(&mut out, s);
    out
}

/// Appends [`string`]'s literal to `out`.
pub(crate) fn push_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if (c as u32) < 0x20 || (c as u32) > 0x7E => {
                let mut buf = [0u16; 2];
                for u in c.encode_utf16(&mut buf) {
                    let _ = write!(out, "\\u{u:04x}");
                }
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// An f32 in a finding's message: the JSON forms' spelling (Python's `repr`).
#[cfg(feature = "json")]
pub(crate) fn f32_text(v: f32) -> String {
    crate::json::fmt_f32(v)
}

/// An f32 in a finding's message. Python's `repr`, the JSON forms' spelling, comes with the
/// `json` feature (it needs ryu); without it, Rust's shortest round-trip `Debug` form.
#[cfg(not(feature = "json"))]
pub(crate) fn f32_text(v: f32) -> String {
    format!("{v:?}")
}
