//! What a file is, told from its content (never from its name alone), before any parser
//! runs: so that `soller check` reads each mesh format with its reader and names anything
//! else it is given (a 3MF is not mistaken for a "truncated binary STL", a STEP file or an
//! HTML report is named as such).
//!
//! Definite signatures are tried first (the GLB magic, ZIP's local-header signature with a
//! 3MF model relationship or part inside, `ISO-10303-21;`, `ply`, `%PDF-`, PNG, gzip); then
//! a binary STL, which has no signature but whose size must be exactly 84 + 50·n for the
//! count n at byte 80 (tried before ASCII, because binary headers that start with `solid`
//! exist); then text: ASCII STL (`solid`), HTML, SVG and other XML, JSON (glTF JSON named
//! apart), OBJ (every statement one of OBJ's keywords, at least one `v`), DXF. Anything else
//! is unknown, described by its first bytes.

use std::io::Read;
use std::path::Path;

/// Bytes read to tell a file's kind.
const HEAD: usize = 4096;

/// A file's kind, as far as soller's readers care.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileKind {
    /// Binary STL (its size matches its triangle count).
    StlBinary,
    /// ASCII STL (`solid …`).
    StlAscii,
    /// glTF 2.0 binary.
    Glb,
    /// A 3MF package (a ZIP with a 3D model relationship or part).
    ThreeMf,
    /// Wavefront OBJ text.
    Obj,
    /// STEP (ISO 10303-21), with its `FILE_SCHEMA` when found.
    Step {
        /// The schema named in the header, e.g. `AUTOMOTIVE_DESIGN { 1 0 10303 214 1 1 1 1 }`.
        schema: Option<String>,
    },
    /// PLY, with its `format` line (`ascii 1.0`, `binary_little_endian 1.0`, …).
    Ply {
        /// The format line's value.
        format: Option<String>,
    },
    /// An HTML document.
    Html,
    /// An SVG drawing.
    Svg,
    /// Another XML document, with its root element's name.
    Xml {
        /// Name of the first element.
        root: Option<String>,
    },
    /// glTF JSON (`.gltf`), whose buffers live in other files or data URIs.
    GltfJson,
    /// Another JSON document.
    Json,
    /// A DXF drawing.
    Dxf,
    /// A ZIP archive that is not a 3MF package.
    Zip,
    /// A PDF document.
    Pdf,
    /// A PNG image.
    Png,
    /// gzip-compressed data.
    Gzip,
    /// Text in no format above.
    Text,
    /// An empty file.
    Empty,
    /// Binary data in no format above, with its first bytes in hex.
    Unknown {
        /// Up to 8 leading bytes, hex, space separated.
        first_bytes: String,
    },
}

impl FileKind {
    /// What was found, as a phrase for messages ("a STEP file (ISO 10303-21) …").
    pub fn describe(&self) -> String {
        match self {
            FileKind::StlBinary => "a binary STL mesh".into(),
            FileKind::StlAscii => "an ASCII STL mesh".into(),
            FileKind::Glb => "a glTF 2.0 binary (GLB)".into(),
            FileKind::ThreeMf => "a 3MF package".into(),
            FileKind::Obj => "a Wavefront OBJ mesh".into(),
            FileKind::Step { schema } => match schema {
                Some(s) => format!("a STEP file (ISO 10303-21, schema {s}), a B-rep, not a mesh"),
                None => "a STEP file (ISO 10303-21), a B-rep, not a mesh".into(),
            },
            FileKind::Ply { format } => match format {
                Some(f) => format!("a PLY mesh (format {f})"),
                None => "a PLY mesh".into(),
            },
            FileKind::Html => "an HTML document".into(),
            FileKind::Svg => "an SVG drawing".into(),
            FileKind::Xml { root } => match root {
                Some(r) => format!("an XML document (root element <{r}>)"),
                None => "an XML document".into(),
            },
            FileKind::GltfJson => {
                "a glTF JSON file (.gltf, buffers outside the file); export it as GLB".into()
            }
            FileKind::Json => "a JSON document".into(),
            FileKind::Dxf => "a DXF drawing".into(),
            FileKind::Zip => "a ZIP archive without a 3MF model part".into(),
            FileKind::Pdf => "a PDF document".into(),
            FileKind::Png => "a PNG image".into(),
            FileKind::Gzip => "gzip-compressed data".into(),
            FileKind::Text => "a text file in no mesh format".into(),
            FileKind::Empty => "an empty file".into(),
            FileKind::Unknown { first_bytes } => {
                format!("binary data in no known format (first bytes {first_bytes})")
            }
        }
    }
}

/// Tells the kind of the file at `path` from its first bytes, its size and, for a ZIP, its
/// entry names.
pub fn identify(path: &Path) -> std::io::Result<FileKind> {
    let mut f = std::fs::File::open(path)?;
    let size = f.metadata()?.len();
    let mut head = Vec::with_capacity(HEAD);
    (&mut f).take(HEAD as u64).read_to_end(&mut head)?;
    if head.starts_with(b"PK\x03\x04") {
        return Ok(zip_kind(path));
    }
    Ok(identify_bytes(&head, size))
}

fn zip_kind(path: &Path) -> FileKind {
    let Ok(file) = std::fs::File::open(path) else {
        return FileKind::Zip;
    };
    let Ok(zip) = zip::ZipArchive::new(std::io::BufReader::new(file)) else {
        return FileKind::Zip;
    };
    let is_3mf = zip.file_names().flatten().any(|n| {
        n.eq_ignore_ascii_case("3D/3dmodel.model")
            || (n.starts_with("3D/") && n.to_ascii_lowercase().ends_with(".model"))
    });
    if is_3mf {
        FileKind::ThreeMf
    } else {
        FileKind::Zip
    }
}

/// Tells the kind from the first bytes `head` (up to 4 KiB) of a file of `size` bytes; a ZIP
/// is reported as [`FileKind::Zip`] (its entries need [`identify`]).
pub fn identify_bytes(head: &[u8], size: u64) -> FileKind {
    if head.is_empty() {
        return FileKind::Empty;
    }
    if head.starts_with(b"glTF") {
        return FileKind::Glb;
    }
    if head.starts_with(b"PK\x03\x04") {
        return FileKind::Zip;
    }
    if head.starts_with(b"%PDF-") {
        return FileKind::Pdf;
    }
    if head.starts_with(b"\x89PNG\r\n\x1a\n") {
        return FileKind::Png;
    }
    if head.starts_with(b"\x1f\x8b") {
        return FileKind::Gzip;
    }
    if head.len() >= 84 {
        let n = u32::from_le_bytes([head[80], head[81], head[82], head[83]]);
        if size == 84 + 50 * u64::from(n) {
            return FileKind::StlBinary;
        }
    }
    let text = String::from_utf8_lossy(head);
    let t = text.trim_start_matches('\u{feff}').trim_start();
    if t.starts_with("ISO-10303-21;") {
        return FileKind::Step {
            schema: between(t, "FILE_SCHEMA(('", "'"),
        };
    }
    if t.starts_with("ply\n") || t.starts_with("ply\r\n") {
        let format = t
            .lines()
            .find_map(|l| l.strip_prefix("format "))
            .map(|f| f.trim().to_string());
        return FileKind::Ply { format };
    }
    let binary = head
        .iter()
        .any(|&b| b == 0 || (b < 0x20 && !matches!(b, b'\t' | b'\n' | b'\r' | 0x0c)));
    if binary {
        let first_bytes = head
            .iter()
            .take(8)
            .map(|b| format!("{b:02x}"))
            .collect::<Vec<_>>()
            .join(" ");
        return FileKind::Unknown { first_bytes };
    }
    let lower = t.chars().take(512).collect::<String>().to_ascii_lowercase();
    if lower.len() >= 5 && lower.starts_with("solid") {
        return FileKind::StlAscii;
    }
    if lower.starts_with("<!doctype html") || lower.starts_with("<html") {
        return FileKind::Html;
    }
    if lower.starts_with('<') {
        if lower.contains("<svg") {
            return FileKind::Svg;
        }
        if lower.contains("<html") {
            return FileKind::Html;
        }
        let root = first_element(t);
        return FileKind::Xml { root };
    }
    if lower.starts_with('{') || lower.starts_with('[') {
        if lower.contains("\"asset\"") && t.contains("\"version\"") {
            return FileKind::GltfJson;
        }
        return FileKind::Json;
    }
    if looks_like_obj(t, head.len() < HEAD) {
        return FileKind::Obj;
    }
    if looks_like_dxf(t) {
        return FileKind::Dxf;
    }
    FileKind::Text
}

fn between(s: &str, start: &str, end: &str) -> Option<String> {
    let a = s.find(start)? + start.len();
    let b = s[a..].find(end)?;
    Some(s[a..a + b].to_string())
}

/// The first element name after any `<?…?>`, `<!…>` prologue.
fn first_element(t: &str) -> Option<String> {
    let mut rest = t;
    loop {
        let i = rest.find('<')?;
        rest = &rest[i + 1..];
        if rest.starts_with('?') || rest.starts_with('!') {
            continue;
        }
        let name: String = rest
            .chars()
            .take_while(|c| !c.is_whitespace() && !matches!(c, '>' | '/'))
            .collect();
        return (!name.is_empty()).then_some(name);
    }
}

/// Every statement line an OBJ keyword and at least one vertex. When the head is only a
/// prefix of the file, its last (possibly cut) line is not judged.
fn looks_like_obj(t: &str, whole_file: bool) -> bool {
    const KEYWORDS: [&str; 16] = [
        "v", "vt", "vn", "vp", "f", "l", "p", "o", "g", "s", "mtllib", "usemtl", "cstype", "deg",
        "curv", "surf",
    ];
    let mut lines: Vec<&str> = t.lines().collect();
    if !whole_file {
        lines.pop();
    }
    let mut vertices = 0;
    for l in lines {
        let l = l.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let word = l.split_whitespace().next().unwrap_or("");
        if !KEYWORDS.contains(&word) {
            return false;
        }
        vertices += usize::from(word == "v");
    }
    vertices > 0
}

/// A DXF starts with group code 0 and `SECTION` (or a 999 comment).
fn looks_like_dxf(t: &str) -> bool {
    let mut it = t.lines().map(str::trim);
    matches!(
        (it.next(), it.next()),
        (Some("0"), Some("SECTION")) | (Some("999"), _)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind(s: &[u8]) -> FileKind {
        identify_bytes(s, s.len() as u64)
    }

    #[test]
    fn signatures_and_text_formats() {
        assert_eq!(kind(b"glTF\x02\0\0\0"), FileKind::Glb);
        assert!(matches!(
            kind(b"ISO-10303-21;\nHEADER;\nFILE_SCHEMA(('AP242'));"),
            FileKind::Step { schema: Some(s) } if s == "AP242"
        ));
        assert!(matches!(
            kind(b"ply\nformat ascii 1.0\nelement vertex 3\n"),
            FileKind::Ply { format: Some(f) } if f == "ascii 1.0"
        ));
        assert_eq!(kind(b"<!DOCTYPE html>\n<html>"), FileKind::Html);
        assert_eq!(
            kind(b"<?xml version=\"1.0\"?>\n<svg xmlns=\"\">"),
            FileKind::Svg
        );
        assert_eq!(
            kind(b"<?xml version=\"1.0\"?><model unit=\"mm\">"),
            FileKind::Xml {
                root: Some("model".into())
            }
        );
        assert_eq!(
            kind(b"{\"asset\": {\"version\": \"2.0\"}}"),
            FileKind::GltfJson
        );
        assert_eq!(kind(b"{\"name\": \"x\"}"), FileKind::Json);
        assert_eq!(
            kind(b"# cube\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            FileKind::Obj
        );
        assert_eq!(kind(b"solid x\nfacet normal 0 0 1\n"), FileKind::StlAscii);
        assert_eq!(kind(b"  0\nSECTION\n  2\nHEADER\n"), FileKind::Dxf);
        assert_eq!(kind(b"hello, this is prose\n"), FileKind::Text);
        assert_eq!(kind(b""), FileKind::Empty);
        assert!(matches!(kind(b"\x00\x01\x02"), FileKind::Unknown { .. }));
    }

    /// A binary STL whose header starts with `solid` is binary by its size; with a size that
    /// does not match it is neither a binary STL nor, holding binary bytes, an ASCII one.
    #[test]
    fn binary_stl_by_size() {
        let mut b = vec![b' '; 84 + 50];
        b[..5].copy_from_slice(b"solid");
        b[80..84].copy_from_slice(&1u32.to_le_bytes());
        assert_eq!(kind(&b), FileKind::StlBinary);
        assert!(matches!(
            identify_bytes(&b, 84 + 100),
            FileKind::Unknown { .. }
        ));
        let text = b"solid cube\nfacet normal 0 0 1\n";
        assert_eq!(identify_bytes(text, 84 + 50), FileKind::StlAscii);
    }
}
