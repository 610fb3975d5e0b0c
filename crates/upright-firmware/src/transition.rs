//! Standing up and sitting down: the state machine beside the balance loop.
//!
//! The chair starts on four wheels with its battery/motor platform forward and its casters
//! lowered. Standing up it slides the platform backwards until the casters unload (the centre
//! of gravity is over the rear axle), lets the balance controller take the chair off its
//! casters while the platform slides forward again, raises the casters and balances. Sitting
//! down: casters lowered, the platform slides back while the chair leans forward, balanced,
//! to 1° short of its casters; the balance controller leans it past balance, lets go, and the
//! chair tips the last degree onto its casters with its centre of gravity ahead of the axle;
//! then the platform goes forward (docs/model.md §9).
//!
//! ```text
//! FourWheel ─stand─▶ ShiftingBack ─casters unload─▶ LiftOff ─platform home, casters up─▶ Balancing
//!     ▲                  │ (travel end: refused)                                              │
//!     └──── touched, platform forward ◀── Landing ◀──────────── sit, or the supervisor ──────┘
//! ```
//!
//! It reads only what the chair's sensors give: the tilt filter's pitch and rate, the platform's
//! position sensor, the caster load switch and the caster actuators' end switches. It commands
//! the platform's position loop, the caster actuators and, through [`Handover`], the balance
//! controller: a reference pitch (the frame pitch that puts the centre of gravity over the
//! axle at the platform's measured position) and an authority that ramps between a wheel hold
//! (0) and the balance controller (1), so the commanded force never steps.
//!
//! The reference pitch needs the chair's mass distribution, which depends on the user: the
//! platform position at which the casters unload measures it (one equation for the one unknown
//! of a seated user at the seat's standard position, [`BalanceModel::identify`]).
//!
//! # Failing forward
//!
//! When the supervisor stops the drive while the chair is on two wheels (lift-off, balancing,
//! landing), nothing balances it any more and it falls whichever way it leans: during the
//! lift-off, whose reference turns back as the platform goes forward, it leans back, onto the
//! anti-tip wheels. The transition makes the fall go forward, onto the casters. It enters
//! [`Phase::Landing`], lowers the casters and holds the platform (its screw is self-locking;
//! moving it would push on the frame). It also asks the ride loop for a wheel doublet in
//! place of the stopped step's duty 0 ([`RideCommand::fail_forward_n`]):
//! `fail_forward_force_n` backwards for `fail_forward_s`, which turns the frame forward, then
//! as hard forwards. The pull ends early once the measured pitch rate is back to what it was,
//! and the doublet ends on the casters. The doublet leaves the wheels about as fast as it
//! found them, with the frame turned forward by about |K2| F T². Then duty 0: the windings
//! brake the wheels and slow the fall. A single backward push would leave the chair rolling
//! back, and braked wheels rolling back drag the frame back with them. The doublet is open
//! loop and needs no sensor, so it serves whatever the stop's reason; with the motors gone it
//! does nothing, and the chair falls as it leans. The chair is down when the load switch closes
//! (or it rests at the casters' pitch), and the transition is on four wheels again.
//!
//! `no_std`, allocation-free and panic-free like the rest of the crate.

use upright_control::{BalanceController, ControlOutput, Measurement};
use upright_num::Real;

/// Where the ride is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// On four wheels: the wheels held, the platform forward, the casters down.
    FourWheel,
    /// The platform slides back until the casters unload.
    ShiftingBack,
    /// The balance controller takes the chair off its casters while the platform slides
    /// forward to its balancing position; the casters rise once clear.
    LiftOff,
    /// Balancing on the rear wheels.
    Balancing,
    /// Casters down, the platform back while the chair leans forward onto them.
    Landing,
}

impl Phase {
    /// The phase's name, for logs and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Phase::FourWheel => "four_wheel",
            Phase::ShiftingBack => "shifting_back",
            Phase::LiftOff => "lift_off",
            Phase::Balancing => "balancing",
            Phase::Landing => "landing",
        }
    }
}

/// Why a stand-up was refused or abandoned (the chair stays on, or returns to, four wheels).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The casters are not loaded, or the chair is not at its four-wheel pitch: it is not
    /// standing on its four wheels on a level floor.
    NotOnFourWheels,
    /// The chair is moving (pitch rate or wheel speed above the still thresholds).
    NotStill,
    /// A sensor the transition needs is missing or its reading invalid.
    SensorFault,
    /// The supervisor does not allow driving.
    SupervisorBlocks,
    /// The platform reached its rear end stop with the casters still loaded: the centre of
    /// gravity cannot be brought over the axle (a user too heavy or too far forward).
    BalancePointOutOfReach,
    /// The identified balancing position lies beyond the platform's travel.
    BalancingPositionOutOfReach,
    /// The platform did not follow its target (a stuck platform motor).
    PlatformStalled,
    /// The user identified at the casters' unloading is heavier than the balance controller
    /// is rated for ([`TransitionConfig::max_user_kg`]): the chair stays on four wheels.
    PayloadAboveRating,
    /// The balance controller is not rated for the ride at all (a negative or NaN
    /// [`TransitionConfig::max_user_kg`]): refused before anything moves.
    ControllerNotRated,
    /// The caster actuators did not reach their end switch in time.
    CastersStalled,
}

impl Refusal {
    /// The reason's name, for logs and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Refusal::NotOnFourWheels => "not_on_four_wheels",
            Refusal::NotStill => "not_still",
            Refusal::SensorFault => "sensor_fault",
            Refusal::SupervisorBlocks => "supervisor_blocks",
            Refusal::BalancePointOutOfReach => "balance_point_out_of_reach",
            Refusal::BalancingPositionOutOfReach => "balancing_position_out_of_reach",
            Refusal::PlatformStalled => "platform_stalled",
            Refusal::PayloadAboveRating => "payload_above_rating",
            Refusal::ControllerNotRated => "controller_not_rated",
            Refusal::CastersStalled => "casters_stalled",
        }
    }
}

/// What the user (or a host) asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RideRequest {
    /// Stay in the present phase.
    #[default]
    None,
    /// Stand up (from four wheels).
    StandUp,
    /// Sit down (from balancing).
    SitDown,
}

/// The caster actuators' command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CasterCommand {
    /// Drive towards the lowered end switch.
    Lower,
    /// Drive towards the raised end switch.
    Raise,
    /// Stop.
    Hold,
}

/// The chair's mass distribution as the transition needs it: the frame pitch that puts the
/// centre of gravity over the axle, as a function of the platform's position (docs/model.md
/// §8). With the upper body's first moments about the axle `A` (vertical, along the frame's
/// up axis) and `B(s) = B0 + m_p s` (along the frame's forward axis), the centre of gravity is
/// over the axle at the frame pitch `θ_bal(s) = −atan(B(s) / A)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BalanceModel<T> {
    /// Platform mass, kg.
    pub platform_kg: T,
    /// `A` of the chair without a user, kg m.
    pub empty_vertical_moment_kg_m: T,
    /// `B0` (the forward moment with the platform at `s = 0`) of the chair without a user,
    /// kg m.
    pub empty_forward_moment_kg_m: T,
    /// A seated user's centre of gravity in frame coordinates (forward, up), m: the seat's
    /// standard position (ISO 7176-11's test dummy).
    pub user_cog_m: (T, T),
    /// The moment the casters still carry when their load switch opens, over `g`: the
    /// switch's threshold force times the casters' lever about the axle, divided by `g`
    /// (kg m). The centre of gravity is that far short of the axle then.
    pub switch_moment_kg_m: T,
}

/// The model with a user of a given mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdentifiedBalance<T> {
    /// The user's mass as identified, kg (slightly negative on an empty seat when the
    /// sensors' error says so).
    pub user_kg: T,
    vertical: T,
    forward0: T,
    platform_kg: T,
}

impl<T: Real> BalanceModel<T> {
    /// The model with a user of `user_kg`.
    pub fn with_user(&self, user_kg: T) -> IdentifiedBalance<T> {
        IdentifiedBalance {
            user_kg,
            vertical: self.empty_vertical_moment_kg_m + user_kg * self.user_cog_m.1,
            forward0: self.empty_forward_moment_kg_m + user_kg * self.user_cog_m.0,
            platform_kg: self.platform_kg,
        }
    }

    /// The user's mass from where the load switch opened: the platform at `platform_m`, the
    /// frame at `pitch_rad`. Gravity's moment about the axle, `g (B(s) cos θ + A sin θ)`, then
    /// equals the switch's (`g M_sw`, [`BalanceModel::switch_moment_kg_m`]); both moments are
    /// linear in the user's mass `m`:
    /// `m = (M_sw − (B0 + m_p s) cos θ − A0 sin θ) / (x_u cos θ + y_u sin θ)`. `None` when the
    /// geometry gives no positive finite mass.
    pub fn identify(&self, platform_m: T, pitch_rad: T) -> Option<IdentifiedBalance<T>> {
        let (sn, cs) = pitch_rad.sin_cos();
        let num = (self.empty_forward_moment_kg_m + self.platform_kg * platform_m) * cs
            + self.empty_vertical_moment_kg_m * sn
            - self.switch_moment_kg_m;
        let den = self.user_cog_m.0 * cs + self.user_cog_m.1 * sn;
        if den == T::ZERO {
            return None;
        }
        let m = -num / den;
        // The mass is not clamped: on an empty seat the sensors' error can make it slightly
        // negative, and what the balance pitch needs is the moment the unloading measured,
        // which a clamped mass would no longer match (the reference would step at lift-off).
        // Only a geometry with no upright balance (a non-positive vertical moment) is refused.
        let model = self.with_user(m);
        (m.is_finite() && model.vertical > T::ZERO).then_some(model)
    }
}

impl<T: Real> IdentifiedBalance<T> {
    /// The frame pitch that puts the centre of gravity over the axle with the platform at
    /// `platform_m`, rad.
    pub fn balance_pitch(&self, platform_m: T) -> T {
        let b = self.forward0 + self.platform_kg * platform_m;
        -b.atan2(self.vertical)
    }

    /// The platform position that puts the centre of gravity over the axle at frame pitch
    /// `pitch_rad`, m.
    pub fn platform_for_pitch(&self, pitch_rad: T) -> T {
        let (sn, cs) = pitch_rad.sin_cos();
        (-(self.vertical * sn / cs) - self.forward0) / self.platform_kg
    }
}

/// The transition's settings (docs/model.md §9 gives the reasoning of the defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransitionConfig<T> {
    /// The platform's travel, m (rear end, front end), as its position sensor reads it.
    pub platform_travel_m: (T, T),
    /// The platform's position on four wheels (seated), m.
    pub seated_platform_m: T,
    /// The platform's speed while shifting, m/s.
    pub platform_speed_m_s: T,
    /// The platform's acceleration, m/s².
    pub platform_accel_m_s2: T,
    /// The platform's acceleration on a chair that has just landed, m/s².
    pub landed_platform_accel_m_s2: T,
    /// The wheel hold's largest force on a chair that has just landed, N.
    pub landed_hold_limit_n: T,
    /// The platform's speed at full duty with no load, m/s (the position loop's feedforward).
    pub platform_no_load_speed_m_s: T,
    /// The platform position loop's gain, duty per metre of error.
    pub platform_gain_per_m: T,
    /// How far behind its target the platform may lag before it counts as stalled, m.
    pub platform_lag_limit_m: T,
    /// The frame pitch on four wheels (casters lowered, on a level floor), rad.
    pub four_wheel_pitch_rad: T,
    /// How far the pitch may be from the four-wheel pitch to start, rad.
    pub four_wheel_tolerance_rad: T,
    /// The pitch beyond which the chair is clear of its casters, measured from the
    /// four-wheel pitch, rad (raise the casters only then).
    pub caster_clearance_rad: T,
    /// The pitch rate below which the chair counts as still, rad/s.
    pub still_rate_rad_s: T,
    /// The time over which the balance controller's authority ramps from 0 to 1 (and back), s.
    pub handover_s: T,
    /// The pitch rate at which the reference leans the chair onto its casters, rad/s.
    pub landing_rate_rad_s: T,
    /// How far beyond the four-wheel pitch the landing reference aims, rad: the chair must
    /// reach its casters even with a small error in the balance model.
    pub landing_overshoot_rad: T,
    /// How far short of the four-wheel pitch the balance pitch is where the platform stops for
    /// a landing, rad: on its casters the centre of gravity is then `A sin(margin)` ahead of
    /// the axle (a margin in proportion to the chair's moment), and the controller leans that
    /// much past balance to get there.
    pub landing_margin_rad: T,
    /// How far past the balance point the landing lean must be before the balance controller
    /// lets the chair tip onto its casters, rad.
    pub tip_release_rad: T,
    /// How close to the four-wheel pitch a still frame counts as resting on its casters, rad.
    pub rest_tolerance_rad: T,
    /// How long it must rest there to count as landed, s.
    pub rest_time_s: T,
    /// How long a caster actuator may take to reach its end switch, s.
    pub caster_timeout_s: T,
    /// How long the load switch must read the same before the transition acts on it, s.
    pub switch_debounce_s: T,
    /// How fast the balance controller lets go of a chair that has landed on its casters, s.
    pub touchdown_release_s: T,
    /// How far forward the platform must go after a landing before the wheel hold is at full
    /// strength, m (each metre adds `m_p g / lever` of caster load).
    pub hand_back_travel_m: T,
    /// The wheel hold's stiffness and damping on four wheels, N/m and N s/m.
    pub hold_gains: (T, T),
    /// The chair's balance model without a user.
    pub balance: BalanceModel<T>,
    /// The heaviest user the balance controller is rated to carry, kg, as identified (so
    /// including the identification's error): a heavier one is refused before lift-off.
    pub max_user_kg: T,
    /// The fail-forward's wheel force, N (a magnitude; applied backwards, which pitches the
    /// frame forward): when the supervisor stops the drive while the chair is on two wheels
    /// (module docs, "Failing forward").
    pub fail_forward_force_n: T,
    /// How long the fail-forward's force is applied backwards, s; then as long forwards (the
    /// wheels end the doublet about as fast as they began it, the frame pitched forward), and
    /// then the duty is 0: the windings brake the wheels, which slows the fall.
    pub fail_forward_s: T,
}

/// What the transition reads in one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideInputs<T> {
    /// The tilt filter's pitch, rad (`None`: no valid estimate).
    pub pitch_rad: Option<T>,
    /// The gyro's pitch rate, rad/s.
    pub pitch_rate_rad_s: Option<T>,
    /// The platform's position sensor, m.
    pub platform_m: Option<T>,
    /// The caster load switch (closed: loaded).
    pub caster_loaded: Option<bool>,
    /// The casters' end switches: (lowered, raised).
    pub caster_ends: (bool, bool),
    /// The supervisor asks for a landing.
    pub land_request: bool,
    /// The supervisor does not allow driving.
    pub stop_request: bool,
}

/// What the transition commands in one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideCommand<T> {
    /// The phase after this period.
    pub phase: Phase,
    /// The platform's position target, m.
    pub platform_target_m: T,
    /// The platform motor's duty, −1 to 1.
    pub platform_duty: T,
    /// The caster actuators.
    pub caster: CasterCommand,
    /// The balance controller's reference pitch, rad.
    pub reference_pitch_rad: T,
    /// The balance controller's authority, 0 (wheel hold) to 1.
    pub authority: T,
    /// The wheel hold's strength, 0 (the wheels roll free) to 1.
    pub hold_scale: T,
    /// The largest force the wheel hold may apply, N.
    pub hold_limit_n: T,
    /// Set in the period a stand-up is refused or abandoned.
    pub refused: Option<Refusal>,
    /// During the fail-forward's push, the wheel force the ride loop sends in place of the
    /// stopped step's duty 0 (open loop, N; negative: backwards); `None` otherwise.
    pub fail_forward_n: Option<T>,
}

/// The state machine (module docs).
#[derive(Clone, Copy, Debug)]
pub struct Transition<T> {
    config: TransitionConfig<T>,
    dt: T,
    phase: Phase,
    target: T,
    target_speed: T,
    authority: T,
    /// The landing touched down and the balance controller is letting go.
    touched_down: bool,
    /// The landing's last degree: the chair tips onto its casters with the wheels free.
    tipping: bool,
    /// How long the frame has rested at the casters' pitch, s.
    resting_for: T,
    /// The platform position and pitch when the load switch last opened.
    opened_at: (Option<T>, Option<T>),
    /// Where the platform was when the chair last landed (until the casters are loaded).
    landed_at: Option<T>,
    /// The load switch's debounce: how long it has read closed (> 0) or open (< 0), s.
    loaded_for: T,
    reference: T,
    model: Option<IdentifiedBalance<T>>,
    /// Where the identified model puts the platform to balance upright, and to land (both
    /// within the travel), m: worked out once, at the identification (each is a tangent, a
    /// library call of hundreds of instructions on a chip whose FPU is single precision).
    home_m: T,
    landing_m: T,
    /// Time in the present phase, s.
    in_phase: T,
    /// The landing reference's progress, rad.
    landing_reference: T,
    /// How long the casters have been driven without reaching the end switch they were
    /// driven to, s.
    caster_drive_s: T,
    refused: Option<Refusal>,
    last_refusal: Option<Refusal>,
    /// Failing forward (module docs): the supervisor stopped the drive on two wheels.
    failing: bool,
    /// Time since the fail-forward began, s.
    failing_for: T,
    /// The pitch rate when it began, if known, rad/s.
    failing_rate: Option<T>,
    /// The doublet is over (its time is up, its pull has undone the push's rate, or the
    /// casters are down): the windings brake.
    doublet_done: bool,
}

impl<T: Real> Transition<T> {
    /// On four wheels, with the platform at its seated position.
    pub fn new(config: TransitionConfig<T>, dt: T) -> Self {
        Self {
            config,
            dt,
            phase: Phase::FourWheel,
            target: config.seated_platform_m,
            target_speed: T::ZERO,
            authority: T::ZERO,
            touched_down: false,
            tipping: false,
            resting_for: T::ZERO,
            opened_at: (None, None),
            landed_at: None,
            loaded_for: T::ZERO,
            reference: config.four_wheel_pitch_rad,
            model: None,
            home_m: T::ZERO,
            landing_m: T::ZERO,
            in_phase: T::ZERO,
            landing_reference: T::ZERO,
            caster_drive_s: T::ZERO,
            refused: None,
            last_refusal: None,
            failing: false,
            failing_for: T::ZERO,
            failing_rate: None,
            doublet_done: false,
        }
    }

    /// Whether the chair is failing forward onto its casters (module docs): the supervisor
    /// stopped the drive while it was on two wheels, and it is not yet down.
    pub fn failing_forward(&self) -> bool {
        self.failing
    }

    /// Where the ride is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The balance model identified at the last lift-off.
    pub fn identified(&self) -> Option<IdentifiedBalance<T>> {
        self.model
    }

    /// Why the last stand-up was refused or abandoned, if it was.
    pub fn last_refusal(&self) -> Option<Refusal> {
        self.last_refusal
    }

    fn enter(&mut self, phase: Phase) {
        self.phase = phase;
        self.in_phase = T::ZERO;
        self.caster_drive_s = T::ZERO;
    }

    fn refuse(&mut self, why: Refusal) {
        self.refused = Some(why);
        self.last_refusal = Some(why);
        self.enter(Phase::FourWheel);
    }

    /// One control period.
    pub fn step(&mut self, inputs: &RideInputs<T>, request: RideRequest) -> RideCommand<T> {
        let c = self.config;
        self.refused = None;
        self.in_phase += self.dt;
        let (rear, front) = c.platform_travel_m;
        let authority_step = if c.handover_s > T::ZERO {
            self.dt / c.handover_s
        } else {
            T::ONE
        };
        // How long the load switch has read the same (positive: closed, negative: open), s.
        self.loaded_for = match (inputs.caster_loaded, self.loaded_for >= T::ZERO) {
            (Some(true), true) => self.loaded_for + self.dt,
            (Some(true), false) => self.dt,
            (Some(false), false) => self.loaded_for - self.dt,
            (Some(false), true) => -self.dt,
            (None, _) => T::ZERO,
        };
        let platform = inputs.platform_m.filter(|p| p.is_finite());
        let pitch = inputs.pitch_rad.filter(|p| p.is_finite());
        let rate = inputs.pitch_rate_rad_s.filter(|p| p.is_finite());
        let mut caster = CasterCommand::Hold;

        let two_wheels = matches!(
            self.phase,
            Phase::LiftOff | Phase::Balancing | Phase::Landing
        );
        if inputs.stop_request && two_wheels && !self.failing {
            // The drive is stopped on two wheels: nothing balances the chair any more. Make
            // the fall go forward, onto the casters, and not back onto the anti-tip wheels.
            self.failing = true;
            self.failing_for = T::ZERO;
            self.failing_rate = rate;
            self.doublet_done = false;

            self.authority = T::ZERO;
            self.tipping = false;
            self.target_speed = T::ZERO;
            if let Some(s) = platform {
                self.target = s;
            }
            self.enter(Phase::Landing);
        }
        if self.failing {
            self.failing_for += self.dt;
            // The pull ends early once the rate, where it is measured, is back to what it was
            // (or to still, if the chair was turning back): it must not turn the frame back
            // (the drive's force at an unknown wheel speed can be larger than asked, with the
            // encoder lost). On the casters, pushing on is pointless.
            let pulled_back = self.failing_for > c.fail_forward_s
                && matches!((rate, self.failing_rate), (Some(r), r0) if r <= r0.unwrap_or(T::ZERO).max(T::ZERO));
            if pulled_back
                || inputs.caster_loaded == Some(true)
                || self.failing_for > c.fail_forward_s + c.fail_forward_s
            {
                self.doublet_done = true;
            }

            // The platform holds where it is (its screw is self-locking: moving it now would
            // push on the frame), the casters come down, the pitch is what it is.
            self.target_speed = T::ZERO;
            if let Some(p) = pitch {
                self.reference = p;
            }
            if self.on_casters(inputs, pitch, rate) {
                self.failing = false;
                self.touched_down = true;
                self.enter(Phase::FourWheel);
            }
            return self.finish(inputs, CasterCommand::Lower, platform);
        }

        match self.phase {
            Phase::FourWheel => {
                let authority_step = if self.touched_down {
                    self.dt / c.touchdown_release_s.max(self.dt)
                } else {
                    authority_step
                };
                if self.authority <= T::ZERO
                    && platform.is_none_or(|s| s >= c.seated_platform_m - c.platform_lag_limit_m)
                {
                    self.touched_down = false;
                    self.landed_at = None;
                }
                if self.authority > T::ZERO && self.loaded_for <= -c.switch_debounce_s {
                    // Rocked back off the casters while the balance controller was letting go:
                    // it takes the chair again and the landing goes on.
                    self.enter(Phase::Landing);
                    return self.finish(inputs, CasterCommand::Lower, platform);
                }
                self.authority = (self.authority - authority_step).max(T::ZERO);
                self.move_target(c.seated_platform_m, c.platform_speed_m_s);
                caster = CasterCommand::Lower;
                if request == RideRequest::StandUp {
                    if let Some(why) = self.may_stand(inputs, pitch, rate, platform) {
                        self.refuse(why);
                    } else {
                        self.model = None;
                        self.landed_at = None;
                        self.enter(Phase::ShiftingBack);
                    }
                }
            }
            Phase::ShiftingBack => {
                caster = CasterCommand::Lower;
                self.move_target(rear, c.platform_speed_m_s);
                let unloaded = self.loaded_for <= -c.switch_debounce_s;
                // Where the platform and the pitch were when the switch first opened: the
                // debounce lets the platform move on a little.
                if self.loaded_for < T::ZERO && self.loaded_for >= -self.dt {
                    self.opened_at = (platform, pitch);
                }
                match (platform, pitch, inputs.caster_loaded) {
                    (Some(s_now), Some(p_now), Some(false)) if unloaded => {
                        let s = self.opened_at.0.unwrap_or(s_now);
                        let p = self.opened_at.1.unwrap_or(p_now);
                        // The casters unloaded: the centre of gravity is over the axle.
                        match c.balance.identify(s, p) {
                            Some(model) if model.user_kg > c.max_user_kg => {
                                self.refuse(Refusal::PayloadAboveRating);
                            }
                            Some(model) => {
                                self.model = Some(model);
                                self.home_m =
                                    model.platform_for_pitch(T::ZERO).clamp_to(rear, front);
                                self.landing_m = model
                                    .platform_for_pitch(
                                        c.four_wheel_pitch_rad - c.landing_margin_rad,
                                    )
                                    .clamp_to(rear, front);
                                self.reference = model.balance_pitch(s);
                                self.enter(Phase::LiftOff);
                            }
                            None => self.refuse(Refusal::BalancePointOutOfReach),
                        }
                    }
                    (Some(s), Some(_), Some(_)) => {
                        if s <= rear + c.platform_lag_limit_m * T::HALF {
                            self.refuse(Refusal::BalancePointOutOfReach);
                        } else if (s - self.target).abs() > c.platform_lag_limit_m {
                            self.refuse(Refusal::PlatformStalled);
                        }
                    }
                    _ => self.refuse(Refusal::SensorFault),
                }
                if inputs.stop_request {
                    self.refuse(Refusal::SupervisorBlocks);
                }
            }
            Phase::LiftOff | Phase::Balancing => {
                self.authority = (self.authority + authority_step).min(T::ONE);
                let (Some(model), Some(s)) = (self.model, platform) else {
                    // Without the platform's position the reference cannot follow it: hold
                    // the last reference and land.
                    self.begin_landing();
                    return self.command(caster, platform);
                };
                let home = self.home_m;
                self.move_target(home, c.platform_speed_m_s);
                self.reference = model.balance_pitch(s);
                if let Some(p) = pitch {
                    if p < c.four_wheel_pitch_rad - c.caster_clearance_rad {
                        caster = CasterCommand::Raise;
                    }
                }
                if self.phase == Phase::LiftOff {
                    let home_reached = (s - home).abs() <= c.platform_lag_limit_m;
                    if home_reached && inputs.caster_ends.1 && self.authority >= T::ONE {
                        self.enter(Phase::Balancing);
                    } else if self.caster_drive_s > c.caster_timeout_s {
                        self.last_refusal = Some(Refusal::CastersStalled);
                        self.begin_landing();
                    } else if (s - self.target).abs() > c.platform_lag_limit_m {
                        self.last_refusal = Some(Refusal::PlatformStalled);
                        self.begin_landing();
                    }
                } else if request == RideRequest::SitDown || inputs.land_request {
                    self.begin_landing();
                }
            }
            Phase::Landing => {
                caster = CasterCommand::Lower;
                self.authority = if self.tipping {
                    (self.authority - self.dt / c.touchdown_release_s.max(self.dt)).max(T::ZERO)
                } else {
                    (self.authority + authority_step).min(T::ONE)
                };
                let aim = c.four_wheel_pitch_rad + c.landing_overshoot_rad;
                if let (Some(model), Some(s)) = (self.model, platform) {
                    // The platform goes back to where the centre of gravity is a margin
                    // ahead of the axle at the four-wheel pitch: the chair leans forward with
                    // it, balanced (the reference is the balance pitch), but stops short of
                    // its casters.
                    let s_land = self.landing_m;
                    let balance = model.balance_pitch(s);
                    self.move_target(s_land, c.platform_speed_m_s);
                    let placed = (s - s_land).abs() <= c.platform_lag_limit_m
                        || self.target_speed == T::ZERO && self.target == s_land;
                    if inputs.caster_ends.0 && placed {
                        // Casters down, platform placed: the reference leans on past the
                        // balance point at the landing rate. Holding a lean ahead of balance
                        // takes a forward acceleration, so the chair rolls forward as it tips
                        // onto its casters, its centre of gravity ahead of the axle.
                        self.landing_reference = step_towards(
                            self.landing_reference.max(balance),
                            aim,
                            c.landing_rate_rad_s * self.dt,
                        );
                        self.reference = self.landing_reference;
                        // Past the balance point and still leaning forward: let it tip. A
                        // balance controller cannot hold a lean past balance for long (it
                        // must accelerate to), so it lets go and the chair falls the last
                        // degree onto its casters with its wheels free.
                        let past = pitch.is_some_and(|p| p >= balance + c.tip_release_rad);
                        let forward = rate.is_some_and(|r| r > T::ZERO);
                        if past && forward {
                            self.tipping = true;
                        } else if pitch.is_some_and(|p| p < balance) {
                            // It did not go: take it again.
                            self.tipping = false;
                        }
                    } else {
                        self.reference = balance;
                        self.landing_reference = self.reference;
                        if self.caster_drive_s > c.caster_timeout_s {
                            // The casters did not come down: land on them as they are.
                            self.landing_reference = step_towards(
                                self.landing_reference,
                                aim,
                                c.landing_rate_rad_s * self.dt,
                            );
                            self.reference = self.landing_reference;
                        }
                    }
                } else {
                    // No balance model or no platform position: lean forward on the wheels
                    // alone.
                    self.landing_reference =
                        step_towards(self.landing_reference, aim, c.landing_rate_rad_s * self.dt);
                    self.reference = self.landing_reference;
                }
                if self.on_casters(inputs, pitch, rate) && self.phase == Phase::Landing {
                    // Touched down, rolling forward with the centre of gravity ahead of the
                    // axle: the balance controller lets go quickly (pushing on towards a lean
                    // the casters stop would only wind it up), holding the pitch they give;
                    // the wheel hold brakes the forward roll, which presses the chair onto
                    // its casters; the platform goes forward.
                    if let Some(p) = pitch {
                        self.reference = p;
                    }
                    self.touched_down = true;
                    self.tipping = false;
                    self.enter(Phase::FourWheel);
                }
            }
        }
        self.finish(inputs, caster, platform)
    }

    /// Whether the chair is down on its casters, counting this period: the load switch says so
    /// (debounced), or (a light chair whose casters carry less than the switch's threshold) the
    /// frame has rested at the casters' pitch, still, with the casters lowered.
    fn on_casters(&mut self, inputs: &RideInputs<T>, pitch: Option<T>, rate: Option<T>) -> bool {
        let c = &self.config;
        let resting = inputs.caster_ends.0
            && pitch.is_some_and(|p| p >= c.four_wheel_pitch_rad - c.rest_tolerance_rad)
            && rate.is_some_and(|r| r.abs() <= c.still_rate_rad_s);
        self.resting_for = if resting {
            self.resting_for + self.dt
        } else {
            T::ZERO
        };
        self.loaded_for >= c.switch_debounce_s || self.resting_for >= c.rest_time_s
    }

    fn finish(
        &mut self,
        inputs: &RideInputs<T>,
        caster: CasterCommand,
        platform: Option<T>,
    ) -> RideCommand<T> {
        // The casters' timer runs while they are driven towards an end switch not yet reached.
        let reached = match caster {
            CasterCommand::Raise => inputs.caster_ends.1,
            CasterCommand::Lower => inputs.caster_ends.0,
            CasterCommand::Hold => true,
        };
        self.caster_drive_s = if reached {
            T::ZERO
        } else {
            self.caster_drive_s + self.dt
        };
        self.command(caster, platform)
    }

    /// Moves the platform's target towards `goal` at up to `speed`, its speed changing by at
    /// most the configured acceleration: the platform's drive reflects ~600 kg of rotor and
    /// screw inertia, so a step in speed would be a large force on the frame.
    fn move_target(&mut self, goal: T, speed: T) {
        // Gentler on a chair that has just landed: the platform's reaction on the frame
        // pitches it back, against a centre of gravity only just ahead of the axle.
        let a = if self.touched_down {
            self.config.landed_platform_accel_m_s2
        } else {
            self.config.platform_accel_m_s2
        };
        let gap = goal - self.target;
        // The fastest speed from which the platform can still stop at the goal.
        let stop = (T::TWO * a * gap.abs()).sqrt();
        let want = if gap >= T::ZERO {
            speed.min(stop)
        } else {
            -(speed.min(stop))
        };
        let dv = a * self.dt;
        self.target_speed = step_towards(self.target_speed, want, dv);
        let step = self.target_speed * self.dt;
        // Never past the goal.
        self.target = if (gap >= T::ZERO && step > gap) || (gap < T::ZERO && step < gap) {
            self.target_speed = T::ZERO;
            goal
        } else {
            self.target + step
        };
    }

    /// The wheel hold's strength: full (the balance controller keeps a landed chair until the
    /// platform has loaded its casters, so the hold never meets a chair balanced on a knife's
    /// edge).
    fn hold_scale(&self, platform: Option<T>) -> T {
        let _ = platform;
        if self.tipping {
            T::ZERO
        } else {
            T::ONE
        }
    }

    fn begin_landing(&mut self) {
        self.landing_reference = self.reference;
        self.tipping = false;
        self.enter(Phase::Landing);
    }

    fn may_stand(
        &self,
        inputs: &RideInputs<T>,
        pitch: Option<T>,
        rate: Option<T>,
        platform: Option<T>,
    ) -> Option<Refusal> {
        let c = &self.config;
        if inputs.stop_request || inputs.land_request {
            return Some(Refusal::SupervisorBlocks);
        }
        // A negative or NaN rating is no rating.
        let rated = matches!(
            c.max_user_kg.partial_cmp(&T::ZERO),
            Some(core::cmp::Ordering::Greater | core::cmp::Ordering::Equal)
        );
        if !rated {
            return Some(Refusal::ControllerNotRated);
        }
        let (Some(p), Some(r), Some(_), Some(loaded)) =
            (pitch, rate, platform, inputs.caster_loaded)
        else {
            return Some(Refusal::SensorFault);
        };
        if !loaded || (p - c.four_wheel_pitch_rad).abs() > c.four_wheel_tolerance_rad {
            return Some(Refusal::NotOnFourWheels);
        }
        if r.abs() > c.still_rate_rad_s {
            return Some(Refusal::NotStill);
        }
        None
    }

    fn command(&self, caster: CasterCommand, platform: Option<T>) -> RideCommand<T> {
        let c = &self.config;
        let duty = match platform {
            Some(s) => (self.target_speed / c.platform_no_load_speed_m_s
                + c.platform_gain_per_m * (self.target - s))
                .clamp_to(-T::ONE, T::ONE),
            None => T::ZERO,
        };
        RideCommand {
            phase: self.phase,
            platform_target_m: self.target,
            platform_duty: duty,
            caster,
            reference_pitch_rad: self.reference,
            authority: self.authority,
            hold_scale: self.hold_scale(platform),
            // Just landed, braking a chair that still rolls pitches it: backwards when it rolls
            // back, against a margin of a few newtons at the casters.
            hold_limit_n: if self.touched_down {
                c.landed_hold_limit_n
            } else {
                T::MAX
            },
            refused: self.refused,
            // After the push the stopped step's duty 0 stands: the windings brake the wheels,
            // which slows the fall (a duty "for 0 N" would match the back-EMF and let them
            // roll free).
            fail_forward_n: match (self.failing, self.doublet_done) {
                (true, false) if self.failing_for <= c.fail_forward_s => {
                    Some(-c.fail_forward_force_n)
                }
                (true, false) => Some(c.fail_forward_force_n),
                _ => None,
            },
        }
    }
}

fn step_towards<T: Real>(x: T, goal: T, max_step: T) -> T {
    x + (goal - x).clamp_to(-max_step, max_step)
}

/// A balance controller handed the chair gradually: with authority 0 a wheel hold
/// (`F = −k z − d ż`, the chair on four wheels kept where it is), with authority 1 the balance
/// controller on the pitch error against the reference, in between the blend. Written once for
/// every controller; the transition sets the reference and the authority each period.
#[derive(Clone, Copy, Debug)]
pub struct Handover<T, C> {
    inner: C,
    reference: T,
    authority: T,
    hold: (T, T),
    hold_scale: T,
    hold_limit: T,
    engaged: bool,
    /// Where the balance controller's displacement is measured from (its engagement).
    balance_origin: T,
    /// Where the wheel hold holds (its start).
    hold_origin: T,
}

impl<T: Real, C: BalanceController<T>> Handover<T, C> {
    /// `inner` with the wheel hold's stiffness and damping; starts fully engaged with a zero
    /// reference (a run that starts balancing, as every run did before the transition).
    pub fn new(inner: C, hold_gains: (T, T)) -> Self {
        Self {
            inner,
            reference: T::ZERO,
            authority: T::ONE,
            hold: hold_gains,
            hold_scale: T::ONE,
            hold_limit: T::MAX,
            engaged: true,
            balance_origin: T::ZERO,
            hold_origin: T::ZERO,
        }
    }

    /// Sets the largest force the wheel hold may apply, N (NaN or negative: no limit).
    pub fn set_hold_limit(&mut self, limit_n: T) {
        self.hold_limit = if limit_n.is_finite() && limit_n >= T::ZERO {
            limit_n
        } else {
            T::MAX
        };
    }

    /// Sets the wheel hold's strength (clamped to [0, 1]; NaN is 1).
    pub fn set_hold_scale(&mut self, scale: T) {
        self.hold_scale = if scale.is_finite() {
            scale.clamp_to(T::ZERO, T::ONE)
        } else {
            T::ONE
        };
    }

    /// Sets this period's reference pitch (rad) and authority (clamped to [0, 1]; NaN is 0).
    pub fn set(&mut self, reference_pitch_rad: T, authority: T) {
        if reference_pitch_rad.is_finite() {
            self.reference = reference_pitch_rad;
        }
        self.authority = if authority.is_finite() {
            authority.clamp_to(T::ZERO, T::ONE)
        } else {
            T::ZERO
        };
    }

    /// The balance controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<T: Real, C: BalanceController<T>> BalanceController<T> for Handover<T, C> {
    fn step(&mut self, m: &Measurement<T>) -> ControlOutput<T> {
        if let Some(signal) = m.first_non_finite() {
            return ControlOutput {
                fault: Some(signal),
                ..ControlOutput::default()
            };
        }
        if self.authority >= T::ONE {
            // Fully engaged: a hand-back to the hold starts from wherever the chair is then.
            self.hold_origin = m.z;
        }
        if self.authority <= T::ZERO && self.engaged {
            // Disengaged: the hold keeps the chair here, and the balance controller's memory
            // starts again where it next engages.
            self.engaged = false;
            self.hold_origin = m.z;
        }
        let hold = (-self.hold_scale
            * (self.hold.0 * (m.z - self.hold_origin) + self.hold.1 * m.z_dot))
            .clamp_to(-self.hold_limit, self.hold_limit);
        if !self.engaged && self.authority <= T::ZERO {
            return ControlOutput {
                force: hold,
                u_theta: T::ZERO,
                u_z: hold,
                fault: None,
            };
        }
        if !self.engaged {
            // Engaging: the displacement the balance controller regulates starts here, so
            // the chair is not driven back to where a previous balance began.
            self.balance_origin = m.z;
            self.inner.reset(T::ZERO);
            self.engaged = true;
        }
        let shifted = Measurement {
            theta: m.theta - self.reference,
            z: m.z - self.balance_origin,
            ..*m
        };
        let out = self.inner.step(&shifted);
        if out.fault.is_some() {
            return out;
        }
        let a = self.authority;
        let keep = T::ONE - a;
        ControlOutput {
            force: a * out.force + keep * hold,
            u_theta: a * out.u_theta,
            u_z: a * out.u_z + keep * hold,
            fault: None,
        }
    }

    fn reset(&mut self, z: T) {
        self.inner.reset(z - self.balance_origin);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::vec;

    /// A chair with a 20 kg platform, an empty upper body of 16 kg whose centre of gravity
    /// sits 0.45 m up and 0.05 m ahead of the axle, and a user centred 0.25 m up and 0.02 m
    /// ahead (numbers of the right size; the identities below hold for any).
    fn model() -> BalanceModel<f64> {
        BalanceModel {
            platform_kg: 20.0,
            empty_vertical_moment_kg_m: 16.0 * 0.45 + 20.0 * 0.12,
            empty_forward_moment_kg_m: 16.0 * 0.05,
            user_cog_m: (0.02, 0.25),
            switch_moment_kg_m: 0.0,
        }
    }

    fn config() -> TransitionConfig<f64> {
        TransitionConfig {
            platform_travel_m: (-0.35, 0.10),
            seated_platform_m: 0.08,
            // Below the kinematic platform's 0.05 m/s top speed, so that its P loop lags by
            // 0.03 / (40 × 0.05) = 15 mm, inside the 20 mm stall limit.
            platform_speed_m_s: 0.03,
            platform_accel_m_s2: 0.05,
            landed_platform_accel_m_s2: 0.05,
            landed_hold_limit_n: 1000.0,
            platform_no_load_speed_m_s: 0.05,
            platform_gain_per_m: 40.0,
            platform_lag_limit_m: 0.02,
            four_wheel_pitch_rad: 0.12,
            four_wheel_tolerance_rad: 0.03,
            caster_clearance_rad: 0.02,
            still_rate_rad_s: 0.05,
            handover_s: 0.3,
            landing_rate_rad_s: 0.05,
            landing_overshoot_rad: 0.02,
            landing_margin_rad: 0.01,
            tip_release_rad: 0.002,
            rest_tolerance_rad: 0.005,
            rest_time_s: 0.3,
            caster_timeout_s: 2.0,
            switch_debounce_s: 0.0,
            touchdown_release_s: 0.1,
            hand_back_travel_m: 0.05,
            hold_gains: (400.0, 300.0),
            balance: model(),
            max_user_kg: 1000.0,
            fail_forward_force_n: 120.0,
            fail_forward_s: 0.05,
        }
    }

    #[test]
    fn the_balance_model_is_the_moment_balance_it_states() {
        for user in [0.0, 25.0, 50.0, 75.0, 100.0] {
            let b = model().with_user(user);
            for pitch in [-0.1, 0.0, 0.05, 0.12, 0.2] {
                let s = b.platform_for_pitch(pitch);
                // Centre of gravity over the axle: the horizontal offset of every mass,
                // summed by hand in world coordinates, is zero.
                let (sn, cs) = f64::sin_cos(pitch);
                let offset = |m: f64, x: f64, y: f64| m * (x * cs + y * sn);
                let total =
                    offset(16.0, 0.05, 0.45) + offset(20.0, s, 0.12) + offset(user, 0.02, 0.25);
                assert!(total.abs() < 1e-12, "user {user} pitch {pitch}: {total}");
                assert!((b.balance_pitch(s) - pitch).abs() < 1e-12);
                // And the unloading point gives the user's mass back.
                let id = model().identify(s, pitch).unwrap();
                assert!((id.user_kg - user).abs() < 1e-9, "{} vs {user}", id.user_kg);
            }
        }
        // A geometry that needs a negative vertical moment (no upright balance) is refused.
        let s = model().with_user(0.0).platform_for_pitch(0.12);
        assert!(model().identify(s + 2.0, 0.12).is_none());
    }

    fn inputs(pitch: f64, platform: f64, loaded: bool, ends: (bool, bool)) -> RideInputs<f64> {
        RideInputs {
            pitch_rad: Some(pitch),
            pitch_rate_rad_s: Some(0.0),
            platform_m: Some(platform),
            caster_loaded: Some(loaded),
            caster_ends: ends,
            land_request: false,
            stop_request: false,
        }
    }

    /// A kinematic chair: the platform follows its duty at its top speed, the pitch is the
    /// balance pitch once the casters unload (a perfect balance loop), the casters move to
    /// their end switches in 0.5 s. Enough to walk the machine through every phase.
    #[test]
    fn a_ride_walks_through_every_phase_in_order() {
        let dt = 0.001;
        let user = 60.0;
        let truth = model().with_user(user);
        let mut t = Transition::new(config(), dt);
        let mut s: f64 = 0.08;
        let mut pitch = 0.12;
        let mut casters_low = true;
        let mut caster_pos: f64 = 0.0; // 0 lowered, 1 raised
        let mut phases = vec![Phase::FourWheel];
        let mut request = RideRequest::StandUp;
        let mut max_authority_step: f64 = 0.0;
        let mut last_authority = 0.0;
        for k in 0..60_000 {
            let on_casters = pitch >= 0.12 - 1e-9 && casters_low;
            let loaded = on_casters && truth.balance_pitch(s) < 0.12 - 1e-4;
            let cmd = t.step(
                &inputs(pitch, s, loaded, (caster_pos <= 0.0, caster_pos >= 1.0)),
                request,
            );
            max_authority_step = max_authority_step.max((cmd.authority - last_authority).abs());
            last_authority = cmd.authority;
            s += cmd.platform_duty.clamp(-1.0, 1.0) * 0.05 * dt;
            match cmd.caster {
                CasterCommand::Raise => caster_pos = (caster_pos + dt / 0.5).min(1.0),
                CasterCommand::Lower => caster_pos = (caster_pos - dt / 0.5).max(0.0),
                CasterCommand::Hold => {}
            }
            casters_low = caster_pos <= 0.0;
            // The balance loop tracks the reference once it has authority; on the casters the
            // pitch is theirs.
            if cmd.authority > 0.0 {
                pitch = cmd.reference_pitch_rad.min(0.12);
            }
            if cmd.phase != *phases.last().unwrap() {
                phases.push(cmd.phase);
            }
            if cmd.phase == Phase::Balancing && request == RideRequest::StandUp {
                request = RideRequest::None;
            }
            if cmd.phase == Phase::Balancing && k > 30_000 {
                request = RideRequest::SitDown;
            }
            if phases.len() == 6 {
                break;
            }
            assert_eq!(cmd.refused, None, "at {k}: {:?}", t.last_refusal());
        }
        assert_eq!(
            phases,
            [
                Phase::FourWheel,
                Phase::ShiftingBack,
                Phase::LiftOff,
                Phase::Balancing,
                Phase::Landing,
                Phase::FourWheel
            ]
        );
        // The user was identified from the unloading point, to the switch's margin.
        let id = t.identified().unwrap();
        assert!((id.user_kg - user).abs() < 2.0, "{}", id.user_kg);
        // The authority ramps: never more than one period's share of the handover.
        assert!(max_authority_step <= dt / 0.3 + 1e-12);
    }

    #[test]
    fn a_stand_up_is_refused_by_name() {
        let dt = 0.001;
        let c = config();
        // Casters not loaded.
        let mut t = Transition::new(c, dt);
        let cmd = t.step(
            &inputs(0.12, 0.08, false, (true, false)),
            RideRequest::StandUp,
        );
        assert_eq!(cmd.refused, Some(Refusal::NotOnFourWheels));
        // Moving.
        let mut moving = inputs(0.12, 0.08, true, (true, false));
        moving.pitch_rate_rad_s = Some(0.2);
        assert_eq!(
            t.step(&moving, RideRequest::StandUp).refused,
            Some(Refusal::NotStill)
        );
        // No platform sensor.
        let mut blind = inputs(0.12, 0.08, true, (true, false));
        blind.platform_m = None;
        assert_eq!(
            t.step(&blind, RideRequest::StandUp).refused,
            Some(Refusal::SensorFault)
        );
        // The supervisor says no.
        let mut stop = inputs(0.12, 0.08, true, (true, false));
        stop.stop_request = true;
        assert_eq!(
            t.step(&stop, RideRequest::StandUp).refused,
            Some(Refusal::SupervisorBlocks)
        );
        // A user so heavy forward that the casters stay loaded to the rear end stop.
        let mut t = Transition::new(c, dt);
        let mut s = 0.08;
        let mut refused = None;
        for _ in 0..20_000 {
            let cmd = t.step(&inputs(0.12, s, true, (true, false)), RideRequest::StandUp);
            s += cmd.platform_duty.clamp(-1.0, 1.0) * 0.05 * dt;
            if cmd.refused.is_some() {
                refused = cmd.refused;
                break;
            }
        }
        assert_eq!(refused, Some(Refusal::BalancePointOutOfReach));
        assert!(s <= -0.34, "refused only at the end stop, at {s}");
        // A platform that does not move.
        let mut t = Transition::new(c, dt);
        let mut refused = None;
        for _ in 0..20_000 {
            let cmd = t.step(
                &inputs(0.12, 0.08, true, (true, false)),
                RideRequest::StandUp,
            );
            if cmd.refused.is_some() {
                refused = cmd.refused;
                break;
            }
        }
        assert_eq!(refused, Some(Refusal::PlatformStalled));
    }

    #[test]
    fn the_handover_blends_without_a_step_and_holds_the_wheels_when_disengaged() {
        #[derive(Clone, Copy)]
        struct Proportional;
        impl BalanceController<f64> for Proportional {
            fn step(&mut self, m: &Measurement<f64>) -> ControlOutput<f64> {
                ControlOutput {
                    force: 1000.0 * m.theta + 10.0 * m.z,
                    u_theta: 1000.0 * m.theta,
                    u_z: 10.0 * m.z,
                    fault: None,
                }
            }
            fn reset(&mut self, _z: f64) {}
        }
        let mut h = Handover::new(Proportional, (400.0, 300.0));
        let m = |theta, z, z_dot| Measurement {
            theta,
            theta_dot: 0.0,
            z,
            z_dot,
        };
        // Disengaged at z = 0.3: the hold holds there.
        h.set(0.1, 0.0);
        assert_eq!(h.step(&m(0.1, 0.3, 0.0)).force, 0.0);
        assert!((h.step(&m(0.1, 0.31, 0.0)).force + 4.0).abs() < 1e-9);
        // Half authority at the reference: half the hold, and the balance controller's
        // displacement counts from its engagement.
        h.set(0.1, 0.5);
        let f = h.step(&m(0.1, 0.31, 0.0)).force;
        assert!((f - 0.5 * (-400.0 * 0.01)).abs() < 1e-9, "{f}");
        h.set(0.1, 1.0);
        let f = h.step(&m(0.12, 0.31, 0.0)).force;
        assert!((f - 1000.0 * 0.02).abs() < 1e-9, "{f}");
        // A non-finite measurement is refused, never blended.
        let out = h.step(&m(f64::NAN, 0.0, 0.0));
        assert!(out.fault.is_some() && out.force == 0.0);
        h.set(f64::NAN, f64::NAN);
        assert_eq!(h.step(&m(0.5, 0.31, 0.0)).u_theta, 0.0);
    }
}
