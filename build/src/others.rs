//! `cargo fmu --vehicle` and `cargo fmu --example NAME`: build another FMU's cdylib and
//! package it with the same packager as WheelRail.fmu: Vehicle.fmu
//! (`crates/vehicle-fmu/cdylib`, Model Exchange and Co-Simulation) and the examples of `fmi2-export`
//! (`--example bouncing_ball`: `crates/fmi2-export/examples/bouncing_ball`,
//! `target/fmu/BouncingBall.fmu` with Model Exchange and Co-Simulation).

use std::path::{Path, PathBuf};

use fmi2_export::model_exchange::{ModelExchange, ModelExchangeInfo};
use fmi2_export::slave::{CoSimSlave, ModelInfo};
use fmu_packager::toolchain::{self, ZigChoice};
use fmu_packager::{every_resource, package_fmu, PackError, PackageSpec};

/// An FMU other than WheelRail that `cargo fmu` packages.
pub struct Packaged {
    /// The cargo package built as the cdylib.
    pub package: &'static str,
    /// Its library name (`lib<name>.so`).
    pub library: &'static str,
    /// Where it lives, for the progress message.
    pub directory: &'static str,
    pub info: &'static ModelInfo,
    pub model_exchange: Option<&'static ModelExchangeInfo>,
}

/// Vehicle.fmu.
pub fn vehicle() -> Packaged {
    Packaged {
        package: "vehicle-fmu-cdylib",
        library: "vehicle_cdylib",
        directory: "crates/vehicle-fmu/cdylib",
        info: vehicle_fmu::model_info(),
        model_exchange: Some(&vehicle_fmu::MODEL_EXCHANGE),
    }
}

/// The examples of `cargo fmu --example NAME`.
pub const EXAMPLES: [&str; 1] = ["bouncing_ball"];

/// The example `name` of [`EXAMPLES`].
pub fn example(name: &str) -> Option<Packaged> {
    match name {
        "bouncing_ball" => Some(Packaged {
            package: "bouncing-ball",
            library: "bouncing_ball",
            directory: "crates/fmi2-export/examples/bouncing_ball",
            info: <bouncing_ball::Ball as CoSimSlave>::model_info(),
            model_exchange: Some(bouncing_ball::Ball::model_exchange_info()),
        }),
        _ => None,
    }
}

/// Builds `what`'s cdylib in release (unless `build` is false: the one already built) and
/// packages it as `target/fmu/<modelIdentifier>.fmu` (or `out`); returns the FMU's path.
pub fn package_other(
    what: &Packaged,
    root: &Path,
    target_dir: &Path,
    build: bool,
    zig: ZigChoice,
    out: Option<PathBuf>,
) -> Result<PathBuf, PackError> {
    fmi2_export::description::try_model_description_xml_with(what.info, what.model_exchange)?;
    let (cdylib, warning) = if build {
        let selection = toolchain::select(zig, root)?;
        eprintln!(
            "building lib{}.so ({}) with {}",
            what.library,
            what.directory,
            selection.toolchain.describe()
        );
        let cdylib = toolchain::build_cdylib(
            &selection.toolchain,
            root,
            target_dir,
            what.package,
            what.library,
        )?;
        (cdylib, selection.warning)
    } else {
        toolchain::prebuilt_library(zig, target_dir, what.library)
    };
    let spec = PackageSpec {
        info: what.info,
        model_exchange: what.model_exchange,
        cdylib,
        strip: true,
        resources: None,
        resource_filter: every_resource,
        out: out.unwrap_or_else(|| {
            target_dir
                .join("fmu")
                .join(format!("{}.fmu", what.info.model_identifier))
        }),
        extra_documentation: Vec::new(),
    };
    let path = package_fmu(&spec)?;
    toolchain::mark_portability(&path, warning.as_deref())?;
    // The FMI 3.0 FMU of the same binary (docs/fmi3.md).
    let spec3 = PackageSpec {
        out: fmu_packager::fmi3_fmu_path(target_dir, what.info),
        ..spec
    };
    let path3 = fmu_packager::package_fmu3_with(&spec3, Vec::new())?;
    toolchain::mark_portability(&path3, warning.as_deref())?;
    println!("{}", path3.display());
    if let Some(warning) = warning {
        eprint!("{}", toolchain::banner(&warning));
    }
    Ok(path)
}

/// `cargo fmu --vehicle | --example NAME [--no-build] [--zig|--no-zig] [--out PATH]`.
pub fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "fmu").collect();
    let value_of = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|k| args.get(k + 1))
    };
    let what = if args.iter().any(|a| a == "--vehicle") {
        vehicle()
    } else {
        let name = value_of("--example").map_or("", String::as_str);
        match example(name) {
            Some(what) => what,
            None => {
                eprintln!(
                    "cargo fmu --example: unknown example {name:?}; the examples are {}",
                    EXAMPLES.join(", ")
                );
                return std::process::ExitCode::from(2);
            }
        }
    };
    let build = !args.iter().any(|a| a == "--no-build");
    let zig = match ZigChoice::from_env() {
        Ok(_) if args.iter().any(|a| a == "--zig") => ZigChoice::Require,
        Ok(_) if args.iter().any(|a| a == "--no-zig") => ZigChoice::Never,
        Ok(choice) => choice,
        Err(error) => {
            eprintln!("cargo fmu: {error}");
            return std::process::ExitCode::from(2);
        }
    };
    let out = value_of("--out").map(PathBuf::from);
    let result = fmu_packager::cargo_workspace(Path::new(env!("CARGO_MANIFEST_DIR")))
        .and_then(|ws| package_other(&what, &ws.root, &ws.target_dir, build, zig, out));
    match result {
        Ok(path) => {
            println!("{}", path.display());
            std::process::ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("cargo fmu: {}: {error}", what.info.model_identifier);
            std::process::ExitCode::FAILURE
        }
    }
}
