//! The simulator as a board: the firmware's hardware traits over the sensor and plant models.
//!
//! Every closed loop of the simulator is the firmware's own [`upright_firmware::DesignLoop`]
//! flying a [`SimBoard`]: the board samples its sensor models from the plant's state
//! ([`RateGyro`], [`TiltAccelerometer`], [`WheelEncoder`], [`BusVoltmeter`]), hands the readings
//! over as a board does (`f32` values with sample counters, encoder counts and counts/s), and
//! integrates the plant over one control period under what the loop commanded: the duty
//! ([`MotorDrive`]) when the chair has its drivetrain and its firmware forms the duty, the force
//! otherwise (the paper's plant takes a force at the axle). So the simulator, the firmware's test
//! rig and the processor-in-the-loop host run one control step, not three copies of it.
//!
//! Three sensor suites ([`BoardSensors`]):
//! - [`BoardSensors::Exact`]: the true state, for the paper's study (its controllers were
//!   designed and reported on true states). The tilt is read every period and passed through
//!   ([`ExactTilt`]); the encoder reads the axle's travel over the floor at 1 µm per count.
//! - [`BoardSensors::Imu`]: the configured gyro and accelerometer models with the same exact
//!   floor odometry.
//! - [`BoardSensors::Chair`]: the chair's parts (ADC, saturation, drifting bias, motor encoders
//!   that turn with the chair and a velocity over a window of periods, a bus voltmeter).
//!
//! The random draws happen in the order the firmware reads the sensors (gyro, accelerometer
//! when the filter is due, encoder, bus), one stream per run, so a seed fixes a run. A
//! [`Dropout`] makes a read fail while the sensor still samples (its draws are made), so a
//! dropout changes nothing but the readings it removes.

use rand_chacha::ChaCha8Rng;
use upright_estimation::{EncoderMount, Estimate, SensorStatus, TiltEstimator};
use upright_firmware::{
    BusVoltmeter, EncoderReading, ErrorKind, MotorDrive, RateGyro, Reading, TiltAccelerometer,
    WheelEncoder, DUTY_FULL_SCALE,
};
use upright_plant::{ChairPlant, Command, Drivetrain, LinearPlant, NonlinearPlant, Plant, State};

use crate::chair::ChairInputs;
use crate::faults::{FaultError, FaultKind, FaultSpec};
use crate::sensors::{Adc, ChairSensorState, ImuModel};

/// Travel per count of the exact boards' floor odometry, m: fine enough that the count is the
/// travel for any metric we print (1 µm), coarse enough that ±2 km fits the counter.
pub const EXACT_METRES_PER_COUNT: f64 = 1e-7;

/// The plant a board flies.
// One plant per run, so the size difference between the variants costs nothing.
#[allow(clippy::large_enum_variant)]
pub enum BoardPlant {
    /// Paper Eq. 6–7.
    Nonlinear(NonlinearPlant<f64>),
    /// Paper Eq. 10.
    Linear(LinearPlant<f64>),
    /// The chair as built, with what acts on it (floor profile, pushes, lean).
    Chair(Box<(ChairPlant<f64>, ChairInputs)>),
}

impl BoardPlant {
    /// The plant as the common trait.
    pub fn as_plant(&self) -> &dyn Plant<f64> {
        match self {
            BoardPlant::Nonlinear(p) => p,
            BoardPlant::Linear(p) => p,
            BoardPlant::Chair(c) => &c.0,
        }
    }

    /// The chair as built, if it is one.
    pub fn chair(&self) -> Option<&ChairPlant<f64>> {
        match self {
            BoardPlant::Chair(c) => Some(&c.0),
            _ => None,
        }
    }

    /// `K1` (s⁻²) and `K2` ((kg m)⁻¹) of this plant linearised about upright, `θ̈ = K1 θ + K2 u`
    /// (docs/model.md §2): the paper's Table 2 chair, or the chair as built with its user
    /// folded in, where the motors' reaction torque on the body (`−u r`) adds `−M r / D0` to
    /// `K2` (`upright_control::ChairModel::coefficients`). For the supervisor's envelope.
    pub fn pitch_coefficients(&self) -> (f64, f64) {
        let (params, reaction) = match self {
            BoardPlant::Nonlinear(p) => (*p.params(), false),
            BoardPlant::Linear(p) => {
                let c = p.coefficients();
                return (c.k1, c.k2);
            }
            BoardPlant::Chair(c) => (
                *c.0.params(),
                c.0.drivetrain().is_some_and(|d| d.reaction_torque),
            ),
        };
        let k = params.linear_coefficients();
        if reaction {
            let m = params.total_translational_mass();
            let d0 = params.upright_determinant();
            (k.k1, -(params.m2 * params.l2 + m * params.l1) / d0)
        } else {
            (k.k1, k.k2)
        }
    }

    /// The wheel's rotation relative to the chair, rad (what a motor encoder turns through).
    fn relative_wheel_angle(&self, radius: f64) -> f64 {
        match self.chair() {
            Some(c) => c.chair_state().wheel_angle - c.state().theta,
            None => {
                let s = self.as_plant().state();
                s.z / radius - s.theta
            }
        }
    }

    /// The rate of [`relative_wheel_angle`](Self::relative_wheel_angle), rad/s.
    fn relative_wheel_rate(&self, radius: f64) -> f64 {
        match self.chair() {
            Some(c) => c.chair_state().wheel_rate - c.state().theta_dot,
            None => {
                let s = self.as_plant().state();
                s.z_dot / radius - s.theta_dot
            }
        }
    }

    /// One control period `[t, t + dt]` under `command`; returns the force applied at the axle.
    fn step(&mut self, command: Command<f64>, t: f64, dt: f64) -> f64 {
        match self {
            BoardPlant::Chair(c) => {
                let (plant, inputs) = &mut **c;
                let d = inputs.at(t, dt, plant.state().z);
                plant.step_with(command, &d, dt)
            }
            // The paper's plants have no motors: a duty has no meaning there, and the board
            // never sends one (see [`SimBoard::drives_by_duty`]).
            BoardPlant::Nonlinear(p) => p.step(command_force(command), dt),
            BoardPlant::Linear(p) => p.step(command_force(command), dt),
        }
    }
}

fn command_force(command: Command<f64>) -> f64 {
    match command {
        Command::Force(u) => u,
        Command::Duty(_) => 0.0,
    }
}

/// Which sensors the board has (module docs).
#[derive(Clone, Debug)]
pub enum BoardSensors {
    /// The true state.
    Exact,
    /// The configured IMU models; exact floor odometry.
    Imu(ImuModel),
    /// The chair's parts.
    Chair {
        /// This run's draw of their biases.
        state: ChairSensorState,
        /// Whether the firmware reads both gyro outputs (the improved design) or only the
        /// amplified one (the paper's).
        dual_range_gyro: bool,
    },
}

/// A sensor of the board, for [`Dropout`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoardSensor {
    /// The rate gyro.
    Gyro,
    /// The accelerometer.
    Accelerometer,
    /// The wheel encoders.
    Encoder,
    /// The bus voltmeter.
    BusVoltmeter,
}

/// A sensor whose reads fail over `[start_s, start_s + length_s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dropout {
    /// Which.
    pub sensor: BoardSensor,
    /// From when, s.
    pub start_s: f64,
    /// For how long, s.
    pub length_s: f64,
}

/// Why a read of the board failed: a bounded error as a driver's would be.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoardError {
    /// The board has no such sensor (a bus voltmeter without a drivetrain).
    NotFitted,
    /// The read failed (a [`Dropout`], or a sensor fault that makes reads fail).
    Dropped,
    /// The board has no power (the `power-off` fault).
    PoweredOff,
}

impl upright_firmware::Error for BoardError {
    fn kind(&self) -> ErrorKind {
        match self {
            BoardError::NotFitted => ErrorKind::NotFitted,
            BoardError::Dropped => ErrorKind::Timeout,
            BoardError::PoweredOff => ErrorKind::NotReady,
        }
    }
}

/// The board's encoder: where it sits, its resolution and the velocity window.
#[derive(Clone, Debug)]
struct EncoderModel {
    mount: EncoderMount,
    rad_per_count: f64,
    counts_per_rad: f64,
    /// `Some(window)`: counts truncated and the velocity from the count change over `window`
    /// periods (the chair's encoders); `None`: rounded counts and the exact rate.
    window: Option<usize>,
    ring: Vec<i64>,
    zero: f64,
}

/// The simulator as a board (module docs).
pub struct SimBoard {
    plant: BoardPlant,
    sensors: BoardSensors,
    rng: ChaCha8Rng,
    g: f64,
    dt: f64,
    radius: f64,
    encoder: EncoderModel,
    /// The bus voltmeter: its ADC (`None`: the exact voltage) and the voltage it reads before
    /// the plant's first step.
    bus: Option<(Option<Adc>, f64)>,
    /// Whether the plant takes the loop's duty (see [`SimBoard::drives_by_duty`]).
    duty_drive: bool,
    accelerations: (f64, f64),
    /// The plant's state this period (read once: every sensor samples the same instant).
    now: State<f64>,
    dropouts: Vec<Dropout>,
    faults: InjectedFaults,
    /// Completed control periods.
    period: u64,
    gyro_sequence: u32,
    tilt_sequence: u32,
    duty: i16,
}

impl SimBoard {
    /// A board on `plant` with `sensors`, its noise drawn from `rng` (the stream the chair
    /// sensors' biases were drawn from, if any), for control periods of `dt` s on wheels of
    /// `radius` m under gravity `g`. The chair's sensors read a bus voltmeter when the chair
    /// has its drivetrain (before the first step, the battery's open-circuit voltage at
    /// `initial_soc`).
    pub fn new(
        plant: BoardPlant,
        sensors: BoardSensors,
        rng: ChaCha8Rng,
        dt: f64,
        radius: f64,
        g: f64,
        initial_soc: f64,
    ) -> Self {
        let (mount, rad_per_count, window, bus) = match &sensors {
            BoardSensors::Chair { state, .. } => {
                let enc = state.model.encoder;
                let bus = plant
                    .chair()
                    .and_then(|c| c.drivetrain())
                    .map(|d: &Drivetrain<f64>| (Some(state.model.adc), d.battery.ocv(initial_soc)));
                (
                    EncoderMount::Motor,
                    enc.rad_per_count(),
                    Some(enc.velocity_window.max(1)),
                    bus,
                )
            }
            _ => (
                EncoderMount::Floor,
                EXACT_METRES_PER_COUNT / radius,
                None,
                None,
            ),
        };
        let mut board = SimBoard {
            plant,
            sensors,
            rng,
            g,
            dt,
            radius,
            encoder: EncoderModel {
                mount,
                rad_per_count,
                counts_per_rad: 1.0 / rad_per_count,
                ring: vec![0; window.unwrap_or(1)],
                window,
                zero: 0.0,
            },
            duty_drive: bus.is_some(),
            bus,
            accelerations: (0.0, 0.0),
            now: State::default(),
            dropouts: Vec::new(),
            faults: InjectedFaults::default(),
            period: 0,
            gyro_sequence: 0,
            tilt_sequence: 0,
            duty: 0,
        };
        board.now = board.plant.as_plant().state();
        board.encoder.zero = board.wheel_angle();
        board
    }

    /// The same board with reads that fail over the given intervals.
    pub fn with_dropouts(mut self, dropouts: Vec<Dropout>) -> Self {
        self.dropouts = dropouts;
        self
    }

    /// The same board with `faults` injected (crate::faults): sensor faults corrupt the
    /// samples it hands over, drive faults change the chair's drivetrain from their onset;
    /// pushes and leans are the scenario's ([`crate::faults::add_loads`]) and skipped here.
    /// Refused, naming the fault, when the board lacks what a fault needs (a drivetrain for
    /// drive faults; the stand-up mechanism's faults are refused on every board today).
    pub fn with_faults(mut self, faults: &[FaultSpec]) -> Result<Self, FaultError> {
        for f in faults {
            f.check()?;
            let has_drivetrain = self.plant.chair().is_some_and(|c| c.drivetrain().is_some());
            let not_fitted = |needs| FaultError::NotFitted {
                fault: f.kind,
                needs,
            };
            match f.kind {
                k if k.is_sensor() => {}
                k if k.is_drive() && !has_drivetrain => {
                    return Err(not_fitted("the chair as built with its drivetrain"))
                }
                k if k.is_drive() => {}
                // The scenario adds them to the chair's loads (faults::add_loads): they
                // need the user's mass, which the board does not know.
                FaultKind::Push | FaultKind::Lean => continue,
                FaultKind::PlatformStuck | FaultKind::CasterStuck if self.has_stand() => {}
                _ => return Err(not_fitted("a stand-up mechanism (platform and casters)")),
            }
            self.faults.list.push(*f);
        }
        Ok(self)
    }

    /// Whether the board has the chair's sensors (rather than exact ones or an IMU model).
    pub fn has_chair_sensors(&self) -> bool {
        matches!(self.sensors, BoardSensors::Chair { .. })
    }

    /// The encoders' mounting, for the loop's configuration.
    pub fn encoder_mount(&self) -> EncoderMount {
        self.encoder.mount
    }

    /// Wheel travel per encoder count, m, for the loop's configuration.
    pub fn metres_per_count(&self) -> f64 {
        self.encoder.rad_per_count * self.radius
    }

    /// Whether the loop's duty drives the plant (the chair's drivetrain with the chair's
    /// sensors, whose firmware forms the duty from the force): otherwise the board applies the
    /// loop's force, as the paper's plant takes it.
    pub fn drives_by_duty(&self) -> bool {
        self.duty_drive
    }

    /// The same board with its encoders replaced by exact ones of `metres_per_count` (rounded
    /// counts, the exact rate) mounted as `mount`: a host that must read the encoder a chip's
    /// loop was configured for (the processor-in-the-loop host).
    pub fn with_encoder(mut self, mount: EncoderMount, metres_per_count: f64) -> Self {
        let rad_per_count = metres_per_count / self.radius;
        self.encoder = EncoderModel {
            mount,
            rad_per_count,
            counts_per_rad: 1.0 / rad_per_count,
            window: None,
            ring: vec![0],
            zero: 0.0,
        };
        self.encoder.zero = self.wheel_angle();
        self
    }

    /// The same board with an exact bus voltmeter, if its plant has a drivetrain (before the
    /// first step it reads the open-circuit voltage at `initial_soc`). It does not make the
    /// board drive by duty.
    pub fn with_bus_voltmeter(mut self, initial_soc: f64) -> Self {
        let ocv = self
            .plant
            .chair()
            .and_then(|c| c.drivetrain())
            .map(|d| d.battery.ocv(initial_soc));
        self.bus = ocv.map(|v| (None, v));
        self
    }

    /// The plant.
    pub fn plant(&self) -> &BoardPlant {
        &self.plant
    }

    /// The plant's state now.
    #[inline]
    pub fn state(&self) -> State<f64> {
        self.now
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.period as f64 * self.dt
    }

    /// The tilt a board measures before it releases the chair (a gyro and an accelerometer
    /// sample, drawn as any other): the loop's filter starts from it.
    pub fn startup_tilt(&mut self) -> f64 {
        let s = self.state();
        match &mut self.sensors {
            BoardSensors::Exact => s.theta,
            BoardSensors::Imu(imu) => {
                imu.sample(&mut self.rng, s.theta, 0.0, 0.0, 0.0, self.g)
                    .accel_angle_rad
            }
            BoardSensors::Chair { state, .. } => {
                let _ = state.gyro(&mut self.rng, 0.0, 0.0);
                state.accel_angle(&mut self.rng, s.theta, 0.0, 0.0, 0.0, 0.0, self.g)
            }
        }
    }

    /// Integrates the plant over one control period under the force (`drives_by_duty` false)
    /// or the duty last set; returns the force applied at the axle, N.
    pub fn advance(&mut self, force_n: f64) -> f64 {
        let command = if self.drives_by_duty() {
            Command::Duty(f64::from(self.duty) / f64::from(DUTY_FULL_SCALE))
        } else {
            Command::Force(force_n)
        };
        let t = self.time_s();
        let command = self.apply_drive_faults(command, t);
        let applied = self.plant.step(command, t, self.dt);
        let plant = self.plant.as_plant();
        self.accelerations = plant.accelerations();
        self.now = plant.state();
        self.period += 1;
        applied
    }

    /// Integrates the plant over one period under `duty` whatever the board's drive: the
    /// motors on the chair as built, the force `duty × force_at_full_duty_n` on the paper's
    /// plant (a processor-in-the-loop host, whose chip sends only the duty).
    pub fn advance_with_duty(&mut self, duty: i16, force_at_full_duty_n: f64) -> f64 {
        let command = match self.plant {
            BoardPlant::Chair(ref c) if c.0.drivetrain().is_some() => {
                Command::Duty(f64::from(duty) / f64::from(DUTY_FULL_SCALE))
            }
            _ => {
                Command::Force(f64::from(duty) / f64::from(DUTY_FULL_SCALE) * force_at_full_duty_n)
            }
        };
        let t = self.time_s();
        let command = self.apply_drive_faults(command, t);
        let applied = self.plant.step(command, t, self.dt);
        let plant = self.plant.as_plant();
        self.accelerations = plant.accelerations();
        self.now = plant.state();
        self.period += 1;
        applied
    }

    #[inline]
    fn dropped(&self, sensor: BoardSensor) -> bool {
        if self.dropouts.is_empty() {
            return false;
        }
        let t = self.time_s();
        self.dropouts
            .iter()
            .any(|d| d.sensor == sensor && t >= d.start_s && t < d.start_s + d.length_s)
    }

    /// The wheel's angle as the encoder sees it, rad.
    fn wheel_angle(&self) -> f64 {
        match self.encoder.mount {
            EncoderMount::Motor => self.plant.relative_wheel_angle(self.radius),
            EncoderMount::Floor => self.now.z / self.radius,
        }
    }

    /// A sample as the driver hands it over (`f32`, with its counter), unless the read is
    /// dropped now (the sample was still taken: its draws are made either way).
    fn deliver(
        &mut self,
        sensor: BoardSensor,
        value: f64,
        sequence: u32,
    ) -> Result<Reading, BoardError> {
        let value = if self.faults.list.is_empty() {
            value
        } else {
            self.corrupt(sensor, value)?
        };
        if self.dropped(sensor) {
            return Err(BoardError::Dropped);
        }
        Ok(Self::reading(value, sequence))
    }

    /// The sample as the active sensor faults leave it (the faults' module docs), or the
    /// failed read.
    fn corrupt(&mut self, sensor: BoardSensor, value: f64) -> Result<f64, BoardError> {
        let t = self.time_s();
        let mut out = value;
        for f in self.faults.list.iter().filter(|f| f.active_at(t)) {
            match (sensor, f.kind) {
                (_, FaultKind::PowerOff) => return Err(BoardError::PoweredOff),
                (BoardSensor::Gyro, FaultKind::GyroNan) => out = f64::NAN,
                (BoardSensor::Gyro, FaultKind::GyroStuck) => {
                    out = *self.faults.stuck_gyro.get_or_insert(self.faults.last_gyro)
                }
                (BoardSensor::Gyro, FaultKind::GyroBias) => out += f.value_or_default(),
                (BoardSensor::Gyro, FaultKind::GyroSaturated)
                | (BoardSensor::Accelerometer, FaultKind::AccelSaturated) => {
                    out = f.value_or_default()
                }
                (BoardSensor::Accelerometer, FaultKind::AccelDropout) => {
                    return Err(BoardError::Dropped)
                }
                _ => {}
            }
        }
        if sensor == BoardSensor::Gyro {
            self.faults.last_gyro = value;
        }
        Ok(out)
    }

    /// The command the plant gets under the active drive faults; changes the drivetrain at a
    /// fault's onset and the state of charge while the battery sags.
    fn apply_drive_faults(&mut self, command: Command<f64>, t: f64) -> Command<f64> {
        if self.faults.list.is_empty() {
            return command;
        }
        let BoardPlant::Chair(c) = &mut self.plant else {
            return command;
        };
        let plant = &mut c.0;
        let mut command = command;
        for (i, f) in self.faults.list.iter().enumerate() {
            if !f.kind.is_drive() || !f.active_at(t) {
                continue;
            }
            let first = self.faults.started & (1 << i) == 0;
            self.faults.started |= 1 << i;
            match f.kind {
                // One of two motors open-circuit: the other one carries on alone.
                FaultKind::MotorLost if first => {
                    if let Some(d) = plant.drivetrain_mut() {
                        d.motor.count = (d.motor.count / 2).max(1);
                    }
                }
                // No current can flow: an open bridge, or no supply (the bridge's body diodes'
                // conduction into a dead bus is neglected).
                FaultKind::MotorsLost | FaultKind::PowerOff if first => {
                    if let Some(d) = plant.drivetrain_mut() {
                        d.motor.current_limit = 0.0;
                    }
                }
                // With no supply the parking brakes' coils let go and their springs apply them,
                // once the armature has crossed its gap.
                FaultKind::PowerOff if t >= f.onset_s + PARKING_BRAKE_APPLY_S => {
                    if let Some(d) = plant.drivetrain_mut() {
                        d.parking_brake.engaged = true;
                    }
                }
                FaultKind::MotorStuck => command = Command::Duty(f.value_or_default()),
                // Both low sides on: the windings are shorted through the bridge, which is
                // the drive at duty 0 (current -ke ω / R: dynamic braking).
                FaultKind::DriveShort => command = Command::Duty(0.0),
                FaultKind::BatterySag => {
                    let mut state = plant.chair_state();
                    let start = *self.faults.soc_at_sag.get_or_insert(state.soc);
                    let gone = ((t - f.onset_s) / f.value_or_default()).clamp(0.0, 1.0);
                    state.soc = start * (1.0 - gone);
                    plant.set_chair_state(state);
                }
                _ => {}
            }
        }
        command
    }

    fn reading(value: f64, sequence: u32) -> Reading {
        Reading {
            value: value as f32,
            sequence,
        }
    }
}

/// How long a spring-applied brake takes to apply once its coil loses power, s: 30 ms, the
/// armature's fall across its air gap (the engagement times of small spring-applied brakes
/// are tens of milliseconds).
pub const PARKING_BRAKE_APPLY_S: f64 = 0.03;

impl RateGyro for SimBoard {
    type Error = BoardError;
    fn read_rate(&mut self) -> Result<Reading, BoardError> {
        let s = self.state();
        let rate = match &mut self.sensors {
            BoardSensors::Exact => s.theta_dot,
            BoardSensors::Imu(imu) => imu.gyro.sample(&mut self.rng, s.theta_dot),
            BoardSensors::Chair {
                state,
                dual_range_gyro,
            } => {
                let (four_x, out) = state.gyro_outputs(&mut self.rng, s.theta_dot, self.dt);
                if *dual_range_gyro {
                    state.model.gyro.combined(four_x, out)
                } else {
                    four_x
                }
            }
        };
        self.gyro_sequence = self.gyro_sequence.wrapping_add(1);
        self.deliver(BoardSensor::Gyro, rate, self.gyro_sequence)
    }
}

impl TiltAccelerometer for SimBoard {
    type Error = BoardError;
    fn read_tilt(&mut self) -> Result<Reading, BoardError> {
        let s = self.state();
        let (thdd, zdd) = self.accelerations;
        let tilt = match &mut self.sensors {
            BoardSensors::Exact => s.theta,
            BoardSensors::Imu(imu) => {
                imu.accel
                    .sample(&mut self.rng, s.theta, s.theta_dot, thdd, zdd, self.g)
            }
            BoardSensors::Chair { state, .. } => {
                let floor_acc = self
                    .plant
                    .chair()
                    .map_or(0.0, |c| c.output().floor_vertical_acceleration);
                state.accel_angle(
                    &mut self.rng,
                    s.theta,
                    s.theta_dot,
                    thdd,
                    zdd,
                    floor_acc,
                    self.g,
                )
            }
        };
        self.tilt_sequence = self.tilt_sequence.wrapping_add(1);
        self.deliver(BoardSensor::Accelerometer, tilt, self.tilt_sequence)
    }
}

impl WheelEncoder for SimBoard {
    type Error = BoardError;
    fn read(&mut self) -> Result<EncoderReading, BoardError> {
        let angle = self.wheel_angle() - self.encoder.zero;
        let per_rad = self.encoder.counts_per_rad;
        let (count, counts_per_s) = match self.encoder.window {
            Some(window) => {
                // A quadrature counter truncates; its velocity is the count change over the
                // last `window` periods (fewer at the start).
                let count = (angle * per_rad).floor() as i64;
                let k = usize::try_from(self.period).unwrap_or(usize::MAX);
                let slot = k % window;
                let old = self.encoder.ring[slot];
                self.encoder.ring[slot] = count;
                let span = k.min(window) as f64 * self.dt;
                let v = if k == 0 {
                    0
                } else {
                    ((count - old) as f64 / span).round() as i32
                };
                (count, v)
            }
            None => {
                let rate = match self.encoder.mount {
                    EncoderMount::Floor => self.now.z_dot / self.radius,
                    EncoderMount::Motor => self.plant.relative_wheel_rate(self.radius),
                };
                let v =
                    round_to_i64(rate * per_rad).clamp(i64::from(i32::MIN), i64::from(i32::MAX));
                (round_to_i64(angle * per_rad), v as i32)
            }
        };
        if self.dropped(BoardSensor::Encoder) {
            return Err(BoardError::Dropped);
        }
        let (count, counts_per_s) = self.encoder_faults(count, counts_per_s)?;
        // The counter is 32 bits and wraps, as a hardware one does; the loop uses differences.
        Ok(EncoderReading {
            position_counts: count as i32,
            velocity_counts_per_s: counts_per_s,
        })
    }
}

impl SimBoard {
    /// The encoder reading under the active encoder faults: both counters stopped (the count
    /// frozen at onset, speed 0), or one (the average of the two moves at half the travel
    /// since onset, at half the speed).
    fn encoder_faults(&mut self, count: i64, counts_per_s: i32) -> Result<(i64, i32), BoardError> {
        if self.faults.list.is_empty() {
            return Ok((count, counts_per_s));
        }
        let t = self.time_s();
        let mut out = (count, counts_per_s);
        for f in self.faults.list.iter().filter(|f| f.active_at(t)) {
            match f.kind {
                FaultKind::PowerOff => return Err(BoardError::PoweredOff),
                FaultKind::EncoderLoss => {
                    out = (*self.faults.encoder_at_loss.get_or_insert(count), 0);
                }
                FaultKind::EncoderLossOne => {
                    let at = *self.faults.encoder_at_loss.get_or_insert(count);
                    out = (at + (count - at).div_euclid(2), counts_per_s / 2);
                }
                _ => {}
            }
        }
        Ok(out)
    }
}

/// The faults a board carries and what they remember.
#[derive(Clone, Debug, Default)]
struct InjectedFaults {
    list: Vec<FaultSpec>,
    /// The gyro's last sample, for a gyro that sticks.
    last_gyro: f64,
    stuck_gyro: Option<f64>,
    /// The encoder count when an encoder stopped.
    encoder_at_loss: Option<i64>,
    /// The state of charge when the battery started to sag.
    soc_at_sag: Option<f64>,
    /// Which drive faults have had their onset (bit i for entry i; a run carries few).
    started: u64,
}

/// How close to an end of its travel the caster actuators' end switch closes, m.
pub const CASTER_END_SWITCH_M: f64 = 0.5e-3;

impl upright_firmware::ride::StandBoard for SimBoard {
    fn platform_position(&mut self) -> Option<f32> {
        if self.powered_off() {
            return None;
        }
        // A potentiometer on the rail read through the ADC; its resolution (12 bits over the
        // 0.45 m travel: 0.11 mm) is far below anything the transition resolves, so the
        // reading is the position in f32.
        self.plant
            .chair()
            .and_then(|c| c.platform_position())
            .map(|s| s as f32)
    }

    fn set_platform_duty(&mut self, duty: f32) {
        let stuck = self.stuck_mechanism(FaultKind::PlatformStuck).is_some() || self.powered_off();
        if let BoardPlant::Chair(c) = &mut self.plant {
            let mut cmd = c.0.stand_command();
            cmd.platform = if stuck {
                // A stuck platform motor: no current; its self-locking screw holds.
                upright_plant::PlatformDrive::Coast
            } else {
                upright_plant::PlatformDrive::Duty(f64::from(duty))
            };
            c.0.set_stand_command(cmd);
        }
    }

    fn caster_loaded(&mut self) -> Option<bool> {
        if self.powered_off() {
            return None;
        }
        self.plant.chair().and_then(|c| c.caster_load_switch())
    }

    fn caster_ends(&mut self) -> (bool, bool) {
        let Some(c) = self.plant.chair() else {
            return (false, false);
        };
        match (
            c.stand_state(),
            c.stand_model().and_then(|m| m.params().casters),
        ) {
            (Some(state), Some(k)) if !self.powered_off() => {
                let h = state.caster_hub_height;
                (
                    (h - k.hub_lowered).abs() <= CASTER_END_SWITCH_M,
                    (h - k.hub_raised).abs() <= CASTER_END_SWITCH_M,
                )
            }
            _ => (false, false),
        }
    }

    fn set_casters(&mut self, command: upright_firmware::transition::CasterCommand) {
        use upright_firmware::transition::CasterCommand;
        let stuck = self.stuck_mechanism(FaultKind::CasterStuck).is_some() || self.powered_off();
        if let BoardPlant::Chair(c) = &mut self.plant {
            let mut cmd = c.0.stand_command();
            cmd.casters = match command {
                _ if stuck => upright_plant::CasterLift::Hold,
                CasterCommand::Raise => upright_plant::CasterLift::Raise,
                CasterCommand::Lower => upright_plant::CasterLift::Lower,
                CasterCommand::Hold => upright_plant::CasterLift::Hold,
            };
            c.0.set_stand_command(cmd);
        }
    }
}

impl SimBoard {
    /// Whether the main supply has been removed (the `power-off` fault).
    fn powered_off(&self) -> bool {
        let t = self.time_s();
        self.faults
            .list
            .iter()
            .any(|f| f.kind == FaultKind::PowerOff && f.active_at(t))
    }

    /// The active fault of `kind` on the stand-up mechanism, if any.
    fn stuck_mechanism(&self, kind: FaultKind) -> Option<&FaultSpec> {
        let t = self.time_s();
        self.faults
            .list
            .iter()
            .find(|f| f.kind == kind && f.active_at(t))
    }

    /// Places the chair with its stand-up mechanism at frame pitch `theta_rad`, at rest, with
    /// the mechanism in `stand` (before the loop is built: its filter starts from the tilt
    /// read here). Nothing happens on a chair without the mechanism.
    pub fn place_stand(&mut self, theta_rad: f64, stand: upright_plant::StandState<f64>) {
        let BoardPlant::Chair(c) = &mut self.plant else {
            return;
        };
        if c.0.stand_model().is_none() {
            return;
        }
        let mut state = c.0.chair_state();
        state.body.theta = theta_rad;
        state.body.theta_dot = 0.0;
        state.body.z_dot = 0.0;
        state.wheel_rate = 0.0;
        c.0.set_chair_state(state);
        c.0.set_stand_state(stand);
        self.now = self.plant.as_plant().state();
        self.encoder.zero = self.wheel_angle();
    }

    /// Whether the board's chair has the stand-up mechanism.
    pub fn has_stand(&self) -> bool {
        self.plant
            .chair()
            .is_some_and(|c| c.stand_model().is_some())
    }
}

/// The ramp of a lean fault, s: a user reaching forward takes a few tenths of a second.
pub const LEAN_FAULT_RAMP_S: f64 = 0.3;

impl BusVoltmeter for SimBoard {
    type Error = BoardError;
    fn read_bus_voltage(&mut self) -> Result<Reading, BoardError> {
        let Some((adc, before_first_step)) = self.bus else {
            return Err(BoardError::NotFitted);
        };
        let bus = self
            .plant
            .chair()
            .map_or(0.0, |c| c.output().drive.bus_voltage);
        // Through a 1:10 divider on the ADC; the plant reports no bus before its first step.
        let volts = match adc {
            _ if bus <= 0.0 => before_first_step,
            Some(adc) => 10.0 * adc.quantise(0.1 * bus),
            None => bus,
        };
        if self.dropped(BoardSensor::BusVoltmeter) {
            return Err(BoardError::Dropped);
        }
        let volts = if self.faults.list.is_empty() {
            volts
        } else {
            self.corrupt(BoardSensor::BusVoltmeter, volts)?
        };
        let sequence = u32::try_from(self.period & u64::from(u32::MAX)).unwrap_or(0);
        Ok(Self::reading(volts, sequence))
    }
}

impl MotorDrive for SimBoard {
    type Error = core::convert::Infallible;
    fn set(&mut self, duty: i16) -> Result<(), Self::Error> {
        self.duty = duty;
        Ok(())
    }
}

/// `x` rounded half away from zero, as `f64::round`, without a call into libm on x86-64's
/// baseline (no SSE4.1 `roundsd`): the conversion truncates toward zero and saturates.
#[inline(always)]
fn round_to_i64(x: f64) -> i64 {
    (x + 0.5f64.copysign(x)) as i64
}

/// The "filter" of an exact board: the tilt it is given, every period.
#[derive(Clone, Copy, Debug)]
pub struct ExactTilt {
    angle: f64,
    dt: f64,
}

impl ExactTilt {
    /// For samples `dt` s apart (the control period: the exact board's tilt is read each one).
    pub fn new(dt: f64) -> Self {
        Self { angle: 0.0, dt }
    }
}

impl TiltEstimator<f64> for ExactTilt {
    fn update(&mut self, gyro_rad_s: Option<f64>, accel_angle_rad: Option<f64>) -> Estimate<f64> {
        let gyro = gyro_rad_s.filter(|g| g.is_finite());
        let tilt = accel_angle_rad.filter(|a| a.is_finite());
        let status = match (gyro.is_some(), tilt.is_some()) {
            (true, true) => SensorStatus::Ok,
            (true, false) => SensorStatus::AccelRejected,
            (false, true) => SensorStatus::GyroRejected,
            (false, false) => SensorStatus::BothRejected,
        };
        let rate = gyro.unwrap_or(0.0);
        self.angle = tilt.unwrap_or(self.angle + rate * self.dt);
        Estimate {
            angle: self.angle,
            rate,
            bias: 0.0,
            status,
        }
    }
    fn angle(&self) -> f64 {
        self.angle
    }
    fn reset(&mut self, angle_rad: f64) {
        if angle_rad.is_finite() {
            self.angle = angle_rad;
        }
    }
    fn sample_time(&self) -> f64 {
        self.dt
    }
}
