//! The whole ride: stand up from four wheels, balance, sit down again (docs/model.md §8–9).
//!
//! The chair is the chair as built with its stand-up mechanism (`upright_plant::stand`), placed
//! on four wheels at rest; the loop is the firmware's [`RideLoop`] — the transition state
//! machine beside the same balance loop every other run flies — on the simulator's board. A
//! stand-up is requested once the chair has settled on its casters, a sit-down after
//! [`RideScenario::balance_s`] of balancing, and the run ends once the chair is back on four
//! wheels with its platform forward (or refused, or fallen).

use upright_firmware::ride::RideLoop;
use upright_firmware::transition::{BalanceModel, Handover, Phase, RideRequest, TransitionConfig};
use upright_plant::{StandModel, StandParams, StandState};

use crate::board::SimBoard;
use crate::scenario::{
    chair_board, component, control_loop_with, AnyController, ChairScenario, RunOptions, Scenario,
    SimError,
};
use crate::Config;

/// The ride's script.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideScenario {
    /// Time on four wheels before the stand-up request, s (the chair settles on its casters).
    pub settle_s: f64,
    /// Balancing time before the sit-down request, s.
    pub balance_s: f64,
    /// The longest the ride may take, s (a ride that has not ended by then is reported as it
    /// stands).
    pub timeout_s: f64,
}

impl Default for RideScenario {
    fn default() -> Self {
        Self {
            settle_s: 1.0,
            balance_s: 5.0,
            timeout_s: 120.0,
        }
    }
}

/// The highest caster touchdown speed a landing may have, m/s. A 50 mm kerb descended with
/// the casters leading drops them from 50 mm, √(2 g 0.05) = 0.99 m/s, and a powered chair is
/// built to take that drop thousands of times (ISO 7176-8's drop test is from 50 mm); a
/// landing must be far gentler than that: 0.3 m/s is the drop from 4.6 mm, a door threshold.
pub const MAX_TOUCHDOWN_M_S: f64 = 0.3;

/// The platform's position on four wheels (seated), m: 20 mm inside its front end stop.
pub const SEATED_PLATFORM_M: f64 = 0.18;

/// How a ride ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RideOutcome {
    /// Stood up, balanced and sat down again.
    Completed,
    /// The stand-up was refused (or abandoned) with the reason given.
    Refused,
    /// The chair fell: past the fall angle, onto its anti-tip wheels, or onto its casters
    /// faster than [`MAX_TOUCHDOWN_M_S`].
    Fell,
    /// The ride had not ended when the timeout came.
    Unfinished,
}

impl RideOutcome {
    /// The outcome's name, for tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            RideOutcome::Completed => "completed",
            RideOutcome::Refused => "refused",
            RideOutcome::Fell => "fell",
            RideOutcome::Unfinished => "unfinished",
        }
    }
}

/// One phase of a ride and when it ran.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseSpan {
    /// The phase.
    pub phase: Phase,
    /// From, s.
    pub start_s: f64,
    /// To, s.
    pub end_s: f64,
}

/// One recorded period of a ride.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RideSample {
    /// Time, s.
    pub t_s: f64,
    /// The frame's pitch, rad.
    pub theta_rad: f64,
    /// The axle's travel, m.
    pub z_m: f64,
    /// The platform's position, m.
    pub platform_m: f64,
    /// The casters' hub height in the frame, m.
    pub caster_hub_m: f64,
    /// The casters' load, N.
    pub caster_force_n: f64,
    /// The force at the axle, N.
    pub force_n: f64,
    /// The balance controller's reference pitch, rad.
    pub reference_rad: f64,
    /// The balance controller's authority, 0 to 1.
    pub authority: f64,
    /// The phase.
    pub phase: Phase,
}

/// What a ride did.
#[derive(Clone, Debug, PartialEq)]
pub struct RideReport {
    /// How it ended.
    pub outcome: RideOutcome,
    /// Why a stand-up was refused or a lift-off abandoned, if one was.
    pub refusal: Option<&'static str>,
    /// The phases in order.
    pub phases: Vec<PhaseSpan>,
    /// From the stand-up request to balancing, s.
    pub standup_s: Option<f64>,
    /// From the sit-down request to four wheels, s.
    pub sitdown_s: Option<f64>,
    /// The largest |pitch|, degrees.
    pub peak_pitch_deg: f64,
    /// The largest |force| at the axle, N.
    pub peak_force_n: f64,
    /// The casters' downward speed at the landing's touchdown, m/s.
    pub touchdown_m_s: Option<f64>,
    /// The seat's largest acceleration, m/s².
    pub peak_seat_accel_m_s2: f64,
    /// The largest change of the commanded force from one period to the next during the
    /// hand-overs (lift-off, and the landing's last second on its casters), N.
    pub max_force_step_n: f64,
    /// Whether the anti-tip wheels touched.
    pub anti_tip_touched: bool,
    /// Periods whose commands were not finite (force, platform duty) or whose wheel duty was
    /// beyond full scale: must be 0.
    pub nonfinite_commands: usize,
    /// The seated user the transition identified, kg.
    pub identified_user_kg: Option<f64>,
    /// The most severe mode the safety supervisor reported (Normal without one), and when it
    /// first did.
    pub worst_mode: upright_firmware::Mode,
    /// When the supervisor first asked for a landing or a stop, s.
    pub supervisor_acted_at_s: Option<f64>,
    /// A touchdown on the casters that no landing commanded (the chair fell onto them while
    /// lifting off or balancing): when, s, and how fast, m/s.
    pub unplanned_touchdown: Option<(f64, f64)>,
    /// Every recorded period.
    pub series: Vec<RideSample>,
}

/// The transition's settings for the chair of `config` with the default stand-up mechanism
/// (docs/model.md §9 gives the reasoning of each).
pub fn transition_config(
    config: &Config,
    controller: crate::scenario::ControllerKind,
) -> Result<TransitionConfig<f64>, SimError> {
    let params = config.wheelchair_params()?;
    let stand = StandParams::<f64>::default();
    let model = StandModel::new(&params, &stand).map_err(|e| component("stand-up mechanism", e))?;
    let platform = stand
        .platform
        .ok_or_else(|| component("stand-up mechanism", "no platform"))?;
    let four_wheel = model
        .four_wheel_pitch()
        .ok_or_else(|| component("stand-up mechanism", "no casters"))?;
    let casters = stand
        .casters
        .ok_or_else(|| component("stand-up mechanism", "no casters"))?;
    Ok(TransitionConfig {
        platform_travel_m: (platform.travel_min, platform.travel_max),
        seated_platform_m: SEATED_PLATFORM_M,
        // 40 % of the platform's no-load speed (0.125 m/s): headroom for the screw's load; the
        // 0.43 m from seated to the 100 kg user's lift-off point take 9 s.
        platform_speed_m_s: 0.05,
        // The drive reflects ~600 kg (rotor and screw) plus the platform: 0.05 m/s² is a
        // 30 N push on the frame along the rail.
        platform_accel_m_s2: 0.05,
        // Just landed, the margin is the landing margin's moment (≥ 0.25 kg m, 2.5 N m):
        // 0.005 m/s² pushes 3 N at the rail, 0.25 m up: 0.75 N m.
        landed_platform_accel_m_s2: 0.005,
        // The margin on the casters just after a landing is A sin 1° (≥ 0.25 kg m): a wheel
        // force F, acting ~0.6 m below the centre of gravity, may take at most half of it,
        // 0.5 × 0.25 × 9.81 / 0.6 ≈ 2 N. A chair still rolling at 0.3 m/s (the paper's
        // controllers drift) then takes seconds to stop, pitching it nowhere.
        landed_hold_limit_n: 2.0,
        platform_no_load_speed_m_s: 0.125,
        // Full duty at 10 mm of error, on top of the speed's feedforward.
        platform_gain_per_m: 100.0,
        platform_lag_limit_m: 0.03,
        four_wheel_pitch_rad: four_wheel,
        // A level floor and a settled filter agree with the casters' geometry to a few tenths
        // of a degree; 1.5° refuses a chair parked on a slope or half on a kerb.
        four_wheel_tolerance_rad: 1.5f64.to_radians(),
        // 0.5° off the casters is 4 mm of clearance under them (0.5 m ahead of the axle).
        caster_clearance_rad: 0.5f64.to_radians(),
        // Still: the gyro's noise and the chair settling on its casters stay below 3°/s.
        still_rate_rad_s: 3f64.to_radians(),
        handover_s: 0.5,
        // 2°/s: the casters, 0.5 m ahead, come down at ~17 mm/s.
        landing_rate_rad_s: 2f64.to_radians(),
        landing_overshoot_rad: 1f64.to_radians(),
        // 1°: on its casters the centre of gravity is A sin 1° ahead of the axle (0.25 kg m
        // with no user, 5 N on the casters; 1.5 kg m with 100 kg, 29 N), and the lean past
        // balance that takes is a forward acceleration of g tan 1° = 0.17 m/s², brief.
        landing_margin_rad: 1f64.to_radians(),
        // A fifth of a degree past balance, rising: the chair then falls the rest of the
        // degree onto its casters, ω·1° ≈ 0.14 rad/s at the end (ω = 7.8 s⁻¹, docs/model.md
        // §2), the casters 0.5 m ahead at ~0.07 m/s.
        tip_release_rad: 0.2f64.to_radians(),
        // Resting on the casters: within 0.3° of their pitch (the filter's error and the
        // casters' compression), still for 0.3 s — for a light chair whose casters carry less
        // than the switch's 20 N.
        rest_tolerance_rad: 0.3f64.to_radians(),
        rest_time_s: 0.3,
        // The casters' 60 mm of lift at 15 mm/s take 4 s.
        caster_timeout_s: 6.0,
        // The chair rings on its casters at ~23 Hz: a switch state must hold for 50 ms.
        switch_debounce_s: 0.05,
        // A tenth of a second: a controller pushing towards a lean the casters stop winds up
        // within a few tenths.
        touchdown_release_s: 0.1,
        // After a landing the balance controller keeps the chair until the platform has gone
        // 0.1 m forward: 15.5 kg × g × 0.1 m / 0.5 m = 30 N more on the casters, a margin
        // against the hold's force tipping the chair back.
        hand_back_travel_m: 0.1,
        // On four wheels ~60-160 kg roll: 2 kN/m and 1.5 kN s/m hold the chair within
        // millimetres against the platform's reaction, overdamped.
        hold_gains: (2000.0, 1500.0),
        balance: BalanceModel {
            platform_kg: platform.mass,
            empty_vertical_moment_kg_m: params.m2 * params.l2,
            empty_forward_moment_kg_m: -platform.mass * platform.balance_position,
            // A seated user's centre of gravity is on the chair's axis (the payload model);
            // its height does not enter the balance pitch (only the product A does, which the
            // unloading point measures), so the 75 kg dummy's stands for every user.
            user_cog_m: (
                0.0,
                config.user.seat_height_m + 0.24 * (0.75f64).powf(1.0 / 3.0),
            ),
            switch_moment_kg_m: casters.load_switch_threshold * casters.wheel.hub_x / params.g,
        },
        max_user_kg: max_user_kg(controller),
        // The fail-forward: a doublet at the wheels, 150 N backwards for 60 ms and as long
        // forwards. Linearised (θ̈ = K1 θ + K2 u), it leaves the wheels about as fast as it
        // found them and the frame turned forward by |K2| F T² = 0.5–1.0° (|K2| = 0.035–0.06
        // (kg m)⁻¹ from the 100 kg user to none), ahead of the few tenths of a degree a
        // balancing chair is ever behind its balance point (during lift-off it follows a
        // reference turning back at under 1°/s). Then the windings brake the wheels: a single
        // backward push would leave the chair rolling back, and braked wheels rolling back drag
        // the frame back with them; left free, the wheels would let it fall twice as fast.
        fail_forward_force_n: 150.0,
        fail_forward_s: 0.06,
    })
}

/// The scenario of a ride flown by `controller`: the improved design through its own filter,
/// the others through the paper's Table-4 filter, on `sensors`, noise seeded by `seed`.
pub fn ride_scenario(
    controller: crate::scenario::ControllerKind,
    sensors: crate::scenario::SensorKind,
    seed: u64,
) -> Scenario {
    use crate::scenario::{ControllerKind, EstimatorKind};
    let mut s = Scenario::paper(controller, 0.0);
    s.estimator = if controller == ControllerKind::Upright {
        EstimatorKind::Upright
    } else {
        EstimatorKind::KfAdaptive
    };
    s.sensors = sensors;
    s.seed = seed;
    s
}

/// The heaviest seated user (as the transition identifies it, kg) each balance controller is
/// rated for on this chair; negative: not rated for the ride. Measured with `upright standup`
/// over seeds 0–3 and 2 or 5 s of balancing:
/// - the improved design completes the ride with every ISO 7176-11 payload (0–100 kg) on
///   every floor;
/// - LQR completes it at 0 kg and in 6 of 8 runs at 25 kg, and falls from 50 kg up; through
///   the paper's tilt filter, which it uses, the 25 kg dummy is identified as ~12 kg and the
///   50 kg one as ~30 kg, so its rating is 20 kg as identified;
/// - the paper's type-1 and type-2 complete it in 2–3 of 8 runs at 25 kg, fall at 0 kg (they
///   drift backwards while balancing) and cannot balance this chair from 50 kg up: not rated.
pub fn max_user_kg(controller: crate::scenario::ControllerKind) -> f64 {
    use crate::scenario::ControllerKind;
    match controller {
        ControllerKind::Upright => 150.0,
        ControllerKind::Lqr => 20.0,
        _ => -1.0,
    }
}

/// The board a ride of up to `timeout_s` flies: `chair` with its stand-up mechanism fitted
/// (whatever `chair.stand` says), at rest on four wheels, its platform seated and its casters
/// lowered; and `scenario` as the ride runs it (starting at the four-wheel pitch). A
/// processor-in-the-loop host records its rides on it.
pub fn ride_board(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
    timeout_s: f64,
) -> Result<(Scenario, SimBoard), SimError> {
    let transition = transition_config(config, scenario.controller)?;
    let mut chair = chair.clone();
    chair.stand = true;
    let mut scenario = scenario.clone();
    scenario.theta0_rad = transition.four_wheel_pitch_rad;
    scenario.duration_s = Some(timeout_s);
    let mut board = chair_board(config, &scenario, &chair, &RunOptions::default())?;
    place_on_four_wheels(&mut board);
    Ok((scenario, board))
}

/// Runs a ride (module docs) with `scenario`'s controller, estimator and sensors on the chair
/// of `chair` (its stand-up mechanism fitted whatever `chair.stand` says).
pub fn run_ride(
    config: &Config,
    scenario: &Scenario,
    chair: &ChairScenario,
    ride: &RideScenario,
) -> Result<RideReport, SimError> {
    let transition = transition_config(config, scenario.controller)?;
    let (scenario, mut board) = ride_board(config, scenario, chair, ride.timeout_s)?;
    let hold = transition.hold_gains;
    let balance = control_loop_with(config, &scenario, &mut board, |c: AnyController| {
        Handover::new(c, hold)
    })?;
    let dt = config.simulation.control_dt_s;
    let mut ride_loop = RideLoop::new(balance, transition, dt);
    let fall = config.simulation.fall_angle_deg.to_radians();

    let steps = (ride.timeout_s / dt).round() as usize;
    let mut report = RideReport {
        outcome: RideOutcome::Unfinished,
        refusal: None,
        phases: vec![PhaseSpan {
            phase: Phase::FourWheel,
            start_s: 0.0,
            end_s: 0.0,
        }],
        standup_s: None,
        sitdown_s: None,
        peak_pitch_deg: 0.0,
        peak_force_n: 0.0,
        touchdown_m_s: None,
        peak_seat_accel_m_s2: 0.0,
        max_force_step_n: 0.0,
        anti_tip_touched: false,
        nonfinite_commands: 0,
        identified_user_kg: None,
        worst_mode: upright_firmware::Mode::Normal,
        supervisor_acted_at_s: None,
        unplanned_touchdown: None,
        series: Vec::with_capacity(steps),
    };
    let mut stand_requested_at = None;
    let mut balancing_since = None;
    let mut sit_requested_at = None;
    let mut last_force: Option<f64> = None;
    let mut landed_at = None;
    let mut was_landing = false;
    // How long the casters have been off the floor since the lift-off, s.
    let mut airborne_s = 0.0;
    for k in 0..steps {
        let t = k as f64 * dt;
        let phase = ride_loop.transition().phase();
        let request = match phase {
            Phase::FourWheel if stand_requested_at.is_none() && t >= ride.settle_s => {
                stand_requested_at = Some(t);
                RideRequest::StandUp
            }
            Phase::Balancing => {
                let since = *balancing_since.get_or_insert(t);
                if t - since >= ride.balance_s {
                    sit_requested_at.get_or_insert(t);
                    RideRequest::SitDown
                } else {
                    RideRequest::None
                }
            }
            _ => RideRequest::None,
        };
        let rt = ride_loop.tick_on(&mut board, request);
        let out = rt.tick.step;
        if out.supervisor.severity() > report.worst_mode.severity() {
            report.worst_mode = out.supervisor;
        }
        if out.supervisor.severity() >= 2 {
            report.supervisor_acted_at_s.get_or_insert(t);
        }
        if !out.force.is_finite()
            || !rt.ride.platform_duty.is_finite()
            || out.duty.unsigned_abs() > upright_firmware::DUTY_FULL_SCALE.unsigned_abs()
        {
            report.nonfinite_commands += 1;
        }
        let applied = board.advance(out.force);
        let s = board.state();
        let chair_plant = board.plant().chair();
        let stand_out = chair_plant.and_then(|c| c.stand_output().copied());
        let stand_state = chair_plant.and_then(|c| c.stand_state());

        // The phases as they ran.
        if rt.ride.phase != report.phases.last().map_or(Phase::FourWheel, |p| p.phase) {
            if let Some(last) = report.phases.last_mut() {
                last.end_s = t;
            }
            report.phases.push(PhaseSpan {
                phase: rt.ride.phase,
                start_s: t,
                end_s: t,
            });
            if rt.ride.phase == Phase::Balancing {
                if let Some(at) = stand_requested_at {
                    report.standup_s.get_or_insert(t - at);
                }
            }
        }
        if let Some(why) = rt.ride.refused {
            report.refusal = Some(why.name());
        }
        // Hand-over steps: lift-off, and the landing's touchdown with the second after it.
        let handing_over =
            rt.ride.phase == Phase::LiftOff || landed_at.is_some_and(|l: f64| t - l <= 1.0);
        if let Some(prev) = last_force {
            if handing_over {
                report.max_force_step_n = report.max_force_step_n.max((out.force - prev).abs());
            }
        }
        last_force = Some(out.force);
        if was_landing && rt.ride.phase == Phase::FourWheel {
            landed_at = Some(t);
            report.touchdown_m_s = chair_plant.and_then(|c| c.last_caster_touchdown_speed());
            if let Some(at) = sit_requested_at {
                report.sitdown_s = Some(t - at);
            }
        }
        was_landing = rt.ride.phase == Phase::Landing;

        // An unplanned touchdown: the casters back on the floor after half a second in the
        // air, outside a landing.
        let caster_force = stand_out.map_or(0.0, |o| o.caster_force_peak);
        if matches!(rt.ride.phase, Phase::LiftOff | Phase::Balancing)
            || ride_loop.transition().failing_forward()
        {
            if caster_force > 0.0 {
                if airborne_s >= 0.5 && report.unplanned_touchdown.is_none() {
                    let speed = chair_plant
                        .and_then(|c| c.last_caster_touchdown_speed())
                        .unwrap_or(0.0);
                    report.unplanned_touchdown = Some((t, speed));
                }
                airborne_s = 0.0;
            } else {
                airborne_s += dt;
            }
        }
        report.peak_pitch_deg = report.peak_pitch_deg.max(s.theta.abs().to_degrees());
        report.peak_force_n = report.peak_force_n.max(applied.abs());
        if let Some(o) = stand_out {
            report.peak_seat_accel_m_s2 = report.peak_seat_accel_m_s2.max(o.seat_acceleration_peak);
            report.anti_tip_touched |= o.anti_tip_force_peak > 0.0;
        }
        report.series.push(RideSample {
            t_s: t,
            theta_rad: s.theta,
            z_m: s.z,
            platform_m: stand_state.map_or(f64::NAN, |x| x.platform_position),
            caster_hub_m: stand_state.map_or(f64::NAN, |x| x.caster_hub_height),
            caster_force_n: stand_out.map_or(0.0, |o| o.caster_force),
            force_n: applied,
            reference_rad: rt.ride.reference_pitch_rad,
            authority: rt.ride.authority,
            phase: rt.ride.phase,
        });

        if !s.theta.is_finite() || s.theta.abs() > fall || report.anti_tip_touched {
            report.outcome = RideOutcome::Fell;
            break;
        }
        if report.refusal.is_some()
            && rt.ride.phase == Phase::FourWheel
            && balancing_since.is_none()
        {
            // Refused before the chair left its casters: give it a second to settle back.
            if t - report.phases.last().map_or(t, |p| p.start_s) >= 1.0 {
                report.outcome = RideOutcome::Refused;
                break;
            }
        }
        if let Some(l) = landed_at {
            // Back on four wheels: done when the platform is home and the hand-over over.
            let home =
                stand_state.is_some_and(|x| (x.platform_position - SEATED_PLATFORM_M).abs() < 0.01);
            if home && t - l >= 1.0 {
                report.outcome = if report.touchdown_m_s.unwrap_or(0.0) > MAX_TOUCHDOWN_M_S {
                    RideOutcome::Fell
                } else if report.refusal.is_some() && sit_requested_at.is_none() {
                    RideOutcome::Refused
                } else {
                    RideOutcome::Completed
                };
                break;
            }
        }
    }
    if let Some(last) = report.phases.last_mut() {
        last.end_s = report.series.last().map_or(0.0, |s| s.t_s);
    }
    report.identified_user_kg = ride_loop.transition().identified().map(|m| m.user_kg);
    Ok(report)
}

/// The chair at rest on four wheels: frame at its four-wheel pitch with the casters settled
/// into their static load, the platform at its seated position, the casters lowered.
fn place_on_four_wheels(board: &mut SimBoard) {
    let Some(model) = board.plant().chair().and_then(|c| c.stand_model().copied()) else {
        return;
    };
    let Some(casters) = model.params().casters else {
        return;
    };
    board.place_stand(
        model.four_wheel_pitch().unwrap_or(0.0),
        StandState {
            platform_position: SEATED_PLATFORM_M,
            platform_speed: 0.0,
            caster_hub_height: casters.hub_lowered,
        },
    );
}
