//! The native half of the Python package `trackopt` (`trackopt._native`): a thin layer over the
//! library's front door, and nothing below it (the root's re-exports, `trackopt::api` and
//! //! `trackopt::model`: `tests/it/python_facade.rs` checks this). Each result is serialised with
//! serde (its JSON is what the matching command prints with `--format json`) and parsed by
//! Python's `json` module, so the keys and the numbers are the command line's; errors the command
//! line exits 2 for raise `trackopt.ProblemError` (a `ValueError`) with the command line's message,
//! except that an argument is named as Python names it (`slip`, `start`, `stop`, `step`).
//!
//! Arrays cross as NumPy arrays, never JSON text: `evaluate_many` ([`trackopt::evaluate_columns`],
//! in parallel with the GIL released), `p_go` and `map_units`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use serde::Serialize;
use trackopt::model::{Operating, METRICS};
use trackopt::Error;
use trackopt::{design_from_json, read_design, DesignFile, Problem, Progress};
use trackopt::{evaluate_columns, ColumnOptions, Goal, SlipColumn};
use trackopt::{excerpt, tidy, StopReason};
use trackopt::{CalibrateOptions, DesignChoice, EvalOptions, SensitivityOptions, SolveOptions, SweepOptions};

create_exception!(
    trackopt,
    ProblemError,
    PyValueError,
    "A problem, design or argument that trackopt refuses (the command line's exit code 2).\n\n\
     The message is the command line's, naming the file, the field, the value and the allowed \
     range. Attributes: `field` (the dotted path of the field, or None) and `exit_code` (2)."
);

/// The name a design given as a dict goes by in messages.
const DESIGN_DICT_NAME: &str = "<design>";

/// A library error as a Python exception: bad input (exit code 2) as [`ProblemError`], anything
/// else as `RuntimeError`; the message is the one the binary prints after `error: `.
/// The name a Python function gives a parameter of the library's API (`SweepOptions`' `from`
/// and `to` are `sweep`'s `start` and `stop`; every other keyword is the API's own name).
fn python_name(parameter: &str) -> Option<String> {
    match parameter {
        "from" => Some("start".into()),
        "to" => Some("stop".into()),
        _ => None,
    }
}

fn to_py(e: &Error) -> PyErr {
    // A refused parameter is named as the Python call names it, never as a flag.
    if let Error::Parameter { parameter, value, allowed } = e {
        let e = Error::Parameter { parameter: parameter.clone(), value: value.clone(), allowed: allowed.clone() }
            .renamed(&python_name);
        let Error::Parameter { parameter, .. } = &e else { unreachable!("renamed keeps the variant") };
        return problem_error_at(parameter, e.message());
    }
    let message = e.message();
    if e.exit_code() != 2 {
        return PyRuntimeError::new_err(message);
    }
    let field = match e {
        Error::Input { field, .. } if !field.is_empty() => Some(field.clone()),
        Error::Json { path, .. } if !path.is_empty() && path != "." => Some(path.clone()),
        _ => None,
    };
    let err = ProblemError::new_err(message);
    Python::attach(|py| {
        let value = err.value(py);
        // Setting attributes on a fresh exception object cannot fail short of memory exhaustion.
        let _ = value.setattr("field", field);
        let _ = value.setattr("exit_code", 2);
    });
    err
}

/// [`to_py`] of an error about `field` (an argument or a dotted field path), whose
/// `ProblemError.field` is `field`.
fn to_py_at(e: &Error, field: &str) -> PyErr {
    let err = to_py(e);
    Python::attach(|py| {
        if err.is_instance_of::<ProblemError>(py) {
            let _ = err.value(py).setattr("field", field);
        }
    });
    err
}

/// A ProblemError about `field`.
fn problem_error_at(field: &str, message: String) -> PyErr {
    to_py_at(&Error::Argument(message), field)
}

/// Parses JSON text into Python objects with the `json` module (the command line's JSON, read as
/// any Python user would read it).
fn loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A library result as Python objects: its serde JSON (the command's `--format json`), parsed.
fn to_python<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    loads(py, &text)
}

/// A Python mapping as a JSON value (through `json.dumps`); `name` names it in a message.
fn to_value(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<serde_json::Value> {
    let text = dumps(obj, name)?;
    trackopt::parse_json_text(&text, Path::new(name)).map_err(|e: Error| to_py(&e))
}

/// A Python mapping as JSON text (`json.dumps`, indented so that a message's line and column
/// point somewhere readable).
///
/// NumPy scalars and arrays (`np.int64(3)`, `np.float32(0.5)`, `np.array([..])`) are written as
/// the Python numbers and lists their `tolist()` gives; a NaN or infinite number anywhere is
/// refused first, as `ProblemError` naming its field (JSON has no NaN).
fn dumps(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    let py = obj.py();
    let dict = py.import("builtins")?.getattr("dict")?.call1((obj,))?;
    refuse_non_finite(&dict, name, "", 0)?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("indent", 2)?;
    kwargs.set_item("allow_nan", false)?;
    let default = pyo3::types::PyCFunction::new_closure(py, None, None, |args, _kwargs| -> PyResult<Py<PyAny>> {
        let o = args.get_item(0)?;
        if o.hasattr("tolist")? && o.hasattr("dtype")? {
            return Ok(o.call_method0("tolist")?.unbind());
        }
        Err(PyTypeError::new_err(format!(
            "an object of type {} cannot be part of a problem (numbers, strings, lists and dicts can)",
            o.get_type().name()?
        )))
    })?;
    kwargs.set_item("default", default)?;
    py.import("json")?.getattr("dumps")?.call((dict,), Some(&kwargs))?.extract()
}

/// The deepest nesting [`refuse_non_finite`] walks (deeper is left to `json.dumps`, which refuses
/// a NaN as well, without the field).
const MAX_WALK_DEPTH: usize = 64;

/// Raises `ProblemError` naming the field (`design.weight_kn`) of the first NaN or infinite
/// number in a problem given as Python objects (a float, a NumPy float, inside dicts and lists).
fn refuse_non_finite(obj: &Bound<'_, PyAny>, name: &str, path: &str, depth: usize) -> PyResult<()> {
    if depth > MAX_WALK_DEPTH || obj.is_instance_of::<PyString>() {
        return Ok(());
    }
    let join = |key: &str| if path.is_empty() { key.to_owned() } else { format!("{path}.{key}") };
    if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            refuse_non_finite(&v, name, &join(&k.str()?.to_string()), depth + 1)?;
        }
        return Ok(());
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<pyo3::types::PyTuple>() {
        for (i, v) in obj.try_iter()?.enumerate() {
            refuse_non_finite(&v?, name, &format!("{path}[{i}]"), depth + 1)?;
        }
        return Ok(());
    }
    if obj.hasattr("dtype")? && obj.hasattr("tolist")? {
        // A NumPy scalar or array: as the Python numbers and lists json.dumps is given.
        return refuse_non_finite(&obj.call_method0("tolist")?, name, path, depth + 1);
    }
    if obj.is_instance_of::<pyo3::types::PyFloat>() {
        let v: f64 = obj.extract()?;
        if !v.is_finite() {
            let e = Error::Input {
                file: PathBuf::from(name),
                field: path.to_owned(),
                message: format!(
                    "{} = {v} is not a finite number; give a number (JSON has no NaN or infinity)",
                    excerpt(path)
                ),
            };
            return Err(to_py(&e));
        }
    }
    Ok(())
}

fn is_mapping(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    let py = obj.py();
    let mapping = py.import("collections.abc")?.getattr("Mapping")?;
    obj.is_instance(&mapping)
}

/// A checked problem: a problem file (a path) or the same JSON as a dict, parsed and checked
/// once. A bad problem raises `trackopt.ProblemError` with the command line's message.
///
/// ```python
/// p = trackopt.Problem("problems/sepang-buildable.json")
/// p = trackopt.Problem({"terrain": "sepang-undrained-design", "design": {...}})
/// ```
///
/// A dict is named `<value>` in messages, and relative paths inside it (`terrain.file`,
/// `validation.data`, `calibrate.data`) resolve against the current folder.
#[pyclass(name = "Problem", module = "trackopt", frozen)]
struct PyProblem {
    inner: Problem,
    /// The file it was read from; `None` for a dict.
    path: Option<PathBuf>,
}

#[pymethods]
impl PyProblem {
    #[new]
    #[pyo3(signature = (path_or_dict))]
    fn new(path_or_dict: &Bound<'_, PyAny>) -> PyResult<Self> {
        if is_mapping(path_or_dict)? {
            let value = to_value(path_or_dict, trackopt::VALUE_NAME)?;
            let inner = Problem::from_value(&value).map_err(|e| to_py(&e))?;
            return Ok(PyProblem { inner, path: None });
        }
        let Ok(path) = path_or_dict.extract::<PathBuf>() else {
            return Err(PyTypeError::new_err(format!(
                "trackopt.Problem takes a path (str or os.PathLike) or a dict, not {}",
                path_or_dict.get_type().name()?
            )));
        };
        let inner = Problem::from_path(&path).map_err(|e| to_py(&e))?;
        Ok(PyProblem { inner, path: Some(path) })
    }

    /// The problem's name (its `name`, else the file's stem).
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The file the problem was read from, or None for a dict.
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.as_ref().map(|p| p.display().to_string())
    }

    /// The problem file as a dict (its JSON as read, without defaults filled in).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.inner.to_value().to_string();
        loads(py, &text)
    }

    /// The optimisation problem as the adapters read it: `variables` (name, min, max, integer),
    /// `fixed` (variables with min = max, and their value), `constraints` (metric, min, max, unit),
    /// `objective` (metric, sense, unit, slip or peak_over_slip), `reliability` (whether a
    /// chance constraint is set). Raises ProblemError when the problem is not an optimisation
    /// problem (as `trackopt solve` would).
    fn optimisation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let o = trackopt::optimisation(&self.inner).map_err(|e| to_py(&e))?;
        let out = PyDict::new(py);
        let vars = PyList::empty(py);
        for v in &o.variables {
            let d = PyDict::new(py);
            d.set_item("name", v.name)?;
            d.set_item("min", v.min)?;
            d.set_item("max", v.max)?;
            d.set_item("integer", v.integer)?;
            vars.append(d)?;
        }
        out.set_item("variables", vars)?;
        let fixed = PyDict::new(py);
        for (name, value) in &o.fixed {
            if matches!(*name, "road_wheels" | "sprocket_teeth") {
                fixed.set_item(*name, *value as u32)?;
            } else {
                fixed.set_item(*name, *value)?;
            }
        }
        out.set_item("fixed", fixed)?;
        let cons = PyList::empty(py);
        for c in &o.constraints {
            let d = PyDict::new(py);
            d.set_item("metric", c.metric)?;
            d.set_item("min", c.min)?;
            d.set_item("max", c.max)?;
            d.set_item("unit", c.unit)?;
            cons.append(d)?;
        }
        out.set_item("constraints", cons)?;
        let obj = PyDict::new(py);
        obj.set_item("metric", o.objective.metric)?;
        obj.set_item("unit", o.objective.unit)?;
        obj.set_item("sense", if o.objective.sense == Goal::Maximize { "maximize" } else { "minimize" })?;
        obj.set_item("slip", o.objective.slip)?;
        obj.set_item("peak_over_slip", o.objective.peak_over_slip)?;
        out.set_item("objective", obj)?;
        out.set_item("reliability", o.reliability)?;
        Ok(out.into_any())
    }

    fn __repr__(&self) -> String {
        match &self.path {
            Some(p) => format!("trackopt.Problem({:?}: {})", self.inner.name, p.display()),
            None => format!("trackopt.Problem({:?}: from a dict)", self.inner.name),
        }
    }
}

/// The control of a run started from Python: the progress (shown by the calling thread on
/// Python's `sys.stderr` with `progress=True`) and the stop flag the calling thread sets when
/// `Python::check_signals` raises (Ctrl-C: `KeyboardInterrupt`).
#[derive(Default)]
struct PyControl {
    label: Mutex<String>,
    total: AtomicU64,
    done: AtomicU64,
    /// Changed since the calling thread last showed it.
    changed: AtomicBool,
    stop: AtomicBool,
}

impl Progress for PyControl {
    fn should_stop(&self) -> Option<StopReason> {
        self.stop.load(Ordering::Relaxed).then_some(StopReason::Interrupted)
    }
    fn begin(&self, label: &str, total: Option<u64>) {
        if let Ok(mut l) = self.label.lock() {
            *l = label.to_string();
        }
        self.total.store(total.unwrap_or(0), Ordering::Relaxed);
        self.done.store(0, Ordering::Relaxed);
        self.changed.store(true, Ordering::Release);
    }
    fn set(&self, done: u64) {
        self.done.store(done, Ordering::Relaxed);
        self.changed.store(true, Ordering::Release);
    }
    fn step(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
        self.changed.store(true, Ordering::Release);
    }
}

impl PyControl {
    /// The progress line, if it changed since the last call.
    fn line(&self) -> Option<String> {
        if !self.changed.swap(false, Ordering::AcqRel) {
            return None;
        }
        let label = self.label.lock().map(|l| l.clone()).unwrap_or_default();
        let done = self.done.load(Ordering::Relaxed);
        Some(match self.total.load(Ordering::Relaxed) {
            0 => format!("\r{label}: {done}"),
            total => format!("\r{label}: {done}/{total}"),
        })
    }
}

/// How often the calling thread checks for signals and shows the progress.
const SIGNAL_CHECK: std::time::Duration = std::time::Duration::from_millis(50);

/// Writes `text` to Python's `sys.stderr` (so that a redirected or captured stderr gets it).
fn to_stderr(py: Python<'_>, text: &str) -> PyResult<()> {
    let err = py.import("sys")?.getattr("stderr")?;
    err.call_method1("write", (text,))?;
    err.call_method0("flush")?;
    Ok(())
}

/// Runs `work` on a worker thread with the GIL released; the calling thread checks for signals
/// every 50 ms (`Python::check_signals`: Ctrl-C raises `KeyboardInterrupt` here, after the
/// worker, told to stop, has ended: within milliseconds) and, with `progress`, shows the progress
/// on `sys.stderr`.
fn run_controlled<T: Send>(
    py: Python<'_>,
    progress: bool,
    work: impl FnOnce(&dyn Progress) -> T + Send,
) -> PyResult<T> {
    let control = PyControl::default();
    let done = (Mutex::new(false), std::sync::Condvar::new());
    let out = std::thread::scope(|s| {
        let (control, done) = (&control, &done);
        let worker = s.spawn(move || {
            let r = work(control);
            if let Ok(mut d) = done.0.lock() {
                *d = true;
            }
            done.1.notify_all();
            r
        });
        let wait = || {
            let Ok(d) = done.0.lock() else { return true };
            done.1.wait_timeout_while(d, SIGNAL_CHECK, |d| !*d).map_or(true, |(d, _)| *d)
        };
        let mut failed: Option<PyErr> = None;
        loop {
            let finished = py.detach(wait);
            if progress {
                if let Some(line) = control.line() {
                    let _ = to_stderr(py, &line);
                }
            }
            if finished {
                break;
            }
            if failed.is_none() {
                if let Err(e) = py.check_signals() {
                    control.stop.store(true, Ordering::Relaxed);
                    failed = Some(e);
                }
            }
        }
        let r = py.detach(|| worker.join());
        match (failed, r) {
            (Some(e), _) => Err(e),
            (None, Ok(r)) => Ok(r),
            (None, Err(_)) => Err(PyRuntimeError::new_err("trackopt: the worker thread panicked")),
        }
    })?;
    if progress {
        to_stderr(py, "\n")?;
    }
    Ok(out)
}

/// A `design=` argument: None, a path (a solve's result.json, a problem file or a bare design, as
/// `--design FILE`), or the same JSON as a dict.
fn design_arg(design: Option<&Bound<'_, PyAny>>) -> PyResult<Option<DesignFile>> {
    let Some(d) = design else { return Ok(None) };
    if d.is_none() {
        return Ok(None);
    }
    if is_mapping(d)? {
        let text = dumps(d, DESIGN_DICT_NAME)?;
        let name = Path::new(DESIGN_DICT_NAME);
        let value: serde_json::Value = trackopt::parse_json_text(&text, name).map_err(|e: Error| to_py(&e))?;
        return design_from_json(&value, name).map(Some).map_err(|e| to_py(&e));
    }
    let Ok(path) = d.extract::<PathBuf>() else {
        return Err(PyTypeError::new_err(format!(
            "design= takes None, a path (str or os.PathLike) or a dict, not {}",
            d.get_type().name()?
        )));
    };
    read_design(&path).map(Some).map_err(|e| to_py(&e))
}

/// The problem with a design argument in place of its own design, and the slip to use: `slip`,
/// else a result's objective slip (as `eval --design FILE --slip S`).
fn with_design(
    problem: &PyProblem,
    design: Option<&Bound<'_, PyAny>>,
    slip: Option<f64>,
) -> PyResult<(Problem, Option<f64>)> {
    match design_arg(design)? {
        None => Ok((problem.inner.clone(), slip)),
        Some(d) => Ok((problem.inner.clone().with_design(&d), slip.or(d.slip))),
    }
}

/// One design at one slip: the dict `trackopt eval --format json` prints (`name`, `model`,
/// `design`, `terrain`, `performance`).
///
/// `design`: None (the problem's design), a path (a solve's result.json, a problem file or a bare
/// design object, as `eval --design FILE`), or the same JSON as a dict (so the dict `solve`
/// returns works, its objective's slip with it). `slip`: a fraction in (0, 1) in place of the
/// problem's (and of a result's) slip. A design the model refuses raises ProblemError.
#[pyfunction(name = "evaluate")]
#[pyo3(signature = (problem, design=None, slip=None))]
fn evaluate_one<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyAny>>,
    slip: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (p, slip) = with_design(problem, design, slip)?;
    // Refused in Python's terms (`slip`), not the command line's flag.
    if let Some(s) = slip {
        Operating { slip: s }.check().map_err(|e| problem_error_at("slip", format!("slip: {e}")))?;
    }
    let e = trackopt::evaluate(&p, &EvalOptions { slip }).map_err(|e| to_py(&e))?;
    to_python(py, &e)
}

/// A whole-number argument (`seed=`, `samples=`): None, or a Python int (or anything with
/// `__index__`, such as `numpy.int64`) in [0, `max`]. Out of range raises `ProblemError` (a
/// `ValueError`) naming the argument and the range, not `OverflowError`.
fn whole_arg(name: &str, value: Option<&Bound<'_, PyAny>>, max: u64) -> PyResult<Option<u64>> {
    let Some(v) = value.filter(|v| !v.is_none()) else { return Ok(None) };
    let not_whole = || {
        PyTypeError::new_err(format!(
            "{name}= takes a whole number (at least 0) or None, not {}",
            v.get_type().name().map(|n| n.to_string()).unwrap_or_default()
        ))
    };
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(not_whole());
    }
    let index = v.call_method0("__index__").map_err(|_| not_whole())?;
    let out_of_range = || {
        // Long numbers are shortened by the message's tidying (exponent form); Python refuses to
        // print one of more than 4300 digits.
        let shown = index.str().map_or_else(|_| "a number too large to print".to_string(), |s| s.to_string());
        // Written so that the message's tidying (long numbers in exponent form) cannot round it.
        let top = if max == u64::MAX { "2^64 - 1".to_string() } else { max.to_string() };
        to_py_at(&Error::Argument(format!("{name} = {shown} is outside the allowed range [0, {top}]")), name)
    };
    match index.extract::<i128>() {
        Ok(i) if (0..=i128::from(max)).contains(&i) => Ok(Some(i as u64)),
        _ => Err(out_of_range()),
    }
}

/// The solve: the dict `trackopt solve --format json` prints. `seed` overrides `solver.seed`,
/// `time_limit_s` overrides `solver.time_limit_s` (at the limit: the best design found so far,
/// status `time_limit`); `progress=True` counts the integer branches on `sys.stderr`. An
/// infeasible problem returns its dict (status `infeasible`, the least-violation design) and
/// raises nothing. The GIL is released while it runs; Ctrl-C raises `KeyboardInterrupt` within
/// a fraction of a second.
#[pyfunction]
#[pyo3(signature = (problem, seed=None, progress=false, time_limit_s=None))]
fn solve<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    seed: Option<&Bound<'py, PyAny>>,
    progress: bool,
    time_limit_s: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let seed = whole_arg("seed", seed, u64::MAX)?;
    let p = &problem.inner;
    let opts = SolveOptions { seed, time_limit_s };
    let run = run_controlled(py, progress, |c| trackopt::solve(p, &opts, c))?;
    to_python(py, &run.map_err(|e| to_py(&e))?)
}

/// Sensitivity around the chosen design: the dict `trackopt sensitivity --format json` prints.
/// `design`: None (the optimum of an optimisation problem, else the problem's design), a path (a
/// solve's result.json, as `--design FILE`) or the same JSON as a dict. `samples` (a power of two)
/// and `seed` override the problem's `sensitivity` section. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (problem, design=None, samples=None, seed=None, progress=false))]
fn sensitivity<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyAny>>,
    samples: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let seed = whole_arg("seed", seed, u64::MAX)?;
    let samples = whole_arg("samples", samples, usize::MAX as u64)?.map(|s| s as usize);
    let chosen = design_arg(design)?.map(|d| DesignChoice::from_file(&d));
    let p = &problem.inner;
    let opts = SensitivityOptions { design: chosen, samples, seed };
    let run = run_controlled(py, progress, |c| trackopt::sensitivity(p, &opts, c))?;
    to_python(py, &run.map_err(|e| to_py(&e))?)
}

/// Slip curves: the dict `trackopt sweep --format json` prints (`name`, `model`, `peak`, `rows`),
/// from slip `start` to `stop` by `step`. `design` as
/// for `evaluate`.
#[pyfunction]
#[pyo3(signature = (problem, design=None, start=0.01, stop=0.50, step=0.01))]
fn sweep<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyAny>>,
    start: f64,
    stop: f64,
    step: f64,
) -> PyResult<Bound<'py, PyAny>> {
    // The grid's refusals name Python's parameters (`start`, `stop`, `step`: [`to_py`]).
    let (p, _) = with_design(problem, design, None)?;
    let s = trackopt::sweep(&p, &SweepOptions { from: start, to: stop, step }).map_err(|e| to_py(&e))?;
    to_python(py, &s)
}

/// Calibration to field data: the dict `trackopt calibrate --format json` prints. Nothing is
/// written. The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (problem, progress=false))]
fn calibrate<'py>(py: Python<'py>, problem: &PyProblem, progress: bool) -> PyResult<Bound<'py, PyAny>> {
    let p = &problem.inner;
    let run = run_controlled(py, progress, |c| trackopt::calibrate(p, &CalibrateOptions::default(), c))?;
    to_python(py, &run.map_err(|e| to_py(&e))?)
}

/// The go/no-go map ([`trackopt::map`]): the dict `trackopt map --format json` prints. `x` and
/// `y` are `FIELD` or `FIELD=MIN:MAX:N`; `units` a GeoJSON or CSV file of terrain units; `design`
/// the design mapped (None: the problem's; else as `evaluate`'s `design`, whose result's slip is
/// used). The GIL is released while it runs; Ctrl-C raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (problem, x=None, y=None, units=None, design=None, samples=None, seed=None, confidence=None,
                    unit_field=None, crs=None, progress=false))]
#[allow(clippy::too_many_arguments)]
fn go_map<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    x: Option<String>,
    y: Option<String>,
    units: Option<PathBuf>,
    design: Option<&Bound<'py, PyAny>>,
    samples: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    confidence: Option<f64>,
    unit_field: Option<String>,
    crs: Option<String>,
    progress: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let p = &problem.inner;
    let axis = |name: &str, text: &Option<String>| {
        text.as_deref().map(|t| trackopt::AxisSpec::parse(name, t)).transpose().map_err(|e| to_py(&e))
    };
    let designs = match design_arg(design)? {
        None => Vec::new(),
        Some(d) => vec![trackopt::MapDesign {
            label: d.file.display().to_string(),
            slip: d.slip.unwrap_or(p.operating.slip),
            design: d.design,
        }],
    };
    let opts = trackopt::MapOptions {
        designs,
        x: axis("x", &x)?,
        y: axis("y", &y)?,
        units,
        unit_field,
        crs,
        samples: whole_arg("samples", samples, usize::MAX as u64)?.map(|s| s as usize),
        seed: whole_arg("seed", seed, u64::MAX)?,
        confidence,
    };
    let run = run_controlled(py, progress, |c| trackopt::map(p, &opts, c))?;
    to_python(py, &run.map_err(|e| to_py(&e))?)
}

/// The model against the problem's field data: the dict `trackopt validate --format json` prints.
#[pyfunction]
fn validate<'py>(py: Python<'py>, problem: &PyProblem) -> PyResult<Bound<'py, PyAny>> {
    let v = trackopt::validate(&problem.inner).map_err(|e| to_py(&e))?;
    to_python(py, &v)
}

/// The terrain presets (the paper's Table 1): the list `trackopt presets --format json` prints
/// (`name`, `description`, `terrain`, `sd` by field).
#[pyfunction]
fn presets(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    use trackopt::model::TerrainField;
    let out = PyList::empty(py);
    for p in trackopt::model::presets() {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("description", p.description)?;
        d.set_item("terrain", to_python(py, &p.terrain)?)?;
        let sd = PyDict::new(py);
        for f in TerrainField::ALL {
            sd.set_item(f.name(), p.sd[f.index()])?;
        }
        d.set_item("sd", sd)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The JSON Schema of problem files, as `trackopt schema` prints it.
#[pyfunction]
fn schema(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_python(py, &trackopt::problem_file_schema())
}

/// The metrics, in the order of the model's output: a list of dicts with `name`, `unit`,
/// `equation` and `description`. Every one is a key of `evaluate_many`'s result, and of
/// `evaluate(...)["performance"]` except the optional ones when not computed
/// (`steerability_margin` without `design.tread_m`, `slip_resistance_kn` without the `linear`
/// slip-resistance variant).
#[pyfunction]
fn metrics(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for m in METRICS {
        let d = PyDict::new(py);
        d.set_item("name", m.name)?;
        d.set_item("unit", m.unit)?;
        d.set_item("equation", m.equation)?;
        d.set_item("description", m.description)?;
        out.append(d)?;
    }
    Ok(out)
}

/// The native `evaluate_many` (the package's `trackopt.evaluate_many` broadcasts and flattens
/// the arrays): `names` and `columns` are the design fields and their float64 arrays, all of one
/// length; `base` the design the other fields come from (None: the problem's; else as
/// `evaluate`'s `design`, whose result's slip is used when `slip` and `slips` are None); `metrics`
/// the metrics to compute (None: all); `slips` a float64 array of one slip per design, or None for
/// `slip`. Returns one array per metric asked for, `ok`, `reason` (an object array of str),
/// `feasible`, and with `margins` a `margin_METRIC` array per limit of the problem's
/// `constraints` ([`trackopt::evaluate_columns`]). The GIL is released while it runs.
#[pyfunction]
#[pyo3(signature = (problem, names, columns, base=None, metrics=None, slip=None, slips=None, margins=true))]
#[allow(clippy::too_many_arguments)]
fn evaluate_many_columns<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    base: Option<&Bound<'py, PyAny>>,
    metrics: Option<Vec<String>>,
    slip: Option<f64>,
    slips: Option<PyReadonlyArray1<'py, f64>>,
    margins: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("names and columns differ in length"));
    }
    let (p, base_slip) = with_design(problem, base, None)?;
    let slices: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&columns)
        .map(|(n, c)| Ok((n.as_str(), c.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?)))
        .collect::<PyResult<_>>()?;
    let slips_slice = match &slips {
        Some(s) => Some(s.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?),
        None => None,
    };
    let slip = match (slips_slice, slip.or(base_slip)) {
        (Some(s), _) => SlipColumn::PerRow(s),
        (None, Some(s)) => SlipColumn::One(s),
        (None, None) => SlipColumn::Problem,
    };
    let opts = ColumnOptions { metrics, slip, margins };
    let r = py.detach(|| evaluate_columns(&p, &p.design, &slices, &opts)).map_err(|e| many_error(&e))?;
    let dict = PyDict::new(py);
    for (name, col) in r.metrics {
        dict.set_item(name, PyArray1::from_vec(py, col))?;
    }
    dict.set_item("ok", PyArray1::from_vec(py, r.ok))?;
    // One Python str per distinct message (designs refused for the same reason share it).
    // Each Rust message is freed as its Python str is made.
    let mut texts: Vec<Py<PyAny>> = Vec::with_capacity(r.messages.len() + 1);
    texts.push(PyString::intern(py, "").into_any().unbind());
    texts.extend(r.messages.into_iter().map(|m| PyString::new(py, &m).into_any().unbind()));
    let mut objects: Vec<Py<PyAny>> = Vec::new();
    objects.try_reserve_exact(r.rows).map_err(|_| no_memory(r.rows))?;
    objects.extend(r.reason.iter().map(|&k| texts[k as usize].clone_ref(py)));
    dict.set_item("reason", PyArray1::from_vec(py, objects))?;
    dict.set_item("feasible", PyArray1::from_vec(py, r.feasible))?;
    if margins {
        for l in r.limits {
            dict.set_item(format!("margin_{}", l.metric), PyArray1::from_vec(py, l.margin))?;
        }
    }
    Ok(dict)
}

/// An error of `evaluate_many` as a Python exception: [`to_py`], with `ProblemError.field` the
/// argument it names (`designs.FIELD`, `metrics`, `slip`).
fn many_error(e: &Error) -> PyErr {
    let message = e.message();
    let field = if let Error::Input { field, .. } = e {
        field.clone()
    } else {
        let head = message.split([':', ' ']).next().unwrap_or_default();
        match head {
            "metrics" | "slip" | "designs" => head.to_string(),
            h if h.starts_with("designs.") => h.to_string(),
            _ => return to_py(e),
        }
    };
    to_py_at(&Error::Argument(message), &field)
}

/// The `MemoryError` of results that cannot be allocated.
fn no_memory(n: usize) -> PyErr {
    PyMemoryError::new_err(format!(
        "evaluate_many: cannot allocate the results of {n} designs; evaluate them in smaller chunks"
    ))
}

/// P(GO) of the cells and, with a confidence, its lower bound.
type PGoArrays<'py> = (Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray1<f64>>>);

/// The native `p_go` (the package's `trackopt.p_go` flattens the arrays): P(GO) of each cell, its
/// inputs at the same position of `columns` (terrain field names and `FIELD_sd`, float64 arrays of
/// length `n`), its draws from `(seed, index[i])` alone ([`trackopt::p_go_of_cells`], the values
/// `trackopt map --raster` writes). With `confidence`, also the lower bound of the Wilson interval
/// at that level. The GIL is released while it runs; Ctrl-C stops it (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (problem, design, names, columns, index, samples, seed, confidence=None))]
#[allow(clippy::too_many_arguments)]
fn p_go_columns<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyAny>>,
    names: Vec<String>,
    columns: Vec<PyReadonlyArray1<'py, f64>>,
    index: PyReadonlyArray1<'py, u64>,
    samples: usize,
    seed: u64,
    confidence: Option<f64>,
) -> PyResult<PGoArrays<'py>> {
    let (p, slip) = with_design(problem, design, None)?;
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("names and columns differ in length"));
    }
    let index = index.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?;
    let fields: Vec<(&str, &[f64])> = names
        .iter()
        .zip(&columns)
        .map(|(n, c)| Ok((n.as_str(), c.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?)))
        .collect::<PyResult<_>>()?;
    let opts = trackopt::CellOptions { samples, seed, confidence };
    let result = run_controlled(py, false, |c| trackopt::p_go_of_cells(&p, slip, &fields, index, &opts, c))?;
    let r = result.map_err(|e| to_py(&e))?;
    Ok((PyArray1::from_vec(py, r.p_go), r.p_go_low.map(|low| PyArray1::from_vec(py, low))))
}

/// The name a frame goes by in the messages of `map_units`.
const FRAME_NAME: &str = "units";

/// An error of `map_units`' frame as a Python exception: a row's error names its position and
/// its index label (`units: row 3 (index 'A1'), column cohesion_kpa: …`), `ProblemError.field`
/// its column; any other error as [`to_py`].
fn frame_error(e: &Error, index: &Bound<'_, PyAny>) -> PyErr {
    let Error::Data { row, column, message, .. } = e else { return to_py(e) };
    let label = |r: usize| {
        index
            .get_item(r)
            .and_then(|l| l.repr())
            .map(|s| excerpt(&s.to_string_lossy()))
            .unwrap_or_else(|_| "?".to_string())
    };
    let place = match (row, column) {
        (Some(r), Some(c)) => format!("row {r} (index {}), column {c}", label(*r)),
        (Some(r), None) => format!("row {r} (index {})", label(*r)),
        (None, Some(c)) => format!("column {c}"),
        (None, None) => "-".to_string(),
    };
    let err = Error::Argument(format!("{FRAME_NAME}: {place}: {message}"));
    match column {
        Some(c) => to_py_at(&err, c),
        None => to_py(&err),
    }
}

/// One cell of an object column of a frame.
fn frame_cell(obj: &Bound<'_, PyAny>) -> PyResult<trackopt::Cell> {
    use trackopt::Cell;
    if obj.is_none() {
        return Ok(Cell::Missing);
    }
    let type_name = obj.get_type().name()?.to_string();
    if obj.is_instance_of::<pyo3::types::PyBool>() || type_name == "bool" || type_name == "bool_" {
        return Ok(Cell::Other("a boolean".into()));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Cell::Text(obj.extract()?));
    }
    if obj.is_instance_of::<pyo3::types::PyInt>() || (obj.hasattr("__index__")? && obj.hasattr("dtype")?) {
        let i = obj.call_method0("__index__")?;
        return Ok(match i.extract::<i64>() {
            Ok(n) => Cell::Integer(n),
            Err(_) => Cell::Text(i.str()?.to_string()),
        });
    }
    if type_name == "NAType" || type_name == "NaTType" {
        return Ok(Cell::Missing);
    }
    if obj.is_instance_of::<pyo3::types::PyFloat>() || obj.hasattr("dtype")? {
        if let Ok(x) = obj.extract::<f64>() {
            return Ok(if x.is_nan() { Cell::Missing } else { Cell::Number(x) });
        }
    }
    Ok(Cell::Other(format!("a {type_name}")))
}

/// The results of `map_units`, column by column (the package's `trackopt.map_units` adds them to
/// the frame) and the plantation's summary.
type UnitsColumns<'py> = Bound<'py, PyDict>;

/// The native `map_units` (the package's `trackopt.map_units` takes the frame apart): the frame's
/// column `names` in order (a GeoDataFrame's geometry column left out), each column's values
/// (`columns`: a float64 array, or an object array), its `index` (for messages), and for a
/// GeoDataFrame (`geo`) each row's geometry as WKB bytes (None: missing) in CRS `crs` (an
/// authority string such as `EPSG:32647`, None: the frame has none); for a plain frame, `crs` is
/// the CRS of its `WKT` column (as `--crs`). The checks and the numbers are `trackopt map
/// --units`'s ([`trackopt::map_frame`]). The GIL is released
/// while the units are computed; Ctrl-C stops it (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (problem, design, names, columns, index, rows, unit_field, geo, geometry, geometry_column, crs, samples, seed, confidence))]
#[allow(clippy::too_many_arguments)]
fn map_units_columns<'py>(
    py: Python<'py>,
    problem: &PyProblem,
    design: Option<&Bound<'py, PyAny>>,
    names: Vec<String>,
    columns: Vec<Bound<'py, PyAny>>,
    index: Bound<'py, PyAny>,
    rows: usize,
    unit_field: Option<String>,
    geo: bool,
    geometry: Option<Vec<Option<Bound<'py, pyo3::types::PyBytes>>>>,
    geometry_column: Option<String>,
    crs: Option<String>,
    samples: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    confidence: f64,
) -> PyResult<UnitsColumns<'py>> {
    use trackopt::{Cells, Crs, Frame, FrameColumn, FrameShapes};
    let file = Path::new(FRAME_NAME);
    let out_of_range = || {
        let shown = samples.str().map(|s| excerpt(&s.to_string_lossy())).unwrap_or_default();
        problem_error_at(
            "samples",
            format!("samples = {shown} is outside the allowed range [1, {}]", trackopt::MAX_SAMPLES),
        )
    };
    let samples = match whole_arg("samples", Some(samples), u64::MAX) {
        Ok(Some(n)) if (1..=trackopt::MAX_SAMPLES as u64).contains(&n) => n as usize,
        Ok(_) => return Err(out_of_range()),
        Err(e) if e.is_instance_of::<ProblemError>(py) => return Err(out_of_range()),
        Err(e) => return Err(e),
    };
    let seed = whole_arg("seed", Some(seed), u64::MAX)?.unwrap_or(trackopt::DEFAULT_SEED);
    if trackopt::check_confidence(confidence).is_err() {
        return Err(problem_error_at(
            "confidence",
            format!("confidence = {confidence} is outside the allowed range (0, 1]"),
        ));
    }
    let (p, slip) = with_design(problem, design, None)?;
    // The design is refused before the frame is read (as `trackopt map --units`).
    p.design.with_sprocket_resolved().check().map_err(|e| to_py(&Error::model(&p.file, e)))?;
    if names.len() != columns.len() {
        return Err(PyValueError::new_err("names and columns differ in length"));
    }
    let kinds =
        trackopt::frame_columns(&names, unit_field.as_deref(), geo, file).map_err(|e| frame_error(&e, &index))?;
    // The cells of the columns read: float64 arrays as they are, object arrays cell by cell.
    let arrays: Vec<Option<PyReadonlyArray1<'py, f64>>> = columns
        .iter()
        .zip(&kinds)
        .map(|(c, k)| if *k == FrameColumn::Other { None } else { c.extract::<PyReadonlyArray1<'py, f64>>().ok() })
        .collect();
    let mut cells: Vec<Option<Cells>> = Vec::with_capacity(names.len());
    for ((c, k), a) in columns.iter().zip(&kinds).zip(&arrays) {
        cells.push(match (k, a) {
            (FrameColumn::Other, _) => None,
            (_, Some(a)) => Some(Cells::Numbers(a.as_slice().map_err(|e| PyValueError::new_err(e.to_string()))?)),
            (_, None) => Some(Cells::Objects(c.try_iter()?.map(|o| frame_cell(&o?)).collect::<PyResult<_>>()?)),
        });
    }
    let layer_crs = crs.as_deref().map(Crs::of_name);
    let shapes = if geo {
        let g = geometry.as_ref().ok_or_else(|| PyValueError::new_err("a GeoDataFrame needs its geometry"))?;
        FrameShapes::Geo {
            wkb: g.iter().map(|b| b.as_ref().map(|b| b.as_bytes())).collect(),
            column: geometry_column.unwrap_or_else(|| "geometry".into()),
            crs: layer_crs,
        }
    } else {
        if let Some(c) = &crs {
            Crs::of_flag(c).map_err(|_| {
                problem_error_at(
                    "crs",
                    format!(
                        "crs `{}`: give an EPSG code, e.g. EPSG:32647 (UTM 47N) or EPSG:4326 (lon/lat)",
                        excerpt(c)
                    ),
                )
            })?;
        }
        FrameShapes::Table { crs: layer_crs }
    };
    let frame = Frame { names, cells, rows, unit_field, shapes };
    let opts = trackopt::FrameOptions { samples, seed, confidence };
    // Reading (geometry validation included) and the draws, all with the GIL released.
    let run = run_controlled(py, false, |c| trackopt::map_frame(&p, slip, &frame, file, &opts, c))?;
    // Every error of this run is of the frame (a row's, named by its index label) or a stop.
    let m = run.map_err(|e| frame_error(&e, &index))?;
    let out = PyDict::new(py);
    let col = |f: fn(&trackopt::UnitResult) -> f64| PyArray1::from_vec(py, m.units.iter().map(f).collect());
    out.set_item("area_ha", PyArray1::from_vec(py, m.area_ha.iter().map(|a| a.unwrap_or(f64::NAN)).collect()))?;
    out.set_item("area_source", &m.area_source)?;
    out.set_item("p_go", col(|r| r.p_go))?;
    out.set_item("p_go_low", col(|r| r.p_go_low))?;
    out.set_item("p_go_high", col(|r| r.p_go_high))?;
    out.set_item("go_at_mean", PyArray1::from_vec(py, m.units.iter().map(|r| r.go_at_mean).collect()))?;
    out.set_item("most_broken", m.units.iter().map(|r| r.most_broken).collect::<Vec<_>>())?;
    out.set_item("most_broken_share", col(|r| r.most_broken_share))?;
    let summary = PyDict::new(py);
    summary.set_item("samples", samples)?;
    summary.set_item("seed", seed)?;
    summary.set_item("confidence", confidence)?;
    summary.set_item("p_go_level", trackopt::P_GO_LEVEL)?;
    summary.set_item("go_rule", &m.go_rule)?;
    summary.set_item("slip", m.slip)?;
    summary.set_item("area_go_share", m.area_go_share)?;
    summary.set_item("area_go_share_low", m.area_go_share_low)?;
    summary.set_item("area_mean_p_go", m.area_mean_p_go)?;
    out.set_item("summary", summary)?;
    Ok(out)
}

/// The design fields `evaluate_many` takes: a list of dicts with `name`, `integer`, and for the
/// fields of the model's domain `min` and `max` (else None).
#[pyfunction]
fn design_fields(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for f in trackopt::column_fields() {
        let d = PyDict::new(py);
        d.set_item("name", f.name)?;
        d.set_item("integer", f.integer)?;
        d.set_item("min", f.range.map(|r| r.0))?;
        d.set_item("max", f.range.map(|r| r.1))?;
        out.append(d)?;
    }
    Ok(out)
}

/// The feasibility tolerance and the row scale of a limit, as trackopt judges every limit: a
/// value `v` keeps `max` when `v <= max + tol * row_scale(max)` (and `min` likewise).
#[pyfunction]
fn feasibility_tolerance() -> f64 {
    trackopt::FEASIBILITY_TOL
}

/// The message for a name that is not a design field: "did you mean" when one is near, then
/// every valid field ([`trackopt::unknown_field_message`]).
#[pyfunction]
fn unknown_field_message(name: &str) -> String {
    tidy(&trackopt::unknown_field_message(name))
}

/// The scale of a limit's constraint row: |limit|, or 0.01 for a zero limit.
#[pyfunction]
fn row_scale(limit: f64) -> f64 {
    trackopt::row_scale(limit)
}

/// The bundled problems: a list of dicts with `name` and `file` (relative to the folder
/// `init` writes) ([`trackopt::bundled_problems`]).
#[pyfunction]
fn bundled_problems(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for b in trackopt::bundled_problems() {
        let d = PyDict::new(py);
        d.set_item("name", b.name)?;
        d.set_item("file", b.file)?;
        out.append(d)?;
    }
    Ok(out)
}

/// Writes the bundled problems and their data into `folder` (`problems/`, `data/`) and returns
/// the paths written ([`trackopt::write_bundled`]).
#[pyfunction]
#[pyo3(signature = (folder, overwrite=false))]
fn write_bundled(folder: PathBuf, overwrite: bool) -> PyResult<Vec<PathBuf>> {
    trackopt::write_bundled(&folder, overwrite).map_err(|e| to_py(&e))
}

/// trackopt's native module; `import trackopt` is the package to use.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("ProblemError", m.py().get_type::<ProblemError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyProblem>()?;
    m.add_function(wrap_pyfunction!(evaluate_one, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_many_columns, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(go_map, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(metrics, m)?)?;
    m.add_function(wrap_pyfunction!(design_fields, m)?)?;
    m.add_function(wrap_pyfunction!(feasibility_tolerance, m)?)?;
    m.add_function(wrap_pyfunction!(row_scale, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_problems, m)?)?;
    m.add_function(wrap_pyfunction!(write_bundled, m)?)?;
    m.add_function(wrap_pyfunction!(unknown_field_message, m)?)?;
    m.add_function(wrap_pyfunction!(p_go_columns, m)?)?;
    m.add_function(wrap_pyfunction!(map_units_columns, m)?)?;
    Ok(())
}
