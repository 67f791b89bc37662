//! [`ResourceSet`]: resources looked up by type and id across archives and loose files, each
//! parsed with its archive's game.

use super::CharacterError;
use retro_anim::detect::Format;
use retro_anim::pak::{FourCC, Pak};
use retro_anim::Game;
use std::borrow::Cow;
use std::collections::HashMap;

/// Where one resource's bytes are.
#[derive(Debug, Clone, Copy)]
enum Location {
    /// Archive index, resource index.
    Pak(usize, usize),
    /// Index into the loose files.
    Loose(usize),
}

/// A loose file added by [`ResourceSet::add_file`].
#[derive(Debug, Clone)]
struct LooseFile {
    name: String,
    bytes: Vec<u8>,
    game: Game,
}

/// Every resource of several archives (and loose files), by type and id; the first one added
/// under a (type, id) wins, as when a game searches its archives in order. Each resource is
/// parsed with its archive's game ([`Pak::game`]), so one set can hold both games' archives.
#[derive(Debug, Default)]
pub struct ResourceSet {
    paks: Vec<(String, Pak)>,
    loose: Vec<LooseFile>,
    index: HashMap<(FourCC, u32), Location>,
}

impl ResourceSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The resources of these archives, each with the label its errors carry (its path).
    pub fn from_paks(paks: Vec<(String, Pak)>) -> Self {
        let mut set = Self::new();
        for (label, pak) in paks {
            set.add_pak(label, pak);
        }
        set
    }

    /// Adds an archive after the others (its resources lose to ones already in the set).
    pub fn add_pak(&mut self, label: String, pak: Pak) {
        let p = self.paks.len();
        for (r, e) in pak.resources().iter().enumerate() {
            self.index
                .entry((e.kind, e.id))
                .or_insert(Location::Pak(p, r));
        }
        self.paks.push((label, pak));
    }

    /// Adds one loose file (a resource that is in no archive) under a fresh id, which it
    /// returns; `name` is its file name, recorded in the exports. Its game is the one its bytes
    /// tell ([`retro_anim::detect::detect_game`]); [`ResourceSet::add_file_as`] names it.
    pub fn add_file(&mut self, kind: FourCC, name: String, bytes: Vec<u8>) -> u32 {
        let game = Format::from_fourcc(&kind.0)
            .map_or(Game::Mp1, |f| retro_anim::detect::detect_game(&bytes, f));
        self.add_file_as(kind, name, bytes, game)
    }

    /// [`ResourceSet::add_file`] for a file of `game`.
    pub fn add_file_as(&mut self, kind: FourCC, name: String, bytes: Vec<u8>, game: Game) -> u32 {
        // Ids counted down from just below FFFFFFFF (which means "none" in an ANCS).
        let mut id = u32::MAX - 1 - self.loose.len() as u32;
        while self.index.contains_key(&(kind, id)) {
            id = id.wrapping_sub(1);
        }
        self.index
            .insert((kind, id), Location::Loose(self.loose.len()));
        self.loose.push(LooseFile { name, bytes, game });
        id
    }

    /// The archives, in the order they were added, with their labels.
    pub fn paks(&self) -> &[(String, Pak)] {
        &self.paks
    }

    /// The game whose layout a resource is read with: its archive's, or the loose file's.
    pub fn game_of(&self, kind: FourCC, id: u32) -> Option<Game> {
        match self.index.get(&(kind, id))? {
            Location::Pak(p, _) => Some(self.paks[*p].1.game()),
            Location::Loose(i) => Some(self.loose[*i].game),
        }
    }

    /// Whether any archive (or loose file) holds this resource.
    pub fn contains(&self, kind: FourCC, id: u32) -> bool {
        self.index.contains_key(&(kind, id))
    }

    /// The resource's bytes (inflated when its archive compresses it).
    pub fn get(&self, kind: FourCC, id: u32) -> Result<Cow<'_, [u8]>, CharacterError> {
        match self.index.get(&(kind, id)) {
            None => Err(CharacterError::Missing { kind, id }),
            Some(Location::Loose(i)) => Ok(Cow::Borrowed(&self.loose[*i].bytes)),
            Some(Location::Pak(p, r)) => self.paks[*p]
                .1
                .resource_data(*r)
                .map_err(|source| CharacterError::Read { kind, id, source }),
        }
    }

    /// The file name exports record for a resource: `ID.TYPE` (`A1E00001.ANIM`) for one from
    /// an archive, the file's own name for a loose one.
    pub fn source_name(&self, kind: FourCC, id: u32) -> String {
        match self.index.get(&(kind, id)) {
            Some(Location::Loose(i)) => self.loose[*i].name.clone(),
            _ => format!("{id:08X}.{}", kind.as_str()),
        }
    }

    /// Parses a resource with `parse` for its game ([`ResourceSet::game_of`]), its errors
    /// named by type and id.
    pub(super) fn parse<T>(
        &self,
        kind: FourCC,
        id: u32,
        parse: impl FnOnce(&[u8], Game) -> retro_anim::Result<T>,
    ) -> Result<T, CharacterError> {
        let bytes = self.get(kind, id)?;
        let game = self.game_of(kind, id).unwrap_or_default();
        parse(&bytes, game).map_err(|source| CharacterError::Parse { kind, id, source })
    }
}
