//! MP1 compressed blocks (§1.7): `u32 size` + a zlib stream.

use super::*;

/// Largest accepted ratio of a compressed block's stored uncompressed size to the block's length.
///
/// Deflate cannot expand data by more than about 1032:1 (a 258-byte match costs at least two
/// bits), so no valid stream exceeds this; a larger prefix is an absurd size and is rejected
/// before anything is allocated for it.
pub const MAX_INFLATE_RATIO: u64 = 1032;

/// A compressed block without padding: `u32 uncompressed size` then a zlib stream (level 9,
/// header `78 DA`), as §1.7 describes.
pub fn compress_block(data: &[u8]) -> Result<Vec<u8>> {
    let len = u32::try_from(data.len())
        .map_err(|_| Error::InvalidInput("a resource of 4 GiB or more".into()))?;
    let mut out = Vec::with_capacity(data.len() / 2 + 64);
    out.extend_from_slice(&len.to_be_bytes());
    let mut enc = flate2::write::ZlibEncoder::new(out, flate2::Compression::best());
    let io = |e: std::io::Error| Error::InvalidInput(format!("zlib compression failed: {e}"));
    enc.write_all(data).map_err(io)?;
    enc.finish().map_err(io)
}

/// Inflates a compressed block (`u32 size`, zlib stream, padding) found at file offset `at`.
///
/// Never allocates more than the stored size, and rejects a size above [`MAX_INFLATE_RATIO`]
/// times the block length before allocating. The stream must be zlib-wrapped (raw deflate and
/// gzip are refused, as by the engine), its Adler-32 must match, and it must inflate to exactly
/// the stored size.
pub fn inflate_block(block: &[u8], at: usize) -> Result<Vec<u8>> {
    let mut r = ByteReader::new(block);
    let size = r.u32("decompressed size").map_err(|e| match e {
        Error::UnexpectedEof {
            field,
            needed,
            available,
            ..
        } => Error::UnexpectedEof {
            field,
            offset: at,
            needed,
            available,
        },
        other => other,
    })?;
    let stream = r.rest();
    let limit = (block.len() as u64).saturating_mul(MAX_INFLATE_RATIO);
    if u64::from(size) > limit {
        return Err(Error::BadValue {
            field: "decompressed size",
            offset: at,
            reason: format!(
                "{size} bytes from a {}-byte block is beyond the {MAX_INFLATE_RATIO}:1 that \
                 deflate can reach",
                block.len()
            ),
        });
    }
    let size = size as usize;
    let mut out = vec![0u8; size];
    let mut d = flate2::Decompress::new(true);
    let mut spare = [0u8; 1];
    let bad = |reason: String| Error::BadValue {
        field: "zlib stream",
        offset: at + 4,
        reason,
    };
    loop {
        let in_pos = usize::try_from(d.total_in()).unwrap_or(usize::MAX);
        let out_pos = usize::try_from(d.total_out()).unwrap_or(usize::MAX);
        let input = stream.get(in_pos..).unwrap_or(&[]);
        // Once the prefix's bytes are all out, one spare byte tells "ends here" from "too long".
        let full = out_pos >= size;
        let dst: &mut [u8] = if full {
            &mut spare
        } else {
            out.get_mut(out_pos..).unwrap_or(&mut [])
        };
        let status = d
            .decompress(input, dst, flate2::FlushDecompress::Finish)
            .map_err(|e| bad(format!("invalid zlib data: {e}")))?;
        if full && d.total_out() > size as u64 {
            return Err(bad(format!(
                "the stream inflates to more than the {size} bytes the prefix gives"
            )));
        }
        if status == flate2::Status::StreamEnd {
            break;
        }
        let progressed = d.total_in() as usize != in_pos || d.total_out() as usize != out_pos;
        if !progressed {
            return Err(bad(format!(
                "the stream ends before its end marker (after {} of {size} bytes)",
                d.total_out()
            )));
        }
    }
    let got = d.total_out();
    if got != size as u64 {
        return Err(Error::BadValue {
            field: "decompressed size",
            offset: at,
            reason: format!("the prefix gives {size} bytes, but the stream inflates to {got}"),
        });
    }
    Ok(out)
}
