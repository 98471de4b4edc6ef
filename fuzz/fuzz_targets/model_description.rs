//! `legsim_import::ModelDescription::parse` on arbitrary UTF-8.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| legsim_fuzz::model_description::model_description(data));
