//! CharacterInfo (§3.3, §6.3): ids, animation names, particles, bounds, effects, overlays.

use super::*;

/// One `CharacterInfo` with its map key (§3.3). Optional parts are `Some` exactly when the
/// table count `T` says they are stored; [`Ancs::write`] writes the parts that are present.
#[derive(Debug, Clone, PartialEq)]
pub struct Character {
    /// The map key the engine sorts characters by (0, 1, 2, … in retail).
    pub index: u32,
    /// `T`, the table count that decides which optional parts follow.
    pub table_count: u16,
    /// Debugging name (raw bytes, no NUL).
    pub name: Vec<u8>,
    /// Model id.
    pub cmdl: u32,
    /// Skin-rules id.
    pub cskr: u32,
    /// Skeleton id.
    pub cinf: u32,
    /// Animation names (§3.4).
    pub animation_names: Vec<AnimName>,
    /// The PAS state machine (§3.5).
    pub pas: PasDatabase,
    /// Particle preload lists (§3.6).
    pub particles: ParticleResData,
    /// Field 9: a u32 of unknown use in MP1; the default animation in MP2 (§6.3 field 11).
    pub unknown: u32,
    /// Per-animation bounds (T > 1).
    pub bounds: Option<Vec<AnimBounds>>,
    /// Effects (T > 2).
    pub effects: Option<Vec<Effect>>,
    /// Frozen-overlay model and skin ids (T > 3).
    pub overlay: Option<(u32, u32)>,
    /// Character-local animation id → meta-animation index (T > 4).
    pub animation_index_list: Option<Vec<u32>>,
    /// MP2: the CSPP (spatial primitives) id (T > 6).
    pub spatial_primitives: Option<u32>,
    /// MP2: the animated-scale flag byte, raw (T > 7).
    pub animated_scale: Option<u8>,
    /// MP2: bounds by animation id (T > 9).
    pub indexed_bounds: Option<Vec<IndexedBounds>>,
}

/// One MP2 bounds entry keyed by animation id (T > 9); with the `json` feature it serializes as
/// its JSON form.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct IndexedBounds {
    /// Animation id.
    pub id: u32,
    /// Minimum corner.
    pub min: [f32; 3],
    /// Maximum corner.
    pub max: [f32; 3],
}

impl Character {
    /// The name as text; bytes that are not UTF-8 become U+FFFD.
    pub fn name_str(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.name)
    }
}

/// One animation name (§3.4).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnimName {
    /// Character-local animation id.
    pub local_id: u32,
    /// The unused first string of MP1 (usually empty), kept for byte-exact output; MP2 has no
    /// such string (always empty there).
    pub unused: Vec<u8>,
    /// The name the engine looks animations up by.
    pub name: Vec<u8>,
}

/// Particle preload lists (§3.6, engine layout).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ParticleResData {
    /// Preloaded as PART.
    pub part: Vec<u32>,
    /// Preloaded as SWHC.
    pub swhc: Vec<u32>,
    /// Preloaded as ELSC by the MP1 engine.
    pub list3: Vec<u32>,
    /// Present when T > 5; not preloaded by MP1.
    pub list4: Option<Vec<u32>>,
    /// MP2: SPSC ids (T > 8).
    pub spsc: Option<Vec<u32>>,
    /// MP2: SRSC ids (T > 8).
    pub srsc: Option<Vec<u32>>,
}

/// One bounds entry (T > 1).
#[derive(Debug, Clone, PartialEq)]
pub struct AnimBounds {
    /// Animation name (the list must be sorted by it for the engine's binary search).
    pub name: Vec<u8>,
    /// Minimum corner.
    pub min: [f32; 3],
    /// Maximum corner.
    pub max: [f32; 3],
}

/// One effect (T > 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    /// Effect name.
    pub name: Vec<u8>,
    /// Its components.
    pub components: Vec<EffectComponent>,
}

/// Where an effect component is attached.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EffectLocator {
    /// MP1: the bone (segment) name, raw bytes.
    Name(Vec<u8>),
    /// MP2: the bone (segment) id.
    Bone(u32),
}

/// One effect component.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectComponent {
    /// Component name.
    pub name: Vec<u8>,
    /// Particle type (PART, SWHC, ELSC, …).
    pub kind: FourCC,
    /// Particle id.
    pub id: u32,
    /// Where the effect is attached: a bone name (MP1) or a bone id (MP2).
    pub locator: EffectLocator,
    /// Scale.
    pub scale: f32,
    /// 0 Initial, 1 ContinuousEmitter, 2 ContinuousSystem.
    pub parented_mode: u32,
    /// Flags.
    pub flags: u32,
}

impl Character {
    pub(crate) fn read(r: &mut ByteReader<'_>, game: Game) -> Result<Self> {
        let mp2 = game == Game::Mp2;
        let index = r.u32("character index")?;
        let t = r.u16("character table count")?;
        let name = r.cstring("character name")?;
        let cmdl = r.u32("character CMDL id")?;
        let cskr = r.u32("character CSKR id")?;
        let cinf = r.u32("character CINF id")?;
        let animation_names = r.list("animation name count", if mp2 { 5 } else { 6 }, |r| {
            let local_id = r.u32("animation name id")?;
            let unused = if mp2 {
                Vec::new()
            } else {
                r.cstring("animation name unused string")?
            };
            Ok(AnimName {
                local_id,
                unused,
                name: r.cstring("animation name")?,
            })
        })?;
        let pas = PasDatabase::read(r)?;
        let particles = ParticleResData {
            part: r.u32_list("PART list count", "PART id")?,
            swhc: r.u32_list("SWHC list count", "SWHC id")?,
            list3: r.u32_list("particle list 3 count", "particle list 3 id")?,
            list4: if t > 5 {
                Some(r.u32_list("particle list 4 count", "particle list 4 value")?)
            } else {
                None
            },
            spsc: None,
            srsc: None,
        };
        let mut particles = particles;
        if mp2 && t > 8 {
            particles.spsc = Some(r.u32_list("SPSC list count", "SPSC id")?);
            particles.srsc = Some(r.u32_list("SRSC list count", "SRSC id")?);
        }
        let unknown = r.u32("character unknown u32")?;
        let bounds = if t > 1 {
            Some(r.list("bounds count", 25, |r| {
                Ok(AnimBounds {
                    name: r.cstring("bounds animation name")?,
                    min: read_vec3(r, "bounds min x", "bounds min y", "bounds min z")?,
                    max: read_vec3(r, "bounds max x", "bounds max y", "bounds max z")?,
                })
            })?)
        } else {
            None
        };
        let effects = if t > 2 {
            let v = r.list("effect count", 5, |r| {
                let name = r.cstring("effect name")?;
                let components = r.list("effect component count", 22, |r| {
                    Ok(EffectComponent {
                        name: r.cstring("effect component name")?,
                        kind: FourCC(
                            r.take(4, "effect component type")?
                                .try_into()
                                .unwrap_or_default(),
                        ),
                        id: r.u32("effect component id")?,
                        locator: if mp2 {
                            EffectLocator::Bone(r.u32("effect component bone id")?)
                        } else {
                            EffectLocator::Name(r.cstring("effect component locator")?)
                        },
                        scale: r.f32("effect component scale")?,
                        parented_mode: r.u32("effect component parented mode")?,
                        flags: r.u32("effect component flags")?,
                    })
                })?;
                Ok(Effect { name, components })
            })?;
            Some(v)
        } else {
            None
        };
        let overlay = if t > 3 {
            Some((r.u32("overlay CMDL id")?, r.u32("overlay CSKR id")?))
        } else {
            None
        };
        let animation_index_list = if t > 4 {
            Some(r.u32_list("animation index count", "animation index")?)
        } else {
            None
        };
        let spatial_primitives = if mp2 && t > 6 {
            Some(r.u32("CSPP id")?)
        } else {
            None
        };
        let animated_scale = if mp2 && t > 7 {
            Some(r.u8("animated scale flag")?)
        } else {
            None
        };
        let indexed_bounds = if mp2 && t > 9 {
            Some(r.list("indexed bounds count", 28, |r| {
                Ok(IndexedBounds {
                    id: r.u32("indexed bounds animation id")?,
                    min: read_vec3(r, "bounds min x", "bounds min y", "bounds min z")?,
                    max: read_vec3(r, "bounds max x", "bounds max y", "bounds max z")?,
                })
            })?)
        } else {
            None
        };
        Ok(Character {
            index,
            table_count: t,
            name,
            cmdl,
            cskr,
            cinf,
            animation_names,
            pas,
            particles,
            unknown,
            bounds,
            effects,
            overlay,
            animation_index_list,
            spatial_primitives,
            animated_scale,
            indexed_bounds,
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter, game: Game) {
        let mp2 = game == Game::Mp2;
        w.u32(self.index);
        w.u16(self.table_count);
        w.cstring(&self.name);
        w.u32(self.cmdl);
        w.u32(self.cskr);
        w.u32(self.cinf);
        w.u32(self.animation_names.len() as u32);
        for a in &self.animation_names {
            w.u32(a.local_id);
            if !mp2 {
                w.cstring(&a.unused);
            }
            w.cstring(&a.name);
        }
        self.pas.write(w);
        write_u32s(w, &self.particles.part);
        write_u32s(w, &self.particles.swhc);
        write_u32s(w, &self.particles.list3);
        if let Some(l) = &self.particles.list4 {
            write_u32s(w, l);
        }
        if mp2 {
            for l in [&self.particles.spsc, &self.particles.srsc]
                .into_iter()
                .flatten()
            {
                write_u32s(w, l);
            }
        }
        w.u32(self.unknown);
        if let Some(b) = &self.bounds {
            w.u32(b.len() as u32);
            for b in b {
                w.cstring(&b.name);
                write_vec3(w, &b.min);
                write_vec3(w, &b.max);
            }
        }
        if let Some(e) = &self.effects {
            w.u32(e.len() as u32);
            for e in e {
                w.cstring(&e.name);
                w.u32(e.components.len() as u32);
                for c in &e.components {
                    w.cstring(&c.name);
                    w.bytes(&c.kind.0);
                    w.u32(c.id);
                    match &c.locator {
                        EffectLocator::Name(n) => w.cstring(n),
                        EffectLocator::Bone(b) => w.u32(*b),
                    }
                    w.f32(c.scale);
                    w.u32(c.parented_mode);
                    w.u32(c.flags);
                }
            }
        }
        if let Some((m, s)) = self.overlay {
            w.u32(m);
            w.u32(s);
        }
        if let Some(l) = &self.animation_index_list {
            write_u32s(w, l);
        }
        if mp2 {
            if let Some(c) = self.spatial_primitives {
                w.u32(c);
            }
            if let Some(b) = self.animated_scale {
                w.u8(b);
            }
            if let Some(v) = &self.indexed_bounds {
                w.u32(v.len() as u32);
                for b in v {
                    w.u32(b.id);
                    write_vec3(w, &b.min);
                    write_vec3(w, &b.max);
                }
            }
        }
    }
}
