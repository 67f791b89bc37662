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
