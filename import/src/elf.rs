//! A look at an FMU binary before `dlopen`: a truncated or foreign shared library must be
//! refused with a message, not crash the master (a truncated library is mapped beyond its
//! end and faults with SIGBUS on first use; one of another architecture used to be reported
//! as "No such file or directory").
//!
//! Checked on ELF hosts: the magic, 64-bit little-endian, a shared object (`ET_DYN`), the
//! machine of this build, and that the program headers, every loaded segment and the section
//! header table lie inside the file.

use std::io::Read;
use std::path::Path;

const ET_DYN: u16 = 3;
const PT_LOAD: u32 = 1;

/// The ELF machine this build runs on, if it is one the check knows.
fn host_machine() -> Option<(u16, &'static str)> {
    if cfg!(target_arch = "x86_64") {
        Some((62, "x86-64"))
    } else if cfg!(target_arch = "aarch64") {
        Some((183, "AArch64"))
    } else {
        None
    }
}

fn machine_name(machine: u16) -> String {
    match machine {
        3 => "x86 (32-bit)".into(),
        40 => "ARM (32-bit)".into(),
        62 => "x86-64".into(),
        183 => "AArch64".into(),
        243 => "RISC-V".into(),
        other => format!("machine {other}"),
    }
}

fn u16_at(b: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([b[at], b[at + 1]])
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap_or_default())
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap_or_default())
}

/// What is wrong with the shared library at `path`, if anything (`None`: loadable as far as
/// the headers tell, or not an ELF host).
pub fn problem(path: &Path) -> Option<String> {
    if !cfg!(target_os = "linux") {
        return None;
    }
    let (host, host_name) = host_machine()?;
    let mut file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) => return Some(format!("cannot open it: {e}")),
    };
    let size = file.metadata().map(|m| m.len()).unwrap_or(0);
    let mut header = [0u8; 64];
    if size < 64 || file.read_exact(&mut header).is_err() {
        return Some(format!("{size} bytes, too short for an ELF header"));
    }
    if &header[..4] != b"\x7fELF" {
        return Some("not an ELF file (no \\x7fELF magic)".into());
    }
    if header[4] != 2 || header[5] != 1 {
        return Some(format!(
            "not a 64-bit little-endian ELF file (class {}, data {}); this machine is {host_name}",
            header[4], header[5]
        ));
    }
    let kind = u16_at(&header, 16);
    if kind != ET_DYN {
        return Some(format!("ELF type {kind}, not a shared object (ET_DYN)"));
    }
    let machine = u16_at(&header, 18);
    if machine != host {
        return Some(format!(
            "built for {}, this machine is {host_name}",
            machine_name(machine)
        ));
    }
    let phoff = u64_at(&header, 32);
    let shoff = u64_at(&header, 40);
    let phentsize = u64::from(u16_at(&header, 54));
    let phnum = u64::from(u16_at(&header, 56));
    let shentsize = u64::from(u16_at(&header, 58));
    let shnum = u64::from(u16_at(&header, 60));
    let inside = |offset: u64, len: u64| offset.checked_add(len).is_some_and(|end| end <= size);
    let truncated = |what: &str, end: u128| {
        format!("truncated: {size} bytes, but its {what} ends at byte {end}")
    };
    let table = phentsize * phnum;
    if !inside(phoff, table) {
        return Some(truncated(
            "program header table",
            u128::from(phoff) + u128::from(table),
        ));
    }
    if shnum > 0 && !inside(shoff, shentsize * shnum) {
        return Some(truncated(
            "section header table",
            u128::from(shoff) + u128::from(shentsize * shnum),
        ));
    }
    if phentsize < 56 {
        return (phnum > 0).then(|| format!("program header entries of {phentsize} bytes"));
    }
    let mut headers = vec![0u8; table as usize];
    use std::io::Seek;
    if file.seek(std::io::SeekFrom::Start(phoff)).is_err() || file.read_exact(&mut headers).is_err()
    {
        return Some("cannot read its program headers".into());
    }
    for ph in headers.chunks_exact(phentsize as usize) {
        if u32_at(ph, 0) == PT_LOAD {
            let (offset, filesz) = (u64_at(ph, 8), u64_at(ph, 32));
            if !inside(offset, filesz) {
                return Some(truncated(
                    "loadable segment",
                    u128::from(offset) + u128::from(filesz),
                ));
            }
        }
    }
    None
}

#[cfg(all(
    test,
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
mod tests {
    use super::*;

    /// This test binary itself is an ELF executable of the host, fine except for its type;
    /// a shared library of the toolchain's is fine.
    #[test]
    fn truncated_and_foreign_libraries_are_named() {
        let dir = std::env::temp_dir().join(format!("fmi2-elf-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        // An executable of this build, turned into a "shared object".
        let mut lib = exe.clone();
        lib[16..18].copy_from_slice(&ET_DYN.to_le_bytes());
        let ok = dir.join("ok.so");
        std::fs::write(&ok, &lib).unwrap();
        assert_eq!(problem(&ok), None);
        let cut = dir.join("cut.so");
        std::fs::write(&cut, &lib[..lib.len() / 2]).unwrap();
        assert!(
            problem(&cut).unwrap().starts_with("truncated"),
            "{:?}",
            problem(&cut)
        );
        let mut foreign = lib.clone();
        foreign[18..20].copy_from_slice(
            &(if host_machine().unwrap().0 == 62 {
                183u16
            } else {
                62u16
            })
            .to_le_bytes(),
        );
        let other = dir.join("other.so");
        std::fs::write(&other, &foreign).unwrap();
        assert!(
            problem(&other).unwrap().contains("built for"),
            "{:?}",
            problem(&other)
        );
        let text = dir.join("text.so");
        std::fs::write(&text, vec![b'x'; 100]).unwrap();
        assert!(problem(&text).unwrap().contains("not an ELF"));
        std::fs::write(&text, b"tiny").unwrap();
        assert!(problem(&text).unwrap().contains("too short"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
