//! The improved design's control step ("upright") as the firmware runs it.
//!
//! It differs from [`ControlLoop`](crate::ControlLoop), which flies the paper's design, in what
//! it makes of the readings, in the ways the simulator's design does (`upright simulate
//! --controller upright --estimator upright --sensors chair`; the same code,
//! [`upright_estimation::ChairEstimator`], does the sums there):
//!
//! - the encoder sits on the motor, so it reads the wheel *relative to the chair*; the pitch is
//!   added back (`z = r (φ_rel + θ̂ − θ̂₀)`, `ż = r (φ̇_rel + ω)`);
//! - the rate is the gyro's minus the filter's bias estimate, for filters that estimate one
//!   (the paper's one-state filter has none, and its rate is the gyro's);
//! - the trusted wheel speed changes by at most `speed_change_limit_m_s2` (a spinning wheel is
//!   not the chair moving);
//! - each period's speed and rate go back to the filter, which compensates the accelerometer
//!   with them ([`upright_estimation::CompensatedTilt`]).
//!
//! A board with a two-output gyro (the LPR510AL's `4xOUT` and `OUT`) reads both and hands
//! [`upright_estimation::dual_range_rate`] of them to its [`RateGyro`](crate::RateGyro).
//! Validation and the supervisor are [`ControlLoop`](crate::ControlLoop)'s; the duty is its
//! linear [`Duty`] unless a [`DriveModel`] is given ([`DesignLoop::with_drive`]), which inverts
//! the motors against the wheel's relative speed and the measured bus voltage as the simulated
//! chair's firmware does.

use crate::hal::{Board, BusVoltmeter, MotorDrive, RateGyro, TiltAccelerometer, WheelEncoder};
use crate::step::{
    f64_to_f32, i32_to_real, positive, scaled, supervise, EncoderScreen, EstimateView, ImuScreen,
};
use crate::{
    DriveModel, Duty, Fault, LoopConfig, LoopConfigError, Readings, StepOutput, Supervisor, Tick,
};
use crate::{NoSupervisor, SupervisorInput};
use upright_control::{BalanceController, Measurement};
use upright_estimation::{ChairEstimator, EncoderMount, TiltEstimator};
use upright_num::Real;

/// How long (control periods) a [`DriveModel`] keeps using the last accepted encoder speed
/// while the encoder fails: 10 ms, one filter period.
pub const DRIVE_SPEED_HOLD_PERIODS: u32 = 10;

/// [`LoopConfig`] plus what the design's sensing needs. In the base configuration,
/// `metres_per_count` is the wheel's rolling travel per count of the motor encoder (the wheel
/// turning relative to the chair) and `max_speed_m_s` bounds that relative speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignLoopConfig {
    /// Rates, bounds and duty, as for the paper's loop.
    pub base: LoopConfig,
    /// Wheel radius, m.
    pub wheel_radius_m: f64,
    /// Largest change of the trusted wheel speed, m/s² (the simulator's design: 1 g); `None`
    /// trusts the encoders as they are (the paper's controllers in the simulator).
    pub speed_change_limit_m_s2: Option<f64>,
    /// Where the encoders sit: on the motors (the chair as built; the pitch is added back) or
    /// reading the travel over the floor (the paper's model).
    pub encoder_mount: EncoderMount,
}

impl DesignLoopConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), LoopConfigError> {
        self.base.validate()?;
        positive(self.wheel_radius_m, "wheel_radius_m")?;
        match self.speed_change_limit_m_s2 {
            Some(a) => positive(a, "speed_change_limit_m_s2"),
            None => Ok(()),
        }
    }
}

/// The improved design's loop: any tilt filter `F` (the design's: [`CompensatedTilt`]), any
/// controller `C` (the design's: [`UprightController`]) and a supervisor (module docs). With
/// the paper's filter and controller and no speed limit it is the paper's design on motor
/// encoders, as the simulator flies it with the chair's sensors.
///
/// [`CompensatedTilt`]: upright_estimation::CompensatedTilt
/// [`UprightController`]: upright_control::UprightController
#[derive(Clone, Debug)]
pub struct DesignLoop<T, F, C, S = NoSupervisor> {
    started: bool,
    estimator: ChairEstimator<T, F>,
    controller: C,
    supervisor: S,
    duty: Duty<T>,
    drive: Option<DriveModel<T>>,
    filter_every: u32,
    dt: T,
    imu: ImuScreen<T>,
    rad_per_count: f32,
    encoder: EncoderScreen,
    last_wheel_rate: Option<T>,
    periods_since_encoder: u32,
    stepped: bool,
    tick: u32,
    periods_since_measure: u32,
}

impl<T: Real, F: TiltEstimator<T>, C: BalanceController<T>, S: Supervisor<T>>
    DesignLoop<T, F, C, S>
{
    /// A loop from its configuration, a filter whose sample time is `control_dt_s ×
    /// kalman_every` (checked), a controller and a supervisor.
    pub fn new(
        config: &DesignLoopConfig,
        filter: F,
        controller: C,
        supervisor: S,
    ) -> Result<Self, LoopConfigError> {
        config.validate()?;
        let base = &config.base;
        let want_dt = base.control_dt_s * f64::from(base.kalman_every);
        let close = (filter.sample_time().to_f64() - want_dt).abs() <= 1e-6 * want_dt;
        if !close {
            return Err(LoopConfigError::Parameter(
                "filter sample time (control_dt_s x kalman_every)",
            ));
        }
        let mut controller = controller;
        controller.reset(T::ZERO);
        Ok(DesignLoop {
            started: false,
            estimator: ChairEstimator::new(
                filter,
                T::from_f64(config.wheel_radius_m),
                T::ZERO,
                config.speed_change_limit_m_s2.map(T::from_f64),
            )
            .with_mount(config.encoder_mount),
            controller,
            supervisor,
            duty: Duty::new(base.force_at_full_duty_n),
            drive: None,
            filter_every: base.kalman_every,
            dt: T::from_f64(base.control_dt_s),
            imu: ImuScreen::new(base),
            rad_per_count: f64_to_f32(base.metres_per_count / config.wheel_radius_m),
            encoder: EncoderScreen::new(base),
            last_wheel_rate: None,
            periods_since_encoder: 0,
            stepped: false,
            tick: 0,
            periods_since_measure: 0,
        })
    }

    /// The linear duty conversion (used when no drive model is set).
    pub fn duty(&self) -> &Duty<T> {
        &self.duty
    }

    /// Turns the force into a duty through `drive` (back-EMF of the wheel's speed relative to
    /// the chair, from the encoder, and the bus voltage of [`Readings::bus_voltage`]) instead of
    /// the linear [`Duty`].
    pub fn with_drive(mut self, drive: DriveModel<T>) -> Self {
        self.drive = Some(drive);
        self
    }

    /// The drive model, if set.
    pub fn drive(&self) -> Option<&DriveModel<T>> {
        self.drive.as_ref()
    }

    /// The filter.
    pub fn filter(&self) -> &F {
        self.estimator.filter()
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The controller, to adjust between periods (the stand-up transition sets its reference
    /// and authority, [`crate::transition::Handover::set`]).
    pub fn controller_mut(&mut self) -> &mut C {
        &mut self.controller
    }

    /// The duty for `force`, N, as this loop would send it: the drive model's at the last
    /// accepted wheel speed (0 before any) and `bus_voltage` (its nominal if `None` or
    /// implausible), or the linear duty without a drive model. Never panics; a non-finite
    /// force is duty 0.
    pub fn duty_for(&self, force: T, bus_voltage: Option<T>) -> i16 {
        self.duty_for_at(force, self.last_wheel_rate.unwrap_or(T::ZERO), bus_voltage)
    }

    /// [`duty_for`](Self::duty_for) at a wheel rate relative to the chair given by the caller,
    /// rad/s: for when the encoder's last speed cannot be trusted.
    pub fn duty_for_at(&self, force: T, wheel_rate: T, bus_voltage: Option<T>) -> i16 {
        match &self.drive {
            Some(d) => d.duty_command(
                force,
                wheel_rate,
                d.bus_or_nominal(bus_voltage),
                crate::DUTY_FULL_SCALE,
            ),
            None => self.duty.of(force),
        }
    }

    /// The tilt filter's angle now, rad.
    pub fn angle(&self) -> T {
        self.estimator.angle()
    }

    /// The supervisor.
    pub fn supervisor(&self) -> &S {
        &self.supervisor
    }

    /// The supervisor, to change: a chair's mode logic resets a [`crate::SafetySupervisor`]
    /// once it has landed.
    pub fn supervisor_mut(&mut self) -> &mut S {
        &mut self.supervisor
    }

    /// Starts the filter (and the displacement's zero) from a known tilt, rad, instead of the
    /// first valid reading: for a board that averages the accelerometer at rest before it
    /// releases the chair. Only before the first step (`false`, and nothing changed, after it
    /// or for a non-finite angle).
    #[must_use]
    pub fn start_from(&mut self, angle_rad: T) -> bool {
        if self.stepped || !angle_rad.is_finite() {
            return false;
        }
        self.estimator.restart(angle_rad);
        self.started = true;
        true
    }

    /// Whether the filter runs in the coming period (so the accelerometer is needed).
    #[inline]
    pub fn filter_due(&self) -> bool {
        self.tick.checked_rem(self.filter_every) == Some(0)
    }

    /// Reads the sensors, runs [`step`](Self::step) and drives the motor, as
    /// [`ControlLoop::tick`](crate::ControlLoop::tick).
    /// [`NoBusVoltmeter`](crate::NoBusVoltmeter) makes a drive model assume its nominal
    /// voltage.
    pub fn tick<G, A, E, V, M>(
        &mut self,
        gyro: &mut G,
        accelerometer: &mut A,
        encoder: &mut E,
        bus: &mut V,
        motor: &mut M,
    ) -> Tick<T>
    where
        G: RateGyro,
        A: TiltAccelerometer,
        E: WheelEncoder,
        V: BusVoltmeter,
        M: MotorDrive,
    {
        let (readings, read_errors) =
            Readings::read(gyro, accelerometer, encoder, bus, self.filter_due());
        Tick::drive(readings, self.step(&readings), read_errors, motor)
    }

    /// [`tick`](Self::tick) on a board that is one object (a simulator, a test rig).
    pub fn tick_on<B: Board>(&mut self, board: &mut B) -> Tick<T> {
        let (readings, read_errors) = Readings::read_from(board, self.filter_due());
        Tick::drive(readings, self.step(&readings), read_errors, board)
    }

    /// One control period. Never panics, never allocates; every input is allowed. Validation
    /// and its faults are [`ControlLoop::step`](crate::ControlLoop::step)'s; a period with a
    /// bad gyro or encoder commands 0 N and leaves the odometry alone (its next speed step
    /// spans the missed periods, and the encoder's jump bound grows with them); a bad encoder
    /// also tells the filter the motion is lost ([`TiltEstimator::motion_lost`]). The
    /// displacement is zeroed where the filter starts; if the encoder failed on that period,
    /// the zero is its last accepted position (or, before any, its first later one), off by the
    /// travel in between, during which the command is 0 N anyway.
    pub fn step(&mut self, readings: &Readings) -> StepOutput<T> {
        let filter_due = self.filter_due();
        self.tick = self.tick.wrapping_add(1);
        self.stepped = true;
        self.periods_since_measure = self.periods_since_measure.saturating_add(1);

        let gyro = self.imu.gyro(readings.gyro);
        let mut encoder = self.encoder.screen(readings.encoder);
        let mut tilt_fault = None;
        let mut kalman = None;
        let mut screened_tilt = None;
        let mut innovation = None;

        if filter_due {
            let tilt = self.imu.tilt(readings.tilt);
            if let Ok(angle) = tilt {
                if !self.started {
                    self.estimator.restart(angle);
                    // The displacement is measured from here, where its pitch reference was
                    // taken (the encoder may have been read for periods before a valid tilt).
                    self.encoder.rezero();
                    encoder = encoder.map(|(_, v)| (0, v));
                    self.started = true;
                }
            }
            tilt_fault = tilt.err();
            screened_tilt = Some(tilt);
            if self.started {
                let e = self.estimator.filter_update(gyro.ok(), tilt.ok());
                kalman = Some(e.status);
                innovation = self.estimator.filter().innovation();
            }
        }

        let mut measurement = Measurement::default();
        let mut fault = gyro.err().or(encoder.err()).or(if self.started {
            None
        } else {
            Some(Fault::NoTiltYet)
        });
        let mut out = upright_control::ControlOutput::default();
        match encoder {
            Ok((_, counts_per_s)) => {
                self.last_wheel_rate = Some(scaled::<T>(counts_per_s, self.rad_per_count));
                self.periods_since_encoder = 0;
            }
            Err(_) => {
                self.periods_since_encoder = self.periods_since_encoder.saturating_add(1);
            }
        }
        let mut measured = false;
        if let (None, Ok(rate), Ok((counts, counts_per_s))) = (fault, gyro, encoder) {
            measured = true;
            let span = self.dt * i32_to_real::<T>(self.periods_since_measure_i32());
            self.periods_since_measure = 0;
            let m = self.estimator.measure(
                rate,
                scaled::<T>(counts, self.rad_per_count),
                scaled::<T>(counts_per_s, self.rad_per_count),
                span,
            );
            measurement = Measurement {
                theta: m.theta,
                theta_dot: m.theta_dot,
                z: m.z,
                z_dot: m.z_dot,
            };
            out = self.controller.step(&measurement);
            fault = out.fault.map(Fault::Controller);
        }
        if !measured {
            // Without this period's speed and rate the compensated filter must not keep
            // applying an acceleration it can no longer follow (up to 1 g, a 45° correction),
            // least of all when a rejected gyro leaves it leaning on the accelerometer.
            self.estimator.motion_lost();
        }
        let force = if fault.is_some() { T::ZERO } else { out.force };

        // The drive's headroom at the last accepted speed (as the duty below uses it).
        let bus = readings.bus_voltage.map(|r| T::from_f32(r.value));
        let drive_force_limit = match (&self.drive, self.last_wheel_rate) {
            (Some(d), Some(w)) => Some(d.available_force(force, w, d.bus_or_nominal(bus))),
            _ => None,
        };

        // SAFETY SUPERVISOR: as in `ControlLoop::step`.
        let supervised = supervise(
            &mut self.supervisor,
            SupervisorInput {
                tick: self.tick,
                dt: self.dt,
                measurement,
                force,
                fault,
                tilt_fault,
                gyro,
                tilt: screened_tilt,
                encoder: encoder.map(|(counts, _)| counts),
                bus_voltage: bus,
                estimate: EstimateView {
                    started: self.started,
                    angle: self.estimator.angle(),
                    bias: self.estimator.bias(),
                    innovation,
                },
                drive_force_limit,
            },
        );
        let force = supervised.force;
        // With a drive model even 0 N needs a duty: duty 0 shorts the motors, which brake the
        // turning wheel (at 0.6 m/s relative, with the driver's full 35 A). So for up to
        // DRIVE_SPEED_HOLD_PERIODS after the last accepted encoder reading the duty is the
        // model's for the step's force at that reading's speed (0 N on a fault: the duty that
        // matches the back-EMF). Beyond that the speed is unknown, and a duty matched to a
        // stale one could drive the full current into a wheel that has since slowed; the
        // command is then duty 0, which `MotorDrive::set` must make a safe coast or brake.
        // A supervisor's stop is duty 0 at once.
        let duty = match (&self.drive, self.last_wheel_rate) {
            _ if supervised.stop => 0,
            (Some(d), Some(w)) if self.periods_since_encoder <= DRIVE_SPEED_HOLD_PERIODS => {
                d.duty_command(force, w, d.bus_or_nominal(bus), crate::DUTY_FULL_SCALE)
            }
            (Some(_), _) => 0,
            (None, _) => self.duty.of(force),
        };
        StepOutput {
            force,
            u_theta: out.u_theta,
            u_z: out.u_z,
            theta_hat: self.estimator.angle(),
            measurement,
            duty,
            fault,
            tilt_fault,
            kalman,
            supervisor: supervised.mode,
        }
    }

    fn periods_since_measure_i32(&self) -> i32 {
        i32::try_from(self.periods_since_measure).unwrap_or(i32::MAX)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrated::{design_loop_config, upright_controller, upright_filter};
    use crate::{EncoderReading, Reading};
    use proptest::prelude::*;
    use upright_num::Fixed64;

    type Design = DesignLoop<
        f64,
        upright_estimation::CompensatedTilt<f64>,
        upright_control::UprightController<f64>,
    >;

    fn design() -> Design {
        let c = design_loop_config();
        DesignLoop::new(
            &c,
            upright_filter().unwrap(),
            upright_controller(),
            NoSupervisor,
        )
        .unwrap()
    }

    fn readings(k: u32, gyro: f32, tilt: f32, counts: i32, counts_per_s: i32) -> Readings {
        Readings {
            gyro: Some(Reading {
                value: gyro,
                sequence: k,
            }),
            tilt: Some(Reading {
                value: tilt,
                sequence: k,
            }),
            encoder: Some(EncoderReading {
                position_counts: counts,
                velocity_counts_per_s: counts_per_s,
            }),
            bus_voltage: None,
        }
    }

    #[test]
    fn pitching_on_the_spot_reads_as_standing_still() {
        // The chair pitches forward at 0.5 rad/s for 0.2 s over a wheel that does not roll:
        // the motor encoder sees the wheel turn back relative to the chair at −0.5 rad/s.
        let mut d = design();
        let rad_per_count = 2.0 * core::f64::consts::PI / 48_000.0;
        let w = 0.5;
        let mut max_speed = 0.0f64;
        let mut max_z = 0.0f64;
        for k in 0..200u32 {
            let t = f64::from(k) * 1e-3;
            let counts = (-w * t / rad_per_count).round() as i32;
            let counts_per_s = (-w / rad_per_count).round() as i32;
            let out = d.step(&readings(k, w as f32, (w * t) as f32, counts, counts_per_s));
            assert_eq!(out.fault, None);
            let m = out.measurement;
            // Less the bias the two-state filter learns meanwhile (≈ 1e-4 rad/s).
            assert!((m.theta_dot - w).abs() < 1e-3, "{m:?}");
            max_speed = max_speed.max(m.z_dot.abs());
            max_z = max_z.max(m.z.abs());
        }
        // Read as travel over the floor, the encoder would say 0.0725 m/s and 0.0145 m. What
        // is left is the counts' rounding (19 µm of travel each) and the filter's angle, which
        // lags the true pitch a little between its 100 Hz updates.
        assert!(max_speed < 0.01, "{max_speed} m/s");
        assert!(max_z < 0.005, "{max_z} m");
    }

    #[test]
    fn bad_readings_are_named_and_command_nothing() {
        let mut d = design();
        // Nothing before a tilt has been seen.
        let mut r = readings(0, 0.0, 0.0, 0, 0);
        r.tilt = None;
        let out = d.step(&r);
        assert_eq!(
            (out.fault, out.force, out.duty),
            (Some(Fault::NoTiltYet), 0.0, 0)
        );
        // Balanced, then each kind of bad reading.
        // The filter's next period (the tenth) takes the first tilt.
        let mut k = 1;
        for _ in 0..20 {
            k += 1;
            d.step(&readings(k, 0.0, 0.0, 0, 0));
        }
        k += 1;
        assert_eq!(d.step(&readings(k, 0.0, 0.0, 0, 0)).fault, None);
        let cases: [(Readings, Fault); 5] = [
            (readings(k + 1, f32::NAN, 0.0, 0, 0), Fault::GyroRange),
            (readings(k + 1, 0.0, 0.0, 0, 0), Fault::GyroStale),
            (readings(k + 2, 100.0, 0.0, 0, 0), Fault::GyroRange),
            (readings(k + 3, 0.0, 0.0, 0, i32::MAX), Fault::EncoderRange),
            (readings(k + 4, 0.0, 0.0, 1_000_000, 0), Fault::EncoderRange),
        ];
        for (r, fault) in cases {
            let out = d.step(&r);
            assert_eq!(out.fault, Some(fault), "{r:?}");
            assert_eq!((out.force, out.duty), (0.0, 0));
        }
        // And it flies on afterwards.
        let out = d.step(&readings(k + 5, 0.0, 0.0, 0, 0));
        assert_eq!(out.fault, None);
        assert!(out.force.is_finite());
    }

    #[test]
    fn the_drive_model_asks_more_duty_of_a_faster_wheel_and_a_weaker_battery() {
        let drive = DriveModel::<f64>::new(&crate::calibrated::design_drive_params()).unwrap();
        let mut d = design().with_drive(drive);
        for k in 0..11 {
            d.step(&readings(k, 0.0, 0.0, 0, 0));
        }
        // 100 N asked at rest on a 24 V bus: i = 100·0.145/(2·24·0.075·0.85) = 4.74 A,
        // d = 0.23·4.74/24 = 0.0454.
        let mut r = readings(11, 0.0, 0.0, 0, 0);
        r.bus_voltage = Some(Reading {
            value: 24.0,
            sequence: 0,
        });
        let at_rest = drive.duty(100.0, 0.0, 24.0);
        assert!(
            (at_rest - 0.23 * (100.0 * 0.145 / (2.0 * 24.0 * 0.075 * 0.85)) / 24.0).abs() < 1e-12
        );
        // The wheel turning forward at 5 rad/s relative to the chair: + ke N ω / V.
        let rolling = drive.duty(100.0, 5.0, 24.0);
        assert!((rolling - at_rest - 0.075 * 24.0 * 5.0 / 24.0).abs() < 1e-12);
        assert!(drive.duty(100.0, 0.0, 20.0) > at_rest);
        // Out of range or missing bus readings fall back on the nominal voltage.
        assert_eq!(drive.bus_or_nominal(Some(f64::NAN)), 25.2);
        assert_eq!(drive.bus_or_nominal(Some(100.0)), 25.2);
        assert_eq!(drive.bus_or_nominal(None), 25.2);
        assert_eq!(drive.bus_or_nominal(Some(23.0)), 23.0);
        // A failed divider reading 1 V would make every duty full.
        assert_eq!(drive.bus_or_nominal(Some(1.0)), 25.2);
        // In the loop, the duty is the model's for the step's own force.
        let out = d.step(&r);
        assert_eq!(out.fault, None);
        assert_eq!(
            out.duty,
            drive.duty_command(out.force, 0.0, 24.0, crate::DUTY_FULL_SCALE)
        );
    }

    /// A chair rolling steadily at `v` m/s with the wheel turning relative to it (level, no
    /// pitch), as the motor encoder sees it, period `k`.
    fn rolling(k: u32, v: f64) -> Readings {
        let rad_per_count = 2.0 * core::f64::consts::PI / 48_000.0;
        let w = v / 0.145;
        let t = f64::from(k) * 1e-3;
        readings(
            k,
            0.0,
            0.0,
            (w * t / rad_per_count).round() as i32,
            (w / rad_per_count).round() as i32,
        )
    }

    #[test]
    fn fixed_point_reads_speeds_and_distances_beyond_its_integer_range() {
        // 1.5 m/s for 2 s: 3 m, 158 000 counts (Q16.48 holds ±32 768) at 79 000 counts/s.
        let c = design_loop_config();
        let mut d: DesignLoop<Fixed64, _, _> = DesignLoop::new(
            &c,
            upright_filter::<Fixed64>().unwrap(),
            upright_controller::<Fixed64>(),
            NoSupervisor,
        )
        .unwrap();
        let mut last = None;
        for k in 0..2000 {
            let out = d.step(&rolling(k, 1.5));
            assert_eq!(out.fault, None, "period {k}");
            last = Some(out.measurement);
        }
        let m = last.unwrap();
        assert!(
            (m.z_dot.to_f64() - 1.5).abs() < 1e-3,
            "{}",
            m.z_dot.to_f64()
        );
        assert!(
            (m.z.to_f64() - 1.5 * 1.999).abs() < 1e-3,
            "{}",
            m.z.to_f64()
        );
    }

    #[test]
    fn a_missed_encoder_read_at_speed_is_one_period_s_fault_not_a_lasting_one() {
        // 4 m/s: 211 counts per period, so two periods' travel (421) is beyond one period's
        // bound (265 counts at the 5 m/s limit), which a fixed bound refused for good.
        let mut d = design();
        for k in 0..100 {
            assert_eq!(d.step(&rolling(k, 4.0)).fault, None, "period {k}");
        }
        let mut r = rolling(100, 4.0);
        r.encoder = None;
        assert_eq!(d.step(&r).fault, Some(Fault::EncoderRead));
        for k in 101..110 {
            assert_eq!(d.step(&rolling(k, 4.0)).fault, None, "period {k}");
        }
        // A real jump is still refused.
        let mut r = rolling(110, 4.0);
        if let Some(e) = r.encoder.as_mut() {
            e.position_counts += 5_000;
        }
        assert_eq!(d.step(&r).fault, Some(Fault::EncoderRange));
    }

    #[test]
    fn an_outage_longer_than_the_gap_limit_at_speed_is_a_lasting_fault() {
        // A counter that comes back after 0.3 s at 2.5 m/s has moved 40 000 counts; the bound
        // stops growing after MAX_ENCODER_GAP_PERIODS (100 periods of the 5 m/s limit: 26 500
        // counts), so the reading is not quietly taken up.
        let mut d = design();
        for k in 0..100 {
            d.step(&rolling(k, 2.5));
        }
        for k in 100..400 {
            let mut r = rolling(k, 2.5);
            r.encoder = None;
            d.step(&r);
        }
        for k in 400..410 {
            assert_eq!(d.step(&rolling(k, 2.5)).fault, Some(Fault::EncoderRange));
        }
    }

    #[test]
    fn the_loop_stops_the_compensation_when_it_cannot_measure() {
        // Accelerating at 2 m/s²; then the encoder fails, or the gyro does.
        for drop_gyro in [false, true] {
            let mut d = design();
            let rad_per_count = 2.0 * core::f64::consts::PI / 48_000.0;
            for k in 0..300u32 {
                let t = f64::from(k) * 1e-3;
                let (x, v) = (t * t, 2.0 * t);
                d.step(&readings(
                    k,
                    0.0,
                    0.0,
                    (x / 0.145 / rad_per_count).round() as i32,
                    (v / 0.145 / rad_per_count).round() as i32,
                ));
            }
            assert!(
                d.filter().acceleration() > 1.5,
                "{}",
                d.filter().acceleration()
            );
            let mut r = rolling(300, 0.6);
            if drop_gyro {
                r.gyro = None;
            } else {
                r.encoder = None;
            }
            d.step(&r);
            assert_eq!(d.filter().acceleration(), 0.0, "gyro dropped: {drop_gyro}");
        }
    }

    #[test]
    fn with_a_drive_a_fault_asks_for_zero_force_not_a_shorted_motor() {
        let drive = DriveModel::<f64>::new(&crate::calibrated::design_drive_params()).unwrap();
        let mut d = design().with_drive(drive);
        for k in 0..100 {
            d.step(&rolling(k, 1.0));
        }
        let mut r = rolling(100, 1.0);
        r.gyro = None;
        let out = d.step(&r);
        assert_eq!((out.fault, out.force), (Some(Fault::GyroRead), 0.0));
        // Duty 0 would short the motors against the wheel turning at 6.9 rad/s: the duty that
        // matches its back-EMF drives no current, which the drive's own model confirms.
        let w = 1.0 / 0.145;
        assert_eq!(
            out.duty,
            drive.duty_command(0.0, w, 25.2, crate::DUTY_FULL_SCALE)
        );
        let back_emf = 0.075 * 24.0 * w / 25.2;
        let duty = f64::from(out.duty) / f64::from(crate::DUTY_FULL_SCALE);
        assert!((duty - back_emf).abs() < 1e-3, "{duty} vs {back_emf}");
        // The encoder failing: its last speed is used for DRIVE_SPEED_HOLD_PERIODS, then the
        // speed is unknown and the command is duty 0 (the motor driver's safe state).
        for k in 0..=DRIVE_SPEED_HOLD_PERIODS {
            let mut r = rolling(101 + k, 1.0);
            r.encoder = None;
            let out = d.step(&r);
            assert_eq!(out.fault, Some(Fault::EncoderRead));
            let expected = if k < DRIVE_SPEED_HOLD_PERIODS {
                drive.duty_command(0.0, w, 25.2, crate::DUTY_FULL_SCALE)
            } else {
                0
            };
            assert_eq!(out.duty, expected, "period {k} of the outage");
        }
    }

    #[test]
    fn the_displacement_starts_where_the_filter_did() {
        // The encoder is read from period 0, the first valid tilt arrives at period 10: z is
        // measured from there, where θ̂₀ was taken.
        let mut d = design();
        for k in 0..10 {
            let mut r = rolling(k, 0.5);
            r.tilt = None;
            assert_eq!(d.step(&r).fault, Some(Fault::NoTiltYet));
        }
        let out = d.step(&rolling(10, 0.5));
        assert_eq!(out.fault, None);
        assert!(out.measurement.z.abs() < 1e-4, "{}", out.measurement.z);
        // And a start angle is refused once the loop has run.
        assert!(!d.start_from(0.1));
    }

    #[test]
    fn a_bad_configuration_names_its_field() {
        let mut c = design_loop_config();
        c.wheel_radius_m = f64::NAN;
        assert_eq!(
            c.validate(),
            Err(LoopConfigError::Parameter("wheel_radius_m"))
        );
        let mut c = design_loop_config();
        c.speed_change_limit_m_s2 = Some(0.0);
        assert_eq!(
            c.validate(),
            Err(LoopConfigError::Parameter("speed_change_limit_m_s2"))
        );
        let c = design_loop_config();
        // A filter built for 1 kHz in a loop that runs it at 100 Hz.
        let fast = upright_estimation::CompensatedTilt::new(
            0.001,
            upright_estimation::BiasNoise {
                q_rate: 0.01,
                q_bias: 1e-4,
                r: 2.0,
            },
            0.0,
            1e-4,
            1e-4,
            0.25,
            9.81,
            0.01,
        )
        .unwrap();
        let wrong = DesignLoop::new(&c, fast, upright_controller(), NoSupervisor);
        assert!(
            matches!(wrong, Err(LoopConfigError::Parameter(f)) if f.starts_with("filter sample time"))
        );
    }

    proptest! {
        #[test]
        fn no_reading_makes_the_command_not_a_number(
            seq in proptest::collection::vec(
                (any::<Option<(f32, u32)>>(), any::<Option<(f32, u32)>>(), any::<Option<(i32, i32)>>(), any::<Option<(f32, u32)>>()),
                1..200,
            ),
            with_drive in any::<bool>(),
        ) {
            let mut d = design();
            if with_drive {
                d = d.with_drive(DriveModel::new(&crate::calibrated::design_drive_params()).unwrap());
            }
            for (g, t, e, b) in seq {
                let r = Readings {
                    gyro: g.map(|(value, sequence)| Reading { value, sequence }),
                    tilt: t.map(|(value, sequence)| Reading { value, sequence }),
                    encoder: e.map(|(position_counts, velocity_counts_per_s)| EncoderReading {
                        position_counts,
                        velocity_counts_per_s,
                    }),
                    bus_voltage: b.map(|(value, sequence)| Reading { value, sequence }),
                };
                let out = d.step(&r);
                prop_assert!(out.force.is_finite());
                prop_assert!(out.force.abs() <= 700.0);
                prop_assert!(out.theta_hat.is_finite());
                prop_assert!(out.duty.unsigned_abs() <= crate::DUTY_FULL_SCALE.unsigned_abs());
                // Without a drive model a fault commands duty 0; with one, the duty that drives
                // no current (`with_a_drive_a_fault_asks_for_zero_force_not_a_shorted_motor`).
                if out.fault.is_some() && !with_drive {
                    prop_assert_eq!(out.duty, 0);
                }
            }
        }
    }
}
