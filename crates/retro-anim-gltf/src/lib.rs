//! glTF 2.0 export of Metroid Prime animations on their CINF skeletons, and quick stick-figure
//! previews.
//!
//! The mapping follows the format spec (§7) and ECOSYSTEM §3:
//! * one joint node per CINF bone ([`retro_anim::pose::bone_order`]), named from the CINF,
//!   parented by the parent ids, with rest translation `origin − parent origin` and identity
//!   rest rotation; a skin whose inverse bind matrices undo the rest positions;
//! * a small bone-shaped mesh skinned to the joints, one piece per bone, or the character's own
//!   CMDL mesh skinned by its CSKR the way the engine skins it ([`export_character`],
//!   [`character`]);
//! * whole characters of game archives, as `retroanim extract` and `retroanim view` build them
//!   ([`characters`]);
//! * one animation per ANIM, LINEAR samplers at exactly the keyed times (or every frame slot,
//!   sampled with the engine's blend), rotations as `(x, y, z, w)` unit quaternions with
//!   hemisphere continuity, translations only where the ANIM has them (a node without one keeps
//!   its rest offset, as in the engine);
//! * Z-up → Y-up the way Blender's exporter swizzles ([`UpAxis`]);
//! * the root-motion bone (MP1 bone 3) exported as its own channels, so the character moves as
//!   in the game, or left out with [`ExportOptions::in_place`];
//! * Echoes' scale channels as each joint's scale over its parent's, with a helper joint
//!   `<bone> (scaled)` where a node cannot carry the bone's scale (the root, and bones with
//!   children whose scale is uneven or zero): exact at the keys for joints and vertices;
//! * the loop flag, key interval, EVNT id and events in `extras`.
//!
//! Quaternions are renormalised on export (glTF requires unit length; decoded v2 keys are unit
//! within f32 rounding, stored v0 floats need not be). Nothing here panics on any input: bad
//! skeletons and keys give an [`ExportError`].
//!
//! ```
//! use retro_anim::{cinf::Cinf, Anim, DecodeMode, Game};
//! use retro_anim_gltf::{export, AnimationSource, ExportOptions};
//! let anim = Anim::parse(include_bytes!("../../../samples/v2_spec_example.anim"), Game::Mp1)?
//!     .decode(DecodeMode::Engine)?;
//! let cinf = Cinf::parse(include_bytes!("../../../samples/v2_spec_example.cinf"), Game::Mp1)?;
//! let src = AnimationSource {
//!     name: "example".into(),
//!     source: "v2_spec_example.anim".into(),
//!     animation: &anim,
//!     decode_mode: DecodeMode::Engine,
//!     events: None,
//! };
//! let doc = export(&cinf, &[src], &ExportOptions::default())?;
//! assert_eq!(doc.root.skins[0].joints.len(), 3);
//! let glb = doc.to_glb()?;
//! assert_eq!(&glb[..4], b"glTF");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod axis;
mod buffer;
pub mod character;
pub mod characters;
#[cfg(feature = "preview")]
pub mod characters_preview;
mod counts;
pub mod error;
pub mod export;
pub mod import;
mod mesh;
pub mod names;
#[cfg(feature = "preview")]
pub mod preview;
mod read;
pub mod skeleton;

pub use axis::UpAxis;
pub use character::{skinned_mesh, CharacterModel, SkinnedMesh, SkinnedPrimitive};
pub use characters::{
    export_character_glb, list_characters, Character, CharacterExport, CharacterExportOptions,
    LooseFiles, ResourceSet,
};
pub use counts::DocumentCounts;
pub use error::ExportError;
pub use export::{
    enforce_continuity, every_frame_times, export, export_character, AnimationSource, EventSource,
    ExportOptions, GltfDocument, Sampling,
};
pub use gltf_json;
pub use skeleton::joint_names;

/// Largest width or height of a preview image, in pixels.
pub const MAX_IMAGE_SIDE: u32 = 4096;
