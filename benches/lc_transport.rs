//! The benchmark: for the default LC film (6912 measurements), the 64 × 64
//! light-transport matrix is computed and written as Matrix Market in under 2 s.
//!
//! `cargo bench --bench lc_transport` (release). The matrix is written to memory, so the
//! figure is computation plus formatting, not the disk.

use criterion::{Criterion, criterion_group, criterion_main};
use soller::lc::Lc;
use soller::lc::cut::Sheet;
use soller::lc::fibres::measurements;
use soller::lc::transport::{transport, write_mtx};

fn bench(c: &mut Criterion) {
    let lc = Lc::default();
    let sheet = Sheet::new(&lc);
    let ms = measurements(&lc, &sheet);
    let mut g = c.benchmark_group("lc");
    g.sample_size(10);
    g.bench_function("transport 64x64 + mtx", |b| {
        b.iter(|| {
            let t = transport(&lc, &ms, 64);
            let mut out = Vec::with_capacity(40 << 20);
            write_mtx(&t, &lc, &mut out).expect("write to memory");
            assert!(out.len() > 1 << 20);
            out.len()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
