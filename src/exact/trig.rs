//! Rational enclosures of sin λ and cos λ, and the evaluation of A(s) + c·B(s) at them with a bound
//! on what the approximation can change.

use std::cell::RefCell;

use num_bigint::BigInt;
use num_integer::Integer;
use num_traits::{One, Signed, Zero};

use super::{Q, rational};

thread_local! {
    /// The last enclosures: (angle bits, precision) → (s̃, c̃).
    static CACHE: RefCell<Vec<(u64, u32, Q, Q)>> = const { RefCell::new(Vec::new()) };
}

/// 2^k as a rational.
fn pow2(k: i64) -> Q {
    let p = BigInt::one() << k.unsigned_abs();
    if k >= 0 {
        Q::from_integer(p)
    } else {
        Q::new(BigInt::one(), p)
    }
}

/// `x` rounded to the nearest multiple of 2⁻ᵠ.
fn round_dyadic(x: &Q, q: u32) -> Q {
    let scale = BigInt::one() << q;
    let n: BigInt = x.numer() * &scale * 2 + x.denom();
    let d: BigInt = x.denom() * 2;
    Q::new(n.div_floor(&d), scale)
}

/// sin λ and cos λ to within 2^−(bits+1) each, as dyadic rationals: the Taylor polynomials up to
/// the first term below 2^−(bits+3) (Lagrange: the remainder of sin and cos after degree n − 1 is at
/// most |λ|ⁿ/n!), rounded to 2^−(bits+3).
fn sin_cos(angle: f64, bits: u32) -> (Q, Q) {
    let key = angle.to_bits();
    if let Some(hit) = CACHE.with(|c| {
        c.borrow()
            .iter()
            .find(|e| e.0 == key && e.1 == bits)
            .map(|e| (e.2.clone(), e.3.clone()))
    }) {
        return hit;
    }
    let x = rational(angle);
    let small = pow2(-(i64::from(bits) + 3));
    let (mut s, mut c) = (Q::zero(), Q::zero());
    let mut term = Q::one(); // xⁿ/n!
    let mut n: u32 = 0;
    while term.abs() > small {
        match n % 4 {
            0 => c += &term,
            1 => s += &term,
            2 => c -= &term,
            _ => s -= &term,
        }
        n += 1;
        term = term * &x / Q::from_integer(BigInt::from(n));
    }
    let out = (round_dyadic(&s, bits + 3), round_dyadic(&c, bits + 3));
    CACHE.with(|cache| {
        let mut cache = cache.borrow_mut();
        if cache.len() >= 16 {
            cache.remove(0);
        }
        cache.push((key, bits, out.0.clone(), out.1.clone()));
    });
    out
}

/// A(s) + c·B(s) at rational approximations of s = sin λ, c = cos λ (within ε = 2^−(bits+1)), and
/// a bound on its distance from the exact value: with |s|, |c| ≤ 1, |sᵏ − s̃ᵏ| ≤ k (1 + ε)ᵏ⁻¹ ε, so
/// the distance is at most 4 ε (Σ k |aₖ| + Σ (1 + k) |bₖ|).
pub(super) fn enclose(a: &[Q], b: &[Q], angle: f64, bits: u32) -> (Q, Q) {
    let (s, c) = sin_cos(angle, bits);
    let horner = |p: &[Q]| p.iter().rev().fold(Q::zero(), |acc, k| acc * &s + k);
    let value = horner(a) + c * horner(b);
    let mut size = Q::zero();
    for (k, x) in a.iter().enumerate() {
        size += x.abs() * Q::from_integer(BigInt::from(k));
    }
    for (k, x) in b.iter().enumerate() {
        size += x.abs() * Q::from_integer(BigInt::from(k + 1));
    }
    (value, size * pow2(1 - i64::from(bits)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_traits::ToPrimitive;

    #[test]
    fn enclosures_agree_with_libm_and_tighten() {
        for angle in [
            1e-300,
            1e-8,
            0.015028279463494217,
            -0.3490658503988659,
            1.0,
            -3.0,
        ] {
            let (s, c) = sin_cos(angle, 96);
            let (sf, cf) = angle.sin_cos();
            // Within 2^−97 (absolute), libm within 2 ulps.
            let near = |x: &Q, f: f64| {
                (x.to_f64().unwrap() - f).abs() <= 1e-29 + 4.0 * f64::EPSILON * f.abs()
            };
            assert!(near(&s, sf) && near(&c, cf), "{angle}");
            // s² + c² = 1 to the precision asked.
            let (s2, c2) = sin_cos(angle, 400);
            let one = &s2 * &s2 + &c2 * &c2 - Q::one();
            assert!(one.abs() < pow2(-395), "{angle}");
            // The coarser enclosure is within its 2^−97 of the finer.
            assert!((s - s2).abs() < pow2(-96) && (c - c2).abs() < pow2(-96));
        }
    }
}
