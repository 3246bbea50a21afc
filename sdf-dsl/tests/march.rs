//! The CPU raymarcher against analytic ray intersections.

use glam::Vec3;
use sdf_dsl::march::{self, MarchSettings, Outcome, Shading, View, pixel_uv, ray_dir};
use sdf_dsl::prelude::*;

fn view(width: u32, height: u32) -> View {
    View {
        camera: Camera::default(),
        light: march::default_light(),
        settings: MarchSettings::default(),
        shading: Shading::Basic,
        width,
        height,
    }
}

#[test]
fn the_central_pixel_of_the_default_scene_hits_at_t_2() {
    let program = lower(&sphere(1.0)).expect("lowers");
    let r = march::render(&program, &view(800, 600));
    let centre = r.pixels[300 * 800 + 400];
    assert_eq!(centre.ray.outcome, Outcome::Hit);
    assert!((centre.ray.t - 2.0).abs() < 0.001, "t = {}", centre.ray.t);
    // The chapter's complete example: grey 1 - 0.1 t.
    assert!((centre.color.x - 0.8).abs() < 1e-3);
    // Corners miss, and are black.
    assert_eq!(r.pixels[0].ray.outcome, Outcome::Miss);
    assert_eq!(r.rgb8()[..3], [0, 0, 0]);
}

#[test]
fn pixels_count_from_the_top_left_with_y_up() {
    let top = pixel_uv(0, 0, 100, 50);
    let bottom = pixel_uv(0, 49, 100, 50);
    assert!(top.y > 0.0 && bottom.y < 0.0 && top.x < 0.0);
    // A sphere above the centre appears in the upper rows.
    let program = lower(&sphere(0.3).translate(vec3(0.0, 0.6, 0.0))).expect("lowers");
    let r = march::render(&program, &view(40, 40));
    let hits_in = |rows: std::ops::Range<usize>| {
        rows.flat_map(|y| (0..40).map(move |x| y * 40 + x))
            .filter(|&i| r.pixels[i].ray.outcome == Outcome::Hit)
            .count()
    };
    assert!(hits_in(0..20) > 0 && hits_in(20..40) == 0);
}

/// Nearest root of |ro + t rd - c| = r, if any.
fn ray_sphere(ro: Vec3, rd: Vec3, c: Vec3, r: f32) -> Option<(f32, Vec3)> {
    let oc = (ro - c).as_dvec3();
    let rd64 = rd.as_dvec3();
    let b = oc.dot(rd64);
    let disc = b * b - (oc.length_squared() - (r as f64).powi(2));
    if disc < 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    let n = (oc + rd64 * t).normalize().as_vec3();
    Some((t as f32, n))
}

#[test]
fn sphere_depths_match_the_analytic_intersection() {
    let c = Vec3::new(0.2, -0.1, 0.5);
    let program = lower(&sphere(1.0).translate(vec3(c.x, c.y, c.z))).expect("lowers");
    let v = view(160, 120);
    let r = march::render(&program, &v);
    let eps = v.settings.epsilon;
    let mut hits = 0;
    for y in 0..v.height {
        for x in 0..v.width {
            let rd = ray_dir(pixel_uv(x, y, v.width, v.height), &v.camera);
            let px = r.pixels[(y * v.width + x) as usize];
            match ray_sphere(v.camera.position, rd, c, 1.0) {
                Some((t, n)) => {
                    let cos = n.dot(-rd).max(1e-3);
                    if cos < 0.05 {
                        continue; // grazing: either outcome is right
                    }
                    hits += 1;
                    assert_eq!(px.ray.outcome, Outcome::Hit, "pixel {x},{y}");
                    // The loop stops short of the surface by less than epsilon along the normal.
                    let short = t - px.ray.t;
                    assert!(
                        short >= -1e-4 && short <= eps / cos + 1e-4,
                        "pixel {x},{y}: t {} vs {t}",
                        px.ray.t
                    );
                }
                None => {
                    // A ray passing within epsilon of the sphere may rightly stop on it.
                    let oc = v.camera.position - c;
                    let clearance = (oc - rd * oc.dot(rd)).length() - 1.0;
                    if clearance > 2.0 * eps {
                        assert_ne!(px.ray.outcome, Outcome::Hit, "pixel {x},{y}");
                    }
                }
            }
        }
    }
    assert!(hits > 1000);
}

#[test]
fn a_ray_starting_inside_a_solid_hits_at_t_0() {
    let ray = march::march(
        |p| p.length() - 1.0,
        Vec3::ZERO,
        Vec3::Z,
        &MarchSettings::default(),
        |_| {},
    );
    assert_eq!((ray.outcome, ray.t, ray.steps), (Outcome::Hit, 0.0, 1));
}

#[test]
fn the_march_has_three_endings_and_records_its_samples() {
    let s = MarchSettings::default();
    let mut samples = Vec::new();
    let hit = march::march(
        |p| p.length() - 1.0,
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::Z,
        &s,
        |x| samples.push(x),
    );
    assert_eq!(hit.outcome, Outcome::Hit);
    assert_eq!(samples[0].d, 2.0);
    assert_eq!(samples.len() as u32, hit.steps);
    let miss = march::march(
        |p| p.length() - 1.0,
        Vec3::new(0.0, 0.0, -3.0),
        -Vec3::Z,
        &s,
        |_| {},
    );
    assert_eq!(miss.outcome, Outcome::Miss);
    // A field that approaches the surface without reaching it runs out of steps.
    let limit = march::march(
        |p| (-p.z * 0.5).max(0.0011),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &s,
        |_| {},
    );
    assert_eq!(limit.outcome, Outcome::Limit);
    assert_eq!(limit.steps, s.max_steps);
}
