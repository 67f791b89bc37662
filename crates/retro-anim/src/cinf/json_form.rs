//! The canonical JSON form of a [`Cinf`] (`NAME.cinf.json` of the test vectors): the `json`
//! feature.

use super::Cinf;
use crate::game::Game;
use crate::json;
use crate::math::Quat;
use serde::Serialize;
use std::borrow::Cow;

impl Cinf {
    /// The canonical JSON form (`NAME.cinf.json` of the test vectors), byte for byte.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        let mp2 = self.game == Game::Mp2;
        json::to_string(&CinfJson {
            game: mp2.then_some(self.game),
            bones: self
                .bones
                .iter()
                .map(|b| BoneJson {
                    id: b.id,
                    parent_id: b.parent_id,
                    origin: b.origin,
                    rotation: b.rotations.map(|r| r[0]),
                    local_rotation: b.rotations.map(|r| r[1]),
                    linked_ids: &b.linked_ids,
                })
                .collect(),
            build_order: &self.build_order,
            names: self
                .names
                .iter()
                .map(|n| NameJson {
                    name: n.name_str(),
                    bone_id: n.bone_id,
                })
                .collect(),
            trailing_ff: self.trailing.len(),
        })
    }
}

#[derive(Serialize)]
struct CinfJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    game: Option<Game>,
    bones: Vec<BoneJson<'a>>,
    build_order: &'a [u32],
    names: Vec<NameJson<'a>>,
    trailing_ff: usize,
}

#[derive(Serialize)]
struct BoneJson<'a> {
    id: u32,
    parent_id: u32,
    origin: [f32; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation: Option<Quat>,
    #[serde(skip_serializing_if = "Option::is_none")]
    local_rotation: Option<Quat>,
    linked_ids: &'a [u32],
}

#[derive(Serialize)]
struct NameJson<'a> {
    name: Cow<'a, str>,
    bone_id: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_of_empty_skeleton() {
        assert_eq!(
            Cinf::default().to_json(),
            "{\n \"bones\": [],\n \"build_order\": [],\n \"names\": [],\n \"trailing_ff\": 0\n}\n"
        );
    }
}
