//! Seeded pseudo-random numbers for simulations and tests that must give the same draws on
//! every platform and with every crate version: the splitmix64 generator (Steele, Lea &
//! Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014), uniform and
//! Box–Muller normal draws. The peer baselines (`peers/common.py`, `eigen_kf.cpp`) use the
//! same stream, so a benchmark problem drawn here is bit-identical to theirs.

use nalgebra::{DefaultAllocator, Dim, Dyn, OMatrix, allocator::Allocator};

/// The splitmix64 pseudo-random generator (Steele, Lea & Flood 2014), exactly as in the
/// peers' `common.py` and `eigen_kf.cpp`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[−1, 1)`: the top 53 bits scaled by `2 / 2⁵³`, minus one.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (2.0 / 9_007_199_254_740_992.0) - 1.0
    }

    /// Uniform in the open interval `(0, 1)`: `(top 53 bits + ½) / 2⁵³` (never 0, so its
    /// logarithm is finite).
    pub fn unit_open(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / 9_007_199_254_740_992.0
    }

    /// A standard normal sample by the Box–Muller transform of two [`unit_open`]
    /// draws (the cosine branch; Box & Muller 1958).
    ///
    /// [`unit_open`]: SplitMix64::unit_open
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.unit_open(), self.unit_open());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// A well-conditioned symmetric positive definite `n × n` matrix `A Aᵀ / n + floor I`
    /// from an [`matrix`](SplitMix64::matrix) of uniforms (exactly symmetric).
    pub fn spd(&mut self, n: usize, floor: f64) -> nalgebra::DMatrix<f64> {
        let a = self.matrix(Dyn(n), Dyn(n));
        let m = &a * a.transpose() / n as f64 + nalgebra::DMatrix::identity(n, n) * floor;
        (&m + m.transpose()) * 0.5
    }

    /// An `r × c` matrix of uniforms, filled row by row (numpy's and the C++ peer's order).
    pub fn matrix<R: Dim, C: Dim>(&mut self, r: R, c: C) -> OMatrix<f64, R, C>
    where
        DefaultAllocator: Allocator<R, C>,
    {
        let mut a = OMatrix::<f64, R, C>::zeros_generic(r, c);
        for i in 0..r.value() {
            for j in 0..c.value() {
                a[(i, j)] = self.uniform();
            }
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_published_reference_stream() {
        // splitmix64 with seed 0 (Vigna's reference splitmix64.c): first outputs
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn matches_the_reference_sequence_for_another_seed() {
        // first outputs for seed 1234567 of the reference C implementation (splitmix64.c)
        let mut g = SplitMix64::new(1_234_567);
        let want = [
            6_457_827_717_110_365_317u64,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for w in want {
            assert_eq!(g.next_u64(), w);
        }
    }

    #[test]
    fn normals_have_unit_moments() {
        let mut g = SplitMix64::new(42);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| g.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // 5 standard errors
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "variance {var}"
        );
    }
}
