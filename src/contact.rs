//! A [`Contact`]: one end effector on one hold. It stands below both the force program
//! ([`crate::statics`]) and the stance ([`crate::stance`]), which each hold a list of them.

use crate::holds::HoldId;
use crate::model::EndEffectorId;

/// One contact: an end effector of the model on a hold of the hold set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Contact {
    /// The end effector.
    pub end_effector: EndEffectorId,
    /// The hold.
    pub hold: HoldId,
}
