//! Planned chassis trajectories: piecewise-linear waypoints (smoothstep-blended between
//! them) or a sinusoid, as pose offsets from the stance's base pose.

use crate::math::{iso_from_pose, Iso3, Vec3};

/// A chassis trajectory: `world_from_base(t) = offset(t) ∘ start`, the offset's translation
/// added in world axes and its rotation applied about the base origin.
#[derive(Clone, Debug, PartialEq)]
pub enum Trajectory {
    /// Waypoints `(t, [dx, dy, dz, droll, dpitch, dyaw])`, times increasing; the offset is
    /// blended between them with a smoothstep (zero velocity at each waypoint) and held after
    /// the last.
    Waypoints {
        /// Start pose.
        start: Iso3,
        /// `(time, offset)`.
        points: Vec<(f64, [f64; 6])>,
    },
    /// `offset(t) = amplitude·axis·sin(2π t/period)`.
    Sinusoid {
        /// Start pose.
        start: Iso3,
        /// Unit direction (world).
        axis: Vec3,
        /// Amplitude (m).
        amplitude: f64,
        /// Period (s).
        period: f64,
    },
}

impl Trajectory {
    /// The offset `[dx, dy, dz, droll, dpitch, dyaw]` and its time derivative at `t`.
    pub fn offset(&self, t: f64) -> ([f64; 6], [f64; 6]) {
        match self {
            Trajectory::Waypoints { points, .. } => {
                if points.is_empty() {
                    return ([0.0; 6], [0.0; 6]);
                }
                if t <= points[0].0 {
                    return (points[0].1, [0.0; 6]);
                }
                for w in points.windows(2) {
                    let (t0, a) = w[0];
                    let (t1, b) = w[1];
                    if t <= t1 {
                        let u = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
                        let s = u * u * (3.0 - 2.0 * u);
                        let ds = 6.0 * u * (1.0 - u) / (t1 - t0);
                        let mut p = [0.0; 6];
                        let mut v = [0.0; 6];
                        for k in 0..6 {
                            p[k] = a[k] + (b[k] - a[k]) * s;
                            v[k] = (b[k] - a[k]) * ds;
                        }
                        return (p, v);
                    }
                }
                (points[points.len() - 1].1, [0.0; 6])
            }
            Trajectory::Sinusoid {
                axis,
                amplitude,
                period,
                ..
            } => {
                let w = 2.0 * std::f64::consts::PI / period;
                let (s, c) = (w * t).sin_cos();
                let mut p = [0.0; 6];
                let mut v = [0.0; 6];
                for k in 0..3 {
                    p[k] = amplitude * axis[k] * s;
                    v[k] = amplitude * axis[k] * w * c;
                }
                (p, v)
            }
        }
    }

    /// The start pose.
    pub fn start(&self) -> &Iso3 {
        match self {
            Trajectory::Waypoints { start, .. } | Trajectory::Sinusoid { start, .. } => start,
        }
    }

    /// The desired pose and its velocity `[v; ω]` (world) at `t`.
    pub fn sample(&self, t: f64) -> (Iso3, [f64; 6]) {
        let (p, v) = self.offset(t);
        let start = self.start();
        let off = iso_from_pose(&[0.0, 0.0, 0.0, p[3], p[4], p[5]]);
        let pose = Iso3::from_parts(
            nalgebra::Translation3::new(
                start.translation.x + p[0],
                start.translation.y + p[1],
                start.translation.z + p[2],
            ),
            off.rotation * start.rotation,
        );
        // Small-angle approximation of the angular velocity of the rpy offset (the offsets
        // used are small); exact for rotation about one axis.
        (pose, v)
    }
}
