//! The FMI 2.0 logger callback: `fmi2CallbackLogger` is variadic, which stable Rust cannot
//! define, so it is defined with a fixed sixth argument (see [`crate::fmi2`] for why that is
//! sound) and every line goes to the instance's [`LogSink`].

use std::ffi::{c_char, c_int};

use legsim_fmi2_types::{fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2String};

use crate::log::{LogLine, LogSink, c_text, status_from_raw};

/// The message of a printf-style call: `arg0` for the format `"%s"`, otherwise the format
/// itself (see the module documentation of [`crate::fmi2`] for why).
///
/// # Safety
/// As for [`c_text`] for `format`; `arg0` is read only when the format is `"%s"`, in which case
/// the FMU passed a string there.
unsafe fn message_text(format: *const c_char, arg0: *const c_char) -> String {
    // SAFETY: per this function's contract.
    let format_text = unsafe { c_text(format) };
    if format_text == "%s" {
        // SAFETY: the format promises one string argument, which sits in arg0's place.
        return unsafe { c_text(arg0) };
    }
    if format_text.contains('%') && !format_text.contains("%%") {
        format!("{format_text} [printf arguments not expanded by the master]")
    } else {
        format_text.replace("%%", "%")
    }
}

/// The callback, with a fixed sixth argument in place of C's `...`.
unsafe extern "C" fn log_callback(
    env: fmi2ComponentEnvironment,
    _instance_name: fmi2String,
    status: c_int,
    category: fmi2String,
    format: fmi2String,
    arg0: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the importer sets `componentEnvironment` to a live `LogSink` that outlives the
    // instance; the FMU passes it back unchanged. Strings are valid for the call's duration.
    let (sink, line) = unsafe {
        let sink = &*(env as *const LogSink);
        let line = LogLine {
            status: status_from_raw(status),
            category: c_text(category),
            message: message_text(format, arg0),
        };
        (sink, line)
    };
    sink.push_from_callback(line);
}

/// The callback as the variadic C type the standard declares.
pub(super) fn logger_callback() -> fmi2CallbackLogger {
    type Fixed = unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        c_int,
        fmi2String,
        fmi2String,
        *const c_char,
    );
    let fixed: Fixed = log_callback;
    // SAFETY: both are `extern "C"` function pointers of the same size. Calling the fixed
    // function through the variadic type is sound on the SysV x86-64 and AArch64 Linux ABIs for
    // the first pointer argument (see the module docs); `fmi2Status` is a C int enum.
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                legsim_fmi2_types::fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(fixed)
    })
}
