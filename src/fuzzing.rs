//! The bodies of the fuzz targets, shared by `fuzz/` (cargo fuzz, libFuzzer) and
//! `tests/fuzz_targets.rs` (proptest inside `cargo test`, on stable Rust).
//!
//! # Design
//!
//! Each target takes arbitrary bytes, feeds them to one reader the command line uses, and
//! checks the properties every input must keep, whatever it is:
//!
//! * the reader returns; it never panics (the harness catches a panic as the failure);
//! * an error renders as exactly one non-empty line (the CLI prints it as `error: …`);
//! * what was accepted survives the next stage: a design resolves to finite dimensions and
//!   round-trips through [`Design::resolved_json`](crate::design::Design::resolved_json)
//!   to an identical [`Design`]; a length or angle written back with
//!   [`units::length_to_string`] parses to the identical `f64`; a mesh is accepted by the
//!   full validator without a panic, and an STL or 3MF written from it reads back identical.
//!
//! A broken property is returned as a [`Violation`], not raised: library code does not
//! panic. The fuzz targets turn a violation into a panic (so libFuzzer records the input);
//! the proptest run turns it into a failed case.
//!
//! The targets are deliberately the real entry points ([`crate::design::parse_str`],
//! [`crate::io::stl::parse_stl`], [`crate::io::glb::read_glb_bytes`],
//! [`crate::io::threemf::read_3mf_bytes`], the [`units`](mod@crate::units) parsers), so a crash found here is
//! a crash of `soller build`, `soller check` or a flag.

use std::fmt;
use std::io::Cursor;

use crate::design::Design;
use crate::mesh::IndexedMesh;
use crate::units;

/// A property an input broke: which one, and what was seen.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation(pub String);

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Violation {}

/// What a target returns: `Ok` when every property held.
pub type Verdict = Result<(), Violation>;

/// A fuzz target body.
pub type Target = fn(&[u8]) -> Verdict;

/// A unit parser of [`units`] (field, text → value).
type Parser = fn(&str, &str) -> Result<f64, units::UnitError>;

/// The longest input the targets read; longer inputs are cut (libFuzzer's default
/// `-max_len` is 4096; the cap keeps a proptest case fast).
pub const MAX_INPUT: usize = 1 << 20;

fn violation(what: impl Into<String>) -> Verdict {
    Err(Violation(what.into()))
}

/// An error message must be one non-empty line.
pub fn one_line(what: &str, message: &str) -> Verdict {
    if message.trim().is_empty() {
        return violation(format!("{what}: empty error message"));
    }
    if message.contains('\n') || message.contains('\r') {
        return violation(format!("{what}: error message spans lines: {message:?}"));
    }
    Ok(())
}

fn cut(data: &[u8]) -> &[u8] {
    &data[..data.len().min(MAX_INPUT)]
}

/// The design parser: text → [`Design`] (JSON, then every resolution rule), then the
/// resolved file back to the same design.
pub fn design(data: &[u8]) -> Verdict {
    let Ok(text) = std::str::from_utf8(cut(data)) else {
        return Ok(());
    };
    match crate::design::parse_str(text) {
        Err(e) => one_line("design", &e.to_string()),
        Ok(d) => design_accepted(&d),
    }
}

/// The properties of an accepted design: finite dimensions, a hole, the resolved file
/// round-trips.
pub fn design_accepted(d: &Design) -> Verdict {
    let c = &d.collimator;
    for (name, v) in [
        ("height", c.height),
        ("pitch", c.pitch),
        ("wall", c.wall),
        ("alpha", c.alpha_deg),
        ("border", c.border),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return violation(format!("accepted design has {name} = {v}"));
        }
    }
    if c.wall >= c.pitch {
        return violation(format!(
            "accepted design has wall {} ≥ pitch {}",
            c.wall, c.pitch
        ));
    }
    let json = match d.resolved_json() {
        Ok(j) => j.to_string(),
        Err(e) => return violation(format!("resolved_json failed: {e}")),
    };
    match crate::design::parse_str(&json) {
        Ok(again) if again == *d => Ok(()),
        Ok(again) => violation(format!(
            "resolved design does not round-trip:\n{d:?}\n{again:?}\nvia {json}"
        )),
        Err(e) => violation(format!("resolved design is refused: {e}\nvia {json}")),
    }
}

/// The unit parsers, on one string each: every parser either refuses it in one line or
/// gives a finite value that its writer gives back exactly.
pub fn units(data: &[u8]) -> Verdict {
    let Ok(s) = std::str::from_utf8(cut(data)) else {
        return Ok(());
    };
    let lengths: [(&str, Parser); 3] = [
        ("parse_length", units::parse_length),
        ("parse_positive_length", units::parse_positive_length),
        ("parse_nonzero_length", units::parse_nonzero_length),
    ];
    for (name, parse) in lengths {
        match parse("fuzz.length", s) {
            Err(e) => one_line(name, &e.to_string())?,
            Ok(v) => {
                if !v.is_finite() {
                    return violation(format!("{name}({s:?}) = {v}"));
                }
                let text = units::length_to_string(v);
                match units::parse_length("fuzz.length", &text) {
                    Ok(w) if w.to_bits() == v.to_bits() => {}
                    other => {
                        return violation(format!(
                            "{name}({s:?}) = {v:e}, written {text:?}, read back {other:?}"
                        ));
                    }
                }
            }
        }
    }
    let angles: [(&str, Parser); 2] = [
        ("parse_angle_deg", units::parse_angle_deg),
        (
            "parse_collimation_angle_deg",
            units::parse_collimation_angle_deg,
        ),
    ];
    for (name, parse) in angles {
        match parse("fuzz.angle", s) {
            Err(e) => one_line(name, &e.to_string())?,
            Ok(v) => {
                let text = units::angle_to_string(v);
                match units::parse_angle_deg("fuzz.angle", &text) {
                    Ok(w) if w.to_bits() == v.to_bits() && v.is_finite() => {}
                    other => {
                        return violation(format!(
                            "{name}({s:?}) = {v:e}, written {text:?}, read back {other:?}"
                        ));
                    }
                }
            }
        }
    }
    match units::parse_number("fuzz.number", s) {
        Err(e) => one_line("parse_number", &e.to_string()),
        Ok(v) if v.is_finite() => Ok(()),
        Ok(v) => violation(format!("parse_number({s:?}) = {v}")),
    }
}

/// The full validator must take any mesh a reader accepted (and say what is wrong with it),
/// with finite figures or none.
fn validate(what: &str, m: &IndexedMesh) -> Verdict {
    let r = crate::validate::check_mesh(m);
    if r.triangles != m.triangles.len() as u64 {
        return violation(format!(
            "{what}: validator counted {} triangles of {}",
            r.triangles,
            m.triangles.len()
        ));
    }
    for p in &r.problems {
        one_line(what, &p.to_string())?;
    }
    Ok(())
}

/// The STL reader (binary and ASCII); an accepted mesh is validated and written as binary
/// STL, which must read back identical (the reader's welding is idempotent).
pub fn stl(data: &[u8]) -> Verdict {
    let data = cut(data);
    let m = match crate::io::stl::parse_stl(data, "<fuzz.stl>") {
        Err(e) => return one_line("stl", &e.to_string()),
        Ok((m, _)) => m,
    };
    validate("stl", &m)?;
    let mut w = crate::io::stl::StlWriter::new(Vec::new());
    if let Err(e) = m.replay(&mut w) {
        return violation(format!("STL of an STL mesh: {e}"));
    }
    let bytes = w.into_inner();
    match crate::io::stl::parse_stl(&bytes, "<fuzz.stl again>") {
        Ok((again, _)) if again == m => Ok(()),
        Ok(_) => violation("stl: written and read again, the mesh differs"),
        Err(e) => violation(format!("stl: soller's own STL is refused: {e}")),
    }
}

/// The GLB reader; an accepted mesh is welded (as `soller check` does) and validated.
pub fn glb(data: &[u8]) -> Verdict {
    match crate::io::glb::read_glb_bytes(cut(data), "<fuzz.glb>") {
        Err(e) => one_line("glb", &e.to_string()),
        Ok(m) => {
            validate("glb", &m)?;
            validate("glb (welded)", &m.weld_by_position().0)
        }
    }
}

/// The 3MF reader; an accepted mesh is validated and written as 3MF (millimetres), which
/// must read back identical.
pub fn threemf(data: &[u8]) -> Verdict {
    let m = match crate::io::threemf::read_3mf_bytes(cut(data), "<fuzz.3mf>") {
        Err(e) => return one_line("3mf", &e.to_string()),
        Ok((m, _)) => m,
    };
    validate("3mf", &m)?;
    let mut w = crate::io::threemf::ThreeMfWriter::new(Cursor::new(Vec::new()), "fuzz");
    if let Err(e) = m.replay(&mut w) {
        return one_line("3mf writer", &e.to_string());
    }
    let bytes = match w.into_inner() {
        Ok(c) => c.into_inner(),
        Err(e) => return violation(format!("3mf writer: {e}")),
    };
    match crate::io::threemf::read_3mf_bytes(&bytes, "<fuzz.3mf again>") {
        Ok((again, _)) if again == m => Ok(()),
        Ok(_) => violation("3mf: written and read again, the mesh differs"),
        Err(e) => violation(format!("3mf: soller's own 3MF is refused: {e}")),
    }
}

/// Every target by name, as `fuzz/fuzz_targets/*.rs` and the corpus folders name them.
pub const TARGETS: [(&str, Target); 5] = [
    ("design", design),
    ("stl", stl),
    ("glb", glb),
    ("threemf", threemf),
    ("units", units),
];
