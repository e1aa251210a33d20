//! An inverse-design problem, its solution, and the names its messages use.
//!
//! # Design
//!
//! Every quantity of a [`Problem`] is optional ("not given"); [`Labels`] carries the names
//! of the quantities so that the same solver reports command-line flags or design-file
//! paths.

/// Names used for the quantities in messages: flags on the command line, field paths in a
/// design file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Labels {
    /// α.
    pub alpha: &'static str,
    /// H.
    pub height: &'static str,
    /// w.
    pub pitch: &'static str,
    /// g.
    pub wall: &'static str,
    /// L.
    pub light_gathering: &'static str,
    /// f.
    pub transmission: &'static str,
    /// Minimum wall.
    pub min_wall: &'static str,
    /// Bend radius.
    pub bend_radius: &'static str,
}

impl Labels {
    /// Command-line flag names.
    pub const CLI: Labels = Labels {
        alpha: "--alpha",
        height: "--height",
        pitch: "--pitch",
        wall: "--wall",
        light_gathering: "--light-gathering",
        transmission: "--transmission",
        min_wall: "--min-wall",
        bend_radius: "--bend-radius",
    };
    /// Design-file field paths.
    pub const DESIGN: Labels = Labels {
        alpha: "collimator.alpha",
        height: "collimator.height",
        pitch: "collimator.pitch",
        wall: "collimator.wall",
        light_gathering: "light_gathering",
        transmission: "transmission",
        min_wall: "min_wall",
        bend_radius: "collimator.bend_radius",
    };
}

/// An inverse-design problem; `None` means "not given". Lengths in mm, α in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Target collimation angle, degrees.
    pub alpha_deg: Option<f64>,
    /// Height H.
    pub height: Option<f64>,
    /// Pitch w.
    pub pitch: Option<f64>,
    /// Wall g.
    pub wall: Option<f64>,
    /// Target light gathering L = (NA·f)² (exact convention, no rounding).
    pub light_gathering: Option<f64>,
    /// Target transmitted fraction f (Eq. 5).
    pub transmission: Option<f64>,
    /// Smallest wall allowed (with α and H: the design with the most light).
    pub min_wall: Option<f64>,
    /// Signed bend radius r; `None` when flat.
    pub bend_radius: Option<f64>,
    /// Names for messages.
    pub labels: Labels,
}

impl Problem {
    /// A problem with nothing given, labelled with command-line flag names.
    pub fn new() -> Self {
        Problem {
            alpha_deg: None,
            height: None,
            pitch: None,
            wall: None,
            light_gathering: None,
            transmission: None,
            min_wall: None,
            bend_radius: None,
            labels: Labels::CLI,
        }
    }
}

impl Default for Problem {
    fn default() -> Self {
        Self::new()
    }
}

/// A solved geometry.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// H, mm.
    pub height: f64,
    /// w, mm.
    pub pitch: f64,
    /// g, mm.
    pub wall: f64,
    /// α of the result by Eq. 1 (with curvature), degrees.
    pub alpha_deg: f64,
    /// Which of `height`, `pitch`, `wall` were computed.
    pub solved: Vec<&'static str>,
    /// How the result was found, one sentence.
    pub method: String,
}
