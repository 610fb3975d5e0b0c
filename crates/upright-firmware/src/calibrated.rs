//! The design the firmware flies: the simulator's embedded defaults (`upright config`), copied
//! as constants because a microcontroller parses no TOML. A test checks them against
//! `upright_sim::Config::default()` so the two cannot drift apart.

use crate::{DesignLoopConfig, DriveParams, LoopConfig, SupervisorConfig};
use upright_control::{
    DisplacementInput, FlsDesign, PaperDesign, UprightController, UprightLimits,
};
use upright_estimation::{
    BiasNoise, CompensatedTilt, ConfigError, CovarianceSchedule, TiltKalman, MAX_PLAUSIBLE_RATE,
    START_ANGLE_VARIANCE, START_BIAS_VARIANCE,
};
use upright_fuzzy::{Fou, TNorm};
use upright_num::Real;

/// Quadrature counts per wheel revolution of the assumed encoder (1024 lines × 4 edges on the
/// wheel shaft).
pub const COUNTS_PER_REV: f64 = 4096.0;
/// Wheel radius, m (paper Table 2).
pub const WHEEL_RADIUS_M: f64 = 0.145;

/// The loop parameters: 1 kHz control, the filter at 100 Hz, ±2000 °/s gyro, ±90° tilt,
/// the encoder above, ±5 m/s, and full duty at 600 N.
pub fn loop_config() -> LoopConfig {
    LoopConfig {
        control_dt_s: 1e-3,
        kalman_every: 10,
        max_rate_rad_s: MAX_PLAUSIBLE_RATE,
        max_tilt_rad: core::f64::consts::FRAC_PI_2,
        metres_per_count: 2.0 * core::f64::consts::PI * WHEEL_RADIUS_M / COUNTS_PER_REV,
        max_speed_m_s: 5.0,
        force_at_full_duty_n: 600.0,
    }
}

/// The paper's one-state filter with its Table-4 schedule at the loop's 100 Hz, starting at 0
/// with `START_ANGLE_VARIANCE` (the simulator's too); the loop restarts it from the first
/// valid tilt.
pub fn kalman<T: Real>() -> Result<TiltKalman<T>, ConfigError> {
    let c = loop_config();
    TiltKalman::new(
        T::from_f64(c.control_dt_s * f64::from(c.kalman_every)),
        CovarianceSchedule::<T>::paper_adaptive(),
        T::ZERO,
        T::from_f64(START_ANGLE_VARIANCE),
    )
}

/// Encoder counts per wheel revolution of the improved design's chair: the simulator's as-built
/// motor encoders (2000 counts per motor revolution) through the 1:24 gearbox. They read the
/// wheel relative to the chair.
pub const DESIGN_COUNTS_PER_WHEEL_REV: f64 = 48_000.0;

/// The improved design's loop: [`loop_config`]'s rates and bounds (±5 m/s of relative wheel
/// speed, full duty at 600 N) on the motor encoders above, and the simulator's 1 g limit on the
/// trusted wheel speed.
pub fn design_loop_config() -> DesignLoopConfig {
    DesignLoopConfig {
        base: LoopConfig {
            metres_per_count: 2.0 * core::f64::consts::PI * WHEEL_RADIUS_M
                / DESIGN_COUNTS_PER_WHEEL_REV,
            ..loop_config()
        },
        wheel_radius_m: WHEEL_RADIUS_M,
        speed_change_limit_m_s2: Some(GRAVITY_M_S2),
        encoder_mount: upright_estimation::EncoderMount::Motor,
    }
}

/// The chair's drivetrain for [`crate::DriveModel`]: two 24 V 250 W motors (kt = ke = 0.075,
/// 0.23 Ω) through 1:24 gearboxes at 85 %, 35 A drivers (`[drivetrain]` of `upright config`;
/// sources in `upright_drive`), the full pack's 25.2 V as the nominal bus, and
/// 16–30 V as plausible readings (an empty pack under the driver's full current sags to
/// ≈ 20 V: 23.2 V open-circuit behind 0.04 Ω at 70 A, plus the wiring).
pub fn design_drive_params() -> DriveParams {
    DriveParams {
        motor: crate::MotorParams::WHEELCHAIR_24V,
        wheel_radius_m: WHEEL_RADIUS_M,
        nominal_bus_v: 25.2,
        min_bus_v: 16.0,
        max_bus_v: 30.0,
    }
}

/// Gravity, m/s² (paper Table 2).
pub const GRAVITY_M_S2: f64 = 9.81;

/// `K1` and `K2` of the paper's chair linearised about upright (docs/model.md §2, Table 2):
/// `K1 = M m2 l2 g / D0`, `K2 = −m2 l2 / D0` with `M = m1 + m2 + J1/l1²`,
/// `D0 = (m2 l2² + J2) M − (m2 l2)²` (≈ 60.255 s⁻² and −0.15141 (kg m)⁻¹).
pub fn paper_linear_k1_k2() -> (f64, f64) {
    let (m1, m2, l1, l2, j1, j2) = (3.2, 36.176, WHEEL_RADIUS_M, 0.4025, 0.025024, 1.73634);
    let mass = m1 + m2 + j1 / (l1 * l1);
    let m2l2 = m2 * l2;
    let d0 = (m2 * l2 * l2 + j2) * mass - m2l2 * m2l2;
    (mass * m2l2 * GRAVITY_M_S2 / d0, -m2l2 / d0)
}

/// The safety supervisor's thresholds for the chair (`[supervisor]` of `upright config`, which a
/// test keeps equal). The reasoning behind each, in the order of the fields:
///
/// - **1 kHz** control.
/// - **Gyro and encoder timeouts 0.1 s → stop.** The loop commands 0 N through a dropout; the
///   simulated chair rides out 20 ms of either during a hard push (`design_flies_the_chair`),
///   and 0.1 s is where the encoder's jump bound stops growing
///   ([`crate::MAX_ENCODER_GAP_PERIODS`]): past it the wheel's travel is unknown, and a
///   returning sensor would meet an attitude the controller answers with its full force.
/// - **Accelerometer: degraded after 50 ms (five 100 Hz samples), land after 2 s on the gyro
///   alone.** The residual gyro bias after the power-up zero is 0.5 °/s (`[sensors]`): the
///   paper's one-state filter integrates all of it (1° in 2 s), the two-state filters their
///   far smaller error of it. The simulated chair rides out a 2 s outage in a push
///   (`design_flies_the_chair`), and in the supervisor's closed-loop test a 3 s outage ends
///   within 5.7° (paper's filter) and 0.35° (the design's); the landing is asked for while
///   the angle is still good.
/// - **Stuck after 0.1 s within half an ADC step while the other sensors saw the chair turn
///   2° otherwise.** On the chair's 10-bit ADC at 3.3 V the LPR510AL's 10 mV/(°/s) output
///   steps by 0.32 °/s (half: 0.0028 rad/s) and the MMA7361L's 800 mV/g by 0.23° of tilt
///   (half: 0.002 rad); their noise (0.2 °/s, 0.5° over the filter's bandwidth) moves every
///   reading by about a step, so a still chair's readings still change. The evidence is an
///   angle the frozen reading cannot explain: the bias-corrected gyro's integral for the
///   accelerometer and the encoder, the (smoothed) accelerometer's change less the frozen
///   rate's integral for the gyro — not the wheel speed, which a steady lean changes at
///   `g θ` without any turn. 2° is four times the accelerometer's noise, small against a
///   balancing chair's motion; 0.1 s is 0.8 of the pendulum's 0.13 s time constant.
/// - **Innovation gate 5 σ with a floor of 0.35 rad, degraded after 5 consecutive outliers
///   (50 ms), land after 50 (0.5 s).** 5 σ of a Gaussian innovation is one sample in 1.7·10⁶;
///   the floor (20°) is above the tilt a catch's own acceleration puts on an uncompensated
///   reading (2 m/s² is 11°, docs/model.md §4), which the paper's filter, with R of a degree,
///   does not expect. Measured in the simulator's nominal runs (module tests): the largest
///   innovation of any controller stays below the floor.
/// - **Gyro/accelerometer window 1 s, 0.25 rad, land after 2 windows.** Over a second the
///   bias-corrected gyro's angle and the accelerometer's must agree to within what a change
///   of the chair's acceleration tilts the reading (2 m/s² is 11°); 14° more is a gyro scale
///   or sign fault, or an accelerometer that has shifted.
/// - **Envelope**: the paper's chair ([`paper_linear_k1_k2`]), the margin 0.6 of the capture
///   bound, 10 ms outside (module docs of the supervisor; the simulator's tests fly it).
/// - **Force 700 N** (`[upright]`'s limit, below the drive's 739 N stall force), **slew
///   40 000 N/s** (40 N per period): twice the improved design's own 20 000 N/s, so it never
///   binds on the design, and a full reversal still takes 35 ms — the last guard against a
///   controller chattering between its limits at 1 kHz, which the gears and the user feel and
///   which breaks traction. The drive's current loop settles in ≈ 2.6 ms (95 %) to a step,
///   ≈ 270 N/ms: the supervisor's limit keeps the command within what the drive follows, so
///   the duty model's force is the force delivered.
/// - **Drive headroom: degraded after 50 ms beyond the available force, land after 1 s.** A
///   catch saturates for a few tenths of a second; a second at the limit is a chair the drive
///   can no longer bring back (or one running away faster than the back-EMF allows).
/// - **Battery (two 12 V lead-acid blocks): plausible readings 5–35 V, filtered over 1 s;
///   warning below 23.6 V (11.8 V per block, ≈ 10 % charge at rest; vanjunkies.co.uk's
///   leisure-battery table), then 0.8 of the force; cut-off below 21.0 V (10.5 V per block,
///   1.75 V per cell, the usual end of discharge under load for a 12 V block,
///   electrical-engineering.app "cut-off for lead-acid battery discharge"), then land while
///   there is charge to land with; the warning clears 0.2 V above its level; a voltmeter that
///   stops reading for 0.1 s is degraded.** The 1 s filter keeps a catch's 70 A sag (2.8 V
///   through the pack's 0.04 Ω) from reading as an empty pack; below 5 V the divider has
///   failed, not the battery.
/// - **Controller: stop after 10 ms of non-finite output**: one NaN is a period at 0 N, ten in
///   a row a controller whose finite outputs cannot be trusted either.
pub fn supervisor_config() -> SupervisorConfig {
    let (k1, k2) = paper_linear_k1_k2();
    SupervisorConfig {
        control_dt_s: loop_config().control_dt_s,
        gyro_timeout_s: 0.1,
        encoder_timeout_s: 0.1,
        accel_degraded_s: 0.05,
        gyro_only_max_s: 2.0,
        stuck_s: 0.1,
        gyro_frozen_s: Some(0.05),
        encoder_turn_rad: Some(0.005),
        gyro_resolution_rad_s: 0.0028,
        tilt_resolution_rad: 0.002,
        motion_angle_rad: 0.035,
        innovation_gate_sigma: 5.0,
        innovation_floor_rad: 0.35,
        innovation_degraded_samples: 5,
        innovation_land_samples: 50,
        disagreement_window_s: 1.0,
        disagreement_rad: 0.25,
        disagreement_land_windows: 2,
        linear_k1_s2: k1,
        linear_k2_per_kg_m: k2,
        envelope_margin: 0.6,
        envelope_s: 0.01,
        force_limit_n: 700.0,
        slew_n_per_s: 40_000.0,
        traction_limit_n: None,
        saturation_degraded_s: 0.05,
        saturation_land_s: 1.0,
        bus_min_plausible_v: 5.0,
        bus_max_plausible_v: 35.0,
        bus_filter_s: 1.0,
        bus_warning_v: 23.6,
        bus_cutoff_v: 21.0,
        bus_hysteresis_v: 0.2,
        low_battery_force_scale: 0.8,
        bus_timeout_s: 0.1,
        controller_timeout_s: 0.01,
    }
}

/// The improved design's gain K of `u = −K [θ, θ̇, z, ż, ∫z]`: the discrete LQR of `[upright]`
/// (Q = diag(400, 0, 11, 4, 5), R = 1e-5, 1 kHz) on the chair as built with a 150 kg user,
/// solved by `upright_control::UprightDesign::gain` on the host (a test re-solves it), so that
/// the chip need not.
pub const DESIGN_GAIN: [f64; 5] = [
    -11805.277568982056,
    -2609.6150412871,
    -2057.225816799837,
    -2282.7162759534485,
    -694.5470526434633,
];

/// The improved design's controller: [`DESIGN_GAIN`] with `[upright]`'s limits (700 N,
/// 20 000 N/s, 1 m of position error, 10 m·s of integral).
pub fn upright_controller<T: Real>() -> UprightController<T> {
    UprightController::from_gain(
        DESIGN_GAIN.map(T::from_f64),
        UprightLimits {
            dt: T::from_f64(loop_config().control_dt_s),
            force_limit: T::from_f64(700.0),
            slew_n_per_s: T::from_f64(20_000.0),
            position_error_limit: T::from_f64(1.0),
            integral_limit: T::from_f64(10.0),
        },
    )
}

/// The improved design's filter at 100 Hz: the acceleration-compensated two-state filter with
/// `[upright]`'s R = 2 deg², bias walk 1e-4 (deg/s)²/s, rate noise 0.01 (deg/s)², a 10 ms
/// low-pass on the acceleration, the accelerometer 0.25 m above the axle; starting at 0 with
/// `START_ANGLE_VARIANCE` and `START_BIAS_VARIANCE` (the loop restarts it from the first valid tilt).
pub fn upright_filter<T: Real>() -> Result<CompensatedTilt<T>, ConfigError> {
    let c = loop_config();
    CompensatedTilt::new(
        T::from_f64(c.control_dt_s * f64::from(c.kalman_every)),
        BiasNoise {
            q_rate: T::from_f64(0.01),
            q_bias: T::from_f64(1e-4),
            r: T::from_f64(2.0),
        },
        T::ZERO,
        T::from_f64(START_ANGLE_VARIANCE),
        T::from_f64(START_BIAS_VARIANCE),
        T::from_f64(0.25),
        T::from_f64(GRAVITY_M_S2),
        T::from_f64(0.01),
    )
}

const ANGLE_GAINS: [f64; 2] = [0.31745191409236606, 0.2606060079335008];
const ANGLE_OUTPUT_N: f64 = 1540.1227743560623;
const ANGLE_BREAKPOINTS: [f64; 2] = [0.7738078331656514, 0.46692161243980046];
const ANGLE_LEVELS: [f64; 9] = [
    -1.0,
    -0.6984231414530654,
    -0.42112997681699654,
    -0.17735045737388402,
    0.0,
    0.17735045737388402,
    0.42112997681699654,
    0.6984231414530654,
    1.0,
];
const DISP_GAINS: [f64; 2] = [39.171319502771986, 0.020008748454714745];
const DISP_OUTPUT_N: f64 = 569.3226842017967;
const DISP_BREAKPOINTS: [f64; 2] = [0.2927238655532749, 0.8996673119865611];
const DISP_LEVELS: [f64; 9] = [
    -1.0,
    -0.5675580632722155,
    -0.25545081099323547,
    -0.06525511683710171,
    0.0,
    0.06525511683710171,
    0.25545081099323547,
    0.5675580632722155,
    1.0,
];
const ANGLE_FOU: [[f64; 3]; 2] = [
    [
        0.00022303134640839773,
        0.0005861179333549903,
        0.5043309474687659,
    ],
    [
        0.0003163357829992997,
        0.00036844563310522993,
        0.48612709340115745,
    ],
];
const DISP_FOU: [[f64; 3]; 2] = [
    [
        0.030807540591346872,
        0.02972104610449062,
        0.6322811566227846,
    ],
    [0.1292431007616357, 0.27350376171349805, 0.3611547153589611],
];

fn fou([upper_spread, lower_spread, lower_height]: [f64; 3]) -> Fou<f64> {
    Fou {
        upper_spread,
        lower_spread,
        lower_height,
    }
}

fn design(type2: bool) -> PaperDesign<f64> {
    let fls = |gains, out, bp, levels, f: [[f64; 3]; 2]| FlsDesign {
        input_gains: gains,
        output_gain: out,
        breakpoints: bp,
        levels,
        fou: if type2 {
            f.map(fou)
        } else {
            [Fou::none(), Fou::none()]
        },
        tnorm: TNorm::Minimum,
    };
    PaperDesign {
        angle: fls(
            ANGLE_GAINS,
            ANGLE_OUTPUT_N,
            ANGLE_BREAKPOINTS,
            ANGLE_LEVELS,
            ANGLE_FOU,
        ),
        displacement: fls(
            DISP_GAINS,
            DISP_OUTPUT_N,
            DISP_BREAKPOINTS,
            DISP_LEVELS,
            DISP_FOU,
        ),
        displacement_input: DisplacementInput::StepDifference,
        theta_ref: 0.0,
    }
}

/// The calibrated type-1 design (`[type1]` of the default configuration).
pub fn type1_design() -> PaperDesign<f64> {
    design(false)
}

/// The calibrated type-2 design (`[type2]` of the default configuration).
pub fn type2_design() -> PaperDesign<f64> {
    design(true)
}

/// A [`PaperDesign`] in another precision.
pub fn cast_design<T: Real>(d: &PaperDesign<f64>) -> PaperDesign<T> {
    PaperDesign {
        angle: d.angle.cast(),
        displacement: d.displacement.cast(),
        displacement_input: match d.displacement_input {
            DisplacementInput::StepDifference => DisplacementInput::StepDifference,
            DisplacementInput::PositionError { reference } => DisplacementInput::PositionError {
                reference: T::from_f64(reference),
            },
        },
        theta_ref: T::from_f64(d.theta_ref),
    }
}

/// The stand-up transition of the chair with the improved design balancing it, in the working
/// precision: what the simulator derives from its stand-up mechanism's model
/// (`upright_sim::ride::transition_config`, where each value's reasoning is written; a test
/// there keeps the two equal), as constants a chip keeps in flash. The geometry: casters
/// touching at a frame pitch of 2.5°; the empty chair's moments about the axle `A` = 14.56 kg m
/// (the paper's `m2 l2`) and `B0` = 0 (its centre of gravity over the axle with the platform at
/// 0); the 15.5 kg platform; the seated user's centre of gravity 0.668 m up the frame's axis
/// (ISO 7176-11's 75 kg dummy); the load switch's 20 N at the casters' 0.5 m lever, over g.
pub fn ride_transition_config<T: Real>() -> crate::transition::TransitionConfig<T> {
    let c = T::from_f64;
    let deg = |d: f64| c(d.to_radians());
    crate::transition::TransitionConfig {
        platform_travel_m: (c(-0.25), c(0.20)),
        seated_platform_m: c(0.18),
        platform_speed_m_s: c(0.05),
        platform_accel_m_s2: c(0.05),
        landed_platform_accel_m_s2: c(0.005),
        landed_hold_limit_n: c(2.0),
        platform_no_load_speed_m_s: c(0.125),
        platform_gain_per_m: c(100.0),
        platform_lag_limit_m: c(0.03),
        four_wheel_pitch_rad: deg(2.5),
        four_wheel_tolerance_rad: deg(1.5),
        caster_clearance_rad: deg(0.5),
        still_rate_rad_s: deg(3.0),
        handover_s: c(0.5),
        landing_rate_rad_s: deg(2.0),
        landing_overshoot_rad: deg(1.0),
        landing_margin_rad: deg(1.0),
        tip_release_rad: deg(0.2),
        rest_tolerance_rad: deg(0.3),
        rest_time_s: c(0.3),
        caster_timeout_s: c(6.0),
        switch_debounce_s: c(0.05),
        touchdown_release_s: c(0.1),
        hand_back_travel_m: c(0.1),
        hold_gains: (c(2000.0), c(1500.0)),
        balance: crate::transition::BalanceModel {
            platform_kg: c(15.5),
            empty_vertical_moment_kg_m: c(14.56084),
            empty_forward_moment_kg_m: T::ZERO,
            user_cog_m: (T::ZERO, c(0.45 + 0.24 * 0.908_560_296_416_069_8)),
            switch_moment_kg_m: c(20.0 * 0.5 / GRAVITY_M_S2),
        },
        max_user_kg: c(150.0),
        fail_forward_force_n: c(150.0),
        fail_forward_s: c(0.06),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use upright_control::rule_tables::{ANGLE, DISPLACEMENT};
    use upright_fuzzy::TypeReducer;

    /// The flash tables (`crate::flash`, generated by `cargo xtask flash-tables`) are the
    /// systems the calibrated design builds in each precision, to the bit (`{:?}` tells -0 from
    /// +0; the generator's own test checks the file is what it writes).
    fn same_tables<T: Real + core::fmt::Debug>(
        t1: [&upright_fuzzy::GridType1<T>; 2],
        bmm: [&upright_fuzzy::GridIntervalType2<T, 9>; 2],
        km: [&upright_fuzzy::GridIntervalType2<T, 9>; 2],
    ) {
        let (d1, d2) = (
            cast_design::<T>(&type1_design()),
            cast_design::<T>(&type2_design()),
        );
        let g1 = |d: &FlsDesign<T>, t| d.type1(t).unwrap().to_grid().unwrap();
        let g2 = |d: &FlsDesign<T>, t, r| d.type2(t, r).unwrap().to_grid::<9>().unwrap();
        let f = |x: &dyn core::fmt::Debug| std::format!("{x:?}");
        assert_eq!(f(t1[0]), f(&g1(&d1.angle, &ANGLE)));
        assert_eq!(f(t1[1]), f(&g1(&d1.displacement, &DISPLACEMENT)));
        let (p, k) = (TypeReducer::paper(), TypeReducer::KarnikMendel);
        assert_eq!(f(bmm[0]), f(&g2(&d2.angle, &ANGLE, p)));
        assert_eq!(f(bmm[1]), f(&g2(&d2.displacement, &DISPLACEMENT, p)));
        assert_eq!(f(km[0]), f(&g2(&d2.angle, &ANGLE, k)));
        assert_eq!(f(km[1]), f(&g2(&d2.displacement, &DISPLACEMENT, k)));
    }

    #[test]
    fn flash_tables_are_the_calibrated_systems() {
        use crate::flash::{fixed, float};
        same_tables(
            [&float::TYPE1_ANGLE, &float::TYPE1_DISPLACEMENT],
            [&float::TYPE2_BMM_ANGLE, &float::TYPE2_BMM_DISPLACEMENT],
            [&float::TYPE2_KM_ANGLE, &float::TYPE2_KM_DISPLACEMENT],
        );
        same_tables(
            [&fixed::TYPE1_ANGLE, &fixed::TYPE1_DISPLACEMENT],
            [&fixed::TYPE2_BMM_ANGLE, &fixed::TYPE2_BMM_DISPLACEMENT],
            [&fixed::TYPE2_KM_ANGLE, &fixed::TYPE2_KM_DISPLACEMENT],
        );
    }

    #[test]
    fn constants_equal_the_simulators_defaults() {
        let c = upright_sim::Config::default();
        assert_eq!(type1_design(), c.type1_design().unwrap());
        assert_eq!(type2_design(), c.type2_design().unwrap());
        assert_eq!(
            CovarianceSchedule::paper_adaptive(),
            c.adaptive_schedule(),
            "the firmware's filter is the simulator's kf-adaptive"
        );
        assert_eq!(loop_config().control_dt_s, c.simulation.control_dt_s);
        assert_eq!(
            loop_config().control_dt_s * f64::from(loop_config().kalman_every),
            c.estimator.dt_s
        );
    }

    #[test]
    fn the_design_constants_equal_the_simulators_design() {
        let c = upright_sim::Config::default();
        let design = upright_sim::scenario::upright_design(&c).unwrap();
        // Re-solved here: the constant is the Riccati solution, to the bit.
        assert_eq!(DESIGN_GAIN, design.gain().unwrap());
        let sim: UprightController<f64> = design.build().unwrap();
        assert_eq!(upright_controller::<f64>(), sim);
        let f = |x: &dyn core::fmt::Debug| std::format!("{x:?}");
        assert_eq!(
            f(&upright_filter::<f64>().unwrap()),
            match upright_sim::estimator::build(
                &c,
                upright_sim::EstimatorKind::Upright,
                c.estimator.dt_s,
                0.0
            )
            .unwrap()
            {
                upright_sim::estimator::AnyEstimator::Compensated(e) => f(&e),
                other => f(&other),
            },
            "the firmware's design filter is the simulator's"
        );
        let sensors = upright_sim::sensors::ChairSensors::as_built(c.drivetrain.gear_ratio);
        assert_eq!(
            DESIGN_COUNTS_PER_WHEEL_REV,
            sensors.encoder.counts_per_wheel_rev
        );
        assert_eq!(WHEEL_RADIUS_M, c.plant.l1_m);
        assert_eq!(GRAVITY_M_S2, c.plant.g_m_s2);
        assert!(design_loop_config().validate().is_ok());
        let d = &c.drivetrain;
        let p = design_drive_params();
        assert_eq!(
            (
                p.motor.torque_constant,
                p.motor.back_emf_constant,
                p.motor.resistance,
                p.motor.gear_ratio,
                p.motor.efficiency,
                p.motor.current_limit,
                p.motor.count,
            ),
            (
                d.torque_constant_nm_a,
                d.back_emf_v_s_rad,
                d.resistance_ohm,
                d.gear_ratio,
                d.efficiency,
                d.current_limit_a,
                d.motors,
            )
        );
        let full: f64 =
            d.battery_ocv_block_v.last().copied().unwrap() * f64::from(d.battery_blocks);
        assert_eq!(p.nominal_bus_v, full);
    }

    #[test]
    fn the_supervisor_constants_equal_the_simulators_defaults() {
        let c = upright_sim::Config::default();
        let k = upright_plant::WheelchairParams::PAPER.linear_coefficients();
        assert_eq!(paper_linear_k1_k2(), (k.k1, k.k2));
        // The simulator's section on the paper's plant, its own force limit: the same numbers.
        let sim = c.supervisor.firmware(
            c.simulation.control_dt_s,
            k.k1,
            k.k2,
            c.supervisor.force_limit_n,
        );
        // (Two builds of this crate meet here, the test's and the simulator's: compared as
        // printed, every field to the last digit.)
        assert_eq!(
            std::format!("{:?}", supervisor_config()),
            std::format!("{sim:?}")
        );
        assert!(supervisor_config().validate().is_ok());
        assert!(
            !c.supervisor.enabled,
            "off by default: the published runs stay put"
        );
        // docs/model.md §2's rounded values.
        assert!((k.k1 - 60.255).abs() < 1e-3 && (k.k2 + 0.15141).abs() < 1e-5);
        // The bus levels lie within what the drive model believes of a reading.
        let drive = design_drive_params();
        let s = supervisor_config();
        assert!(s.bus_cutoff_v > drive.min_bus_v && s.bus_warning_v < drive.nominal_bus_v);
    }
}
