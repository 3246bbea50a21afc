//! How rays are marched: the method, the settings a view gives, and what the method derives
//! from the scene and the view.

use crate::constants;
use crate::float::Float;
use crate::view::View;

/// The largest image side: past it an image is bad input, not an allocation attempt.
pub const MAX_SIDE: u32 = 16384;
/// The largest step budget: a GPU loop much longer would trip drivers' watchdogs.
pub const MAX_STEPS: u32 = 1_000_000;

/// How rays are marched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// The chapter's loop, unchanged: step d, hit when d < ε (the baseline).
    Sphere,
    /// Over-relaxed sphere tracing (Keinert et al. 2014, "Enhanced Sphere Tracing"): step
    /// ω d, and where the safe spheres of consecutive samples stop overlapping, step back and
    /// go on with ω = 1; steps divided by the scene's Lipschitz bound where it has operations
    /// that are not distance bounds; below the pixel footprint (or ε), up to
    /// [`constants::REFINE_STEPS`] secant steps on the last two samples, a hit where they
    /// read below ε and else a graze the ray crosses in steps of at least half a pixel.
    Relaxed,
    /// Relaxed, with the factor chosen before every step from the last two samples
    /// (Bálint and Valasek 2018, "Accelerating Sphere Tracing"). The default: with the
    /// cone pre-pass, on the standard scene set at 480 x 360 it needs 33 to 45% of the
    /// chapter's evaluations, with a smaller depth error and fewer misclassified pixels
    /// (docs/ACCURACY.md).
    #[default]
    Adaptive,
}

impl Method {
    pub const ALL: [Method; 3] = [Method::Sphere, Method::Relaxed, Method::Adaptive];
    pub fn name(self) -> &'static str {
        match self {
            Method::Sphere => "sphere",
            Method::Relaxed => "relaxed",
            Method::Adaptive => "adaptive",
        }
    }
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
    /// Whether the method refines its hits, ending where the field reads below ε on either
    /// side of the surface (the chapter's loop stops on the near side), and takes the pixel
    /// footprint and the Lipschitz scale from the scene and view.
    pub fn refines(self) -> bool {
        self != Method::Sphere
    }
}

/// The marching loop's knobs; the defaults are the chapter's, with the default method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    pub max_steps: u32,
    pub epsilon: f32,
    pub max_dist: f32,
    pub method: Method,
    /// Whether the over-relaxed methods start every ray where its tile's cone pre-pass
    /// reached safely ([`crate::prepass`]); the chapter's loop never does.
    pub prepass: bool,
    /// Whether unions of many members are evaluated pruned, from the members their bounds
    /// cannot rule out ([`sdf_dsl::program::group`]): the same result bit for bit, cheaper.
    pub prune: bool,
}

impl Default for MarchSettings {
    fn default() -> MarchSettings {
        MarchSettings {
            max_steps: 100,
            epsilon: 0.001,
            max_dist: 100.0,
            method: Method::default(),
            prepass: true,
            prune: true,
        }
    }
}

/// The settings with what the method derives from the scene and the view, computed once so
/// that the CPU and the kernel (which receives the same numbers in its `Frame`) agree.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marching {
    pub settings: MarchSettings,
    /// What distances are multiplied by before stepping: 1 / L for a scene whose field is not
    /// a distance bound (L its static Lipschitz bound), else 1.
    pub step_scale: f32,
    /// The pixel footprint's growth with t (`CONE · θ`), where the over-relaxed methods start
    /// refining; 0 for the chapter's loop.
    pub threshold_slope: f32,
    /// Whether rays start where their tile's cone reached ([`crate::prepass`]): the settings
    /// ask for it and the method refines.
    pub prepass: bool,
}

impl Marching {
    /// The chapter's loop exactly as `settings` say, whatever the scene.
    pub fn plain(settings: MarchSettings) -> Marching {
        Marching {
            settings,
            step_scale: 1.0,
            threshold_slope: 0.0,
            prepass: false,
        }
    }

    pub fn new(program: &sdf_dsl::Program, view: &View) -> Marching {
        let s = view.settings;
        if !s.method.refines() {
            return Marching::plain(s);
        }
        let info = program.info();
        let scale = match info.exactness {
            sdf_dsl::program::Exactness::NotBound
                if info.lipschitz.is_finite() && info.lipschitz > 1.0 =>
            {
                (1.0 / info.lipschitz) as f32
            }
            _ => 1.0,
        };
        // One pixel spans 1 / height in uv, and uv / zoom in angle near the centre.
        let theta = 1.0 / (view.height as f32 * view.camera.zoom);
        Marching {
            settings: s,
            step_scale: scale,
            threshold_slope: constants::CONE * theta,
            prepass: s.prepass,
        }
    }

    /// The threshold at t: ε for the chapter's loop, the pixel footprint (at least ε) where
    /// the over-relaxed methods start refining.
    pub fn threshold<F: Float>(&self, t: F) -> F {
        let eps = F::of(self.settings.epsilon);
        let cap = F::of(constants::CONE_CAP) * eps;
        eps.max((F::of(self.threshold_slope) * t).min(cap))
    }
}
