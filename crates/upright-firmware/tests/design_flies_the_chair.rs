//! The firmware's [`DesignLoop`] flying the simulated chair as built (drivetrain, floor,
//! seated user, the chair's sensors), in `f64` and in `f32` as on the Cortex-M4F.
//!
//! The rig below is the board: it reads the simulator's sensor models in the same order and
//! with the same random draws as `upright simulate --controller upright --estimator upright
//! --sensors chair`, hands the readings to the loop as a board would (`f32` values with sample
//! counters, encoder counts and counts/s), and turns the loop's force into a duty as the
//! simulator's firmware does (back-EMF and bus voltage). So the simulated design and the
//! firmware's should fly the same chair the same way, which the first test checks; the others
//! check that the firmware's own loop keeps the design's results.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use upright_estimation::dual_range_rate;
use upright_firmware::calibrated::{
    design_drive_params, design_loop_config, upright_controller, upright_filter,
};
use upright_firmware::{
    DesignLoop, DesignLoopConfig, DriveModel, EncoderReading, NoSupervisor, Reading, Readings,
    DUTY_FULL_SCALE,
};
use upright_num::Real;
use upright_plant::{ChairPlant, Command, FloorPreset, Plant, State};
use upright_sim::chair::{self as chair_io, ChairInputs, FloorProfile, Push};
use upright_sim::scenario::{
    run_chair_with, ChairScenario, ControllerKind, EstimatorKind, PlantKind, RunOptions, Scenario,
    SensorKind,
};
use upright_sim::sensors::{ChairSensorState, ChairSensors};
use upright_sim::Config;

struct Flight {
    theta: Vec<f64>,
    z: Vec<f64>,
    fell_at: Option<f64>,
    faults: usize,
}

struct Case {
    floor: FloorPreset,
    payload_kg: f64,
    pushes: Vec<Push>,
    theta0_deg: f64,
    seconds: f64,
    seed: u64,
    /// Sensor dropouts: (start s, length s, which) — the board's read fails meanwhile.
    dropouts: Vec<(f64, f64, Sensor)>,
}

/// A sensor the rig can drop.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Sensor {
    Gyro,
    Encoder,
    Accelerometer,
}

fn chair_scenario(c: &Case) -> ChairScenario {
    ChairScenario {
        floor: Some(c.floor),
        drivetrain: Some(true),
        payload_kg: Some(c.payload_kg),
        pushes: c.pushes.clone(),
        lean: None,
        floor_seed: None,
    }
}

/// The simulator's own run of the design.
fn simulated(c: &Case) -> Flight {
    simulated_as(c, Flies::Upright)
}

/// The simulator's own run of a design.
fn simulated_as(c: &Case, flies: Flies) -> Flight {
    let config = Config::default();
    let (controller, estimator) = match flies {
        Flies::Upright => (ControllerKind::Upright, EstimatorKind::Upright),
        Flies::PaperType1 => (ControllerKind::Type1, EstimatorKind::KfAdaptive),
    };
    let scenario = Scenario {
        controller,
        reducer: None,
        plant: PlantKind::Nonlinear,
        estimator,
        sensors: SensorKind::Chair,
        theta0_rad: c.theta0_deg.to_radians(),
        duration_s: Some(c.seconds),
        seed: c.seed,
        stop_at_fall: true,
    };
    let run = run_chair_with(
        &config,
        &scenario,
        &chair_scenario(c),
        &RunOptions::default(),
    )
    .unwrap();
    Flight {
        theta: run.result.series.theta_rad.clone(),
        z: run.result.series.z_m.clone(),
        fell_at: run.time_to_fall_s,
        faults: run.result.faults,
    }
}

/// Which design the firmware flies.
#[derive(Clone, Copy, PartialEq)]
enum Flies {
    /// The improved design: its filter and controller, both gyro outputs, the speed limit.
    Upright,
    /// The paper's type-1 controller with its Table-4 filter, the amplified gyro output only,
    /// no speed limit: what the simulator's `type1` with `kf-adaptive` does with the chair's
    /// sensors.
    PaperType1,
}

/// Who turns the loop's force into the motors' duty.
#[derive(Clone, Copy, PartialEq)]
enum DutyBy {
    /// The rig, with the simulator's firmware code (`Drivetrain::force_to_duty`): the same duty
    /// as the simulated design, to compare the two.
    Simulator,
    /// The loop itself, through its `DriveModel` and the bus voltage it was given: what a
    /// board sends to the H-bridge.
    Firmware,
}

/// The firmware's loop for the improved design in precision `T` on the same chair.
fn flown<T: Real>(c: &Case, duty_by: DutyBy) -> Flight {
    let fw = DesignLoop::new(
        &design_loop_config(),
        upright_filter::<T>().unwrap(),
        upright_controller::<T>(),
        NoSupervisor,
    )
    .unwrap();
    fly(c, fw, Flies::Upright, duty_by)
}

/// The rig flying loop `fw` (design `flies`) on the chair of `c`.
fn fly<T: Real, F, C>(
    c: &Case,
    mut fw: DesignLoop<T, F, C>,
    flies: Flies,
    duty_by: DutyBy,
) -> Flight
where
    F: upright_estimation::TiltEstimator<T>,
    C: upright_control::BalanceController<T>,
{
    let config = Config::default();
    let params = config.wheelchair_params().unwrap();
    let dt = config.simulation.control_dt_s;
    let chair = chair_scenario(c);
    let floor = chair_io::floor_from(c.floor, &config.floor);
    let profile = match &floor.roughness {
        Some(spec) if spec.gd_n0_m3 > 0.0 => FloorProfile::generate(
            spec,
            config.floor.profile_length_m,
            chair.profile_seed(c.seed),
        ),
        _ => FloorProfile::flat(),
    };
    let payload = chair_io::payload_from(c.payload_kg, &config.user);
    let initial = State {
        theta: c.theta0_deg.to_radians(),
        ..State::default()
    };
    let mut plant: ChairPlant<f64> = chair_io::build_chair(
        params,
        &payload,
        Some(chair_io::drivetrain_from(&config.drivetrain)),
        floor,
        initial,
    )
    .unwrap()
    .with_substeps(config.plant.rk4_substeps)
    .with_soc(config.drivetrain.initial_soc);
    let inputs = ChairInputs {
        profile,
        pushes: c.pushes.clone(),
        lean: None,
    };
    let drivetrain = *plant.drivetrain().unwrap();

    // The board's sensors, drawn as the simulator draws them (its start-up reading included).
    let mut rng = ChaCha8Rng::seed_from_u64(c.seed);
    let model = ChairSensors::as_built(config.drivetrain.gear_ratio);
    let mut sensors = ChairSensorState::draw(model, &mut rng);
    let _ = sensors.gyro(&mut rng, 0.0, 0.0);
    let first = sensors.accel_angle(&mut rng, initial.theta, 0.0, 0.0, 0.0, 0.0, params.g);

    if duty_by == DutyBy::Firmware {
        fw = fw.with_drive(DriveModel::new(&design_drive_params()).unwrap());
    }
    // As the simulator does, and a board that reads the tilt once before releasing the chair.
    assert!(fw.start_from(T::from_f64(first as f32 as f64)));

    let enc = model.encoder;
    let window = enc.velocity_window;
    let relative_wheel = |p: &ChairPlant<f64>| p.chair_state().wheel_angle - p.state().theta;
    let zero = relative_wheel(&plant);
    let mut counts = vec![0i64; window];
    let mut accelerations = (0.0, 0.0);
    let mut flight = Flight {
        theta: Vec::new(),
        z: Vec::new(),
        fell_at: None,
        faults: 0,
    };
    let steps = (c.seconds / dt).round() as usize;
    let fall = config.simulation.fall_angle_deg.to_radians();
    for k in 0..=steps {
        let s = plant.state();
        let t = k as f64 * dt;
        flight.theta.push(s.theta);
        flight.z.push(s.z);
        if s.theta.abs() > fall {
            flight.fell_at = Some(t);
            break;
        }
        let (four_x, out) = sensors.gyro_outputs(&mut rng, s.theta_dot, dt);
        let gyro = match flies {
            Flies::Upright => dual_range_rate(four_x, out, model.gyro.channel.range),
            Flies::PaperType1 => four_x,
        };
        let tilt = fw.filter_due().then(|| {
            sensors.accel_angle(
                &mut rng,
                s.theta,
                s.theta_dot,
                accelerations.0,
                accelerations.1,
                plant.output().floor_vertical_acceleration,
                params.g,
            )
        });
        let count = enc.count(relative_wheel(&plant) - zero);
        let old = counts[k % window];
        counts[k % window] = count;
        let span = k.min(window) as f64 * dt;
        let counts_per_s = if k == 0 {
            0
        } else {
            ((count - old) as f64 / span).round() as i32
        };
        // The bus voltage through a 1:10 divider on the ADC (the open-circuit voltage before
        // the first step), as the simulator's firmware reads it.
        let bus = plant.output().drive.bus_voltage;
        let bus = if bus > 0.0 {
            10.0 * model.adc.quantise(0.1 * bus)
        } else {
            drivetrain.battery.ocv(config.drivetrain.initial_soc)
        };
        let sequence = k as u32;
        let dropped = |which: Sensor| {
            c.dropouts
                .iter()
                .any(|&(start, len, w)| w == which && t >= start && t < start + len)
        };
        let mut readings = Readings {
            gyro: Some(Reading {
                value: gyro as f32,
                sequence,
            }),
            tilt: tilt.map(|v| Reading {
                value: v as f32,
                sequence,
            }),
            encoder: Some(EncoderReading {
                position_counts: count as i32,
                velocity_counts_per_s: counts_per_s,
            }),
            bus_voltage: Some(Reading {
                value: bus as f32,
                sequence,
            }),
        };
        if dropped(Sensor::Gyro) {
            readings.gyro = None;
        }
        if dropped(Sensor::Encoder) {
            readings.encoder = None;
        }
        if dropped(Sensor::Accelerometer) {
            readings.tilt = None;
        }
        let out = fw.step(&readings);
        if out.fault.is_some() {
            flight.faults += 1;
        }
        // The duty as the simulator's firmware makes it: the wheel's rate relative to the
        // chair from the encoder, the bus voltage read through a 1:10 divider.
        let rel = (counts[k % window] - counts[(k + 1) % window]) as f64 * enc.rad_per_count()
            / ((k.min(window - 1)).max(1) as f64 * dt);
        let duty = match duty_by {
            DutyBy::Simulator => drivetrain.force_to_duty(out.force.to_f64(), rel, bus, params.l1),
            DutyBy::Firmware => f64::from(out.duty) / f64::from(DUTY_FULL_SCALE),
        };
        let d = inputs.at(t, dt, s.z);
        plant.step_with(Command::Duty(duty), &d, dt);
        accelerations = plant.accelerations();
    }
    flight
}

/// The largest |θ| (degrees) over the flight's last second (1 000 control periods).
fn last_second_worst_deg(f: &Flight) -> f64 {
    let tail = &f.theta[f.theta.len().saturating_sub(1000)..];
    tail.iter().fold(0.0f64, |m, t| m.max(t.abs())).to_degrees()
}

fn max_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_firmware_flies_the_chair_as_the_simulated_design_does() {
    // A 100 kg user on tile, released at 5°, pushed with 20 N·s at the seat after 5 s.
    let case = Case {
        floor: FloorPreset::Tile,
        payload_kg: 100.0,
        pushes: vec![Push::at_seat(5.0, 20.0)],
        theta0_deg: 5.0,
        seconds: 20.0,
        seed: 3,
        dropouts: Vec::new(),
    };
    let sim = simulated(&case);
    let fw = flown::<f64>(&case, DutyBy::Simulator);
    assert_eq!(sim.fell_at, None);
    assert_eq!(fw.fell_at, None);
    assert_eq!((sim.faults, fw.faults), (0, 0));
    assert_eq!(sim.theta.len(), fw.theta.len());
    // The same draws and sums, so the two agree to rounding at first: the firmware takes its
    // readings as f32 and the encoder speed in whole counts/s (with the simulator's readings
    // rounded the same way, measured: no pitch gap above 1e-9 rad for 181 periods; as it is,
    // 38 periods, and 3.1e-5 rad at most over the first 100). Once a rounding-sized difference
    // tips an ADC or encoder count the other way, the two runs see partly different
    // quantisation, like two draws of it: measured at most 0.45° and 0.022 m apart over the
    // 20 s, the largest gap during the catch from 5°.
    let early = max_gap(&sim.theta[..100], &fw.theta[..100]);
    assert!(early < 1e-4, "{early:e} rad apart within 0.1 s");
    let dtheta = max_gap(&sim.theta, &fw.theta).to_degrees();
    let dz = max_gap(&sim.z, &fw.z);
    assert!(dtheta < 1.0, "pitch differs by up to {dtheta:.3}°");
    assert!(dz < 0.05, "displacement differs by up to {dz:.4} m");
}

#[test]
fn the_paper_s_design_on_motor_encoders_is_the_simulator_s_too() {
    // The same loop with the paper's filter (Table-4 schedule) and type-1 controller and no
    // speed limit flies the chair as the simulator's `type1` / `kf-adaptive` with the chair's
    // sensors does: the empty chair on cement, released at −5°.
    let case = Case {
        floor: FloorPreset::Cement,
        payload_kg: 0.0,
        pushes: Vec::new(),
        theta0_deg: -5.0,
        seconds: 20.0,
        seed: 2,
        dropouts: Vec::new(),
    };
    let config = DesignLoopConfig {
        speed_change_limit_m_s2: None,
        ..design_loop_config()
    };
    let fw = DesignLoop::new(
        &config,
        upright_firmware::calibrated::kalman::<f64>().unwrap(),
        upright_firmware::calibrated::type1_design()
            .type1()
            .unwrap(),
        NoSupervisor,
    )
    .unwrap();
    let sim = simulated_as(&case, Flies::PaperType1);
    let flight = fly(&case, fw, Flies::PaperType1, DutyBy::Simulator);
    assert_eq!((sim.fell_at, flight.fell_at), (None, None));
    assert_eq!((sim.faults, flight.faults), (0, 0));
    let early = max_gap(&sim.theta[..100], &flight.theta[..100]);
    let dtheta = max_gap(&sim.theta, &flight.theta).to_degrees();
    let dz = max_gap(&sim.z, &flight.z);
    // Measured: 2.0e-10 rad over the first 100 periods (only the readings' f32 rounding
    // differs; no compensation amplifies it), 0.21° and 0.035 m over the 20 s.
    assert!(early < 1e-8, "{early:e} rad apart within 0.1 s");
    assert!(dtheta < 1.0, "pitch differs by up to {dtheta:.3}°");
    assert!(dz < 0.05, "displacement differs by up to {dz:.4} m");
}

#[test]
fn the_firmware_s_drive_model_is_the_simulator_s_inversion_and_the_plant_gives_the_force() {
    let config = Config::default();
    let drivetrain = chair_io::drivetrain_from(&config.drivetrain);
    let model = DriveModel::<f64>::new(&design_drive_params()).unwrap();
    let r = config.plant.l1_m;
    let mut stiff = drivetrain;
    stiff.battery.internal_resistance = 0.0;
    // The state of charge whose open-circuit voltage is `bus` (the table is linear between
    // 23.2 V and 25.2 V on two blocks).
    let soc_at = |bus: f64| {
        let mut lo = 0.0;
        let mut hi = 1.0;
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if stiff.battery.ocv(mid) < bus {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let mut worst = 0.0f64;
    for i in 0..=40 {
        let force = -800.0 + 40.0 * i as f64;
        for j in 0..=20 {
            let rate = -12.0 + 1.2 * j as f64;
            for bus in [23.5, 24.4, 25.2] {
                let ours = model.duty(force, rate, bus);
                let theirs = drivetrain.force_to_duty(force, rate, bus, r);
                assert_eq!(ours, theirs, "F {force} N, ω {rate} rad/s, {bus} V");
                // And the plant's forward model gives the force back wherever neither the duty
                // nor the current limit binds, on a battery without internal resistance (the
                // inversion, as firmware, neglects the drop its own current causes).
                let m = &drivetrain.motor;
                let eta = if force * rate >= 0.0 {
                    m.efficiency
                } else {
                    1.0 / m.efficiency
                };
                let current = force * r / (2.0 * m.gear_ratio * m.torque_constant * eta);
                if ours.abs() < 0.999 && current.abs() < m.current_limit {
                    let out = stiff.output(ours, rate, soc_at(bus));
                    worst = worst.max((out.wheel_torque / r - force).abs());
                }
            }
        }
    }
    assert!(worst < 1e-6, "{worst} N");
}

#[test]
fn the_f32_firmware_balances_every_iso_payload_on_every_floor_and_takes_the_push() {
    for (i, floor) in [FloorPreset::Carpet, FloorPreset::Cement, FloorPreset::Tile]
        .into_iter()
        .enumerate()
    {
        for (j, payload_kg) in [0.0, 25.0, 50.0, 75.0, 100.0].into_iter().enumerate() {
            let case = Case {
                floor,
                payload_kg,
                pushes: vec![Push::at_seat(3.0, 20.0), Push::at_seat(8.0, -20.0)],
                theta0_deg: -5.0,
                seconds: 15.0,
                seed: 10 + (5 * i + j) as u64,
                dropouts: Vec::new(),
            };
            let fw = flown::<f32>(&case, DutyBy::Firmware);
            let name = format!("{} at {payload_kg} kg", floor.name());
            assert_eq!(fw.fell_at, None, "{name}");
            assert_eq!(fw.faults, 0, "{name}");
            // Recovered: upright and back near its start by the end.
            let last = fw.theta.len() - 1;
            let worst = last_second_worst_deg(&fw);
            assert!(worst < 2.0, "{name}: {worst:.2}° in the last second");
            assert!(
                fw.z[last].abs() < 0.3,
                "{name}: ended {:.3} m away",
                fw.z[last]
            );
        }
    }
}

#[test]
fn the_firmware_recovers_a_30_degree_start_on_tile_with_no_user() {
    // The start that the design's wide gyro output and slip-limited wheel speed made
    // recoverable (simulator: `the_design_recovers_starts_up_to_30_degrees...`).
    for theta0_deg in [30.0, -30.0] {
        let case = Case {
            floor: FloorPreset::Tile,
            payload_kg: 0.0,
            pushes: Vec::new(),
            theta0_deg,
            seconds: 10.0,
            seed: 1,
            dropouts: Vec::new(),
        };
        let fw = flown::<f32>(&case, DutyBy::Firmware);
        assert_eq!(fw.fell_at, None, "from {theta0_deg}°");
    }
}

#[test]
fn the_f32_firmware_rides_out_sensor_dropouts_in_a_push() {
    // A 100 kg user on tile pushed with 40 N·s, and one sensor's reads failing for a while
    // as the chair catches itself (0.1 s after the push): the gyro or the encoder for 20 ms
    // (the command is 0 N meanwhile), the accelerometer for 2 s (the filter predicts from the
    // gyro).
    for (which, length) in [
        (Sensor::Gyro, 0.02),
        (Sensor::Encoder, 0.02),
        (Sensor::Accelerometer, 2.0),
    ] {
        let case = Case {
            floor: FloorPreset::Tile,
            payload_kg: 100.0,
            pushes: vec![Push::at_seat(3.0, 40.0)],
            theta0_deg: 0.0,
            seconds: 12.0,
            seed: 5,
            dropouts: vec![(3.1, length, which)],
        };
        let fw = flown::<f32>(&case, DutyBy::Firmware);
        let name = format!("{which:?} out for {length} s");
        assert_eq!(fw.fell_at, None, "{name}");
        let expected_faults = if which == Sensor::Accelerometer {
            0
        } else {
            20
        };
        assert_eq!(fw.faults, expected_faults, "{name}");
        let worst = last_second_worst_deg(&fw);
        assert!(worst < 2.0, "{name}: {worst:.2}° in the last second");
    }
}
