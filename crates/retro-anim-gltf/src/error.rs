//! Why an export or a preview could not be made.

use core::fmt;

/// An input this crate cannot turn into a valid glTF file or preview.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ExportError {
    /// The skeleton has no bones: a glTF skin needs at least one joint.
    EmptySkeleton,
    /// A bone's parent chain loops without reaching the root (glTF nodes must form a tree).
    SkeletonCycle {
        /// A bone on the loop.
        bone_id: u32,
    },
    /// A skeleton rest position is NaN or infinite.
    NonFiniteOrigin {
        /// The bone.
        bone_id: u32,
    },
    /// The key interval is zero, negative or not finite, so key times cannot be formed.
    BadInterval {
        /// The animation's name.
        animation: String,
        /// The stored interval in seconds.
        interval: f32,
    },
    /// Key times do not increase strictly (glTF sampler inputs must).
    TimesNotIncreasing {
        /// The animation's name.
        animation: String,
        /// Index of the first key whose time is not above the previous one.
        index: usize,
    },
    /// A rotation or translation key is NaN or infinite.
    NonFiniteKey {
        /// The animation's name.
        animation: String,
        /// The animated bone.
        bone_id: u32,
        /// Key (or baked frame) index.
        key: usize,
        /// `"rotation"` or `"translation"`.
        what: &'static str,
    },
    /// The preview size is zero or above the limit.
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
    },
    /// More data than a GLB container (32-bit lengths) can hold.
    TooLarge,
    /// The CMDL's geometry could not be decoded (the core's error, naming the field and offset).
    Model(String),
    /// A skin rule's used weight names a bone the skeleton lacks.
    SkinBoneMissing {
        /// Rule index in the CSKR.
        rule: usize,
        /// Weight index within the rule.
        weight: usize,
        /// The stored bone id.
        bone_id: u32,
        /// CSKR file offset of the weight's bone id.
        offset: usize,
    },
    /// A skin rule's used weight is negative or not finite (glTF weights must be ≥ 0).
    SkinWeight {
        /// Rule index in the CSKR.
        rule: usize,
        /// Weight index within the rule.
        weight: usize,
        /// The stored weight.
        value: f32,
        /// CSKR file offset of the weight.
        offset: usize,
    },
    /// A vertex's position index lies past the last skin rule.
    SkinUncovered {
        /// CMDL surface index.
        surface: usize,
        /// The position index.
        position: u32,
        /// How many positions the CSKR's rules cover.
        covered: u64,
    },
    /// A vertex's skin rule has no non-zero weight (the engine collapses such vertices to the
    /// origin; glTF cannot express that).
    SkinRuleEmpty {
        /// Rule index in the CSKR.
        rule: usize,
        /// CSKR file offset of the rule.
        offset: usize,
        /// A position index bound to it.
        position: u32,
    },
    /// A bind-pose position is NaN or infinite.
    NonFiniteVertex {
        /// CMDL surface index.
        surface: usize,
        /// The position index.
        position: u32,
    },
    /// The model has no triangles to export.
    EmptyModel,
    /// More joints than a 16-bit `JOINTS_0` index can address.
    TooManyJoints {
        /// The skeleton's bone count.
        count: usize,
    },
    /// Writing JSON or an image failed.
    Encode(String),
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ExportError::EmptySkeleton => write!(f, "the skeleton has no bones"),
            ExportError::SkeletonCycle { bone_id } => write!(
                f,
                "bone {bone_id}'s parent chain loops without reaching the root (run `retroanim verify` on the CINF)"
            ),
            ExportError::NonFiniteOrigin { bone_id } => {
                write!(f, "bone {bone_id}'s rest position is not finite")
            }
            ExportError::BadInterval {
                animation,
                interval,
            } => write!(
                f,
                "{animation}: key interval {interval} s is not a positive finite number"
            ),
            ExportError::TimesNotIncreasing { animation, index } => write!(
                f,
                "{animation}: key {index}'s time is not after the previous key's"
            ),
            ExportError::NonFiniteKey {
                animation,
                bone_id,
                key,
                what,
            } => write!(
                f,
                "{animation}: bone {bone_id} key {key}: {what} is not finite"
            ),
            ExportError::BadSize { width, height } => write!(
                f,
                "image size {width}x{height} is out of range (1 to {} per side)",
                crate::MAX_IMAGE_SIDE
            ),
            ExportError::TooLarge => write!(f, "the output exceeds the 4 GiB a GLB file can hold"),
            ExportError::Model(e) => write!(f, "CMDL geometry: {e}"),
            ExportError::SkinBoneMissing {
                rule,
                weight,
                bone_id,
                offset,
            } => write!(
                f,
                "CSKR rule {rule} weight {weight} at 0x{offset:X}: bone {bone_id} is not in the skeleton (wrong CINF for this skin?)"
            ),
            ExportError::SkinWeight {
                rule,
                weight,
                value,
                offset,
            } => write!(
                f,
                "CSKR rule {rule} weight {weight} at 0x{offset:X}: {value} is not a weight (negative or not finite)"
            ),
            ExportError::SkinUncovered {
                surface,
                position,
                covered,
            } => write!(
                f,
                "CMDL surface {surface} uses position {position}, but the CSKR's rules cover only positions 0..{covered}"
            ),
            ExportError::SkinRuleEmpty {
                rule,
                offset,
                position,
            } => write!(
                f,
                "CSKR rule {rule} at 0x{offset:X} (position {position}) has no non-zero weight"
            ),
            ExportError::NonFiniteVertex { surface, position } => write!(
                f,
                "CMDL surface {surface}: position {position} is not finite"
            ),
            ExportError::EmptyModel => write!(f, "the CMDL has no triangles to export"),
            ExportError::TooManyJoints { count } => write!(
                f,
                "{count} bones are more than a 16-bit joint index can address"
            ),
            ExportError::Encode(e) => write!(f, "encoding failed: {e}"),
        }
    }
}

impl std::error::Error for ExportError {}
