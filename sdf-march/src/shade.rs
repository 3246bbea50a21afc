//! Normals, shadows, ambient occlusion and the pinned shading models.
//!
//! `shaded` (the default) is `surface · (AMBIENT · ao + shadow · (DIFFUSE · max(n·l, 0) +
//! SPECULAR · max(n·h, 0)^32))` with `h = normalize(l - rd)`, on a black background; without
//! shadows or occlusion their factors are 1. `basic` is the chapter's complete example: grey
//! `1 - 0.1 t` on hits, black elsewhere. The kernel prints these same formulas.

use super::constants::*;
use super::{Float, MarchSettings, Outcome, Ray, render::Field};

/// How the shading normal is computed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NormalMethod {
    /// Central differences: six evaluations.
    #[default]
    Central,
    /// The four-sample tetrahedron of Quilez: four evaluations.
    Tetrahedron,
    /// The gradient of the Program by forward-mode differentiation: one evaluation.
    Gradient,
}

/// Shadows towards the light (shaded rendering only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Shadows {
    #[default]
    Off,
    /// A shadow ray that hits anything darkens fully.
    Hard,
    /// Quilez's penumbra estimate `min(k d / t)` along the shadow ray.
    Soft,
}

/// The pinned shading models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Shading {
    /// The chapter's complete example: grey 1 - 0.1 t on hits, black on misses.
    Basic,
    /// The live raymarcher: ambient + diffuse + specular, times the surface colour.
    #[default]
    Shaded,
}

/// Everything about a hit pixel's colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Lighting {
    pub shading: Shading,
    pub normals: NormalMethod,
    pub shadows: Shadows,
    pub occlusion: bool,
}

/// The shading normal at `p`: [`gradient_estimate`], normalised.
pub fn normal<F: Float>(field: &mut Field<F>, p: F::V3, method: NormalMethod) -> F::V3 {
    F::normalize(gradient_estimate(field, p, method))
}

/// What `method` computes before normalising: differences of the distance (central:
/// `2 h ∇f`; tetrahedron: `4 h ∇f`) or the gradient itself.
pub fn gradient_estimate<F: Float>(field: &mut Field<F>, p: F::V3, method: NormalMethod) -> F::V3 {
    let h = F::of(NORMAL_STEP);
    let axis = |i: usize| {
        let mut a = [F::ZERO; 3];
        a[i] = h;
        F::vec(a[0], a[1], a[2])
    };
    match method {
        NormalMethod::Central => field.near(p, |field| {
            let mut component =
                |i: usize| field.distance(p + axis(i)) - field.distance(p - axis(i));
            let (x, y, z) = (component(0), component(1), component(2));
            F::vec(x, y, z)
        }),
        NormalMethod::Tetrahedron => field.near(p, |field| {
            // k = (1,-1,-1), (-1,-1,1), (-1,1,-1), (1,1,1): sum of k · sdf(p + h k).
            let (one, neg) = (F::ONE, -F::ONE);
            [
                F::vec(one, neg, neg),
                F::vec(neg, neg, one),
                F::vec(neg, one, neg),
                F::vec(one, one, one),
            ]
            .into_iter()
            .fold(F::zero(), |g, k| g + k * field.distance(p + k * h))
        }),
        NormalMethod::Gradient => field.gradient(p),
    }
}

/// How much of the light reaches `p` (1 lit, 0 shadowed).
pub fn shadow<F: Float>(
    field: &mut Field<F>,
    p: F::V3,
    n: F::V3,
    light: F::V3,
    kind: Shadows,
    s: &MarchSettings,
) -> F {
    let (epsilon, max_dist) = (F::of(s.epsilon), F::of(s.max_dist));
    let origin = p + n * (F::of(SHADOW_OFFSET) * epsilon);
    let k = F::of(SOFT_SHADOW_K);
    let mut lit = F::ONE;
    let mut t = F::ZERO;
    for _ in 0..s.max_steps {
        let d = field.distance(origin + light * t);
        if d < epsilon {
            return F::ZERO;
        }
        if t > max_dist {
            break;
        }
        if kind == Shadows::Soft {
            lit = lit.min(k * d / t.max(epsilon));
        }
        t = t + d;
    }
    lit.max(F::ZERO).min(F::ONE)
}

/// Ambient occlusion at `p`: 1 open, 0 enclosed.
pub fn occlusion<F: Float>(field: &mut Field<F>, p: F::V3, n: F::V3) -> F {
    let mut occ = F::ZERO;
    let mut weight = F::ONE;
    for i in 0..AO_SAMPLES {
        let h = F::of(AO_START) + F::of(AO_SPAN) * F::of(i as f32) / F::of((AO_SAMPLES - 1) as f32);
        let d = field.distance(p + n * h);
        occ = occ + (h - d) * weight;
        weight = weight * F::of(AO_FALLOFF);
    }
    (F::ONE - F::of(AO_STRENGTH) * occ).max(F::ZERO).min(F::ONE)
}

/// `x^32` by five squarings (WGSL's `pow` is undefined at 0).
pub fn pow32<F: Float>(x: F) -> F {
    (0..5).fold(x, |x, _| x * x)
}

/// The colour and shading normal of a pixel whose ray ended as `ray`.
pub fn shade<F: Float>(
    field: &mut Field<F>,
    ray: &Ray<F>,
    ro: F::V3,
    rd: F::V3,
    light: F::V3,
    lighting: &Lighting,
    s: &MarchSettings,
) -> (F::V3, F::V3) {
    if ray.outcome != Outcome::Hit {
        return (F::zero(), F::zero());
    }
    match lighting.shading {
        Shading::Basic => (F::splat(F::ONE - F::of(BASIC_FADE) * ray.t), F::zero()),
        Shading::Shaded => {
            let p = ro + rd * ray.t;
            let n = normal(field, p, lighting.normals);
            let half = F::normalize(light - rd);
            let diffuse = F::dot(n, light).max(F::ZERO);
            let specular = pow32(F::dot(n, half).max(F::ZERO));
            let shadow = match lighting.shadows {
                Shadows::Off => F::ONE,
                kind => shadow(field, p, n, light, kind, s),
            };
            let ao = if lighting.occlusion {
                occlusion(field, p, n)
            } else {
                F::ONE
            };
            let lit = F::of(AMBIENT) * ao
                + shadow * (F::of(DIFFUSE) * diffuse + F::of(SPECULAR) * specular);
            (field.color(p) * lit, n)
        }
    }
}
