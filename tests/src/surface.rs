//! An independent reference for distances: a dense sampling of a field's zero set.
//!
//! The zero set is found on a regular grid of spacing `h`: every grid edge whose ends have
//! opposite signs is bisected (in f64) to a surface point. Any surface point lies in a grid
//! cell the surface separates, and so within a cell diagonal (h √3) of a sample; hence for a
//! point p with true distance D, the distance to the nearest sample S satisfies
//! D <= S <= D + h √3. Only the field's zero set is used, never its values elsewhere.

use glam::DVec3;
use rayon::prelude::*;

pub struct Surface {
    pub points: Vec<DVec3>,
    pub spacing: f64,
    /// Samples bucketed on a coarse grid for quick nearest-point queries.
    buckets: std::collections::HashMap<(i64, i64, i64), Vec<DVec3>>,
    bucket: f64,
}

impl Surface {
    /// Samples the zero set of `f` in the box [lo, hi] with spacing `h`.
    pub fn sample(f: impl Fn(DVec3) -> f64 + Sync, lo: DVec3, hi: DVec3, h: f64) -> Surface {
        let n = ((hi - lo) / h).ceil().as_ivec3() + 1;
        let at = |i: i32, j: i32, k: i32| lo + DVec3::new(i as f64, j as f64, k as f64) * h;
        let values: Vec<Vec<f64>> = (0..n.z)
            .into_par_iter()
            .map(|k| {
                let mut slice = Vec::with_capacity((n.x * n.y) as usize);
                for j in 0..n.y {
                    for i in 0..n.x {
                        slice.push(f(at(i, j, k)));
                    }
                }
                slice
            })
            .collect();
        let value = |i: i32, j: i32, k: i32| values[k as usize][(j * n.x + i) as usize];
        let points: Vec<DVec3> = (0..n.z)
            .into_par_iter()
            .flat_map_iter(|k| {
                let mut found = Vec::new();
                for j in 0..n.y {
                    for i in 0..n.x {
                        let (a, fa) = (at(i, j, k), value(i, j, k));
                        for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                            let (i2, j2, k2) = (i + di, j + dj, k + dk);
                            if i2 >= n.x || j2 >= n.y || k2 >= n.z {
                                continue;
                            }
                            let fb = value(i2, j2, k2);
                            if (fa < 0.0) != (fb < 0.0) {
                                found.push(bisect(&f, a, at(i2, j2, k2), fa));
                            }
                        }
                    }
                }
                found
            })
            .collect();
        let bucket = 0.25;
        let mut buckets: std::collections::HashMap<(i64, i64, i64), Vec<DVec3>> =
            Default::default();
        for p in &points {
            buckets.entry(key(*p, bucket)).or_default().push(*p);
        }
        Surface {
            points,
            spacing: h,
            buckets,
            bucket,
        }
    }

    /// The largest amount by which [`Surface::distance`] can exceed the true distance.
    pub fn covering_radius(&self) -> f64 {
        self.spacing * 3f64.sqrt()
    }

    /// Distance from `p` to the nearest sample (infinite if there are none).
    pub fn distance(&self, p: DVec3) -> f64 {
        // Search growing shells of buckets until the best found is closer than the shell.
        let c = key(p, self.bucket);
        let mut best = f64::INFINITY;
        for r in 0..64i64 {
            if (r - 1) as f64 * self.bucket > best {
                break;
            }
            for dx in -r..=r {
                for dy in -r..=r {
                    for dz in -r..=r {
                        if dx.abs().max(dy.abs()).max(dz.abs()) != r {
                            continue;
                        }
                        if let Some(b) = self.buckets.get(&(c.0 + dx, c.1 + dy, c.2 + dz)) {
                            for q in b {
                                best = best.min(p.distance(*q));
                            }
                        }
                    }
                }
            }
        }
        if best.is_finite() {
            best
        } else {
            self.points
                .iter()
                .map(|q| p.distance(*q))
                .fold(f64::INFINITY, f64::min)
        }
    }
}

fn key(p: DVec3, size: f64) -> (i64, i64, i64) {
    let k = (p / size).floor();
    (k.x as i64, k.y as i64, k.z as i64)
}

fn bisect(f: &impl Fn(DVec3) -> f64, mut a: DVec3, mut b: DVec3, fa: f64) -> DVec3 {
    let inside_a = fa < 0.0;
    for _ in 0..48 {
        let m = (a + b) * 0.5;
        if (f(m) < 0.0) == inside_a {
            a = m;
        } else {
            b = m;
        }
    }
    (a + b) * 0.5
}
