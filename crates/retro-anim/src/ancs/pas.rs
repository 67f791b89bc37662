//! The PAS database of parameterised animation states (§3.5).

use super::*;

/// The PAS database (§3.5).
#[derive(Debug, Clone, PartialEq)]
pub struct PasDatabase {
    /// The magic (`PAS4`; read and ignored by the engine).
    pub magic: FourCC,
    /// Default state (0xFFFFFFFF in files without states).
    pub default_state: u32,
    /// The states in file order.
    pub states: Vec<PasState>,
}

/// One PAS animation state.
#[derive(Debug, Clone, PartialEq)]
pub struct PasState {
    /// `pas::EAnimationState`.
    pub state_id: u32,
    /// Parameter descriptions.
    pub parms: Vec<ParmInfo>,
    /// Animation records: one value per parameter each.
    pub anims: Vec<PasAnim>,
}

/// A PAS parameter description.
#[derive(Debug, Clone, PartialEq)]
pub struct ParmInfo {
    /// 0 Int32, 1 UInt32, 2 Float, 3 Bool, 4 Enum.
    pub parm_type: u32,
    /// 0 ExactMatch, 1 PercentError, 2 AngularPercent, 3 NoWeight.
    pub weight_function: u32,
    /// Weight.
    pub weight: f32,
    /// Smallest value.
    pub min: PasValue,
    /// Largest value.
    pub max: PasValue,
}

/// One animation record of a PAS state (with the `json` feature it serializes as its JSON form).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct PasAnim {
    /// Character-local animation id.
    pub anim_id: u32,
    /// Value *j* has the type of parameter *j*.
    pub values: Vec<PasValue>,
}

/// A PAS value, typed by its parameter (with the `json` feature it serializes as the bare number).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
#[cfg_attr(feature = "json", serde(untagged))]
pub enum PasValue {
    /// Type 0.
    Int(i32),
    /// Type 1.
    UInt(u32),
    /// Type 2.
    Float(f32),
    /// Type 3: one raw byte.
    Bool(u8),
    /// Type 4.
    Enum(i32),
}

impl PasValue {
    pub(crate) fn read(
        r: &mut ByteReader<'_>,
        parm_type: u32,
        field: &'static str,
    ) -> Result<Self> {
        Ok(match parm_type {
            0 => PasValue::Int(r.i32(field)?),
            1 => PasValue::UInt(r.u32(field)?),
            2 => PasValue::Float(r.f32(field)?),
            3 => PasValue::Bool(r.u8(field)?),
            _ => PasValue::Enum(r.i32(field)?),
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
        match *self {
            PasValue::Int(v) | PasValue::Enum(v) => w.i32(v),
            PasValue::UInt(v) => w.u32(v),
            PasValue::Float(v) => w.f32(v),
            PasValue::Bool(v) => w.u8(v),
        }
    }
}

/// Bytes of a value of parameter type `t` (known types only).
pub(crate) fn value_size(t: u32) -> usize {
    if t == 3 {
        1
    } else {
        4
    }
}

impl PasDatabase {
    pub(crate) fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let magic = FourCC(r.take(4, "PAS magic")?.try_into().unwrap_or_default());
        let n = r.count("PAS state count", 12)?;
        let default_state = r.u32("PAS default state")?;
        let mut states = Vec::with_capacity(n);
        for _ in 0..n {
            let state_id = r.u32("PAS state id")?;
            let parm_count = r.count("PAS parameter count", 14)?;
            let anim_off = r.offset();
            let anim_count = r.u32("PAS animation count")?;
            let mut parms = Vec::with_capacity(parm_count);
            for _ in 0..parm_count {
                let type_off = r.offset();
                let parm_type = r.u32("PAS parameter type")?;
                if parm_type > 4 {
                    return Err(Error::BadValue {
                        field: "PAS parameter type",
                        offset: type_off,
                        reason: format!("unknown type {parm_type} (only 0-4 exist)"),
                    });
                }
                parms.push(ParmInfo {
                    parm_type,
                    weight_function: r.u32("PAS weight function")?,
                    weight: r.f32("PAS weight")?,
                    min: PasValue::read(r, parm_type, "PAS parameter min")?,
                    max: PasValue::read(r, parm_type, "PAS parameter max")?,
                });
            }
            let record: usize = 4 + parms.iter().map(|p| value_size(p.parm_type)).sum::<usize>();
            r.check_count(
                "PAS animation count",
                anim_off,
                u64::from(anim_count),
                record,
            )?;
            let mut anims = Vec::with_capacity(anim_count as usize);
            for _ in 0..anim_count {
                let anim_id = r.u32("PAS animation id")?;
                let mut values = Vec::with_capacity(parms.len());
                for p in &parms {
                    values.push(PasValue::read(r, p.parm_type, "PAS animation value")?);
                }
                anims.push(PasAnim { anim_id, values });
            }
            states.push(PasState {
                state_id,
                parms,
                anims,
            });
        }
        Ok(PasDatabase {
            magic,
            default_state,
            states,
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
        w.bytes(&self.magic.0);
        w.u32(self.states.len() as u32);
        w.u32(self.default_state);
        for s in &self.states {
            w.u32(s.state_id);
            w.u32(s.parms.len() as u32);
            w.u32(s.anims.len() as u32);
            for p in &s.parms {
                w.u32(p.parm_type);
                w.u32(p.weight_function);
                w.f32(p.weight);
                p.min.write(w);
                p.max.write(w);
            }
            for a in &s.anims {
                w.u32(a.anim_id);
                for v in &a.values {
                    v.write(w);
                }
            }
        }
    }
}
