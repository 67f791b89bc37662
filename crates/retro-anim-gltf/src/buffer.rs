//! The single binary buffer and the accessors into it, and buffer URIs. Every accessor gets its
//! own buffer view, 4-byte aligned, so no view needs a byte stride (the validator forbids strides
//! on animation and inverse-bind-matrix views, and requires them for shared vertex views).

use base64::Engine as _;
use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::validation::{Checked, USize64};
use percent_encoding::{percent_decode_str, utf8_percent_encode, AsciiSet, NON_ALPHANUMERIC};
use serde_json::Value;
use std::path::{Component, Path};

/// What a relative URI path keeps as it is: RFC 3986's unreserved characters and `/`; the
/// rest (spaces, `#`, `%`, non-ASCII) is percent-encoded as UTF-8.
const URI_PATH: &AsciiSet = &NON_ALPHANUMERIC
    .remove(b'-')
    .remove(b'.')
    .remove(b'_')
    .remove(b'~')
    .remove(b'/');

/// A file name as a relative URI reference.
pub(crate) fn encode_uri_path(name: &str) -> String {
    utf8_percent_encode(name, URI_PATH).to_string()
}

/// Where a buffer's bytes are.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum BufferUri {
    /// A `data:` URI's payload, decoded.
    Data(Vec<u8>),
    /// A file relative to the glTF's folder: percent-decoded, inside that folder.
    File(String),
}

/// Reads a buffer URI: `data:` URIs (base64 or percent-encoded) are decoded here; anything
/// else must be a relative reference to a file in the glTF's folder or below (no scheme, no
/// absolute path, no `..`, checked after decoding), given back as its decoded path.
pub(crate) fn resolve_uri(uri: &str) -> Result<BufferUri, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest
            .split_once(',')
            .ok_or_else(|| "data URI without a comma before its data".to_string())?;
        return if header.ends_with(";base64") {
            base64::engine::general_purpose::STANDARD
                .decode(payload)
                .map(BufferUri::Data)
                .map_err(|e| format!("data URI: {e}"))
        } else {
            Ok(BufferUri::Data(percent_decode_str(payload).collect()))
        };
    }
    let not_relative = |why: &str| format!("buffer URI \"{uri}\" {why}");
    // A query or fragment is not part of the file name.
    let path = uri.split(['?', '#']).next().unwrap_or_default();
    // A scheme (`http:`, `file:`, a drive `C:`) ends before the first `/`; a relative
    // reference has none there.
    if path.split('/').next().unwrap_or_default().contains(':') {
        return Err(not_relative(
            "is not a relative file name (it has a scheme)",
        ));
    }
    let decoded = percent_decode_str(path)
        .decode_utf8()
        .map_err(|_| not_relative("is not UTF-8 once decoded"))?;
    if decoded.is_empty() {
        return Err(not_relative("names no file"));
    }
    if decoded.contains(['\\', '\0']) {
        return Err(not_relative("holds a backslash or NUL"));
    }
    if decoded.split('/').any(|s| s == "..") {
        return Err(not_relative("leaves the glTF's folder (`..`)"));
    }
    let plain = Path::new(&*decoded)
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if !plain {
        return Err(not_relative("is not a relative file name"));
    }
    Ok(BufferUri::File(decoded.into_owned()))
}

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
    fn file_names_encode_and_decode_back() {
        for name in [
            "walk_01.bin",
            "walk #1 ü.bin",
            "a b#%?.bin",
            "sub/dir/x.bin",
        ] {
            let uri = encode_uri_path(name);
            assert!(uri.is_ascii() && !uri.contains([' ', '#', '?']), "{uri}");
            assert_eq!(resolve_uri(&uri), Ok(BufferUri::File(name.into())));
        }
        assert_eq!(encode_uri_path("a b#%.bin"), "a%20b%23%25.bin");
        assert_eq!(encode_uri_path("walk_01.bin"), "walk_01.bin");
        assert_eq!(encode_uri_path("ü"), "%C3%BC");
        // What other tools write: a fragment is not part of the name.
        assert_eq!(
            resolve_uri("x.bin#part"),
            Ok(BufferUri::File("x.bin".into()))
        );
    }

    #[test]
    fn data_uris_decode() {
        assert_eq!(
            resolve_uri("data:application/octet-stream;base64,AAEC"),
            Ok(BufferUri::Data(vec![0, 1, 2]))
        );
        assert_eq!(
            resolve_uri("data:application/gltf-buffer,%00%01a"),
            Ok(BufferUri::Data(vec![0, 1, b'a']))
        );
        assert!(resolve_uri("data:application/octet-stream;base64,@@").is_err());
        assert!(resolve_uri("data:nocomma").is_err());
    }

    #[test]
    fn uris_outside_the_folder_are_refused() {
        for uri in [
            "../x.bin",
            "a/../../x.bin",
            "%2E%2E/x.bin",
            "a%2F..%2F..%2Fx.bin",
            "/etc/passwd",
            "%2Fetc/passwd",
            "//host/share/x.bin",
            "http://example.com/x.bin",
            "file:///etc/passwd",
            "C:/x.bin",
            "C:x.bin",
            "..%5Cx.bin",
            "x%00.bin",
            "",
            "#only",
            "%FF.bin",
        ] {
            let e = resolve_uri(uri).expect_err(uri);
            assert!(e.contains("buffer URI"), "{uri}: {e}");
        }
    }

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
