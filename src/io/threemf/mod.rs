//! 3MF (3D Manufacturing Format, 3MF Core specification 1.x): a streaming [`MeshSink`] that
//! writes it, and [`read::read_3mf`], which reads 3MF from any writer.
//!
//! # Package
//!
//! A 3MF file is an OPC package, i.e. a ZIP archive holding, in this order:
//!
//! * `[Content_Types].xml`: the `rels` and `model` content types;
//! * `_rels/.rels`: the start-part relationship to `/3D/3dmodel.model`;
//! * `3D/3dmodel.model`: the model XML, `unit="millimeter"`, one `<object type="model">` with
//!   one `<mesh>`, and one build `<item>`.
//!
//! The mesh is written exactly as streamed: vertex ids are the sink's ids (distinct
//! positions, so no duplicate vertices), triangles keep their counter-clockwise-from-outside
//! winding, which is 3MF's convention too. Coordinates are the shortest decimal that reads back
//! to the same f64 (exponent form below 1e-5 or above 1e15, as ST_Number allows).
//!
//! # Streaming
//!
//! The model XML needs every vertex before the first triangle, while [`MeshSink`] interleaves
//! them. Vertices are written to the deflating ZIP entry as they arrive; triangles are spilled
//! as 12-byte records into an anonymous temporary file behind a 1 MiB buffer and copied into
//! the XML at [`MeshSink::finish`]. Memory is bounded by the buffers whatever the mesh size.
//!
//! # Why not the `threemf` crate
//!
//! `threemf` (0.8) serialises a complete in-memory `Model` (a `Vec` of vertices and one of
//! triangles) with serde: it cannot stream, so memory would grow with the mesh. The package
//! is simple enough to write with the `zip` crate directly.
//!
//! # Determinism
//!
//! Entries are written in a fixed order, with the DOS epoch (1980-01-01 00:00) as their
//! modification time, fixed permissions and a fixed deflate level, so the same mesh gives the
//! same bytes. ZIP64 is switched on for the model entry when the header's counts say its text
//! could exceed 4 GiB.

pub mod read;

pub use read::{ThreeMfInfo, read_3mf, read_3mf_bytes};

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Seek, SeekFrom, Write};

use zip::CompressionMethod;
use zip::write::{SimpleFileOptions, ZipWriter};

use crate::mesh::{MeshError, MeshHeader, MeshSink, Point3};

/// Path of the model part inside the package.
pub const MODEL_PATH: &str = "3D/3dmodel.model";

/// The 3MF Core namespace.
pub const CORE_NS: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";

/// Deflate level of every entry (zlib scale 0–9). Low: the model text compresses well even at
/// low levels, and writing must keep up with the mesher.
pub const DEFLATE_LEVEL: i64 = 2;

const CONTENT_TYPES: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">
 <Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>
 <Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>
</Types>
"#;

const RELS: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">
 <Relationship Target="/3D/3dmodel.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>
</Relationships>
"#;

const BUF_BYTES: usize = 1 << 20;
/// Upper bounds of one vertex and one triangle line of the model XML, for the ZIP64 decision.
const VERTEX_LINE_MAX: u64 = 100;
const TRIANGLE_LINE_MAX: u64 = 64;

/// Streaming 3MF writer (millimetres). See the module docs.
///
/// Drive it through the [`MeshSink`] protocol, then take the inner writer back with
/// [`ThreeMfWriter::into_inner`].
pub struct ThreeMfWriter<W: Write + Seek> {
    zip: Option<ZipWriter<W>>,
    done: Option<W>,
    name: String,
    path: String,
    buf: Vec<u8>,
    spill: Option<BufWriter<File>>,
    header: Option<MeshHeader>,
    vertices: u64,
    triangles: u64,
}

fn options(large: bool) -> SimpleFileOptions {
    SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(DEFLATE_LEVEL))
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644)
        .large_file(large)
}

/// Writes an ST_Number: shortest round-trip decimal, exponent form for extreme magnitudes.
fn number(buf: &mut Vec<u8>, v: f64) {
    let v = if v == 0.0 { 0.0 } else { v };
    let a = v.abs();
    // Writing into a Vec cannot fail.
    let _ = if a != 0.0 && !(1e-5..1e15).contains(&a) {
        write!(buf, "{v:e}")
    } else {
        write!(buf, "{v}")
    };
}

/// Appends the `<vertex …/>` line of `p` to `buf`, exactly as the writer writes it.
fn vertex_line(buf: &mut Vec<u8>, p: Point3) {
    buf.extend_from_slice(b"     <vertex x=\"");
    number(buf, p[0]);
    buf.extend_from_slice(b"\" y=\"");
    number(buf, p[1]);
    buf.extend_from_slice(b"\" z=\"");
    number(buf, p[2]);
    buf.extend_from_slice(b"\"/>\n");
}

/// Appends the `<triangle …/>` line of `ids` to `buf`, exactly as the writer writes it.
fn triangle_line(buf: &mut Vec<u8>, ids: [u32; 3]) {
    let [a, b, c] = ids;
    // Writing into a Vec cannot fail.
    let _ = writeln!(buf, "     <triangle v1=\"{a}\" v2=\"{b}\" v3=\"{c}\"/>");
}

/// The model text of a sample of a mesh, for size estimates: every vertex and triangle
/// streamed into it becomes the line the writer would write, in two separate texts. Unlike
/// [`ThreeMfWriter`] it accepts any ids in any order (a sample of a mesh is not a mesh), and
/// `begin`/`finish` do nothing.
#[derive(Debug, Clone, Default)]
pub struct SampleText {
    /// The `<vertex …/>` lines.
    pub vertices: Vec<u8>,
    /// Vertices received.
    pub vertex_count: u64,
    /// The `<triangle …/>` lines.
    pub triangles: Vec<u8>,
    /// Triangles received.
    pub triangle_count: u64,
}

impl MeshSink for SampleText {
    fn begin(&mut self, _header: &MeshHeader) -> Result<(), MeshError> {
        Ok(())
    }
    fn vertex(&mut self, _id: u32, p: Point3) -> Result<(), MeshError> {
        vertex_line(&mut self.vertices, p);
        self.vertex_count += 1;
        Ok(())
    }
    fn triangle(&mut self, ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        triangle_line(&mut self.triangles, ids);
        self.triangle_count += 1;
        Ok(())
    }
    fn finish(&mut self) -> Result<(), MeshError> {
        Ok(())
    }
}

/// A ZIP archive of one entry holding `text`, deflated as the writer deflates the model.
fn zipped(text: &[u8]) -> Result<u64, MeshError> {
    let err = |e: zip::result::ZipError| MeshError::Io {
        path: "<3mf size sample>".into(),
        source: std::io::Error::other(e),
    };
    let mut z = ZipWriter::new(std::io::Cursor::new(Vec::new()));
    z.start_file(MODEL_PATH, options(false)).map_err(err)?;
    z.write_all(text).map_err(|source| MeshError::Io {
        path: "<3mf size sample>".into(),
        source,
    })?;
    Ok(z.finish().map_err(err)?.into_inner().len() as u64)
}

/// Bytes `text` takes once deflated at [`DEFLATE_LEVEL`], as the model entry stores it (the
/// entry's own headers excluded): what a sample of model text costs in the file.
pub fn deflated_len(text: &[u8]) -> Result<u64, MeshError> {
    Ok(zipped(text)?.saturating_sub(zipped(&[])?))
}

/// Bytes of the 3MF package of an empty mesh named `name`: the container, the content types,
/// the relationships and the model's fixed XML, what a file costs besides its vertex and
/// triangle lines.
pub fn package_len(name: &str) -> Result<u64, MeshError> {
    let mut w = ThreeMfWriter::new(std::io::Cursor::new(Vec::new()), name);
    w.begin(&MeshHeader {
        vertices: 0,
        triangles: 0,
        bbox: crate::mesh::Aabb::empty(),
    })?;
    w.finish()?;
    Ok(w.into_inner()?.into_inner().len() as u64)
}

impl<W: Write + Seek> ThreeMfWriter<W> {
    /// A writer into `inner`, naming the object `name`; I/O errors name the file `<3mf output>`.
    pub fn new(inner: W, name: &str) -> Self {
        ThreeMfWriter {
            zip: Some(ZipWriter::new(inner)),
            done: None,
            name: name.to_string(),
            path: "<3mf output>".into(),
            buf: Vec::with_capacity(BUF_BYTES + 256),
            spill: None,
            header: None,
            vertices: 0,
            triangles: 0,
        }
    }

    /// Names the file in I/O errors.
    pub fn with_path(mut self, path: impl Into<String>) -> Self {
        self.path = path.into();
        self
    }

    /// Gives back the inner writer after a successful `finish`.
    pub fn into_inner(self) -> Result<W, MeshError> {
        self.done.ok_or_else(|| {
            MeshError::Protocol("3MF writer: into_inner before a successful finish".into())
        })
    }

    fn io(&self) -> impl FnOnce(std::io::Error) -> MeshError + '_ {
        move |source| MeshError::Io {
            path: self.path.clone(),
            source,
        }
    }

    fn zip_err(&self, e: zip::result::ZipError) -> MeshError {
        MeshError::Io {
            path: self.path.clone(),
            source: std::io::Error::other(e),
        }
    }

    fn zip(&mut self) -> Result<&mut ZipWriter<W>, MeshError> {
        self.zip
            .as_mut()
            .ok_or_else(|| MeshError::Protocol("3MF writer used after finish".into()))
    }

    fn flush_buf(&mut self) -> Result<(), MeshError> {
        let buf = std::mem::take(&mut self.buf);
        let r = self.zip()?.write_all(&buf);
        r.map_err(self.io())?;
        self.buf = buf;
        self.buf.clear();
        Ok(())
    }

    fn maybe_flush(&mut self) -> Result<(), MeshError> {
        if self.buf.len() >= BUF_BYTES {
            self.flush_buf()?;
        }
        Ok(())
    }
}

impl<W: Write + Seek> MeshSink for ThreeMfWriter<W> {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        if self.header.is_some() {
            return Err(MeshError::Protocol("3MF writer: begin called twice".into()));
        }
        if header.vertices > u64::from(u32::MAX) {
            return Err(MeshError::FormatLimit {
                format: "3MF",
                what: "vertex count (u32 indices)",
                value: header.vertices,
                limit: u64::from(u32::MAX),
            });
        }
        self.header = Some(*header);
        let text = header.vertices * VERTEX_LINE_MAX + header.triangles * TRIANGLE_LINE_MAX + 4096;
        let large = text >= u64::from(u32::MAX);
        let spill = tempfile::tempfile().map_err(self.io())?;
        self.spill = Some(BufWriter::with_capacity(BUF_BYTES, spill));
        let name = crate::io::xml::escape(&self.name);
        let generator = format!("soller {}", env!("CARGO_PKG_VERSION"));
        let r: Result<(), zip::result::ZipError> = (|| {
            let z = self
                .zip
                .as_mut()
                .ok_or(zip::result::ZipError::FileNotFound)?;
            z.start_file("[Content_Types].xml", options(false))?;
            z.write_all(CONTENT_TYPES.as_bytes())?;
            z.start_file("_rels/.rels", options(false))?;
            z.write_all(RELS.as_bytes())?;
            z.start_file(MODEL_PATH, options(large))?;
            Ok(())
        })();
        r.map_err(|e| self.zip_err(e))?;
        write!(
            self.buf,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <model unit=\"millimeter\" xml:lang=\"en-US\" xmlns=\"{CORE_NS}\">\n \
             <metadata name=\"Application\">{generator}</metadata>\n \
             <metadata name=\"Title\">{name}</metadata>\n \
             <resources>\n  <object id=\"1\" type=\"model\" name=\"{name}\">\n   <mesh>\n    \
             <vertices>\n"
        )
        .map_err(self.io())?;
        Ok(())
    }

    fn vertex(&mut self, id: u32, p: Point3) -> Result<(), MeshError> {
        if self.header.is_none() {
            return Err(MeshError::Protocol(
                "3MF writer: vertex before begin".into(),
            ));
        }
        if u64::from(id) != self.vertices {
            return Err(MeshError::Protocol(format!(
                "3MF writer: vertex id {id} arrived, expected {}",
                self.vertices
            )));
        }
        if !p.iter().all(|v| v.is_finite()) {
            return Err(MeshError::Protocol(format!("vertex {id} is {p:?}")));
        }
        self.vertices += 1;
        vertex_line(&mut self.buf, p);
        self.maybe_flush()
    }

    fn triangle(&mut self, ids: [u32; 3], _p: [Point3; 3]) -> Result<(), MeshError> {
        let Some(h) = self.header else {
            return Err(MeshError::Protocol(
                "3MF writer: triangle before begin".into(),
            ));
        };
        if ids.iter().any(|&i| u64::from(i) >= h.vertices) {
            return Err(MeshError::Protocol(format!(
                "3MF writer: triangle {ids:?} references a vertex beyond {}",
                h.vertices
            )));
        }
        let mut rec = [0u8; 12];
        for (k, i) in ids.iter().enumerate() {
            rec[4 * k..4 * k + 4].copy_from_slice(&i.to_le_bytes());
        }
        let path = self.path.clone();
        let spill = self
            .spill
            .as_mut()
            .ok_or_else(|| MeshError::Protocol("3MF writer: no spill file".into()))?;
        spill
            .write_all(&rec)
            .map_err(|source| MeshError::Io { path, source })?;
        self.triangles += 1;
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        let Some(h) = self.header else {
            return Err(MeshError::Protocol(
                "3MF writer: finish without begin".into(),
            ));
        };
        if h.vertices != self.vertices || h.triangles != self.triangles {
            return Err(MeshError::Protocol(format!(
                "3MF writer: header announced {} vertices and {} triangles, stream had {} and {}",
                h.vertices, h.triangles, self.vertices, self.triangles
            )));
        }
        self.buf
            .extend_from_slice(b"    </vertices>\n    <triangles>\n");
        let spill = self
            .spill
            .take()
            .ok_or_else(|| MeshError::Protocol("3MF writer: no spill file".into()))?;
        let mut file = spill.into_inner().map_err(|e| MeshError::Io {
            path: self.path.clone(),
            source: e.into_error(),
        })?;
        file.seek(SeekFrom::Start(0)).map_err(self.io())?;
        let mut r = BufReader::with_capacity(BUF_BYTES, file);
        let mut rec = [0u8; 12];
        for _ in 0..self.triangles {
            r.read_exact(&mut rec).map_err(self.io())?;
            let id = |k: usize| {
                u32::from_le_bytes([rec[4 * k], rec[4 * k + 1], rec[4 * k + 2], rec[4 * k + 3]])
            };
            triangle_line(&mut self.buf, [id(0), id(1), id(2)]);
            self.maybe_flush()?;
        }
        self.buf.extend_from_slice(
            b"    </triangles>\n   </mesh>\n  </object>\n </resources>\n <build>\n  \
              <item objectid=\"1\"/>\n </build>\n</model>\n",
        );
        self.flush_buf()?;
        let zip = self
            .zip
            .take()
            .ok_or_else(|| MeshError::Protocol("3MF writer: finish called twice".into()))?;
        let w = zip.finish().map_err(|e| self.zip_err(e))?;
        self.done = Some(w);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::IndexedMesh;
    use std::io::Cursor;

    fn tetra() -> IndexedMesh {
        IndexedMesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1e-7],
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        }
    }

    fn write(mesh: &IndexedMesh) -> Vec<u8> {
        let mut w = ThreeMfWriter::new(Cursor::new(Vec::new()), "t<&>");
        mesh.replay(&mut w).unwrap();
        w.into_inner().unwrap().into_inner()
    }

    #[test]
    fn package_layout_and_model_text() {
        let bytes = write(&tetra());
        let mut z = zip::ZipArchive::new(Cursor::new(bytes.clone())).unwrap();
        let names: Vec<String> = (0..z.len())
            .map(|i| z.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        assert_eq!(names, ["[Content_Types].xml", "_rels/.rels", MODEL_PATH]);
        let mut model = String::new();
        z.by_name(MODEL_PATH)
            .unwrap()
            .read_to_string(&mut model)
            .unwrap();
        assert!(model.contains("unit=\"millimeter\""));
        assert!(model.contains("name=\"t&lt;&amp;&gt;\""));
        assert!(
            model.contains("<vertex x=\"0\" y=\"0\" z=\"1e-7\"/>"),
            "{model}"
        );
        assert!(model.contains("<triangle v1=\"0\" v2=\"2\" v3=\"1\"/>"));
        assert_eq!(model.matches("<vertex ").count(), 4);
        assert_eq!(model.matches("<triangle ").count(), 4);
        // Deterministic: same input, same bytes.
        assert_eq!(write(&tetra()), bytes);
    }

    #[test]
    fn protocol_violations_are_errors() {
        let mut w = ThreeMfWriter::new(Cursor::new(Vec::new()), "t");
        let m = tetra();
        let mut h = MeshHeader {
            vertices: 4,
            triangles: 5,
            bbox: crate::mesh::Aabb::empty(),
        };
        w.begin(&h).unwrap();
        for (i, p) in m.positions.iter().enumerate() {
            w.vertex(i as u32, *p).unwrap();
        }
        assert!(w.triangle([0, 1, 9], [[0.0; 3]; 3]).is_err());
        w.triangle([0, 1, 2], [[0.0; 3]; 3]).unwrap();
        assert!(w.finish().is_err(), "count mismatch must fail");
        h.triangles = 0;
        let mut w = ThreeMfWriter::new(Cursor::new(Vec::new()), "t");
        w.begin(&h).unwrap();
        assert!(w.vertex(1, [0.0; 3]).is_err(), "ids must start at 0");
    }
}
