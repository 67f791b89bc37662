#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! CSKR and CMDL vectors (`tests-data/vectors-character`): canonical JSON, byte-exact
//! rewrites, malformed and truncated inputs, synthetic models covering every primitive type
//! and index size, skinning against the `*.skin.json` poses, and fuzzed inputs.

use proptest::prelude::*;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::{
    va_attributes, Attribute, Cmdl, Material, MaterialSet, NormalArray, Primitive, Surface,
    UvSource, VertexIndices, VertexLayout, MAGIC, MATERIAL_LIGHTMAP_UVS,
};
use retro_anim::cskr::{bone_transforms, Cskr, Footer, SkinRule, TrailerCount, Weight};
use retro_anim::pose::{pose, PoseMode};
use retro_anim::sample::Interpolation;
use retro_anim::{Anim, DecodeMode, Error};
use serde_json::Value;
use std::collections::HashMap;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-character")
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn text(name: &str) -> String {
    String::from_utf8(read(name)).unwrap()
}

fn manifest() -> Value {
    serde_json::from_str(&text("manifest.json")).unwrap()
}

fn cases(kind: &str) -> Vec<Value> {
    manifest()["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["kind"] == kind)
        .cloned()
        .collect()
}

fn assert_same_text(name: &str, got: &str, want: &str) {
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| got.lines().count().min(want.lines().count()));
        panic!(
            "{name} differs at line {}:\n got: {:?}\nwant: {:?}",
            line + 1,
            got.lines().nth(line),
            want.lines().nth(line)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Vectors

#[test]
fn cskr_vectors_json_and_rewrite() {
    let cs = cases("cskr");
    assert_eq!(cs.len(), 3);
    for c in cs {
        let input = read(c["files"]["input"].as_str().unwrap());
        let want = text(c["files"]["expected"].as_str().unwrap());
        let name = c["name"].as_str().unwrap();
        let cskr =
            Cskr::parse(&input, retro_anim::Game::Mp1).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(cskr.write(), input, "{name}");
        assert_same_text(name, &cskr.to_json(), &want);
        assert_eq!(
            cskr.vertex_total(),
            c["info"]["vertex_total"].as_u64().unwrap()
        );
        assert_eq!(cskr.layout().trailing, input.len() - cskr.trailing.len());
    }
}

#[test]
fn cmdl_vectors_json_and_rewrite() {
    let cs = cases("cmdl");
    assert_eq!(cs.len(), 3);
    for c in cs {
        let input = read(c["files"]["input"].as_str().unwrap());
        let want = text(c["files"]["expected"].as_str().unwrap());
        let name = c["name"].as_str().unwrap();
        let cmdl =
            Cmdl::parse(&input, retro_anim::Game::Mp1).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(cmdl.write(), input, "{name}");
        assert_same_text(name, &cmdl.to_json(), &want);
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
fn character_skins_match_their_models() {
    for ch in ["humanoid", "drone"] {
        let cmdl = Cmdl::parse(&read(&format!("{ch}.cmdl")), retro_anim::Game::Mp1).unwrap();
        let cskr = Cskr::parse(&read(&format!("{ch}.cskr")), retro_anim::Game::Mp1).unwrap();
        let cinf = Cinf::parse(&read(&format!("{ch}.cinf")), retro_anim::Game::Mp1).unwrap();
        let counts = cmdl.counts();
        let findings = cskr.validate(Some(&cinf), Some(counts.positions), Some(counts.normals));
        assert!(findings.is_empty(), "{ch}: {findings:?}");
        // Every mesh vertex finds its rule through its position index.
        for s in cmdl.mesh().unwrap().surfaces {
            for v in &s.vertices {
                let w = cskr.weights_for(v.position_index as usize);
                assert!(!w.is_empty() && w.len() <= 3, "{ch}");
            }
        }
    }
    // cskr_small: the 0.9 sum and the fourth weight are reported as warnings only.
    let small = Cskr::parse(&read("cskr_small.cskr"), retro_anim::Game::Mp1).unwrap();
    let rules: Vec<_> = small
        .validate(None, Some(6), Some(6))
        .iter()
        .map(|f| f.rule)
        .collect();
    // Rule 1's first three weights sum to 0.875 (its fourth is ignored), rule 2's to 0.9.
    assert_eq!(rules, vec!["weights-ignored", "weight-sum", "weight-sum"]);
}

#[test]
fn malformed_vectors_error_with_section_and_offset() {
    let mut seen = 0;
    for c in cases("malformed") {
        let format = c["format"].as_str().unwrap();
        if format != "cskr" && format != "cmdl" {
            continue;
        }
        seen += 1;
        let name = c["name"].as_str().unwrap();
        let input = read(c["files"]["input"].as_str().unwrap());
        let expect: Value =
            serde_json::from_str(&text(c["files"]["expect"].as_str().unwrap())).unwrap();
        assert_eq!(expect["outcome"], "error");
        let err = if format == "cskr" {
            Cskr::parse(&input, retro_anim::Game::Mp1)
                .map(|_| ())
                .unwrap_err()
        } else {
            Cmdl::parse(&input, retro_anim::Game::Mp1)
                .map(|_| ())
                .unwrap_err()
        };
        let msg = err.to_string();
        assert!(msg.contains("0x"), "{name}: {msg}");
        let must: &[&str] = match name {
            "bad_cskr_huge_rules" => &["CSKR rule count", "0x0"],
            "bad_cskr_truncated" => &["CSKR rule count"],
            "bad_cmdl_truncated" => &["section 7", "surface 1", "0x640", "past the end"],
            "bad_cmdl_dl_past_section" => &["surface 1", "display list", "0x80", "0x680"],
            "bad_cmdl_index_range" => &["surface 0", "POS index 256", "positions", "29"],
            other => panic!("unexpected malformed case {other}"),
        };
        for m in must {
            assert!(msg.contains(m), "{name}: {msg:?} lacks {m:?}");
        }
    }
    assert_eq!(seen, 5);
}

#[test]
fn every_truncation_errors_without_panicking() {
    for name in ["cskr_small.cskr", "humanoid.cskr", "drone.cskr"] {
        let input = read(name);
        let cskr = Cskr::parse(&input, retro_anim::Game::Mp1).unwrap();
        let end = cskr.layout().trailing;
        for cut in 0..input.len() {
            match Cskr::parse(&input[..cut], retro_anim::Game::Mp1) {
                Ok(c) => {
                    assert!(cut >= end, "{name} cut {cut} parsed");
                    assert_eq!(c.write(), &input[..cut]);
                }
                Err(e) => assert!(cut < end, "{name} cut {cut}: {e}"),
            }
        }
    }
    for name in ["cmdl_spec_minimal.cmdl", "humanoid.cmdl", "drone.cmdl"] {
        let input = read(name);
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
    // CSKR: a huge weight count and a huge legacy trailer.
    let mut b = Vec::new();
    b.extend(1u32.to_be_bytes());
    b.extend(0xFFFF_FFF0u32.to_be_bytes());
    b.extend([0; 12]);
    assert!(matches!(
        Cskr::parse(&b, retro_anim::Game::Mp1),
        Err(Error::CountTooLarge { offset: 4, .. })
    ));
    let mut b = Vec::new();
    b.extend(0u32.to_be_bytes());
    b.extend(0x7FFF_FFFFu32.to_be_bytes());
    assert!(matches!(
        Cskr::parse(&b, retro_anim::Game::Mp1),
        Err(Error::CountTooLarge { offset: 4, .. })
    ));
    // CMDL: huge section count, huge material set count, huge extra size.
    let input = read("cmdl_spec_minimal.cmdl");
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

/// Rules with 1, 2, 3 and 4 weights and both trailer forms, written byte by byte.
#[test]
fn synthetic_cskr_binds_vertices_by_order() {
    let mut b: Vec<u8> = Vec::new();
    let mut u = |v: u32| b.extend(v.to_be_bytes());
    u(4); // rules
    u(1);
    u(3);
    u(1.0f32.to_bits());
    u(2); // rule 0: bone 3, positions 0..2
    u(2);
    u(4);
    u(0.5f32.to_bits());
    u(5);
    u(0.5f32.to_bits());
    u(1); // rule 1: positions 2..3
    u(3);
    u(4);
    u(0.5f32.to_bits());
    u(5);
    u(0.25f32.to_bits());
    u(6);
    u(0.25f32.to_bits());
    u(3); // rule 2: positions 3..6
    u(4);
    for (bone, w) in [(7u32, 0.4f32), (8, 0.3), (9, 0.2), (10, 0.1)] {
        u(bone);
        u(w.to_bits());
    }
    u(1); // rule 3: position 6, fourth weight stored but unused
    u(0xFFFF_FFFF);
    u(7); // vertex trailer, count form
    u(7); // normal trailer, legacy form: 7 triples
    for i in 0..21 {
        u((i as f32).to_bits());
    }
    b.extend([0xFF; 8]);
    let c = Cskr::parse(&b, retro_anim::Game::Mp1).unwrap();
    assert_eq!(c.write(), b);
    let Footer::Mp1 { vertices, normals } = &c.footer else {
        panic!("MP1 footer expected")
    };
    assert_eq!(*vertices, TrailerCount::Count(7));
    let TrailerCount::Legacy(l) = normals else {
        panic!("legacy form expected")
    };
    assert_eq!(l[6], [18.0, 19.0, 20.0]);
    assert_eq!(c.trailing.len(), 8);
    let rules: Vec<Option<usize>> = (0..8).map(|p| c.rule_for(p)).collect();
    assert_eq!(
        rules,
        vec![
            Some(0),
            Some(0),
            Some(1),
            Some(2),
            Some(2),
            Some(2),
            Some(3),
            None
        ]
    );
    let counts: Vec<usize> = c.vertex_weights(8).iter().map(|w| w.len()).collect();
    assert_eq!(counts, vec![1, 1, 2, 3, 3, 3, 3, 0]);
    assert_eq!(c.weights_for(6)[2].bone_id, 9);
    assert_eq!(c.rules[3].weights.len(), 4);
    // Normals use the same ranges: normal 2 is rule 1's.
    assert_eq!(c.weights_for(2)[1].bone_id, 5);
    let f = c.validate(None, Some(7), Some(7));
    let rules: Vec<_> = f.iter().map(|f| f.rule).collect();
    // Rule 3's used weights sum to 0.9.
    assert_eq!(rules, vec!["weights-ignored", "weight-sum"], "{f:?}");
    let f = c.validate(None, Some(8), Some(6));
    assert_eq!(f.iter().filter(|f| f.rule == "model-count").count(), 2);
}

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
    let v0 =
        |p: u16, n: u16, t0: u16, t1: u16| ix(&[(Pos, p), (Nrm, n), (Tex(0), t0), (Tex(1), t1)]);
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
    let v2 = Cmdl::parse(&read("cmdl_spec_minimal.cmdl"), retro_anim::Game::Mp1).unwrap();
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

// ---------------------------------------------------------------------------------------------
// Skinning

fn f32s(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn close(label: &str, got: &[[f32; 3]], want: &Value) {
    let want = want.as_array().unwrap();
    assert_eq!(got.len(), want.len(), "{label}");
    for (p, (g, w)) in got.iter().zip(want).enumerate() {
        let w = f32s(w);
        for k in 0..3 {
            assert!(
                (g[k] - w[k]).abs() <= 1e-5,
                "{label} vertex {p}: got {g:?}, want {w:?}"
            );
        }
    }
}

#[test]
fn skinning_matches_skin_vectors() {
    let cs = cases("skin-pose");
    assert_eq!(cs.len(), 2);
    for c in cs {
        let name = c["name"].as_str().unwrap();
        let f = &c["files"];
        let expected: Value = serde_json::from_str(&text(f["expected"].as_str().unwrap())).unwrap();
        let cmdl = Cmdl::parse(&read(f["cmdl"].as_str().unwrap()), retro_anim::Game::Mp1).unwrap();
        let cskr = Cskr::parse(&read(f["cskr"].as_str().unwrap()), retro_anim::Game::Mp1).unwrap();
        let cinf = Cinf::parse(&read(f["cinf"].as_str().unwrap()), retro_anim::Game::Mp1).unwrap();
        let n = expected["vertex_count"].as_u64().unwrap() as usize;
        assert_eq!(n, cmdl.counts().positions);
        let positions = &cmdl.positions[..n];
        let anim = Anim::parse(&read(f["anim"].as_str().unwrap()), retro_anim::Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let times = f32s(&expected["times"]);
        for (i, &t) in times.iter().enumerate() {
            let label = format!("{name} t={t}");
            // From the bone transforms the vector lists.
            let mut bones = HashMap::new();
            for b in expected["model_space"][i].as_array().unwrap() {
                let q = f32s(&b["model_rotation"]);
                let p = f32s(&b["model_translation"]);
                bones.insert(
                    b["id"].as_u64().unwrap() as u32,
                    ([q[0], q[1], q[2], q[3]], [p[0], p[1], p[2]]),
                );
            }
            let got = cskr.skin_positions(positions, &cinf, &bones);
            close(&label, &got, &expected["vertices"][i]);
            // The whole chain: ANIM → pose → skin.
            let posed = pose(&anim, &cinf, t, PoseMode::Engine, Interpolation::Engine);
            let got = cskr.skin_positions(positions, &cinf, &bone_transforms(&posed));
            close(&format!("{label} (posed)"), &got, &expected["vertices"][i]);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Fuzzing

fn good_files(ext: &str) -> Vec<Vec<u8>> {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(ext))
        .collect();
    names.sort();
    names.iter().map(|n| read(n)).collect()
}

fn exercise_cskr(bytes: &[u8]) {
    if let Ok(c) = Cskr::parse(bytes, retro_anim::Game::Mp1) {
        assert_eq!(c.write(), bytes);
        let _ = c.to_json();
        let _ = c.validate(None, Some(10), Some(10));
        let _ = c.vertex_weights(64);
    }
}

fn exercise_cmdl(bytes: &[u8]) {
    if let Ok(c) = Cmdl::parse(bytes, retro_anim::Game::Mp1) {
        assert_eq!(c.write(), bytes);
        let _ = c.to_json();
        let _ = c.validate();
        c.mesh().unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_cskr_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        exercise_cskr(&bytes);
    }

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
    fn mutated_cskr_never_panics(which in 0usize..16, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
        let all = good_files(".cskr");
        let mut bytes = all[which % all.len()].clone();
        for (at, bit) in flips {
            let n = bytes.len();
            bytes[at % n] ^= 1 << bit;
        }
        exercise_cskr(&bytes);
        let n = bytes.len();
        exercise_cskr(&bytes[..cut % (n + 1)]);
    }

    #[test]
    fn mutated_cmdl_never_panics(which in 0usize..16, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
        let all = good_files(".cmdl");
        let mut bytes = all[which % all.len()].clone();
        for (at, bit) in flips {
            let n = bytes.len();
            bytes[at % n] ^= 1 << bit;
        }
        exercise_cmdl(&bytes);
        let n = bytes.len();
        exercise_cmdl(&bytes[..cut % (n + 1)]);
    }
}
