#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! CMDL models of both games (`tests-data/vectors-character`, `vectors-echoes-character`):
//! canonical JSON, byte-exact rewrites, meshes, malformed, truncated and absurd inputs,
//! synthetic models covering every primitive type and index size, game detection, the inputs
//! fuzzing found, and fuzzed inputs.

use proptest::prelude::*;
use retro_anim::cmdl::{
    self, va_attributes, Attribute, Cmdl, Material, MaterialSet, NormalArray, Primitive, Surface,
    UvSource, VertexIndices, VertexLayout, MAGIC, MATERIAL_LIGHTMAP_UVS,
};
use retro_anim::cskr::{Cskr, Footer, SkinRule, TrailerCount, Weight};
use retro_anim::{Error, Game};
use serde_json::Value;
use std::path::PathBuf;
use test_support::{
    assert_same_text, flip_bits, manifest_cases_of, set_bytes, vector_bytes, vector_files_bytes,
    vector_json, vector_text,
};

/// An input the fuzz targets found (`tests/fuzz-regressions/`), kept so the fix stays fixed.
fn input(name: &str) -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions")
        .join(name);
    std::fs::read(p).unwrap()
}

/// A material whose vertex layout has no indexed attribute makes every vertex 0 bytes long, so a
/// 3-byte primitive header could claim 65535 vertices (a 40 MB triangle list from a 1.7 KB
/// file, found by `parse_cmdl` under `-malloc_limit_mb=32`). It is now an error.
#[test]
fn zero_byte_vertices_are_refused() {
    let err = Cmdl::parse(
        &input("cmdl_zero_byte_vertices.cmdl"),
        retro_anim::Game::Mp1,
    )
    .unwrap_err();
    assert!(err.to_string().contains("no indexed attribute"), "{err}");
    assert!(err.to_string().contains("byte 0x"), "{err}");
}

/// MP1 (§5).
mod mp1 {
    use super::*;

    const MP1: &str = "vectors-character";

    #[test]
    fn cmdl_vectors_json_and_rewrite() {
        let cs = manifest_cases_of(MP1, "cmdl");
        assert_eq!(cs.len(), 3);
        for c in cs {
            let input = vector_bytes(MP1, c["files"]["input"].as_str().unwrap());
            let want = vector_text(MP1, c["files"]["expected"].as_str().unwrap());
            let name = c["name"].as_str().unwrap();
            let cmdl = Cmdl::parse(&input, retro_anim::Game::Mp1)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(cmdl.write(), input, "{name}");
            assert_same_text(&cmdl.to_json(), &want, name);
            assert!(cmdl.validate().is_empty(), "{name}: {:?}", cmdl.validate());
            if let Some(t) = c["info"]["triangles"].as_array() {
                let mesh = cmdl.mesh().unwrap();
                let got: Vec<u64> = mesh
                    .surfaces
                    .iter()
                    .map(|s| s.triangles.len() as u64)
                    .collect();
                let want: Vec<u64> = t.iter().map(|x| x.as_u64().unwrap()).collect();
                assert_eq!(got, want, "{name}");
            }
        }
    }

    #[test]
    fn malformed_vectors_error_with_section_and_offset() {
        let mut seen = 0;
        for c in manifest_cases_of(MP1, "malformed") {
            let format = c["format"].as_str().unwrap();
            if format != "cmdl" {
                continue;
            }
            seen += 1;
            let name = c["name"].as_str().unwrap();
            let input = vector_bytes(MP1, c["files"]["input"].as_str().unwrap());
            let expect: Value = vector_json(MP1, c["files"]["expect"].as_str().unwrap());
            assert_eq!(expect["outcome"], "error");
            let err = Cmdl::parse(&input, retro_anim::Game::Mp1)
                .map(|_| ())
                .unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains("0x"), "{name}: {msg}");
            let must: &[&str] = match name {
                "bad_cmdl_truncated" => &["section 7", "surface 1", "0x640", "past the end"],
                "bad_cmdl_dl_past_section" => &["surface 1", "display list", "0x80", "0x680"],
                "bad_cmdl_index_range" => &["surface 0", "POS index 256", "positions", "29"],
                other => panic!("unexpected malformed case {other}"),
            };
            for m in must {
                assert!(msg.contains(m), "{name}: {msg:?} lacks {m:?}");
            }
        }
        assert_eq!(seen, 3);
    }

    #[test]
    fn every_truncation_errors_without_panicking() {
        for name in ["cmdl_spec_minimal.cmdl", "humanoid.cmdl", "drone.cmdl"] {
            let input = vector_bytes(MP1, name);
            for cut in 0..input.len() {
                let e = Cmdl::parse(&input[..cut], retro_anim::Game::Mp1)
                    .map(|_| ())
                    .unwrap_err();
                // Every error names where it happened.
                assert!(e.to_string().contains("0x"), "{name} cut {cut}: {e}");
            }
        }
    }

    #[test]
    fn absurd_counts_fail_before_allocating() {
        // CMDL: huge section count, huge material set count, huge extra size.
        let input = vector_bytes(MP1, "cmdl_spec_minimal.cmdl");
        let mut b = input.clone();
        b[0x24..0x28].copy_from_slice(&0xFFFF_FFFFu32.to_be_bytes());
        assert!(matches!(
            Cmdl::parse(&b, retro_anim::Game::Mp1),
            Err(Error::CountTooLarge { offset: 0x24, .. })
        ));
        let mut b = input.clone();
        b[0x28..0x2C].copy_from_slice(&0xFFFF_FFFFu32.to_be_bytes());
        assert!(Cmdl::parse(&b, retro_anim::Game::Mp1)
            .unwrap_err()
            .to_string()
            .contains("material set count"));
        let mut b = input.clone();
        b[0x13C..0x140].copy_from_slice(&0xFFFF_FFF0u32.to_be_bytes());
        let e = Cmdl::parse(&b, retro_anim::Game::Mp1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("surface 0") && e.contains("extra size"), "{e}");
        // A material end offset past its section.
        let mut b = input;
        b[0x68..0x6C].copy_from_slice(&0x1000u32.to_be_bytes());
        let e = Cmdl::parse(&b, retro_anim::Game::Mp1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("material set 0") && e.contains("0x68"), "{e}");
    }

    // Synthetic models

    // ---------------------------------------------------------------------------------------------
    // Synthetic models

    fn pad32(n: usize) -> usize {
        (n + 31) & !31
    }

    fn material(flags: u32, va_flags: u32) -> Material {
        Material {
            flags,
            texture_indices: vec![0],
            va_flags,
            mp2_words: None,
            group_index: 0,
            body: [0u32, 1, 0, 0, 0, 4, 0]
                .iter()
                .flat_map(|w| w.to_be_bytes())
                .collect(),
        }
    }

    struct SurfaceSpec {
        material: u32,
        extra: usize,
        display_list: Vec<u8>,
    }

    /// Builds a model with 32-byte aligned sections from the given parts, the way a game file
    /// is laid out, and returns its bytes.
    fn build(
        flags: u32,
        materials: Vec<Material>,
        positions: Vec<[f32; 3]>,
        normals: NormalArray,
        float_uvs: Vec<[f32; 2]>,
        short_uvs: Option<Vec<[u16; 2]>>,
        surfaces: Vec<SurfaceSpec>,
    ) -> Vec<u8> {
        let mut set = MaterialSet {
            textures: vec![0x1234_5678],
            materials,
            padding: vec![],
        };
        set.padding = vec![0; pad32(set.size()) - set.size()];
        let mut c = Cmdl {
            magic: MAGIC,
            version: 2,
            flags,
            bounds_min: [-1.0; 3],
            bounds_max: [1.0; 3],
            material_sets: vec![set],
            ..Cmdl::default()
        };
        let pad = |n: usize| vec![0u8; pad32(n) - n];
        c.array_padding.positions = pad(12 * positions.len());
        c.array_padding.normals = pad(normals.stride() * normals.len());
        c.array_padding.float_uvs = pad(8 * float_uvs.len());
        if let Some(s) = &short_uvs {
            c.array_padding.short_uvs = pad(4 * s.len());
        }
        c.positions = positions;
        c.normals = normals;
        c.float_uvs = float_uvs;
        c.short_uvs = short_uvs;
        c.surface_table_padding = pad(4 + 4 * surfaces.len());
        for s in surfaces {
            let hs = pad32(0x2C + s.extra);
            c.surfaces.push(Surface {
                mp2_header: None,
                center: [0.0; 3],
                material_index: s.material,
                normal_hint: true,
                pointer_storage: [0, 0],
                normal: [0.0, 0.0, 1.0],
                extra: (0..s.extra as u8).collect(),
                header_padding: vec![0; hs - 0x2C - s.extra],
                display_list: s.display_list,
                padding: vec![],
                primitives: vec![],
            });
        }
        c.surface_end_offsets = c.computed_surface_end_offsets();
        c.write()
    }

    fn pos(i: u16) -> [f32; 3] {
        let f = f32::from(i);
        [f, 2.0 * f, -f]
    }

    fn ix(pairs: &[(Attribute, u16)]) -> VertexIndices {
        VertexIndices::with(pairs)
    }

    /// A model exercising every primitive type and both index sizes, s16 normals, a short-UV
    /// section selected by the material flag, and an extra-data surface.
    #[test]
    fn synthetic_model_decodes_what_was_put_in() {
        use Attribute::{Nrm, Pos, Tex};
        let positions: Vec<[f32; 3]> = (0..300).map(pos).collect();
        // Short normals: -16384 is exactly -1.0, 8192 is 0.5.
        let normals = NormalArray::Short(vec![[0, 0, 16384], [-16384, 8192, 0], [1, -1, 32767]]);
        let float_uvs = vec![[0.0, 1.0], [0.5, 0.25], [-2.0, 3.5]];
        // 0x8000 → 1.0, 0xC000 → 1.5, 0xFFFF → 65535/32768.
        let short_uvs = vec![[0x8000, 0xC000], [0, 0x4000], [0xFFFF, 1]];
        // Material 0: POS16 NRM8 TEX0 16 (short via 0x2000) TEX1 8 (float).
        let va0 = 3 | (2 << 2) | (3 << 8) | (2 << 10);
        // Material 1: POS8 NRM16 TEX0 8 (float: no lightmap flag).
        let va1 = 2 | (3 << 2) | (2 << 8);
        let l0 = VertexLayout {
            attributes: va_attributes(va0),
            tex0_short_uvs: true,
        };
        let l1 = VertexLayout {
            attributes: va_attributes(va1),
            tex0_short_uvs: false,
        };
        let v0 = |p: u16, n: u16, t0: u16, t1: u16| {
            ix(&[(Pos, p), (Nrm, n), (Tex(0), t0), (Tex(1), t1)])
        };
        let v1 = |p: u16, n: u16, t0: u16| ix(&[(Pos, p), (Nrm, n), (Tex(0), t0)]);
        // Surface 0 (material 0, vertex format 2): quads, a strip with a degenerate join, lines
        // and points (no triangles), 16-bit positions above 255.
        let s0 = vec![
            Primitive {
                command: 0x82,
                offset: 0,
                vertices: vec![
                    v0(256, 0, 0, 0),
                    v0(257, 1, 1, 1),
                    v0(258, 2, 2, 2),
                    v0(259, 0, 0, 0),
                ],
            },
            Primitive {
                command: 0x9A,
                offset: 0,
                vertices: vec![
                    v0(10, 0, 0, 0),
                    v0(11, 1, 1, 1),
                    v0(12, 2, 2, 2),
                    v0(12, 2, 2, 2),
                    v0(13, 0, 0, 0),
                    v0(14, 1, 1, 1),
                ],
            },
            Primitive {
                command: 0xAA,
                offset: 0,
                vertices: vec![v0(1, 0, 0, 0), v0(2, 0, 0, 0)],
            },
            Primitive {
                command: 0xB2,
                offset: 0,
                vertices: vec![v0(1, 0, 0, 0), v0(2, 0, 0, 0), v0(3, 0, 0, 0)],
            },
            Primitive {
                command: 0xBA,
                offset: 0,
                vertices: vec![v0(4, 0, 0, 0)],
            },
        ];
        // Surface 1 (material 1, format 1, 24 bytes of extra data): a fan and a triangle list.
        let s1 = vec![
            Primitive {
                command: 0xA1,
                offset: 0,
                vertices: vec![v1(20, 0, 0), v1(21, 1, 1), v1(22, 2, 2), v1(23, 0, 0)],
            },
            Primitive {
                command: 0x91,
                offset: 0,
                vertices: vec![v1(30, 2, 2), v1(31, 1, 1), v1(32, 0, 0)],
            },
        ];
        let dl0 = l0.encode(&s0).unwrap();
        let dl1 = l1.encode(&s1).unwrap();
        // Check the encoder against a hand-written list: 8-bit POS, 16-bit NRM, 8-bit TEX0.
        assert_eq!(
            &dl1[..14],
            &[0xA1, 0, 4, 20, 0, 0, 0, 21, 0, 1, 1, 22, 0, 2]
        );
        let bytes = build(
            0x7,
            vec![
                material(0x80 | MATERIAL_LIGHTMAP_UVS, va0),
                material(0x80, va1),
            ],
            positions.clone(),
            normals,
            float_uvs.clone(),
            Some(short_uvs),
            vec![
                SurfaceSpec {
                    material: 0,
                    extra: 0,
                    display_list: dl0,
                },
                SurfaceSpec {
                    material: 1,
                    extra: 24,
                    display_list: dl1,
                },
            ],
        );
        let c = Cmdl::parse(&bytes, retro_anim::Game::Mp1).unwrap();
        assert_eq!(c.write(), bytes);
        assert!(c.validate().is_empty(), "{:?}", c.validate());
        assert_eq!(c.surfaces[1].header_size(), 0x60);
        // The decoded commands and indices are what was encoded (offsets are the decoder's).
        let strip = |p: &[Primitive]| -> Vec<(u8, Vec<VertexIndices>)> {
            p.iter().map(|p| (p.command, p.vertices.clone())).collect()
        };
        assert_eq!(strip(&c.surfaces[0].primitives), strip(&s0));
        assert_eq!(strip(&c.surfaces[1].primitives), strip(&s1));
        let offsets: Vec<usize> = c.surfaces[0].primitives.iter().map(|p| p.offset).collect();
        // 6-byte vertices (2 + 1 + 2 + 1): 3 + 4·6 = 27, then 3 + 6·6 = 39, 3 + 2·6, 3 + 3·6.
        assert_eq!(offsets, vec![0, 27, 66, 81, 102]);
        // Padding over-counts: 3 short normals (18 bytes) leave room for 5 in 32 bytes.
        assert_eq!(c.capacity().normals, 5);
        assert_eq!(c.counts().normals, 3);
        assert_eq!(c.capacity().float_uvs, 4);
        assert_eq!(c.counts().float_uvs, 3);
        assert_eq!(c.counts().short_uvs, Some(3));
        assert_eq!(c.counts().positions, 260);

        let mesh = c.mesh().unwrap();
        let tri_pos = |si: usize| -> Vec<[u32; 3]> {
            let s = &mesh.surfaces[si];
            s.triangles
                .iter()
                .map(|t| t.map(|i| s.vertices[i as usize].position_index))
                .collect()
        };
        // Quads (0,1,2),(0,2,3); strip even/odd rule, degenerate (12,12,..) joins dropped.
        // Strip: (10,11,12); odd (12,11,12) and even (12,12,13) are degenerate; odd (13,12,14).
        assert_eq!(
            tri_pos(0),
            vec![[256, 257, 258], [256, 258, 259], [10, 11, 12], [13, 12, 14]]
        );
        assert_eq!(c.surfaces[0].decoded_triangles().len(), 2 + 4);
        assert_eq!(tri_pos(1), vec![[20, 21, 22], [20, 22, 23], [30, 31, 32]]);
        assert_eq!(mesh.surfaces[1].reversed_triangles()[0], {
            let t = mesh.surfaces[1].triangles[0];
            [t[0], t[2], t[1]]
        });
        // Values: positions, s16/16384 normals, TEX0 from short UVs (u16/32768), TEX1 float.
        let s = &mesh.surfaces[0];
        assert_eq!(
            s.uv_sources,
            vec![(0, UvSource::Short), (1, UvSource::Float)]
        );
        for v in &s.vertices {
            assert_eq!(v.position, pos(v.position_index as u16));
        }
        let by_pos = |s: &retro_anim::cmdl::MeshSurface, p: u32| {
            s.vertices
                .iter()
                .find(|v| v.position_index == p)
                .cloned()
                .unwrap()
        };
        let v = by_pos(s, 257);
        assert_eq!(v.normal, Some([-1.0, 0.5, 0.0]));
        assert_eq!(v.uvs, vec![[0.0, 0.5], [0.5, 0.25]]);
        let v = by_pos(s, 256);
        assert_eq!(v.normal, Some([0.0, 0.0, 1.0]));
        assert_eq!(v.uvs, vec![[1.0, 1.5], [0.0, 1.0]]);
        let v = by_pos(s, 258);
        assert_eq!(
            v.normal,
            Some([1.0 / 16384.0, -1.0 / 16384.0, 32767.0 / 16384.0])
        );
        assert_eq!(v.uvs[0], [65535.0 / 32768.0, 1.0 / 32768.0]);
        // Material 1 has no lightmap flag: TEX0 reads the float array.
        let s = &mesh.surfaces[1];
        assert_eq!(s.uv_sources, vec![(0, UvSource::Float)]);
        assert_eq!(by_pos(s, 32).uvs, vec![[0.0, 1.0]]);
        assert_eq!(by_pos(s, 30).uvs, vec![[-2.0, 3.5]]);
        // Shared corners are one vertex: the fan's hub appears once.
        assert_eq!(s.vertices.len(), 7);

        // Pair the model with a skin: positions 0..256 rule 0, 256..300 rule 1.
        let cskr = Cskr {
            rules: vec![
                SkinRule {
                    weights: vec![Weight {
                        bone_id: 4,
                        weight: 1.0,
                    }],
                    vertex_count: 256,
                },
                SkinRule {
                    weights: vec![
                        Weight {
                            bone_id: 5,
                            weight: 0.75,
                        },
                        Weight {
                            bone_id: 6,
                            weight: 0.25,
                        },
                    ],
                    vertex_count: 44,
                },
            ],
            footer: Footer::Mp1 {
                vertices: TrailerCount::Count(300),
                normals: TrailerCount::Count(300),
            },
            trailing: vec![],
        };
        let w = cskr.weights_for(by_pos(&mesh.surfaces[0], 256).position_index as usize);
        assert_eq!((w[0].bone_id, w[1].bone_id), (5, 6));
        let w = cskr.weights_for(by_pos(&mesh.surfaces[0], 14).position_index as usize);
        assert_eq!(
            w,
            &[Weight {
                bone_id: 4,
                weight: 1.0
            }]
        );
    }

    #[test]
    fn synthetic_errors_name_surface_and_offset() {
        use Attribute::Pos;
        let l = VertexLayout {
            attributes: va_attributes(2),
            tex0_short_uvs: false,
        };
        let tri = |a: u16, b: u16, c: u16| Primitive {
            command: 0x90,
            offset: 0,
            vertices: vec![ix(&[(Pos, a)]), ix(&[(Pos, b)]), ix(&[(Pos, c)])],
        };
        let one = |va: u32, mat: u32, dl: Vec<u8>| {
            build(
                0,
                vec![material(0, va)],
                vec![[0.0; 3]; 3],
                NormalArray::Float(vec![]),
                vec![],
                None,
                vec![SurfaceSpec {
                    material: mat,
                    extra: 0,
                    display_list: dl,
                }],
            )
        };
        // 3 positions padded to 64 bytes make 5 addressable: index 5 is the first out of range.
        assert!(Cmdl::parse(
            &one(2, 0, l.encode(&[tri(0, 1, 4)]).unwrap()),
            retro_anim::Game::Mp1
        )
        .is_ok());
        let e = Cmdl::parse(
            &one(2, 0, l.encode(&[tri(0, 5, 1)]).unwrap()),
            retro_anim::Game::Mp1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("surface 0") && e.contains("POS index 5"), "{e}");
        // Material index out of range.
        let e = Cmdl::parse(
            &one(2, 3, l.encode(&[tri(0, 1, 2)]).unwrap()),
            retro_anim::Game::Mp1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("surface 0") && e.contains("material 3"), "{e}");
        // A direct attribute.
        let e = Cmdl::parse(&one(1, 0, vec![0; 32]), retro_anim::Game::Mp1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("direct"), "{e}");
        // An unknown command.
        let e = Cmdl::parse(
            &one(2, 0, [vec![0x48, 0, 0], vec![0; 29]].concat()),
            retro_anim::Game::Mp1,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("surface 0") && e.contains("0x48"), "{e}");
        // Vertices running past the display list.
        let mut dl = vec![0u8; 32];
        dl[..3].copy_from_slice(&[0x90, 0x00, 0x40]);
        let e = Cmdl::parse(&one(2, 0, dl), retro_anim::Game::Mp1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("surface 0") && e.contains("run past"), "{e}");
    }

    #[test]
    fn version_1_has_no_material_set_count() {
        let v2 = Cmdl::parse(
            &vector_bytes(MP1, "cmdl_spec_minimal.cmdl"),
            retro_anim::Game::Mp1,
        )
        .unwrap();
        let mut v1 = v2.clone();
        v1.version = 1;
        let bytes = v1.write();
        // 7 sizes from 0x28 end at 0x44: still one 32-byte step to 0x60.
        assert_eq!(bytes.len(), 384);
        let back = Cmdl::parse(&bytes, retro_anim::Game::Mp1).unwrap();
        assert_eq!(back.material_sets.len(), 1);
        assert_eq!(back.write(), bytes);
        assert_eq!(back.mesh().unwrap(), v2.mesh().unwrap());
    }

    // Fuzzing

    fn exercise_cmdl(bytes: &[u8]) {
        if let Ok(c) = Cmdl::parse(bytes, retro_anim::Game::Mp1) {
            assert_eq!(c.write(), bytes);
            let _ = c.to_json();
            let _ = c.validate();
            c.mesh().unwrap();
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(512), ..ProptestConfig::default() })]

        #[test]
        fn random_cmdl_never_panics(mut bytes in prop::collection::vec(any::<u8>(), 0..600), sections in 0u32..12) {
            // Give random data a plausible header so that the section walk is reached.
            if bytes.len() >= 0x2C {
                bytes[4..8].copy_from_slice(&2u32.to_be_bytes());
                bytes[0x24..0x28].copy_from_slice(&sections.to_be_bytes());
                bytes[0x28..0x2C].copy_from_slice(&1u32.to_be_bytes());
            }
            exercise_cmdl(&bytes);
        }

        #[test]
        fn mutated_cmdl_never_panics(which in 0usize..16, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
            let all = vector_files_bytes(MP1, ".cmdl");
            let mut bytes = all[which % all.len()].clone();
            flip_bits(&mut bytes, &flips);
            exercise_cmdl(&bytes);
            let n = bytes.len();
            exercise_cmdl(&bytes[..cut % (n + 1)]);
        }
    }
}

/// MP2 (§6.2): version 4, matrix banks, PNMTXIDX.
mod mp2 {
    use super::*;

    const MP2: &str = "vectors-echoes-character";

    #[test]
    fn cmdl_vectors_rewrite_and_match_json_exactly() {
        let cases = manifest_cases_of(MP2, "cmdl");
        assert_eq!(cases.len(), 4);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = vector_bytes(MP2, c["files"]["input"].as_str().unwrap());
            assert_eq!(cmdl::sniff_game(&bytes), Some(Game::Mp2), "{name}");
            let m = Cmdl::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(m.write(), bytes, "{name}: byte-exact rewrite");
            assert_same_text(
                &m.to_json(),
                &vector_text(MP2, c["files"]["expected"].as_str().unwrap()),
                name,
            );
            assert!(m.validate().is_empty(), "{name}: {:?}", m.validate());
            // The mesh keeps every triangle and gives each vertex its matrix slot.
            let mesh = m.mesh().unwrap();
            for (s, ms) in m.surfaces.iter().zip(&mesh.surfaces) {
                assert_eq!(ms.triangles.len(), s.triangles().len());
                assert_eq!(ms.matrix_bank, s.matrix_bank());
            }
        }
    }

    #[test]
    fn the_version_word_tells_the_game() {
        let mp1 = vector_bytes("vectors-character", "cmdl_spec_minimal.cmdl");
        assert_eq!(cmdl::sniff_game(&mp1), Some(Game::Mp1));
        assert!(matches!(
            Cmdl::parse(&mp1, Game::Mp2),
            Err(Error::UnknownVersion { offset: 4, .. })
        ));
        assert!(Cmdl::parse(&vector_bytes(MP2, "warden.cmdl"), Game::Mp1).is_err());
    }

    #[test]
    fn malformed_files_fail_with_the_offset() {
        let e =
            Cmdl::parse(&vector_bytes(MP2, "bad_cmdl_index_range.cmdl"), Game::Mp2).unwrap_err();
        let Error::BadValue { field, offset, .. } = &e else {
            panic!("{e}")
        };
        assert_eq!(*field, "display list index");
        // The POS index after surface 0's first PNMTXIDX byte.
        let good = Cmdl::parse(&vector_bytes(MP2, "warden.cmdl"), Game::Mp2).unwrap();
        let bad = vector_bytes(MP2, "bad_cmdl_index_range.cmdl");
        let orig = vector_bytes(MP2, "warden.cmdl");
        let first_diff = bad.iter().zip(&orig).position(|(a, b)| a != b).unwrap();
        assert_eq!(*offset, first_diff, "{e}");
        assert!(e.to_string().contains("300"), "{e}");
        assert!(good.positions.len() < 300);
    }

    #[test]
    fn every_truncation_fails_or_parses_a_prefix() {
        for c in manifest_cases_of(MP2, "cmdl") {
            let file = c["files"]["input"].as_str().unwrap();
            let bytes = vector_bytes(MP2, file);
            for n in 0..bytes.len() {
                let r = Cmdl::parse(&bytes[..n], Game::Mp2).map(|m| m.write());
                if let Ok(w) = r {
                    assert_eq!(w, &bytes[..n], "{file} len {n}");
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn mutated_files_rewrite_exactly_and_never_panic(
            which in 0usize..16,
            flips in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        ) {
            for ext in [".cskr", ".cmdl"] {
                let all = vector_files_bytes(MP2, ext);
                let mut bytes = all[which % all.len()].clone();
                set_bytes(&mut bytes, &flips);
                if let Ok(m) = Cmdl::parse(&bytes, Game::Mp2) {
                    prop_assert_eq!(m.write(), bytes.clone());
                    let _ = m.to_json();
                    let _ = m.mesh();
                    let _ = m.validate();
                }
                let _ = cmdl::sniff_game(&bytes);
            }
        }
    }
}
