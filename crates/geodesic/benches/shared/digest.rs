//! A digest of a bench's outputs (FNV-1a over 64-bit words), printed so that a change meant to
//! keep the outputs to the bit shows it did. The geodesic, gmds and joint benches include this
//! file by its path, as they do `reference_field.rs`.

/// FNV-1a's 64-bit state.
pub struct Digest(u64);

impl Digest {
    pub fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    /// Folds in one word (a float's bits, an index or a byte).
    pub fn add(&mut self, word: u64) {
        self.0 = (self.0 ^ word).wrapping_mul(0x0100_0000_01b3);
    }

    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}
