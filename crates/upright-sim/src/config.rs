//! The configuration file: every parameter of plant, sensors, estimator and controllers.
//!
//! The embedded default ([`DEFAULT_TOML`], printed by `upright config`) is the single source of
//! the defaults: [`Config::default`] parses it. [`Config::layered`] merges a file holding any
//! subset of the keys, and `key=value` overrides, over it; [`Config::from_toml`] takes a complete
//! document. Loading is strict: unknown keys (and, for a complete document, missing keys) and
//! wrong types are parse errors that name the key and line; NaN, infinities and physically
//! impossible values are rejected by [`Config::validate`] with the key's dotted path.

use serde::{Deserialize, Serialize};
use thiserror::Error;
use upright_control::{DisplacementInput, FlsDesign, PaperDesign};
use upright_estimation::{BiasNoise, CovarianceSchedule};
use upright_fuzzy::{Fou, TNorm, TypeReducer};
use upright_plant::WheelchairParams;

use crate::sensors::{AccelerometerModel, GyroModel, ImuModel};

/// The default configuration, with units and sources in comments.
pub const DEFAULT_TOML: &str = include_str!("default.toml");

/// Why a configuration was rejected.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The TOML did not parse or did not match the schema (the message names key and line).
    #[error("{0}")]
    Parse(String),
    /// A value is out of its physical or numerical range.
    #[error("invalid value for `{key}`: {reason}")]
    Invalid {
        /// Dotted path of the key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A `key=value` override ([`Config::layered`]) names no key, or its value has the wrong
    /// type.
    #[error("`{assignment}`: {message}")]
    Override {
        /// The override as given (cut if long).
        assignment: String,
        /// What is wrong (names the key).
        message: String,
    },
}

/// The heaviest seated user a configuration may hold (kg).
pub const MAX_USER_MASS_KG: f64 = 500.0;

fn invalid(key: &str, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_string(),
        reason: reason.into(),
    }
}

/// `[plant]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PlantConfig {
    pub m1_kg: f64,
    pub m2_kg: f64,
    pub l1_m: f64,
    pub l2_m: f64,
    pub j1_kg_m2: f64,
    pub j2_kg_m2: f64,
    pub g_m_s2: f64,
    pub rk4_substeps: u32,
    pub force_limit_n: f64,
}

/// `[simulation]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SimulationConfig {
    pub control_dt_s: f64,
    pub duration_s: f64,
    pub fall_angle_deg: f64,
}

/// `[sensors]`: the noisy sensor model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SensorConfig {
    pub gyro_noise_std_rad_s: f64,
    pub gyro_bias_rad_s: f64,
    pub accel_noise_std_m_s2: f64,
    pub accel_bias_forward_m_s2: f64,
    pub accel_bias_up_m_s2: f64,
    pub accel_mount_height_m: f64,
    pub accel_specific_force: bool,
}

/// `[estimator]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct EstimatorConfig {
    pub dt_s: f64,
    pub fixed_q: f64,
    pub fixed_r: f64,
    pub schedule_breakpoints_deg_s: [f64; 4],
    pub schedule_q: [f64; 5],
    pub schedule_r: [f64; 5],
    pub bias_q_rate: f64,
    pub bias_q_bias: f64,
    pub bias_r: f64,
}

/// `[typeN.angle]`, `[typeN.displacement]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FlsConfig {
    pub input_gains: [f64; 2],
    pub output_gain_n: f64,
    pub breakpoints: [f64; 2],
    pub levels: [f64; 9],
    pub tnorm: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fou_upper_spread: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fou_lower_spread: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fou_lower_height: Option<[f64; 2]>,
}

/// `[type1]` / `[type2]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FuzzyControllerConfig {
    pub displacement_input: String,
    pub displacement_reference_m: f64,
    pub theta_ref_deg: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reducer: Option<String>,
    pub angle: FlsConfig,
    pub displacement: FlsConfig,
}

/// `[lqr]`
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct LqrConfig {
    pub q_diag: [f64; 4],
    pub r: f64,
}

/// `[drivetrain]`: motors, gearbox, driver and battery (docs/model.md §1; sources in
/// `upright_plant::Drivetrain`'s docs). Absent from a file = the defaults, disabled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct DrivetrainConfig {
    pub enabled: bool,
    pub reaction_torque: bool,
    pub torque_constant_nm_a: f64,
    pub back_emf_v_s_rad: f64,
    pub resistance_ohm: f64,
    pub gear_ratio: f64,
    pub efficiency: f64,
    pub current_limit_a: f64,
    pub motors: u32,
    pub battery_ocv_block_v: [f64; 5],
    pub battery_blocks: u32,
    pub battery_resistance_ohm: f64,
    pub battery_capacity_ah: f64,
    pub initial_soc: f64,
}

impl Default for DrivetrainConfig {
    /// The embedded default's section (the single source of the values).
    fn default() -> Self {
        Config::default().drivetrain
    }
}

/// `[floor]`: the floor preset and optional overrides of its preset values. Absent from a
/// file = the ideal floor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct FloorConfig {
    pub preset: String,
    pub profile_length_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_mu: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_resistance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness_gd_n0_m3: Option<f64>,
    /// ISO 8608 waviness `w` of the roughness spectrum (2 for the standard's classes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness_waviness: Option<f64>,
    /// Lowest spatial frequency of the generated profile, cycles/m (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness_n_min_cycles_m: Option<f64>,
    /// Highest spatial frequency of the generated profile, cycles/m (default 20: the tyre's
    /// enveloping of shorter waves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness_n_max_cycles_m: Option<f64>,
}

impl Default for FloorConfig {
    /// The embedded default's section.
    fn default() -> Self {
        Config::default().floor
    }
}

/// `[user]`: the seated user (ISO 7176-11 dummy geometry unless given). Absent from a file =
/// no user.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct UserConfig {
    pub mass_kg: f64,
    pub seat_height_m: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cog_height_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia_kg_m2: Option<f64>,
}

impl Default for UserConfig {
    /// The embedded default's section.
    fn default() -> Self {
        Config::default().user
    }
}

/// `[upright]`: the improved design: LQR with integral action on z designed
/// on the chair as built, force-aware limits, and the acceleration-compensated two-state tilt
/// filter. Absent from a file = the embedded defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct UprightConfig {
    pub q_diag: [f64; 5],
    pub r: f64,
    pub design_payload_kg: f64,
    pub force_limit_n: f64,
    pub slew_n_per_s: f64,
    pub position_error_limit_m: f64,
    pub integral_limit_m_s: f64,
    pub filter_r_deg2: f64,
    pub filter_q_bias: f64,
    pub filter_tau_s: f64,
}

impl Default for UprightConfig {
    /// The embedded default's section.
    fn default() -> Self {
        Config::default().upright
    }
}

/// `[supervisor]`: the firmware's safety supervisor (`upright_firmware::SafetySupervisor`;
/// each threshold's reasoning in `upright_firmware::calibrated::supervisor_config`, which a
/// test keeps equal to these defaults). Off by default, so the published runs are the
/// controllers' own; on, it replaces the plain force limit as the loop's supervisor, with the
/// run's plant linearised for its envelope (`K1`, `K2`) and the smaller of its
/// `force_limit_n` and `plant.force_limit_n`. Absent from a file = the embedded defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct SupervisorSection {
    pub enabled: bool,
    pub gyro_timeout_s: f64,
    pub encoder_timeout_s: f64,
    pub accel_degraded_s: f64,
    pub gyro_only_max_s: f64,
    pub stuck_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro_frozen_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder_turn_rad: Option<f64>,
    pub gyro_resolution_rad_s: f64,
    pub tilt_resolution_rad: f64,
    pub motion_angle_rad: f64,
    pub innovation_gate_sigma: f64,
    pub innovation_floor_rad: f64,
    pub innovation_degraded_samples: u32,
    pub innovation_land_samples: u32,
    pub disagreement_window_s: f64,
    pub disagreement_rad: f64,
    pub disagreement_land_windows: u32,
    pub envelope_margin: f64,
    pub envelope_s: f64,
    pub force_limit_n: f64,
    pub slew_n_per_s: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub traction_limit_n: Option<f64>,
    pub saturation_degraded_s: f64,
    pub saturation_land_s: f64,
    pub bus_min_plausible_v: f64,
    pub bus_max_plausible_v: f64,
    pub bus_filter_s: f64,
    pub bus_warning_v: f64,
    pub bus_cutoff_v: f64,
    pub bus_hysteresis_v: f64,
    pub low_battery_force_scale: f64,
    pub bus_timeout_s: f64,
    pub controller_timeout_s: f64,
}

impl Default for SupervisorSection {
    /// The embedded default's section.
    fn default() -> Self {
        Config::default().supervisor
    }
}

impl SupervisorSection {
    /// The firmware's configuration for a loop of period `control_dt_s` on a plant linearised
    /// as `θ̈ = k1 θ + k2 u`, with the force limit `force_limit_n` (already the smaller of
    /// this section's and the plant's).
    pub fn firmware(
        &self,
        control_dt_s: f64,
        k1: f64,
        k2: f64,
        force_limit_n: f64,
    ) -> upright_firmware::SupervisorConfig {
        upright_firmware::SupervisorConfig {
            control_dt_s,
            gyro_timeout_s: self.gyro_timeout_s,
            encoder_timeout_s: self.encoder_timeout_s,
            accel_degraded_s: self.accel_degraded_s,
            gyro_only_max_s: self.gyro_only_max_s,
            stuck_s: self.stuck_s,
            gyro_frozen_s: self.gyro_frozen_s,
            encoder_turn_rad: self.encoder_turn_rad,
            gyro_resolution_rad_s: self.gyro_resolution_rad_s,
            tilt_resolution_rad: self.tilt_resolution_rad,
            motion_angle_rad: self.motion_angle_rad,
            innovation_gate_sigma: self.innovation_gate_sigma,
            innovation_floor_rad: self.innovation_floor_rad,
            innovation_degraded_samples: self.innovation_degraded_samples,
            innovation_land_samples: self.innovation_land_samples,
            disagreement_window_s: self.disagreement_window_s,
            disagreement_rad: self.disagreement_rad,
            disagreement_land_windows: self.disagreement_land_windows,
            linear_k1_s2: k1,
            linear_k2_per_kg_m: k2,
            envelope_margin: self.envelope_margin,
            envelope_s: self.envelope_s,
            force_limit_n,
            slew_n_per_s: self.slew_n_per_s,
            traction_limit_n: self.traction_limit_n,
            saturation_degraded_s: self.saturation_degraded_s,
            saturation_land_s: self.saturation_land_s,
            bus_min_plausible_v: self.bus_min_plausible_v,
            bus_max_plausible_v: self.bus_max_plausible_v,
            bus_filter_s: self.bus_filter_s,
            bus_warning_v: self.bus_warning_v,
            bus_cutoff_v: self.bus_cutoff_v,
            bus_hysteresis_v: self.bus_hysteresis_v,
            low_battery_force_scale: self.low_battery_force_scale,
            bus_timeout_s: self.bus_timeout_s,
            controller_timeout_s: self.controller_timeout_s,
        }
    }
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Config {
    pub plant: PlantConfig,
    pub simulation: SimulationConfig,
    pub sensors: SensorConfig,
    pub estimator: EstimatorConfig,
    pub type1: FuzzyControllerConfig,
    pub type2: FuzzyControllerConfig,
    pub lqr: LqrConfig,
    #[serde(default)]
    pub drivetrain: DrivetrainConfig,
    #[serde(default)]
    pub floor: FloorConfig,
    #[serde(default)]
    pub user: UserConfig,
    #[serde(default)]
    pub upright: UprightConfig,
    #[serde(default)]
    pub supervisor: SupervisorSection,
}

impl Default for Config {
    fn default() -> Self {
        // The embedded file is tested to parse and validate.
        Config::from_toml(DEFAULT_TOML)
            .unwrap_or_else(|e| panic!("embedded default configuration is invalid: {e}"))
    }
}

fn finite(key: &str, v: f64) -> Result<f64, ConfigError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(key, "must be a finite number"))
    }
}
fn positive(key: &str, v: f64) -> Result<f64, ConfigError> {
    if finite(key, v)? > 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, format!("must be > 0 (got {v})")))
    }
}
fn non_negative(key: &str, v: f64) -> Result<f64, ConfigError> {
    if finite(key, v)? >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(key, format!("must be >= 0 (got {v})")))
    }
}

/// Parses a reducer name as used in the configuration and on the command line
/// ([`TypeReducer::NAMES`]).
pub fn parse_reducer(name: &str) -> Option<TypeReducer<f64>> {
    name.parse().ok()
}

impl FlsConfig {
    fn design(&self, key: &str, type2: bool) -> Result<FlsDesign<f64>, ConfigError> {
        for (i, &g) in self.input_gains.iter().enumerate() {
            positive(&format!("{key}.input_gains[{i}]"), g)?;
        }
        positive(&format!("{key}.output_gain_n"), self.output_gain_n)?;
        for (i, &b) in self.breakpoints.iter().enumerate() {
            let k = format!("{key}.breakpoints[{i}]");
            if !(finite(&k, b)? > 0.0 && b < 1.0) {
                return Err(invalid(&k, format!("must lie in (0, 1) (got {b})")));
            }
        }
        for (i, &l) in self.levels.iter().enumerate() {
            finite(&format!("{key}.levels[{i}]"), l)?;
        }
        let tnorm = match self.tnorm.as_str() {
            "min" => TNorm::Minimum,
            "product" => TNorm::Product,
            other => {
                return Err(invalid(
                    &format!("{key}.tnorm"),
                    format!("expected \"min\" or \"product\", got \"{other}\""),
                ))
            }
        };
        let mut fou = [Fou::none(); 2];
        if type2 {
            // Required in a type-2 section (no silent "no footprint").
            let need = |v: Option<[f64; 2]>, name: &str| {
                v.ok_or_else(|| {
                    invalid(
                        &format!("{key}.{name}"),
                        "missing (a type-2 system needs its footprint of uncertainty)",
                    )
                })
            };
            let up = need(self.fou_upper_spread, "fou_upper_spread")?;
            let lo = need(self.fou_lower_spread, "fou_lower_spread")?;
            let h = need(self.fou_lower_height, "fou_lower_height")?;
            for i in 0..2 {
                non_negative(&format!("{key}.fou_upper_spread[{i}]"), up[i])?;
                non_negative(&format!("{key}.fou_lower_spread[{i}]"), lo[i])?;
                let k = format!("{key}.fou_lower_height[{i}]");
                if !(finite(&k, h[i])? > 0.0 && h[i] <= 1.0) {
                    return Err(invalid(&k, format!("must lie in (0, 1] (got {})", h[i])));
                }
                fou[i] = Fou {
                    upper_spread: up[i],
                    lower_spread: lo[i],
                    lower_height: h[i],
                };
            }
        } else if self.fou_upper_spread.is_some()
            || self.fou_lower_spread.is_some()
            || self.fou_lower_height.is_some()
        {
            return Err(invalid(
                key,
                "a type-1 system has no footprint of uncertainty (remove the fou_* keys)",
            ));
        }
        Ok(FlsDesign {
            input_gains: self.input_gains,
            output_gain: self.output_gain_n,
            breakpoints: self.breakpoints,
            levels: self.levels,
            fou,
            tnorm,
        })
    }
}

impl FuzzyControllerConfig {
    fn design(&self, key: &str, type2: bool) -> Result<PaperDesign<f64>, ConfigError> {
        match (type2, &self.reducer) {
            (true, None) => {
                return Err(invalid(
                    &format!("{key}.reducer"),
                    format!("missing (one of {})", TypeReducer::<f64>::NAMES.join(", ")),
                ))
            }
            (false, Some(_)) => {
                return Err(invalid(
                    &format!("{key}.reducer"),
                    "a type-1 system has no type reducer",
                ))
            }
            _ => {}
        }
        let reference = finite(
            &format!("{key}.displacement_reference_m"),
            self.displacement_reference_m,
        )?;
        let displacement_input = match self.displacement_input.as_str() {
            "step-difference" => DisplacementInput::StepDifference,
            "position-error" => DisplacementInput::PositionError { reference },
            other => {
                return Err(invalid(
                    &format!("{key}.displacement_input"),
                    format!("expected \"step-difference\" or \"position-error\", got \"{other}\""),
                ))
            }
        };
        let theta_ref = finite(&format!("{key}.theta_ref_deg"), self.theta_ref_deg)?.to_radians();
        Ok(PaperDesign {
            angle: self.angle.design(&format!("{key}.angle"), type2)?,
            displacement: self
                .displacement
                .design(&format!("{key}.displacement"), type2)?,
            displacement_input,
            theta_ref,
        })
    }
}

impl Config {
    /// Parses and validates a complete TOML document (every key present; see
    /// [`Config::layered`] for a file holding only the keys that change).
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        // serde_path_to_error adds the dotted path of the key (toml's own message has the
        // leaf name and the line).
        let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
        let config: Config = serde_path_to_error::deserialize(de).map_err(|e| {
            let mut path = e.path().to_string();
            let inner = e.into_inner().to_string();
            // For a missing key the path ends at its table; name the key itself.
            if let Some(field) = inner
                .split("missing field `")
                .nth(1)
                .and_then(|r| r.split('`').next())
            {
                path = if path.is_empty() || path == "." {
                    field.to_string()
                } else {
                    format!("{path}.{field}")
                };
            }
            if path.is_empty() || path == "." {
                ConfigError::Parse(inner)
            } else {
                ConfigError::Parse(format!("at `{path}`: {inner}"))
            }
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every value; the error names the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let p = &self.plant;
        self.wheelchair_params()?;
        // Each substep is a full RK4 step of the plant: beyond 1000 per 1 ms period a run no
        // longer finishes in reasonable time and gains no accuracy (the error is already at
        // rounding).
        if !(1..=1000).contains(&p.rk4_substeps) {
            return Err(invalid("plant.rk4_substeps", "must be from 1 to 1000"));
        }
        non_negative("plant.force_limit_n", p.force_limit_n)?;
        let s = &self.simulation;
        positive("simulation.control_dt_s", s.control_dt_s)?;
        if s.control_dt_s > 0.1 {
            return Err(invalid(
                "simulation.control_dt_s",
                "must be at most 0.1 s for a 7.8 rad/s unstable pole",
            ));
        }
        positive("simulation.duration_s", s.duration_s)?;
        let fall = positive("simulation.fall_angle_deg", s.fall_angle_deg)?;
        if fall >= 180.0 {
            return Err(invalid("simulation.fall_angle_deg", "must be below 180"));
        }
        let n = &self.sensors;
        non_negative("sensors.gyro_noise_std_rad_s", n.gyro_noise_std_rad_s)?;
        finite("sensors.gyro_bias_rad_s", n.gyro_bias_rad_s)?;
        non_negative("sensors.accel_noise_std_m_s2", n.accel_noise_std_m_s2)?;
        finite("sensors.accel_bias_forward_m_s2", n.accel_bias_forward_m_s2)?;
        finite("sensors.accel_bias_up_m_s2", n.accel_bias_up_m_s2)?;
        non_negative("sensors.accel_mount_height_m", n.accel_mount_height_m)?;
        let e = &self.estimator;
        positive("estimator.dt_s", e.dt_s)?;
        if e.dt_s < s.control_dt_s {
            return Err(invalid(
                "estimator.dt_s",
                "must not be shorter than simulation.control_dt_s",
            ));
        }
        positive("estimator.fixed_q", e.fixed_q)?;
        positive("estimator.fixed_r", e.fixed_r)?;
        for (i, &b) in e.schedule_breakpoints_deg_s.iter().enumerate() {
            positive(&format!("estimator.schedule_breakpoints_deg_s[{i}]"), b)?;
        }
        if e.schedule_breakpoints_deg_s
            .windows(2)
            .any(|w| w[0] >= w[1])
        {
            return Err(invalid(
                "estimator.schedule_breakpoints_deg_s",
                "must increase strictly",
            ));
        }
        for i in 0..5 {
            positive(&format!("estimator.schedule_q[{i}]"), e.schedule_q[i])?;
            positive(&format!("estimator.schedule_r[{i}]"), e.schedule_r[i])?;
        }
        positive("estimator.bias_q_rate", e.bias_q_rate)?;
        positive("estimator.bias_q_bias", e.bias_q_bias)?;
        positive("estimator.bias_r", e.bias_r)?;
        self.type1_design()?;
        self.type2_design()?;
        self.type2_reducer()?;
        for (i, &q) in self.lqr.q_diag.iter().enumerate() {
            non_negative(&format!("lqr.q_diag[{i}]"), q)?;
        }
        positive("lqr.r", self.lqr.r)?;
        self.validate_chair()?;
        Ok(())
    }

    fn validate_chair(&self) -> Result<(), ConfigError> {
        let d = &self.drivetrain;
        crate::chair::drivetrain_from(d).validate().map_err(|e| {
            let key = match e.field {
                "motor.torque_constant" => "drivetrain.torque_constant_nm_a",
                "motor.back_emf_constant" => "drivetrain.back_emf_v_s_rad",
                "motor.resistance" => "drivetrain.resistance_ohm",
                "motor.gear_ratio" => "drivetrain.gear_ratio",
                "motor.efficiency" => "drivetrain.efficiency",
                "motor.current_limit" => "drivetrain.current_limit_a",
                "motor.count" => "drivetrain.motors",
                "battery.capacity_ah" => "drivetrain.battery_capacity_ah",
                "battery.internal_resistance" => "drivetrain.battery_resistance_ohm",
                "battery.blocks" => "drivetrain.battery_blocks",
                _ => "drivetrain.battery_ocv_block_v",
            };
            invalid(
                key,
                format!(
                    "{} (efficiency must lie in (0, 1], the OCV table must rise)",
                    e
                ),
            )
        })?;
        if !(finite("drivetrain.initial_soc", d.initial_soc)? >= 0.0 && d.initial_soc <= 1.0) {
            return Err(invalid("drivetrain.initial_soc", "must lie in [0, 1]"));
        }
        self.floor_preset()?;
        positive("floor.profile_length_m", self.floor.profile_length_m)?;
        if let Some(mu) = self.floor.peak_mu {
            positive("floor.peak_mu", mu)?;
        }
        if let Some(c) = self.floor.rolling_resistance {
            non_negative("floor.rolling_resistance", c)?;
        }
        if let Some(g) = self.floor.roughness_gd_n0_m3 {
            non_negative("floor.roughness_gd_n0_m3", g)?;
        }
        if let Some(w) = self.floor.roughness_waviness {
            if !(finite("floor.roughness_waviness", w)? > 0.0 && w <= 5.0) {
                return Err(invalid("floor.roughness_waviness", "must lie in (0, 5]"));
            }
        }
        let band = (
            self.floor.roughness_n_min_cycles_m.unwrap_or(0.1),
            self.floor.roughness_n_max_cycles_m.unwrap_or(20.0),
        );
        if let Some(n) = self.floor.roughness_n_min_cycles_m {
            positive("floor.roughness_n_min_cycles_m", n)?;
        }
        if let Some(n) = self.floor.roughness_n_max_cycles_m {
            positive("floor.roughness_n_max_cycles_m", n)?;
            // The profile is tabulated at 1/(8 n_max): beyond 100 cycles/m (1 cm waves, well
            // inside a tyre's contact patch) the table would grow past what a run needs.
            if n > 100.0 {
                return Err(invalid(
                    "floor.roughness_n_max_cycles_m",
                    "must be at most 100 cycles/m",
                ));
            }
        }
        if band.0 >= band.1 {
            return Err(invalid(
                "floor.roughness_n_min_cycles_m",
                format!(
                    "must be below roughness_n_max_cycles_m ({} >= {})",
                    band.0, band.1
                ),
            ));
        }
        let up = &self.upright;
        for (i, q) in up.q_diag.iter().enumerate() {
            non_negative(&format!("upright.q_diag[{i}]"), *q)?;
        }
        positive("upright.r", up.r)?;
        non_negative("upright.design_payload_kg", up.design_payload_kg)?;
        positive("upright.force_limit_n", up.force_limit_n)?;
        positive("upright.slew_n_per_s", up.slew_n_per_s)?;
        positive("upright.position_error_limit_m", up.position_error_limit_m)?;
        positive("upright.integral_limit_m_s", up.integral_limit_m_s)?;
        positive("upright.filter_r_deg2", up.filter_r_deg2)?;
        non_negative("upright.filter_q_bias", up.filter_q_bias)?;
        non_negative("upright.filter_tau_s", up.filter_tau_s)?;
        self.validate_supervisor()?;
        let u = &self.user;
        if non_negative("user.mass_kg", u.mass_kg)? > MAX_USER_MASS_KG {
            return Err(invalid(
                "user.mass_kg",
                format!(
                    "must be at most {MAX_USER_MASS_KG} kg (bariatric chairs are rated to about 300; got {})",
                    u.mass_kg
                ),
            ));
        }
        non_negative("user.seat_height_m", u.seat_height_m)?;
        if let Some(h) = u.cog_height_m {
            finite("user.cog_height_m", h)?;
        }
        if let Some(j) = u.inertia_kg_m2 {
            non_negative("user.inertia_kg_m2", j)?;
        }
        Ok(())
    }

    /// `[supervisor]` against the paper's chair (the run's own plant changes only `K1`, `K2`
    /// and the force limit, which the run checks again).
    fn validate_supervisor(&self) -> Result<(), ConfigError> {
        let k = self.wheelchair_params()?.linear_coefficients();
        let s = &self.supervisor;
        s.firmware(self.simulation.control_dt_s, k.k1, k.k2, s.force_limit_n)
            .validate()
            .map_err(|e| match e {
                upright_firmware::SupervisorConfigError::Field { field, must } => {
                    let key = match field {
                        // Taken from the plant, not the section.
                        "control_dt_s" => "simulation.control_dt_s".to_string(),
                        "linear_k1_s2" | "linear_k2_per_kg_m" => "plant".to_string(),
                        other => format!("supervisor.{other}"),
                    };
                    invalid(&key, format!("must be {must}"))
                }
            })
    }

    /// The configured floor preset.
    pub fn floor_preset(&self) -> Result<upright_plant::FloorPreset, ConfigError> {
        upright_plant::FloorPreset::from_name(&self.floor.preset).ok_or_else(|| {
            invalid(
                "floor.preset",
                format!(
                    "expected \"ideal\", \"carpet\", \"cement\" or \"tile\", got \"{}\"",
                    self.floor.preset
                ),
            )
        })
    }

    /// The plant parameters.
    pub fn wheelchair_params(&self) -> Result<WheelchairParams<f64>, ConfigError> {
        let p = &self.plant;
        let params = WheelchairParams {
            m1: p.m1_kg,
            m2: p.m2_kg,
            l1: p.l1_m,
            l2: p.l2_m,
            j1: p.j1_kg_m2,
            j2: p.j2_kg_m2,
            g: p.g_m_s2,
        };
        params.validate().map_err(|e| {
            let key = match e.field {
                "m1" => "plant.m1_kg",
                "m2" => "plant.m2_kg",
                "l1" => "plant.l1_m",
                "l2" => "plant.l2_m",
                "j1" => "plant.j1_kg_m2",
                "j2" => "plant.j2_kg_m2",
                _ => "plant.g_m_s2",
            };
            invalid(key, e.to_string())
        })?;
        Ok(params)
    }

    /// The force limit, if any.
    pub fn force_limit(&self) -> Option<f64> {
        (self.plant.force_limit_n > 0.0).then_some(self.plant.force_limit_n)
    }

    /// The type-1 controller design.
    pub fn type1_design(&self) -> Result<PaperDesign<f64>, ConfigError> {
        self.type1.design("type1", false)
    }

    /// The type-2 controller design.
    pub fn type2_design(&self) -> Result<PaperDesign<f64>, ConfigError> {
        self.type2.design("type2", true)
    }

    /// The type-2 controller's reducer.
    pub fn type2_reducer(&self) -> Result<TypeReducer<f64>, ConfigError> {
        let name = self.type2.reducer.as_deref().unwrap_or("bmm");
        parse_reducer(name).ok_or_else(|| {
            invalid(
                "type2.reducer",
                format!(
                    "expected one of {}, got \"{}\"",
                    TypeReducer::<f64>::NAMES.join(", "),
                    cut(name)
                ),
            )
        })
    }

    /// The noisy sensor model.
    pub fn noisy_imu(&self) -> ImuModel {
        let n = &self.sensors;
        ImuModel {
            gyro: GyroModel {
                noise_std_rad_s: n.gyro_noise_std_rad_s,
                bias_rad_s: n.gyro_bias_rad_s,
            },
            accel: AccelerometerModel {
                noise_std_m_s2: n.accel_noise_std_m_s2,
                bias_forward_m_s2: n.accel_bias_forward_m_s2,
                bias_up_m_s2: n.accel_bias_up_m_s2,
                mount_height_m: n.accel_mount_height_m,
                specific_force: n.accel_specific_force,
            },
        }
    }

    /// The paper's fixed covariances.
    pub fn fixed_schedule(&self) -> CovarianceSchedule<f64> {
        CovarianceSchedule::Fixed {
            q: self.estimator.fixed_q,
            r: self.estimator.fixed_r,
        }
    }

    /// The paper's Table-4 schedule.
    pub fn adaptive_schedule(&self) -> CovarianceSchedule<f64> {
        let e = &self.estimator;
        CovarianceSchedule::Scheduled {
            breakpoints_deg_s: e.schedule_breakpoints_deg_s,
            q: e.schedule_q,
            r: e.schedule_r,
        }
    }

    /// The bias-estimating filter's noise.
    pub fn bias_noise(&self) -> BiasNoise<f64> {
        let e = &self.estimator;
        BiasNoise {
            q_rate: e.bias_q_rate,
            q_bias: e.bias_q_bias,
            r: e.bias_r,
        }
    }
}

// ---- Layered configurations ------------------------------------------------------------------
//
// A user's file usually changes a handful of the ~170 keys; requiring the rest would make every
// file a copy of the default that goes stale when a default changes. So files and `key=value`
// overrides are merged, as TOML tables, over the embedded default, and the merged table is then
// deserialized with the same strict schema: unknown keys and wrong types are still errors naming
// the key. This lives here (not in the CLI) so that every front end layers the same way.

/// Merges `overlay` into `base`: tables merge key by key (recursively), any other value
/// replaces the one in `base`.
pub fn merge_tables(base: &mut toml::Table, overlay: toml::Table) {
    for (key, value) in overlay {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// The value of an override: TOML (`3`, `-1.5e-3`, `true`, `"text"`, `[1, 2]`), or else the
/// text itself as a string, so that `floor.preset=carpet` needs no quotes.
pub fn override_value(text: &str) -> toml::Value {
    let text = text.trim();
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// `s` cut to 60 characters for a message.
pub(crate) fn cut(s: &str) -> String {
    cut_to(s, 60)
}

/// `s` cut to `n` characters (a pasted value must not become the whole message).
fn cut_to(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

/// Applies one `section.key=value` override to `table`. The key must be a dotted path of
/// sections ending in a value (not a whole section); whether it exists and the value's type are
/// checked when the table is deserialized ([`Config::layered`]).
pub fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), ConfigError> {
    let fail = |message: String| ConfigError::Override {
        assignment: cut(assignment),
        message,
    };
    let Some((key, value)) = assignment.split_once('=') else {
        return Err(fail("expected KEY=VALUE, e.g. plant.m2_kg=40".into()));
    };
    let key = key.trim();
    let path: Vec<&str> = key.split('.').map(str::trim).collect();
    if path.iter().any(|p| p.is_empty()) {
        return Err(fail(format!(
            "`{}` is not a dotted key such as plant.m2_kg",
            cut(key)
        )));
    }
    let (leaf, sections) = path.split_last().expect("split gives at least one part");
    let mut here = table;
    for (i, section) in sections.iter().enumerate() {
        let entry = here
            .entry(section.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(fail(format!(
                    "`{}` is a value, not a section",
                    path[..=i].join(".")
                )))
            }
        };
    }
    let value = override_value(value);
    if let Some(toml::Value::Table(t)) = here.get(*leaf) {
        if !value.is_table() {
            let keys: Vec<String> = t.keys().take(3).map(|k| format!("{key}.{k}")).collect();
            return Err(fail(format!(
                "`{key}` is a section; set one of its keys ({}, …)",
                keys.join(", ")
            )));
        }
    }
    here.insert(leaf.to_string(), value);
    Ok(())
}

/// The dotted path of a deserialization error, and its message (which names a missing field).
fn schema_error(e: serde_path_to_error::Error<toml::de::Error>) -> (String, String) {
    let mut path = e.path().to_string();
    // serde's message quotes the offending value, which may be long.
    let inner = cut_to(e.into_inner().message(), 200);
    // For a missing key the path ends at its table; name the key itself.
    if let Some(field) = inner
        .split("missing field `")
        .nth(1)
        .and_then(|r| r.split('`').next())
    {
        path = if path.is_empty() || path == "." {
            field.to_string()
        } else {
            format!("{path}.{field}")
        };
    }
    if path == "." {
        path.clear();
    }
    (path, inner)
}

/// Deserializes a merged table with the strict schema (no validation).
fn from_table(table: &toml::Table) -> Result<Config, (String, String)> {
    serde_path_to_error::deserialize(toml::Value::Table(table.clone())).map_err(schema_error)
}

/// The 1-based line in `text` where the dotted `path` (as serde_path_to_error prints it, array
/// indices dropped) is written, walking down as far as the file goes.
fn line_in(text: &str, path: &str) -> Option<usize> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut span = None;
    for part in path.split('.') {
        let part = part.split('[').next().unwrap_or(part);
        let (k, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        span = Some(k.span());
        match v.get_ref() {
            toml::de::DeValue::Table(t) => table = t,
            _ => break,
        }
    }
    let at = span?.start;
    Some(text.get(..at)?.matches('\n').count() + 1)
}

impl Config {
    /// A configuration in layers: the embedded default, then `file` (a TOML document holding
    /// any subset of the keys, e.g. only `[plant] m2_kg = 40.0`), then each `key=value` of
    /// `overrides` in order (a dotted key and a TOML value; a bare word is a string). Unknown
    /// keys and wrong types in either are errors naming the key (a file's with its line); the
    /// result is validated like [`Config::from_toml`].
    pub fn layered<S: AsRef<str>>(
        file: Option<&str>,
        overrides: &[S],
    ) -> Result<Config, ConfigError> {
        let mut table: toml::Table =
            toml::from_str(DEFAULT_TOML).map_err(|e| ConfigError::Parse(e.to_string()))?;
        if let Some(text) = file {
            let overlay: toml::Table =
                toml::from_str(text).map_err(|e| ConfigError::Parse(e.to_string()))?;
            merge_tables(&mut table, overlay);
            if let Err((path, message)) = from_table(&table) {
                let at = match line_in(text, &path) {
                    Some(line) => format!(" (line {line})"),
                    None => String::new(),
                };
                return Err(ConfigError::Parse(if path.is_empty() {
                    message
                } else {
                    format!("at `{path}`{at}: {message}")
                }));
            }
        }
        for assignment in overrides {
            let assignment = assignment.as_ref();
            apply_override(&mut table, assignment)?;
            // Checked one at a time, so the error is told as the override that caused it.
            if let Err((path, message)) = from_table(&table) {
                return Err(ConfigError::Override {
                    assignment: cut(assignment),
                    message: if path.is_empty() {
                        message
                    } else {
                        format!("at `{path}`: {message}")
                    },
                });
            }
        }
        let config = from_table(&table).map_err(|(path, message)| {
            ConfigError::Parse(if path.is_empty() {
                message
            } else {
                format!("at `{path}`: {message}")
            })
        })?;
        config.validate()?;
        Ok(config)
    }
}
