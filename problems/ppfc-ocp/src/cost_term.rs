//! The named terms of the stage cost (4).

use mpc_core::TermSelection;

/// One term of the stage cost (4), summed over the horizon in the cost (3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CostTerm {
    /// k_d d²_k̂ of (12), with d from (11): the distance to the plane Π_k̂.
    PlaneDistance,
    /// −k_a (nᵀ n_{d,t})² of (12): the alignment of the tool axis with the interpolated normal (7).
    Alignment,
    /// k_v (e_k̂ᵀ ṗ − ṗ_d)² of (13): the tangential speed.
    TangentialVelocity,
    /// k_u ‖u_i‖² of (4).
    Input,
    /// k_du ‖u_i − u_{i−1}‖² of (4).
    InputRate,
    /// k_q̇ ‖q̇_i‖² of (4).
    JointVelocity,
}

impl CostTerm {
    /// Every term, in the order [`mpc_core::CostTerms`] indexes them.
    pub const ALL: [CostTerm; 6] = [
        CostTerm::PlaneDistance,
        CostTerm::Alignment,
        CostTerm::TangentialVelocity,
        CostTerm::Input,
        CostTerm::InputRate,
        CostTerm::JointVelocity,
    ];

    /// The term's name with its equation number.
    pub fn name(self) -> &'static str {
        match self {
            CostTerm::PlaneDistance => "plane distance k_d d² (11)-(12)",
            CostTerm::Alignment => "alignment -k_a (n·n_d,t)² (12)",
            CostTerm::TangentialVelocity => "tangential velocity k_v (e·ṗ - ṗ_d)² (13)",
            CostTerm::Input => "input k_u ‖u‖² (4)",
            CostTerm::InputRate => "input rate k_du ‖u_i - u_i-1‖² (4)",
            CostTerm::JointVelocity => "joint velocity k_q̇ ‖q̇‖² (4)",
        }
    }

    /// The bit of this term in a [`TermMask`].
    pub fn bit(self) -> TermMask {
        TermMask(1 << self as u8)
    }
}

/// A set of [`CostTerm`]s to evaluate; combine terms with `|`.
///
/// ```
/// use ppfc_ocp::{CostTerm, TermMask};
///
/// let geometric = CostTerm::PlaneDistance.bit() | CostTerm::Alignment.bit();
/// assert!(geometric.contains(CostTerm::Alignment) && !geometric.contains(CostTerm::Input));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TermMask(u8);

impl std::ops::BitOr for TermMask {
    type Output = TermMask;

    fn bitor(self, other: TermMask) -> TermMask {
        TermMask(self.0 | other.0)
    }
}

impl From<TermSelection> for TermMask {
    /// The terms whose [`CostTerm::ALL`] indices are selected (other indices are ignored).
    fn from(selection: TermSelection) -> Self {
        TermMask((selection.bits() & u64::from(TermMask::ALL.0)) as u8)
    }
}

impl TermMask {
    /// Every term: the full cost (3).
    pub const ALL: TermMask = TermMask(0b11_1111);

    /// Whether `term` is in the set.
    #[inline]
    pub fn contains(self, term: CostTerm) -> bool {
        self.0 & term.bit().0 != 0
    }

    /// Whether any of the geometric terms (which need the forward kinematics) is in the set.
    #[inline]
    pub fn needs_kinematics(self) -> bool {
        self.contains(CostTerm::PlaneDistance)
            || self.contains(CostTerm::Alignment)
            || self.contains(CostTerm::TangentialVelocity)
    }
}
