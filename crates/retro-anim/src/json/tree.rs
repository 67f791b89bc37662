//! The hand-built JSON tree and array spellers that the container formats (PAK, ANCS, CMDL,
//! CSKR) still use; they move to serde models rendered by [`super::render`].

use super::float::{fmt_f32, push_f32, string};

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
