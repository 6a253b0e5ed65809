//! Times reading one mesh: `cargo run --release -p mesh --example load_timing -- FILE`.
#![allow(clippy::print_stdout)]
fn main() {
    let path = std::env::args().nth(1).expect("usage: load_timing FILE");
    let path = std::path::Path::new(&path);
    let t = std::time::Instant::now();
    let soup = mesh::io::read_polygons(path).unwrap();
    let parsed = t.elapsed();
    let (m, report) = mesh::build_mesh(
        soup,
        &mesh::RepairOptions::default(),
        &mesh::Location::file(path),
    )
    .unwrap();
    println!(
        "{} vertices, {} triangles: parse {:?}, repair {:?} ({})",
        m.n_vertices(),
        m.n_triangles(),
        parsed,
        t.elapsed() - parsed,
        report.summary()
    );
}
