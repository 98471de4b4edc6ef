//! Builds a test FMU's cdylib with cargo and packs it as an `.fmu`, for tests.
//!
//! The cdylib is built with the same `CARGO_TARGET_DIR` as the running test (its own
//! `CARGO_TARGET_DIR` or the workspace's `target/`), into a `test-fmus` subdirectory of it so
//! that the nested cargo never waits for the lock the outer `cargo test` holds.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use legsim_fmi2::Model;
use legsim_fmi2::description::DEFAULT_RELEASE;
use legsim_package::{Binary, FmiVersion, FmuContents, write_fmu};

/// The workspace root (this crate lives in `<root>/test-fmus/models`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("test-fmus/models is two levels below the workspace root")
        .to_path_buf()
}

/// `treadmill.ssp` as `legsim fmu` packages it, in the directory named by the environment
/// variable `var` (`LEGSIM_FMU_DIR`, `LEGSIM_FMI3_FMU_DIR`); `None` if `var` is unset. A set
/// variable without the file is a failure, not a skip.
pub fn packaged_treadmill(var: &str) -> Option<PathBuf> {
    let dir = PathBuf::from(std::env::var_os(var)?);
    let ssp = dir.join("treadmill.ssp");
    assert!(
        ssp.is_file(),
        "{var}={} has no treadmill.ssp (run `legsim fmu{} --out {}`)",
        dir.display(),
        if var.contains("FMI3") { " --fmi3" } else { "" },
        dir.display()
    );
    Some(ssp)
}

/// `[ImpedanceController.fmu, ProsthesisPlant.fmu]`: the ones `legsim fmu` packaged into
/// `LEGSIM_FMU_DIR` when it is set and holds both, else [`fmus`]`([Controller, Plant])`.
pub fn treadmill_fmus() -> [PathBuf; 2] {
    if let Some(d) = std::env::var_os("LEGSIM_FMU_DIR") {
        let d = PathBuf::from(d);
        let (c, p) = (
            d.join("ImpedanceController.fmu"),
            d.join("ProsthesisPlant.fmu"),
        );
        if c.exists() && p.exists() {
            return [c, p];
        }
    }
    fmus([TestFmu::Controller, TestFmu::Plant]).clone()
}

/// `--param` overrides that run treadmill.ssp with the prescribed residual limb at the plant's
/// and the paper's defaults (the default system before issue 28: the plant's own substep, no
/// variability, the paper's 1.3 s stride), for tests of the master's and the tools' mechanics,
/// where every point must walk. treadmill.ssp's own default is the neuromuscular subject.
pub const PRESCRIBED_LIMB: [&str; 4] = [
    "plant.subject=0",
    "plant.max_substep=0.0002",
    "plant.variability=0",
    "stride_period=1.3",
];

/// [`PRESCRIBED_LIMB`] as owned strings, for `RunOptions::params`.
pub fn prescribed_limb() -> Vec<String> {
    PRESCRIBED_LIMB.iter().map(|p| p.to_string()).collect()
}

/// The treadmill system as an `.ssp`: [`packaged_treadmill`]`("LEGSIM_FMU_DIR")` when
/// `tests/run` packaged it, else the treadmill system with the paper's parameter sets and the
/// FMUs of [`TestFmu::Controller`] and [`TestFmu::Plant`], packed once per process. Either way
/// `ImpedanceController.fmu` and `ProsthesisPlant.fmu` lie beside it.
#[cfg(feature = "treadmill")]
pub fn treadmill_ssp() -> PathBuf {
    static SSP: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    SSP.get_or_init(|| {
        if let Some(ssp) = packaged_treadmill("LEGSIM_FMU_DIR") {
            return ssp;
        }
        // Never removed: the files stay in use until the process ends.
        let dir = fresh_dir("treadmill");
        let fmus = [TestFmu::Controller.pack(&dir), TestFmu::Plant.pack(&dir)];
        let ssp = dir.join("treadmill.ssp");
        legsim_shipped::treadmill::pack_embedded(&fmus, &ssp).unwrap();
        ssp
    })
    .clone()
}

fn target_dir() -> PathBuf {
    let base = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"));
    base.join("test-fmus")
}

static BUILD_LOCK: Mutex<()> = Mutex::new(());

/// `cargo build -p <package>` (debug) and the path of its `lib<lib_name>.so`.
pub fn build_cdylib(package: &str, lib_name: &str) -> PathBuf {
    let _guard = BUILD_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    let target = target_dir();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--quiet", "-p", package])
        .env("CARGO_TARGET_DIR", &target)
        .current_dir(workspace_root())
        .status()
        .expect("cargo runs");
    assert!(status.success(), "cargo build -p {package} failed");
    target.join("debug").join(format!("lib{lib_name}.so"))
}

/// Packs `binary` with the generated modelDescription.xml of `M` as `dir/<id>.fmu`.
pub fn pack_fmu<M: Model>(binary: &Path, dir: &Path) -> PathBuf {
    let id = M::info().model_identifier;
    let out = dir.join(format!("{id}.fmu"));
    let xml = FmiVersion::Fmi2.model_description::<M>(&DEFAULT_RELEASE);
    pack_fmu_with_description(binary, id, &xml, &out);
    out
}

/// Packs `binary` as model `id` with the given modelDescription.xml at `out` (tests that
/// need an FMU declaring other capabilities than its generated description).
pub fn pack_fmu_with_description(binary: &Path, id: &str, xml: &str, out: &Path) {
    write_test_fmu(FmiVersion::Fmi2, binary, id, xml, out);
}

/// The FMU archive of `binary` as model `id` of FMI `version` at `out`, without
/// documentation (the packaging's writer, as `legsim fmu` packs the shipped FMUs).
fn write_test_fmu(version: FmiVersion, binary: &Path, id: &str, xml: &str, out: &Path) {
    let contents = FmuContents {
        model_identifier: id,
        model_description: xml.to_owned(),
        binaries: vec![Binary::x86_64_linux(
            version,
            fs::read(binary).expect("read cdylib"),
        )],
        documentation: None,
    };
    if let Err(e) = write_fmu(contents, out) {
        panic!("write {}: {e:#}", out.display());
    }
}

/// Each test model: its cargo package, library name and model type.
pub fn first_order_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib("legsim-test-fmu-first-order", "legsim_test_fmu_first_order");
    pack_fmu::<crate::FirstOrder>(&so, dir)
}

pub fn gain_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib("legsim-test-fmu-gain", "legsim_test_fmu_gain");
    pack_fmu::<crate::Gain>(&so, dir)
}

pub fn faulty_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib("legsim-test-fmu-faulty", "legsim_test_fmu_faulty");
    pack_fmu::<crate::Faulty>(&so, dir)
}

pub fn strings_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib("legsim-test-fmu-strings", "legsim_test_fmu_strings");
    pack_fmu::<crate::Strings>(&so, dir)
}

/// The same `Strings` model as an FMI 3.0 FMU (test-fmus/strings3, a hand-written FMI 3.0
/// shell), `dir/Strings.fmu`.
pub fn strings3_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib("legsim-test-fmu-strings3", "legsim_test_fmu_strings3");
    let xml = FmiVersion::Fmi3.model_description::<crate::Strings>(&DEFAULT_RELEASE);
    let out = dir.join("Strings.fmu");
    write_test_fmu(FmiVersion::Fmi3, &so, "Strings", &xml, &out);
    out
}

pub fn partner_controller_fmu(dir: &Path) -> PathBuf {
    let so = build_cdylib(
        "legsim-test-fmu-partner-controller",
        "legsim_test_fmu_partner_controller",
    );
    pack_fmu::<crate::PartnerController>(&so, dir)
}

/// A test model that [`fmus`] builds and packs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TestFmu {
    /// [`crate::FirstOrder`], `FirstOrder.fmu`.
    FirstOrder,
    /// [`crate::Gain`], `Gain.fmu`.
    Gain,
    /// [`crate::Faulty`], `Faulty.fmu`.
    Faulty,
    /// [`crate::Strings`], `Strings.fmu`.
    Strings,
    /// [`crate::Strings`] as an FMI 3.0 FMU ([`strings3_fmu`]), also `Strings.fmu`.
    Strings3,
    /// [`crate::PartnerController`], `PartnerController.fmu`.
    PartnerController,
    /// The real controller, [`impedance_controller::Controller`], `ImpedanceController.fmu`
    /// (a debug build of `impedance-controller-fmu`).
    Controller,
    /// The real plant, [`prosthesis_plant::Plant`], `ProsthesisPlant.fmu` (a debug build of
    /// `prosthesis-plant-fmu`).
    Plant,
    /// `Gain` packed as `file` with `capability="false"` in its description: an FMU that
    /// declares less than it can, for the master's capability checks.
    GainDenying {
        /// The `.fmu` file name.
        file: &'static str,
        /// A CoSimulation attribute that the generated description sets to `true`.
        capability: &'static str,
    },
}

impl TestFmu {
    /// Builds the model's cdylib and packs it into `dir`.
    pub fn pack(self, dir: &Path) -> PathBuf {
        match self {
            TestFmu::FirstOrder => first_order_fmu(dir),
            TestFmu::Gain => gain_fmu(dir),
            TestFmu::Faulty => faulty_fmu(dir),
            TestFmu::Strings => strings_fmu(dir),
            TestFmu::Strings3 => strings3_fmu(dir),
            TestFmu::PartnerController => partner_controller_fmu(dir),
            TestFmu::Controller => pack_fmu::<impedance_controller::Controller>(
                &build_cdylib("impedance-controller-fmu", "impedance_controller_fmu"),
                dir,
            ),
            TestFmu::Plant => pack_fmu::<prosthesis_plant::Plant>(
                &build_cdylib("prosthesis-plant-fmu", "prosthesis_plant_fmu"),
                dir,
            ),
            TestFmu::GainDenying { file, capability } => {
                let gain = build_cdylib("legsim-test-fmu-gain", "legsim_test_fmu_gain");
                let xml = legsim_fmi2::description::model_description_xml::<crate::Gain>();
                let (on, off) = (
                    format!("{capability}=\"true\""),
                    format!("{capability}=\"false\""),
                );
                assert!(xml.contains(&on), "{on} not in Gain's description");
                let out = dir.join(file);
                pack_fmu_with_description(&gain, "Gain", &xml.replace(&on, &off), &out);
                out
            }
        }
    }
}

/// The `.fmu` files of `models`, in their order, built and packed once per process and set of
/// models (the builds take most of a test binary's time).
pub fn fmus<const N: usize>(models: [TestFmu; N]) -> &'static [PathBuf; N] {
    packed(&models).try_into().expect("one file per model")
}

type Packed = Vec<(Vec<TestFmu>, &'static [PathBuf])>;

static PACKED: Mutex<Packed> = Mutex::new(Vec::new());

/// [`fmus`] for a slice. The files live in a directory of the process that is never removed,
/// as they stay in use until the process ends.
fn packed(models: &[TestFmu]) -> &'static [PathBuf] {
    let mut packed = PACKED.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, files)) = packed.iter().find(|(set, _)| set == models) {
        return files;
    }
    let dir = fresh_dir("test-fmus");
    let files: Vec<PathBuf> = models.iter().map(|m| m.pack(&dir)).collect();
    let files: &'static [PathBuf] = Vec::leak(files);
    packed.push((models.to_vec(), files));
    files
}

/// A new, empty directory under the system's temporary directory. Its name does not start
/// with `legsim-`: tests look for the CLI's own temporary directories by that prefix.
fn fresh_dir(kind: &str) -> PathBuf {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    loop {
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "legsim_test_models-{kind}-{}-{n}",
            std::process::id()
        ));
        match fs::create_dir(&dir) {
            Ok(()) => return dir,
            // Left by an earlier process with the same id.
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => panic!("create {}: {e}", dir.display()),
        }
    }
}

/// An unpacked SSP directory, removed when dropped.
#[derive(Debug)]
pub struct SystemDir {
    path: PathBuf,
}

impl SystemDir {
    /// The directory, holding `SystemStructure.ssd` and `resources/`.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for SystemDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.path);
    }
}

/// The SystemStructure.ssd of a test system named `s`: `body` (elements, connections,
/// parameter bindings) inside ssd:System, then `experiment` (a DefaultExperiment or nothing).
/// The ssc, ssv and osp prefixes are declared for the bodies and experiments that use them.
pub fn ssd(body: &str, experiment: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations" version="1.0" name="test">
<ssd:System name="s">{body}</ssd:System>
{experiment}
</ssd:SystemStructureDescription>
"#
    )
}

/// `<ssd:DefaultExperiment startTime="0" stopTime="STOP"/>`.
pub fn experiment(stop: f64) -> String {
    format!(r#"<ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>"#)
}

/// The body of the system the fault tests run ([`ssd`], [`system_dir`] with
/// [`TestFmu::FirstOrder`] and [`TestFmu::Faulty`]): `ode` (FirstOrder) drives `bad`
/// (Faulty) through `ode.x -> bad.u`; `bad.mode` and `bad.fail_time` choose the fault.
pub const FAULTY_SYSTEM: &str = r#"
<ssd:Elements>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu"/>
  <ssd:Component name="bad" source="resources/Faulty.fmu"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="ode" startConnector="x" endElement="bad" endConnector="u"/>
</ssd:Connections>
"#;

/// The body of the smallest closed loop ([`ssd`], [`system_dir`] with [`TestFmu::FirstOrder`]
/// and [`TestFmu::Gain`]): `ode.x -> gain.u`, `gain.y -> ode.u`.
pub const LOOP_SYSTEM: &str = r#"<ssd:Elements>
  <ssd:Component name="ode" source="resources/FirstOrder.fmu"/>
  <ssd:Component name="gain" source="resources/Gain.fmu"/>
</ssd:Elements>
<ssd:Connections>
  <ssd:Connection startElement="ode" startConnector="x" endElement="gain" endConnector="u"/>
  <ssd:Connection startElement="gain" startConnector="y" endElement="ode" endConnector="u"/>
</ssd:Connections>"#;

/// An unpacked SSP directory: [`ssd`]`(body, experiment)` as its SystemStructure.ssd and the
/// `.fmu` files of `models` (see [`fmus`]) in `resources/`, where `body` refers to them.
pub fn system_dir(models: &[TestFmu], body: &str, experiment: &str) -> SystemDir {
    let dir = SystemDir {
        path: fresh_dir("system"),
    };
    let resources = dir.path().join("resources");
    fs::create_dir_all(&resources).unwrap();
    for f in packed(models) {
        fs::copy(f, resources.join(f.file_name().unwrap())).unwrap();
    }
    fs::write(
        dir.path().join("SystemStructure.ssd"),
        ssd(body, experiment),
    )
    .unwrap();
    dir
}
