//! glTF's own skinning rule evaluated from a file alone (`Σ w · J · IBM · v` over the animated
//! node hierarchy, LINEAR sampling), for tests that compare an exported character with the
//! engine's skinned positions.

use std::path::Path;

/// Column-major 4×4, as glTF stores matrices.
type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut r = [[0.0; 4]; 4];
    for (c, col) in r.iter_mut().enumerate() {
        for (row, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][row] * b[c][k]).sum();
        }
    }
    r
}

fn apply(m: &M4, v: [f64; 3]) -> [f64; 3] {
    let mut r = [0.0; 3];
    for (row, x) in r.iter_mut().enumerate() {
        *x = m[0][row] * v[0] + m[1][row] * v[1] + m[2][row] * v[2] + m[3][row];
    }
    r
}

fn trs(t: [f64; 3], q: [f64; 4], s: [f64; 3]) -> M4 {
    let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    let [x, y, z, w] = q.map(|c| c / n);
    [
        [
            (1.0 - 2.0 * (y * y + z * z)) * s[0],
            2.0 * (x * y + z * w) * s[0],
            2.0 * (x * z - y * w) * s[0],
            0.0,
        ],
        [
            2.0 * (x * y - z * w) * s[1],
            (1.0 - 2.0 * (x * x + z * z)) * s[1],
            2.0 * (y * z + x * w) * s[1],
            0.0,
        ],
        [
            2.0 * (x * z + y * w) * s[2],
            2.0 * (y * z - x * w) * s[2],
            (1.0 - 2.0 * (x * x + y * y)) * s[2],
            0.0,
        ],
        [t[0], t[1], t[2], 1.0],
    ]
}

/// LINEAR sampling: exact at a stored input, lerp / slerp between.
fn sample<const N: usize>(inputs: &[f32], outputs: &[[f32; N]], t: f32) -> [f64; N] {
    let f = |v: &[f32; N]| v.map(f64::from);
    let last = inputs.len() - 1;
    if t <= inputs[0] {
        return f(&outputs[0]);
    }
    if t >= inputs[last] {
        return f(&outputs[last]);
    }
    let i = inputs.partition_point(|&x| x <= t) - 1;
    if inputs[i] == t {
        return f(&outputs[i]);
    }
    let u = f64::from((t - inputs[i]) / (inputs[i + 1] - inputs[i]));
    let (a, b) = (f(&outputs[i]), f(&outputs[i + 1]));
    let mut r = [0.0; N];
    if N == 4 {
        let dot: f64 = (0..4).map(|k| a[k] * b[k]).sum();
        let th = dot.clamp(-1.0, 1.0).acos();
        let (wa, wb) = if th.abs() < 1e-9 {
            (1.0 - u, u)
        } else {
            (((1.0 - u) * th).sin() / th.sin(), (u * th).sin() / th.sin())
        };
        for k in 0..N {
            r[k] = wa * a[k] + wb * b[k];
        }
    } else {
        for k in 0..N {
            r[k] = a[k] + u * (b[k] - a[k]);
        }
    }
    r
}

/// One skinned vertex of a primitive: its bind position and its skinned position at each
/// time, both in the file's (Y-up) axes.
#[derive(Debug, Clone, PartialEq)]
pub struct SkinnedVertex {
    /// The POSITION attribute.
    pub bind: [f32; 3],
    /// The WEIGHTS_0 attribute.
    pub weights: [f32; 4],
    /// Skinned at each time.
    pub posed: Vec<[f64; 3]>,
}

/// The world matrix of every node of a glTF document at time `t` of `anim` (LINEAR sampling,
/// glTF's inherited TRS).
fn node_worlds(
    nodes: &[gltf::Node<'_>],
    parent: &[Option<usize>],
    anim: &gltf::Animation<'_>,
    bin: &[u8],
    t: f32,
) -> Vec<M4> {
    let get = |_: gltf::Buffer<'_>| Some(bin);
    let mut local: Vec<([f64; 3], [f64; 4], [f64; 3])> = nodes
        .iter()
        .map(|n| {
            let (t, r, s) = n.transform().decomposed();
            (t.map(f64::from), r.map(f64::from), s.map(f64::from))
        })
        .collect();
    for ch in anim.channels() {
        let r = ch.reader(get);
        let inputs: Vec<f32> = r.read_inputs().expect("inputs").collect();
        let node = ch.target().node().index();
        match r.read_outputs().expect("outputs") {
            gltf::animation::util::ReadOutputs::Translations(o) => {
                let o: Vec<[f32; 3]> = o.collect();
                local[node].0 = sample(&inputs, &o, t);
            }
            gltf::animation::util::ReadOutputs::Rotations(o) => {
                let o: Vec<[f32; 4]> = o.into_f32().collect();
                local[node].1 = sample(&inputs, &o, t);
            }
            gltf::animation::util::ReadOutputs::Scales(o) => {
                let o: Vec<[f32; 3]> = o.collect();
                local[node].2 = sample(&inputs, &o, t);
            }
            gltf::animation::util::ReadOutputs::MorphTargetWeights(_) => {
                panic!("no morph targets expected")
            }
        }
    }
    (0..nodes.len())
        .map(|start| {
            let mut i = start;
            let mut m = trs(local[i].0, local[i].1, local[i].2);
            while let Some(p) = parent[i] {
                m = mul(&trs(local[p].0, local[p].1, local[p].2), &m);
                i = p;
            }
            m
        })
        .collect()
}

/// The surfaces of a CMDL that a glTF export draws (one primitive each): those with triangles,
/// in file order.
pub fn drawn_surfaces(cmdl: &retro_anim::cmdl::Cmdl) -> Vec<retro_anim::cmdl::MeshSurface> {
    cmdl.mesh()
        .expect("the CMDL builds its mesh")
        .surfaces
        .into_iter()
        .filter(|s| !s.triangles.is_empty())
        .collect()
}

/// The CMDL positions the drawn surfaces use.
pub fn used_positions(cmdl: &retro_anim::cmdl::Cmdl) -> std::collections::BTreeSet<u32> {
    drawn_surfaces(cmdl)
        .iter()
        .flat_map(|s| s.vertices.iter().map(|v| v.position_index))
        .collect()
}

/// The three numbers of a JSON array, as f64 (a position a client script printed).
pub fn xyz(v: &serde_json::Value) -> [f64; 3] {
    [0, 1, 2].map(|i| {
        v[i].as_f64()
            .unwrap_or_else(|| panic!("not a number: {}", v[i]))
    })
}

/// The largest per-component difference of two positions.
pub fn max_diff(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

/// How close `got` comes to the nearest of the positions `candidates` index in `at` (a client's
/// vertex may stand for any CMDL position with its bind coordinates).
pub fn closest(got: [f64; 3], candidates: &[u32], at: impl Fn(usize) -> [f64; 3]) -> f64 {
    candidates
        .iter()
        .map(|&p| max_diff(got, at(p as usize)))
        .fold(f64::INFINITY, f64::min)
}

/// Which CMDL positions each vertex of a client's mesh stands for, from its bind coordinates
/// (`rest`, as `check_skinned.py` prints them): clients keep their own vertex order. Panics
/// unless every vertex is some used position and every used position is some vertex.
pub fn client_vertex_positions(
    rest: &[serde_json::Value],
    cmdl: &retro_anim::cmdl::Cmdl,
    label: &str,
) -> Vec<Vec<u32>> {
    let used = used_positions(cmdl);
    let candidates: Vec<Vec<u32>> = rest
        .iter()
        .map(|v| {
            let v = xyz(v);
            used.iter()
                .copied()
                .filter(|&p| max_diff(v, cmdl.positions[p as usize].map(f64::from)) < 1e-5)
                .collect()
        })
        .collect();
    if let Some(k) = candidates.iter().position(|c| c.is_empty()) {
        panic!("{label}: vertex {k} at {} is no CMDL position", rest[k]);
    }
    let seen: std::collections::BTreeSet<u32> = candidates.iter().flatten().copied().collect();
    assert_eq!(seen, used, "{label}: every used position is in the client");
    candidates
}

/// The buffer bytes of a .glb (its BIN chunk) or a .gltf (the file its buffer names).
pub fn buffer_of(path: &Path, g: &gltf::Gltf) -> Vec<u8> {
    if let Some(b) = &g.blob {
        return b.clone();
    }
    let buf = g.buffers().next().expect("a buffer");
    match buf.source() {
        gltf::buffer::Source::Uri(u) => {
            let file = path.parent().expect("a folder").join(u);
            std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()))
        }
        gltf::buffer::Source::Bin => panic!("{}: no BIN chunk", path.display()),
    }
}

fn parents(nodes: &[gltf::Node<'_>]) -> Vec<Option<usize>> {
    let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
    for n in nodes {
        for c in n.children() {
            parent[c.index()] = Some(n.index());
        }
    }
    parent
}

/// Every skin joint's world position (the file's axes) for the animation named `animation` at
/// each of `times`: per time, `(joint node name, position)` in the skin's joint order.
pub fn joint_positions(
    path: &Path,
    animation: &str,
    times: &[f32],
) -> Vec<Vec<(String, [f64; 3])>> {
    let g = gltf::Gltf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bin = buffer_of(path, &g);
    let nodes: Vec<gltf::Node<'_>> = g.nodes().collect();
    let parent = parents(&nodes);
    let anim = g
        .animations()
        .find(|a| a.name() == Some(animation))
        .unwrap_or_else(|| panic!("no animation {animation}"));
    let skin = g.skins().next().expect("a skin");
    times
        .iter()
        .map(|&t| {
            let w = node_worlds(&nodes, &parent, &anim, &bin, t);
            skin.joints()
                .map(|j| {
                    let m = &w[j.index()];
                    (
                        j.name().unwrap_or("").to_string(),
                        [m[3][0], m[3][1], m[3][2]],
                    )
                })
                .collect()
        })
        .collect()
}

/// Skins every vertex of the file's (.glb or .gltf) skinned mesh with glTF's rule for the animation named
/// `animation` at `times`: one list per primitive, in file order.
pub fn skin_glb(path: &Path, animation: &str, times: &[f32]) -> Vec<Vec<SkinnedVertex>> {
    let g = gltf::Gltf::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let bin = buffer_of(path, &g);
    let get = |_: gltf::Buffer<'_>| Some(&bin[..]);
    let nodes: Vec<gltf::Node<'_>> = g.nodes().collect();
    let parent = parents(&nodes);
    let anim = g
        .animations()
        .find(|a| a.name() == Some(animation))
        .unwrap_or_else(|| panic!("no animation {animation}"));
    let mesh_node = nodes
        .iter()
        .find(|n| n.mesh().is_some())
        .expect("a mesh node");
    let skin = mesh_node.skin().expect("the mesh is skinned");
    let ibms: Vec<M4> = skin
        .reader(get)
        .read_inverse_bind_matrices()
        .expect("inverse bind matrices")
        .map(|m| m.map(|c| c.map(f64::from)))
        .collect();
    let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    let joint_mats: Vec<Vec<M4>> = times
        .iter()
        .map(|&t| {
            let w = node_worlds(&nodes, &parent, &anim, &bin, t);
            joints
                .iter()
                .zip(&ibms)
                .map(|(&j, ibm)| mul(&w[j], ibm))
                .collect()
        })
        .collect();
    let mesh = mesh_node.mesh().expect("mesh");
    mesh.primitives()
        .map(|prim| {
            let r = prim.reader(get);
            let pos: Vec<[f32; 3]> = r.read_positions().expect("POSITION").collect();
            let js: Vec<[u16; 4]> = r.read_joints(0).expect("JOINTS_0").into_u16().collect();
            let ws: Vec<[f32; 4]> = r.read_weights(0).expect("WEIGHTS_0").into_f32().collect();
            pos.iter()
                .enumerate()
                .map(|(k, p)| {
                    let v = p.map(f64::from);
                    let posed = joint_mats
                        .iter()
                        .map(|mats| {
                            let mut acc = [0.0; 3];
                            for s in 0..4 {
                                let w = f64::from(ws[k][s]);
                                if w == 0.0 {
                                    continue;
                                }
                                let q = apply(&mats[usize::from(js[k][s])], v);
                                for c in 0..3 {
                                    acc[c] += w * q[c];
                                }
                            }
                            acc
                        })
                        .collect();
                    SkinnedVertex {
                        bind: *p,
                        weights: ws[k],
                        posed,
                    }
                })
                .collect()
        })
        .collect()
}
