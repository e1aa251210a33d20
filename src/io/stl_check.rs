//! The full check of a binary STL in bounded memory: [`check_binary_stl`].
//!
//! # Design
//!
//! `read_stl` + `check_mesh` hold the welded mesh, the weld map and the incidence table
//! (about 44 bytes per triangle: 1 GB for 24 M triangles). Here nothing of size F is held;
//! what is, is per vertex (8⅛ bytes: union–find, degrees, use bits) or per corner bit (the
//! first-appearance bit set, ¼ byte per triangle), and everything else spills to temporary
//! files (a [`tempfile::TempDir`], removed on return) in sequential runs:
//!
//! 1. **Spill the corners.** The STL is streamed once: its bounding box is taken, and each
//!    corner's weld key (the f32 bits, −0.0 as 0.0, as `read_stl` welds) is appended with its
//!    corner number to one of P bucket files chosen by a hash of the key, P large enough that
//!    one bucket's keys fit the budget even if no two corners share a position (at most
//!    256 buckets).
//! 2. **Weld bucket by bucket.** A bucket's records arrive in corner order, so a hash map from
//!    key to the first corner that had it gives every record's first corner c₀; c₀ is written
//!    back (one u64 per record, same order) and marked in a bit set over the corners. The
//!    vertex id of c₀ is then its rank among the marked corners: ids in order of first
//!    appearance, exactly `read_stl`'s numbering.
//! 3. **Pass 1.** The STL is streamed again beside the c₀ runs (a corner's bucket is its
//!    key's hash again, and each run is in corner order): each
//!    triangle gets its ids and its positions, is fed to [`BoundedCheck::triangle`] and its
//!    ids are appended to a triangle run (12 bytes each).
//! 4. **Pass 2**, range by range of vertices ([`BoundedCheck::ranges`]), each replaying the
//!    triangle run.
//!
//! The report is [`check_mesh`](crate::validate::check_mesh)'s of `read_stl`'s mesh, bit for
//! bit (`validate::bounded`). Below [`in_memory_fits`] the caller keeps the in-memory path,
//! which is faster for small files. Only binary STL streams: ASCII STL is text that has to be
//! parsed whole, GLB/3MF/OBJ/PLY are read by their crates into memory.

use std::fs::File;
use std::hash::{BuildHasher, Hasher};
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::Path;

use rustc_hash::{FxBuildHasher, FxHashMap};

use crate::mesh::{Aabb, MeshError};
use crate::validate::{BoundedCheck, MeshReport};

/// Size of one binary STL triangle record.
const RECORD: usize = 50;
/// Bytes of one spilled corner record: key (3 × u32) and corner number (u64).
const CORNER_BYTES: usize = 20;
/// Weld-map bytes per key, with the hash table's slack (entry 24 B at ≥ ½ load).
const MAP_BYTES_PER_KEY: u64 = 56;
/// Buffer of each spilled run.
const RUN_BUFFER: usize = 1 << 16;
/// Bytes per triangle the in-memory path needs (measured: 1.05 GB for 24 M triangles).
pub const IN_MEMORY_BYTES_PER_TRIANGLE: u64 = 48;
/// The default budget of `soller check` for its spilled structures, bytes.
pub const DEFAULT_BUDGET: u64 = 96 << 20;

/// True when the in-memory path for `triangles` triangles stays within `budget` bytes.
pub fn in_memory_fits(triangles: u64, budget: u64) -> bool {
    triangles.saturating_mul(IN_MEMORY_BYTES_PER_TRIANGLE) <= budget
}

/// What the bounded check did besides the report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundedStats {
    /// Weld buckets spilled (1: the weld map fitted the budget whole).
    pub buckets: usize,
    /// Vertex ranges of pass 2 (each replays the triangle run).
    pub ranges: usize,
}

/// Checks the binary STL at `path` in bounded memory (see the module docs): the report
/// [`check_mesh`](crate::validate::check_mesh) gives for [`read_stl`](super::stl::read_stl)'s
/// mesh, with at most about `budget` bytes of weld map and incidence besides 8⅛ bytes per
/// vertex. `Ok(None)` when the file is not a binary STL of consistent size (the caller reads
/// it the ordinary way, which says what is wrong).
///
/// Errors: [`MeshError::Io`] on a read or temporary-file failure, [`MeshError::Parse`] on a
/// non-finite coordinate (as `read_stl`).
pub fn check_binary_stl(
    path: &Path,
    budget: u64,
) -> Result<Option<(MeshReport, BoundedStats)>, MeshError> {
    let name = path.display().to_string();
    let io = |source: std::io::Error| MeshError::Io {
        path: name.clone(),
        source,
    };
    let mut file = File::open(path).map_err(io)?;
    let size = file.metadata().map_err(io)?.len();
    let mut head = [0u8; 84];
    if size < 84 {
        return Ok(None);
    }
    file.read_exact(&mut head).map_err(io)?;
    let n = u64::from(u32::from_le_bytes([head[80], head[81], head[82], head[83]]));
    if 84 + RECORD as u64 * n != size {
        return Ok(None);
    }
    let tmp = tempfile::Builder::new()
        .prefix("soller-check-")
        .tempdir()
        .map_err(io)?;
    let tio = |source: std::io::Error| MeshError::Io {
        path: tmp.path().display().to_string(),
        source,
    };
    let corners = 3 * n;
    let buckets = (corners * MAP_BYTES_PER_KEY)
        .div_ceil(budget.max(1))
        .clamp(1, 256) as usize;
    let hasher = FxBuildHasher;
    let bucket_of = |key: &[u32; 3]| -> usize {
        let mut h = hasher.build_hasher();
        h.write_u32(key[0]);
        h.write_u32(key[1]);
        h.write_u32(key[2]);
        // The high bits: FxHasher's low bits are weak.
        ((h.finish() >> 32) % buckets as u64) as usize
    };
    let run = |name: String| -> Result<BufWriter<File>, MeshError> {
        File::create(tmp.path().join(name))
            .map(|f| BufWriter::with_capacity(RUN_BUFFER, f))
            .map_err(tio)
    };
    let reopen = |name: String| -> Result<BufReader<File>, MeshError> {
        File::open(tmp.path().join(name))
            .map(|f| BufReader::with_capacity(RUN_BUFFER, f))
            .map_err(tio)
    };

    // 1. Spill the corners; the bounding box.
    let mut bbox = Aabb::empty();
    {
        let mut out: Vec<BufWriter<File>> = (0..buckets)
            .map(|b| run(format!("corners-{b}")))
            .collect::<Result<_, _>>()?;
        for_each_triangle(&mut file, n, &name, |ti, v| {
            for (k, p) in v.iter().enumerate() {
                let key = p.map(f32::to_bits);
                bbox.extend(p.map(f64::from));
                let b = bucket_of(&key);
                let mut rec = [0u8; CORNER_BYTES];
                for (c, kc) in key.iter().enumerate() {
                    rec[4 * c..4 * c + 4].copy_from_slice(&kc.to_le_bytes());
                }
                rec[12..].copy_from_slice(&(3 * ti + k as u64).to_le_bytes());
                out[b].write_all(&rec).map_err(tio)?;
            }
            Ok(())
        })?;
        for w in &mut out {
            w.flush().map_err(tio)?;
        }
    }

    // 2. Weld bucket by bucket: first corner of every record, first-appearance bits.
    let mut first = vec![0u64; (corners as usize).div_ceil(64)];
    for b in 0..buckets {
        let mut r = reopen(format!("corners-{b}"))?;
        let mut out = run(format!("first-{b}"))?;
        let mut map: FxHashMap<[u32; 3], u64> = FxHashMap::default();
        let mut rec = [0u8; CORNER_BYTES];
        while read_record(&mut r, &mut rec).map_err(tio)? {
            let w = |i: usize| u32::from_le_bytes([rec[i], rec[i + 1], rec[i + 2], rec[i + 3]]);
            let key = [w(0), w(4), w(8)];
            let mut c = [0u8; 8];
            c.copy_from_slice(&rec[12..]);
            let corner = u64::from_le_bytes(c);
            let c0 = *map.entry(key).or_insert(corner);
            if c0 == corner {
                first[(corner / 64) as usize] |= 1 << (corner % 64);
            }
            out.write_all(&c0.to_le_bytes()).map_err(tio)?;
        }
        out.flush().map_err(tio)?;
        drop(map);
        std::fs::remove_file(tmp.path().join(format!("corners-{b}"))).map_err(tio)?;
    }
    // Rank of a first corner = its vertex id.
    let mut before = Vec::with_capacity(first.len());
    let mut total = 0u64;
    for w in &first {
        before.push(total);
        total += u64::from(w.count_ones());
    }
    let rank = |c0: u64| -> u32 {
        let w = (c0 / 64) as usize;
        let below = first[w] & ((1u64 << (c0 % 64)) - 1);
        (before[w] + u64::from(below.count_ones())) as u32
    };

    // 3. Pass 1, and the triangle run.
    let mut check = BoundedCheck::new(total, n, bbox);
    if total <= u64::from(u32::MAX) {
        let mut firsts: Vec<BufReader<File>> = (0..buckets)
            .map(|b| reopen(format!("first-{b}")))
            .collect::<Result<_, _>>()?;
        let mut tris = run("triangles".into())?;
        let mut file = BufReader::with_capacity(1 << 20, File::open(path).map_err(io)?);
        let mut skip = [0u8; 84];
        file.read_exact(&mut skip).map_err(io)?;
        for_each_triangle(&mut file, n, &name, |_, v| {
            let mut t = [0u32; 3];
            for (id, p) in t.iter_mut().zip(&v) {
                // The corner's bucket again from its key; its records are in corner order.
                let mut c = [0u8; 8];
                firsts[bucket_of(&p.map(f32::to_bits))]
                    .read_exact(&mut c)
                    .map_err(tio)?;
                *id = rank(u64::from_le_bytes(c));
            }
            check.triangle(t, v.map(|p| p.map(f64::from)));
            let mut rec = [0u8; 12];
            for (k, id) in t.iter().enumerate() {
                rec[4 * k..4 * k + 4].copy_from_slice(&id.to_le_bytes());
            }
            tris.write_all(&rec).map_err(tio)
        })?;
        tris.flush().map_err(tio)?;
    }
    drop(first);
    drop(before);

    // 4. Pass 2, range by range, each replaying the triangle run.
    let ranges = check.ranges(usize::try_from(budget).unwrap_or(usize::MAX));
    let stats = BoundedStats {
        buckets,
        ranges: ranges.len(),
    };
    for r in ranges {
        let mut run = reopen("triangles".into())?;
        let mut err = None;
        let replay = std::iter::from_fn(|| {
            let mut rec = [0u8; 12];
            match read_record(&mut run, &mut rec) {
                Ok(true) => {
                    let w =
                        |i: usize| u32::from_le_bytes([rec[i], rec[i + 1], rec[i + 2], rec[i + 3]]);
                    Some([w(0), w(4), w(8)])
                }
                Ok(false) => None,
                Err(e) => {
                    err = Some(e);
                    None
                }
            }
        });
        check.vertex_range(r, replay);
        if let Some(e) = err {
            return Err(tio(e));
        }
    }
    Ok(Some((check.finish(), stats)))
}

/// Fills `rec` from `r`; false at a clean end of the run.
fn read_record(r: &mut impl Read, rec: &mut [u8]) -> std::io::Result<bool> {
    let mut got = 0;
    while got < rec.len() {
        match r.read(&mut rec[got..])? {
            0 if got == 0 => return Ok(false),
            0 => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            k => got += k,
        }
    }
    Ok(true)
}

/// Streams the `n` triangles of a binary STL (positioned after its header) to `f` as
/// (index, three vertices with −0.0 as 0.0); a non-finite coordinate is `read_stl`'s parse
/// error.
fn for_each_triangle(
    r: &mut impl Read,
    n: u64,
    name: &str,
    mut f: impl FnMut(u64, [[f32; 3]; 3]) -> Result<(), MeshError>,
) -> Result<(), MeshError> {
    let io = |source: std::io::Error| MeshError::Io {
        path: name.to_string(),
        source,
    };
    let mut buf = vec![0u8; RECORD * 4096];
    let mut index = 0u64;
    while index < n {
        let k = (n - index).min(4096) as usize;
        r.read_exact(&mut buf[..k * RECORD]).map_err(io)?;
        for rec in buf[..k * RECORD].chunks_exact(RECORD) {
            let g = |i: usize| f32::from_le_bytes([rec[i], rec[i + 1], rec[i + 2], rec[i + 3]]);
            let mut v = [[0f32; 3]; 3];
            for (j, vj) in v.iter_mut().enumerate() {
                for (c, x) in vj.iter_mut().enumerate() {
                    *x = g(12 + 12 * j + 4 * c);
                    if !x.is_finite() {
                        return Err(MeshError::Parse {
                            path: name.to_string(),
                            format: "STL",
                            reason: format!(
                                "non-finite coordinate {x} in triangle {index}, vertex {j}"
                            ),
                        });
                    }
                    // `+ 0.0` turns −0.0 into 0.0 (the weld key), as `read_stl`.
                    *x += 0.0;
                }
            }
            f(index, v)?;
            index += 1;
        }
    }
    Ok(())
}
