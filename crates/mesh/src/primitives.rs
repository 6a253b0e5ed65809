//! Analytic test shapes: an icosphere and a planar grid, whose geodesics and spectra are known
//! in closed form, for the tests and benchmarks of every crate.

use std::collections::HashMap;

use crate::{Mesh, vec3};

/// An icosphere of radius `r`: the icosahedron subdivided `levels` times (each triangle into
/// four), projected onto the sphere. `10 * 4^levels + 2` vertices, outward orientation.
pub fn icosphere(levels: usize, r: f64) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut positions: Vec<[f64; 3]> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|&p| vec3::normalized(p))
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut midpoint: HashMap<(u32, u32), u32> = HashMap::new();
        let mut mid = |a: u32, b: u32, positions: &mut Vec<[f64; 3]>| {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(vec3::normalized(vec3::add(
                    positions[a as usize],
                    positions[b as usize],
                )));
                (positions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let (ab, bc, ca) = (
                mid(a, b, &mut positions),
                mid(b, c, &mut positions),
                mid(c, a, &mut positions),
            );
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh::new(
        positions.iter().map(|&p| vec3::scale(p, r)).collect(),
        faces,
    )
    .expect("an icosphere satisfies the mesh invariants")
}

/// An `n × n` grid of unit squares in the plane z = 0, each split into two triangles along the
/// same diagonal; vertex `y * n + x` sits at `(x, y, 0)`.
///
/// # Panics
/// If `n < 2`.
pub fn grid(n: usize) -> Mesh {
    assert!(n >= 2, "a grid needs at least 2 × 2 vertices");
    let positions = (0..n * n)
        .map(|i| [(i % n) as f64, (i / n) as f64, 0.0])
        .collect();
    let mut triangles = Vec::new();
    for y in 0..n - 1 {
        for x in 0..n - 1 {
            let v = (y * n + x) as u32;
            let n = n as u32;
            triangles.push([v, v + 1, v + n + 1]);
            triangles.push([v, v + n + 1, v + n]);
        }
    }
    Mesh::new(positions, triangles).expect("a grid satisfies the mesh invariants")
}
