//! The CPU raymarcher against analytic ray intersections.

use glam::{DVec3, Vec3};
use sdf_dsl::prelude::*;
use sdf_dsl::scene::CameraError;
use sdf_march::Float;
use sdf_march::{
    self as march, Lighting, MarchSettings, Marching, Method, NormalMethod, Outcome, Picture,
    Shading, Shadows, View, ViewError, pixel_uv, ray_dir,
};

fn view(width: u32, height: u32) -> View {
    View {
        lighting: Lighting {
            shading: Shading::Basic,
            ..Lighting::default()
        },
        ..View::sized(width, height)
    }
}

#[test]
fn the_central_pixel_of_the_default_scene_hits_at_t_2() {
    let program = lower(&sphere(1.0)).expect("lowers");
    let r = march::render::<f32>(&program, &view(800, 600)).expect("renders");
    let centre = r.pixels[300 * 800 + 400];
    assert_eq!(centre.ray.outcome, Outcome::Hit);
    assert!((centre.ray.t - 2.0).abs() < 0.001, "t = {}", centre.ray.t);
    // The chapter's complete example: grey 1 - 0.1 t.
    assert!((centre.color.x - 0.8).abs() < 1e-3);
    // Corners miss, and are black.
    assert_eq!(r.pixels[0].ray.outcome, Outcome::Miss);
    assert_eq!(r.rgb8(Picture::Color, 100)[..3], [0, 0, 0]);
}

#[test]
fn pixels_count_from_the_top_left_with_y_up() {
    let top = pixel_uv::<f32>(0, 0, 100, 50);
    let bottom = pixel_uv::<f32>(0, 49, 100, 50);
    assert!(top[1] > 0.0 && bottom[1] < 0.0 && top[0] < 0.0);
    // A sphere above the centre appears in the upper rows.
    let program = lower(&sphere(0.3).translate(vec3(0.0, 0.6, 0.0))).expect("lowers");
    let r = march::render::<f32>(&program, &view(40, 40)).expect("renders");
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
    let r = march::render::<f32>(&program, &v).expect("renders");
    let eps = v.settings.epsilon;
    let mut hits = 0;
    for y in 0..v.height {
        for x in 0..v.width {
            let rd = ray_dir(pixel_uv::<f32>(x, y, v.width, v.height), &v.camera);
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
    let ray = march::march::<f32>(
        |p: Vec3| p.length() - 1.0,
        Vec3::ZERO,
        Vec3::Z,
        &Marching::plain(MarchSettings::default()),
        0.0,
        |_| {},
    );
    assert_eq!((ray.outcome, ray.t, ray.steps), (Outcome::Hit, 0.0, 1));
}

#[test]
fn the_march_has_three_endings_and_records_its_samples() {
    let s = MarchSettings::default();
    let mut samples = Vec::new();
    let hit = march::march::<f32>(
        |p: Vec3| p.length() - 1.0,
        Vec3::new(0.0, 0.0, -3.0),
        Vec3::Z,
        &Marching::plain(s),
        0.0,
        |x| samples.push(x),
    );
    assert_eq!(hit.outcome, Outcome::Hit);
    assert_eq!(samples[0].d, 2.0);
    assert_eq!(samples.len() as u32, hit.steps);
    let miss = march::march::<f32>(
        |p: Vec3| p.length() - 1.0,
        Vec3::new(0.0, 0.0, -3.0),
        -Vec3::Z,
        &Marching::plain(s),
        0.0,
        |_| {},
    );
    assert_eq!(miss.outcome, Outcome::Miss);
    // A field that approaches the surface without reaching it runs out of steps.
    let limit = march::march::<f32>(
        |p: Vec3| (-p.z * 0.5).max(0.0011),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::Z,
        &Marching::plain(s),
        0.0,
        |_| {},
    );
    assert_eq!(limit.outcome, Outcome::Limit);
    assert_eq!(limit.steps, s.max_steps);
}

/// An exact intersection: t, the surface normal, and whether finite-difference normals should
/// match it there (not within two normal steps of an edge, where they blend the faces).
type Exact = Option<(f64, DVec3, bool)>;

/// Nearest root t > 0 of the ray against the axis-aligned box of half-size `b` at the origin
/// (slab method, in f64), with the outward normal of the face it enters.
fn ray_box(ro: DVec3, rd: DVec3, b: DVec3) -> Exact {
    let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for i in 0..3 {
        let (t1, t2) = ((-b[i] - ro[i]) / rd[i], (b[i] - ro[i]) / rd[i]);
        let (lo, hi) = (t1.min(t2), t1.max(t2));
        if lo > near {
            near = lo;
            axis = i;
        }
        far = far.min(hi);
    }
    (near <= far && near > 0.0).then(|| {
        let mut n = DVec3::ZERO;
        n[axis] = -rd[axis].signum();
        let p = ro + rd * near;
        let clear = (0..3)
            .filter(|&i| i != axis)
            .all(|i| b[i] - p[i].abs() > 2.0 * march::constants::NORMAL_STEP as f64);
        (near, n, clear)
    })
}

/// Every pixel of a render against an analytic intersection: the chapter's loop stops short
/// of the surface by at most epsilon over the cosine of the incidence, the refining methods
/// end within that on either side (where the field reads below epsilon), and shaded normals
/// match.
fn check_depths<F: Float>(
    program: &Program,
    v: &View,
    exact: impl Fn(DVec3, DVec3) -> Exact,
    margin: f64,
    min_cos: f64,
) -> usize {
    let r = march::render::<F>(program, v).expect("renders");
    let eps = v.settings.epsilon as f64;
    let refines = v.settings.method.refines();
    let ro = v.camera.position.as_dvec3();
    let mut hits = 0;
    for y in 0..v.height {
        for x in 0..v.width {
            let rd = ray_dir(pixel_uv::<f64>(x, y, v.width, v.height), &v.camera);
            let px = r.pixel(x, y);
            let Some((t, n, normal_defined)) = exact(ro, rd) else {
                continue;
            };
            let cos = n.dot(-rd);
            if cos < min_cos {
                continue; // grazing: either outcome is right, or the budget runs out first
            }
            hits += 1;
            assert_eq!(px.ray.outcome, Outcome::Hit, "pixel {x},{y}");
            let short = t - px.ray.t.to_f64();
            let overshoot = if refines { eps / cos } else { 0.0 };
            assert!(
                short >= -overshoot - margin && short <= eps / cos + margin,
                "{:?}, pixel {x},{y}: t {:?} vs {t}",
                v.settings.method,
                px.ray.t
            );
            let normal = DVec3::from_array(F::array(px.normal).map(|c| c.to_f64()));
            if normal_defined {
                assert!(
                    normal.dot(n) > 0.999,
                    "pixel {x},{y}: normal {normal} vs {n}"
                );
            }
        }
    }
    hits
}

fn shaded(width: u32, height: u32, method: Method) -> View {
    let mut v = View {
        camera: Camera {
            position: Vec3::new(1.5, 2.0, -3.0),
            look_at: Vec3::ZERO,
            zoom: 1.0,
        },
        ..View::sized(width, height)
    };
    v.settings.method = method;
    v
}

#[test]
fn box_depths_match_the_slab_intersection_in_both_precisions() {
    let b = DVec3::new(0.5, 0.7, 0.9);
    let program = lower(&box3(vec3(0.5, 0.7, 0.9))).expect("lowers");
    let exact = |ro, rd| ray_box(ro, rd, b);
    for method in Method::ALL {
        let v = shaded(120, 90, method);
        assert!(check_depths::<f32>(&program, &v, exact, 1e-4, 0.05) > 1000);
        assert!(check_depths::<f64>(&program, &v, exact, 1e-9, 0.05) > 1000);
    }
}

#[test]
fn plane_depths_match_the_ray_plane_intersection_in_both_precisions() {
    let program = lower(&plane(vec3(0.0, 1.0, 0.0), 0.5)).expect("lowers");
    // The plane y = -0.5.
    let exact = |ro: DVec3, rd: DVec3| {
        let t = (-0.5 - ro.y) / rd.y;
        (t > 0.0 && t < 100.0).then_some((t, DVec3::Y, true))
    };
    // Marching down to a plane at incidence cos takes about ln(h / eps) / cos steps: past
    // cos 0.2 the chapter's budget of 100 suffices.
    for method in Method::ALL {
        let v = shaded(120, 90, method);
        assert!(check_depths::<f32>(&program, &v, exact, 1e-4, 0.2) > 1000);
        assert!(check_depths::<f64>(&program, &v, exact, 1e-9, 0.2) > 1000);
    }
}

#[test]
fn each_normal_method_costs_what_it_says() {
    // Central differences 6, the tetrahedron 4, the gradient 1; plus the colour, 1 where it
    // depends on the point (a union of two colours), none where it does not.
    let one_colour = lower(&sphere(1.0)).expect("lowers");
    let far = sphere(0.5)
        .translate(vec3(0.0, 0.0, -40.0))
        .color(vec3(0.0, 1.0, 0.0));
    let two_colours = lower(&(sphere(1.0).color(vec3(1.0, 0.0, 0.0)) | far)).expect("lowers");
    for ((method, cost), (program, color)) in [
        (NormalMethod::Central, 6),
        (NormalMethod::Tetrahedron, 4),
        (NormalMethod::Gradient, 1),
    ]
    .into_iter()
    .flat_map(|m| [(m, (&one_colour, 0)), (m, (&two_colours, 1))])
    {
        let mut v = View::sized(8, 6);
        v.lighting.normals = method;
        let r = march::render::<f32>(program, &v).expect("renders");
        let centre = r.pixel(4, 3);
        assert_eq!(centre.ray.outcome, Outcome::Hit);
        assert_eq!(
            centre.evaluations,
            centre.ray.steps + cost + color,
            "{method:?}, {color} for the colour"
        );
        // On a unit sphere at the origin the normal is the hit point.
        let rd = ray_dir(pixel_uv::<f32>(4, 3, 8, 6), &v.camera);
        let hit = (v.camera.position + rd * centre.ray.t).normalize();
        let n = centre.normal;
        assert!(n.dot(hit) > 0.9999, "{method:?}: {n} vs {hit}");
        let corner = r.pixel(0, 0);
        assert_eq!(corner.evaluations, corner.ray.steps);
    }
}

#[test]
fn shadows_darken_what_the_light_cannot_see() {
    // A ball over a floor, lit from straight above: the floor under the ball is in shadow.
    let scene = sphere(0.5).translate(vec3(0.0, 0.5, 0.0)) | plane(vec3(0.0, 1.0, 0.0), 0.0);
    let program = lower(&scene).expect("lowers");
    let mut v = View {
        camera: Camera {
            position: Vec3::new(0.0, 3.0, -3.0),
            look_at: Vec3::ZERO,
            zoom: 1.0,
        },
        light: Vec3::new(0.0, 1.0, 0.01),
        ..View::sized(64, 48)
    };
    let floor = |v: &View| {
        // Under the ball: the point (0, 0, -0.3) of the floor... find it by marching the pixels
        // whose hit point is on the floor near the ball's foot.
        let r = march::render::<f32>(&program, v).expect("renders");
        let mut darkest = f32::INFINITY;
        for p in &r.pixels {
            if p.ray.outcome == Outcome::Hit && p.normal.y > 0.99 {
                darkest = darkest.min(p.color.x);
            }
        }
        (darkest, r)
    };
    let (lit, plain) = floor(&v);
    v.lighting.shadows = Shadows::Hard;
    let (dark, hard) = floor(&v);
    v.lighting.shadows = Shadows::Soft;
    let (soft, _) = floor(&v);
    // Unshadowed, a floor facing the light is at least ambient + most of the diffuse.
    assert!(lit > 0.8, "{lit}");
    // In shadow only the ambient term is left.
    assert!((dark - 0.1).abs() < 1e-4, "{dark}");
    assert!(soft < 0.2, "{soft}");
    // Shadows cost evaluations, and only on hits.
    let cost = |r: &march::Render| r.pixels.iter().map(|p| p.evaluations).sum::<u32>();
    assert!(cost(&hard) > cost(&plain));
    v.lighting.shadows = Shadows::Off;
    v.lighting.occlusion = true;
    let (_, occluded) = floor(&v);
    let ao = 5 * occluded
        .pixels
        .iter()
        .filter(|p| p.ray.outcome == Outcome::Hit)
        .count() as u32;
    assert_eq!(cost(&occluded), cost(&plain) + ao);
}

#[test]
fn a_pixel_can_be_retraced_with_its_whole_history() {
    let program = lower(&sphere(1.0)).expect("lowers");
    let mut v = View::sized(80, 60);
    for method in Method::ALL {
        v.settings.method = method;
        let r = march::render::<f32>(&program, &v).expect("renders");
        for (x, y) in [(40, 30), (0, 0), (55, 20)] {
            let trace = march::trace_pixel::<f32>(&program, &v, x, y).expect("traces");
            assert_eq!(trace.ray, r.pixel(x, y).ray);
            assert_eq!(trace.samples.len() as u32, trace.ray.steps);
            // It starts where its tile's cone reached, as the render's ray did.
            assert_eq!(trace.samples[0].t, trace.start);
            assert_eq!(trace.start == 0.0, !method.refines(), "{}", method.name());
            // In the chapter's loop each step advances by the distance read.
            if method == Method::Sphere {
                for w in trace.samples.windows(2) {
                    assert_eq!(w[1].t, w[0].t + w[0].d);
                }
            }
        }
    }
    v.settings.method = Method::Sphere;
    // The chapter's "Step 1 of 2 | Distance: 3.000": from (0, 0, -4) at a unit sphere.
    let trace = march::trace::<f64>(&program, DVec3::new(0.0, 0.0, -4.0), DVec3::Z, &v);
    assert_eq!(trace.samples[0].d, 3.0);
    assert_eq!(trace.ray.steps, 2);
    assert!(march::trace_pixel::<f32>(&program, &v, 80, 0).is_err());
}

#[test]
fn bad_views_are_errors_before_any_work() {
    let program = lower(&sphere(1.0)).expect("lowers");
    let bad = |v: View| march::render::<f32>(&program, &v).map(|_| ()).unwrap_err();
    assert_eq!(bad(View::sized(0, 10)), ViewError::Empty(0, 10));
    assert_eq!(
        bad(View::sized(100_000, 100_000)),
        ViewError::TooLarge(100_000, 100_000)
    );
    let mut v = View::sized(4, 4);
    v.settings.epsilon = f32::NAN;
    assert!(matches!(bad(v), ViewError::Epsilon(e) if e.is_nan()));
    let mut v = View::sized(4, 4);
    v.camera.look_at = Vec3::new(0.0, 5.0, -3.0);
    assert!(matches!(bad(v), ViewError::Camera(CameraError::Vertical)));
}

#[test]
fn pictures_show_each_output() {
    let program = lower(&sphere(1.0)).expect("lowers");
    let v = View::sized(40, 30);
    let r = march::render::<f32>(&program, &v).expect("renders");
    let at = |picture, x: usize, y: usize| {
        let rgb = r.rgb8(picture, v.settings.max_steps);
        rgb[(y * 40 + x) * 3..][..3].to_vec()
    };
    assert_eq!(at(Picture::Outcome, 20, 15), [51, 204, 51]);
    assert_eq!(at(Picture::Outcome, 0, 0), [0, 0, 0]);
    // The nearest hit is white; normals facing -z are (0.5, 0.5, 0).
    assert!(at(Picture::Depth, 20, 15).iter().all(|&c| c >= 250));
    let n = at(Picture::Normal, 20, 15);
    assert!(n[2] < 10 && (n[0] as i32 - 128).abs() < 10, "{n:?}");
    let steps = at(Picture::Steps, 20, 15);
    assert!(steps[1] > steps[0], "few steps are green: {steps:?}");
}
