//! The motors' spring-applied parking brakes: a friction torque between the wheels and the
//! chair that opposes their relative rate, never adds energy and is zero while released.

use upright_plant::{Drivetrain, ParkingBrake};

#[test]
fn the_parking_brake_opposes_the_wheel_and_only_takes_energy_out() {
    let b = ParkingBrake {
        engaged: true,
        ..ParkingBrake::WHEELCHAIR
    };
    for k in -400..=400 {
        let w = f64::from(k) * 0.01;
        let t = b.torque(w);
        // Power into the wheel, τ ω, is never positive; the torque never exceeds the holding
        // torque, and is the whole of it beyond the slip speed.
        assert!(t * w <= 0.0, "{w}: {t}");
        assert!(t.abs() <= b.holding_torque_n_m);
        if w.abs() >= b.slip_rad_s {
            assert_eq!(t.abs(), b.holding_torque_n_m);
        }
    }
    // Released it does nothing, and the drive's torque is the motors' alone; applied it adds
    // its own torque and changes no current.
    let d = Drivetrain::<f64>::WHEELCHAIR;
    assert!(!d.parking_brake.engaged);
    assert_eq!(d.parking_brake.torque(3.0), 0.0);
    let mut braked = d;
    braked.parking_brake.engaged = true;
    let (free, held) = (d.output(0.3, 1.0, 1.0), braked.output(0.3, 1.0, 1.0));
    let expected = -ParkingBrake::WHEELCHAIR.holding_torque_n_m * 1.0 / 2.0;
    assert!((held.wheel_torque - free.wheel_torque - expected).abs() < 1e-12);
    assert_eq!(free.motor_current, held.motor_current);
}
