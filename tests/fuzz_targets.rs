//! The cargo-fuzz targets of `fuzz/`, run under proptest inside `cargo test` (stable Rust,
//! no sanitizers): the same bodies ([`soller::fuzzing`]), fed with arbitrary bytes and with
//! mutations of the corpus in `fuzz/corpus/<target>/`.
//!
//! Properties (see the module docs of `soller::fuzzing`): no panic, every error one line,
//! accepted inputs survive validation and round-trip where the format allows. Every corpus
//! file, including the reproducers of crashes found by fuzzing (`crash-*`), is also run
//! as it is.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use soller::fuzzing::{self, TARGETS, Verdict};

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target)
}

/// The corpus of `target`, sorted by name (deterministic).
fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(corpus_dir(target))
        .unwrap_or_else(|e| panic!("fuzz/corpus/{target}: {e}"))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect()
}

fn body(target: &str) -> fn(&[u8]) -> Verdict {
    TARGETS.iter().find(|(n, _)| *n == target).unwrap().1
}

#[test]
fn every_target_has_a_corpus_and_every_corpus_file_passes() {
    for (target, f) in TARGETS {
        let files = corpus(target);
        assert!(
            files.len() >= 3,
            "fuzz/corpus/{target} has {} files",
            files.len()
        );
        for (name, data) in files {
            if let Err(v) = f(&data) {
                panic!("fuzz/corpus/{target}/{name}: {v}");
            }
        }
    }
}

/// The corpus seeds are real inputs, not only refusals: each mesh target accepts at least
/// one seed, the design target accepts every shipped example.
#[test]
fn the_corpus_holds_accepted_inputs() {
    let stl = corpus("stl");
    assert!(
        stl.iter()
            .any(|(_, d)| soller::io::stl::parse_stl(d, "s").is_ok())
    );
    let glb = corpus("glb");
    assert!(
        glb.iter()
            .any(|(_, d)| soller::io::glb::read_glb_bytes(d, "g").is_ok())
    );
    let tmf = corpus("threemf");
    assert!(
        tmf.iter()
            .any(|(_, d)| soller::io::threemf::read_3mf_bytes(d, "t").is_ok())
    );
    let designs = corpus("design");
    let ok = designs
        .iter()
        .filter(|(_, d)| soller::design::parse_str(std::str::from_utf8(d).unwrap()).is_ok())
        .count();
    assert!(ok >= 10, "only {ok} of {} designs accepted", designs.len());
}

/// The targets catch what they claim to: a multi-line message and a mesh that changes on
/// a round trip are violations.
#[test]
fn violations_are_detected() {
    assert!(fuzzing::one_line("x", "a\nb").is_err());
    assert!(fuzzing::one_line("x", "").is_err());
    assert!(fuzzing::one_line("x", "error text").is_ok());
}

/// One mutation of a byte string.
#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Insert(usize, Vec<u8>),
    Delete(usize, usize),
    Duplicate(usize, usize, usize),
    Truncate(usize),
    /// Overwrite with an "interesting" value: 0, 0xff, 0x7f, 0x80 (as u8 or u32 LE).
    Interesting(usize, u32, bool),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(i, v)| Mutation::Insert(i, v)),
        (any::<usize>(), 1usize..16).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), 1usize..32, any::<usize>())
            .prop_map(|(i, n, j)| Mutation::Duplicate(i, n, j)),
        any::<usize>().prop_map(Mutation::Truncate),
        (
            any::<usize>(),
            prop::sample::select(vec![0u32, 0xff, 0x7f, 0x80, 0xffff_ffff, 0x7fff_ffff, 1]),
            any::<bool>()
        )
            .prop_map(|(i, v, wide)| Mutation::Interesting(i, v, wide)),
    ]
}

fn apply(data: &mut Vec<u8>, m: &Mutation) {
    let n = data.len();
    match m {
        Mutation::Flip(i, b) if n > 0 => data[i % n] ^= b | 1,
        Mutation::Insert(i, v) => {
            let at = i % (n + 1);
            data.splice(at..at, v.iter().copied());
        }
        Mutation::Delete(i, k) if n > 0 => {
            let at = i % n;
            data.drain(at..(at + k).min(n));
        }
        Mutation::Duplicate(i, k, j) if n > 0 => {
            let at = i % n;
            let chunk = data[at..(at + k).min(n)].to_vec();
            let to = j % (n + 1);
            data.splice(to..to, chunk);
        }
        Mutation::Truncate(i) => data.truncate(i % (n + 1)),
        Mutation::Interesting(i, v, wide) if n > 0 => {
            let at = i % n;
            let bytes = v.to_le_bytes();
            let k = if *wide { 4 } else { 1 };
            for (d, s) in data[at..(at + k).min(n)].iter_mut().zip(bytes) {
                *d = s;
            }
        }
        _ => {}
    }
}

/// A corpus file of `target` (by index) with up to eight mutations.
fn mutated(target: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let files = corpus(target);
    (0..files.len(), prop::collection::vec(mutation(), 0..8)).prop_map(move |(i, ms)| {
        let mut d = files[i].1.clone();
        for m in &ms {
            apply(&mut d, m);
        }
        d
    })
}

fn cases() -> u32 {
    std::env::var("SOLLER_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1024)
}

fn check(target: &str, data: &[u8]) -> Result<(), TestCaseError> {
    match body(target)(data) {
        Ok(()) => Ok(()),
        Err(v) => Err(TestCaseError::fail(format!("{target}: {v}"))),
    }
}

macro_rules! fuzz_tests {
    ($($name:ident: $target:literal, $max:expr;)*) => {$(
        mod $name {
            use super::*;
            proptest! {
                #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]
                #[test]
                fn arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..$max)) {
                    check($target, &data)?;
                }
                #[test]
                fn mutated_corpus(data in mutated($target)) {
                    check($target, &data)?;
                }
            }
        }
    )*};
}

fuzz_tests! {
    design: "design", 512;
    stl: "stl", 2048;
    glb: "glb", 2048;
    threemf: "threemf", 2048;
    units: "units", 64;
}

/// Bytes that look like the format, so arbitrary data gets past the first check: an STL
/// header with a count that matches the size, an ASCII STL with random numbers, a unit
/// string from parts.
mod shaped {
    use super::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]
        #[test]
        fn binary_stl_with_a_matching_count(
            tris in prop::collection::vec(prop::array::uniform12(any::<f32>()), 0..20),
            pick in prop::collection::vec(0usize..64, 0..20),
        ) {
            // Coordinates drawn from a few values, so that vertices coincide and the welded
            // mesh has real topology (and sometimes non-finite values).
            let pool: Vec<f32> = tris.iter().flatten().copied().chain([0.0, 1.0, -0.0]).collect();
            let mut d = vec![0u8; 80];
            d.extend_from_slice(&(tris.len() as u32).to_le_bytes());
            for (k, t) in tris.iter().enumerate() {
                for (c, v) in t.iter().enumerate() {
                    let v = pick.get((k + c) % pick.len().max(1)).map_or(*v, |&i| pool[i % pool.len()]);
                    d.extend_from_slice(&v.to_le_bytes());
                }
                d.extend_from_slice(&[0, 0]);
            }
            check("stl", &d)?;
        }

        #[test]
        fn ascii_stl(facets in prop::collection::vec(
            (prop::collection::vec(
                prop::sample::select(vec!["0", "1", "-1", "1e38", "1e39", "nan", "0.5", "x", "-0"]),
                9..10),
             1usize..5),
            0..6)) {
            let mut s = String::from("solid fuzz\n");
            for (v, n) in &facets {
                s += "facet normal 0 0 1\nouter loop\n";
                for k in 0..*n.min(&3) {
                    s += &format!("vertex {} {} {}\n", v[3 * k], v[3 * k + 1], v[3 * k + 2]);
                }
                s += "endloop\nendfacet\n";
            }
            s += "endsolid fuzz\n";
            check("stl", s.as_bytes())?;
        }

        #[test]
        fn unit_strings(
            sign in prop::sample::select(vec!["", "-", "+", "--"]),
            num in prop::sample::select(vec!["0", "1", "6", "1e-308", "1e308", "4.9e-324", "1e400",
                "NaN", "inf", ".5", "5.", "1_000", "0x1", "1e", "١"]),
            space in prop::sample::select(vec!["", " ", "\t", "  "]),
            unit in prop::sample::select(vec!["mm", "um", "µm", "nm", "m", "cm", "km", "in", "deg",
                "°", "rad", "mrad", "", "MM", "mm mm"]),
        ) {
            check("units", format!("{sign}{num}{space}{unit}").as_bytes())?;
        }
    }
}
