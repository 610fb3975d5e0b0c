//! The processor-in-the-loop (PIL) board and runtime shared by the `pil-*` binaries.
//!
//! A binary picks a loop — the paper's [`PaperLoop`] with one of its controllers, or the improved
//! design's [`UprightLoop`]; [`pil_firmware!`] expands the `cortex-m-rt` entry point and the
//! SysTick handler. The entry paints the stack, starts SysTick at 1 kHz and sleeps; each tick
//! reads one sensor record from the host over semihosting (stdin), runs the loop's `step`
//! (`upright_firmware::ControlLoop::step` or `DesignLoop::step`) between the two marker functions
//! [`upright_step_begin`] and [`upright_step_end`] (the instruction-counting plugin counts what
//! runs between them), and writes one command record back (stdout). At end of input it reports
//! the stack high-water mark on stderr and exits through semihosting.
//!
//! Wire format, little-endian: host → firmware [`INPUT_LEN`] bytes `flags: u32` (bit 0 gyro read
//! failed, bit 1 tilt read failed, bit 2 encoder read failed, bit 3 tilt not read this tick,
//! bit 4 no bus voltage), `gyro_sequence: u32`, `gyro_rad_s: f32`, `tilt_sequence: u32`,
//! `tilt_rad: f32`, `position_counts: i32`, `velocity_counts_per_s: i32`, `bus_voltage_v: f32`; firmware → host [`OUTPUT_LEN`] bytes
//! `force_n: f32`, `theta_hat_rad: f32`, `u_theta_n: f32`, `duty: i16`, `fault: u8`
//! (`Fault::code`), `kalman: u8` (0 = did not run, 1 ok, 2 accel rejected, 3 gyro rejected,
//! 4 both), `supervisor: u8` (`Mode::code`: the safety supervisor's mode and reason).
//!
//! The ride image (`pil-ride`: the improved design under the stand-up transition,
//! `upright_firmware::ride::RideLoop`) reads [`RIDE_INPUT_LEN`] bytes: the record above, then
//! `platform_m: f32` and `stand: u32` (bit 0 platform not read, bit 1 casters loaded, bit 2
//! load switch not read, bit 3 casters at their lowered end, bit 4 at their raised end, bits
//! 8–9 the user's request: 1 stand up, 2 sit down); it writes [`RIDE_OUTPUT_LEN`] bytes: the
//! command above, then `platform_duty: f32`, `caster: u8` (0 hold, 1 raise, 2 lower) and
//! `phase: u8` (0 four wheels, 1 shifting back, 2 lift-off, 3 balancing, 4 landing).
#![no_std]

use core::arch::asm;
use core::ptr::{addr_of, addr_of_mut};
use cortex_m_semihosting::{debug, nr, syscall};
use upright_control::{BalanceController, UprightController};
use upright_estimation::{CompensatedTilt, SensorStatus};
use upright_firmware::calibrated;
use upright_firmware::ride::{RideLoop, RideStep, StandReadings};
use upright_firmware::transition::{CasterCommand, Handover, Phase, RideRequest};
use upright_firmware::{
    ControlLoop, DesignLoop, EncoderReading, Fault, Reading, Readings, SafetySupervisor, StepOutput,
};

pub use cortex_m;
pub use cortex_m_rt;
pub use upright_control;
pub use upright_firmware;
pub use upright_fuzzy;

/// The working precision of this build: `f32`, or Q16.48 fixed point with feature `fixed`.
#[cfg(not(feature = "fixed"))]
pub type R = f32;
/// The calibrated fuzzy systems in this build's precision, as `static` tables in flash
/// (generated on the host by `cargo xtask flash-tables`).
#[cfg(feature = "fixed")]
pub use upright_firmware::flash::fixed as tables;
/// The calibrated fuzzy systems in this build's precision, as `static` tables in flash
/// (generated on the host by `cargo xtask flash-tables`).
#[cfg(not(feature = "fixed"))]
pub use upright_firmware::flash::float as tables;
/// The working precision of this build: `f32`, or Q16.48 fixed point with feature `fixed`.
#[cfg(feature = "fixed")]
pub type R = upright_num::Fixed64;

/// Bytes per sensor record.
pub const INPUT_LEN: usize = 32;
/// Bytes per command record.
pub const OUTPUT_LEN: usize = 17;
/// Bytes per sensor record of the ride image.
pub const RIDE_INPUT_LEN: usize = 40;
/// Bytes per command record of the ride image.
pub const RIDE_OUTPUT_LEN: usize = 23;

/// Written by the markers so their bodies differ and have an effect.
static mut MARK: u32 = 0;

/// Marks the start of a control step for the instruction-counting plugin.
#[no_mangle]
#[inline(never)]
pub extern "C" fn upright_step_begin() {
    // SAFETY: a single-threaded store; the asm is a compiler barrier (it may touch any memory),
    // so nothing of the step moves before this call.
    unsafe {
        addr_of_mut!(MARK).write_volatile(0xB0);
        asm!("nop");
    }
}

/// Marks the end of a control step for the instruction-counting plugin.
#[no_mangle]
#[inline(never)]
pub extern "C" fn upright_step_end() {
    // SAFETY: as for `upright_step_begin`; the body differs so the linker cannot merge them.
    unsafe {
        addr_of_mut!(MARK).write_volatile(0xE0);
        asm!("nop", "nop");
    }
}

const PAINT: u32 = 0xA5A5_5A5A;

extern "C" {
    static mut __sheap: u32;
    static _stack_start: u32;
}

/// Fills the unused stack (from the end of the statics to a little below the current stack
/// pointer) with a pattern, so [`stack_high_water`] can find the deepest word ever written.
///
/// # Safety
/// Call early in `main` with interrupts not yet enabled, or from the only interrupt handler:
/// it overwrites everything below the current stack pointer.
pub unsafe fn paint_stack() {
    let bottom = addr_of_mut!(__sheap) as usize;
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = bottom;
    while p + 64 < sp {
        (p as *mut u32).write_volatile(PAINT);
        p += 4;
    }
}

/// Bytes of stack ever used: from the top of RAM down to the deepest overwritten painted word.
pub fn stack_high_water() -> usize {
    // SAFETY: reads of the painted region, which lies inside RAM between the statics and the
    // stack top; nothing else owns it.
    unsafe {
        let bottom = addr_of_mut!(__sheap) as usize;
        let top = addr_of!(_stack_start) as usize;
        let mut p = bottom;
        while p < top && (p as *const u32).read_volatile() == PAINT {
            p += 4;
        }
        top - p
    }
}

fn open(name: &[u8], mode: usize) -> isize {
    // SAFETY: semihosting SYS_OPEN with a NUL-terminated name and its length without the NUL.
    unsafe { syscall!(OPEN, name.as_ptr(), mode, name.len() - 1) as isize }
}

/// The semihosting console: stdin, stdout and stderr of the QEMU process.
pub struct Host {
    stdin: usize,
    stdout: usize,
    stderr: usize,
}

impl Host {
    /// Opens the three streams (`:tt` in modes r, w, a).
    pub fn open() -> Option<Self> {
        let stdin = open(b":tt\0", nr::open::R);
        let stdout = open(b":tt\0", nr::open::W_TRUNC);
        let stderr = open(b":tt\0", nr::open::W_APPEND);
        if stdin < 0 || stdout < 0 || stderr < 0 {
            return None;
        }
        Some(Host {
            stdin: stdin as usize,
            stdout: stdout as usize,
            stderr: stderr as usize,
        })
    }

    /// Fills `buf` from stdin; `false` at end of input (or a short final record).
    pub fn read_exact(&mut self, buf: &mut [u8]) -> bool {
        let mut done = 0;
        while let Some(rest) = buf.get_mut(done..) {
            if rest.is_empty() {
                break;
            }
            // SAFETY: SYS_READ into a live buffer of the given length; returns bytes NOT read.
            let not_read = unsafe { syscall!(READ, self.stdin, rest.as_mut_ptr(), rest.len()) };
            let got = rest.len().saturating_sub(not_read);
            if got == 0 {
                return false;
            }
            done += got;
        }
        true
    }

    fn write(fd: usize, buf: &[u8]) {
        // SAFETY: SYS_WRITE from a live buffer of the given length.
        unsafe {
            syscall!(WRITE, fd, buf.as_ptr(), buf.len());
        }
    }

    /// Writes to stdout.
    pub fn out(&mut self, buf: &[u8]) {
        Self::write(self.stdout, buf)
    }

    /// Writes to stderr.
    pub fn err(&mut self, buf: &[u8]) {
        Self::write(self.stderr, buf)
    }
}

#[inline(always)]
fn word(b: &[u8], i: usize) -> [u8; 4] {
    let mut w = [0u8; 4];
    for (k, o) in w.iter_mut().enumerate() {
        *o = b.get(i + k).copied().unwrap_or(0);
    }
    w
}

/// Decodes one sensor record.
pub fn decode(b: &[u8; INPUT_LEN]) -> Readings {
    let flags = u32::from_le_bytes(word(b, 0));
    let gyro = Reading {
        sequence: u32::from_le_bytes(word(b, 4)),
        value: f32::from_le_bytes(word(b, 8)),
    };
    let tilt = Reading {
        sequence: u32::from_le_bytes(word(b, 12)),
        value: f32::from_le_bytes(word(b, 16)),
    };
    let encoder = EncoderReading {
        position_counts: i32::from_le_bytes(word(b, 20)),
        velocity_counts_per_s: i32::from_le_bytes(word(b, 24)),
    };
    Readings {
        gyro: (flags & 1 == 0).then_some(gyro),
        tilt: (flags & 0b1010 == 0).then_some(tilt),
        encoder: (flags & 4 == 0).then_some(encoder),
        bus_voltage: (flags & 0b1_0000 == 0).then_some(Reading {
            sequence: u32::from_le_bytes(word(b, 4)),
            value: f32::from_le_bytes(word(b, 28)),
        }),
    }
}

/// Encodes one command record.
pub fn encode(o: &StepOutput<R>) -> [u8; OUTPUT_LEN] {
    use upright_num::Real;
    let [f0, f1, f2, f3] = o.force.to_f32().to_le_bytes();
    let [t0, t1, t2, t3] = o.theta_hat.to_f32().to_le_bytes();
    let [u0, u1, u2, u3] = o.u_theta.to_f32().to_le_bytes();
    let [d0, d1] = o.duty.to_le_bytes();
    let kalman = match o.kalman {
        None => 0,
        Some(SensorStatus::Ok) => 1,
        Some(SensorStatus::AccelRejected) => 2,
        Some(SensorStatus::GyroRejected) => 3,
        Some(SensorStatus::BothRejected) => 4,
    };
    [
        f0,
        f1,
        f2,
        f3,
        t0,
        t1,
        t2,
        t3,
        u0,
        u1,
        u2,
        u3,
        d0,
        d1,
        Fault::code(o.fault),
        kalman,
        o.supervisor.code(),
    ]
}

/// One sensor record of the ride image: the balance loop's readings, the stand-up mechanism's,
/// the user's request.
#[derive(Clone, Copy, Debug)]
pub struct RideRecord {
    /// The balance loop's readings.
    pub readings: Readings,
    /// The mechanism's.
    pub stand: StandReadings,
    /// The user's request.
    pub request: RideRequest,
}

/// Decodes one ride record.
pub fn decode_ride(b: &[u8; RIDE_INPUT_LEN]) -> RideRecord {
    let mut base = [0u8; INPUT_LEN];
    for (o, i) in base.iter_mut().zip(b.iter()) {
        *o = *i;
    }
    let platform = f32::from_le_bytes(word(b, 32));
    let flags = u32::from_le_bytes(word(b, 36));
    RideRecord {
        readings: decode(&base),
        stand: StandReadings {
            platform_m: (flags & 1 == 0).then_some(platform),
            caster_loaded: (flags & 0b100 == 0).then_some(flags & 0b10 != 0),
            caster_ends: (flags & 0b1000 != 0, flags & 0b1_0000 != 0),
        },
        request: match (flags >> 8) & 0b11 {
            1 => RideRequest::StandUp,
            2 => RideRequest::SitDown,
            _ => RideRequest::None,
        },
    }
}

/// Encodes one ride command record.
pub fn encode_ride(o: &RideStep<R>) -> [u8; RIDE_OUTPUT_LEN] {
    use upright_num::Real;
    let mut b = [0u8; RIDE_OUTPUT_LEN];
    for (d, s) in b.iter_mut().zip(encode(&o.step).iter()) {
        *d = *s;
    }
    for (d, s) in b
        .iter_mut()
        .skip(OUTPUT_LEN)
        .zip(o.ride.platform_duty.to_f32().to_le_bytes())
    {
        *d = s;
    }
    let caster = match o.ride.caster {
        CasterCommand::Hold => 0,
        CasterCommand::Raise => 1,
        CasterCommand::Lower => 2,
    };
    let phase = match o.ride.phase {
        Phase::FourWheel => 0,
        Phase::ShiftingBack => 1,
        Phase::LiftOff => 2,
        Phase::Balancing => 3,
        Phase::Landing => 4,
    };
    if let Some(x) = b.get_mut(OUTPUT_LEN + 4) {
        *x = caster;
    }
    if let Some(x) = b.get_mut(OUTPUT_LEN + 5) {
        *x = phase;
    }
    b
}

/// Writes a decimal number.
fn write_usize(host: &mut Host, label: &[u8], mut v: usize) {
    let mut digits = [0u8; 20];
    let mut start = digits.len();
    for d in digits.iter_mut().rev() {
        *d = b'0' + (v % 10) as u8;
        start -= 1;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    host.err(label);
    host.err(digits.get(start..).unwrap_or(&[]));
    host.err(b"\n");
}

/// The paper's loop (its one-state filter, Table-4 schedule) with controller `C`, under the
/// safety supervisor.
pub type PaperLoop<C> = ControlLoop<R, C, SafetySupervisor<R>>;

/// The improved design's loop: the compensated two-state filter and the LQR with integral
/// action, on motor encoders read relative to the chair, under the safety supervisor.
pub type UprightLoop = DesignLoop<R, CompensatedTilt<R>, UprightController<R>, SafetySupervisor<R>>;

/// The safety supervisor with the chair's thresholds (`calibrated::supervisor_config`).
pub fn supervisor() -> Option<SafetySupervisor<R>> {
    SafetySupervisor::new(&calibrated::supervisor_config()).ok()
}

/// The paper's loop around `controller`, with the calibrated filter, loop configuration and
/// supervisor.
pub fn paper_loop<C: BalanceController<R>>(controller: Option<C>) -> Option<PaperLoop<C>> {
    let kalman = calibrated::kalman::<R>().ok()?;
    ControlLoop::new(
        &calibrated::loop_config(),
        kalman,
        controller?,
        supervisor()?,
    )
    .ok()
}

/// The improved design's loop with its drive model and supervisor, its constants from
/// `upright_firmware::calibrated`.
pub fn upright_loop() -> Option<UprightLoop> {
    let config = calibrated::design_loop_config();
    let drive = upright_firmware::DriveModel::new(&calibrated::design_drive_params()).ok()?;
    DesignLoop::new(
        &config,
        calibrated::upright_filter::<R>().ok()?,
        calibrated::upright_controller::<R>(),
        supervisor()?,
    )
    .ok()
    .map(|l| l.with_drive(drive))
}

/// The ride: the improved design's loop, its controller handed over to and from the wheel
/// hold by the stand-up transition, under the safety supervisor.
pub type UprightRideLoop =
    RideLoop<R, CompensatedTilt<R>, UprightController<R>, SafetySupervisor<R>>;

/// The ride loop with the calibrated transition (`calibrated::ride_transition_config`).
pub fn ride_loop() -> Option<UprightRideLoop> {
    let config = calibrated::design_loop_config();
    let drive = upright_firmware::DriveModel::new(&calibrated::design_drive_params()).ok()?;
    let transition = calibrated::ride_transition_config::<R>();
    let controller = Handover::new(calibrated::upright_controller::<R>(), transition.hold_gains);
    let balance = DesignLoop::new(
        &config,
        calibrated::upright_filter::<R>().ok()?,
        controller,
        supervisor()?,
    )
    .ok()?
    .with_drive(drive);
    let dt = <R as upright_num::Real>::from_f64(config.base.control_dt_s);
    Some(RideLoop::new(balance, transition, dt))
}

/// The step as the binary instantiates it (an out-of-line `upright_control_step`), on a
/// decoded record `I`, returning `O`.
pub type StepFn<L, I, O> = fn(&mut L, &I) -> O;

/// The state the SysTick handler owns.
pub struct Pil<L> {
    host: Host,
    control: L,
    steps: usize,
    init_stack: usize,
}

impl<L> Pil<L> {
    /// Builds the state into `slot` out of line, so the large temporaries of construction
    /// live in this function's frame and not in every SysTick's.
    #[inline(never)]
    pub fn init(slot: &mut Option<Self>, build: fn() -> Option<L>) {
        *slot = Some(Self::new(build()));
    }

    /// Called by the handler once `init` has returned: records the stack construction used and
    /// paints the stack again, so the end-of-run mark belongs to the control steps alone.
    pub fn after_init(&mut self) {
        self.init_stack = stack_high_water();
        // SAFETY: paints only below the current stack pointer (minus a margin), which no live
        // frame uses; SysTick cannot preempt itself.
        unsafe { paint_stack() };
    }

    /// Opens the console and takes the built loop; exits with failure (after a message) if
    /// either failed.
    pub fn new(control: Option<L>) -> Self {
        let Some(mut host) = Host::open() else {
            debug::exit(debug::EXIT_FAILURE);
            halt()
        };
        let Some(control) = control else {
            host.err(b"error: the calibrated design did not build\n");
            debug::exit(debug::EXIT_FAILURE);
            halt()
        };
        Pil {
            host,
            control,
            steps: 0,
            init_stack: 0,
        }
    }

    /// One SysTick: read a record of `N` bytes, `decode` it, `step` (between the markers),
    /// `encode` and write the `M` bytes; at end of input, report and exit.
    pub fn tick<I, O, const N: usize, const M: usize>(
        &mut self,
        decode: fn(&[u8; N]) -> I,
        step: StepFn<L, I, O>,
        encode: fn(&O) -> [u8; M],
    ) {
        let mut rec = [0u8; N];
        if !self.host.read_exact(&mut rec) {
            write_usize(&mut self.host, b"steps=", self.steps);
            write_usize(&mut self.host, b"init_stack_bytes=", self.init_stack);
            write_usize(&mut self.host, b"step_stack_bytes=", stack_high_water());
            debug::exit(debug::EXIT_SUCCESS);
            halt()
        }
        let input = decode(&rec);
        upright_step_begin();
        let out = step(&mut self.control, &input);
        upright_step_end();
        self.host.out(&encode(&out));
        self.steps += 1;
    }
}

/// Sleeps forever (after a semihosting exit, which QEMU does not return from).
pub fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// SysTick reload for 1 kHz at the given core clock.
pub const fn reload_for_1khz(core_hz: u32) -> u32 {
    core_hz / 1000 - 1
}

/// Expands the firmware's entry point and 1 kHz SysTick handler for one loop:
/// `pil_firmware!(LoopType, || -> Option<LoopType> { build })` for a balance loop on the
/// balance records; `pil_firmware!(LoopType, build, Input, Output, decode, step, encode)` for
/// another record format (the ride's).
#[macro_export]
macro_rules! pil_firmware {
    ($loop:ty, $build:expr) => {
        $crate::pil_firmware!(
            $loop,
            $build,
            $crate::upright_firmware::Readings,
            $crate::upright_firmware::StepOutput<$crate::R>,
            $crate::decode,
            |c: &mut $loop, r: &$crate::upright_firmware::Readings| c.step(r),
            $crate::encode
        );
    };
    ($loop:ty, $build:expr, $input:ty, $output:ty, $decode:path, $step:expr, $encode:path) => {
        use panic_halt as _;
        use $crate::cortex_m_rt::{entry, exception};

        #[entry]
        fn main() -> ! {
            // SAFETY: first thing in main, before SysTick is enabled.
            unsafe { $crate::paint_stack() };
            let mut p = $crate::cortex_m::Peripherals::take().unwrap_or_else(|| $crate::halt());
            p.SYST
                .set_clock_source($crate::cortex_m::peripheral::syst::SystClkSource::Core);
            // 12 MHz (the LM3S6965's PLL-less clock in QEMU); the exact rate is irrelevant under
            // QEMU's -icount, where the host paces the loop.
            p.SYST.set_reload($crate::reload_for_1khz(12_000_000));
            p.SYST.clear_current();
            p.SYST.enable_interrupt();
            p.SYST.enable_counter();
            $crate::halt()
        }

        /// The control step, out of line so that the link check can walk everything it calls
        /// (`cargo xtask pil` checks that no panic machinery is reachable from it).
        #[no_mangle]
        #[inline(never)]
        pub fn upright_control_step(control: &mut $loop, input: &$input) -> $output {
            let step: fn(&mut $loop, &$input) -> $output = $step;
            step(control, input)
        }

        #[exception]
        fn SysTick() {
            static mut STATE: Option<$crate::Pil<$loop>> = None;
            let build: fn() -> Option<$loop> = $build;
            if STATE.is_none() {
                $crate::Pil::init(STATE, build);
                if let Some(state) = STATE.as_mut() {
                    state.after_init();
                }
            }
            if let Some(state) = STATE.as_mut() {
                state.tick($decode, upright_control_step, $encode);
            }
        }
    };
}
