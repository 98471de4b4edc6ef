//! Test support shared by the project's crates, so that their tests need no `unsafe` of their
//! own: a counting allocator and a recording FMI logger.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Per thread, so the test harness's other threads do not count.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// A global allocator that forwards to the system allocator and counts, per thread, every
/// allocation and reallocation. Install it in a test binary with
/// `#[global_allocator] static A: legsim_fmi2::testing::CountingAllocator = legsim_fmi2::testing::CountingAllocator;`
/// and compare [`allocations`] before and after the code under test.
pub struct CountingAllocator;

// SAFETY: every method forwards unchanged to `System`, which upholds the GlobalAlloc contract;
// the counter is a thread-local Cell that never allocates (const-initialised).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded unchanged; the caller upholds alloc's contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded unchanged; the caller upholds alloc_zeroed's contract.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged; ptr was allocated by System with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded unchanged; the caller upholds realloc's contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

fn count() {
    // try_with: during thread teardown the counter may be gone; then nothing is counted.
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// Allocations made so far on this thread (meaningful with [`CountingAllocator`] installed).
pub fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[cfg(any(
    target_arch = "x86_64",
    all(target_os = "linux", target_arch = "aarch64")
))]
pub use log_recorder::*;

/// A logger for tests that drive an FMU through the C ABI: [`LogRecorder`] keeps what the FMU
/// logged, [`callbacks`] passes it as `componentEnvironment`.
///
/// Stable Rust cannot define a C-variadic function, so the logger takes the one variadic
/// argument the legsim layer passes (the message for its `"%s"` format) as a fixed sixth
/// parameter. On x86-64 (System V: Linux, macOS; and Windows x64, where a sixth argument goes
/// to the same stack slot fixed or variadic) and on AArch64 Linux (AAPCS64) a variadic call with
/// one pointer argument passes it exactly like a fixed sixth pointer argument, so the transmute
/// in [`as_variadic`] is sound there and only there; the module exists only on those targets.
/// Apple's arm64 ABI passes variadic arguments on the stack, so not on aarch64 macOS.
#[cfg(any(
    target_arch = "x86_64",
    all(target_os = "linux", target_arch = "aarch64")
))]
mod log_recorder {
    use std::ffi::{CStr, c_char, c_int, c_void};
    use std::sync::{Mutex, MutexGuard};

    use crate::types::fmi2Status::fmi2Error;
    use crate::types::*;

    /// One call of the logger.
    #[derive(Debug, Clone)]
    pub struct LogRecord {
        pub instance: String,
        pub status: c_int,
        pub category: String,
        pub format: String,
        pub message: String,
    }

    /// What the logger received, the first `capacity` calls (a fuzzer bounds its memory).
    pub struct LogRecorder {
        records: Mutex<Vec<LogRecord>>,
        capacity: usize,
    }

    impl Default for LogRecorder {
        fn default() -> Self {
            LogRecorder::with_capacity(usize::MAX)
        }
    }

    impl LogRecorder {
        pub fn with_capacity(capacity: usize) -> Self {
            LogRecorder {
                records: Mutex::new(Vec::new()),
                capacity,
            }
        }

        /// The records; a panic of another thread while it held them does not hide them.
        pub fn lock(&self) -> MutexGuard<'_, Vec<LogRecord>> {
            self.records.lock().unwrap_or_else(|e| e.into_inner())
        }

        pub fn messages(&self) -> Vec<LogRecord> {
            self.lock().clone()
        }

        pub fn contains(&self, text: &str) -> bool {
            self.lock().iter().any(|r| r.message.contains(text))
        }

        /// Whether an `fmi2Error` line contains `text`.
        pub fn error_contains(&self, text: &str) -> bool {
            self.lock()
                .iter()
                .any(|r| r.status == fmi2Error as c_int && r.message.contains(text))
        }

        pub fn clear(&self) {
            self.lock().clear();
        }

        /// `[status] message` lines, for assertion messages.
        pub fn dump(&self) -> String {
            self.lock()
                .iter()
                .map(|r| format!("[{}] {}", r.status, r.message))
                .collect::<Vec<_>>()
                .join("\n")
        }
    }

    fn text(p: *const c_char) -> String {
        if p.is_null() {
            return "(null)".into();
        }
        // SAFETY: the layer passes NUL-terminated strings.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }

    /// The logger of [`callbacks`]: see the module documentation for the fixed sixth parameter.
    unsafe extern "C" fn record(
        env: fmi2ComponentEnvironment,
        instance: fmi2String,
        status: c_int,
        category: fmi2String,
        format: fmi2String,
        message: fmi2String,
    ) {
        // SAFETY: env is the &LogRecorder passed as componentEnvironment by `callbacks`; the
        // caller keeps it alive as long as the instance.
        let recorder = unsafe { &*env.cast::<LogRecorder>() };
        let mut records = recorder.lock();
        if records.len() < recorder.capacity {
            records.push(LogRecord {
                instance: text(instance),
                status,
                category: text(category),
                format: text(format),
                message: text(message),
            });
        }
    }

    /// A logger taking the one variadic argument of the layer's `"%s"` calls as a fixed
    /// parameter.
    pub type FixedLogger = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        c_int,
        fmi2String,
        fmi2String,
        fmi2String,
    );

    type VariadicLogger = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    );

    /// `fixed` as the standard's variadic logger type (see the module documentation).
    pub fn as_variadic(fixed: FixedLogger) -> VariadicLogger {
        // SAFETY: on the targets this module is compiled for, a variadic call with one pointer
        // argument is passed exactly like this fixed signature, and the legsim layer always
        // passes exactly one (the message for "%s"); fmi2Status is a C enum, i.e. an int.
        unsafe { std::mem::transmute::<FixedLogger, VariadicLogger>(fixed) }
    }

    /// Callbacks that log into `recorder`, which must outlive every instance made with them.
    pub fn callbacks(recorder: &LogRecorder) -> fmi2CallbackFunctions {
        fmi2CallbackFunctions {
            logger: Some(as_variadic(record)),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::from_ref(recorder).cast_mut().cast::<c_void>(),
        }
    }
}
