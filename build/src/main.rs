//! `cargo fmu`: builds WheelRail's cdylib and packages `target/fmu/WheelRail.fmu`; with
//! `--vehicle` or `--example NAME` another FMU of the workspace.
//!
//! ```text
//! cargo fmu                       build (release) and package the FMU
//! cargo fmu --no-build            package the already-built libwheelrail_cdylib.so
//! cargo fmu --zig | --no-zig      require cargo-zigbuild (glibc 2.17 baseline) / host build
//! cargo fmu --out PATH            write the FMU to PATH instead of target/fmu/<id>.fmu
//! cargo fmu --write-description   write modelDescription/modelDescription.xml
//! cargo fmu --check-description   exit 1 if modelDescription/modelDescription.xml is stale
//! cargo fmu run [OPTIONS]         package the FMU, run the default curve passage, write results/
//! cargo fmu sensitivity           peak normal force vs speed and vs flat depth, into results/
//! cargo fmu run --seed            the same with the seed's parameter set, into results/seed/
//! cargo fmu sensitivity --seed    likewise (the set: resources/parameter_sets/seed.ssv)
//! cargo fmu --vehicle [--no-build] [--out PATH]   package target/fmu/Vehicle.fmu (others.rs)
//!                                 (every packaging run also writes the FMI 3.0 FMU of the
//!                                 same binary, target/fmu/fmi3/<id>.fmu; docs/fmi3.md)
//! cargo fmu --example bouncing_ball [--no-build] [--out PATH]
//!                                 package fmi2-export's example, target/fmu/BouncingBall.fmu
//! ```
//! WheelRail.fmu (and BouncingBall.fmu) offer Model Exchange and Co-Simulation; the
//! committed `modelDescription/` is WheelRail's description with both.
//! Options of `run`: `--no-build`, `--stop SECONDS`, `--step SECONDS`, `--set NAME=VALUE`
//! (any parameter of the variable table, repeatable), `--results DIR` (default `results/`),
//! `--seed` (apply the seed's parameter set first, the one the FMU ships as
//! `resources/parameter_sets/seed.ssv`; default results directory `results/seed/`).
//! `--write-description` also writes the committed copy `docs/parameter_sets/seed.ssv`.
//! The shared library is built with cargo-zigbuild for `x86_64-unknown-linux-gnu.2.17`
//! (glibc 2.17 baseline); on first use the pinned ziglang and cargo-zigbuild are installed
//! into `.venv` (`toolchain.rs`). Only when PyPI cannot be reached is the host toolchain
//! used, and the summary ends with a NOT PORTABLE banner and `target/fmu/<id>.NOT-PORTABLE.txt`
//! is written. `WHEELRAIL_ZIG=1` / `--zig` fails instead of falling back, `WHEELRAIL_ZIG=0` /
//! `--no-zig` always builds with the host toolchain. The library is stripped.
//! (`cargo fmu` is an alias in `.cargo/config.toml` for
//! `cargo run --release -q -p fmu-packager --`.)

mod others;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use fmi2_export::description::try_model_description_xml_with;
use fmi2_export::model_exchange::ModelExchangeInfo;

mod sensitivity;

use fmu_packager::run;
use fmu_packager::ssv;
use fmu_packager::toolchain::{self, ZigChoice};
use fmu_packager::{
    cargo_workspace, description_is_current, fmi3_fmu_path, package_fmu3_with, package_fmu_with,
    platform_dir, wheelrail_generated_resources, wheelrail_spec, write_description, PackError,
    PackageSpec,
};

const USAGE: &str = "usage: cargo fmu [--no-build] [--zig|--no-zig] [--out PATH] | --write-description | \
     --check-description\n       cargo fmu --vehicle | --example bouncing_ball [--no-build] [--zig|--no-zig] [--out PATH]\n       cargo fmu run [--no-build] [--zig|--no-zig] [--stop S] [--step S] [--set NAME=VALUE]... \
     [--seed] [--results DIR]\n       cargo fmu sensitivity [--seed] [--results DIR]";

/// The committed copy of the model description, relative to the workspace root.
const DESCRIPTION_PATH: &str = "modelDescription/modelDescription.xml";

enum Action {
    Package {
        build: bool,
        zig: ZigChoice,
        out: Option<PathBuf>,
    },
    Run {
        build: bool,
        zig: ZigChoice,
        scenario: run::Scenario,
        seed: bool,
        results: Option<PathBuf>,
    },
    Sensitivity {
        seed: bool,
        results: Option<PathBuf>,
    },
    WriteDescription,
    CheckDescription,
}

fn parse_args() -> Result<Action, String> {
    let mut args = std::env::args().skip(1).peekable();
    // Installed as `cargo-fmu`, cargo passes the subcommand name first.
    if args.peek().map(String::as_str) == Some("fmu") {
        args.next();
    }
    let mut build = true;
    let mut zig = ZigChoice::from_env().map_err(|e| e.to_string())?;
    let mut out = None;
    let mut action = None;
    let subcommand = match args.peek().map(String::as_str) {
        Some(name @ ("run" | "sensitivity")) => {
            let name = name.to_owned();
            args.next();
            Some(name)
        }
        _ => None,
    };
    if let Some(name) = subcommand {
        let mut scenario = run::Scenario::default();
        let mut results = None;
        let mut seed = false;
        let number = |flag: &str, value: Option<String>| -> Result<f64, String> {
            let value = value.ok_or(format!("{flag} needs a value"))?;
            value
                .parse()
                .map_err(|_| format!("{flag}: {value:?} is not a number"))
        };
        while let Some(arg) = args.next() {
            match arg.as_str() {
                "--no-build" if name == "run" => build = false,
                "--zig" if name == "run" => zig = ZigChoice::Require,
                "--no-zig" if name == "run" => zig = ZigChoice::Never,
                "--stop" if name == "run" => scenario.stop_time = number("--stop", args.next())?,
                "--step" if name == "run" => scenario.step_size = number("--step", args.next())?,
                "--set" if name == "run" => {
                    let text = args.next().ok_or("--set needs NAME=VALUE")?;
                    scenario
                        .settings
                        .push(run::parse_assignment(&text).map_err(|e| e.to_string())?);
                }
                "--seed" => seed = true,
                "--results" => {
                    results = Some(PathBuf::from(args.next().ok_or("--results needs a path")?))
                }
                "-h" | "--help" => return Err(USAGE.to_owned()),
                other => return Err(format!("unknown argument {other:?} of {name}\n{USAGE}")),
            }
        }
        if seed {
            // The seed's set first, so that a `--set` changes a value of it.
            let mut settings = ssv::seed_assignments();
            settings.append(&mut scenario.settings);
            scenario.settings = settings;
        }
        return Ok(if name == "run" {
            Action::Run {
                build,
                zig,
                scenario,
                seed,
                results,
            }
        } else {
            Action::Sensitivity { seed, results }
        });
    }
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--no-build" => build = false,
            "--zig" => zig = ZigChoice::Require,
            "--no-zig" => zig = ZigChoice::Never,
            "--out" => out = Some(PathBuf::from(args.next().ok_or("--out needs a path")?)),
            "--write-description" => action = Some(Action::WriteDescription),
            "--check-description" => action = Some(Action::CheckDescription),
            "-h" | "--help" => return Err(USAGE.to_owned()),
            other => return Err(format!("unknown argument {other:?}\n{USAGE}")),
        }
    }
    Ok(action.unwrap_or(Action::Package { build, zig, out }))
}

/// WheelRail's Model Exchange declaration (its description offers both interfaces).
const MODEL_EXCHANGE: Option<&ModelExchangeInfo> = Some(&wheelrail_fmu::variables::MODEL_EXCHANGE);

fn run(action: Action) -> Result<ExitCode, PackError> {
    let info = wheelrail_fmu::variables::model_info();
    let workspace = cargo_workspace(Path::new(env!("CARGO_MANIFEST_DIR")))?;
    let description = workspace.root.join(DESCRIPTION_PATH);
    match action {
        Action::WriteDescription => {
            write_description(info, MODEL_EXCHANGE, &description)?;
            println!("wrote {}", description.display());
            let copy = workspace.root.join(ssv::SEED_SSV_COPY);
            write_file(&copy, ssv::seed_ssv().as_bytes())?;
            println!("wrote {}", copy.display());
            Ok(ExitCode::SUCCESS)
        }
        Action::CheckDescription => {
            if description_is_current(info, MODEL_EXCHANGE, &description)? {
                println!("{} is current", description.display());
                Ok(ExitCode::SUCCESS)
            } else {
                eprintln!(
                    "{} is stale or missing: run `cargo fmu --write-description` and commit it",
                    description.display()
                );
                Ok(ExitCode::FAILURE)
            }
        }
        Action::Package { build, zig, out } => {
            let (_, warning) = package(&workspace, info, &description, build, zig, out)?;
            if let Some(warning) = warning {
                eprint!("{}", toolchain::banner(&warning));
            }
            Ok(ExitCode::SUCCESS)
        }
        Action::Run {
            build,
            zig,
            scenario,
            seed,
            results,
        } => {
            let (_, warning) = package(&workspace, info, &description, build, zig, None)?;
            let out_dir = results.unwrap_or_else(|| default_results(&workspace, seed));
            let resources = workspace.root.join("resources");
            let mut progress = run::percent_on_stderr("simulating");
            let trace = run::simulate(&resources, &scenario, &mut progress).map_err(fail)?;
            let mut summary = run::Summary::new(&trace).map_err(fail)?;
            summary.packaging_warning = warning;
            if seed {
                summary.formulation =
                    Some(format!("the seed's formulation ({})", ssv::SEED_SSV_ENTRY));
            }
            let mut written = run::write_results(&trace, &summary, &out_dir).map_err(fail)?;
            if seed {
                // The set applied, next to its results.
                let path = out_dir.join("seed.ssv");
                write_file(&path, ssv::seed_ssv().as_bytes())?;
                written.push(path);
            }
            for path in written {
                println!("wrote {}", path.display());
            }
            // Last, so that a NOT PORTABLE banner at its end is the last thing shown.
            print!("{summary}");
            Ok(ExitCode::SUCCESS)
        }
        Action::Sensitivity { seed, results } => {
            let out_dir = results.unwrap_or_else(|| default_results(&workspace, seed));
            let resources = workspace.root.join("resources");
            let base = if seed {
                ssv::seed_assignments()
            } else {
                Vec::new()
            };
            for path in sensitivity::run_all(&resources, &out_dir, &base).map_err(fail)? {
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `results/`, or `results/seed/` for a run with the seed's parameter set.
fn default_results(workspace: &fmu_packager::Workspace, seed: bool) -> PathBuf {
    let results = workspace.root.join("results");
    if seed {
        results.join("seed")
    } else {
        results
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), PackError> {
    let io = |what| {
        move |source| PackError::Io {
            what,
            path: path.to_owned(),
            source,
        }
    };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io("creating the directory of"))?;
    }
    std::fs::write(path, bytes).map_err(io("writing"))
}

fn fail(error: run::RunError) -> PackError {
    PackError::Cargo(error.to_string())
}

/// `cargo fmu` proper: (build and) package `target/fmu/<id>.fmu`; returns its path and,
/// for a host-toolchain build, the not-portable warning (also written next to the FMU as
/// `<id>.NOT-PORTABLE.txt`, removed again by a portable build).
fn package(
    workspace: &fmu_packager::Workspace,
    info: &'static fmi2_export::slave::ModelInfo,
    description: &Path,
    build: bool,
    zig: ZigChoice,
    out: Option<PathBuf>,
) -> Result<(PathBuf, Option<String>), PackError> {
    platform_dir()?;
    // Refuse an invalid table before spending a release build on it.
    try_model_description_xml_with(info, MODEL_EXCHANGE)?;
    let (cdylib, warning) = if build {
        let selection = toolchain::select(zig, &workspace.root)?;
        eprintln!(
            "building libwheelrail_cdylib.so (crates/wheelrail-fmu/cdylib) with {}",
            selection.toolchain.describe()
        );
        let cdylib = toolchain::build_cdylib(
            &selection.toolchain,
            &workspace.root,
            &workspace.target_dir,
            "wheelrail-fmu-cdylib",
            "wheelrail_cdylib",
        )?;
        (cdylib, selection.warning)
    } else {
        toolchain::prebuilt_library(zig, &workspace.target_dir, "wheelrail_cdylib")
    };
    let out = out.unwrap_or_else(|| {
        workspace
            .target_dir
            .join("fmu")
            .join(format!("{}.fmu", info.model_identifier))
    });
    let spec = wheelrail_spec(&workspace.root, cdylib, out);
    let path = package_fmu_with(&spec, wheelrail_generated_resources())?;
    toolchain::mark_portability(&path, warning.as_deref())?;
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    println!("{} ({size} bytes)", path.display());
    // The FMI 3.0 FMU from the same binary (docs/fmi3.md).
    let spec3 = PackageSpec {
        out: fmi3_fmu_path(&workspace.target_dir, info),
        ..spec
    };
    let path3 = package_fmu3_with(&spec3, wheelrail_generated_resources())?;
    toolchain::mark_portability(&path3, warning.as_deref())?;
    let size = std::fs::metadata(&path3).map(|m| m.len()).unwrap_or(0);
    println!("{} ({size} bytes)", path3.display());
    if !description_is_current(info, MODEL_EXCHANGE, description)? {
        eprintln!(
            "warning: {} is stale: run `cargo fmu --write-description`",
            description.display()
        );
    }
    Ok((path, warning))
}

fn main() -> ExitCode {
    if std::env::args().any(|a| a == "--vehicle" || a == "--example") {
        return others::main();
    }
    let action = match parse_args() {
        Ok(action) => action,
        Err(message) => {
            eprintln!("{message}");
            return ExitCode::from(2);
        }
    };
    match run(action) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("cargo fmu: {error}");
            ExitCode::FAILURE
        }
    }
}
