//! A small GameCube disc image writer for the disc tests: a valid ISO (GCM) with a disc header
//! (game id, title), an empty apploader, a one-section DOL, a file system table (FST) and the
//! files, each at a 32 KiB boundary as Nintendo's mastering tools place large files. The image
//! can be converted to RVZ or CISO with nod's writer.
//!
//! Layout: boot.bin at 0 (0x440 bytes), bi2.bin at 0x440 (0x2000), the apploader at 0x2440, the
//! DOL after it, the FST after the DOL, then the file data.

use std::io::{Seek, Write};

const SECTOR: usize = 0x8000;
const GCN_MAGIC: [u8; 4] = [0xC2, 0x33, 0x9F, 0x3D];
const APPLOADER: usize = 0x2440;
const DOL: usize = 0x2460;
/// A DOL header (0x100 bytes) and one 0x20-byte text section behind it.
const DOL_SIZE: usize = 0x120;

fn put(buf: &mut [u8], at: usize, v: u32) {
    buf[at..at + 4].copy_from_slice(&v.to_be_bytes());
}

fn align(n: usize, to: usize) -> usize {
    n.div_ceil(to) * to
}

/// A file system tree: a folder's files and subfolders by name, in the order given.
#[derive(Default)]
struct Folder<'a> {
    files: Vec<(&'a str, &'a [u8])>,
    folders: Vec<(&'a str, Folder<'a>)>,
}

impl<'a> Folder<'a> {
    fn add(&mut self, path: &'a str, data: &'a [u8]) {
        match path.split_once('/') {
            None => self.files.push((path, data)),
            Some((dir, rest)) => {
                let i = match self.folders.iter().position(|(n, _)| *n == dir) {
                    Some(i) => i,
                    None => {
                        self.folders.push((dir, Folder::default()));
                        self.folders.len() - 1
                    }
                };
                self.folders[i].1.add(rest, data);
            }
        }
    }

    fn count(&self) -> usize {
        self.files.len()
            + self
                .folders
                .iter()
                .map(|(_, f)| 1 + f.count())
                .sum::<usize>()
    }
}

/// FST entries (12 bytes each), the string table, and the files in data order.
struct Fst<'a> {
    nodes: Vec<[u32; 3]>,
    strings: Vec<u8>,
    data: Vec<(usize, &'a [u8])>,
}

impl<'a> Fst<'a> {
    fn name(&mut self, n: &str) -> u32 {
        let at = self.strings.len() as u32;
        self.strings.extend_from_slice(n.as_bytes());
        self.strings.push(0);
        at
    }

    /// Appends `folder`'s entries: files first, then each subfolder (its entry, then its
    /// contents); a folder entry stores its parent's index and the index after its last child.
    fn walk(&mut self, folder: &Folder<'a>, parent: u32) {
        for (name, data) in &folder.files {
            let n = self.name(name);
            self.data.push((self.nodes.len(), data));
            self.nodes.push([n, 0, data.len() as u32]);
        }
        for (name, sub) in &folder.folders {
            let n = self.name(name);
            let me = self.nodes.len() as u32;
            self.nodes
                .push([0x0100_0000 | n, parent, me + 1 + sub.count() as u32]);
            self.walk(sub, me);
        }
    }
}

/// A GameCube ISO holding `files` (`path` with `/` between folders, bytes). `game_id` is the
/// six-character id at offset 0 (`GM8E01` is Metroid Prime, `G2ME01` Echoes).
pub fn gamecube_iso(game_id: &str, title: &str, files: &[(&str, &[u8])]) -> Vec<u8> {
    let mut root = Folder::default();
    for (p, d) in files {
        root.add(p, d);
    }
    let mut fst = Fst {
        nodes: vec![[0x0100_0000, 0, 1 + root.count() as u32]],
        strings: Vec::new(),
        data: Vec::new(),
    };
    fst.walk(&root, 0);
    let fst_offset = DOL + DOL_SIZE;
    let fst_size = fst.nodes.len() * 12 + fst.strings.len();
    let mut at = align(fst_offset + fst_size, SECTOR);
    let mut offsets = Vec::new();
    for (node, data) in &fst.data {
        fst.nodes[*node][1] = at as u32;
        offsets.push(at);
        at = align(at + data.len(), SECTOR);
    }
    let mut iso = vec![0u8; at.max(SECTOR)];
    let id = game_id.as_bytes();
    iso[..id.len().min(6)].copy_from_slice(&id[..id.len().min(6)]);
    iso[0x1C..0x20].copy_from_slice(&GCN_MAGIC);
    let t = title.as_bytes();
    iso[0x20..0x20 + t.len().min(0x3E0)].copy_from_slice(&t[..t.len().min(0x3E0)]);
    put(&mut iso, 0x420, DOL as u32);
    put(&mut iso, 0x424, fst_offset as u32);
    put(&mut iso, 0x428, fst_size as u32);
    put(&mut iso, 0x42C, fst_size as u32);
    // Apploader header: build date, entry point, size 0, trailer 0.
    iso[APPLOADER..APPLOADER + 10].copy_from_slice(b"2004/11/15");
    // DOL: text section 0 at file offset 0x100, loaded at 0x80003100, 0x20 bytes; entry point.
    put(&mut iso, DOL, 0x100);
    put(&mut iso, DOL + 0x48, 0x8000_3100);
    put(&mut iso, DOL + 0x90, 0x20);
    put(&mut iso, DOL + 0xE0, 0x8000_3100);
    let mut p = fst_offset;
    for n in &fst.nodes {
        for w in n {
            put(&mut iso, p, *w);
            p += 4;
        }
    }
    iso[p..p + fst.strings.len()].copy_from_slice(&fst.strings);
    for ((_, data), off) in fst.data.iter().zip(offsets) {
        iso[off..off + data.len()].copy_from_slice(data);
    }
    iso
}

/// The disc image formats [`convert`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Image {
    /// Dolphin's RVZ (zstd).
    Rvz,
    /// Compact ISO.
    Ciso,
}

/// `iso` converted by nod's writer to `image`.
pub fn convert(iso: &[u8], image: Image) -> Vec<u8> {
    use nod::common::{Compression, Format};
    use nod::read::{DiscOptions, DiscReader};
    use nod::write::{DiscWriter, FormatOptions, ProcessOptions};
    let reader = DiscReader::new_from_cloneable_read(
        std::io::Cursor::new(iso.to_vec()),
        &DiscOptions::default(),
    )
    .expect("nod reads the ISO");
    let (format, compression) = match image {
        Image::Rvz => (Format::Rvz, Compression::Zstandard(3)),
        Image::Ciso => (Format::Ciso, Compression::None),
    };
    let options = FormatOptions {
        format,
        compression,
        block_size: format.default_block_size(),
    };
    let writer = DiscWriter::new(reader, &options).expect("nod writer");
    let mut out = std::io::Cursor::new(Vec::new());
    let fin = writer
        .process(
            |data, _, _| out.write_all(data.as_ref()),
            &ProcessOptions::default(),
        )
        .expect("nod converts the ISO");
    if !fin.header.is_empty() {
        out.rewind().expect("rewind");
        out.write_all(fin.header.as_ref()).expect("header");
    }
    out.into_inner()
}
