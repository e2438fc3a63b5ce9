//! Seeded standard-normal noise for the Monte Carlo estimate (no global RNG).
//!
//! Hand-written rather than `rand` + `rand_distr`, for three reasons: this stream fixes every
//! published number (docs/paper, the reference tests, the shipped SARL and SAC weights, which
//! `train` reproduces), and `rand_distr`'s ziggurat normals are another stream; the state is
//! serialised into training checkpoints, so a resumed run continues the same draws; and rand
//! promises value stability only within a minor version. The 40 lines are xoshiro256** and
//! SplitMix64 as their authors publish them (Blackman and Vigna), and `the_stream_is_fixed` below
//! fails on any change to the draws.

/// xoshiro256** seeded through SplitMix64; Box-Muller for normals.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct NoiseRng {
    s: [u64; 4],
    spare: Option<f64>,
}

impl NoiseRng {
    pub fn new(seed: u64) -> Self {
        let mut x = seed;
        let mut next = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        Self { s: [next(), next(), next(), next()], spare: None }
    }

    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A uniform index below `n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64).min(n as f64 - 1.0) as usize
    }

    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let theta = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * theta.sin());
        r * theta.cos()
    }

    /// `n` normals as `f32`.
    pub fn normals(&mut self, n: usize) -> Vec<f32> {
        (0..n).map(|_| self.normal() as f32).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::NoiseRng;

    #[test]
    fn the_stream_is_fixed() {
        let mut rng = NoiseRng::new(7);
        let bits: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
        let normals: Vec<f64> = (0..3).map(|_| rng.normal()).collect();
        assert_eq!(bits, vec![12923355070828475994, 5142052590334782674, 15488392906492639638]);
        assert_eq!(normals, vec![0.19504021629524756, -0.011212817649168339, 0.48413946312229694]);
    }
}
