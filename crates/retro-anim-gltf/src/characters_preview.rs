//! Stick-figure previews of an archive's characters: each character's first animation drawn as
//! an animated GIF on its skeleton (`retroanim extract --preview`).

use crate::characters::{
    kind, load_clips, BoxError, Character, CharacterError, CharacterSet, Failure, ResourceSet,
};
use crate::preview::{render_gif, PreviewOptions};
use rayon::prelude::*;
use retro_anim::cinf::Cinf;
use retro_anim::DecodeMode;

/// The file name of a character's preview: its GLB's name with `.gif` in place of `.glb`.
pub fn gif_file_name(character: &Character) -> String {
    let stem = character
        .file_name
        .strip_suffix(".glb")
        .unwrap_or(&character.file_name);
    format!("{stem}.gif")
}

/// Where [`preview_characters`] hands each GIF: `(character, gif bytes)`.
pub type GifSink<'a> = dyn Fn(&Character, &[u8]) -> Result<(), BoxError> + Sync + 'a;

/// One character's preview: its first animation that decodes, posed on its skeleton, as a GIF.
/// `Ok(None)` when the character has no animation.
pub fn preview_character(
    set: &ResourceSet,
    character: &Character,
    opts: &PreviewOptions,
) -> Result<Option<Vec<u8>>, CharacterError> {
    let first = character.clips.first().map(|c| [c.anim]);
    let Some(only) = first else {
        return Ok(None);
    };
    let (clips, failures) = load_clips(set, character, DecodeMode::Engine, Some(&only));
    let Some(clip) = clips.into_iter().next() else {
        return match failures.into_iter().next() {
            Some(f) => Err(f.error),
            None => Ok(None),
        };
    };
    let game = clip.animation.game;
    let bytes = set.get(kind::CINF, character.skeleton)?;
    let cinf = Cinf::parse(&bytes, game).map_err(|source| CharacterError::Parse {
        kind: kind::CINF,
        id: character.skeleton,
        source,
    })?;
    render_gif(&clip.animation, &cinf, opts)
        .map(Some)
        .map_err(CharacterError::Export)
}

/// Previews every character (in parallel), handing each GIF to `sink`; returns the preview file
/// names ([`gif_file_name`]) in character order, and the failures.
pub fn preview_characters(
    set: &ResourceSet,
    characters: &CharacterSet,
    opts: &PreviewOptions,
    sink: &GifSink<'_>,
) -> (Vec<String>, Vec<Failure>) {
    let results: Vec<Result<Option<String>, CharacterError>> = characters
        .characters
        .par_iter()
        .map(|c| match preview_character(set, c, opts)? {
            Some(gif) => sink(c, &gif)
                .map(|()| Some(gif_file_name(c)))
                .map_err(CharacterError::Write),
            None => Ok(None),
        })
        .collect();
    let mut done = Vec::new();
    let mut failures = Vec::new();
    for (c, r) in characters.characters.iter().zip(results) {
        match r {
            Ok(Some(name)) => done.push(name),
            Ok(None) => {}
            Err(error) => failures.push(Failure {
                character: Some(c.name.clone()),
                error,
                bone_mesh_fallback: false,
            }),
        }
    }
    (done, failures)
}
