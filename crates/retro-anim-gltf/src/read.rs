//! Reading glTF bytes that may be anything. The gltf crate trusts parts of a document it does
//! not validate (a channel's target node and path, a primitive's POSITION accessor while
//! validating it, accessor spans and types in its readers) and unwraps or indexes them: what it
//! would unwrap is checked here first, with the field named, and a panic left in its parser,
//! validator or readers is contained where the bytes enter and reported as a malformed file.

use crate::import::ImportError;
use gltf::accessor::{DataType, Dimensions};
use gltf_json as json;
use json::validation::Checked;
use std::borrow::Cow;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs third-party code on untrusted input; a panic in it becomes
/// [`ImportError::Malformed`] naming the step.
pub(crate) fn contained<T>(
    step: &str,
    f: impl FnOnce() -> Result<T, ImportError>,
) -> Result<T, ImportError> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(malformed(
            step,
            format!("the glTF reader failed on it ({why})"),
        ))
    })
}

fn malformed(field: impl Into<String>, message: impl Into<String>) -> ImportError {
    ImportError::Malformed {
        field: field.into(),
        message: message.into(),
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4)?.try_into().ok().map(u32::from_le_bytes)
}

/// A document's JSON text and its GLB BIN chunk, if any.
type Chunks<'a> = (Cow<'a, [u8]>, Option<Vec<u8>>);

/// A GLB's JSON chunk and BIN chunk, after checking the header the crate would subtract from.
fn glb_chunks(bytes: &[u8]) -> Result<Chunks<'_>, ImportError> {
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(malformed(
            "GLB header",
            format!("the file has {} bytes; the header alone is 12", bytes.len()),
        ));
    };
    if version != 2 {
        return Err(malformed(
            "GLB header, byte 4",
            format!("version {version}; only glTF 2 is read"),
        ));
    }
    if (length as usize) < 12 || length as usize > bytes.len() {
        return Err(malformed(
            "GLB header, byte 8",
            format!(
                "total length {length}, but the file has {} bytes and the header 12",
                bytes.len()
            ),
        ));
    }
    let glb = contained("GLB container", || {
        gltf::binary::Glb::from_slice(bytes).map_err(|e| ImportError::Gltf(e.to_string()))
    })?;
    Ok((glb.json, glb.bin.map(Cow::into_owned)))
}

/// The string the file has at a JSON pointer, for messages about a value the crate dropped.
fn raw_string(json: &[u8], pointer: &str) -> Option<String> {
    let v: serde_json::Value = serde_json::from_slice(json).ok()?;
    Some(v.pointer(pointer)?.to_string())
}

/// Parses and validates a `.glb` or `.gltf` document without letting anything in it panic.
pub(crate) fn parse(bytes: &[u8]) -> Result<gltf::Gltf, ImportError> {
    let (json_bytes, blob) = if bytes.starts_with(b"glTF") {
        glb_chunks(bytes)?
    } else {
        (Cow::Borrowed(bytes), None)
    };
    let root: json::Root = contained("glTF JSON", || {
        json::deserialize::from_slice(&json_bytes).map_err(|e| {
            // Not JSON: say so when it is a game file handed over by mistake.
            match retro_anim::detect::detect_format(bytes) {
                Some(found) => ImportError::GameFile(found),
                None => ImportError::Gltf(e.to_string()),
            }
        })
    })?;
    // gltf-json's validation indexes the POSITION accessor before checking it exists.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            if let Some(i) = prim
                .attributes
                .get(&Checked::Valid(json::mesh::Semantic::Positions))
            {
                if i.value() >= root.accessors.len() {
                    return Err(malformed(
                        format!("meshes[{m}].primitives[{p}].attributes.POSITION"),
                        format!(
                            "accessor {} does not exist (the file has {})",
                            i.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    let document = contained("glTF validation", || {
        gltf::Document::from_json(root).map_err(|e| ImportError::Gltf(e.to_string()))
    })?;
    // Validation leaves animation channel targets unchecked; the crate unwraps them.
    let j = document.as_json();
    for (a, anim) in j.animations.iter().enumerate() {
        for (c, ch) in anim.channels.iter().enumerate() {
            let field = |f: &str| format!("animations[{a}].channels[{c}].{f}");
            if ch.target.node.value() >= j.nodes.len() {
                return Err(malformed(
                    field("target.node"),
                    format!(
                        "node {} does not exist (the file has {})",
                        ch.target.node.value(),
                        j.nodes.len()
                    ),
                ));
            }
            if ch.sampler.value() >= anim.samplers.len() {
                return Err(malformed(
                    field("sampler"),
                    format!(
                        "sampler {} does not exist (the animation has {})",
                        ch.sampler.value(),
                        anim.samplers.len()
                    ),
                ));
            }
            if ch.target.path == Checked::Invalid {
                let raw = raw_string(
                    &json_bytes,
                    &format!("/animations/{a}/channels/{c}/target/path"),
                )
                .unwrap_or_else(|| "the value".into());
                return Err(malformed(
                    field("target.path"),
                    format!(
                        "{raw} is not one of glTF's paths ({})",
                        json::animation::VALID_PROPERTIES.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(gltf::Gltf { document, blob })
}

/// The bytes `count` elements of `elem` bytes need in `view` from `offset`, as the crate's
/// reader slices them, must lie inside the view, and the view inside its buffer.
fn check_span(
    view: &gltf::buffer::View<'_>,
    offset: usize,
    elem: usize,
    count: usize,
    buffers: &[Vec<u8>],
    field: &str,
) -> Result<(), ImportError> {
    let v = view.index();
    let stride = view.stride().unwrap_or(elem);
    if stride < elem {
        return Err(malformed(
            format!("bufferViews[{v}].byteStride"),
            format!("{stride} is less than the {elem}-byte elements of {field}"),
        ));
    }
    let end = count
        .checked_sub(1)
        .and_then(|n| n.checked_mul(stride))
        .and_then(|n| n.checked_add(elem))
        .and_then(|n| n.checked_add(offset));
    if end.is_none_or(|e| e > view.length()) {
        return Err(malformed(
            field,
            format!(
                "{count} elements of {elem} bytes from byte {offset} do not fit in bufferView {v} ({} bytes)",
                view.length()
            ),
        ));
    }
    let b = view.buffer().index();
    let have = buffers.get(b).map_or(0, Vec::len);
    if view
        .offset()
        .checked_add(view.length())
        .is_none_or(|e| e > have)
    {
        return Err(malformed(
            format!("bufferViews[{v}]"),
            format!(
                "{} bytes from byte {} do not fit in buffer {b} ({have} bytes)",
                view.length(),
                view.offset()
            ),
        ));
    }
    Ok(())
}

/// What the crate's accessor reader relies on: an element type it reads for this use, at least
/// one element, and every byte it slices inside the buffers (sparse indices and values too).
/// A sparse accessor without a base view may not claim more elements than the buffers hold
/// bytes, so that its zeros cost no more memory than the input justifies.
pub(crate) fn check_accessor(
    accessor: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
    dimensions: Dimensions,
    types: &[DataType],
) -> Result<(), ImportError> {
    let field = format!("accessors[{}]", accessor.index());
    if accessor.dimensions() != dimensions || !types.contains(&accessor.data_type()) {
        return Err(malformed(
            field,
            format!(
                "{:?} of {:?}, where {dimensions:?} of {} is needed",
                accessor.dimensions(),
                accessor.data_type(),
                types
                    .iter()
                    .map(|t| format!("{t:?}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            ),
        ));
    }
    let (elem, count) = (accessor.size(), accessor.count());
    if count == 0 {
        return Err(malformed(format!("{field}.count"), "0 elements"));
    }
    match (accessor.view(), accessor.sparse()) {
        (Some(view), _) => check_span(&view, accessor.offset(), elem, count, buffers, &field)?,
        (None, None) => return Err(malformed(format!("{field}.bufferView"), "missing")),
        (None, Some(_)) => {
            let total: usize = buffers.iter().map(Vec::len).sum();
            if count.checked_mul(elem).is_none_or(|n| n > total) {
                return Err(malformed(
                    format!("{field}.count"),
                    format!("{count} sparse elements of {elem} bytes, more than the file's {total} buffer bytes"),
                ));
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        if n == 0 || n > count {
            return Err(malformed(
                format!("{field}.sparse.count"),
                format!("{n}, where 1 to {count} are allowed"),
            ));
        }
        let (indices, values) = (sparse.indices(), sparse.values());
        check_span(
            &indices.view(),
            indices.offset(),
            indices.index_type().size(),
            n,
            buffers,
            &format!("{field}.sparse.indices"),
        )?;
        check_span(
            &values.view(),
            values.offset(),
            elem,
            n,
            buffers,
            &format!("{field}.sparse.values"),
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_a_step_becomes_a_malformed_file_error() {
        let got: Result<(), _> = contained("glTF validation", || panic!("index out of bounds"));
        assert_eq!(
            got,
            Err(ImportError::Malformed {
                field: "glTF validation".into(),
                message: "the glTF reader failed on it (index out of bounds)".into(),
            })
        );
        let n = 7;
        let got: Result<(), _> = contained("GLB container", || panic!("{n} bytes"));
        assert!(got.unwrap_err().to_string().contains("(7 bytes)"));
        assert_eq!(contained("x", || Ok(5)), Ok(5));
    }
}
