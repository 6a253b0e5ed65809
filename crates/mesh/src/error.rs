//! The one error type of the `mesh` crate.

use std::fmt;
use std::path::PathBuf;

/// Where in the input a problem was found: a file (if any) and a line or byte offset in it.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Location {
    /// The file that was read; `None` for meshes built in memory.
    pub path: Option<PathBuf>,
    /// The position inside the file.
    pub position: Position,
}

/// A position inside an input file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Position {
    /// No position is known (the whole file, or a mesh built in memory).
    #[default]
    Unknown,
    /// A 1-based line number of a text file.
    Line(usize),
    /// A 0-based byte offset into a binary file.
    Byte(u64),
}

impl Location {
    /// A location naming only a file.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            path: Some(path.into()),
            position: Position::Unknown,
        }
    }

    /// The same file at a 1-based line.
    pub fn at_line(&self, line: usize) -> Self {
        Self {
            path: self.path.clone(),
            position: Position::Line(line),
        }
    }

    /// The same file at a byte offset.
    pub fn at_byte(&self, byte: u64) -> Self {
        Self {
            path: self.path.clone(),
            position: Position::Byte(byte),
        }
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(path) => write!(f, "{}", path.display())?,
            None => write!(f, "mesh")?,
        }
        match self.position {
            Position::Unknown => Ok(()),
            Position::Line(line) => write!(f, ":{line}"),
            Position::Byte(byte) => write!(f, " (byte {byte})"),
        }
    }
}

/// Everything that can go wrong when reading, writing or building a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file's extension names no format this crate reads.
    #[error("{path}: unknown mesh format '{extension}' (expected .off, .obj or .ply)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its extension, possibly empty.
        extension: String,
    },
    /// A line or header that does not follow the format.
    #[error("{at}: {message}")]
    Syntax {
        /// Where.
        at: Location,
        /// What was expected and what was found.
        message: String,
    },
    /// A valid file in a variant of the format that tisim does not read.
    #[error("{at}: {message}")]
    Unsupported {
        /// Where.
        at: Location,
        /// What is not supported and what to do instead.
        message: String,
    },
    /// The file ends before the elements its header announces.
    #[error(
        "{at}: file ends early: the header announces {expected} {what} but only {found} were read"
    )]
    Truncated {
        /// Where the file ended.
        at: Location,
        /// "vertices" or "faces".
        what: &'static str,
        /// How many the header announces.
        expected: usize,
        /// How many were read.
        found: usize,
    },
    /// More data than the header announces.
    #[error("{at}: {message}")]
    CountMismatch {
        /// Where.
        at: Location,
        /// Declared and actual counts.
        message: String,
    },
    /// A face names a vertex that does not exist.
    #[error(
        "{at}: face {face_idx} references vertex {vertex_idx} but the mesh has {n_vertices} vertices"
    )]
    IndexOutOfRange {
        /// Where.
        at: Location,
        /// 0-based face number.
        face_idx: usize,
        /// The vertex it names, 0-based (negative for a relative OBJ index that reaches before the first vertex).
        vertex_idx: i64,
        /// How many vertices there are.
        n_vertices: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("{at}: vertex {vertex_idx} has a non-finite coordinate ({x}, {y}, {z})")]
    NonFinite {
        /// Where.
        at: Location,
        /// 0-based vertex number.
        vertex_idx: usize,
        /// The coordinates as read.
        x: f64,
        /// The coordinates as read.
        y: f64,
        /// The coordinates as read.
        z: f64,
    },
    /// A face uses one vertex twice.
    #[error("{at}: face {face_idx} uses vertex {vertex_idx} more than once")]
    RepeatedVertex {
        /// Where.
        at: Location,
        /// 0-based face number.
        face_idx: usize,
        /// The repeated vertex, 0-based.
        vertex_idx: usize,
    },
    /// A face with fewer than three vertices.
    #[error("{at}: face {face_idx} has {n_corners} vertices; a face needs at least 3")]
    TooFewCorners {
        /// Where.
        at: Location,
        /// 0-based face number.
        face_idx: usize,
        /// How many it has.
        n_corners: usize,
    },
    /// A decimation that cannot reach its target.
    #[error("cannot decimate a mesh of {vertices} vertices to {target}: {reason}")]
    Decimation {
        /// The mesh's vertices.
        vertices: usize,
        /// The vertices asked for.
        target: usize,
        /// Why not.
        reason: String,
    },
    /// No vertices or no faces (before or after repairs).
    #[error("{at}: the mesh is empty: {what}")]
    Empty {
        /// Where.
        at: Location,
        /// What is missing.
        what: String,
    },
}

impl MeshError {
    /// Replaces an unknown file in the error's location by `path` (used when a reader that
    /// works on bytes is called on a file).
    pub fn in_file(mut self, path: &std::path::Path) -> Self {
        if let Some(at) = self.location_mut()
            && at.path.is_none()
        {
            at.path = Some(path.to_path_buf());
        }
        self
    }

    fn location_mut(&mut self) -> Option<&mut Location> {
        match self {
            MeshError::Io { .. }
            | MeshError::UnknownFormat { .. }
            | MeshError::Decimation { .. } => None,
            MeshError::Syntax { at, .. }
            | MeshError::Unsupported { at, .. }
            | MeshError::Truncated { at, .. }
            | MeshError::CountMismatch { at, .. }
            | MeshError::IndexOutOfRange { at, .. }
            | MeshError::NonFinite { at, .. }
            | MeshError::RepeatedVertex { at, .. }
            | MeshError::TooFewCorners { at, .. }
            | MeshError::Empty { at, .. } => Some(at),
        }
    }

    /// The location the error names, if it names one inside a file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            MeshError::Io { .. }
            | MeshError::UnknownFormat { .. }
            | MeshError::Decimation { .. } => None,
            MeshError::Syntax { at, .. }
            | MeshError::Unsupported { at, .. }
            | MeshError::Truncated { at, .. }
            | MeshError::CountMismatch { at, .. }
            | MeshError::IndexOutOfRange { at, .. }
            | MeshError::NonFinite { at, .. }
            | MeshError::RepeatedVertex { at, .. }
            | MeshError::TooFewCorners { at, .. }
            | MeshError::Empty { at, .. } => Some(at),
        }
    }
}
