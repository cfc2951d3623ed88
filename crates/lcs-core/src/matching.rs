//! Match sets over conditions stored as struct-of-arrays rows: row `i` owns words
//! `i*W .. (i+1)*W` of the `care` and `value` columns (W = `words_for(condition_len)`).
//! Both populations of lcs-core, the strength-based [`crate::ClassifierStore`] and the XCS
//! population ([`crate::xcs::Population`]), keep their conditions this way and find their match
//! sets here: a scan (one word per row: 64 rows per branch-free pass), for conditions of at
//! most [`INDEX_MAX_LEN`] positions a [`MatchIndex`], and for populations of (mostly) fully
//! specific conditions an [`ExactIndex`].

use crate::condition::{self, low_mask};

/// Conditions of at most this many positions get a [`MatchIndex`] (2^len bit sets).
pub const INDEX_MAX_LEN: usize = 8;

/// Per possible message m (conditions of ≤ [`INDEX_MAX_LEN`] positions), the bit set of the rows
/// whose condition matches m. Conditions change only at discovery events (GA, covering, ...),
/// which update the row's bits (2^len tests); every cycle then reads M from one bit set. A cache
/// derived from the conditions: never serialized, and never makes two populations unequal.
#[derive(Debug, Clone, Default)]
pub(crate) struct MatchIndex {
    /// Rows indexed; the owner uses the index only while this equals its number of rows.
    pub(crate) rows: usize,
    /// Words per message, ≥ ceil(rows / 64).
    pub(crate) blocks: usize,
    /// `bits[m * blocks + b]` bit k: row 64·b + k matches message m.
    bits: Vec<u64>,
}

impl PartialEq for MatchIndex {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl MatchIndex {
    /// Whether the index is built for exactly `rows` rows.
    #[inline]
    pub(crate) fn covers(&self, rows: usize) -> bool {
        self.rows == rows && self.blocks * 64 >= rows
    }

    /// (Re)build for the single-word conditions `care`/`value` of `len` positions, with room
    /// for `blocks` · 64 rows.
    pub(crate) fn rebuild(&mut self, len: usize, care: &[u64], value: &[u64], blocks: usize) {
        debug_assert!(len <= INDEX_MAX_LEN && blocks * 64 >= care.len());
        self.rows = care.len();
        self.blocks = blocks;
        self.bits.clear();
        self.bits.resize(blocks << len, 0);
        for (i, (&c, &v)) in care.iter().zip(value).enumerate() {
            self.set_row(i, c, v);
        }
    }

    /// Set row `i`'s bit in the bit set of each message the condition (care, value) matches,
    /// clear it in the others.
    pub(crate) fn set_row(&mut self, i: usize, care: u64, value: u64) {
        let (blocks, b, bit) = (self.blocks, i / 64, 1u64 << (i % 64));
        for (m, word) in self.bits.iter_mut().skip(b).step_by(blocks).enumerate() {
            if (m as u64 ^ value) & care == 0 {
                *word |= bit;
            } else {
                *word &= !bit;
            }
        }
    }

    /// Clear row `i`'s bit everywhere (a row that no longer exists).
    pub(crate) fn clear_row(&mut self, i: usize) {
        let (blocks, b, bit) = (self.blocks, i / 64, 1u64 << (i % 64));
        for word in self.bits.iter_mut().skip(b).step_by(blocks) {
            *word &= !bit;
        }
    }

    /// The rows matching the (masked) message `m`, ascending, appended to `out`.
    #[inline]
    fn match_into(&self, m: usize, out: &mut Vec<u32>) {
        let blocks = self.blocks;
        for (b, &bits) in self.bits[m * blocks..(m + 1) * blocks].iter().enumerate() {
            push_set_bits(bits, 64 * b as u32, out);
        }
    }
}

/// The rows of (`care`, `value`) (`rows` rows of `words` words, conditions of `len` positions)
/// that match `message`, in ascending order, into `out` (cleared first). `index` is used when given
/// (the caller checks it is current), else `exact` when given (the caller checks it is current
/// and [`ExactIndex::worth_it`]), else the scan: the three give the same rows in the same order.
/// No allocation once `out` has capacity for every row.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn match_into(
    len: usize,
    words: usize,
    rows: usize,
    care: &[u64],
    value: &[u64],
    index: Option<&MatchIndex>,
    exact: Option<&ExactIndex>,
    message: &[u64],
    out: &mut Vec<u32>,
) {
    assert_eq!(
        message.len(),
        words,
        "message has {} words, conditions of {} positions need {}",
        message.len(),
        len,
        words
    );
    out.clear();
    out.reserve(rows);
    if let Some(index) = index {
        index.match_into((message[0] & low_mask(len)) as usize, out);
    } else if let Some(exact) = exact {
        exact.match_into(len, words, care, value, message, out);
    } else if words == 1 {
        match_single_word(care, value, message[0], out);
    } else {
        match_multi_word(words, care, value, message, out);
    }
}

/// Conditions of more than 64 positions: every row tested word by word (kept out of line: inlined
/// into the callers, its loop ran 20-40% slower at 256 positions).
#[inline(never)]
fn match_multi_word(
    words: usize,
    care: &[u64],
    value: &[u64],
    message: &[u64],
    out: &mut Vec<u32>,
) {
    for (i, (c, v)) in care
        .chunks_exact(words)
        .zip(value.chunks_exact(words))
        .enumerate()
    {
        if condition::matches(c, v, message) {
            out.push(i as u32);
        }
    }
}

/// Fast path for conditions of <= 64 positions: a branch-free match bit per classifier, 64 at a
/// time, then only the set bits are visited (match sets are usually small). Compiled twice, for
/// the baseline target and for AVX2, chosen once at run time (`multiversion`): where the CPU has
/// AVX2, pass 1 runs four rows per instruction instead of two; the same code, the same rows.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn match_single_word(care: &[u64], value: &[u64], m: u64, out: &mut Vec<u32>) {
    const LANES: usize = 64;
    let mut base = 0u32;
    let mut care_chunks = care.chunks_exact(LANES);
    let mut value_chunks = value.chunks_exact(LANES);
    for (c, v) in (&mut care_chunks).zip(&mut value_chunks) {
        // Pass 1, vectorisable with plain SSE2 u64 ops: does any row of this block match?
        // x == 0  <=>  (x | -x) has its top bit clear.
        let any = c.iter().zip(v).fold(0u64, |acc, (&c, &v)| {
            let x = (m ^ v) & c;
            acc | !(x | x.wrapping_neg())
        }) >> 63;
        if any != 0 {
            let mut bits = 0u64;
            for k in 0..LANES {
                bits |= u64::from((m ^ v[k]) & c[k] == 0) << k;
            }
            push_set_bits(bits, base, out);
        }
        base += LANES as u32;
    }
    let mut bits = 0u64;
    for (k, (&c, &v)) in care_chunks
        .remainder()
        .iter()
        .zip(value_chunks.remainder())
        .enumerate()
    {
        bits |= u64::from((m ^ v) & c == 0) << k;
    }
    push_set_bits(bits, base, out);
}

#[inline]
fn push_set_bits(mut bits: u64, base: u32, out: &mut Vec<u32>) {
    while bits != 0 {
        out.push(base + bits.trailing_zeros());
        bits &= bits - 1;
    }
}

/// No row (end of a chain, a row that is not in the general list).
const NONE: u32 = u32::MAX;

/// Exact-match index beside the scan: fully specific conditions (no #) are hashed by their
/// value, so the match set of such rows is one bucket's chain; the rows with a # are kept in a
/// list that is scanned. Populations grown by covering with p_general 0 and no GA (the robot's
/// L1-L3 in the `xcs` and `strength` presets) are entirely fully specific: a few thousand rows
/// then cost a hash and a chain of ~|M| rows instead of a pass over all of them. A cache
/// derived from the conditions, like [`MatchIndex`]: never serialized, never makes two
/// populations unequal; the owner uses it while `rows` equals its number of rows.
#[derive(Debug, Clone, Default)]
pub(crate) struct ExactIndex {
    pub(crate) rows: usize,
    /// `head[h]`: the lowest row of bucket h; chains hold ascending rows, so the match set of
    /// a population without # rows comes out in row order with no sort.
    head: Vec<u32>,
    /// `next[row]`: the next (higher) row in the row's bucket.
    next: Vec<u32>,
    /// Rows with at least one # (any order) and each row's place there (or NONE).
    general: Vec<u32>,
    general_at: Vec<u32>,
}

impl PartialEq for ExactIndex {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Fully specific: every position of the condition is specified.
#[inline]
fn fully_specific(len: usize, care: &[u64]) -> bool {
    care.iter()
        .enumerate()
        .all(|(k, &c)| c == condition::word_mask(len, k))
}

/// Bucket of the (masked) words `value` (a multiply-xorshift mix; any fixed function does,
/// since a bucket's rows are tested in full).
#[inline]
fn bucket(len: usize, value: &[u64], mask: usize) -> usize {
    let mut h = 0u64;
    for (k, &v) in value.iter().enumerate() {
        h = (h ^ (v & condition::word_mask(len, k))).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        h ^= h >> 29;
    }
    (h.wrapping_mul(0xBF58_476D_1CE4_E5B9) >> 32) as usize & mask
}

impl ExactIndex {
    /// Whether the index is built for exactly `rows` rows.
    #[inline]
    pub(crate) fn covers(&self, rows: usize) -> bool {
        self.rows == rows && !self.head.is_empty()
    }

    /// Whether matching through the index beats the scan: few rows with #.
    #[inline]
    pub(crate) fn worth_it(&self, rows: usize) -> bool {
        self.covers(rows) && self.general.len() * 8 < rows
    }

    /// (Re)build from the conditions (`words` words a row), with buckets for twice the rows
    /// or `capacity`, whichever is more.
    pub(crate) fn rebuild(
        &mut self,
        len: usize,
        words: usize,
        care: &[u64],
        value: &[u64],
        capacity: usize,
    ) {
        let rows = care.len() / words;
        let buckets = (2 * rows.max(capacity).max(32)).next_power_of_two();
        self.head.clear();
        self.head.resize(buckets, NONE);
        self.next.clear();
        self.general.clear();
        self.general_at.clear();
        self.rows = 0;
        for _ in 0..rows {
            self.append(len, words, care, value);
        }
    }

    /// Build the index for the owner's `care.len() / words` rows unless it covers them (first
    /// step, after deserialization): the one place both owners rebuild from.
    pub(crate) fn ensure_covers(
        &mut self,
        len: usize,
        words: usize,
        care: &[u64],
        value: &[u64],
        capacity: usize,
    ) {
        if !self.covers(care.len() / words) {
            self.rebuild(len, words, care, value, capacity);
        }
    }

    /// Link row `rows` (present in `care` / `value`) as a new last row.
    fn append(&mut self, len: usize, words: usize, care: &[u64], value: &[u64]) {
        let i = self.rows;
        self.rows += 1;
        self.next.push(NONE);
        self.general_at.push(NONE);
        self.link(
            len,
            i,
            &care[i * words..(i + 1) * words],
            &value[i * words..(i + 1) * words],
        );
    }

    /// Append row `rows` (the owner pushed it); rebuilds when the buckets would fill beyond
    /// half.
    pub(crate) fn push(&mut self, len: usize, words: usize, care: &[u64], value: &[u64]) {
        let i = self.rows;
        if 2 * (i + 1) > self.head.len() {
            self.rebuild(len, words, care, value, 2 * (i + 1));
            return;
        }
        self.append(len, words, care, value);
    }

    /// Put row `i` (not linked) into its chain, in row order, or into the general list.
    pub(crate) fn link(&mut self, len: usize, i: usize, care: &[u64], value: &[u64]) {
        let r = i as u32;
        if !fully_specific(len, care) {
            self.general_at[i] = self.general.len() as u32;
            self.general.push(r);
            return;
        }
        let b = bucket(len, value, self.head.len() - 1);
        let mut at = self.head[b];
        if at == NONE || at > r {
            self.next[i] = at;
            self.head[b] = r;
            return;
        }
        while self.next[at as usize] != NONE && self.next[at as usize] < r {
            at = self.next[at as usize];
        }
        self.next[i] = self.next[at as usize];
        self.next[at as usize] = r;
    }

    /// Take row `i` (condition `care`, `value`, as linked) out of its chain or the list.
    pub(crate) fn unlink(&mut self, len: usize, i: usize, care: &[u64], value: &[u64]) {
        let r = i as u32;
        let g = self.general_at[i];
        if g != NONE {
            let last = self.general.pop().expect("row i is listed");
            if last != r {
                self.general[g as usize] = last;
                self.general_at[last as usize] = g;
            }
            self.general_at[i] = NONE;
            return;
        }
        let b = bucket(len, value, self.head.len() - 1);
        debug_assert!(fully_specific(len, care));
        if self.head[b] == r {
            self.head[b] = self.next[i];
        } else {
            let mut at = self.head[b];
            while self.next[at as usize] != r {
                at = self.next[at as usize];
            }
            self.next[at as usize] = self.next[i];
        }
        self.next[i] = NONE;
    }

    /// Forget the last row (the owner removed it; it is unlinked already).
    pub(crate) fn pop(&mut self) {
        self.rows -= 1;
        self.next.pop();
        self.general_at.pop();
    }

    /// The rows matching `message`, ascending, into `out` (cleared by the caller).
    #[inline]
    fn match_into(
        &self,
        len: usize,
        words: usize,
        care: &[u64],
        value: &[u64],
        message: &[u64],
        out: &mut Vec<u32>,
    ) {
        let row = |i: usize| {
            (
                &care[i * words..(i + 1) * words],
                &value[i * words..(i + 1) * words],
            )
        };
        let mut at = self.head[bucket(len, message, self.head.len() - 1)];
        if words == 1 {
            // One word: the test without slices (the chain is the hot loop of a step).
            let m = message[0];
            while at != NONE {
                let i = at as usize;
                if (m ^ value[i]) & care[i] == 0 {
                    out.push(at);
                }
                at = self.next[i];
            }
        }
        while at != NONE {
            let (c, v) = row(at as usize);
            if condition::matches(c, v, message) {
                out.push(at);
            }
            at = self.next[at as usize];
        }
        let specific = out.len();
        for &g in &self.general {
            let (c, v) = row(g as usize);
            if condition::matches(c, v, message) {
                out.push(g);
            }
        }
        if out.len() > specific {
            out.sort_unstable();
        }
    }
}
