//! Times Shape-DNA on one mesh and prints its first eigenvalues:
//! `cargo run --release -p descriptors --example shape_dna_timing -- FILE [N]`.
#![allow(clippy::print_stdout)]
fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().expect("usage: shape_dna_timing FILE [N]");
    let n: usize = args
        .next()
        .map(|s| s.parse().expect("N is a number"))
        .unwrap_or(21);
    let (mesh, _) =
        mesh::read_mesh(std::path::Path::new(&path), &mesh::RepairOptions::none()).unwrap();
    let t = std::time::Instant::now();
    let spectrum = descriptors::laplace_beltrami_spectrum(
        &mesh,
        n,
        false,
        &descriptors::EigenParams::default(),
    )
    .unwrap();
    println!(
        "{} vertices: {n} eigenvalues in {:.3} s (converged: {}, basis {})",
        mesh.n_vertices(),
        t.elapsed().as_secs_f64(),
        spectrum.converged,
        spectrum.basis_size
    );
    for (i, v) in spectrum.eigenvalues.iter().enumerate() {
        println!("{i} {v:.15e}");
    }
}
