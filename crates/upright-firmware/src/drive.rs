//! Force → PWM duty for a voltage-driven DC drive, as the simulated chair's firmware makes it.
//!
//! A PWM H-bridge sets the motor's *voltage*, not its torque: at duty `d` the current is
//! `(d V − ke N ω_rel)/R`, so the same duty gives less force as the wheel speeds up (back-EMF)
//! and as the battery sags. [`Duty`](crate::Duty), linear in force, ignores both. On the
//! chair's drive (`calibrated::design_drive_params`, a full 25.2 V pack behind 0.04 Ω) with full
//! duty taken as 600 N, it gives 382 N for 100 N asked at a standstill and the driver's current
//! limit (739 N) for anything from 200 N up; rolling at 1 m/s relative to the chair, 16 N for
//! 300 N asked, and for 100 N asked it brakes with the full 739 N. [`DriveModel`]
//! inverts the motor instead: the current for the force, clamped to the driver's limit, then the
//! voltage that drives it against the back-EMF of the wheel's speed relative to the chair, over
//! the measured bus voltage. It is the same inversion as the plant model's
//! `upright_plant::Drivetrain::force_to_duty`, which the simulator's firmware uses; this crate
//! may not depend on the plant, so a test checks the two agree.

use crate::step::positive;
use crate::LoopConfigError;
use upright_num::Real;

/// The drive's constants, SI (per motor, `motors` identical ones sharing the load).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveParams {
    /// Torque constant `kt`, N·m/A.
    pub torque_constant_nm_a: f64,
    /// Back-EMF constant `ke`, V·s/rad.
    pub back_emf_v_s_rad: f64,
    /// Winding resistance, Ω.
    pub resistance_ohm: f64,
    /// Gear ratio (motor revolutions per wheel revolution).
    pub gear_ratio: f64,
    /// Gearbox efficiency in (0, 1].
    pub efficiency: f64,
    /// The driver's current limit per motor, A.
    pub current_limit_a: f64,
    /// Motors driving the wheel pair.
    pub motors: u32,
    /// Wheel radius, m.
    pub wheel_radius_m: f64,
    /// Bus voltage assumed while none has been measured, V.
    pub nominal_bus_v: f64,
    /// Smallest plausible bus voltage, V: a reading below it is taken for a failed divider or
    /// converter (it would make every duty full), and the nominal voltage is used instead.
    pub min_bus_v: f64,
    /// Largest plausible bus voltage, V: a reading beyond it is not used either.
    pub max_bus_v: f64,
}

impl DriveParams {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), LoopConfigError> {
        positive(self.torque_constant_nm_a, "drive.torque_constant_nm_a")?;
        positive(self.back_emf_v_s_rad, "drive.back_emf_v_s_rad")?;
        positive(self.resistance_ohm, "drive.resistance_ohm")?;
        positive(self.gear_ratio, "drive.gear_ratio")?;
        positive(self.current_limit_a, "drive.current_limit_a")?;
        positive(self.wheel_radius_m, "drive.wheel_radius_m")?;
        positive(self.nominal_bus_v, "drive.nominal_bus_v")?;
        positive(self.min_bus_v, "drive.min_bus_v")?;
        positive(self.max_bus_v, "drive.max_bus_v")?;
        if !(self.min_bus_v <= self.nominal_bus_v && self.nominal_bus_v <= self.max_bus_v) {
            return Err(LoopConfigError::Parameter(
                "drive.nominal_bus_v (within min_bus_v..=max_bus_v)",
            ));
        }
        if !(self.efficiency.is_finite() && self.efficiency > 0.0 && self.efficiency <= 1.0) {
            return Err(LoopConfigError::Parameter("drive.efficiency (0, 1]"));
        }
        if self.motors == 0 {
            return Err(LoopConfigError::Parameter("drive.motors"));
        }
        Ok(())
    }
}

/// The inversion of a voltage-driven DC drive (module docs), in the working precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveModel<T> {
    kt: T,
    ke: T,
    resistance: T,
    gear_ratio: T,
    efficiency: T,
    current_limit: T,
    motors: T,
    wheel_radius: T,
    nominal_bus: T,
    min_bus: T,
    max_bus: T,
}

impl<T: Real> DriveModel<T> {
    /// The model of validated constants.
    pub fn new(p: &DriveParams) -> Result<Self, LoopConfigError> {
        p.validate()?;
        let c = T::from_f64;
        Ok(Self {
            kt: c(p.torque_constant_nm_a),
            ke: c(p.back_emf_v_s_rad),
            resistance: c(p.resistance_ohm),
            gear_ratio: c(p.gear_ratio),
            efficiency: c(p.efficiency),
            current_limit: c(p.current_limit_a),
            motors: c(f64::from(p.motors)),
            wheel_radius: c(p.wheel_radius_m),
            nominal_bus: c(p.nominal_bus_v),
            min_bus: c(p.min_bus_v),
            max_bus: c(p.max_bus_v),
        })
    }

    /// The bus voltage to divide by: a finite reading in [`min_bus_v`, `max_bus_v`], else the
    /// nominal. (A repeated sample is used as it is: the bus changes slowly.)
    #[inline]
    pub fn bus_or_nominal(&self, reading: Option<T>) -> T {
        match reading {
            Some(v) if v.is_finite() && v >= self.min_bus && v <= self.max_bus => v,
            _ => self.nominal_bus,
        }
    }

    /// The duty in [−1, 1] that makes the wheels push with `force` N while they turn at
    /// `wheel_rate` rad/s relative to the chair, on a bus at `bus_voltage` V. A non-finite input
    /// gives 0.
    #[inline]
    pub fn duty(&self, force: T, wheel_rate: T, bus_voltage: T) -> T {
        if !(force.is_finite() && wheel_rate.is_finite() && bus_voltage.is_finite()) {
            return T::ZERO;
        }
        // Motoring, the gears lose (1 − η) of what reaches the wheel; back-driven, they add to
        // the braking torque.
        let eta = if force * wheel_rate >= T::ZERO {
            self.efficiency
        } else {
            T::ONE / self.efficiency
        };
        let torque = force * self.wheel_radius;
        let i = (torque / (self.motors * self.gear_ratio * self.kt * eta))
            .clamp_to(-self.current_limit, self.current_limit);
        let v = self.resistance * i + self.ke * self.gear_ratio * wheel_rate;
        if bus_voltage <= T::ZERO {
            return if force < T::ZERO { -T::ONE } else { T::ONE };
        }
        (v / bus_voltage).clamp_to(-T::ONE, T::ONE)
    }

    /// [`duty`](Self::duty) as the signed command of [`crate::MotorDrive::set`], rounded to
    /// nearest.
    #[inline]
    pub fn duty_command(&self, force: T, wheel_rate: T, bus_voltage: T) -> i16 {
        let full = T::from_f64(f64::from(crate::DUTY_FULL_SCALE));
        let d = self.duty(force, wheel_rate, bus_voltage) * full;
        let rounded = if d >= T::ZERO {
            d + T::HALF
        } else {
            d - T::HALF
        };
        // Within ±DUTY_FULL_SCALE + ½ by the clamp; `as` from f32 truncates toward zero and
        // saturates (NaN → 0).
        #[allow(clippy::as_conversions)]
        let duty = rounded.to_f32() as i16;
        duty
    }
}
