//! How the resolves of linked-list and precalc OIT sort a pixel's fragments.
//!
//! Every sort keeps exactly the nearest [`crate::oit::linked_list::MAX_SORTED`] fragments of a
//! pixel under one total order on their keys (depth and coverage, then the packed colour), so
//! every sort gives a bit-identical image; they differ only in speed against depth complexity.
//! The shared WGSL (key order, composite) is `oit/sort.wgsl`; each method adds one part,
//! composed by [`crate::shader`](crate::shaders).
//!
//! # Implementation details
//! - [`SortMethod::Insertion`] (`oit/sort_insertion.wgsl`): insertion into the sorted array; a
//!   full array evicts its farthest key. About `k/2` moves per accepted fragment when `k` are
//!   kept.
//! - [`SortMethod::BlockMerge`] (`oit/sort_block.wgsl`): after Knowles, Leach and Zambetta's
//!   register-block sort for deep OIT lists (The Visual Computer, 2014). The first 16 fragments
//!   are insertion-sorted; after that, fragments gather in a block of 8 keys, indexed
//!   only by constants so it can live in registers; a full block (and the last, partial one) is
//!   sorted by an optimal 19-comparator network and merged backwards into the kept array,
//!   dropping whatever lands past the limit. About `k/8` moves per fragment. On a CPU
//!   rasterizer (lavapipe) it pays off from about 32 fragments per pixel and is slower below
//!   (`docs/linked-list-oit.md`, "Sorting deep lists").

/// The sort a resolve uses for each pixel's fragments (see the module docs). All give the same
/// image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SortMethod {
    /// Insertion sort into the kept array: cheapest for short lists.
    #[default]
    Insertion,
    /// Blocks of 8 fragments sorted by a sorting network, then merged into the kept array:
    /// faster for deep pixels.
    BlockMerge,
}

impl SortMethod {
    /// Every sort, in the order the command line lists them.
    pub const ALL: &'static [SortMethod] = &[SortMethod::Insertion, SortMethod::BlockMerge];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            SortMethod::Insertion => "insertion",
            SortMethod::BlockMerge => "block-merge",
        }
    }

    /// The value of the `SORT` variant of the resolve programs that use this sort (the part
    /// `oit/sort_<variant>.wgsl`).
    pub fn variant(self) -> &'static str {
        match self {
            SortMethod::Insertion => "insertion",
            SortMethod::BlockMerge => "block_merge",
        }
    }

    /// The sort with command-line name `name`, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|s| s.name() == name)
    }
}

impl std::fmt::Display for SortMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for &s in SortMethod::ALL {
            assert_eq!(SortMethod::from_name(s.name()), Some(s));
        }
        assert_eq!(SortMethod::from_name("bubble"), None);
        assert_eq!(SortMethod::default(), SortMethod::Insertion);
    }
}
