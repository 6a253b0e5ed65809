//! Prints the worst triangle quality (2·area / longest edge²) of each generated shape:
//! `cargo run --release -p descriptors --example mesh_quality`.
#![allow(clippy::print_stdout)]
fn main() {
    for shape in datasets::generate(&datasets::SyntheticParams::default())
        .iter()
        .step_by(6)
    {
        let m = &shape.mesh;
        let worst = (0..m.n_triangles())
            .map(|f| {
                let [a, b, c] = m.triangle_corners(f);
                let longest = [
                    mesh::vec3::distance(a, b),
                    mesh::vec3::distance(b, c),
                    mesh::vec3::distance(c, a),
                ]
                .into_iter()
                .fold(0.0, f64::max);
                mesh::vec3::norm(mesh::vec3::triangle_area_vector(a, b, c)) / (longest * longest)
            })
            .fold(f64::INFINITY, f64::min);
        let spectrum = descriptors::laplace_beltrami_spectrum(
            m,
            5,
            false,
            &descriptors::EigenParams::default(),
        );
        println!(
            "{}: worst quality {worst:.3e}; spectrum {:?}",
            shape.name,
            spectrum.map(|s| s.eigenvalues)
        );
    }
}
