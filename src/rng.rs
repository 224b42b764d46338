//! A deterministic random generator for checks and tests: the same seed gives the same numbers
//! on every machine and thread count. Depends on nothing, so every layer may use it.

/// Deterministic uniform numbers in [0, 1) (xorshift64, 53-bit mantissa).
#[derive(Clone, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// The next number, uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}
