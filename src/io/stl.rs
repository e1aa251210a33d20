//! STL: a streaming binary writer and a reader for binary and ASCII files.
//!
//! # Design
//!
//! [`StlWriter`] is a [`MeshSink`] that keeps no vertex table: every `triangle` call carries
//! its three positions, which are encoded (f32 unit normal, three f32 vertices, u16
//! attribute 0) into a reusable 1 MiB buffer that is handed to the inner writer with
//! `write_all` whenever it fills. Memory is bounded by that buffer whatever the mesh size.
//! The 80-byte header is ASCII (`soller <version> binary STL, units: mm`, space padded) and
//! deliberately does not start with `solid`, so naive readers do not mistake it for ASCII.
//!
//! [`read_stl`] reads either flavour. A file is binary when its size is exactly
//! `84 + 50·n`, `n` being the little-endian u32 at byte 80 — this is checked first, because
//! binary files whose header starts with `solid` exist in the wild; otherwise a file that
//! starts with `solid` is parsed as ASCII. STL has no shared vertices, so the reader
//! **welds by position**: vertices with bit-identical f32 coordinates (with −0.0 taken as
//! 0.0) become one vertex, numbered in order of first appearance, which makes the result
//! deterministic and lets the validator see the real topology.
//!
//! # Why not `stl_io`
//!
//! `stl_io` (0.8) writes only from a complete triangle iterator with a zeroed header, and its
//! reader lacks every case the reader here exists for: it takes a file whose first line starts
//! with `solid ` for ASCII, so the binary files in the wild whose header starts with `solid`
//! fail; its binary reader never compares the announced count with the file size (a truncated
//! or mis-counted file gives a bare end-of-file error, not the counts), accepts non-finite
//! coordinates, and welds `-0.0` and `0.0` apart; its ASCII reader wants exactly one token
//! layout per line, three vertices per facet (no polygon facets), one solid, and reports no
//! line numbers. What is left here is exactly those cases, so the crate would add a
//! dependency without removing code.

use std::fs::File;
use std::io::{BufReader, Read, Write};
use std::path::Path;

use rustc_hash::FxHashMap;

use crate::mesh::{IndexedMesh, MeshError, MeshHeader, MeshSink, Point3};

/// Size of one binary STL triangle record in bytes.
const RECORD: usize = 50;
/// Triangles per output buffer (about 1 MiB).
const RECORDS_PER_BUFFER: usize = 20_971;

/// The 80-byte binary STL header written by soller.
pub fn stl_header() -> [u8; 80] {
    let mut h = [b' '; 80];
    let text = format!("soller {} binary STL, units: mm", env!("CARGO_PKG_VERSION"));
    let n = text.len().min(80);
    h[..n].copy_from_slice(&text.as_bytes()[..n]);
    h
}

/// Streaming binary STL writer (millimetres). See the module docs.
///
/// Drive it through the [`MeshSink`] protocol, then take the inner writer back with
/// [`StlWriter::into_inner`]. `finish` flushes the buffer and fails with
/// [`MeshError::Protocol`] if the number of triangles differs from the header's.
pub struct StlWriter<W: Write> {
    inner: W,
    path: String,
    buf: Vec<u8>,
    expected: Option<u64>,
    written: u64,
}

impl<W: Write> StlWriter<W> {
    /// A writer into `inner`; I/O errors name the file as `<stl output>`.
    pub fn new(inner: W) -> Self {
        Self::with_path(inner, "<stl output>")
    }

    /// A writer into `inner`; I/O errors name the file as `path`.
    pub fn with_path(inner: W, path: impl Into<String>) -> Self {
        StlWriter {
            inner,
            path: path.into(),
            buf: Vec::with_capacity(RECORDS_PER_BUFFER * RECORD),
            expected: None,
            written: 0,
        }
    }

    /// Gives back the inner writer (call after `finish`; unflushed data is discarded).
    pub fn into_inner(self) -> W {
        self.inner
    }

    /// Triangles written so far.
    pub fn triangles_written(&self) -> u64 {
        self.written
    }

    fn io(&self, source: std::io::Error) -> MeshError {
        MeshError::Io {
            path: self.path.clone(),
            source,
        }
    }

    fn flush_buf(&mut self) -> Result<(), MeshError> {
        if !self.buf.is_empty() {
            if let Err(e) = self.inner.write_all(&self.buf) {
                return Err(self.io(e));
            }
            self.buf.clear();
        }
        Ok(())
    }
}

/// Unit normal of a triangle from its f64 positions (zero for a degenerate triangle).
#[inline]
pub fn unit_normal(p: &[Point3; 3]) -> [f32; 3] {
    let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let v = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        [
            (n[0] / len) as f32,
            (n[1] / len) as f32,
            (n[2] / len) as f32,
        ]
    } else {
        [0.0; 3]
    }
}

impl<W: Write> MeshSink for StlWriter<W> {
    fn begin(&mut self, header: &MeshHeader) -> Result<(), MeshError> {
        if self.expected.is_some() {
            return Err(MeshError::Protocol("StlWriter: begin called twice".into()));
        }
        let count = u32::try_from(header.triangles).map_err(|_| MeshError::FormatLimit {
            format: "binary STL",
            what: "triangle count (u32)",
            value: header.triangles,
            limit: u64::from(u32::MAX),
        })?;
        self.expected = Some(header.triangles);
        self.buf.extend_from_slice(&stl_header());
        self.buf.extend_from_slice(&count.to_le_bytes());
        Ok(())
    }

    fn vertex(&mut self, _id: u32, _p: Point3) -> Result<(), MeshError> {
        Ok(())
    }

    #[inline]
    fn triangle(&mut self, _ids: [u32; 3], p: [Point3; 3]) -> Result<(), MeshError> {
        let n = unit_normal(&p);
        let mut rec = [0u8; RECORD];
        let vals = [
            n[0],
            n[1],
            n[2],
            p[0][0] as f32,
            p[0][1] as f32,
            p[0][2] as f32,
            p[1][0] as f32,
            p[1][1] as f32,
            p[1][2] as f32,
            p[2][0] as f32,
            p[2][1] as f32,
            p[2][2] as f32,
        ];
        for (k, v) in vals.iter().enumerate() {
            rec[4 * k..4 * k + 4].copy_from_slice(&v.to_le_bytes());
        }
        // bytes 48..50: attribute byte count, 0.
        self.buf.extend_from_slice(&rec);
        self.written += 1;
        if self.buf.len() >= RECORDS_PER_BUFFER * RECORD {
            self.flush_buf()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), MeshError> {
        let Some(expected) = self.expected else {
            return Err(MeshError::Protocol(
                "StlWriter: finish without begin".into(),
            ));
        };
        self.flush_buf()?;
        if let Err(e) = self.inner.flush() {
            return Err(self.io(e));
        }
        if self.written != expected {
            return Err(MeshError::Protocol(format!(
                "StlWriter: header announced {expected} triangles, {} were written",
                self.written
            )));
        }
        Ok(())
    }
}

/// Welds vertices by bit-identical f32 position (−0.0 = 0.0), ids in first-appearance order.
#[derive(Default)]
struct Welder {
    map: FxHashMap<[u32; 3], u32>,
    mesh: IndexedMesh,
}

impl Welder {
    fn id(&mut self, p: [f32; 3]) -> Result<u32, String> {
        // `+ 0.0` turns -0.0 into 0.0 and leaves every other value unchanged.
        let p = p.map(|c| c + 0.0);
        let key = p.map(f32::to_bits);
        let next = self.mesh.positions.len();
        match self.map.get(&key) {
            Some(&id) => Ok(id),
            None => {
                let id = u32::try_from(next)
                    .map_err(|_| "more than 2^32 distinct vertices".to_string())?;
                self.map.insert(key, id);
                self.mesh
                    .positions
                    .push([f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]);
                Ok(id)
            }
        }
    }

    fn triangle(&mut self, v: [[f32; 3]; 3]) -> Result<(), String> {
        let ids = [self.id(v[0])?, self.id(v[1])?, self.id(v[2])?];
        self.mesh.triangles.push(ids);
        Ok(())
    }
}

/// The two flavours of STL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StlFlavor {
    /// 80-byte header, u32 count, 50-byte records.
    Binary,
    /// `solid … facet normal … endsolid` text.
    Ascii,
}

/// Reads a binary or ASCII STL file and welds it by position (see the module docs).
///
/// Errors: [`MeshError::Io`] if the file cannot be read, [`MeshError::Parse`] (with the
/// reason: truncated, bad triangle count, non-finite coordinate, bad ASCII token) if it is
/// not a valid STL file.
pub fn read_stl(path: &Path) -> Result<IndexedMesh, MeshError> {
    read_stl_flavor(path).map(|(m, _)| m)
}

/// As [`read_stl`], also telling which flavour the file was.
pub fn read_stl_flavor(path: &Path) -> Result<(IndexedMesh, StlFlavor), MeshError> {
    let name = path.display().to_string();
    let io = |source| MeshError::Io {
        path: name.clone(),
        source,
    };
    let file = File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    read_stl_from(BufReader::with_capacity(1 << 20, file), size, &name)
}

/// As [`read_stl_flavor`], from bytes in memory; `name` stands for the file in messages.
pub fn parse_stl(bytes: &[u8], name: &str) -> Result<(IndexedMesh, StlFlavor), MeshError> {
    read_stl_from(bytes, bytes.len() as u64, name)
}

/// Reads an STL of `size` bytes from `r`.
fn read_stl_from<R: Read>(
    mut r: R,
    size: u64,
    name: &str,
) -> Result<(IndexedMesh, StlFlavor), MeshError> {
    let io = |source| MeshError::Io {
        path: name.to_string(),
        source,
    };
    let parse = |reason: String| MeshError::Parse {
        path: name.to_string(),
        format: "STL",
        reason,
    };
    let mut head = Vec::with_capacity(84);
    (&mut r).take(84).read_to_end(&mut head).map_err(io)?;
    let looks_ascii = {
        let start = head
            .iter()
            .position(|b| !b.is_ascii_whitespace())
            .unwrap_or(head.len());
        head[start..].len() >= 5 && head[start..start + 5].eq_ignore_ascii_case(b"solid")
    };
    if head.len() == 84 {
        let n = u32::from_le_bytes([head[80], head[81], head[82], head[83]]);
        let need = 84 + 50 * u64::from(n);
        if need == size {
            return read_binary(&mut r, n)
                .map(|m| (m, StlFlavor::Binary))
                .map_err(parse);
        }
        if !looks_ascii {
            return Err(parse(if size < need {
                format!(
                    "truncated binary STL: the header announces {n} triangles ({need} bytes) \
                     but the file has {size} bytes"
                )
            } else {
                format!(
                    "bad triangle count: the header announces {n} triangles ({need} bytes) \
                     but the file has {size} bytes"
                )
            }));
        }
    } else if !looks_ascii {
        return Err(parse(format!(
            "truncated: {size} bytes, a binary STL has at least 84"
        )));
    }
    let mut text = head;
    r.read_to_end(&mut text).map_err(io)?;
    read_ascii(&text)
        .map(|m| (m, StlFlavor::Ascii))
        .map_err(|reason| {
            if size >= 84 {
                parse(format!(
                    "{reason} (read as ASCII because it starts with `solid`; its size does not \
                 match a binary STL either)"
                ))
            } else {
                parse(reason)
            }
        })
}

fn read_binary<R: Read>(r: &mut R, n: u32) -> Result<IndexedMesh, String> {
    let mut w = Welder::default();
    w.mesh.triangles.reserve(n as usize);
    // A closed mesh has about half as many vertices as triangles; `n` was checked against
    // the file size, so this is bounded by the input.
    w.mesh.positions.reserve(n as usize / 2 + 3);
    w.map.reserve(n as usize / 2 + 3);
    let mut buf = vec![0u8; RECORD * 4096];
    let mut left = n as usize;
    let mut index = 0usize;
    while left > 0 {
        let k = left.min(4096);
        r.read_exact(&mut buf[..k * RECORD])
            .map_err(|e| format!("truncated at triangle {index}: {e}"))?;
        for rec in buf[..k * RECORD].chunks_exact(RECORD) {
            let f = |i: usize| f32::from_le_bytes([rec[i], rec[i + 1], rec[i + 2], rec[i + 3]]);
            let mut v = [[0f32; 3]; 3];
            for (j, vj) in v.iter_mut().enumerate() {
                for (c, x) in vj.iter_mut().enumerate() {
                    *x = f(12 + 12 * j + 4 * c);
                    if !x.is_finite() {
                        return Err(format!(
                            "non-finite coordinate {x} in triangle {index}, vertex {j}"
                        ));
                    }
                }
            }
            w.triangle(v)?;
            index += 1;
        }
        left -= k;
    }
    Ok(w.mesh)
}

/// ASCII STL tokens with their line numbers, produced lazily (memory stays bounded by the
/// text itself). The rest of a `solid`/`endsolid` line is the solid's free-text name and is
/// skipped, so a name such as "solid facet test" is never mistaken for keywords.
struct Tokens<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    rest: std::str::SplitWhitespace<'a>,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Tokens {
            lines: text.lines().enumerate(),
            rest: "".split_whitespace(),
            line: 0,
        }
    }

    fn next(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some(t) = self.rest.next() {
                return Some((self.line, t));
            }
            let (i, text) = self.lines.next()?;
            self.line = i + 1;
            let mut it = text.split_whitespace();
            match it.next() {
                None => {}
                Some(t) if t.eq_ignore_ascii_case("solid") => {
                    self.rest = "".split_whitespace();
                    return Some((self.line, "solid"));
                }
                Some(t) if t.eq_ignore_ascii_case("endsolid") => {
                    self.rest = "".split_whitespace();
                    return Some((self.line, "endsolid"));
                }
                Some(t) => {
                    self.rest = it;
                    return Some((self.line, t));
                }
            }
        }
    }

    fn need(&mut self) -> Result<(usize, &'a str), String> {
        self.next()
            .ok_or_else(|| "truncated ASCII STL: unexpected end of file".to_string())
    }

    fn keyword(&mut self, word: &str) -> Result<(), String> {
        let (ln, t) = self.need()?;
        if t.eq_ignore_ascii_case(word) {
            Ok(())
        } else {
            Err(format!("line {ln}: expected `{word}`, found `{t}`"))
        }
    }

    fn number(&mut self, what: &str) -> Result<f32, String> {
        let (ln, t) = self.need()?;
        let x: f32 = t
            .parse()
            .map_err(|_| format!("line {ln}: {what} `{t}` is not a number"))?;
        if x.is_finite() {
            Ok(x)
        } else {
            Err(format!("line {ln}: non-finite {what} `{t}`"))
        }
    }
}

fn read_ascii(text: &[u8]) -> Result<IndexedMesh, String> {
    let text = std::str::from_utf8(text)
        .map_err(|e| format!("ASCII STL is not valid UTF-8 (at byte {})", e.valid_up_to()))?;
    let mut w = Welder::default();
    let mut tk = Tokens::new(text);
    let mut in_solid = false;
    let mut seen_solid = false;
    let mut poly: Vec<[f32; 3]> = Vec::with_capacity(3);
    while let Some((ln, t)) = tk.next() {
        if !in_solid {
            if t == "solid" {
                in_solid = true;
                seen_solid = true;
                continue;
            }
            return Err(format!("line {ln}: expected `solid`, found `{t}`"));
        }
        if t == "endsolid" {
            in_solid = false;
            continue;
        }
        if !t.eq_ignore_ascii_case("facet") {
            return Err(format!(
                "line {ln}: expected `facet` or `endsolid`, found `{t}`"
            ));
        }
        tk.keyword("normal")?;
        for _ in 0..3 {
            // The stored normal is ignored (recomputed from the vertices when needed), but
            // it must still be a number.
            tk.number("normal component")?;
        }
        tk.keyword("outer")?;
        tk.keyword("loop")?;
        poly.clear();
        loop {
            let (ln, t) = tk.need()?;
            if t.eq_ignore_ascii_case("endloop") {
                break;
            }
            if !t.eq_ignore_ascii_case("vertex") {
                return Err(format!(
                    "line {ln}: expected `vertex` or `endloop`, found `{t}`"
                ));
            }
            poly.push([
                tk.number("coordinate")?,
                tk.number("coordinate")?,
                tk.number("coordinate")?,
            ]);
        }
        if poly.len() < 3 {
            return Err(format!(
                "line {ln}: facet with {} vertices, at least 3 needed",
                poly.len()
            ));
        }
        // A polygon with more than three vertices (rare) is split as a fan.
        for k in 1..poly.len() - 1 {
            w.triangle([poly[0], poly[k], poly[k + 1]])?;
        }
        tk.keyword("endfacet")?;
    }
    if in_solid {
        return Err("truncated ASCII STL: missing `endsolid`".into());
    }
    if !seen_solid {
        return Err("ASCII STL does not start with `solid`".into());
    }
    Ok(w.mesh)
}
