//! The collapse priority queue (paper III.F, step 4: "the shrink cost is put on the stack ...
//! the higher the value of ζ, the more backward it is"): a bucket queue over compact entries,
//! cheapest first.
//!
//! Keys are the bits of non-negative `f32` costs, so integer order is numeric order. A key's
//! exponent and top six mantissa bits pick its bin: 64 bins per octave (each about 1.1% wide)
//! over 76 octaves, from 2⁻⁶⁶ (anything cheaper is one bin: nothing there is distinguishable
//! from a flat collapse) to 2¹⁰. Pushing is an append to the bin's vector; popping takes the
//! last entry of the cheapest non-empty bin (found through a bitmap), so an entry costs a few
//! instructions each way, with no sorting and no sifting through a heap of hundreds of
//! thousands. The order is cheapest first up to a bin's width, and last in, first out within
//! a bin: a collapse's freshly re-costed neighbours come out together while they are still in
//! cache. Collapse costs mostly grow as quadrics accumulate; an entry pushed below the bin
//! being popped joins that bin and comes out next.
//!
//! Stale entries stay queued and are recognised by their stamp when popped (lazy
//! invalidation, see [`super::collapse`]).

/// One queued collapse: `remove` merges into `keep` at cost `key`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// Cost as the bits of a non-negative `f32`.
    pub key: u32,
    /// The point that stays.
    pub keep: u32,
    /// The point that goes.
    pub remove: u32,
    /// Low 16 bits of both points' stamps when the entry was made.
    pub stamp: u32,
}

impl Entry {
    /// The bits of a cost, clamped to a finite non-negative `f32`.
    ///
    /// ```
    /// use bevy_walkthrough::lod::qem::heap::Entry;
    /// assert!(Entry::key_of(1.0) < Entry::key_of(2.0));
    /// assert_eq!(Entry::key_of(-3.0), 0);
    /// assert_eq!(Entry::key_of(f64::NAN), Entry::key_of(f64::INFINITY));
    /// ```
    pub fn key_of(cost: f64) -> u32 {
        Self::key_of_f32(cost as f32)
    }

    /// [`Entry::key_of`] for an `f32` cost.
    #[inline]
    pub fn key_of_f32(c: f32) -> u32 {
        if c.is_nan() {
            f32::MAX.to_bits()
        } else {
            c.clamp(0.0, f32::MAX).to_bits()
        }
    }
}

/// A min-queue of [`Entry`] by key, to within a bin's width.
///
/// ```
/// use bevy_walkthrough::lod::qem::heap::{Entry, Heap};
/// let e = |cost: f64, keep| Entry { key: Entry::key_of(cost), keep, remove: 0, stamp: 0 };
/// let mut h = Heap::default();
/// for x in [e(5.0, 0), e(1.0, 1), e(3.0, 2)] {
///     h.push(x);
/// }
/// assert_eq!(h.pop().map(|x| x.keep), Some(1));
/// h.push(e(2.0, 3));
/// h.push(e(0.5, 4)); // below everything popped so far: comes out next
/// let order: Vec<u32> = std::iter::from_fn(|| h.pop()).map(|x| x.keep).collect();
/// assert_eq!(order, vec![4, 3, 2, 0]);
/// ```
#[derive(Debug, Clone)]
pub struct Heap {
    /// Index of the bin being popped.
    current: usize,
    /// Bins, each unordered.
    bins: Vec<Vec<Entry>>,
    /// One bit per non-empty bin after the current one.
    occupied: Vec<u64>,
    /// Emptied bin vectors, kept for their capacity.
    spare: Vec<Vec<Entry>>,
    len: usize,
}

/// Bins per octave, as a power of two.
const BIN_BITS: u32 = 6;

/// Octaves covered.
const OCTAVES: usize = 76;

/// Number of bins.
const BINS: usize = OCTAVES << BIN_BITS;

/// The key of the cheapest distinguished cost, 2⁻⁶⁶.
const FLOOR: u32 = (127 - 66) << 23;

impl Default for Heap {
    fn default() -> Self {
        Self {
            current: 0,
            bins: vec![Vec::new(); BINS],
            occupied: vec![0; BINS / 64],
            spare: Vec::new(),
            len: 0,
        }
    }
}

/// The bin of a key.
fn bin(key: u32) -> usize {
    ((key.saturating_sub(FLOOR) >> (23 - BIN_BITS)) as usize).min(BINS - 1)
}

impl Heap {
    /// A heap holding `items`.
    pub fn from_vec(items: Vec<Entry>) -> Self {
        let mut h = Self::default();
        for e in items {
            h.push(e);
        }
        h
    }

    /// Number of entries (stale ones included).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the heap is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds `items` in order, as many [`Heap::push`]es would, with every bin sized once
    /// beforehand (no bin grows while a large batch, such as the seeding, goes in).
    pub fn extend_sized(&mut self, items: &[Entry]) {
        let mut count = vec![0u32; BINS];
        for e in items {
            count[bin(e.key).max(self.current)] += 1;
        }
        for (b, &n) in self.bins.iter_mut().zip(&count) {
            if n > 0 {
                b.reserve(n as usize);
            }
        }
        for &e in items {
            self.push(e);
        }
    }

    /// Adds an entry.
    #[inline]
    pub fn push(&mut self, e: Entry) {
        let b = bin(e.key).max(self.current);
        let bin = &mut self.bins[b];
        if bin.capacity() == 0
            && let Some(v) = self.spare.pop()
        {
            *bin = v;
        }
        bin.push(e);
        self.occupied[b / 64] |= 1 << (b % 64);
        self.len += 1;
    }

    /// Removes and returns a cheapest entry.
    #[inline]
    pub fn pop(&mut self) -> Option<Entry> {
        loop {
            if let Some(e) = self.bins[self.current].pop() {
                self.len -= 1;
                return Some(e);
            }
            self.occupied[self.current / 64] &= !(1 << (self.current % 64));
            let next = self.next_bin()?;
            let done = std::mem::take(&mut self.bins[self.current]);
            if done.capacity() > 0 {
                self.spare.push(done);
            }
            self.current = next;
        }
    }

    /// The first non-empty bin after the current one.
    fn next_bin(&self) -> Option<usize> {
        let from = self.current + 1;
        if from >= BINS {
            return None;
        }
        let (mut word, bit) = (from / 64, from % 64);
        let mut bits = self.occupied[word] & (!0u64 << bit);
        loop {
            if bits != 0 {
                return Some(word * 64 + bits.trailing_zeros() as usize);
            }
            word += 1;
            if word == self.occupied.len() {
                return None;
            }
            bits = self.occupied[word];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small LCG for test data.
    fn lcg(seed: u32) -> impl FnMut() -> u32 {
        let mut x = seed;
        move || {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
            x
        }
    }

    #[test]
    fn pops_cheapest_first_to_within_a_bin() {
        let mut rand = lcg(12345);
        let mut h = Heap::default();
        // (keep, bin it may come out in: its own, or the bin being popped when pushed)
        let mut model: Vec<(u32, usize)> = Vec::new();
        let mut popped_bin = 0;
        for round in 0..5000u32 {
            // Costs over many octaves, as collapse costs are.
            let cost = f64::from(rand() >> 8) * 2f64.powi((rand() % 60) as i32 - 70);
            let key = Entry::key_of(cost);
            h.push(Entry {
                key,
                keep: round,
                remove: 0,
                stamp: 0,
            });
            model.push((round, bin(key).max(popped_bin)));
            if rand().is_multiple_of(3) {
                let got = h.pop().unwrap().keep;
                let at = model.iter().position(|m| m.0 == got).unwrap();
                let min = model.iter().map(|m| m.1).min().unwrap();
                assert_eq!(model[at].1, min, "round {round}");
                popped_bin = min;
                model.swap_remove(at);
            }
        }
        while let Some(e) = h.pop() {
            let at = model.iter().position(|m| m.0 == e.keep).unwrap();
            assert_eq!(model[at].1, model.iter().map(|m| m.1).min().unwrap());
            model.swap_remove(at);
        }
        assert!(h.is_empty() && model.is_empty());
    }

    #[test]
    fn bins_are_about_one_percent_wide() {
        let b = |c: f64| bin(Entry::key_of(c));
        assert_eq!(b(1.0), b(1.01));
        assert!(b(1.0) < b(1.02));
        assert_eq!(b(1e-30), 0, "2⁻⁶⁶ and below share the first bin");
        assert!(b(1e-19) > 0);
        assert_eq!(b(f64::INFINITY), BINS - 1);
    }

    #[test]
    fn keys_below_the_last_pop_come_out_next() {
        let e = |cost: f64, keep| Entry {
            key: Entry::key_of(cost),
            keep,
            remove: 0,
            stamp: 0,
        };
        let mut h = Heap::from_vec(vec![e(10.0, 0), e(20.0, 1)]);
        assert_eq!(h.pop().unwrap().keep, 0);
        h.push(e(3.0, 2));
        assert_eq!(h.pop().unwrap().keep, 2, "cheaper than anything left");
        assert_eq!(h.pop().unwrap().keep, 1);
        assert_eq!(h.pop(), None);
        assert_eq!(h.len(), 0);
    }
}
