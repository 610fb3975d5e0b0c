//! PIL firmware: the whole ride — the improved design under the stand-up transition (stand
//! up from four wheels, balance, sit down), the safety supervisor and the fail-forward — its
//! constants from `upright_firmware::calibrated`.
#![no_std]
#![no_main]

upright_fw::pil_firmware!(
    upright_fw::UprightRideLoop,
    upright_fw::ride_loop,
    upright_fw::RideRecord,
    upright_fw::upright_firmware::ride::RideStep<upright_fw::R>,
    upright_fw::decode_ride,
    |c: &mut upright_fw::UprightRideLoop, r: &upright_fw::RideRecord| c.step(
        &r.readings,
        &r.stand,
        r.request
    ),
    upright_fw::encode_ride
);
