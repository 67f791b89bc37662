//! MP2 compressed blocks (§2.2): `u32 size`, then one LZO1X segment per 0x4000-byte piece of
//! the resource (`u16 length` + a complete stream), then 0xFF padding.
//!
//! The reader is strict where the engine is not (DEC2's `lzo1x_decompress` checks no bounds):
//! every segment must lie inside its block, decode without an input or output overrun or a
//! match reaching before its start, end with its end marker and nothing after it, and give
//! exactly its piece; the bytes after the last segment must be 0xFF. Output grows only as
//! segments decode, and a prefix that more pieces than the block could hold is refused before
//! anything is allocated. The writer compresses each piece with `lzokay-native` (the port of
//! lzokay, the compressor the vectors and PrimeWorldEditor use), never writes a raw segment,
//! and decodes what it wrote before returning it.

use super::*;

/// Bytes of one piece: the resource is cut into pieces of this size, the last one shorter.
pub const PIECE_SIZE: usize = 0x4000;

/// The smallest segment that gives at least one byte: a 2-byte length, one literal opcode,
/// the literal and the 3-byte end marker.
const MIN_SEGMENT: usize = 2 + 5;

/// One stored segment of a compressed MP2 block (with the `json` feature it serializes as its
/// member of the PAK listing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct Segment {
    /// The stored u16 length of the LZO stream.
    pub length: u16,
    /// Bytes the stream decodes to (its piece).
    pub decompressed: usize,
}

/// A decoded MP2 block: the resource and its segments.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LzoBlock {
    /// The resource bytes (exactly the prefix's size).
    pub data: Vec<u8>,
    /// The segments in order.
    pub segments: Vec<Segment>,
}

/// Decodes a compressed MP2 block (`u32 size`, segments, padding) found at file offset `at`.
pub fn decompress_lzo_block(block: &[u8], at: usize) -> Result<LzoBlock> {
    let Some(prefix) = block.get(..4) else {
        return Err(Error::UnexpectedEof {
            field: "decompressed size",
            offset: at,
            needed: 4,
            available: block.len(),
        });
    };
    let size = u32::from_be_bytes([prefix[0], prefix[1], prefix[2], prefix[3]]) as usize;
    let pieces = size.div_ceil(PIECE_SIZE);
    let room = (block.len() - 4) / MIN_SEGMENT;
    if pieces > room {
        return Err(Error::BadValue {
            field: "decompressed size",
            offset: at,
            reason: format!(
                "{size} bytes need {pieces} LZO segments of 0x4000-byte pieces, but the \
                 {}-byte block holds at most {room}",
                block.len()
            ),
        });
    }
    let mut data = Vec::new();
    let mut segments = Vec::with_capacity(pieces);
    let mut pos = 4usize;
    for k in 0..pieces {
        let len_at = at + pos;
        let length = match block.get(pos..pos + 2) {
            Some(&[a, b]) => u16::from_be_bytes([a, b]),
            _ => {
                return Err(Error::Inconsistent {
                    field: "LZO segment length",
                    offset: len_at,
                    reason: format!(
                        "segment {k} of {pieces}: its length runs past the end of the \
                         {}-byte block",
                        block.len()
                    ),
                })
            }
        };
        if length == 0 {
            return Err(Error::BadValue {
                field: "LZO segment length",
                offset: len_at,
                reason: format!("segment {k} of {pieces} has length 0"),
            });
        }
        if length & 0x8000 != 0 {
            return Err(Error::BadValue {
                field: "LZO segment length",
                offset: len_at,
                reason: format!(
                    "segment {k} of {pieces}: length 0x{length:04X} has bit 15 set, a raw \
                     (negative-length) segment; the game reads PAK segment lengths unsigned and \
                     decodes every segment as LZO (raw segments exist only inside MREA data)"
                ),
            });
        }
        let body = pos + 2;
        let Some(stream) = block.get(body..body + usize::from(length)) else {
            return Err(Error::Inconsistent {
                field: "LZO segment length",
                offset: len_at,
                reason: format!(
                    "segment {k} of {pieces} (0x{length:04X} bytes at 0x{:X}) runs past the end \
                     of its {}-byte block",
                    at + body,
                    block.len()
                ),
            });
        };
        let piece = (size - k * PIECE_SIZE).min(PIECE_SIZE);
        let before = data.len();
        decode_stream(stream, &mut data, piece, at + body).map_err(|e| in_segment(e, k))?;
        let got = data.len() - before;
        if got != piece {
            return Err(Error::Inconsistent {
                field: "decompressed size",
                offset: at,
                reason: format!(
                    "segment {k} (at 0x{len_at:X}) decodes to {got} bytes, but its piece of the \
                     {size}-byte resource is {piece}"
                ),
            });
        }
        segments.push(Segment {
            length,
            decompressed: got,
        });
        pos = body + usize::from(length);
    }
    if let Some(i) = block
        .get(pos..)
        .and_then(|t| t.iter().position(|&b| b != 0xFF))
    {
        return Err(Error::BadValue {
            field: "LZO block padding",
            offset: at + pos + i,
            reason: format!(
                "byte 0x{:02X} after the last of {pieces} segments; only 0xFF padding may follow",
                block[pos + i]
            ),
        });
    }
    Ok(LzoBlock { data, segments })
}

fn in_segment(e: Error, k: usize) -> Error {
    e.within(&format!("segment {k}"))
}

/// Decodes one LZO1X stream (§2.2.1) starting at file offset `at`, appending at most `limit`
/// bytes to `out`. Matches may not reach before the bytes this stream produced. The stream must
/// end with its end marker and hold nothing after it.
pub fn decode_stream(input: &[u8], out: &mut Vec<u8>, limit: usize, at: usize) -> Result<()> {
    Decoder {
        input,
        ip: 0,
        out,
        base: 0,
        limit,
        at,
    }
    .run()
}

struct Decoder<'a, 'o> {
    input: &'a [u8],
    ip: usize,
    out: &'o mut Vec<u8>,
    base: usize,
    limit: usize,
    at: usize,
}

/// What the next instruction byte below 16 means.
#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    /// A literal run (start, or after a match without trailing literals).
    Start,
    /// A 3-byte match at distance 0x801 and up (after a literal run).
    AfterRun,
    /// A 2-byte match (after a match's or the first byte's 1–3 trailing literals).
    AfterShort,
}

impl Decoder<'_, '_> {
    fn bad(&self, at: usize, reason: String) -> Error {
        Error::BadValue {
            field: "LZO stream",
            offset: self.at + at,
            reason,
        }
    }

    fn byte(&mut self) -> Result<u8> {
        let b = self.input.get(self.ip).copied().ok_or_else(|| {
            self.bad(
                self.ip,
                format!(
                    "the {}-byte stream ends inside an instruction (no end marker)",
                    self.input.len()
                ),
            )
        })?;
        self.ip += 1;
        Ok(b)
    }

    fn le16(&mut self) -> Result<usize> {
        let lo = self.byte()?;
        let hi = self.byte()?;
        Ok(usize::from(u16::from_le_bytes([lo, hi])))
    }

    /// `base + 255·z + x` for `z` zero bytes then a non-zero `x`.
    fn long_length(&mut self, base: usize) -> Result<usize> {
        let mut n = base;
        loop {
            let b = self.byte()?;
            if b != 0 {
                return Ok(n + usize::from(b));
            }
            n += 255;
            // No piece needs a run this long; stop before the count grows without bound.
            if n > self.limit + 255 {
                return Err(self.bad(self.ip, "a length far beyond the piece".into()));
            }
        }
    }

    fn produced(&self) -> usize {
        self.out.len() - self.base
    }

    fn room(&self, n: usize, what: &str) -> Result<()> {
        if self.produced() + n > self.limit {
            return Err(self.bad(
                self.ip,
                format!(
                    "{what} of {n} bytes overruns the {}-byte piece (after {} bytes)",
                    self.limit,
                    self.produced()
                ),
            ));
        }
        Ok(())
    }

    fn literals(&mut self, n: usize) -> Result<()> {
        self.room(n, "a literal run")?;
        let Some(src) = self.input.get(self.ip..self.ip + n) else {
            return Err(self.bad(
                self.ip,
                format!(
                    "a literal run of {n} bytes runs past the end of the {}-byte stream",
                    self.input.len()
                ),
            ));
        };
        self.out.extend_from_slice(src);
        self.ip += n;
        Ok(())
    }

    fn copy_match(&mut self, op_at: usize, distance: usize, len: usize) -> Result<()> {
        if distance > self.produced() {
            return Err(self.bad(
                op_at,
                format!(
                    "a match at distance {distance} reaches before the start of the output \
                     ({} bytes so far)",
                    self.produced()
                ),
            ));
        }
        self.room(len, "a match")?;
        let start = self.out.len() - distance;
        // Byte by byte: a match may overlap the bytes it produces.
        for i in 0..len {
            let b = self.out[start + i];
            self.out.push(b);
        }
        Ok(())
    }

    fn run(mut self) -> Result<()> {
        self.base = self.out.len();
        let mut state = State::Start;
        if let Some(&first) = self.input.first() {
            if first > 17 {
                self.ip = 1;
                let n = usize::from(first - 17);
                self.literals(n)?;
                state = if n < 4 {
                    State::AfterShort
                } else {
                    State::AfterRun
                };
            }
        }
        loop {
            let op_at = self.ip;
            let t = self.byte()?;
            let trailing_from;
            if t < 16 {
                match state {
                    State::Start => {
                        let n = if t == 0 {
                            self.long_length(15)? + 3
                        } else {
                            usize::from(t) + 3
                        };
                        self.literals(n)?;
                        state = State::AfterRun;
                        continue;
                    }
                    State::AfterRun => {
                        let b = self.byte()?;
                        let d = 1 + 0x800 + usize::from(t >> 2) + (usize::from(b) << 2);
                        self.copy_match(op_at, d, 3)?;
                    }
                    State::AfterShort => {
                        let b = self.byte()?;
                        let d = 1 + usize::from(t >> 2) + (usize::from(b) << 2);
                        self.copy_match(op_at, d, 2)?;
                    }
                }
                trailing_from = t;
            } else if t >= 64 {
                let b = self.byte()?;
                let len = usize::from(t >> 5) + 1;
                let d = 1 + usize::from((t >> 2) & 7) + (usize::from(b) << 3);
                self.copy_match(op_at, d, len)?;
                trailing_from = t;
            } else if t >= 32 {
                let len = if t & 31 == 0 {
                    self.long_length(31)? + 2
                } else {
                    usize::from(t & 31) + 2
                };
                let first = self.input.get(self.ip).copied().unwrap_or(0);
                let d = 1 + (self.le16()? >> 2);
                self.copy_match(op_at, d, len)?;
                trailing_from = first;
            } else {
                let len = if t & 7 == 0 {
                    self.long_length(7)? + 2
                } else {
                    usize::from(t & 7) + 2
                };
                let first = self.input.get(self.ip).copied().unwrap_or(0);
                let d = 0x4000 + (usize::from(t & 8) << 11) + (self.le16()? >> 2);
                if d == 0x4000 {
                    if self.ip != self.input.len() {
                        return Err(self.bad(
                            self.ip,
                            format!("{} bytes follow the end marker", self.input.len() - self.ip),
                        ));
                    }
                    return Ok(());
                }
                self.copy_match(op_at, d, len)?;
                trailing_from = first;
            }
            let n = usize::from(trailing_from & 3);
            if n == 0 {
                state = State::Start;
            } else {
                self.literals(n)?;
                state = State::AfterShort;
            }
        }
    }
}

/// A compressed MP2 block without padding: `u32 size`, then each 0x4000-byte piece as one
/// LZO1X segment (never a raw one). Fails if the compressor fails or its output does not decode
/// back to the piece.
pub fn compress_lzo_block(data: &[u8]) -> Result<Vec<u8>> {
    let len = u32::try_from(data.len())
        .map_err(|_| Error::InvalidInput("a resource of 4 GiB or more".into()))?;
    let mut out = Vec::with_capacity(data.len() / 2 + 64);
    out.extend_from_slice(&len.to_be_bytes());
    let mut check = Vec::with_capacity(PIECE_SIZE);
    for (k, piece) in data.chunks(PIECE_SIZE).enumerate() {
        let stream = lzokay_native::compress(piece)
            .map_err(|e| Error::InvalidInput(format!("LZO compression of piece {k}: {e}")))?;
        let length = u16::try_from(stream.len())
            .ok()
            .filter(|l| l & 0x8000 == 0)
            .ok_or_else(|| {
                Error::InvalidInput(format!(
                    "piece {k} compresses to {} bytes, too long for a segment",
                    stream.len()
                ))
            })?;
        check.clear();
        decode_stream(&stream, &mut check, piece.len(), 0)?;
        if check != piece {
            return Err(Error::InvalidInput(format!(
                "the LZO compressor's output for piece {k} does not decode back to it"
            )));
        }
        out.extend_from_slice(&length.to_be_bytes());
        out.extend_from_slice(&stream);
    }
    Ok(out)
}

/// Whether `block` starts like a compressed MP2 block: its first segment is a complete LZO
/// stream that gives its piece (used to tell the games' PAKs apart).
pub fn looks_like_lzo_block(block: &[u8]) -> bool {
    let Some(&[a, b, c, d, e, f]) = block.get(..6) else {
        return false;
    };
    let size = u32::from_be_bytes([a, b, c, d]) as usize;
    let length = usize::from(u16::from_be_bytes([e, f]));
    let Some(stream) = block.get(6..6 + length) else {
        return false;
    };
    let piece = size.min(PIECE_SIZE);
    let mut out = Vec::new();
    piece > 0 && decode_stream(stream, &mut out, piece, 0).is_ok() && out.len() == piece
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(stream: &[u8], limit: usize) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        decode_stream(stream, &mut out, limit, 0)?;
        Ok(out)
    }

    #[test]
    fn literal_only_streams() {
        assert_eq!(decode(b"\x19Echoes!!\x11\x00\x00", 8).unwrap(), b"Echoes!!");
        // 300 literals: 00, (300 - 18) = 255 + 27 → one zero byte, then 27.
        let data: Vec<u8> = (0..300u32).map(|i| i as u8).collect();
        let mut s = vec![0x00, 0x00, 27];
        s.extend_from_slice(&data);
        s.extend_from_slice(&[0x11, 0, 0]);
        assert_eq!(decode(&s, 300).unwrap(), data);
    }

    #[test]
    fn broken_streams_name_their_offset() {
        // No end marker.
        let e = decode(b"\x19Echoes!!", 8).unwrap_err();
        assert!(matches!(e, Error::BadValue { offset: 9, .. }), "{e}");
        // Input after the end marker.
        let e = decode(b"\x19Echoes!!\x11\x00\x00\xFF", 8).unwrap_err();
        assert!(matches!(e, Error::BadValue { offset: 12, .. }), "{e}");
        // Output beyond the piece.
        assert!(decode(b"\x19Echoes!!\x11\x00\x00", 7).is_err());
        // A match before the start: M2 at distance 1 with no output.
        let e = decode(b"\x12A\x40\x00\x11\x00\x00", 20);
        assert!(e.is_ok());
        let e = decode(b"\x12A\x44\x00\x11\x00\x00", 20).unwrap_err();
        assert!(matches!(e, Error::BadValue { offset: 2, .. }), "{e}");
    }

    #[test]
    fn overlapping_match_repeats() {
        // "A" then M2 length 3 at distance 1 → "AAAA".
        assert_eq!(decode(b"\x12A\x40\x00\x11\x00\x00", 4).unwrap(), b"AAAA");
    }

    #[test]
    fn compressor_round_trips_every_piece_shape() {
        let mut data: Vec<u8> = (0..0x9000u32).map(|i| (i * 7 % 13) as u8).collect();
        data.extend((0..0x400u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8));
        for len in [1, 8, 0x3FFF, 0x4000, 0x4001, 0x8000, data.len()] {
            let block = compress_lzo_block(&data[..len]).unwrap();
            let back = decompress_lzo_block(&block, 0).unwrap();
            assert_eq!(back.data, &data[..len]);
            assert_eq!(back.segments.len(), len.div_ceil(PIECE_SIZE));
            assert!(looks_like_lzo_block(&block));
        }
        let empty = compress_lzo_block(&[]).unwrap();
        assert_eq!(empty, [0, 0, 0, 0]);
        assert!(decompress_lzo_block(&empty, 0).unwrap().data.is_empty());
    }

    #[test]
    fn absurd_prefix_fails_before_decoding() {
        let mut block = compress_lzo_block(b"Echoes!!").unwrap();
        block[..4].copy_from_slice(&u32::MAX.to_be_bytes());
        let e = decompress_lzo_block(&block, 0x40).unwrap_err();
        assert!(
            matches!(
                e,
                Error::BadValue {
                    field: "decompressed size",
                    offset: 0x40,
                    ..
                }
            ),
            "{e}"
        );
    }
}
