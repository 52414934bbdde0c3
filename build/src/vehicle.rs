//! `cargo fmu --vehicle`: builds the `vehicle` crate's cdylib (with its FMI exports) and
//! packages `target/fmu/Vehicle.fmu` with the same packager as WheelRail.fmu.

use std::path::{Path, PathBuf};

use fmu_packager::toolchain::{self, ZigChoice};
use fmu_packager::{package_fmu, PackError, PackageSpec};

/// Builds `libvehicle.so` in release (alone, so that wheelrail is built without its own
/// `fmi2*` exports) and packages it; returns the FMU's path.
pub fn package_vehicle(
    root: &Path,
    target_dir: &Path,
    build: bool,
    zig: ZigChoice,
    out: Option<PathBuf>,
) -> Result<PathBuf, PackError> {
    let info = vehicle::model_info();
    wheelrail::description::try_model_description_xml(info)?;
    let chain = toolchain::select(zig, root)?;
    let cdylib = if build {
        eprintln!("building libvehicle.so with {}", chain.describe());
        toolchain::build_cdylib(
            &chain,
            root,
            target_dir,
            "vehicle",
            "vehicle",
            &["export-fmi2"],
        )?
    } else {
        toolchain::prebuilt_library(zig, &chain, target_dir, "vehicle")
    };
    let spec = PackageSpec {
        info,
        cdylib,
        resources: None,
        out: out.unwrap_or_else(|| target_dir.join("fmu").join("Vehicle.fmu")),
        extra_documentation: Vec::new(),
    };
    package_fmu(&spec)
}

/// `cargo fmu --vehicle [--no-build] [--zig|--no-zig] [--out PATH]`.
pub fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "fmu").collect();
    let build = !args.iter().any(|a| a == "--no-build");
    let zig = match ZigChoice::from_env() {
        Ok(_) if args.iter().any(|a| a == "--zig") => ZigChoice::Require,
        Ok(_) if args.iter().any(|a| a == "--no-zig") => ZigChoice::Never,
        Ok(choice) => choice,
        Err(error) => {
            eprintln!("cargo fmu --vehicle: {error}");
            return std::process::ExitCode::from(2);
        }
    };
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|k| args.get(k + 1))
        .map(PathBuf::from);
    let result = fmu_packager::cargo_workspace(Path::new(env!("CARGO_MANIFEST_DIR")))
        .and_then(|ws| package_vehicle(&ws.root, &ws.target_dir, build, zig, out));
    match result {
        Ok(path) => {
            println!("{}", path.display());
            std::process::ExitCode::SUCCESS
        }
        Err(error) => {
            eprintln!("cargo fmu --vehicle: {error}");
            std::process::ExitCode::FAILURE
        }
    }
}
