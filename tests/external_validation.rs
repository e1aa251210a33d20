//! External validation: every design in `tests/designs/` is built with the real `soller`
//! binary and the meshes are judged by tools that share no code with soller:
//!
//! * `tests/py/validate_mesh.py` — trimesh and manifold3d (PyPI, pinned), on the STL and GLB:
//!   watertight, oriented, genus = holes, volume = analytic, hole count and placement derived
//!   independently from the design, units and axes of the GLB;
//! * `tests/js/validate_gltf.js` — the Khronos glTF validator (npm `gltf-validator`, pinned).
//!
//! The tools are installed by `scripts/setup-test-env.sh` (run by `scripts/test.sh`). Found via:
//!
//! | variable                | default                                   |
//! |-------------------------|-------------------------------------------|
//! | `SOLLER_PYTHON`         | `target/pyenv/bin/python`                 |
//! | `SOLLER_NODE`           | `node`                                    |
//! | `SOLLER_GLTF_VALIDATOR` | `tests/js/validate_gltf.js`               |
//! | `NODE_PATH`             | `target/node/node_modules`                |
//! | `SOLLER_BIN`            | the package's `soller` (override only to test the harness) |
//!
//! Missing tools make these tests FAIL with a message saying how to install them; they are
//! never skipped.

use std::collections::BTreeSet;
use std::ffi::OsString;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};

/// Every design in `tests/designs/`, each with its own test below.
const DESIGNS: &[&str] = &[
    "sq-rect-small",
    "sq-circle",
    "hex-rect",
    "hex-circle",
    "sq-one-hole",
    "hex-one-hole",
    "sq-many",
    "hex-many",
    "sq-barely-fits",
    "sq-thin-wall",
    "sq-litho",
    "bent-sq-rect-convex",
    "bent-sq-circle-concave",
    "bent-hex-rect-concave",
    "bent-hex-circle-convex",
];

/// Longest any one external command may take before the test fails.
const TIMEOUT: Duration = Duration::from_secs(600);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Tools {
    python: PathBuf,
    node: PathBuf,
    gltf_js: PathBuf,
    node_path: OsString,
}

const HOW: &str = "install the validators with `bash scripts/setup-test-env.sh` (or run the whole \
                   suite with `bash scripts/test.sh`)";

fn env_path(var: &str, default: PathBuf) -> PathBuf {
    std::env::var_os(var).map(PathBuf::from).unwrap_or(default)
}

/// The external tools, checked once: each must start and load its library.
fn tools() -> &'static Tools {
    static TOOLS: OnceLock<Tools> = OnceLock::new();
    TOOLS.get_or_init(|| {
        let r = root();
        let t = Tools {
            python: env_path("SOLLER_PYTHON", r.join("target/pyenv/bin/python")),
            node: env_path("SOLLER_NODE", PathBuf::from("node")),
            gltf_js: env_path("SOLLER_GLTF_VALIDATOR", r.join("tests/js/validate_gltf.js")),
            node_path: std::env::var_os("NODE_PATH")
                .unwrap_or_else(|| r.join("target/node/node_modules").into_os_string()),
        };
        let py = Command::new(&t.python)
            .args(["-c", "import trimesh, manifold3d, numpy"])
            .output();
        match py {
            Ok(o) if o.status.success() => {}
            Ok(o) => panic!(
                "SOLLER_PYTHON={} cannot import trimesh/manifold3d/numpy:\n{}\n{HOW}",
                t.python.display(),
                String::from_utf8_lossy(&o.stderr)
            ),
            Err(e) => panic!(
                "SOLLER_PYTHON={} does not start ({e}); {HOW}",
                t.python.display()
            ),
        }
        let node = Command::new(&t.node)
            .args(["-e", "require('gltf-validator')"])
            .env("NODE_PATH", &t.node_path)
            .output();
        match node {
            Ok(o) if o.status.success() => {}
            Ok(o) => panic!(
                "node ({}) cannot load gltf-validator with NODE_PATH={}:\n{}\n{HOW}",
                t.node.display(),
                t.node_path.to_string_lossy(),
                String::from_utf8_lossy(&o.stderr)
            ),
            Err(e) => panic!(
                "SOLLER_NODE={} does not start ({e}); {HOW}",
                t.node.display()
            ),
        }
        assert!(
            t.gltf_js.is_file(),
            "SOLLER_GLTF_VALIDATOR={} is not a file",
            t.gltf_js.display()
        );
        t
    })
}

/// Runs a command with its output in files (no pipe can fill up), killing it after TIMEOUT.
/// Returns (success, exit code, stdout, stderr); panics if it cannot start.
fn run(mut cmd: Command, log_dir: &Path, tag: &str) -> (bool, Option<i32>, String, String) {
    let out_p = log_dir.join(format!("{tag}.stdout"));
    let err_p = log_dir.join(format!("{tag}.stderr"));
    cmd.stdin(Stdio::null())
        .stdout(File::create(&out_p).unwrap())
        .stderr(File::create(&err_p).unwrap());
    let shown = format!("{cmd:?}");
    let mut child = cmd
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {shown}: {e}"));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{shown} did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let stdout = std::fs::read_to_string(&out_p).unwrap_or_default();
    let stderr = std::fs::read_to_string(&err_p).unwrap_or_default();
    (status.success(), status.code(), stdout, stderr)
}

fn design_path(name: &str) -> PathBuf {
    root().join("tests/designs").join(format!("{name}.json"))
}

/// The binary under test: the package's `soller`, unless `SOLLER_BIN` names another one
/// (only for proving the harness itself on a stand-in; scripts/test.sh never sets it).
fn soller_bin() -> PathBuf {
    match std::env::var_os("SOLLER_BIN") {
        Some(p) => {
            eprintln!(
                "NOTE: SOLLER_BIN={} replaces the soller binary",
                p.to_string_lossy()
            );
            PathBuf::from(p)
        }
        None => PathBuf::from(env!("CARGO_BIN_EXE_soller")),
    }
}

/// `soller build DESIGN --out OUT --format stl,glb`; panics with its output on failure.
fn build(name: &str, out: &Path, log_dir: &Path, tag: &str) {
    std::fs::create_dir_all(out).unwrap();
    let mut cmd = Command::new(soller_bin());
    cmd.arg("build")
        .arg(design_path(name))
        .arg("--out")
        .arg(out)
        .args(["--format", "stl,glb,3mf"]);
    let (ok, code, stdout, stderr) = run(cmd, log_dir, tag);
    assert!(
        ok,
        "soller build {name} failed (exit {code:?})\n--- stdout\n{stdout}\n--- stderr\n{stderr}"
    );
    for f in [
        "summary.json",
        "collimator.stl",
        "collimator.glb",
        "design.json",
    ] {
        assert!(
            out.join(f).is_file(),
            "soller build {name} exited 0 but wrote no {f} in {}",
            out.display()
        );
    }
}

/// Builds one design and runs both external validators on it.
fn check_design(name: &str) {
    let t = tools();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    build(name, &out, tmp.path(), "build");

    let mut py = Command::new(&t.python);
    py.arg(root().join("tests/py/validate_mesh.py"))
        .arg("--summary")
        .arg(out.join("summary.json"))
        .arg("--design")
        .arg(design_path(name))
        .args(["--formats", "stl,glb,3mf"]);
    let (ok, code, stdout, stderr) = run(py, tmp.path(), "validate_mesh");
    assert!(
        ok,
        "{name}: validate_mesh.py (trimesh + manifold3d) rejected the meshes (exit {code:?}):\n\
         {stderr}\n--- report\n{stdout}"
    );
    assert!(
        stdout.contains("\"ok\": true"),
        "{name}: validate_mesh.py exited 0 without an ok report:\n{stdout}\n{stderr}"
    );

    let mut js = Command::new(&t.node);
    js.arg(&t.gltf_js)
        .arg(out.join("collimator.glb"))
        .env("NODE_PATH", &t.node_path);
    let (ok, code, stdout, stderr) = run(js, tmp.path(), "validate_gltf");
    assert!(
        ok,
        "{name}: gltf-validator rejected collimator.glb (exit {code:?}):\n{stderr}\n{stdout}"
    );
    eprintln!("{name}: ok; gltf-validator: {}", stdout.trim());
}

macro_rules! design_tests {
    ($($test:ident => $name:literal,)*) => {
        $(
            #[test]
            fn $test() {
                check_design($name);
            }
        )*
        /// The list above, DESIGNS and the files in tests/designs/ agree.
        #[test]
        fn every_design_file_has_a_test() {
            let tested: BTreeSet<&str> = [$($name),*].into_iter().collect();
            let listed: BTreeSet<&str> = DESIGNS.iter().copied().collect();
            assert_eq!(tested, listed, "design_tests! and DESIGNS differ");
            let files: BTreeSet<String> = std::fs::read_dir(root().join("tests/designs"))
                .unwrap()
                .filter_map(|e| {
                    let p = e.unwrap().path();
                    (p.extension()? == "json").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
                })
                .collect();
            let tested: BTreeSet<String> = tested.iter().map(|s| s.to_string()).collect();
            assert_eq!(files, tested, "tests/designs/*.json and the tests differ");
        }
    };
}

design_tests! {
    square_rectangle => "sq-rect-small",
    square_circle => "sq-circle",
    hexagonal_rectangle => "hex-rect",
    hexagonal_circle => "hex-circle",
    square_one_hole => "sq-one-hole",
    hexagonal_one_hole => "hex-one-hole",
    square_hundreds_of_holes => "sq-many",
    hexagonal_hundreds_of_holes => "hex-many",
    square_holes_barely_fit => "sq-barely-fits",
    thin_wall_1um => "sq-thin-wall",
    lithography_scale => "sq-litho",
    bent_square_rectangle_convex => "bent-sq-rect-convex",
    bent_square_circle_concave => "bent-sq-circle-concave",
    bent_hexagonal_rectangle_concave => "bent-hex-rect-concave",
    bent_hexagonal_circle_convex => "bent-hex-circle-convex",
}

fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `files` of a summary as basename → (bytes, sha256).
fn summary_files(out: &Path) -> Vec<(String, u64, String)> {
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap())
            .expect("summary.json is not JSON");
    let files = s["files"]
        .as_array()
        .expect("summary.json has no files list");
    let mut v: Vec<_> = files
        .iter()
        .map(|f| {
            let p = f["path"].as_str().expect("files[].path");
            let name = Path::new(p)
                .file_name()
                .unwrap()
                .to_string_lossy()
                .into_owned();
            (
                name,
                f["bytes"].as_u64().expect("files[].bytes"),
                f["sha256"].as_str().expect("files[].sha256").to_string(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Two builds of the same design give byte-identical meshes, and summary.json's hashes are
/// the hashes of the bytes written.
fn check_reproducible(name: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    build(name, &a, tmp.path(), "build-a");
    build(name, &b, tmp.path(), "build-b");
    for f in ["collimator.stl", "collimator.glb"] {
        let x = std::fs::read(a.join(f)).unwrap();
        let y = std::fs::read(b.join(f)).unwrap();
        assert!(
            x == y,
            "{name}: two builds wrote different {f} ({} vs {} bytes)",
            x.len(),
            y.len()
        );
    }
    let fa = summary_files(&a);
    let fb = summary_files(&b);
    assert_eq!(
        fa, fb,
        "{name}: summary.json files differ between two builds"
    );
    for f in ["collimator.stl", "collimator.glb"] {
        let ent = fa
            .iter()
            .find(|e| e.0 == f)
            .unwrap_or_else(|| panic!("{name}: summary.json does not list {f}"));
        let bytes = std::fs::read(a.join(f)).unwrap();
        assert_eq!(ent.1, bytes.len() as u64, "{name}: summary bytes of {f}");
        assert_eq!(ent.2, sha256_hex(&bytes), "{name}: summary sha256 of {f}");
    }
}

#[test]
fn reproducible_square_hundreds_of_holes() {
    check_reproducible("sq-many");
}

#[test]
fn reproducible_hexagonal_circle() {
    check_reproducible("hex-circle");
}
