//! Support regions: where the centre of mass of a stance may be, projected on the plane
//! normal to gravity, with every contact force in its cone and (the torque-limited region)
//! every joint torque within its limit, at the stance's joint configuration, as in the
//! "feasible region" of the legged-robot literature (Orsolino et al., RA-L 2018/2020); and
//! the friction-only region beside it (on flat ground, the classical support polygon).
//!
//! The centre of mass moves as if the robot's weight moved on its chassis: a shift `δ` adds
//! the gravity moment `δ × m·g` to the base balance, and the joints' own gravity torques stay
//! those of the configuration. The region is the projection of the force program's
//! polyhedron on `δ`; it is computed by iterative projection (Bretl and Lall, IEEE T-RO
//! 2008): one linear program per direction (the warm simplex, only the cost changing), the
//! inner polygon (the support points found) and the outer one (their supporting lines)
//! refined where they differ most, until their areas differ by less than a tolerance.

use crate::check::CheckSettings;
use crate::error::{Error, Result};
use crate::holds::HoldSet;
use crate::math::Vec3;
use crate::model::Model;
use crate::solve::Status;
use crate::stance::Stance;
use crate::statics::{ForceProgram, Method, ProgramSettings, Variant};

/// Settings of a support region.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionSettings {
    /// Stop when the outer polygon's area exceeds the inner one's by less than this fraction
    /// of it (default 1e-3).
    pub tolerance: f64,
    /// Largest number of directions probed (default 400).
    pub max_directions: usize,
}

impl Default for RegionSettings {
    fn default() -> Self {
        RegionSettings {
            tolerance: 1e-3,
            max_directions: 400,
        }
    }
}

/// What a region computation came to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegionStatus {
    /// The polygon was found.
    Found,
    /// No centre-of-mass position works: the region is empty.
    Empty,
    /// The solver failed numerically: unknown.
    SolverFailure,
}

/// A support region in the plane normal to gravity through the stance's centre of mass,
/// in plane coordinates `(a, b)` (m) along [`Regions::axes`] from [`Regions::origin`].
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Found, empty or failed.
    pub status: RegionStatus,
    /// The inner polygon (counter-clockwise seen against gravity): every vertex is a
    /// feasible centre-of-mass position, so is every point inside.
    pub vertices: Vec<[f64; 2]>,
    /// The outer polygon: no point outside it is feasible.
    pub outer: Vec<[f64; 2]>,
    /// Area of the inner polygon (m²).
    pub area: f64,
    /// Area of the outer polygon (m²).
    pub outer_area: f64,
    /// Signed distance of the stance's own centre of mass (the origin) to the inner
    /// polygon's boundary (m): positive inside, negative outside.
    pub margin: f64,
    /// False when the region reaches the program's bound on the shift (1 m plus 10 times the
    /// farthest contact's distance from the centre of mass): then it is cut there, and
    /// unbounded for all the program knows.
    pub bounded: bool,
    /// Linear programs solved.
    pub lps: usize,
}

/// The torque-limited and friction-only regions of a stance.
#[derive(Clone, Debug, PartialEq)]
pub struct Regions {
    /// The stance's centre of mass (world, m): the plane's origin.
    pub origin: Vec3,
    /// The plane's axes (world unit vectors, normal to gravity; `axes[0] × axes[1]` against
    /// gravity).
    pub axes: [Vec3; 2],
    /// Every force in its cone and every torque within its limit.
    pub torque_limited: Region,
    /// Every force in its cone, torques unlimited.
    pub friction_only: Region,
}

impl Regions {
    /// A plane point `(a, b)` in world coordinates.
    pub fn world(&self, p: [f64; 2]) -> Vec3 {
        self.origin + self.axes[0] * p[0] + self.axes[1] * p[1]
    }
}

/// The support regions of `stance` with the torque limits and cones of `settings`.
///
/// ```
/// use climb::{Model, HoldSet, Stance, region::{support_regions, RegionSettings}};
/// let model = Model::from_urdf_file("robots/lemur.urdf").unwrap();
/// let holds = HoldSet::from_file("holds/lemur_wall.yaml").unwrap();
/// let s = Stance::from_spec(&model, &holds, holds.stance("feasible").unwrap(), &Default::default()).unwrap();
/// let r = support_regions(&model, &holds, &s, &Default::default(), &RegionSettings::default()).unwrap();
/// assert!(r.torque_limited.margin > 0.0); // the stance holds: its CoM is inside
/// assert!(r.torque_limited.area <= r.friction_only.outer_area);
/// ```
///
/// # Errors
/// [`Error::InvalidInput`] for no gravity, a fixed base, invalid settings; the stance's
/// kinematics errors.
pub fn support_regions(
    model: &Model,
    holds: &HoldSet,
    stance: &Stance,
    settings: &CheckSettings,
    rs: &RegionSettings,
) -> Result<Regions> {
    if !(rs.tolerance.is_finite() && rs.tolerance > 0.0) {
        return Err(Error::invalid(
            "region tolerance",
            format!("{} (it must be finite and positive)", rs.tolerance),
        ));
    }
    if rs.max_directions < 3 {
        return Err(Error::invalid(
            "region directions",
            format!("{} (at least 3)", rs.max_directions),
        ));
    }
    if matches!(model.base, crate::model::Base::Fixed) {
        return Err(Error::invalid(
            "support region",
            format!(
                "robot '{}' has a fixed base: its centre of mass cannot make it fall",
                model.name
            ),
        ));
    }
    let g = holds.gravity;
    if g.norm().is_nan() || g.norm() <= 0.0 {
        return Err(Error::invalid(
            "support region",
            format!("gravity is {g:?}: a support region needs gravity"),
        ));
    }
    let data = stance.kinematics(model, holds)?;
    let axes = plane_axes(&g);
    let origin = data.com;
    let spread = stance
        .contacts
        .iter()
        .map(|c| (data.contact_positions[c.end_effector.idx()] - origin).norm())
        .fold(0.0, f64::max);
    let reach = 10.0 * spread + 1.0;
    let ps = ProgramSettings {
        method: if settings.program.method == Method::InteriorPoint {
            Method::InteriorPoint
        } else {
            Method::Auto
        },
        torque_scale: 1.0,
        ..settings.program.clone()
    };
    let one = |torque_limits: bool| -> Result<Region> {
        let mut p = com_shift_program(model, holds, &stance.contacts, &ps, torque_limits, reach)?;
        p.update(&data, &[0.0; 6][..p.num_base_rows()])?;
        project(&mut p, reach, rs)
    };
    Ok(Regions {
        origin,
        axes,
        torque_limited: one(true)?,
        friction_only: one(false)?,
    })
}

/// The plane normal to gravity `g` (non-zero): the world axis least along gravity, made
/// normal to it, then `b = up × a`.
fn plane_axes(g: &Vec3) -> [Vec3; 2] {
    let down = g / g.norm();
    let pick = (0..3)
        .min_by(|&i, &j| down[i].abs().total_cmp(&down[j].abs()))
        .unwrap_or(0);
    let mut a = Vec3::zeros();
    a[pick] = 1.0;
    let a = (a - down * down.dot(&a)).normalize();
    let b = (-down).cross(&a).map(|x| x + 0.0);
    [a, b]
}

/// The force program of a support region of `contacts` (gravity from `holds`; the centre of
/// mass shifted in the plane normal to it by at most `reach` m): built once, it serves every
/// configuration of those contacts through [`ForceProgram::update`] and [`com_margin`]
/// (the planner's use). `torque_limits` false: the friction-only region.
///
/// # Errors
/// As [`support_regions`], and the program's construction errors.
pub fn com_shift_program(
    model: &Model,
    holds: &HoldSet,
    contacts: &[crate::contact::Contact],
    settings: &ProgramSettings,
    torque_limits: bool,
    reach: f64,
) -> Result<ForceProgram> {
    let g = holds.gravity;
    if g.norm().is_nan() || g.norm() <= 0.0 {
        return Err(Error::invalid(
            "support region",
            format!("gravity is {g:?}: a support region needs gravity"),
        ));
    }
    let mg = g * model.mass;
    let column = |u: &Vec3| {
        let m = u.cross(&mg);
        model.base.wrench_to_rows(&[0.0, 0.0, 0.0, m.x, m.y, m.z])
    };
    let [a, b] = plane_axes(&g);
    let variant = Variant::ComShift {
        columns: [column(&a), column(&b)],
        reach,
        torque_limits,
    };
    ForceProgram::new(model, holds, contacts, variant, settings)
}

/// The signed distance (m; positive inside) of the centre of mass of the stance whose
/// kinematics are `data` to the boundary of the support region of `program` (from
/// [`com_shift_program`] with the same `reach`): the robustness margin of
/// [`Region::margin`], from the inner polygon, so never more than the true distance.
/// `−∞` when no centre-of-mass position holds (or the solver failed).
///
/// # Errors
/// The program's update errors (a stance of other contacts, non-finite kinematics).
pub fn com_margin(
    program: &mut ForceProgram,
    data: &crate::Data,
    reach: f64,
    rs: &RegionSettings,
) -> Result<f64> {
    program.update(data, &[0.0; 6][..program.num_base_rows()])?;
    Ok(project(program, reach, rs)?.margin)
}

/// A direction, its support point and value.
#[derive(Clone, Copy, Debug)]
struct Probe {
    angle: f64,
    d: [f64; 2],
    p: [f64; 2],
    h: f64,
}

/// Iterative projection of the program's polyhedron on its two shift variables.
fn project(p: &mut ForceProgram, reach: f64, rs: &RegionSettings) -> Result<Region> {
    let com = p.handles().com.clone();
    let mut lps = 0;
    let mut bounded = true;
    let mut failed = false;
    let mut support = |p: &mut ForceProgram, angle: f64| -> Option<Probe> {
        let d = [angle.cos(), angle.sin()];
        p.set_cost(com[0], -d[0]);
        p.set_cost(com[1], -d[1]);
        lps += 1;
        match p.solve_robust() {
            Status::Solved { .. } => {
                let x = [p.value_of(com[0]), p.value_of(com[1])];
                if x[0].abs().max(x[1].abs()) >= reach * (1.0 - 1e-9) {
                    bounded = false;
                }
                Some(Probe {
                    angle,
                    d,
                    p: x,
                    h: d[0] * x[0] + d[1] * x[1],
                })
            }
            Status::Infeasible => None,
            Status::Failed => {
                failed = true;
                None
            }
        }
    };
    let empty = |status, lps| Region {
        status,
        vertices: Vec::new(),
        outer: Vec::new(),
        area: 0.0,
        outer_area: 0.0,
        margin: f64::NEG_INFINITY,
        bounded: true,
        lps,
    };
    let mut probes = Vec::new();
    for k in 0..4 {
        match support(p, k as f64 * std::f64::consts::FRAC_PI_2) {
            Some(pr) => probes.push(pr),
            None => {
                let status = if failed {
                    RegionStatus::SolverFailure
                } else {
                    RegionStatus::Empty
                };
                return Ok(empty(status, lps));
            }
        }
    }
    // Refine the gap (between consecutive directions) whose outer triangle is largest.
    loop {
        let n = probes.len();
        let inner = polygon_area(&probes.iter().map(|q| q.p).collect::<Vec<_>>());
        let mut gap = 0.0;
        let mut worst = (0.0, usize::MAX);
        for i in 0..n {
            let (q0, q1) = (&probes[i], &probes[(i + 1) % n]);
            let t = gap_triangle(q0, q1);
            gap += t;
            if t > worst.0 {
                worst = (t, i);
            }
        }
        if gap <= rs.tolerance * inner + 1e-14 || n >= rs.max_directions || worst.1 == usize::MAX {
            break;
        }
        let i = worst.1;
        let (q0, q1) = (probes[i], probes[(i + 1) % n]);
        // The outward normal of the inner edge q0 → q1 (counter-clockwise polygon).
        let e = [q1.p[0] - q0.p[0], q1.p[1] - q0.p[1]];
        let mut angle = if e[0].hypot(e[1]) > 1e-15 {
            (-e[0]).atan2(e[1])
        } else {
            let mut hi = q1.angle;
            if hi <= q0.angle {
                hi += std::f64::consts::TAU;
            }
            0.5 * (q0.angle + hi)
        };
        // Within the gap (angles increase around the circle).
        let lo = q0.angle;
        while angle <= lo {
            angle += std::f64::consts::TAU;
        }
        let Some(mut pr) = support(p, angle) else {
            // The region was not empty a moment ago: a numerical failure.
            return Ok(empty(RegionStatus::SolverFailure, lps));
        };
        pr.angle = angle.rem_euclid(std::f64::consts::TAU);
        probes.insert(i + 1, pr);
        probes.sort_by(|a, b| a.angle.total_cmp(&b.angle));
    }
    let vertices = hull(&probes.iter().map(|q| q.p).collect::<Vec<_>>());
    let n = probes.len();
    let mut outer = Vec::with_capacity(n);
    for i in 0..n {
        if let Some(o) = meet(&probes[i], &probes[(i + 1) % n]) {
            outer.push(o);
        }
    }
    let area = polygon_area(&vertices);
    let outer_area = polygon_area(&outer);
    Ok(Region {
        status: RegionStatus::Found,
        margin: signed_distance(&vertices, [0.0, 0.0]),
        vertices,
        outer,
        area,
        outer_area,
        bounded,
        lps,
    })
}

/// The point where the supporting lines of two probes meet (`None` when parallel).
fn meet(a: &Probe, b: &Probe) -> Option<[f64; 2]> {
    let det = a.d[0] * b.d[1] - a.d[1] * b.d[0];
    if det.abs() < 1e-12 {
        return None;
    }
    Some([
        (a.h * b.d[1] - b.h * a.d[1]) / det,
        (a.d[0] * b.h - b.d[0] * a.h) / det,
    ])
}

/// Area between the inner edge of two consecutive probes and their outer corner.
fn gap_triangle(a: &Probe, b: &Probe) -> f64 {
    let mut turn = b.angle - a.angle;
    if turn <= 0.0 {
        turn += std::f64::consts::TAU;
    }
    if turn >= std::f64::consts::PI - 1e-9 {
        // No corner: the outer region is open here; make it the worst gap.
        return f64::MAX / 1e6;
    }
    match meet(a, b) {
        Some(o) => {
            let t =
                0.5 * ((b.p[0] - a.p[0]) * (o[1] - a.p[1]) - (b.p[1] - a.p[1]) * (o[0] - a.p[0]));
            t.abs()
        }
        None => 0.0,
    }
}

/// Shoelace area of a polygon in order (0 for fewer than 3 points).
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    if n < 3 {
        return 0.0;
    }
    let s: f64 = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    0.5 * s.abs()
}

/// Convex hull (counter-clockwise, no repeated or collinear points; Andrew's monotone chain).
fn hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let scale = p
        .iter()
        .map(|q| q[0].abs().max(q[1].abs()))
        .fold(0.0, f64::max)
        .max(1e-9);
    p.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-12 * scale && (a[1] - b[1]).abs() < 1e-12 * scale);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let eps = 1e-14 * scale * scale;
    let mut lower: Vec<[f64; 2]> = Vec::new();
    for &q in &p {
        while lower.len() >= 2 && cross(lower[lower.len() - 2], lower[lower.len() - 1], q) <= eps {
            lower.pop();
        }
        lower.push(q);
    }
    let mut upper: Vec<[f64; 2]> = Vec::new();
    for &q in p.iter().rev() {
        while upper.len() >= 2 && cross(upper[upper.len() - 2], upper[upper.len() - 1], q) <= eps {
            upper.pop();
        }
        upper.push(q);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Signed distance from `x` to the boundary of the convex polygon `v` (counter-clockwise):
/// positive inside, negative outside.
pub fn signed_distance(v: &[[f64; 2]], x: [f64; 2]) -> f64 {
    let n = v.len();
    if n == 0 {
        return f64::NEG_INFINITY;
    }
    let seg = |a: [f64; 2], b: [f64; 2]| {
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let l2 = ex * ex + ey * ey;
        let t = if l2 > 0.0 {
            (((x[0] - a[0]) * ex + (x[1] - a[1]) * ey) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (x[0] - a[0] - t * ex).hypot(x[1] - a[1] - t * ey)
    };
    let dist = (0..n)
        .map(|i| seg(v[i], v[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min);
    let inside = n >= 3
        && (0..n).all(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0]) >= 0.0
        });
    if inside {
        dist
    } else {
        -dist
    }
}
