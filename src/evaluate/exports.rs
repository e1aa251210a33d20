//! The simulation exports' files (`--format gate,nexus,mcstas`): made here from the figures
//! and the placed lattice, once for the plan (their exact sizes) and once for the build,
//! which stages them (the text is small and cheap to make twice).
//!
//! A design without a `radiation` section is refused, before anything is written, with one
//! line naming `--format` (exit code 2, as every input error).

use crate::design::Design;
use crate::geometry::Placement;
use crate::model::{InputError, Lattice};
use crate::radiation::RadiationReport;
use crate::radiation::export::{self, Collimator, HoleRun};

use super::{EvaluateError, Format, Kind, Plan, PlannedFile};

/// The placed holes as runs of identical, evenly spaced rows (in lattice order): rows with
/// the same hole count and first abscissa, in arithmetic progression of the row index.
pub fn hole_runs(placement: &Placement) -> Vec<HoleRun> {
    let layout = &placement.layout;
    let lat = &layout.lattice;
    // Rows grouped by (count, first column's abscissa), in order of first appearance.
    let mut groups: Vec<((u64, i64), Vec<&crate::geometry::layout::Row>)> = Vec::new();
    for row in &layout.rows {
        let x0 = lat.centre(row.holes.0, row.j)[0];
        // Abscissae are multiples of half a pitch from the origin: a key exact to 1e-6 pitch.
        let key = (
            row.hole_count(),
            ((x0 - lat.origin[0]) / lat.pitch * 2e6).round() as i64,
        );
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(row),
            None => groups.push((key, vec![row])),
        }
    }
    let spacing = lat.row_spacing();
    let mut runs = Vec::new();
    for (_, rows) in groups {
        let mut k = 0;
        while k < rows.len() {
            let first = rows[k];
            let step = rows.get(k + 1).map_or(1, |r| r.j - first.j);
            let mut ny = 1;
            while rows
                .get(k + ny)
                .is_some_and(|r| r.j - rows[k + ny - 1].j == step)
            {
                ny += 1;
            }
            let c = lat.centre(first.holes.0, first.j);
            runs.push(HoleRun {
                x0: c[0],
                y0: c[1],
                dx: lat.pitch,
                dy: step as f64 * spacing,
                nx: first.hole_count(),
                ny: ny as u64,
            });
            k += ny;
        }
    }
    runs
}

/// The export files of `formats` (path, bytes, kind), in the order staged.
pub fn files(
    design: &Design,
    placement: &Placement,
    radiation: Option<&RadiationReport>,
    formats: &[Format],
) -> Result<Vec<(String, Vec<u8>, Kind)>, EvaluateError> {
    let asked: Vec<Format> = formats
        .iter()
        .copied()
        .filter(|f| f.is_simulation())
        .collect();
    let Some(first) = asked.first() else {
        return Ok(Vec::new());
    };
    let (Some(r), Some(settings)) = (radiation, design.radiation.as_ref()) else {
        return Err(InputError::new(
            "--format",
            format!("{first:?}").to_lowercase(),
            "the simulation exports (gate, nexus, mcstas) need a design with a radiation section",
        )
        .into());
    };
    let c = Collimator {
        name: &design.name,
        outline: design.collimator.outline,
        hexagonal: design.collimator.lattice == Lattice::Hexagonal,
        runs: hole_runs(placement),
        material: &settings.material,
    };
    let mut out = Vec::new();
    for f in asked {
        let kind = f.kind();
        match f {
            Format::Gate => out.push((
                f.file_name().to_string(),
                export::gate_python(&c, r).into_bytes(),
                kind,
            )),
            Format::Nexus => {
                out.push((
                    f.file_name().to_string(),
                    export::nexus_json(&c, r).into_bytes(),
                    kind,
                ));
                out.push((
                    "nexus/write_nxs.py".to_string(),
                    export::NEXUS_WRITER.as_bytes().to_vec(),
                    Kind {
                        format: "Python (h5py): NXcollimator.json to NeXus HDF5",
                        unit: "as the JSON",
                    },
                ));
            }
            _ => out.push((
                f.file_name().to_string(),
                export::mcstas_line(&c, r).into_bytes(),
                kind,
            )),
        }
    }
    Ok(out)
}

/// Adds the export files of `formats` to `plan` (exact sizes), before `design.json`, and
/// grows the `summary.json` estimate by their entries; refuses a design without a
/// `radiation` section.
pub fn plan(
    plan: &mut Plan,
    design: &Design,
    placement: &Placement,
    radiation: Option<&RadiationReport>,
    formats: &[Format],
) -> Result<(), EvaluateError> {
    let made = files(design, placement, radiation, formats)?;
    if made.is_empty() {
        return Ok(());
    }
    let planned: Vec<PlannedFile> = made
        .iter()
        .map(|(path, bytes, _)| PlannedFile {
            path: path.clone(),
            bytes: bytes.len() as u64,
            exact: true,
            refused: None,
        })
        .collect();
    // summary.json lists every file with its path, format, unit, size and SHA-256.
    let listed = 235 * planned.len() as u64;
    if let Some(s) = plan.files.iter_mut().find(|f| f.path == "summary.json") {
        s.bytes += listed;
    }
    plan.insert_before("design.json", planned);
    Ok(())
}
