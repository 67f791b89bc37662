//! The canonical JSON forms of the test vectors (`../shared/vectors/README.md`), written by hand
//! because the layout (one-line number arrays inside an indented document) and the float
//! spelling (Python's `repr` of the f32's exact value) are part of the contract.

use crate::animation::Animation;
use core::fmt::Write;

/// Spells an f32 as the shortest decimal that parses back to the same value when read as f64
/// (Python's `repr` of the widened value), so `f32` parsing of the text is exact too.
pub fn fmt_f32(v: f32) -> String {
    fmt_f64(f64::from(v))
}

/// Python `repr` of an f64: fixed notation for exponents −4..16, else `d.ddde±XX`.
pub fn fmt_f64(v: f64) -> String {
    if v.is_nan() {
        return "NaN".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "Infinity" } else { "-Infinity" }.into();
    }
    if v == 0.0 {
        return if v.is_sign_negative() { "-0.0" } else { "0.0" }.into();
    }
    // `{:e}` gives the shortest round-trip digit count; among strings of that length Python
    // takes the one nearest the exact value (ties to even), which the exact `{:.N e}` gives.
    let shortest = format!("{v:e}");
    let n = shortest
        .split('e')
        .next()
        .map_or(1, |m| m.chars().filter(|c| c.is_ascii_digit()).count());
    let nearest = format!("{v:.prec$e}", prec = n.saturating_sub(1));
    let e = if nearest.parse::<f64>() == Ok(v) {
        nearest
    } else {
        shortest
    };
    let (mant, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let (neg, mant) = match mant.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mant),
    };
    let digits: String = mant.chars().filter(|c| c.is_ascii_digit()).collect();
    let mut out = String::with_capacity(24);
    if neg {
        out.push('-');
    }
    if (-4..16).contains(&exp) {
        if exp < 0 {
            out.push_str("0.");
            for _ in 0..(-exp - 1) {
                out.push('0');
            }
            out.push_str(&digits);
        } else {
            let int_len = exp as usize + 1;
            if digits.len() <= int_len {
                out.push_str(&digits);
                for _ in digits.len()..int_len {
                    out.push('0');
                }
                out.push_str(".0");
            } else {
                out.push_str(&digits[..int_len]);
                out.push('.');
                out.push_str(&digits[int_len..]);
            }
        }
    } else {
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let _ = write!(out, "e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
    }
    out
}

/// `[a,b,c]` with no spaces.
pub fn f32_array(v: &[f32]) -> String {
    let mut s = String::from("[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&fmt_f32(*x));
    }
    s.push(']');
    s
}

/// `[[..],[..]]` of float arrays.
pub fn f32_rows<const N: usize>(rows: &[[f32; N]]) -> String {
    let mut s = String::from("[");
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&f32_array(r));
    }
    s.push(']');
    s
}

/// `[[..],[..]]` of integer arrays.
pub fn int_rows<T: core::fmt::Display, const N: usize>(rows: &[[T; N]]) -> String {
    let mut s = String::from("[");
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&int_array(r));
    }
    s.push(']');
    s
}

/// `[1,2,3]`.
pub fn int_array<T: core::fmt::Display>(v: &[T]) -> String {
    let mut s = String::from("[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "{x}");
    }
    s.push(']');
    s
}

/// A JSON string literal.
pub fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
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
    out
}

/// The decoded form (`NAME.engine.json` / `NAME.precise.json`). With `with_ints`, version 2
/// channels also list their accumulators, as the engine files do.
pub fn animation(a: &Animation, with_ints: bool) -> String {
    let mut s = String::new();
    let looping = match a.looping {
        None => "null",
        Some(true) => "true",
        Some(false) => "false",
    };
    let _ = write!(
        s,
        "{{\n \"format_version\": {},\n \"duration\": {},\n \"interval\": {},\n \"root_bone_id\": {},\n \"evnt\": {},\n \"looping\": {},\n \"frames\": {},\n",
        a.format_version,
        fmt_f32(a.duration),
        fmt_f32(a.interval),
        a.root_bone_id,
        a.evnt_id,
        looping,
        int_array(&a.frames)
    );
    if a.channels.is_empty() {
        s.push_str(" \"bones\": []\n}\n");
        return s;
    }
    s.push_str(" \"bones\": [\n");
    for (i, c) in a.channels.iter().enumerate() {
        let _ = write!(
            s,
            "  {{\n   \"id\": {},\n   \"rotation\": {},\n   \"translation\": {}",
            c.bone_id,
            f32_rows(&c.rotations),
            c.translations.as_deref().map_or("null".into(), f32_rows)
        );
        if with_ints && a.format_version == 2 {
            let _ = write!(
                s,
                ",\n   \"rotation_ints\": {},\n   \"translation_ints\": {}",
                c.rotation_ints.as_deref().map_or("null".into(), int_rows),
                c.translation_ints.as_deref().map_or("null".into(), int_rows)
            );
        }
        s.push_str(if i + 1 == a.channels.len() {
            "\n  }\n"
        } else {
            "\n  },\n"
        });
    }
    s.push_str(" ]\n}\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_repr_spelling() {
        assert_eq!(fmt_f64(1.0), "1.0");
        assert_eq!(fmt_f64(-0.0), "-0.0");
        assert_eq!(fmt_f64(0.1f32 as f64), "0.10000000149011612");
        assert_eq!(fmt_f64(6.571817357325926e-05), "6.571817357325926e-05");
        assert_eq!(fmt_f64(0.0001), "0.0001");
        assert_eq!(fmt_f64(1e16), "1e+16");
        assert_eq!(fmt_f64(123456.0), "123456.0");
        assert_eq!(fmt_f64(1.5e300), "1.5e+300");
        assert_eq!(fmt_f64(-2.5e-7), "-2.5e-07");
        assert_eq!(fmt_f64(f64::NAN), "NaN");
        // A tie between two 16-digit spellings goes to the even one, as in Python.
        assert_eq!(fmt_f64(-0.79270172119140625), "-0.7927017211914062");
    }
}
