//! The seed's parameter set: the packager puts the generated `seed.ssv` into WheelRail.fmu,
//! the committed copy docs point to is current, and `cargo fmu run --seed`'s settings
//! change the run the way the seed's formulation does.

use std::path::PathBuf;

use fmu_packager::run::{parse_assignment, simulate, Scenario, Trace};
use fmu_packager::ssv::{seed_assignments, seed_ssv, SEED_SSV_COPY, SEED_SSV_ENTRY};
use fmu_packager::{collect_entries_with, wheelrail_generated_resources, wheelrail_spec};

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

#[test]
fn the_committed_copy_of_seed_ssv_is_current() {
    let path = root().join(SEED_SSV_COPY);
    let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `cargo fmu --write-description`",
            path.display()
        )
    });
    assert!(
        committed == seed_ssv(),
        "{} is stale: run `cargo fmu --write-description` and commit it",
        path.display()
    );
}

#[test]
fn wheelrail_fmu_carries_the_generated_seed_set() {
    let dir = std::env::temp_dir().join(format!("wheelrail-seed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let library = dir.join("libfake.so");
    std::fs::write(&library, b"not a library").unwrap();
    let mut spec = wheelrail_spec(&root(), library, dir.join("WheelRail.fmu"));
    spec.strip = false;
    let entries = collect_entries_with(&spec, wheelrail_generated_resources()).unwrap();
    let ssv: Vec<_> = entries
        .iter()
        .filter(|e| e.name == SEED_SSV_ENTRY)
        .collect();
    assert_eq!(ssv.len(), 1);
    assert_eq!(ssv[0].data, seed_ssv().into_bytes());
    // The profiles are still there, and nothing else of resources/ came with it.
    assert!(entries
        .iter()
        .any(|e| e.name == "resources/profiles/synthetic_left.csv"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn run(
    settings: Vec<(
        &'static fmi2_export::slave::ScalarVariable,
        fmu_packager::run::Value,
    )>,
) -> Trace {
    let scenario = Scenario {
        // Over the left wheel's flat (centred at 90 degrees: 0.049 s at 50 km/h).
        stop_time: 0.06,
        step_size: 1e-4,
        settings,
    };
    let resources = root().join("resources");
    simulate(&resources, &scenario, &mut |_| {}).unwrap()
}

#[test]
fn the_seed_settings_run_as_the_same_values_given_by_name() {
    let names = [
        "contact.irregularity_input",
        "contact.roll_rate_creepage",
        "contact.saturation",
    ];
    let assignments = seed_assignments();
    for name in names {
        assert!(
            assignments.iter().any(|(v, _)| v.name == name),
            "{name} missing from the seed set"
        );
    }
    let seed = run(assignments);
    // The seed's contact formulation and its solver (equal RK4 steps of 1e-5 s).
    let by_name = run([
        "contact.irregularity_input=0",
        "contact.roll_rate_creepage=true",
        "contact.saturation=false",
        "solver.rk4_step=1e-5",
        "solver.locate_events=false",
    ]
    .iter()
    .map(|s| parse_assignment(s).unwrap())
    .collect());
    let default = run(Vec::new());
    for name in ["contact.left.N", "contact.left.Fx", "wheel.left.z"] {
        assert_eq!(
            seed.require(name).unwrap(),
            by_name.require(name).unwrap(),
            "{name}"
        );
    }
    // The seed formulation changes the flat's impact: a different peak normal force.
    let peak = |t: &Trace| {
        t.require("contact.left.N")
            .unwrap()
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (seed_peak, default_peak) = (peak(&seed), peak(&default));
    assert!(
        (seed_peak - default_peak).abs() > 1e3,
        "seed peak {seed_peak} N, default peak {default_peak} N"
    );
}
