//! The camera stack, `assembly.glb`: [`write_assembly`] arranges the collimator and the LC
//! layers as in the paper's Fig. 2 and hands the scene to the GLB scene writer
//! ([`crate::io::glb::scene::write_scene_glb`]). It lives in the build because it composes
//! two models (the plate and the film) into one file; neither model knows the other.
//!
//! The collimator plate (z ∈ [0, H]) is on top, then the LC layers in the design's order,
//! layer i at z ∈ [−(i+1)·t, −i·t], each in its display colour. The collimator is in contact
//! with the first layer and the layers with one another, as in the prototype stack. The
//! layers share one film geometry, stored once.

use std::io::Write;

use serde_json::json;

use crate::geometry::Plate;
use crate::io::glb::scene::{Material, MeshSource, Node, Scene, write_scene_glb};
use crate::mesh::{IndexedMesh, MeshError, MeshHeader, MeshSink};

impl MeshSource for Plate {
    fn header(&self) -> MeshHeader {
        Plate::header(self)
    }
    fn emit(&self, sink: &mut dyn MeshSink) -> Result<(), MeshError> {
        Plate::emit(self, sink)
    }
}

/// Writes the camera stack (see the module docs): `plate` on top when given, then one node per
/// LC layer showing `film` (z ∈ [0, t]) moved down to its place.
pub fn write_assembly<W: Write>(
    lc: &crate::lc::Lc,
    film: &IndexedMesh,
    plate: Option<&Plate>,
    out: &mut W,
    path: &str,
) -> Result<(), MeshError> {
    let mut geometries: Vec<(String, &dyn MeshSource)> = vec![("lc film".into(), film)];
    let mut materials = Vec::new();
    let mut nodes = Vec::new();
    if let Some(p) = plate {
        geometries.push(("collimator".into(), p));
        materials.push(Material::from_srgb("collimator", [0x40, 0x40, 0x40], 1.0));
        nodes.push(Node {
            name: "collimator".into(),
            geometry: 1,
            material: 0,
            translation_mm: [0.0; 3],
            extras: json!({"role": "Söller collimator", "height_mm": p.spec().height}),
        });
    }
    for (i, layer) in lc.layers.iter().enumerate() {
        materials.push(Material::from_srgb(
            format!("lc {}", layer.name),
            layer.colour,
            1.0,
        ));
        nodes.push(Node {
            name: format!("lc layer {}: {}", i, layer.name),
            geometry: 0,
            material: materials.len() - 1,
            translation_mm: [0.0, 0.0, -((i + 1) as f64) * lc.thickness],
            extras: json!({
                "role": "luminescent concentrator layer",
                "layer": i,
                "dye": layer.dye,
                "colour": layer.colour_hex(),
                "thickness_mm": lc.thickness,
                "z_range_mm": [-((i + 1) as f64) * lc.thickness, -(i as f64) * lc.thickness],
            }),
        });
    }
    let scene = Scene {
        name: "camera stack".into(),
        geometries,
        materials,
        nodes,
    };
    write_scene_glb(&scene, out, path)
}
