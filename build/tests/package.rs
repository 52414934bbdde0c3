//! The packager on a fixture model: reproducible bytes, exact entry list, untouched binary;
//! WheelRail.fmu's exact entry list (only what the FMU reads); stripping a real ELF library.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use fmi2_export::description::{documentation_html, model_description_xml};
use fmi2_export::slave::*;
use fmu_packager::{
    cargo_workspace, collect_entries, description_is_current, every_resource, package_fmu,
    package_fmu_with, wheelrail_generated_resources, wheelrail_resource, wheelrail_spec,
    write_description, PackError, PackageSpec, FILE_MODE, LIBRARY_MODE,
};

static VARIABLES: &[ScalarVariable] = &[
    ScalarVariable {
        name: "p.k",
        value_reference: 1,
        description: "Stiffness",
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: None,
        kind: VariableKind::Real {
            unit: Some("N/m"),
            start: Some(2.5e7),
            min: Some(0.0),
            max: None,
            derivative_of: None,
        },
        depends_on_inputs: &[],
        source: "test",
    },
    ScalarVariable {
        name: "y",
        value_reference: 2,
        description: "Output",
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: None,
        kind: VariableKind::Real {
            unit: None,
            start: None,
            min: None,
            max: None,
            derivative_of: None,
        },
        depends_on_inputs: &[],
        source: "",
    },
];

static INFO: ModelInfo = ModelInfo {
    author: "tests",
    version: "0.0.1",
    generation_tool: "build/tests/package.rs",
    variables: VARIABLES,
    units: &[UnitDefinition::si("N/m", 1, 0, -2, 0)],
    ..ModelInfo::new("Packaged", "Packager fixture")
};

/// A fresh scratch directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fmu-packager-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// 200 kB of xorshift noise standing in for the shared library (incompressible, so a
/// truncation or a re-encoding would show).
fn fake_library(dir: &Path) -> (PathBuf, Vec<u8>) {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let bytes: Vec<u8> = (0..200_000)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect();
    let path = dir.join("libfake.so");
    fs::write(&path, &bytes).unwrap();
    (path, bytes)
}

fn resources(dir: &Path) -> PathBuf {
    let root = dir.join("resources");
    fs::create_dir_all(root.join("profiles/sub")).unwrap();
    fs::write(root.join("zeta.txt"), "last").unwrap();
    fs::write(root.join("profiles/S1002.csv"), "y,z\n0,0\n").unwrap();
    fs::write(root.join("profiles/sub/b.dat"), [0u8, 1, 2]).unwrap();
    fs::write(root.join("alpha.json"), "{}").unwrap();
    root
}

fn spec(dir: &Path, out: &str) -> PackageSpec {
    let (cdylib, _) = fake_library(dir);
    let extra = dir.join("NOTICE.txt");
    fs::write(&extra, "notice").unwrap();
    PackageSpec {
        info: &INFO,
        model_exchange: None,
        cdylib,
        strip: false,
        resources: Some(resources(dir)),
        resource_filter: every_resource,
        out: dir.join(out),
        extra_documentation: vec![extra],
    }
}

#[test]
fn packaging_twice_gives_identical_bytes() {
    let dir = scratch("twice");
    let first = package_fmu(&spec(&dir, "a/Packaged.fmu")).unwrap();
    // Different mtimes on the inputs must not matter.
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let second = package_fmu(&spec(&dir, "b/Packaged.fmu")).unwrap();
    let (a, b) = (fs::read(&first).unwrap(), fs::read(&second).unwrap());
    assert!(a.len() > 200_000, "archive of {} bytes", a.len());
    assert!(
        a == b,
        "two builds differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
    assert!(!dir.join("a/Packaged.fmu.partial").exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn archive_holds_exactly_the_expected_entries() {
    let dir = scratch("entries");
    let spec = spec(&dir, "Packaged.fmu");
    let path = package_fmu(&spec).unwrap();
    let mut archive = zip::ZipArchive::new(fs::File::open(path).unwrap()).unwrap();
    let names: Vec<String> = (0..archive.len())
        .map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "binaries/linux64/Packaged.so",
            "documentation/NOTICE.txt",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/alpha.json",
            "resources/profiles/S1002.csv",
            "resources/profiles/sub/b.dat",
            "resources/zeta.txt",
        ]
    );
    for i in 0..archive.len() {
        let file = archive.by_index(i).unwrap();
        let name = file.name().unwrap().into_owned();
        let expected_mode = if name.ends_with(".so") {
            LIBRARY_MODE
        } else {
            FILE_MODE
        };
        assert_eq!(
            file.unix_mode().map(|m| m & 0o777),
            Some(expected_mode),
            "{name}"
        );
        assert_eq!(
            file.compression(),
            zip::CompressionMethod::Deflated,
            "{name}"
        );
        let time = file.last_modified().unwrap();
        assert_eq!(
            (
                time.year(),
                time.month(),
                time.day(),
                time.hour(),
                time.minute(),
                time.second()
            ),
            (1980, 1, 1, 0, 0, 0),
            "{name}"
        );
    }
    let mut read = |name: &str| {
        let mut data = Vec::new();
        archive
            .by_name(name)
            .unwrap()
            .read_to_end(&mut data)
            .unwrap();
        data
    };
    let (_, library) = fake_library(&dir);
    assert!(
        read("binaries/linux64/Packaged.so") == library,
        ".so changed"
    );
    assert_eq!(
        read("modelDescription.xml"),
        model_description_xml(&INFO).into_bytes()
    );
    assert_eq!(
        read("documentation/index.html"),
        documentation_html(&INFO).into_bytes()
    );
    assert_eq!(read("resources/profiles/sub/b.dat"), [0u8, 1, 2]);
    assert_eq!(read("documentation/NOTICE.txt"), b"notice");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn entries_are_sorted_without_resources_too() {
    let dir = scratch("noresources");
    let spec = PackageSpec {
        resources: None,
        extra_documentation: Vec::new(),
        ..spec(&dir, "x.fmu")
    };
    let names: Vec<String> = collect_entries(&spec)
        .unwrap()
        .into_iter()
        .map(|e| e.name)
        .collect();
    assert_eq!(
        names,
        [
            "binaries/linux64/Packaged.so",
            "documentation/index.html",
            "modelDescription.xml"
        ]
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn missing_inputs_are_named_in_the_error() {
    let dir = scratch("missing");
    let mut spec = spec(&dir, "x.fmu");
    spec.cdylib = dir.join("nope.so");
    let error = package_fmu(&spec).unwrap_err();
    assert!(matches!(error, PackError::Io { .. }), "{error:?}");
    assert!(error.to_string().contains("nope.so"), "{error}");
    assert!(!spec.out.exists());

    let mut spec = self::spec(&dir, "x.fmu");
    spec.resources = Some(dir.join("no-resources"));
    let error = package_fmu(&spec).unwrap_err();
    assert!(error.to_string().contains("no-resources"), "{error}");

    let mut spec = self::spec(&dir, "x.fmu");
    fs::write(dir.join("index.html"), "clash").unwrap();
    spec.extra_documentation = vec![dir.join("index.html")];
    let error = package_fmu(&spec).unwrap_err();
    assert!(
        matches!(&error, PackError::DuplicateEntry(name) if name == "documentation/index.html"),
        "{error:?}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn invalid_table_is_refused() {
    static BAD: &[ScalarVariable] = &[VARIABLES[0], VARIABLES[0]];
    static BAD_INFO: ModelInfo = ModelInfo {
        variables: BAD,
        ..INFO
    };
    let dir = scratch("invalid");
    let spec = PackageSpec {
        info: &BAD_INFO,
        ..spec(&dir, "x.fmu")
    };
    let error = package_fmu(&spec).unwrap_err();
    assert!(matches!(error, PackError::InvalidModelInfo(_)), "{error:?}");
    assert!(
        error.to_string().contains("\"p.k\" is not unique"),
        "{error}"
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn description_copy_staleness() {
    let dir = scratch("description");
    let path = dir.join("modelDescription/modelDescription.xml");
    assert!(
        !description_is_current(&INFO, None, &path).unwrap(),
        "missing counts as stale"
    );
    write_description(&INFO, None, &path).unwrap();
    assert!(description_is_current(&INFO, None, &path).unwrap());
    fs::write(
        &path,
        model_description_xml(&INFO).replace("0.0.1", "0.0.2"),
    )
    .unwrap();
    assert!(!description_is_current(&INFO, None, &path).unwrap());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn finds_the_workspace_through_cargo_metadata() {
    let build_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let workspace = cargo_workspace(build_dir).unwrap();
    let root = build_dir.parent().unwrap();
    assert_eq!(workspace.root, root);
    assert!(workspace.root.join("Cargo.toml").is_file());
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => assert_eq!(workspace.target_dir, root.join(dir)),
        _ => assert!(
            workspace.target_dir.ends_with("target"),
            "{:?}",
            workspace.target_dir
        ),
    }
}

fn entry_names(archive_path: &Path) -> Vec<String> {
    let mut archive = zip::ZipArchive::new(fs::File::open(archive_path).unwrap()).unwrap();
    (0..archive.len())
        .map(|i| archive.by_index(i).unwrap().name().unwrap().into_owned())
        .collect()
}

/// What WheelRail.fmu may hold: the description, the library, the generated documentation
/// and the profile CSVs the model reads; no README, no generator script.
const WHEELRAIL_ENTRIES: [&str; 6] = [
    "binaries/linux64/WheelRail.so",
    "documentation/index.html",
    "modelDescription.xml",
    "resources/parameter_sets/seed.ssv",
    "resources/profiles/synthetic_left.csv",
    "resources/profiles/synthetic_right.csv",
];

#[test]
fn wheelrail_fmu_ships_only_what_the_model_reads() {
    let dir = scratch("wheelrail");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    // The repository's resources/ holds more than that (README.md, make_profiles.py).
    let mut everything = Vec::new();
    let mut stack = vec![root.join("resources")];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                everything.push(p);
            }
        }
    }
    assert!(
        everything.iter().any(|p| !wheelrail_resource(
            p.strip_prefix(root.join("resources"))
                .unwrap()
                .to_str()
                .unwrap()
        )),
        "resources/ has no file to leave out: {everything:?}"
    );
    let (cdylib, _) = fake_library(&dir);
    let mut spec = wheelrail_spec(root, cdylib, dir.join("WheelRail.fmu"));
    assert!(spec.strip, "cargo fmu strips the shipped library");
    spec.strip = false; // the fake library is not an ELF file
                        // As `cargo fmu` packages it: with the generated seed parameter set.
    let path = package_fmu_with(&spec, wheelrail_generated_resources()).unwrap();
    assert_eq!(entry_names(&path), WHEELRAIL_ENTRIES);
    // The FMU `cargo fmu` last packaged, when there is one, holds the same entries.
    let packaged = std::env::var_os("CARGO_TARGET_DIR")
        .map(|t| root.join(t))
        .unwrap_or_else(|| root.join("target"))
        .join("fmu/WheelRail.fmu");
    if packaged.is_file() {
        assert_eq!(
            entry_names(&packaged),
            WHEELRAIL_ENTRIES,
            "{}",
            packaged.display()
        );
    }
    let _ = fs::remove_dir_all(&dir);
}

/// `cc -shared -g` of a small C file: a real ELF shared library with a symbol table and
/// debug information.
fn c_library(dir: &Path) -> PathBuf {
    let source = dir.join("lib.c");
    fs::write(
        &source,
        "static int helper(int x) { return 3 * x + 1; }\n\
         int exported_function(int x) { return helper(x) * helper(x + 1); }\n",
    )
    .unwrap();
    let library = dir.join("libsmall.so");
    let status = std::process::Command::new("cc")
        .args(["-shared", "-fPIC", "-g", "-O0", "-o"])
        .arg(&library)
        .arg(&source)
        .status()
        .expect("cc (needed by cargo to link) runs");
    assert!(status.success(), "cc failed: {status}");
    library
}

fn readelf(args: &[&str], file: &Path) -> String {
    let out = std::process::Command::new("readelf")
        .args(args)
        .arg(file)
        .output()
        .expect("readelf (binutils) runs");
    assert!(out.status.success(), "readelf {args:?} failed");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn shipped_library_is_stripped_but_keeps_its_exports() {
    let dir = scratch("strip");
    let library = c_library(&dir);
    let before = fs::read(&library).unwrap();
    assert!(readelf(&["-S", "-W"], &library).contains(".symtab"));
    let spec = PackageSpec {
        cdylib: library.clone(),
        strip: true,
        resources: None,
        extra_documentation: Vec::new(),
        ..spec(&dir, "Packaged.fmu")
    };
    let path = package_fmu(&spec).unwrap();
    let mut archive = zip::ZipArchive::new(fs::File::open(path).unwrap()).unwrap();
    let mut shipped = Vec::new();
    archive
        .by_name("binaries/linux64/Packaged.so")
        .unwrap()
        .read_to_end(&mut shipped)
        .unwrap();
    assert!(
        shipped.len() < before.len(),
        "{} bytes shipped, {} built",
        shipped.len(),
        before.len()
    );
    let out = dir.join("shipped.so");
    fs::write(&out, &shipped).unwrap();
    let sections = readelf(&["-S", "-W"], &out);
    assert!(!sections.contains(".symtab"), "{sections}");
    assert!(!sections.contains(".debug_info"), "{sections}");
    assert!(
        readelf(&["--dyn-syms", "-W"], &out).contains("exported_function"),
        "the exported symbol is gone"
    );
    // The built library is left as it was, and no temporary file is left behind.
    assert!(fs::read(&library).unwrap() == before);
    let leftovers: Vec<_> = fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".stripped-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    // Not an ELF file: an error naming the library, no FMU.
    let spec = PackageSpec {
        strip: true,
        out: dir.join("bad.fmu"),
        ..self::spec(&dir, "bad.fmu")
    };
    let error = package_fmu(&spec).unwrap_err();
    assert!(matches!(error, PackError::Strip { .. }), "{error:?}");
    assert!(error.to_string().contains("libfake.so"), "{error}");
    assert!(!dir.join("bad.fmu").exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_fmi3_fmu_holds_the_same_files_with_its_description_and_platform_tuple() {
    let dir = scratch("fmi3");
    let spec = spec(&dir, "x.fmu");
    let fmi2 = collect_entries(&spec).unwrap();
    let fmi3 = fmu_packager::collect_entries_fmi3(&spec, Vec::new()).unwrap();
    assert_eq!(fmi2.len(), fmi3.len());
    let library = fmi3
        .iter()
        .find(|e| e.name == "binaries/x86_64-linux/Packaged.so")
        .expect("the library under the FMI 3.0 platform tuple");
    assert_eq!(library.mode, LIBRARY_MODE);
    let same_library = fmi2
        .iter()
        .find(|e| e.name == "binaries/linux64/Packaged.so")
        .unwrap();
    assert_eq!(library.data, same_library.data, "one binary for both FMUs");
    assert!(!fmi3.iter().any(|e| e.name.starts_with("binaries/linux64/")));
    let xml = fmi3
        .iter()
        .find(|e| e.name == "modelDescription.xml")
        .unwrap();
    assert_eq!(
        String::from_utf8(xml.data.clone()).unwrap(),
        fmi3_export::model_description_xml3(&INFO)
    );
    // Documentation and resources are the FMI 2.0 FMU's.
    for entry in fmi2.iter().filter(|e| !e.name.starts_with("binaries/")) {
        if entry.name != "modelDescription.xml" {
            assert!(fmi3.contains(entry), "{} differs", entry.name);
        }
    }
    let names: Vec<&str> = fmi3.iter().map(|e| e.name.as_str()).collect();
    let mut sorted = names.clone();
    sorted.sort_unstable();
    assert_eq!(names, sorted);
    // Written like the FMI 2.0 one: a zip that reads back with the same entries.
    let out = PackageSpec {
        out: dir.join("fmi3/x.fmu"),
        ..spec
    };
    let path = fmu_packager::package_fmu3_with(&out, Vec::new()).unwrap();
    let mut archive = zip::ZipArchive::new(fs::File::open(path).unwrap()).unwrap();
    let mut read = Vec::new();
    archive
        .by_name("binaries/x86_64-linux/Packaged.so")
        .unwrap()
        .read_to_end(&mut read)
        .unwrap();
    assert_eq!(read, library.data);
    let _ = fs::remove_dir_all(&dir);
}
