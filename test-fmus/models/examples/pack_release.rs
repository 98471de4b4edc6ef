//! Packs the FirstOrder, Gain, Faulty and PartnerController test models from already built
//! cdylibs (e.g. the release ones of `cargo build --release --workspace`) as `FirstOrder.fmu`,
//! `Gain.fmu`, `Faulty.fmu` and `PartnerController.fmu`: the first two for the master-overhead
//! benchmark (tools/bench), Faulty's description for the Windows panic test
//! (tests/python/test_cross_platform.py), the partner's degrees for the connection
//! transformations (tests/python/test_transformations.py).
//!
//! `cargo run --release -p legsim-test-models --example pack_release -- LIB_DIR OUT_DIR`

use std::path::PathBuf;

fn main() {
    let mut args = std::env::args_os().skip(1).map(PathBuf::from);
    let (Some(lib_dir), Some(out_dir), None) = (args.next(), args.next(), args.next()) else {
        eprintln!("usage: pack_release LIB_DIR OUT_DIR");
        std::process::exit(2);
    };
    std::fs::create_dir_all(&out_dir).expect("create OUT_DIR");
    for (lib, fmu) in [
        (
            "liblegsim_test_fmu_first_order.so",
            legsim_test_models::harness::pack_fmu::<legsim_test_models::FirstOrder>
                as fn(&std::path::Path, &std::path::Path) -> PathBuf,
        ),
        (
            "liblegsim_test_fmu_gain.so",
            legsim_test_models::harness::pack_fmu::<legsim_test_models::Gain>,
        ),
        (
            "liblegsim_test_fmu_faulty.so",
            legsim_test_models::harness::pack_fmu::<legsim_test_models::Faulty>,
        ),
        (
            "liblegsim_test_fmu_partner_controller.so",
            legsim_test_models::harness::pack_fmu::<legsim_test_models::PartnerController>,
        ),
    ] {
        let so = lib_dir.join(lib);
        if !so.exists() {
            eprintln!(
                "{} not found (cargo build --release --workspace)",
                so.display()
            );
            std::process::exit(1);
        }
        println!("{}", fmu(&so, &out_dir).display());
    }
}
