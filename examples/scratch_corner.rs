use std::path::Path;
use wheelrail::simulation::{Integrator, IntegratorKind, Simulation, SolverSettings};
use wheelrail_fmu::variables::Config;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let h: f64 = args[1].parse().unwrap();
    let dt: f64 = args[2].parse().unwrap();
    let resources = Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let mut p = Config::default().effective_parameters();
    if args.len() > 3 {
        p.speed = 80.0 / 3.6;
        p.left.irregularity.flat_depth = 0.3e-3;
    }
    let start = Simulation::new(p, &SolverSettings::default(), Some(&resources), 0.0).unwrap();
    let run = |step: f64| {
        let mut sim = start.clone();
        sim.integrator = Integrator::new(&SolverSettings {
            kind: IntegratorKind::Rk4,
            rk4_step: step,
            ..SolverSettings::default()
        })
        .unwrap();
        let n = (0.5 / dt).round() as usize;
        let mut v = Vec::new();
        for k in 1..=n {
            sim.advance_to(k as f64 * dt).unwrap();
            let o = sim.outputs();
            v.push((
                k as f64 * dt,
                o.wheels[0].normal_force,
                o.wheels[1].normal_force,
            ));
        }
        v
    };
    let r = run(1e-6);
    let a = run(h);
    let peak = r.iter().fold(0.0f64, |m, x| m.max(x.1));
    let mut worst: Vec<(f64, f64, f64, f64)> = r
        .iter()
        .zip(&a)
        .map(|(x, y)| (x.0, (y.1 - x.1) / peak, x.1, y.1))
        .collect();
    let loss: Vec<f64> = r.iter().filter(|x| x.1 <= 0.0).map(|x| x.0).collect();
    println!("contact loss samples {:?}", loss);
    for w in worst
        .iter()
        .filter(|w| (w.0 > 0.027 && w.0 < 0.04) || (w.0 > 0.27 && w.0 < 0.28))
    {
        println!("t {:.4} err {:.3e} ref {:.1} got {:.1}", w.0, w.1, w.2, w.3);
    }
    worst.sort_by(|x, y| y.1.abs().partial_cmp(&x.1.abs()).unwrap());
    for w in worst.iter().take(6) {
        println!(
            "WORST t {:.6} err {:.3e} ref {:.1} got {:.1}",
            w.0, w.1, w.2, w.3
        );
    }
}
