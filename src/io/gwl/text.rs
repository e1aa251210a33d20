//! The GWL text: `job.gwl` (scan mode, power, speed, then one stage move and `include` per
//! visit) and each block file (per slice, the block's pattern with that slice's z).
//!
//! A block's points are the same on every slice, so each family's `x y ` text is formatted
//! once and copied with each slice's z.

use std::io::Write;

use super::pattern::Polyline;
use super::{GwlError, GwlJob, ScanMode};

impl GwlJob {
    pub(super) fn write_job<W: Write>(&self, out: W) -> Result<(), GwlError> {
        let mut o = std::io::BufWriter::new(out);
        let s = &self.settings;
        let st = &self.stats;
        writeln!(o, "% soller two-photon job: {}", self.name)?;
        writeln!(
            o,
            "% units: µm, µm/s; stage moves absolute, block coordinates relative to the stage"
        )?;
        writeln!(
            o,
            "% {} blocks of {:.4} × {:.4} µm (+{} µm overlap), {} interior blocks share block_interior.gwl",
            st.blocks, st.block_um[0], st.block_um[1], s.overlap_um, st.interior_blocks
        )?;
        writeln!(
            o,
            "% {} slices of {:.4} µm, hatch {} µm; path {:.1} µm; estimated write time {:.1} s",
            st.slices, st.slice_um, s.hatch_um, st.path_length_um, st.write_time_s
        )?;
        writeln!(
            o,
            "{}",
            match s.scan_mode {
                ScanMode::Galvo => "GalvoScanMode",
                ScanMode::Piezo => "PiezoScanMode",
            }
        )?;
        writeln!(o, "ContinuousMode")?;
        writeln!(o, "PowerScaling 1.0")?;
        writeln!(o, "LaserPower {}", s.laser_power)?;
        writeln!(o, "ScanSpeed {}", s.scan_speed_um_s)?;
        writeln!(o, "FindInterfaceAt {}", s.find_interface_at_um)?;
        for v in &self.visits {
            writeln!(o, "StageGotoX {:.4}", v.at[0])?;
            writeln!(o, "StageGotoY {:.4}", v.at[1])?;
            writeln!(o, "include {}", self.files[v.file].0)?;
        }
        o.flush()?;
        Ok(())
    }

    pub(super) fn write_block<W: Write>(&self, i: usize, out: W) -> Result<(), GwlError> {
        let mut o = std::io::BufWriter::with_capacity(1 << 16, out);
        let (name, pat, _) = &self.files[i];
        writeln!(
            o,
            "% {name}: coordinates in µm relative to the stage position"
        )?;
        // The points are the same on every slice: format "x y " once, then copy it with
        // each slice's z.
        let render = |lines: &[Polyline]| -> (Vec<u8>, Vec<(usize, usize)>) {
            let mut text = Vec::new();
            let mut spans = Vec::new();
            for l in lines {
                let start = spans.len();
                for p in l {
                    let a = text.len();
                    // Writing into a Vec cannot fail.
                    let _ = write!(text, "{:.4} {:.4} ", p[0], p[1]);
                    spans.push((a, text.len()));
                }
                spans.push((start, usize::MAX)); // end of a trajectory
            }
            (text, spans)
        };
        let families = [
            render(&pat.contours),
            render(&pat.hatch_x),
            render(&pat.hatch_y),
        ];
        for (k, &z) in self.slices.iter().enumerate() {
            writeln!(o, "% slice {k} z = {z:.4}")?;
            let zs = format!("{z:.4}\n");
            for &f in pat.order(k) {
                let (text, spans) = &families[f];
                for &(a, b) in spans {
                    if b == usize::MAX {
                        o.write_all(b"Write\n")?;
                    } else {
                        o.write_all(&text[a..b])?;
                        o.write_all(zs.as_bytes())?;
                    }
                }
            }
        }
        o.flush()?;
        Ok(())
    }
}
