//! The single binary buffer and the accessors into it. Every accessor gets its own buffer view,
//! 4-byte aligned, so no view needs a byte stride (the validator forbids strides on animation
//! and inverse-bind-matrix views, and requires them for shared vertex views).

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::validation::{Checked, USize64};
use serde_json::Value;

/// Collects the bytes of buffer 0 while accessors are added to the root.
#[derive(Debug, Default)]
pub(crate) struct Bin {
    pub(crate) data: Vec<u8>,
}

/// What an accessor's view is bound to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Use {
    /// Vertex attributes (`ARRAY_BUFFER`).
    Vertex,
    /// Triangle indices (`ELEMENT_ARRAY_BUFFER`).
    Index,
    /// Animation samplers and inverse bind matrices: no target.
    Other,
}

/// A float value for `min`/`max`: the exact double of the f32, since the validator compares
/// the declared bounds with the stored floats.
fn exact(x: f32) -> Value {
    serde_json::Number::from_f64(f64::from(x))
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn pad4(v: &mut Vec<u8>) {
    while v.len() % 4 != 0 {
        v.push(0);
    }
}

impl Bin {
    fn view(
        &mut self,
        root: &mut json::Root,
        bytes: &[u8],
        usage: Use,
    ) -> json::Index<json::buffer::View> {
        pad4(&mut self.data);
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        root.push(json::buffer::View {
            buffer: json::Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: match usage {
                Use::Vertex => Some(Checked::Valid(json::buffer::Target::ArrayBuffer)),
                Use::Index => Some(Checked::Valid(json::buffer::Target::ElementArrayBuffer)),
                Use::Other => None,
            },
            extensions: None,
            extras: None,
        })
    }

    /// Float accessor of `n`-component elements (`n` ∈ 1, 3, 4, 16), with exact per-component
    /// min and max when `bounds` is set.
    pub(crate) fn floats<const N: usize>(
        &mut self,
        root: &mut json::Root,
        values: &[[f32; N]],
        usage: Use,
        bounds: bool,
    ) -> json::Index<json::Accessor> {
        let mut bytes = Vec::with_capacity(values.len() * N * 4);
        for v in values {
            for c in v {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        let view = self.view(root, &bytes, usage);
        let (min, max) = if bounds && !values.is_empty() {
            let mut lo = [f32::INFINITY; N];
            let mut hi = [f32::NEG_INFINITY; N];
            for v in values {
                for i in 0..N {
                    lo[i] = lo[i].min(v[i]);
                    hi[i] = hi[i].max(v[i]);
                }
            }
            (
                Some(Value::Array(lo.iter().map(|&x| exact(x)).collect())),
                Some(Value::Array(hi.iter().map(|&x| exact(x)).collect())),
            )
        } else {
            (None, None)
        };
        let type_ = match N {
            1 => Type::Scalar,
            2 => Type::Vec2,
            3 => Type::Vec3,
            4 => Type::Vec4,
            _ => Type::Mat4,
        };
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(values.len()),
            component_type: Checked::Valid(GenericComponentType(ComponentType::F32)),
            extensions: None,
            extras: None,
            type_: Checked::Valid(type_),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// `JOINTS_0`: four joint indices per vertex, as bytes when the skin has at most 256 joints,
    /// else as u16.
    pub(crate) fn joints(
        &mut self,
        root: &mut json::Root,
        values: &[[u16; 4]],
        joint_count: usize,
    ) -> json::Index<json::Accessor> {
        let small = joint_count <= 256;
        let mut bytes = Vec::new();
        for v in values {
            for &c in v {
                if small {
                    // In range: c < joint_count <= 256.
                    bytes.push(c as u8);
                } else {
                    bytes.extend_from_slice(&c.to_le_bytes());
                }
            }
        }
        let view = self.view(root, &bytes, Use::Vertex);
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(values.len()),
            component_type: Checked::Valid(GenericComponentType(if small {
                ComponentType::U8
            } else {
                ComponentType::U16
            })),
            extensions: None,
            extras: None,
            type_: Checked::Valid(Type::Vec4),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// Triangle indices into `vertex_count` vertices: u16 when every index fits below 65535
    /// (the validator reserves 65535 as a primitive-restart value), else u32.
    pub(crate) fn indices(
        &mut self,
        root: &mut json::Root,
        triangles: &[[u32; 3]],
        vertex_count: usize,
    ) -> json::Index<json::Accessor> {
        let small = vertex_count < usize::from(u16::MAX);
        let mut bytes = Vec::with_capacity(triangles.len() * 3 * if small { 2 } else { 4 });
        for &i in triangles.iter().flatten() {
            if small {
                // In range: i < vertex_count < 65535.
                bytes.extend_from_slice(&(i as u16).to_le_bytes());
            } else {
                bytes.extend_from_slice(&i.to_le_bytes());
            }
        }
        let view = self.view(root, &bytes, Use::Index);
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(triangles.len() * 3),
            component_type: Checked::Valid(GenericComponentType(if small {
                ComponentType::U16
            } else {
                ComponentType::U32
            })),
            extensions: None,
            extras: None,
            type_: Checked::Valid(Type::Scalar),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_widen_before_the_restart_value() {
        let mut root = json::Root::default();
        let mut bin = Bin::default();
        let a = bin.indices(&mut root, &[[0, 1, 65533]], 65534);
        let b = bin.indices(&mut root, &[[0, 1, 65534]], 65535);
        let kind = |i: json::Index<json::Accessor>| match &root.accessors[i.value()].component_type
        {
            Checked::Valid(GenericComponentType(c)) => *c,
            Checked::Invalid => panic!("invalid component type"),
        };
        assert_eq!(kind(a), ComponentType::U16);
        assert_eq!(kind(b), ComponentType::U32);
        // 6 bytes, padded to 8, then 12.
        assert_eq!(bin.data.len(), 8 + 12);
        assert_eq!(&bin.data[8..12], &0u32.to_le_bytes());
    }
}
