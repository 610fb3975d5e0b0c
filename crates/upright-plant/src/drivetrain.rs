//! The drivetrain: two 24 V permanent-magnet DC motors behind PWM H-bridges, through gearboxes
//! to the rear wheels, fed by two 12 V lead-acid batteries in series.
//!
//! # Model
//!
//! Per motor, with duty `d ∈ [−1, 1]`, bus voltage `V`, motor shaft speed `ω_m = N ω_rel`
//! (`ω_rel` the wheel's rate relative to the chair body, which carries the motor's stator):
//!
//! ```text
//! i   = clamp((d V − ke ω_m) / R, ±I_max)          armature current (the driver limits it)
//! τ_w = n N kt i · η_eff                            torque of the n motors at the wheels
//! η_eff = η    when i ω_rel ≥ 0  (motoring: power flows motor → wheel, the gears lose (1−η))
//!       = 1/η  when i ω_rel < 0  (back-driven: power flows wheel → motor; the gear friction
//!                                 adds to the braking torque, so the wheel feels N kt i / η)
//! ```
//!
//! The winding inductance is neglected: a wheelchair motor's electrical time constant `L/R` is
//! ~1 ms or less (e.g. 0.2 mH / 0.23 Ω ≈ 0.87 ms; 0.2 mH is an assumed value), the PWM runs at
//! 16–20 kHz, and the control period is 1 ms, so a current step reaches ≈ 70 % within one
//! control period (95 % in ≈ 2.6 ms): a lag the model leaves out; the dynamics that matter
//! (mechanical pole ~28 s⁻¹ on the chair, back-EMF damping) are kept. The H-bridge is ideal
//! (no dead time or switching loss): the battery delivers `d·i` per motor.
//!
//! The battery (the `n_s` 12 V blocks in series) is an open-circuit voltage `E(SoC)` behind an
//! internal resistance `R_b`: `V = E − R_b i_b`, `i_b = n d i`. The loop `i ↔ V` is solved in
//! closed form for identical motors at the same duty:
//! `i = (d E − ke ω_m) / (R + n R_b d²)` (before the current limit). State of charge integrates
//! the battery current: `dSoC/dt = −i_b / (3600 C)`, no charge-acceptance loss.
//!
//! # Defaults and their sources
//!
//! [`MotorParams::WHEELCHAIR_24V`] is a 24 V, 250 W brushed PM wheelchair motor with a 1:24
//! gearbox and a 35 A driver; the motor's constants, their sources and the force → duty
//! inversion live in `upright_drive` (shared with the firmware, so the simulated chair and the
//! chip agree on what a duty means).
//!
//! [`BatteryParams::LEAD_ACID_2X12V`]: open-circuit voltage of a 12 V lead-acid block at rest,
//! 11.6 / 12.0 / 12.2 / 12.4 / 12.6 V at 0 / 25 / 50 / 75 / 100 % state of charge (a rule-of-thumb
//! table for flooded batteries, lists.ettus.com "usrp-users", which quotes Trojan only for
//! 12.73 V at full charge; a sealed AGM/gel block, as assumed here, reads ~0.1 V higher, and
//! 11.6 V for "empty" is lower than the usual 11.8–11.9 V: an **assumption** that errs towards a
//! weaker pack), piecewise linear in between; internal resistance 20 mΩ per block and 18 Ah
//! capacity (assumptions: a 12 V 18 Ah sealed lead-acid block, the size that fits the paper's
//! sliding battery platform; sealed lead-acid datasheets give 8 mΩ for 28 Ah (Panasonic
//! LC-XC1228P, fully charged, 25 °C) and 8.1 mΩ for 40 Ah (CSB GP12400), roughly inverse in
//! capacity, so 12–18 mΩ is expected at 18 Ah and 20 mΩ is the high, aged or part-discharged end).

use crate::{ParamError, ParamErrorReason};
pub use upright_drive::MotorParams;
use upright_num::Real;

/// A lead-acid battery pack: blocks in series with a piecewise-linear open-circuit voltage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BatteryParams<T> {
    /// Open-circuit voltage of one block (V) at state of charge 0, ¼, ½, ¾, 1.
    pub ocv_block_v: [T; 5],
    /// Blocks in series.
    pub blocks: u32,
    /// Internal resistance of the whole pack (Ω).
    pub internal_resistance: T,
    /// Capacity (A·h).
    pub capacity_ah: T,
}

impl BatteryParams<f64> {
    /// Two 12 V 18 Ah lead-acid blocks in series (module docs).
    pub const LEAD_ACID_2X12V: Self = Self {
        ocv_block_v: [11.6, 12.0, 12.2, 12.4, 12.6],
        blocks: 2,
        internal_resistance: 0.04,
        capacity_ah: 18.0,
    };
}

impl<T: Real> BatteryParams<T> {
    /// The pack's open-circuit voltage (V) at state of charge `soc` (clamped to [0, 1]).
    /// Monotone non-decreasing in `soc` when the table is.
    pub fn ocv(&self, soc: T) -> T {
        let s = soc.clamp_to(T::ZERO, T::ONE) * T::from_f64(4.0);
        let t = &self.ocv_block_v;
        // Segment by segment without indexing: [0,1), [1,2), [2,3), [3,4].
        let (lo, hi, base) = if s < T::ONE {
            (t[0], t[1], T::ZERO)
        } else if s < T::TWO {
            (t[1], t[2], T::ONE)
        } else if s < T::from_f64(3.0) {
            (t[2], t[3], T::TWO)
        } else {
            (t[3], t[4], T::from_f64(3.0))
        };
        let block = lo + (hi - lo) * (s - base);
        block * T::from_f64(f64::from(self.blocks))
    }

    /// Terminal voltage `OCV(soc) − i R_b` (V) at battery current `current` (A, discharge > 0).
    pub fn terminal_voltage(&self, soc: T, current: T) -> T {
        self.ocv(soc) - current * self.internal_resistance
    }

    /// The same parameters in another precision.
    pub fn cast<U: Real>(&self) -> BatteryParams<U> {
        let c = |x: T| U::from_f64(x.to_f64());
        BatteryParams {
            ocv_block_v: self.ocv_block_v.map(c),
            blocks: self.blocks,
            internal_resistance: c(self.internal_resistance),
            capacity_ah: c(self.capacity_ah),
        }
    }
}

/// Motors, gearboxes and battery, and whether the motors' reaction torque acts on the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drivetrain<T> {
    /// Each motor.
    pub motor: MotorParams<T>,
    /// The battery pack.
    pub battery: BatteryParams<T>,
    /// The motors are mounted on the chair (link 2): the torque they put on the wheels acts
    /// back on the body (`−τ` in the pitch equation) and the back-EMF sees the wheel's rate
    /// relative to the body. `true` on the real chair; `false` reproduces the paper's "pure
    /// axle force" (docs/model.md §2), with which, under no slip, u = τ/r enters exactly as in Eq. 6–7.
    pub reaction_torque: bool,
    /// The motors' spring-applied parking brakes.
    pub parking_brake: ParkingBrake<T>,
}

/// The motors' spring-applied electromagnetic parking brakes, which every powered wheelchair
/// has: their coils hold them released while the controller powers them, and springs apply
/// them when it does not, so the chair stops when power is removed (ISO 7176-14's requirement).
/// Between the wheel and the chair it is a friction torque opposing their relative rate,
/// regularised near standstill so the integrator sees no discontinuity:
/// `τ = −T · clamp(ω_rel / ω_slip, ±1)`. It only ever takes energy out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParkingBrake<T> {
    /// Applied (`false`: released by its powered coil).
    pub engaged: bool,
    /// The holding torque at the wheels, both brakes together, N·m.
    pub holding_torque_n_m: T,
    /// The relative wheel rate below which the torque is proportional to it, rad/s.
    pub slip_rad_s: T,
}

impl ParkingBrake<f64> {
    /// 96 N·m at the wheels: 2 N·m at each motor shaft (a common size for wheelchair-motor
    /// brakes) through the 1:24 gearbox. A 200 kg chair with its user on a 1:6 ramp (9.5°)
    /// needs 47 N·m; 96 N·m holds it with a factor of two. The slip speed, 2 rad/s at the wheel,
    /// keeps the regularised brake stable at the simulator's 1 ms step even on a sliding tyre
    /// (the wheel's own inertia, 0.025 kg m², against 48 N·m·s/rad: h·c/J = 1.9, within RK4's
    /// 2.8); above it the full torque acts.
    pub const WHEELCHAIR: Self = Self {
        engaged: false,
        holding_torque_n_m: 96.0,
        slip_rad_s: 2.0,
    };
}

impl<T: Real> ParkingBrake<T> {
    /// The same brake in another precision.
    pub fn cast<U: Real>(&self) -> ParkingBrake<U> {
        ParkingBrake {
            engaged: self.engaged,
            holding_torque_n_m: U::from_f64(self.holding_torque_n_m.to_f64()),
            slip_rad_s: U::from_f64(self.slip_rad_s.to_f64()),
        }
    }

    /// Its torque on the wheels at relative rate `wheel_rate`, N·m (0 when released).
    pub fn torque(&self, wheel_rate: T) -> T {
        let slips = matches!(
            self.slip_rad_s.partial_cmp(&T::ZERO),
            Some(core::cmp::Ordering::Greater)
        );
        if !self.engaged || !slips {
            return T::ZERO;
        }
        -self.holding_torque_n_m * (wheel_rate / self.slip_rad_s).clamp_to(-T::ONE, T::ONE)
    }
}

impl Drivetrain<f64> {
    /// The default wheelchair drivetrain (module docs), reaction torque on.
    pub const WHEELCHAIR: Self = Self {
        motor: MotorParams::WHEELCHAIR_24V,
        battery: BatteryParams::LEAD_ACID_2X12V,
        reaction_torque: true,
        parking_brake: ParkingBrake::WHEELCHAIR,
    };
}

impl<T: Real> Default for Drivetrain<T> {
    fn default() -> Self {
        Drivetrain::<f64>::WHEELCHAIR.cast()
    }
}

/// What the drivetrain does at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriveOutput<T> {
    /// Total torque on the wheels (N·m), positive rolling the chair towards +z.
    pub wheel_torque: T,
    /// Armature current of each motor (A).
    pub motor_current: T,
    /// Current drawn from the battery (A, discharge > 0).
    pub battery_current: T,
    /// Battery terminal (bus) voltage (V).
    pub bus_voltage: T,
    /// The driver's current limit was active.
    pub current_limited: bool,
}

impl<T: Real> Drivetrain<T> {
    /// The same drivetrain in another precision.
    pub fn cast<U: Real>(&self) -> Drivetrain<U> {
        Drivetrain {
            motor: self.motor.cast(),
            battery: self.battery.cast(),
            reaction_torque: self.reaction_torque,
            parking_brake: self.parking_brake.cast(),
        }
    }

    fn n_motors(&self) -> T {
        self.motor.motors()
    }

    /// Validates the parameters: every constant finite and positive (the battery resistance may
    /// be zero), `η ≤ 1`, at least one motor and battery block. The error names the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let m = &self.motor;
        let b = &self.battery;
        let bad = |field: &'static str, reason, value: T| ParamError {
            field,
            reason,
            value: value.to_f64(),
        };
        let positive = [
            ("motor.torque_constant", m.torque_constant),
            ("motor.back_emf_constant", m.back_emf_constant),
            ("motor.resistance", m.resistance),
            ("motor.gear_ratio", m.gear_ratio),
            ("motor.efficiency", m.efficiency),
            ("motor.current_limit", m.current_limit),
            ("battery.capacity_ah", b.capacity_ah),
            ("battery.ocv_block_v", b.ocv_block_v[0]),
        ];
        for (name, v) in positive {
            if !v.is_finite() {
                return Err(bad(name, ParamErrorReason::NotFinite, v));
            }
            if v <= T::ZERO {
                return Err(bad(name, ParamErrorReason::NotPositive, v));
            }
        }
        if m.efficiency > T::ONE {
            return Err(bad(
                "motor.efficiency",
                ParamErrorReason::NotPositive,
                m.efficiency,
            ));
        }
        let rb = b.internal_resistance;
        if !rb.is_finite() {
            return Err(bad(
                "battery.internal_resistance",
                ParamErrorReason::NotFinite,
                rb,
            ));
        }
        if rb < T::ZERO {
            return Err(bad(
                "battery.internal_resistance",
                ParamErrorReason::NotPositive,
                rb,
            ));
        }
        for w in b.ocv_block_v.windows(2) {
            if let [lo, hi] = w {
                if !(hi.is_finite() && *hi >= *lo) {
                    return Err(bad("battery.ocv_block_v", ParamErrorReason::NotFinite, *hi));
                }
            }
        }
        if m.count == 0 {
            return Err(bad("motor.count", ParamErrorReason::NotPositive, T::ZERO));
        }
        if b.blocks == 0 {
            return Err(bad(
                "battery.blocks",
                ParamErrorReason::NotPositive,
                T::ZERO,
            ));
        }
        Ok(())
    }

    /// The drive at duty `duty` (clamped to [−1, 1]; NaN counts as 0), with the wheel turning at
    /// `wheel_rate` rad/s relative to the motors' stators, and the battery at `soc`.
    pub fn output(&self, duty: T, wheel_rate: T, soc: T) -> DriveOutput<T> {
        let m = &self.motor;
        let d = if duty.is_finite() {
            duty.clamp_to(-T::ONE, T::ONE)
        } else {
            T::ZERO
        };
        let n = self.n_motors();
        let e = self.battery.ocv(soc);
        let rb = self.battery.internal_resistance;
        let omega_m = m.gear_ratio * wheel_rate;
        let free = (d * e - m.back_emf_constant * omega_m) / (m.resistance + n * rb * d * d);
        let i = free.clamp_to(-m.current_limit, m.current_limit);
        let limited = free.abs() > m.current_limit;
        let battery_current = n * d * i;
        let bus_voltage = e - rb * battery_current;
        let eta = if i * wheel_rate >= T::ZERO {
            m.efficiency
        } else {
            T::ONE / m.efficiency
        };
        DriveOutput {
            wheel_torque: n * m.gear_ratio * m.torque_constant * i * eta
                + self.parking_brake.torque(wheel_rate),
            motor_current: i,
            battery_current,
            bus_voltage,
            current_limited: limited,
        }
    }

    /// The largest wheel torque (N·m) the drive can give in the direction `sign(direction)` at
    /// this wheel rate and open-circuit voltage (duty ±1 or the current limit, whichever binds).
    pub fn torque_limit(&self, direction: T, wheel_rate: T, soc: T) -> T {
        let d = if direction < T::ZERO { -T::ONE } else { T::ONE };
        self.output(d, wheel_rate, soc).wheel_torque
    }

    /// The controller's side: the PWM duty that makes the wheels push with `force` (N, at the
    /// tyre, `force = τ_w / r`) when the wheel turns at `wheel_rate` rad/s relative to the
    /// chair (what the motor encoders give, divided by the gear ratio) and the battery is
    /// believed to be at `battery_voltage` V (a measured or estimated bus voltage; the battery's
    /// internal drop under the new current is neglected, as firmware would).
    ///
    /// Inverts [`Drivetrain::output`] by `upright_drive::duty_for_force`, the code the firmware
    /// runs: `i = F r / (n N kt η_eff)`, clamped to the current limit, then
    /// `d = (R i + ke N ω) / V`, clamped to [−1, 1]. So the force the wheels actually give
    /// saturates with speed (back-EMF) and battery voltage as on the real chair. Non-finite
    /// inputs give duty 0; a non-positive voltage gives ±1 in the direction of the force.
    pub fn force_to_duty(&self, force: T, wheel_rate: T, battery_voltage: T, wheel_radius: T) -> T {
        upright_drive::duty_for_force(
            &self.motor,
            wheel_radius,
            force,
            wheel_rate,
            battery_voltage,
        )
    }
}
