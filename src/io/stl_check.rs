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
//! 1. **Spill the corners.** The STL is streamed once, its two halves on two threads: its
//!    bounding box is taken, and each
//!    corner's weld key (the f32 bits, −0.0 as 0.0, as `read_stl` welds) is appended with its
//!    corner number to one of P bucket files (one set per half, read half after half, so a
//!    bucket's records stay in corner order) chosen by a hash of the key, P large enough that
//!    one bucket's keys fit half the budget even if no two corners share a position (at most
//!    1024 buckets; corner numbers are u32, so at most 1 431 655 765 triangles).
//! 2. **Weld bucket by bucket**, two at once on two threads. A bucket's records arrive in corner order, so a hash map from
//!    key to the first corner that had it gives every record's first corner c₀; c₀ is written
//!    back (one u32 per record, same order) and marked in a bit set over the corners. The
//!    vertex id of c₀ is then its rank among the marked corners: ids in order of first
//!    appearance, exactly `read_stl`'s numbering.
//!    Each bucket also writes how many corners each of its keys had: a bound on the vertex's
//!    degree, from which pass 2's vertex ranges are planned ([`plan_ranges`]), so that one
//!    range's incidence fits the budget.
//! 3. **Pass 1.** The STL is streamed again beside the c₀ runs (a corner's bucket is its
//!    key's hash again, and each run is in corner order): each triangle gets its ids and its
//!    positions, is fed to [`BoundedCheck::triangle`], and (index, ids) is appended to the run
//!    of every range one of its vertices is in (16 bytes; one to three runs). Reading and
//!    numbering run on one thread, the check and the runs on another, joined by a bounded
//!    channel of 4096-triangle batches (the check itself must see the triangles in order).
//! 4. **Pass 2**, range by range ([`BoundedCheck::vertex_range`]), each reading its run once.
//!
//! The report is [`check_mesh`](crate::validate::check_mesh)'s of `read_stl`'s mesh, bit for
//! bit (`validate::bounded`). Below [`in_memory_fits`] the caller keeps the in-memory path,
//! which is faster for small files. Only binary STL streams: ASCII STL is text that has to be
//! parsed whole, GLB/3MF/OBJ/PLY are read by their crates into memory.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc;

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use crate::mesh::{Aabb, MeshError};
use crate::validate::{BoundedCheck, MeshReport, plan_ranges};

/// Size of one binary STL triangle record.
const RECORD: usize = 50;
/// Bytes of one spilled corner record: key (3 × u32) and corner number (u32).
const CORNER_BYTES: usize = 16;
/// Weld-map bytes per key, with the hash table's slack (entry 16 B at ≥ ½ load).
const MAP_BYTES_PER_KEY: u64 = 40;
/// Triangles per batch between pass 1's two threads.
const BATCH: usize = 4096;
/// One triangle between pass 1's threads: its ids and its positions.
type Batched = ([u32; 3], [[f32; 3]; 3]);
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
    if corners > u64::from(u32::MAX) {
        // Corner numbers are u32 in the runs; a 70 GB STL is not this path's.
        return Ok(None);
    }
    // Two buckets are welded at once (one per core), each within half the budget.
    let buckets = (corners * MAP_BYTES_PER_KEY * 2)
        .div_ceil(budget.max(1))
        .clamp(1, 1024) as usize;
    let bucket_of = |key: &[u32; 3]| -> usize {
        // splitmix64 of the key: independent of the weld map's own hash.
        let mut z = (u64::from(key[0]) | u64::from(key[1]) << 32)
            ^ u64::from(key[2]).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // Lemire's multiply-shift range reduction instead of a 64-bit division per corner.
        ((u128::from(z) * buckets as u128) >> 64) as usize
    };
    let run = |name: String| -> Result<BufWriter<File>, MeshError> {
        File::create(tmp.path().join(name))
            .map(|f| BufWriter::with_capacity(RUN_BUFFER, f))
            .map_err(tio)
    };
    let reopen = |name: String, buffer: usize| -> Result<BufReader<File>, MeshError> {
        File::open(tmp.path().join(name))
            .map(|f| BufReader::with_capacity(buffer, f))
            .map_err(tio)
    };

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| tio(std::io::Error::other(e)))?;

    // 1. Spill the corners, the two halves of the file on two threads, each into its own
    //    bucket files (the weld reads half 0, then half 1, so a bucket stays in corner
    //    order); the bounding box, taken in f32 (exact: widening is monotonic).
    let halves = [(0, n / 2), (n / 2, n)];
    let boxes = pool
        .install(|| {
            halves
                .par_iter()
                .enumerate()
                .map(|(h, &(lo, hi))| -> Result<[[f32; 3]; 2], MeshError> {
                    let mut out: Vec<BufWriter<File>> = (0..buckets)
                        .map(|b| run(format!("corners-{b}-{h}")))
                        .collect::<Result<_, _>>()?;
                    let mut f = File::open(path).map_err(io)?;
                    f.seek(SeekFrom::Start(84 + RECORD as u64 * lo))
                        .map_err(io)?;
                    let mut bb = [[f32::INFINITY; 3], [f32::NEG_INFINITY; 3]];
                    for_each_triangle(&mut f, lo, hi - lo, &name, |ti, v| {
                        for (k, p) in v.iter().enumerate() {
                            let key = p.map(f32::to_bits);
                            for c in 0..3 {
                                bb[0][c] = bb[0][c].min(p[c]);
                                bb[1][c] = bb[1][c].max(p[c]);
                            }
                            let mut rec = [0u8; CORNER_BYTES];
                            for (c, kc) in key.iter().enumerate() {
                                rec[4 * c..4 * c + 4].copy_from_slice(&kc.to_le_bytes());
                            }
                            rec[12..].copy_from_slice(&((3 * ti) as u32 + k as u32).to_le_bytes());
                            out[bucket_of(&key)].write_all(&rec).map_err(tio)?;
                        }
                        Ok(())
                    })?;
                    for w in &mut out {
                        w.flush().map_err(tio)?;
                    }
                    Ok(bb)
                })
                .collect::<Vec<_>>()
        })
        .into_iter()
        // The first half's error first, so that the message does not depend on thread timing.
        .collect::<Result<Vec<_>, _>>()?;
    let mut bbox = Aabb::empty();
    for bb in &boxes {
        if bb[0][0] <= bb[1][0] {
            bbox.extend(bb[0].map(f64::from));
            bbox.extend(bb[1].map(f64::from));
        }
    }

    // 2. Weld bucket by bucket (two at once): first corner of every record, and the
    //    first-appearance bits.
    let first: Vec<AtomicU64> = (0..(corners as usize).div_ceil(64))
        .map(|_| AtomicU64::new(0))
        .collect();
    pool.install(|| {
        (0..buckets)
            .into_par_iter()
            .try_for_each(|b| -> Result<(), MeshError> {
                let r = reopen(format!("corners-{b}-0"), RUN_BUFFER)?
                    .chain(reopen(format!("corners-{b}-1"), RUN_BUFFER)?);
                let mut out = run(format!("first-{b}"))?;
                // Key → (first corner, corners with it).
                let mut map: FxHashMap<[u32; 3], (u32, u32)> = FxHashMap::default();
                // A closed mesh has about one key per six corners: reserving that many spares
                // the map its growth rehashes (a soup grows past it as before).
                let records = (0..2)
                    .map(|h| std::fs::metadata(tmp.path().join(format!("corners-{b}-{h}"))))
                    .try_fold(0u64, |acc, m| m.map(|m| acc + m.len()))
                    .map_err(tio)?
                    / CORNER_BYTES as u64;
                map.reserve((records / 6) as usize);
                for rec in Records::<CORNER_BYTES, _>::new(r) {
                    let rec = rec.map_err(tio)?;
                    let key = [word(&rec, 0), word(&rec, 4), word(&rec, 8)];
                    let corner = word(&rec, 12);
                    let e = map.entry(key).or_insert((corner, 0));
                    e.1 += 1;
                    if e.0 == corner {
                        first[(corner / 64) as usize]
                            .fetch_or(1 << (corner % 64), Ordering::Relaxed);
                    }
                    out.write_all(&e.0.to_le_bytes()).map_err(tio)?;
                }
                out.flush().map_err(tio)?;
                // The corners per vertex bound its degree: pass 2's ranges are planned from them.
                let mut counts = run(format!("counts-{b}"))?;
                for &(c0, k) in map.values() {
                    counts.write_all(&c0.to_le_bytes()).map_err(tio)?;
                    counts.write_all(&k.to_le_bytes()).map_err(tio)?;
                }
                counts.flush().map_err(tio)?;
                for h in 0..2 {
                    std::fs::remove_file(tmp.path().join(format!("corners-{b}-{h}")))
                        .map_err(tio)?;
                }
                Ok(())
            })
    })?;
    let first: Vec<u64> = first.into_iter().map(AtomicU64::into_inner).collect();
    // Rank of a first corner = its vertex id.
    let mut before = Vec::with_capacity(first.len());
    let mut total = 0u64;
    for w in &first {
        before.push(total as u32);
        total += u64::from(w.count_ones());
    }
    let rank = |c0: u32| -> u32 {
        let w = (c0 / 64) as usize;
        let below = first[w] & ((1u64 << (c0 % 64)) - 1);
        before[w] + below.count_ones()
    };

    // Pass 2's vertex ranges, from the degree bounds (ids must fit u32 for them).
    let ranges = if total <= u64::from(u32::MAX) {
        let mut bound = vec![0u32; total as usize];
        for b in 0..buckets {
            for rec in Records::<8>::new(reopen(format!("counts-{b}"), RUN_BUFFER)?) {
                let rec = rec.map_err(tio)?;
                bound[rank(word(&rec, 0)) as usize] = word(&rec, 4);
            }
        }
        plan_ranges(&bound, usize::try_from(budget).unwrap_or(usize::MAX))
    } else {
        Vec::new()
    };
    let starts: Vec<u32> = ranges.iter().map(|r| r.start).collect();

    // 3. Pass 1, and the triangles of each range, (index, ids), in index order.
    let mut check = BoundedCheck::new(total, n, bbox);
    if !ranges.is_empty() {
        let mut firsts: Vec<BufReader<File>> = (0..buckets)
            .map(|b| reopen(format!("first-{b}"), RUN_BUFFER / 4))
            .collect::<Result<_, _>>()?;
        let mut tris: Vec<BufWriter<File>> = (0..ranges.len())
            .map(|k| run(format!("triangles-{k}")))
            .collect::<Result<_, _>>()?;
        let mut file = File::open(path).map_err(io)?;
        file.seek(SeekFrom::Start(84)).map_err(io)?;
        // Two stages on two threads: the reader parses the STL and looks each corner's id up
        // in the c₀ runs; this thread feeds the check and writes the ranges' runs. Batches
        // go through a bounded channel (a few hundred kB in flight) and come back for reuse.
        let (full_tx, full_rx) = mpsc::sync_channel::<Vec<Batched>>(4);
        let (empty_tx, empty_rx) = mpsc::channel::<Vec<Batched>>();
        let rank = &rank;
        let name = &name;
        std::thread::scope(|scope| -> Result<(), MeshError> {
            let reader = scope.spawn(move || -> Result<(), MeshError> {
                let stopped = || tio(std::io::Error::other("the pass-1 writer stopped"));
                let mut batch = Vec::with_capacity(BATCH);
                for_each_triangle(&mut file, 0, n, name, |_, v| {
                    let mut t = [0u32; 3];
                    for (id, p) in t.iter_mut().zip(&v) {
                        // The corner's bucket again from its key; its records are in corner
                        // order.
                        let mut c = [0u8; 4];
                        firsts[bucket_of(&p.map(f32::to_bits))]
                            .read_exact(&mut c)
                            .map_err(tio)?;
                        *id = rank(u32::from_le_bytes(c));
                    }
                    batch.push((t, v));
                    if batch.len() == BATCH {
                        let next = empty_rx
                            .try_recv()
                            .unwrap_or_else(|_| Vec::with_capacity(BATCH));
                        full_tx
                            .send(std::mem::replace(&mut batch, next))
                            .map_err(|_| stopped())?;
                    }
                    Ok(())
                })?;
                if !batch.is_empty() {
                    full_tx.send(batch).map_err(|_| stopped())?;
                }
                Ok(())
            });
            let mut ti = 0u32;
            let mut written = Ok(());
            'batches: for mut batch in full_rx.iter() {
                for (t, v) in batch.drain(..) {
                    check.triangle(t, v.map(|p| p.map(f64::from)));
                    let mut rec = [0u8; 16];
                    rec[..4].copy_from_slice(&ti.to_le_bytes());
                    for (k, id) in t.iter().enumerate() {
                        rec[4 + 4 * k..8 + 4 * k].copy_from_slice(&id.to_le_bytes());
                    }
                    let mut done = [usize::MAX; 3];
                    for (j, id) in t.iter().enumerate() {
                        let k = starts.partition_point(|&s0| s0 <= *id).saturating_sub(1);
                        if !done.contains(&k) {
                            if let Err(e) = tris[k].write_all(&rec) {
                                written = Err(tio(e));
                                break 'batches;
                            }
                            done[j] = k;
                        }
                    }
                    ti = ti.wrapping_add(1);
                }
                // The reader may have finished; a returned batch is then simply dropped.
                let _ = empty_tx.send(batch);
            }
            // Stops the reader (its next send fails) if this side stopped early.
            drop(full_rx);
            let read = reader
                .join()
                .unwrap_or_else(|_| Err(tio(std::io::Error::other("the STL reader panicked"))));
            // This side's error first: the reader's is then only that this side stopped.
            written.and(read)
        })?;
        for w in &mut tris {
            w.flush().map_err(tio)?;
        }
    }
    drop(first);
    drop(before);

    // 4. Pass 2, range by range, each from its own run.
    let stats = BoundedStats {
        buckets,
        ranges: ranges.len(),
    };
    for (k, r) in ranges.into_iter().enumerate() {
        let mut records = Records::<16>::new(reopen(format!("triangles-{k}"), 1 << 20)?);
        let mut err = None;
        let replay = std::iter::from_fn(|| match records.next()? {
            Ok(rec) => Some((
                word(&rec, 0),
                [word(&rec, 4), word(&rec, 8), word(&rec, 12)],
            )),
            Err(e) => {
                err = Some(e);
                None
            }
        });
        check.vertex_range(r, replay);
        if let Some(e) = err {
            return Err(tio(e));
        }
    }
    Ok(Some((check.finish(), stats)))
}

/// The little-endian u32 at `at` of `rec`.
#[inline]
fn word(rec: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([rec[at], rec[at + 1], rec[at + 2], rec[at + 3]])
}

/// The fixed-size records of a run, read through its buffer without a call per record
/// into the file.
struct Records<const N: usize, R = BufReader<File>> {
    r: R,
}

impl<const N: usize, R: BufRead> Records<N, R> {
    fn new(r: R) -> Self {
        Records { r }
    }
}

impl<const N: usize, R: BufRead> Iterator for Records<N, R> {
    type Item = std::io::Result<[u8; N]>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let mut rec = [0u8; N];
        match self.r.fill_buf() {
            Ok(buf) if buf.len() >= N => {
                rec.copy_from_slice(&buf[..N]);
                self.r.consume(N);
                Some(Ok(rec))
            }
            Ok([]) => None,
            // A record split across two buffer fills.
            Ok(_) => Some(self.r.read_exact(&mut rec).map(|()| rec)),
            Err(e) => Some(Err(e)),
        }
    }
}

/// Streams `n` triangles of a binary STL, numbered from `first` (the reader positioned at
/// triangle `first`), to `f` as (index, three vertices with −0.0 as 0.0); a non-finite coordinate is `read_stl`'s parse
/// error.
fn for_each_triangle(
    r: &mut impl Read,
    first: u64,
    n: u64,
    name: &str,
    mut f: impl FnMut(u64, [[f32; 3]; 3]) -> Result<(), MeshError>,
) -> Result<(), MeshError> {
    let io = |source: std::io::Error| MeshError::Io {
        path: name.to_string(),
        source,
    };
    let mut buf = vec![0u8; RECORD * 4096];
    let (mut index, end) = (first, first + n);
    while index < end {
        let k = (end - index).min(4096) as usize;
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
