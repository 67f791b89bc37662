//! The GameCube file system table: 12-byte entries (`u8 kind`, `u24 name offset`, `u32`,
//! `u32`), the root folder first, its last word the entry count; then the string table of
//! NUL-terminated names. A file's words are its disc offset and size; a folder's are its
//! parent's index and the index after its last child.

use crate::DiscError;

const ENTRY: usize = 12;

/// One file of the disc.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DiscFile {
    /// Its path, folders joined with `/`, no leading `/` (`Metroid1.pak`, `Audio/x.dsp`).
    pub path: String,
    /// Where its bytes start on the disc.
    pub offset: u64,
    /// Its size in bytes.
    pub size: u32,
}

impl DiscFile {
    /// The last component of the path.
    pub fn name(&self) -> &str {
        self.path.rsplit('/').next().unwrap_or(&self.path)
    }

    /// The path without its extension (`Metroid1` for `Metroid1.pak`).
    pub fn stem(&self) -> &str {
        match self.path.rsplit_once('.') {
            Some((s, _)) if !s.is_empty() && !s.ends_with('/') => s,
            _ => &self.path,
        }
    }

    /// Whether this is a game archive (`.pak`, any case).
    pub fn is_pak(&self) -> bool {
        self.name()
            .rsplit_once('.')
            .is_some_and(|(_, e)| e.eq_ignore_ascii_case("pak"))
    }
}

fn word(raw: &[u8], at: usize) -> u32 {
    u32::from_be_bytes([raw[at], raw[at + 1], raw[at + 2], raw[at + 3]])
}

/// The files of the table `raw`, read from disc offset `base`, on a disc of `disc_size` bytes.
pub(crate) fn parse(raw: &[u8], base: u64, disc_size: u64) -> Result<Vec<DiscFile>, DiscError> {
    let bad = |field: &'static str, at: usize, reason: String| DiscError::BadField {
        field,
        offset: base + at as u64,
        reason,
    };
    if raw.len() < ENTRY {
        return Err(bad(
            "FST root entry",
            0,
            format!("the table holds {} bytes, less than one entry", raw.len()),
        ));
    }
    if raw[0] != 1 {
        return Err(bad(
            "FST root entry",
            0,
            format!("kind {} where the root folder (1) belongs", raw[0]),
        ));
    }
    let count = word(raw, 8) as usize;
    let strings_at = count
        .checked_mul(ENTRY)
        .filter(|&n| n <= raw.len() && count >= 1)
        .ok_or_else(|| {
            bad(
                "FST entry count",
                8,
                format!(
                    "{count} entries of {ENTRY} bytes do not fit the table's {} bytes",
                    raw.len()
                ),
            )
        })?;
    let strings = &raw[strings_at..];
    let name = |i: usize| -> Result<String, DiscError> {
        let at = i * ENTRY;
        let off = (word(raw, at) & 0x00FF_FFFF) as usize;
        let rest = strings.get(off..).unwrap_or_default();
        let end = rest.iter().position(|&b| b == 0).ok_or_else(|| {
            bad(
                "FST name offset",
                at,
                format!(
                    "entry {i}: name offset {off} has no NUL-terminated name in the {}-byte string table",
                    strings.len()
                ),
            )
        })?;
        let n = String::from_utf8_lossy(&rest[..end]).into_owned();
        if n.is_empty() || n.contains('/') || n == "." || n == ".." {
            return Err(bad(
                "FST name",
                at,
                format!("entry {i}: {n:?} is not a file name"),
            ));
        }
        Ok(n)
    };
    let mut files = Vec::new();
    // Open folders: (index after the last child, path prefix with its trailing '/').
    let mut folders: Vec<(usize, String)> = vec![(count, String::new())];
    for i in 1..count {
        while folders.last().is_some_and(|(end, _)| i >= *end) {
            folders.pop();
        }
        let (parent_end, prefix) = folders
            .last()
            .map(|(e, p)| (*e, p.clone()))
            .unwrap_or((count, String::new()));
        let at = i * ENTRY;
        let n = name(i)?;
        let (a, b) = (word(raw, at + 4), word(raw, at + 8));
        match raw[at] {
            0 => {
                let (offset, size) = (u64::from(a), b);
                if offset + u64::from(size) > disc_size {
                    return Err(bad(
                        "FST file offset",
                        at + 4,
                        format!(
                            "{prefix}{n}: 0x{offset:X} + {size} bytes runs past the disc's {disc_size} bytes"
                        ),
                    ));
                }
                files.push(DiscFile {
                    path: format!("{prefix}{n}"),
                    offset,
                    size,
                });
            }
            1 => {
                let end = b as usize;
                if end <= i || end > parent_end {
                    return Err(bad(
                        "FST folder end",
                        at + 8,
                        format!(
                            "folder {prefix}{n} (entry {i}) ends at entry {end}, outside {}..={parent_end}",
                            i + 1
                        ),
                    ));
                }
                folders.push((end, format!("{prefix}{n}/")));
            }
            k => {
                return Err(bad(
                    "FST entry kind",
                    at,
                    format!("entry {i}: kind {k} (0 file, 1 folder)"),
                ))
            }
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(entries: &[[u32; 3]], strings: &[u8]) -> Vec<u8> {
        let mut v: Vec<u8> = entries
            .iter()
            .flat_map(|e| e.iter().flat_map(|w| w.to_be_bytes()))
            .collect();
        v.extend_from_slice(strings);
        v
    }

    #[test]
    fn nested_folders_give_full_paths() {
        let raw = table(
            &[
                [0x0100_0000, 0, 5],
                [0, 0x1000, 4],
                [0x0100_0006, 0, 4],
                [0x0000_000A, 0x2000, 8],
                [0x0000_0010, 0x3000, 2],
            ],
            b"a.pak\0sub\0b.pak\0c.pak\0",
        );
        let files = parse(&raw, 0x500, 0x10000).unwrap();
        let paths: Vec<&str> = files.iter().map(|f| f.path.as_str()).collect();
        assert_eq!(paths, ["a.pak", "sub/b.pak", "c.pak"]);
        assert_eq!(files[1].offset, 0x2000);
        assert_eq!(files[1].size, 8);
        assert_eq!(files[1].name(), "b.pak");
        assert_eq!(files[1].stem(), "sub/b");
        assert!(files[2].is_pak());
    }

    #[test]
    fn damaged_tables_are_errors_with_offsets() {
        // Entry count far beyond the table.
        let raw = table(&[[0x0100_0000, 0, 0x4000_0000]], b"");
        let e = parse(&raw, 0x500, 0x10000).unwrap_err().to_string();
        assert!(e.contains("FST entry count at disc byte 0x508"), "{e}");
        // A file past the end of the disc.
        let raw = table(&[[0x0100_0000, 0, 2], [0, 0xFFFF_0000, 0x10]], b"x\0");
        let e = parse(&raw, 0x500, 0x10000).unwrap_err().to_string();
        assert!(e.contains("FST file offset at disc byte 0x510"), "{e}");
        // A name offset outside the string table.
        let raw = table(&[[0x0100_0000, 0, 2], [0x00FF_FFFF, 0, 0]], b"x\0");
        let e = parse(&raw, 0, 0x10000).unwrap_err().to_string();
        assert!(e.contains("FST name offset at disc byte 0xC"), "{e}");
        // A folder whose end lies before itself.
        let raw = table(&[[0x0100_0000, 0, 2], [0x0100_0000, 0, 1]], b"d\0");
        let e = parse(&raw, 0, 0x10000).unwrap_err().to_string();
        assert!(e.contains("FST folder end at disc byte 0x14"), "{e}");
        // An unknown kind, and a root that is not a folder.
        let raw = table(&[[0x0100_0000, 0, 2], [0x0700_0000, 0, 0]], b"d\0");
        assert!(parse(&raw, 0, 0x10000).is_err());
        let raw = table(&[[0, 0, 1]], b"");
        assert!(parse(&raw, 0, 0x10000).is_err());
        assert!(parse(&[1, 0], 0, 0x10000).is_err());
    }
}
