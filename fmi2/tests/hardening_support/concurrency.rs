//! 16 instances on 8 threads stepping at once give bit-identical results to a sequential run.

use std::sync::Barrier;

use legsim_fmi2::types::fmi2Status::*;
use legsim_fmi2::types::*;
use legsim_fmi2::{Causality, VarType};

use super::*;
use crate::*;

pub const INSTANCES: usize = 16;
pub const THREADS: usize = 8;

/// The bits of every Real output after every step of instance `i` driven by
/// `crate::input_signal`, `steps` steps long.
fn trajectory(i: usize, steps: usize, barrier: Option<&Barrier>) -> Vec<u64> {
    let rec = Recorder::default();
    let name = std::ffi::CString::new(format!("instance{i}")).unwrap();
    let c = instantiate_named(&rec, &name);
    assert!(!c.is_null());
    to_initialization_mode(c);
    // SAFETY: live instance.
    assert!(unsafe { fmi2ExitInitializationMode(c) } <= fmi2Warning);
    if let Some(b) = barrier {
        b.wait();
    }
    let inputs = vrs_where(Causality::Input, VarType::Real);
    let mut values = vec![0.0; inputs.len()];
    let h = step();
    let mut out = Vec::with_capacity(steps * 32);
    for n in 0..steps {
        let t = n as f64 * h;
        for (k, v) in values.iter_mut().enumerate() {
            *v = input_signal(i, k, t);
        }
        // SAFETY: arrays of equal length.
        let s = unsafe { fmi2SetReal(c, inputs.as_ptr(), inputs.len(), values.as_ptr()) };
        assert_eq!(s, fmi2OK, "{}", rec.dump());
        assert!(do_step(c, t, h) <= fmi2Warning, "{}", rec.dump());
        let (s, outputs) = real_outputs(c);
        assert!(s <= fmi2Warning);
        out.extend(outputs.iter().map(|v| v.to_bits()));
    }
    free(c);
    out
}

pub fn parallel_equals_sequential(steps: usize) {
    let sequential: Vec<Vec<u64>> = (0..INSTANCES).map(|i| trajectory(i, steps, None)).collect();
    let barrier = Barrier::new(THREADS);
    let parallel: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..THREADS)
            .map(|th| {
                let barrier = &barrier;
                scope.spawn(move || {
                    // Two instances per thread, interleaved step by step would need shared
                    // components across calls; instead each thread runs its two instances
                    // back to back while the other seven threads run theirs.
                    let per = INSTANCES / THREADS;
                    (0..per)
                        .map(|k| {
                            let i = th * per + k;
                            trajectory(i, steps, (k == 0).then_some(barrier))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("no thread panics"))
            .collect()
    });
    assert_eq!(parallel.len(), INSTANCES);
    for (i, (p, s)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(
            p == s,
            "instance {i}: parallel run differs from the sequential one"
        );
    }
    // The inputs differ per instance, so identical results would hide a mix-up.
    assert_ne!(sequential[0], sequential[1]);
}

/// All 16 live at once, stepped in lockstep from 8 threads (2 each), interleaving calls on
/// different instances as tightly as possible.
pub fn lockstep_equals_sequential(steps: usize) {
    struct Live(fmi2Component, Box<Recorder>);
    // SAFETY: an instance is used by one thread at a time (moved into it), as FMI requires.
    unsafe impl Send for Live {}
    let sequential: Vec<Vec<u64>> = (0..INSTANCES).map(|i| trajectory(i, steps, None)).collect();
    let mut live: Vec<Live> = (0..INSTANCES)
        .map(|i| {
            let rec = Box::new(Recorder::default());
            let name = std::ffi::CString::new(format!("live{i}")).unwrap();
            let c = instantiate_named(&rec, &name);
            to_initialization_mode(c);
            // SAFETY: live instance.
            assert!(unsafe { fmi2ExitInitializationMode(c) } <= fmi2Warning);
            Live(c, rec)
        })
        .collect();
    let barrier = Barrier::new(THREADS);
    let inputs = vrs_where(Causality::Input, VarType::Real);
    let results: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let mut handles = Vec::new();
        let mut rest = live.as_mut_slice();
        let mut first = 0;
        while !rest.is_empty() {
            let (mine, tail) = rest.split_at_mut(INSTANCES / THREADS);
            rest = tail;
            let (barrier, inputs) = (&barrier, &inputs);
            let base = first;
            first += mine.len();
            handles.push(scope.spawn(move || {
                let h = step();
                let mut out = vec![Vec::new(); mine.len()];
                let mut values = vec![0.0; inputs.len()];
                for n in 0..steps {
                    if n % 64 == 0 {
                        barrier.wait();
                    }
                    let t = n as f64 * h;
                    for (k, Live(c, _)) in mine.iter().enumerate() {
                        for (j, v) in values.iter_mut().enumerate() {
                            *v = input_signal(base + k, j, t);
                        }
                        // SAFETY: arrays of equal length, live instance owned by this thread.
                        let s = unsafe {
                            fmi2SetReal(*c, inputs.as_ptr(), inputs.len(), values.as_ptr())
                        };
                        assert_eq!(s, fmi2OK);
                        assert!(do_step(*c, t, h) <= fmi2Warning);
                        let (s, outputs) = real_outputs(*c);
                        assert!(s <= fmi2Warning);
                        out[k].extend(outputs.iter().map(|v| v.to_bits()));
                    }
                }
                out
            }));
        }
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("no thread panics"))
            .collect()
    });
    for (i, (p, s)) in results.iter().zip(&sequential).enumerate() {
        assert!(
            p == s,
            "instance {i}: lockstep run differs from the sequential one"
        );
    }
    for Live(c, _) in live {
        free(c);
    }
}
