//! PIL firmware: the calibrated type-1 controller, its fuzzy systems in flash.
#![no_std]
#![no_main]

use upright_fw::upright_control::paper::{GridType1Controller, PaperController};
use upright_fw::upright_firmware::calibrated::{cast_design, type1_design};
use upright_fw::{paper_loop, tables, PaperLoop, R};

upright_fw::pil_firmware!(PaperLoop<GridType1Controller<'static, R>>, || {
    paper_loop(
        PaperController::with_fls(
            &cast_design::<R>(&type1_design()),
            &tables::TYPE1_ANGLE,
            &tables::TYPE1_DISPLACEMENT,
        )
        .ok(),
    )
});
