//! `soller check` in bounded memory (issue 24): a binary STL checked by streaming and
//! spilling to disk gives exactly the in-memory report, on every mesh of the test corpus,
//! whatever the budget; the spill path is forced here with budgets of a few hundred bytes.

#[path = "fixtures/meshes.rs"]
mod meshes;

use std::path::{Path, PathBuf};
use std::process::Command;

use meshes::*;
use soller::io::stl::{StlWriter, read_stl};
use soller::io::stl_check::check_binary_stl;
use soller::mesh::IndexedMesh;
use soller::validate::check_mesh;

fn soller(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_soller"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn stl(dir: &tempfile::TempDir, name: &str, m: &IndexedMesh) -> PathBuf {
    let p = dir.path().join(name);
    let mut w = StlWriter::new(std::fs::File::create(&p).unwrap());
    m.replay(&mut w).unwrap();
    p
}

/// The corpus: every fixture mesh, valid and broken in each way the checks know, in the
/// generator's order and shuffled (so that shared vertices are far apart in the file).
fn corpus() -> Vec<(String, IndexedMesh)> {
    let plate = grid_plate(6, 5, &[(1, 1), (3, 2), (4, 4)], 1.5);
    let mut c = vec![
        ("unit cube".to_string(), unit_cube()),
        ("torus".into(), square_torus()),
        (
            "scaled torus".into(),
            square_torus_scaled(0.37, [-3.0, 0.0, 2.5]),
        ),
        ("plate".into(), plate.clone()),
        ("two-hole plate".into(), two_hole_plate()),
        ("open edge".into(), remove_triangle(&plate, 7)),
        ("flipped".into(), flip_triangle(&plate, 11)),
        ("inside out".into(), flip_all(&unit_cube())),
        ("duplicate".into(), duplicate_triangle(&plate, 3, 40)),
        ("sliver".into(), cube_with_sliver()),
        ("pinch".into(), cubes_sharing_vertex()),
        ("disjoint".into(), two_disjoint_cubes()),
    ];
    // A degenerate triangle (three collinear points): repeated positions weld to one id.
    let mut deg = unit_cube();
    deg.triangles.push([0, 1, 0]);
    c.push(("repeated vertex".into(), deg));
    // Shuffled by a fixed permutation, and a −0.0 coordinate (welds with 0.0).
    let mut shuffled = plate.clone();
    let n = shuffled.triangles.len();
    shuffled.triangles = (0..n).map(|i| plate.triangles[(i * 37) % n]).collect();
    assert_ne!(n % 37, 0);
    c.push(("shuffled plate".into(), shuffled));
    let mut neg = unit_cube();
    for p in &mut neg.positions {
        for v in p.iter_mut() {
            if *v == 0.0 {
                *v = -0.0;
            }
        }
    }
    neg.positions.push([0.0, 0.0, 0.0]);
    neg.triangles.push([8, 1, 2]);
    c.push(("negative zero".into(), neg));
    c
}

#[test]
fn bounded_report_is_the_in_memory_one_on_the_corpus() {
    let dir = tempfile::tempdir().unwrap();
    for (name, m) in corpus() {
        let p = stl(&dir, &format!("{}.stl", name.replace(' ', "-")), &m);
        let want = check_mesh(&read_stl(&p).unwrap());
        for budget in [200u64, 4096, 1 << 30] {
            let (got, stats) = check_binary_stl(&p, budget).unwrap().unwrap();
            assert_eq!(got, want, "{name}, budget {budget}");
            if budget == 200 {
                // The spill path proper: several weld buckets and pass-2 ranges.
                assert!(stats.buckets > 1 && stats.ranges > 1, "{name}: {stats:?}");
            } else if budget == 1 << 30 {
                assert_eq!((stats.buckets, stats.ranges), (1, 1), "{name}");
            }
        }
    }
}

#[test]
fn cli_verdicts_are_identical_with_a_tiny_budget() {
    let dir = tempfile::tempdir().unwrap();
    let mut files: Vec<(String, PathBuf)> = corpus()
        .into_iter()
        .map(|(name, m)| {
            let p = stl(&dir, &format!("{}.stl", name.replace(' ', "-")), &m);
            (name, p)
        })
        .collect();
    // A plate as `soller build` writes it.
    {
        let ex = "prototype.json";
        let design = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(ex);
        let out = dir.path().join(ex.trim_end_matches(".json"));
        let (code, _, err) = soller(&[
            "build",
            design.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--format",
            "stl",
            "--no-report",
        ]);
        assert_eq!(code, 0, "{err}");
        files.push((ex.to_string(), out.join("collimator.stl")));
    }
    for (name, p) in &files {
        let p = p.to_str().unwrap();
        // The table and the JSON (the verdict under expectations is the report's, tested
        // above).
        for extra in [&["--json"][..], &[][..]] {
            let base: Vec<&str> = ["check", p]
                .iter()
                .copied()
                .chain(extra.iter().copied())
                .collect();
            let mut tiny = base.clone();
            tiny.extend(["--memory-budget", "300B"]);
            let a = soller(&base);
            let b = soller(&tiny);
            assert_eq!(a, b, "{name} {extra:?}");
            assert!(a.0 == 0 || a.0 == 1, "{name}: {a:?}");
        }
    }
}

#[test]
fn bounded_path_keeps_the_readers_errors() {
    let dir = tempfile::tempdir().unwrap();
    // A NaN coordinate in a binary STL: the in-memory reader's parse error, exit 2.
    let p = stl(&dir, "nan.stl", &unit_cube());
    let mut bytes = std::fs::read(&p).unwrap();
    // Triangles 5 and 9: one in each half of the file, which the bounded path spills on
    // two threads; the first one must be reported whichever thread finishes first.
    for t in [5, 9] {
        let at = 84 + 50 * t + 12 + 12 + 4;
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    }
    std::fs::write(&p, &bytes).unwrap();
    let r = read_stl(&p).unwrap_err().to_string();
    for _ in 0..20 {
        let e = check_binary_stl(&p, 100).unwrap_err().to_string();
        assert_eq!(e, r);
    }
    let (code, _, err) = soller(&["check", p.to_str().unwrap(), "--memory-budget", "100B"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("non-finite coordinate NaN in triangle 5, vertex 1"),
        "{err}"
    );
    // Not a binary STL of consistent size: not this path's (the caller reads it as before).
    let short = dir.path().join("short.stl");
    std::fs::write(&short, &bytes[..bytes.len() - 3]).unwrap();
    assert!(check_binary_stl(&short, 100).unwrap().is_none());
    let ascii = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/cube_ascii.stl");
    let (code, out, err) = soller(&["check", ascii.to_str().unwrap(), "--memory-budget", "1B"]);
    assert_eq!(code, 0, "{out}{err}");
}

#[test]
fn bad_budget_is_refused() {
    for bad in ["0B", "12", "5 parsecs", "-3MiB"] {
        let flag = format!("--memory-budget={bad}");
        let (code, _, err) = soller(&["check", "x.stl", &flag]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("memory-budget") || err.contains(bad),
            "{bad}: {err}"
        );
    }
}
