//! The interface of a model as the release policy sees it: its GUID, a hash of the interface
//! (so it changes exactly when the interface does), and the release data the packaging adds.
//!
//! Interface versioning: a model's `version` changes exactly when the GUID does; each model
//! keeps its releases ([`Released`]) and the project's test
//! `tools/legsim/tests/interface_versions.rs` holds them against the declarations
//! ([`check_releases`]).

use std::fmt::Write as _;

use sha2::{Digest, Sha256};

use crate::info::ModelInfo;
use crate::model::Model;
use crate::validate::effective_initial;

/// `generationDateAndTime` of the generated descriptions unless the caller passes another
/// (xs:dateTime, UTC): the release date of this version of the generator. Bump it with each
/// release; the committed `modelDescription/*.xml` then change once, at the release.
pub const RELEASE_DATE_AND_TIME: &str = "2026-12-14T00:00:00Z";

/// What the packaging adds to a description: the generation date and the platforms the
/// archive carries binaries for (for the documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Release<'a> {
    /// `generationDateAndTime`, an xs:dateTime in UTC such as `2026-12-14T00:00:00Z`.
    pub date_and_time: &'a str,
    /// The `binaries/` platforms of the archive, in words (documentation only).
    pub platforms: &'a str,
    /// The compilers of the binaries, appended to `generationTool` in parentheses (`rustc
    /// 1.95.0: linux64; rustc 1.96.0: win64, darwin64`); empty when not said.
    pub compilers: &'a str,
}

impl Release<'_> {
    /// `generationTool`: the `generator` with the binaries' [`Release::compilers`], in its own
    /// parentheses or added to the ones it ends with (`legsim-fmi3 0.1.0 (rust-fmi fmi-export
    /// 0.3; rustc 1.95.0: linux64)`).
    pub fn generation_tool(&self, generator: &str) -> String {
        if self.compilers.is_empty() {
            generator.to_owned()
        } else if let Some(open) = generator.strip_suffix(')') {
            format!("{open}; {})", self.compilers)
        } else {
            format!("{generator} ({})", self.compilers)
        }
    }
}

/// The reproducible default: [`RELEASE_DATE_AND_TIME`], binaries for linux64 only.
pub const DEFAULT_RELEASE: Release<'static> = Release {
    date_and_time: RELEASE_DATE_AND_TIME,
    platforms: "linux64 (x86-64 Linux) only; no Windows or macOS binaries",
    compilers: "",
};

/// A Unix time (seconds since 1970-01-01 UTC, e.g. `SOURCE_DATE_EPOCH`) as the xs:dateTime
/// `YYYY-MM-DDThh:mm:ssZ`; `None` before 1970 or after 9999.
pub fn date_and_time_from_unix(seconds: i64) -> Option<String> {
    if !(0..=253_402_300_799).contains(&seconds) {
        return None;
    }
    let (days, rest) = (seconds.div_euclid(86_400), seconds.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1_460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    Some(format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rest / 3_600,
        rest % 3_600 / 60,
        rest % 60
    ))
}

/// Whether `text` is a UTC xs:dateTime of the form `YYYY-MM-DDThh:mm:ssZ`.
pub fn is_utc_date_and_time(text: &str) -> bool {
    let b = text.as_bytes();
    b.len() == 20
        && b.iter().enumerate().all(|(i, c)| match i {
            4 | 7 => *c == b'-',
            10 => *c == b'T',
            13 | 16 => *c == b':',
            19 => *c == b'Z',
            _ => c.is_ascii_digit(),
        })
}

/// The GUID of model `M`: a hash of its interface (model identifier; for every variable its
/// value reference, name, type, causality, variability, initial and unit), so it changes
/// exactly when the interface changes (and not when a start value or a text does).
pub fn guid<M: Model>() -> String {
    interface_guid(M::info())
}

/// [`guid`] of a declaration that need not be a model's static one (tests, tools).
pub fn interface_guid<M>(info: &ModelInfo<M>) -> String {
    uuid_from_hash(&canonical_interface(info))
}

fn canonical_interface<M>(info: &ModelInfo<M>) -> String {
    let mut text = format!("legsim-fmi2 interface v1\n{}\n", info.model_identifier);
    for (vr, var) in info.variables.iter().enumerate() {
        let _ = writeln!(
            text,
            "{vr}\t{}\t{:?}\t{:?}\t{:?}\t{:?}\t{}",
            var.name,
            var.var_type,
            var.causality,
            var.variability,
            effective_initial(var),
            var.unit.unwrap_or("")
        );
    }
    text
}

/// A UUID (RFC 9562 version 8, "custom") made of the first 16 bytes of SHA-256, in braces as
/// FMI tools usually write GUIDs.
fn uuid_from_hash(text: &str) -> String {
    let digest = Sha256::digest(text.as_bytes());
    let mut b = [0u8; 16];
    b.copy_from_slice(&digest[..16]);
    b[6] = (b[6] & 0x0f) | 0x80;
    b[8] = (b[8] & 0x3f) | 0x80;
    let hex: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// One released interface of a model: the `version` its descriptions carry and the GUID that
/// interface hashes to. A model keeps every release, oldest first, in one registry (its
/// `RELEASES`), takes its `version` from the newest ([`current_version`]), and a test holds
/// the declaration against the registry ([`check_releases`]). So an interface change is one
/// appended line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Released {
    /// The model's interface version (not its crate's), e.g. `0.4.0`.
    pub version: &'static str,
    /// [`guid`] of the declaration released as `version`.
    pub guid: &'static str,
}

/// The version of the newest release in `releases` (oldest first).
///
/// # Panics
/// On an empty registry (at compile time where it is used in a constant).
pub const fn current_version(releases: &[Released]) -> &'static str {
    releases[releases.len() - 1].version
}

/// Holds model `M` against its registry: its current GUID must be the newest release's, its
/// `version` that release's version, and no version or GUID may appear twice. `Err` says what
/// to append or mend.
pub fn check_releases<M: Model>(releases: &[Released]) -> Result<(), String> {
    let info = M::info();
    let (id, current) = (info.model_identifier, guid::<M>());
    for (i, r) in releases.iter().enumerate() {
        if let Some(earlier) = releases[..i].iter().find(|e| e.version == r.version) {
            return Err(format!(
                "{id} {} is registered twice ({} and {})",
                r.version, earlier.guid, r.guid
            ));
        }
        if let Some(earlier) = releases[..i].iter().find(|e| e.guid == r.guid) {
            return Err(format!(
                "{id}: versions {} and {} share the GUID {}; the version changes only with the interface",
                earlier.version, r.version, r.guid
            ));
        }
    }
    let newest = releases
        .last()
        .ok_or_else(|| format!("{id} has no registered release"))?;
    if newest.guid != current {
        return Err(match releases.iter().find(|r| r.guid == current) {
            Some(old) => format!(
                "{id}: the declaration has the interface of released version {} (GUID {current}), \
                 not of the newest release {}",
                old.version, newest.version
            ),
            None => format!(
                "{id}: the interface changed (GUID {current}; {} was released as {}): append \
                 Released {{ version: NEW_VERSION, guid: \"{current}\" }} to its RELEASES",
                newest.version, newest.guid
            ),
        });
    }
    if info.version != newest.version {
        return Err(format!(
            "{id}: declares version {} but its newest release is {}: take the version from \
             current_version(RELEASES)",
            info.version, newest.version
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_uuid_shaped() {
        let g = uuid_from_hash("x");
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        assert_eq!(&g[15..16], "8");
    }

    #[test]
    fn unix_times_become_utc_date_times() {
        assert_eq!(
            date_and_time_from_unix(0).as_deref(),
            Some("1970-01-01T00:00:00Z")
        );
        assert_eq!(
            date_and_time_from_unix(951_782_400).as_deref(),
            Some("2000-02-29T00:00:00Z")
        );
        assert_eq!(
            date_and_time_from_unix(1_797_212_730).as_deref(),
            Some("2026-12-14T01:45:30Z")
        );
        assert_eq!(date_and_time_from_unix(-1), None);
        assert!(is_utc_date_and_time(RELEASE_DATE_AND_TIME));
        for bad in [
            "2026-12-14",
            "2026-12-14T00:00:00",
            "2026-12-14T00:00:00+01:00",
        ] {
            assert!(!is_utc_date_and_time(bad), "{bad}");
        }
    }
}
