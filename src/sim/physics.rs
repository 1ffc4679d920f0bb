//! Rigid-body dynamics of a floating- or planar-base robot held by its holds: contacts are
//! bilateral constraints (Baumgarte-stabilised) while their force stays inside the hold's
//! TRUE friction cone (the exact circular cone, with the true μ); a force that leaves it is a
//! slip — the contact then slides (normal constraint plus Coulomb friction against the
//! sliding direction) until it sticks again; a contact that would have to pull harder than
//! its adhesion lets go. Motor torques are clipped at the limits. Semi-implicit Euler on a
//! fixed step; deterministic. The constrained accelerations come from the mass matrix's
//! tree factor and the small system of the contact rows (`J·M⁻¹·Jᵀ`, from `J·L⁻¹`, as sparse
//! as `J`), or from the whole KKT system when `M` is singular.
//!
//! The obstacles of the environment ([`Physics::add_obstacles`]) are solid to the end
//! effectors' contact points: one more contact each, made where a point enters an obstacle,
//! sliding with the obstacle's friction, and in a corner with a hold on the obstacle's
//! surface taking the push along its normal while the hold has the rest. The other links
//! meet them by soft contacts ([`Physics::add_link_contacts`], `src/sim/soft.rs`).
//!
//! Written by hand: contact-switching dynamics on climb's own model and base coordinates;
//! physics engines (rapier) would need the model rebuilt in their own representation.

use nalgebra::{DMatrix, DVector, Translation3, Unit, UnitQuaternion};

use crate::data::Data;
use crate::error::{Error, Result};
use crate::holds::{Hold, HoldId};
use crate::math::{Iso3, Mat3, Vec3};
use crate::model::{EndEffectorId, Model};

/// How fast a free contact point must move toward its hold's surface to touch it (m/s).
pub const TOUCH_SPEED: f64 = 1e-6;

/// How a contact currently holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactMode {
    /// Stuck at its anchor (3 constraint rows; 2 in a plane).
    Stick,
    /// Sliding along `direction` (unit, tangential): normal constraint, kinetic friction.
    Slide {
        /// Sliding direction (world).
        direction: Vec3,
    },
    /// Let go.
    Free,
}

/// One contact of the simulation.
#[derive(Clone, Debug)]
pub struct SimContact {
    /// The end effector.
    pub end_effector: EndEffectorId,
    /// The hold as it really is (position, normal, μ).
    pub hold: Hold,
    /// The hold in its hold set (for reports).
    pub hold_id: HoldId,
    /// Where the contact point is held (world).
    pub anchor: Vec3,
    /// Mode.
    pub mode: ContactMode,
    /// Force of the hold on the robot at the last step (world, N).
    pub force: Vec3,
    /// How far the contact point was above the hold's surface at the last step it was free
    /// (m; 0 when it has just let go, NaN before it was first measured): a free point touches
    /// only when it was above the surface, or on it, at the step before.
    pub height: f64,
    /// `None` for a contact with a hold; for an end effector's contact with the obstacles
    /// ([`Physics::add_obstacles`]) the obstacle it last touched (its index in the
    /// environment), whose surface at the touch is then its `hold`.
    pub obstacle: Option<usize>,
    /// For a contact with an obstacle: it is in a corner with a hold its end effector holds
    /// (one constraint row, along the obstacle's normal, without friction; the hold has the
    /// other two).
    pub corner: bool,
}

/// How far under a hold's surface a point that was on it (one that has just let go) may go,
/// not moving into it, and still touch it when it next moves in (m).
pub const RETOUCH: f64 = 1e-3;

/// How deep inside an obstacle an end effector's contact point may be and still be caught by
/// it (m): deeper, it started there (or was put there), and is left alone.
pub const OBSTACLE_CATCH: f64 = 0.005;

impl SimContact {
    /// This obstacle contact meets obstacle `o` of `env` at its surface point `at` (normal
    /// `n`): it sticks there with the obstacle's friction, in a corner with its end
    /// effector's hold or not.
    fn meet(
        &mut self,
        env: &crate::collision::Environment,
        o: usize,
        at: Vec3,
        n: Vec3,
        corner: bool,
    ) {
        self.mode = ContactMode::Stick;
        self.corner = corner;
        self.anchor = at;
        self.obstacle = Some(o);
        self.hold.position = at;
        self.hold.normal = n;
        self.hold.friction = Some(env.obstacles[o].friction);
    }
}

/// An event of a step.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// Contact `i` slipped: its force left the cone at this angle from the normal (rad).
    Slip {
        /// Contact index.
        contact: usize,
        /// Angle of the force from the hold normal (rad).
        angle: f64,
        /// The force's component along the hold normal then (N).
        normal_force: f64,
        /// Where the contact point was stuck (world, m).
        at: Vec3,
    },
    /// Contact `i` let go (it would have had to pull, or it slid off its hold's edge).
    Release {
        /// Contact index.
        contact: usize,
    },
    /// Free contact `i` reached its hold's surface and sticks there.
    Touch {
        /// Contact index.
        contact: usize,
    },
}

/// The physical world of one robot (borrowing its model). [`step`](Physics::step) allocates
/// nothing after [`new`](Physics::new): every buffer is sized there for the most rows the
/// contacts can make.
pub struct Physics<'m> {
    /// The robot.
    pub model: &'m Model,
    data: Data,
    /// `world_from_base`.
    pub base: Iso3,
    /// Joint coordinates.
    pub q: Vec<f64>,
    /// Velocity coordinates.
    pub v: Vec<f64>,
    /// Time (s).
    pub time: f64,
    /// Gravity (m/s²).
    pub gravity: Vec3,
    /// External wrench on the base (world, about its origin), e.g. a push (N, N·m).
    pub base_wrench: [f64; 6],
    /// Contacts: first those with holds ([`hold_contacts`](Self::hold_contacts)), then,
    /// after [`add_obstacles`](Self::add_obstacles), one per end effector with the obstacles.
    pub contacts: Vec<SimContact>,
    /// Torque limits per joint coordinate.
    pub tmax: Vec<Option<f64>>,
    /// Baumgarte stiffness (1/s²) and damping (1/s) of the contact constraints.
    pub stabilisation: (f64, f64),
    /// Whether a joint past its URDF position limits is pushed back (soft limits,
    /// `src/sim/soft.rs`; default true, as MuJoCo limits a URDF's joints; false lets joints
    /// pass their limits, as the paper's simulation does, and runs record it).
    pub joint_limits: bool,
    /// Per joint coordinate, its position limits (infinite: none).
    limits: Vec<(f64, f64)>,
    /// How far from a hold's position, in its surface, a free contact point touches it (m;
    /// default 0.02): the hold's size. A contact sliding past it falls off the hold.
    pub capture_radius: f64,
    dj: Vec<Vec3>,
    /// How many of `contacts` are with holds (the rest are with the obstacles).
    holds: usize,
    /// The obstacles the end effectors meet.
    environment: Option<std::sync::Arc<crate::collision::Environment>>,
    /// The other links' soft contacts with them ([`add_link_contacts`](Self::add_link_contacts)).
    links: Option<super::LinkContacts>,
    work: Work,
}

impl Work {
    /// Every buffer of a step with `contacts` (all of them made at once: the most rows).
    fn new(model: &Model, data: &Data, contacts: &[SimContact]) -> Work {
        let nv = model.nv();
        let nc = contacts.len();
        // The coordinates each contact's Jacobian (and its `J·L⁻¹`) can be nonzero on: the
        // base, its body's chain, closed under the mass matrix's tree.
        let support: Vec<Vec<usize>> = contacts
            .iter()
            .map(|c| {
                let body = model.end_effectors[c.end_effector.idx()].body;
                let mut on = vec![false; nv];
                let chain = model.chain_coordinates(body);
                for i in 0..nv {
                    let moves = i < model.joint_offset() || chain[i - model.joint_offset()];
                    if moves {
                        on[i] = true;
                        for &j in data.mass_tree.ancestors(i) {
                            on[j] = true;
                        }
                    }
                }
                (0..nv).filter(|&i| on[i]).collect()
            })
            .collect();
        // Two chains of the tree share their root end: the coordinates both move are a
        // prefix of each (ancestors have the smaller indices).
        let prefix = |a: &[usize], b: &[usize]| a.iter().zip(b).take_while(|(x, y)| x == y).count();
        let shared = |a: &[usize], b: &[usize]| a.iter().filter(|i| b.contains(i)).count();
        let chains = (0..nc * nc).all(|p| {
            let (a, b) = (&support[p / nc], &support[p % nc]);
            prefix(a, b) == shared(a, b)
        });
        // (Not so only for a tree this code does not know: then every coordinate.)
        let support = if chains {
            support
        } else {
            vec![(0..nv).collect(); nc]
        };
        let common: Vec<usize> = (0..nc * nc)
            .map(|p| prefix(&support[p / nc], &support[p % nc]))
            .collect();
        let dim = nv + 3 * nc;
        Work {
            rows: Vec::with_capacity(3 * nc),
            made: Vec::with_capacity(nc),
            blocks: vec![Mat3::zeros(); nc * nc],
            rhs3: vec![Vec3::zeros(); nc],

            rhs0: vec![0.0; nv],
            v: DVector::zeros(nv),
            vdot: vec![0.0; nv],
            kkt: vec![0.0; dim * dim],
            sol: vec![0.0; dim],
            x0: vec![0.0; nv],
            y: vec![0.0; 3 * nc * nv],
            wc: vec![Vec3::zeros(); nc * nv],
            jx0: vec![Vec3::zeros(); nc],
            dense3: vec![Vec3::zeros(); nv],
            z: vec![0.0; 3 * nc * nv],
            pivot_inv: vec![0.0; nv],
            b: vec![0.0; 3 * nc],
            schur: vec![0.0; 9 * nc * nc],
            swaps: Vec::with_capacity(dim),
            force: vec![Vec3::zeros(); nc],
            point_v: vec![Vec3::zeros(); nc],
            // A contact changes mode at most three times a step (touch → stick → slide →
            // free).
            events: Vec::with_capacity(3 * nc),
            slipped: vec![None; nc],
            held: vec![None; model.end_effectors.len()],
            stuck: vec![false; model.end_effectors.len()],
            cached: vec![false; model.end_effectors.len()],
            corner: vec![None; model.end_effectors.len()],
            support,
            common,
        }
    }
}

/// The step's buffers, sized once.
struct Work {
    /// Constraint rows `(contact, row direction, force direction)`.
    rows: Vec<(usize, Vec3, Vec3)>,
    /// The contacts that hold (stick), for the world-axes solve.
    made: Vec<usize>,
    /// Their system `J·M⁻¹·Jᵀ` in 3 × 3 blocks (block `(b, a)` at `b·made + a`, `b ≥ a`),
    /// then its block Cholesky factor.
    blocks: Vec<Mat3>,
    /// Their right-hand sides, then forces (world).
    rhs3: Vec<Vec3>,
    /// Generalized forces without contacts (nv).
    rhs0: Vec<f64>,
    /// The velocity coordinates as a vector (nv).
    v: DVector<f64>,
    /// Accelerations (nv).
    vdot: Vec<f64>,
    /// KKT matrix, column-major, leading dimension `nv + rows`, capacity for every row.
    kkt: Vec<f64>,
    /// Right-hand side, then solution: accelerations (nv), then the rows' multipliers.
    sol: Vec<f64>,
    /// `M⁻¹` times the generalized forces without contacts (nv).
    x0: Vec<f64>,
    /// Per row, `Z_r = r·J·L⁻¹` and `D⁻¹·Z_d` on its contact's support, compact:
    /// `rows × nv`, row-major.
    y: Vec<f64>,
    z: Vec<f64>,
    /// Per contact, `J·L⁻¹` on its support, compact (`contacts × nv`).
    wc: Vec<Vec3>,
    /// Per contact, `J·M⁻¹·rhs0` (world).
    jx0: Vec<Vec3>,
    /// Scratch: one `Vec3` per velocity coordinate.
    dense3: Vec<Vec3>,
    /// `D⁻¹` (nv).
    pivot_inv: Vec<f64>,
    /// Per row, the constraint acceleration it asks for.
    b: Vec<f64>,
    /// The rows' system `J_r·M⁻¹·J_dᵀ` (column-major).
    schur: Vec<f64>,
    /// Row swaps of the factorisation.
    swaps: Vec<(usize, usize)>,
    /// Per contact force of the pass.
    force: Vec<Vec3>,
    /// Per contact point velocity `J·v` (world).
    point_v: Vec<Vec3>,
    /// Events of the step.
    events: Vec<Event>,
    /// Per contact, the angle from its normal at which it slipped in this step's passes, its
    /// normal force then and where it was stuck.
    slipped: Vec<Option<(f64, f64, Vec3)>>,
    /// Per end effector, the normal and last force of the hold it holds (this step), and
    /// whether it sticks there.
    held: Vec<Option<(Vec3, Vec3)>>,
    stuck: Vec<bool>,
    /// Per end effector, whether its obstacle contact holds the surface found while it has
    /// been stuck on its hold (then not looked up again).
    cached: Vec<bool>,
    /// Per end effector, the normal of the obstacle its hold is in a corner with (this pass).
    corner: Vec<Option<Vec3>>,
    /// Per contact, the coordinates its Jacobian can be nonzero on (ascending).
    support: Vec<Vec<usize>>,
    /// Per pair of contacts `(a, b)` at `a·nc + b`, how many coordinates both can be nonzero
    /// on: the first that many of each one's support.
    common: Vec<usize>,
}

impl std::fmt::Debug for Physics<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics").field("time", &self.time).finish()
    }
}

impl<'m> Physics<'m> {
    /// A world with the robot at `base`, `q`, at rest, held at its contacts' current points.
    pub fn new(
        model: &'m Model,
        base: Iso3,
        q: Vec<f64>,
        gravity: Vec3,
        contacts: Vec<(EndEffectorId, Hold, HoldId)>,
        tmax: Vec<Option<f64>>,
    ) -> Result<Physics<'m>> {
        let mut data = Data::new(model);
        data.set_contact_normals(contacts.iter().map(|(e, hold, _)| (*e, hold.normal)));
        crate::kinematics::forward_kinematics(model, &mut data, &base, &q)?;
        crate::kinematics::contact_positions(model, &mut data);
        let contacts: Vec<SimContact> = contacts
            .into_iter()
            .map(|(e, hold, hi)| SimContact {
                end_effector: e,
                anchor: data.contact_positions[e.idx()],
                hold,
                hold_id: hi,
                mode: ContactMode::Stick,
                force: Vec3::zeros(),
                height: 0.0,
                obstacle: None,
                corner: false,
            })
            .collect();
        let ne = model.end_effectors.len();
        let contacts_len = contacts.len();
        let work = Work::new(model, &data, &contacts);
        Ok(Physics {
            model,
            data,
            base,
            q,
            v: vec![0.0; model.nv()],
            time: 0.0,
            gravity,
            base_wrench: [0.0; 6],
            contacts,
            tmax,
            stabilisation: (
                (2.0 * std::f64::consts::PI * 30.0f64).powi(2),
                2.0 * 2.0 * std::f64::consts::PI * 30.0,
            ),
            joint_limits: true,
            limits: (0..model.nq())
                .map(|i| model.coordinate_limits(i, 0.0))
                .collect(),
            dj: vec![Vec3::zeros(); ne],
            capture_radius: 0.02,
            holds: contacts_len,
            environment: None,
            links: None,
            work,
        })
    }

    /// The contacts of `stance` on `holds`, as [`new`](Self::new) takes them.
    pub fn contacts_of(
        stance: &crate::stance::Stance,
        holds: &crate::holds::HoldSet,
    ) -> Vec<(EndEffectorId, Hold, HoldId)> {
        stance
            .contacts
            .iter()
            .map(|c| (c.end_effector, holds.get(c.hold).clone(), c.hold))
            .collect()
    }

    /// Adds a contact that is not made yet: end effector `end_effector` on `hold`, free
    /// until its contact point reaches the hold's surface (the plane through the hold's
    /// position normal to it, within [`capture_radius`](Self::capture_radius) of the
    /// position) moving toward it, when it sticks there ([`Event::Touch`]); it lets go as
    /// any contact does, and touches again the same way. Its index is returned. Set-up: the
    /// step's buffers are re-sized here (this allocates; the steps after it do not).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an end effector the model does not have.
    pub fn add_touchable(
        &mut self,
        end_effector: EndEffectorId,
        hold: Hold,
        hold_id: HoldId,
    ) -> Result<usize> {
        if end_effector.idx() >= self.model.end_effectors.len() {
            return Err(Error::invalid(
                "touchable contact",
                format!(
                    "end effector {} of {}",
                    end_effector.idx(),
                    self.model.end_effectors.len()
                ),
            ));
        }
        // Its support point (for contact geometry) is taken toward the first hold it was
        // given.
        let normal = &mut self.data.contact_normals[end_effector.idx()];
        if normal.is_none() {
            *normal = Some(hold.normal);
        }
        self.contacts.insert(
            self.holds,
            SimContact {
                end_effector,
                anchor: hold.position,
                hold,
                hold_id,
                mode: ContactMode::Free,
                force: Vec3::zeros(),
                height: f64::NAN,
                obstacle: None,
                corner: false,
            },
        );
        self.holds += 1;
        self.work = Work::new(self.model, &self.data, &self.contacts);
        Ok(self.holds - 1)
    }

    /// Makes `environment`'s obstacles solid to the end effectors: each end effector gets
    /// one more contact, with the obstacles, free until its contact point is inside one by
    /// more than 1 µm (and at most [`OBSTACLE_CATCH`]) and not moving out, when it sticks at
    /// the surface's closest point with the surface's normal and the obstacle's friction; it
    /// slides and lets go as a hold contact does (without adhesion), and touches again the
    /// same way. While the end effector holds a hold, its obstacle contact acts only in a
    /// corner (the hold on the obstacle's surface, their normals more than 18° apart:
    /// [`CORNER_PARALLEL`](crate::collision::CORNER_PARALLEL)) and while it is pressed into
    /// the obstacle: one row along the obstacle's normal, the hold having the other two.
    /// These contacts come after the hold contacts, have `hold_id` `HoldId(u32::MAX)`, and
    /// give no [`Event`]s. The rest of a limb is not stopped (only the end effectors'
    /// contact points meet the obstacles). Set-up: this allocates; the steps after it do
    /// not.
    pub fn add_obstacles(&mut self, environment: std::sync::Arc<crate::collision::Environment>) {
        if environment.obstacles.is_empty() {
            return;
        }
        self.contacts.truncate(self.holds);
        for e in self.model.end_effector_ids() {
            let hold = Hold {
                id: String::new(),
                position: Vec3::zeros(),
                normal: Vec3::z(),
                friction: Some(0.0),
                cone: crate::holds::ConeSpec::Exact,
                max_normal_force: None,
                max_pull_force: 0.0,
                line: None,
            };
            self.contacts.push(SimContact {
                end_effector: e,
                anchor: Vec3::zeros(),
                hold,
                hold_id: HoldId(u32::MAX),
                mode: ContactMode::Free,
                force: Vec3::zeros(),
                height: f64::NAN,
                obstacle: Some(0),
                corner: false,
            });
        }
        self.environment = Some(environment);
        self.work = Work::new(self.model, &self.data, &self.contacts);
    }

    /// Makes the obstacles of [`add_obstacles`](Self::add_obstacles) solid to the links
    /// that are not end effectors too, by the soft contacts of `links` (built for this
    /// model; [`LinkContacts`](super::LinkContacts)). Without obstacles, nothing. Set-up.
    pub fn add_link_contacts(&mut self, links: super::LinkContacts) {
        if self.environment.is_some() {
            self.links = Some(links);
        }
    }

    /// Per probed link, what its soft contacts with the obstacles did at the last step
    /// (empty without [`add_link_contacts`](Self::add_link_contacts)).
    pub fn link_contacts(&self) -> &[super::LinkContact] {
        self.links.as_ref().map_or(&[], |l| l.state())
    }

    /// The contacts with holds (the first of [`contacts`](Self::contacts)).
    pub fn hold_contacts(&self) -> &[SimContact] {
        &self.contacts[..self.holds]
    }

    /// The end effectors' contacts with the obstacles (empty without
    /// [`add_obstacles`](Self::add_obstacles)), in the model's end-effector order.
    pub fn obstacle_contacts(&self) -> &[SimContact] {
        &self.contacts[self.holds..]
    }

    /// Appends the constraint rows of contact `i` to `out`: directions (world) with the force
    /// direction each row's multiplier acts along.
    /// `corner`: the normal of the obstacle a hold contact is in a corner with (its row is
    /// the obstacle contact's: the hold has its normal and the tangent along the corner).
    fn rows(
        model: &Model,
        i: usize,
        c: &SimContact,
        corner: Option<Vec3>,
        out: &mut Vec<(usize, Vec3, Vec3)>,
    ) {
        let n = c.hold.normal;
        match c.mode {
            ContactMode::Free => {}
            ContactMode::Stick if c.corner => out.push((i, n, n)),
            ContactMode::Stick if corner.is_some() => {
                out.push((i, n, n));
                if model.base.plane_normal().is_none() {
                    let nw = corner.unwrap_or(n);
                    let t = n.cross(&nw).try_normalize(1e-9).unwrap_or(n);
                    out.push((i, t, t));
                }
            }
            ContactMode::Stick => {
                let t = model.base.contact_tangents(&n);
                out.push((i, n, n));
                out.push((i, t[0], t[0]));
                if model.base.plane_normal().is_none() {
                    out.push((i, t[1], t[1]));
                }
            }
            ContactMode::Slide { direction } => {
                let mu = c.hold.friction.unwrap_or(0.0);
                out.push((i, n, n - direction * mu));
            }
        }
    }

    /// Advances by `dt` with joint torques `tau` (clipped at the limits here: the motors).
    /// Returns the events of the step.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the state diverges (non-finite or runaway velocity).
    pub fn step(&mut self, tau: &[f64], dt: f64) -> Result<&[Event]> {
        let m = self.model;
        let nv = m.nv();
        let nc = self.contacts.len();
        let off = m.joint_offset();
        let w = &mut self.work;
        w.events.clear();
        crate::kinematics::forward_kinematics(m, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::contact_jacobians(m, &mut self.data);
        w.v.copy_from_slice(&self.v);
        // Free contacts that reached their hold's surface, moving toward it, stick there.
        for (i, c) in self.contacts[..self.holds].iter_mut().enumerate() {
            if c.mode != ContactMode::Free {
                continue;
            }
            let e = c.end_effector.idx();
            let n = c.hold.normal;
            let off = self.data.contact_positions[e] - c.hold.position;
            let depth = n.dot(&off);
            let lateral = (off - n * depth).norm();
            let vn = n.dot(&point_velocity(&self.data.contact_jacobians[e], &w.v));
            // (Moving toward it by more than round-off: a contact that has just let go sits on
            // the surface at rest, and would otherwise touch again at once. And from above it,
            // or on it within a tenth of a millimetre, at the step before: a point already
            // under the surface that comes within the hold's radius from the side is beside
            // the hold, not on it, and caught there it would be pulled up to the surface at
            // once.)
            let above = c.height >= -1e-4;
            // (A point that was on the surface, as one that has just let go, and is under it
            // by less than RETOUCH without having moved into it since, is still on it: it
            // touches when it next moves in. A bounce off a hold otherwise left the limb
            // under its surface, never to touch it again.)
            let on = above && (-RETOUCH..0.0).contains(&depth) && vn >= -TOUCH_SPEED;
            if !on {
                c.height = depth;
            }
            if depth <= 0.0 && above && lateral <= self.capture_radius && vn < -TOUCH_SPEED {
                c.mode = ContactMode::Stick;
                c.anchor = self.data.contact_positions[e] - n * depth;
                w.events.push(Event::Touch { contact: i });
            }
        }
        if let Some(env) = &self.environment {
            // End effectors that reach an obstacle moving into it stick at its surface. One
            // that holds a hold meets the obstacle only in a corner with it (the two surfaces
            // far from parallel): there the obstacle has the row along its normal.
            w.held.fill(None);
            w.stuck.fill(false);
            for c in &self.contacts[..self.holds] {
                let e = c.end_effector.idx();
                if c.mode != ContactMode::Free {
                    w.held[e] = Some((c.hold.normal, c.force));
                }
                if c.mode == ContactMode::Stick {
                    w.stuck[e] = true;
                }
            }
            for c in &mut self.contacts[self.holds..] {
                let e = c.end_effector.idx();
                // (An end effector stuck on its hold stays where it touched it: one that was
                // not at the obstacle then is not now, and one that was is where it was.)
                let p = self.data.contact_positions[e];
                let still = c.mode == ContactMode::Free && w.stuck[e];
                if still && c.height > 1e-4 {
                    continue;
                }
                let surface = match c.obstacle {
                    Some(o) if still && w.cached[e] => {
                        Some((o, c.height, c.hold.position, c.hold.normal))
                    }
                    _ => {
                        let surface = env.surface(&p);
                        c.height = surface.map_or(f64::NAN, |(_, d, _, _)| d);
                        w.cached[e] = false;
                        if let (true, Some((o, _, at, n))) = (still, surface) {
                            c.obstacle = Some(o);
                            c.hold.position = at;
                            c.hold.normal = n;
                            w.cached[e] = true;
                        }
                        surface
                    }
                };
                if !still {
                    w.cached[e] = false;
                }
                if let Some((nh, fh)) = w.held[e] {
                    let n = if c.mode == ContactMode::Free {
                        surface.map(|s| s.3)
                    } else {
                        Some(c.hold.normal)
                    };
                    if n.is_none_or(|n| nh.dot(&n).abs() > crate::collision::CORNER_PARALLEL) {
                        // (The hold is the obstacle's own surface there.)
                        c.mode = ContactMode::Free;
                        c.corner = false;
                        continue;
                    }
                    if c.mode != ContactMode::Free {
                        c.mode = ContactMode::Stick;
                        c.corner = true;
                        continue;
                    }
                    // Free at the obstacle's surface beside its hold: in the corner once the
                    // robot presses it into the obstacle (its hold's friction pushing it out).
                    if let Some((o, d, at, n)) = surface {
                        let pushes = corner_share(nh, n, &fh).is_some_and(|c| c > 0.0);
                        if d <= 1e-6 && -d <= OBSTACLE_CATCH && pushes {
                            c.meet(env, o, at, n, true);
                        }
                    }
                    continue;
                } else if c.corner {
                    // Its hold let go: an ordinary contact again.
                    c.corner = false;
                    c.anchor = p;
                }
                let Some((o, d, at, n)) = surface else {
                    continue;
                };
                let vn = n.dot(&point_velocity(&self.data.contact_jacobians[e], &w.v));
                // (Inside by more than round-off, not moving out: grazing points are caught
                // too. Not from deeper than OBSTACLE_CATCH: a point that started inside is not
                // yanked out.)
                if c.mode == ContactMode::Free && d < -1e-6 && -d <= OBSTACLE_CATCH && vn <= 0.0 {
                    c.meet(env, o, at, n, false);
                }
            }
        }
        crate::dynamics::step_dynamics(m, &mut self.data, &self.v, &self.gravity, &mut self.dj)?;
        for i in 0..nv {
            w.rhs0[i] = -self.data.bias[i];
        }
        for (j, t) in tau.iter().enumerate() {
            let t = match self.tmax[j] {
                Some(l) => t.clamp(-l, l),
                None => *t,
            };
            w.rhs0[off + j] += if t.is_finite() { t } else { 0.0 };
        }
        // External base wrench.
        let wb = m.base.wrench_to_rows(&self.base_wrench);
        for k in 0..m.base.nv() {
            w.rhs0[k] += wb[k];
        }
        // With M = LᵀDL the contact forces come from the small system of the constraint rows
        // (the Schur complement `J_r·M⁻¹·J_dᵀ`); a singular M (a massless link) takes the
        // whole KKT system instead.
        let factored = crate::dynamics::mass_matrix_factor(m, &mut self.data);
        // The other links pushed out of the obstacles they entered (soft contacts).
        if let (Some(links), Some(env)) = (&mut self.links, &self.environment) {
            links.apply(
                m,
                &self.data,
                env,
                &self.q,
                &self.v,
                factored,
                dt,
                &mut w.rhs0,
            );
        }
        // Joints past their limits pushed back (soft limits; `x0` is scratch until it is
        // filled below).
        if self.joint_limits {
            super::soft::push_back_joint_limits(
                m,
                &self.data,
                &self.limits,
                &self.q,
                &self.v,
                factored,
                dt,
                &mut w.rhs0,
                &mut w.x0,
            );
        }
        if factored {
            w.x0.copy_from_slice(&w.rhs0);
            crate::dynamics::mass_matrix_solve(m, &self.data, &mut w.x0);
            for (p, d) in w.pivot_inv.iter_mut().zip(&self.data.mass_pivots) {
                *p = 1.0 / d;
            }
            // Per contact, W = J·L⁻¹ on its support (as sparse as J: Featherstone), compact,
            // and J·x0. The rows' Z = r·W follow for any mode.
            for (ci, c) in self.contacts.iter().enumerate() {
                // (A free contact stays free through the step's passes. An obstacle's contact
                // in a corner is its hold's end effector's: the rows' system copies the hold's
                // when it needs it.)
                if c.mode == ContactMode::Free || c.corner {
                    continue;
                }
                let jac = self.data.contact_jacobians[c.end_effector.idx()].as_slice();
                let sup = &w.support[ci];
                let mut jx0 = Vec3::zeros();
                for &i in sup {
                    let col = Vec3::from_column_slice(&jac[3 * i..3 * i + 3]);
                    w.dense3[i] = col;
                    jx0 += col * w.x0[i];
                }
                w.jx0[ci] = jx0;
                crate::dynamics::mass_matrix_solve_lt(m, &self.data, &mut w.dense3, Some(sup));
                for (t, &i) in sup.iter().enumerate() {
                    w.wc[ci * nv + t] = w.dense3[i];
                }
            }
        }
        let (kp, kd) = self.stabilisation;
        w.vdot.fill(0.0);
        let spatial = m.base.plane_normal().is_none();
        w.slipped.fill(None);
        for _pass in 0..4 {
            // Every made contact sticking in 3-D: its three rows span the world axes, so the
            // rows' system is solved in those (the same forces as in the rows' own frames,
            // whose accelerations are linear in the direction), from 3 × 3 blocks.
            // Which holds are in a corner with an obstacle (this pass).
            w.corner.fill(None);
            for c in &self.contacts[self.holds..] {
                if c.corner && c.mode != ContactMode::Free {
                    w.corner[c.end_effector.idx()] = Some(c.hold.normal);
                }
            }
            let world = factored
                && spatial
                && !self
                    .contacts
                    .iter()
                    .any(|c| matches!(c.mode, ContactMode::Slide { .. }));
            // (Not positive definite: redundant contacts, which the rows' LU below takes.)
            let world = world && world_forces(&self.data, &self.contacts, &self.dj, (kp, kd), w);
            if !world {
                w.rows.clear();
                for (i, c) in self.contacts.iter().enumerate() {
                    let corner = if i < self.holds {
                        w.corner[c.end_effector.idx()]
                    } else {
                        None
                    };
                    Self::rows(m, i, c, corner, &mut w.rows);
                }
                let nr = w.rows.len();
                for (c, pv) in self.contacts.iter().zip(w.point_v.iter_mut()) {
                    if c.mode != ContactMode::Free {
                        *pv = point_velocity(
                            &self.data.contact_jacobians[c.end_effector.idx()],
                            &w.v,
                        );
                    }
                }
                // The Baumgarte-stabilised acceleration each row asks for.
                for (k, (ci, r, _)) in w.rows.iter().enumerate() {
                    let c = &self.contacts[*ci];
                    let p = self.data.contact_positions[c.end_effector.idx()];
                    let e = r.dot(&(p - c.anchor));
                    w.b[k] = -r.dot(&self.dj[c.end_effector.idx()])
                        - kp * e
                        - kd * r.dot(&w.point_v[*ci]);
                }
                if factored {
                    // A corner's obstacle contact has its hold's end effector's `W` and `J·x0`.
                    for k in self.holds..nc {
                        let o = &self.contacts[k];
                        if !(o.corner && o.mode != ContactMode::Free) {
                            continue;
                        }
                        let Some(h) = (0..self.holds).find(|&h| {
                            let c = &self.contacts[h];
                            c.end_effector == o.end_effector && c.mode != ContactMode::Free
                        }) else {
                            continue;
                        };
                        let len = w.support[k].len();
                        w.wc.copy_within(h * nv..h * nv + len, k * nv);
                        w.jx0[k] = w.jx0[h];
                    }
                }
                let solved = if factored {
                    // J_r·M⁻¹·J_dᵀ = Z_r·D⁻¹·Z_dᵀ with Z = r·W, over the two contacts' common
                    // support (a prefix of both: the chains share their root end); then λ from
                    // (J_r·M⁻¹·J_dᵀ)·λ = b − J_r·x0 and v̇ = M⁻¹·(rhs0 + Σ Jᵀ·f).
                    let symmetric = w.rows.iter().all(|(_, r, d)| r == d);
                    for (k, (ci, r, d)) in w.rows.iter().enumerate() {
                        let sup = &w.support[*ci];
                        let wc = &w.wc[ci * nv..ci * nv + sup.len()];
                        let (yk, zk) = (&mut w.y[k * nv..], &mut w.z[k * nv..]);
                        for (t, (wt, &i)) in wc.iter().zip(sup).enumerate() {
                            yk[t] = r.dot(wt);
                            zk[t] = d.dot(wt) * w.pivot_inv[i];
                        }
                    }
                    let sol = &mut w.sol[nv..nv + nr];
                    for k in 0..nr {
                        let ck = w.rows[k].0;
                        let yk = &w.y[k * nv..(k + 1) * nv];
                        for l in (if symmetric { k } else { 0 })..nr {
                            let len = w.common[ck * nc + w.rows[l].0];
                            let zl = &w.z[l * nv..l * nv + len];
                            let a: f64 = yk[..len].iter().zip(zl).map(|(y, z)| y * z).sum();
                            // Column-major (l, k); for the symmetric case its lower triangle.
                            w.schur[k * nr + l] = a;
                        }
                        sol[k] = w.b[k] - w.rows[k].1.dot(&w.jx0[ck]);
                    }
                    let mut ok = symmetric && {
                        w.b[..nr].copy_from_slice(sol);
                        crate::math::cholesky_solve_in_place(&mut w.schur, nr, sol)
                    };
                    if !ok {
                        if symmetric {
                            // Not positive definite after all (redundant rows): LU of the whole.
                            sol.copy_from_slice(&w.b[..nr]);
                            for k in 0..nr {
                                for l in k..nr {
                                    let len = w.common[w.rows[k].0 * nc + w.rows[l].0];
                                    let a: f64 = w.y[k * nv..k * nv + len]
                                        .iter()
                                        .zip(&w.z[l * nv..l * nv + len])
                                        .map(|(y, z)| y * z)
                                        .sum();
                                    w.schur[k * nr + l] = a;
                                    w.schur[l * nr + k] = a;
                                }
                            }
                        } else {
                            // Entry (k, l) was written at k·nr + l: transpose to column-major.
                            for k in 0..nr {
                                for l in 0..k {
                                    w.schur.swap(k * nr + l, l * nr + k);
                                }
                            }
                        }
                        ok = crate::math::lu_solve_in_place(&mut w.schur, nr, sol, &mut w.swaps);
                    }
                    ok
                } else {
                    let dim = nv + nr;
                    let kkt = &mut w.kkt[..dim * dim];
                    kkt.fill(0.0);
                    for c in 0..nv {
                        for r in 0..nv {
                            kkt[c * dim + r] = self.data.mass_matrix[(r, c)];
                        }
                    }
                    for (k, (ci, r, d)) in w.rows.iter().enumerate() {
                        let j = &self.data.contact_jacobians[self.contacts[*ci].end_effector.idx()];
                        for col in 0..nv {
                            let jc = j.column(col);
                            kkt[col * dim + nv + k] = r.x * jc[0] + r.y * jc[1] + r.z * jc[2];
                            kkt[(nv + k) * dim + col] = -(d.x * jc[0] + d.y * jc[1] + d.z * jc[2]);
                        }
                    }
                    let sol = &mut w.sol[..dim];
                    sol[..nv].copy_from_slice(&w.rhs0);
                    sol[nv..].copy_from_slice(&w.b[..nr]);
                    let ok = crate::math::lu_solve_in_place(kkt, dim, sol, &mut w.swaps);
                    w.vdot.copy_from_slice(&sol[..nv]);
                    ok
                };
                if !solved {
                    return Err(Error::invalid(
                        "simulation",
                        format!("singular contact dynamics at t = {:.4} s", self.time),
                    ));
                }
                let sol = &w.sol;
                w.force.fill(Vec3::zeros());
                for (k, (ci, _, d)) in w.rows.iter().enumerate() {
                    w.force[*ci] += d * sol[nv + k];
                }
            }
            // Contact forces and mode changes.
            let mut changed = false;
            if factored {
                // M⁻¹·Σ Jᵀ·f = L⁻¹·D⁻¹·Σ Wᵀ·f.
                w.vdot.fill(0.0);
                for (ci, f) in w.force.iter().enumerate() {
                    if self.contacts[ci].mode == ContactMode::Free && *f == Vec3::zeros() {
                        continue;
                    }
                    let sup = &w.support[ci];
                    for (wt, &i) in w.wc[ci * nv..ci * nv + sup.len()].iter().zip(sup) {
                        w.vdot[i] += wt.dot(f);
                    }
                }
                for (a, p) in w.vdot.iter_mut().zip(&w.pivot_inv) {
                    *a *= p;
                }
                crate::dynamics::mass_matrix_solve_l(m, &self.data, &mut w.vdot);
                for (a, x) in w.vdot.iter_mut().zip(&w.x0) {
                    *a += x;
                }
            }
            let holds = self.holds;
            if world {
                // A corner: the end effector's force `f = a·n + b·t + c·n_w` over its hold's
                // normal, the corner's tangent `t = n × n_w` and the obstacle's normal (the
                // rows' directions there), the obstacle's share `c·n_w`.
                for k in holds..nc {
                    let o = &self.contacts[k];
                    if !(o.corner && o.mode == ContactMode::Stick) {
                        continue;
                    }
                    let Some(h) = (0..holds).find(|&h| {
                        let c = &self.contacts[h];
                        c.end_effector == o.end_effector && c.mode == ContactMode::Stick
                    }) else {
                        continue;
                    };
                    let nw = o.hold.normal;
                    if let Some(c) = corner_share(self.contacts[h].hold.normal, nw, &w.force[h]) {
                        w.force[k] = nw * c;
                        w.force[h] -= nw * c;
                    }
                }
            }
            let mut event = |e: Event, i: usize| {
                // (The obstacle contacts give none.)
                if i < holds {
                    w.events.push(e);
                }
            };
            for (i, c) in self.contacts.iter_mut().enumerate() {
                c.force = w.force[i];
                let (fnrm, ft) = c.hold.split(&c.force);
                let mu = c.hold.friction.unwrap_or(0.0);
                let a = c.hold.max_pull_force;
                match c.mode {
                    // An obstacle met with a 3-D stop that would pull (the point arrives
                    // moving along the surface) may still push while sliding: tried first.
                    ContactMode::Stick if i >= holds && !c.corner && fnrm < -a - 1e-9 => {
                        let along = ft.try_normalize(1e-12).unwrap_or_else(Vec3::zeros);
                        c.mode = ContactMode::Slide { direction: -along };
                        changed = true;
                    }
                    ContactMode::Stick => {
                        if fnrm < -a - 1e-9 {
                            c.mode = ContactMode::Free;
                            c.height = 0.0;
                            event(Event::Release { contact: i }, i);
                            changed = true;
                        } else if ft.norm() > mu * (fnrm + a) + 1e-9 {
                            let angle = ft.norm().atan2(fnrm);
                            c.mode = ContactMode::Slide {
                                direction: -ft.normalize(),
                            };
                            // (Its event once the step's passes are done: a contact that
                            // lets go in a later pass has let go, not slipped.)
                            w.slipped[i] = Some((angle, fnrm, c.anchor));
                            changed = true;
                        }
                    }
                    ContactMode::Slide { .. } => {
                        if fnrm < -a - 1e-9 {
                            c.mode = ContactMode::Free;
                            c.height = 0.0;
                            event(Event::Release { contact: i }, i);
                            changed = true;
                        }
                    }
                    ContactMode::Free => {}
                }
            }
            if !changed {
                break;
            }
        }
        for (i, c) in self.contacts[..self.holds].iter().enumerate() {
            if let (Some((angle, normal_force, at)), false) =
                (w.slipped[i], c.mode == ContactMode::Free)
            {
                w.events.push(Event::Slip {
                    contact: i,
                    angle,
                    normal_force,
                    at,
                });
            }
        }
        // Integrate (semi-implicit Euler).
        for i in 0..nv {
            self.v[i] += w.vdot[i] * dt;
        }
        let (lin, ang) = m.base.rows_to_wrench(&self.v[..m.base.nv()]);
        self.base.translation = Translation3::from(self.base.translation.vector + lin * dt);
        if ang.norm() > 0.0 {
            self.base.rotation =
                UnitQuaternion::from_axis_angle(&Unit::new_normalize(ang), ang.norm() * dt)
                    * self.base.rotation;
        }
        for j in 0..m.nq() {
            self.q[j] += self.v[off + j] * dt;
        }
        self.time += dt;
        // Sliding contacts stick again once their tangential velocity has died out.
        let sliding = self
            .contacts
            .iter()
            .any(|c| matches!(c.mode, ContactMode::Slide { .. }));
        if sliding {
            crate::kinematics::forward_kinematics(m, &mut self.data, &self.base, &self.q)?;
            crate::kinematics::contact_jacobians(m, &mut self.data);
        }
        w.v.copy_from_slice(&self.v);
        // A hold is a disc of `capture_radius` about its position: a contact that slides past
        // its edge falls off it (it touches again only from above, as any free contact).
        if sliding {
            for (i, c) in self.contacts[..self.holds].iter_mut().enumerate() {
                if !matches!(c.mode, ContactMode::Slide { .. }) {
                    continue;
                }
                let off = self.data.contact_positions[c.end_effector.idx()] - c.hold.position;
                let depth = c.hold.normal.dot(&off);
                if (off - c.hold.normal * depth).norm() > self.capture_radius {
                    c.mode = ContactMode::Free;
                    c.height = depth;
                    c.force = Vec3::zeros();
                    w.events.push(Event::Release { contact: i });
                }
            }
        }
        for c in &mut self.contacts {
            if let ContactMode::Slide { direction } = c.mode {
                let pdv = point_velocity(&self.data.contact_jacobians[c.end_effector.idx()], &w.v);
                let vt = pdv - c.hold.normal * pdv.dot(&c.hold.normal);
                if vt.dot(&direction) <= 1e-4 {
                    c.mode = ContactMode::Stick;
                    c.anchor = self.data.contact_positions[c.end_effector.idx()];
                }
            }
        }
        if self.v.iter().any(|x| !x.is_finite() || x.abs() > 1e3)
            || self.q.iter().any(|x| !x.is_finite())
        {
            return Err(Error::invalid(
                "simulation",
                format!(
                    "diverged at t = {:.4} s (non-finite or runaway velocity)",
                    self.time
                ),
            ));
        }
        Ok(&self.work.events)
    }

    /// Every end effector's contact point (world) at the start of the last step, in the
    /// model's order.
    pub fn end_effector_points(&self) -> &[Vec3] {
        &self.data.contact_positions
    }

    /// The events of the last step.
    pub fn events(&self) -> &[Event] {
        &self.work.events
    }

    /// Total mechanical energy (kinetic + gravitational potential) (J).
    ///
    /// # Errors
    /// As [`crate::forward_kinematics`].
    pub fn energy(&mut self) -> Result<f64> {
        crate::kinematics::forward_kinematics(self.model, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::center_of_mass(self.model, &mut self.data);
        let t = crate::dynamics::kinetic_energy(self.model, &mut self.data, &self.v)?;
        Ok(t - self.model.mass * self.gravity.dot(&self.data.com))
    }

    /// What each end effector's force sensor reads: the sum of its contacts' forces at the
    /// last step (world, N; the holds' on the robot), into `out` (one per end effector; extra
    /// entries are left alone). No allocation.
    pub fn end_effector_forces(&self, out: &mut [Vec3]) {
        for f in out.iter_mut() {
            *f = Vec3::zeros();
        }
        for c in &self.contacts {
            if let Some(f) = out.get_mut(c.end_effector.idx()) {
                *f += c.force;
            }
        }
    }

    /// Contact point of contact `i` (world) at the current state.
    ///
    /// # Errors
    /// As [`crate::forward_kinematics`] (a non-finite state).
    pub fn contact_point(&mut self, i: usize) -> Result<Vec3> {
        crate::kinematics::forward_kinematics(self.model, &mut self.data, &self.base, &self.q)?;
        crate::kinematics::contact_positions(self.model, &mut self.data);
        Ok(self.data.contact_positions[self.contacts[i].end_effector.idx()])
    }
}

/// The contact forces (world) into `w.force` when every made contact sticks in 3-D, from
/// the rows' system in world axes: `G·f = b − J·x0` with `G = J·M⁻¹·Jᵀ` assembled from 3 × 3
/// blocks `G_ab = Σ_t W_a[t]·D⁻¹_t·W_b[t]ᵀ` over the two contacts' common support, and the
/// Baumgarte acceleration `b = −J̇v − kp·(p − anchor) − kd·J·v` per contact. `false` when `G`
/// is not positive definite (redundant contacts). Does not allocate.
fn world_forces(
    data: &Data,
    contacts: &[SimContact],
    dj: &[Vec3],
    gains: (f64, f64),
    w: &mut Work,
) -> bool {
    let nc = contacts.len();
    let nv = w.v.len();
    w.made.clear();
    // (An obstacle's contact in a corner has no rows of its own: its hold's three fix the
    // point, and their force is split below.)
    w.made
        .extend((0..nc).filter(|&i| contacts[i].mode == ContactMode::Stick && !contacts[i].corner));
    let na = w.made.len();
    w.force.fill(Vec3::zeros());
    for (a, &ca) in w.made.iter().enumerate() {
        let c = &contacts[ca];
        let e = c.end_effector.idx();
        let sup = &w.support[ca];
        let mut pv = Vec3::zeros();
        let jac = data.contact_jacobians[e].as_slice();
        for &i in sup {
            pv += Vec3::from_column_slice(&jac[3 * i..3 * i + 3]) * w.v[i];
        }
        w.point_v[ca] = pv;
        let err = data.contact_positions[e] - c.anchor;
        let (kp, kd) = gains;
        w.rhs3[a] = -dj[e] - err * kp - pv * kd - w.jx0[ca];
        let wa = &w.wc[ca * nv..ca * nv + sup.len()];
        for (b, &cb) in w.made.iter().enumerate().skip(a) {
            let len = w.common[ca * nc + cb];
            let wb = &w.wc[cb * nv..cb * nv + len];
            // G_ba = Σ W_b·D⁻¹·W_aᵀ: rows of contact b, columns of contact a.
            let mut g = Mat3::zeros();
            for ((x, y), &i) in wb.iter().zip(&wa[..len]).zip(sup) {
                g += (x * w.pivot_inv[i]) * y.transpose();
            }
            w.blocks[b * na + a] = g;
        }
    }
    if !crate::math::block_cholesky_solve(&mut w.blocks[..na * na], &mut w.rhs3[..na]) {
        return false;
    }
    for (a, &ca) in w.made.iter().enumerate() {
        w.force[ca] = w.rhs3[a];
    }
    true
}

/// The obstacle's share of an end effector's force `f` in a corner of a hold with normal `n`
/// and an obstacle with normal `nw`: `c` of `f = a·n + b·t + c·nw`, `t = n × nw` (the rows'
/// directions there). `None` for parallel normals.
fn corner_share(n: Vec3, nw: Vec3, f: &Vec3) -> Option<f64> {
    let t = n.cross(&nw).try_normalize(1e-9)?;
    Some((Mat3::from_columns(&[n, t, nw]).try_inverse()? * f).z)
}

/// `J·v` for a 3 × nv point Jacobian: the point's velocity (world), without allocating.
fn point_velocity(j: &DMatrix<f64>, v: &DVector<f64>) -> Vec3 {
    let mut p = Vec3::zeros();
    for col in 0..v.len() {
        for r in 0..3 {
            p[r] += j[(r, col)] * v[col];
        }
    }
    p
}
