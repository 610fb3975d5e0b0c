//! The safety supervisor: the last word on every command before it reaches the motor.
//!
//! [`SafetySupervisor`] runs once per control period, after the controller and before the duty
//! ([`Supervisor::review`]; docs/model.md §5 places it in the period). It sees what the step
//! saw ([`SupervisorInput`]: the screened readings, the estimate with its bias and innovation,
//! the bus voltage, the drive's force limit, the period) and does three things.
//!
//! **It judges runs, not samples.** The step already refuses a single bad sample (a
//! [`Fault`](crate::Fault): not read, stale, NaN, out of range) and commands 0 N for that
//! period; the supervisor decides what a *run* of them means, and adds what no single sample
//! shows:
//! - a sensor **missing or invalid** for longer than its timeout;
//! - a sensor **stuck**: its reading has not moved by more than its resolution for
//!   `stuck_s` while the others show the chair turning in a way the frozen reading does not
//!   explain (a MEMS gyro's or accelerometer's noise spans about an ADC step, so a reading that
//!   stays within half a step while the chair turns is a frozen converter or bus, not a still
//!   chair; a still chair trips nothing, because nothing else moves either, and a gyro frozen
//!   at a steady rate is a steady turn unless the accelerometer says otherwise); a gyro whose
//!   reading has not moved at all for `gyro_frozen_s` is stuck whatever the others say, for
//!   a live one's noise would have moved it (the chair's gyro; not a simulator's exact one);
//! - the **estimator** disagreeing with its sensors: the accelerometer's innovation against the
//!   filter's prediction, normalised by the variance the filter expected of it
//!   (`residual² > gate² · (P⁻ + R)`, with an absolute floor), for consecutive samples; and
//!   the angle change the gyro integrates over a fixed window against the one the
//!   accelerometer saw over it;
//! - the chair leaving the **recoverable envelope** (below), a command the **drive cannot
//!   deliver** at the measured speed and bus voltage for too long, a **battery** below its
//!   warning or cut-off level, a **controller** returning non-finite forces.
//!
//! **It chooses and reports a [`Mode`]**, with a [`Reason`] naming the signal and what is
//! wrong with it:
//!
//! | condition | mode |
//! |---|---|
//! | gyro or encoder missing/invalid, shorter than its timeout | `Degraded` (the step commands 0 N those periods) |
//! | gyro or encoder missing/invalid for `gyro_timeout_s` / `encoder_timeout_s`; gyro or encoder stuck | `Stop` |
//! | accelerometer missing/invalid for `accel_degraded_s` | `Degraded` (the filter runs on the gyro alone) |
//! | … for `gyro_only_max_s`; accelerometer stuck | `Land` |
//! | innovation outside the gate for `innovation_degraded_samples` / `innovation_land_samples` | `Degraded` / `Land` |
//! | gyro and accelerometer disagree over one window / `disagreement_land_windows` windows | `Degraded` / `Land` |
//! | outside the envelope for `envelope_s` | `Land` |
//! | command beyond the drive's limit for `saturation_degraded_s` / `saturation_land_s` | `Degraded` / `Land` |
//! | bus voltage (filtered) below `bus_warning_v` / `bus_cutoff_v`; bus reading lost | `Degraded` (lower force limit) / `Land`; `Degraded` |
//! | controller output non-finite / for `controller_timeout_s` | `Degraded` / `Stop` |
//!
//! `Land` asks for a controlled landing onto the front casters; the transition that executes
//! it belongs to the chair's mode logic, which reads [`StepOutput::supervisor`]. While the
//! request stands the balance loop goes on balancing — the chair must stay controllable until
//! it is down. `Stop` is for faults where driving is worse than not driving (no pitch rate, a
//! frozen gyro, no wheel position, a controller gone wild): the duty is 0 at once. `Land` and
//! `Stop` latch (the fault that caused them may clear, the decision does not) until
//! [`SafetySupervisor::reset`]; `Stop` overrides `Land`. `Degraded` holds only while its
//! condition does. Of several conditions the most severe is reported (of equal ones, the first
//! in the table's order).
//!
//! **It shapes the command.** Whatever the controller returned, including NaN, ±∞ or 10³⁰ N,
//! the force passed on is finite, within `±force_limit_n` (`× low_battery_force_scale` while
//! the battery is low), and moves by at most `slew_n_per_s · dt` per period. The slew limit
//! also applies to the 0 N of a faulted period (a dropout releases the wheels over a few
//! periods instead of dropping a catch's 500 N at once); only `Stop` bypasses it, because a
//! stop is declared exactly when the command can no longer be trusted.
//!
//! # The recoverable envelope
//!
//! Linearised (docs/model.md §2), `θ̈ = K1 θ + K2 u` with `|u| ≤ F`. The unstable mode
//! `ξ = θ + θ̇/ω`, `ω = √K1`, obeys `ξ̇ = ω ξ + (K2/ω) u`: the force can turn it back only
//! while `ω |ξ| < |K2| F / ω`, i.e. `|ξ| < |K2| F / K1` (= `F/(M g)` on the paper's chair); the
//! stable mode and the wheel's double integrator are brought back by any bounded force in
//! time. The strip's half-width is replaced by `atan(|K2| F / K1)`, the exact nonlinear limit
//! at rest (holding the chair at θ takes `M g tan θ`), which is narrower; then a margin
//! (`envelope_margin`) leaves room for a real controller, which is not time-optimal and has
//! its own force and slew limits. Outside `|θ̂ + θ̇/ω| ≤ margin · atan(|K2| F / K1)` for
//! `envelope_s` the supervisor requests a landing. The simulator's tests fly states on both
//! sides of it (`crates/upright-sim/tests/supervisor.rs`).
//!
//! # Timing and cost
//!
//! Every duration is a whole number of control periods, rounded up from the configuration
//! ([`SupervisorConfig::periods`]); a run of `n` periods trips in its `n`-th period. A tilt
//! sample (and the filter's innovation with it) is judged in the period after it arrives, so
//! the accelerometer's stuck test, the innovation gate and the window end one period later than
//! the sample: the filter's period is the step's most expensive, and this keeps it light.
//!
//! No division, no transcendental function and no loop in [`review`](Supervisor::review):
//! every threshold is converted once, at construction, to the working precision, to periods,
//! or squared (the innovation gate compares `ν²` with `gate² · S`); the windows are fixed
//! (tumbling, not sliding, so no buffer); the decision is a one-byte code ([`Mode::code`])
//! decoded into a [`Mode`] only when it changes. On the Cortex-M4F it costs about 200
//! instructions a period (`cargo xtask pil`, docs/firmware.md).
//!
//! [`StepOutput::supervisor`]: crate::StepOutput::supervisor

use crate::step::{Fault, Supervisor, SupervisorInput, Verdict};
use upright_num::Real;

/// What is wrong with a sensor's readings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SensorIssue {
    /// No sample: the read failed, or the sample counter did not advance.
    Missing,
    /// Samples arrived but were refused: NaN, infinite or out of range.
    Invalid,
    /// The reading has not changed by more than its resolution while the chair moved.
    Stuck,
}

/// What is wrong with the bus (battery) voltage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BusIssue {
    /// Below the warning level: the pack is nearly empty.
    Low,
    /// Below the cut-off: the pack is empty.
    Exhausted,
    /// The voltmeter stopped giving plausible readings.
    Missing,
}

/// What is wrong with the tilt estimate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EstimatorIssue {
    /// The accelerometer's innovation stayed outside the gate.
    Innovation,
    /// The gyro's integrated angle and the accelerometer's disagreed over a window.
    Disagreement,
}

/// Why the supervisor left [`Mode::Normal`]: the signal, and what is wrong with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reason {
    /// The rate gyro.
    Gyro(SensorIssue),
    /// The accelerometer.
    Accelerometer(SensorIssue),
    /// The wheel encoder.
    Encoder(SensorIssue),
    /// The bus voltage.
    BusVoltage(BusIssue),
    /// The tilt estimator.
    Estimator(EstimatorIssue),
    /// The state left the recoverable envelope.
    Envelope,
    /// The command stayed beyond what the drive (or the traction limit) can deliver.
    DriveHeadroom,
    /// The controller returned non-finite forces (or refused a non-finite measurement).
    Controller,
}

impl Reason {
    /// The signal's name, for logs and the command line.
    pub fn signal(self) -> &'static str {
        match self {
            Reason::Gyro(_) => "gyro",
            Reason::Accelerometer(_) => "accelerometer",
            Reason::Encoder(_) => "encoder",
            Reason::BusVoltage(_) => "bus voltage",
            Reason::Estimator(_) => "estimator",
            Reason::Envelope => "envelope",
            Reason::DriveHeadroom => "drive headroom",
            Reason::Controller => "controller",
        }
    }

    /// What is wrong, in a word or two ("" where the signal says it all).
    pub fn issue(self) -> &'static str {
        let sensor = |s: SensorIssue| match s {
            SensorIssue::Missing => "missing",
            SensorIssue::Invalid => "invalid",
            SensorIssue::Stuck => "stuck",
        };
        match self {
            Reason::Gyro(s) | Reason::Accelerometer(s) | Reason::Encoder(s) => sensor(s),
            Reason::BusVoltage(BusIssue::Low) => "low",
            Reason::BusVoltage(BusIssue::Exhausted) => "exhausted",
            Reason::BusVoltage(BusIssue::Missing) => "missing",
            Reason::Estimator(EstimatorIssue::Innovation) => "innovation",
            Reason::Estimator(EstimatorIssue::Disagreement) => "gyro/accelerometer disagreement",
            Reason::Envelope => "left",
            Reason::DriveHeadroom => "exhausted",
            Reason::Controller => "non-finite output",
        }
    }

    /// A one-byte code (1–18) for logs and the processor-in-the-loop protocol.
    pub fn code(self) -> u8 {
        let sensor = |base: u8, s: SensorIssue| match s {
            SensorIssue::Missing => base,
            SensorIssue::Invalid => base + 1,
            SensorIssue::Stuck => base + 2,
        };
        match self {
            Reason::Gyro(s) => sensor(1, s),
            Reason::Accelerometer(s) => sensor(4, s),
            Reason::Encoder(s) => sensor(7, s),
            Reason::BusVoltage(BusIssue::Low) => 10,
            Reason::BusVoltage(BusIssue::Exhausted) => 11,
            Reason::BusVoltage(BusIssue::Missing) => 12,
            Reason::Estimator(EstimatorIssue::Innovation) => 13,
            Reason::Estimator(EstimatorIssue::Disagreement) => 14,
            Reason::Envelope => 15,
            Reason::DriveHeadroom => 16,
            Reason::Controller => 17,
        }
    }
}

impl core::fmt::Display for Reason {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.signal())?;
        f.write_str(" ")?;
        f.write_str(self.issue())
    }
}

/// The supervisor's decision for the period, as the step reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Mode {
    /// All well.
    #[default]
    Normal,
    /// Flying on with less: a sensor lost for a bounded time, a sagging battery (lower force
    /// limit), a command at the drive's limit. Clears when the condition does.
    Degraded(Reason),
    /// A controlled landing onto the front casters is requested; the loop keeps balancing
    /// meanwhile. Latched until [`SafetySupervisor::reset`].
    Land(Reason),
    /// Zero duty: driving is worse than not driving. Latched until [`SafetySupervisor::reset`].
    Stop(Reason),
}

impl Mode {
    /// The reason, unless [`Mode::Normal`].
    pub fn reason(self) -> Option<Reason> {
        match self {
            Mode::Normal => None,
            Mode::Degraded(r) | Mode::Land(r) | Mode::Stop(r) => Some(r),
        }
    }

    /// Whether a landing is requested.
    pub fn requests_landing(self) -> bool {
        matches!(self, Mode::Land(_))
    }

    /// 0 normal, 1 degraded, 2 land, 3 stop.
    pub fn severity(self) -> u8 {
        match self {
            Mode::Normal => 0,
            Mode::Degraded(_) => 1,
            Mode::Land(_) => 2,
            Mode::Stop(_) => 3,
        }
    }

    /// The mode's name ("normal", "degraded", "land", "stop").
    pub fn name(self) -> &'static str {
        match self {
            Mode::Normal => "normal",
            Mode::Degraded(_) => "degraded",
            Mode::Land(_) => "land",
            Mode::Stop(_) => "stop",
        }
    }

    /// One byte for logs and the processor-in-the-loop protocol: the severity in the top two
    /// bits, [`Reason::code`] below (0 for normal).
    pub fn code(self) -> u8 {
        let reason = self.reason().map_or(0, Reason::code);
        (self.severity() << 6) | reason
    }
}

impl core::fmt::Display for Mode {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())?;
        if let Some(r) = self.reason() {
            write!(f, " ({r})")?;
        }
        Ok(())
    }
}

/// The supervisor's thresholds, SI units. Every duration is converted to whole control periods
/// (rounded up) by [`SafetySupervisor::new`]; [`crate::calibrated::supervisor_config`] holds
/// the chair's values, each with its source.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupervisorConfig {
    /// The control period, s.
    pub control_dt_s: f64,
    /// How long the gyro may be missing or invalid before `Stop`, s. Without the pitch rate
    /// nothing can be balanced, and the step commands 0 N meanwhile: the chair, a pendulum of
    /// 0.13 s time constant, leans further every period. Short dropouts are ridden out; past
    /// this, resuming with a full-force lurch from an unknown attitude is worse than stopping.
    pub gyro_timeout_s: f64,
    /// How long the encoder may be missing or invalid before `Stop`, s (the same argument: no
    /// wheel position, no command).
    pub encoder_timeout_s: f64,
    /// How long the accelerometer may be missing or invalid before `Degraded`, s (the filter
    /// then predicts from the gyro alone).
    pub accel_degraded_s: f64,
    /// How long the filter may run on the gyro alone before `Land`, s: its angle drifts with
    /// the gyro's bias error.
    pub gyro_only_max_s: f64,
    /// How long a reading may stay within its resolution while the chair moves before it is
    /// stuck, s.
    pub stuck_s: f64,
    /// How long the gyro's reading may stay within its resolution *whatever the other sensors
    /// say* before it is stuck (`Stop`), s; `None` for a gyro that can legitimately read the
    /// same value for long (an exact, noiseless one, as a simulator has). A MEMS gyro's noise
    /// keeps a real one moving: the LPR510AL's 0.17 °/s RMS over its 140 Hz bandwidth against
    /// the 10-bit ADC's 0.32 °/s step leaves one code at most about two samples in three, so
    /// fifty in a row (50 ms at 1 kHz) is one chance in 10⁸ — a frozen converter or bus,
    /// found long before a chair balancing on the frozen rate has moved the 2° the
    /// motion-based test (`stuck_s`, `motion_angle_rad`) needs.
    pub gyro_frozen_s: Option<f64>,
    /// For an encoder on the motor, reading the wheel *relative to the frame*: how far the
    /// bias-corrected gyro may turn within `stuck_s` under an encoder that has not counted
    /// before the encoder is stuck (`Stop`), rad; `None` for an encoder reading the travel over
    /// the floor, which a chair pitching on the spot legitimately leaves still (then only
    /// `motion_angle_rad` on both angle sensors counts). On the motor a frame turning over a
    /// wheel that stays on the floor turns the motor, and the wheel would have to roll with the
    /// frame, locked to it, for the count to stand still — which no balancing loop holds.
    pub encoder_turn_rad: Option<f64>,
    /// The gyro's resolution, rad/s: a change of at most this is no change.
    pub gyro_resolution_rad_s: f64,
    /// The accelerometer tilt's resolution, rad.
    pub tilt_resolution_rad: f64,
    /// How far the other sensors must disagree with a reading that has stood still about the
    /// angle the chair turned through meanwhile for its standing still to count against it,
    /// rad: the gyro's integral against the accelerometer's change for the accelerometer and
    /// the encoder, the accelerometer's change against the frozen rate's integral for the gyro.
    pub motion_angle_rad: f64,
    /// The innovation gate, in the filter's standard deviations: a sample is an outlier when
    /// `residual² > gate² · variance` …
    pub innovation_gate_sigma: f64,
    /// … and `|residual|` exceeds this floor, rad (an accelerometer feels the chair's own
    /// acceleration, which no filter with a small R expects).
    pub innovation_floor_rad: f64,
    /// Consecutive outlier samples before `Degraded`.
    pub innovation_degraded_samples: u32,
    /// Consecutive outlier samples before `Land`.
    pub innovation_land_samples: u32,
    /// The gyro/accelerometer comparison's window, s (tumbling: each starts at a valid tilt
    /// and ends at the first valid tilt this long after).
    pub disagreement_window_s: f64,
    /// The largest difference, rad, between the angle change the bias-corrected gyro
    /// integrates over a window and the change of the accelerometer's tilt over it.
    pub disagreement_rad: f64,
    /// Consecutive windows in disagreement before `Land` (one is `Degraded`).
    pub disagreement_land_windows: u32,
    /// `K1` of the linearised plant `θ̈ = K1 θ + K2 u`, s⁻² (docs/model.md §2).
    pub linear_k1_s2: f64,
    /// `K2`, (kg m)⁻¹ (negative on the chair: a forward push pitches it back).
    pub linear_k2_per_kg_m: f64,
    /// The fraction of the physical capture bound treated as recoverable, in (0, 1].
    pub envelope_margin: f64,
    /// How long the state may be outside the envelope before `Land`, s.
    pub envelope_s: f64,
    /// The largest force passed on, N (also the `F` of the envelope).
    pub force_limit_n: f64,
    /// The slew limit, N/s (applied per period as `slew · dt`).
    pub slew_n_per_s: f64,
    /// A traction bound, N, if one is known (µ times the load on the wheels): commands beyond
    /// it count as beyond the drive's limit.
    pub traction_limit_n: Option<f64>,
    /// How long a command may exceed what the drive can deliver before `Degraded`, s.
    pub saturation_degraded_s: f64,
    /// … before `Land`, s.
    pub saturation_land_s: f64,
    /// The lowest plausible bus reading, V: below it the divider or converter has failed, and
    /// the reading is taken as missing, not as an empty battery.
    pub bus_min_plausible_v: f64,
    /// The highest plausible bus reading, V.
    pub bus_max_plausible_v: f64,
    /// The time constant of the low-pass on the bus voltage the levels are judged on, s (a
    /// catch draws 70 A for a fraction of a second, a 2.8 V sag that says nothing about the
    /// charge left).
    pub bus_filter_s: f64,
    /// Below this (filtered) the pack is nearly empty: `Degraded`, V.
    pub bus_warning_v: f64,
    /// Below this the pack is empty: `Land` while there is charge left to land with, V.
    pub bus_cutoff_v: f64,
    /// The warning clears above `bus_warning_v + bus_hysteresis_v`, V.
    pub bus_hysteresis_v: f64,
    /// The force limit's factor while the battery is low, in (0, 1].
    pub low_battery_force_scale: f64,
    /// How long a voltmeter that has read may give no plausible reading before `Degraded`, s.
    pub bus_timeout_s: f64,
    /// How long the controller may return non-finite forces before `Stop`, s.
    pub controller_timeout_s: f64,
}

/// Why a [`SupervisorConfig`] was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SupervisorConfigError {
    /// The field is out of range; `must` says what it must be.
    Field {
        /// The field's name.
        field: &'static str,
        /// Its constraint.
        must: &'static str,
    },
}

impl core::fmt::Display for SupervisorConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SupervisorConfigError::Field { field, must } => {
                write!(f, "supervisor configuration: {field} must be {must}")
            }
        }
    }
}

impl core::error::Error for SupervisorConfigError {}

fn field(field: &'static str, must: &'static str) -> SupervisorConfigError {
    SupervisorConfigError::Field { field, must }
}

fn check_positive(v: f64, name: &'static str) -> Result<(), SupervisorConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(field(name, "finite and > 0"))
    }
}

/// The weight of each new tilt in the smoothed tilt the stuck trackers take as evidence of
/// motion: a one-pole low-pass of five samples' time constant (50 ms at the filter's 100 Hz),
/// long against one noisy sample, short against `stuck_s`.
pub const TILT_SMOOTHING: f64 = 0.2;

/// How recently the gyro's reading must have changed for its turn alone to condemn a motor
/// encoder that has not counted (`encoder_turn_rad`), periods: a live gyro's noise moves it
/// within a few periods, while one frozen at a rate would "turn" under any encoder. At two
/// samples in three on one code, a live gyro stands still for five periods one time in twelve,
/// which only delays the verdict.
const GYRO_LIVE_PERIODS: u32 = 5;

/// The longest duration a threshold may hold, in periods: far beyond any run (11 days at
/// 1 kHz), small enough for a `u32` counter.
const MAX_PERIODS: f64 = 1e9;

impl SupervisorConfig {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SupervisorConfigError> {
        check_positive(self.control_dt_s, "control_dt_s")?;
        for (v, name) in [
            (self.gyro_timeout_s, "gyro_timeout_s"),
            (self.encoder_timeout_s, "encoder_timeout_s"),
            (self.accel_degraded_s, "accel_degraded_s"),
            (self.gyro_only_max_s, "gyro_only_max_s"),
            (self.stuck_s, "stuck_s"),
            (self.disagreement_window_s, "disagreement_window_s"),
            (self.envelope_s, "envelope_s"),
            (self.saturation_degraded_s, "saturation_degraded_s"),
            (self.saturation_land_s, "saturation_land_s"),
            (self.bus_filter_s, "bus_filter_s"),
            (self.bus_timeout_s, "bus_timeout_s"),
            (self.controller_timeout_s, "controller_timeout_s"),
        ] {
            check_positive(v, name)?;
            if v / self.control_dt_s > MAX_PERIODS {
                return Err(field(name, "at most 1e9 control periods"));
            }
        }
        for (v, name) in [
            (self.gyro_resolution_rad_s, "gyro_resolution_rad_s"),
            (self.tilt_resolution_rad, "tilt_resolution_rad"),
            (self.motion_angle_rad, "motion_angle_rad"),
            (self.innovation_gate_sigma, "innovation_gate_sigma"),
            (self.innovation_floor_rad, "innovation_floor_rad"),
            (self.disagreement_rad, "disagreement_rad"),
            (self.linear_k1_s2, "linear_k1_s2"),
            (self.force_limit_n, "force_limit_n"),
            (self.slew_n_per_s, "slew_n_per_s"),
            (self.bus_min_plausible_v, "bus_min_plausible_v"),
            (self.bus_hysteresis_v, "bus_hysteresis_v"),
        ] {
            check_positive(v, name)?;
        }
        // Squared in the working precision: Q16.48 ends at 32 768.
        if self.innovation_gate_sigma > 100.0 {
            return Err(field("innovation_gate_sigma", "at most 100"));
        }
        if self.innovation_floor_rad > core::f64::consts::PI {
            return Err(field("innovation_floor_rad", "at most π"));
        }
        if !(self.linear_k2_per_kg_m.is_finite() && self.linear_k2_per_kg_m != 0.0) {
            return Err(field("linear_k2_per_kg_m", "finite and not 0"));
        }
        for (v, name) in [
            (self.envelope_margin, "envelope_margin"),
            (self.low_battery_force_scale, "low_battery_force_scale"),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0) {
                return Err(field(name, "in (0, 1]"));
            }
        }
        if let Some(t) = self.traction_limit_n {
            check_positive(t, "traction_limit_n")?;
        }
        if let Some(t) = self.encoder_turn_rad {
            check_positive(t, "encoder_turn_rad")?;
        }
        if let Some(t) = self.gyro_frozen_s {
            check_positive(t, "gyro_frozen_s")?;
            if t / self.control_dt_s > MAX_PERIODS {
                return Err(field("gyro_frozen_s", "at most 1e9 control periods"));
            }
        }
        if self.innovation_degraded_samples == 0 {
            return Err(field("innovation_degraded_samples", "at least 1"));
        }
        if self.innovation_land_samples < self.innovation_degraded_samples {
            return Err(field(
                "innovation_land_samples",
                "at least innovation_degraded_samples",
            ));
        }
        if self.disagreement_land_windows == 0 {
            return Err(field("disagreement_land_windows", "at least 1"));
        }
        if self.gyro_only_max_s < self.accel_degraded_s {
            return Err(field("gyro_only_max_s", "at least accel_degraded_s"));
        }
        if self.saturation_land_s < self.saturation_degraded_s {
            return Err(field("saturation_land_s", "at least saturation_degraded_s"));
        }
        let in_order = self.bus_min_plausible_v < self.bus_cutoff_v
            && self.bus_cutoff_v < self.bus_warning_v
            && self.bus_warning_v + self.bus_hysteresis_v < self.bus_max_plausible_v;
        if !(self.bus_max_plausible_v.is_finite()
            && self.bus_warning_v.is_finite()
            && self.bus_cutoff_v.is_finite()
            && in_order)
        {
            return Err(field(
                "bus_cutoff_v",
                "between bus_min_plausible_v and bus_warning_v, with the warning plus its hysteresis below bus_max_plausible_v",
            ));
        }
        // The largest force is squared nowhere, but the envelope's bound must be a number.
        if !(self.hold_ratio(1.0).is_finite()) {
            return Err(field(
                "linear_k2_per_kg_m",
                "such that |K2| F / K1 is finite",
            ));
        }
        Ok(())
    }

    /// `|K2| F / K1` for the force limit times `scale`: `F/(M g)` on the paper's chair, the
    /// tangent of the steepest angle the force can hold.
    fn hold_ratio(&self, scale: f64) -> f64 {
        self.linear_k2_per_kg_m.abs() * self.force_limit_n * scale / self.linear_k1_s2
    }

    /// The envelope's pole `ω = √K1`, rad/s.
    pub fn envelope_pole_rad_s(&self) -> f64 {
        Real::sqrt(self.linear_k1_s2)
    }

    /// The physical capture bound on `|θ + θ̇/ω|` for the force limit times `scale` (1, or
    /// `low_battery_force_scale`): `atan(|K2| F / K1)`, rad (module docs), before the margin.
    pub fn capture_angle_rad(&self, scale: f64) -> f64 {
        Real::atan2(self.hold_ratio(scale), 1.0)
    }

    /// The envelope the supervisor enforces: `|θ + θ̇/ω| ≤` this (the capture bound times
    /// `envelope_margin`), rad.
    pub fn envelope_rad(&self, scale: f64) -> f64 {
        self.envelope_margin * self.capture_angle_rad(scale)
    }

    /// Whether `(θ, θ̇)` lies inside the enforced envelope at full force.
    pub fn inside_envelope(&self, theta_rad: f64, theta_dot_rad_s: f64) -> bool {
        (theta_rad + theta_dot_rad_s / self.envelope_pole_rad_s()).abs() <= self.envelope_rad(1.0)
    }

    /// A duration in whole control periods, rounded up (at least 1).
    pub fn periods(&self, seconds: f64) -> u32 {
        let x = seconds / self.control_dt_s;
        // Validated: 0 < x ≤ 1e9; `as` truncates (and saturates, NaN → 0).
        #[allow(clippy::as_conversions)]
        let n = x as u32;
        #[allow(clippy::as_conversions)]
        let below = (n as f64) < x * (1.0 - 1e-12);
        if below {
            n.saturating_add(1).max(1)
        } else {
            n.max(1)
        }
    }
}

/// A reading's freeze tracker: its value when it last changed, the period of the change, and
/// what the other sensors read then (the gyro's integrated angle, the smoothed tilt).
#[derive(Clone, Copy, Debug, Default)]
struct Freeze<T, V> {
    last: V,
    since: u32,
    angle: T,
    tilt: T,
}

impl<T: Real, V: Copy> Freeze<T, V> {
    #[inline(always)]
    fn changed(&mut self, value: V, tick: u32, angle: T, tilt: T) {
        self.last = value;
        self.since = tick;
        self.angle = angle;
        self.tilt = tilt;
    }
}

/// The gyro/accelerometer window: where it started (the tilt, the gyro's integrated angle,
/// the period) and how many windows in a row disagreed.
#[derive(Clone, Copy, Debug, Default)]
struct Window<T> {
    active: bool,
    start_tilt: T,
    start_angle: T,
    since: u32,
    failures: u32,
}

/// The supervisor's constants in the working precision and in periods.
#[derive(Clone, Copy, Debug)]
struct Limits<T> {
    dt: T,
    gyro_timeout: u32,
    encoder_timeout: u32,
    accel_degraded: u32,
    accel_land: u32,
    stuck: u32,
    /// `gyro_frozen_s` in periods, `u32::MAX` when none.
    gyro_frozen: u32,
    /// `encoder_turn_rad`, `T::MAX` when none.
    encoder_turn: T,
    gyro_resolution: T,
    tilt_resolution: T,
    motion_angle: T,
    gate2: T,
    floor2: T,
    innovation_degraded: u32,
    innovation_land: u32,
    window: u32,
    disagreement: T,
    disagreement_land: u32,
    inverse_pole: T,
    envelope: T,
    envelope_low: T,
    envelope_periods: u32,
    force_limit: T,
    low_force_limit: T,
    slew: T,
    /// The traction bound, `T::MAX` when none is known.
    traction: T,
    saturation_degraded: u32,
    saturation_land: u32,
    bus_min: T,
    bus_max: T,
    bus_alpha: T,
    bus_warning: T,
    bus_clear: T,
    bus_cutoff: T,
    bus_timeout: u32,
    controller_timeout: u32,
    tilt_smoothing: T,
}

/// What the supervisor remembers between periods.
#[derive(Clone, Copy, Debug, Default)]
struct Memory<T> {
    /// The last period's tick.
    tick: u32,
    /// The latched `Land` or `Stop`, as a [`Mode::code`] (0: none).
    latched: u8,
    /// This period's mode, as a code, and as a [`Mode`] (decoded when the code changes).
    code: u8,
    mode: Mode,
    last_force: T,
    /// The force limit now (lower while the battery is low).
    force_limit: T,
    /// The envelope's bound now (narrower while the battery is low).
    envelope: T,
    /// The force the command is judged against without a drive model: the force limit, or
    /// the traction bound if lower.
    headroom: T,
    gyro_bad: u32,
    gyro_issue: u8,
    /// The period of the last valid tilt.
    tilt_at: u32,
    tilt_issue: u8,
    encoder_bad: u32,
    encoder_issue: u8,
    /// The bias-corrected gyro's angle, integrated over the valid samples (rad; re-based to 0
    /// once past 1 rad, the trackers' references with it).
    angle: T,
    gyro_freeze: Freeze<T, T>,
    tilt_freeze: Freeze<T, T>,
    encoder_freeze: Freeze<T, i32>,
    /// The smoothed tilt, rad (the stuck trackers' evidence).
    tilt: T,
    /// Whether the last period brought a tilt sample to judge in this one (`pending_tilt`,
    /// if it was valid, and the filter's `pending_innovation`, if it formed one).
    pending: bool,
    pending_tilt: Option<T>,
    pending_innovation: Option<upright_estimation::Innovation<T>>,
    outliers: u32,
    window: Window<T>,
    /// The estimator's mode code, decided when a sample is judged (`tilt_sample`).
    estimator_code: u8,
    outside: u32,
    saturated: u32,
    bus: Option<T>,
    bus_low: bool,
    bus_missing: u32,
    controller_bad: u32,
}

/// The safety supervisor (module docs), generic over the working precision.
#[derive(Clone, Debug)]
pub struct SafetySupervisor<T> {
    k: Limits<T>,
    m: Memory<T>,
}

// Mode codes (`Mode::code`): the severity in the top two bits, the reason's code below.
const DEGRADED: u8 = 1 << 6;
const LAND: u8 = 2 << 6;
const STOP: u8 = 3 << 6;
const GYRO: u8 = 1;
const ACCELEROMETER: u8 = 4;
const ENCODER: u8 = 7;
const MISSING: u8 = 0;
const INVALID: u8 = 1;
const STUCK: u8 = 2;
const BUS_LOW: u8 = 10;
const BUS_EXHAUSTED: u8 = 11;
const BUS_MISSING: u8 = 12;
const INNOVATION: u8 = 13;
const DISAGREEMENT: u8 = 14;
const ENVELOPE: u8 = 15;
const DRIVE_HEADROOM: u8 = 16;
const CONTROLLER: u8 = 17;

/// The code of the worse of two modes' codes (the first of equal severity).
#[inline(always)]
fn worse(a: u8, b: u8) -> u8 {
    if (b >> 6) > (a >> 6) {
        b
    } else {
        a
    }
}

/// [`SensorIssue`]'s offset in a reason code.
#[inline(always)]
fn sensor_issue(fault: Fault) -> u8 {
    match fault {
        Fault::GyroRange | Fault::TiltRange | Fault::EncoderRange => INVALID,
        _ => MISSING,
    }
}

impl Reason {
    /// The reason of a [`Reason::code`] (`None` for codes no reason has).
    pub fn from_code(code: u8) -> Option<Reason> {
        let sensor = |o: u8| match o {
            MISSING => SensorIssue::Missing,
            INVALID => SensorIssue::Invalid,
            _ => SensorIssue::Stuck,
        };
        Some(match code {
            1..=3 => Reason::Gyro(sensor(code - GYRO)),
            4..=6 => Reason::Accelerometer(sensor(code - ACCELEROMETER)),
            7..=9 => Reason::Encoder(sensor(code - ENCODER)),
            BUS_LOW => Reason::BusVoltage(BusIssue::Low),
            BUS_EXHAUSTED => Reason::BusVoltage(BusIssue::Exhausted),
            BUS_MISSING => Reason::BusVoltage(BusIssue::Missing),
            INNOVATION => Reason::Estimator(EstimatorIssue::Innovation),
            DISAGREEMENT => Reason::Estimator(EstimatorIssue::Disagreement),
            ENVELOPE => Reason::Envelope,
            DRIVE_HEADROOM => Reason::DriveHeadroom,
            CONTROLLER => Reason::Controller,
            _ => return None,
        })
    }
}

impl Mode {
    /// The mode of a [`Mode::code`] (`None` for codes no mode has), for reading logs and the
    /// processor-in-the-loop protocol.
    pub fn from_code(code: u8) -> Option<Mode> {
        if code == 0 {
            return Some(Mode::Normal);
        }
        let r = Reason::from_code(code & 0x3F)?;
        Some(match code >> 6 {
            1 => Mode::Degraded(r),
            2 => Mode::Land(r),
            3 => Mode::Stop(r),
            _ => return None,
        })
    }
}

impl<T: Real> SafetySupervisor<T> {
    /// A supervisor of a validated configuration.
    pub fn new(config: &SupervisorConfig) -> Result<Self, SupervisorConfigError> {
        config.validate()?;
        let c = T::from_f64;
        let p = |s: f64| config.periods(s);
        let low = config.low_battery_force_scale;
        let gate2 = config.innovation_gate_sigma * config.innovation_gate_sigma;
        // The envelope in the working precision (module docs): no double-precision
        // transcendental functions on a chip whose FPU is single precision.
        let pole = c(config.linear_k1_s2).sqrt();
        let ratio = c(config.hold_ratio(1.0));
        let margin = c(config.envelope_margin);
        let envelope = margin * ratio.atan2(T::ONE);
        let envelope_low = margin * (ratio * c(low)).atan2(T::ONE);
        let k = Limits {
            dt: c(config.control_dt_s),
            gyro_timeout: p(config.gyro_timeout_s),
            encoder_timeout: p(config.encoder_timeout_s),
            accel_degraded: p(config.accel_degraded_s),
            accel_land: p(config.gyro_only_max_s),
            stuck: p(config.stuck_s),
            gyro_frozen: config.gyro_frozen_s.map_or(u32::MAX, p),
            encoder_turn: config.encoder_turn_rad.map_or(T::MAX, c),
            gyro_resolution: c(config.gyro_resolution_rad_s),
            tilt_resolution: c(config.tilt_resolution_rad),
            motion_angle: c(config.motion_angle_rad),
            gate2: c(gate2),
            floor2: c(config.innovation_floor_rad * config.innovation_floor_rad),
            innovation_degraded: config.innovation_degraded_samples,
            innovation_land: config.innovation_land_samples,
            window: p(config.disagreement_window_s),
            disagreement: c(config.disagreement_rad),
            disagreement_land: config.disagreement_land_windows,
            inverse_pole: T::ONE / pole,
            envelope,
            envelope_low,
            envelope_periods: p(config.envelope_s),
            force_limit: c(config.force_limit_n),
            low_force_limit: c(config.force_limit_n * low),
            slew: c(config.slew_n_per_s * config.control_dt_s),
            traction: config.traction_limit_n.map_or(T::MAX, c),
            saturation_degraded: p(config.saturation_degraded_s),
            saturation_land: p(config.saturation_land_s),
            bus_min: c(config.bus_min_plausible_v),
            bus_max: c(config.bus_max_plausible_v),
            // One pole, forward Euler: stable for any dt below the time constant, and exactly
            // the reading itself when dt ≥ τ.
            bus_alpha: c((config.control_dt_s / config.bus_filter_s).min(1.0)),
            bus_warning: c(config.bus_warning_v),
            bus_clear: c(config.bus_warning_v + config.bus_hysteresis_v),
            bus_cutoff: c(config.bus_cutoff_v),
            bus_timeout: p(config.bus_timeout_s),
            controller_timeout: p(config.controller_timeout_s),
            tilt_smoothing: c(TILT_SMOOTHING),
        };
        let mut s = SafetySupervisor {
            k,
            m: Memory::default(),
        };
        s.m = s.fresh();
        Ok(s)
    }

    /// The memory at power-up.
    fn fresh(&self) -> Memory<T> {
        Memory {
            force_limit: self.k.force_limit,
            envelope: self.k.envelope,
            headroom: self.k.force_limit.min(self.k.traction),
            ..Memory::default()
        }
    }

    /// The mode decided in the last period.
    pub fn current(&self) -> Mode {
        self.m.mode
    }

    /// The force passed on in the last period, N.
    pub fn last_force(&self) -> T {
        self.m.last_force
    }

    /// Clears a latched `Land` or `Stop` and every run (after the chair has landed and been
    /// restarted, say); the bus voltage's filter is kept, it belongs to the battery.
    pub fn reset(&mut self) {
        let old = self.m;
        let tick = old.tick;
        let mut m = Memory {
            tick,
            tilt_at: tick,
            bus: old.bus,
            bus_low: old.bus_low,
            force_limit: old.force_limit,
            envelope: old.envelope,
            headroom: old.headroom,
            ..self.fresh()
        };
        m.gyro_freeze.since = tick;
        m.tilt_freeze.since = tick;
        m.encoder_freeze.since = tick;
        self.m = m;
    }

    /// The gyro and the encoder, every period; the accelerometer's validity. The worst of
    /// their mode codes.
    #[inline(always)]
    fn sensors(&mut self, input: &SupervisorInput<T>) -> u8 {
        let (k, m) = (&self.k, &mut self.m);
        let started = input.estimate.started;
        let tick = input.tick;
        let mut code = 0;

        // Gyro.
        match input.gyro {
            Ok(rate) => {
                m.gyro_bad = 0;
                m.angle = (rate - input.estimate.bias).mul_add(k.dt, m.angle);
                let f = &mut m.gyro_freeze;
                if !started || (rate - f.last).abs() > k.gyro_resolution {
                    f.changed(rate, tick, m.angle, m.tilt);
                } else {
                    let held = tick.wrapping_sub(f.since);
                    if held >= k.gyro_frozen {
                        // Noise alone would have moved it by now.
                        code = STOP | (GYRO + STUCK);
                    } else if held >= k.stuck {
                        // A steady rate is a steady turn: only an accelerometer that turned
                        // otherwise than the frozen reading says counts against it.
                        let turned = m.angle - f.angle;
                        if ((m.tilt - f.tilt) - turned).abs() > k.motion_angle {
                            code = STOP | (GYRO + STUCK);
                        }
                    }
                }
            }
            Err(fault) => {
                // A gyro that returns is judged afresh: its absence is not its standing still.
                let f = &mut m.gyro_freeze;
                f.changed(f.last, tick, m.angle, m.tilt);
                m.gyro_bad = m.gyro_bad.saturating_add(1);
                m.gyro_issue = sensor_issue(fault);
                let severity = if m.gyro_bad >= k.gyro_timeout {
                    STOP
                } else {
                    DEGRADED
                };
                code = severity | (GYRO + m.gyro_issue);
            }
        }

        // Accelerometer: its runs (its samples are judged a period later, `tilt_sample`).
        match input.tilt {
            Some(Ok(_)) => m.tilt_at = tick,
            Some(Err(fault)) => m.tilt_issue = sensor_issue(fault),
            None => {}
        }
        let since_tilt = tick.wrapping_sub(m.tilt_at);
        if since_tilt >= k.accel_degraded {
            let severity = if since_tilt >= k.accel_land {
                LAND
            } else {
                DEGRADED
            };
            code = worse(code, severity | (ACCELEROMETER + m.tilt_issue));
        } else if tick.wrapping_sub(m.tilt_freeze.since) >= k.stuck
            && (m.angle - m.tilt_freeze.angle).abs() > k.motion_angle
        {
            // The gyro turned while the tilt stood still.
            code = worse(code, LAND | (ACCELEROMETER + STUCK));
        }

        // Encoder.
        match input.encoder {
            Ok(counts) => {
                m.encoder_bad = 0;
                let f = &mut m.encoder_freeze;
                if !started || counts != f.last {
                    f.changed(counts, tick, m.angle, m.tilt);
                } else if tick.wrapping_sub(f.since) >= k.stuck
                    && ((m.angle - f.angle).abs() > k.encoder_turn
                        && tick.wrapping_sub(m.gyro_freeze.since) < GYRO_LIVE_PERIODS
                        || (m.angle - f.angle).abs() > k.motion_angle
                            && (m.tilt - f.tilt).abs() > k.motion_angle)
                {
                    // Both angle sensors must have seen the turn: a gyro frozen at a rate the
                    // chair does not have is the gyro's fault, not the wheel's. (A still wheel
                    // under a pitching chair is rigid rolling, which a balancing loop never
                    // holds for long.)
                    code = worse(code, STOP | (ENCODER + STUCK));
                }
            }
            Err(fault) => {
                m.encoder_bad = m.encoder_bad.saturating_add(1);
                m.encoder_issue = sensor_issue(fault);
                let severity = if m.encoder_bad >= k.encoder_timeout {
                    STOP
                } else {
                    DEGRADED
                };
                code = worse(code, severity | (ENCODER + m.encoder_issue));
            }
        }
        code
    }

    /// The last period's valid tilt and innovation: the tilt's freeze tracker and smoothing,
    /// the innovation gate, the gyro/accelerometer window. Judged a period late so that the
    /// filter's period, the step's most expensive, stays light.
    #[inline(always)]
    fn tilt_sample(&mut self, input: &SupervisorInput<T>) {
        let (k, m) = (&self.k, &mut self.m);
        if !m.pending {
            return;
        }
        m.pending = false;
        if let Some(i) = m.pending_innovation {
            let r2 = i.residual * i.residual;
            let outlier = r2 > k.gate2 * i.variance && r2 > k.floor2;
            m.outliers = if outlier {
                m.outliers.saturating_add(1)
            } else {
                0
            };
        }
        if let Some(tilt) = m.pending_tilt {
            Self::tilt_judged(k, m, tilt, input.tick, input.estimate.started);
        }
        let mut code = 0;
        if m.outliers >= k.innovation_degraded {
            let severity = if m.outliers >= k.innovation_land {
                LAND
            } else {
                DEGRADED
            };
            code = severity | INNOVATION;
        }
        let failures = m.window.failures;
        if failures > 0 {
            let severity = if failures >= k.disagreement_land {
                LAND
            } else {
                DEGRADED
            };
            code = worse(code, severity | DISAGREEMENT);
        }
        m.estimator_code = code;
    }

    /// A valid tilt: its freeze tracker, the smoothed tilt, the window.
    #[inline(always)]
    fn tilt_judged(k: &Limits<T>, m: &mut Memory<T>, tilt: T, tick: u32, started: bool) {
        // The evidence of motion the other trackers take from the accelerometer is smoothed:
        // one noisy sample (0.5° of noise, more on a rough floor) must not read as the chair
        // turning.
        m.tilt = if started {
            k.tilt_smoothing.mul_add(tilt - m.tilt, m.tilt)
        } else {
            tilt
        };
        let f = &mut m.tilt_freeze;
        if !started || (tilt - f.last).abs() > k.tilt_resolution {
            f.changed(tilt, tick, m.angle, tilt);
        }
        let w = &mut m.window;
        let full = tick.wrapping_sub(w.since) >= k.window;
        if w.active && full {
            let seen = tilt - w.start_tilt;
            let turned = m.angle - w.start_angle;
            w.failures = if (turned - seen).abs() > k.disagreement {
                w.failures.saturating_add(1)
            } else {
                0
            };
        }
        if !w.active || full {
            w.active = true;
            w.start_tilt = tilt;
            w.start_angle = m.angle;
            w.since = tick;
        }
        // Keep the integrated angle small (single precision): move it and every reference
        // to it by the same amount.
        if m.angle.abs() > T::ONE {
            let shift = m.angle;
            m.angle = T::ZERO;
            m.gyro_freeze.angle -= shift;
            m.tilt_freeze.angle -= shift;
            m.encoder_freeze.angle -= shift;
            m.window.start_angle -= shift;
        }
    }

    /// The battery, the estimator, the envelope, the drive's headroom and the controller.
    #[inline(always)]
    fn checks(&mut self, input: &SupervisorInput<T>, finite: bool) -> u8 {
        let (k, m) = (&self.k, &mut self.m);
        let mut code = 0;

        // Bus voltage: filtered level, warning with hysteresis, cut-off, loss.
        match input.bus_voltage {
            Some(v) if v >= k.bus_min && v <= k.bus_max => {
                m.bus_missing = 0;
                m.bus = Some(match m.bus {
                    Some(f) => k.bus_alpha.mul_add(v - f, f),
                    None => v,
                });
            }
            // NaN fails both comparisons above and lands here.
            _ => {
                if m.bus.is_some() {
                    m.bus_missing = m.bus_missing.saturating_add(1);
                }
            }
        }
        if let Some(level) = m.bus {
            let low = if level < k.bus_warning {
                true
            } else if level > k.bus_clear {
                false
            } else {
                m.bus_low
            };
            if low != m.bus_low {
                m.bus_low = low;
                m.force_limit = if low {
                    k.low_force_limit
                } else {
                    k.force_limit
                };
                m.envelope = if low { k.envelope_low } else { k.envelope };
                m.headroom = m.force_limit.min(k.traction);
            }
            code = if level < k.bus_cutoff {
                LAND | BUS_EXHAUSTED
            } else if low {
                DEGRADED | BUS_LOW
            } else if m.bus_missing >= k.bus_timeout {
                DEGRADED | BUS_MISSING
            } else {
                0
            };
        }

        // The estimator, as judged at its last sample.
        if input.gyro.is_err() {
            // A window with a gap in the gyro says nothing: start again at the next tilt.
            m.window.active = false;
        }
        code = worse(code, m.estimator_code);

        // The controller (its refusal of a measurement is a fault of the period).
        let refused = input.fault.is_some() && matches!(input.fault, Some(Fault::Controller(_)));
        m.controller_bad = if finite && !refused {
            0
        } else {
            m.controller_bad.saturating_add(1)
        };
        if m.controller_bad > 0 {
            let severity = if m.controller_bad >= k.controller_timeout {
                STOP
            } else {
                DEGRADED
            };
            code = worse(code, severity | CONTROLLER);
        }

        // The envelope and the drive's headroom, where the state was measured.
        if input.fault.is_none() && input.estimate.started {
            let s = &input.measurement;
            let xi = s.theta_dot.mul_add(k.inverse_pole, s.theta);
            // A NaN state compares false, so it counts as outside.
            let inside = xi.abs() <= m.envelope;
            m.outside = if inside {
                0
            } else {
                m.outside.saturating_add(1)
            };
            if m.outside >= k.envelope_periods {
                code = worse(code, LAND | ENVELOPE);
            }

            let available = match input.drive_force_limit {
                Some(f) => f.min(k.traction),
                None => m.headroom,
            };
            m.saturated = if finite && input.force.abs() > available {
                m.saturated.saturating_add(1)
            } else {
                0
            };
            if m.saturated >= k.saturation_degraded {
                let severity = if m.saturated >= k.saturation_land {
                    LAND
                } else {
                    DEGRADED
                };
                code = worse(code, severity | DRIVE_HEADROOM);
            }
        }
        code
    }
}

impl<T: Real> Supervisor<T> for SafetySupervisor<T> {
    fn review(&mut self, input: &SupervisorInput<T>) -> Verdict<T> {
        let finite = input.force.is_finite();
        self.tilt_sample(input);
        // In the order of the module docs' table: of equal severity the first is reported.
        let now = worse(self.sensors(input), self.checks(input, finite));
        let m = &mut self.m;
        m.tick = input.tick;
        if let Some(tilt) = input.tilt {
            m.pending = true;
            m.pending_tilt = tilt.ok();
            m.pending_innovation = input.estimate.innovation;
        }
        // Latch a landing unless something is latched; a stop over anything but a stop.
        let severity = now >> 6;
        if (severity == 3 && m.latched >> 6 != 3) || (severity == 2 && m.latched == 0) {
            m.latched = now;
        }
        let code = if m.latched != 0 { m.latched } else { now };
        if code != m.code {
            m.code = code;
            m.mode = Mode::from_code(code).unwrap_or(Mode::Normal);
        }
        if code >> 6 == 3 {
            // The bypass: a stop is declared when the command can no longer be trusted.
            m.last_force = T::ZERO;
            return Verdict::Stop;
        }
        let limit = m.force_limit;
        let target = if finite {
            input.force.clamp_to(-limit, limit)
        } else {
            T::ZERO
        };
        let slewed = target.clamp_to(m.last_force - self.k.slew, m.last_force + self.k.slew);
        m.last_force = slewed;
        Verdict::Force(slewed)
    }

    #[inline(always)]
    fn mode(&self) -> Mode {
        self.m.mode
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrated::supervisor_config;
    use crate::step::EstimateView;
    use std::vec::Vec;
    use upright_control::{Measurement, Signal};
    use upright_estimation::Innovation;

    fn cfg() -> SupervisorConfig {
        supervisor_config()
    }

    /// A healthy reading's noise: steps of ±0.0033 rad/s on the gyro (over its 0.0028
    /// resolution), ±0.003 rad on the tilt (over 0.002), never the same value for long.
    fn gyro_noise(k: u32) -> f64 {
        0.01 * (f64::from(k.wrapping_mul(7919) % 7) - 3.0) / 3.0
    }
    fn tilt_noise(k: u32) -> f64 {
        0.003 * (f64::from((k / 10).wrapping_mul(31) % 5) - 2.0)
    }

    /// A healthy period `k` of a still chair: every reading fresh and valid, the tilt every
    /// tenth period, a full battery, the filter started, no innovation.
    fn healthy(k: u32) -> SupervisorInput<f64> {
        SupervisorInput {
            tick: k,
            dt: 1e-3,
            measurement: Measurement::default(),
            force: 0.0,
            fault: None,
            tilt_fault: None,
            gyro: Ok(gyro_noise(k)),
            tilt: (k % 10 == 0).then_some(Ok(tilt_noise(k))),
            encoder: Ok(0),
            bus_voltage: Some(25.0),
            estimate: EstimateView {
                started: true,
                angle: 0.0,
                bias: 0.0,
                innovation: None,
            },
            drive_force_limit: None,
        }
    }

    /// Reviews periods `from..to`, each `healthy(k)` changed by `edit`; returns (mode, verdict).
    fn fly(
        s: &mut SafetySupervisor<f64>,
        range: core::ops::Range<u32>,
        mut edit: impl FnMut(u32, &mut SupervisorInput<f64>),
    ) -> Vec<(Mode, Verdict<f64>)> {
        range
            .map(|k| {
                let mut i = healthy(k);
                edit(k, &mut i);
                let v = s.review(&i);
                (s.mode(), v)
            })
            .collect()
    }

    fn modes(v: &[(Mode, Verdict<f64>)]) -> Vec<Mode> {
        v.iter().map(|(m, _)| *m).collect()
    }

    /// The first index at which the mode is not `Normal`, with that mode.
    fn first_change(v: &[(Mode, Verdict<f64>)]) -> Option<(usize, Mode)> {
        v.iter()
            .position(|(m, _)| *m != Mode::Normal)
            .map(|i| (i, v[i].0))
    }

    fn supervisor() -> SafetySupervisor<f64> {
        SafetySupervisor::new(&cfg()).unwrap()
    }

    #[test]
    fn a_healthy_still_chair_is_normal_for_a_minute() {
        let mut s = supervisor();
        let v = fly(&mut s, 0..60_000, |_, i| i.force = 10.0);
        assert!(modes(&v).iter().all(|m| *m == Mode::Normal));
        assert_eq!(v.last().unwrap().1, Verdict::Force(10.0));
    }

    #[test]
    fn a_gyro_run_degrades_at_once_and_stops_after_its_timeout() {
        let n = cfg().periods(cfg().gyro_timeout_s) as usize;
        assert_eq!(n, 100, "0.1 s at 1 kHz");
        for (fault, issue) in [
            (Fault::GyroRead, SensorIssue::Missing),
            (Fault::GyroStale, SensorIssue::Missing),
            (Fault::GyroRange, SensorIssue::Invalid),
        ] {
            let mut s = supervisor();
            fly(&mut s, 0..1000, |_, i| i.force = 50.0);
            let v = fly(&mut s, 1000..1000 + n as u32, |_, i| {
                i.gyro = Err(fault);
                i.fault = Some(fault);
            });
            let r = Reason::Gyro(issue);
            for (j, (m, _)) in v.iter().enumerate().take(n - 1) {
                assert_eq!(*m, Mode::Degraded(r), "{fault:?}, period {j} of the run");
            }
            assert_eq!(v[n - 1], (Mode::Stop(r), Verdict::Stop), "{fault:?}");
            // Latched: the gyro's return does not undo a stop.
            let v = fly(&mut s, 2000..2100, |_, _| {});
            assert!(v.iter().all(|x| *x == (Mode::Stop(r), Verdict::Stop)));
            s.reset();
            let v = fly(&mut s, 3000..3010, |_, _| {});
            assert_eq!(v.last().unwrap().0, Mode::Normal);
        }
    }

    #[test]
    fn a_gyro_run_shorter_than_its_timeout_is_ridden_out() {
        let n = cfg().periods(cfg().gyro_timeout_s);
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        fly(&mut s, 1000..1000 + n - 1, |_, i| {
            i.gyro = Err(Fault::GyroRead)
        });
        let v = fly(&mut s, 1000 + n - 1..1010 + n, |_, _| {});
        assert_eq!(v.last().unwrap().0, Mode::Normal);
    }

    #[test]
    fn a_frozen_gyro_stops_once_the_accelerometer_has_seen_the_chair_turn_otherwise() {
        let n = cfg().periods(cfg().stuck_s) as usize;
        // The motion-based test alone (the chair's own supervisor also finds a reading that
        // does not move at all sooner, `gyro_frozen_s`: the next test).
        let mut s = SafetySupervisor::new(&SupervisorConfig {
            gyro_frozen_s: None,
            ..cfg()
        })
        .unwrap();
        fly(&mut s, 0..1000, |_, _| {});
        // From period 1000 the gyro reads 0.5 rad/s and nothing else while the chair (by the
        // accelerometer) stands still: in 70 ms it has "turned" 2°, which the accelerometer
        // denies, and the reading has not changed for `stuck_s`.
        let v = fly(&mut s, 1000..1000 + n as u32 + 1, |_, i| i.gyro = Ok(0.5));
        // The reading changed at period 1000 (its new value): stuck `n` periods later.
        assert_eq!(
            first_change(&v),
            Some((n, Mode::Stop(Reason::Gyro(SensorIssue::Stuck))))
        );
        assert_eq!(v[n].1, Verdict::Stop);
    }

    #[test]
    fn a_steady_gyro_is_not_stuck_when_the_chair_turns_with_it_or_stands_still() {
        let mut s = supervisor();
        // A steady 0.2 rad/s turn for 2 s (with a live gyro's noise), the accelerometer
        // agreeing.
        let v = fly(&mut s, 0..2000, |k, i| {
            i.gyro = Ok(0.2 + gyro_noise(k));
            if let Some(t) = i.tilt.as_mut() {
                *t = Ok(0.2 * f64::from(k) * 1e-3 + tilt_noise(k));
            }
            i.encoder = Ok(i32::try_from(k).unwrap());
        });
        assert_eq!(first_change(&v), None);
        // A gyro that reads exactly 0 on a chair that stands still (a noise-free simulator),
        // for a supervisor told that its gyro can.
        let mut s = SafetySupervisor::new(&SupervisorConfig {
            gyro_frozen_s: None,
            ..cfg()
        })
        .unwrap();
        let v = fly(&mut s, 0..5000, |_, i| i.gyro = Ok(0.0));
        assert_eq!(first_change(&v), None);
    }

    #[test]
    fn a_gyro_that_stops_moving_at_all_is_stuck_whatever_the_others_say() {
        // The chair's gyro (its noise moves it every few periods) freezes at its last value on
        // a still chair, so nothing else shows a turn: stuck `gyro_frozen_s` after its last
        // change, not before.
        let c = cfg();
        let n = c.periods(c.gyro_frozen_s.unwrap()) as usize;
        assert_eq!(n, 50);
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        let last = gyro_noise(999);
        let v = fly(&mut s, 1000..1100, |_, i| i.gyro = Ok(last));
        let stop = Mode::Stop(Reason::Gyro(SensorIssue::Stuck));
        let (at, mode) = first_change(&v).unwrap();
        assert_eq!(mode, stop);
        // Its last change was at period 999 or a little before (the noise repeats values).
        assert!((n - 8..n).contains(&at), "stuck at {at}");
        // A gyro that comes back after a dropout is not frozen for the time it was away.
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        fly(&mut s, 1000..1090, |_, i| i.gyro = Err(Fault::GyroRead));
        let v = fly(&mut s, 1090..1100, |_, _| {});
        assert_eq!(v.last().unwrap().0, Mode::Normal);
    }

    #[test]
    fn a_motor_encoder_that_stops_counting_under_a_turning_frame_is_stuck_and_a_frozen_gyro_is_not_blamed_on_it(
    ) {
        let c = cfg();
        let n = c.periods(c.stuck_s) as usize;
        // The frame turns at 0.2 rad/s (gyro and accelerometer agree) and the wheel's encoder
        // on the motor stands still from period 1000: after `stuck_s` the gyro has turned
        // 1.1°, beyond `encoder_turn_rad`, and far less than the 2° both sensors would need.
        let mut s = supervisor();
        let turning = |k: u32, i: &mut SupervisorInput<f64>| {
            i.gyro = Ok(0.2 + gyro_noise(k));
            if let Some(t) = i.tilt.as_mut() {
                *t = Ok(0.2 * f64::from(k) * 1e-3 + tilt_noise(k));
            }
            i.encoder = Ok(i32::try_from(k.min(1000)).unwrap());
        };
        let v = fly(&mut s, 0..1200, turning);
        let (at, mode) = first_change(&v).unwrap();
        assert_eq!(mode, Mode::Stop(Reason::Encoder(SensorIssue::Stuck)));
        assert_eq!(at, 1000 + n);
        // Without the rule (an encoder over the floor) the same run is not judged so soon.
        let mut s = SafetySupervisor::new(&SupervisorConfig {
            encoder_turn_rad: None,
            ..cfg()
        })
        .unwrap();
        let v = fly(&mut s, 0..1000 + n as u32 + 1, turning);
        assert_eq!(first_change(&v), None);
    }

    #[test]
    fn an_accelerometer_run_degrades_then_lands() {
        let c = cfg();
        let (nd, nl) = (c.periods(c.accel_degraded_s), c.periods(c.gyro_only_max_s));
        assert_eq!((nd, nl), (50, 2000));
        for (fault, issue) in [
            (Fault::TiltRead, SensorIssue::Missing),
            (Fault::TiltStale, SensorIssue::Missing),
            (Fault::TiltRange, SensorIssue::Invalid),
        ] {
            let mut s = supervisor();
            fly(&mut s, 0..1001, |_, _| {});
            // The last valid tilt was at period 1000; from 1010 each due tilt fails.
            let v = fly(&mut s, 1001..1000 + nl + 1, |_, i| {
                if i.tilt.is_some() {
                    i.tilt = Some(Err(fault));
                    i.tilt_fault = Some(fault);
                }
            });
            let r = Reason::Accelerometer(issue);
            // Period 1000 + j is index j − 1.
            let at = |periods: u32| v[(periods - 1) as usize].0;
            assert_eq!(at(nd - 1), Mode::Normal, "{fault:?}");
            assert_eq!(at(nd), Mode::Degraded(r), "{fault:?}");
            assert_eq!(at(nl - 1), Mode::Degraded(r), "{fault:?}");
            assert_eq!(at(nl), Mode::Land(r), "{fault:?}");
            // The landing is requested, and the loop keeps balancing: the force passes.
            let v = fly(&mut s, 5000..5010, |_, i| i.force = 30.0);
            assert!(v.iter().all(|(m, _)| m.requests_landing()));
            assert!(matches!(v.last().unwrap().1, Verdict::Force(f) if f == 30.0));
        }
    }

    #[test]
    fn a_frozen_accelerometer_lands_once_the_gyro_has_turned() {
        let n = cfg().periods(cfg().stuck_s) as usize;
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        // From 1000 the chair turns at 0.5 rad/s by the gyro; the tilt stays at 0.1 exactly.
        let v = fly(&mut s, 1000..1000 + n as u32 + 2, |k, i| {
            i.gyro = Ok(0.5 + gyro_noise(k));
            if i.tilt.is_some() {
                i.tilt = Some(Ok(0.1));
            }
            i.encoder = Ok(i32::try_from(k).unwrap());
        });
        // The tilt changed (to 0.1) at period 1000, judged in 1001 (a sample is judged in the
        // period after it arrives): stuck `n` periods after that.
        assert_eq!(
            first_change(&v),
            Some((n + 1, Mode::Land(Reason::Accelerometer(SensorIssue::Stuck))))
        );
    }

    #[test]
    fn an_encoder_run_stops_after_its_timeout_and_a_frozen_one_lands() {
        let n = cfg().periods(cfg().encoder_timeout_s) as usize;
        for (fault, issue) in [
            (Fault::EncoderRead, SensorIssue::Missing),
            (Fault::EncoderRange, SensorIssue::Invalid),
        ] {
            let mut s = supervisor();
            fly(&mut s, 0..1000, |_, _| {});
            let v = fly(&mut s, 1000..1000 + n as u32, |_, i| {
                i.encoder = Err(fault);
                i.fault = Some(fault);
            });
            let r = Reason::Encoder(issue);
            assert_eq!(v[0].0, Mode::Degraded(r));
            assert_eq!(v[n - 2].0, Mode::Degraded(r));
            assert_eq!(v[n - 1], (Mode::Stop(r), Verdict::Stop));
        }
        // Frozen: the chair turns at 1 rad/s (gyro and accelerometer agree: both have seen
        // 2° well within `stuck_s`) over a wheel whose count does not move from period 1000 on.
        let stuck = cfg().periods(cfg().stuck_s) as usize;
        let mut s = supervisor();
        fly(&mut s, 0..1000, |k, i| {
            i.encoder = Ok(i32::try_from(k).unwrap())
        });
        let v = fly(&mut s, 1000..1000 + stuck as u32 + 1, |k, i| {
            i.gyro = Ok(1.0 + gyro_noise(k));
            if let Some(t) = i.tilt.as_mut() {
                *t = Ok(f64::from(k - 1000) * 1e-3 + tilt_noise(k));
            }
            i.encoder = Ok(1000);
        });
        assert_eq!(
            first_change(&v),
            Some((stuck, Mode::Stop(Reason::Encoder(SensorIssue::Stuck))))
        );
    }

    /// Periods after a step of the bus from `from` to `to` V until the filtered level is
    /// below `level`: `from + (to − from)(1 − (1 − α)^n)` with α = dt/τ.
    fn periods_to_cross(from: f64, to: f64, level: f64) -> usize {
        let c = cfg();
        let alpha = c.control_dt_s / c.bus_filter_s;
        let n = ((level - to) / (from - to)).ln() / (1.0 - alpha).ln();
        n.ceil() as usize
    }

    #[test]
    fn a_sagging_battery_degrades_with_less_force_and_an_empty_one_lands() {
        let c = cfg();
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        let v = fly(&mut s, 1000..11_000, |_, i| i.bus_voltage = Some(20.0));
        let warn = periods_to_cross(25.0, 20.0, c.bus_warning_v);
        let cut = periods_to_cross(25.0, 20.0, c.bus_cutoff_v);
        // Period 1000 is the step's first (n = 1).
        assert_eq!(
            first_change(&v),
            Some((warn - 1, Mode::Degraded(Reason::BusVoltage(BusIssue::Low))))
        );
        assert_eq!(
            v[cut - 2].0,
            Mode::Degraded(Reason::BusVoltage(BusIssue::Low))
        );
        assert_eq!(
            v[cut - 1].0,
            Mode::Land(Reason::BusVoltage(BusIssue::Exhausted))
        );
        // A pack already low at power-up: degraded at once, and the force limited to 0.8.
        let mut s = supervisor();
        let v = fly(&mut s, 0..100, |_, i| {
            i.bus_voltage = Some(23.0);
            i.force = 1000.0;
        });
        assert_eq!(v[0].0, Mode::Degraded(Reason::BusVoltage(BusIssue::Low)));
        let low = c.force_limit_n * c.low_battery_force_scale;
        assert_eq!(v.last().unwrap().1, Verdict::Force(low));
        // The warning clears only above its hysteresis.
        let v = fly(&mut s, 100..20_100, |_, i| i.bus_voltage = Some(23.7));
        assert!(modes(&v).iter().all(|m| m.reason().is_some()));
        let v = fly(&mut s, 20_100..40_100, |_, i| i.bus_voltage = Some(23.9));
        assert_eq!(v.last().unwrap().0, Mode::Normal);
    }

    #[test]
    fn a_voltmeter_that_stops_reading_degrades_one_never_fitted_does_not() {
        let n = cfg().periods(cfg().bus_timeout_s) as usize;
        for bad in [
            None,
            Some(f64::NAN),
            Some(1.0),
            Some(100.0),
            Some(f64::INFINITY),
        ] {
            let mut s = supervisor();
            fly(&mut s, 0..1000, |_, _| {});
            let v = fly(&mut s, 1000..1000 + n as u32, |_, i| i.bus_voltage = bad);
            assert_eq!(
                first_change(&v),
                Some((n - 1, Mode::Degraded(Reason::BusVoltage(BusIssue::Missing)))),
                "{bad:?}"
            );
        }
        let mut s = supervisor();
        let v = fly(&mut s, 0..5000, |_, i| i.bus_voltage = None);
        assert_eq!(first_change(&v), None);
    }

    #[test]
    fn innovations_outside_the_gate_degrade_then_land_and_inside_do_not() {
        let c = cfg();
        let (nd, nl) = (
            c.innovation_degraded_samples as usize,
            c.innovation_land_samples as usize,
        );
        let outlier = Innovation {
            residual: 2.0 * c.innovation_floor_rad,
            variance: 1e-4,
        };
        let mut s = supervisor();
        fly(&mut s, 0..1000, |_, _| {});
        let v = fly(&mut s, 1000..1000 + 10 * nl as u32, |_, i| {
            if i.tilt.is_some() {
                i.estimate.innovation = Some(outlier);
            }
        });
        // Sample j (0-based) is period 10 j, judged in the period after.
        let r = Reason::Estimator(EstimatorIssue::Innovation);
        assert_eq!(
            first_change(&v),
            Some((10 * (nd - 1) + 1, Mode::Degraded(r)))
        );
        assert_eq!(v[10 * (nl - 1)].0, Mode::Degraded(r));
        assert_eq!(v[10 * (nl - 1) + 1].0, Mode::Land(r));
        // Below the floor, or within the gate of a filter that expected it: no outliers.
        for inside in [
            Innovation {
                residual: 0.9 * c.innovation_floor_rad,
                variance: 1e-8,
            },
            Innovation {
                residual: 2.0 * c.innovation_floor_rad,
                variance: (2.0 * c.innovation_floor_rad / (0.9 * c.innovation_gate_sigma)).powi(2),
            },
        ] {
            let mut s = supervisor();
            let v = fly(&mut s, 0..10_000, |_, i| {
                if i.tilt.is_some() {
                    i.estimate.innovation = Some(inside);
                }
            });
            assert_eq!(first_change(&v), None, "{inside:?}");
        }
        // Outliers that do not follow one another never add up.
        let mut s = supervisor();
        let v = fly(&mut s, 0..10_000, |k, i| {
            if i.tilt.is_some() {
                i.estimate.innovation = Some(if (k / 10) % nd as u32 != 0 {
                    outlier
                } else {
                    Innovation {
                        residual: 0.0,
                        variance: 1e-4,
                    }
                });
            }
        });
        assert_eq!(first_change(&v), None);
    }

    #[test]
    fn a_gyro_and_an_accelerometer_that_disagree_over_windows_degrade_then_land() {
        let c = cfg();
        let w = c.periods(c.disagreement_window_s) as usize;
        // The accelerometer turns 1.5× the window's threshold per window; the gyro reads none
        // of it (its noise only).
        let rate = 1.5 * c.disagreement_rad / c.disagreement_window_s;
        let mut s = supervisor();
        let v = fly(&mut s, 0..2 * w as u32 + 2, |k, i| {
            if let Some(t) = i.tilt.as_mut() {
                *t = Ok(rate * f64::from(k) * 1e-3);
            }
        });
        let r = Reason::Estimator(EstimatorIssue::Disagreement);
        // The first window runs from the first tilt (period 0, judged in period 1) to the tilt
        // of period w (judged in w + 1).
        assert_eq!(first_change(&v), Some((w + 1, Mode::Degraded(r))));
        assert_eq!(v[2 * w].0, Mode::Degraded(r));
        assert_eq!(v[2 * w + 1].0, Mode::Land(r));
        // Agreeing within the threshold: nothing.
        let mut s = supervisor();
        let v = fly(&mut s, 0..10_000, |k, i| {
            if let Some(t) = i.tilt.as_mut() {
                *t = Ok(0.5 * c.disagreement_rad * f64::from(k) * 1e-3);
            }
        });
        assert_eq!(first_change(&v), None);
    }

    #[test]
    fn leaving_the_envelope_lands_and_a_low_battery_narrows_it() {
        let c = cfg();
        let n = c.periods(c.envelope_s) as usize;
        let w = c.envelope_pole_rad_s();
        let edge = c.envelope_rad(1.0);
        // The derivation's numbers for the paper's chair and 700 N: ω = √60.255, the capture
        // bound atan(700/(M g)) = 60.4°.
        assert!((w - 7.7624).abs() < 1e-3, "{w}");
        assert!((c.capture_angle_rad(1.0).to_degrees() - 60.38).abs() < 0.01);
        for (theta, theta_dot, outside) in [
            (1.02 * edge, 0.0, true),
            (0.98 * edge, 0.0, false),
            (-1.02 * edge, 0.0, true),
            (0.0, 1.02 * edge * w, true),
            (0.5 * edge, 0.5 * 1.02 * edge * w, true),
            // On the stable mode's line the state comes back by itself.
            (0.8, -0.8 * w, false),
            (f64::NAN, 0.0, true),
        ] {
            let mut s = supervisor();
            let v = fly(&mut s, 0..200, |_, i| {
                i.measurement.theta = theta;
                i.measurement.theta_dot = theta_dot;
            });
            let expected = outside.then_some((n - 1, Mode::Land(Reason::Envelope)));
            assert_eq!(first_change(&v), expected, "θ {theta}, θ̇ {theta_dot}");
            assert_eq!(
                c.inside_envelope(theta, theta_dot),
                !outside,
                "θ {theta}, θ̇ {theta_dot}"
            );
        }
        // With the battery low the force, and so the capture bound, is smaller.
        let low_edge = c.envelope_rad(c.low_battery_force_scale);
        assert!(low_edge < 0.98 * edge);
        let mut s = supervisor();
        let v = fly(&mut s, 0..200, |_, i| {
            i.bus_voltage = Some(23.0);
            i.measurement.theta = 0.5 * (low_edge + edge);
        });
        assert_eq!(v[n - 1].0, Mode::Land(Reason::Envelope));
    }

    #[test]
    fn a_command_beyond_the_drive_degrades_then_lands() {
        let c = cfg();
        let (nd, nl) = (
            c.periods(c.saturation_degraded_s) as usize,
            c.periods(c.saturation_land_s) as usize,
        );
        let mut s = supervisor();
        let v = fly(&mut s, 0..nl as u32, |_, i| {
            i.force = 400.0;
            i.drive_force_limit = Some(300.0);
        });
        assert_eq!(
            first_change(&v),
            Some((nd - 1, Mode::Degraded(Reason::DriveHeadroom)))
        );
        assert_eq!(v[nl - 1].0, Mode::Land(Reason::DriveHeadroom));
        // Within the drive's force: nothing; without a drive model the limit is the
        // supervisor's own, and a traction bound counts like the drive's.
        let mut s = supervisor();
        let v = fly(&mut s, 0..2000, |_, i| {
            i.force = 299.0;
            i.drive_force_limit = Some(300.0);
        });
        assert_eq!(first_change(&v), None);
        let mut s = SafetySupervisor::new(&SupervisorConfig {
            traction_limit_n: Some(250.0),
            ..cfg()
        })
        .unwrap();
        let v = fly(&mut s, 0..nl as u32, |_, i| i.force = 299.0);
        assert_eq!(v[nl - 1].0, Mode::Land(Reason::DriveHeadroom));
    }

    #[test]
    fn a_controller_gone_non_finite_degrades_then_stops() {
        let n = cfg().periods(cfg().controller_timeout_s) as usize;
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut s = supervisor();
            fly(&mut s, 0..100, |_, i| i.force = 100.0);
            let v = fly(&mut s, 100..100 + n as u32, |_, i| i.force = bad);
            assert_eq!(v[0].0, Mode::Degraded(Reason::Controller));
            // Slewed towards 0 N, never passed on.
            assert_eq!(v[0].1, Verdict::Force(100.0 - 40.0));
            assert_eq!(v[n - 1], (Mode::Stop(Reason::Controller), Verdict::Stop));
        }
        // A controller that refused a non-finite measurement counts as well.
        let mut s = supervisor();
        let v = fly(&mut s, 0..n as u32, |_, i| {
            i.fault = Some(Fault::Controller(Signal::ThetaDot));
        });
        assert_eq!(v[n - 1].0, Mode::Stop(Reason::Controller));
    }

    #[test]
    fn the_force_is_limited_and_slewed_and_a_stop_is_immediate() {
        let c = cfg();
        let slew = c.slew_n_per_s * c.control_dt_s;
        let mut s = supervisor();
        let v = fly(&mut s, 0..40, |k, i| {
            i.force = if k < 20 { 1e30 } else { -1e30 };
        });
        let forces: Vec<f64> = v
            .iter()
            .map(|(_, v)| match v {
                Verdict::Force(f) => *f,
                other => panic!("{other:?}"),
            })
            .collect();
        for (k, f) in forces.iter().enumerate() {
            let expected = if k < 20 {
                (slew * (k + 1) as f64).min(700.0)
            } else {
                700.0 - slew * (k - 19) as f64
            };
            assert!((f - expected).abs() < 1e-9, "{k}: {f} vs {expected}");
        }
        // Up to the limit and not beyond.
        let v = fly(&mut s, 40..100, |_, i| i.force = 1e30);
        assert_eq!(v.last().unwrap().1, Verdict::Force(c.force_limit_n));
        // A stop drops the force at once, whatever it was.
        let n = c.periods(c.gyro_timeout_s);
        let v = fly(&mut s, 100..100 + n, |_, i| i.gyro = Err(Fault::GyroRead));
        assert_eq!(v.last().unwrap().1, Verdict::Stop);
        assert_eq!(s.last_force(), 0.0);
    }

    #[test]
    fn a_landing_request_latches_and_a_stop_overrides_it() {
        let mut s = supervisor();
        let edge = cfg().envelope_rad(1.0);
        fly(&mut s, 0..20, |_, i| i.measurement.theta = 1.1 * edge);
        assert_eq!(s.mode(), Mode::Land(Reason::Envelope));
        // Back inside: the request stands; a degraded condition does not replace it.
        fly(&mut s, 20..100, |_, i| i.bus_voltage = Some(23.0));
        assert_eq!(s.mode(), Mode::Land(Reason::Envelope));
        let n = cfg().periods(cfg().encoder_timeout_s);
        fly(&mut s, 100..100 + n, |_, i| {
            i.encoder = Err(Fault::EncoderRead)
        });
        assert_eq!(s.mode(), Mode::Stop(Reason::Encoder(SensorIssue::Missing)));
        s.reset();
        fly(&mut s, 1000..1001, |_, _| {});
        assert_eq!(s.mode(), Mode::Normal);
    }

    #[test]
    fn of_two_conditions_the_more_severe_is_reported() {
        let mut s = supervisor();
        // A low battery (degraded) and a gyro out for good (stop) in the same periods.
        let n = cfg().periods(cfg().gyro_timeout_s);
        let v = fly(&mut s, 0..n, |_, i| {
            i.bus_voltage = Some(23.0);
            i.gyro = Err(Fault::GyroRead);
        });
        assert_eq!(v[0].0, Mode::Degraded(Reason::Gyro(SensorIssue::Missing)));
        assert_eq!(
            v.last().unwrap().0,
            Mode::Stop(Reason::Gyro(SensorIssue::Missing))
        );
    }

    #[test]
    fn a_bad_configuration_names_its_field() {
        let bad = |edit: fn(&mut SupervisorConfig)| {
            let mut c = cfg();
            edit(&mut c);
            match c.validate() {
                Err(SupervisorConfigError::Field { field, .. }) => field,
                Ok(()) => "accepted",
            }
        };
        assert_eq!(bad(|c| c.gyro_timeout_s = f64::NAN), "gyro_timeout_s");
        assert_eq!(bad(|c| c.control_dt_s = 0.0), "control_dt_s");
        assert_eq!(bad(|c| c.slew_n_per_s = -1.0), "slew_n_per_s");
        assert_eq!(bad(|c| c.envelope_margin = 1.5), "envelope_margin");
        assert_eq!(bad(|c| c.linear_k2_per_kg_m = 0.0), "linear_k2_per_kg_m");
        assert_eq!(
            bad(|c| c.innovation_land_samples = 2),
            "innovation_land_samples"
        );
        assert_eq!(bad(|c| c.bus_cutoff_v = 24.0), "bus_cutoff_v");
        assert_eq!(bad(|c| c.gyro_only_max_s = 0.01), "gyro_only_max_s");
        assert_eq!(bad(|c| c.traction_limit_n = Some(0.0)), "traction_limit_n");
        assert_eq!(bad(|c| c.envelope_s = 1e7), "envelope_s");
        assert_eq!(
            bad(|c| c.innovation_gate_sigma = 1e3),
            "innovation_gate_sigma"
        );
        assert_eq!(bad(|_| {}), "accepted");
        let e = SafetySupervisor::<f64>::new(&SupervisorConfig {
            stuck_s: -1.0,
            ..cfg()
        })
        .unwrap_err();
        assert_eq!(
            std::format!("{e}"),
            "supervisor configuration: stuck_s must be finite and > 0"
        );
    }

    #[test]
    fn durations_are_whole_periods_rounded_up() {
        let c = cfg();
        assert_eq!(c.periods(0.1), 100);
        assert_eq!(c.periods(0.0101), 11);
        assert_eq!(c.periods(1e-6), 1);
        assert_eq!(c.periods(2.0), 2000);
    }

    #[test]
    fn modes_and_reasons_print_and_code() {
        let m = Mode::Land(Reason::Accelerometer(SensorIssue::Missing));
        assert_eq!(std::format!("{m}"), "land (accelerometer missing)");
        assert_eq!(std::format!("{}", Mode::Normal), "normal");
        assert_eq!(Mode::Normal.code(), 0);
        assert_eq!(m.code(), (2 << 6) | 4);
        // Every reason has its own code.
        let reasons = [
            Reason::Gyro(SensorIssue::Missing),
            Reason::Gyro(SensorIssue::Invalid),
            Reason::Gyro(SensorIssue::Stuck),
            Reason::Accelerometer(SensorIssue::Missing),
            Reason::Accelerometer(SensorIssue::Invalid),
            Reason::Accelerometer(SensorIssue::Stuck),
            Reason::Encoder(SensorIssue::Missing),
            Reason::Encoder(SensorIssue::Invalid),
            Reason::Encoder(SensorIssue::Stuck),
            Reason::BusVoltage(BusIssue::Low),
            Reason::BusVoltage(BusIssue::Exhausted),
            Reason::BusVoltage(BusIssue::Missing),
            Reason::Estimator(EstimatorIssue::Innovation),
            Reason::Estimator(EstimatorIssue::Disagreement),
            Reason::Envelope,
            Reason::DriveHeadroom,
            Reason::Controller,
        ];
        for r in reasons {
            assert_eq!(Reason::from_code(r.code()), Some(r));
            for m in [Mode::Degraded(r), Mode::Land(r), Mode::Stop(r)] {
                assert_eq!(Mode::from_code(m.code()), Some(m));
            }
        }
        assert_eq!(Mode::from_code(0), Some(Mode::Normal));
        assert_eq!(Mode::from_code(18), None);
        assert_eq!(Mode::from_code(1), None, "a reason needs a severity");
        let mut codes: Vec<u8> = reasons.iter().map(|r| r.code()).collect();
        codes.sort_unstable();
        codes.dedup();
        assert_eq!(codes.len(), reasons.len());
        assert!(codes.iter().all(|&c| c > 0 && c < 64));
    }

    /// The same run in another precision: the same modes at the same periods, forces to the
    /// precision's rounding.
    fn same_in<T: Real>(tolerance: f64) {
        let mut s64 = supervisor();
        let mut s = SafetySupervisor::<T>::new(&cfg()).unwrap();
        let c = |x: f64| T::from_f64(x);
        for k in 0..3000u32 {
            let mut i = healthy(k);
            i.force = 300.0 * (f64::from(k) * 0.01).sin() + if k > 500 { 500.0 } else { 0.0 };
            i.measurement.theta = 0.3 * (f64::from(k) * 0.003).sin();
            if (1200..1400).contains(&k) {
                i.gyro = Err(Fault::GyroRead);
            }
            if k > 2000 {
                i.bus_voltage = Some(22.0);
            }
            let v64 = s64.review(&i);
            let it = SupervisorInput {
                tick: i.tick,
                dt: c(i.dt),
                measurement: Measurement {
                    theta: c(i.measurement.theta),
                    theta_dot: c(i.measurement.theta_dot),
                    z: c(i.measurement.z),
                    z_dot: c(i.measurement.z_dot),
                },
                force: c(i.force),
                fault: i.fault,
                tilt_fault: i.tilt_fault,
                gyro: i.gyro.map(c),
                tilt: i.tilt.map(|t| t.map(c)),
                encoder: i.encoder,
                bus_voltage: i.bus_voltage.map(c),
                estimate: EstimateView {
                    started: true,
                    angle: T::ZERO,
                    bias: T::ZERO,
                    innovation: None,
                },
                drive_force_limit: None,
            };
            let v = s.review(&it);
            assert_eq!(s.mode(), s64.mode(), "period {k}");
            match (v, v64) {
                (Verdict::Force(a), Verdict::Force(b)) => {
                    assert!(
                        (a.to_f64() - b).abs() <= tolerance,
                        "period {k}: {a:?} vs {b}"
                    )
                }
                (Verdict::Stop, Verdict::Stop) => {}
                other => panic!("period {k}: {other:?}"),
            }
        }
        assert_eq!(s.mode(), Mode::Stop(Reason::Gyro(SensorIssue::Missing)));
    }

    #[test]
    fn f32_and_fixed_point_decide_as_f64_does() {
        same_in::<f32>(1e-3);
        same_in::<upright_num::Fixed64>(1e-9);
    }

    // ---- In the loops ------------------------------------------------------------------

    use crate::calibrated::{
        design_drive_params, design_loop_config, kalman, loop_config, upright_controller,
        upright_filter,
    };
    use crate::{ControlLoop, DesignLoop, DriveModel, EncoderReading, Reading, Readings};
    use proptest::prelude::*;
    use upright_control::{BalanceController, ControlOutput};

    /// A controller that returns a script of forces, whatever it is given.
    #[derive(Clone, Debug)]
    struct Scripted(Vec<f64>, usize);

    impl<T: Real> BalanceController<T> for Scripted {
        fn step(&mut self, _m: &Measurement<T>) -> ControlOutput<T> {
            let f = self
                .0
                .get(self.1 % self.0.len().max(1))
                .copied()
                .unwrap_or(0.0);
            self.1 += 1;
            ControlOutput {
                force: T::from_f64(f),
                u_theta: T::ZERO,
                u_z: T::ZERO,
                fault: None,
            }
        }
        fn reset(&mut self, _z: T) {}
    }

    /// A chair rolling steadily at 1 m/s, level, as the motor encoder and a 25 V bus read it.
    fn rolling(k: u32) -> Readings {
        let rad_per_count = 2.0 * core::f64::consts::PI / 48_000.0;
        let w = 1.0 / 0.145;
        let t = f64::from(k) * 1e-3;
        Readings {
            gyro: Some(Reading {
                value: gyro_noise(k) as f32,
                sequence: k,
            }),
            tilt: Some(Reading {
                value: tilt_noise(k) as f32,
                sequence: k,
            }),
            encoder: Some(EncoderReading {
                position_counts: (w * t / rad_per_count).round() as i32,
                velocity_counts_per_s: (w / rad_per_count).round() as i32,
            }),
            bus_voltage: Some(Reading {
                value: 25.0,
                sequence: k,
            }),
        }
    }

    #[test]
    fn the_loops_report_the_mode_and_a_stop_is_zero_duty_even_with_a_drive() {
        let n = cfg().periods(cfg().gyro_timeout_s);
        let drive = DriveModel::new(&design_drive_params()).unwrap();
        let mut d = DesignLoop::new(
            &design_loop_config(),
            upright_filter::<f64>().unwrap(),
            upright_controller::<f64>(),
            supervisor(),
        )
        .unwrap()
        .with_drive(drive);
        for k in 0..500 {
            assert_eq!(d.step(&rolling(k)).supervisor, Mode::Normal, "period {k}");
        }
        // The gyro reads NaN: the step refuses each sample, the supervisor counts them.
        for k in 500..500 + n {
            let mut r = rolling(k);
            r.gyro = Some(Reading {
                value: f32::NAN,
                sequence: k,
            });
            let out = d.step(&r);
            assert_eq!(out.fault, Some(Fault::GyroRange));
            let r = Reason::Gyro(SensorIssue::Invalid);
            if k < 500 + n - 1 {
                assert_eq!(out.supervisor, Mode::Degraded(r));
                // A fault's 0 N at 1 m/s is the duty that matches the back-EMF, not 0.
                assert!(out.duty > 0, "{}", out.duty);
            } else {
                assert_eq!(out.supervisor, Mode::Stop(r));
                assert_eq!((out.force, out.duty), (0.0, 0));
            }
        }
        assert_eq!(
            d.supervisor().current(),
            Mode::Stop(Reason::Gyro(SensorIssue::Invalid))
        );
        // Reset by the chair's mode logic: normal again.
        d.supervisor_mut().reset();
        assert_eq!(d.step(&rolling(500 + n)).supervisor, Mode::Normal);

        // The paper's loop: an encoder that stops answering.
        let n = cfg().periods(cfg().encoder_timeout_s);
        let mut l = ControlLoop::new(
            &loop_config(),
            kalman::<f64>().unwrap(),
            crate::calibrated::type1_design().type1().unwrap(),
            supervisor(),
        )
        .unwrap();
        let still = |k: u32| Readings {
            encoder: Some(EncoderReading::default()),
            bus_voltage: None,
            ..rolling(k)
        };
        for k in 0..100 {
            assert_eq!(l.step(&still(k)).supervisor, Mode::Normal);
        }
        let mut last = Mode::Normal;
        for k in 100..100 + n {
            let mut r = still(k);
            r.encoder = None;
            let out = l.step(&r);
            assert_eq!(out.fault, Some(Fault::EncoderRead));
            last = out.supervisor;
        }
        assert_eq!(last, Mode::Stop(Reason::Encoder(SensorIssue::Missing)));
    }

    /// Flies `readings` with `forces` as the controller's output through the design's loop
    /// (with or without its drive) and the paper's, checking every period's command.
    fn commands_stay_bounded<T: Real>(
        readings: &[Readings],
        forces: &[f64],
        with_drive: bool,
    ) -> Result<(), TestCaseError> {
        let c = cfg();
        let slew = c.slew_n_per_s * c.control_dt_s;
        let full = crate::DUTY_FULL_SCALE.unsigned_abs();
        let mut d = DesignLoop::new(
            &design_loop_config(),
            upright_filter::<T>().unwrap(),
            Scripted(forces.to_vec(), 0),
            SafetySupervisor::<T>::new(&c).unwrap(),
        )
        .unwrap();
        if with_drive {
            d = d.with_drive(DriveModel::new(&design_drive_params()).unwrap());
        }
        let mut l = ControlLoop::new(
            &loop_config(),
            kalman::<T>().unwrap(),
            Scripted(forces.to_vec(), 0),
            SafetySupervisor::<T>::new(&c).unwrap(),
        )
        .unwrap();
        let (mut prev_d, mut prev_l) = (0.0f64, 0.0f64);
        for r in readings {
            for (out, prev) in [(d.step(r), &mut prev_d), (l.step(r), &mut prev_l)] {
                let f = out.force.to_f64();
                prop_assert!(f.is_finite());
                prop_assert!(f.abs() <= c.force_limit_n * (1.0 + 1e-6));
                prop_assert!(out.duty.unsigned_abs() <= full);
                match out.supervisor {
                    Mode::Stop(_) => prop_assert_eq!((f, out.duty), (0.0, 0)),
                    // The slew limit, to the working precision's rounding of 40 N steps.
                    _ => prop_assert!((f - *prev).abs() <= slew * (1.0 + 1e-5) + 1e-9),
                }
                *prev = f;
            }
        }
        Ok(())
    }

    fn reading() -> impl Strategy<Value = Option<Reading>> {
        let value = prop_oneof![
            any::<f32>(),
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(f32::NEG_INFINITY),
            -1.0f32..1.0,
            -100.0f32..100.0,
        ];
        proptest::option::weighted(0.9, (value, 0u32..4))
            .prop_map(|o| o.map(|(value, sequence)| Reading { value, sequence }))
    }

    fn readings() -> impl Strategy<Value = Vec<Readings>> {
        proptest::collection::vec(
            (
                reading(),
                reading(),
                proptest::option::weighted(0.9, (any::<i32>(), any::<i32>())),
                reading(),
            )
                .prop_map(|(gyro, tilt, e, bus_voltage)| Readings {
                    gyro,
                    tilt,
                    encoder: e.map(|(position_counts, velocity_counts_per_s)| EncoderReading {
                        position_counts,
                        velocity_counts_per_s,
                    }),
                    bus_voltage,
                }),
            1..300,
        )
    }

    fn forces() -> impl Strategy<Value = Vec<f64>> {
        proptest::collection::vec(
            prop_oneof![
                -2000.0f64..2000.0,
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(f64::NEG_INFINITY),
                Just(1e300),
                Just(-1e300),
                any::<f64>(),
            ],
            1..50,
        )
    }

    proptest! {
        #[test]
        fn no_reading_or_controller_output_gives_an_unbounded_or_unslewed_command(
            rs in readings(), fs in forces(), with_drive in any::<bool>(),
        ) {
            commands_stay_bounded::<f64>(&rs, &fs, with_drive)?;
            commands_stay_bounded::<f32>(&rs, &fs, with_drive)?;
        }

        #[test]
        fn nor_in_fixed_point(rs in readings(), fs in forces()) {
            commands_stay_bounded::<upright_num::Fixed64>(&rs, &fs, false)?;
        }
    }
}
