//! RVO2's `Vector2`: two `f32`s with exactly RVO2's arithmetic.
//!
//! The operators reproduce RVO2 operation for operation (division by a scalar is a multiplication by
//! its inverse, `normalize` divides by `abs`), so our ORCA rounds like the C++ library does.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// A 2-d vector of `f32`, as RVO2 stores positions and velocities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vector2 {
    pub x: f32,
    pub y: f32,
}

impl Vector2 {
    pub const ZERO: Self = Self { x: 0.0, y: 0.0 };

    pub const fn new(x: f32, y: f32) -> Self {
        Self { x, y }
    }

    /// Rounds an `f64` pair to `f32`, as RVO2's Python binding does on entry.
    pub fn from_f64(x: f64, y: f64) -> Self {
        Self::new(x as f32, y as f32)
    }

    /// The dot product (RVO2's `operator*` between vectors).
    #[inline]
    pub fn dot(self, other: Self) -> f32 {
        self.x * other.x + self.y * other.y
    }

    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

/// RVO2's `absSq`.
#[inline]
pub fn abs_sq(v: Vector2) -> f32 {
    v.dot(v)
}

/// RVO2's `abs`.
#[inline]
pub fn abs(v: Vector2) -> f32 {
    abs_sq(v).sqrt()
}

/// RVO2's `det`: the 2-d cross product.
#[inline]
pub fn det(a: Vector2, b: Vector2) -> f32 {
    a.x * b.y - a.y * b.x
}

/// RVO2's `normalize` (`v / abs(v)`, so a multiplication by the inverse length).
#[inline]
pub fn normalize(v: Vector2) -> Vector2 {
    v / abs(v)
}

/// RVO2's `leftOf`: positive when `c` lies left of the line a -> b.
#[inline]
pub fn left_of(a: Vector2, b: Vector2, c: Vector2) -> f32 {
    det(a - c, b - a)
}

/// RVO2's `sqr`.
#[inline]
pub fn sqr(a: f32) -> f32 {
    a * a
}

/// RVO2's `distSqPointLineSegment`: squared distance from `c` to the segment a-b.
#[inline]
pub fn dist_sq_point_line_segment(a: Vector2, b: Vector2, c: Vector2) -> f32 {
    let r = (c - a).dot(b - a) / abs_sq(b - a);
    if r < 0.0 {
        abs_sq(c - a)
    } else if r > 1.0 {
        abs_sq(c - b)
    } else {
        abs_sq(c - (a + r * (b - a)))
    }
}

impl Add for Vector2 {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y)
    }
}

impl AddAssign for Vector2 {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vector2 {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y)
    }
}

impl Neg for Vector2 {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y)
    }
}

impl Mul<f32> for Vector2 {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32) -> Self {
        Self::new(self.x * s, self.y * s)
    }
}

impl Mul<Vector2> for f32 {
    type Output = Vector2;
    #[inline]
    fn mul(self, v: Vector2) -> Vector2 {
        Vector2::new(self * v.x, self * v.y)
    }
}

impl Div<f32> for Vector2 {
    type Output = Self;
    /// As RVO2: multiply by the inverse (one rounding more than a true division).
    #[inline]
    fn div(self, s: f32) -> Self {
        let inv_s = 1.0 / s;
        Self::new(self.x * inv_s, self.y * inv_s)
    }
}
