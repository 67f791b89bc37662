//! Map keys for the renderer: strings, or integers written as strings (as JSON requires).

use super::render::{RenderError, R};
use crate::text::push_string;
use serde::ser::{self, Serialize};

/// Map keys: strings, or integers written as strings (as JSON requires).
pub(super) struct KeyRenderer<'o> {
    pub(super) out: &'o mut String,
}

impl KeyRenderer<'_> {
    fn int(self, v: impl itoa::Integer) -> R {
        push_string(self.out, itoa::Buffer::new().format(v));
        Ok(())
    }
}

fn key_error() -> RenderError {
    RenderError("a JSON object key must be a string or an integer".into())
}

impl ser::Serializer for KeyRenderer<'_> {
    type Ok = ();
    type Error = RenderError;
    type SerializeSeq = ser::Impossible<(), RenderError>;
    type SerializeTuple = ser::Impossible<(), RenderError>;
    type SerializeTupleStruct = ser::Impossible<(), RenderError>;
    type SerializeTupleVariant = ser::Impossible<(), RenderError>;
    type SerializeMap = ser::Impossible<(), RenderError>;
    type SerializeStruct = ser::Impossible<(), RenderError>;
    type SerializeStructVariant = ser::Impossible<(), RenderError>;

    fn serialize_str(self, v: &str) -> R {
        push_string(self.out, v);
        Ok(())
    }
    fn serialize_char(self, v: char) -> R {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> R {
        self.serialize_str(variant)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> R {
        v.serialize(self)
    }
    fn serialize_i8(self, v: i8) -> R {
        self.int(v)
    }
    fn serialize_i16(self, v: i16) -> R {
        self.int(v)
    }
    fn serialize_i32(self, v: i32) -> R {
        self.int(v)
    }
    fn serialize_i64(self, v: i64) -> R {
        self.int(v)
    }
    fn serialize_u8(self, v: u8) -> R {
        self.int(v)
    }
    fn serialize_u16(self, v: u16) -> R {
        self.int(v)
    }
    fn serialize_u32(self, v: u32) -> R {
        self.int(v)
    }
    fn serialize_u64(self, v: u64) -> R {
        self.int(v)
    }
    fn serialize_bool(self, _: bool) -> R {
        Err(key_error())
    }
    fn serialize_f32(self, _: f32) -> R {
        Err(key_error())
    }
    fn serialize_f64(self, _: f64) -> R {
        Err(key_error())
    }
    fn serialize_bytes(self, _: &[u8]) -> R {
        Err(key_error())
    }
    fn serialize_none(self) -> R {
        Err(key_error())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> R {
        Err(key_error())
    }
    fn serialize_unit(self) -> R {
        Err(key_error())
    }
    fn serialize_unit_struct(self, _: &'static str) -> R {
        Err(key_error())
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> R {
        Err(key_error())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RenderError> {
        Err(key_error())
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RenderError> {
        Err(key_error())
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RenderError> {
        Err(key_error())
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RenderError> {
        Err(key_error())
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RenderError> {
        Err(key_error())
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, RenderError> {
        Err(key_error())
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RenderError> {
        Err(key_error())
    }
}
