//! The only user of clarabel: a conic program `min qᵀx s.t. A·x + s = b, s ∈ K` with a fixed
//! sparsity pattern, built once and then updated in place (`update_A`, `update_b`, `update_q`;
//! presolve off so updates are allowed) and re-solved; and, for linear programs, the
//! allocation-free warm-started simplex of the control tick ([`simplex`]).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::error::{Error, Result};

pub mod simplex;

/// Interior-point settings (clarabel's, the few that matter here).
#[derive(Clone, Debug, PartialEq)]
pub struct SolveSettings {
    /// Iteration limit (default: 100).
    pub max_iterations: u32,
    /// Absolute and relative duality-gap and feasibility tolerance (default: 1e-8).
    pub tolerance: f64,
    /// Iterative refinement of the KKT solves (default: false: it costs a third of a solve
    /// and these programs are well conditioned; `check` re-solves with it on whenever a
    /// solution fails verification or the solver stops short).
    pub iterative_refinement: bool,
    /// Ruiz equilibration at setup (default: true).
    pub equilibrate: bool,
}

impl Default for SolveSettings {
    fn default() -> Self {
        SolveSettings {
            max_iterations: 100,
            tolerance: 1e-8,
            iterative_refinement: false,
            equilibrate: true,
        }
    }
}

impl SolveSettings {
    /// Checks the values.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a zero iteration limit or a tolerance outside (0, 1).
    pub fn validate(&self) -> Result<()> {
        if self.max_iterations == 0 {
            return Err(Error::invalid("max_iterations", "0"));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::invalid("tolerance", self.tolerance.to_string()));
        }
        Ok(())
    }
    fn clarabel(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(self.max_iterations)
            .tol_gap_abs(self.tolerance)
            .tol_gap_rel(self.tolerance)
            .tol_feas(self.tolerance)
            .tol_infeas_abs(self.tolerance)
            .tol_infeas_rel(self.tolerance)
            .iterative_refinement_enable(self.iterative_refinement)
            .equilibrate_enable(self.equilibrate)
            .build()
            .expect("static clarabel settings are valid")
    }
}

/// A block of rows of one cone kind, in row order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConeBlock {
    /// Equalities (`A·x = b`), this many rows.
    Zero(usize),
    /// Inequalities (`A·x ≤ b`), this many rows.
    Nonnegative(usize),
    /// One second-order cone of this dimension: `(b − A·x)₀ ≥ ‖(b − A·x)₁..‖`.
    SecondOrder(usize),
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Solved to tolerance (or to reduced accuracy, `almost`).
    Solved {
        /// Reduced accuracy.
        almost: bool,
    },
    /// The constraints admit no solution (a certificate was found).
    Infeasible,
    /// The solver failed (iteration limit, numerical trouble, unboundedness).
    Failed,
}

/// A clarabel solver over a fixed pattern.
pub struct Solver {
    inner: DefaultSolver<f64>,
    status: Status,
}

impl std::fmt::Debug for Solver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solver")
            .field("status", &self.status)
            .finish()
    }
}

impl Solver {
    /// Builds the solver from `A` in compressed-column form (`m` rows, `colptr.len() − 1`
    /// columns), `b`, `q` and the cone blocks (whose sizes add up to `m`).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the dimensions disagree or the settings are invalid.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        m: usize,
        colptr: Vec<usize>,
        rowval: Vec<usize>,
        nzval: Vec<f64>,
        b: &[f64],
        q: &[f64],
        cones: &[ConeBlock],
        settings: &SolveSettings,
    ) -> Result<Solver> {
        settings.validate()?;
        let n = colptr.len() - 1;
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let p = CscMatrix::zeros((n, n));
        let cones: Vec<SupportedConeT<f64>> = cones
            .iter()
            .map(|c| match *c {
                ConeBlock::Zero(k) => SupportedConeT::ZeroConeT(k),
                ConeBlock::Nonnegative(k) => SupportedConeT::NonnegativeConeT(k),
                ConeBlock::SecondOrder(k) => SupportedConeT::SecondOrderConeT(k),
            })
            .collect();
        let inner = DefaultSolver::new(&p, q, &a, b, &cones, settings.clarabel())
            .map_err(|e| Error::invalid("force program", e.to_string()))?;
        Ok(Solver {
            inner,
            status: Status::Failed,
        })
    }

    /// Overwrites the values of `A` (same pattern, column-major order), `b` and, if given, `q`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when a length differs from the built program's.
    // clarabel's update traits need sized arguments, hence `&Vec`.
    #[allow(clippy::ptr_arg)]
    pub fn update(&mut self, nzval: &Vec<f64>, b: &Vec<f64>, q: Option<&Vec<f64>>) -> Result<()> {
        let bad = |e: clarabel::solver::DataUpdateError| {
            Error::invalid("force program update", e.to_string())
        };
        self.inner.update_A(nzval).map_err(bad)?;
        self.inner.update_b(b).map_err(bad)?;
        if let Some(q) = q {
            self.inner.update_q(q).map_err(bad)?;
        }
        Ok(())
    }

    /// Solves (warm data, cold iterates) and returns the status.
    pub fn solve(&mut self) -> Status {
        self.inner.solve();
        self.status = match self.inner.solution.status {
            SolverStatus::Solved => Status::Solved { almost: false },
            SolverStatus::AlmostSolved => Status::Solved { almost: true },
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                Status::Infeasible
            }
            _ => Status::Failed,
        };
        self.status
    }

    /// The primal solution of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.inner.solution.x
    }

    /// The objective value of the last solve.
    pub fn objective(&self) -> f64 {
        self.inner.solution.obj_val
    }

    /// Interior-point iterations of the last solve.
    pub fn iterations(&self) -> u32 {
        self.inner.solution.iterations
    }

    /// clarabel's own name for the last status (for messages).
    pub fn raw_status(&self) -> String {
        format!("{:?}", self.inner.solution.status)
    }
}
