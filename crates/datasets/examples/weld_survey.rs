//! Welds every mesh given on the command line with the default parameters and prints what it
//! found: `cargo run --release -p datasets --example weld_survey -- FILES...`.
#![allow(clippy::print_stdout)]
fn main() {
    let params = datasets::WeldParams::default();
    for arg in std::env::args().skip(1) {
        let path = std::path::Path::new(&arg);
        let (mesh, _) = mesh::read_mesh(path, &mesh::RepairOptions::default()).unwrap();
        let t = std::time::Instant::now();
        let (_, report) = datasets::weld(&mesh, &params).unwrap();
        let pairs: Vec<String> = report
            .pairs
            .iter()
            .map(|p| {
                format!(
                    "({}-{}: gap {:.3}, geodesic {:.1} -> {:.2})",
                    p.a,
                    p.b,
                    p.gap / report.size,
                    p.geodesic_before / report.size,
                    p.geodesic_after / report.size
                )
            })
            .collect();
        println!(
            "{:<16} {:>4} checks {:>6.0} ms  {}",
            path.file_name().unwrap().to_string_lossy(),
            report.candidates_checked,
            t.elapsed().as_secs_f64() * 1e3,
            pairs.join(" ")
        );
    }
}
