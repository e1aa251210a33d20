//! Design reports: `report.html` (self-contained: inline CSS and SVG, images as data URIs,
//! no scripts, no network) and its Markdown twin `report.md`, with the figures also written
//! as SVG files under `figures/` (which the Markdown links to).
//!
//! # Design
//!
//! * [`context`](mod@context) computes everything a template may show into one serialisable
//!   [`ReportContext`]: formatted tables (each optics row with its equation and unit), the
//!   fabrication checks, the figures as SVG strings, mesh statistics when a build summary is
//!   given, and the list of assumptions. Templates only lay it out.
//! * Templates are minijinja (Jinja2 syntax). The built-in ones are compiled into the binary
//!   from `templates/`; [`Templates::from_path`] loads a user's directory or single file.
//!   HTML templates auto-escape; SVG strings are marked `|safe` in the template. Markdown
//!   templates get a `md` filter that escapes table cells.
//! * The figures are hand-built SVG ([`svg`], [`plots`]) carrying their data as `data-*`
//!   attributes, so tests read the plotted values back from the file.
//! * Deterministic: no dates, no host names; the same design and summary give identical bytes.
//!   The PSFs are simulated at 101 × 101 pixels so that a report costs well under a second.

pub mod camera;
pub mod context;
pub mod explore;
pub mod plots;
pub mod preview;
pub mod svg;
pub mod wave;

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::build::camera::CameraOutputs;
use crate::build::{AttachInput, Attached, Attachment, Kind, LcFigures, StageError, Summary};
use crate::design::Design;
use crate::optics::OpticsError;
use crate::psf::PsfError;

pub use context::{
    DesignRow, DiffractionRow, FabCheckRow, FabRow, Figure, FileRow, LcSection, MeshStats,
    OpticsRow, PsfRow, ReportContext, assumptions, context,
};

/// The built-in HTML template (`templates/report.html.j2`).
pub const HTML_TEMPLATE: &str = include_str!("../../templates/report.html.j2");
/// The built-in Markdown template (`templates/report.md.j2`).
pub const MD_TEMPLATE: &str = include_str!("../../templates/report.md.j2");

/// Errors of report rendering.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A template has a syntax error or failed to render.
    #[error("template {template}: {message}")]
    Template {
        /// The template file (or built-in name).
        template: String,
        /// minijinja's message, with the line.
        message: String,
    },
    /// A template path is not usable.
    #[error("--template {path}: {message}")]
    TemplatePath {
        /// The path given.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The design's optics are undefined.
    #[error(transparent)]
    Optics(#[from] OpticsError),
    /// The design could not be evaluated.
    #[error(transparent)]
    Evaluate(Box<crate::evaluate::EvaluateError>),
    /// A PSF of the report could not be simulated or encoded.
    #[error(transparent)]
    Psf(#[from] PsfError),
    /// A JSON value of the report could not be serialised.
    #[error("report JSON: {0}")]
    Json(String),
    /// Writing the report's files failed.
    #[error(transparent)]
    Stage(#[from] StageError),
    /// The 3D preview could not be rendered.
    #[error("3D preview: {0}")]
    Preview(#[from] preview::PreviewError),
}

impl ReportError {
    /// True when the user can fix this (a template of theirs, a design whose optics are
    /// undefined): exit code 2.
    pub fn is_input_error(&self) -> bool {
        match self {
            ReportError::Template { .. }
            | ReportError::TemplatePath { .. }
            | ReportError::Optics(_) => true,
            ReportError::Evaluate(e) => matches!(
                **e,
                crate::evaluate::EvaluateError::Input(_)
                    | crate::evaluate::EvaluateError::Optics(_)
                    | crate::evaluate::EvaluateError::Design(_)
            ),
            ReportError::Psf(e) => matches!(e, PsfError::OutOfRange { .. }),
            ReportError::Preview(preview::PreviewError::Geometry(e)) => e.is_input_error(),
            ReportError::Json(_) | ReportError::Stage(_) | ReportError::Preview(_) => false,
        }
    }

    /// The process exit code: 2 for input the user must change, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        if self.is_input_error() { 2 } else { 1 }
    }

    /// The evaluation's error, its optics error kept as such.
    pub fn evaluate(e: crate::evaluate::EvaluateError) -> Self {
        match e {
            crate::evaluate::EvaluateError::Optics(o) => ReportError::Optics(o),
            other => ReportError::Evaluate(Box::new(other)),
        }
    }
}

/// The templates to render: `None` uses the built-in one.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Templates {
    /// HTML template source and its name.
    pub html: Option<(String, String)>,
    /// Markdown template source and its name.
    pub md: Option<(String, String)>,
}

impl Templates {
    /// Loads templates from a directory (its `report.html.j2` and/or `report.md.j2`; at least
    /// one must exist, the other stays built-in) or from one file (`*.html.j2`/`*.html` or
    /// `*.md.j2`/`*.md`).
    pub fn from_path(path: &Path) -> Result<Templates, ReportError> {
        let show = path.display().to_string();
        let read = |p: &Path| -> Result<(String, String), ReportError> {
            std::fs::read_to_string(p)
                .map(|s| (s, p.display().to_string()))
                .map_err(|e| ReportError::TemplatePath {
                    path: p.display().to_string(),
                    message: e.to_string(),
                })
        };
        if path.is_dir() {
            let h = path.join("report.html.j2");
            let m = path.join("report.md.j2");
            let t = Templates {
                html: if h.is_file() { Some(read(&h)?) } else { None },
                md: if m.is_file() { Some(read(&m)?) } else { None },
            };
            if t.html.is_none() && t.md.is_none() {
                return Err(ReportError::TemplatePath {
                    path: show,
                    message: "the folder has neither report.html.j2 nor report.md.j2".into(),
                });
            }
            return Ok(t);
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let stem = name
            .strip_suffix(".j2")
            .or_else(|| name.strip_suffix(".jinja"))
            .unwrap_or(&name);
        if stem.ends_with(".html") || stem.ends_with(".htm") {
            Ok(Templates {
                html: Some(read(path)?),
                md: None,
            })
        } else if stem.ends_with(".md") {
            Ok(Templates {
                html: None,
                md: Some(read(path)?),
            })
        } else {
            Err(ReportError::TemplatePath {
                path: show,
                message: "expected a folder, or a file named *.html.j2, *.html, *.md.j2 or *.md"
                    .into(),
            })
        }
    }
}

fn render_one(
    env: &mut minijinja::Environment<'_>,
    name: &str,
    shown: &str,
    source: &str,
    ctx: &minijinja::Value,
) -> Result<String, ReportError> {
    // The message names the line and, for an undefined variable (strict mode), the
    // variable: "line 2: undefined value: `x` is undefined". minijinja's own Display would
    // add "(in report.md.j2:2)", the internal name, where the user's file is already named.
    let err = |e: minijinja::Error| {
        let what = match e.detail() {
            Some(d) => format!("{}: {d}", e.kind()),
            None => e.kind().to_string(),
        };
        ReportError::Template {
            template: shown.to_string(),
            message: match e.line() {
                Some(l) => format!("line {l}: {what}"),
                None => what,
            },
        }
    };
    env.add_template_owned(name.to_string(), source.to_string())
        .map_err(err)?;
    let t = env.get_template(name).map_err(err)?;
    t.render(ctx).map_err(err)
}

/// Renders the report with `templates`: returns (HTML, Markdown).
pub fn render(ctx: &ReportContext, templates: &Templates) -> Result<(String, String), ReportError> {
    let mut env = minijinja::Environment::new();
    env.set_undefined_behavior(minijinja::UndefinedBehavior::Strict);
    env.add_filter("md", |s: String| -> String {
        s.replace('|', "\\|").replace('\n', " ")
    });
    let value = minijinja::Value::from(minijinja::value::Serde(ctx));
    let (hs, hn) = templates
        .html
        .clone()
        .unwrap_or_else(|| (HTML_TEMPLATE.to_string(), "built-in report.html.j2".into()));
    let (ms, mn) = templates
        .md
        .clone()
        .unwrap_or_else(|| (MD_TEMPLATE.to_string(), "built-in report.md.j2".into()));
    let html = render_one(&mut env, "report.html.j2", &hn, &hs, &value)?;
    let md = render_one(&mut env, "report.md.j2", &mn, &ms, &value)?;
    Ok((html, md))
}

/// The report's files in memory: `figures/*.svg`, `report.md` and `report.html`, in that
/// order. `build` is the build's summary (mesh and file statistics), `lc` its LC outputs.
pub fn render_files(
    design: &Design,
    build: Option<&Summary>,
    lc: Option<&LcFigures>,
    templates: &Templates,
) -> Result<Vec<Attached>, ReportError> {
    render_files_with_camera(design, build, lc, None, templates)
}

/// [`render_files`] with the Camera section of the build's camera simulation (its SSIM plot
/// also written as [`camera::SSIM_FILE`]).
pub fn render_files_with_camera(
    design: &Design,
    build: Option<&Summary>,
    lc: Option<&LcFigures>,
    cam: Option<&CameraOutputs>,
    templates: &Templates,
) -> Result<Vec<Attached>, ReportError> {
    let mut ctx = context(design, build, lc)?;
    ctx.camera = cam.map(camera::section);
    let (html, md) = render(&ctx, templates)?;
    let mut files = Vec::new();
    let camera_figure = ctx.camera.as_ref().map(|c| Figure {
        id: "fig-camera-ssim".into(),
        number: 0,
        title: String::new(),
        caption: String::new(),
        svg: c.ssim_svg.clone(),
        file: camera::SSIM_FILE.into(),
    });
    let sweep_figure = ctx
        .camera
        .as_ref()
        .filter(|c| !c.sweep_svg.is_empty())
        .map(|c| Figure {
            id: "fig-camera-sweep".into(),
            number: 0,
            title: String::new(),
            caption: String::new(),
            svg: c.sweep_svg.clone(),
            file: camera::SWEEP_FILE.into(),
        });
    for f in ctx
        .figures
        .iter()
        .chain(&camera_figure)
        .chain(&sweep_figure)
    {
        let mut text = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
        text.push_str(&f.svg);
        text.push('\n');
        files.push(Attached {
            path: f.file.clone(),
            bytes: text.into_bytes(),
            kind: kind_of(&f.file),
        });
    }
    for (path, text) in [("report.md", md), ("report.html", html)] {
        files.push(Attached {
            path: path.to_string(),
            bytes: text.into_bytes(),
            kind: kind_of(path),
        });
    }
    Ok(files)
}

fn kind_of(path: &str) -> Kind {
    let format = match Path::new(path).extension().and_then(|e| e.to_str()) {
        Some("html") => "design report (HTML, self-contained)",
        Some("md") => "design report (Markdown)",
        Some("svg") => "figure (SVG)",
        _ => "report file",
    };
    Kind {
        format,
        unit: "as labelled in the report",
    }
}

/// Writes the report of `design` alone (`soller report`) into `out_dir`, every file staged
/// and committed together; returns the paths. With an `lc` section, the LC drawings are
/// computed in memory. `template_dir` is a folder with `report.html.j2` and/or
/// `report.md.j2` (or one such file) replacing the built-in templates.
pub fn write_report(
    design: &Design,
    out_dir: &Path,
    template_dir: Option<&Path>,
) -> Result<Vec<PathBuf>, ReportError> {
    let templates = match template_dir {
        Some(p) => Templates::from_path(p)?,
        None => Templates::default(),
    };
    write_report_with(design, out_dir, &templates)
}

/// [`write_report`] with templates already loaded.
pub fn write_report_with(
    design: &Design,
    out_dir: &Path,
    templates: &Templates,
) -> Result<Vec<PathBuf>, ReportError> {
    let lc = design
        .lc
        .as_ref()
        .map(|lc| crate::build::lc::lc_figures(&design.name, lc));
    let files = render_files(design, None, lc.as_ref(), templates)?;
    let staged: Vec<(String, Vec<u8>, Kind)> = files
        .into_iter()
        .map(|f| (f.path, f.bytes, f.kind))
        .collect();
    crate::build::write_files(out_dir, &staged)?;
    Ok(staged.iter().map(|(p, _, _)| out_dir.join(p)).collect())
}

/// The report as a build attachment: `soller build` stages it with the meshes.
pub struct ReportAttachment {
    /// The templates to render with.
    pub templates: Templates,
}

impl Attachment for ReportAttachment {
    fn render(
        &self,
        input: &AttachInput<'_>,
    ) -> Result<Vec<Attached>, Box<dyn std::error::Error + Send + Sync>> {
        Ok(render_files_with_camera(
            input.design,
            Some(input.summary),
            input.lc,
            input.camera,
            &self.templates,
        )?)
    }
}
