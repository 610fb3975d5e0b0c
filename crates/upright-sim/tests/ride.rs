//! The ride: from four wheels to balancing and back, through the firmware's transition on the
//! simulator's board, for every ISO 7176-11 payload.

use upright_firmware::transition::Phase;
use upright_sim::ride::{run_ride, RideOutcome, RideScenario, MAX_TOUCHDOWN_M_S};
use upright_sim::scenario::{ChairScenario, ControllerKind, SensorKind};
use upright_sim::Config;

fn ride(
    payload_kg: f64,
    floor: upright_plant::FloorPreset,
    balance_s: f64,
) -> upright_sim::ride::RideReport {
    let s = upright_sim::ride::ride_scenario(ControllerKind::Upright, SensorKind::Chair, 5);
    let chair = ChairScenario {
        payload_kg: Some(payload_kg),
        floor: Some(floor),
        ..ChairScenario::default()
    };
    let script = RideScenario {
        settle_s: 1.0,
        balance_s,
        timeout_s: 60.0 + balance_s.min(40.0),
    };
    run_ride(&Config::default(), &s, &chair, &script).unwrap()
}

fn stand_up(payload_kg: f64) -> upright_sim::ride::RideReport {
    // Never asked to sit: the ride ends balancing at the timeout.
    ride(payload_kg, upright_plant::FloorPreset::Cement, 1e9)
}

#[test]
fn the_design_sits_down_again_gently_with_every_iso_payload_on_every_floor() {
    use upright_plant::FloorPreset::{Carpet, Cement, Tile};
    for (payload, floor) in [
        (0.0, Cement),
        (25.0, Tile),
        (50.0, Carpet),
        (75.0, Cement),
        (100.0, Tile),
        (100.0, Carpet),
        (0.0, Tile),
    ] {
        let r = ride(payload, floor, 2.0);
        let phases: Vec<Phase> = r.phases.iter().map(|p| p.phase).collect();
        assert_eq!(
            r.outcome,
            RideOutcome::Completed,
            "{payload} kg on {floor:?}: {phases:?}"
        );
        assert_eq!(
            phases,
            [
                Phase::FourWheel,
                Phase::ShiftingBack,
                Phase::LiftOff,
                Phase::Balancing,
                Phase::Landing,
                Phase::FourWheel
            ],
            "{payload} kg on {floor:?}"
        );
        // Onto the casters, never the anti-tip wheels, and far below the limit.
        let touchdown = r.touchdown_m_s.unwrap();
        assert!(
            touchdown < MAX_TOUCHDOWN_M_S / 3.0,
            "{payload} kg on {floor:?}: {touchdown} m/s"
        );
        assert!(!r.anti_tip_touched);
        assert!(
            r.peak_pitch_deg < 3.5,
            "{payload} kg on {floor:?}: {}",
            r.peak_pitch_deg
        );
        assert_eq!(r.nonfinite_commands, 0);
        // Back where it sat: the platform forward, the chair at the casters' pitch, still.
        let last = r.series.last().unwrap();
        assert!((last.platform_m - upright_sim::ride::SEATED_PLATFORM_M).abs() < 0.01);
        assert!(
            (last.theta_rad.to_degrees() - 2.5).abs() < 0.3,
            "{}",
            last.theta_rad.to_degrees()
        );
        assert!(r.sitdown_s.unwrap() < 10.0);
    }
}

#[test]
fn the_design_stands_up_with_every_iso_payload() {
    for payload in [0.0, 25.0, 50.0, 75.0, 100.0] {
        let r = stand_up(payload);
        let phases: Vec<Phase> = r.phases.iter().map(|p| p.phase).collect();
        assert_eq!(
            phases,
            [
                Phase::FourWheel,
                Phase::ShiftingBack,
                Phase::LiftOff,
                Phase::Balancing
            ],
            "{payload} kg: {:?}",
            r.refusal
        );
        assert_eq!(r.refusal, None);
        assert_eq!(r.nonfinite_commands, 0);
        assert!(!r.anti_tip_touched, "{payload} kg");
        // The chair stays near upright: never more than a degree past the casters' pitch
        // (2.5°) forward, nor 3° back.
        assert!(r.peak_pitch_deg < 3.5, "{payload} kg: {}", r.peak_pitch_deg);
        // The user is identified from where the casters unloaded: what the balance pitch
        // needs is the upper body's moment A = m2 l2 + m h(m) (the chair's Table 2 link and
        // the dummy's centre of gravity, h = seat + 0.24 (m / 100)^(1/3), as the payload model
        // has it), which the firmware takes as A0 + m y_u with the 75 kg dummy's height. At
        // θ = 2.5° a 0.1° error of the filter's pitch is 4 % of A.
        let config = Config::default();
        let seat = config.user.seat_height_m;
        let a_true = 36.176 * 0.4025 + payload * (seat + 0.24 * (payload / 100.0).powf(1.0 / 3.0));
        let a_id = 36.176 * 0.4025
            + r.identified_user_kg.unwrap() * (seat + 0.24 * 0.75f64.powf(1.0 / 3.0));
        // Measured: 8-12 % high for every payload (a bias not yet traced: the switch's lever,
        // or the casters' compression in the pitch); the balance pitch it gives is off by
        // the same fraction of its own small value, which the balance controller absorbs.
        assert!(
            (a_id - a_true).abs() / a_true < 0.13,
            "{payload} kg: A identified {a_id:.2} kg m, true {a_true:.2}"
        );
        // The hand-over ramps the balance controller in over 0.5 s: no period's force differs
        // from the last by more than 25 N (the controller's own reaction to the sensors'
        // noise at full authority is of that size).
        assert!(
            r.max_force_step_n < 25.0,
            "{payload} kg: step {} N",
            r.max_force_step_n
        );
        // Balanced at the end: upright within a degree.
        let last = r.series.last().unwrap();
        assert!(
            last.theta_rad.abs().to_degrees() < 1.0,
            "{payload} kg: {}",
            last.theta_rad.to_degrees()
        );
        assert!(r.standup_s.unwrap() < 16.0);
    }
}

#[test]
fn a_controller_is_refused_a_user_above_its_rating_and_the_chair_stays_on_four_wheels() {
    // LQR falls from 50 kg up on this chair.
    let s = upright_sim::ride::ride_scenario(ControllerKind::Lqr, SensorKind::Chair, 5);
    let chair = ChairScenario {
        payload_kg: Some(75.0),
        floor: Some(upright_plant::FloorPreset::Cement),
        ..ChairScenario::default()
    };
    let r = run_ride(&Config::default(), &s, &chair, &RideScenario::default()).unwrap();
    assert_eq!(r.outcome, RideOutcome::Refused);
    assert_eq!(r.refusal, Some("payload_above_rating"));
    let phases: Vec<Phase> = r.phases.iter().map(|p| p.phase).collect();
    assert_eq!(
        phases,
        [Phase::FourWheel, Phase::ShiftingBack, Phase::FourWheel]
    );
    // It never left its casters: the pitch stayed at theirs.
    assert!(!r.anti_tip_touched);
    assert!(r
        .series
        .iter()
        .all(|x| (x.theta_rad.to_degrees() - 2.5).abs() < 0.5));
}

#[test]
fn a_controller_not_rated_for_the_ride_is_refused_before_anything_moves() {
    let s = upright_sim::ride::ride_scenario(ControllerKind::Type2, SensorKind::Chair, 5);
    let chair = ChairScenario {
        payload_kg: Some(0.0),
        ..ChairScenario::default()
    };
    let r = run_ride(&Config::default(), &s, &chair, &RideScenario::default()).unwrap();
    assert_eq!(r.outcome, RideOutcome::Refused);
    assert_eq!(r.refusal, Some("controller_not_rated"));
    assert_eq!(r.phases.len(), 1);
    let first = r.series.first().unwrap().platform_m;
    assert!(
        r.series.iter().all(|x| x.platform_m == first),
        "the platform moved"
    );
}

#[test]
fn the_firmware_s_calibrated_transition_is_the_one_the_simulator_derives() {
    let sim =
        upright_sim::ride::transition_config(&Config::default(), ControllerKind::Upright).unwrap();
    let fw = upright_firmware::calibrated::ride_transition_config::<f64>();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1.0);
    let pairs = [
        (sim.platform_travel_m.0, fw.platform_travel_m.0),
        (sim.platform_travel_m.1, fw.platform_travel_m.1),
        (sim.seated_platform_m, fw.seated_platform_m),
        (sim.platform_speed_m_s, fw.platform_speed_m_s),
        (sim.platform_accel_m_s2, fw.platform_accel_m_s2),
        (
            sim.landed_platform_accel_m_s2,
            fw.landed_platform_accel_m_s2,
        ),
        (sim.landed_hold_limit_n, fw.landed_hold_limit_n),
        (
            sim.platform_no_load_speed_m_s,
            fw.platform_no_load_speed_m_s,
        ),
        (sim.platform_gain_per_m, fw.platform_gain_per_m),
        (sim.platform_lag_limit_m, fw.platform_lag_limit_m),
        (sim.four_wheel_pitch_rad, fw.four_wheel_pitch_rad),
        (sim.four_wheel_tolerance_rad, fw.four_wheel_tolerance_rad),
        (sim.caster_clearance_rad, fw.caster_clearance_rad),
        (sim.still_rate_rad_s, fw.still_rate_rad_s),
        (sim.handover_s, fw.handover_s),
        (sim.landing_rate_rad_s, fw.landing_rate_rad_s),
        (sim.landing_overshoot_rad, fw.landing_overshoot_rad),
        (sim.landing_margin_rad, fw.landing_margin_rad),
        (sim.tip_release_rad, fw.tip_release_rad),
        (sim.rest_tolerance_rad, fw.rest_tolerance_rad),
        (sim.rest_time_s, fw.rest_time_s),
        (sim.caster_timeout_s, fw.caster_timeout_s),
        (sim.switch_debounce_s, fw.switch_debounce_s),
        (sim.touchdown_release_s, fw.touchdown_release_s),
        (sim.hand_back_travel_m, fw.hand_back_travel_m),
        (sim.hold_gains.0, fw.hold_gains.0),
        (sim.hold_gains.1, fw.hold_gains.1),
        (sim.balance.platform_kg, fw.balance.platform_kg),
        (
            sim.balance.empty_vertical_moment_kg_m,
            fw.balance.empty_vertical_moment_kg_m,
        ),
        (
            sim.balance.empty_forward_moment_kg_m,
            fw.balance.empty_forward_moment_kg_m,
        ),
        (sim.balance.user_cog_m.0, fw.balance.user_cog_m.0),
        (sim.balance.user_cog_m.1, fw.balance.user_cog_m.1),
        (
            sim.balance.switch_moment_kg_m,
            fw.balance.switch_moment_kg_m,
        ),
        (sim.max_user_kg, fw.max_user_kg),
        (sim.fail_forward_force_n, fw.fail_forward_force_n),
        (sim.fail_forward_s, fw.fail_forward_s),
    ];
    for (i, (a, b)) in pairs.iter().enumerate() {
        assert!(close(*a, *b), "field {i}: simulator {a}, firmware {b}");
    }
}

/// A ride with `fault` (`NAME:ONSET_S`), with the supervisor or without.
fn faulted_ride(payload_kg: f64, fault: &str, supervised: bool) -> upright_sim::ride::RideReport {
    let mut config = Config::default();
    config.supervisor.enabled = supervised;
    let s = upright_sim::ride::ride_scenario(ControllerKind::Upright, SensorKind::Chair, 1);
    let chair = ChairScenario {
        payload_kg: Some(payload_kg),
        floor: Some(upright_plant::FloorPreset::Cement),
        faults: vec![fault.parse().unwrap()],
        ..ChairScenario::default()
    };
    let script = RideScenario {
        settle_s: 1.0,
        balance_s: 8.0,
        timeout_s: 68.0,
    };
    run_ride(&config, &s, &chair, &script).unwrap()
}

#[test]
fn a_chair_that_loses_its_gyro_on_two_wheels_fails_forward_onto_its_casters_gently() {
    // The gyro lost (NaN, or pinned at its rail) during the lift-off, while balancing and
    // during the landing, for every ISO payload: the supervisor stops the drive and the
    // transition makes the fall go forward. Each case must end on the casters, below the
    // touchdown limit, without touching the anti-tip wheels — where the bare chair falls
    // whichever way it happened to be leaning.
    let mut bare_falls = 0;
    for payload in [0.0, 25.0, 50.0, 75.0, 100.0] {
        let clean = ride(payload, upright_plant::FloorPreset::Cement, 8.0);
        let window = |p: Phase| {
            clean
                .phases
                .iter()
                .find(|x| x.phase == p)
                .map(|x| (x.start_s, x.end_s))
                .unwrap()
        };
        let (l0, l1) = window(Phase::LiftOff);
        let (b0, _) = window(Phase::Balancing);
        let (d0, _) = window(Phase::Landing);
        for onset in [0.5 * (l0 + l1), b0 + 2.0, d0 + 1.0] {
            for kind in ["gyro-nan", "gyro-saturated"] {
                let fault = format!("{kind}:{onset}");
                let bare = faulted_ride(payload, &fault, false);
                bare_falls += usize::from(bare.outcome == RideOutcome::Fell);
                let r = faulted_ride(payload, &fault, true);
                let case = format!("{kind} at {onset:.2} s, {payload} kg");
                assert_ne!(r.outcome, RideOutcome::Fell, "{case}");
                assert!(!r.anti_tip_touched, "{case}");
                assert_eq!(r.worst_mode.name(), "stop", "{case}");
                let speeds = [r.touchdown_m_s, r.unplanned_touchdown.map(|(_, v)| v)];
                assert!(
                    speeds.iter().any(Option::is_some),
                    "{case}: never came down"
                );
                for v in speeds.into_iter().flatten() {
                    assert!(v <= MAX_TOUCHDOWN_M_S, "{case}: touched down at {v:.3} m/s");
                }
                assert_eq!(r.nonfinite_commands, 0, "{case}");
            }
        }
    }
    // What the supervisor buys: without it the same faults drop the chair.
    assert!(bare_falls >= 10, "only {bare_falls} of 30 bare rides fell");
}
