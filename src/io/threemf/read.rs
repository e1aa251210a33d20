//! Reading 3MF packages from any writer (3MF Core 1.x): the model parts, their build
//! transforms and the unit.
//!
//! The start part is found through the package relationships (`_rels/.rels`, the relationship
//! of type `…/3dmodel`), as OPC requires, not by assuming `3D/3dmodel.model`. Its XML is parsed
//! with `roxmltree` (a complete, namespace-aware XML parser; the model is held in memory, as
//! the mesh that is checked is anyway). Every build `<item>` places its object with its
//! `transform`; an object is a `<mesh>` (vertices and triangles) or `<components>`, each
//! component placing another object with its own transform, composed down the tree. 3MF
//! transforms are 4 × 3 matrices applied to row vectors, `p' = (x, y, z, 1) · M`; one with a
//! negative determinant mirrors, so its triangles are flipped to keep them outward.
//! Coordinates are converted from the model's `unit` (micron … meter, default millimeter)
//! to millimetres. Vertices are kept as stored: 3MF indexes shared vertices, so no welding
//! is needed within an object.
//!
//! Refused, each with its reason: a package without a model relationship or part, XML that
//! is not well formed, a root that is not a 3MF Core `<model>`, an unknown unit, an index
//! beyond its object's vertices, a non-finite coordinate, a reference to a missing object, a
//! component cycle, and components in other model parts (the production extension's
//! `p:path`), which this reader does not follow.

use std::io::Read;
use std::path::Path;

use super::CORE_NS;
use crate::mesh::{IndexedMesh, MeshError};

/// The namespace of the production extension (for `p:path`).
const PRODUCTION_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/production/2015/06";

/// The relationship type of the 3D model start part.
const MODEL_REL_TYPE: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";

/// Deepest component nesting followed (deeper means a cycle or an absurd file).
const MAX_DEPTH: usize = 64;

/// What a 3MF package held besides its mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreeMfInfo {
    /// The model part's path inside the package.
    pub model_part: String,
    /// The model's `unit` attribute (`millimeter` when absent).
    pub unit: String,
    /// Millimetres per model unit.
    pub mm_per_unit: f64,
    /// `<object>` elements in the model part.
    pub objects: usize,
    /// Build `<item>`s placed.
    pub items: usize,
    /// Mesh objects placed, counting every placement through items and components.
    pub placed_meshes: usize,
}

/// Millimetres per 3MF unit (3MF Core, `ST_Unit`).
fn mm_per_unit(unit: &str) -> Option<f64> {
    Some(match unit {
        "micron" => 1e-3,
        "millimeter" => 1.0,
        "centimeter" => 10.0,
        "inch" => 25.4,
        "foot" => 304.8,
        "meter" => 1000.0,
        _ => return None,
    })
}

/// A 3MF transform, 4 rows × 3 columns, applied to row vectors.
type Transform = [[f64; 3]; 4];

const IDENTITY: Transform = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, 0.0],
];

fn parse_transform(s: Option<&str>) -> Result<Transform, String> {
    let Some(s) = s else {
        return Ok(IDENTITY);
    };
    let v: Vec<f64> = s
        .split_ascii_whitespace()
        .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("transform \"{s}\" has a token that is not a finite number"))?;
    if v.len() != 12 {
        return Err(format!(
            "transform \"{s}\" has {} numbers, 3MF needs 12",
            v.len()
        ));
    }
    let mut m = IDENTITY;
    for (r, row) in m.iter_mut().enumerate() {
        row.copy_from_slice(&v[3 * r..3 * r + 3]);
    }
    Ok(m)
}

/// `inner` applied first, then `outer`.
fn compose(inner: &Transform, outer: &Transform) -> Transform {
    let mut m = [[0.0; 3]; 4];
    for r in 0..4 {
        for c in 0..3 {
            m[r][c] = (0..3).map(|k| inner[r][k] * outer[k][c]).sum::<f64>()
                + if r == 3 { outer[3][c] } else { 0.0 };
        }
    }
    m
}

fn apply(m: &Transform, p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|c| p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c] + m[3][c])
}

fn det(m: &Transform) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// One `<object>`: its mesh or its components.
enum Object {
    Mesh {
        vertices: Vec<[f64; 3]>,
        triangles: Vec<[u32; 3]>,
    },
    Components(Vec<(String, Transform)>),
}

fn attr_f64(n: roxmltree::Node, name: &str, what: &str) -> Result<f64, String> {
    let s = n
        .attribute(name)
        .ok_or_else(|| format!("{what} has no `{name}`"))?;
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{what}: {name}=\"{s}\" is not a finite number"))
}

fn attr_u32(n: roxmltree::Node, name: &str, what: &str) -> Result<u32, String> {
    let s = n
        .attribute(name)
        .ok_or_else(|| format!("{what} has no `{name}`"))?;
    s.trim()
        .parse::<u32>()
        .map_err(|_| format!("{what}: {name}=\"{s}\" is not a vertex index"))
}

fn core_children<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    name: &'static str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.has_tag_name((CORE_NS, name)))
}

fn parse_object(o: roxmltree::Node, id: &str) -> Result<Object, String> {
    let what = format!("object {id}");
    if let Some(mesh) = core_children(o, "mesh").next() {
        let mut vertices = Vec::new();
        for vs in core_children(mesh, "vertices") {
            for v in core_children(vs, "vertex") {
                let w = format!("{what}, vertex {}", vertices.len());
                vertices.push([
                    attr_f64(v, "x", &w)?,
                    attr_f64(v, "y", &w)?,
                    attr_f64(v, "z", &w)?,
                ]);
            }
        }
        let n = vertices.len() as u64;
        let mut triangles = Vec::new();
        for ts in core_children(mesh, "triangles") {
            for t in core_children(ts, "triangle") {
                let w = format!("{what}, triangle {}", triangles.len());
                let ids = [
                    attr_u32(t, "v1", &w)?,
                    attr_u32(t, "v2", &w)?,
                    attr_u32(t, "v3", &w)?,
                ];
                if let Some(&bad) = ids.iter().find(|&&i| u64::from(i) >= n) {
                    return Err(format!(
                        "{w}: index {bad} is beyond the object's {n} vertices"
                    ));
                }
                triangles.push(ids);
            }
        }
        return Ok(Object::Mesh {
            vertices,
            triangles,
        });
    }
    if let Some(cs) = core_children(o, "components").next() {
        let mut out = Vec::new();
        for c in core_children(cs, "component") {
            if let Some(part) = c.attribute((PRODUCTION_NS, "path")) {
                return Err(format!(
                    "{what}: a component is in another model part ({part}, production \
                     extension), which this reader does not follow"
                ));
            }
            let target = c
                .attribute("objectid")
                .ok_or_else(|| format!("{what}: a component has no objectid"))?;
            let t =
                parse_transform(c.attribute("transform")).map_err(|e| format!("{what}: {e}"))?;
            out.push((target.to_string(), t));
        }
        return Ok(Object::Components(out));
    }
    Err(format!("{what} has neither a mesh nor components"))
}

struct Model {
    objects: std::collections::BTreeMap<String, Object>,
    mm: f64,
    placed: usize,
}

impl Model {
    fn place(
        &mut self,
        id: &str,
        t: &Transform,
        depth: usize,
        out: &mut IndexedMesh,
    ) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err(format!(
                "components nest deeper than {MAX_DEPTH} levels at object {id} (a cycle?)"
            ));
        }
        let children = match self.objects.get(id) {
            None => return Err(format!("object {id} is referenced but not defined")),
            Some(Object::Components(c)) => c.clone(),
            Some(Object::Mesh {
                vertices,
                triangles,
            }) => {
                let base = u32::try_from(out.positions.len())
                    .ok()
                    .filter(|b| u64::from(*b) + vertices.len() as u64 <= u64::from(u32::MAX))
                    .ok_or_else(|| "more than 2^32 vertices in total".to_string())?;
                for &p in vertices {
                    let q = apply(t, p).map(|v| v * self.mm);
                    if q.iter().any(|v| !v.is_finite()) {
                        return Err(format!("object {id}: a transformed vertex is not finite"));
                    }
                    out.positions.push(q);
                }
                let flip = det(t) < 0.0;
                out.triangles.extend(triangles.iter().map(|tri| {
                    let v = tri.map(|i| i + base);
                    if flip { [v[0], v[2], v[1]] } else { v }
                }));
                self.placed += 1;
                return Ok(());
            }
        };
        for (child, ct) in children {
            self.place(&child, &compose(&ct, t), depth + 1, out)?;
        }
        Ok(())
    }
}

/// The start part named by the package relationships.
fn model_part<R: Read + std::io::Seek>(zip: &mut zip::ZipArchive<R>) -> Result<String, String> {
    let mut rels = String::new();
    zip.by_name("_rels/.rels")
        .map_err(|_| "no _rels/.rels: not an OPC package".to_string())?
        .read_to_string(&mut rels)
        .map_err(|e| format!("_rels/.rels: {e}"))?;
    let doc = roxmltree::Document::parse(&rels).map_err(|e| format!("_rels/.rels: {e}"))?;
    let target = doc
        .descendants()
        .filter(|n| n.has_tag_name("Relationship"))
        .find(|n| n.attribute("Type") == Some(MODEL_REL_TYPE))
        .and_then(|n| n.attribute("Target"))
        .ok_or_else(|| "_rels/.rels has no 3D model relationship".to_string())?;
    Ok(target.trim_start_matches('/').to_string())
}

fn parse_model(xml: &str, part: &str) -> Result<(IndexedMesh, ThreeMfInfo), String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("{part}: {e}"))?;
    let root = doc.root_element();
    if !root.has_tag_name((CORE_NS, "model")) {
        return Err(format!(
            "{part}: the root element is <{}>, not a 3MF Core <model>",
            root.tag_name().name()
        ));
    }
    let unit = root.attribute("unit").unwrap_or("millimeter").to_string();
    let mm = mm_per_unit(&unit).ok_or_else(|| {
        format!("{part}: unit \"{unit}\" is not one of micron, millimeter, centimeter, inch, foot, meter")
    })?;
    let mut objects = std::collections::BTreeMap::new();
    for res in core_children(root, "resources") {
        for o in core_children(res, "object") {
            let id = o
                .attribute("id")
                .ok_or_else(|| format!("{part}: an object has no id"))?;
            objects.insert(id.to_string(), parse_object(o, id)?);
        }
    }
    let n_objects = objects.len();
    let mut model = Model {
        objects,
        mm,
        placed: 0,
    };
    let mut out = IndexedMesh::default();
    let mut items = 0;
    for build in core_children(root, "build") {
        for item in core_children(build, "item") {
            if let Some(p) = item.attribute((PRODUCTION_NS, "path")) {
                return Err(format!(
                    "build item {items} is in another model part ({p}, production extension), \
                     which this reader does not follow"
                ));
            }
            let id = item
                .attribute("objectid")
                .ok_or_else(|| format!("build item {items} has no objectid"))?;
            let t = parse_transform(item.attribute("transform"))
                .map_err(|e| format!("build item {items}: {e}"))?;
            model.place(id, &t, 0, &mut out)?;
            items += 1;
        }
    }
    if items == 0 {
        return Err(format!(
            "{part}: the build has no items, so nothing is printed"
        ));
    }
    Ok((
        out,
        ThreeMfInfo {
            model_part: part.to_string(),
            unit,
            mm_per_unit: mm,
            objects: n_objects,
            items,
            placed_meshes: model.placed,
        },
    ))
}

/// Reads a 3MF package: every build item's mesh, transformed and in millimetres (see the
/// module docs).
///
/// Errors: [`MeshError::Io`] if the file cannot be opened, [`MeshError::Parse`] with the
/// reason for anything malformed or unsupported.
pub fn read_3mf(path: &Path) -> Result<(IndexedMesh, ThreeMfInfo), MeshError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| MeshError::Io {
        path: name.clone(),
        source,
    })?;
    read_3mf_from(std::io::BufReader::new(file), &name)
}

/// As [`read_3mf`], from bytes in memory; `name` stands for the file in messages.
pub fn read_3mf_bytes(bytes: &[u8], name: &str) -> Result<(IndexedMesh, ThreeMfInfo), MeshError> {
    read_3mf_from(std::io::Cursor::new(bytes), name)
}

fn read_3mf_from<R: Read + std::io::Seek>(
    r: R,
    name: &str,
) -> Result<(IndexedMesh, ThreeMfInfo), MeshError> {
    let parse = |reason: String| MeshError::Parse {
        path: name.to_string(),
        format: "3MF",
        reason,
    };
    let mut zip =
        zip::ZipArchive::new(r).map_err(|e| parse(format!("not a readable ZIP archive: {e}")))?;
    let part = model_part(&mut zip).map_err(parse)?;
    let mut xml = String::new();
    zip.by_name(&part)
        .map_err(|_| {
            parse(format!(
                "the model part {part} named by _rels/.rels is missing"
            ))
        })?
        .read_to_string(&mut xml)
        .map_err(|e| parse(format!("{part}: {e}")))?;
    parse_model(&xml, &part).map_err(parse)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(unit: &str, body: &str) -> String {
        format!(r#"<?xml version="1.0"?><model xmlns="{CORE_NS}" unit="{unit}">{body}</model>"#)
    }

    const TETRA: &str = r#"<object id="1" type="model"><mesh><vertices>
        <vertex x="0" y="0" z="0"/><vertex x="1" y="0" z="0"/><vertex x="0" y="1" z="0"/>
        <vertex x="0" y="0" z="1"/></vertices><triangles>
        <triangle v1="0" v2="2" v3="1"/><triangle v1="0" v2="1" v3="3"/>
        <triangle v1="0" v2="3" v3="2"/><triangle v1="1" v2="2" v3="3"/></triangles></mesh></object>"#;

    fn volume(m: &IndexedMesh) -> f64 {
        m.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum()
    }

    /// A unit tetrahedron (V = 1/6) placed twice through a component object, once mirrored
    /// and scaled by 2 (V = 8/6), in centimetres: 9/6 cm³ = 1500 mm³, still outward.
    #[test]
    fn items_components_units_and_mirrors() {
        let body = format!(
            r#"<resources>{TETRA}<object id="2"><components>
            <component objectid="1"/>
            <component objectid="1" transform="-2 0 0 0 2 0 0 0 2 5 0 0"/>
            </components></object></resources>
            <build><item objectid="2" transform="1 0 0 0 1 0 0 0 1 0 0 3"/></build>"#
        );
        let (m, info) = parse_model(&model("centimeter", &body), "3D/3dmodel.model").unwrap();
        assert_eq!((info.objects, info.items, info.placed_meshes), (2, 1, 2));
        assert_eq!(m.positions.len(), 8);
        assert!((volume(&m) - 1500.0).abs() < 1e-9, "{}", volume(&m));
        assert_eq!(m.positions[3], [0.0, 0.0, 40.0]); // (0, 0, 1) cm + 3 cm up
        assert_eq!(m.positions[5], [30.0, 0.0, 30.0]); // (1, 0, 0) → −2 + 5 = 3 cm
    }

    #[test]
    fn broken_models_are_refused_with_reasons() {
        let bad = [
            (model("millimeter", "<resources/><build/>"), "no items"),
            (model("parsec", "<resources/><build/>"), "parsec"),
            (
                model(
                    "millimeter",
                    r#"<resources/><build><item objectid="7"/></build>"#,
                ),
                "not defined",
            ),
            (
                model(
                    "millimeter",
                    &format!(
                        r#"<resources>{}</resources><build><item objectid="1"/></build>"#,
                        TETRA.replace(
                            r#"<triangle v1="1" v2="2" v3="3"/>"#,
                            r#"<triangle v1="1" v2="2" v3="9"/>"#
                        )
                    ),
                ),
                "index 9",
            ),
            (
                model(
                    "millimeter",
                    r#"<resources><object id="1"><components><component objectid="1"/></components></object></resources><build><item objectid="1"/></build>"#,
                ),
                "deeper",
            ),
            (
                model(
                    "millimeter",
                    &format!(
                        r#"<resources>{TETRA}</resources><build><item objectid="1" transform="1 0 0"/></build>"#
                    ),
                ),
                "12",
            ),
            ("<model/>".to_string(), "not a 3MF Core"),
            ("<model".to_string(), "3D/3dmodel.model"),
        ];
        for (xml, needle) in bad {
            let e = parse_model(&xml, "3D/3dmodel.model").unwrap_err();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }
}
