//! An ANIM's header facts without decoding its keys, the same for both versions: what a script
//! or a listing shows first (duration, interval, loop flag, EVNT id, channel count).

use crate::anim::Anim;
use crate::game::Game;

impl Anim {
    /// Duration in seconds.
    pub fn duration(&self) -> f32 {
        match self {
            Anim::V0(a) => a.duration.seconds,
            Anim::V2(a) => a.duration,
        }
    }

    /// Seconds between frame slots.
    pub fn interval(&self) -> f32 {
        match self {
            Anim::V0(a) => a.interval.seconds,
            Anim::V2(a) => a.interval,
        }
    }

    /// The stored root bone id.
    pub fn root_bone_id(&self) -> u32 {
        match self {
            Anim::V0(a) => a.root_bone_id,
            Anim::V2(a) => a.root_bone_id,
        }
    }

    /// The stored EVNT id (0 means none); `None` for MP2, whose files hold none.
    pub fn evnt_id(&self) -> Option<u32> {
        let id = match self {
            Anim::V0(a) => a.evnt_id,
            Anim::V2(a) => a.evnt_id,
        };
        (self.game() == Game::Mp1).then_some(id)
    }

    /// The looping flag (version 2 only).
    pub fn looping(&self) -> Option<bool> {
        match self {
            Anim::V0(_) => None,
            Anim::V2(a) => Some(a.looping != 0),
        }
    }

    /// Number of channels (animated bones) the file stores.
    pub fn channel_count(&self) -> usize {
        match self {
            Anim::V0(a) => a.translation_map.len(),
            Anim::V2(a) => a.channels.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{Anim, DecodeMode, Game};

    #[test]
    fn header_facts_match_the_decode() {
        let bytes = include_bytes!("../../../samples/v2_spec_example.anim");
        let anim = Anim::parse(bytes, Game::Mp1).unwrap();
        let d = anim.decode(DecodeMode::Engine).unwrap();
        assert_eq!(anim.duration(), d.duration);
        assert_eq!(anim.interval(), d.interval);
        assert_eq!(anim.root_bone_id(), d.root_bone_id);
        assert_eq!(anim.evnt_id(), Some(d.evnt_id));
        assert_eq!(anim.looping(), d.looping);
        assert_eq!(anim.channel_count(), d.channels.len());
    }
}
