//! The lithography outputs' plan (GDSII mask, two-photon job), resolved before anything is
//! written: a design that does not fit GDSII coordinates, a block smaller than one pitch, an
//! overlap larger than the block, a field beyond the objective or a feature below the
//! design's process is refused by the evaluation, so `--dry-run` refuses it exactly as the
//! build does. `build::litho` then streams the planned files.

use crate::design::Design;
use crate::geometry::layout::Layout;
use crate::geometry::outline::OutlinePolygon;
use crate::io::gds::{GdsError, GdsPlan};
use crate::io::gwl::{GwlError, GwlInput, GwlJob};
use crate::model::{InputError, LithoSettings, TwoPhotonSettings};

use super::EvaluateError;

type Error = EvaluateError;

/// The planned outputs.
pub struct LithoPlan {
    /// The GDSII mask, when asked.
    pub gds: Option<GdsPlan>,
    /// The two-photon job, when asked.
    pub gwl: Option<GwlJob>,
    /// The GDSII settings.
    pub settings: LithoSettings,
    /// The two-photon settings.
    pub two_photon: TwoPhotonSettings,
}

fn input_err(e: InputError) -> Error {
    EvaluateError::Input(e)
}

/// Planning writes nothing: an I/O error of the GDSII or GWL planner is a bug, reported as such.
fn gds_err(e: GdsError) -> Error {
    match e {
        GdsError::Input(i) => input_err(i),
        GdsError::Io(s) => EvaluateError::Planner {
            what: "collimator.gds",
            message: s.to_string(),
        },
    }
}

fn gwl_err(e: GwlError) -> Error {
    match e {
        GwlError::Input(i) => input_err(i),
        GwlError::Io(s) => EvaluateError::Planner {
            what: "gwl/",
            message: s.to_string(),
        },
    }
}

/// `SOURCE_DATE_EPOCH`, when set to an integer.
fn source_date_epoch() -> Option<i64> {
    std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
}

/// Plans the GDSII and/or GWL outputs of a flat plate; nothing is written.
pub fn plan(
    design: &Design,
    layout: &Layout,
    outline: &OutlinePolygon,
    gds: bool,
    gwl: bool,
) -> Result<LithoPlan, Error> {
    let c = &design.collimator;
    let settings = design.litho.unwrap_or_default();
    let two_photon = design.two_photon.unwrap_or_default();
    if (gds || gwl) && c.bend_radius.is_some() {
        return Err(input_err(InputError::new(
            "collimator.bend_radius",
            crate::units::format_length(c.bend_radius.unwrap_or(0.0)),
            "GDSII masks and two-photon jobs describe the flat plate: remove the bend for --format gds/gwl (bend the part after fabrication)",
        )));
    }
    // The design's own process must be able to make the features the files ask for.
    if let Some(choice) = &design.process {
        let limits = choice.limits();
        let a = c.hole_width();
        let fmt = crate::units::format_length;
        let mut need: Vec<(&str, f64, &crate::fab::Limit, &str)> = Vec::new();
        if let (true, Some(m)) = (gds, &limits.mask) {
            need.push(("collimator.pitch", a, &m.min_feature, "hole a"));
            need.push(("collimator.wall", c.wall, &m.min_space, "wall g"));
        }
        if gwl && choice.preset == crate::fab::Preset::TwoPhoton {
            need.push(("collimator.pitch", a, &limits.min_hole, "hole a"));
            need.push(("collimator.wall", c.wall, &limits.min_wall, "wall g"));
        }
        for (field, v, lim, what) in need {
            if v < lim.value * (1.0 - crate::fab::REL_TOL) {
                return Err(input_err(InputError::new(
                    field,
                    fmt(if field == "collimator.wall" {
                        c.wall
                    } else {
                        c.pitch
                    }),
                    format!(
                        "{what} = {} is below the minimum feature {} of {} ({})",
                        fmt(v),
                        fmt(lim.value),
                        choice.preset.title(),
                        lim.source.label()
                    ),
                )));
            }
        }
    }
    let gds_plan = if gds {
        let input = crate::io::gds::GdsInput {
            name: &design.name,
            layout,
            outline,
            border: c.border,
            height: c.height,
            wall: c.wall,
            alpha_deg: c.alpha_deg,
        };
        Some(
            GdsPlan::new(
                &input,
                &crate::io::gds::options(&settings, source_date_epoch()),
            )
            .map_err(gds_err)?,
        )
    } else {
        None
    };
    let gwl_job = if gwl {
        let input = GwlInput {
            name: &design.name,
            layout,
            outline,
            height: c.height,
        };
        Some(GwlJob::plan(&input, &two_photon).map_err(gwl_err)?)
    } else {
        None
    };
    Ok(LithoPlan {
        gds: gds_plan,
        gwl: gwl_job,
        settings,
        two_photon,
    })
}
