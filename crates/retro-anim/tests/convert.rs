//! Cross-game conversion: every character of the vectors carried from its game to the other
//! poses the same joints there (model space, at every frame), decodes the same values, passes
//! the target game's rules (`verify`, `Cinf::validate`) and rewrites byte for byte; converted
//! back it is the original again.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::convert::{convert_character, BoneMap, ConvertOptions, ConvertedCharacter};
use retro_anim::verify::{verify, verify_against_skeleton, Severity};
use retro_anim::{Anim, Animation, Cinf, DecodeMode, Game, PoseOptions, Rig};
use test_support::vector_bytes;

/// (vector set, skeleton, its animations) for every character the vectors have.
const CHARACTERS: &[(&str, &str, &[&str])] = &[
    ("vectors", "v0_small.cinf", &["v0_small.anim"]),
    ("vectors", "v0_bone_order.cinf", &["v0_bone_order.anim"]),
    ("vectors", "v2_mf_gaps.cinf", &["v2_mf_gaps.anim"]),
    ("vectors", "v2_mf_smooth.cinf", &["v2_mf_smooth.anim"]),
    ("vectors", "v2_spec_example.cinf", &["v2_spec_example.anim"]),
    (
        "vectors-character",
        "humanoid.cinf",
        &["humanoid_walk.anim", "humanoid_wave.anim"],
    ),
    (
        "vectors-character",
        "drone.cinf",
        &["drone_hover.anim", "drone_twitch.anim"],
    ),
    ("vectors-echoes", "v0_small.cinf", &["v0_small.anim"]),
    ("vectors-echoes", "v2_gaps.cinf", &["v2_gaps.anim"]),
    ("vectors-echoes", "v2_rotless.cinf", &["v2_rotless.anim"]),
    ("vectors-echoes", "v2_scale.cinf", &["v2_scale.anim"]),
    (
        "vectors-echoes",
        "v2_spec_example.cinf",
        &["v2_spec_example.anim"],
    ),
    (
        "vectors-echoes-character",
        "warden.cinf",
        &["warden_walk.anim", "warden_turn.anim"],
    ),
    (
        "vectors-echoes-character",
        "mote.cinf",
        &["mote_float.anim"],
    ),
];

fn game_of(set: &str) -> Game {
    if set.contains("echoes") {
        Game::Mp2
    } else {
        Game::Mp1
    }
}

fn load(set: &str, cinf: &str, anims: &[&str]) -> (Cinf, Vec<Anim>) {
    let game = game_of(set);
    let c = Cinf::parse(&vector_bytes(set, cinf), game).unwrap();
    let a = anims
        .iter()
        .map(|n| Anim::parse(&vector_bytes(set, n), game).unwrap())
        .collect();
    (c, a)
}

fn other(game: Game) -> Game {
    match game {
        Game::Mp1 => Game::Mp2,
        Game::Mp2 => Game::Mp1,
    }
}

fn convert(cinf: &Cinf, anims: &[Anim], opts: &ConvertOptions) -> (ConvertedCharacter, Vec<Anim>) {
    let c = convert_character(cinf, anims, other(cinf.game), opts).unwrap();
    let out = c
        .anims
        .iter()
        .map(|a| a.as_ref().unwrap().value.clone())
        .collect();
    (c, out)
}

/// The time of every frame slot and the midpoints between them.
fn times(a: &Animation) -> Vec<f32> {
    let f = a.frame_times();
    let mut t: Vec<f32> = f.clone();
    t.extend(f.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    t
}

/// Each bone's model-space rotation and position in both games agree at every time, bone
/// by bone through the map, in engine and baked mode.
fn assert_same_pose(name: &str, src: (&Cinf, &Animation), dst: (&Cinf, &Animation), map: &BoneMap) {
    let (rs, rd) = (Rig::new(src.0), Rig::new(dst.0));
    let root_origin = src
        .0
        .bone(src.0.game.root_bone())
        .map_or([0.0; 3], |b| b.origin);
    for mode in [retro_anim::PoseMode::Engine, retro_anim::PoseMode::Baked] {
        let opts = PoseOptions {
            mode,
            ..PoseOptions::default()
        };
        for t in times(src.1) {
            let a = rs.pose(src.1, t, &opts);
            let b = rd.pose(dst.1, t, &opts);
            assert_eq!(a.len(), b.len(), "{name}: bone count");
            for pa in &a {
                let id = map.target_of(pa.id).unwrap();
                let pb = b.iter().find(|p| p.id == id).unwrap();
                // MP1 keeps the root at its rest position, Echoes at the origin (spec §9.3).
                let shift = match (src.0.game, dst.0.game, mode) {
                    (Game::Mp1, Game::Mp2, retro_anim::PoseMode::Engine) => root_origin.map(|x| -x),
                    (Game::Mp2, Game::Mp1, retro_anim::PoseMode::Engine) => root_origin,
                    _ => [0.0; 3],
                };
                let want: Vec<f32> = pa
                    .model_translation
                    .iter()
                    .zip(shift)
                    .map(|(p, s)| p + s)
                    .collect();
                let moved = want
                    .iter()
                    .zip(pb.model_translation)
                    .map(|(a, b)| (a - b).abs());
                let turned = pa
                    .model_rotation
                    .iter()
                    .zip(pb.model_rotation)
                    .map(|(a, b)| (a - b).abs());
                assert!(
                    moved.fold(0.0, f32::max) <= 1e-5 && turned.fold(0.0, f32::max) <= 1e-6,
                    "{name} {mode:?} t={t} bone {}: {:?} {:?} vs {:?} {:?}",
                    pa.id,
                    pa.model_translation,
                    pa.model_rotation,
                    pb.model_translation,
                    pb.model_rotation
                );
            }
        }
    }
}

/// Every stored key of every channel decodes to the same bits in the target game.
fn assert_same_keys(name: &str, src: &Animation, dst: &Animation, map: &BoneMap) {
    assert_eq!(src.frames, dst.frames, "{name}: frames");
    assert_eq!(
        src.duration.to_bits(),
        dst.duration.to_bits(),
        "{name}: duration"
    );
    assert_eq!(
        src.interval.to_bits(),
        dst.interval.to_bits(),
        "{name}: interval"
    );
    assert_eq!(src.looping, dst.looping, "{name}: loop flag");
    for c in &src.channels {
        let id = map.target_of(c.bone_id).unwrap();
        let Some(d) = dst.channel(id) else {
            // Only a channel that did nothing but scale may go (to Metroid Prime).
            assert!(
                c.rotations.iter().all(|q| *q == retro_anim::IDENTITY) && c.translations.is_none(),
                "{name}: bone {} lost its channel",
                c.bone_id
            );
            continue;
        };
        let bits =
            |q: &[[f32; 4]]| -> Vec<[u32; 4]> { q.iter().map(|v| v.map(f32::to_bits)).collect() };
        assert_eq!(
            bits(&c.rotations),
            bits(&d.rotations),
            "{name}: bone {} rotations",
            c.bone_id
        );
        let bits3 = |v: &Option<Vec<[f32; 3]>>| -> Option<Vec<[u32; 3]>> {
            v.as_ref()
                .map(|v| v.iter().map(|x| x.map(f32::to_bits)).collect())
        };
        if c.translations.is_some() {
            assert_eq!(
                bits3(&c.translations),
                bits3(&d.translations),
                "{name}: bone {} translations",
                c.bone_id
            );
        }
    }
}

/// The rules a file breaks (with the engine's verdict "error"), counted.
fn broken_rules(anim: &Anim, cinf: &Cinf) -> std::collections::BTreeMap<&'static str, usize> {
    let mut out = std::collections::BTreeMap::new();
    for f in verify(anim, &anim.write())
        .into_iter()
        .chain(verify_against_skeleton(anim, cinf))
        .filter(|f| f.severity == Severity::Error)
    {
        *out.entry(f.rule).or_default() += 1;
    }
    out
}

/// The converted files follow the target game's rules: the skeleton validates, the animation
/// breaks no rule the source did not already break (the vectors' long-way blends stay, as the
/// engine plays them), and both rewrite byte for byte.
fn assert_target_rules(name: &str, src: (&Cinf, &Anim), cinf: &Cinf, anim: &Anim) {
    assert!(cinf.validate().is_empty(), "{name}: {:?}", cinf.validate());
    let bytes = anim.write();
    let again = Anim::parse(&bytes, cinf.game).unwrap();
    assert_eq!(again.write(), bytes, "{name}: byte-exact rewrite");
    assert_eq!(
        Cinf::parse(&cinf.write(), cinf.game).unwrap().write(),
        cinf.write()
    );
    let before = broken_rules(src.1, src.0);
    for (rule, n) in broken_rules(&again, cinf) {
        assert!(
            n <= before.get(rule).copied().unwrap_or(0),
            "{name}: breaks {rule} {n} times (the source {before:?})"
        );
    }
}

/// Echoes scale goes on the way to Metroid Prime (asked for here; the refusal has its own test),
/// so poses are compared without it.
fn dropping_scale() -> ConvertOptions {
    ConvertOptions {
        drop_scale: true,
        ..ConvertOptions::default()
    }
}

fn decode_unscaled(a: &Anim) -> Animation {
    let mut d = a.decode(DecodeMode::Engine).unwrap();
    for c in &mut d.channels {
        c.scales = None;
    }
    d
}

#[test]
fn every_character_poses_the_same_in_the_other_game() {
    for &(set, cinf_name, anim_names) in CHARACTERS {
        let (cinf, anims) = load(set, cinf_name, anim_names);
        let (c, out) = convert(&cinf, &anims, &dropping_scale());
        for ((name, a), b) in anim_names.iter().zip(&anims).zip(&out) {
            let name = format!("{set}/{name}");
            assert_target_rules(&name, (&cinf, a), &c.cinf.value, b);
            let (da, db) = (decode_unscaled(a), b.decode(DecodeMode::Engine).unwrap());
            assert_eq!(b.version(), a.version(), "{name}: version");
            assert_same_keys(&name, &da, &db, &c.bone_map);
            assert_same_pose(&name, (&cinf, &da), (&c.cinf.value, &db), &c.bone_map);
        }
    }
}

#[test]
fn converted_back_every_character_is_the_original() {
    for &(set, cinf_name, anim_names) in CHARACTERS {
        let (cinf, anims) = load(set, cinf_name, anim_names);
        let (there, out) = convert(&cinf, &anims, &dropping_scale());
        let (back, again) = convert(&there.cinf.value, &out, &dropping_scale());
        for ((name, a), b) in anim_names.iter().zip(&anims).zip(&again) {
            let name = format!("{set}/{name}");
            let (da, db) = (decode_unscaled(a), b.decode(DecodeMode::Engine).unwrap());
            let both = BoneMap {
                from: cinf.game,
                to: cinf.game,
                pairs: there
                    .bone_map
                    .pairs
                    .iter()
                    .map(|&(s, m)| (s, back.bone_map.target_of(m).unwrap()))
                    .collect(),
            };
            assert_same_keys(&name, &da, &db, &both);
            assert_same_pose(&name, (&cinf, &da), (&back.cinf.value, &db), &both);
        }
    }
}

fn skeleton(game: Game, bones: &[(u32, u32)]) -> Cinf {
    Cinf {
        game,
        bones: bones
            .iter()
            .map(|&(id, parent_id)| retro_anim::cinf::Bone {
                id,
                parent_id,
                origin: [0.0, 0.0, id as f32 * 0.25],
                rotations: (game == Game::Mp2).then_some([retro_anim::IDENTITY; 2]),
                linked_ids: vec![parent_id],
            })
            .collect(),
        build_order: bones.iter().map(|b| b.0).collect(),
        names: Vec::new(),
        trailing: Vec::new(),
    }
}

#[test]
fn echoes_ids_close_gaps_and_put_parents_first() {
    // 5's parent is 6: Echoes needs every parent before its child.
    let mp1 = skeleton(Game::Mp1, &[(3, 2), (4, 3), (6, 3), (5, 6)]);
    let map = BoneMap::for_skeleton(&mp1, Game::Mp2).unwrap();
    assert_eq!(map.pairs, vec![(3, 0), (4, 1), (6, 2), (5, 3)]);
    let echoes = retro_anim::convert::convert_cinf(&mp1, &map).unwrap().value;
    assert!(echoes.validate().is_empty(), "{:?}", echoes.validate());
    let parents: Vec<(u32, u32)> = echoes.bones.iter().map(|b| (b.id, b.parent_id)).collect();
    assert_eq!(parents, vec![(0, 97), (1, 0), (2, 0), (3, 2)]);
    // The linked ids follow, the root's sentinel 2 becoming 97.
    let links: Vec<Vec<u32>> = echoes.bones.iter().map(|b| b.linked_ids.clone()).collect();
    assert_eq!(links, vec![vec![97], vec![0], vec![0], vec![2]]);
    assert_eq!(echoes.build_order, vec![0, 1, 2, 3]);
    // Back: id + 3, the sentinel 2 again.
    let back_map = BoneMap::for_skeleton(&echoes, Game::Mp1).unwrap();
    assert_eq!(back_map.pairs, vec![(0, 3), (1, 4), (2, 5), (3, 6)]);
    let back = retro_anim::convert::convert_cinf(&echoes, &back_map)
        .unwrap()
        .value;
    assert!(back.validate().is_empty(), "{:?}", back.validate());
    assert_eq!(back.bones[0].parent_id, 2);
    assert!(back.bones.iter().all(|b| b.rotations.is_none()));
}

#[test]
fn skeletons_that_cannot_be_numbered_are_refused_by_name() {
    let refused = |c: &Cinf, to: Game| BoneMap::for_skeleton(c, to).unwrap_err().to_string();
    let mp1 = |b: &[(u32, u32)]| skeleton(Game::Mp1, b);
    assert!(refused(&mp1(&[(4, 2), (5, 4)]), Game::Mp2)
        .contains("no bone 3, the root in Metroid Prime"));
    assert!(refused(&mp1(&[(3, 4), (4, 2)]), Game::Mp2)
        .contains("bone 3 (the root-motion bone) has parent bone 4"));
    assert!(refused(&mp1(&[(3, 2), (4, 5), (5, 4)]), Game::Mp2)
        .contains("bones 4, 5 do not reach the root"));
    assert!(refused(&mp1(&[(3, 2), (3, 2)]), Game::Mp2).contains("bone id 3 appears twice"));
    let many: Vec<(u32, u32)> = (3..101).map(|i| (i, if i == 3 { 2 } else { 3 })).collect();
    assert!(refused(&mp1(&many), Game::Mp2).contains("at most 97 bones"));
    assert!(refused(&mp1(&[(3, 2)]), Game::Mp1).contains("already a Metroid Prime skeleton"));
    let echoes = |b: &[(u32, u32)]| skeleton(Game::Mp2, b);
    assert!(refused(&echoes(&[(0, 97), (98, 0)]), Game::Mp1)
        .contains("bone 98 has no Metroid Prime id"));
    assert!(refused(&echoes(&[(1, 97)]), Game::Mp1)
        .contains("no bone 0, the root in Metroid Prime 2: Echoes"));
    assert!(refused(&echoes(&[(0, 97), (1, 2), (2, 1)]), Game::Mp1)
        .contains("bones 1, 2 do not reach the root"));
}

#[test]
fn echoes_scale_is_refused_unless_dropped() {
    let (cinf, anims) = load("vectors-echoes", "v2_rotless.cinf", &["v2_rotless.anim"]);
    let c = convert_character(&cinf, &anims, Game::Mp1, &ConvertOptions::default()).unwrap();
    let err = c.anims[0].as_ref().unwrap_err().to_string();
    assert!(
        err.contains("bone 1 is scaled")
            && err.contains("at key 0")
            && err.contains("--drop-scale"),
        "{err}"
    );
    let dropped = convert_character(&cinf, &anims, Game::Mp1, &dropping_scale()).unwrap();
    let a = dropped.anims[0].as_ref().unwrap();
    assert!(
        a.notes
            .iter()
            .any(|n| n.starts_with("bone 1 is scaled") && n.ends_with("left out")),
        "{:?}",
        a.notes
    );
    let d = a.value.decode(DecodeMode::Engine).unwrap();
    assert!(d.channels.iter().all(|c| c.scales.is_none()));
    // Bone 4 did nothing but scale: its channel goes; bone 2, translation only, gets the
    // identity rotation Metroid Prime needs.
    assert!(d.channel(7).is_none());
    assert!(d
        .channel(5)
        .unwrap()
        .rotations
        .iter()
        .all(|q| *q == retro_anim::IDENTITY));
}

#[test]
fn scale_of_exactly_one_goes_without_asking() {
    let (cinf, mut anims) = load("vectors-echoes", "v0_small.cinf", &["v0_small.anim"]);
    let Anim::V0(v0) = &mut anims[0] else {
        panic!("v0_small is version 0")
    };
    v0.scale_keys.iter_mut().for_each(|s| *s = [1.0; 3]);
    let c = convert_character(&cinf, &anims, Game::Mp1, &ConvertOptions::default()).unwrap();
    let a = c.anims[0].as_ref().unwrap();
    assert!(
        a.notes.iter().all(|n| !n.contains("scaled")),
        "{:?}",
        a.notes
    );
}

#[test]
fn event_ids_follow_the_target_game() {
    let (cinf, anims) = load("vectors-echoes", "v2_gaps.cinf", &["v2_gaps.anim"]);
    let opts = ConvertOptions {
        evnt_id: 0x1234_5678,
        ..ConvertOptions::default()
    };
    let c = convert_character(&cinf, &anims, Game::Mp1, &opts).unwrap();
    let mp1 = &c.anims[0].as_ref().unwrap().value;
    assert_eq!(mp1.decode(DecodeMode::Engine).unwrap().evnt_id, 0x1234_5678);
    // And back to Echoes, which holds no EVNT id: noted.
    let back =
        convert_character(&c.cinf.value, std::slice::from_ref(mp1), Game::Mp2, &opts).unwrap();
    let b = back.anims[0].as_ref().unwrap();
    assert_eq!(b.value.decode(DecodeMode::Engine).unwrap().evnt_id, 0);
    assert!(
        b.notes
            .iter()
            .any(|n| n.starts_with("EVNT 12345678 left out")),
        "{:?}",
        b.notes
    );
}

mod random {
    use super::*;
    use proptest::prelude::*;
    use retro_anim::encode::{encode_v0, encode_v2, EncodeOptions};
    use retro_anim::Channel;
    use test_support::axis_angle;

    /// A Metroid Prime skeleton: bone 3 the root, the others' ids drawn from 4..100 (gaps, and
    /// parents with larger ids than their children), each hung on an earlier bone.
    fn mp1_skeleton() -> impl Strategy<Value = Cinf> {
        (
            prop::sample::subsequence((4u32..100).collect::<Vec<_>>(), 1..12).prop_shuffle(),
            prop::collection::vec(
                (
                    any::<prop::sample::Index>(),
                    prop::array::uniform3(-1.0f32..1.0),
                ),
                12,
            ),
        )
            .prop_map(|(ids, shape)| {
                let mut bones = vec![(3u32, 2u32, [0.0f32; 3])];
                for (i, &id) in ids.iter().enumerate() {
                    let (parent, o) = &shape[i];
                    bones.push((id, bones[parent.index(bones.len())].0, *o));
                }
                let mut c = skeleton(
                    Game::Mp1,
                    &bones.iter().map(|b| (b.0, b.1)).collect::<Vec<_>>(),
                );
                for (b, src) in c.bones.iter_mut().zip(&bones) {
                    b.origin = src.2;
                }
                c
            })
    }

    /// Per bone: animated, translated, turning axis, degrees per frame, translation.
    type BoneSeed = (bool, bool, [f64; 3], f64, [f32; 3]);

    /// An animation of some of the skeleton's bones (bone 3 among them or not), keys at every
    /// frame, turning up to 40° between frames, some bones translated.
    fn animation(cinf: &Cinf, seed: &[BoneSeed], frames: usize) -> Animation {
        let channels = cinf
            .bones
            .iter()
            .zip(seed)
            .enumerate()
            .filter(|(i, (_, s))| s.0 || *i == 1) // at least one channel
            .map(|(_, (b, &(_, moves, axis, speed, t)))| Channel {
                bone_id: b.id,
                rotations: (0..frames)
                    .map(|f| axis_angle(axis, speed * f as f64))
                    .collect(),
                translations: moves.then(|| {
                    (0..frames)
                        .map(|f| t.map(|x| x * (1.0 + 0.1 * f as f32)))
                        .collect()
                }),
                ..Channel::default()
            })
            .collect();
        Animation {
            game: Game::Mp1,
            format_version: 0,
            duration: (frames - 1) as f32 / 30.0,
            interval: 1.0 / 30.0,
            frames: (0..frames as u32).collect(),
            channels,
            ..Animation::default()
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(48), ..ProptestConfig::default() })]

        /// Random skeletons and animations, version 0 and 2: converted to Echoes they pose the
        /// same joints, follow its rules and keep every key; converted back they are the
        /// original skeleton and keys again.
        #[test]
        fn random_characters_pose_the_same_in_echoes_and_back(
            cinf in mp1_skeleton(),
            seed in prop::collection::vec((any::<bool>(), any::<bool>(), prop::array::uniform3(-1.0f64..1.0), -40.0f64..40.0, prop::array::uniform3(-0.5f32..0.5)), 12),
            frames in 2usize..8,
            v2 in any::<bool>(),
        ) {
            let a = animation(&cinf, &seed, frames);
            let encoded = if v2 {
                let opts = EncodeOptions { max_rotation_error_deg: 0.5, max_translation_error: 0.005, ..EncodeOptions::default() };
                encode_v2(&a, &opts, Some(&cinf)).unwrap()
            } else {
                encode_v0(&a, Some(&cinf)).unwrap()
            };
            let anim = encoded.anim;
            let (c, out) = convert(&cinf, std::slice::from_ref(&anim), &ConvertOptions::default());
            let echoes = &c.cinf.value;
            assert_target_rules("random", (&cinf, &anim), echoes, &out[0]);
            let (da, db) = (anim.decode(DecodeMode::Engine).unwrap(), out[0].decode(DecodeMode::Engine).unwrap());
            assert_same_keys("random", &da, &db, &c.bone_map);
            assert_same_pose("random", (&cinf, &da), (echoes, &db), &c.bone_map);
            let (back, again) = convert(echoes, &out, &ConvertOptions::default());
            let both = BoneMap {
                from: Game::Mp1,
                to: Game::Mp1,
                pairs: c.bone_map.pairs.iter().map(|&(s, m)| (s, back.bone_map.target_of(m).unwrap())).collect(),
            };
            let dc = again[0].decode(DecodeMode::Engine).unwrap();
            assert_same_keys("random back", &da, &dc, &both);
            assert_same_pose("random back", (&cinf, &da), (&back.cinf.value, &dc), &both);
        }
    }
}

/// The characters with a model whose root rests at the origin (where both engines put the
/// root-bound vertices alike), their skins converted with them: every vertex is skinned to
/// the same place in the other game at every frame.
#[test]
fn converted_skins_put_every_vertex_where_the_source_does() {
    use retro_anim::convert::convert_cskr;
    use retro_anim::cskr::{bone_transforms, Cskr};
    use retro_anim::Cmdl;
    let characters: &[(&str, &str, &[&str])] = &[
        (
            "vectors-character",
            "humanoid",
            &["humanoid_walk.anim", "humanoid_wave.anim"],
        ),
        ("vectors-echoes-character", "warden", &["warden_walk.anim"]),
        ("vectors-echoes-character", "mote", &["mote_float.anim"]),
    ];
    for &(set, name, anim_names) in characters {
        let game = game_of(set);
        let (cinf, anims) = load(set, &format!("{name}.cinf"), anim_names);
        let cskr = Cskr::parse(&vector_bytes(set, &format!("{name}.cskr")), game).unwrap();
        let cmdl = Cmdl::parse(&vector_bytes(set, &format!("{name}.cmdl")), game).unwrap();
        let positions = &cmdl.positions[..cmdl.counts().positions];
        let (c, out) = convert(&cinf, &anims, &ConvertOptions::default());
        let skin = convert_cskr(&cskr, &c.bone_map).unwrap().value;
        let dst_cinf = &c.cinf.value;
        assert_eq!(skin.game(), dst_cinf.game);
        assert!(
            skin.validate(Some(dst_cinf), Some(positions.len()), None)
                .iter()
                .all(|f| f.severity != Severity::Error),
            "{name}: {:?}",
            skin.validate(Some(dst_cinf), Some(positions.len()), None)
        );
        assert_eq!(
            Cskr::parse(&skin.write(), dst_cinf.game).unwrap().write(),
            skin.write()
        );
        let (rs, rd) = (Rig::new(&cinf), Rig::new(dst_cinf));
        for (a, b) in anims.iter().zip(&out) {
            let (da, db) = (
                a.decode(DecodeMode::Engine).unwrap(),
                b.decode(DecodeMode::Engine).unwrap(),
            );
            for t in times(&da) {
                let opts = PoseOptions::default();
                let want = cskr.skin_positions(
                    positions,
                    &cinf,
                    &bone_transforms(&rs.pose(&da, t, &opts)),
                );
                let got = skin.skin_positions(
                    positions,
                    dst_cinf,
                    &bone_transforms(&rd.pose(&db, t, &opts)),
                );
                for (i, (w, g)) in want.iter().zip(&got).enumerate() {
                    let d = w
                        .iter()
                        .zip(g)
                        .map(|(x, y)| (x - y).abs())
                        .fold(0.0, f32::max);
                    assert!(d <= 1e-5, "{name} t={t} vertex {i}: {w:?} vs {g:?}");
                }
            }
        }
    }
}

/// Echoes poses channel i as bone i whatever id the channel stores; the conversion carries
/// what the engine shows, and says so.
#[test]
fn an_echoes_channel_is_the_bone_of_its_place() {
    let (cinf, mut anims) = load("vectors-echoes", "v2_gaps.cinf", &["v2_gaps.anim"]);
    let Anim::V2(v2) = &mut anims[0] else {
        panic!("v2_gaps is version 2")
    };
    // The root stays first; channels 1 and 2 swap their stored ids.
    let (a, b) = (v2.channels[1].bone_id, v2.channels[2].bone_id);
    v2.channels[1].bone_id = b;
    v2.channels[2].bone_id = a;
    let c = convert_character(&cinf, &anims, Game::Mp1, &dropping_scale()).unwrap();
    let out = c.anims[0].as_ref().unwrap();
    let (da, db) = (
        decode_unscaled(&anims[0]),
        out.value.decode(DecodeMode::Engine).unwrap(),
    );
    assert_same_pose(
        "swapped ids",
        (&cinf, &da),
        (&c.cinf.value, &db),
        &c.bone_map,
    );
    assert!(
        out.notes.iter().any(|n| n
            == "channel 1 stores bone id 2; Echoes poses it as bone 1, and so it is converted"),
        "{:?}",
        out.notes
    );
}

/// Where the two engines put a root that does not rest at the origin differs; the conversion
/// says so, in either direction (the drone's and Echoes' v0_small's roots are off the origin).
#[test]
fn a_root_off_the_origin_is_noted() {
    for (set, cinf_name, root) in [
        ("vectors-character", "drone.cinf", 3),
        ("vectors-echoes", "v0_small.cinf", 0),
    ] {
        let (cinf, _) = load(set, cinf_name, &[]);
        let c =
            convert_character(&cinf, &[], other(cinf.game), &ConvertOptions::default()).unwrap();
        let want = format!("root bone {root} rests at (");
        assert!(
            c.cinf.notes.iter().any(|n| n.starts_with(&want)
                && n.contains("Metroid Prime poses its root there, Echoes at the origin")),
            "{set}/{cinf_name}: {:?}",
            c.cinf.notes
        );
    }
    let (humanoid, _) = load("vectors-character", "humanoid.cinf", &[]);
    let c = convert_character(&humanoid, &[], Game::Mp2, &ConvertOptions::default()).unwrap();
    assert!(c.cinf.notes.is_empty(), "{:?}", c.cinf.notes);
}

/// Found by fuzzing: a version 0 file with no keys and a translated channel became an Echoes
/// file whose two translation tracks both claimed track 0 (the track number came from the keys
/// laid out so far), which no reader accepts. Tracks now count up whatever the key count.
#[test]
fn a_version_0_file_without_keys_converts_to_a_readable_one() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions/v0_no_keys.anim");
    let anim = Anim::parse(&std::fs::read(path).unwrap(), Game::Mp1).unwrap();
    let (cinf, _) = load("vectors", "v0_small.cinf", &[]);
    let c = convert_character(&cinf, &[anim], Game::Mp2, &ConvertOptions::default()).unwrap();
    let out = &c.anims[0].as_ref().unwrap().value;
    let again = Anim::parse(&out.write(), Game::Mp2).unwrap();
    let d = again.decode(DecodeMode::Engine).unwrap();
    assert_eq!(d.key_count(), 0);
    assert_eq!(
        d.channels
            .iter()
            .filter(|c| c.translations.is_some())
            .count(),
        2
    );
}
