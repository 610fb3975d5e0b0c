//! The wheelchair balancing on its two rear wheels, as equations of motion.
//!
//! `upright-plant` owns the paper's two-link model (wheels = link 1, chair + payload = link 2):
//! its physical parameters and their validation, the nonlinear equations of motion (paper Eqs.
//! 6–7, re-derived from the Lagrangian in docs/model.md §2) with their energy and horizontal momentum, the
//! linearisation about upright (Eq. 10, `K1..K4`), and their discretisations — fourth-order
//! Runge–Kutta for the nonlinear model and the exact zero-order-hold matrices, in closed form, for
//! the linear one — behind one [`Plant`] stepping interface so a simulator can swap them; on top
//! of it the chair as built ([`ChairPlant`]: drivetrain, floors, payload) and, optionally, its
//! stand-up mechanism ([`stand`]: the sliding platform, casters, anti-tip wheels). It is
//! `no_std`, allocation-free and generic over [`upright_num::Real`] so the same code runs on a
//! host in `f64` and on a microcontroller in `f32`. It must not depend on files, threads, a
//! clock, `std`, or any controller, estimator or sensor model: those crates call into this one,
//! never the reverse.
//!
//! ```
//! use upright_plant::{NonlinearPlant, Plant, State, WheelchairParams};
//!
//! let start = State::new(-5f64.to_radians(), 0.0, 0.0, 0.0);
//! let mut chair = NonlinearPlant::new(WheelchairParams::paper(), start)?.with_force_limit(Some(200.0));
//! let applied = chair.step(-500.0, 1e-3); // 1 kHz, force saturated to the limit
//! assert_eq!(applied, -200.0);
//! let (theta_ddot, z_ddot) = chair.accelerations();
//! # assert!(theta_ddot.is_finite() && z_ddot.is_finite());
//! # Ok::<(), upright_plant::ParamError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
// A control step must not panic: no indexing, unwrap or panic outside code marked as design
// time (`#[allow]`ed there, with the reason).
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]
#![warn(missing_docs)]

mod chair;
mod drivetrain;
mod floor;
mod linear;
mod nonlinear;
mod params;
mod payload;
mod plant;
pub mod stand;
mod stand_dynamics;
mod state;

pub use chair::{ChairOutput, ChairPlant, ChairState, Command, Disturbance, MIN_PHYSICAL_SUBSTEPS};
pub use drivetrain::{BatteryParams, DriveOutput, Drivetrain, MotorParams, ParkingBrake};
pub use floor::{Burckhardt, Floor, FloorPreset, RoughnessSpec, Traction};
pub use linear::{zoh, DiscreteLinear, LinearModel, LinearPlant};
pub use nonlinear::{rk4_step, NonlinearModel, NonlinearPlant};
pub use params::{LinearCoefficients, ParamError, ParamErrorReason, WheelchairParams};
pub use payload::{Payload, ISO7176_11_MASSES_KG, SEAT_HEIGHT_ABOVE_AXLE_M};
pub use plant::{saturate, Plant, Saturated};
pub use stand::{
    AntiTipParams, BodySplit, CasterLift, CasterParams, ContactWheel, LeadScrew, PlatformDrive,
    PlatformMotor, PlatformParams, StandCommand, StandModel, StandOutput, StandParams, StandState,
};
pub use stand_dynamics::MAX_STAND_SUBSTEPS;
pub use state::State;
