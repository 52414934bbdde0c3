//! Extreme and bad parameters through the exported C API: each case either works (and
//! its outputs are finite and physical) or fails with a clear message at the right call;
//! none crashes.
//! - speed at the lower bound 0.1 m/s (DOPRI5 works; RK4 at 1e-4 s is unstable there and
//!   fmi2ExitInitializationMode says so; a speed change to it during the run makes the
//!   next doStep discard before any work) and at the upper bound 40 m/s (straight track
//!   works; in a 50 m curve no equilibrium exists);
//! - the cap `solver.max_steps` on internal steps per doStep (RK4: a 100 s step refused at
//!   once; DOPRI5 at tolerance 1e-12: a 10 s step stops at the cap, the state usable);
//! - a flat far deeper than the static penetration: the wheel leaves the rail (time in
//!   contact loss > 0, the in-contact flag drops, N = 0 meanwhile, a log message), and
//!   lands again;
//! - communication step sizes from 1e-9 s to 10 s;
//! - profile files that are empty, binary, huge (sparse) or contain NaN: the error comes
//!   at fmi2ExitInitializationMode and names the file (and the line where there is one),
//!   after which fmi2Reset gives a working instance.

mod hardening_support;

use fmi2_export::types::{fmi2Boolean, fmi2Status};
use hardening_support::*;
use std::path::PathBuf;

fn get_bool(fmu: &Fmu, vr: u32) -> bool {
    let mut v: fmi2Boolean = 0;
    assert_eq!(
        unsafe { wheelrail_fmu::c_api::fmi2GetBoolean(fmu.c, &vr, 1, &mut v) },
        fmi2OK
    );
    v != 0
}

fn smooth(fmu: &Fmu) {
    assert_eq!(fmu.set_string(vr("wheel.left.profile_file"), ""), fmi2OK);
    assert_eq!(fmu.set_string(vr("wheel.right.profile_file"), ""), fmi2OK);
}

/// Steps `n` x `h`, asserting fmi2OK, finite outputs and N >= 0 after each; returns the
/// number of steps after which the left wheel was out of contact.
fn run_checked(fmu: &Fmu, n: usize, h: f64) -> usize {
    let mut out_of_contact = 0;
    for k in 0..n {
        let s = fmu.step(k as f64 * h, h);
        assert_eq!(s, fmi2OK, "step {k} of {h} s: {}", fmu.log_text());
        let v = fmu
            .get_reals(&[
                vr("contact.left.N"),
                vr("contact.right.N"),
                vr("wheel.left.z"),
            ])
            .unwrap();
        assert!(v.iter().all(|x| x.is_finite()), "step {k}: {v:?}");
        assert!(v[0] >= 0.0 && v[1] >= 0.0, "step {k}: N = {v:?}");
        if !get_bool(fmu, vr("contact.left.in_contact")) {
            assert_eq!(v[0], 0.0, "out of contact but N_L = {}", v[0]);
            out_of_contact += 1;
        }
    }
    out_of_contact
}

fn set_int(fmu: &Fmu, vr: u32, v: i32) -> fmi2Status {
    unsafe { wheelrail_fmu::c_api::fmi2SetInteger(fmu.c, &vr, 1, &v) }
}

#[test]
fn speed_at_the_lower_bound_0_1_m_per_s() {
    // DOPRI5 adapts to the stiff creep damping (~ G a b C / v, large at low v): works.
    let fmu = Fmu::new("slow dopri5");
    assert_eq!(set_int(&fmu, vr("solver.method"), 2), fmi2OK);
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.1), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    run_checked(&fmu, 500, 1e-4);
    let d = fmu.get_real(vr("track.distance"));
    assert!((d - 0.1 * 0.05).abs() < 1e-15, "{d}");
    // RK4 at the default 1e-5 s is stable there (the limit falls as v: 7.7e-6 s at
    // 0.01 m/s, ~7.7e-5 s at 0.1 m/s, docs/model.md section 6.1), but a step of 1e-4 s is
    // not: fmi2ExitInitializationMode says so (not fmi2SetupExperiment or
    // fmi2EnterInitializationMode before it, not a doStep after), naming the step, the
    // limit, the speed and the fixes.
    let fmu = Fmu::new("slow rk4");
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.1), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), 1e-4), fmi2OK);
    unsafe {
        assert_eq!(
            wheelrail_fmu::c_api::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(
            wheelrail_fmu::c_api::fmi2EnterInitializationMode(fmu.c),
            fmi2OK
        );
        assert_eq!(
            wheelrail_fmu::c_api::fmi2ExitInitializationMode(fmu.c),
            fmi2Error
        );
    }
    let log = fmu.log_text();
    for needle in [
        "solver.rk4_step = 1.000e-4 s is unstable",
        "vehicle.speed = 0.1 m/s",
        "2.7853",
        "largest stable step is 7.",
        "solver.method = 2 (DOPRI5",
    ] {
        assert!(log.contains(needle), "{needle:?} not in: {log}");
    }
    let limit: f64 = log
        .split("largest stable step is ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no limit in: {log}"));
    // The creep-damped roll: lambda ~ 1/v, so ten times the limit at 0.01 m/s, within the
    // few percent the other damping terms add.
    assert!((7.0e-5..=8.0e-5).contains(&limit), "{limit}");
    // The suggested step (half the limit, from the message) runs: 0.05 s over the shipped
    // profiles, outputs finite, N >= 0.
    let suggested: f64 = log
        .split("set solver.rk4_step <= ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no suggested step in: {log}"));
    assert!(
        (0.45 * limit..=0.5 * limit).contains(&suggested),
        "{suggested} vs {limit}"
    );
    assert_eq!(fmu.reset(), fmi2OK);
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.1), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), suggested), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    run_checked(&fmu, 500, 1e-4);
    let d = fmu.get_real(vr("track.distance"));
    assert!((d - 0.1 * 0.05).abs() < 1e-15, "{d}");
    // A step between half the limit and the limit: stable but above half the limit,
    // fmi2Warning saying so, and the run works.
    let fmu = Fmu::new("slowish rk4");
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.1), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), 0.75 * limit), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2Warning, "{}", fmu.log_text());
    assert!(
        fmu.log_text().contains("above half the stability limit"),
        "{}",
        fmu.log_text()
    );
    run_checked(&fmu, 100, 1e-4);
    // Below the declared bound: refused at the setter, the old value kept.
    let fmu = Fmu::new("slower");
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.0), fmi2Error);
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.01), fmi2Error);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    assert_eq!(fmu.get_real(vr("vehicle.speed")), 50.0 / 3.6);
}

#[test]
fn speed_at_the_upper_bound_40_m_per_s() {
    // Straight track: works with both integrators over the shipped profiles.
    for method in [1, 2] {
        let fmu = Fmu::new("fast");
        assert_eq!(set_int(&fmu, vr("solver.method"), method), fmi2OK);
        assert_eq!(set_int(&fmu, vr("track.curve_direction"), 0), fmi2OK);
        assert_eq!(fmu.set_real(vr("track.cant"), 0.0), fmi2OK);
        assert_eq!(fmu.set_real(vr("vehicle.speed"), 40.0), fmi2OK);
        assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
        // 0.05 s: 2 m rolled, three quarters of a revolution of the shipped profiles.
        run_checked(&fmu, 500, 1e-4);
        let d = fmu.get_real(vr("track.distance"));
        assert!((d - 2.0).abs() < 1e-11, "{d}");
    }
    // Above the declared bound: refused at the setter.
    let fmu = Fmu::new("too fast");
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 100.0), fmi2Error);
    // In a 50 m curve at 30 m/s the unbalanced lateral acceleration (30^2/50 - g h/(2 a0)
    // = 17 m/s^2) unloads the inner wheel completely: no static equilibrium exists, and
    // fmi2ExitInitializationMode says so, naming the lift-off; fmi2Reset recovers.
    let fmu = Fmu::new("overturn");
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 30.0), fmi2OK);
    assert_eq!(fmu.set_real(vr("track.curve_radius"), 50.0), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2Error);
    assert!(fmu.log_text().contains("lifts off"), "{}", fmu.log_text());
    assert_eq!(fmu.reset(), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    run_checked(&fmu, 5, 1e-4);
}

#[test]
fn flat_deeper_than_the_static_penetration_loses_contact_without_crashing() {
    let fmu = Fmu::new("flat");
    smooth(&fmu);
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 30.0), fmi2OK);
    let depth = 3e-3;
    assert_eq!(fmu.set_real(vr("wheel.left.flat.depth"), depth), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    let static_penetration = fmu.get_real(vr("contact.left.penetration"));
    assert!(
        static_penetration > 0.0 && static_penetration < depth / 10.0,
        "static penetration {static_penetration} m vs flat {depth} m"
    );
    // One revolution: 2 pi 0.43 m / 30 m/s = 0.09 s; run 0.2 s.
    let h = 5e-5;
    let n = 4000;
    let lost = run_checked(&fmu, n, h);
    let time_in_loss = lost as f64 * h;
    eprintln!(
        "flat {depth} m at 30 m/s: {time_in_loss} s of {} s out of contact",
        n as f64 * h
    );
    assert!(time_in_loss > 0.0, "the wheel never left the rail");
    assert!(
        time_in_loss < 0.5 * n as f64 * h,
        "the wheel stayed in the air: {time_in_loss} s"
    );
    assert!(get_bool(&fmu, vr("contact.left.in_contact")) || lost > 0);
    let log = fmu.log_text();
    assert!(
        log.contains("lost") && log.contains("regained"),
        "contact-loss messages: {log}"
    );
}

#[test]
fn communication_step_sizes_from_1e_9_to_10_s() {
    for h in [1e-9, 1e-7, 1e-5, 1e-3, 0.1, 1.0, 10.0] {
        let fmu = Fmu::new("h");
        smooth(&fmu);
        assert_eq!(fmu.set_real(vr("wheel.left.flat.depth"), 0.2e-3), fmi2OK);
        assert_eq!(fmu.init_at(0.0), fmi2OK);
        let n = if h >= 1.0 { 1 } else { 3 };
        run_checked(&fmu, n, h);
        let v = fmu.get_real(vr("vehicle.speed"));
        let d = fmu.get_real(vr("track.distance"));
        let expected = v * n as f64 * h;
        assert!(
            (d - expected).abs() <= 1e-12 * expected.max(1e-9),
            "h {h}: {d} vs {expected}"
        );
    }
    // Non-positive and non-finite steps are refused and the instance continues.
    let fmu = Fmu::new("bad h");
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    for h in [
        0.0,
        -1e-3,
        f64::NAN,
        f64::INFINITY,
        f64::MIN_POSITIVE / 1e10,
    ] {
        let s = fmu.step(0.0, h);
        if h > 0.0 && h.is_finite() {
            // A subnormal step is legal; it works or is refused, but never crashes.
            assert!(matches!(s, fmi2OK | fmi2Error | fmi2Discard), "{h}: {s:?}");
            if s == fmi2OK {
                continue;
            }
        } else {
            assert_eq!(s, fmi2Error, "h = {h}");
        }
    }
    let t = fmu.get_real(vr("track.distance")) / fmu.get_real(vr("vehicle.speed"));
    assert_eq!(fmu.step(t, 1e-3), fmi2OK, "{}", fmu.log_text());
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("wheelrail-extreme-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Sets `path` as the left profile, expects fmi2Error at fmi2ExitInitializationMode (and
/// fmi2OK before it) with a message containing every needle, then recovery by fmi2Reset.
fn bad_profile(path: &std::path::Path, needles: &[&str]) {
    let fmu = Fmu::new("profile");
    let p = path.to_str().unwrap();
    assert_eq!(
        fmu.set_string(vr("wheel.left.profile_file"), p),
        fmi2OK,
        "setting the name only stores it"
    );
    unsafe {
        assert_eq!(
            wheelrail_fmu::c_api::fmi2SetupExperiment(fmu.c, 0, 0.0, 0.0, 0, 0.0),
            fmi2OK
        );
        assert_eq!(
            wheelrail_fmu::c_api::fmi2EnterInitializationMode(fmu.c),
            fmi2OK
        );
        assert_eq!(
            wheelrail_fmu::c_api::fmi2ExitInitializationMode(fmu.c),
            fmi2Error
        );
    }
    let log = fmu.log_text();
    for needle in needles {
        assert!(log.contains(needle), "{needle:?} not in the log: {log}");
    }
    assert_eq!(fmu.reset(), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    run_checked(&fmu, 3, 1e-4);
}

#[test]
fn empty_profile_file_fails_at_initialization_naming_it() {
    let dir = TempDir::new("empty");
    let f = dir.0.join("empty.csv");
    std::fs::write(&f, "").unwrap();
    bad_profile(&f, &["empty.csv", "no header line"]);
    let f = dir.0.join("comments.csv");
    std::fs::write(&f, "# only a comment\n\n").unwrap();
    bad_profile(&f, &["comments.csv", "2 line(s)"]);
}

#[test]
fn binary_profile_file_fails_at_initialization_naming_it_and_the_line() {
    let dir = TempDir::new("binary");
    let f = dir.0.join("binary.csv");
    // Valid header and one row, then invalid UTF-8 on line 3.
    let mut bytes = b"angle_rad,deviation_m\n0.0,0.0\n".to_vec();
    bytes.extend((0u32..512).map(|i| (i * 151 % 256) as u8 | 0x80));
    std::fs::write(&f, &bytes).unwrap();
    bad_profile(&f, &["binary.csv", "line 3"]);
    // Pure noise including NUL bytes.
    let f = dir.0.join("noise.bin");
    let noise: Vec<u8> = (0u32..4096)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    std::fs::write(&f, &noise).unwrap();
    bad_profile(&f, &["noise.bin", "line"]);
}

#[test]
fn huge_sparse_profile_file_is_refused_before_reading() {
    let dir = TempDir::new("huge");
    let f = dir.0.join("huge.csv");
    let file = std::fs::File::create(&f).unwrap();
    // 16 GiB sparse: takes no disk; reading it would take minutes and all memory.
    file.set_len(16 << 30).unwrap();
    drop(file);
    let start = std::time::Instant::now();
    bad_profile(&f, &["huge.csv", "too large", "17179869184"]);
    assert!(
        start.elapsed().as_secs_f64() < 5.0,
        "took {:?}",
        start.elapsed()
    );
}

#[test]
fn nan_in_a_profile_file_fails_naming_file_and_line() {
    let dir = TempDir::new("nan");
    let f = dir.0.join("nan.csv");
    std::fs::write(
        &f,
        "angle_rad,deviation_m\n0.0,0.0\n0.1,1e-5\n0.2,NaN\n0.3,0.0\n",
    )
    .unwrap();
    bad_profile(&f, &["nan.csv", "line 4"]);
    let f = dir.0.join("inf.csv");
    std::fs::write(&f, "angle_rad,deviation_m\n0.0,0.0\ninf,1e-5\n").unwrap();
    bad_profile(&f, &["inf.csv", "line 3"]);
}

#[test]
fn missing_and_directory_profile_paths_fail_naming_them() {
    let dir = TempDir::new("dir");
    bad_profile(&dir.0, &[dir.0.to_str().unwrap()]);
    bad_profile(&dir.0.join("absent.csv"), &["absent.csv"]);
    // A character device without end: read up to the size limit, then refused.
    bad_profile(std::path::Path::new("/dev/zero"), &["/dev/zero"]);
}

fn last_successful_time(fmu: &Fmu) -> f64 {
    let mut t = f64::NAN;
    let s = unsafe {
        wheelrail_fmu::c_api::fmi2GetRealStatus(
            fmu.c,
            fmi2_export::types::fmi2LastSuccessfulTime,
            &mut t,
        )
    };
    assert_eq!(s, fmi2OK);
    t
}

#[test]
fn speed_change_to_an_unstable_rk4_speed_during_the_run_discards_before_any_work() {
    // RK4 at 1e-4 s: stable at 50 km/h and at 0.2 m/s (limit ~1.5e-4 s), unstable at
    // 0.1 m/s (limit ~7.7e-5 s): the limit falls as v.
    let fmu = Fmu::new("slowing down");
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), 1e-4), fmi2OK);
    // The unsaturated creep law (the seed's): the stability limit below is that of the
    // linear creep damping, which the default saturation bounds.
    assert_eq!(fmu.set_boolean(vr("contact.saturation"), false), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    run_checked(&fmu, 10, 1e-4);
    let mut saved: fmi2_export::types::fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { wheelrail_fmu::c_api::fmi2GetFMUstate(fmu.c, &mut saved) },
        fmi2OK
    );
    let d0 = fmu.get_real(vr("track.distance"));
    let z0 = fmu.get_real(vr("wheel.left.z"));
    // 0.2 m/s is stable (limit ~1.5e-4 s >= 1e-4 s): runs (with a warning: above half
    // the limit).
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.2), fmi2OK);
    assert_eq!(fmu.step(1e-3, 1e-4), fmi2OK, "{}", fmu.log_text());
    // 0.1 m/s is not: the setter accepts the legal value, the next doStep refuses.
    assert_eq!(fmu.set_real(vr("vehicle.speed"), 0.1), fmi2OK);
    let before = fmu.log().len();
    assert_eq!(fmu.step(1.1e-3, 1e-4), fmi2Discard);
    let message = fmu.log()[before..]
        .iter()
        .map(|e| e.2.clone())
        .collect::<String>();
    for needle in [
        "step refused at t = 0.0011 s",
        "no integration done",
        "vehicle.speed = 0.1 m/s",
        "solver.rk4_step <=",
    ] {
        assert!(message.contains(needle), "{needle:?} not in: {message}");
    }
    assert_eq!(last_successful_time(&fmu), 1.1e-3);
    let d = fmu.get_real(vr("track.distance"));
    assert!((d - (d0 + 0.2 * 1e-4)).abs() < 1e-15, "{d} vs {d0}");
    assert!(fmu.get_real(vr("wheel.left.z")).is_finite());
    // Back to the saved state (at 50 km/h): the run goes on.
    assert_eq!(
        unsafe { wheelrail_fmu::c_api::fmi2SetFMUstate(fmu.c, saved) },
        fmi2OK
    );
    assert_eq!(fmu.get_real(vr("wheel.left.z")), z0);
    assert_eq!(fmu.step(1e-3, 1e-4), fmi2OK, "{}", fmu.log_text());
    assert_eq!(
        unsafe { wheelrail_fmu::c_api::fmi2FreeFMUstate(fmu.c, &mut saved) },
        fmi2OK
    );
    assert_eq!(fmu.reset(), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    run_checked(&fmu, 5, 1e-4);
}

#[test]
fn rk4_step_needing_more_than_max_steps_is_refused_at_once() {
    // 100 s at 1e-5 s = 10^7 RK4 steps > the default cap 10^6 (~10 s of CPU): refused
    // before any work, in well under a second.
    let fmu = Fmu::new("huge step");
    smooth(&fmu);
    // Equal steps of 1e-5 s (the default is automatic, 1.25e-4 s here).
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), 1e-5), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    let z0 = fmu.get_real(vr("wheel.left.z"));
    let start = std::time::Instant::now();
    assert_eq!(fmu.step(0.0, 100.0), fmi2Discard);
    let elapsed = start.elapsed().as_secs_f64();
    assert!(elapsed < 0.5, "{elapsed} s");
    let log = fmu.log_text();
    for needle in [
        "needs 10000000 RK4 steps",
        "solver.max_steps = 1000000",
        "stays at t = 0 s",
        "<= 10 s",
    ] {
        assert!(log.contains(needle), "{needle:?} not in: {log}");
    }
    assert_eq!(last_successful_time(&fmu), 0.0);
    assert_eq!(fmu.get_real(vr("wheel.left.z")), z0);
    assert_eq!(fmu.get_real(vr("track.distance")), 0.0);
    assert_eq!(fmu.reset(), fmi2OK);
    // The cap is a parameter: 1000 steps allow a 10 ms step (exactly 1000) but not 10.01 ms.
    smooth(&fmu);
    assert_eq!(fmu.set_real(vr("solver.rk4_step"), 1e-5), fmi2OK);
    assert_eq!(set_int(&fmu, vr("solver.max_steps"), 1000), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    assert_eq!(fmu.step(0.0, 0.01), fmi2OK, "{}", fmu.log_text());
    assert_eq!(fmu.step(0.01, 0.010_01), fmi2Discard);
    assert_eq!(last_successful_time(&fmu), 0.01);
    assert!(
        fmu.log_text().contains("needs 1001 RK4 steps"),
        "{}",
        fmu.log_text()
    );
    assert_eq!(
        set_int(&fmu, vr("solver.max_steps"), 0),
        fmi2Error,
        "below the range"
    );
}

#[test]
fn dopri5_at_tolerance_1e_12_over_10_s_stops_at_max_steps_and_stays_usable() {
    let fmu = Fmu::new("tight dopri5");
    smooth(&fmu);
    assert_eq!(set_int(&fmu, vr("solver.method"), 2), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.relative_tolerance"), 1e-12), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.absolute_tolerance"), 1e-16), fmi2OK);
    assert_eq!(set_int(&fmu, vr("solver.max_steps"), 100_000), fmi2OK);
    assert_eq!(fmu.set_real(vr("wheel.left.flat.depth"), 0.2e-3), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK, "{}", fmu.log_text());
    let start = std::time::Instant::now();
    assert_eq!(fmu.step(0.0, 10.0), fmi2Discard);
    let elapsed = start.elapsed().as_secs_f64();
    let reached = last_successful_time(&fmu);
    eprintln!("DOPRI5 rtol 1e-12: 10^5 attempts reached t = {reached} s in {elapsed:.2} s");
    assert!(reached > 0.0 && reached < 10.0, "{reached}");
    let log = fmu.log_text();
    for needle in [
        "stopped at t = ",
        "solver.max_steps = 100000 DOPRI5 step attempts",
        "last accepted one",
        "raise solver.max_steps",
    ] {
        assert!(log.contains(needle), "{needle:?} not in: {log}");
    }
    assert!(
        log.contains(&format!("stopped at t = {reached} s")),
        "{log}"
    );
    // getReal gives the last good state, at the reached time.
    let v = fmu
        .get_reals(&[
            vr("contact.left.N"),
            vr("contact.right.N"),
            vr("wheel.left.z"),
            vr("track.distance"),
        ])
        .unwrap();
    assert!(
        v.iter().all(|x| x.is_finite()) && v[0] > 0.0 && v[1] > 0.0,
        "{v:?}"
    );
    let speed = fmu.get_real(vr("vehicle.speed"));
    assert!(
        (v[3] - speed * reached).abs() <= 1e-12 * v[3],
        "{} vs {}",
        v[3],
        speed * reached
    );
    // fmi2Reset gives a working instance (the parameters back at their defaults).
    assert_eq!(fmu.reset(), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    run_checked(&fmu, 5, 1e-4);
    // The default cap, 10^6: with the largest step held at 1e-6 s every attempt is
    // accepted, so a 10 s step stops after exactly 10^6 steps, at t = 1 s (to rounding).
    assert_eq!(fmu.reset(), fmi2OK);
    smooth(&fmu);
    assert_eq!(set_int(&fmu, vr("solver.method"), 2), fmi2OK);
    assert_eq!(fmu.set_real(vr("solver.max_step"), 1e-6), fmi2OK);
    assert_eq!(fmu.init_at(0.0), fmi2OK);
    let start = std::time::Instant::now();
    assert_eq!(fmu.step(0.0, 10.0), fmi2Discard);
    let elapsed = start.elapsed().as_secs_f64();
    let reached = last_successful_time(&fmu);
    eprintln!("DOPRI5 h_max 1e-6 s: default cap reached t = {reached} s in {elapsed:.2} s");
    assert!((reached - 1.0).abs() < 1e-6, "{reached}");
    assert!(fmu
        .log_text()
        .contains("solver.max_steps = 1000000 DOPRI5 step attempts"));
    assert!(fmu.get_real(vr("wheel.left.z")).is_finite());
}
