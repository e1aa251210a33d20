//! Reading PLY meshes (Stanford polygon files, ASCII or binary), for `soller check`.
//!
//! The parsing is `ply-rs-bw`'s (the maintained fork of `ply-rs`): its header parser and its
//! per-element payload reader fill our own vertex and face types directly, so no
//! intermediate map of properties is built. A `vertex` element must carry `x`, `y` and `z`
//! (float or double; other properties such as normals and colours are ignored); a `face`
//! element must carry a list `vertex_indices` (or `vertex_index`) of any integer type.
//! Polygons are split as fans. Other elements (edges, materials) are skipped.
//!
//! PLY has no unit; coordinates are taken as millimetres, and `check` says so.
//!
//! Every index is checked against the vertex count, every coordinate for finiteness, so a
//! broken file is one [`MeshError::Parse`] naming the element and the reason, never a panic.

use std::io::{BufRead, BufReader};
use std::path::Path;

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

use crate::mesh::{IndexedMesh, MeshError};

/// The parser's message on one line (it spans several, with tabs).
fn one_line(e: impl std::fmt::Display) -> String {
    e.to_string()
        .split(['\n', '\t'])
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect::<Vec<_>>()
        .join("; ")
}

/// One vertex as read: the three coordinates, and which of them were present.
#[derive(Debug, Clone, Copy, Default)]
struct Vertex {
    p: [f64; 3],
    seen: [bool; 3],
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Vertex::default()
    }

    fn set_property(&mut self, key: &str, property: Property) -> PropertyAccessResult {
        let axis = match key {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        let v = match property {
            Property::Float(v) => f64::from(v),
            Property::Double(v) => v,
            _ => return PropertyAccessResult::UnsupportedType,
        };
        self.p[axis] = v;
        self.seen[axis] = true;
        PropertyAccessResult::Set
    }
}

/// One face as read: its vertex indices (any integer list type), or a negative index.
#[derive(Debug, Clone, Default)]
struct Face {
    indices: Vec<i64>,
    seen: bool,
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Face::default()
    }

    fn set_property(&mut self, key: &str, property: Property) -> PropertyAccessResult {
        if key != "vertex_indices" && key != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        self.indices = match property {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        self.seen = true;
        PropertyAccessResult::Set
    }
}

/// Parses a PLY file from `r` (see the module docs); the error is the reason.
pub fn parse_ply<R: BufRead>(r: R) -> Result<IndexedMesh, String> {
    let mut reader = Reader::new(r);
    let vertex_parser = Parser::<Vertex>::new();
    let face_parser = Parser::<Face>::new();
    let header = vertex_parser
        .read_header(&mut reader)
        .map_err(|e| format!("header: {}", one_line(e)))?;
    let mut vertices: Option<Vec<Vertex>> = None;
    let mut faces: Option<Vec<Face>> = None;
    for element in header.elements.values() {
        match element.name.as_str() {
            "vertex" => {
                let v = vertex_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| format!("vertex element: {}", one_line(e)))?;
                vertices = Some(v);
            }
            "face" => {
                let f = face_parser
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| format!("face element: {}", one_line(e)))?;
                faces = Some(f);
            }
            other => {
                Parser::<ply_rs_bw::ply::DefaultElement>::new()
                    .read_payload_for_element(&mut reader, element, &header)
                    .map_err(|e| format!("{other} element: {}", one_line(e)))?;
            }
        }
    }
    let vertices = vertices.ok_or("no `vertex` element")?;
    let faces = faces.ok_or("no `face` element: nothing to check")?;
    let mut m = IndexedMesh::default();
    m.positions.reserve(vertices.len());
    for (i, v) in vertices.iter().enumerate() {
        if v.seen != [true; 3] {
            return Err(format!("vertex {i}: needs float or double x, y and z"));
        }
        if v.p.iter().any(|c| !c.is_finite()) {
            return Err(format!("vertex {i}: coordinate {:?} is not finite", v.p));
        }
        m.positions.push(v.p);
    }
    let n = m.positions.len() as i64;
    let index = |face: usize, k: i64| -> Result<u32, String> {
        if (0..n).contains(&k) {
            u32::try_from(k).map_err(|_| format!("face {face}: more than 2^32 vertices"))
        } else {
            Err(format!(
                "face {face}: vertex index {k} is outside the {n} vertices"
            ))
        }
    };
    for (i, f) in faces.iter().enumerate() {
        if !f.seen {
            return Err(format!("face {i}: no `vertex_indices` integer list"));
        }
        if f.indices.len() < 3 {
            return Err(format!(
                "face {i}: a face needs at least 3 vertices, found {}",
                f.indices.len()
            ));
        }
        let first = index(i, f.indices[0])?;
        for k in 1..f.indices.len() - 1 {
            m.triangles
                .push([first, index(i, f.indices[k])?, index(i, f.indices[k + 1])?]);
        }
    }
    if m.triangles.is_empty() {
        return Err("no faces: nothing to check".into());
    }
    Ok(m)
}

/// Reads a PLY file (see the module docs).
///
/// Errors: [`MeshError::Io`] if the file cannot be opened, [`MeshError::Parse`] with the
/// element and the reason otherwise.
pub fn read_ply(path: &Path) -> Result<IndexedMesh, MeshError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| MeshError::Io {
        path: name.clone(),
        source,
    })?;
    parse_ply(BufReader::new(file)).map_err(|reason| MeshError::Parse {
        path: name,
        format: "PLY",
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = "ply\nformat ascii 1.0\ncomment unit-less\nelement vertex 4\n\
        property float x\nproperty float y\nproperty double z\nproperty uchar red\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0 255\n1 0 0 0\n1 1 0 0\n0 1 0.5 0\n4 0 1 2 3\n";

    #[test]
    fn polygons_are_fans_and_other_properties_are_ignored() {
        let m = parse_ply(SQUARE.as_bytes()).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.positions[3], [0.0, 1.0, 0.5]);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn binary_little_endian() {
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
            property float x\nproperty float y\nproperty float z\nelement face 1\n\
            property list uchar uint vertex_indices\nend_header\n"
            .to_vec();
        for p in [[0f32, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]] {
            for c in p {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend_from_slice(&i.to_le_bytes());
        }
        let m = parse_ply(b.as_slice()).unwrap();
        assert_eq!(m.positions[2], [0.0, 3.0, 0.0]);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        // A binary NaN coordinate is refused by our check.
        let at = b.len() - 13 - 4;
        b[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = parse_ply(b.as_slice()).unwrap_err();
        assert!(
            e.contains("vertex 2: coordinate") && e.contains("not finite"),
            "{e}"
        );
    }

    #[test]
    fn broken_files_name_the_element() {
        let bad_index = SQUARE.replace("4 0 1 2 3", "4 0 1 2 9");
        let no_z = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
            property float y\nelement face 1\nproperty list uchar int vertex_indices\n\
            end_header\n0 0\n1 0\n1 1\n3 0 1 2\n";
        let short = SQUARE.replace("4 0 1 2 3", "2 0 1");
        let nan = SQUARE.replace("0 1 0.5 0", "0 1 nan 0");
        for (text, needle) in [
            (bad_index.as_str(), "vertex index 9 is outside the 4"),
            (no_z, "needs float or double x, y and z"),
            (short.as_str(), "at least 3"),
            // The ASCII grammar has no NaN: the parser refuses the line.
            (nan.as_str(), "vertex element: Line 15"),
            ("ply\nformat ascii 1.0\nend_header\n", "no `vertex` element"),
            ("ply\nformat ascii 9\n", "header"),
        ] {
            let e = parse_ply(text.as_bytes()).unwrap_err();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
