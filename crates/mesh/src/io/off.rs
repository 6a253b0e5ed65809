//! The Object File Format (OFF), ASCII: `OFF` (or `COFF`, `NOFF`, `CNOFF`, `STOFF`...; the extra
//! per-vertex attributes are read past), then `V F E`, then `V` vertex lines and `F` face lines
//! `n i_1 ... i_n [colour]` with 0-based indices. Comments (`#` to the end of a line) and blank
//! lines are allowed anywhere. The header line may also carry the counts (`OFF 8 12 0`).
//! Binary OFF and the dimension variants (`4OFF`, `nOFF`) are refused with a clear error.

use std::io::Write;

use super::{TextLines, check_index, parse_real};
use crate::error::{Location, MeshError};
use crate::mesh::{Mesh, check_finite};
use crate::repair::PolygonSoup;

/// Parses an ASCII OFF file held in `text`; `at` names the file in errors.
pub fn parse_off(text: &str, at: &Location) -> Result<PolygonSoup, MeshError> {
    let mut lines = TextLines::new(text);
    let (header_line, header) = lines.next_tokens().ok_or_else(|| MeshError::Empty {
        at: at.clone(),
        what: "the file has no OFF header".into(),
    })?;
    let keyword = header[0];
    check_keyword(keyword, &header, &at.at_line(header_line))?;

    let (counts_line, counts) = if header.len() > 1 {
        (header_line, header[1..].to_vec())
    } else {
        lines.next_tokens().ok_or_else(|| MeshError::Truncated {
            at: at.at_line(header_line),
            what: "header counts",
            expected: 1,
            found: 0,
        })?
    };
    let counts_at = at.at_line(counts_line);
    if counts.len() < 2 {
        return Err(MeshError::Syntax {
            at: counts_at,
            message: format!(
                "expected the counts 'V F E' after the OFF header, found '{}'",
                counts.join(" ")
            ),
        });
    }
    let n_vertices = parse_count(counts[0], "vertex count", &counts_at)?;
    let n_faces = parse_count(counts[1], "face count", &counts_at)?;
    if n_vertices > u32::MAX as usize {
        return Err(MeshError::Unsupported {
            at: counts_at,
            message: format!(
                "{n_vertices} vertices: tisim reads at most {} vertices",
                u32::MAX
            ),
        });
    }

    let mut soup = PolygonSoup::new();
    // Reserve no more than the text could hold, so that a lying header cannot exhaust memory.
    soup.positions.reserve(n_vertices.min(text.len() / 6));
    for vertex_idx in 0..n_vertices {
        let (line, tokens) = lines.next_tokens().ok_or_else(|| MeshError::Truncated {
            at: at.at_line(lines.last_line()),
            what: "vertices",
            expected: n_vertices,
            found: vertex_idx,
        })?;
        let line_at = at.at_line(line);
        if tokens.len() < 3 {
            return Err(MeshError::Syntax {
                at: line_at,
                message: format!(
                    "vertex {vertex_idx} needs 3 coordinates, found '{}'",
                    tokens.join(" ")
                ),
            });
        }
        let mut p = [0.0; 3];
        for k in 0..3 {
            p[k] = parse_real(tokens[k], &line_at)?;
        }
        check_finite(p, vertex_idx, &line_at)?;
        soup.positions.push(p);
    }

    let mut corners: Vec<u32> = Vec::with_capacity(8);
    for face_idx in 0..n_faces {
        let (line, tokens) = lines.next_tokens().ok_or_else(|| MeshError::Truncated {
            at: at.at_line(lines.last_line()),
            what: "faces",
            expected: n_faces,
            found: face_idx,
        })?;
        let line_at = at.at_line(line);
        let n_corners = parse_count(tokens[0], "face corner count", &line_at)?;
        if tokens.len() < 1 + n_corners {
            return Err(MeshError::Syntax {
                at: line_at,
                message: format!(
                    "face {face_idx} declares {n_corners} vertices but lists {}",
                    tokens.len() - 1
                ),
            });
        }
        corners.clear();
        for token in &tokens[1..1 + n_corners] {
            corners.push(check_index(token, face_idx, n_vertices, &line_at)?);
        }
        crate::mesh::check_face(&corners, face_idx, n_vertices, &line_at)?;
        soup.push_face(&corners);
    }

    if let Some((line, tokens)) = lines.next_tokens() {
        return Err(MeshError::CountMismatch {
            at: at.at_line(line),
            message: format!(
                "unexpected data '{}' after the {n_faces} faces that the header announces",
                tokens.join(" ")
            ),
        });
    }
    Ok(soup)
}

fn check_keyword(keyword: &str, header: &[&str], at: &Location) -> Result<(), MeshError> {
    let Some(prefix) = keyword.strip_suffix("OFF") else {
        return Err(MeshError::Syntax {
            at: at.clone(),
            message: format!("expected an OFF header, found '{keyword}'"),
        });
    };
    if prefix.contains('4') || prefix.contains('n') {
        return Err(MeshError::Unsupported {
            at: at.clone(),
            message: format!("'{keyword}' (points in other than 3 dimensions) is not supported"),
        });
    }
    if !prefix.chars().all(|c| matches!(c, 'S' | 'T' | 'C' | 'N')) {
        return Err(MeshError::Syntax {
            at: at.clone(),
            message: format!("unknown OFF variant '{keyword}'"),
        });
    }
    if header
        .get(1)
        .is_some_and(|t| t.eq_ignore_ascii_case("BINARY"))
    {
        return Err(MeshError::Unsupported {
            at: at.clone(),
            message: "binary OFF is not supported: convert the file to ASCII OFF, OBJ or PLY"
                .into(),
        });
    }
    Ok(())
}

fn parse_count(token: &str, what: &str, at: &Location) -> Result<usize, MeshError> {
    token.parse::<usize>().map_err(|_| MeshError::Syntax {
        at: at.clone(),
        message: format!("expected a non-negative {what}, found '{token}'"),
    })
}

/// Writes `mesh` as ASCII OFF, with coordinates in full precision (they read back bit for bit).
pub fn write_off<W: Write>(mesh: &Mesh, mut out: W) -> std::io::Result<()> {
    writeln!(out, "OFF")?;
    writeln!(out, "{} {} 0", mesh.n_vertices(), mesh.n_triangles())?;
    for p in mesh.positions() {
        writeln!(out, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for t in mesh.triangles() {
        writeln!(out, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    out.flush()
}
