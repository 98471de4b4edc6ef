//! Targets `fmi_calls_controller` and `fmi_calls_plant`: a sequence of FMI 2.0 CS calls decoded
//! from the fuzz bytes, on one in-process instance of model `M`, with a recording logger.
//!
//! Calls go to `legsim_fmi2::slave::<function>::<M>`, which is exactly what the symbols of
//! `legsim_fmi2::export_fmi2!(M)` forward to (the fuzz binaries also export the model and check the
//! symbols are there); calling the generic functions lets one test binary replay the corpora
//! of both models. Every pointer passed is valid for the length passed, or null where the
//! layer promises to refuse null (`nvr > 0`); FMU states passed are live ones of the same model.
//!
//! Checked after every call: no panic/abort (a panic crossing the layer would abort), statuses
//! in 0..=4, and every Real output finite whenever `fmi2GetReal` on them reports OK or Warning.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_int};

use legsim_fmi2::slave as s;
use legsim_fmi2::testing::LogRecorder;
use legsim_fmi2::types::*;
use legsim_model::{Causality, Model, VarType};

/// Bytes consumed front to back; zeros once exhausted.
pub struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    pub fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | (u64::from(self.u32()) << 32)
    }
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// A Real: mostly interesting values, sometimes raw bits.
    fn real(&mut self, nominal: f64) -> f64 {
        match self.u8() % 24 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => f64::MAX,
            4 => f64::MIN,
            5 => 1e308,
            6 => -1e308,
            7 => 5e-324,
            8 => -0.0,
            9 => 0.0,
            10 => f64::MIN_POSITIVE / 2.0,
            11 => f64::from_bits(self.u64()),
            12 => nominal,
            13 => -nominal,
            14 => 1e-300,
            15 => 1e15,
            16 => f64::EPSILON,
            k => nominal * (f64::from(self.u8()) - 128.0) / 32.0 + f64::from(k - 17),
        }
    }
    fn integer(&mut self) -> i32 {
        match self.u8() % 8 {
            0 => i32::MIN,
            1 => i32::MAX,
            2 => -1,
            3 => 0,
            4 => 1,
            5 => 2,
            _ => self.u32() as i32,
        }
    }
}

/// The first 256 log lines of a run (bounded memory over a long fuzzing campaign).
fn recorder() -> LogRecorder {
    LogRecorder::with_capacity(256)
}

fn callbacks(recorder: &LogRecorder, with_logger: bool) -> fmi2CallbackFunctions {
    let mut functions = legsim_fmi2::testing::callbacks(recorder);
    if !with_logger {
        functions.logger = None;
    }
    functions
}

/// The layer calls the logger with the format `"%s"` only (the recording logger relies on it).
fn check_log_formats(rec: &LogRecorder) {
    if let Some(r) = rec.lock().iter().find(|r| r.format != "%s") {
        panic!(
            "the layer logged with the format {:?}: {}",
            r.format, r.message
        );
    }
}

fn check_status(st: fmi2Status, what: &str) -> fmi2Status {
    let raw = st as c_int;
    assert!((0..=4).contains(&raw), "{what} returned status {raw}");
    st
}

struct Vars {
    n: u32,
    reals: Vec<u32>,
    integers: Vec<u32>,
    booleans: Vec<u32>,
    real_outputs: Vec<u32>,
}

fn vars<M: Model>() -> Vars {
    let info = M::info();
    let of = |f: &dyn Fn(VarType, Causality) -> bool| {
        info.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| f(v.var_type, v.causality))
            .map(|(i, _)| i as u32)
            .collect::<Vec<_>>()
    };
    Vars {
        n: info.variables.len() as u32,
        reals: of(&|t, _| t == VarType::Real),
        integers: of(&|t, _| t == VarType::Integer),
        booleans: of(&|t, _| t == VarType::Boolean),
        real_outputs: of(&|t, c| t == VarType::Real && c == Causality::Output),
    }
}

impl Vars {
    /// A value reference: mostly one of the right type, sometimes any or an unknown one.
    fn pick(&self, b: &mut Bytes, typed: &[u32]) -> u32 {
        let k = b.u8();
        match k % 16 {
            0 => self.n + u32::from(b.u8()),
            1 => u32::MAX,
            2 | 3 => u32::from(b.u8()) % self.n.max(1),
            _ if typed.is_empty() => u32::from(k) % self.n.max(1),
            _ => typed[usize::from(b.u8()) % typed.len()],
        }
    }
    fn batch(&self, b: &mut Bytes, typed: &[u32]) -> Vec<u32> {
        let n = usize::from(b.u8() % 6);
        (0..n).map(|_| self.pick(b, typed)).collect()
    }
}

struct Run<M: Model> {
    c: fmi2Component,
    /// Where the master believes the FMU's time is (for well-formed DoStep calls).
    t: f64,
    states: Vec<fmi2FMUstate>,
    /// The last serialized FMU state, the seed for tampered deserialisation.
    serialized: Vec<u8>,
    vars: Vars,
    h: f64,
    /// The operations run so far (for the failure message).
    ops: Vec<String>,
    _m: std::marker::PhantomData<M>,
}

/// Finite steps longer than this are not sent to the plant (the controller gets every
/// step): the plant's `fmi2DoStep` runs
/// `ceil(h / max_substep)` (saturated at `u32::MAX`) internal substeps, so a long finite step
/// hangs the call (`fmu-plant/src/integrator.rs` `substeps`, `fmu-plant/src/system.rs`
/// `Physics::advance`; found by this target; test
/// `plant_do_step_with_a_huge_step_returns_promptly` in `fmi2/tests/fuzz_corpus.rs`, ignored
/// until fixed). Non-finite and negative steps are still sent.
pub const MAX_FUZZ_STEP: f64 = 0.1;

const GUID_WRONG: &CStr = c"{00000000-0000-0000-0000-000000000000}";

unsafe fn instantiate<M: Model>(b: &mut Bytes, rec: &LogRecorder, guid: &CStr) -> fmi2Component {
    let mode = b.u8();
    let functions = callbacks(rec, mode & 1 == 0);
    let guid = if mode & 0x0e == 0x0e {
        GUID_WRONG
    } else {
        guid
    };
    let resources = match (mode >> 4) & 3 {
        0 => c"file:///tmp/legsim-fuzz-resources",
        1 => c"",
        2 => c"file:///nonexistent/%00/../x",
        _ => c"http://example.invalid/",
    };
    let name = if mode & 0x40 == 0 { c"fuzz" } else { c"" };
    // SAFETY: valid strings and callbacks; copied by the call.
    unsafe {
        s::instantiate::<M>(
            name.as_ptr(),
            if mode == 0xff {
                0
            } else {
                fmi2Type::fmi2CoSimulation as c_int
            },
            guid.as_ptr(),
            resources.as_ptr(),
            &functions,
            fmi2False,
            c_int::from(mode & 0x80 == 0),
        )
    }
}

/// Runs the call sequence encoded in `data` on model `M`.
pub fn run<M: Model>(data: &[u8]) {
    let mut b = Bytes(data);
    let rec = recorder();
    let guid = CString::new(legsim_fmi2::description::guid::<M>()).unwrap();
    // SAFETY: see the module documentation; every call below keeps to the layer's contract.
    unsafe {
        let c = instantiate::<M>(&mut b, &rec, &guid);
        if c.is_null() {
            return;
        }
        let mut run = Run::<M> {
            c,
            t: 0.0,
            states: Vec::new(),
            serialized: Vec::new(),
            vars: vars::<M>(),
            h: M::info().default_experiment.step_size,
            ops: Vec::new(),
            _m: std::marker::PhantomData,
        };
        let mut ops = 0;
        while !b.is_empty() && ops < 200 {
            ops += 1;
            if !run.op(&mut b, &rec, &guid) {
                break;
            }
            run.check_outputs(&rec);
            check_log_formats(&rec);
        }
        run.finish(&rec, &guid);
    }
}

impl<M: Model> Run<M> {
    unsafe fn check_outputs(&self, rec: &LogRecorder) {
        let vrs = &self.vars.real_outputs;
        let mut values = vec![f64::NAN; vrs.len()];
        // SAFETY: arrays of equal length.
        let st = unsafe { s::get_real::<M>(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        if check_status(st, "fmi2GetReal(outputs)") <= fmi2Status::fmi2Warning {
            for (vr, v) in vrs.iter().zip(&values) {
                assert!(
                    v.is_finite(),
                    "output {} = {v} with status {st:?}; ops {:?}; log:\n{}",
                    M::info().variables[*vr as usize].name,
                    self.ops,
                    rec.dump()
                );
            }
        }
    }

    /// One call; `false` when the instance is gone.
    unsafe fn op(&mut self, b: &mut Bytes, rec: &LogRecorder, guid: &CStr) -> bool {
        let c = self.c;
        let op = b.u8() % 26;
        const NAMES: [&str; 26] = [
            "setup",
            "enter",
            "exit",
            "step",
            "step",
            "step",
            "step",
            "setReal",
            "setReal",
            "setInteger",
            "setBoolean",
            "setString",
            "getReal",
            "getIntBool",
            "getString",
            "terminate",
            "reset",
            "getState",
            "setState",
            "freeState",
            "serialize",
            "deserialize",
            "dirDeriv",
            "inputDerivs",
            "cancel/status",
            "misc",
        ];
        self.ops.push(NAMES[usize::from(op)].to_string());
        // SAFETY (whole match): valid pointers of the lengths passed, live FMU states.
        unsafe {
            match op {
                0 => {
                    let tol_def = c_int::from(b.u8() & 1);
                    let tol = b.real(1e-6);
                    let start = if b.u8() & 3 == 0 { b.real(1.0) } else { 0.0 };
                    let stop_def = c_int::from(b.u8() & 1);
                    let stop = b.real(10.0);
                    let st = s::setup_experiment::<M>(c, tol_def, tol, start, stop_def, stop);
                    if check_status(st, "fmi2SetupExperiment") <= fmi2Status::fmi2Warning {
                        self.t = start;
                    }
                }
                1 => {
                    check_status(
                        s::enter_initialization_mode::<M>(c),
                        "fmi2EnterInitializationMode",
                    );
                }
                2 => {
                    check_status(
                        s::exit_initialization_mode::<M>(c),
                        "fmi2ExitInitializationMode",
                    );
                }
                3..=6 => {
                    // Mostly well-formed steps from the current time; sometimes anything.
                    let h = match b.u8() % 8 {
                        0..=3 => self.h,
                        4 => self.h * f64::from(b.u8() % 16 + 1),
                        _ => b.real(self.h),
                    };
                    let t = if b.u8().is_multiple_of(8) {
                        b.real(self.t)
                    } else {
                        self.t
                    };
                    let no_prior = c_int::from(b.u8() & 1);
                    if h.is_finite()
                        && h > MAX_FUZZ_STEP
                        && M::info().model_identifier == "ProsthesisPlant"
                    {
                        // Known: see `MAX_FUZZ_STEP`.
                        return true;
                    }
                    let st = check_status(s::do_step::<M>(c, t, h, no_prior), "fmi2DoStep");
                    self.ops.push(format!("(t = {t}, h = {h}) -> {st:?}"));
                    if st <= fmi2Status::fmi2Warning {
                        self.t = t + h;
                    }
                }
                7 | 8 => {
                    let vrs = self.vars.batch(b, &self.vars.reals.clone());
                    let values: Vec<f64> = vrs.iter().map(|_| b.real(1.0)).collect();
                    let (pv, pval) = self.maybe_null(b, vrs.as_ptr(), values.as_ptr());
                    let st = check_status(s::set_real::<M>(c, pv, vrs.len(), pval), "fmi2SetReal");
                    self.ops.push(format!("({vrs:?} = {values:?}) -> {st:?}"));
                }
                9 => {
                    let vrs = self.vars.batch(b, &self.vars.integers.clone());
                    let values: Vec<i32> = vrs.iter().map(|_| b.integer()).collect();
                    let (pv, pval) = self.maybe_null(b, vrs.as_ptr(), values.as_ptr());
                    check_status(
                        s::set_integer::<M>(c, pv, vrs.len(), pval),
                        "fmi2SetInteger",
                    );
                }
                10 => {
                    let vrs = self.vars.batch(b, &self.vars.booleans.clone());
                    let values: Vec<i32> = vrs.iter().map(|_| b.integer()).collect();
                    let (pv, pval) = self.maybe_null(b, vrs.as_ptr(), values.as_ptr());
                    check_status(
                        s::set_boolean::<M>(c, pv, vrs.len(), pval),
                        "fmi2SetBoolean",
                    );
                }
                11 => {
                    let vrs = self.vars.batch(b, &[]);
                    let owned: Vec<CString> = vrs
                        .iter()
                        .map(|_| CString::new(format!("s{}", b.u8())).unwrap())
                        .collect();
                    let ptrs: Vec<fmi2String> = owned
                        .iter()
                        .map(|s| {
                            if b.u8() == 0 {
                                std::ptr::null()
                            } else {
                                s.as_ptr()
                            }
                        })
                        .collect();
                    check_status(
                        s::set_string::<M>(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()),
                        "fmi2SetString",
                    );
                }
                12 => {
                    let vrs = self.vars.batch(b, &self.vars.reals.clone());
                    let mut out = vec![0.0; vrs.len()];
                    let (pv, _) = self.maybe_null(b, vrs.as_ptr(), out.as_ptr());
                    check_status(
                        s::get_real::<M>(c, pv, vrs.len(), out.as_mut_ptr()),
                        "fmi2GetReal",
                    );
                }
                13 => {
                    let vrs = self.vars.batch(b, &self.vars.integers.clone());
                    let mut out = vec![0; vrs.len()];
                    check_status(
                        s::get_integer::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                        "fmi2GetInteger",
                    );
                    let vrs = self.vars.batch(b, &self.vars.booleans.clone());
                    let mut out = vec![0; vrs.len()];
                    let st = check_status(
                        s::get_boolean::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                        "fmi2GetBoolean",
                    );
                    if st <= fmi2Status::fmi2Warning {
                        assert!(
                            out.iter().all(|&v| v == fmi2True || v == fmi2False),
                            "booleans {out:?}"
                        );
                    }
                }
                14 => {
                    let vrs = self.vars.batch(b, &[]);
                    let mut out: Vec<fmi2String> = vec![std::ptr::null(); vrs.len()];
                    let st = check_status(
                        s::get_string::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()),
                        "fmi2GetString",
                    );
                    if st <= fmi2Status::fmi2Warning {
                        for p in out {
                            assert!(!p.is_null(), "fmi2GetString OK with a null string");
                            let _ = CStr::from_ptr(p).to_bytes().len();
                        }
                    }
                }
                15 => {
                    check_status(s::terminate::<M>(c), "fmi2Terminate");
                }
                16 => {
                    if check_status(s::reset::<M>(c), "fmi2Reset") <= fmi2Status::fmi2Warning {
                        self.t = 0.0;
                    }
                }
                17 => {
                    let mut state: fmi2FMUstate = std::ptr::null_mut();
                    // Sometimes overwrite a state we hold (FMI 2.0 allows updating in place).
                    let reuse = b.u8().is_multiple_of(4) && !self.states.is_empty();
                    if reuse {
                        state = self.states[0];
                    }
                    let st = check_status(s::get_fmu_state::<M>(c, &mut state), "fmi2GetFMUstate");
                    if st <= fmi2Status::fmi2Warning {
                        assert!(!state.is_null(), "fmi2GetFMUstate OK with a null state");
                        if reuse {
                            self.states[0] = state;
                        } else if self.states.len() < 4 {
                            self.states.push(state);
                        } else {
                            self.states.push(state);
                            self.free_state(0);
                        }
                    }
                }
                18 => {
                    if !self.states.is_empty() {
                        let i = usize::from(b.u8()) % self.states.len();
                        let st = check_status(
                            s::set_fmu_state::<M>(c, self.states[i]),
                            "fmi2SetFMUstate",
                        );
                        if st <= fmi2Status::fmi2Warning {
                            let mut t = f64::NAN;
                            if s::get_real_status::<M>(
                                c,
                                fmi2StatusKind::fmi2LastSuccessfulTime as c_int,
                                &mut t,
                            ) == fmi2Status::fmi2OK
                            {
                                self.t = t;
                            }
                        }
                    } else {
                        check_status(
                            s::set_fmu_state::<M>(c, std::ptr::null_mut()),
                            "fmi2SetFMUstate(null)",
                        );
                    }
                }
                19 => {
                    if !self.states.is_empty() {
                        let i = usize::from(b.u8()) % self.states.len();
                        self.free_state(i);
                    } else {
                        let mut null: fmi2FMUstate = std::ptr::null_mut();
                        check_status(
                            s::free_fmu_state::<M>(c, &mut null),
                            "fmi2FreeFMUstate(null)",
                        );
                    }
                }
                20 => {
                    // Serialize a held state (size query, then a buffer of a chosen length).
                    if let Some(&state) = self.states.first() {
                        let mut size = 0usize;
                        if check_status(
                            s::serialized_fmu_state_size::<M>(c, state, &mut size),
                            "fmi2SerializedFMUstateSize",
                        ) <= fmi2Status::fmi2Warning
                        {
                            assert!(size < 1 << 24, "serialized size {size}");
                            let len = match b.u8() % 4 {
                                0 => size.saturating_sub(1),
                                1 => size + 7,
                                _ => size,
                            };
                            let mut buf = vec![0u8; len];
                            let st = check_status(
                                s::serialize_fmu_state::<M>(c, state, buf.as_mut_ptr().cast(), len),
                                "fmi2SerializeFMUstate",
                            );
                            if st <= fmi2Status::fmi2Warning {
                                buf.truncate(size);
                                self.serialized = buf;
                            }
                        }
                    }
                }
                21 => {
                    // Deserialize: the last serialized bytes tampered with, or raw fuzz bytes.
                    let mut bytes = if self.serialized.is_empty() || b.u8().is_multiple_of(4) {
                        let n = usize::from(b.u8());
                        (0..n).map(|_| b.u8()).collect::<Vec<u8>>()
                    } else {
                        self.serialized.clone()
                    };
                    for _ in 0..(b.u8() % 4) {
                        if bytes.is_empty() {
                            break;
                        }
                        let at = usize::from(b.u8()) * 7 % bytes.len();
                        match b.u8() % 3 {
                            0 => bytes[at] = b.u8(),
                            1 => bytes.truncate(at),
                            _ => {
                                let x = b.u8();
                                bytes.insert(at, x);
                            }
                        }
                    }
                    let mut state: fmi2FMUstate = std::ptr::null_mut();
                    let st = check_status(
                        s::de_serialize_fmu_state::<M>(
                            c,
                            bytes.as_ptr().cast(),
                            bytes.len(),
                            &mut state,
                        ),
                        "fmi2DeSerializeFMUstate",
                    );
                    if st <= fmi2Status::fmi2Warning {
                        assert!(
                            !state.is_null(),
                            "fmi2DeSerializeFMUstate OK with a null state"
                        );
                        self.states.push(state);
                        if self.states.len() > 4 {
                            self.free_state(0);
                        }
                    }
                }
                22 => {
                    let unknown = self.vars.batch(b, &self.vars.real_outputs.clone());
                    let known = self.vars.batch(b, &self.vars.reals.clone());
                    let dv: Vec<f64> = known.iter().map(|_| b.real(1.0)).collect();
                    let mut out = vec![0.0; unknown.len()];
                    let st = check_status(
                        s::get_directional_derivative::<M>(
                            c,
                            unknown.as_ptr(),
                            unknown.len(),
                            known.as_ptr(),
                            known.len(),
                            dv.as_ptr(),
                            out.as_mut_ptr(),
                        ),
                        "fmi2GetDirectionalDerivative",
                    );
                    if st <= fmi2Status::fmi2Warning
                        && dv.iter().all(|v| v.is_finite() && v.abs() < 1e100)
                    {
                        assert!(
                            out.iter().all(|v| !v.is_nan()),
                            "directional derivative NaN for finite seeds: {out:?}"
                        );
                    }
                }
                23 => {
                    let vrs = self.vars.batch(b, &self.vars.reals.clone());
                    let orders: Vec<i32> = vrs.iter().map(|_| b.integer()).collect();
                    let values: Vec<f64> = vrs.iter().map(|_| b.real(1.0)).collect();
                    if b.u8() & 1 == 0 {
                        check_status(
                            s::set_real_input_derivatives::<M>(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                orders.as_ptr(),
                                values.as_ptr(),
                            ),
                            "fmi2SetRealInputDerivatives",
                        );
                    } else {
                        let mut out = vec![0.0; vrs.len()];
                        check_status(
                            s::get_real_output_derivatives::<M>(
                                c,
                                vrs.as_ptr(),
                                vrs.len(),
                                orders.as_ptr(),
                                out.as_mut_ptr(),
                            ),
                            "fmi2GetRealOutputDerivatives",
                        );
                    }
                }
                24 => {
                    let kind = match b.u8() % 4 {
                        0 => b.integer(),
                        k => i32::from(k),
                    };
                    check_status(s::cancel_step::<M>(c), "fmi2CancelStep");
                    let mut st0 = fmi2Status::fmi2OK;
                    check_status(s::get_status::<M>(c, kind, &mut st0), "fmi2GetStatus");
                    let mut r = 0.0;
                    check_status(
                        s::get_real_status::<M>(c, kind, &mut r),
                        "fmi2GetRealStatus",
                    );
                    let mut i = 0;
                    check_status(
                        s::get_integer_status::<M>(c, kind, &mut i),
                        "fmi2GetIntegerStatus",
                    );
                    check_status(
                        s::get_boolean_status::<M>(c, kind, &mut i),
                        "fmi2GetBooleanStatus",
                    );
                    let mut sp: fmi2String = std::ptr::null();
                    check_status(
                        s::get_string_status::<M>(c, kind, &mut sp),
                        "fmi2GetStringStatus",
                    );
                }
                _ => match b.u8() % 3 {
                    0 => {
                        let names = [c"logAll", c"logEvents", c"logStatusError", c"nonsense", c""];
                        let n = usize::from(b.u8() % 4);
                        let cats: Vec<fmi2String> = (0..n)
                            .map(|_| names[usize::from(b.u8()) % names.len()].as_ptr())
                            .collect();
                        let p = if n > 0 && b.u8().is_multiple_of(8) {
                            std::ptr::null()
                        } else {
                            cats.as_ptr()
                        };
                        check_status(
                            s::set_debug_logging::<M>(c, c_int::from(b.u8() & 1), n, p),
                            "fmi2SetDebugLogging",
                        );
                    }
                    1 => {
                        // Free the instance (its FMU states stay valid boxes) and start over.
                        s::free_instance::<M>(c);
                        rec.clear();
                        self.c = instantiate::<M>(b, rec, guid);
                        self.t = 0.0;
                        if self.c.is_null() {
                            return false;
                        }
                    }
                    _ => {
                        let _ = CStr::from_ptr(s::get_version()).to_bytes();
                        let _ = CStr::from_ptr(s::get_types_platform()).to_bytes();
                    }
                },
            }
        }
        true
    }

    /// The arrays, or (rarely) null in place of one of them: the layer must refuse
    /// `nvr > 0` with a null array before reading it.
    fn maybe_null<A, B>(&self, b: &mut Bytes, a: *const A, v: *const B) -> (*const A, *const B) {
        match b.u8() % 32 {
            0 => (std::ptr::null(), v),
            1 => (a, std::ptr::null()),
            _ => (a, v),
        }
    }

    unsafe fn free_state(&mut self, i: usize) {
        let mut state = self.states[i];
        // SAFETY: a live state of this model.
        let st = check_status(
            unsafe { s::free_fmu_state::<M>(self.c, &mut state) },
            "fmi2FreeFMUstate",
        );
        if st <= fmi2Status::fmi2Warning {
            assert!(
                state.is_null(),
                "fmi2FreeFMUstate OK but the pointer was not nulled"
            );
            self.states.remove(i);
        }
    }

    /// Frees the remaining FMU states (through a fresh instance: the current one may be in a
    /// state where FreeFMUstate is illegal) and the instance.
    unsafe fn finish(mut self, rec: &LogRecorder, guid: &CStr) {
        // SAFETY: live instance and states.
        unsafe {
            if !self.states.is_empty() {
                let mut none = Bytes(&[]);
                let other = instantiate::<M>(&mut none, rec, guid);
                assert!(!other.is_null(), "a fresh instance could not be created");
                for mut state in self.states.drain(..) {
                    let st = s::free_fmu_state::<M>(other, &mut state);
                    assert_eq!(st, fmi2Status::fmi2OK, "freeing a held FMU state");
                }
                s::free_instance::<M>(other);
            }
            s::free_instance::<M>(self.c);
        }
    }
}
