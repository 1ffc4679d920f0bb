//! Flag values shared by the subcommands: robot loading, `--base`, `--q NAME=VALUE,…`.

use std::path::PathBuf;

use anyhow::{anyhow, bail, Context, Result};
use clap::Args;

use climb::model::{LoadOptions, ResourcePaths, Sidecar};
use climb::{Iso3, Model};

/// Flags that say how to load the robot.
#[derive(Args, Debug, Clone)]
pub struct RobotSource {
    /// The robot's URDF file.
    pub urdf: PathBuf,
    /// Extra directory to search for `package://` resources (repeatable).
    #[arg(long = "package-path", value_name = "DIR")]
    pub package_path: Vec<PathBuf>,
    /// Sidecar YAML to use instead of NAME.yaml next to NAME.urdf.
    #[arg(long, value_name = "FILE", conflicts_with = "no_sidecar")]
    pub sidecar: Option<PathBuf>,
    /// Ignore the sidecar NAME.yaml next to NAME.urdf.
    #[arg(long)]
    pub no_sidecar: bool,
    /// The end-effector links, replacing the automatic choice (and the sidecar's list).
    #[arg(long = "end-effectors", value_name = "LINK,…", value_delimiter = ',')]
    pub end_effectors: Option<Vec<String>>,
}

impl RobotSource {
    /// Loads the model.
    pub fn load(&self) -> Result<Model> {
        let mut sidecar = match &self.sidecar {
            Some(p) => Some(Sidecar::from_file(p)?),
            None => None,
        };
        if let Some(links) = &self.end_effectors {
            // Over the sidecar that would be read (its other fields stay), or alone.
            let auto = self.urdf.with_extension("yaml");
            let base = match sidecar.take() {
                Some(s) => s,
                None if !self.no_sidecar && auto.is_file() => Sidecar::from_file(&auto)?,
                None => Sidecar::default(),
            };
            let links: Vec<String> = links
                .iter()
                .map(|l| l.trim().to_string())
                .filter(|l| !l.is_empty())
                .collect();
            if links.is_empty() {
                bail!("--end-effectors: no link given");
            }
            sidecar = Some(base.with_end_effectors(&links));
        }
        let opts = LoadOptions {
            resources: ResourcePaths::new(self.package_path.clone()),
            auto_sidecar: !self.no_sidecar,
            sidecar,
        };
        let model = Model::from_urdf_file_with(&self.urdf, &opts);
        match (model, &self.end_effectors) {
            (Err(e @ climb::Error::InvalidInput { .. }), Some(_)) => {
                Err(anyhow::Error::new(e).context("--end-effectors"))
            }
            (m, _) => Ok(m?),
        }
    }
}

/// Parses `a,b,c,…` into exactly `n` finite numbers.
pub fn parse_list(flag: &str, s: &str, n: usize) -> Result<Vec<f64>> {
    let vals: Vec<f64> = s
        .split(',')
        .map(|t| {
            let t = t.trim();
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow!("{flag}: '{t}' is not a finite number (in \"{s}\")"))
        })
        .collect::<Result<_>>()?;
    if vals.len() != n {
        bail!(
            "{flag}: expected {n} comma-separated numbers, got {} (\"{s}\")",
            vals.len()
        );
    }
    Ok(vals)
}

/// Parses a pose: `x,y,z,roll,pitch,yaw` or `x,y,z,qx,qy,qz,qw`.
pub fn parse_pose(flag: &str, s: &str) -> Result<climb::Iso3> {
    let n = s.split(',').count();
    let v = parse_list(flag, s, if n == 7 { 7 } else { 6 })?;
    climb::math::iso_from_numbers("base pose", &v).with_context(|| flag.to_string())
}

/// Parses `NAME=VALUE,…` into pairs of finite values.
pub fn parse_named(flag: &str, s: &str) -> Result<Vec<(String, f64)>> {
    let mut out = Vec::new();
    for item in s.split(',').map(str::trim).filter(|t| !t.is_empty()) {
        let (name, val) = item
            .split_once('=')
            .ok_or_else(|| anyhow!("{flag}: '{item}' is not NAME=VALUE"))?;
        let v: f64 = val
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| anyhow!("{flag}: value of '{name}' is '{val}', not a finite number"))?;
        out.push((name.trim().to_string(), v));
    }
    Ok(out)
}

/// The base pose from `--base x,y,z,roll,pitch,yaw` (default: the model's).
pub fn base_pose(model: &Model, base: Option<&str>) -> Result<Iso3> {
    match base {
        None => Ok(model.default_base_pose),
        Some(s) => {
            if matches!(model.base, climb::Base::Fixed) {
                bail!(
                    "--base: robot '{}' has a fixed base (its root link is welded to 'world')",
                    model.name
                );
            }
            parse_pose("--base", s)
        }
    }
}

/// Joint coordinates from `--q NAME=VALUE,…` (unnamed joints at 0).
pub fn joint_coordinates(model: &Model, flag: &str, q: Option<&str>) -> Result<Vec<f64>> {
    let pairs = match q {
        Some(s) => parse_named(flag, s)?,
        None => Vec::new(),
    };
    model
        .q_from_named(pairs.iter().map(|(n, v)| (n.as_str(), *v)))
        .with_context(|| format!("{flag} for robot '{}'", model.name))
}
