//! The v2 bitstream's bit order: fields are taken least-significant bit first from a sequence of
//! 32-bit words, each stored big-endian (spec §4.5). A field may straddle two words.

/// Reads fields from bitstream words.
#[derive(Debug, Clone)]
pub struct BitReader<'a> {
    words: &'a [u32],
    bit: u64,
}

impl<'a> BitReader<'a> {
    /// A reader positioned at bit 0 (the LSB) of word 0.
    pub fn new(words: &'a [u32]) -> Self {
        BitReader { words, bit: 0 }
    }

    /// Bits consumed so far.
    pub fn bit_offset(&self) -> u64 {
        self.bit
    }

    /// Bits left in the stream.
    pub fn bits_left(&self) -> u64 {
        (self.words.len() as u64) * 32 - self.bit
    }

    /// Reads an unsigned field of `n` bits (0..=32). `None` if the stream is too short or
    /// `n > 32`. A width of 0 reads nothing and gives 0.
    #[inline]
    pub fn read_bits(&mut self, n: u32) -> Option<u32> {
        if n == 0 {
            return Some(0);
        }
        if n > 32 || u64::from(n) > self.bits_left() {
            return None;
        }
        let word = (self.bit / 32) as usize;
        let shift = (self.bit % 32) as u32;
        // Gather up to 64 bits: the current word in the low half, the next one above it.
        let lo = u64::from(self.words[word]);
        let hi = self.words.get(word + 1).map_or(0, |&w| u64::from(w));
        let both = (hi << 32) | lo;
        let v = (both >> shift) & ((1u64 << n) - 1);
        self.bit += u64::from(n);
        Some(v as u32)
    }

    /// Reads an `n`-bit two's-complement field and sign-extends it.
    #[inline]
    pub fn read_signed(&mut self, n: u32) -> Option<i32> {
        let v = self.read_bits(n)?;
        Some(sign_extend(v, n))
    }
}

/// Sign-extends the low `n` bits of `v` (n = 0 gives 0).
#[inline]
pub fn sign_extend(v: u32, n: u32) -> i32 {
    match n {
        0 => 0,
        32 => v as i32,
        _ => {
            let shift = 32 - n;
            ((v << shift) as i32) >> shift
        }
    }
}

/// The number of bits a two's-complement field needs to hold `v` (0 for v = 0).
pub fn signed_width(v: i32) -> u32 {
    if v == 0 {
        0
    } else if v > 0 {
        33 - v.leading_zeros()
    } else {
        33 - (!v).leading_zeros()
    }
}

/// Writes fields in the same order [`BitReader`] reads them.
#[derive(Debug, Default, Clone)]
pub struct BitWriter {
    words: Vec<u32>,
    bit: u64,
}

impl BitWriter {
    /// An empty writer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bits written so far.
    pub fn bit_len(&self) -> u64 {
        self.bit
    }

    /// Appends the low `n` bits (0..=32) of `v`; higher bits of `v` are ignored.
    pub fn write_bits(&mut self, n: u32, v: u32) {
        let n = n.min(32);
        if n == 0 {
            return;
        }
        let v = u64::from(v) & ((1u64 << n) - 1);
        let shift = (self.bit % 32) as u32;
        if shift == 0 {
            self.words.push(0);
        }
        let both = v << shift;
        if let Some(last) = self.words.last_mut() {
            *last |= both as u32;
        }
        if u64::from(shift) + u64::from(n) > 32 {
            self.words.push((both >> 32) as u32);
        }
        self.bit += u64::from(n);
    }

    /// Appends an `n`-bit two's-complement field (the value is truncated to `n` bits).
    pub fn write_signed(&mut self, n: u32, v: i32) {
        self.write_bits(n, v as u32);
    }

    /// The words written; unused high bits of the last word are 0.
    pub fn finish(self) -> Vec<u32> {
        self.words
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_example_words() {
        // Spec §4.10: first key of channel 0 is wsign 0, then three 1-bit zeros, ...
        let words = [0x071C_8140, 0x01C7_1050];
        let mut r = BitReader::new(&words);
        assert_eq!(r.read_bits(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(6), Some(10));
        assert_eq!(r.read_signed(1), Some(0));
        // channel 1: wsign, x, y, z(14)
        assert_eq!(r.read_bits(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(1), Some(0));
        assert_eq!(r.read_signed(14), Some(3641));
    }

    #[test]
    fn straddle_and_widths() {
        let mut w = BitWriter::new();
        w.write_bits(30, 0x2AAA_AAAA);
        w.write_bits(5, 0b10011);
        w.write_bits(32, 0xDEAD_BEEF);
        w.write_bits(0, 0xFFFF);
        w.write_signed(1, -1);
        let words = w.finish();
        assert_eq!(words.len(), 3);
        let mut r = BitReader::new(&words);
        assert_eq!(r.read_bits(30), Some(0x2AAA_AAAA));
        assert_eq!(r.read_bits(5), Some(0b10011));
        assert_eq!(r.read_bits(32), Some(0xDEAD_BEEF));
        assert_eq!(r.read_bits(0), Some(0));
        assert_eq!(r.read_signed(1), Some(-1));
        assert_eq!(r.bits_left(), 96 - 68);
        assert_eq!(r.read_bits(29), None);
        assert_eq!(r.read_bits(33), None);
    }

    #[test]
    fn widths_of_values() {
        assert_eq!(signed_width(0), 0);
        assert_eq!(signed_width(-1), 1);
        assert_eq!(signed_width(1), 2);
        assert_eq!(signed_width(-2), 2);
        assert_eq!(signed_width(2), 3);
        assert_eq!(signed_width(32767), 16);
        assert_eq!(signed_width(-32768), 16);
        assert_eq!(signed_width(i32::MIN), 32);
        assert_eq!(signed_width(i32::MAX), 32);
    }
}
