//! Reading Wavefront OBJ meshes (`v` and `f` statements), for `soller check`.
//!
//! OBJ has no unit; coordinates are taken as millimetres, and `check` says so. A face
//! `f a b c …` may use `v`, `v/vt`, `v//vn` or `v/vt/vn` references, 1-based or negative
//! (relative to the vertices read so far); polygons are split as fans; a `w` on `v` lines is
//! ignored. Texture coordinates, normals, groups and materials are skipped, as are free-form
//! curves and surfaces (which carry no triangles). Vertices are kept as stored, OBJ
//! indexes shared vertices.
//!
//! Why hand-written: the `tobj` crate would do, but it splits a file into per-material models
//! with re-indexed vertex arrays and needs flags to keep one index space; the subset a mesh
//! check needs is these two statements, which a few dozen lines read with line-numbered
//! errors.

use std::io::{BufRead, BufReader};
use std::path::Path;

use crate::mesh::{IndexedMesh, MeshError};

fn vertex_ref(token: &str, count: usize, line: usize) -> Result<u32, String> {
    let v = token.split('/').next().unwrap_or("");
    let i: i64 = v
        .parse()
        .map_err(|_| format!("line {line}: face reference `{token}` is not a vertex index"))?;
    let n = count as i64;
    let zero_based = match i {
        i if i > 0 && i <= n => i - 1,
        i if i < 0 && -i <= n => n + i,
        _ => {
            return Err(format!(
                "line {line}: face reference {i} is outside the {count} vertices read so far"
            ));
        }
    };
    u32::try_from(zero_based).map_err(|_| format!("line {line}: more than 2^32 vertices"))
}

/// Parses OBJ text from `r`.
pub fn parse_obj<R: BufRead>(r: R) -> Result<IndexedMesh, String> {
    let mut m = IndexedMesh::default();
    let mut face: Vec<u32> = Vec::new();
    for (i, line) in r.lines().enumerate() {
        let ln = i + 1;
        let line = line.map_err(|e| format!("line {ln}: {e}"))?;
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    let t = it
                        .next()
                        .ok_or_else(|| format!("line {ln}: `v` needs three coordinates"))?;
                    *c = t
                        .parse::<f64>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| {
                            format!("line {ln}: coordinate `{t}` is not a finite number")
                        })?;
                }
                m.positions.push(p);
            }
            Some("f") => {
                face.clear();
                for t in it {
                    face.push(vertex_ref(t, m.positions.len(), ln)?);
                }
                if face.len() < 3 {
                    return Err(format!(
                        "line {ln}: a face needs at least 3 vertices, found {}",
                        face.len()
                    ));
                }
                for k in 1..face.len() - 1 {
                    m.triangles.push([face[0], face[k], face[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if m.triangles.is_empty() {
        return Err("no faces (`f` statements): nothing to check".into());
    }
    Ok(m)
}

/// Reads an OBJ file (see the module docs).
///
/// Errors: [`MeshError::Io`] if the file cannot be opened, [`MeshError::Parse`] with a
/// line-numbered reason otherwise.
pub fn read_obj(path: &Path) -> Result<IndexedMesh, MeshError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| MeshError::Io {
        path: name.clone(),
        source,
    })?;
    parse_obj(BufReader::new(file)).map_err(|reason| MeshError::Parse {
        path: name,
        format: "OBJ",
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_with_slashes_negatives_and_polygons() {
        let text = "# square and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\n\
                    vn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4/1 -2 -1\ng x\n";
        let m = parse_obj(text.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    }

    #[test]
    fn bad_references_name_the_line() {
        for (text, needle) in [
            ("v 0 0 0\nf 1 2 3\n", "line 2: face reference 2"),
            ("v 0 0 x\n", "line 1: coordinate `x`"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", "at least 3"),
            ("v 0 0 0\n", "no faces"),
            ("v 0 0 0\nf 0 1 1\n", "face reference 0"),
        ] {
            let e = parse_obj(text.as_bytes()).unwrap_err();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
