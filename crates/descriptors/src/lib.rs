//! Global shape descriptors, the baselines of section 5.3 of Bronstein, Bronstein and Kimmel
//! (2009). Each comes as a pair of functions: describe a shape once, then compare two
//! descriptions.
//!
//! - [`d2`]: the D2 shape distribution of Osada, Funkhouser, Chazelle and Dobkin (2002).

pub mod d2;

pub use d2::{D2Descriptor, D2Error, D2Params, D2Range, d2_describe, d2_distance};
