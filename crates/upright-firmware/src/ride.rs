//! The whole ride on one board: the stand-up transition beside the balance loop.
//!
//! [`RideLoop`] is [`DesignLoop`] with its controller wrapped in a
//! [`Handover`] and the [`Transition`] state machine run before
//! it each period: the machine reads the stand-up mechanism's sensors ([`StandBoard`]) and the
//! loop's own pitch estimate, sets the balance controller's reference pitch and authority, and
//! drives the platform and the casters; then the balance loop's period runs as always
//! (sensors, filter, controller, supervisor, duty). One control period for the simulator, the
//! host rig and the chip alike.

use crate::transition::{
    CasterCommand, Handover, RideCommand, RideInputs, RideRequest, Transition, TransitionConfig,
};
use crate::{Board, DesignLoop, Readings, StepOutput, Supervisor, Tick};
use upright_control::BalanceController;
use upright_estimation::TiltEstimator;
use upright_num::Real;

/// The stand-up mechanism's hardware: the platform's position sensor and motor, the caster
/// actuators with their end switches and the caster load switch. Reads that fail are `None`.
pub trait StandBoard {
    /// The platform's position sensor, m along the frame (forward positive).
    fn platform_position(&mut self) -> Option<f32>;
    /// Drives the platform motor at `duty` (−1 to 1; forward positive).
    fn set_platform_duty(&mut self, duty: f32);
    /// The caster load switch: closed (`true`) when the casters carry load.
    fn caster_loaded(&mut self) -> Option<bool>;
    /// The caster actuators' end switches: (lowered, raised).
    fn caster_ends(&mut self) -> (bool, bool);
    /// Drives the caster actuators.
    fn set_casters(&mut self, command: CasterCommand);
}

/// What the stand-up mechanism's sensors read in one period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StandReadings {
    /// The platform's position, m (`None`: the read failed).
    pub platform_m: Option<f32>,
    /// The caster load switch (`None`: the read failed).
    pub caster_loaded: Option<bool>,
    /// The caster actuators' end switches: (lowered, raised).
    pub caster_ends: (bool, bool),
}

impl StandReadings {
    /// Reads the mechanism's sensors.
    pub fn read_from<B: StandBoard>(board: &mut B) -> Self {
        Self {
            platform_m: board.platform_position(),
            caster_loaded: board.caster_loaded(),
            caster_ends: board.caster_ends(),
        }
    }
}

/// One ride period's commands: the transition's and the balance step's (whose duty is the
/// one to send).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideStep<T> {
    /// What the transition commanded.
    pub ride: RideCommand<T>,
    /// The balance loop's step.
    pub step: StepOutput<T>,
}

/// One ride period: the transition's command and the balance loop's tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideTick<T> {
    /// What the transition commanded.
    pub ride: RideCommand<T>,
    /// The balance loop's period.
    pub tick: Tick<T>,
}

/// The balance loop with the stand-up transition (module docs).
pub struct RideLoop<T, F, C, S> {
    balance: DesignLoop<T, F, Handover<T, C>, S>,
    transition: Transition<T>,
    last_rate: Option<T>,
    land_request: bool,
    stop_request: bool,
}

impl<T: Real, F: TiltEstimator<T>, C: BalanceController<T>, S: Supervisor<T>> RideLoop<T, F, C, S> {
    /// The ride from a balance loop whose controller is wrapped in a [`Handover`], and the
    /// transition's settings, starting on four wheels.
    pub fn new(
        balance: DesignLoop<T, F, Handover<T, C>, S>,
        config: TransitionConfig<T>,
        dt: T,
    ) -> Self {
        Self {
            balance,
            transition: Transition::new(config, dt),
            last_rate: None,
            land_request: false,
            stop_request: false,
        }
    }

    /// The balance loop.
    pub fn balance(&self) -> &DesignLoop<T, F, Handover<T, C>, S> {
        &self.balance
    }

    /// The transition.
    pub fn transition(&self) -> &Transition<T> {
        &self.transition
    }

    /// Whether the supervisor has asked for a landing, or for no driving, as of the last
    /// period.
    pub fn supervisor_requests(&self) -> (bool, bool) {
        (self.land_request, self.stop_request)
    }

    /// Whether this period's step runs the tilt filter (read the accelerometer for it).
    pub fn filter_due(&self) -> bool {
        self.balance.filter_due()
    }

    /// One control period from what was read: the balance loop's `readings`, the stand-up
    /// mechanism's `stand`, and the user's `request`. Never panics, never allocates. The
    /// returned step's duty is the one to send (the fail-forward's, while it pushes); the ride
    /// command's platform duty and caster command go to the mechanism. [`tick_on`] is this on
    /// a board; a processor-in-the-loop image calls it on the records it is sent.
    ///
    /// [`tick_on`]: RideLoop::tick_on
    pub fn step(
        &mut self,
        readings: &Readings,
        stand: &StandReadings,
        request: RideRequest,
    ) -> RideStep<T> {
        let inputs = RideInputs {
            pitch_rad: Some(self.balance.angle()),
            pitch_rate_rad_s: self.last_rate,
            platform_m: stand.platform_m.map(T::from_f32),
            caster_loaded: stand.caster_loaded,
            caster_ends: stand.caster_ends,
            land_request: self.land_request,
            stop_request: self.stop_request,
        };
        let ride = self.transition.step(&inputs, request);
        let controller = self.balance.controller_mut();
        controller.set(ride.reference_pitch_rad, ride.authority);
        controller.set_hold_scale(ride.hold_scale);
        controller.set_hold_limit(ride.hold_limit_n);
        let mut step = self.balance.step(readings);
        if let (Some(force), crate::Mode::Stop(_)) = (ride.fail_forward_n, step.supervisor) {
            // Failing forward (the transition's docs): the stopped step's duty 0 gives way to
            // the fail-forward's for this period.
            let bus = readings.bus_voltage.map(|r| T::from_f32(r.value));
            step.duty = match step.supervisor {
                // The encoder is what failed, so its last speed is stale; the motor turns with
                // the frame's pitch over a wheel that has barely begun to roll: the wheel's rate
                // relative to the chair is about minus the pitch rate.
                crate::Mode::Stop(crate::Reason::Encoder(_)) if step.fault.is_none() => self
                    .balance
                    .duty_for_at(force, -step.measurement.theta_dot, bus),
                _ => self.balance.duty_for(force, bus),
            };
            step.force = force;
        }
        // What the supervisor asks for reaches the transition next period: a landing, or (on
        // four wheels, where a stop is safe) no stand-up.
        let mode = step.supervisor;
        self.land_request = mode.requests_landing();
        self.stop_request = matches!(mode, crate::Mode::Stop(_));
        // The rate the controller was given (the gyro less the filter's bias), if it was.
        self.last_rate = step.fault.is_none().then_some(step.measurement.theta_dot);
        RideStep { ride, step }
    }

    /// One control period on `board`, with the user's `request`: [`step`](RideLoop::step) on
    /// what the board reads (the stand-up mechanism's sensors, then the balance loop's), its
    /// commands sent to the mechanism and the motor.
    pub fn tick_on<B: Board + StandBoard>(
        &mut self,
        board: &mut B,
        request: RideRequest,
    ) -> RideTick<T> {
        let stand = StandReadings::read_from(board);
        let (readings, read_errors) = Readings::read_from(board, self.balance.filter_due());
        let RideStep { ride, step } = self.step(&readings, &stand, request);
        board.set_platform_duty(ride.platform_duty.to_f32());
        board.set_casters(ride.caster);
        let tick = Tick::drive(readings, step, read_errors, board);
        RideTick { ride, tick }
    }
}
