//! The hard cases: where marching methods fail, each with what a method should do there.

use sdf_dsl::Camera;

/// One hard case.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: &'static str,
    pub what: &'static str,
    pub source: String,
    pub camera: Camera,
    pub max_dist: f32,
    /// Rays of this case may end at the iteration limit, for this reason.
    pub limit_expected: Option<&'static str>,
    /// Methods may hit where there is no surface, for this reason (f32 cannot hold the
    /// scene); the case shows the failure that another case cures.
    pub false_hits_expected: Option<&'static str>,
    /// Image size (the reference costs most where the scene is large).
    pub size: (u32, u32),
}

fn camera(position: [f32; 3], look_at: [f32; 3], zoom: f32) -> Camera {
    Camera {
        position: glam::Vec3::from_array(position),
        look_at: glam::Vec3::from_array(look_at),
        zoom,
    }
}

fn case(name: &'static str, what: &'static str, source: impl Into<String>, camera: Camera) -> Case {
    Case {
        name,
        what,
        source: source.into(),
        camera,
        max_dist: 100.0,
        limit_expected: None,
        false_hits_expected: None,
        size: (160, 120),
    }
}

/// A scene offset by `offset` in x, seen from 3 units in front of it. Rebased, the camera and
/// the scene are moved by minus the camera's position, computed in f64, before anything
/// becomes f32: the camera sits at the origin's neighbourhood and the scene's translation is
/// the small f64 difference.
fn offset(name: &'static str, offset: f64, rebase: bool) -> Case {
    let camera_at = [offset, 0.0, -3.0];
    let origin = if rebase { camera_at } else { [0.0; 3] };
    let scene = [offset - origin[0], 0.0 - origin[1], 0.0 - origin[2]];
    let eye = [
        camera_at[0] - origin[0],
        camera_at[1] - origin[1],
        camera_at[2] - origin[2],
    ];
    let source = format!(
        "sphere(1.0).translate(vec3({:?}, {:?}, {:?}))",
        scene[0] as f32, scene[1] as f32, scene[2] as f32
    );
    let f = |v: [f64; 3]| v.map(|c| c as f32);
    Case {
        false_hits_expected: (!rebase).then_some(
            "a coordinate 10^6 away moves in f32 steps of 0.06, so near the silhouette the field reads below epsilon on rays that pass up to 4 epsilon from the sphere; rebasing cures it",
        ),
        ..case(
            name,
            if rebase {
                "a unit sphere at x = 10^6, camera and scene rebased in f64 to the camera"
            } else {
                "a unit sphere at x = 10^6, marched in f32 there (one f32 step is 0.06)"
            },
            source,
            camera(f(eye), f(scene), 1.0),
        )
    }
}

/// The suite.
pub fn cases() -> Vec<Case> {
    let mut chain = String::from("let s0 = sphere(1.0);\n");
    for i in 1..=1000 {
        let a = i as f32 * 0.0063;
        chain.push_str(&format!(
            "let s{i} = s{} - sphere(0.05).translate(vec3({:?}, {:?}, -0.9));\n",
            i - 1,
            (a.cos() * 0.6 * (i as f32 / 1000.0)),
            (a.sin() * 0.6 * (i as f32 / 1000.0))
        ));
    }
    chain.push_str("s1000");
    vec![
        Case {
            limit_expected: Some(
                "rays skimming the plane at a few degrees need more than 100 steps: each step closes only d sin(angle)",
            ),
            ..case(
                "grazing plane",
                "a ground plane seen from 0.05 above it",
                "plane(vec3(0.0, 1.0, 0.0), 0.0)",
                camera([0.0, 0.05, -3.0], [0.0, 0.05, 10.0], 1.0),
            )
        },
        Case {
            limit_expected: Some("rays along the face keep the face's distance (0.05) and crawl"),
            ..case(
                "grazing box face",
                "a long box seen along its face",
                "box3(vec3(1.0, 1.0, 10.0))",
                camera([1.05, 0.0, -15.0], [1.05, 0.0, 0.0], 1.0),
            )
        },
        case(
            "thin shell",
            "a sphere's shell 0.002 thick (onion 0.001)",
            "sphere(1.0).onion(0.001)",
            Camera::default(),
        ),
        case(
            "twist",
            "a box twisted 3 radians per unit (not a distance bound)",
            "box3(vec3(0.3, 1.0, 0.3)).twist(3.0)",
            camera([0.0, 0.5, -3.0], [0.0, 0.0, 0.0], 1.0),
        ),
        case(
            "bend",
            "a bar bent by 1 radian per unit (not a bound)",
            "box3(vec3(1.0, 0.1, 0.2)).bend(1.0)",
            Camera::default(),
        ),
        case(
            "displace",
            "a sphere displaced by 0.1 sin(10 x) sin(10 y) sin(10 z) (not a bound)",
            "sphere(1.0).displace(0.1, 10.0)",
            Camera::default(),
        ),
        case(
            "non-uniform scale",
            "a sphere scaled by (4, 0.25, 1)",
            "sphere(1.0).scale3(vec3(4.0, 0.25, 1.0))",
            camera([0.0, 1.0, -6.0], [0.0, 0.0, 0.0], 1.0),
        ),
        case(
            "inside a solid",
            "the camera inside a sphere of radius 5: a hit at t = 0",
            "sphere(5.0)",
            Camera::default(),
        ),
        Case {
            max_dist: 20000.0,
            ..case(
                "far object",
                "a sphere of radius 1000 at distance 10^4 (maximum distance 2 10^4)",
                "sphere(1000.0).translate(vec3(0.0, 0.0, 10000.0))",
                Camera::default(),
            )
        },
        offset("offset 10^6", 1e6, false),
        offset("offset 10^6, rebased", 1e6, true),
        case(
            "tiny object",
            "a sphere of radius 10^-4, seen from 10^-3",
            "sphere(0.0001)",
            camera([0.0, 0.0, -0.001], [0.0, 0.0, 0.0], 1.0),
        ),
        case(
            "empty",
            "empty(): nothing to hit",
            "empty()",
            Camera::default(),
        ),
        Case {
            limit_expected: Some(
                "the field stays at 0.0015, above epsilon, for the horizontal rays: they approach the plane's height without reaching it",
            ),
            ..case(
                "approach without reaching",
                "a plane 0.0015 below rays running parallel to it",
                "plane(vec3(0.0, 1.0, 0.0), 0.0)",
                camera([0.0, 0.0015, -3.0], [0.0, 0.0015, 0.0], 1.0),
            )
        },
        Case {
            size: (64, 48),
            ..case(
                "1,000-deep chain",
                "a sphere with 1,000 small spheres subtracted one after another",
                chain,
                Camera::default(),
            )
        },
        case(
            "large smooth blend",
            "smooth_union with k = 5 of two small spheres",
            "smooth_union(5.0, sphere(0.5), sphere(0.5).translate(vec3(2.0, 0.0, 0.0)))",
            camera([1.0, 0.0, -5.0], [1.0, 0.0, 0.0], 1.0),
        ),
        case(
            "degenerate parameters",
            "a box 10^-5 thick, a capsule of zero length, a cylinder 10^-5 high",
            "box3(vec3(1.0, 0.00001, 1.0)).translate(vec3(-1.2, 0.0, 0.0)) | capsule(vec3(0.0, 0.0, 0.0), vec3(0.0, 0.0, 0.0), 0.3).translate(vec3(1.0, 0.0, 0.0)) | cylinder(0.5, 0.00001).translate(vec3(0.0, 0.8, 0.0))",
            camera([0.0, 1.0, -3.0], [0.0, 0.0, 0.0], 1.0),
        ),
    ]
}
