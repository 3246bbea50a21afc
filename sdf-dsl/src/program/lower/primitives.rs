//! The primitives: each one's formula, argument checks and facts (exactness, a box, its
//! symmetries), after Inigo Quilez's catalogue.

use std::f64::consts::FRAC_PI_2;

use glam::DVec3;

use super::super::Id;
use super::super::analysis::{Aabb, Exactness, ShapeInfo};
use super::super::expr::E;
use super::{EMPTY_DISTANCE, LowerError, LowerErrorKind, Lowered, Lowerer, error, out_of_range};
use crate::shape::{Shape, ShapeOp};

impl<'c> Lowerer<'c> {
    /// Lowers a primitive.
    pub(super) fn leaf(&mut self, s: &Shape, p: Id) -> Result<Lowered, LowerError> {
        let cx = self.cx;
        let op = s.op();
        let p = self.e(p);
        use Exactness::{Bound, Exact};
        use ShapeOp::*;
        const ALL: [bool; 3] = [true; 3];
        const XZ: [bool; 3] = [true, false, true];
        let sym = Aabb::symmetric;
        let (dist, info) = match op {
            Empty => (
                cx.c(EMPTY_DISTANCE),
                ShapeInfo {
                    lipschitz: 0.0,
                    ..ShapeInfo::primitive(Bound, Some(Aabb::EMPTY), ALL)
                },
            ),
            Sphere { r } => {
                let (r, rv) = self.arg(r)?;
                let rv = rv.hi;
                (
                    p.length() - r,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::splat(rv))), ALL),
                )
            }
            Box3 { half } => {
                let (b, bv) = self.arg3(half)?;
                let bv = bv.max;
                let q = p.abs() - b;
                let d = q.max(0.0).length() + q.max_comp().min(0.0);
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            RoundBox { half, r } => {
                let (b, bv) = self.arg3(half)?;
                let (r, rv) = self.arg(r)?;
                // Over the parameters' ranges: the largest radius against the smallest extent.
                let (rv, bv) = (rv.hi, bv);
                if rv > bv.min.min_element() {
                    return Err(error(
                        LowerErrorKind::OutOfRange,
                        s.span(),
                        format!(
                            "the rounding radius {rv} of `round_box` exceeds its smallest half-extent {}",
                            bv.min.min_element()
                        ),
                    ));
                }
                let bv = bv.max;
                let q = p.abs() - b + r;
                let d = q.max(0.0).length() + q.max_comp().min(0.0) - r;
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            BoxFrame { half, e } => {
                let (b, bv) = self.arg3(half)?;
                let bv = bv.max;
                let (e, _) = self.arg(e)?;
                let p = p.abs() - b;
                let q = (p + e).abs() - e;
                let part = |v: E<'c>| v.max(0.0).length() + v.max_comp().min(0.0);
                let d = part(cx.vec3(p.x(), q.y(), q.z()))
                    .min(part(cx.vec3(q.x(), p.y(), q.z())))
                    .min(part(cx.vec3(q.x(), q.y(), p.z())));
                (d, ShapeInfo::primitive(Exact, Some(sym(bv)), ALL))
            }
            Torus { major, minor } => {
                let (ra, rav) = self.arg(major)?;
                let rav = rav.hi;
                let (rb, rbv) = self.arg(minor)?;
                let rbv = rbv.hi;
                let q = cx.vec2(p.xz().length() - ra, p.y());
                let b = DVec3::new(rav + rbv, rbv, rav + rbv);
                (
                    q.length() - rb,
                    ShapeInfo::primitive(Exact, Some(sym(b)), ALL),
                )
            }
            CappedTorus {
                angle,
                major,
                minor,
            } => {
                let (a, _) = self.arg(angle)?;
                let (ra, rav) = self.arg(major)?;
                let rav = rav.hi;
                let (rb, rbv) = self.arg(minor)?;
                let rbv = rbv.hi;
                let (sx, sy) = (a.sin(), a.cos());
                let px = p.x().abs();
                let q = cx.vec3(px, p.y(), p.z());
                let sc = cx.vec2(sx, sy);
                // IQ's sqrt(p.p + ra^2 - 2 ra k), with the two choices of k written as the
                // squared distances they are (to the end circle's centre, and to the ring's
                // core): the same value without the cancellation near the core.
                let z2 = p.z() * p.z();
                let to_end = (q.xy() - sc * ra).dot2() + z2;
                let ring = q.xy().length() - ra;
                let to_core = ring * ring + z2;
                let d = cx.select((sy * px).gt(sx * p.y()), to_end, to_core).sqrt() - rb;
                let b = DVec3::new(rav + rbv, rav + rbv, rbv);
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(b)), [true, false, true]),
                )
            }
            Link {
                half_len,
                major,
                minor,
            } => {
                let (le, lev) = self.arg(half_len)?;
                let lev = lev.hi;
                let (r1, r1v) = self.arg(major)?;
                let r1v = r1v.hi;
                let (r2, r2v) = self.arg(minor)?;
                let r2v = r2v.hi;
                let q = cx.vec3(p.x(), (p.y().abs() - le).max(0.0), p.z());
                let d = cx.vec2(q.xy().length() - r1, q.z()).length() - r2;
                let b = DVec3::new(r1v + r2v, lev + r1v + r2v, r2v);
                (d, ShapeInfo::primitive(Exact, Some(sym(b)), ALL))
            }
            Cylinder { r, half_h } => {
                let (r, rv) = self.arg(r)?;
                let rv = rv.hi;
                let (h, hv) = self.arg(half_h)?;
                let hv = hv.hi;
                let d = cx.vec2(p.xz().length(), p.y()).abs() - cx.vec2(r, h);
                let dist = d.max_comp().min(0.0) + d.max(0.0).length();
                (
                    dist,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::new(rv, hv, rv))), ALL),
                )
            }
            InfiniteCylinder { r } => {
                let (r, _) = self.arg(r)?;
                (p.xz().length() - r, ShapeInfo::primitive(Exact, None, ALL))
            }
            Cone { angle, h } => {
                let (a, av) = self.arg(angle)?;
                let av = av.hi;
                if av >= FRAC_PI_2 {
                    let message = "the angle of `cone` must be below pi/2".to_string();
                    return Err(out_of_range(angle, message, av));
                }
                let (h, hv) = self.arg(h)?;
                let hv = hv.hi;
                let q = cx.vec2(h * (a.sin() / a.cos()), -h);
                let w = cx.vec2(p.xz().length(), p.y());
                let aa = w - q * (w.dot(q) / q.dot2()).clamp(0.0, 1.0);
                let bb = w - q * cx.vec2((w.x() / q.x()).clamp(0.0, 1.0), cx.c(1.0));
                let k = q.y().sign();
                let d = aa.dot2().min(bb.dot2());
                let sgn = (k * (w.x() * q.y() - w.y() * q.x())).max(k * (w.y() - q.y()));
                let base = hv * av.tan();
                let b = Aabb::new(DVec3::new(-base, -hv, -base), DVec3::new(base, 0.0, base));
                (
                    d.sqrt() * sgn.sign(),
                    ShapeInfo::primitive(Exact, Some(b), XZ),
                )
            }
            CappedCone {
                half_h,
                r_bottom,
                r_top,
            } => {
                let (h, hv) = self.arg(half_h)?;
                let hv = hv.hi;
                let (r1, r1v) = self.arg(r_bottom)?;
                let r1v = r1v.hi;
                let (r2, r2v) = self.arg(r_top)?;
                let r2v = r2v.hi;
                let q = cx.vec2(p.xz().length(), p.y());
                let k1 = cx.vec2(r2, h);
                let k2 = cx.vec2(r2 - r1, 2.0 * h);
                let rr = cx.select(q.y().lt(0.0), r1, r2);
                let ca = cx.vec2(q.x() - q.x().min(rr), q.y().abs() - h);
                let cb = q - k1 + k2 * ((k1 - q).dot(k2) / k2.dot2()).clamp(0.0, 1.0);
                let inside = cb.x().max(ca.y()).lt(0.0);
                let sgn = cx.select(inside, cx.c(-1.0), cx.c(1.0));
                let d = sgn * ca.dot2().min(cb.dot2()).sqrt();
                let rm = r1v.max(r2v);
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::new(rm, hv, rm))), XZ),
                )
            }
            RoundCone { r_bottom, r_top, h } => {
                let (r1, r1v) = self.arg(r_bottom)?;
                let (r2, r2v) = self.arg(r_top)?;
                let (h, hv) = self.arg(h)?;
                // The widest gap between the radii against the smallest height.
                let gap = (r1v.hi - r2v.lo).max(r2v.hi - r1v.lo);
                if gap >= hv.lo {
                    let message = if [r1v, r2v, hv].iter().all(|v| v.lo == v.hi) {
                        format!(
                            "`round_cone` needs |r_bottom - r_top| < h, got |{} - {}| >= {}",
                            r1v.lo, r2v.lo, hv.lo
                        )
                    } else {
                        format!(
                            "`round_cone` needs |r_bottom - r_top| < h for every value of its parameters, but the gap reaches {gap} and h falls to {}",
                            hv.lo
                        )
                    };
                    return Err(error(LowerErrorKind::OutOfRange, s.span(), message));
                }
                let (r1v, r2v, hv) = (r1v.hi, r2v.hi, hv.hi);
                let b = (r1 - r2) / h;
                let a = (1.0 - b * b).sqrt();
                let q = cx.vec2(p.xz().length(), p.y());
                let k = q.dot(cx.vec2(-b, a));
                let side = q.dot(cx.vec2(a, b)) - r1;
                let top = (q - cx.vec2(cx.c(0.0), h)).length() - r2;
                let bottom = q.length() - r1;
                let d = cx.select(k.lt(0.0), bottom, cx.select(k.gt(a * h), top, side));
                let rm = r1v.max(r2v);
                let bx = Aabb::new(DVec3::new(-rm, -r1v, -rm), DVec3::new(rm, hv + r2v, rm));
                (d, ShapeInfo::primitive(Exact, Some(bx), XZ))
            }
            Plane { normal, offset } => {
                let n = self.arg3(normal)?.0;
                let (h, _) = self.arg(offset)?;
                let n = n / n.length();
                (p.dot(n) + h, ShapeInfo::primitive(Exact, None, [false; 3]))
            }
            HexPrism { size } => {
                let (h, hv) = self.arg2(size)?;
                let hv = hv.map(|v| v.hi);
                let (kx, ky, kz) = (-0.866_025_4_f32, 0.5_f32, 0.577_350_27_f32);
                let p = p.abs();
                let kxy = cx.vec2(cx.c(kx), cx.c(ky));
                let pxy = p.xy() - kxy * (2.0 * kxy.dot(p.xy()).min(0.0));
                let hx = h.x();
                let dx = (pxy - cx.vec2(pxy.x().clamp(-kz * hx, kz * hx), hx)).length()
                    * (pxy.y() - hx).sign();
                let d = cx.vec2(dx, p.z() - h.y());
                let dist = d.max_comp().min(0.0) + d.max(0.0).length();
                let b = DVec3::new(hv[0] * 2.0 / 3f64.sqrt(), hv[0], hv[1]);
                (dist, ShapeInfo::primitive(Exact, Some(sym(b)), ALL))
            }
            TriPrism { size } => {
                let (h, hv) = self.arg2(size)?;
                let hv = hv.map(|v| v.hi);
                let q = p.abs();
                let d = (q.z() - h.y())
                    .max((q.x() * 0.866_025_f32 + p.y() * 0.5).max(-p.y()) - h.x() * 0.5);
                let b = Aabb::new(
                    DVec3::new(-0.866_025 * hv[0], -0.5 * hv[0], -hv[1]),
                    DVec3::new(0.866_025 * hv[0], hv[0], hv[1]),
                );
                let info = ShapeInfo {
                    growth: 0.4,
                    ..ShapeInfo::primitive(Bound, Some(b), XZ)
                };
                (d, info)
            }
            Capsule { a, b, r } => {
                let (a, av) = self.arg3(a)?;
                let (b, bv) = self.arg3(b)?;
                let (r, rv) = self.arg(r)?;
                let (pa, ba) = (p - a, b - a);
                // A zero-length capsule is a sphere: the guard keeps h at 0 there.
                let h = (pa.dot(ba) / ba.dot2().max(crate::program::TINY)).clamp(0.0, 1.0);
                let d = (pa - ba * h).length() - r;
                let bx = av.hull(bv).expand(rv.hi);
                (d, ShapeInfo::primitive(Exact, Some(bx), [false; 3]))
            }
            Ellipsoid { radii } => {
                let (r, rv) = self.arg3(radii)?;
                // (|p / r| - 1) min(r): 1-Lipschitz, hence a bound (see the analysis notes).
                let d = ((p / r).length() - 1.0) * r.min_comp();
                let info = ShapeInfo {
                    growth: rv.min.min_element() / rv.max.max_element(),
                    ..ShapeInfo::primitive(Bound, Some(sym(rv.max)), ALL)
                };
                (d, info)
            }
            Octahedron { s: size } => {
                let (sz, sv) = self.arg(size)?;
                let sv = sv.hi;
                let p = p.abs();
                let m = p.x() + p.y() + p.z() - sz;
                let tail = |q: E<'c>| {
                    let k = (0.5 * (q.z() - q.y() + sz)).clamp(0.0, sz);
                    cx.vec3(q.x(), q.y() - sz + k, q.z() - k).length()
                };
                let (x, y, z) = (p.x(), p.y(), p.z());
                let dx = tail(p);
                let dy = tail(cx.vec3(y, z, x));
                let dz = tail(cx.vec3(z, x, y));
                let flat = m * 0.577_350_27_f32;
                let d = cx.select(
                    (3.0 * x).lt(m),
                    dx,
                    cx.select((3.0 * y).lt(m), dy, cx.select((3.0 * z).lt(m), dz, flat)),
                );
                (
                    d,
                    ShapeInfo::primitive(Exact, Some(sym(DVec3::splat(sv))), ALL),
                )
            }
            Pyramid { h } => {
                let (h, hv) = self.arg(h)?;
                let hv = hv.hi;
                let m2 = h * h + 0.25;
                let (ax, az) = (p.x().abs(), p.z().abs());
                let swap = az.gt(ax);
                let (px, pz) = (cx.select(swap, az, ax) - 0.5, cx.select(swap, ax, az) - 0.5);
                let py = p.y();
                let q = cx.vec3(pz, h * py - 0.5 * px, h * px + 0.5 * py);
                let sv = (-q.x()).max(0.0);
                let t = ((q.y() - 0.5 * pz) / (m2 + 0.25)).clamp(0.0, 1.0);
                let a = m2 * (q.x() + sv) * (q.x() + sv) + q.y() * q.y();
                let b = m2 * (q.x() + 0.5 * t) * (q.x() + 0.5 * t)
                    + (q.y() - m2 * t) * (q.y() - m2 * t);
                let d2 = cx.select(
                    q.y().min(-q.x() * m2 - q.y() * 0.5).gt(0.0),
                    cx.c(0.0),
                    a.min(b),
                );
                // IQ's formula measures to the four faces only (its sign is
                // sign(max(q.z, -p.y)), which is sign(q.z) wherever p.y >= 0). Below the base
                // plane the nearest point of the solid is on the base square (the solid
                // projects into it), and inside, the base bounds the depth: add both.
                let faces = ((d2 + q.z() * q.z()) / m2).sqrt() * q.z().sign();
                let base = cx
                    .vec3((ax - 0.5).max(0.0), py, (az - 0.5).max(0.0))
                    .length();
                let d = cx.select(py.lt(0.0), base, faces.max(-py));
                let bx = Aabb::new(DVec3::new(-0.5, 0.0, -0.5), DVec3::new(0.5, hv, 0.5));
                (d, ShapeInfo::primitive(Exact, Some(bx), XZ))
            }
            _ => return Err(Self::malformed(s, "at least one shape")),
        };
        Ok(Lowered {
            dist: dist.id,
            color: self.white(),
            info,
        })
    }
}
