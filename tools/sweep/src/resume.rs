//! Resuming a sweep safely: the options every run shares besides the grid are recorded beside
//! `runs.csv` (`RUNS.csv.options.json`), and the rows of a `runs.csv` are only reused by a
//! sweep with the same.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::sweep::{Sweep, SweepReport};

/// What every run of a sweep shares besides the grid (which runs.csv itself records).
pub fn fixed_options(sweep: &Sweep) -> serde_json::Value {
    serde_json::json!({
        "params": sweep.base.params,
        "parameter_set": sweep.base.parameter_set,
        "stop_time": sweep.base.stop_time,
        "step": sweep.base.step,
        "average_last": sweep.average_last,
    })
}

/// `RUNS.csv.options.json`, beside the runs file.
pub fn options_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".options.json");
    out.with_file_name(name)
}

/// What the sidecar of an existing `runs.csv` says.
enum Recorded {
    Options(serde_json::Value),
    Missing,
    Unreadable(String),
}

fn recorded(sidecar: &Path) -> Recorded {
    match std::fs::read_to_string(sidecar) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Recorded::Missing,
        Err(e) => Recorded::Unreadable(e.to_string()),
        Ok(text) => match serde_json::from_str::<serde_json::Value>(&text) {
            Ok(v) if v.is_object() => Recorded::Options(v),
            Ok(_) => Recorded::Unreadable("not a JSON object".into()),
            Err(e) => Recorded::Unreadable(e.to_string()),
        },
    }
}

/// Refuses to resume `out` unless its sidecar records this sweep's fixed options: computed with
/// other options, or with no readable record of them (a missing or corrupt sidecar), none of
/// its rows can be vouched for, so nothing is reused (with `restart` its rows are dropped
/// instead). Then records this sweep's options in `sidecar`.
pub fn prepare_resume(
    out: &Path,
    sidecar: &Path,
    fixed: &serde_json::Value,
    restart: bool,
) -> Result<()> {
    if std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
        bail!(
            "--out {} is a directory: give the runs file's path (e.g. {})",
            out.display(),
            out.join("runs.csv").display()
        );
    }
    let has_rows = std::fs::metadata(out).is_ok_and(|m| m.len() > 0);
    if has_rows {
        let why = match recorded(sidecar) {
            Recorded::Options(r) if r == *fixed => None,
            Recorded::Options(r) => Some(format!(
                "was computed with other fixed options:\n  recorded: {r}\n  now:      {fixed}"
            )),
            Recorded::Missing => Some(format!(
                "has no record of the fixed options its rows were computed with ({} is \
                 missing), so none of them is reused",
                sidecar.display()
            )),
            Recorded::Unreadable(e) => Some(format!(
                "has no readable record of its fixed options ({}: {e}), so none of its rows \
                 is reused",
                sidecar.display()
            )),
        };
        match why {
            None => {}
            Some(_) if restart => {
                std::fs::remove_file(out)
                    .with_context(|| format!("cannot remove {} (--restart)", out.display()))?;
                eprintln!(
                    "legsim sweep: --restart: the rows of {} dropped",
                    out.display()
                );
            }
            Some(why) => bail!(
                "{} {why}\npass --restart to start over, or choose another --out",
                out.display()
            ),
        }
    }
    let text = serde_json::to_string_pretty(fixed)? + "\n";
    legsim_cosim::output::write_atomic(sidecar, text.as_bytes())
}

/// [`Sweep::run`] into `out` after [`prepare_resume`]; a sweep that fails before `out` exists
/// removes the options it recorded, so that they describe no rows.
pub fn run_resumable(sweep: &Sweep, out: &Path, restart: bool) -> Result<SweepReport> {
    if legsim_cosim::output::is_special(out) {
        // A device, FIFO or terminal holds no rows to resume and gets no sidecar beside it
        // (`/dev/null.options.json`).
        return sweep.run(out);
    }
    let sidecar = options_path(out);
    prepare_resume(out, &sidecar, &fixed_options(sweep), restart)?;
    sweep.run(out).inspect_err(|_| {
        if !out.exists() {
            let _ = std::fs::remove_file(&sidecar);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(rows: bool, sidecar: Option<&str>, restart: bool) -> (Result<()>, bool) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("runs.csv");
        if rows {
            std::fs::write(&out, "run,controller.alpha,status,error\n0,1,ok,\n").unwrap();
        }
        let side = options_path(&out);
        if let Some(text) = sidecar {
            std::fs::write(&side, text).unwrap();
        }
        let fixed = serde_json::json!({"stop_time": 3.0});
        let r = prepare_resume(&out, &side, &fixed, restart);
        let kept = out.exists();
        if r.is_ok() {
            let now: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(&side).unwrap()).unwrap();
            assert_eq!(now, fixed, "the sidecar records this sweep's options");
        }
        (r, kept)
    }

    #[test]
    fn rows_are_reused_only_under_a_sidecar_that_records_the_same_options() {
        let same = r#"{"stop_time": 3.0}"#;
        assert!(case(true, Some(same), false).0.is_ok());
        assert!(case(false, None, false).0.is_ok(), "nothing to resume");
        for (sidecar, says) in [
            (None, "is missing"),
            (Some("{\"stop_ti"), "no readable record"),
            (Some("[1, 2]"), "not a JSON object"),
            (Some(r#"{"stop_time": 4.0}"#), "other fixed options"),
        ] {
            let (r, kept) = case(true, sidecar, false);
            let e = format!("{:#}", r.unwrap_err());
            assert!(
                e.contains(says) && e.contains("--restart"),
                "{sidecar:?}: {e}"
            );
            assert!(kept, "{sidecar:?}: the rows stay on disk");
            let (r, kept) = case(true, sidecar, true);
            assert!(r.is_ok() && !kept, "{sidecar:?}: --restart drops the rows");
        }
    }

    #[test]
    fn a_directory_is_not_a_runs_file() {
        let dir = tempfile::tempdir().unwrap();
        let e = prepare_resume(
            dir.path(),
            &options_path(dir.path()),
            &serde_json::json!({}),
            false,
        )
        .unwrap_err();
        let e = format!("{e:#}");
        assert!(e.contains("is a directory") && !e.contains("resum"), "{e}");
    }
}
