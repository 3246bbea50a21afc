//! Orbit, pan and zoom around the camera's look-at point, starting from the scene's camera.

use glam::Vec3;
use sdf_runtime::dsl::Camera;

/// The camera as the mouse moves it: angles around the look-at point, and the distance.
///
/// The camera the window starts with is kept exactly as the scene (or `--camera`) gives it
/// until the first move, so the first picture is the one `sdf render` draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orbit {
    pub camera: Camera,
}

/// Radians of orbit per pixel dragged.
const RADIANS_PER_PIXEL: f32 = 0.01;
/// The camera stays this far (radians) from looking straight up or down, where the
/// chapter's camera, built on the world's up, has no defined right.
const POLE: f32 = 0.02;

impl Orbit {
    pub fn new(camera: Camera) -> Orbit {
        Orbit { camera }
    }

    /// The offset from the look-at point as (distance, yaw, pitch).
    fn angles(&self) -> (f32, f32, f32) {
        let offset = self.camera.position - self.camera.look_at;
        let distance = offset.length();
        let yaw = offset.x.atan2(offset.z);
        let pitch = (offset.y / distance).clamp(-1.0, 1.0).asin();
        (distance, yaw, pitch)
    }

    fn place(&mut self, distance: f32, yaw: f32, pitch: f32) {
        let limit = std::f32::consts::FRAC_PI_2 - POLE;
        let pitch = pitch.clamp(-limit, limit);
        let offset = Vec3::new(
            pitch.cos() * yaw.sin(),
            pitch.sin(),
            pitch.cos() * yaw.cos(),
        ) * distance;
        self.camera.position = self.camera.look_at + offset;
    }

    /// Turns the camera around the look-at point by a drag of (dx, dy) pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        let (distance, yaw, pitch) = self.angles();
        self.place(
            distance,
            yaw - dx * RADIANS_PER_PIXEL,
            pitch + dy * RADIANS_PER_PIXEL,
        );
    }

    /// Moves the camera and its look-at point so that the point under the mouse follows a
    /// drag of (dx, dy) pixels in a picture `height` pixels high.
    pub fn pan(&mut self, dx: f32, dy: f32, height: u32) {
        let forward = (self.camera.look_at - self.camera.position).normalize();
        let right = Vec3::Y.cross(forward).normalize_or_zero();
        let up = forward.cross(right);
        let (distance, _, _) = self.angles();
        // The chapter's camera: a pixel spans 1 / (height * zoom) at distance 1.
        let per_pixel = distance / (height.max(1) as f32 * self.camera.zoom.max(1e-3));
        let shift = (-dx * right + dy * up) * per_pixel;
        self.camera.position += shift;
        self.camera.look_at += shift;
    }

    /// Moves the camera towards the look-at point (positive `lines`) or away.
    pub fn zoom(&mut self, lines: f32) {
        let (distance, yaw, pitch) = self.angles();
        let distance = (distance * 0.9f32.powf(lines)).clamp(1e-3, 1e4);
        self.place(distance, yaw, pitch);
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
        let mut orbit = Orbit::new(camera());
        let before = orbit.camera.position.length();
        orbit.orbit(40.0, -25.0);
        assert!((orbit.camera.position.length() - before).abs() < 1e-5);
        assert_eq!(orbit.camera.look_at, Vec3::ZERO);
        assert!(orbit.camera.position.distance(camera().position) > 0.1);
    }

    #[test]
    fn orbit_stops_short_of_the_pole() {
        let mut orbit = Orbit::new(camera());
        orbit.orbit(0.0, 1e4);
        let up = (orbit.camera.position - orbit.camera.look_at).normalize();
        assert!(up.y < 1.0 - 1e-5, "{up}");
        assert!(orbit.camera.validate().is_ok());
    }

    #[test]
    fn zoom_moves_along_the_view_and_pan_moves_both_points() {
        let mut orbit = Orbit::new(camera());
        let d = orbit.camera.position.length();
        orbit.zoom(1.0);
        assert!((orbit.camera.position.length() - 0.9 * d).abs() < 1e-5);
        let before = orbit.camera;
        orbit.pan(10.0, 0.0, 600);
        let moved = orbit.camera.look_at - before.look_at;
        assert!(moved.length() > 0.0);
        assert!((orbit.camera.position - before.position - moved).length() < 1e-6);
        // A drag to the right moves the camera to its left (this camera's right is +x), so
        // the scene follows the mouse.
        assert!(moved.x < 0.0, "{moved}");
    }
}
