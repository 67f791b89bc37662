//! The canonical JSON forms of the test vectors (`../shared/vectors/README.md`), written by hand
//! because the layout (one-line number arrays inside an indented document) and the float
//! spelling (Python's `repr` of the f32's exact value) are part of the contract.

use crate::animation::Animation;
use core::fmt::Write;

/// Spells an f32 as the shortest decimal that parses back to the same value when read as f64
/// (Python's `repr` of the widened value), so `f32` parsing of the text is exact too.
pub fn fmt_f32(v: f32) -> String {
    let mut s = String::with_capacity(24);
    push_f32(&mut s, v);
    s
}

/// Python `repr` of an f64: fixed notation for exponents −4..16, else `d.ddde±XX`.
pub fn fmt_f64(v: f64) -> String {
    let mut s = String::with_capacity(24);
    push_f64(&mut s, v, None);
    s
}

/// Appends [`fmt_f32`]'s spelling to `out`.
pub fn push_f32(out: &mut String, v: f32) {
    // Fast path: when the exact value has more than 18 significant digits, no two shortest
    // (≤ 17-digit) spellings can tie, so ryu's choice is Python's; only the notation differs.
    if let Some((d, _)) = exact_decimal(v) {
        if d >= 1_000_000_000_000_000_000 {
            let mut buf = ryu::Buffer::new();
            push_python_notation(out, buf.format_finite(f64::from(v)));
            return;
        }
    }
    push_f64(out, f64::from(v), Some(v));
}

/// Rewrites ryu's notation as Python's: exponents get a sign and two digits (`1e-07`), and
/// numbers below 1e-4, which ryu writes in fixed notation, become scientific.
fn push_python_notation(out: &mut String, text: &str) {
    let (sign, body) = match text.strip_prefix('-') {
        Some(b) => ("-", b),
        None => ("", text),
    };
    out.push_str(sign);
    if let Some(pos) = body.find('e') {
        out.push_str(&body[..pos]);
        let exp = &body[pos + 1..];
        let (esign, edigits) = match exp.strip_prefix('-') {
            Some(d) => ('-', d),
            None => ('+', exp),
        };
        out.push('e');
        out.push(esign);
        if edigits.len() < 2 {
            out.push('0');
        }
        out.push_str(edigits);
    } else if let Some(frac) = body.strip_prefix("0.0000") {
        // 0.0000ddd = d.dd × 10^-5 (ryu switches to scientific only below 1e-5).
        let digits = frac.trim_start_matches('0');
        let exp = 5 + (frac.len() - digits.len());
        out.push_str(&digits[..1]);
        if digits.len() > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let _ = write!(out, "e-{exp:02}");
    } else {
        out.push_str(body);
    }
}

const POW5: [u128; 45] = {
    let mut t = [1u128; 45];
    let mut i = 1;
    while i < 45 {
        t[i] = t[i - 1] * 5;
        i += 1;
    }
    t
};

/// The exact value of a finite f32 as `D × 10^E` with D odd-ish and small enough for u128,
/// or `None` when it does not fit (very small magnitudes, or integers).
fn exact_decimal(v: f32) -> Option<(u128, i32)> {
    let bits = v.to_bits();
    let exp = ((bits >> 23) & 0xFF) as i32;
    let frac = bits & 0x7F_FFFF;
    let (mut m, mut b) = if exp == 0 {
        (frac, -149)
    } else {
        (frac | 0x80_0000, exp - 150)
    };
    if m == 0 {
        return None;
    }
    let tz = m.trailing_zeros();
    m >>= tz;
    b += tz as i32;
    if !(-44..0).contains(&b) {
        return None;
    }
    Some((u128::from(m) * POW5[(-b) as usize], b))
}

/// Shortest round-trip digits of `|v|` (no leading or trailing zeros) and the decimal
/// exponent of the first digit, from ryu's output.
fn shortest_digits(v: f64, digits: &mut [u8; 40]) -> (usize, i32) {
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(v.abs());
    let (mant, e) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (text, 0),
    };
    let mut n = 0usize;
    let mut int_len = 0i32;
    let mut seen_point = false;
    let mut leading = true;
    let mut skipped = 0i32;
    for c in mant.bytes() {
        match c {
            b'.' => seen_point = true,
            b'0'..=b'9' => {
                if !seen_point {
                    int_len += 1;
                }
                if leading && c == b'0' {
                    skipped += 1;
                    continue;
                }
                leading = false;
                if n < digits.len() {
                    digits[n] = c;
                    n += 1;
                }
            }
            _ => {}
        }
    }
    while n > 1 && digits[n - 1] == b'0' {
        n -= 1;
    }
    (n.max(1), int_len - 1 - skipped + e)
}

fn push_f64(out: &mut String, v: f64, from_f32: Option<f32>) {
    if v.is_nan() {
        out.push_str("NaN");
        return;
    }
    if v.is_infinite() {
        out.push_str(if v > 0.0 { "Infinity" } else { "-Infinity" });
        return;
    }
    if v == 0.0 {
        out.push_str(if v.is_sign_negative() { "-0.0" } else { "0.0" });
        return;
    }
    let mut digits = [b'0'; 40];
    let (mut n, mut exp) = shortest_digits(v, &mut digits);
    // Among the shortest spellings Python takes the one nearest the exact value, ties to even.
    // ryu breaks ties the other way, so a tie (exact value halfway between two candidates) is
    // settled here: exactly for f32 values, through correctly rounded formatting otherwise.
    match from_f32.and_then(exact_decimal) {
        // Digits S with unit 10^q, q = exp − (n − 1); a tie means exact = (S ± ½)·10^q, i.e.
        // D·10^E = (10S ± 5)·10^(q−1). D has no factor 2, hence no trailing zero, so E = q − 1.
        Some((d, e)) => {
            if e == exp - n as i32 && n <= 38 {
                let s_val = digits[..n]
                    .iter()
                    .fold(0u128, |a, &c| a * 10 + u128::from(c - b'0'));
                let even = if s_val % 2 == 0 {
                    None
                } else if d + 5 == 10 * s_val {
                    Some(s_val - 1)
                } else if d == 10 * s_val + 5 {
                    Some(s_val + 1)
                } else {
                    None
                };
                if let Some(even) = even {
                    let text = even.to_string();
                    exp += text.len() as i32 - n as i32;
                    n = text.len().min(digits.len());
                    digits[..n].copy_from_slice(&text.as_bytes()[..n]);
                    while n > 1 && digits[n - 1] == b'0' {
                        n -= 1;
                    }
                }
            }
        }
        None => {
            let exact = format!("{:.prec$e}", v.abs(), prec = n - 1);
            if exact.parse::<f64>() == Ok(v.abs()) {
                if let Some((m, e)) = exact.split_once('e') {
                    n = 0;
                    for c in m.bytes().filter(u8::is_ascii_digit) {
                        if n < digits.len() {
                            digits[n] = c;
                            n += 1;
                        }
                    }
                    while n > 1 && digits[n - 1] == b'0' {
                        n -= 1;
                    }
                    exp = e.parse().unwrap_or(exp);
                }
            }
        }
    }
    let digits = core::str::from_utf8(&digits[..n]).unwrap_or("0");
    if v < 0.0 {
        out.push('-');
    }
    if (-4..16).contains(&exp) {
        if exp < 0 {
            out.push_str("0.");
            for _ in 0..(-exp - 1) {
                out.push('0');
            }
            out.push_str(digits);
        } else {
            let int_len = exp as usize + 1;
            if digits.len() <= int_len {
                out.push_str(digits);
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
}

/// `[a,b,c]` with no spaces.
pub fn f32_array(v: &[f32]) -> String {
    let mut s = String::new();
    push_f32_array(&mut s, v);
    s
}

/// Appends `[a,b,c]`.
pub fn push_f32_array(out: &mut String, v: &[f32]) {
    out.push('[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_f32(out, *x);
    }
    out.push(']');
}

/// `[[..],[..]]` of float arrays.
pub fn f32_rows<const N: usize>(rows: &[[f32; N]]) -> String {
    let mut s = String::new();
    push_f32_rows(&mut s, rows);
    s
}

/// Appends `[[..],[..]]` of float arrays.
pub fn push_f32_rows<const N: usize>(out: &mut String, rows: &[[f32; N]]) {
    out.push('[');
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_f32_array(out, r);
    }
    out.push(']');
}

/// Appends `[[..],[..]]` of integer arrays.
pub fn push_int_rows<T: itoa::Integer + Copy, const N: usize>(out: &mut String, rows: &[[T; N]]) {
    out.push('[');
    for (i, r) in rows.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        push_int_array(out, r);
    }
    out.push(']');
}

/// `[1,2,3]`.
pub fn int_array<T: itoa::Integer + Copy>(v: &[T]) -> String {
    let mut s = String::new();
    push_int_array(&mut s, v);
    s
}

/// Appends `[1,2,3]`.
pub fn push_int_array<T: itoa::Integer + Copy>(out: &mut String, v: &[T]) {
    let mut buf = itoa::Buffer::new();
    out.push('[');
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(buf.format(*x));
    }
    out.push(']');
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
    // About 20 bytes per float; reserving avoids repeated regrowth on large files.
    let floats: usize = a
        .channels
        .iter()
        .map(|c| 4 * c.rotations.len() + c.translations.as_ref().map_or(0, |t| 3 * t.len()))
        .sum();
    s.reserve(floats * if with_ints { 27 } else { 21 });
    s.push_str(" \"bones\": [\n");
    for (i, c) in a.channels.iter().enumerate() {
        let _ = write!(s, "  {{\n   \"id\": {},\n   \"rotation\": ", c.bone_id);
        push_f32_rows(&mut s, &c.rotations);
        s.push_str(",\n   \"translation\": ");
        match &c.translations {
            Some(t) => push_f32_rows(&mut s, t),
            None => s.push_str("null"),
        }
        if with_ints && a.format_version == 2 {
            s.push_str(",\n   \"rotation_ints\": ");
            match &c.rotation_ints {
                Some(r) => push_int_rows(&mut s, r),
                None => s.push_str("null"),
            }
            s.push_str(",\n   \"translation_ints\": ");
            match &c.translation_ints {
                Some(t) => push_int_rows(&mut s, t),
                None => s.push_str("null"),
            }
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

/// One bone of one pose sample, for [`pose_document`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseBoneJson {
    /// Bone id.
    pub id: u32,
    /// Local rotation.
    pub rotation: [f32; 4],
    /// Local translation from the ANIM, if any.
    pub translation: Option<[f32; 3]>,
    /// Model-space rotation and translation (present when posed on a skeleton).
    pub model: Option<([f32; 4], [f32; 3])>,
}

/// The pose form (`NAME.pose.json`): times, the skeleton's name, the model-space mode, and per
/// time every bone.
pub fn pose_document(
    times: &[f32],
    cinf: Option<&str>,
    model_space: Option<&str>,
    samples: &[(f32, Vec<PoseBoneJson>)],
) -> String {
    let mut s = String::from("{\n \"times\": ");
    push_f32_array(&mut s, times);
    let opt = |v: Option<&str>| v.map_or("null".to_string(), string);
    let _ = write!(
        s,
        ",\n \"cinf\": {},\n \"model_space\": {},\n \"samples\": [",
        opt(cinf),
        opt(model_space)
    );
    for (i, (t, bones)) in samples.iter().enumerate() {
        s.push_str(if i == 0 { "\n" } else { ",\n" });
        s.push_str("  {\n   \"time\": ");
        push_f32(&mut s, *t);
        s.push_str(",\n   \"bones\": [");
        for (j, b) in bones.iter().enumerate() {
            s.push_str(if j == 0 { "\n" } else { ",\n" });
            let _ = write!(s, "    {{\n     \"id\": {},\n     \"rotation\": ", b.id);
            push_f32_array(&mut s, &b.rotation);
            s.push_str(",\n     \"translation\": ");
            match &b.translation {
                Some(t) => push_f32_array(&mut s, t),
                None => s.push_str("null"),
            }
            if let Some((r, p)) = &b.model {
                s.push_str(",\n     \"model_rotation\": ");
                push_f32_array(&mut s, r);
                s.push_str(",\n     \"model_translation\": ");
                push_f32_array(&mut s, p);
            }
            s.push_str("\n    }");
        }
        s.push_str(if bones.is_empty() {
            "]\n  }"
        } else {
            "\n   ]\n  }"
        });
    }
    s.push_str(if samples.is_empty() {
        "]\n}\n"
    } else {
        "\n ]\n}\n"
    });
    s
}

/// A JSON value laid out as the test vectors are: objects and arrays holding objects one member
/// per line, indented one space per level; arrays of scalars on one line without spaces.
#[derive(Debug, Clone)]
pub(crate) enum Json {
    /// A scalar, already spelled (number, string literal, `true`, `null`).
    Lit(String),
    /// Already rendered text for depth 1 (not a scalar: never put on one line).
    Raw(String),
    /// An array.
    Arr(Vec<Json>),
    /// An object, members in order.
    Obj(Vec<(String, Json)>),
}

impl Json {
    pub(crate) fn int<T: itoa::Integer>(v: T) -> Json {
        Json::Lit(itoa::Buffer::new().format(v).to_string())
    }

    pub(crate) fn f32(v: f32) -> Json {
        Json::Lit(fmt_f32(v))
    }

    pub(crate) fn str(s: &str) -> Json {
        Json::Lit(string(s))
    }

    pub(crate) fn bool(b: bool) -> Json {
        Json::Lit(if b { "true" } else { "false" }.to_string())
    }

    pub(crate) fn null() -> Json {
        Json::Lit("null".to_string())
    }

    pub(crate) fn obj(members: Vec<(&str, Json)>) -> Json {
        Json::Obj(
            members
                .into_iter()
                .map(|(k, v)| (k.to_string(), v))
                .collect(),
        )
    }

    pub(crate) fn ints<T: itoa::Integer + Copy>(v: &[T]) -> Json {
        Json::Arr(v.iter().map(|&x| Json::int(x)).collect())
    }

    pub(crate) fn f32s(v: &[f32]) -> Json {
        Json::Arr(v.iter().map(|&x| Json::f32(x)).collect())
    }

    /// The text at nesting depth `depth` (inner lines indented by `depth + 1` spaces).
    pub(crate) fn render(&self, depth: usize) -> String {
        let mut s = String::new();
        self.push(&mut s, depth);
        s
    }

    fn push(&self, out: &mut String, depth: usize) {
        match self {
            Json::Lit(t) | Json::Raw(t) => out.push_str(t),
            Json::Arr(items) if items.iter().all(|i| matches!(i, Json::Lit(_))) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    item.push(out, depth);
                }
                out.push(']');
            }
            Json::Arr(items) => {
                out.push_str("[\n");
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(",\n");
                    }
                    indent(out, depth + 1);
                    item.push(out, depth + 1);
                }
                out.push('\n');
                indent(out, depth);
                out.push(']');
            }
            Json::Obj(members) if members.is_empty() => out.push_str("{}"),
            Json::Obj(members) => {
                out.push_str("{\n");
                for (i, (k, v)) in members.iter().enumerate() {
                    if i > 0 {
                        out.push_str(",\n");
                    }
                    indent(out, depth + 1);
                    out.push_str(&string(k));
                    out.push_str(": ");
                    v.push(out, depth + 1);
                }
                out.push('\n');
                indent(out, depth);
                out.push('}');
            }
        }
    }
}

fn indent(out: &mut String, n: usize) {
    for _ in 0..n {
        out.push(' ');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::excessive_precision)] // the exact value matters here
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
        assert_eq!(fmt_f32(-0.792_701_7), "-0.7927017211914062");
    }

    #[test]
    fn f32_spelling_agrees_with_the_exact_path() {
        // The fast tie check must agree with correctly rounded formatting for every f32 in a
        // broad sample (a stride through all bit patterns).
        let mut bits = 0u32;
        while bits < 0x7F80_0000 {
            let v = f32::from_bits(bits);
            let fast = fmt_f32(v);
            let slow = fmt_f64(f64::from(v));
            assert_eq!(fast, slow, "{bits:08X}");
            assert_eq!(fast.parse::<f64>().ok(), Some(f64::from(v)));
            bits += 0x1F3D;
        }
    }
}
