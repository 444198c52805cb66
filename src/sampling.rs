//! Points of the unit cube for sampled design spaces, each computed from the seed and its index
//! alone, so that a design is the same on any thread count, after a resume, and (for `random` and
//! `sobol`) in any sample that has at least as many points.
//!
//! - `random`: independent uniform coordinates from ChaCha8 (the `rand_chacha` crate), one stream per
//!   point (the stream number is the index), its first draws in dimension order: a counter-based
//!   generator, nothing carried from one point to the next.
//! - `sobol`: the Sobol sequence of Joe and Kuo's direction numbers (`new-joe-kuo-6`, as the `sobol`
//!   crate gives them; point `i` is the crate's `i`-th point, computed directly from the Gray code of
//!   `i`), 32 bits deep, each dimension Owen-scrambled by a hash of the seed and the dimension
//!   (`sobol_burley`'s nested uniform scramble). Any prefix of 2^m points is a (t, m, s)-net.
//! - `latin`: a Latin hypercube of `count` points: in each dimension the points fall one in each of
//!   the `count` equal strata, the stratum of point `i` given by a seeded random-access permutation
//!   of `0..count` (an invertible hash on the next power of two, cycle-walked), jittered uniformly
//!   within it from the point's ChaCha8 stream. Its points depend on `count`.
//!
//! Every coordinate lies in the open interval (0, 1) for `sobol` (the centre of its 2^-32 cell) and
//! in [0, 1) for the others.

use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// How the points are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Independent uniform points.
    Random,
    /// The Owen-scrambled Sobol sequence.
    Sobol,
    /// A Latin hypercube of the sample's size.
    Latin,
}

impl Method {
    /// The names of the methods, as written in a study file.
    pub const NAMES: [&'static str; 3] = ["random", "sobol", "latin"];

    /// The method of a name of [`Method::NAMES`].
    pub fn from_name(name: &str) -> Option<Method> {
        match name {
            "random" => Some(Method::Random),
            "sobol" => Some(Method::Sobol),
            "latin" => Some(Method::Latin),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Random => "random",
            Method::Sobol => "sobol",
            Method::Latin => "latin",
        }
    }
}

/// The most dimensions of a Sobol sample (the direction numbers kept).
pub const MAX_SOBOL_DIMENSIONS: usize = 100;

/// The most points of a Sobol sample (32-bit direction numbers).
pub const MAX_SOBOL_POINTS: u64 = 1 << 32;

/// A sampler: `count` points in `dims` dimensions for a seed.
#[derive(Clone)]
pub struct Sampler {
    method: Method,
    count: u64,
    dims: usize,
    seed: u64,
    rng: ChaCha8Rng,
    /// Sobol direction numbers, 32 per dimension.
    directions: Vec<[u32; 32]>,
    /// Per dimension: the Owen scramble seed (Sobol) or the permutation key (Latin).
    keys: Vec<u64>,
}

impl std::fmt::Debug for Sampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sampler")
            .field("method", &self.method)
            .field("count", &self.count)
            .field("dims", &self.dims)
            .field("seed", &self.seed)
            .finish_non_exhaustive()
    }
}

impl PartialEq for Sampler {
    fn eq(&self, other: &Self) -> bool {
        (self.method, self.count, self.dims, self.seed)
            == (other.method, other.count, other.dims, other.seed)
    }
}

/// Why a sampler cannot be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SampleError {
    /// More Sobol dimensions than direction numbers are kept for.
    #[error(
        "a Sobol sample has at most {MAX_SOBOL_DIMENSIONS} dimensions (sampled axes); this one has {0}"
    )]
    TooManyDimensions(usize),
    /// More Sobol points than 32-bit direction numbers give.
    #[error("a Sobol sample has at most 2^32 = {MAX_SOBOL_POINTS} points; this one asks for {0}")]
    TooManyPoints(u64),
    /// No points.
    #[error("the sample needs at least one point")]
    Empty,
}

impl Sampler {
    /// A sampler of `count` points in `dims` dimensions.
    ///
    /// # Errors
    ///
    /// No points, or a Sobol sample over its limits.
    pub fn new(method: Method, count: u64, dims: usize, seed: u64) -> Result<Sampler, SampleError> {
        if count == 0 {
            return Err(SampleError::Empty);
        }
        let mut directions = Vec::new();
        if method == Method::Sobol {
            if dims > MAX_SOBOL_DIMENSIONS {
                return Err(SampleError::TooManyDimensions(dims));
            }
            if count > MAX_SOBOL_POINTS {
                return Err(SampleError::TooManyPoints(count));
            }
            directions = sobol_directions(dims);
        }
        let keys = (0..dims as u64)
            .map(|d| mix(seed ^ mix(d.wrapping_add(0x9e37_79b9_7f4a_7c15))))
            .collect();
        Ok(Sampler {
            method,
            count,
            dims,
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
            directions,
            keys,
        })
    }

    /// The method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// The number of points.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The number of dimensions.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Point `index` (`index < count`), one coordinate per dimension into `out` (`dims` long).
    pub fn point(&self, index: u64, out: &mut [f64]) {
        debug_assert_eq!(out.len(), self.dims);
        match self.method {
            Method::Random => self.uniforms(index, out),
            Method::Sobol => {
                for (d, u) in out.iter_mut().enumerate() {
                    let x = sobol_point(&self.directions[d], index as u32);
                    let scrambled = sobol_burley::parts::owen_scramble_rev(
                        x.reverse_bits(),
                        self.keys[d] as u32,
                    )
                    .reverse_bits();
                    *u = (f64::from(scrambled) + 0.5) / MAX_SOBOL_POINTS as f64;
                }
            }
            Method::Latin => {
                self.uniforms(index, out);
                for (d, u) in out.iter_mut().enumerate() {
                    let stratum = permute(index, self.count, self.keys[d]);
                    // The jitter stays inside its stratum: (k + u)/n < (k + 1)/n for u < 1.
                    let x = (stratum as f64 + *u) / self.count as f64;
                    let top = (stratum + 1) as f64 / self.count as f64;
                    *u = if x < top { x } else { top.next_down() };
                }
            }
        }
    }

    /// The unscrambled Sobol point `index` in dimension `d`, as 32 bits (the `sobol` crate's
    /// `u32` sequence).
    pub fn sobol_bits(&self, index: u32, d: usize) -> u32 {
        sobol_point(&self.directions[d], index)
    }

    /// `dims` independent uniforms in [0, 1) from point `index`'s own ChaCha8 stream.
    fn uniforms(&self, index: u64, out: &mut [f64]) {
        let mut rng = self.rng.clone();
        rng.set_stream(index);
        rng.set_word_pos(0);
        for u in out {
            // The top 53 bits: a double in [0, 1) on the grid 2^-53.
            *u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        }
    }
}

/// Joe and Kuo's direction numbers of the first `dims` dimensions, 32 bits deep, from the `sobol`
/// crate.
fn sobol_directions(dims: usize) -> Vec<[u32; 32]> {
    let params = sobol::params::JoeKuoD6::minimal();
    sobol::Sobol::<u32>::init_direction_vals::<u32>(dims, 32, &params)
        .into_iter()
        .map(|v| {
            let mut a = [0u32; 32];
            a.copy_from_slice(&v);
            a
        })
        .collect()
}

/// The Sobol point `index` of one dimension: the XOR of the direction numbers of the set bits of
/// the Gray code of `index` (the order of the `sobol` crate's iterator).
#[inline]
fn sobol_point(directions: &[u32; 32], index: u32) -> u32 {
    let mut gray = index ^ (index >> 1);
    let mut x = 0;
    while gray != 0 {
        x ^= directions[gray.trailing_zeros() as usize];
        gray &= gray - 1;
    }
    x
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The image of `i` under a random permutation of `0..n` chosen by `key`: an invertible hash on the
/// `bits` low bits (xorshifts, odd multiplications and additions modulo 2^bits, each a bijection),
/// applied again while the value is `n` or more (cycle walking: a bijection of `0..n`, since every
/// cycle of the hash through values ≥ n returns below n).
fn permute(i: u64, n: u64, key: u64) -> u64 {
    if n <= 1 {
        return 0;
    }
    let bits = 64 - (n - 1).leading_zeros();
    let mask = if bits == 64 {
        u64::MAX
    } else {
        (1u64 << bits) - 1
    };
    let half = bits.div_ceil(2).max(1);
    let mut x = i;
    loop {
        x = x.wrapping_add(key) & mask;
        x ^= x >> half;
        x = x.wrapping_mul(mix(key) | 1) & mask;
        x ^= x >> half;
        x = x.wrapping_add(mix(key ^ 1)) & mask;
        x = x.wrapping_mul(mix(key ^ 2) | 1) & mask;
        x ^= x >> half;
        if x < n {
            return x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_bijections() {
        for n in [1u64, 2, 3, 7, 8, 9, 100, 1000, 1025] {
            for key in [0u64, 1, 2011, u64::MAX] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute(i, n, key) as usize;
                    assert!(!seen[j], "n {n} key {key}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    #[test]
    fn unscrambled_points_are_the_sobol_crates() {
        let s = Sampler::new(Method::Sobol, 1 << 12, 8, 1).unwrap();
        let reference = sobol::Sobol::<u32>::new(8, &sobol::params::JoeKuoD6::minimal());
        for (i, p) in reference.take(1 << 12).enumerate() {
            for (d, &x) in p.iter().enumerate() {
                assert_eq!(s.sobol_bits(i as u32, d), x, "point {i} dimension {d}");
            }
        }
    }
}
