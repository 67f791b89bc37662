//! Integer spans, and the least width of any path through a row of tubes.

/// An integer interval, inclusive.
pub(crate) type Span = (i64, i64);

/// Sorted, merged.
pub(crate) fn normalise(mut spans: Vec<Span>) -> Vec<Span> {
    spans.sort_unstable();
    let mut out: Vec<Span> = Vec::with_capacity(spans.len());
    for s in spans {
        match out.last_mut() {
            Some(last) if s.0 <= last.1 + 1 => last.1 = last.1.max(s.1),
            _ => out.push(s),
        }
    }
    out
}

/// Whether some integer path runs through every tube with deltas in [lo, hi] (mod 2¹⁶, as the
/// engine's accumulators wrap).
pub(crate) fn path_exists(tubes: &[Vec<Span>], lo: i64, hi: i64) -> bool {
    let mut reach = tubes[0].clone();
    for tube in &tubes[1..] {
        let mut next = Vec::new();
        for &(a, b) in &reach {
            for shift in [-65536, 0, 65536] {
                next.push((a + lo + shift, b + hi + shift));
            }
        }
        let next = normalise(next);
        let mut kept = Vec::new();
        for &(a, b) in &next {
            for &(c, d) in tube {
                let (s, e) = (a.max(c), b.min(d));
                if s <= e {
                    kept.push((s, e));
                }
            }
        }
        reach = normalise(kept);
        if reach.is_empty() {
            return false;
        }
    }
    true
}

/// The least two's-complement width (0..=16) of a path through the tubes; None if no width
/// works (an empty tube).
pub(crate) fn least_width(tubes: &[Vec<Span>]) -> Option<u32> {
    if tubes.iter().any(|t| t.is_empty()) {
        return None;
    }
    let fits = |w: u32| {
        let (lo, hi) = if w == 0 {
            (0, 0)
        } else {
            (-(1i64 << (w - 1)), (1i64 << (w - 1)) - 1)
        };
        path_exists(tubes, lo, hi)
    };
    // A wider range admits every path a narrower one does, so bisect.
    let (mut lo, mut hi) = (0u32, 16u32);
    if !fits(hi) {
        return None;
    }
    while lo < hi {
        let mid = (lo + hi) / 2;
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(lo)
}
