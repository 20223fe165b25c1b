//! Animation channels as key times and values, sampled at any time.

use glam::{Quat, Vec3, Vec4};

/// How a channel interpolates between keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear (slerp for rotations).
    Linear,
    /// The previous key's value until the next key.
    Step,
    /// Hermite curves; values hold (in-tangent, value, out-tangent) per key.
    CubicSpline,
}

/// One channel's keys: strictly increasing times and, per key, a value of
/// four components (translations leave the fourth at zero).
#[derive(Debug, Clone)]
pub struct Track {
    /// Key times in seconds.
    pub times: Vec<f64>,
    /// Values, one per key (three per key for cubic splines).
    pub values: Vec<Vec4>,
    /// The interpolation.
    pub interpolation: Interpolation,
    /// Whether values are rotations (normalized, slerped).
    pub rotation: bool,
}

impl Track {
    /// Checks the times (finite, increasing) and the number of values.
    pub fn check(&self) -> Result<(), String> {
        if self.times.is_empty() {
            return Err("a channel has no keys".into());
        }
        if self.times.iter().any(|t| !t.is_finite()) || self.values.iter().any(|v| !v.is_finite()) {
            return Err("a channel has a value that is not a finite number".into());
        }
        if self.times.windows(2).any(|w| w[1] <= w[0]) {
            return Err("a channel's key times do not increase".into());
        }
        let per_key = match self.interpolation {
            Interpolation::CubicSpline => 3,
            _ => 1,
        };
        if self.values.len() != per_key * self.times.len() {
            return Err(format!(
                "a channel has {} keys but {} values",
                self.times.len(),
                self.values.len()
            ));
        }
        Ok(())
    }

    /// The value at key `k`.
    fn key(&self, k: usize) -> Vec4 {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        }
    }

    /// The value at time `t`, clamped to the first and last keys.
    pub fn sample(&self, t: f64) -> Vec4 {
        let last = self.times.len() - 1;
        let next = self.times.partition_point(|&x| x <= t);
        if next == 0 {
            return self.finish(self.key(0));
        }
        if next > last {
            return self.finish(self.key(last));
        }
        let k = next - 1;
        let span = self.times[next] - self.times[k];
        let u = snap((t - self.times[k]) / span) as f32;
        let value = match self.interpolation {
            Interpolation::Step => self.key(k),
            Interpolation::Linear if self.rotation => slerp(self.key(k), self.key(next), u),
            Interpolation::Linear => self.key(k).lerp(self.key(next), u),
            Interpolation::CubicSpline => self.hermite(k, u, span as f32),
        };
        self.finish(value)
    }

    /// The cubic spline between keys `k` and `k + 1` at fraction `u`.
    fn hermite(&self, k: usize, u: f32, span: f32) -> Vec4 {
        let (p0, m0) = (self.values[3 * k + 1], self.values[3 * k + 2] * span);
        let (p1, m1) = (self.values[3 * k + 4], self.values[3 * k + 3] * span);
        let (u2, u3) = (u * u, u * u * u);
        p0 * (2.0 * u3 - 3.0 * u2 + 1.0)
            + m0 * (u3 - 2.0 * u2 + u)
            + p1 * (-2.0 * u3 + 3.0 * u2)
            + m1 * (u3 - u2)
    }

    /// Rotations come out as unit quaternions.
    fn finish(&self, v: Vec4) -> Vec4 {
        if !self.rotation {
            return v;
        }
        let length = v.length();
        if length > 1e-12 && length.is_finite() {
            v / length
        } else {
            Vec4::W
        }
    }
}

/// A fraction within a thousandth of a key is the key, so that frames
/// written at key times read back as the keys themselves (f32 key times of
/// a long clip are off by up to a few thousandths of a frame).
fn snap(u: f64) -> f64 {
    if u < 1e-3 {
        0.0
    } else if u > 1.0 - 1e-3 {
        1.0
    } else {
        u
    }
}

fn slerp(a: Vec4, b: Vec4, u: f32) -> Vec4 {
    let qa = Quat::from_vec4(a).normalize();
    let qb = Quat::from_vec4(b).normalize();
    Vec4::from(qa.slerp(qb, u))
}

/// The translation a sampled value holds.
#[must_use]
pub fn as_vec3(v: Vec4) -> Vec3 {
    v.truncate()
}

/// The rotation a sampled value holds.
#[must_use]
pub fn as_quat(v: Vec4) -> Quat {
    Quat::from_vec4(v)
}

/// The frame time of a set of tracks: the mean key interval of the track
/// with the most keys, snapped to a whole number of frames per second when
/// that moves its last key by less than a thousandth of a frame (so a BVH
/// frame time of 0.0083333 s stays as it is, and keys at k/120 s read as
/// 120 fps); 1/30 s when no track has two keys.
#[must_use]
pub fn frame_time(tracks: &[&Track]) -> f64 {
    let Some(densest) = tracks.iter().max_by_key(|t| t.times.len()) else {
        return 1.0 / 30.0;
    };
    let n = densest.times.len();
    if n < 2 {
        return 1.0 / 30.0;
    }
    let dt = (densest.times[n - 1] - densest.times[0]) / (n - 1) as f64;
    let whole = (1.0 / dt).round().max(1.0);
    let drift = (n - 1) as f64 * (1.0 / whole - dt);
    if drift.abs() < 1e-3 * dt {
        1.0 / whole
    } else {
        dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(interpolation: Interpolation) -> Track {
        Track {
            times: vec![0.0, 1.0],
            values: vec![Vec4::ZERO, Vec4::new(2.0, 0.0, 0.0, 0.0)],
            interpolation,
            rotation: false,
        }
    }

    #[test]
    fn linear_and_step_sampling() {
        assert_eq!(track(Interpolation::Linear).sample(0.25).x, 0.5);
        assert_eq!(track(Interpolation::Step).sample(0.75).x, 0.0);
        assert_eq!(track(Interpolation::Linear).sample(3.0).x, 2.0);
    }

    #[test]
    fn cubic_spline_with_zero_tangents_eases() {
        let t = Track {
            times: vec![0.0, 1.0],
            values: vec![
                Vec4::ZERO,
                Vec4::ZERO,
                Vec4::ZERO,
                Vec4::ZERO,
                Vec4::X,
                Vec4::ZERO,
            ],
            interpolation: Interpolation::CubicSpline,
            rotation: false,
        };
        assert!(t.check().is_ok());
        assert!((t.sample(0.5).x - 0.5).abs() < 1e-6);
        assert!(t.sample(0.25).x < 0.25);
    }

    #[test]
    fn frame_time_snaps_to_whole_fps() {
        let track = |dt: f64| Track {
            times: (0..3000)
                .map(|k| f64::from((k as f64 * dt) as f32))
                .collect(),
            values: vec![Vec4::ZERO; 3000],
            interpolation: Interpolation::Linear,
            rotation: false,
        };
        assert_eq!(frame_time(&[&track(1.0 / 120.0)]), 1.0 / 120.0);
        let kept = frame_time(&[&track(0.0083333)]);
        assert!((kept - 0.0083333).abs() < 1e-9, "{kept}");
    }
}
