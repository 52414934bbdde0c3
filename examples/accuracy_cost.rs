//! Accuracy against cost of the integrators, in process, at 1 ms communication steps
//! (docs/performance.md, "Accuracy against cost").
//!
//! Cases: the FMU's default passage (shipped synthetic profiles, 50 km/h) and a 0.3 mm
//! rounded flat on the left wheel at 80 km/h, 0.5 s each; each with two contact inputs
//! (`contact.irregularity_input` 0, the raw deviation, and 1, the wheel-centre
//! trajectory, the default). Methods: RK4 at several steps, DOPRI5 at several tolerances.
//!
//! Error: the error of the peak N of each wheel (left, right) at the communication points,
//! relative to the reference's peak of that wheel, and the largest |N(t_k) - N_ref(t_k)|
//! over the communication points and both wheels relative to the larger reference peak;
//! reference: RK4 at 1e-6 s on the same case and input. Cost: CPU time of the run (this
//! thread, median of three; the model's construction not included), the real-time factor
//! (simulated time / CPU time), right-hand-side evaluations, accepted and rejected steps.
//!
//! Run: `cargo run --release --example accuracy_cost -- [--csv PATH] [--seed] [--round]
//! [--input 0|1|2] [--atol A] [--nodes N] [--communication-step S]
//! [--profile rk4|dopri5 VALUE [--repeats N]]`
//! (`--csv`: also write the table as CSV; `--seed`: the seed's contact formulation;
//! `--round`: without the profile files; `--input`: only that contact input; `--atol`:
//! DOPRI5's absolute tolerance, default 1e-10; `--nodes`: nodes per revolution of the
//! stored trajectories, default 4096; `--communication-step`: default 1e-3 s, must divide
//! 0.5 s (the errors are then taken at those points); `--profile`: only that setting, the default passage,
//! 400 times or `--repeats N`, for a profiler: under callgrind, N = 0 and N = 2 give the
//! instructions of one run as half the difference).
//! `scripts/plot_accuracy_cost.py PATH.csv PATH.png` plots the CSV.

use std::fmt::Write as _;
use std::path::Path;

use wheelrail::model::{IrregularityInput, Parameters};
use wheelrail::simulation::{Integrator, IntegratorKind, Simulation, SolverSettings};
use wheelrail_fmu::variables::Config;

const T_END: f64 = 0.5;
/// Default communication step, s (`--communication-step` changes it).
const COMMUNICATION_STEP: f64 = 1e-3;
const REPEATS: usize = 3;

/// CPU time of this thread, s.
fn cpu_time() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec pointer; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

struct Run {
    normal: Vec<[f64; 2]>,
    cpu: f64,
    rhs: u64,
    accepted: u64,
    rejected: u64,
}

/// The case built once (profiles read, trajectories built, equilibrium solved).
fn build(p: &Parameters, resources: &Path) -> Simulation {
    Simulation::new(p.clone(), &SolverSettings::default(), Some(resources), 0.0).expect("builds")
}

/// Runs a copy of `start` with the integrator of `settings` (the solver's step cap is
/// the default in both).
fn run(start: &Simulation, settings: &SolverSettings, step: f64) -> Run {
    let mut sim = start.clone();
    sim.integrator = Integrator::new(settings).expect("valid settings");
    let n = (T_END / step).round() as usize;
    let mut normal = Vec::with_capacity(n);
    let start = cpu_time();
    for k in 1..=n {
        sim.advance_to(k as f64 * step).expect("runs");
        let o = sim.outputs();
        normal.push([o.wheels[0].normal_force, o.wheels[1].normal_force]);
    }
    let cpu = cpu_time() - start;
    let (accepted, rejected) = match &sim.integrator {
        Integrator::Rk4(r) => (r.rhs_evaluations() / 4, 0),
        Integrator::Dopri5(d) => (d.accepted_steps(), d.rejected_steps()),
    };
    Run {
        normal,
        cpu,
        rhs: sim.rhs_evaluations(),
        accepted,
        rejected,
    }
}

/// Peak of each wheel's N over the communication points.
fn peaks(n: &[[f64; 2]]) -> [f64; 2] {
    n.iter()
        .fold([0.0, 0.0], |m, v| [m[0].max(v[0]), m[1].max(v[1])])
}

fn methods(absolute_tolerance: f64) -> Vec<(String, String, f64, SolverSettings)> {
    let mut m = Vec::new();
    // 7.2e-5, 7.7e-5 and 8.4e-5 s: 14, 13 and 12 steps per 1 ms communication step (RK4
    // splits each into equal steps of at most h; 7e-5 s gives 15).
    for h in [
        1e-5, 2e-5, 5e-5, 7e-5, 7.2e-5, 7.7e-5, 8.4e-5, 1e-4, 1.25e-4, 1.667e-4, 2e-4, 2.5e-4,
    ] {
        let s = SolverSettings {
            kind: IntegratorKind::Rk4,
            rk4_step: h,
            ..SolverSettings::default()
        };
        m.push((format!("RK4 h = {h:e} s"), "rk4".into(), h, s));
    }
    for rtol in [1e-3, 5e-4, 3e-4, 2e-4, 1e-4, 1e-5, 1e-6, 1e-7] {
        let s = SolverSettings {
            kind: IntegratorKind::Dopri5,
            relative_tolerance: rtol,
            absolute_tolerance,
            ..SolverSettings::default()
        };
        m.push((
            format!("DOPRI5 rtol = {rtol:.0e}"),
            "dopri5".into(),
            rtol,
            s,
        ));
    }
    m
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        args.iter().position(|a| a == flag).map(|k| {
            args.get(k + 1)
                .cloned()
                .unwrap_or_else(|| panic!("{flag} needs a value"))
        })
    };
    let seed = args.iter().any(|a| a == "--seed");
    let round = args.iter().any(|a| a == "--round");
    let csv_path = value("--csv");
    let step: f64 = value("--communication-step").map_or(COMMUNICATION_STEP, |v| {
        v.parse().expect("--communication-step: a number")
    });
    assert!(
        step > 0.0 && ((T_END / step).round() * step - T_END).abs() < 1e-9,
        "--communication-step must divide {T_END} s"
    );
    let inputs: Vec<IrregularityInput> = match value("--input") {
        Some(c) => vec![c
            .parse()
            .ok()
            .and_then(IrregularityInput::from_code)
            .expect("--input 0|1|2")],
        None => vec![
            IrregularityInput::RawDeviation,
            IrregularityInput::Trajectory,
        ],
    };
    let resources = Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let mut base = Config::default().effective_parameters();
    if seed {
        base = base.with_seed_contact();
    }
    if let Some(n) = value("--nodes") {
        base.trajectory.nodes = n.parse().expect("--nodes: a count");
    }
    if round {
        for i in 0..2 {
            base.wheel_mut(i).irregularity.profile_file = None;
        }
    }
    let mut flat = base.clone();
    flat.speed = 80.0 / 3.6;
    flat.left.irregularity.flat_depth = 0.3e-3;
    let cases = [("default passage", base), ("0.3 mm flat 80 km/h", flat)];
    let absolute_tolerance = value("--atol")
        .map_or(SolverSettings::default().absolute_tolerance, |v| {
            v.parse().expect("--atol: a number")
        });
    let methods = methods(absolute_tolerance);
    // `--profile rk4|dopri5 VALUE`: only that setting on the first case, 400 times (for perf).
    if let Some(k) = args.iter().position(|a| a == "--profile") {
        let parameter: f64 = args[k + 2].parse().expect("--profile rk4|dopri5 VALUE");
        let settings = SolverSettings {
            absolute_tolerance,
            kind: if args[k + 1] == "rk4" {
                IntegratorKind::Rk4
            } else {
                IntegratorKind::Dopri5
            },
            rk4_step: parameter,
            relative_tolerance: parameter,
            ..SolverSettings::default()
        };
        let mut p = cases[0].1.clone();
        p.irregularity_input = inputs[inputs.len() - 1];
        let start = build(&p, &resources);
        let repeats: usize =
            value("--repeats").map_or(400, |v| v.parse().expect("--repeats: a count"));
        for _ in 0..repeats {
            let r = run(&start, &settings, step);
            println!(
                "cpu {:.3} ms, rhs {}, accepted {}, rejected {}",
                1e3 * r.cpu,
                r.rhs,
                r.accepted,
                r.rejected
            );
        }
        return;
    }

    println!(
        "contact formulation: {}; {T_END} s, communication step {step} s; CPU \
         time: median of {REPEATS}; defaults {:?}",
        if seed { "seed" } else { "default" },
        SolverSettings::default()
    );
    let mut csv = String::from(
        "case,input,method,parameter,simulated_s,peak_error_left,peak_error_right,max_error,cpu_s,\
         real_time_factor,rhs_evaluations,accepted_steps,rejected_steps\n",
    );
    for (name, case) in &cases {
        for &input in &inputs {
            let mut p = case.clone();
            p.irregularity_input = input;
            let start = build(&p, &resources);
            let reference = run(
                &start,
                &SolverSettings {
                    kind: IntegratorKind::Rk4,
                    rk4_step: 1e-6,
                    ..SolverSettings::default()
                },
                step,
            );
            let peak_ref = peaks(&reference.normal);
            println!(
                "\n{name}, input {} ({input:?}): reference peaks N_L {:.1} N, N_R {:.1} N \
                 (RK4 1e-6 s)",
                input.code(),
                peak_ref[0],
                peak_ref[1]
            );
            // The FMU's default, the automatic step (`rk4_step = 0`): the step it chooses
            // here (its row is the fixed step's) and the set-up it adds.
            let automatic = SolverSettings {
                rk4_step: 0.0,
                ..SolverSettings::default()
            };
            let set_up = |settings: &SolverSettings| {
                let t0 = cpu_time();
                let sim = Simulation::new(p.clone(), settings, Some(resources.as_path()), 0.0)
                    .expect("builds");
                (cpu_time() - t0, sim)
            };
            let (fixed_cpu, _) = set_up(&SolverSettings::default());
            let (automatic_cpu, sim) = set_up(&automatic);
            if let Integrator::Rk4(r) = &sim.integrator {
                println!(
                    "automatic RK4 step (solver.rk4_step = 0): {:e} s; set-up {:.2} ms \
                     (fixed step: {:.2} ms)",
                    r.step_size(),
                    1e3 * automatic_cpu,
                    1e3 * fixed_cpu
                );
            }
            println!(
                "| method | peak N_L error | peak N_R error | max error / peak N | CPU ms per \
                 simulated s | real-time factor | RHS per simulated s | steps | rejected |"
            );
            println!("|---|---|---|---|---|---|---|---|---|");
            for (label, method, parameter, settings) in &methods {
                let mut runs: Vec<Run> =
                    (0..REPEATS).map(|_| run(&start, settings, step)).collect();
                runs.sort_by(|a, b| a.cpu.total_cmp(&b.cpu));
                let r = &runs[REPEATS / 2];
                let scale = peak_ref[0].max(peak_ref[1]);
                let max_error = r
                    .normal
                    .iter()
                    .zip(&reference.normal)
                    .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
                    .fold(0.0, f64::max)
                    / scale;
                let pk = peaks(&r.normal);
                let pe = [
                    (pk[0] / peak_ref[0] - 1.0).abs(),
                    (pk[1] / peak_ref[1] - 1.0).abs(),
                ];
                let rtf = T_END / r.cpu;
                println!(
                    "| {label} | {:.2e} | {:.2e} | {max_error:.2e} | {:.2} | {rtf:.0} | {:.0} | \
                     {} | {} |",
                    pe[0],
                    pe[1],
                    1e3 * r.cpu / T_END,
                    r.rhs as f64 / T_END,
                    r.accepted,
                    r.rejected
                );
                writeln!(
                    csv,
                    "{name},{},{method},{parameter:e},{T_END},{:e},{:e},{max_error:e},{:e},{rtf:.1},{},{},{}",
                    input.code(),
                    pe[0],
                    pe[1],
                    r.cpu,
                    r.rhs,
                    r.accepted,
                    r.rejected
                )
                .unwrap();
            }
        }
    }
    if let Some(path) = csv_path {
        std::fs::write(&path, csv).unwrap_or_else(|e| panic!("writing {path}: {e}"));
        println!("\nCSV written to {path}");
    }
}
