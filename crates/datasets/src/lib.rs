//! Benchmark data for tisim.
//!
//! - [`weld`]: welded (topologically noisy) variants of a shape, the paper's Fig. 9.
//! - [`shortening`]: how much a weld shortened a shape's geodesics.
//! - [`synthetic`]: a small world of articulated shapes in several poses, generated in code, so
//!   that a fresh clone can run the whole pipeline with no download.

pub mod shortening;
pub mod synthetic;
pub mod weld;

pub use shortening::{GeodesicShortening, SHORTENED_BY, geodesic_shortening};
pub use synthetic::{CLASSES, SyntheticParams, SyntheticShape, generate};
pub use weld::{WeldError, WeldPair, WeldParams, WeldReport, weld, weld_pairs};
