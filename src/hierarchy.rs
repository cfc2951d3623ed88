//! The five slots of the three-level hierarchy (DESIGN B0, B4) and the suppression routing of the
//! final move (DESIGN B5).
//!
//! Level 1: L1 (chase / approach), L2 (avoid), L3 (escape) read the sensor messages.
//! Level 2: C1 chooses between L1's and L2's move.
//! Level 3: C2 chooses between C1's choice and L3's move.
//! What each slot reads is the task's ([`crate::task`]).

use serde::{Deserialize, Serialize};

/// One of the five classifier systems, in the top-level step order of DESIGN B0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LcsId {
    L1,
    L2,
    L3,
    C1,
    C2,
}

impl LcsId {
    /// All five, in step order (L1, L2, L3, C1, C2).
    pub const ALL: [LcsId; 5] = [LcsId::L1, LcsId::L2, LcsId::L3, LcsId::C1, LcsId::C2];

    /// Position in [`LcsId::ALL`]; also the RNG stream index of this LCS.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name as used in config paths and by the Python layer (`l1` ... `c2`).
    pub const fn name(self) -> &'static str {
        match self {
            LcsId::L1 => "l1",
            LcsId::L2 => "l2",
            LcsId::L3 => "l3",
            LcsId::C1 => "c1",
            LcsId::C2 => "c2",
        }
    }

    /// Parse `l1` ... `c2` (case-insensitive).
    pub fn from_name(name: &str) -> Option<LcsId> {
        LcsId::ALL
            .into_iter()
            .find(|id| id.name().eq_ignore_ascii_case(name))
    }

    /// True for the coordinators C1 and C2.
    pub const fn is_coordinator(self) -> bool {
        matches!(self, LcsId::C1 | LcsId::C2)
    }
}

impl std::fmt::Display for LcsId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `get` / `get_mut` by [`LcsId`] on a struct with one field per slot, `l1` .. `c2`.
macro_rules! slot_fields {
    ($owner:ty, $item:ty) => {
        impl $owner {
            pub fn get(&self, id: $crate::hierarchy::LcsId) -> &$item {
                use $crate::hierarchy::LcsId;
                match id {
                    LcsId::L1 => &self.l1,
                    LcsId::L2 => &self.l2,
                    LcsId::L3 => &self.l3,
                    LcsId::C1 => &self.c1,
                    LcsId::C2 => &self.c2,
                }
            }

            pub fn get_mut(&mut self, id: $crate::hierarchy::LcsId) -> &mut $item {
                use $crate::hierarchy::LcsId;
                match id {
                    LcsId::L1 => &mut self.l1,
                    LcsId::L2 => &mut self.l2,
                    LcsId::L3 => &mut self.l3,
                    LcsId::C1 => &mut self.c1,
                    LcsId::C2 => &mut self.c2,
                }
            }
        }
    };
}
pub(crate) use slot_fields;

/// A set of LCSs as a 5-bit mask (bit `k` = `LcsId::ALL[k]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct LcsSet(u8);

impl LcsSet {
    pub const EMPTY: LcsSet = LcsSet(0);
    pub const ALL: LcsSet = LcsSet(0b1_1111);

    pub const fn of(ids: &[LcsId]) -> LcsSet {
        let mut bits = 0u8;
        let mut i = 0;
        while i < ids.len() {
            bits |= 1 << ids[i].index();
            i += 1;
        }
        LcsSet(bits)
    }

    pub const fn contains(self, id: LcsId) -> bool {
        self.0 & (1 << id.index()) != 0
    }

    pub fn iter(self) -> impl Iterator<Item = LcsId> {
        LcsId::ALL.into_iter().filter(move |&id| self.contains(id))
    }

    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    pub const fn union(self, other: LcsSet) -> LcsSet {
        LcsSet(self.0 | other.0)
    }

    pub const fn intersection(self, other: LcsSet) -> LcsSet {
        LcsSet(self.0 & other.0)
    }
}

/// The LCS whose move is executed under suppression (DESIGN B0):
/// `dir = o3.dir if oC2 else (o2.dir if oC1 else o1.dir)`.
#[inline]
pub const fn selected(o_c1: bool, o_c2: bool) -> LcsId {
    if o_c2 {
        LcsId::L3
    } else if o_c1 {
        LcsId::L2
    } else {
        LcsId::L1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_order_is_the_step_order() {
        for (k, id) in LcsId::ALL.into_iter().enumerate() {
            assert_eq!(id.index(), k);
            assert_eq!(LcsId::from_name(id.name()), Some(id));
        }
        assert_eq!(LcsId::from_name("C2"), Some(LcsId::C2));
        assert_eq!(LcsId::from_name("l4"), None);
    }

    #[test]
    fn suppression_gives_c2_priority_over_c1() {
        assert_eq!(selected(false, false), LcsId::L1);
        assert_eq!(selected(true, false), LcsId::L2);
        assert_eq!(selected(true, true), LcsId::L3);
        assert_eq!(selected(false, true), LcsId::L3);
    }

    #[test]
    fn sets_contain_exactly_their_members() {
        let s = LcsSet::of(&[LcsId::L1, LcsId::C1]);
        assert!(s.contains(LcsId::L1) && s.contains(LcsId::C1));
        assert!(!s.contains(LcsId::L2));
        assert_eq!(s.iter().collect::<Vec<_>>(), vec![LcsId::L1, LcsId::C1]);
        assert!(LcsSet::EMPTY.is_empty());
        assert_eq!(LcsSet::ALL.iter().count(), 5);
    }
}
