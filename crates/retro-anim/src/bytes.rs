//! A checked big-endian byte cursor and a matching writer.

use crate::error::{Error, Result};

/// Cursor over a byte slice. Every read is bounds-checked and reports the field name and offset.
#[derive(Debug, Clone)]
pub struct ByteReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    /// Starts reading at the beginning of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        ByteReader { data, pos: 0 }
    }

    /// Current byte offset.
    pub fn offset(&self) -> usize {
        self.pos
    }

    /// Bytes left to read.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    /// Takes the next `n` bytes.
    pub fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8]> {
        if n > self.remaining() {
            return Err(Error::UnexpectedEof {
                field,
                offset: self.pos,
                needed: n,
                available: self.remaining(),
            });
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// Takes everything that is left.
    pub fn rest(&mut self) -> &'a [u8] {
        let s = &self.data[self.pos..];
        self.pos = self.data.len();
        s
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N]> {
        let s = self.take(N, field)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// Reads a u8.
    pub fn u8(&mut self, field: &'static str) -> Result<u8> {
        Ok(self.array::<1>(field)?[0])
    }

    /// Reads a big-endian u16.
    pub fn u16(&mut self, field: &'static str) -> Result<u16> {
        Ok(u16::from_be_bytes(self.array(field)?))
    }

    /// Reads a big-endian i16.
    pub fn i16(&mut self, field: &'static str) -> Result<i16> {
        Ok(i16::from_be_bytes(self.array(field)?))
    }

    /// Reads a big-endian u32.
    pub fn u32(&mut self, field: &'static str) -> Result<u32> {
        Ok(u32::from_be_bytes(self.array(field)?))
    }

    /// Reads a big-endian i32.
    pub fn i32(&mut self, field: &'static str) -> Result<i32> {
        Ok(i32::from_be_bytes(self.array(field)?))
    }

    /// Reads a big-endian f32, keeping its exact bit pattern.
    pub fn f32(&mut self, field: &'static str) -> Result<f32> {
        Ok(f32::from_bits(self.u32(field)?))
    }

    /// Reads a NUL-terminated string (the NUL is consumed, not returned).
    pub fn cstring(&mut self, field: &'static str) -> Result<Vec<u8>> {
        let rest = &self.data[self.pos..];
        match rest.iter().position(|&b| b == 0) {
            Some(n) => {
                let s = rest[..n].to_vec();
                self.pos += n + 1;
                Ok(s)
            }
            None => Err(Error::UnexpectedEof {
                field,
                offset: self.pos,
                needed: rest.len() + 1,
                available: rest.len(),
            }),
        }
    }

    /// Reads a u32 count of elements of `elem_size` bytes each and checks that the remaining
    /// input can hold them, so that callers can allocate for the count safely.
    pub fn count(&mut self, field: &'static str, elem_size: usize) -> Result<usize> {
        let offset = self.pos;
        let count = self.u32(field)?;
        self.check_count(field, offset, u64::from(count), elem_size)?;
        Ok(count as usize)
    }

    /// A u32 count, checked as [`ByteReader::count`] does against `elem_size` (the smallest
    /// size of one item), then that many items read by `item`.
    pub fn list<T>(
        &mut self,
        field: &'static str,
        elem_size: usize,
        mut item: impl FnMut(&mut Self) -> Result<T>,
    ) -> Result<Vec<T>> {
        let n = self.count(field, elem_size)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(item(self)?);
        }
        Ok(v)
    }

    /// A u32 count and that many u32s ([`ByteReader::list`] of [`ByteReader::u32`]).
    pub fn u32_list(&mut self, count: &'static str, elem: &'static str) -> Result<Vec<u32>> {
        self.list(count, 4, |r| r.u32(elem))
    }

    /// Checks a count read earlier at `offset` against the remaining input.
    pub fn check_count(
        &self,
        field: &'static str,
        offset: usize,
        count: u64,
        elem_size: usize,
    ) -> Result<()> {
        let max = self
            .remaining()
            .checked_div(elem_size)
            .map_or(u64::MAX, |m| m as u64);
        if count > max {
            return Err(Error::CountTooLarge {
                field,
                offset,
                count,
                max,
            });
        }
        Ok(())
    }
}

/// Appends big-endian values to a byte vector.
#[derive(Debug, Default, Clone)]
pub struct ByteWriter {
    buf: Vec<u8>,
}

impl ByteWriter {
    /// An empty writer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes written so far.
    pub fn len(&self) -> usize {
        self.buf.len()
    }

    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }

    /// Appends raw bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }

    /// Appends a u8.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// Appends a big-endian u16.
    pub fn u16(&mut self, v: u16) {
        self.bytes(&v.to_be_bytes());
    }

    /// Appends a big-endian i16.
    pub fn i16(&mut self, v: i16) {
        self.bytes(&v.to_be_bytes());
    }

    /// Appends a big-endian u32.
    pub fn u32(&mut self, v: u32) {
        self.bytes(&v.to_be_bytes());
    }

    /// Appends a big-endian i32.
    pub fn i32(&mut self, v: i32) {
        self.bytes(&v.to_be_bytes());
    }

    /// Appends a big-endian f32 with its exact bit pattern.
    pub fn f32(&mut self, v: f32) {
        self.u32(v.to_bits());
    }

    /// Appends a string and its NUL terminator.
    pub fn cstring(&mut self, s: &[u8]) {
        self.bytes(s);
        self.u8(0);
    }

    /// Overwrites a u32 written earlier at `pos` (for sizes known only at the end).
    pub fn patch_u32(&mut self, pos: usize, v: u32) {
        if let Some(dst) = self.buf.get_mut(pos..pos + 4) {
            dst.copy_from_slice(&v.to_be_bytes());
        }
    }

    /// The bytes written.
    pub fn into_vec(self) -> Vec<u8> {
        self.buf
    }
}
