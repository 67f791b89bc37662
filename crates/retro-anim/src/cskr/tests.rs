use super::*;

fn small() -> Cskr {
    Cskr {
        rules: vec![
            SkinRule {
                weights: vec![Weight {
                    bone_id: 3,
                    weight: 1.0,
                }],
                vertex_count: 2,
            },
            SkinRule {
                weights: vec![
                    Weight {
                        bone_id: 4,
                        weight: 0.5,
                    },
                    Weight {
                        bone_id: 5,
                        weight: 0.25,
                    },
                    Weight {
                        bone_id: 6,
                        weight: 0.125,
                    },
                    Weight {
                        bone_id: 7,
                        weight: 0.125,
                    },
                ],
                vertex_count: 1,
            },
        ],
        footer: Footer::Mp1 {
            vertices: TrailerCount::Count(3),
            normals: TrailerCount::Legacy(vec![[0.0, 0.0, 1.0]; 3]),
        },
        trailing: vec![0xFF; 4],
    }
}

#[test]
fn round_trip_and_layout() {
    let c = small();
    let bytes = c.write();
    assert_eq!(Cskr::parse(&bytes, crate::Game::Mp1), Ok(c.clone()));
    let l = c.layout();
    assert_eq!(l.rules, vec![4, 4 + 16]);
    assert_eq!(l.vertices, 20 + 40);
    assert_eq!(l.normals, 68);
    assert_eq!(l.trailing, bytes.len() - 4);
    // The count form starts with FFFFFFFF.
    assert_eq!(&bytes[60..64], &[0xFF; 4]);
}

#[test]
fn vertex_binding_follows_rule_order() {
    let c = small();
    assert_eq!(c.rule_ranges(), vec![(0, 2), (2, 3)]);
    assert_eq!(c.rule_for(0), Some(0));
    assert_eq!(c.rule_for(1), Some(0));
    assert_eq!(c.rule_for(2), Some(1));
    assert_eq!(c.rule_for(3), None);
    // The fourth weight is kept but not used.
    assert_eq!(c.weights_for(2).len(), 3);
    let w = c.vertex_weights(5);
    assert_eq!(w.len(), 5);
    assert_eq!(w[1][0].bone_id, 3);
    assert_eq!(w[2].len(), 3);
    assert!(w[3].is_empty() && w[4].is_empty());
    assert_eq!(c.vertex_weights(1).len(), 1);
}

#[test]
fn validate_flags_each_rule() {
    let mut c = small();
    let f = c.validate(None, Some(3), Some(3));
    let rules: Vec<_> = f.iter().map(|f| f.rule).collect();
    // Rule 1 uses 0.5 + 0.25 + 0.125: its fourth weight is not counted.
    assert_eq!(rules, vec!["weights-ignored", "weight-sum"], "{f:?}");
    c.rules[0].weights[0].weight = -1.0;
    c.rules[1].weights[0].bone_id = 120;
    if let Footer::Mp1 { vertices, .. } = &mut c.footer {
        *vertices = TrailerCount::Count(4);
    }
    let f = c.validate(None, Some(2), None);
    let rules: Vec<_> = f.iter().map(|f| (f.rule, f.offset)).collect();
    assert!(rules.contains(&("weight-positive", 12)), "{rules:?}");
    assert!(rules.contains(&("weight-sum", 4)), "{rules:?}");
    assert!(rules.contains(&("bone-id-range", 24)), "{rules:?}");
    assert!(rules.contains(&("trailer-count", 60)), "{rules:?}");
    assert!(rules.contains(&("model-count", 0)), "{rules:?}");
}

#[test]
fn negative_trailer_is_rejected() {
    let mut b = small().write();
    b[60..64].copy_from_slice(&(-2i32).to_be_bytes());
    assert!(matches!(
        Cskr::parse(&b, crate::Game::Mp1),
        Err(Error::BadValue { offset: 60, .. })
    ));
}

#[test]
fn skinning_blends_weighted_bones() {
    let cinf = Cinf {
        bones: vec![
            crate::cinf::Bone {
                rotations: None,
                id: 3,
                parent_id: 2,
                origin: [5.0, 5.0, 5.0],
                linked_ids: vec![],
            },
            crate::cinf::Bone {
                rotations: None,
                id: 4,
                parent_id: 3,
                origin: [0.0, 0.0, 1.0],
                linked_ids: vec![],
            },
        ],
        ..Cinf::default()
    };
    let c = Cskr {
        rules: vec![
            SkinRule {
                weights: vec![Weight {
                    bone_id: 3,
                    weight: 1.0,
                }],
                vertex_count: 1,
            },
            SkinRule {
                weights: vec![
                    Weight {
                        bone_id: 4,
                        weight: 0.5,
                    },
                    Weight {
                        bone_id: 3,
                        weight: 0.5,
                    },
                ],
                vertex_count: 1,
            },
        ],
        footer: Footer::Mp1 {
            vertices: TrailerCount::Count(2),
            normals: TrailerCount::Count(2),
        },
        trailing: vec![],
    };
    // Bone 4 turned 90° about z and moved to (0, 0, 2); bone 3 stays put.
    let h = core::f32::consts::FRAC_1_SQRT_2;
    let mut bones = HashMap::new();
    bones.insert(4, ([h, 0.0, 0.0, h], [0.0, 0.0, 2.0]));
    let out = c.skin_positions(&[[1.0, 0.0, 0.0], [1.0, 0.0, 1.0], [7.0; 3]], &cinf, &bones);
    // Bone 3's origin counts as 0 and it is missing from the map: the vertex stays.
    assert_eq!(out[0], [1.0, 0.0, 0.0]);
    // (1,0,1) − (0,0,1) = (1,0,0) → (0,1,0) + (0,0,2), averaged with the unmoved vertex.
    let want = [0.5, 0.5, 1.5];
    for k in 0..3 {
        assert!((out[1][k] - want[k]).abs() < 1e-6, "{:?}", out[1]);
    }
    // No rule covers position 2.
    assert_eq!(out[2], [7.0; 3]);

    // With scale: bone 4's matrix is R·diag(s), so (1,0,0) from its origin becomes (0,3,0)
    // before the move, (0,3,2) after; scale 1 is skin_positions exactly.
    let scaled: HashMap<u32, (Quat, Vec3, Vec3)> = bones
        .iter()
        .map(|(&id, &(r, t))| (id, (r, t, [3.0, 5.0, 7.0])))
        .collect();
    let out = c.skin_positions_scaled(&[[1.0, 0.0, 0.0], [1.0, 0.0, 1.0]], &cinf, &scaled);
    let want = [0.5, 1.5, 1.5];
    for k in 0..3 {
        assert!((out[1][k] - want[k]).abs() < 1e-6, "{:?}", out[1]);
    }
    let unit: HashMap<u32, (Quat, Vec3, Vec3)> = bones
        .iter()
        .map(|(&id, &(r, t))| (id, (r, t, [1.0; 3])))
        .collect();
    let points = [[1.0, 0.0, 1.0], [0.3, -2.0, 5.5], [7.0; 3]];
    assert_eq!(
        c.skin_positions_scaled(&points, &cinf, &unit),
        c.skin_positions(&points, &cinf, &bones)
    );
}
