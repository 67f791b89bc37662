//! Metroid Prime 1 and 2 archives straight from a GameCube disc image.
//!
//! [`Disc::open`] reads any image format the [`nod`] crate knows (ISO/GCM, RVZ, WIA, WBFS,
//! CISO, GCZ, TGC), lists the files of the disc's file system table (our own strict reader:
//! every offset and size is checked against the disc, errors name the field and its offset),
//! and reads one file by name. The game comes from the disc header's game id (`GM8…` is
//! Metroid Prime, `G2M…` Echoes), else from each PAK's content ([`Disc::pak_game`]).
//!
//! [`paks`] runs the commands of the CLI over every PAK of a disc: summaries, checks,
//! statistics, and the extraction of every character as GLB files.
//!
//! ```no_run
//! use retro_anim_disc::Disc;
//! let disc = Disc::open("MetroidPrime2.rvz".as_ref())?;
//! for pak in disc.paks() {
//!     let bytes = disc.read(pak)?;
//!     let game = disc.pak_game(&bytes, None);
//!     println!("{} ({} bytes, {game})", pak.path, bytes.len());
//! }
//! # Ok::<(), retro_anim_disc::DiscError>(())
//! ```

mod fst;
mod guard;
pub mod paks;

use nod::read::{DiscOptions, DiscReader};
use retro_anim::detect::{detect_game, Format};
use retro_anim::Game;
use std::fmt;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

pub use fst::DiscFile;

/// The size of the disc header, debug block and boot block (`boot.bin`).
const BOOT_SIZE: usize = 0x440;
/// Where the boot block's DOL offset, FST offset and FST size are.
const FST_OFFSET_FIELD: u64 = 0x424;
/// The GameCube disc magic at offset 0x1C.
const GCN_MAGIC: [u8; 4] = [0xC2, 0x33, 0x9F, 0x3D];
/// The Wii disc magic at offset 0x18.
const WII_MAGIC: [u8; 4] = [0x5D, 0x1C, 0x9E, 0xA3];
/// How many bytes of a container's header [`guard`] checks.
const HEAD: u64 = 0x200;
/// The largest file system table read: the console loads it into its 24 MiB of main memory,
/// so a larger one is damage, not a disc.
pub const MAX_FST_SIZE: u64 = 16 << 20;

/// Why a disc image cannot be opened or a file on it cannot be read.
#[derive(Debug)]
#[non_exhaustive]
pub enum DiscError {
    /// nod cannot open the image (unknown format, broken container header, I/O).
    Open {
        /// The image's path (or `<memory>`).
        path: PathBuf,
        /// nod's error.
        source: nod::Error,
    },
    /// The image holds a Wii disc; only GameCube discs hold these games' archives as files.
    Wii,
    /// The disc header has no GameCube magic number.
    NotGameCube {
        /// The bytes found at offset 0x1C.
        found: [u8; 4],
    },
    /// A field of the disc header or file system table is out of range.
    BadField {
        /// The field.
        field: &'static str,
        /// Its byte offset on the disc.
        offset: u64,
        /// Why.
        reason: String,
    },
    /// Reading the disc failed.
    Read {
        /// What was being read.
        what: String,
        /// Where on the disc.
        offset: u64,
        /// The reader's error.
        source: std::io::Error,
    },
    /// No file of that name on the disc.
    NoSuchFile {
        /// The name asked for.
        name: String,
        /// The PAKs the disc has, for the message.
        paks: Vec<String>,
    },
}

impl fmt::Display for DiscError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DiscError::Open { path, .. } => {
                write!(f, "{}: cannot open as a disc image", path.display())
            }
            DiscError::Wii => f.write_str(
                "this is a Wii disc; only GameCube discs (Metroid Prime, Echoes) are read",
            ),
            DiscError::NotGameCube { found } => write!(
                f,
                "no GameCube disc magic at byte 0x1C (found {:02X} {:02X} {:02X} {:02X})",
                found[0], found[1], found[2], found[3]
            ),
            DiscError::BadField {
                field,
                offset,
                reason,
            } => write!(f, "{field} at disc byte 0x{offset:X}: {reason}"),
            DiscError::Read { what, offset, .. } => {
                write!(f, "cannot read {what} at disc byte 0x{offset:X}")
            }
            DiscError::NoSuchFile { name, paks } => {
                write!(f, "no file {name:?} on the disc")?;
                if !paks.is_empty() {
                    write!(f, " (its PAKs: {})", paks.join(", "))?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for DiscError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            DiscError::Open { source, .. } => Some(source),
            DiscError::Read { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// How to open a disc image.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct OpenOptions {
    /// Threads nod uses to decompress blocks ahead of the reader (0: none, decompress on
    /// demand; compressed images such as RVZ read faster with 1 or 2).
    pub preload_threads: usize,
}

/// An open GameCube disc image and its file list.
pub struct Disc {
    reader: Mutex<DiscReader>,
    format: nod::common::Format,
    game_id: [u8; 6],
    title: String,
    size: u64,
    files: Vec<DiscFile>,
}

impl fmt::Debug for Disc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Disc")
            .field("format", &self.format)
            .field("game_id", &self.game_id())
            .field("title", &self.title)
            .field("size", &self.size)
            .field("files", &self.files.len())
            .finish()
    }
}

/// The game a disc's six-character id names: `GM8` (Metroid Prime, every region and
/// revision) or `G2M` (Metroid Prime 2: Echoes); None for any other disc.
pub fn game_from_id(id: &[u8]) -> Option<Game> {
    match id.get(..3)? {
        b"GM8" => Some(Game::Mp1),
        b"G2M" => Some(Game::Mp2),
        _ => None,
    }
}

/// Whether `bytes` (the start of a file, at least 0x20 bytes) begin a disc image nod reads:
/// a container magic (RVZ, WIA, WBFS, CISO, GCZ, TGC) or a GameCube/Wii disc header.
pub fn looks_like_disc(bytes: &[u8]) -> bool {
    let mut head = bytes;
    DiscReader::detect(&mut head).is_ok_and(|f| f.is_some())
}

/// [`looks_like_disc`] on the first bytes of the file at `path` (false when it cannot be read).
pub fn is_disc_image(path: &Path) -> bool {
    let mut head = [0u8; 0x20];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok_and(|()| looks_like_disc(&head))
}

impl Disc {
    /// Opens the image at `path`.
    pub fn open(path: &Path) -> Result<Disc, DiscError> {
        Disc::open_with(path, &OpenOptions::default())
    }

    /// Opens the image at `path` with `options`.
    pub fn open_with(path: &Path, options: &OpenOptions) -> Result<Disc, DiscError> {
        let open_err = |source: std::io::Error| DiscError::Open {
            path: path.to_path_buf(),
            source: nod::Error::Io(format!("Failed to open {}", path.display()), source),
        };
        let mut file = std::fs::File::open(path).map_err(open_err)?;
        let len = file.metadata().map_err(open_err)?.len();
        let mut head = Vec::new();
        file.by_ref()
            .take(HEAD)
            .read_to_end(&mut head)
            .map_err(open_err)?;
        guard::check(&head, len, &mut |offset, n| {
            file.seek(SeekFrom::Start(offset)).map_err(open_err)?;
            let mut v = Vec::new();
            file.by_ref()
                .take(n)
                .read_to_end(&mut v)
                .map_err(open_err)?;
            Ok(v)
        })?;
        let nod_err = |source| DiscError::Open {
            path: path.to_path_buf(),
            source,
        };
        // WIA/RVZ through the guard (one file, never split); anything else as nod opens it
        // (split ISO and WBFS parts included).
        let reader = if guard::is_wia(&head) {
            let stream = guard::Guarded(guard::SharedFile(std::sync::Arc::new(
                std::sync::Mutex::new(file),
            )));
            DiscReader::new_stream(Box::new(stream), &nod_options(options)).map_err(nod_err)?
        } else {
            DiscReader::new(path, &nod_options(options)).map_err(nod_err)?
        };
        Disc::from_reader(reader)
    }

    /// Opens an image held in memory (any format `open` reads).
    pub fn from_bytes(bytes: Vec<u8>) -> Result<Disc, DiscError> {
        guard::check(
            &bytes[..bytes.len().min(HEAD as usize)],
            bytes.len() as u64,
            &mut |offset, n| {
                let start = usize::try_from(offset)
                    .unwrap_or(usize::MAX)
                    .min(bytes.len());
                let end = usize::try_from(offset.saturating_add(n))
                    .unwrap_or(usize::MAX)
                    .min(bytes.len());
                Ok(bytes[start..end].to_vec())
            },
        )?;
        let bytes: std::sync::Arc<[u8]> = bytes.into();
        let reader = DiscReader::new_stream(
            Box::new(guard::Guarded(bytes)),
            &nod_options(&OpenOptions::default()),
        )
        .map_err(|source| DiscError::Open {
            path: PathBuf::from("<memory>"),
            source,
        })?;
        Disc::from_reader(reader)
    }

    fn from_reader(mut reader: DiscReader) -> Result<Disc, DiscError> {
        let format = reader.meta().format;
        let size = reader.disc_size();
        let mut boot = [0u8; BOOT_SIZE];
        read_at(&mut reader, 0, &mut boot, "the disc header")?;
        if boot[0x18..0x1C] == WII_MAGIC {
            return Err(DiscError::Wii);
        }
        if boot[0x1C..0x20] != GCN_MAGIC {
            let mut found = [0u8; 4];
            found.copy_from_slice(&boot[0x1C..0x20]);
            return Err(DiscError::NotGameCube { found });
        }
        let word = |at: u64| {
            let i = at as usize;
            u64::from(u32::from_be_bytes([
                boot[i],
                boot[i + 1],
                boot[i + 2],
                boot[i + 3],
            ]))
        };
        let fst_offset = word(FST_OFFSET_FIELD);
        let fst_size = word(FST_OFFSET_FIELD + 4);
        if fst_size > MAX_FST_SIZE {
            return Err(DiscError::BadField {
                field: "FST size",
                offset: FST_OFFSET_FIELD + 4,
                reason: format!(
                    "{fst_size} bytes, more than the {MAX_FST_SIZE} a GameCube can load"
                ),
            });
        }
        if fst_offset + fst_size > size {
            return Err(DiscError::BadField {
                field: "FST offset",
                offset: FST_OFFSET_FIELD,
                reason: format!(
                    "the table (0x{fst_offset:X} + {fst_size} bytes) runs past the disc's {size} bytes"
                ),
            });
        }
        let raw = read_up_to(&mut reader, fst_offset, fst_size, "the file system table")?;
        let files = fst::parse(&raw, fst_offset, size)?;
        let mut game_id = [0u8; 6];
        game_id.copy_from_slice(&boot[..6]);
        let title_bytes = &boot[0x20..0x400];
        let end = title_bytes
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(title_bytes.len());
        Ok(Disc {
            reader: Mutex::new(reader),
            format,
            game_id,
            title: String::from_utf8_lossy(&title_bytes[..end]).into_owned(),
            size,
            files,
        })
    }

    /// The image format: `ISO`, `RVZ`, `WBFS`, `CISO`, ...
    pub fn format(&self) -> String {
        self.format.to_string()
    }

    /// The disc's six-character game id (`GM8E01`), non-ASCII bytes shown as `?`.
    pub fn game_id(&self) -> String {
        self.game_id
            .iter()
            .map(|&b| if b.is_ascii_graphic() { b as char } else { '?' })
            .collect()
    }

    /// The game title in the disc header.
    pub fn title(&self) -> &str {
        &self.title
    }

    /// The disc's size in bytes (of the ISO the image stands for).
    pub fn size(&self) -> u64 {
        self.size
    }

    /// The game the header's id names ([`game_from_id`]).
    pub fn header_game(&self) -> Option<Game> {
        game_from_id(&self.game_id)
    }

    /// The game to read a PAK of this disc with: `forced` (the user's choice), else the disc
    /// header's game, else what the PAK's content tells ([`detect_game`]).
    pub fn pak_game(&self, pak: &[u8], forced: Option<Game>) -> Game {
        forced
            .or_else(|| self.header_game())
            .unwrap_or_else(|| detect_game(pak, Format::Pak))
    }

    /// Every file of the disc, in file-system order.
    pub fn files(&self) -> &[DiscFile] {
        &self.files
    }

    /// Every `.pak` file of the disc, in file-system order.
    pub fn paks(&self) -> Vec<&DiscFile> {
        self.files.iter().filter(|f| f.is_pak()).collect()
    }

    /// The file called `name`: its full path (`/` between folders, a leading `/` optional), or
    /// its file name when only one file has it; case-insensitive as the console's file system.
    pub fn find(&self, name: &str) -> Result<&DiscFile, DiscError> {
        let want = name.trim_start_matches('/');
        let by_path = self
            .files
            .iter()
            .find(|f| f.path.eq_ignore_ascii_case(want));
        let mut by_name = self
            .files
            .iter()
            .filter(|f| f.name().eq_ignore_ascii_case(want));
        let one = match (by_name.next(), by_name.next()) {
            (Some(f), None) => Some(f),
            _ => None,
        };
        by_path.or(one).ok_or_else(|| DiscError::NoSuchFile {
            name: name.to_string(),
            paks: self.paks().iter().map(|p| p.path.clone()).collect(),
        })
    }

    /// A file's bytes.
    pub fn read(&self, file: &DiscFile) -> Result<Vec<u8>, DiscError> {
        self.read_prefix(file, u64::from(file.size))
    }

    /// The first `limit` bytes of a file (all of it when it is shorter).
    pub fn read_prefix(&self, file: &DiscFile, limit: u64) -> Result<Vec<u8>, DiscError> {
        let len = u64::from(file.size).min(limit);
        let mut reader = self.reader.lock().unwrap_or_else(|p| p.into_inner());
        read_up_to(&mut reader, file.offset, len, &file.path)
    }
}

fn nod_options(options: &OpenOptions) -> DiscOptions {
    DiscOptions {
        preloader_threads: options.preload_threads,
        ..DiscOptions::default()
    }
}

fn read_at(
    reader: &mut DiscReader,
    offset: u64,
    buf: &mut [u8],
    what: &str,
) -> Result<(), DiscError> {
    reader
        .seek(SeekFrom::Start(offset))
        .and_then(|_| reader.read_exact(buf))
        .map_err(|source| DiscError::Read {
            what: what.to_string(),
            offset,
            source,
        })
}

/// `len` bytes at `offset`, read in pieces so that memory grows with the data that arrives
/// rather than with the size a damaged table claims.
fn read_up_to(
    reader: &mut DiscReader,
    offset: u64,
    len: u64,
    what: &str,
) -> Result<Vec<u8>, DiscError> {
    let err = |source| DiscError::Read {
        what: what.to_string(),
        offset,
        source,
    };
    reader.seek(SeekFrom::Start(offset)).map_err(err)?;
    let mut out = Vec::new();
    reader
        .by_ref()
        .take(len)
        .read_to_end(&mut out)
        .map_err(err)?;
    if (out.len() as u64) < len {
        return Err(err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!("the disc ends after {} of its {len} bytes", out.len()),
        )));
    }
    Ok(out)
}
