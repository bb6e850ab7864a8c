//! The Python module `sourcegrid` (its compiled part, `sourcegrid._sourcegrid`): the pipeline and
//! the sizing field of a case, given as a case file's path or as a dict of its contents.
//!
//! - `mesh(case, threads=None)` runs every stage as `sourcegrid mesh` does, without writing
//!   files, and returns a `Grid`: numpy arrays of its nodes and cells (0-based), its tags, and
//!   its report as a dict; `Grid.write(path)` writes it in the format the path's suffix names.
//! - `SizingField(case).query(points)` answers a k×3 array of points with the field's spacing,
//!   secondary spacing, stretching direction and metric, in parallel.
//!
//! Both release the interpreter while they work. Bad input raises `InputError` (a
//! `ValueError`), anything else `MeshError` (a `RuntimeError`), each with the command line's
//! message.

use std::path::{Path, PathBuf};

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use rayon::prelude::*;

use sourcegrid::case::Case;
use sourcegrid::error::Failure;

create_exception!(
    _sourcegrid,
    InputError,
    PyValueError,
    "Bad input: what the command line answers with exit status 2."
);
create_exception!(_sourcegrid, MeshError, PyRuntimeError, "A failure inside sourcegrid (exit status 1).");

fn raise(f: Failure) -> PyErr {
    match f {
        Failure::Input(e) => InputError::new_err(e.to_string()),
        other => MeshError::new_err(other.to_string()),
    }
}

/// The case a Python argument names: a path (str or os.PathLike) or a dict of the case file's
/// tables, which is read as the TOML it would be (relative paths from the working folder).
fn case_of(py: Python<'_>, case: &Bound<'_, PyAny>) -> PyResult<Case> {
    if let Ok(d) = case.cast::<PyDict>() {
        let json: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
        let value: serde_json::Value = serde_json::from_str(&json).map_err(|e| InputError::new_err(e.to_string()))?;
        let toml_value = toml::Value::try_from(value)
            .map_err(|e| InputError::new_err(format!("the dict is not a case file's tables: {e}")))?;
        let text = toml::to_string(&toml_value).map_err(|e| InputError::new_err(e.to_string()))?;
        let path = std::env::current_dir()?.join("case (dict).toml");
        return Case::parse(&path, text).map_err(|e| InputError::new_err(e.to_string()));
    }
    let path: PathBuf =
        if case.is_instance_of::<PyString>() { PathBuf::from(case.extract::<String>()?) } else { case.extract()? };
    Case::load(&path).map_err(|e| InputError::new_err(e.to_string()))
}

/// Run `work` on `threads` threads (all the machine's when None).
fn on_threads<T: Send>(threads: Option<usize>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    match threads {
        None => Ok(work()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
                .map_err(|e| MeshError::new_err(e.to_string()))?;
            Ok(pool.install(work))
        }
    }
}

/// A grid and its report.
#[pyclass(module = "sourcegrid")]
struct Grid {
    grid: mesh::VolumeMesh,
    report: String,
}

fn cells<const N: usize>(py: Python<'_>, c: &[[u32; N]]) -> Py<PyAny> {
    let flat: Vec<i64> = c.iter().flat_map(|x| x.iter().map(|&v| v as i64)).collect();
    Array2::from_shape_vec((c.len(), N), flat).expect("N columns").into_pyarray(py).into_any().unbind()
}

#[pymethods]
impl Grid {
    /// Nodes, n × 3 float64.
    #[getter]
    fn points(&self, py: Python<'_>) -> Py<PyAny> {
        let p = &self.grid.surface.points;
        let flat: Vec<f64> = p.iter().flat_map(|x| [x.x, x.y, x.z]).collect();
        Array2::from_shape_vec((p.len(), 3), flat).expect("3 columns").into_pyarray(py).into_any().unbind()
    }
    /// Tetrahedra, 0-based, positive ((b − a) × (c − a) · (d − a) > 0).
    #[getter]
    fn tetrahedra(&self, py: Python<'_>) -> Py<PyAny> {
        cells(py, &self.grid.tets)
    }
    /// Prisms [a, b, c, a′, b′, c′], abc turned towards a′b′c′.
    #[getter]
    fn prisms(&self, py: Python<'_>) -> Py<PyAny> {
        cells(py, &self.grid.prisms)
    }
    /// Pyramids [a, b, c, d, e], the base abcd turned towards the apex e.
    #[getter]
    fn pyramids(&self, py: Python<'_>) -> Py<PyAny> {
        cells(py, &self.grid.pyramids)
    }
    /// Boundary triangles, turned out of the domain.
    #[getter]
    fn triangles(&self, py: Python<'_>) -> Py<PyAny> {
        cells(py, &self.grid.surface.triangles)
    }
    /// Boundary quadrilaterals, turned out of the domain.
    #[getter]
    fn quadrilaterals(&self, py: Python<'_>) -> Py<PyAny> {
        cells(py, &self.grid.quads)
    }
    /// Each triangle's tag, an index into `tags`.
    #[getter]
    fn triangle_tags(&self, py: Python<'_>) -> Py<PyAny> {
        let t: Vec<i64> = self.grid.surface.tag_of.iter().map(|&k| k as i64).collect();
        Array1::from_vec(t).into_pyarray(py).into_any().unbind()
    }
    /// Each quadrilateral's tag, an index into `tags`.
    #[getter]
    fn quadrilateral_tags(&self, py: Python<'_>) -> Py<PyAny> {
        let t: Vec<i64> = self.grid.quad_tag_of.iter().map(|&k| k as i64).collect();
        Array1::from_vec(t).into_pyarray(py).into_any().unbind()
    }
    /// The tags as (name, FUN3D boundary-condition number).
    #[getter]
    fn tags(&self) -> Vec<(String, i32)> {
        self.grid.surface.tags.iter().map(|t| (t.name.clone(), t.bc)).collect()
    }
    /// The report (report.json's contents) as a dict.
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.report.as_str(),))
    }
    /// Write the grid in the format `path`'s suffix names (`.ugrid`, `.b8.ugrid`, `.lb8.ugrid`,
    /// `.cogsg`, `.vtu`, `.msh`, `.su2`, `.stl`, `.cgns`), with the format's companion files
    /// beside it. Returns the files written.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<Vec<PathBuf>> {
        let format = mesh::format::Format::from_path(&path)
            .ok_or_else(|| InputError::new_err(format!("{}: the suffix names no grid format", path.display())))?;
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let stem = [".lb8.ugrid", ".b8.ugrid", ".ugrid", ".cogsg", ".vtu", ".msh", ".su2", ".stl", ".cgns"]
            .iter()
            .find_map(|s| name.to_ascii_lowercase().ends_with(s).then(|| name[..name.len() - s.len()].to_string()))
            .unwrap_or(name);
        let grid = &self.grid;
        py.detach(|| mesh::format::write(grid, format, &dir, &stem)).map_err(|e| MeshError::new_err(e.to_string()))
    }
    fn __repr__(&self) -> String {
        let g = &self.grid;
        format!(
            "<sourcegrid.Grid: {} nodes, {} tetrahedra, {} prisms, {} pyramids, {} triangles, {} quadrilaterals>",
            g.surface.points.len(),
            g.tets.len(),
            g.prisms.len(),
            g.pyramids.len(),
            g.surface.triangles.len(),
            g.quads.len()
        )
    }
}

/// The grid of `case` (a path or a dict), as `sourcegrid mesh` makes it, on `threads` threads.
#[pyfunction]
#[pyo3(name = "mesh", signature = (case, threads=None, surface_only=false))]
fn mesh_case(py: Python<'_>, case: &Bound<'_, PyAny>, threads: Option<usize>, surface_only: bool) -> PyResult<Grid> {
    let case = case_of(py, case)?;
    let options = sourcegrid::pipeline::MeshOptions { surface_only, write_files: false, ..Default::default() };
    let meshed =
        py.detach(|| on_threads(threads, || sourcegrid::pipeline::mesh_case(case, &options)))?.map_err(raise)?;
    let report = serde_json::to_string(&meshed.report).map_err(|e| MeshError::new_err(e.to_string()))?;
    Ok(Grid { grid: meshed.grid, report })
}

/// The sizing field of a case (its model built for it).
#[pyclass(module = "sourcegrid")]
struct SizingField {
    field: sizing::SizingField,
}

#[pymethods]
impl SizingField {
    #[new]
    fn new(py: Python<'_>, case: &Bound<'_, PyAny>) -> PyResult<SizingField> {
        let case = case_of(py, case)?;
        let field = py.detach(|| sourcegrid::field::of_case(&case)).map_err(raise)?;
        Ok(SizingField { field })
    }

    /// The field at `points` (k × 3): a dict of `spacing` (k), `secondary_spacing` (k),
    /// `direction` (k × 3, the stretching direction) and `metric` (k × 3 × 3), as
    /// `sourcegrid size` answers them.
    fn query<'py>(&self, py: Python<'py>, points: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
        let a = points.as_array();
        if a.ncols() != 3 {
            return Err(InputError::new_err(format!("points must be k × 3; got {} × {}", a.nrows(), a.ncols())));
        }
        let xs: Vec<geometry::Point3> = a.rows().into_iter().map(|r| geometry::Point3::new(r[0], r[1], r[2])).collect();
        if let Some(k) = xs.iter().position(|x| !x.coords.iter().all(|c| c.is_finite())) {
            return Err(InputError::new_err(format!("point {k} is not finite: {:?}", xs[k])));
        }
        let field = &self.field;
        let mode = field.mode();
        let sizes: Vec<sizing::Size> = py.detach(|| xs.par_iter().map(|x| field.size_in(x, mode)).collect());
        let k = sizes.len();
        let spacing = Array1::from_iter(sizes.iter().map(|s| s.spacing));
        let secondary = Array1::from_iter(sizes.iter().map(|s| s.secondary));
        let direction = Array2::from_shape_vec(
            (k, 3),
            sizes.iter().flat_map(|s| [s.direction.x, s.direction.y, s.direction.z]).collect(),
        )
        .expect("3 columns");
        let metric = Array3::from_shape_vec(
            (k, 3, 3),
            sizes
                .iter()
                .flat_map(|s| {
                    let m = s.metric();
                    (0..9).map(move |i| m[(i / 3, i % 3)])
                })
                .collect(),
        )
        .expect("3 × 3");
        let out = PyDict::new(py);
        out.set_item("spacing", spacing.into_pyarray(py))?;
        out.set_item("secondary_spacing", secondary.into_pyarray(py))?;
        out.set_item("direction", direction.into_pyarray(py))?;
        out.set_item("metric", metric.into_pyarray(py))?;
        Ok(out)
    }
}

#[pymodule]
fn _sourcegrid(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mesh_case, m)?)?;
    m.add_class::<Grid>()?;
    m.add_class::<SizingField>()?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("MeshError", m.py().get_type::<MeshError>())?;
    Ok(())
}
