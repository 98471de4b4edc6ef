//! One private copy of the system per worker thread, with its FMUs unpacked once.
//!
//! The master unpacks every `.fmu` archive of a system at each run (a fresh private directory
//! and a fresh copy of the binary, so no two runs share an FMU's global state). For a sweep of
//! short runs that inflating dominates: a 2.7 s treadmill run spends most of its time in zlib.
//! Before the runs start, the sweep therefore unpacks each FMU once and lays out one tree per
//! worker thread in which the component's `resources/X.fmu` is a *directory* holding the
//! unpacked FMU (the master takes an unpacked FMU directory as it is) and everything else is a
//! symbolic link to the original. Each worker's binary is a separate file, so the dynamic
//! loader gives each worker its own copy of the library: runs on different threads still never
//! share an FMU's globals, and a worker's runs follow one another.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_cosim::Package;
use legsim_import::archive::{self, Limits, Unpacked};

/// The per-worker packages of one system.
#[derive(Debug)]
pub struct Staged {
    packages: Vec<Package>,
    // Drop order: the packages first, then the trees they point into.
    _dir: tempfile::TempDir,
    _unpacked: Vec<Unpacked>,
    _original: Package,
}

impl Staged {
    /// Opens `system` and stages it for `workers` threads (at least one).
    pub fn new(system: &Path, workers: usize) -> Result<Staged> {
        if legsim_cosim::ssp::is_single_fmu(system) {
            // Each worker stages a copy of the system's tree; an FMU alone has none to copy.
            bail!(
                "{}: legsim sweep and legsim tune need an SSP system (.ssp, an SSP directory or                  a SystemStructure.ssd); one FMU alone runs with legsim run",
                system.display()
            );
        }
        let original = Package::open(system)?;
        let root = original.root().to_path_buf();
        // The components' FMU archives, by path relative to the root (shared sources once).
        let mut fmus: BTreeMap<PathBuf, usize> = BTreeMap::new();
        let mut unpacked = Vec::new();
        for component in &original.structure.components {
            let path = original.component_path(component)?;
            let Ok(relative) = path.strip_prefix(&root) else {
                continue;
            };
            if !path.is_file() || fmus.contains_key(relative) {
                continue;
            }
            let u = archive::unpack(&path, Limits::default())
                .with_context(|| format!("component {}", component.name))?;
            fmus.insert(relative.to_path_buf(), unpacked.len());
            unpacked.push(u);
        }
        // legsim-sweep-<ns>-<pid>-*: private, removed on drop (also after SIGINT/SIGTERM/
        // SIGHUP, which stop the sweep), and by the next legsim if this process is killed.
        let dir = legsim_cosim::archive::owned_tempdir("sweep-")?;
        let ssd = system
            .extension()
            .is_some_and(|e| e == "ssd")
            .then(|| absolute(system))
            .transpose()?;
        // The copies are independent file-system work: lay them out in parallel.
        let stage = |w: usize| -> Result<Package> {
            let tree = dir.path().join(format!("worker{w}"));
            mirror(&root, &tree, Path::new(""), &fmus, &unpacked)?;
            if let Some(ssd) = &ssd {
                let target = tree.join("SystemStructure.ssd");
                if target.symlink_metadata().is_ok() {
                    fs::remove_file(&target)?;
                }
                std::os::unix::fs::symlink(ssd, &target)?;
            }
            Package::open(&tree).with_context(|| format!("staged copy {}", tree.display()))
        };
        let packages = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..workers.max(1))
                .map(|w| scope.spawn(move || stage(w)))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("staging panicked")))
                })
                .collect::<Result<Vec<Package>>>()
        })?;
        Ok(Staged {
            packages,
            _dir: dir,
            _unpacked: unpacked,
            _original: original,
        })
    }

    /// The package of worker `index` (0-based, below [`Staged::workers`]).
    pub fn package(&self, index: usize) -> &Package {
        &self.packages[index]
    }

    pub fn workers(&self) -> usize {
        self.packages.len()
    }
}

fn absolute(path: &Path) -> Result<PathBuf> {
    fs::canonicalize(path).with_context(|| format!("cannot resolve {}", path.display()))
}

/// `dst` mirrors `src`: the FMU archives become copies of their unpacked trees, directories on
/// the way to one are recreated, everything else is a symbolic link to the original.
fn mirror(
    src: &Path,
    dst: &Path,
    relative: &Path,
    fmus: &BTreeMap<PathBuf, usize>,
    unpacked: &[Unpacked],
) -> Result<()> {
    fs::create_dir_all(dst).with_context(|| format!("cannot create {}", dst.display()))?;
    for entry in fs::read_dir(src).with_context(|| format!("cannot list {}", src.display()))? {
        let entry = entry?;
        let rel = relative.join(entry.file_name());
        let target = dst.join(entry.file_name());
        if let Some(&index) = fmus.get(&rel) {
            copy_tree(unpacked[index].path(), &target)?;
        } else if entry.file_type()?.is_dir() && fmus.keys().any(|f| f.starts_with(&rel)) {
            mirror(&entry.path(), &target, &rel, fmus, unpacked)?;
        } else {
            std::os::unix::fs::symlink(absolute(&entry.path())?, &target)
                .with_context(|| format!("cannot link {}", target.display()))?;
        }
    }
    Ok(())
}

/// A real copy (not hard links: the dynamic loader would take a hard-linked binary for the one
/// already loaded).
fn copy_tree(src: &Path, dst: &Path) -> Result<()> {
    fs::create_dir_all(dst).with_context(|| format!("cannot create {}", dst.display()))?;
    for entry in fs::read_dir(src)? {
        let entry = entry?;
        let target = dst.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_tree(&entry.path(), &target)?;
        } else {
            fs::copy(entry.path(), &target)
                .with_context(|| format!("cannot copy to {}", target.display()))?;
        }
    }
    Ok(())
}
