//! Wavefront OBJ: `v x y z [w | r g b]` positions and `f` faces whose corners are `i`, `i/t`,
//! `i//n` or `i/t/n`, with 1-based or negative (relative) indices; polygons are allowed. Every
//! object and group is read into one mesh; normals, texture coordinates, materials, lines and
//! points are ignored (a face with fewer than three corners is an error).
//!
//! This reader is the crate's own rather than `tobj`'s: `tobj` renumbers vertices in order of
//! first use, per object, and reports errors without a line number. tisim needs the file's own
//! vertex numbering (weld reports and vertex maps refer to it) and errors that name the line.

use std::io::Write;

use super::{TextLines, parse_real};
use crate::error::{Location, MeshError};
use crate::mesh::{Mesh, check_face, check_finite};
use crate::repair::PolygonSoup;

/// Parses a Wavefront OBJ file held in `text`; `at` names the file in errors.
pub fn parse_obj(text: &str, at: &Location) -> Result<PolygonSoup, MeshError> {
    let mut soup = PolygonSoup::new();
    let mut face_lines: Vec<usize> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    let mut lines = TextLines::new(text);
    while let Some((line, tokens)) = lines.next_tokens() {
        let line_at = at.at_line(line);
        match tokens[0] {
            "v" => {
                let vertex_idx = soup.positions.len();
                if tokens.len() < 4 {
                    return Err(MeshError::Syntax {
                        at: line_at,
                        message: format!("vertex {vertex_idx} needs 3 coordinates"),
                    });
                }
                let mut p = [0.0; 3];
                for k in 0..3 {
                    p[k] = parse_real(tokens[k + 1], &line_at)?;
                }
                check_finite(p, vertex_idx, &line_at)?;
                soup.positions.push(p);
            }
            "f" => {
                let face_idx = soup.n_faces();
                corners.clear();
                for token in &tokens[1..] {
                    corners.push(parse_corner(
                        token,
                        face_idx,
                        soup.positions.len(),
                        &line_at,
                    )?);
                }
                if corners.len() < 3 {
                    return Err(MeshError::TooFewCorners {
                        at: line_at,
                        face_idx,
                        n_corners: corners.len(),
                    });
                }
                soup.push_face(&corners);
                face_lines.push(line);
            }
            _ => {}
        }
    }
    // Faces may name vertices that come later in the file: check ranges once all are read.
    for (face_idx, &line) in face_lines.iter().enumerate() {
        let face = &soup.corners[soup.face_offsets[face_idx]..soup.face_offsets[face_idx + 1]];
        check_face(face, face_idx, soup.positions.len(), &at.at_line(line))?;
    }
    if soup.positions.is_empty() || soup.n_faces() == 0 {
        return Err(MeshError::Empty {
            at: at.clone(),
            what: if soup.positions.is_empty() {
                "no vertices"
            } else {
                "no faces"
            }
            .into(),
        });
    }
    Ok(soup)
}

/// The 0-based vertex of one face corner (`i`, `i/t`, `i//n`, `i/t/n`); a negative index counts
/// back from the `n_read` vertices read so far. Upper bounds are checked later.
fn parse_corner(
    token: &str,
    face_idx: usize,
    n_read: usize,
    at: &Location,
) -> Result<u32, MeshError> {
    let index_text = token.split('/').next().unwrap_or("");
    let index = index_text.parse::<i64>().map_err(|_| MeshError::Syntax {
        at: at.clone(),
        message: format!("face {face_idx}: expected a vertex index, found '{token}'"),
    })?;
    let resolved = if index > 0 {
        index - 1
    } else {
        n_read as i64 + index
    };
    if index == 0 {
        return Err(MeshError::Syntax {
            at: at.clone(),
            message: format!(
                "face {face_idx}: vertex index 0 in '{token}' (OBJ indices start at 1; negative ones count back from the last vertex)"
            ),
        });
    }
    if resolved < 0 || resolved > u32::MAX as i64 {
        return Err(MeshError::IndexOutOfRange {
            at: at.clone(),
            face_idx,
            vertex_idx: resolved,
            n_vertices: n_read,
        });
    }
    Ok(resolved as u32)
}

/// Writes `mesh` as Wavefront OBJ (1-based `f a b c`), coordinates in full precision.
pub fn write_obj<W: Write>(mesh: &Mesh, mut out: W) -> std::io::Result<()> {
    writeln!(
        out,
        "# written by tisim: {} vertices, {} triangles",
        mesh.n_vertices(),
        mesh.n_triangles()
    )?;
    for p in mesh.positions() {
        writeln!(out, "v {:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for t in mesh.triangles() {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    out.flush()
}
