//! Sampling and posing: the engine's time mapping and blends ([`sample`]), model space on a
//! skeleton ([`Rig`], spec §7 for MP1 and §9.3 for MP2), root motion ([`root_motion`]), and the
//! pose document the vectors' `NAME.pose.json` files hold.

mod arrays;
mod document;
mod rig;
mod root_motion;
pub mod sample;

pub use arrays::PoseArrays;
pub use document::{pose_document, PoseDocument, PoseRequest};
pub use rig::{BonePose, Rig};
pub use root_motion::{root_motion, RootMotion};
pub use sample::Interpolation;

use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::game::Game;

/// MP1's root-motion bone (callers that know the game use [`Game::root_bone`]).
pub const ROOT_MOTION_BONE: u32 = Game::Mp1.root_bone();

/// What happens to the root-motion bone (MP1 bone 3, MP2 bone 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseMode {
    /// As the engine poses: the root bone is not posed (MP1: identity at its rest offset; MP2:
    /// identity at the origin); its channel is root motion only.
    #[default]
    Engine,
    /// Apply the root bone's channel as its local transform (the character moves as the actor
    /// would).
    Baked,
}

/// How to pose: the root-motion rule and the rotation blend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PoseOptions {
    /// What happens to the root-motion bone.
    pub mode: PoseMode,
    /// How rotations between keys blend.
    pub interpolation: Interpolation,
}

/// Poses `anim` at `ts` seconds on `cinf` (builds a [`Rig`]; build one yourself to pose many
/// times).
pub fn pose(
    anim: &Animation,
    cinf: &Cinf,
    ts: f32,
    mode: PoseMode,
    interpolation: Interpolation,
) -> Vec<BonePose> {
    Rig::new(cinf).pose(
        anim,
        ts,
        &PoseOptions {
            mode,
            interpolation,
        },
    )
}

/// The order bones are listed in: MP1, the CINF build order then any bone not in it; MP2, the
/// engine's linear joints 0..N−1.
pub fn bone_order(cinf: &Cinf) -> Vec<u32> {
    Rig::new(cinf).bone_ids().collect()
}
