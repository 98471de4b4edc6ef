//! The master's loop with step rejection allocates nothing per step: twice the simulated time
//! (with twice the rejections, restores and substeps) costs no more allocations. One test in
//! its own binary, so that no concurrent test disturbs the per-thread count.

use legsim_cosim::{Package, Rollback, RunOptions, run};
use legsim_test_models::harness::LOOP_SYSTEM as LOOP;
use legsim_test_models::harness::{self, TestFmu};

#[global_allocator]
static ALLOCATOR: legsim_fmi2::testing::CountingAllocator = legsim_fmi2::testing::CountingAllocator;

/// Set in the child process that does the counting.
const CHILD: &str = "LEGSIM_ROLLBACK_NO_ALLOC_CHILD";

#[test]
fn rejections_restores_and_substeps_allocate_nothing() {
    // Each run unpacks its FMUs into a new temporary directory, and making one first sweeps the
    // stale directories of dead legsim processes beside it (SECURITY.md): that scan allocates
    // per `legsim-*` entry of the system's temporary directory, which other processes
    // (concurrent test binaries, sweeps) create and remove while this test runs: the cause of
    // the longer run's 6 and 18 extra allocations seen under load. So the counting runs in a
    // child process of this binary with a private, empty TMPDIR.
    if std::env::var_os(CHILD).is_none() {
        let tmp = tempfile::tempdir().unwrap();
        let status = std::process::Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "rejections_restores_and_substeps_allocate_nothing",
                "--nocapture",
            ])
            .env(CHILD, "1")
            .env("TMPDIR", tmp.path())
            .status()
            .unwrap();
        assert!(
            status.success(),
            "the counting child process failed: {status}"
        );
        return;
    }
    let dir = harness::system_dir(
        &[TestFmu::FirstOrder, TestFmu::Gain],
        LOOP,
        &harness::experiment(1.0),
    );
    let package = Package::open(dir.path()).unwrap();
    let options = |stop: f64| RunOptions {
        stop_time: Some(stop),
        step: Some(0.1),
        params: vec![
            "ode.T=0.5".parse().unwrap(),
            "ode.x0=0.25".parse().unwrap(),
            "gain.g=0.5".parse().unwrap(),
            "gain.b=1".parse().unwrap(),
        ],
        rollback: Some(Rollback {
            coupling_tolerance: Some(1e-3),
            ..Rollback::default()
        }),
        ..RunOptions::default()
    };
    let allocations = |stop: f64| {
        let before = legsim_fmi2::testing::allocations();
        // A sink: a growing Vec would count as the loop's allocations.
        let summary = run(&package, &options(stop), std::io::sink()).unwrap();
        (legsim_fmi2::testing::allocations() - before, summary)
    };
    allocations(1.0); // one-time initialisation (thread-locals, lazy statics)
    // The fewest of three runs each (kept from before the private TMPDIR: harmless).
    let fewest = |stop: f64| {
        (0..3)
            .map(|_| allocations(stop))
            .min_by_key(|(n, _)| *n)
            .unwrap()
    };
    let (short, s) = fewest(1.0);
    let (long, l) = fewest(2.0);
    // The FMUs' own allocator (their cdylib's) is not counted: this is the master's side.
    assert!(
        l.rejected_steps > s.rejected_steps && l.substeps >= s.substeps + 50,
        "{s:?} vs {l:?}"
    );
    assert_eq!(
        long, short,
        "allocations: {long} for 2 s ({} rejected, {} substeps), {short} for 1 s ({} rejected, \
         {} substeps)",
        l.rejected_steps, l.substeps, s.rejected_steps, s.substeps
    );
}
