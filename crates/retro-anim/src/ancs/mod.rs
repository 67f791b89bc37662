//! ANCS animated character sets of MP1 and MP2 (CONTAINERS.md §3, §6.3): the character set
//! (models, skins, skeletons, animation names, PAS states, particles, bounds, effects, overlays,
//! index lists, and MP2's CSPP, scale flag and indexed bounds) and the animation set
//! (meta-animation trees, transitions, additive and half transitions, then MP1's ANIM/EVNT table
//! or MP2's embedded event sets, see [`EventSet`] and [`Ancs::events_for_meta`]).
//!
//! Every part is parsed structurally and kept as read (table counts, unused strings, raw bool
//! bytes, f32 bit patterns, list order, trailing padding), so an unmodified parse writes back
//! byte for byte (§3.12).
//!
//! ```
//! use retro_anim::ancs::Ancs;
//! let bytes = include_bytes!("../../../../tests-data/vectors-character/ancs_spec_minimal.ancs");
//! let ancs = Ancs::parse(bytes, retro_anim::Game::Mp1)?;
//! assert_eq!(ancs.write(), bytes.to_vec()); // byte-exact
//! let index = ancs.character_index();
//! assert_eq!(index[0].animations[0].anim_ids(), vec![0x4444_4444]);
//! assert_eq!(index[0].animations[0].anims[0].evnt, Some(0x5555_5555));
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::anim::CharAnimTime;
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::pak::FourCC;
use crate::Game;
use std::borrow::Cow;

mod animation_set;
mod character;
mod events;
mod index;
#[cfg(feature = "json")]
mod json_form;
mod meta_anim;
mod meta_trans;
mod pas;

pub use animation_set::*;
pub use character::*;
pub use events::*;
pub use index::*;
pub use meta_anim::*;
pub use meta_trans::*;
pub use pas::*;

/// Deepest accepted nesting of meta-animation / meta-transition trees. The format has no limit,
/// but retail trees are a few levels deep and recursion on hostile input must stay bounded.
pub const MAX_TREE_DEPTH: usize = 64;

/// Smallest character: index, T, empty name, three ids, empty name list, PAS header, three
/// empty particle lists, the unknown u32.
const CHARACTER_MIN_SIZE: usize = 4 + 2 + 1 + 12 + 4 + 12 + 12 + 4;

/// Smallest MetaAnim: a Random or Sequence with no children.
const META_MIN_SIZE: usize = 8;

/// Smallest MetaTrans: a Snap.
const TRANS_MIN_SIZE: usize = 4;

/// A parsed ANCS file (either game).
#[derive(Debug, Clone, PartialEq)]
pub struct Ancs {
    /// The game whose layout the file uses (MP1 §3, MP2 §6.3).
    pub game: Game,
    /// 0x00: file version (1; read, not checked by the engine).
    pub version: u16,
    /// The characters.
    pub character_set: CharacterSet,
    /// The shared animation set.
    pub animation_set: AnimationSet,
    /// Bytes after the animation set (normally 0xFF PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

/// The character set (§3.2).
#[derive(Debug, Clone, PartialEq)]
pub struct CharacterSet {
    /// Character-set version (1).
    pub version: u16,
    /// The characters in file order.
    pub characters: Vec<Character>,
}

fn lossy(b: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(b)
}

fn write_u32s(w: &mut ByteWriter, v: &[u32]) {
    w.u32(v.len() as u32);
    for &x in v {
        w.u32(x);
    }
}

fn read_vec3(
    r: &mut ByteReader<'_>,
    x: &'static str,
    y: &'static str,
    z: &'static str,
) -> Result<[f32; 3]> {
    Ok([r.f32(x)?, r.f32(y)?, r.f32(z)?])
}

fn write_vec3(w: &mut ByteWriter, v: &[f32; 3]) {
    for &c in v {
        w.f32(c);
    }
}

impl Ancs {
    /// Parses a whole ANCS file. Bytes after the animation set are kept as
    /// [`Ancs::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let version = r.u16("ANCS version")?;
        let set_version = r.u16("character set version")?;
        let characters = r.list("character count", CHARACTER_MIN_SIZE, |r| {
            Character::read(r, game)
        })?;
        let animation_set = AnimationSet::read(&mut r, game)?;
        Ok(Ancs {
            game,
            version,
            character_set: CharacterSet {
                version: set_version,
                characters,
            },
            animation_set,
            trailing: r.rest().to_vec(),
        })
    }

    /// Writes the file back; for an unmodified parse, the input byte for byte.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u16(self.version);
        w.u16(self.character_set.version);
        w.u32(self.character_set.characters.len() as u32);
        for c in &self.character_set.characters {
            c.write(&mut w, self.game);
        }
        self.animation_set.write(&mut w);
        w.bytes(&self.trailing);
        w.into_vec()
    }
}

/// Which game an ANCS belongs to, where the bytes tell: the file parses completely (up to
/// 0xFF padding) as exactly one game's layout. None when both or neither parse.
pub fn sniff_game(bytes: &[u8]) -> Option<Game> {
    Game::the_only_fit(|game| {
        Ancs::parse(bytes, game).is_ok_and(|a| a.trailing.iter().all(|&b| b == 0xFF))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &[u8] =
        include_bytes!("../../../../tests-data/vectors-character/ancs_spec_minimal.ancs");

    fn play(anim: u32, index: u32, name: &[u8]) -> MetaAnim {
        MetaAnim::Play(Primitive {
            anim,
            index,
            name: name.to_vec(),
            start_time: CharAnimTime::from_seconds(0.0),
        })
    }

    fn character(t: u16) -> Character {
        Character {
            index: 0,
            table_count: t,
            name: b"C".to_vec(),
            cmdl: 1,
            cskr: 2,
            cinf: 3,
            animation_names: vec![AnimName {
                local_id: 0,
                unused: b"x".to_vec(),
                name: b"A".to_vec(),
            }],
            pas: PasDatabase {
                magic: FourCC::new(b"PAS4"),
                default_state: 0,
                states: vec![PasState {
                    state_id: 0,
                    parms: (0..5)
                        .map(|t| ParmInfo {
                            parm_type: t,
                            weight_function: 3,
                            weight: 1.0,
                            min: PasValue::read(&mut ByteReader::new(&[0; 4]), t, "v").unwrap(),
                            max: PasValue::read(&mut ByteReader::new(&[1; 4]), t, "v").unwrap(),
                        })
                        .collect(),
                    anims: vec![PasAnim {
                        anim_id: 0,
                        values: vec![
                            PasValue::Int(-1),
                            PasValue::UInt(2),
                            PasValue::Float(0.5),
                            PasValue::Bool(7),
                            PasValue::Enum(3),
                        ],
                    }],
                }],
            },
            particles: ParticleResData {
                part: vec![9],
                swhc: vec![],
                list3: vec![8],
                list4: (t > 5).then(|| vec![5, 5, 1]),
                spsc: None,
                srsc: None,
            },
            unknown: 0xDEAD,
            bounds: (t > 1).then(Vec::new),
            effects: (t > 2).then(Vec::new),
            overlay: (t > 3).then_some((0, 0)),
            animation_index_list: (t > 4).then(|| vec![0]),
            spatial_primitives: None,
            animated_scale: None,
            indexed_bounds: None,
        }
    }

    fn set(u: u16) -> AnimationSet {
        let deep = MetaAnim::Sequence(vec![
            MetaAnim::Random(vec![
                RandomChild {
                    anim: MetaAnim::PhaseBlend(Box::new(Blend {
                        a: play(10, 0, b"A"),
                        b: play(11, 1, b"B"),
                        blend: 0.25,
                        flag: 2,
                    })),
                    threshold: 50,
                },
                RandomChild {
                    anim: play(10, 0, b"A"),
                    threshold: 100,
                },
            ]),
            play(12, 2, b"C"),
        ]);
        AnimationSet {
            table_count: u,
            animations: vec![NamedMetaAnim {
                name: b"A".to_vec(),
                meta: deep,
            }],
            transitions: vec![Transition {
                unknown: 0,
                anim_a: 0,
                anim_b: 1,
                trans: MetaTrans::PhaseTrans(TransParams {
                    duration: CharAnimTime::from_seconds(0.5),
                    unknown: 3,
                    run_a: 0,
                    flags: 7,
                }),
            }],
            default_transition: MetaTrans::MetaAnim(play(10, 0, b"A")),
            additive: (u > 1).then(|| AdditiveAnims {
                entries: vec![],
                default_fade_in: 0.25,
                default_fade_out: 0.5,
            }),
            half_transitions: (u > 2).then(|| {
                vec![HalfTransition {
                    anim_index: 0,
                    trans: MetaTrans::Snap,
                }]
            }),
            animation_resources: (u > 3).then(|| vec![AnimResource { anim: 10, evnt: 20 }]),
            event_sets: None,
        }
    }

    #[test]
    fn minimal_example_round_trips() {
        let a = Ancs::parse(MINIMAL, crate::Game::Mp1).unwrap();
        assert_eq!(a.write(), MINIMAL);
        let c = &a.character_set.characters[0];
        assert_eq!(c.name_str(), "Dummy");
        assert_eq!(c.animation_index_list.as_deref(), Some(&[0][..]));
        assert_eq!(
            a.animation_set.evnt_for_anim(0x4444_4444),
            Some(0x5555_5555)
        );
    }

    #[test]
    fn every_table_count_consumes_exactly_its_bytes() {
        for t in 0..=6 {
            for u in 0..=4 {
                let ancs = Ancs {
                    game: crate::Game::Mp1,
                    version: 1,
                    character_set: CharacterSet {
                        version: 1,
                        characters: vec![character(t)],
                    },
                    animation_set: set(u),
                    trailing: vec![0xFF; 3],
                };
                let bytes = ancs.write();
                let back = Ancs::parse(&bytes, crate::Game::Mp1).unwrap();
                assert_eq!(back, ancs, "T={t} U={u}");
                assert_eq!(back.write(), bytes);
                for n in 0..bytes.len() - 3 {
                    assert!(
                        Ancs::parse(&bytes[..n], crate::Game::Mp1).is_err(),
                        "T={t} U={u} len {n}"
                    );
                }
            }
        }
    }

    #[test]
    fn index_resolves_trees() {
        let ancs = Ancs {
            game: crate::Game::Mp1,
            version: 1,
            character_set: CharacterSet {
                version: 1,
                characters: vec![character(6)],
            },
            animation_set: set(4),
            trailing: vec![],
        };
        let idx = ancs.character_index();
        let a = &idx[0].animations[0];
        assert_eq!(a.meta_index, Some(0));
        assert_eq!(a.kind, Some(MetaKind::Sequence));
        assert_eq!(
            a.primitives.iter().map(|p| p.anim).collect::<Vec<_>>(),
            [10, 11, 10, 12]
        );
        assert_eq!(a.anim_ids(), [10, 11, 12]);
        assert_eq!(a.anims[0].evnt, Some(20));
        assert_eq!(a.anims[1].evnt, None);
        // Without an index list nothing resolves, and the JSON says so with nulls.
        let mut no_list = ancs.clone();
        no_list.character_set.characters[0] = character(4);
        let a = &no_list.character_index()[0].animations[0];
        assert_eq!((a.meta_index, a.kind), (None, None));
        #[cfg(feature = "json")]
        assert!(no_list.to_json().contains("\"meta_index\": null"));
    }

    #[test]
    fn unknown_kinds_are_fatal() {
        let mut bytes = MINIMAL.to_vec();
        // The Play kind word of the only meta-animation sits at 0x8A.
        bytes[0x8A..0x8E].copy_from_slice(&5u32.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-animation kind",
                offset: 0x8A,
                ..
            })
        ));
        // The default transition's kind word (Snap) at 0xA7.
        let mut bytes = MINIMAL.to_vec();
        bytes[0xA7..0xAB].copy_from_slice(&4u32.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-transition kind",
                offset: 0xA7,
                ..
            })
        ));
    }

    #[test]
    fn deep_trees_are_refused_without_recursing_forever() {
        // A chain of Sequence nodes with one child each, far deeper than the limit.
        let mut bytes = MINIMAL[..0x8A].to_vec();
        for _ in 0..10_000 {
            bytes.extend_from_slice(&4u32.to_be_bytes());
            bytes.extend_from_slice(&1u32.to_be_bytes());
        }
        bytes.extend_from_slice(&[0; 64]);
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-animation kind",
                ..
            })
        ));
    }

    #[test]
    fn huge_counts_fail_without_allocating() {
        let mut bytes = MINIMAL.to_vec();
        bytes[4..8].copy_from_slice(&u32::MAX.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::CountTooLarge {
                field: "character count",
                offset: 4,
                ..
            })
        ));
        let mut bytes = MINIMAL.to_vec();
        bytes[0x81..0x85].copy_from_slice(&u32::MAX.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::CountTooLarge {
                field: "meta-animation count",
                ..
            })
        ));
    }

    #[test]
    fn pas_parameter_types_are_checked() {
        let mut c = character(5);
        c.pas.states[0].parms[0].parm_type = 9;
        let ancs = Ancs {
            game: crate::Game::Mp1,
            version: 1,
            character_set: CharacterSet {
                version: 1,
                characters: vec![c],
            },
            animation_set: set(4),
            trailing: vec![],
        };
        assert!(matches!(
            Ancs::parse(&ancs.write(), crate::Game::Mp1),
            Err(Error::BadValue {
                field: "PAS parameter type",
                ..
            })
        ));
    }
}
