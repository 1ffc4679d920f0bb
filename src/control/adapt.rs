//! Adapting a climb's chassis to the holds as its limbs found them (#14). A plan places the
//! chassis for each step where the step's three stances (before it, on the supporting limbs,
//! after it) hold with margin on the holds *as believed*. Holds a centimetre or two from where
//! they are believed can leave one of those stances needing more torque than the motors have
//! at that pose (on generated walls, a supporting stance planned at 0.79 of the torque limit
//! needed 1.3 of it on holds displaced by up to 2 cm), and CFC cannot hold what no force
//! distribution holds. Before each step's chassis shift, with every limb on its hold, the
//! controller measures where its contact points are (forward kinematics of the measured
//! joints and chassis pose), and works out each stance's min-max torque ratio at the plan's
//! pose on those positions (the new hold still where it is believed); when the worst is past
//! [`ADAPT_ABOVE`], a compass search in the plan's chassis plane, at most [`ADAPT_REACH`]
//! from the plan's pose, looks for one where the worst is smaller, and the shift goes there
//! instead (the limb's swing then ends where it reaches its hold from there). The search
//! looks first among poses from which the moving limb reaches both its new hold and the top
//! of its move's final straight line onto it (from one where it reaches the hold alone, near
//! full stretch, it comes in from the side, under a hold higher than believed, and misses
//! it), and only when none there holds the stances within [`ADAPT_TARGET`], on the stances
//! alone.
//!
//! Every evaluation is allocation-free and bounded: the limbs placed by damped least squares
//! on their own joints (the joints of no other end effector's chain; `LIMIT_MARGIN` inside
//! their limits, and a limb held at a limit more than `LIMIT_SHORT` short of its point not
//! there: the simulator's stops, and a robot's, would take load the program planned for the
//! contacts) and
//! each stance's min-max torque ratio by the warm simplex over programs built at set-up, so
//! that the tick that does it (the first of each shift) allocates nothing either, and takes
//! at most [`ADAPT_EVALUATIONS`] evaluations (a few milliseconds for Lemur). Written here
//! rather than through the planner's inverse kinematics and checks, which allocate.
//! Stances with surface contacts (a foot's polygon) keep the plan's pose.

use crate::contact::Contact;
use crate::data::Data;
use crate::error::Result;
use crate::holds::HoldSet;
use crate::math::{Iso3, Vec3};
use crate::model::Model;
use crate::plan::ClimbPlan;
use crate::solve::Status;
use crate::statics::{ForceProgram, ProgramSettings, Variant};

/// The worst min-max torque ratio of a step's stances, on the holds as found at the plan's
/// pose, above which the chassis is adapted (the plan keeps them at 1 − its torque margin,
/// 0.8 by default; CFC needs headroom for the chassis's PD).
pub const ADAPT_ABOVE: f64 = 0.9;

/// The worst ratio at which the search stops: the plan's own threshold by default (1 − its
/// torque margin 0.2). The nearest such pose to the plan's is kept, rather than the best one
/// farther off (a limb's swing from there differs the less from the plan's).
pub const ADAPT_TARGET: f64 = 0.8;

/// How far from the plan's pose an adapted chassis may go (m).
pub const ADAPT_REACH: f64 = 0.06;

/// The compass search's first step (m); it halves down to [`ADAPT_STEP_MIN`].
pub const ADAPT_STEP: f64 = 0.02;

/// The compass search's smallest step (m).
pub const ADAPT_STEP_MIN: f64 = 0.004;

/// The most stance evaluations an adaptation takes (each: the limbs placed and three linear
/// programs).
pub const ADAPT_EVALUATIONS: usize = 40;

/// How much smaller the worst ratio must get for the chassis to leave the plan's pose.
const ADAPT_GAIN: f64 = 0.02;

/// Damped least squares: damping (m), iterations, and the residual that counts as on the
/// point (m).
const IK_DAMPING: f64 = 1e-2;
const IK_ITERATIONS: usize = 40;
const IK_STEP: f64 = 0.1;
const IK_TOLERANCE: f64 = 1e-5;

/// How near its point a limb must get for the stance to count as reached (m): a limb at full
/// stretch a little short of where it rests (the chassis then stops as short of the plan's
/// pose; a hold in a corner is held [`CLEARANCE`](super::step::CLEARANCE) off the wall).
const REACHED: f64 = 2e-3;

/// How far short of its point a limb held at a joint limit may be and still count as there
/// (m): any further, and the chain would have to pass the limit to rest on the point (with
/// soft limits on, the stop then takes the load and the finger slides).
const LIMIT_SHORT: f64 = 3e-4;

/// How far inside its position limits a joint is kept (rad): the chain's own tracking
/// error then keeps off the stop. (0.02 rad adapted steps the plans had on their limits
/// and cost Go1 two displaced draws in twenty; 0.005 did not.)
const LIMIT_MARGIN: f64 = 0.005;

/// The score of a pose where a limb does not reach its point: past every ratio, by the
/// distance left (so that the search moves toward reach).
const UNREACHED: f64 = 10.0;

/// One step's programs: min-max torque ratio before it, on the supporting limbs, after it.
struct StepPrograms {
    programs: [ForceProgram; 3],
    before: Vec<Contact>,
    after: Vec<Contact>,
    /// The moving limb's index among `before`.
    limb: usize,
    /// Whether every contact of the step is a point (else the plan's pose is kept).
    points: bool,
    /// The plan's chassis pose for the step, its move's last point and joints.
    base: Iso3,
    end: Vec3,
    /// Where the move's final straight line onto the new hold starts (its descent's top):
    /// the limb must reach it from an adapted pose too, or it cannot come down onto a hold
    /// that is higher than believed.
    top: Vec3,
    q_end: Vec<f64>,
}

/// A step whose chassis pose was adapted to the holds as found (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptation {
    /// The step (0-based).
    pub step: usize,
    /// The chassis's offset from the plan's pose (world, m).
    pub offset: Vec3,
    /// The worst min-max torque ratio of the step's stances on the holds as found, at the
    /// plan's pose and at the adapted one.
    pub worst: (f64, f64),
}

/// The joints the limbs are placed by: each end effector's own joint coordinates (on its
/// chain and on no other's, passive ones left out) and every coordinate's limits, less
/// [`LIMIT_MARGIN`].
struct Joints {
    own: Vec<Vec<usize>>,
    limits: Vec<(f64, f64)>,
}

impl Joints {
    fn new(model: &Model) -> Joints {
        let ne = model.end_effectors().len();
        let chains: Vec<Vec<bool>> = model
            .end_effectors()
            .iter()
            .map(|e| model.chain_coordinates(e.body))
            .collect();
        let own = (0..ne)
            .map(|i| {
                (0..model.nq())
                    .filter(|&k| {
                        chains[i][k]
                            && !model.is_passive(k)
                            && (0..ne).all(|o| o == i || !chains[o][k] || same_body(model, i, o))
                    })
                    .collect()
            })
            .collect();
        let limits = (0..model.nq())
            .map(|k| model.coordinate_limits(k, LIMIT_MARGIN))
            .collect();
        Joints { own, limits }
    }
}

/// The set-up of a climb's adaptations (see the module doc).
pub(crate) struct Adapter<'m> {
    model: &'m Model,
    steps: Vec<StepPrograms>,
    basis: Vec<Vec3>,
    data: Data,
    /// Scratch: the stance's joints at a candidate, the after-stance's, the best after-stance's.
    q: Vec<f64>,
    q_after: Vec<f64>,
    q_best: Vec<f64>,
    tau: Vec<f64>,
    /// The measured contact points of the stance before the step (one per contact).
    found: Vec<Vec3>,
    joints: Joints,
    gravity: Vec3,
    hold_normals: Vec<Vec3>,
}

impl<'m> Adapter<'m> {
    /// The adaptations of `plan` on `holds` (as believed), its programs on the friction the
    /// controller plans with (`friction_margin` × μ, each exact cone on its 8-edge pyramid as
    /// CFC's) and `settings`' torque limits.
    pub fn new(
        model: &'m Model,
        holds: &HoldSet,
        plan: &ClimbPlan,
        friction_margin: f64,
        settings: &ProgramSettings,
    ) -> Result<Adapter<'m>> {
        let (planned, simplex) = super::cfc::planned_holds(holds, friction_margin, settings);
        let mut steps = Vec::with_capacity(plan.steps.len());
        for s in &plan.steps {
            let before = s.contacts.clone();
            let support = s.supporting();
            let after = s.contacts_after();
            let limb = before
                .iter()
                .position(|c| c.end_effector == s.limb_move.end_effector)
                .unwrap_or(0);
            let points = before.iter().chain(&after).all(|c| {
                model.end_effectors()[c.end_effector.idx()]
                    .surface
                    .is_none()
            });
            let program = |cs: &[Contact]| {
                ForceProgram::new(model, &planned, cs, Variant::MinMaxTorqueRatio, &simplex)
            };
            steps.push(StepPrograms {
                programs: [program(&before)?, program(&support)?, program(&after)?],
                before,
                after,
                limb,
                points,
                base: s.base,
                end: s.limb_move.points[s.limb_move.points.len() - 1],
                top: match super::step::descent_timing(&s.limb_move.points, 1.0).0 {
                    // (A move without a final straight line: its end alone.)
                    0 => s.limb_move.points[s.limb_move.points.len() - 1],
                    kv => s.limb_move.points[kv],
                },
                q_end: s.limb_move.q[s.limb_move.q.len() - 1].clone(),
            });
        }
        Ok(Adapter {
            model,
            steps,
            basis: crate::plan::search_basis(holds, &plan.start.contacts),
            data: Data::new(model),
            q: vec![0.0; model.nq()],
            q_after: vec![0.0; model.nq()],
            q_best: vec![0.0; model.nq()],
            tau: vec![0.0; model.nq()],
            found: Vec::with_capacity(model.end_effectors().len()),
            joints: Joints::new(model),
            gravity: holds.gravity,
            hold_normals: holds.holds().iter().map(|h| h.normal).collect(),
        })
    }

    /// Step `k` adapted from the measured `base` and joints `q` (every limb on its hold), and
    /// the joints that end the swing (its move's last point reached from the adapted pose,
    /// from its last sample), when the plan's pose is past [`ADAPT_ABOVE`] on the holds as
    /// found and another is better by [`ADAPT_GAIN`]. Does not allocate.
    pub fn adapt(&mut self, k: usize, base: &Iso3, q: &[f64]) -> Option<(Adaptation, &[f64])> {
        let m = self.model;
        let step = self.steps.get_mut(k)?;
        if !step.points || q.len() != m.nq() {
            return None;
        }
        // (Taken out for the search and put back: no allocation.)
        let q_end = std::mem::take(&mut step.q_end);
        // First where the moving limb reaches its descent's top too; else, as no such pose
        // holds the stances within ADAPT_TARGET, on the stances alone.
        let found = self
            .at_plan(k, base, q, &q_end)
            .filter(|&w0| w0 > ADAPT_ABOVE)
            .and_then(|w0| {
                self.search(k, q, &q_end, w0, true)
                    .filter(|(_, (_, w))| *w <= ADAPT_TARGET)
                    .or_else(|| self.search(k, q, &q_end, w0, false))
            });
        self.steps[k].q_end = q_end;
        let (offset, worst) = found?;
        let a = Adaptation {
            step: k,
            offset,
            worst,
        };
        Some((a, &self.q_best))
    }

    /// The offset from the plan's pose for step `k`, nearest to it along the way from
    /// `offset` (0, 0.1, …, 0.9 of it), where the stance after the step holds within
    /// [`ADAPT_ABOVE`] on the holds where the measured `base` and joints `q` have its limbs;
    /// `offset` when none does: a climb's last step, adapted, goes back there. Does not
    /// allocate.
    pub fn way_back(&mut self, k: usize, base: &Iso3, q: &[f64], offset: Vec3) -> Vec3 {
        let m = self.model;
        let Some(step) = self.steps.get_mut(k) else {
            return offset;
        };
        if !step.points || q.len() != m.nq() {
            return offset;
        }
        let normals = &self.hold_normals;
        if !measure(
            m,
            &mut self.data,
            &step.after,
            normals,
            base,
            q,
            &mut self.found,
        ) {
            return offset;
        }
        for share in (0..10).map(|i| 0.1 * i as f64) {
            let d = offset * share;
            let at = Iso3::from_parts(
                (step.base.translation.vector + d).into(),
                step.base.rotation,
            );
            self.q.copy_from_slice(q);
            let targets = on_found(&step.after, &self.found);
            let left = place(
                m,
                &mut self.data,
                &at,
                &mut self.q,
                q,
                targets,
                &self.joints,
            );
            let program = &mut step.programs[2];
            if left <= REACHED
                && ratio(
                    m,
                    &mut self.data,
                    program,
                    &at,
                    &self.q,
                    &self.gravity,
                    &mut self.tau,
                ) <= ADAPT_ABOVE
            {
                return d;
            }
        }
        offset
    }

    /// The worst ratio of step `k`'s stances at the plan's pose on the holds where the
    /// measured `base` and joints `q` have the limbs (measured into `found`; `None` when the
    /// kinematics fail): what [`search`](Self::search) starts from.
    fn at_plan(&mut self, k: usize, base: &Iso3, q: &[f64], q_end: &[f64]) -> Option<f64> {
        let step = &self.steps[k];
        if !measure(
            self.model,
            &mut self.data,
            &step.before,
            &self.hold_normals,
            base,
            q,
            &mut self.found,
        ) {
            return None;
        }
        let (planned, end) = (step.base, step.end);
        Some(self.evaluate(k, &planned, q, end, q_end, None))
    }

    /// [`adapt`](Self::adapt)'s compass search from the plan's pose, whose worst ratio is
    /// `w0` ([`at_plan`](Self::at_plan), which measured the holds as found): the offset and
    /// the worst ratios at the plan's pose and there; with `top`, among poses from which the
    /// moving limb reaches its descent's top (the plan's own pose judged without: its
    /// swing's samples go there).
    fn search(
        &mut self,
        k: usize,
        q: &[f64],
        q_end: &[f64],
        w0: f64,
        top: bool,
    ) -> Option<(Vec3, (f64, f64))> {
        let step = &self.steps[k];
        let (planned, end) = (step.base, step.end);
        let at =
            |d: Vec3| Iso3::from_parts((planned.translation.vector + d).into(), planned.rotation);
        let (mut best, mut wbest) = (Vec3::zeros(), w0);
        let mut h = ADAPT_STEP;
        let mut evaluations = 1;
        'search: while h >= ADAPT_STEP_MIN - 1e-12 {
            let mut improved = false;
            for i in 0..2 * self.basis.len() {
                if evaluations >= ADAPT_EVALUATIONS {
                    break 'search;
                }
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let d = best + self.basis[i / 2] * (sign * h);
                if d.norm() > ADAPT_REACH {
                    continue;
                }
                evaluations += 1;
                let w = self.evaluate(k, &at(d), q, end, q_end, top.then_some(wbest));
                if w < wbest - 1e-9 {
                    (best, wbest) = (d, w);
                    self.q_best.copy_from_slice(&self.q_after);
                    improved = true;
                    if wbest <= ADAPT_TARGET {
                        break 'search;
                    }
                }
            }
            if !improved {
                h *= 0.5;
            }
        }
        (wbest < w0 - ADAPT_GAIN).then_some((best, (w0, wbest)))
    }

    /// The worst min-max torque ratio of step `k`'s stances with the chassis at `base`: the
    /// limbs led from `q` onto the holds as found, then the moving limb from `q_end` onto the
    /// move's `end` (into `q_after`) and, with `top`, from there onto its final straight
    /// line's top (not tried when the stances' worst is no better than `top`'s bound: the
    /// pose is not kept then either); where a limb does not get there, [`UNREACHED`] and the
    /// distance left.
    fn evaluate(
        &mut self,
        k: usize,
        base: &Iso3,
        q: &[f64],
        end: Vec3,
        q_end: &[f64],
        top: Option<f64>,
    ) -> f64 {
        let m = self.model;
        let step = &mut self.steps[k];
        self.q.copy_from_slice(q);
        set_normals(&mut self.data, &step.before, &self.hold_normals);
        let targets = on_found(&step.before, &self.found);
        let left = place(
            m,
            &mut self.data,
            base,
            &mut self.q,
            q,
            targets,
            &self.joints,
        );
        if left > REACHED {
            return UNREACHED + left;
        }
        let mut worst: f64 = 0.0;
        for p in &mut step.programs[..2] {
            worst = worst.max(ratio(
                m,
                &mut self.data,
                p,
                base,
                &self.q,
                &self.gravity,
                &mut self.tau,
            ));
        }
        // After it: the moving limb on its new hold (where it is believed), from the move's
        // last sample.
        self.q_after.copy_from_slice(&self.q);
        let e = step.before[step.limb].end_effector.idx();
        for &j in &self.joints.own[e] {
            self.q_after[j] = q_end[j];
        }
        set_normals(&mut self.data, &step.after, &self.hold_normals);
        let target = std::iter::once((e, end));
        let left = place(
            m,
            &mut self.data,
            base,
            &mut self.q_after,
            q,
            target,
            &self.joints,
        );
        if left > REACHED {
            return UNREACHED + left;
        }
        let after = &mut step.programs[2];
        worst = worst.max(ratio(
            m,
            &mut self.data,
            after,
            base,
            &self.q_after,
            &self.gravity,
            &mut self.tau,
        ));
        if top.is_none_or(|bound| worst >= bound) {
            return worst;
        }
        // And the top of its descent onto it, from there (its own joints only; scratch `q`).
        self.q.copy_from_slice(&self.q_after);
        let target = std::iter::once((e, step.top));
        let left = place(
            m,
            &mut self.data,
            base,
            &mut self.q,
            q,
            target,
            &self.joints,
        );
        if left > REACHED {
            UNREACHED + left
        } else {
            worst
        }
    }
}

/// `data`'s contact normals those of `contacts`' holds (`normals`, one per hold).
fn set_normals(data: &mut Data, contacts: &[Contact], normals: &[Vec3]) {
    data.set_contact_normals(
        contacts
            .iter()
            .map(|c| (c.end_effector, normals[c.hold.idx()])),
    );
}

/// Where `contacts`' end effectors are with the chassis at `base` and joints `q`, one point
/// each into `found` (within its capacity, one per end effector: no allocation); false when
/// the kinematics fail.
fn measure(
    model: &Model,
    data: &mut Data,
    contacts: &[Contact],
    normals: &[Vec3],
    base: &Iso3,
    q: &[f64],
    found: &mut Vec<Vec3>,
) -> bool {
    set_normals(data, contacts, normals);
    if crate::kinematics::forward_kinematics(model, data, base, q).is_err() {
        return false;
    }
    crate::kinematics::contact_jacobians(model, data);
    found.clear();
    found.extend(
        contacts
            .iter()
            .map(|c| data.contact_positions[c.end_effector.idx()]),
    );
    true
}

/// Each of `contacts`' end effectors (an index) with its point in `found`: the targets that
/// [`place`] leads them to.
fn on_found<'a>(
    contacts: &'a [Contact],
    found: &'a [Vec3],
) -> impl Iterator<Item = (usize, Vec3)> + Clone + 'a {
    contacts
        .iter()
        .zip(found)
        .map(|(c, p)| (c.end_effector.idx(), *p))
}

/// Whether end effectors `a` and `b` are on one body (a surface's corners, two points of a
/// link): their chains are the same and neither owns the other's joints.
fn same_body(model: &Model, a: usize, b: usize) -> bool {
    model.end_effectors()[a].body == model.end_effectors()[b].body
}

/// Leads each end effector of `targets` onto its point by damped least squares on its own
/// joints (`own`), the chassis at `base`, from `q` (changed in place), within `limits` or as
/// far past them as the measured joints `measured` are (a joint the robot has pushed past its
/// limit is not pulled back inside it first):
/// the largest distance left (m; at most [`IK_TOLERANCE`] when every one got there, infinite
/// when the kinematics failed; [`REACHED`] more when a limb held at a limit is left more than
/// [`LIMIT_SHORT`] short). Does not allocate.
fn place(
    model: &Model,
    data: &mut Data,
    base: &Iso3,
    q: &mut [f64],
    measured: &[f64],
    targets: impl Iterator<Item = (usize, Vec3)> + Clone,
    joints: &Joints,
) -> f64 {
    let (own, limits) = (&joints.own, &joints.limits);
    let off = model.joint_offset();
    let mut left = f64::INFINITY;
    // Whether a limb short of its point by more than LIMIT_SHORT was held at a joint limit
    // at the last iteration: the chain would pass the limit to rest there.
    let mut blocked = false;
    for i in 0..=IK_ITERATIONS {
        if crate::kinematics::forward_kinematics(model, data, base, q).is_err() {
            return f64::INFINITY;
        }
        crate::kinematics::contact_jacobians(model, data);
        left = targets
            .clone()
            .map(|(e, p)| (p - data.contact_positions[e]).norm())
            .fold(0.0, f64::max);
        if left <= IK_TOLERANCE {
            return left;
        }
        if i == IK_ITERATIONS {
            return if blocked && left <= REACHED {
                REACHED + left
            } else {
                left
            };
        }
        blocked = false;
        for (e, p) in targets.clone() {
            let err = p - data.contact_positions[e];
            if err.norm() <= IK_TOLERANCE {
                continue;
            }
            let jac = &data.contact_jacobians[e];
            let column =
                |j: usize| Vec3::new(jac[(0, off + j)], jac[(1, off + j)], jac[(2, off + j)]);
            // Damped least squares over the joints free to move toward the point: a joint at a
            // limit that the step would push past it is held there and the step worked out
            // again without it (clamping it instead stalls the others where it stopped).
            let range = |j: usize| {
                let (lo, hi) = limits[j];
                (lo.min(measured[j]), hi.max(measured[j]))
            };
            let at_limit = |q: &[f64], j: usize, y: &Vec3| {
                let (lo, hi) = range(j);
                let d = column(j).dot(y);
                (q[j] <= lo && d < 0.0) || (q[j] >= hi && d > 0.0)
            };
            let solve = |held: &dyn Fn(usize) -> bool| {
                let mut a = nalgebra::Matrix3::identity() * (IK_DAMPING * IK_DAMPING);
                for &j in own[e].iter().filter(|&&j| !held(j)) {
                    let c = column(j);
                    a += c * c.transpose();
                }
                a.try_inverse().map(|inv| inv * err)
            };
            let Some(y0) = solve(&|_| false) else {
                return f64::INFINITY;
            };
            let Some(y) = solve(&|j| at_limit(q, j, &y0)) else {
                return f64::INFINITY;
            };
            if err.norm() > LIMIT_SHORT && own[e].iter().any(|&j| at_limit(q, j, &y0)) {
                blocked = true;
            }
            // (At most IK_STEP rad a joint: near full stretch a full step overshoots into the
            // other branch and back.)
            let largest = own[e]
                .iter()
                .filter(|&&j| !at_limit(q, j, &y0))
                .map(|&j| column(j).dot(&y).abs())
                .fold(0.0, f64::max);
            let scale = if largest > IK_STEP {
                IK_STEP / largest
            } else {
                1.0
            };
            for &j in &own[e] {
                if at_limit(q, j, &y0) {
                    continue;
                }
                let (lo, hi) = range(j);
                q[j] = (q[j] + scale * column(j).dot(&y)).clamp(lo, hi);
            }
        }
    }
    left
}

/// The min-max torque ratio of `program`'s stance with the chassis at `base` and joints `q`
/// (infinite when no force distribution balances it). Does not allocate.
fn ratio(
    model: &Model,
    data: &mut Data,
    program: &mut ForceProgram,
    base: &Iso3,
    q: &[f64],
    gravity: &Vec3,
    tau: &mut [f64],
) -> f64 {
    if crate::kinematics::update_kinematics(model, data, base, q, gravity).is_err() {
        return f64::INFINITY;
    }
    let nb = model.base.nv();
    if !matches!(
        program.resolve(data, &[0.0; 6][..nb]),
        Ok(Status::Solved { .. })
    ) {
        return f64::INFINITY;
    }
    program.max_torque_ratio(data, tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_limb_counts_as_on_its_point_only_with_its_joints_inside_their_limits() {
        // Lemur's fl limb led onto the points its own joints reach with the elbow at 0.5 rad,
        // and at 0.01 rad inside, on, and 0.005 to 0.05 rad past its upper limit (2.2). Well
        // inside, it gets there (to 0.1 mm in the iterations a placement has). The elbow is
        // held LIMIT_MARGIN inside its limit: on it and 0.005 past, the other joints still get
        // the finger there (to 0.1 mm); 0.02 past, they leave it 0.6 mm short, within 2 mm
        // (once counted as there, the chain then resting on the stop), and it counts as not
        // there (past REACHED).
        let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
        let joints = Joints::new(&model);
        let e = model.end_effector("fl_finger").unwrap().idx();
        let elbow = (0..model.nq())
            .find(|&k| model.coordinate_name(k) == "fl_elbow")
            .unwrap();
        assert!(joints.own[e].contains(&elbow));
        let hi = model.coordinate_limits(elbow, 0.0).1;
        assert_eq!(hi, 2.2);
        assert_eq!(joints.limits[elbow].1, hi - LIMIT_MARGIN);
        let base = model.default_base_pose;
        let mut data = Data::new(&model);
        let mut start = vec![0.0; model.nq()];
        start[elbow] = 1.0;
        let mut left_at = |elbow_at: f64| {
            let mut q = start.clone();
            q[elbow] = elbow_at;
            crate::kinematics::forward_kinematics(&model, &mut data, &base, &q).unwrap();
            crate::kinematics::contact_jacobians(&model, &mut data);
            let p = data.contact_positions[e];
            let mut q = start.clone();
            let left = place(
                &model,
                &mut data,
                &base,
                &mut q,
                &start,
                std::iter::once((e, p)),
                &joints,
            );
            (left, q[elbow])
        };
        let (left, at) = left_at(0.5);
        assert!(left < 1e-4, "{left}");
        assert!(at < hi - LIMIT_MARGIN, "{at}");
        for past in [-0.01, 0.0, 0.005, 0.02, 0.05] {
            let (left, at) = left_at(hi + past);
            assert!(at <= hi - LIMIT_MARGIN + 1e-12, "{past}: {at}");
            if past <= 0.005 {
                assert!(left < 2e-4, "{past}: {left}");
            } else {
                assert!(left > REACHED, "{past}: {left}");
                if past <= 0.02 {
                    assert!(left - REACHED < REACHED, "{past}: {left}");
                }
            }
        }
        // A joint already past its limit (measured there) may stay as far past.
        let mut measured = start.clone();
        measured[elbow] = hi + 0.05;
        let mut q = measured.clone();
        crate::kinematics::forward_kinematics(&model, &mut data, &base, &q).unwrap();
        let p = data.contact_positions[e];
        q[elbow] = 1.0;
        let left = place(
            &model,
            &mut data,
            &base,
            &mut q,
            &measured,
            std::iter::once((e, p)),
            &joints,
        );
        assert!(left < 1e-4, "{left}");
    }

    #[test]
    fn an_adapted_chassis_keeps_the_top_of_the_moving_limbs_descent_within_reach() {
        // `scripts/generate-wall 10`'s plan (tests/fixtures: its first five steps), the 7th
        // displaced draw of `--trials 8 --seed 5`: fr_start 1.9 cm lower than believed, so at
        // every step's planned pose a supporting limb is out of reach of its hold, and l09,
        // where step 4 takes fl_finger, 0.9 cm higher and 1.6 cm aside. The state is what
        // the controller measured at that step's adaptation (the climb's 28.575 s). Adapted
        // by the stances alone (as it still is where no pose reaching the top holds them
        // within ADAPT_TARGET), the chassis went 2 cm down, where the finger reached l09 as
        // believed but not the top of its straight descent, 1.5 cm above it: it came in from
        // the side, under the hold's surface, and missed it (the climb stopped there,
        // measured). The adaptation now also asks the limb to reach that top: its pose (2 cm
        // aside and down) holds the stances (worst min-max ratio 0.70), and the stance's own
        // inverse kinematics (no other branch, the joints LIMIT_MARGIN inside their limits)
        // reaches the top from there; from the old pose it stays 4.8 mm short.
        let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
        let holds = HoldSet::from_file("tests/fixtures/generated_wall_10.yaml").unwrap();
        let plan = crate::plan::read_plan(
            std::path::Path::new("tests/fixtures/generated_wall_10.plan.yaml"),
            &model,
            &holds,
        )
        .unwrap()
        .plan;
        let settings = ProgramSettings {
            torque_limit: Some(3.0),
            ..Default::default()
        };
        let mut adapter = Adapter::new(&model, &holds, &plan, 0.8, &settings).unwrap();
        let base = crate::math::iso_from_pose(&[
            0.0603372259791045,
            0.007418130247007412,
            0.5992885978279735,
            1.5666375436142843,
            0.00045966539377147506,
            1.5678952600170375,
        ]);
        let q = [
            -0.38024657325698713,
            1.4708244799167671,
            1.0047859856791086,
            -0.23913617982578758,
            -0.2909086045101697,
            0.753852330466539,
            1.0066756081790011,
            -2.0242394995083957,
            0.8531780617119974,
            -0.8815325744584399,
            1.971016355331533,
            0.7177441512068744,
        ];
        let (a, q_end) = adapter.adapt(4, &base, &q).expect("the step is adapted");
        let q_end = q_end.to_vec();
        assert!(a.worst.0 > UNREACHED && a.worst.1 <= ADAPT_TARGET, "{a:?}");
        assert!(a.offset.norm() <= ADAPT_REACH + 1e-12, "{a:?}");
        let step = &plan.steps[4];
        let points = &step.limb_move.points;
        // (The top: where the plan's approach turns straight down l09's normal, 1.5 cm up.)
        let (top, end) = (adapter.steps[4].top, points[points.len() - 1]);
        let n = holds.get(step.limb_move.to).normal;
        assert!((top - (end + n * 0.015)).norm() < 1e-9, "{top} {end}");
        // How far the stance's inverse kinematics leaves the finger from the top, the chassis
        // `offset` from the plan's pose (a hold there, facing as l09).
        let left = |offset: Vec3| -> f64 {
            let mut at = holds.clone();
            at.hold_mut(step.limb_move.to).position = top;
            let pose = Iso3::from_parts(
                (step.base.translation.vector + offset).into(),
                step.base.rotation,
            );
            match crate::stance::Stance::builder(&model, &at)
                .base(pose)
                .contact("fl_finger", "l09")
                .warm_start(&q_end)
                .ik(crate::stance::IkSettings {
                    restarts: 0,
                    limit_margin: LIMIT_MARGIN,
                    ..Default::default()
                })
                .build()
            {
                Ok(s) => s.residuals[0],
                Err(crate::Error::Unreachable { distance, .. }) => distance,
                Err(e) => panic!("{e}"),
            }
        };
        let there = left(a.offset);
        assert!(there < REACHED, "{there}");
        let old = Vec3::new(0.0, 0.0, -0.02);
        let before = left(old);
        assert!(before > 2.0 * REACHED, "{before}");
        // The stances alone lead to that old pose; and with a top no pose reaches (20 cm up),
        // the adaptation is theirs.
        let last = step.limb_move.q[step.limb_move.q.len() - 1].clone();
        let w0 = adapter.at_plan(4, &base, &q, &last).expect("measured");
        let alone = adapter.search(4, &q, &last, w0, false);
        let (offset, (w0, w)) = alone.expect("the stances alone adapt it");
        assert!(
            (offset - old).norm() < 1e-12 && w <= ADAPT_TARGET,
            "{offset} {w0} {w}"
        );
        adapter.steps[4].top = end + n * 0.2;
        let (far, _) = adapter.adapt(4, &base, &q).expect("adapted");
        assert!((far.offset - old).norm() < 1e-12, "{far:?}");
    }
}
