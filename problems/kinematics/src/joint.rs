//! The kinds of movable joint a [`Chain`](crate::Chain) is made of.

/// The kind of one movable joint of a chain (fixed URDF joints are folded into
/// the constant transforms and have no kind).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis with position limits; coordinate in rad.
    Revolute,
    /// Rotation about the joint axis without position limits; coordinate in rad.
    Continuous,
    /// Translation along the joint axis; coordinate in m.
    Prismatic,
}

impl JointKind {
    /// Whether the joint rotates (revolute or continuous) rather than translates.
    pub fn is_rotational(self) -> bool {
        matches!(self, Self::Revolute | Self::Continuous)
    }

    /// Whether the joint has position limits (every kind but continuous).
    pub fn has_position_limits(self) -> bool {
        !matches!(self, Self::Continuous)
    }
}
