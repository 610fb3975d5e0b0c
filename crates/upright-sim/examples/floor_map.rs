//! Can any floor parameters in their published ranges give the paper's floor ordering?
//!
//! `floor_map [PAYLOAD_KG] [TRIALS] [DURATION_S] [SEED]` (defaults 30, 200, 120, 1) maps the
//! mean time to fall of the paper's type-1 and type-2 controllers (with the paper's filter, on
//! the chair as built) over rolling resistance × roughness, and then searches every assignment of
//! grid cells to carpet, cement and tile that respects the published relations for one chair,
//! for one that gives what issue 6 item 6 requires: carpet > cement > tile for each controller
//! and type-2 ≥ type-1 on each floor.
//!
//! The map is run on tile's traction (μ_peak 0.55): at these force levels the grip never binds,
//! and the example checks that claim by re-running one cell on carpet's and cement's traction.
//! Every cell draws the same trials (common random numbers), so differences between cells are
//! the floor's.
//!
//! The published relations used (sources in `upright_plant::floor`):
//! - rolling resistance on the same chair: tile (linoleum-like) 3 % above cement (the grid does
//!   not resolve 3 %, so tile and cement share a resistance level), carpet 1.2× (low pile) to
//!   2.25× (Hoffman et al.'s +0.0118 on linoleum) cement's; the level itself varies several-fold
//!   between chairs, so every level of the grid is allowed for cement;
//! - roughness: no published indoor values; the search is run twice, once with the paper's
//!   ordering (carpet roughest, tile smoothest) and once with any roughness on any floor.
use std::time::Instant;
use upright_plant::FloorPreset;
use upright_sim::floors::{run_floors, FloorsOptions};
use upright_sim::{Config, ControllerKind};

const CRR: [f64; 7] = [0.005, 0.0075, 0.0097, 0.0116, 0.0157, 0.0218, 0.03];
const GD: [f64; 5] = [0.5e-6, 2e-6, 8e-6, 16e-6, 32e-6];

fn means(
    payload: f64,
    trials: u64,
    duration: f64,
    seed: u64,
    floor: FloorPreset,
    crr: f64,
    gd: f64,
) -> Result<(f64, f64), String> {
    let mut cfg = Config::default();
    cfg.floor.rolling_resistance = Some(crr);
    cfg.floor.roughness_gd_n0_m3 = Some(gd);
    let options = FloorsOptions {
        trials,
        duration_s: duration,
        payloads_kg: vec![payload],
        seed,
        threads: None,
        floors: vec![floor],
        controllers: vec![ControllerKind::Type1, ControllerKind::Type2],
    };
    let r = run_floors(&cfg, &options, None).map_err(|e| e.to_string())?;
    let mean = |name: &str| {
        r.rows
            .iter()
            .find(|row| row.controller == name)
            .map(|row| row.mean_time_to_fall_s)
            .ok_or_else(|| format!("no {name} row"))
    };
    Ok((mean("type1")?, mean("type2")?))
}

fn main() -> Result<(), String> {
    let a: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: f64| -> Result<f64, String> {
        match a.get(i) {
            Some(s) => s
                .parse::<f64>()
                .map_err(|_| format!("argument {i} ({s}): not a number")),
            None => Ok(default),
        }
    };
    let payload = arg(1, 30.0)?;
    let trials = arg(2, 200.0)? as u64;
    let duration = arg(3, 120.0)?;
    let seed = arg(4, 1.0)? as u64;
    let start = Instant::now();
    println!(
        "payload {payload} kg, {trials} trials x {duration} s, seed {seed}: \
         mean time to fall (s), type-1 / type-2, on tile's traction"
    );
    print!("{:>10}", "C_rr \\ G_d");
    for g in GD {
        print!("{:>16}", format!("{g:.1e}"));
    }
    println!();
    let mut map = [[(0.0, 0.0); GD.len()]; CRR.len()];
    for (i, &c) in CRR.iter().enumerate() {
        print!("{c:>10}");
        for (j, &g) in GD.iter().enumerate() {
            map[i][j] = means(payload, trials, duration, seed, FloorPreset::Tile, c, g)?;
            print!("{:>16}", format!("{:.1} / {:.1}", map[i][j].0, map[i][j].1));
        }
        println!();
    }
    // Traction check on one cell: the carpet preset's resistance and roughness.
    let (ci, gj) = (5, 3);
    for floor in [FloorPreset::Carpet, FloorPreset::Cement] {
        let m = means(payload, trials, duration, seed, floor, CRR[ci], GD[gj])?;
        println!(
            "traction check, C_rr {} G_d {:.1e} on {}'s traction: {:.1} / {:.1} (tile's: {:.1} / {:.1})",
            CRR[ci],
            GD[gj],
            floor.name(),
            m.0,
            m.1,
            map[ci][gj].0,
            map[ci][gj].1
        );
    }
    for paper_roughness in [true, false] {
        // (smallest margin, carpet, cement/tile resistance level, roughness of each floor)
        let mut best: Option<(f64, usize, usize, [usize; 3])> = None;
        let mut feasible = 0usize;
        let mut tried = 0usize;
        for (k, &c_cement) in CRR.iter().enumerate() {
            for (kc, &c_carpet) in CRR.iter().enumerate() {
                let ratio = c_carpet / c_cement;
                if !(1.19..=2.26).contains(&ratio) {
                    continue;
                }
                for gc in 0..GD.len() {
                    for gm in 0..GD.len() {
                        for gt in 0..GD.len() {
                            if paper_roughness && !(gc >= gm && gm >= gt) {
                                continue;
                            }
                            tried += 1;
                            let (carpet, cement, tile) = (map[kc][gc], map[k][gm], map[k][gt]);
                            let margins = [
                                carpet.0 - cement.0,
                                cement.0 - tile.0,
                                carpet.1 - cement.1,
                                cement.1 - tile.1,
                                carpet.1 - carpet.0,
                                cement.1 - cement.0,
                                tile.1 - tile.0,
                            ];
                            let worst = margins.iter().copied().fold(f64::INFINITY, f64::min);
                            // The two orderings are strict; type-2 ≥ type-1 allows equality.
                            let ok = margins[..4].iter().all(|&m| m > 0.0)
                                && margins[4..].iter().all(|&m| m >= 0.0);
                            feasible += usize::from(ok);
                            if best.is_none_or(|b| worst > b.0) {
                                best = Some((worst, kc, k, [gc, gm, gt]));
                            }
                        }
                    }
                }
            }
        }
        println!(
            "{}: {feasible} of {tried} assignments meet the requirement",
            if paper_roughness {
                "roughness ordered as the paper's (carpet >= cement >= tile)"
            } else {
                "any roughness on any floor"
            }
        );
        if let Some((worst, kc, k, g)) = best {
            println!(
                "  closest: carpet C_rr {} G_d {:.1e}, cement C_rr {} G_d {:.1e}, tile C_rr {} \
                 G_d {:.1e}: carpet {:.1} / {:.1}, cement {:.1} / {:.1}, tile {:.1} / {:.1}; \
                 smallest margin {worst:.1} s",
                CRR[kc],
                GD[g[0]],
                CRR[k],
                GD[g[1]],
                CRR[k],
                GD[g[2]],
                map[kc][g[0]].0,
                map[kc][g[0]].1,
                map[k][g[1]].0,
                map[k][g[1]].1,
                map[k][g[2]].0,
                map[k][g[2]].1,
            );
        }
    }
    println!("{:.0} s wall", start.elapsed().as_secs_f64());
    Ok(())
}
