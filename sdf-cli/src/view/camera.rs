//! Orbit, pan and zoom around the camera's look-at point, starting from the scene's camera.

use glam::Vec3;
use sdf_runtime::dsl::Camera;

/// A camera as the mouse moves it: angles around the look-at point, and the distance.
///
/// Only a move changes the camera, so the one the window starts with stays exactly as the
/// scene (or `--camera`) gives it until then, and the first picture is the one `sdf render`
/// draws.
pub trait Orbit {
    /// Turns the camera around the look-at point by a drag of (dx, dy) pixels.
    fn orbit(&mut self, dx: f32, dy: f32);
    /// Moves the camera and its look-at point so that the point under the mouse follows a
    /// drag of (dx, dy) pixels in a picture `height` pixels high.
    fn pan(&mut self, dx: f32, dy: f32, height: u32);
    /// Moves the camera towards the look-at point (positive `lines`) or away.
    fn zoom(&mut self, lines: f32);
}

/// Radians of orbit per pixel dragged.
const RADIANS_PER_PIXEL: f32 = 0.01;
/// The camera stays this far (radians) from looking straight up or down, where the
/// chapter's camera, built on the world's up, has no defined right.
const POLE: f32 = 0.02;

/// The offset from the look-at point as (distance, yaw, pitch).
fn angles(c: &Camera) -> (f32, f32, f32) {
    let offset = c.position - c.look_at;
    let distance = offset.length();
    let yaw = offset.x.atan2(offset.z);
    let pitch = (offset.y / distance).clamp(-1.0, 1.0).asin();
    (distance, yaw, pitch)
}

fn place(c: &mut Camera, distance: f32, yaw: f32, pitch: f32) {
    let limit = std::f32::consts::FRAC_PI_2 - POLE;
    let pitch = pitch.clamp(-limit, limit);
    let offset = Vec3::new(
        pitch.cos() * yaw.sin(),
        pitch.sin(),
        pitch.cos() * yaw.cos(),
    ) * distance;
    c.position = c.look_at + offset;
}

impl Orbit for Camera {
    fn orbit(&mut self, dx: f32, dy: f32) {
        let (distance, yaw, pitch) = angles(self);
        place(
            self,
            distance,
            yaw - dx * RADIANS_PER_PIXEL,
            pitch + dy * RADIANS_PER_PIXEL,
        );
    }

    fn pan(&mut self, dx: f32, dy: f32, height: u32) {
        let forward = (self.look_at - self.position).normalize();
        let right = Vec3::Y.cross(forward).normalize_or_zero();
        let up = forward.cross(right);
        let (distance, _, _) = angles(self);
        // The chapter's camera: a pixel spans 1 / (height * zoom) at distance 1.
        let per_pixel = distance / (height.max(1) as f32 * self.zoom.max(1e-3));
        let shift = (-dx * right + dy * up) * per_pixel;
        self.position += shift;
        self.look_at += shift;
    }

    fn zoom(&mut self, lines: f32) {
        let (distance, yaw, pitch) = angles(self);
        let distance = (distance * 0.9f32.powf(lines)).clamp(1e-3, 1e4);
        place(self, distance, yaw, pitch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera {
            position: Vec3::new(0.0, 1.0, -3.0),
            look_at: Vec3::ZERO,
            zoom: 1.0,
        }
    }

    #[test]
    fn orbit_keeps_the_distance_and_the_look_at_point() {
        let mut c = camera();
        let before = c.position.length();
        c.orbit(40.0, -25.0);
        assert!((c.position.length() - before).abs() < 1e-5);
        assert_eq!(c.look_at, Vec3::ZERO);
        assert!(c.position.distance(camera().position) > 0.1);
    }

    #[test]
    fn orbit_stops_short_of_the_pole() {
        let mut c = camera();
        c.orbit(0.0, 1e4);
        let up = (c.position - c.look_at).normalize();
        assert!(up.y < 1.0 - 1e-5, "{up}");
        assert!(c.validate().is_ok());
    }

    #[test]
    fn zoom_moves_along_the_view_and_pan_moves_both_points() {
        let mut c = camera();
        let d = c.position.length();
        c.zoom(1.0);
        assert!((c.position.length() - 0.9 * d).abs() < 1e-5);
        let before = c;
        c.pan(10.0, 0.0, 600);
        let moved = c.look_at - before.look_at;
        assert!(moved.length() > 0.0);
        assert!((c.position - before.position - moved).length() < 1e-6);
        // A drag to the right moves the camera to its left (this camera's right is +x), so
        // the scene follows the mouse.
        assert!(moved.x < 0.0, "{moved}");
    }
}
