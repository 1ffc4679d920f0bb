//! The wall of a climb seen from the robot's side — the plane of the start's holds, gravity
//! down — with every hold and each step's stance: the drawing that `climb plan --svg` and
//! `climb sim --svg` of a climb share.

use std::fmt::Write;

use crate::holds::HoldSet;
use crate::math::Vec3;
use crate::model::Model;
use crate::plan::ClimbPlan;

/// Where a climb's wall is drawn: its axes (across, up) and the picture's scale.
pub(crate) struct WallView {
    across: Vec3,
    up: Vec3,
    x0: f64,
    y0: f64,
    scale: f64,
    /// Picture height (px).
    pub h: f64,
    /// Margin around the wall (px).
    pub pad: f64,
    /// Picture width (px).
    pub w: f64,
}

impl WallView {
    /// The view of `plan`'s wall `w` px wide: across is horizontal in the wall, up against
    /// gravity; the wall's normal from the start chassis's offset from its holds (off the up
    /// direction), else the start holds' normals.
    pub fn new(holds: &HoldSet, plan: &ClimbPlan, w: f64) -> WallView {
        let up = if holds.gravity.norm() > 0.0 {
            -holds.gravity.normalize()
        } else {
            Vec3::z()
        };
        let contacts = &plan.start.contacts;
        let n: Vec3 = contacts.iter().map(|c| holds.get(c.hold).normal).sum();
        let c0 = contacts
            .iter()
            .map(|c| holds.get(c.hold).position)
            .sum::<Vec3>()
            / contacts.len().max(1) as f64;
        let d = plan.start.base.translation.vector - c0;
        let d = d - up * up.dot(&d);
        let normal = if d.norm() > 1e-9 {
            d.normalize()
        } else {
            (n - up * up.dot(&n))
                .try_normalize(1e-9)
                .unwrap_or(Vec3::x())
        };
        let across = up.cross(&normal).try_normalize(1e-9).unwrap_or(Vec3::y());
        let mut v = WallView {
            across,
            up,
            x0: 0.0,
            y0: 0.0,
            scale: 1.0,
            h: 0.0,
            pad: 40.0,
            w,
        };
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let points = holds
            .holds()
            .iter()
            .map(|h| h.position)
            .chain(plan.steps.iter().map(|s| s.base.translation.vector))
            .chain(std::iter::once(plan.start.base.translation.vector));
        for p in points {
            let (x, y) = v.uv(&p);
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        v.scale = (w - 2.0 * v.pad) / (x1 - x0).max(1e-6);
        v.h = (y1 - y0) * v.scale + 2.0 * v.pad;
        (v.x0, v.y0) = (x0, y0);
        v
    }

    fn uv(&self, p: &Vec3) -> (f64, f64) {
        (self.across.dot(p), self.up.dot(p))
    }

    /// A world point in picture coordinates (px).
    pub fn at(&self, p: &Vec3) -> (f64, f64) {
        let (x, y) = self.uv(p);
        (
            self.pad + (x - self.x0) * self.scale,
            self.h - self.pad - (y - self.y0) * self.scale,
        )
    }

    /// The points as an SVG `points` list.
    pub fn polyline<'a>(&self, points: impl IntoIterator<Item = &'a Vec3>) -> String {
        points
            .into_iter()
            .map(|p| {
                let (x, y) = self.at(p);
                format!("{x:.1},{y:.1}")
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Every hold (a grey dot titled with its id) and each step's stance after it (the
    /// chassis where the plan puts it, lines to its contacts, darker later).
    pub fn holds_and_stances(
        &self,
        s: &mut String,
        model: &Model,
        holds: &HoldSet,
        plan: &ClimbPlan,
    ) {
        for h in holds.holds() {
            let (x, y) = self.at(&h.position);
            let _ = writeln!(
                s,
                "<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"#888\"><title>{}</title></circle>",
                escape(&h.id)
            );
        }
        let n = plan.steps.len().max(1);
        for (k, st) in plan.steps.iter().enumerate() {
            let (bx, by) = self.at(&st.base.translation.vector);
            let shade = 0.25 + 0.6 * (k as f64 / n as f64);
            for c in st.contacts_after() {
                let (hx, hy) = self.at(&holds.get(c.hold).position);
                let _ = writeln!(s, "<line x1=\"{bx:.1}\" y1=\"{by:.1}\" x2=\"{hx:.1}\" y2=\"{hy:.1}\" stroke=\"#1f77b4\" stroke-opacity=\"{shade:.2}\" stroke-width=\"0.8\"/>");
            }
            let _ = writeln!(s, "<circle cx=\"{bx:.1}\" cy=\"{by:.1}\" r=\"2\" fill=\"#1f77b4\"><title>step {}: {} to {}</title></circle>", k + 1, escape(model.end_effector_name(st.limb_move.end_effector)), escape(&holds.get(st.limb_move.to).id));
        }
    }
}

/// Text for SVG.
pub(crate) fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
