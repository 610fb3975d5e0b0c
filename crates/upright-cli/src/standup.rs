//! `upright standup`: one ride — stand up from four wheels, balance, sit down — printed.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use upright_plant::FloorPreset;
use upright_sim::ride::{run_ride, RideReport, RideScenario};
use upright_sim::scenario::{ChairScenario, ControllerKind, SensorKind};
use upright_sim::Config;

use crate::choice::Choice;

/// Stand up from four wheels, balance for --balance-s, sit down again, on the chair as built
/// with its stand-up mechanism (docs/model.md §8–9).
#[derive(clap::Args)]
pub struct StandupArgs {
    /// The balance controller that takes over at lift-off.
    #[arg(long, default_value_t = ControllerKind::Upright, value_parser = Choice::of([ControllerKind::Type1, ControllerKind::Type2, ControllerKind::Lqr, ControllerKind::Upright]))]
    controller: ControllerKind,
    /// The seated user (kg, 0 to 100, ISO 7176-11 centre of gravity).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    payload_kg: f64,
    /// The floor.
    #[arg(long, default_value = "cement", value_parser = Choice::<FloorPreset>::all())]
    floor: FloorPreset,
    /// The sensors: the chair's own (default) or the IMU models with exact odometry.
    #[arg(long, default_value_t = SensorKind::Chair, value_parser = Choice::of([SensorKind::Chair, SensorKind::Noisy, SensorKind::Ideal]))]
    sensors: SensorKind,
    /// Seed of the sensor noise and the floor's profile.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Balancing time before sitting down, s.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    balance_s: f64,
    /// Inject a fault (as `simulate --fault`): NAME:ONSET_S[:VALUE], repeatable.
    #[arg(long, value_parser = crate::parse_fault, allow_hyphen_values = true)]
    fault: Vec<upright_sim::faults::FaultSpec>,
    /// Print the ride as JSON.
    #[arg(long)]
    json: bool,
    /// Write the ride's time series as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Draw the ride (pitch and its reference, platform, caster load, force; the phases
    /// shaded) as .png or .svg.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

pub fn run(config: &Config, args: StandupArgs) -> Result<()> {
    if !(0.0..=100.0).contains(&args.payload_kg) {
        bail!(
            "--payload-kg: the stand-up mechanism is sized for the ISO 7176-11 dummies, 0 to 100 kg; got {}",
            args.payload_kg
        );
    }
    if !(args.balance_s.is_finite() && (0.0..=600.0).contains(&args.balance_s)) {
        bail!("--balance-s: from 0 to 600 s, got {}", args.balance_s);
    }
    let scenario = upright_sim::ride::ride_scenario(args.controller, args.sensors, args.seed);
    // The figure's title names the faults and whether the supervisor flew.
    let faulted = (!args.fault.is_empty()).then(|| {
        let names: Vec<String> = args.fault.iter().map(ToString::to_string).collect();
        format!(
            "; {} ({})",
            names.join(", "),
            if config.supervisor.enabled {
                "supervised"
            } else {
                "no supervisor"
            }
        )
    });
    let chair = ChairScenario {
        floor: Some(args.floor),
        payload_kg: Some(args.payload_kg),
        faults: args.fault,
        ..ChairScenario::default()
    };
    let ride = RideScenario {
        balance_s: args.balance_s,
        timeout_s: 60.0 + args.balance_s,
        ..RideScenario::default()
    };
    let report = run_ride(config, &scenario, &chair, &ride)
        .map_err(|e| anyhow::anyhow!("{e}"))
        .context("standup")?;
    if let Some(path) = &args.csv {
        write_csv(path, &report)?;
    }
    if let Some(path) = &args.plot {
        let title = format!(
            "{} with {} kg on {}: stand up, balance, sit down{}",
            args.controller.name(),
            args.payload_kg,
            args.floor.name(),
            faulted.as_deref().unwrap_or("")
        );
        upright_plot::ride::plot_ride(path, &title, &report)
            .map_err(|e| anyhow::anyhow!("--plot: {e}"))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json(&report))?);
    } else {
        print_text(&report);
    }
    Ok(())
}

fn json(r: &RideReport) -> serde_json::Value {
    serde_json::json!({
        "outcome": r.outcome.name(),
        "refusal": r.refusal,
        "phases": r.phases.iter().map(|p| serde_json::json!({
            "phase": p.phase.name(), "start_s": p.start_s, "end_s": p.end_s,
        })).collect::<Vec<_>>(),
        "standup_s": r.standup_s,
        "sitdown_s": r.sitdown_s,
        "peak_pitch_deg": r.peak_pitch_deg,
        "peak_force_n": r.peak_force_n,
        "touchdown_m_s": r.touchdown_m_s,
        "peak_seat_accel_m_s2": r.peak_seat_accel_m_s2,
        "max_force_step_n": r.max_force_step_n,
        "anti_tip_touched": r.anti_tip_touched,
        "nonfinite_commands": r.nonfinite_commands,
        "identified_user_kg": r.identified_user_kg,
    })
}

fn print_text(r: &RideReport) {
    println!(
        "outcome: {}{}",
        r.outcome.name(),
        r.refusal.map(|w| format!(" ({w})")).unwrap_or_default()
    );
    println!("{:<14} {:>8} {:>8}", "phase", "from s", "to s");
    for p in &r.phases {
        println!("{:<14} {:>8.3} {:>8.3}", p.phase.name(), p.start_s, p.end_s);
    }
    let opt = |v: Option<f64>, d: usize| v.map_or("—".into(), |x| format!("{x:.d$}"));
    println!(
        "stand-up {} s, sit-down {} s, peak pitch {:.2}°, peak force {:.1} N, touchdown {} m/s, peak seat acceleration {:.2} m/s², largest hand-over force step {:.1} N, user identified as {} kg",
        opt(r.standup_s, 2),
        opt(r.sitdown_s, 2),
        r.peak_pitch_deg,
        r.peak_force_n,
        opt(r.touchdown_m_s, 3),
        r.peak_seat_accel_m_s2,
        r.max_force_step_n,
        opt(r.identified_user_kg, 1),
    );
}

fn write_csv(path: &PathBuf, r: &RideReport) -> Result<()> {
    let mut w =
        csv::Writer::from_path(path).with_context(|| format!("--csv {}", path.display()))?;
    w.write_record([
        "t_s",
        "theta_deg",
        "z_m",
        "platform_m",
        "caster_hub_m",
        "caster_force_n",
        "u_n",
        "reference_deg",
        "authority",
        "phase",
    ])?;
    for s in &r.series {
        w.write_record([
            format!("{}", s.t_s),
            format!("{}", s.theta_rad.to_degrees()),
            format!("{}", s.z_m),
            format!("{}", s.platform_m),
            format!("{}", s.caster_hub_m),
            format!("{}", s.caster_force_n),
            format!("{}", s.force_n),
            format!("{}", s.reference_rad.to_degrees()),
            format!("{}", s.authority),
            s.phase.name().to_string(),
        ])?;
    }
    w.flush()
        .with_context(|| format!("--csv {}", path.display()))?;
    Ok(())
}
