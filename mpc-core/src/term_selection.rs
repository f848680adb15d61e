//! A set of a problem's named cost terms, by index, for evaluating several in one pass.

use std::ops::BitOr;

/// A set of cost-term indices (those of [`crate::CostTerms`]), at most [`TermSelection::MAX_TERMS`].
///
/// ```
/// use mpc_core::TermSelection;
///
/// let both = TermSelection::single(0) | TermSelection::single(2);
/// assert!(both.contains(0) && !both.contains(1) && both.contains(2));
/// assert_eq!(both.iter().collect::<Vec<_>>(), [0, 2]);
/// assert_eq!(TermSelection::all(3).iter().count(), 3);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct TermSelection(u64);

impl TermSelection {
    /// The most terms a selection can name: term indices are below 64.
    pub const MAX_TERMS: usize = 64;

    /// No term.
    pub const NONE: TermSelection = TermSelection(0);

    /// Term `term` alone (an index of [`TermSelection::MAX_TERMS`] or more selects nothing).
    pub fn single(term: usize) -> Self {
        if term < Self::MAX_TERMS {
            Self(1 << term)
        } else {
            Self::NONE
        }
    }

    /// Terms `0..count` (capped at [`TermSelection::MAX_TERMS`]).
    pub fn all(count: usize) -> Self {
        if count >= Self::MAX_TERMS {
            Self(u64::MAX)
        } else {
            Self((1u64 << count) - 1)
        }
    }

    /// The selection as a bit set: bit `t` is term `t`.
    pub fn bits(self) -> u64 {
        self.0
    }

    /// Whether term `term` is selected.
    pub fn contains(self, term: usize) -> bool {
        term < Self::MAX_TERMS && self.0 & (1 << term) != 0
    }

    /// The selected term indices, in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..Self::MAX_TERMS).filter(move |t| self.contains(*t))
    }
}

impl BitOr for TermSelection {
    type Output = TermSelection;

    fn bitor(self, other: TermSelection) -> TermSelection {
        TermSelection(self.0 | other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_indices_select_nothing() {
        assert_eq!(TermSelection::single(64), TermSelection::NONE);
        assert_eq!(TermSelection::single(usize::MAX), TermSelection::NONE);
        assert!(!TermSelection::all(64).contains(64));
        assert_eq!(TermSelection::all(64).iter().count(), 64);
        assert_eq!(TermSelection::all(0), TermSelection::NONE);
    }
}
