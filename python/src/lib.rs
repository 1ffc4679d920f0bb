//! Python bindings of climb: the extension module `climb._climb` behind the Python package
//! `climb` (`python/climb/__init__.py` re-exports it; `__init__.pyi` types it). Models,
//! hold sets, kinematics into numpy arrays, and the stance check with the CLI's JSON as a
//! dict. Every entry point converts climb's errors into the `ClimbError` hierarchy with the
//! CLI's one-line messages, checks array shapes (`ValueError`), and releases the GIL for the
//! long calls.

use std::path::PathBuf;

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};

use climb::check::{CheckSettings, Objective};
use climb::collision::{CollisionModel, CollisionOptions, CollisionSettings, Environment};
use climb::holds::StanceSpec;
use climb::model::ResourcePaths;
use climb::statics::ConeMode;

pyo3::create_exception!(
    climb,
    ClimbError,
    PyException,
    "An error of climb, with the CLI's one-line message (file, line, element, value)."
);
pyo3::create_exception!(
    climb,
    UrdfError,
    ClimbError,
    "A URDF (or its meshes) that cannot be read or is not a valid robot."
);
pyo3::create_exception!(
    climb,
    YamlError,
    ClimbError,
    "A hold set, sidecar or scenario that cannot be read or is invalid."
);
pyo3::create_exception!(
    climb,
    UnreachableError,
    ClimbError,
    "An end effector that cannot reach its hold (the residual is in the message)."
);
pyo3::create_exception!(
    climb,
    InvalidInputError,
    ClimbError,
    "A value or name climb refuses (unknown names, non-finite or out-of-bounds numbers)."
);

/// climb's error as the Python exception of its kind.
fn err(e: climb::Error) -> PyErr {
    let msg = climb::error::one_line(&e.to_string());
    match e {
        climb::Error::Yaml { .. } => YamlError::new_err(msg),
        climb::Error::Unreachable { .. } => UnreachableError::new_err(msg),
        climb::Error::InvalidInput { .. } | climb::Error::UnknownName { .. } => {
            InvalidInputError::new_err(msg)
        }
        climb::Error::Io { .. } => ClimbError::new_err(msg),
        _ => UrdfError::new_err(msg),
    }
}

fn load(
    text: Option<&str>,
    path: Option<PathBuf>,
    sidecar: Option<PathBuf>,
    package_paths: Vec<PathBuf>,
) -> climb::Result<climb::Model> {
    let mut opts = climb::LoadOptions {
        resources: ResourcePaths::new(package_paths),
        ..Default::default()
    };
    if let Some(s) = sidecar {
        opts.sidecar = Some(climb::model::Sidecar::from_file(&s)?);
    }
    match (text, path) {
        (Some(t), _) => climb::Model::from_urdf_str(t, &opts),
        (None, Some(p)) => climb::Model::from_urdf_file_with(p, &opts),
        (None, None) => unreachable!("one of text or path"),
    }
}

/// A robot: loaded once from a URDF (and its sidecar), immutable.
#[pyclass(frozen, module = "climb")]
struct Model {
    inner: climb::Model,
    package_paths: Vec<PathBuf>,
}

#[pymethods]
impl Model {
    /// Loads a URDF file, with the sidecar `NAME.yaml` next to it unless `sidecar` names
    /// another; `package_paths` are searched for `package://` meshes.
    #[staticmethod]
    #[pyo3(signature = (path, sidecar=None, package_paths=Vec::new()))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        sidecar: Option<PathBuf>,
        package_paths: Vec<PathBuf>,
    ) -> PyResult<Self> {
        let pp = package_paths.clone();
        let inner = py
            .detach(|| load(None, Some(path), sidecar, pp))
            .map_err(err)?;
        Ok(Model {
            inner,
            package_paths,
        })
    }

    /// Parses a URDF given as text (meshes are looked for in `package_paths`).
    #[staticmethod]
    #[pyo3(signature = (text, sidecar=None, package_paths=Vec::new()))]
    fn from_urdf_string(
        py: Python<'_>,
        text: &str,
        sidecar: Option<PathBuf>,
        package_paths: Vec<PathBuf>,
    ) -> PyResult<Self> {
        let pp = package_paths.clone();
        let text = text.to_string();
        let inner = py
            .detach(|| load(Some(&text), None, sidecar, pp))
            .map_err(err)?;
        Ok(Model {
            inner,
            package_paths,
        })
    }

    /// The URDF robot name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }
    /// Number of joint coordinates (the length of `q`).
    #[getter]
    fn nq(&self) -> usize {
        self.inner.nq()
    }
    /// Number of velocity coordinates (base ones, then joints).
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }
    /// "floating", "planar" or "fixed".
    #[getter]
    fn base_type(&self) -> &'static str {
        self.inner.base.kind()
    }
    /// Total mass (kg).
    #[getter]
    fn mass(&self) -> f64 {
        self.inner.mass
    }
    /// The joint coordinates' names, in `q` order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        (0..self.inner.nq())
            .map(|i| self.inner.coordinate_name(i).to_string())
            .collect()
    }
    /// The velocity coordinates' names (base ones, then joints), in `v` order.
    #[getter]
    fn velocity_names(&self) -> Vec<String> {
        self.inner.coordinate_names()
    }
    /// The end-effector links (a surface contact once), in order.
    #[getter]
    fn end_effector_names(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for id in self.inner.end_effector_ids() {
            let n = self.inner.end_effector_name(id).to_string();
            if !out.contains(&n) {
                out.push(n);
            }
        }
        out
    }
    /// Each joint coordinate's position limits (nq × 2: lower, upper; ±inf where unbounded).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let m = &self.inner;
        Array2::from_shape_fn((m.nq(), 2), |(i, k)| {
            let j = &m.joints()[m.coordinates()[i].idx()];
            if k == 0 {
                j.lower
            } else {
                j.upper
            }
        })
        .into_pyarray(py)
    }
    /// Each joint coordinate's torque limit (N·m or N; `None`: unlimited; 0: passive).
    #[getter]
    fn torque_limits(&self) -> Vec<Option<f64>> {
        self.inner.torque_limits(None)
    }
    /// Warnings of the load.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }
    /// The index in `q` of joint `name`.
    fn joint_index(&self, name: &str) -> PyResult<usize> {
        self.inner.coordinate_index(name).map_err(err)
    }
    /// `q` (numpy, length nq) from `{joint: value}`; joints not named are 0.
    fn q_from_dict<'py>(
        &self,
        py: Python<'py>,
        values: std::collections::HashMap<String, f64>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let q = self
            .inner
            .q_from_named(values.iter().map(|(k, v)| (k.as_str(), *v)))
            .map_err(err)?;
        Ok(q.into_pyarray(py))
    }
    /// The document of `climb robot --json`, as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &climb::report::robot_json(&self.inner))
    }
    fn __repr__(&self) -> String {
        format!(
            "climb.Model('{}', base={}, nq={}, end_effectors={:?})",
            self.inner.name,
            self.inner.base.kind(),
            self.inner.nq(),
            self.end_effector_names()
        )
    }
}

/// Holds with friction cones, gravity, named stances and obstacles (a hold-set YAML).
#[pyclass(frozen, module = "climb")]
struct HoldSet {
    inner: climb::HoldSet,
}

#[pymethods]
impl HoldSet {
    /// Reads a hold-set YAML file.
    #[staticmethod]
    fn from_yaml(path: PathBuf) -> PyResult<Self> {
        Ok(HoldSet {
            inner: climb::HoldSet::from_file(&path).map_err(err)?,
        })
    }
    /// Parses hold-set YAML text (`name` stands for the file in messages).
    #[staticmethod]
    #[pyo3(signature = (text, name="<string>"))]
    fn from_string(text: &str, name: &str) -> PyResult<Self> {
        Ok(HoldSet {
            inner: climb::HoldSet::from_yaml(text, std::path::Path::new(name)).map_err(err)?,
        })
    }
    /// From a dict shaped like the YAML (`{"holds": [...], "stances": [...], ...}`).
    #[staticmethod]
    fn from_dict(py: Python<'_>, data: &Bound<'_, PyDict>) -> PyResult<Self> {
        let json = py.import("json")?;
        let text: String = json.call_method1("dumps", (data,))?.extract()?;
        // JSON is YAML: the same loader, checks and messages.
        Self::from_string(&text, "<dict>")
    }
    /// The holds' ids, in order.
    #[getter]
    fn hold_ids(&self) -> Vec<String> {
        self.inner.holds().iter().map(|h| h.id.clone()).collect()
    }
    /// The named stances.
    #[getter]
    fn stance_names(&self) -> Vec<String> {
        self.inner.stances.iter().map(|s| s.name.clone()).collect()
    }
    /// Gravity (m/s², world).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let g = self.inner.gravity;
        Array1::from(vec![g.x, g.y, g.z]).into_pyarray(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "climb.HoldSet({} holds, stances {:?})",
            self.inner.holds().len(),
            self.stance_names()
        )
    }
}

/// A base pose from 6 numbers (x, y, z, roll, pitch, yaw), 7 (x, y, z, qx, qy, qz, qw) or a
/// 4 × 4 homogeneous matrix.
fn pose(obj: &Bound<'_, PyAny>) -> PyResult<climb::Iso3> {
    if let Ok(m) = obj.extract::<Vec<Vec<f64>>>() {
        if m.len() != 4 || m.iter().any(|r| r.len() != 4) {
            return Err(PyValueError::new_err("base: a matrix must be 4 × 4"));
        }
        let flat: Vec<f64> = m.iter().take(3).flat_map(|r| r.iter().copied()).collect();
        let rot = climb::math::Mat3::new(
            flat[0], flat[1], flat[2], flat[4], flat[5], flat[6], flat[8], flat[9], flat[10],
        );
        let r = nalgebra::Rotation3::from_matrix(&rot);
        if (r.matrix() - rot).amax() > 1e-6 || flat.iter().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(
                "base: the matrix's 3 × 3 block is not a rotation",
            ));
        }
        return Ok(climb::Iso3::from_parts(
            nalgebra::Translation3::new(flat[3], flat[7], flat[11]),
            nalgebra::UnitQuaternion::from_rotation_matrix(&r),
        ));
    }
    let v: Vec<f64> = obj
        .extract()
        .map_err(|_| PyValueError::new_err("base: give 6 or 7 numbers, or a 4 × 4 matrix"))?;
    climb::math::iso_from_numbers("base", &v).map_err(err)
}

/// The stance of the arguments: a named `stance` of `h`, or `contacts` `{link: hold}`; with
/// `base` and `q` (`{joint: value}`) over it; and whether `base` is "auto" (left to the
/// caller).
fn stance_spec(
    h: &climb::HoldSet,
    stance: Option<&str>,
    contacts: Option<std::collections::BTreeMap<String, String>>,
    base: Option<&Bound<'_, PyAny>>,
    q: Option<&Bound<'_, PyDict>>,
) -> PyResult<(StanceSpec, bool)> {
    let mut spec = match (stance, contacts) {
        (Some(_), Some(_)) => {
            return Err(PyValueError::new_err("give stance or contacts, not both"))
        }
        (Some(n), None) => h.stance(n).map_err(err)?.clone(),
        (None, Some(c)) => StanceSpec {
            name: "python".into(),
            base: None,
            contacts: c.into_iter().collect(),
            joints: Vec::new(),
        },
        (None, None) => return Err(PyValueError::new_err("give stance=NAME or contacts={...}")),
    };
    let auto = base
        .and_then(|b| b.extract::<String>().ok())
        .is_some_and(|s| s == "auto");
    if let (Some(b), false) = (base, auto) {
        spec.base = Some(pose(b)?);
    }
    if let Some(d) = q {
        for (k, v) in d.iter() {
            let (k, v) = (k.extract::<String>()?, v.extract::<f64>()?);
            spec.joints.retain(|(n, _)| *n != k);
            spec.joints.push((k, v));
        }
    }
    Ok((spec, auto))
}

/// `q` from a dict `{joint: value}` (others 0) or a sequence of length nq.
fn joints(model: &climb::Model, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    let Some(obj) = obj else {
        return Ok(vec![0.0; model.nq()]);
    };
    if let Ok(d) = obj.cast::<PyDict>() {
        let named: Vec<(String, f64)> = d
            .iter()
            .map(|(k, v)| Ok((k.extract::<String>()?, v.extract::<f64>()?)))
            .collect::<PyResult<_>>()?;
        return model
            .q_from_named(named.iter().map(|(k, v)| (k.as_str(), *v)))
            .map_err(err);
    }
    let q: Vec<f64> = obj
        .extract()
        .map_err(|_| PyValueError::new_err("q: give a dict {joint: value} or nq numbers"))?;
    if q.len() != model.nq() {
        return Err(PyValueError::new_err(format!(
            "q: {} values for {} joint coordinates",
            q.len(),
            model.nq()
        )));
    }
    Ok(q)
}

/// Contact kinematics, centre of mass and gravity at `base`, `q` (and with `dynamics`, the
/// mass matrix and bias forces at velocity `v`), as numpy arrays: `contact_positions`
/// (ne × 3), `contact_jacobians` (ne × 3 × nv), `com` (3), `com_jacobian` (3 × nv),
/// `gravity` (nv), and `mass_matrix` (nv × nv), `bias` (nv). The contact points are the end
/// effectors' fixed points, as `climb kinematics` gives them.
#[pyfunction]
#[pyo3(signature = (model, base=None, q=None, gravity=None, dynamics=false, v=None))]
fn kinematics<'py>(
    py: Python<'py>,
    model: &Model,
    base: Option<&Bound<'py, PyAny>>,
    q: Option<&Bound<'py, PyAny>>,
    gravity: Option<[f64; 3]>,
    dynamics: bool,
    v: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &model.inner;
    let base = match base {
        Some(b) => pose(b)?,
        None => m.default_base_pose,
    };
    let q = joints(m, q)?;
    let g = climb::Vec3::from(gravity.unwrap_or([0.0, 0.0, -9.81]));
    let v: Vec<f64> = match v {
        Some(a) => a.as_slice()?.to_vec(),
        None => vec![0.0; m.nv()],
    };
    if v.len() != m.nv() {
        return Err(PyValueError::new_err(format!(
            "v: {} values for {} velocity coordinates",
            v.len(),
            m.nv()
        )));
    }
    let mut data = climb::Data::new(m);
    climb::update_kinematics(m, &mut data, &base, &q, &g).map_err(err)?;
    climb::com_jacobian(m, &mut data);
    if dynamics {
        climb::mass_matrix(m, &mut data);
        climb::bias_forces(m, &mut data, &v, &g).map_err(err)?;
    }
    data.check_finite(m, dynamics).map_err(err)?;
    let ne = m.end_effectors().len();
    let nv = m.nv();
    let out = PyDict::new(py);
    let mut pos = Array2::zeros((ne, 3));
    let mut jac = Array3::zeros((ne, 3, nv));
    for i in 0..ne {
        for k in 0..3 {
            pos[(i, k)] = data.contact_positions[i][k];
            for c in 0..nv {
                jac[(i, k, c)] = data.contact_jacobians[i][(k, c)];
            }
        }
    }
    out.set_item("contact_positions", pos.into_pyarray(py))?;
    out.set_item("contact_jacobians", jac.into_pyarray(py))?;
    out.set_item(
        "com",
        Array1::from(vec![data.com.x, data.com.y, data.com.z]).into_pyarray(py),
    )?;
    let cj = Array2::from_shape_fn((3, nv), |(r, c)| data.com_jacobian[(r, c)]);
    out.set_item("com_jacobian", cj.into_pyarray(py))?;
    out.set_item(
        "gravity",
        Array1::from(data.gravity.as_slice().to_vec()).into_pyarray(py),
    )?;
    if dynamics {
        let mm = Array2::from_shape_fn((nv, nv), |(r, c)| data.mass_matrix[(r, c)]);
        out.set_item("mass_matrix", mm.into_pyarray(py))?;
        out.set_item(
            "bias",
            Array1::from(data.bias.as_slice().to_vec()).into_pyarray(py),
        )?;
    }
    Ok(out)
}

/// The result of [`check`]: the CLI's JSON document, with its main numbers as attributes
/// (the document is written on first use, not by the check).
#[pyclass(frozen, module = "climb")]
struct CheckResult {
    model: Py<Model>,
    holds: Py<HoldSet>,
    stance: climb::Stance,
    settings: CheckSettings,
    report: climb::check::CheckReport,
    json: std::sync::OnceLock<serde_json::Value>,
}

impl CheckResult {
    fn doc(&self, py: Python<'_>) -> &serde_json::Value {
        self.json.get_or_init(|| {
            let (m, h) = (self.model.get(), self.holds.get());
            let _ = py;
            climb::report::check_json(
                &m.inner,
                &h.inner,
                &self.stance,
                &self.settings,
                &self.report,
            )
        })
    }
}

#[pymethods]
impl CheckResult {
    /// Whether the robot can hold the stance (forces, torques, collisions).
    #[getter]
    fn feasible(&self) -> bool {
        self.report.verdict == climb::check::Verdict::Feasible
    }
    /// "feasible", "infeasible" or "solver_failure".
    #[getter]
    fn status(&self) -> &'static str {
        match self.report.verdict {
            climb::check::Verdict::Feasible => "feasible",
            climb::check::Verdict::Infeasible => "infeasible",
            climb::check::Verdict::SolverFailure(_) => "solver_failure",
        }
    }
    /// The smallest achievable max |τ|/τmax (≤ 1 when the limits can be met), or None.
    #[getter]
    fn min_max_torque_ratio(&self) -> Option<f64> {
        self.report.min_max_torque_ratio
    }
    /// 1 − the largest friction usage of the reported forces, or None.
    #[getter]
    fn friction_margin(&self) -> Option<f64> {
        self.report.friction_margin
    }
    /// The objective's value (J1 + W·J2 of the reported forces), or None.
    #[getter]
    fn objective(&self) -> Option<f64> {
        self.report.objective
    }
    /// The contact forces (contacts × 3, world, N; a surface's corners each), or an empty
    /// (0 × 3) array when no forces were found.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let c = &self.report.contacts;
        Array2::from_shape_fn((c.len(), 3), |(i, k)| c[i].force[k]).into_pyarray(py)
    }
    /// 1 − the largest torque usage |τ|/τmax of the reported forces, or None.
    #[getter]
    fn torque_margin(&self) -> Option<f64> {
        (self.report.verdict == climb::check::Verdict::Feasible)
            .then(|| 1.0 - self.report.largest_usages().0)
    }
    /// `{joint: τ}` (N·m or N).
    #[getter]
    fn torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.doc(py)["torques"])
    }
    /// `{joint: q}` of the stance.
    #[getter]
    fn joints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.doc(py)["joints"])
    }
    /// Per contact: `{"link", "hold", "force", "friction_usage", ...}`.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.doc(py)["contacts"])
    }
    /// Why not: `[{"kind", "message", ...}]`.
    #[getter]
    fn diagnosis<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.doc(py)["diagnosis"])
    }
    /// `[{"a", "b", "depth", "kind"}]`.
    #[getter]
    fn collisions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.doc(py)["collisions"])
    }
    /// The whole document, equal to `climb check --json`'s.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, self.doc(py))
    }
    /// The CLI's text report.
    fn __str__(&self) -> String {
        let (m, h) = (self.model.get(), self.holds.get());
        climb::report::check_text(
            &m.inner,
            &h.inner,
            &self.stance,
            &self.settings,
            &self.report,
        )
    }
    fn __repr__(&self) -> String {
        format!(
            "climb.CheckResult(status='{}', min_max_torque_ratio={:?}, friction_margin={:?})",
            self.status(),
            self.min_max_torque_ratio(),
            self.friction_margin()
        )
    }
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| ClimbError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Can the robot hold this stance? As `climb check`: a named stance of the hold set, or
/// `contacts` `{end-effector link: hold id}`; `base` (6 or 7 numbers, a 4 × 4 matrix, or
/// "auto") and `q` (`{joint: value}`) override the stance's; joints of the contact limbs not
/// given are solved by inverse kinematics. Settings as the CLI's flags. The GIL is released
/// while it runs.
#[pyfunction]
#[pyo3(signature = (model, holds, stance=None, contacts=None, base=None, q=None, *,
    objective="margins", torque_limit=None, centering=0.0, cone=None, collision=true, margin=0.0))]
#[allow(clippy::too_many_arguments)]
fn check(
    py: Python<'_>,
    model: Bound<'_, Model>,
    holds: Bound<'_, HoldSet>,
    stance: Option<&str>,
    contacts: Option<std::collections::BTreeMap<String, String>>,
    base: Option<&Bound<'_, PyAny>>,
    q: Option<&Bound<'_, PyDict>>,
    objective: &str,
    torque_limit: Option<f64>,
    centering: f64,
    cone: Option<&str>,
    collision: bool,
    margin: f64,
) -> PyResult<CheckResult> {
    let (model_ref, holds_ref) = (model.get(), holds.get());
    let m = &model_ref.inner;
    let h = &holds_ref.inner;
    let (spec, auto_base) = stance_spec(h, stance, contacts, base, q)?;
    let settings = check_settings(objective, torque_limit, centering, cone, collision, margin)?;
    let package_paths = model_ref.package_paths.clone();
    let run = || -> climb::Result<(climb::Stance, climb::check::CheckReport)> {
        let geometry = geometry(m, h, &package_paths, collision)?;
        let g = geometry.as_ref().map(|(c, e)| (c, e));
        let s = if auto_base {
            climb::check::find_base(m, h, &spec, &settings, g)?.stance
        } else {
            climb::check::balanced_stance(m, h, &spec, &Default::default(), &settings, g, 16)?
        };
        let report = climb::check::check_with(m, h, &s, &settings, g)?;
        Ok((s, report))
    };
    let (stance, report) = py.detach(run).map_err(err)?;
    Ok(CheckResult {
        model: model.unbind(),
        holds: holds.unbind(),
        stance,
        settings,
        report,
        json: std::sync::OnceLock::new(),
    })
}

/// The check settings of the keyword arguments shared by `check`, `sweep`.
fn check_settings(
    objective: &str,
    torque_limit: Option<f64>,
    centering: f64,
    cone: Option<&str>,
    collision: bool,
    margin: f64,
) -> PyResult<CheckSettings> {
    let mut settings = CheckSettings {
        objective: match objective {
            "margins" => Objective::Margins,
            "torque" => Objective::Torque,
            "min_max_torque_ratio" => Objective::MinMaxTorqueRatio,
            "max_friction_margin" => Objective::MaxFrictionMargin,
            o => {
                return Err(PyValueError::new_err(format!(
                    "objective '{o}': give margins, torque, min_max_torque_ratio or \
                     max_friction_margin"
                )))
            }
        },
        centering,
        ..Default::default()
    };
    settings.program.torque_limit = torque_limit;
    settings.program.cone = match cone {
        None => ConeMode::AsWritten,
        Some("pyramid") => ConeMode::Pyramid,
        Some("exact") => ConeMode::Exact,
        Some(c) => {
            return Err(PyValueError::new_err(format!(
                "cone '{c}': give pyramid or exact"
            )))
        }
    };
    settings.collision = collision.then(|| CollisionSettings {
        margin,
        ..Default::default()
    });
    settings.program.validate().map_err(err)?;
    if let Some(c) = &settings.collision {
        c.validate().map_err(err)?;
    }
    Ok(settings)
}

/// The collision model and environment of a robot on holds (`None` without collision shapes
/// or when not asked).
fn geometry(
    m: &climb::Model,
    h: &climb::HoldSet,
    package_paths: &[PathBuf],
    collision: bool,
) -> climb::Result<Option<(CollisionModel, Environment)>> {
    if !collision {
        return Ok(None);
    }
    let opts = CollisionOptions {
        resources: ResourcePaths::new(package_paths.to_vec()),
        allowed: Vec::new(),
    };
    climb::collision::geometry(m, h, &opts)
}

/// `climb sweep` from Python: the stance check at every point of a grid (`vary` maps each
/// parameter to `(lo, hi, n)`, the last one fastest) or of `samples` random points (`vary`
/// maps to `(lo, hi)`), on every core, the GIL released. Parameters as the CLI's:
/// `base.x|y|z|roll|pitch|yaw`, `hold.ID.x|y|z`, `friction`, `torque_limit`,
/// `wrench.fx|…|tz`, `joint.NAME`. The stance's own joints start every point's inverse
/// kinematics; `q` holds joints. `shard=(i, n)` runs the i-th of n contiguous shares (the
/// shares' points, concatenated, are the whole sweep's). Returns `{"points": [one dict per
/// point, as the CLI's JSON lines], "summary": {...}}`.
#[pyfunction]
#[pyo3(signature = (model, holds, vary, stance=None, contacts=None, base=None, q=None, *,
    samples=None, seed=0, shard=None, objective="margins", torque_limit=None, centering=0.0,
    cone=None, collision=true, margin=0.0))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    model: Bound<'py, Model>,
    holds: Bound<'py, HoldSet>,
    vary: &Bound<'py, PyDict>,
    stance: Option<&str>,
    contacts: Option<std::collections::BTreeMap<String, String>>,
    base: Option<&Bound<'py, PyAny>>,
    q: Option<&Bound<'py, PyDict>>,
    samples: Option<usize>,
    seed: u64,
    shard: Option<(usize, usize)>,
    objective: &str,
    torque_limit: Option<f64>,
    centering: f64,
    cone: Option<&str>,
    collision: bool,
    margin: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use climb::sweep::{Axis, Param, Sampling, Sweep};
    let (model_ref, holds_ref) = (model.get(), holds.get());
    let (m, h) = (&model_ref.inner, &holds_ref.inner);
    let settings = check_settings(objective, torque_limit, centering, cone, collision, margin)?;
    let (mut spec, auto) = stance_spec(h, stance, contacts, base, None)?;
    if auto {
        return Err(PyValueError::new_err(
            "base='auto': a sweep needs a nominal base pose",
        ));
    }
    let start = std::mem::take(&mut spec.joints);
    if let Some(d) = q {
        for (k, v) in d.iter() {
            spec.joints
                .push((k.extract::<String>()?, v.extract::<f64>()?));
        }
    }
    let mut axes = Vec::new();
    for (k, v) in vary.iter() {
        let name: String = k.extract()?;
        let vals: Vec<f64> = v.extract()?;
        let param = Param::parse(m, h, &name).map_err(err)?;
        let (lo, hi, n) = match (vals.as_slice(), samples) {
            ([lo, hi], Some(_)) => (*lo, *hi, 1),
            ([lo, hi, n], _) if *n >= 0.0 && n.fract() == 0.0 => (*lo, *hi, *n as usize),
            ([v], _) => (*v, *v, 1),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "vary['{name}']: give (lo, hi, n) (or (lo, hi) with samples)"
                )))
            }
        };
        axes.push(Axis { param, lo, hi, n });
    }
    let sw = Sweep {
        spec,
        start,
        axes,
        sampling: match samples {
            Some(samples) => Sampling::Random { samples, seed },
            None => Sampling::Grid,
        },
    };
    sw.validate(m, h).map_err(err)?;
    let range = match shard {
        Some((i, n)) => sw.shard_range(i, n).map_err(err)?,
        None => 0..sw.len(),
    };
    let pp = model_ref.package_paths.clone();
    let run = || -> climb::Result<(Vec<serde_json::Value>, serde_json::Value)> {
        let geo = geometry(m, h, &pp, collision)?;
        let mut lines = Vec::new();
        let summary = climb::sweep::run(
            m,
            h,
            &sw,
            &settings,
            geo.as_ref().map(|(c, e)| (c, e)),
            range.clone(),
            &|_| {},
            |r| {
                lines.push(climb::report::sweep_point_json(m, h, &sw, r));
                Ok(())
            },
        )?;
        Ok((
            lines,
            climb::report::sweep_summary_json(m, h, &sw, &summary, &range),
        ))
    };
    let (lines, summary) = py.detach(run).map_err(err)?;
    let out = PyDict::new(py);
    out.set_item("points", json_to_py(py, &serde_json::Value::Array(lines))?)?;
    out.set_item("summary", json_to_py(py, &summary)?)?;
    Ok(out)
}

/// `climb sim --trials` from Python: trials `shard` (default all of `0..n`) of the
/// scenario's Monte Carlo distributions seeded `seed`, each with every controller of
/// `controllers`, on every core, the GIL released. Returns `{"trials": [one dict per trial,
/// as the CLI's JSON lines], "summary": {...}}`.
#[pyfunction]
#[pyo3(signature = (scenario, n, *, seed=0, shard=None, controllers=vec!["cfc".to_string(), "joint".to_string()]))]
fn trials<'py>(
    py: Python<'py>,
    scenario: PathBuf,
    n: usize,
    seed: u64,
    shard: Option<(usize, usize)>,
    controllers: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let kinds = controllers
        .iter()
        .map(|c| match c.as_str() {
            "cfc" => Ok(climb::sim::ControllerKind::Cfc),
            "joint" => Ok(climb::sim::ControllerKind::Joint),
            c => Err(PyValueError::new_err(format!(
                "controller '{c}': give cfc or joint"
            ))),
        })
        .collect::<PyResult<Vec<_>>>()?;
    if n == 0 {
        return Err(PyValueError::new_err("n: 0 trials"));
    }
    let range = match shard {
        Some((i, k)) => climb::sim::shard(n, i, k).map_err(err)?,
        None => 0..n,
    };
    let run = || -> climb::Result<(Vec<serde_json::Value>, serde_json::Value)> {
        let sc = climb::sim::Scenario::from_file(&scenario)?;
        let mut lines = Vec::new();
        let s = climb::sim::run_trials(&sc, &kinds, seed, range.clone(), &|_| {}, |t| {
            lines.push(climb::report::trial_json(t));
            Ok(())
        })?;
        Ok((lines, climb::report::trials_summary_json(&s, seed, &range)))
    };
    let (lines, summary) = py.detach(run).map_err(err)?;
    let out = PyDict::new(py);
    out.set_item("trials", json_to_py(py, &serde_json::Value::Array(lines))?)?;
    out.set_item("summary", json_to_py(py, &summary)?)?;
    Ok(out)
}

/// A base pose from a numpy array without allocating: 7 numbers (x, y, z, qx, qy, qz, qw)
/// or 6 (x, y, z, roll, pitch, yaw).
fn pose_from_slice(v: &[f64]) -> PyResult<climb::Iso3> {
    match v.len() {
        6 | 7 => climb::math::iso_from_numbers("base", v).map_err(err),
        n => Err(PyValueError::new_err(format!(
            "base: {n} numbers (give x, y, z, qx, qy, qz, qw or x, y, z, roll, pitch, yaw)"
        ))),
    }
}

/// One controller step on a state given as numpy arrays, the torques written into `out`
/// (or a new array): the common body of the controllers' `step`.
#[allow(clippy::too_many_arguments)]
fn step_into<'py>(
    py: Python<'py>,
    ctrl: &mut dyn climb::control::Controller,
    state: &mut climb::control::State,
    cmd: &mut climb::control::Command,
    t: f64,
    base: PyReadonlyArray1<'py, f64>,
    q: PyReadonlyArray1<'py, f64>,
    v: PyReadonlyArray1<'py, f64>,
    out: Option<Bound<'py, numpy::PyArray1<f64>>>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    use numpy::PyArrayMethods;
    let (nq, nv) = (state.q.len(), state.v.len());
    let (q, v) = (q.as_slice()?, v.as_slice()?);
    if q.len() != nq || v.len() != nv {
        return Err(PyValueError::new_err(format!(
            "q and v: {} and {} values for {nq} and {nv} coordinates",
            q.len(),
            v.len()
        )));
    }
    state.time = t;
    state.base = pose_from_slice(base.as_slice()?)?;
    state.q.copy_from_slice(q);
    state.v.copy_from_slice(v);
    ctrl.step(state, cmd);
    let out = match out {
        Some(o) => o,
        None => numpy::PyArray1::zeros(py, nq, false),
    };
    {
        let mut w = out.try_readwrite()?;
        let slice = w.as_slice_mut()?;
        if slice.len() != nq {
            return Err(PyValueError::new_err(format!(
                "out: {} values for {nq} joint coordinates",
                slice.len()
            )));
        }
        slice.copy_from_slice(&cmd.tau);
    }
    Ok(out)
}

/// climb's force program for one set of contacts, built once and re-solved at new
/// kinematics (your own controller's inner loop): `update(base, q, w_des)` refreshes its
/// numbers from the configuration and the desired net base wrench (force then moment about
/// the base origin, world axes; 6, 3 or 0 values), `solve()` returns "solved", "infeasible"
/// or "failed", and `forces()`, `torques()`, `objective` read the solution. With the simplex
/// (the default) update and solve allocate nothing.
#[pyclass(unsendable, module = "climb")]
struct ForceProgram {
    program: climb::statics::ForceProgram,
    data: climb::Data,
    gravity: climb::Vec3,
    torques: Vec<f64>,
    model: Box<climb::Model>,
}

#[pymethods]
impl ForceProgram {
    /// The program of `contacts` `{link: hold}` on `holds` (or of a named `stance`'s):
    /// `variant` "torque" (J1 + centering·J2) or "min_max_torque_ratio"; `solver` "simplex"
    /// or "interior-point".
    #[new]
    #[pyo3(signature = (model, holds, stance=None, contacts=None, *, variant="torque",
        centering=0.0, torque_limit=None, solver="simplex"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Model,
        holds: &HoldSet,
        stance: Option<&str>,
        contacts: Option<std::collections::BTreeMap<String, String>>,
        variant: &str,
        centering: f64,
        torque_limit: Option<f64>,
        solver: &str,
    ) -> PyResult<Self> {
        let (m, h) = (&model.inner, &holds.inner);
        let (spec, _) = stance_spec(h, stance, contacts, None, None)?;
        let mut cs = Vec::new();
        for (ee, hold) in &spec.contacts {
            let hid = h.hold(hold).map_err(err)?;
            for e in m.end_effector_points(ee).map_err(err)? {
                cs.push(climb::contact::Contact {
                    end_effector: e,
                    hold: hid,
                });
            }
        }
        let variant = match variant {
            "torque" => climb::statics::Variant::Torque { centering },
            "min_max_torque_ratio" => climb::statics::Variant::MinMaxTorqueRatio,
            v => {
                return Err(PyValueError::new_err(format!(
                    "variant '{v}': give torque or min_max_torque_ratio"
                )))
            }
        };
        let method = match solver {
            "simplex" => climb::statics::Method::Simplex,
            "interior-point" => climb::statics::Method::InteriorPoint,
            o => {
                return Err(PyValueError::new_err(format!(
                    "solver '{o}': give simplex or interior-point"
                )))
            }
        };
        let settings = climb::statics::ProgramSettings {
            torque_limit,
            method,
            ..Default::default()
        };
        let program =
            climb::statics::ForceProgram::new(m, h, &cs, variant, &settings).map_err(err)?;
        let mut data = climb::Data::new(m);
        data.set_contact_normals(cs.iter().map(|c| (c.end_effector, h.get(c.hold).normal)));
        Ok(ForceProgram {
            program,
            data,
            gravity: h.gravity,
            torques: vec![0.0; m.nq()],
            model: Box::new(m.clone()),
        })
    }

    /// Refreshes the program from the configuration (`base`: 7 or 6 numbers; `q`: nq) and
    /// the desired base wrench `w_des` (default 0).
    #[pyo3(signature = (base, q, w_des=None))]
    fn update(
        &mut self,
        base: PyReadonlyArray1<'_, f64>,
        q: PyReadonlyArray1<'_, f64>,
        w_des: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<()> {
        let m = self.model.as_ref();
        let base = pose_from_slice(base.as_slice()?)?;
        let q = q.as_slice()?;
        if q.len() != m.nq() {
            return Err(PyValueError::new_err(format!(
                "q: {} values for {} joint coordinates",
                q.len(),
                m.nq()
            )));
        }
        climb::update_kinematics(m, &mut self.data, &base, q, &self.gravity).map_err(err)?;
        let zero = [0.0; 6];
        let nb = self.program.num_base_rows();
        match w_des {
            Some(w) => self.program.update(&self.data, w.as_slice()?),
            None => self.program.update(&self.data, &zero[..nb]),
        }
        .map_err(err)
    }

    /// Changes only the desired base wrench, the kinematics of the last `update` kept: the
    /// simplex's next solve keeps its factorisation (as an LP solver re-solving after a
    /// change of bounds).
    fn set_desired_wrench(&mut self, w_des: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        self.program
            .set_desired_wrench(w_des.as_slice()?)
            .map_err(err)
    }

    /// Solves (from the last basis with the simplex): "solved", "infeasible" or "failed".
    fn solve(&mut self) -> &'static str {
        let st = self.program.solve();
        if matches!(st, climb::solve::Status::Solved { .. }) {
            self.program.joint_torques(&self.data, &mut self.torques);
        }
        match st {
            climb::solve::Status::Solved { .. } => "solved",
            climb::solve::Status::Infeasible => "infeasible",
            _ => "failed",
        }
    }

    /// The contact forces of the last solution (contacts × 3, world, N).
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let n = self.program.num_contacts();
        Array2::from_shape_fn((n, 3), |(i, k)| self.program.force(i)[k]).into_pyarray(py)
    }

    /// The joint torques of the last solution (nq).
    fn torques<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        Array1::from(self.torques.clone()).into_pyarray(py)
    }

    /// The last solution's objective value.
    #[getter]
    fn objective(&self) -> f64 {
        self.program.objective()
    }
}

/// The joint-angle baseline controller: the stance's joint angles planned along the chassis
/// trajectory by inverse kinematics (at `rate` Hz for `duration` s), tracked by a PD on each
/// joint on top of the torques that hold the initial stance, clipped to the limits.
#[pyclass(unsendable, module = "climb")]
struct JointController {
    ctrl: climb::control::JointController,
    state: climb::control::State,
    cmd: climb::control::Command,
}

#[pymethods]
impl JointController {
    /// As `CfcController`, with the plan's `duration` (s) and `rate` (Hz) and the joints'
    /// `kp` (N·m/rad) and `kd` (N·m·s/rad).
    #[new]
    #[pyo3(signature = (model, holds, stance=None, contacts=None, base=None, q=None, *,
        trajectory=Vec::new(), duration=1.0, rate=200.0, kp=60.0, kd=1.5, friction_margin=0.8,
        torque_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Model,
        holds: &HoldSet,
        stance: Option<&str>,
        contacts: Option<std::collections::BTreeMap<String, String>>,
        base: Option<&Bound<'_, PyAny>>,
        q: Option<&Bound<'_, PyDict>>,
        trajectory: Vec<(f64, [f64; 6])>,
        duration: f64,
        rate: f64,
        kp: f64,
        kd: f64,
        friction_margin: f64,
        torque_limit: Option<f64>,
    ) -> PyResult<Self> {
        let (m, h) = (&model.inner, &holds.inner);
        let (spec, auto) = stance_spec(h, stance, contacts, base, q)?;
        if auto {
            return Err(PyValueError::new_err(
                "base \"auto\" is for check: give the controller the pose check found",
            ));
        }
        let st = climb::Stance::from_spec(m, h, &spec, &Default::default()).map_err(err)?;
        let trajectory = climb::control::Trajectory::Waypoints {
            start: st.base,
            points: trajectory,
        };
        let gains = climb::control::JointGains {
            kp,
            kd,
            friction_margin,
        };
        let ctrl = climb::control::JointController::new(
            m,
            h,
            &st,
            trajectory,
            duration,
            rate,
            gains,
            torque_limit,
        )
        .map_err(err)?;
        Ok(JointController {
            ctrl,
            state: climb::control::State {
                time: 0.0,
                base: st.base,
                q: st.q.clone(),
                v: vec![0.0; m.nv()],
                forces: Vec::new(),
            },
            cmd: climb::control::Command::new(m.nq()),
        })
    }

    /// As `CfcController.step`.
    #[pyo3(signature = (t, base, q, v, out=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        base: PyReadonlyArray1<'py, f64>,
        q: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        out: Option<Bound<'py, numpy::PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        step_into(
            py,
            &mut self.ctrl,
            &mut self.state,
            &mut self.cmd,
            t,
            base,
            q,
            v,
            out,
        )
    }

    /// Whether the last step degraded (a state not acted on).
    #[getter]
    fn degraded(&self) -> bool {
        self.cmd.degraded
    }
}

/// Climb's Cartesian Force Convex controller, stepped on the state of any simulator or
/// robot: a PD loop on the chassis pose along a planned trajectory gives the desired wrench,
/// and a linear program per tick (the warm-started simplex) turns it into joint torques within
/// their limits and inside the holds' friction cones (planned with μ × `friction_margin`).
#[pyclass(unsendable, module = "climb")]
struct CfcController {
    // Declared first: dropped before the model it borrows.
    ctrl: climb::control::CfcController<'static>,
    state: climb::control::State,
    cmd: climb::control::Command,
    start_base: climb::Iso3,
    start_q: Vec<f64>,
    _model: Box<climb::Model>,
}

#[pymethods]
impl CfcController {
    /// The controller of a stance: `stance` (a name of `holds`) or `contacts` `{link: hold}`
    /// with `base` and `q` (as `check`); `trajectory` is `[(t, [dx, dy, dz, droll, dpitch,
    /// dyaw]), …]`, offsets of the chassis pose from the stance's (empty: hold still); gains
    /// as the CLI's scenario files (`kp`, `kd`: 6 numbers each).
    #[new]
    #[pyo3(signature = (model, holds, stance=None, contacts=None, base=None, q=None, *,
        trajectory=Vec::new(), kp=None, kd=None, centering=0.01, friction_margin=0.8,
        least_normal_force=0.0, torque_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        model: &Model,
        holds: &HoldSet,
        stance: Option<&str>,
        contacts: Option<std::collections::BTreeMap<String, String>>,
        base: Option<&Bound<'_, PyAny>>,
        q: Option<&Bound<'_, PyDict>>,
        trajectory: Vec<(f64, [f64; 6])>,
        kp: Option<[f64; 6]>,
        kd: Option<[f64; 6]>,
        centering: f64,
        friction_margin: f64,
        least_normal_force: f64,
        torque_limit: Option<f64>,
    ) -> PyResult<Self> {
        let owned = Box::new(model.inner.clone());
        // SAFETY: the model is boxed (its address never moves) and owned by this object,
        // which drops the controller (declared first) before it; nothing mutates it.
        let m: &'static climb::Model = unsafe { &*(owned.as_ref() as *const climb::Model) };
        let h = &holds.inner;
        let (spec, auto) = stance_spec(h, stance, contacts, base, q)?;
        if auto {
            return Err(PyValueError::new_err(
                "base \"auto\" is for check: give the controller the pose check found",
            ));
        }
        let st = climb::Stance::from_spec(m, h, &spec, &Default::default()).map_err(err)?;
        let defaults = climb::control::CfcGains::default();
        let gains = climb::control::CfcGains {
            kp: kp.unwrap_or(defaults.kp),
            kd: kd.unwrap_or(defaults.kd),
            centering,
            friction_margin,
            least_normal_force,
        };
        let settings = climb::statics::ProgramSettings {
            torque_limit,
            ..Default::default()
        };
        let trajectory = climb::control::Trajectory::Waypoints {
            start: st.base,
            points: trajectory,
        };
        let ctrl =
            climb::control::CfcController::new(m, h, &st.contacts, trajectory, gains, &settings)
                .map_err(err)?;
        Ok(CfcController {
            ctrl,
            state: climb::control::State {
                time: 0.0,
                base: st.base,
                q: st.q.clone(),
                v: vec![0.0; m.nv()],
                forces: Vec::new(),
            },
            cmd: climb::control::Command::new(m.nq()),
            start_base: st.base,
            start_q: st.q,
            _model: owned,
        })
    }

    /// The torques (length nq) for time `t`, the measured `base` pose (7 numbers: position,
    /// quaternion x, y, z, w; or 6: position, roll, pitch, yaw), joint coordinates `q` (nq)
    /// and velocities `v` (nv: base `[v; ω]` in world axes, then joints). Written into `out`
    /// when given (no allocation at all), else into a new array. A state that is not finite
    /// is not acted on: the last torques hold (see `degraded`).
    #[pyo3(signature = (t, base, q, v, out=None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        base: PyReadonlyArray1<'py, f64>,
        q: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        out: Option<Bound<'py, numpy::PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        step_into(
            py,
            &mut self.ctrl,
            &mut self.state,
            &mut self.cmd,
            t,
            base,
            q,
            v,
            out,
        )
    }

    /// Whether the last step degraded (the desired wrench out of reach, solver trouble, or a
    /// state not acted on).
    #[getter]
    fn degraded(&self) -> bool {
        self.cmd.degraded
    }
    /// The torques the last step asked for before clipping to the limits.
    #[getter]
    fn demand<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        Array1::from(self.cmd.demand.clone()).into_pyarray(py)
    }
    /// The contact force the last step planned for contact `i` (world, N).
    fn planned_force<'py>(
        &self,
        py: Python<'py>,
        i: usize,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        if i >= self.ctrl.program().num_contacts() {
            return Err(PyValueError::new_err(format!("contact {i}: out of range")));
        }
        let f = self.ctrl.planned_force(i);
        Ok(Array1::from(vec![f.x, f.y, f.z]).into_pyarray(py))
    }
    /// The stance's joint coordinates (where the controller starts).
    #[getter]
    fn start_q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        Array1::from(self.start_q.clone()).into_pyarray(py)
    }
    /// The stance's base pose: x, y, z, qx, qy, qz, qw.
    #[getter]
    fn start_base<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let t = self.start_base.translation.vector;
        let r = self.start_base.rotation.coords;
        Array1::from(vec![t.x, t.y, t.z, r.x, r.y, r.z, r.w]).into_pyarray(py)
    }
}

/// A climb's plan over the stance graph, as `climb plan --json` (a dict: `found`, the steps
/// with their chassis poses, shifts and limb paths, or the furthest node and what blocked
/// it): from the named `stance` of `holds` (or, `stance` None, `contacts` `{end-effector
/// link: hold id}`; `base` and `q` override the stance's as in `check`, `base="auto"`
/// searched from the holds) to `goal` (`height=H`, `height=H@LINK`, `holds=…`,
/// `stance=NAME`). `out` also writes the plan file `climb sim` runs, naming
/// `robot` and `holds` as given (paths relative to `out`'s folder). `lift`, `descent` and
/// `support_margin` are `climb plan`'s `--lift`, `--descent` and `--support-margin` (m);
/// `branching`, `weight`, `max_time`, `limit_margin`, `singularity_margin` and `off_plane`
/// its `--branching`, `--weight`, `--max-time`, `--limit-margin`, `--singularity-margin` and
/// `--off-plane`. The GIL is released.
#[pyfunction]
#[pyo3(signature = (model, holds, stance, goal, torque_limit=None, torque_margin=0.2, friction_scale=0.8, max_nodes=500, out=None, robot_file=None, holds_file=None, lift=0.02, descent=0.015, support_margin=0.01, branching=4, weight=8.0, max_time=180.0, limit_margin=0.0, singularity_margin=0.0, off_plane=0.05, *, contacts=None, base=None, q=None))]
#[allow(clippy::too_many_arguments)]
fn plan<'py>(
    py: Python<'py>,
    model: &Model,
    holds: &HoldSet,
    stance: Option<&str>,
    goal: &str,
    torque_limit: Option<f64>,
    torque_margin: f64,
    friction_scale: f64,
    max_nodes: usize,
    out: Option<PathBuf>,
    robot_file: Option<String>,
    holds_file: Option<String>,
    lift: f64,
    descent: f64,
    support_margin: f64,
    branching: usize,
    weight: f64,
    max_time: f64,
    limit_margin: f64,
    singularity_margin: f64,
    off_plane: f64,
    contacts: Option<std::collections::BTreeMap<String, String>>,
    base: Option<&Bound<'_, PyAny>>,
    q: Option<&Bound<'_, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (m, h) = (&model.inner, &holds.inner);
    let package_paths = model.package_paths.clone();
    let (spec, auto_base) = stance_spec(h, stance, contacts, base, q)?;
    let run = || -> climb::Result<serde_json::Value> {
        let spec = &spec;
        let geometry = climb::collision::geometry(
            m,
            h,
            &CollisionOptions {
                resources: ResourcePaths::new(package_paths),
                allowed: Vec::new(),
            },
        )?;
        let start = match &geometry {
            // The start's base searched from its holds, as `climb plan --base auto`.
            _ if auto_base => {
                let settings = climb::check::CheckSettings {
                    program: climb::statics::ProgramSettings {
                        torque_limit,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let g = geometry.as_ref().map(|(c, e)| (c, e));
                climb::check::find_base(m, h, spec, &settings, g)?.stance
            }
            Some((cm, env)) => {
                climb::check::collision_free_stance(m, h, spec, &Default::default(), cm, env, 16)?
            }
            None => climb::Stance::from_spec(m, h, spec, &Default::default())?,
        };
        let g = climb::plan::Goal::parse(m, h, goal)?;
        let settings = climb::plan::PlanSettings {
            program: climb::statics::ProgramSettings {
                torque_limit,
                ..Default::default()
            },
            torque_margin,
            friction_scale,
            support_margin,
            singularity_margin,
            off_plane,
            limb_move: climb::plan::LimbMoveSettings {
                lift,
                descent,
                limit_margin,
                ..Default::default()
            },
            max_nodes,
            branching,
            weight,
            max_time,
            ..Default::default()
        };
        let r = climb::plan::plan_climb(
            m,
            h,
            &start,
            &g,
            &settings,
            geometry.as_ref().map(|(c, e)| (c, e)),
        )?;
        Ok(match r {
            Ok(p) => {
                if let Some(out) = &out {
                    let text = climb::plan::plan_yaml(
                        m,
                        h,
                        &p,
                        robot_file.as_deref().unwrap_or(""),
                        holds_file.as_deref().unwrap_or(""),
                        torque_limit,
                        &Default::default(),
                    )?;
                    std::fs::write(out, text).map_err(|source| climb::Error::Io {
                        path: out.clone(),
                        source,
                    })?;
                }
                climb::report::plan_json(m, h, &p)
            }
            Err(n) => climb::report::no_plan_json(m, h, &g.describe(m, h), &n),
        })
    };
    let doc = py.detach(run).map_err(err)?;
    json_to_py(py, &doc)
}

/// Self- and environment collisions of one configuration, as `climb collide --json` (a
/// dict): `base` and `q` (as `kinematics`), or a named `stance` of `holds` (its end effectors
/// excused on their holds' surfaces); `holds` also gives the obstacles. The GIL is released.
#[pyfunction]
#[pyo3(signature = (model, holds=None, stance=None, base=None, q=None, margin=0.0))]
fn collide<'py>(
    py: Python<'py>,
    model: &Model,
    holds: Option<&HoldSet>,
    stance: Option<&str>,
    base: Option<&Bound<'py, PyAny>>,
    q: Option<&Bound<'py, PyAny>>,
    margin: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let m = &model.inner;
    let settings = CollisionSettings {
        margin,
        ..Default::default()
    };
    settings.validate().map_err(err)?;
    let h = holds.map(|h| &h.inner);
    let (spec, base, q) = match (stance, h) {
        (Some(name), Some(h)) => {
            let mut spec = h.stance(name).map_err(err)?.clone();
            if let Some(b) = base {
                spec.base = Some(pose(b)?);
            }
            if let Some(d) = q {
                let d = d.cast::<PyDict>().map_err(|_| {
                    PyValueError::new_err("q: give a dict {joint: value} with a stance")
                })?;
                for (k, v) in d.iter() {
                    let (k, v) = (k.extract::<String>()?, v.extract::<f64>()?);
                    spec.joints.retain(|(n, _)| *n != k);
                    spec.joints.push((k, v));
                }
            }
            (Some(spec), m.default_base_pose, Vec::new())
        }
        (Some(_), None) => return Err(PyValueError::new_err("stance needs holds")),
        (None, _) => (
            None,
            match base {
                Some(b) => pose(b)?,
                None => m.default_base_pose,
            },
            joints(m, q)?,
        ),
    };
    let package_paths = model.package_paths.clone();
    let run = || -> climb::Result<serde_json::Value> {
        let cm = CollisionModel::new(
            m,
            &CollisionOptions {
                resources: ResourcePaths::new(package_paths),
                allowed: Vec::new(),
            },
        )?;
        let env = match h {
            Some(h) => Environment::from_holds(h)?,
            None => Environment::default(),
        };
        let mut cd = climb::collision::CollisionData::new(&cm, &env);
        let stance = match (&spec, h) {
            (Some(spec), Some(h)) => {
                let s = climb::Stance::from_spec(m, h, spec, &Default::default())?;
                cd.exclude_hold_surfaces(
                    m,
                    &cm,
                    &env,
                    &s.contact_points(h),
                    settings.hold_surface_tolerance,
                );
                Some(s)
            }
            _ => None,
        };
        let (b, qq) = match &stance {
            Some(s) => (s.base, s.q.clone()),
            None => (base, q),
        };
        let mut data = climb::Data::new(m);
        climb::forward_kinematics(m, &mut data, &b, &qq)?;
        climb::collision::check_collisions(m, &cm, &env, &data, &settings, &mut cd)?;
        Ok(climb::report::collide_json(&climb::report::CollideQuery {
            model: m,
            collision_model: &cm,
            environment: &env,
            result: &cd,
            margin,
            stance: stance.as_ref(),
        }))
    };
    let doc = py.detach(run).map_err(err)?;
    json_to_py(py, &doc)
}

/// Runs a scenario (a [`Scenario`] or the path of its file, `scenarios/*.yaml`) with climb's
/// simulator and a controller ("cfc" or "joint"; `duration` in seconds instead of the
/// scenario's), the GIL released: the summary
/// of `climb sim --json` under "summary" (and its `slips` under "slips"), and the controller
/// ticks as numpy arrays — `t` (n), `position` and `desired` chassis positions (n × 3, world),
/// `orientation` (n × 4: quaternion x, y, z, w), `q` (n × nq), `error` (n), `tau` and
/// `demand` (n × nq), `forces` (n × contacts × 3, world), `friction_usage` (n × contacts;
/// NaN where a contact is free) — with `joints` and `contacts` naming their columns.
/// A simulation scenario (`scenarios/*.yaml`): loaded and validated once (robot, holds, plan
/// and its inverse kinematics, disturbances), immutable, to run any number of times.
#[pyclass(frozen, module = "climb")]
struct Scenario {
    inner: climb::sim::Scenario,
}

#[pymethods]
impl Scenario {
    /// Loads and validates a scenario file.
    #[new]
    fn new(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let inner = py
            .detach(|| climb::sim::Scenario::from_file(&path))
            .map_err(err)?;
        Ok(Scenario { inner })
    }
    /// Simulated duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// Physics rate (Hz).
    #[getter]
    fn physics_rate(&self) -> f64 {
        self.inner.physics_rate
    }
    /// Controller rate (Hz).
    #[getter]
    fn controller_rate(&self) -> f64 {
        self.inner.controller_rate
    }
    fn __repr__(&self) -> String {
        format!(
            "Scenario('{}', {} s at {} Hz)",
            self.inner.file.display(),
            self.inner.duration,
            self.inner.physics_rate
        )
    }
}

/// A contact a controller may make: end effector, hold id, position, normal, μ.
type TouchableHold = (String, String, [f64; 3], [f64; 3], f64);

/// A scenario's controller stepped on the state of any simulator or robot: `kind` "cfc" (for
/// a climb's scenario, the climb itself: each step unloads, breaks away, swings, touches
/// down by sensed force or, without `forces`, by position, loads; a step that misses its
/// hold stops the climb, the chassis held) or "joint" (the baseline), exactly as `simulate`
/// runs it. `holds` lists the contacts it may make, in the order of their hold ids (for
/// building them in another simulator), from the scenario's true hold set.
#[pyclass(unsendable, module = "climb")]
struct Controller {
    // Declared first: dropped before the scenario it borrows.
    ctrl: Box<dyn climb::control::Controller + 'static>,
    state: climb::control::State,
    cmd: climb::control::Command,
    _scenario: Box<climb::sim::Scenario>,
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (scenario, kind="cfc"))]
    fn new(scenario: &Scenario, kind: &str) -> PyResult<Self> {
        let kind = match kind {
            "cfc" => climb::sim::ControllerKind::Cfc,
            "joint" => climb::sim::ControllerKind::Joint,
            c => {
                return Err(PyValueError::new_err(format!(
                    "controller '{c}': give cfc or joint"
                )))
            }
        };
        let owned = Box::new(scenario.inner.clone());
        // SAFETY: the scenario is boxed (its address never moves) and owned by this object,
        // which drops the controller (declared first) before it; nothing mutates it.
        let sc: &'static climb::sim::Scenario =
            unsafe { &*(owned.as_ref() as *const climb::sim::Scenario) };
        let ctrl = climb::sim::controller(sc, kind).map_err(err)?;
        let m = &sc.model;
        Ok(Controller {
            ctrl,
            state: climb::control::State {
                time: 0.0,
                base: sc.true_stance.base,
                q: sc.true_stance.q.clone(),
                v: vec![0.0; m.nv()],
                forces: Vec::with_capacity(m.end_effectors().len()),
            },
            cmd: climb::control::Command::new(m.nq()),
            _scenario: owned,
        })
    }

    /// The torques (length nq) for time `t` and the measured state (as
    /// `CfcController.step`), with `forces` the sensed force of the holds on each end
    /// effector (end effectors × 3, world, N; in `end_effector_names`' order), or none (a
    /// robot without force sensing: touch-downs by position). Written into `out` when given.
    #[pyo3(signature = (t, base, q, v, forces=None, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        base: PyReadonlyArray1<'py, f64>,
        q: PyReadonlyArray1<'py, f64>,
        v: PyReadonlyArray1<'py, f64>,
        forces: Option<PyReadonlyArray2<'py, f64>>,
        out: Option<Bound<'py, numpy::PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let n = self._scenario.model.end_effectors().len();
        self.state.forces.clear();
        if let Some(f) = forces {
            let a = f.as_array();
            if a.shape() != [n, 3] {
                return Err(PyValueError::new_err(format!(
                    "forces: shape {:?} for {n} end effectors × 3",
                    a.shape()
                )));
            }
            for r in a.rows() {
                let v = climb::math::Vec3::new(r[0], r[1], r[2]);
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(PyValueError::new_err("forces: not finite"));
                }
                self.state.forces.push(v);
            }
        }
        step_into(
            py,
            self.ctrl.as_mut(),
            &mut self.state,
            &mut self.cmd,
            t,
            base,
            q,
            v,
            out,
        )
    }

    /// Whether the run is over (a climb done, or stopped and held to its schedule's end).
    #[getter]
    fn finished(&self) -> bool {
        self.ctrl.finished()
    }
    /// Whether the last step degraded.
    #[getter]
    fn degraded(&self) -> bool {
        self.cmd.degraded
    }
    /// The climb's schedule clock at the last step (s; behind the time when a step took
    /// longer), or None.
    #[getter]
    fn schedule(&self) -> Option<f64> {
        self.cmd.schedule
    }
    /// The torques the last step asked for before clipping to the limits.
    #[getter]
    fn demand<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        Array1::from(self.cmd.demand.clone()).into_pyarray(py)
    }
    /// The end effectors' names (the rows of `forces`).
    #[getter]
    fn end_effector_names(&self) -> Vec<String> {
        let m = &self._scenario.model;
        m.end_effector_ids()
            .map(|e| m.end_effector_name(e).to_string())
            .collect()
    }
    /// The contacts it may make: `[(end effector, hold id, position, normal, μ)]`, the
    /// holds as they truly are (the scenario's displacements applied).
    #[getter]
    fn holds(&self) -> Vec<TouchableHold> {
        let sc = &self._scenario;
        sc.sim_contacts()
            .into_iter()
            .map(|(e, h)| {
                let hold = sc.true_holds.get(h);
                (
                    sc.model.end_effector_name(e).to_string(),
                    hold.id.clone(),
                    hold.position.into(),
                    hold.normal.into(),
                    hold.friction.unwrap_or(0.0),
                )
            })
            .collect()
    }
    /// The start's joint coordinates.
    #[getter]
    fn start_q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        Array1::from(self._scenario.true_stance.q.clone()).into_pyarray(py)
    }
    /// The start's base pose: x, y, z, qx, qy, qz, qw.
    #[getter]
    fn start_base<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let b = self._scenario.true_stance.base;
        let (t, r) = (b.translation.vector, b.rotation.coords);
        Array1::from(vec![t.x, t.y, t.z, r.x, r.y, r.z, r.w]).into_pyarray(py)
    }
}

/// A scenario argument: a loaded [`Scenario`] or the path of its file.
#[derive(FromPyObject)]
enum ScenarioArg<'py> {
    Loaded(Bound<'py, Scenario>),
    Path(PathBuf),
}

#[pyfunction]
#[pyo3(signature = (scenario, controller="cfc", duration=None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: ScenarioArg<'py>,
    controller: &str,
    duration: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = match controller {
        "cfc" => climb::sim::ControllerKind::Cfc,
        "joint" => climb::sim::ControllerKind::Joint,
        c => {
            return Err(PyValueError::new_err(format!(
                "controller '{c}': give cfc or joint"
            )))
        }
    };
    let (loaded, path) = match &scenario {
        ScenarioArg::Loaded(s) => (Some(&s.get().inner), None),
        ScenarioArg::Path(p) => (None, Some(p.clone())),
    };
    let run = || -> climb::Result<climb::sim::SimResult> {
        let file;
        let sc = match (loaded, path) {
            (Some(s), _) => s,
            (None, Some(p)) => {
                file = climb::sim::Scenario::from_file(p)?;
                &file
            }
            (None, None) => unreachable!("a scenario or a path"),
        };
        match duration {
            Some(d) => climb::sim::simulate_named(&sc.clone().with_duration(d)?, kind, &mut |_| {}),
            None => climb::sim::simulate_named(sc, kind, &mut |_| {}),
        }
    };
    let r = py.detach(run).map_err(err)?;
    let out = PyDict::new(py);
    out.set_item(
        "summary",
        json_to_py(py, &climb::report::sim_json(std::slice::from_ref(&r)))?,
    )?;
    let n = r.ticks.len();
    let (nq, nc) = (r.joints.len(), r.contacts.len());
    out.set_item(
        "t",
        Array1::from_iter(r.ticks.iter().map(|k| k.time)).into_pyarray(py),
    )?;
    let v3 = |f: &dyn Fn(&climb::sim::Tick) -> climb::Vec3| {
        Array2::from_shape_fn((n, 3), |(i, k)| f(&r.ticks[i])[k])
    };
    let cols = |f: &dyn Fn(&climb::sim::Tick) -> &Vec<f64>, m: usize| {
        Array2::from_shape_fn((n, m), |(i, j)| {
            f(&r.ticks[i]).get(j).copied().unwrap_or(f64::NAN)
        })
    };
    out.set_item("position", v3(&|k| k.position).into_pyarray(py))?;
    out.set_item(
        "orientation",
        Array2::from_shape_fn((n, 4), |(i, k)| r.ticks[i].orientation[k]).into_pyarray(py),
    )?;
    out.set_item("q", cols(&|k| &k.q, nq).into_pyarray(py))?;
    out.set_item(
        "forces",
        Array3::from_shape_fn((n, nc, 3), |(i, c, k)| {
            r.ticks[i].forces.get(c).map_or(f64::NAN, |f| f[k])
        })
        .into_pyarray(py),
    )?;
    out.set_item(
        "slips",
        json_to_py(
            py,
            &climb::report::sim_json(std::slice::from_ref(&r))["slips"],
        )?,
    )?;
    out.set_item("desired", v3(&|k| k.desired).into_pyarray(py))?;
    out.set_item(
        "error",
        Array1::from_iter(r.ticks.iter().map(|k| k.error)).into_pyarray(py),
    )?;
    out.set_item("tau", cols(&|k| &k.tau, nq).into_pyarray(py))?;
    out.set_item("demand", cols(&|k| &k.demand, nq).into_pyarray(py))?;
    out.set_item(
        "friction_usage",
        cols(&|k| &k.friction_usage, nc).into_pyarray(py),
    )?;
    out.set_item("joints", r.joints.clone())?;
    out.set_item(
        "contacts",
        r.contacts
            .iter()
            .map(|(l, h)| (l.clone(), h.clone()))
            .collect::<Vec<_>>(),
    )?;
    Ok(out)
}

/// The `climb._climb` extension module.
#[pymodule]
fn _climb(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ClimbError", py.get_type::<ClimbError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("YamlError", py.get_type::<YamlError>())?;
    m.add("UnreachableError", py.get_type::<UnreachableError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add_class::<Model>()?;
    m.add_class::<HoldSet>()?;
    m.add_class::<CheckResult>()?;
    m.add_class::<CfcController>()?;
    m.add_class::<JointController>()?;
    m.add_class::<Controller>()?;
    m.add_class::<ForceProgram>()?;
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(collide, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(trials, m)?)?;
    Ok(())
}
