//! Friction cones of the force program: the cone of each contact from its hold (k-edge
//! pyramids, explicit edges, exact circular cones, the planar 2-edge cone), the tangential
//! slack generators of the diagnoses, and the generator matrix `F` of a contact (force =
//! `F·y − adhesion·n`) at a friction scale.

use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::holds::{ConeSpec, Hold};
use crate::math::Vec3;
use crate::model::Model;

/// Which friction cones to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ConeMode {
    /// Each hold's own (`cone:` in the hold set; pyramid by default).
    #[default]
    AsWritten,
    /// k-edge pyramids for every hold with μ (explicit edges stay as written).
    Pyramid,
    /// Exact circular cones for every hold with μ (planar robots: the 2-edge cone is exact).
    Exact,
}

/// The friction cone of one contact, as the force program writes it.
#[derive(Clone, Debug)]
pub struct ContactCone {
    pub(crate) contact: Contact,
    pub(crate) normal: Vec3,
    pub(crate) tangents: [Vec3; 2],
    pub(crate) mu: Option<f64>,
    pub(crate) exact: bool,
    /// Polyhedral edges at friction scale 1 (empty for an exact cone).
    pub(crate) edges: Vec<Vec3>,
    pub(crate) adhesion: f64,
    pub(crate) max_normal: Option<f64>,
    /// Tangential slack generators (diagnosis variants).
    pub(crate) slack: Vec<Vec3>,
}

/// The k edges `n + μ(cos θ_j t1 + sin θ_j t2)`, `θ_j = 2πj/k`, of the inscribed pyramid.
pub(crate) fn pyramid_edges(n: &Vec3, tangents: &[Vec3; 2], mu: f64, k: usize) -> Vec<Vec3> {
    (0..k)
        .map(|j| {
            let th = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
            // Exact zeros where cos/sin vanish (multiples of π/2), so no 1e-16 round-off
            // coefficients reach the program (they derail GLPK's simplex on the exported LP).
            let snap = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
            n + (tangents[0] * snap(th.cos()) + tangents[1] * snap(th.sin())) * mu
        })
        .collect()
}

impl ContactCone {
    /// The cone of `contact` on `hold` for `model` under `mode`; `slack` adds the tangential
    /// slack generators of the friction and wrench diagnoses.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a hold that is not [valid](Hold::validate), or a normal
    /// out of a planar robot's plane.
    pub(crate) fn new(
        model: &Model,
        hold: &Hold,
        contact: Contact,
        mode: ConeMode,
        slack: bool,
    ) -> Result<ContactCone> {
        hold.validate()?;
        let n = hold.normal;
        let (tangents, planar) = match model.base.plane_normal() {
            Some(pn) => {
                if n.dot(&pn).abs() > 1e-6 {
                    return Err(Error::invalid(
                        format!("hold '{}' normal", hold.id),
                        format!(
                            "[{}, {}, {}] leaves the plane of robot '{}' (normal [{}, {}, {}])",
                            n.x, n.y, n.z, model.name, pn.x, pn.y, pn.z
                        ),
                    ));
                }
                (model.base.contact_tangents(&n), true)
            }
            None => (model.base.contact_tangents(&n), false),
        };
        let mu = hold.friction.unwrap_or(0.0);
        let (exact, edges) = match (&hold.cone, mode, planar) {
            (ConeSpec::Edges(e), _, _) => (false, e.clone()),
            (_, _, true) => (false, vec![n + tangents[0] * mu, n - tangents[0] * mu]),
            (ConeSpec::Exact, ConeMode::AsWritten | ConeMode::Exact, false)
            | (ConeSpec::Pyramid { .. }, ConeMode::Exact, false) => (true, Vec::new()),
            (ConeSpec::Pyramid { edges }, _, false) => {
                (false, pyramid_edges(&n, &tangents, mu, *edges))
            }
            (ConeSpec::Exact, _, false) => (false, pyramid_edges(&n, &tangents, mu, 4)),
        };
        let slack = match (slack, planar) {
            (false, _) => Vec::new(),
            (true, true) => vec![tangents[0], -tangents[0]],
            (true, false) => vec![tangents[0], tangents[1], -tangents[0], -tangents[1]],
        };
        Ok(ContactCone {
            contact,
            normal: n,
            tangents,
            mu: hold.friction,
            exact,
            edges,
            adhesion: hold.max_pull_force,
            max_normal: hold.max_normal_force,
            slack,
        })
    }

    /// The contact (end effector on hold).
    pub fn contact(&self) -> Contact {
        self.contact
    }
    /// The hold's unit normal (world).
    pub fn normal(&self) -> Vec3 {
        self.normal
    }
    /// The hold's friction coefficient μ (`None` for explicit edges without one).
    pub fn mu(&self) -> Option<f64> {
        self.mu
    }
    /// Whether the cone is exact (second-order) rather than polyhedral.
    pub fn is_exact(&self) -> bool {
        self.exact
    }
    /// Number of cone variables (edges, or 3 for an exact cone: the force itself).
    pub fn ncone(&self) -> usize {
        if self.exact {
            3
        } else {
            self.edges.len()
        }
    }
    /// Number of generators: cone variables then tangential slack.
    pub(crate) fn ngen(&self) -> usize {
        self.ncone() + self.slack.len()
    }

    /// Writes the generator matrix `F` (3 × [`ngen`](Self::ngen), world) at friction scale
    /// `rho`: edges with their tangential parts scaled by `rho` (the identity for an exact
    /// cone), then the slack directions.
    pub(crate) fn fill_generators(&self, rho: f64, f: &mut nalgebra::DMatrix<f64>) {
        let mut col = 0;
        if self.exact {
            for k in 0..3 {
                for r in 0..3 {
                    f[(r, k)] = if r == k { 1.0 } else { 0.0 };
                }
            }
            col = 3;
        } else {
            for e in &self.edges {
                let en = self.normal * e.dot(&self.normal);
                let v = en + (e - en) * rho;
                f.fixed_view_mut::<3, 1>(0, col).copy_from(&v);
                col += 1;
            }
        }
        for s in &self.slack {
            f.fixed_view_mut::<3, 1>(0, col).copy_from(s);
            col += 1;
        }
    }

    /// Normal-force coefficient of cone variable `gen` (the normal part of its generator).
    pub(crate) fn normal_coefficient(&self, gen: usize) -> f64 {
        if self.exact {
            self.normal[gen]
        } else {
            self.edges[gen].dot(&self.normal)
        }
    }

    /// J2 of this contact for its cone variables `y` (length [`ncone`](Self::ncone)):
    /// `Σ_j |λ_j − λ̄|` for a polyhedral cone, `‖f_t‖/μ` for an exact one.
    pub fn centering(&self, y: &[f64]) -> f64 {
        if self.exact {
            let f = Vec3::new(y[0], y[1], y[2]);
            let ft = f - self.normal * f.dot(&self.normal);
            ft.norm() / self.mu.unwrap_or(1.0)
        } else {
            let mean: f64 = y.iter().sum::<f64>() / y.len() as f64;
            y.iter().map(|v| (v - mean).abs()).sum()
        }
    }

    /// Whether cone variables `y` lie outside the cone by more than `tol` (N): a negative
    /// edge weight, or an exact cone's `‖f_t‖ > μ f_n`.
    pub fn violated(&self, y: &[f64], tol: f64) -> bool {
        if self.exact {
            let f = Vec3::new(y[0], y[1], y[2]);
            let fnrm = f.dot(&self.normal);
            let ft = (f - self.normal * fnrm).norm();
            ft > self.mu.unwrap_or(0.0) * fnrm + tol
        } else {
            y.iter().any(|v| *v < -tol)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::tangent_basis;

    #[test]
    fn pyramid_edges_lie_on_the_cone_with_exact_zeros() {
        let n = Vec3::new(0.0, 0.0, 1.0);
        let t = tangent_basis(&n);
        let e = pyramid_edges(&n, &t, 0.5, 4);
        assert_eq!(e.len(), 4);
        for v in &e {
            let ft = (v - n * v.dot(&n)).norm();
            assert!((v.dot(&n) - 1.0).abs() < 1e-15);
            assert!((ft - 0.5).abs() < 1e-15);
        }
        // Multiples of π/2 give exact zeros, not 1e-16 round-off.
        assert_eq!(e[1].x, 0.0);
        assert_eq!(e[2].y, 0.0);
    }

    fn cone(exact: bool, mu: f64) -> ContactCone {
        let n = Vec3::new(0.0, 0.0, 1.0);
        let t = tangent_basis(&n);
        ContactCone {
            contact: Contact {
                end_effector: crate::model::EndEffectorId(0),
                hold: crate::holds::HoldId(0),
            },
            normal: n,
            tangents: t,
            mu: Some(mu),
            exact,
            edges: if exact {
                Vec::new()
            } else {
                pyramid_edges(&n, &t, mu, 4)
            },
            adhesion: 0.0,
            max_normal: None,
            slack: Vec::new(),
        }
    }

    #[test]
    fn friction_scale_shrinks_only_the_tangential_parts() {
        let c = cone(false, 0.8);
        let mut f = nalgebra::DMatrix::zeros(3, 4);
        c.fill_generators(0.5, &mut f);
        for j in 0..4 {
            assert!((f[(2, j)] - 1.0).abs() < 1e-15);
            let ft = (f[(0, j)].powi(2) + f[(1, j)].powi(2)).sqrt();
            assert!((ft - 0.4).abs() < 1e-15, "edge {j}: {ft}");
        }
    }

    #[test]
    fn centering_is_zero_on_the_axis_and_counts_spread() {
        let c = cone(false, 0.5);
        assert_eq!(c.centering(&[2.0, 2.0, 2.0, 2.0]), 0.0);
        // mean 1: |4 − 1| + 3·|0 − 1| = 6
        assert!((c.centering(&[4.0, 0.0, 0.0, 0.0]) - 6.0).abs() < 1e-12);
        let e = cone(true, 0.5);
        // f_t = 3 with μ = 0.5 → 6
        assert!((e.centering(&[3.0, 0.0, 10.0]) - 6.0).abs() < 1e-12);
    }

    #[test]
    fn violation_of_pyramids_and_exact_cones() {
        let c = cone(false, 0.5);
        assert!(!c.violated(&[0.0, 1.0, 0.0, 0.0], 1e-9));
        assert!(c.violated(&[-1e-6, 1.0, 0.0, 0.0], 1e-9));
        let e = cone(true, 0.5);
        assert!(!e.violated(&[0.5, 0.0, 1.0], 1e-9));
        assert!(e.violated(&[0.51, 0.0, 1.0], 1e-9));
    }
}
