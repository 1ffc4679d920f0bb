//! The simulator's soft constraints: the links that are not end effectors against the
//! environment's obstacles ([`LinkContacts`]), and the joints against their position limits
//! ([`push_back_joint_limits`]). Both are springs and dampers scaled by the effective mass
//! (inertia) they act on, as MuJoCo's soft constraints are: `k = m·ω²`, `c = 2·m·ω`
//! (critically damped, `ω` = [`STIFFNESS`] or 0.2/dt if smaller, so that the explicit step
//! stays stable), added to the step's generalized forces before the hard contacts are
//! solved. A singular mass matrix (a massless link) takes the link's own mass, and the
//! mass matrix's diagonal for a joint.
//!
//! **Links.** Every link with collision shapes, except the end effectors' bodies (their
//! contact points have the hard contacts of
//! [`Physics::add_obstacles`](super::Physics::add_obstacles)), is pushed out of the
//! obstacles it enters, so a chassis that sinks or a wrist that swings into the wall is
//! stopped there instead of passing through. Each link's shapes are probe spheres
//! ([`LinkShape::probes`](crate::collision::LinkShape::probes): a box's corners and face
//! centres, a capsule's spheres, a mesh hull's vertices). A probe inside an obstacle by `δ`
//! feels `f_n = max(0, k·δ − c·v_n)` along the obstacle's normal and viscous friction capped
//! by Coulomb's, `|f_t| ≤ μ·f_n` (the obstacle's μ), applied at its deepest point as `Jᵀf`;
//! `m = 1/(nᵀ·J·M⁻¹·Jᵀ·n)` is the point's effective mass along the normal (from the step's
//! mass-matrix factor), shared among the link's probes inside at once. Under the robot's
//! whole weight a link sinks `g/ω²`: about 0.1 mm at 300 rad/s.
//!
//! **Joints.** A joint coordinate past its URDF limit by `δ` feels `τ = m·(ω²·δ − 2ω·q̇)`
//! back toward it (only pushing back), `m = 1/(M⁻¹)_jj` its effective inertia. Mimic joints
//! follow their coordinate's limits; continuous joints have none.
//!
//! Written by hand: the step's generalized forces on climb's own model (a physics engine's
//! contacts would need the model rebuilt in its representation; see `physics`).

use nalgebra::DMatrix;

use crate::collision::{CollisionModel, Environment};
use crate::data::Data;
use crate::math::Vec3;
use crate::model::{BodyId, LinkId, Model};

/// The soft constraints' natural frequency (rad/s): about a 3 ms time constant.
pub const STIFFNESS: f64 = 300.0;

/// The soft constraints' frequency for a step of `dt` s.
fn omega(dt: f64) -> f64 {
    STIFFNESS.min(0.2 / dt)
}

/// Adds to the generalized forces `rhs` (nv) the push back of every joint coordinate of `q`
/// (velocities `v`) past its limits (`limits`, per coordinate; infinite: none), with
/// `scratch` (nv) for the solves; `factored`: whether `data` holds the mass matrix's
/// factor. No allocation.
#[allow(clippy::too_many_arguments)]
pub(super) fn push_back_joint_limits(
    model: &Model,
    data: &Data,
    limits: &[(f64, f64)],
    q: &[f64],
    v: &[f64],
    factored: bool,
    dt: f64,
    rhs: &mut [f64],
    scratch: &mut [f64],
) {
    let w = omega(dt);
    let off = model.joint_offset();
    for (i, &(lo, hi)) in limits.iter().enumerate() {
        let (depth, sign) = if q[i] < lo {
            (lo - q[i], 1.0)
        } else if q[i] > hi {
            (q[i] - hi, -1.0)
        } else {
            continue;
        };
        let k = off + i;
        let inertia = if factored {
            scratch.fill(0.0);
            scratch[k] = 1.0;
            crate::dynamics::mass_matrix_solve(model, data, scratch);
            if scratch[k] > 0.0 && scratch[k].is_finite() {
                1.0 / scratch[k]
            } else {
                continue;
            }
        } else {
            data.mass_matrix[(k, k)]
        };
        // (The speed toward the limit's far side: sign·q̇ < 0 goes deeper.)
        let tau = (inertia * (w * w * depth - 2.0 * w * sign * v[k])).max(0.0);
        if tau.is_finite() {
            rhs[k] += sign * tau;
        }
    }
}

/// One probed link.
#[derive(Clone, Debug)]
struct Probed {
    link: LinkId,
    body: BodyId,
    /// Probe spheres `(centre, radius)` in the body's frame.
    probes: Vec<(Vec3, f64)>,
    /// Per probe, the travel (see [`LinkContacts`]) at which it may next be inside an
    /// obstacle, and the least of them.
    recheck: Vec<f64>,
    next: f64,
}

/// What a link's soft contacts did at the last step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkContact {
    /// The link.
    pub link: LinkId,
    /// Total force of the obstacles on it (world, N; zero when it touches none).
    pub force: Vec3,
    /// The deepest of its probes inside an obstacle (m; 0 when none is).
    pub depth: f64,
    /// The obstacle of that probe (its index in the environment).
    pub obstacle: Option<usize>,
}

/// The soft contacts of a robot's links with the obstacles, and their buffers (sized at
/// set-up: a step allocates nothing).
///
/// A probe found `c` m clear of every obstacle is not looked at again until the robot has
/// moved enough for any point of it to have travelled `c`: the **travel** sums, from one
/// step's configuration to the next, a bound on every point's displacement,
/// `|Δp_base| + (|Δθ_base| + Σ|Δq|)·L + Σ|Δq|` (`L` the longest chain of joint offsets to a
/// probe; a rotation moves a point at most its angle times its distance from the axis). It
/// holds for any change, a state set between steps included; a robot at rest checks nothing.
#[derive(Clone, Debug)]
pub struct LinkContacts {
    probed: Vec<Probed>,
    state: Vec<LinkContact>,
    jac: DMatrix<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    /// The probes of a link found inside: `(obstacle, depth, normal, deepest point)`.
    hits: Vec<(usize, f64, Vec3, Vec3)>,
    /// The travel so far, the longest chain `L`, the largest coordinate multiplier, and the
    /// configuration of the last step.
    travel: f64,
    chain: f64,
    multiplier: f64,
    last: Option<crate::math::Iso3>,
    last_q: Vec<f64>,
    exhaustive: bool,
}

impl LinkContacts {
    /// The probes of every shape of `cm` whose body is not an end effector's. Set-up: this
    /// allocates.
    pub fn new(model: &Model, cm: &CollisionModel) -> LinkContacts {
        let ee_bodies: Vec<BodyId> = model.end_effectors().iter().map(|e| e.body).collect();
        let mut probed: Vec<Probed> = Vec::new();
        for s in &cm.shapes {
            if ee_bodies.contains(&s.body) {
                continue;
            }
            let probes = s.probes();
            if probes.is_empty() {
                continue;
            }
            match probed.iter_mut().find(|p| p.link == s.link) {
                Some(p) => p.probes.extend(probes),
                None => probed.push(Probed {
                    link: s.link,
                    body: s.body,
                    probes,
                    recheck: Vec::new(),
                    next: 0.0,
                }),
            }
        }
        // Per body, the sum of the joint offsets from the base to it (up its chain: no
        // assumption on the bodies' order).
        let bodies = model.bodies();
        let along: Vec<f64> = (0..bodies.len())
            .map(|b| {
                let (mut sum, mut at) = (0.0, b);
                while let Some(parent) = bodies[at].parent {
                    sum += bodies[at].parent_from_joint.translation.vector.norm();
                    at = parent.idx();
                }
                sum
            })
            .collect();
        let mut chain = 0.0f64;
        for p in &mut probed {
            p.recheck = vec![0.0; p.probes.len()];
            for (c, r) in &p.probes {
                chain = chain.max(along[p.body.idx()] + c.norm() + r);
            }
        }
        let multiplier = model
            .joints
            .iter()
            .map(|j| j.coordinate.multiplier().abs())
            .fold(1.0, f64::max);
        let nv = model.nv();
        let most = probed.iter().map(|p| p.probes.len()).max().unwrap_or(0);
        LinkContacts {
            hits: Vec::with_capacity(most),
            travel: 0.0,
            chain,
            multiplier,
            last: None,
            last_q: vec![0.0; model.nq()],
            exhaustive: false,
            state: probed
                .iter()
                .map(|p| LinkContact {
                    link: p.link,
                    force: Vec3::zeros(),
                    depth: 0.0,
                    obstacle: None,
                })
                .collect(),
            probed,
            jac: DMatrix::zeros(3, nv),
            x: vec![0.0; nv],
            y: vec![0.0; nv],
        }
    }

    /// The same contacts, every probe looked at every step (no travel bound): the reference
    /// the bound is tested against, to the last bit.
    pub fn exhaustive(mut self) -> LinkContacts {
        self.exhaustive = true;
        self
    }

    /// Per probed link, what its contacts did at the last step.
    pub fn state(&self) -> &[LinkContact] {
        &self.state
    }

    /// Adds the obstacles' forces on the links, at the configuration of `data` (forward
    /// kinematics done at joint coordinates `q`) and velocities `v`, to the generalized
    /// forces `rhs` (nv).
    /// `factored`: whether `data` holds the mass matrix's factor. No allocation.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        model: &Model,
        data: &Data,
        env: &Environment,
        q: &[f64],
        v: &[f64],
        factored: bool,
        dt: f64,
        rhs: &mut [f64],
    ) {
        let w0 = omega(dt);
        // How far any point may have moved since the last step.
        let base = &data.world_from_base;
        if let Some(b0) = &self.last {
            let dq: f64 = q.iter().zip(&self.last_q).map(|(a, b)| (a - b).abs()).sum();
            let dq = dq * self.multiplier;
            let turn = (b0.rotation.inverse() * base.rotation).angle();
            let shift = (base.translation.vector - b0.translation.vector).norm();
            self.travel += shift + (turn + dq) * self.chain + dq;
        }
        self.last = Some(*base);
        self.last_q.copy_from_slice(q);
        for (p, st) in self.probed.iter_mut().zip(self.state.iter_mut()) {
            st.force = Vec3::zeros();
            st.depth = 0.0;
            st.obstacle = None;
            if self.travel < p.next && !self.exhaustive {
                continue;
            }
            let world = &data.world_from_body[p.body.idx()];
            self.hits.clear();
            let mut next = f64::INFINITY;
            for (k, &(c, r)) in p.probes.iter().enumerate() {
                if self.travel < p.recheck[k] && !self.exhaustive {
                    next = next.min(p.recheck[k]);
                    continue;
                }
                let w = (world * nalgebra::Point3::from(c)).coords;
                let Some((o, d, _, n)) = env.surface(&w) else {
                    p.recheck[k] = f64::INFINITY;
                    continue;
                };
                if d > r {
                    p.recheck[k] = self.travel + (d - r);
                    next = next.min(p.recheck[k]);
                    continue;
                }
                next = self.travel;
                self.hits.push((o, r - d, n, w - n * r));
            }
            p.next = next;
            if self.hits.is_empty() {
                continue;
            }
            let share = 1.0 / self.hits.len() as f64;
            for &(o, depth, n, at) in &self.hits {
                if depth > st.depth {
                    st.depth = depth;
                    st.obstacle = Some(o);
                }
                crate::kinematics::point_jacobian(model, data, p.body, &at, &mut self.jac);
                let nv = model.nv();
                let mut pv = Vec3::zeros();
                for i in 0..nv {
                    let col = self.jac.fixed_view::<3, 1>(0, i);
                    pv += col * v[i];
                    self.x[i] = col.dot(&n);
                }
                let mass = if factored {
                    self.y.copy_from_slice(&self.x);
                    crate::dynamics::mass_matrix_solve(model, data, &mut self.y);
                    let inv: f64 = self.x.iter().zip(&self.y).map(|(a, b)| a * b).sum();
                    if inv > 0.0 && inv.is_finite() {
                        1.0 / inv
                    } else {
                        continue;
                    }
                } else {
                    model.bodies()[p.body.idx()].mass
                };
                let (k, c) = (share * mass * w0 * w0, share * 2.0 * mass * w0);
                let vn = n.dot(&pv);
                let fn_ = (k * depth - c * vn).max(0.0);
                let vt = pv - n * vn;
                let mu = env.obstacles[o].friction;
                let mut ft = -vt * c;
                let cap = mu * fn_;
                if ft.norm() > cap {
                    ft *= cap / ft.norm();
                }
                let f = n * fn_ + ft;
                if !f.iter().all(|x| x.is_finite()) {
                    continue;
                }
                st.force += f;
                for i in 0..nv {
                    rhs[i] += self.jac.fixed_view::<3, 1>(0, i).dot(&f);
                }
            }
        }
    }
}
