//! Loading an FMU binary, the same for both versions: the look before `dlopen` (a truncated
//! or foreign library is refused with a message instead of crashing the master), `dlopen`
//! itself, and resolving the standard's functions.

use std::path::Path;

use crate::error::ImportError;

/// Opens the shared library at `path` after [`crate::elf::problem`] found nothing wrong.
pub(crate) fn open(path: &Path) -> Result<libloading::Library, ImportError> {
    if let Some(problem) = crate::elf::problem(path) {
        return Err(ImportError::Binary {
            path: path.to_path_buf(),
            problem,
        });
    }
    // SAFETY: loading runs the library's initialisers; an FMU binary is trusted code by the
    // nature of co-simulation (the master executes it anyway).
    unsafe { libloading::Library::new(path) }.map_err(|source| ImportError::Load {
        path: path.to_path_buf(),
        source,
    })
}

/// Resolves one symbol as a function pointer of type `T`; a missing one is
/// [`ImportError::MissingSymbol`].
///
/// # Safety
/// `T` must be the correct `extern "C"` function pointer type for `name` in the standard the
/// binary implements, and the pointer may be used only while `library` stays loaded.
pub(crate) unsafe fn symbol<T: Copy>(
    library: &libloading::Library,
    path: &Path,
    name: &'static str,
) -> Result<T, ImportError> {
    // SAFETY: the caller guarantees the type; the pointer is copied out and used only while
    // `library` stays loaded (it lives in the same backend `Library`).
    unsafe { library.get::<T>(name.as_bytes()) }
        .map(|s| *s)
        .map_err(|_| ImportError::MissingSymbol {
            path: path.to_path_buf(),
            symbol: name,
        })
}

/// Resolves an optional symbol: `None` when absent.
///
/// # Safety
/// As for [`symbol`].
pub(crate) unsafe fn optional_symbol<T: Copy>(
    library: &libloading::Library,
    name: &'static str,
) -> Option<T> {
    // SAFETY: as for `symbol`.
    unsafe { library.get::<T>(name.as_bytes()) }
        .ok()
        .map(|s| *s)
}
