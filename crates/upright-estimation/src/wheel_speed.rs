//! The wheel speed a balancing chair's firmware can trust while its tyres may slip.

use upright_num::Real;

/// Follows the encoders' wheel speed, but lets it change at no more than `max_accel`: the grip
/// caps a rolling chair's acceleration near μ g, while a wheel that spins or skids changes speed
/// tens of times faster, so a faster change is the wheel's, not the chair's. A reading that is
/// not a number (or a non-positive `dt`) leaves the speed where it was.
#[derive(Clone, Copy, Debug)]
pub struct WheelSpeedLimiter<T> {
    max_accel: T,
    speed: Option<T>,
}

impl<T: Real> WheelSpeedLimiter<T> {
    /// A limiter allowing `max_accel` (m/s², taken as |max_accel|; not finite = no limit).
    pub fn new(max_accel: T) -> Self {
        Self {
            max_accel: max_accel.abs(),
            speed: None,
        }
    }

    /// The trusted speed after a reading `raw` (m/s) taken `dt` s after the last; the first
    /// finite reading is taken as it is.
    pub fn update(&mut self, raw: T, dt: T) -> T {
        let next = match self.speed {
            _ if !raw.is_finite() => self.speed,
            None => Some(raw),
            Some(last) if !(dt.is_finite() && dt > T::ZERO) => Some(last),
            Some(_) if !self.max_accel.is_finite() => Some(raw),
            Some(last) => {
                let step = self.max_accel * dt;
                Some(last + (raw - last).clamp_to(-step, step))
            }
        };
        self.speed = next;
        next.unwrap_or(T::ZERO)
    }

    /// Forgets the last speed.
    pub fn reset(&mut self) {
        self.speed = None;
    }
}

/// One rate from a gyro with two outputs of one sensing element: the amplified one
/// (`amplified`, finer resolution, full scale `amplified_full_scale`) while it reads inside 98 %
/// of its full scale, else the wide one (`wide`). A balancing chair catching a hard start or shove
/// pitches beyond an amplified ±100 °/s (an empty chair caught from 16° on tile reaches
/// ≈ 170 °/s, simulated), and a clipped rate integrated by a gyro-trusting filter leaves the
/// estimate tens of degrees behind the chair. The LPR510AL's `4xOUT` and `OUT` are such a pair.
/// A non-finite amplified reading falls back on the wide one.
#[inline]
pub fn dual_range_rate<T: Real>(amplified: T, wide: T, amplified_full_scale: T) -> T {
    if amplified.abs() < T::from_f64(0.98) * amplified_full_scale {
        amplified
    } else {
        wide
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rolling_change_passes_and_a_spin_up_is_held_to_the_limit() {
        let dt = 1e-3;
        let mut l = WheelSpeedLimiter::new(9.81);
        assert_eq!(l.update(0.3, dt), 0.3);
        // 0.5 g: followed exactly.
        let mut v = 0.3;
        for _ in 0..100 {
            v += 0.5 * 9.81 * dt;
            assert!((l.update(v, dt) - v).abs() < 1e-12);
        }
        // A wheel spinning up at 60 g for 20 ms: the trusted speed rises at 1 g only.
        let start = v;
        let mut out = v;
        for _ in 0..20 {
            v += 60.0 * 9.81 * dt;
            out = l.update(v, dt);
        }
        assert!((out - (start + 20.0 * 9.81 * dt)).abs() < 1e-9, "{out}");
    }

    #[test]
    fn bad_readings_hold_the_speed() {
        let mut l = WheelSpeedLimiter::new(9.81);
        assert_eq!(l.update(f64::NAN, 1e-3), 0.0);
        assert_eq!(l.update(0.2, 1e-3), 0.2);
        assert_eq!(l.update(f64::NAN, 1e-3), 0.2);
        assert_eq!(l.update(f64::INFINITY, 1e-3), 0.2);
        assert_eq!(l.update(5.0, -1.0), 0.2);
        assert_eq!(l.update(5.0, f64::NAN), 0.2);
        l.reset();
        assert_eq!(l.update(5.0, 1e-3), 5.0);
        let mut open = WheelSpeedLimiter::new(f64::INFINITY);
        open.update(0.0, 1e-3);
        assert_eq!(open.update(5.0, 1e-3), 5.0);
    }

    #[test]
    fn the_wide_output_takes_over_where_the_amplified_one_clips() {
        let fs = 100.0f64.to_radians();
        // Inside: the amplified output, finer than the wide one.
        assert_eq!(dual_range_rate(1.5, 1.49, fs), 1.5);
        // At the rail (a clipped 170 °/s reads 100 °/s): the wide output's true rate.
        let true_rate = 170.0f64.to_radians();
        assert_eq!(dual_range_rate(fs, true_rate, fs), true_rate);
        assert_eq!(dual_range_rate(-fs, -true_rate, fs), -true_rate);
        assert_eq!(dual_range_rate(f64::NAN, 0.5, fs), 0.5);
    }
}
