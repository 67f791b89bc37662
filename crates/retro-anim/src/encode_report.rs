//! How `retroanim encode` (and the Python package) print an [`EncodeReport`].

use crate::encode::{EncodeReport, VectorNorm};
use core::fmt::Write as _;

impl EncodeReport {
    /// The readable report for the file written to `output` as ANIM version `version`.
    pub fn to_text(&self, output: &str, version: u32) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{output}: ANIM version {version}, {} bytes, {} of {} frames kept, {} bits per key",
            self.bytes, self.frames_kept, self.frames_total, self.bits_per_key
        );
        if let (Some(d), Some(m)) = (self.rotation_divisor, self.translation_multiplier) {
            let _ = match self.scale_multiplier {
                Some(sm) => writeln!(s, "  rotDiv {d}, transMult {m}, scaleMult {sm}"),
                None => writeln!(s, "  rotDiv {d}, transMult {m}"),
            };
        }
        let _ = writeln!(
            s,
            "  rotation error: max {:.5}°, mean {:.5}°",
            self.max_rotation_error_deg, self.mean_rotation_error_deg
        );
        // The default measure goes unnamed.
        let norm = match self.vector_norm {
            VectorNorm::Euclidean => "",
            VectorNorm::Component => " (largest component)",
        };
        let _ = writeln!(
            s,
            "  translation error{norm}: max {:.7}, mean {:.7}",
            self.max_translation_error, self.mean_translation_error
        );
        if let (Some(max), Some(mean)) = (self.max_scale_error, self.mean_scale_error) {
            let _ = writeln!(s, "  scale error{norm}: max {max:.7}, mean {mean:.7}");
        }
        if let Some(m) = self.max_model_position_error {
            let _ = writeln!(s, "  model-space joint position error: max {m:.7}");
        }
        for n in &self.notes {
            let _ = writeln!(s, "  note: {n}");
        }
        s
    }
}

#[cfg(feature = "json")]
mod json_form {
    use crate::encode::EncodeReport;
    use serde::Serialize;

    #[derive(Serialize)]
    struct ReportJson<'a> {
        output: &'a str,
        bytes: usize,
        frames_kept: usize,
        frames_total: usize,
        bits_per_key: u64,
        rotation_divisor: Option<u32>,
        translation_multiplier: Option<f32>,
        max_rotation_error_deg: f64,
        mean_rotation_error_deg: f64,
        max_translation_error: f64,
        mean_translation_error: f64,
        #[serde(skip_serializing_if = "Option::is_none")]
        scale_multiplier: Option<f32>,
        #[serde(skip_serializing_if = "Option::is_none")]
        max_scale_error: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        mean_scale_error: Option<f64>,
        max_model_position_error: Option<f64>,
        vector_norm: &'static str,
        notes: crate::json::Inline<&'a [String]>,
    }

    impl EncodeReport {
        /// The JSON report for the file written to `output`.
        ///
        /// Needs the `json` feature (on by default).
        pub fn to_json(&self, output: &str) -> String {
            crate::json::to_string(&ReportJson {
                output,
                bytes: self.bytes,
                frames_kept: self.frames_kept,
                frames_total: self.frames_total,
                bits_per_key: self.bits_per_key,
                rotation_divisor: self.rotation_divisor,
                translation_multiplier: self.translation_multiplier,
                max_rotation_error_deg: self.max_rotation_error_deg,
                mean_rotation_error_deg: self.mean_rotation_error_deg,
                max_translation_error: self.max_translation_error,
                mean_translation_error: self.mean_translation_error,
                scale_multiplier: self.scale_multiplier,
                max_scale_error: self.max_scale_error,
                mean_scale_error: self.mean_scale_error,
                max_model_position_error: self.max_model_position_error,
                vector_norm: self.vector_norm.name(),
                notes: crate::json::Inline(&self.notes),
            })
        }
    }
}
