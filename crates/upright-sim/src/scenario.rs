//! One closed-loop run: plant, sensors, estimator and controller composed at their rates.
//!
//! The control step is the firmware's ([`upright_firmware::DesignLoop`], in f64) flying the
//! simulator's board ([`crate::board::SimBoard`]); this module chooses the board, the filter
//! and the controller from a [`Scenario`] and records the run.
//!
//! Timing (docs/model.md, "Timing"): the controller runs every `simulation.control_dt_s`
//! (1 ms); the plant integrates that period with the command held (zero-order hold); a tilt
//! filter runs every `estimator.dt_s` (10 ms) and its angle is held in between, while the
//! controller's θ̇ is each period's gyro reading less the filter's bias estimate. With
//! `estimator = none` the board reports the true state, read every period.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use thiserror::Error;
use upright_control::{
    BalanceController, ChairModel, ControlOutput, IntervalType2Controller, Lqr, Measurement,
    NoController, Type1Controller, UprightController, UprightDesign,
};
use upright_firmware::{
    DesignLoop, DesignLoopConfig, DriveModel, ForceLimit, LoopConfig, Mode, Readings,
    SafetySupervisor, Supervisor, SupervisorInput, Verdict,
};
use upright_fuzzy::TypeReducer;
use upright_plant::{zoh, FloorPreset, LinearPlant, NonlinearPlant, State};

use crate::board::{BoardPlant, BoardSensors, SimBoard};
use crate::chair::{self as chair_io, ChairInputs, FloorProfile, Lean, Push};
use crate::config::{Config, ConfigError, MAX_USER_MASS_KG};
use crate::estimator::{self, AnyEstimator};
use crate::faults::{self, FaultError, FaultSpec};
use crate::metrics::{MetricSpec, Metrics, MetricsAccumulator};
use crate::sensors::{ChairSensorState, ChairSensors, ImuModel};
use crate::timeseries::{Sample, TimeSeries};

/// Which controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// The paper's type-1 fuzzy controller.
    Type1,
    /// The paper's interval type-2 fuzzy controller.
    Type2,
    /// Discrete LQR on the linearised plant.
    Lqr,
    /// The improved design: LQR with integral action on z on the chair as
    /// built, with force-aware limits ([`upright_control::UprightController`]).
    Upright,
    /// Zero force.
    None,
}

impl ControllerKind {
    /// The controllers every study compares (`reproduce`, `floors`, `envelope`): the paper's
    /// type-1 and type-2, the LQR baseline, and the improved design.
    pub const COMPARED: [ControllerKind; 4] = [
        ControllerKind::Type1,
        ControllerKind::Type2,
        ControllerKind::Lqr,
        ControllerKind::Upright,
    ];

    /// Name as on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Type1 => "type1",
            ControllerKind::Type2 => "type2",
            ControllerKind::Lqr => "lqr",
            ControllerKind::Upright => "upright",
            ControllerKind::None => "none",
        }
    }
}

/// Which plant model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantKind {
    /// Paper Eq. 6–7 with RK4.
    Nonlinear,
    /// Paper Eq. 10, exact zero-order-hold discretisation.
    Linear,
}

/// Which tilt estimator feeds the controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorKind {
    /// True states.
    None,
    /// The paper's one-state filter with fixed Q, R.
    KfPaper,
    /// The paper's one-state filter with the Table-4 schedule.
    KfAdaptive,
    /// Two-state filter (angle + gyro bias).
    KfBias,
    /// The improved design's filter: the two-state filter on an accelerometer angle
    /// compensated with the wheel-encoder acceleration ([`upright_estimation::CompensatedTilt`]).
    Upright,
}

/// Which sensors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SensorKind {
    /// Exact readings.
    Ideal,
    /// The configured noise, bias and specific-force model.
    Noisy,
    /// The sensors as on the chair ([`crate::sensors::ChairSensors::as_built`], or
    /// [`RunOptions::chair_sensors`]): gyro bias drift, saturation, 10-bit ADC, the
    /// accelerometer's specific force including the floor's vertical acceleration, wheel
    /// encoders for z and ż (so wheel slip corrupts odometry), and — with a drivetrain — the
    /// force demand turned into a duty by firmware ([`upright_plant::Drivetrain::force_to_duty`]
    /// on the encoder's wheel rate and the measured bus voltage). Needs an estimator.
    Chair,
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Controller.
    pub controller: ControllerKind,
    /// Overrides the configured type-2 reducer.
    pub reducer: Option<TypeReducer<f64>>,
    /// Plant model.
    pub plant: PlantKind,
    /// Estimator.
    pub estimator: EstimatorKind,
    /// Sensors.
    pub sensors: SensorKind,
    /// Initial pitch (rad); the chair starts at rest at z = 0.
    pub theta0_rad: f64,
    /// Run length (s); `None` uses the configuration's.
    pub duration_s: Option<f64>,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Stop the run at a fall instead of simulating to the end.
    pub stop_at_fall: bool,
}

impl Scenario {
    /// The paper's simulation study: nonlinear plant, true states, ideal sensors.
    pub fn paper(controller: ControllerKind, theta0_deg: f64) -> Self {
        Scenario {
            controller,
            reducer: None,
            plant: PlantKind::Nonlinear,
            estimator: EstimatorKind::None,
            sensors: SensorKind::Ideal,
            theta0_rad: theta0_deg.to_radians(),
            duration_s: None,
            seed: 0,
            stop_at_fall: true,
        }
    }
}

/// The chair as built: what a run adds to the paper's plant. `None` and empty take
/// the configuration's `[drivetrain]`, `[floor]` and `[user]` sections, whose defaults add
/// nothing — so [`run`] is exactly the paper's plant unless the configuration asks otherwise.
/// Asking for any part of the chair as built brings its drivetrain unless `drivetrain` says
/// otherwise ([`ChairScenario::drivetrain_on`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChairScenario {
    /// Floor preset; `None` uses `floor.preset`.
    pub floor: Option<FloorPreset>,
    /// Drivetrain on or off; `None`: on for the chair as built, else `drivetrain.enabled`
    /// ([`ChairScenario::drivetrain_on`]).
    pub drivetrain: Option<bool>,
    /// Seated user's mass (kg, 0 = none); `None` uses `user.mass_kg`.
    pub payload_kg: Option<f64>,
    /// Pushes on the seat.
    pub pushes: Vec<Push>,
    /// A lean of the user (needs a user mass).
    pub lean: Option<Lean>,
    /// Seed of the floor profile; `None` derives it from the scenario's seed (a stream separate
    /// from the sensor noise, so adding a floor does not change the noise).
    pub floor_seed: Option<u64>,
    /// Faults injected into the run ([`crate::faults`]); a drive fault, a push or a lean puts
    /// the run on the chair as built.
    pub faults: Vec<FaultSpec>,
    /// The stand-up mechanism (platform, casters, anti-tip wheels: `upright_plant::stand`),
    /// fitted with its defaults; the chair as built. A ride ([`crate::ride`]) starts it on
    /// four wheels; otherwise the platform starts at its balance position.
    pub stand: bool,
}

impl ChairScenario {
    /// The floor under the run: [`ChairScenario::floor`], else the configuration's.
    pub fn floor_preset(&self, config: &Config) -> Result<FloorPreset, SimError> {
        match self.floor {
            Some(p) => Ok(p),
            None => Ok(config.floor_preset()?),
        }
    }

    /// The seated user's mass (kg): [`ChairScenario::payload_kg`], else `user.mass_kg`.
    pub fn payload(&self, config: &Config) -> f64 {
        self.payload_kg.unwrap_or(config.user.mass_kg)
    }

    /// Whether `scenario` runs on the chair as built: some part of it is asked for, by the
    /// run or by the configuration — a floor other than the ideal one, a seated user (a mass
    /// above 0), a push, a lean, or the chair's sensors (docs/model.md §1: the balancing
    /// phase is the paper's plant, the chair as built is modelled on top of it). The paper's
    /// plant otherwise. The one rule every front end follows (the CLI's `simulate` leaves the
    /// drivetrain to it).
    pub fn is_as_built(&self, config: &Config, scenario: &Scenario) -> Result<bool, SimError> {
        Ok(self.floor_preset(config)? != FloorPreset::Ideal
            || self.payload(config) > 0.0
            || !self.pushes.is_empty()
            || self.lean.is_some()
            || self.stand
            || self.faults.iter().any(|f| !f.kind.is_sensor())
            || scenario.sensors == SensorKind::Chair)
    }

    /// Whether the run has its drivetrain: [`ChairScenario::drivetrain`] if given; otherwise
    /// on for the chair as built ([`is_as_built`](Self::is_as_built)) — an ideal force source on
    /// a real floor is a different machine, one that can out-push the traction — and else the
    /// configuration's `drivetrain.enabled`.
    pub fn drivetrain_on(&self, config: &Config, scenario: &Scenario) -> Result<bool, SimError> {
        Ok(match self.drivetrain {
            Some(on) => on,
            None => self.is_as_built(config, scenario)? || config.drivetrain.enabled,
        })
    }

    /// The floor-profile seed for a scenario seed.
    pub fn profile_seed(&self, scenario_seed: u64) -> u64 {
        self.floor_seed
            .unwrap_or(scenario_seed ^ 0x6a09_e667_f3bc_c909)
    }
}

/// Why a run could not start.
#[derive(Debug, Error)]
pub enum SimError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A component rejected its parameters.
    #[error("{component}: {message}")]
    Component {
        /// Which part.
        component: &'static str,
        /// Why.
        message: String,
    },
    /// One of the run's own inputs is out of range (a front end can name the option it came
    /// from).
    #[error("{input}: {message}")]
    Input {
        /// Which input.
        input: RunInput,
        /// Why.
        message: String,
    },
}

/// The inputs of a run that [`run_chair_with`] checks itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunInput {
    /// [`Scenario::duration_s`] (or `simulation.duration_s`).
    Duration,
    /// [`Scenario::sensors`] against [`Scenario::estimator`].
    Sensors,
    /// [`ChairScenario::payload_kg`] (or `user.mass_kg`).
    Payload,
    /// [`ChairScenario::pushes`], by index.
    Push(usize),
    /// [`ChairScenario::lean`].
    Lean,
    /// [`ChairScenario::faults`], by index.
    Fault(usize),
}

impl core::fmt::Display for RunInput {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RunInput::Duration => f.write_str("run length"),
            RunInput::Sensors => f.write_str("sensors"),
            RunInput::Payload => f.write_str("payload"),
            RunInput::Push(i) => write!(f, "push {}", i + 1),
            RunInput::Lean => f.write_str("lean"),
            RunInput::Fault(i) => write!(f, "fault {}", i + 1),
        }
    }
}

fn input_error(input: RunInput, message: impl Into<String>) -> SimError {
    SimError::Input {
        input,
        message: message.into(),
    }
}

pub(crate) fn component(component: &'static str, e: impl core::fmt::Display) -> SimError {
    SimError::Component {
        component,
        message: e.to_string(),
    }
}

/// A controller of any kind (the simulator chooses at run time).
#[derive(Clone, Debug)]
pub enum AnyController {
    /// Type-1 fuzzy.
    Type1(Box<Type1Controller<f64>>),
    /// Interval type-2 fuzzy.
    Type2(Box<IntervalType2Controller<f64>>),
    /// LQR.
    Lqr(Lqr<f64>),
    /// The improved design.
    Upright(UprightController<f64>),
    /// None.
    None(NoController),
}

impl AnyController {
    /// Builds the configured controller of a kind.
    pub fn build(
        config: &Config,
        kind: ControllerKind,
        reducer: Option<TypeReducer<f64>>,
    ) -> Result<Self, SimError> {
        Ok(match kind {
            ControllerKind::Type1 => AnyController::Type1(Box::new(
                config
                    .type1_design()?
                    .type1()
                    .map_err(|e| component("type1", e))?,
            )),
            ControllerKind::Type2 => {
                let reducer = match reducer {
                    Some(r) => r,
                    None => config.type2_reducer()?,
                };
                AnyController::Type2(Box::new(
                    config
                        .type2_design()?
                        .type2(reducer)
                        .map_err(|e| component("type2", e))?,
                ))
            }
            ControllerKind::Lqr => {
                let params = config.wheelchair_params()?;
                let d = zoh(
                    &params.linear_coefficients(),
                    config.simulation.control_dt_s,
                );
                let q = config.lqr.q_diag;
                let q = core::array::from_fn(|i| {
                    core::array::from_fn(|j| if i == j { q[i] } else { 0.0 })
                });
                let (lqr, _) = Lqr::design(&d.phi, &d.gamma, &q, config.lqr.r)
                    .map_err(|e| component("lqr", e))?;
                AnyController::Lqr(lqr)
            }
            ControllerKind::Upright => AnyController::Upright(
                upright_design(config)?
                    .build()
                    .map_err(|e| component("upright", e))?,
            ),
            ControllerKind::None => AnyController::None(NoController),
        })
    }
}

impl BalanceController<f64> for AnyController {
    #[inline]
    fn step(&mut self, m: &Measurement<f64>) -> ControlOutput<f64> {
        match self {
            AnyController::Type1(c) => c.step(m),
            AnyController::Type2(c) => c.step(m),
            AnyController::Lqr(c) => c.step(m),
            AnyController::Upright(c) => c.step(m),
            AnyController::None(c) => c.step(m),
        }
    }
    fn reset(&mut self, z: f64) {
        match self {
            AnyController::Type1(c) => c.reset(z),
            AnyController::Type2(c) => c.reset(z),
            AnyController::Lqr(c) => c.reset(z),
            AnyController::Upright(c) => c.reset(z),
            AnyController::None(c) => BalanceController::<f64>::reset(c, z),
        }
    }
}

/// The improved design of the configuration's `[upright]` section: the gain is designed on the
/// configuration's chair with a user of `upright.design_payload_kg` and, when
/// `drivetrain.reaction_torque`, the motors' reaction torque on the body.
pub fn upright_design(config: &Config) -> Result<UprightDesign, SimError> {
    let u = &config.upright;
    let base = config.wheelchair_params()?;
    let p = base.with_payload(&chair_io::payload_from(u.design_payload_kg, &config.user));
    Ok(UprightDesign {
        model: ChairModel {
            mass: p.m1 + p.m2 + p.j1 / (p.l1 * p.l1),
            ml: p.m2 * p.l2,
            pitch_inertia: p.pitch_inertia(),
            g: p.g,
            wheel_radius: p.l1,
            reaction: if config.drivetrain.reaction_torque {
                1.0
            } else {
                0.0
            },
        },
        q_diag: u.q_diag,
        r: u.r,
        dt: config.simulation.control_dt_s,
        force_limit: u.force_limit_n,
        slew_n_per_s: u.slew_n_per_s,
        position_error_limit: u.position_error_limit_m,
        integral_limit: u.integral_limit_m_s,
    })
}

/// The firmware's loop as the simulator flies it (see [`control_loop`]).
pub type SimLoop = DesignLoop<f64, AnyEstimator, AnyController, SimSupervisor>;

/// The supervisor of a simulated loop: the configuration's plain force limit (the default, as
/// every published run has it), or the firmware's safety supervisor (`[supervisor] enabled`).
#[derive(Clone, Debug)]
pub enum SimSupervisor {
    /// `plant.force_limit_n` as a bound, nothing else.
    Limit(ForceLimit<f64>),
    /// [`SafetySupervisor`] (boxed: it is large next to the limit).
    Safety(Box<SafetySupervisor<f64>>),
}

impl SimSupervisor {
    /// The safety supervisor, if this is one.
    pub fn safety(&self) -> Option<&SafetySupervisor<f64>> {
        match self {
            SimSupervisor::Safety(s) => Some(s),
            SimSupervisor::Limit(_) => None,
        }
    }
}

impl Supervisor<f64> for SimSupervisor {
    #[inline]
    fn review(&mut self, input: &SupervisorInput<f64>) -> Verdict<f64> {
        match self {
            SimSupervisor::Limit(l) => l.review(input),
            SimSupervisor::Safety(s) => s.review(input),
        }
    }
    #[inline]
    fn mode(&self) -> Mode {
        match self {
            SimSupervisor::Limit(l) => Supervisor::<f64>::mode(l),
            SimSupervisor::Safety(s) => s.mode(),
        }
    }
}

/// The supervisor [`control_loop`] gives a loop on `board`: the force limit, or with
/// `[supervisor] enabled` the safety supervisor on the board's plant linearised
/// ([`BoardPlant::pitch_coefficients`](crate::board::BoardPlant::pitch_coefficients)) with the
/// smaller of its own and the plant's force limit.
pub fn sim_supervisor(config: &Config, board: &SimBoard) -> Result<SimSupervisor, SimError> {
    let s = &config.supervisor;
    if !s.enabled {
        return Ok(SimSupervisor::Limit(ForceLimit(config.force_limit())));
    }
    let (k1, k2) = board.plant().pitch_coefficients();
    let force = config
        .force_limit()
        .map_or(s.force_limit_n, |f| f.min(s.force_limit_n));
    let mut firmware = s.firmware(config.simulation.control_dt_s, k1, k2, force);
    if !board.has_chair_sensors() {
        // Exact and modelled-noise gyros can read one value for long (an exact one at rest
        // reads 0 every period): only the chair's converter is known to move.
        firmware.gyro_frozen_s = None;
    }
    if board.encoder_mount() != upright_estimation::EncoderMount::Motor {
        // Over the floor, a chair pitching on the spot leaves its encoder still.
        firmware.encoder_turn_rad = None;
    }
    SafetySupervisor::new(&firmware)
        .map(|s| SimSupervisor::Safety(Box::new(s)))
        .map_err(|e| component("supervisor", e))
}

/// The bound the simulator's loop puts on the encoder speed, m/s: far above anything a
/// simulated chair reaches, so no model reading is refused as implausible.
pub const MAX_SIMULATED_SPEED_M_S: f64 = 50.0;

/// What the board read and the loop sent in one control period (see [`run_chair_observed`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodReadings {
    /// The period's start (s).
    pub t_s: f64,
    /// The plant's true state the sensors sampled.
    pub state: State<f64>,
    /// The board's readings as the loop received them (`None`: failed, or for the tilt not
    /// read this period because the filter was not due).
    pub readings: Readings,
    /// The duty the loop sent, of ±[`upright_firmware::DUTY_FULL_SCALE`].
    pub duty: i16,
    /// The force at the axle over the period (N).
    pub force_n: f64,
    /// The loop's tilt estimate (rad).
    pub theta_hat_rad: f64,
    /// Each motor's armature current at the end of the period (A), on the chair as built with
    /// its drivetrain.
    pub motor_current_a: Option<f64>,
    /// The supervisor's mode this period ([`Mode::Normal`] unless `[supervisor] enabled`).
    pub supervisor: Mode,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// Every recorded control period (empty if [`RunOptions::keep_series`] was off).
    pub series: TimeSeries,
    /// docs/model.md §6 metrics.
    pub metrics: Metrics,
    /// How many control periods fell back to zero force because a measurement was bad.
    pub faults: usize,
}

/// Runs one scenario on the configuration's chair (`[drivetrain]`, `[floor]`, `[user]`; by
/// default the paper's ideal plant).
pub fn run(config: &Config, scenario: &Scenario) -> Result<RunResult, SimError> {
    run_chair(config, scenario, &ChairScenario::default())
}

/// How [`run_chair_with`] records and which chair sensors it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOptions {
    /// Measure every `record_every`-th control period (1 = all, as [`run`]): the metrics are
    /// those of these samples, and the series holds them when `keep_series`. 0 measures
    /// nothing (Monte Carlo trials: the metrics are then those of an empty series, and
    /// [`ChairRun::time_to_fall_s`] carries the outcome).
    pub record_every: usize,
    /// Keep the measured samples as [`RunResult::series`] (for a CSV, a plot, a series in
    /// JSON). Without it the series is empty and the metrics are computed as the run goes
    /// ([`crate::metrics::MetricsAccumulator`], identical to the bit), so a run of any length
    /// needs a few kilobytes instead of 72 bytes per control period.
    pub keep_series: bool,
    /// The model of [`SensorKind::Chair`]; `None` = [`ChairSensors::as_built`] with the
    /// configuration's gear ratio.
    pub chair_sensors: Option<ChairSensors>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            record_every: 1,
            keep_series: true,
            chair_sensors: None,
        }
    }
}

/// A run of [`run_chair_with`].
#[derive(Clone, Debug)]
pub struct ChairRun {
    /// The (possibly decimated or empty) series and its metrics.
    pub result: RunResult,
    /// When |θ| first exceeded the fall angle (s), whatever was recorded.
    pub time_to_fall_s: Option<f64>,
    /// Simulated time (s).
    pub simulated_s: f64,
}

/// Runs one scenario on the chair as built: `chair` overrides the configuration's drivetrain,
/// floor and user and adds pushes and a lean. The chair's physics needs the nonlinear plant.
pub fn run_chair(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
) -> Result<RunResult, SimError> {
    run_chair_with(config, scenario, chair, &RunOptions::default()).map(|r| r.result)
}

/// The board of a run: the plant of `scenario` and `chair` with the sensors it reads, checked
/// (what [`run_chair_with`] flies; a test rig or a processor-in-the-loop host flies it too).
pub fn chair_board(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
    options: &RunOptions,
) -> Result<SimBoard, SimError> {
    config.validate()?;
    if !scenario.theta0_rad.is_finite()
        || scenario.theta0_rad.abs() >= config.simulation.fall_angle_deg.to_radians()
    {
        return Err(SimError::Component {
            component: "scenario",
            message: format!(
                "initial angle {:.3}° must be finite and inside the fall angle ±{}°",
                scenario.theta0_rad.to_degrees(),
                config.simulation.fall_angle_deg
            ),
        });
    }
    let duration = scenario.duration_s.unwrap_or(config.simulation.duration_s);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(input_error(
            RunInput::Duration,
            format!("must be finite and > 0 s, got {duration}"),
        ));
    }
    let dt = config.simulation.control_dt_s;
    let params = config.wheelchair_params()?;
    let initial = State {
        theta: scenario.theta0_rad,
        theta_dot: 0.0,
        z: 0.0,
        z_dot: 0.0,
    };
    let preset = chair.floor_preset(config)?;
    let drive_on = chair.drivetrain_on(config, scenario)?;
    let payload_kg = chair.payload(config);
    if !(payload_kg.is_finite() && (0.0..=MAX_USER_MASS_KG).contains(&payload_kg)) {
        return Err(input_error(
            RunInput::Payload,
            format!("must be a mass from 0 to {MAX_USER_MASS_KG} kg, got {payload_kg}"),
        ));
    }
    for (i, p) in chair.pushes.iter().enumerate() {
        p.check().map_err(|m| input_error(RunInput::Push(i), m))?;
        if p.time_s >= duration {
            return Err(input_error(
                RunInput::Push(i),
                format!(
                    "starts at {} s, after the run ends ({duration} s): give a longer run",
                    p.time_s
                ),
            ));
        }
    }
    for (i, f) in chair.faults.iter().enumerate() {
        f.check()
            .map_err(|e| input_error(RunInput::Fault(i), e.to_string()))?;
        if f.onset_s >= duration {
            return Err(input_error(
                RunInput::Fault(i),
                format!(
                    "{} starts at {} s, after the run ends ({duration} s): give a longer run",
                    f.kind, f.onset_s
                ),
            ));
        }
    }
    if let Some(lean) = &chair.lean {
        lean.check().map_err(|m| input_error(RunInput::Lean, m))?;
        if payload_kg <= 0.0 {
            return Err(input_error(
                RunInput::Lean,
                "needs a seated user (a payload above 0 kg)",
            ));
        }
    }
    let physical = drive_on || chair.is_as_built(config, scenario)?;
    let plant = match scenario.plant {
        PlantKind::Nonlinear if physical => {
            let floor = chair_io::floor_from(preset, &config.floor);
            let profile = match &floor.roughness {
                Some(spec) if spec.gd_n0_m3 > 0.0 => FloorProfile::generate(
                    spec,
                    config.floor.profile_length_m,
                    chair.profile_seed(scenario.seed),
                ),
                _ => FloorProfile::flat(),
            };
            let payload = chair_io::payload_from(payload_kg, &config.user);
            let drivetrain = drive_on.then(|| chair_io::drivetrain_from(&config.drivetrain));
            let plant = chair_io::build_chair(params, &payload, drivetrain, floor, initial)
                .map_err(|e| component("plant", e))?
                .with_stand(chair.stand.then(upright_plant::StandParams::default))
                .map_err(|e| component("stand-up mechanism", e))?
                .with_substeps(config.plant.rk4_substeps)
                .with_force_limit(config.force_limit())
                .with_soc(config.drivetrain.initial_soc);
            let mut inputs = ChairInputs {
                profile,
                pushes: chair.pushes.clone(),
                lean: chair.lean.map(|l| (l, payload.mass)),
            };
            faults::add_loads(&mut inputs, &chair.faults, payload.mass)
                .map_err(|e| fault_error(&chair.faults, e))?;
            BoardPlant::Chair(Box::new((plant, inputs)))
        }
        PlantKind::Linear if physical => {
            return Err(SimError::Component {
                component: "scenario",
                message: "the chair as built (drivetrain, floor, user, pushes, lean) needs the \
                          nonlinear plant"
                    .into(),
            })
        }
        PlantKind::Nonlinear => BoardPlant::Nonlinear(
            NonlinearPlant::new(params, initial)
                .map_err(|e| component("plant", e))?
                .with_substeps(config.plant.rk4_substeps)
                .with_force_limit(config.force_limit()),
        ),
        PlantKind::Linear => BoardPlant::Linear(
            LinearPlant::new(params, initial)
                .map_err(|e| component("plant", e))?
                .with_force_limit(config.force_limit()),
        ),
    };
    if scenario.sensors == SensorKind::Chair && scenario.estimator == EstimatorKind::None {
        return Err(input_error(
            RunInput::Sensors,
            "the chair's sensors feed a tilt filter: choose an estimator",
        ));
    }
    // Without a filter the board reports the true state: a noise model would be silently
    // ignored.
    if scenario.sensors == SensorKind::Noisy && scenario.estimator == EstimatorKind::None {
        return Err(input_error(
            RunInput::Sensors,
            "noisy sensors feed a tilt filter: choose an estimator (with none the controller \
             is given the true state)",
        ));
    }
    // A kept series is in memory (9 columns of f64): refuse what would not fit rather than
    // abort. A run that keeps no series streams its metrics and has no such bound.
    const MAX_STEPS: f64 = 50e6;
    let kept_steps = match (options.keep_series, options.record_every) {
        (false, _) | (_, 0) => 0.0,
        (true, every) => duration / dt / every as f64,
    };
    if kept_steps > MAX_STEPS {
        return Err(input_error(
            RunInput::Duration,
            format!(
                "{duration:.3e} s is more than {MAX_STEPS:.0} control periods of {dt} s to keep as a series (at most {:.0} s); use a shorter run, or keep no series (a CSV or a plot needs one): the metrics alone stream",
                MAX_STEPS * dt * options.record_every.max(1) as f64
            ),
        ));
    }

    // The board: the plant and the sensors the firmware reads.
    let mut rng = ChaCha8Rng::seed_from_u64(scenario.seed);
    let sensors = match (scenario.estimator, scenario.sensors) {
        (EstimatorKind::None, _) => BoardSensors::Exact,
        (_, SensorKind::Ideal) => BoardSensors::Imu(ImuModel::ideal()),
        (_, SensorKind::Noisy) => BoardSensors::Imu(config.noisy_imu()),
        (_, SensorKind::Chair) => {
            let model = options
                .chair_sensors
                .unwrap_or_else(|| ChairSensors::as_built(config.drivetrain.gear_ratio));
            BoardSensors::Chair {
                state: ChairSensorState::draw(model, &mut rng),
                // The improved design's firmware reads both gyro outputs; the paper's only
                // the amplified one.
                dual_range_gyro: scenario.estimator == EstimatorKind::Upright,
            }
        }
    };
    SimBoard::new(
        plant,
        sensors,
        rng,
        dt,
        params.l1,
        params.g,
        config.drivetrain.initial_soc,
    )
    .with_faults(&chair.faults)
    .map_err(|e| fault_error(&chair.faults, e))
}

/// A refused fault as the run's input error, naming which of the list it was.
fn fault_error(list: &[FaultSpec], e: FaultError) -> SimError {
    let i = match &e {
        FaultError::NotFitted { fault, .. }
        | FaultError::Onset { fault, .. }
        | FaultError::Value { fault, .. }
        | FaultError::TakesNoValue(fault) => list.iter().position(|f| f.kind == *fault),
        _ => None,
    };
    input_error(RunInput::Fault(i.unwrap_or(0)), e.to_string())
}

/// The firmware's loop, in f64, as the simulator flies `board` for `scenario`: the
/// configured controller and filter, its supervisor ([`sim_supervisor`]: the force limit, or
/// the safety supervisor when `[supervisor] enabled`), and with the chair's
/// drivetrain the firmware's drive model. Its filter is started from the board's tilt at rest.
pub fn control_loop(
    config: &Config,
    scenario: &Scenario,
    board: &mut SimBoard,
) -> Result<SimLoop, SimError> {
    control_loop_with(config, scenario, board, |c| c)
}

/// The largest gyro reading the chair's loop accepts, rad/s: 99 % of the LPR510AL's `OUT`
/// rail (400 °/s). A reading at the rail says only "this fast or faster" — a latched-up or
/// shorted converter reads there whatever the chair does — so it is refused as out of range,
/// like a NaN, and the supervisor counts it as an invalid gyro. The chair itself never turns
/// this fast before it has fallen (7 rad/s would tip it 40° in 0.1 s).
pub const GYRO_RAIL_PLAUSIBLE_RAD_S: f64 =
    0.99 * crate::sensors::LPR510AL_OUT_RANGE_DEG_S * core::f64::consts::PI / 180.0;

/// The largest accelerometer tilt the loop accepts on a chair with its stand-up mechanism,
/// rad (45°). Its frame is held between the anti-tip wheels (−15°) and the raised casters
/// (+9.3°) by the stops themselves (docs/model.md §8.4); the accelerometer adds the chair's
/// own acceleration, up to about half a g in a hard catch (27°). Beyond 45° the reading is no
/// tilt this chair can have: an axis at its 1.5 g rail reads 56°, whatever the pitch. A chair
/// without the stops can lean to its fall angle, so it keeps the whole circle.
pub const STAND_TILT_PLAUSIBLE_RAD: f64 = core::f64::consts::FRAC_PI_4;

/// [`control_loop`] with the configured controller wrapped by `wrap` (the stand-up ride hands
/// it to the transition's [`upright_firmware::transition::Handover`]).
pub fn control_loop_with<C: upright_control::BalanceController<f64>>(
    config: &Config,
    scenario: &Scenario,
    board: &mut SimBoard,
    wrap: impl FnOnce(AnyController) -> C,
) -> Result<DesignLoop<f64, AnyEstimator, C, SimSupervisor>, SimError> {
    let dt = config.simulation.control_dt_s;
    let params = config.wheelchair_params()?;
    let controller = wrap(AnyController::build(
        config,
        scenario.controller,
        scenario.reducer,
    )?);
    let chair_sensors = board.has_chair_sensors();
    // The exact board is read every period; the others at the estimator's rate (the paper's
    // 100 Hz).
    let filter_every = if scenario.estimator == EstimatorKind::None {
        1
    } else {
        ((config.estimator.dt_s / dt).round() as u32).max(1)
    };
    let loop_config = DesignLoopConfig {
        base: LoopConfig {
            control_dt_s: dt,
            kalman_every: filter_every,
            max_rate_rad_s: if chair_sensors {
                GYRO_RAIL_PLAUSIBLE_RAD_S
            } else {
                upright_estimation::MAX_PLAUSIBLE_RATE
            },
            max_tilt_rad: if chair_sensors && board.has_stand() {
                STAND_TILT_PLAUSIBLE_RAD
            } else {
                upright_estimation::PI
            },
            metres_per_count: board.metres_per_count(),
            // Bounds for a simulator, not a chip: no reading of a model is implausible, and
            // the chair's own speeds (pushes, falls) stay far below this.
            max_speed_m_s: MAX_SIMULATED_SPEED_M_S,
            // Only the linear duty uses it, which no simulated plant takes (the paper's plant
            // takes the force itself; the chair as built the drive model's duty).
            force_at_full_duty_n: config.force_limit().unwrap_or(1000.0),
        },
        wheel_radius_m: params.l1,
        // The improved design trusts the wheel speed only as fast as the grip lets a rolling
        // chair change it (1 g; measured on tile with no user through the chair's sensors: it
        // recovered from 16° before, from 30° with it, as on true states).
        speed_change_limit_m_s2: (chair_sensors && scenario.estimator == EstimatorKind::Upright)
            .then_some(params.g),
        encoder_mount: board.encoder_mount(),
    };
    let filter_dt = dt * f64::from(filter_every);
    let filter = estimator::build(config, scenario.estimator, filter_dt, 0.0)
        .map_err(|e| component("estimator", e))?;
    let supervisor = sim_supervisor(config, board)?;
    let mut fw = DesignLoop::new(&loop_config, filter, controller, supervisor)
        .map_err(|e| component("control loop", e))?;
    if board.drives_by_duty() {
        let drive = chair_io::drive_params(&config.drivetrain, params.l1);
        fw = fw.with_drive(DriveModel::new(&drive).map_err(|e| component("drive model", e))?);
    }
    // The filter starts from the tilt the board measures at rest, as firmware would.
    let first = board.startup_tilt();
    let _started = fw.start_from(first as f32 as f64);

    Ok(fw)
}

/// [`run_chair`] with recording options and the chair's sensor model ([`RunOptions`]).
pub fn run_chair_with(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
    options: &RunOptions,
) -> Result<ChairRun, SimError> {
    run_chair_observed(config, scenario, chair, options, None)
}

/// [`run_chair_with`], handing `observe` what the board read and the loop sent in every
/// control period, recorded or not ([`PeriodReadings`]: the raw readings a chip would log,
/// for [`crate::readings`]). The run is the same to the bit with or without an observer: the
/// loop reads the same board in the same order, it only keeps the readings.
pub fn run_chair_observed(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
    options: &RunOptions,
    mut observe: Option<&mut dyn FnMut(&PeriodReadings)>,
) -> Result<ChairRun, SimError> {
    let mut board = chair_board(config, scenario, chair, options)?;
    let mut fw = control_loop(config, scenario, &mut board)?;
    let dt = config.simulation.control_dt_s;
    let duration = scenario.duration_s.unwrap_or(config.simulation.duration_s);
    let steps = (duration / dt).round() as usize;
    let fall = config.simulation.fall_angle_deg.to_radians();
    let record_every = options.record_every;
    let mut series = match steps.checked_div(record_every) {
        Some(n) if options.keep_series => TimeSeries::with_capacity(n + 1),
        _ => TimeSeries::new(),
    };
    let mut spec = MetricSpec::for_initial_angle(scenario.theta0_rad);
    spec.fall_angle_rad = fall;
    let mut measured = MetricsAccumulator::new(&spec);
    let mut time_to_fall = None;
    let mut simulated = 0.0;
    let mut faults = 0;
    for k in 0..=steps {
        let s = board.state();
        let t = k as f64 * dt;
        // A state that is no longer a number is the integrator failing on inputs beyond the
        // model (an absurd push or lean), never a run to report as if it were valid.
        if !(s.theta.is_finite()
            && s.theta_dot.is_finite()
            && s.z.is_finite()
            && s.z_dot.is_finite())
        {
            return Err(SimError::Component {
                component: "plant",
                message: format!(
                    "the state stopped being finite at t = {t:.3} s: an input (push, lean, payload, floor) beyond what the model can integrate"
                ),
            });
        }
        let tick = fw.tick_on(&mut board);
        let (out, readings) = (tick.step, tick.readings);
        if out.fault.is_some() {
            faults += 1;
        }
        let applied = board.advance(out.force);
        if let Some(observe) = observe.as_mut() {
            observe(&PeriodReadings {
                t_s: t,
                state: s,
                readings,
                duty: out.duty,
                force_n: applied,
                theta_hat_rad: out.theta_hat,
                motor_current_a: board
                    .plant()
                    .chair()
                    .and_then(|c| c.drivetrain().map(|_| c.output().drive.motor_current)),
                supervisor: out.supervisor,
            });
        }
        simulated = t;
        if s.theta.abs() > fall && time_to_fall.is_none() {
            time_to_fall = Some(t);
        }
        if record_every == 0 || k % record_every != 0 {
            if scenario.stop_at_fall && s.theta.abs() > fall {
                break;
            }
            continue;
        }
        let sample = Sample {
            t_s: t,
            theta_rad: s.theta,
            theta_dot_rad_s: s.theta_dot,
            z_m: s.z,
            z_dot_m_s: s.z_dot,
            u_n: applied,
            theta_hat_rad: out.theta_hat,
            u_theta_n: out.u_theta,
            u_z_n: out.u_z,
        };
        measured.push(&sample);
        if options.keep_series {
            series.push(sample);
        }
        if scenario.stop_at_fall && s.theta.abs() > fall {
            break;
        }
    }
    let metrics = measured.finish(None);
    Ok(ChairRun {
        result: RunResult {
            series,
            metrics,
            faults,
        },
        time_to_fall_s: time_to_fall,
        simulated_s: simulated,
    })
}
