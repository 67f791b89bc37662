//! The shape of a value from its first serializer call, which decides an array's layout.

use core::fmt::{self, Display};
use serde::ser::{self, Serialize};

/// What a value looks like from its first serializer call: enough to lay out an array.
#[derive(Debug)]
pub(super) enum Shape {
    Object,
    Other,
}

impl Display for Shape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{self:?}")
    }
}

impl std::error::Error for Shape {}

impl ser::Error for Shape {
    fn custom<T: Display>(_: T) -> Self {
        Shape::Other
    }
}

/// A serializer that stops at the first call and reports the value's shape (as its "error").
pub(super) struct Probe;

type P = Result<(), Shape>;

impl ser::Serializer for Probe {
    type Ok = ();
    type Error = Shape;
    type SerializeSeq = ser::Impossible<(), Shape>;
    type SerializeTuple = ser::Impossible<(), Shape>;
    type SerializeTupleStruct = ser::Impossible<(), Shape>;
    type SerializeTupleVariant = ser::Impossible<(), Shape>;
    type SerializeMap = ser::Impossible<(), Shape>;
    type SerializeStruct = ser::Impossible<(), Shape>;
    type SerializeStructVariant = ser::Impossible<(), Shape>;

    fn serialize_bool(self, _: bool) -> P {
        Err(Shape::Other)
    }
    fn serialize_i8(self, _: i8) -> P {
        Err(Shape::Other)
    }
    fn serialize_i16(self, _: i16) -> P {
        Err(Shape::Other)
    }
    fn serialize_i32(self, _: i32) -> P {
        Err(Shape::Other)
    }
    fn serialize_i64(self, _: i64) -> P {
        Err(Shape::Other)
    }
    fn serialize_u8(self, _: u8) -> P {
        Err(Shape::Other)
    }
    fn serialize_u16(self, _: u16) -> P {
        Err(Shape::Other)
    }
    fn serialize_u32(self, _: u32) -> P {
        Err(Shape::Other)
    }
    fn serialize_u64(self, _: u64) -> P {
        Err(Shape::Other)
    }
    fn serialize_f32(self, _: f32) -> P {
        Err(Shape::Other)
    }
    fn serialize_f64(self, _: f64) -> P {
        Err(Shape::Other)
    }
    fn serialize_char(self, _: char) -> P {
        Err(Shape::Other)
    }
    fn serialize_str(self, _: &str) -> P {
        Err(Shape::Other)
    }
    fn serialize_bytes(self, _: &[u8]) -> P {
        Err(Shape::Other)
    }
    fn serialize_none(self) -> P {
        Err(Shape::Other)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> P {
        v.serialize(self)
    }
    fn serialize_unit(self) -> P {
        Err(Shape::Other)
    }
    fn serialize_unit_struct(self, _: &'static str) -> P {
        Err(Shape::Other)
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> P {
        Err(Shape::Other)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> P {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> P {
        Err(Shape::Object)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Shape> {
        Err(Shape::Other)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Shape> {
        Err(Shape::Other)
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Shape> {
        Err(Shape::Other)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Shape> {
        Err(Shape::Object)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Shape> {
        Err(Shape::Object)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, Shape> {
        Err(Shape::Object)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Shape> {
        Err(Shape::Object)
    }
}
