//! [`Data`]: every buffer the algorithms write, allocated once by [`Data::new`] from a
//! [`Model`] (Pinocchio's Model/Data split). One model can serve many threads, each with its
//! own `Data`; no algorithm allocates after `Data::new`.

use nalgebra::{DMatrix, DVector};

use crate::error::{Error, Result};
use crate::math::{Force, Inertia, Iso3, Motion, Vec3};
use crate::model::{CoordinateTree, EndEffectorId, Model};

/// Results and scratch of the kinematics and dynamics algorithms for one [`Model`].
///
/// Each field says which algorithm fills it; all quantities are in world axes and SI units.
#[derive(Clone, Debug)]
pub struct Data {
    /// `world_from_base` of the last [`forward_kinematics`](crate::forward_kinematics).
    pub world_from_base: Iso3,
    /// `world_from_body` per body (forward kinematics).
    pub world_from_body: Vec<Iso3>,
    /// Position of every 1-DoF joint, mimics included (rad or m; forward kinematics).
    pub joint_position: Vec<f64>,
    /// Each joint's unit axis in world axes (forward kinematics).
    pub joint_axis: Vec<Vec3>,
    /// Each joint's motion subspace as a world spatial vector (forward kinematics).
    pub joint_motion: Vec<Motion>,
    /// World position of each end effector's contact point (m; contact kinematics).
    pub contact_positions: Vec<Vec3>,
    /// Each end effector's contact point in its body's frame (m; contact kinematics): its
    /// fixed point, or the support point of its collision geometry toward its hold.
    pub contact_points: Vec<Vec3>,
    /// The unit normal of the hold each end effector is on (world; `None`: not on a hold, or
    /// not known), set by [`Data::set_contact_normals`]: what the support point is taken
    /// toward.
    pub contact_normals: Vec<Option<Vec3>>,
    /// Per end effector, the 3 × nv translational Jacobian `ṗ = J·v` (contact kinematics).
    pub contact_jacobians: Vec<DMatrix<f64>>,
    /// Whole-body centre of mass (m; [`center_of_mass`](crate::center_of_mass)).
    pub com: Vec3,
    /// 3 × nv Jacobian of the centre of mass ([`com_jacobian`](crate::com_jacobian)).
    pub com_jacobian: DMatrix<f64>,
    /// Generalized gravity `g = ∂V/∂q`, length nv ([`gravity`](crate::gravity)).
    pub gravity: DVector<f64>,
    /// Joint-space mass matrix, nv × nv ([`mass_matrix`](crate::mass_matrix)).
    pub mass_matrix: DMatrix<f64>,
    /// Bias forces `h(q, v)` (Coriolis, centrifugal, gravity), length nv
    /// ([`bias_forces`](crate::bias_forces)).
    pub bias: DVector<f64>,
    /// Generalized forces of the last [`rnea`](crate::rnea) call, length nv.
    pub tau: DVector<f64>,
    /// Mass of each body's subtree (kg; centre of mass).
    pub subtree_mass: Vec<f64>,
    /// First moment `Σ m·c` of each body's subtree (kg·m, world; centre of mass).
    pub subtree_moment: Vec<Vec3>,
    /// World spatial inertia of each body (dynamics).
    pub body_inertia: Vec<Inertia>,
    /// Composite (subtree) spatial inertia of each body (mass matrix).
    pub composite: Vec<Inertia>,
    /// Spatial velocity of each body (RNEA).
    pub velocity: Vec<Motion>,
    /// Spatial acceleration of each body (RNEA).
    pub acceleration: Vec<Motion>,
    /// Spatial force transmitted by each body's joint (RNEA).
    pub force: Vec<Force>,
    /// The factor `L` of `M = Lᵀ·D·L` (unit lower triangular;
    /// [`mass_matrix_factor`](crate::dynamics::mass_matrix_factor)) stored along the tree:
    /// row `i`'s entries below the diagonal at [`mass_tree`](Self::mass_tree)`.range(i)`, in
    /// the order of `mass_tree.ancestors(i)` (the only ones that can be nonzero).
    pub mass_factor: Vec<f64>,
    /// `D` of `M = Lᵀ·D·L` (nv).
    pub mass_pivots: Vec<f64>,
    /// The coordinate tree whose branches make `M`, and its factor, sparse
    /// ([`Model::coordinate_tree`]), set by [`Data::new`].
    pub mass_tree: CoordinateTree,
    /// The model's joints as flat tables for the dynamics' inner loops, set by [`Data::new`].
    pub(crate) joints: JointTable,
    /// Whether the poses, axes and motions are those of the last forward kinematics, at
    /// `world_from_base` and `joint_position` (for the kinematics that place only what moved).
    pub(crate) kinematics_current: bool,
    /// Scratch of those kinematics: which bodies moved (one per body).
    pub(crate) moved_bodies: Vec<bool>,
}

/// Per joint, what the dynamics' loops read of the model's tree, looked up once at
/// [`Data::new`]: its body and that body's parent (indices; the base is body 0), its column
/// in the velocity coordinates (`model.joint_offset()` included) and multiplier (a mimic
/// joint's), and its ancestor-or-self joints (itself first, then toward the base) with theirs.
#[derive(Clone, Debug, Default)]
pub(crate) struct JointTable {
    pub(crate) body: Vec<usize>,
    pub(crate) parent: Vec<usize>,
    pub(crate) column: Vec<usize>,
    pub(crate) multiplier: Vec<f64>,
    /// Joint `j`'s chain is `chain[chain_start[j]..chain_start[j + 1]]`.
    pub(crate) chain_start: Vec<usize>,
    /// (joint, column, multiplier) of each ancestor-or-self joint.
    pub(crate) chain: Vec<(usize, usize, f64)>,
}

impl JointTable {
    fn new(model: &Model) -> JointTable {
        let off = model.joint_offset();
        let mut t = JointTable::default();
        t.chain_start.push(0);
        for j in &model.joints {
            let b = j.body.idx();
            t.body.push(b);
            t.parent
                .push(model.bodies[b].parent.map(|p| p.idx()).unwrap_or(0));
            t.column.push(off + j.coordinate.index());
            t.multiplier.push(j.coordinate.multiplier());
            let mut k = Some(j.body);
            while let Some(kb) = k {
                let Some(jk) = model.bodies[kb.idx()].joint else {
                    break;
                };
                let c = &model.joints[jk.idx()].coordinate;
                t.chain.push((jk.idx(), off + c.index(), c.multiplier()));
                k = model.bodies[kb.idx()].parent;
            }
            t.chain_start.push(t.chain.len());
        }
        t
    }

    /// Joint `j`'s ancestor-or-self joints, itself first.
    #[inline]
    pub(crate) fn chain(&self, j: usize) -> &[(usize, usize, f64)] {
        &self.chain[self.chain_start[j]..self.chain_start[j + 1]]
    }
}

impl Data {
    /// Allocates every buffer for `model`.
    ///
    /// ```
    /// let model = climb::Model::from_urdf_file("robots/lemur.urdf").unwrap();
    /// let data = climb::Data::new(&model);
    /// assert_eq!(data.contact_jacobians[0].ncols(), model.nv());
    /// ```
    pub fn new(model: &Model) -> Data {
        let nb = model.bodies.len();
        let nj = model.joints.len();
        let nv = model.nv();
        let ne = model.end_effectors.len();
        let tree = model.coordinate_tree().clone();
        Data {
            world_from_base: model.default_base_pose,
            world_from_body: vec![Iso3::identity(); nb],
            joint_position: vec![0.0; nj],
            joint_axis: vec![Vec3::zeros(); nj],
            joint_motion: vec![Motion::ZERO; nj],
            contact_positions: vec![Vec3::zeros(); ne],
            contact_points: model.end_effectors.iter().map(|e| e.body_point).collect(),
            contact_normals: vec![None; ne],
            contact_jacobians: vec![DMatrix::zeros(3, nv); ne],
            com: Vec3::zeros(),
            com_jacobian: DMatrix::zeros(3, nv),
            gravity: DVector::zeros(nv),
            mass_matrix: DMatrix::zeros(nv, nv),
            bias: DVector::zeros(nv),
            tau: DVector::zeros(nv),
            subtree_mass: vec![0.0; nb],
            subtree_moment: vec![Vec3::zeros(); nb],
            body_inertia: vec![Inertia::zero(); nb],
            composite: vec![Inertia::zero(); nb],
            velocity: vec![Motion::ZERO; nb],
            acceleration: vec![Motion::ZERO; nb],
            force: vec![Force::ZERO; nb],
            mass_factor: vec![0.0; tree.entries()],
            mass_pivots: vec![0.0; nv],
            mass_tree: tree,
            joints: JointTable::new(model),
            kinematics_current: false,
            moved_bodies: vec![false; nb],
        }
    }
}

impl Data {
    /// Says which hold normal (world, unit; the direction the hold pushes) each end effector
    /// in `contacts` rests on; every other end effector gets none. From then on the contact
    /// kinematics take an end effector with collision geometry to touch at the support point
    /// of its shapes toward `−n`, recomputed from its body's orientation at every call.
    pub fn set_contact_normals(
        &mut self,
        contacts: impl IntoIterator<Item = (EndEffectorId, Vec3)>,
    ) {
        self.contact_normals.fill(None);
        for (e, n) in contacts {
            if let Some(slot) = self.contact_normals.get_mut(e.idx()) {
                *slot = Some(n);
            }
        }
    }

    /// Checks that the statics results of the last
    /// [`update_kinematics`](crate::update_kinematics) are finite — contact points and
    /// Jacobians, centre of mass, generalized gravity — and with `dynamics` also the mass
    /// matrix and bias forces. Finite but huge inputs (a mass, an origin, a base pose, a
    /// gravity or a mimic multiplier near 1e308) overflow to ∞ or NaN; a report must say so
    /// rather than print `null`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the first quantity that is not finite.
    pub fn check_finite(&self, model: &Model, dynamics: bool) -> Result<()> {
        let bad = |what: String| {
            Err(Error::invalid(
                "kinematics result",
                format!("{what} is not finite: the inputs (masses, origins, base pose, gravity, joint values or mimic multipliers) are too large"),
            ))
        };
        for (ee, (p, j)) in model
            .end_effector_ids()
            .zip(self.contact_positions.iter().zip(&self.contact_jacobians))
        {
            if !p.iter().all(|v| v.is_finite()) {
                return bad(format!(
                    "the contact point of '{}'",
                    model.end_effector_name(ee)
                ));
            }
            if !j.iter().all(|v| v.is_finite()) {
                return bad(format!(
                    "the contact Jacobian of '{}'",
                    model.end_effector_name(ee)
                ));
            }
        }
        if !self.com.iter().all(|v| v.is_finite()) {
            return bad("the centre of mass".into());
        }
        // Named only on failure: the check itself allocates nothing.
        let name = |i: usize| match model.base.coordinate_names().get(i) {
            Some(n) => n.to_string(),
            None => model.coordinate_name(i - model.joint_offset()).to_string(),
        };
        if let Some(i) = self.gravity.iter().position(|v| !v.is_finite()) {
            return bad(format!("the gravity torque of '{}'", name(i)));
        }
        if dynamics {
            if !self.mass_matrix.iter().all(|v| v.is_finite()) {
                return bad("the mass matrix".into());
            }
            if let Some(i) = self.bias.iter().position(|v| !v.is_finite()) {
                return bad(format!("the bias force of '{}'", name(i)));
            }
        }
        Ok(())
    }
}
