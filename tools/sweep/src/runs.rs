//! `runs.csv`: one row per run.
//!
//! Columns: `run` (the 0-based run index of the grid), one column per swept parameter
//! (`INSTANCE.NAME`, in `--grid` order), one per metric, `status` (`ok` or `failed`) and
//! `error` (empty for `ok`; the error chain of the failure otherwise). A failed run has empty
//! metric fields. Numbers print in the shortest form that reads back exactly.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File, OpenOptions};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use legsim_cosim::output::{AtomicOutput, is_special, open_through};

use crate::grid::Grid;
use crate::metrics::Metric;

pub const RUN: &str = "run";
pub const STATUS: &str = "status";
pub const ERROR: &str = "error";
pub const OK: &str = "ok";
pub const FAILED: &str = "failed";

/// The header of a sweep's `runs.csv`.
pub fn header(grid: &Grid, metrics: &[Metric]) -> Vec<String> {
    std::iter::once(RUN.to_string())
        .chain(grid.names())
        .chain(metrics.iter().map(|m| m.name().to_string()))
        .chain([STATUS.to_string(), ERROR.to_string()])
        .collect()
}

/// The result of one run as a `runs.csv` record.
pub fn record(
    run: usize,
    params: &[f64],
    result: &Result<Vec<f64>, String>,
    metrics: usize,
) -> Vec<String> {
    let mut r = vec![run.to_string()];
    r.extend(params.iter().map(|v| v.to_string()));
    match result {
        Ok(values) => {
            r.extend(values.iter().map(|v| v.to_string()));
            r.extend([OK.to_string(), String::new()]);
        }
        Err(e) => {
            r.extend(std::iter::repeat_n(String::new(), metrics));
            r.extend([FAILED.to_string(), e.clone()]);
        }
    }
    r
}

/// Records of a `runs.csv`, tolerating a last line cut short by a kill (it is dropped, as is
/// any record with the wrong number of fields).
pub(crate) fn read_records(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>)> {
    let (header, numbered) = read_numbered_records(path)?;
    Ok((header, numbered.into_iter().map(|(_, r)| r).collect()))
}

/// A record's fields with its line number in the file (1: the header).
type NumberedRecord = (u64, Vec<String>);

/// [`read_records`] with each record's line number.
fn read_numbered_records(path: &Path) -> Result<(Vec<String>, Vec<NumberedRecord>)> {
    let mut bytes = fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    // Only complete lines count: a kill may have cut the last one short.
    let complete = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    bytes.truncate(complete);
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(bytes.as_slice());
    let header: Vec<String> = reader
        .headers()
        .with_context(|| format!("{}: no header", path.display()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut records = Vec::new();
    for r in reader.records() {
        let r = r.with_context(|| format!("reading {}", path.display()))?;
        if r.len() == header.len() {
            let line = r.position().map_or(0, |p| p.line());
            records.push((line, r.iter().map(str::to_string).collect()));
        }
    }
    Ok((header, records))
}

/// The run index and error of the first `failed` row of a `runs.csv` (in file order), for a
/// message that says why a sweep failed instead of only where to look.
pub fn first_failure(path: &Path) -> Option<(String, String)> {
    let (header, records) = read_records(path).ok()?;
    let status = header.iter().position(|h| h == STATUS)?;
    let error = header.iter().position(|h| h == ERROR)?;
    records
        .into_iter()
        .find(|r| r[status] == FAILED)
        .map(|r| (r[0].clone(), r[error].clone()))
}

fn run_index(record: &[String], path: &Path) -> Result<usize> {
    record[0].parse().with_context(|| {
        format!(
            "{}: run index {:?} is not a non-negative integer",
            path.display(),
            record[0]
        )
    })
}

/// Writes the whole table through the output rule (`legsim_cosim::output::AtomicOutput`): a
/// temporary file renamed over a regular `path`, written through to a device or FIFO.
fn write_all(path: &Path, header: &[String], records: &[Vec<String>]) -> Result<()> {
    let out = AtomicOutput::create(path)?;
    let written = (|| -> Result<()> {
        let mut w = csv::Writer::from_writer(out.file());
        w.write_record(header)?;
        for r in records {
            w.write_record(r)?;
        }
        w.flush()?;
        Ok(())
    })();
    match written {
        Ok(()) => out.commit(),
        Err(e) => {
            let temp = out.temp_path().to_path_buf();
            drop(out); // the temporary file goes; the existing file stays as it was
            Err(e.context(format!("writing {}", temp.display())))
        }
    }
}

/// An open `runs.csv` that rows are appended to, one flushed row at a time.
pub struct RunsFile {
    path: PathBuf,
    header: Vec<String>,
    writer: csv::Writer<File>,
    /// A device, FIFO or terminal: written through in completion order, never read back or
    /// sorted (a rename would replace the device by a file).
    through: bool,
}

impl RunsFile {
    /// Opens `path` for the sweep of `grid`. A missing or empty file is created with the
    /// header. An existing one must have the same header; its `ok` rows are kept (their run
    /// indices are returned: they are not run again), failed and cut-short rows are dropped
    /// (the failed runs run again). Refused by line, since no row of such a file can be
    /// trusted: a row whose parameters differ from the grid's for its run index (the file
    /// belongs to another sweep), a run that has two rows, an `ok` row whose metric is missing,
    /// not a number or not finite.
    pub fn open(
        path: &Path,
        header: Vec<String>,
        grid: &Grid,
    ) -> Result<(RunsFile, BTreeSet<usize>)> {
        if is_special(path) {
            return Ok((RunsFile::through(path, header)?, BTreeSet::new()));
        }
        let mut done = BTreeSet::new();
        let exists = fs::metadata(path).is_ok_and(|m| m.len() > 0);
        if exists {
            let (found, records) = read_numbered_records(path)?;
            if found != header {
                bail!(
                    "{} exists with another header (another sweep?):\n  found:    {}\n  expected: {}\n\
                     remove it or choose another --out",
                    path.display(),
                    found.join(","),
                    header.join(",")
                );
            }
            let status = header.len() - 2;
            let metrics = 1 + grid.names().len()..status;
            let mut kept = Vec::new();
            let mut lines: BTreeMap<usize, u64> = BTreeMap::new();
            for (line, r) in records {
                let at = || format!("{} line {line}", path.display());
                let run = run_index(&r, path).with_context(at)?;
                if let Some(first) = lines.insert(run, line) {
                    bail!(
                        "{}: run {run} has a second row (the first at line {first})",
                        at()
                    );
                }
                let point = grid.point(run).with_context(|| {
                    format!(
                        "{}: run {run} is outside the grid of {} runs",
                        path.display(),
                        grid.len()
                    )
                })?;
                for (k, v) in point.iter().enumerate() {
                    let field = &r[1 + k];
                    if field.parse::<f64>().ok() != Some(*v) {
                        bail!(
                            "{}: run {run} has {} = {field}, the grid gives {v} (another sweep?)",
                            path.display(),
                            header[1 + k]
                        );
                    }
                }
                if r[status] == OK {
                    for k in metrics.clone() {
                        if !r[k].parse::<f64>().is_ok_and(f64::is_finite) {
                            bail!(
                                "{}: run {run} is `ok` but its {} is {:?}, not a finite number",
                                at(),
                                header[k],
                                r[k]
                            );
                        }
                    }
                    done.insert(run);
                    kept.push(r);
                }
            }
            write_all(path, &header, &kept)?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file);
        if !exists {
            writer.write_record(&header)?;
            writer.flush()?;
        }
        Ok((
            RunsFile {
                path: path.to_path_buf(),
                header,
                writer,
                through: false,
            },
            done,
        ))
    }

    /// A `runs.csv` that is a device, FIFO or terminal: the header and then every row written
    /// through; nothing is resumed from it.
    fn through(path: &Path, header: Vec<String>) -> Result<RunsFile> {
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(open_through(path)?);
        writer
            .write_record(&header)
            .and_then(|()| writer.flush().map_err(csv::Error::from))
            .with_context(|| format!("writing {}", path.display()))?;
        Ok(RunsFile {
            path: path.to_path_buf(),
            header,
            writer,
            through: true,
        })
    }

    /// Appends one row and flushes it to the file.
    pub fn append(&mut self, record: &[String]) -> Result<()> {
        self.writer.write_record(record)?;
        self.writer
            .flush()
            .with_context(|| format!("writing {}", self.path.display()))
    }

    /// Rewrites the file sorted by run index (done when a sweep finishes).
    pub fn sort(mut self) -> Result<()> {
        self.writer.flush()?;
        drop(self.writer);
        if self.through {
            return Ok(()); // written through: it cannot be read back
        }
        let (_, mut records) = read_records(&self.path)?;
        let mut keyed = Vec::with_capacity(records.len());
        for r in records.drain(..) {
            keyed.push((run_index(&r, &self.path)?, r));
        }
        keyed.sort_by_key(|(k, _)| *k);
        let records: Vec<Vec<String>> = keyed.into_iter().map(|(_, r)| r).collect();
        write_all(&self.path, &self.header, &records)
    }
}

/// What [`merge`] found.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MergeReport {
    /// Rows written.
    pub runs: usize,
    pub failed: usize,
    /// Identical rows of one run found in more than one place (written once).
    pub duplicates: Vec<usize>,
    /// Run indices below the expected count (or the largest index found) with no row.
    pub missing: Vec<usize>,
}

/// Joins shard files into `out`, sorted by run index. Every input must have the same header.
/// Two identical rows of one run count as a duplicate and are written once; two different
/// rows of one run are an error, as are missing runs unless `allow_missing` (runs are
/// expected to be `0..expected` if given, else `0..=largest index found`).
pub fn merge(
    inputs: &[PathBuf],
    out: &Path,
    expected: Option<usize>,
    allow_missing: bool,
) -> Result<MergeReport> {
    if inputs.is_empty() {
        bail!("nothing to merge");
    }
    let mut header: Option<(Vec<String>, &Path)> = None;
    let mut rows: BTreeMap<usize, (Vec<String>, &Path)> = BTreeMap::new();
    let mut report = MergeReport::default();
    for path in inputs {
        let (h, records) = read_records(path)?;
        match &header {
            None => header = Some((h, path)),
            Some((first, first_path)) if *first != h => bail!(
                "the headers differ:\n  {}: {}\n  {}: {}",
                first_path.display(),
                first.join(","),
                path.display(),
                h.join(",")
            ),
            Some(_) => {}
        }
        for r in records {
            let run = run_index(&r, path)?;
            match rows.get(&run) {
                Some((existing, _)) if *existing == r => report.duplicates.push(run),
                Some((_, other)) => bail!(
                    "run {run} has different rows in {} and {}",
                    other.display(),
                    path.display()
                ),
                None => {
                    rows.insert(run, (r, path));
                }
            }
        }
    }
    report.duplicates.sort_unstable();
    report.duplicates.dedup();
    let (header, _) = header.expect("at least one input");
    let expected = expected.unwrap_or_else(|| rows.keys().next_back().map_or(0, |m| m + 1));
    if let Some((&max, _)) = rows.iter().next_back()
        && max >= expected
    {
        bail!("run {max} is beyond the expected {expected} runs");
    }
    report.missing = (0..expected).filter(|r| !rows.contains_key(r)).collect();
    if !report.missing.is_empty() && !allow_missing {
        bail!(
            "{} of {expected} runs are missing: {}",
            report.missing.len(),
            abbreviate(&report.missing)
        );
    }
    let status = header.len() - 2;
    report.runs = rows.len();
    report.failed = rows.values().filter(|(r, _)| r[status] != OK).count();
    let records: Vec<Vec<String>> = rows.into_values().map(|(r, _)| r).collect();
    write_all(out, &header, &records)?;
    Ok(report)
}

/// `1, 2, 5, ... (n more)`.
pub fn abbreviate(runs: &[usize]) -> String {
    let shown: Vec<String> = runs.iter().take(20).map(usize::to_string).collect();
    let mut s = shown.join(", ");
    if runs.len() > 20 {
        s.push_str(&format!(", ... ({} more)", runs.len() - 20));
    }
    s
}
