//! The PIL protocol (mirrors `firmware/src/lib.rs`), the sensor traces, the host's reference
//! run of the same control step in f64, and the comparison.

use upright_control::UprightController;
use upright_control::{BalanceController, ControlOutput, Measurement};
use upright_estimation::CompensatedTilt;
use upright_estimation::EncoderMount;
use upright_firmware::calibrated::{self, loop_config};
use upright_firmware::ride::{RideLoop, RideStep, StandReadings};
use upright_firmware::transition::{CasterCommand, Handover, Phase, RideRequest};
use upright_firmware::{
    ControlLoop, DesignLoop, DriveModel, EncoderReading, Reading, Readings, SafetySupervisor,
    StepOutput,
};
use upright_fuzzy::TypeReducer;
use upright_plant::{FloorPreset, State};
use upright_sim::board::SimBoard;
use upright_sim::scenario::{
    chair_board, ChairScenario, ControllerKind, EstimatorKind, PlantKind, RunOptions, Scenario,
    SensorKind,
};

/// Bytes per sensor record (host → firmware).
pub const INPUT_LEN: usize = 32;
/// Bytes per command record (firmware → host).
pub const OUTPUT_LEN: usize = 17;

/// One control period's sensor record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    pub flags: u32,
    pub gyro_sequence: u32,
    pub gyro_rad_s: f32,
    pub tilt_sequence: u32,
    pub tilt_rad: f32,
    pub position_counts: i32,
    pub velocity_counts_per_s: i32,
    /// Motor bus voltage, V (flag bit 4 set: not read).
    pub bus_voltage_v: f32,
}

impl Record {
    /// The record of period `k`'s readings `r` (the filter running every `kalman_every`
    /// periods; `last_tilt` keeps the last tilt read, which the record repeats between them).
    pub fn of(r: &Readings, k: u32, kalman_every: u32, last_tilt: &mut f32) -> Record {
        if let Some(t) = r.tilt {
            *last_tilt = t.value;
        }
        let gyro = r.gyro.unwrap_or_default();
        let tilt = r.tilt.unwrap_or_default();
        let enc = r.encoder.unwrap_or_default();
        Record {
            flags: u32::from(r.gyro.is_none())
                | if r.encoder.is_none() { 0b100 } else { 0 }
                | if r.tilt.is_none() { 0b1000 } else { 0 }
                | if r.bus_voltage.is_none() { 0b1_0000 } else { 0 },
            gyro_sequence: k,
            gyro_rad_s: gyro.value,
            tilt_sequence: if r.tilt.is_some() {
                tilt.sequence
            } else {
                k / kalman_every
            },
            tilt_rad: *last_tilt,
            position_counts: enc.position_counts,
            velocity_counts_per_s: enc.velocity_counts_per_s,
            bus_voltage_v: r.bus_voltage.map_or(0.0, |b| b.value),
        }
    }

    pub fn encode(&self) -> [u8; INPUT_LEN] {
        let mut b = [0u8; INPUT_LEN];
        let words: [[u8; 4]; 8] = [
            self.flags.to_le_bytes(),
            self.gyro_sequence.to_le_bytes(),
            self.gyro_rad_s.to_le_bytes(),
            self.tilt_sequence.to_le_bytes(),
            self.tilt_rad.to_le_bytes(),
            self.position_counts.to_le_bytes(),
            self.velocity_counts_per_s.to_le_bytes(),
            self.bus_voltage_v.to_le_bytes(),
        ];
        for (chunk, w) in b.chunks_exact_mut(4).zip(words) {
            chunk.copy_from_slice(&w);
        }
        b
    }

    /// What the firmware's `decode` makes of it.
    pub fn readings(&self) -> Readings {
        Readings {
            gyro: (self.flags & 1 == 0).then_some(Reading {
                value: self.gyro_rad_s,
                sequence: self.gyro_sequence,
            }),
            tilt: (self.flags & 0b1010 == 0).then_some(Reading {
                value: self.tilt_rad,
                sequence: self.tilt_sequence,
            }),
            encoder: (self.flags & 4 == 0).then_some(EncoderReading {
                position_counts: self.position_counts,
                velocity_counts_per_s: self.velocity_counts_per_s,
            }),
            bus_voltage: (self.flags & 0b1_0000 == 0).then_some(Reading {
                value: self.bus_voltage_v,
                sequence: self.gyro_sequence,
            }),
        }
    }
}

/// One command record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    pub force_n: f32,
    pub theta_hat_rad: f32,
    pub u_theta_n: f32,
    pub duty: i16,
    pub fault: u8,
    pub kalman: u8,
    /// The supervisor's `Mode::code`.
    pub supervisor: u8,
}

impl Command {
    pub fn decode(b: &[u8; OUTPUT_LEN]) -> Self {
        let f = |i: usize| f32::from_le_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
        Command {
            force_n: f(0),
            theta_hat_rad: f(4),
            u_theta_n: f(8),
            duty: i16::from_le_bytes([b[12], b[13]]),
            fault: b[14],
            kalman: b[15],
            supervisor: b[16],
        }
    }

    /// Splits a byte stream into records; a trailing partial record is an error.
    pub fn decode_all(bytes: &[u8]) -> Result<Vec<Command>, String> {
        if bytes.len() % OUTPUT_LEN != 0 {
            return Err(format!(
                "firmware output is {} bytes, not a whole number of {OUTPUT_LEN}-byte records",
                bytes.len()
            ));
        }
        Ok(bytes
            .chunks_exact(OUTPUT_LEN)
            .map(|c| {
                let mut r = [0u8; OUTPUT_LEN];
                r.copy_from_slice(c);
                Command::decode(&r)
            })
            .collect())
    }
}

/// The firmware variants: the paper's three controllers, and the improved design.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    Type1,
    Type2Bmm,
    Type2Km,
    Upright,
}

impl Variant {
    pub const ALL: [Variant; 4] = [
        Variant::Type1,
        Variant::Type2Bmm,
        Variant::Type2Km,
        Variant::Upright,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Variant::Type1 => "type1",
            Variant::Type2Bmm => "type2-bmm",
            Variant::Type2Km => "type2-km",
            Variant::Upright => "upright",
        }
    }
    /// Whether the variant reads its encoder as the wheel's rotation relative to the chair (a
    /// motor encoder: the improved design) rather than as travel over the floor.
    pub fn motor_encoder(self) -> bool {
        self == Variant::Upright
    }
    pub fn binary(self) -> String {
        format!("pil-{}", self.name())
    }
}

/// The host's f64 controller of a variant (the project's standard fuzzy systems).
#[derive(Clone, Debug)]
pub enum HostController {
    Type1(Box<upright_control::Type1Controller<f64>>),
    Type2(Box<upright_control::IntervalType2Controller<f64>>),
}

impl BalanceController<f64> for HostController {
    fn step(&mut self, m: &Measurement<f64>) -> ControlOutput<f64> {
        match self {
            HostController::Type1(c) => c.step(m),
            HostController::Type2(c) => c.step(m),
        }
    }
    fn reset(&mut self, z: f64) {
        match self {
            HostController::Type1(c) => c.reset(z),
            HostController::Type2(c) => c.reset(z),
        }
    }
}

/// The host's f64 loop of a variant: the paper's or the improved design's.
#[derive(Clone, Debug)]
pub enum HostLoop {
    Paper(Box<ControlLoop<f64, HostController, SafetySupervisor<f64>>>),
    Design(Box<HostDesignLoop>),
}

/// The improved design's loop on the host, under the supervisor the firmware flies.
pub type HostDesignLoop =
    DesignLoop<f64, CompensatedTilt<f64>, UprightController<f64>, SafetySupervisor<f64>>;

/// The supervisor the firmware flies, in f64.
fn host_supervisor() -> Result<SafetySupervisor<f64>, String> {
    SafetySupervisor::new(&calibrated::supervisor_config()).map_err(|e| e.to_string())
}

impl HostLoop {
    pub fn step(&mut self, r: &Readings) -> StepOutput<f64> {
        match self {
            HostLoop::Paper(l) => l.step(r),
            HostLoop::Design(l) => l.step(r),
        }
    }
}

/// The same loop the firmware runs, in f64.
pub fn host_loop(v: Variant) -> Result<HostLoop, String> {
    let c = match v {
        Variant::Upright => {
            let config = calibrated::design_loop_config();
            let filter = calibrated::upright_filter::<f64>().map_err(|e| e.to_string())?;
            let drive =
                DriveModel::new(&calibrated::design_drive_params()).map_err(|e| e.to_string())?;
            return DesignLoop::new(
                &config,
                filter,
                calibrated::upright_controller::<f64>(),
                host_supervisor()?,
            )
            .map(|l| HostLoop::Design(Box::new(l.with_drive(drive))))
            .map_err(|e| e.to_string());
        }
        Variant::Type1 => HostController::Type1(Box::new(
            calibrated::type1_design()
                .type1()
                .map_err(|e| e.to_string())?,
        )),
        Variant::Type2Bmm | Variant::Type2Km => {
            let reducer = if v == Variant::Type2Bmm {
                TypeReducer::paper()
            } else {
                TypeReducer::KarnikMendel
            };
            HostController::Type2(Box::new(
                calibrated::type2_design()
                    .type2(reducer)
                    .map_err(|e| e.to_string())?,
            ))
        }
    };
    let kalman = calibrated::kalman::<f64>().map_err(|e| e.to_string())?;
    ControlLoop::new(&loop_config(), kalman, c, host_supervisor()?)
        .map(|l| HostLoop::Paper(Box::new(l)))
        .map_err(|e| e.to_string())
}

/// The simulated chair the PIL flies: the simulator's own board
/// ([`upright_sim::board::SimBoard`], as `upright simulate --sensors noisy` builds it: the
/// default configuration's noisy IMU, seeded) with the encoder the variant's firmware is
/// configured for. The paper's variants fly the paper's plant, a force source driven by the
/// duty through the loop's linear [`Duty`], on a wheel encoder that reads travel over the
/// floor; the improved design flies the chair as built (its drivetrain driven by the duty
/// itself, a bus voltmeter, flat cement, no user) on motor encoders.
pub struct Chair {
    pub board: SimBoard,
    force_at_full_duty_n: f64,
    kalman_every: u32,
    k: u32,
    last_tilt: f32,
}

impl Chair {
    /// The chair for variant `v`'s encoder (see [`Variant::motor_encoder`]).
    pub fn new(v: Variant, theta0_rad: f64, seed: u64) -> Result<Self, String> {
        let mut config = upright_sim::Config::default();
        // Flat: the PIL checks the loop, not the floor.
        config.floor.roughness_gd_n0_m3 = Some(0.0);
        let scenario = Scenario {
            controller: ControllerKind::None,
            reducer: None,
            plant: PlantKind::Nonlinear,
            estimator: EstimatorKind::KfAdaptive,
            sensors: SensorKind::Noisy,
            theta0_rad,
            duration_s: None,
            seed,
            stop_at_fall: false,
        };
        let (chair, mount, metres_per_count) = if v.motor_encoder() {
            (
                ChairScenario {
                    floor: Some(FloorPreset::Cement),
                    drivetrain: Some(true),
                    payload_kg: Some(0.0),
                    ..ChairScenario::default()
                },
                EncoderMount::Motor,
                calibrated::design_loop_config().base.metres_per_count,
            )
        } else {
            (
                ChairScenario {
                    floor: Some(FloorPreset::Ideal),
                    drivetrain: Some(false),
                    payload_kg: Some(0.0),
                    ..ChairScenario::default()
                },
                EncoderMount::Floor,
                loop_config().metres_per_count,
            )
        };
        let board = chair_board(&config, &scenario, &chair, &RunOptions::default())
            .map_err(|e| e.to_string())?
            .with_encoder(mount, metres_per_count)
            .with_bus_voltmeter(config.drivetrain.initial_soc);
        Ok(Chair {
            board,
            force_at_full_duty_n: loop_config().force_at_full_duty_n,
            kalman_every: loop_config().kalman_every,
            k: 0,
            last_tilt: 0.0,
        })
    }

    /// The plant's state.
    pub fn state(&self) -> State<f64> {
        self.board.state()
    }

    /// This period's sensor record, read from the board as the firmware reads it (the
    /// accelerometer every 10th period, when the firmware's filter runs).
    pub fn sense(&mut self) -> Record {
        self.read().1
    }

    /// This period's readings as the board gave them, and their record for the wire.
    pub fn read(&mut self) -> (Readings, Record) {
        let due = self.k % self.kalman_every == 0;
        let (r, _) = Readings::read_from(&mut self.board, due);
        let record = Record::of(&r, self.k, self.kalman_every, &mut self.last_tilt);
        self.k += 1;
        (r, record)
    }

    /// Applies the firmware's duty for one period (the motors' duty on the chair as built; the
    /// force of the loop's linear duty on the paper's plant).
    pub fn actuate(&mut self, d: i16) {
        self.board.advance_with_duty(d, self.force_at_full_duty_n);
    }
}

/// A sensor trace: the host's f64 loop balancing the simulated chair from `theta0_rad`
/// (noisy sensors, seeded), recorded period by period.
pub fn closed_loop_trace(
    v: Variant,
    theta0_rad: f64,
    steps: usize,
    seed: u64,
) -> Result<Vec<Record>, String> {
    closed_loop_flight(v, theta0_rad, steps, seed).map(|(trace, _)| trace)
}

/// [`closed_loop_trace`] and the forces the loop commanded as it flew on the board's own
/// readings (not on the records decoded again).
pub fn closed_loop_flight(
    v: Variant,
    theta0_rad: f64,
    steps: usize,
    seed: u64,
) -> Result<(Vec<Record>, Vec<f64>), String> {
    let mut control = host_loop(v)?;
    let mut chair = Chair::new(v, theta0_rad, seed)?;
    let mut trace = Vec::with_capacity(steps);
    let mut forces = Vec::with_capacity(steps);
    for _ in 0..steps {
        let (readings, record) = chair.read();
        let cmd = control.step(&readings);
        chair.actuate(cmd.duty);
        trace.push(record);
        forces.push(cmd.force);
    }
    Ok((trace, forces))
}

/// The host's reference forces for a trace.
#[cfg(test)]
pub fn reference_forces(v: Variant, trace: &[Record]) -> Result<Vec<f64>, String> {
    reference(v, trace).map(|(forces, _)| forces)
}

/// The host's reference forces and supervisor modes (`Mode::code`) for a trace.
pub fn reference(v: Variant, trace: &[Record]) -> Result<(Vec<f64>, Vec<u8>), String> {
    let mut control = host_loop(v)?;
    Ok(trace
        .iter()
        .map(|r| {
            let out = control.step(&r.readings());
            (out.force, out.supervisor.code())
        })
        .unzip())
}

/// How two force traces differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// max over periods of |fw − ref| / max over periods of |ref|: relative to the trace's
    /// full scale.
    pub max_rel_error: f64,
    /// max over periods of |fw − ref| / max(|ref|, [`REL_FLOOR_N`]): relative to each sample
    /// (stricter; near a zero crossing it is an absolute error in units of 1 N).
    pub max_rel_error_per_sample: f64,
    /// max over periods of |fw − ref|, N.
    pub max_abs_error_n: f64,
    /// Peak |ref|, N.
    pub peak_ref_n: f64,
}

/// The relative error's floor, N: below 1 N of reference force the error is taken relative to
/// 1 N (a relative error at a zero crossing of the force means nothing).
pub const REL_FLOOR_N: f64 = 1.0;

/// Compares the firmware's forces with the reference; the lengths must match and every value
/// must be finite.
pub fn compare(firmware: &[f64], reference: &[f64]) -> Result<Comparison, String> {
    if firmware.len() != reference.len() {
        return Err(format!(
            "firmware returned {} commands for {} sensor records",
            firmware.len(),
            reference.len()
        ));
    }
    if firmware.is_empty() {
        return Err("empty trace".into());
    }
    let mut c = Comparison {
        max_rel_error: 0.0,
        max_rel_error_per_sample: 0.0,
        max_abs_error_n: 0.0,
        peak_ref_n: 0.0,
    };
    for (k, (&f, &r)) in firmware.iter().zip(reference).enumerate() {
        if !f.is_finite() || !r.is_finite() {
            return Err(format!(
                "non-finite force at period {k}: firmware {f}, host {r}"
            ));
        }
        let abs = (f - r).abs();
        c.max_abs_error_n = c.max_abs_error_n.max(abs);
        c.max_rel_error_per_sample = c
            .max_rel_error_per_sample
            .max(abs / r.abs().max(REL_FLOOR_N));
        c.peak_ref_n = c.peak_ref_n.max(r.abs());
    }
    if c.peak_ref_n == 0.0 {
        return Err("the reference force is 0 N throughout: nothing to compare against".into());
    }
    c.max_rel_error = c.max_abs_error_n / c.peak_ref_n;
    Ok(c)
}

// ---- The ride ----------------------------------------------------------------------------

/// Bytes per ride sensor record (host → firmware).
pub const RIDE_INPUT_LEN: usize = 40;
/// Bytes per ride command record (firmware → host).
pub const RIDE_OUTPUT_LEN: usize = 23;

/// One period's ride record: the balance loop's, the stand-up mechanism's, the request.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideRecord {
    pub base: Record,
    pub platform_m: f32,
    /// Bit 0 platform not read, 1 casters loaded, 2 load switch not read, 3 lowered end,
    /// 4 raised end; bits 8–9 the request (1 stand up, 2 sit down).
    pub stand: u32,
}

impl RideRecord {
    pub fn of(base: Record, stand: &StandReadings, request: RideRequest) -> Self {
        let flags = u32::from(stand.platform_m.is_none())
            | match stand.caster_loaded {
                Some(true) => 0b10,
                Some(false) => 0,
                None => 0b100,
            }
            | if stand.caster_ends.0 { 0b1000 } else { 0 }
            | if stand.caster_ends.1 { 0b1_0000 } else { 0 }
            | match request {
                RideRequest::None => 0,
                RideRequest::StandUp => 1 << 8,
                RideRequest::SitDown => 2 << 8,
            };
        RideRecord {
            base,
            platform_m: stand.platform_m.unwrap_or(0.0),
            stand: flags,
        }
    }

    pub fn encode(&self) -> [u8; RIDE_INPUT_LEN] {
        let mut b = [0u8; RIDE_INPUT_LEN];
        b[..INPUT_LEN].copy_from_slice(&self.base.encode());
        b[32..36].copy_from_slice(&self.platform_m.to_le_bytes());
        b[36..40].copy_from_slice(&self.stand.to_le_bytes());
        b
    }

    /// What the firmware's `decode_ride` makes of it.
    pub fn decoded(&self) -> (Readings, StandReadings, RideRequest) {
        let f = self.stand;
        (
            self.base.readings(),
            StandReadings {
                platform_m: (f & 1 == 0).then_some(self.platform_m),
                caster_loaded: (f & 0b100 == 0).then_some(f & 0b10 != 0),
                caster_ends: (f & 0b1000 != 0, f & 0b1_0000 != 0),
            },
            match (f >> 8) & 0b11 {
                1 => RideRequest::StandUp,
                2 => RideRequest::SitDown,
                _ => RideRequest::None,
            },
        )
    }
}

/// One ride command record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideCommandRecord {
    pub base: Command,
    pub platform_duty: f32,
    /// 0 hold, 1 raise, 2 lower.
    pub caster: u8,
    /// 0 four wheels, 1 shifting back, 2 lift-off, 3 balancing, 4 landing.
    pub phase: u8,
}

impl RideCommandRecord {
    pub fn decode_all(bytes: &[u8]) -> Result<Vec<Self>, String> {
        if bytes.len() % RIDE_OUTPUT_LEN != 0 {
            return Err(format!(
                "firmware output is {} bytes, not a whole number of {RIDE_OUTPUT_LEN}-byte records",
                bytes.len()
            ));
        }
        Ok(bytes
            .chunks_exact(RIDE_OUTPUT_LEN)
            .map(|c| {
                let mut base = [0u8; OUTPUT_LEN];
                base.copy_from_slice(&c[..OUTPUT_LEN]);
                RideCommandRecord {
                    base: Command::decode(&base),
                    platform_duty: f32::from_le_bytes([c[17], c[18], c[19], c[20]]),
                    caster: c[21],
                    phase: c[22],
                }
            })
            .collect())
    }
}

/// The codes of the ride command record.
pub fn caster_code(c: CasterCommand) -> u8 {
    match c {
        CasterCommand::Hold => 0,
        CasterCommand::Raise => 1,
        CasterCommand::Lower => 2,
    }
}

/// The codes of the ride command record.
pub fn phase_code(p: Phase) -> u8 {
    match p {
        Phase::FourWheel => 0,
        Phase::ShiftingBack => 1,
        Phase::LiftOff => 2,
        Phase::Balancing => 3,
        Phase::Landing => 4,
    }
}

/// The ride loop the firmware runs, in f64.
pub type HostRideLoop =
    RideLoop<f64, CompensatedTilt<f64>, UprightController<f64>, SafetySupervisor<f64>>;

/// The same ride loop the firmware runs, in f64.
pub fn host_ride_loop() -> Result<HostRideLoop, String> {
    let config = calibrated::design_loop_config();
    let filter = calibrated::upright_filter::<f64>().map_err(|e| e.to_string())?;
    let drive = DriveModel::new(&calibrated::design_drive_params()).map_err(|e| e.to_string())?;
    let transition = calibrated::ride_transition_config::<f64>();
    let controller = Handover::new(
        calibrated::upright_controller::<f64>(),
        transition.hold_gains,
    );
    let balance = DesignLoop::new(&config, filter, controller, host_supervisor()?)
        .map_err(|e| e.to_string())?
        .with_drive(drive);
    Ok(RideLoop::new(balance, transition, config.base.control_dt_s))
}

/// What the host's ride loop sent in one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HostRideOutput {
    pub force_n: f64,
    pub supervisor: u8,
    pub platform_duty: f64,
    pub caster: u8,
    pub phase: u8,
}

impl From<&RideStep<f64>> for HostRideOutput {
    fn from(o: &RideStep<f64>) -> Self {
        HostRideOutput {
            force_n: o.step.force,
            supervisor: o.step.supervisor.code(),
            platform_duty: o.ride.platform_duty,
            caster: caster_code(o.ride.caster),
            phase: phase_code(o.ride.phase),
        }
    }
}

/// A recorded ride: the host's f64 ride loop standing the simulated chair up from four wheels
/// (the chair's own sensors, a 50 kg user on cement, seeded), balancing `balance_s` and sitting
/// it down again, on the simulator's board; period by period its records and what it sent. It
/// ends 1 s after the chair is back on four wheels, or at `max_s`.
pub fn ride_flight(
    balance_s: f64,
    max_s: f64,
    seed: u64,
) -> Result<(Vec<RideRecord>, Vec<HostRideOutput>), String> {
    use upright_sim::scenario::ControllerKind;
    let config = upright_sim::Config::default();
    let scenario =
        upright_sim::ride::ride_scenario(ControllerKind::Upright, SensorKind::Chair, seed);
    let chair = ChairScenario {
        payload_kg: Some(50.0),
        floor: Some(FloorPreset::Cement),
        ..ChairScenario::default()
    };
    let (_, mut board) = upright_sim::ride::ride_board(&config, &scenario, &chair, max_s)
        .map_err(|e| e.to_string())?;
    let mut ride = host_ride_loop()?;
    let every = calibrated::design_loop_config().base.kalman_every;
    let dt = calibrated::design_loop_config().base.control_dt_s;
    let steps = (max_s / dt).round() as u32;
    let (mut trace, mut outputs) = (Vec::new(), Vec::new());
    let mut last_tilt = 0.0f32;
    let (mut asked, mut balancing_since, mut landed_since) = (false, None, None);
    let mut was_landing = false;
    for k in 0..steps {
        let t = f64::from(k) * dt;
        let phase = ride.transition().phase();
        let request = match phase {
            Phase::FourWheel if !asked && t >= 1.0 => {
                asked = true;
                RideRequest::StandUp
            }
            Phase::Balancing if t - *balancing_since.get_or_insert(t) >= balance_s => {
                RideRequest::SitDown
            }
            _ => RideRequest::None,
        };
        let stand = StandReadings::read_from(&mut board);
        let (readings, _) = Readings::read_from(&mut board, ride.filter_due());
        let out = ride.step(&readings, &stand, request);
        use upright_firmware::ride::StandBoard;
        use upright_firmware::MotorDrive;
        board.set_platform_duty(out.ride.platform_duty as f32);
        board.set_casters(out.ride.caster);
        let _ = board.set(out.step.duty);
        board.advance(out.step.force);
        trace.push(RideRecord::of(
            Record::of(&readings, k, every, &mut last_tilt),
            &stand,
            request,
        ));
        outputs.push(HostRideOutput::from(&out));
        if was_landing && out.ride.phase == Phase::FourWheel {
            landed_since = Some(t);
        }
        was_landing = out.ride.phase == Phase::Landing;
        if landed_since.is_some_and(|l| t - l >= 1.0) {
            break;
        }
    }
    Ok((trace, outputs))
}

/// The host's ride loop on the records decoded as the firmware decodes them.
pub fn ride_reference(trace: &[RideRecord]) -> Result<Vec<HostRideOutput>, String> {
    let mut ride = host_ride_loop()?;
    Ok(trace
        .iter()
        .map(|r| {
            let (readings, stand, request) = r.decoded();
            HostRideOutput::from(&ride.step(&readings, &stand, request))
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_measures_relative_to_the_reference_with_a_floor() {
        let c = compare(&[101.0, 0.5, -2.0], &[100.0, 0.0, -2.002]).unwrap();
        // 0.5 N off at 0 N (floor 1 N) is the worst sample; 1 N off at 100 N the worst overall.
        assert!((c.max_rel_error_per_sample - 0.5).abs() < 1e-12, "{c:?}");
        assert!((c.max_abs_error_n - 1.0).abs() < 1e-12);
        assert!((c.max_rel_error - 0.01).abs() < 1e-12);
        assert_eq!(c.peak_ref_n, 100.0);
        assert!(compare(&[0.0], &[0.0])
            .unwrap_err()
            .contains("0 N throughout"));
    }

    #[test]
    fn compare_rejects_bad_traces() {
        assert!(compare(&[1.0], &[1.0, 2.0])
            .unwrap_err()
            .contains("1 commands for 2"));
        assert!(compare(&[], &[]).is_err());
        assert!(compare(&[f64::NAN], &[1.0])
            .unwrap_err()
            .contains("period 0"));
    }

    #[test]
    fn records_round_trip_through_the_wire_format() {
        let r = Record {
            flags: 0b1000,
            gyro_sequence: 7,
            gyro_rad_s: -0.25,
            tilt_sequence: 3,
            tilt_rad: 0.125,
            position_counts: -42,
            velocity_counts_per_s: 1234,
            bus_voltage_v: 24.5,
        };
        let b = r.encode();
        assert_eq!(&b[28..32], &24.5f32.to_le_bytes());
        assert_eq!(&b[8..12], &(-0.25f32).to_le_bytes());
        assert_eq!(&b[20..24], &(-42i32).to_le_bytes());
        let rd = r.readings();
        assert!(rd.tilt.is_none(), "flag bit 3: tilt not read");
        assert_eq!(rd.gyro.unwrap().value, -0.25);
        assert_eq!(rd.encoder.unwrap().velocity_counts_per_s, 1234);
        assert_eq!(rd.bus_voltage.unwrap().value, 24.5);
        let no_bus = Record {
            flags: 0b1_0000,
            ..r
        };
        assert!(
            no_bus.readings().bus_voltage.is_none(),
            "flag bit 4: bus not read"
        );
        let mut out = [0u8; OUTPUT_LEN];
        out[0..4].copy_from_slice(&12.5f32.to_le_bytes());
        out[12..14].copy_from_slice(&(-300i16).to_le_bytes());
        out[14] = 9;
        out[16] = upright_firmware::Mode::Land(upright_firmware::Reason::Envelope).code();
        let c = Command::decode(&out);
        assert_eq!((c.force_n, c.duty, c.fault), (12.5, -300, 9));
        assert_eq!(c.supervisor, (2 << 6) | 15);
        assert!(Command::decode_all(&[0u8; OUTPUT_LEN + 1]).is_err());
        assert_eq!(
            Command::decode_all(&[0u8; 2 * OUTPUT_LEN]).unwrap().len(),
            2
        );
    }

    /// What the PIL sends is what the host loop read, and the host flight it is compared with
    /// is a balancing run. For every variant, period by period: the record, decoded as the
    /// firmware decodes it, carries exactly the board's readings (so replaying a trace feeds the
    /// firmware the host's inputs); the gyro is read every period and the accelerometer
    /// exactly when the filter runs (every `kalman_every` periods, with its own sequence);
    /// on the paper's floor-mounted encoder the counts are the plant's travel to within one
    /// count. And the true chair (not its tilt reading) is caught: from −5° it never passes
    /// 10° (measured 5.0–6.9°) and its swing over the sixth second is under 3°, 60 % of the
    /// start (measured 0.4–2.3°: the paper's controllers on noisy sensors are still settling),
    /// with the controller having pushed.
    #[test]
    fn the_trace_carries_the_boards_readings_and_the_host_flight_balances() {
        let every = loop_config().kalman_every;
        for v in Variant::ALL {
            let mut chair = Chair::new(v, -5f64.to_radians(), 1).unwrap();
            let mut control = host_loop(v).unwrap();
            let mut peak_force = 0.0f64;
            let (mut worst, mut last_second) = (0.0f64, 0.0f64);
            for k in 0..6000u32 {
                let z = chair.state().z;
                let (readings, record) = chair.read();
                let decoded = record.readings();
                // The record numbers the gyro from 0 where the board counts from 1: the
                // firmware only asks whether a sequence moved, so values and presence must be
                // equal and every sequence must move in step with the board's.
                let strip = |r: Readings| {
                    (
                        r.gyro.map(|g| g.value),
                        r.tilt.map(|t| t.value),
                        r.encoder,
                        r.bus_voltage.map(|b| b.value),
                    )
                };
                assert_eq!(strip(decoded), strip(readings), "{} period {k}", v.name());
                let gyro_seq = |r: &Readings| r.gyro.map(|g| g.sequence);
                assert_eq!(gyro_seq(&decoded), Some(k), "{} period {k}", v.name());
                assert_eq!(gyro_seq(&readings), Some(k + 1), "{} period {k}", v.name());
                assert_eq!(
                    decoded.tilt.map(|t| t.sequence),
                    readings.tilt.map(|t| t.sequence)
                );
                let due = k % every == 0;
                assert_eq!(readings.tilt.is_some(), due, "{} period {k}", v.name());
                if due {
                    assert_eq!(record.tilt_sequence, k / every + 1);
                }
                if !v.motor_encoder() {
                    let mpc = loop_config().metres_per_count;
                    let travel = f64::from(record.position_counts) * mpc;
                    assert!(
                        (travel - z).abs() <= mpc,
                        "{} period {k}: {} counts for z = {z} m",
                        v.name(),
                        record.position_counts
                    );
                }
                let out = control.step(&readings);
                peak_force = peak_force.max(out.force.abs());
                chair.actuate(out.duty);
                let theta = chair.state().theta.abs();
                worst = worst.max(theta);
                if k >= 5000 {
                    last_second = last_second.max(theta);
                }
            }
            eprintln!(
                "{}: worst |θ| {:.2}°, over the last second {:.2}°",
                v.name(),
                worst.to_degrees(),
                last_second.to_degrees()
            );
            assert!(worst < 10f64.to_radians(), "{}: {worst} rad", v.name());
            assert!(
                last_second < 3f64.to_radians(),
                "{}: {last_second} rad",
                v.name()
            );
            assert!(peak_force > 10.0, "{}: the controller acted", v.name());
        }
    }

    /// The ride the PIL replays is a whole ride (every phase, back on four wheels), its
    /// records carry what the host loop read (decoded as the firmware decodes them, the host
    /// loop sends the same, period by period), and its force and platform duty stay bounded.
    #[test]
    fn the_ride_trace_is_a_whole_ride_and_replays_to_the_same_commands() {
        let (trace, flown) = ride_flight(2.0, 40.0, 1).unwrap();
        let phases: std::collections::BTreeSet<u8> = flown.iter().map(|o| o.phase).collect();
        assert_eq!(phases.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
        assert_eq!(flown.last().unwrap().phase, 0, "ends on four wheels");
        assert!(
            trace.len() < 40_000,
            "ended before the timeout: {}",
            trace.len()
        );
        let replayed = ride_reference(&trace).unwrap();
        assert_eq!(replayed, flown);
        assert!(flown
            .iter()
            .all(|o| o.force_n.abs() <= 700.0 && o.platform_duty.abs() <= 1.0));
        // The wire format round-trips the mechanism's readings and the request.
        let r = RideRecord::of(
            trace[0].base,
            &StandReadings {
                platform_m: Some(-0.125),
                caster_loaded: None,
                caster_ends: (true, false),
            },
            RideRequest::SitDown,
        );
        let b = r.encode();
        assert_eq!(&b[32..36], &(-0.125f32).to_le_bytes());
        let (_, s, q) = r.decoded();
        assert_eq!(s.platform_m, Some(-0.125));
        assert_eq!((s.caster_loaded, s.caster_ends), (None, (true, false)));
        assert_eq!(q, RideRequest::SitDown);
    }

    /// The improved design's host loop balances the chair from −5° on motor-encoder counts
    /// (relative to the chair) and comes back towards its start.
    #[test]
    fn host_design_loop_balances_on_motor_encoder_counts() {
        let trace = closed_loop_trace(Variant::Upright, -5f64.to_radians(), 5000, 1).unwrap();
        let forces = reference_forces(Variant::Upright, &trace).unwrap();
        let last = trace.last().unwrap();
        assert!(last.tilt_rad.abs() < 3f32.to_radians(), "{last:?}");
        assert!(forces.iter().all(|f| f.is_finite() && f.abs() <= 700.0));
        // The chair pitches from −5° to upright while it rolls, and the motor encoder sees
        // both. The loop's odometry must recover the travel over the floor: compared with the
        // plant's own z every period. (Read as floor travel, the counts would be off by
        // r·5° ≈ 12.7 mm from the first period.)
        let mut chair = Chair::new(Variant::Upright, -5f64.to_radians(), 1).unwrap();
        let mut control = host_loop(Variant::Upright).unwrap();
        let mpc = calibrated::design_loop_config().base.metres_per_count;
        let (mut worst, mut naive_worst) = (0.0f64, 0.0f64);
        let mut travel = 0.0f64;
        let mut origin = None;
        for _ in 0..5000 {
            let z = chair.state().z;
            let r = chair.sense();
            let out = control.step(&r.readings());
            if out.fault.is_none() {
                worst = worst.max((out.measurement.z - z).abs());
            }
            // The same counts read as travel over the floor, from the first reading.
            let o = *origin.get_or_insert(r.position_counts);
            naive_worst = naive_worst.max((f64::from(r.position_counts - o) * mpc - z).abs());
            travel = travel.max(z.abs());
            chair.actuate(out.duty);
        }
        assert!(travel > 0.01, "the chair rolled ({travel} m)");
        // Measured: 4.9 mm at worst (the pitch estimate's error during the catch, times r),
        // against 12.7 mm for the counts read as floor travel.
        assert!(
            naive_worst > 0.01,
            "naive reading off by only {naive_worst} m"
        );
        assert!(worst < 8e-3, "odometry off by {worst} m");
    }
}
