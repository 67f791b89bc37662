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
            ExportError::Encode(e) => write!(f, "encoding failed: {e}"),
        }
    }
}

impl std::error::Error for ExportError {}
