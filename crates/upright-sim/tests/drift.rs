//! Why the paper's controllers roll away on a real floor, checked against a derivation.
//!
//! The paper's displacement FLS feeds back the wheel's speed only (ΔZ = z(k) − z(k−1) and Ż),
//! with the sign of the motion, as every balancing controller must; there is no position term.
//! Take an ideal force source at the axle (no motor reaction torque) on a floor with Coulomb
//! rolling resistance `F_rr = C_rr m g`. At a steady speed `v` nothing accelerates, so the body
//! carries no gravity torque (θ = 0, hence U_θ = 0) and the axle force balances the
//! resistance: `U_Z(v) = F_rr sgn v`. Near v = 0 the resistance beats the controller's push
//! (`U_Z(v) < F_rr`), the chair leans into its motion and speeds up, so standing still is
//! unstable and the chair settles at the speed `v*` with `U_Z(v*) = F_rr`: the rolling
//! resistance itself keeps it rolling. A controller with position feedback (LQR) has no such
//! speed and stays put.
//!
//! The test finds `v*` from the controller's own displacement output, by bisection on a
//! steady ramp of z — an input-output calculation, no plant — and compares it and the force
//! balance with a 60 s run of the nonlinear chair on carpet with true states.

use upright_control::{BalanceController, Measurement};
use upright_plant::FloorPreset;
use upright_sim::scenario::{run_chair, ChairScenario, Scenario};
use upright_sim::{Config, ControllerKind};

/// The displacement part of the controller's output at a steady speed `v` (m/s).
fn u_z_at_speed(controller: &mut dyn BalanceController<f64>, v: f64, dt: f64) -> f64 {
    let mut out = 0.0;
    for k in 0..3 {
        let m = Measurement {
            theta: 0.0,
            theta_dot: 0.0,
            z: v * dt * k as f64,
            z_dot: v,
        };
        out = controller.step(&m).u_z;
    }
    out
}

fn controller(config: &Config, kind: ControllerKind) -> Box<dyn BalanceController<f64>> {
    match kind {
        ControllerKind::Type1 => Box::new(config.type1_design().unwrap().type1().unwrap()),
        ControllerKind::Type2 => Box::new(
            config
                .type2_design()
                .unwrap()
                .type2(config.type2_reducer().unwrap())
                .unwrap(),
        ),
        _ => unreachable!(),
    }
}

/// The speed at which the displacement output equals `force` (bisection on a monotone output).
fn speed_for_force(config: &Config, kind: ControllerKind, force: f64) -> f64 {
    let dt = config.simulation.control_dt_s;
    let (mut lo, mut hi) = (0.0, 2.0);
    assert!(u_z_at_speed(controller(config, kind).as_mut(), hi, dt) > force);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if u_z_at_speed(controller(config, kind).as_mut(), mid, dt) < force {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn rolling_resistance_keeps_the_paper_controllers_rolling_at_the_derived_speed() {
    let mut config = Config::default();
    // A flat carpet: its rolling resistance without its roughness, so the speed is steady.
    config.floor.roughness_gd_n0_m3 = Some(1e-30);
    let p = config.wheelchair_params().unwrap();
    let crr = FloorPreset::Carpet.floor::<f64>().rolling_resistance;
    let f_rr = crr * (p.m1 + p.m2) * p.g;
    for kind in [ControllerKind::Type1, ControllerKind::Type2] {
        let v_star = speed_for_force(&config, kind, f_rr);
        let mut scenario = Scenario::paper(kind, 0.5);
        scenario.duration_s = Some(60.0);
        let chair = ChairScenario {
            floor: Some(FloorPreset::Carpet),
            drivetrain: Some(false),
            ..ChairScenario::default()
        };
        let r = run_chair(&config, &scenario, &chair).unwrap();
        assert!(r.metrics.time_to_fall_s.is_none());
        let tail = r.series.z_dot_m_s.len() - 20_000; // the last 20 s
        let v = mean(&r.series.z_dot_m_s[tail..]);
        let u = mean(&r.series.u_n[tail..]);
        let theta = mean(&r.series.theta_rad[tail..]);
        eprintln!("{kind:?}: v* = {v_star:.4} m/s derived, {v:.4} simulated; force {u:.3} N, F_rr {f_rr:.3} N");
        assert!(
            (v.abs() - v_star).abs() < 0.02 * v_star,
            "{kind:?}: rolls at {v} m/s, derived {v_star} m/s"
        );
        assert!(
            (u.abs() - f_rr).abs() < 0.01 * f_rr && u.signum() == v.signum(),
            "{kind:?}: mean force {u} N against F_rr = {f_rr} N"
        );
        assert!(theta.abs() < 1e-3, "{kind:?}: leans {theta} rad");
        assert!(v_star > 0.05, "{kind:?}: v* = {v_star}: a visible drift");
    }
    // Position feedback removes the rolling speed.
    let mut scenario = Scenario::paper(ControllerKind::Lqr, 0.5);
    scenario.duration_s = Some(60.0);
    let chair = ChairScenario {
        floor: Some(FloorPreset::Carpet),
        drivetrain: Some(false),
        ..ChairScenario::default()
    };
    let r = run_chair(&config, &scenario, &chair).unwrap();
    let z_end = *r.series.z_m.last().unwrap();
    assert!(z_end.abs() < 0.5, "LQR ends {z_end} m away");
}
