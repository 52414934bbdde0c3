//! The importer's floor in a compiled master: the rust-fmi importer stepping the null FMU
//! (`benches/null_fmu`, a doStep that does nothing) against WheelRail.fmu, both with the
//! same calls per communication step (one `fmi2DoStep`, one `fmi2GetReal` of the outputs).
//! Item 4c of `benches/compare.py`; FMPy's floor (4a, 4b) is the Python interpreter's.
//!
//! Usage: `cargo run --release --example importer_floor -- [NullFmu.fmu] [WheelRail.fmu]
//! [communication step s] [steps]`. Prints one `key=value` line: microseconds per step of
//! each FMU (best of 5 repetitions, wall clock) and their ratio.

use std::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;

/// Best-of-5 microseconds per communication step of `steps` steps of `h` seconds.
fn per_step_us(path: &Path, outputs: &[&str], h: f64, steps: usize) -> Result<f64, Box<dyn Error>> {
    let import: Fmi2Import = fmi::import::from_path(path)?;
    let md = import.model_description();
    let vrs = outputs
        .iter()
        .map(|name| md.model_variable_by_name(name).map(|v| v.value_reference))
        .collect::<Result<Vec<_>, _>>()?;
    let mut values = vec![0.0; vrs.len()];
    let mut inst = import.instantiate_cs("importer_floor", false, false)?;
    let mut best = f64::INFINITY;
    for repetition in 0..5 {
        if repetition > 0 {
            Common::reset(&mut inst)?;
        }
        let stop = steps as f64 * h;
        Common::setup_experiment(&mut inst, None, 0.0, Some(stop))?;
        Common::enter_initialization_mode(&mut inst)?;
        Common::exit_initialization_mode(&mut inst)?;
        let wall = Instant::now();
        for i in 0..steps {
            inst.do_step(i as f64 * h, h, true)?;
            inst.get_real(&vrs, &mut values)?;
        }
        best = best.min(wall.elapsed().as_secs_f64() / steps as f64 * 1e6);
        std::hint::black_box(&values);
        Common::terminate(&mut inst)?;
    }
    Ok(best)
}

fn main() -> Result<(), Box<dyn Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut args = std::env::args().skip(1);
    let null = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu/NullFmu.fmu"));
    let wheelrail = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu/WheelRail.fmu"));
    let h: f64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(1e-3);
    let steps: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(200);
    for path in [&null, &wheelrail] {
        if !path.is_file() {
            return Err(format!(
                "{} not found: run `cargo fmu` and benches/compare.py (it packages the null FMU)",
                path.display()
            )
            .into());
        }
    }
    let floor = per_step_us(&null, &["y"], h, steps)?;
    let step = per_step_us(&wheelrail, &["contact.left.N", "contact.right.N"], h, steps)?;
    println!(
        "importer=rust-fmi h={h:e} null_us={floor:.4} wheelrail_us={step:.3} ratio={:.5}",
        floor / step
    );
    Ok(())
}
