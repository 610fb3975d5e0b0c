//! The fault matrix's quick form: every fault of the list in every phase, with and without the
//! supervisor, never a non-finite or out-of-range command, the same rows on 1 and 2 threads.

use upright_sim::faults::FaultKind;
use upright_sim::Config;
use upright_studies::faults::{run_fault_matrix, FaultMatrixOptions};
use upright_studies::monte_carlo::on_threads;

#[test]
fn the_quick_matrix_covers_every_fault_and_never_commands_a_non_finite_duty() {
    let config = Config::default();
    let o = FaultMatrixOptions::quick();
    let one = on_threads(Some(1), || run_fault_matrix(&config, &o))
        .unwrap()
        .unwrap();
    let two = on_threads(Some(2), || run_fault_matrix(&config, &o))
        .unwrap()
        .unwrap();
    assert_eq!(one.rows, two.rows, "the rows depend on the thread count");
    // Every fault, in each of the three phases, supervised and bare.
    for k in FaultKind::ALL {
        for phase in ["lift_off", "balancing", "landing"] {
            for supervised in [true, false] {
                assert_eq!(
                    one.rows
                        .iter()
                        .filter(|r| r.fault == k.name()
                            && r.phase == phase
                            && r.supervised == supervised)
                        .count(),
                    1,
                    "{k} {phase} {supervised}"
                );
            }
        }
    }
    for r in &one.rows {
        assert_eq!(r.nonfinite_commands, 0, "{r:?}");
        assert!(["recovered", "landed", "stopped", "fell", "unfinished"].contains(&r.outcome));
        // A bare loop has no supervisor to report.
        if !r.supervised {
            assert_eq!(r.supervisor_mode, "normal", "{r:?}");
        }
        // A landing is reported with its touchdown speed, within the limit.
        if r.outcome == "landed" {
            let v = r.touchdown_m_s.expect("a landing has a touchdown");
            assert!(v <= upright_sim::ride::MAX_TOUCHDOWN_M_S, "{r:?}");
        }
    }
    // Faults that cannot matter to the balance leave the ride as scripted.
    for r in one
        .rows
        .iter()
        .filter(|r| r.fault == "battery-sag" || r.fault == "motor-lost")
    {
        assert_eq!(r.outcome, "recovered", "{r:?}");
    }
    // The supervisor acts on a lost or saturated accelerometer (a reading at the rail is no
    // measurement): it lands the chair wherever it struck.
    for r in one
        .rows
        .iter()
        .filter(|r| (r.fault == "accel-dropout" || r.fault == "accel-saturated") && r.supervised)
    {
        assert_eq!(r.outcome, "landed", "{r:?}");
        assert_eq!(r.supervisor_mode, "land");
    }
    // A gyro lost, NaN or at its rail, stops the drive and the chair fails forward onto its
    // casters, in every phase; bare, the same faults drop it.
    let gyro_lost = |r: &&upright_studies::faults::FaultRow| {
        r.fault == "gyro-nan" || r.fault == "gyro-saturated"
    };
    for r in one.rows.iter().filter(gyro_lost).filter(|r| r.supervised) {
        assert_eq!(r.outcome, "stopped", "{r:?}");
        let v = r.touchdown_m_s.expect("it came down on its casters");
        assert!(v <= upright_sim::ride::MAX_TOUCHDOWN_M_S, "{r:?}");
    }
    assert!(
        one.rows
            .iter()
            .filter(gyro_lost)
            .filter(|r| !r.supervised && r.outcome == "fell")
            .count()
            >= 2
    );
}
