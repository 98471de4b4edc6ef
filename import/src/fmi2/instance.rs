//! One instantiated co-simulation slave behind a safe API.

use std::ffi::{CStr, CString, c_int, c_void};
use std::path::Path;
use std::ptr::NonNull;
use std::sync::Arc;

use legsim_fmi2_types::{
    fmi2Boolean, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2False, fmi2Status,
    fmi2StatusKind, fmi2String, fmi2True, fmi2Type, fmi2ValueReference,
};

use legsim_model::Status;

use super::callback::logger_callback;
use super::library::{Library, null_state};
use crate::calls::{Component, InstanceOptions};
use crate::error::{CallError, ImportError, c_string};
use crate::log::{LogLine, LogSink, status_from_raw};

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn allocate_memory(n: usize, size: usize) -> *mut c_void {
    // SAFETY: C's calloc accepts any sizes and returns null on failure, as the standard expects.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn free_memory(p: *mut c_void) {
    // SAFETY: the FMU frees only memory it obtained from `allocate_memory` (or null).
    unsafe { free(p) }
}

/// The heap block the FMU holds pointers into: the callback table (FMI 2.0 lets the FMU keep
/// the pointer given to `fmi2Instantiate`) and the log sink it points back at.
struct Environment {
    callbacks: fmi2CallbackFunctions,
    sink: LogSink,
}

/// A saved FMU state (`fmi2GetFMUstate`), released with its instance or by
/// [`Instance::free_state`].
pub struct SavedState {
    ptr: fmi2FMUstate,
}

/// One FMU instance. Freed (`fmi2FreeInstance`) on drop unless it reported `fmi2Fatal`.
pub struct Instance {
    library: Arc<Library>,
    component: NonNull<c_void>,
    // Boxed so its address is stable for the FMU's whole life; dropped after the free.
    environment: Box<Environment>,
    name: String,
    time: f64,
    fatal: bool,
    states: Vec<fmi2FMUstate>,
    /// The `fmi2String` array of the last String call and the NUL-terminated texts of the
    /// last `fmi2SetString`: reused, so String calls allocate only when they grow.
    string_pointers: Vec<fmi2String>,
    string_bytes: Vec<u8>,
    /// Set when the FMU answered an `fmi2Discard` of `fmi2DoStep` with `fmi2Terminated`: the
    /// time its outputs are at (`fmi2LastSuccessfulTime`).
    ended: Option<f64>,
}

// The standard allows an instance to be used from another thread as long as calls are not
// concurrent; `&mut self` on every call guarantees that.
unsafe impl Send for Instance {}

/// A file: URI for the resources directory, as `fmi2Instantiate` expects.
fn file_uri(dir: &Path) -> String {
    let mut uri = String::from("file://");
    for byte in dir.to_string_lossy().bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                uri.push(byte as char)
            }
            _ => uri.push_str(&format!("%{byte:02X}")),
        }
    }
    if !uri.ends_with('/') {
        uri.push('/');
    }
    uri
}

impl Instance {
    /// `fmi2Instantiate` as a Co-Simulation slave.
    pub fn instantiate(
        library: Arc<Library>,
        name: &str,
        guid: &str,
        resources: Option<&Path>,
        options: &InstanceOptions,
    ) -> Result<Instance, ImportError> {
        let mut environment = Box::new(Environment {
            callbacks: fmi2CallbackFunctions {
                logger: logger_callback(),
                allocateMemory: Some(allocate_memory),
                freeMemory: Some(free_memory),
                stepFinished: None,
                componentEnvironment: std::ptr::null_mut(),
            },
            sink: LogSink::new(options.echo_log),
        });
        environment.callbacks.componentEnvironment = environment.sink.as_environment();
        let c_name = c_string("instance name", name)?;
        let c_guid = c_string("GUID", guid)?;
        let c_resources = resources.map(|r| c_string("resource location", &file_uri(r)));
        let c_resources = c_resources.transpose()?;
        let resources_ptr = c_resources
            .as_ref()
            .map_or(std::ptr::null(), |r| r.as_ptr());
        let flag = |b: bool| if b { fmi2True } else { fmi2False };
        // SAFETY: all strings are NUL-terminated and live across the call; the callback table
        // lives in `environment`, which outlives the instance (it is dropped after the free).
        let component: fmi2Component = unsafe {
            (library.functions.instantiate)(
                c_name.as_ptr(),
                fmi2Type::fmi2CoSimulation as c_int,
                c_guid.as_ptr(),
                resources_ptr,
                &environment.callbacks,
                fmi2False,
                flag(options.logging_on),
            )
        };
        let Some(component) = NonNull::new(component) else {
            return Err(CallError::refused(
                name,
                "fmi2Instantiate",
                0.0,
                "returned a null component (wrong GUID or resources?)",
            )
            .with_log(environment.sink.recent())
            .into());
        };
        Ok(Instance {
            library,
            component,
            environment,
            name: name.to_string(),
            time: 0.0,
            fatal: false,
            states: Vec::new(),
            string_pointers: Vec::new(),
            string_bytes: Vec::new(),
            ended: None,
        })
    }

    /// The simulation time of the last communication point the master reached.
    pub fn time(&self) -> f64 {
        self.time
    }

    fn raw(&self) -> fmi2Component {
        self.component.as_ptr()
    }

    /// Turns a returned status into `Ok(status)` or the error report. Only allocates on error.
    #[inline]
    fn check(
        &mut self,
        function: &'static str,
        raw: c_int,
        discard_is_error: bool,
    ) -> Result<Status, CallError> {
        match raw {
            0 => Ok(Status::Ok),
            1 => Ok(Status::Warning),
            2 if !discard_is_error => Ok(Status::Discard),
            _ => Err(self.failed(function, raw)),
        }
    }

    /// The error report of a call that returned `raw` (not OK or Warning); latches fmi2Fatal.
    #[cold]
    #[inline(never)]
    fn failed(&mut self, function: &'static str, raw: c_int) -> CallError {
        let status = status_from_raw(raw);
        if status == Some(Status::Fatal) {
            self.fatal = true;
        }
        CallError {
            instance: self.name.clone(),
            function,
            time: self.time,
            status,
            raw_status: raw,
            log: self.recent_log(),
            note: None,
        }
    }

    #[inline]
    fn ensure_alive(&self, function: &'static str) -> Result<(), CallError> {
        if self.fatal {
            return Err(self.dead(function));
        }
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn dead(&self, function: &'static str) -> CallError {
        CallError {
            instance: self.name.clone(),
            function,
            time: self.time,
            status: Some(Status::Fatal),
            raw_status: 4,
            log: self.recent_log(),
            note: Some("not called: the instance reported fmi2Fatal earlier".into()),
        }
    }

    /// `fmi2SetDebugLogging` with the given categories (empty: all of them).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), CallError> {
        self.ensure_alive("fmi2SetDebugLogging")?;
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let pointers: Vec<_> = owned.iter().map(|c| c.as_ptr()).collect();
        let flag = if on { fmi2True } else { fmi2False };
        // SAFETY: `pointers` holds `len` valid C strings alive across the call.
        let raw = unsafe {
            (self.library.functions.set_debug_logging)(
                self.raw(),
                flag,
                pointers.len(),
                pointers.as_ptr(),
            )
        };
        self.check("fmi2SetDebugLogging", raw, true).map(|_| ())
    }

    fn call_simple(
        &mut self,
        function: &'static str,
        f: super::library::StatusFn,
    ) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        // SAFETY: a function of the standard taking only the live component.
        let raw = unsafe { f(self.raw()) };
        self.check(function, raw, true).map(|_| ())
    }

    /// `fmi2Reset`: back to the state after instantiation.
    pub fn reset(&mut self) -> Result<(), CallError> {
        let f = self.library.functions.reset;
        self.call_simple("fmi2Reset", f)
    }

    #[inline]
    fn check_lengths(
        &self,
        function: &'static str,
        vrs: usize,
        values: usize,
    ) -> Result<(), CallError> {
        if vrs == values {
            return Ok(());
        }
        Err(self.length_mismatch(function, vrs, values))
    }

    #[cold]
    #[inline(never)]
    fn length_mismatch(&self, function: &'static str, vrs: usize, values: usize) -> CallError {
        CallError::refused(
            self.name.as_str(),
            function,
            self.time,
            format!("not called: {vrs} value references but {values} values"),
        )
    }

    /// One fmi2Get{Real,Integer,Boolean} call: `T` is the C value type of `get`.
    fn get_values<T>(
        &mut self,
        function: &'static str,
        get: unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> c_int,
        vrs: &[fmi2ValueReference],
        values: &mut [T],
    ) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        self.check_lengths(function, vrs.len(), values.len())?;
        // SAFETY: both buffers have `vrs.len()` elements and `get` was resolved from the
        // FMU's binary as the function named `function`, whose C value type is `T`.
        let raw = unsafe { get(self.raw(), vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check(function, raw, true).map(|_| ())
    }

    /// One fmi2Set{Real,Integer,Boolean} call: `T` is the C value type of `set`.
    fn set_values<T>(
        &mut self,
        function: &'static str,
        set: unsafe extern "C" fn(
            fmi2Component,
            *const fmi2ValueReference,
            usize,
            *const T,
        ) -> c_int,
        vrs: &[fmi2ValueReference],
        values: &[T],
    ) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        self.check_lengths(function, vrs.len(), values.len())?;
        // SAFETY: both buffers have `vrs.len()` elements and `set` was resolved from the
        // FMU's binary as the function named `function`, whose C value type is `T`.
        let raw = unsafe { set(self.raw(), vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(function, raw, true).map(|_| ())
    }

    /// The String function `f`, or the error for an FMU that does not export it.
    fn string_function<T>(&self, function: &'static str, f: Option<T>) -> Result<T, CallError> {
        self.ensure_alive(function)?;
        f.ok_or_else(|| self.bad_call(function, "not exported by this FMU".into()))
    }

    /// A call the importer refused or that returned something unusable.
    #[cold]
    fn bad_call(&self, function: &'static str, note: String) -> CallError {
        CallError::refused(self.name.as_str(), function, self.time, note)
            .with_log(self.recent_log())
    }

    fn do_step_checked(
        &mut self,
        time: f64,
        step: f64,
        discard_is_error: bool,
    ) -> Result<Status, CallError> {
        self.ensure_alive("fmi2DoStep")?;
        self.time = time;
        // SAFETY: plain values; the component is live.
        let raw = unsafe { (self.library.functions.do_step)(self.raw(), time, step, fmi2True) };
        if raw == fmi2Status::fmi2Discard as c_int && self.asks_to_end() {
            self.ended = Some(self.last_successful_time().unwrap_or(time));
            return Ok(Status::Discard);
        }
        let status = self.check("fmi2DoStep", raw, discard_is_error)?;
        if status != Status::Discard {
            self.time = time + step;
        }
        Ok(status)
    }

    /// After an `fmi2Discard` of `fmi2DoStep`: whether `fmi2GetBooleanStatus(fmi2Terminated)`
    /// says the FMU ends the simulation (FMI 2.0, 4.2.3). An FMU without the function, or
    /// whose call fails, does not.
    fn asks_to_end(&mut self) -> bool {
        let Some(f) = self.library.functions.get_boolean_status else {
            return false;
        };
        let mut terminated: fmi2Boolean = fmi2False;
        // SAFETY: a status kind and one writable fmi2Boolean; the component is live.
        let raw = unsafe {
            f(
                self.raw(),
                fmi2StatusKind::fmi2Terminated as c_int,
                &mut terminated,
            )
        };
        raw == fmi2Status::fmi2OK as c_int && terminated != fmi2False
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`, if the FMU answers it.
    fn last_successful_time(&mut self) -> Option<f64> {
        let f = self.library.functions.get_real_status?;
        let mut time = f64::NAN;
        // SAFETY: a status kind and one writable fmi2Real; the component is live.
        let raw = unsafe {
            f(
                self.raw(),
                fmi2StatusKind::fmi2LastSuccessfulTime as c_int,
                &mut time,
            )
        };
        (raw == fmi2Status::fmi2OK as c_int && time.is_finite()).then_some(time)
    }

    fn missing_state_function(&self, function: &'static str) -> CallError {
        CallError::refused(
            self.name.as_str(),
            function,
            self.time,
            "not exported by this FMU",
        )
    }

    /// `fmi2GetFMUstate`: a new saved state.
    pub fn get_state(&mut self) -> Result<SavedState, CallError> {
        let mut state = null_state();
        // SAFETY: null asks the FMU for a new state.
        unsafe { self.get_fmu_state(&mut state)? };
        self.states.push(state);
        Ok(SavedState { ptr: state })
    }

    /// One `fmi2GetFMUstate` call on `*state`.
    ///
    /// # Safety
    /// `*state` is null or a live state this instance produced.
    unsafe fn get_fmu_state(&mut self, state: &mut fmi2FMUstate) -> Result<(), CallError> {
        self.ensure_alive("fmi2GetFMUstate")?;
        let f = self
            .library
            .functions
            .get_fmu_state
            .ok_or_else(|| self.missing_state_function("fmi2GetFMUstate"))?;
        // SAFETY: `state` is a valid out pointer, and `*state` is null or one of this
        // instance's live states (the caller's guarantee), as the standard requires on entry.
        let raw = unsafe { f(self.raw(), state) };
        self.check("fmi2GetFMUstate", raw, true).map(|_| ())
    }

    /// `fmi2GetFMUstate` into a state saved earlier from this instance. FMI 2.0 (2.1.8) lets
    /// the FMU overwrite a state it returned before instead of allocating a new one (our slave
    /// layer reuses the box); an FMU may still hand back another pointer, which then replaces
    /// the old one here and in the instance's list of states to free.
    pub fn update_state(&mut self, state: &mut SavedState) -> Result<(), CallError> {
        self.ensure_alive("fmi2GetFMUstate")?;
        let Some(position) = self.states.iter().position(|s| *s == state.ptr) else {
            return Err(self.foreign_state("fmi2GetFMUstate"));
        };
        let mut ptr = state.ptr;
        // SAFETY: `ptr` is a live state this instance produced (it is in `self.states`).
        unsafe { self.get_fmu_state(&mut ptr)? };
        self.states[position] = ptr;
        state.ptr = ptr;
        Ok(())
    }

    #[cold]
    #[inline(never)]
    fn foreign_state(&self, function: &'static str) -> CallError {
        CallError {
            note: Some("not called: the state belongs to another instance or was freed".into()),
            ..self.missing_state_function(function)
        }
    }

    /// `fmi2SetFMUstate`: restores a state saved from this instance.
    pub fn set_state(&mut self, state: &SavedState) -> Result<(), CallError> {
        self.ensure_alive("fmi2SetFMUstate")?;
        let f = self
            .library
            .functions
            .set_fmu_state
            .ok_or_else(|| self.missing_state_function("fmi2SetFMUstate"))?;
        if !self.states.contains(&state.ptr) {
            return Err(self.foreign_state("fmi2SetFMUstate"));
        }
        // SAFETY: the state was produced by this instance and is not yet freed.
        let raw = unsafe { f(self.raw(), state.ptr) };
        self.check("fmi2SetFMUstate", raw, true).map(|_| ())
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_state(&mut self, state: SavedState) -> Result<(), CallError> {
        let Some(position) = self.states.iter().position(|s| *s == state.ptr) else {
            return Ok(());
        };
        self.states.swap_remove(position);
        self.free_raw_state(state.ptr)
    }

    fn free_raw_state(&mut self, mut state: fmi2FMUstate) -> Result<(), CallError> {
        self.ensure_alive("fmi2FreeFMUstate")?;
        let f = self
            .library
            .functions
            .free_fmu_state
            .ok_or_else(|| self.missing_state_function("fmi2FreeFMUstate"))?;
        // SAFETY: the state was produced by this instance and is freed exactly once.
        let raw = unsafe { f(self.raw(), &mut state) };
        self.check("fmi2FreeFMUstate", raw, true).map(|_| ())
    }
}

impl Component for Instance {
    fn name(&self) -> &str {
        &self.name
    }

    /// The instance's recent log lines, oldest first.
    fn recent_log(&self) -> Vec<LogLine> {
        self.environment.sink.recent()
    }

    /// `fmi2SetupExperiment` (no tolerance).
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.ensure_alive("fmi2SetupExperiment")?;
        self.time = start;
        let (defined, stop) = match stop {
            Some(s) => (fmi2True, s),
            None => (fmi2False, 0.0),
        };
        // SAFETY: plain values; the component is live.
        let raw = unsafe {
            (self.library.functions.setup_experiment)(
                self.raw(),
                fmi2False,
                0.0,
                start,
                defined,
                stop,
            )
        };
        self.check("fmi2SetupExperiment", raw, true).map(|_| ())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        let f = self.library.functions.enter_initialization_mode;
        self.call_simple("fmi2EnterInitializationMode", f)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        let f = self.library.functions.exit_initialization_mode;
        self.call_simple("fmi2ExitInitializationMode", f)
    }

    fn terminate(&mut self) -> Result<(), CallError> {
        let f = self.library.functions.terminate;
        self.call_simple("fmi2Terminate", f)
    }

    fn get_real(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &mut [f64],
    ) -> Result<(), CallError> {
        let f = self.library.functions.get_real;
        self.get_values("fmi2GetReal", f, vrs, values)
    }

    fn set_real(&mut self, vrs: &[fmi2ValueReference], values: &[f64]) -> Result<(), CallError> {
        let f = self.library.functions.set_real;
        self.set_values("fmi2SetReal", f, vrs, values)
    }

    fn get_integer(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &mut [i32],
    ) -> Result<(), CallError> {
        let f = self.library.functions.get_integer;
        self.get_values("fmi2GetInteger", f, vrs, values)
    }

    fn set_integer(&mut self, vrs: &[fmi2ValueReference], values: &[i32]) -> Result<(), CallError> {
        let f = self.library.functions.set_integer;
        self.set_values("fmi2SetInteger", f, vrs, values)
    }

    /// `fmi2GetBoolean`; values are fmi2Boolean (0 false, non-zero true).
    fn get_boolean(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &mut [i32],
    ) -> Result<(), CallError> {
        let f = self.library.functions.get_boolean;
        self.get_values("fmi2GetBoolean", f, vrs, values)
    }

    fn set_boolean(&mut self, vrs: &[fmi2ValueReference], values: &[i32]) -> Result<(), CallError> {
        let f = self.library.functions.set_boolean;
        self.set_values("fmi2SetBoolean", f, vrs, values)
    }

    /// `fmi2GetString` into `values`: each is cleared and refilled, keeping its capacity (so
    /// reading into the same Strings again allocates only for a longer text). Text that is not
    /// UTF-8 is read with U+FFFD in place of the bad bytes; a null pointer is an error.
    fn get_string(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &mut [String],
    ) -> Result<(), CallError> {
        const F: &str = "fmi2GetString";
        let get = self.string_function(F, self.library.functions.get_string)?;
        self.check_lengths(F, vrs.len(), values.len())?;
        self.string_pointers.clear();
        self.string_pointers.resize(vrs.len(), std::ptr::null());
        // SAFETY: both arrays have `vrs.len()` elements; `get` is the binary's fmi2GetString.
        let raw = unsafe {
            get(
                self.raw(),
                vrs.as_ptr(),
                vrs.len(),
                self.string_pointers.as_mut_ptr(),
            )
        };
        self.check(F, raw, true)?;
        for (value, &p) in values.iter_mut().zip(&self.string_pointers) {
            if p.is_null() {
                return Err(self.bad_call(F, "the FMU returned a null string".into()));
            }
            // SAFETY: non-null; FMI 2.0 (2.1.7) guarantees a NUL-terminated string valid until
            // the next call on this instance, and it is copied before any other call.
            let text = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            value.clear();
            value.push_str(&text);
        }
        Ok(())
    }

    /// `fmi2SetString`: the texts are copied NUL-terminated into a buffer of the instance
    /// (reused). A text with a NUL byte is refused before the call (C would cut it there).
    fn set_string(
        &mut self,
        vrs: &[fmi2ValueReference],
        values: &[String],
    ) -> Result<(), CallError> {
        const F: &str = "fmi2SetString";
        let set = self.string_function(F, self.library.functions.set_string)?;
        self.check_lengths(F, vrs.len(), values.len())?;
        if let Some(i) = values.iter().position(|v| v.contains('\0')) {
            let note = format!("not called: the text for vr {} contains a NUL byte", vrs[i]);
            return Err(self.bad_call(F, note));
        }
        self.string_bytes.clear();
        for v in values {
            self.string_bytes.extend_from_slice(v.as_bytes());
            self.string_bytes.push(0);
        }
        // Pointers only once every text is in place (the buffer may move while it grows).
        self.string_pointers.clear();
        let mut offset = 0;
        for v in values {
            self.string_pointers
                .push(self.string_bytes[offset..].as_ptr().cast());
            offset += v.len() + 1;
        }
        // SAFETY: `vrs.len()` value references and as many pointers to NUL-terminated texts in
        // `string_bytes`, unchanged during the call; `set` is the binary's fmi2SetString.
        let raw = unsafe {
            set(
                self.raw(),
                vrs.as_ptr(),
                vrs.len(),
                self.string_pointers.as_ptr(),
            )
        };
        self.check(F, raw, true).map(|_| ())
    }

    /// `fmi2DoStep` from `time` by `step`; `fmi2Discard` is an error here (a fixed-step master
    /// cannot retry). See [`Instance::try_do_step`] to accept it.
    fn do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError> {
        self.do_step_checked(time, step, true)
    }

    /// `fmi2DoStep`, returning `Ok(Status::Discard)` when the FMU discards the step.
    fn try_do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError> {
        self.do_step_checked(time, step, false)
    }

    fn ended(&self) -> Option<f64> {
        self.ended
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.fatal {
            // After fmi2Fatal the standard allows no further call, not even the free: leak.
            return;
        }
        for state in std::mem::take(&mut self.states) {
            let _ = self.free_raw_state(state);
        }
        // SAFETY: the component is live and freed exactly once; `environment` (the callbacks
        // and log sink the FMU may still use inside the free) is dropped after this.
        unsafe { (self.library.functions.free_instance)(self.raw()) };
    }
}
