//! The cross-check's report: counts per category, the first mismatches, a JSON form and a
//! difference image.

use sdf_march::{Render, View};
use serde::Serialize;

/// How one pixel compares with the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Category {
    Agree,
    /// Explained: the ray grazes a surface (clearance within [ε/2, 2ε]), or the candidate hit
    /// at a graze that the reference passed.
    Grazing,
    /// Explained: the reference ends within 2 steps of the budget.
    StepBudget,
    /// Explained: an over-relaxed step's two safe spheres overlap, or fail to, by less than
    /// 0.1% of the step, so a rounding decides between going on and stepping back, and the
    /// two marches take different samples from there.
    OverlapTie,
    /// Explained: a refinement's secant step is ill-conditioned (its two samples read nearly
    /// the same distance), so that the f32 reading errors of those samples move the step by
    /// more than [`REFINE_TIE`](super::REFINE_TIE) of the refinement's tolerance, and a
    /// rounding decides where the refinement stops.
    RefinementTie,
    /// Explained: the pixel's tile's cone pre-pass stopped, or went on, within
    /// [`PREPASS_TIE`](super::PREPASS_TIE) of its stop test, so a rounding decides where the
    /// tile's rays start, and they march a different number of steps.
    PrepassTie,
    /// Explained: the GPU's driver ended the loops of the pixel, or of its tile's cone, early
    /// ([`Render::loops_cut`]: llvmpipe's limit of 65,535 loop iterations a SIMD vector of
    /// invocations), so the record is not what the kernel computes. Not a fault of the kernel,
    /// but the picture is wrong there: the summary says so.
    LoopLimit,
    /// A non-finite value in the candidate's outputs (never explained).
    NonFinite,
    /// A disagreement the reference does not explain.
    Unexplained,
}

impl Category {
    /// Whether the reference explains the disagreement.
    pub fn explained(self) -> bool {
        matches!(
            self,
            Category::Grazing
                | Category::StepBudget
                | Category::OverlapTie
                | Category::RefinementTie
                | Category::PrepassTie
                | Category::LoopLimit
        )
    }

    /// The colour of the category in the difference image.
    fn color(self) -> Option<[u8; 3]> {
        match self {
            Category::Agree => None,
            Category::Grazing => Some([255, 210, 0]),
            Category::StepBudget => Some([0, 140, 255]),
            Category::OverlapTie => Some([255, 120, 0]),
            Category::RefinementTie => Some([0, 200, 200]),
            Category::PrepassTie => Some([160, 90, 255]),
            Category::LoopLimit => Some([255, 255, 255]),
            Category::NonFinite => Some([255, 0, 255]),
            Category::Unexplained => Some([255, 0, 0]),
        }
    }
}

/// Which output disagrees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Fault {
    Outcome,
    Depth,
    Steps,
    Normal,
    /// The evaluations spent after marching.
    Cost,
    NonFinite,
}

/// Unexplained pixels by the first output found to disagree.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Faults {
    pub outcome: u64,
    pub depth: u64,
    pub steps: u64,
    pub normal: u64,
    pub cost: u64,
    pub non_finite: u64,
}

/// One pixel that does not simply agree.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mismatch {
    pub x: u32,
    pub y: u32,
    pub category: Category,
    pub fault: Fault,
    pub what: String,
}

/// The result of a cross-check.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub pixels: u64,
    pub agree: u64,
    /// Pixels explained by the reference, all categories.
    pub explained: u64,
    pub grazing: u64,
    pub step_budget: u64,
    pub overlap_tie: u64,
    pub refinement_tie: u64,
    pub prepass_tie: u64,
    /// Disagreements where the driver cut the pixel's loops ([`Category::LoopLimit`]).
    pub loop_limit: u64,
    /// Pixels neither agreeing nor explained (non-finite ones included).
    pub unexplained: u64,
    pub non_finite: u64,
    /// The unexplained pixels by fault.
    pub faults: Faults,
    /// The largest depth difference of agreeing hits, relative to the reference's t.
    pub max_depth_rel_err: f64,
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    /// The first unexplained pixels, then the first explained ones (at most 20 each).
    pub mismatches: Vec<Mismatch>,
    #[serde(skip)]
    categories: Vec<Category>,
}

const LISTED: usize = 20;

impl Report {
    pub(super) fn new(
        view: &View,
        adapter: &str,
        verdicts: Vec<(super::Category, Option<Mismatch>, f64)>,
    ) -> Report {
        let count = |c: Category| verdicts.iter().filter(|v| v.0 == c).count() as u64;
        let (grazing, step_budget) = (count(Category::Grazing), count(Category::StepBudget));
        let overlap_tie = count(Category::OverlapTie);
        let refinement_tie = count(Category::RefinementTie);
        let prepass_tie = count(Category::PrepassTie);
        let loop_limit = count(Category::LoopLimit);
        let non_finite = count(Category::NonFinite);
        let mut unexplained: Vec<Mismatch> = Vec::new();
        let mut explained: Vec<Mismatch> = Vec::new();
        for m in verdicts.iter().filter_map(|v| v.1.as_ref()) {
            let list = if m.category.explained() {
                &mut explained
            } else {
                &mut unexplained
            };
            if list.len() < LISTED {
                list.push(m.clone());
            }
        }
        unexplained.extend(explained);
        let mut faults = Faults::default();
        for m in verdicts.iter().filter_map(|v| v.1.as_ref()) {
            if matches!(m.category, Category::Unexplained | Category::NonFinite) {
                *match m.fault {
                    Fault::Outcome => &mut faults.outcome,
                    Fault::Depth => &mut faults.depth,
                    Fault::Steps => &mut faults.steps,
                    Fault::Normal => &mut faults.normal,
                    Fault::Cost => &mut faults.cost,
                    Fault::NonFinite => &mut faults.non_finite,
                } += 1;
            }
        }
        Report {
            pixels: verdicts.len() as u64,
            agree: count(Category::Agree),
            explained: grazing
                + step_budget
                + overlap_tie
                + refinement_tie
                + prepass_tie
                + loop_limit,
            grazing,
            step_budget,
            overlap_tie,
            refinement_tie,
            prepass_tie,
            loop_limit,
            unexplained: count(Category::Unexplained) + non_finite,
            non_finite,
            faults,
            max_depth_rel_err: verdicts
                .iter()
                .filter(|v| v.0 == Category::Agree)
                .map(|v| v.2)
                .fold(0.0, f64::max),
            adapter: adapter.to_string(),
            width: view.width,
            height: view.height,
            mismatches: unexplained,
            categories: verdicts.into_iter().map(|v| v.0).collect(),
        }
    }

    /// Nothing unexplained.
    pub fn passed(&self) -> bool {
        self.unexplained == 0
    }

    /// The share of pixels explained rather than agreeing.
    pub fn explained_fraction(&self) -> f64 {
        self.explained as f64 / self.pixels.max(1) as f64
    }

    /// The category of pixel (x, y).
    pub fn category(&self, x: u32, y: u32) -> Category {
        self.categories[(y * self.width + x) as usize]
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serialises")
    }

    /// One paragraph for people. It does not name the adapter (`adapter` holds it): the
    /// caller has named it already, as `sdf check` and the README's example do.
    pub fn summary(&self) -> String {
        let pct = |n: u64| 100.0 * n as f64 / self.pixels.max(1) as f64;
        let mut s = format!(
            "{} pixels: {} agree, {} explained ({:.2}%: {} grazing, {} near the step budget, {} at an overlap test's tie, {} at an ill-conditioned refinement, {} at the pre-pass's tie, {} where the driver cut the loops), {} unexplained ({} non-finite); largest relative depth error {:.2e}\n",
            self.pixels,
            self.agree,
            self.explained,
            pct(self.explained),
            self.grazing,
            self.step_budget,
            self.overlap_tie,
            self.refinement_tie,
            self.prepass_tie,
            self.loop_limit,
            self.unexplained,
            self.non_finite,
            self.max_depth_rel_err
        );
        if self.loop_limit > 0 {
            s.push_str(&format!(
                "  warning: the driver ended the loops of {} disagreeing pixels early, so the GPU's picture is wrong there ({})\n",
                self.loop_limit,
                crate::gpu::LOOP_LIMIT
            ));
        }
        for m in self.mismatches.iter().filter(|m| !m.category.explained()) {
            s.push_str(&format!("  pixel ({}, {}): {}\n", m.x, m.y, m.what));
        }
        s
    }

    /// The difference image as 8-bit RGB: agreeing pixels show the render dimmed to a third,
    /// grazing ones yellow, near-budget ones blue, overlap ties orange, refinement ties cyan,
    /// pre-pass ties violet, loops the driver cut white, non-finite magenta, unexplained red.
    pub fn diff_image(&self, render: &Render<f32>) -> Vec<u8> {
        let base = render.rgb8(Default::default(), 1);
        base.chunks_exact(3)
            .zip(&self.categories)
            .flat_map(|(rgb, c)| c.color().unwrap_or([rgb[0] / 3, rgb[1] / 3, rgb[2] / 3]))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use sdf_dsl::prelude::*;
    use sdf_march::{self as march, View};

    #[test]
    fn the_summary_counts_pixels_without_naming_the_adapter() {
        // Callers name the adapter themselves ("12 ms on llvmpipe (Vulkan): ..."), so the
        // summary must not name it a second time.
        let program = lower(&sphere(1.0)).unwrap();
        let view = View::sized(16, 12);
        let render = march::render::<f32>(&program, &view).unwrap();
        let adapter = "Imaginary Adapter 9000 (Vulkan)";
        let report = super::super::cross_check(&program, &view, &render, adapter).unwrap();
        assert_eq!(report.adapter, adapter);
        let summary = report.summary();
        assert!(!summary.contains("Imaginary"), "{summary}");
        assert!(summary.starts_with("192 pixels: "), "{summary}");
        assert!(report.passed(), "{summary}");
    }
}
