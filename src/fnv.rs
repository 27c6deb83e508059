//! FNV-1a, 64 bits: a fixed, platform-independent hash (std's hasher is randomly seeded, and a
//! cryptographic one is more than these need). It names trajectories bit for bit (a trial's
//! trajectory hash, method §10), the poses of a plan's vertices, the gaits of a convergence
//! study and the experiment a browser's stored results belong to. Not for proving a file
//! unedited: results carry SHA-256 digests for that ([`crate::study::seal`]).

/// An FNV-1a hasher.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Fnv {
        Fnv::new()
    }
}

impl Fnv {
    /// The hasher at FNV-1a's offset basis.
    pub const fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    /// Hash `bytes` in.
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Hash in the bits of each float, little-endian.
    pub fn write_f32s(&mut self, xs: &[f32]) {
        for x in xs {
            self.write(&x.to_bits().to_le_bytes());
        }
    }

    /// Hash in the bits of each float, little-endian.
    pub fn write_f64s(&mut self, xs: &[f64]) {
        for x in xs {
            self.write(&x.to_bits().to_le_bytes());
        }
    }

    /// The hash so far.
    pub fn value(&self) -> u64 {
        self.0
    }

    /// The hash so far as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_is_fnv_1a() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(Fnv::new().value(), 0xcbf2_9ce4_8422_2325);
        let mut h = Fnv::new();
        h.write(b"a");
        assert_eq!(h.value(), 0xaf63_dc4c_8601_ec8c);
        let mut h = Fnv::new();
        h.write(b"foobar");
        assert_eq!(h.hex(), "85944171f73967e8");
    }
}
