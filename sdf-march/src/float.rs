//! The two precisions the CPU mirror runs in: f32 (what the GPU computes) and f64 (the
//! reference the cross-check explains mismatches with), each with its glam vector type.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::{DVec3, Vec3};

use sdf_dsl::eval::Real;

pub use sdf_dsl::program::TINY;

/// f32 or f64, with the vector type glam gives it.
pub trait Float:
    Real
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type V3: Copy
        + Debug
        + PartialEq
        + Send
        + Sync
        + Add<Output = Self::V3>
        + Sub<Output = Self::V3>
        + Mul<Self, Output = Self::V3>
        + Neg<Output = Self::V3>;

    fn vec(x: Self, y: Self, z: Self) -> Self::V3;
    fn array(v: Self::V3) -> [Self; 3];
    fn from_vec3(v: Vec3) -> Self::V3;
    fn to_vec3(v: Self::V3) -> Vec3;
    fn dot(a: Self::V3, b: Self::V3) -> Self;
    fn cross(a: Self::V3, b: Self::V3) -> Self::V3;

    fn splat(x: Self) -> Self::V3 {
        Self::vec(x, x, x)
    }
    fn zero() -> Self::V3 {
        Self::splat(Self::ZERO)
    }
    fn of(x: f32) -> Self {
        Self::from_f32(x)
    }
    /// `v / |v|`, or zero where `v` is too short to have a direction (the kernel's
    /// `safe_normalize`: `v * inverseSqrt(|v|²)`).
    fn normalize(v: Self::V3) -> Self::V3 {
        let l2 = Self::dot(v, v);
        if l2 > Self::of(TINY) {
            v * (Self::ONE / l2.sqrt())
        } else {
            Self::zero()
        }
    }
    fn length(v: Self::V3) -> Self {
        Self::dot(v, v).sqrt()
    }
    fn is_finite(self) -> bool {
        self.to_f64().is_finite()
    }
}

macro_rules! float {
    ($t:ty, $v:ty) => {
        impl Float for $t {
            type V3 = $v;
            fn vec(x: $t, y: $t, z: $t) -> $v {
                <$v>::new(x, y, z)
            }
            fn array(v: $v) -> [$t; 3] {
                v.to_array()
            }
            fn from_vec3(v: Vec3) -> $v {
                <$v>::new(v.x as $t, v.y as $t, v.z as $t)
            }
            fn to_vec3(v: $v) -> Vec3 {
                Vec3::new(v.x as f32, v.y as f32, v.z as f32)
            }
            fn dot(a: $v, b: $v) -> $t {
                a.dot(b)
            }
            fn cross(a: $v, b: $v) -> $v {
                a.cross(b)
            }
        }
    };
}

float!(f32, Vec3);
float!(f64, DVec3);
