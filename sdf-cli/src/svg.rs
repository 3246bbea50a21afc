//! The chapter's "Raymarching Concept" figure for one traced ray: the scene's outline in the
//! plane through the ray, the ray, and the safe circle at each step.

use std::fmt::Write;

use glam::DVec3;
use sdf_runtime::dsl::Program;
use sdf_runtime::dsl::eval::Tape;
use sdf_runtime::march::{Trace, View};

const WIDTH: f64 = 720.0;
const HEIGHT: f64 = 400.0;
const GRID: usize = 240;

/// The figure's geometry, in its own coordinates (`WIDTH` x `HEIGHT`, y down): what both the
/// SVG and the window's panel draw.
pub struct CrossSection {
    pub width: f64,
    pub height: f64,
    /// The scene's outline, as segments.
    pub outline: Vec<[(f64, f64); 2]>,
    /// The ray, from the camera to the figure's edge.
    pub ray: [(f64, f64); 2],
    /// Each step's point and safe circle's radius, in order.
    pub steps: Vec<((f64, f64), f64)>,
    pub caption: String,
}

/// The chapter's figure as an SVG file.
pub fn concept(program: &Program, view: &View, trace: &Trace) -> String {
    let figure = cross_section(program, view, trace);
    let mut svg = String::new();
    writeln!(svg, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{HEIGHT}" viewBox="0 0 {WIDTH} {HEIGHT}">"#).unwrap();
    writeln!(
        svg,
        r##"<rect width="100%" height="100%" fill="#fcfcfc"/>"##
    )
    .unwrap();
    let mut path = String::new();
    for [a, b] in &figure.outline {
        write!(path, "M{:.1} {:.1}L{:.1} {:.1}", a.0, a.1, b.0, b.1).unwrap();
    }
    writeln!(
        svg,
        r##"<path d="{path}" stroke="#333" stroke-width="2" fill="none"/>"##
    )
    .unwrap();
    let [(x0, y0), (x1, y1)] = figure.ray;
    writeln!(svg, r##"<line x1="{x0:.1}" y1="{y0:.1}" x2="{x1:.1}" y2="{y1:.1}" stroke="#c33" stroke-width="1.5"/>"##).unwrap();
    for (i, &((x, y), r)) in figure.steps.iter().enumerate() {
        writeln!(svg, r##"<circle cx="{x:.1}" cy="{y:.1}" r="{r:.1}" stroke="#36c" stroke-width="1" fill="#36c" fill-opacity="0.06"/>"##).unwrap();
        writeln!(
            svg,
            r##"<circle cx="{x:.1}" cy="{y:.1}" r="2.5" fill="#c33"/>"##
        )
        .unwrap();
        if i < LABELLED {
            writeln!(svg, r##"<text x="{x:.1}" y="{:.1}" font-family="sans-serif" font-size="11" fill="#333">{}</text>"##, y - 6.0, i + 1).unwrap();
        }
    }
    writeln!(
        svg,
        r##"<text x="8" y="{:.0}" font-family="sans-serif" font-size="13" fill="#333">{}</text>"##,
        HEIGHT - 10.0,
        figure.caption
    )
    .unwrap();
    svg.push_str("</svg>\n");
    svg
}

/// The steps numbered in the figure.
pub const LABELLED: usize = 12;

/// The figure for one traced ray: the scene's outline in the plane through the ray, the ray,
/// and the safe circle at each step.
pub fn cross_section(program: &Program, view: &View, trace: &Trace) -> CrossSection {
    let ro = trace.origin.as_dvec3();
    let u = trace.dir.as_dvec3().normalize_or_zero();
    // The plane holds the ray and the direction closest to the camera's up.
    let up = if u.cross(DVec3::Y).length() > 1e-3 {
        DVec3::Y
    } else {
        DVec3::X
    };
    let v = (up - u * up.dot(u)).normalize();
    let last = trace.samples.last().map_or(1.0, |s| s.t as f64);
    let reach = last.clamp(1.0, 20.0) + 1.0;
    let (u0, u1) = (-0.5, reach);
    let scale = WIDTH / (u1 - u0);
    let half_v = HEIGHT / scale / 2.0;
    let to_svg = |a: f64, b: f64| (((a - u0) * scale), (HEIGHT / 2.0 - b * scale));

    let tape = Tape::distance(program);
    let mut eval = tape.evaluator_with::<f64>(&view.params);
    let rows = (GRID as f64 * HEIGHT / WIDTH) as usize;
    let at = |i: usize, j: usize| {
        let a = u0 + (u1 - u0) * i as f64 / GRID as f64;
        let b = -half_v + 2.0 * half_v * j as f64 / rows as f64;
        (a, b)
    };
    let mut field = vec![0.0; (GRID + 1) * (rows + 1)];
    for j in 0..=rows {
        for i in 0..=GRID {
            let (a, b) = at(i, j);
            field[j * (GRID + 1) + i] = eval.distance(ro + u * a + v * b);
        }
    }
    // The outline: the zero crossing of each grid edge, joined within each cell (marching
    // squares, without resolving saddles).
    let mut outline = Vec::new();
    for j in 0..rows {
        for i in 0..GRID {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let d: Vec<f64> = corners
                .iter()
                .map(|&(a, b)| field[b * (GRID + 1) + a])
                .collect();
            let mut crossings = Vec::new();
            for k in 0..4 {
                let (p, q) = (k, (k + 1) % 4);
                if (d[p] < 0.0) != (d[q] < 0.0) {
                    let s = d[p] / (d[p] - d[q]);
                    let (a0, b0) = at(corners[p].0, corners[p].1);
                    let (a1, b1) = at(corners[q].0, corners[q].1);
                    crossings.push(to_svg(a0 + (a1 - a0) * s, b0 + (b1 - b0) * s));
                }
            }
            for pair in crossings.chunks_exact(2) {
                outline.push([pair[0], pair[1]]);
            }
        }
    }
    let steps = trace
        .samples
        .iter()
        .take_while(|s| s.t as f64 <= u1)
        .map(|s| {
            let r = (s.d.abs() as f64 * scale).min(4.0 * WIDTH);
            (to_svg(s.t as f64, 0.0), r)
        })
        .collect();
    CrossSection {
        width: WIDTH,
        height: HEIGHT,
        outline,
        ray: [to_svg(0.0, 0.0), to_svg(u1, 0.0)],
        steps,
        caption: format!(
            "{} at t = {:.4} after {} steps",
            trace.ray.outcome.name(),
            trace.ray.t,
            trace.ray.steps
        ),
    }
}
