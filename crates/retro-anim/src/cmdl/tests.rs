use super::*;

/// The 384-byte model of spec §7, built from the struct.
fn minimal() -> Cmdl {
    let layout = VertexLayout {
        attributes: va_attributes(0xF),
        tex0_short_uvs: false,
    };
    let v = |p: u16| VertexIndices::with(&[(Attribute::Pos, p), (Attribute::Nrm, 0)]);
    let prims = vec![Primitive {
        command: 0x90,
        offset: 0,
        vertices: vec![v(0), v(1), v(2)],
    }];
    let display_list = layout.encode(&prims).unwrap();
    let third = f32::from_bits(0x3EAA_AAAB);
    Cmdl {
        magic: MAGIC,
        version: 2,
        flags: 0,
        bounds_min: [0.0; 3],
        bounds_max: [1.0, 1.0, 0.0],
        header_padding: vec![0; 24],
        material_sets: vec![MaterialSet {
            textures: vec![],
            materials: vec![Material {
                flags: 0,
                texture_indices: vec![],
                va_flags: 0xF,
                mp2_words: None,
                group_index: 0,
                // blend 0, 1 colour channel (flags 0), 0 TEV stages, 0 texgens, UV-anim 4/0
                body: [0u32, 1, 0, 0, 0, 4, 0]
                    .iter()
                    .flat_map(|w| w.to_be_bytes())
                    .collect(),
            }],
            padding: vec![0; 8],
        }],
        positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        normals: NormalArray::Float(vec![[0.0, 0.0, 1.0]]),
        array_padding: ArrayPadding {
            positions: vec![0; 28],
            normals: vec![0; 20],
            ..ArrayPadding::default()
        },
        surface_end_offsets: vec![0x60],
        surface_table_padding: vec![0; 24],
        surfaces: vec![Surface {
            mp2_header: None,
            center: [third, third, 0.0],
            material_index: 0,
            normal_hint: true,
            pointer_storage: [0, 0],
            normal: [0.0, 0.0, 1.0],
            extra: vec![],
            header_padding: vec![0; 20],
            display_list,
            padding: vec![],
            primitives: prims,
        }],
        ..Cmdl::default()
    }
}

#[test]
fn spec_minimal_from_structs() {
    let c = minimal();
    let bytes = c.write();
    assert_eq!(bytes.len(), 384);
    let want = include_bytes!("../../../../tests-data/vectors-character/cmdl_spec_minimal.cmdl");
    assert_eq!(bytes, want.to_vec());
    let back = Cmdl::parse(&bytes, crate::Game::Mp1).unwrap();
    // Parsing reads the padding-made positions too; the struct had only the real ones.
    assert_eq!(back.positions.len(), 5);
    assert_eq!(back.counts().positions, 3);
    assert_eq!(back.write(), bytes);
    assert!(back.validate().is_empty(), "{:?}", back.validate());
}

#[test]
fn triangle_corners_follow_spec() {
    use PrimitiveKind::*;
    assert_eq!(Quads.triangle_corners(5), vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(Triangles.triangle_corners(7), vec![[0, 1, 2], [3, 4, 5]]);
    assert_eq!(
        TriangleStrip.triangle_corners(5),
        vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
    );
    assert_eq!(
        TriangleFan.triangle_corners(5),
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
    );
    for k in [Lines, LineStrip, Points] {
        assert!(k.triangle_corners(9).is_empty());
    }
    assert!(TriangleStrip.triangle_corners(2).is_empty());
    assert_eq!(PrimitiveKind::from_command(0x9A), Some(TriangleStrip));
    assert_eq!(PrimitiveKind::from_command(0x88), None);
    assert_eq!(PrimitiveKind::from_command(0x00), None);
}

#[test]
fn va_flags_decode() {
    let a = va_attributes(0x0000_0B0B);
    assert_eq!(
        a,
        vec![
            (Attribute::Pos, AttrType::Index16),
            (Attribute::Nrm, AttrType::Index8),
            (Attribute::Tex(0), AttrType::Index16),
            (Attribute::Tex(1), AttrType::Index8),
        ]
    );
    // Bits 22 and up are ignored.
    assert!(va_attributes(0xFFC0_0000).is_empty());
    assert_eq!(
        va_attributes(0x0030_0000),
        vec![(Attribute::Tex(6), AttrType::Index16)]
    );
}

#[test]
fn display_list_errors_name_their_offset() {
    let layout = VertexLayout {
        attributes: va_attributes(0x3),
        tex0_short_uvs: false,
    };
    let e = decode_display_list(&[0x90, 0x00, 0x03, 0, 0], &layout, 0x100).unwrap_err();
    assert!(
        matches!(e, Error::Inconsistent { offset: 0x101, .. }),
        "{e}"
    );
    let e = decode_display_list(&[0x90, 0x00], &layout, 0x100).unwrap_err();
    assert!(
        matches!(e, Error::Inconsistent { offset: 0x101, .. }),
        "{e}"
    );
    let e = decode_display_list(&[0x48, 0, 0], &layout, 0x100).unwrap_err();
    assert!(matches!(e, Error::BadValue { offset: 0x100, .. }), "{e}");
    // A list without a NOP ends at its end.
    let p = decode_display_list(&[0xB8, 0x00, 0x01, 0x00, 0x07], &layout, 0).unwrap();
    assert_eq!(p[0].vertices[0].get(Attribute::Pos), Some(7));
}
