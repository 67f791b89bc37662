//! The one JSON renderer: any `Serialize` value in the layout of the shared test vectors.
//!
//! Objects put one member per line, indented one space per level; arrays whose first element
//! is an object do the same; every other array (numbers, strings, rows of numbers) goes on one
//! line without spaces; [`Lines`] puts an array one element per line whatever its elements are,
//! and [`Inline`] puts a value on one line with Python's separators. Floats are spelled as Python's `repr` of the value (f32 through its
//! exact widening), non-finite ones as `NaN` / `Infinity` the way Python's `json` does.

use super::float::{push_f32, push_f64};
use super::key::KeyRenderer;
use super::probe::{Probe, Shape};
use crate::text::push_string;
use core::fmt::{self, Display};
use serde::ser::{self, Serialize};

/// Renders `value` as the vectors' JSON text, ending with a newline.
pub fn to_string<T: Serialize + ?Sized>(value: &T) -> String {
    let mut out = String::new();
    push(&mut out, value);
    out.push('\n');
    out
}

/// Writes [`to_string`]'s text to `w` as it is rendered, through a small buffer: a large
/// document never sits in memory whole (in a fresh process, touching its pages cost as much
/// as spelling its numbers).
pub fn to_writer<W: std::io::Write, T: Serialize + ?Sized>(w: W, value: &T) -> std::io::Result<()> {
    let mut sink = WriteSink { w, error: None };
    let mut out = String::with_capacity(2 * FLUSH_AT);
    let _ = value.serialize(&mut Renderer {
        out: &mut out,
        sink: Some(&mut sink),
        depth: 0,
        inline: false,
        lines: false,
        strict: false,
        verbatim: false,
    });
    out.push('\n');
    sink.take(&mut out);
    match sink.error {
        Some(e) => Err(e),
        None => sink.w.flush(),
    }
}

/// An array of rows of numbers (`[[1,2],[3,4]]`), spelled by a plain loop in the layout the
/// renderer gives such arrays outside [`Inline`]: a decoded animation is millions of these,
/// and the per-value dispatch of a serializer costs as much as spelling them. Non-finite
/// floats are spelled as [`to_string`] spells them (so not for [`to_value`]).
pub(crate) struct Rows<'a, T, const N: usize>(pub &'a [[T; N]]);

/// A number [`Rows`] can spell.
pub(crate) trait Spell: Copy {
    /// Appends the number's spelling.
    fn spell(self, out: &mut String);
}

impl Spell for f32 {
    fn spell(self, out: &mut String) {
        push_f32(out, self);
    }
}

impl Spell for i16 {
    fn spell(self, out: &mut String) {
        out.push_str(itoa::Buffer::new().format(self));
    }
}

const ROWS: &str = "$retro_anim::json::Rows";

impl<T: Spell, const N: usize> Serialize for Rows<'_, T, N> {
    fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut text = String::with_capacity(2 + self.0.len() * (N * 20 + 3));
        text.push('[');
        for (i, row) in self.0.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            text.push('[');
            for (j, &v) in row.iter().enumerate() {
                if j > 0 {
                    text.push(',');
                }
                v.spell(&mut text);
            }
            text.push(']');
        }
        text.push(']');
        s.serialize_newtype_struct(ROWS, text.as_str())
    }
}

/// [`to_writer`] hands its text on once this much is waiting.
const FLUSH_AT: usize = 32 * 1024;

/// Where [`to_writer`]'s text goes: the writer, and its first error (rendering goes on, but
/// writes stop and the error is returned at the end).
struct WriteSink<W> {
    w: W,
    error: Option<std::io::Error>,
}

/// A destination for rendered text.
trait Sink {
    /// Takes (and clears) `text`.
    fn take(&mut self, text: &mut String);
}

impl<W: std::io::Write> Sink for WriteSink<W> {
    fn take(&mut self, text: &mut String) {
        if self.error.is_none() {
            if let Err(e) = self.w.write_all(text.as_bytes()) {
                self.error = Some(e);
            }
        }
        text.clear();
    }
}

/// The rendering of `value` alone, without [`to_string`]'s trailing newline: a value to embed
/// in other text (`[1,2,3]`, `"name"`, `0.5`).
pub fn fragment<T: Serialize + ?Sized>(value: &T) -> String {
    let mut out = String::new();
    push(&mut out, value);
    out
}

/// Appends the rendering of `value` (no trailing newline) at nesting depth 0.
fn push<T: Serialize + ?Sized>(out: &mut String, value: &T) {
    push_with(out, value, false);
}

fn push_with<T: Serialize + ?Sized>(out: &mut String, value: &T, strict: bool) {
    // The renderer itself never fails; a `Serialize` impl that reports an error leaves what it
    // wrote so far, which cannot happen with the crate's derived models.
    let _ = value.serialize(&mut Renderer {
        out,
        sink: None,
        depth: 0,
        inline: false,
        lines: false,
        strict,
        verbatim: false,
    });
}

/// `value` as a `serde_json::Value` with the numbers [`to_string`] writes (an f32 is its exact
/// widening, so it reads back as the same f32), for documents built with serde_json (glTF
/// extras, the viewer's API). Non-finite floats, which JSON cannot hold, become `null`.
pub fn to_value<T: Serialize + ?Sized>(value: &T) -> serde_json::Value {
    let mut out = String::new();
    push_with(&mut out, value, true);
    // Strict rendering is always valid JSON.
    serde_json::from_str(&out).unwrap_or(serde_json::Value::Null)
}

/// The renderer's error: only custom errors raised by a `Serialize` impl.
#[derive(Debug)]
pub struct RenderError(pub(super) String);

impl Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RenderError {}

impl ser::Error for RenderError {
    fn custom<T: Display>(msg: T) -> Self {
        RenderError(msg.to_string())
    }
}

struct Renderer<'o> {
    out: &'o mut String,
    /// Where the text goes once [`FLUSH_AT`] of it is waiting ([`to_writer`]); `None` keeps
    /// it all in `out`.
    sink: Option<&'o mut dyn Sink>,
    depth: usize,
    /// Inside an [`Inline`] value: everything on one line, `", "` and `": "` between items.
    inline: bool,
    /// The value is wrapped in [`Lines`]: an array puts each element on its own line.
    lines: bool,
    /// Standard JSON: non-finite floats as `null` ([`to_value`]).
    strict: bool,
    /// Inside a [`Rows`] value: its string is the text itself.
    verbatim: bool,
}

/// Renders the wrapped value on one line, with Python's default separators (`{"a": 1, "b": 2}`),
/// for documents whose layout puts small records inline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inline<T>(pub T);

const INLINE: &str = "$retro_anim::json::Inline";

impl<T: Serialize> Serialize for Inline<T> {
    fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_newtype_struct(INLINE, &self.0)
    }
}

/// Renders the wrapped array one element per line even when its elements are not objects
/// (rows of numbers, one triangle per line), for documents laid out that way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lines<T>(pub T);

const LINES: &str = "$retro_anim::json::Lines";

/// An object whose member names are known only at run time, in the given order (for example
/// one member per vertex attribute of a surface).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Object<K, V>(pub Vec<(K, V)>);

impl<K: Serialize, V: Serialize> Serialize for Object<K, V> {
    fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|(k, v)| (k, v)))
    }
}

impl<T: Serialize> Serialize for Lines<T> {
    fn serialize<S: ser::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_newtype_struct(LINES, &self.0)
    }
}

impl Renderer<'_> {
    fn newline(&mut self, depth: usize) {
        if self.inline {
            return;
        }
        self.out.push('\n');
        for _ in 0..depth {
            self.out.push(' ');
        }
    }

    fn child(&mut self) -> Renderer<'_> {
        Renderer {
            out: self.out,
            sink: match &mut self.sink {
                Some(s) => Some(&mut **s),
                None => None,
            },
            depth: self.depth + 1,
            inline: self.inline,
            lines: false,
            strict: self.strict,
            verbatim: false,
        }
    }

    /// Hands the waiting text to the sink, if there is one and enough is waiting.
    fn maybe_flush(&mut self) {
        if let Some(sink) = &mut self.sink {
            if self.out.len() >= FLUSH_AT {
                sink.take(self.out);
            }
        }
    }

    /// The separator between two items of an array or object.
    fn comma(&mut self) {
        self.out.push_str(if self.inline { ", " } else { "," });
    }
}

pub(super) type R = Result<(), RenderError>;

impl<'a, 'o> ser::Serializer for &'a mut Renderer<'o> {
    type Ok = ();
    type Error = RenderError;
    type SerializeSeq = Seq<'a, 'o>;
    type SerializeTuple = Seq<'a, 'o>;
    type SerializeTupleStruct = Seq<'a, 'o>;
    type SerializeTupleVariant = ser::Impossible<(), RenderError>;
    type SerializeMap = Obj<'a, 'o>;
    type SerializeStruct = Obj<'a, 'o>;
    type SerializeStructVariant = ser::Impossible<(), RenderError>;

    fn serialize_bool(self, v: bool) -> R {
        self.out.push_str(if v { "true" } else { "false" });
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> R {
        self.serialize_i64(v.into())
    }
    fn serialize_i16(self, v: i16) -> R {
        self.serialize_i64(v.into())
    }
    fn serialize_i32(self, v: i32) -> R {
        self.serialize_i64(v.into())
    }
    fn serialize_i64(self, v: i64) -> R {
        self.out.push_str(itoa::Buffer::new().format(v));
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> R {
        self.serialize_u64(v.into())
    }
    fn serialize_u16(self, v: u16) -> R {
        self.serialize_u64(v.into())
    }
    fn serialize_u32(self, v: u32) -> R {
        self.serialize_u64(v.into())
    }
    fn serialize_u64(self, v: u64) -> R {
        self.out.push_str(itoa::Buffer::new().format(v));
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> R {
        if self.strict && !v.is_finite() {
            self.out.push_str("null");
        } else {
            push_f32(self.out, v);
        }
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> R {
        if self.strict && !v.is_finite() {
            self.out.push_str("null");
        } else {
            push_f64(self.out, v);
        }
        Ok(())
    }
    fn serialize_char(self, v: char) -> R {
        push_string(self.out, v.encode_utf8(&mut [0; 4]));
        Ok(())
    }
    fn serialize_str(self, v: &str) -> R {
        if self.verbatim {
            self.out.push_str(v);
        } else {
            push_string(self.out, v);
        }
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> R {
        use ser::SerializeSeq;
        let mut s = self.serialize_seq(Some(v.len()))?;
        for b in v {
            s.serialize_element(b)?;
        }
        s.end()
    }
    fn serialize_none(self) -> R {
        self.serialize_unit()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> R {
        value.serialize(self)
    }
    fn serialize_unit(self) -> R {
        self.out.push_str("null");
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> R {
        self.serialize_unit()
    }
    fn serialize_unit_variant(self, _name: &'static str, _index: u32, variant: &'static str) -> R {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, name: &'static str, value: &T) -> R {
        let (inline, lines, verbatim) = match name {
            INLINE => (true, false, false),
            LINES => (self.inline, true, false),
            ROWS => (self.inline, false, true),
            _ => return value.serialize(self),
        };
        let mut r = Renderer {
            out: self.out,
            sink: match &mut self.sink {
                Some(s) => Some(&mut **s),
                None => None,
            },
            depth: self.depth,
            inline,
            lines,
            strict: self.strict,
            verbatim,
        };
        value.serialize(&mut r)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> R {
        use ser::SerializeMap;
        let mut m = self.serialize_map(Some(1))?;
        m.serialize_entry(variant, value)?;
        m.end()
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Seq<'a, 'o>, RenderError> {
        self.out.push('[');
        let lines = self.lines.then_some(true);
        Ok(Seq {
            r: self,
            first: true,
            lines,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq<'a, 'o>, RenderError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(
        self,
        _name: &'static str,
        len: usize,
    ) -> Result<Seq<'a, 'o>, RenderError> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Self::SerializeTupleVariant, RenderError> {
        Err(variant_error())
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Obj<'a, 'o>, RenderError> {
        self.out.push('{');
        Ok(Obj {
            r: self,
            empty: true,
        })
    }
    fn serialize_struct(self, _name: &'static str, len: usize) -> Result<Obj<'a, 'o>, RenderError> {
        self.serialize_map(Some(len))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        _variant: &'static str,
        _len: usize,
    ) -> Result<Self::SerializeStructVariant, RenderError> {
        Err(variant_error())
    }
}

/// An array being rendered. Its layout is decided by its first element: one element per line
/// when that is an object, else everything on one line (unless [`Lines`] decided already).
pub struct Seq<'a, 'o> {
    r: &'a mut Renderer<'o>,
    first: bool,
    /// One element per line; `None` until the first element decides.
    lines: Option<bool>,
}

impl ser::SerializeSeq for Seq<'_, '_> {
    type Ok = ();
    type Error = RenderError;

    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        if !self.first {
            self.r.comma();
        }
        self.first = false;
        let lines = *self
            .lines
            .get_or_insert_with(|| matches!(value.serialize(Probe), Err(Shape::Object)));
        if lines {
            let depth = self.r.depth + 1;
            self.r.newline(depth);
        }
        value.serialize(&mut self.r.child())?;
        self.r.maybe_flush();
        Ok(())
    }

    fn end(self) -> R {
        if self.lines == Some(true) && !self.first {
            let depth = self.r.depth;
            self.r.newline(depth);
        }
        self.r.out.push(']');
        Ok(())
    }
}

impl ser::SerializeTuple for Seq<'_, '_> {
    type Ok = ();
    type Error = RenderError;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> R {
        ser::SerializeSeq::end(self)
    }
}

impl ser::SerializeTupleStruct for Seq<'_, '_> {
    type Ok = ();
    type Error = RenderError;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        ser::SerializeSeq::serialize_element(self, value)
    }
    fn end(self) -> R {
        ser::SerializeSeq::end(self)
    }
}

/// An object being rendered: one member per line.
pub struct Obj<'a, 'o> {
    r: &'a mut Renderer<'o>,
    empty: bool,
}

impl Obj<'_, '_> {
    fn member_start(&mut self) {
        if !self.empty {
            self.r.comma();
        }
        self.empty = false;
        let depth = self.r.depth + 1;
        self.r.newline(depth);
    }
}

impl ser::SerializeMap for Obj<'_, '_> {
    type Ok = ();
    type Error = RenderError;

    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> R {
        self.member_start();
        key.serialize(KeyRenderer { out: self.r.out })?;
        self.r.out.push_str(": ");
        Ok(())
    }

    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> R {
        value.serialize(&mut self.r.child())
    }

    fn end(self) -> R {
        if !self.empty {
            let depth = self.r.depth;
            self.r.newline(depth);
        }
        self.r.out.push('}');
        Ok(())
    }
}

impl ser::SerializeStruct for Obj<'_, '_> {
    type Ok = ();
    type Error = RenderError;

    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, value: &T) -> R {
        self.member_start();
        push_string(self.r.out, key);
        self.r.out.push_str(": ");
        value.serialize(&mut self.r.child())
    }

    fn end(self) -> R {
        ser::SerializeMap::end(self)
    }
}

fn variant_error() -> RenderError {
    RenderError("tuple and struct enum variants are not part of the JSON models".into())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        id: u32,
        rows: Vec<[f32; 2]>,
        name: Option<&'static str>,
    }

    #[derive(Serialize)]
    struct Doc {
        version: u32,
        values: Vec<f32>,
        empty: Vec<u32>,
        items: Vec<Inner>,
        none: Vec<Inner>,
        obj: Empty,
    }

    #[derive(Serialize)]
    struct Empty {}

    #[test]
    fn inline_records_use_python_separators() {
        #[derive(Serialize)]
        struct Range {
            min: u32,
            max: Option<u32>,
            mean: f64,
        }
        #[derive(Serialize)]
        struct Stats {
            bytes: Inline<Range>,
            sizes: Inline<Vec<u32>>,
        }
        let s = Stats {
            bytes: Inline(Range {
                min: 1,
                max: None,
                mean: 2.5,
            }),
            sizes: Inline(vec![1, 2]),
        };
        assert_eq!(
            to_string(&s),
            "{\n \"bytes\": {\"min\": 1, \"max\": null, \"mean\": 2.5},\n \"sizes\": [1, 2]\n}\n"
        );
    }

    #[test]
    fn lines_and_run_time_objects() {
        #[derive(Serialize)]
        struct Tris {
            positions: Lines<Vec<[[f32; 2]; 2]>>,
            none: Lines<Vec<u32>>,
            inline: Inline<Lines<Vec<u32>>>,
            named: Object<&'static str, u32>,
            no_members: Object<&'static str, u32>,
        }
        let t = Tris {
            positions: Lines(vec![[[0.5, 1.0], [2.0, 3.0]], [[4.0, 5.0], [6.0, 7.0]]]),
            none: Lines(vec![]),
            inline: Inline(Lines(vec![1, 2])),
            named: Object(vec![("b", 1), ("a", 2)]),
            no_members: Object(vec![]),
        };
        assert_eq!(
            to_string(&t),
            "{\n \"positions\": [\n  [[0.5,1.0],[2.0,3.0]],\n  [[4.0,5.0],[6.0,7.0]]\n ],\n \"none\": [],\n \"inline\": [1, 2],\n \"named\": {\n  \"b\": 1,\n  \"a\": 2\n },\n \"no_members\": {}\n}\n"
        );
    }

    #[test]
    fn fragments_have_no_newline() {
        assert_eq!(fragment(&[1u32, 2, 3]), "[1,2,3]");
        assert_eq!(fragment("a\u{e9}"), "\"a\\u00e9\"");
        assert_eq!(fragment(&0.1f32), "0.10000000149011612");
    }

    #[test]
    fn layout_matches_the_vectors() {
        let d = Doc {
            version: 2,
            values: vec![0.1, -0.0, 1.0],
            empty: vec![],
            items: vec![
                Inner {
                    id: 1,
                    rows: vec![[1.5, 2.0], [0.25, f32::NAN]],
                    name: Some("a\"b"),
                },
                Inner {
                    id: 2,
                    rows: vec![],
                    name: None,
                },
            ],
            none: vec![],
            obj: Empty {},
        };
        let want = "{\n \"version\": 2,\n \"values\": [0.10000000149011612,-0.0,1.0],\n \"empty\": [],\n \"items\": [\n  {\n   \"id\": 1,\n   \"rows\": [[1.5,2.0],[0.25,NaN]],\n   \"name\": \"a\\\"b\"\n  },\n  {\n   \"id\": 2,\n   \"rows\": [],\n   \"name\": null\n  }\n ],\n \"none\": [],\n \"obj\": {}\n}\n";
        assert_eq!(to_string(&d), want);
    }
}
