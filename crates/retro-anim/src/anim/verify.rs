//! Checks an ANIM against the rules the GameCube engine relies on (spec §14.2; MP2 §9.1 and
//! §9.2), beyond what parsing needs.

use crate::anim::v0::{map_entry, AnimV0, BONE_MAP_OFFSET};
use crate::anim::v2::{AnimV2, Block};
use crate::anim::{Anim, DecodeMode};
use crate::animation::Animation;
pub use crate::check::{Finding, Severity};
use crate::game::Game;

struct Findings(Vec<Finding>);

impl Findings {
    fn error(&mut self, rule: &'static str, offset: usize, message: String) {
        self.0.push(Finding::error(rule, offset, message));
    }
    fn warn(&mut self, rule: &'static str, offset: usize, message: String) {
        self.0.push(Finding::warning(rule, offset, message));
    }
}

/// Verifies a parsed file against the bytes it came from: the byte-exact rewrite and every
/// engine rule. An empty result means the file passes.
pub fn verify(anim: &Anim, original: &[u8]) -> Vec<Finding> {
    let mut f = Findings(Vec::new());
    let written = anim.write();
    if written != original {
        let at = written
            .iter()
            .zip(original)
            .position(|(a, b)| a != b)
            .unwrap_or(written.len().min(original.len()));
        f.error(
            "roundtrip",
            at,
            format!("rewriting the file differs from the input at byte 0x{at:X}"),
        );
    }
    let trailing = anim.trailing();
    let end = original.len() - trailing.len().min(original.len());
    if let Some(i) = trailing.iter().position(|&b| b != 0xFF) {
        f.warn(
            "trailing-data",
            end + i,
            format!(
                "{} bytes follow the last field and not all are 0xFF padding",
                trailing.len()
            ),
        );
    } else if trailing.len() >= 32 {
        f.warn(
            "trailing-data",
            end,
            format!(
                "{} bytes of 0xFF padding (a PAK pads to 32 at most)",
                trailing.len()
            ),
        );
    }
    match anim {
        Anim::V0(a) => verify_v0(a, &mut f),
        Anim::V2(a) => verify_v2(a, &mut f),
    }
    f.0
}

fn check_evnt(evnt: u32, offset: usize, f: &mut Findings) {
    if evnt == 0xFFFF_FFFF {
        f.error(
            "evnt-none",
            offset,
            "EVNT id 0xFFFFFFFF is looked up as an asset by the engine; \"none\" is 0".into(),
        );
    }
}

/// Consecutive stored keys must lie in the same hemisphere, or the engine's slerp (which never
/// flips) turns the long way round (spec §6).
fn check_hemispheres(
    decoded: &Animation,
    offset_of: impl Fn(usize, usize) -> usize,
    f: &mut Findings,
) {
    for (ci, c) in decoded.channels.iter().enumerate() {
        for (k, pair) in c.rotations.windows(2).enumerate() {
            let [a, b] = [pair[0], pair[1]];
            let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
            if dot < 0.0 {
                f.error(
                    "hemisphere",
                    offset_of(ci, k + 1),
                    format!(
                        "bone {}: keys {k} and {} (frames {} and {}) are in opposite hemispheres (dot {dot:.4}); the engine blends the long way round",
                        c.bone_id,
                        k + 1,
                        decoded.frames.get(k).copied().unwrap_or(0),
                        decoded.frames.get(k + 1).copied().unwrap_or(0),
                    ),
                );
                break;
            }
        }
    }
}

fn verify_v0(a: &AnimV0, f: &mut Findings) {
    let off = a.offsets();
    for (t, at, name) in [
        (&a.duration, 0x04 + 4, "duration"),
        (&a.interval, 0x0C + 4, "interval"),
    ] {
        let want = if t.seconds == 0.0 { 2 } else { 0 };
        if t.kind != want {
            f.error(
                "time-type",
                at,
                format!(
                    "{name} {} carries type word {}, the engine expects {want}",
                    t.seconds, t.kind
                ),
            );
        }
    }
    if a.interval.seconds.is_nan() || a.interval.seconds <= 0.0 {
        f.error(
            "interval",
            0x0C,
            format!("interval {} is not positive", a.interval.seconds),
        );
    }
    if a.bone_map.len() != 100 {
        f.error(
            "v0-bone-map",
            BONE_MAP_OFFSET - 4,
            format!(
                "bone map has {} entries; the engine indexes 100",
                a.bone_map.len()
            ),
        );
    }
    if a.key_count == 0 {
        f.error("key-count", 0x14, "no keys".into());
    }
    let k = u64::from(a.key_count);
    if f64::from(a.duration.seconds) > k as f64 * f64::from(a.interval.seconds) * (1.0 + 1e-6) {
        f.error(
            "v0-duration",
            0x04,
            format!(
                "duration {} exceeds key count × interval = {}; the engine reads past the keys",
                a.duration.seconds,
                k as f64 * f64::from(a.interval.seconds)
            ),
        );
    }
    for (bone, &b) in a.bone_map.iter().enumerate() {
        if map_entry(b).is_some() && bone >= 100 {
            f.error(
                "bone-id",
                BONE_MAP_OFFSET + bone,
                format!("bone {bone} is animated; ids must be below 100"),
            );
        }
    }
    let mut pointed = vec![0u32; a.translation_map.len()];
    for &b in &a.bone_map {
        if let Some(c) = map_entry(b) {
            if let Some(p) = pointed.get_mut(c) {
                *p += 1;
            }
        }
    }
    for (c, &n) in pointed.iter().enumerate() {
        if n > 1 {
            f.warn(
                "v0-shared-channel",
                off.translation_map + c,
                format!("{n} bones share channel {c}"),
            );
        }
    }
    let root = a.game.root_bone();
    let root_channel = a.bone_map.get(root as usize).copied().and_then(map_entry);
    match root_channel {
        None => f.error(
            "root-motion",
            BONE_MAP_OFFSET + root as usize,
            format!(
                "bone {root} is not animated; the engine reads its translation for root motion"
            ),
        ),
        Some(c) => {
            if a.translation_map.get(c).is_none_or(|&b| b >= 0x80) {
                f.error(
                    "root-motion",
                    off.translation_map + c.min(a.translation_map.len()),
                    format!("bone {root} has no translation; the engine reads it for root motion"),
                );
            }
        }
    }
    match a.game {
        Game::Mp1 => check_evnt(a.evnt_id, off.evnt, f),
        Game::Mp2 => check_v0_mp2_order(a, f),
    }
    match a.decode() {
        Err(e) => f.error("decode", 0, e.to_string()),
        Ok(d) => {
            let k = a.key_count as usize;
            // The track of channel c is c in MP1; in MP2 tracks count up over rotated channels.
            let mut track = Vec::with_capacity(d.channels.len());
            let mut next = 0;
            for c in 0..d.channels.len() {
                track.push(next);
                let rotated = a
                    .rotation_map
                    .as_ref()
                    .is_none_or(|m| m.get(c) != Some(&0xFF));
                next += usize::from(rotated);
            }
            check_hemispheres(
                &d,
                |c, key| off.rotation_count + 4 + 16 * (track[c] * k + key),
                f,
            );
        }
    }
}

/// MP2 v0 files both engine readers agree on (spec §9.2): bone i maps to channel i, and
/// channels without rotation come after every rotated channel.
fn check_v0_mp2_order(a: &AnimV0, f: &mut Findings) {
    for (bone, &b) in a.bone_map.iter().enumerate() {
        if let Some(ch) = map_entry(b).filter(|&ch| ch != bone) {
            f.warn(
                "channel-order",
                BONE_MAP_OFFSET + bone,
                format!("bone {bone} maps to channel {ch}; the MP2 pose path applies channel i to bone i"),
            );
            break;
        }
    }
    if let Some(m) = &a.rotation_map {
        if let Some(first_none) = m.iter().position(|&b| b == 0xFF) {
            if let Some(later) = m[first_none..].iter().position(|&b| b != 0xFF) {
                f.warn(
                    "channel-order",
                    a.offsets().rotation_map + first_none + later,
                    format!(
                        "channel {} has rotation after channel {first_none} without; the MP2 engine's two readers then disagree",
                        first_none + later
                    ),
                );
            }
        }
    }
}

/// Byte offsets of the version 2 header fields, per game (spec §4.1, §9.1).
struct HeaderOffsets {
    interval: usize,
    root: usize,
    channel_copy: usize,
    last_word: usize,
}

fn header_offsets(game: Game) -> HeaderOffsets {
    match game {
        Game::Mp1 => HeaderOffsets {
            interval: 0x14,
            root: 0x18,
            channel_copy: 0x28,
            last_word: 0x2C,
        },
        Game::Mp2 => HeaderOffsets {
            interval: 0x0E,
            root: 0x12,
            channel_copy: 0x26,
            last_word: 0x2A,
        },
    }
}

fn verify_v2(a: &AnimV2, f: &mut Findings) {
    let off = a.offsets();
    let h = header_offsets(a.game);
    let root = a.game.root_bone();
    let n = a.channels.len() as u32;
    match a.game {
        Game::Mp1 => {
            if a.header_word0 != 1 {
                f.warn(
                    "header-word",
                    0x0C,
                    format!(
                        "header word 0 is {}, every known file has 1",
                        a.header_word0
                    ),
                );
            }
            if a.ignored_word != n {
                f.warn(
                    "ignored-word",
                    off.ignored_word,
                    format!(
                        "word after the bitmap is {}; writers store the channel count {n}",
                        a.ignored_word
                    ),
                );
            }
            check_evnt(a.evnt_id, 0x08, f);
        }
        Game::Mp2 => {
            if a.header_bytes != [1, 1] {
                f.warn(
                    "header-word",
                    0x08,
                    format!(
                        "header bytes are {:02X} {:02X}, every known file has 01 01",
                        a.header_bytes[0], a.header_bytes[1]
                    ),
                );
            }
        }
    }
    if a.header_word8 != 1 {
        f.warn(
            "header-word",
            h.last_word,
            format!(
                "the header's last word is {}, every known file has 1",
                a.header_word8
            ),
        );
    }
    if a.root_bone_id != root {
        f.warn(
            "root-bone-id",
            h.root,
            format!(
                "root bone id is {}, {} uses {root}",
                a.root_bone_id,
                a.game.title()
            ),
        );
    }
    if a.header_channel_count != n {
        f.error(
            "channel-count",
            h.channel_copy,
            format!(
                "header channel count {} differs from the {n} descriptors",
                a.header_channel_count
            ),
        );
    }
    if a.interval.is_nan() || a.interval <= 0.0 {
        f.error(
            "interval",
            h.interval,
            format!("interval {} is not positive", a.interval),
        );
    }

    // Bitmap (spec §4.3).
    let bitmap = a.bitmap_offset();
    let last = (0.5f32 + a.duration / a.interval) as u32;
    if !a.frame_bit(0) {
        f.error("bitmap-frame0", bitmap, "bit 0 (frame 0) is not set".into());
    }
    if !a.frame_bit(last) || last >= a.bitmap_bit_count {
        f.error(
            "bitmap-last-frame",
            bitmap + 4 * (last / 32) as usize,
            format!(
                "the last frame {last} = round(duration / interval) is not keyed inside the {}-bit bitmap",
                a.bitmap_bit_count
            ),
        );
    }
    if a.bitmap_bit_count != last.wrapping_add(1) {
        f.error(
            "bitmap-bit-count",
            a.bitmap_count_offset(),
            format!(
                "bit count {} should be last frame + 1 = {}",
                a.bitmap_bit_count,
                last.wrapping_add(1)
            ),
        );
    }
    for (wi, &w) in a.key_bitmap.iter().enumerate() {
        let base = wi as u64 * 32;
        let above = if base > u64::from(last) {
            w
        } else if base + 32 > u64::from(last) + 1 {
            w & !((1u64 << (u64::from(last) + 1 - base)) - 1) as u32
        } else {
            0
        };
        if above != 0 {
            f.error(
                "bitmap-extra-bits",
                bitmap + 4 * wi,
                format!("frames above the last frame {last} are keyed (word {wi} = 0x{w:08X})"),
            );
            break;
        }
    }
    let keyed = a.keyed_frames().len() as u64;
    let k = a.key_count();
    if keyed != u64::from(k) + 1 {
        f.error(
            "key-count",
            bitmap,
            format!(
                "{keyed} frames are keyed, but the first channel's key count {k} needs {}",
                k + 1
            ),
        );
    }
    if k == 0 {
        f.error(
            "key-count",
            off.channel_count,
            "no key after frame 0".into(),
        );
    }

    // Channels (spec §4.2, §9.1).
    let mut seen = [false; 256];
    let mut root_translated = None;
    let mut any_translation = false;
    for (i, c) in a.channels.iter().enumerate() {
        let at = off.descriptors[i];
        if c.bone_id >= 100 {
            f.error(
                "bone-id",
                at,
                format!("channel {i}: bone id {} is not below 100", c.bone_id),
            );
        } else if seen[c.bone_id as usize] {
            f.error(
                "bone-id",
                at,
                format!("channel {i}: bone id {} appears twice", c.bone_id),
            );
        } else {
            seen[c.bone_id as usize] = true;
        }
        if a.game == Game::Mp2 && c.bone_id != i as u32 {
            f.error(
                "channel-order",
                at,
                format!(
                    "channel {i} describes bone {}; the MP2 pose path applies channel i to bone i",
                    c.bone_id
                ),
            );
        }
        let rotation_at = at + c.count_offset(a.game, Block::Rotation);
        match c.rotation {
            None if i == 0 => f.error(
                "first-channel-rotation",
                rotation_at,
                format!(
                    "channel 0 (bone {}) has no rotation; its count is the key count",
                    c.bone_id
                ),
            ),
            None if a.game == Game::Mp1 => f.error(
                "rotation-missing",
                rotation_at,
                format!("channel {i} (bone {}) has no rotation", c.bone_id),
            ),
            _ => {}
        }
        for block in [Block::Rotation, Block::Translation, Block::Scale] {
            let Some(b) = c.block(block) else { continue };
            if u32::from(b.key_count) != k {
                f.error(
                    "key-count",
                    at + c.count_offset(a.game, block),
                    format!(
                        "channel {i}: {} key count {} differs from K = {k}",
                        block.name(),
                        b.key_count
                    ),
                );
            }
            for (j, comp) in b.components.iter().enumerate() {
                if comp.bits > 16 {
                    let rule_at = at + c.bit_count_offset(a.game, block, j);
                    let msg = format!(
                        "channel {i} component {j}: {} bits (16 always suffice for 16-bit accumulators)",
                        comp.bits
                    );
                    if comp.bits > 32 {
                        f.error("bit-width", rule_at, msg);
                    } else {
                        f.warn("bit-width", rule_at, msg);
                    }
                }
            }
        }
        any_translation |= c.translation.is_some();
        if c.bone_id == root {
            root_translated = Some(c.translation.is_some());
        }
    }
    match root_translated {
        None => f.error(
            "root-motion",
            off.channel_count,
            format!("no channel for bone {root}; the engine reads its translation for root motion"),
        ),
        Some(false) => f.error(
            "root-motion",
            off.channel_count,
            format!("bone {root} has no translation; the engine reads it for root motion"),
        ),
        Some(true) => {}
    }
    if a.game == Game::Mp2 && !any_translation && !a.channels.is_empty() {
        f.error(
            "no-translation",
            off.channel_count,
            "no channel has translation; the MP2 reader sizes its buffer from that and overruns it"
                .into(),
        );
    }

    // Scratch size (spec §4.8, §9.1).
    let need = a.scratch_need();
    if u64::from(a.scratch_size) < need {
        f.error(
            "scratch-size",
            0x04,
            format!(
                "scratch size {} is below the {need} bytes the engine copies",
                a.scratch_size
            ),
        );
    }
    // Unused bits of the last word.
    let used = a.bits_per_key() * u64::from(k);
    let total = a.bitstream.len() as u64 * 32;
    if used < total && used / 32 < a.bitstream.len() as u64 {
        let wi = (used / 32) as usize;
        let mask = !((1u64 << (used % 32)) - 1) as u32;
        let extra = a.bitstream[wi] & mask;
        let later = a.bitstream[wi + 1..].iter().any(|&w| w != 0);
        if extra != 0 || later {
            f.warn(
                "padding-bits",
                off.bitstream + 4 * wi,
                "unused bits at the end of the bitstream are not 0".into(),
            );
        }
    }

    // Integer ranges (spec §4.6, §14.2 item 4).
    match a.deltas() {
        Err(e) => f.error("decode", off.bitstream, e.to_string()),
        Ok(deltas) => {
            for (i, (c, d)) in a.channels.iter().zip(&deltas).enumerate() {
                let at = off.descriptors[i];
                let rotation: Vec<[i32; 3]> =
                    d.rotation.iter().map(|v| [v[0], v[1], v[2]]).collect();
                for (block, keys) in [
                    (Block::Rotation, Some(&rotation)),
                    (Block::Translation, d.translation.as_ref()),
                    (Block::Scale, d.scale.as_ref()),
                ] {
                    let (Some(b), Some(keys)) = (c.block(block), keys) else {
                        continue;
                    };
                    let mut acc = b.components.map(|x| i64::from(x.initial));
                    let mut ok = check_range(&acc, block, i, 0, at, f);
                    for (key, v) in keys.iter().enumerate() {
                        if !ok {
                            break;
                        }
                        for j in 0..3 {
                            acc[j] += i64::from(v[j]);
                        }
                        ok = check_range(&acc, block, i, key + 1, at, f);
                    }
                }
            }
            match a.decode(DecodeMode::Engine) {
                Ok(d) => check_hemispheres(&d, |c, _| off.descriptors[c], f),
                Err(e) => f.error("decode", off.bitstream, e.to_string()),
            }
        }
    }
}

/// Reports (once per channel) an accumulator leaving the s16 range; returns whether it is fine.
fn check_range(
    acc: &[i64; 3],
    block: Block,
    ch: usize,
    key: usize,
    at: usize,
    f: &mut Findings,
) -> bool {
    // A rotation integer of −32768 has no positive counterpart (spec §4.6).
    let lo = if block == Block::Rotation {
        -32767
    } else {
        -32768
    };
    for (j, &v) in acc.iter().enumerate() {
        if v < lo || v > 32767 {
            f.error(
                "s16-range",
                at,
                format!(
                    "channel {ch} {} component {j} reaches {v} at key {key}; the engine's 16-bit accumulator wraps",
                    block.name()
                ),
            );
            return false;
        }
    }
    true
}

/// Checks an ANIM against the skeleton it will play on: every animated bone exists, and the
/// skeleton has the game's root-motion bone.
pub fn verify_against_skeleton(anim: &Anim, cinf: &crate::cinf::Cinf) -> Vec<Finding> {
    let mut v = Vec::new();
    let Ok(d) = anim.decode(DecodeMode::Engine) else {
        return v;
    };
    let offsets: Vec<usize> = match anim {
        Anim::V2(x) => x.offsets().descriptors,
        Anim::V0(_) => d
            .channels
            .iter()
            .map(|ch| BONE_MAP_OFFSET + ch.bone_id as usize)
            .collect(),
    };
    for (ch, at) in d.channels.iter().zip(offsets) {
        if cinf.bone(ch.bone_id).is_none() {
            v.push(Finding::error(
                "skeleton-bone",
                at,
                format!(
                    "bone {} is animated but the skeleton has no such bone",
                    ch.bone_id
                ),
            ));
        }
    }
    let root = anim.game().root_bone();
    if cinf.bone(root).is_none() {
        v.push(Finding::error(
            "skeleton-root",
            0,
            format!("the skeleton has no bone {root} (the root the engine moves)"),
        ));
    }
    v
}
