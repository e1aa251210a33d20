//! Mutation suite of design files, through the real binary (issue 14, "Fuzzing").
//!
//! 2000 cases are generated deterministically (ChaCha8, fixed seed) from the shipped examples
//! and the test designs: values replaced by extremes (0, negatives, 1e-308, 1e308, NaN and
//! infinity words, 10¹² mm, 1 nm, denormals), lengths with the unit of another magnitude or
//! kind, wrong JSON types, huge and negative counts, missing, duplicated and unknown keys,
//! lattice and outline swapped or exchanged, and cut or garbled text. One to three mutations
//! per case.
//!
//! Every case runs `soller build CASE --out DIR --format stl --no-report --max-output 3MB`
//! into a fresh folder (the lithography, LC and radiation examples, whose full builds take
//! seconds in a debug build, run with `--dry-run` and no output bound); every fourth also `soller optics --design`, every
//! fourth (shifted) `soller solve --design`. Each command must answer within 20 s with
//!
//! * exit 0, leaving no `.soller-*.part` file, and — the validator's verdict on what passed
//!   validation — `soller check collimator.stl --expect-genus HOLES` on the written STL must
//!   pass too (exit 0); or
//! * exit 2 with exactly one line on stderr, starting `error: `, and nothing at all in the
//!   output folder.
//!
//! Anything else (a panic's 101, exit 1 from a failed mesh validation, a hang, a stray
//! file) is a bug of the source, not of the test. The cases that found one are kept in
//! [`REGRESSIONS`] and run first. The cases run on a pool of two threads; the test prints
//! its figures (cases, outcomes, wall time).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Map, Value};

const SEED: u64 = 0x5011_e414;
const CASES: usize = 2000;
const TIMEOUT: Duration = Duration::from_secs(20);
const THREADS: usize = 2;

fn soller() -> Command {
    Command::new(env!("CARGO_BIN_EXE_soller"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The base designs, sorted by path; `true` when a full build is too slow for the suite
/// (dry run instead).
fn bases() -> Vec<(String, Value, bool)> {
    let mut paths: Vec<PathBuf> = ["examples", "tests/designs"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root().join(d)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let name = p.file_stem().unwrap().to_string_lossy().into_owned();
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            // The radiation examples are clinical sizes (a 540 × 400 mm LEHR: 10⁵ holes).
            let slow = v.get("lc").is_some()
                || v.get("radiation").is_some()
                || name.starts_with("lithography");
            (name, v, slow)
        })
        .collect()
}

/// A step of a path into a JSON value.
#[derive(Debug, Clone)]
enum Seg {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[Seg]) -> Option<&'a mut Value> {
    let mut cur = v;
    for s in path {
        cur = match s {
            Seg::Key(k) => cur.as_object_mut()?.get_mut(k)?,
            Seg::Index(i) => cur.as_array_mut()?.get_mut(*i)?,
        };
    }
    Some(cur)
}

/// Every node's path (leaves and containers), depth first, in key order.
fn nodes(v: &Value, path: &mut Vec<Seg>, out: &mut Vec<(Vec<Seg>, bool)>) {
    let leaf = !(v.is_object() || v.is_array());
    out.push((path.clone(), leaf));
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                path.push(Seg::Key(k.clone()));
                nodes(c, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                path.push(Seg::Index(i));
                nodes(c, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

const EXTREME_LENGTHS: &[&str] = &[
    "0 mm",
    "-0 mm",
    "-1 mm",
    "-6 mm",
    "1e-308 mm",
    "1e308 mm",
    "4.9e-324 mm",
    "1e-9 mm",
    "0.5 nm",
    "1 nm",
    "1e-6 mm",
    "1e12 mm",
    "1.0000001e12 mm",
    "-1e12 mm",
    "1e13 mm",
    "10 m",
    "10.001 m",
    "99999 mm",
    "NaN mm",
    "nan",
    "inf mm",
    "-inf mm",
    "Infinity",
    "1e400 mm",
    "",
    "   ",
    "mm",
    "1 um",
    "10 um",
    "1 m",
    "0.001 um",
    "3.3 mm",
    "1.6 mm",
    "0.8 mm",
    "0.7999999999 mm",
    "1.5999999999 mm",
];

const WRONG_UNITS: &[&str] = &[
    "deg", "rad", "kg", "s", "", "MM", "mm2", "/mm", "%", "in", "ft", "µ", "nm nm",
];

fn wrong_type(rng: &mut ChaCha8Rng) -> Value {
    match rng.gen_range(0..9) {
        0 => Value::from(0),
        1 => Value::from(-1),
        2 => Value::from(1e308),
        3 => Value::from(true),
        4 => Value::Null,
        5 => Value::Array(vec![]),
        6 => Value::Object(Map::new()),
        7 => Value::from(6.0),
        _ => Value::from("string"),
    }
}

fn huge_count(rng: &mut ChaCha8Rng) -> Value {
    match rng.gen_range(0..8) {
        0 => Value::from(0),
        1 => Value::from(-1),
        2 => Value::from(1_000_000_000u64),
        3 => Value::from(4_294_967_296u64),
        4 => Value::from(u64::MAX),
        5 => Value::from(1e308),
        6 => Value::from(1e6),
        _ => Value::from(i64::MIN),
    }
}

/// `"6 mm"` with the unit replaced (a length in the wrong magnitude or not a length).
fn swap_unit(s: &str, rng: &mut ChaCha8Rng) -> String {
    let num: String = s
        .trim()
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E'))
        .collect();
    let num = if num.is_empty() { "6".into() } else { num };
    let unit = match rng.gen_range(0..3) {
        0 => ["nm", "um", "mm", "cm", "m"][rng.gen_range(0..5)],
        1 => WRONG_UNITS[rng.gen_range(0..WRONG_UNITS.len())],
        _ => ["deg", "mrad", "/mm", "1/cm"][rng.gen_range(0..4)],
    };
    format!("{num} {unit}")
}

/// The design as text, with the key at `dup` (if any) written twice (JSON allows it
/// syntactically; the format must refuse it).
fn to_text(v: &Value, dup: Option<&[Seg]>) -> String {
    fn write(v: &Value, here: &mut Vec<String>, dup: &Option<Vec<String>>, out: &mut String) {
        match v {
            Value::Object(m) => {
                out.push('{');
                let mut first = true;
                for (k, c) in m {
                    here.push(k.clone());
                    let times = if dup.as_ref() == Some(here) { 2 } else { 1 };
                    for _ in 0..times {
                        if !first {
                            out.push(',');
                        }
                        first = false;
                        out.push_str(&Value::from(k.as_str()).to_string());
                        out.push(':');
                        write(c, here, dup, out);
                    }
                    here.pop();
                }
                out.push('}');
            }
            Value::Array(a) => {
                out.push('[');
                for (i, c) in a.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    here.push(format!("[{i}]"));
                    write(c, here, dup, out);
                    here.pop();
                }
                out.push(']');
            }
            other => out.push_str(&other.to_string()),
        }
    }
    let dup = dup.map(|p| {
        p.iter()
            .map(|s| match s {
                Seg::Key(k) => k.clone(),
                Seg::Index(i) => format!("[{i}]"),
            })
            .collect::<Vec<_>>()
    });
    let mut out = String::new();
    write(v, &mut Vec::new(), &dup, &mut out);
    out
}

/// One mutation, applied to `v`; returns its description and, for a duplicated key, the
/// path to write twice.
fn mutate(v: &mut Value, rng: &mut ChaCha8Rng) -> (String, Option<Vec<Seg>>) {
    let mut all = Vec::new();
    nodes(v, &mut Vec::new(), &mut all);
    let leaves: Vec<&Vec<Seg>> = all.iter().filter(|(_, l)| *l).map(|(p, _)| p).collect();
    let members: Vec<&Vec<Seg>> = all
        .iter()
        .map(|(p, _)| p)
        .filter(|p| matches!(p.last(), Some(Seg::Key(_))))
        .collect();
    let pick_leaf = |rng: &mut ChaCha8Rng| leaves[rng.gen_range(0..leaves.len())].clone();
    let kind = rng.gen_range(0..100);
    match kind {
        0..=34 => {
            let p = pick_leaf(rng);
            let x = EXTREME_LENGTHS[rng.gen_range(0..EXTREME_LENGTHS.len())];
            *get_mut(v, &p).unwrap() = Value::from(x);
            (format!("{p:?} = {x:?}"), None)
        }
        35..=49 => {
            let p = pick_leaf(rng);
            let node = get_mut(v, &p).unwrap();
            let s = node.as_str().unwrap_or("6 mm").to_string();
            let t = swap_unit(&s, rng);
            *node = Value::from(t.clone());
            (format!("{p:?}: {s:?} → {t:?}"), None)
        }
        50..=57 => {
            let p = pick_leaf(rng);
            let w = if get_mut(v, &p).unwrap().is_number() {
                huge_count(rng)
            } else {
                wrong_type(rng)
            };
            *get_mut(v, &p).unwrap() = w.clone();
            (format!("{p:?} = {w}"), None)
        }
        58..=64 => {
            let p = pick_leaf(rng);
            let w = wrong_type(rng);
            *get_mut(v, &p).unwrap() = w.clone();
            (format!("{p:?} = {w}"), None)
        }
        65..=74 => {
            let p = members[rng.gen_range(0..members.len())].clone();
            let (parent, last) = p.split_at(p.len() - 1);
            if let (Some(obj), Seg::Key(k)) = (get_mut(v, parent), &last[0]) {
                obj.as_object_mut().unwrap().remove(k);
            }
            (format!("remove {p:?}"), None)
        }
        75..=81 => {
            let p = members[rng.gen_range(0..members.len())].clone();
            (format!("duplicate {p:?}"), Some(p))
        }
        82..=89 => {
            let Some(c) = v.get_mut("collimator").and_then(Value::as_object_mut) else {
                return ("no collimator object to swap in".into(), None);
            };
            match rng.gen_range(0..4) {
                0 => {
                    let l = c.remove("lattice").unwrap_or(Value::from("square"));
                    let o = c.remove("outline").unwrap_or(Value::Null);
                    c.insert("lattice".into(), o);
                    c.insert("outline".into(), l);
                    ("swap lattice and outline".into(), None)
                }
                1 => {
                    let d = c
                        .get("outline")
                        .and_then(|o| o.get("rectangle"))
                        .and_then(|r| r.get("width"))
                        .cloned()
                        .unwrap_or(Value::from("10 mm"));
                    c.insert(
                        "outline".into(),
                        serde_json::json!({"rectangle": {"diameter": d}}),
                    );
                    ("rectangle given a diameter".into(), None)
                }
                2 => {
                    c.insert(
                        "outline".into(),
                        serde_json::json!({"circle": {"diameter": "10 mm"}, "rectangle": {"width": "1 mm", "depth": "1 mm"}}),
                    );
                    ("two outlines".into(), None)
                }
                _ => {
                    let l = match c.get("lattice").and_then(Value::as_str) {
                        Some("hexagonal") => "square",
                        Some("square") => "hexagonal",
                        _ => "triangular",
                    };
                    c.insert("lattice".into(), Value::from(l));
                    (format!("lattice = {l}"), None)
                }
            }
        }
        90..=94 => {
            let objects: Vec<Vec<Seg>> = all
                .iter()
                .filter(|(p, _)| get_mut(&mut v.clone(), p).is_some_and(|n| n.is_object()))
                .map(|(p, _)| p.clone())
                .collect();
            let p = objects[rng.gen_range(0..objects.len())].clone();
            let key =
                ["colimator", "unknown", "Height", "bend radius", "pitch "][rng.gen_range(0..5)];
            get_mut(v, &p)
                .unwrap()
                .as_object_mut()
                .unwrap()
                .insert(key.into(), Value::from("1 mm"));
            (format!("add {key:?} at {p:?}"), None)
        }
        _ => {
            // Collimator dimension of another base's magnitude: pitch in µm on a plate in mm.
            let Some(c) = v.get_mut("collimator").and_then(Value::as_object_mut) else {
                return ("no collimator object to set".into(), None);
            };
            let key = ["height", "pitch", "wall", "border", "alpha"][rng.gen_range(0..5)];
            let val = [
                "10 um",
                "1 um",
                "100 mm",
                "0.01 deg",
                "179.99 deg",
                "1e-5 deg",
            ][rng.gen_range(0..6)];
            c.insert(key.into(), Value::from(val));
            (format!("collimator.{key} = {val:?}"), None)
        }
    }
}

/// One generated case: a name, the design text, whether to dry-run, and what was done.
struct Case {
    id: String,
    text: String,
    dry_run: bool,
    what: String,
}

fn generate() -> Vec<Case> {
    let bases = bases();
    assert!(bases.len() >= 15, "{} base designs", bases.len());
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    (0..CASES)
        .map(|i| {
            let (name, base, slow) = &bases[rng.gen_range(0..bases.len())];
            let mut v = base.clone();
            let n = match rng.gen_range(0..10) {
                0..=5 => 1,
                6..=8 => 2,
                _ => 3,
            };
            let mut what = Vec::new();
            let mut dup = None;
            for _ in 0..n {
                let (w, d) = mutate(&mut v, &mut rng);
                what.push(w);
                dup = dup.or(d);
            }
            let mut text = to_text(&v, dup.as_deref());
            if rng.gen_range(0..50) == 0 {
                // Cut or garbled text (the JSON reader's errors).
                let cut = rng.gen_range(0..text.len());
                text.truncate(cut);
                what.push(format!("cut at {cut}"));
            }
            Case {
                id: format!("{i:04}-{name}"),
                text,
                dry_run: *slow,
                what: what.join("; "),
            }
        })
        .collect()
}

/// Hand-kept cases that found bugs; run first, each with its expected exit code.
const REGRESSIONS: &[(&str, &str, i32)] = &[
    // Issue 14: border 1e-308 mm reached the mesh validator ("degenerate triangle", exit 1).
    (
        "border-1e-308",
        r#"{"name": "b", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
           "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}, "border": "1e-308 mm"}}"#,
        2,
    ),
    // Issue 14: bend radius 1e308 mm reached the mesh validator.
    (
        "bend-1e308",
        r#"{"name": "b", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
           "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}, "bend_radius": "1e308 mm"}}"#,
        2,
    ),
    // Issue 14: `soller optics` hung on a height of 1e-308 mm (α → 180°).
    (
        "height-1e-308",
        r#"{"name": "h", "collimator": {"height": "1e-308 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
           "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}}"#,
        2,
    ),
    // A hole of 1e-10 mm (pitch − wall) left a plate of slivers.
    (
        "hole-1e-10",
        r#"{"name": "h", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "1.5999999999 mm",
           "outline": {"rectangle": {"width": "10 mm", "depth": "10 mm"}}}}"#,
        2,
    ),
    // Found by this suite: a height of 1 nm (α → 180°) made `build` and `optics` run for
    // minutes, the Eq. 4 ray count looping over 10⁸ holes of the PSF support (now a closed
    // form past 10⁴ holes).
    (
        "height-1nm-one-hole",
        r#"{"name": "h", "collimator": {"height": "1 nm", "pitch": "1.6 mm", "wall": "0.8 mm",
           "lattice": "hexagonal", "outline": {"rectangle": {"width": "3.3 mm", "depth": "3.3 mm"}},
           "border": "1 mm"}}"#,
        0,
    ),
    (
        "height-1nm-wall-1um",
        r#"{"name": "h", "collimator": {"height": "1 nm", "pitch": "1.6 mm", "wall": "1 um",
           "lattice": "hexagonal", "outline": {"rectangle": {"width": "20 mm", "depth": "12 mm"}},
           "border": "1 mm"}}"#,
        0,
    ),
    // Found by this suite's check of written files: a 1 nm hole on a 40 mm plate built
    // (the f64 mesh is valid) but its STL and GLB, f32 coordinates with a step of 2–4 nm at
    // 20 mm, welded the hole's walls into non-manifold edges, and `soller check` failed.
    // Features must be at least 10⁻⁶ of the outline (50 nm here is accepted and valid).
    (
        "hole-1nm-on-40mm",
        r#"{"name": "h", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "1.599999 mm",
           "outline": {"rectangle": {"width": "40 mm", "depth": "3.3 mm"}}, "border": "1 mm"}}"#,
        2,
    ),
    (
        "hole-50nm-on-40mm",
        r#"{"name": "h", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "1.59995 mm",
           "outline": {"rectangle": {"width": "40 mm", "depth": "3.3 mm"}}, "border": "1 mm"}}"#,
        0,
    ),
    // The range's ends are accepted: a 1 nm border on a 1 mm plate (10⁻⁶ of it) builds and
    // validates; on a 4 mm plate it is below the f32 resolution and refused.
    (
        "border-1nm",
        r#"{"name": "b", "collimator": {"height": "0.5 mm", "pitch": "0.2 mm", "wall": "0.1 mm",
           "outline": {"rectangle": {"width": "1 mm", "depth": "1 mm"}}, "border": "1 nm"}}"#,
        0,
    ),
    (
        "border-1nm-on-4mm",
        r#"{"name": "b", "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
           "outline": {"rectangle": {"width": "4 mm", "depth": "4 mm"}}, "border": "1 nm"}}"#,
        2,
    ),
    (
        "bend-1e12",
        r#"{"name": "b", "collimator": {"height": "2 mm", "pitch": "1 mm", "wall": "0.3 mm",
           "outline": {"rectangle": {"width": "8 mm", "depth": "5 mm"}}, "border": "0.5 mm",
           "bend_radius": "1e12 mm"}}"#,
        0,
    ),
];

/// What one command did.
struct Run {
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
}

fn run(mut cmd: Command) -> Run {
    let t = Instant::now();
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .stdin(Stdio::null())
        .spawn()
        .unwrap();
    // Read stderr on a thread so that a chatty child never blocks on a full pipe.
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).ok();
        s
    });
    let code = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status.code();
        }
        if t.elapsed() > TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            break None;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Run {
        code,
        stderr: reader.join().unwrap(),
        elapsed: t.elapsed(),
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Err(_) => vec![],
        Ok(rd) => {
            let mut v: Vec<String> = rd
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        }
    }
}

#[derive(Default)]
struct Tally {
    built: usize,
    refused: usize,
    checked: usize,
    optics: usize,
    solve: usize,
    slowest: (Duration, String),
}

/// Runs one command and checks its answer; returns the exit code.
fn answer(
    label: &str,
    cmd: Command,
    out: Option<&Path>,
    failures: &Mutex<Vec<String>>,
    tally: &Mutex<Tally>,
) -> Option<i32> {
    let r = run(cmd);
    {
        let mut t = tally.lock().unwrap();
        if r.elapsed > t.slowest.0 {
            t.slowest = (r.elapsed, label.to_string());
        }
    }
    let fail = |why: String| failures.lock().unwrap().push(format!("{label}: {why}"));
    match r.code {
        None => fail(format!("no answer within {TIMEOUT:?} (killed)")),
        Some(0) => {
            if let Some(out) = out {
                let stray: Vec<_> = files_in(out)
                    .into_iter()
                    .filter(|f| f.starts_with(".soller-") || f.ends_with(".part"))
                    .collect();
                if !stray.is_empty() {
                    fail(format!("exit 0 left {stray:?}"));
                }
            }
        }
        Some(2) => {
            let lines: Vec<&str> = r.stderr.lines().collect();
            if lines.len() != 1 || !lines[0].starts_with("error: ") {
                fail(format!(
                    "exit 2, stderr is not one `error:` line: {:?}",
                    r.stderr
                ));
            }
            if let Some(out) = out {
                let left = files_in(out);
                if !left.is_empty() {
                    fail(format!("exit 2 left {left:?}"));
                }
            }
        }
        Some(c) => fail(format!("exit {c}: {}", r.stderr.trim())),
    }
    r.code
}

/// A build, and for a written STL the validator's verdict through `soller check`.
fn build_case(
    label: &str,
    design: &Path,
    out: &Path,
    dry_run: bool,
    failures: &Mutex<Vec<String>>,
    tally: &Mutex<Tally>,
) -> Option<i32> {
    let mut cmd = soller();
    cmd.arg("build").arg(design).arg("--out").arg(out).args([
        "--format",
        "stl",
        "--no-report",
        "-q",
    ]);
    if dry_run {
        // A dry run writes nothing, so the disk bound of the full builds does not apply: the
        // clinical radiation plates (10⁵ holes) are planned, not refused for their size.
        cmd.arg("--dry-run");
    } else {
        cmd.args(["--max-output", "3MB"]);
    }
    let code = answer(&format!("{label} build"), cmd, Some(out), failures, tally);
    match code {
        Some(0) => tally.lock().unwrap().built += 1,
        Some(2) => tally.lock().unwrap().refused += 1,
        _ => {}
    }
    let stl = out.join("collimator.stl");
    if code == Some(0) && !dry_run && stl.exists() {
        let summary: Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        let holes = summary["holes"].as_u64().unwrap();
        let mut cmd = soller();
        cmd.arg("check")
            .arg(&stl)
            .args(["--expect-genus", &holes.to_string()]);
        let c = answer(&format!("{label} check"), cmd, None, failures, tally);
        if c != Some(0) {
            failures.lock().unwrap().push(format!(
                "{label}: the design passed validation and built, but `soller check` says {c:?}"
            ));
        }
        tally.lock().unwrap().checked += 1;
    }
    code
}

#[test]
fn regressions_answer_as_expected() {
    let dir = tempfile::tempdir().unwrap();
    let failures = Mutex::new(Vec::new());
    let tally = Mutex::new(Tally::default());
    for (name, text, expected) in REGRESSIONS {
        let design = dir.path().join(format!("{name}.json"));
        std::fs::write(&design, text).unwrap();
        let out = dir.path().join(name);
        let code = build_case(name, &design, &out, false, &failures, &tally);
        assert_eq!(code, Some(*expected), "{name}");
        let mut cmd = soller();
        cmd.args(["optics", "--design"]).arg(&design);
        let oc = answer(&format!("{name} optics"), cmd, None, &failures, &tally);
        assert_eq!(oc, Some(*expected), "{name} optics");
    }
    let f = failures.into_inner().unwrap();
    assert!(f.is_empty(), "{}", f.join("\n"));
}

#[test]
fn two_thousand_mutated_designs_are_built_or_refused_cleanly() {
    let cases = generate();
    assert_eq!(cases.len(), CASES);
    // Deterministic: the same seed gives the same cases.
    let again = generate();
    assert!(cases.iter().zip(&again).all(|(a, b)| a.text == b.text));

    let dir = tempfile::tempdir().unwrap();
    let failures = Mutex::new(Vec::new());
    let tally = Mutex::new(Tally::default());
    let next = AtomicUsize::new(0);
    let start = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..THREADS {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(i) else { break };
                    let design = dir.path().join(format!("{}.json", case.id));
                    std::fs::write(&design, &case.text).unwrap();
                    let out = dir.path().join(&case.id);
                    let label = format!("case {} [{}]", case.id, case.what);
                    build_case(&label, &design, &out, case.dry_run, &failures, &tally);
                    if i.is_multiple_of(4) {
                        let mut cmd = soller();
                        cmd.args(["optics", "--design"]).arg(&design);
                        answer(&format!("{label} optics"), cmd, None, &failures, &tally);
                        tally.lock().unwrap().optics += 1;
                    }
                    if i % 4 == 1 {
                        let mut cmd = soller();
                        cmd.args(["solve", "--design"]).arg(&design);
                        answer(&format!("{label} solve"), cmd, None, &failures, &tally);
                        tally.lock().unwrap().solve += 1;
                    }
                    // Free the disk as we go; a failing case's files were inspected above.
                    std::fs::remove_dir_all(&out).ok();
                    std::fs::remove_file(&design).ok();
                }
            });
        }
    });
    let t = tally.into_inner().unwrap();
    println!(
        "mutation suite: {CASES} cases in {:.1} s on {THREADS} threads: {} built, {} refused \
         (exit 2), {} STLs checked, {} optics, {} solve; slowest command {:.2} s ({})",
        start.elapsed().as_secs_f64(),
        t.built,
        t.refused,
        t.checked,
        t.optics,
        t.solve,
        t.slowest.0.as_secs_f64(),
        t.slowest.1
    );
    let f = failures.into_inner().unwrap();
    assert!(
        f.is_empty(),
        "{} of {CASES} cases failed:\n{}",
        f.len(),
        f.join("\n")
    );
    // The suite exercises both answers, not only refusals.
    assert!(t.built >= 150, "only {} cases built", t.built);
    assert!(t.refused >= 500, "only {} cases refused", t.refused);
}

/// The documented length ranges (docs/design-format.md, "Length ranges"): each end accepted,
/// just past it refused with `FIELD = VALUE: LIMIT` naming the range.
#[test]
fn every_length_field_has_its_documented_range() {
    fn design(field: &str, value: &str) -> String {
        let mut v: Value = serde_json::json!({
            "name": "r",
            "collimator": {"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
                "outline": {"rectangle": {"width": "40 mm", "depth": "40 mm"}}, "border": "1 mm"},
            "optics": {"distances": ["13 cm"]},
            "mesh": {}
        });
        let path: Vec<&str> = field.split('.').collect();
        let mut node = &mut v;
        for k in &path[..path.len() - 1] {
            node = node.get_mut(*k).unwrap();
        }
        let last = path[path.len() - 1];
        let val = if last == "wavelengths" || last == "distances" {
            serde_json::json!([value])
        } else {
            Value::from(value)
        };
        node.as_object_mut().unwrap().insert(last.into(), val);
        v.to_string()
    }
    // (field as set, field as reported, accepted end, refused beyond it, limit named)
    let cases = [
        (
            "collimator.height",
            "collimator.height",
            "1 nm",
            "0.9 nm",
            "at least 1 nm",
        ),
        (
            "collimator.height",
            "collimator.height",
            "10 m",
            "10.1 m",
            "at most 10 m",
        ),
        (
            "collimator.wall",
            "collimator.wall",
            "1 nm",
            "0.5 nm",
            "at least 1 nm",
        ),
        (
            "collimator.border",
            "collimator.border",
            "1 nm",
            "1e-308 mm",
            "at least 1 nm",
        ),
        (
            "collimator.bend_radius",
            "collimator.bend_radius",
            "1e12 mm",
            "1.01e12 mm",
            "at most",
        ),
        (
            "collimator.bend_radius",
            "collimator.bend_radius",
            "-1e12 mm",
            "-1e308 mm",
            "at most",
        ),
        (
            "optics.wavelengths",
            "optics.wavelengths[0]",
            "1 mm",
            "1.1 mm",
            "at most 1 mm",
        ),
        (
            "optics.wavelengths",
            "optics.wavelengths[0]",
            "1 nm",
            "0.1 nm",
            "at least 1 nm",
        ),
        (
            "optics.distances",
            "optics.distances[0]",
            "1e12 mm",
            "1e13 mm",
            "at most",
        ),
        (
            "optics.resolution_target",
            "optics.resolution_target",
            "1 nm",
            "1e-9 mm",
            "at least 1 nm",
        ),
        (
            "mesh.chord_tolerance",
            "mesh.chord_tolerance",
            "1 nm",
            "1e-308 mm",
            "at least 1 nm",
        ),
        (
            "mesh.bend_tolerance",
            "mesh.bend_tolerance",
            "10 m",
            "1e308 mm",
            "at most 10 m",
        ),
    ];
    for (set, reported, ok, bad, limit) in cases {
        let accepted = soller::design::parse_str(&design(set, ok));
        // The accepted end passes the range check (other rules may still apply: a 10 m
        // height needs distances beyond it, so only the range's own message is excluded).
        if let Err(e) = &accepted {
            assert!(
                !e.to_string().contains("the range is"),
                "{set} = {ok}: refused by the range: {e}"
            );
        }
        let e = soller::design::parse_str(&design(set, bad))
            .expect_err(&format!("{set} = {bad} accepted"))
            .to_string();
        let want = format!("{reported} = {bad}: ");
        assert!(e.starts_with(&want), "{set} = {bad}: {e}");
        assert!(e.contains(limit), "{set} = {bad}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
    // Outline dimensions too, and a hole w − g below 1 nm.
    let outline = |w: &str| {
        format!(
            r#"{{"name": "r", "collimator": {{"height": "6 mm", "pitch": "1.6 mm", "wall": "0.8 mm",
            "outline": {{"rectangle": {{"width": "{w}", "depth": "40 mm"}}}}}}}}"#
        )
    };
    let e = soller::design::parse_str(&outline("1e308 mm"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("collimator.outline.rectangle.width = 1e308 mm: must be at most 10 m"),
        "{e}"
    );
    assert!(soller::design::parse_str(&outline("10 m")).is_ok());
    let hole = r#"{"name": "r", "collimator": {"height": "6 mm", "pitch": "1.6 mm",
        "wall": "1.5999999995 mm", "outline": {"circle": {"diameter": "40 mm"}}}}"#;
    let e = soller::design::parse_str(hole).unwrap_err().to_string();
    assert!(
        e.starts_with("collimator.wall = 1.5999999995 mm: must be at most"),
        "{e}"
    );
    assert!(e.contains("at least 1 nm"), "{e}");
}

/// `--max-output SIZE` lowers the output limit: a build past it is refused in preflight
/// (exit 2, one line naming the sizes and the flag, nothing written); a bad size is refused
/// the same way; a build within it writes.
#[test]
fn max_output_refuses_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let design = root().join("tests/designs/sq-many.json");
    let out = dir.path().join("o");
    let o = soller()
        .arg("build")
        .arg(&design)
        .arg("--out")
        .arg(&out)
        .args(["--format", "stl", "--no-report", "--max-output", "10 kB"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: output size = "), "{err}");
    assert!(
        err.contains("output limit of 10 kB") && err.contains("--max-output"),
        "{err}"
    );
    assert!(files_in(&out).is_empty());
    for bad in ["10 parsec", "-5 MB", "0", "MB"] {
        let o = soller()
            .arg("build")
            .arg(&design)
            .arg("--out")
            .arg(&out)
            .arg(format!("--max-output={bad}"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with(&format!("error: --max-output = {}", bad.trim())),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    let o = soller()
        .arg("build")
        .arg(&design)
        .arg("--out")
        .arg(&out)
        .args(["--format", "stl", "--no-report", "--max-output", "5MiB"])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(files_in(&out).contains(&"collimator.stl".to_string()));
}
