//! `soller._soller`: the extension module under the Python package `soller` (python/soller/).
//!
//! # Design
//!
//! A thin front end: every function parses, calls the library, and renders, nothing more.
//! - Designs cross as their JSON text (the document as written), parsed here by
//!   [`soller::design`], so a Python design is validated by the very code the CLI reads files
//!   with, and its errors name the same key paths.
//! - Keyword arguments cross as a command line (`["psf", "<design>", "--distance", "30 mm"]`),
//!   parsed by [`soller::cli::parse_command`] into the CLI's own `Args`, so that every flag,
//!   default, unit parser, range check and message is the CLI's. The pure-Python layer turns
//!   `distance="30 mm"` (or `30.0`, in mm) into `--distance "30 mm"`.
//! - Results that the CLI prints as JSON come back as that JSON text (the same serde
//!   serialisation, `float_roundtrip` on both sides), and Python's `json.loads` makes the dict:
//!   equal to the CLI's key for key and value for value by construction.
//! - Arrays (PSF images, camera images, the transport matrix) come back as numpy arrays.
//! - Every call that computes releases the GIL (`Python::detach`), so Python threads run
//!   soller calls in parallel.
//! - An error whose CLI exit code is 2 (bad input) raises `DesignError` (a `ValueError`) with
//!   the CLI's one-line message; others raise `SollerError` (a `RuntimeError`).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use soller::cli::Command;
use soller::design::Design;

create_exception!(
    soller,
    DesignError,
    PyValueError,
    "Bad input: a design field, an argument or an input file. The message is the CLI's one \
     line, naming the field, the value and the limit."
);
create_exception!(
    soller,
    SollerError,
    PyRuntimeError,
    "A failure that is not bad input (an I/O error, a failed check of soller's own output)."
);

/// Maps a library error to the Python exception of its CLI exit code.
fn py_err(e: soller::Error) -> PyErr {
    if e.exit_code() == 2 {
        DesignError::new_err(e.to_string())
    } else {
        SollerError::new_err(e.to_string())
    }
}

/// Bad input found by the bindings themselves (a command line that is not the one expected).
fn input_err(field: &str, value: &str, limit: &str) -> PyErr {
    py_err(soller::model::InputError::new(field, value, limit).into())
}

type Res<T> = Result<T, soller::Error>;

/// Parses and resolves a design's JSON text; `source` names it in messages.
fn design_of(text: &str, source: &str) -> Res<Design> {
    Ok(soller::design::resolve(&soller::design::parse_file(
        text, source,
    )?)?)
}

/// Pretty JSON as the CLI prints it.
fn json<T: serde::Serialize>(what: &'static str, v: &T) -> Res<String> {
    let b = soller::build::json_bytes(what, v)?;
    Ok(String::from_utf8_lossy(&b).into_owned())
}

fn parse(args: Vec<String>) -> PyResult<Command> {
    soller::cli::parse_command(args).map_err(|e| py_err(e.into()))
}

/// Runs the soller command line `argv` (program name first) in this process, exactly as the
/// binary does, and returns its exit code.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> u8 {
    py.detach(|| soller::cli::main_with(argv))
}

/// The resolved design as JSON text (every quantity with its unit).
#[pyfunction]
fn resolved(py: Python<'_>, text: &str, source: &str) -> PyResult<String> {
    py.detach(|| -> Res<String> {
        let d = design_of(text, source)?;
        let v = d
            .resolved_json()
            .map_err(|e| soller::build::StageError::Io {
                path: "resolved design".into(),
                source: std::io::Error::other(e),
            })?;
        json("resolved design", &v)
    })
    .map_err(py_err)
}

/// `soller optics --design F --json`, as text.
#[pyfunction]
fn optics(py: Python<'_>, text: &str, source: &str) -> PyResult<String> {
    py.detach(|| -> Res<String> {
        let d = design_of(text, source)?;
        let f = soller::evaluate::figures(&d)?;
        let v = f.optics_json().map_err(|e| soller::build::StageError::Io {
            path: "optics".into(),
            source: std::io::Error::other(e),
        })?;
        json("optics", &v)
    })
    .map_err(py_err)
}

/// The whole evaluation: figures, fabrication, verdicts, warnings, and the build's plan
/// (`build --dry-run --json`) with its refusal. `args` is a `build` command line.
#[pyfunction]
fn evaluate(py: Python<'_>, text: &str, source: &str, args: Vec<String>) -> PyResult<String> {
    let Command::Build(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a build command line"));
    };
    py.detach(|| -> Res<String> {
        let d = design_of(text, source)?;
        let opts = soller::cli::build::options(&d, &a)?;
        let camera = soller::cli::build::camera_options(&a, &d);
        let (ev, refusal) =
            soller::cli::build::evaluation(&d, &opts, !a.no_report, camera.as_ref())?;
        let verdicts = ev.figures.assessment.verdicts();
        let v = serde_json::json!({
            "name": ev.figures.name,
            "optics": ev.figures.optics_json().ok(),
            "fabrication": ev.figures.assessment.fabrication,
            "sentence": verdicts.sentence(),
            "verdicts": verdicts,
            "warnings": ev.figures.warnings,
            "plan": ev.statement(),
            "refused": refusal.err().map(|e| e.to_string()),
        });
        json("evaluation", &v)
    })
    .map_err(py_err)
}

/// `soller solve … --json`, as text. `args` is the solve command line.
#[pyfunction]
fn solve(py: Python<'_>, args: Vec<String>) -> PyResult<String> {
    let Command::Solve(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a solve command line"));
    };
    py.detach(|| -> Res<String> {
        let r = soller::cli::solve::report_for_args(&a)?;
        json("solve", &r)
    })
    .map_err(py_err)
}

/// `soller wave … --json`, as text.
#[pyfunction]
fn wave(py: Python<'_>, args: Vec<String>) -> PyResult<String> {
    let Command::Wave(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a wave command line"));
    };
    py.detach(|| -> Res<String> {
        let r = soller::cli::wave::report_for_args(&a)?;
        json("wave", &r)
    })
    .map_err(py_err)
}

/// The PSF of `soller psf`: (irradiance image N×N in W/mm², visibility image, pixel size mm,
/// profile rows (x mm, irradiance, visibility) as an M×3 array, psf.json's text).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn psf<'py>(
    py: Python<'py>,
    text: &str,
    source: &str,
    args: Vec<String>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    f64,
    Bound<'py, PyArray2<f64>>,
    String,
)> {
    let Command::Psf(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a psf command line"));
    };
    let (p, stats) = py
        .detach(|| -> Res<_> {
            let d = design_of(text, source)?;
            let (p, _distance) = soller::cli::psf::simulate(&d, &a)?;
            let stats = p
                .files()?
                .into_iter()
                .find(|(name, _)| *name == "psf.json")
                .map(|(_, b)| String::from_utf8_lossy(&b).into_owned())
                .unwrap_or_default();
            Ok((p, stats))
        })
        .map_err(py_err)?;
    let n = p.n;
    let image = p.irradiance.into_pyarray(py).reshape([n, n])?;
    let visibility = p.visibility.into_pyarray(py).reshape([n, n])?;
    let m = p.profile.len();
    let profile: Vec<f64> = p.profile.iter().flat_map(|&(x, e, v)| [x, e, v]).collect();
    let profile = profile.into_pyarray(py).reshape([m, 3])?;
    Ok((image, visibility, p.pixel, profile, stats))
}

/// The LC light-transport matrix T of `transport.mtx` in CSR form: (indptr, indices, data,
/// rows, columns).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn lc_transport<'py>(
    py: Python<'py>,
    text: &str,
    source: &str,
    pixels: usize,
) -> PyResult<(
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<f64>>,
    usize,
    usize,
)> {
    let t = py
        .detach(|| -> Res<_> {
            let d = soller::design::parse_lc_design(text, source)?;
            Ok(soller::lc::transport::film_transport(&d.lc, pixels))
        })
        .map_err(py_err)?;
    let (rows, cols) = (t.rows, t.cols());
    let indptr: Vec<i64> = t.row_ptr.iter().map(|&x| x as i64).collect();
    let indices: Vec<i64> = t.col.iter().map(|&x| i64::from(x)).collect();
    Ok((
        indptr.into_pyarray(py),
        indices.into_pyarray(py),
        t.val.into_pyarray(py),
        rows,
        cols,
    ))
}

/// The camera simulation: (camera.json's text, [(PNG name, N×N image)]).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn camera<'py>(
    py: Python<'py>,
    text: &str,
    source: &str,
    args: Vec<String>,
) -> PyResult<(String, Vec<(String, Bound<'py, PyArray2<f64>>)>)> {
    let Command::Camera(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a camera command line"));
    };
    let run = py
        .detach(|| -> Res<_> {
            let d = design_of(text, source)?;
            soller::cli::camera::simulate(&d, &a)
        })
        .map_err(py_err)?;
    let json_text = run
        .files
        .first()
        .map(|(_, b)| String::from_utf8_lossy(b).into_owned())
        .unwrap_or_default();
    let mut images = Vec::with_capacity(run.images.len());
    for (name, img) in run.images {
        let n = img.n;
        images.push((name, img.data.into_pyarray(py).reshape([n, n])?));
    }
    Ok((json_text, images))
}

/// The explore spec of a design text and an explore command line.
fn explore_spec(
    text: &str,
    source: &str,
    a: &soller::cli::explore::ExploreArgs,
) -> Res<soller::explore::Spec> {
    let file = soller::design::parse_file(text, source)?;
    let design = soller::design::resolve(&file)?;
    soller::cli::explore::spec(&file, &design, a)
}

fn explore_args(args: Vec<String>) -> PyResult<soller::cli::explore::ExploreArgs> {
    match parse(args)? {
        Command::Explore(a) => Ok(a),
        _ => Err(input_err(
            "arguments",
            "",
            "expected an explore command line",
        )),
    }
}

/// `explore.json` of the whole sweep, run here.
#[pyfunction]
fn explore(py: Python<'_>, text: &str, source: &str, args: Vec<String>) -> PyResult<String> {
    let a = explore_args(args)?;
    py.detach(|| -> Res<String> {
        let spec = explore_spec(text, source, &a)?;
        let e = soller::explore::explore(&spec).map_err(soller::cli::explore::error)?;
        json("explore.json", &e)
    })
    .map_err(py_err)
}

/// The number of rows the sweep finishes (the parts of a distributed sweep split them).
#[pyfunction]
fn explore_rows(py: Python<'_>, text: &str, source: &str, args: Vec<String>) -> PyResult<usize> {
    let a = explore_args(args)?;
    py.detach(|| -> Res<usize> {
        let spec = explore_spec(text, source, &a)?;
        let p = soller::explore::plan(&spec).map_err(soller::cli::explore::error)?;
        Ok(p.rows())
    })
    .map_err(py_err)
}

/// Rows `start..end` of the sweep, finished (JSON text of the rows): one part of a distributed
/// sweep, run on a worker.
#[pyfunction]
fn explore_part(
    py: Python<'_>,
    text: &str,
    source: &str,
    args: Vec<String>,
    start: usize,
    end: usize,
) -> PyResult<String> {
    let a = explore_args(args)?;
    py.detach(|| -> Res<String> {
        let spec = explore_spec(text, source, &a)?;
        let p = soller::explore::plan(&spec).map_err(soller::cli::explore::error)?;
        let rows = soller::explore::finish_rows(&spec, &p, start..end)
            .map_err(soller::cli::explore::error)?;
        json("rows", &rows)
    })
    .map_err(py_err)
}

/// `explore.json` assembled from the parts' rows (each the text of [`explore_part`]).
#[pyfunction]
fn explore_assemble(
    py: Python<'_>,
    text: &str,
    source: &str,
    args: Vec<String>,
    parts: Vec<String>,
) -> PyResult<String> {
    let a = explore_args(args)?;
    py.detach(|| -> Res<String> {
        let spec = explore_spec(text, source, &a)?;
        let p = soller::explore::plan(&spec).map_err(soller::cli::explore::error)?;
        let mut rows = Vec::new();
        for (i, part) in parts.iter().enumerate() {
            let mut r: Vec<soller::explore::Row> =
                soller::design::parse_json(part, &format!("part {i}"))?;
            rows.append(&mut r);
        }
        let e = soller::explore::assemble(&spec, p, rows).map_err(soller::cli::explore::error)?;
        json("explore.json", &e)
    })
    .map_err(py_err)
}

/// Builds the design as `soller build` does (files staged and renamed atomically); returns
/// summary.json's text. `args` is the build command line.
#[pyfunction]
fn build(py: Python<'_>, text: &str, source: &str, args: Vec<String>) -> PyResult<String> {
    let Command::Build(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a build command line"));
    };
    py.detach(|| -> Res<String> {
        let d = design_of(text, source)?;
        let opts = soller::cli::build::options(&d, &a)?;
        let outcome = soller::cli::build::build_design(&d, &a, &opts)?;
        json("summary.json", &outcome.summary)
    })
    .map_err(py_err)
}

/// `soller check FILE --json`: (the report's text, every check passed).
#[pyfunction]
fn check(py: Python<'_>, args: Vec<String>) -> PyResult<(String, bool)> {
    let Command::Check(a) = parse(args)? else {
        return Err(input_err("arguments", "", "expected a check command line"));
    };
    let outcome = py
        .detach(|| soller::cli::check::output(&a))
        .map_err(py_err)?;
    match outcome {
        soller::cli::check::Outcome::Refused(message) => Err(DesignError::new_err(message)),
        soller::cli::check::Outcome::Report { text, passed } => match text {
            Some(t) => Ok((t, passed)),
            None => Err(SollerError::new_err(
                "the check report could not be encoded as JSON",
            )),
        },
    }
}

/// The JSON Schema of the design format, as text.
#[pyfunction]
fn schema() -> PyResult<String> {
    let v = soller::design::schema::schema()
        .map_err(|e| SollerError::new_err(format!("schema: {e}")))?;
    json("schema", &v).map_err(py_err)
}

/// The extension module.
#[pymodule]
fn _soller(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DesignError", m.py().get_type::<DesignError>())?;
    m.add("SollerError", m.py().get_type::<SollerError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    m.add_function(wrap_pyfunction!(resolved, m)?)?;
    m.add_function(wrap_pyfunction!(optics, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(wave, m)?)?;
    m.add_function(wrap_pyfunction!(psf, m)?)?;
    m.add_function(wrap_pyfunction!(lc_transport, m)?)?;
    m.add_function(wrap_pyfunction!(camera, m)?)?;
    m.add_function(wrap_pyfunction!(explore, m)?)?;
    m.add_function(wrap_pyfunction!(explore_rows, m)?)?;
    m.add_function(wrap_pyfunction!(explore_part, m)?)?;
    m.add_function(wrap_pyfunction!(explore_assemble, m)?)?;
    m.add_function(wrap_pyfunction!(build, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    Ok(())
}
