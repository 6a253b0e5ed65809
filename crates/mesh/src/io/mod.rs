//! Reading and writing meshes: OFF, Wavefront OBJ and PLY in, OFF and OBJ out.
//!
//! [`read_mesh`] picks the reader by the file's extension, checks everything the file says
//! (an error names the file, the line or byte offset, and the problem), then triangulates and
//! repairs the polygons as [`RepairOptions`] asks and reports what it changed.

mod obj;
mod off;
mod ply;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub use obj::{parse_obj, write_obj};
pub use off::{parse_off, write_off};
pub use ply::parse_ply;

use crate::error::{Location, MeshError};
use crate::mesh::Mesh;
use crate::repair::{PolygonSoup, RepairOptions, RepairReport, build_mesh};

/// The mesh file formats tisim reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    /// Object File Format, ASCII.
    Off,
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY, ASCII or binary.
    Ply,
}

impl MeshFormat {
    /// The format named by a file's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self, MeshError> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        match extension.as_str() {
            "off" => Ok(Self::Off),
            "obj" => Ok(Self::Obj),
            "ply" => Ok(Self::Ply),
            _ => Err(MeshError::UnknownFormat {
                path: path.to_path_buf(),
                extension,
            }),
        }
    }
}

/// Reads the polygons of a mesh file without repairing them.
pub fn read_polygons(path: &Path) -> Result<PolygonSoup, MeshError> {
    let format = MeshFormat::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_polygons(&bytes, format, &Location::file(path))
}

/// Parses the bytes of a mesh file in the given format; `at` names the file in errors.
pub fn parse_polygons(
    bytes: &[u8],
    format: MeshFormat,
    at: &Location,
) -> Result<PolygonSoup, MeshError> {
    match format {
        MeshFormat::Off => parse_off(&String::from_utf8_lossy(bytes), at),
        MeshFormat::Obj => parse_obj(&String::from_utf8_lossy(bytes), at),
        MeshFormat::Ply => parse_ply(bytes, at),
    }
}

/// Reads a mesh file (format by extension), then triangulates and repairs it.
pub fn read_mesh(path: &Path, options: &RepairOptions) -> Result<(Mesh, RepairReport), MeshError> {
    let soup = read_polygons(path)?;
    build_mesh(soup, options, &Location::file(path))
}

/// Writes a mesh, in the format named by the path's extension (OFF or OBJ).
pub fn write_mesh(mesh: &Mesh, path: &Path) -> Result<(), MeshError> {
    let format = MeshFormat::from_path(path)?;
    let io_error = |source| MeshError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = BufWriter::new(File::create(path).map_err(io_error)?);
    match format {
        MeshFormat::Off => write_off(mesh, file),
        MeshFormat::Obj => write_obj(mesh, file),
        MeshFormat::Ply => {
            return Err(MeshError::Unsupported {
                at: Location::file(path),
                message: "tisim writes OFF and OBJ, not PLY".into(),
            });
        }
    }
    .map_err(io_error)
}

/// Lines of a text file, split into whitespace-separated tokens with `#` comments and blank
/// lines skipped, numbered from 1.
pub(crate) struct TextLines<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    last_line: usize,
}

impl<'a> TextLines<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        Self {
            lines: text.lines().enumerate(),
            last_line: 0,
        }
    }

    /// The next line that has tokens, with its number.
    pub(crate) fn next_tokens(&mut self) -> Option<(usize, Vec<&'a str>)> {
        for (idx, line) in self.lines.by_ref() {
            self.last_line = idx + 1;
            let content = line.split('#').next().unwrap_or("");
            let tokens: Vec<&str> = content.split_whitespace().collect();
            if !tokens.is_empty() {
                return Some((idx + 1, tokens));
            }
        }
        None
    }

    /// The number of the last line read (0 before any).
    pub(crate) fn last_line(&self) -> usize {
        self.last_line
    }
}

/// Parses a coordinate.
pub(crate) fn parse_real(token: &str, at: &Location) -> Result<f64, MeshError> {
    token.parse::<f64>().map_err(|_| MeshError::Syntax {
        at: at.clone(),
        message: format!("expected a number, found '{token}'"),
    })
}

/// Parses a 0-based vertex index of face `face_idx` and checks its range.
pub(crate) fn check_index(
    token: &str,
    face_idx: usize,
    n_vertices: usize,
    at: &Location,
) -> Result<u32, MeshError> {
    let value = token.parse::<i64>().map_err(|_| MeshError::Syntax {
        at: at.clone(),
        message: format!("face {face_idx}: expected a vertex index, found '{token}'"),
    })?;
    if value < 0 || value as u64 >= n_vertices as u64 {
        return Err(MeshError::IndexOutOfRange {
            at: at.clone(),
            face_idx,
            vertex_idx: value,
            n_vertices,
        });
    }
    Ok(value as u32)
}
