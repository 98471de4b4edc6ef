//! `--protocol` of `legsim sweep` and `legsim tune`: the paper's treadmill protocol
//! (`legsim_demo::protocol`, the demo's) applied to the paper's treadmill by default, so that a
//! sweep point or a tuned set runs what the demo runs; `none` runs the system's own defaults.

use anyhow::Result;
use legsim_cosim::params::{ParamOverride, last_of};
use legsim_cosim::{Package, RunOptions};
use legsim_demo::protocol::{self, Protocol};

/// Which protocol a sweep or a tuning runs.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Choice {
    /// The paper's on the paper's treadmill (a `controller` and a `plant` of the shipped
    /// FMUs), the system's own otherwise.
    Auto,
    /// The paper's (the system must have the treadmill's `controller` and `plant`).
    Paper,
    /// The system's own defaults and the command's options only.
    None,
}

/// Applies the protocol `choice` resolves to on `system` to `base`: its parameters before the
/// command's `--param` (which win), its stop time and step unless given; says so on stderr,
/// naming every parameter and where it comes from.
pub fn apply(
    choice: Choice,
    package: &Package,
    base: &mut RunOptions,
    command: &str,
) -> Result<()> {
    let treadmill = protocol::is_treadmill(&package.structure);
    let paper = match choice {
        Choice::Auto => treadmill,
        Choice::Paper if !treadmill => anyhow::bail!(
            "--protocol paper: the system has no `controller` (ImpedanceController.fmu) and \
             `plant` (ProsthesisPlant.fmu) for the paper's parameters"
        ),
        Choice::Paper => true,
        Choice::None => false,
    };
    if !paper {
        return Ok(());
    }
    let p = Protocol::PAPER;
    // The demo's default subject, the neuromuscular amputee, walks only with the gains adapted
    // to each paper set (first exposure falls within 3 s), which a sweep or a tuning over the
    // controller's parameters has not: they run the prescribed limb (not treadmill.ssp's
    // subject adapted to set B) unless the user names a subject, whose parameters then follow
    // the demo's.
    let named_subject = last_of(&base.params, "plant", "subject").is_some();
    let mut params = if named_subject {
        legsim_demo::simulate::subject_params(&base.params)
    } else {
        let prescribed = [ParamOverride::new("plant.subject", 0)];
        let mut params = prescribed.to_vec();
        params.extend(legsim_demo::simulate::subject_params(&prescribed));
        params
    };
    let applied = p.params();
    params.extend(applied.iter().map(|a| a.assignment.clone()));
    params.extend(base.params.iter().cloned());
    base.params = params;
    base.stop_time = base.stop_time.or(Some(p.stop_time()));
    base.step = base.step.or(Some(p.step()));
    eprintln!(
        "legsim {command}: the paper's protocol, as legsim demo runs it (--protocol none for the \
         system's own): stop time {} s, step {} s, and before the command's own parameters:",
        base.stop_time.unwrap_or_default(),
        base.step.unwrap_or_default()
    );
    for a in &applied {
        eprintln!("  {}   ({})", a.assignment, a.source);
    }
    if !named_subject {
        eprintln!(
            "  plant.subject=0 and the plant's own substep: the prescribed limb, not \
             treadmill.ssp's subject adapted to set B (the neuromuscular subject walks only with \
             gains adapted to each paper set; plant.subject=2 runs its first exposure)"
        );
    }
    Ok(())
}
