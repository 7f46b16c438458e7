//! Seeded randomness, resolved once from one seed: the disturbance torque `tau_d` (uniform in
//! `[-a, a]` N m per joint per step, CONTROL.md section 2) and the optional Gaussian measurement
//! noise draw from separate ChaCha8 streams of the same seed, so switching noise on never
//! changes the disturbance sequence.
//!
//! Samples are built from raw 64-bit words here (53-bit mantissa floats, Box-Muller normals)
//! rather than through `rand`'s distributions, so the bits depend only on ChaCha8 itself and
//! stay identical across crate upgrades.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Stream numbers of the independent generators of a run.
#[derive(Debug, Clone, Copy)]
pub enum Stream {
    Disturbance = 1,
    MeasurementNoise = 2,
    /// Weight initialisation and training episodes (issue 3).
    Network = 3,
}

/// A reproducible generator: `(seed, stream)` fixes every bit it returns.
#[derive(Debug, Clone)]
pub struct SeededRng {
    rng: ChaCha8Rng,
    spare_normal: Option<f64>,
}

impl SeededRng {
    /// The generator of `stream` for `seed`.
    pub fn new(seed: u64, stream: Stream) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream as u64);
        SeededRng { rng, spare_normal: None }
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [-a, a].
    pub fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }

    /// Standard normal (Box-Muller, both values used).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare_normal.take() {
            return z;
        }
        // 1 - unit() is in (0, 1], so the log is finite.
        let r = (-2.0 * (1.0 - self.unit()).ln()).sqrt();
        let th = std::f64::consts::TAU * self.unit();
        self.spare_normal = Some(r * th.sin());
        r * th.cos()
    }
}
