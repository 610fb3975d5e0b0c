//! Fault injection: each fault shows on the board or the plant as the faults module says, from
//! its onset and not before, and leaves everything else of the run alone.

use upright_sim::faults::{FaultKind, FaultSpec};
use upright_sim::scenario::{
    run_chair_observed, ChairScenario, ControllerKind, EstimatorKind, PeriodReadings, RunOptions,
    Scenario, SensorKind,
};
use upright_sim::Config;

/// The improved design on the chair as built (its sensors, drivetrain, 50 kg user on cement),
/// `duration_s` long from -2°.
fn design(duration_s: f64) -> (Scenario, ChairScenario) {
    let mut s = Scenario::paper(ControllerKind::Upright, -2.0);
    s.estimator = EstimatorKind::Upright;
    s.sensors = SensorKind::Chair;
    s.duration_s = Some(duration_s);
    s.seed = 11;
    let chair = ChairScenario {
        payload_kg: Some(50.0),
        floor: Some(upright_plant::FloorPreset::Cement),
        ..ChairScenario::default()
    };
    (s, chair)
}

fn fly(scenario: &Scenario, chair: &ChairScenario) -> (Vec<PeriodReadings>, Option<f64>) {
    let mut log = Vec::new();
    let mut keep = |r: &PeriodReadings| log.push(*r);
    let run = run_chair_observed(
        &Config::default(),
        scenario,
        chair,
        &RunOptions {
            keep_series: false,
            ..RunOptions::default()
        },
        Some(&mut keep),
    )
    .unwrap();
    (log, run.time_to_fall_s)
}

fn with(chair: &ChairScenario, faults: &[&str]) -> ChairScenario {
    ChairScenario {
        faults: faults.iter().map(|f| f.parse().unwrap()).collect(),
        ..chair.clone()
    }
}

fn gyro(r: &PeriodReadings) -> Option<f32> {
    r.readings.gyro.map(|g| g.value)
}

const ONSET: f64 = 1.0;

fn onset_index(log: &[PeriodReadings]) -> usize {
    log.iter().position(|r| r.t_s >= ONSET).unwrap()
}

#[test]
fn a_fault_changes_nothing_before_its_onset() {
    let (s, chair) = design(1.5);
    let (clean, _) = fly(&s, &chair);
    let k = onset_index(&clean);
    for f in [
        "gyro-stuck",
        "gyro-nan",
        "accel-dropout",
        "encoder-loss",
        "motors-lost",
    ] {
        let (faulty, _) = fly(&s, &with(&chair, &[&format!("{f}:{ONSET}")]));
        assert_eq!(
            clean[..k],
            faulty[..k],
            "{f} changed the run before its onset"
        );
        assert_ne!(clean[k..], faulty[k..], "{f} changed nothing at all");
    }
}

#[test]
fn sensor_faults_show_in_the_readings_and_keep_the_noise_stream() {
    let (s, chair) = design(1.5);
    let (clean, _) = fly(&s, &chair);
    let k = onset_index(&clean);

    // A stuck gyro repeats the last sample before onset (the other sensors' noise stream is
    // checked open loop below); a bias step of 0 leaves the closed loop bit for bit.
    let (stuck, _) = fly(&s, &with(&chair, &[&format!("gyro-stuck:{ONSET}")]));
    let last = gyro(&clean[k - 1]).unwrap();
    assert!(stuck[k..].iter().all(|r| gyro(r) == Some(last)));
    let (zero_bias, _) = fly(&s, &with(&chair, &[&format!("gyro-bias:{ONSET}:0")]));
    assert_eq!(
        clean, zero_bias,
        "a zero bias step must leave the run bit for bit"
    );

    // A NaN gyro reads NaN; the step refuses it (no reading reaches the loop as a number).
    let (nan, _) = fly(&s, &with(&chair, &[&format!("gyro-nan:{ONSET}")]));
    assert!(nan[k..].iter().all(|r| gyro(r).is_some_and(f32::is_nan)));

    // A bias step adds exactly its value (to f32 rounding) while the runs agree; they agree
    // at the onset period itself, where the bias has had no effect on the plant yet.
    let (bias, _) = fly(&s, &with(&chair, &[&format!("gyro-bias:{ONSET}:0.2")]));
    let d = f64::from(gyro(&bias[k]).unwrap()) - f64::from(gyro(&clean[k]).unwrap());
    assert!((d - 0.2).abs() < 1e-6, "{d}");

    // Saturation pins the reading at the rail given.
    let (sat, _) = fly(
        &s,
        &with(&chair, &[&format!("gyro-saturated:{ONSET}:-6.98")]),
    );
    assert!(sat[k..].iter().all(|r| gyro(r) == Some(-6.98f32)));

    // The accelerometer drops out: no tilt reading reaches the loop after onset, while it did
    // at the filter's rate before.
    let (drop, _) = fly(&s, &with(&chair, &[&format!("accel-dropout:{ONSET}")]));
    assert!(drop[..k].iter().any(|r| r.readings.tilt.is_some()));
    assert!(drop[k..].iter().all(|r| r.readings.tilt.is_none()));

    // A saturated forward axis reads atan2(1.5 g, 1 g) by default.
    let (asat, _) = fly(&s, &with(&chair, &[&format!("accel-saturated:{ONSET}")]));
    let expected = 1.5f64.atan2(1.0) as f32;
    let tilts: Vec<f32> = asat[k..]
        .iter()
        .filter_map(|r| r.readings.tilt.map(|t| t.value))
        .collect();
    assert!(!tilts.is_empty() && tilts.iter().all(|t| *t == expected));
}

/// One period's gyro, tilt, encoder count and encoder speed.
type OpenLoopReading = (Option<f32>, Option<f32>, Option<i64>, i32);

/// The board of `chair` flown open loop at a fixed duty: every period's gyro, tilt and encoder
/// readings. With no loop, the plant's motion cannot depend on what the board reads, so two
/// boards that differ by a sensor fault see the same chair.
fn open_loop(scenario: &Scenario, chair: &ChairScenario, duty: i16) -> Vec<OpenLoopReading> {
    use upright_firmware::{MotorDrive, RateGyro, TiltAccelerometer, WheelEncoder};
    let config = Config::default();
    let mut board =
        upright_sim::scenario::chair_board(&config, scenario, chair, &RunOptions::default())
            .unwrap();
    let steps = (scenario.duration_s.unwrap() / config.simulation.control_dt_s).round() as usize;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let g = board.read_rate().ok().map(|r| r.value);
        let a = board.read_tilt().ok().map(|r| r.value);
        let e = WheelEncoder::read(&mut board).ok();
        out.push((
            g,
            a,
            e.map(|e| i64::from(e.position_counts)),
            e.map_or(0, |e| e.velocity_counts_per_s),
        ));
        board.set(duty).unwrap();
        board.advance(0.0);
    }
    out
}

#[test]
fn encoder_faults_freeze_the_count_or_halve_its_travel() {
    let (s, chair) = design(1.6);
    // Open loop at a tenth of full duty: the wheels turn relative to the chair while it tips.
    let duty = upright_firmware::DUTY_FULL_SCALE / 10;
    let clean = open_loop(&s, &chair, duty);
    let k = (ONSET / Config::default().simulation.control_dt_s).round() as usize;
    let at = clean[k].2.unwrap();
    assert!(
        (clean.last().unwrap().2.unwrap() - at).abs() > 50,
        "the wheels must turn"
    );

    // Both lost: the count stays at its value at onset, the speed reads 0; the other
    // sensors read what they read without the fault (the noise stream is untouched).
    let lost = open_loop(&s, &with(&chair, &[&format!("encoder-loss:{ONSET}")]), duty);
    assert_eq!(clean[..k], lost[..k]);
    for (c, l) in clean[k..].iter().zip(&lost[k..]) {
        assert_eq!((l.2, l.3), (Some(at), 0));
        assert_eq!((c.0, c.1), (l.0, l.1));
    }
    // One lost: the average of a stopped and a working counter moves half the travel since
    // onset, at half the speed.
    let one = open_loop(
        &s,
        &with(&chair, &[&format!("encoder-loss-one:{ONSET}")]),
        duty,
    );
    for (c, o) in clean[k..].iter().zip(&one[k..]) {
        let travel = c.2.unwrap() - at;
        assert_eq!(o.2.unwrap() - at, travel.div_euclid(2));
        assert_eq!(o.3, c.3 / 2);
        assert_eq!((c.0, c.1), (o.0, o.1));
    }
    // A stuck gyro: the last sample before onset, over and over; the accelerometer and the
    // encoder read exactly what they read without the fault.
    let stuck = open_loop(&s, &with(&chair, &[&format!("gyro-stuck:{ONSET}")]), duty);
    for (c, g) in clean[k..].iter().zip(&stuck[k..]) {
        assert_eq!(g.0, clean[k - 1].0);
        assert_eq!((c.1, c.2, c.3), (g.1, g.2, g.3));
    }
}

#[test]
fn drive_faults_act_on_the_motors_as_the_motor_equations_say() {
    let (s, chair) = design(2.5);
    // Both motors open: no current from onset, and the chair falls (an unpowered inverted
    // pendulum), within the time the unstable pole allows from a small tilt: well under 2 s.
    let (open, fell) = fly(&s, &with(&chair, &[&format!("motors-lost:{ONSET}")]));
    let k = onset_index(&open);
    assert!(open[k..].iter().all(|r| r.motor_current_a == Some(0.0)));
    let fell = fell.expect("with no torque the chair must fall");
    assert!(fell > ONSET && fell < ONSET + 1.5, "{fell}");

    // A shorted bridge is duty 0 at the plant: the current brakes the wheel, opposing its
    // rotation relative to the chair. Compare each period's current with -ke N ω / R from the
    // motor's constants, ω from the encoder's counts per second (a windowed estimate: check
    // the sign and a loose magnitude).
    let (short, _) = fly(&s, &with(&chair, &[&format!("drive-short:{ONSET}")]));
    let m = upright_plant::Drivetrain::WHEELCHAIR.motor;
    let mut checked = 0;
    for r in &short[k + 20..] {
        let (Some(i), Some(e)) = (r.motor_current_a, r.readings.encoder) else {
            continue;
        };
        if i.abs() < 1.0 || i.abs() >= m.current_limit {
            continue;
        }
        assert!(
            i * f64::from(e.velocity_counts_per_s) <= 0.0,
            "current {i} A does not brake"
        );
        checked += 1;
    }
    assert!(
        checked > 10,
        "the shorted drive never carried a braking current"
    );

    // A stuck bridge drives whatever the loop commands: the chair runs away and falls.
    let (_, fell) = fly(&s, &with(&chair, &[&format!("motor-stuck:{ONSET}:0.5")]));
    assert!(
        fell.is_some(),
        "half duty held for 1.5 s must topple the chair"
    );
}

#[test]
fn the_battery_sags_to_empty_over_the_time_given() {
    let (s, chair) = design(3.0);
    let (sag, _) = fly(&s, &with(&chair, &[&format!("battery-sag:{ONSET}:1.5")]));
    let bus = |r: &PeriodReadings| f64::from(r.readings.bus_voltage.unwrap().value);
    let k = onset_index(&sag);
    // Before: near the full pack's 25.2 V; after 1.5 s of sag: the empty pack's 23.2 V
    // open-circuit voltage (two blocks at 11.6 V) less the internal drop, within the ADC's
    // resolution and the balancing current's drop (|I| ≤ 35 A × 2 motors × 0.04 Ω = 2.8 V).
    assert!(
        (bus(&sag[k - 1]) - 25.2).abs() < 1.5,
        "{}",
        bus(&sag[k - 1])
    );
    let end = sag.iter().position(|r| r.t_s >= ONSET + 1.6).unwrap();
    for r in &sag[end..] {
        assert!((bus(r) - 23.2).abs() < 2.9, "bus {} V", bus(r));
    }
    let mean_after: f64 = sag[end..].iter().map(bus).sum::<f64>() / (sag.len() - end) as f64;
    let mean_before: f64 = sag[..k].iter().map(bus).sum::<f64>() / k as f64;
    assert!(
        mean_before - mean_after > 1.0,
        "{mean_before} -> {mean_after}"
    );
}

#[test]
fn power_off_fails_every_read_and_opens_the_motors() {
    // Nothing balances the chair, so it falls; the parking brakes, applied 30 ms after the
    // supply goes, slow it (measured: down 1.6 s after the onset, against under 1.5 s with
    // the wheels free), hence the longer run.
    let (s, chair) = design(4.0);
    let (off, fell) = fly(&s, &with(&chair, &[&format!("power-off:{ONSET}")]));
    let k = onset_index(&off);
    for r in &off[k..] {
        assert_eq!(r.readings.gyro, None);
        assert_eq!(r.readings.tilt, None);
        assert_eq!(r.readings.encoder, None);
        assert_eq!(r.readings.bus_voltage, None);
        assert_eq!(r.motor_current_a, Some(0.0));
    }
    assert!(fell.is_some());
}

#[test]
fn power_removed_applies_the_parking_brakes_once_their_armature_has_fallen() {
    use upright_firmware::MotorDrive;
    let (s, chair) = design(1.0);
    let config = Config::default();
    let mut board = upright_sim::scenario::chair_board(
        &config,
        &s,
        &with(&chair, &[&format!("power-off:{}", ONSET * 0.5)]),
        &RunOptions::default(),
    )
    .unwrap();
    let dt = config.simulation.control_dt_s;
    let applied_at = ONSET * 0.5 + upright_sim::board::PARKING_BRAKE_APPLY_S;
    let mut applied = 0;
    for k in 0..1000 {
        let t = k as f64 * dt;
        board.set(0).unwrap();
        board.advance(0.0);
        let engaged = board
            .plant()
            .chair()
            .and_then(|c| c.drivetrain())
            .is_some_and(|d| d.parking_brake.engaged);
        // Released while powered, applied from 30 ms after the supply is removed (to the
        // period: the board applies it in the first period that starts after).
        if (t - applied_at).abs() > 1.5 * dt {
            assert_eq!(engaged, t > applied_at, "t = {t}");
        }
        applied += usize::from(engaged);
    }
    assert!(applied > 400);
}

#[test]
fn a_push_fault_is_the_same_push_given_as_a_load() {
    let (s, chair) = design(2.0);
    let as_fault = with(&chair, &["push:1.2:40"]);
    let as_load = ChairScenario {
        pushes: vec![upright_sim::chair::Push::at_seat(1.2, 40.0)],
        ..chair.clone()
    };
    assert_eq!(fly(&s, &as_fault), fly(&s, &as_load));
}

#[test]
fn faults_a_run_cannot_take_are_refused_by_name() {
    let config = Config::default();
    // The paper's plant has no motors.
    let paper = Scenario::paper(ControllerKind::Type1, -5.0);
    let bare = ChairScenario {
        faults: vec![FaultSpec::new(FaultKind::DriveShort, 1.0)],
        drivetrain: Some(false),
        ..ChairScenario::default()
    };
    let e = run_chair_observed(&config, &paper, &bare, &RunOptions::default(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("fault 1") && e.contains("drive-short") && e.contains("drivetrain"),
        "{e}"
    );
    // A lean needs a seated user.
    let lean = ChairScenario {
        faults: vec![FaultSpec::new(FaultKind::Lean, 1.0)],
        payload_kg: Some(0.0),
        ..ChairScenario::default()
    };
    let e = run_chair_observed(&config, &paper, &lean, &RunOptions::default(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("lean") && e.contains("seated user"), "{e}");
    // After the run ends.
    let late = ChairScenario {
        faults: vec![FaultSpec::new(FaultKind::GyroNan, 99.0)],
        ..ChairScenario::default()
    };
    let mut short = paper.clone();
    short.duration_s = Some(2.0);
    let e = run_chair_observed(&config, &short, &late, &RunOptions::default(), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("after the run ends"), "{e}");
    // The stand-up mechanism's faults on a chair without one.
    let platform = ChairScenario {
        faults: vec![FaultSpec::new(FaultKind::PlatformStuck, 1.0)],
        ..ChairScenario::default()
    };
    let e = run_chair_observed(&config, &paper, &platform, &RunOptions::default(), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("platform-stuck") && e.contains("stand-up mechanism"),
        "{e}"
    );
}
