//! WheelRail.fmu with the discretely supported track (`track.model = 1`, docs/track.md
//! section 8): the sleeper-passing ripple, the low-frequency agreement with a lumped track
//! of the same static stiffness, Model Exchange's refusal, exact state restore and an
//! allocation-free doStep. Variables are looked up by name.

mod alloc_counter;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use alloc_counter::{allocations, CountingAllocator};
use fmi2_export::in_process::{InProcess, InProcessOptions};
use fmi2_export::instance::{Instance, InstantiateArgs};
use fmi2_export::logger::Sink;
use fmi2_export::slave::{CoSimSlave, NoLog};
use fmi2_export::types::fmi2ModelExchange;
use wheelrail::model::params::Parameters;
use wheelrail::model::track::{DiscreteTrack, TrackModel};
use wheelrail_fmu::variables::TABLE;
use wheelrail_fmu::WheelRailSlave;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn resources() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("resources")
}

fn vr(name: &str) -> u32 {
    InProcess::<WheelRailSlave>::value_reference(name)
        .unwrap_or_else(|| panic!("WheelRail has no variable {name}"))
}

type Fmu = InProcess<WheelRailSlave>;

fn instance() -> Fmu {
    let dir = resources();
    let mut options = InProcessOptions::new("discrete");
    options.resource_dir = Some(&dir);
    Fmu::instantiate(options, |status, category, message| {
        eprintln!("{status:?} [{category}] {message}")
    })
    .expect("instantiates")
}

fn set_real(fmu: &mut Fmu, name: &str, value: f64) {
    fmu.set_real(&[vr(name)], &[value])
        .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
}

fn set_integer(fmu: &mut Fmu, name: &str, value: i32) {
    fmu.set_integer(&[vr(name)], &[value])
        .unwrap_or_else(|e| panic!("{name} = {value}: {e}"));
}

fn get(fmu: &mut Fmu, name: &str) -> f64 {
    let mut v = [f64::NAN];
    fmu.get_real(&[vr(name)], &mut v).unwrap();
    v[0]
}

/// Round wheels (no profile files) on the given track at `speed`, with the settings of
/// `configure`, initialized at t = 0.
fn round_wheels_with(track_model: i32, speed: f64, configure: impl FnOnce(&mut Fmu)) -> Fmu {
    let mut fmu = instance();
    fmu.set_string(
        &[
            vr("wheel.left.profile_file"),
            vr("wheel.right.profile_file"),
        ],
        &["", ""],
    )
    .unwrap();
    set_integer(&mut fmu, "track.model", track_model);
    set_real(&mut fmu, "vehicle.speed", speed);
    configure(&mut fmu);
    fmu.setup_experiment(None, 0.0, None).unwrap();
    fmu.enter_initialization_mode().unwrap();
    fmu.exit_initialization_mode().unwrap();
    fmu
}

fn round_wheels(track_model: i32, speed: f64) -> Fmu {
    round_wheels_with(track_model, speed, |_| {})
}

/// `name` after each of `n` communication steps of `h`.
fn history(fmu: &mut Fmu, name: &str, n: usize, h: f64) -> Vec<f64> {
    let mut t = 0.0;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        fmu.do_step(t, h, true).unwrap();
        t = (k + 1) as f64 * h;
        out.push(get(fmu, name));
    }
    out
}

/// Amplitude of the component of `x` (sampled every `h`) at `f` Hz: the projection on
/// cos and sin over the record (Hann-windowed, amplitude-corrected).
fn amplitude(x: &[f64], h: f64, f: f64) -> f64 {
    let n = x.len() as f64;
    let (mut c, mut s, mut w_sum) = (0.0, 0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let w = 0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / n).cos();
        let phase = std::f64::consts::TAU * f * k as f64 * h;
        c += w * v * phase.cos();
        s += w * v * phase.sin();
        w_sum += w;
    }
    2.0 * (c * c + s * s).sqrt() / w_sum
}

#[test]
fn round_wheel_gives_a_normal_force_ripple_at_the_sleeper_passing_frequency() {
    // 30 km/h over 0.6 m sleepers: v / s = 13.89 Hz. The first 0.3 s (the wheelset settling
    // from the static state into the rolling one) are left out; 1.2 s = 16.7 periods are
    // analysed.
    let speed = 30.0 / 3.6;
    let passing = speed / 0.6;
    let h = 1e-3;
    let ripple = |track_model: i32| {
        let mut fmu = round_wheels(track_model, speed);
        let n = history(&mut fmu, "contact.left.N", 1500, h);
        let tail = &n[300..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        tail.iter().map(|v| v - mean).collect::<Vec<_>>()
    };
    let discrete = ripple(1);
    // The spectrum's largest line between 0.3 and 1.5 v/s.
    let grid: Vec<f64> = (0..=240)
        .map(|k| passing * (0.3 + 1.2 * k as f64 / 240.0))
        .collect();
    let (peak_f, peak) = grid
        .iter()
        .map(|&f| (f, amplitude(&discrete, h, f)))
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    eprintln!(
        "ripple peak {peak:.2} N at {peak_f:.3} Hz (v/s = {passing:.3} Hz); at 0.5 v/s {:.3} N, \
         at 1.5 v/s {:.3} N",
        amplitude(&discrete, h, 0.5 * passing),
        amplitude(&discrete, h, 1.5 * passing)
    );
    // Tolerance: the grid step (0.5 % of v/s) and the window's resolution; the line must be
    // within 2 % of v/s.
    assert!(
        (peak_f - passing).abs() < 0.02 * passing,
        "peak at {peak_f} Hz, v/s = {passing} Hz"
    );
    // The minimal wheel's estimate at 30 km/h is 48 N (docs/track.md, section 4.3): the full
    // wheelset's is of that size.
    assert!(peak > 10.0 && peak < 500.0, "ripple {peak} N");
    for f in [0.5 * passing, 1.5 * passing] {
        let a = amplitude(&discrete, h, f);
        assert!(a < 0.1 * peak, "{a} N at {f} Hz against {peak} N at v/s");
    }
    // The lumped track has no sleepers to pass.
    let lumped = ripple(0);
    let a = amplitude(&lumped, h, passing);
    assert!(a < 1e-3 * peak, "lumped track ripple {a} N");
}

#[test]
fn slow_quasi_static_run_agrees_with_a_lumped_track_of_the_same_static_stiffness() {
    // The wheel at mid-span moving 0.1 m over the run (0.1 m/s), the load changed at 2 Hz
    // through suspension.left.F_ext (10 kN). The lumped track is given the discrete
    // track's static flexibility under the wheels at mid-span (in-phase f_S, anti-phase
    // f_A; c = min(f_S, f_A)/2: pads 1/c, ballast 1/(f_S - c), ballast half distance
    // d_r sqrt((f_S - c)/(f_A - c)), the stand-in of the discrete track's static start).
    let p = Parameters::default();
    let mut tp = p.discrete_track_parameters();
    tp.wheel_start = 0.3;
    let f = DiscreteTrack::new(tp).unwrap().static_flexibility(0.05);
    let (f_s, f_a) = (f[0][0] + f[0][1], f[0][0] - f[0][1]);
    let run = |track_model: i32, amplitude: f64| {
        let mut fmu = round_wheels_with(track_model, 0.1, |fmu| {
            if track_model == 0 {
                let c = 0.5 * f_s.min(f_a);
                set_real(fmu, "pad.stiffness", 1.0 / c);
                set_real(fmu, "ballast.stiffness", 1.0 / (f_s - c));
                let d_b = p.rail_seat_half_distance / ((f_a - c) / (f_s - c)).sqrt();
                set_real(fmu, "geometry.d_b", d_b);
            }
            set_real(fmu, "track.wheel_start", 0.3);
        });
        let h = 2e-3;
        let mut out = Vec::new();
        for k in 0..500 {
            let t = k as f64 * h;
            let force = amplitude * (std::f64::consts::TAU * 2.0 * (t + h)).sin();
            set_real(&mut fmu, "suspension.left.F_ext", force);
            fmu.do_step(t, h, true).unwrap();
            out.push((get(&mut fmu, "wheelset.z"), get(&mut fmu, "contact.left.N")));
        }
        // Relative to the start (the same static state on both, to rounding).
        let z0 = out[0].0;
        out.iter().map(|&(z, n)| (z - z0, n)).collect::<Vec<_>>()
    };
    // The response to the load: the run with it minus the run without (which takes out
    // the discrete track's change of static flexibility along the 0.1 m rolled, 0.7 %).
    let response = |track_model: i32| {
        let loaded = run(track_model, 1e4);
        let unloaded = run(track_model, 0.0);
        loaded
            .iter()
            .zip(&unloaded)
            .map(|(a, b)| (a.0 - b.0, a.1 - b.1))
            .collect::<Vec<_>>()
    };
    let discrete = response(1);
    let lumped = response(0);
    let swing = |v: &[(f64, f64)], pick: fn(&(f64, f64)) -> f64| {
        let (lo, hi) = v
            .iter()
            .map(pick)
            .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
        hi - lo
    };
    let z_swing = swing(&lumped, |x| x.0);
    let n_swing = swing(&lumped, |x| x.1);
    let dz = discrete
        .iter()
        .zip(&lumped)
        .map(|(a, b)| (a.0 - b.0).abs())
        .fold(0.0, f64::max);
    let dn = discrete
        .iter()
        .zip(&lumped)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "wheelset z: swing {z_swing:.4e} m, largest difference {dz:.3e} m; N: swing {n_swing:.1} N, \
         largest difference {dn:.2} N"
    );
    assert!(
        z_swing > 1e-5 && n_swing > 1e3,
        "the load moves the wheelset"
    );
    assert!(
        dz < 0.02 * z_swing,
        "z differs by {dz} m of a {z_swing} m swing"
    );
    assert!(
        dn < 0.01 * n_swing,
        "N differs by {dn} N of a {n_swing} N swing"
    );
}

#[test]
fn model_exchange_refuses_the_discrete_track_naming_track_model() {
    let log: Arc<Mutex<Vec<String>>> = Arc::default();
    let sink_log = log.clone();
    let uri = format!("file://{}/", resources().display());
    let guid = wheelrail_fmu::guid();
    let mut me = Instance::<WheelRailSlave>::instantiate_with(
        InstantiateArgs {
            instance_name: Some("me"),
            fmu_type: fmi2ModelExchange,
            guid: Some(&guid),
            resource_location: Some(&uri),
            sink: Sink::Rust(Box::new(move |_, _, message: &str| {
                sink_log.lock().unwrap().push(message.to_string())
            })),
            visible: false,
            logging_on: true,
        },
        Some(&wheelrail_fmu::variables::MODEL_EXCHANGE),
    )
    .expect("Model Exchange instance");
    let refused = me.set_integer(&[vr("track.model")], &[1]).unwrap_err();
    let text = format!("{refused:?}\n{}", log.lock().unwrap().join("\n"));
    assert!(
        text.contains("track.model") && text.contains("Model Exchange"),
        "the message names track.model: {text}"
    );
    // The lumped track stays available.
    assert!(me.set_integer(&[vr("track.model")], &[0]).is_ok());
}

#[test]
fn a_saved_state_restores_the_discrete_track_exactly() {
    let mut fmu = instance();
    for side in ["left", "right"] {
        set_real(&mut fmu, &format!("wheel.{side}.flat.depth"), 0.3e-3);
    }
    set_integer(&mut fmu, "track.model", 1);
    fmu.setup_experiment(None, 0.0, None).unwrap();
    fmu.enter_initialization_mode().unwrap();
    fmu.exit_initialization_mode().unwrap();
    let h = 1e-3;
    for k in 0..20 {
        fmu.do_step(k as f64 * h, h, true).unwrap();
    }
    let saved = fmu.get_fmu_state().unwrap();
    let bytes = fmu.serialize_fmu_state(&saved).unwrap();
    let names = [
        "contact.left.N",
        "rail.right.z",
        "sleeper.left.support_force",
        "rail.left.z_observation",
    ];
    let run = |fmu: &mut Fmu| {
        let mut out = Vec::new();
        for k in 20..60 {
            fmu.do_step(k as f64 * h, h, false).unwrap();
            for name in names {
                out.push(get(fmu, name).to_bits());
            }
        }
        out
    };
    let first = run(&mut fmu);
    fmu.set_fmu_state(&saved).unwrap();
    let again = run(&mut fmu);
    assert_eq!(first, again, "get/set FMU state");
    let restored = fmu.deserialize_fmu_state(&bytes).unwrap();
    fmu.set_fmu_state(&restored).unwrap();
    let deserialized = run(&mut fmu);
    assert_eq!(first, deserialized, "serialized FMU state");
    let peak = first
        .chunks(names.len())
        .map(|c| f64::from_bits(c[0]))
        .fold(0.0, f64::max);
    assert!(
        peak > 80e3,
        "the flat hits within the compared steps ({peak} N)"
    );
}

#[test]
fn do_step_over_the_discrete_track_allocates_nothing() {
    let mut slave = WheelRailSlave::instantiate(Some(resources())).unwrap();
    let row = |name: &str| TABLE.by_name(name).unwrap();
    row("track.model").set_integer(&mut slave, 1).unwrap();
    slave.setup_experiment(None, 0.0, None).unwrap();
    slave.exit_initialization_mode(&mut NoLog).unwrap();
    let h = 1e-3;
    // A first step (the step's coefficients), then the counted ones.
    slave.do_step(h, &mut NoLog).unwrap();
    let before = allocations();
    for k in 2..40 {
        slave.do_step(k as f64 * h, &mut NoLog).unwrap();
    }
    assert_eq!(allocations(), before, "allocations in doStep");
    let n = row("contact.left.N").get_real(&mut slave).unwrap();
    assert!(n > 1e4, "in contact ({n} N)");
}

/// Output derivatives are defined for the lumped track's states only: with the discrete
/// track `fmi2GetRealOutputDerivatives` is refused naming the variable, writes nothing,
/// and the instance steps on; the lumped track answers the same call.
#[test]
fn output_derivatives_are_refused_over_the_discrete_track_naming_the_variable() {
    let n = vr("contact.left.N");
    let mut lumped = round_wheels(0, 10.0);
    let mut rate = [f64::NAN];
    lumped
        .get_real_output_derivatives(&[n], &[1], &mut rate)
        .expect("the lumped track has output derivatives");
    assert!(rate[0].is_finite());

    let mut fmu = round_wheels(1, 10.0);
    fmu.do_step(0.0, 1e-3, true).unwrap();
    let mut value = [12345.0];
    let refused = fmu
        .get_real_output_derivatives(&[n], &[1], &mut value)
        .expect_err("refused over the discrete track");
    assert_eq!(refused.function, "fmi2GetRealOutputDerivatives");
    assert!(
        refused.message.contains("contact.left.N") && refused.message.contains("track.model"),
        "names the variable and the track: {}",
        refused.message
    );
    assert_eq!(value[0], 12345.0, "nothing written");
    fmu.do_step(1e-3, 1e-3, true).expect("steps on");
    assert!(get(&mut fmu, "contact.left.N").is_finite());
}
