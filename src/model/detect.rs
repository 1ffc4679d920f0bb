//! The automatic end-effector rule: which links end the limbs a roboticist would name, and,
//! leaf by leaf, why (`climb robot --explain`).
//!
//! The rule reads the URDF itself first and names last:
//! 1. **Frames.** A link welded to another link of its body, with no collision geometry and
//!    negligible mass (at most 1e-3 of the robot's), is a frame: it never makes a limb of its
//!    own. A link whose name holds a sensor word (`camera`, `optical`, `imu`, `lidar`,
//!    `laser`, `ft`, `fsr`, …, see [`SENSOR_WORDS`]) is a sensor frame and is never a contact.
//! 2. **Bodies that are no limb**, pruned from the tips inward until none is left:
//!    - a sensor or cosmetic body: a leaf body on a joint with no collision geometry and
//!      negligible mass;
//!    - a rotor or wheel: a leaf body on an unlimited rotation (continuous, or a range of a
//!      full turn or more) whose centre of mass lies on the axis (within 5 mm), hanging from
//!      the base or from a branching body through such joints only (propellers, the wheels
//!      and casters of a mobile base; a wheel at the end of a leg is part of the leg);
//!    - a head or sensor mount: a leaf body whose link or joint name holds one of
//!      [`MOUNT_WORDS`] (`head`, `neck`, `camera`, `lidar`, `torso`, …), the last resort the
//!      structure cannot decide.
//! 3. **Hands.** Where a limb's tip body (below the base) carries two or more short, light
//!    chains (each reaches at most half as far as the limb does from the base to that body,
//!    and weighs at most 10 % of the robot), those chains are fingers and the body is the
//!    palm: one end effector. A single such chain makes a hand only when its name holds a
//!    finger word (`finger`, `jaw`, `thumb`, …: a one-jaw gripper).
//! 4. **Limbs.** Of the tip bodies left, one ends a limb when its path holds a movable joint
//!    that no longer limb's path holds (side branches of a longer limb are not limbs).
//! 5. **The contact link** of a limb: a link of the tip body named as a contact (`contact`,
//!    `sole`, `foot`, `toe`, `grasp`, `tcp`, `tip`, `tool`, `ee`, `flange`, `gripper`, in
//!    that order, see [`CONTACT_WORDS`]); else such a leaf frame fixed to a body above it on
//!    the limb's unbranched tail (a `contact_1` frame beside a wheel); else, for a palm, the
//!    link the fingers attach to; else the leaf of the tip body farthest from its origin
//!    (not a sensor frame); else the body's own link.
//!
//! Names are split into words at `_`, `-`, `.`, `/`, spaces and lower-to-upper case changes
//! (`CameraDepth_frame` is `camera depth frame`), and compared without case.

use super::types::*;

/// Words that make a link a sensor frame (never a contact).
pub const SENSOR_WORDS: &[&str] = &[
    "camera",
    "cam",
    "optical",
    "depth",
    "rgb",
    "rgbd",
    "imu",
    "gyro",
    "accelerometer",
    "lidar",
    "laser",
    "velodyne",
    "hokuyo",
    "kinect",
    "xtion",
    "realsense",
    "d435",
    "d435i",
    "sonar",
    "radar",
    "range",
    "ft",
    "fts",
    "fsr",
    "sensor",
    "antenna",
    "microphone",
    "mic",
    "speaker",
    "skin",
    "gaze",
    "eye",
    "eyes",
];

/// Words that make a leaf body a head, a sensor mount or a trunk segment: not a limb.
pub const MOUNT_WORDS: &[&str] = &[
    "head",
    "neck",
    "camera",
    "cam",
    "eye",
    "eyes",
    "gaze",
    "lidar",
    "laser",
    "velodyne",
    "hokuyo",
    "kinect",
    "xtion",
    "realsense",
    "rgbd",
    "d435",
    "d435i",
    "sonar",
    "radar",
    "antenna",
    "screen",
    "display",
    "torso",
    "chest",
    "trunk",
    "waist",
    "pelvis",
];

/// Words that name a contact link, best first.
pub const CONTACT_WORDS: &[&[&str]] = &[
    &["contact"],
    &["sole"],
    &["foot", "feet"],
    &["toe"],
    &["grasp", "grasping"],
    &["tcp"],
    &["tip", "fingertip"],
    &["tool"],
    &["ee", "eef", "effector", "endeffector"],
    &["flange"],
    &["gripper"],
];

/// Words that make a single short chain a finger.
pub const FINGER_WORDS: &[&str] = &[
    "finger",
    "fingers",
    "fingertip",
    "jaw",
    "thumb",
    "claw",
    "mover",
    "pincer",
    "phalanx",
    "knuckle",
    "nail",
];

/// A body of this fraction of the robot's mass, or less, is negligible.
const NEGLIGIBLE_MASS: f64 = 1e-3;
/// A rotor's centre of mass is this close to its axis (m).
const ROTOR_AXIS_TOLERANCE: f64 = 5e-3;
/// A finger reaches at most this fraction of the limb's length up to the palm...
const FINGER_REACH: f64 = 0.5;
/// ...and weighs at most this fraction of the robot.
const FINGER_MASS: f64 = 0.1;

/// Why one leaf link of a model is, or is not, an end effector of the automatic rule.
#[derive(Clone, Debug, PartialEq)]
pub struct LeafChoice {
    /// The link (a leaf of the tree, or a chosen link that is not one: a palm).
    pub link: LinkId,
    /// Whether the rule makes it an end effector.
    pub chosen: bool,
    /// Why, in words.
    pub why: String,
}

/// The words of a name, lower case.
pub(crate) fn words(name: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let chars: Vec<char> = name.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        let prev = i.checked_sub(1).map(|k| chars[k]);
        let next = chars.get(i + 1).copied();
        let boundary = c.is_uppercase()
            && match prev {
                Some(p) if p.is_lowercase() => true,
                Some(p) if p.is_uppercase() => next.is_some_and(|n| n.is_lowercase()),
                _ => false,
            };
        if boundary && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        cur.extend(c.to_lowercase());
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn has_word<'a>(name: &str, list: &[&'a str]) -> Option<&'a str> {
    let w = words(name);
    list.iter().copied().find(|x| w.iter().any(|y| y == x))
}

/// The rank of a contact name (0 best), or `None` (also for a sensor's or a finger's name).
/// `gripper`, the last, names only a frame (`frame`): a gripper's physical parts are many.
fn contact_rank(name: &str, frame: bool) -> Option<usize> {
    if has_word(name, SENSOR_WORDS).is_some() || has_word(name, FINGER_WORDS).is_some() {
        return None;
    }
    let w = words(name);
    CONTACT_WORDS
        .iter()
        .position(|set| set.iter().any(|x| w.iter().any(|y| y == x)))
        .filter(|&r| frame || r + 1 < CONTACT_WORDS.len())
}

/// Why a body is not part of any limb.
#[derive(Clone, Debug)]
enum Pruned {
    /// No collision geometry and this mass (kg).
    Sensor(f64),
    Rotor,
    /// The name that holds the word, and the word.
    Mount(String, &'static str),
    /// A finger of this palm.
    Finger(usize),
}

/// The automatic rule, leaf by leaf (see the module doc), in link order: every leaf link,
/// and every chosen link that is not a leaf (a palm).
pub fn explain_end_effectors(model: &Model) -> Vec<LeafChoice> {
    Detection::new(model).explain()
}

/// The links the automatic rule chooses, in link order.
pub(crate) fn detect(model: &Model) -> Vec<LinkId> {
    let mut v: Vec<LinkId> = Detection::new(model).tips.iter().map(|t| t.link).collect();
    v.sort();
    v
}

/// One limb end the rule chose.
struct Tip {
    /// The tip body it was found from.
    body: usize,
    link: LinkId,
    why: String,
}

struct Detection<'a> {
    model: &'a Model,
    link_children: Vec<Vec<usize>>,
    sensor_link: Vec<Option<&'static str>>,
    /// A frame: not its body's own link, no collision geometry, negligible mass.
    frame: Vec<bool>,
    pruned: Vec<Option<Pruned>>,
    /// Tip bodies that are side branches of a longer limb, with their depth.
    side: Vec<Option<u32>>,
    tips: Vec<Tip>,
}

fn reach(model: &Model, l: usize) -> f64 {
    model.links[l].body_from_link.translation.vector.norm()
}

/// Whether joint `j` turns without bound: continuous, or revolute over more than two full
/// turns (Gazebo's `±1e16` for propellers; an arm's `±2π` is a bounded joint).
fn unbounded(j: &Joint) -> bool {
    j.kind == JointKind::Continuous
        || (j.kind == JointKind::Revolute
            && j.upper - j.lower > 4.0 * std::f64::consts::TAU / 2.0 + 1e-9)
}

/// When leaf body `b` is a rotor or wheel (see the module doc): it and the bodies carrying
/// it up to the base or a branching body.
fn rotor_chain(model: &Model, body_children: &[Vec<usize>], b: usize) -> Option<Vec<usize>> {
    let joint = |b: usize| model.bodies[b].joint.map(|j| &model.joints[j.idx()]);
    let body = &model.bodies[b];
    let j = joint(b).filter(|j| unbounded(j))?;
    let axis = j.axis.normalize();
    let off_axis = (body.com - axis * body.com.dot(&axis)).norm();
    if body.mass > 0.0 && off_axis > ROTOR_AXIS_TOLERANCE {
        return None;
    }
    let mut chain = vec![b];
    let mut p = body.parent.map_or(0, |p| p.idx());
    loop {
        if p == 0 || body_children[p].len() >= 2 {
            return Some(chain);
        }
        let carrier = joint(p).is_some_and(|j| unbounded(j) || j.kind == JointKind::Prismatic);
        if !carrier {
            return None;
        }
        chain.push(p);
        p = model.bodies[p].parent.map_or(0, |q| q.idx());
    }
}

/// The deepest link that is an ancestor of (or equal to) every link of `links`.
fn common_ancestor(model: &Model, links: &[usize]) -> Option<usize> {
    let chain = |l: usize| {
        let mut v = vec![l];
        let mut c = l;
        while let Some(p) = model.links[c].parent {
            v.push(p.idx());
            c = p.idx();
        }
        v.reverse();
        v
    };
    let mut common = chain(*links.first()?);
    for &l in &links[1..] {
        let other = chain(l);
        let n = common
            .iter()
            .zip(&other)
            .take_while(|(a, b)| a == b)
            .count();
        common.truncate(n);
    }
    common.last().copied()
}

impl<'a> Detection<'a> {
    fn new(model: &'a Model) -> Self {
        let nl = model.links.len();
        let nb = model.bodies.len();
        let negligible = NEGLIGIBLE_MASS * model.mass;
        let mut link_children = vec![Vec::new(); nl];
        for (i, l) in model.links.iter().enumerate() {
            if let Some(p) = l.parent {
                link_children[p.idx()].push(i);
            }
        }
        // A body's own link is the body, not a frame on it.
        let sensor_link: Vec<Option<&'static str>> = (0..nl)
            .map(|i| {
                let l = &model.links[i];
                (model.bodies[l.body.idx()].link.idx() != i)
                    .then(|| has_word(&l.name, SENSOR_WORDS))
                    .flatten()
            })
            .collect();
        let frame: Vec<bool> = (0..nl)
            .map(|i| {
                let l = &model.links[i];
                model.bodies[l.body.idx()].link.idx() != i
                    && l.collisions.is_empty()
                    && l.inertial.as_ref().map_or(0.0, |m| m.mass) <= negligible
            })
            .collect();
        let mut body_children = vec![Vec::new(); nb];
        for (b, body) in model.bodies.iter().enumerate() {
            if let Some(p) = body.parent {
                body_children[p.idx()].push(b);
            }
        }
        let mut body_links = vec![Vec::new(); nb];
        for (i, l) in model.links.iter().enumerate() {
            body_links[l.body.idx()].push(i);
        }
        let collides = |b: usize| {
            body_links[b]
                .iter()
                .any(|&l| !model.links[l].collisions.is_empty())
        };
        // Bottom-up: the subtree's mass, and a bound on how far it reaches from the body's
        // origin (exact for a straight chain).
        let mut path_len = vec![0.0f64; nb];
        for b in 1..nb {
            let body = &model.bodies[b];
            let p = body.parent.map_or(0, |p| p.idx());
            path_len[b] = path_len[p] + body.parent_from_joint.translation.vector.norm();
        }
        let mut sub_mass: Vec<f64> = model.bodies.iter().map(|b| b.mass).collect();
        let mut radius: Vec<f64> = (0..nb)
            .map(|b| {
                body_links[b]
                    .iter()
                    .map(|&l| reach(model, l))
                    .fold(0.0, f64::max)
            })
            .collect();
        for b in (1..nb).rev() {
            if let Some(p) = model.bodies[b].parent {
                let p = p.idx();
                sub_mass[p] += sub_mass[b];
                let r = model.bodies[b].parent_from_joint.translation.vector.norm() + radius[b];
                radius[p] = radius[p].max(r);
            }
        }
        let mut pruned: Vec<Option<Pruned>> = vec![None; nb];
        let mut palm: Vec<Option<(usize, usize)>> = vec![None; nb];
        for b in (1..nb).rev() {
            if pruned[b].is_some() {
                continue;
            }
            let body = &model.bodies[b];
            let active: Vec<usize> = body_children[b]
                .iter()
                .copied()
                .filter(|&c| pruned[c].is_none())
                .collect();
            if active.is_empty() {
                if model.mass > 0.0 && !collides(b) && body.mass <= negligible {
                    pruned[b] = Some(Pruned::Sensor(body.mass));
                } else if let Some(chain) = rotor_chain(model, &body_children, b) {
                    for c in chain {
                        pruned[c] = Some(Pruned::Rotor);
                    }
                } else {
                    let root = model.links[body.link.idx()].name.as_str();
                    let joint = body
                        .joint
                        .map_or("", |j| model.joints[j.idx()].name.as_str());
                    pruned[b] = [root, joint].into_iter().find_map(|n| {
                        has_word(n, MOUNT_WORDS).map(|w| Pruned::Mount(n.to_string(), w))
                    });
                }
                continue;
            }
            // A palm: a tip (below the base) whose unpruned children are finger chains.
            if body.depth == 0 {
                continue;
            }
            let short = |c: usize| {
                let reach = model.bodies[c].parent_from_joint.translation.vector.norm() + radius[c];
                reach <= FINGER_REACH * path_len[b]
                    && (model.mass <= 0.0 || sub_mass[c] <= FINGER_MASS * model.mass)
            };
            let named = |c: usize| {
                let cb = &model.bodies[c];
                has_word(&model.links[cb.link.idx()].name, FINGER_WORDS).is_some()
                    || cb.joint.is_some_and(|j| {
                        has_word(&model.joints[j.idx()].name, FINGER_WORDS).is_some()
                    })
            };
            // One chain is a finger by its name, or when the body already holds fixed
            // fingers (a gripper with one moving jaw).
            let fixed_fingers = body_links[b]
                .iter()
                .any(|&l| has_word(&model.links[l].name, FINGER_WORDS).is_some());
            let hand = if active.len() >= 2 {
                active.iter().all(|&c| short(c))
            } else {
                let c = active[0];
                body_children[c].iter().all(|&g| pruned[g].is_some())
                    && short(c)
                    && (named(c) || fixed_fingers)
            };
            if !hand {
                continue;
            }
            let attach: Vec<usize> = active
                .iter()
                .filter_map(|&c| model.links[model.bodies[c].link.idx()].parent)
                .map(|l| l.idx())
                .collect();
            let link = common_ancestor(model, &attach)
                .filter(|&l| model.links[l].body.idx() == b)
                .unwrap_or(body.link.idx());
            palm[b] = Some((link, active.len()));
            let mut stack: Vec<usize> = body_children[b].clone();
            while let Some(c) = stack.pop() {
                pruned[c] = Some(Pruned::Finger(b));
                palm[c] = None;
                stack.extend(body_children[c].iter().copied());
            }
        }
        // Re-label fingers of fingers with the outermost palm.
        for b in 1..nb {
            if let Some(Pruned::Finger(p)) = pruned[b] {
                if let Some(Pruned::Finger(q)) = pruned[p] {
                    pruned[b] = Some(Pruned::Finger(q));
                }
            }
        }
        let tip: Vec<bool> = (0..nb)
            .map(|b| {
                b != 0
                    && pruned[b].is_none()
                    && body_children[b].iter().all(|&c| pruned[c].is_some())
            })
            .collect();
        let depth: Vec<u32> = model.bodies.iter().map(|b| b.depth).collect();
        let mut longest = vec![0u32; nb];
        for b in (1..nb).rev() {
            if tip[b] {
                longest[b] = longest[b].max(depth[b]);
            }
            if let Some(p) = model.bodies[b].parent {
                longest[p.idx()] = longest[p.idx()].max(longest[b]);
            }
        }
        let mut side = vec![None; nb];
        let mut d = Detection {
            model,
            link_children,
            sensor_link,
            frame,
            pruned,
            side: Vec::new(),
            tips: Vec::new(),
        };
        for b0 in (1..nb).filter(|&b| tip[b]) {
            let dep = depth[b0];
            let mut b = b0;
            while b != 0 && longest[b] != dep {
                b = model.bodies[b].parent.map_or(0, |p| p.idx());
            }
            if b == 0 || dep == 0 {
                side[b0] = Some(dep);
                continue;
            }
            let tip = d.contact_link(b0, &body_links, &body_children, palm[b0]);
            d.tips.push(tip);
        }
        d.side = side;
        d
    }

    /// The best contact-named link among `links` (not a sensor frame): lowest rank, then a
    /// frame before a physical link, then farthest from its body's origin.
    fn best_contact(&self, links: impl Iterator<Item = usize>) -> Option<usize> {
        links
            .filter(|&l| self.sensor_link[l].is_none())
            .filter_map(|l| self.rank(l).map(|r| (r, !self.frame[l], l)))
            .min_by(|a, b| {
                (a.0, a.1)
                    .cmp(&(b.0, b.1))
                    .then(reach(self.model, b.2).total_cmp(&reach(self.model, a.2)))
            })
            .map(|(_, _, l)| l)
    }

    fn rank(&self, l: usize) -> Option<usize> {
        contact_rank(&self.model.links[l].name, self.frame[l])
    }

    fn contact_word(&self, l: usize) -> &'static str {
        CONTACT_WORDS[self.rank(l).unwrap_or(0)][0]
    }

    /// Step 5 of the rule for tip body `b0`.
    fn contact_link(
        &self,
        b0: usize,
        body_links: &[Vec<usize>],
        body_children: &[Vec<usize>],
        palm: Option<(usize, usize)>,
    ) -> Tip {
        let model = self.model;
        let name = |l: usize| model.links[l].name.as_str();
        let (link, why) = if let Some(l) = self.best_contact(body_links[b0].iter().copied()) {
            (
                l,
                format!("a contact link by its name ('{}')", self.contact_word(l)),
            )
        } else if let Some(l) = self.tail_contact(b0, body_links, body_children) {
            (
                l,
                format!(
                    "a contact frame by its name ('{}'), fixed beside '{}' at the end of the \
                     limb",
                    self.contact_word(l),
                    name(model.bodies[b0].link.idx())
                ),
            )
        } else if let Some((l, k)) = palm {
            (l, format!("the palm where {k} finger chains branch"))
        } else {
            let leaf = |l: usize| {
                self.sensor_link[l].is_none()
                    && self.link_children[l].iter().all(|&c| {
                        let cb = model.links[c].body.idx();
                        if cb == b0 {
                            self.sensor_link[c].is_some()
                        } else {
                            self.pruned[cb].is_some()
                        }
                    })
            };
            let far = body_links[b0]
                .iter()
                .copied()
                .filter(|&l| leaf(l))
                .max_by(|&a, &b| reach(model, a).total_cmp(&reach(model, b)).then(b.cmp(&a)));
            match far {
                Some(l) if l != model.bodies[b0].link.idx() => (
                    l,
                    format!(
                        "the leaf of its body farthest from the body's origin ({:.3} m)",
                        reach(model, l)
                    ),
                ),
                _ => (
                    model.bodies[b0].link.idx(),
                    "its body's own link".to_string(),
                ),
            }
        };
        let body = model.links[link].body.idx();
        Tip {
            body: b0,
            link: LinkId(link as u32),
            why: format!(
                "ends a limb of {} movable joint(s); {why}",
                model.bodies[body].depth
            ),
        }
    }

    /// A contact-named leaf frame on a body above `b0` on the limb's unbranched tail.
    fn tail_contact(
        &self,
        b0: usize,
        body_links: &[Vec<usize>],
        body_children: &[Vec<usize>],
    ) -> Option<usize> {
        let model = self.model;
        let mut child = b0;
        let mut p = model.bodies[b0].parent?.idx();
        while p != 0 {
            let others = body_children[p]
                .iter()
                .any(|&c| c != child && self.pruned[c].is_none());
            if others {
                return None;
            }
            let leaves = body_links[p]
                .iter()
                .copied()
                .filter(|&l| self.link_children[l].is_empty());
            if let Some(l) = self.best_contact(leaves) {
                return Some(l);
            }
            child = p;
            p = model.bodies[p].parent?.idx();
        }
        None
    }

    fn explain(&self) -> Vec<LeafChoice> {
        let model = self.model;
        let name = |l: usize| model.links[l].name.clone();
        let mut out = Vec::new();
        for (l, link) in model.links.iter().enumerate() {
            let tip = self.tips.iter().find(|t| t.link.idx() == l);
            if let Some(t) = tip {
                out.push(LeafChoice {
                    link: LinkId(l as u32),
                    chosen: true,
                    why: t.why.clone(),
                });
                continue;
            }
            if !self.link_children[l].is_empty() {
                continue;
            }
            let b = link.body.idx();
            let why = if b == 0 {
                "fixed to the base: no joint moves it".to_string()
            } else if let Some(w) = self.sensor_link[l] {
                format!("a sensor frame ('{w}' in its name)")
            } else if let Some(p) = &self.pruned[b] {
                match p {
                    Pruned::Sensor(m) => format!(
                        "a sensor or cosmetic part: no collision geometry and {m:.3} kg, at most \
                         {NEGLIGIBLE_MASS:e} of the robot's mass"
                    ),
                    Pruned::Rotor => "a rotor or wheel: an unlimited rotation with its centre of \
                                      mass on the axis, off the base or a branching body"
                        .to_string(),
                    Pruned::Mount(n, w) => {
                        format!("a head, sensor mount or trunk segment ('{w}' in '{n}')")
                    }
                    Pruned::Finger(p) => format!(
                        "a finger of the hand whose palm is '{}'",
                        self.tips.iter().find(|t| t.body == *p).map_or_else(
                            || name(model.bodies[*p].link.idx()),
                            |t| name(t.link.idx())
                        )
                    ),
                }
            } else if let Some(d) = self.side[b] {
                format!(
                    "every joint on its path also carries a longer limb (a side branch of depth \
                     {d})"
                )
            } else if let Some(t) = self.tips.iter().find(|t| {
                t.body == b || {
                    // On the same limb's tail above the tip body.
                    let mut x = Some(t.body);
                    let tb = model.links[t.link.idx()].body.idx();
                    let mut on = false;
                    while let Some(y) = x {
                        if y == b {
                            on = true;
                            break;
                        }
                        if y == tb {
                            break;
                        }
                        x = model.bodies[y].parent.map(|p| p.idx());
                    }
                    on
                }
            }) {
                format!("'{}' is this limb's contact link", name(t.link.idx()))
            } else {
                format!(
                    "a frame on '{}', which carries more of its limb",
                    name(model.bodies[b].link.idx())
                )
            };
            out.push(LeafChoice {
                link: LinkId(l as u32),
                chosen: false,
                why,
            });
        }
        out
    }
}
