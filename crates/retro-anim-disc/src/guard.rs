//! Checks of a container header before nod reads it: nod sizes tables and buffers by header
//! fields (GCZ block counts, CISO and WIA/RVZ block sizes, WBFS shifts, TGC section sizes, WIA/RVZ
//! table sizes) and allocates them before it reads, so a damaged header would make it allocate
//! gigabytes for a file of a few bytes. Each field is checked against the file's length (what
//! the bytes can hold) or the largest value a real disc image uses.
//!
//! WIA/RVZ images are also read through [`Guarded`], which refuses a group whose zstd frame
//! declares more output than a chunk holds (nod allocates the declared size first). Not
//! covered: a group's stored size in the compressed group table, which nod decompresses
//! itself; a damaged one can still make nod allocate up to 2 GiB (zeroed, so not backed by
//! memory until written) before its read past the end of the file fails.

use crate::DiscError;

/// The largest block (chunk) size accepted: Dolphin writes RVZ chunks of 32 KiB to 2 MiB and
/// WIA chunks of 2 MiB multiples, CISO and GCZ blocks of 32 KiB to 2 MiB.
pub const MAX_BLOCK_SIZE: u64 = 16 << 20;
/// Sectors of a dual-layer Wii disc, the largest image there is.
const MAX_SECTORS: u64 = 8_511_160_320 / 0x8000;

fn be32(h: &[u8], at: usize) -> u64 {
    h.get(at..at + 4).map_or(0, |b| {
        u64::from(u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    })
}

fn le32(h: &[u8], at: usize) -> u64 {
    h.get(at..at + 4).map_or(0, |b| {
        u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    })
}

fn be64(h: &[u8], at: usize) -> u64 {
    h.get(at..at + 8).map_or(0, |b| {
        u64::from_be_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
    })
}

fn bad(field: &'static str, offset: u64, reason: String) -> DiscError {
    DiscError::BadField {
        field,
        offset,
        reason,
    }
}

fn at_most(
    field: &'static str,
    offset: u64,
    value: u64,
    max: u64,
    why: &str,
) -> Result<(), DiscError> {
    if value > max {
        return Err(bad(
            field,
            offset,
            format!("{value} is more than {why} ({max})"),
        ));
    }
    Ok(())
}

fn le64(h: &[u8], at: usize) -> u64 {
    h.get(at..at + 8).map_or(0, |b| {
        u64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]])
    })
}

/// A block size must be a whole number of 32 KiB sectors (nod divides by it).
fn sectors(field: &'static str, offset: u64, size: u64) -> Result<(), DiscError> {
    if size == 0 || size % 0x8000 != 0 {
        return Err(bad(
            field,
            offset,
            format!("{size} is not a multiple of 32 KiB"),
        ));
    }
    Ok(())
}

/// Checks the header `head` (the file's first bytes, at least 0x200 when the file has them) of
/// a container of `len` bytes; `read(offset, len)` reads more of the file where a table must
/// be looked at (only for lengths the file holds).
pub(crate) fn check(
    head: &[u8],
    len: u64,
    read: &mut dyn FnMut(u64, u64) -> Result<Vec<u8>, DiscError>,
) -> Result<(), DiscError> {
    let file = "the file's size";
    match head.get(..4) {
        // GCZ (little-endian): block size at 0x18, block count at 0x1C, then per block a u64
        // pointer and a u32 hash.
        Some([0x01, 0xC0, 0x0B, 0xB1]) => {
            let size = le32(head, 0x18);
            sectors("GCZ block size", 0x18, size)?;
            at_most("GCZ block size", 0x18, size, MAX_BLOCK_SIZE, "any GCZ uses")?;
            let count = le32(head, 0x1C);
            at_most("GCZ block count", 0x1C, 32 + count * 12, len, file)?;
            // Each block's size is the next pointer minus its own (the last: the compressed
            // size at 0x08), with bit 63 marking a stored block: they must not decrease.
            let map = read(32, count * 8)?;
            let mut prev = 0u64;
            let end = le64(head, 0x08);
            for (i, p) in map
                .chunks_exact(8)
                .map(|b| le64(b, 0) & !(1 << 63))
                .chain([end & !(1 << 63)])
                .enumerate()
            {
                if p < prev {
                    return Err(bad(
                        "GCZ block pointer",
                        32 + i as u64 * 8,
                        format!(
                            "block {i} starts at 0x{p:X}, before the block before it (0x{prev:X})"
                        ),
                    ));
                }
                prev = p;
            }
            Ok(())
        }
        // CISO (little-endian): block size at 4.
        Some(b"CISO") => {
            let size = le32(head, 4);
            sectors("CISO block size", 4, size)?;
            at_most("CISO block size", 4, size, MAX_BLOCK_SIZE, "any CISO uses")
        }
        // WBFS: sector size 1 << head[8], block size 1 << head[9].
        Some(b"WBFS") => {
            let (s, b) = (
                head.get(8).copied().unwrap_or(0),
                head.get(9).copied().unwrap_or(0),
            );
            if !(9..=24).contains(&s) {
                return Err(bad("WBFS sector size shift", 8, format!("{s} (9 to 24)")));
            }
            if !(15..=24).contains(&b) {
                return Err(bad("WBFS block size shift", 9, format!("{b} (15 to 24)")));
            }
            // nod compares the sector count with the (possibly split) file's size itself.
            Ok(())
        }
        // TGC: the DOL and FST sizes nod reads whole.
        Some([0xAE, 0x0F, 0x38, 0xA2]) => {
            at_most("TGC FST size", 0x14, be32(head, 0x14), len, file)?;
            at_most("TGC DOL size", 0x20, be32(head, 0x20), len, file)
        }
        // WIA / RVZ: the file header (0x48 bytes), then the disc struct.
        Some(b"WIA\x01") | Some(b"RVZ\x01") => {
            let disc_size = be32(head, 0x0C);
            at_most("WIA/RVZ disc struct size", 0x0C, disc_size, len, file)?;
            let d = 0x48;
            let chunk = be32(head, d + 0x0C);
            at_most(
                "WIA/RVZ chunk size",
                d as u64 + 0x0C,
                chunk,
                MAX_BLOCK_SIZE,
                "any image uses",
            )?;
            let partitions = be32(head, d + 0x90);
            at_most(
                "WIA/RVZ partition count",
                d as u64 + 0x90,
                partitions * 0x30,
                len,
                file,
            )?;
            at_most(
                "WIA/RVZ raw data count",
                d as u64 + 0xB4,
                be32(head, d + 0xB4),
                MAX_SECTORS,
                "sectors on the largest disc",
            )?;
            at_most(
                "WIA/RVZ raw data size",
                d as u64 + 0xC0,
                be32(head, d + 0xC0),
                len,
                file,
            )?;
            at_most(
                "WIA/RVZ group count",
                d as u64 + 0xC4,
                be32(head, d + 0xC4),
                MAX_SECTORS,
                "sectors on the largest disc",
            )?;
            at_most(
                "WIA/RVZ group size",
                d as u64 + 0xD0,
                be32(head, d + 0xD0),
                len,
                file,
            )?;
            // Offsets must lie in the file (nod reads there first).
            for (field, at) in [
                ("WIA/RVZ partition offset", d + 0x98),
                ("WIA/RVZ raw data offset", d + 0xB8),
                ("WIA/RVZ group offset", d + 0xC8),
            ] {
                at_most(field, at as u64, be64(head, at), len, file)?;
            }
            Ok(())
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn no_read(_: u64, _: u64) -> Result<Vec<u8>, DiscError> {
        Ok(Vec::new())
    }

    #[test]
    fn absurd_header_fields_are_refused_with_their_offset() {
        let mut gcz = vec![0u8; 0x40];
        gcz[..4].copy_from_slice(&[0x01, 0xC0, 0x0B, 0xB1]);
        gcz[0x18..0x1C].copy_from_slice(&0x8000u32.to_le_bytes());
        gcz[0x1C..0x20].copy_from_slice(&0x7FFF_FFFFu32.to_le_bytes());
        let e = check(&gcz, 0x40, &mut no_read).unwrap_err().to_string();
        assert!(e.starts_with("GCZ block count at disc byte 0x1C"), "{e}");
        let mut ciso = vec![0u8; 0x40];
        ciso[..4].copy_from_slice(b"CISO");
        ciso[4..8].copy_from_slice(&0x4000_0000u32.to_le_bytes());
        assert!(check(&ciso, 0x40, &mut no_read).is_err());
        ciso[4..8].copy_from_slice(&0x20_0000u32.to_le_bytes());
        assert!(check(&ciso, 0x40, &mut no_read).is_ok());
        let mut wbfs = vec![0u8; 0x40];
        wbfs[..4].copy_from_slice(b"WBFS");
        wbfs[8] = 40;
        wbfs[9] = 21;
        assert!(check(&wbfs, 0x40, &mut no_read).is_err());
        let mut rvz = vec![0u8; 0x200];
        rvz[..4].copy_from_slice(b"RVZ\x01");
        rvz[0x48 + 0x0C..0x48 + 0x10].copy_from_slice(&0x4000_0000u32.to_be_bytes());
        let e = check(&rvz, 0x200, &mut no_read).unwrap_err().to_string();
        assert!(e.starts_with("WIA/RVZ chunk size at disc byte 0x54"), "{e}");
        assert!(check(b"\x00\x00\x00\x00", 4, &mut no_read).is_ok());
        // GCZ block pointers that go backwards (nod subtracts them).
        let mut gcz = vec![0u8; 0x30];
        gcz[..4].copy_from_slice(&[0x01, 0xC0, 0x0B, 0xB1]);
        gcz[0x18..0x1C].copy_from_slice(&0x8000u32.to_le_bytes());
        gcz[0x1C..0x20].copy_from_slice(&1u32.to_le_bytes());
        gcz[0x20..0x28].copy_from_slice(&0x100u64.to_le_bytes());
        let tail = gcz[0x20..0x28].to_vec();
        let e = check(&gcz, 0x100, &mut |_, _| Ok(tail.clone()))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("GCZ block pointer at disc byte 0x28: block 1 starts at 0x0"),
            "{e}"
        );
        gcz[0x08..0x10].copy_from_slice(&0x200u64.to_le_bytes());
        assert!(check(&gcz, 0x100, &mut |_, _| Ok(tail.clone())).is_ok());
    }
}

/// The largest output a zstd frame in an RVZ group may declare: a chunk ([`MAX_BLOCK_SIZE`] at
/// most) and its hash exceptions (a few KiB per 2 MiB).
const MAX_FRAME_CONTENT: u64 = 2 * MAX_BLOCK_SIZE;

/// The content size a zstd frame header at the start of `buf` declares, if it has one.
fn zstd_content_size(buf: &[u8]) -> Option<u64> {
    if buf.get(..4)? != [0x28, 0xB5, 0x2F, 0xFD] {
        return None;
    }
    let d = *buf.get(4)?;
    let single = d & 0x20 != 0;
    let dict = [0, 1, 2, 4][usize::from(d & 3)];
    let at = 5 + usize::from(!single) + dict;
    let field = match d >> 6 {
        0 if single => 1,
        0 => return None,
        1 => 2,
        2 => 4,
        _ => 8,
    };
    let b = buf.get(at..at + field)?;
    let mut v = 0u64;
    for (i, &x) in b.iter().enumerate() {
        v |= u64::from(x) << (8 * i);
    }
    Some(if field == 2 { v + 256 } else { v })
}

/// A WIA/RVZ image's bytes as nod reads them, refusing a group whose zstd frame declares more
/// output than a chunk can hold: nod allocates the declared size before it decompresses.
#[derive(Clone)]
pub(crate) struct Guarded<S>(pub S);

impl<S: nod::read::DiscStream + Clone> nod::read::DiscStream for Guarded<S> {
    fn read_exact_at(&mut self, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
        self.0.read_exact_at(buf, offset)?;
        match zstd_content_size(buf) {
            Some(n) if n > MAX_FRAME_CONTENT => Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "the zstd frame at byte 0x{offset:X} declares {n} bytes, more than a chunk holds ({MAX_FRAME_CONTENT})"
                ),
            )),
            _ => Ok(()),
        }
    }

    fn stream_len(&mut self) -> std::io::Result<u64> {
        self.0.stream_len()
    }
}

/// A file nod reads through [`Guarded`] (one handle shared by nod's clones).
#[derive(Clone)]
pub(crate) struct SharedFile(pub std::sync::Arc<std::sync::Mutex<std::fs::File>>);

impl nod::read::DiscStream for SharedFile {
    fn read_exact_at(&mut self, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
        use std::io::{Read, Seek, SeekFrom};
        let mut f = self.0.lock().unwrap_or_else(|p| p.into_inner());
        f.seek(SeekFrom::Start(offset))?;
        f.read_exact(buf)
    }

    fn stream_len(&mut self) -> std::io::Result<u64> {
        let f = self.0.lock().unwrap_or_else(|p| p.into_inner());
        Ok(f.metadata()?.len())
    }
}

/// Whether the image is WIA or RVZ (the formats whose groups [`Guarded`] checks).
pub(crate) fn is_wia(head: &[u8]) -> bool {
    matches!(head.get(..4), Some(b"WIA\x01") | Some(b"RVZ\x01"))
}

#[cfg(test)]
mod zstd_tests {
    use super::*;

    #[test]
    fn frame_content_sizes_are_read_from_the_header() {
        // Single segment, 1-byte size.
        assert_eq!(
            zstd_content_size(&[0x28, 0xB5, 0x2F, 0xFD, 0x20, 42]),
            Some(42)
        );
        // 2-byte size (+256), window byte present.
        assert_eq!(
            zstd_content_size(&[0x28, 0xB5, 0x2F, 0xFD, 0x40, 0x00, 0x00, 0x01]),
            Some(256 + 256)
        );
        // 8-byte size: the absurd claim the guard refuses.
        let mut f = vec![0x28, 0xB5, 0x2F, 0xFD, 0xE0];
        f.extend_from_slice(&(1u64 << 40).to_le_bytes());
        assert_eq!(zstd_content_size(&f), Some(1 << 40));
        assert_eq!(zstd_content_size(b"not zstd"), None);
        // No size field: none declared.
        assert_eq!(
            zstd_content_size(&[0x28, 0xB5, 0x2F, 0xFD, 0x00, 0x00]),
            None
        );
    }
}
