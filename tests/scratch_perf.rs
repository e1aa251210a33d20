use soller::design::{Lattice, Outline};
use soller::geometry::{Plate, PlateSpec};
use soller::mesh::Counter;
#[test]
fn perf() {
    for (n, lattice) in [(1000usize, Lattice::Square), (1000, Lattice::Hexagonal)] {
        let w = 1.6;
        let b = 1.0;
        let side = n as f64 * w + 2.0 * b;
        let t = std::time::Instant::now();
        let p = Plate::new(PlateSpec {
            lattice,
            pitch: w,
            wall: 0.8,
            height: 6.0,
            outline: Outline::Rectangle {
                width: side,
                depth: side,
            },
            border: b,
            chord_tolerance: 0.01,
        })
        .unwrap();
        let t1 = t.elapsed();
        let mut c = Counter::default();
        let t = std::time::Instant::now();
        p.emit(&mut c).unwrap();
        let t2 = t.elapsed();
        println!(
            "{lattice:?} holes={} tris={} plan={:?} emit={:?} -> {:.1} Mtri/s",
            p.holes(),
            c.triangles,
            t1,
            t2,
            c.triangles as f64 / t2.as_secs_f64() / 1e6
        );
    }
    let t = std::time::Instant::now();
    let p = Plate::new(PlateSpec {
        lattice: Lattice::Hexagonal,
        pitch: 1.6,
        wall: 0.8,
        height: 6.0,
        outline: Outline::Circle { diameter: 1600.0 },
        border: 1.0,
        chord_tolerance: 0.01,
    })
    .unwrap();
    println!("hex disc holes={} plan={:?}", p.holes(), t.elapsed());
}
