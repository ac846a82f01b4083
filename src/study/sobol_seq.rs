//! The Sobol low-discrepancy sequence in base 2, with an optional seeded scramble.
//!
//! Sources:
//! - I. M. Sobol', "On the distribution of points in a cube and the approximate evaluation of
//!   integrals", USSR Comput. Math. Math. Phys. 7(4):86-112, 1967: the construction.
//! - S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better two-dimensional
//!   projections", SIAM J. Sci. Comput. 30(5):2635-2654, 2008: the direction numbers
//!   (`new-joe-kuo-6.21201`, first [`MAX_DIMENSIONS`] dimensions, in [`super::joe_kuo`], BSD-style
//!   licence named there) and the recurrence below (their Eq. (1) and the notes of their
//!   generator).
//! - A. Antonov and V. Saleev, USSR Comput. Math. Math. Phys. 19:252-256, 1979: the Gray-code
//!   order, in which point `i` is the XOR of the direction numbers selected by the bits of
//!   `gray(i) = i ^ (i >> 1)`. This is the order of Joe & Kuo's generator and of SciPy's
//!   `qmc.Sobol`; point 0 is the origin.
//! - J. Matousek, "On the L2-discrepancy for anchored boxes", J. Complexity 14:527-556, 1998:
//!   the scramble, a random **linear matrix scramble followed by a digital shift** (LMS + shift;
//!   the same kind SciPy applies). It is not Owen's nested uniform scramble: it randomises the
//!   digits by a random invertible lower-triangular matrix over GF(2) per dimension, then XORs a
//!   random shift. Both keep the net structure (each dimension's first `2^k` points, and every
//!   aligned block of `2^k`, still fall one per interval `[j/2^k, (j+1)/2^k)`), and make every
//!   point uniform on [0,1)^d.
//!
//! Symbols (Joe & Kuo 2008, section 2):
//!
//! | paper | Rust | meaning |
//! |---|---|---|
//! | s_j | `s` | degree of dimension j's primitive polynomial |
//! | a_{j,k} | bits of `a` | its inner coefficients |
//! | m_{j,k} | `m[k-1]` | initial direction integers (odd, < 2^k) |
//! | v_{j,k} = m_{j,k} / 2^k | `directions[j][k-1] / 2^32` | direction numbers, [`BITS`] bits |
//!
//! Recurrence for `k > s` (Joe & Kuo 2008, Eq. (1), with `v` as [`BITS`]-bit integers):
//! `v_k = a_1 v_{k-1} ^ a_2 v_{k-2} ^ ... ^ a_{s-1} v_{k-s+1} ^ v_{k-s} ^ (v_{k-s} >> s)`.
//! Dimension 1 is van der Corput's: `v_k = 2^(32-k)`.
//!
//! Limits: at most [`MAX_DIMENSIONS`] dimensions and `2^32` points (indices `0 ..= u32::MAX`);
//! coordinates carry [`BITS`] = 32 binary digits. Beyond either a typed [`SobolError`].

use super::joe_kuo::DIRECTIONS;
use rand_chacha::ChaCha8Rng;
use rand_core::{Rng, SeedableRng};

/// Dimensions available: dimension 1 plus the 63 of [`super::joe_kuo`] (enough for Saltelli
/// designs of 32 parameters, which use `2 d` columns).
pub const MAX_DIMENSIONS: usize = DIRECTIONS.len() + 1;
/// Binary digits per coordinate.
pub const BITS: u32 = 32;
/// Stream of the scramble's generator (`ChaCha8Rng::seed_from_u64(seed)` + this stream), apart
/// from the per-subject streams of [`super::sampling`], which start at 0.
const SCRAMBLE_STREAM: u64 = u64::MAX;

/// How the sequence is randomised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scramble {
    /// The published sequence, point 0 at the origin.
    None,
    /// Matousek's random linear matrix scramble + digital shift, drawn from ChaCha8 with this
    /// seed: the same seed gives the same points on every machine.
    LinearMatrixShift { seed: u64 },
}

/// Why a sequence or a point could not be made.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SobolError {
    /// Zero dimensions, or more than the table holds.
    #[error("a Sobol sequence of {requested} dimensions was asked for: 1 to {MAX_DIMENSIONS} are available (Joe & Kuo new-joe-kuo-6.21201, first {MAX_DIMENSIONS})")]
    Dimensions { requested: usize },
    /// A point index at or past `2^32`.
    #[error("Sobol point {index} is past the sequence's 2^32 points (32-bit direction numbers)")]
    IndexTooLarge { index: u64 },
    /// The output slice does not have one entry per dimension.
    #[error("a Sobol point of {dimensions} dimensions was written into {len} values")]
    Length { dimensions: usize, len: usize },
}

/// A (possibly scrambled) Sobol sequence: per dimension its [`BITS`] direction numbers and its
/// digital shift, built once; points are then made in O(d 32) each, in any order.
#[derive(Debug, Clone)]
pub struct SobolSequence {
    /// `directions[j][k]`: direction number `v_{j,k+1}` (scrambled if asked), 32-bit.
    directions: Vec<[u32; BITS as usize]>,
    /// Digital shift per dimension (0 when unscrambled).
    shift: Vec<u32>,
}

impl SobolSequence {
    /// The first `dimensions` dimensions, scrambled or not.
    pub fn new(dimensions: usize, scramble: Scramble) -> Result<SobolSequence, SobolError> {
        if dimensions == 0 || dimensions > MAX_DIMENSIONS {
            return Err(SobolError::Dimensions {
                requested: dimensions,
            });
        }
        let mut directions: Vec<[u32; BITS as usize]> =
            (0..dimensions).map(direction_numbers).collect();
        let mut shift = vec![0u32; dimensions];
        if let Scramble::LinearMatrixShift { seed } = scramble {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(SCRAMBLE_STREAM);
            for (v, shift) in directions.iter_mut().zip(shift.iter_mut()) {
                let rows = lower_triangular(&mut rng);
                for vk in v.iter_mut() {
                    *vk = apply(&rows, *vk);
                }
                *shift = rng.next_u32();
            }
        }
        Ok(SobolSequence { directions, shift })
    }

    /// The number of dimensions.
    pub fn dimensions(&self) -> usize {
        self.directions.len()
    }

    /// Point `index` as 32-bit integers (coordinate = value / 2^32).
    pub fn point_bits(&self, index: u64, out: &mut [u32]) -> Result<(), SobolError> {
        let Ok(index) = u32::try_from(index) else {
            return Err(SobolError::IndexTooLarge { index });
        };
        if out.len() != self.dimensions() {
            return Err(SobolError::Length {
                dimensions: self.dimensions(),
                len: out.len(),
            });
        }
        let gray = index ^ (index >> 1);
        for ((x, v), shift) in out.iter_mut().zip(&self.directions).zip(&self.shift) {
            let mut acc = *shift;
            let mut bits = gray;
            let mut k = 0;
            while bits != 0 {
                if bits & 1 == 1 {
                    acc ^= v[k];
                }
                bits >>= 1;
                k += 1;
            }
            *x = acc;
        }
        Ok(())
    }

    /// Point `index` in [0, 1)^d: `x = b / 2^32` exactly, so the unscrambled values are the
    /// published ones (point 0 is the origin).
    pub fn point(&self, index: u64, out: &mut [f64]) -> Result<(), SobolError> {
        self.fill(index, out, 0.0)
    }

    /// Point `index` in the open cube (0, 1)^d: the centre of its 2^-32 cell,
    /// `x = (b + 1/2) / 2^32`. Use this one before an inverse CDF, which is infinite at 0; it
    /// keeps every interval `[j/2^k, (j+1)/2^k)` (k <= 32) the point falls in.
    pub fn point_open(&self, index: u64, out: &mut [f64]) -> Result<(), SobolError> {
        self.fill(index, out, 0.5)
    }

    fn fill(&self, index: u64, out: &mut [f64], offset: f64) -> Result<(), SobolError> {
        let mut buffer = [0u32; MAX_DIMENSIONS];
        let bits = &mut buffer[..self.dimensions()];
        if out.len() != bits.len() {
            return Err(SobolError::Length {
                dimensions: bits.len(),
                len: out.len(),
            });
        }
        self.point_bits(index, bits)?;
        let scale = 1.0 / 4_294_967_296.0; // 2^-32, exact
        for (x, b) in out.iter_mut().zip(bits.iter()) {
            *x = (f64::from(*b) + offset) * scale;
        }
        Ok(())
    }
}

/// The 32 direction numbers of dimension `j` (0-based), unscrambled (module docs).
fn direction_numbers(j: usize) -> [u32; BITS as usize] {
    let mut v = [0u32; BITS as usize];
    if j == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (BITS as usize - 1 - k);
        }
        return v;
    }
    let (s, a, m) = DIRECTIONS[j - 1];
    let s = s as usize;
    for k in 0..s.min(BITS as usize) {
        v[k] = m[k] << (BITS as usize - 1 - k);
    }
    for k in s..BITS as usize {
        let mut vk = v[k - s] ^ (v[k - s] >> s);
        for i in 1..s {
            if (a >> (s - 1 - i)) & 1 == 1 {
                vk ^= v[k - i];
            }
        }
        v[k] = vk;
    }
    v
}

/// A random lower-triangular 32x32 matrix over GF(2) with a unit diagonal (Matousek 1998), as
/// row masks: row `r` (digit `r`, 0 = most significant, bit `31 - r`) depends on digits `0..=r`.
fn lower_triangular(rng: &mut ChaCha8Rng) -> [u32; BITS as usize] {
    let mut rows = [0u32; BITS as usize];
    for (r, row) in rows.iter_mut().enumerate() {
        let diagonal = 1u32 << (BITS as usize - 1 - r);
        // Digits more significant than r: bits 31 - r + 1 ..= 31.
        let above = if r == 0 {
            0
        } else {
            !0u32 << (BITS as usize - r)
        };
        *row = diagonal | (rng.next_u32() & above);
    }
    rows
}

/// `L v` over GF(2): digit `r` of the result is the parity of `row_r & v`.
fn apply(rows: &[u32; BITS as usize], v: u32) -> u32 {
    rows.iter().enumerate().fold(0, |acc, (r, row)| {
        acc | (((row & v).count_ones() & 1) << (BITS as usize - 1 - r))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points 1000 and 12345 of the unscrambled sequence in all 64 dimensions, times 2^32:
    /// SciPy 1.17 `qmc.Sobol(d=64, scramble=False, bits=32)`, which reads the same
    /// new-joe-kuo-6.21201 file in the same Gray-code order.
    const POINT_1000: [u32; 64] = [
        943718400, 415236096, 2227175424, 2906652672, 1203765248, 3896508416, 197132288,
        3862953984, 2151677952, 297795584, 364904448, 1094713344, 692060160, 1648361472, 616562688,
        1589641216, 3091202048, 1480589312, 4257218560, 3116367872, 2243952640, 2361393152,
        4081057792, 2319450112, 2503999488, 3896508416, 171966464, 4206886912, 255852544,
        1463812096, 633339904, 624951296, 1270874112, 2545942528, 3443523584, 3309305856,
        3644850176, 3569352704, 1321205760, 2059403264, 3921674240, 1094713344, 4123000832,
        3015704576, 3611295744, 398458880, 3745513472, 3946840064, 4290772992, 2059403264,
        1514143744, 2218786816, 3233808384, 1883242496, 541065216, 3829399552, 1950351360,
        339738624, 3795845120, 2453667840, 1916796928, 2587885568, 1111490560, 1916796928,
    ];
    const POINT_12345: [u32; 64] = [
        2752774144, 3493593088, 688652288, 2262564864, 3816030208, 252968960, 546570240, 486801408,
        3443785728, 1845231616, 319029248, 2571894784, 3998482432, 4045144064, 148111360,
        2752249856, 268697600, 218890240, 1371799552, 1475084288, 855900160, 348913664, 2607022080,
        3705405440, 1895563264, 1270087680, 1572077568, 2070151168, 376700928, 1737228288,
        1232338944, 2843475968, 2158755840, 2840330240, 817102848, 3910926336, 11272192,
        1384382464, 4122738688, 4072407040, 925630464, 3438018560, 3273392128, 2458648576,
        1240727552, 2049179648, 4217110528, 1029963776, 2848194560, 2632187904, 3313238016,
        1947467776, 38010880, 2644770816, 3720085504, 2366898176, 1916010496, 4177264640,
        1985216512, 4164681728, 464257024, 2695626752, 4165730304, 1999896576,
    ];

    #[test]
    fn the_first_points_are_the_published_ones() {
        let s = SobolSequence::new(6, Scramble::None).unwrap();
        let expected = [
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [0.5, 0.5, 0.5, 0.5, 0.5, 0.5],
            [0.75, 0.25, 0.25, 0.25, 0.75, 0.75],
            [0.25, 0.75, 0.75, 0.75, 0.25, 0.25],
            [0.375, 0.375, 0.625, 0.875, 0.375, 0.125],
            [0.875, 0.875, 0.125, 0.375, 0.875, 0.625],
            [0.625, 0.125, 0.875, 0.625, 0.625, 0.875],
            [0.125, 0.625, 0.375, 0.125, 0.125, 0.375],
        ];
        let mut x = [0.0; 6];
        for (i, want) in expected.iter().enumerate() {
            s.point(i as u64, &mut x).unwrap();
            assert_eq!(&x, want, "point {i}");
        }
    }

    #[test]
    fn far_points_in_all_64_dimensions_match_scipy() {
        let s = SobolSequence::new(MAX_DIMENSIONS, Scramble::None).unwrap();
        let mut b = [0u32; 64];
        s.point_bits(1000, &mut b).unwrap();
        assert_eq!(b, POINT_1000);
        s.point_bits(12345, &mut b).unwrap();
        assert_eq!(b, POINT_12345);
    }

    /// Each dimension's first 2^k points fall one in each of the 2^k intervals
    /// [j/2^k, (j+1)/2^k), and so does every aligned block of 2^k points (the (t,m,s)-net
    /// property in one dimension), scrambled or not.
    #[test]
    fn every_dimension_stratifies_scrambled_or_not() {
        for scramble in [Scramble::None, Scramble::LinearMatrixShift { seed: 42 }] {
            let s = SobolSequence::new(MAX_DIMENSIONS, scramble).unwrap();
            let mut b = [0u32; 64];
            for k in [1u32, 4, 10] {
                let n = 1u64 << k;
                for block in [0u64, 3] {
                    let mut seen = vec![vec![false; n as usize]; 64];
                    for i in block * n..(block + 1) * n {
                        s.point_bits(i, &mut b).unwrap();
                        for (j, x) in b.iter().enumerate() {
                            let bin = (x >> (BITS - k)) as usize;
                            assert!(!seen[j][bin], "{scramble:?} k={k} dim {j} bin {bin} twice");
                            seen[j][bin] = true;
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn scrambled_points_are_in_the_unit_cube_differ_by_seed_and_repeat_by_seed() {
        let a = SobolSequence::new(8, Scramble::LinearMatrixShift { seed: 1 }).unwrap();
        let a2 = SobolSequence::new(8, Scramble::LinearMatrixShift { seed: 1 }).unwrap();
        let b = SobolSequence::new(8, Scramble::LinearMatrixShift { seed: 2 }).unwrap();
        let (mut x, mut y, mut z) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        let mut mean = [0.0; 8];
        let n = 4096;
        for i in 0..n {
            a.point(i, &mut x).unwrap();
            a2.point(i, &mut y).unwrap();
            b.point(i, &mut z).unwrap();
            assert_eq!(x, y);
            assert_ne!(x, z);
            for (m, v) in mean.iter_mut().zip(x) {
                assert!((0.0..1.0).contains(&v), "{v}");
                *m += v / n as f64;
            }
            a.point_open(i, &mut y).unwrap();
            for v in y {
                assert!(v > 0.0 && v < 1.0, "{v}");
            }
        }
        // The origin moved, and a balanced block has mean 1/2 up to its 2^-12 grid.
        a.point(0, &mut x).unwrap();
        assert!(x.iter().any(|&v| v != 0.0));
        for m in mean {
            assert!((m - 0.5).abs() < 2.5e-4, "{m}");
        }
    }

    #[test]
    fn bad_requests_are_typed_errors() {
        assert_eq!(
            SobolSequence::new(0, Scramble::None).unwrap_err(),
            SobolError::Dimensions { requested: 0 }
        );
        assert_eq!(
            SobolSequence::new(65, Scramble::None).unwrap_err(),
            SobolError::Dimensions { requested: 65 }
        );
        let s = SobolSequence::new(2, Scramble::None).unwrap();
        let mut x = [0.0; 2];
        assert!(s.point(u64::from(u32::MAX), &mut x).is_ok());
        assert_eq!(
            s.point(1 << 32, &mut x),
            Err(SobolError::IndexTooLarge { index: 1 << 32 })
        );
        assert_eq!(
            s.point(0, &mut [0.0; 3]),
            Err(SobolError::Length {
                dimensions: 2,
                len: 3
            })
        );
    }
}
