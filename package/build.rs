//! Records the compiler of this build (`rustc 1.95.0`) as `LEGSIM_PACKAGE_RUSTC`: the
//! `generationTool` of FMUs packaged from prebuilt binaries, which the same `cargo build` made.

use std::process::Command;

fn main() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = Command::new(&rustc)
        .arg("--version")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| {
            let text = String::from_utf8_lossy(&o.stdout).into_owned();
            text.split_whitespace()
                .take(2)
                .collect::<Vec<_>>()
                .join(" ")
        })
        .unwrap_or_else(|| "rustc (version unknown)".into());
    println!("cargo:rustc-env=LEGSIM_PACKAGE_RUSTC={version}");
    println!("cargo:rerun-if-env-changed=RUSTC");
}
