//! Real-time ratios of the default passage (0.5 s at 50 km/h, the FMU's default scenario,
//! in-process, communication steps of 1e-4 s as the default experiment, and of 1e-3 s),
//! on both tracks,
//! one run each, and the peak normal loads of the default passage and of a 0.3 mm rounded
//! flat at 80 km/h on both (docs/performance.md, docs/track.md section 8, docs/results.md).
//!
//! Usage: `cargo run --release --example track_realtime`. Prints one line per run: track,
//! scenario, set-up time (model, equilibrium, track modes), stepping time, real-time ratio
//! (simulated time / total wall time, set-up included) and the peak N of each wheel.

use std::time::Instant;

use wheelrail::model::params::{Parameters, TrackModelKind};
use wheelrail::simulation::{Simulation, SolverSettings};
use wheelrail_fmu::variables::Config;

fn run(name: &str, scenario: &str, parameters: Parameters, t_end: f64, h: f64) {
    let resources = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let start = Instant::now();
    let mut sim = Simulation::new(
        parameters,
        &SolverSettings::default(),
        Some(&resources),
        0.0,
    )
    .expect("scenario builds");
    let setup = start.elapsed().as_secs_f64();
    let n = (t_end / h).round() as usize;
    let mut peak = [0.0f64; 2];
    for k in 1..=n {
        sim.advance_to(k as f64 * h).expect("steps");
        let o = sim.outputs();
        for (p, w) in peak.iter_mut().zip(&o.wheels) {
            *p = p.max(w.normal_force);
        }
    }
    let total = start.elapsed().as_secs_f64();
    println!(
        "track={name} scenario={scenario} communication_step_s={h:e} setup_s={setup:.4} \
         stepping_s={:.4} real_time_ratio={:.2} without_setup={:.2} peak_N_left={:.1} \
         peak_N_right={:.1}",
        total - setup,
        t_end / total,
        t_end / (total - setup),
        peak[0],
        peak[1]
    );
}

fn main() {
    let default = Config::default().effective_parameters();
    let mut flat = default.clone();
    flat.speed = 80.0 / 3.6;
    for w in [&mut flat.left, &mut flat.right] {
        w.irregularity.profile_file = None;
        w.irregularity.flat_depth = 0.3e-3;
    }
    for (name, kind) in [
        ("lumped", TrackModelKind::Lumped),
        ("discrete", TrackModelKind::Discrete),
    ] {
        let with = |p: &Parameters| Parameters {
            track_model: kind,
            ..p.clone()
        };
        for h in [1e-4, 1e-3] {
            run(name, "default_passage", with(&default), 0.5, h);
        }
        run(name, "flat_0.3mm_80kmh", with(&flat), 0.5, 1e-4);
    }
}
