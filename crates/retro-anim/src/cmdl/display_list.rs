//! GX display lists (§5.7): primitives, their triangles, and the decoder.

use super::*;

/// A GX primitive type (`command & 0xF8`, spec §5.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PrimitiveKind {
    /// 0x80: per 4 vertices, triangles (0,1,2) and (0,2,3).
    Quads,
    /// 0x90: per 3 vertices.
    Triangles,
    /// 0x98: one winding kept by swapping the first two corners of odd triangles.
    TriangleStrip,
    /// 0xA0: (v0, vi+1, vi+2).
    TriangleFan,
    /// 0xA8: no triangles.
    Lines,
    /// 0xB0: no triangles.
    LineStrip,
    /// 0xB8: no triangles.
    Points,
}

impl PrimitiveKind {
    /// The primitive of a command byte, if it is one.
    pub fn from_command(command: u8) -> Option<Self> {
        Some(match command & 0xF8 {
            0x80 => PrimitiveKind::Quads,
            0x90 => PrimitiveKind::Triangles,
            0x98 => PrimitiveKind::TriangleStrip,
            0xA0 => PrimitiveKind::TriangleFan,
            0xA8 => PrimitiveKind::Lines,
            0xB0 => PrimitiveKind::LineStrip,
            0xB8 => PrimitiveKind::Points,
            _ => return None,
        })
    }

    /// The command byte with vertex format 0.
    pub fn command(self) -> u8 {
        match self {
            PrimitiveKind::Quads => 0x80,
            PrimitiveKind::Triangles => 0x90,
            PrimitiveKind::TriangleStrip => 0x98,
            PrimitiveKind::TriangleFan => 0xA0,
            PrimitiveKind::Lines => 0xA8,
            PrimitiveKind::LineStrip => 0xB0,
            PrimitiveKind::Points => 0xB8,
        }
    }

    /// The JSON name: `quads`, `triangles`, `triangle_strip`, `triangle_fan`, `lines`,
    /// `line_strip`, `points`.
    pub fn name(self) -> &'static str {
        match self {
            PrimitiveKind::Quads => "quads",
            PrimitiveKind::Triangles => "triangles",
            PrimitiveKind::TriangleStrip => "triangle_strip",
            PrimitiveKind::TriangleFan => "triangle_fan",
            PrimitiveKind::Lines => "lines",
            PrimitiveKind::LineStrip => "line_strip",
            PrimitiveKind::Points => "points",
        }
    }

    /// The triangles of `n` vertices, as corner positions in the vertex list, in GX order
    /// (spec §5.7). Incomplete trailing groups give nothing.
    pub fn triangle_corners(self, n: usize) -> Vec<[usize; 3]> {
        match self {
            PrimitiveKind::Quads => (0..n / 4)
                .flat_map(|q| {
                    let b = 4 * q;
                    [[b, b + 1, b + 2], [b, b + 2, b + 3]]
                })
                .collect(),
            PrimitiveKind::Triangles => (0..n / 3).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
            PrimitiveKind::TriangleStrip => (0..n.saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [i, i + 1, i + 2]
                    } else {
                        [i + 1, i, i + 2]
                    }
                })
                .collect(),
            PrimitiveKind::TriangleFan => (0..n.saturating_sub(2))
                .map(|i| [0, i + 1, i + 2])
                .collect(),
            PrimitiveKind::Lines | PrimitiveKind::LineStrip | PrimitiveKind::Points => Vec::new(),
        }
    }
}

/// One decoded display-list command.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Primitive {
    /// The command byte: primitive (`& 0xF8`) and vertex format (`& 0x07`).
    pub command: u8,
    /// Byte offset of the command within the display list.
    pub offset: usize,
    /// The vertices' indices.
    pub vertices: Vec<VertexIndices>,
}

impl Primitive {
    /// The primitive type (None only for a command byte no parse would accept).
    pub fn kind(&self) -> Option<PrimitiveKind> {
        PrimitiveKind::from_command(self.command)
    }

    /// The vertex format bits (`command & 7`).
    pub fn vertex_format(&self) -> u8 {
        self.command & 7
    }

    /// This primitive's triangles, corners in GX order.
    pub fn triangles(&self) -> Vec<[VertexIndices; 3]> {
        let Some(kind) = self.kind() else {
            return Vec::new();
        };
        kind.triangle_corners(self.vertices.len())
            .iter()
            .filter_map(|c| {
                Some([
                    *self.vertices.get(c[0])?,
                    *self.vertices.get(c[1])?,
                    *self.vertices.get(c[2])?,
                ])
            })
            .collect()
    }
}

/// Whether two corners of a triangle share a position index (strips use these to join runs).
pub fn is_degenerate(t: &[VertexIndices; 3]) -> bool {
    let p = |i: usize| t.get(i).and_then(|v| v.get(Attribute::Pos));
    match (p(0), p(1), p(2)) {
        (Some(a), Some(b), Some(c)) => a == b || b == c || a == c,
        _ => false,
    }
}

/// Decodes a display list (spec §5.7) with `layout`: commands until a 0x00 byte or the end.
/// `dl_at` is the list's file offset, for errors.
pub fn decode_display_list(
    dl: &[u8],
    layout: &VertexLayout,
    dl_at: usize,
) -> Result<Vec<Primitive>> {
    let vsize = layout.vertex_size();
    let mut out = Vec::new();
    let mut pos = 0usize;
    while let Some(&command) = dl.get(pos) {
        if command == 0 {
            break;
        }
        if PrimitiveKind::from_command(command).is_none() {
            return Err(Error::BadValue {
                field: "display list command",
                offset: dl_at + pos,
                reason: format!(
                    "command 0x{command:02X} at display-list offset 0x{pos:X} is not a primitive (0x80-0xB8)"
                ),
            });
        }
        let n = match dl.get(pos + 1..pos + 3) {
            Some(&[a, b]) => u16::from_be_bytes([a, b]) as usize,
            _ => {
                return Err(Error::Inconsistent {
                    field: "display list vertex count",
                    offset: dl_at + pos + 1,
                    reason: format!(
                    "the display list ends (0x{:X} bytes) inside the primitive at offset 0x{pos:X}",
                    dl.len()
                ),
                })
            }
        };
        // Zero-byte vertices would let three bytes claim 65535 vertices: nothing in the input
        // could justify the allocation, and no GX vertex lacks every indexed attribute.
        if vsize == 0 && n > 0 {
            return Err(Error::BadValue {
                field: "display list vertex count",
                offset: dl_at + pos + 1,
                reason: format!(
                    "{n} vertices at display-list offset 0x{pos:X}, but the material's vertex layout has no indexed attribute (0 bytes per vertex)"
                ),
            });
        }
        let body = pos + 3;
        let need = n * vsize;
        let Some(bytes) = dl.get(body..body + need) else {
            return Err(Error::Inconsistent {
                field: "display list vertex count",
                offset: dl_at + pos + 1,
                reason: format!(
                    "{n} vertices of {vsize} bytes at display-list offset 0x{body:X} run past its end (0x{:X} bytes)",
                    dl.len()
                ),
            });
        };
        let mut vertices = Vec::with_capacity(n);
        let mut k = 0usize;
        for _ in 0..n {
            let mut v = VertexIndices::default();
            for &(a, t) in &layout.attributes {
                let idx = match t {
                    AttrType::Index8 | AttrType::Byte => bytes.get(k).map(|&b| u16::from(b)),
                    AttrType::Index16 => match bytes.get(k..k + 2) {
                        Some(&[hi, lo]) => Some(u16::from_be_bytes([hi, lo])),
                        _ => None,
                    },
                    AttrType::Direct => None,
                };
                k += t.size().unwrap_or(0);
                v.set(a, idx);
            }
            vertices.push(v);
        }
        out.push(Primitive {
            command,
            offset: pos,
            vertices,
        });
        pos = body + need;
    }
    Ok(out)
}

/// Bytes of the display list before the first 0x00 command or its end (decoding stops at the
/// first 0x00, so with no primitive that is 0).
pub(crate) fn display_list_used(s: &Surface, layout: &VertexLayout) -> usize {
    s.primitives.last().map_or(0, |p| {
        p.offset + 3 + p.vertices.len() * layout.vertex_size()
    })
}
