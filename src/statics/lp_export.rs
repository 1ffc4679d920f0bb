//! LP export of a force program in CPLEX LP format, readable by GLPK (`glpsol --lp`),
//! HiGHS, CPLEX and Gurobi: the independent cross-checks solve exactly the program climb
//! solves, in the form it was built in (`check::write_lp` always builds the interior-point
//! form, so scripts that read its files see one layout).

use super::builder::RowKind;
use super::program::ForceProgram;
use crate::error::{Error, Result};

impl ForceProgram {
    /// Writes the program (as last updated) in CPLEX LP format.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] when the program has second-order cones (exact friction
    /// cones cannot be written as an LP); I/O errors as [`Error::Io`].
    pub fn write_lp(&self, out: &mut impl std::io::Write, title: &str) -> Result<()> {
        let l = &self.layout;
        if l.row_kinds.contains(&RowKind::Soc) {
            return Err(Error::invalid(
                "LP export",
                "exact (second-order) friction cones cannot be written as an LP; use pyramid cones",
            ));
        }
        let io = |e: std::io::Error| Error::Io {
            path: "<lp export>".into(),
            source: e,
        };
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new(); l.row_names.len()];
        for col in 0..l.var_names.len() {
            for k in l.colptr[col]..l.colptr[col + 1] {
                // Round-off terms (|c| < 1e-14, from Jacobian entries that are zero in exact
                // arithmetic) are left out: simplex codes take them for real pivots.
                if self.nz[k].abs() >= 1e-14 {
                    rows[l.rowval[k]].push((col, self.nz[k]));
                }
            }
        }
        let term = |c: f64, name: &str| {
            format!(
                "{} {:.17e} {}",
                if c < 0.0 { "-" } else { "+" },
                c.abs(),
                name
            )
        };
        writeln!(out, "\\ {title}").map_err(io)?;
        writeln!(
            out,
            "\\ written by climb {}; variables: {}, rows: {}",
            env!("CARGO_PKG_VERSION"),
            l.var_names.len(),
            l.row_names.len()
        )
        .map_err(io)?;
        writeln!(out, "Minimize").map_err(io)?;
        let mut obj = String::from(" obj:");
        let mut any = false;
        for (i, c) in l.cost.iter().enumerate() {
            if *c != 0.0 {
                obj.push(' ');
                obj.push_str(&term(*c, &l.var_names[i]));
                any = true;
            }
        }
        if !any {
            obj.push_str(&format!(" + 0 {}", l.var_names[0]));
        }
        writeln!(out, "{obj}").map_err(io)?;
        writeln!(out, "Subject To").map_err(io)?;
        for (r, entries) in rows.iter().enumerate() {
            let mut line = format!(" {}:", l.row_names[r]);
            if entries.is_empty() {
                line.push_str(&format!(" + 0 {}", l.var_names[0]));
            }
            for (col, v) in entries {
                line.push(' ');
                line.push_str(&term(*v, &l.var_names[*col]));
            }
            let op = if l.row_kinds[r] == RowKind::Eq {
                "="
            } else {
                "<="
            };
            line.push_str(&format!(" {op} {:.17e}", self.b[r]));
            writeln!(out, "{line}").map_err(io)?;
        }
        writeln!(out, "Bounds").map_err(io)?;
        for n in &l.var_names {
            writeln!(out, " {n} free").map_err(io)?;
        }
        writeln!(out, "End").map_err(io)?;
        Ok(())
    }
}
