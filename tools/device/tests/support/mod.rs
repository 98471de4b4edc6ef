//! Shared by the device tests: the FMUs and the binary under test.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use legsim_device::{DeviceArgs, Settings};

/// (ImpedanceController.fmu, ProsthesisPlant.fmu): the packaged FMUs of `tests/run`
/// (LEGSIM_FMU_DIR), or the cdylibs built and packed once for this test binary
/// (`harness::treadmill_fmus`).
pub fn fmus() -> (PathBuf, PathBuf) {
    let [c, p] = legsim_test_models::harness::treadmill_fmus();
    (c, p)
}

/// The command to run: `$LEGSIM` (the built `legsim`) if set, else this crate's
/// `legsim-device` binary; both take the subcommands `device` and `plant-server`.
pub fn binary() -> PathBuf {
    match std::env::var_os("LEGSIM") {
        Some(p) if Path::new(&p).exists() => PathBuf::from(p),
        _ => PathBuf::from(env!("CARGO_BIN_EXE_legsim-device")),
    }
}

/// Device arguments for the SIL transport.
pub fn sil_args() -> DeviceArgs {
    let (c, p) = fmus();
    DeviceArgs {
        controller: Some(c),
        sil: Some(p),
        ..DeviceArgs::default()
    }
}

pub fn settings(args: &DeviceArgs) -> Settings {
    Settings::resolve(args).expect("valid settings")
}

/// A CSV file as (header, rows of numbers).
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    read_csv_text(&std::fs::read_to_string(path).unwrap())
}

pub fn read_csv_text(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

pub fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

pub fn flags() -> (
    std::sync::Arc<std::sync::atomic::AtomicBool>,
    std::sync::Arc<std::sync::atomic::AtomicBool>,
) {
    (Default::default(), Default::default())
}
