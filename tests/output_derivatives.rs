//! `fmi2GetRealOutputDerivatives` for every continuous Real output of WheelRail.fmu and
//! Vehicle.fmu, against finite differences of the outputs along a run.
//!
//! Both FMUs are driven through the FMI 2.0 C functions of the generic layer
//! (`fmi2_export::functions::*::<Slave>`, which the exported `fmi2*` symbols call), so
//! every check goes through the same argument checks and state machine as an importer's
//! call. The outputs are found by name in the model description (causality output, type
//! Real, variability continuous).
//!
//! At a checkpoint t_c of a run (communication step `H`), the FMU state is saved, four
//! short steps of `h` are taken (inputs extrapolated with the same input derivatives, set
//! again before each step as a master does), the output derivatives are read at the
//! middle point t_c + 2h, and the state is restored before the run goes on. With
//! `F1 = (y(+h) - y(-h)) / 2h` and `F2 = (y(+2h) - y(-2h)) / 4h` (both O(h^2)), the
//! Richardson value `R = (4 F1 - F2) / 3` is O(h^4); `|F1 - F2|` (three times F1's error)
//! measures how well the step resolves the output there. A derivative passes when
//! `|D - R| <= 1e-4 max|R| + |F1 - F2| + rounding`, where `max|R|` is the output's largest
//! rate over the run: a wrong sign or a wrong factor fails wherever the rate is above a
//! few per mille of its largest value. Checkpoints where the step does not resolve the
//! output (`|F1 - F2| > 1e-2 max|R|`) are counted and may be at most 5 % of them.
//! Checkpoints whose window contains a kink of a piecewise-linear measured profile (where
//! the derivative is one-sided by definition, docs/model.md section 6.3) are skipped;
//! the one-sided derivative is checked on its own at the model level below.

mod hardening_support;

use std::ffi::CString;
use std::marker::PhantomData;
use std::path::PathBuf;
use std::ptr::null_mut;

use fmi2_export::functions as f;
use fmi2_export::guid::interface_guid;
use fmi2_export::slave::{Causality, CoSimSlave, Variability, VariableKind};
use fmi2_export::types::*;
use hardening_support::{callbacks, resources_uri, Recorder};
use vehicle_fmu::VehicleSlave;
use wheelrail::model::equilibrium::static_equilibrium;
use wheelrail::model::outputs::Outputs;
use wheelrail::model::params::Parameters;
use wheelrail::model::profile::MeasuredProfile;
use wheelrail::model::system::{State, WheelsetTrack, DOF, PHI_S, PHI_W};
use wheelrail_fmu::variables::WheelRailSlave;

use fmi2Status::*;

// ------------------------------------------------------------------ the C-API driver

/// One instance of slave type `S` behind the generic FMI 2.0 C functions.
struct Fmu<S: CoSimSlave> {
    c: fmi2Component,
    recorder: Box<Recorder>,
    _slave: PhantomData<S>,
}

impl<S: CoSimSlave> Fmu<S> {
    fn new(resources: Option<&str>) -> Self {
        let recorder = Box::<Recorder>::default();
        let name = CString::new("derivatives").unwrap();
        let guid = CString::new(interface_guid(S::model_info())).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        let callbacks = callbacks(&recorder);
        let c = unsafe {
            f::instantiate::<S>(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &callbacks,
                fmi2False,
                fmi2False,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate returned null");
        Self {
            c,
            recorder,
            _slave: PhantomData,
        }
    }

    fn log(&self) -> String {
        let entries = self.recorder.entries.lock().unwrap();
        entries
            .iter()
            .map(|e| format!("[{:?}] {}\n", e.0, e.2))
            .collect()
    }

    fn check(&self, what: &str, status: fmi2Status) {
        assert_eq!(status, fmi2OK, "{what}: {}", self.log());
    }

    fn vr(name: &str) -> u32 {
        S::model_info()
            .variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }

    /// Every output of type Real with variability continuous: (name, value reference).
    fn continuous_real_outputs() -> Vec<(&'static str, u32)> {
        S::model_info()
            .variables
            .iter()
            .filter(|v| {
                v.causality == Causality::Output
                    && v.variability == Variability::Continuous
                    && matches!(v.kind, VariableKind::Real { .. })
            })
            .map(|v| (v.name, v.value_reference))
            .collect()
    }

    fn set_real(&self, vr: u32, value: f64) {
        self.check("fmi2SetReal", unsafe {
            f::set_real::<S>(self.c, &vr, 1, &value)
        });
    }

    fn set_integer(&self, vr: u32, value: i32) {
        let s = unsafe { f::set_integer::<S>(self.c, &vr, 1, &value) };
        self.check("fmi2SetInteger", s);
    }

    fn set_boolean(&self, vr: u32, value: bool) {
        let v = fmi2Boolean::from(value);
        self.check("fmi2SetBoolean", unsafe {
            f::set_boolean::<S>(self.c, &vr, 1, &v)
        });
    }

    fn set_string(&self, vr: u32, value: &str) {
        let s = CString::new(value).unwrap();
        let p = s.as_ptr();
        self.check("fmi2SetString", unsafe {
            f::set_string::<S>(self.c, &vr, 1, &p)
        });
    }

    fn get_reals(&self, vrs: &[u32]) -> Vec<f64> {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { f::get_real::<S>(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check("fmi2GetReal", s);
        out
    }

    fn output_derivatives(&self, vrs: &[u32]) -> Vec<f64> {
        let orders = vec![1; vrs.len()];
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            f::get_real_output_derivatives::<S>(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        self.check("fmi2GetRealOutputDerivatives", s);
        out
    }

    fn set_input_derivatives(&self, vrs: &[u32], values: &[f64]) {
        let orders = vec![1; vrs.len()];
        let s = unsafe {
            f::set_real_input_derivatives::<S>(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        };
        self.check("fmi2SetRealInputDerivatives", s);
    }

    fn setup_and_enter(&self) {
        let s = unsafe { f::setup_experiment::<S>(self.c, fmi2False, 0.0, 0.0, fmi2False, 0.0) };
        self.check("fmi2SetupExperiment", s);
        let s = unsafe { f::enter_initialization_mode::<S>(self.c) };
        self.check("fmi2EnterInitializationMode", s);
    }

    fn exit_initialization(&self) {
        let s = unsafe { f::exit_initialization_mode::<S>(self.c) };
        self.check("fmi2ExitInitializationMode", s);
    }

    fn step(&self, t: f64, h: f64) {
        self.check("fmi2DoStep", unsafe {
            f::do_step::<S>(self.c, t, h, fmi2True)
        });
    }

    fn save(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = null_mut();
        self.check("fmi2GetFMUstate", unsafe {
            f::get_fmu_state::<S>(self.c, &mut state)
        });
        state
    }

    fn restore(&self, state: fmi2FMUstate) {
        self.check("fmi2SetFMUstate", unsafe {
            f::set_fmu_state::<S>(self.c, state)
        });
    }

    fn free_state(&self, mut state: fmi2FMUstate) {
        self.check("fmi2FreeFMUstate", unsafe {
            f::free_fmu_state::<S>(self.c, &mut state)
        });
    }
}

impl<S: CoSimSlave> Drop for Fmu<S> {
    fn drop(&mut self) {
        unsafe { f::free_instance::<S>(self.c) };
    }
}

// ------------------------------------------------------------------ the comparison

/// Short step of the finite differences, s: a tenth of WheelRail's RK4 step, so that each
/// short step is one RK4 step (integration error O(h^5), far below the O(h^4) of R).
const H_FD: f64 = 1e-6;
/// Communication step of the runs, s.
const H_RUN: f64 = 1e-4;

/// Inputs of a run as functions of time: (value reference, value, first derivative).
type InputPlan<'a> = &'a dyn Fn(f64) -> Vec<(u32, f64, f64)>;

/// One checkpoint: the outputs at t_c + j h (j = 0..4) and the derivatives at t_c + 2h.
struct Checkpoint {
    time: f64,
    values: [Vec<f64>; 5],
    derivatives: Vec<f64>,
}

/// Runs `steps` communication steps with the inputs of `plan` (set at every communication
/// point with their derivatives) and takes a checkpoint every `every` steps unless `skip`
/// says its window (the values of the outputs at its ends) must be left out. Returns the
/// checkpoints and the number skipped.
fn run<S: CoSimSlave>(
    fmu: &Fmu<S>,
    outputs: &[u32],
    plan: InputPlan,
    steps: usize,
    every: usize,
    skip: &dyn Fn(&[f64], &[f64]) -> bool,
) -> (Vec<Checkpoint>, usize) {
    let mut checkpoints = Vec::new();
    let mut skipped = 0;
    for n in 0..steps {
        let t = n as f64 * H_RUN;
        let inputs = plan(t);
        let (vrs, values, rates): (Vec<u32>, Vec<f64>, Vec<f64>) =
            inputs
                .iter()
                .fold(Default::default(), |mut acc, &(vr, v, r)| {
                    acc.0.push(vr);
                    acc.1.push(v);
                    acc.2.push(r);
                    acc
                });
        for (&vr, &v) in vrs.iter().zip(&values) {
            fmu.set_real(vr, v);
        }
        if !vrs.is_empty() {
            fmu.set_input_derivatives(&vrs, &rates);
        }
        if n > 0 && n % every == 0 {
            let saved = fmu.save();
            let mut values: [Vec<f64>; 5] = Default::default();
            let mut derivatives = Vec::new();
            for (j, slot) in values.iter_mut().enumerate() {
                // The inputs go on along the same line: the FMU extrapolated them to this
                // point; their derivatives hold for one step only and are set again.
                if !vrs.is_empty() {
                    fmu.set_input_derivatives(&vrs, &rates);
                }
                *slot = fmu.get_reals(outputs);
                if j == 2 {
                    derivatives = fmu.output_derivatives(outputs);
                }
                if j < 4 {
                    fmu.step(t + j as f64 * H_FD, H_FD);
                }
            }
            fmu.restore(saved);
            fmu.free_state(saved);
            if skip(&values[0], &values[4]) {
                skipped += 1;
            } else {
                checkpoints.push(Checkpoint {
                    time: t + 2.0 * H_FD,
                    values,
                    derivatives,
                });
            }
        }
        fmu.step(t, H_RUN);
    }
    (checkpoints, skipped)
}

/// Compares the derivatives with the finite differences for every output (see the module
/// documentation); panics naming each failing output. Prints a table.
fn compare(title: &str, names: &[&str], checkpoints: &[Checkpoint]) {
    assert!(
        checkpoints.len() >= 20,
        "{title}: {} checkpoints",
        checkpoints.len()
    );
    println!("{title}: {} checkpoints", checkpoints.len());
    println!("| output | max abs rate | worst abs error | worst error / max rate | unresolved |");
    let mut failures = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let fd = |c: &Checkpoint| {
            let y = |j: usize| c.values[j][k];
            let f1 = (y(3) - y(1)) / (2.0 * H_FD);
            let f2 = (y(4) - y(0)) / (4.0 * H_FD);
            ((4.0 * f1 - f2) / 3.0, (f1 - f2).abs())
        };
        let scale = checkpoints
            .iter()
            .map(|c| fd(c).0.abs())
            .fold(0.0f64, f64::max);
        let mut unresolved = 0;
        let mut worst = 0.0f64;
        for c in checkpoints {
            let (richardson, spread) = fd(c);
            let d = c.derivatives[k];
            let magnitude = c.values.iter().map(|v| v[k].abs()).fold(0.0f64, f64::max);
            let rounding = 16.0 * f64::EPSILON * magnitude / H_FD;
            if spread > 1e-2 * scale + rounding {
                unresolved += 1;
                continue;
            }
            let error = (d - richardson).abs();
            worst = worst.max(error);
            let tolerance = 1e-4 * scale + spread + rounding;
            if error.is_nan() || error > tolerance {
                failures.push(format!(
                    "{name} at t = {:.6} s: derivative {d:e}, finite differences {richardson:e} \
                     (spread {spread:e}, tolerance {tolerance:e})",
                    c.time
                ));
            }
        }
        println!(
            "| {name} | {scale:.3e} | {worst:.2e} | {:.1e} | {unresolved} |",
            if scale > 0.0 { worst / scale } else { 0.0 }
        );
        if unresolved * 20 > checkpoints.len() {
            failures.push(format!(
                "{name}: {unresolved} of {} checkpoints not resolved by the finite differences",
                checkpoints.len()
            ));
        }
    }
    assert!(failures.is_empty(), "{title}:\n{}", failures.join("\n"));
}

// ------------------------------------------------------------------ WheelRail

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

/// Wheel angles of the samples of each wheel's profile file: the kinks of the
/// piecewise-linear irregularity.
fn profile_kinks(fmu: &Fmu<WheelRailSlave>, files: [&str; 2]) -> [(f64, Vec<f64>); 2] {
    [0, 1].map(|i| {
        let side = ["left", "right"][i];
        let radius =
            fmu.get_reals(&[Fmu::<WheelRailSlave>::vr(&format!("wheel.{side}.radius"))])[0];
        let profile = MeasuredProfile::from_file(&resources().join(files[i]), radius)
            .expect("shipped profile");
        (radius, profile.angles().to_vec())
    })
}

/// Whether a sample of either profile lies within the distance window [s0, s1] (plus a
/// margin of a micrometre).
fn window_has_kink(kinks: &[(f64, Vec<f64>); 2], s0: f64, s1: f64) -> bool {
    kinks.iter().any(|(radius, angles)| {
        let c = std::f64::consts::TAU * radius;
        angles.iter().any(|&theta| {
            // The sample's distances are theta r + m C; the nearest one at or after s0 - margin.
            let margin = 1e-6;
            let base = theta * radius;
            let m = ((s0 - margin - base) / c).ceil();
            let s = base + m * c;
            s <= s1 + margin
        })
    })
}

fn wheelrail_outputs() -> (Vec<&'static str>, Vec<u32>) {
    let outputs = Fmu::<WheelRailSlave>::continuous_real_outputs();
    (
        outputs.iter().map(|o| o.0).collect(),
        outputs.iter().map(|o| o.1).collect(),
    )
}

/// Every continuous Real output of WheelRail answers fmi2GetRealOutputDerivatives with
/// fmi2OK and a finite value (all at once and one by one); the Boolean outputs, order 2
/// and inputs are refused with fmi2Error and a message naming the variable.
#[test]
fn wheelrail_every_continuous_output_has_a_derivative() {
    type W = Fmu<WheelRailSlave>;
    let fmu = W::new(Some(&resources_uri()));
    fmu.setup_and_enter();
    fmu.exit_initialization();
    fmu.step(0.0, H_RUN);
    let (names, vrs) = wheelrail_outputs();
    assert_eq!(vrs.len(), 45, "{names:?}");
    let all = fmu.output_derivatives(&vrs);
    for (k, &vr) in vrs.iter().enumerate() {
        assert!(all[k].is_finite(), "{}: {}", names[k], all[k]);
        assert_eq!(fmu.output_derivatives(&[vr])[0], all[k], "{}", names[k]);
    }
    let order = 2;
    let mut value = 0.0;
    for (name, order) in [
        ("contact.left.in_contact", 1),
        ("contact.right.saturated", 1),
        ("bogie.left.z", 1),
        ("contact.left.N", order),
    ] {
        let vr = W::vr(name);
        let s = unsafe {
            f::get_real_output_derivatives::<WheelRailSlave>(fmu.c, &vr, 1, &order, &mut value)
        };
        assert_eq!(s, fmi2Error, "{name}");
        assert!(fmu.log().contains(name), "{name}: {}", fmu.log());
    }
}

/// The default passage (shipped synthetic profiles, 0.05 s, communication step 1e-4 s):
/// every output's derivative against the finite differences, away from the profiles'
/// kinks.
#[test]
fn wheelrail_default_passage_derivatives_match_finite_differences() {
    type W = Fmu<WheelRailSlave>;
    let fmu = W::new(Some(&resources_uri()));
    fmu.setup_and_enter();
    fmu.exit_initialization();
    let (names, vrs) = wheelrail_outputs();
    let kinks = profile_kinks(&fmu, wheelrail_fmu::variables::DEFAULT_PROFILE_FILES);
    let distance = names.iter().position(|n| *n == "track.distance").unwrap();
    let skip =
        |first: &[f64], last: &[f64]| window_has_kink(&kinks, first[distance], last[distance]);
    let (checkpoints, skipped) = run(&fmu, &vrs, &|_| Vec::new(), 500, 2, &skip);
    println!("{skipped} checkpoints skipped (profile kink in the window)");
    assert!(skipped < checkpoints.len() / 10, "{skipped} skipped");
    compare("default passage", &names, &checkpoints);
}

/// A run with nonzero input derivatives (bogie displacement and velocity and the external
/// forces moving), smooth irregularities (polygons and a rounded flat, no profile file),
/// saturated creep forces (mu = 0.05), Kalker's simplified law and a contact angle (spin):
/// every output's derivative against the finite differences.
#[test]
fn wheelrail_moving_inputs_smooth_profile_derivatives_match_finite_differences() {
    type W = Fmu<WheelRailSlave>;
    let fmu = W::new(Some(&resources_uri()));
    for side in ["left", "right"] {
        fmu.set_string(W::vr(&format!("wheel.{side}.profile_file")), "");
        fmu.set_integer(W::vr(&format!("wheel.{side}.polygon.order")), 7);
        fmu.set_real(W::vr(&format!("wheel.{side}.polygon.amplitude")), 4e-5);
    }
    fmu.set_real(W::vr("wheel.left.flat.depth"), 3e-4);
    fmu.set_real(W::vr("wheel.left.flat.position"), 0.1);
    fmu.set_real(W::vr("wheel.right.contact_angle"), 0.05);
    fmu.set_boolean(W::vr("contact.saturation"), true);
    fmu.set_real(W::vr("contact.friction_coefficient"), 0.05);
    fmu.set_integer(W::vr("contact.tangential_law"), 2);
    fmu.setup_and_enter();
    fmu.exit_initialization();
    let z = [W::vr("bogie.left.z"), W::vr("bogie.right.z")];
    let v = [W::vr("bogie.left.v"), W::vr("bogie.right.v")];
    let force = [
        W::vr("suspension.left.F_ext"),
        W::vr("suspension.right.F_ext"),
    ];
    // Bogie ends moving by 1 mm at 15 and 23 Hz, external forces of 2 kN at 40 Hz.
    let plan = |t: f64| {
        let mut inputs = Vec::new();
        for (i, hz) in [15.0, 23.0].into_iter().enumerate() {
            let w = std::f64::consts::TAU * hz;
            let a = 1e-3;
            inputs.push((z[i], a * (w * t).sin(), a * w * (w * t).cos()));
            inputs.push((v[i], a * w * (w * t).cos(), -a * w * w * (w * t).sin()));
            let wf = std::f64::consts::TAU * 40.0;
            let sign = 1.0 - 2.0 * i as f64;
            inputs.push((
                force[i],
                sign * 2e3 * (wf * t).sin(),
                sign * 2e3 * wf * (wf * t).cos(),
            ));
        }
        inputs
    };
    let (names, vrs) = wheelrail_outputs();
    let (checkpoints, skipped) = run(&fmu, &vrs, &plan, 500, 2, &|_, _| false);
    assert_eq!(skipped, 0);
    compare(
        "moving inputs, smooth profiles, saturation",
        &names,
        &checkpoints,
    );
}

// ------------------------------------------------------------------ Vehicle

/// Vehicle.fmu, with the primary forces moving (their derivatives set): every output's
/// derivative against the finite differences.
#[test]
fn vehicle_derivatives_match_finite_differences() {
    type V = Fmu<VehicleSlave>;
    let fmu = V::new(None);
    let outputs = V::continuous_real_outputs();
    assert_eq!(outputs.len(), 11, "{outputs:?}");
    let names: Vec<_> = outputs.iter().map(|o| o.0).collect();
    let vrs: Vec<_> = outputs.iter().map(|o| o.1).collect();
    fmu.setup_and_enter();
    fmu.set_real(V::vr("init.bogie.left.z"), -0.03);
    fmu.set_real(V::vr("init.bogie.right.z"), -0.031);
    fmu.exit_initialization();
    let rest = fmu.get_reals(&[V::vr("static.left.F"), V::vr("static.right.F")]);
    let force = [V::vr("suspension.left.F"), V::vr("suspension.right.F")];
    // Rest forces plus 3 kN at 4 Hz (bounce and roll) and 1 kN at 31 Hz.
    let plan = |t: f64| {
        (0..2)
            .map(|i| {
                let (w1, w2) = (std::f64::consts::TAU * 4.0, std::f64::consts::TAU * 31.0);
                let sign = 1.0 - 2.0 * i as f64;
                let value = rest[i] + 3e3 * (w1 * t).sin() + sign * 1e3 * (w2 * t).sin();
                let rate = 3e3 * w1 * (w1 * t).cos() + sign * 1e3 * w2 * (w2 * t).cos();
                (force[i], value, rate)
            })
            .collect()
    };
    let (checkpoints, _) = run(&fmu, &vrs, &plan, 500, 2, &|_, _| false);
    compare("Vehicle", &names, &checkpoints);
    // Every output of the vehicle is affine in its state, so an input derivative changes
    // no output derivative at once (no feed-through): the accelerations do.
    let before = fmu.output_derivatives(&vrs);
    fmu.set_input_derivatives(&force, &[1e6, -1e6]);
    assert_eq!(fmu.output_derivatives(&vrs), before);
}

// ------------------------------------------------------------------ the model level

/// Every continuous output field of [`Outputs`], named as in the variable table.
fn fields(o: &Outputs) -> Vec<(String, f64)> {
    let mut v = vec![
        ("track.distance".to_string(), o.distance),
        ("wheelset.z".into(), o.wheelset_z),
        ("wheelset.phi".into(), o.wheelset_phi),
        ("wheelset.v".into(), o.wheelset_v),
        ("wheelset.omega".into(), o.wheelset_omega),
        ("sleeper.z".into(), o.sleeper_z),
        ("sleeper.phi".into(), o.sleeper_phi),
    ];
    for (i, side) in ["left", "right"].iter().enumerate() {
        let w = &o.wheels[i];
        for (name, value) in [
            ("contact.N", w.normal_force),
            ("contact.Fx", w.longitudinal_force),
            ("contact.Fy", w.lateral_force),
            ("contact.penetration", w.penetration),
            ("contact.a", w.semi_axis_a),
            ("contact.b", w.semi_axis_b),
            ("contact.creepage.longitudinal", w.creepage_longitudinal),
            ("contact.creepage.lateral", w.creepage_lateral),
            ("contact.creepage.spin", w.creepage_spin),
            ("wheel.z", w.wheel_z),
            ("wheel.v", w.wheel_v),
            ("rail.z", w.rail_z),
            ("rail.v", w.rail_v),
            ("sleeper.side.z", w.sleeper_z),
            ("wheel.irregularity", w.irregularity),
            ("wheel.trajectory", w.trajectory),
            ("suspension.F", w.suspension_force_on_bogie),
        ] {
            v.push((format!("{name} ({side})"), value));
        }
    }
    v
}

/// A model with smooth irregularities, moving inputs, optional saturation (low mu) and the
/// chosen law, at its static equilibrium.
fn smooth_model(saturation: bool, simplified: bool) -> (WheelsetTrack, State) {
    use wheelrail::model::creep::TangentialLaw;
    let mut p = Parameters {
        saturation,
        friction_coefficient: 0.05,
        tangential_law: if simplified {
            TangentialLaw::KalkerSimplified
        } else {
            TangentialLaw::KalkerLinear
        },
        ..Parameters::default()
    };
    let left = &mut p.left.irregularity;
    left.flat_depth = 5e-4;
    left.polygon_order = 7;
    left.polygon_amplitude = 3e-5;
    p.right.irregularity.polygon_order = 3;
    p.right.irregularity.polygon_amplitude = -2e-5;
    p.right.contact_angle = 0.05;
    let mut m = WheelsetTrack::new(p, None).expect("model builds");
    let x0 = static_equilibrium(&mut m, 0.0).expect("equilibrium").state;
    // Inputs set at t = 0.02 s, moving (extrapolated with their derivatives).
    let i = &mut m.inputs;
    i.reference_time = 0.02;
    (i.bogie_z, i.bogie_z_slope) = ([2e-4, -1e-4], [-2e-3, 4e-3]);
    (i.bogie_v, i.bogie_v_slope) = ([-0.01, 0.03], [0.3, -0.7]);
    (i.force_ext, i.force_ext_slope) = ([-120.0, 60.0], [-3e3, 1e3]);
    (m, x0)
}

/// `output_rates` against the central difference of the output map along the trajectory
/// direction (t, x) + tau (1, x'), Richardson-extrapolated, for states around equilibrium
/// with random perturbations (contact loss on some draws), both laws, with and without
/// saturation (its saturated branch visited).
#[test]
fn model_output_rates_are_the_directional_derivative_of_the_outputs() {
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let tau = 1e-7;
    let (mut lifted, mut saturated, mut checked) = (0, 0, 0);
    for (saturation, simplified) in [(false, false), (true, false), (false, true), (true, true)] {
        let (m, x0) = smooth_model(saturation, simplified);
        for draw in 0..500 {
            let t = 0.1 * (uniform() + 1.0);
            let mut x = x0;
            for k in 0..DOF {
                let size = if k == PHI_W || k == PHI_S { 0.1 } else { 1.0 };
                x[k] += 1e-4 * size * uniform();
                x[DOF + k] += 0.05 * uniform();
            }
            let dx = m.derivative(t, &x);
            let at = |s: f64| fields(&m.outputs(t + s * tau, &(x + dx * (s * tau))));
            let (p1, m1, p2, m2) = (at(1.0), at(-1.0), at(2.0), at(-2.0));
            let outputs = m.outputs(t, &x);
            let rates = fields(&m.output_rates(t, &x));
            assert_eq!(rates[7 + 17].0, "contact.N (right)");
            // The contact switches within (or near) the window: N, a, b, F_x, F_y are not
            // differentiable there (a, b ~ delta^(1/2)).
            let switching = (0..2).any(|i| {
                let delta = outputs.wheels[i].penetration;
                let delta_rate = rates[7 + 17 * i + 3].1;
                delta.abs() < 20.0 * tau * delta_rate.abs()
            });
            if switching {
                continue;
            }
            lifted += outputs.wheels.iter().filter(|w| !w.in_contact).count();
            saturated += outputs.wheels.iter().filter(|w| w.saturated).count();
            checked += 1;
            for (k, (name, rate)) in rates.iter().enumerate() {
                let f1 = (p1[k].1 - m1[k].1) / (2.0 * tau);
                let f2 = (p2[k].1 - m2[k].1) / (4.0 * tau);
                let richardson = (4.0 * f1 - f2) / 3.0;
                let size = [&p2, &m2].iter().map(|o| o[k].1.abs()).fold(0.0, f64::max);
                let tolerance =
                    1e-6 * richardson.abs() + (f1 - f2).abs() + 64.0 * f64::EPSILON * size / tau;
                assert!(
                    (rate - richardson).abs() <= tolerance,
                    "saturation {saturation}, simplified {simplified}, draw {draw}, {name}: \
                     rate {rate:e} vs {richardson:e} (tolerance {tolerance:e})"
                );
            }
        }
    }
    assert!(checked > 1500, "{checked} draws checked");
    assert!(lifted > 50, "lift-off visited {lifted} times");
    assert!(saturated > 50, "saturation visited {saturated} times");
}

/// At a sample of a measured (piecewise-linear) profile the irregularity's rate is the
/// one-sided derivative in the direction of travel: the forward difference, not the
/// backward one.
#[test]
fn irregularity_rate_at_a_profile_kink_is_the_forward_derivative() {
    let mut p = Parameters::default();
    p.left.irregularity.profile_file =
        Some(wheelrail_fmu::variables::DEFAULT_PROFILE_FILES[0].into());
    let mut m = WheelsetTrack::new(p, Some(&resources())).expect("model builds");
    let x = static_equilibrium(&mut m, 0.0).expect("equilibrium").state;
    let profile = m.wheels[0].profile.measured.clone().expect("measured");
    let r = m.wheels[0].radius;
    let v = m.speed();
    let mut distinct = 0;
    for k in [17, 200, 455] {
        // The time at which the contact is on sample k.
        let t = profile.angles()[k] * r / v;
        let s = m.distance_rolled(t);
        let rate = m.output_rates(t, &x).wheels[0].irregularity;
        let eps = |s: f64| m.wheels[0].profile.radial_deviation(s);
        let ds = 1e-5 * profile.angles()[1] * r;
        let forward = (eps(s + ds) - eps(s)) / ds * v;
        let backward = (eps(s) - eps(s - ds)) / ds * v;
        assert!(
            (rate - forward).abs() <= 1e-6 * forward.abs() + 1e-9,
            "sample {k}: {rate} vs forward {forward}"
        );
        if (forward - backward).abs() > 1e-3 * forward.abs() {
            distinct += 1;
        }
    }
    assert!(distinct >= 2, "the samples chosen must be kinks");
}
