//! One FMI 3.0 Co-Simulation instance behind a safe API, and the logger callback that feeds
//! its [`LogSink`].

use std::ffi::{CStr, c_char, c_int, c_void};
use std::path::Path;
use std::ptr::NonNull;
use std::sync::Arc;

use legsim_model::Status;

use super::library::{GetFn, Library, SetFn, StatusFn};
use crate::calls::Component;
use crate::error::{CallError, ImportError, c_string};
use crate::log::{LogLine, LogSink, c_text, status_from_raw};
use crate::values::Values;

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: the importer passes a live `LogSink` as instanceEnvironment, which outlives the
    // instance; the strings are valid for the duration of the call.
    let (sink, line) = unsafe {
        (
            &*(env as *const LogSink),
            LogLine {
                status: status_from_raw(status),
                category: c_text(category),
                message: c_text(message),
            },
        )
    };
    sink.push_from_callback(line);
}

/// One FMI 3.0 Co-Simulation instance. Freed (`fmi3FreeInstance`) on drop unless it reported
/// `fmi3Fatal`.
pub struct Instance {
    library: Arc<Library>,
    raw: NonNull<c_void>,
    // Boxed so its address is stable for the FMU's whole life; dropped after the free.
    sink: Box<LogSink>,
    name: String,
    time: f64,
    start: f64,
    stop: Option<f64>,
    fatal: bool,
    /// fmi3Boolean (C bool) buffer for the master's i32 booleans; grows once, then reused.
    booleans: Vec<bool>,
    /// The fmi3String array of the last String call and the NUL-terminated texts of the last
    /// fmi3SetString: reused, so String calls allocate only when they grow.
    string_pointers: Vec<*const c_char>,
    string_bytes: Vec<u8>,
    /// Set when `fmi3DoStep` returned `terminateSimulation`: the step's end, where the outputs
    /// are.
    ended: Option<f64>,
}

// The standard allows an instance to be used from another thread as long as calls are not
// concurrent; `&mut self` on every call guarantees that.
unsafe impl Send for Instance {}

impl Instance {
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return).
    pub fn instantiate(
        library: Arc<Library>,
        name: &str,
        token: &str,
        resources: Option<&Path>,
        logging_on: bool,
        echo_log: bool,
    ) -> Result<Instance, ImportError> {
        let sink = Box::new(LogSink::new(echo_log));
        let c_name = c_string("instance name", name)?;
        let c_token = c_string("instantiation token", token)?;
        // FMI 3.0: the resource path is a native path ending in a separator.
        let c_resources = resources
            .map(|r| {
                let mut text = r.to_string_lossy().into_owned();
                if !text.ends_with('/') {
                    text.push('/');
                }
                c_string("resource path", &text)
            })
            .transpose()?;
        let resources_ptr = c_resources
            .as_ref()
            .map_or(std::ptr::null(), |r| r.as_ptr());
        let env = sink.as_environment();
        // SAFETY: all strings are NUL-terminated and live across the call; `env` points at the
        // boxed sink, which outlives the instance (dropped after the free).
        let raw = unsafe {
            (library.instantiate)(
                c_name.as_ptr(),
                c_token.as_ptr(),
                resources_ptr,
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(log_message),
                None,
            )
        };
        let Some(raw) = NonNull::new(raw) else {
            return Err(CallError::refused(
                name,
                "fmi3InstantiateCoSimulation",
                0.0,
                "returned null (wrong instantiation token or resources?)",
            )
            .with_log(sink.recent())
            .into());
        };
        Ok(Instance {
            library,
            raw,
            sink,
            name: name.to_string(),
            time: 0.0,
            start: 0.0,
            stop: None,
            fatal: false,
            booleans: Vec::new(),
            string_pointers: Vec::new(),
            string_bytes: Vec::new(),
            ended: None,
        })
    }

    /// The simulation time of the instance: the start, then the end of the last step.
    pub fn time(&self) -> f64 {
        self.time
    }

    fn error(&self, function: &'static str, raw: c_int, note: Option<String>) -> CallError {
        CallError {
            instance: self.name.clone(),
            function,
            time: self.time,
            status: status_from_raw(raw),
            raw_status: raw,
            log: self.recent_log(),
            note,
        }
    }

    /// A call the importer refused, or whose result it cannot use, with the recent log.
    #[cold]
    fn refused(&self, function: &'static str, note: impl Into<String>) -> CallError {
        CallError::refused(self.name.as_str(), function, self.time, note)
            .with_log(self.recent_log())
    }

    /// `Ok(status)` for OK and Warning; only allocates on error.
    fn check(&mut self, function: &'static str, raw: c_int) -> Result<Status, CallError> {
        match status_from_raw(raw) {
            Some(s @ (Status::Ok | Status::Warning)) => Ok(s),
            s => {
                if s == Some(Status::Fatal) {
                    self.fatal = true;
                }
                Err(self.error(function, raw, None))
            }
        }
    }

    fn ensure_alive(&self, function: &'static str) -> Result<(), CallError> {
        if self.fatal {
            return Err(self.error(
                function,
                4,
                Some("not called: the instance reported fmi3Fatal earlier".into()),
            ));
        }
        Ok(())
    }

    fn call_simple(&mut self, function: &'static str, f: StatusFn) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        // SAFETY: a function of the standard taking only the live instance.
        let raw = unsafe { f(self.raw.as_ptr()) };
        self.check(function, raw).map(|_| ())
    }

    fn check_lengths(
        &self,
        function: &'static str,
        vrs: usize,
        values: usize,
    ) -> Result<(), CallError> {
        if vrs == values {
            return Ok(());
        }
        Err(CallError::refused(
            self.name.as_str(),
            function,
            self.time,
            format!("not called: {vrs} value references but {values} values"),
        ))
    }

    /// `get` for scalars: one value per value reference.
    fn get_raw<T>(
        &mut self,
        function: &'static str,
        get: GetFn<T>,
        vrs: &[u32],
        values: &mut [T],
    ) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        self.check_lengths(function, vrs.len(), values.len())?;
        self.call_get(function, get, vrs, values)
    }

    /// `set` for scalars: one value per value reference.
    fn set_raw<T>(
        &mut self,
        function: &'static str,
        set: SetFn<T>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), CallError> {
        self.ensure_alive(function)?;
        self.check_lengths(function, vrs.len(), values.len())?;
        self.call_set(function, set, vrs, values)
    }

    /// `get` for `vrs` into all of `values` (FMI 3.0: an array variable has several values
    /// under one value reference, so the counts differ; the FMU checks `nValues`).
    fn get_elements<T>(
        &mut self,
        function: &'static str,
        get: Option<GetFn<T>>,
        vrs: &[u32],
        values: &mut [T],
    ) -> Result<(), CallError> {
        let get = self.optional_function(function, get)?;
        self.call_get(function, get, vrs, values)
    }

    /// `set` of all of `values` for `vrs` (as [`Instance::get_elements`]).
    fn set_elements<T>(
        &mut self,
        function: &'static str,
        set: Option<SetFn<T>>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), CallError> {
        let set = self.optional_function(function, set)?;
        self.call_set(function, set, vrs, values)
    }

    /// The call of [`Instance::get_raw`] and [`Instance::get_elements`], on a live instance.
    fn call_get<T>(
        &mut self,
        function: &'static str,
        get: GetFn<T>,
        vrs: &[u32],
        values: &mut [T],
    ) -> Result<(), CallError> {
        // SAFETY: `vrs` and `values` are valid for their lengths, passed as nvr and nValues;
        // the FMU writes at most nValues values of the C type of `get`.
        let raw = unsafe {
            get(
                self.raw.as_ptr(),
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        };
        self.check(function, raw).map(|_| ())
    }

    /// The call of [`Instance::set_raw`] and [`Instance::set_elements`], on a live instance.
    fn call_set<T>(
        &mut self,
        function: &'static str,
        set: SetFn<T>,
        vrs: &[u32],
        values: &[T],
    ) -> Result<(), CallError> {
        // SAFETY: `vrs` and `values` are valid for their lengths, passed as nvr and nValues.
        let raw = unsafe {
            set(
                self.raw.as_ptr(),
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        };
        self.check(function, raw).map(|_| ())
    }

    /// `fmi3GetBinary` into `values`: each value's bytes copied before any other call.
    fn get_binary(&mut self, vrs: &[u32], values: &mut [Vec<u8>]) -> Result<(), CallError> {
        const F: &str = "fmi3GetBinary";
        let get = self.optional_function(F, self.library.others.get_binary)?;
        let mut sizes = vec![0usize; values.len()];
        let mut pointers = vec![std::ptr::null::<u8>(); values.len()];
        // SAFETY: `vrs` is valid for nvr, `sizes` and `pointers` for nValues elements each.
        let raw = unsafe {
            get(
                self.raw.as_ptr(),
                vrs.as_ptr(),
                vrs.len(),
                sizes.as_mut_ptr(),
                pointers.as_mut_ptr(),
                values.len(),
            )
        };
        self.check(F, raw)?;
        for ((value, &p), &n) in values.iter_mut().zip(&pointers).zip(&sizes) {
            value.clear();
            if n == 0 {
                continue;
            }
            if p.is_null() {
                let note = format!("the FMU returned a null Binary of {n} bytes");
                return Err(self.refused(F, note));
            }
            // SAFETY: non-null; FMI 3.0 guarantees `n` readable bytes valid until the next
            // call on this instance, and they are copied before any other call.
            value.extend_from_slice(unsafe { std::slice::from_raw_parts(p, n) });
        }
        Ok(())
    }

    /// `fmi3SetBinary` of `values`' bytes.
    fn set_binary(&mut self, vrs: &[u32], values: &[Vec<u8>]) -> Result<(), CallError> {
        const F: &str = "fmi3SetBinary";
        let set = self.optional_function(F, self.library.others.set_binary)?;
        let sizes: Vec<usize> = values.iter().map(Vec::len).collect();
        let pointers: Vec<*const u8> = values.iter().map(|v| v.as_ptr()).collect();
        // SAFETY: `vrs` is valid for nvr; `sizes` and `pointers` for nValues elements, each
        // pointer to its size of bytes that live across the call.
        let raw = unsafe {
            set(
                self.raw.as_ptr(),
                vrs.as_ptr(),
                vrs.len(),
                sizes.as_ptr(),
                pointers.as_ptr(),
                values.len(),
            )
        };
        self.check(F, raw).map(|_| ())
    }

    /// `fmi3GetString` into all of `values` (arrays included).
    fn get_texts(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), CallError> {
        const F: &str = "fmi3GetString";
        let mut pointers = vec![std::ptr::null::<c_char>(); values.len()];
        self.get_elements(F, self.library.get_string, vrs, &mut pointers)?;
        self.copy_texts(F, &pointers, values)
    }

    /// `fmi3SetString` of all of `values` (arrays included); a NUL byte is refused first.
    fn set_texts(&mut self, vrs: &[u32], values: &[String]) -> Result<(), CallError> {
        const F: &str = "fmi3SetString";
        let texts = values
            .iter()
            .map(|v| c_string("a String value", v))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| self.refused(F, format!("not called: {e}")))?;
        let pointers: Vec<*const c_char> = texts.iter().map(|t| t.as_ptr()).collect();
        self.set_elements(F, self.library.set_string, vrs, &pointers)
    }

    /// `fmi3GetBoolean` into all of `values` (arrays included).
    fn get_flags(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), CallError> {
        let f = Some(self.library.get_boolean);
        self.get_elements("fmi3GetBoolean", f, vrs, values)
    }

    /// Copies the C strings the FMU returned into `values`.
    fn copy_texts(
        &self,
        function: &'static str,
        pointers: &[*const c_char],
        values: &mut [String],
    ) -> Result<(), CallError> {
        for (value, &p) in values.iter_mut().zip(pointers) {
            if p.is_null() {
                return Err(self.refused(function, "the FMU returned a null string"));
            }
            // SAFETY: non-null; FMI 3.0 guarantees a NUL-terminated string valid until the
            // next call on this instance, and it is copied before any other call.
            let text = unsafe { CStr::from_ptr(p) }.to_string_lossy();
            value.clear();
            value.push_str(&text);
        }
        Ok(())
    }

    /// The optional function `f` (String, and the types beyond Float64, Int32 and Boolean),
    /// or the error for an FMU that does not export it.
    fn optional_function<T>(&self, function: &'static str, f: Option<T>) -> Result<T, CallError> {
        self.ensure_alive(function)?;
        f.ok_or_else(|| self.refused(function, "not exported by this FMU"))
    }
}

impl Component for Instance {
    fn name(&self) -> &str {
        &self.name
    }

    fn recent_log(&self) -> Vec<LogLine> {
        self.sink.recent()
    }

    fn ended(&self) -> Option<f64> {
        self.ended
    }

    /// FMI 3.0 has no fmi3SetupExperiment: the times go to `fmi3EnterInitializationMode`.
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.start = start;
        self.stop = stop;
        self.time = start;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        const F: &str = "fmi3EnterInitializationMode";
        self.ensure_alive(F)?;
        let (defined, stop) = match self.stop {
            Some(s) => (true, s),
            None => (false, 0.0),
        };
        // SAFETY: plain values; the instance is live.
        let raw = unsafe {
            (self.library.enter_initialization_mode)(
                self.raw.as_ptr(),
                false,
                0.0,
                self.start,
                defined,
                stop,
            )
        };
        self.check(F, raw).map(|_| ())
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        let f = self.library.exit_initialization_mode;
        self.call_simple("fmi3ExitInitializationMode", f)
    }

    fn terminate(&mut self) -> Result<(), CallError> {
        let f = self.library.terminate;
        self.call_simple("fmi3Terminate", f)
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        let f = self.library.get_float64;
        self.get_raw("fmi3GetFloat64", f, vrs, values)
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        let f = self.library.set_float64;
        self.set_raw("fmi3SetFloat64", f, vrs, values)
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        let f = self.library.get_int32;
        self.get_raw("fmi3GetInt32", f, vrs, values)
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        let f = self.library.set_int32;
        self.set_raw("fmi3SetInt32", f, vrs, values)
    }

    /// `fmi3GetBoolean` into the master's 0/1 integers.
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        let f = self.library.get_boolean;
        let mut booleans = std::mem::take(&mut self.booleans);
        booleans.resize(vrs.len(), false);
        let result = self.get_raw("fmi3GetBoolean", f, vrs, &mut booleans);
        for (v, b) in values.iter_mut().zip(&booleans) {
            *v = i32::from(*b);
        }
        self.booleans = booleans;
        result
    }

    /// `fmi3SetBoolean` from the master's integers (non-zero is true).
    fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        let f = self.library.set_boolean;
        let mut booleans = std::mem::take(&mut self.booleans);
        booleans.clear();
        booleans.extend(values.iter().map(|&v| v != 0));
        let result = self.set_raw("fmi3SetBoolean", f, vrs, &booleans);
        self.booleans = booleans;
        result
    }

    /// `fmi3GetString` into `values`, each cleared and refilled in place (as the FMI 2.0
    /// importer's `get_string`); a null pointer from the FMU is an error.
    fn get_string(&mut self, vrs: &[u32], values: &mut [String]) -> Result<(), CallError> {
        const F: &str = "fmi3GetString";
        let get = self.optional_function(F, self.library.get_string)?;
        self.check_lengths(F, vrs.len(), values.len())?;
        let mut pointers = std::mem::take(&mut self.string_pointers);
        pointers.clear();
        pointers.resize(vrs.len(), std::ptr::null());
        let result = self.get_raw(F, get, vrs, &mut pointers);
        let copied = result.and_then(|()| self.copy_texts(F, &pointers, values));
        self.string_pointers = pointers;
        copied
    }

    /// `fmi3SetString`: the texts copied NUL-terminated into a reused buffer; a text with a
    /// NUL byte is refused before the call.
    fn set_string(&mut self, vrs: &[u32], values: &[String]) -> Result<(), CallError> {
        const F: &str = "fmi3SetString";
        let set = self.optional_function(F, self.library.set_string)?;
        if let Some(i) = values.iter().position(|v| v.contains('\0')) {
            let note = format!("not called: the text for vr {} contains a NUL byte", vrs[i]);
            return Err(self.refused(F, note));
        }
        let mut bytes = std::mem::take(&mut self.string_bytes);
        bytes.clear();
        for v in values {
            bytes.extend_from_slice(v.as_bytes());
            bytes.push(0);
        }
        // Pointers only once every text is in place (the buffer may move while it grows).
        let mut pointers = std::mem::take(&mut self.string_pointers);
        pointers.clear();
        let mut offset = 0;
        for v in values {
            pointers.push(bytes[offset..].as_ptr().cast());
            offset += v.len() + 1;
        }
        let result = self.set_raw(F, set, vrs, &pointers);
        self.string_pointers = pointers;
        self.string_bytes = bytes;
        result
    }

    /// The FMI 3.0 get function of `values`' type, for `vrs` and every element of their
    /// arrays (Enumeration values are `fmi3Int64`).
    fn get_values(&mut self, vrs: &[u32], values: &mut Values) -> Result<(), CallError> {
        let o = &self.library.others;
        let (float32, int8, uint8, int16) = (o.get_float32, o.get_int8, o.get_uint8, o.get_int16);
        let (uint16, uint32, int64, uint64) =
            (o.get_uint16, o.get_uint32, o.get_int64, o.get_uint64);
        let (float64, int32) = (Some(self.library.get_float64), Some(self.library.get_int32));
        match values {
            Values::Float32(v) => self.get_elements("fmi3GetFloat32", float32, vrs, v),
            Values::Float64(v) => self.get_elements("fmi3GetFloat64", float64, vrs, v),
            Values::Int8(v) => self.get_elements("fmi3GetInt8", int8, vrs, v),
            Values::UInt8(v) => self.get_elements("fmi3GetUInt8", uint8, vrs, v),
            Values::Int16(v) => self.get_elements("fmi3GetInt16", int16, vrs, v),
            Values::UInt16(v) => self.get_elements("fmi3GetUInt16", uint16, vrs, v),
            Values::Int32(v) => self.get_elements("fmi3GetInt32", int32, vrs, v),
            Values::UInt32(v) => self.get_elements("fmi3GetUInt32", uint32, vrs, v),
            Values::Int64(v) => self.get_elements("fmi3GetInt64", int64, vrs, v),
            Values::UInt64(v) => self.get_elements("fmi3GetUInt64", uint64, vrs, v),
            Values::Boolean(v) => self.get_flags(vrs, v),
            Values::String(v) => self.get_texts(vrs, v),
            Values::Binary(v) => self.get_binary(vrs, v),
        }
    }

    /// The FMI 3.0 set function of `values`' type (as [`Component::get_values`]).
    fn set_values(&mut self, vrs: &[u32], values: &Values) -> Result<(), CallError> {
        let o = &self.library.others;
        let (float32, int8, uint8, int16) = (o.set_float32, o.set_int8, o.set_uint8, o.set_int16);
        let (uint16, uint32, int64, uint64) =
            (o.set_uint16, o.set_uint32, o.set_int64, o.set_uint64);
        let (float64, int32) = (Some(self.library.set_float64), Some(self.library.set_int32));
        let boolean = Some(self.library.set_boolean);
        match values {
            Values::Float32(v) => self.set_elements("fmi3SetFloat32", float32, vrs, v),
            Values::Float64(v) => self.set_elements("fmi3SetFloat64", float64, vrs, v),
            Values::Int8(v) => self.set_elements("fmi3SetInt8", int8, vrs, v),
            Values::UInt8(v) => self.set_elements("fmi3SetUInt8", uint8, vrs, v),
            Values::Int16(v) => self.set_elements("fmi3SetInt16", int16, vrs, v),
            Values::UInt16(v) => self.set_elements("fmi3SetUInt16", uint16, vrs, v),
            Values::Int32(v) => self.set_elements("fmi3SetInt32", int32, vrs, v),
            Values::UInt32(v) => self.set_elements("fmi3SetUInt32", uint32, vrs, v),
            Values::Int64(v) => self.set_elements("fmi3SetInt64", int64, vrs, v),
            Values::UInt64(v) => self.set_elements("fmi3SetUInt64", uint64, vrs, v),
            Values::Boolean(v) => self.set_elements("fmi3SetBoolean", boolean, vrs, v),
            Values::String(v) => self.set_texts(vrs, v),
            Values::Binary(v) => self.set_binary(vrs, v),
        }
    }

    /// `fmi3DoStep` from `time` by `step`; Discard and an early return are errors for this
    /// fixed-step master. A request to terminate ends the run: `Ok(Status::Discard)`, with
    /// [`Component::ended`] the step's end (as fmpy records it).
    fn do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError> {
        const F: &str = "fmi3DoStep";
        self.ensure_alive(F)?;
        self.time = time;
        let (mut event, mut terminate, mut early) = (false, false, false);
        let mut last = time;
        // SAFETY: plain values and four valid out pointers; the instance is live.
        let raw = unsafe {
            (self.library.do_step)(
                self.raw.as_ptr(),
                time,
                step,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        // FMI 3.0, 4.2.1: terminateSimulation may come with fmi3OK, fmi3Warning or fmi3Discard.
        if terminate && (0..=2).contains(&raw) {
            self.time = time + step;
            self.ended = Some(self.time);
            return Ok(Status::Discard);
        }
        let status = self.check(F, raw)?;
        if early {
            let why = "the FMU returned early";
            return Err(self.error(F, raw, Some(format!("{why} (at t = {last} s)"))));
        }
        self.time = time + step;
        Ok(status)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.fatal {
            // After fmi3Fatal the standard allows no further call, not even the free: leak.
            return;
        }
        // SAFETY: the instance is live and freed exactly once; the sink it may still log to
        // is dropped after this.
        unsafe { (self.library.free_instance)(self.raw.as_ptr()) };
    }
}
