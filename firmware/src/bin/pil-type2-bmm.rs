//! PIL firmware: the calibrated interval type-2 controller with the paper's BMM type reducer,
//! its fuzzy systems in flash.
#![no_std]
#![no_main]

use upright_fw::upright_control::paper::{GridIntervalType2Controller, PaperController};
use upright_fw::upright_firmware::calibrated::{cast_design, type2_design};
use upright_fw::{paper_loop, tables, PaperLoop, R};

upright_fw::pil_firmware!(PaperLoop<GridIntervalType2Controller<'static, R>>, || {
    paper_loop(
        PaperController::with_fls(
            &cast_design::<R>(&type2_design()),
            &tables::TYPE2_BMM_ANGLE,
            &tables::TYPE2_BMM_DISPLACEMENT,
        )
        .ok(),
    )
});
