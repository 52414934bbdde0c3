//! Co-simulation of WheelRail and the Vehicle partner through the `CoSimSlave` trait
//! (in-process, the same calls the FMI C functions make), against the monolithic reference
//! `wheelrail::coupled::Monolithic` (both models in one ODE).
//!
//! Claim (classical results for explicit co-simulation, e.g. Kübler and Schiehlen 2000;
//! Arnold and Günther 2001): with zero-order-hold inputs both Jacobi and Gauss-Seidel
//! converge at order 1 in the communication step H; with linear input extrapolation
//! (`fmi2SetRealInputDerivatives` from the partner's output derivatives) or, for the
//! second system of Gauss-Seidel, linear interpolation, at order 2. The test measures the
//! largest error of the left contact force over the run at four steps and checks the
//! observed order. `cargo test --release --test coupling -- --nocapture` prints the table.

use std::path::PathBuf;
use std::sync::LazyLock;

use fmi2_export::slave::{CoSimSlave, ModelInfo, NoLog, VariableAccess};
use vehicle_fmu::VehicleSlave;
use wheelrail::coupled::{Monolithic, VehicleParameters};
use wheelrail::model::params::CouplingMode;
use wheelrail_fmu::variables::{Config, WheelRailSlave};

/// Value reference of the variable `name` in `info`'s variable table; panics naming the
/// variable if there is none.
fn vr(info: &ModelInfo, name: &str) -> u32 {
    info.variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable named {name:?}", info.model_name))
        .value_reference
}

/// WheelRail's variable `name`.
fn wv(name: &str) -> u32 {
    vr(WheelRailSlave::model_info(), name)
}

/// The vehicle's variable `name`.
fn vv(name: &str) -> u32 {
    vr(VehicleSlave::model_info(), name)
}

/// The left and right variables of `model`: `pattern` with `{side}` replaced.
fn sides(model: fn(&str) -> u32, pattern: &str) -> [u32; 2] {
    ["left", "right"].map(|side| model(&pattern.replace("{side}", side)))
}
const T_END: f64 = 0.1;
const STEPS: [f64; 4] = [8e-4, 4e-4, 2e-4, 1e-4];

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scheme {
    Jacobi,
    GaussSeidel,
}

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

struct Pair {
    wr: WheelRailSlave,
    ve: VehicleSlave,
}

static BOGIE_Z: LazyLock<[u32; 2]> = LazyLock::new(|| sides(vv, "bogie.{side}.z"));
static BOGIE_V: LazyLock<[u32; 2]> = LazyLock::new(|| sides(vv, "bogie.{side}.v"));
static WR_Z: LazyLock<[u32; 2]> = LazyLock::new(|| sides(wv, "bogie.{side}.z"));
static WR_V: LazyLock<[u32; 2]> = LazyLock::new(|| sides(wv, "bogie.{side}.v"));
static WR_F: LazyLock<[u32; 2]> = LazyLock::new(|| sides(wv, "suspension.{side}.F"));
static VE_F: LazyLock<[u32; 2]> = LazyLock::new(|| sides(vv, "suspension.{side}.F"));

impl Pair {
    /// Instantiates both, and in initialization mode runs the master's fixed point for the
    /// rest position (docs/coupling.md, "Initialization"): bogie upper ends `z`, WheelRail's
    /// equilibrium for them gives `suspension.*.F`, the vehicle needs `static.*.F`, move
    /// `z += (F - F*) / k_cz`.
    fn new() -> (Self, usize) {
        let mut wr = WheelRailSlave::instantiate(Some(resources())).unwrap();
        let mut ve = VehicleSlave::instantiate(None).unwrap();
        wr.set_integer(wv("coupling.mode"), 1).unwrap();
        // The seed's contact formulation (raw deviation, roll-rate creepage, no saturation),
        // as in `reference`: with the default wheel-centre trajectory the bridged flat of the
        // synthetic profile lands as an impact, which puts the coarse communication steps of
        // the order study outside the asymptotic range (observed orders ~0.5 instead of 1
        // and 2). The order is a property of the coupling scheme, not of the contact law.
        wr.set_integer(wv("contact.irregularity_input"), 0).unwrap();
        wr.set_boolean(wv("contact.roll_rate_creepage"), true)
            .unwrap();
        wr.set_boolean(wv("contact.saturation"), false).unwrap();
        // The monolithic reference's internal step (RK4, 1e-5 s), so that what the study
        // measures is the coupling's error, not the subsystem integrators'.
        wr.set_real(wv("solver.rk4_step"), 1e-5).unwrap();
        for s in [&mut wr as &mut dyn Setup, &mut ve] {
            s.setup(0.0);
        }
        wr.enter_initialization_mode(&mut NoLog).unwrap();
        ve.enter_initialization_mode(&mut NoLog).unwrap();
        let k = wr.config().parameters.primary_stiffness;
        let w = VehicleParameters::default().weight();
        let mut z = [-w / (2.0 * k); 2];
        let mut iterations = 0;
        loop {
            ve.set_real(vv("init.bogie.left.z"), z[0]).unwrap();
            ve.set_real(vv("init.bogie.right.z"), z[1]).unwrap();
            let mut worst = 0.0f64;
            for i in 0..2 {
                wr.set_real(WR_Z[i], ve.get_real(BOGIE_Z[i]).unwrap())
                    .unwrap();
                wr.set_real(WR_V[i], ve.get_real(BOGIE_V[i]).unwrap())
                    .unwrap();
            }
            let target = sides(vv, "static.{side}.F").map(|r| ve.get_real(r).unwrap());
            for i in 0..2 {
                let f = wr.get_real(WR_F[i]).unwrap();
                worst = worst.max((f - target[i]).abs());
                z[i] += (f - target[i]) / k;
            }
            if worst < 1e-9 * w {
                break;
            }
            iterations += 1;
            assert!(
                iterations < 50,
                "initialization did not converge ({worst} N)"
            );
            // Last update moved z: loop sets it again and re-checks.
        }
        wr.exit_initialization_mode(&mut NoLog).unwrap();
        ve.exit_initialization_mode(&mut NoLog).unwrap();
        (Self { wr, ve }, iterations)
    }

    /// All exchanges at the current communication point t_n: vehicle outputs (state only)
    /// to WheelRail, WheelRail's forces (feed-through from its inputs) to the vehicle, and,
    /// with `derivatives`, the first derivatives both ways in the same order.
    fn exchange(&mut self, derivatives: bool) {
        for i in 0..2 {
            self.wr
                .set_real(WR_Z[i], self.ve.get_real(BOGIE_Z[i]).unwrap())
                .unwrap();
            self.wr
                .set_real(WR_V[i], self.ve.get_real(BOGIE_V[i]).unwrap())
                .unwrap();
        }
        for i in 0..2 {
            self.ve
                .set_real(VE_F[i], self.wr.get_real(WR_F[i]).unwrap())
                .unwrap();
        }
        if derivatives {
            for i in 0..2 {
                let dz = self.ve.get_output_derivative(BOGIE_Z[i], 1).unwrap();
                let dv = self.ve.get_output_derivative(BOGIE_V[i], 1).unwrap();
                self.wr.set_input_derivative(WR_Z[i], 1, dz).unwrap();
                self.wr.set_input_derivative(WR_V[i], 1, dv).unwrap();
            }
            for i in 0..2 {
                let df = self.wr.get_output_derivative(WR_F[i], 1).unwrap();
                self.ve.set_input_derivative(VE_F[i], 1, df).unwrap();
            }
        }
    }

    fn step(&mut self, scheme: Scheme, interpolate: bool, t: f64, h: f64) {
        self.exchange(interpolate);
        match scheme {
            Scheme::Jacobi => {
                self.ve.do_step(t + h, &mut NoLog).unwrap();
                self.wr.do_step(t + h, &mut NoLog).unwrap();
            }
            Scheme::GaussSeidel => {
                self.ve.do_step(t + h, &mut NoLog).unwrap();
                for i in 0..2 {
                    let z1 = self.ve.get_real(BOGIE_Z[i]).unwrap();
                    let v1 = self.ve.get_real(BOGIE_V[i]).unwrap();
                    if interpolate {
                        // Inputs at t_n are set; the slope makes them reach the partner's
                        // new values at t_{n+1}: linear interpolation.
                        let z0 = self.wr.get_real(WR_Z[i]).unwrap();
                        let v0 = self.wr.get_real(WR_V[i]).unwrap();
                        self.wr
                            .set_input_derivative(WR_Z[i], 1, (z1 - z0) / h)
                            .unwrap();
                        self.wr
                            .set_input_derivative(WR_V[i], 1, (v1 - v0) / h)
                            .unwrap();
                    } else {
                        self.wr.set_real(WR_Z[i], z1).unwrap();
                        self.wr.set_real(WR_V[i], v1).unwrap();
                    }
                }
                self.wr.do_step(t + h, &mut NoLog).unwrap();
            }
        }
    }

    fn normal_forces(&mut self) -> [f64; 2] {
        sides(wv, "contact.{side}.N").map(|r| self.wr.get_real(r).unwrap())
    }
}

trait Setup {
    fn setup(&mut self, t0: f64);
}
impl<S: CoSimSlave> Setup for S {
    fn setup(&mut self, t0: f64) {
        self.setup_experiment(None, t0, None).unwrap();
    }
}

/// Largest |N_L - N_L,ref| (N) over the communication points.
fn cosim_error(scheme: Scheme, interpolate: bool, h: f64, reference: &[(f64, [f64; 2])]) -> f64 {
    let (mut pair, _) = Pair::new();
    let n = (T_END / h).round() as usize;
    let stride = (h / SAMPLE).round() as usize;
    let mut worst = 0.0f64;
    for k in 0..n {
        pair.step(scheme, interpolate, k as f64 * h, h);
        let (t_ref, n_ref) = reference[(k + 1) * stride];
        assert!((t_ref - (k + 1) as f64 * h).abs() < 1e-12);
        let got = pair.normal_forces();
        worst = worst
            .max((got[0] - n_ref[0]).abs())
            .max((got[1] - n_ref[1]).abs());
    }
    worst
}

const SAMPLE: f64 = 1e-4;

fn reference() -> (Vec<(f64, [f64; 2])>, f64) {
    // The seed's contact formulation, as in `Pair::new`.
    let mut p = Config::default().effective_parameters().with_seed_contact();
    p.coupling_mode = CouplingMode::Coupled;
    let (m, x0) = Monolithic::new(p, VehicleParameters::default(), Some(&resources())).unwrap();
    let run = m.run(x0, 1e-5, SAMPLE, T_END).unwrap();
    let n: Vec<_> = run
        .iter()
        .map(|(t, x)| (*t, m.normal_forces(*t, x)))
        .collect();
    // The same run, written to a file for the masters and the figure of docs/coupling.md:
    // examples/monolithic_reference.rs.
    let range = n
        .iter()
        .map(|(_, f)| f[0])
        .fold(f64::NEG_INFINITY, f64::max)
        - n.iter().map(|(_, f)| f[0]).fold(f64::INFINITY, f64::min);
    (n, range)
}

#[test]
fn initialization_starts_at_the_monolithic_rest() {
    let (mut pair, iterations) = Pair::new();
    assert!(iterations < 10, "{iterations} fixed-point iterations");
    let (reference, _) = reference();
    let n = pair.normal_forces();
    for i in 0..2 {
        let r = reference[0].1[i];
        assert!((n[i] - r).abs() < 1e-6 * r, "N[{i}] = {} vs {r}", n[i]);
    }
    // Static: the contacts carry the vehicle, the wheelset and nothing else (straight
    // share along the track normal for the wheelset, g for the vehicle).
    let p = &pair.wr.config().parameters;
    let total = VehicleParameters::default().weight() + p.wheelset_weight();
    assert!(
        ((n[0] + n[1]) - total).abs() < 1e-5 * total,
        "{n:?} vs {total}"
    );
}

#[test]
fn cosimulation_converges_to_the_monolithic_reference_at_the_predicted_order() {
    let (reference, range) = reference();
    // The run must actually excite the contact (else the test proves nothing).
    assert!(range > 1e3, "contact force range only {range} N");
    println!("largest |N - N_ref| over t in [0, {T_END}] s (N), contact force range {range:.0} N");
    println!(
        "| H (s) | Jacobi | Jacobi + extrapolation | Gauss-Seidel | Gauss-Seidel + interpolation |"
    );
    println!("|---|---|---|---|---|");
    let schemes = [
        (Scheme::Jacobi, false, 1.0),
        (Scheme::Jacobi, true, 2.0),
        (Scheme::GaussSeidel, false, 1.0),
        (Scheme::GaussSeidel, true, 2.0),
    ];
    let errors: Vec<Vec<f64>> = schemes
        .iter()
        .map(|&(s, i, _)| {
            STEPS
                .iter()
                .map(|&h| cosim_error(s, i, h, &reference))
                .collect()
        })
        .collect();
    for (k, h) in STEPS.iter().enumerate() {
        println!(
            "| {h:.0e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} |",
            errors[0][k], errors[1][k], errors[2][k], errors[3][k]
        );
    }
    print!("| observed order (last halving) |");
    for (j, &(scheme, interp, expected)) in schemes.iter().enumerate() {
        let e = &errors[j];
        let order = (e[2] / e[3]).log2();
        let order_mid = (e[1] / e[2]).log2();
        print!(" {order:.2} |");
        assert!(
            (order - expected).abs() < 0.35 && (order_mid - expected).abs() < 0.35,
            "{scheme:?} interpolate={interp}: observed orders {order_mid:.2}, {order:.2}, expected {expected}"
        );
        // Converged: at the smallest step the error is a small part of the dynamic range.
        assert!(e[3] < 0.01 * range, "{scheme:?} {interp}: {:.3e} N", e[3]);
    }
    println!();
}
