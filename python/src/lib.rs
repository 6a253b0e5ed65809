//! `tisim._tisim`, the native module of the Python package `tisim` (`python/tisim/`): the
//! mesh, geodesic and evaluation crates on numpy arrays, and the runner's methods (GMDS, the
//! joint distance, ICP, shape-DNA, D2) through `tisim::api`, so a pair gives the numbers it
//! gives in `tisim run`.
//!
//! Conventions, the same in every function:
//! - Vertices are `(n, 3)` and faces `(m, 3)` arrays of any memory order or stride; vertices are
//!   converted to float64 where they are another real type, faces must be integers.
//! - Method keywords are the keys of a config's `[[methods]]` entry, with its defaults; a wrong
//!   key or value raises `ValueError` naming it. A method that fails on a shape raises
//!   `tisim.MethodError`, a mesh that cannot be read or built `tisim.MeshError` (both
//!   `tisim.Error`), with the library's message.
//! - Every computation runs with the GIL released.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::anyhow;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyException, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use tisim::api;

pyo3::create_exception!(
    tisim,
    Error,
    PyException,
    "An error of tisim's libraries or runner (the base of MeshError and MethodError)."
);
pyo3::create_exception!(
    tisim,
    MeshError,
    Error,
    "A mesh that cannot be read or built: the file and line, or the face, and the problem."
);
pyo3::create_exception!(
    tisim,
    MethodError,
    Error,
    "A method that failed on a shape or pair, with the runner's message."
);

fn method_error(e: anyhow::Error) -> PyErr {
    MethodError::new_err(format!("{e:#}"))
}

/// A mesh error as `tisim.MeshError`: the mesh layer's message, which names the file, line and
/// cause itself (so no chain of causes is added, which would repeat them).
fn mesh_error(e: impl std::fmt::Display) -> PyErr {
    MeshError::new_err(e.to_string())
}

fn value_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(format!("{e:#}"))
}

// ---- arrays ------------------------------------------------------------------------------

/// A float64 vector, an int64 vector, a float64 matrix and an int64 matrix, as returned.
type Floats<'py> = Bound<'py, PyArray1<f64>>;
type Ints<'py> = Bound<'py, PyArray1<i64>>;
type FloatMatrix<'py> = Bound<'py, PyArray2<f64>>;
type IntMatrix<'py> = Bound<'py, PyArray2<i64>>;

/// `obj` as an `(n, 3)` float64 array (a view where it is one already), named `what`.
fn vertices_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<[f64; 3]>> {
    let np = obj.py().import("numpy")?;
    let kwargs = PyDict::new(obj.py());
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let array = np
        .call_method("asarray", (obj,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let array = array
        .cast::<PyArray2<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: expected an (n, 3) array")))?;
    let view = array.readonly();
    let view = view.as_array();
    if view.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an (n, 3) array, got shape {:?}",
            view.shape()
        )));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect())
}

/// `obj` as `(m, 3)` vertex indices: integers of any width, each from 0 to `u32::MAX`.
fn faces_arg(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    let np = obj.py().import("numpy")?;
    let array = np.call_method1("asarray", (obj,))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind != "i" && kind != "u" {
        return Err(PyTypeError::new_err(format!(
            "faces: expected integer vertex indices, got dtype {}",
            array.getattr("dtype")?.str()?
        )));
    }
    let kwargs = PyDict::new(obj.py());
    kwargs.set_item("dtype", np.getattr("int64")?)?;
    let array = np.call_method("asarray", (array,), Some(&kwargs))?;
    let array = array
        .cast::<PyArray2<i64>>()
        .map_err(|_| PyValueError::new_err("faces: expected an (m, 3) array"))?;
    let view = array.readonly();
    let view = view.as_array();
    if view.ncols() != 3 {
        return Err(PyValueError::new_err(format!(
            "faces: expected an (m, 3) array of triangles, got shape {:?}",
            view.shape()
        )));
    }
    view.rows()
        .into_iter()
        .enumerate()
        .map(|(f, r)| {
            let mut t = [0u32; 3];
            for k in 0..3 {
                t[k] = u32::try_from(r[k]).map_err(|_| {
                    PyValueError::new_err(format!("faces: row {f} has vertex index {}", r[k]))
                })?;
            }
            Ok(t)
        })
        .collect()
}

/// A mesh from arrays as they are (no repair: indices keep their meaning).
fn mesh_arg(vertices: &Bound<'_, PyAny>, faces: &Bound<'_, PyAny>) -> PyResult<mesh::Mesh> {
    mesh::Mesh::new(vertices_arg(vertices, "vertices")?, faces_arg(faces)?).map_err(mesh_error)
}

fn points_array<'py>(py: Python<'py>, points: &[[f64; 3]]) -> Bound<'py, PyArray2<f64>> {
    ndarray::Array2::from_shape_fn((points.len(), 3), |(i, k)| points[i][k]).into_pyarray(py)
}

fn triangles_array<'py>(py: Python<'py>, triangles: &[[u32; 3]]) -> Bound<'py, PyArray2<i64>> {
    ndarray::Array2::from_shape_fn((triangles.len(), 3), |(i, k)| i64::from(triangles[i][k]))
        .into_pyarray(py)
}

fn indices_array<'py>(py: Python<'py>, indices: &[usize]) -> Bound<'py, PyArray1<i64>> {
    indices
        .iter()
        .map(|&i| i as i64)
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// A square float64 matrix, named `what`.
fn matrix_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<ndarray::Array2<f64>> {
    let np = obj.py().import("numpy")?;
    let kwargs = PyDict::new(obj.py());
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let array = np.call_method("asarray", (obj,), Some(&kwargs))?;
    let array = array
        .cast::<PyArray2<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: expected an (n, n) array")))?;
    if array.shape()[0] != array.shape()[1] {
        return Err(PyValueError::new_err(format!(
            "{what}: expected a square matrix, got shape {:?}",
            array.shape()
        )));
    }
    Ok(array.readonly().as_array().to_owned())
}

// ---- keys --------------------------------------------------------------------------------

/// A Python value as a TOML value; `key` names it in errors.
fn toml_value(key: &str, value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(value.extract()?));
    }
    if value.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(value.extract().map_err(|_| {
            PyValueError::new_err(format!("{key}: {value} does not fit a 64-bit integer"))
        })?));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(value.extract()?));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(value.extract()?));
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(Some(dict))?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .map(|item| toml_value(key, &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // numpy scalars and arrays: as the Python value they stand for.
    if value.hasattr("tolist")? {
        return toml_value(key, &value.call_method0("tolist")?);
    }
    Err(PyValueError::new_err(format!(
        "{key}: a {} is not a value a key can take (bool, int, float, str or a list of them)",
        value.get_type().name()?
    )))
}

/// Keyword arguments as the keys of a config table; `None` means the key's default.
fn toml_table(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    if let Some(kwargs) = kwargs {
        for (key, value) in kwargs.iter() {
            let key: String = key.extract()?;
            if value.is_none() {
                continue;
            }
            let value = toml_value(&key, &value)?;
            table.insert(key, value);
        }
    }
    Ok(table)
}

/// The Python value of a TOML value.
fn py_value<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|v| py_value(py, v))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        toml::Value::Table(table) => py_dict(py, table)?.into_any(),
    })
}

fn py_dict<'py>(py: Python<'py>, table: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (k, v) in table {
        dict.set_item(k, py_value(py, v)?)?;
    }
    Ok(dict)
}

fn entry(kind: &str, keys: toml::Table) -> api::MethodEntry {
    api::MethodEntry {
        kind: kind.to_string(),
        name: None,
        keys,
    }
}

// ---- shapes and sessions -----------------------------------------------------------------

/// A shape as the runner holds it: repaired (duplicate vertices merged, degenerate faces
/// dropped), decimated and scaled as a config's `[preprocess]` table says (`scale`: "none",
/// "unit-area" or "unit-diagonal"; `components`: "keep-all" or "keep-largest"; `decimate`: a
/// vertex count to decimate to by quadric error metrics, before scaling; the defaults are the
/// config's).
///
/// `Shape(vertices, faces, name=None, scale=None, components=None, decimate=None)`;
/// `Shape.read(path, ...)`.
#[pyclass(name = "Shape", module = "tisim", frozen)]
struct PyShape {
    inner: Arc<api::Shape>,
}

fn preprocess_keys(
    scale: Option<String>,
    components: Option<String>,
    decimate: Option<u32>,
) -> PyResult<toml::Table> {
    let mut keys = toml::Table::new();
    if let Some(decimate) = decimate {
        keys.insert("decimate".into(), toml::Value::Integer(decimate.into()));
    }
    if let Some(scale) = scale {
        keys.insert("scale".into(), toml::Value::String(scale));
    }
    if let Some(components) = components {
        keys.insert("components".into(), toml::Value::String(components));
    }
    api::check_preprocess(&keys).map_err(value_error)?;
    Ok(keys)
}

#[pymethods]
impl PyShape {
    #[new]
    #[pyo3(signature = (vertices, faces, name=None, scale=None, components=None, decimate=None))]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        name: Option<String>,
        scale: Option<String>,
        components: Option<String>,
        decimate: Option<u32>,
    ) -> PyResult<Self> {
        let keys = preprocess_keys(scale, components, decimate)?;
        let positions = vertices_arg(vertices, "vertices")?;
        let triangles = faces_arg(faces)?;
        let name = name.unwrap_or_else(|| "shape".to_string());
        let shape = py
            .detach(|| api::Shape::new(&name, positions, &triangles, &keys))
            .map_err(mesh_error)?;
        Ok(Self {
            inner: Arc::new(shape),
        })
    }

    /// A shape read from an OFF, OBJ or PLY file (named by the file's stem), repaired,
    /// decimated and scaled as for `Shape(...)`.
    #[staticmethod]
    #[pyo3(signature = (path, scale=None, components=None, decimate=None))]
    fn read(
        py: Python<'_>,
        path: PathBuf,
        scale: Option<String>,
        components: Option<String>,
        decimate: Option<u32>,
    ) -> PyResult<Self> {
        let keys = preprocess_keys(scale, components, decimate)?;
        let shape = py
            .detach(|| api::Shape::read(&path, &keys))
            .map_err(mesh_error)?;
        Ok(Self {
            inner: Arc::new(shape),
        })
    }

    /// The name (in error messages).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The preprocessed vertex positions, `(n, 3)` float64 (a copy).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_array(py, self.inner.mesh().positions())
    }

    /// The preprocessed triangles, `(m, 3)` int64 (a copy).
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        triangles_array(py, self.inner.mesh().triangles())
    }

    /// Connected components of the preprocessed mesh (GMDS and the joint distance need one).
    #[getter]
    fn n_components(&self) -> usize {
        self.inner.n_components()
    }

    /// The factor the scaling applied (1 with `scale = "none"`).
    #[getter]
    fn scale_factor(&self) -> f64 {
        self.inner.scale_factor()
    }

    /// The repairs made, as text.
    #[getter]
    fn repairs(&self) -> &str {
        self.inner.repairs()
    }

    fn __repr__(&self) -> String {
        let m = self.inner.mesh();
        format!(
            "Shape(name={:?}, vertices={}, faces={}, components={})",
            self.inner.name(),
            m.n_vertices(),
            m.n_triangles(),
            self.inner.n_components()
        )
    }
}

/// A shape argument: a `Shape`, or a `(vertices, faces)` pair (built with the defaults).
fn shape_arg(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Arc<api::Shape>> {
    if let Ok(shape) = obj.cast::<PyShape>() {
        return Ok(shape.get().inner.clone());
    }
    if let Ok(pair) = obj.cast::<PyTuple>()
        && pair.len() == 2
    {
        let positions = vertices_arg(&pair.get_item(0)?, &format!("{what} vertices"))?;
        let triangles = faces_arg(&pair.get_item(1)?)?;
        let shape = obj
            .py()
            .detach(|| api::Shape::new(what, positions, &triangles, &toml::Table::new()))
            .map_err(mesh_error)?;
        return Ok(Arc::new(shape));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: expected a tisim.Shape or a (vertices, faces) tuple"
    )))
}

/// Where methods keep what they compute. `Session()` keeps shapes' descriptions (sample
/// meshes, distance matrices, spectra) and pairs' records in memory, so comparing a shape
/// against many others prepares it once; `Session(cache="results/cache")` keeps them in that
/// folder, shared with `tisim run --results results`. `seed` is a config's `seed` (shape-DNA's
/// eigensolver start, D2's samples). Safe to share between threads.
#[pyclass(name = "Session", module = "tisim", frozen)]
struct PySession {
    inner: api::Session,
}

#[pymethods]
impl PySession {
    #[new]
    #[pyo3(signature = (cache=None, seed=1))]
    fn new(cache: Option<PathBuf>, seed: u64) -> Self {
        Self {
            inner: match cache {
                Some(folder) => api::Session::on_disk(folder, seed),
                None => api::Session::in_memory(seed),
            },
        }
    }

    /// A session holding what this one holds now: in memory a copy that goes its own way
    /// from here (the shapes prepared so far, without recomputing them); on disk the same
    /// folder.
    fn copy(&self) -> Self {
        Self {
            inner: self.inner.snapshot(),
        }
    }

    /// Describes `shape` for the method `kind` with `keys` (and for a joint method, for the
    /// methods its `init` names, with `icp=` and `gmds=` keys) so that later calls in this
    /// session read it back.
    #[pyo3(signature = (shape, kind, icp=None, gmds=None, **keys))]
    fn prepare(
        &self,
        py: Python<'_>,
        shape: &Bound<'_, PyAny>,
        kind: &str,
        icp: Option<&Bound<'_, PyDict>>,
        gmds: Option<&Bound<'_, PyDict>>,
        keys: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let shape = shape_arg(shape, "shape")?;
        let entries = entries(kind, keys, icp, gmds)?;
        self.inner.check(&entries).map_err(value_error)?;
        py.detach(|| self.inner.prepare(&entries, &shape))
            .map_err(method_error)
    }
}

/// The session to use: the given one, or a fresh one for this call.
fn session_of(session: Option<&Bound<'_, PySession>>) -> SessionRef {
    match session {
        Some(s) => SessionRef::Given(s.clone().unbind()),
        None => SessionRef::Own(api::Session::in_memory(1)),
    }
}

enum SessionRef {
    Given(Py<PySession>),
    Own(api::Session),
}

impl SessionRef {
    fn get(&self) -> &api::Session {
        match self {
            SessionRef::Given(s) => &s.get().inner,
            SessionRef::Own(s) => s,
        }
    }
}

/// The method `kind` with `keys`, then the methods a joint method's `init` names: "icp" and
/// "gmds", with the keys of `icp` and `gmds`.
fn entries(
    kind: &str,
    keys: Option<&Bound<'_, PyDict>>,
    icp: Option<&Bound<'_, PyDict>>,
    gmds: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<api::MethodEntry>> {
    let keys = toml_table(keys)?;
    let mut list = vec![entry(kind, keys.clone())];
    if kind != "joint" {
        if icp.is_some() || gmds.is_some() {
            return Err(PyValueError::new_err(format!(
                "icp= and gmds= give the keys of a joint method's starts, not of kind \"{kind}\""
            )));
        }
        return Ok(list);
    }
    let init: Vec<String> = match keys.get("init") {
        Some(toml::Value::Array(items)) => items
            .iter()
            .map(|v| v.as_str().map(String::from))
            .collect::<Option<_>>()
            .ok_or_else(|| PyValueError::new_err("init: a list of names"))?,
        Some(_) => {
            return Err(PyValueError::new_err(
                "init: a list of names, such as [\"icp\"]",
            ));
        }
        None => Vec::new(),
    };
    for name in init.iter().filter(|n| n.as_str() != "identity") {
        let start_keys = match name.as_str() {
            "icp" => icp,
            "gmds" => gmds,
            other => {
                return Err(PyValueError::new_err(format!(
                    "init: \"{other}\" is not a start tisim knows here (\"identity\", \"icp\" or \"gmds\")"
                )));
            }
        };
        list.push(entry(name, toml_table(start_keys)?));
    }
    Ok(list)
}

/// A pair call's arguments, checked: the two shapes, the session, and the method with the
/// methods it needs (a bad key raises ValueError here, before any work).
struct PairCall {
    probe: Arc<api::Shape>,
    model: Arc<api::Shape>,
    session: SessionRef,
    entries: Vec<api::MethodEntry>,
}

impl PairCall {
    fn new(
        kind: &str,
        (probe, model): (&Bound<'_, PyAny>, &Bound<'_, PyAny>),
        session: Option<&Bound<'_, PySession>>,
        keys: Option<&Bound<'_, PyDict>>,
        starts: (Option<&Bound<'_, PyDict>>, Option<&Bound<'_, PyDict>>),
    ) -> PyResult<Self> {
        let call = Self {
            probe: shape_arg(probe, "probe")?,
            model: shape_arg(model, "model")?,
            session: session_of(session),
            entries: entries(kind, keys, starts.0, starts.1)?,
        };
        call.session().check(&call.entries).map_err(value_error)?;
        Ok(call)
    }

    fn session(&self) -> &api::Session {
        self.session.get()
    }

    /// The pair's record, computed without the GIL.
    fn record(&self, py: Python<'_>) -> PyResult<api::PairRecord> {
        py.detach(|| {
            self.session()
                .compare(&self.entries, &self.probe, &self.model)
        })
        .map_err(method_error)
    }
}

// ---- mesh-level functions ----------------------------------------------------------------

/// Reads an OFF, OBJ or PLY file with the runner's repairs (duplicate vertices merged,
/// degenerate and repeated faces dropped): `(vertices, faces)` as `(n, 3)` float64 and
/// `(m, 3)` int64 arrays.
#[pyfunction]
fn read_mesh<'py>(py: Python<'py>, path: PathBuf) -> PyResult<(FloatMatrix<'py>, IntMatrix<'py>)> {
    let (m, _) = py
        .detach(|| mesh::read_mesh(&path, &mesh::RepairOptions::default()))
        .map_err(mesh_error)?;
    Ok((
        points_array(py, m.positions()),
        triangles_array(py, m.triangles()),
    ))
}

fn geodesic_arg(name: &str) -> PyResult<geodesic::GeodesicMethod> {
    geodesic::GeodesicMethod::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = geodesic::GeodesicMethod::ALL
            .iter()
            .map(|m| m.name())
            .collect();
        PyValueError::new_err(format!(
            "geodesic = \"{name}\": expected one of {}",
            names.join(", ")
        ))
    })
}

/// Geodesic distances on the mesh `(vertices, faces)` from each of `sources` (vertex indices):
/// a `(len(sources), n)` array, one row per source (`inf` where a vertex is unreachable).
/// `geodesic`: "fast-marching" (default), "kimmel-sethian" or "dijkstra" (along edges).
#[pyfunction]
#[pyo3(signature = (vertices, faces, sources, geodesic="fast-marching"))]
fn geodesic_distances<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    sources: Vec<i64>,
    geodesic: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let method = geodesic_arg(geodesic)?;
    let m = mesh_arg(vertices, faces)?;
    let n = m.n_vertices();
    let sources = sources
        .iter()
        .map(|&s| {
            usize::try_from(s).ok().filter(|&s| s < n).ok_or_else(|| {
                PyValueError::new_err(format!("sources: {s} is not a vertex (the mesh has {n})"))
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let rows = py.detach(|| {
        use rayon::prelude::*;
        let solver = method.solver(&m);
        sources
            .par_iter()
            .map(|&s| solver.distances(&[s], &geodesic::Stop::NEVER))
            .collect::<Vec<_>>()
    });
    Ok(ndarray::Array2::from_shape_fn((rows.len(), n), |(i, j)| rows[i][j]).into_pyarray(py))
}

fn sampling_params(n_samples: i64, geodesic: &str) -> PyResult<geodesic::FarthestPointParams> {
    let n_samples = usize::try_from(n_samples)
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| PyValueError::new_err(format!("n_samples = {n_samples}: at least 1")))?;
    Ok(geodesic::FarthestPointParams {
        n_samples,
        geodesic: geodesic_arg(geodesic)?,
        ..geodesic::FarthestPointParams::default()
    })
}

/// The first `n_samples` farthest-point samples of the mesh (vertex indices, in sampling
/// order, starting at vertex 0), as every method samples: on the component of vertex 0, and
/// at most every vertex of it.
#[pyfunction]
#[pyo3(signature = (vertices, faces, n_samples, geodesic="fast-marching"))]
fn farthest_point_samples<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    n_samples: i64,
    geodesic: &str,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let params = sampling_params(n_samples, geodesic)?;
    let m = mesh_arg(vertices, faces)?;
    let samples = py.detach(|| params.sample(&m));
    Ok(indices_array(py, &samples.indices))
}

/// The paper's sample mesh of `n_samples` farthest-point samples: `(samples, faces, D)`, the
/// samples' vertex indices, the sample mesh's triangles over them, and their `(n, n)` geodesic
/// distances, as GMDS and the joint distance build them: on the full surface
/// (`distances_on="surface"`) or on the sample mesh itself (`"sample-mesh"`, the paper's).
#[pyfunction]
#[pyo3(signature = (vertices, faces, n_samples, geodesic="fast-marching", distances_on="surface"))]
fn sample_mesh<'py>(
    py: Python<'py>,
    vertices: &Bound<'py, PyAny>,
    faces: &Bound<'py, PyAny>,
    n_samples: i64,
    geodesic: &str,
    distances_on: &str,
) -> PyResult<(Ints<'py>, IntMatrix<'py>, FloatMatrix<'py>)> {
    let params = sampling_params(n_samples, geodesic)?;
    let on = match distances_on {
        "surface" => api::DistancesOn::Surface,
        "sample-mesh" => api::DistancesOn::SampleMesh,
        other => {
            return Err(PyValueError::new_err(format!(
                "distances_on = \"{other}\": expected surface or sample-mesh"
            )));
        }
    };
    let m = mesh_arg(vertices, faces)?;
    let surface = py
        .detach(|| api::sampled_surface(&m, &params, on))
        .map_err(|e| PyValueError::new_err(format!("{e:#}")))?;
    Ok((
        indices_array(py, &surface.samples),
        triangles_array(py, &surface.triangles),
        surface.distances.into_pyarray(py),
    ))
}

// ---- methods -----------------------------------------------------------------------------

fn dict<'py>(py: Python<'py>, items: &[(&str, Bound<'py, PyAny>)]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v)?;
    }
    Ok(d)
}

fn any<'py, T: IntoPyObject<'py>>(py: Python<'py>, value: T) -> PyResult<Bound<'py, PyAny>> {
    value.into_bound_py_any(py)
}

/// ICP between two shapes (`tisim.Shape`s or `(vertices, faces)` pairs) with the keys of a
/// `kind = "icp"` entry: a dict with `value` (the configured distance), `rotation` (3 × 3) and
/// `translation` of the motion taking the probe onto the model, `rms`, `hausdorff`,
/// `trimmed_rms`, `converged` and `iterations`.
#[pyfunction]
#[pyo3(signature = (probe, model, session=None, **keys))]
fn icp<'py>(
    py: Python<'py>,
    probe: &Bound<'py, PyAny>,
    model: &Bound<'py, PyAny>,
    session: Option<&Bound<'py, PySession>>,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let call = PairCall::new("icp", (probe, model), session, keys, (None, None))?;
    let api::PairRecord::Icp(r) = call.record(py)? else {
        return Err(method_error(anyhow!("icp kept another record")));
    };
    let rotation = ndarray::Array2::from_shape_fn((3, 3), |(i, k)| r.motion.rotation[i][k]);
    dict(
        py,
        &[
            ("value", any(py, r.value)?),
            ("rotation", rotation.into_pyarray(py).into_any()),
            (
                "translation",
                r.motion.translation.to_vec().into_pyarray(py).into_any(),
            ),
            ("rms", any(py, r.distances.rms)?),
            ("hausdorff", any(py, r.distances.hausdorff)?),
            ("trimmed_rms", any(py, r.distances.trimmed_rms)?),
            ("converged", any(py, r.converged)?),
            ("iterations", any(py, r.iterations)?),
        ],
    )
}

/// The D2 distance between two shapes with the keys of a `kind = "d2"` entry.
#[pyfunction]
#[pyo3(signature = (probe, model, session=None, **keys))]
fn d2(
    py: Python<'_>,
    probe: &Bound<'_, PyAny>,
    model: &Bound<'_, PyAny>,
    session: Option<&Bound<'_, PySession>>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    scalar_distance(py, "d2", probe, model, session, keys)
}

/// The shape-DNA distance between two shapes with the keys of a `kind = "shape-dna"` entry.
#[pyfunction]
#[pyo3(signature = (probe, model, session=None, **keys))]
fn shape_dna_distance(
    py: Python<'_>,
    probe: &Bound<'_, PyAny>,
    model: &Bound<'_, PyAny>,
    session: Option<&Bound<'_, PySession>>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    scalar_distance(py, "shape-dna", probe, model, session, keys)
}

fn scalar_distance(
    py: Python<'_>,
    kind: &str,
    probe: &Bound<'_, PyAny>,
    model: &Bound<'_, PyAny>,
    session: Option<&Bound<'_, PySession>>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let call = PairCall::new(kind, (probe, model), session, keys, (None, None))?;
    match call.record(py)? {
        api::PairRecord::Scalar(v) => Ok(v),
        _ => Err(method_error(anyhow!("{kind} kept another record"))),
    }
}

/// A shape's shape-DNA (the first `n_eigenvalues` nonzero Laplace–Beltrami eigenvalues, as the
/// `kind = "shape-dna"` keys ask), as a float64 array: `shape_dna(shape)` for a `tisim.Shape`
/// or a `(vertices, faces)` tuple, or `shape_dna(vertices, faces)`.
#[pyfunction]
#[pyo3(signature = (shape, faces=None, session=None, **keys))]
fn shape_dna<'py>(
    py: Python<'py>,
    shape: &Bound<'py, PyAny>,
    faces: Option<&Bound<'py, PyAny>>,
    session: Option<&Bound<'py, PySession>>,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let shape = match faces {
        Some(faces) => shape_arg(&PyTuple::new(py, [shape, faces])?.into_any(), "shape")?,
        None => shape_arg(shape, "shape")?,
    };
    let session = session_of(session);
    let entries = entries("shape-dna", keys, None, None)?;
    let s = session.get();
    s.check(&entries).map_err(value_error)?;
    let description = py
        .detach(|| s.describe(&entries[0], &shape))
        .map_err(method_error)?;
    let dna = description
        .downcast_ref::<descriptors::ShapeDna>()
        .ok_or_else(|| method_error(anyhow!("shape-dna described the shape as another type")))?;
    Ok(dna.values.clone().into_pyarray(py))
}

fn embedding_dict<'py>(
    py: Python<'py>,
    e: &::gmds::Embedding,
    points: &[[f64; 3]],
) -> PyResult<Bound<'py, PyDict>> {
    let triangles: Vec<i64> = e.points.iter().map(|p| i64::from(p.triangle)).collect();
    let barycentric =
        ndarray::Array2::from_shape_fn((e.points.len(), 3), |(i, k)| e.points[i].barycentric[k]);
    dict(
        py,
        &[
            ("triangles", triangles.into_pyarray(py).into_any()),
            ("barycentric", barycentric.into_pyarray(py).into_any()),
            ("points", points_array(py, points).into_any()),
            ("stress", any(py, e.stress)?),
            ("distortion", any(py, e.distortion)?),
            ("iterations", any(py, e.iterations)?),
            ("converged", any(py, e.converged)?),
            ("start", any(py, e.start)?),
        ],
    )
}

/// The Gromov–Hausdorff distance by GMDS between two shapes, with the keys of a
/// `kind = "gmds"` entry: a dict with `distance` (½ max of the three distortions), `cross`
/// (dis(φ, ψ), or None), and `forward` (the probe's points embedded in the model's sample
/// mesh) and `backward` (the model's in the probe's), each with `triangles` and
/// `barycentric` (in that sample mesh), `points` (their positions), `stress`, `distortion`,
/// `iterations`, `converged` and `start`.
#[pyfunction(name = "gmds")]
#[pyo3(signature = (probe, model, session=None, **keys))]
fn gmds_distance<'py>(
    py: Python<'py>,
    probe: &Bound<'py, PyAny>,
    model: &Bound<'py, PyAny>,
    session: Option<&Bound<'py, PySession>>,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let call = PairCall::new("gmds", (probe, model), session, keys, (None, None))?;
    let api::PairRecord::Gmds(r) = call.record(py)? else {
        return Err(method_error(anyhow!("gmds kept another record")));
    };
    let (s, entry) = (call.session(), &call.entries[0]);
    let (forward, backward) = py
        .detach(|| -> anyhow::Result<_> {
            Ok((
                s.embedded_points(entry, &call.model, &r.forward)?,
                s.embedded_points(entry, &call.probe, &r.backward)?,
            ))
        })
        .map_err(method_error)?;
    dict(
        py,
        &[
            ("distance", any(py, r.value)?),
            ("cross", any(py, r.cross)?),
            (
                "forward",
                embedding_dict(py, &r.forward, &forward)?.into_any(),
            ),
            (
                "backward",
                embedding_dict(py, &r.backward, &backward)?.into_any(),
            ),
        ],
    )
}

/// The joint distance's Pareto frontier of (probe, model), with the keys of a `kind = "joint"`
/// entry (`lambdas`, `init`, `n_probe`, ...); the starts `init` names are "identity", "icp"
/// and "gmds", whose keys `icp=` and `gmds=` give. A dict with `lambda`, `d_int` and `d_ext`
/// (each a float64 array, one value per λ, the terms divided by `scale`, the probe's squared
/// diameter), `z` (the deformed probe at each λ, `(len(lambda), n_probe, 3)`), `start`,
/// `converged`, `outer_iterations`, `probe_triangles` (over z's points), `model_points`,
/// `model_triangles`, `value` (the configured scalar distance, divided as `normalize` says:
/// by default by the probe's and the model's diameters, as a run's distance matrix) and
/// `scalarizations` (every scalarisation of the frontier above, in the probe's units: the
/// λ-norm at `scalar_lambda` and fixed-intrinsic at `epsilon`).
#[pyfunction]
#[pyo3(signature = (probe, model, session=None, icp=None, gmds=None, **keys))]
fn joint_frontier<'py>(
    py: Python<'py>,
    probe: &Bound<'py, PyAny>,
    model: &Bound<'py, PyAny>,
    session: Option<&Bound<'py, PySession>>,
    icp: Option<&Bound<'py, PyDict>>,
    gmds: Option<&Bound<'py, PyDict>>,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let call = PairCall::new("joint", (probe, model), session, keys, (icp, gmds))?;
    let s = call.session();
    let resolved = s.resolved(&call.entries).map_err(value_error)?;
    let morph = py
        .detach(|| s.frontier(&call.entries, &call.probe, &call.model))
        .map_err(method_error)?;
    let f = &morph.frontier;
    let normalized = f.normalized();
    let k = f.points.len();
    let n = f.points.first().map_or(0, |p| p.z.len());
    let z = ndarray::Array3::from_shape_fn((k, n, 3), |(i, j, c)| f.points[i].z[j][c]);
    let column = |get: &dyn Fn(usize) -> f64| (0..k).map(get).collect::<Vec<f64>>();
    let values = PyDict::new(py);
    for (name, value) in api::scalarizations(&resolved, f) {
        values.set_item(name, value)?;
    }
    dict(
        py,
        &[
            (
                "lambda",
                column(&|i| f.points[i].lambda).into_pyarray(py).into_any(),
            ),
            (
                "d_int",
                column(&|i| normalized[i].0).into_pyarray(py).into_any(),
            ),
            (
                "d_ext",
                column(&|i| normalized[i].1).into_pyarray(py).into_any(),
            ),
            ("scale", any(py, f.scale)?),
            ("z", PyArray3::from_owned_array(py, z).into_any()),
            (
                "start",
                f.points
                    .iter()
                    .map(|p| p.start as i64)
                    .collect::<Vec<_>>()
                    .into_pyarray(py)
                    .into_any(),
            ),
            (
                "converged",
                PyList::new(py, f.points.iter().map(|p| p.converged))?.into_any(),
            ),
            (
                "outer_iterations",
                f.points
                    .iter()
                    .map(|p| p.outer_iterations as i64)
                    .collect::<Vec<_>>()
                    .into_pyarray(py)
                    .into_any(),
            ),
            (
                "probe_triangles",
                triangles_array(py, &morph.probe_triangles).into_any(),
            ),
            (
                "model_points",
                points_array(py, &morph.model_points).into_any(),
            ),
            (
                "model_triangles",
                triangles_array(py, &morph.model_triangles).into_any(),
            ),
            ("value", any(py, morph.value)?),
            ("scalarizations", values.into_any()),
        ],
    )
}

/// The keys of the method `kind` with every default written out (after `keys`), as a run's
/// `config.toml` lists them; a bad key or value raises ValueError.
#[pyfunction]
#[pyo3(signature = (kind, **keys))]
fn method_keys<'py>(
    py: Python<'py>,
    kind: &str,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let session = api::Session::in_memory(1);
    let resolved = session
        .resolved(&entries(kind, keys, None, None)?)
        .map_err(value_error)?;
    py_dict(py, &resolved)
}

// ---- evaluation --------------------------------------------------------------------------

fn labelled(d: &Bound<'_, PyAny>, labels: Vec<String>) -> PyResult<eval::DistanceMatrix> {
    let values = matrix_arg(d, "D")?;
    let n = labels.len();
    eval::DistanceMatrix::new(
        (0..n).map(|i| i.to_string()).collect(),
        labels,
        vec![false; n],
        values,
    )
    .map_err(|e| PyValueError::new_err(e.to_string()))
}

fn labels_arg(labels: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    labels
        .try_iter()?
        .map(|l| Ok(l?.str()?.to_string()))
        .collect()
}

/// The ROC curve of a distance matrix `D` (`(n, n)`, pairs i < j read from the upper triangle)
/// whose shapes have classes `labels`: a dict with `threshold`, `far` and `frr` arrays, `eer`
/// and `auc` (fractions in [0, 1]), `eer_threshold`, `n_same` and `n_different`.
#[pyfunction]
fn roc<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let matrix = labelled(d, labels_arg(labels)?)?;
    let curve = py
        .detach(|| eval::roc_curve(&matrix))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let col = |f: &dyn Fn(&eval::RocPoint) -> f64| curve.points.iter().map(f).collect::<Vec<_>>();
    dict(
        py,
        &[
            (
                "threshold",
                col(&|p| p.threshold).into_pyarray(py).into_any(),
            ),
            ("far", col(&|p| p.far).into_pyarray(py).into_any()),
            ("frr", col(&|p| p.frr).into_pyarray(py).into_any()),
            ("eer", any(py, curve.eer)?),
            ("eer_threshold", any(py, curve.eer_threshold)?),
            ("auc", any(py, curve.auc)?),
            ("n_same", any(py, curve.n_same)?),
            ("n_different", any(py, curve.n_different)?),
        ],
    )
}

/// Retrieval scores of a distance matrix whose shapes have classes `labels`: nearest neighbour,
/// first and second tier, and DCG (fractions), and the number of queries.
#[pyfunction]
fn retrieval_scores<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
    labels: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let matrix = labelled(d, labels_arg(labels)?)?;
    let s = py.detach(|| eval::retrieval_scores(&matrix));
    dict(
        py,
        &[
            ("nearest_neighbor", any(py, s.nearest_neighbor)?),
            ("first_tier", any(py, s.first_tier)?),
            ("second_tier", any(py, s.second_tier)?),
            ("dcg", any(py, s.dcg)?),
            ("n_queries", any(py, s.n_queries)?),
        ],
    )
}

/// Classical MDS of a distance matrix into `dimension` coordinates: `(coordinates (n,
/// dimension), eigenvalues, explained)`, `explained` the share of variance kept.
#[pyfunction]
#[pyo3(signature = (d, dimension=2))]
fn classical_mds<'py>(
    py: Python<'py>,
    d: &Bound<'py, PyAny>,
    dimension: usize,
) -> PyResult<(FloatMatrix<'py>, Floats<'py>, f64)> {
    let values = matrix_arg(d, "D")?;
    let n = values.nrows();
    let matrix = eval::DistanceMatrix::new(
        (0..n).map(|i| i.to_string()).collect(),
        vec![String::new(); n],
        vec![false; n],
        values,
    )
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let e = py
        .detach(|| eval::classical_mds(&matrix, dimension))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let coordinates = ndarray::Array2::from_shape_fn((n, dimension), |(i, k)| {
        e.coordinates[i].get(k).copied().unwrap_or(0.0)
    });
    Ok((
        coordinates.into_pyarray(py),
        e.eigenvalues.clone().into_pyarray(py),
        e.explained,
    ))
}

/// Runs a config as `tisim run CONFIG --results RESULTS` does (the data directory from
/// `data_dir`, else `$TISIM_DATA_DIR`) and returns the results folder.
#[pyfunction]
#[pyo3(signature = (config, results="results".into(), data_dir=None))]
fn run(
    py: Python<'_>,
    config: PathBuf,
    results: PathBuf,
    data_dir: Option<PathBuf>,
) -> PyResult<String> {
    let data_dir = data_dir.or_else(|| std::env::var_os("TISIM_DATA_DIR").map(PathBuf::from));
    let out = py
        .detach(|| api::run(&config, &results, data_dir))
        .map_err(|e| Error::new_err(format!("{e:#}")))?;
    Ok(out.display().to_string())
}

/// Seconds the runner's own call takes for a GMDS pair (`what = "gmds"`) or a joint frontier
/// (`"joint"`), timed inside Rust around `tisim::api` alone: the reference of
/// `python/benchmarks/overhead.py`, which times the Python call on the same session and shapes.
#[pyfunction]
#[pyo3(signature = (what, probe, model, session, icp=None, gmds=None, **keys))]
#[allow(clippy::too_many_arguments)] // The signature of the calls it times.
fn native_seconds(
    py: Python<'_>,
    what: &str,
    probe: &Bound<'_, PyAny>,
    model: &Bound<'_, PyAny>,
    session: &Bound<'_, PySession>,
    icp: Option<&Bound<'_, PyDict>>,
    gmds: Option<&Bound<'_, PyDict>>,
    keys: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let call = PairCall::new(what, (probe, model), Some(session), keys, (icp, gmds))?;
    let (s, entries) = (call.session(), &call.entries);
    py.detach(|| {
        let started = std::time::Instant::now();
        match what {
            "gmds" => s.compare(entries, &call.probe, &call.model).map(|_| ()),
            "joint" => s.frontier(entries, &call.probe, &call.model).map(|_| ()),
            other => Err(anyhow!(
                "native_seconds times \"gmds\" or \"joint\", not \"{other}\""
            )),
        }
        .map(|()| started.elapsed().as_secs_f64())
    })
    .map_err(method_error)
}

/// The module.
#[pymodule]
fn _tisim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // The build's version and git revision, as `tisim --version` and every manifest give them.
    m.add("__version__", tisim::revision::pep440())?;
    m.add("Error", py.get_type::<Error>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("MethodError", py.get_type::<MethodError>())?;
    m.add_class::<PyShape>()?;
    m.add_class::<PySession>()?;
    m.add_function(wrap_pyfunction!(read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(geodesic_distances, m)?)?;
    m.add_function(wrap_pyfunction!(farthest_point_samples, m)?)?;
    m.add_function(wrap_pyfunction!(sample_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(icp, m)?)?;
    m.add_function(wrap_pyfunction!(d2, m)?)?;
    m.add_function(wrap_pyfunction!(shape_dna, m)?)?;
    m.add_function(wrap_pyfunction!(shape_dna_distance, m)?)?;
    m.add_function(wrap_pyfunction!(gmds_distance, m)?)?;
    m.add_function(wrap_pyfunction!(joint_frontier, m)?)?;
    m.add_function(wrap_pyfunction!(method_keys, m)?)?;
    m.add_function(wrap_pyfunction!(roc, m)?)?;
    m.add_function(wrap_pyfunction!(retrieval_scores, m)?)?;
    m.add_function(wrap_pyfunction!(classical_mds, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(native_seconds, m)?)?;
    Ok(())
}
