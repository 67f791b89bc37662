//! Every ANIM of an archive at once: inflated, parsed and decoded in parallel. What scripts (the
//! Python package's `Pak.decode_anims`) and benchmarks ask of a whole game archive.

use crate::anim::{Anim, DecodeMode};
use crate::animation::Animation;
use crate::error::Result;
use crate::pak::{FourCC, Pak};
use rayon::prelude::*;

/// One ANIM resource of an archive.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AnimResource {
    /// Index in the resource table.
    pub index: usize,
    /// Resource id.
    pub id: u32,
}

/// The ANIM entries of `pak`, in table order.
pub fn anim_resources(pak: &Pak) -> Vec<AnimResource> {
    let anim = FourCC(*b"ANIM");
    pak.resources()
        .iter()
        .enumerate()
        .filter(|(_, e)| e.kind == anim)
        .map(|(index, e)| AnimResource { index, id: e.id })
        .collect()
}

/// Inflates, parses (as the archive's game) and decodes one ANIM entry.
pub fn decode_resource(pak: &Pak, index: usize, mode: DecodeMode) -> Result<Animation> {
    let data = pak.resource_data(index)?;
    Anim::parse(&data, pak.game())?.decode(mode)
}

/// Decodes every ANIM of `pak` in parallel and hands each result to `f` (on the worker thread,
/// so that turning it into another form is parallel too). Results are in table order.
pub fn map_anims<T, F>(pak: &Pak, mode: DecodeMode, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(AnimResource, Result<Animation>) -> T + Sync,
{
    anim_resources(pak)
        .into_par_iter()
        .map(|r| f(r, decode_resource(pak, r.index, mode)))
        .collect()
}

/// Decodes every ANIM of `pak` in parallel, in table order.
pub fn decode_anims(pak: &Pak, mode: DecodeMode) -> Vec<(AnimResource, Result<Animation>)> {
    map_anims(pak, mode, |r, a| (r, a))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pak::{Compression, NewResource};
    use crate::Game;

    #[test]
    fn decodes_every_anim_of_an_archive_in_table_order() {
        let anim = include_bytes!("../../../samples/v2_spec_example.anim");
        let cinf = include_bytes!("../../../samples/v2_spec_example.cinf");
        let res = |kind: &[u8; 4], id, data: &'static [u8]| NewResource {
            kind: FourCC(*kind),
            id,
            data,
            compression: Compression::Auto,
        };
        let pak = Pak::build(
            Game::Mp1,
            Vec::new(),
            &[
                res(b"ANIM", 7, anim),
                res(b"CINF", 8, cinf),
                res(b"ANIM", 9, &anim[..40]),
            ],
        )
        .unwrap();
        let found = decode_anims(&pak, DecodeMode::Engine);
        assert_eq!(found.len(), 2);
        assert_eq!(found[0].0, AnimResource { index: 0, id: 7 });
        let want = Anim::parse(anim, Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        assert_eq!(found[0].1.as_ref().unwrap(), &want);
        assert_eq!(found[1].0, AnimResource { index: 2, id: 9 });
        assert!(found[1].1.is_err());
    }
}
