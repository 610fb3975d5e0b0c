//! `cargo xtask pil [--json] [--steps N] [--check] [--target TRIPLE] [--profile]`: the
//! processor-in-the-loop test of the firmware (see firmware/README.md); and
//! `cargo xtask flash-tables [--check]`, which writes the firmware's fuzzy systems as flash
//! tables (`crates/upright-firmware/src/flash.rs`); and `cargo xtask docs [--quick --out DIR]
//! [--only LIST]`, which runs the release `upright` commands with `--json` (and this PIL test
//! when QEMU is installed) and regenerates the tables of the results pages in `docs/` (see
//! `docs.rs`).
//!
//! Builds the firmware for thumbv7em-none-eabihf (f32) and thumbv7m-none-eabi (Q16.48 fixed
//! point, and f32 in software), builds the instruction-counting QEMU plugin, then for each
//! controller variant: records a 10 s sensor trace of the host's f64 loop balancing the
//! simulated chair, replays it through the firmware under QEMU (instruction counts per step
//! between the step markers), compares the firmware's forces with the host's f64 forces, and
//! runs the firmware closed-loop against the simulated chair in lock step. `--check` exits
//! non-zero if an f32 trace is off by more than 1e-3 of its full scale, panic machinery is
//! reachable from the step, a closed loop fails to balance, or a budget is missed: the
//! Cortex-M4F's (instructions of the worst type-2 KM step, RAM, flash) or the FPU-less chip's
//! (every controller in software f32 on the Cortex-M3: 30,000 instructions in the worst step,
//! RAM, flash). `--target` runs one target only;
//! `--profile` also writes, next to each image, a histogram of the executed PCs inside the
//! counted steps (`<image>.<numeric>.hist`: `ADDR COUNT`, for `addr2line`).

mod docs;
mod elf;
mod flash;
mod trace;

use serde_json::{json, Value};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command as Cmd, Stdio};
use trace::{Command, Record, Variant, OUTPUT_LEN};
use upright_firmware::transition::Phase;

const F32_TOLERANCE: f64 = 1e-3;
const BUDGET_INSN_KM_M4F: u64 = 3000;
const BUDGET_RAM: u64 = 2048;
const BUDGET_FLASH: u64 = 48 * 1024;
/// The paper's own chip class, which has no FPU: a dsPIC30F4011 runs 30 MIPS, so 30,000
/// instructions per 1 ms step, with 48 KB of flash and 2 KB of RAM. Judged on the Cortex-M3
/// images in software f32 (the FPU-less build); a dsPIC's 16-bit instructions are not the
/// M3's, so the count is the budget's measure, not a dsPIC cycle count.
const BUDGET_INSN_NO_FPU: u64 = 30_000;
const THETA0_DEG: f64 = -5.0;
/// The PIL ride: how long it balances before it sits down, and its longest flight, s.
const RIDE_BALANCE_S: f64 = 2.0;
const RIDE_MAX_S: f64 = 40.0;
/// Periods in which the f32 ride may decide a threshold (a phase, the casters' command) apart
/// from the f64 host's, and how long after one the force is not compared (periods): rounding
/// moves a crossing by a period, and the hand-over's 0.5 s authority ramp (or the hold) then
/// runs a period apart.
const RIDE_DECISION_SLACK: usize = 10;
const RIDE_DECISION_SETTLE: usize = 600;
const SEED: u64 = 1;

struct Build {
    target: &'static str,
    numeric: &'static str,
    machine: &'static str,
    cpu: &'static str,
    fixed: bool,
}

const BUILDS: [Build; 3] = [
    Build {
        target: "thumbv7em-none-eabihf",
        numeric: "f32",
        machine: "mps2-an386",
        cpu: "cortex-m4",
        fixed: false,
    },
    Build {
        target: "thumbv7m-none-eabi",
        numeric: "fixed",
        machine: "lm3s6965evb",
        cpu: "cortex-m3",
        fixed: true,
    },
    Build {
        target: "thumbv7m-none-eabi",
        numeric: "f32",
        machine: "lm3s6965evb",
        cpu: "cortex-m3",
        fixed: false,
    },
];

#[derive(Debug)]
struct Options {
    json: bool,
    steps: usize,
    check: bool,
    profile: bool,
    target: Option<String>,
}

fn parse_args(args: &[String]) -> Result<Options, String> {
    let mut it = args.iter();
    match it.next().map(String::as_str) {
        Some("pil") => {}
        Some(other) => {
            return Err(format!(
                "unknown task `{other}` (the tasks are `pil`, `flash-tables` and `docs`)"
            ))
        }
        None => return Err(
            "usage: cargo xtask pil [--json] [--steps N] [--check] [--target TRIPLE] [--profile]"
                .into(),
        ),
    }
    let mut o = Options {
        json: false,
        steps: 10_000,
        check: false,
        profile: false,
        target: None,
    };
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => o.json = true,
            "--check" => o.check = true,
            "--profile" => o.profile = true,
            "--target" => {
                let v = it.next().ok_or("--target needs a target triple")?;
                if !BUILDS.iter().any(|b| b.target == v) {
                    return Err(format!("--target: not a firmware target: `{v}`"));
                }
                o.target = Some(v.clone());
            }
            "--steps" => {
                let v = it.next().ok_or("--steps needs a number")?;
                o.steps = v
                    .parse()
                    .ok()
                    .filter(|&n: &usize| (100..=200_000).contains(&n))
                    .ok_or_else(|| format!("--steps: expected 100..=200000, got `{v}`"))?;
            }
            other => return Err(format!("unknown option `{other}`")),
        }
    }
    Ok(o)
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn run(cmd: &mut Cmd, what: &str) -> Result<(), String> {
    let st = cmd
        .status()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if st.success() {
        Ok(())
    } else {
        Err(format!("{what}: failed ({st})"))
    }
}

fn target_dir(b: &Build) -> PathBuf {
    let base = std::env::var_os("PIL_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target").join("firmware"));
    base.join(b.numeric)
}

fn build_firmware(b: &Build) -> Result<PathBuf, String> {
    let td = target_dir(b);
    let mut cmd = Cmd::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cmd.current_dir(root().join("firmware"))
        .args(["build", "--release", "--target", b.target, "--target-dir"])
        .arg(&td)
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("RUSTFLAGS")
        .stdout(Stdio::null());
    if b.fixed {
        cmd.args(["--features", "fixed"]);
    }
    run(
        &mut cmd,
        &format!("building the firmware for {} ({})", b.target, b.numeric),
    )?;
    Ok(td.join(b.target).join("release"))
}

fn build_plugin() -> Result<PathBuf, String> {
    let out = root()
        .join("target")
        .join("firmware")
        .join("insn_between.so");
    if let Some(d) = out.parent() {
        std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
    }
    run(
        Cmd::new("gcc")
            .args([
                "-shared", "-fPIC", "-O2", "-Wall", "-Wextra", "-Werror", "-o",
            ])
            .arg(&out)
            .arg(root().join("firmware/plugin/insn_between.c")),
        "building the QEMU plugin (gcc)",
    )?;
    Ok(out)
}

fn qemu(b: &Build, elf: &Path) -> Cmd {
    let mut c = Cmd::new("qemu-system-arm");
    c.args(["-machine", b.machine, "-cpu", b.cpu])
        .args(["-display", "none", "-serial", "null", "-monitor", "none"])
        .args(["-semihosting-config", "enable=on,target=native"])
        // Virtual time from the instruction count, idle time skipped: SysTick fires as soon
        // as the previous step has finished, and runs are repeatable.
        .args(["-icount", "shift=0,sleep=off"])
        .arg("-kernel")
        .arg(elf);
    c
}

struct Replay<C = Command> {
    commands: Vec<C>,
    counts: Vec<u64>,
    step_stack: u64,
    init_stack: u64,
}

fn stderr_value(text: &str, key: &str) -> Result<u64, String> {
    text.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix('=')?.trim().parse().ok())
        .ok_or_else(|| format!("the firmware did not report `{key}` (its stderr: {text:?})"))
}

fn replay(
    b: &Build,
    elf: &Path,
    plugin: &Path,
    trace: &[Record],
    profile: bool,
) -> Result<Replay, String> {
    let bytes: Vec<u8> = trace.iter().flat_map(|r| r.encode()).collect();
    replay_bytes(
        b,
        elf,
        plugin,
        bytes,
        trace.len(),
        profile,
        Command::decode_all,
    )
}

/// Replays `records` records (`bytes`, in the image's wire format) through the image under
/// QEMU with the instruction-counting plugin; `decode` splits the output into commands.
fn replay_bytes<C>(
    b: &Build,
    elf: &Path,
    plugin: &Path,
    bytes: Vec<u8>,
    records: usize,
    profile: bool,
    decode: fn(&[u8]) -> Result<Vec<C>, String>,
) -> Result<Replay<C>, String> {
    let image = std::fs::read(elf).map_err(|e| format!("{}: {e}", elf.display()))?;
    let begin = elf::symbol(&image, "upright_step_begin")?;
    let end = elf::symbol(&image, "upright_step_end")?;
    let counts_path = elf.with_extension(format!("{}.counts", b.numeric));
    let mut cmd = qemu(b, elf);
    let mut plugin_args = format!(
        "{},begin={begin:#x},end={end:#x},out={}",
        plugin.display(),
        counts_path.display()
    );
    if profile {
        let hist = elf.with_extension(format!("{}.hist", b.numeric));
        plugin_args.push_str(&format!(",hist={}", hist.display()));
    }
    cmd.arg("-plugin").arg(plugin_args);
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            format!("cannot start qemu-system-arm (apt-get install qemu-system-arm): {e}")
        })?;
    let mut stdin = child.stdin.take().ok_or("no stdin")?;
    let writer = std::thread::spawn(move || stdin.write_all(&bytes));
    let mut out = Vec::new();
    child
        .stdout
        .take()
        .ok_or("no stdout")?
        .read_to_end(&mut out)
        .map_err(|e| e.to_string())?;
    let mut err = String::new();
    child
        .stderr
        .take()
        .ok_or("no stderr")?
        .read_to_string(&mut err)
        .map_err(|e| e.to_string())?;
    let status = child.wait().map_err(|e| e.to_string())?;
    let _ = writer.join();
    if !status.success() {
        return Err(format!(
            "{}: QEMU exited with {status}: {err}",
            elf.display()
        ));
    }
    let commands = decode(&out)?;
    let counts_text = std::fs::read_to_string(&counts_path)
        .map_err(|e| format!("{}: {e}", counts_path.display()))?;
    let counts: Vec<u64> = counts_text
        .lines()
        .map(|l| l.parse().map_err(|_| format!("bad count line `{l}`")))
        .collect::<Result<_, String>>()?;
    if counts.len() != records {
        return Err(format!(
            "the plugin counted {} steps for {records} records",
            counts.len(),
        ));
    }
    Ok(Replay {
        commands,
        counts,
        step_stack: stderr_value(&err, "step_stack_bytes")?,
        init_stack: stderr_value(&err, "init_stack_bytes")?,
    })
}

struct ClosedLoop {
    balanced: bool,
    max_abs_theta_deg: f64,
    final_window_max_abs_theta_deg: f64,
}

/// The firmware balances the simulated chair: one sensor record out, one command back, the
/// plant stepped by the host with the commanded duty.
fn closed_loop(b: &Build, elf: &Path, v: Variant, steps: usize) -> Result<ClosedLoop, String> {
    let mut child = qemu(b, elf)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("cannot start qemu-system-arm: {e}"))?;
    let mut stdin = child.stdin.take().ok_or("no stdin")?;
    let mut stdout = child.stdout.take().ok_or("no stdout")?;
    let mut chair = trace::Chair::new(v, THETA0_DEG.to_radians(), SEED + 1)?;
    let window = steps / 5;
    let (mut max_all, mut max_window) = (0.0f64, 0.0f64);
    let mut fell = false;
    for k in 0..steps {
        let r = chair.sense();
        stdin
            .write_all(&r.encode())
            .map_err(|e| format!("to QEMU: {e}"))?;
        stdin.flush().map_err(|e| e.to_string())?;
        let mut buf = [0u8; OUTPUT_LEN];
        stdout
            .read_exact(&mut buf)
            .map_err(|e| format!("from QEMU at step {k}: {e}"))?;
        let c = Command::decode(&buf);
        chair.actuate(c.duty);
        let th = chair.state().theta.to_degrees().abs();
        if !th.is_finite() || th > 60.0 {
            fell = true;
            break;
        }
        max_all = max_all.max(th);
        if k >= steps - window {
            max_window = max_window.max(th);
        }
    }
    drop(stdin);
    let _ = child.wait();
    Ok(ClosedLoop {
        balanced: !fell && max_all < 30.0 && max_window < 3.0,
        max_abs_theta_deg: max_all,
        final_window_max_abs_theta_deg: max_window,
    })
}

/// The `p` quantile (nearest rank) of sorted counts; 0 for none.
fn percentile(sorted: &[u64], p: f64) -> u64 {
    let i = (sorted.len().saturating_sub(1) as f64 * p).round() as usize;
    sorted
        .get(i.min(sorted.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0)
}

/// Median and maximum of counts; (0, 0) for none.
fn median_max(counts: impl IntoIterator<Item = u64>) -> (u64, u64) {
    let mut sorted: Vec<u64> = counts.into_iter().collect();
    sorted.sort_unstable();
    (
        percentile(&sorted, 0.5),
        sorted.last().copied().unwrap_or(0),
    )
}

/// `cargo xtask flash-tables [--check]`: writes the firmware's flash tables, or with
/// `--check` fails if the file in the tree differs from what would be written.
fn flash_tables(args: &[String]) -> Result<bool, String> {
    let check = match args {
        [] => false,
        [c] if c == "--check" => true,
        _ => return Err("usage: cargo xtask flash-tables [--check]".into()),
    };
    let text = flash::generate()?;
    let path = root().join(flash::PATH);
    if check {
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        if have != text {
            eprintln!(
                "{} is stale: run `cargo xtask flash-tables`",
                path.display()
            );
            return Ok(false);
        }
        return Ok(true);
    }
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(true)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("flash-tables") {
        match flash_tables(&args[1..]) {
            Ok(ok) => std::process::exit(if ok { 0 } else { 1 }),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        }
    }
    if args.first().map(String::as_str) == Some("docs") {
        let o = match docs::parse_docs_args(&args[1..]) {
            Ok(o) => o,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        };
        let run_pil = |quick: bool| {
            let o = Options {
                json: true,
                steps: if quick { 1000 } else { 10_000 },
                check: false,
                profile: false,
                target: None,
            };
            pil(&o).map(|(report, _)| report)
        };
        if let Err(e) = docs::docs(&root(), &o, run_pil) {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
        std::process::exit(0);
    }
    let o = match parse_args(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    match pil(&o) {
        Ok((report, ok)) => {
            if o.json {
                match serde_json::to_string_pretty(&report) {
                    Ok(text) => println!("{text}"),
                    Err(e) => {
                        eprintln!("error: {e}");
                        std::process::exit(1);
                    }
                }
            }
            std::process::exit(if ok { 0 } else { 1 })
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

/// The instruction budget a build is judged by, if any: the Cortex-M4F's 3,000 and the
/// FPU-less chip's 30,000 (the Cortex-M3 in software f32); the Q16.48 images are not judged.
fn budget_of(b: &Build) -> Option<u64> {
    match (b.target, b.numeric) {
        ("thumbv7em-none-eabihf", _) => Some(BUDGET_INSN_KM_M4F),
        ("thumbv7m-none-eabi", "f32") => Some(BUDGET_INSN_NO_FPU),
        _ => None,
    }
}

/// The budgets an image of `label` misses: instructions in its worst step (if `insn` is
/// judged), RAM and flash.
fn misses(label: &str, max: u64, insn: Option<u64>, ram: u64, flash: u64) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(limit) = insn.filter(|&l| max > l) {
        out.push(format!(
            "{label}: {max} instructions in the worst step > {limit}"
        ));
    }
    if ram > BUDGET_RAM {
        out.push(format!("{label}: RAM {ram} B > {BUDGET_RAM} B"));
    }
    if flash > BUDGET_FLASH {
        out.push(format!("{label}: flash {flash} B > {BUDGET_FLASH} B"));
    }
    out
}

/// Runs the PIL test; returns its JSON report and whether `--check` passes.
fn pil(o: &Options) -> Result<(Value, bool), String> {
    let plugin = build_plugin()?;
    let builds: Vec<&Build> = BUILDS
        .iter()
        .filter(|b| o.target.as_deref().is_none_or(|t| t == b.target))
        .collect();
    let mut dirs = Vec::new();
    for b in &builds {
        dirs.push(build_firmware(b)?);
    }
    let mut entries = Vec::new();
    let mut all_balanced = true;
    let mut failures = Vec::new();
    let mut budget_misses = Vec::new();
    let kalman_every = u64::from(upright_firmware::calibrated::loop_config().kalman_every);
    for v in Variant::ALL {
        let trace = trace::closed_loop_trace(v, THETA0_DEG.to_radians(), o.steps, SEED)?;
        let (reference, reference_modes) = trace::reference(v, &trace)?;
        let host_alarms = reference_modes.iter().filter(|&&m| m != 0).count();
        for (&b, dir) in builds.iter().zip(&dirs) {
            let elf_path = dir.join(v.binary());
            let image =
                std::fs::read(&elf_path).map_err(|e| format!("{}: {e}", elf_path.display()))?;
            let sizes = elf::sizes(&image)?;
            let reach = elf::reach_from(&image, "upright_control_step")?;
            let rp = replay(b, &elf_path, &plugin, &trace, o.profile)?;
            let fw: Vec<f64> = rp.commands.iter().map(|c| f64::from(c.force_n)).collect();
            let cmp = trace::compare(&fw, &reference)?;
            // The supervisor's decisions: the same as the host's, period by period (the trace
            // is a nominal flight: every period normal).
            let mode_mismatches = rp
                .commands
                .iter()
                .zip(&reference_modes)
                .filter(|(c, &m)| c.supervisor != m)
                .count();
            let fw_alarms = rp.commands.iter().filter(|c| c.supervisor != 0).count();
            let split = |kalman: bool| {
                median_max(
                    (0u64..)
                        .zip(&rp.counts)
                        .filter(|(k, _)| (k % kalman_every == 0) == kalman)
                        .map(|(_, &c)| c),
                )
            };
            let (kalman_median, kalman_max) = split(true);
            let (other_median, other_max) = split(false);
            let cl = closed_loop(b, &elf_path, v, o.steps)?;
            all_balanced &= cl.balanced;
            let ram = sizes.statics() + rp.step_stack;
            let (median, max) = median_max(rp.counts.iter().copied());
            let min = rp.counts.iter().copied().min().unwrap_or(0);
            let label = format!("{} {} {}", b.target, b.numeric, v.name());
            if b.numeric == "f32" && cmp.max_rel_error > F32_TOLERANCE {
                failures.push(format!(
                    "{label}: max_rel_error {:.3e} > {F32_TOLERANCE}",
                    cmp.max_rel_error
                ));
            }
            if b.numeric == "f32" && mode_mismatches > 0 {
                failures.push(format!(
                    "{label}: the supervisor's mode differs from the host's in {mode_mismatches} periods"
                ));
            }
            if !reach.panics.is_empty() {
                failures.push(format!(
                    "{label}: panic machinery reachable from the step: {:?}",
                    reach.panics
                ));
            }
            if !cl.balanced {
                failures.push(format!("{label}: closed loop did not balance"));
            }
            if let Some(insn) = budget_of(b) {
                // The Cortex-M4F's instruction budget is the type-2 KM step's; the FPU-less
                // chip's is every controller's.
                let judged =
                    (b.target != "thumbv7em-none-eabihf" || v == Variant::Type2Km).then_some(insn);
                budget_misses.extend(misses(&label, max, judged, ram, sizes.flash()));
            }
            entries.push(json!({
                "target": b.target,
                "numeric": b.numeric,
                "controller": v.name(),
                "max_rel_error": cmp.max_rel_error,
                "max_rel_error_per_sample_floor_1n": cmp.max_rel_error_per_sample,
                "max_abs_error_n": cmp.max_abs_error_n,
                "peak_force_n": cmp.peak_ref_n,
                "supervisor_mode_mismatches": mode_mismatches,
                "supervisor_non_normal_periods": fw_alarms,
                "host_supervisor_non_normal_periods": host_alarms,
                "insn_per_step_min": min,
                "insn_per_step_median": median,
                "insn_per_step_max": max,
                "insn_per_step_median_kalman": kalman_median,
                "insn_per_step_max_kalman": kalman_max,
                "insn_per_step_median_other": other_median,
                "insn_per_step_max_other": other_max,
                "flash_bytes": sizes.flash(),
                "ram_bytes": ram,
                "statics_bytes": sizes.statics(),
                "step_stack_bytes": rp.step_stack,
                "init_stack_bytes": rp.init_stack,
                "vector_table_bytes": sizes.vector_table,
                "panic_reachable_from_step": !reach.panics.is_empty(),
                "functions_reachable_from_step": reach.reachable.len(),
                "panic_symbols_in_image": reach.panics_in_image,
                "closed_loop_balanced": cl.balanced,
                "closed_loop_max_abs_theta_deg": cl.max_abs_theta_deg,
                "closed_loop_last_2s_max_abs_theta_deg": cl.final_window_max_abs_theta_deg,
            }));
            if !o.json {
                eprintln!(
                    "{label:<40} rel err {:.2e}  insn min/med/max {}/{}/{}  flash {} B  RAM {} B  balanced {}",
                    cmp.max_rel_error,
                    min,
                    median,
                    max,
                    sizes.flash(),
                    ram,
                    cl.balanced
                );
            }
        }
    }
    // The whole ride: stand up, balance, sit down, through the transition and the supervisor.
    let (ride_trace, ride_flown) = trace::ride_flight(RIDE_BALANCE_S, RIDE_MAX_S, SEED)?;
    let ride_ref = trace::ride_reference(&ride_trace)?;
    if ride_ref != ride_flown {
        failures.push("ride: the host loop on the decoded records differs from its flight".into());
    }
    let mut ride_entries = Vec::new();
    for (&b, dir) in builds.iter().zip(&dirs) {
        let elf_path = dir.join("pil-ride");
        let image = std::fs::read(&elf_path).map_err(|e| format!("{}: {e}", elf_path.display()))?;
        let sizes = elf::sizes(&image)?;
        let reach = elf::reach_from(&image, "upright_control_step")?;
        let bytes: Vec<u8> = ride_trace.iter().flat_map(|r| r.encode()).collect();
        let rp = replay_bytes(
            b,
            &elf_path,
            &plugin,
            bytes,
            ride_trace.len(),
            o.profile,
            trace::RideCommandRecord::decode_all,
        )?;
        // A decision on a threshold (a phase change, the casters' command) can fall a period
        // apart in f32 and f64; the force is compared away from such periods, and the periods
        // themselves are counted.
        let decided_apart: Vec<bool> = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .map(|(c, r)| c.phase != r.phase || c.caster != r.caster)
            .collect();
        let near_apart = |k: usize| {
            decided_apart
                .get(k.saturating_sub(RIDE_DECISION_SETTLE)..=k)
                .is_some_and(|w| w.iter().any(|&d| d))
        };
        let (fw, host): (Vec<f64>, Vec<f64>) = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .enumerate()
            .filter(|(k, _)| !near_apart(*k))
            .map(|(_, (c, r))| (f64::from(c.base.force_n), r.force_n))
            .unzip();
        let cmp = trace::compare(&fw, &host)?;
        let all_fw: Vec<f64> = rp
            .commands
            .iter()
            .map(|c| f64::from(c.base.force_n))
            .collect();
        let all_host: Vec<f64> = ride_ref.iter().map(|r| r.force_n).collect();
        let cmp_all = trace::compare(&all_fw, &all_host)?;
        let phase_mismatches = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .filter(|(c, r)| c.phase != r.phase)
            .count();
        let caster_mismatches = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .filter(|(c, r)| c.caster != r.caster)
            .count();
        let mode_mismatches = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .filter(|(c, r)| c.base.supervisor != r.supervisor)
            .count();
        let platform_duty_error = rp
            .commands
            .iter()
            .zip(&ride_ref)
            .map(|(c, r)| (f64::from(c.platform_duty) - r.platform_duty).abs())
            .fold(0.0, f64::max);
        let nonfinite = rp
            .commands
            .iter()
            .filter(|c| !c.base.force_n.is_finite() || !c.platform_duty.is_finite())
            .count();
        let ram = sizes.statics() + rp.step_stack;
        let (median, max) = median_max(rp.counts.iter().copied());
        let label = format!("{} {} ride", b.target, b.numeric);
        if b.numeric == "f32" {
            if cmp.max_rel_error > F32_TOLERANCE {
                failures.push(format!(
                    "{label}: max_rel_error {:.3e} > {F32_TOLERANCE}",
                    cmp.max_rel_error
                ));
            }
            if phase_mismatches + caster_mismatches > RIDE_DECISION_SLACK || mode_mismatches > 0 {
                failures.push(format!(
                    "{label}: the phase, caster command or supervisor mode differs from the host's in {phase_mismatches}, {caster_mismatches}, {mode_mismatches} periods (at most {RIDE_DECISION_SLACK} phase and caster periods allowed)"
                ));
            }
        }
        if nonfinite > 0 {
            failures.push(format!("{label}: {nonfinite} non-finite commands"));
        }
        if !reach.panics.is_empty() {
            failures.push(format!(
                "{label}: panic machinery reachable from the step: {:?}",
                reach.panics
            ));
        }
        if let Some(insn) = budget_of(b) {
            budget_misses.extend(misses(&label, max, Some(insn), ram, sizes.flash()));
        }
        // The worst step of each phase, as the host's loop ran it.
        let mut per_phase = serde_json::Map::new();
        for phase in [
            Phase::FourWheel,
            Phase::ShiftingBack,
            Phase::LiftOff,
            Phase::Balancing,
            Phase::Landing,
        ] {
            let code = trace::phase_code(phase);
            let (median, max) = median_max(
                rp.counts
                    .iter()
                    .zip(&ride_ref)
                    .filter(|(_, r)| r.phase == code)
                    .map(|(&c, _)| c),
            );
            per_phase.insert(phase.name().into(), json!({"median": median, "max": max}));
        }
        if !o.json {
            eprintln!(
                "{label:<40} rel err {:.2e}  insn med/max {median}/{max}  flash {} B  RAM {ram} B  phase mismatches {phase_mismatches}",
                cmp.max_rel_error,
                sizes.flash(),
            );
        }
        ride_entries.push(json!({
            "target": b.target,
            "numeric": b.numeric,
            "steps": ride_trace.len(),
            "max_rel_error": cmp.max_rel_error,
            "max_abs_error_n": cmp.max_abs_error_n,
            "max_abs_error_n_all_periods": cmp_all.max_abs_error_n,
            "periods_compared": fw.len(),
            "peak_force_n": cmp.peak_ref_n,
            "platform_duty_max_abs_error": platform_duty_error,
            "phase_mismatches": phase_mismatches,
            "caster_mismatches": caster_mismatches,
            "supervisor_mode_mismatches": mode_mismatches,
            "nonfinite_commands": nonfinite,
            "insn_per_step_median": median,
            "insn_per_step_max": max,
            "insn_per_step_by_phase": per_phase,
            "flash_bytes": sizes.flash(),
            "ram_bytes": ram,
            "statics_bytes": sizes.statics(),
            "step_stack_bytes": rp.step_stack,
            "init_stack_bytes": rp.init_stack,
            "panic_reachable_from_step": !reach.panics.is_empty(),
            "functions_reachable_from_step": reach.reachable.len(),
        }));
    }
    let report: Value = json!({
        "targets": entries,
        "ride": {
            "what": format!("the improved design under the stand-up transition and the supervisor (pil-ride): the host's f64 ride loop stands the simulated chair up from four wheels (its own sensors, 50 kg on cement, seed {SEED}), balances {RIDE_BALANCE_S} s and sits it down; the trace is replayed through each image and compared period by period (force, platform duty, caster command, phase, supervisor mode); budgets as the balance images': the Cortex-M4F's instructions, RAM and flash, and the FPU-less chip's on the Cortex-M3 in software f32"),
            "decisions": format!("an f32 image may decide a phase or caster threshold in up to {RIDE_DECISION_SLACK} periods apart from the f64 host (rounding moves a crossing by a period); its force is compared except in the {RIDE_DECISION_SETTLE} periods after such a period (max_abs_error_n_all_periods includes them)"),
            "targets": ride_entries,
        },
        "closed_loop_balanced": all_balanced,
        "trace": {"steps": o.steps, "dt_s": 1e-3, "theta0_deg": THETA0_DEG, "sensors": "noisy", "seed": SEED,
                  "max_rel_error": "max over steps of |fw - f64| / max over steps of |f64| (relative to the trace's full scale)",
                  "max_rel_error_per_sample_floor_1n": "max over steps of |fw - f64| / max(|f64|, 1 N) (relative to each sample)",
                  "f32_tolerance": F32_TOLERANCE,
                  "f32_tolerance_applies_to": "max_rel_error",
                  "why": "the force crosses zero and settles near 0 N, where a per-sample relative error divides by ~0 and measures rounding of a near-zero difference, not tracking; the error is therefore judged relative to the trace's full scale (its peak force), and the per-sample figure is reported beside it"},
        "kalman_steps": format!("every {kalman_every}th step (tick % {kalman_every} == 0, the first included) runs the tilt filter; insn_per_step_*_kalman / _other split the counts by that"),
        "budgets": {"m4f_type2_km_insn_per_step": BUDGET_INSN_KM_M4F, "ram_bytes": BUDGET_RAM, "flash_bytes": BUDGET_FLASH,
                    "no_fpu_insn_per_step": BUDGET_INSN_NO_FPU,
                    "no_fpu_applies_to": "every controller on thumbv7m-none-eabi in software f32 (the FPU-less build; the paper's dsPIC30F4011: 30 MIPS, 48 KB flash, 2 KB RAM), with the same RAM and flash budgets; the Q16.48 fixed-point images are reported, not judged"},
        "budget_misses": budget_misses,
        "failures": failures,
    });
    if !o.json {
        for m in &budget_misses {
            eprintln!("budget missed: {m}");
        }
        for f in &failures {
            eprintln!("FAILED: {f}");
        }
    }
    let ok = !o.check || (failures.is_empty() && budget_misses.is_empty());
    Ok((report, ok))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn arguments_are_checked() {
        let o = parse_args(&args(&["pil", "--json", "--steps", "500", "--check"])).unwrap();
        assert!(o.json && o.check && !o.profile && o.steps == 500 && o.target.is_none());
        assert!(parse_args(&args(&["pil", "--enforce-budgets"])).is_err());
        let o = parse_args(&args(&[
            "pil",
            "--target",
            "thumbv7m-none-eabi",
            "--profile",
        ]))
        .unwrap();
        assert!(o.profile && o.target.as_deref() == Some("thumbv7m-none-eabi"));
        assert!(parse_args(&args(&["pil", "--target", "x86_64"])).is_err());
        assert!(parse_args(&args(&["pil", "--steps", "5"]))
            .unwrap_err()
            .contains("100..=200000"));
        assert!(parse_args(&args(&["pil", "--bogus"]))
            .unwrap_err()
            .contains("--bogus"));
        assert!(parse_args(&args(&["build"]))
            .unwrap_err()
            .contains("unknown task"));
        assert!(parse_args(&[]).is_err());
    }

    #[test]
    fn percentiles_of_sorted_counts() {
        let v = [1, 2, 3, 4, 100];
        assert_eq!(percentile(&v, 0.5), 3);
        assert_eq!(percentile(&v, 1.0), 100);
        assert_eq!(percentile(&[], 0.5), 0);
        assert_eq!(median_max([5, 1, 9, 3]), (5, 9));
        assert_eq!(median_max([]), (0, 0));
        assert_eq!(percentile(&[7], 0.5), 7);
    }

    #[test]
    fn stderr_values_are_parsed_or_refused() {
        let t = "steps=10\ninit_stack_bytes=600\nstep_stack_bytes=504\n";
        assert_eq!(stderr_value(t, "step_stack_bytes").unwrap(), 504);
        assert!(stderr_value("garbage", "step_stack_bytes").is_err());
    }
}
