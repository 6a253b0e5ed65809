//! A small world of articulated shapes, generated in code: several classes of "animals" built
//! around different skeletons, each in several poses made by bending at the joints.
//!
//! Each class's surface is the zero level set of a smooth union of round cones (one per bone),
//! extracted in the rest pose by marching tetrahedra on a regular grid (a Freudenthal
//! subdivision of each cube, which gives a closed 2-manifold). Poses are made by linear blend
//! skinning of that rest mesh: each bone rotates about its head joint, carrying its children,
//! and every vertex follows a softmax blend of the bones near it. Limbs move rigidly and only
//! the joints bend, so geodesic distances are nearly preserved between poses (the test
//! measures by how much); all poses of a class share one triangulation. Everything is
//! deterministic for a seed.

use std::collections::HashMap;

use mesh::{Mesh, SplitMix64, vec3};
use vec3::Vec3;

/// What to generate.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticParams {
    /// Poses per class.
    pub n_poses: usize,
    /// Seed for the joint angles.
    pub seed: u64,
    /// Grid step of the surface extraction, in model units (shapes are about 1–2 units
    /// across); smaller steps give finer meshes (vertex count grows as 1 / step²).
    pub grid_step: f64,
    /// How far joints may bend, as a multiple of each joint's own range.
    pub bend_scale: f64,
}

impl Default for SyntheticParams {
    fn default() -> Self {
        Self {
            n_poses: 6,
            seed: 1,
            grid_step: 0.035,
            bend_scale: 0.6,
        }
    }
}

/// One generated shape.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticShape {
    /// `CLASS-POSE`, e.g. `biped-3`.
    pub name: String,
    /// The class name.
    pub class: String,
    /// The pose number within the class.
    pub pose: usize,
    /// The surface.
    pub mesh: Mesh,
}

/// A bone: a round cone from `head` to `tail` (rest pose) that bends about its head.
#[derive(Debug, Clone, Copy)]
struct Bone {
    parent: Option<usize>,
    head: Vec3,
    tail: Vec3,
    head_radius: f64,
    tail_radius: f64,
    /// The largest bend at the head joint (radians).
    swing: f64,
}

fn bone(parent: Option<usize>, head: Vec3, tail: Vec3, radii: (f64, f64), swing: f64) -> Bone {
    Bone {
        parent,
        head,
        tail,
        head_radius: radii.0,
        tail_radius: radii.1,
        swing,
    }
}

/// Mirror a bone across the x = 0 plane.
fn mirrored(b: Bone, parent: Option<usize>) -> Bone {
    Bone {
        parent,
        head: [-b.head[0], b.head[1], b.head[2]],
        tail: [-b.tail[0], b.tail[1], b.tail[2]],
        ..b
    }
}

/// The names of the generated classes, in order.
pub const CLASSES: [&str; 5] = ["biped", "quadruped", "starfish", "bird", "snake"];

fn skeleton(class: &str) -> Vec<Bone> {
    let mut bones = Vec::new();
    match class {
        "biped" => {
            bones.push(bone(
                None,
                [0.0, 1.0, 0.0],
                [0.0, 1.25, 0.0],
                (0.13, 0.13),
                0.0,
            ));
            bones.push(bone(
                Some(0),
                [0.0, 1.25, 0.0],
                [0.0, 1.5, 0.0],
                (0.13, 0.15),
                0.3,
            ));
            bones.push(bone(
                Some(1),
                [0.0, 1.6, 0.0],
                [0.0, 1.76, 0.0],
                (0.09, 0.09),
                0.4,
            ));
            let upper_arm = bone(
                Some(1),
                [0.2, 1.47, 0.0],
                [0.5, 1.47, 0.0],
                (0.06, 0.05),
                0.8,
            );
            let forearm = bone(
                Some(3),
                [0.5, 1.47, 0.0],
                [0.78, 1.47, 0.0],
                (0.05, 0.045),
                0.9,
            );
            let thigh = bone(
                Some(0),
                [0.09, 1.0, 0.0],
                [0.11, 0.55, 0.0],
                (0.08, 0.065),
                0.5,
            );
            let shin = bone(
                Some(7),
                [0.11, 0.55, 0.0],
                [0.11, 0.1, 0.0],
                (0.06, 0.045),
                0.7,
            );
            bones.extend([upper_arm, mirrored(upper_arm, Some(1))]);
            bones.extend([forearm, mirrored(forearm, Some(4))]);
            bones.extend([thigh, mirrored(thigh, Some(0))]);
            bones.extend([shin, mirrored(shin, Some(8))]);
        }
        "quadruped" => {
            bones.push(bone(
                None,
                [0.0, 0.6, -0.4],
                [0.0, 0.6, 0.4],
                (0.16, 0.17),
                0.0,
            ));
            bones.push(bone(
                Some(0),
                [0.0, 0.62, 0.42],
                [0.0, 0.84, 0.6],
                (0.08, 0.07),
                0.4,
            ));
            bones.push(bone(
                Some(1),
                [0.0, 0.88, 0.62],
                [0.0, 0.84, 0.86],
                (0.09, 0.06),
                0.4,
            ));
            for (z, parent) in [(0.3, 0), (-0.3, 0)] {
                let upper = bone(
                    Some(parent),
                    [0.1, 0.5, z],
                    [0.1, 0.28, z],
                    (0.065, 0.05),
                    0.5,
                );
                let i = bones.len();
                bones.extend([upper, mirrored(upper, Some(parent))]);
                let lower = bone(Some(i), [0.1, 0.28, z], [0.1, 0.04, z], (0.05, 0.045), 0.6);
                bones.extend([lower, mirrored(lower, Some(i + 1))]);
            }
            let tail = bones.len();
            bones.push(bone(
                Some(0),
                [0.0, 0.64, -0.5],
                [0.0, 0.7, -0.8],
                (0.055, 0.05),
                0.7,
            ));
            bones.push(bone(
                Some(tail),
                [0.0, 0.7, -0.8],
                [0.0, 0.72, -1.05],
                (0.05, 0.045),
                0.7,
            ));
        }
        "starfish" => {
            bones.push(bone(
                None,
                [0.0, 0.0, -0.04],
                [0.0, 0.0, 0.04],
                (0.2, 0.2),
                0.0,
            ));
            for arm in 0..5 {
                let angle = std::f64::consts::TAU * arm as f64 / 5.0;
                let d = [angle.cos(), angle.sin(), 0.0];
                let mut parent = 0;
                for segment in 0..3 {
                    let (s0, s1) = (
                        0.12 + 0.28 * segment as f64,
                        0.12 + 0.28 * (segment + 1) as f64,
                    );
                    let r = |s: f64| 0.1 - 0.05 * (s - 0.12) / 0.84;
                    let i = bones.len();
                    bones.push(bone(
                        Some(parent),
                        vec3::scale(d, s0),
                        vec3::scale(d, s1),
                        (r(s0), r(s1)),
                        0.5,
                    ));
                    parent = i;
                }
            }
        }
        "bird" => {
            bones.push(bone(
                None,
                [0.0, 0.5, -0.25],
                [0.0, 0.55, 0.25],
                (0.15, 0.13),
                0.0,
            ));
            bones.push(bone(
                Some(0),
                [0.0, 0.6, 0.28],
                [0.0, 0.84, 0.36],
                (0.06, 0.05),
                0.4,
            ));
            bones.push(bone(
                Some(1),
                [0.0, 0.88, 0.38],
                [0.0, 0.88, 0.56],
                (0.07, 0.05),
                0.4,
            ));
            let wing = bone(
                Some(0),
                [0.12, 0.58, 0.05],
                [0.55, 0.62, 0.0],
                (0.06, 0.05),
                0.7,
            );
            let tip = bone(
                Some(3),
                [0.55, 0.62, 0.0],
                [0.92, 0.6, -0.1],
                (0.05, 0.045),
                0.7,
            );
            let leg = bone(
                Some(0),
                [0.07, 0.4, 0.0],
                [0.08, 0.12, 0.03],
                (0.05, 0.045),
                0.5,
            );
            bones.extend([wing, mirrored(wing, Some(0))]);
            bones.extend([tip, mirrored(tip, Some(4))]);
            bones.extend([leg, mirrored(leg, Some(0))]);
            bones.push(bone(
                Some(0),
                [0.0, 0.5, -0.3],
                [0.0, 0.48, -0.58],
                (0.07, 0.05),
                0.5,
            ));
        }
        "snake" => {
            let n = 8;
            for i in 0..n {
                let (z0, z1) = (0.22 * i as f64, 0.22 * (i + 1) as f64);
                let r = |z: f64| 0.08 - 0.03 * z / (0.22 * n as f64);
                let parent = if i == 0 { None } else { Some(i - 1) };
                bones.push(bone(
                    parent,
                    [0.0, 0.1, z0],
                    [0.0, 0.1, z1],
                    (r(z0), r(z1)),
                    0.45,
                ));
            }
        }
        _ => unreachable!("unknown class {class}"),
    }
    bones
}

/// Distance from `p` to the surface of a bone's round cone (negative inside), approximately.
fn bone_distance(b: &Bone, p: Vec3) -> f64 {
    let axis = vec3::sub(b.tail, b.head);
    let t = (vec3::dot(vec3::sub(p, b.head), axis) / vec3::dot(axis, axis)).clamp(0.0, 1.0);
    let q = vec3::add(b.head, vec3::scale(axis, t));
    vec3::distance(p, q) - (b.head_radius + t * (b.tail_radius - b.head_radius))
}

/// Polynomial smooth minimum with blend width `k`.
fn smooth_min(a: f64, b: f64, k: f64) -> f64 {
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

const BLEND: f64 = 0.05;

fn field(bones: &[Bone], p: Vec3) -> f64 {
    bones
        .iter()
        .map(|b| bone_distance(b, p))
        .reduce(|a, b| smooth_min(a, b, BLEND))
        .expect("a skeleton has bones")
}

/// Extracts the zero level set of `f` on a grid of step `h` over `[lo, hi]` by marching
/// tetrahedra. `f` must be positive on the grid's boundary, so the result is closed.
fn marching_tetrahedra(f: impl Fn(Vec3) -> f64, lo: Vec3, hi: Vec3, h: f64) -> Mesh {
    let dims = [0, 1, 2].map(|k| ((hi[k] - lo[k]) / h).ceil() as usize + 1);
    let node = |i: usize, j: usize, k: usize| i + dims[0] * (j + dims[1] * k);
    let node_position = |n: usize| {
        let (i, j, k) = (
            n % dims[0],
            (n / dims[0]) % dims[1],
            n / (dims[0] * dims[1]),
        );
        [
            lo[0] + i as f64 * h,
            lo[1] + j as f64 * h,
            lo[2] + k as f64 * h,
        ]
    };
    let values: Vec<f64> = (0..dims[0] * dims[1] * dims[2])
        .map(|n| {
            let v = f(node_position(n));
            // No value exactly on the level set: every crossing is strictly inside an edge.
            if v == 0.0 { 1e-12 } else { v }
        })
        .collect();

    let mut positions: Vec<Vec3> = Vec::new();
    let mut edge_vertex: HashMap<(usize, usize), u32> = HashMap::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut crossing = |a: usize, b: usize, positions: &mut Vec<Vec3>| -> u32 {
        let key = (a.min(b), a.max(b));
        *edge_vertex.entry(key).or_insert_with(|| {
            let (fa, fb) = (values[key.0], values[key.1]);
            // Crossings are kept away from the grid nodes, so that no triangle collapses to
            // (nearly) zero area where the surface passes close to a node.
            let t = (fa / (fa - fb)).clamp(0.1, 0.9);
            let (pa, pb) = (node_position(key.0), node_position(key.1));
            positions.push(vec3::add(pa, vec3::scale(vec3::sub(pb, pa), t)));
            (positions.len() - 1) as u32
        })
    };
    const PERMUTATIONS: [[usize; 3]; 6] = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    for k in 0..dims[2] - 1 {
        for j in 0..dims[1] - 1 {
            for i in 0..dims[0] - 1 {
                let corner = |bits: usize| {
                    node(i + (bits & 1), j + ((bits >> 1) & 1), k + ((bits >> 2) & 1))
                };
                for perm in PERMUTATIONS {
                    let b1 = 1 << perm[0];
                    let b2 = b1 | (1 << perm[1]);
                    let tet = [corner(0), corner(b1), corner(b2), corner(7)];
                    let (inside, outside): (Vec<usize>, Vec<usize>) =
                        tet.iter().partition(|&&n| values[n] < 0.0);
                    let faces: Vec<[(usize, usize); 3]> = match (inside.len(), outside.len()) {
                        (1, 3) => vec![[0, 1, 2].map(|o| (inside[0], outside[o]))],
                        (3, 1) => vec![[0, 1, 2].map(|i| (inside[i], outside[0]))],
                        (2, 2) => {
                            let quad = [
                                (inside[0], outside[0]),
                                (inside[0], outside[1]),
                                (inside[1], outside[1]),
                                (inside[1], outside[0]),
                            ];
                            vec![[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
                        }
                        _ => continue,
                    };
                    let centroid = |nodes: &[usize]| {
                        let sum = nodes
                            .iter()
                            .fold([0.0; 3], |s, &n| vec3::add(s, node_position(n)));
                        vec3::scale(sum, 1.0 / nodes.len() as f64)
                    };
                    let outward = vec3::sub(centroid(&outside), centroid(&inside));
                    for face in faces {
                        let mut t = face.map(|(a, b)| crossing(a, b, &mut positions));
                        let [pa, pb, pc] = t.map(|v| positions[v as usize]);
                        if vec3::dot(vec3::triangle_area_vector(pa, pb, pc), outward) < 0.0 {
                            t.swap(1, 2);
                        }
                        triangles.push(t);
                    }
                }
            }
        }
    }
    Mesh::new(positions, triangles).expect("marching tetrahedra yields a valid mesh")
}

/// A rigid motion: `x -> rotation * x + translation`.
#[derive(Debug, Clone, Copy)]
struct Rigid {
    rotation: [[f64; 3]; 3],
    translation: Vec3,
}

impl Rigid {
    const IDENTITY: Rigid = Rigid {
        rotation: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        translation: [0.0; 3],
    };

    fn apply(&self, p: Vec3) -> Vec3 {
        vec3::add(mat_vec(&self.rotation, p), self.translation)
    }
}

fn mat_vec(m: &[[f64; 3]; 3], v: Vec3) -> Vec3 {
    [vec3::dot(m[0], v), vec3::dot(m[1], v), vec3::dot(m[2], v)]
}

fn mat_mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            *cell = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// The rotation by `angle` about the unit `axis` (Rodrigues).
fn axis_angle(axis: Vec3, angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    let t = 1.0 - c;
    [
        [c + x * x * t, x * y * t - z * s, x * z * t + y * s],
        [y * x * t + z * s, c + y * y * t, y * z * t - x * s],
        [z * x * t - y * s, z * y * t + x * s, c + z * z * t],
    ]
}

/// Random joint rotations for one pose, composed down the skeleton into world motions.
fn pose_transforms(bones: &[Bone], rng: &mut SplitMix64, bend_scale: f64) -> Vec<Rigid> {
    let mut transforms: Vec<Rigid> = Vec::with_capacity(bones.len());
    for b in bones {
        let Some(parent) = b.parent else {
            transforms.push(Rigid::IDENTITY);
            continue;
        };
        // A bend about a random axis perpendicular to the bone.
        let dir = vec3::normalized(vec3::sub(b.tail, b.head));
        let helper = if dir[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let u = vec3::normalized(vec3::cross(dir, helper));
        let w = vec3::cross(dir, u);
        let phi = std::f64::consts::TAU * rng.next_f64();
        let axis = vec3::add(vec3::scale(u, phi.cos()), vec3::scale(w, phi.sin()));
        let angle = b.swing * bend_scale * (2.0 * rng.next_f64() - 1.0);
        let local = axis_angle(axis, angle);
        let p = transforms[parent];
        // World: x -> P(head + R (x - head)).
        let rotation = mat_mul(&p.rotation, &local);
        let translation = vec3::sub(p.apply(b.head), mat_vec(&rotation, b.head));
        transforms.push(Rigid {
            rotation,
            translation,
        });
    }
    transforms
}

/// Skinning weights: a softmax over bones of minus the distance to each bone's surface.
fn skinning_weights(bones: &[Bone], rest: &Mesh) -> Vec<Vec<(usize, f64)>> {
    const TEMPERATURE: f64 = 0.04;
    rest.positions()
        .iter()
        .map(|&p| {
            let distances: Vec<f64> = bones.iter().map(|b| bone_distance(b, p)).collect();
            let nearest = distances.iter().cloned().fold(f64::INFINITY, f64::min);
            let mut weights: Vec<(usize, f64)> = distances
                .iter()
                .enumerate()
                .map(|(i, &d)| (i, (-(d - nearest) / TEMPERATURE).exp()))
                .filter(|&(_, w)| w > 1e-6)
                .collect();
            let total: f64 = weights.iter().map(|w| w.1).sum();
            for w in &mut weights {
                w.1 /= total;
            }
            weights
        })
        .collect()
}

/// The rest-pose mesh of a class.
fn rest_mesh(bones: &[Bone], grid_step: f64) -> Mesh {
    let margin = bones
        .iter()
        .map(|b| b.head_radius.max(b.tail_radius))
        .fold(0.0, f64::max)
        + 3.0 * grid_step;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for b in bones {
        for p in [b.head, b.tail] {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k] - margin);
                hi[k] = hi[k].max(p[k] + margin);
            }
        }
    }
    marching_tetrahedra(|p| field(bones, p), lo, hi, grid_step)
}

/// Generates every class in `params.n_poses` poses: `CLASSES.len() * n_poses` shapes, ordered by
/// class then pose.
///
/// # Panics
/// If `grid_step` is not a positive finite number.
pub fn generate(params: &SyntheticParams) -> Vec<SyntheticShape> {
    assert!(
        params.grid_step.is_finite() && params.grid_step > 0.0,
        "grid_step must be positive"
    );
    let mut shapes = Vec::new();
    for (class_idx, class) in CLASSES.iter().enumerate() {
        let bones = skeleton(class);
        let rest = rest_mesh(&bones, params.grid_step);
        let weights = skinning_weights(&bones, &rest);
        let mut rng = SplitMix64::new(
            params.seed ^ (0x5851_F42D_4C95_7F2D_u64.wrapping_mul(class_idx as u64 + 1)),
        );
        for pose in 0..params.n_poses {
            let transforms = pose_transforms(&bones, &mut rng, params.bend_scale);
            let positions = rest
                .positions()
                .iter()
                .zip(&weights)
                .map(|(&p, w)| {
                    w.iter().fold([0.0; 3], |acc, &(b, wt)| {
                        vec3::add(acc, vec3::scale(transforms[b].apply(p), wt))
                    })
                })
                .collect();
            shapes.push(SyntheticShape {
                name: format!("{class}-{pose}"),
                class: class.to_string(),
                pose,
                mesh: rest
                    .with_positions(positions)
                    .expect("skinned positions are finite"),
            });
        }
    }
    shapes
}
