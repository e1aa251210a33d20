//! `soller solve`: inverse design. Finds the dimensions that give a target collimation angle
//! (and light gathering, transmission, or the most light under a minimum wall), then prints
//! the solved dimensions and the full optics of the result.
//!
//! With `--design FILE` the file's alpha/height/pitch/wall, bend radius, outline width,
//! lattice and optics settings are the inputs; flags given as well replace or add to them.

use std::path::PathBuf;

use super::optics::{
    HoleArg, bend_context, opt_positive, opt_radius, parse_list, parse_wall_index, print_report,
    ranged_length,
};
use crate::evaluate::{Assessment, Collimation, Verdicts};
use crate::fab::{Preset, ProcessChoice};
use crate::model::{Collimator, Lattice, Outline, TwoPhotonSettings, default_border};
use crate::optics::{self, HoleShape, OpticsInput};
use crate::solve::{self, Candidate, Judged, Problem, SolveReport, Verdict, WaveVerdict};
use crate::units;
use crate::wave::{Regime, WallIndex};

/// Arguments of `soller solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Design file (JSON) whose given quantities are the inputs; flags override them.
    #[arg(long, value_name = "FILE")]
    pub design: Option<PathBuf>,
    /// Target collimation angle α (Eq. 1), with unit (e.g. "15.19 deg").
    #[arg(long, value_name = "ANGLE", allow_hyphen_values = true)]
    pub alpha: Option<String>,
    /// Height H, with unit.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub height: Option<String>,
    /// Pitch w = hole + wall, with unit.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub pitch: Option<String>,
    /// Wall thickness g, with unit.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub wall: Option<String>,
    /// Target light gathering L = (NA·f)² (Eq. 6, exact; a plain number); needs --alpha, --wall.
    #[arg(long, value_name = "NUMBER", allow_hyphen_values = true)]
    pub light_gathering: Option<String>,
    /// Target transmitted fraction f = (w − g)/(2w) (Eq. 5, a plain number); needs --alpha, --wall.
    #[arg(long, value_name = "NUMBER", allow_hyphen_values = true)]
    pub transmission: Option<String>,
    /// Thinnest wall the process allows; with --alpha and --height gives the most light.
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub min_wall: Option<String>,
    /// Signed bend radius of the LC side (positive convex, negative concave).
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub bend_radius: Option<String>,
    /// Width W along the bend, for β = W·κ (Eq. 2).
    #[arg(long, value_name = "LENGTH", allow_hyphen_values = true)]
    pub width: Option<String>,
    /// Hole shape [default: square, or the design's lattice].
    #[arg(long, value_enum)]
    pub hole: Option<HoleArg>,
    /// Wavelength for the diffraction check; repeatable [default: 450, 550, 650 nm].
    #[arg(long = "wavelength", value_name = "LENGTH", allow_hyphen_values = true)]
    pub wavelengths: Vec<String>,
    /// Emitter distance from the LC plane; repeatable [default: 3 cm, 13 cm].
    #[arg(long = "distance", value_name = "LENGTH", allow_hyphen_values = true)]
    pub distances: Vec<String>,
    /// Fabrication process whose limits constrain the solution (fdm, sla, polyjet,
    /// two-photon, deep-xray, uv-mask) [default: the design file's process section, if any].
    /// Every dimension not given is searched within the process's limits and each candidate
    /// judged by the full verdict (fabrication, collimation by the wave model where geometry
    /// fails): the passing design with the most effective light wins, or the error names the
    /// limits that conflict. Without --design's outline the footprint and write time are
    /// checked for one cell only (said in the output).
    #[arg(long, value_name = "NAME")]
    pub process: Option<String>,
    /// Complex refractive index of the walls for the wave model, n+κi [default: the design's
    /// optics.wall_index, else 1.5+0.05i, black resin].
    #[arg(long, value_name = "N+Ki", allow_hyphen_values = true)]
    pub wall_index: Option<String>,
    /// Refuse a solution that is not in the geometric regime at every wavelength (Fresnel
    /// number a²/(λH) below the geometric threshold, or a wave warning): exit code 2.
    #[arg(long)]
    pub require_geometric: bool,
    /// The dimension to solve for (height, pitch or wall): dropped from the inputs, whether
    /// the design file gives it or not. Without it, a flag that over-determines the design
    /// (e.g. --alpha on a file that gives α, H, w and g) re-solves the first of pitch, height,
    /// wall that the command line does not give.
    #[arg(long, value_name = "DIM", value_enum)]
    pub solve_for: Option<SolveFor>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Radiation (a --design with a `radiation` section): the septa whose shortest septal
    /// path transmits this fraction, e.g. "5%" or "0.05" (hole and length kept).
    #[arg(long, value_name = "FRACTION")]
    pub penetration: Option<String>,
    /// Radiation: a geometric resolution target R_g (FWHM) at --at; solves the hole length.
    #[arg(long, value_name = "LENGTH")]
    pub resolution: Option<String>,
    /// Radiation: the source distance of --resolution from the collimator's source-side face
    /// (default: the design's first radiation distance).
    #[arg(long, value_name = "LENGTH")]
    pub at: Option<String>,
    /// Radiation: with --resolution, choose the hole too, for the best efficiency (septa from
    /// --penetration, default 5 %).
    #[arg(long)]
    pub best_efficiency: bool,
}

/// A dimension `--solve-for` can name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SolveFor {
    /// The plate height H.
    Height,
    /// The pitch w (hole + wall).
    Pitch,
    /// The wall thickness g.
    Wall,
}

impl SolveFor {
    fn key(self) -> &'static str {
        match self {
            SolveFor::Height => "height",
            SolveFor::Pitch => "pitch",
            SolveFor::Wall => "wall",
        }
    }

    /// Whether the command line gives this dimension.
    fn given(self, args: &SolveArgs) -> bool {
        match self {
            SolveFor::Height => args.height.is_some(),
            SolveFor::Pitch => args.pitch.is_some(),
            SolveFor::Wall => args.wall.is_some(),
        }
    }

    fn clear(self, p: &mut Problem) {
        match self {
            SolveFor::Height => p.height = None,
            SolveFor::Pitch => p.pitch = None,
            SolveFor::Wall => p.wall = None,
        }
    }
}

/// Applies `--solve-for`, or picks the dimension to re-solve when a flag over-determines a
/// design file; returns the note that says so.
fn choose_solved(args: &SolveArgs, p: &mut Problem) -> Result<Option<String>, crate::Error> {
    if let Some(d) = args.solve_for {
        if d.given(args) {
            return Err(crate::model::InputError {
                field: "--solve-for".into(),
                value: d.key().into(),
                limit: format!(
                    "--{} is also given; drop it or solve for another dimension",
                    d.key()
                ),
            }
            .into());
        }
        d.clear(p);
        return Ok(Some(format!("{} solved (--solve-for)", d.key())));
    }
    let overrides = args.alpha.is_some()
        || args.height.is_some()
        || args.pitch.is_some()
        || args.wall.is_some();
    let full = p.alpha_deg.is_some() && p.height.is_some() && p.pitch.is_some() && p.wall.is_some();
    if args.design.is_none() || !overrides || !full {
        return Ok(None);
    }
    let Some(d) = [SolveFor::Pitch, SolveFor::Height, SolveFor::Wall]
        .into_iter()
        .find(|d| !d.given(args))
    else {
        return Ok(None);
    };
    d.clear(p);
    Ok(Some(format!(
        "{} re-solved: the command line overrides the design file (--solve-for picks another)",
        d.key()
    )))
}

/// What the candidates of a solve are judged with: everything of the design but H, w, g.
struct Judge<'a> {
    args: &'a SolveArgs,
    bend_radius: Option<f64>,
    width: Option<f64>,
    hole: HoleShape,
    lattice: Lattice,
    wavelengths: Vec<f64>,
    distances: Vec<f64>,
    wall_index: WallIndex,
    /// The design's outline and border; `None`: no outline known.
    outline: Option<(Outline, f64)>,
    two_photon: TwoPhotonSettings,
    process: Option<ProcessChoice>,
}

/// A candidate's optics and its assessment.
type Evaluated = (optics::OpticsReport, Assessment);

impl Judge<'_> {
    /// The candidate as a collimator: the design's outline, or (none known) a nominal outline
    /// of one cell, w × w without border, which the output labels.
    fn collimator(&self, c: &Candidate, alpha_deg: f64) -> Collimator {
        let (outline, border) = self.outline.unwrap_or((
            Outline::Rectangle {
                width: c.pitch,
                depth: c.pitch,
            },
            0.0,
        ));
        Collimator {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            alpha_deg,
            lattice: self.lattice,
            outline,
            border,
            bend_radius: self.bend_radius,
        }
    }

    /// The optics report and the one verdict ([`crate::evaluate::assess`]) of a candidate.
    fn evaluate(&self, c: &Candidate) -> Result<Evaluated, crate::Error> {
        let input = OpticsInput {
            height: c.height,
            pitch: c.pitch,
            wall: c.wall,
            bend_radius: self.bend_radius,
            width: self.width,
            hole: self.hole,
            wavelengths: self.wavelengths.clone(),
            distances: self.distances.clone(),
        };
        let report = optics::report_with_wall(&input, self.wall_index)
            .map_err(|e| bend_context(e, "--bend-radius", &self.args.bend_radius))?;
        let assessment = crate::evaluate::assess(
            &self.collimator(c, report.alpha_deg),
            self.process.as_ref(),
            &self.two_photon,
            report.light_gathering,
            &crate::evaluate::wave_samples(&report),
        );
        Ok((report, assessment))
    }

    /// The search's view of a candidate's assessment (read, not recomputed).
    fn judge(&self, c: &Candidate, preset: Preset) -> Result<Judged<Evaluated>, crate::Error> {
        let (report, a) = self.evaluate(c)?;
        let fabrication = a.fabrication.get(preset).cloned().ok_or_else(|| {
            solve::SolveError::NoSolution(format!(
                "internal: the verdict has no check of {}",
                preset.key()
            ))
        })?;
        let collimation = match a.verdicts.collimation {
            Collimation::Geometric => WaveVerdict::Geometric,
            Collimation::Wave => WaveVerdict::Wave,
            Collimation::Fails => WaveVerdict::Fails,
            Collimation::Unverified => WaveVerdict::Unverified,
        };
        Ok(Judged {
            verdict: Verdict {
                passes: a.verdicts.passes,
                fabricable: a.verdicts.fabricable,
                collimation,
                light_effective: a.verdicts.light_gathering_effective,
                fabrication,
                wave_note: wave_note(&report),
            },
            extra: (report, a),
        })
    }
}

/// The wave figures of the rows that are not geometric, one phrase each; empty when all are.
fn wave_note(r: &optics::OpticsReport) -> String {
    r.wave
        .iter()
        .filter(|w| w.regime != Regime::Geometric)
        .map(|w| {
            format!(
                "λ = {} nm{}: {}, N_F = {}, T(0) = {} ({})",
                units::round_sig(w.wavelength_nm, 6),
                w.direction.map_or(String::new(), |d| format!(" {d}")),
                w.regime.as_str(),
                units::round_sig(w.fresnel_number, 3),
                units::round_sig(w.transmission_normal, 3),
                w.source
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The note when no outline is known.
const NOMINAL_OUTLINE: &str = "no outline known (give --design with one): the verdicts were computed on a nominal outline of one cell (w × w, no border), so the footprint, the mask field and the two-photon write time were checked for a single cell only, a bound every real part must meet, not the part";

/// Solves the problem the flags (and design file) describe and builds the report.
pub fn report_for_args(args: &SolveArgs) -> Result<SolveReport<Verdicts>, crate::Error> {
    let mut p = Problem::new();
    let mut width = None;
    let mut hole = HoleShape::Square;
    let mut lattice = None;
    let mut wavelengths = optics::DEFAULT_WAVELENGTHS.to_vec();
    let mut distances = optics::DEFAULT_DISTANCES.to_vec();
    let mut process = None;
    let mut outline = None;
    let mut two_photon = TwoPhotonSettings::default();
    let mut wall_index = WallIndex::BLACK_RESIN;
    if let Some(path) = &args.design {
        let f = crate::design::load_file(path)?;
        crate::design::check_name(&f.name)?;
        let inp = crate::design::collimator_inputs(&f.collimator)?;
        p.alpha_deg = inp.alpha_deg;
        p.height = inp.height;
        p.pitch = inp.pitch;
        p.wall = inp.wall;
        p.bend_radius = inp.bend_radius;
        width = inp.outline.map(|o| o.bend_width());
        if let Some(o) = inp.outline {
            let border = match &f.collimator.border {
                Some(t) => units::parse_positive_length("collimator.border", &t.0)?,
                None => default_border(&o),
            };
            outline = Some((o, border));
        }
        if let Some(pf) = &f.process {
            process = Some(crate::design::resolve_process(pf)?);
            if let Some(t) = &pf.two_photon {
                two_photon = crate::design::litho::resolve_two_photon(t)?;
            }
        }
        hole = inp.lattice.hole_shape();
        lattice = Some(inp.lattice);
        if let Some(o) = &f.optics {
            if let Some(ws) = &o.wavelengths {
                wavelengths = ws
                    .iter()
                    .enumerate()
                    .map(|(i, t)| ranged_length(&format!("optics.wavelengths[{i}]"), &t.0))
                    .collect::<Result<_, _>>()?;
            }
            if let Some(t) = &o.wall_index {
                wall_index = WallIndex::parse("optics.wall_index", t)?;
            }
            if let Some(ds) = &o.distances {
                distances = ds
                    .iter()
                    .enumerate()
                    .map(|(i, t)| ranged_length(&format!("optics.distances[{i}]"), &t.0))
                    .collect::<Result<_, _>>()?;
            }
        }
    }
    if let Some(s) = &args.alpha {
        p.alpha_deg = Some(units::parse_collimation_angle_deg("--alpha", s)?);
    }
    if let Some(v) = opt_positive("--height", &args.height)? {
        p.height = Some(v);
    }
    if let Some(v) = opt_positive("--pitch", &args.pitch)? {
        p.pitch = Some(v);
    }
    if let Some(v) = opt_positive("--wall", &args.wall)? {
        p.wall = Some(v);
    }
    if let Some(v) = opt_positive("--min-wall", &args.min_wall)? {
        p.min_wall = Some(v);
    }
    if let Some(s) = &args.light_gathering {
        p.light_gathering = Some(units::parse_number("--light-gathering", s)?);
    }
    if let Some(s) = &args.transmission {
        p.transmission = Some(units::parse_number("--transmission", s)?);
    }
    if let Some(v) = opt_radius("--bend-radius", &args.bend_radius)? {
        p.bend_radius = Some(v);
    }
    if let Some(v) = opt_positive("--width", &args.width)? {
        width = Some(v);
    }
    if let Some(h) = args.hole {
        hole = h.into();
    }
    if let Some(w) = parse_list("--wavelength", &args.wavelengths)? {
        wavelengths = w;
    }
    if let Some(d) = parse_list("--distance", &args.distances)? {
        distances = d;
    }
    if let Some(w) = parse_wall_index(&args.wall_index)? {
        wall_index = w;
    }
    let solved_note = choose_solved(args, &mut p)?;
    if let (Some(w), Some(g)) = (p.pitch, p.wall)
        && g >= w
    {
        return Err(crate::model::InputError {
            field: "--wall".into(),
            value: units::format_length(g),
            limit: format!("must be less than --pitch = {}", units::format_length(w)),
        }
        .into());
    }
    if let Some(name) = &args.process {
        process = Some(ProcessChoice::preset(crate::fab::Preset::parse(
            "--process",
            name,
        )?));
    }
    let judge = Judge {
        args,
        bend_radius: p.bend_radius,
        width,
        hole,
        lattice: lattice.unwrap_or(match hole {
            HoleShape::Hexagon => Lattice::Hexagonal,
            HoleShape::Square | HoleShape::Circle => Lattice::Square,
        }),
        wavelengths,
        distances,
        wall_index,
        outline,
        two_photon,
        process: process.clone(),
    };
    let optics_context = |e: crate::Error| match e {
        crate::Error::Solve(solve::SolveError::Optics(oe)) => {
            bend_context(oe, "--bend-radius", &args.bend_radius)
        }
        other => other,
    };
    let (sol, report, assessment, mut notes, fabrication) = match &process {
        Some(choice) => {
            let preset = choice.preset;
            // The optics need every emitter above the plate.
            let nearest = judge
                .distances
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            let why = format!(
                "the nearest emitter distance {} (--distance) must exceed the plate height",
                units::format_length(nearest)
            );
            let cap = nearest.is_finite().then_some((nearest, why.as_str()));
            let found = solve::search(
                &p,
                &choice.limits(),
                preset.title(),
                cap,
                |c: &Candidate| judge.judge(c, preset),
            )
            .map_err(optics_context)?;
            let (report, assessment) = found.judged.extra;
            let check = found.judged.verdict.fabrication;
            (found.solution, report, assessment, found.notes, Some(check))
        }
        None => {
            let sol = solve::solve(&p).map_err(|e| optics_context(e.into()))?;
            let (report, assessment) = judge.evaluate(&Candidate {
                height: sol.height,
                pitch: sol.pitch,
                wall: sol.wall,
            })?;
            (sol, report, assessment, Vec::new(), None)
        }
    };
    if judge.outline.is_none() {
        notes.push(NOMINAL_OUTLINE.to_string());
    }
    if args.require_geometric && !report.is_geometric() {
        let first = report
            .wave_warnings
            .first()
            .cloned()
            .unwrap_or_else(|| "not geometric".into());
        return Err(crate::model::InputError {
            field: "--require-geometric".into(),
            value: format!(
                "H = {}, w = {}, g = {}",
                units::format_length(sol.height),
                units::format_length(sol.pitch),
                units::format_length(sol.wall)
            ),
            limit: format!("the solution is not geometric: {first}"),
        }
        .into());
    }
    let mut out = SolveReport::new(&sol, report);
    if let Some(n) = solved_note {
        out.method.push_str("; ");
        out.method.push_str(&n);
    }
    if let Some(check) = fabrication {
        out.method.push_str("; ");
        out.method.push_str(&check.summary);
        out.fabrication = Some(check);
    }
    out.outline_checked = judge.outline.is_some();
    out.verdicts = Some(assessment.verdicts());
    out.notes = notes;
    Ok(out)
}

/// Renders the solve table: the solved dimensions, then the optics table.
pub fn render_table(r: &SolveReport<Verdicts>) -> String {
    let mark = |name: &str| {
        if r.solved.contains(&name) {
            "  (solved)"
        } else {
            ""
        }
    };
    let verdict = r.verdicts.as_ref().map_or(String::new(), |v| {
        format!(
            "verdict: {}; effective L = {}\n",
            v.sentence(),
            v.light_gathering_effective
                .map_or("unverified".to_string(), |l| units::format_sig(l, 6)),
        )
    });
    let notes: String = r.notes.iter().map(|n| format!("note: {n}\n")).collect();
    format!(
        "height H = {}{}\npitch  w = {}{}\nwall   g = {}{}\nmethod: {}\n{verdict}{notes}\n{}",
        units::format_length(r.height_mm),
        mark("height"),
        units::format_length(r.pitch_mm),
        mark("pitch"),
        units::format_length(r.wall_mm),
        mark("wall"),
        r.method,
        optics::render_table(&r.optics)
    )
}

/// Runs `soller solve`; returns the exit code on success.
pub fn run(args: &SolveArgs) -> Result<u8, crate::Error> {
    if args.penetration.is_some() || args.resolution.is_some() || args.best_efficiency {
        return run_radiation(args);
    }
    let r = report_for_args(args)?;
    // Not geometric: say so on stderr too (the JSON carries `wave_warnings`).
    for w in &r.optics.wave_warnings {
        eprintln!("warning: {w}");
    }
    print_report(&r, || render_table(&r), args.json)?;
    Ok(0)
}

/// The radiation targets: parse the flags, solve in [`crate::evaluate::radiation`], print.
fn run_radiation(args: &SolveArgs) -> Result<u8, crate::Error> {
    use crate::evaluate::radiation::{Target, solve_radiation};
    let Some(path) = &args.design else {
        return Err(crate::design::DesignError::Incomplete(
            "--penetration and --resolution need --design with a radiation section".into(),
        )
        .into());
    };
    let design = crate::design::load(path)?;
    let penetration = args
        .penetration
        .as_ref()
        .map(|p| units::parse_fraction("--penetration", p))
        .transpose()?;
    let resolution = args
        .resolution
        .as_ref()
        .map(|r| units::parse_positive_length("--resolution", r))
        .transpose()?;
    let at = match &args.at {
        Some(a) => units::parse_length("--at", a)?,
        None => design
            .radiation
            .as_ref()
            .and_then(|r| r.distances_mm.first().copied())
            .unwrap_or(crate::radiation::DEFAULT_DISTANCE),
    };
    if at < 0.0 {
        return Err(crate::model::InputError::new(
            "--at",
            args.at.clone().unwrap_or_default(),
            "must not be negative",
        )
        .into());
    }
    let target = match (resolution, args.best_efficiency) {
        (Some(fwhm), true) => Target::BestEfficiency {
            fwhm,
            at,
            penetration: penetration.unwrap_or(0.05),
        },
        (Some(fwhm), false) if penetration.is_none() => Target::Resolution { fwhm, at },
        (None, false) if penetration.is_some() => Target::Penetration(penetration.unwrap_or(0.05)),
        (None, true) => {
            return Err(crate::design::DesignError::Incomplete(
                "--best-efficiency needs --resolution".into(),
            )
            .into());
        }
        _ => {
            return Err(crate::design::DesignError::Incomplete(
                "give --penetration or --resolution (both only with --best-efficiency)".into(),
            )
            .into());
        }
    };
    let sol = solve_radiation(&design, target)?;
    let table = || {
        format!(
            "height L = {}\nhole   d = {}\nwall   t = {}\npitch  w = {}\nmethod: {}\n\n{}",
            units::format_length(sol.height_mm),
            units::format_length(sol.hole_mm),
            units::format_length(sol.wall_mm),
            units::format_length(sol.pitch_mm),
            sol.method,
            crate::radiation::render_table(&sol.radiation)
        )
    };
    print_report(&sol, table, args.json)?;
    Ok(0)
}
