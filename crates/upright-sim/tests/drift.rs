//! Why the paper's controllers roll away on a real floor, checked against a derivation.
//!
//! The paper's displacement FLS feeds back the wheel's speed only (ΔZ = z(k) − z(k−1) and Ż),
//! with the sign of the motion, as every balancing controller must; there is no position term.
//! Take an ideal force source at the axle (no motor reaction torque) on a floor with Coulomb
//! rolling resistance `F_rr = C_rr m g`. At a steady speed `v` nothing accelerates, so the body
//! carries no gravity torque (θ = 0, hence U_θ = 0) and the axle force balances the
//! resistance: `U_Z(v) = F_rr sgn v`. Below `v*`, where `U_Z(v*) = F_rr`, the resistance beats
//! the controller's push, the chair leans into its motion and speeds up; above it, it slows:
//! once moving (here from a 0.5° start; on the chair, noise and the floor's roughness do it)
//! the chair settles at `v*` and the rolling resistance itself keeps it rolling. (At exactly
//! v = 0 the smoothed Coulomb law is a steep viscous drag, so a chair started within a hair of
//! upright can stay put.) With the motors on the body a lean `θ*` carries part of the
//! resistance and `v*` is lower. A controller with position feedback (LQR) has no such speed
//! and stays put.
//!
//! The tests find `v*` from the controller's own output, by bisection on a steady ramp of z —
//! an input-output calculation, no plant — and compare it with 60 s runs of the nonlinear
//! chair on a flat carpet with true states.

use upright_control::{BalanceController, Measurement};
use upright_plant::FloorPreset;
use upright_sim::scenario::{run_chair, ChairScenario, Scenario};
use upright_sim::{Config, ControllerKind};

/// The controller's whole output at a steady speed `v` (m/s) and a steady lean `theta` (rad).
fn force_at(controller: &mut dyn BalanceController<f64>, theta: f64, v: f64, dt: f64) -> f64 {
    let mut out = 0.0;
    for k in 0..3 {
        let m = Measurement {
            theta,
            theta_dot: 0.0,
            z: v * dt * k as f64,
            z_dot: v,
        };
        out = controller.step(&m).force;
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

/// The speed at which the controller, at the steady lean `theta`, pushes with `force`
/// (bisection on an output monotone in the speed).
fn speed_for_force(config: &Config, kind: ControllerKind, theta: f64, force: f64) -> f64 {
    let dt = config.simulation.control_dt_s;
    let (mut lo, mut hi) = (0.0, 2.0);
    assert!(force_at(controller(config, kind).as_mut(), theta, hi, dt) > force);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if force_at(controller(config, kind).as_mut(), theta, mid, dt) < force {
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

/// A 60 s run on a flat carpet from 0.5° with true states; the mean speed, lean and force
/// over the last 20 s.
fn steady_drift(config: &Config, kind: ControllerKind, drivetrain: bool) -> (f64, f64, f64) {
    let mut scenario = Scenario::paper(kind, 0.5);
    scenario.duration_s = Some(60.0);
    let chair = ChairScenario {
        floor: Some(FloorPreset::Carpet),
        drivetrain: Some(drivetrain),
        ..ChairScenario::default()
    };
    let r = run_chair(config, &scenario, &chair).unwrap();
    assert!(r.metrics.time_to_fall_s.is_none(), "{kind:?} fell");
    let last = (20.0 / config.simulation.control_dt_s) as usize;
    let tail = r.series.z_dot_m_s.len() - last;
    (
        mean(&r.series.z_dot_m_s[tail..]),
        mean(&r.series.theta_rad[tail..]),
        mean(&r.series.u_n[tail..]),
    )
}

fn flat_carpet() -> Config {
    let mut config = Config::default();
    // A carpet without its roughness, so the speed is steady, at the high end of carpet's
    // published rolling resistance (0.0218; the preset is the low end, 0.0116), where the
    // drift is fastest and the derivation's small-speed errors matter least.
    config.floor.roughness_gd_n0_m3 = Some(1e-30);
    config.floor.rolling_resistance = Some(0.0218);
    config
}

/// Carpet's rolling resistance on the empty chair, `C_rr (m1 + m2) g` (N), with the chair's
/// parameters.
fn carpet_resistance_n(config: &Config) -> (upright_plant::WheelchairParams<f64>, f64) {
    let p = config.wheelchair_params().unwrap();
    let crr = config
        .floor
        .rolling_resistance
        .unwrap_or(FloorPreset::Carpet.floor::<f64>().rolling_resistance);
    (p, crr * (p.m1 + p.m2) * p.g)
}

#[test]
fn rolling_resistance_keeps_the_paper_controllers_rolling_at_the_derived_speed() {
    let config = flat_carpet();
    let (_, f_rr) = carpet_resistance_n(&config);
    // An ideal force source at the axle: no torque on the body, so no lean at a steady speed,
    // and U_Z(v*) = F_rr.
    for kind in [ControllerKind::Type1, ControllerKind::Type2] {
        let v_star = speed_for_force(&config, kind, 0.0, f_rr);
        let (v, theta, u) = steady_drift(&config, kind, false);
        eprintln!("{kind:?}, force source: v* = {v_star:.4} m/s derived, {v:.4} simulated; force {u:.3} N, F_rr {f_rr:.3} N");
        assert!(
            (v.abs() - v_star).abs() < 0.005 * v_star,
            "{kind:?}: rolls at {v} m/s, derived {v_star} m/s"
        );
        assert!(
            (u.abs() - f_rr).abs() < 0.01 * f_rr && u.signum() == v.signum(),
            "{kind:?}: mean force {u} N against F_rr = {f_rr} N"
        );
        assert!(theta.abs() < 1e-3, "{kind:?}: leans {theta} rad");
        assert!(v_star > 0.05, "{kind:?}: v* = {v_star}: a visible drift");
    }
}

#[test]
fn with_the_motors_on_the_body_a_lean_carries_part_of_the_resistance() {
    // The chair as built: the motors' reaction torque acts on the body, so at a steady speed
    // the body leans until gravity balances the drive torque, m2 g l2 sin θ* = F_rr r, and the
    // controller pushes F_rr from that lean and the speed together: U(θ*, v*) = F_rr.
    let config = flat_carpet();
    let (p, f_rr) = carpet_resistance_n(&config);
    let theta_star = (f_rr * p.l1 / (p.m2 * p.g * p.l2)).asin();
    let v_star = speed_for_force(&config, ControllerKind::Type1, theta_star, f_rr);
    let (v, theta, u) = steady_drift(&config, ControllerKind::Type1, true);
    eprintln!("Type1, motors on the body: θ* = {theta_star:.5} rad derived, {theta:.5} simulated; v* = {v_star:.4} m/s derived, {v:.4} simulated; force {u:.3} N");
    assert!(
        (theta - theta_star).abs() < 0.05 * theta_star,
        "θ = {theta}, θ* = {theta_star}"
    );
    assert!(
        (u - f_rr).abs() < 0.02 * f_rr,
        "mean force {u} N against F_rr = {f_rr} N"
    );
    // Here the speed is not steady: it wanders by about ±25 % (the pitch rate wanders with it,
    // and the angle FLS is not additive in θ and θ̇), so the mean speed sits below the
    // mean-field v* (0.070 against 0.091 m/s when this was written) — same order, never above.
    assert!(v > 0.5 * v_star && v < v_star, "v = {v}, v* = {v_star}");
    // The lean carries part of the resistance, so the chair rolls slower than on a force source.
    assert!(v_star < 0.6 * speed_for_force(&config, ControllerKind::Type1, 0.0, f_rr));
}

#[test]
fn position_feedback_removes_the_rolling_speed() {
    let config = flat_carpet();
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
