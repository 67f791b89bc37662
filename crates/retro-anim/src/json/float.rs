//! The vectors' float spelling: Python's `repr` of the value (an f32 through its exact
//! widening), hand-written because ryu breaks ties the other way and uses other notation.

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
    push_f64(&mut s, v);
    s
}

/// Appends [`fmt_f32`]'s spelling to `out`.
pub(crate) fn push_f32(out: &mut String, v: f32) {
    // Fast path: when the exact value has more than 18 significant digits, no two shortest
    // (≤ 17-digit) spellings can tie, so ryu's choice is Python's; only the notation differs.
    if let Some((d, _)) = exact_decimal(v) {
        if d >= 1_000_000_000_000_000_000 {
            let mut buf = ryu::Buffer::new();
            let text = buf.format_finite(f64::from(v));
            // Where both use fixed notation, ryu's text is Python's (the bounds in f64: the
            // f32 nearest 1e-4 lies below it, so Python spells it 9.999999747378752e-05).
            if (1e-4..1e16).contains(&f64::from(v).abs()) {
                out.push_str(text);
            } else {
                push_python_notation(out, text);
            }
            return;
        }
    }
    push_f64_from(out, f64::from(v), Some(v));
}

/// Appends [`fmt_f64`]'s spelling to `out`.
pub(crate) fn push_f64(out: &mut String, v: f64) {
    push_f64_from(out, v, None);
}

/// Rewrites ryu's notation as Python's: exponents get a sign and two digits (`1e-07`), and
/// numbers below 1e-4, which ryu writes in fixed notation, become scientific.
fn push_python_notation(out: &mut String, text: &str) {
    let (sign, body) = match text.strip_prefix('-') {
        Some(b) => ("-", b),
        None => ("", text),
    };
    out.push_str(sign);
    // (A byte loop: ryu's text is at most 24 bytes, too short for `find`'s memchr to pay.)
    if let Some(pos) = body.bytes().position(|b| b == b'e') {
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

fn push_f64_from(out: &mut String, v: f64, from_f32: Option<f32>) {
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
        // Either side of Python's switch to scientific notation at 1e-4.
        assert_eq!(fmt_f32(1e-4), "9.999999747378752e-05");
        assert_eq!(fmt_f32(-1e-4), "-9.999999747378752e-05");
        assert_eq!(
            fmt_f32(f32::from_bits(0x38D1_B718)),
            "0.00010000000474974513"
        );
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
