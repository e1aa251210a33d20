//! Small hand-built meshes for the invariant files' tests, with counts derived by hand.
//! Compiled only for tests: `mod testmesh` is declared under `#[cfg(test)]` in `mod.rs`.

use super::{MeshReport, StreamValidator, check_mesh};
use crate::mesh::{IndexedMesh, Point3};

/// Axis-aligned cube of side `s` at `o`, 8 vertices (id = x + 2y + 4z), 12 outward
/// triangles; V − E + F = 8 − 18 + 12 = 2, volume s³.
pub fn cube(o: Point3, s: f64) -> IndexedMesh {
    let positions = (0..8u32)
        .map(|i| {
            [
                o[0] + s * f64::from(i & 1),
                o[1] + s * f64::from((i >> 1) & 1),
                o[2] + s * f64::from((i >> 2) & 1),
            ]
        })
        .collect();
    // Quads counter-clockwise seen from outside (normals −z, +z, −y, +y, −x, +x).
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
        .collect();
    IndexedMesh {
        positions,
        triangles,
    }
}

/// The unit cube at the origin.
pub fn unit_cube() -> IndexedMesh {
    cube([0.0; 3], 1.0)
}

/// A polyhedral torus of `n × m` quads (major radius 3, minor 1): V = nm, E = 3nm, F = 2nm,
/// χ = 0, genus 1.
pub fn torus(n: u32, m: u32) -> IndexedMesh {
    let tau = std::f64::consts::TAU;
    let mut positions = Vec::new();
    for i in 0..n {
        let u = tau * f64::from(i) / f64::from(n);
        for j in 0..m {
            let v = tau * f64::from(j) / f64::from(m);
            let r = 3.0 + v.cos();
            positions.push([r * u.cos(), r * u.sin(), v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut triangles = Vec::new();
    for i in 0..n {
        for j in 0..m {
            // ∂/∂u × ∂/∂v points outwards.
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    IndexedMesh {
        positions,
        triangles,
    }
}

/// The mesh with every coordinate multiplied by `k`.
pub fn scale(m: &IndexedMesh, k: [f64; 3]) -> IndexedMesh {
    IndexedMesh {
        positions: m
            .positions
            .iter()
            .map(|p| [p[0] * k[0], p[1] * k[1], p[2] * k[2]])
            .collect(),
        triangles: m.triangles.clone(),
    }
}

/// Both meshes in one (ids of `b` shifted past `a`'s).
pub fn union(a: &IndexedMesh, b: &IndexedMesh) -> IndexedMesh {
    let off = a.positions.len() as u32;
    let mut m = a.clone();
    m.positions.extend(&b.positions);
    m.triangles
        .extend(b.triangles.iter().map(|t| t.map(|i| i + off)));
    m
}

/// The mesh without triangle `t`.
pub fn remove_triangle(m: &IndexedMesh, t: usize) -> IndexedMesh {
    let mut m = m.clone();
    m.triangles.remove(t);
    m
}

/// The mesh with triangle `t` reversed.
pub fn flip_triangle(m: &IndexedMesh, t: usize) -> IndexedMesh {
    let mut m = m.clone();
    m.triangles[t].swap(1, 2);
    m
}

/// The streaming validator's report on `m` (replayed vertices first).
pub fn stream(m: &IndexedMesh) -> MeshReport {
    let mut v = StreamValidator::new();
    m.replay(&mut v).expect("replay");
    v.into_report().expect("report")
}

/// `[full, stream]` reports.
pub fn both(m: &IndexedMesh) -> [MeshReport; 2] {
    [check_mesh(m), stream(m)]
}

/// The in-memory report alone.
pub fn check_mesh_only(m: &IndexedMesh) -> MeshReport {
    check_mesh(m)
}
