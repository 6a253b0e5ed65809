//! Each error class of the readers, on a small malformed file: the error names the file, the
//! line (or byte) and the problem, and nothing panics.

use std::path::{Path, PathBuf};

use mesh::{MeshError, Position, RepairOptions, read_mesh};

fn write_temp(name: &str, contents: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tisim-mesh-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

fn read_err(name: &str, contents: &str) -> (MeshError, PathBuf) {
    let path = write_temp(name, contents.as_bytes());
    let err = read_mesh(&path, &RepairOptions::default()).expect_err("malformed file must fail");
    (err, path)
}

fn assert_names(err: &MeshError, path: &Path, line: Option<usize>, words: &str) {
    let message = err.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "message names the file: {message}"
    );
    if let Some(line) = line {
        assert!(
            message.contains(&format!(":{line}:")),
            "message names line {line}: {message}"
        );
        assert_eq!(err.location().unwrap().position, Position::Line(line));
    }
    assert!(message.contains(words), "message says '{words}': {message}");
}

const CUBE_CORNERS: &str = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";

#[test]
fn off_truncated_vertices() {
    let (err, path) = read_err("truncated.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n");
    assert!(
        matches!(
            err,
            MeshError::Truncated {
                expected: 4,
                found: 2,
                ..
            }
        ),
        "{err}"
    );
    assert_names(&err, &path, Some(4), "ends early");
}

#[test]
fn off_truncated_faces() {
    let text = format!("OFF\n4 2 0\n{CUBE_CORNERS}3 0 1 2\n");
    let (err, path) = read_err("truncated-faces.off", &text);
    assert!(
        matches!(err, MeshError::Truncated { what: "faces", .. }),
        "{err}"
    );
    assert_names(&err, &path, Some(7), "2 faces");
}

#[test]
fn off_wrong_corner_count() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}4 0 1 2\n");
    let (err, path) = read_err("corners.off", &text);
    assert_names(&err, &path, Some(7), "declares 4 vertices but lists 3");
}

#[test]
fn off_extra_data_is_a_count_mismatch() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}3 0 1 2\n3 0 2 3\n");
    let (err, path) = read_err("extra.off", &text);
    assert!(matches!(err, MeshError::CountMismatch { .. }), "{err}");
    assert_names(&err, &path, Some(8), "after the 1 faces");
}

#[test]
fn off_index_out_of_range() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}3 0 1 9\n");
    let (err, path) = read_err("range.off", &text);
    assert!(matches!(
        err,
        MeshError::IndexOutOfRange {
            vertex_idx: 9,
            n_vertices: 4,
            ..
        }
    ));
    assert_names(
        &err,
        &path,
        Some(7),
        "face 0 references vertex 9 but the mesh has 4 vertices",
    );
}

#[test]
fn off_negative_index() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}3 0 -1 2\n");
    let (err, path) = read_err("negative.off", &text);
    assert_names(&err, &path, Some(7), "references vertex -1");
}

#[test]
fn off_nan_and_infinite_coordinates() {
    for bad in ["nan", "inf", "-infinity"] {
        let text = format!("OFF\n3 1 0\n0 0 0\n1 {bad} 0\n0 1 0\n3 0 1 2\n");
        let (err, path) = read_err("nan.off", &text);
        assert!(
            matches!(err, MeshError::NonFinite { vertex_idx: 1, .. }),
            "{err}"
        );
        assert_names(&err, &path, Some(4), "vertex 1 has a non-finite coordinate");
    }
}

#[test]
fn off_repeated_vertex_in_face() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}3 0 1 1\n");
    let (err, path) = read_err("repeat.off", &text);
    assert!(matches!(
        err,
        MeshError::RepeatedVertex { vertex_idx: 1, .. }
    ));
    assert_names(&err, &path, Some(7), "uses vertex 1 more than once");
}

#[test]
fn off_face_with_two_corners() {
    let text = format!("OFF\n4 1 0\n{CUBE_CORNERS}2 0 1\n");
    let (err, path) = read_err("two.off", &text);
    assert!(matches!(err, MeshError::TooFewCorners { n_corners: 2, .. }));
    assert_names(&err, &path, Some(7), "needs at least 3");
}

#[test]
fn off_empty_mesh() {
    let (err, path) = read_err("empty.off", "OFF\n0 0 0\n");
    assert!(matches!(err, MeshError::Empty { .. }), "{err}");
    assert_names(&err, &path, None, "empty");
    let (err, path) = read_err("blank.off", "# only a comment\n\n");
    assert_names(&err, &path, None, "no OFF header");
}

#[test]
fn off_syntax_errors() {
    let (err, path) = read_err("header.off", "PLY\n");
    assert_names(&err, &path, Some(1), "expected an OFF header");
    let (err, path) = read_err("counts.off", "OFF\nfour 1 0\n");
    assert_names(&err, &path, Some(2), "vertex count");
    let text = "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n";
    let (err, path) = read_err("coord.off", text);
    assert_names(&err, &path, Some(4), "expected a number, found 'x'");
}

#[test]
fn off_variants_read_or_refused() {
    // COFF and NOFF carry extra per-vertex values that are read past.
    let coff = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n";
    let path = write_temp("colour.off", coff.as_bytes());
    let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
    assert_eq!(mesh.n_triangles(), 1);
    let noff = "NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n";
    let path = write_temp("normals.off", noff.as_bytes());
    assert_eq!(
        read_mesh(&path, &RepairOptions::default())
            .unwrap()
            .0
            .n_vertices(),
        3
    );
    let (err, path) = read_err("four.off", "4OFF\n1 1 0\n0 0 0 0\n");
    assert!(matches!(err, MeshError::Unsupported { .. }));
    assert_names(&err, &path, Some(1), "not supported");
    let (err, path) = read_err("binary.off", "OFF BINARY\n");
    assert_names(&err, &path, Some(1), "binary OFF is not supported");
}

#[test]
fn obj_errors_name_their_line() {
    let (err, path) = read_err("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    assert!(
        matches!(
            err,
            MeshError::IndexOutOfRange {
                vertex_idx: 6,
                n_vertices: 3,
                ..
            }
        ),
        "{err}"
    );
    assert_names(&err, &path, Some(4), "references vertex 6");
    let (err, path) = read_err("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    assert_names(&err, &path, Some(4), "OBJ indices start at 1");
    let (err, path) = read_err("nan.obj", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n");
    assert!(
        matches!(err, MeshError::NonFinite { vertex_idx: 1, .. }),
        "{err}"
    );
    assert_names(&err, &path, Some(2), "non-finite");
    let (err, path) = read_err("repeat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 2\n");
    assert_names(&err, &path, Some(4), "more than once");
    let (err, path) = read_err("syntax.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
    assert_names(&err, &path, Some(2), "expected a number");
    let (err, path) = read_err("line.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n");
    assert_names(&err, &path, Some(5), "needs at least 3");
    let (err, path) = read_err("empty.obj", "# nothing\nv 0 0 0\n");
    assert_names(&err, &path, None, "empty");
}

#[test]
fn obj_relative_indices_and_polygons() {
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf -4//1 -3//1 -2//1 -1//1\n";
    let path = write_temp("quad.obj", text.as_bytes());
    let (mesh, report) = read_mesh(&path, &RepairOptions::default()).unwrap();
    assert_eq!((mesh.n_vertices(), mesh.n_triangles()), (4, 2));
    assert_eq!(report.polygons_triangulated, 1);
    assert!((mesh.total_area() - 1.0).abs() < 1e-12);
}

fn ply_header(format: &str, n_vertices: usize, n_faces: usize) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex {n_vertices}\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face {n_faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
}

#[test]
fn ply_ascii_reads_and_errors() {
    let good = ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 2\n";
    let path = write_temp("good.ply", good.as_bytes());
    let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
    assert_eq!((mesh.n_vertices(), mesh.n_triangles()), (3, 1));

    let (err, path) = read_err(
        "range.ply",
        &(ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 2\n0 1 0 3\n3 0 1 5\n"),
    );
    assert_names(&err, &path, Some(15), "references vertex 5");
    let (err, path) = read_err(
        "short.ply",
        &(ply_header("ascii", 3, 1) + "0 0 0 1\n1 0 0 2\n"),
    );
    assert!(matches!(err, MeshError::Truncated { .. }), "{err}");
    assert_names(&err, &path, Some(13), "ends early");
    let (err, path) = read_err(
        "nan.ply",
        &(ply_header("ascii", 3, 1) + "0 0 0 1\nnan 0 0 2\n0 1 0 3\n3 0 1 2\n"),
    );
    assert_names(&err, &path, Some(13), "non-finite");
    let (err, path) = read_err(
        "type.ply",
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
    );
    assert_names(&err, &path, Some(4), "unknown property type 'quad'");
    let (err, path) = read_err("nohead.ply", "ply\nformat ascii 1.0\n");
    assert_names(&err, &path, None, "end_header");
}

fn binary_ply(little_endian: bool, truncate: usize) -> Vec<u8> {
    let format = if little_endian {
        "binary_little_endian"
    } else {
        "binary_big_endian"
    };
    let mut bytes = ply_header(format, 3, 1).into_bytes();
    let f32s = |v: f32| {
        if little_endian {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        }
    };
    let i32s = |v: i32| {
        if little_endian {
            v.to_le_bytes()
        } else {
            v.to_be_bytes()
        }
    };
    for p in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in p {
            bytes.extend_from_slice(&f32s(c));
        }
        bytes.push(7);
    }
    bytes.push(3);
    for i in [0, 1, 2] {
        bytes.extend_from_slice(&i32s(i));
    }
    bytes.truncate(bytes.len() - truncate);
    bytes
}

#[test]
fn ply_binary_both_byte_orders() {
    for little_endian in [true, false] {
        let path = write_temp("bin.ply", &binary_ply(little_endian, 0));
        let (mesh, _) = read_mesh(&path, &RepairOptions::default()).unwrap();
        assert_eq!(mesh.positions()[1], [1.0, 0.0, 0.0]);
        assert_eq!(mesh.triangles(), &[[0, 1, 2]]);
        let path = write_temp("cut.ply", &binary_ply(little_endian, 3));
        let err = read_mesh(&path, &RepairOptions::default()).unwrap_err();
        assert!(err.to_string().contains("(byte"), "{err}");
        assert!(err.to_string().contains("ends early"), "{err}");
    }
}

#[test]
fn unknown_extension_and_missing_file() {
    let path = write_temp("mesh.stl", b"solid");
    let err = read_mesh(&path, &RepairOptions::default()).unwrap_err();
    assert!(
        err.to_string().contains("unknown mesh format 'stl'"),
        "{err}"
    );
    let err = read_mesh(Path::new("/nonexistent/cat.off"), &RepairOptions::default()).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/cat.off"), "{err}");
}

#[test]
fn a_soup_built_in_code_is_checked_as_a_file_is() {
    let at = mesh::Location::file("arrays");
    let soup = |faces: &[&[u32]]| {
        let mut soup = mesh::PolygonSoup::new();
        soup.positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        for face in faces {
            soup.push_face(face);
        }
        soup
    };
    let err = mesh::build_mesh(soup(&[&[0, 1, 7]]), &RepairOptions::default(), &at).unwrap_err();
    assert!(matches!(
        err,
        MeshError::IndexOutOfRange {
            face_idx: 0,
            vertex_idx: 7,
            n_vertices: 3,
            ..
        }
    ));
    assert!(err.to_string().contains("arrays"), "{err}");
    for short in [&[][..], &[0][..], &[0, 1][..]] {
        let err = mesh::build_mesh(soup(&[&[0, 1, 2], short]), &RepairOptions::default(), &at)
            .unwrap_err();
        assert!(
            matches!(err, MeshError::TooFewCorners { face_idx: 1, .. }),
            "{err}"
        );
    }
}
