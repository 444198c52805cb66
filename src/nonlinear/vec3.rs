//! Three-vectors and 3×3 matrices over any [`Smooth`] number, the few operations rigid-body
//! kinematics needs (nalgebra's generic matrices ask for its own scalar traits, which a
//! [`crate::dual::Dual`] nested in a [`crate::dual::Tangent`] does not implement). Nothing allocates.

use crate::dual::Smooth;
use std::ops::{Add, Mul, Neg, Sub};

/// A vector of three components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<T>(pub [T; 3]);

impl<T: Smooth> V3<T> {
    /// The vector (x, y, z).
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3([x, y, z])
    }

    /// A constant vector.
    #[inline(always)]
    pub fn cst(a: [f64; 3]) -> Self {
        V3([T::cst(a[0]), T::cst(a[1]), T::cst(a[2])])
    }

    /// The zero vector.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::cst([0.0; 3])
    }

    /// The dot product.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        a * x + b * y + c * z
    }

    /// The cross product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        V3([b * z - c * y, c * x - a * z, a * y - b * x])
    }

    /// The product with a number.
    #[inline(always)]
    pub fn scale(self, k: T) -> Self {
        let [a, b, c] = self.0;
        V3([a * k, b * k, c * k])
    }

    /// The components' values.
    pub fn re(self) -> [f64; 3] {
        self.0.map(|x| x.re())
    }
}

impl<T: Smooth> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        V3([a + x, b + y, c + z])
    }
}

impl<T: Smooth> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let [a, b, c] = self.0;
        let [x, y, z] = o.0;
        V3([a - x, b - y, c - z])
    }
}

impl<T: Smooth> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        let [a, b, c] = self.0;
        V3([-a, -b, -c])
    }
}

impl<T: Smooth> Mul<f64> for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: f64) -> Self {
        let [a, b, c] = self.0;
        V3([a * k, b * k, c * k])
    }
}

/// A 3×3 matrix, row by row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct M3<T>(pub [[T; 3]; 3]);

impl<T: Smooth> M3<T> {
    /// A constant matrix.
    pub fn cst(a: [[f64; 3]; 3]) -> Self {
        M3(a.map(|r| r.map(T::cst)))
    }

    /// Column `j`.
    #[inline(always)]
    pub fn col(&self, j: usize) -> V3<T> {
        V3([self.0[0][j], self.0[1][j], self.0[2][j]])
    }

    /// The matrix times a vector.
    #[inline(always)]
    pub fn apply(&self, v: V3<T>) -> V3<T> {
        let [r0, r1, r2] = self.0;
        V3([V3(r0).dot(v), V3(r1).dot(v), V3(r2).dot(v)])
    }

    /// The matrix times a constant vector.
    #[inline(always)]
    pub fn apply_cst(&self, v: [f64; 3]) -> V3<T> {
        let row = |[a, b, c]: [T; 3]| a * v[0] + b * v[1] + c * v[2];
        let [r0, r1, r2] = self.0;
        V3([row(r0), row(r1), row(r2)])
    }

    /// The product `self · o`.
    pub fn mul(&self, o: &Self) -> Self {
        let (c0, c1, c2) = (o.col(0), o.col(1), o.col(2));
        let row = |r: [T; 3]| [V3(r).dot(c0), V3(r).dot(c1), V3(r).dot(c2)];
        let [r0, r1, r2] = self.0;
        M3([row(r0), row(r1), row(r2)])
    }

    /// `self · a · selfᵀ` for a constant symmetric `a`: an inertia tensor of body axes `self`
    /// expressed in the axes `self` maps into.
    pub fn congruence(&self, a: &[[f64; 3]; 3]) -> Self {
        let ra = M3(self
            .0
            .map(|r| [0, 1, 2].map(|j| r[0] * a[0][j] + r[1] * a[1][j] + r[2] * a[2][j])));
        M3(ra.0.map(|r| self.0.map(|s| V3(r).dot(V3(s)))))
    }

    /// The rotation by `angle` about the constant unit `axis` (Rodrigues).
    pub fn rotation(axis: [f64; 3], (s, c): (T, T)) -> Self {
        let k = T::cst(1.0) - c;
        let [x, y, z] = axis;
        M3([
            [c + k * (x * x), k * (x * y) - s * z, k * (x * z) + s * y],
            [k * (x * y) + s * z, c + k * (y * y), k * (y * z) - s * x],
            [k * (x * z) - s * y, k * (y * z) + s * x, c + k * (z * z)],
        ])
    }
}

/// The solution of the 3×3 system `a x = b` by the adjugate (Cramer's rule), and the determinant.
pub fn solve3<T: Smooth>(a: &[[T; 3]; 3], b: [T; 3]) -> ([T; 3], T) {
    let r = a.map(V3);
    let c0 = r[1].cross(r[2]);
    let c1 = r[2].cross(r[0]);
    let c2 = r[0].cross(r[1]);
    let det = r[0].dot(c0);
    // The inverse's columns are the cofactor rows c0, c1, c2 over det: x = (c0 b0 + c1 b1 + c2 b2)/det.
    let x = c0.scale(b[0]) + c1.scale(b[1]) + c2.scale(b[2]);
    (x.0.map(|xi| xi / det), det)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_cross_and_solve() {
        let axis = [0.6, 0.0, 0.8];
        let r = M3::<f64>::rotation(axis, 0.3f64.sin_cos());
        // A rotation keeps its axis and is orthogonal.
        let a = r.apply_cst(axis).re();
        assert!((0..3).all(|i| (a[i] - axis[i]).abs() < 1e-15));
        let rrt = r.congruence(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        for i in 0..3 {
            for j in 0..3 {
                let e = if i == j { 1.0 } else { 0.0 };
                assert!((rrt.0[i][j] - e).abs() < 1e-15);
            }
        }
        let x = V3::<f64>::new(1.0, 0.0, 0.0).cross(V3::new(0.0, 1.0, 0.0));
        assert_eq!(x.0, [0.0, 0.0, 1.0]);
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, -1.0], [0.5, -1.0, 2.0]];
        let (s, det) = solve3(&m, [1.0, 2.0, 3.0]);
        for (i, row) in m.iter().enumerate() {
            let lhs: f64 = (0..3).map(|j| row[j] * s[j]).sum();
            assert!((lhs - [1.0, 2.0, 3.0][i]).abs() < 1e-14);
        }
        assert!((det - (4.0 * 5.0 - 1.0 * 2.5 + 0.5 * (-2.5))).abs() < 1e-14);
    }
}
