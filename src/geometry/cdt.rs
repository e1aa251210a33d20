//! Classifying the faces of a constrained triangulation by their side of its constraints.
//!
//! Both planar meshers (the collimator rim and the LC film face) triangulate a region whose
//! boundaries are exactly the constraint edges and whose outer boundary is the convex hull.
//! The faces on the hull are inside; crossing any constraint edge flips inside and outside.
//! One breadth-first flood fill labels every face and checks the labelling is consistent.

use std::collections::VecDeque;

use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// The triangulation both meshers use.
pub type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

/// Per face index (index 0 is the outer face, always `false`): true when the face lies inside
/// an odd number of constraint boundaries, counting the hull. Errors (with a reason) when a
/// face is reached with both labels or not reached at all, which means the constraints do not
/// form closed boundaries.
pub fn inside_faces(cdt: &Cdt) -> Result<Vec<bool>, String> {
    let mut label: Vec<Option<bool>> = vec![None; cdt.num_inner_faces() + 1];
    let mut queue = VecDeque::new();
    for face in cdt.inner_faces() {
        if face
            .adjacent_edges()
            .iter()
            .any(|e| e.rev().face().is_outer())
        {
            label[face.fix().index()] = Some(true);
            queue.push_back(face.fix());
        }
    }
    while let Some(f) = queue.pop_front() {
        let here = label[f.index()].unwrap_or(false);
        for e in cdt.face(f).adjacent_edges() {
            let Some(nb) = e.rev().face().as_inner() else {
                continue;
            };
            let constrained = cdt.is_constraint_edge(e.fix().as_undirected());
            let want = if constrained { !here } else { here };
            match label[nb.fix().index()] {
                None => {
                    label[nb.fix().index()] = Some(want);
                    queue.push_back(nb.fix());
                }
                Some(l) if l != want => return Err("face classification is inconsistent".into()),
                Some(_) => {}
            }
        }
    }
    let mut inside = vec![false; label.len()];
    for face in cdt.inner_faces() {
        match label[face.fix().index()] {
            Some(l) => inside[face.fix().index()] = l,
            None => return Err("a face was not reached by the classification".into()),
        }
    }
    Ok(inside)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A square with a square hole: 8 faces of the ring are inside, the 2 of the hole not.
    #[test]
    fn square_ring_classifies_the_hole_out() {
        let mut cdt = Cdt::new();
        let ring = |cdt: &mut Cdt, h: f64| {
            let v: Vec<_> = [[-h, -h], [h, -h], [h, h], [-h, h]]
                .iter()
                .map(|p| cdt.insert(Point2::new(p[0], p[1])).unwrap())
                .collect();
            for k in 0..4 {
                cdt.add_constraint(v[k], v[(k + 1) % 4]);
            }
        };
        ring(&mut cdt, 2.0);
        ring(&mut cdt, 1.0);
        let inside = inside_faces(&cdt).unwrap();
        let mut area_in = 0.0;
        let mut area_out = 0.0;
        for f in cdt.inner_faces() {
            let a = f.area();
            if inside[f.fix().index()] {
                area_in += a;
            } else {
                area_out += a;
            }
        }
        assert!((area_in - 12.0).abs() < 1e-12 && (area_out - 4.0).abs() < 1e-12);
    }
}
