//! The control tick's simplex against microlp's (an independent simplex) on random linear
//! programs: optimal objectives, infeasible and unbounded verdicts, warm starts after the
//! numbers change, degenerate and redundant rows, bad numbers.

use climb::solve::simplex::{Simplex, SimplexSettings};
use climb::solve::Status;
use microlp::{ComparisonOp, OptimizationDirection, Problem};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random LP in the force program's form: `n_eq` equality rows then inequality rows
/// `A·x ≤ b`, free variables; single-entry inequality rows are the bounds.
#[derive(Clone, Debug)]
struct Lp {
    m: usize,
    n_eq: usize,
    /// Rows as (column, value) lists.
    rows: Vec<Vec<(usize, f64)>>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl Lp {
    fn pattern(&self) -> (Vec<usize>, Vec<usize>, Vec<bool>, Vec<f64>) {
        let n = self.c.len();
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        let mut values = Vec::new();
        for j in 0..n {
            for (r, row) in self.rows.iter().enumerate() {
                if let Some(&(_, v)) = row.iter().find(|e| e.0 == j) {
                    rowval.push(r);
                    values.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        let constant = vec![true; values.len()];
        (colptr, rowval, constant, values)
    }

    fn simplex(&self) -> (Simplex, Vec<f64>) {
        let (colptr, rowval, constant, values) = self.pattern();
        (
            Simplex::new(
                self.m,
                self.n_eq,
                &colptr,
                &rowval,
                &constant,
                SimplexSettings::default(),
            ),
            values,
        )
    }

    /// microlp's verdict: Some(objective), or Err("infeasible" / "unbounded").
    fn reference(&self) -> Result<f64, &'static str> {
        let mut p = Problem::new(OptimizationDirection::Minimize);
        let vars: Vec<_> = self
            .c
            .iter()
            .map(|&c| p.add_var(c, (f64::NEG_INFINITY, f64::INFINITY)))
            .collect();
        for (r, row) in self.rows.iter().enumerate() {
            let expr: Vec<_> = row.iter().map(|&(j, v)| (vars[j], v)).collect();
            let op = if r < self.n_eq {
                ComparisonOp::Eq
            } else {
                ComparisonOp::Le
            };
            p.add_constraint(expr, op, self.b[r]);
        }
        match p.solve() {
            Ok(microlp::SolveOutcome::Solution(s)) => Ok(s.objective()),
            Err(microlp::Error::Infeasible) => Err("infeasible"),
            Err(microlp::Error::Unbounded) => Err("unbounded"),
            other => panic!("microlp: {other:?}"),
        }
    }

    fn max_violation(&self, x: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for (r, row) in self.rows.iter().enumerate() {
            let ax: f64 = row.iter().map(|&(j, v)| v * x[j]).sum();
            let viol = if r < self.n_eq {
                (ax - self.b[r]).abs()
            } else {
                ax - self.b[r]
            };
            worst = worst.max(viol);
        }
        worst
    }
}

/// Small integer-valued coefficients (exact zeros, ties and degenerate vertices are common,
/// as in the force programs); right-hand sides from a point that satisfies every row, made
/// tight (degenerate) half the time; or, for `feasible = false`, unrelated.
fn random_lp(rng: &mut ChaCha8Rng, feasible: bool, large: bool) -> Lp {
    let (n, n_eq, n_le) = if large {
        let n = rng.random_range(15..=40);
        (n, rng.random_range(0..=n / 2), rng.random_range(10..=40))
    } else {
        let n = rng.random_range(1..=10);
        (n, rng.random_range(0..=n.min(5)), rng.random_range(0..=10))
    };
    let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-3..=3) as f64).collect();
    let mut rows = Vec::new();
    for _ in 0..n_eq + n_le {
        let mut row = Vec::new();
        for j in 0..n {
            if rng.random_bool(0.5) {
                let v = rng.random_range(-4..=4) as f64;
                if v != 0.0 {
                    row.push((j, v));
                }
            }
        }
        rows.push(row);
    }
    // Bounds as single-entry rows, scaled (−2·x ≤ 4 is x ≥ −2).
    for j in 0..n {
        for sign in [-1.0, 1.0] {
            if rng.random_bool(0.7) {
                let k = sign * [0.5, 1.0, 2.0][rng.random_range(0..3)];
                rows.push(vec![(j, k)]);
            }
        }
    }
    let mut b = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        let ax: f64 = row.iter().map(|&(j, v)| v * x0[j]).sum();
        let slack = if r < n_eq || rng.random_bool(0.5) {
            0.0
        } else {
            rng.random_range(0..=3) as f64
        };
        b.push(if feasible {
            ax + slack
        } else {
            rng.random_range(-5..=5) as f64
        });
    }
    let c = (0..n).map(|_| rng.random_range(-3..=3) as f64).collect();
    Lp {
        m: rows.len(),
        n_eq,
        rows,
        b,
        c,
    }
}

fn objective(lp: &Lp, x: &[f64]) -> f64 {
    lp.c.iter().zip(x).map(|(a, b)| a * b).sum()
}

#[test]
fn random_lps_match_microlp() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let (mut solved, mut infeasible, mut unbounded) = (0, 0, 0);
    let mut most_pivots = 0;
    for i in 0..1700 {
        // The last 200 are large (up to 80 rows): many pivots, refactorisations on the way.
        let lp = random_lp(&mut rng, i % 3 != 0, i >= 1500);
        let (mut s, values) = lp.simplex();
        let st = s.solve(&values, &lp.b, &lp.c);
        most_pivots = most_pivots.max(s.iterations());
        match (lp.reference(), st) {
            (Ok(obj), Status::Solved { .. }) => {
                let x = s.x();
                assert!(
                    lp.max_violation(x) < 1e-8,
                    "lp {i}: violation {} in {lp:?}",
                    lp.max_violation(x)
                );
                let o = objective(&lp, x);
                // microlp works to a feasibility tolerance of ~1e-7.
                assert!(
                    (o - obj).abs() <= 1e-6 * (1.0 + obj.abs()),
                    "lp {i}: simplex {o}, microlp {obj}: {lp:?}"
                );
                // Scaled to kilonewtons the same program scales its optimum alike.
                let b: Vec<f64> = lp.b.iter().map(|v| v * 1e3).collect();
                let (mut big, _) = lp.simplex();
                let sb = big.solve(&values, &b, &lp.c);
                assert!(
                    matches!(sb, Status::Solved { .. }),
                    "lp {i} scaled: {sb:?} {} pivots, {lp:?}",
                    big.iterations()
                );
                let ob = objective(&lp, big.x());
                assert!(
                    (ob - 1e3 * o).abs() <= 1e-9 * (1.0 + ob.abs()),
                    "lp {i} scaled: {ob} against {}",
                    1e3 * o
                );
                solved += 1;
            }
            (Err("infeasible"), Status::Infeasible) => infeasible += 1,
            (Err("unbounded"), Status::Failed) => unbounded += 1,
            (r, st) => panic!("lp {i}: simplex {st:?}, microlp {r:?}: {lp:?}"),
        }
    }
    eprintln!(
        "random LPs: {solved} solved, {infeasible} infeasible, {unbounded} unbounded; \
         up to {most_pivots} pivots"
    );
    assert!(
        most_pivots > 2 * climb::solve::simplex::REFACTOR,
        "refactorisation exercised"
    );
    assert!(
        solved > 600 && infeasible > 200 && unbounded > 50,
        "every verdict exercised: {solved} solved, {infeasible} infeasible, {unbounded} unbounded"
    );
}

#[test]
fn warm_starts_after_changed_numbers_agree_with_cold_solves() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut pivots_warm = 0;
    let mut pivots_cold = 0;
    let mut checked = 0;
    for _ in 0..300 {
        let base = random_lp(&mut rng, true, false);
        if base.reference().is_err() {
            continue;
        }
        let (mut warm, _) = base.simplex();
        for step in 0..12 {
            // Perturb the values (small steps, and now and then a jump) and the right-hand
            // sides; keep the pattern.
            let scale = if step % 5 == 4 { 1.0 } else { 0.02 };
            let mut lp = base.clone();
            for row in &mut lp.rows {
                for e in row.iter_mut().filter(|e| e.1.abs() > 0.0) {
                    e.1 += scale * rng.random_range(-1.0..1.0);
                    if e.1 == 0.0 {
                        e.1 = 0.1;
                    }
                }
            }
            for b in &mut lp.b {
                *b += scale * rng.random_range(-1.0..1.0);
            }
            let (_, _, _, values) = lp.pattern();
            let (mut cold, _) = lp.simplex();
            let sw = warm.solve(&values, &lp.b, &lp.c);
            let sc = cold.solve(&values, &lp.b, &lp.c);
            match (lp.reference(), sw, sc) {
                (Ok(obj), Status::Solved { .. }, Status::Solved { .. }) => {
                    let (ow, oc) = (objective(&lp, warm.x()), objective(&lp, cold.x()));
                    let tol = 1e-6 * (1.0 + obj.abs());
                    assert!(
                        (ow - oc).abs() <= 1e-9 * (1.0 + obj.abs()),
                        "warm {ow}, cold {oc}"
                    );
                    assert!(
                        (ow - obj).abs() <= tol && (oc - obj).abs() <= tol,
                        "warm {ow}, cold {oc}, microlp {obj}"
                    );
                    assert!(lp.max_violation(warm.x()) < 1e-8);
                    pivots_warm += warm.iterations();
                    pivots_cold += cold.iterations();
                    checked += 1;
                }
                (Err("infeasible"), Status::Infeasible, Status::Infeasible) => {}
                (Err("unbounded"), Status::Failed, Status::Failed) => {}
                (r, sw, sc) => panic!("warm {sw:?}, cold {sc:?}, microlp {r:?}: {lp:?}"),
            }
        }
    }
    eprintln!("{checked} warm solves: {pivots_warm} pivots warm, {pivots_cold} cold");
    assert!(checked > 400, "{checked} warm solves checked");
    assert!(
        pivots_warm * 2 < pivots_cold,
        "warm starts save pivots: {pivots_warm} warm against {pivots_cold} cold"
    );
}

#[test]
fn redundant_and_degenerate_rows_and_bad_numbers() {
    // x + y = 1 written three times, x − y ≤ 0 twice, x, y ≥ 0; min −x: x = y = 1/2.
    let lp = Lp {
        m: 7,
        n_eq: 3,
        rows: vec![
            vec![(0, 1.0), (1, 1.0)],
            vec![(0, 2.0), (1, 2.0)],
            vec![(0, 1.0), (1, 1.0)],
            vec![(0, 1.0), (1, -1.0)],
            vec![(0, 1.0), (1, -1.0)],
            vec![(0, -1.0)],
            vec![(1, -1.0)],
        ],
        b: vec![1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        c: vec![-1.0, 0.0],
    };
    let (mut s, values) = lp.simplex();
    assert_eq!(s.dimensions(), (5, 2), "the two bound rows became bounds");
    assert_eq!(
        s.solve(&values, &lp.b, &lp.c),
        Status::Solved { almost: false }
    );
    assert!((s.x()[0] - 0.5).abs() < 1e-12 && (s.x()[1] - 0.5).abs() < 1e-12);
    // Contradictory copies: infeasible.
    let mut b = lp.b.clone();
    b[2] = 1.5;
    assert_eq!(s.solve(&values, &b, &lp.c), Status::Infeasible);
    // Contradictory bounds: infeasible before any pivot.
    let mut lp2 = lp.clone();
    lp2.rows.push(vec![(0, 1.0)]);
    lp2.b.push(-1.0);
    lp2.m += 1;
    let (mut s2, v2) = lp2.simplex();
    assert_eq!(s2.solve(&v2, &lp2.b, &lp2.c), Status::Infeasible);
    assert_eq!(s2.iterations(), 0);
    // NaN and infinite numbers: a failure, not an answer; the next good solve still works.
    let mut bad = values.clone();
    bad[0] = f64::NAN;
    assert_eq!(s.solve(&bad, &lp.b, &lp.c), Status::Failed);
    let mut binf = lp.b.clone();
    binf[0] = f64::INFINITY;
    assert_eq!(s.solve(&values, &binf, &lp.c), Status::Failed);
    assert_eq!(
        s.solve(&values, &lp.b, &lp.c),
        Status::Solved { almost: false }
    );
    assert!((s.x()[0] - 0.5).abs() < 1e-12);
    // Unbounded: min −x with x ≥ 0 only.
    let lp3 = Lp {
        m: 1,
        n_eq: 0,
        rows: vec![vec![(0, -1.0)]],
        b: vec![0.0],
        c: vec![-1.0],
    };
    let (mut s3, v3) = lp3.simplex();
    assert_eq!(s3.solve(&v3, &lp3.b, &lp3.c), Status::Failed);
}
