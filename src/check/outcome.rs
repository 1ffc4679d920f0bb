//! The outcome of a stance check: its settings, the verdict, per-contact and per-joint
//! results, and the diagnosis of an infeasible stance in terms a person can act on.

use crate::collision::CollisionSettings;
use crate::math::Vec3;
use crate::statics::ProgramSettings;

/// What the stance check optimises among the force distributions that hold the stance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Objective {
    /// The largest margins (default): the smallest max_j |τ_j|/τmax_j, then under it the
    /// largest friction margin, then under both the paper's J1 + W·J2.
    #[default]
    Margins,
    /// The paper's J1 + W·J2: weighted 1-norm of torques plus W × cone centering.
    Torque,
    /// The smallest achievable max_j |τ_j|/τmax_j (limits lifted; ≤ 1 when they can be met).
    MinMaxTorqueRatio,
    /// The largest friction margin: the smallest max friction usage under every limit.
    MaxFrictionMargin,
}

impl Objective {
    /// The name used by the CLI and the JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Margins => "margins",
            Objective::Torque => "torque",
            Objective::MinMaxTorqueRatio => "min_max_torque_ratio",
            Objective::MaxFrictionMargin => "max_friction_margin",
        }
    }
}

/// Settings of a stance check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckSettings {
    /// The objective (default: margins; the paper's J1 + W·J2 is `Torque`).
    pub objective: Objective,
    /// W, the weight of the centering term J2 (per newton; default: 0, J1 alone).
    pub centering: f64,
    /// Cones, torque limit override, solver settings.
    pub program: ProgramSettings,
    /// Collision checking of the stance (default: on, margin 0); `None` skips it.
    pub collision: Option<CollisionSettings>,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            objective: Objective::Margins,
            centering: 0.0,
            program: ProgramSettings::default(),
            collision: Some(CollisionSettings::default()),
        }
    }
}

/// One collision of a stance.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionResult {
    /// Robot link.
    pub a: String,
    /// Other link or obstacle.
    pub b: String,
    /// Penetration depth (m; negative: closer than the margin but apart).
    pub depth: f64,
    /// `self` or `environment`.
    pub kind: &'static str,
}

/// The verdict.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Forces inside every cone and torques inside every limit balance the robot.
    Feasible,
    /// No such forces exist (see the diagnosis).
    Infeasible,
    /// The solver failed numerically: the answer is unknown.
    SolverFailure(String),
}

/// Why a stance is infeasible, in terms a person can act on.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// A joint needs more torque than its limit, in the best redistribution.
    TorqueLimit {
        /// Joint.
        joint: String,
        /// Torque it needs (N·m or N, magnitude).
        needed: f64,
        /// Its limit.
        limit: f64,
    },
    /// Even the best redistribution of contact forces needs more than the torque limits:
    /// the min-max torque ratio `needed` = min max_j |τ_j|/τmax_j is above 1.
    TorqueRatio {
        /// The min-max torque ratio.
        needed: f64,
    },
    /// A hold would need to bear more normal force than its limit.
    HoldOverload {
        /// Hold.
        hold: String,
        /// Normal force needed (N).
        needed: f64,
        /// Its limit (N).
        limit: f64,
    },
    /// A hold needs more friction than it has.
    Friction {
        /// Hold.
        hold: String,
        /// End effector on it.
        link: String,
        /// The friction coefficient this hold needs: its μ times
        /// [`CheckReport::friction_scale_needed`] (`None` when no friction would do, or for
        /// a cone given as edges).
        needed_mu: Option<f64>,
        /// The hold's μ.
        mu: Option<f64>,
        /// Tangential force beyond the cone (N).
        missing: f64,
    },
    /// No contact forces balance the chassis, even with unlimited friction.
    NoBalance {
        /// Force that would be missing (N, world).
        force: Vec3,
        /// Moment about the base origin that would be missing (N·m, world).
        moment: Vec3,
        /// Whole-body centre of mass (m, world).
        com: Vec3,
    },
    /// A link collides with another link or an obstacle.
    Collision {
        /// Robot link.
        a: String,
        /// Other link or obstacle.
        b: String,
        /// Penetration depth (m).
        depth: f64,
    },
    /// A joint of the stance is outside its position limits.
    JointRange {
        /// Joint.
        joint: String,
        /// Its position.
        q: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
}

/// One diagnosis entry: the cause and a sentence about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnosis {
    /// The cause, with its numbers.
    pub cause: Cause,
    /// What to tell a person.
    pub message: String,
}

/// One contact of the result.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactResult {
    /// End-effector link.
    pub link: String,
    /// Hold id.
    pub hold: String,
    /// Contact point (world, m).
    pub position: Vec3,
    /// Force of the hold on the robot (world, N).
    pub force: Vec3,
    /// Normal component (N, positive pushing).
    pub normal_force: f64,
    /// Tangential magnitude (N).
    pub tangential_force: f64,
    /// `|f_t| / (μ·(f_n + adhesion))`: 0 on the cone axis, 1 on the true (circular) cone;
    /// `None` for a cone given as edges (no μ). Always finite in a check report: an unloaded
    /// contact has usage 0, and tangential force within the verification tolerance at a
    /// contact with no normal force reads as 1 (see
    /// [`Hold::friction_usage`](crate::holds::Hold::friction_usage)).
    pub friction_usage: Option<f64>,
}

/// A surface contact's forces summed (a polygon's corners on one hold).
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceResult {
    /// End-effector link.
    pub link: String,
    /// Hold id.
    pub hold: String,
    /// The contacts of the report that are its corners.
    pub corners: std::ops::Range<usize>,
    /// The polygon's centroid (world, m).
    pub centroid: Vec3,
    /// The resultant force (world, N).
    pub force: Vec3,
    /// The moment of the corner forces about the centroid (world, N·m).
    pub moment: Vec3,
    /// Where the resultant normal force acts: `Σ f_n,i p_i / Σ f_n,i` (world, m), `None`
    /// when the surface carries no normal force.
    pub center_of_pressure: Option<Vec3>,
    /// The sum of the corners' normal forces (N).
    pub normal_force: f64,
    /// The largest friction usage of its corners.
    pub friction_usage: Option<f64>,
}

impl CheckReport {
    /// The largest torque usage `|τ|/τmax` (over limited joints) and the largest friction
    /// usage of the forces found (0 and 0 when none were): one minus their larger is the
    /// common margin of the default objective.
    pub fn largest_usages(&self) -> (f64, f64) {
        let torque = self
            .joints
            .iter()
            .filter_map(|j| j.limit.filter(|l| *l > 0.0).map(|l| j.torque.abs() / l))
            .fold(0.0, f64::max);
        let friction = self
            .contacts
            .iter()
            .filter_map(|c| c.friction_usage)
            .fold(0.0, f64::max);
        (torque, friction)
    }

    /// The surface contacts of `stance` (whose check this is), their corner forces summed;
    /// empty when no forces were found or the stance has no surface.
    pub fn surfaces(
        &self,
        model: &crate::model::Model,
        stance: &crate::stance::Stance,
    ) -> Vec<SurfaceResult> {
        let mut out = Vec::new();
        if self.contacts.len() != stance.contacts.len() {
            return out;
        }
        let mut i = 0;
        while i < stance.contacts.len() {
            let e = &model.end_effectors()[stance.contacts[i].end_effector.idx()];
            let Some(sp) = e.surface else {
                i += 1;
                continue;
            };
            let corners = i..(i + sp.count).min(stance.contacts.len());
            let cs = &self.contacts[corners.clone()];
            let n = cs.len() as f64;
            let centroid = cs.iter().map(|c| c.position).sum::<Vec3>() / n;
            let force: Vec3 = cs.iter().map(|c| c.force).sum();
            let moment: Vec3 = cs
                .iter()
                .map(|c| (c.position - centroid).cross(&c.force))
                .sum();
            let normal_force: f64 = cs.iter().map(|c| c.normal_force.max(0.0)).sum();
            let center_of_pressure = (normal_force > 1e-9 * (1.0 + force.norm())).then(|| {
                cs.iter()
                    .map(|c| c.position * c.normal_force.max(0.0))
                    .sum::<Vec3>()
                    / normal_force
            });
            let friction_usage = cs
                .iter()
                .map(|c| c.friction_usage)
                .try_fold(0.0f64, |a, u| u.map(|u| a.max(u)));
            out.push(SurfaceResult {
                link: cs[0].link.clone(),
                hold: cs[0].hold.clone(),
                corners: corners.clone(),
                centroid,
                force,
                moment,
                center_of_pressure,
                normal_force,
                friction_usage,
            });
            i = corners.end;
        }
        out
    }
}

/// One joint coordinate of the result.
#[derive(Clone, Debug, PartialEq)]
pub struct JointResult {
    /// Joint name.
    pub name: String,
    /// Position (rad or m).
    pub q: f64,
    /// Actuator torque (N·m or N).
    pub torque: f64,
    /// Limit (N·m or N), if any.
    pub limit: Option<f64>,
    /// `|τ|/τmax`; `None` when the joint has no limit, or a zero one (a passive joint, whose
    /// torque must be 0: see `torque`).
    pub usage: Option<f64>,
}

/// The result of a stance check.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckReport {
    /// The verdict.
    pub verdict: Verdict,
    /// The objective's value at the solution (`None` unless feasible).
    pub objective: Option<f64>,
    /// J1 = Σ |τ_j|/τmax_j at the solution.
    pub torque_term: Option<f64>,
    /// J2 at the solution (cone centering).
    pub centering_term: Option<f64>,
    /// The smallest achievable max |τ_j|/τmax_j with limits lifted (`None` when no
    /// force balances the robot or no joint has a limit).
    pub min_max_torque_ratio: Option<f64>,
    /// `1 −` the largest friction usage (feasible stances).
    pub friction_margin: Option<f64>,
    /// When the statics are infeasible: the smallest factor ρ > 1 on every hold's μ with
    /// which the stance holds, torque and hold limits kept (found by bisection to a relative
    /// 1e-4, the value given on the holding side). `None` when the stance holds as it is,
    /// when no μ up to [`MAX_FRICTION`](crate::holds::MAX_FRICTION) would do, or when no
    /// contact has a μ (cones given as edges).
    pub friction_scale_needed: Option<f64>,
    /// When the statics are infeasible: the smallest pull force (N) that, added to every
    /// hold of the stance as adhesion (`max_pull_force`: suction, magnets, microspines),
    /// lets it hold, torque and hold limits kept (log-scale bisection to a relative 1e-4, the
    /// holding side). `None` when the stance holds as it is, or when no pull up to 1000 times
    /// the robot's weight would do.
    pub adhesion_needed: Option<f64>,
    /// Per contact, when forces were found.
    pub contacts: Vec<ContactResult>,
    /// Per contact, always: where the stance puts the end effector (world, m).
    pub contact_positions: Vec<Vec3>,
    /// Per joint coordinate.
    pub joints: Vec<JointResult>,
    /// Why, when infeasible.
    pub diagnosis: Vec<Diagnosis>,
    /// Largest base-balance residual of the reported forces (N or N·m).
    pub equilibrium_residual: f64,
    /// Base pose `[x, y, z, roll, pitch, yaw]`.
    pub base: [f64; 6],
    /// Interior-point iterations of the main solve.
    pub iterations: u32,
    /// Whether forces and torques alone can hold the stance (collisions aside).
    pub statics_feasible: bool,
    /// Collisions of the stance's configuration (empty when collision-free or unchecked).
    pub collisions: Vec<CollisionResult>,
    /// Smallest signed distance over the checked pairs (m), when collisions were checked.
    pub min_distance: Option<f64>,
}

impl CheckReport {
    /// Whether the stance can be held.
    pub fn feasible(&self) -> bool {
        self.verdict == Verdict::Feasible
    }
}
