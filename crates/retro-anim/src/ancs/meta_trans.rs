//! Meta-transitions (§3.9): MetaAnim, Trans, PhaseTrans, Snap.

use super::*;

/// The body of a Trans or PhaseTrans node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransParams {
    /// Blend duration.
    pub duration: CharAnimTime,
    /// A raw bool8 of unknown meaning.
    pub unknown: u8,
    /// The raw "run A" bool8.
    pub run_a: u8,
    /// Flags.
    pub flags: u32,
}

/// A meta-transition (§3.9).
#[derive(Debug, Clone, PartialEq)]
pub enum MetaTrans {
    /// Kind 0: a tree played in between.
    MetaAnim(MetaAnim),
    /// Kind 1.
    Trans(TransParams),
    /// Kind 2.
    PhaseTrans(TransParams),
    /// Kind 3: no body.
    Snap,
}

impl MetaTrans {
    pub(crate) fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let off = r.offset();
        let kind = r.u32("meta-transition kind")?;
        let params = |r: &mut ByteReader<'_>| -> Result<TransParams> {
            Ok(TransParams {
                duration: CharAnimTime::read(r, "transition duration", "transition duration type")?,
                unknown: r.u8("transition unknown flag")?,
                run_a: r.u8("transition run-A flag")?,
                flags: r.u32("transition flags")?,
            })
        };
        Ok(match kind {
            0 => MetaTrans::MetaAnim(MetaAnim::read(r, 1)?),
            1 => MetaTrans::Trans(params(r)?),
            2 => MetaTrans::PhaseTrans(params(r)?),
            3 => MetaTrans::Snap,
            other => {
                return Err(Error::BadValue {
                    field: "meta-transition kind",
                    offset: off,
                    reason: format!("unknown meta-transition kind {other} (only 0-3 exist)"),
                })
            }
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
        match self {
            MetaTrans::MetaAnim(m) => {
                w.u32(0);
                m.write(w);
            }
            MetaTrans::Trans(p) | MetaTrans::PhaseTrans(p) => {
                w.u32(if matches!(self, MetaTrans::Trans(_)) {
                    1
                } else {
                    2
                });
                p.duration.write(w);
                w.u8(p.unknown);
                w.u8(p.run_a);
                w.u32(p.flags);
            }
            MetaTrans::Snap => w.u32(3),
        }
    }
}

/// The JSON form of a meta-transition: `kind`, then the node's members.
pub(crate) struct MetaTransJson<'a>(pub(crate) &'a MetaTrans);

#[derive(Serialize)]
struct TreeJson<'a> {
    kind: &'static str,
    anim: MetaAnimJson<'a>,
}

#[derive(Serialize)]
struct ParamsJson {
    kind: &'static str,
    duration: (f32, u32),
    unknown: u8,
    run_a: u8,
    flags: u32,
}

#[derive(Serialize)]
struct SnapJson {
    kind: &'static str,
}

impl Serialize for MetaTransJson<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        match self.0 {
            MetaTrans::MetaAnim(m) => TreeJson {
                kind: "MetaAnim",
                anim: MetaAnimJson(m),
            }
            .serialize(s),
            MetaTrans::Trans(p) | MetaTrans::PhaseTrans(p) => ParamsJson {
                kind: if matches!(self.0, MetaTrans::Trans(_)) {
                    "Trans"
                } else {
                    "PhaseTrans"
                },
                duration: time_json(&p.duration),
                unknown: p.unknown,
                run_a: p.run_a,
                flags: p.flags,
            }
            .serialize(s),
            MetaTrans::Snap => SnapJson { kind: "Snap" }.serialize(s),
        }
    }
}
