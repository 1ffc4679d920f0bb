//! A [`Contact`]: one end effector on one hold. It stands below both the force program
//! ([`crate::statics`]) and the stance ([`crate::stance`]), which each hold a list of them.

/// One contact: an end effector of the model on a hold of the hold set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Contact {
    /// Index into [`Model::end_effectors`](crate::Model::end_effectors).
    pub end_effector: usize,
    /// Index into [`HoldSet::holds`](crate::HoldSet::holds).
    pub hold: usize,
}
