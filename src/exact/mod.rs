//! Exact arithmetic on the `f64` inputs of the model's formulas: the second stage of every
//! certified sign, used where the rounding bound of [`crate::ball::Ball`] does not decide it.
//!
//! The formulas of the model (`linear::appendix_a` and the characteristic polynomial) are
//! polynomials in the benchmark parameters, sin λ and cos λ, with divisions only by quantities free
//! of λ (w, the front assembly's mass, the wheel radii). So every quantity they compute is exactly
//! `A(s) + c·B(s)` with s = sin λ, c = cos λ and A, B polynomials in s with rational coefficients
//! (c² is replaced by 1 − s² as it appears): a [`Trig`]. Every `f64` is a rational, so this is exact.
//!
//! Whether such a number is zero is decidable: for λ = 0 the number is a rational (sin 0 = 0 and
//! cos 0 = 1 are substituted); for λ ≠ 0 (a nonzero rational) sin λ is transcendental
//! (Lindemann–Weierstrass), and then A(sin λ) + cos λ·B(sin λ) = 0 only where A and B are the zero
//! polynomial. A nonzero number's sign is found by evaluating it exactly at rational
//! approximations of sin λ and cos λ (Taylor series with Lagrange's remainder, [`trig`]) and a
//! bound on what the approximation can change, the precision doubled until the bound decides.
//!
//! [`Exact`] is a `Copy` handle into a per-thread arena so that it implements [`Real`] and runs
//! the same formulas as `f64`, [`crate::dual::Dual`] and [`crate::ball::Ball`]; a computation runs
//! inside [`scope`], which frees the arena after it, and takes its results out as owned [`Value`]s.

mod trig;

use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::ops::{Add, Div, Mul, Neg, Sub};

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

use crate::dual::Real;

/// A rational number.
pub type Q = BigRational;

/// A number A(s) + c·B(s), s = sin λ and c = cos λ of the one angle of its computation, A and B
/// with rational coefficients in ascending order, no trailing zeros (the zero number has both empty).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trig {
    a: Vec<Q>,
    b: Vec<Q>,
}

fn trim(p: &mut Vec<Q>) {
    while p.last().is_some_and(Zero::is_zero) {
        p.pop();
    }
}

fn poly_add(x: &[Q], y: &[Q], sign: bool) -> Vec<Q> {
    let n = x.len().max(y.len());
    let mut out: Vec<Q> = (0..n)
        .map(|k| {
            let a = x.get(k).cloned().unwrap_or_else(Q::zero);
            match y.get(k) {
                Some(b) if sign => a + b,
                Some(b) => a - b,
                None => a,
            }
        })
        .collect();
    trim(&mut out);
    out
}

fn poly_mul(x: &[Q], y: &[Q]) -> Vec<Q> {
    if x.is_empty() || y.is_empty() {
        return Vec::new();
    }
    let mut out = vec![Q::zero(); x.len() + y.len() - 1];
    for (i, a) in x.iter().enumerate() {
        if a.is_zero() {
            continue;
        }
        for (j, b) in y.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    trim(&mut out);
    out
}

fn poly_scale(x: &[Q], k: &Q) -> Vec<Q> {
    if k.is_zero() {
        return Vec::new();
    }
    x.iter().map(|a| a * k).collect()
}

impl Trig {
    /// The rational `x`.
    pub fn constant(x: Q) -> Trig {
        let mut a = vec![x];
        trim(&mut a);
        Trig { a, b: Vec::new() }
    }

    /// Whether it is the zero number (see the module comment: decidable).
    pub fn is_zero(&self) -> bool {
        self.a.is_empty() && self.b.is_empty()
    }

    /// The rational it is, where it does not depend on λ.
    pub fn as_constant(&self) -> Option<Q> {
        match (self.a.len(), self.b.is_empty()) {
            (0, true) => Some(Q::zero()),
            (1, true) => Some(self.a[0].clone()),
            _ => None,
        }
    }

    fn add(&self, o: &Trig, sign: bool) -> Trig {
        Trig {
            a: poly_add(&self.a, &o.a, sign),
            b: poly_add(&self.b, &o.b, sign),
        }
    }

    fn mul(&self, o: &Trig) -> Trig {
        // (A1 + c B1)(A2 + c B2) = A1 A2 + (1 − s²) B1 B2 + c (A1 B2 + A2 B1).
        let bb = poly_mul(&self.b, &o.b);
        let one_minus_s2 = [Q::one(), Q::zero(), -Q::one()];
        let a = poly_add(
            &poly_mul(&self.a, &o.a),
            &poly_mul(&bb, &one_minus_s2),
            true,
        );
        let b = poly_add(&poly_mul(&self.a, &o.b), &poly_mul(&o.a, &self.b), true);
        Trig { a, b }
    }

    fn scale(&self, k: &Q) -> Trig {
        Trig {
            a: poly_scale(&self.a, k),
            b: poly_scale(&self.b, k),
        }
    }

    fn neg(&self) -> Trig {
        self.scale(&-Q::one())
    }
}

thread_local! {
    static ARENA: RefCell<Vec<Trig>> = const { RefCell::new(Vec::new()) };
    /// The angle of the computation in scope (set by the first `sin_cos`).
    static ANGLE: Cell<Option<f64>> = const { Cell::new(None) };
    /// Set by an operation the representation cannot do exactly (a division by a number that
    /// depends on λ or is zero, a second angle).
    static UNSUPPORTED: Cell<bool> = const { Cell::new(false) };
}

/// A handle to a number of the current [`scope`]'s arena: the `Copy` form [`Real`] asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exact(u32);

/// Why an exact computation could not be done.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "the formula divides by a number that depends on the steer-axis angle or is zero, or uses two angles"
)]
pub struct Unsupported;

/// Runs `f` with a fresh arena and angle, and frees both after it (nested scopes restore the outer
/// one's). `Err` where `f` did something the representation cannot do exactly.
pub fn scope<R>(f: impl FnOnce() -> R) -> Result<R, Unsupported> {
    let start = ARENA.with(|a| a.borrow().len());
    let angle = ANGLE.with(|a| a.replace(None));
    let flag = UNSUPPORTED.with(|u| u.replace(false));
    let out = f();
    let bad = UNSUPPORTED.with(|u| u.replace(flag));
    ANGLE.with(|a| a.set(angle));
    ARENA.with(|a| a.borrow_mut().truncate(start));
    if bad { Err(Unsupported) } else { Ok(out) }
}

fn push(t: Trig) -> Exact {
    ARENA.with(|a| {
        let mut a = a.borrow_mut();
        a.push(t);
        Exact((a.len() - 1) as u32)
    })
}

fn unary(x: Exact, f: impl FnOnce(&Trig) -> Trig) -> Exact {
    let t = ARENA.with(|a| f(&a.borrow()[x.0 as usize]));
    push(t)
}

fn binary(x: Exact, y: Exact, f: impl FnOnce(&Trig, &Trig) -> Trig) -> Exact {
    let t = ARENA.with(|a| {
        let a = a.borrow();
        f(&a[x.0 as usize], &a[y.0 as usize])
    });
    push(t)
}

fn unsupported() {
    UNSUPPORTED.with(|u| u.set(true));
}

/// The exact rational of a finite `f64` (0 for a non-finite one, flagged unsupported).
pub fn rational(x: f64) -> Q {
    Q::from_float(x).unwrap_or_else(|| {
        unsupported();
        Q::zero()
    })
}

impl Exact {
    /// The exact value of `x`.
    pub fn of(x: f64) -> Exact {
        push(Trig::constant(rational(x)))
    }

    /// The number, owned, to keep after the scope.
    pub fn value(self) -> Value {
        Value {
            t: ARENA.with(|a| a.borrow()[self.0 as usize].clone()),
            angle: ANGLE.with(Cell::get).unwrap_or(0.0),
        }
    }

    /// A number kept from an earlier scope of the same computation, into this one.
    pub fn import(v: &Value) -> Exact {
        if !v.t.b.is_empty() || v.t.a.len() > 1 {
            match ANGLE.with(Cell::get) {
                None => ANGLE.with(|a| a.set(Some(v.angle))),
                Some(x) if x.to_bits() == v.angle.to_bits() => {}
                Some(_) => unsupported(),
            }
        }
        push(v.t.clone())
    }
}

impl Add for Exact {
    type Output = Exact;
    fn add(self, o: Exact) -> Exact {
        binary(self, o, |x, y| x.add(y, true))
    }
}

impl Sub for Exact {
    type Output = Exact;
    fn sub(self, o: Exact) -> Exact {
        binary(self, o, |x, y| x.add(y, false))
    }
}

impl Mul for Exact {
    type Output = Exact;
    fn mul(self, o: Exact) -> Exact {
        binary(self, o, Trig::mul)
    }
}

impl Mul<f64> for Exact {
    type Output = Exact;
    fn mul(self, o: f64) -> Exact {
        let k = rational(o);
        unary(self, |x| x.scale(&k))
    }
}

impl Div for Exact {
    type Output = Exact;
    fn div(self, o: Exact) -> Exact {
        binary(self, o, |x, y| match y.as_constant() {
            Some(k) if !k.is_zero() => x.scale(&k.recip()),
            _ => {
                unsupported();
                Trig::default()
            }
        })
    }
}

impl Neg for Exact {
    type Output = Exact;
    fn neg(self) -> Exact {
        unary(self, Trig::neg)
    }
}

impl Real for Exact {
    fn cst(x: f64) -> Self {
        Exact::of(x)
    }
    /// An approximation, for the formulas' branches (which test constants: masses).
    fn re(&self) -> f64 {
        let t = ARENA.with(|a| a.borrow()[self.0 as usize].clone());
        match t.as_constant() {
            Some(q) => q.to_f64().unwrap_or(f64::NAN),
            None => self.value().to_f64(),
        }
    }
    fn sin_cos(self) -> (Self, Self) {
        let t = ARENA.with(|a| a.borrow()[self.0 as usize].clone());
        let Some(x) = t.as_constant().and_then(|q| q.to_f64()) else {
            unsupported();
            return (Exact::of(0.0), Exact::of(1.0));
        };
        if rational(x) != t.as_constant().unwrap_or_default() {
            // Not an f64: not an input angle.
            unsupported();
        }
        if x == 0.0 {
            return (Exact::of(0.0), Exact::of(1.0));
        }
        match ANGLE.with(Cell::get) {
            None => ANGLE.with(|a| a.set(Some(x))),
            Some(y) if y.to_bits() == x.to_bits() => {}
            Some(_) => unsupported(),
        }
        let s = Trig {
            a: vec![Q::zero(), Q::one()],
            b: Vec::new(),
        };
        let c = Trig {
            a: Vec::new(),
            b: vec![Q::one()],
        };
        (push(s), push(c))
    }
    fn sq(self) -> Self {
        self * self
    }
    fn sum<const K: usize>(terms: &[Self; K]) -> Self {
        terms
            .iter()
            .copied()
            .reduce(|a, b| a + b)
            .unwrap_or_else(|| Exact::of(0.0))
    }
    fn spin_over_radius(i: Self, r: Self) -> Self {
        let zero = ARENA.with(|a| a.borrow()[i.0 as usize].is_zero());
        if zero { Exact::of(0.0) } else { i / r }
    }
}

/// A number of an exact computation, owned (outside its [`scope`]), with its angle.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    t: Trig,
    angle: f64,
}

/// The finest precision (bits) the sign of a nonzero number is looked for at.
const MAX_BITS: u32 = 6144;

impl Value {
    /// Whether it is exactly zero.
    pub fn is_zero(&self) -> bool {
        self.t.is_zero()
    }

    /// Its sign: `Equal` for an exact zero. `None` only for a nonzero number within 2⁻⁶⁰⁰⁰ of its
    /// size of zero, which the precision cap does not resolve.
    pub fn sign(&self) -> Option<Ordering> {
        if self.t.is_zero() {
            return Some(Ordering::Equal);
        }
        if let Some(q) = self.t.as_constant() {
            return Some(q.cmp(&Q::zero()));
        }
        let mut bits = 96;
        while bits <= MAX_BITS {
            let (x, bound) = trig::enclose(&self.t.a, &self.t.b, self.angle, bits);
            if x.abs() > bound {
                return Some(x.cmp(&Q::zero()));
            }
            bits *= 2;
        }
        None
    }

    /// The nearest `f64`, to within an ulp (0 exactly for an exact zero).
    pub fn to_f64(&self) -> f64 {
        if let Some(q) = self.t.as_constant() {
            return q.to_f64().unwrap_or(f64::NAN);
        }
        let mut bits = 128;
        loop {
            let (x, bound) = trig::enclose(&self.t.a, &self.t.b, self.angle, bits);
            // The bound below 2⁻⁶⁴ of the value: the f64 of the approximation is within an ulp.
            let small = &bound * Q::from_integer(BigInt::one() << 64u32);
            if small < x.abs() || bits >= MAX_BITS {
                return x.to_f64().unwrap_or(f64::NAN);
            }
            bits *= 2;
        }
    }

    /// The number's A and B (coefficients of s⁰, s¹, …), for tests.
    pub fn parts(&self) -> (&[Q], &[Q]) {
        (&self.t.a, &self.t.b)
    }
}

#[cfg(test)]
mod tests;
