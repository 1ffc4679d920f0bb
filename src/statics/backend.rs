//! The solver back end of the force program: dispatch to clarabel or the warm-started
//! simplex ([`Method`](super::Method)), the robust re-solve with iterative refinement, and
//! the polish that zeroes the balance residual of an interior-point solution.

use super::program::ForceProgram;
use crate::error::Result;
use crate::solve::simplex::Simplex;
use crate::solve::{Solver, Status};

impl ForceProgram {
    /// clarabel over the program as last updated.
    pub(super) fn build_solver(&self) -> Result<Solver> {
        let l = &self.layout;
        Solver::new(
            self.b.len(),
            l.colptr.clone(),
            l.rowval.clone(),
            self.nz.clone(),
            &self.b,
            &l.cost,
            &l.cones,
            &self.settings,
        )
    }

    /// Solves the program as last updated, with the program's method. The simplex does not
    /// allocate; clarabel allocates inside every solve (its timers).
    pub fn solve(&mut self) -> Status {
        if let Some(lp) = &mut self.simplex {
            self.used_simplex = true;
            self.status = lp.solve(&self.nz, &self.b, &self.layout.cost);
            if matches!(self.status, Status::Solved { .. }) {
                self.xsol.copy_from_slice(lp.x());
            }
            return self.status;
        }
        self.solve_interior_point()
    }

    fn solve_interior_point(&mut self) -> Status {
        self.used_simplex = false;
        if self.solver.is_none() {
            match self.build_solver() {
                Ok(s) => self.solver = Some(s),
                Err(_) => {
                    self.status = Status::Failed;
                    return self.status;
                }
            }
        }
        self.status = match &mut self.solver {
            Some(s) => s.solve(),
            None => Status::Failed,
        };
        if let Some(s) = &self.solver {
            if self.xsol.len() == s.x().len() {
                self.xsol.copy_from_slice(s.x());
            } else {
                self.xsol = s.x().to_vec();
            }
        }
        self.status
    }

    /// Solves; when the solver stops short of a clean answer (reduced accuracy or failure),
    /// solves again with clarabel and iterative refinement on (allocates: for checks, not for
    /// control ticks).
    pub fn solve_robust(&mut self) -> Status {
        let st = self.solve();
        if matches!(st, Status::Solved { almost: false } | Status::Infeasible)
            || (self.settings.iterative_refinement && !self.used_simplex)
        {
            return st;
        }
        self.refine_and_resolve()
    }

    /// Rebuilds the interior-point solver with iterative refinement on and solves again
    /// (whatever the program's method).
    pub fn refine_and_resolve(&mut self) -> Status {
        self.settings.iterative_refinement = true;
        if let Ok(s) = self.build_solver() {
            self.solver = Some(s);
        }
        self.solve_interior_point()
    }

    /// Iterations of the last solve: interior-point iterations, or simplex pivots.
    pub fn iterations(&self) -> u32 {
        if self.used_simplex {
            self.simplex.as_ref().map_or(0, |s| s.iterations() as u32)
        } else {
            self.solver.as_ref().map_or(0, |s| s.iterations())
        }
    }

    /// Forgets the simplex's warm basis (the next solve starts from scratch).
    pub fn reset_warm_start(&mut self) {
        if let Some(s) = &mut self.simplex {
            s.reset();
        }
    }

    /// The simplex (method [`Method::Simplex`](super::Method::Simplex)).
    pub fn simplex(&self) -> Option<&Simplex> {
        self.simplex.as_ref()
    }

    /// The last solve's status.
    pub fn status(&self) -> Status {
        self.status
    }

    /// The interior-point solver, once built (after an update, or a simplex fallback).
    pub fn solver(&self) -> Option<&Solver> {
        self.solver.as_ref()
    }

    /// Shifts the cone variables of the last solution by the minimum-norm correction that
    /// zeroes the base-balance residual, moving only edge weights away from their bounds (so
    /// no cone is left): the interior-point solution balances to ~1e-8, this to ~1e-13.
    /// The correction is kept only when it is below 1e-6 (it always is after a solve).
    pub fn polish(&mut self) {
        let nb = self.nb;
        if nb == 0 || self.xsol.is_empty() {
            return;
        }
        let mut free = vec![false; self.num_variables()];
        for (c, yr) in self.contacts.iter().zip(&self.handles.cone) {
            if !c.is_exact() {
                for col in yr.columns() {
                    free[col] = self.xsol[col] > 1e-7;
                }
            }
        }
        let mut xs = self.xsol.clone();
        let l = &self.layout;
        let column = |col: usize| {
            let mut a = [0.0; 6];
            for k in l.colptr[col]..l.colptr[col + 1] {
                if l.rowval[k] < nb {
                    a[l.rowval[k]] = self.nz[k];
                }
            }
            a
        };
        for _ in 0..2 {
            let mut r = nalgebra::Vector6::<f64>::zeros();
            for (col, xv) in xs.iter().enumerate() {
                let a = column(col);
                for row in 0..nb {
                    r[row] += a[row] * xv;
                }
            }
            for row in 0..nb {
                r[row] -= self.b[row];
            }
            let mut aat = nalgebra::Matrix6::<f64>::zeros();
            for col in (0..xs.len()).filter(|&c| free[c]) {
                let a = nalgebra::Vector6::from_column_slice(&column(col));
                aat += a * a.transpose();
            }
            for i in nb..6 {
                aat[(i, i)] = 1.0;
            }
            let Some(inv) = aat.try_inverse() else { return };
            let w = inv * r;
            for col in (0..xs.len()).filter(|&c| free[c]) {
                let a = nalgebra::Vector6::from_column_slice(&column(col));
                xs[col] -= a.dot(&w);
            }
        }
        if xs.iter().zip(&self.xsol).all(|(a, b)| (a - b).abs() < 1e-6) {
            self.xsol = xs;
        }
    }
}
