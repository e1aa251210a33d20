//! Invariant: the mesh is well formed — it has triangles, every id names a vertex, every
//! position is finite, and it fits the checkers' u32 ids.
//!
//! # Design
//!
//! These are checked before anything else, because every other invariant assumes them.
//! In memory, a bad triangle is recorded ([`ValidationError::IndexOutOfRange`]) and skipped,
//! and a mesh too large for u32 ids stops the check ([`ValidationError::TooLarge`]). A
//! stream cannot skip what a sink has already passed on: there an id out of range or a
//! vertex count beyond u32 breaks the [`MeshSink`](crate::mesh::MeshSink) protocol and is a
//! [`MeshError::Protocol`](crate::mesh::MeshError::Protocol) from the producer, not a
//! finding about the mesh. Non-finite positions ([`finite`]) and an empty mesh
//! ([`ValidationError::Empty`]) are findings in both.

use super::{Findings, ValidationError};
use crate::mesh::Point3;

/// True when `p` is finite; records [`ValidationError::NonFinitePosition`] otherwise.
#[inline]
pub(super) fn finite(vertex: u32, p: Point3, f: &mut Findings) -> bool {
    let ok = p.iter().all(|v| v.is_finite());
    if !ok {
        f.add(ValidationError::NonFinitePosition { vertex });
    }
    ok
}

/// Records [`ValidationError::Empty`] for a mesh without triangles.
pub(super) fn non_empty(triangles: u64, f: &mut Findings) {
    if triangles == 0 {
        f.add(ValidationError::Empty);
    }
}

/// In-memory form: the first id of triangle `ti` that is not below `vertices`.
#[inline]
pub(super) fn bad_index(t: &[u32; 3], vertices: usize) -> Option<u32> {
    t.iter().copied().find(|&i| i as usize >= vertices)
}

#[cfg(test)]
mod tests {
    use super::super::testmesh::{both, check_mesh_only, unit_cube};
    use super::super::{Expect, StreamValidator, ValidationError};
    use crate::mesh::{Aabb, IndexedMesh, MeshError, MeshHeader, MeshSink};

    #[test]
    fn a_cube_is_well_formed() {
        for r in both(&unit_cube()) {
            assert_eq!(r.problem_count, 0);
            assert_eq!(r.verify(&Expect::default()), Ok(()));
        }
    }

    #[test]
    fn an_empty_mesh_fails() {
        for r in both(&IndexedMesh::default()) {
            assert_eq!(r.verify(&Expect::default()), Err(ValidationError::Empty));
        }
    }

    #[test]
    fn an_id_beyond_the_vertices_fails() {
        let mut m = unit_cube();
        m.triangles[3] = [0, 1, 8];
        let r = check_mesh_only(&m);
        assert_eq!(
            r.verify(&Expect::default()),
            Err(ValidationError::IndexOutOfRange {
                triangle: 3,
                vertex: 8,
                vertices: 8
            })
        );
        // The stream refuses it as a protocol violation of the producer.
        let mut v = StreamValidator::new();
        let mut bbox = Aabb::empty();
        m.positions.iter().for_each(|&p| bbox.extend(p));
        let header = MeshHeader {
            vertices: 8,
            triangles: 12,
            bbox,
        };
        v.begin(&header).expect("begin");
        for (i, &p) in m.positions.iter().enumerate() {
            v.vertex(i as u32, p).expect("vertex");
        }
        let p = [[0.0; 3]; 3];
        assert!(matches!(
            v.triangle([0, 1, 8], p),
            Err(MeshError::Protocol(_))
        ));
    }

    #[test]
    fn a_nan_position_fails() {
        let mut m = unit_cube();
        m.positions[5][1] = f64::NAN;
        for r in both(&m) {
            assert_eq!(
                r.verify(&Expect::default()),
                Err(ValidationError::NonFinitePosition { vertex: 5 }),
                "{} check",
                r.check
            );
        }
    }
}
