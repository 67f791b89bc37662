//! Names around `import-gltf`: the joint rename map users write, the output file names of
//! `--all`, and the import's warnings.

use crate::import::ImportedAnimation;
use std::collections::{HashMap, HashSet};

/// Joint renames: glTF joint name → CINF bone name or id.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RenameMap(pub HashMap<String, String>);

/// Why a rename map could not be read.
#[derive(Debug)]
pub enum RenameMapError {
    /// The text is not JSON.
    Json(serde_json::Error),
    /// The JSON is not an object of renames; the message says what is wrong.
    Shape(String),
}

impl core::fmt::Display for RenameMapError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RenameMapError::Json(_) => f.write_str("not JSON"),
            RenameMapError::Shape(s) => f.write_str(s),
        }
    }
}

impl std::error::Error for RenameMapError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RenameMapError::Json(e) => Some(e),
            RenameMapError::Shape(_) => None,
        }
    }
}

impl RenameMap {
    /// Reads `{"glTF joint name": "CINF bone name or id", ...}` (ids may be numbers).
    pub fn from_json(text: &str) -> Result<RenameMap, RenameMapError> {
        let v: serde_json::Value = serde_json::from_str(text).map_err(RenameMapError::Json)?;
        let obj = v
            .as_object()
            .ok_or_else(|| RenameMapError::Shape("expected a JSON object of renames".into()))?;
        obj.iter()
            .map(|(k, v)| {
                let target = match v {
                    serde_json::Value::String(s) => s.clone(),
                    serde_json::Value::Number(n) => n.to_string(),
                    _ => {
                        return Err(RenameMapError::Shape(format!(
                            "\"{k}\" must map to a bone name or id"
                        )))
                    }
                };
                Ok((k.clone(), target))
            })
            .collect::<Result<_, _>>()
            .map(RenameMap)
    }
}

/// `name` as a file stem: ASCII letters, digits, `-` and `_` kept, anything else `_` (so the
/// name is the same on every file system); `fallback` when nothing is left.
fn file_stem_for(name: &str, fallback: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        fallback.into()
    } else {
        s
    }
}

/// Hands out file stems that never collide, with `_2`, `_3`, ... added where two would (names
/// need not be unique, "a b" and "a_b" give the same stem, a name may itself end in `_2`, and
/// file systems may ignore case), so no output overwrites another.
#[derive(Debug, Default)]
pub struct UniqueStems(HashSet<String>);

impl UniqueStems {
    /// The stem for the next file called `name` (`fallback` when the name has no usable
    /// character).
    pub fn next(&mut self, name: &str, fallback: &str) -> String {
        let base = file_stem_for(name, fallback);
        let mut stem = base.clone();
        let mut k = 2u32;
        while !self.0.insert(stem.to_lowercase()) {
            stem = format!("{base}_{k}");
            k += 1;
        }
        stem
    }
}

/// One file stem per animation for `--all` ([`UniqueStems`], `animation` for a nameless one).
pub fn unique_file_stems<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut stems = UniqueStems::default();
    names
        .into_iter()
        .map(|n| stems.next(n, "animation"))
        .collect()
}

impl ImportedAnimation {
    /// What the import left out: joints without a bone, bones no joint drives.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if !self.unmapped_joints.is_empty() {
            w.push(format!(
                "joints with no CINF bone (ignored): {}",
                self.unmapped_joints.join(", ")
            ));
        }
        if !self.unmapped_bones.is_empty() {
            let names: Vec<String> = self
                .unmapped_bones
                .iter()
                .map(|(id, n)| format!("{n} ({id})"))
                .collect();
            w.push(format!(
                "bones no joint drives (rest pose): {}",
                names.join(", ")
            ));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_gives_every_animation_its_own_file() {
        // Duplicate glTF names, names that sanitise alike, and names that differ in case only
        // would have written over each other.
        let stems = unique_file_stems(["Walk", "Walk", "a b", "a_b", "RUN", "run", "", "Walk_2"]);
        assert_eq!(
            stems,
            [
                "Walk",
                "Walk_2",
                "a_b",
                "a_b_2",
                "RUN",
                "run_2",
                "animation",
                "Walk_2_2"
            ]
        );
    }

    #[test]
    fn rename_maps_take_names_and_ids() {
        let m = RenameMap::from_json(r#"{"hip": "Pelvis", "spine": 5}"#).expect("map");
        assert_eq!(m.0["hip"], "Pelvis");
        assert_eq!(m.0["spine"], "5");
        assert!(RenameMap::from_json("[1]").is_err());
        assert!(RenameMap::from_json(r#"{"a": true}"#).is_err());
        assert!(RenameMap::from_json("nope").is_err());
    }
}
