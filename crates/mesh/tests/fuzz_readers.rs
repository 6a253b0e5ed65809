//! Property-based fuzzing of the readers: random bytes and random mutations of valid files
//! never make a reader panic, and whatever a reader accepts is a valid mesh.

use mesh::io::{MeshFormat, parse_polygons};
use mesh::{Location, RepairOptions, build_mesh};
use proptest::prelude::*;

const OFF: &str = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n4 0 2 3 1\n";
const OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf -4 -2 -1\n";
const PLY: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";

fn binary_ply() -> Vec<u8> {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
    for c in [0.0f64, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bytes.extend_from_slice(&c.to_le_bytes());
    }
    bytes.push(3);
    for i in [0u32, 1, 2] {
        bytes.extend_from_slice(&i.to_le_bytes());
    }
    bytes
}

/// Parses and repairs; any accepted mesh must satisfy the invariants (Mesh::new re-checks them).
fn exercise(bytes: &[u8], format: MeshFormat) {
    let at = Location::file("fuzz");
    if let Ok(soup) = parse_polygons(bytes, format, &at)
        && let Ok((mesh, _)) = build_mesh(soup, &RepairOptions::default(), &at)
    {
        mesh::Mesh::new(mesh.positions().to_vec(), mesh.triangles().to_vec()).unwrap();
    }
}

fn mutate(base: &[u8], edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut bytes = base.to_vec();
    for &(pos, op, value) in edits {
        if bytes.is_empty() {
            bytes.push(value);
            continue;
        }
        let pos = pos % bytes.len();
        match op % 4 {
            0 => bytes[pos] = value,
            1 => bytes.insert(pos, value),
            2 => {
                bytes.remove(pos);
            }
            _ => bytes.truncate(pos),
        }
    }
    bytes
}

/// Bytes that matter to these formats, so that mutations stay near the grammar.
fn interesting_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        Just(b' '),
        Just(b'\n'),
        Just(b'-'),
        Just(b'.'),
        Just(b'/'),
        Just(b'#'),
        Just(b'e'),
        b'0'..=b'9',
        any::<u8>()
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        for format in [MeshFormat::Off, MeshFormat::Obj, MeshFormat::Ply] {
            exercise(&bytes, format);
        }
    }

    #[test]
    fn mutated_files_never_panic(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), interesting_byte()), 1..6)
    ) {
        exercise(&mutate(OFF.as_bytes(), &edits), MeshFormat::Off);
        exercise(&mutate(OBJ.as_bytes(), &edits), MeshFormat::Obj);
        exercise(&mutate(PLY.as_bytes(), &edits), MeshFormat::Ply);
        exercise(&mutate(&binary_ply(), &edits), MeshFormat::Ply);
    }
}

/// Inputs that once crashed a reader (found by the properties above), kept as regressions.
#[test]
fn regressions() {
    // A PLY header announcing a huge element must not try to reserve it.
    exercise(b"ply\nformat ascii 1.0\nelement vertex 99999999999999\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n", MeshFormat::Ply);
    // An OFF header announcing a huge vertex count.
    exercise(b"OFF 4000000000 1 0\n0 0 0\n", MeshFormat::Off);
}
