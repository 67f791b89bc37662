//! A pose document's values as dense arrays (times × bones × N), for numpy and other array
//! code.

use super::document::PoseDocument;

/// The values of a [`PoseDocument`], time-major: bone `b` at sample `t` is row
/// `t × bones + b` of each array. Every sample lists the same bones (the document's own
/// invariant); a local translation or scale the bone lacks is a NaN row.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseArrays {
    /// Number of samples.
    pub times: usize,
    /// Bones per sample.
    pub bones: usize,
    /// The bones, in the document's order.
    pub bone_ids: Vec<u32>,
    /// (times, bones, 4): local rotations, w first.
    pub rotation: Vec<f32>,
    /// (times, bones, 3): local translations.
    pub translation: Vec<f32>,
    /// (times, bones, 3): local scales (MP2).
    pub scale: Vec<f32>,
    /// (times, bones, 4): model-space rotations.
    pub model_rotation: Vec<f32>,
    /// (times, bones, 3): model-space positions.
    pub model_translation: Vec<f32>,
    /// (times, bones, 3): model-space scales.
    pub model_scale: Vec<f32>,
    /// (times, bones, 3): model-space positions with the parents' scales applied.
    pub model_translation_scaled: Vec<f32>,
}

impl PoseArrays {
    /// The arrays of `doc`'s samples.
    pub fn of(doc: &PoseDocument) -> Self {
        let t = doc.samples.len();
        let first = doc
            .samples
            .first()
            .map(|(_, v)| v.as_slice())
            .unwrap_or(&[]);
        let b = first.len();
        let mut out = PoseArrays {
            times: t,
            bones: b,
            bone_ids: first.iter().map(|p| p.id).collect(),
            rotation: Vec::with_capacity(t * b * 4),
            translation: Vec::with_capacity(t * b * 3),
            scale: Vec::with_capacity(t * b * 3),
            model_rotation: Vec::with_capacity(t * b * 4),
            model_translation: Vec::with_capacity(t * b * 3),
            model_scale: Vec::with_capacity(t * b * 3),
            model_translation_scaled: Vec::with_capacity(t * b * 3),
        };
        for p in doc.samples.iter().flat_map(|(_, bones)| bones) {
            out.rotation.extend(p.rotation);
            out.translation
                .extend(p.translation.unwrap_or([f32::NAN; 3]));
            out.scale.extend(p.scale.unwrap_or([f32::NAN; 3]));
            out.model_rotation.extend(p.model_rotation);
            out.model_translation.extend(p.model_translation);
            out.model_scale.extend(p.model_scale);
            out.model_translation_scaled
                .extend(p.model_translation_scaled);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Game;
    use crate::pose::BonePose;

    fn bone(id: u32, t: f32, translated: bool) -> BonePose {
        BonePose {
            id,
            rotation: [1.0, 0.0, 0.0, t],
            translation: translated.then_some([t, 2.0 * t, 3.0 * t]),
            scale: None,
            model_rotation: [0.0, 1.0, 0.0, t],
            model_translation: [t, 0.0, 0.0],
            model_scale: [1.0; 3],
            model_translation_scaled: [t, 0.0, 1.0],
        }
    }

    #[test]
    fn samples_are_time_major_with_nan_for_missing_tracks() {
        let doc = PoseDocument {
            game: Game::Mp1,
            times: vec![0.0, 0.5],
            skeleton_name: None,
            mode: None,
            animated_scale: false,
            samples: [0.0f32, 0.5]
                .iter()
                .map(|&t| (t, vec![bone(3, t, true), bone(4, t, false)]))
                .collect(),
            notes: vec![],
        };
        let a = PoseArrays::of(&doc);
        assert_eq!(
            (a.times, a.bones, a.bone_ids.as_slice()),
            (2, 2, &[3, 4][..])
        );
        // Sample 1, bone 0 is row 2.
        assert_eq!(a.rotation[2 * 4..3 * 4], [1.0, 0.0, 0.0, 0.5]);
        assert_eq!(a.translation[2 * 3..3 * 3], [0.5, 1.0, 1.5]);
        assert!(a.translation[3 * 3..].iter().all(|v| v.is_nan()));
        assert!(a.scale.iter().all(|v| v.is_nan()));
        assert_eq!(a.model_translation_scaled[3 * 3..], [0.5, 0.0, 1.0]);
        assert_eq!(
            PoseArrays::of(&PoseDocument {
                samples: vec![],
                ..doc
            })
            .bones,
            0
        );
    }
}
