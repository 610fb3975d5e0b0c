//! PIL firmware: the improved design (the compensated two-state tilt filter and the LQR with
//! integral action on motor encoders read relative to the chair), its constants from
//! `upright_firmware::calibrated`.
#![no_std]
#![no_main]

upright_fw::pil_firmware!(upright_fw::UprightLoop, upright_fw::upright_loop);
