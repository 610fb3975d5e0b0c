//! The chair as built, on the simulator's side: seeded floor profiles, pushes and leans turned
//! into the plant's per-period [`Disturbance`], and the chair plant built from the configuration.
//!
//! # Floor profile
//!
//! [`FloorProfile::generate`] draws a random profile `y_f(z)` with the floor's ISO 8608-form
//! spectrum ([`RoughnessSpec`]): a sum of [`PROFILE_COMPONENTS`] sinusoids, one per
//! logarithmically spaced band of `[n_min, n_max]`, each at a frequency drawn uniformly inside its
//! band, with a uniform random phase and the amplitude `A = √(2 ∫_band G_d(n) dn)` (so the band's
//! variance `A²/2` is the spectrum's). The profile, its slope and its curvature are tabulated
//! analytically on a grid of `1/(8 n_max)` (6.25 mm for 20 cycles/m) over `length_m` centred on
//! the start, and interpolated linearly; beyond the table the profile is mirrored. Same spec,
//! length and seed → the same profile, bit for bit.
//!
//! Its effect on the chair (see [`upright_plant::ChairPlant`]): the slope under the wheel tilts
//! the normal force (a horizontal force `−N₀ y_f'`), and the curvature times the squared axle
//! speed is a vertical base acceleration `ÿ_f = y_f'' ż²`, which changes the effective gravity on
//! link 2 (a pitch torque `m2 l2 ÿ_f sin θ`), the normal force (so traction and rolling
//! resistance) and what an accelerometer on the chair reads. A chair balancing in place sees
//! little of the roughness; one that oscillates back and forth sees more.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use upright_firmware::DriveParams;
use upright_plant::{
    BatteryParams, ChairPlant, Disturbance, Drivetrain, Floor, FloorPreset, MotorParams,
    ParamError, Payload, RoughnessSpec, State, WheelchairParams,
};

/// Sinusoids in a generated profile.
pub const PROFILE_COMPONENTS: usize = 96;

/// A tabulated random floor profile.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorProfile {
    start_m: f64,
    dx_m: f64,
    height: Vec<f64>,
    slope: Vec<f64>,
    curvature: Vec<f64>,
}

/// The profile under the wheel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProfileSample {
    /// Height (m).
    pub height_m: f64,
    /// Slope `dy/dz`.
    pub slope: f64,
    /// Curvature `d²y/dz²` (1/m).
    pub curvature_per_m: f64,
}

impl FloorProfile {
    /// A flat floor.
    pub fn flat() -> Self {
        Self {
            start_m: 0.0,
            dx_m: 1.0,
            height: vec![0.0; 2],
            slope: vec![0.0; 2],
            curvature: vec![0.0; 2],
        }
    }

    /// Draws a profile of `length_m` (centred on z = 0) with the spectrum `spec`, seeded.
    pub fn generate(spec: &RoughnessSpec<f64>, length_m: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (n_lo, n_hi) = (spec.n_min_cycles_m, spec.n_max_cycles_m);
        let ratio = (n_hi / n_lo).powf(1.0 / PROFILE_COMPONENTS as f64);
        let mut components = Vec::with_capacity(PROFILE_COMPONENTS);
        for k in 0..PROFILE_COMPONENTS {
            let a = n_lo * ratio.powi(k as i32);
            let b = a * ratio;
            let variance = band_integral(spec, a, b);
            let n = rng.random_range(a..b);
            let phase = rng.random_range(0.0..core::f64::consts::TAU);
            components.push(((2.0 * variance).sqrt(), core::f64::consts::TAU * n, phase));
        }
        let dx = 1.0 / (8.0 * n_hi);
        let points = ((length_m / dx).ceil() as usize).max(2) + 1;
        let start = -0.5 * (points - 1) as f64 * dx;
        let mut height = vec![0.0; points];
        let mut slope = vec![0.0; points];
        let mut curvature = vec![0.0; points];
        for i in 0..points {
            let z = start + i as f64 * dx;
            let (mut h, mut s, mut c) = (0.0, 0.0, 0.0);
            for &(amp, omega, phase) in &components {
                let (sn, cs) = (omega * z + phase).sin_cos();
                h += amp * cs;
                s -= amp * omega * sn;
                c -= amp * omega * omega * cs;
            }
            height[i] = h;
            slope[i] = s;
            curvature[i] = c;
        }
        Self {
            start_m: start,
            dx_m: dx,
            height,
            slope,
            curvature,
        }
    }

    /// The grid spacing (m).
    pub fn spacing_m(&self) -> f64 {
        self.dx_m
    }

    /// The tabulated heights (m), from `-length/2` in steps of [`FloorProfile::spacing_m`].
    pub fn heights(&self) -> &[f64] {
        &self.height
    }

    /// The profile at `z` (linear interpolation; mirrored beyond the table).
    pub fn sample(&self, z: f64) -> ProfileSample {
        let last = self.height.len() - 1;
        let span = last as f64 * self.dx_m;
        if !z.is_finite() || span <= 0.0 {
            return ProfileSample::default();
        }
        // Mirror into [0, span]: a reflection flips the slope's sign.
        let mut u = (z - self.start_m).rem_euclid(2.0 * span);
        let mut sign = 1.0;
        if u > span {
            u = 2.0 * span - u;
            sign = -1.0;
        }
        let x = u / self.dx_m;
        let i = (x.floor() as usize).min(last - 1);
        let f = x - i as f64;
        let lerp = |v: &[f64]| v[i] + (v[i + 1] - v[i]) * f;
        ProfileSample {
            height_m: lerp(&self.height),
            slope: sign * lerp(&self.slope),
            curvature_per_m: lerp(&self.curvature),
        }
    }
}

/// `∫_a^b G_d(n0) (n/n0)^{−w} dn`.
fn band_integral(spec: &RoughnessSpec<f64>, a: f64, b: f64) -> f64 {
    let (g0, n0, w) = (spec.gd_n0_m3, spec.n0_cycles_m, spec.waviness);
    if (w - 1.0).abs() < 1e-12 {
        g0 * n0 * (b / a).ln()
    } else {
        g0 * n0.powf(w) * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
    }
}

/// The largest push accepted (N·s): ten times what the improved design survives at the seat
/// with the heaviest dummy; far beyond it the integrator, not the chair, is what fails.
pub const MAX_PUSH_IMPULSE_N_S: f64 = 4000.0;
/// Push heights accepted above the axle (m): from just under the axle (the wheel radius is
/// ≈ 0.15 m) to above a standing user's shoulders.
pub const PUSH_HEIGHT_RANGE_M: (f64, f64) = (-0.1, 2.5);
/// The longest push accepted (s).
pub const MAX_PUSH_DURATION_S: f64 = 10.0;
/// The largest lean offset accepted (m): a seated user's reach.
pub const MAX_LEAN_OFFSET_M: f64 = 1.0;

/// A push on the seat: `impulse_n_s` spread evenly over `duration_s` from `time_s`, at
/// `height_m` above the axle (positive impulse pushes towards +z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// Start (s).
    pub time_s: f64,
    /// Impulse (N·s).
    pub impulse_n_s: f64,
    /// Pulse length (s); the force is `impulse / duration`.
    pub duration_s: f64,
    /// Height above the axle (m).
    pub height_m: f64,
}

impl Push {
    /// A push at the seat of the paper's chair ([`upright_plant::SEAT_HEIGHT_ABOVE_AXLE_M`]),
    /// 50 ms long.
    pub fn at_seat(time_s: f64, impulse_n_s: f64) -> Self {
        Self {
            time_s,
            impulse_n_s,
            duration_s: 0.05,
            height_m: upright_plant::SEAT_HEIGHT_ABOVE_AXLE_M,
        }
    }

    /// Whether the push is one the model can take: a start ≥ 0 s, |impulse| ≤
    /// [`MAX_PUSH_IMPULSE_N_S`], a height within [`PUSH_HEIGHT_RANGE_M`] and a pulse of
    /// (0, [`MAX_PUSH_DURATION_S`]] s; the message says which field is out of range.
    pub fn check(&self) -> Result<(), String> {
        if !(self.time_s >= 0.0 && self.time_s.is_finite()) {
            return Err(format!(
                "the push time must be finite and >= 0 s, got {}",
                self.time_s
            ));
        }
        if !(-MAX_PUSH_IMPULSE_N_S..=MAX_PUSH_IMPULSE_N_S).contains(&self.impulse_n_s) {
            return Err(format!(
                "the impulse must be within ±{MAX_PUSH_IMPULSE_N_S} N·s, got {}",
                self.impulse_n_s
            ));
        }
        let (lo, hi) = PUSH_HEIGHT_RANGE_M;
        if !(lo..=hi).contains(&self.height_m) {
            return Err(format!(
                "the height above the axle must be within {lo} to {hi} m, got {}",
                self.height_m
            ));
        }
        if !(self.duration_s > 0.0 && self.duration_s <= MAX_PUSH_DURATION_S) {
            return Err(format!(
                "the push duration must be > 0 and <= {MAX_PUSH_DURATION_S} s, got {}",
                self.duration_s
            ));
        }
        Ok(())
    }

    /// The mean force over the period `[t, t + dt]` (N): the pulse's overlap with it, so the
    /// impulse delivered is exact whatever the alignment.
    pub fn force_over(&self, t: f64, dt: f64) -> f64 {
        if self.duration_s.is_nan() || self.duration_s <= 0.0 || dt.is_nan() || dt <= 0.0 {
            return 0.0;
        }
        let overlap = (t + dt).min(self.time_s + self.duration_s) - t.max(self.time_s);
        if overlap <= 0.0 {
            0.0
        } else {
            self.impulse_n_s / self.duration_s * overlap / dt
        }
    }
}

/// The user leaning: their centre of gravity moves forward by `offset_m` along the seat, from
/// `start_s`, linearly over `ramp_s` (0: a step), and stays there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lean {
    /// Start (s).
    pub start_s: f64,
    /// Ramp length (s).
    pub ramp_s: f64,
    /// Final forward offset (m).
    pub offset_m: f64,
}

impl Lean {
    /// Whether the lean is one the model can take: start and ramp finite and ≥ 0 s, |offset| ≤
    /// [`MAX_LEAN_OFFSET_M`].
    pub fn check(&self) -> Result<(), String> {
        let times_ok = |t: f64| t.is_finite() && t >= 0.0;
        if !(times_ok(self.start_s) && times_ok(self.ramp_s)) {
            return Err("the lean's start and ramp must be finite and >= 0 s".into());
        }
        if !(-MAX_LEAN_OFFSET_M..=MAX_LEAN_OFFSET_M).contains(&self.offset_m) {
            return Err(format!(
                "the lean offset must be within ±{MAX_LEAN_OFFSET_M} m (a seated user's reach), got {}",
                self.offset_m
            ));
        }
        Ok(())
    }

    /// The offset at `t` (m).
    pub fn offset_at(&self, t: f64) -> f64 {
        if t < self.start_s {
            0.0
        } else if self.ramp_s > 0.0 {
            self.offset_m * ((t - self.start_s) / self.ramp_s).min(1.0)
        } else {
            self.offset_m
        }
    }
}

/// What happens to the chair besides the controller: floor, pushes, lean.
#[derive(Clone, Debug)]
pub struct ChairInputs {
    /// The floor profile under the wheel.
    pub profile: FloorProfile,
    /// Pushes.
    pub pushes: Vec<Push>,
    /// A lean, and the leaning user's mass (kg).
    pub lean: Option<(Lean, f64)>,
}

impl ChairInputs {
    /// Nothing.
    pub fn none() -> Self {
        Self {
            profile: FloorProfile::flat(),
            pushes: Vec::new(),
            lean: None,
        }
    }

    /// The disturbance held over the control period `[t, t + dt]` with the axle at `z`.
    pub fn at(&self, t: f64, dt: f64, z: f64) -> Disturbance<f64> {
        let floor = self.profile.sample(z);
        let mut force = 0.0;
        let mut moment = 0.0;
        for p in &self.pushes {
            let f = p.force_over(t, dt);
            force += f;
            moment += f * p.height_m;
        }
        let lean = self
            .lean
            .map_or(0.0, |(l, mass)| mass * l.offset_at(t + 0.5 * dt));
        Disturbance {
            push_force_n: force,
            push_moment_n_m: moment,
            lean_moment_kg_m: lean,
            floor_slope: floor.slope,
            floor_curvature_per_m: floor.curvature_per_m,
        }
    }
}

/// The drivetrain of the configuration's `[drivetrain]` values.
pub fn drivetrain_from(c: &crate::config::DrivetrainConfig) -> Drivetrain<f64> {
    Drivetrain {
        motor: MotorParams {
            torque_constant: c.torque_constant_nm_a,
            back_emf_constant: c.back_emf_v_s_rad,
            resistance: c.resistance_ohm,
            gear_ratio: c.gear_ratio,
            efficiency: c.efficiency,
            current_limit: c.current_limit_a,
            count: c.motors,
        },
        battery: BatteryParams {
            ocv_block_v: c.battery_ocv_block_v,
            blocks: c.battery_blocks,
            internal_resistance: c.battery_resistance_ohm,
            capacity_ah: c.battery_capacity_ah,
        },
        reaction_torque: c.reaction_torque,
        // Released while the chair is powered; applied by the board when power is removed.
        parking_brake: upright_plant::ParkingBrake::WHEELCHAIR,
    }
}

/// The firmware's drive model of the configuration's `[drivetrain]` on wheels of
/// `wheel_radius_m`: the same constants the plant's motors have, the full pack's open-circuit
/// voltage as the nominal bus, and the plausible bus readings in the same proportion to it as
/// the chair's firmware takes them (16–30 V of 25.2 V).
pub fn drive_params(c: &crate::config::DrivetrainConfig, wheel_radius_m: f64) -> DriveParams {
    let full = drivetrain_from(c).battery.ocv(1.0);
    DriveParams {
        motor: drivetrain_from(c).motor,
        wheel_radius_m,
        nominal_bus_v: full,
        min_bus_v: full * (16.0 / 25.2),
        max_bus_v: full * (30.0 / 25.2),
    }
}

/// The floor of a preset with the configuration's overrides.
pub fn floor_from(preset: FloorPreset, c: &crate::config::FloorConfig) -> Floor<f64> {
    let mut floor = preset.floor::<f64>();
    if preset == FloorPreset::Ideal {
        return floor;
    }
    if let (Some(mu), Some(_)) = (c.peak_mu, floor.traction) {
        floor.traction = Some(upright_plant::Traction::scaled_concrete(mu));
    }
    if let Some(crr) = c.rolling_resistance {
        floor.rolling_resistance = crr;
    }
    if let Some(spec) = floor.roughness.as_mut() {
        if let Some(gd) = c.roughness_gd_n0_m3 {
            spec.gd_n0_m3 = gd;
        }
        if let Some(w) = c.roughness_waviness {
            spec.waviness = w;
        }
        if let Some(n) = c.roughness_n_min_cycles_m {
            spec.n_min_cycles_m = n;
        }
        if let Some(n) = c.roughness_n_max_cycles_m {
            spec.n_max_cycles_m = n;
        }
    }
    floor
}

/// The payload of a user of `mass_kg` with the configuration's geometry (ISO 7176-11
/// assumptions where the file gives none).
pub fn payload_from(mass_kg: f64, c: &crate::config::UserConfig) -> Payload<f64> {
    let mut p = Payload::iso7176_11(mass_kg, c.seat_height_m);
    if mass_kg > 0.0 {
        if let Some(h) = c.cog_height_m {
            p.cog_height = h;
        }
        if let Some(j) = c.inertia_kg_m2 {
            p.inertia = j;
        }
    }
    p
}

/// A chair plant: `params` with the payload folded in, the drivetrain (or none) and the floor.
pub fn build_chair(
    params: WheelchairParams<f64>,
    payload: &Payload<f64>,
    drivetrain: Option<Drivetrain<f64>>,
    floor: Floor<f64>,
    initial: State<f64>,
) -> Result<ChairPlant<f64>, ParamError> {
    ChairPlant::new(params.with_payload(payload), initial)?
        .with_drivetrain(drivetrain)
        .map(|c| c.with_floor(floor))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Config, DEFAULT_TOML};
    use crate::scenario::{run, run_chair, ChairScenario, ControllerKind, Scenario};

    fn spec() -> RoughnessSpec<f64> {
        RoughnessSpec::iso8608(1e-5)
    }

    #[test]
    fn the_same_seed_gives_the_same_profile_and_another_a_different_one() {
        let a = FloorProfile::generate(&spec(), 20.0, 7);
        let b = FloorProfile::generate(&spec(), 20.0, 7);
        let c = FloorProfile::generate(&spec(), 20.0, 8);
        assert_eq!(a, b);
        assert_ne!(a.heights(), c.heights());
        for z in [-30.0, -3.3, 0.0, 0.123, 9.99, 25.0] {
            assert_eq!(a.sample(z), b.sample(z));
            let s = a.sample(z);
            assert!(s.height_m.is_finite() && s.slope.is_finite() && s.curvature_per_m.is_finite());
        }
        // Mirrored beyond the table: continuous height at the edge.
        let edge = 0.5 * (a.heights().len() - 1) as f64 * a.spacing_m();
        let (inside, outside) = (a.sample(edge - 1e-9), a.sample(edge + 1e-9));
        assert!((inside.height_m - outside.height_m).abs() < 1e-9);
    }

    /// Welch's estimate (Hann, 1024-point segments, half overlap) summed over octave bands:
    /// the band power densities fall as n^{−2} (w = 2) and match the spectrum's level.
    #[test]
    fn the_profile_psd_has_the_iso_8608_slope_and_level() {
        let spec = spec();
        let p = FloorProfile::generate(&spec, 200.0, 42);
        let h = p.heights();
        let dx = p.spacing_m();
        let seg = 1024usize;
        let window: Vec<f64> = (0..seg)
            .map(|i| 0.5 - 0.5 * (core::f64::consts::TAU * i as f64 / seg as f64).cos())
            .collect();
        let w2: f64 = window.iter().map(|w| w * w).sum();
        let mut psd = vec![0.0; seg / 2];
        let mut count = 0;
        let mut start = 0;
        while start + seg <= h.len() {
            let x: Vec<f64> = (0..seg).map(|i| h[start + i] * window[i]).collect();
            for (k, out) in psd.iter_mut().enumerate().skip(1) {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, v) in x.iter().enumerate() {
                    let (s, c) = (core::f64::consts::TAU * (k * i) as f64 / seg as f64).sin_cos();
                    re += v * c;
                    im -= v * s;
                }
                *out += 2.0 * (re * re + im * im) * dx / w2;
            }
            count += 1;
            start += seg / 2;
        }
        let df = 1.0 / (seg as f64 * dx);
        let mut logs = Vec::new();
        let mut a = 0.625;
        while a * 2.0 <= 16.0 + 1e-9 {
            let b = a * 2.0;
            let power: f64 = psd
                .iter()
                .enumerate()
                .filter(|(k, _)| (*k as f64 * df) >= a && (*k as f64 * df) < b)
                .map(|(_, v)| v / count as f64 * df)
                .sum();
            let expected = band_integral(&spec, a, b);
            assert!(
                (power / expected - 1.0).abs() < 0.35,
                "band {a}–{b}: {power:e} vs {expected:e}"
            );
            logs.push(((a * b).sqrt().ln(), (power / (b - a)).ln()));
            a = b;
        }
        let n = logs.len() as f64;
        let (mx, my) = (
            logs.iter().map(|p| p.0).sum::<f64>() / n,
            logs.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let slope = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
            / logs.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        assert!((slope + 2.0).abs() < 0.15, "PSD slope {slope}");
        // And the height's RMS is the spectrum's, σ² = G0 n0² (1/n_min − 1/n_max).
        let mean = h.iter().sum::<f64>() / h.len() as f64;
        let rms = (h.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / h.len() as f64).sqrt();
        let sigma = (1e-5f64 * 0.01 * (1.0 / 0.1 - 1.0 / 20.0)).sqrt();
        assert!((rms / sigma - 1.0).abs() < 0.35, "{rms} vs {sigma}");
    }

    #[test]
    fn a_push_delivers_its_impulse_whatever_the_alignment() {
        let p = Push {
            time_s: 1.00037,
            impulse_n_s: 20.0,
            duration_s: 0.0503,
            height_m: 0.45,
        };
        let dt = 1e-3;
        let total: f64 = (0..3000)
            .map(|k| p.force_over(k as f64 * dt, dt) * dt)
            .sum();
        assert!((total - 20.0).abs() < 1e-9, "{total}");
        let lean = Lean {
            start_s: 1.0,
            ramp_s: 2.0,
            offset_m: 0.04,
        };
        assert_eq!(lean.offset_at(0.5), 0.0);
        assert!((lean.offset_at(2.0) - 0.02).abs() < 1e-15);
        assert_eq!(lean.offset_at(9.0), 0.04);
    }

    #[test]
    fn the_default_chair_runs_exactly_the_paper_plant() {
        let config = Config::default();
        let mut scenario = Scenario::paper(ControllerKind::Type1, -5.0);
        scenario.duration_s = Some(2.0);
        let a = run(&config, &scenario).unwrap();
        let explicit = ChairScenario {
            floor: Some(FloorPreset::Ideal),
            drivetrain: Some(false),
            payload_kg: Some(0.0),
            ..ChairScenario::default()
        };
        let b = run_chair(&config, &scenario, &explicit).unwrap();
        assert_eq!(a.series.theta_rad, b.series.theta_rad);
        assert_eq!(a.series.u_n, b.series.u_n);
    }

    #[test]
    fn a_physical_chair_runs_deterministically() {
        let config = Config::default();
        let mut scenario = Scenario::paper(ControllerKind::Lqr, -3.0);
        scenario.duration_s = Some(2.0);
        scenario.seed = 3;
        let chair = ChairScenario {
            floor: Some(FloorPreset::Tile),
            drivetrain: Some(true),
            payload_kg: Some(75.0),
            pushes: vec![Push::at_seat(1.0, 5.0)],
            lean: Some(Lean {
                start_s: 0.5,
                ramp_s: 1.0,
                offset_m: 0.02,
            }),
            floor_seed: None,
            faults: Vec::new(),
            stand: false,
        };
        let a = run_chair(&config, &scenario, &chair).unwrap();
        let b = run_chair(&config, &scenario, &chair).unwrap();
        assert_eq!(a.series.theta_rad, b.series.theta_rad);
        assert!(a.series.theta_rad.iter().all(|t| t.is_finite()));
        // It differs from the ideal plant.
        let ideal = run(&config, &scenario).unwrap();
        assert_ne!(a.series.theta_rad, ideal.series.theta_rad);
        // The linear plant refuses the chair's physics.
        let mut linear = scenario.clone();
        linear.plant = crate::scenario::PlantKind::Linear;
        assert!(run_chair(&config, &linear, &chair).is_err());
    }

    #[test]
    fn configuration_sections_default_off_and_may_be_absent() {
        let c = Config::default();
        assert!(!c.drivetrain.enabled);
        assert_eq!(c.floor.preset, "ideal");
        assert_eq!(c.user.mass_kg, 0.0);
        // The file's values are the plant's documented defaults.
        assert_eq!(
            drivetrain_from(&c.drivetrain),
            Drivetrain {
                reaction_torque: true,
                ..Drivetrain::<f64>::WHEELCHAIR
            }
        );
        // A file written before these sections existed still loads, to the same values.
        let old = &DEFAULT_TOML[..DEFAULT_TOML.find("# --- The chair as built").unwrap()];
        assert_eq!(Config::from_toml(old).unwrap(), c);
        // Bad values name their key.
        let bad = DEFAULT_TOML.replace("preset = \"ideal\"", "preset = \"ice\"");
        assert!(Config::from_toml(&bad)
            .unwrap_err()
            .to_string()
            .contains("floor.preset"));
        let bad = DEFAULT_TOML.replace("efficiency = 0.85", "efficiency = 1.5");
        assert!(Config::from_toml(&bad)
            .unwrap_err()
            .to_string()
            .contains("drivetrain.efficiency"));
        let bad = DEFAULT_TOML.replace("mass_kg = 0.0", "mass_kg = -1.0");
        assert!(Config::from_toml(&bad)
            .unwrap_err()
            .to_string()
            .contains("user.mass_kg"));
        // Overrides apply.
        let tuned = DEFAULT_TOML.replace(
            "preset = \"ideal\"",
            "preset = \"tile\"\npeak_mu = 0.4\nrolling_resistance = 0.02",
        );
        let t = Config::from_toml(&tuned).unwrap();
        let f = floor_from(t.floor_preset().unwrap(), &t.floor);
        assert!((f.traction.unwrap().peak_mu - 0.4).abs() < 1e-9);
        assert_eq!(f.rolling_resistance, 0.02);
    }

    #[test]
    fn the_roughness_band_and_waviness_can_be_set_and_are_checked() {
        let with = |extra: &str| {
            DEFAULT_TOML.replace(
                "preset = \"ideal\"",
                &format!("preset = \"carpet\"\n{extra}"),
            )
        };
        let t = Config::from_toml(&with(
            "roughness_waviness = 2.5\nroughness_n_min_cycles_m = 1.0\nroughness_n_max_cycles_m = 4.0",
        ))
        .unwrap();
        let spec = floor_from(t.floor_preset().unwrap(), &t.floor)
            .roughness
            .unwrap();
        assert_eq!(
            (spec.waviness, spec.n_min_cycles_m, spec.n_max_cycles_m),
            (2.5, 1.0, 4.0)
        );
        // The generated profile holds the band's variance: for w = 2.5 the integral of
        // G_d(n0) (n/n0)^-2.5 over [1, 4] cycles/m, against the sample variance of the heights.
        let profile = FloorProfile::generate(&spec, 400.0, 3);
        let h = profile.heights();
        let mean = h.iter().sum::<f64>() / h.len() as f64;
        let var = h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / h.len() as f64;
        let (g0, n0) = (spec.gd_n0_m3, spec.n0_cycles_m);
        let expected = g0 * n0.powf(2.5) * (1.0f64.powf(-1.5) - 4.0f64.powf(-1.5)) / 1.5;
        assert!(
            (var / expected - 1.0).abs() < 0.3,
            "{var:e} vs {expected:e}"
        );
        for (extra, field) in [
            ("roughness_waviness = 0.0", "floor.roughness_waviness"),
            (
                "roughness_n_min_cycles_m = -1.0",
                "floor.roughness_n_min_cycles_m",
            ),
            (
                "roughness_n_max_cycles_m = 500.0",
                "floor.roughness_n_max_cycles_m",
            ),
            (
                "roughness_n_min_cycles_m = 5.0\nroughness_n_max_cycles_m = 2.0",
                "floor.roughness_n_min_cycles_m",
            ),
        ] {
            let e = Config::from_toml(&with(extra)).unwrap_err().to_string();
            assert!(e.contains(field), "{extra}: {e}");
        }
    }
}
