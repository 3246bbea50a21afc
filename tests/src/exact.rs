//! Exact ray intersections of a few primitives, in f64: the truth that marchers and the
//! accuracy reference are held to.

use glam::DVec3;

/// The nearest entry of the ray `ro + t rd` into a primitive, with the outward normal there.
pub type Exact = Box<dyn Fn(DVec3, DVec3) -> Option<(f64, DVec3)>>;

/// The sphere of radius `r` about `c`.
pub fn sphere(c: DVec3, r: f64) -> Exact {
    Box::new(move |ro, rd| {
        let oc = ro - c;
        let b = oc.dot(rd);
        let disc = b * b - (oc.length_squared() - r * r);
        (disc >= 0.0).then(|| {
            let t = -b - disc.sqrt();
            (t, (oc + rd * t).normalize())
        })
    })
}

/// The axis-aligned cube of half-side `half` about `c`, entered from outside.
pub fn cube(c: DVec3, half: f64) -> Exact {
    Box::new(move |ro, rd| {
        let (mut near, mut far, mut axis) = (f64::NEG_INFINITY, f64::INFINITY, 0);
        for i in 0..3 {
            let t1 = (c[i] - half - ro[i]) / rd[i];
            let t2 = (c[i] + half - ro[i]) / rd[i];
            if t1.min(t2) > near {
                near = t1.min(t2);
                axis = i;
            }
            far = far.min(t1.max(t2));
        }
        (near <= far && near > 0.0).then(|| {
            let mut n = DVec3::ZERO;
            n[axis] = -rd[axis].signum();
            (near, n)
        })
    })
}

/// The plane y = `height`, seen from above.
pub fn floor(height: f64) -> Exact {
    Box::new(move |ro, rd| {
        let t = (height - ro.y) / rd.y;
        (t > 0.0).then_some((t, DVec3::Y))
    })
}

/// The nearest root of a union of primitives the ray starts outside of.
pub fn nearest(parts: &[Exact], ro: DVec3, rd: DVec3) -> Option<(f64, DVec3)> {
    parts
        .iter()
        .filter_map(|p| p(ro, rd))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}
